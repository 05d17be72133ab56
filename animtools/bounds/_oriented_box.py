"""The oriented bounding box: a search of orientations for the minimum volume.

The first box axis is searched over the sphere; for each axis tried, the
other two come from the exact minimum-area rectangle of the projection
(:mod:`._rectangles`).  The search runs on hull vertices, capped in number,
and the winner is fitted to every point.
"""

from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from .._arrays import cross3, describe
from ..errors import DegenerateGeometryError, InvalidInputError
from ._boxes import Box, _fit_box, _right_handed, aabb, pca_box
from ._hull import convex_hull
from ._rectangles import _min_area_rectangle
from ._shared import _binary_exponent, _midpoint, _points
from ._slabs import KDOP_DIRECTIONS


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


def _evaluation_counter(progress):
    """A tick to call before each volume evaluation: reports ``progress`` every 64."""
    evaluations = [0]

    def tick():
        evaluations[0] += 1
        if progress is not None and evaluations[0] % 64 == 0:
            progress(min(evaluations[0], _TYPICAL_EVALUATIONS - 1), _TYPICAL_EVALUATIONS)

    return tick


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
    tick = _evaluation_counter(progress)
    relative = points - origin
    # Volumes of clouds near 1e100 or 1e-100 would overflow or underflow;
    # the search only needs ratios, so it runs on coordinates scaled near 1.
    relative = np.ldexp(relative, -_binary_exponent(relative))
    centered = relative - relative.mean(axis=0)
    flat = _box_without_volume(points, origin, relative, centered)
    if flat is not None:
        return flat
    pca_axes = np.linalg.eigh(centered.T @ centered)[1].T
    best_axes, best_volume = _search_axes(relative, pca_axes, tick)
    best_axes = _with_full_rectangle(relative, best_axes, best_volume)
    if progress is not None:
        progress(_TYPICAL_EVALUATIONS, _TYPICAL_EVALUATIONS)
    return _fit_box(points, best_axes, origin)


def _box_without_volume(points, origin, relative, centered):
    """The box of a single point, a line or a plane; None for a cloud with volume.

    Judged from the singular values of the extreme points: a line is one
    axis with zero extent across it, and a plane's normal is an axis (zero
    thickness) with the exact minimum-area rectangle in the plane.
    """
    _, singular, vt = np.linalg.svd(centered[_extreme_subset(centered, 64)], full_matrices=False)
    scale = singular[0] if singular.size else 0.0
    if scale == 0.0:
        return _fit_box(points, np.eye(3), origin)
    if singular.size < 2 or singular[1] <= 1e-12 * scale:
        e1, e2 = _perpendicular_frame(vt[0])
        return _fit_box(points, np.array([vt[0], e1, e2]), origin)
    if singular.size < 3 or singular[2] <= 1e-12 * scale:
        normal = cross3(vt[0], vt[1])
        _, axes = _axis_box(relative, normal / np.linalg.norm(normal))
        return _fit_box(points, _right_handed(axes), origin)
    return None


def _search_axes(relative, pca_axes, tick):
    """Best box axes (rows) and their volume over all points, by rounds of search.

    Each round evaluates the candidate axes, refines the best few and
    measures the winner against all points in one pass; points sticking
    out of the subset's box (the direction sampling missed them, so the
    search's volume was too optimistic) join the subset, and the next
    round starts from the best axes so far.
    """
    subset = relative[_search_subset(relative)]
    # The grid only has to find the basins; a coarser subset does for it.
    coarse = subset if len(subset) <= 256 else subset[_extreme_subset(subset, 256)]
    candidates = np.concatenate((pca_axes, np.eye(3), _fibonacci_hemisphere(400)))
    best_axes, best_volume = None, np.inf
    for _ in range(4):
        first_round = best_axes is None
        refined = _refined_axes(coarse if first_round else subset, subset, candidates,
                                4 if first_round else 2, tick)
        axes = _right_handed(_axis_box(subset, refined[0][0])[1])
        volume, outside = _volume_and_outliers(relative, subset, axes)
        if volume < best_volume:
            best_axes, best_volume = axes, volume
        if not np.any(outside):
            break
        extra = relative[outside]
        subset = np.concatenate((subset, extra[_extreme_subset(extra, 256)] if len(extra) > 64 else extra))
        candidates = np.concatenate(([r[0] for r in refined], pca_axes, np.eye(3)))
    return best_axes, best_volume


