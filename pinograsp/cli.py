"""The ``pinograsp`` command line: ``hands``, ``objects`` (and, as they land, ``run``, ``study``, ``show``)."""

from __future__ import annotations

import argparse
import sys

from .errors import PinograspError


def _cmd_hands(args: argparse.Namespace) -> int:
    from .hand_loading import available_hands, load_hand

    for name in available_hands():
        hand = load_hand(name)
        fingers = ", ".join(hand.finger_names)
        print(
            f"{name:15s} nq={hand.nq:2d}  fingertip radius {hand.fingertip_radius * 1000:.0f} mm"
            f"  IK {hand.ik_kind:12s} fingers: {fingers}"
        )
    return 0


def _cmd_objects(args: argparse.Namespace) -> int:
    from .objects import available_objects, load_object

    for name in available_objects():
        obj = load_object(name)
        ext = " x ".join(f"{e * 1000:.0f}" for e in obj.mesh.extents)
        print(
            f"{name:15s} {len(obj.faces):5d} triangles  {ext} mm  max radius "
            f"{obj.max_radius * 1000:.1f} mm  closed={obj.is_closed}"
        )
    return 0


def _cmd_distortion(args: argparse.Namespace) -> int:
    from .charts import distortion_report, make_chart
    from .objects import available_objects, load_object

    names = args.objects or available_objects()
    header = (
        f"{'object':15s} {'chart':10s} {'p01':>9s} {'p10':>9s} {'p50':>9s} {'p90':>9s} "
        f"{'p99':>9s} {'max/min':>10s} {'worst half':>10s} {'unreached':>9s}"
    )
    print("domain share / area share per face (area-weighted quantiles; 1 = uniform)")
    print(header)
    for name in names:
        obj = load_object(name, scale=args.scale)
        for kind in args.charts:
            r = distortion_report(make_chart(kind, obj))
            print(
                f"{name:15s} {kind:10s} {r['ratio_p01']:9.3g} {r['ratio_p10']:9.3g} "
                f"{r['ratio_p50']:9.3g} {r['ratio_p90']:9.3g} {r['ratio_p99']:9.3g} "
                f"{r['max_over_min']:10.3g} {r['worst_half_share'] * 100:9.2f}% "
                f"{r['unreached_area'] * 100:8.3f}%"
            )
    return 0


#: what a newcomer is looking at, printed under a run's qualities (``docs/paper_reproduction.md``)
_OBJECTIVE_NOTES = {
    "paper": (
        "  (objective 'paper': the paper's eq. 1 read literally, Q = eps - 1000/n_c; every grasp "
        "found scores below 0 and the term rewards a larger n_c,\n   so the search trades "
        "manipulability for epsilon. Of the readings of its normalisation evaluated only\n   "
        "1000 eps_Linf(L = 1 m) - 1/n_c puts the paper's 11.08 -> 26.38 within reach (below): "
        "docs/paper_reproduction.md.\n   For grasps to use: configs/default.yaml (the 'weighted' "
        "objective, CMA-ES))"
    ),
    "paper_rescaled": (
        "  (objective 'paper_rescaled': Q = 1000 eps(L = 1 m) - 1/n_c, one reading of the paper's "
        "normalisation: docs/paper_reproduction.md)"
    ),
}


def _paper_reading_line(r) -> str:
    """The run's initial and final grasps in the reading that reaches the paper's values."""
    from .paper_readings import PAPER_VALUES, linf_reading

    mu, edges = r.objective["mu"], r.objective["num_edges"]
    values = [
        linf_reading(g.points, g.normals, g.condition, mu, edges) for g in (r.initial, r.final)
    ]
    paper = PAPER_VALUES.get(r.object.name)
    tail = f" (the paper: {paper[0]} -> {paper[1]})" if paper else ""
    return (
        f"  the same grasps read as 1000 eps_Linf(L = 1 m) - 1/n_c (each normal force <= 1): "
        f"{values[0]:.4g} -> {values[1]:.4g}{tail}"
    )


def _groups(grasp) -> str:
    """The contact groups of a grasp record (:mod:`pinograsp.contact_groups`)."""
    from .contact_groups import groups_label

    return groups_label(grasp.contact_groups)


