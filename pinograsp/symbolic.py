"""Small CasADi SX pieces of the refinement NLP: rotations, closed-form Gram eigenvalues, and a
named layout of one flat parameter vector."""

from __future__ import annotations

import casadi as ca
import numpy as np

from .errors import InvalidInputError


def skew(v):
    """[v]x, the 3 x 3 cross-product matrix of an SX 3-vector."""
    return ca.vertcat(
        ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0)
    )


def rotation_exp(delta):
    """exp([delta]x), smooth at 0 (theta^2 regularised by 1e-16)."""
    theta2 = ca.dot(delta, delta) + 1e-16
    theta = ca.sqrt(theta2)
    K = skew(delta)
    return ca.SX.eye(3) + ca.sin(theta) / theta * K + (1 - ca.cos(theta)) / theta2 * (K @ K)


def extreme_eigenvalues(A):
    """Largest and smallest eigenvalues of a symmetric 3 x 3 SX matrix (Smith 1961)."""
    q = ca.trace(A) / 3
    B = A - q * ca.SX.eye(3)
    p = ca.sqrt(ca.trace(B @ B) / 6 + 1e-30)
    r = ca.fmin(ca.fmax(ca.det(B) / (2 * p**3), -1 + 1e-12), 1 - 1e-12)
    phi = ca.acos(r) / 3
    return q + 2 * p * ca.cos(phi), q + 2 * p * ca.cos(phi + 2 * np.pi / 3)


def gram_extremes(J):
    """Largest and smallest nonzero-rank eigenvalues of the Gram matrix of a 3 x n block J.

    The squared extreme singular values of J: from J^T J for n <= 3 (closed forms for n = 1, 2
    and Smith's for n = 3) and from J J^T (3 x 3) for n > 3.
    """
    n = J.shape[1]
    if n == 1:
        value = ca.dot(J, J)
        return value, value
    if n == 2:
        A = J.T @ J
        mean = (A[0, 0] + A[1, 1]) / 2
        radius = ca.sqrt(((A[0, 0] - A[1, 1]) / 2) ** 2 + A[0, 1] ** 2 + 1e-30)
        return mean + radius, mean - radius
    return extreme_eigenvalues(J.T @ J if n == 3 else J @ J.T)


class ParameterPacker:
    """Names and shapes of the blocks of one flat parameter vector (CasADi ``p``)."""

    def __init__(self):
        self.blocks: dict[str, tuple[int, tuple[int, ...]]] = {}
        self.size = 0

    def add(self, name: str, *shape: int) -> None:
        self.blocks[name] = (self.size, shape)
        self.size += int(np.prod(shape))

    def symbols(self, p) -> dict:
        """name -> SX block (vectors as columns, matrices reshaped row-major)."""
        out = {}
        for name, (offset, shape) in self.blocks.items():
            n = int(np.prod(shape))
            block = p[offset : offset + n]
            if len(shape) == 2:
                block = ca.reshape(block, shape[1], shape[0]).T  # row-major
            out[name] = block
        return out

    def pack(self, values: dict) -> np.ndarray:
        p = np.zeros(self.size)
        for name, (offset, shape) in self.blocks.items():
            value = np.asarray(values[name], dtype=float)
            if value.size != int(np.prod(shape)):
                raise InvalidInputError(f"parameter block {name}: size {value.size}, expected {shape}")
            p[offset : offset + value.size] = value.ravel()
        return p
