# SPDX-License-Identifier: GPL-3.0-or-later
"""The Physics panel: mass properties of meshes, point-mass dynamics baked to keys."""

import bpy

from ..operators import _results
from ..operators.dynamics import mass_properties
from ._common import SidebarTab, draw_tool


def _vector(values, digits=4):
    return ", ".join(f"{float(v):.{digits}g}" for v in values)


def _draw_measured(layout, ob):
    figures = mass_properties.measured(ob) if ob is not None else None
    if figures is None:
        layout.label(text="Measure a closed mesh to see its mass", icon='INFO')
        return
    box = layout.box()
    column = box.column(align=True)
    column.label(text=ob.name, icon='OBJECT_DATA')
    column.label(text=f"Volume: {figures['volume']:.6g}")
    column.label(text=f"Mass: {figures['mass']:.6g}")
    if "center_of_mass" in figures:
        column.label(text=f"Centre: {_vector(figures['center_of_mass'])}")
    if "inertia" in figures:
        inertia = list(figures["inertia"])
        column.label(text="Inertia (about the centre, world axes):")
        for row in range(3):
            column.label(text=f"  {_vector(inertia[3 * row:3 * row + 3])}")


class ANIMTOOLS_PT_view3d_physics(SidebarTab, bpy.types.Panel):
    bl_label = "Physics"
    bl_idname = "ANIMTOOLS_PT_view3d_physics"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"

    def draw(self, context):
        layout = self.layout
        draw_tool(layout, context, "animtools.mass_properties", "Eq. B.142")
        _draw_measured(layout, context.active_object)
        layout.separator()
        draw_tool(layout, context, "animtools.bake_dynamics", "B.8")
        scene = context.scene
        baked = _results.stored(scene, _results.DYNAMICS)
        if "energy_drift" not in baked:
            layout.label(text="Energy drift: not baked yet")
        else:
            layout.label(text=f"Energy drift: {100.0 * float(baked['energy_drift']):+.4g} %", icon='FORCE_HARMONIC')
            if baked.get("dynamics_method"):
                layout.label(text=f"{baked['dynamics_method']}, step {float(baked.get('dynamics_step', 0.0)):.3g} s")


classes = (ANIMTOOLS_PT_view3d_physics,)
register, unregister = bpy.utils.register_classes_factory(classes)
