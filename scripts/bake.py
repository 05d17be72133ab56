"""Headless baking for render farms and pipelines.

    blender -b scene.blend --python scripts/bake.py -- COMMAND [options]
    python scripts/bake.py --blend scene.blend COMMAND [options]      # bpy module

The result is saved over the opened .blend, or to ``--output``; the file is
written to a temporary name beside it and renamed into place, so a failed
bake never leaves a half-written file where a good one stood.  Bad arguments
or a failed bake exit non-zero with a message; nothing is saved then.

Commands:
    slerp    key an object's rotation turning to a target's orientation (B.3.4)
    path     build a spline path through objects and key an object along it (B.5, B.8.1)
    noise    bake noise displacement of meshes to PC2 caches or shape keys (B.6)
    ik       bake a DH armature's inverse kinematics to a target over a range (B.4, B.1.2)

A noise bake takes its settings from ``--spec spec.json`` (an object whose
keys are the operator's properties, e.g. {"amplitude": 0.05, "octaves": 6,
"objects": ["Rock", "Tree"]}; "objects": "*" means every mesh) and from
command-line options, which win.  Several .blend files bake in parallel as
separate processes: every cache path is per object and per file.
"""

import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import blender_session  # noqa: E402

blender_session.isolate_user_resources()
import bpy  # noqa: E402


class BakeError(Exception):
    """A bake could not run; the message says why."""


def run_operator(operator, **properties):
    """Call an AnimTools operator, turning its error report into a BakeError."""
    try:
        result = operator(**properties)
    except RuntimeError as error:
        raise BakeError(str(error).removeprefix("Error: ").strip()) from None
    if result != {'FINISHED'}:
        raise BakeError(f"{operator.idname_py()} returned {result}")


def bake_slerp(options):
    for name in (options.object, options.target):
        if name not in bpy.data.objects:
            raise BakeError(f"no object named {name!r} in {bpy.data.filepath or 'the scene'}")
    run_operator(bpy.ops.animtools.bake_slerp, source=options.object, target=options.target,
                 frame_start=options.start, frame_end=options.end, shortest_path=not options.long_way)
    return f"keyed rotation of {options.object!r} over frames {options.start}-{options.end}"


def bake_path(options):
    names = [name.strip() for name in options.points.split(",") if name.strip()]
    for name in names + [options.animate]:
        if name not in bpy.data.objects:
            raise BakeError(f"no object named {name!r} in {bpy.data.filepath or 'the scene'}")
    run_operator(bpy.ops.animtools.spline_path, objects=",".join(names), kind=options.kind, closed=options.closed,
                 animate=options.animate, frame_start=options.start, frame_end=options.end,
                 timing=options.timing, ease_in=options.ease_in, ease_out=options.ease_out, follow=options.follow)
    return f"keyed {options.animate!r} along a {options.kind} path over frames {options.start}-{options.end}"


NOISE_OPTIONS = ("amplitude", "frequency", "octaves", "mode", "seed", "speed", "loop_period", "frame_start",
                 "frame_end", "direction", "space", "vertex_group", "output", "filepath")


def noise_spec(options):
    spec = {}
    if options.spec is not None:
        try:
            spec = json.loads(options.spec.read_text(encoding="utf-8"))
        except (OSError, ValueError) as error:
            raise BakeError(f"cannot read spec {options.spec}: {error}") from None
        if not isinstance(spec, dict):
            raise BakeError(f"spec {options.spec} must hold a JSON object")
    for key in NOISE_OPTIONS + ("objects",):
        value = getattr(options, key, None)
        if value is not None:
            spec[key] = value
    unknown = set(spec) - set(NOISE_OPTIONS) - {"objects"}
    if unknown:
        raise BakeError(f"unknown noise setting(s) {sorted(unknown)}; known: {['objects', *NOISE_OPTIONS]}")
    return spec


def bake_noise(options):
    spec = noise_spec(options)
    objects = spec.pop("objects", "*")
    if objects == "*":
        names = [ob.name for ob in bpy.data.objects if ob.type == 'MESH']
    else:
        names = [n.strip() for n in objects.split(",")] if isinstance(objects, str) else list(objects)
    if not names:
        raise BakeError(f"no meshes to bake in {bpy.data.filepath or 'the scene'}")
    missing = [name for name in names if name not in bpy.data.objects]
    if missing:
        raise BakeError(f"no object named {', '.join(map(repr, missing))} in {bpy.data.filepath or 'the scene'}")
    run_operator(bpy.ops.animtools.bake_noise_displacement, objects=",".join(names), **spec)
    return f"baked noise on {len(names)} mesh(es)"


def bake_ik(options):
    for name in (options.armature, options.target):
        if name not in bpy.data.objects:
            raise BakeError(f"no object named {name!r} in {bpy.data.filepath or 'the scene'}")
    bpy.context.view_layer.objects.active = bpy.data.objects[options.armature]
    run_operator(bpy.ops.animtools.dh_solve_ik, target=options.target, bake=True, frame_start=options.start,
                 frame_end=options.end, orientation=not options.position_only)
    return f"keyed the joints of {options.armature!r} reaching {options.target!r} over {options.start}-{options.end}"


