"""The numba kernel behind ``collision.CollisionModel.obstacle_penetration``: the deepest
penetration of each path's robot — and of what it holds — into one movable obstacle whose
pose is its own a path (a sampled placement: each row of a batch has the object elsewhere).

The obstacle is a solid upright cylinder (radius, height; its frame's origin at its bottom
centre) and a set of boxes in its frame (``box_rows``), either or both. Each state: forward kinematics, then
each link's bounding sphere against the obstacle's, a link's spheres only where that one
reaches deeper than the deepest so far; the held object's chunks likewise, then its points
(radius 0: a point inside counts as deep as it lies in the held object, ``depth_in``, if that
is deeper). A path's states from ``exempt[i]`` on are not checked (the object a pick closes
on, in the last part of the hand's travel)."""

from __future__ import annotations

import numba
import numpy as np

from .edge_kernel import edge_corrected
from .kernels import box_depth, forward, place_all


@numba.njit(cache=True)
def _depth_in_obstacle(x, y, z, r, cylinder, boxes) -> float:
    """r minus the signed distance of (x, y, z) (obstacle frame) to the obstacle: its
    cylinder (radius 0: none) and its boxes."""
    deepest = -np.inf
    if cylinder[0] > 0.0:
        radial = np.sqrt(x * x + y * y) - cylinder[0]
        axial = abs(z - cylinder[1] / 2) - cylinder[1] / 2
        ox, oz = max(radial, 0.0), max(axial, 0.0)
        deepest = r - (np.sqrt(ox * ox + oz * oz) + min(max(radial, axial), 0.0))
    for b in range(boxes.shape[1]):
        deepest = max(deepest, box_depth(x, y, z, r, boxes, b))
    return deepest


@numba.njit(cache=True)
def _to_obstacle(x, y, z, rot, pos, i, out) -> None:
    """(x, y, z) (root frame) in row i's obstacle frame: rotᵀ (p - pos)."""
    dx, dy, dz = x - pos[i, 0], y - pos[i, 1], z - pos[i, 2]
    for a in range(3):
        out[a] = rot[i, 0, a] * dx + rot[i, 1, a] * dy + rot[i, 2, a] * dz