def _refined_axes(grid_points, subset, candidates, count, tick):
    """The ``count`` best distinct ``candidates`` (judged on ``grid_points``), refined on ``subset``.

    Returns ``(axis, volume)`` pairs, smallest volume first.
    """
    values = []
    for a in candidates:
        tick()
        values.append(_axis_box(grid_points, a)[0])
    starts = _distinct_axes(candidates, np.array(values), count, 0.15)
    return sorted((_refine_axis(subset, candidates[k], 0.06, tick) for k in starts), key=lambda r: r[1])


def _volume_and_outliers(relative, subset, axes):
    """Volume of all points' box along ``axes``, and which points stick out of the subset's.

    A matrix product: these are decisions, not the final extents (which
    _fit_box measures the way Box.contains does).
    """
    local = relative @ axes.T
    low, high = local.min(axis=0), local.max(axis=0)
    volume = float(np.prod(high - low))
    seen = subset @ axes.T
    outside = np.any((local < seen.min(axis=0) - 1e-12) | (local > seen.max(axis=0) + 1e-12), axis=1)
    return volume, outside


def _with_full_rectangle(relative, best_axes, best_volume):
    """``best_axes``, or the exact rectangle of all points about its third axis if smaller.

    The subset's rectangle can be a little off when it missed points: one
    more O(n) pass.
    """
    _, full_axes = _axis_box(relative, best_axes[2])
    full_axes = _right_handed(full_axes)
    local = relative @ full_axes.T
    if float(np.prod(local.max(axis=0) - local.min(axis=0))) < best_volume:
        return full_axes
    return best_axes


def oriented_box(points: npt.ArrayLike, method: str = "search",
                 progress: Callable[[int, int], object] | None = None) -> Box:
    """Oriented bounding box (OBB) of a point set (B.2.10, "oriented bounding boxes").

    ``method='search'`` searches orientations for the minimum volume: it is
    within a fraction of a percent of the optimum on typical meshes and
    exact on boxes, where the PCA box can be several times too large.  The
    result is never larger than :func:`aabb`, which is returned when no
    rotation beats it.  The search's work on all n points is a few
    vectorised passes; the rest runs on at most a few thousand of them (2M
    points: a few seconds).

    Parameters
    ----------
    points : (n, 3) or (3,) array_like
        The point set, n >= 1.
    method : {'search', 'pca'}, optional
        ``'search'`` (default), or ``'pca'`` for :func:`pca_box`.
    progress : callable, optional
        Called every so often as ``progress(done, total)`` with ``done``
        non-decreasing up to ``total``; whatever it raises stops the search
        and propagates.

    Returns
    -------
    Box
        Fitted to all points: every point passes ``contains`` with
        tolerance 0.

    Raises
    ------
    InvalidInputError
        If ``points`` is invalid or ``method`` is neither 'search' nor 'pca'.

    Examples
    --------
    >>> from animtools import bounds
    >>> card = [[x, y, 0.0] for x in (-3.0, 3.0) for y in (-2.0, 2.0)] + [[1.0, 0.5, 0.0]]
    >>> turn = np.array([[0.6, -0.8, 0.0], [0.8, 0.6, 0.0], [0.0, 0.0, 1.0]])
    >>> turned = np.array(card) @ turn.T
    >>> np.round(np.sort(bounds.oriented_box(turned).half_extents), 6).tolist()
    [0.0, 2.0, 3.0]
    >>> np.round(np.sort(bounds.oriented_box(turned, method="pca").half_extents), 3).tolist()
    [0.0, 2.058, 3.038]
    >>> round(bounds.aabb(turned).area, 6)
    97.92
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
    """(volume, area) of ``box`` with its extents scaled by 2**-exponent."""
    scaled = Box(box.center, box.axes, np.ldexp(box.half_extents, -exponent))
    return (scaled.volume, scaled.area)
