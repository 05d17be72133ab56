"""Files AnimTools writes: atomic, all-or-nothing, umask-respecting, cleaned up after interruptions."""

import contextlib
import errno
import importlib
import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import bmesh
import bpy
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import blender_session

BAKE = Path(__file__).resolve().parents[2] / "scripts" / "bake.py"
SETTINGS = dict(amplitude=0.1, octaves=2, frame_start=1, frame_end=6)


@pytest.fixture(scope="session")
def files(addon_package):
    return importlib.import_module(f"{addon_package}.operators._files")


@contextlib.contextmanager
def umask(value):
    previous = os.umask(value)
    try:
        yield
    finally:
        os.umask(previous)


def grid(name, size=4, scale=1.0):
    shape = bmesh.new()
    bmesh.ops.create_grid(shape, x_segments=size, y_segments=size, size=scale)
    mesh = bpy.data.meshes.new(name)
    shape.to_mesh(mesh)
    shape.free()
    ob = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(ob)
    return ob


def temporaries(folder):
    return sorted(p.name for p in Path(folder).iterdir() if ".animtools-" in p.name)


def mode(path):
    return stat.S_IMODE(os.stat(path).st_mode)


# -- the writing mechanism -------------------------------------------------------------------------


@pytest.mark.parametrize("mask, expected", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_new_files_get_the_mode_the_umask_allows(files, tmp_path, mask, expected):
    with umask(mask):
        with files.atomic_output(tmp_path / "out.txt") as temporary:
            Path(temporary).write_text("x")
    assert mode(tmp_path / "out.txt") == expected


def test_a_replaced_file_keeps_its_mode_and_a_read_only_one_is_refused(files, tmp_path):
    target = tmp_path / "table.json"
    target.write_text("old")
    os.chmod(target, 0o640)
    with umask(0o022), files.atomic_output(target) as temporary:
        Path(temporary).write_text("new")
    assert target.read_text() == "new" and mode(target) == 0o640
    os.chmod(target, 0o444)
    with pytest.raises(files.FileOutputError, match="read-only"):
        with files.atomic_output(target) as temporary:
            Path(temporary).write_text("newer")
    assert target.read_text() == "new" and temporaries(tmp_path) == []


def test_staged_files_replace_their_targets_together_or_not_at_all(files, tmp_path):
    targets = [tmp_path / f"{name}.pc2" for name in "abc"]
    for target in targets:
        target.write_text("old")
    with pytest.raises(RuntimeError, match="third failed"):
        with files.staged_outputs() as staged:
            for index, target in enumerate(targets):
                Path(staged.add(target)).write_text("new")
                if index == 2:
                    raise RuntimeError("third failed")
    assert [t.read_text() for t in targets] == ["old"] * 3 and temporaries(tmp_path) == []
    with files.staged_outputs() as staged:
        for target in targets:
            Path(staged.add(target)).write_text("new")
    assert [t.read_text() for t in targets] == ["new"] * 3 and temporaries(tmp_path) == []


def test_a_rename_failing_part_way_puts_the_replaced_files_back(files, tmp_path, monkeypatch):
    targets = [tmp_path / f"{name}.pc2" for name in "ab"]
    for target in targets:
        target.write_text("old")
    real_replace, calls = os.replace, []

    def failing_replace(source, destination):
        calls.append(destination)
        if len(calls) == 2:
            raise OSError(errno.EIO, "Input/output error")
        real_replace(source, destination)

    monkeypatch.setattr(files.os, "replace", failing_replace)
    with pytest.raises(files.FileOutputError, match="Cannot write"):
        with files.staged_outputs() as staged:
            for target in targets:
                Path(staged.add(target)).write_text("new")
    monkeypatch.undo()
    assert [t.read_text() for t in targets] == ["old", "old"] and temporaries(tmp_path) == []


def test_file_system_errors_become_messages_naming_the_file(files, tmp_path):
    (tmp_path / "folder.pc2").mkdir()
    with pytest.raises(files.FileOutputError, match="it is a folder"):
        files.check_target(tmp_path / "folder.pc2")
    with pytest.raises(files.FileOutputError, match="Cannot write '/proc/animtools.pc2'"):
        with files.atomic_output("/proc/animtools.pc2"):
            pass

    def full_disk():
        with files.atomic_output(tmp_path / "full.pc2"):
            raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(files.FileOutputError, match=r"full.pc2': the disk is full"):
        full_disk()
    assert temporaries(tmp_path) == [] and not (tmp_path / "full.pc2").exists()


def test_temporaries_of_dead_processes_are_removed_by_the_next_write(files, tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead_pid = int(dead.stdout)
    alive = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        stale = tmp_path / f".cache.pc2.animtools-{dead_pid}-0123abcd.tmp"
        running = tmp_path / f".cache.pc2.animtools-{alive.pid}-4567abcd.tmp"
        unrelated = tmp_path / ".other.tmp"
        for path in (stale, running, unrelated):
            path.write_text("partial")
        with files.atomic_output(tmp_path / "cache.pc2") as temporary:
            Path(temporary).write_text("done")
        assert not stale.exists() and running.exists() and unrelated.exists()
    finally:
        alive.kill()
        alive.wait()


@given(st.text(max_size=20), st.text(max_size=20))
def test_different_object_names_never_share_a_cache_file(files, first, second):
    name = files.file_name_for(first)
    assert name and not name.startswith(".") and "/" not in name and "\\" not in name and "\0" not in name
    if first != second:
        assert name != files.file_name_for(second)


# -- noise bakes -----------------------------------------------------------------------------------


def test_names_that_clean_alike_get_caches_of_their_own(core, tmp_path):
    names = ["Rock.001", "Rock_001", "Rock 001", "Rock/001", "Rock:001"]
    for index, name in enumerate(names):
        grid(name, scale=1.0 + index)
    template = str(tmp_path / "{object}.pc2")
    assert bpy.ops.animtools.bake_noise_displacement(objects=",".join(names), filepath=template,
                                                     **SETTINGS) == {'FINISHED'}
    paths = [bpy.path.abspath(bpy.data.objects[n].modifiers["AnimTools Noise Cache"].filepath) for n in names]
    assert len(set(paths)) == len(names)
    for index, path in enumerate(paths):
        rest = np.empty(3 * 25)
        bpy.data.objects[names[index]].data.vertices.foreach_get("co", rest)
        first_frame = core.io.read_pc2(path)[2][0]
        # Each cache holds its own object's shape (the grids differ in size).
        assert np.abs(first_frame - rest.reshape(-1, 3)).max() <= SETTINGS["amplitude"] * 1.0001


def test_a_cache_another_object_plays_is_not_overwritten(tmp_path):
    grid("Rock")
    other = grid("Boulder")
    assert bpy.ops.animtools.bake_noise_displacement(objects="Boulder", filepath=str(tmp_path / "rock.pc2"),
                                                     **SETTINGS) == {'FINISHED'}
    before = (tmp_path / "rock.pc2").read_bytes()
    with pytest.raises(RuntimeError, match="'Boulder' already plays the cache"):
        bpy.ops.animtools.bake_noise_displacement(objects="Rock", filepath=str(tmp_path / "rock.pc2"), **SETTINGS)
    assert (tmp_path / "rock.pc2").read_bytes() == before and not bpy.data.objects["Rock"].modifiers
    assert other.modifiers["AnimTools Noise Cache"]


def test_a_failing_later_mesh_keeps_every_earlier_cache(tmp_path):
    grid("A"), grid("B")
    template = str(tmp_path / "{object}.pc2")
    assert bpy.ops.animtools.bake_noise_displacement(objects="A,B", filepath=template, **SETTINGS) == {'FINISHED'}
    before = {name: (tmp_path / f"{name}.pc2").read_bytes() for name in "AB"}
    b = bpy.data.objects["B"]
    decimate = b.modifiers.new("Decimate", 'DECIMATE')
    decimate.ratio = 0.9
    decimate.keyframe_insert("ratio", frame=1)
    decimate.ratio = 0.3
    decimate.keyframe_insert("ratio", frame=6)
    with pytest.raises(RuntimeError, match="changes its vertex count"):
        bpy.ops.animtools.bake_noise_displacement(objects="A,B", filepath=template, seed=9, **SETTINGS)
    assert {name: (tmp_path / f"{name}.pc2").read_bytes() for name in "AB"} == before
    assert temporaries(tmp_path) == []


def test_a_full_disk_mid_bake_keeps_the_old_caches(core, tmp_path, monkeypatch, addon_package):
    grid("A"), grid("B")
    template = str(tmp_path / "{object}.pc2")
    bpy.ops.animtools.bake_noise_displacement(objects="A,B", filepath=template, **SETTINGS)
    before = {name: (tmp_path / f"{name}.pc2").read_bytes() for name in "AB"}
    pc2 = importlib.import_module(f"{addon_package}.animtools.io._pc2")
    real_write, written = pc2.PC2Writer.write, []

    def write_until_full(self, points):
        written.append(1)
        if len(written) == 9:  # the third frame of the second mesh
            raise OSError(errno.ENOSPC, "No space left on device")
        real_write(self, points)

    monkeypatch.setattr(pc2.PC2Writer, "write", write_until_full)
    with pytest.raises(RuntimeError, match=r"B.pc2': the disk is full"):
        bpy.ops.animtools.bake_noise_displacement(objects="A,B", filepath=template, seed=3, **SETTINGS)
    assert {name: (tmp_path / f"{name}.pc2").read_bytes() for name in "AB"} == before
    assert temporaries(tmp_path) == []


@pytest.fixture
def small_disk(tmp_path):
    """A 256 KiB tmpfs (root only; elsewhere the patched writer above covers the same path)."""
    mount = tmp_path / "small"
    mount.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(mount)],
                                           capture_output=True).returncode:
        pytest.skip("mounting a small tmpfs needs root")
    yield mount
    subprocess.run(["umount", "-l", str(mount)], check=False)


