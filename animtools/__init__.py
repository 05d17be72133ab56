"""animtools core: the algorithms of Parent's Appendix B in numpy.

This package never imports bpy, bmesh or mathutils, so it runs in any Python
with numpy (inside Blender it is ``bl_ext.<repo>.animtools.animtools``).
Arrays are float64 and every function broadcasts over leading dimensions.
"""

from . import (arclength, bounds, calibration, dh_axes, dynamics, easing, errors, geometry, hull, integrators,
               inverse_kinematics, kinematics, linalg, linear_program, noise, noise_animation, optimize, paths, pc2,
               physics, polytopes, quaternion_splines, quaternions, random_numbers, rigging, splines,
               stochastic_search, tcb, transforms, video)
from .errors import (
    AnimToolsError,
    DegenerateGeometryError,
    InvalidInputError,
    SingularMatrixError,
    UnstableIntegrationError,
)

__all__ = [
    "AnimToolsError",
    "DegenerateGeometryError",
    "InvalidInputError",
    "SingularMatrixError",
    "UnstableIntegrationError",
    "arclength",
    "bounds",
    "calibration",
    "dh_axes",
    "dynamics",
    "easing",
    "errors",
    "geometry",
    "hull",
    "integrators",
    "inverse_kinematics",
    "kinematics",
    "linalg",
    "linear_program",
    "noise",
    "noise_animation",
    "optimize",
    "paths",
    "pc2",
    "physics",
    "polytopes",
    "quaternion_splines",
    "quaternions",
    "random_numbers",
    "rigging",
    "splines",
    "stochastic_search",
    "tcb",
    "transforms",
    "video",
]

__version__ = "0.1.0"
