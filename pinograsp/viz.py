"""Static matplotlib figures: a grasp (hand, object, contacts, friction cones) and convergence."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # figures are written to files; no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402

from .contact import DEFAULT_MU, DEFAULT_NUM_EDGES, friction_pyramid  # noqa: E402


def _box_edges(half: np.ndarray, pose: np.ndarray) -> np.ndarray:
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    corners = corners @ pose[:3, :3].T + pose[:3, 3]
    edges = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]
    return np.array([[corners[a], corners[b]] for a, b in edges])


def draw_grasp(
    ax, hand, obj, q, palm, contacts, mu: float = DEFAULT_MU, num_edges: int = DEFAULT_NUM_EDGES, title: str = ""
):
    """Draw a grasp on a 3-D axis (object frame, millimetres)."""
    import coal

    mm = 1000.0
    tri = obj.vertices[obj.faces] * mm
    light = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    shade = 0.35 + 0.6 * np.clip(obj.face_normals @ light, 0, 1)
    ax.add_collection3d(
        Poly3DCollection(
            tri, facecolors=plt.cm.Greys(0.2 + 0.5 * shade), edgecolor="none", alpha=0.55
        )
    )
    poses = hand.collision_poses(q, palm)
    segments, tips = [], []
    for shape, pose in zip(hand.collision_shapes, poses, strict=True):
        g = shape.geometry
        if shape.is_fingertip:
            tips.append(pose[:3, 3])
        elif isinstance(g, coal.Capsule):
            half = g.halfLength * pose[:3, 2]
            segments.append([pose[:3, 3] - half, pose[:3, 3] + half])
        elif isinstance(g, coal.Box):
            ax.add_collection3d(
                Line3DCollection(
                    _box_edges(np.asarray(g.halfSide), pose) * mm, colors="tab:blue", linewidths=0.8
                )
            )
    if segments:
        ax.add_collection3d(
            Line3DCollection(np.array(segments) * mm, colors="tab:blue", linewidths=4)
        )
    if tips:
        tips = np.array(tips) * mm
        ax.scatter(*tips.T, s=60, c="tab:blue", depthshade=False)
    points = np.array([c.point for c in contacts])
    normals = np.array([c.normal for c in contacts])
    ax.scatter(*(points * mm).T, s=25, c="tab:red", depthshade=False, zorder=5)
    edges = friction_pyramid(normals, mu, num_edges)  # (k, m, 3), pointing into the object
    scale = 0.02
    cone = [[p, p - scale * e] for p, es in zip(points, edges, strict=True) for e in es]
    ax.add_collection3d(Line3DCollection(np.array(cone) * mm, colors="tab:red", linewidths=0.6))
    allpts = np.vstack([obj.vertices, poses[:, :3, 3]]) * mm
    centre, radius = allpts.mean(axis=0), np.abs(allpts - allpts.mean(axis=0)).max()
    for setlim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
        setlim(c - radius, c + radius)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_title(title, fontsize=9)


def save_grasp_figure(
    path: Path,
    hand,
    obj,
    q,
    palm,
    contacts,
    mu=DEFAULT_MU,
    num_edges=DEFAULT_NUM_EDGES,
    title="",
) -> None:
    """Two views of a grasp, written to ``path`` (PNG)."""
    fig = plt.figure(figsize=(10, 5))
    for i, (elev, azim) in enumerate(((20, -60), (20, 30))):
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        draw_grasp(ax, hand, obj, q, palm, contacts, mu, num_edges, title if i == 0 else "")
        ax.view_init(elev, azim)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def save_convergence_figure(path: Path, evaluations, best_quality, title: str = "") -> None:
    """Best quality so far against evaluations (like the paper's Figures 6 and 9)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    e = np.asarray(evaluations)
    qv = np.asarray(best_quality, dtype=float)
    ok = np.isfinite(qv)
    ax.step(e[ok], qv[ok], where="post")
    ax.set_xlabel("evaluations")
    ax.set_ylabel("best quality Q")
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
