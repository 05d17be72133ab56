# SPDX-License-Identifier: GPL-3.0-or-later
"""The Noise panel: settings for noise bakes, a live preview, and the bake buttons."""

import bpy

from ..operators.noise.preview import stale_previews
from ..operators.noise.settings import copy_settings
from ._common import SidebarTab, draw_tool


class ANIMTOOLS_PT_view3d_noise(SidebarTab, bpy.types.Panel):
    bl_label = "Noise"
    bl_idname = "ANIMTOOLS_PT_view3d_noise"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"

    def draw(self, context):
        layout = self.layout
        noise = context.scene.animtools_noise
        column = layout.column(align=True)
        for name in ("mode", "amplitude", "frequency", "octaves", "seed", "speed", "loop_period"):
            column.prop(noise, name)
        row = layout.row(align=True)
        row.prop(noise, "frame_start")
        row.prop(noise, "frame_end")
        layout.prop(noise, "direction")
        layout.prop(noise, "space")
        layout.prop(noise, "vertex_group")
        layout.prop(noise, "output")
        if noise.output == 'PC2':
            layout.prop(noise, "filepath")
        layout.operator("animtools.noise_preview", text="Hide Preview" if noise.preview else "Preview Frame",
                        depress=noise.preview)
        problem = stale_previews.get(context.scene.name_full) if noise.preview else None
        if problem:
            layout.label(text=f"Preview not updated: {problem}", icon='ERROR')
        bake = draw_tool(layout, context, "animtools.bake_noise_displacement", "B.6.1-B.6.2")
        copy_settings(noise, bake)
        wobble = draw_tool(layout, context, "animtools.bake_noise_transform", "B.6")
        copy_settings(noise, wobble)


classes = (ANIMTOOLS_PT_view3d_noise,)
register, unregister = bpy.utils.register_classes_factory(classes)
