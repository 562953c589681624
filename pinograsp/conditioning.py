"""The condition number n_c of the hand Jacobian H (``docs/quality.md``), single and batched.

H stacks the fingers' contact-point Jacobians (F, 3, nv). When the fingers use disjoint joints of
equal count, H is block-diagonal up to a column permutation and its singular values are those of
the (3, n) finger blocks (:func:`finger_block_index`): one small batched SVD instead of a large one.
"""

from __future__ import annotations

import numpy as np


def finger_block_index(finger_columns: list[np.ndarray], nv: int) -> np.ndarray | None:
    """Flat indices that cut H into per-finger (3, n) blocks, or ``None`` when impossible.

    The fingers must use disjoint joints and the same number n >= 3 of them. H is then
    block-diagonal up to a permutation of its columns, and its min(3F, nv) = 3F singular values
    are the 3 of each (3, n) block (a joint outside every finger adds a zero column, which changes
    no singular value).

    Returns:
        (F, 3, n) indices into ``J_tip.reshape(-1)`` for a (F, 3, nv) ``J_tip``.
    """
    used = np.concatenate(finger_columns)
    sizes = {len(c) for c in finger_columns}
    if len(np.unique(used)) != len(used) or len(sizes) != 1 or sizes.pop() < 3:
        return None
    cols = np.array(finger_columns)  # (F, n)
    f = np.arange(len(finger_columns))[:, None, None]
    r = np.arange(3)[None, :, None]
    return (f * 3 + r) * nv + cols[:, None, :]


def condition_number(
    J_tip: np.ndarray,
    block_index: np.ndarray | None = None,
    rtol: float = 1e-12,
) -> float:
    """Condition number of the stacked hand Jacobian H.

    Args:
        J_tip: (F, 3, nv) fingertip Jacobians.
        block_index: from :func:`finger_block_index`: the singular values of H are then computed
            from its (3, n) finger blocks in one batched SVD (the same values, far cheaper).
        rtol: sigma_min <= rtol * sigma_max counts as rank-deficient.

    Returns:
        sigma_max / sigma_min over the min(3F, nv) singular values of H, or ``inf``.
    """
    if block_index is None:
        sv = np.linalg.svd(J_tip.reshape(-1, J_tip.shape[-1]), compute_uv=False)
    else:
        sv = np.linalg.svd(J_tip.reshape(-1)[block_index], compute_uv=False)
    smax, smin = sv.max(), sv.min()
    if smax == 0 or smin <= rtol * smax:
        return float("inf")
    return float(smax / smin)


def condition_numbers(
    J_tip: np.ndarray, block_index: np.ndarray | None = None, rtol: float = 1e-12
) -> np.ndarray:
    """:func:`condition_number` for a batch: (N, F, 3, nv) Jacobians -> (N,) condition numbers."""
    n = len(J_tip)
    if block_index is None:
        sv = np.linalg.svd(J_tip.reshape(n, -1, J_tip.shape[-1]), compute_uv=False)
    else:
        sv = np.linalg.svd(J_tip.reshape(n, -1)[:, block_index], compute_uv=False)
        sv = sv.reshape(n, -1)
    smax, smin = sv.max(axis=1), sv.min(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = smax / smin
    return np.where((smax == 0) | (smin <= rtol * smax), np.inf, ratio)
