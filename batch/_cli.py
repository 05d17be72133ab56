# SPDX-License-Identifier: GPL-3.0-or-later
"""The command line: one argparse parser per command, the run every command shares, exit statuses.

A run opens the scene (unless Blender has it open already), refuses an
output it could not write before any work, bakes, and saves by way of a
temporary file, so a failed or interrupted bake never leaves a partial file
where a good one stood.  Errors are one line on stderr; progress goes to
stdout as ``openjd_progress: <percent>`` and ``openjd_status: <text>``
lines, which Open Job Description runners (Deadline Cloud's worker, the
``openjd`` CLI) read.
"""

import argparse
import json
import os
import sys
from pathlib import Path

import bpy

from ..operators import _common, _files
from . import _progress

#: Exit statuses.
DONE, FAILED, BAD_INPUT, INTERRUPTED = 0, 1, 2, 130


class BakeError(Exception):
    """The bake could not run or failed; the message says why (exit status 1)."""


class UsageError(Exception):
    """Bad arguments, spec, input or output (exit status 2)."""


class Interrupted(Exception):
    """Ctrl-C stopped the bake (exit status 130)."""


class _ParserExit(Exception):
    """argparse finished (``--help``) or refused the arguments; carries the exit status."""

    def __init__(self, status):
        super().__init__(status)
        self.status = status


class Parser(argparse.ArgumentParser):
    """An argparse parser that returns instead of exiting and reports an error in one line."""

    def __init__(self, *args, error_prefix, **kwargs):
        super().__init__(*args, **kwargs)
        self.error_prefix = error_prefix

    def exit(self, status=0, message=None):
        if message:
            sys.stderr.write(message)
        raise _ParserExit(status)

    def error(self, message):
        sys.stderr.write(f"{self.error_prefix}: error: {message} (see {self.prog} --help)\n")
        raise _ParserExit(BAD_INPUT)


def _commands():
    # Imported here: the command modules import this one for the errors above.
    from . import _colliders, _commands as operator_commands, _farm_noise

    found = {**operator_commands.COMMANDS, **_farm_noise.COMMANDS, **_colliders.COMMANDS}
    return {name: found[name] for name in COMMAND_NAMES}


COMMAND_NAMES = ("slerp", "path", "noise", "noise-transform", "ik", "dynamics", "merge", "colliders")


def root_help(prog):
    lines = [f"usage: {prog} COMMAND [SCENE] [options]", "",
             "Batch bakes of the AnimTools extension; each command has its own --help.", "", "commands:"]
    for name, command in _commands().items():
        lines.append(f"  {name:16s} {command.help}")
    lines += ["", "Exit status: 0 done; 1 the bake failed; 2 bad arguments, spec, input or output;",
              "130 interrupted (nothing is saved and earlier files stay as they were)."]
    return "\n".join(lines) + "\n"


def add_common_arguments(parser, scene_help="the .blend to open (default: the file Blender has open)"):
    parser.add_argument("scene", nargs="?", type=Path, metavar="SCENE", help=scene_help)
    parser.add_argument("--output", type=Path,
                        help="save the result here instead of over SCENE ({scene}: the scene file's name)")
    parser.add_argument("--make-folders", action="store_true",
                        help="make the folder of --output when it does not exist (a farm job's output folder)")
    parser.add_argument("--spec", type=Path,
                        help="JSON object of settings, keyed by the operator's property names; options win")


def parse(argv, prog):
    """(command, options) for ``argv``; raises _ParserExit for help and for bad arguments."""
    commands = _commands()
    if not argv:
        sys.stderr.write(root_help(prog))
        raise _ParserExit(BAD_INPUT)
    if argv[0] in ("-h", "--help"):
        sys.stdout.write(root_help(prog))
        raise _ParserExit(DONE)
    name, rest = argv[0], argv[1:]
    if name not in commands:
        sys.stderr.write(f"{prog}: error: argument COMMAND: invalid choice: '{name}'"
                         f" (choose from {', '.join(commands)}; see {prog} --help)\n")
        raise _ParserExit(BAD_INPUT)
    command = commands[name]
    parser = Parser(prog=f"{prog} {name}", description=command.help, error_prefix=prog)
    add_common_arguments(parser, *((command.scene_help,) if command.scene_help else ()))
    command.add_arguments(parser)
    return command, parser.parse_args(rest)


def read_spec(path):
    """The JSON object in ``path`` (a UTF-8 file; a byte-order mark is allowed); {} without a path."""
    if path is None:
        return {}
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


def scene_label():
    return bpy.data.filepath or "the scene"


