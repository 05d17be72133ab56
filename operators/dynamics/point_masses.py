# SPDX-License-Identifier: GPL-3.0-or-later
"""Bake a point-mass simulation (B.7 forces, B.8 integrators) to location keys.

Every selected object is one point mass starting at its world position,
pulled by gravity, a damped spring to where it starts, viscous drag and the
ground plane.  The whole run is simulated before any key is written, so an
unstable step size or a bad mass leaves the scene unchanged.
"""

import math

import bpy
import numpy as np

from ...animtools import dynamics, maths
from ...animtools._arrays import describe
from .. import _common, _keyframes, _results

METHOD_ITEMS = [(_common.blender_name(info.name), info.label, f"{info.label}: order {info.order}"
                 + (", symplectic" if info.symplectic else "") + f" ({info.equation})")
                for info in dynamics.METHODS.values()]
STEP_ITEMS = [
    ('SUBSTEPS', "Substeps", "A whole number of integration steps per frame"),
    ('STEP', "Step Size", "The largest step in seconds (rounded down to fit a frame a whole number of times)"),
]
MASS_PROPERTY = _results.key(_results.MASS)


def method_label(name):
    """The UI label of the integrator the core calls ``name`` (the name itself when unknown)."""
    info = dynamics.METHODS.get(name)
    return info.label if info is not None else name


def object_mass(ob, default):
    """The mass of ``ob``: its "animtools_mass" custom property, else ``default``; must be positive."""
    value = ob.get(MASS_PROPERTY, default)
    try:
        mass = float(value)
    except (TypeError, ValueError):
        raise _common.OperatorInputError(f"{ob.name!r}: {MASS_PROPERTY} must be a number, got {describe(value)}") from None
    if not (math.isfinite(mass) and mass > 0):
        source = f"its {MASS_PROPERTY} property" if MASS_PROPERTY in ob else "the default mass"
        raise _common.OperatorInputError(f"{ob.name!r} has mass {mass:g} from {source}; masses must be positive")
    return mass


def location_keys(ob, world_positions):
    """Values of ``ob.location`` (frames, 3) that put its origin at ``world_positions`` (frames, 3)."""
    world = _common.world_matrix(ob)
    targets = np.broadcast_to(world, (len(world_positions), 4, 4)).copy()
    targets[:, :3, 3] = world_positions
    basis = np.array(ob.matrix_basis, dtype=np.float64)
    return maths.in_parent_space(basis, world, targets)[:, :3, 3]


