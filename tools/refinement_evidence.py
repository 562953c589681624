"""Print the evidence tables of docs/refinement.md: how well each surrogate tracks the exact Q,
and what each variant reaches on the drum grasp whose optimum is known.

    python tools/refinement_evidence.py

Variants: the default (quadric contacts, facet planes), the face plane, fixed support directions,
and the first formulation's settings (face plane, support, 64 facets, exact Hessian).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

from pinograsp.charts import make_chart
from pinograsp.evaluation import GraspEvaluator
from pinograsp.hand_loading import load_hand
from pinograsp.objectives import Objective
from pinograsp.objects import load_object
from pinograsp.refinement import GraspRefiner, RefinementSettings
from pinograsp.seed import find_seed_grasp

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from _drum_case import build_drum_case, contact_spacing  # noqa: E402

VARIANTS = {
    "default": {},
    "plane": {"surface_model": "plane"},
    "support": {"epsilon_model": "support"},
    "first version": {
        "surface_model": "plane",
        "epsilon_model": "support",
        "facets": 64,
        "hessian": "exact",
    },
}


def main() -> None:
    hand = load_hand("dlr_hit2")
    print("Spearman's rho, surrogate against exact Q (300 joint perturbations of a seed grasp)")
    print("| object (seed grasp) | " + " | ".join(VARIANTS) + " |")
    for name, seed_number in (("parallelepiped", 4), ("duck", 5)):
        obj = load_object(name)
        with GraspEvaluator(hand, obj, make_chart("direction", obj), Objective("weighted")) as ev:
            seed = find_seed_grasp(ev, np.random.default_rng(seed_number), max_poses=600)
            rhos = [
                GraspRefiner(ev, RefinementSettings(**kw)).tracking(seed.result, samples=300)[0]
                for kw in VARIANTS.values()
            ]
        print(f"| {name} (seed {seed_number}) | " + " | ".join(f"{r:.2f}" for r in rhos) + " |")

    print("\nDrum grasp (known optimum at equal spacing), from (0, 100, 230) degrees, 12 rounds")
    with tempfile.TemporaryDirectory() as tmp:
        ev, grasp_at = build_drum_case(Path(tmp))
        optimum = ev.evaluate(grasp_at([0.0, 120.0, 240.0])).epsilon
        start = ev.evaluate(grasp_at([0.0, 100.0, 230.0])).epsilon
        print(f"epsilon at (0, 120, 240): {optimum:.5f}; at the start: {start:.5f}")
        for label, kw in VARIANTS.items():
            settings = RefinementSettings(rounds=12, palm_step=0.0, rotation_step=0.0, **kw)
            out = GraspRefiner(ev, settings).refine(grasp_at([0.0, 100.0, 230.0]))
            spacing = ", ".join(f"{a:.2f}" for a in contact_spacing(out.result))
            print(
                f"  {label:14s} epsilon {out.result.epsilon:.5f} "
                f"({out.result.epsilon / optimum:.4f} of the optimum), spacing {spacing} deg, "
                f"{len(out.steps)} steps, {out.wall_time_s:.2f} s"
            )
        ev.close()


if __name__ == "__main__":
    main()
