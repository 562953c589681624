"""Helper processes share a run's batches (pinograsp.evaluation_pool): the same results as one
process, bit for bit, and nothing lost when a helper fails."""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import numpy as np
import pytest
from conftest import QUICK_SEED_STAGE

from pinograsp.config import load_run_config
from pinograsp.evaluation_pool import EvaluationHelper, helpers_for, split_batch
from pinograsp.experiments import run
from pinograsp.setup import build_setup

ROOT = Path(__file__).resolve().parents[1]


def _config(name: str, *overrides: str):
    return load_run_config(
        ROOT / "configs" / name,
        ["validation.enabled=false", "output.figures=false", *overrides],
    )


def _ready_helpers(config, base, reserve: bool = True) -> list[EvaluationHelper]:
    helpers = helpers_for(2, config.model_dump(), str(base), reserve=reserve)
    assert helpers and helpers[0].wait_ready(60), "the helper process did not start"
    return helpers


def _one_helper(config, base) -> EvaluationHelper:
    """A helper of its own (not from the shared list), set up for the run and ready."""
    helper = EvaluationHelper()
    helper.configure(config.model_dump(), str(base))
    assert helper.wait_ready(60), "the helper process did not start"
    return helper


def _without_execution(record: dict) -> dict:
    record = json.loads(json.dumps(record))
    for key in ("wall_time_s", "optimizer_wall_time_s", "timings"):
        record.pop(key)
    return record


@pytest.mark.parametrize(
    "name, evaluations", [("paper_parallelepiped.yaml", 2000), ("default.yaml", 800)]
)
def test_two_workers_give_the_same_result_json_as_one(tmp_path, name, evaluations):
    """The paper's configuration and the default (CMA-ES, squeeze): result.json equal key by
    key with 1 and 2 workers, and the helper really scored part of the batches."""
    records = {}
    for workers in (1, 2):
        quick = QUICK_SEED_STAGE if name == "default.yaml" else []
        config, base = _config(name, f"optimizer.max_evaluations={evaluations}",
                               f"workers={workers}", *quick)
        if workers == 2:
            _ready_helpers(config, base, reserve=False)  # started ahead, free for the run
        records[workers] = run(config, tmp_path / f"w{workers}", base).record.to_dict()
    split = records[2]["timings"]["workers"]
    assert split["processes"] == 2 and split["helper_candidates"] > 0, split
    assert not split["helper_failures"]
    assert records[1]["timings"]["workers"]["helper_candidates"] == 0
    if name == "default.yaml":  # the seed stage's climbs and fits were shared too
        assert split["helper_jobs"] > 0 and records[1]["timings"]["workers"]["helper_jobs"] == 0
    assert _without_execution(records[1]) == _without_execution(records[2])


@pytest.fixture(scope="module")
def default_setup():
    config, base = _config("default.yaml")
    return config, base, build_setup(config, base).evaluator


def _candidates(evaluator, n: int = 42) -> np.ndarray:
    """Candidates around an approach seed: a mix of feasible and infeasible ones."""
    from pinograsp.seed import find_seed_grasp

    seed = find_seed_grasp(evaluator, np.random.default_rng(0))
    rng = np.random.default_rng(1)
    span = evaluator.upper - evaluator.lower
    X = seed.x + rng.normal(size=(n, len(seed.x))) * 0.003 * span
    return np.clip(X, evaluator.lower, evaluator.upper)


def test_a_split_batch_equals_the_whole_and_keeps_its_order(default_setup):
    config, base, ev = default_setup
    X = _candidates(ev)
    ev.attach_helpers([])
    whole = ev.evaluate_batch(X)
    many = ev.evaluate_many(X)
    assert 0 < whole.feasible.sum() < len(X)  # both kinds in the batch
    ev.attach_helpers(_ready_helpers(config, base))
    split = ev.evaluate_batch(X)
    split_many = ev.evaluate_many(X)
    assert ev.helper_candidates == 2 * len(split_batch(len(X), 2)[1])
    for field in ("quality", "feasible", "epsilon", "condition_number", "violation"):
        np.testing.assert_array_equal(getattr(split, field), getattr(whole, field))
    for a, b in zip(many, split_many, strict=True):
        assert a.quality == b.quality and a.violations == b.violations
        np.testing.assert_array_equal(a.x, b.x)
    ev.detach_helpers()


