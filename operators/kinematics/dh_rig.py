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
import numpy as np

from ...animtools import kinematics
from .. import _common, _names, compat
from . import dh_data

LIMIT_CONSTRAINT = "DH Limit"
TOOL_BONE = "tool"


def channel(joint_type):
    """(pose-bone property, index) of a joint's variable."""
    return ("rotation_euler", 2) if joint_type == 'REVOLUTE' else ("location", 2)


def data_path(bone_name, joint_type):
    prop, _ = channel(joint_type)
    return f'pose.bones["{bpy.utils.escape_identifier(bone_name)}"].{prop}'


def bone_names_for(joint_names):
    """Bone names for joints named ``joint_names``, then the tool bone's.

    A joint's bone takes its name without surrounding spaces, or
    ``joint<i>`` when that is empty.  The names must fit Blender's bone
    name buffer and differ from each other (:mod:`._names`), else
    :class:`~._common.OperatorInputError`: Blender would cut or rename a
    bone, and the joint would lose track of it and its animation.  The tool
    bone is ``tool``, numbered when a joint already has that name.
    """
    names = _names.checked([(name.strip() or f"joint{i + 1}") for i, name in enumerate(joint_names)], "joint")
    taken = set(names)
    tool, number = TOOL_BONE, 0
    while tool in taken:
        number += 1
        tool = f"{TOOL_BONE}.{number:03d}"
    return names + [tool]


def bone_names(dh):
    """:func:`bone_names_for` the joints of the table ``dh``."""
    return bone_names_for([row.name for row in dh.joints])


def dh_armature(context, name=""):
    """The armature named ``name`` or the active object, which must carry a DH table."""
    ob = _common.resolve_object(context, name)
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
            f"{ob.name!r} has joints without bones ({', '.join(missing)}); press Build DH Armature first")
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
    """An empty armature object at the 3D cursor in the output collection, selected and active.

    A name longer than Blender keeps is cut at a character boundary (Blender
    4.2 would cut inside a character, leaving a name Python cannot read).
    An output collection excluded from the view layer is refused
    (OperatorInputError).
    """
    name = _names.truncated(name, compat.ID_NAME_BYTES)
    collection = _common.output_collection(context)
    _common.check_output_included(context, collection)
    armature = bpy.data.armatures.new(name)
    armature.show_axes = True
    ob = bpy.data.objects.new(name, armature)
    ob.location = context.scene.cursor.location
    collection.objects.link(ob)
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
    if not taken:
        return
    if len(taken) == 1:
        (name,) = taken
        owner = f"The bone name {name!r} already belongs to a bone that is not a DH joint"
    else:
        owner = f"The bone names {', '.join(repr(n) for n in taken)} already belong to bones that are not DH joints"
    raise _common.OperatorInputError(f"{owner}; rename the joints or those bones")


def build(context, ob, chain):
    """Build or rebuild ``ob``'s bones from ``chain`` (its table's chain); keeps joint animation."""
    _common.check_editable(ob)
    _common.check_editable(ob.data)
    dh = ob.animtools_dh
    layout = kinematics.bone_layout(chain)
    names = bone_names(dh)
    previous = [row.bone for row in dh.joints if row.bone] + ([dh.tool_bone] if dh.tool_bone else [])
    previous = [name for name in previous if name in ob.data.bones]
    old_for_new, claimed = {}, set()
    for row, name in zip(list(dh.joints) + [None], names):
        old = row.bone if row is not None else dh.tool_bone
        # A bone follows one joint only, even if two rows recorded it.
        if old in ob.data.bones and old not in claimed:
            claimed.add(old)
            if old != name:
                old_for_new[name] = old
    # Rename targets too: renaming onto another bone would make Blender call ours ".001".
    _check_names_free(ob, names, previous)
    if ob.hide_get() or not ob.visible_get():
        raise _common.OperatorInputError(f"{ob.name!r} is hidden; unhide it to build its bones")

    kept = set(old_for_new.values())
    stale = [name for name in previous if name not in names and name not in kept]
    _rename_bones(ob.data, [(old, new) for new, old in old_for_new.items()])

    context.view_layer.objects.active = ob
    # Bones can only be made as edit bones, and Python reaches Edit Mode only
    # through mode_set, which runs Blender's editmode_toggle operator; in the
    # UI that operator writes a line to the Info log on entering and leaving.
    # Blender 4.2-5.3 offer no quieter way (Bone.head_local and friends are
    # read-only, and bones cannot be added outside Edit Mode).
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        _build_edit_bones(bpy.data.objects[ob.name].data.edit_bones, names, stale, layout)
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')

    ob = bpy.data.objects[ob.name]
    dh = ob.animtools_dh
    rows = list(dh.joints)
    for row, name in zip(rows, names):
        row.bone = name
    dh.tool_bone = names[-1]
    _set_up_pose_bones(ob, names, rows)
    ob.update_tag()
    context.view_layer.update()
    return ob