@numba.njit(cache=True)
def obstacle_deepest(
    paths, origin_r, origin_t, axis, kind, parent, column, value, first, local, radius,
    bound_c, bound_r, points, chunk_c, chunk_r, depth_in, held_r, held_p, held_link, chunk,
    held_c, held_rad, obstacle_r, obstacle_p, cylinder, boxes, reach, exempt, cap,
    held_cylinders, held_parts, pad,
):  # fmt: skip
    """(N,) deepest penetration (>= 0) of each path (N, S, dof) into row i's obstacle, its
    frame ``obstacle_r`` (N, 3, 3) / ``obstacle_p`` (N, 3) (root frame), its shape
    ``cylinder`` (radius, height; radius 0: none) and ``boxes`` (15, K) (obstacle frame),
    every part of it within ``reach`` of its origin; states from ``exempt`` (N,) on
    skipped. The held
    object lies within ``held_rad`` of ``held_c`` (its frame): it is tested only where that
    sphere reaches deeper than the deepest so far."""
    n, s_states = paths.shape[0], paths.shape[1]
    n_links = origin_r.shape[0] + 1
    n_points, n_chunks = points.shape[1], chunk_r.shape[0]
    out = np.zeros(n)
    lr = np.empty((n_links, 3, 3))
    lp = np.empty((n_links, 3))
    m = np.empty((3, 3))
    rj = np.empty((3, 3))
    local_p, world_p = np.empty(3), np.empty(3)
    orot, opos = np.empty((3, 3)), np.empty(3)
    # for the held object's edge correction (edge_kernel): the obstacle's boxes in the root
    # frame, a path's; the object's frame and chunk centres as that kernel takes them
    n_boxes = boxes.shape[1]
    bx = np.empty((15, n_boxes))
    frame_r, frame_p = np.empty((1, 3, 3)), np.empty((1, 3))
    hw, cw = np.empty((3, n_points)), np.empty((3, n_chunks))
    placed = np.zeros(n_chunks, dtype=np.bool_)
    correct = pad > 0.0 and n_boxes > 0 and held_cylinders.shape[1] + held_parts.shape[1] > 0
    for i in range(n):
        top = 0.0
        for b in range(n_boxes):
            for a in range(3):
                bx[a, b] = (obstacle_r[i, a, 0] * boxes[0, b] + obstacle_r[i, a, 1] * boxes[1, b]
                            + obstacle_r[i, a, 2] * boxes[2, b] + obstacle_p[i, a])  # fmt: skip
                for c in range(3):  # column c of the box's axes: rows 3 + c, 6 + c, 9 + c
                    bx[3 + 3 * a + c, b] = (obstacle_r[i, a, 0] * boxes[3 + c, b]
                                            + obstacle_r[i, a, 1] * boxes[6 + c, b]
                                            + obstacle_r[i, a, 2] * boxes[9 + c, b])  # fmt: skip
            for a in range(3):
                bx[12 + a, b] = boxes[12 + a, b]
        for st in range(min(s_states, exempt[i])):
            forward(paths[i, st], origin_r, origin_t, axis, kind, parent, column, value, lr,
                    lp, m, rj)  # fmt: skip
            for k in range(n_links):
                if first[k + 1] == first[k]:
                    continue
                for a in range(3):
                    world_p[a] = (lr[k, a, 0] * bound_c[k, 0] + lr[k, a, 1] * bound_c[k, 1]
                                  + lr[k, a, 2] * bound_c[k, 2] + lp[k, a])  # fmt: skip
                _to_obstacle(world_p[0], world_p[1], world_p[2], obstacle_r, obstacle_p, i,
                             local_p)  # fmt: skip
                gap = np.sqrt(local_p[0] ** 2 + local_p[1] ** 2 + local_p[2] ** 2)
                if bound_r[k] + reach - gap <= top:
                    continue
                for t in range(first[k], first[k + 1]):
                    for a in range(3):
                        world_p[a] = (lr[k, a, 0] * local[0, t] + lr[k, a, 1] * local[1, t]
                                      + lr[k, a, 2] * local[2, t] + lp[k, a])  # fmt: skip
                    _to_obstacle(world_p[0], world_p[1], world_p[2], obstacle_r, obstacle_p,
                                 i, local_p)  # fmt: skip
                    d = _depth_in_obstacle(local_p[0], local_p[1], local_p[2], radius[t],
                                           cylinder, boxes)  # fmt: skip
                    top = max(top, d)
            if held_link >= 0 and n_points > 0:
                h = held_link
                for x in range(3):
                    for y in range(3):
                        orot[x, y] = (lr[h, x, 0] * held_r[i, 0, y] + lr[h, x, 1] * held_r[i, 1, y]
                                      + lr[h, x, 2] * held_r[i, 2, y])  # fmt: skip
                    opos[x] = (lr[h, x, 0] * held_p[i, 0] + lr[h, x, 1] * held_p[i, 1]
                               + lr[h, x, 2] * held_p[i, 2] + lp[h, x])  # fmt: skip
                for a in range(3):
                    world_p[a] = (orot[a, 0] * held_c[0] + orot[a, 1] * held_c[1]
                                  + orot[a, 2] * held_c[2] + opos[a])  # fmt: skip
                _to_obstacle(world_p[0], world_p[1], world_p[2], obstacle_r, obstacle_p, i,
                             local_p)  # fmt: skip
                gap = np.sqrt(local_p[0] ** 2 + local_p[1] ** 2 + local_p[2] ** 2)
                for c in range(n_chunks if held_rad + reach - gap > top else 0):
                    for a in range(3):
                        world_p[a] = (orot[a, 0] * chunk_c[0, c] + orot[a, 1] * chunk_c[1, c]
                                      + orot[a, 2] * chunk_c[2, c] + opos[a])  # fmt: skip
                    _to_obstacle(world_p[0], world_p[1], world_p[2], obstacle_r, obstacle_p,
                                 i, local_p)  # fmt: skip
                    gap = np.sqrt(local_p[0] ** 2 + local_p[1] ** 2 + local_p[2] ** 2)
                    if chunk_r[c] + reach - gap <= top:
                        continue
                    for t in range(c * chunk, min(n_points, (c + 1) * chunk)):
                        for a in range(3):
                            world_p[a] = (orot[a, 0] * points[0, t] + orot[a, 1] * points[1, t]
                                          + orot[a, 2] * points[2, t] + opos[a])  # fmt: skip
                        _to_obstacle(world_p[0], world_p[1], world_p[2], obstacle_r,
                                     obstacle_p, i, local_p)  # fmt: skip
                        d = _depth_in_obstacle(local_p[0], local_p[1], local_p[2], 0.0,
                                               cylinder, boxes)  # fmt: skip
                        if d > 0.0 and depth_in[t] > d:
                            d = depth_in[t]
                        top = max(top, d)
                if correct:
                    for x in range(3):
                        frame_p[0, x] = opos[x]
                        for y in range(3):
                            frame_r[0, x, y] = orot[x, y]
                    place_all(frame_r, frame_p, 0, chunk_c, 0, n_chunks, cw)
                    placed[:] = False
                    top = edge_corrected(top, bx, points, chunk_r, depth_in, chunk, hw, cw,
                                         frame_r, frame_p, placed, held_cylinders, held_parts,
                                         pad)  # fmt: skip
            if top >= cap:
                break
        out[i] = top
    return out


__all__ = ["obstacle_deepest"]
