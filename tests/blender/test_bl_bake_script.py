"""scripts/bake.py, run the way a render farm runs it: in a separate Blender."""

import contextlib
import importlib
import io
import json
import math
import os
import subprocess
from pathlib import Path

import bpy
import numpy as np
import pytest

import blender_session

BAKE = Path(__file__).resolve().parents[2] / "scripts" / "bake.py"


@pytest.fixture
def scene_file(tmp_path, make_empty):
    make_empty("Head")
    make_empty("Goal", rotation=(0.0, 0.0, math.radians(90)))
    path = tmp_path / "shot.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    return path


def bake(*arguments):
    return subprocess.run(blender_session.blender_command(BAKE, *map(str, arguments)),
                          capture_output=True, text=True)


def test_slerp_bake_saves_keys_into_the_file(scene_file):
    result = bake("--blend", scene_file, "slerp", "--object", "Head", "--target", "Goal", "--end", "11")
    assert result.returncode == 0, result.stderr
    assert "saved" in result.stdout
    bpy.ops.wm.open_mainfile(filepath=str(scene_file))
    head = bpy.data.objects["Head"]
    bpy.context.scene.frame_set(6)
    assert head.rotation_quaternion.angle == pytest.approx(math.radians(45), abs=1e-5)
    assert not list(scene_file.parent.glob(".*animtools-bake*"))


def test_output_option_leaves_the_source_untouched(scene_file, tmp_path):
    original = scene_file.read_bytes()
    output = tmp_path / "baked.blend"
    result = bake("--blend", scene_file, "--output", output, "slerp",
                  "--object", "Head", "--target", "Goal", "--end", "5")
    assert result.returncode == 0, result.stderr
    assert scene_file.read_bytes() == original
    assert output.is_file()


@pytest.mark.parametrize("arguments, code, message", [
    (("slerp", "--object", "Head", "--target", "Goal"), 2, "the following arguments are required: --end"),
    (("twirl",), 2, "invalid choice: 'twirl'"),
    ((), 2, "usage:"),
    (("slerp", "--object", "Nobody", "--target", "Goal", "--end", "5"), 1, "no object named 'Nobody'"),
    (("slerp", "--object", "Head", "--target", "Goal", "--start", "9", "--end", "5"), 1, "must come after"),
])
def test_bad_arguments_exit_non_zero_and_save_nothing(scene_file, arguments, code, message):
    original = scene_file.read_bytes()
    result = bake("--blend", scene_file, *arguments)
    assert result.returncode == code
    assert message in result.stderr
    assert scene_file.read_bytes() == original


def test_missing_blend_file_is_reported(tmp_path):
    result = bake("--blend", tmp_path / "nope.blend", "slerp", "--object", "A", "--target", "B", "--end", "3")
    assert result.returncode == 2
    assert "no such .blend file" in result.stderr


def test_path_bake_keys_the_object_along_the_spline(tmp_path, make_empty):
    for index, location in enumerate([(0, 0, 0), (4, 0, 0), (4, 4, 0), (0, 4, 2)]):
        make_empty(f"Stop{index}", location=location)
    make_empty("Runner")
    path = tmp_path / "path.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    result = bake("--blend", path, "path", "--points", "Stop0,Stop1,Stop2,Stop3", "--object", "Runner",
                  "--kind", "centripetal", "--end", "24", "--follow")
    assert result.returncode == 0, result.stderr
    bpy.ops.wm.open_mainfile(filepath=str(path))
    runner = bpy.data.objects["Runner"]
    bpy.context.scene.frame_set(24)
    assert tuple(runner.matrix_world.translation) == pytest.approx((0.0, 4.0, 2.0), abs=1e-5)
    assert any(ob.name.startswith("Path") for ob in bpy.data.objects)


def noise_scene(folder, name):
    import bmesh

    shape = bmesh.new()
    bmesh.ops.create_icosphere(shape, subdivisions=2, radius=1.0)
    mesh = bpy.data.meshes.new("Rock")
    shape.to_mesh(mesh)
    shape.free()
    bpy.context.scene.collection.objects.link(bpy.data.objects.new("Rock", mesh))
    path = folder / f"{name}.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    return path


def test_noise_bakes_run_in_parallel_and_play_back_from_their_caches(tmp_path, core):
    import json

    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps({"amplitude": 0.05, "octaves": 3, "loop_period": 12, "objects": "*"}))
    files = [noise_scene(tmp_path, "shot_a"), noise_scene(tmp_path, "shot_b")]
    processes = [subprocess.Popen(blender_session.blender_command(
        BAKE, "--blend", str(path), "noise", "--spec", str(spec), "--seed", str(index), "--start", "1",
        "--end", "12", "--cache", f"//cache/{path.stem}_{{object}}.pc2"), stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True) for index, path in enumerate(files)]
    for process in processes:
        _, stderr = process.communicate(timeout=300)
        assert process.returncode == 0, stderr
    caches = [tmp_path / "cache" / f"{path.stem}_Rock.pc2" for path in files]
    samples = [core.io.read_pc2(cache)[2] for cache in caches]
    assert samples[0].shape == (12, 42, 3) and not np.array_equal(samples[0], samples[1])
    bpy.ops.wm.open_mainfile(filepath=str(files[1]))
    rock = bpy.data.objects["Rock"]
    assert rock.modifiers["AnimTools Noise Cache"].filepath == "//cache/shot_b_Rock.pc2"
    bpy.context.scene.frame_set(5)
    evaluated = rock.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    played = np.array([v.co[:] for v in evaluated.vertices], dtype=np.float32)
    np.testing.assert_array_equal(played, samples[1][4])


