"""The reference hull method: the book's gift wrapping over planar faces.

Parent B.2.10 steps 1-3 find a first supporting plane through the highest
point (Figs. B.24 and B.25), step 4 wraps a face across each unmatched
edge.  As the text after step 4 asks, each face is the convex polygon of
all points within the tolerance of its plane, wrapped in that plane the
same way (``_planar._jarvis_march``).  O(n h), hence the work limit.
"""

from collections import deque

import numpy as np

from .._arrays import cross3, unit_vectors, vector_norm
from ..errors import DegenerateGeometryError, InvalidInputError
from ._hull_frame import _extreme_indices, _Frame, _perpendicular, _spread
from ._hull_result import _assemble
from ._planar import _jarvis_2d, _jarvis_march, _low_dimensional

#: Most work gift wrapping may do, in faces wrapped times input points (each
#: face costs a few passes over every point): about 5 s, reached by a
#: sphere of ~2,000 points, all on the hull.  20,000 would take 4 minutes.
GIFT_WRAP_WORK_LIMIT = 10_000_000


def _highest_triangle(X, eps):
    """B.2.10 steps 1-3: a first supporting plane through the highest point.

    Step 1 takes the point of largest y.  Step 2 takes the point whose line
    from it makes the smallest angle with the horizontal plane (largest y
    component of the unit direction; Fig. B.25 compares v.y).  Step 3 turns
    the plane containing that line about it until it meets a point: the
    plane whose normal (perpendicular to the line, y > 0) is most nearly
    vertical.  Returns (p1, p2, outward unit normal).
    """
    p1 = int(np.argmax(X[:, 1]))
    rel = X - X[p1]
    length = vector_norm(rel)
    slope = np.where(length > 0, rel[:, 1] / np.where(length > 0, length, 1.0), -np.inf)
    p2 = int(np.argmax(slope))
    line = unit_vectors(rel[p2], "B.2.10 step 2 edge")
    across = rel - np.outer(rel @ line, line)
    normals = cross3(np.broadcast_to(line, across.shape), across)
    lengths = vector_norm(normals)
    usable = lengths > eps
    normals = normals / np.where(usable, lengths, 1.0)[:, None]
    normals *= np.where(normals[:, 1] < 0, -1.0, 1.0)[:, None]
    height = np.where(usable, normals[:, 1], -np.inf)
    p3 = int(np.argmax(height))
    return p1, p2, normals[p3]


# Single 3-vectors in the per-face loop: _arrays.cross3 and unit_vectors
# cost 10 and 19 us a call against 2 and 3 us for these, which made gift
# wrapping of a sphere 1.5 to 2 times slower (100 points: 22 -> 44 ms,
# 2,000 points: 0.93 -> 1.38 s).


def _unit3(v, what):
    """``v / |v|`` for one 3-vector of local (|x| <= ~2) coordinates."""
    length = float(np.sqrt(v @ v))
    if length == 0.0:
        raise DegenerateGeometryError(f"{what} has zero length")
    return v / length


