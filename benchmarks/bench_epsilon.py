"""epsilon by the expanding polytope against qhull's full hull (prints figures; not a test).

    python benchmarks/bench_epsilon.py [--sets 10000]

Two collections of wrench sets (40 primitive wrenches each, point contacts, mu 0.4, 8 edges):
random five-contact grasps of both paper objects, with boundary and degenerate cases mixed in
(several contacts on one face, all normals parallel, duplicated contacts); and the sets the
evaluator actually hulled during real runs (the paper configuration and the default one). For
each: the largest difference from ``ConvexHull(W, "QJ")`` (target <= 1e-9), the force-closure
verdicts, and the time per set of qhull and of the expanding polytope (1 and 2 threads); issue
10's target is a speed-up >= 10x.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import pinograsp.evaluation as evaluation  # noqa: E402
from pinograsp import closest_facet  # noqa: E402
from pinograsp.charts import make_chart  # noqa: E402
from pinograsp.config import load_run_config  # noqa: E402
from pinograsp.contact import primitive_wrenches  # noqa: E402
from pinograsp.experiments import run  # noqa: E402
from pinograsp.objects import load_object  # noqa: E402
from pinograsp.quality import clears_force_closure, epsilon_of_wrenches  # noqa: E402


def random_sets(count: int, rng: np.random.Generator) -> np.ndarray:
    sets = []
    for name in ("parallelepiped", "duck"):
        obj = load_object(name)
        chart = make_chart("direction", obj)
        for k in range(count // 2):
            s = chart.map(chart.sample(rng, 5))
            p, n = s.points.copy(), s.normals.copy()
            kind = k % 10
            if kind == 7:  # two contacts share a point: duplicated wrenches
                p[1], n[1] = p[0], n[0]
            elif kind == 8:  # all normals parallel: no force closure, a flat force set
                n[:] = n[0]
            elif kind == 9:  # three contacts near one spot: nearly coplanar wrenches
                p[1:3] = p[0] + 1e-4 * rng.normal(size=(2, 3))
                n[1:3] = n[0]
            sets.append(primitive_wrenches(p, n, 0.4, 8, obj.torque_scale))
    return np.array(sets)


def recorded_sets(count: int) -> np.ndarray:
    """The wrench sets the evaluator passed to epsilon during real runs."""
    seen: list[np.ndarray] = []
    original = closest_facet.epsilons

    def recording(W, threads=1):
        seen.extend(np.asarray(W))
        return original(W, threads)

    evaluation.closest_facet.epsilons = recording
    try:
        for path, seed in (("paper_parallelepiped.yaml", 0), ("default.yaml", 1), ("paper_duck.yaml", 2)):
            if len(seen) >= count:
                break
            config, base = load_run_config(
                ROOT / "configs" / path,
                [f"seed={seed}", "validation.enabled=false", "output.figures=false"],
            )
            with tempfile.TemporaryDirectory() as tmp:
                run(config, Path(tmp) / "run", base)
    finally:
        evaluation.closest_facet.epsilons = original
    return np.array(seen[:count])


def compare(label: str, W: np.ndarray) -> None:
    t = time.perf_counter()
    reference = np.array([epsilon_of_wrenches(w) for w in W])
    t_qhull = (time.perf_counter() - t) / len(W)
    closest_facet.epsilons(W[:10])  # compiled code loaded
    t = time.perf_counter()
    ours = closest_facet.epsilons(W, threads=1)
    t_one = (time.perf_counter() - t) / len(W)
    t = time.perf_counter()
    ours_two = closest_facet.epsilons(W, threads=2)
    t_two = (time.perf_counter() - t) / len(W)
    status, *_ = closest_facet.closest_facets(W)
    fc_ref = np.array([clears_force_closure(e, w) for e, w in zip(reference, W, strict=True)])
    fc_new = np.array([clears_force_closure(e, w) for e, w in zip(ours, W, strict=True)])
    print(f"{label}: {len(W)} sets, {fc_ref.sum()} force closure, {(~fc_ref).sum()} not")
    print(
        f"  max |eps - eps_QJ| {np.abs(ours - reference).max():.2e} (target <= 1e-9); "
        f"force-closure verdicts equal: {np.array_equal(fc_ref, fc_new)}; "
        f"1 and 2 threads identical: {np.array_equal(ours, ours_two)}"
    )
    print(
        f"  status: certified {np.sum(status == 0)}, flat {np.sum(status == 1)}, "
        f"qhull fallback {np.sum(status == 2)}"
    )
    print(
        f"  qhull QJ {t_qhull * 1e3:.3f} ms/set; expanding polytope {t_one * 1e3:.3f} ms/set "
        f"(1 thread, {t_qhull / t_one:.1f}x), {t_two * 1e3:.3f} ms/set (2 threads, "
        f"{t_qhull / t_two:.1f}x); target >= 10x"
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--sets", type=int, default=10_000)
    n = parser.parse_args().sets
    compare("random grasps (both objects, 30 % boundary / degenerate)", random_sets(n, np.random.default_rng(0)))
    compare("recorded from real runs", recorded_sets(n))


if __name__ == "__main__":
    main()
