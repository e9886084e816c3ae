"""The numba kernels' shared pieces: 3-vector and 3 × 3 arithmetic by hand (numba's matmul
needs SciPy's BLAS, which shycobra does not depend on) and forward kinematics of one
configuration along a chain's arrays (``collision.CollisionModel`` holds them)."""

from __future__ import annotations

import numba
import numpy as np

FIXED, REVOLUTE, PRISMATIC = 0, 1, 2


@numba.njit(cache=True)
def distance(a, b) -> float:
    dx, dy, dz = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return np.sqrt(dx * dx + dy * dy + dz * dz)


@numba.njit(cache=True)
def place(r, p, local, out) -> None:
    """out = r · local + p (3 × 3 by hand: numba's matmul needs SciPy's BLAS)."""
    for a in range(3):
        out[a] = r[a, 0] * local[0] + r[a, 1] * local[1] + r[a, 2] * local[2] + p[a]


@numba.njit(cache=True)
def matmul3(a, b, out) -> None:
    for x in range(3):
        for y in range(3):
            out[x, y] = a[x, 0] * b[0, y] + a[x, 1] * b[1, y] + a[x, 2] * b[2, y]


@numba.njit(cache=True)
def forward(q, origin_r, origin_t, axis, kind, parent, column, value, lr, lp, m, rj) -> None:
    """Link frames (root frame) of configuration q into lr, lp (position 0: the root)."""
    for x in range(3):
        for y in range(3):
            lr[0, x, y] = 1.0 if x == y else 0.0
        lp[0, x] = 0.0
    for j in range(origin_r.shape[0]):
        p = parent[j] + 1
        matmul3(lr[p], origin_r[j], rj)
        place(lr[p], lp[p], origin_t[j], lp[j + 1])
        v = q[column[j]] if column[j] >= 0 else value[j]
        if kind[j] == REVOLUTE:
            a0, a1, a2 = axis[j, 0], axis[j, 1], axis[j, 2]
            c, s = np.cos(v), np.sin(v)
            t = 1.0 - c
            m[0, 0], m[0, 1], m[0, 2] = c + t * a0 * a0, t * a0 * a1 - s * a2, t * a0 * a2 + s * a1
            m[1, 0], m[1, 1], m[1, 2] = t * a0 * a1 + s * a2, c + t * a1 * a1, t * a1 * a2 - s * a0
            m[2, 0], m[2, 1], m[2, 2] = t * a0 * a2 - s * a1, t * a1 * a2 + s * a0, c + t * a2 * a2
            matmul3(rj, m, lr[j + 1])
        else:
            lr[j + 1] = rj
            if kind[j] == PRISMATIC:
                for x in range(3):
                    lp[j + 1, x] += v * (rj[x, 0] * axis[j, 0] + rj[x, 1] * axis[j, 1]
                                         + rj[x, 2] * axis[j, 2])  # fmt: skip


__all__ = ["FIXED", "PRISMATIC", "REVOLUTE", "distance", "forward", "matmul3", "place"]
