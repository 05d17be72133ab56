"""Helpers for the farm tests: a stand-in ``blender`` for the job templates, the ``openjd`` CLI, small scenes.

The templates call ``<Blender> -c animtools <command> ...``.  Inside a
Blender executable the stand-in runs that Blender with a user folder where
this checkout's extension is enabled; under the bpy module, which has no
``-c``, it runs ``scripts/bake.py`` with the same arguments (the same
batch code).
"""

import importlib.util
import json
import os
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import bpy

CHECKOUT = Path(__file__).resolve().parents[2]
FARM = CHECKOUT / "farm"
BAKE = CHECKOUT / "scripts" / "bake.py"

_ENABLE = textwrap.dedent("""
    import sys
    sys.path.insert(0, {scripts!r})
    import blender_session, bpy
    blender_session.enable_extension(prefer_checkout=True)
    bpy.ops.wm.save_userpref()
""")


def stand_in_blender(folder):
    """An executable that takes Blender's ``-c animtools ARGS`` and runs the batch command ARGS."""
    folder.mkdir(parents=True, exist_ok=True)
    script = folder / "blender"
    if bpy.app.binary_path:
        user = folder / "blender-user"
        enable = folder / "enable_animtools.py"
        enable.write_text(_ENABLE.format(scripts=str(CHECKOUT / "scripts")))
        subprocess.run([bpy.app.binary_path, "-b", "--python-exit-code", "1", "--python", str(enable)],
                       env={**os.environ, "BLENDER_USER_RESOURCES": str(user)}, check=True, capture_output=True)
        body = f'BLENDER_USER_RESOURCES="{user}" exec "{bpy.app.binary_path}" "$@"\n'
    else:
        body = ('[ "$1" = "-c" ] && [ "$2" = "animtools" ] && shift 2\n'
                f'exec "{sys.executable}" "{BAKE}" "$@"\n')
    script.write_text("#!/bin/sh\n" + body)
    script.chmod(script.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
    return script


def openjd_command(*arguments):
    """The command line of the ``openjd`` CLI in this Python (its package folder on the path, for
    a Blender executable whose test packages live in a folder of their own)."""
    return [sys.executable, "-m", "openjd", *map(str, arguments)]


def openjd_site():
    """The folder the pinned ``openjd`` package is installed in, or None.

    Not imported here: a Blender executable puts its test packages after the
    system's, whose older typing_extensions openjd cannot use; its own
    process gets that folder first.
    """
    spec = importlib.util.find_spec("openjd")
    if spec is None or not spec.submodule_search_locations:
        return None
    return str(Path(list(spec.submodule_search_locations)[0]).parent)


def openjd_environment():
    paths = [openjd_site(), *filter(None, os.environ.get("PYTHONPATH", "").split(os.pathsep))]
    return {**os.environ, "PYTHONPATH": os.pathsep.join(paths)}


def openjd(*arguments, timeout=120):
    return subprocess.run(openjd_command(*arguments), capture_output=True, text=True, timeout=timeout,
                          env=openjd_environment())


def openjd_popen(*arguments):
    return subprocess.Popen(openjd_command(*arguments), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, env=openjd_environment())


def job_parameters(**values):
    """The job parameters as ``openjd run --job-param`` takes them: inline JSON (paths as text)."""
    def plain(value):
        if isinstance(value, list):
            return [plain(item) for item in value]
        return str(value) if isinstance(value, Path) else value

    return json.dumps({name: plain(value) for name, value in values.items()})


def run_job(template, parameters, *arguments):
    """``openjd run`` of a farm template; returns the CompletedProcess (its output has the tasks' logs)."""
    return openjd("run", FARM / template / "template.yaml", "--job-param", parameters, *arguments)


def tasks(*entries):
    return json.dumps([{name: str(value) for name, value in entry.items()} for entry in entries])


def make_meshes(path, meshes, subdivisions=2, deform=()):
    """Save a .blend with icosphere meshes named ``meshes`` (a Wave modifier on those in ``deform``)."""
    import bmesh

    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    for index, name in enumerate(meshes):
        shape = bmesh.new()
        bmesh.ops.create_icosphere(shape, subdivisions=subdivisions, radius=1.0 + 0.25 * index)
        mesh = bpy.data.meshes.new(name)
        shape.to_mesh(mesh)
        shape.free()
        ob = bpy.data.objects.new(name, mesh)
        ob.location = (3.0 * index, 0.0, 0.0)
        ob.rotation_euler = (0.3 * index, 0.1, 0.0)
        if name in deform:
            ob.modifiers.new("Wave", 'WAVE')
        bpy.context.scene.collection.objects.link(ob)
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    return path


def new_file_mode():
    """The mode a new file gets: 0o666 less the umask (operators/_files.py)."""
    current = os.umask(0o022)
    os.umask(current)
    return 0o666 & ~current


def modes(folder):
    """{relative path: permission bits} of every file under ``folder``."""
    return {path.relative_to(folder).as_posix(): stat.S_IMODE(path.stat().st_mode)
            for path in folder.rglob("*") if path.is_file()}
