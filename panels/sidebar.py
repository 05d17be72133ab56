# SPDX-License-Identifier: GPL-3.0-or-later
"""The "AnimTools" tab in the 3D Viewport sidebar: the panel the others nest in."""

import bpy

from ..operators._common import count_noun
from ._common import SidebarTab


class ANIMTOOLS_PT_view3d(SidebarTab, bpy.types.Panel):
    bl_label = "AnimTools"
    bl_idname = "ANIMTOOLS_PT_view3d"
    bl_space_type = 'VIEW_3D'

    def draw(self, context):
        self.layout.label(text=f"{count_noun(len(context.selected_objects), 'object')} selected")


register, unregister = bpy.utils.register_classes_factory((ANIMTOOLS_PT_view3d,))
