# SPDX-License-Identifier: GPL-3.0-or-later
"""The Bounds panel: hulls, spheres, boxes and slabs, and game-engine colliders."""

import bpy

from ._common import SidebarTab, draw_tool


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


register, unregister = bpy.utils.register_classes_factory((ANIMTOOLS_PT_view3d_bounds,))
