"""Bounding volumes: boxes, slabs and k-DOPs, spheres, convex hulls and
polytopes (Appendix B.2.10).

Points are ``(n, 3)`` float64 (a single ``(3,)`` point is accepted by the
bounding shapes); an empty set or NaN/inf raises
:class:`~animtools.errors.InvalidInputError`.  Every bounding shape contains
every input point (``contains`` with tolerance 0).

Boxes: the axis-aligned box and the PCA box (B.2.10, "Bounding boxes")
----------------------------------------------------------------------
``Box``, ``aabb``, ``pca_box``

The oriented box: a search of orientations for the minimum volume
-----------------------------------------------------------------
``oriented_box``

Bounding slabs (Eq. B.32) and the standard k-DOPs
-------------------------------------------------
``KDOP_DIRECTIONS``, ``Slabs``, ``kdop``, ``slabs``

Bounding spheres: Ritter's (Fig. B.23) and the exact minimal one
----------------------------------------------------------------
``Sphere``, ``minimal_sphere``, ``ritter_sphere``

Convex polytopes built from planes: the solid bounded by slabs (Eq. B.32)
-------------------------------------------------------------------------
``circumscribing_scale``, ``halfspace_polytope``, ``slab_polytope``

Convex hulls of point sets (B.2.10 "Convex hull"): quickhull and gift wrapping
------------------------------------------------------------------------------
``DEFAULT_TOLERANCE``, ``GIFT_WRAP_WORK_LIMIT``, ``ConvexHull``,
``convex_hull``, ``gift_wrap_hull``, ``merge_coplanar``
"""

from ._boxes import Box, aabb, pca_box
from ._oriented_box import oriented_box
from ._slabs import KDOP_DIRECTIONS, Slabs, kdop, slabs
from ._spheres import Sphere, minimal_sphere, ritter_sphere
from ._polytopes import (
    circumscribing_scale,
    halfspace_polytope,
    slab_polytope,
)
from ._hull import (
    DEFAULT_TOLERANCE,
    GIFT_WRAP_WORK_LIMIT,
    ConvexHull,
    convex_hull,
    gift_wrap_hull,
    merge_coplanar,
)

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
    "circumscribing_scale",
    "halfspace_polytope",
    "slab_polytope",
    "DEFAULT_TOLERANCE",
    "GIFT_WRAP_WORK_LIMIT",
    "ConvexHull",
    "convex_hull",
    "gift_wrap_hull",
    "merge_coplanar",
]
