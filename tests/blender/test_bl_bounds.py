"""Bounding-volume operators: new objects equal to the core's volumes; sources untouched."""

import importlib

import bmesh
import bpy
import numpy as np
import pytest

#: The add-on preference "Output Collection" at its default.
COLLECTION = "AnimTools"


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
    assert result["animtools_volume"] == pytest.approx(8.0, rel=1e-6)
    assert snapshot(cube) == before


def test_hull_matches_the_core_and_contains_every_vertex(core):
    rng = np.random.default_rng(1)
    blob = mesh_object("Blob", rng.normal(size=(400, 3)))
    bpy.ops.animtools.convex_hull(objects="Blob")
    (result,) = created()
    expected = core.bounds.convex_hull(world_points(blob))
    assert result["animtools_volume"] == pytest.approx(expected.volume, rel=1e-9)
    assert len(result.data.vertices) == len(expected.vertices)
    written = core.bounds.convex_hull(np.array([tuple(v.co) for v in result.data.vertices]))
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
    assert empty["animtools_radius"] == pytest.approx(float(reference.radius), rel=1e-6)
    assert empty["animtools_radius"] >= float(exact.radius) * (1 - 1e-9)
    assert np.all(np.linalg.norm(points - np.array(empty.location), axis=1) <= empty["animtools_radius"] * (1 + 1e-6))
    shell_points = np.array([tuple(shell.matrix_world @ v.co) for v in shell.data.vertices])
    assert np.all(core.bounds.convex_hull(shell_points).contains(points, tolerance=1e-5))


@pytest.mark.parametrize("parent", [False, True])
def test_a_kilometre_sphere_is_drawn_by_its_scale_not_a_capped_display_size(core, parent):
    # 3 km in a centimetre scene is 300000 units; empty_display_size stops at 1000.
    points = np.array([[-3e5, 0.0, 0.0], [3e5, 0.0, 0.0], [0.0, 1e5, 0.0], [0.0, 0.0, -1e5]])
    blob = mesh_object("Big", points, location=(10.0, 20.0, 30.0))
    bpy.ops.animtools.bounding_sphere(objects="Big", add_mesh=True, parent=parent)
    empty = next(ob for ob in created() if ob.type == 'EMPTY')
    shell = next(ob for ob in created() if ob.type == 'MESH')
    bpy.context.view_layer.update()
    assert empty.empty_display_size == 1.0
    assert (empty.parent == blob) == parent
    np.testing.assert_allclose(tuple(empty.scale), [3e5] * 3, rtol=1e-7)
    world = np.array(empty.matrix_world)
    # The drawn sphere (unit display size times the world scale) is the recorded one.
    np.testing.assert_allclose(np.linalg.norm(world[:3, :3], axis=0), [empty["animtools_radius"]] * 3, rtol=1e-6)
    np.testing.assert_allclose(world[:3, 3], empty["animtools_center"], rtol=1e-6)
    assert empty["animtools_radius"] == pytest.approx(3e5, rel=1e-9)
    shell_points = np.array([tuple(shell.matrix_world @ v.co) for v in shell.data.vertices])
    assert np.all(core.bounds.convex_hull(shell_points).contains(world_points(blob), tolerance=1e-2))


def test_a_sphere_beyond_single_precision_is_refused_before_anything_is_made(core):
    # Centre 2e38 and radius 2e38: the sphere reaches 4e38, past float32's 3.4e38.
    mesh_object("Huge", [(-1e38, 0.0, 0.0), (1e38, 0.0, 0.0)], location=(0.0, 0.0, 0.0))
    bpy.data.objects["Huge"].scale = (2.0, 2.0, 2.0)
    bpy.data.objects["Huge"].location = (2e38, 0.0, 0.0)
    bpy.context.view_layer.update()
    before = sorted(bpy.data.objects.keys())
    for add_mesh in (False, True):
        with pytest.raises(RuntimeError, match="single-precision limit"):
            bpy.ops.animtools.bounding_sphere(objects="Huge", add_mesh=add_mesh)
    assert sorted(bpy.data.objects.keys()) == before
    assert COLLECTION not in bpy.data.collections
    assert not bpy.data.meshes.get("Huge_sphere_mesh")


