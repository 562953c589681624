"""Surface charts: box-domain search coordinates -> a point on the object's surface.

A chart gives each contact ``dim`` coordinates in a box ``[lower, upper]``, and maps batches of
coordinates to :class:`~pinograsp.objects.SurfacePoints` (point, outward face normal, face). Kinds:

``disc``
    the paper's map. One triangle is removed, the remaining disc is embedded in the plane with its
    boundary on the reference triangle (0,0), (1,0), (0,1) (Floater's mean-value weights, or
    Tutte's uniform ones, solved with scipy.sparse), points are located with matplotlib's trapezoid
    map and lifted back with barycentric coordinates. The box domain [0,1]^2 is folded onto the
    reference triangle by the reflection (u, v) -> (1 - v, 1 - u) where u + v > 1 (continuous and
    area-preserving). Needs a closed genus-0 mesh. Valid, but very distorted (docs/charts.md).
``direction``
    an equal-area map of the sphere of directions from the COM: (z, phi) in [-1,1] x [-pi,pi] ->
    d = (sqrt(1-z^2) cos phi, sqrt(1-z^2) sin phi, z) -> the surface point where the ray along d
    leaves the object. Needs a closed mesh that is star-shaped about its COM (every face visible
    from it), which makes the map a bijection; each face gets the share of the domain equal to its
    solid angle over 4 pi.
``projection``
    a 3-D target in the object's bounding box (enlarged by a margin) -> the closest surface point.
    Works on any mesh, 3 coordinates a contact; surface points are their own coordinates.
``auto``
    ``direction`` where it applies, else ``projection``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from .errors import ChartError, UnknownNameError
from .objects import GraspObject, SurfacePoints, barycentric

#: the projection chart's bounding-box margin (fraction of the box)
PROJECTION_MARGIN = 0.2


class Chart(ABC):
    """Coordinates (N, dim) in the box [lower, upper] -> surface points of one object."""

    kind: str = ""
    dim: int = 2

    def __init__(self, obj: GraspObject):
        self.object = obj

    @property
    @abstractmethod
    def lower(self) -> np.ndarray: ...

    @property
    @abstractmethod
    def upper(self) -> np.ndarray: ...

    @abstractmethod
    def map(self, coords: np.ndarray) -> SurfacePoints:
        """(N, dim) coordinates (clipped to the box) -> N surface points."""

    @abstractmethod
    def inverse(self, points: np.ndarray, faces: np.ndarray) -> np.ndarray:
        """Surface points (N, 3) on the given faces (N,) -> coordinates (N, dim)."""

    @abstractmethod
    def domain_share(self) -> np.ndarray:
        """(m,) the share of the coordinate box that maps onto each face (sums to 1)."""

    def holds(self, faces: np.ndarray) -> np.ndarray:
        """(N,) bool: which of the faces (N,) the chart maps coordinates onto (all but a
        :class:`DiscChart`'s removed triangle)."""
        return np.ones(np.shape(faces), dtype=bool)

    def clip(self, coords: np.ndarray) -> np.ndarray:
        return np.clip(np.atleast_2d(np.asarray(coords, dtype=float)), self.lower, self.upper)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """n uniform coordinates in the box."""
        return rng.uniform(self.lower, self.upper, size=(n, self.dim))


# ---------------------------------------------------------------------- disc (the paper's map)
class DiscChart(Chart):
    """The paper's map: remove a triangle, embed the disc in the reference triangle."""

    kind = "disc"
    dim = 2
    CORNERS = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])

    def __init__(self, obj: GraspObject, removed_face: int = 0, weights: str = "mean_value"):
        super().__init__(obj)
        if not obj.is_closed:
            raise ChartError(
                f"the disc chart needs a closed surface; {obj.name} is not closed "
                "(use chart kind 'projection')"
            )
        chi = int(obj.mesh.euler_number)
        if chi != 2:
            raise ChartError(
                f"the disc chart needs a closed genus-0 mesh; {obj.name} has Euler characteristic "
                f"{chi} (genus {(2 - chi) // 2}); use chart kind 'projection'"
            )
        n_faces = len(obj.faces)
        if not 0 <= removed_face < n_faces:
            raise ChartError(f"removed_face must be in [0, {n_faces}), got {removed_face}")
        if weights not in ("mean_value", "tutte"):
            raise UnknownNameError("disc chart weights", weights, ["mean_value", "tutte"])
        self.removed_face = int(removed_face)
        self.weights = weights
        self.face_ids = np.delete(np.arange(n_faces), self.removed_face)  # 2-D triangle -> face
        self.uv = self._embed()
        tri2d = self.uv[obj.faces[self.face_ids]]
        e1, e2 = tri2d[:, 1] - tri2d[:, 0], tri2d[:, 2] - tri2d[:, 0]
        self.areas_2d = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
        self.n_flipped = int(np.sum(self.areas_2d <= 0))
        if self.n_flipped:
            raise ChartError(f"disc embedding of {obj.name} has {self.n_flipped} flipped triangles")
        import matplotlib.tri as mtri

        self._triangulation = mtri.Triangulation(
            self.uv[:, 0], self.uv[:, 1], obj.faces[self.face_ids]
        )
        self._finder = self._triangulation.get_trifinder()

    def _embed(self) -> np.ndarray:
        """Solve for the planar positions of the vertices (boundary fixed on the corners)."""
        obj = self.object
        V, F = obj.vertices, np.delete(obj.faces, self.removed_face, axis=0)
        boundary = obj.faces[self.removed_face]
        n = len(V)
        rows, cols, vals = [], [], []
        for k in range(3):  # corner k of every face: weights towards the two other corners
            a, b, c = F[:, k], F[:, (k + 1) % 3], F[:, (k + 2) % 3]
            if self.weights == "tutte":
                wb = wc = np.full(len(F), 0.5)  # each edge is seen from two faces: total 1
            else:
                eb, ec = V[b] - V[a], V[c] - V[a]
                lb, lc = np.linalg.norm(eb, axis=1), np.linalg.norm(ec, axis=1)
                cos = np.clip(np.einsum("ij,ij->i", eb, ec) / (lb * lc), -1, 1)
                t = np.tan(np.arccos(cos) / 2)
                wb, wc = t / lb, t / lc
            rows += [a, a]
            cols += [b, c]
            vals += [wb, wc]
        W = sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
        )
        L = sp.diags(np.asarray(W.sum(axis=1)).ravel()) - W
        interior = np.setdiff1d(np.arange(n), boundary)
        uv = np.zeros((n, 2))
        # Seen from outside, the removed triangle runs a -> b -> c counter-clockwise, so the rest
        # of the surface has that boundary clockwise: a -> corner 0, c -> corner 1, b -> corner 2
        # keeps every embedded triangle counter-clockwise.
        uv[boundary[[0, 2, 1]]] = self.CORNERS
        A = L[interior][:, interior].tocsc()
        rhs = -(L[interior][:, boundary] @ uv[boundary])
        uv[interior] = spla.splu(A).solve(rhs)
        return uv

    @property
    def lower(self) -> np.ndarray:
        return np.zeros(2)

    @property
    def upper(self) -> np.ndarray:
        return np.ones(2)

    @staticmethod
    def fold(coords: np.ndarray) -> np.ndarray:
        """[0,1]^2 -> the reference triangle: reflect (u, v) -> (1 - v, 1 - u) where u + v > 1."""
        u, v = coords[:, 0], coords[:, 1]
        upper = u + v > 1
        return np.column_stack([np.where(upper, 1 - v, u), np.where(upper, 1 - u, v)])

    def map(self, coords: np.ndarray) -> SurfacePoints:
        uv = self.fold(self.clip(coords))
        # keep queries strictly inside the reference triangle (its edges belong to no 2-D face)
        uv = np.clip(uv, 1e-12, None)
        excess = uv.sum(axis=1) - (1 - 1e-12)
        uv[excess > 0] -= excess[excess > 0, None] / 2
        tri = np.asarray(self._finder(uv[:, 0], uv[:, 1]))
        if np.any(tri < 0):  # round-off on an internal edge: nudge towards the centroid
            bad = tri < 0
            uv[bad] = uv[bad] * (1 - 1e-9) + 1e-9 / 3
            tri[bad] = self._finder(uv[bad, 0], uv[bad, 1])
        faces = self.face_ids[tri]
        corners = self.object.faces[faces]
        bary = np.clip(barycentric(self.uv[corners], uv), 0.0, 1.0)
        bary /= bary.sum(axis=1, keepdims=True)
        points = np.einsum("ij,ijk->ik", bary, self.object.vertices[corners])
        return SurfacePoints(points, self.object.face_normals[faces], faces)

    def holds(self, faces: np.ndarray) -> np.ndarray:
        return np.asarray(faces) != self.removed_face

    def inverse(self, points: np.ndarray, faces: np.ndarray) -> np.ndarray:
        faces = np.asarray(faces)
        if not np.all(self.holds(faces)):
            raise ChartError("a point on the removed triangle has no disc coordinates")
        corners = self.object.faces[faces]
        bary = barycentric(self.object.vertices[corners], np.asarray(points, float))
        return np.einsum("ij,ijk->ik", bary, self.uv[corners])  # already in the lower triangle

    def domain_share(self) -> np.ndarray:
        share = np.zeros(len(self.object.faces))
        share[self.face_ids] = self.areas_2d / 0.5
        return share


