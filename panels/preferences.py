# SPDX-License-Identifier: GPL-3.0-or-later
"""Add-on preferences: defaults the operators start from."""

import bpy

from ..operators._common import ADDON_PACKAGE


class ANIMTOOLS_AddonPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_PACKAGE

    collection_name: bpy.props.StringProperty(
        name="Output Collection", default="AnimTools",
        description="Collection that receives the objects AnimTools creates")
    show_equations: bpy.props.BoolProperty(
        name="Show Equation References", default=True,
        description="Show which equation of Parent's Appendix B each tool implements")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "collection_name")
        layout.prop(self, "show_equations")


classes = (ANIMTOOLS_AddonPreferences,)
register, unregister = bpy.utils.register_classes_factory(classes)
