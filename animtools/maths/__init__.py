"""Vectors and matrices, geometry, transforms and quaternions (Appendix B.1-B.3).

Quaternions live in their own namespace, ``maths.quaternions``, because their
function names (``inverse``, ``normalize``, ``angle_between``) are those of
matrices and vectors here:

>>> from animtools import maths
>>> maths.inverse([[2, 0], [0, 4]]).tolist()
[[0.5, 0.0], [0.0, 0.25]]
>>> maths.quaternions.inverse([1, 1, 1, 1]).tolist()
[0.25, -0.25, -0.25, -0.25]

Linear algebra of Appendix B.1: LU decomposition, substitution, inverse, determinant, and least squares by SVD
--------------------------------------------------------------------------------------------------------------
``DEFAULT_RTOL``, ``determinant``, ``inverse``, ``LeastSquaresSolution``,
``lstsq_svd``, ``lu_factor``, ``lu_solve``, ``LUFactorization``,
``nearest_rotation``, ``solve``

Homogeneous transformations of Parent's Appendix B.3.1-B.3.3
------------------------------------------------------------
``axis_angle_matrix``, ``homogeneous``, ``rotation_matrix_4x4``,
``scale_matrix``, ``skew_matrix``, ``transform_normals``, ``transform_points``,
``transform_vectors``, ``translation_matrix``, ``in_parent_space``

Geometric computations of Parent's Appendix B.2 (sections B.2.1-B.2.9)
----------------------------------------------------------------------
``ClosestPoints``, ``angle_between``, ``barycentric``,
``closest_points_between_lines``, ``coordinates_in_frame``,
``distance_point_to_line``, ``interior_angle``, ``length``, ``normalize``,
``polygon_area``, ``polygon_barycentric``, ``project_onto``, ``triangle_area``

Quaternions of Parent's Appendix B.3.4 as float64 arrays
--------------------------------------------------------
Arrays of shape ``(..., 4)`` in the order ``(w, x, y, z)``, scalar first (the
book's ``[s, x, y, z]`` and Blender's), in the namespace ``maths.quaternions``:
IDENTITY, angle_between, canonical, conjugate, dot, double, from_axis_angle,
from_matrix, hemisphere_of, inverse, multiply, norm, normalize, rotate_vectors,
same_rotation, slerp, to_axis_angle, to_matrix, turn
"""

# Each private module lists its public names in its __all__; the package re-exports them.
from . import _linalg, _transforms, _geometry, quaternions
from ._linalg import *  # noqa: F403
from ._transforms import *  # noqa: F403
from ._geometry import *  # noqa: F403

__all__ = [*_linalg.__all__, *_transforms.__all__, *_geometry.__all__, "quaternions"]
