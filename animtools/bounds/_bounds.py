"""Bounding shapes of Parent's Appendix B.2.10: boxes, slabs and spheres.

* :func:`aabb` -- the axis-aligned bounding box (min/max per coordinate).
* :func:`slabs` and :func:`kdop` -- bounding slabs (Eq. B.32): pairs of planes
  ``P.N = d`` for user normals or the standard k-DOP direction sets.
* :func:`oriented_box` -- a near-minimum-volume oriented box (OBB), and
  :func:`pca_box`, the covariance-eigenvector box, for comparison.
* :func:`ritter_sphere` -- Ritter's approximate sphere exactly as Fig. B.23.
* :func:`minimal_sphere` -- the exact minimum enclosing sphere
  (Welzl's move-to-front, Gaertner's pivoting).

Points are ``(n, 3)`` float64 (a single ``(3,)`` point is accepted); an empty
set or NaN/inf raises :class:`~animtools.errors.InvalidInputError`.  Single
points, collinear and coplanar sets give shapes with zero extents where that
is the true answer.  Every constructor guarantees that ``shape.contains``
(with the default tolerance 0) is true for every input point: extents are
taken from the very same floating-point expressions ``contains`` evaluates.
"""

import itertools
from typing import NamedTuple

import numpy as np

from .._arrays import as_float_array, cross3, describe, unit_vectors
from ..errors import DegenerateGeometryError, InvalidInputError
from ._hull import convex_hull

__all__ = [
    "KDOP_DIRECTIONS",
    "Box",
    "Slabs",
    "Sphere",
    "aabb",
    "kdop",
    "minimal_sphere",
    "oriented_box",
    "pca_box",
    "ritter_sphere",
    "slabs",
]

# --------------------------------------------------------------------------
# Shared helpers
# --------------------------------------------------------------------------

def _points(points, name="points"):
    """``points`` as a (n, 3) float64 array with n >= 1."""
    array = as_float_array(points, name, trailing=(3,))
    array = array.reshape(-1, 3)
    if array.shape[0] == 0:
        raise InvalidInputError(f"{name} must contain at least one point, got none")
    return array


def _binary_exponent(values):
    """Exponent e with max|values| in [2^(e-1), 2^e) (0 for all zeros).

    Scaling by 2^-e is exact in binary floating point and commutes with
    +, -, *, / and sqrt, so a computation on scaled coordinates gives the
    same bits as on the originals, just without overflow or underflow.
    """
    largest = float(np.max(np.abs(values))) if np.size(values) else 0.0
    return int(np.frexp(largest)[1]) if largest > 0.0 else 0


def _midpoint(points):
    """Centre of the coordinate ranges; halves first so +-1e308 cannot overflow."""
    return 0.5 * points.min(axis=0) + 0.5 * points.max(axis=0)


def _query_points(points):
    """Points to test with ``contains``: any leading shape, trailing 3."""
    return as_float_array(points, "points", trailing=(3,))


def _project(points, normals):
    """Dot products ``P.N`` (..., k) written out per component.

    A BLAS matmul may pick different kernels (FMA or not, other summation
    orders) for different batch sizes, so a point could project one ulp
    differently when tested alone than when the extents were computed;
    the elementwise form gives every point the same bits every time.
    """
    return (points[..., 0:1] * normals[:, 0] + points[..., 1:2] * normals[:, 1]) + points[..., 2:3] * normals[:, 2]


def _box_coordinates(points, center, axes):
    """Coordinates of ``points`` in the box frame (same bits as ``Box.contains``)."""
    return _project(points - center, axes)


def _right_handed(axes):
    """Rows of ``axes`` as a right-handed orthonormal frame (third = first x second)."""
    first = axes[0] / np.linalg.norm(axes[0])
    second = axes[1] - (axes[1] @ first) * first
    second = second / np.linalg.norm(second)
    return np.array([first, second, cross3(first, second)])


def _perpendicular_frame(axis):
    """Two unit vectors completing ``axis`` (unit) to a right-handed frame.

    Plain floats: this runs once per volume evaluation of the box search,
    where numpy's per-call overhead would dominate.
    """
    ax, ay, az = (float(v) for v in axis)
    # Cross with the coordinate axis least aligned with ``axis``.
    if abs(ax) <= abs(ay) and abs(ax) <= abs(az):
        e1 = (0.0, az, -ay)
    elif abs(ay) <= abs(az):
        e1 = (-az, 0.0, ax)
    else:
        e1 = (ay, -ax, 0.0)
    norm = (e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]) ** 0.5
    ux, uy, uz = e1[0] / norm, e1[1] / norm, e1[2] / norm
    return np.array([ux, uy, uz]), np.array([ay * uz - az * uy, az * ux - ax * uz, ax * uy - ay * ux])


# --------------------------------------------------------------------------
# Boxes
# --------------------------------------------------------------------------

_CORNER_SIGNS = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))


