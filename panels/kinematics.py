# SPDX-License-Identifier: GPL-3.0-or-later
"""The Kinematics panel: DH table editor, presets, joint sliders and inverse kinematics."""

import bpy

from ..animtools.kinematics import PRESETS
from ..operators import _common, _names
from ..operators.kinematics import dh_data, dh_rig
from ._common import SidebarTab, draw_tool


class ANIMTOOLS_UL_dh_joints(bpy.types.UIList):
    """One row per DH joint: name, type and its four parameters."""

    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        type_icon = 'DRIVER_ROTATIONAL_DIFFERENCE' if item.joint_type == 'REVOLUTE' else 'EMPTY_SINGLE_ARROW'
        if self.layout_type in {'DEFAULT', 'COMPACT'}:
            row = layout.row(align=True)
            name = row.row(align=True)
            name.alert = not _names.fits(item.name.strip())  # the build would refuse it
            name.prop(item, "name", text="", emboss=False, icon=type_icon)
            for field in ("a", "alpha", "d", "theta"):
                row.prop(item, field, text="", emboss=False)
        else:
            layout.label(text="", icon=type_icon)


class ANIMTOOLS_MT_dh_new_armature(bpy.types.Menu):
    """Published robot and book tables, each built as a new armature."""

    bl_label = "New DH Armature"
    bl_idname = "ANIMTOOLS_MT_dh_new_armature"

    def draw(self, context):
        for key, chain in PRESETS.items():
            self.layout.operator("animtools.dh_build_armature", text=chain.name).source = _common.blender_name(key)
        self.layout.separator()
        self.layout.operator("animtools.dh_import", text="From File...")


class ANIMTOOLS_MT_dh_presets(bpy.types.Menu):
    """Load a published table into the active armature's DH table."""

    bl_label = "DH Presets"
    bl_idname = "ANIMTOOLS_MT_dh_presets"

    def draw(self, context):
        for key, chain in PRESETS.items():
            self.layout.operator("animtools.dh_load_preset", text=chain.name).preset = _common.blender_name(key)


def _draw_active_joint(layout, row):
    box = layout.box()
    name = box.row()
    name.alert = not _names.fits(row.name.strip())
    name.prop(row, "name")
    if name.alert:
        box.label(text=f"Bone names hold {_names.MAX_NAME_BYTES} bytes; this is {_names.byte_length(row.name.strip())}",
                  icon='ERROR')
    box.prop(row, "joint_type")
    grid = box.grid_flow(columns=2, align=True)
    for field in ("a", "alpha", "d", "theta"):
        grid.prop(row, field)
    limits = box.row(align=True)
    limits.prop(row, "use_limits")
    sub = limits.row(align=True)
    sub.active = row.use_limits
    fields = ("min_angle", "max_angle") if row.joint_type == 'REVOLUTE' else ("min_distance", "max_distance")
    for field in fields:
        sub.prop(row, field)


def _draw_joint_values(layout, ob):
    dh = ob.animtools_dh
    column = layout.column(align=True)
    column.label(text="Joint Variables:")
    for row in dh.joints:
        bone = ob.pose.bones.get(row.bone) if row.bone else None
        if bone is None:
            column.label(text="Build the armature to pose it", icon='INFO')
            return
        prop, index = dh_rig.channel(row.joint_type)
        column.prop(bone, prop, index=index, text=row.name)


class ANIMTOOLS_PT_view3d_kinematics(SidebarTab, bpy.types.Panel):
    bl_label = "Kinematics"
    bl_idname = "ANIMTOOLS_PT_view3d_kinematics"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"

    def draw(self, context):
        layout = self.layout
        layout.menu("ANIMTOOLS_MT_dh_new_armature", icon='ARMATURE_DATA')
        ob = context.active_object
        dh = dh_data.table(ob)
        if dh is None:
            layout.label(text="Select an armature to edit its DH table")
            return
        layout.prop(dh, "chain_name")
        layout.prop(dh, "convention")
        row = layout.row()
        row.template_list("ANIMTOOLS_UL_dh_joints", "", dh, "joints", dh, "active_index", rows=4)
        buttons = row.column(align=True)
        buttons.operator("animtools.dh_joint_add", icon='ADD', text="")
        buttons.operator("animtools.dh_joint_remove", icon='REMOVE', text="")
        buttons.separator()
        buttons.operator("animtools.dh_joint_move", icon='TRIA_UP', text="").direction = 'UP'
        buttons.operator("animtools.dh_joint_move", icon='TRIA_DOWN', text="").direction = 'DOWN'
        buttons.separator()
        buttons.menu("ANIMTOOLS_MT_dh_presets", icon='PRESET', text="")
        if 0 <= dh.active_index < len(dh.joints):
            _draw_active_joint(layout, dh.joints[dh.active_index])
        draw_tool(layout, context, "animtools.dh_build_armature", "Eq. B.63").source = 'ACTIVE'
        row = layout.row(align=True)
        row.operator("animtools.dh_import", icon='IMPORT', text="Import")
        row.operator("animtools.dh_export", icon='EXPORT', text="Export")
        layout.operator("animtools.dh_from_axes")
        if len(dh.joints):
            _draw_joint_values(layout, ob)
        box = layout.box()
        box.label(text="Inverse Kinematics (B.1.2)")
        box.prop(dh, "ik_target")
        box.prop(dh, "ik_orientation")
        target = dh.ik_target.name if dh.ik_target else ""
        row = box.row(align=True)
        solve = row.operator("animtools.dh_solve_ik", text="Solve")
        solve.target, solve.orientation, solve.bake = target, dh.ik_orientation, False
        bake = row.operator("animtools.dh_solve_ik", text="Bake Range")
        bake.target, bake.orientation, bake.bake = target, dh.ik_orientation, True
        bake.frame_start, bake.frame_end = context.scene.frame_start, context.scene.frame_end


classes = (ANIMTOOLS_UL_dh_joints, ANIMTOOLS_MT_dh_new_armature, ANIMTOOLS_MT_dh_presets,
           ANIMTOOLS_PT_view3d_kinematics)
register, unregister = bpy.utils.register_classes_factory(classes)
