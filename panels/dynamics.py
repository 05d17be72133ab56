# SPDX-License-Identifier: GPL-3.0-or-later
"""The Physics panel: mass properties of meshes, point-mass dynamics baked to keys."""

import bpy

from ..operators import _results
from ..operators.dynamics import mass_properties, point_masses
from ._common import SidebarTab, draw_tool


def _figure(layout, label, value):
    row = layout.split(factor=0.4)
    row.alignment = 'RIGHT'
    row.label(text=label)
    row.label(text=value)


def _draw_measured(layout, scene, ob):
    figures = mass_properties.measured(ob) if ob is not None else None
    if figures is None:
        if ob is not None and ob.type == 'MESH':
            layout.label(text="Not measured yet", icon='INFO')
        return
    box = layout.box()
    column = box.column(align=True)
    column.label(text=ob.name, icon='OBJECT_DATA')
    _figure(column, "Volume", mass_properties.in_scene_units(scene, 'VOLUME', figures["volume"]))
    _figure(column, "Mass", mass_properties.in_scene_units(scene, 'MASS', figures["mass"]))
    if "center_of_mass" in figures:
        center = ", ".join(mass_properties.in_scene_units(scene, 'LENGTH', v, digits=4)
                           for v in figures["center_of_mass"])
        _figure(column, "Center", center)
    if "inertia" in figures:
        unit, factor = mass_properties.inertia_unit(scene)
        inertia = [float(v) * factor for v in figures["inertia"]]
        # About the center of mass, in world axes (the operator's tooltip says so).
        column.label(text=f"Inertia ({unit})" if unit else "Inertia")
        grid = column.grid_flow(columns=3, even_columns=True, align=True)
        for value in inertia:
            grid.label(text=f"{value:.4g}")


class ANIMTOOLS_PT_view3d_physics(SidebarTab, bpy.types.Panel):
    bl_label = "Physics"
    bl_idname = "ANIMTOOLS_PT_view3d_physics"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        scene = context.scene
        draw_tool(layout, context, "animtools.mass_properties")
        _draw_measured(layout, scene, context.active_object)
        layout.separator()
        draw_tool(layout, context, "animtools.bake_dynamics")
        baked = _results.stored(scene, _results.DYNAMICS)
        if "energy_drift" not in baked:
            layout.label(text="Energy drift: not baked yet")
        else:
            layout.label(text=f"Energy drift: {100.0 * float(baked['energy_drift']):+.4g} %", icon='FORCE_HARMONIC')
            if baked.get("dynamics_method"):
                method = point_masses.method_label(baked["dynamics_method"])
                layout.label(text=f"{method}, step {float(baked.get('dynamics_step', 0.0)):.3g} s")


classes = (ANIMTOOLS_PT_view3d_physics,)
register, unregister = bpy.utils.register_classes_factory(classes)
