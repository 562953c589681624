"""Cost of keeping contacts on their smooth patches, against the evaluation it precedes.

    python benchmarks/bench_patches.py [--generations 60] [--sigma 0.002]

On the paper's parallelepiped, from the best-known grasp (contacts on the box's edges: about half
of a small step's contacts leave their face), generations of 42 candidates with the contacts
moved by a normal step of ``--sigma`` of the chart's box: the time of
:class:`pinograsp.surface_patches.PatchKeeper` on them (the search's extra work a generation with
``optimizer.contact_patches``) and of the full evaluation of the kept candidates (one process),
each per 10,000 candidates, and their ratio.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from pinograsp.config import validate_run_config
from pinograsp.resources import best_known_dir
from pinograsp.setup import build_setup
from pinograsp.surface_patches import PatchKeeper


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=60)
    parser.add_argument("--sigma", type=float, default=0.002)
    args = parser.parse_args()
    setup = build_setup(validate_run_config({"hand": {"name": "dlr_hit2"},
                                             "object": {"name": "parallelepiped"}}))
    ev = setup.evaluator
    ref = json.loads((best_known_dir() / "dlr_hit2__parallelepiped.json").read_text())
    x = np.array(ref["feasible"]["x"])
    n = ev.n_fingers * ev.dim
    rng = np.random.default_rng(0)
    generations = []
    for _ in range(args.generations):
        X = np.tile(x, (42, 1))
        X[:, :n] += rng.normal(0, args.sigma, (42, n)) * (ev.upper - ev.lower)[:n]
        generations.append(np.clip(X, ev.lower, ev.upper))
    keeper = PatchKeeper(ev, x, 60.0)
    keeper(generations[0])  # compiles the closest-point query
    keeper.moved = 0
    t0 = time.perf_counter()
    kept = [keeper(X) for X in generations]
    t1 = time.perf_counter()
    for X in kept:
        ev.evaluate_batch(X)
    t2 = time.perf_counter()
    per = 10_000 / (42 * args.generations)
    keep_s, eval_s = (t1 - t0) * per, (t2 - t1) * per
    print(f"contacts moved onto their patch: {keeper.moved / (42 * args.generations * 5):.0%}")
    print(f"keeper {keep_s:.2f} s, evaluation {eval_s:.2f} s per 10,000 candidates; "
          f"keeper / evaluation {keep_s / eval_s:.3f}")
    ev.close()


if __name__ == "__main__":
    main()
