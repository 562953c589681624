"""A MuJoCo model of a grasp scene, generated from a loaded :class:`~pinograsp.hands.Hand`.

The hand's kinematic tree is read off its Pinocchio model: one MuJoCo body per Pinocchio joint,
placed by the joint's placement in its parent, with a hinge (or slide) joint whose axis is
measured from the model itself (so unaligned revolute joints and mimic joints need no special
case). A Pinocchio mimic joint becomes a MuJoCo joint tied to its leader by a joint equality
(``q_mimic = scaling q_leader + offset``). Every independent joint has a position actuator with
the configured stiffness ``kp`` [N m/rad] and damping ``kv``, its force limited by the URDF's
effort limit where the model has one. The hand's collision shapes (pinograsp's, i.e. what the
evaluator checks) become geoms; a site marks each fingertip frame. The palm body is welded to the
world at the grasp's palm pose (the world frame is the object frame O).

The object is a free body whose inertia is the mesh's (uniform density, the configured mass) and
whose geoms are convex pieces (:mod:`pinograsp.sim.decomposition`): MuJoCo collides a mesh
through its convex hull, so a concave object has to be given as several convex meshes.

Hand geoms collide with object geoms only (hand-hand contacts are the evaluator's
``finger_collision`` check). Gravity is off. See ``docs/validation.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import mujoco
import numpy as np
import pinocchio as pin

from ..contact import DEFAULT_MU
from ..errors import HandModelError
from ..hands import Hand
from ..spatial import PalmPose

#: contype/conaffinity bits: hand geoms touch object geoms and nothing else
_HAND_BITS, _OBJECT_BITS = 1, 2


@dataclass(frozen=True)
class SceneSettings:
    """Physical parameters of the simulated scene.

    Attributes:
        stiffness: [N m/rad] position-actuator gain of every independent joint, or a mapping
            joint name -> gain (joints not named take ``default_stiffness``).
        default_stiffness: [N m/rad] gain of a joint a mapping leaves out.
        damping_ratio: actuator damping kv = damping_ratio * kp [N m s/rad].
        friction: sliding friction coefficient of hand-object contacts.
        torsional_friction: [m] torsional friction of those contacts (the soft-finger model's
            gamma: |moment about the normal| <= gamma * normal force); 0 gives MuJoCo's
            point contact with friction (condim 3), > 0 condim 4.
        object_mass: [kg] the object's mass (uniform density).
        timestep: [s] simulation step.
        impratio: MuJoCo's frictional-to-normal impedance ratio (elliptic cones).
        armature: [kg m^2 or kg] reflected rotor inertia added to every joint.
        joint_damping: [N m s/rad or N s/m] passive damping of every joint (gear friction).
        contact_solref: (time constant [s], damping ratio) of hand-object contacts.
        contact_solimp: MuJoCo's impedance (d0, dwidth, width [m]) of those contacts.
    """

    stiffness: float | dict[str, float] = 40.0
    default_stiffness: float = 40.0
    damping_ratio: float = 0.05
    friction: float = DEFAULT_MU
    torsional_friction: float = 0.0
    object_mass: float = 0.1
    timestep: float = 0.001
    impratio: float = 10.0
    armature: float = 1e-4
    joint_damping: float = 0.01
    contact_solref: tuple[float, float] = (0.002, 2.0)
    contact_solimp: tuple[float, float, float] = (0.99, 0.999, 0.001)

    def joint_stiffness(self, name: str) -> float:
        if isinstance(self.stiffness, dict):
            return float(self.stiffness.get(name, self.default_stiffness))
        return float(self.stiffness)


@dataclass
class SimScene:
    """A compiled scene and the maps between pinograsp's ``q`` and MuJoCo's state.

    Attributes:
        model: the compiled ``mujoco.MjModel``.
        spec: the ``mujoco.MjSpec`` it was compiled from (``spec.to_xml()`` is the MJCF).
        hand: the hand.
        qpos_of_q: (nq,) MuJoCo qpos address of each independent coordinate of ``q``.
        mimic: tuples (qpos address, leader index in q, scaling, offset) of the mimic joints.
        actuator_q: (nu,) index in ``q`` driven by each actuator.
        tip_sites: (F,) site ids of the fingertip frames.
        object_body: the object's body id; ``object_qpos``: address of its free joint's qpos.
        object_geoms: geom ids of the object's convex pieces; ``hand_geoms`` likewise.
        finger_of_geom: dict hand geom id -> finger index (-1: palm or a shared link).
    """

    model: mujoco.MjModel
    spec: mujoco.MjSpec
    hand: Hand
    qpos_of_q: np.ndarray
    mimic: tuple[tuple[int, int, float, float], ...]
    actuator_q: np.ndarray
    tip_sites: np.ndarray
    object_body: int
    object_qpos: int
    object_geoms: np.ndarray
    hand_geoms: np.ndarray
    finger_of_geom: dict[int, int]

    def hand_qpos(self, q: np.ndarray) -> np.ndarray:
        """(nq,) pinograsp coordinates -> the hand's part of a MuJoCo qpos (full length)."""
        qpos = np.zeros(self.model.nq)
        qpos[self.qpos_of_q] = q
        for adr, leader, scaling, offset in self.mimic:
            qpos[adr] = scaling * q[leader] + offset
        return qpos

    def set_palm(self, palm: PalmPose) -> None:
        """Weld the palm at ``palm`` (object frame = world frame)."""
        body = self.model.body("palm_root")
        body.pos[:] = palm.position
        xyzw = palm.quaternion_xyzw
        body.quat[:] = [xyzw[3], xyzw[0], xyzw[1], xyzw[2]]


