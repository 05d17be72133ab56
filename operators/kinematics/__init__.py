# SPDX-License-Identifier: GPL-3.0-or-later
"""Denavit-Hartenberg chains as armatures: tables, rigs, posing and IK."""

import bpy

register, unregister = bpy.utils.register_submodule_factory(__name__, ('dh_data', 'dh_table', 'dh_build', 'dh_files', 'dh_pose', 'dh_axes'))
