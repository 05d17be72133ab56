"""Bounding volumes: boxes, slabs and k-DOPs, spheres, convex hulls and
polytopes (Appendix B.2.10).

Bounding shapes of Parent's Appendix B.2.10: boxes, slabs and spheres
---------------------------------------------------------------------
``KDOP_DIRECTIONS``, ``Box``, ``Slabs``, ``Sphere``, ``aabb``, ``kdop``,
``minimal_sphere``, ``oriented_box``, ``pca_box``, ``ritter_sphere``, ``slabs``

Convex polytopes built from planes: the solid bounded by slabs (B.2.10, Eq
--------------------------------------------------------------------------
``circumscribing_scale``, ``halfspace_polytope``, ``slab_polytope``

Convex hulls of point sets (Parent, Appendix B.2.10 "Convex hull")
------------------------------------------------------------------
``DEFAULT_TOLERANCE``, ``GIFT_WRAP_WORK_LIMIT``, ``ConvexHull``,
``convex_hull``, ``gift_wrap_hull``, ``merge_coplanar``
"""

from ._bounds import (
    KDOP_DIRECTIONS,
    Box,
    Slabs,
    Sphere,
    aabb,
    kdop,
    minimal_sphere,
    oriented_box,
    pca_box,
    ritter_sphere,
    slabs,
)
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
