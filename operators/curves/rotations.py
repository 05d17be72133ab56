# SPDX-License-Identifier: GPL-3.0-or-later
"""A rotation's F-curves solved together as one quaternion TCB curve (B.3.4, Eq. B.88 on quaternions).

The channels of ``rotation_quaternion``, ``rotation_euler`` or
``rotation_axis_angle`` of an object or a pose bone form a group: their
user keys become rotations, the core's :func:`~animtools.curves.fit_rotation_keys`
runs the quaternion spline through them and returns per-channel Bezier keys
within an angular tolerance, and every channel is written with the same
frames.  Each channel keeps its own TCB record (so pairing, undo and the
panel work as for value curves); the records of a group hold the same
settings and name the group's rotation mode.
"""

import math
import re
from typing import NamedTuple

import bpy
import numpy as np

from ...animtools import curves
from ...animtools.maths import quaternions
from ...animtools.errors import AnimToolsError
from .. import _common, compat
from . import channels, tcb_data, tcb_solve

#: Rotation properties, their channel counts and the rotation modes that play them back.
_FAMILIES = {
    "rotation_quaternion": (4, ('QUATERNION',)),
    "rotation_axis_angle": (4, ('AXIS_ANGLE',)),
    "rotation_euler": (3, ('XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX')),
}
_ROTATION_PATH = re.compile(r'^((?:pose\.bones\["(?:[^"\\]|\\.)*"\]\.)?)(rotation_quaternion|rotation_euler|'
                            r'rotation_axis_angle)$')
_BONE = re.compile(r'^pose\.bones\["((?:[^"\\]|\\.)*)"\]\.$')
_MODE_LABELS = {item[0]: item[1] for item in tcb_data.ROTATION_MODE_ITEMS}


def split_path(data_path):
    """``(prefix, property)`` of a rotation channel's data path ('' or ``pose.bones["B"].``), or None."""
    match = _ROTATION_PATH.match(data_path)
    return (match.group(1), match.group(2)) if match else None


def is_rotation(fcurve):
    return split_path(fcurve.data_path) is not None


class Group(NamedTuple):
    """One rotation: its action, slot and data path, and its channels' F-curves by array index."""

    action: bpy.types.Action
    slot: str
    data_path: str
    fcurves: tuple

    @property
    def width(self):
        return _FAMILIES[split_path(self.data_path)[1]][0]


def group_of(fcurve):
    """The rotation group ``fcurve`` is a channel of (None for a value curve)."""
    if not is_rotation(fcurve):
        return None
    action = tcb_solve.owner_of(fcurve)
    slot = compat.fcurve_slot_identifier(action, fcurve)
    width = _FAMILIES[split_path(fcurve.data_path)[1]][0]
    found = [compat.find_action_fcurve(action, slot, fcurve.data_path, index) for index in range(width)]
    return Group(action, slot, fcurve.data_path, tuple(found))


def group_key(group):
    return (group.action.name_full, group.slot, group.data_path)


def describe(group):
    """"Cube: Quaternion Rotation" or "Cube: Bone: Quaternion Rotation", for messages."""
    present = next((fcurve for fcurve in group.fcurves if fcurve is not None), None)
    label = channels.channel_label(present) if present is not None else group.data_path
    # The channel's letter names one channel, not the rotation.
    label = re.sub(r'(^|: )[WXYZ] ', r'\1', label)
    owner = _owner(group)
    return f"{owner[0].name}: {label}" if owner else f"{group.action.name}: {label}"


def _owner(group):
    """(object, the object or pose bone whose rotation the group animates), or None if no object uses it."""
    prefix, _ = split_path(group.data_path)
    bone = _BONE.match(prefix)
    for ob in bpy.data.objects:
        if compat.assigned_action(ob) != group.action:
            continue
        if group.slot and compat.slot_identifier(ob) not in ("", group.slot):
            continue
        if bone is None:
            return ob, ob
        name = bone.group(1).replace('\\"', '"').replace("\\\\", "\\")
        pose_bone = ob.pose.bones.get(name) if ob.pose else None
        if pose_bone is not None:
            return ob, pose_bone
    return None


def _user_keys(fcurve, record):
    points = tcb_solve.read_points(fcurve)
    own = ~tcb_solve.split_inserted(points, record)
    return points, own


