"""Time of the contacts-first start's hand-free search: lockstep climbs against one by one.

    python benchmarks/bench_hand_free.py [--objects parallelepiped duck] [--seeds 0 1 2]

For each object and seed, the brief climbs of :func:`pinograsp.hand_free.best_contact_sets`
(the ``seed_grasp.hand_free_climbs`` best of ``hand_free_samples`` samples) run twice from the
same starts and ``cma`` seeds: in lockstep (every climb's generation scored in one batch, as
the run does) and one climb after the other (the baseline, session 14's first version). Both
give the same sets bit for bit (``tests/test_hand_free.py``); the figures are the times and
their ratio, and the whole seed stage of a run is in ``pinograsp run``'s ``timings``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pinograsp.config import validate_run_config
from pinograsp.hand_free import climb_contact_sets, hand_free_epsilons
from pinograsp.seed import SEED_DEFAULTS, surface_samples
from pinograsp.setup import build_setup


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", nargs="+", default=["parallelepiped", "duck"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    args = parser.parse_args()
    climbs, evaluations = SEED_DEFAULTS["hand_free_climbs"], SEED_DEFAULTS["hand_free_climb_evaluations"]
    for obj in args.objects:
        setup = build_setup(validate_run_config({"hand": {"name": "dlr_hit2"},
                                                 "object": {"name": obj}}))
        ev = setup.evaluator
        F, dim = ev.n_fingers, ev.dim
        for seed in args.seeds:
            rng = np.random.default_rng(seed)
            drawn = surface_samples(ev, rng, SEED_DEFAULTS["hand_free_samples"] * F)
            starts = drawn[: len(drawn) // F * F].reshape(-1, F * dim)
            eps = hand_free_epsilons(ev, starts)
            first = np.argsort(-eps, kind="stable")[:climbs]
            t0 = time.perf_counter()
            together = climb_contact_sets(ev, starts[first], eps[first], np.random.default_rng(seed), evaluations,
                               10, 0.03)
            t1 = time.perf_counter()
            one_rng = np.random.default_rng(seed)
            alone = [climb_contact_sets(ev, s[None], e[None], one_rng, evaluations, 10, 0.03)
                     for s, e in zip(starts[first], eps[first], strict=True)]
            t2 = time.perf_counter()
            same = np.array_equal(together[1], np.concatenate([e for _, e in alone]))
            print(f"{obj:15s} seed {seed}: {climbs} climbs of {evaluations}: lockstep "
                  f"{t1 - t0:.2f} s, one by one {t2 - t1:.2f} s, ratio {(t2 - t1) / (t1 - t0):.2f}; "
                  f"same sets: {same}", flush=True)
        ev.close()


if __name__ == "__main__":
    main()
