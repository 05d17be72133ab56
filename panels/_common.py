# SPDX-License-Identifier: GPL-3.0-or-later
"""What every AnimTools panel shares: the sidebar tab and the operator button."""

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
