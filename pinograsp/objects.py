"""Objects to grasp: triangle meshes in their centre-of-mass frame, with distance queries.

``load_object(name_or_path, scale)`` returns a :class:`GraspObject`: the mesh moved to its centre
of mass (volume COM for a closed mesh, area COM otherwise), in metres, with outward normals, a coal
BVH and vectorised queries:

- :meth:`GraspObject.closest_points`: closest surface point, its face and outward face normal;
- :meth:`GraspObject.signed_distance`: exact signed distance (negative inside) of points, the
  unsigned part from coal's BVH (point to triangle soup) and the sign from the angle-weighted
  pseudo-normal of the closest feature (Baerentzen & Aanaes 2005), which is exact for a closed
  mesh; coal alone gets sign and depth wrong once a query penetrates;
- :meth:`GraspObject.sphere_signed_distance`: the same for spheres (centre distance minus radius).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import coal
import numpy as np
import trimesh

from . import mesh_distance
from .builtin_objects import GENERATORS
from .errors import InvalidInputError, MeshError, MissingFileError, UnknownNameError
from .resources import objects_dir

#: Plausible size of a graspable object: bounding-box diagonal [m].
PLAUSIBLE_SIZE = (0.005, 1.0)


def available_objects() -> list[str]:
    """Names of the built-in objects accepted by :func:`load_object`."""
    return sorted(GENERATORS)


def barycentric(tri: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Barycentric coordinates (N, 3) of points p (N, d) in triangles tri (N, 3, d), any d."""
    v0, v1 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    v2 = p - tri[:, 0]
    d00 = np.einsum("ij,ij->i", v0, v0)
    d01 = np.einsum("ij,ij->i", v0, v1)
    d11 = np.einsum("ij,ij->i", v1, v1)
    d20 = np.einsum("ij,ij->i", v2, v0)
    d21 = np.einsum("ij,ij->i", v2, v1)
    den = d00 * d11 - d01**2
    b1 = (d11 * d20 - d01 * d21) / den
    b2 = (d00 * d21 - d01 * d20) / den
    return np.column_stack([1 - b1 - b2, b1, b2])


#: a barycentric coordinate at or below this puts a closest point on an edge or a vertex
PSEUDO_NORMAL_TOL = 1e-7


class MeshWarning(UserWarning):
    """A mesh was repaired or lacks a property some features need."""


@dataclass(frozen=True)
class SurfacePoints:
    """Points on an object's surface.

    Attributes:
        points: (N, 3) [m] in the object frame.
        normals: (N, 3) outward unit normals.
        faces: (N,) indices of the faces the points lie on.
    """

    points: np.ndarray
    normals: np.ndarray
    faces: np.ndarray


