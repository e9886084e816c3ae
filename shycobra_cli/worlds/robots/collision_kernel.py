"""The numba kernel behind ``collision.CollisionModel.penetration``: the deepest penetration
of each path, one configuration after another (the order of the work, and why: the
``collision`` module's docstring).

Speed without changing a result. Each depth the kernel compares is the same expression, in
the same order of operations, as the plain loop's; what changed is how many get computed:

- each link is screened against its boxes in one pass over them as rows (``box_rows``),
  which LLVM vectorizes, without a sqrt (``_near_boxes``); the plain loop's bounding-sphere
  test then runs, in its order, on the boxes the screen leaves; and a link sees only the
  boxes it can reach from the root at all (``_link_boxes``, once a call);
- a link's spheres are placed only once some test of that link passes;
- frames are read by index, not handed to functions as views (``lr[k]``): each view costs a
  reference count, which was a third of the forward kinematics' time;
- extra culls (a sphere against the other link's bound in the self test; the held object's
  tight bounding sphere and those of each GROUP chunks) skip tests only where every one of
  them would have failed anyway: the bound clears the deepest so far by ``MARGIN``, far more
  than the rounding of anything placed within the arm's reach (~1e-15 m). The plain loop's
  own culls stay as they were: with a held object they decide which points count (a point a
  box reaches counts as deep as it lies in the object), so they must not move."""

from __future__ import annotations

import numba
import numpy as np

from .edge_kernel import edge_corrected
from .kernels import PRISMATIC, box_depth, distance, forward, place_all, place_chunk

MARGIN = 1e-9  # m a bound must clear a test by before it skips it (rounding: ~1e-15 m)
# consecutive chunks of a held cloud (neighbours on its surface) under one more bounding
# sphere: 4 computes the fewest chunk tests for the pear at random postures (8: 45 % more)
GROUP = 4


def box_rows(centre: np.ndarray, rotation: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Boxes as the kernel's (15, B) array: one row per coordinate, so a pass over the boxes
    reads contiguous memory."""
    n = len(centre)
    return np.ascontiguousarray(
        np.concatenate([centre.T, rotation.reshape(n, 9).T, half.T]).reshape(15, n)
    )


@numba.njit(cache=True)
def _near_boxes(px, py, pz, r, rows, k, count, top, near) -> bool:
    """near[j]: whether a sphere may be deeper than ``top`` in box j of the first ``count`` of
    rows[k] (a (15, B) stack as ``box_rows``); whether any may. One vectorized pass without
    sqrt: a box counts as far only if the centre lies outside it by r - top + MARGIN, so no
    box ``box_depth`` would put deeper than ``top`` counts as far."""
    need = r - top + MARGIN
    hit = False
    for b in range(count):
        dx, dy, dz = px - rows[k, 0, b], py - rows[k, 1, b], pz - rows[k, 2, b]
        lx = abs(rows[k, 3, b] * dx + rows[k, 6, b] * dy + rows[k, 9, b] * dz) - rows[k, 12, b]
        ly = abs(rows[k, 4, b] * dx + rows[k, 7, b] * dy + rows[k, 10, b] * dz) - rows[k, 13, b]
        lz = abs(rows[k, 5, b] * dx + rows[k, 8, b] * dy + rows[k, 11, b] * dz) - rows[k, 14, b]
        ox, oy, oz = max(lx, 0.0), max(ly, 0.0), max(lz, 0.0)
        inside = max(lx, max(ly, lz)) < 0.0
        near[b] = inside or (need > 0.0 and ox * ox + oy * oy + oz * oz < need * need)
        hit |= near[b]
    return hit


@numba.njit(cache=True)
def _link_boxes(origin_t, parent, kind, column, value, bound_c, bound_r, link_group,
                allowed, bx, box_g, rows, index, count) -> None:  # fmt: skip
    """Per link k, the boxes it is checked against and may reach from the root at all (in
    order): rows[k] (15, count[k]), their indices index[k]. A link's bounding centre lies
    within the sum of the joint offsets on its way from the root plus its own offset (a
    rotation keeps lengths); a box whose distance from the root exceeds that plus the bounding
    radius (by MARGIN) is never reached: the shoulder's links only ever see the base."""
    n_links = parent.shape[0] + 1
    way = np.zeros(n_links)
    for j in range(parent.shape[0]):
        t = origin_t[j]
        step = np.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
        if kind[j] == PRISMATIC:
            step += abs(value[j]) if column[j] < 0 else np.inf
        way[j + 1] = way[parent[j] + 1] + step
    for k in range(n_links):
        c = bound_c[k]
        reach = way[k] + np.sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) + bound_r[k] + MARGIN
        count[k] = 0
        for b in range(bx.shape[1]):
            if allowed[link_group[k], box_g[b]] or box_depth(0.0, 0.0, 0.0, reach, bx, b) <= 0.0:
                continue
            for a in range(15):
                rows[k, a, count[k]] = bx[a, b]
            index[k, count[k]] = b
            count[k] += 1


