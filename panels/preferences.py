# SPDX-License-Identifier: GPL-3.0-or-later
"""Add-on preferences: defaults the operators start from."""

import bpy

from ..operators._common import ADDON_PACKAGE
from ._common import split_layout


class ANIMTOOLS_AddonPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_PACKAGE

    collection_name: bpy.props.StringProperty(
        name="Output Collection", default="AnimTools",
        description="Collection that receives every object AnimTools creates (made under the scene if missing)")
    show_equations: bpy.props.BoolProperty(
        name="Show Equation References", default=True,
        description="Show under each button which part of Parent's Appendix B it implements"
                    " (the tooltips always say)")

    def draw(self, context):
        layout = split_layout(self.layout)
        layout.prop(self, "collection_name")
        layout.prop(self, "show_equations")


classes = (ANIMTOOLS_AddonPreferences,)
register, unregister = bpy.utils.register_classes_factory(classes)
