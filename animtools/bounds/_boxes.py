"""Boxes of Parent's Appendix B.2.10: the box type, the AABB and the PCA box.

Every constructor guarantees that ``box.contains`` (with the default
tolerance 0) is true for every input point: extents are taken from the
very same floating-point expressions ``contains`` evaluates.
"""

import itertools
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import cross3
from ._shared import _binary_exponent, _midpoint, _points, _project, _query_points


def _box_coordinates(points, center, axes):
    """Coordinates of ``points`` in the box frame (same bits as ``Box.contains``)."""
    return _project(points - center, axes)


def _right_handed(axes):
    """Rows of ``axes`` as a right-handed orthonormal frame (third = first x second)."""
    first = axes[0] / np.linalg.norm(axes[0])
    second = axes[1] - (axes[1] @ first) * first
    second = second / np.linalg.norm(second)
    return np.array([first, second, cross3(first, second)])


_CORNER_SIGNS = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))


class Box(NamedTuple):
    """A box ``center + sum_i t_i h_i axes[i]``, ``|t_i| <= 1`` (B.2.10, "Bounding boxes").

    Returned by :func:`aabb`, :func:`pca_box` and :func:`oriented_box`.

    Attributes
    ----------
    center : (3,) ndarray
        The box centre.
    axes : (3, 3) ndarray
        Rows are the unit box axes (the rows of a right-handed rotation
        matrix); identity for an axis-aligned box.
    half_extents : (3,) ndarray
        Half side lengths along the axes (0 where the set is flat).

    Examples
    --------
    >>> from animtools import bounds
    >>> box = bounds.Box(np.zeros(3), np.eye(3), np.array([1.0, 2.0, 3.0]))
    >>> box.volume, box.area
    (48.0, 88.0)
    >>> box.contains([[0.5, -1.5, 2.9], [1.5, 0.0, 0.0]]).tolist()
    [True, False]
    >>> box.corners()[0].tolist()
    [-1.0, -2.0, -3.0]
    """

    center: np.ndarray
    axes: np.ndarray
    half_extents: np.ndarray

    @property
    def volume(self) -> float:
        """Volume ``8 h0 h1 h2`` (inf, without a warning, if it overflows)."""
        h0, h1, h2 = (float(h) for h in self.half_extents)
        return 8.0 * h0 * h1 * h2

    @property
    def area(self) -> float:
        """Surface area ``8 (h0 h1 + h1 h2 + h2 h0)``: tells flat boxes apart."""
        h0, h1, h2 = (float(h) for h in self.half_extents)
        return 8.0 * (h0 * h1 + h1 * h2 + h2 * h0)

    def corners(self) -> np.ndarray:
        """The eight corners of the box.

        Returns
        -------
        (8, 3) ndarray
            In the order of ``itertools.product((-1, 1), repeat=3)`` over
            the signs of the three half extents.
        """
        return self.center + (_CORNER_SIGNS * self.half_extents) @ self.axes

    def contains(self, points: npt.ArrayLike, tolerance: float = 0.0) -> np.ndarray:
        """Whether each point lies in the box grown by ``tolerance``.

        Parameters
        ----------
        points : (..., 3) array_like
            Points to test; NaN or inf raise InvalidInputError.
        tolerance : float, optional
            Distance added to every half extent (default 0: every point the
            box was built from is inside).

        Returns
        -------
        (...) ndarray of bool
            True where the point is inside.
        """
        points = _query_points(points)
        local = _box_coordinates(points, self.center, self.axes)
        return np.all(np.abs(local) <= self.half_extents + tolerance, axis=-1)

    def matrix(self) -> np.ndarray:
        """The transform taking the cube [-1, 1]^3 onto the box.

        Returns
        -------
        (4, 4) ndarray
            For column vectors: rotation times scale, then the centre.
        """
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


def aabb(points: npt.ArrayLike) -> Box:
    """Axis-aligned bounding box: the min and max of each coordinate (B.2.10, "Bounding boxes").

    Parameters
    ----------
    points : (n, 3) or (3,) array_like
        The point set, n >= 1.

    Returns
    -------
    Box
        Identity ``axes``; every point passes ``contains``.

    Raises
    ------
    InvalidInputError
        If ``points`` is empty, not (..., 3) numbers, or contains NaN or inf.

    Examples
    --------
    >>> from animtools import bounds
    >>> box = bounds.aabb([[0, 0, 0], [1, 2, 3]])
    >>> box.center.tolist(), box.half_extents.tolist()
    ([0.5, 1.0, 1.5], [0.5, 1.0, 1.5])
    """
    points = _points(points)
    low, high = points.min(axis=0), points.max(axis=0)
    center = 0.5 * low + 0.5 * high
    # With identity axes the box coordinates are exactly p - center, so this
    # is (max - min)/2 rounded the way contains will round it.
    half = np.maximum(high - center, center - low)
    return Box(center=center, axes=np.eye(3), half_extents=half)


def pca_box(points: npt.ArrayLike) -> Box:
    """Box along the eigenvectors of the point covariance ("PCA box").

    Cheap and often good, but not minimal: for an isotropic covariance (a
    cube's corners) the eigenvectors are arbitrary, and a cluster of points
    inside the shape can tilt them far from the best box
    (:func:`oriented_box` searches for it).

    Parameters
    ----------
    points : (n, 3) or (3,) array_like
        The point set, n >= 1.

    Returns
    -------
    Box
        Axes by decreasing variance, right-handed; every point passes
        ``contains``.

    Raises
    ------
    InvalidInputError
        If ``points`` is empty, not (..., 3) numbers, or contains NaN or inf.

    Examples
    --------
    >>> from animtools import bounds
    >>> rng = np.random.default_rng(0)
    >>> cloud = rng.normal(size=(500, 3)) * [4.0, 1.0, 0.2]
    >>> box = bounds.pca_box(cloud)
    >>> np.round(np.abs(box.axes[0]), 1).tolist()
    [1.0, 0.0, 0.0]
    >>> bool(np.all(box.contains(cloud)))
    True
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
