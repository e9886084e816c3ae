"""The numba kernels' shared pieces: a chain as the kernels' arrays, a 3-vector distance,
forward kinematics with its 3 × 3 products by hand (numba's matmul needs SciPy's BLAS, which
shycobra does not depend on),
forward kinematics of one configuration along a chain's arrays (``collision.CollisionModel``
holds them), and one link's frame for a whole batch (what the constraints score a hand by)."""

from __future__ import annotations

import numba
import numpy as np

from .kinematics import Chain

FIXED, REVOLUTE, PRISMATIC = 0, 1, 2


@numba.njit(cache=True)
def distance(a, b) -> float:
    dx, dy, dz = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return np.sqrt(dx * dx + dy * dy + dz * dz)


@numba.njit(cache=True)
def forward(q, origin_r, origin_t, axis, kind, parent, column, value, lr, lp, m, rj) -> None:
    """Link frames (root frame) of configuration q into lr, lp (position 0: the root).

    The 3 × 3 products written out on indices: a view (``lr[p]``) handed to a function costs a
    reference count each, which was a third of the time here. Same sums, same order."""
    for x in range(3):
        for y in range(3):
            lr[0, x, y] = 1.0 if x == y else 0.0
        lp[0, x] = 0.0
    for j in range(origin_r.shape[0]):
        p, k = parent[j] + 1, j + 1
        for x in range(3):  # rj = lr[p] · origin_r[j]; lp[k] = lr[p] · origin_t[j] + lp[p]
            a0, a1, a2 = lr[p, x, 0], lr[p, x, 1], lr[p, x, 2]
            for y in range(3):
                rj[x, y] = a0 * origin_r[j, 0, y] + a1 * origin_r[j, 1, y] + a2 * origin_r[j, 2, y]
            lp[k, x] = a0 * origin_t[j, 0] + a1 * origin_t[j, 1] + a2 * origin_t[j, 2] + lp[p, x]
        v = q[column[j]] if column[j] >= 0 else value[j]
        if kind[j] == REVOLUTE and axis[j, 0] == 0.0 and axis[j, 1] == 0.0 and axis[j, 2] == 1.0:
            # about z (every joint of the Panda): the general matrix below is exactly
            # [[c, -s, 0], [s, c, 0], [0, 0, c + t]]; rj times it without its zero terms
            c, s = np.cos(v), np.sin(v)
            c2 = c + (1.0 - c)
            for x in range(3):
                r0, r1 = rj[x, 0], rj[x, 1]
                lr[k, x, 0] = r0 * c + r1 * s
                lr[k, x, 1] = r0 * -s + r1 * c
                lr[k, x, 2] = rj[x, 2] * c2
        elif kind[j] == REVOLUTE:
            a0, a1, a2 = axis[j, 0], axis[j, 1], axis[j, 2]
            c, s = np.cos(v), np.sin(v)
            t = 1.0 - c
            m[0, 0], m[0, 1], m[0, 2] = c + t * a0 * a0, t * a0 * a1 - s * a2, t * a0 * a2 + s * a1
            m[1, 0], m[1, 1], m[1, 2] = t * a0 * a1 + s * a2, c + t * a1 * a1, t * a1 * a2 - s * a0
            m[2, 0], m[2, 1], m[2, 2] = t * a0 * a2 - s * a1, t * a1 * a2 + s * a0, c + t * a2 * a2
            for x in range(3):
                for y in range(3):
                    lr[k, x, y] = rj[x, 0] * m[0, y] + rj[x, 1] * m[1, y] + rj[x, 2] * m[2, y]
        else:
            for x in range(3):
                for y in range(3):
                    lr[k, x, y] = rj[x, y]
            if kind[j] == PRISMATIC:
                for x in range(3):
                    lp[k, x] += v * (rj[x, 0] * axis[j, 0] + rj[x, 1] * axis[j, 1]
                                     + rj[x, 2] * axis[j, 2])  # fmt: skip


