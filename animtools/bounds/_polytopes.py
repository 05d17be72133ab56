"""Convex polytopes built from planes: the solid bounded by slabs (B.2.10, Eq. B.32)."""

from itertools import combinations

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array
from ..errors import DegenerateGeometryError
from ..maths import inverse
from ._hull import convex_hull
from ._slabs import Slabs

__all__ = [
    "circumscribing_scale",
    "halfspace_polytope",
    "slab_polytope",
]


def halfspace_polytope(normals: npt.ArrayLike, offsets: npt.ArrayLike,
                       tolerance: float = 1e-9) -> tuple[np.ndarray, list[np.ndarray]]:
    """Vertices and polygon faces of the solid ``normals @ x <= offsets``.

    Every vertex lies on three planes: all triples are intersected at once
    (a batched LU solve, B.1.1; parallel triples have no vertex), the points
    that satisfy every inequality are kept, and their convex hull
    (:func:`convex_hull`) gives the faces.

    Parameters
    ----------
    normals : (k, 3) array_like
        Outward plane normals, k >= 4 (any length: each row with its offset
        is one inequality).
    offsets : (k,) array_like
        Right-hand sides of the inequalities.
    tolerance : float, optional
        How far, relative to the solid's size, a corner may violate an
        inequality and still count (default 1e-9).

    Returns
    -------
    vertices : (v, 3) ndarray
        The corners of the solid.
    faces : list of (m,) ndarray of int
        Convex polygons, indices into ``vertices``, counter-clockwise seen
        from outside.

    Raises
    ------
    InvalidInputError
        If ``normals`` or ``offsets`` has the wrong shape or is not finite.
    DegenerateGeometryError
        If the planes bound no solid (fewer than 4 corners).

    Examples
    --------
    >>> from animtools import bounds
    >>> normals = np.vstack([np.eye(3), -np.eye(3)])
    >>> vertices, faces = bounds.halfspace_polytope(normals, [1, 1, 1, 0, 0, 0])
    >>> len(vertices), sorted(len(face) for face in faces)
    (8, [4, 4, 4, 4, 4, 4])
    """
    normals = as_float_array(normals, "normals", trailing=(3,))
    offsets = as_float_array(offsets, "offsets", trailing=(None,))
    triples = np.array(list(combinations(range(len(normals)), 3)))
    systems = normals[triples]
    solution = inverse(systems, on_singular="nan") @ offsets[triples][..., None]
    points = solution[..., 0]
    points = points[np.all(np.isfinite(points), axis=1)]
    scale = max(1.0, float(np.max(np.abs(offsets))))
    inside = np.all(points @ normals.T <= offsets + tolerance * scale, axis=1)
    points = points[inside]
    if len(points) < 4:
        raise DegenerateGeometryError("the planes bound no solid (fewer than 4 corners)")
    solid = convex_hull(points)
    return solid.vertices, solid.faces


def slab_polytope(slabs: Slabs) -> tuple[np.ndarray, list[np.ndarray]]:
    """The k-DOP solid of a :class:`Slabs`: every slab's two planes (Eq. B.32).

    Parameters
    ----------
    slabs : Slabs
        From :func:`slabs` or :func:`kdop`.

    Returns
    -------
    vertices : (v, 3) ndarray
        The corners of the solid.
    faces : list of (m,) ndarray of int
        Convex polygons, indices into ``vertices``, counter-clockwise seen
        from outside.

    Raises
    ------
    DegenerateGeometryError
        If the slabs bound no solid (e.g. fewer than three directions, or
        a flat point set).

    Examples
    --------
    >>> from animtools import bounds
    >>> octahedron = np.vstack([np.eye(3), -np.eye(3)])
    >>> vertices, faces = bounds.slab_polytope(bounds.kdop(octahedron, 6))
    >>> len(vertices), len(faces)
    (8, 6)
    >>> vertices, faces = bounds.slab_polytope(bounds.kdop(octahedron, 14))
    >>> len(vertices), len(faces)
    (6, 8)
    """
    normals = np.concatenate([slabs.normals, -slabs.normals])
    offsets = np.concatenate([slabs.maximum, -slabs.minimum])
    return halfspace_polytope(normals, offsets)


def circumscribing_scale(vertices: npt.ArrayLike) -> float:
    """How much to scale a convex polyhedron around the origin so it encloses the unit sphere.

    A face is nearest the centre along its normal, so the factor is one
    over the smallest plane offset of the polyhedron's faces.

    Parameters
    ----------
    vertices : (n, 3) array_like
        Points whose convex hull is the polyhedron; it must surround the
        origin.

    Returns
    -------
    float
        The factor: the scaled polyhedron's faces touch the unit sphere
        from outside.

    Raises
    ------
    DegenerateGeometryError
        If the polyhedron does not surround the origin.

    Examples
    --------
    >>> import itertools
    >>> from animtools import bounds
    >>> cube = list(itertools.product((-0.5, 0.5), repeat=3))
    >>> bounds.circumscribing_scale(cube)
    2.0
    """
    offsets = convex_hull(vertices).offsets
    if np.min(offsets) <= 0:
        raise DegenerateGeometryError("the polyhedron does not surround the origin")
    return 1.0 / float(np.min(offsets))
