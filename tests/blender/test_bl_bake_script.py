"""scripts/bake.py, run the way a render farm runs it: in a separate Blender."""

import math
import subprocess
from pathlib import Path

import bpy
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
    assert result.returncode == 1
    assert "no such .blend file" in result.stderr


def test_path_bake_keys_the_object_along_the_spline(tmp_path, make_empty):
    for index, location in enumerate([(0, 0, 0), (4, 0, 0), (4, 4, 0), (0, 4, 2)]):
        make_empty(f"Stop{index}", location=location)
    make_empty("Runner")
    path = tmp_path / "path.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    result = bake("--blend", path, "path", "--points", "Stop0,Stop1,Stop2,Stop3", "--animate", "Runner",
                  "--kind", "centripetal", "--end", "24", "--follow")
    assert result.returncode == 0, result.stderr
    bpy.ops.wm.open_mainfile(filepath=str(path))
    runner = bpy.data.objects["Runner"]
    bpy.context.scene.frame_set(24)
    assert tuple(runner.matrix_world.translation) == pytest.approx((0.0, 4.0, 2.0), abs=1e-5)
    assert any(ob.name.startswith("Path") for ob in bpy.data.objects)
