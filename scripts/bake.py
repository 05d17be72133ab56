"""Headless baking for render farms and pipelines.

    blender -b scene.blend --python scripts/bake.py -- COMMAND [options]
    python scripts/bake.py --blend scene.blend COMMAND [options]      # bpy module

The result is saved over the opened .blend, or to ``--output``; the file is
written to a temporary name beside it and renamed into place, so a failed
bake never leaves a half-written file where a good one stood.  Nothing is
saved unless the bake succeeds.  Exit status: 0 done; 1 the bake failed;
2 bad arguments, spec, input or output; 130 interrupted (Ctrl-C: the bake
stops, old caches and the .blend stay as they were); killed by SIGTERM, the
temporary files are removed first.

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
import importlib
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import blender_session  # noqa: E402

blender_session.isolate_user_resources()
import bpy  # noqa: E402


class BakeError(Exception):
    """A bake could not run; the message says why (exit status 1)."""


class UsageError(Exception):
    """Bad arguments, spec, input or output (exit status 2)."""


class Interrupted(Exception):
    """Ctrl-C stopped the bake (exit status 130)."""


#: The enabled extension's ``operators`` package, once it is enabled.
_operators = None


def run_operator(operator, **properties):
    """Call an AnimTools operator, turning its error report into a BakeError."""
    try:
        result = operator(**properties)
    except RuntimeError as error:
        if _operators is not None and _operators._common.cancel_requested():
            raise Interrupted() from None
        raise BakeError(str(error).removeprefix("Error: ").strip()) from None
    if result != {'FINISHED'}:
        raise BakeError(f"{operator.idname_py()} returned {result}")


def parse_names(text):
    """The object names in a comma-separated list (names with commas in double quotes)."""
    try:
        return _operators._common.parse_names(text)
    except _operators._common.OperatorInputError as error:
        raise UsageError(str(error)) from None


def bake_slerp(options):
    for name in (options.object, options.target):
        if name not in bpy.data.objects:
            raise BakeError(f"no object named {name!r} in {bpy.data.filepath or 'the scene'}")
    run_operator(bpy.ops.animtools.bake_slerp, object=options.object, target=options.target,
                 frame_start=options.start, frame_end=options.end, shortest_path=not options.long_way)
    return f"keyed rotation of {options.object!r} over frames {options.start}-{options.end}"


def bake_path(options):
    names = parse_names(options.points)
    for name in names + [options.object]:
        if name not in bpy.data.objects:
            raise BakeError(f"no object named {name!r} in {bpy.data.filepath or 'the scene'}")
    # Command-line choices are lower-case words; operator enum identifiers are their UPPER_CASE.
    run_operator(bpy.ops.animtools.spline_path, objects=_operators._common.format_names(names),
                 kind=options.kind.upper(), closed=options.closed, object=options.object,
                 frame_start=options.start, frame_end=options.end, timing=options.timing.upper(),
                 ease_in=options.ease_in, ease_out=options.ease_out, follow=options.follow)
    return f"keyed {options.object!r} along a {options.kind} path over frames {options.start}-{options.end}"


NOISE_OPTIONS = ("amplitude", "frequency", "octaves", "mode", "seed", "speed", "loop_period", "frame_start",
                 "frame_end", "direction", "space", "vertex_group", "output", "filepath")


def read_spec(path):
    """The JSON object in ``path`` (a UTF-8 file; a byte-order mark is allowed)."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise UsageError(f"spec {path} is not UTF-8 text") from None
    except OSError as error:
        raise UsageError(f"cannot read spec {path}: {error.strerror}") from None
    try:
        spec = json.loads(text)
    except ValueError as error:
        raise UsageError(f"spec {path} is not valid JSON: {error}") from None
    except RecursionError:
        raise UsageError(f"spec {path} is nested too deeply to be a settings object") from None
    if not isinstance(spec, dict):
        raise UsageError(f"spec {path} must hold a JSON object of settings, not {type(spec).__name__}")
    return spec


