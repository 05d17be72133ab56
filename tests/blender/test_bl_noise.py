"""Noise bakes: the Mesh Cache plays exactly what the core computed; keys carry the core's wobble."""

import importlib

import bmesh
import bpy
import numpy as np
import pytest


def grid_mesh(name, size=6):
    shape = bmesh.new()
    bmesh.ops.create_grid(shape, x_segments=size, y_segments=size, size=1.0)
    mesh = bpy.data.meshes.new(name)
    shape.to_mesh(mesh)
    shape.free()
    ob = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(ob)
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    return ob


def rest_arrays(ob):
    n = len(ob.data.vertices)
    points, normals = np.empty(3 * n), np.empty(3 * n)
    ob.data.vertices.foreach_get("co", points)
    ob.data.vertices.foreach_get("normal", normals)
    return points.reshape(-1, 3), normals.reshape(-1, 3)


def evaluated_points(ob):
    evaluated = ob.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    points = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", points)
    evaluated.to_mesh_clear()
    return points.reshape(-1, 3)


SETTINGS = dict(amplitude=0.3, frequency=1.5, octaves=3, mode='FRACTAL', seed=7, speed=0.1,
                loop_period=8, frame_start=2, frame_end=10)


def expected(core, ob, direction='NORMAL', frames=range(2, 11)):
    points, normals = rest_arrays(ob)
    settings = core.noise_animation.NoiseSettings(amplitude=0.3, frequency=1.5, octaves=3, mode='FRACTAL', seed=7,
                                                  speed=0.1, loop_period=8.0, frame_start=2.0)
    out = core.noise_animation.displacements(settings, points, np.array(list(frames), float), direction, normals)
    return {int(frame): (points + offset).astype(np.float32) for frame, offset in out}


@pytest.mark.parametrize("direction", ['NORMAL', 'Z', 'VECTOR'])
def test_pc2_bake_plays_back_exactly(core, tmp_path, direction):
    ob = grid_mesh("Grid")
    want = expected(core, ob, direction)
    path = tmp_path / "grid.pc2"
    assert bpy.ops.animtools.bake_noise_displacement(filepath=str(path), direction=direction, **SETTINGS) == {'FINISHED'}
    start, _, samples = core.pc2.read_pc2(path)
    assert samples.shape == (9, len(ob.data.vertices), 3) and start == 2.0
    modifier = ob.modifiers["AnimTools Noise Cache"]
    assert modifier.type == 'MESH_CACHE' and modifier.cache_format == 'PC2'
    for frame in (2, 5, 10):
        bpy.context.scene.frame_set(frame)
        np.testing.assert_array_equal(samples[frame - 2], want[frame])
        np.testing.assert_array_equal(evaluated_points(ob).astype(np.float32), want[frame])
    # The loop: frame 2 + 8 is frame 2 again.
    np.testing.assert_array_equal(samples[8], samples[0])


def test_rebake_ignores_the_old_cache_and_bad_input_keeps_it(core, tmp_path):
    ob = grid_mesh("Grid")
    path = tmp_path / "grid.pc2"
    assert bpy.ops.animtools.bake_noise_displacement(filepath=str(path), **SETTINGS) == {'FINISHED'}
    first = path.read_bytes()
    assert bpy.ops.animtools.bake_noise_displacement(filepath=str(path), **SETTINGS) == {'FINISHED'}
    assert path.read_bytes() == first
    with pytest.raises(RuntimeError, match="End frame"):
        bpy.ops.animtools.bake_noise_displacement(filepath=str(path), **{**SETTINGS, "frame_end": 2})
    with pytest.raises(RuntimeError, match="octaves|2\\^31|frequenc"):
        bpy.ops.animtools.bake_noise_displacement(filepath=str(path), **{**SETTINGS, "octaves": 24,
                                                                          "frequency": 1000.0})
    assert path.read_bytes() == first
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid.pc2"]


def test_non_meshes_and_unwritable_paths_are_refused(tmp_path, make_empty):
    grid_mesh("Grid")
    make_empty("Empty")
    with pytest.raises(RuntimeError, match="Only meshes.*Empty"):
        bpy.ops.animtools.bake_noise_displacement(filepath=str(tmp_path / "a.pc2"), **SETTINGS)
    # A file where the cache's folder should be (chmod would not stop root).
    blocker = tmp_path / "blocker"
    blocker.write_text("not a folder")
    with pytest.raises(RuntimeError, match="Cannot create folder"):
        bpy.ops.animtools.bake_noise_displacement(objects="Grid", filepath=str(blocker / "a.pc2"), **SETTINGS)
    with pytest.raises(RuntimeError, match="has not been saved"):
        bpy.ops.animtools.bake_noise_displacement(objects="Grid", filepath="//a.pc2", **SETTINGS)
    assert not bpy.data.objects["Grid"].modifiers


def test_changing_vertex_count_is_refused(tmp_path):
    ob = grid_mesh("Grid")
    modifier = ob.modifiers.new("Decimate", 'DECIMATE')
    modifier.ratio = 0.5
    modifier.keyframe_insert("ratio", frame=2)
    modifier.ratio = 0.9
    modifier.keyframe_insert("ratio", frame=10)
    with pytest.raises(RuntimeError, match="vertex count"):
        bpy.ops.animtools.bake_noise_displacement(filepath=str(tmp_path / "a.pc2"), **SETTINGS)
    assert not (tmp_path / "a.pc2").exists()


