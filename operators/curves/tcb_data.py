# SPDX-License-Identifier: GPL-3.0-or-later
"""Per-key TCB and ease settings, stored on the Action so they live in the .blend.

``Action.animtools_tcb`` holds one record per F-curve that TCB was applied
to: the channel it belongs to, its rule, end condition and ease tolerance,
the settings of the keys the user set (frame, position, t, c, b and ease),
the frames of the keys AnimTools inserted to represent ease, and a signature
of the keys as last solved, so an edit can be noticed and the curve solved
again.

The per-key settings are ID-property arrays on the record, one per field
(``key_frame``, ``key_index``, ``key_tension``, ...; ``inserted_frame``), so a
whole curve is read and written at once: a collection item per key costs
one Python ``add()`` and per-item property access, seconds on a 100k-key
curve.  Files written before keep their settings in the ``keys`` and
``inserted`` collections; :func:`key_settings` and :func:`inserted_frames`
read them while no arrays exist, and storing moves them into arrays.

A record belongs to its action and is identified by ``(data_path,
array_index)``.  The slot identifier it also keeps only tells apart curves
of the same channel in different slots of one action.  It cannot be the
key: a file saved on 4.2/4.3 stores '' there and Blender 4.4+ moves such an
action's curves into a slot of its own when it loads the file, 4.2 knows no
slots at all, and renaming a slot changes its identifier.  See
:func:`pair_records`.
"""

import math
from typing import NamedTuple

import bpy
import numpy as np

from .. import _properties, compat

PARAMETERS = ("tension", "continuity", "bias", "ease_to", "ease_from")

RULE_ITEMS = [
    ('TIME_ADJUSTED', "Time Adjusted", "Keep speed continuous in time on unevenly spaced keys"),
    ('UNADJUSTED', "Unadjusted", "The book's tangents per segment, as if keys were evenly spaced"),
]
RULE_DESCRIPTION = "How the tangents treat keys that are not evenly spaced in time"
END_DESCRIPTION = "The tangent at the first and last key, which have only one neighbor"
END_ITEMS = [
    ('NATURAL', "Natural", "Zero second derivative at the first and last key"),
    ('AUTO', "Automatic (B.77)", "The book's automatic end tangent (Eq. B.77)"),
    ('PARABOLIC', "Parabolic", "The slope of the parabola through the first (last) three keys"),
]


