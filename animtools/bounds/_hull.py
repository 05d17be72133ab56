"""Convex hulls of point sets (Parent, Appendix B.2.10 "Convex hull").

Two methods build the same hull:

* :func:`gift_wrap_hull` is the book's gift wrapping (B.2.10 steps 1-4,
  Figs. B.24 and B.25), extended as the text after step 4 asks: the points
  on each supporting plane form one convex polygon, wrapped in the plane
  the same way.  It is the reference method: O(n h), capped at
  :data:`GIFT_WRAP_WORK_LIMIT` (a few seconds, ~2,000 hull points).
* :func:`convex_hull` is a numpy-vectorised quickhull for real meshes: it
  discards the points inside the hull of the extreme points along 26
  directions in one pass, then inserts many independent points per numpy
  pass (each with its own region of visible faces), so even a sphere whose
  every point is a vertex costs O(n log n) work in a few hundred passes.

Both return a :class:`ConvexHull` of true planar polygons: coplanar
triangles are merged (:func:`merge_coplanar`), points on a face or an edge
are not vertices, and every face is strictly convex and listed
counter-clockwise seen from outside.  Planarity is judged with a tolerance
relative to the model's size (its bounding-box diagonal), so a scaled,
rotated or translated copy gives the same combinatorics.

Degenerate input gets a defined result: duplicates are ignored (a vertex
is the first occurrence of its coordinates), a single distinct point gives
``dimension`` 0, collinear points a segment (``dimension`` 1, two vertices,
no faces), coplanar points one flat polygon (``dimension`` 2, volume 0).
Empty input and NaN/inf raise :class:`~animtools.errors.InvalidInputError`.
Points degenerate just above the tolerance (a rotated lattice, float32
coordinates) cannot be resolved by rounding at that tolerance: the result
is checked, rebuilt at ten times the tolerance if it is inconsistent, and
reports the tolerance it used.
"""

from collections import deque
from typing import NamedTuple

import numpy as np

from .._arrays import as_float_array, cross3, describe, unit_vectors, vector_norm
from ..errors import DegenerateGeometryError, InvalidInputError

__all__ = [
    "DEFAULT_TOLERANCE",
    "GIFT_WRAP_WORK_LIMIT",
    "ConvexHull",
    "convex_hull",
    "gift_wrap_hull",
    "merge_coplanar",
]

#: Default planarity tolerance, as a fraction of the bounding-box diagonal.
DEFAULT_TOLERANCE = 1e-12

# A relative tolerance below a few rounding errors of a unit-sized
# coordinate cannot be honoured: distances themselves carry that much noise.
_TOLERANCE_FLOOR = 16 * np.finfo(np.float64).eps

# Rows per block when a pass streams over all input points: large enough to
# amortise numpy's call overhead, small enough to stay in cache.
_BLOCK = 1 << 14


# ---------------------------------------------------------------------------
# result type


class ConvexHull(NamedTuple):
    """Convex hull of a point set (Parent B.2.10), as planar polygons.

    ``vertices`` (k, 3) are hull vertex coordinates, ``vertex_indices`` (k,)
    their indices in the input (the first occurrence of duplicated
    coordinates), in increasing order.  ``faces`` is a list of 1-D int
    arrays, each a strictly convex polygon of indices into ``vertices``,
    counter-clockwise seen from outside; ``normals`` (f, 3) are the unit
    outward normals and ``offsets`` (f,) the plane offsets, n . x = d.
    ``dimension`` is 3 for a solid, 2 for a flat polygon (one face, its
    normal chosen with its largest component positive), 1 for a segment and
    0 for a point.  ``tolerance`` is the absolute distance used to decide
    planarity (relative tolerance times the bounding-box diagonal).
    """

    vertices: np.ndarray
    vertex_indices: np.ndarray
    faces: list
    normals: np.ndarray
    offsets: np.ndarray
    dimension: int
    tolerance: float

    def triangles(self):
        """Fan triangulation (t, 3) of the faces, indices into ``vertices``.

        Each polygon (v0, v1, ..., vk) gives (v0, vi, vi+1); the triangles
        keep the faces' counter-clockwise orientation.
        """
        pieces = []
        for rows in _faces_by_size(self.faces).values():
            k = rows.shape[1]
            fan = np.empty((rows.shape[0], k - 2, 3), dtype=np.int64)
            fan[:, :, 0] = rows[:, :1]
            fan[:, :, 1] = rows[:, 1:-1]
            fan[:, :, 2] = rows[:, 2:]
            pieces.append(fan.reshape(-1, 3))
        if not pieces:
            return np.empty((0, 3), dtype=np.int64)
        return np.concatenate(pieces)

    @property
    def area(self):
        """Surface area (the polygon's area for a flat hull, 0 below that)."""
        if self.dimension < 2:
            return 0.0
        corners = self.vertices[self.triangles()]
        doubled = cross3(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        return float(np.sum(vector_norm(doubled)) / 2.0)

    @property
    def volume(self):
        """Enclosed volume (0 unless ``dimension`` is 3).

        Sum of the tetrahedra from the vertex centroid to each fan triangle;
        the centroid as origin keeps the determinants free of cancellation.
        """
        if self.dimension < 3:
            return 0.0
        corners = self.vertices[self.triangles()] - np.mean(self.vertices, axis=0)
        det = np.einsum("ij,ij->i", corners[:, 0], cross3(corners[:, 1], corners[:, 2]))
        return float(np.sum(det) / 6.0)

    def contains(self, points, tolerance=None):
        """Boolean mask: which ``points`` (..., 3) lie inside the hull.

        A point is inside when it lies at most ``tolerance`` (an absolute
        distance) outside every face plane.  The default is three times the
        hull's ``tolerance``: a point is dropped within the tolerance of a
        triangle, and merged faces are planar within twice it.  For a flat
        hull the planes are the polygon's plane (both sides) and its edges;
        for a segment or a point, planes bounding it in all three
        directions.  The cost is O(points x faces).
        """
        points = as_float_array(points, "points", trailing=(3,))
        tol = 3 * self.tolerance if tolerance is None else _nonnegative(tolerance, "tolerance")
        # Planes through the vertices measured from their centroid: a model
        # far from the origin is tested as accurately as one around it
        # (``offsets`` in input units carry the rounding of |x|, not |x - c|).
        centre = np.mean(self.vertices, axis=0)
        normals, local_offsets = self._halfspaces(self.vertices - centre)
        flat = points.reshape(-1, 3)
        inside = np.ones(flat.shape[0], dtype=bool)
        # Blocks of points times blocks of planes, ~1M numbers each: the
        # test is O(points x faces) and must not hold that product at once.
        plane_block = min(max(1, normals.shape[0]), 4096)
        point_block = max(1, (1 << 20) // plane_block)
        for start in range(0, flat.shape[0], point_block):
            block = flat[start:start + point_block] - centre
            verdict = inside[start:start + point_block]
            for first in range(0, normals.shape[0], plane_block):
                excess = block @ normals[first:first + plane_block].T
                excess -= local_offsets[first:first + plane_block]
                verdict &= np.all(excess <= tol, axis=1)
        return inside.reshape(points.shape[:-1])

    def _halfspaces(self, vertices):
        """Unit normals and offsets bounding the hull of ``vertices``."""
        if self.dimension == 3:
            offsets = np.zeros(len(self.faces))
            for rows in _faces_by_size(self.faces, with_index=True).values():
                index, rows = rows
                level = np.einsum("ijk,ik->ij", vertices[rows], self.normals[index])
                offsets[index] = level.mean(axis=1)
            return self.normals, offsets
        if self.dimension == 2:
            normal = self.normals[0]
            ring = vertices[self.faces[0]]
            level = float(np.mean(ring @ normal))
            edges = np.roll(ring, -1, axis=0) - ring
            outward = unit_vectors(cross3(edges, normal[None, :]), "hull edge")
            normals = np.vstack([normal, -normal, outward])
            offsets = np.concatenate([[level, -level], np.einsum("ij,ij->i", outward, ring)])
            return normals, offsets
        if self.dimension == 1:
            start, end = vertices
            axis = unit_vectors(end - start, "hull segment")
            side = _perpendicular(axis)
            other = cross3(axis, side)
            normals = np.array([axis, -axis, side, -side, other, -other])
            offsets = np.array([axis @ end, -(axis @ start), side @ start, -(side @ start),
                                other @ start, -(other @ start)])
            return normals, offsets
        point = vertices[0]
        normals = np.vstack([np.eye(3), -np.eye(3)])
        return normals, normals @ point


# ---------------------------------------------------------------------------
# argument handling and shared set-up


def _nonnegative(value, name):
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {describe(value)}") from None
    if not np.isfinite(number) or number < 0:
        raise InvalidInputError(f"{name} must be a finite number >= 0, got {describe(number)}")
    return number


def _relative_tolerance(tolerance):
    if tolerance is None:
        return DEFAULT_TOLERANCE
    number = _nonnegative(tolerance, "tolerance")
    if number >= 1:
        raise InvalidInputError(
            f"tolerance is relative to the model's size and must be < 1, got {describe(number)}")
    return max(number, _TOLERANCE_FLOOR)


def _checked_points(points):
    array = as_float_array(points, "points", finite=False)
    if array.size == 0:
        raise InvalidInputError("points is empty: a convex hull needs at least one point")
    if array.ndim != 2 or array.shape[1] != 3:
        raise InvalidInputError(f"points must have shape (n, 3), got shape {array.shape}")
    bad = ~np.isfinite(array)
    if bad.any():
        rows = np.flatnonzero(bad.any(axis=1))
        raise InvalidInputError(
            f"points contains {int(np.count_nonzero(bad))} NaN or infinite coordinate(s)"
            f" in {rows.size} of {array.shape[0]} point(s) (first at index {int(rows[0])})")
    return array


class _Frame(NamedTuple):
    """Points centred on their bounding box and scaled by a power of two."""

    X: np.ndarray        # (n, 3) local coordinates, every |component| <= 1
    centre: np.ndarray   # bounding-box centre in input units
    exponent: int        # input = centre + X * 2**exponent
    eps: float           # absolute tolerance in local units
    tol_abs: float       # the same in input units
    # Tolerance the quickhull's visibility tests use (local units); None:
    # ``eps``.  Finer than ``eps`` (see :func:`_escalating`).
    build_eps: float = None


def _local_frame(array, relative):
    """Local coordinates for every orientation test (robust far from origin).

    Centring on the bounding box removes the translation from every later
    subtraction, and scaling by a power of two is exact; the tolerance then
    becomes a plain number relative to a model of size ~1.
    """
    low = array.min(axis=0)
    high = array.max(axis=0)
    # Halves first: high - low itself may overflow for |x| ~ 1e308.
    centre = low / 2 + high / 2
    half = high / 2 - low / 2
    largest = float(np.max(half))
    if largest == 0.0:
        return None
    exponent = int(np.frexp(largest)[1])
    if -1000 < exponent < 1000:
        X = (array - centre) * np.ldexp(1.0, -exponent)
    else:
        X = np.ldexp(array, -exponent) - np.ldexp(centre, -exponent)
    diagonal = 2.0 * float(vector_norm(np.ldexp(half, -exponent)))
    eps = relative * diagonal
    return _Frame(X, centre, exponent, eps, float(np.ldexp(eps, exponent)))


def _perpendicular(axis):
    """A unit vector perpendicular to unit ``axis``."""
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(axis)))] = 1.0
    return unit_vectors(cross3(axis, helper), "perpendicular")