def test_a_helper_that_dies_loses_nothing(default_setup):
    """Killed between two batches: the next batch is scored here, equal to the whole, and the
    failure is recorded (result.json's timings.workers)."""
    config, base, ev = default_setup
    X = _candidates(ev)
    ev.attach_helpers([])
    whole = ev.evaluate_batch(X)
    helper = _one_helper(config, base)
    ev.attach_helpers([helper])
    os.kill(helper._proc.pid, signal.SIGKILL)
    helper._proc.wait()
    after = ev.evaluate_batch(X)
    np.testing.assert_array_equal(after.quality, whole.quality)
    assert ev.helper_candidates == 0
    assert len(ev.helper_failures) == 1 and "exited" in ev.helper_failures[0]
    from pinograsp.experiments import _workers

    assert _workers(ev)["helper_failures"] == ev.helper_failures
    ev.detach_helpers()


def test_a_helper_set_up_for_another_run_is_not_used(default_setup):
    config, base, ev = default_setup
    other, _ = _config("default.yaml", "object.name=duck")
    helper = EvaluationHelper()
    helper.configure(other.model_dump(), str(base))
    assert helper.wait_ready(60)
    ev.attach_helpers([helper])
    X = _candidates(ev)
    ev.evaluate_batch(X)
    assert ev.helper_candidates == 0
    assert ev.helper_failures and "differs" in ev.helper_failures[0]
    assert not helper.alive
    ev.detach_helpers()


def test_a_helper_whose_setup_fails_says_why(default_setup):
    config, base, ev = default_setup
    broken = config.model_dump()
    broken["object"] = {"name": None, "path": "no/such/mesh.stl", "scale": 1.0}
    helper = EvaluationHelper()
    helper.configure(broken, str(base))
    assert not helper.wait_ready(60)
    assert helper.error and "mesh" in helper.error.lower()


def test_allegro_split_batches_equal_the_whole():
    """The numeric IK (Allegro) draws its restarts per target, so a split batch of random
    candidates (most of them out of reach: restarts and polish run) equals the whole."""
    config, base = _config("default.yaml", "hand.name=allegro_right")
    ev = build_setup(config, base).evaluator
    rng = np.random.default_rng(2)
    X = ev.lower + rng.random((24, ev.n_variables)) * (ev.upper - ev.lower)
    X[:, -6:-3] *= 0.3  # palms near the object: some fingers reach
    whole = ev.evaluate_batch(X)
    ev.attach_helpers(_ready_helpers(config, base))
    split = ev.evaluate_batch(X)
    assert ev.helper_candidates == 12
    np.testing.assert_array_equal(split.quality, whole.quality)
    np.testing.assert_array_equal(split.violation, whole.violation)
    ev.detach_helpers()


