# SPDX-License-Identifier: GPL-3.0-or-later
"""Batch commands for render nodes and pipelines: ``blender -c animtools <command> scene.blend ...``.

Blender 4.2 lets an extension register command-line commands; this package
registers one, ``animtools``, whose sub-commands run every batch job the
add-on has (slerp, path, noise, noise-transform, ik, dynamics bakes; PC2
chunk merges; game-engine colliders).  A command implies background mode
and opens the scene itself.  ``scripts/bake.py`` calls the same
:func:`main` under the bpy module or ``blender --python``.

Index
-----
``main(argv, scene=None, output=None, prog="animtools")``
    Run one command; returns the exit status (0 done, 1 the bake failed,
    2 bad arguments, spec, input or output, 130 interrupted).
``COMMANDS``
    The sub-command names.
"""

import bpy

from . import _cli

COMMAND_ID = "animtools"
COMMANDS = _cli.COMMAND_NAMES
main = _cli.main

_handle = None


def _command_line(argv):
    # Blender passes the arguments after "-c animtools" and exits with what this returns.
    return _cli.main(list(argv), prog=f"blender -c {COMMAND_ID}")


def register():
    global _handle
    # Every supported Blender (4.2+) has register_cli_command.
    if _handle is None:
        _handle = bpy.utils.register_cli_command(COMMAND_ID, _command_line)


def unregister():
    global _handle
    if _handle is not None:
        # A handle left registered would make the next enable's command inaccessible (a duplicate id).
        bpy.utils.unregister_cli_command(_handle)
        _handle = None