def check_setting(operator, key, value):
    """Refuse a spec value the operator property ``key`` cannot take, naming both."""
    prop = operator.get_rna_type().properties[key]
    shown = json.dumps(value)[:60]
    if prop.type == 'ENUM':
        choices = [item.identifier for item in prop.enum_items]
        if value not in choices:
            raise UsageError(f"{key} must be one of {', '.join(choices)}; got {shown}")
    elif prop.type == 'STRING':
        if not isinstance(value, str):
            raise UsageError(f"{key} must be text; got {shown}")
    elif prop.type == 'BOOLEAN':
        if not isinstance(value, bool):
            raise UsageError(f"{key} must be true or false; got {shown}")
    elif prop.type == 'INT':
        if isinstance(value, bool) or not isinstance(value, int):
            raise UsageError(f"{key} must be a whole number; got {shown}")
        if not -2**31 <= value < 2**31:
            raise UsageError(f"{key} is out of range; got {shown}")
    elif prop.type == 'FLOAT':
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise UsageError(f"{key} must be a number; got {shown}")


def object_names(objects):
    """The names of a spec's ``objects`` entry: ``"*"``, a comma-separated text or a list of names."""
    if objects == "*":
        return [ob.name for ob in bpy.data.objects if ob.type == 'MESH']
    if isinstance(objects, str):
        return parse_names(objects)
    if isinstance(objects, list) and all(isinstance(name, str) for name in objects):
        return objects
    raise UsageError(f"objects must be \"*\", a comma-separated text or a list of names; got {json.dumps(objects)[:60]}")


def noise_spec(options):
    spec = read_spec(options.spec) if options.spec is not None else {}
    for key in NOISE_OPTIONS + ("objects",):
        value = getattr(options, key, None)
        if value is not None:
            spec[key] = value
    unknown = set(spec) - set(NOISE_OPTIONS) - {"objects"}
    if unknown:
        raise UsageError(f"unknown noise setting(s) {sorted(unknown)}; known: {['objects', *NOISE_OPTIONS]}")
    for key, value in spec.items():
        if key != "objects":
            check_setting(bpy.ops.animtools.bake_noise_displacement, key, value)
    return spec


def bake_noise(options):
    spec = noise_spec(options)
    names = object_names(spec.pop("objects", "*"))
    if not names:
        raise BakeError(f"no meshes to bake in {bpy.data.filepath or 'the scene'}")
    missing = [name for name in names if name not in bpy.data.objects]
    if missing:
        raise BakeError(f"no object named {', '.join(map(repr, missing))} in {bpy.data.filepath or 'the scene'}")
    run_operator(bpy.ops.animtools.bake_noise_displacement,
                 objects=_operators._common.format_names(names), **spec)
    return f"baked noise on {len(names)} mesh(es)"


def bake_ik(options):
    for name in (options.armature, options.target):
        if name not in bpy.data.objects:
            raise BakeError(f"no object named {name!r} in {bpy.data.filepath or 'the scene'}")
    bpy.context.view_layer.objects.active = bpy.data.objects[options.armature]
    run_operator(bpy.ops.animtools.dh_solve_ik, target=options.target, bake=True, frame_start=options.start,
                 frame_end=options.end, orientation=not options.position_only)
    return f"keyed the joints of {options.armature!r} reaching {options.target!r} over {options.start}-{options.end}"


class _Commands:
    """Builds each command's own parser (``bake.py COMMAND --help`` shows its options)."""

    def __init__(self):
        self.parsers = {}
        self.helps = []

    def add_parser(self, name, help):
        self.parsers[name] = argparse.ArgumentParser(prog=f"bake.py [run options] {name}", description=help)
        self.helps.append(f"  {name:8s} {help}")
        return self.parsers[name]