@numba.njit(cache=True)
def box_depth(px, py, pz, r, bx, b) -> float:
    """Radius minus the signed distance of (px, py, pz) to box b (> 0: penetrating)."""
    dx, dy, dz = px - bx[0, b], py - bx[1, b], pz - bx[2, b]
    lx = abs(bx[3, b] * dx + bx[6, b] * dy + bx[9, b] * dz) - bx[12, b]
    ly = abs(bx[4, b] * dx + bx[7, b] * dy + bx[10, b] * dz) - bx[13, b]
    lz = abs(bx[5, b] * dx + bx[8, b] * dy + bx[11, b] * dz) - bx[14, b]
    ox, oy, oz = max(lx, 0.0), max(ly, 0.0), max(lz, 0.0)
    outside = np.sqrt(ox * ox + oy * oy + oz * oz)
    inside = min(max(lx, max(ly, lz)), 0.0)
    return r - (outside + inside)


@numba.njit(cache=True)
def place_all(r, p, k, local, lo, hi, out) -> None:
    """out[:, lo:hi] = r[k] · local[:, lo:hi] + p[k], as ``kernels.place`` sums it (frames by
    index, not as views: a view handed to a function costs a reference count)."""
    for t in range(lo, hi):
        x, y, z = local[0, t], local[1, t], local[2, t]
        for a in range(3):
            out[a, t] = r[k, a, 0] * x + r[k, a, 1] * y + r[k, a, 2] * z + p[k, a]


@numba.njit(cache=True)
def place_chunk(c, chunk, n_points, placed, hr, hp, local, out) -> None:
    """Place chunk c's points (once a state)."""
    if not placed[c]:
        place_all(hr, hp, 0, local, c * chunk, min(n_points, (c + 1) * chunk), out)
        placed[c] = True


def kernel_array(x, dtype=float) -> np.ndarray:
    """``x`` as a kernel argument: C-contiguous and writable. A read-only array (a
    ``broadcast_to`` view) is another numba signature, compiled and loaded from the cache
    apart (10-25 ms each in a fresh process)."""
    return np.require(x, dtype=dtype, requirements=["C", "W"])


def chain_arrays(chain: Chain) -> tuple[np.ndarray, ...]:
    """The chain as the kernels' arrays: origin rotations and translations, axes, kinds,
    parents, the configuration column of each joint (-1: held at ``value``), values."""
    joints = chain.description.joints
    column = {j: k for k, j in enumerate(chain.active)}
    kinds = {"fixed": FIXED, "prismatic": PRISMATIC}
    return (
        np.array([j.origin[:3, :3] for j in joints]),
        np.array([j.origin[:3, 3] for j in joints]),
        np.array([j.axis for j in joints]),
        np.array([kinds.get(j.kind, REVOLUTE) for j in joints], dtype=np.int64),
        np.array(chain.parents, dtype=np.int64),
        np.array([column.get(i, -1) for i in range(len(joints))], dtype=np.int64),
        np.array([chain.held.get(i, 0.0) for i in range(len(joints))]),
    )


def link_frame(arrays, link: int, q: np.ndarray):
    """Rotations (N, 3, 3) and positions (N, 3) of ``link`` (root frame) at each row of q
    (N, dof): ``Chain.forward(q).link(link)`` for one link, in a numba loop (``arrays``:
    ``chain_arrays(chain)``, computed once)."""
    q = kernel_array(np.atleast_2d(q))
    rotation, position = np.empty((len(q), 3, 3)), np.empty((len(q), 3))
    _link_frames(q, *arrays, link + 1, rotation, position)
    return rotation, position


@numba.njit(cache=True)
def _link_frames(qs, origin_r, origin_t, axis, kind, parent, column, value, link, out_r, out_p):
    lr, lp = np.empty((origin_r.shape[0] + 1, 3, 3)), np.empty((origin_r.shape[0] + 1, 3))
    m, rj = np.empty((3, 3)), np.empty((3, 3))
    for i in range(qs.shape[0]):
        forward(qs[i], origin_r, origin_t, axis, kind, parent, column, value, lr, lp, m, rj)
        out_r[i] = lr[link]
        out_p[i] = lp[link]


__all__ = [
    "FIXED",
    "PRISMATIC",
    "REVOLUTE",
    "box_depth",
    "chain_arrays",
    "distance",
    "forward",
    "kernel_array",
    "link_frame",
    "place_all",
    "place_chunk",
]