def _blocked_argmax(X, func):
    """Index and value of the first maximum of ``func(block)`` over all rows."""
    best_value, best_index = -np.inf, -1
    for start in range(0, X.shape[0], _BLOCK):
        values = func(X[start:start + _BLOCK])
        i = int(np.argmax(values))
        if values[i] > best_value:
            best_value, best_index = float(values[i]), start + i
    return best_index, best_value


# 13 directions, used with both signs: axes, face diagonals, body diagonals.
_DIRECTIONS = np.array(
    [[1, 0, 0], [0, 1, 0], [0, 0, 1],
     [1, 1, 0], [1, -1, 0], [1, 0, 1], [1, 0, -1], [0, 1, 1], [0, 1, -1],
     [1, 1, 1], [1, 1, -1], [1, -1, 1], [-1, 1, 1]], dtype=np.float64)
_DIRECTIONS /= np.linalg.norm(_DIRECTIONS, axis=1)[:, None]


def _extreme_indices(X):
    """First index of the extreme point along each of the 26 directions."""
    top = np.full(len(_DIRECTIONS), -np.inf)
    bottom = np.full(len(_DIRECTIONS), np.inf)
    top_index = np.zeros(len(_DIRECTIONS), dtype=np.int64)
    bottom_index = np.zeros(len(_DIRECTIONS), dtype=np.int64)
    columns = np.arange(len(_DIRECTIONS))
    for start in range(0, X.shape[0], _BLOCK):
        projection = X[start:start + _BLOCK] @ _DIRECTIONS.T
        high = np.argmax(projection, axis=0)
        low = np.argmin(projection, axis=0)
        high_value = projection[high, columns]
        low_value = projection[low, columns]
        better = high_value > top            # strict: keeps the first occurrence
        top[better] = high_value[better]
        top_index[better] = high[better] + start
        better = low_value < bottom
        bottom[better] = low_value[better]
        bottom_index[better] = low[better] + start
    return np.unique(np.concatenate([top_index, bottom_index]))


def _plane_normal(X, a, b, c):
    """Unit normal of the plane through points a, b, c (indices into X).

    Built from the part of c - a across the line ab: with c close to that
    line the plain cross product (b - a) x (c - a) tilts by its rounding
    over the tiny height, and the points spanning the plane would not even
    lie on it.  This way the line stays exactly in the plane.
    """
    axis = unit_vectors(X[b] - X[a], "plane axis")
    rel = X[c] - X[a]
    across = rel - (rel @ axis) * axis
    return unit_vectors(cross3(axis, across), "plane normal")


def _spread(X, eps, candidates):
    """Affine dimension of ``X`` within ``eps`` and a well-spread simplex.

    Returns ``(dimension, simplex)``: the farthest pair among the extreme
    ``candidates``, then the point farthest from their line, then the one
    farthest from their plane.  The candidates only suggest; distances are
    taken over all points whenever the candidates look degenerate, so a
    thin cloud is never mistaken for a flat one.
    """
    P = X[candidates]
    gaps = np.sum((P[:, None, :] - P[None, :, :]) ** 2, axis=-1)
    i, j = np.unravel_index(int(np.argmax(gaps)), gaps.shape)
    a, b = sorted((int(candidates[i]), int(candidates[j])))
    axis = unit_vectors(X[b] - X[a], "hull axis")

    def from_line(block):
        return vector_norm(cross3(block - X[a], axis[None, :]))

    values = from_line(P)
    c = int(candidates[int(np.argmax(values))])
    if values.max() <= eps:
        c, distance = _blocked_argmax(X, from_line)
        if distance <= eps:
            return 1, (a, b)
    normal = _plane_normal(X, a, b, c)

    def from_plane(block):
        return np.abs((block - X[a]) @ normal)

    values = from_plane(P)
    d = int(candidates[int(np.argmax(values))])
    if values.max() <= eps:
        d, distance = _blocked_argmax(X, from_plane)
        if distance <= eps or d in (a, b, c):
            return 2, (a, b, c)
    return 3, (a, b, c, d)


def _segment_ends(X, a, b):
    axis = X[b] - X[a]
    projection = X @ axis
    return sorted({int(np.argmin(projection)), int(np.argmax(projection))})


