"""Run configurations: defaults, --set overrides, and errors that name the key."""

from __future__ import annotations

import pytest

from pinograsp.config import load_run_config, set_override, validate_run_config
from pinograsp.errors import ConfigError, MissingFileError


def test_defaults_are_filled():
    c = validate_run_config({})
    assert c.hand.name == "dlr_hit2" and c.object.name == "parallelepiped"
    assert c.contact.mu == 0.4 and c.contact.num_edges == 8 and c.contact.torque_scale is None
    assert c.optimizer.max_evaluations == 10_000 and c.optimizer.swarm_size == 42
    assert (c.optimizer.c1, c.optimizer.c2) == (0.5, 0.5)
    assert (c.optimizer.inertia_start, c.optimizer.inertia_end) == (0.9, 0.4)
    assert c.objective.kind == "weighted" and c.chart.kind == "auto"


def test_unknown_top_level_key_lists_valid_ones():
    with pytest.raises(ConfigError) as err:
        validate_run_config({"optimiser": {"method": "pso"}})
    msg = str(err.value)
    assert msg.startswith(
        "unknown key 'optimiser' in the run configuration; valid keys: chart, contact,"
    )
    assert "optimizer" in msg


def test_unknown_nested_key_names_its_section():
    with pytest.raises(
        ConfigError, match=r"unknown key 'max_evals' in 'optimizer'; valid keys: c1, c2,"
    ):
        validate_run_config({"optimizer": {"max_evals": 100}})


def test_wrong_type_and_value():
    with pytest.raises(
        ConfigError, match=r"optimizer.max_evaluations: Input should be a valid integer"
    ):
        validate_run_config({"optimizer": {"max_evaluations": "many"}})
    with pytest.raises(
        ConfigError,
        match=r"objective.kind: Input should be 'paper', 'paper_rescaled', 'weighted' or 'terms'",
    ):
        validate_run_config({"objective": {"kind": "best"}})
    with pytest.raises(
        ConfigError, match=r"contact.mu: Input should be greater than or equal to 0"
    ):
        validate_run_config({"contact": {"mu": -1}})


def test_hand_and_object_sources():
    with pytest.raises(ConfigError, match="give hand.name or hand.urdf"):
        validate_run_config({"hand": {"name": "dlr_hit2", "urdf": "x.urdf"}})
    with pytest.raises(ConfigError, match="give object.name or object.path"):
        validate_run_config({"object": {"name": "duck", "path": "duck.stl"}})
    c = validate_run_config({"object": {"path": "mug.stl", "scale": 0.001}})
    assert c.object.name is None and c.object.scale == 0.001


def test_set_overrides_parse_yaml():
    data = {"optimizer": {"max_evaluations": 10}}
    set_override(data, "optimizer.max_evaluations=2000")
    set_override(data, "objective.kind=paper")
    set_override(data, "contact.torque_scale=null")
    set_override(data, "seeds=[0,1,2]")
    assert data == {
        "optimizer": {"max_evaluations": 2000},
        "objective": {"kind": "paper"},
        "contact": {"torque_scale": None},
        "seeds": [0, 1, 2],
    }
    with pytest.raises(ConfigError, match="expects key.path=value"):
        set_override(data, "optimizer.max_evaluations")