def test_only_the_enclosing_mesh_of_a_3e38_sphere_would_overflow(core):
    mesh_object("Edge", [(-3.3e38, 0.0, 0.0), (3.3e38, 0.0, 0.0)])
    before = sorted(bpy.data.objects.keys())
    with pytest.raises(RuntimeError, match="enclosing mesh reaches"):
        bpy.ops.animtools.bounding_sphere(objects="Edge", add_mesh=True)
    assert sorted(bpy.data.objects.keys()) == before
    assert bpy.ops.animtools.bounding_sphere(objects="Edge", add_mesh=False) == {'FINISHED'}
    (empty,) = created()
    bpy.context.view_layer.update()
    assert np.all(np.isfinite(np.array(empty.matrix_world)))
    assert empty.scale[0] == pytest.approx(3.3e38, rel=1e-7)


@pytest.mark.parametrize("kind", ["AABB", "OBB"])
def test_boxes_contain_the_mesh_and_the_oriented_one_is_smaller(core, kind):
    cube = subdivided_cube("Tilted", cuts=1, rotation=(0.5, 0.4, 0.3))
    bpy.ops.animtools.bounding_box(objects="Tilted", kind=kind)
    (box,) = created()
    points = world_points(cube)
    corners = np.array([tuple(v.co) for v in box.data.vertices])
    assert len(box.data.vertices) == 8 and len(box.data.polygons) == 6
    assert np.all(core.bounds.convex_hull(corners).contains(points, tolerance=1e-5))
    aabb_volume = float(core.bounds.aabb(points).volume)
    if kind == "OBB":
        assert box["animtools_volume"] == pytest.approx(8.0, rel=1e-3)
    else:
        assert box["animtools_volume"] == pytest.approx(aabb_volume, rel=1e-6)  # mathutils is float32


def test_slabs_make_a_kdop_that_contains_the_mesh(core):
    rng = np.random.default_rng(3)
    blob = mesh_object("Blob", rng.normal(size=(200, 3)))
    bpy.ops.animtools.bounding_slabs(objects="Blob", directions='26')
    (kdop,) = created()
    assert kdop["animtools_planes"] == 26
    corners = np.array([tuple(v.co) for v in kdop.data.vertices])
    assert np.all(core.bounds.convex_hull(corners).contains(world_points(blob), tolerance=1e-5))


def test_modifiers_are_bounded_when_asked(core):
    cube = subdivided_cube("Arrayed", cuts=1)
    modifier = cube.modifiers.new("Array", 'ARRAY')
    modifier.count = 3
    bpy.ops.animtools.bounding_box(objects="Arrayed", kind='AABB', use_modifiers=True)
    bpy.ops.animtools.bounding_box(objects="Arrayed", kind='AABB', use_modifiers=False, prefix="plain ")
    volumes = sorted(ob["animtools_volume"] for ob in created())
    assert volumes == pytest.approx([8.0, 24.0], rel=1e-6)


def test_one_volume_for_the_whole_selection_and_parenting(core):
    first = subdivided_cube("First", cuts=1, location=(-3.0, 0.0, 0.0))
    subdivided_cube("Second", cuts=1, location=(3.0, 0.0, 0.0))
    bpy.ops.animtools.bounding_box(objects="First,Second", kind='AABB', group='ALL')
    (both,) = created()
    assert both.name == "Selection_box"
    assert both["animtools_volume"] == pytest.approx(8.0 * 2.0 * 2.0, rel=1e-6)  # x from -4 to 4
    bpy.ops.animtools.bounding_box(objects="First", kind='AABB', parent=True, prefix="child ")
    child = bpy.data.objects["child First_box"]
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


def uv_sphere_object(name, segments=64, rings=32):
    shape = bmesh.new()
    bmesh.ops.create_uvsphere(shape, u_segments=segments, v_segments=rings, radius=1.0)
    mesh = bpy.data.meshes.new(name)
    shape.to_mesh(mesh)
    shape.free()
    ob = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(ob)
    ob.select_set(True)
    bpy.context.view_layer.update()
    return ob