def _plane_frame(X, simplex):
    """Origin and orthonormal in-plane axes (u, v) with u x v the normal."""
    a, b, c = simplex
    u = unit_vectors(X[b] - X[a], "plane axis")
    v = cross3(_plane_normal(X, a, b, c), u)
    return X[a], u, v


# ---------------------------------------------------------------------------
# assembling the result (shared by both methods, so equal faces give
# bit-identical hulls)


def _faces_by_size(faces, with_index=False):
    """Faces grouped by size as (m, size) arrays (with their positions)."""
    groups = {}
    for i, face in enumerate(faces):
        groups.setdefault(len(face), []).append(i)
    result = {}
    for size, index in sorted(groups.items()):
        index = np.array(index, dtype=np.int64)
        rows = np.array([faces[i] for i in index], dtype=np.int64).reshape(-1, size)
        result[size] = (index, rows) if with_index else rows
    return result


def _canonical_rows(rows):
    """Rotate each polygon to start at its smallest index, then sort them.

    Sorted by their first edge: no two faces of a closed surface share a
    directed edge, so the key is unique and a single integer sort does.
    """
    k = rows.shape[1]
    shift = np.argmin(rows, axis=1)
    rows = np.take_along_axis(rows, (np.arange(k)[None, :] + shift[:, None]) % k, axis=1)
    span = int(rows.max()) + 1 if rows.size else 1
    return rows[np.argsort(rows[:, 0] * span + rows[:, 1], kind="stable")]


def _assemble(points, frame, dimension, vertex_ids, polygons, with_groups=False):
    """Build the :class:`ConvexHull` from polygons of input indices.

    ``polygons`` maps a size k to a (m, k) array of input indices, each row
    counter-clockwise seen from outside.  Normals come from Newell's vector
    area (exact for a planar polygon, stable for nearly planar ones) in the
    local frame, offsets from the polygon's centroid in input units.
    ``with_groups`` also returns the faces as (positions, (m, k) rows) per
    size, for :func:`_consistent`.
    """
    vertex_ids = np.unique(np.asarray(vertex_ids, dtype=np.int64))
    vertices = points[vertex_ids]
    position = np.zeros(points.shape[0], dtype=np.int64)
    position[vertex_ids] = np.arange(vertex_ids.size)
    tol_abs = 0.0 if frame is None else frame.tol_abs
    faces, normals, offsets, groups = [], [], [], []
    for size in sorted(polygons):
        rows = polygons[size]
        if rows.shape[0] == 0:
            continue
        rows = _canonical_rows(position[rows])
        # In blocks: the (m, k, 3) temporaries of a dense mesh's millions of
        # triangles would otherwise cost ~600 bytes per input point.
        unit = np.empty((rows.shape[0], 3))
        for start in range(0, rows.shape[0], _BLOCK):
            ring = frame.X[vertex_ids[rows[start:start + _BLOCK]]]
            centred = ring - ring.mean(axis=1, keepdims=True)
            vector_area = np.sum(cross3(centred, np.roll(centred, -1, axis=1)), axis=1)
            unit[start:start + _BLOCK] = unit_vectors(vector_area, "hull face")
        if dimension == 2:
            # A flat hull has two sides; pick the one whose normal has its
            # largest component positive, so the result does not depend on
            # which points happened to span the plane.
            largest = np.argmax(np.abs(unit[0]) > np.max(np.abs(unit[0])) - 1e-9)
            if unit[0, largest] < 0:
                rows = _canonical_rows(rows[:, ::-1])
                unit = -unit
        offset = np.empty(rows.shape[0])
        for start in range(0, rows.shape[0], _BLOCK):
            centroid = points[vertex_ids[rows[start:start + _BLOCK]]].mean(axis=1)
            offset[start:start + _BLOCK] = np.einsum("ij,ij->i", unit[start:start + _BLOCK], centroid)
        groups.append((np.arange(len(faces), len(faces) + rows.shape[0]), rows))
        faces.extend(rows)
        normals.append(unit)
        offsets.append(offset)
    if normals:
        normals = np.concatenate(normals)
        offsets = np.concatenate(offsets)
    else:
        normals = np.empty((0, 3))
        offsets = np.empty(0)
    hull = ConvexHull(vertices, vertex_ids, faces, normals, offsets, int(dimension), float(tol_abs))
    return (hull, groups) if with_groups else hull


def _low_dimensional(array, frame, dimension, simplex, polygon_2d):
    if dimension == 0:
        return _assemble(array, frame, 0, [0], {})
    if dimension == 1:
        return _assemble(array, frame, 1, _segment_ends(frame.X, *simplex), {})
    ring = polygon_2d(frame.X, simplex, frame.eps)
    return _assemble(array, frame, 2, ring, {ring.size: ring[None, :]})


# ---------------------------------------------------------------------------
# small grouped-array helpers


def _ranges(starts, counts):
    """Concatenation of the integer ranges [start, start + count)."""
    total = int(np.sum(counts))
    if total == 0:
        return np.empty(0, dtype=np.int64)
    ends = np.cumsum(counts)
    return np.repeat(starts - ends + counts, counts) + np.arange(total)


def _group_starts(sorted_keys):
    if sorted_keys.size == 0:
        return np.empty(0, dtype=np.int64)
    return np.flatnonzero(np.concatenate(([True], sorted_keys[1:] != sorted_keys[:-1])))


def _first_max(values, starts):
    """Per group (contiguous, given by ``starts``): position of the first maximum.

    The first rather than any: duplicated points travel together, in input
    order, so the first maximum is the first occurrence of a coordinate.
    """
    maxima = np.maximum.reduceat(values, starts)
    counts = np.diff(np.append(starts, values.size))
    positions = np.arange(values.size)
    positions[values != np.repeat(maxima, counts)] = values.size
    return np.minimum.reduceat(positions, starts), maxima


# ---------------------------------------------------------------------------
# 2-D hulls (a flat input, and the in-plane step of gift wrapping)


def _quickhull_2d(X, simplex, eps):
    """Counter-clockwise hull of coplanar points: all edges split per pass.

    In the plane no two edges compete for a point, so every edge with
    outside points is split at its farthest one in the same numpy pass.
    """
    origin, u, v = _plane_frame(X, simplex)
    P = np.empty((X.shape[0], 2))
    for start in range(0, X.shape[0], _BLOCK):
        block = X[start:start + _BLOCK] - origin
        P[start:start + _BLOCK, 0] = block @ u
        P[start:start + _BLOCK, 1] = block @ v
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


# ---------------------------------------------------------------------------
# merging coplanar triangles into polygons


