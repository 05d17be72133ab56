# SPDX-License-Identifier: GPL-3.0-or-later
"""Camera and video: standards, timecode, calibration."""

import bpy

register, unregister = bpy.utils.register_submodule_factory(__name__, ('video', 'calibration'))