# ---------------------------------------------------------------------- direction (equal-area)
class DirectionChart(Chart):
    """Equal-area directions from the COM -> where the ray leaves a star-shaped object."""

    kind = "direction"
    dim = 2

    def __init__(self, obj: GraspObject, candidates: int = 24):
        super().__init__(obj)
        if not obj.is_closed:
            raise ChartError(
                f"the direction chart needs a closed surface; {obj.name} is not closed "
                "(use chart kind 'projection')"
            )
        tri = obj.vertices[obj.faces]  # (m, 3, 3), origin = COM
        facing = np.einsum("ij,ij->i", obj.face_normals, tri[:, 0])
        if np.any(facing <= 1e-12 * obj.max_radius):
            raise ChartError(
                f"the direction chart needs an object star-shaped about its COM; "
                f"{int(np.sum(facing <= 0))} of {len(facing)} faces of {obj.name} face away from it "
                "(use chart kind 'projection')"
            )
        self._tri = tri
        # cone planes: d is in face f's cone iff d . (a x b), d . (b x c), d . (c x a) >= 0
        self._cone = np.stack(
            [
                np.cross(tri[:, 0], tri[:, 1]),
                np.cross(tri[:, 1], tri[:, 2]),
                np.cross(tri[:, 2], tri[:, 0]),
            ],
            axis=1,
        )
        self._plane_offset = facing  # n . a
        centroid_dirs = tri.mean(axis=1)
        centroid_dirs /= np.linalg.norm(centroid_dirs, axis=1, keepdims=True)
        self._tree = cKDTree(centroid_dirs)
        self._k = min(candidates, len(obj.faces))

    @property
    def lower(self) -> np.ndarray:
        return np.array([-1.0, -np.pi])

    @property
    def upper(self) -> np.ndarray:
        return np.array([1.0, np.pi])

    @staticmethod
    def directions(coords: np.ndarray) -> np.ndarray:
        z, phi = coords[:, 0], coords[:, 1]
        r = np.sqrt(np.maximum(1 - z**2, 0.0))
        return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])

    def _locate(self, d: np.ndarray) -> np.ndarray:
        """Face whose cone holds each unit direction (N, 3); exact (falls back to every face)."""
        _, cand = self._tree.query(d, k=self._k)
        cand = np.atleast_2d(cand)
        score = np.einsum("nj,nkij->nki", d, self._cone[cand]).min(axis=2)  # (N, k)
        best = np.argmax(score, axis=1)
        faces = cand[np.arange(len(d)), best]
        missed = np.flatnonzero(score[np.arange(len(d)), best] < 0)
        if len(missed):
            full = np.einsum("nj,mij->nmi", d[missed], self._cone).min(axis=2)
            faces[missed] = np.argmax(full, axis=1)
        return faces

    def map(self, coords: np.ndarray) -> SurfacePoints:
        d = self.directions(self.clip(coords))
        faces = self._locate(d)
        n = self.object.face_normals[faces]
        t = self._plane_offset[faces] / np.einsum("ij,ij->i", n, d)
        return SurfacePoints(t[:, None] * d, n, faces)

    def inverse(self, points: np.ndarray, faces: np.ndarray | None = None) -> np.ndarray:
        p = np.asarray(points, float)
        d = p / np.linalg.norm(p, axis=1, keepdims=True)
        return np.column_stack([np.clip(d[:, 2], -1, 1), np.arctan2(d[:, 1], d[:, 0])])

    def domain_share(self) -> np.ndarray:
        """Solid angle of each face seen from the COM over 4 pi (Van Oosterom & Strackee 1983)."""
        a, b, c = self._tri[:, 0], self._tri[:, 1], self._tri[:, 2]
        la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
        num = np.einsum("ij,ij->i", a, np.cross(b, c))
        den = (
            la * lb * lc
            + np.einsum("ij,ij->i", a, b) * lc
            + np.einsum("ij,ij->i", a, c) * lb
            + np.einsum("ij,ij->i", b, c) * la
        )
        omega = 2 * np.arctan2(num, den)
        return omega / omega.sum()


