"""The spline_path operator: Blender's Bezier curve is the core's spline."""

import bmesh
import bpy
import mathutils
import numpy as np
import pytest

POINTS = [(0.0, 0.0, 0.0), (2.0, 1.0, 0.5), (3.0, 3.0, 1.0), (1.0, 4.0, 0.0), (-1.0, 2.5, -0.5)]


@pytest.fixture
def markers(make_empty):
    return [make_empty(f"P{index}", location=point) for index, point in enumerate(POINTS)]


def blender_bezier_samples(curve_object, resolution=9):
    """Points of the curve by Blender's own Bezier evaluator, per segment."""
    points = curve_object.data.splines[0].bezier_points
    spline = curve_object.data.splines[0]
    count = len(points) if spline.use_cyclic_u else len(points) - 1
    samples = []
    for index in range(count):
        a, b = points[index], points[(index + 1) % len(points)]
        samples.append(mathutils.geometry.interpolate_bezier(a.co, a.handle_right, b.handle_left, b.co, resolution))
    return np.array(samples, dtype=np.float64)


OPEN_AND_CLOSED = [(kind, closed) for kind in ("catmull_rom", "centripetal", "chordal", "tcb", "bisector",
                                                "relative_length", "blended_parabolas", "b_spline")
                   for closed in (False, True) if not (closed and kind in ("blended_parabolas", "b_spline"))]


@pytest.mark.parametrize("kind, closed", OPEN_AND_CLOSED)
def test_curve_is_exactly_the_spline(core, markers, kind, closed):
    names = ",".join(ob.name for ob in markers)
    assert bpy.ops.animtools.spline_path(objects=names, kind=kind.upper(), closed=closed, tension=0.3) == {'FINISHED'}
    path = next(ob for ob in bpy.data.objects if ob.name.startswith("Path"))
    spline = core.curves.path_spline(np.array(POINTS), kind, closed, tension=0.3)
    u = np.linspace(0, 1, 9)
    expected = np.array([spline.evaluate(spline.knots[i] + u * (spline.knots[i + 1] - spline.knots[i]))
                         for i in range(len(spline.knots) - 1)])
    np.testing.assert_allclose(blender_bezier_samples(path), expected, atol=1e-5)


def test_animated_object_moves_at_constant_speed_and_follows_the_tangent(core, markers, make_empty):
    mover = make_empty("Mover")
    names = ",".join(ob.name for ob in markers)
    bpy.ops.animtools.spline_path(objects=names, kind='CENTRIPETAL', object="Mover", frame_start=1,
                                  frame_end=41, follow=True)
    spline = core.curves.path_spline(np.array(POINTS), "centripetal")
    table = core.curves.arc_length_table(spline)
    positions, heading = [], []
    for frame in range(1, 42):
        bpy.context.scene.frame_set(frame)
        positions.append(tuple(mover.matrix_world.translation))
        heading.append(tuple(mover.matrix_world.to_3x3().col[1]))
    parameters = np.array([table.parameter_at_fraction(f) for f in np.linspace(0, 1, 41)])
    np.testing.assert_allclose(positions, spline.evaluate(parameters), atol=1e-5)
    tangents = spline.evaluate(parameters, 1)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    np.testing.assert_allclose(heading, tangents, atol=1e-5)


def test_mesh_vertices_in_object_mode_give_the_path(core):
    mesh = bpy.data.meshes.new("Dots")
    mesh.from_pydata(POINTS, [], [])
    ob = bpy.data.objects.new("Dots", mesh)
    ob.location = (1.0, 0.0, 0.0)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    for vertex in mesh.vertices:
        vertex.select = True
    assert bpy.ops.animtools.spline_path(source='VERTICES') == {'FINISHED'}
    path = next(o for o in bpy.data.objects if o.name.startswith("Path"))
    co = np.array([tuple(p.co) for p in path.data.splines[0].bezier_points])
    np.testing.assert_allclose(co, np.array(POINTS) + [1.0, 0.0, 0.0], atol=1e-6)