@numba.njit(cache=True)
def _ready(k, ready, lr, lp, first, local, sw) -> None:
    """Place link k's spheres (once a state)."""
    if not ready[k]:
        place_all(lr, lp, k, local, first[k], first[k + 1], sw)
        ready[k] = True


@numba.njit(cache=True)
def deepest(
    paths, origin_r, origin_t, axis, kind, parent, column, value, first, local, radius,
    self_radius, bound_c, bound_r, link_group, allowed, self_pairs, held_against, bx, box_g,
    points, chunk_c, chunk_r, depth_in, held_r, held_p, held_link, chunk, cap, floor,
    cylinders, part_boxes, pad,
):  # fmt: skip
    """(N,) deepest penetration of each path (N, S, dof); ``local`` (3, spheres), ``bx``
    (15, B) (``box_rows``), ``points`` (3, H), ``chunk_c`` (3, C): one row a coordinate.
    Signed down to ``-floor``: a path clear of everything by c has -min(c, floor) (every
    depth compared is a radius minus a signed distance, so a clear pair's is minus its gap;
    the culls skip only what cannot exceed the deepest so far, negative or not).
    ``cylinders`` (5, C: radius, height, bottom centre; axes along its frame's z) and
    ``part_boxes`` (15, P) (its frame): the convex parts the held object is made of; a box
    its points reach is corrected up to ``pad`` deeper (``edge_kernel.edge_corrected``)."""
    n, s_states = paths.shape[0], paths.shape[1]
    n_links = origin_r.shape[0] + 1
    n_boxes = bx.shape[1]
    n_points = points.shape[1]
    n_chunks = chunk_r.shape[0]
    out = np.zeros(n)
    lr = np.empty((n_links, 3, 3))
    lp = np.empty((n_links, 3))
    sw = np.empty((3, local.shape[1]))
    bw = np.empty((n_links, 3))
    hw = np.empty((3, n_points))
    cw = np.empty((3, n_chunks))
    m = np.empty((3, 3))
    rj = np.empty((3, 3))
    lo, hi, mid = np.empty(3), np.empty(3), np.empty(3)
    orot = np.empty((1, 3, 3))  # the held object's frame, as a one-frame stack
    opos = np.empty((1, 3))
    ready = np.zeros(n_links, dtype=np.bool_)
    placed = np.zeros(n_chunks, dtype=np.bool_)
    near = np.empty(n_boxes, dtype=np.bool_)
    link_rows = np.empty((n_links, 15, n_boxes))
    link_box = np.empty((n_links, n_boxes), dtype=np.int64)
    n_near = np.empty(n_links, dtype=np.int64)
    _link_boxes(origin_t, parent, kind, column, value, bound_c, bound_r, link_group,
                allowed, bx, box_g, link_rows, link_box, n_near)  # fmt: skip
    # the held object's bounding spheres, its frame: of it all, of each GROUP chunks
    obj_c, obj_r, ow = np.empty((3, 1)), np.empty(1), np.empty((3, 1))
    n_groups = (n_chunks + GROUP - 1) // GROUP
    group_c, group_r, gw = np.empty((3, n_groups)), np.empty(n_groups), np.empty((3, n_groups))
    _bounds(chunk_c, chunk_r, max(n_chunks, 1), obj_c, obj_r)
    _bounds(chunk_c, chunk_r, GROUP, group_c, group_r)
    for i in range(n):
        top = -floor  # the deepest so far along path i
        for st in range(s_states):
            # forward kinematics (position 0 is the root) and the links' bounding spheres
            forward(paths[i, st], origin_r, origin_t, axis, kind, parent, column, value, lr,
                    lp, m, rj)  # fmt: skip
            for k in range(n_links):
                for a in range(3):  # kernels.place on indices
                    bw[k, a] = (lr[k, a, 0] * bound_c[k, 0] + lr[k, a, 1] * bound_c[k, 1]
                                + lr[k, a, 2] * bound_c[k, 2] + lp[k, a])  # fmt: skip
                ready[k] = False
            # links against boxes: the screen, the bounding sphere's depth in the boxes it
            # leaves, then the spheres of a link whose bound reaches deeper than the deepest
            for k in range(n_links):
                if first[k + 1] == first[k]:
                    continue
                x, y, z, r = bw[k, 0], bw[k, 1], bw[k, 2], bound_r[k]
                if not _near_boxes(x, y, z, r, link_rows, k, n_near[k], top, near):
                    continue
                for j in range(n_near[k]):
                    b = link_box[k, j]
                    if not near[j] or box_depth(x, y, z, r, bx, b) <= top:
                        continue
                    _ready(k, ready, lr, lp, first, local, sw)
                    for t in range(first[k], first[k + 1]):
                        d = box_depth(sw[0, t], sw[1, t], sw[2, t], radius[t], bx, b)
                        if d > top:
                            top = d
            # the robot against itself; a sphere of one link too far from the other link's
            # bounding sphere (by MARGIN) is not paired with that link's spheres
            for e in range(self_pairs.shape[0]):
                ka, kb = self_pairs[e, 0], self_pairs[e, 1]
                dx, dy, dz = bw[ka, 0] - bw[kb, 0], bw[ka, 1] - bw[kb, 1], bw[ka, 2] - bw[kb, 2]
                gap = np.sqrt(dx * dx + dy * dy + dz * dz)
                if bound_r[ka] + bound_r[kb] - gap <= top:
                    continue
                _ready(ka, ready, lr, lp, first, local, sw)
                _ready(kb, ready, lr, lp, first, local, sw)
                for ta in range(first[ka], first[ka + 1]):
                    ax, ay, az = sw[0, ta], sw[1, ta], sw[2, ta]
                    dx, dy, dz = ax - bw[kb, 0], ay - bw[kb, 1], az - bw[kb, 2]
                    reach = self_radius[ta] + bound_r[kb] - top + MARGIN
                    if reach <= 0.0 or dx * dx + dy * dy + dz * dz >= reach * reach:
                        continue
                    for tb in range(first[kb], first[kb + 1]):
                        dx, dy, dz = ax - sw[0, tb], ay - sw[1, tb], az - sw[2, tb]
                        d = self_radius[ta] + self_radius[tb] - np.sqrt(dx * dx + dy * dy + dz * dz)
                        if d > top:
                            top = d
            if held_link >= 0 and n_points > 0:
                top = _held(i, top, lr, lp, bw, sw, ready, first, local, radius, bound_r,
                            held_against, bx, points, chunk_c, chunk_r, depth_in, held_r,
                            held_p, held_link, chunk, hw, cw, lo, hi, mid, orot, opos, placed,
                            near, obj_c, obj_r, ow, group_c, group_r,
                            gw)  # fmt: skip
                if cylinders.shape[1] + part_boxes.shape[1] > 0 and pad > 0.0:
                    top = edge_corrected(top, bx, points, chunk_r, depth_in, chunk, hw, cw,
                                         orot, opos, placed, cylinders, part_boxes,
                                         pad)  # fmt: skip
            if top >= cap:
                break
        out[i] = top
    return out


