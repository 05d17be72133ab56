"""Interpolating curves: splines, Kochanek-Bartels (TCB), quaternion splines,
arc length, easing and paths (Appendix B.5, B.8.1).

Interpolating and approximating curves of Appendix B.5
------------------------------------------------------
``b_spline``, ``B_SPLINE_MATRIX``, ``bezier``, ``BEZIER_MATRIX``,
``bezier_matrix``, ``bezier_points``, ``bezier_through_points``,
``BezierSpline``, ``BLENDED_PARABOLA_MATRIX``, ``blended_parabolas``,
``catmull_rom``, ``CATMULL_ROM_MATRIX``, ``de_casteljau``, ``END_CONDITIONS``,
``evaluate_matrix_form``, ``fcurve_handles``, ``four_point_matrix``,
``FOUR_POINT_THIRDS_MATRIX``, ``HERMITE_MATRIX``, ``hermite_spline``,
``LINEAR_MATRIX``, ``nonuniform_catmull_rom``, ``power_basis``, ``to_bezier``

Kochanek-Bartels (tension, continuity, bias) keys of B.5.11, with ease
----------------------------------------------------------------------
``CubicFit``, ``eased_kochanek_bartels``, ``EasedSpline``, ``fit_cubics``,
``kochanek_bartels``, ``RULES``, ``segment_ease``, ``tcb_keys``,
``tcb_tangents``, ``TCBKeys``

Kochanek-Bartels (tension, continuity, bias) splines of rotation keys
---------------------------------------------------------------------
``QuaternionTCB``, ``exp``, ``log``

Rotation splines written as per-channel F-curve keys, in every rotation mode
---------------------------------------------------------------------------
``channel_rotations``, ``fit_rotation_keys``, ``ROTATION_MODES``,
``rotation_channels``, ``RotationKeys``

Arc length by Gauss-Legendre quadrature (B.8.1) and retiming by distance
------------------------------------------------------------------------
``ArcLengthTable``, ``gauss_legendre``, ``integrate``, ``retime``,
``segment_length``

Ease-in / ease-out retimings (Parent Ch. 3)
-------------------------------------------
``parabolic_ease``, ``sine_ease``

Motion along spline paths: travel at a chosen speed, orientations along the tangent
-----------------------------------------------------------------------------------
``arc_length_table``, ``follow_rotations``, ``PATH_KINDS``, ``path_spline``,
``travel``
"""

# Each private module lists its public names in its __all__; the package re-exports them.
from . import _splines, _tcb, _quaternion_splines, _rotation_keys, _arclength, _easing, _paths
from ._splines import *  # noqa: F403
from ._tcb import *  # noqa: F403
from ._quaternion_splines import *  # noqa: F403
from ._rotation_keys import *  # noqa: F403
from ._arclength import *  # noqa: F403
from ._easing import *  # noqa: F403
from ._paths import *  # noqa: F403

__all__ = [
    *_splines.__all__,
    *_tcb.__all__,
    *_quaternion_splines.__all__,
    *_rotation_keys.__all__,
    *_arclength.__all__,
    *_easing.__all__,
    *_paths.__all__,
]
