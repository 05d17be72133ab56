# SPDX-License-Identifier: GPL-3.0-or-later
"""Posing a DH armature: set its joint variables, or solve inverse kinematics to a target (B.1.2, B.9)."""

import math
import re

import bpy
import numpy as np

from ...animtools import kinematics
from ...animtools._arrays import describe
from .. import _common, _keyframes, _properties, compat
from . import dh_data, dh_rig

#: A numpy scalar's repr, as numpy 2 prints it in a list's text: ``np.float64(0.3)``,
#: ``numpy.float32(-1.5)``, ``np.longdouble('0.1')``.  Only the number inside is kept.
_NUMPY_SCALAR = re.compile(r"\b(?:np|numpy)\.[A-Za-z_][A-Za-z0-9_]*\(\s*(['\"]?)([^()'\"]*)\1\s*\)")


def parse_values(text, count):
    """Numbers separated by commas or spaces (brackets allowed), exactly ``count`` of them.

    The text of a Python list of numpy numbers works on numpy 1 (``[0.3, -0.5]``) and
    numpy 2 (``[np.float64(0.3), np.float64(-0.5)]``), as does the text of a numpy array.
    """
    cleaned = _NUMPY_SCALAR.sub(r" \2 ", text)
    cleaned = cleaned.replace("[", " ").replace("]", " ").replace("(", " ").replace(")", " ").replace(",", " ")
    try:
        values = [float(token) for token in cleaned.split()]
    except ValueError:
        shown = repr(text) if len(text) <= 80 else repr(text[:80]) + "..."
        raise _common.OperatorInputError(f"Joint values must be numbers, got {shown}") from None
    return _checked_values(values, count)


def _checked_values(values, count):
    """``values`` as a float64 array of ``count`` finite numbers (else OperatorInputError)."""
    try:
        array = np.asarray(values)
    except (TypeError, ValueError):
        raise _common.OperatorInputError("Joint values must be a flat sequence of numbers") from None
    if array.ndim != 1 or (array.size and array.dtype.kind not in "iuf"):
        raise _common.OperatorInputError(
            f"Joint values must be a flat sequence of numbers, got {describe(values)}")
    if array.size != count:
        raise _common.OperatorInputError(f"The chain has {_common.count_noun(count, 'joint')};"
                                         f" got {_common.count_noun(array.size, 'value')}")
    array = array.astype(np.float64)
    if not np.all(np.isfinite(array)):
        raise _common.OperatorInputError("Joint values must be finite")
    return array


def _armature_object(armature):
    """The DH armature ``armature`` names or is (else OperatorInputError)."""
    if isinstance(armature, str):
        return dh_rig.dh_armature(bpy.context, armature) if armature else dh_rig.dh_armature(bpy.context)
    if not isinstance(armature, bpy.types.Object):
        raise _common.OperatorInputError(
            f"armature must be an object or its name, got {describe(armature)}")
    if armature.type != 'ARMATURE' or not dh_data.has_table(armature):
        raise _common.OperatorInputError(f"{armature.name!r} is not an armature with a DH table")
    return armature


def _pose(ob, chain, q, keyframe, frame):
    """Check ``q`` against the limits, then write (and key) it: nothing changes if it fails."""
    outside = _outside_limits(chain, q)
    if outside:
        raise _common.OperatorInputError("Outside the joint limits: " + "; ".join(outside))
    dh_rig.write_joint_values(ob, q)
    if keyframe:
        _key_joints(ob, np.array([float(frame)]), q[None])


def set_joint_values(armature, values, keyframe=False, frame=None):
    """Set a DH armature's joint variables from a script, as ``dh_set_joints`` does from text.

    ``armature`` is the armature object or its name (``""``: the active object).
    ``values`` is any flat sequence of numbers in table order (radians for revolute
    joints, lengths for prismatic ones): a list, a tuple or a numpy array of any
    float or int dtype.  With ``keyframe`` the joints are keyed on ``frame``
    (default: the scene's current frame).  A wrong count, a value that is not a
    finite number, or one outside the joint limits raises
    ``operators._common.OperatorInputError`` and leaves the armature as it was.
    """
    ob = _armature_object(armature)
    _common.check_editable(ob)
    chain = dh_data.chain_from_table(ob.animtools_dh)
    dh_rig.built_bones(ob)
    q = _checked_values(values, chain.n)
    _pose(ob, chain, q, keyframe, bpy.context.scene.frame_current if frame is None else frame)
    bpy.context.view_layer.update()


