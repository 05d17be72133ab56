# SPDX-License-Identifier: GPL-3.0-or-later
"""What AnimTools stores on data-blocks, declared once: custom properties named ``animtools_<name>``.

Every result an operator leaves for the user, a script or a later operator
is a custom property with the prefix ``animtools_`` (so it reads as ours in
the Custom Properties panel and never collides with a user's own), and its
name is listed here under the operator that writes it.  Operators write
through :func:`store` and panels read through :func:`read`; a name missing
from its group is a programming error, caught by the tests.

=====================  ==========  ============================================
Group                  On          Names
=====================  ==========  ============================================
``BOUNDING_VOLUME``    the volume  source, volume, area, vertices, faces, radius,
                                   center, half_extents, planes, minimum, maximum
``CLOSEST_POINTS``     segment     distance, parameter_first, parameter_second,
                                   parallel
``MASS_PROPERTIES``    the mesh    volume, mass, density, center_of_mass,
                                   inertia, principal_moments
``CALIBRATION``        the camera  reprojection_rms, reprojection_max,
                                   focal_std, inliers, points,
                                   calibration_warning
``DYNAMICS``           the scene   energy_drift, energy_drift_joules,
                                   dynamics_step, dynamics_method
=====================  ==========  ============================================

``animtools_mass`` is also read: the dynamics bake takes an object's mass
from it (written by Mass Properties, or typed in by the user).
"""

PREFIX = "animtools_"

BOUNDING_VOLUME = ("source", "volume", "area", "vertices", "faces", "radius", "center", "half_extents",
                   "planes", "minimum", "maximum")
CLOSEST_POINTS = ("distance", "parameter_first", "parameter_second", "parallel")
MASS_PROPERTIES = ("volume", "mass", "density", "center_of_mass", "inertia", "principal_moments")
CALIBRATION = ("reprojection_rms", "reprojection_max", "focal_std", "inliers", "points", "calibration_warning")
DYNAMICS = ("energy_drift", "energy_drift_joules", "dynamics_step", "dynamics_method")

#: Every group, for the tests that check each stored name is declared.
GROUPS = {"BOUNDING_VOLUME": BOUNDING_VOLUME, "CLOSEST_POINTS": CLOSEST_POINTS, "MASS_PROPERTIES": MASS_PROPERTIES,
          "CALIBRATION": CALIBRATION, "DYNAMICS": DYNAMICS}

#: The mass the dynamics bake reads (kg).
MASS = "mass"


def key(name):
    """The custom-property key of result ``name``."""
    return PREFIX + name


def store(id_block, group, values):
    """Write ``values`` (name -> value) on ``id_block``; every name must belong to ``group``."""
    undeclared = [name for name in values if name not in group]
    if undeclared:
        raise KeyError(f"results not declared in operators/_results.py: {', '.join(undeclared)}")
    for name, value in values.items():
        id_block[key(name)] = value


def read(id_block, name, default=None):
    """The stored result ``name`` of ``id_block``, or ``default``."""
    return id_block.get(key(name), default)


def stored(id_block, group):
    """The results of ``group`` that ``id_block`` holds, as a dict name -> value."""
    return {name: id_block[key(name)] for name in group if key(name) in id_block}
