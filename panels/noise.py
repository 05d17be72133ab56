# SPDX-License-Identifier: GPL-3.0-or-later
"""The Noise panel: settings for noise bakes, a live preview, and the bake buttons."""

import bpy

from ..operators import _common
from ..operators.noise.preview import stale_previews
from ..operators.noise.settings import copy_settings
from ._common import SidebarTab, draw_tool, split_layout


class ANIMTOOLS_PT_view3d_noise(SidebarTab, bpy.types.Panel):
    bl_label = "Noise"
    bl_idname = "ANIMTOOLS_PT_view3d_noise"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        noise = context.scene.animtools_noise
        settings = split_layout(layout.column())
        for name in ("mode", "amplitude", "frequency", "octaves", "seed", "speed", "loop_period"):
            settings.prop(noise, name)
        frames = settings.column(align=True)
        frames.prop(noise, "frame_start", text="Frame Start")
        frames.prop(noise, "frame_end", text="End")
        settings.prop(noise, "direction")
        settings.prop(noise, "space")
        ob = context.active_object
        if ob is not None and ob.type == 'MESH':
            settings.prop_search(noise, "vertex_group", ob, "vertex_groups")
        else:
            settings.prop(noise, "vertex_group")
        settings.prop(noise, "output")
        if noise.output == 'PC2':
            # A path needs the panel's whole width (the label column would cut it in half), as
            # Blender's Output properties draw theirs; the row under Output says what it is.
            settings.prop(noise, "filepath", text="")
            if _common.unsaved_fallback(noise.filepath) != noise.filepath:
                settings.label(text="Save the .blend to keep the caches", icon='INFO')
        layout.operator("animtools.noise_preview", text="Hide Preview" if noise.preview else "Preview Frame",
                        depress=noise.preview)
        problem = stale_previews.get(context.scene.name_full) if noise.preview else None
        if problem:
            layout.label(text=f"Preview not updated: {problem}", icon='ERROR')
        copy_settings(noise, draw_tool(layout, context, "animtools.bake_noise_displacement"))
        copy_settings(noise, draw_tool(layout, context, "animtools.bake_noise_transform"))


classes = (ANIMTOOLS_PT_view3d_noise,)
register, unregister = bpy.utils.register_classes_factory(classes)
