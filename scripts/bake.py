"""Headless baking for render farms and pipelines: the extension's batch commands from a script.

    blender -c animtools COMMAND scene.blend [options]                 # the extension's own command
    python scripts/bake.py COMMAND scene.blend [options]                # bpy module
    python scripts/bake.py --blend scene.blend COMMAND [options]        # the same (the older form)
    blender -b scene.blend --python scripts/bake.py -- COMMAND [options]

This script is a thin wrapper: the commands live in the extension's
``batch`` package (see ``blender -c animtools --help``), which an enabled
AnimTools has on any render node.  The result is saved over the opened
.blend, or to ``--output``; the file is written to a temporary name beside
it and renamed into place, so a failed bake never leaves a half-written file
where a good one stood.  Nothing is saved unless the bake succeeds.  Exit
status: 0 done; 1 the bake failed; 2 bad arguments, spec, input or output;
130 interrupted (Ctrl-C: the bake stops, old caches and the .blend stay as
they were); killed by SIGTERM, the temporary files are removed first.

Commands:
    slerp            key an object's rotation turning to a target's orientation (B.3.4)
    path             build a spline path through objects and key an object along it (B.5, B.8.1)
    noise            bake noise displacement of meshes to PC2 caches or shape keys (B.6); --chunk for a farm task
    noise-transform  key noise wobble on objects' transforms (B.6)
    ik               bake a DH armature's inverse kinematics to a target over a range (B.4, B.1.2)
    dynamics         simulate objects as point masses and key their locations (B.7, B.8)
    merge            join the part files of a chunked noise bake into its PC2 caches
    colliders        UCX_/UBX_/USP_ collision volumes for the meshes of a .blend, .obj, .glb or .fbx

A command takes its settings from ``--spec spec.json`` (an object whose
keys are the operator's properties, e.g. {"amplitude": 0.05, "octaves": 6,
"objects": ["Rock", "Tree"]}; "objects": "*" means every mesh) and from
command-line options, which win.  Several .blend files bake in parallel as
separate processes: every cache path is per object and per file.
"""

import argparse
import importlib
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import blender_session  # noqa: E402

blender_session.isolate_user_resources()
# Blender starts here, once the user folder is isolated.
import bpy  # noqa: E402,F401

PROG = "bake.py"


def parse(argv):
    """(--blend, --output, the command's arguments): the run options before COMMAND are this script's."""
    root = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root.add_argument("--blend", type=Path, help="open this .blend first (or give it after COMMAND)")
    root.add_argument("--output", type=Path, help="save here instead of over the opened .blend")
    root.add_argument("command", metavar="COMMAND", help="what to bake (COMMAND --help for its options)")
    root.add_argument("arguments", nargs=argparse.REMAINDER, help="the command's scene and options")
    run = root.parse_args(argv)
    return run.blend, run.output, [run.command, *run.arguments]


def main(argv=None):
    arguments = blender_session.script_arguments(argv)
    if arguments and arguments[0] in ("-h", "--help"):
        parse(arguments)
    blend, output, command = parse(arguments)
    try:
        package = blender_session.enable_extension()
        batch = importlib.import_module(f"{package}.batch")
    except (RuntimeError, ModuleNotFoundError) as error:
        print(f"{PROG}: error: the AnimTools extension has no batch commands here ({error}); update it",
              file=sys.stderr)
        return 2
    return batch.main(command, scene=blend, output=output, prog=PROG)


if __name__ == "__main__":
    sys.exit(main())
