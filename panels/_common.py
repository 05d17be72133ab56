# SPDX-License-Identifier: GPL-3.0-or-later
"""What every AnimTools panel shares: the sidebar tab, Blender's split layout and the operator button."""

import bpy

from ..operators._common import preferences


class SidebarTab:
    """Where every AnimTools panel lives: the sidebar's "AnimTools" tab."""

    bl_region_type = 'UI'
    bl_category = "AnimTools"


def split_layout(layout):
    """``layout`` set up as Blender's Properties editor draws settings: labels in a column on the
    left, fields on the right, no animation decorators."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    return layout


def operator_class(operator):
    """The registered class of an AnimTools operator given its bl_idname ("animtools.convex_hull")."""
    return getattr(bpy.types, "ANIMTOOLS_OT_" + operator.partition(".")[2], None)


def reference(operator):
    """The part of Parent's Appendix B an operator implements ("Eq. B.30"), or ''."""
    return getattr(operator_class(operator), "reference", "")


def draw_reference(layout, context, operator):
    """The equation ``operator`` implements, on a small dimmed line, when the user wants equation references."""
    equation = reference(operator)
    if equation and preferences(context).show_equations:
        note = layout.row()
        note.scale_y = 0.6
        note.active = False
        note.label(text=equation)


def draw_tool(layout, context, operator, text=None, icon='NONE'):
    """One operator button across the panel with its equation reference on a line under it
    (:func:`draw_reference`; the tooltip always names the equation); returns its properties."""
    column = layout.column(align=True)
    options = {"icon": icon} if text is None else {"icon": icon, "text": text}
    properties = column.operator(operator, **options)
    draw_reference(column, context, operator)
    return properties
