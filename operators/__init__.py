# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender operators by feature, mirroring the core's packages.

Each operator reads scene data in bulk, calls the core and writes back in
bulk; the shared pieces are the private modules here (``_common``, ``_mesh``,
``_keyframes``, ``_files``, ``_names``, ``_results``) and ``compat``, the one
module that knows Blender versions apart.
"""

import bpy

register, unregister = bpy.utils.register_submodule_factory(
    __name__, ("curves", "maths", "bounds", "kinematics", "camera", "dynamics", "noise"))
