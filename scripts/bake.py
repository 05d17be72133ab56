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
"""

import argparse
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
