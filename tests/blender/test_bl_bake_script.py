"""scripts/bake.py, run the way a render farm runs it: in a separate Blender."""

import math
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
