# SPDX-License-Identifier: GPL-3.0-or-later
"""Noise bake settings: one set of properties shared by the operators and the panel.

``Scene.animtools_noise`` keeps the panel's settings in the .blend; the bake
operators carry the same properties (for scripts and the redo panel) and the
panel copies its settings into them.
"""

import bpy

from ...animtools.noise import MAX_OCTAVES, NoiseSettings
from .. import _common, compat

MODE_ITEMS = [
    ('NOISE', "Noise", "One octave of the book's value noise (B.6.1)"),
    ('TURBULENCE', "Turbulence", "Sum of |noise(p f)| / f over doubling frequencies (B.6.2)"),
    ('FRACTAL', "Fractal", "Signed sum of octaves, each scaled by the gain"),
]
DIRECTION_ITEMS = [
    ('NORMAL', "Normal", "Along each vertex normal"),
    ('X', "X", "Along the X axis"),
    ('Y', "Y", "Along the Y axis"),
    ('Z', "Z", "Along the Z axis"),
    ('VECTOR', "Vector", "Three independent noise components"),
]
SPACE_ITEMS = [
    ('OBJECT', "Object", "Noise sampled at object-space positions: it moves with the object"),
    ('WORLD', "World", "Noise sampled at world positions: objects move through it"),
]


class NoiseProperties:
    """The properties of a noise field over time (annotations shared by several classes).

    Their limits are soft (slider ranges) only: a script's out-of-range value
    reaches the core, which refuses it by name, instead of being clamped into
    a different bake.
    """

    amplitude: bpy.props.FloatProperty(name="Amplitude", default=0.1, soft_min=0.0, subtype='DISTANCE',
                                       description="Largest displacement: the noise is normalized by its bound")
    frequency: bpy.props.FloatProperty(name="Frequency", default=1.0, soft_min=1e-6, soft_max=100.0, precision=3,
                                       description="Lattice cells per unit length")
    octaves: bpy.props.IntProperty(name="Octaves", default=4, soft_min=1, soft_max=MAX_OCTAVES,
                                   description="Doubling frequencies summed (1 for plain noise)")
    mode: bpy.props.EnumProperty(name="Mode", items=MODE_ITEMS, default='FRACTAL',
                                 description="How octaves of the book's value noise combine (B.6.1-B.6.2)")
    seed: bpy.props.IntProperty(name="Seed", default=0, soft_min=0,
                                description="Names one noise field on every machine")
    speed: bpy.props.FloatProperty(name="Speed", default=0.05, soft_min=0.0, soft_max=1.0, precision=3,
                                   description="Lattice cells per frame at the base frequency")
    loop_period: bpy.props.IntProperty(name="Loop Period", default=0, soft_min=0,
                                       description="Frames after which the motion repeats exactly (0: no loop)")
    frame_start: bpy.props.IntProperty(name="Start", default=1, description="First frame baked")
    frame_end: bpy.props.IntProperty(name="End", default=250, description="Last frame baked")


class DisplacementProperties(NoiseProperties):
    """A noise field plus how it displaces meshes and where the bake goes."""

    direction: bpy.props.EnumProperty(name="Direction", items=DIRECTION_ITEMS, default='NORMAL',
                                      description="Which way the vertices move")
    space: bpy.props.EnumProperty(name="Space", items=SPACE_ITEMS, default='OBJECT',
                                  description="Where the noise field is fixed: to the object or to the world")
    vertex_group: bpy.props.StringProperty(name="Vertex Group",
                                           description="Mask: displacement scaled by its weights (empty: every vertex)")
    output: bpy.props.EnumProperty(name="Output", description="Where the bake goes", items=[
        ('PC2', "Point Cache", "A PC2 file played by a Mesh Cache modifier"),
        ('SHAPE_KEYS', "Shape Keys", "One shape key per frame (small bakes)")], default='PC2')
    filepath: compat.file_path_property(
        name="File", default="//noise/{object}.pc2",
        description="PC2 file; {object} becomes the object's name, // the .blend's folder"
                    " (Blender's temporary folder while the .blend is not saved)")


def settings_of(props):
    """The core settings for operator or panel properties (the core checks them)."""
    return NoiseSettings(amplitude=_common.as_given(props.amplitude), frequency=_common.as_given(props.frequency),
                         octaves=props.octaves, mode=_common.core_name(props.mode), seed=props.seed, speed=_common.as_given(props.speed),
                         loop_period=float(props.loop_period), frame_start=float(props.frame_start))


def copy_settings(source, operator_properties):
    """Copy every shared property the operator has from the panel settings into its button."""
    for mixin in (NoiseProperties, DisplacementProperties):
        for name in mixin.__annotations__:
            if name in operator_properties.bl_rna.properties:
                setattr(operator_properties, name, getattr(source, name))


class ANIMTOOLS_PG_noise_settings(DisplacementProperties, bpy.types.PropertyGroup):
    preview: bpy.props.BoolProperty(name="Preview", default=False,
                                    description="Show the displacement of the current frame without baking")


classes = (ANIMTOOLS_PG_noise_settings,)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.Scene.animtools_noise = bpy.props.PointerProperty(
        type=ANIMTOOLS_PG_noise_settings, name="Noise Settings", description="The Noise panel's settings (AnimTools)")


def unregister():
    del bpy.types.Scene.animtools_noise
    _unregister_classes()