def test_noise_bake_refuses_unknown_settings(tmp_path):
    path = noise_scene(tmp_path, "shot")
    original = path.read_bytes()
    spec = tmp_path / "spec.json"
    spec.write_text('{"amplitud": 0.1}')
    result = bake("--blend", path, "noise", "--spec", spec)
    assert result.returncode == 2 and "unknown noise setting" in result.stderr
    result = bake("--blend", path, "noise", "--objects", "Rock", "--start", "5", "--end", "5")
    assert result.returncode == 1 and "must come after" in result.stderr
    assert path.read_bytes() == original and not (tmp_path / "noise").exists()


def test_ik_bake_keys_a_dh_armature(tmp_path, core):
    import mathutils

    bpy.ops.animtools.dh_build_armature(source='PUMA560')
    chain = core.kinematics.PRESETS["puma560"]
    goal = bpy.data.objects.new("Goal", None)
    bpy.context.scene.collection.objects.link(goal)
    pose = chain.tool_pose(np.array([0.3, -0.4, 0.2, 0.5, 0.6, -0.2]))
    goal.matrix_world = mathutils.Matrix(pose.tolist())
    path = tmp_path / "rig.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    result = bake("--blend", path, "ik", "--armature", "Puma 560", "--target", "Goal", "--end", "3")
    assert result.returncode == 0, result.stderr
    bpy.ops.wm.open_mainfile(filepath=str(path))
    armature = bpy.data.objects["Puma 560"]
    bpy.context.scene.frame_set(2)
    tool = armature.pose.bones[armature.animtools_dh.tool_bone]
    np.testing.assert_allclose(np.array(armature.matrix_world @ tool.head), pose[:3, 3], atol=1e-5)


def test_any_noise_spec_bakes_or_exits_with_one_line_and_saves_nothing(tmp_path, monkeypatch, addon_package):
    """bake.py's own ``main`` in this process (a subprocess per example would take minutes)."""
    import contextlib
    import importlib.util
    import io

    from hypothesis import HealthCheck, given, settings

    from _strategies import bake_noise_specs

    specification = importlib.util.spec_from_file_location("animtools_bake_script", BAKE)
    script = importlib.util.module_from_spec(specification)
    specification.loader.exec_module(script)
    files = importlib.import_module(f"{addon_package}.operators._files")
    # The test process keeps its own signal handlers.
    monkeypatch.setattr(files, "install_signal_handlers", lambda on_interrupt: None)
    source = noise_scene(tmp_path, "shot")
    cache = tmp_path / "cache"
    cache.mkdir()

    @settings(max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
    @given(bake_noise_specs(objects=("Rock",), cache_folder=str(cache)))
    def check(text):
        original = source.read_bytes()
        (tmp_path / "spec.json").write_text(text)
        stderr = io.StringIO()
        with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(io.StringIO()):
            try:
                code = script.main(["bake.py", "--", "--blend", str(source), "--output", str(tmp_path / "out.blend"),
                                    "noise", "--spec", str(tmp_path / "spec.json"), "--end", "3"])
            except SystemExit as exit_:  # argparse
                code = exit_.code
        message = stderr.getvalue()
        assert code in (0, 1, 2), (text, code, message)
        assert "Traceback" not in message, (text, message)
        if code:
            assert message.strip().startswith("bake.py: error: "), (text, message)
            assert len(message.strip().splitlines()) == 1, (text, message)
        assert source.read_bytes() == original

    check()
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)


# ---- the extension's batch commands, which bake.py wraps ----

def test_every_command_has_its_own_help(tmp_path):
    result = bake("--help")
    assert result.returncode == 0
    result = bake("noise", "--help")   # the command's own options, through the wrapper
    assert result.returncode == 0 and "--chunk" in result.stdout and "--objects" in result.stdout
    batch = importlib.import_module(f"{blender_session.enabled_package()}.batch")
    for command in batch.COMMANDS:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            assert batch.main([command, "--help"]) == 0
        assert f"animtools {command}" in out.getvalue() and "--spec" in out.getvalue(), command


