# SPDX-License-Identifier: GPL-3.0-or-later
"""Helpers every operator shares: finding objects, preferences, error reports."""

import contextlib
import functools
import os
import tempfile

import bpy
import numpy as np

from ..animtools import transforms
from ..animtools.errors import AnimToolsError

#: The extension's own package, e.g. ``bl_ext.user_default.animtools``.
ADDON_PACKAGE = __package__.rpartition(".")[0]


class OperatorInputError(Exception):
    """The operator's properties or the scene do not allow it to run."""


def preferences(context):
    """The add-on preferences (see ``panels.preferences``)."""
    return context.preferences.addons[ADDON_PACKAGE].preferences


def reports_errors(execute):
    """Turn core and input errors into an operator report and CANCELLED.

    Operators validate and compute before they change anything, so a
    cancelled run leaves the scene as it was.
    """

    @functools.wraps(execute)
    def wrapper(self, context):
        try:
            return execute(self, context)
        except (AnimToolsError, OperatorInputError) as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}

    return wrapper


def objects_named(names):
    """The objects named in a comma-separated list, in its order; unknown names raise."""
    wanted = [name.strip() for name in names.split(",") if name.strip()]
    missing = [name for name in wanted if name not in bpy.data.objects]
    if missing:
        raise OperatorInputError(f"No object named {', '.join(repr(n) for n in missing)}")
    return [bpy.data.objects[name] for name in wanted]


def objects_named_or_selected(names, context):
    """:func:`objects_named` of ``names``, or the selected objects when it is empty."""
    return objects_named(names) if names.strip() else list(context.selected_objects)


def poll_object_mode(cls, context):
    """Operators that add or key objects run in Object Mode only."""
    if context.mode != 'OBJECT':
        cls.poll_message_set("Switch to Object Mode first")
        return False
    return True


def named_or_selected_objects(context, names, count, what):
    """``count`` objects: those named in ``names`` (empty strings skipped),
    else the active object followed by the other selected ones."""
    names = [name for name in names if name]
    if names:
        missing = [name for name in names if name not in bpy.data.objects]
        if missing:
            raise OperatorInputError(f"No object named {', '.join(repr(n) for n in missing)}")
        objects = [bpy.data.objects[name] for name in names]
    else:
        active = context.active_object
        selected = [ob for ob in context.selected_objects if ob != active]
        objects = ([active] if active is not None and active.select_get() else []) + selected
    if len(objects) != count:
        raise OperatorInputError(f"{what} needs exactly {count} objects (named or selected), got {len(objects)}")
    if len({ob.name for ob in objects}) != count:
        raise OperatorInputError(f"{what} needs {count} different objects")
    return objects


def frame_range(start, end):
    """The frames start..end inclusive as floats; an empty or reversed range raises."""
    if end <= start:
        raise OperatorInputError(f"End frame ({end}) must come after the start frame ({start})")
    return np.arange(start, end + 1, dtype=np.float64)


def world_matrix(ob):
    """``ob.matrix_world`` as a float64 (4, 4) array."""
    return np.array(ob.matrix_world, dtype=np.float64)


def transform_points(ob, local):
    """Local coordinates (n, 3) of ``ob`` in world space, by its 4x4 matrix."""
    return transforms.transform_points(world_matrix(ob), local)


def ensure_collection(context, name):
    """A collection called ``name`` linked under the scene, created if missing."""
    collection = bpy.data.collections.get(name)
    if collection is None:
        collection = bpy.data.collections.new(name)
    if collection.name not in context.scene.collection.children:
        context.scene.collection.children.link(collection)
    return collection


def check_editable(id_data):
    """Refuse to write into linked (library) data, which Blender would not save."""
    if id_data.library is not None:
        raise OperatorInputError(f"{id_data.name!r} is linked from {id_data.library.filepath}; make it local first")


def output_path(filepath, extension):
    """An absolute output path: ``//`` resolved against the .blend, ``extension`` added when missing."""
    if not filepath.strip():
        raise OperatorInputError("No output file given")
    path = bpy.path.abspath(filepath)
    if filepath.startswith("//") and not bpy.data.filepath:
        raise OperatorInputError(f"{filepath!r} is relative to the .blend, which has not been saved yet")
    if not path.lower().endswith(extension):
        path += extension
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise OperatorInputError(f"Folder {folder!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise OperatorInputError(f"Folder {folder!r} is not writable")
    return os.path.abspath(path)


@contextlib.contextmanager
def atomic_output(path):
    """Yield a temporary file name beside ``path``; on success it replaces ``path``.

    A failure (or an interruption) removes the temporary file, so a good
    file already at ``path`` is never replaced by a half-written one.
    """
    handle, temporary = tempfile.mkstemp(prefix=".animtools-", suffix=".tmp", dir=os.path.dirname(path))
    os.close(handle)
    try:
        yield temporary
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.remove(temporary)
        raise
