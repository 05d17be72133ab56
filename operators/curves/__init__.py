# SPDX-License-Identifier: GPL-3.0-or-later
"""Curves: Kochanek-Bartels F-curves and paths through points."""

import bpy

register, unregister = bpy.utils.register_submodule_factory(__name__, ('tcb_data', 'tcb_interpolate', 'tcb_handlers', 'spline_path'))
