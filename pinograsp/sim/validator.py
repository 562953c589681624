"""Validation of grasps in MuJoCo: a scene built once per hand and object, then any grasp.

``GraspValidator(hand, obj, mu, ...)`` decomposes the object (cached on disk), compiles the
scene and plans and simulates grasps given by joint positions, palm pose and contacts.
:func:`validator_for` keeps one validator per (hand, object, settings) in a process, so a
study's worker builds each scene once.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..hands import Hand
from ..objects import GraspObject
from ..plan import GraspPlan, GraspPlanner, SqueezeSettings
from ..spatial import PalmPose
from .decomposition import convex_pieces, object_inertia
from .mjcf import SceneSettings, build_scene
from .protocol import ProtocolSettings, ValidationResult, simulate_grasp


@dataclass(frozen=True)
class ValidatorSettings:
    """Everything the validation of a grasp depends on (see :mod:`pinograsp.config`)."""

    scene: SceneSettings = field(default_factory=SceneSettings)
    protocol: ProtocolSettings = field(default_factory=ProtocolSettings)
    squeeze: SqueezeSettings = field(default_factory=SqueezeSettings)
    decomposition: str = "auto"
    decomposition_threshold: float = 0.05


def joint_stiffness_vector(hand: Hand, scene: SceneSettings) -> np.ndarray:
    """(nv,) [N m/rad] the servo stiffness of each independent coordinate."""
    return np.array([scene.joint_stiffness(name) for name in hand.joint_names])


class GraspValidator:
    """Plans and simulates grasps of one object by one hand."""

    def __init__(self, hand: Hand, obj: GraspObject, settings: ValidatorSettings | None = None):
        self.hand, self.object = hand, obj
        self.settings = settings or ValidatorSettings()
        s = self.settings
        self.pieces = convex_pieces(obj, s.decomposition, s.decomposition_threshold)
        self.scene = build_scene(
            hand, self.pieces, object_inertia(obj, s.scene.object_mass), s.scene
        )
        self.planner = GraspPlanner(
            hand, obj, s.scene.friction, joint_stiffness_vector(hand, s.scene), s.squeeze
        )

    def plan(self, q, palm: PalmPose, points, normals) -> GraspPlan:
        return self.planner.plan(q, palm, points, normals)

    def simulate(self, palm: PalmPose, plan: GraspPlan) -> ValidationResult:
        return simulate_grasp(self.scene, palm, plan, self.settings.protocol)

    def validate(self, q, palm: PalmPose, points, normals) -> tuple[GraspPlan, ValidationResult]:
        """Plan the grasp, then run the protocol on the plan."""
        plan = self.plan(q, palm, points, normals)
        return plan, self.simulate(palm, plan)


_CACHE: dict[tuple, GraspValidator] = {}


def validator_for(
    hand: Hand, obj: GraspObject, settings: ValidatorSettings | None = None
) -> GraspValidator:
    """A validator, reused within the process for the same hand, object and settings."""
    settings = settings or ValidatorSettings()
    key = (
        hand.name,
        str(hand.urdf_path),
        obj.name,
        obj.source,
        obj.scale,
        len(obj.faces),
        repr(settings),
    )
    if key not in _CACHE:
        if len(_CACHE) > 8:
            _CACHE.clear()
        _CACHE[key] = GraspValidator(hand, obj, settings)
    return _CACHE[key]


def settings_from_config(config) -> ValidatorSettings:
    """The :class:`ValidatorSettings` of a :class:`~pinograsp.config.RunConfig`."""
    v, sq = config.validation, config.squeeze
    stiffness = dict(sq.stiffness) if isinstance(sq.stiffness, dict) else float(sq.stiffness)
    return ValidatorSettings(
        scene=SceneSettings(
            stiffness=stiffness,
            default_stiffness=sq.default_stiffness,
            damping_ratio=v.damping_ratio,
            friction=config.contact.mu if v.friction is None else v.friction,
            torsional_friction=config.contact.make_model().simulated_torsional_friction(),
            object_mass=v.object_mass,
            timestep=v.timestep,
            contact_solref=tuple(v.contact_solref),
            contact_solimp=tuple(v.contact_solimp),
        ),
        protocol=ProtocolSettings(
            approach_time=v.approach_time,
            squeeze_time=v.squeeze_time,
            settle_time=v.settle_time,
            force_time=v.force_time,
            force_scale=v.force_scale,
            translation_threshold=v.translation_threshold,
            rotation_threshold=v.rotation_threshold,
        ),
        squeeze=SqueezeSettings(
            normal_force=sq.normal_force,
            cone_margin=sq.cone_margin,
            num_edges=config.contact.num_edges,
            pregrasp_clearance=sq.pregrasp_clearance,
            test_force=v.force_scale * v.object_mass * 9.81 if sq.resist_test_loads else 0.0,
            max_rotation_deg=sq.max_rotation_deg,
        ),
        decomposition=v.decomposition,
        decomposition_threshold=v.decomposition_threshold,
    )


def planner_from_config(config, hand: Hand, obj: GraspObject) -> GraspPlanner:
    """The :class:`~pinograsp.plan.GraspPlanner` of a run configuration (its squeeze and
    validation sections)."""
    settings = settings_from_config(config)
    return GraspPlanner(
        hand, obj, config.contact.mu, joint_stiffness_vector(hand, settings.scene), settings.squeeze
    )
