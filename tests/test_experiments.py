"""Runs end to end through the CLI: files on disk, recomputable numbers, determinism, bad input."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
from conftest import QUICK_SEED_STAGE, SESSION16_FITS, assert_close

import pinograsp as pg
from pinograsp.cli import main
from pinograsp.objectives import Objective
from pinograsp.objects import load_object
from pinograsp.quality import ferrari_canny
from pinograsp.spatial import PalmPose

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
FAST_SET = "optimizer.max_evaluations=210"
FAST = ["--set", FAST_SET]
# seeds whose seed-grasp search is short (the search is random trial and error)
QUICK_SEED = {"paper_parallelepiped": 4, "paper_duck": 5}


def run_cli(config: Path, out: Path, *extra: str) -> int:
    return main(["run", str(config), "--out", str(out), *FAST, *extra])


def run_set(config: Path, out: Path | str, *assignments: str) -> int:
    """``pinograsp run CONFIG --out OUT --set A --set B ...``."""
    sets = [arg for assignment in assignments for arg in ("--set", assignment)]
    return main(["run", str(config), "--out", str(out), *sets])


@pytest.fixture(scope="module", params=["paper_parallelepiped", "paper_duck"])
def paper_run(request, tmp_path_factory):
    out = tmp_path_factory.mktemp(request.param)
    code = run_cli(
        CONFIGS / f"{request.param}.yaml", out, "--set", f"seed={QUICK_SEED[request.param]}"
    )
    assert code == 0
    return request.param, out


def test_run_writes_every_file(paper_run):
    _, out = paper_run
    for name in (
        "config.yaml",
        "result.json",
        "history.csv",
        "grasp_initial.png",
        "grasp_final.png",
        "convergence.png",
    ):
        assert (out / name).is_file(), name
    r = json.loads((out / "result.json").read_text())
    for key in (
        "hand",
        "object",
        "objective",
        "initial",
        "final",
        "evaluations",
        "wall_time_s",
        "seed",
        "method",
        "versions",
    ):
        assert key in r
    assert r["evaluations"] == 210 and r["method"] == "pso" and r["status"] == "completed"
    assert set(r["object"]) >= {"name", "faces", "scale", "torque_scale"}
    assert set(r["objective"]) >= {"kind", "mu", "num_edges"}
    rows = list(csv.DictReader((out / "history.csv").open()))
    assert rows[-1]["evaluations"] == "210"
    assert list(rows[0]) == ["evaluations", "wall_time_s", "best_quality"]


def test_result_json_is_consistent_with_a_recomputation(paper_run):
    name, out = paper_run
    r = json.loads((out / "result.json").read_text())
    hand = pg.load_hand(r["hand"])
    obj = load_object(r["object"]["name"])
    assert r["objective"]["kind"] == "paper"
    for key in ("initial", "final"):
        g = r[key]
        assert g["feasible"]
        points = np.array([c["point"] for c in g["contacts"]])
        normals = np.array([c["normal"] for c in g["contacts"]])
        assert_close(
            obj.signed_distance(points), np.zeros(len(points)), 1e-9, "contacts on the surface"
        )
        q = hand.q_from_joint_positions(g["joint_positions"])
        assert np.all(q >= hand.lower - 1e-12) and np.all(q <= hand.upper + 1e-12)
        palm = PalmPose.from_quaternion_xyzw(
            g["palm_pose"]["position"], g["palm_pose"]["quaternion_xyzw"]
        )
        assert_close(
            hand.tip_positions(q, palm), points + hand.fingertip_radius * normals, 1e-9, "FK"
        )
        eps = ferrari_canny(
            points,
            normals,
            r["objective"]["mu"],
            r["objective"]["num_edges"],
            r["object"]["torque_scale"],
        )
        assert g["epsilon"] == pytest.approx(eps, abs=1e-9)  # qhull's joggle: ~1e-10
        assert g["quality"] == pytest.approx(
            Objective("paper")(g["epsilon"], g["condition_number"]), rel=1e-12
        )
        assert all(c["finger"] == f for c, f in zip(g["contacts"], hand.finger_names, strict=True))
    assert r["final"]["quality"] >= r["initial"]["quality"]


def test_same_seed_same_result(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    args = ("--set", "seed=4", "--set", "output.figures=false")
    assert run_cli(CONFIGS / "paper_parallelepiped.yaml", a, *args) == 0
    assert run_cli(CONFIGS / "paper_parallelepiped.yaml", b, *args) == 0
    ra, rb = (json.loads((d / "result.json").read_text()) for d in (a, b))
    for key in ("initial", "final", "evaluations", "seed_evaluations"):
        assert ra[key] == rb[key]


@pytest.mark.parametrize(
    "shape",
    [
        lambda: trimesh.creation.icosphere(subdivisions=3, radius=0.035),
        lambda: trimesh.creation.cylinder(radius=0.025, height=0.09, sections=48),
        lambda: trimesh.creation.capsule(height=0.06, radius=0.025, count=[24, 24]),
    ],
    ids=["sphere", "cylinder", "capsule"],
)
def test_default_config_on_meshes_not_in_the_repository(tmp_path, shape):
    path = tmp_path / "shape_mm.stl"
    mesh = shape()
    mesh.apply_scale(1000.0)  # written in millimetres
    mesh.export(path)
    out = tmp_path / "run"
    code = run_set(
        CONFIGS / "default.yaml",
        out,
        FAST_SET,
        *QUICK_SEED_STAGE,
        f"object.path={path}",
        "object.scale=0.001",
        "output.figures=false",
    )
    assert code == 0
    r = json.loads((out / "result.json").read_text())
    assert r["final"]["feasible"] and r["object"]["name"] == "shape_mm"
    assert r["chart"].startswith("auto:")


def test_typo_in_a_config_key(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\noptimizer: {max_evaluation: 100}\n")
    assert main(["run", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert (
        "unknown key 'max_evaluation' in 'optimizer'; valid keys:" in err
        and "max_evaluations" in err
    )


def test_missing_mesh(tmp_path, capsys):
    code = run_set(
        CONFIGS / "default.yaml",
        tmp_path / "o",
        f"object.path={tmp_path / 'nope.stl'}",
    )
    assert code == 2
    assert "mesh file not found" in capsys.readouterr().err


@pytest.mark.parametrize("size", [0.35, 0.006])
def test_object_too_large_or_too_small(tmp_path, capsys, size):
    path = tmp_path / "cube.stl"
    trimesh.creation.box(extents=(size, size, size)).export(path)
    code = run_set(
        CONFIGS / "default.yaml",
        tmp_path / "o",
        f"object.path={path}",
        "seed_grasp.max_poses=30",
    )
    assert code == 2
    assert "no feasible grasp of cube with dlr_hit2 after 30 palm poses" in capsys.readouterr().err
    record = json.loads((tmp_path / "o" / "result.json").read_text())  # the failure is on disk
    assert record["status"] == "failed" and record["stage"] == "seed_grasp"
    assert "no feasible grasp of cube" in record["error"]


def test_ctrl_c_keeps_what_was_computed(tmp_path, monkeypatch):
    from pinograsp.evaluation import GraspEvaluator

    original = GraspEvaluator.evaluate_batch
    calls = {"pso": 0}

    def interrupting(self, X, stop_early=False):
        if not stop_early and len(X) == 42:  # a swarm iteration (not the seed search)
            calls["pso"] += 1
            if calls["pso"] == 3:
                raise KeyboardInterrupt
        return original(self, X, stop_early)

    monkeypatch.setattr(GraspEvaluator, "evaluate_batch", interrupting)
    out = tmp_path / "run"
    code = run_set(
        CONFIGS / "paper_parallelepiped.yaml",
        out,
        "seed=4",
        "output.figures=false",
    )
    assert code == 130
    r = json.loads((out / "result.json").read_text())
    assert r["status"] == "interrupted" and r["evaluations"] == 84
    rows = list(csv.DictReader((out / "history.csv").open()))
    assert [row["evaluations"] for row in rows] == ["42", "84"]
    assert r["final"]["feasible"]


def test_show_redraws_figures(paper_run, tmp_path):
    _, out = paper_run
    (out / "grasp_final.png").unlink()
    assert main(["show", str(out)]) == 0
    assert (out / "grasp_final.png").is_file()


def test_hands_and_objects_commands(capsys):
    assert main(["hands"]) == 0
    assert "dlr_hit2" in capsys.readouterr().out
    assert main(["objects"]) == 0
    out = capsys.readouterr().out
    assert "parallelepiped   1880 triangles" in out and "duck" in out


# seeds whose quick start leaves a feasible candidate to refine (IPOPT starts from feasible ones
# only; cmaes_hybrid's last population from seed 4's infeasible start has none)
@pytest.mark.parametrize(("method", "seed"), [("hybrid", 4), ("pswarm_hybrid", 4),
                                              ("cmaes_hybrid", 2)])
def test_hybrid_run_refines_within_the_budget(tmp_path, method, seed):
    out = tmp_path / method
    code = run_set(
        CONFIGS / "default.yaml",
        out,
        f"optimizer.method={method}",
        "optimizer.max_evaluations=300",
        "optimizer.refine_starts=1",
        f"seed={seed}",
        "output.figures=false",
        *QUICK_SEED_STAGE,
    )
    assert code == 0
    r = json.loads((out / "result.json").read_text())
    info = r["optimizer_info"]
    assert r["method"] == method and r["evaluations"] <= 300
    key = "cmaes_evaluations" if method == "cmaes_hybrid" else "pso_evaluations"
    assert info[key] == 300 - 1 * (3 + 1)  # cmaes_hybrid: the seed grasp's one evaluation in it
    assert ("polls" in info) == (method == "pswarm_hybrid")  # the global stage's own record
    assert len(info["refinements"]) == 1
    ref = info["refinements"][0]
    assert ref["ipopt_status"] and ref["final_quality"] >= ref["start_quality"]
    # the run's best is at least the refinement's; the final grasp is the best that holds in
    # simulation among the validated candidates (the run's best first)
    tried = r["validation"]["candidates"]
    assert tried[0]["quality"] >= ref["final_quality"] - 1e-12
    assert r["final"]["feasible"] and r["final"]["quality"] in [c["quality"] for c in tried]
    if not tried[0]["holds"]:
        assert r["final"]["quality"] == tried[-1]["quality"] or not any(c["holds"] for c in tried)


def test_hybrid_budget_too_small(tmp_path, capsys):
    code = run_set(
        CONFIGS / "default.yaml",
        tmp_path / "o",
        "optimizer.method=hybrid",
        "optimizer.max_evaluations=45",
        "seed=4",
        *SESSION16_FITS,
    )
    assert code == 2
    err = capsys.readouterr().err
    assert "max_evaluations = 45 is too small for method 'hybrid'" in err
    assert "swarm_size (42) + 12" in err
    assert not (tmp_path / "o").exists()  # refused before anything was written or searched


def test_relative_mesh_path_from_the_current_directory(tmp_path, monkeypatch):
    trimesh.creation.icosphere(subdivisions=3, radius=35.0).export(tmp_path / "ball_mm.stl")
    monkeypatch.chdir(tmp_path)
    code = run_set(
        CONFIGS / "default.yaml",
        "run",
        FAST_SET,
        *QUICK_SEED_STAGE,
        "object.path=ball_mm.stl",
        "object.scale=0.001",
        "output.figures=false",
    )
    assert code == 0
    assert json.loads((tmp_path / "run" / "result.json").read_text())["object"]["name"] == "ball_mm"


def test_memetic_run_refines_the_leader_within_the_budget(tmp_path):
    out = tmp_path / "memetic"
    code = run_set(
        CONFIGS / "default.yaml",
        out,
        "optimizer.method=memetic",
        "optimizer.max_evaluations=420",
        "optimizer.refine_interval=100",
        "seed=4",
        *QUICK_SEED_STAGE,
        "output.figures=false",
    )
    assert code == 0
    r = json.loads((out / "result.json").read_text())
    info = r["optimizer_info"]
    assert r["method"] == "memetic" and r["evaluations"] == 420  # refinements count in it
    assert info["local_searches"] >= 1
    assert r["final"]["feasible"] and r["final"]["quality"] >= r["initial"]["quality"]


# ---------------------------------------------------------------------- signals in every stage
def _short_paper_run(out: Path, *extra: str) -> int:
    return run_set(CONFIGS / "paper_parallelepiped.yaml", out, "seed=4", "output.figures=false",
                   *extra)


def test_sigterm_during_the_swarm_keeps_the_best_grasp(tmp_path, monkeypatch, capsys):
    """What schedulers send: SIGTERM ends the run as Ctrl-C does, with the best grasp so far."""
    import os
    import signal

    from pinograsp.evaluation import GraspEvaluator

    original = GraspEvaluator.evaluate_batch
    calls = {"pso": 0}

    def terminating(self, X, stop_early=False):
        if not stop_early and len(X) == 42:
            calls["pso"] += 1
            if calls["pso"] == 3:
                os.kill(os.getpid(), signal.SIGTERM)
        return original(self, X, stop_early)

    monkeypatch.setattr(GraspEvaluator, "evaluate_batch", terminating)
    out = tmp_path / "run"
    assert _short_paper_run(out) == 130
    r = json.loads((out / "result.json").read_text())
    assert r["status"] == "interrupted" and r["final"]["feasible"]
    assert r["evaluations"] in (84, 126)
    assert "interrupted; the best grasp so far is in" in capsys.readouterr().err
    assert not (out / "grasps.json").exists()  # after a signal: no plan, simulation or exports


def test_ctrl_c_inside_ipopt_is_not_swallowed(tmp_path, monkeypatch):
    """CasADi catches a Ctrl-C inside IPOPT and returns: the refinement notices and the run
    records ``interrupted`` (not ``completed``) with the swarm's best grasp."""
    import os
    import signal

    import casadi as ca

    from pinograsp.refinement import GraspRefiner

    class SwallowingSolver:
        def __call__(self, x0, **kwargs):
            try:  # what CasADi does with a KeyboardInterrupt raised inside IPOPT
                os.kill(os.getpid(), signal.SIGINT)
                for _ in range(1000):
                    pass
            except KeyboardInterrupt:
                pass
            return {"x": ca.DM(x0)}

        def stats(self):
            return {"return_status": "NonIpopt_Exception_Thrown", "iter_count": 0}

    monkeypatch.setattr(GraspRefiner, "_get_solver", lambda self: SwallowingSolver())
    out = tmp_path / "hybrid"
    code = run_set(CONFIGS / "default.yaml", out, "optimizer.method=hybrid",
                   "optimizer.max_evaluations=300", "seed=4", "output.figures=false",
                   *QUICK_SEED_STAGE)
    assert code == 130
    r = json.loads((out / "result.json").read_text())
    assert r["status"] == "interrupted" and r["final"]["feasible"]
    assert r["optimizer_info"]["refinements"] == []  # the interrupted refinement left no record


