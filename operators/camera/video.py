# SPDX-License-Identifier: GPL-3.0-or-later
"""Film and video standards (B.10): render settings for a format, timecode of the current frame."""

import bpy

from ...animtools import camera
from ...animtools.errors import AnimToolsError
from .. import _common

#: How menus show each standard.  The identifiers are the core's names of the
#: standards (data keys, as scripts pass them); these are only labels.
STANDARD_LABELS = {
    "FILM": "Film 24 fps",
    "FILM_23976": "Film 23.976 fps",
    "NTSC": "NTSC",
    "NTSC_DV": "NTSC DV",
    "NTSC_SQUARE": "NTSC Square Pixels",
    "PAL": "PAL",
    "SECAM": "SECAM",
    "HD_720P60": "HD 720p 60",
    "HD_720P5994": "HD 720p 59.94",
    "HD_720P50": "HD 720p 50",
    "HD_1080I": "HD 1080i 59.94",
    "HD_1080I60": "HD 1080i 60",
    "HD_1080I50": "HD 1080i 50",
    "HD_1080P24": "HD 1080p 24",
    "HD_1080P25": "HD 1080p 25",
    "HD_1080P2997": "HD 1080p 29.97",
    "HD_1080P30": "HD 1080p 30",
}


def standard_label(name):
    """The menu label of the standard the core calls ``name`` (its name, spaced, when it has no label here)."""
    return STANDARD_LABELS.get(name) or name.replace("_", " ")


STANDARD_ITEMS = [(entry.name, standard_label(entry.name), entry.description)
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
    """Set the render resolution, pixel aspect, frame rate and (optionally) frame range of a film or video standard
    (B.10)"""

    bl_idname = "animtools.video_preset"
    bl_label = "Video Standard"
    bl_options = {'REGISTER', 'UNDO'}
    reference = "B.10"

    standard: bpy.props.EnumProperty(name="Standard", items=STANDARD_ITEMS, default='HD_1080P24',
                                     description="The film or video standard whose settings the scene takes")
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
        self.report({'INFO'}, f"{standard_label(entry.name)}: {entry.width} x {entry.height}, {rate} fps"
                              + (", drop-frame timecode" if entry.drop_frame else ""))
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_video_preset,)
register, unregister = bpy.utils.register_classes_factory(classes)