# ---------------------------------------------------------------------- projection (any mesh)
class ProjectionChart(Chart):
    """A 3-D target in the enlarged bounding box -> its closest surface point."""

    kind = "projection"
    dim = 3

    def __init__(
        self,
        obj: GraspObject,
        margin: float = PROJECTION_MARGIN,
        samples: int = 200_000,
        seed: int = 0,
    ):
        super().__init__(obj)
        lo, hi = obj.vertices.min(axis=0), obj.vertices.max(axis=0)
        pad = margin * (hi - lo)
        self._lower, self._upper = lo - pad, hi + pad
        self._samples, self._seed = samples, seed

    @property
    def lower(self) -> np.ndarray:
        return self._lower

    @property
    def upper(self) -> np.ndarray:
        return self._upper

    def map(self, coords: np.ndarray) -> SurfacePoints:
        surface, _ = self.object.closest_points(self.clip(coords))
        return surface

    def inverse(self, points: np.ndarray, faces: np.ndarray | None = None) -> np.ndarray:
        return np.asarray(points, float).copy()

    def domain_share(self) -> np.ndarray:
        """Monte Carlo estimate (``samples`` uniform targets, fixed seed)."""
        rng = np.random.default_rng(self._seed)
        faces = self.map(self.sample(rng, self._samples)).faces
        return np.bincount(faces, minlength=len(self.object.faces)) / self._samples