def _cmd_run(args: argparse.Namespace) -> int:
    from .config import load_run_config
    from .experiments import run

    config, base = load_run_config(args.config, args.set)
    out = args.out or f"runs/{config.name}"
    outcome = run(config, out, base, overwrite=args.overwrite)
    r = outcome.record
    if outcome.status == "interrupted" and r.final is None:
        print(
            f"interrupted during the seed grasp search; {out}/result.json says so", file=sys.stderr
        )
        return 130
    i, f = r.initial, r.final
    print(
        f"{config.name}: {r.hand} on {r.object.name} ({r.chart} chart, "
        f"{r.objective['kind']} objective, {r.method})\n"
        f"  initial Q {i.quality:.6g} (eps {i.epsilon:.4g}, n_c {i.condition:.4g})\n"
        f"  final   Q {f.quality:.6g} (eps {f.epsilon:.4g}, n_c {f.condition:.4g}, "
        f"feasible={f.feasible}; contact groups {_groups(f)})\n"
        f"  {r.evaluations} evaluations (+{r.seed_evaluations} for the seed grasp) in "
        f"{r.wall_time_s:.1f} s; status {r.status}; results in {out}"
    )
    if f is not None and f.feasible:
        line = _best_known_line(config, f.quality)
        if line:
            print(line)
    if r.objective["kind"] in _OBJECTIVE_NOTES:
        print(_OBJECTIVE_NOTES[r.objective["kind"]])
    if r.objective["kind"] == "paper" and f is not None and f.feasible and i.feasible:
        print(_paper_reading_line(r))
    v = r.validation
    if v is not None:
        tried = len(v.get("candidates", []))
        print(
            f"  MuJoCo validation: holds in {v['directions_held']}/6 directions"
            + (f" (best of {tried} candidates simulated)" if tried > 1 else "")
            + f"; {out}/validation.json"
        )
        note = _closing_note(f.plan) if not v.get("holds") else None
        if note:
            print(note)
    if r.grasps is not None:
        print(_grasps_line(r, config.output.grasps))
    if outcome.status == "interrupted":
        print(
            f"interrupted; the best grasp so far is in {out}/result.json (pinograsp show {out} "
            "draws its figures)",
            file=sys.stderr,
        )
        return 130
    if outcome.outputs_interrupted:
        print(
            f"interrupted while writing figures / exports; result.json is complete; "
            f"pinograsp show {out} redraws the figures",
            file=sys.stderr,
        )
        return 130
    return 0


def _grasps_line(r, asked: int) -> str:
    """What ``output.grasps`` kept: how many of those asked, how many searched apart
    (:mod:`pinograsp.further_grasps`), and how many hold."""
    searched = [g for g in r.grasps if getattr(g, "source", None) == "grasp_search"]
    line = f"  {len(r.grasps)} of the {asked} distinct grasps asked for"
    searches = int(getattr(r, "grasp_searches", 0) or 0)
    if searches:
        evaluations = int(getattr(r, "grasp_search_evaluations", 0))
        line += (f", {len(searched)} of them searched from the seed stage's other candidates "
                 f"({searches} searches, {evaluations} evaluations more)")
    held = [bool(g.validation["holds"]) for g in r.grasps if getattr(g, "validation", None)]
    if held:
        line += f"; {sum(held)} hold in all six directions"
        if any(held) and not held[0]:
            best = held.index(True)
            line += f" (the best of them: rank {best + 1}, Q {r.grasps[best].quality:.6g})"
    return line + "; result.json's grasps, grasps.json"


#: [m] a closing-path dip above this is named when a grasp does not hold: over the duck's runs of
#: sessions 20-22's studies the thumbs of the grasps that fell out during the settle dipped
#: 0.47-1.52 mm, those of the grasps that held at most 0.36 mm (docs/best_known.md, "Session 22")
CLOSING_DIP_NOTE = 4e-4


def _closing_note(plan: dict | None) -> str | None:
    """A line naming the fingers whose closing path sweeps into the object by more than
    :data:`CLOSING_DIP_NOTE` (a plan record's ``closing_dips_m``, by finger), or None."""
    dips = (plan or {}).get("closing_dips_m") or {}
    deep = [(name, d) for name, d in dips.items() if d > CLOSING_DIP_NOTE]
    if not deep:
        return None
    which = ", ".join(f"the {name}'s by {1000 * d:.2f} mm" for name, d in deep)
    return (
        f"  the closing path sweeps into the object ({which}) before the contact: a finger that "
        "touches first can push the object out of the hand (docs/validation.md)"
    )


def _best_known_line(config, quality: float) -> str | None:
    """How the final Q compares with the best grasp known for the run's hand, object and scoring
    (``docs/best_known.md``); None where no reference has the run's scoring."""
    from .best_known import reference_for

    reference = reference_for(config.model_dump())
    if reference is None:
        return None
    best = reference.feasible["quality"]
    return (
        f"  best known for this hand, object and scoring: Q {best:.4g}; this grasp reaches "
        f"{100 * quality / best:.1f} % of it (docs/best_known.md)"
    )


