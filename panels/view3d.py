# SPDX-License-Identifier: GPL-3.0-or-later
"""The "AnimTools" tab in the 3D Viewport sidebar."""

import bpy

from ..operators._common import preferences


class SidebarTab:
    """Where every AnimTools panel lives: the sidebar's "AnimTools" tab."""

    bl_region_type = 'UI'
    bl_category = "AnimTools"


def draw_tool(layout, context, operator, equation):
    """One operator button, with its equation reference when the user wants it; returns its properties."""
    row = layout.row(align=True)
    properties = row.operator(operator)
    if preferences(context).show_equations:
        row.label(text=equation)
    return properties


class ANIMTOOLS_PT_view3d(SidebarTab, bpy.types.Panel):
    bl_label = "AnimTools"
    bl_idname = "ANIMTOOLS_PT_view3d"
    bl_space_type = 'VIEW_3D'

    def draw(self, context):
        selected = len(context.selected_objects)
        self.layout.label(text=f"{selected} object{'s' if selected != 1 else ''} selected")


class ANIMTOOLS_PT_view3d_transforms(SidebarTab, bpy.types.Panel):
    bl_label = "Transforms"
    bl_idname = "ANIMTOOLS_PT_view3d_transforms"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"

    def draw(self, context):
        draw_tool(self.layout, context, "animtools.closest_points", "Eq. B.30")
        draw_tool(self.layout, context, "animtools.bake_slerp", "B.3.4")


class ANIMTOOLS_PT_view3d_curves(SidebarTab, bpy.types.Panel):
    bl_label = "Curves"
    bl_idname = "ANIMTOOLS_PT_view3d_curves"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"

    def draw(self, context):
        draw_tool(self.layout, context, "animtools.tcb_interpolate", "Eq. B.88")
        self.layout.operator("animtools.tcb_refresh")
        draw_tool(self.layout, context, "animtools.spline_path", "B.5")


class ANIMTOOLS_PT_view3d_bounds(SidebarTab, bpy.types.Panel):
    bl_label = "Bounds"
    bl_idname = "ANIMTOOLS_PT_view3d_bounds"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"

    def draw(self, context):
        layout = self.layout
        draw_tool(layout, context, "animtools.convex_hull", "B.2.10")
        draw_tool(layout, context, "animtools.bounding_sphere", "Fig. B.23")
        draw_tool(layout, context, "animtools.bounding_box", "B.2.10")
        draw_tool(layout, context, "animtools.bounding_slabs", "Eq. B.32")
        column = layout.column(align=True)
        column.label(text="Game-engine colliders:")
        row = column.row(align=True)
        row.operator("animtools.convex_hull", text="UCX").prefix = "UCX_"
        row.operator("animtools.bounding_box", text="UBX").prefix = "UBX_"
        row.operator("animtools.bounding_sphere", text="USP").prefix = "USP_"


classes = (ANIMTOOLS_PT_view3d, ANIMTOOLS_PT_view3d_transforms, ANIMTOOLS_PT_view3d_curves,
           ANIMTOOLS_PT_view3d_bounds)
register, unregister = bpy.utils.register_classes_factory(classes)