def test_load_from_file_with_overrides(tmp_path):
    path = tmp_path / "run.yaml"
    path.write_text("name: t\noptimizer: {max_evaluations: 50, swarm_size: 10}\n")
    c, base = load_run_config(path, ["optimizer.swarm_size=5", "seed=3"])
    assert (c.name, c.seed, c.optimizer.swarm_size, c.optimizer.max_evaluations) == ("t", 3, 5, 50)
    assert base == tmp_path
    with pytest.raises(MissingFileError, match="configuration file not found"):
        load_run_config(tmp_path / "absent.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("optimizer: [1, 2\n")
    with pytest.raises(ConfigError, match="cannot parse"):
        load_run_config(bad)


def test_shipped_configs_validate():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "configs"
    for name in ("paper_parallelepiped.yaml", "paper_duck.yaml", "default.yaml"):
        c, _ = load_run_config(root / name)
        assert c.optimizer.max_evaluations == 10_000
    paper, _ = load_run_config(root / "paper_parallelepiped.yaml")
    assert (paper.chart.kind, paper.objective.kind) == ("disc", "paper")


def test_every_shipped_configuration_validates():
    """Each file of configs/ loads: a run configuration, or a study whose every run validates
    (a study configuration whose keys went stale would fail only when someone ran it)."""
    from pathlib import Path

    import yaml

    from pinograsp.studies import expand_runs, load_study_config

    root = Path(__file__).resolve().parents[1] / "configs"
    files = sorted(root.glob("*.yaml"))
    assert len(files) > 40
    studies = 0
    for path in files:
        data = yaml.safe_load(path.read_text())
        if "methods" in data or "seeds" in data:
            study, base_dir = load_study_config(path)
            assert expand_runs(study, base_dir), path.name
            studies += 1
        else:
            load_run_config(path)
    assert studies > 20


def test_set_source_replaces_the_other_source():
    data = {"object": {"name": "parallelepiped"}, "hand": {"name": "dlr_hit2"}}
    set_override(data, "object.path=mug.stl")
    set_override(data, "hand.metadata=my_hand.yaml")
    assert data == {"object": {"path": "mug.stl"}, "hand": {"metadata": "my_hand.yaml"}}
    c = validate_run_config(data)
    assert c.object.path == "mug.stl" and c.hand.name is None


def test_a_rival_start_needs_contacts_first_and_cmaes_without_polish():
    with pytest.raises(ConfigError, match="seed_grasp.rival is a contacts_first start's rival"):
        validate_run_config({"seed_grasp": {"method": "approach", "rival": True},
                             "optimizer": {"method": "cmaes"}})
    with pytest.raises(ConfigError, match="seed_grasp.rival needs optimizer.method cmaes"):
        validate_run_config({"seed_grasp": {"method": "contacts_first", "rival": True},
                             "optimizer": {"method": "pso"}})
    with pytest.raises(ConfigError, match="rival with optimizer.palm_polish is not built"):
        validate_run_config({"seed_grasp": {"method": "contacts_first", "rival": True},
                             "optimizer": {"method": "cmaes", "palm_polish": 500}})
    c = validate_run_config({"seed_grasp": {"method": "contacts_first", "rival": True},
                             "optimizer": {"method": "cmaes"}})
    assert c.seed_grasp.rival


def test_draws_need_a_contacts_first_start_and_one_draw_at_least():
    with pytest.raises(ConfigError, match="seed_grasp.draws repeats a contacts_first start's"):
        validate_run_config({"seed_grasp": {"method": "approach", "draws": 2}})
    with pytest.raises(ConfigError, match="draws: Input should be greater than or equal to 1"):
        validate_run_config({"seed_grasp": {"method": "contacts_first", "draws": 0}})
    assert validate_run_config({"seed_grasp": {"method": "contacts_first", "draws": 3}}
                               ).seed_grasp.draws == 3
    assert validate_run_config({}).seed_grasp.draws == 1


def test_near_valid_needs_near_feasible():
    with pytest.raises(ConfigError, match="near_valid widens near_feasible's rule, which is off"):
        validate_run_config({"seed_grasp": {"near_valid": True}})
    c = validate_run_config({"seed_grasp": {"near_valid": True, "near_feasible": 0.0}})
    assert c.seed_grasp.near_valid and c.seed_grasp.near_feasible == 0.0
    with pytest.raises(ConfigError, match="near_feasible: Input should be greater than or equal"):
        validate_run_config({"seed_grasp": {"near_feasible": -1e-3}})


def test_the_further_grasps_budget_must_hold_the_runs_search():
    """output.grasp_search is each further grasp's search budget (pinograsp.further_grasps):
    with grasps > 1, too small for the run's method is refused, naming it; unchecked (unused)
    with one grasp or at 0."""
    with pytest.raises(ConfigError, match="output.grasp_search = 41 is too small"):
        validate_run_config({"output": {"grasps": 3, "grasp_search": 41},
                             "optimizer": {"method": "cmaes", "swarm_size": 42}})
    for output in ({"grasps": 3, "grasp_search": 42}, {"grasps": 1, "grasp_search": 41},
                   {"grasps": 3, "grasp_search": 0}):
        c = validate_run_config({"output": output, "optimizer": {"method": "cmaes"}})
        assert c.output.grasp_search == output["grasp_search"]
    assert validate_run_config({}).output.grasp_search == 1500


def test_rival_sets_need_contacts_first_and_cmaes_without_polish_and_no_rival():
    first = {"method": "contacts_first", "rival_sets": 3}
    with pytest.raises(ConfigError, match="seed_grasp.rival_sets races a contacts_first"):
        validate_run_config({"seed_grasp": {"method": "approach", "rival_sets": 3}})
    with pytest.raises(ConfigError, match="seed_grasp.rival and rival_sets both"):
        validate_run_config({"seed_grasp": {**first, "rival": True}})
    with pytest.raises(ConfigError, match="seed_grasp.rival_sets needs optimizer.method cmaes"):
        validate_run_config({"seed_grasp": first, "optimizer": {"method": "pso"}})
    with pytest.raises(ConfigError, match="rival_sets with optimizer.palm_polish is not built"):
        validate_run_config({"seed_grasp": first,
                             "optimizer": {"method": "cmaes", "palm_polish": 500}})
    with pytest.raises(ConfigError, match="rival_sets"):
        validate_run_config({"seed_grasp": {**first, "rival_sets": -1}})
    c = validate_run_config({"seed_grasp": first, "optimizer": {"method": "cmaes"}})
    assert c.seed_grasp.rival_sets == 3


def test_the_default_starts_from_the_sharpest_practically_valid_contact_set():
    """configs/default.yaml (session 25, docs/best_known.md): the start is the sharpest set's
    candidate among those feasible, geometrically valid, or within 20 um of it."""
    from pathlib import Path

    configs = Path(__file__).resolve().parents[1] / "configs"
    config, _ = load_run_config(configs / "default.yaml")
    assert config.seed_grasp.near_feasible == 2e-5 and config.seed_grasp.near_valid
    paper, _ = load_run_config(configs / "paper_parallelepiped.yaml")
    assert paper.seed_grasp.near_feasible is None and not paper.seed_grasp.near_valid
