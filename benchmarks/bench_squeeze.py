"""The squeeze's shortfall: the compiled builder and simplex against HiGHS and scipy (prints figures).

    python benchmarks/bench_squeeze.py [--candidates 3000]

For each paper object, candidates are drawn around a short default run's search (perturbations
of feasible grasps, so that most reach the squeeze), the grasps whose shortfall the evaluator
asks for are recorded (joint positions, contacts, contact Jacobians), and every shortfall [N] is
computed three ways: the planner's compiled path (:mod:`pinograsp.squeeze_kernel`, one call for
the whole set), numpy's :func:`~pinograsp.plan.squeeze_problem` solved by highspy (the
evaluator's path until session 8), and the same problem solved by scipy's ``linprog`` with its
defaults (the reference). Printed: the time a grasp (building and solving), the largest
difference, whether the verdict (shortfall <= 1e-6 N: the grasp has a squeeze) ever differs, and
how many programmes the simplex left to HiGHS.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pinograsp.config import validate_run_config
from pinograsp.setup import build_setup


def recorded_grasps(object_name: str, count: int, seed: int = 0):
    """(planner, q, points, normals, J) of grasps the evaluator asks a shortfall for."""
    from pinograsp.seed import find_seed_grasp

    config = validate_run_config({"object": {"name": object_name}, "workers": 1})
    evaluator = build_setup(config).evaluator
    rng = np.random.default_rng(seed)
    start = find_seed_grasp(evaluator, rng).x
    planner = evaluator.planner
    recorded = []
    original = planner.shortfalls

    def record(q, points, normals, J):
        recorded.append((q.copy(), points.copy(), normals.copy(), J.copy()))
        return original(q, points, normals, J)

    planner.shortfalls = record
    span = evaluator.upper - evaluator.lower
    centre = start
    while sum(len(r[0]) for r in recorded) < count:
        X = np.clip(
            centre + rng.normal(scale=0.004, size=(64, len(centre))) * span,
            evaluator.lower,
            evaluator.upper,
        )
        batch = evaluator.evaluate_batch(X)
        if batch.feasible.any():  # walk on among feasible grasps
            centre = X[int(np.argmax(np.where(batch.feasible, batch.quality, -np.inf)))]
    planner.shortfalls = original
    evaluator.close()
    q, p, n, J = (np.concatenate([r[i] for r in recorded])[:count] for i in range(4))
    return planner, q, p, n, J


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--candidates", type=int, default=3000)
    args = parser.parse_args()
    for name in ("parallelepiped", "duck"):
        planner, q, p, n, J = recorded_grasps(name, args.candidates)
        planner.lp_solver = "compiled"
        planner.shortfalls(q[:1], p[:1], n[:1], J[:1])  # compile / load the kernel
        planner.uncertified = 0
        times = {}
        values = {}
        for solver in ("compiled", "highspy", "scipy"):
            planner.lp_solver = solver
            start = time.perf_counter()
            values[solver] = planner.shortfalls(q, p, n, J)
            times[solver] = (time.perf_counter() - start) / len(q)
        start = time.perf_counter()
        for a in zip(q, p, n, J, strict=True):
            planner.problem(*a)
        t_build = (time.perf_counter() - start) / len(q)
        base = values["scipy"]
        has = int((base <= 1e-6).sum())
        print(
            f"{name:15s} {len(q)} grasps ({has} with a squeeze, "
            f"{int((~np.isfinite(base)).sum())} without any forces); a grasp: compiled "
            f"{times['compiled'] * 1e6:.0f} us, numpy + highspy {times['highspy'] * 1e6:.0f} us "
            f"(the numpy problem alone {t_build * 1e6:.0f} us), numpy + scipy linprog "
            f"{times['scipy'] * 1e6:.0f} us; highspy / compiled "
            f"{times['highspy'] / times['compiled']:.1f}x; left to HiGHS {planner.uncertified}",
            flush=True,
        )
        for solver in ("compiled", "highspy"):
            ours = values[solver]
            finite = np.isfinite(ours) & np.isfinite(base)
            diff = float(np.abs(ours[finite] - base[finite]).max(initial=0.0))
            verdicts = int(((ours <= 1e-6) != (base <= 1e-6)).sum())
            print(
                f"  {solver:9s} against scipy: max |diff| {diff:.2e} N; verdicts differing "
                f"{verdicts}; inf on one side only {int((np.isfinite(ours) != np.isfinite(base)).sum())}",
                flush=True,
            )


if __name__ == "__main__":
    main()