def _cmd_show(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .config import read_yaml, validate_run_config
    from .experiments import draw_run_figures
    from .record import read_run_record
    from .setup import build_setup

    run_dir = Path(args.run_dir)
    record = read_run_record(run_dir)
    config = validate_run_config(read_yaml(run_dir / "config.yaml"))
    if record.final is None:
        print(f"{run_dir} holds no grasp (status {record.status})", file=sys.stderr)
        return 1
    setup = build_setup(config, Path(args.base) if args.base else Path.cwd())
    try:
        if setup.hand.name != record.hand or setup.object.name != record.object.name:
            from .record import RunRecordError

            raise RunRecordError(
                f"{run_dir}/config.yaml describes {setup.hand.name} on {setup.object.name} but "
                f"result.json holds a grasp of {record.hand} on {record.object.name}; "
                "the directory mixes two runs"
            )
        draw_run_figures(setup, record, run_dir)
    finally:
        setup.evaluator.close()
    print(f"redrew {run_dir}/grasp_initial.png, grasp_final.png, convergence.png")
    return 0


def _cmd_study(args: argparse.Namespace) -> int:
    from .studies import StudyInterrupted, load_study_config, run_study

    study, base = load_study_config(args.config, args.set)
    out = args.out or f"runs/{study.name}"
    try:
        rows = run_study(study, out, base, retry_failed=args.retry_failed)
    except StudyInterrupted as stop:
        print(
            f"{study.name}: interrupted; {len(stop.rows)} runs finished, written to "
            f"{out}/runs.csv and summary.md; run the same command again to resume",
            file=sys.stderr,
        )
        return 130
    print(f"{study.name}: {len(rows)} runs; {out}/runs.csv, summary.md and plots written")
    failed = [r for r in rows if r["status"] != "completed"]
    for r in failed:
        print(
            f"  not finished: {r['hand']} / {r['object']} / {r['method']} / seed {r['seed']}: "
            f"{r['error'] or r['status']}",
            file=sys.stderr,
        )
    if failed:
        print(
            f"{len(failed)} of {len(rows)} runs did not finish (listed in summary.md); "
            "--retry-failed reruns them",
            file=sys.stderr,
        )
    return 1 if failed else 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .studies import validate_study
    from .validation import validate_run_dir

    target = Path(args.dir)
    base = Path(args.base) if args.base else None
    if (target / "runs").is_dir():
        rows = validate_study(target, base)
        held = sum(r["holds"] is True for r in rows)
        print(
            f"{target}: {held} of {len(rows)} final grasps hold in all six directions; "
            "runs.csv and summary.md updated"
        )
        return 0
    out = validate_run_dir(target, base)
    print(
        f"{target}: holds in {out['directions_held']}/6 directions "
        f"(settle {out['settle_rotation_deg']:.1f} deg, {out['fingers_in_contact']} fingers in "
        f"contact); {target}/validation.json"
    )
    note = _closing_note(out.get("plan")) if not out["holds"] else None
    if note:
        print(note)
    return 0


def _add_set_option(parser: argparse.ArgumentParser, help_text: str) -> None:
    parser.add_argument(
        "--set", action="append", default=[], metavar="KEY.PATH=VALUE", help=help_text
    )


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pinograsp", description="Grasp synthesis for multi-fingered hands on triangle meshes."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    run_p = sub.add_parser("run", help="run one configuration (YAML)")
    run_p.add_argument("config", help="a run configuration, e.g. configs/paper_parallelepiped.yaml")
    run_p.add_argument("--out", help="output directory (default runs/<name>)")
    run_p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the run files of a directory that holds another run (refused otherwise)",
    )
    _add_set_option(run_p, "override a configuration key (value parsed as YAML); repeatable")
    run_p.set_defaults(func=_cmd_run)
    study = sub.add_parser("study", help="run (or resume) a comparison study (YAML)")
    study.add_argument("config")
    study.add_argument("--out", help="output directory (default runs/<name>)")
    study.add_argument(
        "--retry-failed",
        action="store_true",
        help="rerun the runs a previous attempt recorded as failed (they are kept otherwise)",
    )
    _add_set_option(study, "override a study key, e.g. base.optimizer.max_evaluations=2000")
    study.set_defaults(func=_cmd_study)
    show = sub.add_parser("show", help="redraw the figures of a run directory")
    show.add_argument("run_dir")
    show.add_argument("--base", help="directory that relative paths in its config.yaml start from")
    show.set_defaults(func=_cmd_show)
    val = sub.add_parser("validate", help="simulate a run's (or a study's) final grasps in MuJoCo")
    val.add_argument("dir", help="a run directory or a study directory")
    val.add_argument("--base", help="directory that relative paths in config.yaml start from")
    val.set_defaults(func=_cmd_validate)
    sub.add_parser("hands", help="list the shipped hands").set_defaults(func=_cmd_hands)
    sub.add_parser("objects", help="list the built-in objects").set_defaults(func=_cmd_objects)
    dist = sub.add_parser("distortion", help="how evenly each chart covers an object's surface")
    dist.add_argument(
        "objects", nargs="*", help="built-in names or mesh files (default: built-ins)"
    )
    dist.add_argument("--charts", nargs="+", default=["disc", "direction", "projection"])
    dist.add_argument("--scale", type=float, default=1.0, help="mesh units to metres")
    dist.set_defaults(func=_cmd_distortion)
    return parser


def main(argv: list[str] | None = None) -> int:
    from .interrupts import signals_as_interrupts

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with signals_as_interrupts():  # SIGTERM ends a command as Ctrl-C does
            return args.func(args)
    except PinograspError as exc:
        print(f"pinograsp: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("pinograsp: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