class Box(NamedTuple):
    """A box ``center + sum_i t_i h_i axes[i]``, ``|t_i| <= 1``.

    ``axes`` rows are the unit box axes (a right-handed rotation matrix's
    rows), ``half_extents`` the half side lengths along them.  An
    axis-aligned box has identity axes.
    """

    center: np.ndarray
    axes: np.ndarray
    half_extents: np.ndarray

    @property
    def volume(self):
        """Volume ``8 h0 h1 h2`` (inf, without a warning, if it overflows)."""
        h0, h1, h2 = (float(h) for h in self.half_extents)
        return 8.0 * h0 * h1 * h2

    @property
    def area(self):
        """Surface area ``8 (h0 h1 + h1 h2 + h2 h0)``: tells flat boxes apart."""
        h0, h1, h2 = (float(h) for h in self.half_extents)
        return 8.0 * (h0 * h1 + h1 * h2 + h2 * h0)

    def corners(self):
        """The eight corners (8, 3), in the order of ``itertools.product((-1, 1), repeat=3)``."""
        return self.center + (_CORNER_SIGNS * self.half_extents) @ self.axes

    def contains(self, points, tolerance=0.0):
        """Whether each point (..., 3) lies in the box grown by ``tolerance``; shape (...)."""
        points = _query_points(points)
        local = _box_coordinates(points, self.center, self.axes)
        return np.all(np.abs(local) <= self.half_extents + tolerance, axis=-1)

    def matrix(self):
        """4x4 transform (column vectors) taking the cube [-1, 1]^3 onto the box."""
        m = np.eye(4)
        m[:3, :3] = self.axes.T * self.half_extents
        m[:3, 3] = self.center
        return m


def _fit_box(points, axes, origin=None):
    """The tightest box with the given axes (rows) around ``points``.

    Extents are measured in coordinates relative to ``origin`` (a point near
    the set) to keep far-from-origin clouds precise, then re-measured from the
    final centre with the same expression ``Box.contains`` uses, so that every
    input point passes ``contains`` with tolerance 0.
    """
    if origin is None:
        origin = _midpoint(points)
    local = _project(points - origin, axes)
    low, high = local.min(axis=0), local.max(axis=0)
    center = origin + (0.5 * (low + high)) @ axes
    half = np.max(np.abs(_box_coordinates(points, center, axes)), axis=0)
    return Box(center=center, axes=axes.copy(), half_extents=half)


def aabb(points):
    """Axis-aligned bounding box: min/max of each coordinate (B.2.10, "Bounding boxes")."""
    points = _points(points)
    low, high = points.min(axis=0), points.max(axis=0)
    center = 0.5 * low + 0.5 * high
    # With identity axes the box coordinates are exactly p - center, so this
    # is (max - min)/2 rounded the way contains will round it.
    half = np.maximum(high - center, center - low)
    return Box(center=center, axes=np.eye(3), half_extents=half)


def pca_box(points):
    """Box along the eigenvectors of the point covariance ("PCA box").

    Cheap and often good, but not minimal: for an isotropic covariance (a
    cube's corners) the eigenvectors are arbitrary, and a cluster of points
    inside the shape can tilt them far from the best box.
    """
    points = _points(points)
    origin = _midpoint(points)
    relative = points - origin
    # Eigenvectors do not care about scale; squares of 1e200 would overflow.
    relative = np.ldexp(relative, -_binary_exponent(relative))
    centered = relative - relative.mean(axis=0)
    _, vectors = np.linalg.eigh(centered.T @ centered)
    axes = _right_handed(vectors.T[::-1])
    return _fit_box(points, axes, origin)


# --------------------------------------------------------------------------
# Minimum-area rectangle of 2-D points (for the oriented box)
# --------------------------------------------------------------------------

_FILTER_ANGLES = np.linspace(0.0, 2.0 * np.pi, 64, endpoint=False)
_FILTER_DIRECTIONS = np.stack((np.cos(_FILTER_ANGLES), np.sin(_FILTER_ANGLES)), axis=1)


def _discard_interior_2d(xy):
    """Drop points strictly inside the polygon of 64 directional extremes.

    Akl-Toussaint: those points cannot be hull vertices, and on a few
    thousand points this leaves the Python hull loop a small fraction.
    """
    if xy.shape[0] <= 32:
        return xy
    block = 1 << 14
    if xy.shape[0] > block:
        candidates = np.unique(np.concatenate([start + np.argmax(_FILTER_DIRECTIONS @ xy[start:start + block].T, axis=1)
                                               for start in range(0, xy.shape[0], block)]))
        extremes = candidates[np.argmax(_FILTER_DIRECTIONS @ xy[candidates].T, axis=1)]
    else:
        # Directions by rows: argmax along contiguous memory.
        extremes = np.argmax(_FILTER_DIRECTIONS @ xy.T, axis=1)
    keep_order = np.concatenate(([True], extremes[1:] != extremes[:-1]))
    polygon = xy[extremes[keep_order]]
    if polygon.shape[0] > 1 and np.all(polygon[0] == polygon[-1]):
        polygon = polygon[:-1]
    if polygon.shape[0] < 3:
        return xy
    edges = np.roll(polygon, -1, axis=0) - polygon
    scale = np.max(np.abs(xy - xy[0]))
    # A margin keeps points on or near the polygon's edges: keeping a few
    # extra points costs nothing, losing a hull vertex would.
    margin = 1e-9 * scale * np.max(np.abs(edges))
    # The cross product of each edge with (point - edge start), as one
    # matrix product: (e_x, e_y) x (p - a) = p . (-e_y, e_x) - a . (-e_y, e_x).
    inward = np.stack((-edges[:, 1], edges[:, 0]))
    level = np.einsum("ij,ji->i", polygon, inward) + margin
    kept = []
    for start in range(0, xy.shape[0], block):
        part = xy[start:start + block]
        cross = part @ inward
        cross -= level
        kept.append(part[np.min(cross, axis=1) <= 0.0])
    return np.concatenate(kept)


