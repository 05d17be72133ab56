"""Farm measurements: the job bundles of farm/ run by ``openjd``, as the issue's closing note asks.

    python scripts/farm_bench.py [--vertices N] [--frames N] [--chunks N] [--meshes N] [case ...]

Run it in a test environment (``.venv/bpy-5.3/bin/python scripts/farm_bench.py``),
which has the bpy module and the pinned ``openjd-cli``.  Cases:

``noise``
    One N-vertex mesh baked over F frames: as one task (the ``noise``
    command), and as C frame chunks plus the merge step with one and with two
    parallel ``openjd run`` processes; the caches are compared byte for byte.
``colliders``
    A folder of M generated meshes (.obj) through one colliders job (one
    task each, one ``openjd run``), against a Python loop over ``bpy.ops``
    calls (import, convex hull, export) in one process: seconds per mesh.

Timings are wall-clock seconds on this machine, printed as a table and
as JSON; nothing here is a test.  Each task is a new process (Blender or the
bpy module starting, the extension enabling, the scene loading), the cost a
farm pays per task.
"""

import argparse
import json
import os
import stat
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import blender_session  # noqa: E402

blender_session.isolate_user_resources()
import bpy  # noqa: E402

CHECKOUT = blender_session.CHECKOUT
FARM = CHECKOUT / "farm"


def stand_in_blender(folder):
    """``blender -c animtools ARGS`` for the templates: the real Blender, or scripts/bake.py under the bpy module."""
    script = folder / "blender"
    if bpy.app.binary_path:
        script.write_text(f'#!/bin/sh\nexec "{bpy.app.binary_path}" "$@"\n')
    else:
        script.write_text('#!/bin/sh\n[ "$1" = "-c" ] && [ "$2" = "animtools" ] && shift 2\n'
                          f'exec "{sys.executable}" "{CHECKOUT / "scripts" / "bake.py"}" "$@"\n')
    script.chmod(script.stat().st_mode | stat.S_IXUSR)
    return script


def openjd(*arguments, wait=True):
    command = [sys.executable, "-m", "openjd", *map(str, arguments)]
    if not wait:
        return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode:
        sys.exit(f"openjd {arguments[0]} failed:\n{result.stdout[-3000:]}{result.stderr[-2000:]}")
    return result


def wait_all(processes):
    for process in processes:
        output, _ = process.communicate()
        if process.returncode:
            sys.exit(f"an openjd run failed:\n{output[-3000:]}")


def timed(function):
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def grid_scene(path, vertices):
    import bmesh

    side = max(int(round(vertices ** 0.5)) - 1, 1)
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    shape = bmesh.new()
    bmesh.ops.create_grid(shape, x_segments=side, y_segments=side, size=2.0)
    mesh = bpy.data.meshes.new("Sheet")
    shape.to_mesh(mesh)
    shape.free()
    bpy.context.scene.collection.objects.link(bpy.data.objects.new("Sheet", mesh))
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    return len(mesh.vertices)


