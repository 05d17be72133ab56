# SPDX-License-Identifier: GPL-3.0-or-later
"""The "AnimTools" tab in the 3D Viewport sidebar."""

import bpy

from ..operators._common import preferences


def draw_tool(layout, context, operator, equation):
    """One operator button, with its equation reference when the user wants it."""
    row = layout.row(align=True)
    row.operator(operator)
    if preferences(context).show_equations:
        row.label(text=equation)


class ANIMTOOLS_PT_view3d(bpy.types.Panel):
    bl_label = "AnimTools"
    bl_idname = "ANIMTOOLS_PT_view3d"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "AnimTools"

    def draw(self, context):
        layout = self.layout
        selected = len(context.selected_objects)
        layout.label(text=f"{selected} object{'s' if selected != 1 else ''} selected")


class ANIMTOOLS_PT_view3d_transforms(bpy.types.Panel):
    bl_label = "Transforms"
    bl_idname = "ANIMTOOLS_PT_view3d_transforms"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "AnimTools"
    bl_parent_id = "ANIMTOOLS_PT_view3d"

    def draw(self, context):
        layout = self.layout
        draw_tool(layout, context, "animtools.closest_points", "Eq. B.30")
        draw_tool(layout, context, "animtools.bake_slerp", "B.3.4")


classes = (ANIMTOOLS_PT_view3d, ANIMTOOLS_PT_view3d_transforms)
register, unregister = bpy.utils.register_classes_factory(classes)
