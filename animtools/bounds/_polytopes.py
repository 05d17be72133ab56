"""Convex polytopes built from planes: the solid bounded by slabs (B.2.10, Eq. B.32)."""

from itertools import combinations

import numpy as np

from .._arrays import as_float_array
from ..errors import DegenerateGeometryError
from ._hull import convex_hull
from ..maths import inverse

__all__ = [
    "circumscribing_scale",
    "halfspace_polytope",
    "slab_polytope",
]


def halfspace_polytope(normals, offsets, tolerance=1e-9):
    """Vertices and polygon faces of the solid ``normals @ x <= offsets``.

    Every vertex lies on three planes: all triples are intersected at once
    (a batched LU solve, B.1.1; parallel triples have no vertex), the points
    that satisfy every inequality are kept, and their convex hull gives the
    faces.  ``tolerance`` is relative to the solid's size.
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


def slab_polytope(slabs):
    """The k-DOP of a :class:`~animtools.bounds.Slabs`: every slab's two planes (Eq. B.32)."""
    normals = np.concatenate([slabs.normals, -slabs.normals])
    offsets = np.concatenate([slabs.maximum, -slabs.minimum])
    return halfspace_polytope(normals, offsets)


def circumscribing_scale(vertices):
    """How much to scale a convex polyhedron around the origin so it encloses the unit sphere.

    A face is nearest the centre along its normal, so the factor is one
    over the smallest plane offset of the polyhedron's faces.
    """
    offsets = convex_hull(vertices).offsets
    if np.min(offsets) <= 0:
        raise DegenerateGeometryError("the polyhedron does not surround the origin")
    return 1.0 / float(np.min(offsets))
