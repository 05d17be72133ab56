# SPDX-License-Identifier: GPL-3.0-or-later
"""Noise: displacement bakes, live preview and transform wobble."""

import bpy

register, unregister = bpy.utils.register_submodule_factory(__name__, ('settings', 'displacement', 'preview', 'transform'))
