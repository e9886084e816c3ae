"""The edge correction of a held object's depth in a box (``collision_kernel.deepest``): its
points read a box's edge or thin wall poking into the object between them short — a point in
an 8 mm wall is at most 4 mm from its faces, the object's way out far longer (the pear's
bottom edge over the saucepan's wall: 3.5 mm in the points, 8.3 mm in PyBullet; the tray's
floor across it: 3.2 mm and 31.6 mm). Where the points reach a box, the object's convex
parts' projections on the two shapes' axes bound how deep it is (moving a part that far
along that axis separates it from the box); a box the points reach counts as deep as its
deepest point, raised to that bound, by at most ``pad``. A face meeting a face (an object
standing on a counter) has its bound at the point depth itself: resting contact stays as it
was."""

from __future__ import annotations

import numba
import numpy as np

from .kernels import box_depth, place_chunk


@numba.njit(cache=True)
def _cylinder_overlap(orot, opos, cylinders, c, bx, b) -> float:
    """The least overlap of the projections of cylinder c (radius, height, bottom centre in
    the object's frame; its axis the frame's z) and box b on the box's three axes and the
    cylinder's axis (<= 0 where one separates them)."""
    radius, hh = cylinders[0, c], cylinders[1, c] / 2
    ax, ay, az = orot[0, 0, 2], orot[0, 1, 2], orot[0, 2, 2]
    lx, ly, lz = cylinders[2, c], cylinders[3, c], cylinders[4, c] + hh
    cx = orot[0, 0, 0] * lx + orot[0, 0, 1] * ly + orot[0, 0, 2] * lz + opos[0, 0]
    cy = orot[0, 1, 0] * lx + orot[0, 1, 1] * ly + orot[0, 1, 2] * lz + opos[0, 1]
    cz = orot[0, 2, 0] * lx + orot[0, 2, 1] * ly + orot[0, 2, 2] * lz + opos[0, 2]
    dx, dy, dz = cx - bx[0, b], cy - bx[1, b], cz - bx[2, b]
    best = np.inf
    along_axis = 0.0  # the box's half width along the cylinder's axis
    for i in range(3):
        ux, uy, uz = bx[3 + i, b], bx[6 + i, b], bx[9 + i, b]
        cos = ux * ax + uy * ay + uz * az
        half = hh * abs(cos) + radius * np.sqrt(max(0.0, 1.0 - cos * cos))
        best = min(best, half + bx[12 + i, b] - abs(ux * dx + uy * dy + uz * dz))
        along_axis += bx[12 + i, b] * abs(cos)
    return min(best, hh + along_axis - abs(ax * dx + ay * dy + az * dz))


@numba.njit(cache=True)
def _box_overlap(orot, opos, parts, p, bx, b) -> float:
    """The least overlap of the projections of part box p (object frame) and box b on the
    two boxes' six face axes (<= 0 where one separates them)."""
    pa = np.empty((3, 3))  # the part's axes (columns), world
    for x in range(3):
        for y in range(3):
            pa[x, y] = (orot[0, x, 0] * parts[3 + y, p] + orot[0, x, 1] * parts[6 + y, p]
                        + orot[0, x, 2] * parts[9 + y, p])  # fmt: skip
    d = np.empty(3)
    for x in range(3):
        d[x] = (orot[0, x, 0] * parts[0, p] + orot[0, x, 1] * parts[1, p]
                + orot[0, x, 2] * parts[2, p] + opos[0, x] - bx[x, b])  # fmt: skip
    best = np.inf
    for side in range(2):
        for i in range(3):
            if side == 0:
                nx, ny, nz = bx[3 + i, b], bx[6 + i, b], bx[9 + i, b]
            else:
                nx, ny, nz = pa[0, i], pa[1, i], pa[2, i]
            reach = 0.0
            for j in range(3):
                reach += bx[12 + j, b] * abs(
                    nx * bx[3 + j, b] + ny * bx[6 + j, b] + nz * bx[9 + j, b]
                )
                reach += parts[12 + j, p] * abs(nx * pa[0, j] + ny * pa[1, j] + nz * pa[2, j])
            best = min(best, reach - abs(nx * d[0] + ny * d[1] + nz * d[2]))
    return best


@numba.njit(cache=True)
def edge_corrected(top, bx, points, chunk_r, depth_in, chunk, hw, cw, orot, opos, placed,
                   cylinders, parts, pad) -> float:  # fmt: skip
    """The deepest so far with each box the held object's points reach corrected (the
    module's docstring): max(d, min(bound, d + pad)), d its deepest point in the box, the
    bound its parts' largest projection overlap with it."""
    n_points, n_chunks = points.shape[1], chunk_r.shape[0]
    for b in range(bx.shape[1]):
        bound = -np.inf
        for c in range(cylinders.shape[1]):
            bound = max(bound, _cylinder_overlap(orot, opos, cylinders, c, bx, b))
        for p in range(parts.shape[1]):
            bound = max(bound, _box_overlap(orot, opos, parts, p, bx, b))
        if bound <= max(top, 0.0):
            continue  # every part separated, or none deeper than the deepest so far
        d = 0.0
        for c in range(n_chunks):
            if box_depth(cw[0, c], cw[1, c], cw[2, c], chunk_r[c], bx, b) <= 0.0:
                continue
            place_chunk(c, chunk, n_points, placed, orot, opos, points, hw)
            for t in range(c * chunk, min(n_points, (c + 1) * chunk)):
                e = box_depth(hw[0, t], hw[1, t], hw[2, t], 0.0, bx, b)
                if e > 0.0:
                    d = max(d, e, depth_in[t])
        if d > 0.0:
            top = max(top, max(d, min(bound, d + pad)))
    return top


__all__ = ["edge_corrected"]
