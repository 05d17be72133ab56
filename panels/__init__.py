# SPDX-License-Identifier: GPL-3.0-or-later
"""User interface: sidebar tabs and add-on preferences. No logic lives here."""

import bpy

register, unregister = bpy.utils.register_submodule_factory(
    __name__, ("preferences", "sidebar", "maths", "curves", "bounds", "kinematics", "noise", "dynamics", "camera"))
