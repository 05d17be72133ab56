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
        for operator in ("animtools.convex_hull", "animtools.bounding_sphere", "animtools.bounding_box",
                         "animtools.bounding_slabs"):
            draw_tool(layout, context, operator)
        column = layout.column(align=True)
        column.label(text="Game-Engine Colliders")
        row = column.row(align=True)
        row.operator("animtools.convex_hull", text="UCX").prefix = "UCX_"
        row.operator("animtools.bounding_box", text="UBX").prefix = "UBX_"
        row.operator("animtools.bounding_sphere", text="USP").prefix = "USP_"


register, unregister = bpy.utils.register_classes_factory((ANIMTOOLS_PT_view3d_bounds,))
