"""MuJoCo validation time per grasp (build once + plan + six force tests) for dlr_hit2.

    python benchmarks/bench_validation.py

Target (issue 9): validation of one grasp (build + six tests) <= 2 s on one core; the scene and
the decomposition built once per hand and object and reused. Prints, per object: the convex
decomposition (uncached, then from the on-disk cache), the scene's compilation, and the median
plan and simulation time over seed grasps; the squeeze LP alone, and one exact evaluation's
hull, for scale.
"""

from __future__ import annotations

import os
import tempfile
import time

import numpy as np

from pinograsp.config import validate_run_config
from pinograsp.contact import primitive_wrenches
from pinograsp.plan import contact_jacobians
from pinograsp.quality import epsilon_of_wrenches
from pinograsp.seed import find_seed_grasp
from pinograsp.setup import build_setup
from pinograsp.sim.decomposition import convex_pieces, object_inertia
from pinograsp.sim.mjcf import build_scene
from pinograsp.sim.validator import GraspValidator, settings_from_config

os.environ.setdefault("OMP_NUM_THREADS", "1")


def main() -> None:
    print(f"{'object':15s} {'decomp. [s]':>12s} {'cached [s]':>11s} {'scene [s]':>10s} "
          f"{'plan [s]':>9s} {'simulate [s]':>13s} {'total/grasp':>12s} {'LP [ms]':>8s} "
          f"{'hull [ms]':>10s} {'held':>6s}")
    for name in ("parallelepiped", "duck"):
        # seed grasps of the old (looser) feasibility: cheap to find, varied
        config = validate_run_config(
            {"object": {"name": name}, "feasibility": {"squeeze": False}, "threads": 1}
        )
        setup = build_setup(config)
        grasps = [find_seed_grasp(setup.evaluator, np.random.default_rng(s)).result
                  for s in range(5)]
        with tempfile.TemporaryDirectory() as cache:
            os.environ["PINOGRASP_CACHE"] = cache
            t = time.perf_counter()
            pieces = convex_pieces(setup.object)
            t_decomp = time.perf_counter() - t
            t = time.perf_counter()
            convex_pieces(setup.object)
            t_cached = time.perf_counter() - t
            settings = settings_from_config(validate_run_config({"object": {"name": name}}))
            t = time.perf_counter()
            build_scene(setup.hand, pieces, object_inertia(setup.object, 0.1), settings.scene)
            t_scene = time.perf_counter() - t
            validator = GraspValidator(setup.hand, setup.object, settings)
            plans, sims, held, lps, hulls = [], [], 0, [], []
            for g in grasps:
                P, N = g.contact_points, g.contact_normals
                t = time.perf_counter()
                plan = validator.plan(g.q, g.palm, P, N)
                plans.append(time.perf_counter() - t)
                t = time.perf_counter()
                result = validator.simulate(g.palm, plan)
                sims.append(time.perf_counter() - t)
                held += result.holds
                J = contact_jacobians(setup.hand, g.q, g.palm, N)
                t = time.perf_counter()
                validator.planner.shortfall(g.q, P, N, J)
                lps.append(time.perf_counter() - t)
                W = primitive_wrenches(P, N, 0.4, 8, setup.object.max_radius)
                t = time.perf_counter()
                epsilon_of_wrenches(W)
                hulls.append(time.perf_counter() - t)
        setup.evaluator.close()
        per = np.median(plans) + np.median(sims)
        print(f"{name:15s} {t_decomp:12.2f} {t_cached:11.3f} {t_scene:10.3f} "
              f"{np.median(plans):9.3f} {np.median(sims):13.3f} {per:12.3f} "
              f"{1000 * np.median(lps):8.2f} {1000 * np.median(hulls):10.2f} "
              f"{held:>3d}/{len(grasps)}")


if __name__ == "__main__":
    main()
