"""A validated configuration -> the hand, the object, the chart and the evaluator of a run."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .charts import Chart, make_chart
from .config import RunConfig
from .errors import ConfigError
from .evaluation import GraspEvaluator, Tolerances
from .hand_loading import load_hand
from .hands import Hand
from .objects import GraspObject, load_object


@dataclass
class RunSetup:
    """Everything a run needs, built from a configuration."""

    config: RunConfig
    hand: Hand
    object: GraspObject
    chart: Chart
    evaluator: GraspEvaluator


def resolve_path(base_dir: Path, path: str) -> Path:
    """A relative path is tried against the current directory (where ``--set`` values come
    from), then against the configuration file's directory."""
    p = Path(path).expanduser()
    if p.is_absolute() or p.exists():
        return p
    return base_dir / p


def load_hand_and_object(
    config: RunConfig, base_dir: Path | None = None
) -> tuple[Hand, GraspObject]:
    """The hand and the object a configuration names."""
    base_dir = base_dir or Path.cwd()
    h = config.hand
    if h.name is not None:
        hand = load_hand(h.name)
    else:
        hand = load_hand(
            urdf=resolve_path(base_dir, h.urdf) if h.urdf else None,
            metadata=resolve_path(base_dir, h.metadata),
        )
    o = config.object
    obj = load_object(o.name if o.name is not None else resolve_path(base_dir, o.path), scale=o.scale)
    return hand, obj


def contact_model_from_config(config: RunConfig):
    """The :class:`~pinograsp.contact_models.ContactModel` of ``config.contact``."""
    return config.contact.make_model()


def check_force_closure_possible(config: RunConfig, hand: Hand) -> None:
    """Refuse contact settings under which no grasp of this hand can be force closure.

    Frictionless contacts (mu = 0) push only along their normals: positively spanning the six
    wrench dimensions takes at least seven of them (``docs/robustness.md``).
    """
    fingers = len(hand.fingers)
    if config.contact.mu == 0 and fingers < 7:
        raise ConfigError(
            f"contact.mu = 0 (frictionless) needs at least 7 contacts for force closure, and "
            f"{hand.name} has {fingers} fingers: no grasp could be feasible; set contact.mu > 0"
        )


def build_setup(config: RunConfig, base_dir: Path | None = None) -> RunSetup:
    """Load hand, object and chart and build the evaluator for a configuration."""
    base_dir = base_dir or Path.cwd()
    hand, obj = load_hand_and_object(config, base_dir)
    check_force_closure_possible(config, hand)
    chart = make_chart(config.chart.kind, obj, **config.chart.options())
    objective = config.objective.build()
    f = config.feasibility
    planner = None
    if f.squeeze:
        from .sim.validator import planner_from_config

        planner = planner_from_config(config, hand, obj)
    evaluator = GraspEvaluator(
        hand,
        obj,
        chart,
        objective=objective,
        contact_model=contact_model_from_config(config),
        torque_scale=config.contact.torque_scale,
        tolerances=Tolerances(
            f.contact_tolerance,
            f.penetration_tolerance,
            f.finger_collisions,
            f.link_clearance,
            f.force_closure_tolerance,
            f.check_unreachable,
            f.grade_force_closure,
        ),
        palm_range=config.optimizer.palm_range,
        threads=config.threads,
        planner=planner,
        epsilon_solver=config.objective.epsilon_solver,
    )
    return RunSetup(config, hand, obj, chart, evaluator)