def _axis_of_joint(model: pin.Model, j: int) -> tuple[str, np.ndarray]:
    """(``"hinge"`` or ``"slide"``, unit axis in the joint frame) of a 1-DoF joint, measured.

    The joint's own motion X(t) between its placement and its frame is evaluated at two values of
    the coordinate that drives it; log(X(t0)^-1 X(t1)) is the axis times the travel.
    """
    data = model.createData()
    joint = model.joints[j]
    idx = joint.idx_q
    q0 = pin.neutral(model)
    q1 = q0.copy()
    q1[idx] += 0.5
    moves = []
    for q in (q0, q1):
        pin.forwardKinematics(model, data, q)
        parent = data.oMi[model.parents[j]] * model.jointPlacements[j]
        moves.append(parent.inverse() * data.oMi[j])
    motion = pin.log6(moves[0].inverse() * moves[1])
    w, v = motion.angular, motion.linear
    if np.linalg.norm(w) > 1e-9:
        return "hinge", w / np.linalg.norm(w)
    if np.linalg.norm(v) > 1e-9:
        return "slide", v / np.linalg.norm(v)
    raise HandModelError(f"joint {model.names[j]!r} does not move its frame")


def _quat_wxyz(R: np.ndarray) -> np.ndarray:
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=float).ravel())
    return q


def _add_hand_geom(body, shape, name: str) -> None:
    """A pinograsp collision shape as a MuJoCo geom of ``body``."""
    g = shape.geometry
    placement = shape.placement
    kw = dict(name=name, pos=placement[:3, 3], quat=_quat_wxyz(placement[:3, :3]))
    if isinstance(g, coal.Sphere):
        geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[g.radius, 0, 0], **kw)
    elif isinstance(g, coal.Capsule):
        geom = body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[g.radius, g.halfLength, 0], **kw
        )
    elif isinstance(g, coal.Cylinder):
        geom = body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[g.radius, g.halfLength, 0], **kw
        )
    elif isinstance(g, coal.Box):
        geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=list(g.halfSide), **kw)
    else:
        raise HandModelError(
            f"collision shape {shape.name!r} is a {type(g).__name__}; the simulation takes "
            "spheres, capsules, cylinders and boxes (give the hand primitive collision shapes in "
            "its metadata)"
        )
    geom.contype, geom.conaffinity = _HAND_BITS, _OBJECT_BITS
    geom.condim = 3
    return geom