def test_ctrl_c_while_writing_figures_keeps_a_complete_record(tmp_path, monkeypatch, capsys):
    from pinograsp.outputs import FiguresWriter

    def interrupted(self, run):
        raise KeyboardInterrupt

    monkeypatch.setattr(FiguresWriter, "write", interrupted)
    out = tmp_path / "run"
    code = run_set(CONFIGS / "paper_parallelepiped.yaml", out, "seed=4", FAST_SET,
                   "validation.enabled=false")
    assert code == 130
    assert "result.json is complete" in capsys.readouterr().err
    assert json.loads((out / "result.json").read_text())["status"] == "completed"


def test_ctrl_c_during_the_validation(tmp_path, monkeypatch):
    import pinograsp.experiments as experiments

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(experiments, "validate_final", interrupted)
    out = tmp_path / "run"
    assert _short_paper_run(out, FAST_SET) == 130
    r = json.loads((out / "result.json").read_text())
    assert (r["status"], r["stage"]) == ("interrupted", "validation")
    assert r["final"]["feasible"] and "validation" not in r


def test_ctrl_c_during_the_further_grasps_keeps_the_final_grasp_and_its_validation(
    tmp_path, monkeypatch
):
    import pinograsp.experiments as experiments

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(experiments, "searched_grasps", interrupted)
    out = tmp_path / "run"
    assert _short_paper_run(out, FAST_SET, "output.grasps=3") == 130
    r = json.loads((out / "result.json").read_text())
    assert (r["status"], r["stage"]) == ("interrupted", "grasps")
    assert r["final"]["feasible"] and r["final"]["plan"] and "holds" in r["validation"]
    assert "grasps" not in r and (out / "validation.json").is_file()


