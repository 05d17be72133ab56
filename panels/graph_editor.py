# SPDX-License-Identifier: GPL-3.0-or-later
"""The "AnimTools" tab in the Graph Editor sidebar."""

import bpy

from .view3d import SidebarTab, draw_tool


class ANIMTOOLS_PT_graph_editor(SidebarTab, bpy.types.Panel):
    bl_label = "AnimTools"
    bl_idname = "ANIMTOOLS_PT_graph_editor"
    bl_space_type = 'GRAPH_EDITOR'

    def draw(self, context):
        layout = self.layout
        fcurve = context.active_editable_fcurve
        if fcurve is None:
            layout.label(text="No active F-curve")
        else:
            layout.label(text=f"{fcurve.data_path}[{fcurve.array_index}]: {len(fcurve.keyframe_points)} keys")
        draw_tool(layout, context, "animtools.bake_slerp", "B.3.4")


classes = (ANIMTOOLS_PT_graph_editor,)
register, unregister = bpy.utils.register_classes_factory(classes)