# Assigning a bone's head, matrix, length, scale or IK lock runs an RNA update
# whose cost grows with the number of bones, and finding an edit bone by name
# is a linear scan: bone by bone, building n joints cost O(n^2) (20,000 took
# minutes).  So bones are
# found through one dict, and their values are read and written for the whole
# collection at once with foreach_get/foreach_set, which skip those updates;
# bones that are not the chain's are written back with the values just read.

def _get(collection, attribute, width, dtype=np.float32):
    values = np.empty(len(collection) * width, dtype=dtype)
    collection.foreach_get(attribute, values)
    return values.reshape(len(collection), width) if width > 1 else values


def _set(collection, attribute, values):
    collection.foreach_set(attribute, np.ascontiguousarray(values).reshape(-1))


def _build_edit_bones(edit_bones, names, stale, layout):
    by_name = {bone.name: bone for bone in edit_bones}
    for name in stale:
        edit_bones.remove(by_name.pop(name))
    bones = [by_name.get(name) or edit_bones.new(name) for name in names]
    for bone in bones:
        bone.use_connect = False
        bone.parent = None
    # Blender refuses a parent that is a descendant, and checks by walking up
    # from the new parent; setting the chain tip-first keeps that walk one step.
    for child, parent in zip(reversed(bones[1:]), reversed(bones[:-1])):
        child.parent = parent

    position = {bone.name: k for k, bone in enumerate(edit_bones)}
    ours = np.array([position[name] for name in names])
    heads, tails, rolls = _get(edit_bones, "head", 3), _get(edit_bones, "tail", 3), _get(edit_bones, "roll", 1)
    # A bone's matrix fixes its head and direction and keeps its length, so a
    # new (zero-length) bone first gets a tail; foreach matrices are column-major.
    tails[ours] = heads[ours] + (0.0, 1.0, 0.0)
    _set(edit_bones, "tail", tails)
    matrices = np.array(_get(edit_bones, "matrix", 16).reshape(-1, 4, 4))
    matrices[ours] = np.swapaxes(layout.rest, -1, -2)
    _set(edit_bones, "matrix", matrices.astype(np.float32))
    lengths = _get(edit_bones, "length", 1)
    lengths[ours] = layout.lengths
    _set(edit_bones, "length", lengths)
    # Setting a matrix recomputes head, tail and roll in float32, which could
    # move other bones by a rounding: give them back their values exactly.
    others = np.setdiff1d(np.arange(len(edit_bones)), ours)
    if len(others):
        for attribute, before, width in (("head", heads, 3), ("tail", tails, 3), ("roll", rolls, 1)):
            after = _get(edit_bones, attribute, width)
            after[others] = before[others]
            _set(edit_bones, attribute, after)


def _set_up_pose_bones(ob, names, rows):
    """Lock each joint bone to its one channel, zero the rest, and add its limit constraint."""
    pose_bones = ob.pose.bones
    joint_bones = [pose_bones[name] for name in names]
    for pose_bone in joint_bones:
        # Before the values: changing the mode converts the rotation into it.
        if pose_bone.rotation_mode != 'XYZ':
            pose_bone.rotation_mode = 'XYZ'
    position = {bone.name: k for k, bone in enumerate(pose_bones)}
    ours = np.array([position[name] for name in names])
    types = [row.joint_type for row in rows] + [None]  # the tool bone never moves
    revolute = np.array([t == 'REVOLUTE' for t in types])
    prismatic = np.array([t == 'PRISMATIC' for t in types])
    locks = np.ones((len(names), 3), dtype=bool)
    for attribute, free in (("lock_rotation", revolute), ("lock_location", prismatic)):
        values = _get(pose_bones, attribute, 3, bool)
        values[ours] = locks
        values[ours, 2] = ~free
        _set(pose_bones, attribute, values)
    values = _get(pose_bones, "lock_scale", 3, bool)
    values[ours] = True
    _set(pose_bones, "lock_scale", values)
    # Only the joint's own channel may move; clear what the locks now hide.
    for attribute, free in (("rotation_euler", revolute), ("location", prismatic)):
        values = _get(pose_bones, attribute, 3)
        values[ours, :2] = 0.0
        values[ours[~free], 2] = 0.0
        _set(pose_bones, attribute, values)
    values = _get(pose_bones, "scale", 3)
    values[ours] = 1.0
    _set(pose_bones, "scale", values)
    # Blender's IK constraint may only turn the joint axis (for comparisons).
    for attribute, locked in (("lock_ik_x", True), ("lock_ik_y", True), ("lock_ik_z", ~revolute)):
        values = _get(pose_bones, attribute, 1, bool)
        values[ours] = locked
        _set(pose_bones, attribute, values)
    for pose_bone, row in zip(joint_bones, rows + [None]):
        _set_limit_constraint(pose_bone, row)
    # foreach_set ran no property update; one assignment runs the pose's own
    # (which also drops IK solver data cached for the old locks).
    pose_bones[names[-1]].lock_ik_x = True


def _set_limit_constraint(pose_bone, row):
    revolute = row is not None and row.joint_type == 'REVOLUTE'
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
