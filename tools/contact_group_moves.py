"""Move one finger of a study's final grasps onto another finger's side, then search again.

    python tools/contact_group_moves.py STUDY_DIR --finger index --onto thumb \
        [--evaluations 5000] [--seeds 102 107] [--repeats 1] [--workers 2]

For each completed CMA-ES run of the study (or only the listed seeds) whose final grasp has
``--finger`` and ``--onto`` in different contact groups (``pinograsp/contact_groups.py``), the
finger's contact is moved onto ``--onto``'s side: to the surface point nearest the point halfway
from ``--onto``'s contact towards the finger's, taken in the tangent plane of ``--onto``'s contact
(2 mm out). The run's own configuration (its evaluator, CMA-ES settings and palm coordinates)
then searches again from the moved grasp for ``--evaluations`` exact evaluations in all (the
generator seeded by [the run's seed, repeat]): first the seed search's local search walks the moved grasp,
whose finger usually cuts into the object, back to a feasible one, then CMA-ES. Prints a Markdown table: seed, Q and groups of the final grasp, Q of
the best feasible grasp of the new search and its groups (``-`` when it found none feasible).
This is the experiment of ``docs/best_known.md`` ("Moving a finger to another side").
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np


def moved_grasp(evaluator, grasp, finger: int, onto: int, placement: str = "halfway") -> np.ndarray:
    """The candidate (n,) of an evaluated ``grasp`` (an
    :class:`~pinograsp.evaluation.EvaluationResult` with its ``x``) with ``finger``'s contact
    moved onto the side of ``onto``'s contact: ``halfway``
    from ``onto``'s contact towards the finger's (in ``onto``'s tangent plane), or ``nearest``:
    the point of ``onto``'s side (faces within the groups' angle of its normal) nearest the
    finger's contact, moved 10 mm further onto that side."""
    import trimesh

    from pinograsp.contact_groups import GROUP_ANGLE_DEG

    p, n = grasp.contact_points, grasp.contact_normals
    obj = evaluator.object
    if placement == "halfway":
        d = p[finger] - p[onto]
        d -= (d @ n[onto]) * n[onto]  # in the tangent plane of onto's contact
        target = p[onto] + 0.5 * d
    else:
        side = np.flatnonzero(obj.face_normals @ n[onto] > np.cos(np.radians(GROUP_ANGLE_DEG)))
        triangles = obj.vertices[obj.faces[side]]
        near = trimesh.triangles.closest_point(triangles, np.repeat(p[finger][None], len(side), 0))
        nearest = near[np.argmin(np.linalg.norm(near - p[finger], axis=1))]
        d = p[onto] - nearest
        d -= (d @ n[onto]) * n[onto]
        target = nearest + min(0.01, float(np.linalg.norm(d))) * d / max(np.linalg.norm(d), 1e-12)
    surface, _ = obj.closest_points((target + 0.002 * n[onto])[None])
    coords = evaluator.chart.inverse(surface.points, surface.faces)
    moved = np.array(grasp.x, float)
    moved[finger * evaluator.dim : (finger + 1) * evaluator.dim] = coords[0]
    return moved


def _groups(result) -> list[list[str]]:
    """The contact groups of an evaluated grasp."""
    from pinograsp.contact_groups import contact_groups

    return contact_groups(result.contact_normals, [c.finger for c in result.contacts])


def move_and_search(
    run_dir: str, finger: str, onto: str, evaluations: int, repeat: int = 0,
    placement: str = "halfway",
) -> dict | None:
    """One run's row of the table, or None when the two fingers already share a group."""
    from pinograsp.config import read_yaml, validate_run_config
    from pinograsp.contact_groups import groups_label
    from pinograsp.methods.cmaes import CmaesSearch
    from pinograsp.methods.problem import BoxProblem
    from pinograsp.seed import polish_towards_feasible
    from pinograsp.setup import build_setup

    record = json.loads((Path(run_dir) / "result.json").read_text())
    config = validate_run_config(read_yaml(Path(run_dir) / "config.yaml"))
    ev = build_setup(config).evaluator
    names = [f.name for f in ev.hand.fingers]
    for name in (finger, onto):
        if name not in names:
            raise SystemExit(f"{ev.hand.name} has no finger {name!r}; its fingers: {', '.join(names)}")
    x = np.array(record["final"]["x"], float)
    before = ev.evaluate(x)
    groups_before = _groups(before)
    if any(finger in g and onto in g for g in groups_before):
        return None
    start = moved_grasp(ev, before, names.index(finger), names.index(onto), placement)
    best = {"q": -np.inf, "x": None}

    def objective(X: np.ndarray) -> np.ndarray:
        batch = ev.evaluate_batch(X)
        q = np.where(batch.feasible, batch.quality, -np.inf)
        k = int(np.argmax(q))
        if q[k] > best["q"]:
            best["q"], best["x"] = float(q[k]), X[k].copy()
        return batch.quality

    rng = np.random.default_rng([config.seed, repeat])
    # the moved finger usually cuts into the object: the seed search's local search on the graded
    # score (its evaluations in the budget) first walks the grasp back to a feasible one
    start, _, used, _ = polish_towards_feasible(ev, rng, start, ev.evaluate(start).quality, 24, 16)
    problem = BoxProblem(ev.lower, ev.upper, objective, budget=evaluations, evaluator=ev)
    CmaesSearch(problem, config.optimizer, rng, evaluations - used, "cmaes", start=start).advance(
        evaluations - used
    )
    after = ev.evaluate(best["x"]) if best["x"] is not None else None
    return {
        "seed": config.seed,
        "repeat": repeat,
        "q_before": before.quality,
        "groups_before": groups_label(groups_before),
        "q_after": after.quality if after is not None else None,
        "groups_after": groups_label(_groups(after)) if after is not None else "-",
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", type=Path)
    parser.add_argument("--finger", required=True)
    parser.add_argument("--onto", required=True)
    parser.add_argument("--evaluations", type=int, default=5000)
    parser.add_argument("--seeds", type=int, nargs="*")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--placement", choices=["halfway", "nearest"], default="halfway")
    parser.add_argument("--repeats", type=int, default=1, help="searches per run (generators "
                        "seeded by [seed, repeat])")
    args = parser.parse_args()
    if not (args.study / "runs").is_dir():
        parser.error(f"{args.study} is not a study directory (no runs/ in it)")
    runs = []
    for run_dir in sorted((args.study / "runs").iterdir()):
        path = run_dir / "result.json"
        if not path.is_file():
            continue
        record = json.loads(path.read_text())
        if record.get("status") != "completed" or record.get("method") != "cmaes":
            continue
        if args.seeds and record["seed"] not in args.seeds:
            continue
        runs += [(str(run_dir), k) for k in range(args.repeats)]
    if not runs:
        parser.error(f"no completed cmaes run of {args.study} matches")
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(
            move_and_search, [r for r, _ in runs], [args.finger] * len(runs),
            [args.onto] * len(runs), [args.evaluations] * len(runs), [k for _, k in runs],
            [args.placement] * len(runs),
        ))
    print(f"| seed | repeat | Q | contact groups | Q after moving {args.finger} onto {args.onto} and "
          f"{args.evaluations} evaluations | contact groups after |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        if row is None:
            continue
        after = "-" if row["q_after"] is None else f"{row['q_after']:.4f}"
        print(f"| {row['seed']} | {row['repeat']} | {row['q_before']:.4f} | {row['groups_before']} | {after} "
              f"| {row['groups_after']} |")


if __name__ == "__main__":
    main()
