# SPDX-License-Identifier: GPL-3.0-or-later
"""Film and video standards (B.10): render settings for a format, timecode of the current frame."""

import bpy

from ...animtools import camera
from ...animtools.errors import AnimToolsError
from .. import _common

STANDARD_ITEMS = [(entry.name, entry.name.replace("_", " "), entry.description)
                  for entry in camera.STANDARDS.values()]


def scene_rate(scene):
    """The scene's exact frame rate ``(numerator, denominator)`` from ``fps`` / ``fps_base``."""
    return camera.rate_from_blender(scene.render.fps, scene.render.fps_base)


def current_timecode(scene):
    """SMPTE timecode of the current frame, counted from ``scene.frame_start``
    (drop-frame at 29.97 and 59.94 fps); a message instead when it cannot be told."""
    try:
        return camera.frame_to_timecode(scene.frame_current - scene.frame_start, scene_rate(scene))
    except AnimToolsError as error:
        return f"no timecode: {error}"


class ANIMTOOLS_OT_video_preset(bpy.types.Operator):
    """Set the render resolution, pixel aspect, frame rate and (optionally) frame range of a film or video standard"""

    bl_idname = "animtools.video_preset"
    bl_label = "Video Standard"
    bl_options = {'REGISTER', 'UNDO'}

    standard: bpy.props.EnumProperty(name="Standard", items=STANDARD_ITEMS, default='HD_1080P24')
    # A soft limit: a negative duration from a script is refused, not clamped to "keep the range".
    duration: bpy.props.FloatProperty(
        name="Duration", default=0.0, soft_min=0.0, soft_max=3600.0, unit='TIME_ABSOLUTE',
        description="Length of the frame range in seconds, from the scene's start frame (0: keep the range)")

    @_common.reports_errors
    def execute(self, context):
        scene = context.scene
        _common.check_editable(scene)
        # The core checks everything (the duration against Blender's last frame too)
        # before a single setting is written.
        settings = camera.blender_render_settings(
            self.standard, duration_seconds=self.duration if self.duration != 0 else None,
            frame_start=scene.frame_start, last_frame=type(scene).bl_rna.properties["frame_end"].hard_max)
        render = scene.render
        for key in ("resolution_x", "resolution_y", "resolution_percentage", "pixel_aspect_x", "pixel_aspect_y",
                    "fps", "fps_base"):
            setattr(render, key, settings[key])
        if "frame_end" in settings:
            scene.frame_end = settings["frame_end"]
        entry = camera.standard(self.standard)
        rate = f"{entry.rate[0]}/{entry.rate[1]}" if entry.rate[1] != 1 else str(entry.rate[0])
        self.report({'INFO'}, f"{entry.name}: {entry.width} x {entry.height}, {rate} fps"
                              + (", drop-frame timecode" if entry.drop_frame else ""))
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_video_preset,)
register, unregister = bpy.utils.register_classes_factory(classes)