def test_a_really_full_disk_is_reported_and_keeps_the_old_cache(small_disk):
    grid("Big", size=60)  # 3721 vertices: 44 KiB a frame
    template = str(small_disk / "{object}.pc2")
    assert bpy.ops.animtools.bake_noise_displacement(objects="Big", filepath=template,
                                                     **dict(SETTINGS, frame_end=3)) == {'FINISHED'}
    before = (small_disk / "Big.pc2").read_bytes()
    with pytest.raises(RuntimeError, match="the disk is full"):
        bpy.ops.animtools.bake_noise_displacement(objects="Big", filepath=template, **dict(SETTINGS, frame_end=10))
    assert (small_disk / "Big.pc2").read_bytes() == before and temporaries(small_disk) == []


@pytest.mark.parametrize("template, message", [
    ("", "No cache file given"),
    ("  ", "No cache file given"),
    ("{folder}", "is a folder"),
    ("{folder}/{{object}}", "is a folder"),
    ("{folder}/{{object}}.pc2", "is a folder"),
    ("/proc/animtools/{{object}}.pc2", "Cannot create folder '/proc/animtools'"),
])
def test_unusable_cache_paths_are_refused_before_baking(tmp_path, template, message):
    grid("Rock")
    (tmp_path / "Rock").mkdir()
    (tmp_path / "Rock.pc2").mkdir()
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.animtools.bake_noise_displacement(objects="Rock", filepath=template.format(folder=tmp_path),
                                                  **SETTINGS)
    assert not bpy.data.objects["Rock"].modifiers


