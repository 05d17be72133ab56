# SPDX-License-Identifier: GPL-3.0-or-later
"""Physics: mass properties and point-mass bakes."""

import bpy

register, unregister = bpy.utils.register_submodule_factory(__name__, ('mass_properties', 'point_masses'))
