# SPDX-License-Identifier: GPL-3.0-or-later
"""Solve an F-curve's TCB keys with the core and write the result as Bezier keys.

Reading and writing go through ``foreach_get``/``foreach_set`` on every key
attribute at once, and the record's per-key settings are arrays
(:mod:`.tcb_data`), so no step runs Python once per key.  Planning (:func:`plan`) never changes Blender data, so
an operator can plan every curve first and write only when all succeeded.
"""

import contextlib
import hashlib
from typing import NamedTuple

import bpy
import numpy as np

from ...animtools import curves
from ...animtools.errors import AnimToolsError
from .. import _common, _properties
from . import tcb_data


def _enum_values(name):
    return {item.identifier: item.value for item in bpy.types.Keyframe.bl_rna.properties[name].enum_items}


HANDLE_TYPES = _enum_values("handle_left_type")
INTERPOLATIONS = _enum_values("interpolation")
KEY_TYPES = _enum_values("type")

#: Every attribute of a key that must survive a rewrite: (width, dtype).
KEY_FIELDS = {
    "co": (2, np.float32), "handle_left": (2, np.float32), "handle_right": (2, np.float32),
    "handle_left_type": (1, np.int32), "handle_right_type": (1, np.int32),
    "interpolation": (1, np.int32), "easing": (1, np.int32), "type": (1, np.int32),
    "back": (1, np.float32), "amplitude": (1, np.float32), "period": (1, np.float32),
    "select_control_point": (1, bool), "select_left_handle": (1, bool), "select_right_handle": (1, bool),
}
PARAMETERS = tcb_data.PARAMETERS
# Keys AnimTools inserted to represent ease are found by frame, to this precision.
_FRAME_MATCH = 1e-3


def read_points(fcurve):
    count = len(fcurve.keyframe_points)
    points = {}
    for name, (width, dtype) in KEY_FIELDS.items():
        buffer = np.empty(count * width, dtype=dtype)
        fcurve.keyframe_points.foreach_get(name, buffer)
        points[name] = buffer.reshape(count, width) if width > 1 else buffer
    return points


def read_frames_and_values(fcurve):
    """The keys' ``co`` alone, (n, 2) float32: all a signature needs."""
    co = np.empty(2 * len(fcurve.keyframe_points), dtype=np.float32)
    fcurve.keyframe_points.foreach_get("co", co)
    return co.reshape(-1, 2)


def write_points(fcurve, points):
    keys = fcurve.keyframe_points
    # Every stored attribute is written below, so keys of the same count are overwritten in place.
    if len(keys) != len(points["co"]):
        keys.clear()
        keys.add(len(points["co"]))
    for name, (_, dtype) in KEY_FIELDS.items():
        keys.foreach_set(name, np.ascontiguousarray(points[name], dtype=dtype).reshape(-1))
    fcurve.update()


# Marks a signature of array settings; one without it is an old file's (legacy_signature).
_SIGNATURE_PREFIX = "2:"


def signature(co, record):
    """A digest of the keys' frames and values (``co``, (n, 2)) and the record's settings, to notice edits."""
    digest = hashlib.sha1(np.ascontiguousarray(co, dtype=np.float32).tobytes())
    digest.update(repr((record.rule, record.end, record.tolerance)).encode())
    if record.rotation_mode != 'NONE':
        digest.update(repr((record.rotation_mode, record.rotation_tolerance)).encode())
    settings = tcb_data.key_settings(record)
    digest.update(np.ascontiguousarray(settings.indices, dtype=np.int64).tobytes())
    for name in PARAMETERS:
        digest.update(np.ascontiguousarray(settings.values[name], dtype=np.float64).tobytes())
    return _SIGNATURE_PREFIX + digest.hexdigest()


def legacy_signature(co, record):
    """The signature files saved before the per-key arrays hold, from the record's old ``keys`` collection."""
    digest = hashlib.sha1(np.ascontiguousarray(co, dtype=np.float32).tobytes())
    settings = [record.rule, record.end, record.tolerance]
    settings += [(key.index, *(getattr(key, name) for name in PARAMETERS)) for key in record.keys]
    digest.update(repr(settings).encode())
    return digest.hexdigest()


def upgrade(record, fcurve):
    """Move an old file's per-key collections into arrays, keeping its signature valid where it was.

    A record whose keys were not edited since its last solve then needs no
    solve, and one that was (by a version without the handler) still gets one.
    """
    if tcb_data.has_arrays(record):
        return
    co = read_frames_and_values(fcurve)
    was_current = record.signature == legacy_signature(co, record)
    tcb_data.store(record, tcb_data.key_settings(record), tcb_data.inserted_frames(record))
    if was_current:
        record.signature = signature(co, record)