@numba.njit(cache=True)
def _apart(x, y, z, need, pts, j) -> bool:
    """Whether (x, y, z) is at least ``need`` from pts[:, j] (squared: no sqrt)."""
    dx, dy, dz = x - pts[0, j], y - pts[1, j], z - pts[2, j]
    return need <= 0.0 or dx * dx + dy * dy + dz * dz >= need * need


@numba.njit(cache=True)
def _bounds(centre, radius, size, out_c, out_r) -> None:
    """Bounding spheres of each ``size`` consecutive spheres (centre (3, C), radius (C,))."""
    for g in range(out_r.shape[0]):
        start, stop = g * size, min(radius.shape[0], (g + 1) * size)
        for a in range(3):
            lo, hi = np.inf, -np.inf
            for c in range(start, stop):
                lo, hi = min(lo, centre[a, c]), max(hi, centre[a, c])
            out_c[a, g] = (lo + hi) / 2
        out_r[g] = 0.0
        for c in range(start, stop):
            dx, dy, dz = (
                centre[0, c] - out_c[0, g],
                centre[1, c] - out_c[1, g],
                centre[2, c] - out_c[2, g],
            )
            out_r[g] = max(out_r[g], np.sqrt(dx * dx + dy * dy + dz * dz) + radius[c])


