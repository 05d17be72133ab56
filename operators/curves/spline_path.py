# SPDX-License-Identifier: GPL-3.0-or-later
"""A Blender curve through points that is exactly the chosen spline, and motion along it."""

import bmesh
import bpy
import numpy as np

from ...animtools import curves
from .. import _common, _keyframes, _properties, compat

KIND_ITEMS = [
    ('CATMULL_ROM', "Catmull-Rom", "Uniform Catmull-Rom (Eqs. B.75, B.76)"),
    ('CENTRIPETAL', "Centripetal Catmull-Rom", "Knots spaced by the square root of chord length"),
    ('CHORDAL', "Chordal Catmull-Rom", "Knots spaced by chord length"),
    ('TCB', "Kochanek-Bartels", "Tension, continuity and bias at every point (Eq. B.88)"),
    ('BISECTOR', "Bisector Tangents", "Tangents perpendicular to the angle bisector (Fig. B.40)"),
    ('RELATIVE_LENGTH', "Relative Lengths", "Tangents scaled by neighboring segment lengths (Eqs. B.78, B.79)"),
    ('BLENDED_PARABOLAS', "Blended Parabolas", "Overlapping parabolas blended linearly (B.5.8)"),
    ('B_SPLINE', "B-Spline", "Uniform cubic B-spline: approximates the points (Eq. B.89)"),
]
SOURCE_ITEMS = [
    ('OBJECTS', "Objects", "The origins of the named objects, in the order named, or of the selected ones"),
    ('CURVE', "Curve Points", "The points of the active curve's first spline"),
    ('VERTICES', "Mesh Vertices", "The active mesh's selected vertices, in the order they were selected"
     " (Edit Mode's selection history; vertices without one follow by index)"),
]
TIMING_ITEMS = [
    ('CONSTANT', "Constant Speed", "Equal distance along the path every frame"),
    ('PARABOLIC', "Ease In and Out", "Constant acceleration, cruise, constant deceleration"),
    ('SINE', "Sine Ease", "Sinusoidal ease in and out"),
]


def _object_points(context, names):
    objects = _common.resolve_objects(context, names, fallback='ACTIVE_FIRST')
    return np.array([ob.matrix_world.translation for ob in objects], dtype=np.float64).reshape(-1, 3)


def _curve_points(context):
    ob = context.active_object
    if ob is None or ob.type != 'CURVE' or not ob.data.splines:
        raise _common.OperatorInputError("Make a curve with at least one spline the active object")
    spline = ob.data.splines[0]
    source = spline.bezier_points if spline.type == 'BEZIER' else spline.points
    width = 3 if spline.type == 'BEZIER' else 4
    flat = np.empty(len(source) * width)
    source.foreach_get("co", flat)
    local = flat.reshape(-1, width)[:, :3]
    return _common.transform_points(ob, local)


def _selection_order(mesh):
    """Selected vertices of a BMesh: those in its selection history first, in the order
    they were picked, then the other selected ones by index."""
    history = [element for element in compat.select_history(mesh)
               if isinstance(element, bmesh.types.BMVert) and element.select]
    picked = set(history)
    return history + [v for v in mesh.verts if v.select and v not in picked]


def _vertex_points(context):
    ob = context.active_object
    if ob is None or ob.type != 'MESH':
        raise _common.OperatorInputError("Make a mesh the active object")
    if ob.mode == 'EDIT':
        mesh = bmesh.from_edit_mesh(ob.data)
        local = np.array([v.co for v in _selection_order(mesh)], dtype=np.float64).reshape(-1, 3)
    else:
        # Leaving Edit Mode stores the selection history in the mesh, and a
        # BMesh made from the mesh reads it back.
        mesh = bmesh.new()
        try:
            mesh.from_mesh(ob.data)
            local = np.array([v.co for v in _selection_order(mesh)], dtype=np.float64).reshape(-1, 3)
        finally:
            mesh.free()
    return _common.transform_points(ob, local)


def write_bezier_curve(name, spline, closed, collection):
    """A new curve object whose single Bezier spline is exactly ``spline``."""
    co, left, right = curves.bezier_points(spline, closed)
    count = len(co)
    data = bpy.data.curves.new(name, 'CURVE')
    data.dimensions = '3D'
    data.resolution_u = 24
    bezier = data.splines.new('BEZIER')
    bezier.bezier_points.add(count - 1)
    points = bezier.bezier_points
    free = np.zeros(count, dtype=np.int32)  # 'FREE'
    for attribute, values in (("co", co), ("handle_left", left), ("handle_right", right)):
        points.foreach_set(attribute, np.ascontiguousarray(values, dtype=np.float32).reshape(-1))
    points.foreach_set("handle_left_type", free)
    points.foreach_set("handle_right_type", free)
    bezier.use_cyclic_u = closed
    ob = bpy.data.objects.new(name, data)
    collection.objects.link(ob)
    return ob