def test_mesh_repairs_are_recorded_in_the_result(tmp_path):
    """The parallelepiped with every other face flipped: the run's result.json lists the repair."""
    box = load_object("parallelepiped")
    faces = box.faces.copy()
    faces[::2] = faces[::2, ::-1]
    path = tmp_path / "flipped_box.ply"
    trimesh.Trimesh(box.vertices, faces, process=False).export(path)
    out = tmp_path / "run"
    code = run_set(CONFIGS / "paper_parallelepiped.yaml", out, "seed=4", FAST_SET,
                   f"object.path={path}", "output.figures=false", "validation.enabled=false")
    assert code == 0
    repairs = json.loads((out / "result.json").read_text())["object"]["repairs"]
    assert any("winding consistent" in r for r in repairs)


def test_ctrl_c_during_the_seed_search(tmp_path, monkeypatch, capsys):
    from pinograsp.evaluation import GraspEvaluator

    def interrupted(self, X, stop_early=False):
        raise KeyboardInterrupt

    monkeypatch.setattr(GraspEvaluator, "evaluate_batch", interrupted)
    out = tmp_path / "run"
    assert _short_paper_run(out) == 130
    assert "interrupted during the seed grasp search" in capsys.readouterr().err
    r = json.loads((out / "result.json").read_text())
    assert (r["status"], r["stage"]) == ("interrupted", "seed_grasp")
    assert (out / "config.yaml").is_file()


