# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender operators: read scene data in bulk, call the core, write back in bulk."""

import bpy

register, unregister = bpy.utils.register_submodule_factory(
    __name__, ("tcb_data", "closest_points", "bake_slerp", "tcb_interpolate", "tcb_handlers", "spline_path", "bounds",
                 "dh_data", "dh_table", "dh_build", "dh_io", "dh_pose", "dh_axes",
                 "video", "calibration", "mass_properties", "dynamics",
                 "noise_data", "noise_bake", "noise_preview", "noise_transform"))