CHARTS = {"disc": DiscChart, "direction": DirectionChart, "projection": ProjectionChart}


def make_chart(kind: str, obj: GraspObject, **options) -> Chart:
    """Build a chart by kind (``disc``, ``direction``, ``projection`` or ``auto``)."""
    if kind == "auto":
        try:
            return DirectionChart(obj, **options)
        except ChartError:
            return ProjectionChart(obj, **options)
    if kind not in CHARTS:
        raise UnknownNameError("chart", kind, [*CHARTS, "auto"])
    return CHARTS[kind](obj, **options)


def distortion_report(chart: Chart) -> dict[str, float]:
    """How evenly a chart spreads its domain over the surface.

    For each face, ratio = (its share of the domain) / (its share of the surface area): 1 is
    uniform. Returns area-weighted quantiles of the ratio, the largest/smallest ratio over faces the
    chart reaches, and ``worst_half_share``: the share of the domain that the half of the surface
    (by area) with the lowest ratios gets (0.5 is uniform).
    """
    obj = chart.object
    area = obj.mesh.area_faces / obj.mesh.area_faces.sum()
    share = chart.domain_share()
    ratio = share / area
    order = np.argsort(ratio)
    cum_area = np.cumsum(area[order])
    half = order[: np.searchsorted(cum_area, 0.5) + 1]
    reached = ratio > 0

    def q(p: float) -> float:
        return float(ratio[order][np.searchsorted(cum_area, p)])

    return {
        "faces": float(len(ratio)),
        "unreached_area": float(area[~reached].sum()),
        "ratio_p01": q(0.01),
        "ratio_p10": q(0.10),
        "ratio_p50": q(0.50),
        "ratio_p90": q(0.90),
        "ratio_p99": q(0.99),
        "max_over_min": float(ratio[reached].max() / ratio[reached].min()),
        "worst_half_share": float(share[half].sum()),
    }