def test_a_run_returns_its_k_best_distinct_grasps(tmp_path):
    """output.grasps = 4: result.json's grasps are feasible, ranked, pairwise distinct (contacts
    or palm apart), each with its plan; grasps.json lists them as rank1 ... rankk."""
    out = tmp_path / "k"
    # the approach seed and a wide first step: 2,000 evaluations spread over several grasps
    code = run_set(CONFIGS / "default.yaml", out, "seed=0", "optimizer.max_evaluations=2000",
                   "seed_grasp.method=approach", "optimizer.cma_sigma=0.02",
                   "output.grasps=4", "output.figures=false", "validation.enabled=false")
    assert code == 0
    r = json.loads((out / "result.json").read_text())
    grasps = r["grasps"]
    assert 2 <= len(grasps) <= 4
    qualities = [g["quality"] for g in grasps]
    assert qualities == sorted(qualities, reverse=True) and all(g["feasible"] for g in grasps)
    assert qualities[0] == pytest.approx(r["final"]["quality"], abs=1e-12)
    assert all(g["plan"]["status"] for g in grasps)
    for a in range(len(grasps)):
        for b in range(a + 1, len(grasps)):
            pa = np.array([c["point"] for c in grasps[a]["contacts"]])
            pb = np.array([c["point"] for c in grasps[b]["contacts"]])
            palm = np.subtract(grasps[a]["palm_pose"]["position"], grasps[b]["palm_pose"]["position"])
            assert max(np.abs(pa - pb).max(), np.abs(palm).max()) > 1e-3
    labels = [g["label"] for g in json.loads((out / "grasps.json").read_text())["grasps"]]
    assert labels == ["final", "initial"] + [f"rank{k}" for k in range(1, len(grasps) + 1)]


