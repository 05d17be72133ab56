# SPDX-License-Identifier: GPL-3.0-or-later
"""Per-key TCB and ease settings, stored on the Action so they live in the .blend.

``Action.animtools_tcb`` holds one record per F-curve that TCB was applied
to: the slot and channel it belongs to, its rule, end condition and ease
tolerance, one entry per key the user set (frame plus t, c, b and ease),
the frames of the keys AnimTools inserted to represent ease, and a
signature of the keys as last solved, so an edit can be noticed and the
curve solved again.
"""

import bpy

RULE_ITEMS = [
    ('time_adjusted', "Time Adjusted", "Keep speed continuous in time on unevenly spaced keys"),
    ('unadjusted', "Unadjusted", "The book's tangents per segment, as if keys were evenly spaced"),
]
END_ITEMS = [
    ('natural', "Natural", "Zero second derivative at the first and last key"),
    ('auto', "Automatic (B.77)", "The book's automatic end tangent (Eq. B.77)"),
    ('parabolic', "Parabolic", "The slope of the parabola through the first (last) three keys"),
]


def _parameter(name, description, low, high):
    # Soft limits only: out-of-range values from scripts reach the core,
    # which rejects them with a message instead of clamping silently.  No
    # update callback: the depsgraph handler notices the edit through the
    # record's signature (and Python update callbacks on Action properties
    # crash the 4.2 bpy module at exit).
    return bpy.props.FloatProperty(name=name, description=description, default=0.0, soft_min=low, soft_max=high)


class ANIMTOOLS_PG_tcb_key(bpy.types.PropertyGroup):
    frame: bpy.props.FloatProperty(name="Frame", description="Frame of the key as last solved")
    index: bpy.props.IntProperty(name="Index", description="Position among the curve's own keys as last solved")
    tension: _parameter("Tension", "Tightness at the key: 1 flattens it, -1 overshoots (Eq. B.85)", -1.0, 1.0)
    continuity: _parameter("Continuity", "0 is smooth; other values make a corner (Eq. B.86)", -1.0, 1.0)
    bias: _parameter("Bias", "Lean of the tangent to the previous (-1) or next (+1) key (Eq. B.87)", -1.0, 1.0)
    ease_to: _parameter("Ease To", "Slow down into this key (0: none, 1: the whole segment)", 0.0, 1.0)
    ease_from: _parameter("Ease From", "Speed up out of this key (0: none, 1: the whole segment)", 0.0, 1.0)


class ANIMTOOLS_PG_frame(bpy.types.PropertyGroup):
    frame: bpy.props.FloatProperty(name="Frame")


class ANIMTOOLS_PG_tcb_curve(bpy.types.PropertyGroup):
    slot: bpy.props.StringProperty(name="Slot", description="Identifier of the action slot ('' before 4.4)")
    data_path: bpy.props.StringProperty(name="Data Path")
    array_index: bpy.props.IntProperty(name="Index")
    rule: bpy.props.EnumProperty(name="Rule", items=RULE_ITEMS, default='time_adjusted')
    end: bpy.props.EnumProperty(name="Ends", items=END_ITEMS, default='natural')
    tolerance: bpy.props.FloatProperty(name="Ease Tolerance", default=1e-3, min=1e-7,
                                       description="Largest distance between the keys Blender plays and the exact eased curve")
    keys: bpy.props.CollectionProperty(type=ANIMTOOLS_PG_tcb_key)
    inserted: bpy.props.CollectionProperty(type=ANIMTOOLS_PG_frame)
    key_count: bpy.props.IntProperty(name="Keys", description="Number of the curve's own keys as last solved")
    signature: bpy.props.StringProperty(name="Signature", options={'HIDDEN'})
    max_error: bpy.props.FloatProperty(name="Ease Error", description="Error bound achieved at the last solve")


def curve_record(action, slot, data_path, array_index, create=False):
    """The record of one F-curve on ``action``, created on request."""
    for record in action.animtools_tcb:
        if (record.slot, record.data_path, record.array_index) == (slot, data_path, array_index):
            return record
    if not create:
        return None
    record = action.animtools_tcb.add()
    record.slot, record.data_path, record.array_index = slot, data_path, array_index
    return record


classes = (ANIMTOOLS_PG_tcb_key, ANIMTOOLS_PG_frame, ANIMTOOLS_PG_tcb_curve)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.Action.animtools_tcb = bpy.props.CollectionProperty(type=ANIMTOOLS_PG_tcb_curve)


def unregister():
    del bpy.types.Action.animtools_tcb
    _unregister_classes()