def rotation_mode(group, records):
    """The group's Blender rotation mode, refusing channels Blender does not play back.

    The mode is the owner's ``rotation_mode`` (for Euler, its order); with no
    owner, the mode last solved in; with neither, the property's own (XYZ for
    Euler).
    """
    prefix, name = split_path(group.data_path)
    width, modes = _FAMILIES[name]
    present = [fcurve for fcurve in group.fcurves if fcurve is not None]
    if len(present) < width:
        labels = ", ".join(channels.channel_label(fcurve) for fcurve in present)
        raise AnimToolsError(
            f"{describe(group)} is keyed on {len(present)} of its {width} channels ({labels}); "
            f"a rotation needs keys on every channel (Insert Keyframe > Rotation)")
    for other, (_, other_modes) in _FAMILIES.items():
        if other == name:
            continue
        for index in range(_FAMILIES[other][0]):
            fcurve = compat.find_action_fcurve(group.action, group.slot, prefix + other, index)
            if fcurve is not None and len(fcurve.keyframe_points):
                raise AnimToolsError(
                    f"{describe(group)}: the rotation mode changed between keys, so there are keys on "
                    f"{channels.channel_label(fcurve)} too; keep the keys of one rotation mode (delete the others, "
                    f"or convert them by keying the rotation again in one mode)")
    mode_curve = compat.find_action_fcurve(group.action, group.slot, prefix + "rotation_mode", 0)
    if mode_curve is not None and len(mode_curve.keyframe_points) > 1:
        values = np.empty(2 * len(mode_curve.keyframe_points), dtype=np.float32)
        mode_curve.keyframe_points.foreach_get("co", values)
        if len(np.unique(values[1::2])) > 1:
            raise AnimToolsError(f"{describe(group)}: the Rotation Mode is keyed and changes between keys; "
                                 f"one quaternion curve needs one rotation mode")
    owner = _owner(group)
    if owner is not None:
        mode = owner[1].rotation_mode
        if mode not in modes:
            raise AnimToolsError(
                f"{describe(group)} is keyed, but {owner[1].name}'s Rotation Mode is {_MODE_LABELS[mode]}, "
                f"so Blender does not play these keys; set the Rotation Mode to "
                f"{'an Euler order' if len(modes) > 1 else _MODE_LABELS[modes[0]]} "
                f"or key the rotation in {_MODE_LABELS[mode]}")
        return mode
    stored = {record.rotation_mode for record in records if record is not None} - {'NONE'}
    if len(stored) == 1 and next(iter(stored)) in modes:
        return next(iter(stored))
    return modes[0]


class RotationPlan(NamedTuple):
    group: Group
    mode: str
    points: list
    user_frames: np.ndarray
    values: dict
    inserted_frames: np.ndarray
    keys: curves.RotationKeys
    reexpressed: int


def _user_frames(group, records, frames_from):
    """The rotation's user keys: one frame list for every channel, and each channel's user points."""
    read = [_user_keys(fcurve, record) for fcurve, record in zip(group.fcurves, records)]
    frames = [points["co"][own, 0].astype(np.float64) for points, own in read]
    if all(np.array_equal(frames[0], other) for other in frames[1:]):
        return frames[0], read
    if frames_from is not None and len({len(other) for other in frames}) == 1:
        # One channel's key was moved in time (the Graph Editor moves one curve's keys): the rotation key moves.
        return frames[frames_from], read
    counts = ", ".join(f"{channels.channel_label(fcurve)} {_common.count_noun(len(f), 'key')}"
                       for fcurve, f in zip(group.fcurves, frames))
    raise AnimToolsError(f"{describe(group)}: its channels are keyed on different frames ({counts}); "
                         f"a rotation key needs all its channels keyed on the same frame")


def plan(group, records, new_settings=None, rule=None, tolerance=None, frames_from=None, source=None,
         keep_forms=None):
    """Work out every channel's new keys; raises AnimToolsError, changes nothing; None if no key is chosen.

    ``records`` are the channels' TCB records (None where a channel has
    none yet); ``source`` is the index of the record whose settings the
    whole rotation takes (default the first that has settings).
    ``new_settings``, ``(selected_only, {parameter: value})``, gives the
    chosen keys (those selected on any channel, or all) new settings.
    ``frames_from`` names the channel whose frames win when one channel's
    keys were moved in time.
    """
    mode = rotation_mode(group, records)
    frames, read = _user_frames(group, records, frames_from)
    if len(frames) < 2:
        raise AnimToolsError(f"{describe(group)} has {_common.count_noun(len(frames), 'key')}; TCB needs at least 2")
    values = np.column_stack([points["co"][own, 1].astype(np.float64) for points, own in read])
    bad = ~np.all(np.isfinite(values), axis=1)
    if bad.any():
        raise AnimToolsError(f"{describe(group)}: the key at frame {frames[np.flatnonzero(bad)[0]]:g} "
                             f"is not a finite number")
    if source is None:
        source = next((index for index, record in enumerate(records)
                       if record is not None and len(tcb_data.key_settings(record).indices)), 0)
    record = records[source]
    parameters = tcb_solve.stored_parameters(record, frames)
    if new_settings is not None:
        selected_only, chosen_values = new_settings
        chosen = (np.any([points["select_control_point"][own] for points, own in read], axis=0) if selected_only
                  else np.ones(len(frames), dtype=bool))
        if not chosen.any():
            return None
        for name, value in chosen_values.items():
            parameters.values[name][chosen] = value
    rule = rule or (record.rule if record else 'TIME_ADJUSTED')
    tolerance = tolerance or (record.rotation_tolerance if record else tcb_data.DEFAULT_ROTATION_TOLERANCE)
    if keep_forms is None:
        keep_forms = bool(record.use_key_forms) if record else False
    # Every key of a rotation is a TCB key: one quaternion curve cannot mix with per-channel Bezier keys.
    is_tcb = np.ones(len(frames), dtype=bool)
    settings = parameters.values
    tcb_solve.check_parameters(group.fcurves[0], frames, is_tcb, settings)
    try:
        keys = curves.fit_rotation_keys(frames, values, _common.core_name(mode), settings["tension"],
                                        settings["continuity"], settings["bias"], settings["ease_to"],
                                        settings["ease_from"], rule=_common.core_name(rule), tolerance=tolerance,
                                        keep_forms=keep_forms)
    except AnimToolsError as error:
        raise AnimToolsError(f"{describe(group)}: {error}") from None
    channel_points = [_channel_points(points, own, keys, index) for index, (points, own) in enumerate(read)]
    stored = np.column_stack([points["co"][own, 1] for points, own in read])
    reexpressed = int(np.count_nonzero(np.any(np.float32(keys.values[keys.is_user]) != stored, axis=1)))
    return RotationPlan(group, mode, channel_points, frames, settings, keys.frames[~keys.is_user], keys, reexpressed)