#: Blender's rotation modes, and NONE for a curve solved on its own.
ROTATION_MODE_ITEMS = [
    ('NONE', "None", "A value curve, solved on its own"),
    ('QUATERNION', "Quaternion", "A quaternion rotation's four channels, solved as one quaternion curve"),
    ('AXIS_ANGLE', "Axis Angle", "An axis-angle rotation's four channels, solved as one quaternion curve"),
    *((order, f"{order} Euler", f"An {order} Euler rotation's three channels, solved as one quaternion curve")
      for order in ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")),
]
ROTATION_TOLERANCE_DESCRIPTION = ("Largest angle allowed between the rotation Blender plays and the exact "
                                  "quaternion TCB curve")
DEFAULT_ROTATION_TOLERANCE = math.radians(0.01)
KEY_FORMS_DESCRIPTION = ("Keep every rotation key's stored values even where the curve cannot reach them "
                         "continuously (a quaternion key stored as -q, Euler angles a whole turn away): the curve "
                         "then holds for 0.02 frame before such a key and jumps. Off: such keys are re-expressed "
                         "in the continuous form, the same rotation")


# The collections below hold the settings of files written before the arrays;
# they stay registered so such files keep every setting.
class ANIMTOOLS_PG_tcb_key(_properties.TCBProperties, _properties.EaseProperties, bpy.types.PropertyGroup):
    # No update callbacks on the parameters: the depsgraph handler notices an
    # edit through the record's signature (and Python update callbacks on
    # Action properties crash the 4.2 bpy module at exit).
    frame: bpy.props.FloatProperty(name="Frame", description="Frame of the key as last solved")
    index: bpy.props.IntProperty(name="Index", description="Position among the curve's own keys as last solved")


class ANIMTOOLS_PG_frame(bpy.types.PropertyGroup):
    frame: bpy.props.FloatProperty(name="Frame", description="Frame of a key AnimTools inserted to represent ease")


class ANIMTOOLS_PG_tcb_curve(bpy.types.PropertyGroup):
    slot: bpy.props.StringProperty(name="Slot", description="Identifier of the action slot when last solved "
                                   "('' if saved before 4.4); tells apart one channel's curves in several slots")
    data_path: bpy.props.StringProperty(name="Data Path", description="The animated property, as the F-curve names it")
    array_index: bpy.props.IntProperty(name="Index", description="The F-curve's array index (0: X, W or R)")
    rule: bpy.props.EnumProperty(name="Rule", items=RULE_ITEMS, default='TIME_ADJUSTED', description=RULE_DESCRIPTION)
    end: bpy.props.EnumProperty(name="Ends", items=END_ITEMS, default='NATURAL', description=END_DESCRIPTION)
    tolerance: bpy.props.FloatProperty(name="Tolerance", default=1e-3, soft_min=1e-7, precision=4,
                                       description="Ease tolerance: largest distance between the keys Blender plays"
                                                   " and the exact eased curve")
    keys: bpy.props.CollectionProperty(type=ANIMTOOLS_PG_tcb_key, name="TCB Keys (Old Files)",
                                       description="The keys under TCB control, as files saved before the "
                                                   "per-key arrays store them")
    inserted: bpy.props.CollectionProperty(type=ANIMTOOLS_PG_frame, name="Inserted Keys (Old Files)",
                                           description="Keys AnimTools added to represent ease, as files saved "
                                                       "before the per-key arrays store them")
    key_count: bpy.props.IntProperty(name="Keys", description="Number of the curve's own keys as last solved")
    signature: bpy.props.StringProperty(name="Signature", options={'HIDDEN'},
                                        description="Digest of the keys as last solved, to notice edits")
    max_error: bpy.props.FloatProperty(name="Ease Error", precision=4,
                                       description="Error bound achieved at the last solve (for a rotation, "
                                                   "the angle in radians Blender's playback strays by)")
    rotation_mode: bpy.props.EnumProperty(
        name="Rotation", items=ROTATION_MODE_ITEMS, default='NONE',
        description="For a channel of a rotation: the rotation mode its channels were solved in, as one curve")
    rotation_tolerance: bpy.props.FloatProperty(
        name="Rotation Tolerance", subtype='ANGLE', default=DEFAULT_ROTATION_TOLERANCE, min=1e-9, soft_min=1e-7,
        precision=4, description=ROTATION_TOLERANCE_DESCRIPTION)
    use_key_forms: bpy.props.BoolProperty(name="Keep Key Forms", default=False, description=KEY_FORMS_DESCRIPTION)


_FRAME = "key_frame"
_INDEX = "key_index"
_INSERTED = "inserted_frame"


def array_name(parameter):
    """The ID property holding ``parameter`` (one of :data:`PARAMETERS`) of every key of a record."""
    return f"key_{parameter}"


class KeySettings(NamedTuple):
    """The settings of a record's TCB keys, one entry per key, in stored order."""

    frames: np.ndarray
    indices: np.ndarray
    values: dict


def has_arrays(record):
    """True once the record keeps its per-key settings in arrays (not in an old file's collections)."""
    return _FRAME in record


def key_settings(record):
    """Every TCB key of ``record`` (frames, positions, the five values) as arrays."""
    if has_arrays(record):
        return KeySettings(np.array(record[_FRAME], dtype=np.float64), np.array(record[_INDEX], dtype=np.int64),
                           {name: np.array(record[array_name(name)], dtype=np.float64) for name in PARAMETERS})
    keys = record.keys
    fields = {name: np.empty(len(keys), dtype=np.float64) for name in ("frame", *PARAMETERS)}
    for name, buffer in fields.items():
        keys.foreach_get(name, buffer)
    indices = np.empty(len(keys), dtype=np.int32)
    keys.foreach_get("index", indices)
    return KeySettings(fields.pop("frame"), indices.astype(np.int64), fields)


def inserted_frames(record):
    """Frames of the keys AnimTools inserted to represent ease."""
    if has_arrays(record):
        return np.array(record[_INSERTED], dtype=np.float64)
    frames = np.empty(len(record.inserted), dtype=np.float64)
    record.inserted.foreach_get("frame", frames)
    return frames


def _declared_setting(name):
    """The keyword arguments ``name`` is declared with in ``_properties`` (description, soft limits)."""
    for mixin in (_properties.TCBProperties, _properties.EaseProperties):
        if name in mixin.__annotations__:
            return mixin.__annotations__[name].keywords
    raise KeyError(name)


def _replace(record, name, values, dtype):
    """Set the ID-property array ``name`` to ``values``, whatever length it had.

    Assigning a numpy array over an existing array of the same type copies
    into the old buffer without growing it (bpy 4.2-5.3): a longer array
    wrote past its end and crashed Blender later.  Deleting it first makes
    the assignment create a new one.
    """
    if name in record:
        del record[name]
    record[name] = np.ascontiguousarray(values, dtype=dtype)


def store(record, settings, inserted):
    """Keep ``settings`` (a :class:`KeySettings`) and the ``inserted`` frames in the record's arrays."""
    _replace(record, _FRAME, settings.frames, np.float64)
    _replace(record, _INDEX, settings.indices, np.int32)
    for name in PARAMETERS:
        _replace(record, array_name(name), settings.values[name], np.float64)
        # The panel's sliders draw these arrays: give them the settings' own limits and tooltip,
        # read from their one declaration (a registered class's RNA is gone after a disable).
        declared = _declared_setting(name)
        record.id_properties_ui(array_name(name)).update(
            description=declared["description"], soft_min=declared["soft_min"], soft_max=declared["soft_max"],
            precision=3)
    _replace(record, _INSERTED, inserted, np.float64)
    # Settings of an old file live on in the arrays now; two copies could disagree.
    if len(record.keys):
        record.keys.clear()
    if len(record.inserted):
        record.inserted.clear()


def parameter_label(parameter):
    """The setting's name as its slider shows it ("Ease To")."""
    return _declared_setting(parameter)["name"]


def set_key_value(record, position, name, value):
    """Set ``name`` of the record's ``position``-th TCB key, as the panel's slider does."""
    if not has_arrays(record):
        store(record, key_settings(record), inserted_frames(record))
    record[array_name(name)][position] = value


def pair_records(action):
    """Every TCB record of ``action`` with its F-curve, or None where the curve is gone.

    Records and curves pair up per channel ``(data_path, array_index)``.
    A record pairs first with the curve of its own slot; a record whose
    slot animates no such channel (saved before 4.4, made on a version
    without slots, or its slot renamed) pairs with the one curve of that
    channel left over, when exactly one record and one curve are left.
    Anything more ambiguous stays unpaired rather than guess.
    """
    curves = {}
    for identifier, fcurve in compat.action_curves(action):
        curves.setdefault((fcurve.data_path, fcurve.array_index), {})[identifier] = fcurve
    records = {}
    for record in action.animtools_tcb:
        records.setdefault((record.data_path, record.array_index), []).append(record)
    pairs = []
    for channel, group in records.items():
        by_slot = dict(curves.get(channel, {}))
        left = []
        for record in group:
            fcurve = by_slot.pop(record.slot, None)
            if fcurve is None:
                left.append(record)
            else:
                pairs.append((record, fcurve))
        if len(left) == 1 and len(by_slot) == 1:
            pairs.append((left[0], next(iter(by_slot.values()))))
        else:
            pairs.extend((record, None) for record in left)
    return pairs


def curve_record(action, fcurve, create=False):
    """The record of ``fcurve`` (an F-curve of ``action``), created on request."""
    for record, paired in pair_records(action):
        if paired == fcurve:
            return record
    if not create:
        return None
    record = action.animtools_tcb.add()
    record.slot = compat.fcurve_slot_identifier(action, fcurve)
    record.data_path, record.array_index = fcurve.data_path, fcurve.array_index
    return record


def adopt(record, action, fcurve):
    """Store the identifier of the slot ``fcurve`` is in now, so the pairing stays unique.

    Needs write access to the action (not in a panel's draw).  Without
    slots the identifier is ''; a stored one is then kept, so a file that
    visits 4.2 still knows its slots when it comes back.
    """
    identifier = compat.fcurve_slot_identifier(action, fcurve)
    if identifier and record.slot != identifier:
        record.slot = identifier


def adopt_all(action):
    """:func:`adopt` for every record of ``action`` that pairs with a curve."""
    for record, fcurve in pair_records(action):
        if fcurve is not None:
            adopt(record, action, fcurve)


classes = (ANIMTOOLS_PG_tcb_key, ANIMTOOLS_PG_frame, ANIMTOOLS_PG_tcb_curve)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.Action.animtools_tcb = bpy.props.CollectionProperty(
        type=ANIMTOOLS_PG_tcb_curve, name="TCB Curves", description="AnimTools TCB settings of this action's F-curves")


def unregister():
    del bpy.types.Action.animtools_tcb
    _unregister_classes()