def dots_mesh(location=(1.0, 0.0, 0.0)):
    mesh = bpy.data.meshes.new("Dots")
    mesh.from_pydata(POINTS, [], [])
    ob = bpy.data.objects.new("Dots", mesh)
    ob.location = location
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    return ob


def pick_in_edit_mode(ob, order):
    """Select the vertices ``order`` one after another in Edit Mode, as clicks would."""
    bpy.ops.object.mode_set(mode='EDIT')
    shape = bmesh.from_edit_mesh(ob.data)
    shape.verts.ensure_lookup_table()
    for vertex in shape.verts:
        vertex.select = False
    shape.select_history.clear()
    for index in order:
        shape.verts[index].select = True
        shape.select_history.add(shape.verts[index])
    bmesh.update_edit_mesh(ob.data)


def path_points():
    path = next(o for o in bpy.data.objects if o.name.startswith("Path"))
    return np.array([tuple(p.co) for p in path.data.splines[0].bezier_points])


# Picked in an order unlike the index order (and not its reverse).
PICKED = [3, 0, 4, 1]


def test_mesh_vertices_in_edit_mode_follow_the_selection_history():
    ob = dots_mesh()
    pick_in_edit_mode(ob, PICKED)
    assert bpy.context.mode == 'EDIT_MESH'
    assert bpy.ops.animtools.spline_path(source='VERTICES') == {'FINISHED'}
    np.testing.assert_allclose(path_points(), np.array(POINTS)[PICKED] + [1.0, 0.0, 0.0], atol=1e-6)
    # It leaves Edit Mode: the new curve needs an Object Mode undo step.
    assert bpy.context.mode == 'OBJECT'


def test_mesh_vertices_in_object_mode_keep_the_last_edit_mode_history_then_index_order():
    ob = dots_mesh()
    pick_in_edit_mode(ob, PICKED)
    bpy.ops.object.mode_set(mode='OBJECT')
    # Selected afterwards without Edit Mode: no history, so it follows by index.
    ob.data.vertices[2].select = True
    assert bpy.ops.animtools.spline_path(source='VERTICES') == {'FINISHED'}
    np.testing.assert_allclose(path_points(), np.array(POINTS)[PICKED + [2]] + [1.0, 0.0, 0.0], atol=1e-6)


def test_ease_outside_the_unit_interval_is_refused_not_clamped(markers):
    # A hard 0..1 limit used to turn 1.5 into 1 and bake that.
    with pytest.raises(RuntimeError, match=r"ease_in must lie in \[0, 1\]"):
        bpy.ops.animtools.spline_path(objects="P0,P1,P2", object="P1", timing='PARABOLIC', ease_in=1.5,
                                      ease_out=0.0)
    assert not any(ob.name.startswith("Path") for ob in bpy.data.objects)
    assert bpy.data.objects["P1"].animation_data is None


@pytest.mark.parametrize("options, message", [
    (dict(objects="P0"), "needs at least 2 points"),
    (dict(objects="P0,Nope"), "No object named 'Nope'"),
    (dict(objects="P0,P1,P2", kind='B_SPLINE'), "needs at least 4 points"),
    (dict(objects="P0,P1,P2", object="P1", frame_start=5, frame_end=5), "must come after"),
    (dict(objects="P0,P1,P2,P3,P4", kind='B_SPLINE', closed=True), "cannot be closed"),
    (dict(source='CURVE'), "Make a curve"),
])
def test_bad_input_reports_and_creates_nothing(markers, options, message):
    before = (sorted(bpy.data.objects.keys()), sorted(bpy.data.curves.keys()), sorted(bpy.data.actions.keys()))
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.animtools.spline_path(**options)
    assert (sorted(bpy.data.objects.keys()), sorted(bpy.data.curves.keys()), sorted(bpy.data.actions.keys())) == before