def test_missing_grasps_are_searched_from_the_seed_stages_other_candidates(
    tmp_path, capsys, monkeypatch
):
    """A short default run keeps one distinct grasp; with output.grasp_search it searches the
    others it asks for from the seed stage's other candidates (here, so that the test's small
    seed stage has feasible ones: approach seed grasps of other random generators): k
    feasible, pairwise distinct, ranked, each with its source; the final grasp and the run's
    evaluations the same as without them."""
    import dataclasses

    import pinograsp.experiments as experiments
    from pinograsp.seed import approach_seed_grasp

    real = experiments.find_seed_grasp

    def with_pool(ev, rng, **kwargs):
        seed = real(ev, rng, **kwargs)
        pool = [approach_seed_grasp(ev, np.random.default_rng(s), 200).x for s in (1, 2, 4, 5)]
        return dataclasses.replace(seed, pool=np.stack(pool))

    monkeypatch.setattr(experiments, "find_seed_grasp", with_pool)
    records = {}
    for budget in (0, 600):
        out = tmp_path / f"g{budget}"
        assert run_set(CONFIGS / "default.yaml", out, FAST_SET, *QUICK_SEED_STAGE,
                       "output.grasps=3", f"output.grasp_search={budget}",
                       "output.figures=false", "validation.enabled=false") == 0
        records[budget] = json.loads((out / "result.json").read_text())
    printed = capsys.readouterr().out
    plain, searched = records[0], records[600]
    assert len(plain["grasps"]) < 3  # what the search keeps alone (else this test tests nothing)
    for key in ("initial", "final", "evaluations", "seed_evaluations", "optimizer_info"):
        assert searched[key] == plain[key]
    grasps = searched["grasps"]
    assert len(grasps) == 3 and all(g["feasible"] for g in grasps)
    qualities = [g["quality"] for g in grasps]
    assert qualities == sorted(qualities, reverse=True)
    extra = [g for g in grasps if g["source"] == "grasp_search"]
    assert len(extra) == 3 - len(plain["grasps"])
    assert all(g["search_evaluations"] == 600 for g in extra)
    assert searched["grasp_searches"] >= len(extra)
    assert searched["grasp_search_evaluations"] == 600 * searched["grasp_searches"]
    assert (plain["grasp_searches"], plain["grasp_search_evaluations"]) == (0, 0)
    assert sorted(g["search_start"] for g in extra) == sorted(set(g["search_start"] for g in extra))
    assert [g["x"] for g in grasps if g["source"] == "search"] == [g["x"] for g in plain["grasps"]]
    span = np.array(searched["grasps"][0]["x"]) * 0  # the box, from the run's configuration
    from pinograsp.config import load_run_config
    from pinograsp.setup import build_setup

    config, _ = load_run_config(CONFIGS / "default.yaml", [])
    ev = build_setup(config).evaluator
    try:
        span = ev.upper - ev.lower
        for a in range(3):
            for b in range(a + 1, 3):
                gap = np.abs(np.subtract(grasps[a]["x"], grasps[b]["x"]) / span).max()
                assert gap > 0.02
                assert ev.evaluate(np.array(grasps[a]["x"])).quality == pytest.approx(
                    grasps[a]["quality"], abs=1e-12)
    finally:
        ev.close()
    searches = searched["grasp_searches"]
    assert (f"3 of the 3 distinct grasps asked for, {len(extra)} of them searched from the seed "
            f"stage's other candidates ({searches} searches, {600 * searches} evaluations "
            "more)") in printed


@pytest.mark.parametrize("hand", ["allegro_right", "allegro_left"])
def test_a_short_default_run_with_each_allegro_hand(tmp_path, hand):
    """The shipped four-fingered hands through a whole run (approach seed, swarm, final
    evaluation and a simulated validation): a feasible final grasp with four contacts."""
    out = tmp_path / hand
    code = run_set(
        CONFIGS / "default.yaml",
        out,
        f"hand.name={hand}",
        "seed_grasp.method=approach",  # contacts_first needs the closed-form IK
        "optimizer.max_evaluations=84",
        "output.figures=false",
        "validation.candidates=1",
    )
    assert code == 0
    r = json.loads((out / "result.json").read_text())
    assert r["hand"] == hand and r["status"] == "completed"
    assert r["final"]["feasible"] and len(r["final"]["contacts"]) == 4
    assert r["evaluations"] == 84 and r["seed_evaluations"] < 2000
    assert r["final"]["quality"] >= r["initial"]["quality"]
    assert "validation" in r