def test_saving_over_the_scene_leaves_no_backup_or_temporary_file(scene_file):
    # Blender keeps a file it saves over as <name>.blend1; the atomic save must not leave one behind.
    result = bake("slerp", scene_file, "--object", "Head", "--target", "Goal", "--end", "5")
    assert result.returncode == 0, result.stderr
    assert sorted(path.name for path in scene_file.parent.iterdir()) == ["shot.blend"]
    assert oct(scene_file.stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask():
    current = os.umask(0o022)
    os.umask(current)
    return current


def test_a_spec_gives_the_settings_a_keyframe_farm_job_passes(scene_file, tmp_path):
    spec = tmp_path / "slerp.json"
    spec.write_text(json.dumps({"object": "Head", "target": "Goal", "frame_start": 1, "frame_end": 11}))
    result = bake("slerp", scene_file, "--spec", spec, "--output", tmp_path / "{scene}_baked.blend")
    assert result.returncode == 0, result.stderr
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "shot_baked.blend"))
    bpy.context.scene.frame_set(6)
    assert bpy.data.objects["Head"].rotation_quaternion.angle == pytest.approx(math.radians(45), abs=1e-5)
    spec.write_text(json.dumps({"object": "Head", "target": "Goal", "frame_ending": 11}))
    result = bake("slerp", scene_file, "--spec", spec)
    assert result.returncode == 2 and "unknown slerp setting(s) ['frame_ending']" in result.stderr


def _fcurve_values(ob, data_path, frames):
    action = ob.animation_data.action
    curves = [curve for curve in _action_fcurves(action) if curve.data_path == data_path]
    return np.array([[curve.evaluate(frame) for curve in sorted(curves, key=lambda c: c.array_index)]
                     for frame in frames])


def _action_fcurves(action):
    if hasattr(action, "layers") and action.layers:
        return [curve for layer in action.layers for strip in layer.strips
                for bag in strip.channelbags for curve in bag.fcurves]
    return list(action.fcurves)


@pytest.mark.parametrize("command, options, operator, properties, data_path", [
    ("dynamics", ("--objects", "Head", "--frames", "1-20", "--stiffness", "4", "--method", "rk4"),
     "bake_dynamics", dict(objects="Head", use_scene_range=False, frame_start=1, frame_end=20, stiffness=4.0,
                           method='RK4'), "location"),
    ("noise-transform", ("--objects", "Head", "--frames", "1-20", "--location", "0.5", "--seed", "3"),
     "bake_noise_transform", dict(objects="Head", frame_start=1, frame_end=20, location=0.5, seed=3), "location"),
])
def test_keyframe_commands_key_what_their_operator_keys(scene_file, tmp_path, command, options, operator,
                                                        properties, data_path):
    bpy.data.objects["Head"].location = (0.0, 0.0, 3.0)
    bpy.ops.wm.save_as_mainfile(filepath=str(scene_file))
    result = bake(command, scene_file, *options, "--output", tmp_path / "baked.blend")
    assert result.returncode == 0, result.stderr
    frames = np.arange(1, 21, dtype=float)
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "baked.blend"))
    baked = _fcurve_values(bpy.data.objects["Head"], data_path, frames)
    bpy.ops.wm.open_mainfile(filepath=str(scene_file))
    assert getattr(bpy.ops.animtools, operator)(**properties) == {'FINISHED'}
    expected = _fcurve_values(bpy.data.objects["Head"], data_path, frames)
    assert np.ptp(expected, axis=0).max() > 0.01, "the bake moves the object"
    np.testing.assert_array_equal(baked, expected)


def test_the_command_line_command_is_registered_while_the_extension_is_enabled(addon_package):
    import addon_utils

    batch = importlib.import_module(f"{addon_package}.batch")
    assert batch._handle is not None
    addon_utils.disable(addon_package, default_set=True)
    try:
        assert batch._handle is None
    finally:
        addon_utils.enable(addon_package, default_set=True, persistent=True)
    batch = importlib.import_module(f"{addon_package}.batch")
    assert batch._handle is not None


@pytest.mark.skipif(not bpy.app.binary_path, reason="`blender -c` needs a Blender executable, not the bpy module")
def test_blender_runs_the_registered_command(tmp_path, scene_file):
    import _farm

    blender = _farm.stand_in_blender(tmp_path / "bin")
    result = subprocess.run([str(blender), "-c", "animtools", "--help"], capture_output=True, text=True)
    assert result.returncode == 0 and "colliders" in result.stdout, result.stderr
    result = subprocess.run([str(blender), "-c", "animtools", "slerp", str(scene_file), "--object", "Head",
                             "--target", "Goal", "--end", "5"], capture_output=True, text=True)
    assert result.returncode == 0 and "saved" in result.stdout, result.stderr
    result = subprocess.run([str(blender), "-c", "animtools", "slerp", str(scene_file), "--object", "Nobody",
                             "--target", "Goal", "--end", "5"], capture_output=True, text=True)
    assert result.returncode == 1 and "no object named 'Nobody'" in result.stderr
