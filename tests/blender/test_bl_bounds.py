"""Bounding-volume operators: new objects equal to the core's volumes; sources untouched."""

import bmesh
import bpy
import numpy as np
import pytest

COLLECTION = "AnimTools Bounds"


def mesh_object(name, vertices, faces=(), location=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0)):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(v) for v in vertices], [], [tuple(f) for f in faces])
    ob = bpy.data.objects.new(name, mesh)
    ob.location, ob.rotation_euler = location, rotation
    bpy.context.scene.collection.objects.link(ob)
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    bpy.context.view_layer.update()
    return ob


def subdivided_cube(name, cuts=3, **placement):
    shape = bmesh.new()
    bmesh.ops.create_cube(shape, size=2.0)
    bmesh.ops.subdivide_edges(shape, edges=shape.edges[:], cuts=cuts, use_grid_fill=True)
    mesh = bpy.data.meshes.new(name)
    shape.to_mesh(mesh)
    shape.free()
    ob = bpy.data.objects.new(name, mesh)
    ob.location = placement.get("location", (0.0, 0.0, 0.0))
    ob.rotation_euler = placement.get("rotation", (0.0, 0.0, 0.0))
    bpy.context.scene.collection.objects.link(ob)
    ob.select_set(True)
    bpy.context.view_layer.update()
    return ob


def world_points(ob):
    return np.array([tuple(ob.matrix_world @ v.co) for v in ob.data.vertices])


def created():
    return [ob for ob in bpy.data.collections[COLLECTION].objects]


def snapshot(ob):
    return (tuple(map(tuple, ob.matrix_world)), [tuple(v.co) for v in ob.data.vertices])


def test_hull_of_a_subdivided_cube_is_six_quads(core):
    cube = subdivided_cube("Cube", location=(1.0, 2.0, 3.0), rotation=(0.3, 0.2, 0.1))
    before = snapshot(cube)
    assert bpy.ops.animtools.convex_hull(objects="Cube", prefix="UCX_") == {'FINISHED'}
    (result,) = created()
    assert result.name == "UCX_Cube_00"
    assert len(result.data.polygons) == 6 and len(result.data.vertices) == 8
    assert {len(p.vertices) for p in result.data.polygons} == {4}
    assert result["volume"] == pytest.approx(8.0, rel=1e-6)
    assert snapshot(cube) == before


def test_hull_matches_the_core_and_contains_every_vertex(core):
    rng = np.random.default_rng(1)
    blob = mesh_object("Blob", rng.normal(size=(400, 3)))
    bpy.ops.animtools.convex_hull(objects="Blob")
    (result,) = created()
    expected = core.hull.convex_hull(world_points(blob))
    assert result["volume"] == pytest.approx(expected.volume, rel=1e-9)
    assert len(result.data.vertices) == len(expected.vertices)
    written = core.hull.convex_hull(np.array([tuple(v.co) for v in result.data.vertices]))
    assert np.all(written.contains(world_points(blob), tolerance=1e-5))


@pytest.mark.parametrize("method", ["EXACT", "RITTER"])
def test_sphere_is_the_cores_and_the_mesh_encloses_it(core, method):
    rng = np.random.default_rng(2)
    blob = mesh_object("Blob", rng.uniform(-1, 1, (300, 3)) * [3.0, 1.0, 0.5], location=(0.0, 0.0, 2.0))
    bpy.ops.animtools.bounding_sphere(objects="Blob", method=method, add_mesh=True)
    empty = next(ob for ob in created() if ob.type == 'EMPTY')
    shell = next(ob for ob in created() if ob.type == 'MESH')
    points = world_points(blob)
    exact = core.bounds.minimal_sphere(points)
    reference = exact if method == "EXACT" else core.bounds.ritter_sphere(points)
    assert empty.empty_display_type == 'SPHERE'
    assert empty["radius"] == pytest.approx(float(reference.radius), rel=1e-6)
    assert empty["radius"] >= float(exact.radius) * (1 - 1e-9)
    assert np.all(np.linalg.norm(points - np.array(empty.location), axis=1) <= empty["radius"] * (1 + 1e-6))
    shell_points = np.array([tuple(shell.matrix_world @ v.co) for v in shell.data.vertices])
    assert np.all(core.hull.convex_hull(shell_points).contains(points, tolerance=1e-5))