def chunk_ranges(first, last, count):
    size = -(-(last - first + 1) // count)
    return [f"{start}-{min(start + size - 1, last)}" for start in range(first, last + 1, size)]


def noise_case(folder, options):
    scene = folder / "sheet.blend"
    vertices = grid_scene(scene, options.vertices)
    blender = stand_in_blender(folder)
    frames = f"1-{options.frames}"
    single_cache = folder / "single" / "Sheet.pc2"

    def single():
        result = subprocess.run([str(blender), "-c", "animtools", "noise", str(scene), "--objects", "Sheet",
                                 "--frames", frames, "--cache", str(single_cache),
                                 "--output", str(folder / "single.blend")], capture_output=True, text=True)
        if result.returncode:
            sys.exit(result.stderr)

    template = FARM / "noise_bake" / "template.yaml"
    chunk_size = -(-options.frames // options.chunks)
    results = {"vertices": vertices, "frames": options.frames, "chunks": options.chunks,
               "one task": timed(single)}
    caches = {}
    for workers in (1, 2):
        out = folder / f"workers{workers}"
        parameters = json.dumps({"SceneFiles": [str(scene)], "Objects": ["Sheet"], "FrameStart": 1,
                                 "FrameEnd": options.frames, "ChunkSize": chunk_size, "OutputDir": str(out),
                                 "Blender": str(blender)})
        tasks = [{"Scene": str(scene), "Object": "Sheet", "Frames": chunk}
                 for chunk in chunk_ranges(1, options.frames, options.chunks)]

        def chunked():
            wait_all([openjd("run", template, "--job-param", parameters, "--step", "BakeParts",
                             "--tasks", json.dumps(tasks[index::workers]), wait=False) for index in range(workers)])
            openjd("run", template, "--job-param", parameters, "--step", "Merge", "--no-run-dependencies")

        results[f"{options.chunks} chunks + merge, {workers} worker(s)"] = timed(chunked)
        caches[workers] = (out / "sheet" / "Sheet.pc2").read_bytes()
    single_bytes = single_cache.read_bytes()
    results["cache bytes"] = len(single_bytes)
    results["identical"] = all(data == single_bytes for data in caches.values())
    return results


def mesh_files(folder, count):
    """``count`` .obj files of one distorted sphere each (a few hundred to a few thousand vertices)."""
    import bmesh
    import numpy as np

    rng = np.random.default_rng(16)
    paths = []
    for index in range(count):
        bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
        shape = bmesh.new()
        bmesh.ops.create_icosphere(shape, subdivisions=int(rng.integers(2, 5)), radius=1.0)
        for vertex in shape.verts:
            vertex.co *= 1.0 + 0.3 * rng.random()
        mesh = bpy.data.meshes.new(f"Rock{index:02d}")
        shape.to_mesh(mesh)
        shape.free()
        bpy.context.scene.collection.objects.link(bpy.data.objects.new(mesh.name, mesh))
        paths.append(folder / f"rock{index:02d}.obj")
        bpy.ops.wm.obj_export(filepath=str(paths[-1]), export_materials=False)
    return paths


def bpy_loop(paths, out):
    """What a user's script would do in one Blender: import, hull, export, for each file."""
    blender_session.enable_extension()
    for path in paths:
        bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
        bpy.ops.wm.obj_import(filepath=str(path))
        name = bpy.context.selected_objects[0].name
        bpy.ops.animtools.convex_hull(objects=name, prefix="UCX_")
        bpy.ops.export_scene.fbx(filepath=str(out / f"{path.stem}.fbx"), use_selection=False)


def colliders_case(folder, options):
    paths = mesh_files(folder, options.meshes)
    blender = stand_in_blender(folder)
    out = folder / "job"
    parameters = json.dumps({"InputFiles": [str(path) for path in paths], "Objects": ["*"], "Kind": "hull",
                             "Format": "fbx", "OutputDir": str(out), "Blender": str(blender)})
    template = FARM / "colliders" / "template.yaml"
    job = timed(lambda: openjd("run", template, "--job-param", parameters))
    written = sorted(out.rglob("*.fbx"))
    (folder / "loop").mkdir()
    loop = timed(lambda: bpy_loop(paths, folder / "loop"))
    return {"meshes": len(paths), "files written by the job": len(written),
            "job seconds": job, "job seconds per mesh": job / len(paths),
            "bpy.ops loop seconds": loop, "bpy.ops loop seconds per mesh": loop / len(paths)}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--vertices", type=int, default=100_000)
    parser.add_argument("--frames", type=int, default=250)
    parser.add_argument("--chunks", type=int, default=5)
    parser.add_argument("--meshes", type=int, default=50)
    parser.add_argument("cases", nargs="*", default=["noise", "colliders"])
    options = parser.parse_args()
    report = {"blender": bpy.app.version_string, "cpus": os.cpu_count()}
    with tempfile.TemporaryDirectory(prefix="animtools-farm-bench-") as folder:
        for name in options.cases:
            case_folder = Path(folder) / name
            case_folder.mkdir()
            report[name] = {"noise": noise_case, "colliders": colliders_case}[name](case_folder, options)
            for key, value in report[name].items():
                print(f"{name:10s} {key:40s} {value:.3f}" if isinstance(value, float) else
                      f"{name:10s} {key:40s} {value}", flush=True)
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
