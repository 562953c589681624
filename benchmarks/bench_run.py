"""The README's main run, timed against a machine-independent yardstick (prints figures; not a test).

    python benchmarks/bench_run.py [--evaluations 10000] [--config configs/paper_parallelepiped.yaml]

In one process: (1) the time of 1,000 scipy hulls (``ConvexHull(W, "QJ")``) of the 40 primitive
wrenches of random five-contact grasps of the parallelepiped; (2) the run of the configuration
(``pinograsp.experiments.run``, validation and figures off) with two processes (the default) and
with one, whose ``wall_time_s`` in result.json is setup + seed grasp + the evaluations; (3) the same
run with ``objective.epsilon_solver=qhull`` in one process (the full-hull baseline). The run's cost reads as the ratio run / (1,000 hulls), which does not depend on
the machine's speed; issue 10's target is <= 1.1.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pinograsp.charts import make_chart  # noqa: E402
from pinograsp.config import load_run_config  # noqa: E402
from pinograsp.contact import primitive_wrenches  # noqa: E402
from pinograsp.experiments import run  # noqa: E402
from pinograsp.objects import load_object  # noqa: E402


def yardstick(count: int = 1000) -> float:
    """[s] ``count`` QJ hulls of the 40 wrenches of random five-contact grasps of the box."""
    box = load_object("parallelepiped")
    chart = make_chart("direction", box)
    rng = np.random.default_rng(0)
    sets = []
    for _ in range(count):
        s = chart.map(chart.sample(rng, 5))
        sets.append(primitive_wrenches(s.points, s.normals, 0.4, 8, box.torque_scale))
    t = time.perf_counter()
    for W in sets:
        ConvexHull(W, qhull_options="QJ")
    return time.perf_counter() - t


def one_run(config_path: Path, evaluations: int, overrides: list[str]) -> dict:
    config, base = load_run_config(
        config_path,
        [
            f"optimizer.max_evaluations={evaluations}",
            "validation.enabled=false",
            "output.figures=false",
            *overrides,
        ],
    )
    with tempfile.TemporaryDirectory() as tmp:
        return run(config, Path(tmp) / "run", base).record


def describe(label: str, record, hulls: float) -> None:
    t = record.timings or {}
    ev = t.get("evaluator", {})
    print(
        f"  {label}: wall_time_s {record.wall_time_s:.2f} s = ratio {record.wall_time_s / hulls:.2f}"
        f"; Q {record.initial.quality:.6g} -> {record.final.quality:.6g}"
    )
    print(
        f"    setup {t.get('setup', 0):.2f} s, seed grasp {t.get('seed_grasp', 0):.2f} s "
        f"({record.seed_evaluations} evaluations), search {t.get('search', 0):.2f} s "
        f"({record.evaluations} evaluations), final {t.get('final', 0):.2f} s"
    )
    steps = ", ".join(
        f"{k} {v:.2f} s" for k, v in ev.items() if k != "evaluations"
    )
    print(f"    evaluator ({ev.get('evaluations', 0):.0f} evaluations): {steps}")
    w = t.get("workers", {})
    print(
        f"    processes {w.get('processes', 1)} (the helper scored {w.get('helper_candidates', 0)}"
        f" candidates; the evaluator's steps are summed over processes)"
        + (f"; helper failures: {w['helper_failures']}" if w.get("helper_failures") else "")
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--evaluations", type=int, default=10_000)
    parser.add_argument("--config", type=Path, default=ROOT / "configs" / "paper_parallelepiped.yaml")
    args = parser.parse_args()
    # compiled kernels loaded, caches warm, the helper process started (as for a notebook's
    # second run; a first run's helper takes about 2 s to start, scoring nothing before)
    one_run(args.config, 84, [])
    hulls_before = yardstick()
    ours = one_run(args.config, args.evaluations, ["workers=2"])
    serial = one_run(args.config, args.evaluations, ["workers=1"])
    base = one_run(args.config, args.evaluations, ["objective.epsilon_solver=qhull", "workers=1"])
    hulls = (hulls_before + yardstick()) / 2  # the machine's speed drifts: before and after
    print(f"{args.config.name}, {args.evaluations} evaluations (seed {ours.seed})")
    print(
        f"  yardstick: 1000 scipy QJ hulls of 40 wrenches: {hulls:.2f} s "
        f"(mean of {hulls_before:.2f} s before the runs and after)"
    )
    describe("pinograsp, 2 processes (the default)", ours, hulls)
    describe("pinograsp, 1 process", serial, hulls)
    describe("baseline (epsilon from qhull's full hull, 1 process)", base, hulls)
    same = ours.final.quality == serial.final.quality and ours.final.x == serial.final.x
    print(
        f"  2 processes against 1: {serial.wall_time_s / ours.wall_time_s:.2f}x, the same final "
        f"grasp: {same}; baseline / 1 process: {base.wall_time_s / serial.wall_time_s:.2f}; "
        f"target run / yardstick <= 1.1 (paper: 47.6 s in MATLAB)"
    )


if __name__ == "__main__":
    main()
