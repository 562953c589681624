"""IPOPT refinement time per grasp for dlr_hit2, and a study's throughput with 2 workers against 1.

    python benchmarks/bench_refinement.py

Targets (issue 5): refinement <= 1 s a grasp. The refiner builds its NLP (CasADi expressions and
IPOPT's derivative functions) once; that build is printed apart from the per-grasp time. The
baseline in the same run is the first formulation's settings (face planes, fixed support
directions, exact Hessian, 64 facets). The throughput part runs the same small study (2 methods x
1 object x 4 seeds, 420 evaluations each) with 1 and with 2 worker processes.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from pinograsp.charts import make_chart
from pinograsp.evaluation import GraspEvaluator
from pinograsp.hand_loading import load_hand
from pinograsp.objectives import Objective
from pinograsp.objects import load_object
from pinograsp.refinement import GraspRefiner, RefinementSettings
from pinograsp.seed import NoFeasibleGraspError, find_seed_grasp
from pinograsp.studies import StudyConfig, run_study

CONFIGS = {
    "default (quadric, facet planes, L-BFGS, 32 facets)": RefinementSettings(),
    "baseline (face plane, fixed support directions, exact Hessian, 64 facets)": (
        RefinementSettings(
            surface_model="plane", epsilon_model="support", hessian="exact", facets=64
        )
    ),
}


def main() -> None:
    hand = load_hand("dlr_hit2")
    print("IPOPT refinement of seed grasps (weighted objective, at most 3 exact re-scorings)")
    for name in ("parallelepiped", "duck"):
        obj = load_object(name)
        with GraspEvaluator(hand, obj, make_chart("direction", obj), Objective("weighted")) as ev:
            seeds = []
            for s in range(100, 110):
                try:
                    seeds.append(find_seed_grasp(ev, np.random.default_rng(s), max_poses=300))
                except NoFeasibleGraspError:
                    continue
                if len(seeds) == 6:
                    break
            medians = {}
            for label, settings in CONFIGS.items():
                refiner = GraspRefiner(ev, settings)
                t = time.perf_counter()
                refiner.structure, refiner._get_solver()  # built once per refiner
                build = time.perf_counter() - t
                times, gains = [], []
                for seed in seeds:
                    t = time.perf_counter()
                    out = refiner.refine(seed.x)
                    times.append(time.perf_counter() - t)
                    gains.append(out.result.quality / seed.result.quality)
                medians[label] = np.median(times)
                print(
                    f"  {name:15s} {label}: build {build:.2f} s once; per grasp median "
                    f"{np.median(times):.2f} s, max {max(times):.2f} s (target <= 1 s); "
                    f"Q gain median {np.median(gains):.2f}x, improved {np.mean(np.array(gains) > 1):.0%}"
                    f" of {len(seeds)}"
                )
            default, baseline = medians.values()
            print(f"  {name:15s} per-grasp time, baseline / default: {baseline / default:.2f}")
    base = {"optimizer": {"max_evaluations": 420}, "output": {"figures": False}, "threads": 1}
    times = {}
    for workers in (1, 2):
        out = Path(tempfile.mkdtemp())
        study = StudyConfig(
            name="throughput",
            base=base,
            methods=["pso", "pswarm"],
            objects=["parallelepiped"],
            seeds=[4, 5, 6, 7],
            workers=workers,
        )
        t = time.perf_counter()
        run_study(study, out)
        times[workers] = time.perf_counter() - t
        shutil.rmtree(out)
    print(
        f"study of 8 runs: 1 worker {times[1]:.1f} s, 2 workers {times[2]:.1f} s, "
        f"speed-up {times[1] / times[2]:.2f}"
    )


if __name__ == "__main__":
    main()
