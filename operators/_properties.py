# SPDX-License-Identifier: GPL-3.0-or-later
"""The shared operator settings, declared once (the vocabulary is in CONTRIBUTING.md).

Operators and property groups take these as mixins, so a setting that means
the same thing everywhere has one name, one tooltip and one range.  An
operator may re-declare a property to say something more specific in its
tooltip (``objects`` of a mesh-only operator says "mesh names").
"""

import bpy

#: Soft ranges of the Kochanek-Bartels parameters (Eqs. B.85-B.87) and of ease.
#: Soft only: a script's out-of-range value is refused by the core, naming the
#: key, instead of being clamped silently.
TCB_LIMITS = {"tension": (-1.0, 1.0), "continuity": (-1.0, 1.0), "bias": (-1.0, 1.0),
              "ease_to": (0.0, 1.0), "ease_from": (0.0, 1.0)}


def _tcb(name, description):
    low, high = TCB_LIMITS[name.lower().replace(" ", "_")]
    return bpy.props.FloatProperty(name=name, description=description, default=0.0, soft_min=low, soft_max=high)


class TCBProperties:
    """Tension, continuity and bias of a Kochanek-Bartels key or spline (B.5.11)."""

    tension: _tcb("Tension", "Tightness at the key: 1 flattens it, -1 overshoots (Eq. B.85)")
    continuity: _tcb("Continuity", "0 is smooth; other values make a corner (Eq. B.86)")
    bias: _tcb("Bias", "Lean of the tangent to the previous (-1) or next (+1) key (Eq. B.87)")


class EaseProperties:
    """Ease into and out of a key (B.5.11's ease, fitted with extra keys)."""

    ease_to: _tcb("Ease To", "Slow down into the key (0: none, 1: the whole segment)")
    ease_from: _tcb("Ease From", "Speed up out of the key (0: none, 1: the whole segment)")


def frame_range(end, start=1):
    """A mixin with ``frame_start`` and ``frame_end`` (inclusive), defaulting to ``start``..``end``."""

    class FrameRangeProperties:
        frame_start: bpy.props.IntProperty(name="Start", default=start, description="First frame of the range")
        frame_end: bpy.props.IntProperty(name="End", default=end, description="Last frame of the range")

    return FrameRangeProperties


class ObjectsProperty:
    """``objects``: what the operator acts on, by name; empty acts on the selection."""

    objects: bpy.props.StringProperty(
        name="Objects",
        description="Comma-separated object names (empty: the selection); quote a name holding a comma: \"Rock, big\"")


class ArmatureProperty:
    """``armature``: the armature whose DH table the operator uses; empty uses the active object."""

    armature: bpy.props.StringProperty(name="Armature",
                                       description="Armature with the DH table (empty: the active object)")
