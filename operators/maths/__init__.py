# SPDX-License-Identifier: GPL-3.0-or-later
"""Vectors and rotations: closest points between lines, slerp bakes."""

import bpy

register, unregister = bpy.utils.register_submodule_factory(__name__, ('closest_points', 'slerp'))
