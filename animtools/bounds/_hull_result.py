"""The convex hull result: its type, its assembly from polygons, its check.

Both hull methods hand their polygons to :func:`_assemble`, so equal faces
give bit-identical hulls; :func:`_consistent` is the check that decides
whether a hull built at some tolerance is planar and convex.
"""

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, cross3, require_nonzero, row_blocks, unit_vectors, vector_norm
from ._grouped import _faces_by_size
from ._hull_frame import _NUMBERS_PER_ROW, _dot3, _nonnegative, _perpendicular


class ConvexHull(NamedTuple):
    """Convex hull of a point set (Parent B.2.10), as planar polygons.

    Returned by :func:`convex_hull` and :func:`gift_wrap_hull`.  Coplanar
    triangles are merged, so every face is a strictly convex polygon, and
    points on a face or an edge are not vertices.

    Attributes
    ----------
    vertices : (k, 3) ndarray
        Hull vertex coordinates.
    vertex_indices : (k,) ndarray of int
        Their indices in the input (the first occurrence of duplicated
        coordinates), in increasing order.
    faces : list of (m,) ndarray of int
        One strictly convex polygon per face, indices into ``vertices``,
        counter-clockwise seen from outside.
    normals : (f, 3) ndarray
        Unit outward normals of the faces.
    offsets : (f,) ndarray
        Plane offsets: ``normals[i] @ x == offsets[i]`` on face ``i``.
    dimension : int
        3 for a solid, 2 for a flat polygon (one face, its normal chosen
        with its largest component positive), 1 for a segment and 0 for a
        point.
    tolerance : float
        The absolute distance used to decide planarity (the relative
        tolerance times the bounding-box diagonal).

    Examples
    --------
    >>> import itertools
    >>> from animtools import bounds
    >>> cube = [list(corner) for corner in itertools.product((0.0, 1.0), repeat=3)]
    >>> hull = bounds.convex_hull(cube + [[0.5, 0.5, 0.5], [0.5, 0.5, 1.0]])
    >>> hull.dimension, len(hull.vertices), len(hull.faces)
    (3, 8, 6)
    >>> sorted(len(face) for face in hull.faces)
    [4, 4, 4, 4, 4, 4]
    >>> round(hull.volume, 6), round(hull.area, 6)
    (1.0, 6.0)
    """

    vertices: np.ndarray
    vertex_indices: np.ndarray
    faces: list
    normals: np.ndarray
    offsets: np.ndarray
    dimension: int
    tolerance: float

    def triangles(self) -> np.ndarray:
        """Fan triangulation of the faces.

        Each polygon (v0, v1, ..., vk) gives the triangles (v0, vi, vi+1),
        which keep the faces' counter-clockwise orientation.

        Returns
        -------
        (t, 3) ndarray of int
            Indices into ``vertices``.

        Examples
        --------
        >>> from animtools import bounds
        >>> tetrahedron = bounds.convex_hull(np.eye(4, 3))
        >>> tetrahedron.triangles().shape
        (4, 3)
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
    def area(self) -> float:
        """Surface area (the polygon's area for a flat hull, 0 below that)."""
        if self.dimension < 2:
            return 0.0
        corners = self.vertices[self.triangles()]
        doubled = cross3(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        return float(np.sum(vector_norm(doubled)) / 2.0)

    @property
    def volume(self) -> float:
        """Enclosed volume (0 unless ``dimension`` is 3).

        Sum of the tetrahedra from the vertex centroid to each fan triangle;
        the centroid as origin keeps the determinants free of cancellation.
        """
        if self.dimension < 3:
            return 0.0
        corners = self.vertices[self.triangles()] - np.mean(self.vertices, axis=0)
        det = np.einsum("ij,ij->i", corners[:, 0], cross3(corners[:, 1], corners[:, 2]))
        return float(np.sum(det) / 6.0)

    def contains(self, points: npt.ArrayLike, tolerance: float | None = None) -> np.ndarray:
        """Which points lie inside the hull.

        A point is inside when it lies at most ``tolerance`` outside every
        face plane.  For a flat hull the planes are the polygon's plane
        (both sides) and its edges; for a segment or a point, planes
        bounding it in all three directions.  The cost is O(points x faces).

        Parameters
        ----------
        points : (..., 3) array_like
            Points to test; NaN or inf raise InvalidInputError.
        tolerance : float, optional
            Absolute distance a point may lie outside.  The default is three
            times the hull's ``tolerance``: a point is dropped within the
            tolerance of a triangle, and merged faces are planar within
            twice it.

        Returns
        -------
        (...) ndarray of bool
            True where the point is inside.

        Raises
        ------
        InvalidInputError
            If ``points`` is not (..., 3) numbers or ``tolerance`` is negative.

        Examples
        --------
        >>> from animtools import bounds
        >>> hull = bounds.convex_hull(np.eye(4, 3))
        >>> hull.contains([[0.2, 0.2, 0.2], [1.0, 1.0, 1.0]]).tolist()
        [True, False]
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


def _corner_columns(X, ids):
    """Coordinates of the corners of polygons ``ids`` (m, k): k (x, y, z) column triples."""
    columns = X[:, 0], X[:, 1], X[:, 2]
    return [tuple(column[corner] for column in columns) for corner in ids.T]


def _mean_corner(corners):
    """The polygons' vertex centroids, by component (summed corner after corner, as numpy's mean)."""
    total = list(corners[0])
    for corner in corners[1:]:
        total = [t + c for t, c in zip(total, corner)]
    return [t / len(corners) for t in total]


def _face_normals(X, vertex_ids, rows):
    """Unit normals of polygons ``rows`` (positions in ``vertex_ids``) from Newell's vector area.

    By coordinate column (numpy's reductions along rows of three are slow),
    the operations in the order of the (m, k, 3) form, so bit for bit the
    same.  In blocks: a dense mesh has millions of triangles, and the
    temporaries would otherwise cost hundreds of bytes per input point.
    """
    unit = np.empty((rows.shape[0], 3))
    for part in row_blocks(rows.shape[0], _NUMBERS_PER_ROW):
        corners = _corner_columns(X, vertex_ids[rows[part]])
        centre = _mean_corner(corners)
        centred = [[c - m for c, m in zip(corner, centre)] for corner in corners]
        area = None
        for here, after in zip(centred, centred[1:] + centred[:1]):
            (ax, ay, az), (bx, by, bz) = here, after
            term = (ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)
            area = list(term) if area is None else [a + t for a, t in zip(area, term)]
        scale = np.maximum(np.maximum(np.abs(area[0]), np.abs(area[1])), np.abs(area[2]))
        require_nonzero(scale, "hull face")
        scaled = [a / scale for a in area]
        length = np.sqrt(scaled[0] * scaled[0] + scaled[1] * scaled[1] + scaled[2] * scaled[2])
        for axis in range(3):
            unit[part, axis] = scaled[axis] / length
    return unit


def _face_offsets(points, vertex_ids, rows, unit):
    """Plane offsets of the polygons through their centroids, in input units."""
    offset = np.empty(rows.shape[0])
    for part in row_blocks(rows.shape[0], _NUMBERS_PER_ROW):
        centroid = _mean_corner(_corner_columns(points, vertex_ids[rows[part]]))
        offset[part] = _dot3(unit[part, 0], unit[part, 1], unit[part, 2], *centroid)
    return offset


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
        unit = _face_normals(frame.X, vertex_ids, rows)
        if dimension == 2:
            # A flat hull has two sides; pick the one whose normal has its
            # largest component positive, so the result does not depend on
            # which points happened to span the plane.
            largest = np.argmax(np.abs(unit[0]) > np.max(np.abs(unit[0])) - 1e-9)
            if unit[0, largest] < 0:
                rows = _canonical_rows(rows[:, ::-1])
                unit = -unit
        groups.append((np.arange(len(faces), len(faces) + rows.shape[0]), rows))
        faces.extend(rows)
        normals.append(unit)
        offsets.append(_face_offsets(points, vertex_ids, rows, unit))
    if normals:
        normals = np.concatenate(normals)
        offsets = np.concatenate(offsets)
    else:
        normals = np.empty((0, 3))
        offsets = np.empty(0)
    hull = ConvexHull(vertices, vertex_ids, faces, normals, offsets, int(dimension), float(tol_abs))
    return (hull, groups) if with_groups else hull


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
    columns = X[:, 0], X[:, 1], X[:, 2]
    normals = hull.normals[:, 0], hull.normals[:, 1], hull.normals[:, 2]
    count = X.shape[0]
    us, vs, ws, faces = [], [], [], []
    levels = np.zeros(len(hull.faces))
    for index, rows in groups:
        k = rows.shape[1]
        for part in row_blocks(rows.shape[0], _NUMBERS_PER_ROW):
            own = [n[index[part]] for n in normals]
            heights = [_dot3(*corner, *own) for corner in _corner_columns(X, rows[part])]
            level = heights[0]
            for height in heights[1:]:
                level = level + height
            level = level / k
            if any((np.abs(height - level) > limit).any() for height in heights):
                return False
            levels[index[part]] = level
        us.append(rows.ravel())
        vs.append(rows[:, np.r_[1:k, 0]].ravel())
        ws.append(rows[:, np.r_[2:k, 0, 1]].ravel())
        faces.append(index.repeat(k))
    u, v, w, face = (np.concatenate(x) for x in (us, vs, ws, faces))
    if u.size % 2:
        return False
    # Sorted by undirected edge, a closed surface pairs each half-edge with
    # its reverse in consecutive slots (one sort, no lookups).
    order = (np.minimum(u, v) * count + np.maximum(u, v)).argsort()
    first, second = order[0::2], order[1::2]
    if (u[first] != v[second]).any() or (v[first] != u[second]).any():
        return False
    # At each edge the neighbour's next vertex must lie below (or within
    # the tolerance of) this face's plane, both ways round.
    for mine, theirs in ((first, second), (second, first)):
        for part in row_blocks(mine.size, _NUMBERS_PER_ROW):
            own = face[mine[part]]
            beyond = w[theirs[part]]
            above = _dot3(*(c[beyond] for c in columns), *(n[own] for n in normals)) - levels[own]
            if not (above <= limit).all():
                return False
    return True
