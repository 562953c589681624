"""Hands: a URDF and a small metadata YAML -> a Pinocchio model with fingers, IK and geometry.

A hand is fixed-base in Pinocchio (the palm is the root); its free-floating palm pose in the object
frame is a :class:`~pinograsp.spatial.PalmPose` applied on top. ``q`` always means the finger joint
coordinates, shape (nq,), with coupled (mimic) joints counted once.

Metadata keys (YAML):

``name``
    the hand's name (default: the file's stem).
``urdf``
    the URDF path relative to the YAML, or ``{example_robot_data: <path inside the package>}``.
``package_dirs``
    optional list of directories that ``package://`` URIs resolve against.
``fingertip_radius``
    [m] radius of the fingertip sphere centred on each tip frame.
``fingers``
    list of ``{name, tip_frame}``.
``ik``
    ``{kind: numeric}`` (default) or ``{kind: dlr_analytic}`` for the DLR finger's closed form.
``collision``
    ``{from_urdf: true}`` (the URDF's collision elements) or ``{capsules: [...], boxes: [...]}``
    with capsules ``{frame, p0, p1, radius}`` and boxes ``{frame, center, size}`` in frame
    coordinates [m].
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import yaml

from .conditioning import condition_number, condition_numbers, finger_block_index
from .errors import FrameNotFoundError, HandModelError, MissingFileError, UnknownNameError
from .ik import FingerIKResult, dlr_finger_ik, numeric_finger_ik
from .resources import example_robot_data_dir, robots_dir
from .spatial import PalmPose

#: The hands that pinograsp ships: name -> metadata file relative to ``robots/``.
SHIPPED_HANDS = {
    "dlr_hit2": "dlr_hit2/dlr_hit2.yaml",
    "allegro_right": "allegro/allegro_right.yaml",
    "allegro_left": "allegro/allegro_left.yaml",
}

_METADATA_KEYS = {"name", "urdf", "package_dirs", "fingertip_radius", "fingers", "ik", "collision"}
_IK_KINDS = ("numeric", "dlr_analytic")


def available_hands() -> list[str]:
    """Names accepted by :func:`load_hand`."""
    return sorted(SHIPPED_HANDS)


@dataclass(frozen=True)
class Finger:
    """One finger of a hand.

    Attributes:
        name: e.g. ``"index"``.
        tip_frame: name of the fingertip frame (the centre of the fingertip sphere).
        tip_frame_id: its Pinocchio frame index.
        joint_names: the finger's independent joints, root to tip (mimic joints excluded).
        q_indices: (n,) indices of those joints in the hand's ``q``.
    """

    name: str
    tip_frame: str
    tip_frame_id: int
    joint_names: tuple[str, ...]
    q_indices: np.ndarray


@dataclass(frozen=True)
class CollisionShape:
    """A collision primitive rigidly attached to a joint frame of the hand.

    Attributes:
        name: a label (link or frame name and index).
        joint_id: the Pinocchio joint whose frame carries the shape.
        placement: (4, 4) shape pose in that joint frame.
        geometry: the coal shape.
        is_fingertip: the fingertip sphere of a finger (it is meant to touch the object).
        capsule: for capsules, ``(p0, p1, radius)`` in the joint frame [m] (used by the exact
            signed-distance check), else ``None``.
    """

    name: str
    joint_id: int
    placement: np.ndarray
    geometry: coal.CollisionGeometry
    is_fingertip: bool = False
    capsule: tuple[np.ndarray, np.ndarray, float] | None = None


@dataclass(frozen=True)
class HandKinematics:
    """Fingertip positions and Jacobians at one configuration; built only by :meth:`Hand.kinematics`.

    Attributes:
        q: (nq,) joint coordinates.
        palm: the palm pose (object frame O), or ``None``: O is the palm frame P.
        p_tip_P: (F, 3) [m] fingertip centres in the palm frame.
        J_tip_P: (F, 3, nv) [m/rad] fingertip position Jacobians with the palm's axes.

    ``p_tip_O`` and ``J_tip_O`` (object frame, object-aligned axes) are computed on first use.
    """

    q: np.ndarray
    palm: PalmPose | None
    p_tip_P: np.ndarray
    J_tip_P: np.ndarray
    _block_index: np.ndarray | None = None

    @cached_property
    def p_tip_O(self) -> np.ndarray:
        """(F, 3) [m] fingertip centres in the object frame."""
        return self.p_tip_P if self.palm is None else self.palm.to_object(self.p_tip_P)

    @cached_property
    def J_tip_O(self) -> np.ndarray:
        """(F, 3, nv) fingertip position Jacobians with the object frame's axes."""
        return self.J_tip_P if self.palm is None else self.palm.rotation @ self.J_tip_P

    @property
    def H(self) -> np.ndarray:
        """(3F, nv) hand Jacobian: the fingertip position Jacobians stacked (DESIGN's H)."""
        return self.J_tip_O.reshape(-1, self.J_tip_O.shape[-1])

    def condition_number(self) -> float:
        """n_c(H) = sigma_max / sigma_min; ``inf`` when H is rank-deficient.

        Singular values do not change under the palm rotation, so the palm-frame H serves.
        """
        return condition_number(self.J_tip_P, self._block_index)