def test_caches_and_exports_follow_the_umask(tmp_path):
    grid("Rock")
    with umask(0o022):
        bpy.ops.animtools.bake_noise_displacement(objects="Rock", filepath=str(tmp_path / "rock.pc2"), **SETTINGS)
        bpy.ops.animtools.dh_build_armature(source='PUMA560')
        assert bpy.ops.animtools.dh_export(filepath=str(tmp_path / "puma.json")) == {'FINISHED'}
    assert mode(tmp_path / "rock.pc2") == 0o644 and mode(tmp_path / "puma.json") == 0o644


def test_dh_export_onto_a_folder_or_a_read_only_file_is_refused(tmp_path):
    bpy.ops.animtools.dh_build_armature(source='PUMA560')
    (tmp_path / "folder.json").mkdir()
    with pytest.raises(RuntimeError, match="is a folder"):
        bpy.ops.animtools.dh_export(filepath=str(tmp_path / "folder.json"))
    locked = tmp_path / "locked.json"
    locked.write_text("{}")
    os.chmod(locked, 0o444)
    with pytest.raises(RuntimeError, match="read-only"):
        bpy.ops.animtools.dh_export(filepath=str(locked))
    assert locked.read_text() == "{}"


# -- the bake script ------------------------------------------------------------------------------


def bake(*arguments, popen=False):
    command = blender_session.blender_command(BAKE, *map(str, arguments))
    if popen:
        return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return subprocess.run(command, capture_output=True, text=True, timeout=300)


def rock_file(folder, size=4, name="shot"):
    grid("Rock", size=size)
    path = folder / f"{name}.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    return path


