"""Render-farm jobs: the Open Job Description templates of farm/, run by ``openjd`` as a worker would.

``openjd check`` validates every template; ``openjd run`` runs their tasks
through the extension's batch commands on small scenes: a chunked noise bake
shared by two workers at once, merged into the cache a single bake writes
byte for byte, and a collider job.  The merge's refusals, killed and rerun
tasks, and bad input (missing files and objects, read-only folders, a full
disk) are checked on the batch commands themselves.
"""

import contextlib
import importlib
import io
import os
import signal
import subprocess
import time

import bpy
import numpy as np
import pytest

import _farm
from _farm import FARM

if _farm.openjd_site() is None:
    pytest.skip("openjd-cli (pinned in tests/requirements-*.txt) is not installed", allow_module_level=True)

TEMPLATES = sorted(path.parent.name for path in FARM.glob("*/template.yaml"))


@pytest.fixture
def batch(addon_package, monkeypatch):
    """The extension's batch package, its commands run in this process (signal handlers left alone)."""
    files = importlib.import_module(f"{addon_package}.operators._files")
    monkeypatch.setattr(files, "install_signal_handlers", lambda on_interrupt: None)
    return importlib.import_module(f"{addon_package}.batch")


def run(batch, *arguments):
    """(exit status, stdout, stderr) of one batch command run in this process."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = batch.main([str(argument) for argument in arguments])
    return status, out.getvalue(), err.getvalue()


def test_the_farm_folder_holds_a_job_bundle_per_job():
    import yaml

    assert TEMPLATES == ["colliders", "keyframe_bake", "noise_bake"]
    for name in TEMPLATES:
        values = yaml.safe_load((FARM / name / "parameter_values.yaml").read_text())
        assert {entry["name"] for entry in values["parameterValues"]} >= {"deadline:priority"}


@pytest.mark.parametrize("name", TEMPLATES)
def test_every_template_passes_openjd_check(name):
    result = _farm.openjd("check", FARM / name / "template.yaml")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "passes validation checks" in result.stdout


def test_a_broken_template_fails_openjd_check(tmp_path):
    # The check above can fail: a template whose step names a missing dependency does not pass.
    text = (FARM / "noise_bake" / "template.yaml").read_text().replace("dependsOn: BakeParts", "dependsOn: Nowhere")
    (tmp_path / "template.yaml").write_text(text)
    result = _farm.openjd("check", tmp_path / "template.yaml")
    assert result.returncode != 0


def _progress_values(log):
    return [float(line.split("openjd_progress:")[1]) for line in log.splitlines() if "openjd_progress:" in line]


def test_chunked_noise_bake_shared_by_two_workers_merges_into_the_single_bake_byte_for_byte(tmp_path, core):
    scene = _farm.make_meshes(tmp_path / "shot.blend", ["Rock", "Tree"], deform=("Tree",))
    blender = _farm.stand_in_blender(tmp_path / "bin")
    spec = tmp_path / "noise.json"
    spec.write_text('{"amplitude": 0.2, "octaves": 3, "seed": 7, "speed": 0.3}')
    out = tmp_path / "farm"
    parameters = _farm.job_parameters(SceneFiles=[scene], Objects=["Rock", "Tree"], FrameStart=1, FrameEnd=24,
                                      ChunkSize=8, Settings=spec, OutputDir=out, Blender=blender)
    chunks = [{"Scene": scene, "Object": name, "Frames": frames}
              for name in ("Rock", "Tree") for frames in ("1-8", "9-16", "17-24")]
    template = FARM / "noise_bake" / "template.yaml"
    workers = [_farm.openjd_popen("run", template, "--job-param", parameters, "--step", "BakeParts",
                                  "--tasks", _farm.tasks(*share)) for share in (chunks[0::2], chunks[1::2])]
    logs = [worker.communicate(timeout=120)[0] for worker in workers]
    for worker, log in zip(workers, logs):
        assert worker.returncode == 0, log
    assert all(_progress_values(log) and max(_progress_values(log)) == 100.0 for log in logs)
    merged = _farm.run_job("noise_bake", parameters, "--step", "Merge", "--no-run-dependencies")
    assert merged.returncode == 0, merged.stdout + merged.stderr

    # The same frames as one task: the operator's own bake, whole.
    single = tmp_path / "single"
    result = subprocess.run([str(blender), "-c", "animtools", "noise", str(scene), "--objects", "Rock", "Tree",
                             "--frames", "1-24", "--spec", str(spec), "--cache", f"{single}/{{object}}.pc2",
                             "--output", str(tmp_path / "single.blend")], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    for name in ("Rock", "Tree"):
        cache = out / "shot" / f"{name}.pc2"
        assert cache.read_bytes() == (single / f"{name}.pc2").read_bytes(), name
        start, rate, samples = core.io.read_pc2(cache)
        assert (start, rate, samples.shape[0]) == (1.0, 1.0, 24)
        assert len(list((out / "shot" / f"{name}.pc2.parts").glob("*.pc2"))) == 3
    # Everything the job wrote is readable by other users, and no temporary file is left.
    written = _farm.modes(out)
    assert set(written.values()) == {_farm.new_file_mode()}, written
    assert not [name for name in written if os.path.basename(name).startswith(".")]
    # The merged scene plays the cache through its Mesh Cache modifier.
    bpy.ops.wm.open_mainfile(filepath=str(out / "shot.blend"))
    rock = bpy.data.objects["Rock"]
    assert bpy.path.abspath(rock.modifiers["AnimTools Noise Cache"].filepath) == str(out / "shot" / "Rock.pc2")
    bpy.context.scene.frame_set(13)
    evaluated = rock.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    played = np.array([v.co[:] for v in evaluated.vertices], dtype=np.float32)
    np.testing.assert_array_equal(played, core.io.read_pc2(out / "shot" / "Rock.pc2")[2][12])


def test_parts_of_any_chunking_join_to_the_same_cache(tmp_path, batch):
    # Chunks of 1, 2 and 7 frames (a single-frame chunk too) give the whole bake's bytes.
    scene = _farm.make_meshes(tmp_path / "shot.blend", ["Rock"])
    common = ["--objects", "Rock", "--frames", "3-12", "--loop-period", "6", "--mode", "turbulence"]
    assert run(batch, "noise", scene, *common, "--cache", tmp_path / "whole.pc2")[0] == 0
    for chunk in ("3-3", "4-5", "6-12"):
        status, _, err = run(batch, "noise", scene, *common, "--cache", tmp_path / "parts.pc2", "--chunk", chunk)
        assert status == 0, err
    status, _, err = run(batch, "merge", scene, *common, "--cache", tmp_path / "parts.pc2",
                         "--output", tmp_path / "merged.blend", "--remove-parts")
    assert status == 0, err
    assert (tmp_path / "parts.pc2").read_bytes() == (tmp_path / "whole.pc2").read_bytes()
    assert not (tmp_path / "parts.pc2.parts").exists()


def _largest_file(paths):
    sizes = [0]
    for path in paths:
        with contextlib.suppress(FileNotFoundError):   # renamed into place meanwhile
            sizes.append(path.stat().st_size)
    return max(sizes)


def test_a_killed_chunk_task_leaves_no_part_and_its_rerun_writes_the_same_bytes(tmp_path):
    scene = _farm.make_meshes(tmp_path / "shot.blend", ["Big"], subdivisions=6)  # 10,242 vertices
    blender = _farm.stand_in_blender(tmp_path / "bin")
    cache = tmp_path / "out" / "Big.pc2"
    command = [str(blender), "-c", "animtools", "noise", str(scene), "--objects", "Big", "--frames", "1-40",
               "--chunk", "1-40", "--octaves", "8", "--cache", str(cache)]
    folder = cache.parent / "Big.pc2.parts"
    task = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # Killed once the part's temporary file holds a few frames (the header is 32 bytes, a frame 123 kB).
    deadline = time.monotonic() + 60
    while _largest_file(folder.glob(".*")) < 300_000:
        assert task.poll() is None, "the task finished before it was killed; give it more work"
        assert time.monotonic() < deadline, "the task never started writing its part"
        time.sleep(0.02)
    task.send_signal(signal.SIGKILL)
    task.wait(timeout=60)
    assert task.returncode == -signal.SIGKILL
    assert not list(folder.glob("*.pc2")), "a killed task must leave no part file"
    leftovers = list(folder.glob(".*"))
    first = subprocess.run(command, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr
    assert not [path for path in leftovers if path.exists()], "the rerun removes the killed task's temporary file"
    part = folder / "000001-000040.pc2"
    written = part.read_bytes()
    again = subprocess.run(command, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert part.read_bytes() == written


def _chunked_parts(batch, tmp_path, scene, chunks=("1-10", "11-20")):
    for chunk in chunks:
        status, _, err = run(batch, "noise", scene, "--objects", "Rock", "--frames", "1-20", "--chunk", chunk,
                             "--cache", tmp_path / "Rock.pc2")
        assert status == 0, err
    return tmp_path / "Rock.pc2.parts"


@pytest.mark.parametrize("damage, message", [
    ("missing", "000001-000010.pc2 ends at frame 10, before the last frame 20: the parts after it are missing"),
    ("overlap", "000009-000018.pc2 .frames 9-18. overlaps .*000001-000010.pc2 .frames 1-10."),
    ("vertices", "000011-000020.pc2: 162 points per sample, expected 42"),
    ("rate", "000011-000020.pc2: sample rate 2 frames, expected 1"),
    ("truncated", "000011-000020.pc2: holds .* bytes of samples, the header promises"),
])
def test_merge_refuses_missing_overlapping_or_mismatched_parts_and_keeps_the_good_cache(tmp_path, batch, core,
                                                                                         damage, message):
    import re
    import struct

    scene = _farm.make_meshes(tmp_path / "shot.blend", ["Rock"])  # 42 vertices
    folder = _chunked_parts(batch, tmp_path, scene)
    good = tmp_path / "Rock.pc2"
    good.write_bytes(b"a good cache from an earlier merge")
    second = folder / "000011-000020.pc2"
    if damage == "missing":
        second.unlink()
    elif damage == "overlap":
        data = bytearray(second.read_bytes())
        struct.pack_into("<f", data, 20, 9.0)   # the header's start frame: 9, into the first part's 1-10
        (folder / "000009-000018.pc2").write_bytes(bytes(data))
        second.unlink()
    elif damage in ("vertices", "rate"):
        # A part of a finer mesh, or one sampled every other frame.
        points, rate, samples = (162, 1.0, 10) if damage == "vertices" else (42, 2.0, 5)
        with open(second, "wb") as handle, core.io.PC2Writer(handle, points, 11, rate) as writer:
            for _ in range(samples):
                writer.write(np.zeros((points, 3), dtype=np.float32))
    elif damage == "truncated":
        second.write_bytes(second.read_bytes()[:-5])
    before = scene.read_bytes()
    status, _, err = run(batch, "merge", scene, "--objects", "Rock", "--frames", "1-20", "--cache", good)
    assert status == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1 and re.search(message, lines[0]), err
    assert good.read_bytes() == b"a good cache from an earlier merge"
    assert scene.read_bytes() == before
    assert not [path for path in tmp_path.iterdir() if path.name.startswith(".")]


@pytest.fixture
def small_disk(tmp_path):
    """A 256 KiB file system (root only): a bake larger than that meets a full disk."""
    folder = tmp_path / "small"
    folder.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(folder)],
                                           capture_output=True).returncode:
        pytest.skip("needs root to mount a small tmpfs")
    yield folder
    subprocess.run(["umount", str(folder)], check=True)


@pytest.fixture
def read_only_folder(tmp_path):
    """A folder nobody may write into: a read-only mount as root (root ignores permission bits)."""
    folder = tmp_path / "read-only"
    folder.mkdir()
    if os.geteuid() != 0:
        folder.chmod(0o555)
        yield folder
        folder.chmod(0o755)
        return
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(folder)],
                      capture_output=True).returncode:
        pytest.skip("cannot mount a read-only tmpfs")
    yield folder
    subprocess.run(["umount", str(folder)], check=True)


def test_a_full_disk_fails_the_task_in_one_line_and_leaves_the_good_cache(tmp_path, batch, small_disk):
    scene = _farm.make_meshes(tmp_path / "shot.blend", ["Rock"], subdivisions=5)  # 2,562 vertices, 30 kB a frame
    good = small_disk / "Rock.pc2"
    good.write_bytes(b"the cache before")
    for chunk in (None, "1-30"):
        arguments = ["noise", scene, "--objects", "Rock", "--frames", "1-30", "--cache", good]
        status, _, err = run(batch, *arguments, *(("--chunk", chunk) if chunk else ()))
        assert status == 1, err
        assert len(err.strip().splitlines()) == 1 and "the disk is full" in err, err
        assert good.read_bytes() == b"the cache before"
        assert sorted(path.name for path in small_disk.rglob("*") if path.is_file()) == ["Rock.pc2"]


def test_bad_input_exits_with_its_status_and_one_line(tmp_path, batch, read_only_folder):
    scene = _farm.make_meshes(tmp_path / "shot.blend", ["Rock"])
    before = scene.read_bytes()
    cases = [
        (("noise", tmp_path / "missing.blend"), 2, "no such .blend file"),
        (("noise", scene, "--objects", "Nobody"), 1, "no object named 'Nobody'"),
        (("noise", scene, "--frames", "1-20", "--chunk", "15-30"), 2, "the chunk 15-30 is outside the frames 1-20"),
        (("noise", scene, "--frames", "1-20", "--chunk", "soon"), 2, "--chunk must be FIRST-LAST"),
        (("noise", scene, "--cache", read_only_folder / "Rock.pc2"), 2, "not writable"),
        (("noise", scene, "--chunk", "1-5", "--cache", read_only_folder / "Rock.pc2"), 2, "not writable"),
        (("slerp", scene, "--object", "Rock", "--target", "Rock", "--end", "5", "--output",
          read_only_folder / "out.blend"), 2, "is not writable"),
        (("twirl", scene), 2, "invalid choice: 'twirl'"),
        (("noise", scene, "--bogus"), 2, "unrecognized arguments: --bogus"),
        (("merge", scene, "--frames", "1-20"), 1, "no part files for 'Rock'"),
    ]
    for arguments, expected, message in cases:
        status, _, err = run(batch, *arguments)
        assert (status, len(err.strip().splitlines())) == (expected, 1), (arguments, status, err)
        assert message in err, (arguments, err)
    assert scene.read_bytes() == before
    assert not [path for path in tmp_path.rglob("*") if path.name.startswith(".")]
    assert not (tmp_path / "noise").exists()


def test_colliders_job_makes_hulls_per_mesh_and_a_failed_task_leaves_the_others_alone(tmp_path):
    from scipy.spatial import ConvexHull

    _farm.make_meshes(tmp_path / "props.blend", ["Crate", "Barrel"], subdivisions=1)
    exported = tmp_path / "props.obj"
    bpy.ops.wm.obj_export(filepath=str(exported), export_materials=False)
    points = {ob.name: np.array([ob.matrix_world @ v.co for v in ob.data.vertices]) for ob in bpy.data.objects}
    blender = _farm.stand_in_blender(tmp_path / "bin")
    out = tmp_path / "colliders"
    parameters = _farm.job_parameters(InputFiles=[exported], Objects=["Crate", "Barrel", "Nobody"], Kind="hull",
                                      Format="fbx", OutputDir=out, Blender=blender)
    template = FARM / "colliders" / "template.yaml"
    workers = {name: _farm.openjd_popen("run", template, "--job-param", parameters, "--step", "Colliders",
                                        "--tasks", _farm.tasks({"Input": exported, "Object": name}))
               for name in ("Crate", "Barrel", "Nobody")}
    logs = {name: worker.communicate(timeout=120)[0] for name, worker in workers.items()}
    assert workers["Crate"].returncode == workers["Barrel"].returncode == 0, logs
    assert workers["Nobody"].returncode != 0 and "no object named 'Nobody'" in logs["Nobody"]
    assert sorted(_farm.modes(out)) == ["props/Barrel.fbx", "props/Crate.fbx"]
    assert set(_farm.modes(out).values()) == {_farm.new_file_mode()}
    for name in ("Crate", "Barrel"):
        bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
        bpy.ops.import_scene.fbx(filepath=str(out / "props" / f"{name}.fbx"))
        assert sorted(ob.name for ob in bpy.data.objects) == sorted([name, f"UCX_{name}_00"])
        hull = bpy.data.objects[f"UCX_{name}_00"]
        # OBJ keeps Blender's Z-up through its axis conversion, FBX through its own; compare in world space.
        corners = np.array([hull.matrix_world @ v.co for v in hull.data.vertices])
        assert ConvexHull(corners).volume == pytest.approx(ConvexHull(points[name]).volume, rel=1e-4)


@pytest.mark.parametrize("kind, options, names", [
    ("box", (), ["UBX_Crate_00", "UBX_Barrel_00"]),
    ("sphere", (), ["USP_Crate_00", "USP_Barrel_00"]),
    ("kdop", ("--planes", "26"), ["UCX_Crate_00", "UCX_Barrel_00"]),
    ("hull", ("--prefix", ""), ["Crate_hull", "Barrel_hull"]),
])
def test_colliders_saved_back_into_the_blend_keep_their_names_when_run_again(tmp_path, batch, kind, options, names):
    scene = _farm.make_meshes(tmp_path / "props.blend", ["Crate", "Barrel"], subdivisions=1)
    for _ in range(2):
        status, _, err = run(batch, "colliders", scene, "--kind", kind, *options)
        assert status == 0, err
    bpy.ops.wm.open_mainfile(filepath=str(scene))
    made = sorted(ob.name for ob in bpy.data.objects if ob.name not in ("Crate", "Barrel"))
    assert made == sorted(names)


def test_colliders_of_a_glb_export_back_one_file_per_mesh(tmp_path, batch):
    _farm.make_meshes(tmp_path / "props.blend", ["Crate", "Barrel"], subdivisions=1)
    source = tmp_path / "props.glb"
    bpy.ops.export_scene.gltf(filepath=str(source), export_format='GLB')
    status, _, err = run(batch, "colliders", source, "--kind", "kdop", "--output", tmp_path / "{scene}_{object}.glb")
    assert status == 0, err
    for name in ("Crate", "Barrel"):
        bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
        bpy.ops.import_scene.gltf(filepath=str(tmp_path / f"props_{name}.glb"))
        assert sorted(ob.name for ob in bpy.data.objects if ob.type == 'MESH') == sorted([name, f"UCX_{name}_00"])
    status, _, err = run(batch, "colliders", source, "--kind", "kdop", "--output", tmp_path / "{object}.blend")
    assert status == 2 and "{object} in --output is for" in err


def test_keyframe_job_bakes_each_scene_with_the_settings_file(tmp_path):
    import json
    import math

    scenes = []
    for index in range(2):
        bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
        for name, angle in (("Head", 0.0), ("Goal", math.radians(40 + 40 * index))):
            ob = bpy.data.objects.new(name, None)
            ob.rotation_euler = (0.0, 0.0, angle)
            bpy.context.scene.collection.objects.link(ob)
        scenes.append(tmp_path / f"shot{index}.blend")
        bpy.ops.wm.save_as_mainfile(filepath=str(scenes[-1]))
    settings = tmp_path / "slerp.json"
    settings.write_text(json.dumps({"object": "Head", "target": "Goal", "frame_end": 11}))
    out = tmp_path / "baked"
    parameters = _farm.job_parameters(Command="slerp", SceneFiles=scenes, Settings=settings, OutputDir=out,
                                      Blender=_farm.stand_in_blender(tmp_path / "bin"))
    result = _farm.run_job("keyframe_bake", parameters)
    assert result.returncode == 0, result.stdout + result.stderr
    for index in range(2):
        bpy.ops.wm.open_mainfile(filepath=str(out / f"shot{index}.blend"))
        bpy.context.scene.frame_set(6)
        half = math.radians(40 + 40 * index) / 2
        assert bpy.data.objects["Head"].rotation_quaternion.angle == pytest.approx(half, abs=1e-5)