def test_shape_key_bake_matches_the_core(core):
    ob = grid_mesh("Grid")
    want = expected(core, ob)
    assert bpy.ops.animtools.bake_noise_displacement(output='SHAPE_KEYS', **SETTINGS) == {'FINISHED'}
    blocks = ob.data.shape_keys.key_blocks
    assert len(blocks) == 10
    for frame in (2, 6):
        bpy.context.scene.frame_set(frame)
        np.testing.assert_allclose(evaluated_points(ob), want[frame], atol=1e-6)


def test_vertex_group_masks_the_displacement(core, tmp_path):
    ob = grid_mesh("Grid")
    group = ob.vertex_groups.new(name="Mask")
    group.add([0, 1, 2], 1.0, 'REPLACE')
    path = tmp_path / "m.pc2"
    assert bpy.ops.animtools.bake_noise_displacement(filepath=str(path), vertex_group="Mask", **SETTINGS) == {'FINISHED'}
    _, _, samples = core.pc2.read_pc2(path)
    rest, _ = rest_arrays(ob)
    moved = np.any(samples != rest.astype(np.float32), axis=(0, 2))
    assert set(np.flatnonzero(moved)) <= {0, 1, 2} and moved[:3].any()


def test_preview_shows_the_current_frame_and_hides_cleanly(core):
    ob = grid_mesh("Grid")
    noise = bpy.context.scene.animtools_noise
    for name, value in SETTINGS.items():
        setattr(noise, name, value)
    bpy.context.scene.frame_set(4)
    assert bpy.ops.animtools.noise_preview() == {'FINISHED'}
    want = expected(core, ob)
    np.testing.assert_allclose(evaluated_points(ob), want[4], atol=1e-6)
    bpy.context.scene.frame_set(7)
    np.testing.assert_allclose(evaluated_points(ob), want[7], atol=1e-6)
    assert bpy.ops.animtools.noise_preview() == {'FINISHED'}
    assert ob.data.shape_keys is None and not noise.preview


def test_panel_settings_reach_both_bake_buttons(addon_package):
    copy_settings = importlib.import_module(f"{addon_package}.operators.noise_data").copy_settings
    noise = bpy.context.scene.animtools_noise
    displacement = dict(direction='VECTOR', space='WORLD', vertex_group="mask", output='SHAPE_KEYS',
                        filepath="//caches/{object}.pc2")
    for name, value in {**SETTINGS, **displacement}.items():
        setattr(noise, name, value)
    window_manager = bpy.context.window_manager
    bake = window_manager.operator_properties_last("animtools.bake_noise_displacement")
    wobble = window_manager.operator_properties_last("animtools.bake_noise_transform")
    copy_settings(noise, bake)
    copy_settings(noise, wobble)
    for name, value in {**SETTINGS, **displacement}.items():
        assert getattr(bake, name) == pytest.approx(value) if isinstance(value, float) else getattr(bake, name) == value
    for name, value in SETTINGS.items():
        assert getattr(wobble, name) == pytest.approx(value)
    assert "direction" not in wobble.bl_rna.properties


def test_transform_noise_keys_follow_the_core_and_differ_per_object(core, make_empty):
    a, b = make_empty("A", location=(1.0, 2.0, 3.0)), make_empty("B")
    assert bpy.ops.animtools.bake_noise_transform(location=0.5, rotation=0.2, scale=0.0, **SETTINGS) == {'FINISHED'}
    settings = core.noise_animation.NoiseSettings(amplitude=0.3, frequency=1.5, octaves=3, mode='FRACTAL', seed=7,
                                                  speed=0.1, loop_period=8.0, frame_start=2.0)
    frames = np.arange(2.0, 11.0)
    wobble = core.noise_animation.transform_noise(settings, ["A", "B"], frames, {"location": 0.5, "rotation": 0.2})
    for frame in (2, 7):
        bpy.context.scene.frame_set(frame)
        np.testing.assert_allclose(np.array(a.location), np.array([1.0, 2.0, 3.0]) + wobble["location"][0, frame - 2],
                                   atol=1e-5)
        np.testing.assert_allclose(np.array(b.rotation_euler), wobble["rotation"][1, frame - 2], atol=1e-5)
    assert not np.allclose(wobble["location"][0], wobble["location"][1])
    assert a.animation_data is not None and tuple(a.scale) == (1.0, 1.0, 1.0)


def test_transform_noise_refuses_quaternions_and_no_channels(make_empty):
    ob = make_empty("Q")
    ob.rotation_mode = 'QUATERNION'
    with pytest.raises(RuntimeError, match="QUATERNION"):
        bpy.ops.animtools.bake_noise_transform(rotation=0.1, **SETTINGS)
    with pytest.raises(RuntimeError, match="at least one channel"):
        bpy.ops.animtools.bake_noise_transform(location=0.0, rotation=0.0, scale=0.0, **SETTINGS)
    assert ob.animation_data is None
