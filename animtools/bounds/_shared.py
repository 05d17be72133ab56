"""Helpers shared by the bounding shapes: point input, exact scaling, projections."""

import numpy as np

from .._arrays import as_float_array
from ..errors import InvalidInputError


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
