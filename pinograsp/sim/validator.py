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