def open_scene(path):
    """Open the .blend ``path`` unless Blender has it open and unchanged; None keeps the open file."""
    if path is None:
        if not bpy.data.filepath:
            raise UsageError("no scene: give a .blend file")
        return Path(bpy.data.filepath)
    if not path.is_file():
        raise UsageError(f"no such .blend file: {path}" if path.suffix.lower() == ".blend" or not path.suffix
                         else f"no such file: {path}")
    if path.suffix.lower() != ".blend":
        raise UsageError(f"{path} is not a .blend file")
    if bpy.data.filepath and not bpy.data.is_dirty and os.path.exists(bpy.data.filepath) and \
            os.path.samefile(bpy.data.filepath, path):
        return path
    try:
        bpy.ops.wm.open_mainfile(filepath=str(path), load_ui=False)
    except RuntimeError as error:
        raise UsageError(f"cannot open {path}: {str(error).removeprefix('Error: ').strip()}") from None
    return path


def check_output(path, make_folders=True):
    """Refuse an output that cannot be written, before any work is done.

    With ``make_folders`` a missing folder is made when the file is written
    (as a bake's cache folder is); without, it is refused.
    """
    if path.is_dir():
        raise UsageError(f"cannot save to {path}: it is a folder")
    if not make_folders and not path.parent.is_dir():
        raise UsageError(f"cannot save to {path}: folder {path.parent} does not exist (--make-folders makes it)")
    parent = path.parent
    while not parent.is_dir():
        if parent.exists():
            raise UsageError(f"cannot save to {path}: {parent} is a file")
        parent = parent.parent
    if not os.access(parent, os.W_OK):
        raise UsageError(f"cannot save to {path}: folder {parent} is not writable")
    try:
        _files.check_target(path)
    except _files.FileOutputError as error:
        raise UsageError(str(error)) from None


def make_folder(folder):
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError as error:
        raise BakeError(_files.describe_os_error(error, folder)) from None


def save_blend(path):
    """Write the open file to ``path`` by way of a temporary file beside it."""
    make_folder(path.resolve().parent)
    try:
        with _files.atomic_output(path.resolve(), suffix=".blend") as temporary:
            # Blender keeps a file it saves over as <name>.blend1 (Save Versions); the reserved,
            # empty temporary would be left behind that way.
            os.remove(temporary)
            try:
                bpy.ops.wm.save_as_mainfile(filepath=temporary, copy=True)
            except RuntimeError as error:
                raise BakeError(f"cannot save to {path}: {str(error).removeprefix('Error: ').strip()}") from None
            if _common.cancel_requested():
                raise Interrupted()
    except _files.FileOutputError as error:
        raise BakeError(str(error)) from None


def run_operator(operator, **properties):
    """Call an AnimTools operator, turning its error report into a BakeError."""
    try:
        result = operator(**properties)
    except RuntimeError as error:
        if _common.cancel_requested():
            raise Interrupted() from None
        raise BakeError(str(error).removeprefix("Error: ").strip()) from None
    except TypeError as error:
        # A property the operator does not have, or a value of the wrong type.
        raise UsageError(str(error)) from None
    if result != {'FINISHED'}:
        raise BakeError(f"{operator.idname_py()} returned {', '.join(sorted(result))}")


def placeholders(text, scene_path, object_name=None):
    """``text`` with ``{scene}`` (the scene's file stem) and, when given, ``{object}`` filled in,
    each made safe as a file name (:func:`_files.file_name_for`)."""
    if scene_path is not None:
        text = text.replace("{scene}", _files.file_name_for(Path(scene_path).stem))
    if object_name is not None:
        text = text.replace("{object}", _files.file_name_for(object_name))
    return text


def output_path(options, scene_path):
    """Where a command saves the .blend: ``--output`` (``{scene}`` filled in), else over the scene."""
    if options.output is None:
        return Path(scene_path)
    return Path(placeholders(str(options.output), scene_path))


def main(argv, *, scene=None, output=None, prog="animtools"):
    """Run one command (``argv[0]``) with its arguments; returns the exit status.

    ``scene`` and ``output`` are given by ``scripts/bake.py``'s own
    ``--blend`` and ``--output`` (the command line before this interface).
    """
    try:
        command, options = parse(argv, prog)
    except _ParserExit as done:
        return done.status
    progress = _progress.ProgressLines()
    try:
        if scene is not None:
            if options.scene is not None:
                raise UsageError("the scene is given twice (--blend and SCENE)")
            options.scene = scene
        if output is not None:
            if options.output is not None:
                raise UsageError("the output is given twice")
            options.output = output
        spec = read_spec(options.spec)
        progress.status(f"{command.name}: opening {options.scene or bpy.data.filepath or 'the scene'}")
        _files.install_signal_handlers(_common.request_cancel)
        summary = command.run(options, spec, progress)
        if _common.cancel_requested():
            raise Interrupted()
    except UsageError as error:
        print(f"{prog}: error: {error}", file=sys.stderr)
        return BAD_INPUT
    except BakeError as error:
        print(f"{prog}: error: {error}", file=sys.stderr)
        return FAILED
    except Interrupted:
        print(f"{prog}: interrupted; nothing was saved and earlier files are unchanged", file=sys.stderr)
        return INTERRUPTED
    progress.fraction(1.0, force=True)
    print(f"{prog}: {summary}", flush=True)
    return DONE
