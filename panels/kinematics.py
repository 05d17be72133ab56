# SPDX-License-Identifier: GPL-3.0-or-later
"""The Kinematics panel: DH table editor, presets, joint sliders and inverse kinematics."""

import bpy

from ..animtools.kinematics import PRESETS
from ..operators import _common, _names
from ..operators.kinematics import dh_data, dh_rig
from ..operators.kinematics.dh_table import preset_label
from ._common import SidebarTab, draw_reference, draw_tool, split_layout


def _type_icon(joint_type):
    return next(icon for identifier, _, _, icon, _ in dh_data.TYPE_ITEMS if identifier == joint_type)


class ANIMTOOLS_UL_dh_joints(bpy.types.UIList):
    """One row per DH joint: its type's icon and its name.

    As in Blender's own lists (Vertex Groups, Shape Keys) a row holds only
    what the sidebar's default width can show: five numbers beside a name
    got a few pixels each there.  The active joint's a, alpha, d, theta and
    limits are edited under the list, each with its label and unit.
    """

    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        if self.layout_type in {'DEFAULT', 'COMPACT'}:
            row = layout.row()
            row.alert = not _names.fits(item.name.strip())  # the build would refuse it
            row.prop(item, "name", text="", emboss=False, icon=_type_icon(item.joint_type))
        else:
            layout.label(text="", icon=_type_icon(item.joint_type))


class ANIMTOOLS_MT_dh_new_armature(bpy.types.Menu):
    """Published robot and book tables, each built as a new armature."""

    bl_label = "New DH Armature"
    bl_idname = "ANIMTOOLS_MT_dh_new_armature"

    def draw(self, context):
        for key in PRESETS:
            button = self.layout.operator("animtools.dh_build_armature", text=preset_label(key))
            button.source = _common.blender_name(key)
        self.layout.separator()
        self.layout.operator("animtools.dh_import", text="From File...")


class ANIMTOOLS_MT_dh_presets(bpy.types.Menu):
    """Load a published table into the active armature's DH table."""

    bl_label = "DH Presets"
    bl_idname = "ANIMTOOLS_MT_dh_presets"

    def draw(self, context):
        for key in PRESETS:
            self.layout.operator("animtools.dh_load_preset", text=preset_label(key)).preset = _common.blender_name(key)


def _draw_active_joint(layout, row):
    box = layout.box()
    column = split_layout(box.column())
    name = column.row()
    name.alert = not _names.fits(row.name.strip())
    name.prop(row, "name")
    if name.alert:
        length = _names.byte_length(row.name.strip())
        column.label(text=f"Bone names hold {_names.MAX_NAME_BYTES} bytes; this is {length}", icon='ERROR')
    column.prop(row, "joint_type")
    values = column.column(align=True)
    for field in ("a", "alpha", "d", "theta"):
        values.prop(row, field)
    column.prop(row, "use_limits")
    limits = column.column(align=True)
    limits.active = row.use_limits
    low, high = ("min_angle", "max_angle") if row.joint_type == 'REVOLUTE' else ("min_distance", "max_distance")
    limits.prop(row, low)
    limits.prop(row, high)


def _dh_table(context):
    ob = context.active_object
    return dh_data.table(ob) if ob is not None else None


class ANIMTOOLS_PT_view3d_kinematics(SidebarTab, bpy.types.Panel):
    bl_label = "Kinematics"
    bl_idname = "ANIMTOOLS_PT_view3d_kinematics"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"

    def draw(self, context):
        layout = self.layout
        layout.menu("ANIMTOOLS_MT_dh_new_armature", icon='ARMATURE_DATA')
        dh = _dh_table(context)
        if dh is None:
            layout.label(text="Select an armature for its DH table")
            return
        settings = split_layout(layout.column())
        settings.prop(dh, "chain_name")
        settings.prop(dh, "convention")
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
        draw_tool(layout, context, "animtools.dh_build_armature").source = 'ACTIVE'
        row = layout.row(align=True)
        row.operator("animtools.dh_import", icon='IMPORT', text="Import")
        row.operator("animtools.dh_export", icon='EXPORT', text="Export")
        layout.operator("animtools.dh_from_axes")


class _DHSubpanel(SidebarTab):
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d_kinematics"

    @classmethod
    def poll(cls, context):
        dh = _dh_table(context)
        return dh is not None and len(dh.joints) > 0


class ANIMTOOLS_PT_view3d_kinematics_joints(_DHSubpanel, bpy.types.Panel):
    bl_label = "Joint Variables"
    bl_idname = "ANIMTOOLS_PT_view3d_kinematics_joints"

    def draw(self, context):
        ob = context.active_object
        column = split_layout(self.layout.column(align=True))
        for row in ob.animtools_dh.joints:
            bone = ob.pose.bones.get(row.bone) if row.bone else None
            if bone is None:
                self.layout.label(text="Build the armature to pose it", icon='INFO')
                return
            prop, index = dh_rig.channel(row.joint_type)
            column.prop(bone, prop, index=index, text=row.name)


class ANIMTOOLS_PT_view3d_kinematics_ik(_DHSubpanel, bpy.types.Panel):
    bl_label = "Inverse Kinematics"
    bl_idname = "ANIMTOOLS_PT_view3d_kinematics_ik"

    def draw(self, context):
        layout = self.layout
        dh = _dh_table(context)
        settings = split_layout(layout.column())
        settings.prop(dh, "ik_target", text="Target")
        settings.prop(dh, "ik_orientation")
        target = dh.ik_target.name if dh.ik_target else ""
        column = layout.column(align=True)
        row = column.row(align=True)
        solve = row.operator("animtools.dh_solve_ik", text="Solve")
        solve.target, solve.orientation, solve.bake = target, dh.ik_orientation, False
        bake = row.operator("animtools.dh_solve_ik", text="Bake Range")
        bake.target, bake.orientation, bake.bake = target, dh.ik_orientation, True
        bake.frame_start, bake.frame_end = context.scene.frame_start, context.scene.frame_end
        draw_reference(column, context, "animtools.dh_solve_ik")


classes = (ANIMTOOLS_UL_dh_joints, ANIMTOOLS_MT_dh_new_armature, ANIMTOOLS_MT_dh_presets,
           ANIMTOOLS_PT_view3d_kinematics, ANIMTOOLS_PT_view3d_kinematics_joints, ANIMTOOLS_PT_view3d_kinematics_ik)
register, unregister = bpy.utils.register_classes_factory(classes)
