# SPDX-License-Identifier: GPL-3.0-or-later
"""Building a DH table into armature bones, and reading and writing joint variables.

One bone per joint (its rest matrix from :func:`animtools.rigging.bone_layout`)
and a tool bone, parented in chain order.  The joint variable is the bone's
one unlocked channel: ``rotation_euler[2]`` for a revolute joint,
``location[2]`` for a prismatic one.  Limits become Limit Rotation / Limit
Location constraints in local space.
"""

import math

import bpy
import mathutils
import numpy as np

from ..animtools import rigging
from . import _common, dh_data

LIMIT_CONSTRAINT = "DH Limit"
TOOL_BONE = "tool"


def channel(joint_type):
    """(pose-bone property, index) of a joint's variable."""
    return ("rotation_euler", 2) if joint_type == 'revolute' else ("location", 2)


def data_path(bone_name, joint_type):
    prop, _ = channel(joint_type)
    return f'pose.bones["{bpy.utils.escape_identifier(bone_name)}"].{prop}'


def _unique(names):
    seen, out = set(), []
    for name in names:
        candidate, number = name, 1
        while candidate in seen:
            number += 1
            candidate = f"{name}.{number:03d}"
        seen.add(candidate)
        out.append(candidate)
    return out


def bone_names(dh):
    """Bone names for the joints then the tool: the joint names, made unique."""
    names = [(row.name.strip() or f"joint{i + 1}")[:63] for i, row in enumerate(dh.joints)]
    return _unique(names + [TOOL_BONE])


def dh_armature(context, name=""):
    """The armature named ``name`` or the active object, which must carry a DH table."""
    ob = bpy.data.objects.get(name) if name else context.active_object
    if name and ob is None:
        raise _common.OperatorInputError(f"No object named {name!r}")
    if ob is None or ob.type != 'ARMATURE':
        raise _common.OperatorInputError("Select an armature with a DH table (or build one from a preset)")
    if not dh_data.has_table(ob):
        raise _common.OperatorInputError(f"{ob.name!r} has an empty DH table; add joints or load a preset")
    return ob


def built_bones(ob):
    """Joint bone names of a built DH armature, in table order; raises if it needs building."""
    dh = ob.animtools_dh
    names = [row.bone for row in dh.joints]
    missing = [row.name for row, bone in zip(dh.joints, names) if not bone or bone not in ob.pose.bones]
    if missing:
        raise _common.OperatorInputError(
            f"{ob.name!r} has joints without bones ({', '.join(missing)}); press Build Armature first")
    return names


def read_joint_values(ob):
    """The joint variables as set on the pose bones (before constraints), table order."""
    dh = ob.animtools_dh
    values = []
    for row, bone in zip(dh.joints, built_bones(ob)):
        prop, index = channel(row.joint_type)
        values.append(getattr(ob.pose.bones[bone], prop)[index])
    return np.array(values, dtype=np.float64)


def write_joint_values(ob, values):
    dh = ob.animtools_dh
    for row, bone, value in zip(dh.joints, built_bones(ob), values):
        prop, index = channel(row.joint_type)
        getattr(ob.pose.bones[bone], prop)[index] = float(value)
    ob.update_tag()


def new_armature_object(context, name):
    """An empty armature object at the 3D cursor, linked, selected and active."""
    armature = bpy.data.armatures.new(name)
    armature.show_axes = True
    ob = bpy.data.objects.new(name, armature)
    ob.location = context.scene.cursor.location
    context.collection.objects.link(ob)
    for other in context.selected_objects:
        other.select_set(False)
    ob.select_set(True)
    context.view_layer.objects.active = ob
    return ob


def _rename_bones(armature, renames):
    # Through a temporary name, so that swapping two joints' names works;
    # renaming a Bone also rewrites the F-curve paths that animate it.
    for i, (old, _) in enumerate(renames):
        armature.bones[old].name = f"\x01animtools{i}"
    for i, (_, new) in enumerate(renames):
        armature.bones[f"\x01animtools{i}"].name = new


def _check_names_free(ob, names, previous):
    taken = [name for name in names if name in ob.data.bones and name not in previous]
    if taken:
        raise _common.OperatorInputError(
            f"Bone name(s) {', '.join(repr(n) for n in taken)} already belong to bones that are not DH joints;"
            " rename the joints or those bones")


