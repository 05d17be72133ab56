# SPDX-License-Identifier: GPL-3.0-or-later
"""Editing the DH table of the active armature: add, remove and move joints, load a preset."""

import bpy

from ...animtools.kinematics import PRESETS
from .. import _common
from . import dh_data

#: How menus and enum lists show each preset.  The chain's own name (the core's
#: data, written into exported tables) stays as it is; these are only labels.
PRESET_LABELS = {
    "planar_3r": "Planar 3R Arm (Table B.3)",
    "ball_and_socket": "Ball-and-Socket Arm (Table B.4)",
    "puma560": "Puma 560",
    "stanford": "Stanford Arm",
    "ur5": "UR5",
    "panda": "Franka Panda",
}


def preset_label(key):
    """The UI label of the core preset ``key`` (its chain name, capitalized, when it has no label here)."""
    return PRESET_LABELS.get(key) or PRESETS[key].name[:1].upper() + PRESETS[key].name[1:]


PRESET_ITEMS = [(_common.blender_name(key), preset_label(key), f"{chain.n} joints, {chain.convention} DH")
                for key, chain in PRESETS.items()]


def _active_table(context):
    dh = dh_data.table(context.active_object)
    if dh is None:
        raise _common.OperatorInputError("Select an armature object to edit its DH table")
    _common.check_editable(context.active_object)
    return dh


def _poll_armature(cls, context):
    if not _common.poll_object_mode(cls, context):
        return False
    if dh_data.table(context.active_object) is None:
        cls.poll_message_set("The active object must be an armature")
        return False
    problem = _common.not_editable(context.active_object)
    if problem:
        cls.poll_message_set(problem)
        return False
    return True


def _poll_joints(cls, context, least):
    if not _poll_armature(cls, context):
        return False
    if len(context.active_object.animtools_dh.joints) < least:
        cls.poll_message_set("The DH table has no joints" if least == 1 else
                             f"The DH table needs at least {least} joints")
        return False
    return True


class ANIMTOOLS_OT_dh_joint_add(bpy.types.Operator):
    """Add a revolute joint after the active one in the active armature's DH table"""

    bl_idname = "animtools.dh_joint_add"
    bl_label = "Add DH Joint"
    bl_options = {'REGISTER', 'UNDO'}

    poll = classmethod(_poll_armature)

    @_common.reports_errors
    def execute(self, context):
        dh = _active_table(context)
        taken = {row.name.strip() for row in dh.joints}
        number = len(dh.joints) + 1
        # After a removal, joint<count> may still be in use; bones need distinct names.
        while f"joint{number}" in taken:
            number += 1
        row = dh.joints.add()
        row.name = f"joint{number}"
        position = min(dh.active_index + 1, len(dh.joints) - 1) if len(dh.joints) > 1 else 0
        dh.joints.move(len(dh.joints) - 1, position)
        dh.active_index = position
        return {'FINISHED'}


class ANIMTOOLS_OT_dh_joint_remove(bpy.types.Operator):
    """Remove the active joint from the active armature's DH table (its bone goes at the next build)"""

    bl_idname = "animtools.dh_joint_remove"
    bl_label = "Remove DH Joint"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return _poll_joints(cls, context, 1)

    @_common.reports_errors
    def execute(self, context):
        dh = _active_table(context)
        if not len(dh.joints):
            raise _common.OperatorInputError("The DH table has no joints to remove")
        dh.joints.remove(dh.active_index)
        dh.active_index = max(0, min(dh.active_index, len(dh.joints) - 1))
        return {'FINISHED'}


class ANIMTOOLS_OT_dh_joint_move(bpy.types.Operator):
    """Move the active joint up or down the chain of the active armature's DH table"""

    bl_idname = "animtools.dh_joint_move"
    bl_label = "Move DH Joint"
    bl_options = {'REGISTER', 'UNDO'}

    direction: bpy.props.EnumProperty(name="Direction", description="Which way the joint moves", items=[
        ('UP', "Up", "Toward the base"), ('DOWN', "Down", "Toward the tool")])

    @classmethod
    def poll(cls, context):
        return _poll_joints(cls, context, 2)

    @_common.reports_errors
    def execute(self, context):
        dh = _active_table(context)
        target = dh.active_index + (-1 if self.direction == 'UP' else 1)
        if not 0 <= target < len(dh.joints):
            raise _common.OperatorInputError(f"The joint is already at the {'top' if target < 0 else 'bottom'}")
        dh.joints.move(dh.active_index, target)
        dh.active_index = target
        return {'FINISHED'}


class ANIMTOOLS_OT_dh_load_preset(bpy.types.Operator):
    """Replace the active armature's DH table with a published one (build to see it)"""

    bl_idname = "animtools.dh_load_preset"
    bl_label = "Load DH Preset"
    bl_options = {'REGISTER', 'UNDO'}

    preset: bpy.props.EnumProperty(name="Preset", items=PRESET_ITEMS, description="The published table to load")

    poll = classmethod(_poll_armature)

    @_common.reports_errors
    def execute(self, context):
        dh = _active_table(context)
        chain = PRESETS[_common.core_name(self.preset)]
        dh_data.fill_table(dh, chain)
        self.report({'INFO'}, f"Loaded {preset_label(_common.core_name(self.preset))};"
                              " press Build DH Armature to rebuild the bones")
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_dh_joint_add, ANIMTOOLS_OT_dh_joint_remove, ANIMTOOLS_OT_dh_joint_move,
           ANIMTOOLS_OT_dh_load_preset)
register, unregister = bpy.utils.register_classes_factory(classes)