def build_scene(
    hand: Hand,
    pieces: list[tuple[np.ndarray, np.ndarray]],
    object_inertia: tuple[float, np.ndarray],
    settings: SceneSettings | None = None,
    palm: PalmPose | None = None,
) -> SimScene:
    """Compile the scene of ``hand`` grasping an object made of convex ``pieces``.

    Args:
        hand: the hand.
        pieces: the object's convex pieces, each (vertices (n, 3) [m], faces (m, 3)) in the
            object frame (origin at the COM).
        object_inertia: (mass [kg], (3, 3) inertia tensor [kg m^2] about the COM, object axes).
        settings: physical parameters.
        palm: the palm pose (default identity; :meth:`SimScene.set_palm` moves it later).
    """
    settings = settings or SceneSettings()
    model = hand.model
    spec = mujoco.MjSpec()
    spec.modelname = f"pinograsp_{hand.name}"
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.timestep = settings.timestep
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = settings.impratio
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST  # stiff servos, light links
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.degree = False  # joint ranges in radians

    palm = palm or PalmPose.identity()
    root = spec.worldbody.add_body(name="palm_root", pos=palm.position)
    xyzw = palm.quaternion_xyzw
    root.quat = [xyzw[3], xyzw[0], xyzw[1], xyzw[2]]

    bodies = {0: root}
    joint_names = {}
    for j in range(1, model.njoints):
        parent = bodies[model.parents[j]]
        placement = model.jointPlacements[j]
        body = parent.add_body(
            name=f"body_{model.names[j]}",
            pos=placement.translation,
            quat=_quat_wxyz(placement.rotation),
        )
        inertia = model.inertias[j]
        body.explicitinertial = True
        body.mass = max(float(inertia.mass), 1e-3)
        body.ipos = inertia.lever
        I = np.asarray(inertia.inertia) + 1e-7 * np.eye(3)
        body.fullinertia = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]
        kind, axis = _axis_of_joint(model, j)
        jm = model.joints[j]
        mimic = jm.shortname() == "JointModelMimic"
        if not mimic and jm.nq != 1:
            raise HandModelError(
                f"joint {model.names[j]!r} ({jm.shortname()}) has nq = {jm.nq}; the simulation "
                "takes one-coordinate joints"
            )
        idx = jm.idx_q
        lo, hi = float(model.lowerPositionLimit[idx]), float(model.upperPositionLimit[idx])
        if mimic:
            m = jm.extract()
            a, b = m.scaling * lo + m.offset, m.scaling * hi + m.offset
            lo, hi = min(a, b), max(a, b)
        body.add_joint(
            name=model.names[j],
            type=mujoco.mjtJoint.mjJNT_HINGE if kind == "hinge" else mujoco.mjtJoint.mjJNT_SLIDE,
            axis=axis,
            range=[lo, hi],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            armature=settings.armature,
            damping=settings.joint_damping,
        )
        bodies[j] = body
        joint_names[j] = model.names[j]

    finger_of_joint = {}
    for i, f in enumerate(hand.fingers):
        chain = list(model.supports[model.frames[f.tip_frame_id].parentJoint])[1:]
        for j in chain:
            finger_of_joint[j] = i
    geom_names = []
    for k, shape in enumerate(hand.collision_shapes):
        name = f"hand_{k}_{shape.name}"
        _add_hand_geom(bodies[shape.joint_id], shape, name)
        geom_names.append((name, finger_of_joint.get(shape.joint_id, -1)))
    for f in hand.fingers:
        frame = model.frames[f.tip_frame_id]
        bodies[frame.parentJoint].add_site(
            name=f"tip_{f.name}",
            pos=frame.placement.translation,
            quat=_quat_wxyz(frame.placement.rotation),
        )

    # mimic joints follow their leaders; independent joints carry position actuators
    mimic_specs = []
    for j in range(1, model.njoints):
        jm = model.joints[j]
        if jm.shortname() == "JointModelMimic":
            m = jm.extract()
            leader = next(
                i
                for i in range(1, model.njoints)
                if model.joints[i].shortname() != "JointModelMimic"
                and model.joints[i].idx_q == m.idx_q
            )
            spec.add_equality(
                type=mujoco.mjtEq.mjEQ_JOINT,
                name1=model.names[j],
                name2=model.names[leader],
                data=[m.offset, m.scaling] + [0.0] * 10,
                solref=[0.005, 1.0],
            )
            mimic_specs.append((model.names[j], m.idx_q, float(m.scaling), float(m.offset)))
    actuated = []
    for j in range(1, model.njoints):
        jm = model.joints[j]
        if jm.shortname() == "JointModelMimic":
            continue
        kp = settings.joint_stiffness(model.names[j])
        if not kp > 0:
            raise HandModelError(f"joint {model.names[j]!r}: stiffness must be > 0, got {kp}")
        act = spec.add_actuator(name=f"act_{model.names[j]}", target=model.names[j])
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_position(kp=kp, kv=settings.damping_ratio * kp)
        effort = float(model.effortLimit[jm.idx_v])
        if np.isfinite(effort) and effort > 0:
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcerange = [-effort, effort]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        actuated.append(jm.idx_q)

    # the object: a free body of convex meshes with the mesh's inertia
    mass, inertia = object_inertia
    obj = spec.worldbody.add_body(name="object")
    obj.add_freejoint(name="object_free")
    obj.explicitinertial = True
    obj.mass = float(mass)
    obj.ipos = [0.0, 0.0, 0.0]
    obj.fullinertia = [
        inertia[0, 0],
        inertia[1, 1],
        inertia[2, 2],
        inertia[0, 1],
        inertia[0, 2],
        inertia[1, 2],
    ]
    for k, (vertices, faces) in enumerate(pieces):
        spec.add_mesh(
            name=f"object_piece_{k}",
            uservert=np.asarray(vertices, float).ravel(),
            userface=np.asarray(faces, np.int32).ravel(),
        )
        g = obj.add_geom(
            name=f"object_{k}",
            type=mujoco.mjtGeom.mjGEOM_MESH,
            meshname=f"object_piece_{k}",
        )
        g.contype, g.conaffinity = _OBJECT_BITS, _HAND_BITS
        # the object's geoms have priority, so their condim and friction are the contact's
        g.condim = 4 if settings.torsional_friction > 0 else 3
        g.friction = [settings.friction, settings.torsional_friction, 0.0]
        g.priority = 1  # the object's friction and softness are the contact's
        g.solref = list(settings.contact_solref)
        g.solimp = list(settings.contact_solimp) + [0.5, 2.0]
    compiled = spec.compile()

    qpos_of_q = np.full(model.nq, -1)
    for j in range(1, model.njoints):
        jm = model.joints[j]
        if jm.shortname() != "JointModelMimic":
            qpos_of_q[jm.idx_q] = compiled.jnt_qposadr[compiled.joint(model.names[j]).id]
    mimic = tuple(
        (int(compiled.jnt_qposadr[compiled.joint(name).id]), idx, s, o)
        for name, idx, s, o in mimic_specs
    )
    hand_geoms = np.array([compiled.geom(n).id for n, _ in geom_names])
    return SimScene(
        model=compiled,
        spec=spec,
        hand=hand,
        qpos_of_q=qpos_of_q,
        mimic=mimic,
        actuator_q=np.array(actuated),
        tip_sites=np.array([compiled.site(f"tip_{f.name}").id for f in hand.fingers]),
        object_body=compiled.body("object").id,
        object_qpos=int(compiled.jnt_qposadr[compiled.joint("object_free").id]),
        object_geoms=np.array([compiled.geom(f"object_{k}").id for k in range(len(pieces))]),
        hand_geoms=hand_geoms,
        finger_of_geom={int(g): f for g, (_, f) in zip(hand_geoms, geom_names, strict=True)},
    )