def _posable_chain(context, armature):
    """(armature, chain) of the DH armature named ``armature`` (empty: the active object),
    checked editable and built (else OperatorInputError)."""
    ob = dh_rig.dh_armature(context, armature)
    _common.check_editable(ob)
    chain = dh_data.chain_from_table(ob.animtools_dh)
    dh_rig.built_bones(ob)
    return ob, chain


def _outside_limits(chain, q):
    rows = []
    for joint, value in zip(chain.joints, q):
        if not joint.min <= value <= joint.max:
            rows.append(f"{joint.name} = {value:.6g} not in [{joint.min:.6g}, {joint.max:.6g}]")
    return rows


def _key_joints(ob, frames, values):
    dh = ob.animtools_dh
    for column, (row, bone) in enumerate(zip(dh.joints, dh_rig.built_bones(ob))):
        _, index = dh_rig.channel(row.joint_type)
        fcurve = compat.ensure_fcurve(ob, dh_rig.data_path(bone, row.joint_type), index, group_name=bone)
        _keyframes.replace_keys_in_range(fcurve, frames, values[:, column])


def _poll_posing(cls, context):
    """Posing operators run in Object Mode and in Pose Mode."""
    return _common.poll_modes(cls, context, {'OBJECT', 'POSE'})


class ANIMTOOLS_OT_dh_set_joints(_properties.ArmatureProperty, bpy.types.Operator):
    """Set a DH armature's joint variables in table order (radians, or lengths for prismatic joints)"""

    bl_idname = "animtools.dh_set_joints"
    bl_label = "Set DH Joints"
    bl_options = {'REGISTER', 'UNDO'}

    values: bpy.props.StringProperty(
        name="Values", description="One number per joint in table order, e.g. \"0.1, -0.5, 1.2\" (a Python list's text works)")
    keyframe: bpy.props.BoolProperty(name="Keyframe", default=False, description="Key the joints on the current frame")

    poll = classmethod(_poll_posing)

    @_common.reports_errors
    def execute(self, context):
        ob, chain = _posable_chain(context, self.armature)
        q = parse_values(self.values, chain.n)
        _pose(ob, chain, q, self.keyframe, context.scene.frame_current)
        context.view_layer.update()
        return {'FINISHED'}


def _ranges(frames):
    """'3-7, 12' for frames [3, 4, 5, 6, 7, 12]."""
    out, start, previous = [], None, None
    for frame in frames:
        if start is None:
            start = previous = frame
        elif frame == previous + 1:
            previous = frame
        else:
            out.append(f"{start}" if start == previous else f"{start}-{previous}")
            start = previous = frame
    if start is not None:
        out.append(f"{start}" if start == previous else f"{start}-{previous}")
    return ", ".join(out)


