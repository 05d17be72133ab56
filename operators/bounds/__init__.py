# SPDX-License-Identifier: GPL-3.0-or-later
"""Bounding volumes as objects: hulls, spheres, boxes, slabs."""

import bpy

register, unregister = bpy.utils.register_submodule_factory(__name__, ('volumes',))