@dataclass(frozen=True)
class _DLRFingerGeometry:
    """What the closed-form IK of a DLR finger needs, read off the model."""

    base: np.ndarray  # (4, 4) palm -> base frame of the abduction joint
    lengths: tuple[float, float, float]


class Hand:
    """A multi-fingered hand: Pinocchio model, fingers, limits, kinematics, IK and geometry.

    Build with :func:`load_hand`. Public attributes: ``name``, ``model`` (a ``pinocchio.Model``,
    palm as root), ``fingers``, ``fingertip_radius`` [m], ``lower`` and ``upper`` (nq,) limits,
    ``collision_shapes``, ``urdf_path``, ``metadata_path``.
    """

    def __init__(
        self,
        name: str,
        model: pin.Model,
        fingers: tuple[Finger, ...],
        fingertip_radius: float,
        collision_shapes: tuple[CollisionShape, ...],
        ik_kind: str,
        urdf_path: Path,
        metadata_path: Path | None,
    ):
        self.name = name
        self.model = model
        self.fingers = fingers
        self.fingertip_radius = float(fingertip_radius)
        self.collision_shapes = collision_shapes
        self.ik_kind = ik_kind
        self.urdf_path = urdf_path
        self.metadata_path = metadata_path
        self.lower = np.array(model.lowerPositionLimit, dtype=float)
        self.upper = np.array(model.upperPositionLimit, dtype=float)
        self._data = model.createData()
        self._tip_ids = [f.tip_frame_id for f in fingers]
        self._block_index = finger_block_index([f.q_indices for f in fingers], model.nv)
        if ik_kind == "dlr_analytic":
            self._dlr = tuple(self._dlr_geometry(f) for f in fingers)

    def __repr__(self) -> str:
        names = ", ".join(f.name for f in self.fingers)
        return f"Hand({self.name!r}, nq={self.model.nq}, fingers=[{names}])"

    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def finger_names(self) -> list[str]:
        return [f.name for f in self.fingers]

    @property
    def joint_names(self) -> list[str]:
        """Names of the nq independent joint coordinates, in q order."""
        names = [""] * self.model.nq
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            if joint.shortname() != "JointModelMimic" and joint.nq == 1:
                names[joint.idx_q] = self.model.names[j]
        return names

    def joint_positions(self, q: np.ndarray) -> dict[str, float]:
        """Every joint's coordinate [rad or m] by name, mimic joints included (q_mimic = s q + o)."""
        out = {}
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            if joint.shortname() == "JointModelMimic":
                mimic = joint.extract()
                out[self.model.names[j]] = float(mimic.scaling * q[joint.idx_q] + mimic.offset)
            elif joint.nq == 1:
                out[self.model.names[j]] = float(q[joint.idx_q])
        return out

    def q_from_joint_positions(self, positions: dict[str, float]) -> np.ndarray:
        """Inverse of :meth:`joint_positions` (mimic joints ignored): (nq,) coordinates."""
        q = self.neutral()
        for name, value in positions.items():
            j = self.model.getJointId(name)
            joint = self.model.joints[j]
            if joint.shortname() != "JointModelMimic":
                q[joint.idx_q] = value
        return q

    @cached_property
    def shape_fingers(self) -> np.ndarray:
        """(K,) the finger that carries each of :attr:`collision_shapes` (-1: the palm or a link
        shared by several fingers)."""
        model = self.model
        out = np.full(len(self.collision_shapes), -1)
        for k, shape in enumerate(self.collision_shapes):
            for i, f in enumerate(self.fingers):
                chain = list(model.supports[model.frames[f.tip_frame_id].parentJoint])[1:]
                if shape.joint_id in chain:
                    out[k] = i
                    break
        return out

    def finger(self, name: str) -> Finger:
        for f in self.fingers:
            if f.name == name:
                return f
        raise UnknownNameError("finger", name, self.finger_names)

    def neutral(self) -> np.ndarray:
        """(nq,) the middle of the joint limits."""
        return (self.lower + self.upper) / 2

    def random_configuration(self, rng: np.random.Generator, n: int | None = None) -> np.ndarray:
        """Uniform samples within the limits, (nq,) or (n, nq)."""
        return rng.uniform(self.lower, self.upper, size=None if n is None else (n, self.nq))

    # ------------------------------------------------------------------ kinematics
    def kinematics(self, q: np.ndarray, palm: PalmPose | None = None) -> HandKinematics:
        """Fingertip centres and their Jacobians at ``q``.

        Args:
            q: (nq,) joint coordinates.
            palm: palm pose in the object frame (default: identity, i.e. the palm frame).
        """
        q = np.asarray(q, dtype=float)
        model, data, lwa = self.model, self._data, pin.LOCAL_WORLD_ALIGNED
        pin.computeJointJacobians(model, data, q)  # runs forward kinematics too
        pin.updateFramePlacements(model, data)
        oMf = data.oMf
        p = np.array([oMf[i].translation for i in self._tip_ids])
        J = np.array([pin.getFrameJacobian(model, data, i, lwa)[:3] for i in self._tip_ids])
        return HandKinematics(q=q, palm=palm, p_tip_P=p, J_tip_P=J, _block_index=self._block_index)

    def tip_jacobians(self, qs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fingertip centres and Jacobians (palm frame) for a batch of configurations.

        Args:
            qs: (N, nq) joint coordinates.

        Returns:
            ``p_tip_P`` (N, F, 3) [m] and ``J_tip_P`` (N, F, 3, nv).
        """
        qs = np.atleast_2d(np.asarray(qs, dtype=float))
        model, data, lwa = self.model, self._data, pin.LOCAL_WORLD_ALIGNED
        n, nf = len(qs), len(self._tip_ids)
        p = np.empty((n, nf, 3))
        J = np.empty((n, nf, 3, model.nv))
        for k, q in enumerate(qs):
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            for i, fid in enumerate(self._tip_ids):
                p[k, i] = data.oMf[fid].translation
                J[k, i] = pin.getFrameJacobian(model, data, fid, lwa)[:3]
        return p, J

    def condition_numbers(self, qs: np.ndarray) -> np.ndarray:
        """n_c(H) for a batch of configurations (N, nq) -> (N,), one batched SVD."""
        _, J = self.tip_jacobians(qs)
        return condition_numbers(J, self._block_index)

    def jacobian_condition_numbers(self, J: np.ndarray) -> np.ndarray:
        """n_c(H) of given stacked Jacobians (N, F, 3, nv) -> (N,) (per-finger blocks when the
        fingers' joints allow it, see :mod:`pinograsp.conditioning`)."""
        return condition_numbers(J, self._block_index)

    def tip_positions(self, q: np.ndarray, palm: PalmPose | None = None) -> np.ndarray:
        """(F, 3) [m] fingertip centres (object frame when ``palm`` is given, else palm frame)."""
        q = np.asarray(q, dtype=float)
        pin.framesForwardKinematics(self.model, self._data, q)
        p = np.array([self._data.oMf[i].translation for i in self._tip_ids])
        return palm.to_object(p) if palm is not None else p

    def hand_jacobian(self, q: np.ndarray, palm: PalmPose | None = None) -> np.ndarray:
        """(3F, nv) hand Jacobian H (DESIGN's definition) at ``q``."""
        return self.kinematics(q, palm).H

    def frame_placements(self, q: np.ndarray) -> list[pin.SE3]:
        """Joint placements oMi in the palm frame at ``q`` (index = joint id)."""
        pin.forwardKinematics(self.model, self._data, np.asarray(q, dtype=float))
        return list(self._data.oMi)

    def collision_poses(self, q: np.ndarray, palm: PalmPose | None = None) -> np.ndarray:
        """(K, 4, 4) poses of :attr:`collision_shapes` in the object frame (palm frame if no palm)."""
        omi = self.frame_placements(q)
        poses = np.array([omi[s.joint_id].homogeneous @ s.placement for s in self.collision_shapes])
        if palm is not None:
            t = np.eye(4)
            t[:3, :3], t[:3, 3] = palm.rotation, palm.position
            poses = t @ poses
        return poses

    # ------------------------------------------------------------------ inverse kinematics
    @cached_property
    def _finger_functions(self):
        import casadi as ca

        from .casadi_kinematics import CasadiKinematics

        kin = CasadiKinematics(self.model)
        functions = []
        for f in self.fingers:
            qf = ca.SX.sym("q", len(f.q_indices))
            q_full = ca.SX.zeros(self.model.nq)
            q_full[f.q_indices.tolist()] = qf
            p = kin.frame_position(q_full, f.tip_frame)
            functions.append(ca.Function(f"{f.name}_tip", [qf], [p, ca.jacobian(p, qf)]))
        return tuple(functions)

    def _dlr_geometry(self, finger: Finger) -> _DLRFingerGeometry:
        """Check that ``finger`` is a DLR chain and read its base transform and lengths."""
        model = self.model
        chain = [j for j in model.supports[model.frames[finger.tip_frame_id].parentJoint]][1:]
        problem = f"finger {finger.name!r} is not a DLR finger chain (abd, mcp, pip, dip=pip)"
        if len(chain) != 4 or [model.joints[j].shortname() for j in chain] != [
            "JointModelRZ",
            "JointModelRZ",
            "JointModelRZ",
            "JointModelMimic",
        ]:
            raise HandModelError(problem + "; use ik: {kind: numeric}")
        mimic = model.joints[chain[3]].extract()
        if mimic.idx_q != model.joints[chain[2]].idx_q or mimic.scaling != 1 or mimic.offset != 0:
            raise HandModelError(problem + ": the distal joint must mimic the middle one 1:1")
        rx = pin.SE3(pin.utils.rotate("x", np.pi / 2), np.zeros(3)).homogeneous
        placements = [model.jointPlacements[j].homogeneous for j in chain[1:]]
        tip = model.frames[finger.tip_frame_id].placement.homogeneous
        lengths = (placements[1][0, 3], placements[2][0, 3], tip[0, 3])
        expected = [rx] + [pin.SE3(np.eye(3), np.array([a, 0.0, 0.0])).homogeneous for a in lengths]
        if not all(
            np.allclose(a, b, atol=1e-12)
            for a, b in zip(placements + [tip], expected, strict=False)
        ):
            raise HandModelError(problem + ": placements differ from the DH chain")
        return _DLRFingerGeometry(
            base=model.jointPlacements[chain[0]].homogeneous, lengths=tuple(map(float, lengths))
        )

    def finger_ik(
        self,
        finger: str | int,
        p_tip: np.ndarray,
        palm: PalmPose | None = None,
        method: str | None = None,
        tolerance: float | None = None,
        rng: np.random.Generator | None = None,
    ) -> FingerIKResult:
        """Joint angles that put one fingertip centre on each of N targets.

        Args:
            finger: finger name or index.
            p_tip: (N, 3) or (3,) [m] targets for the fingertip centre (object frame when ``palm``
                is given, else the palm frame).
            method: ``"dlr_analytic"`` or ``"numeric"`` (default: the hand's ``ik.kind``).
            tolerance: [m] reach tolerance (default 1e-9 analytic, 1e-6 numeric).
            rng: generator for the numerical solver's restarts.

        Returns:
            a :class:`~pinograsp.ik.FingerIKResult` whose ``q`` holds the finger's own joints
            (in ``Finger.q_indices`` order).
        """
        index = (
            finger if isinstance(finger, int) else self.finger_names.index(self.finger(finger).name)
        )
        f = self.fingers[index]
        p = np.atleast_2d(np.asarray(p_tip, dtype=float))
        if palm is not None:
            p = palm.to_palm(p)
        method = method or self.ik_kind
        lo, hi = self.lower[f.q_indices], self.upper[f.q_indices]
        if method == "dlr_analytic":
            if self.ik_kind != "dlr_analytic":
                raise HandModelError(f"hand {self.name!r} has no closed-form IK; use 'numeric'")
            geo = self._dlr[index]
            p_B = (p - geo.base[:3, 3]) @ geo.base[:3, :3]
            return dlr_finger_ik(p_B, geo.lengths, lo, hi, tolerance=tolerance or 1e-9)
        if method == "numeric":
            return numeric_finger_ik(
                self._finger_functions[index], p, lo, hi, rng=rng, tolerance=tolerance or 1e-6
            )
        raise UnknownNameError("IK method", method, _IK_KINDS)

    def ik(
        self, p_tips: np.ndarray, palm: PalmPose | None = None, **kwargs
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """IK of every finger at once.

        Args:
            p_tips: (F, 3) or (N, F, 3) [m] fingertip-centre targets.
            palm: palm pose (object frame targets) or ``None`` (palm-frame targets).
            **kwargs: passed to :meth:`finger_ik`.

        Returns:
            ``q`` (N, nq) (unused joints at the neutral value), ``reachable`` (N, F) and
            ``residual`` (N, F) [m]; a leading N axis is dropped when ``p_tips`` is (F, 3).
        """
        p = np.asarray(p_tips, dtype=float)
        single = p.ndim == 2
        p = p[None] if single else p
        n = len(p)
        q = np.tile(self.neutral(), (n, 1))
        reachable = np.zeros((n, len(self.fingers)), dtype=bool)
        residual = np.zeros((n, len(self.fingers)))
        for i, f in enumerate(self.fingers):
            res = self.finger_ik(i, p[:, i], palm=palm, **kwargs)
            q[:, f.q_indices] = res.q
            reachable[:, i], residual[:, i] = res.reachable, res.residual
        if single:
            return q[0], reachable[0], residual[0]
        return q, reachable, residual


# ---------------------------------------------------------------------- loading
def load_hand(
    name_or_path: str | Path | None = None,
    *,
    urdf: str | Path | None = None,
    metadata: str | Path | dict | None = None,
) -> Hand:
    """Load a shipped hand by name, or any URDF with its metadata.

    Args:
        name_or_path: ``"dlr_hit2"``, ``"allegro_right"``, ``"allegro_left"``, or a path to a
            metadata YAML (whose ``urdf`` key names the URDF).
        urdf: a URDF path (with ``metadata``), overriding the metadata's ``urdf`` key.
        metadata: a metadata YAML path or an already parsed dict.

    Raises:
        UnknownNameError: unknown hand name (lists the available ones).
        MissingFileError: the URDF, the metadata or a collision mesh is missing.
        FrameNotFoundError: the metadata names a frame the URDF lacks.
        HandModelError: any other problem with the description.
    """
    if name_or_path is not None and (urdf is not None or metadata is not None):
        raise HandModelError("give a hand name or path, or urdf= and metadata=, not both")
    if name_or_path is not None:
        text = str(name_or_path)
        if text in SHIPPED_HANDS:
            meta_path = robots_dir() / SHIPPED_HANDS[text]
        elif text.endswith((".yaml", ".yml")) or Path(text).exists():
            meta_path = Path(text)
            if meta_path.suffix == ".urdf":
                raise HandModelError(
                    f"{text} is a URDF; pinograsp also needs a metadata YAML naming the fingertip "
                    "frames: load_hand(urdf=..., metadata=...)"
                )
        else:
            raise UnknownNameError("hand", text, available_hands())
        meta, base_dir = _read_metadata(meta_path), meta_path.parent
        default_name = meta_path.stem
    elif metadata is not None:
        if isinstance(metadata, dict):
            meta, base_dir, meta_path, default_name = dict(metadata), Path.cwd(), None, "hand"
        else:
            meta_path = Path(metadata)
            meta, base_dir, default_name = (
                _read_metadata(meta_path),
                meta_path.parent,
                meta_path.stem,
            )
    else:
        raise HandModelError("load_hand needs a hand name, a metadata path, or metadata=")
    if urdf is not None:
        meta["urdf"] = str(Path(urdf).resolve())
    return _build_hand(meta, base_dir, meta_path, default_name)


def _read_metadata(path: Path) -> dict:
    if not path.is_file():
        raise MissingFileError("hand metadata file", path)
    try:
        meta = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise HandModelError(f"cannot parse hand metadata {path}: {exc}") from exc
    if not isinstance(meta, dict):
        raise HandModelError(f"hand metadata {path} must be a mapping")
    return meta


def _resolve_urdf(meta: dict, base_dir: Path) -> tuple[Path, list[str]]:
    if "urdf" not in meta:
        raise HandModelError("hand metadata lacks the 'urdf' key")
    spec = meta["urdf"]
    package_dirs = [str((base_dir / d).resolve()) for d in meta.get("package_dirs", [])]
    if isinstance(spec, dict):
        if set(spec) != {"example_robot_data"}:
            raise HandModelError(
                f"urdf: expected a path or {{example_robot_data: ...}}, got {spec}"
            )
        root = example_robot_data_dir()
        path = root / spec["example_robot_data"]
        package_dirs.append(str(root.parent))  # package://example-robot-data/... resolves here
    else:
        path = (base_dir / str(spec)).resolve()
    if not path.is_file():
        raise MissingFileError("URDF file", path)
    package_dirs.append(str(path.parent))
    return path, package_dirs


def _check_meshes(urdf_path: Path, package_dirs: list[str]) -> None:
    """Raise :class:`MissingFileError` for a collision mesh that the URDF names but that is absent."""
    root = ET.parse(urdf_path).getroot()
    for mesh in root.iter("mesh"):
        filename = mesh.get("filename", "")
        if filename.startswith("package://"):
            rel = filename[len("package://") :]
            candidates = [Path(d) / rel for d in package_dirs]
        else:
            rel = filename[len("file://") :] if filename.startswith("file://") else filename
            candidates = [urdf_path.parent / rel]
        if not any(c.is_file() for c in candidates):
            raise MissingFileError(f"mesh file named in {urdf_path.name}", filename)


def _build_hand(meta: dict, base_dir: Path, meta_path: Path | None, default_name: str) -> Hand:
    unknown = set(meta) - _METADATA_KEYS
    if unknown:
        raise HandModelError(
            f"unknown hand metadata key(s) {sorted(unknown)}; valid keys: {sorted(_METADATA_KEYS)}"
        )
    urdf_path, package_dirs = _resolve_urdf(meta, base_dir)
    collision = meta.get("collision", {"from_urdf": True})
    if collision.get("from_urdf"):
        _check_meshes(urdf_path, package_dirs)
    try:
        model = pin.buildModelFromUrdf(str(urdf_path), mimic=True)
    except (ValueError, RuntimeError) as exc:
        raise HandModelError(f"Pinocchio cannot read {urdf_path}: {exc}") from exc

    radius = meta.get("fingertip_radius")
    if not isinstance(radius, (int, float)) or radius <= 0:
        raise HandModelError("hand metadata needs a positive 'fingertip_radius' [m]")
    finger_specs = meta.get("fingers")
    if not finger_specs or not isinstance(finger_specs, list):
        raise HandModelError("hand metadata needs a list 'fingers' of {name, tip_frame}")
    frame_names = [f.name for f in model.frames]
    fingers = []
    for spec in finger_specs:
        if not isinstance(spec, dict) or set(spec) != {"name", "tip_frame"}:
            raise HandModelError(f"each finger needs exactly 'name' and 'tip_frame'; got {spec}")
        if spec["tip_frame"] not in frame_names:
            raise FrameNotFoundError(spec["tip_frame"], frame_names, str(urdf_path.name))
        fingers.append(_make_finger(model, spec["name"], spec["tip_frame"]))

    ik_kind = (meta.get("ik") or {}).get("kind", "numeric")
    if ik_kind not in _IK_KINDS:
        raise UnknownNameError("IK kind", ik_kind, _IK_KINDS)
    shapes = _collision_shapes(model, collision, urdf_path, package_dirs, fingers, float(radius))
    return Hand(
        name=str(meta.get("name", default_name)),
        model=model,
        fingers=tuple(fingers),
        fingertip_radius=float(radius),
        collision_shapes=shapes,
        ik_kind=ik_kind,
        urdf_path=urdf_path,
        metadata_path=meta_path,
    )


def _make_finger(model: pin.Model, name: str, tip_frame: str) -> Finger:
    frame_id = model.getFrameId(tip_frame)
    chain = list(model.supports[model.frames[frame_id].parentJoint])[1:]
    joints = [j for j in chain if model.joints[j].shortname() != "JointModelMimic"]
    if not joints:
        raise HandModelError(f"finger {name!r}: no joint moves its tip frame {tip_frame!r}")
    for j in joints:
        if model.joints[j].nq != 1:
            raise HandModelError(
                f"finger {name!r}: joint {model.names[j]!r} ({model.joints[j].shortname()}) has "
                f"nq = {model.joints[j].nq}; pinograsp handles one-coordinate joints"
            )
    return Finger(
        name=name,
        tip_frame=tip_frame,
        tip_frame_id=frame_id,
        joint_names=tuple(model.names[j] for j in joints),
        q_indices=np.array([model.joints[j].idx_q for j in joints], dtype=int),
    )


def _frame_in_joint(model: pin.Model, frame: str) -> tuple[int, np.ndarray]:
    if not model.existFrame(frame):
        raise FrameNotFoundError(frame, [f.name for f in model.frames], "the hand's URDF")
    f = model.frames[model.getFrameId(frame)]
    return f.parentJoint, f.placement.homogeneous


def _collision_shapes(
    model: pin.Model,
    spec: dict,
    urdf_path: Path,
    package_dirs: list[str],
    fingers: list[Finger],
    tip_radius: float,
) -> tuple[CollisionShape, ...]:
    valid = {"from_urdf", "capsules", "boxes"}
    if set(spec) - valid:
        raise HandModelError(
            f"unknown collision key(s) {sorted(set(spec) - valid)}; valid: {sorted(valid)}"
        )
    shapes: list[CollisionShape] = []
    if spec.get("from_urdf"):
        try:
            geom = pin.buildGeomFromUrdf(
                model, str(urdf_path), pin.COLLISION, package_dirs=package_dirs
            )
        except (ValueError, RuntimeError) as exc:
            raise HandModelError(
                f"cannot read the collision geometry of {urdf_path}: {exc}"
            ) from exc
        tip_links = {model.frames[f.tip_frame_id].name for f in fingers}
        for obj in geom.geometryObjects:
            frame = model.frames[obj.parentFrame]
            is_tip = frame.name in tip_links and isinstance(obj.geometry, coal.Sphere)
            shapes.append(
                CollisionShape(
                    name=obj.name,
                    joint_id=int(obj.parentJoint),
                    placement=np.asarray(obj.placement.homogeneous),
                    geometry=obj.geometry,
                    is_fingertip=is_tip,
                )
            )
    else:
        for i, cap in enumerate(spec.get("capsules", [])):
            joint_id, m = _frame_in_joint(model, cap["frame"])
            p0 = m[:3, :3] @ np.asarray(cap["p0"], float) + m[:3, 3]
            p1 = m[:3, :3] @ np.asarray(cap["p1"], float) + m[:3, 3]
            shapes.append(
                _capsule_shape(f"{cap['frame']}_capsule{i}", joint_id, p0, p1, cap["radius"])
            )
        for i, box in enumerate(spec.get("boxes", [])):
            joint_id, m = _frame_in_joint(model, box["frame"])
            placement = m @ pin.SE3(np.eye(3), np.asarray(box["center"], float)).homogeneous
            shapes.append(
                CollisionShape(
                    name=f"{box['frame']}_box{i}",
                    joint_id=joint_id,
                    placement=placement,
                    geometry=coal.Box(*map(float, box["size"])),
                )
            )
        for f in fingers:  # the fingertip spheres
            joint_id, m = _frame_in_joint(model, f.tip_frame)
            shapes.append(
                CollisionShape(
                    name=f"{f.name}_fingertip",
                    joint_id=joint_id,
                    placement=m,
                    geometry=coal.Sphere(tip_radius),
                    is_fingertip=True,
                )
            )
    return tuple(shapes)


def _capsule_shape(name: str, joint_id: int, p0: np.ndarray, p1: np.ndarray, radius: float):
    """A coal capsule (axis z, centred) placed on the segment p0-p1 of a joint frame."""
    axis = p1 - p0
    length = float(np.linalg.norm(axis))
    z = axis / length if length > 0 else np.array([0.0, 0.0, 1.0])
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    placement = np.eye(4)
    placement[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    placement[:3, 3] = (p0 + p1) / 2
    return CollisionShape(
        name=name,
        joint_id=joint_id,
        placement=placement,
        geometry=coal.Capsule(float(radius), length),
        capsule=(p0, p1, float(radius)),
    )