def _hull_2d(xy):
    """Convex hull vertices (counter-clockwise, no collinear ones) by Andrew's monotone chain."""
    xy = _discard_interior_2d(xy)
    order = np.lexsort((xy[:, 1], xy[:, 0]))
    pts = xy[order]
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)
    pts = pts[keep]
    if len(pts) <= 2:
        return pts
    coords = pts.tolist()

    def chain(sequence):
        out = []
        for p in sequence:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 0:
                    break
                out.pop()
            out.append(p)
        return out

    lower = chain(coords)
    upper = chain(reversed(coords))
    return np.array(lower[:-1] + upper[:-1])


def _min_area_rectangle(xy):
    """Minimum-area enclosing rectangle of 2-D points: (area, unit direction of one side).

    One side of the optimum is collinear with a hull edge (Freeman and
    Shapira), which is what rotating calipers exploit; trying every edge
    direction against every hull vertex in blocks gives the same optimum.
    """
    hull = _hull_2d(xy)
    if len(hull) == 1:
        return 0.0, np.array([1.0, 0.0])
    if len(hull) == 2:
        d = hull[1] - hull[0]
        return 0.0, d / np.hypot(d[0], d[1])
    edges = np.roll(hull, -1, axis=0) - hull
    directions = edges / np.hypot(edges[:, 0], edges[:, 1])[:, None]
    best_area, best_direction = np.inf, directions[0]
    block = max(1, (1 << 20) // len(hull))
    for start in range(0, len(hull), block):
        d = directions[start:start + block]
        along = d @ hull.T
        across = (d[:, 0:1] * hull[:, 1]) - (d[:, 1:2] * hull[:, 0])
        area = np.ptp(along, axis=1) * np.ptp(across, axis=1)
        k = int(np.argmin(area))
        if area[k] < best_area:
            best_area, best_direction = float(area[k]), d[k]
    return best_area, best_direction


def _axis_box(points, axis):
    """Best box with one axis fixed: (volume, axes rows) for points (m, 3) and unit ``axis``.

    The extent along ``axis`` is fixed by the axis; the two others come
    from the exact minimum-area rectangle of the projection.
    """
    e1, e2 = _perpendicular_frame(axis)
    projected = points @ np.array([axis, e1, e2]).T
    height = float(projected[:, 0].max() - projected[:, 0].min())
    area, (c, s) = _min_area_rectangle(projected[:, 1:])
    u = c * e1 + s * e2
    axes = np.array([u, cross3(axis, u), axis])
    return height * area, axes


# --------------------------------------------------------------------------
# Oriented boxes
# --------------------------------------------------------------------------

def _fibonacci_hemisphere(count):
    """``count`` near-uniform unit vectors with z > 0 (one per axis line +-a)."""
    i = np.arange(count) + 0.5
    z = i / count
    phi = i * np.pi * (3.0 - np.sqrt(5.0))
    r = np.sqrt(1.0 - z * z)
    return np.stack((r * np.cos(phi), r * np.sin(phi), z), axis=1)


def _fibonacci_sphere(count):
    """``count`` near-uniform unit vectors over the whole sphere."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    phi = i * np.pi * (3.0 - np.sqrt(5.0))
    r = np.sqrt(1.0 - z * z)
    return np.stack((r * np.cos(phi), r * np.sin(phi), z), axis=1)


def _extreme_subset(points, count):
    """Indices of points extreme along ``count`` directions (all are hull vertices)."""
    directions = np.concatenate((_fibonacci_sphere(count), KDOP_DIRECTIONS[26]))
    k = len(directions)
    columns = np.arange(k)
    top, bottom = np.full(k, -np.inf), np.full(k, np.inf)
    top_index, bottom_index = np.zeros(k, dtype=np.intp), np.zeros(k, dtype=np.intp)
    # Directions by rows: the arg-extremes run along contiguous memory
    # (ten times faster than down the columns of points @ directions.T).
    block = max(1, (1 << 21) // k)
    for start in range(0, points.shape[0], block):
        projection = directions @ points[start:start + block].T
        for pick, best, index, better in ((np.argmax, top, top_index, np.greater),
                                          (np.argmin, bottom, bottom_index, np.less)):
            where = pick(projection, axis=1)
            value = projection[columns, where]
            # Strict: the first occurrence of an extreme wins.
            improved = better(value, best)
            best[improved] = value[improved]
            index[improved] = where[improved] + start
    return np.unique(np.concatenate((top_index, bottom_index)))


def _nelder_mead(f, x0, step, max_evaluations=400, xatol=1e-11):
    """Minimise ``f`` from ``x0`` by the Nelder-Mead simplex method (standard coefficients)."""
    n = len(x0)
    simplex = [np.asarray(x0, dtype=float)]
    for i in range(n):
        x = simplex[0].copy()
        x[i] += step
        simplex.append(x)
    values = [f(x) for x in simplex]
    evaluations = n + 1
    while evaluations < max_evaluations:
        order = np.argsort(values)
        simplex = [simplex[i] for i in order]
        values = [values[i] for i in order]
        size = max(np.max(np.abs(x - simplex[0])) for x in simplex[1:])
        if size < xatol:
            break
        centroid = np.mean(simplex[:-1], axis=0)
        reflected = centroid + (centroid - simplex[-1])
        fr = f(reflected)
        evaluations += 1
        if fr < values[0]:
            expanded = centroid + 2.0 * (centroid - simplex[-1])
            fe = f(expanded)
            evaluations += 1
            simplex[-1], values[-1] = (expanded, fe) if fe < fr else (reflected, fr)
        elif fr < values[-2]:
            simplex[-1], values[-1] = reflected, fr
        else:
            outside = fr < values[-1]
            contracted = centroid + (0.5 if outside else -0.5) * (centroid - simplex[-1])
            fc = f(contracted)
            evaluations += 1
            if fc < (fr if outside else values[-1]):
                simplex[-1], values[-1] = contracted, fc
            else:
                for i in range(1, n + 1):
                    simplex[i] = simplex[0] + 0.5 * (simplex[i] - simplex[0])
                    values[i] = f(simplex[i])
                evaluations += n
    k = int(np.argmin(values))
    return simplex[k], values[k]


def _refine_axis(points, axis, step, tick=None):
    """Locally minimise the one-axis-fixed box volume around ``axis``.

    The axis is moved in the tangent plane, ``normalize(a + u e1 + v e2)``:
    two parameters, no gimbal issues near the start, and the exact
    rectangle step makes the other two axes follow optimally.
    """
    e1, e2 = _perpendicular_frame(axis)

    def direction(x):
        d = axis + x[0] * e1 + x[1] * e2
        return d / np.linalg.norm(d)

    def volume(x):
        if tick is not None:
            tick()
        return _axis_box(points, direction(x))[0]

    best = np.zeros(2)
    value = volume(best)
    # The volume is only piecewise smooth (the rectangle's flush edge and
    # the extreme points switch), and a simplex can stall on a crease:
    # restarting it smaller from the best point gets it moving again.
    for scale, xatol in ((step, 1e-6), (step * 0.1, 1e-10)):
        x, v = _nelder_mead(volume, best, scale, xatol=xatol)
        if v <= value:
            best, value = x, v
    return direction(best), value


def _distinct_axes(axes, values, count, min_angle):
    """Up to ``count`` of the best ``axes`` whose lines are ``min_angle`` apart."""
    chosen = []
    cos_limit = np.cos(min_angle)
    for k in np.argsort(values, kind="stable"):
        if all(abs(axes[k] @ axes[j]) < cos_limit for j in chosen):
            chosen.append(int(k))
            if len(chosen) == count:
                break
    return chosen


# The box search costs O(subset) per volume evaluation and makes thousands
# of them, so its subset is capped; a hull of more points than
# _HULL_POINTS (every vertex of a dense sphere is a hull vertex) costs more
# than it saves, and directional extremes stand in for it.
_HULL_POINTS = 10_000
_SEARCH_POINTS = 2048


def _search_subset(relative):
    """Indices of the points the box search looks at: hull vertices, or most of them.

    Only hull vertices decide a bounding box.  The hull is used when
    the cloud has at most ``_HULL_POINTS`` points and the
    hull succeeds; otherwise, and to thin a hull of more than
    ``_SEARCH_POINTS`` vertices, the points extreme along many directions
    (all hull vertices, but vertices with a tiny normal cone can be missed
    -- the search adds those back when they stick out).  O(n) either way
    for large n.
    """
    n = relative.shape[0]
    if n <= 64:
        return np.arange(n)
    if n <= _HULL_POINTS:
        try:
            hull = convex_hull(relative)
        except DegenerateGeometryError:  # a flat cloud has no 3-D hull to thin it with
            hull = None
        if hull is not None and hull.dimension == 3 and len(hull.vertex_indices) >= 4:
            vertices = np.asarray(hull.vertex_indices, dtype=np.intp)
            if len(vertices) <= _SEARCH_POINTS:
                return vertices
            return vertices[_extreme_subset(relative[vertices], _SEARCH_POINTS // 2)]
    # About 1e8 projections whatever n (0.6 s); 128 directions at the least.
    return _extreme_subset(relative, int(np.clip(1e8 / n, 128, _SEARCH_POINTS // 2)))


# Volume evaluations a search typically makes (for progress reports).
_TYPICAL_EVALUATIONS = 3000


def _search_box(points, origin, progress=None):
    """Near-minimum-volume box by searching the first axis over the sphere.

    Candidate axes are the PCA eigenvectors, the coordinate axes and a
    Fibonacci grid over the hemisphere; the best few are refined by
    Nelder-Mead; for every axis tried the other two axes are the exact
    minimum-area rectangle of the projection.  The search runs on hull
    vertices (see :func:`_search_subset`); the winner is re-fitted to all
    points, and if points stick out of the box the search saw, they join the
    search set and the search continues from the best axes so far.

    Work on all n points: a few passes (extremes, projections), O(n); the
    search itself costs O(subset) per volume evaluation, and the subset is
    capped (:data:`_SEARCH_POINTS`).  ``progress(done, total)`` is called
    every 64 evaluations (see :func:`oriented_box`).
    """
    evaluations = [0]

    def tick():
        evaluations[0] += 1
        if progress is not None and evaluations[0] % 64 == 0:
            progress(min(evaluations[0], _TYPICAL_EVALUATIONS - 1), _TYPICAL_EVALUATIONS)

    relative = points - origin
    # Volumes of clouds near 1e100 or 1e-100 would overflow or underflow;
    # the search only needs ratios, so it runs on coordinates scaled near 1.
    relative = np.ldexp(relative, -_binary_exponent(relative))
    centered = relative - relative.mean(axis=0)
    _, singular, vt = np.linalg.svd(centered[_extreme_subset(centered, 64)], full_matrices=False)
    scale = singular[0] if singular.size else 0.0
    covariance = centered.T @ centered
    pca_axes = np.linalg.eigh(covariance)[1].T
    if scale == 0.0:
        return _fit_box(points, np.eye(3), origin)
    if singular.size < 2 or singular[1] <= 1e-12 * scale:
        # Collinear: the line is one axis, the others have zero extent.
        e1, e2 = _perpendicular_frame(vt[0])
        return _fit_box(points, np.array([vt[0], e1, e2]), origin)
    if singular.size < 3 or singular[2] <= 1e-12 * scale:
        # Coplanar: the plane normal is an axis (zero thickness); only the
        # rectangle in the plane remains, and it is exact.
        normal = cross3(vt[0], vt[1])
        _, axes = _axis_box(relative, normal / np.linalg.norm(normal))
        return _fit_box(points, _right_handed(axes), origin)

    subset = relative[_search_subset(relative)]
    # The grid only has to find the basins; a coarser subset does for it.
    coarse = subset if len(subset) <= 256 else subset[_extreme_subset(subset, 256)]
    candidates = np.concatenate((pca_axes, np.eye(3), _fibonacci_hemisphere(400)))
    best_axes, best_volume = None, np.inf
    for _ in range(4):
        values = []
        for a in candidates:
            tick()
            values.append(_axis_box(coarse if best_axes is None else subset, a)[0])
        starts = _distinct_axes(candidates, np.array(values), 4 if best_axes is None else 2, 0.15)
        results = sorted((_refine_axis(subset, candidates[k], 0.06, tick) for k in starts), key=lambda r: r[1])
        axes = _right_handed(_axis_box(subset, results[0][0])[1])
        # One pass over all points gives both the true box along these axes
        # and the points that stick out of the subset's box: the direction
        # sampling missed them, so the search's volume was too optimistic.
        # They join the subset and the search runs again from where it ended.
        # A matrix product: these are decisions, not the final extents
        # (which _fit_box measures the way Box.contains does).
        local = relative @ axes.T
        low, high = local.min(axis=0), local.max(axis=0)
        volume = float(np.prod(high - low))
        if volume < best_volume:
            best_axes, best_volume = axes, volume
        seen = subset @ axes.T
        outside = np.any((local < seen.min(axis=0) - 1e-12) | (local > seen.max(axis=0) + 1e-12), axis=1)
        del local
        if not np.any(outside):
            break
        extra = relative[outside]
        subset = np.concatenate((subset, extra[_extreme_subset(extra, 256)] if len(extra) > 64 else extra))
        candidates = np.concatenate(([r[0] for r in results], pca_axes, np.eye(3)))
    # The exact rectangle of all points about the best third axis (the
    # subset's rectangle can be a little off when it missed points): one
    # more O(n) pass, kept when it is smaller.
    _, full_axes = _axis_box(relative, best_axes[2])
    full_axes = _right_handed(full_axes)
    local = relative @ full_axes.T
    if float(np.prod(local.max(axis=0) - local.min(axis=0))) < best_volume:
        best_axes = full_axes
    del local
    if progress is not None:
        progress(_TYPICAL_EVALUATIONS, _TYPICAL_EVALUATIONS)
    return _fit_box(points, best_axes, origin)


def oriented_box(points, method="search", progress=None):
    """Oriented bounding box (OBB) of ``points`` (B.2.10, "oriented bounding boxes").

    ``method='search'`` (default) searches orientations for the minimum
    volume: it is within a fraction of a percent of the optimum on typical
    meshes and exact on boxes, where the PCA box can be several times too
    large.  ``method='pca'`` is :func:`pca_box`.  The result is never
    larger than :func:`aabb`, which is returned when no rotation beats it.
    Every point is inside the box (``contains`` with tolerance 0): the
    final box is fitted to all of them.

    The search's work on all n points is a few vectorised passes; the rest
    runs on at most a few thousand of them (2M points: a few seconds).
    ``progress`` (optional) is called every so often as
    ``progress(done, total)`` with ``done`` non-decreasing up to ``total``;
    whatever it raises stops the search and propagates.
    """
    points = _points(points)
    if method == "pca":
        box = pca_box(points)
    elif method == "search":
        box = _search_box(points, _midpoint(points), progress)
    else:
        raise InvalidInputError(f"method must be 'search' or 'pca', got {describe(method)}")
    axis_aligned = aabb(points)
    # Compare in scaled units, so that clouds whose volume over- or
    # underflows are still told apart; area breaks ties between flat boxes.
    exponent = _binary_exponent(axis_aligned.half_extents)
    if _size_key(box, exponent) < _size_key(axis_aligned, exponent):
        return box
    return axis_aligned


def _size_key(box, exponent):
    scaled = Box(box.center, box.axes, np.ldexp(box.half_extents, -exponent))
    return (scaled.volume, scaled.area)


# --------------------------------------------------------------------------
# Slabs (Eq. B.32) and k-DOPs
# --------------------------------------------------------------------------

def _normalized(rows):
    rows = np.asarray(rows, dtype=np.float64)
    return rows / np.linalg.norm(rows, axis=1, keepdims=True)


_AXES = np.eye(3)
_CORNER_DIAGONALS = np.array([[1.0, 1.0, 1.0], [1.0, 1.0, -1.0], [1.0, -1.0, 1.0], [1.0, -1.0, -1.0]])
_EDGE_DIAGONALS = np.array([[1.0, 1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 0.0, 1.0],
                            [1.0, 0.0, -1.0], [0.0, 1.0, 1.0], [0.0, 1.0, -1.0]])

KDOP_DIRECTIONS = {
    6: _AXES.copy(),
    14: np.concatenate((_AXES, _normalized(_CORNER_DIAGONALS))),
    18: np.concatenate((_AXES, _normalized(_EDGE_DIAGONALS))),
    26: np.concatenate((_AXES, _normalized(_CORNER_DIAGONALS), _normalized(_EDGE_DIAGONALS))),
}
"""Unit slab normals of the standard k-DOPs: k planes from k/2 directions.

6: the coordinate axes (the AABB); 14: axes and the 4 cube-corner diagonals;
18: axes and the 6 cube-edge diagonals; 26: all 13.  (Read-only arrays.)
"""
for _directions in KDOP_DIRECTIONS.values():
    _directions.setflags(write=False)


class Slabs(NamedTuple):
    """Bounding slabs ``minimum[i] <= P.normals[i] <= maximum[i]`` (Eq. B.32).

    Each row of ``normals`` is a unit normal; ``minimum`` and ``maximum``
    are the plane constants ``d = P.N`` of the two bounding planes.
    """

    normals: np.ndarray
    minimum: np.ndarray
    maximum: np.ndarray

    def contains(self, points, tolerance=0.0):
        """Whether each point (..., 3) lies between every pair of planes (Fig. B.21); shape (...)."""
        points = _query_points(points)
        d = _project(points, self.normals)
        return np.all((d >= self.minimum - tolerance) & (d <= self.maximum + tolerance), axis=-1)


def slabs(points, normals):
    """Bounding slabs of ``points`` for user normals (k, 3) or one normal (3,) (Eq. B.32).

    Normals are normalised so ``d`` is a distance; a zero normal raises
    :class:`~animtools.errors.DegenerateGeometryError`.
    """
    points = _points(points)
    normals = as_float_array(normals, "normals", trailing=(3,)).reshape(-1, 3)
    if normals.shape[0] == 0:
        raise InvalidInputError("normals must contain at least one normal, got none")
    normals = unit_vectors(normals, "slab normal")
    d = _project(points, normals)
    return Slabs(normals=normals, minimum=d.min(axis=0), maximum=d.max(axis=0))


def kdop(points, k):
    """Discrete-orientation polytope: slabs along ``KDOP_DIRECTIONS[k]`` (Eq. B.32)."""
    if k not in KDOP_DIRECTIONS:
        raise InvalidInputError(f"k must be one of {sorted(KDOP_DIRECTIONS)}, got {describe(k)}")
    return slabs(points, KDOP_DIRECTIONS[k])


# --------------------------------------------------------------------------
# Spheres
# --------------------------------------------------------------------------

class Sphere(NamedTuple):
    """A sphere (ball) ``|P - center| <= radius``."""

    center: np.ndarray
    radius: float

    @property
    def volume(self):
        return 4.0 / 3.0 * np.pi * self.radius ** 3

    def contains(self, points, tolerance=0.0):
        """Whether each point (..., 3) is within ``radius + tolerance`` of the centre; shape (...)."""
        points = _query_points(points)
        return _sphere_distances(points, self.center) <= self.radius + tolerance


def _sphere_distances(points, center):
    """|P - C| in one fixed expression, shared by ``Sphere.contains`` and the constructors.

    Differences beyond 1e140 or below 1e-140 are scaled by a power of two
    first (exact, so the same bits as unscaled where both are in range).
    """
    d = points - center
    exponent = _binary_exponent(d)
    if not -465 < exponent < 465:
        d = np.ldexp(d, -exponent)
    distance = np.sqrt((d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]) + d[..., 2] * d[..., 2])
    return distance if -465 < exponent < 465 else np.ldexp(distance, exponent)


def _enclosing_radius(points, center, radius):
    """``radius``, raised if needed so ``Sphere.contains`` holds for every point.

    The constructions are exact in real arithmetic; this absorbs their last
    few ulps of rounding.
    """
    farthest = 0.0
    for start in range(0, points.shape[0], 1 << 16):
        farthest = max(farthest, float(np.max(_sphere_distances(points[start:start + (1 << 16)], center))))
    return max(float(radius), farthest)


def ritter_sphere(points):
    """Ritter's approximate bounding sphere, as Fig. B.23 (errata: ``pli`` is ``p1i``).

    1. Find the points of minimum and maximum x, y and z (first occurrence,
       as the listing's strict comparisons).
    2. Of the three pairs take the most separated; the sphere on it as a
       diameter is the first guess.
    3. Visit every point in order; one outside moves the sphere towards it
       and grows it just enough: the new radius is the mean of the old one
       and the distance, so the old sphere stays inside the new one.

    The result is typically 5-20% larger than :func:`minimal_sphere`.  Step 3
    is sequential, but the sphere only changes at a point outside it, so the
    next such point is found by vectorised scans; the arithmetic is the
    listing's, in float64.  A final pass absorbs rounding (the listing prints
    "ERROR" there) so that every point is contained.
    """
    original = _points(points)
    # Run on points scaled by a power of two: exact, so the listing's
    # arithmetic is unchanged, but squared distances cannot overflow.
    exponent = _binary_exponent(original)
    points = np.ldexp(original, -exponent)
    lows, highs = np.argmin(points, axis=0), np.argmax(points, axis=0)
    diam2 = -1.0
    p1i = p2i = 0
    for low, high in zip(lows, highs):
        d = points[low] - points[high]
        pair_diam2 = float(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        if pair_diam2 > diam2:
            diam2, p1i, p2i = pair_diam2, int(low), int(high)
    cx, cy, cz = ((points[p1i] + points[p2i]) / 2).tolist()
    rad2 = diam2 / 4
    rad = float(np.sqrt(rad2))

    x, y, z = (np.ascontiguousarray(points[:, j]) for j in range(3))
    n, start, block = points.shape[0], 0, 4096
    while start < n:
        stop = min(start + block, n)
        dx, dy, dz = x[start:stop] - cx, y[start:stop] - cy, z[start:stop] - cz
        outside = np.flatnonzero(dx * dx + dy * dy + dz * dz > rad2)
        if outside.size == 0:
            start = stop
            continue
        i = start + int(outside[0])
        px, py, pz = float(x[i]), float(y[i]), float(z[i])
        dx, dy, dz = px - cx, py - cy, pz - cz
        dist = float(np.sqrt(dx * dx + dy * dy + dz * dz))
        newrad = (rad + dist) / 2
        delta = dist - newrad
        cx = (newrad * cx + delta * px) / dist
        cy = (newrad * cy + delta * py) / dist
        cz = (newrad * cz + delta * pz) / dist
        rad = newrad
        rad2 = rad * rad
        start = i + 1
    center = np.ldexp(np.array([cx, cy, cz]), exponent)
    return Sphere(center=center, radius=_enclosing_radius(original, center, np.ldexp(rad, exponent)))


# ---- exact minimal sphere -------------------------------------------------

# Relative size below which a new boundary point counts as lying in the
# affine hull of the others (Gaertner's "push fails"): its circumsphere
# would be unbounded or meaningless.
_AFFINE_TOLERANCE = 1e-12
# Relative excess (of r^2) a point must have to count as outside: rounding
# in d^2 - r^2 is a few ulps of r^2.
_EXCESS_TOLERANCE = 1e-13


def _circumsphere(boundary):
    """Centre and squared radius of the smallest sphere through 1-4 points.

    Points are Python 3-tuples.  With q_i = b_i - b_0, the centre
    b_0 + x lies in their affine hull and satisfies 2 q_i.x = |q_i|^2;
    a Gram-Schmidt basis of the q_i (twice orthogonalised) turns that into a
    triangular solve, and its pivots are the distances of each point from
    the hull of the previous ones, which detect affine dependence.  Returns
    None when the points are (numerically) affinely dependent.
    """
    b0 = boundary[0]
    if len(boundary) == 1:
        return b0, 0.0
    basis, rows, squares = [], [], []
    for b in boundary[1:]:
        q = [b[0] - b0[0], b[1] - b0[1], b[2] - b0[2]]
        qq = q[0] * q[0] + q[1] * q[1] + q[2] * q[2]
        v = list(q)
        coefficients = [0.0] * len(basis)
        for _ in range(2):
            for j, e in enumerate(basis):
                c = v[0] * e[0] + v[1] * e[1] + v[2] * e[2]
                coefficients[j] += c
                v = [v[0] - c * e[0], v[1] - c * e[1], v[2] - c * e[2]]
        norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) ** 0.5
        if not norm > _AFFINE_TOLERANCE * qq ** 0.5:
            return None
        basis.append([v[0] / norm, v[1] / norm, v[2] / norm])
        rows.append(coefficients + [norm])
        squares.append(qq)
    mu = []
    for row, qq in zip(rows, squares):
        mu.append((0.5 * qq - sum(r * m for r, m in zip(row, mu))) / row[-1])
    x = [sum(m * e[k] for m, e in zip(mu, basis)) for k in range(3)]
    return (b0[0] + x[0], b0[1] + x[1], b0[2] + x[2]), x[0] * x[0] + x[1] * x[1] + x[2] * x[2]


class _Ball:
    """Mutable state of the move-to-front solver: the current ball and its support."""

    __slots__ = ("center", "r2", "support")

    def __init__(self):
        self.center, self.r2, self.support = (0.0, 0.0, 0.0), -1.0, []


def _move_to_front(items, end, boundary, ball):
    """Welzl's algorithm with Gaertner's move-to-front heuristic.

    Computes the smallest ball enclosing ``items[:end]`` with ``boundary``
    on its surface.  ``items`` are (index, x, y, z) tuples, reordered in
    place so that support points drift to the front.  The recursion is over
    the boundary set, so its depth is at most 4 whatever the number of points.
    """
    if len(boundary) == 4:
        return
    k = 0
    while k < end:
        item = items[k]
        cx, cy, cz = ball.center
        dx, dy, dz = item[1] - cx, item[2] - cy, item[3] - cz
        if dx * dx + dy * dy + dz * dz - ball.r2 > _EXCESS_TOLERANCE * max(ball.r2, 0.0):
            pushed = boundary + [item]
            sphere = _circumsphere([p[1:] for p in pushed])
            if sphere is not None:
                ball.center, ball.r2 = sphere
                ball.support = [p[0] for p in pushed]
                _move_to_front(items, k, pushed, ball)
                items.insert(0, items.pop(k))
        k += 1


def _solve_small(items):
    """Exact minimal ball of a few hundred (index, x, y, z) items (reordered in place)."""
    ball = _Ball()
    _move_to_front(items, len(items), [], ball)
    return ball


def _spread_violators(dx, dy, dz, excess, outside, batch):
    """Up to ``batch`` outside points: the worst overall and the worst per direction cone.

    Taking only the farthest points would pick neighbours of one spot; one
    per cone (octant x dominant axis) spreads the batch around the sphere,
    which is what fixes the support in few rounds.
    """
    if outside.size <= batch:
        return outside
    e = excess[outside]
    half = batch // 2
    worst = outside[np.argpartition(e, -half)[-half:]]
    vx, vy, vz = dx[outside], dy[outside], dz[outside]
    cone = ((vx > 0) + 2 * (vy > 0) + 4 * (vz > 0)) * 3 + np.argmax(np.abs(np.stack((vx, vy, vz))), axis=0)
    order = np.argsort(-e, kind="stable")
    _, first = np.unique(cone[order], return_index=True)
    return np.unique(np.concatenate((worst, outside[order[first]])))


def minimal_sphere(points, return_support=False):
    """The smallest sphere enclosing ``points`` (exact up to rounding).

    The book (B.2.10, "Bounding spheres") calls the optimal sphere expensive
    and offers Ritter's method (:func:`ritter_sphere`) instead; this is the
    exact one.  The expected-linear algorithm of Welzl (with Gaertner's
    move-to-front heuristic) runs on a small working set: the extreme
    points along 7 directions first, then repeatedly the points one
    vectorised pass finds outside the current ball (the worst ones, spread
    over directions), Gaertner's pivoting in batches.  The radius grows
    strictly each round, and the round with no point outside ends it; the
    ball is then determined by a support set of at most 4 points.

    Coordinates are taken relative to the bounding-box centre and each
    circumsphere relative to its first point, so clouds far from the origin
    keep their precision.  The returned radius is the largest distance from
    the centre to any point, so ``contains`` holds for all points.

    With ``return_support=True`` returns ``(sphere, support)``, the indices
    of the (at most 4) points on the sphere that determine it.
    """
    points = _points(points)
    origin = _midpoint(points)
    relative = points - origin
    exponent = _binary_exponent(relative)
    x, y, z = (np.ldexp(relative[:, j], -exponent) for j in range(3))

    s, t = x + y, x - y
    seeds = [x, y, z, s + z, s - z, t + z, t - z]
    first = np.unique([f(v) for v in seeds for f in (np.argmin, np.argmax)])
    items = [(int(i), float(x[i]), float(y[i]), float(z[i])) for i in first]
    in_working_set = set(int(i) for i in first)

    ball = _solve_small(items)
    for _ in range(1000):
        cx, cy, cz = ball.center
        dx, dy, dz = x - cx, y - cy, z - cz
        excess = (dx * dx + dy * dy + dz * dz) - ball.r2
        outside = np.flatnonzero(excess > _EXCESS_TOLERANCE * ball.r2)
        if outside.size == 0:
            break
        batch = [int(i) for i in _spread_violators(dx, dy, dz, excess, outside, 32) if int(i) not in in_working_set]
        if not batch:
            # Only points the solver judged to be on the sphere (within
            # rounding) remain outside: the ball is final.
            break
        in_working_set.update(batch)
        # New points go to the front: they are the likeliest support points
        # (Gaertner's pivot is moved to the front the same way).
        items[:0] = [(i, float(x[i]), float(y[i]), float(z[i])) for i in batch]
        ball = _solve_small(items)

    center = origin + np.ldexp(np.array(ball.center), exponent)
    sphere = Sphere(center=center, radius=_enclosing_radius(points, center, 0.0))
    if return_support:
        return sphere, np.array(sorted(ball.support), dtype=np.intp)
    return sphere
