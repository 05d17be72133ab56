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
    for rows in row_blocks(X.shape[0], _NUMBERS_PER_ROW):
        values = func(X[rows])
        i = int(np.argmax(values))
        if values[i] > best_value:
            best_value, best_index = float(values[i]), rows.start + i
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
    for rows in row_blocks(X.shape[0], _NUMBERS_PER_ROW):
        projection = X[rows] @ _DIRECTIONS.T
        high = np.argmax(projection, axis=0)
        low = np.argmin(projection, axis=0)
        high_value = projection[high, columns]
        low_value = projection[low, columns]
        better = high_value > top            # strict: keeps the first occurrence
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
