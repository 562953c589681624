"""The object as MuJoCo can collide it: convex pieces, and its inertia.

MuJoCo collides a mesh geom through the mesh's convex hull. For a convex object (the
parallelepiped) that hull is the object; a concave one (the duck) is split into convex pieces by
CoACD (approximate convex decomposition, ``coacd`` on PyPI; concavity threshold 0.05 by default,
fixed seed, so the pieces are reproducible). A decomposition is cached on disk, keyed by the
mesh's vertices and faces and the settings, in ``$PINOGRASP_CACHE`` (default
``~/.cache/pinograsp``), so a study computes it once per object.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numpy as np
import trimesh

from ..errors import MeshError, UnknownNameError
from ..objects import GraspObject

DECOMPOSITION_METHODS = ("auto", "coacd", "hull")

#: CoACD's concavity threshold (its own default)
COACD_THRESHOLD = 0.05


def cache_dir() -> Path:
    """Where decompositions are kept: ``$PINOGRASP_CACHE`` or ``~/.cache/pinograsp``."""
    root = os.environ.get("PINOGRASP_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "pinograsp"


def is_convex(obj: GraspObject, rtol: float = 1e-6) -> bool:
    """The closed mesh equals its convex hull (volumes agree to ``rtol``)."""
    hull = obj.mesh.convex_hull
    return bool(obj.mesh.is_watertight and abs(hull.volume - obj.volume) <= rtol * hull.volume)


def _key(obj: GraspObject, threshold: float) -> str:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(obj.vertices, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(obj.faces, dtype=np.int64).tobytes())
    h.update(f"coacd:{threshold:.6g}:seed0".encode())
    return h.hexdigest()[:24]


def _coacd(obj: GraspObject, threshold: float) -> list[tuple[np.ndarray, np.ndarray]]:
    try:
        import coacd
    except ImportError as exc:  # a core dependency; a broken install says so
        raise MeshError("the convex decomposition needs coacd: pip install coacd") from exc
    coacd.set_log_level("error")
    try:
        parts = coacd.run_coacd(
            coacd.Mesh(np.asarray(obj.vertices, float), np.asarray(obj.faces, np.int64)),
            threshold=float(threshold),
            seed=0,
        )
    except Exception as exc:  # coacd raises RuntimeError and others on bad meshes
        raise MeshError(f"CoACD cannot decompose {obj.name}: {exc}") from exc
    pieces = [(np.asarray(v, float), np.asarray(f, np.int64)) for v, f in parts if len(f) >= 4]
    if not pieces:
        raise MeshError(f"CoACD returned no convex piece for {obj.name}")
    return pieces


def convex_pieces(
    obj: GraspObject,
    method: str = "auto",
    threshold: float = COACD_THRESHOLD,
    use_cache: bool = True,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Convex pieces (vertices (n, 3) [m], faces (m, 3)) that MuJoCo collides as the object.

    Args:
        obj: the object (closed mesh, object frame).
        method: ``"auto"`` (the object itself when convex, else ``"coacd"``), ``"coacd"``, or
            ``"hull"`` (the convex hull: wrong for a concave object, offered for comparison).
        threshold: CoACD's concavity threshold (smaller: more, tighter pieces).
        use_cache: read and write the on-disk cache.

    Raises:
        MeshError: the object is not a closed surface, or the decomposition fails.
    """
    if method not in DECOMPOSITION_METHODS:
        raise UnknownNameError("decomposition method", method, DECOMPOSITION_METHODS)
    if not obj.mesh.is_watertight:
        raise MeshError(
            f"{obj.name} is not a closed surface; the simulation needs a closed mesh to give the "
            "object a volume, an inertia and convex pieces"
        )
    if method == "hull" or (method == "auto" and is_convex(obj)):
        hull = obj.mesh.convex_hull
        return [(np.asarray(hull.vertices, float), np.asarray(hull.faces, np.int64))]
    path = cache_dir() / "decompositions" / f"{_key(obj, threshold)}.npz"
    if use_cache and path.is_file():
        try:
            with np.load(path) as data:
                n = int(data["count"])
                return [(data[f"v{k}"], data[f"f{k}"]) for k in range(n)]
        except (OSError, KeyError, ValueError):
            pass  # a damaged cache entry is recomputed
    pieces = _coacd(obj, threshold)
    if use_cache:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            arrays = {"count": np.array(len(pieces))}
            for k, (v, f) in enumerate(pieces):
                arrays[f"v{k}"], arrays[f"f{k}"] = v, f
            fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz")
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, **arrays)
            os.replace(tmp, path)
        except OSError:
            pass  # an unwritable cache only costs the recomputation next time
    return pieces


def object_inertia(obj: GraspObject, mass: float) -> tuple[float, np.ndarray]:
    """(mass [kg], (3, 3) inertia tensor [kg m^2] about the COM) of a uniform-density object."""
    if not mass > 0:
        raise MeshError(f"the object's mass must be > 0 kg, got {mass}")
    volume = obj.volume
    if not volume > 0:
        raise MeshError(f"{obj.name} has no positive volume; cannot give it an inertia")
    inertia = np.asarray(obj.mesh.moment_inertia, float) * (mass / volume)
    return float(mass), inertia


def piece_meshes(pieces: list[tuple[np.ndarray, np.ndarray]]) -> list[trimesh.Trimesh]:
    """The pieces as trimesh meshes (for figures and checks)."""
    return [trimesh.Trimesh(v, f, process=False) for v, f in pieces]