def test_one_and_two_threads_give_the_same_result(tmp_path, monkeypatch):
    """epsilon's batch is shared among threads, each wrench set on its own: the same run with
    threads=1 and threads=2 writes the same grasps, qualities and evaluation counts."""
    import pinograsp.closest_facet as closest_facet

    pools = []
    original = closest_facet._pool
    monkeypatch.setattr(closest_facet, "_pool", lambda n: pools.append(n) or original(n))
    records = []
    for threads in (1, 2):
        out = tmp_path / f"t{threads}"
        assert run_set(
            CONFIGS / "default.yaml", out, FAST_SET, f"threads={threads}", *QUICK_SEED_STAGE,
            "output.figures=false", "validation.enabled=false",
        ) == 0
        records.append(json.loads((out / "result.json").read_text()))
    a, b = records
    assert pools and set(pools) == {2}  # the second run did share batches between two threads
    for key in ("initial", "final", "evaluations", "seed_evaluations"):
        assert a[key] == b[key]


def test_the_paper_objective_is_explained_under_its_numbers(tmp_path, capsys):
    args = ("--set", f"seed={QUICK_SEED['paper_parallelepiped']}", "--set", "output.figures=false",
            "--set", "validation.enabled=false")
    assert run_cli(CONFIGS / "paper_parallelepiped.yaml", tmp_path / "p", *args) == 0
    out = capsys.readouterr().out
    assert "objective 'paper': the paper's eq. 1 read literally" in out
    assert "best known for this" not in out  # no reference is scored the paper's way
    assert "docs/paper_reproduction.md" in out
    # the reading that reaches the paper's values, beside the literal one, for these grasps
    from pinograsp.paper_readings import linf_reading
    from pinograsp.record import read_run_record

    r = read_run_record(tmp_path / "p" / "result.json")
    shown = [linf_reading(g.points, g.normals, g.condition, 0.4, 8) for g in (r.initial, r.final)]
    assert (
        f"1000 eps_Linf(L = 1 m) - 1/n_c (each normal force <= 1): {shown[0]:.4g} -> "
        f"{shown[1]:.4g} (the paper: 11.08 -> 26.38)" in out
    )
    quick = [arg for setting in QUICK_SEED_STAGE for arg in ("--set", setting)]  # not about the start
    assert run_cli(CONFIGS / "default.yaml", tmp_path / "d", "--set", "output.figures=false",
                   "--set", "validation.enabled=false", *quick) == 0
    out = capsys.readouterr().out
    assert "read literally" not in out  # the default needs no such note
    from pinograsp.contact_groups import contact_groups, groups_label

    final = read_run_record(tmp_path / "d" / "result.json").final
    groups = groups_label(contact_groups(final.normals, [c.finger for c in final.contacts]))
    assert f"; contact groups {groups})" in out  # which fingers press on which side
    assert f"n_c {final.condition:.4g}, feasible=True" in out  # four digits, as eps
    from pinograsp.best_known import load_best_known

    best = load_best_known("dlr_hit2", "parallelepiped").feasible["quality"]
    assert (
        f"best known for this hand, object and scoring: Q {best:.4g}; this grasp reaches "
        f"{100 * final.quality / best:.1f} % of it" in out
    )


def _twice(tmp_path, *assignments: str) -> list[dict]:
    """The default configuration run twice with the same assignments: both result.json."""
    results = []
    for k in range(2):
        out = tmp_path / f"r{k}"
        code = run_set(
            CONFIGS / "default.yaml", out, *assignments, *QUICK_SEED_STAGE,
            "output.figures=false", "validation.enabled=false",
        )
        assert code == 0
        results.append(json.loads((out / "result.json").read_text()))
    return results


def test_cmaes_hybrid_is_deterministic_under_a_seed(tmp_path):
    a, b = _twice(
        tmp_path, "optimizer.method=cmaes_hybrid", "optimizer.max_evaluations=300",
        "optimizer.refine_starts=1", "seed=7", "seed_grasp.method=approach",
    )
    assert a["optimizer_info"]["refinements"], "nothing refined: the determinism untested"
    assert a["final"]["x"] == b["final"]["x"] and a["final"]["quality"] == b["final"]["quality"]
    assert a["optimizer_info"]["refinements"][0]["final_quality"] == (
        b["optimizer_info"]["refinements"][0]["final_quality"]
    )


