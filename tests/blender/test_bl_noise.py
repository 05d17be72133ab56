"""Noise bakes: the Mesh Cache plays exactly what the core computed; keys carry the core's wobble."""

import importlib
import re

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
    settings = core.noise.NoiseSettings(amplitude=0.3, frequency=1.5, octaves=3, mode='fractal', seed=7,
                                        speed=0.1, loop_period=8.0, frame_start=2.0)
    out = core.noise.displacements(settings, points, np.array(list(frames), float), direction.lower(), normals)
    return {int(frame): (points + offset).astype(np.float32) for frame, offset in out}


@pytest.mark.parametrize("direction", ['NORMAL', 'Z', 'VECTOR'])
def test_pc2_bake_plays_back_exactly(core, tmp_path, direction):
    ob = grid_mesh("Grid")
    want = expected(core, ob, direction)
    path = tmp_path / "grid.pc2"
    assert bpy.ops.animtools.bake_noise_displacement(filepath=str(path), direction=direction, **SETTINGS) == {'FINISHED'}
    start, _, samples = core.io.read_pc2(path)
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
    _, _, samples = core.io.read_pc2(path)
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
    copy_settings = importlib.import_module(f"{addon_package}.operators.noise.settings").copy_settings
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
    settings = core.noise.NoiseSettings(amplitude=0.3, frequency=1.5, octaves=3, mode='fractal', seed=7,
                                        speed=0.1, loop_period=8.0, frame_start=2.0)
    frames = np.arange(2.0, 11.0)
    wobble = core.noise.transform_noise(settings, ["A", "B"], frames, {"location": 0.5, "rotation": 0.2})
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


# -- explicit validation: script values are refused by name, never clamped ---------------------------


def keyed_anything():
    return any(ob.animation_data is not None for ob in bpy.data.objects)


@pytest.mark.parametrize("options, message", [
    (dict(amplitude=-1.0), "amplitude must be a finite number >= 0, got -1"),
    (dict(amplitude=float("inf")), "amplitude must be a finite number >= 0, got inf"),
    (dict(amplitude=float("nan")), "amplitude must be a finite number >= 0, got nan"),
    (dict(octaves=99), "octaves must be a whole number from 1 to 24, got 99"),
    (dict(octaves=0), "octaves must be a whole number from 1 to 24, got 0"),
    (dict(frequency=0.0), "frequency must be a finite number > 0, got 0"),
    (dict(speed=-0.1), "speed must be a finite number >= 0, got -0.1"),
    (dict(seed=-1), "seed must be a string or an int >= 0, got -1"),
    (dict(loop_period=-8), "loop_period must be a finite number >= 0, got -8"),
    (dict(location=-1.0), "location amplitude must be a finite number >= 0, got -1"),
    (dict(location=float("inf")), "location amplitude must be a finite number >= 0, got inf"),
    (dict(rotation=float("nan")), "rotation amplitude must be a finite number >= 0, got nan"),
])
def test_transform_bake_refuses_values_it_used_to_clamp(make_empty, options, message):
    make_empty("A")
    with pytest.raises(RuntimeError, match=re.escape(message)):
        bpy.ops.animtools.bake_noise_transform(**{**SETTINGS, "location": 0.5, **options})
    assert not keyed_anything()


@pytest.mark.parametrize("channel, amplitude, value, message", [
    ("location", "location", (0.0, float("nan"), 0.0), "'B' has a NaN location[1] at frame 2"),
    ("location", "location", (float("inf"), 0.0, 0.0), "'B' has an infinite location[0] at frame 2"),
    ("scale", "scale", (1.0, 1.0, float("-inf")), "'B' has an infinite scale[2] at frame 2"),
    ("rotation_euler", "rotation", (float("nan"), 0.0, 0.0), "'B' has a NaN rotation_euler[0] at frame 2"),
])
def test_transform_bake_refuses_a_non_finite_transform_by_name(make_empty, channel, amplitude, value, message):
    make_empty("A")
    setattr(make_empty("B"), channel, value)
    with pytest.raises(RuntimeError, match=re.escape(message)):
        bpy.ops.animtools.bake_noise_transform(**{**SETTINGS, "location": 0.0, amplitude: 0.1})
    assert not keyed_anything()


def test_an_animated_nan_is_refused_at_its_frame(make_empty, addon_package):
    compat = importlib.import_module(f"{addon_package}.operators.compat")
    ob = make_empty("A")
    ob.keyframe_insert("location", index=2, frame=1)
    ob.location[2] = float("nan")
    ob.keyframe_insert("location", index=2, frame=6)
    with pytest.raises(RuntimeError, match=re.escape("'A' has a NaN location[2] at frame")):
        bpy.ops.animtools.bake_noise_transform(**{**SETTINGS, "location": 0.1})
    assert [len(curve.keyframe_points) for curve in compat.fcurves(ob)] == [2]


