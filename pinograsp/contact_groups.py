"""Which fingers press on the same side of the object: a grasp's contact groups.

On the paper's parallelepiped a run's final Q is set by which finger ends on which face (the
20 default runs of ``docs/best_known.md``: thumb and index on one face, middle on a third, ring
and little opposite end at Q 0.24-0.29; the thumb, the index, and middle, ring and little on
three faces at 0.16-0.21),
and a study's spread across seeds is mostly that choice. :func:`contact_groups` names it for any
object: fingers whose contact normals lie within :data:`GROUP_ANGLE_DEG` of each other (directly
or through a chain of such fingers: single linkage) form one group. On a box the groups are its
faces; on a smooth object they are the directions the fingers push from.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: [deg] two contacts whose normals differ by less than this press on the same side
GROUP_ANGLE_DEG = 30.0


def contact_groups(
    normals: np.ndarray, fingers: Sequence[str], angle_deg: float = GROUP_ANGLE_DEG
) -> list[list[str]]:
    """The fingers grouped by contact normal.

    Args:
        normals: (F, 3) outward contact normals (any length > 0), in the fingers' order.
        fingers: the F finger names.
        angle_deg: [deg] normals closer than this join a group (transitively).

    Returns:
        The groups, each in the fingers' order, ordered by their first finger.

    Raises:
        ValueError: the normals are not (F, 3) with F names, or one is zero or not finite.
    """
    n = np.asarray(normals, dtype=float)
    if n.ndim != 2 or n.shape[1] != 3 or len(n) != len(fingers):
        raise ValueError(f"need (F, 3) normals for {len(fingers)} fingers, got {n.shape}")
    length = np.linalg.norm(n, axis=1)
    if not np.all(np.isfinite(length) & (length > 0)):
        raise ValueError("every contact normal must be finite and nonzero")
    n = n / length[:, None]
    close = n @ n.T > np.cos(np.radians(angle_deg))
    label = np.arange(len(n))
    changed = True
    while changed:  # single linkage: propagate the smallest label through close pairs
        linked = np.where(close, label[None, :], len(n)).min(axis=1)
        changed = bool(np.any(linked < label))
        label = np.minimum(label, linked)
    return [[fingers[i] for i in np.flatnonzero(label == g)] for g in np.unique(label)]


def groups_label(groups: list[list[str]]) -> str:
    """``thumb+index / middle / ring+little``: one text for a grouping (a runs.csv cell)."""
    return " / ".join("+".join(g) for g in groups)
