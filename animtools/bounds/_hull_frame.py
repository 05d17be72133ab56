"""Shared set-up of the hull builders (Parent B.2.10 "Convex hull").

Argument checks, the local frame every orientation test runs in, the
extreme points along 26 directions and the well-spread starting simplex
that tells a solid from a flat, linear or single-point set.
"""

from typing import NamedTuple

import numpy as np

from .._arrays import as_float_array, cross3, describe, row_blocks, unit_vectors, vector_norm
from ..errors import InvalidInputError

#: Default planarity tolerance, as a fraction of the bounding-box diagonal.
DEFAULT_TOLERANCE = 1e-12

# A relative tolerance below a few rounding errors of a unit-sized
# coordinate cannot be honoured: distances themselves carry that much noise.
_TOLERANCE_FLOOR = 16 * np.finfo(np.float64).eps

# Numbers per point row that the streaming passes budget for (the (n, 3)
# coordinates and a few temporaries): row_blocks then cuts 16k-row blocks,
# large enough to amortise numpy's call overhead, small enough to stay in
# cache.  The block size also decides which rows a matrix product sees
# together (BLAS rounds a one-row product differently), so it stays fixed
# for hulls that depend on nothing but the points.
_NUMBERS_PER_ROW = 8


def _nonnegative(value, name):
    """``value`` as a finite float >= 0, or InvalidInputError naming ``name``."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {describe(value)}") from None
    if not np.isfinite(number) or number < 0:
        raise InvalidInputError(f"{name} must be a finite number >= 0, got {describe(number)}")
    return number


def _relative_tolerance(tolerance):
    """The relative planarity tolerance to use: the default, or ``tolerance`` checked and floored."""
    if tolerance is None:
        return DEFAULT_TOLERANCE
    number = _nonnegative(tolerance, "tolerance")
    if number >= 1:
        raise InvalidInputError(
            f"tolerance is relative to the model's size and must be < 1, got {describe(number)}")
    return max(number, _TOLERANCE_FLOOR)


def _checked_points(points):
    """``points`` as a non-empty, finite (n, 3) float64 array."""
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
    # ``eps``.  Finer than ``eps`` (see ``_hull._escalating``).
    build_eps: float = None


def _local_frame(array, relative):
    """Local coordinates for every orientation test (robust far from origin).

    Centring on the bounding box removes the translation from every later
    subtraction, and scaling by a power of two is exact; the tolerance then
    becomes a plain number relative to a model of size ~1.
    """
    # Column by column: a reduction along the first axis of an (n, 3)
    # array runs an inner loop of three numbers and is ten times slower.
    low = np.array([array[:, i].min() for i in range(3)])
    high = np.array([array[:, i].max() for i in range(3)])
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


def _norm3(x, y, z):
    """``_arrays.vector_norm`` of the vectors with components x, y, z, bit for bit.

    Component arrays instead of (n, 3) rows: numpy's reductions along a row
    of three are several times slower than the same operations written out.
    """
    scale = np.maximum(np.maximum(np.abs(x), np.abs(y)), np.abs(z))
    safe = np.where(scale > 0, scale, 1.0)
    return scale * np.sqrt((x / safe) ** 2 + (y / safe) ** 2 + (z / safe) ** 2)


def _dot3(ax, ay, az, bx, by, bz):
    """Dot products by component, summed as numpy's einsum sums three products.

    ``np.einsum("ij,ij->i", a, b)`` adds the x and z terms first, then y;
    the same order here keeps results bit for bit equal to that form.
    """
    return (ax * bx + az * bz) + ay * by


def _plane_products(normals, block):
    """``normals @ block.T`` for (f, 3) normals and (b, 3) points, (f, b), without BLAS.

    np.einsum's own loops over the block's transposed copy: a product whose
    inner dimension is three gains little from BLAS, and BLAS's worker
    threads, left spinning after the call, slowed the numpy work that
    followed by half on a busy two-core machine.
    """
    return np.einsum("fc,cb->fb", normals, np.ascontiguousarray(block.T))


def _perpendicular(axis):
    """A unit vector perpendicular to unit ``axis``."""
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(axis)))] = 1.0
    return unit_vectors(cross3(axis, helper), "perpendicular")


def _blocked_argmax(X, func):
    """Index and value of the first maximum of ``func(block)`` over all rows."""
    best_value, best_index = -np.inf, -1
    for rows in row_blocks(X.shape[0], _NUMBERS_PER_ROW):
        values = func(X[rows])
        i = int(np.argmax(values))
        if values[i] > best_value:
            best_value, best_index = float(values[i]), rows.start + i
    return best_index, best_value


def _extreme_indices(X):
    """First index of the extreme point along each of 26 directions.

    The directions are the axes, the face diagonals and the body diagonals,
    with both signs; their projections are sums and differences of the
    coordinates (unnormalised, so exact on lattices), taken column by
    column into (13, block) rows: no matrix product, whose threads cost
    more than they save on three columns, and every arg-reduction runs
    along contiguous numbers.  Strict comparisons between blocks keep the
    first occurrence.
    """
    top = np.full(13, -np.inf)
    bottom = np.full(13, np.inf)
    top_index = np.zeros(13, dtype=np.int64)
    bottom_index = np.zeros(13, dtype=np.int64)
    rows_of = np.arange(13)
    for rows in row_blocks(X.shape[0], _NUMBERS_PER_ROW):
        x, y, z = X[rows, 0], X[rows, 1], X[rows, 2]
        projection = np.empty((13, x.size))
        projection[0], projection[1], projection[2] = x, y, z
        np.add(x, y, out=projection[3])
        np.subtract(x, y, out=projection[4])
        np.add(x, z, out=projection[5])
        np.subtract(x, z, out=projection[6])
        np.add(y, z, out=projection[7])
        np.subtract(y, z, out=projection[8])
        np.add(projection[3], z, out=projection[9])
        np.subtract(projection[3], z, out=projection[10])
        np.add(projection[4], z, out=projection[11])
        np.subtract(projection[4], z, out=projection[12])
        high = projection.argmax(axis=1)
        low = projection.argmin(axis=1)
        high_value = projection[rows_of, high]
        low_value = projection[rows_of, low]
        better = high_value > top
        top[better] = high_value[better]
        top_index[better] = high[better] + rows.start
        better = low_value < bottom
        bottom[better] = low_value[better]
        bottom_index[better] = low[better] + rows.start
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


def _triangle_planes(xs, ys, zs, corners):
    """Unit normals and offsets ``(nx, ny, nz, w)`` of triangles, ``n . x + w = 0``.

    ``corners`` is (3, k): the k triangles' corner indices into the
    coordinate columns ``xs``, ``ys``, ``zs``, counter-clockwise seen from
    outside.  The cross product is that of the two edges at the corner
    opposite the longest edge: its rounding, relative to the area, is the
    smallest of the three choices (a sliver's normal would otherwise tilt
    by rounding * long / short edge).  Written per component: these run
    on every new face of every pass, mostly a few dozen at a time.
    """
    ax, bx, cx = xs[corners]
    ay, by, cy = ys[corners]
    az, bz, cz = zs[corners]
    abx, aby, abz = bx - ax, by - ay, bz - az
    bcx, bcy, bcz = cx - bx, cy - by, cz - bz
    cax, cay, caz = ax - cx, ay - cy, az - cz
    lab = abx * abx + aby * aby + abz * abz
    lbc = bcx * bcx + bcy * bcy + bcz * bcz
    lca = cax * cax + cay * cay + caz * caz
    at_c = (lab >= lbc) & (lab >= lca)            # ab longest: corner c
    at_a = ~at_c & (lbc >= lca)                   # bc longest: corner a
    # The edges leaving (u) and reaching (p) the chosen corner, in the
    # face's cyclic order; n = u x (-p), written without the negation.
    pick = np.where
    ux = pick(at_c, cax, pick(at_a, abx, bcx))
    uy = pick(at_c, cay, pick(at_a, aby, bcy))
    uz = pick(at_c, caz, pick(at_a, abz, bcz))
    px = pick(at_c, bcx, pick(at_a, cax, abx))
    py = pick(at_c, bcy, pick(at_a, cay, aby))
    pz = pick(at_c, bcz, pick(at_a, caz, abz))
    nx = uz * py - uy * pz
    ny = ux * pz - uz * px
    nz = uy * px - ux * py
    # The length as _arrays.vector_norm takes it (scaled by the largest
    # component), by component.
    scale = np.maximum(np.maximum(np.abs(nx), np.abs(ny)), np.abs(nz))
    safe = pick(scale > 0, scale, 1.0)
    length = scale * np.sqrt((nx / safe) ** 2 + (ny / safe) ** 2 + (nz / safe) ** 2)
    # A face without area gets no plane: it sees nothing and is never
    # visible (the quickhull then widens the region around it).
    length = pick(length > 0, length, np.inf)
    nx /= length
    ny /= length
    nz /= length
    return nx, ny, nz, -(nx * (ax + bx + cx) + ny * (ay + by + cy) + nz * (az + bz + cz)) / 3.0


def _segment_ends(X, a, b):
    """The two extreme points (sorted indices) of points spread along the line ab."""
    axis = X[b] - X[a]
    projection = X @ axis
    return sorted({int(np.argmin(projection)), int(np.argmax(projection))})


def _plane_frame(X, simplex):
    """Origin and orthonormal in-plane axes (u, v) with u x v the normal."""
    a, b, c = simplex
    u = unit_vectors(X[b] - X[a], "plane axis")
    v = cross3(_plane_normal(X, a, b, c), u)
    return X[a], u, v