def test_displacement_bake_refuses_a_negative_amplitude(tmp_path):
    grid_mesh("Grid")
    with pytest.raises(RuntimeError, match=re.escape("amplitude must be a finite number >= 0, got -1")):
        bpy.ops.animtools.bake_noise_displacement(filepath=str(tmp_path / "a.pc2"), **{**SETTINGS, "amplitude": -1.0})
    assert not list(tmp_path.iterdir()) and not bpy.data.objects["Grid"].modifiers


# -- preview: all or nothing, and a stale preview is not hidden --------------------------------------


def panel_settings(**changes):
    noise = bpy.context.scene.animtools_noise
    for name, value in {**SETTINGS, **changes}.items():
        setattr(noise, name, value)
    return noise


def test_preview_with_a_bad_mesh_changes_no_mesh(core):
    good = grid_mesh("Good")
    bad = grid_mesh("Bad")
    bad.data.vertices[3].co = (float("nan"), 0.0, 0.0)
    noise = panel_settings()
    with pytest.raises(RuntimeError, match="'Bad': points contains NaN"):
        bpy.ops.animtools.noise_preview()
    assert good.data.shape_keys is None and bad.data.shape_keys is None and not noise.preview
    np.testing.assert_array_equal(evaluated_points(good), rest_arrays(good)[0])


def test_preview_that_cannot_follow_a_frame_keeps_its_shape_and_says_why(core, addon_package, caplog):
    preview = importlib.import_module(f"{addon_package}.operators.noise.preview")
    ob = grid_mesh("Grid")
    noise = panel_settings()
    scene = bpy.context.scene
    scene.frame_set(4)
    assert bpy.ops.animtools.noise_preview() == {'FINISHED'}
    want = expected(core, ob)
    noise.octaves = 99  # typed into the panel: no longer clamped
    with caplog.at_level("WARNING", logger=preview.__name__):
        scene.frame_set(5)
        scene.frame_set(6)
    np.testing.assert_allclose(evaluated_points(ob), want[4], atol=1e-6)  # the last good preview
    assert preview.stale_previews[scene.name_full].startswith("octaves must be a whole number from 1 to 24")
    # Logged once, not once per frame.
    assert [r.getMessage() for r in caplog.records].count(
        f"Noise preview of {scene.name_full!r} not updated: {preview.stale_previews[scene.name_full]}") == 1
    noise.octaves = 3
    scene.frame_set(7)
    np.testing.assert_allclose(evaluated_points(ob), want[7], atol=1e-6)
    assert scene.name_full not in preview.stale_previews


def loose_vertex_mesh():
    """A grid plus two loose vertices: one at the origin (Blender's normal: zero) and one off it
    (Blender's normal: its direction from the origin, which is no surface normal)."""
    ob = grid_mesh("Grid", size=3)
    mesh = ob.data
    count = len(mesh.vertices)
    mesh.vertices.add(2)
    mesh.vertices[count].co = (0.0, 0.0, 0.0)
    mesh.vertices[count + 1].co = (0.3, 0.2, 0.1)
    mesh.update()
    return ob, count


def test_preview_leaves_vertices_in_no_face_in_place(core):
    ob, count = loose_vertex_mesh()
    panel_settings()
    bpy.context.scene.frame_set(4)
    assert bpy.ops.animtools.noise_preview() == {'FINISHED'}
    points, normals = rest_arrays(ob)
    normals[count:] = 0.0
    settings = core.noise.NoiseSettings(amplitude=0.3, frequency=1.5, octaves=3, mode='fractal', seed=7,
                                        speed=0.1, loop_period=8.0, frame_start=2.0)
    ((_, offset),) = core.noise.displacements(settings, points, [4.0], 'normal', normals)
    shown = evaluated_points(ob)
    np.testing.assert_allclose(shown, points + offset, atol=1e-6)
    np.testing.assert_array_equal(shown[count:], points[count:])
    assert np.abs(shown[:count] - points[:count]).max() > 1e-3


@pytest.mark.parametrize("direction", ['NORMAL', 'Z'])
def test_bake_leaves_loose_vertices_in_place_along_normals_and_moves_them_along_axes(core, direction):
    ob, count = loose_vertex_mesh()
    assert bpy.ops.animtools.bake_noise_displacement(output='SHAPE_KEYS', direction=direction,
                                                     **SETTINGS) == {'FINISHED'}
    bpy.context.scene.frame_set(4)
    points = rest_arrays(ob)[0]
    moved = np.abs(evaluated_points(ob)[count:] - points[count:]).max(axis=1) > 0
    assert list(moved) == ([False, False] if direction == 'NORMAL' else [True, True])