class GraspObject:
    """A triangle mesh in its centre-of-mass frame (SI units).

    Attributes:
        name: the object's name (file stem for files).
        vertices: (n, 3) [m] in the COM frame.
        faces: (m, 3) vertex indices, wound counter-clockwise seen from outside.
        mesh: the ``trimesh.Trimesh`` of the same vertices and faces.
        scale: the factor applied to the file's coordinates.
        is_closed: the mesh is watertight with consistent winding (a closed surface).
        source: where it came from (a path or ``builtin:<name>``).
    """

    def __init__(
        self,
        name: str,
        mesh: trimesh.Trimesh,
        scale: float,
        source: str,
        repairs: tuple[str, ...] = (),
    ):
        self.name = name
        #: what loading changed in the file's mesh (written to result.json's ``object.repairs``)
        self.repairs = tuple(repairs)
        self.mesh = mesh
        self.scale = float(scale)
        self.source = source
        self.vertices = np.asarray(mesh.vertices, dtype=float)
        self.faces = np.asarray(mesh.faces, dtype=np.int64)
        self.is_closed = bool(mesh.is_watertight and mesh.is_winding_consistent)
        #: ``"tree"`` (the compiled query, :mod:`pinograsp.mesh_distance`) or ``"coal"`` (the
        #: reference, one coal query a point)
        self.closest_point_backend = "tree"

    def __repr__(self) -> str:
        return (
            f"GraspObject({self.name!r}, {len(self.faces)} faces, "
            f"max radius {self.max_radius * 1000:.1f} mm, closed={self.is_closed})"
        )

    # ------------------------------------------------------------------ properties
    @cached_property
    def face_normals(self) -> np.ndarray:
        """(m, 3) outward unit face normals."""
        return np.asarray(self.mesh.face_normals, dtype=float)

    @cached_property
    def vertex_normals(self) -> np.ndarray:
        """(n, 3) smooth outward vertex normals (angle-weighted face normals)."""
        return self._vertex_pseudo_normals

    @property
    def area(self) -> float:
        """Surface area [m^2]."""
        return float(self.mesh.area)

    @property
    def volume(self) -> float:
        """Enclosed volume [m^3] (meaningful for closed meshes)."""
        return float(self.mesh.volume)

    @cached_property
    def max_radius(self) -> float:
        """Largest distance [m] from the COM to a vertex: the default torque scale."""
        return float(np.linalg.norm(self.vertices, axis=1).max())

    @property
    def torque_scale(self) -> float:
        """The default torque scale L [m] (GraspIt!'s convention: :attr:`max_radius`)."""
        return self.max_radius

    @cached_property
    def triangle_tree(self) -> mesh_distance.TriangleTree:
        """The compiled closest-point query's AABB tree (:mod:`pinograsp.mesh_distance`)."""
        return mesh_distance.build_tree(self.vertices, self.faces)

    @cached_property
    def bvh(self) -> coal.BVHModelOBBRSS:
        """The coal BVH of the mesh (object frame)."""
        bvh = coal.BVHModelOBBRSS()
        bvh.beginModel(len(self.faces), len(self.vertices))
        bvh.addVertices(np.ascontiguousarray(self.vertices))
        bvh.addTriangles(np.ascontiguousarray(self.faces, dtype=np.int64))
        bvh.endModel()
        return bvh

    @cached_property
    def _edge_pseudo_normals(self) -> np.ndarray:
        """(m, 3, 3): for face f and local edge i (vertices i, i+1), the edge's pseudo-normal."""
        edges = self.mesh.faces_unique_edges  # (m, 3) -> index in edges_unique
        acc = np.zeros((len(self.mesh.edges_unique), 3))
        np.add.at(acc, edges.ravel(), np.repeat(self.face_normals, 3, axis=0))
        acc /= np.maximum(np.linalg.norm(acc, axis=1, keepdims=True), 1e-300)
        return acc[edges]

    @cached_property
    def _vertex_pseudo_normals(self) -> np.ndarray:
        angles = self.mesh.face_angles  # (m, 3)
        acc = np.zeros((len(self.vertices), 3))
        np.add.at(
            acc,
            self.faces.ravel(),
            (angles[..., None] * self.face_normals[:, None, :]).reshape(-1, 3),
        )
        return acc / np.maximum(np.linalg.norm(acc, axis=1, keepdims=True), 1e-300)

    @cached_property
    def hull_planes(self) -> tuple[np.ndarray, np.ndarray]:
        """Facet planes of the object's convex hull: unit normals (m, 3) and offsets (m,), with
        ``normals @ x <= offsets`` inside (scipy's qhull on the vertices)."""
        from scipy.spatial import ConvexHull

        eq = ConvexHull(self.vertices).equations
        return np.ascontiguousarray(eq[:, :3]), -eq[:, 3]

    def distance_lower_bound(self, points: np.ndarray) -> np.ndarray:
        """(N,) [m] a lower bound on the signed distance of points (N, 3), from the convex hull's
        facet planes: max_f (n_f . x - b_f). Where it is positive the point is outside and at least
        that far from the surface (every point of the hull, so of the object, lies behind each
        plane); elsewhere it says nothing and is not positive."""
        normals, offsets = self.hull_planes
        return np.max(np.asarray(points, float) @ normals.T - offsets, axis=-1)

    def segments_distance_lower_bound(self, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
        """(K,) [m] a lower bound on the signed distance along each segment p0 -> p1 (K, 3): the
        best single hull plane's, max_f min(n_f . p0 - b_f, n_f . p1 - b_f) (a plane's distance
        is linear along a segment, so its least value is at an end)."""
        normals, offsets = self.hull_planes
        a = np.asarray(p0, float) @ normals.T - offsets
        b = np.asarray(p1, float) @ normals.T - offsets
        return np.max(np.minimum(a, b), axis=-1)

    # ------------------------------------------------------------------ queries
    def closest_points(self, points: np.ndarray) -> tuple[SurfacePoints, np.ndarray]:
        """Closest surface points of query points.

        Args:
            points: (N, 3) [m] in the object frame.

        Returns:
            the closest :class:`SurfacePoints` (with the outward normal of their face) and the
            unsigned distances (N,) [m].
        """
        x = np.atleast_2d(np.asarray(points, dtype=float))
        if x.shape[-1] != 3 or not np.all(np.isfinite(x)):
            raise InvalidInputError(f"points must be finite with shape (N, 3), got {x.shape}")
        if self.closest_point_backend == "tree":
            closest, dist, faces = mesh_distance.closest_points(self.triangle_tree, x)
        elif self.closest_point_backend == "coal":
            closest, dist, faces = self._coal_closest_points(x)
        else:
            raise InvalidInputError(
                f"unknown closest-point backend {self.closest_point_backend!r}; available: "
                "tree, coal"
            )
        return SurfacePoints(closest, self.face_normals[faces], faces), dist

    def _coal_closest_points(self, x: np.ndarray):
        """The reference answer: one coal distance query a point (9 µs each)."""
        closest, faces, dist = np.empty_like(x), np.empty(len(x), dtype=np.int64), np.empty(len(x))
        request, result, sphere, eye = (
            coal.DistanceRequest(),
            coal.DistanceResult(),
            coal.Sphere(0.0),
            coal.Transform3s(),
        )
        for i, xi in enumerate(x):
            result.clear()  # a DistanceResult keeps the smaller of the old and the new distance
            tf = coal.Transform3s(np.eye(3), xi)
            dist[i] = max(coal.distance(self.bvh, eye, sphere, tf, request, result), 0.0)
            closest[i] = result.getNearestPoint1()
            faces[i] = result.b1
        return closest, dist, faces

    def _pseudo_normals(
        self, closest: np.ndarray, faces: np.ndarray, tol: float = PSEUDO_NORMAL_TOL
    ) -> np.ndarray:
        """Angle-weighted pseudo-normal of the feature (face, edge or vertex) holding each point."""
        bary = barycentric(self.vertices[self.faces[faces]], closest)
        zero = bary <= tol
        n_zero = zero.sum(axis=1)
        normals = self.face_normals[faces].copy()
        on_edge = np.flatnonzero(n_zero == 1)
        if len(on_edge):  # the edge opposite the vertex whose coordinate vanishes
            opposite = np.argmax(zero[on_edge], axis=1)
            normals[on_edge] = self._edge_pseudo_normals[faces[on_edge], (opposite + 1) % 3]
        on_vertex = np.flatnonzero(n_zero >= 2)
        if len(on_vertex):
            corner = np.argmax(bary[on_vertex], axis=1)
            normals[on_vertex] = self._vertex_pseudo_normals[self.faces[faces[on_vertex], corner]]
        return normals

    @cached_property
    def _compiled(self) -> tuple[tuple, tuple]:
        """The tree and the pseudo-normal tables as :mod:`pinograsp.mesh_distance` takes them."""
        pseudo = (
            self.faces,
            self.vertices,
            np.ascontiguousarray(self.face_normals),
            np.ascontiguousarray(self._edge_pseudo_normals),
            np.ascontiguousarray(self._vertex_pseudo_normals),
            PSEUDO_NORMAL_TOL,
        )
        return mesh_distance.tree_arrays(self.triangle_tree), pseudo

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance [m] of points (N, 3) to the surface: positive outside, negative inside.

        Exact for a closed mesh (for an open one the sign follows the nearest face's side).
        """
        if self.closest_point_backend != "tree":
            return self.signed_closest(points)[0]
        x = np.ascontiguousarray(np.atleast_2d(np.asarray(points, dtype=float)))
        if x.shape[-1] != 3 or not np.all(np.isfinite(x)):
            raise InvalidInputError(f"points must be finite with shape (N, 3), got {x.shape}")
        out = np.empty(len(x))
        mesh_distance.signed_distances_into(x, *self._compiled, out)
        return out

    def signed_closest(self, points: np.ndarray) -> tuple[np.ndarray, SurfacePoints]:
        """:meth:`signed_distance` and :meth:`closest_points` in one query: (N,) and the points."""
        x = np.atleast_2d(np.asarray(points, dtype=float))
        surface, dist = self.closest_points(x)
        normals = self._pseudo_normals(surface.points, surface.faces)
        side = np.einsum("ij,ij->i", x - surface.points, normals)
        return np.where(side < 0, -dist, dist), surface

    def sphere_signed_distance(self, centres: np.ndarray, radii: np.ndarray | float) -> np.ndarray:
        """Signed distance [m] of spheres: centre distance minus radius (negative: penetration)."""
        return self.signed_distance(centres) - np.asarray(radii, dtype=float)

    def segments_min_signed_distance(
        self,
        p0: np.ndarray,
        p1: np.ndarray,
        threshold: np.ndarray | float,
        resolution: float = 2.5e-4,
        exact: bool = False,
    ) -> np.ndarray:
        """Smallest signed distance [m] along each of K segments p0 -> p1 (K, 3), bounded exactly.

        Branch and bound on the 1-Lipschitz signed distance: an interval of half-length h whose
        midpoint has distance s cannot go below s - h, so it is dropped once s - h >= threshold
        (the segment cannot come closer than ``threshold`` there) or h <= ``resolution``. Where
        the result is at or above ``threshold`` the whole segment is certified to stay at least
        ``threshold`` away. Below it, a point of the segment at that distance exists: with
        ``exact=True`` the search goes on until the minimum is exact to ``resolution``; by default
        it stops at the first such point (the decision "below threshold or not" is exact either
        way, and far cheaper). One batched query a round.

        Args:
            p0, p1: (K, 3) [m] segment ends.
            threshold: (K,) or scalar [m] >= 0, e.g. a capsule radius minus the tolerated
                penetration.
            resolution: [m] accuracy of the minimum.
            exact: refine segments that go below ``threshold`` to their exact minimum.

        Returns:
            (K,) the smallest distance found (exact to ``resolution`` where below ``threshold``).
        """
        p0, p1 = np.atleast_2d(p0).astype(float), np.atleast_2d(p1).astype(float)
        k = len(p0)
        thr = np.broadcast_to(np.asarray(threshold, dtype=float), (k,))
        if np.any(thr < 0):
            raise InvalidInputError("segments_min_signed_distance needs thresholds >= 0")
        length = np.linalg.norm(p1 - p0, axis=1)
        best = np.full(k, np.inf)
        # broad phase: a segment that a convex-hull plane keeps ``threshold`` away is certified
        # without a query (its bound is returned, at or above the threshold)
        bound = self.segments_distance_lower_bound(p0, p1)
        far = bound >= thr
        best[far] = bound[far]
        seg = np.flatnonzero(~far)
        if self.closest_point_backend == "tree" and len(seg):  # compiled, the same midpoints
            mesh_distance.segments_min_into(
                np.ascontiguousarray(p0), np.ascontiguousarray(p1), np.ascontiguousarray(thr),
                length, seg, float(resolution), bool(exact), *self._compiled, best,
            )
            return best
        lo, hi = np.zeros(len(seg)), np.ones(len(seg))
        signed = True
        while len(seg):
            mid = (lo + hi) / 2
            half = (hi - lo) / 2 * length[seg]
            pts = p0[seg] + mid[:, None] * (p1[seg] - p0[seg])
            if signed:
                s = self.signed_distance(pts)
            else:
                # After the first round every remaining segment has its midpoint outside, and as
                # long as it stays outside its signed and unsigned distances agree; if it dips in,
                # the unsigned distance reaches 0 < threshold on the way, which is caught all
                # the same. So the cheaper unsigned distance serves (thresholds are >= 0).
                s = self.closest_points(pts)[1]
            np.minimum.at(best, seg, s)
            keep = (s - half < thr[seg]) & (half > resolution)
            if not exact:
                keep &= best[seg] >= thr[seg]
            seg, lo, hi, mid = seg[keep], lo[keep], hi[keep], mid[keep]
            seg = np.concatenate([seg, seg])
            lo, hi = np.concatenate([lo, mid]), np.concatenate([mid, hi])
            signed = exact  # exact minima below the surface need the sign throughout
        return best

    def contains(self, points: np.ndarray) -> np.ndarray:
        """(N,) bool: the points are strictly inside the (closed) mesh."""
        return self.signed_distance(points) < 0


# ---------------------------------------------------------------------- loading
def load_object(name_or_path: str | Path, scale: float = 1.0) -> GraspObject:
    """Load a built-in object by name or any mesh file that trimesh reads.

    Args:
        name_or_path: ``"parallelepiped"``, ``"duck"`` or a mesh file path.
        scale: factor from the file's units to metres (``0.001`` for millimetres).

    Raises:
        UnknownNameError: neither a built-in name nor an existing file (lists the built-ins).
        MissingFileError: a path that does not exist.
        MeshError: unreadable, not a triangle surface, several bodies, or an implausible size.

    Warns:
        MeshWarning: degenerate faces were removed, or the mesh is not closed (the COM is then
        the area centroid, and the sign of distances and the closed-surface charts are unreliable).
    """
    if not isinstance(scale, (int, float)) or not np.isfinite(scale) or scale <= 0:
        raise MeshError(f"scale must be a positive number, got {scale!r}")
    text = str(name_or_path)
    if text in GENERATORS:
        data = np.load(objects_dir() / f"{text}.npz")
        mesh = trimesh.Trimesh(data["vertices"] * scale, data["faces"], process=False)
        return _finish(text, mesh, scale, f"builtin:{text}")
    path = Path(text)
    if not path.suffix and not path.exists():
        if "/" in text or "\\" in text or text.startswith("."):  # meant as a path
            raise MissingFileError("mesh file", path)
        raise UnknownNameError("object", text, available_objects())
    if not path.is_file():
        raise MissingFileError("mesh file", path)
    try:
        loaded = trimesh.load(str(path), process=False)
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise MeshError(f"cannot read mesh file {path}: {exc}") from exc
    if isinstance(loaded, trimesh.Scene):
        geometries = [g for g in loaded.geometry.values() if isinstance(g, trimesh.Trimesh)]
        if not geometries:
            raise MeshError(
                f"{path} holds no triangle mesh (trimesh read nothing it can use): is the file "
                "empty, or not a mesh?"
            )
        if len(geometries) != 1:
            raise MeshError(
                f"{path} holds {len(geometries)} meshes; pinograsp grasps one body: merge or "
                "split the file"
            )
        loaded = geometries[0]
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise MeshError(
            f"{path} is not a triangle surface (trimesh read a {type(loaded).__name__})"
        )
    mesh = trimesh.Trimesh(np.asarray(loaded.vertices, float) * scale, loaded.faces, process=False)
    return _finish(path.stem, mesh, scale, str(path))


def _finish(name: str, mesh: trimesh.Trimesh, scale: float, source: str) -> GraspObject:
    repairs: list[str] = []

    def repaired(text: str) -> None:
        repairs.append(text)
        warnings.warn(f"{name}: {text}", MeshWarning, stacklevel=4)

    vertices = np.asarray(mesh.vertices)
    bad = np.flatnonzero(~np.isfinite(vertices).all(axis=1))
    if len(bad):
        listed = ", ".join(str(i) for i in bad[:8]) + (", ..." if len(bad) > 8 else "")
        raise MeshError(
            f"{name}: {len(bad)} vertices have NaN or infinite coordinates (vertex indices "
            f"{listed}, counted from 0 in the file): fix or remove them"
        )
    mesh.merge_vertices()
    keep = mesh.nondegenerate_faces(height=1e-12)
    if not keep.all():
        repaired(f"removed {int((~keep).sum())} degenerate faces")
        mesh.update_faces(keep)
    unique = mesh.unique_faces()
    if not unique.all():
        repaired(f"removed {int((~unique).sum())} duplicate faces")
        mesh.update_faces(unique)
    mesh.remove_unreferenced_vertices()
    if len(mesh.faces) == 0:
        raise MeshError(f"{name}: no non-degenerate triangle left")
    bodies = trimesh.graph.connected_components(
        mesh.face_adjacency, nodes=np.arange(len(mesh.faces))
    )
    if len(bodies) > 1:
        raise MeshError(
            f"{name} has {len(bodies)} separate bodies (sizes in faces: "
            f"{sorted((len(b) for b in bodies), reverse=True)[:5]}); pinograsp grasps one body"
        )
    diagonal = float(np.linalg.norm(mesh.extents))
    lo, hi = PLAUSIBLE_SIZE
    if not lo <= diagonal <= hi:
        fix = 10.0 ** np.round(np.log10(0.15 / diagonal))  # bring it to about 15 cm
        raise MeshError(
            f"{name} is {diagonal:.4g} m across (bounding-box diagonal) at scale {scale:g}, "
            f"outside the plausible {lo} to {hi} m for a grasped object: probably wrong units; "
            f"scale={scale * fix:g} would make it {diagonal * fix:.3g} m"
        )
    if mesh.is_watertight and not mesh.is_winding_consistent:
        before = np.array(mesh.faces)
        trimesh.repair.fix_winding(mesh)  # some faces flipped: wind them all one way
        flipped = int((np.asarray(mesh.faces) != before).any(axis=1).sum())
        if mesh.is_winding_consistent:
            repaired(f"made the face winding consistent ({flipped} faces flipped)")
    closed = mesh.is_watertight and mesh.is_winding_consistent
    if closed:
        if mesh.volume < 0:
            mesh.invert()  # inward-wound file: make the normals point outwards
            repaired("inverted the faces (the file wound them inwards)")
        com = mesh.center_mass
    else:
        warnings.warn(
            f"{name} is not a closed surface: its frame origin is the area centroid, the sign of "
            "distances is unreliable, and the 'disc' and 'direction' charts are unavailable",
            MeshWarning,
            stacklevel=3,
        )
        repairs.append("not a closed surface (origin at the area centroid)")
        trimesh.repair.fix_winding(mesh)
        com = (mesh.triangles_center * mesh.area_faces[:, None]).sum(axis=0) / mesh.area
    mesh.apply_translation(-com)
    return GraspObject(name, mesh, scale, source, tuple(repairs))
