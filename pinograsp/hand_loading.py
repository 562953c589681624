"""Loading hands: a URDF and a small metadata YAML -> a :class:`~pinograsp.hands.Hand`.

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
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import yaml

from .errors import FrameNotFoundError, HandModelError, MissingFileError, UnknownNameError
from .hands import IK_KINDS, CollisionShape, Finger, Hand
from .resources import example_robot_data_dir, robots_dir

SHIPPED_HANDS = {
    "dlr_hit2": "dlr_hit2/dlr_hit2.yaml",
    "allegro_right": "allegro/allegro_right.yaml",
    "allegro_left": "allegro/allegro_left.yaml",
}

_METADATA_KEYS = {"name", "urdf", "package_dirs", "fingertip_radius", "fingers", "ik", "collision"}


def available_hands() -> list[str]:
    """Names accepted by :func:`load_hand`."""
    return sorted(SHIPPED_HANDS)

_METADATA_KEYS = {"name", "urdf", "package_dirs", "fingertip_radius", "fingers", "ik", "collision"}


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
    if ik_kind not in IK_KINDS:
        raise UnknownNameError("IK kind", ik_kind, IK_KINDS)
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
