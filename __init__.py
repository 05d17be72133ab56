# SPDX-License-Identifier: GPL-3.0-or-later
"""AnimTools: Parent's Appendix B algorithms as a Blender extension.

Blender imports this folder as ``bl_ext.<repo>.animtools``.  The mathematics
lives in the bpy-free ``animtools`` sub-package (the core); ``operators``
reads and writes Blender data around it, ``panels`` draws the UI and
``batch`` registers the command line (``blender -c animtools ...``).
"""

import bpy

register, unregister = bpy.utils.register_submodule_factory(__name__, ("operators", "panels", "batch"))