def parser():
    root = argparse.ArgumentParser(prog="bake.py", description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    root.add_argument("--blend", type=Path, help="open this .blend first (needed under the bpy module)")
    root.add_argument("--output", type=Path, help="save here instead of over the opened .blend")
    commands = root.add_subparsers(dest="command", required=True, metavar="COMMAND")

    slerp = commands.add_parser("slerp", help="key a rotation turning to a target's orientation")
    slerp.add_argument("--object", required=True, help="object to animate")
    slerp.add_argument("--target", required=True, help="object whose orientation is reached")
    slerp.add_argument("--start", type=int, default=1, help="first frame (default 1)")
    slerp.add_argument("--end", type=int, required=True, help="last frame")
    slerp.add_argument("--long-way", action="store_true", help="turn the long way round")
    slerp.set_defaults(bake=bake_slerp)

    path = commands.add_parser("path", help="key an object along a spline through other objects")
    path.add_argument("--points", required=True, help="comma-separated object names, in path order")
    path.add_argument("--animate", required=True, help="object to move along the path")
    path.add_argument("--kind", default="catmull_rom",
                      choices=["catmull_rom", "centripetal", "chordal", "tcb", "bisector", "relative_length",
                               "blended_parabolas", "b_spline"])
    path.add_argument("--closed", action="store_true")
    path.add_argument("--start", type=int, default=1)
    path.add_argument("--end", type=int, required=True)
    path.add_argument("--timing", default="constant", choices=["constant", "parabolic", "sine"])
    path.add_argument("--ease-in", type=float, default=0.2)
    path.add_argument("--ease-out", type=float, default=0.2)
    path.add_argument("--follow", action="store_true", help="also key rotation along the tangent")
    path.set_defaults(bake=bake_path)

    noise = commands.add_parser("noise", help="bake noise displacement of meshes (PC2 caches or shape keys)")
    noise.add_argument("--spec", type=Path, help="JSON object of settings (operator property names)")
    noise.add_argument("--objects", help="comma-separated meshes, or * for every mesh (default *)")
    noise.add_argument("--amplitude", type=float)
    noise.add_argument("--frequency", type=float)
    noise.add_argument("--octaves", type=int)
    noise.add_argument("--mode", choices=["NOISE", "TURBULENCE", "FRACTAL"])
    noise.add_argument("--seed", type=int)
    noise.add_argument("--speed", type=float)
    noise.add_argument("--loop-period", dest="loop_period", type=int, help="frames (0: no loop)")
    noise.add_argument("--start", dest="frame_start", type=int)
    noise.add_argument("--end", dest="frame_end", type=int)
    noise.add_argument("--direction", choices=["NORMAL", "X", "Y", "Z", "VECTOR"])
    noise.add_argument("--space", choices=["OBJECT", "WORLD"])
    noise.add_argument("--vertex-group", dest="vertex_group")
    noise.add_argument("--output-kind", dest="output", choices=["PC2", "SHAPE_KEYS"])
    noise.add_argument("--cache", dest="filepath", help="PC2 path; {object} is the object's name, // the .blend's folder")
    noise.set_defaults(bake=bake_noise)

    ik = commands.add_parser("ik", help="key a DH armature's joints reaching a target over a range")
    ik.add_argument("--armature", required=True)
    ik.add_argument("--target", required=True)
    ik.add_argument("--start", type=int, default=1)
    ik.add_argument("--end", type=int, required=True)
    ik.add_argument("--position-only", action="store_true", help="reach the position, ignore orientation")
    ik.set_defaults(bake=bake_ik)
    return root


def save_atomically(path):
    """Write the open file to ``path`` by way of a temporary file beside it."""
    path = path.resolve()
    temporary = path.with_name(f".{path.stem}.animtools-bake-{os.getpid()}.blend")
    try:
        bpy.ops.wm.save_as_mainfile(filepath=str(temporary), copy=True)
        os.replace(temporary, path)
    finally:
        if temporary.exists():
            temporary.unlink()


def main(argv=None):
    options = parser().parse_args(blender_session.script_arguments(argv))
    try:
        if options.blend is not None:
            if not options.blend.is_file():
                raise BakeError(f"no such .blend file: {options.blend}")
            bpy.ops.wm.open_mainfile(filepath=str(options.blend))
        output = options.output or (Path(bpy.data.filepath) if bpy.data.filepath else None)
        if output is None:
            raise BakeError("nothing to save to: open a .blend (--blend or Blender's file argument) or give --output")
        if not output.parent.is_dir():
            raise BakeError(f"cannot save to {output}: folder {output.parent} does not exist")
        blender_session.enable_extension()
        summary = options.bake(options)
        save_atomically(output)
    except BakeError as error:
        print(f"bake.py: error: {error}", file=sys.stderr)
        return 1
    print(f"bake.py: {summary}; saved {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
