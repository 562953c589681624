"""The evaluator's fast path against its reference path on the same candidates (prints figures).

    python tools/evaluator_equality.py [--candidates 10000] [--objects parallelepiped duck]

Two evaluators of the default configuration (DLR/HIT II), one as shipped (closest points from the
compiled AABB tree, the compiled geometric checks and closed-form IK, the squeeze programme
built and solved by the compiled simplex, epsilon from the expanding polytope) and one on the reference path (coal's point
queries, the numpy/coal checks, numpy's closed form, scipy's linprog, qhull's full hull), score the same
candidates: a third uniformly random in the box, the rest Gaussian perturbations (0.01 % to 2 % of
the box) of the approach seed grasp (seed 0), so that every check is reached. For each candidate the
feasibility, the set of violations (kind and where), their sizes, epsilon, n_c and Q are compared.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pinograsp.config import validate_run_config  # noqa: E402
from pinograsp.seed import find_seed_grasp  # noqa: E402
from pinograsp.setup import build_setup  # noqa: E402


def candidates(evaluator, x0: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    span = evaluator.upper - evaluator.lower
    uniform = evaluator.lower + rng.random((count // 3, len(x0))) * span
    scales = 10.0 ** rng.uniform(-4, np.log10(0.02), size=(count - len(uniform), 1))
    near = x0 + rng.normal(size=(len(scales), len(x0))) * scales * span
    return np.clip(np.vstack([uniform, near]), evaluator.lower, evaluator.upper)


def compare(fast, reference, tol: float = 1e-9) -> dict:
    """Differences between two lists of EvaluationResults of the same candidates."""
    out = {"candidates": len(fast), "feasible": 0, "feasibility_differs": 0,
           "violations_differ": 0, "max_violation_size_diff": 0.0, "max_epsilon_diff": 0.0,
           "max_condition_rel_diff": 0.0, "max_quality_diff": 0.0, "beyond_tol": 0}
    for a, b in zip(fast, reference, strict=True):
        out["feasible"] += a.feasible
        out["feasibility_differs"] += a.feasible != b.feasible
        va = sorted((v.kind, v.where, v.size) for v in a.violations)
        vb = sorted((v.kind, v.where, v.size) for v in b.violations)
        bad = False
        if [v[:2] for v in va] != [v[:2] for v in vb]:
            out["violations_differ"] += 1
            bad = True
        else:
            d = max((abs(x[2] - y[2]) for x, y in zip(va, vb, strict=True)), default=0.0)
            out["max_violation_size_diff"] = max(out["max_violation_size_diff"], d)
            bad |= d > tol
        de = abs(a.epsilon - b.epsilon)
        out["max_epsilon_diff"] = max(out["max_epsilon_diff"], de)
        if np.isfinite(a.condition_number) and np.isfinite(b.condition_number):
            rel = abs(a.condition_number - b.condition_number) / b.condition_number
            out["max_condition_rel_diff"] = max(out["max_condition_rel_diff"], rel)
            bad |= rel > tol
        elif np.isfinite(a.condition_number) != np.isfinite(b.condition_number):
            bad = True
        dq = abs(a.quality - b.quality)
        out["max_quality_diff"] = max(out["max_quality_diff"], dq)
        bad |= de > tol or dq > tol or a.feasible != b.feasible
        out["beyond_tol"] += bad
    return out


def evaluators(object_name: str):
    config = validate_run_config({"object": {"name": object_name}})
    fast = build_setup(config).evaluator
    ref_config = validate_run_config(
        {"object": {"name": object_name}, "objective": {"epsilon_solver": "qhull"}}
    )
    reference = build_setup(ref_config).evaluator
    reference.object.closest_point_backend = "coal"
    reference.planner.lp_solver = "scipy"
    reference.check_backend = "python"
    reference.hand.ik_backend = "numpy"
    assert reference.object is not fast.object and reference.hand is not fast.hand
    return fast, reference


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--candidates", type=int, default=10_000)
    parser.add_argument("--objects", nargs="+", default=["parallelepiped", "duck"])
    args = parser.parse_args()
    for name in args.objects:
        fast, reference = evaluators(name)
        x0 = find_seed_grasp(fast, np.random.default_rng(0)).x  # near reach limits: not the best known
        X = candidates(fast, x0, args.candidates, np.random.default_rng(0))
        a, b = [], []
        for lo in range(0, len(X), 42):  # swarm-sized batches, as a run scores them
            a += fast.evaluate_many(X[lo : lo + 42])
            b += reference.evaluate_many(X[lo : lo + 42])
        print(name, compare(a, b), flush=True)


if __name__ == "__main__":
    main()