def test_cmaes_race_splits_the_budget_and_gives_the_rest_to_the_leader(tmp_path):
    """Two searches from distinct seed grasps share 60 % of what the second seed search leaves,
    the better one gets the rest; every evaluation counts; the same seed gives the same run."""
    results = _twice(
        tmp_path, "optimizer.method=cmaes_race", "optimizer.max_evaluations=1000", "seed=3"
    )
    r = results[0]
    info = r["optimizer_info"]
    assert r["method"] == "cmaes_race" and r["evaluations"] == 1000
    assert info["starts"] == 2 and len(info["seed_evaluations"]) == 1
    left = 1000 - info["seed_evaluations"][0]
    share = int(0.6 * left) // 2
    leader, other = info["leader"], 1 - info["leader"]
    assert info["search_evaluations"][other] == share
    assert info["search_evaluations"][leader] == left - share
    assert info["first_phase_best"][leader] == max(info["first_phase_best"])
    # each search's best when both had their share (not the leader's best at the end)
    with (tmp_path / "r0" / "history.csv").open() as fh:
        history = [(int(row["evaluations"]), float(row["best_quality"]))
                   for row in csv.DictReader(fh)]
    race_end = info["seed_evaluations"][0] + 2 * share
    at_race_end = max(q for n, q in history if n <= race_end)
    assert info["first_phase_best"][leader] == pytest.approx(at_race_end, abs=1e-9)
    assert r["final"]["quality"] >= r["initial"]["quality"]
    assert results[1]["final"]["x"] == r["final"]["x"]
    assert results[1]["optimizer_info"] == info


def test_the_ranked_grasps_hold_the_final_grasp_when_the_search_found_nothing_better(tmp_path):
    """Seed 3 of the default from the approach seed with a wide first step: no candidate of the
    first 84 evaluations is feasible, so the final grasp is the seed grasp; the run's ranked
    grasps (output.grasps) still start with it."""
    out = tmp_path / "r"
    assert run_set(CONFIGS / "default.yaml", out, "seed=3", "optimizer.max_evaluations=84",
                   "seed_grasp.method=approach", "optimizer.cma_sigma=0.02",
                   "output.grasps=3", "output.figures=false", "validation.enabled=false") == 0
    r = json.loads((out / "result.json").read_text())
    assert r["final"]["x"] == r["initial"]["x"]  # the search did not beat the seed
    assert [g["x"] for g in r["grasps"]][:1] == [r["final"]["x"]]



def test_a_census_run_that_finds_nothing_feasible_ends_on_its_fallback(tmp_path):
    """84 evaluations from the (infeasible) census start, too few to reach a feasible grasp and
    too few to fall back inside the search: the final grasp is the approach seed grasp."""
    from pinograsp.config import load_run_config
    from pinograsp.seed import census_seed_grasp
    from pinograsp.setup import build_setup

    sets = ["seed_grasp.method=census", "seed_grasp.census_poses=400",
            "optimizer.max_evaluations=84", "validation.enabled=false",
            "feasibility.grade_force_closure=true"]
    out = tmp_path / "census"
    assert run_set(CONFIGS / "default.yaml", out, *sets) == 0
    record = json.loads((out / "result.json").read_text())
    config, _ = load_run_config(CONFIGS / "default.yaml", sets)
    setup = build_setup(config)
    try:
        seed = census_seed_grasp(
            setup.evaluator, np.random.default_rng(config.seed), config.seed_grasp.max_poses,
            400, max_palm_offset=config.optimizer.palm_offset_range,
        )
        fallback = setup.evaluator.evaluate(seed.fallback)
    finally:
        setup.evaluator.close()
    assert not record["initial"]["feasible"]  # the census start
    assert_close(np.array(record["initial"]["x"]), seed.x, 0.0, "the run's census start")
    assert record["seed_evaluations"] == seed.evaluations
    assert not record["optimizer_info"]["fell_back"]
    assert record["final"]["feasible"]
    assert_close(np.array(record["final"]["x"]), seed.fallback, 0.0, "the fallback seed grasp")
    assert record["final"]["quality"] == pytest.approx(fallback.quality, abs=1e-12)


@pytest.mark.parametrize("coordinates, bound", [("grasp_centre", 0.07), ("object", None)])
def test_the_census_is_bounded_by_the_grasp_centred_palm_cube(tmp_path, monkeypatch,
                                                              coordinates, bound):
    import pinograsp.seed as seed_module

    seen = {}
    real = seed_module.census_seed_grasp

    def spy(evaluator, rng, max_poses, census_poses, max_palm_offset):
        seen.update(census_poses=census_poses, max_palm_offset=max_palm_offset)
        return real(evaluator, rng, max_poses, census_poses, max_palm_offset)

    monkeypatch.setattr(seed_module, "census_seed_grasp", spy)
    assert run_set(CONFIGS / "default.yaml", tmp_path / "o", "seed_grasp.method=census",
                   "seed_grasp.census_poses=50", "optimizer.max_evaluations=42",
                   f"optimizer.palm_coordinates={coordinates}",
                   "optimizer.palm_offset_range=0.07", "validation.enabled=false") == 0
    assert seen == {"census_poses": 50, "max_palm_offset": bound}