@numba.njit(cache=True)
def _held(
    i, top, lr, lp, bw, sw, ready, first, local, radius, bound_r, held_against, bx, points,
    chunk_c, chunk_r, depth_in, held_r, held_p, held_link, chunk, hw, cw, lo, hi, mid, orot,
    opos, placed, near, obj_c, obj_r, ow, group_c, group_r, gw,
):  # fmt: skip
    """The held object of path i against the boxes and the arm: its surface points, in chunks
    with bounding spheres; a chunk's points are placed only when its sphere is hit. Returns
    the deepest so far, ``top`` included.

    Before a chunk's test, two sound culls (``obj_c``/``obj_r``: the whole object's tight
    bounding sphere, ``group_c``/``group_r``: each GROUP chunks', object frame): the plain
    loop's own bound for the whole object (the box around the chunks' spheres) is loose, so
    the hand's link next to the object passed it at every state and its spheres were tested
    against every chunk."""
    n_links, n_boxes = lr.shape[0], bx.shape[1]
    n_points, n_chunks = points.shape[1], chunk_r.shape[0]
    n_groups = group_r.shape[0]
    # the object's frame: the link's frame times the object's frame in it
    h = held_link
    for x in range(3):  # the 3 × 3 products on indices (as in kernels.forward)
        for y in range(3):
            orot[0, x, y] = (lr[h, x, 0] * held_r[i, 0, y] + lr[h, x, 1] * held_r[i, 1, y]
                             + lr[h, x, 2] * held_r[i, 2, y])  # fmt: skip
        opos[0, x] = (lr[h, x, 0] * held_p[i, 0] + lr[h, x, 1] * held_p[i, 1]
                      + lr[h, x, 2] * held_p[i, 2] + lp[h, x])  # fmt: skip
    place_all(orot, opos, 0, chunk_c, 0, n_chunks, cw)
    place_all(orot, opos, 0, group_c, 0, n_groups, gw)
    place_all(orot, opos, 0, obj_c, 0, 1, ow)
    placed[:] = False
    for d3 in range(3):  # in locals: lo and hi in memory were a store per chunk, a µs a state
        a, b = np.inf, -np.inf
        for c in range(n_chunks):
            a, b = min(a, cw[d3, c] - chunk_r[c]), max(b, cw[d3, c] + chunk_r[c])
        lo[d3], hi[d3] = a, b
    for d3 in range(3):
        mid[d3] = (lo[d3] + hi[d3]) / 2
    reach = distance(lo, hi) / 2
    hit = _near_boxes(mid[0], mid[1], mid[2], reach, bx.reshape((1, 15, n_boxes)), 0, n_boxes,
                      top, near)  # fmt: skip
    for b in range(n_boxes if hit else 0):
        if (
            not near[b]
            or box_depth(mid[0], mid[1], mid[2], reach, bx, b) <= top
            or box_depth(ow[0, 0], ow[1, 0], ow[2, 0], obj_r[0], bx, b) <= top - MARGIN
        ):
            continue
        for g in range(n_groups):
            if box_depth(gw[0, g], gw[1, g], gw[2, g], group_r[g], bx, b) <= top - MARGIN:
                continue
            for c in range(g * GROUP, min(n_chunks, (g + 1) * GROUP)):
                if box_depth(cw[0, c], cw[1, c], cw[2, c], chunk_r[c], bx, b) <= top:
                    continue
                place_chunk(c, chunk, n_points, placed, orot, opos, points, hw)
                for t in range(c * chunk, min(n_points, (c + 1) * chunk)):
                    d = box_depth(hw[0, t], hw[1, t], hw[2, t], 0.0, bx, b)
                    if d > 0.0 and depth_in[t] > d:
                        d = depth_in[t]
                    if d > top:
                        top = d
    for k in range(n_links):
        if not held_against[k] or first[k + 1] == first[k]:
            continue
        dx, dy, dz = bw[k, 0] - mid[0], bw[k, 1] - mid[1], bw[k, 2] - mid[2]
        if bound_r[k] + reach - np.sqrt(dx * dx + dy * dy + dz * dz) <= top:
            continue
        _ready(k, ready, lr, lp, first, local, sw)
        for ta in range(first[k], first[k + 1]):
            x, y, z = sw[0, ta], sw[1, ta], sw[2, ta]
            dx, dy, dz = x - mid[0], y - mid[1], z - mid[2]
            if radius[ta] + reach - np.sqrt(dx * dx + dy * dy + dz * dz) <= top:
                continue
            if _apart(x, y, z, radius[ta] + obj_r[0] - top + MARGIN, ow, 0):
                continue
            for g in range(n_groups):
                if _apart(x, y, z, radius[ta] + group_r[g] - top + MARGIN, gw, g):
                    continue
                for c in range(g * GROUP, min(n_chunks, (g + 1) * GROUP)):
                    dx, dy, dz = x - cw[0, c], y - cw[1, c], z - cw[2, c]
                    if radius[ta] + chunk_r[c] - np.sqrt(dx * dx + dy * dy + dz * dz) <= top:
                        continue
                    place_chunk(c, chunk, n_points, placed, orot, opos, points, hw)
                    for t in range(c * chunk, min(n_points, (c + 1) * chunk)):
                        dx, dy, dz = x - hw[0, t], y - hw[1, t], z - hw[2, t]
                        d = radius[ta] - np.sqrt(dx * dx + dy * dy + dz * dz)
                        if d > 0.0 and depth_in[t] > d:
                            d = depth_in[t]
                        if d > top:
                            top = d
    return top


__all__ = ["MARGIN", "box_rows", "deepest"]
