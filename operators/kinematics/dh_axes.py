# SPDX-License-Identifier: GPL-3.0-or-later
"""A DH armature from joint axes drawn as empties: their z-axes are the joint axes (B.4.4)."""

import bpy
import numpy as np

from ...animtools import kinematics
from .. import _common
from . import dh_build
from .dh_data import CONVENTION_DESCRIPTION, CONVENTION_ITEMS


def _axis_objects(context, names):
    # Selection order is not kept by Blender; name order is predictable.
    objects = _common.resolve_objects(context, names, fallback='BY_NAME', types={'EMPTY'})
    if not objects:
        raise _common.OperatorInputError("Select (or name) the empties whose z-axes are the joint axes")
    return objects


def _joint_types(text, count):
    letters = text.replace(",", "").replace(" ", "").upper()
    if not letters:
        return ["revolute"] * count
    if len(letters) != count or set(letters) - set("RP"):
        raise _common.OperatorInputError(
            f"Joint types must be one letter R (revolute) or P (prismatic) per axis ({count}), got {text!r}")
    return ["revolute" if letter == "R" else "prismatic" for letter in letters]


class ANIMTOOLS_OT_dh_from_axes(bpy.types.Operator):
    """Build a DH armature whose joints turn about the z-axes of the selected empties, in name order (B.4.4)"""

    bl_idname = "animtools.dh_from_axes"
    bl_label = "DH Armature from Axes"
    bl_options = {'REGISTER', 'UNDO'}

    objects: bpy.props.StringProperty(name="Axes", description="Comma-separated empties in chain order (empty: the selected empties by name)")
    types: bpy.props.StringProperty(name="Types", description="R or P per joint, e.g. \"RRPRRR\" (empty: all revolute)")
    tool: bpy.props.StringProperty(name="Tool", description="Object whose frame is the tool at the current pose (optional)")
    convention: bpy.props.EnumProperty(name="Convention", items=CONVENTION_ITEMS, default='MODIFIED',
                                       description=CONVENTION_DESCRIPTION)
    name: bpy.props.StringProperty(name="Name", default="DH from Axes", description="Name of the new armature")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        axes = _axis_objects(context, self.objects)
        tool_pose = None
        if self.tool:
            tool = _common.resolve_object(context, self.tool)
            # The new armature sits at the world origin, so its space is the world.
            tool_pose = kinematics.target_in_base(np.eye(4), _common.world_matrix(tool))
        frames = np.array([_common.world_matrix(ob) for ob in axes])
        chain = kinematics.frames_from_axes(frames[:, :3, 3], frames[:, :3, 2], _joint_types(self.types, len(axes)),
                                         [ob.name for ob in axes], _common.core_name(self.convention),
                                         tool_pose=tool_pose)
        ob = dh_build.build_new(context, chain.replace(name=self.name), self.name, at_origin=True)
        self.report({'INFO'}, f"Built {ob.name!r} from {_common.count_noun(len(axes), 'axis', 'axes')}")
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_dh_from_axes,)
register, unregister = bpy.utils.register_classes_factory(classes)