@pytest.mark.parametrize("coordinates, bound, racing", [
    ("grasp_centre", 0.07, ("seed_grasp.rival=true", True, 0)),
    ("object", None, ("seed_grasp.rival_sets=3", False, 3))])
def test_the_contacts_first_settings_reach_the_seed_search(tmp_path, monkeypatch, coordinates,
                                                          bound, racing):
    import pinograsp.seed as seed_module

    seen = {}

    def spy(evaluator, rng, max_poses, contact_sets, assignments, max_palm_offset,
            hand_free_evaluations, fit_evaluations, repairable_violation, alternatives,
            hand_free, fit, near_feasible, near_valid, rival, rival_sets, draws):
        seen.update(valid=near_valid, rival=rival, rival_sets=rival_sets, draws=draws,
                    contact_sets=contact_sets, assignments=assignments,
                    max_palm_offset=max_palm_offset, hand_free=hand_free_evaluations,
                    fit=fit_evaluations, repairable=repairable_violation,
                    alternatives=alternatives, search=hand_free, fitting=fit, near=near_feasible)
        return seed_module.approach_seed_grasp(evaluator, rng, max_poses)  # the search's cost

    monkeypatch.setattr(seed_module, "contacts_first_seed_grasp", spy)
    assert run_set(CONFIGS / "default.yaml", tmp_path / "o", "seed_grasp.method=contacts_first",
                   "seed_grasp.contact_sets=2", "seed_grasp.assignments=3",
                   "seed_grasp.hand_free_evaluations=99", "seed_grasp.fit_evaluations=77",
                   "seed_grasp.repairable_violation=0.004", "seed_grasp.alternatives=5",
                   "seed_grasp.hand_free_samples=33", "seed_grasp.hand_free_climbs=3",
                   "seed_grasp.hand_free_climb_evaluations=44", "seed_grasp.hand_free_sigma=0.02",
                   "seed_grasp.hand_free_patches=30", "seed_grasp.hand_free_polished=7",
                   "seed_grasp.fit_prefits=9",
                   "seed_grasp.fit_prefit_evaluations=55", "seed_grasp.fit_tips=true",
                   "seed_grasp.fit_mirrors=false", "seed_grasp.fit_mirror_climb=66",
                   "seed_grasp.near_feasible=0.0003", "seed_grasp.near_valid=true",
                   "seed_grasp.draws=3", racing[0],
                   "optimizer.max_evaluations=42", f"optimizer.palm_coordinates={coordinates}",
                   "optimizer.palm_offset_range=0.07", "validation.enabled=false") == 0
    assert seen == {"contact_sets": 2, "assignments": 3, "max_palm_offset": bound,
                    "hand_free": 99, "fit": 77, "repairable": 0.004, "alternatives": 5,
                    "search": {"samples": 33, "climbs": 3, "climb_evaluations": 44,
                                "sigma": 0.02, "patches": 30.0, "polished": 7},
                    "fitting": {"prefits": 9, "prefit_evaluations": 55, "tips": True,
                                "mirrors": False, "mirror_climb": 66},
                    "near": 0.0003, "valid": True, "rival": racing[1],
                    "rival_sets": racing[2], "draws": 3}


def test_the_search_gets_the_start_its_alternatives_and_the_fallback_in_order(tmp_path,
                                                                            monkeypatch):
    import pinograsp.experiments as experiments
    import pinograsp.seed as seed_module

    made = {}

    def spy_seed(evaluator, rng, max_poses, *args, **kwargs):
        approach = seed_module.approach_seed_grasp(evaluator, rng, max_poses)
        others = np.stack([approach.x * 0.99, approach.x * 0.98])
        made["seed"] = seed_module.SeedResult(approach.x * 0.97, approach.result, 1, 1,
                                              fallback=approach.x, alternatives=others,
                                              rival=approach.x * 0.96)
        return made["seed"]

    real_run_method = experiments.run_method

    def spy_run_method(problem, settings, rng):
        made["seeds"], made["rival"] = problem.seeds, problem.rival
        return real_run_method(problem, settings, rng)

    monkeypatch.setattr(seed_module, "contacts_first_seed_grasp", spy_seed)
    monkeypatch.setattr(experiments, "run_method", spy_run_method)
    assert run_set(CONFIGS / "default.yaml", tmp_path / "o", "seed_grasp.method=contacts_first",
                   "optimizer.max_evaluations=42", "validation.enabled=false") == 0
    seed = made["seed"]
    assert np.array_equal(made["seeds"], np.stack([seed.x, *seed.alternatives, seed.fallback]))
    assert np.array_equal(made["rival"], seed.rival)  # the seed grasp's rival, raced by cmaes