class ANIMTOOLS_OT_dh_solve_ik(_properties.ArmatureProperty, _properties.frame_range(48), bpy.types.Operator):
    """Pose the DH chain so its tool reaches the target object, on this frame or baked over a range
    (numerical inverse kinematics, B.1.2)"""

    bl_idname = "animtools.dh_solve_ik"
    bl_label = "Solve DH Inverse Kinematics"
    bl_options = {'REGISTER', 'UNDO'}
    reference = "B.1.2"

    target: bpy.props.StringProperty(name="Target", description="Object the tool should reach (empty: the table's IK target)")
    orientation: bpy.props.BoolProperty(name="Match Orientation", default=True,
                                        description="Reach the target's orientation too (off: position only)")
    bake: bpy.props.BoolProperty(name="Bake", default=False, description="Solve every frame of the range and key the joints")
    keyframe: bpy.props.BoolProperty(name="Keyframe", default=False,
                                     description="Key the joints on the current frame (when not baking)")
    tolerance: bpy.props.FloatProperty(name="Position Tolerance", default=1e-5, soft_min=1e-9, subtype='DISTANCE',
                                       precision=6,
                                       description="Largest distance from the target that counts as reached")
    angle_tolerance: bpy.props.FloatProperty(name="Angle Tolerance", default=math.radians(0.01), soft_min=1e-9,
                                             subtype='ANGLE', precision=3,
                                             description="Largest remaining turn that counts as reached")
    # Soft limits: the core refuses a script's out-of-range value by name instead of a silent clamp.
    restarts: bpy.props.IntProperty(name="Restarts", default=30, soft_min=0, soft_max=1000,
                                    description="Random restarts within the joint limits after the first attempt")

    poll = classmethod(_poll_posing)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        for name in ("armature", "target", "orientation", "bake"):
            layout.prop(self, name)
        if self.bake:
            column = layout.column(align=True)
            column.prop(self, "frame_start", text="Frame Start")
            column.prop(self, "frame_end", text="End")
        else:
            layout.prop(self, "keyframe")
        layout.prop(self, "tolerance")
        angle = layout.row()
        angle.active = self.orientation
        angle.prop(self, "angle_tolerance")
        layout.prop(self, "restarts")

    def _target(self, context, ob):
        name = self.target or (ob.animtools_dh.ik_target.name if ob.animtools_dh.ik_target else "")
        if not name:
            raise _common.OperatorInputError("Name a target object (or pick the IK target in the panel)")
        target = bpy.data.objects.get(name)
        if target is None:
            raise _common.OperatorInputError(f"No object named {name!r}")
        if target == ob:
            raise _common.OperatorInputError("The target must be another object than the armature itself")
        return target.name

    def _solve(self, chain, goals, q0):
        return kinematics.solve_ik_many(
            chain, goals, q0=q0, orientation=self.orientation, tolerance=_common.as_given(self.tolerance),
            orientation_tolerance=_common.as_given(self.angle_tolerance), restarts=self.restarts)

    @_common.reports_errors
    def execute(self, context):
        ob, chain = _posable_chain(context, self.armature)
        target_name = self._target(context, ob)
        q0 = chain.clamp(dh_rig.read_joint_values(ob))
        scene = context.scene
        if not self.bake:
            goal = kinematics.target_in_base(_common.world_matrix(ob), _common.world_matrix(bpy.data.objects[target_name]))
            (result,) = self._solve(chain, goal[None], q0)
            if not result.success:
                raise _common.OperatorInputError(
                    f"{target_name!r} is out of reach: best miss {result.position_error:.3g} m,"
                    f" {math.degrees(result.orientation_error):.3g} degrees; the pose is unchanged")
            dh_rig.write_joint_values(ob, result.q)
            if self.keyframe:
                _key_joints(ob, np.array([float(scene.frame_current)]), result.q[None])
            context.view_layer.update()
            self.report({'INFO'}, f"Reached {target_name!r}: {result.position_error:.2e} m,"
                                  f" {math.degrees(result.orientation_error):.2e} degrees off")
            return {'FINISHED'}

        frames = _common.frame_range(self.frame_start, self.frame_end)
        results = self._bake(context, ob.name, target_name, chain, frames, q0)
        reached = np.array([r.success for r in results])
        if not reached.any():
            raise _common.OperatorInputError(f"{target_name!r} is out of reach on every frame; nothing was keyed")
        ob = bpy.data.objects[ob.name]
        q = np.array([r.q for r in results])
        _key_joints(ob, frames[reached], q[reached])
        worst = max(r.position_error for r, ok in zip(results, reached) if ok)
        worst_angle = max(r.orientation_error for r, ok in zip(results, reached) if ok)
        message = (f"Keyed {_common.count_noun(int(reached.sum()), 'frame')}; largest residual {worst:.2e} m,"
                   f" {math.degrees(worst_angle):.2e} degrees")
        if not reached.all():
            missed = _ranges([int(f) for f in frames[~reached]])
            self.report({'WARNING'}, f"{message}; out of reach (not keyed) on frames {missed}")
        else:
            self.report({'INFO'}, message)
        return {'FINISHED'}

    def _bake(self, context, armature_name, target_name, chain, frames, q0):
        # Nothing is keyed until every frame is solved, so a cancel here changes nothing.
        scene = context.scene
        current = scene.frame_current
        goals = np.empty((len(frames), 4, 4))
        try:
            with _common.Progress(context, 2 * len(frames)) as progress:
                for step, frame in enumerate(frames):
                    scene.frame_set(int(frame))
                    goals[step] = kinematics.target_in_base(
                        _common.world_matrix(bpy.data.objects[armature_name]),
                        _common.world_matrix(bpy.data.objects[target_name]))
                    progress.update(step)
                results = []
                for step, goal in enumerate(goals):
                    (result,) = self._solve(chain, goal[None], q0)
                    if result.success:
                        q0 = result.q
                    results.append(result)
                    progress.update(len(frames) + step)
        finally:
            scene.frame_set(current)
        return results


classes = (ANIMTOOLS_OT_dh_set_joints, ANIMTOOLS_OT_dh_solve_ik)
register, unregister = bpy.utils.register_classes_factory(classes)