def test_an_interrupt_mid_batch_ends_the_helper_without_calling_it_a_failure(
    default_setup, monkeypatch
):
    """Ctrl-C while the helper scores its share: the helper, whose answer may still come, is
    ended and dropped (not recorded as a failure), the interrupt goes on, and the next batch is
    scored here."""
    from pinograsp.evaluation import GraspEvaluator
    from pinograsp.experiments import _workers

    config, base, ev = default_setup
    X = _candidates(ev)
    helper = _one_helper(config, base)
    ev.attach_helpers([helper])
    original = GraspEvaluator._run_local

    def interrupted(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(GraspEvaluator, "_run_local", interrupted)
    with pytest.raises(KeyboardInterrupt):
        ev.evaluate_batch(X)
    monkeypatch.setattr(GraspEvaluator, "_run_local", original)
    assert not helper.alive
    after = ev.evaluate_batch(X)
    assert len(after.quality) == len(X)
    assert _workers(ev) == {"processes": 2, "helper_candidates": 0, "helper_jobs": 0,
                            "helper_failures": []}
    ev.detach_helpers()


def test_a_helper_in_use_is_not_handed_to_another_evaluator():
    """Two evaluators at once (two threads' runs) get two helpers, never one shared pipe."""
    config, base = _config("default.yaml")
    first = helpers_for(2, config.model_dump(), str(base))
    second = helpers_for(2, config.model_dump(), str(base))
    assert first and second and first[0] is not second[0]
    for helper in first + second:
        helper.in_use = False


def _seed_stage_work(ev):
    """Hand-free climbs (on patches, as the default's last climbs) and palm fits: what the seed
    stage shares with a helper (pinograsp.evaluation_pool.SHARED_TASKS)."""
    from pinograsp.contacts_first import _fits
    from pinograsp.hand_free import climb_contact_sets, hand_free_epsilons
    from pinograsp.palm_fit import palm_fitter
    from pinograsp.seed import surface_samples

    F = ev.n_fingers
    starts = surface_samples(ev, np.random.default_rng(5), 40 * F).reshape(-1, F * ev.dim)
    eps = hand_free_epsilons(ev, starts)
    best = np.argsort(-eps)[:5]
    coords, climbed = climb_contact_sets(ev, starts[best], eps[best], np.random.default_rng(6),
                                         160, 8, 0.03, patches=60.0)
    s = ev.chart.map(coords.reshape(-1, ev.dim))
    targets = (s.points + ev.hand.fingertip_radius * s.normals).reshape(5, F, 3)
    fitter = palm_fitter(ev, 0.03, tips=True)
    fits = _fits(ev, fitter, np.random.default_rng(7), list(targets),
                 [np.array([0, 0, 0, 0.3, -0.2, 0.1])] * 5, 2, 120)
    rng = np.random.default_rng(7)  # the same fits one after the other, each drawing its own
    alone = [fitter.fit(t, rng, 2, 120, start=np.array([0, 0, 0, 0.3, -0.2, 0.1]))
             for t in targets]
    for fa, fb in zip(fits, alone, strict=True):
        assert fa.cost == fb.cost
        np.testing.assert_array_equal(fa.coordinates, fb.coordinates)
    return coords, climbed, fits


def _assert_same_work(a, b) -> None:
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    for fa, fb in zip(a[2], b[2], strict=True):
        assert fa.cost == fb.cost
        np.testing.assert_array_equal(fa.coordinates, fb.coordinates)
        np.testing.assert_array_equal(fa.position, fb.position)


def test_the_seed_stage_shared_with_a_helper_equals_one_process(default_setup):
    """Climbs split in two lockstep parts and fits split between the processes: the same
    numbers as one process, each part where the split puts it."""
    config, base, ev = default_setup
    ev.attach_helpers([])
    one = _seed_stage_work(ev)
    assert ev.helper_jobs == 0
    ev.attach_helpers(_ready_helpers(config, base))
    assert ev.sharing_processes() == 2
    threads = ev.threads
    two = _seed_stage_work(ev)
    assert ev.threads == threads  # one thread here only while the helper had the other core
    assert ev.helper_jobs == 1 + 2  # the second climb part; the fourth and fifth fits
    assert not ev.helper_failures
    _assert_same_work(one, two)
    ev.detach_helpers()


def test_a_helper_that_dies_mid_task_loses_nothing(default_setup):
    """Killed as soon as it is sent its share: that share is run here, with the same numbers,
    and the failure is recorded."""
    config, base, ev = default_setup
    ev.attach_helpers([])
    one = _seed_stage_work(ev)
    helper = _one_helper(config, base)
    ev.attach_helpers([helper])
    submit = helper.submit_task

    def submit_then_die(task, chunk):
        submit(task, chunk)
        os.kill(helper._proc.pid, signal.SIGKILL)
        helper._proc.wait()

    helper.submit_task = submit_then_die
    two = _seed_stage_work(ev)
    assert ev.helper_jobs == 0 and len(ev.helper_failures) == 1
    _assert_same_work(one, two)
    ev.detach_helpers()


def test_an_unknown_shared_task_is_refused(default_setup):
    from pinograsp.evaluation_pool import run_task

    with pytest.raises(ValueError, match="unknown shared task 'climb'.*hand_free_climbs"):
        run_task(default_setup[2], "climb", [])


def test_an_interrupt_mid_task_ends_the_helper_without_calling_it_a_failure(
    default_setup, monkeypatch
):
    """Ctrl-C while the helper runs its share of a task: it is ended and dropped, not recorded
    as a failure, and the interrupt goes on."""
    import pinograsp.evaluation_pool as pool

    config, base, ev = default_setup
    helper = _one_helper(config, base)
    ev.attach_helpers([helper])

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(pool, "run_task", interrupted)
    with pytest.raises(KeyboardInterrupt):
        _seed_stage_work(ev)
    assert not helper.alive and ev.helper_failures == [] and ev.sharing_processes() == 1
    ev.detach_helpers()