@pytest.mark.parametrize("kind", ["AABB", "OBB"])
def test_boxes_contain_the_mesh_and_the_oriented_one_is_smaller(core, kind):
    cube = subdivided_cube("Tilted", cuts=1, rotation=(0.5, 0.4, 0.3))
    bpy.ops.animtools.bounding_box(objects="Tilted", kind=kind)
    (box,) = created()
    points = world_points(cube)
    corners = np.array([tuple(v.co) for v in box.data.vertices])
    assert len(box.data.vertices) == 8 and len(box.data.polygons) == 6
    assert np.all(core.hull.convex_hull(corners).contains(points, tolerance=1e-5))
    aabb_volume = float(core.bounds.aabb(points).volume)
    if kind == "OBB":
        assert box["volume"] == pytest.approx(8.0, rel=1e-3)
    else:
        assert box["volume"] == pytest.approx(aabb_volume, rel=1e-6)  # mathutils is float32


def test_slabs_make_a_kdop_that_contains_the_mesh(core):
    rng = np.random.default_rng(3)
    blob = mesh_object("Blob", rng.normal(size=(200, 3)))
    bpy.ops.animtools.bounding_slabs(objects="Blob", directions='26')
    (kdop,) = created()
    assert kdop["planes"] == 26
    corners = np.array([tuple(v.co) for v in kdop.data.vertices])
    assert np.all(core.hull.convex_hull(corners).contains(world_points(blob), tolerance=1e-5))


def test_modifiers_are_bounded_when_asked(core):
    cube = subdivided_cube("Arrayed", cuts=1)
    modifier = cube.modifiers.new("Array", 'ARRAY')
    modifier.count = 3
    bpy.ops.animtools.bounding_box(objects="Arrayed", kind='AABB', use_modifiers=True)
    bpy.ops.animtools.bounding_box(objects="Arrayed", kind='AABB', use_modifiers=False, prefix="plain ")
    volumes = sorted(ob["volume"] for ob in created())
    assert volumes == pytest.approx([8.0, 24.0], rel=1e-6)


def test_one_volume_for_the_whole_selection_and_parenting(core):
    first = subdivided_cube("First", cuts=1, location=(-3.0, 0.0, 0.0))
    subdivided_cube("Second", cuts=1, location=(3.0, 0.0, 0.0))
    bpy.ops.animtools.bounding_box(objects="First,Second", kind='AABB', group='ALL')
    (both,) = created()
    assert both.name == "Selection"
    assert both["volume"] == pytest.approx(8.0 * 2.0 * 2.0, rel=1e-6)  # x from -4 to 4
    bpy.ops.animtools.bounding_box(objects="First", kind='AABB', parent=True, prefix="child ")
    child = bpy.data.objects["child First"]
    assert child.parent == first
    bpy.context.view_layer.update()
    corners = np.array([tuple(child.matrix_world @ v.co) for v in child.data.vertices])
    np.testing.assert_allclose(corners.min(axis=0), [-4.0, -1.0, -1.0], atol=1e-6)


def test_bad_selection_reports_and_creates_nothing():
    bpy.data.objects.new("Lonely Empty", None)
    before = sorted(bpy.data.objects.keys())
    with pytest.raises(RuntimeError, match="at least one mesh"):
        bpy.ops.animtools.convex_hull(objects="Lonely Empty")
    with pytest.raises(RuntimeError, match="No object named 'Ghost'"):
        bpy.ops.animtools.bounding_sphere(objects="Ghost")
    mesh_object("Empty Mesh", np.zeros((0, 3)))
    with pytest.raises(RuntimeError, match="has no vertices"):
        bpy.ops.animtools.bounding_box(objects="Empty Mesh")
    assert sorted(bpy.data.objects.keys()) == sorted(before + ["Empty Mesh"])
    assert COLLECTION not in bpy.data.collections


@pytest.mark.parametrize("operator", ["convex_hull", "bounding_sphere", "bounding_box", "bounding_slabs"])
def test_nan_vertices_are_reported_not_crashed_on(operator):
    # bmesh.ops.convex_hull segfaults on NaN; ours refuses with a message.
    mesh_object("Broken", [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (float("nan"), 0.0, 1.0)])
    with pytest.raises(RuntimeError, match="NaN"):
        getattr(bpy.ops.animtools, operator)(objects="Broken")
    assert COLLECTION not in bpy.data.collections
