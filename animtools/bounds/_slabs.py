"""Bounding slabs (Parent B.2.10, Eq. B.32) and the standard k-DOPs."""

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe, unit_vectors
from ..errors import InvalidInputError
from ._shared import _points, _project, _query_points


def _normalized(rows):
    """``rows`` scaled to unit length."""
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
    """Bounding slabs ``minimum[i] <= P . normals[i] <= maximum[i]`` (Eq. B.32).

    Returned by :func:`slabs` and :func:`kdop`; :func:`slab_polytope`
    gives the solid they bound.

    Attributes
    ----------
    normals : (k, 3) ndarray
        Unit slab normals, one per row.
    minimum : (k,) ndarray
        Plane constant ``d = P . N`` of each slab's lower plane.
    maximum : (k,) ndarray
        Plane constant of each slab's upper plane.

    Examples
    --------
    >>> from animtools import bounds
    >>> slab = bounds.Slabs(np.array([[0.0, 0.0, 1.0]]), np.array([-1.0]), np.array([2.0]))
    >>> slab.contains([[5.0, 5.0, 0.0], [0.0, 0.0, 3.0]]).tolist()
    [True, False]
    """

    normals: np.ndarray
    minimum: np.ndarray
    maximum: np.ndarray

    def contains(self, points: npt.ArrayLike, tolerance: float = 0.0) -> np.ndarray:
        """Whether each point lies between every pair of planes (Fig. B.21).

        Parameters
        ----------
        points : (..., 3) array_like
            Points to test; NaN or inf raise InvalidInputError.
        tolerance : float, optional
            Distance each plane is moved outwards (default 0).

        Returns
        -------
        (...) ndarray of bool
            True where the point is inside every slab.
        """
        points = _query_points(points)
        d = _project(points, self.normals)
        return np.all((d >= self.minimum - tolerance) & (d <= self.maximum + tolerance), axis=-1)


def slabs(points: npt.ArrayLike, normals: npt.ArrayLike) -> Slabs:
    """Bounding slabs of a point set for given normals (Eq. B.32).

    Each slab is the pair of planes ``P . N = d`` with ``d`` the smallest
    and largest over the points; normals are normalised first, so ``d`` is
    a distance.

    Parameters
    ----------
    points : (n, 3) or (3,) array_like
        The point set, n >= 1.
    normals : (k, 3) or (3,) array_like
        Slab normals, any length but zero.

    Returns
    -------
    Slabs
        The unit normals and the two plane constants of each slab.

    Raises
    ------
    InvalidInputError
        If ``points`` or ``normals`` is empty, not (..., 3) numbers, or not
        finite.
    DegenerateGeometryError
        If a normal is zero.

    Examples
    --------
    >>> from animtools import bounds
    >>> slab = bounds.slabs([[0, 0, 0], [1, 1, 0], [2, 0, 1]], [1, 1, 0])
    >>> np.round(slab.normals, 6).tolist()
    [[0.707107, 0.707107, 0.0]]
    >>> round(float(slab.minimum[0]), 6), round(float(slab.maximum[0]), 6)
    (0.0, 1.414214)
    """
    points = _points(points)
    normals = as_float_array(normals, "normals", trailing=(3,)).reshape(-1, 3)
    if normals.shape[0] == 0:
        raise InvalidInputError("normals must contain at least one normal, got none")
    normals = unit_vectors(normals, "slab normal")
    d = _project(points, normals)
    return Slabs(normals=normals, minimum=d.min(axis=0), maximum=d.max(axis=0))


def kdop(points: npt.ArrayLike, k: int) -> Slabs:
    """Discrete-orientation polytope: slabs along ``KDOP_DIRECTIONS[k]`` (Eq. B.32).

    Parameters
    ----------
    points : (n, 3) or (3,) array_like
        The point set, n >= 1.
    k : int
        Number of planes: 6 (the AABB), 14, 18 or 26 (see
        :data:`KDOP_DIRECTIONS`).

    Returns
    -------
    Slabs
        ``k / 2`` slabs.

    Raises
    ------
    InvalidInputError
        If ``k`` is not 6, 14, 18 or 26, or ``points`` is invalid.

    Examples
    --------
    >>> from animtools import bounds
    >>> dop = bounds.kdop([[0, 0, 0], [1, 1, 1]], 14)
    >>> dop.normals.shape
    (7, 3)
    >>> dop.maximum[:3].tolist()
    [1.0, 1.0, 1.0]
    """
    if k not in KDOP_DIRECTIONS:
        raise InvalidInputError(f"k must be one of {sorted(KDOP_DIRECTIONS)}, got {describe(k)}")
    return slabs(points, KDOP_DIRECTIONS[k])
