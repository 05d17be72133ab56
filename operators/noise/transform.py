# SPDX-License-Identifier: GPL-3.0-or-later
"""Bake noise wobble onto objects' location, rotation and scale keys (B.6), per object its own motion."""

import math

import bpy
import numpy as np

from ...animtools import noise
from .. import _common, _keyframes, compat
from .settings import NoiseProperties, settings_of

CHANNELS = (("location", "location"), ("rotation", "rotation_euler"), ("scale", "scale"))


def _base_values(ob, data_path, frames):
    """The channel's value per frame before the wobble: its F-curves where animated, else its value.

    A NaN or infinite value (Blender stores inf as +-FLT_MAX) would be keyed
    as it is, so it is refused by object and channel.
    """
    current = np.array(getattr(ob, data_path), dtype=np.float64)
    base = np.tile(current, (len(frames), 1))
    for index in range(3):
        fcurve = compat.find_fcurve(ob, data_path, index)
        if fcurve is not None and len(fcurve.keyframe_points):
            base[:, index] = [fcurve.evaluate(float(frame)) for frame in frames]
    bad = ~(np.abs(base) < _common.FLOAT32_MAX)
    if bad.any():
        frame, index = np.argwhere(bad)[0]
        what = "a NaN" if np.isnan(base[frame, index]) else "an infinite"
        raise _common.OperatorInputError(
            f"{ob.name!r} has {what} {data_path}[{index}] at frame {frames[frame]:g}; fix it before keying noise")
    return base


class ANIMTOOLS_OT_bake_noise_transform(NoiseProperties, bpy.types.Operator):
    """Key noise on the selected objects' transforms; each object follows its own part of the field (B.6)"""

    bl_idname = "animtools.bake_noise_transform"
    bl_label = "Bake Noise to Transforms"
    bl_options = {'REGISTER', 'UNDO'}
    reference = "B.6"

    objects: bpy.props.StringProperty(
        name="Objects", description='Comma-separated names, "in quotes" where a name has a comma or edge spaces'
                                    " (empty: selection)")
    # Soft limits only: a negative amplitude from a script is refused, not clamped to "leave alone".
    location: bpy.props.FloatProperty(name="Location", default=0.1, soft_min=0.0, subtype='DISTANCE',
                                      description="Largest location offset (0: leave location alone)")
    rotation: bpy.props.FloatProperty(name="Rotation", default=math.radians(5.0), soft_min=0.0, subtype='ANGLE',
                                      description="Largest rotation offset per Euler axis (0: leave rotation alone)")
    scale: bpy.props.FloatProperty(name="Scale", default=0.0, soft_min=0.0, precision=3,
                                   description="Largest scale offset, as a factor (0: leave scale alone)")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        objects = _common.resolve_objects(context, self.objects)
        if not objects:
            raise _common.OperatorInputError("Select (or name) the objects to wobble")
        # Every channel not exactly 0 goes to the core, so a negative or NaN amplitude is refused there.
        amplitudes = {name: _common.as_given(getattr(self, name)) for name, _ in CHANNELS if getattr(self, name) != 0}
        if not amplitudes:
            raise _common.OperatorInputError("Give at least one channel (location, rotation, scale) an amplitude")
        settings = settings_of(self)
        for ob in objects:
            _common.check_editable(ob)
            for name, path in CHANNELS:
                if name in amplitudes:
                    _common.check_unlocked(ob, path)
            if "rotation" in amplitudes and ob.rotation_mode not in {'XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX'}:
                raise _common.OperatorInputError(
                    f"{ob.name!r} rotates by {ob.rotation_mode}; noise is keyed on Euler channels")
        frames = _common.frame_range(self.frame_start, self.frame_end)
        wobble = noise.transform_noise(settings, [ob.name for ob in objects], frames, amplitudes)
        bases = {(ob.name, path): _base_values(ob, path, frames)
                 for ob in objects for name, path in CHANNELS if name in amplitudes}
        for i, ob in enumerate(objects):
            for name, path in CHANNELS:
                if name not in amplitudes:
                    continue
                values = bases[(ob.name, path)] + wobble[name][i]
                for index in range(3):
                    fcurve = compat.ensure_fcurve(ob, path, index, group_name="Object Transforms")
                    _keyframes.replace_keys_in_range(fcurve, frames, values[:, index])
        self.report({'INFO'}, f"Keyed {_common.count_noun(len(frames), 'frame')} of noise on "
                              f"{_common.count_noun(len(objects), 'object')}")
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_bake_noise_transform,)
register, unregister = bpy.utils.register_classes_factory(classes)