def build(context, ob, chain):
    """Build or rebuild ``ob``'s bones from ``chain`` (its table's chain); keeps joint animation."""
    _common.check_editable(ob)
    _common.check_editable(ob.data)
    dh = ob.animtools_dh
    layout = rigging.bone_layout(chain)
    names = bone_names(dh)
    previous = [row.bone for row in dh.joints if row.bone] + ([dh.tool_bone] if dh.tool_bone else [])
    previous = [name for name in previous if name in ob.data.bones]
    old_for_new = {}
    for row, name in zip(list(dh.joints) + [None], names):
        old = row.bone if row is not None else dh.tool_bone
        if old in ob.data.bones and old != name:
            old_for_new[name] = old
    _check_names_free(ob, [n for n in names if n not in old_for_new], previous + list(old_for_new.values()))
    if ob.hide_get() or not ob.visible_get():
        raise _common.OperatorInputError(f"{ob.name!r} is hidden; unhide it to build its bones")

    kept = set(old_for_new.values())
    stale = [name for name in previous if name not in names and name not in kept]
    _rename_bones(ob.data, [(old, new) for new, old in old_for_new.items()])

    context.view_layer.objects.active = ob
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        edit_bones = bpy.data.objects[ob.name].data.edit_bones
        for name in stale:
            edit_bones.remove(edit_bones[name])
        parent = None
        for i, name in enumerate(names):
            bone = edit_bones.get(name) or edit_bones.new(name)
            bone.use_connect = False
            bone.parent = parent
            bone.head, bone.tail, bone.roll = (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 0.0
            bone.matrix = mathutils.Matrix(layout.rest[i].tolist())
            bone.length = float(layout.lengths[i])
            parent = bone
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')

    ob = bpy.data.objects[ob.name]
    dh = ob.animtools_dh
    for row, name in zip(dh.joints, names):
        row.bone = name
        _set_up_joint_bone(ob.pose.bones[name], row)
    dh.tool_bone = names[-1]
    _set_up_joint_bone(ob.pose.bones[names[-1]], None)
    ob.update_tag()
    context.view_layer.update()
    return ob


def _set_up_joint_bone(pose_bone, row):
    pose_bone.rotation_mode = 'XYZ'
    revolute = row is not None and row.joint_type == 'revolute'
    prismatic = row is not None and row.joint_type == 'prismatic'
    pose_bone.lock_rotation = (True, True, not revolute)
    pose_bone.lock_location = (True, True, not prismatic)
    pose_bone.lock_scale = (True, True, True)
    # Only the joint's own channel may move; clear what the locks now hide.
    pose_bone.rotation_euler[0] = pose_bone.rotation_euler[1] = 0.0
    pose_bone.location[0] = pose_bone.location[1] = 0.0
    if not revolute:
        pose_bone.rotation_euler[2] = 0.0
    if not prismatic:
        pose_bone.location[2] = 0.0
    pose_bone.scale = (1.0, 1.0, 1.0)
    # Blender's IK constraint may only turn the joint axis (for comparisons).
    pose_bone.lock_ik_x = pose_bone.lock_ik_y = True
    pose_bone.lock_ik_z = not revolute
    for constraint in [c for c in pose_bone.constraints if c.name.startswith(LIMIT_CONSTRAINT)]:
        pose_bone.constraints.remove(constraint)
    if row is None or not row.use_limits:
        return
    chain_limits = dh_data.chain_limits(row)
    if revolute:
        low, high = chain_limits
        if not (math.isfinite(low) and math.isfinite(high)) or high - low >= 2.0 * math.pi:
            return  # every orientation is allowed: nothing to clamp
        constraint = pose_bone.constraints.new('LIMIT_ROTATION')
        constraint.use_limit_z = True
        constraint.min_z, constraint.max_z = low, high
    else:
        constraint = pose_bone.constraints.new('LIMIT_LOCATION')
        low, high = chain_limits
        constraint.use_min_z, constraint.use_max_z = math.isfinite(low), math.isfinite(high)
        if math.isfinite(low):
            constraint.min_z = low
        if math.isfinite(high):
            constraint.max_z = high
    constraint.name = LIMIT_CONSTRAINT
    constraint.owner_space = 'LOCAL'
