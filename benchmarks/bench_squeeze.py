"""The squeeze's shortfall LP: highspy (the evaluator's) against scipy's linprog (prints figures).

    python benchmarks/bench_squeeze.py [--candidates 3000]

For each paper object, candidates are drawn around a short default run's search (perturbations of
its archive of feasible grasps, so that most reach the LP), every squeeze problem that the
evaluator builds is recorded, and its shortfall [N] is computed by both solvers: the time a
problem, the largest difference, and whether the verdict (shortfall <= 1e-6 N: the grasp has a
squeeze) ever differs. scipy's call is ``linprog(method="highs")`` with its defaults, the
evaluator's before this solver was introduced.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pinograsp.config import validate_run_config
from pinograsp.plan import squeeze_shortfall
from pinograsp.setup import build_setup


def recorded_problems(object_name: str, count: int, seed: int = 0) -> list:
    """Squeeze problems the evaluator builds for candidates near feasible grasps."""
    from pinograsp.seed import find_seed_grasp

    config = validate_run_config({"object": {"name": object_name}})
    evaluator = build_setup(config).evaluator
    rng = np.random.default_rng(seed)
    start = find_seed_grasp(evaluator, rng).x
    planner = evaluator.planner
    problems = []
    original = planner.shortfall

    def record(q, points, normals, J):
        problems.append(planner.problem(q, points, normals, J))
        return original(q, points, normals, J)

    planner.shortfall = record
    span = evaluator.upper - evaluator.lower
    centre = start
    while len(problems) < count:
        X = np.clip(
            centre + rng.normal(scale=0.004, size=(64, len(centre))) * span,
            evaluator.lower,
            evaluator.upper,
        )
        batch = evaluator.evaluate_batch(X)
        if batch.feasible.any():  # walk on among feasible grasps
            centre = X[int(np.argmax(np.where(batch.feasible, batch.quality, -np.inf)))]
    planner.shortfall = original
    evaluator.close()
    return problems[:count]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--candidates", type=int, default=3000)
    args = parser.parse_args()
    for name in ("parallelepiped", "duck"):
        problems = recorded_problems(name, args.candidates)
        start = time.perf_counter()
        ours = np.array([squeeze_shortfall(p) for p in problems])
        t_ours = (time.perf_counter() - start) / len(problems)
        start = time.perf_counter()
        base = np.array([squeeze_shortfall(p, "scipy") for p in problems])
        t_base = (time.perf_counter() - start) / len(problems)
        finite = np.isfinite(ours) & np.isfinite(base)
        diff = float(np.abs(ours[finite] - base[finite]).max(initial=0.0))
        verdicts = int(((ours <= 1e-6) != (base <= 1e-6)).sum())
        print(
            f"{name:15s} {len(problems)} squeeze LPs ({int((base <= 1e-6).sum())} with a squeeze, "
            f"{int((~np.isfinite(base)).sum())} infeasible): highspy {t_ours * 1e3:.3f} ms, "
            f"scipy linprog {t_base * 1e3:.3f} ms ({t_base / t_ours:.1f}x); max |diff| "
            f"{diff:.2e} N; verdicts differing {verdicts}; inf on one side only "
            f"{int((np.isfinite(ours) != np.isfinite(base)).sum())}",
            flush=True,
        )


if __name__ == "__main__":
    main()