class ActiveKey(NamedTuple):
    """The panel's key: its position among the record's TCB keys, its frame and its position on the curve."""

    position: int
    frame: float
    index: int


class Parameters(NamedTuple):
    """Per user key: whether it is a TCB key, and its five values."""

    is_tcb: np.ndarray
    values: dict


class Plan(NamedTuple):
    points: dict
    user_frames: np.ndarray
    is_tcb: np.ndarray
    values: dict
    inserted_frames: np.ndarray
    max_error: float


def owner_of(fcurve):
    """The action holding ``fcurve``."""
    action = fcurve.id_data
    if not isinstance(action, bpy.types.Action):
        raise AnimToolsError(f"{describe(fcurve)} is not part of an action")
    return action


def record_for(fcurve):
    """The stored TCB record of ``fcurve``, or None (always for a driver's F-curve)."""
    if not isinstance(fcurve.id_data, bpy.types.Action):
        return None
    return tcb_data.curve_record(fcurve.id_data, fcurve)


def active_key(fcurve, record, frame):
    """The record's key (an :class:`ActiveKey`) for the selected key nearest ``frame``, or None."""
    if record is None:
        return None
    settings = tcb_data.key_settings(record)
    if not len(settings.indices):
        return None
    points = read_points(fcurve)
    own = ~split_inserted(points, record)
    selected = points["select_control_point"][own]
    frames = points["co"][own, 0]
    if not selected.any():
        return None
    candidates = np.flatnonzero(selected)
    nearest = candidates[np.argmin(np.abs(frames[candidates] - frame))]
    matches = np.flatnonzero((settings.indices == nearest)
                             & (np.abs(settings.frames - frames[nearest]) <= _FRAME_MATCH))
    if not len(matches):
        return None
    position = int(matches[0])
    return ActiveKey(position, float(settings.frames[position]), int(nearest))


def describe(fcurve):
    return f"{fcurve.data_path}[{fcurve.array_index}]"


def split_inserted(points, record):
    """Mask of keys that AnimTools inserted for ease (and may replace)."""
    frames = points["co"][:, 0].astype(np.float64)
    inserted = np.sort(tcb_data.inserted_frames(record)) if record is not None else np.zeros(0)
    generated = points["type"] == KEY_TYPES['GENERATED']
    if not len(inserted):
        return np.zeros(len(frames), dtype=bool)
    # The nearest inserted frame is one of the two around each key's frame.
    after = np.clip(np.searchsorted(inserted, frames), 0, len(inserted) - 1)
    before = np.maximum(after - 1, 0)
    distance = np.minimum(np.abs(frames - inserted[before]), np.abs(frames - inserted[after]))
    return (distance <= _FRAME_MATCH) & generated


def stored_parameters(record, user_frames):
    """The record's TCB keys matched to the curve's current user keys.

    With as many keys as at the last solve they match by position, so
    moved keys keep their settings; otherwise by frame.
    """
    count = len(user_frames)
    is_tcb = np.zeros(count, dtype=bool)
    values = {name: np.zeros(count) for name in PARAMETERS}
    if record is None:
        return Parameters(is_tcb, values)
    stored = tcb_data.key_settings(record)
    if not len(stored.indices) or not count:
        return Parameters(is_tcb, values)
    if record.key_count == count:
        found = (stored.indices >= 0) & (stored.indices < count)
        index = stored.indices[found]
    else:
        index, found = _nearest_frames(user_frames, stored.frames)
    is_tcb[index] = True
    for name in PARAMETERS:
        values[name][index] = stored.values[name][found]
    return Parameters(is_tcb, values)


def _nearest_frames(user_frames, stored_frames):
    """For each stored frame the user key nearest it, and whether that one is within the match precision.

    ``user_frames`` are sorted (an F-curve's keys are), so the nearest is one
    of the two around each stored frame.
    """
    after = np.clip(np.searchsorted(user_frames, stored_frames), 0, len(user_frames) - 1)
    before = np.maximum(after - 1, 0)
    nearer_before = np.abs(user_frames[before] - stored_frames) <= np.abs(user_frames[after] - stored_frames)
    index = np.where(nearer_before, before, after)
    found = np.abs(user_frames[index] - stored_frames) <= _FRAME_MATCH
    return index[found], found


def check_parameters(fcurve, frames, is_tcb, settings):
    """Refuse values outside their range, naming the key by its frame.

    The core refuses them too, but can only say which position; stored
    values set from a script reach here without any other check.
    """
    for name, (low, high) in _properties.TCB_LIMITS.items():
        values = settings[name]
        outside = is_tcb & ~((values >= low) & (values <= high))
        if outside.any():
            first = int(np.flatnonzero(outside)[0])
            raise AnimToolsError(f"{describe(fcurve)}: the key at frame {frames[first]:g}: "
                                 f"{name} must lie in [{low:g}, {high:g}], got {values[first]:g}")


