# SPDX-License-Identifier: GPL-3.0-or-later
"""The Transforms panel: closest points between axes and slerp bakes."""

import bpy

from ._common import SidebarTab, draw_tool


class ANIMTOOLS_PT_view3d_transforms(SidebarTab, bpy.types.Panel):
    bl_label = "Transforms"
    bl_idname = "ANIMTOOLS_PT_view3d_transforms"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"

    def draw(self, context):
        draw_tool(self.layout, context, "animtools.closest_points")
        draw_tool(self.layout, context, "animtools.bake_slerp")


register, unregister = bpy.utils.register_classes_factory((ANIMTOOLS_PT_view3d_transforms,))