class ANIMTOOLS_OT_spline_path(_properties.TCBProperties, _properties.frame_range(100), bpy.types.Operator):
    """Create a curve through points that is exactly the chosen spline, optionally animating an object along it
    (B.5)"""

    bl_idname = "animtools.spline_path"
    bl_label = "Spline Path"
    bl_options = {'REGISTER', 'UNDO'}
    reference = "B.5"

    kind: bpy.props.EnumProperty(name="Spline", items=KIND_ITEMS, default='CATMULL_ROM',
                                 description="Which spline runs through (or near) the points")
    source: bpy.props.EnumProperty(name="Points", items=SOURCE_ITEMS, default='OBJECTS',
                                   description="Where the points come from")
    objects: bpy.props.StringProperty(
        name="Objects", description='Comma-separated object names in path order, "in quotes" where a name has a'
                                    " comma or edge spaces (empty: selection)")
    closed: bpy.props.BoolProperty(name="Closed", default=False, description="Join the last point back to the first")
    object: bpy.props.StringProperty(name="Object", description="Object to move along the path (empty: none)")
    timing: bpy.props.EnumProperty(name="Timing", items=TIMING_ITEMS, default='CONSTANT',
                                   description="How the object's speed along the path changes over the frames")
    # Soft limits: the core refuses an ease outside [0, 1] by name instead of a silent clamp.
    ease_in: bpy.props.FloatProperty(name="Ease In", default=0.2, soft_min=0.0, soft_max=1.0, subtype='FACTOR',
                                     description="Share of the time spent speeding up (Ease In and Out timing)")
    ease_out: bpy.props.FloatProperty(name="Ease Out", default=0.2, soft_min=0.0, soft_max=1.0, subtype='FACTOR',
                                      description="Share of the time spent slowing down (Ease In and Out timing)")
    follow: bpy.props.BoolProperty(name="Follow Tangent", default=False,
                                   description="Also key rotation: +Y along the path, +Z up")

    @classmethod
    def poll(cls, context):
        # Edit Mode too, where the mesh-vertex source reads the selection history.
        if context.mode not in {'OBJECT', 'EDIT_MESH'}:
            cls.poll_message_set("Switch to Object Mode (or to a mesh's Edit Mode for its vertices)")
            return False
        return True

    @_common.reports_errors
    def execute(self, context):
        editing = context.mode == 'EDIT_MESH'
        if editing and self.source != 'VERTICES':
            raise _common.OperatorInputError("In Edit Mode only the mesh-vertex source works; switch to Object Mode")
        if self.source == 'OBJECTS':
            points = _object_points(context, self.objects)
        elif self.source == 'CURVE':
            points = _curve_points(context)
        else:
            points = _vertex_points(context)
        kind = _common.core_name(self.kind)
        needed = 4 if kind == 'b_spline' else (3 if kind == 'blended_parabolas' else 2)
        if len(points) < needed:
            raise _common.OperatorInputError(f"{kind.replace('_', ' ')} needs at least {needed} points, got {len(points)}")
        spline = curves.path_spline(points, kind, self.closed, self.tension, self.continuity, self.bias)

        mover = None
        if self.object:
            mover = bpy.data.objects.get(self.object)
            if mover is None:
                raise _common.OperatorInputError(f"No object named {self.object!r} to animate")
            _common.check_editable(mover)
            _common.check_unlocked(mover, "location")
            if self.follow:
                _common.check_unlocked(mover, "rotation_quaternion")
            if mover.parent is not None:
                # Keys are in the parent's space; a parented mover would be offset.
                raise _common.OperatorInputError(f"{mover.name!r} has a parent; clear it to animate in world space")
            frames = _common.frame_range(self.frame_start, self.frame_end)
            timing = _common.core_name(self.timing)
            ease = (self.ease_in, self.ease_out) if timing == 'parabolic' else (0.0, 0.0)
            positions, tangents = curves.travel(spline, len(frames), timing, *ease)
            rotations = curves.follow_rotations(tangents) if self.follow else None

        if editing:
            # New objects need an Object Mode undo step: an Edit Mode one would not remove them.
            bpy.ops.object.mode_set(mode='OBJECT')
        collection = _common.output_collection(context)
        path = write_bezier_curve(f"Path {dict((k, n) for k, n, _ in KIND_ITEMS)[self.kind]}",
                                  spline, self.closed, collection)
        if mover is not None:
            _keyframes.write_channels(mover, "location", frames, positions)
            if rotations is not None:
                mover.rotation_mode = 'QUATERNION'
                _keyframes.write_channels(mover, "rotation_quaternion", frames, rotations)
        self.report({'INFO'}, f"{path.name}: {_common.count_noun(len(spline.control), 'segment')} through "
                              f"{_common.count_noun(len(points), 'point')}")
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_spline_path,)
register, unregister = bpy.utils.register_classes_factory(classes)
