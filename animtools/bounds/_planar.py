"""Hulls in a plane: a flat input, and the in-plane step of gift wrapping.

* :func:`_quickhull_2d` -- quickhull in the plane, every edge split per pass.
* :func:`_jarvis_march` -- the book's gift wrapping in two dimensions
  (B.2.10, after step 4), for a flat input and for each face of the 3-D wrap.
* :func:`_low_dimensional` -- the hull of a point, a segment or a polygon.
"""

import numpy as np

from .._arrays import row_blocks
from ..errors import DegenerateGeometryError
from ._grouped import _first_max, _group_starts
from ._hull_frame import _NUMBERS_PER_ROW, _plane_frame, _segment_ends
from ._hull_result import _assemble


def _quickhull_2d(X, simplex, eps):
    """Counter-clockwise hull of coplanar points: all edges split per pass.

    In the plane no two edges compete for a point, so every edge with
    outside points is split at its farthest one in the same numpy pass.
    """
    origin, u, v = _plane_frame(X, simplex)
    P = np.empty((X.shape[0], 2))
    for rows in row_blocks(X.shape[0], _NUMBERS_PER_ROW):
        block = X[rows] - origin
        P[rows, 0] = block @ u
        P[rows, 1] = block @ v
    a = int(np.argmin(P[:, 0]))
    b = int(np.argmax(P[:, 0]))
    successor = np.full(X.shape[0], -1, dtype=np.int64)
    successor[a], successor[b] = b, a

    def outside(pid, s, t):
        edge = P[t] - P[s]
        length = np.sqrt(np.sum(edge * edge, axis=-1))
        rel = P[pid] - P[s]
        # Distance to the right of s -> t: outside a counter-clockwise hull.
        return (rel[:, 0] * edge[:, 1] - rel[:, 1] * edge[:, 0]) / length

    ids = np.arange(X.shape[0])
    s = np.full(ids.size, a)
    t = np.full(ids.size, b)
    d_ab = outside(ids, s, t)
    pid = np.concatenate([ids[d_ab > eps], ids[d_ab < -eps]])
    ps = np.concatenate([np.full(np.count_nonzero(d_ab > eps), a), np.full(np.count_nonzero(d_ab < -eps), b)])
    pdist = np.concatenate([d_ab[d_ab > eps], -d_ab[d_ab < -eps]])
    while pid.size:
        order = np.argsort(ps, kind="stable")
        pid, ps, pdist = pid[order], ps[order], pdist[order]
        starts = _group_starts(ps)
        first, _ = _first_max(pdist, starts)
        edge_s = ps[starts]
        edge_t = successor[edge_s]
        apex = pid[first]
        successor[edge_s] = apex
        successor[apex] = edge_t
        group = np.searchsorted(starts, np.arange(pid.size), side="right") - 1
        c = apex[group]
        d1 = outside(pid, ps, c)
        d2 = outside(pid, c, edge_t[group])
        left = (d1 >= d2) & (d1 > eps)
        right = (d2 > d1) & (d2 > eps)
        keep = (left | right) & (pid != c)
        left, right = left[keep], right[keep]
        pid, ps, c = pid[keep], ps[keep], c[keep]
        ps = np.where(left, ps, c)
        pdist = np.where(left, d1[keep], d2[keep])
    ring = [a]
    nxt = successor.tolist()
    while nxt[ring[-1]] != a and len(ring) <= X.shape[0]:
        ring.append(nxt[ring[-1]])
    return _drop_collinear_2d(P, np.array(ring, dtype=np.int64), eps)


