"""The hand-free contact-set search's best epsilon, session 13's settings against today's.

    python tools/hand_free_search.py [--objects parallelepiped duck] [--seeds 0 1 2 3]
        [--config configs/default.yaml] [--set KEY=VALUE ...]

For each object and seed, :func:`pinograsp.hand_free.best_contact_sets` with the configuration's
``seed_grasp.contact_sets`` and ``hand_free_*`` settings (today's defaults unless ``--set``
changes them) and with session 13's (200 samples, no brief climbs, 1,500 evaluations a climb from
a step of 0.1), each from ``numpy.random.default_rng(seed)``: the best set's epsilon and the
time. The numbers of ``pinograsp/hand_free.py``'s docstring and ``docs/best_known.md`` (session
14) come from this command.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

SESSION_13 = {"samples": 200, "climbs": 0, "evaluations": 1500, "sigma": 0.1}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--objects", nargs="+", default=["parallelepiped", "duck"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3])
    parser.add_argument("--config", type=Path, default=Path("configs/default.yaml"))
    parser.add_argument("--set", action="append", default=[], help="a configuration override")
    args = parser.parse_args(argv)

    from pinograsp.config import load_run_config
    from pinograsp.errors import PinograspError
    from pinograsp.hand_free import best_contact_sets
    from pinograsp.seed import HAND_FREE_SETTINGS
    from pinograsp.setup import build_setup

    print("| object | seed | settings | best epsilon | time [s] |")
    print("|---|---|---|---|---|")
    for name in args.objects:
        try:
            config, base = load_run_config(args.config, [*args.set, f"object.name={name}"])
            setup = build_setup(config, base)
        except PinograspError as exc:
            print(f"hand_free_search: error: {exc}", file=sys.stderr)
            return 2
        sg = config.seed_grasp
        today = {key: getattr(sg, f"hand_free_{key}") for key in HAND_FREE_SETTINGS}
        today["evaluations"] = sg.hand_free_evaluations
        for seed in args.seeds:
            for label, settings in (("configuration", today), ("session 13", SESSION_13)):
                started = time.perf_counter()
                sets = best_contact_sets(setup.evaluator, np.random.default_rng(seed),
                                         sg.contact_sets, **settings)
                seconds = time.perf_counter() - started
                print(f"| {name} | {seed} | {label} | {sets[0].epsilon:.4f} | {seconds:.1f} |",
                      flush=True)
        setup.evaluator.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
