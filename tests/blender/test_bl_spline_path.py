"""The spline_path operator: Blender's Bezier curve is the core's spline."""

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
    assert bpy.ops.animtools.spline_path(objects=names, kind=kind, closed=closed, tension=0.3) == {'FINISHED'}
    path = next(ob for ob in bpy.data.objects if ob.name.startswith("Path"))
    spline = core.paths.path_spline(np.array(POINTS), kind, closed, tension=0.3)
    u = np.linspace(0, 1, 9)
    expected = np.array([spline.evaluate(spline.knots[i] + u * (spline.knots[i + 1] - spline.knots[i]))
                         for i in range(len(spline.knots) - 1)])
    np.testing.assert_allclose(blender_bezier_samples(path), expected, atol=1e-5)


def test_animated_object_moves_at_constant_speed_and_follows_the_tangent(core, markers, make_empty):
    mover = make_empty("Mover")
    names = ",".join(ob.name for ob in markers)
    bpy.ops.animtools.spline_path(objects=names, kind="centripetal", animate="Mover", frame_start=1,
                                  frame_end=41, follow=True)
    spline = core.paths.path_spline(np.array(POINTS), "centripetal")
    table = core.paths.arc_length_table(spline)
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


@pytest.mark.parametrize("options, message", [
    (dict(objects="P0"), "needs at least 2 points"),
    (dict(objects="P0,Nope"), "No object named 'Nope'"),
    (dict(objects="P0,P1,P2", kind="b_spline"), "needs at least 4 points"),
    (dict(objects="P0,P1,P2", animate="P1", frame_start=5, frame_end=5), "must come after"),
    (dict(objects="P0,P1,P2,P3,P4", kind="b_spline", closed=True), "cannot be closed"),
    (dict(source='CURVE'), "Make a curve"),
])
def test_bad_input_reports_and_creates_nothing(markers, options, message):
    before = (sorted(bpy.data.objects.keys()), sorted(bpy.data.curves.keys()), sorted(bpy.data.actions.keys()))
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.animtools.spline_path(**options)
    assert (sorted(bpy.data.objects.keys()), sorted(bpy.data.curves.keys()), sorted(bpy.data.actions.keys())) == before