def parsers():
    """(run parser, {command: its parser}).

    Options before COMMAND belong to the run, options after it to the
    command, and the two are parsed into separate namespaces (see
    :func:`parse`): a command option can never replace a run option such
    as ``--output``, whatever its ``dest``.
    """
    commands = _Commands()

    slerp = commands.add_parser("slerp", help="key a rotation turning to a target's orientation")
    slerp.add_argument("--object", required=True, help="object to animate")
    slerp.add_argument("--target", required=True, help="object whose orientation is reached")
    slerp.add_argument("--start", type=int, default=1, help="first frame (default 1)")
    slerp.add_argument("--end", type=int, required=True, help="last frame")
    slerp.add_argument("--long-way", action="store_true", help="turn the long way round")
    slerp.set_defaults(bake=bake_slerp)

    path = commands.add_parser("path", help="key an object along a spline through other objects")
    path.add_argument("--points", required=True, help="comma-separated object names, in path order")
    path.add_argument("--object", required=True, help="object to move along the path")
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
    noise.add_argument("--output-kind", dest="output", choices=["PC2", "SHAPE_KEYS"],
                       help="a PC2 point cache (default) or shape keys")
    noise.add_argument("--cache", dest="filepath", help="PC2 path; {object} is the object's name, // the .blend's folder")
    noise.set_defaults(bake=bake_noise)

    ik = commands.add_parser("ik", help="key a DH armature's joints reaching a target over a range")
    ik.add_argument("--armature", required=True)
    ik.add_argument("--target", required=True)
    ik.add_argument("--start", type=int, default=1)
    ik.add_argument("--end", type=int, required=True)
    ik.add_argument("--position-only", action="store_true", help="reach the position, ignore orientation")
    ik.set_defaults(bake=bake_ik)

    root = argparse.ArgumentParser(prog="bake.py", description=__doc__,
                                   epilog="COMMAND is one of:\n" + "\n".join(commands.helps),
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    root.add_argument("--blend", type=Path, help="open this .blend first (needed under the bpy module)")
    root.add_argument("--output", type=Path, help="save here instead of over the opened .blend")
    root.add_argument("command", metavar="COMMAND", choices=list(commands.parsers),
                      help="what to bake: " + ", ".join(commands.parsers))
    root.add_argument("arguments", nargs=argparse.REMAINDER, help="the command's options (COMMAND --help)")
    return root, commands.parsers


def parse(argv):
    """(run options, command options) from the script's arguments."""
    root, commands = parsers()
    run = root.parse_args(argv)
    return run, commands[run.command].parse_args(run.arguments)


def check_output(path):
    """Refuse an output the .blend cannot be saved to, before any work is done."""
    if path.is_dir():
        raise UsageError(f"cannot save to {path}: it is a folder")
    if not path.parent.is_dir():
        raise UsageError(f"cannot save to {path}: folder {path.parent} does not exist")
    if not os.access(path.parent, os.W_OK):
        raise UsageError(f"cannot save to {path}: folder {path.parent} is not writable")


def save_atomically(path):
    """Write the open file to ``path`` by way of a temporary file beside it."""
    files = _operators._files
    try:
        with files.atomic_output(path.resolve(), suffix=".blend") as temporary:
            try:
                bpy.ops.wm.save_as_mainfile(filepath=temporary, copy=True)
            except RuntimeError as error:
                raise BakeError(f"cannot save to {path}: {str(error).removeprefix('Error: ').strip()}") from None
            if _operators._common.cancel_requested():
                raise Interrupted()
    except files.FileOutputError as error:
        raise BakeError(str(error)) from None


def open_blend(path):
    if not path.is_file():
        raise UsageError(f"no such .blend file: {path}")
    try:
        bpy.ops.wm.open_mainfile(filepath=str(path))
    except RuntimeError as error:
        raise UsageError(f"cannot open {path}: {str(error).removeprefix('Error: ').strip()}") from None


def main(argv=None):
    global _operators
    run, command = parse(blender_session.script_arguments(argv))
    try:
        if run.blend is not None:
            open_blend(run.blend)
        output = run.output or (Path(bpy.data.filepath) if bpy.data.filepath else None)
        if output is None:
            raise UsageError("nothing to save to: open a .blend (--blend or Blender's file argument) or give --output")
        check_output(output)
        package = blender_session.enable_extension()
        _operators = importlib.import_module(f"{package}.operators")
        _operators._files.install_signal_handlers(_operators._common.request_cancel)
        summary = command.bake(command)
        if _operators._common.cancel_requested():
            raise Interrupted()
        save_atomically(output)
    except UsageError as error:
        print(f"bake.py: error: {error}", file=sys.stderr)
        return 2
    except BakeError as error:
        print(f"bake.py: error: {error}", file=sys.stderr)
        return 1
    except Interrupted:
        print("bake.py: interrupted; nothing was saved and earlier caches are unchanged", file=sys.stderr)
        return 130
    print(f"bake.py: {summary}; saved {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