def plan(fcurve, record, parameters=None, rule=None, end=None, tolerance=None):
    """Work out the new keys of ``fcurve``; raises AnimToolsError, changes nothing.

    ``parameters`` (from :func:`stored_parameters`, possibly edited) default
    to the record's; ``rule``, ``end`` and ``tolerance`` to the record's.
    """
    points = read_points(fcurve)
    inserted = split_inserted(points, record)
    user = {name: array[~inserted] for name, array in points.items()}
    frames = user["co"][:, 0].astype(np.float64)
    values = user["co"][:, 1].astype(np.float64)
    if len(frames) < 2:
        raise AnimToolsError(f"{describe(fcurve)} has {_common.count_noun(len(frames), 'key')}; TCB needs at least 2")
    if parameters is None:
        parameters = stored_parameters(record, frames)
    rule = rule or (record.rule if record else 'TIME_ADJUSTED')
    end = end or (record.end if record else 'NATURAL')
    tolerance = tolerance or (record.tolerance if record else 1e-3)
    is_tcb = parameters.is_tcb
    settings = parameters.values
    check_parameters(fcurve, frames, is_tcb, settings)
    # Ease needs a TCB key at both ends of its segment.
    both = np.concatenate([is_tcb[:-1] & is_tcb[1:], [False]])
    ease_from = np.where(both, settings["ease_from"], 0.0)
    ease_to = np.where(np.concatenate([[False], both[:-1]]), settings["ease_to"], 0.0)
    try:
        eased = curves.eased_kochanek_bartels(frames, values, settings["tension"], settings["continuity"],
                                              settings["bias"], ease_to, ease_from,
                                              rule=_common.core_name(rule), end=_common.core_name(end))
        fit = curves.fit_cubics(eased, tolerance)
    except AnimToolsError as error:
        raise AnimToolsError(f"{describe(fcurve)}: {error}") from None
    left, right = curves.fcurve_handles(fit.spline)
    knot_is_user = np.isin(fit.spline.knots, frames)
    user_knot = np.flatnonzero(knot_is_user)
    new_knot = np.flatnonzero(~knot_is_user)

    user["handle_left"] = np.where(is_tcb[:, None], left[user_knot], user["handle_left"])
    user["handle_right"] = np.where(is_tcb[:, None], right[user_knot], user["handle_right"])
    for name in ("handle_left_type", "handle_right_type"):
        user[name] = np.where(is_tcb, HANDLE_TYPES['FREE'], user[name])
    user["interpolation"] = np.where(is_tcb, INTERPOLATIONS['BEZIER'], user["interpolation"])

    count = len(new_knot)
    added = {name: np.zeros((count, width) if width > 1 else count, dtype=dtype)
             for name, (width, dtype) in KEY_FIELDS.items()}
    added["co"] = np.stack([fit.spline.knots[new_knot], fit.spline.evaluate(fit.spline.knots[new_knot])], axis=1)
    added["handle_left"], added["handle_right"] = left[new_knot], right[new_knot]
    added["handle_left_type"][:] = added["handle_right_type"][:] = HANDLE_TYPES['FREE']
    added["interpolation"][:] = INTERPOLATIONS['BEZIER']
    added["type"][:] = KEY_TYPES['GENERATED']
    order = np.argsort(np.concatenate([frames, fit.spline.knots[new_knot]]), kind="stable")
    merged = {name: np.concatenate([user[name], added[name]])[order] for name in KEY_FIELDS}
    return Plan(merged, frames, is_tcb, settings, fit.spline.knots[new_knot], fit.max_error)


_solving = False


def is_solving():
    """True while AnimTools writes keys and records (its own edits must not trigger a re-solve)."""
    return _solving


@contextlib.contextmanager
def solving_now():
    """While AnimTools writes keys and records, edits it causes must not trigger a re-solve."""
    global _solving
    previous, _solving = _solving, True
    try:
        yield
    finally:
        _solving = previous


def apply(fcurve, record, result, rule=None, end=None, tolerance=None):
    """Write a plan's keys and remember its settings in ``record``."""
    with solving_now():
        write_points(fcurve, result.points)
        if rule:
            record.rule = rule
        if end:
            record.end = end
        if tolerance:
            record.tolerance = tolerance
        chosen = np.flatnonzero(result.is_tcb)
        settings = tcb_data.KeySettings(result.user_frames[chosen], chosen,
                                        {name: np.asarray(result.values[name])[chosen] for name in PARAMETERS})
        tcb_data.store(record, settings, result.inserted_frames)
        record.key_count = len(result.user_frames)
        record.max_error = result.max_error
        record.signature = signature(read_frames_and_values(fcurve), record)