def test_output_option_of_a_noise_bake_is_not_shadowed(tmp_path):
    source = rock_file(tmp_path)
    original = source.read_bytes()
    output = tmp_path / "baked.blend"
    result = bake("--blend", source, "--output", output, "noise", "--objects", "Rock", "--output-kind", "PC2",
                  "--start", "1", "--end", "4", "--cache", "//cache/{object}.pc2")
    assert result.returncode == 0, result.stderr
    assert source.read_bytes() == original
    bpy.ops.wm.open_mainfile(filepath=str(output))
    assert bpy.data.objects["Rock"].modifiers["AnimTools Noise Cache"].filepath == "//cache/Rock.pc2"


@pytest.mark.parametrize("spec, message", [
    ('{"amplitude": "big"}', "amplitude must be a number"),
    ("null", "must hold a JSON object of settings, not NoneType"),
    ('{"mode": "LOUD"}', "mode must be one of NOISE, TURBULENCE, FRACTAL"),
    ('{"objects": 5}', "objects must be"),
    ('{"octaves": 2.5}', "octaves must be a whole number"),
    ("[" * 100000 + "]" * 100000, "nested too deeply"),
    ("{", "not valid JSON"),
    ('{"amplitud": 0.1}', "unknown noise setting"),
])
def test_bad_specs_exit_2_with_one_line(tmp_path, spec, message):
    source = rock_file(tmp_path)
    original = source.read_bytes()
    (tmp_path / "spec.json").write_text(spec)
    result = bake("--blend", source, "noise", "--spec", tmp_path / "spec.json")
    assert result.returncode == 2, result.stderr
    assert message in result.stderr and "Traceback" not in result.stderr
    assert source.read_bytes() == original


def test_a_spec_with_a_byte_order_mark_is_read(tmp_path):
    source = rock_file(tmp_path)
    (tmp_path / "spec.json").write_bytes(b"\xef\xbb\xbf" + json.dumps(
        {"objects": ["Rock"], "frame_end": 3, "filepath": "//{object}.pc2"}).encode())
    result = bake("--blend", source, "noise", "--spec", tmp_path / "spec.json")
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "Rock.pc2").is_file()


def test_bad_inputs_and_outputs_exit_2(tmp_path):
    source = rock_file(tmp_path)
    (tmp_path / "folder.blend").mkdir()
    (tmp_path / "text.blend").write_text("not a blend")
    cases = [
        (("--blend", source, "--output", tmp_path / "folder.blend"), "it is a folder"),
        (("--blend", source, "--output", tmp_path / "missing" / "out.blend"), "does not exist"),
        (("--blend", tmp_path / "text.blend"), "cannot open"),
        (("--blend", tmp_path / "nope.blend"), "no such .blend file"),
    ]
    for arguments, message in cases:
        result = bake(*arguments, "noise", "--objects", "Rock", "--end", "3")
        assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr, \
            (arguments, result.stderr)


def start_long_bake(tmp_path):
    """A bake.py noise bake that runs for several seconds, and its cache folder once it writes."""
    source = rock_file(tmp_path, size=150)
    cache = tmp_path / "cache"
    cache.mkdir()
    (cache / "Rock.pc2").write_bytes(b"the old cache")
    process = bake("--blend", source, "noise", "--objects", "Rock", "--start", "1", "--end", "2000",
                   "--octaves", "6", "--speed", "0.3", "--cache", "//cache/{object}.pc2", popen=True)
    deadline = time.monotonic() + 120
    while not temporaries(cache):
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "the bake never started writing"
        time.sleep(0.05)
    return source, cache, process


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, -signal.SIGTERM)])
def test_an_interrupted_bake_keeps_the_old_files_and_leaves_no_temporaries(tmp_path, signum, code):
    source, cache, process = start_long_bake(tmp_path)
    original = source.read_bytes()
    process.send_signal(signum)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == code, stderr
    assert (cache / "Rock.pc2").read_bytes() == b"the old cache"
    assert temporaries(cache) == [] and temporaries(tmp_path) == []
    assert source.read_bytes() == original
    if signum == signal.SIGINT:
        assert "interrupted" in stderr and "Traceback" not in stderr


def test_the_next_bake_removes_what_a_killed_bake_left(tmp_path):
    source, cache, process = start_long_bake(tmp_path)
    process.kill()
    process.communicate()
    assert temporaries(cache), "a killed process cannot clean up"
    result = bake("--blend", source, "noise", "--objects", "Rock", "--end", "2", "--cache", "//cache/{object}.pc2")
    assert result.returncode == 0, result.stderr
    assert temporaries(cache) == []
