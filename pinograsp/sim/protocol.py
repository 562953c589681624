"""The validation protocol: pre-grasp -> grasp -> squeeze, settle, then six external-force tests.

As in DexGraspBench (the BODex benchmark): the joint servos' targets move linearly from the
pre-grasp to the grasp, then from the grasp to the squeeze, and are held while the scene settles.
That state is the start of six separate tests: a constant force of ``force_scale`` times the
object's weight pushes the object's COM along +x, -x, +y, -y, +z, -z (object frame, gravity off)
for ``force_time``. A direction fails when the object ends more than ``translation_threshold``
[m] or ``rotation_threshold`` [deg] away from where it started (the grasp's pose, relative to the
welded palm); each test stops at its first failing check (every 0.1 s). The grasp *holds* when
all six directions do. Deterministic: MuJoCo is, and every test starts from the same saved state.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import mujoco
import numpy as np

from ..plan import GraspPlan
from ..spatial import PalmPose
from .mjcf import SimScene

DIRECTIONS = {
    "+x": (1.0, 0.0, 0.0),
    "-x": (-1.0, 0.0, 0.0),
    "+y": (0.0, 1.0, 0.0),
    "-y": (0.0, -1.0, 0.0),
    "+z": (0.0, 0.0, 1.0),
    "-z": (0.0, 0.0, -1.0),
}


@dataclass(frozen=True)
class ProtocolSettings:
    """Durations [s] and thresholds of the protocol (DexGraspBench's defaults)."""

    approach_time: float = 0.2
    squeeze_time: float = 0.2
    settle_time: float = 0.2
    force_time: float = 1.0
    check_every: float = 0.1
    force_scale: float = 10.0
    gravity: float = 9.81
    translation_threshold: float = 0.05
    rotation_threshold: float = 15.0


@dataclass
class DirectionResult:
    direction: str
    displacement_m: float
    rotation_deg: float
    holds: bool


@dataclass
class ValidationResult:
    """What the simulation of one grasp showed.

    Attributes:
        holds: all six directions hold.
        directions: one :class:`DirectionResult` per direction.
        settle_displacement_m, settle_rotation_deg: the object's move from the grasp pose
            during the pre-grasp, grasp, squeeze and settle (before any external force).
        contact_forces_n: finger name -> normal force [N] on the object, averaged over the
            second half of the settle.
        fingers_in_contact: fingers whose average force there exceeds 0.05 N.
        penetration_m: the deepest hand-object penetration over that time [m].
        initial_penetration_m: the deepest at the grasp configuration, before any motion.
        plan_status: the plan's status (``ok`` or ``no_squeeze``).
        wall_time_s: simulation time.
    """

    holds: bool
    directions: list[DirectionResult]
    settle_displacement_m: float
    settle_rotation_deg: float
    contact_forces_n: dict[str, float]
    fingers_in_contact: int
    penetration_m: float
    initial_penetration_m: float
    plan_status: str
    wall_time_s: float = 0.0
    settings: dict = field(default_factory=dict)

    @property
    def directions_held(self) -> int:
        return sum(d.holds for d in self.directions)

    def summary(self) -> str:
        return f"holds in {self.directions_held}/{len(self.directions)} directions"

    def to_dict(self) -> dict:
        out = asdict(self)
        out["directions_held"] = self.directions_held
        return out


def _object_pose(scene: SimScene, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    a = scene.object_qpos
    return data.qpos[a : a + 3].copy(), data.qpos[a + 3 : a + 7].copy()


def _pose_change(p0, q0, p1, q1) -> tuple[float, float]:
    """Translation [m] and rotation angle [deg] between two poses (quaternions wxyz)."""
    dot = abs(float(np.dot(q0, q1)) / (np.linalg.norm(q0) * np.linalg.norm(q1)))
    angle = 2.0 * np.degrees(np.arccos(min(1.0, dot)))
    return float(np.linalg.norm(p1 - p0)), float(angle)


def _contacts(scene: SimScene, data: mujoco.MjData) -> tuple[dict[str, float], float, int]:
    """Normal force per finger [N], deepest penetration [m] and fingers touching."""
    names = [f.name for f in scene.hand.fingers]
    forces = dict.fromkeys(names, 0.0)
    deepest = 0.0
    obj_geoms = set(scene.object_geoms.tolist())
    wrench = np.zeros(6)
    for k in range(data.ncon):
        c = data.contact[k]
        g1, g2 = int(c.geom1), int(c.geom2)
        hand_geom = g1 if g2 in obj_geoms else g2 if g1 in obj_geoms else None
        if hand_geom is None or hand_geom in obj_geoms:
            continue
        deepest = max(deepest, -float(c.dist))
        mujoco.mj_contactForce(scene.model, data, k, wrench)
        finger = scene.finger_of_geom.get(hand_geom, -1)
        if finger >= 0:
            forces[names[finger]] += float(wrench[0])
    touching = sum(1 for v in forces.values() if v > 1e-6)
    return forces, deepest, touching


def _drive(scene: SimScene, data, ctrl0: np.ndarray, ctrl1: np.ndarray, duration: float) -> None:
    """Move the servo targets linearly from ctrl0 to ctrl1 over ``duration``."""
    steps = max(1, int(round(duration / scene.model.opt.timestep)))
    for s in range(1, steps + 1):
        data.ctrl[:] = ctrl0 + (ctrl1 - ctrl0) * (s / steps)
        mujoco.mj_step(scene.model, data)


def simulate_grasp(
    scene: SimScene,
    palm: PalmPose,
    plan: GraspPlan,
    settings: ProtocolSettings | None = None,
) -> ValidationResult:
    """Run the protocol on one planned grasp (the scene's palm is moved to ``palm``)."""
    settings = settings or ProtocolSettings()
    start = time.perf_counter()
    model = scene.model
    scene.set_palm(palm)
    data = mujoco.MjData(model)
    act = scene.actuator_q

    # the grasp configuration, for the initial penetration
    data.qpos[:] = scene.hand_qpos(plan.grasp)
    a = scene.object_qpos
    data.qpos[a : a + 7] = [0, 0, 0, 1, 0, 0, 0]
    mujoco.mj_forward(model, data)
    initial_penetration = _contacts(scene, data)[1]
    p_ref, q_ref = _object_pose(scene, data)

    # pre-grasp -> grasp -> squeeze -> settle
    mujoco.mj_resetData(model, data)
    data.qpos[:] = scene.hand_qpos(plan.pregrasp)
    data.qpos[a : a + 7] = [0, 0, 0, 1, 0, 0, 0]
    data.ctrl[:] = plan.pregrasp[act]
    mujoco.mj_forward(model, data)
    _drive(scene, data, plan.pregrasp[act], plan.grasp[act], settings.approach_time)
    _drive(scene, data, plan.grasp[act], plan.squeeze[act], settings.squeeze_time)
    # settle; the contact forces are averaged over its second half (contacts chatter)
    settle_steps = max(2, int(round(settings.settle_time / model.opt.timestep)))
    names = [f.name for f in scene.hand.fingers]
    sums, penetration, samples = dict.fromkeys(names, 0.0), 0.0, 0
    data.ctrl[:] = plan.squeeze[act]
    for step in range(settle_steps):
        mujoco.mj_step(model, data)
        if step >= settle_steps // 2:
            now, deepest, _ = _contacts(scene, data)
            for name in names:
                sums[name] += now[name]
            penetration, samples = max(penetration, deepest), samples + 1
    forces = {name: sums[name] / samples for name in names}
    touching = sum(1 for v in forces.values() if v > 0.05)
    p_set, q_set = _object_pose(scene, data)
    settle_dx, settle_da = _pose_change(p_ref, q_ref, p_set, q_set)

    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    saved = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, saved, spec)
    magnitude = settings.force_scale * float(model.body_mass[scene.object_body]) * settings.gravity
    per_check = max(1, int(round(settings.check_every / model.opt.timestep)))
    checks = max(1, int(round(settings.force_time / settings.check_every)))
    results = []
    for name, direction in DIRECTIONS.items():
        mujoco.mj_setState(model, data, saved, spec)
        data.xfrc_applied[:] = 0.0
        data.xfrc_applied[scene.object_body, :3] = magnitude * np.asarray(direction)
        dx, da = settle_dx, settle_da
        holds = dx < settings.translation_threshold and da < settings.rotation_threshold
        for _ in range(checks):
            if not holds:
                break
            for _ in range(per_check):
                mujoco.mj_step(model, data)
            dx, da = _pose_change(p_ref, q_ref, *_object_pose(scene, data))
            holds = dx < settings.translation_threshold and da < settings.rotation_threshold
        results.append(DirectionResult(name, dx, da, bool(holds)))
    data.xfrc_applied[:] = 0.0
    return ValidationResult(
        holds=all(r.holds for r in results),
        directions=results,
        settle_displacement_m=settle_dx,
        settle_rotation_deg=settle_da,
        contact_forces_n=forces,
        fingers_in_contact=touching,
        penetration_m=penetration,
        initial_penetration_m=initial_penetration,
        plan_status=plan.status,
        wall_time_s=time.perf_counter() - start,
        settings=asdict(settings),
    )