def _drop_collinear_2d(P, ring, eps):
    """Remove ring vertices within ``eps`` of the line through their neighbours."""
    changed = True
    while changed and ring.size > 3:
        changed = False
        prev = P[np.roll(ring, 1)]
        nxt = P[np.roll(ring, -1)]
        here = P[ring]
        edge = nxt - prev
        length = np.sqrt(np.sum(edge * edge, axis=1))
        rel = here - prev
        # How far each vertex bulges out of its neighbours' chord (to the
        # right of prev -> next, outside a counter-clockwise ring).
        height = edge[:, 1] * rel[:, 0] - edge[:, 0] * rel[:, 1]
        flat = height <= eps * np.where(length > 0, length, 1.0)
        if flat.any():
            # Remove one of each run of flat vertices per pass, so two
            # neighbours are never both judged against each other.
            i = int(np.flatnonzero(flat)[0])
            ring = np.delete(ring, i)
            changed = True
    return ring


def _jarvis_march(P, eps, start_edge=None):
    """B.2.10 after step 4: wrap coplanar points into a convex polygon.

    ``P`` (m, 2) are in-plane coordinates of the points.  From the
    current edge (s -> t), the next vertex is the point with the smallest
    turn away from the edge's direction; points within ``eps`` of that new
    edge's line are collinear with it, and the farthest of them is taken,
    so polygons are strictly convex.  With ``start_edge`` (positions in P)
    the march starts on that edge and ends when it returns to its first
    point, as the book describes; otherwise it starts at the lowest point.
    Returns positions into P, counter-clockwise, or None if the march did
    not close (inconsistent input within the tolerance).
    """
    m = P.shape[0]
    if start_edge is None:
        low = np.flatnonzero(P[:, 1] <= P[:, 1].min())
        first = int(low[np.argmin(P[low, 0])])
        ring = [first]
        direction = np.array([1.0, 0.0])
        goal = first
    else:
        s, t = start_edge
        ring = [s, t]
        direction = P[t] - P[s]
        goal = s
    visited = set(ring[1:])
    for _ in range(m + 1):
        here = ring[-1]
        rel = P - P[here]
        length = np.sqrt(np.sum(direction * direction))
        along = (rel @ direction) / length
        across = (direction[0] * rel[:, 1] - direction[1] * rel[:, 0]) / length
        turn = np.arctan2(across, along)
        turn = np.where(turn < 0, turn + 2 * np.pi, turn)
        # Points collinear with the current edge, ahead of it, make no turn.
        turn = np.where((np.abs(across) <= eps) & (along > eps), 0.0, turn)
        distance = np.sqrt(np.sum(rel * rel, axis=1))
        turn[distance <= eps] = np.inf
        best = int(np.argmin(turn))
        if not np.isfinite(turn[best]):
            return None
        edge = rel[best]
        edge_length = distance[best]
        reach = rel @ edge / edge_length
        off_line = np.abs(edge[0] * rel[:, 1] - edge[1] * rel[:, 0]) / edge_length
        collinear = np.flatnonzero((off_line <= eps) & (reach > eps))
        if collinear.size:
            best = int(collinear[np.argmax(reach[collinear])])
        if best == goal:
            return np.array(ring, dtype=np.int64)
        if best in visited:
            return None
        direction = P[best] - P[here]
        ring.append(best)
        visited.add(best)
    return None


def _jarvis_2d(X, simplex, eps):
    """Gift wrapping of a flat point set in its own plane (CCW, indices)."""
    origin, u, v = _plane_frame(X, simplex)
    rel = X - origin
    P = np.column_stack([rel @ u, rel @ v])
    ring = _jarvis_march(P, eps)
    if ring is None:
        raise DegenerateGeometryError("gift wrapping of the flat point set did not close")
    return ring


def _low_dimensional(array, frame, dimension, simplex, polygon_2d):
    """The hull of a point, a segment or a flat set; ``polygon_2d`` wraps the flat one."""
    if dimension == 0:
        return _assemble(array, frame, 0, [0], {})
    if dimension == 1:
        return _assemble(array, frame, 1, _segment_ends(frame.X, *simplex), {})
    ring = polygon_2d(frame.X, simplex, frame.eps)
    return _assemble(array, frame, 2, ring, {ring.size: ring[None, :]})
