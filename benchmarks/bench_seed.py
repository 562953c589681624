"""Evaluations and time of the seed-grasp search (prints figures; not a test).

    python benchmarks/bench_seed.py [--seeds 20] [--first-seed 0] [--hands dlr_hit2 allegro_right]
        [--objects parallelepiped duck] [--method approach] [--polish-every 40] [--keep-blocked]

For each hand and object, the default configuration's seed search (approach and close, unless
``--method random``) over the seeds: the evaluations it spent (median, max) and how many found a
seed within ``--max-poses``. Target (issue 10): median <= 200 evaluations, none above 2,000.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pinograsp.config import validate_run_config
from pinograsp.seed import NoFeasibleGraspError, approach_seed_grasp, find_seed_grasp
from pinograsp.setup import build_setup


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=0, help="seeds first .. first + seeds - 1")
    parser.add_argument("--hands", nargs="+", default=["dlr_hit2", "allegro_right"])
    parser.add_argument("--objects", nargs="+", default=["parallelepiped", "duck"])
    parser.add_argument("--method", default="approach", choices=["approach", "random"])
    parser.add_argument("--max-poses", type=int, default=2000)
    parser.add_argument(
        "--polish-every", type=int, default=None, help="approach: approaches between polishes"
    )
    parser.add_argument(
        "--keep-blocked", action="store_true",
        help="approach: keep closings in which fingers cross or links cut in (session 6's seed)",
    )
    args = parser.parse_args()
    options = {} if args.polish_every is None else {"polish_every": args.polish_every}
    if args.keep_blocked:
        options["blocked_by_links"] = False
    for hand in args.hands:
        for obj in args.objects:
            config = validate_run_config({"hand": {"name": hand}, "object": {"name": obj}})
            setup = build_setup(config)
            spent, times, found = [], [], 0
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                start = time.perf_counter()
                try:
                    rng = np.random.default_rng(seed)
                    if args.method == "approach":
                        s = approach_seed_grasp(
                            setup.evaluator, rng, max_poses=args.max_poses, **options
                        )
                    else:
                        s = find_seed_grasp(
                            setup.evaluator, rng, max_poses=args.max_poses, method=args.method
                        )
                    spent.append(s.evaluations)
                    found += 1
                except NoFeasibleGraspError as exc:
                    spent.append(exc.evaluations)
                times.append(time.perf_counter() - start)
            setup.evaluator.close()
            print(
                f"{hand:14s} {obj:15s} {args.method}: found {found}/{args.seeds}; evaluations "
                f"median {np.median(spent):.0f}, max {max(spent)}; time median "
                f"{np.median(times):.1f} s, max {max(times):.1f} s",
                flush=True,
            )


if __name__ == "__main__":
    main()
