# SPDX-License-Identifier: GPL-3.0-or-later
"""Bake a slerp (B.3.4) from an object's rotation to another's as quaternion keys."""

import bpy
import numpy as np

from ...animtools import maths
from ...animtools.maths import quaternions
from .. import _common, _keyframes


class ANIMTOOLS_OT_bake_slerp(bpy.types.Operator):
    """Key the object's rotation turning at constant angular speed to the target's orientation (slerp, B.3.4)"""

    bl_idname = "animtools.bake_slerp"
    bl_label = "Bake Slerp to Target"
    bl_options = {'REGISTER', 'UNDO'}
    reference = "B.3.4"

    object: bpy.props.StringProperty(name="Object", description="Object to animate (empty: the active object)")
    target: bpy.props.StringProperty(name="Target", description="Object whose orientation is reached (empty: the other selected one)")
    frame_start: bpy.props.IntProperty(name="Start", default=1, description="Frame holding the object's current rotation")
    frame_end: bpy.props.IntProperty(name="End", default=48, description="Frame where the target's orientation is reached")
    shortest_path: bpy.props.BoolProperty(
        name="Shortest Path", default=True,
        description="Turn the short way round; off turns the long way (q and -q are one rotation, Eq. B.58)")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        source, target = _common.resolve_objects(context, (self.object, self.target), fallback='ACTIVE_FIRST',
                                                 count=2, what="Bake slerp")
        _common.check_editable(source)
        _common.check_unlocked(source, "rotation_quaternion")
        frames = _common.frame_range(self.frame_start, self.frame_end)

        basis = np.array(source.matrix_basis, dtype=np.float64)
        goal = maths.in_parent_space(basis, _common.world_matrix(source), _common.world_matrix(target))
        start = quaternions.from_matrix(maths.nearest_rotation(basis))
        end = quaternions.from_matrix(maths.nearest_rotation(goal))
        t = (frames - self.frame_start) / (self.frame_end - self.frame_start)
        rotations, angle = quaternions.turn(start, end, t, long_way=not self.shortest_path)

        source.rotation_mode = 'QUATERNION'
        _keyframes.write_channels(source, "rotation_quaternion", frames, rotations)
        self.report({'INFO'}, f"Keyed {len(frames)} frames turning {np.degrees(float(angle)):.2f} degrees")
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_bake_slerp,)
register, unregister = bpy.utils.register_classes_factory(classes)