@pytest.fixture
def progress_steps(addon_package, monkeypatch):
    """Every step the operators report to the progress bar; ``cancel_after(k)``
    requests a cancel once the core itself has reported k times."""
    common = importlib.import_module(f"{addon_package}.operators._common")
    bounds_operators = importlib.import_module(f"{addon_package}.operators.bounds.volumes")
    ticks = bounds_operators.PROGRESS_TICKS
    steps, inner, limit = [], [], [None]
    original = common.Progress.update

    def update(self, step):
        steps.append(step)
        if step % ticks:
            inner.append(step)
            if limit[0] is not None and len(inner) >= limit[0]:
                common.request_cancel()
        return original(self, step)

    monkeypatch.setattr(common.Progress, "update", update)
    yield steps, inner, limit, ticks
    common._cancel_requested.clear()


@pytest.mark.parametrize("operator, settings", [("convex_hull", {}), ("bounding_box", {"kind": 'OBB'})])
def test_the_core_reports_progress_and_a_cancel_stops_it_leaving_nothing(progress_steps, operator, settings):
    steps, inner, limit, ticks = progress_steps
    uv_sphere_object("Ball")
    assert getattr(bpy.ops.animtools, operator)(objects="Ball", **settings) == {'FINISHED'}
    # The core's own reports move the bar within the volume, never backwards.
    assert len(inner) >= 3 and steps == sorted(steps) and steps[-1] == ticks
    bpy.data.objects.remove(bpy.data.collections[COLLECTION].objects[0])
    bpy.data.collections.remove(bpy.data.collections[COLLECTION])
    before = sorted(bpy.data.objects.keys()), sorted(bpy.data.meshes.keys())
    steps.clear()
    inner.clear()
    limit[0] = 2
    with pytest.raises(RuntimeError, match="Cancelled"):
        getattr(bpy.ops.animtools, operator)(objects="Ball", **settings)
    # Stopped inside the core (at its next report), not after it.
    assert len(inner) == 2 and 0 < steps[-1] < ticks
    assert (sorted(bpy.data.objects.keys()), sorted(bpy.data.meshes.keys())) == before
    assert COLLECTION not in bpy.data.collections


def test_the_hull_refuses_a_mesh_over_its_vertex_limit_before_any_work(progress_steps):
    steps, inner, _, _ = progress_steps
    ball = uv_sphere_object("Ball")
    count = len(ball.data.vertices)
    with pytest.raises(RuntimeError, match=f"{count:,} vertices, more than the convex hull's limit of 1,000.*Decimate"):
        bpy.ops.animtools.convex_hull(objects="Ball", max_vertices=1000)
    assert inner == [] and COLLECTION not in bpy.data.collections
    assert bpy.ops.animtools.convex_hull(objects="Ball", max_vertices=0) == {'FINISHED'}
    assert bpy.ops.animtools.convex_hull(objects="Ball", max_vertices=count) == {'FINISHED'}
    assert len(created()) == 2


def test_long_source_names_give_whole_output_names_or_a_refusal_for_colliders(core):
    # The longest name this Blender keeps, in two-byte letters.
    longest = bpy.types.ID.bl_rna.properties["name"].length_max - 1
    name = "Ж" * (longest // 2)
    ob = subdivided_cube(name, cuts=1)
    assert bpy.ops.animtools.bounding_box(objects=ob.name, prefix="Box ") == {'FINISHED'}
    (box,) = created()
    # The source name is cut at a character boundary, the kind kept: readable, and within the limit.
    assert box.name.startswith("Box Ж") and box.name.endswith("_box") and set(box.name[4:-4]) == {"Ж"}
    assert len(box.name.encode()) <= longest
    before = set(bpy.data.objects.keys())
    with pytest.raises(RuntimeError, match="Blender keeps at most"):
        bpy.ops.animtools.convex_hull(objects=ob.name, prefix="UCX_")
    assert set(bpy.data.objects.keys()) == before