def _link(tri, count):
    """Neighbour across each edge of a closed, consistently oriented mesh."""
    F = tri.shape[0]
    u = tri.ravel()
    v = np.roll(tri, -1, axis=1).ravel()
    keys = u * count + v
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    twins = v * count + u
    where = np.searchsorted(sorted_keys, twins)
    where = np.minimum(where, keys.size - 1)
    found = sorted_keys[where] == twins
    unique = np.all(sorted_keys[1:] != sorted_keys[:-1]) if keys.size > 1 else True
    if not (found.all() and unique):
        raise DegenerateGeometryError(
            "triangles do not form a closed, consistently oriented surface"
            f" ({int(np.count_nonzero(~found))} edge(s) without a twin)")
    return (order[where] // 3).reshape(F, 3)


def _components(count, a, b):
    """Connected-component labels of the graph with edges (a, b)."""
    labels = np.arange(count)
    while a.size:
        la, lb = labels[a], labels[b]
        differ = la != lb
        if not differ.any():
            break
        a, b, la, lb = a[differ], b[differ], la[differ], lb[differ]
        # Hook roots onto smaller labels, then compress paths completely.
        np.minimum.at(labels, np.maximum(la, lb), np.minimum(la, lb))
        while True:
            compressed = labels[labels]
            if np.array_equal(compressed, labels):
                break
            labels = compressed
    return labels


def _polygons(X, tri, nbr, eps):
    """Merge coplanar neighbours of a closed triangulated convex surface.

    Two triangles sharing an edge are coplanar when the far vertex of one
    lies no more than ``eps`` below the other's plane (a hull has no concave
    edges beyond the tolerance, so this also absorbs them).  The test uses
    the better-conditioned direction: a thin triangle's plane tilts by the
    coordinates' rounding over its small height, so its partner's far
    vertex is judged against it only when that is the smaller error.
    Each connected group must be a planar disk; one that is not stays as
    triangles.  A vertex survives only if at least three polygons meet
    there: the others lie inside a face or on an edge, and are dropped
    from the rings.

    Returns ``(vertex ids, {size: (m, size) rings})``.
    """
    F = tri.shape[0]
    # By corner, not as (F, 3, 3): a dense mesh has two triangles per point.
    a, b, c = X[tri[:, 0]], X[tri[:, 1]], X[tri[:, 2]]
    ab, bc, ca = b - a, c - b, a - c
    normals = cross3(ab, -ca)
    lengths = vector_norm(normals)
    normals /= np.where(lengths > 0, lengths, 1.0)[:, None]
    offsets = np.einsum("ij,ij->i", normals, (a + b + c) / 3.0)
    longest = np.maximum(np.maximum(vector_norm(ab), vector_norm(bc)), vector_norm(ca))
    del a, b, c, ab, bc, ca

    # Each shared edge once: slot i of face f, whose neighbour g > f has
    # f at its slot j.
    f, i, g = [], [], []
    for slot in range(3):
        other = nbr[:, slot]
        once = np.flatnonzero(np.arange(F) < other)
        f.append(once)
        i.append(np.full(once.size, slot))
        g.append(other[once])
    f, i, g = np.concatenate(f), np.concatenate(i), np.concatenate(g)
    j = np.where(nbr[g, 0] == f, 0, np.where(nbr[g, 1] == f, 1, 2))
    far_f = tri[f, (i + 2) % 3]
    far_g = tri[g, (j + 2) % 3]
    below_g = np.einsum("ij,ij->i", normals[g], X[far_f]) - offsets[g]
    below_f = np.einsum("ij,ij->i", normals[f], X[far_g]) - offsets[f]
    # Error of "far vertex of f against g's plane" ~ rounding * (height of
    # f over the edge) / (smallest height of g) ~ A_f L_g / (A_g |e|), with
    # A the doubled areas and L the longest edges; compare the two.
    use_g = lengths[f] ** 2 * longest[g] <= lengths[g] ** 2 * longest[f]
    flat = np.where(use_g, below_g, below_f) >= -eps
    labels = _components(F, f[flat], g[flat]) if flat.any() else np.arange(F)

    for _attempt in range(3):
        rings, bad = _rings(X, tri, nbr, labels, normals, lengths, eps)
        if bad.size == 0:
            return rings
        split = np.isin(labels, bad)
        labels = np.where(split, np.arange(F), labels)
    raise DegenerateGeometryError("could not merge coplanar hull faces")


def _rings(X, tri, nbr, labels, normals, lengths, eps):
    """Polygon rings of the triangle groups ``labels``, or the bad groups.

    Returns ``((vertex ids, {size: rings}), [])`` when every merged group is
    a planar disk with a single boundary, else ``(None, bad group labels)``.
    """
    F = tri.shape[0]
    sizes = np.bincount(labels, minlength=F)
    merged_face = sizes[labels] > 1
    # Group planes from area-weighted normals; every member vertex must lie
    # on the plane, or chains of nearly coplanar triangles could drift.
    bad = []
    groups = np.flatnonzero(sizes > 1)
    if groups.size:
        members = np.flatnonzero(merged_face)
        weighted = normals[members] * lengths[members, None]
        total = np.zeros((F, 3))
        np.add.at(total, labels[members], weighted)
        norm = vector_norm(total[groups])
        if np.any(norm == 0):
            bad.extend(groups[norm == 0].tolist())
        plane = np.zeros((F, 3))
        plane[groups] = total[groups] / np.where(norm > 0, norm, 1.0)[:, None]
        heights = np.einsum("ijk,ik->ij", X[tri[members]], plane[labels[members]])
        level = np.zeros(F)
        count = np.zeros(F)
        np.add.at(level, labels[members], heights.sum(axis=1))
        np.add.at(count, labels[members], 3)
        level[groups] /= count[groups]
        spread = np.abs(heights - level[labels[members]][:, None]).max(axis=1)
        worst = np.zeros(F)
        np.maximum.at(worst, labels[members], spread)
        bad.extend(groups[worst[groups] > 2 * eps].tolist())

    # Boundary half-edges between groups; a vertex where three or more
    # groups meet is a hull vertex (each meeting adds one boundary edge
    # leaving it, provided every group is a disk, which is checked below).
    u = tri.ravel()
    v = np.roll(tri, -1, axis=1).ravel()
    own = np.repeat(labels, 3)
    boundary = labels[nbr.ravel()] != own
    bu, bv, bg = u[boundary], v[boundary], own[boundary]
    meetings = np.bincount(bu, minlength=X.shape[0])
    keep_vertex = meetings >= 3

    # Rings of merged groups: follow the boundary from each edge's end.
    in_merged = sizes[bg] > 1
    mu, mv, mg = bu[in_merged], bv[in_merged], bg[in_merged]
    count = X.shape[0]
    keys = mg * count + mu
    order = np.argsort(keys, kind="stable")
    keys, mu, mv, mg = keys[order], mu[order], mv[order], mg[order]
    rings = {}
    if keys.size:
        pinched = keys[1:] == keys[:-1]
        bad.extend(np.unique(mg[1:][pinched]).tolist())
        nxt = np.searchsorted(keys, mg * count + mv)
        nxt = np.minimum(nxt, keys.size - 1)
        broken = keys[nxt] != mg * count + mv
        bad.extend(np.unique(mg[broken]).tolist())
        starts = _group_starts(mg)
        lens = np.diff(np.append(starts, mg.size))
        group_start = np.repeat(starts, lens)
        terminal = (nxt == group_start) | broken
        pointer = np.where(terminal, np.arange(keys.size), nxt)
        distance = np.where(terminal, 0, 1)
        for _ in range(int(np.ceil(np.log2(max(2, lens.max())))) + 1):
            distance = distance + distance[pointer]
            pointer = pointer[pointer]
        # One ring per group: every edge reaches the group's last edge.
        looped = terminal[pointer] & (distance[group_start] == np.repeat(lens, lens) - 1)
        bad.extend(np.unique(mg[~looped]).tolist())
        if not bad:
            position = np.repeat(lens - 1, lens) - distance
            slot = group_start + position
            ordered = np.empty_like(mu)
            ordered[slot] = mu
            kept = keep_vertex[ordered]
            ordered_groups = np.repeat(np.arange(starts.size), lens)[kept]
            ordered = ordered[kept]
            ring_sizes = np.bincount(ordered_groups, minlength=starts.size)
            if np.any(ring_sizes < 3):
                bad.extend(mg[starts[ring_sizes < 3]].tolist())
            else:
                ring_starts = np.concatenate(([0], np.cumsum(ring_sizes)[:-1]))
                for size in np.unique(ring_sizes):
                    which = np.flatnonzero(ring_sizes == size)
                    index = ring_starts[which][:, None] + np.arange(size)[None, :]
                    rings[int(size)] = ordered[index]
    if bad:
        return None, np.unique(np.array(bad, dtype=np.int64))

    single = tri[~merged_face]
    if single.size:
        dropped = ~keep_vertex[single]
        if dropped.any():
            # A lone triangle with a vertex where fewer than three faces
            # meet (possible only within the tolerance): keep its others.
            lone = dropped.any(axis=1)
            for row in single[lone]:
                rest = row[keep_vertex[row]]
                if rest.size >= 3:
                    rings.setdefault(3, np.empty((0, 3), dtype=np.int64))
                    rings[3] = np.vstack([rings[3], rest[None, :]])
            single = single[~lone]
        previous = rings.get(3)
        rings[3] = single if previous is None else np.vstack([single, previous])
    used = np.zeros(X.shape[0], dtype=bool)
    for r in rings.values():
        used[r.ravel()] = True
    return (np.flatnonzero(used), rings), np.empty(0, dtype=np.int64)


def merge_coplanar(points, triangles, tolerance=None):
    """Merge the coplanar triangles of a closed convex surface into polygons.

    ``points`` (n, 3); ``triangles`` (t, 3) indices, counter-clockwise seen
    from outside, every edge shared by exactly two triangles (e.g. a hull
    from scipy or :meth:`ConvexHull.triangles`).  Adjacent triangles whose
    far vertices lie within ``tolerance`` (relative to the bounding-box
    diagonal of ``points``) of each other's planes are merged; vertices
    where fewer than three polygons meet (inside a face or on an edge) are
    dropped.  Returns a list of 1-D index arrays into ``points``, each a
    strictly convex polygon, counter-clockwise seen from outside.
    """
    array = _checked_points(points)
    relative = _relative_tolerance(tolerance)
    tri = np.asarray(triangles)
    if tri.ndim != 2 or tri.shape[1] != 3 or tri.shape[0] < 4 or not np.issubdtype(tri.dtype, np.integer):
        raise InvalidInputError(f"triangles must be an integer array (t >= 4, 3), got shape {tri.shape}")
    tri = tri.astype(np.int64)
    if tri.min() < 0 or tri.max() >= array.shape[0]:
        raise InvalidInputError("triangles index outside points")
    frame = _local_frame(array, relative)
    if frame is None:
        raise DegenerateGeometryError("all points coincide: there is no surface to merge")
    nbr = _link(tri, array.shape[0])
    _, rings = _polygons(frame.X, tri, nbr, frame.eps)
    return [row for size in sorted(rings) for row in rings[size]]


# ---------------------------------------------------------------------------
# the fast method: batched quickhull


class _Quickhull:
    """Quickhull that inserts many independent points per numpy pass.

    Faces are triangles with neighbour links.  Every face with outside
    points offers its farthest one.  The offered points grow their visible
    regions together (a breadth-first search over face links, one numpy
    pass per ring); a point is inserted in this pass only if no
    higher-priority point's region overlaps or touches its own, so the
    insertions do not interfere and give a hull that inserting them one
    after another would give.  Outside sets only pass from deleted faces to
    the new faces of the same point, which is enough: a point outside the
    new hull sees one of them.
    """

    _FIELDS = ("tri", "nbr", "nx", "ny", "nz", "w", "alive", "cand", "cdist",
               "pstart", "pcount", "tries", "claim")

    def __init__(self, X, eps, simplex):
        self.X = X
        # Coordinates by column: 1-D gathers (np.take) are several times
        # faster than gathering rows of an (n, 3) array.
        self.xs, self.ys, self.zs = (np.ascontiguousarray(X[:, i]) for i in range(3))
        self.eps = eps
        self.count = X.shape[0]
        self._allocate(64)
        a, b, c, d = simplex
        if (X[d] - X[a]) @ _plane_normal(X, a, b, c) > 0:
            b, c = c, b
        self.tri[:4] = [[a, b, c], [b, a, d], [c, b, d], [a, c, d]]
        self.nbr[:4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]]
        self.alive[:4] = True
        self.nF = 4
        self._planes(np.arange(4))
        self.buffer = np.empty(1024, dtype=np.int64)
        self.used = 0
        self.round = 0
        self.rng = np.random.default_rng(0x5EED)

    def _allocate(self, capacity):
        self.capacity = capacity
        self.tri = np.zeros((capacity, 3), dtype=np.int64)
        self.nbr = np.zeros((capacity, 3), dtype=np.int64)
        # Face planes n . x + w = 0, by component.
        self.nx = np.zeros(capacity)
        self.ny = np.zeros(capacity)
        self.nz = np.zeros(capacity)
        self.w = np.zeros(capacity)
        self.alive = np.zeros(capacity, dtype=bool)
        self.cand = np.full(capacity, -1, dtype=np.int64)
        self.cdist = np.zeros(capacity)
        self.pstart = np.zeros(capacity, dtype=np.int64)
        self.pcount = np.zeros(capacity, dtype=np.int64)
        self.tries = np.zeros(capacity, dtype=np.int64)
        self.claim = np.full(capacity, -1, dtype=np.int64)
        self.scratch = np.zeros(capacity, dtype=np.int64)

    def _reserve(self, extra):
        """Room for ``extra`` new faces; dead faces are squeezed out first.

        Returns the renumbering of the old face ids (None if nothing moved).
        The capacity keeps a quarter of slack over the live faces: enough
        that compaction is rare, while a sphere whose every point is a
        vertex (two faces per point) holds ~2.5 faces per point, not the
        8 to 16 that doubling on a worst-case bound gave.
        """
        if self.nF + extra <= self.capacity:
            return None
        keep = np.flatnonzero(self.alive[:self.nF])
        capacity = self.capacity
        if keep.size + extra > capacity * 4 // 5:
            capacity = max(64, (keep.size + extra) * 5 // 4)
        renumber = np.full(self.nF, -1, dtype=np.int64)
        renumber[keep] = np.arange(keep.size)
        old = {name: getattr(self, name)[keep] for name in self._FIELDS}
        old["nbr"] = renumber[old["nbr"]]
        self._allocate(capacity)
        n = keep.size
        for name, values in old.items():
            getattr(self, name)[:n] = values
        self.claim[:n] = -1
        self.nF = n
        return renumber

    def _planes(self, ids):
        T = np.take(self.tri, ids, axis=0).T
        take = np.take
        ax, bx, cx = take(self.xs, T)
        ay, by, cy = take(self.ys, T)
        az, bz, cz = take(self.zs, T)
        # The cross product of the two edges at the corner opposite the
        # longest edge: its rounding, relative to the area, is the smallest
        # of the three choices (a sliver's normal would otherwise tilt by
        # rounding * long / short edge).
        abx, aby, abz = bx - ax, by - ay, bz - az
        bcx, bcy, bcz = cx - bx, cy - by, cz - bz
        cax, cay, caz = ax - cx, ay - cy, az - cz
        lab = abx * abx + aby * aby + abz * abz
        lbc = bcx * bcx + bcy * bcy + bcz * bcz
        lca = cax * cax + cay * cay + caz * caz
        at_c = (lab >= lbc) & (lab >= lca)            # ab longest: corner c
        at_a = ~at_c & (lbc >= lca)                   # bc longest: corner a
        # Edges leaving the chosen corner, in the face's cyclic order.
        ux = np.where(at_c, cax, np.where(at_a, abx, bcx))
        uy = np.where(at_c, cay, np.where(at_a, aby, bcy))
        uz = np.where(at_c, caz, np.where(at_a, abz, bcz))
        vx = np.where(at_c, -bcx, np.where(at_a, -cax, -abx))
        vy = np.where(at_c, -bcy, np.where(at_a, -cay, -aby))
        vz = np.where(at_c, -bcz, np.where(at_a, -caz, -abz))
        n = np.stack([uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx], axis=1)
        length = vector_norm(n)
        # A face without area gets no plane: it sees nothing and is never
        # visible, so a region around it fails its check and is widened.
        n /= np.where(length > 0, length, np.inf)[:, None]
        nx, ny, nz = n[:, 0], n[:, 1], n[:, 2]
        self.nx[ids], self.ny[ids], self.nz[ids] = nx, ny, nz
        self.w[ids] = -(nx * (ax + bx + cx) + ny * (ay + by + cy) + nz * (az + bz + cz)) / 3.0

    def _distance(self, faces, points):
        """Signed distances of ``points`` above the planes of ``faces`` (pairwise)."""
        take = np.take
        d = take(self.nx, faces) * take(self.xs, points)
        d += take(self.ny, faces) * take(self.ys, points)
        d += take(self.nz, faces) * take(self.zs, points)
        d += take(self.w, faces)
        return d

    def _store(self, pid, face, dist):
        """Append outside sets (points grouped by face) and pick candidates."""
        if pid.size == 0:
            return
        order = np.argsort(face, kind="stable")
        pid, face, dist = pid[order], face[order], dist[order]
        starts = _group_starts(face)
        faces = face[starts]
        counts = np.diff(np.append(starts, pid.size))
        self._reserve_buffer(pid.size)
        self.buffer[self.used:self.used + pid.size] = pid
        self.pstart[faces] = self.used + starts
        self.pcount[faces] = counts
        self.used += pid.size
        first, maxima = _first_max(dist, starts)
        self.cand[faces] = pid[first]
        self.cdist[faces] = maxima

    def _reserve_buffer(self, extra):
        if self.used + extra <= self.buffer.size:
            return
        live = np.flatnonzero(self.pcount[:self.nF] > 0)
        counts = self.pcount[live]
        kept = self.buffer[_ranges(self.pstart[live], counts)]
        size = self.buffer.size
        while kept.size + extra > size // 2:
            size *= 2
        self.buffer = np.empty(size, dtype=np.int64)
        self.buffer[:kept.size] = kept
        self.pstart[live] = np.cumsum(counts) - counts
        self.used = kept.size

    def assign(self, ids=None, progress=None):
        """Give each point (all, or ``ids``) to the face it is farthest outside.

        ``progress`` (optional) is called as in :meth:`run`, here with the
        points tested so far counting as a tenth of the work.
        """
        faces = np.flatnonzero(self.alive[:self.nF])
        normals = np.vstack([self.nx[faces], self.ny[faces], self.nz[faces]])
        shifts = self.w[faces]
        total = self.count if ids is None else ids.size
        out_p, out_f, out_d = [], [], []
        for start in range(0, total, _BLOCK):
            if progress is not None and start % (16 * _BLOCK) == 0:
                progress(start // 10, self.count)
            if ids is None:
                block_ids = np.arange(start, min(start + _BLOCK, total))
                block = self.X[start:start + _BLOCK]
            else:
                block_ids = ids[start:start + _BLOCK]
                block = self.X[block_ids]
            dist = block @ normals
            dist += shifts
            best = np.max(dist, axis=1)
            keep = np.flatnonzero(best > self.eps)
            if keep.size:
                which = np.argmax(dist[keep], axis=1)
                out_p.append(block_ids[keep])
                out_f.append(faces[which])
                out_d.append(best[keep])
        if out_p:
            self._store(np.concatenate(out_p), np.concatenate(out_f), np.concatenate(out_d))

    def run(self, progress=None):
        """Insert points until none is outside.

        ``progress(done, total)`` (optional) is called after every round
        with ``total`` the number of points and ``done`` those no longer
        outside any face (a tenth is the assignment pass's); whatever it
        raises stops the work and propagates.
        """
        while self._round():
            if progress is not None:
                outside = int(self.pcount[:self.nF].sum())
                progress(self.count // 10 + (self.count - outside) * 9 // 10, self.count)
        if progress is not None:
            progress(self.count, self.count)

    def _round(self):
        if not self.pcount[:self.nF].any():
            return False
        nF = self.nF
        active = np.flatnonzero(self.pcount[:nF] > 0)
        K = active.size
        self.round += 1
        take = np.take
        eps, nbr, claim, scratch = self.eps, self.nbr, self.claim, self.scratch
        cand = self.cand[active]
        tries = self.tries[active]
        # A region that failed its check is regrown with a laxer threshold:
        # faces within the tolerance of the point join it.
        threshold = np.where(tries == 0, eps, np.where(tries == 1, 0.0, -eps))
        # Random priorities (seeded: the result is reproducible) keep the
        # winners spread out; farthest-first would let neighbouring big
        # faces block each other.
        priority = self.rng.permutation(K) + 1
        owner_of = np.empty(K + 1, dtype=np.int64)
        owner_of[priority] = np.arange(K)
        base = np.int64(self.round) << np.int64(32)
        key = base + priority
        # An active neighbour face lies in its own point's region and next to
        # ours, so a candidate with a higher-priority neighbour cannot win:
        # only local maxima search their regions.
        face_priority = np.zeros(nF, dtype=np.int64)
        face_priority[active] = priority
        ok = priority > np.max(take(face_priority, nbr[active]), axis=1)

        fk = np.flatnonzero(ok)
        ff = active[fk]
        claim[ff] = key[fk]
        region_k, region_f = [fk], [ff]
        while fk.size:
            gk = np.repeat(fk, 3)
            gf = take(nbr, ff, axis=0).ravel()
            kk = take(key, gk)
            held = take(claim, gf)
            fresh = held != kk
            gk, gf, kk, held = gk[fresh], gf[fresh], kk[fresh], held[fresh]
            seen = self._distance(gf, take(cand, gk)) > take(threshold, gk)
            gk, gf, kk, held = gk[seen], gf[seen], kk[seen], held[seen]
            current = held >= base
            lost = current & (held > kk)
            ok[gk[lost]] = False
            beaten = current & ~lost
            ok[owner_of[held[beaten] - base]] = False
            win = ~lost
            gk, gf, kk = gk[win], gf[win], kk[win]
            np.maximum.at(claim, gf, kk)
            won = take(claim, gf) == kk
            ok[gk[~won]] = False
            gk, gf = gk[won], gf[won]
            # One entry per face (after the claims each face has one owner).
            slots = np.arange(gf.size)
            scratch[gf] = slots
            single = take(scratch, gf) == slots
            gk, gf = gk[single], gf[single]
            alive = take(ok, gk)
            fk, ff = gk[alive], gf[alive]
            if fk.size:
                region_k.append(fk)
                region_f.append(ff)

        rk = np.concatenate(region_k)
        rf = np.concatenate(region_f)
        live = take(ok, rk)
        rk, rf = rk[live], rf[live]
        # Regions that touch (share an edge) interfere: keep the higher.
        neighbours = take(nbr, rf, axis=0)
        held = take(claim, neighbours)
        other = (held >= base) & (held != take(key, rk)[:, None])
        if other.any():
            row, col = np.nonzero(other)
            a = rk[row]
            b = owner_of[held[row, col] - base]
            both = ok[b]
            a, b = a[both], b[both]
            ok[np.where(priority[a] < priority[b], a, b)] = False
            live = take(ok, rk)
            rk, rf = rk[live], rf[live]
            neighbours = neighbours[live]
            held = held[live]

        # Horizon: region edges whose far side is not in the region.
        horizon = held != take(key, rk)[:, None]
        row, col = np.nonzero(horizon)
        hk = rk[row]
        hf = rf[row]
        corners = take(self.tri, rf, axis=0)
        hu = corners[row, col]
        hv = corners[row, (col + 1) % 3]
        hg = neighbours[row, col]

        # The region must be a disk with a simple horizon (always so in exact
        # arithmetic; within the tolerance a face may be missed).
        count = self.count
        R = np.bincount(rk, minlength=K)
        H = np.bincount(hk, minlength=K)
        corner_keys = np.unique(np.repeat(rk, 3) * count + corners.ravel())
        V = np.bincount(corner_keys // count, minlength=K)
        start_keys = np.unique(hk * count + hu)
        simple = np.bincount(start_keys // count, minlength=K) == H
        disk = (2 * V - R - H == 2) & simple & (H >= 3)
        failed = ok & ~disk
        if failed.any():
            self._failed(active[failed])
            ok &= disk
            sel = ok[hk]
            hk, hf, hu, hv, hg = hk[sel], hf[sel], hu[sel], hv[sel], hg[sel]
            sel = ok[rk]
            rk, rf = rk[sel], rf[sel]
        if hk.size:
            # One new face per horizon edge: reserve exactly that (the
            # compaction renumbers the faces this round refers to).
            renumber = self._reserve(hk.size)
            if renumber is not None:
                hf, hg, rf = renumber[hf], renumber[hg], renumber[rf]
            self._insert(cand, hk, hf, hu, hv, hg, rk, rf, K)
        return True

    def _failed(self, faces):
        tries = self.tries[faces] + 1
        self.tries[faces] = tries
        if np.any(tries >= 3):
            # Three thresholds failed: rounding cannot tell which faces the
            # point sees at this tolerance (the caller retries with a larger
            # one rather than lose a point that may be outside).
            raise DegenerateGeometryError(
                "a point's visible faces do not form a disk at this tolerance")

    def _insert(self, cand, hk, hf, hu, hv, hg, rk, rf, K):
        eps, count = self.eps, self.count
        order = np.argsort(hk, kind="stable")
        hk, hf, hu, hv, hg = hk[order], hf[order], hu[order], hv[order], hg[order]
        M = hk.size
        new = self.nF + np.arange(M)
        self.tri[new, 0] = hu
        self.tri[new, 1] = hv
        self.tri[new, 2] = cand[hk]
        self.nbr[new, 0] = hg
        back = np.argmax(self.nbr[hg] == hf[:, None], axis=1)
        self.nbr[hg, back] = new
        start_keys = hk * count + hu
        by_start = np.argsort(start_keys)
        self.nbr[new, 1] = new[by_start[np.searchsorted(start_keys[by_start], hk * count + hv)]]
        end_keys = hk * count + hv
        by_end = np.argsort(end_keys)
        self.nbr[new, 2] = new[by_end[np.searchsorted(end_keys[by_end], start_keys)]]
        self.alive[new] = True
        self.alive[rf] = False
        self.cand[new] = -1
        self.pcount[new] = 0
        self.tries[new] = 0
        self.claim[new] = -1
        self.nF += M
        self._planes(new)

        # Outside points of the deleted faces go to the new faces of the
        # same apex (the farthest one), or are inside now and discarded.
        counts = self.pcount[rf]
        pid = self.buffer[_ranges(self.pstart[rf], counts)]
        pk = np.repeat(rk, counts)
        self.pcount[rf] = 0
        self.cand[rf] = -1
        mine = pid != np.take(cand, pk)
        pid, pk = pid[mine], pk[mine]
        if pid.size == 0:
            return
        first_new = np.full(K, -1, dtype=np.int64)
        starts = _group_starts(hk)
        first_new[hk[starts]] = new[starts]
        cone = np.bincount(hk, minlength=K)
        fan = np.take(cone, pk)
        pair_face = _ranges(np.take(first_new, pk), fan)
        pair_point = np.repeat(pid, fan)
        dist = self._distance(pair_face, pair_point)
        point_starts = np.cumsum(fan) - fan
        first, best = _first_max(dist, point_starts)
        keep = best > eps
        self._store(pid[keep], pair_face[first][keep], best[keep])

    def triangles(self):
        live = np.flatnonzero(self.alive[:self.nF])
        renumber = np.full(self.nF, -1, dtype=np.int64)
        renumber[live] = np.arange(live.size)
        return self.tri[live], renumber[self.nbr[live]]


def _quickhull_3d(array, frame, progress=None):
    X, eps = frame.X, frame.eps
    extremes = _extreme_indices(X)
    dimension, simplex = _spread(X, eps, extremes)
    if dimension < 3:
        return _low_dimensional(array, frame, dimension, simplex, _quickhull_2d)
    # Visibility is decided at the (finer) build tolerance, coplanarity at
    # the requested one: see _escalating.
    hull = _Quickhull(X, eps if frame.build_eps is None else frame.build_eps, simplex)
    # The hull of the extreme points first: one pass over all points then
    # drops every point inside it, most of a solid cloud.
    others = np.setdiff1d(extremes, simplex)
    if others.size:
        hull.assign(others)
        hull.run()
    hull.assign(progress=progress)
    hull.run(progress)
    tri, nbr = hull.triangles()
    del hull            # its face arrays hold ~2.5 faces per point: free them before merging
    vertex_ids, rings = _polygons(X, tri, nbr, eps)
    del tri, nbr
    return _assemble(array, frame, 3, vertex_ids, rings, with_groups=True)


def convex_hull(points, tolerance=None, progress=None):
    """Convex hull of ``points`` (n, 3) by a vectorised quickhull.

    The fast counterpart of :func:`gift_wrap_hull` (B.2.10), with the same
    result.  ``tolerance`` is relative to the bounding-box diagonal
    (default :data:`DEFAULT_TOLERANCE`): points within it of the hull's
    surface are not vertices, and faces within it of coplanar are merged.
    Coordinates rounded from float32 (Blender meshes) need about 1e-6.

    The points farther than the tolerance outside the hull of the extreme
    points along 26 directions are found in one pass; only they enter the
    quickhull.  Returns a :class:`ConvexHull`.  The result is checked
    (faces planar, edges convex); input degenerate just above the
    tolerance, where rounding cannot decide which faces a point sees, is
    rebuilt with the tolerance ten times larger (up to 1e-6), and the
    tolerance used is the result's ``tolerance``.

    Which points a face sees is decided at the finer of ``tolerance`` and
    :data:`DEFAULT_TOLERANCE`, and coplanar faces are then merged at
    ``tolerance`` (Qhull's post-merging): deciding visibility at a
    tolerance as large as a dense mesh's facet sag gives triangles that
    are not convex at all (a 250 x 125 UV sphere at 6.4e-5).

    ``progress`` (optional) is called every so often as
    ``progress(done, total)``, ``total`` the number of points and ``done``
    non-decreasing up to it (it may start over if the hull is rebuilt at a
    larger tolerance); whatever it raises stops the work and propagates,
    and nothing is kept.  When every point is a hull vertex (a dense UV
    sphere) time is O(n log n), about 40 us per point at 250,000 points
    and 60 us at 2M, and memory about 1 kB per point (peak; 3.4 kB before
    the face arrays kept only a quarter of slack).
    """
    return _escalating(points, tolerance, _quickhull_3d, progress, fine_build=True)


def _consistent(hull, groups, frame):
    """Whether a solid hull's faces are planar and its edges convex.

    Checked in the local frame against twice the tolerance (merging allows
    each vertex that far from its polygon's mean plane): every polygon's
    vertices lie on its plane, every edge has exactly one twin, and at each
    edge the next vertex of the neighbouring polygon lies below the plane.
    Local convexity at every edge of a closed surface makes it convex.
    """
    limit = 2 * frame.eps
    X = frame.X[hull.vertex_indices]
    count = X.shape[0]
    us, vs, ws, faces = [], [], [], []
    levels = np.zeros(len(hull.faces))
    for index, rows in groups:
        for start in range(0, rows.shape[0], _BLOCK):
            part = slice(start, start + _BLOCK)
            heights = np.einsum("ijk,ik->ij", X[rows[part]], hull.normals[index[part]])
            level = heights.mean(axis=1)
            if np.any(np.abs(heights - level[:, None]) > limit):
                return False
            levels[index[part]] = level
        us.append(rows.ravel())
        vs.append(np.roll(rows, -1, axis=1).ravel())
        ws.append(np.roll(rows, -2, axis=1).ravel())
        faces.append(np.repeat(index, rows.shape[1]))
    u, v, w, face = (np.concatenate(x) for x in (us, vs, ws, faces))
    if u.size % 2:
        return False
    # Sorted by undirected edge, a closed surface pairs each half-edge with
    # its reverse in consecutive slots (one sort, no lookups).
    order = np.argsort(np.minimum(u, v) * count + np.maximum(u, v))
    first, second = order[0::2], order[1::2]
    if np.any(u[first] != v[second]) or np.any(v[first] != u[second]):
        return False
    # At each edge the neighbour's next vertex must lie below (or within
    # the tolerance of) this face's plane, both ways round.
    for mine, theirs in ((first, second), (second, first)):
        for start in range(0, mine.size, _BLOCK):
            own = face[mine[start:start + _BLOCK]]
            beyond = w[theirs[start:start + _BLOCK]]
            above = np.einsum("ij,ij->i", X[beyond], hull.normals[own]) - levels[own]
            if not np.all(above <= limit):
                return False
    return True


# The largest tolerance (relative) that an escalation may reach.
_ESCALATION_LIMIT = 1e-6


def _escalating(points, tolerance, build, progress=None, fine_build=False):
    """Run ``build(array, frame)`` at the tolerance, or ten times more.

    Points degenerate just above the tolerance (a lattice rotated and
    translated, so it is no longer exactly flat) give faces so thin that
    rounding tilts their planes by more than the tolerance; no hull is then
    consistent at that tolerance.  The result is checked
    (:func:`_consistent`) and rebuilt with the tolerance ten times larger,
    up to 1e-6 of the model's size, before giving up with a
    DegenerateGeometryError.  Clean input passes at the first attempt.
    With ``fine_build`` the builder's visibility tolerance
    (``frame.build_eps``) starts at :data:`DEFAULT_TOLERANCE` and, while
    the result is inconsistent, grows a thousandfold at a time up to the
    requested tolerance before that one grows.  ``progress`` is passed on.
    """
    array = _checked_points(points)
    relative = _relative_tolerance(tolerance)
    frame = _local_frame(array, relative)
    if frame is None:
        return _assemble(array, frame, 0, [0], {})
    # A builder that decides visibility on its own tolerance (the
    # quickhull) starts at the rounding level and merges at the requested
    # one; if the fine build is inconsistent (degenerate input), it is
    # coarsened towards the requested tolerance before that is raised.
    if fine_build:
        frame = frame._replace(build_eps=frame.eps * min(1.0, DEFAULT_TOLERANCE / relative))
    while True:
        try:
            hull = build(array, frame) if progress is None else build(array, frame, progress)
            if isinstance(hull, ConvexHull):
                return hull                  # a point, segment or polygon
            hull, groups = hull
            if _consistent(hull, groups, frame):
                return hull
            failure = "its faces are not planar and convex within the tolerance"
        except DegenerateGeometryError as exc:
            failure = str(exc)
        if fine_build and frame.build_eps < frame.eps * (1 - 1e-9):
            frame = frame._replace(build_eps=min(frame.eps, frame.build_eps * 1000))
            continue
        relative *= 10
        if relative > max(_ESCALATION_LIMIT, 10 * _relative_tolerance(tolerance)) * (1 + 1e-9):
            raise DegenerateGeometryError(
                f"no consistent convex hull up to a relative tolerance of {relative / 10:g}: {failure}")
        frame = frame._replace(eps=frame.eps * 10, tol_abs=frame.tol_abs * 10,
                               build_eps=frame.eps * 10 if fine_build else None)


# ---------------------------------------------------------------------------
# the reference method: the book's gift wrapping over planar faces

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


def _unit3(v, what):
    """``v / |v|`` for one 3-vector of local (|x| <= ~2) coordinates."""
    length = float(np.sqrt(v @ v))
    if length == 0.0:
        raise DegenerateGeometryError(f"{what} has zero length")
    return v / length


def _cross(a, b):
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
    if start_edge is not None and on_plane.size == 3:
        # Three points: the face is their triangle, already known to turn
        # the right way round the edge it was wrapped from.
        s, t = start_edge
        rest = [int(p) for p in on_plane if p != s and p != t]
        if len(rest) == 1 and _cross(X[t] - X[s], X[rest[0]] - X[s]) @ normal > 0:
            return np.array([s, t, rest[0]], dtype=np.int64), normal
    rel = rel[on_plane]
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
    return on_plane[ring], normal


def _gift_wrap_3d(X, eps):
    """B.2.10 step 4 over planar faces: wrap a face across each open edge.

    Fig. B.25 keeps a matched flag per triangle edge and searches the list
    for the reverse edge; a dictionary of open directed edges does the same
    (an edge is matched when its reverse is added), and a queue visits the
    unmatched ones in the order found.  Returns the rings (indices into X).
    """
    p1, _, normal = _highest_triangle(X, eps)
    faces, normals = [], []
    known = {}
    open_edges = {}
    queue = deque()

    def add(ring, face_normal):
        known[tuple(sorted(ring.tolist()))] = len(faces)
        faces.append(ring)
        normals.append(face_normal)
        ids = ring.tolist()
        for a, b in zip(ids, ids[1:] + ids[:1]):
            # The book's matched/unmatched marks: an edge is matched once
            # its reverse belongs to another face.
            if (b, a) in open_edges:
                del open_edges[(b, a)]
            else:
                open_edges[(a, b)] = len(faces) - 1
                queue.append((a, b))

    add(*_planar_face(X, eps, p1, normal))
    limit = 2 * X.shape[0] + 8
    budget = max(1, GIFT_WRAP_WORK_LIMIT // X.shape[0])
    while queue:
        a, b = queue.popleft()
        if (a, b) not in open_edges:
            continue
        if len(faces) > limit:
            raise DegenerateGeometryError("gift wrapping did not close the hull")
        if len(faces) >= budget:
            raise InvalidInputError(
                f"gift wrapping is O(n h): {X.shape[0]:,} points with more than {budget:,} faces exceed its "
                f"limit of {GIFT_WRAP_WORK_LIMIT:,} faces x points (a few seconds); use convex_hull, "
                "the fast method, which gives the same hull")
        n = normals[open_edges[(a, b)]]
        # Turn the face's plane about the unmatched edge until it meets a
        # point: the smallest dihedral turn (the book's largest cosine
        # between the two faces' normals).
        edge = _unit3(X[b] - X[a], "hull edge")
        # A refitted normal is perpendicular to the edge only to within the
        # tolerance; the turn is measured in the plane exactly across it.
        n = _unit3(n - (n @ edge) * edge, "hull face normal")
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
        ring, new_normal = _planar_face(X, eps, a, new_normal, start_edge=(b, a), apex=q)
        ids = ring.tolist()
        if b not in ids or ids[(ids.index(b) + 1) % len(ids)] != a:
            raise DegenerateGeometryError(
                "gift wrapping is inconsistent within the tolerance (face does not meet its edge)")
        if tuple(sorted(ids)) in known:
            # Found again from another edge: only possible within the
            # tolerance; the face is already there, so the edge is closed.
            open_edges.pop((a, b), None)
            open_edges.pop((b, a), None)
            continue
        add(ring, new_normal)
    if open_edges:
        raise DegenerateGeometryError("gift wrapping left unmatched edges")
    return faces


def gift_wrap_hull(points, tolerance=None):
    """Convex hull of ``points`` (n, 3) by gift wrapping (Parent B.2.10, Fig. B.25).

    Steps 1-3 find a first face through the highest point, step 4 wraps a
    face across each unmatched edge.  As the text after step 4 asks, each
    face is the convex polygon of all points within the tolerance of its
    supporting plane, wrapped in that plane the same way (so the listing's
    failure with more than three coplanar points does not arise).  Coplanar
    input is wrapped in its plane alone ("similarly in two dimensions").

    The reference for :func:`convex_hull`: same vertices, same faces, same
    ``tolerance`` meaning (and the same escalation when the input is
    degenerate just above it).  O(n h): a hull that needs more than
    :data:`GIFT_WRAP_WORK_LIMIT` faces times points (a few seconds, e.g.
    2,000 points all on the hull) raises InvalidInputError naming
    :func:`convex_hull` instead of running for minutes.
    """
    return _escalating(points, tolerance, _gift_wrap)


def _gift_wrap(array, frame):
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