class ANIMTOOLS_OT_bake_dynamics(bpy.types.Operator):
    """Simulate the selected objects as point masses (gravity, springs, drag, ground) and bake location keys
    (forces B.7, integrators B.8)"""

    bl_idname = "animtools.bake_dynamics"
    bl_label = "Bake Dynamics"
    bl_options = {'REGISTER', 'UNDO'}
    reference = "B.8"

    objects: bpy.props.StringProperty(
        name="Objects", description="Comma-separated object names (empty: the selection); "
                                    "quote a name holding a comma: \"Rock, big\"")
    use_scene_range: bpy.props.BoolProperty(name="Scene Range", default=True,
                                            description="Bake the scene's frame range (off: Start to End)")
    frame_start: bpy.props.IntProperty(name="Start", default=1, description="First frame (the start state)")
    frame_end: bpy.props.IntProperty(name="End", default=250, description="Last frame baked")
    method: bpy.props.EnumProperty(name="Integrator", items=METHOD_ITEMS, default='SEMI_IMPLICIT_EULER',
                                   description="How each step advances positions and velocities (B.8)")
    step_mode: bpy.props.EnumProperty(name="Steps", items=STEP_ITEMS, default='SUBSTEPS',
                                      description="How the integration step is chosen")
    # Soft limits throughout: the core refuses a script's out-of-range value by name, never a silent clamp.
    substeps: bpy.props.IntProperty(name="Substeps", default=10, soft_min=1, soft_max=1000,
                                    description="Integration steps per frame")
    step: bpy.props.FloatProperty(name="Step", default=0.004, soft_min=1e-7, soft_max=1.0, precision=5,
                                  unit='TIME_ABSOLUTE', description="Largest integration step in seconds")
    mass: bpy.props.FloatProperty(name="Mass", default=1.0, soft_min=1e-3, soft_max=1000.0, unit='MASS',
                                  description=f"Mass of objects without an \"{MASS_PROPERTY}\" custom property")
    velocity: bpy.props.FloatVectorProperty(name="Velocity", size=3, subtype='VELOCITY', default=(0.0, 0.0, 0.0),
                                            description="Initial velocity of every object (m/s)")
    gravity: bpy.props.FloatVectorProperty(name="Gravity", size=3, subtype='ACCELERATION',
                                           default=(0.0, 0.0, -dynamics.STANDARD_GRAVITY),
                                           description="Acceleration of every object by gravity (m/s\u00b2)")
    stiffness: bpy.props.FloatProperty(name="Spring Stiffness", default=0.0, soft_min=0.0, soft_max=1.0e4,
                                       description="Spring pulling each object to its start position (N/m)")
    damping: bpy.props.FloatProperty(name="Spring Damping", default=0.0, soft_min=0.0, soft_max=100.0,
                                     description="Damping of the spring (N s/m)")
    drag: bpy.props.FloatProperty(name="Drag", default=0.0, soft_min=0.0, soft_max=100.0,
                                  description="Viscous drag coefficient K n (N s/m)")
    use_ground: bpy.props.BoolProperty(name="Ground", default=True, description="Collide with a ground plane")
    ground_height: bpy.props.FloatProperty(name="Ground Height", default=0.0, subtype='DISTANCE',
                                           description="Height of the ground plane (world Z)")
    friction: bpy.props.FloatProperty(name="Friction", default=0.5, soft_min=0.0, soft_max=2.0,
                                      description="Coulomb friction coefficient of the ground")
    restitution: bpy.props.FloatProperty(name="Restitution", default=0.5, soft_min=0.0, soft_max=1.0,
                                         description="Share of the normal speed kept in a bounce")

    poll = classmethod(_common.poll_object_mode)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        for name in ("objects", "use_scene_range"):
            layout.prop(self, name)
        if not self.use_scene_range:
            column = layout.column(align=True)
            column.prop(self, "frame_start", text="Frame Start")
            column.prop(self, "frame_end", text="End")
        layout.prop(self, "method")
        layout.prop(self, "step_mode")
        layout.prop(self, "substeps" if self.step_mode == 'SUBSTEPS' else "step")
        for name in ("mass", "velocity", "gravity", "stiffness", "damping", "drag", "use_ground"):
            layout.prop(self, name)
        if self.use_ground:
            for name in ("ground_height", "friction", "restitution"):
                layout.prop(self, name)

    @_common.reports_errors
    def execute(self, context):
        scene = context.scene
        _common.check_editable(scene)
        objects = _common.resolve_objects(context, self.objects)
        if not objects:
            raise _common.OperatorInputError("Select (or name) at least one object")
        for ob in objects:
            _common.check_editable(ob)
            _common.check_unlocked(ob, "location")
        start, end = (scene.frame_start, scene.frame_end) if self.use_scene_range else (self.frame_start,
                                                                                        self.frame_end)
        frames = _common.frame_range(start, end)
        masses = np.array([object_mass(ob, self.mass) for ob in objects])
        positions = np.array([_common.world_matrix(ob)[:3, 3] for ob in objects])
        fps = scene.render.fps / scene.render.fps_base

        # The simulation reports integration steps; the bar runs over 1000
        # ticks for it, then one per object written.
        ticks = 1000
        with _common.Progress(context, ticks + len(objects)) as progress:
            given = _common.as_given
            result = dynamics.simulate_point_masses(
                positions, np.broadcast_to(np.array([given(v) for v in self.velocity]), positions.shape),
                masses, frame_count=len(frames), fps=fps,
                substeps=self.substeps if self.step_mode == 'SUBSTEPS' else None,
                step=given(self.step) if self.step_mode == 'STEP' else None, method=_common.core_name(self.method),
                gravity=tuple(given(g) for g in self.gravity), stiffness=given(self.stiffness),
                damping=given(self.damping), drag=given(self.drag),
                ground_height=given(self.ground_height) if self.use_ground else None,
                friction=given(self.friction), restitution=given(self.restitution),
                progress=lambda done, total: progress.update(ticks * done // max(total, 1)))
            keys = [location_keys(ob, result.positions[:, index]) for index, ob in enumerate(objects)]
            for ob, values in zip(objects, keys):
                _keyframes.check_storable(values, f"{ob.name!r} location")
            # Nothing has been written yet: a cancel up to here leaves the scene as it was.
            progress.update(ticks)
            for index, (ob, values) in enumerate(zip(objects, keys)):
                _keyframes.write_channels(ob, "location", frames, values)
                progress.show(ticks + index + 1)
        _results.store(scene, _results.DYNAMICS, {
            "energy_drift": float(result.relative_energy_drift), "energy_drift_joules": float(result.energy_drift),
            "dynamics_step": float(result.step), "dynamics_method": result.method})
        self.report({'INFO'}, f"Baked {_common.count_noun(len(objects), 'object')} over "
                              f"{_common.count_noun(len(frames), 'frame')}, "
                              f"{_common.count_noun(result.substeps, 'step')} per frame ({result.step:.3g} s); "
                              f"relative energy drift {result.relative_energy_drift:+.3g}")
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_bake_dynamics,)
register, unregister = bpy.utils.register_classes_factory(classes)