def _channel_points(points, own, keys, channel):
    """One channel's keys: its user keys with new handles, and the generated keys, in frame order."""
    fields = tcb_solve.KEY_FIELDS
    user = {name: array[own].copy() for name, array in points.items()}
    count = len(keys.frames)
    merged = {name: np.zeros((count, width) if width > 1 else count, dtype=dtype)
              for name, (width, dtype) in fields.items()}
    for name in fields:
        merged[name][keys.is_user] = user[name]
    merged["co"][:, 0] = keys.frames
    # User keys keep their values, unless re-expressed in the continuous form (the same rotation).
    merged["co"][:, 1] = keys.values[:, channel]
    merged["handle_left"] = np.column_stack((keys.left_frames, keys.left_values[:, channel]))
    merged["handle_right"] = np.column_stack((keys.right_frames, keys.right_values[:, channel]))
    merged["handle_left_type"][:] = merged["handle_right_type"][:] = tcb_solve.HANDLE_TYPES['FREE']
    merged["interpolation"] = np.where(keys.holds, tcb_solve.INTERPOLATIONS['CONSTANT'],
                                       tcb_solve.INTERPOLATIONS['BEZIER'])
    merged["type"][~keys.is_user] = tcb_solve.KEY_TYPES['GENERATED']
    return merged


def played_error(plan_result, samples_per_piece=3):
    """The largest angle between Blender's own evaluation of the written channels and the exact curve.

    Samples every piece between two keys at interior points, through
    ``FCurve.evaluate`` on each channel, then the rotation mode's
    playback (normalised quaternion or axis, composed Euler angles).
    """
    frames = plan_result.keys.frames
    u = np.arange(1, samples_per_piece + 1) / (samples_per_piece + 1)
    t = (frames[:-1, None] + np.diff(frames)[:, None] * u).reshape(-1)
    values = np.column_stack([[fcurve.evaluate(frame) for frame in t.tolist()]
                              for fcurve in plan_result.group.fcurves])
    played = curves.channel_rotations(values, _common.core_name(plan_result.mode))
    return float(quaternions.angle_between(played, plan_result.keys.exact(t)).max())


def apply(plan_result, records, rule=None, tolerance=None, keep_forms=None):
    """Write every channel's keys and store the same settings in each channel's record; returns the records."""
    group = plan_result.group
    stored = []
    with tcb_solve.solving_now():
        for fcurve, points in zip(group.fcurves, plan_result.points):
            tcb_solve.write_points(fcurve, points)
        bound = played_error(plan_result)
        if any(record is None for record in records):
            # Adding to the records' collection moves its items: references held to them would dangle.
            for fcurve, record in zip(group.fcurves, records):
                if record is None:
                    tcb_data.curve_record(group.action, fcurve, create=True)
            records = records_of(group)
        for fcurve, record in zip(group.fcurves, records):
            if group.action.library is None:
                tcb_data.adopt(record, group.action, fcurve)
            if rule:
                record.rule = rule
            if tolerance:
                record.rotation_tolerance = tolerance
            if keep_forms is not None:
                record.use_key_forms = keep_forms
            record.rotation_mode = plan_result.mode
            count = len(plan_result.user_frames)
            settings = tcb_data.KeySettings(plan_result.user_frames, np.arange(count),
                                            {name: np.asarray(plan_result.values[name]) for name in tcb_data.PARAMETERS})
            tcb_data.store(record, settings, plan_result.inserted_frames)
            record.key_count = count
            record.max_error = bound
            record.signature = tcb_solve.signature(tcb_solve.read_frames_and_values(fcurve), record)
            stored.append(record)
    return stored


def records_of(group):
    return [tcb_data.curve_record(group.action, fcurve) if fcurve is not None else None for fcurve in group.fcurves]


def degrees(angle):
    """An angle for a report: "0.0098°"."""
    return f"{math.degrees(angle):.2g}\N{DEGREE SIGN}"