def _cross(a, b):
    """Cross product of two single 3-vectors (Eq. B.25)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _planar_face(X, eps, anchor, normal, start_edge=None, apex=None):
    """All points within ``eps`` of the plane, wrapped into a CCW polygon.

    The plane first found through an edge and one point tilts with their
    rounding over its distance from the edge; refitted to all the points
    found on it (least squares), it no longer depends on which one spanned
    it.  Wrapping across ``start_edge`` the refit only turns the plane about
    that edge, which belongs to the face whatever the rounding.
    Returns the ring (indices into X) and the refitted unit normal.
    """
    rel = X - X[anchor]
    on_plane, normal = _fit_face_plane(X, rel, eps, anchor, normal, start_edge, apex)
    if start_edge is not None and on_plane.size == 3:
        # Three points: the face is their triangle, already known to turn
        # the right way round the edge it was wrapped from.
        s, t = start_edge
        rest = [int(p) for p in on_plane if p != s and p != t]
        if len(rest) == 1 and _cross(X[t] - X[s], X[rest[0]] - X[s]) @ normal > 0:
            return np.array([s, t, rest[0]], dtype=np.int64), normal
    return _wrap_face(X, rel[on_plane], on_plane, eps, normal, start_edge), normal


def _fit_face_plane(X, rel, eps, anchor, normal, start_edge, apex):
    """The points within ``eps`` of the plane and the plane refitted to them.

    A free face is refitted through the points' centroid (the smallest
    singular vector); one wrapped across ``start_edge`` keeps that edge
    and ``apex`` on it and only turns about the edge.  Up to four refits,
    until the set of points on the plane stops changing.
    """
    on_plane = np.flatnonzero(np.abs(rel @ normal) <= eps)
    if start_edge is not None:
        forced = list(start_edge) + ([] if apex is None else [apex])
        on_plane = np.union1d(on_plane, forced)
        axis = _unit3(X[start_edge[1]] - X[start_edge[0]], "hull edge")
        across = _cross(axis, normal)
    for _ in range(4):
        if on_plane.size < 4:
            break
        if start_edge is None:
            centre = X[on_plane].mean(axis=0)
            fitted = np.linalg.svd(X[on_plane] - centre, full_matrices=False)[2][2]
        else:
            centre = X[anchor]
            flat = np.column_stack([rel[on_plane] @ across, rel[on_plane] @ normal])
            line = np.linalg.svd(flat, full_matrices=False)[2][1]
            fitted = _unit3(line[0] * across + line[1] * normal, "hull face")
        normal = fitted if fitted @ normal >= 0 else -fitted
        refit = np.flatnonzero(np.abs((X - centre) @ normal) <= eps)
        if start_edge is not None:
            refit = np.union1d(refit, forced)
            across = _cross(axis, normal)
        if np.array_equal(refit, on_plane):
            break
        on_plane = refit
    return on_plane, normal


def _wrap_face(X, rel, on_plane, eps, normal, start_edge):
    """The face's points ``on_plane`` (``rel`` from the anchor) wrapped in their plane.

    Returns the counter-clockwise ring as indices into X; across
    ``start_edge`` the march starts on that edge, as the book describes.
    """
    u = _perpendicular(normal) if start_edge is None else X[start_edge[1]] - X[start_edge[0]]
    u = _unit3(u - (u @ normal) * normal, "in-plane axis")
    v = _cross(normal, u)
    P = np.column_stack([rel @ u, rel @ v])
    ring = None
    if start_edge is not None:
        # Points behind the edge (on the wrapped face's side) can only be
        # within the tolerance of both planes; they belong to that face.
        base = np.flatnonzero(on_plane == start_edge[0])[0]
        ahead = (P[:, 1] - P[base, 1]) >= -eps
        on_plane, P = on_plane[ahead], P[ahead]
        position = {int(p): i for i, p in enumerate(on_plane)}
        s, t = start_edge
        if s in position and t in position:
            ring = _jarvis_march(P, eps, (position[s], position[t]))
    if ring is None:
        ring = _jarvis_march(P, eps)
    if ring is None or ring.size < 3:
        raise DegenerateGeometryError("gift wrapping could not close a face polygon")
    return on_plane[ring]


class _Wrapping:
    """The faces wrapped so far and the edges still open (Fig. B.25).

    Fig. B.25 keeps a matched flag per triangle edge and searches the list
    for the reverse edge; a dictionary of open directed edges does the same
    (an edge is matched when its reverse is added), and a queue visits the
    unmatched ones in the order found.
    """

    def __init__(self):
        self.faces, self.normals = [], []
        self.known = {}          # sorted vertex tuple -> face position
        self.open_edges = {}     # directed edge -> the face it belongs to
        self.queue = deque()

    def add(self, ring, face_normal):
        """Add a face and mark its edges matched or open."""
        self.known[tuple(sorted(ring.tolist()))] = len(self.faces)
        self.faces.append(ring)
        self.normals.append(face_normal)
        ids = ring.tolist()
        for a, b in zip(ids, ids[1:] + ids[:1]):
            # The book's matched/unmatched marks: an edge is matched once
            # its reverse belongs to another face.
            if (b, a) in self.open_edges:
                del self.open_edges[(b, a)]
            else:
                self.open_edges[(a, b)] = len(self.faces) - 1
                self.queue.append((a, b))

    def close(self, a, b):
        """Mark the edge a-b matched both ways (its far face is already there)."""
        self.open_edges.pop((a, b), None)
        self.open_edges.pop((b, a), None)


def _face_across(X, eps, a, b, normal):
    """B.2.10 step 4: the face beyond the open edge a -> b of a face with ``normal``.

    The face's plane turns about the edge until it meets a point: the
    smallest dihedral turn (the book's largest cosine between the two
    faces' normals).  Returns the new face's ring and normal.
    """
    edge = _unit3(X[b] - X[a], "hull edge")
    # A refitted normal is perpendicular to the edge only to within the
    # tolerance; the turn is measured in the plane exactly across it.
    n = _unit3(normal - (normal @ edge) * edge, "hull face normal")
    outward = _cross(edge, n)
    rel = X - X[a]
    x = rel @ outward
    y = rel @ n
    reach = np.hypot(x, y)
    turn = np.arctan2(-y, x)
    # The face's own points lie behind the edge at a half turn; rounding
    # must not put them at -pi, before every real candidate.
    turn[turn < -np.pi / 2] += 2 * np.pi
    turn[reach <= eps] = np.inf
    turn[[a, b]] = np.inf
    q = int(np.argmin(turn))
    if not np.isfinite(turn[q]):
        raise DegenerateGeometryError("gift wrapping found no point beyond an edge")
    new_normal = _unit3(x[q] * n - y[q] * outward, "hull face")
    return _planar_face(X, eps, a, new_normal, start_edge=(b, a), apex=q)


def _check_work(faces, point_count):
    """Stop a wrap that cannot close or would exceed :data:`GIFT_WRAP_WORK_LIMIT`."""
    if faces > 2 * point_count + 8:
        raise DegenerateGeometryError("gift wrapping did not close the hull")
    budget = max(1, GIFT_WRAP_WORK_LIMIT // point_count)
    if faces >= budget:
        raise InvalidInputError(
            f"gift wrapping is O(n h): {point_count:,} points with more than {budget:,} faces exceed its "
            f"limit of {GIFT_WRAP_WORK_LIMIT:,} faces x points (a few seconds); use convex_hull, "
            "the fast method, which gives the same hull")


def _gift_wrap_3d(X, eps):
    """B.2.10 step 4 over planar faces: wrap a face across each open edge.

    Returns the rings (indices into X).
    """
    # A hull has at least four faces: a budget below that refuses at once
    # rather than after a few passes over millions of points.
    _check_work(3, X.shape[0])
    p1, _, normal = _highest_triangle(X, eps)
    wrapping = _Wrapping()
    wrapping.add(*_planar_face(X, eps, p1, normal))
    while wrapping.queue:
        a, b = wrapping.queue.popleft()
        if (a, b) not in wrapping.open_edges:
            continue
        _check_work(len(wrapping.faces), X.shape[0])
        ring, new_normal = _face_across(X, eps, a, b, wrapping.normals[wrapping.open_edges[(a, b)]])
        ids = ring.tolist()
        if b not in ids or ids[(ids.index(b) + 1) % len(ids)] != a:
            raise DegenerateGeometryError(
                "gift wrapping is inconsistent within the tolerance (face does not meet its edge)")
        if tuple(sorted(ids)) in wrapping.known:
            # Found again from another edge: only possible within the
            # tolerance; the face is already there, so the edge is closed.
            wrapping.close(a, b)
            continue
        wrapping.add(ring, new_normal)
    if wrapping.open_edges:
        raise DegenerateGeometryError("gift wrapping left unmatched edges")
    return wrapping.faces


def _gift_wrap(array, frame):
    """The gift-wrapping builder for ``_escalating``: the hull of the distinct points."""
    _, first = np.unique(array, axis=0, return_index=True)
    first = np.sort(first)
    X = frame.X[first]
    dimension, simplex = _spread(X, frame.eps, _extreme_indices(X))
    if dimension < 3:
        local = _Frame(X, frame.centre, frame.exponent, frame.eps, frame.tol_abs)
        hull = _low_dimensional(array[first], local, dimension, simplex, _jarvis_2d)
        faces = {len(f): first[hull.vertex_indices[np.array(f)]][None, :] for f in hull.faces}
        return _assemble(array, frame, dimension, first[hull.vertex_indices], faces)
    faces = _gift_wrap_3d(X, frame.eps)
    groups = {}
    for ring in faces:
        groups.setdefault(ring.size, []).append(first[ring])
    polygons = {size: np.array(rows, dtype=np.int64) for size, rows in groups.items()}
    vertex_ids = np.unique(np.concatenate([rows.ravel() for rows in polygons.values()]))
    return _assemble(array, frame, 3, vertex_ids, polygons, with_groups=True)
