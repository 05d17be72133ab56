# SPDX-License-Identifier: GPL-3.0-or-later
"""Helpers every operator shares: finding objects, preferences, error reports."""

import functools
import math
import os
import threading

import bpy
import numpy as np

from ..animtools import maths
from ..animtools.errors import AnimToolsError
from . import _files

#: The extension's own package, e.g. ``bl_ext.user_default.animtools``.
ADDON_PACKAGE = __package__.rpartition(".")[0]


class OperatorInputError(Exception):
    """The operator's properties or the scene do not allow it to run."""


class Cancelled(OperatorInputError):
    """The user asked the operation to stop (see :func:`request_cancel`)."""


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
        except (AnimToolsError, OperatorInputError, _files.FileOutputError) as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}

    return wrapper


def parse_names(text):
    """The names in a comma-separated list, in order (the ``objects`` properties).

    Plain names are stripped of surrounding white space, so ``A,B`` and
    ``A, B`` both name A and B, and empty entries are skipped.  A name in
    double quotes is taken exactly, commas and spaces included, with ``""``
    standing for one quote (as in CSV): ``"Rock, big", " Tree"``.  A quote
    only opens a quoted name at the start of an entry; elsewhere it is an
    ordinary character.  :func:`format_names` writes the inverse.
    """
    names, position, length = [], 0, len(text)
    while position <= length:
        comma = text.find(",", position)
        end = length if comma < 0 else comma
        entry = text[position:end]
        if entry.strip().startswith('"'):
            start = text.index('"', position) + 1
            name, position = _quoted_name(text, start)
            rest = text.find(",", position)
            trailing = text[position:length if rest < 0 else rest]
            if trailing.strip():
                raise OperatorInputError(f"Unexpected {trailing.strip()!r} after the quoted name {name!r}"
                                         " (a quote inside a quoted name is written twice)")
            names.append(name)
            end = length if rest < 0 else rest
        elif entry.strip():
            names.append(entry.strip())
        position = end + 1
    return names


def _quoted_name(text, start):
    """The name whose opening quote is just before ``start``, and the index after its closing quote."""
    pieces = []
    while True:
        close = text.find('"', start)
        if close < 0:
            raise OperatorInputError(f"Unterminated quote in {text!r}")
        pieces.append(text[start:close])
        if text.startswith('""', close):
            pieces.append('"')
            start = close + 2
            continue
        return "".join(pieces), close + 1


def format_names(names):
    """The text that :func:`parse_names` reads back as ``names``: plain where that is
    unambiguous, else in double quotes (a name with a comma, a quote at its start,
    white space at either end, or no characters)."""
    def one(name):
        if name and name == name.strip() and "," not in name and not name.startswith('"'):
            return name
        return '"' + name.replace('"', '""') + '"'

    return ", ".join(one(name) for name in names)


def objects_named(names):
    """The objects named in a list read by :func:`parse_names`, in its order; unknown names raise.

    When the list names objects that do not exist but the whole text is an
    object's exact name, that object is meant: ``Rock, big`` finds the
    object "Rock, big" unless "Rock" and "big" both exist (and a text
    that is no valid list, like ``"Quote``, can still be one exact name).
    """
    try:
        wanted = parse_names(names)
    except OperatorInputError:
        if names in bpy.data.objects:
            return [bpy.data.objects[names]]
        raise
    missing = [name for name in wanted if name not in bpy.data.objects]
    if missing and names in bpy.data.objects:
        return [bpy.data.objects[names]]
    if missing:
        raise OperatorInputError(f"No object named {', '.join(repr(n) for n in missing)}")
    return [bpy.data.objects[name] for name in wanted]


def resolve_objects(context, names, *, fallback='SELECTED', types=None, count=None, what="This operator"):
    """The objects an operator acts on: those named, else those the context offers.

    This is the one place operators turn their object properties into
    objects (the vocabulary is in CONTRIBUTING.md).  ``names`` is either an
    ``objects`` list, read by :func:`objects_named`, or a sequence of single
    names (``object``, ``target``, ``armature``; empty ones are skipped and
    each is taken exactly).  With no names the objects are, by ``fallback``:

    - ``'SELECTED'``: the selected objects;
    - ``'ACTIVE_FIRST'``: the active object (if selected), then the other
      selected ones by name (Blender keeps no selection order);
    - ``'BY_NAME'``: the selected objects by name;
    - ``'ACTIVE'``: the active object, if any.

    ``types`` keeps only objects of those types from the context (named
    objects are checked by the operator, which can say what is wrong with
    them); ``count`` requires exactly that many different objects.
    """
    if isinstance(names, str):
        objects = objects_named(names) if names.strip() else None
    else:
        names = [name for name in names if name]
        missing = [name for name in names if name not in bpy.data.objects]
        if missing:
            raise OperatorInputError(f"No object named {', '.join(repr(n) for n in missing)}")
        objects = [bpy.data.objects[name] for name in names] or None
    if objects is None:
        objects = _from_context(context, fallback, types)
    if count is not None:
        if len(objects) != count:
            raise OperatorInputError(f"{what} needs exactly {count} objects (named or selected), got {len(objects)}")
        if len({ob.name for ob in objects}) != count:
            raise OperatorInputError(f"{what} needs {count} different objects")
    return objects


def _from_context(context, fallback, types):
    active = context.active_object
    if fallback == 'ACTIVE':
        candidates = [active] if active is not None else []
    elif fallback == 'SELECTED':
        candidates = list(context.selected_objects)
    elif fallback == 'BY_NAME':
        candidates = sorted(context.selected_objects, key=lambda ob: ob.name)
    elif fallback == 'ACTIVE_FIRST':
        others = sorted((ob for ob in context.selected_objects if ob != active), key=lambda ob: ob.name)
        candidates = ([active] if active is not None and active.select_get() else []) + others
    else:
        raise ValueError(f"unknown fallback {fallback}")
    return [ob for ob in candidates if types is None or ob.type in types]


def resolve_object(context, name, what="This operator"):
    """The object called ``name``, else the active object (None when there is none)."""
    objects = resolve_objects(context, [name], fallback='ACTIVE', what=what)
    return objects[0] if objects else None


def core_name(identifier):
    """The core's name for an enum identifier: Blender's are UPPER_CASE, the core's lower_case."""
    return identifier.lower()


def blender_name(name):
    """The enum identifier of a core name (the inverse of :func:`core_name`)."""
    return name.upper()


def poll_object_mode(cls, context):
    """Operators that add or key objects run in Object Mode only."""
    return poll_modes(cls, context, {'OBJECT'})


#: What to tell a user in each mode an operator does not run in.
_MODE_NAMES = {'OBJECT': "Object Mode", 'POSE': "Pose Mode", 'EDIT_MESH': "Edit Mode"}


def poll_modes(cls, context, modes):
    """True in one of ``modes`` (``context.mode`` values); else the poll message names them."""
    if context.mode in modes:
        return True
    wanted = " or ".join(_MODE_NAMES.get(mode, mode.title()) for mode in sorted(modes))
    cls.poll_message_set(f"Switch to {wanted} first")
    return False


def count_noun(count, singular, plural=None):
    """``count`` and the noun that agrees with it: "1 mesh", "3 meshes", "0 keys"."""
    return f"{count} {singular if count == 1 else (plural or singular + 's')}"


#: The largest single-precision float: Blender stores float properties, locations and keys in float32.
FLOAT32_MAX = float(np.finfo(np.float32).max)


def as_given(value):
    """A float property's value as the script gave it.

    Blender stores a script's +-inf in a float property as +-FLT_MAX, so
    the core would take it for a (huge) finite number; this makes it
    infinite again, and the core refuses it as such.
    """
    return math.copysign(math.inf, value) if abs(value) >= FLOAT32_MAX else value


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
    return maths.transform_points(world_matrix(ob), local)


def ensure_collection(context, name):
    """A local collection called ``name`` linked under the scene, created if missing.

    A collection of that name linked from a library cannot take new
    objects, so a local one is made beside it.
    """
    collection = next((c for c in bpy.data.collections if c.name == name and c.library is None), None)
    if collection is None:
        collection = bpy.data.collections.new(name)
    if collection not in context.scene.collection.children_recursive:
        context.scene.collection.children.link(collection)
    return collection


def output_collection(context):
    """The collection every object AnimTools creates goes into: the add-on preference "Output Collection"."""
    name = preferences(context).collection_name.strip() or "AnimTools"
    return ensure_collection(context, name)


def check_output_included(context, collection):
    """Refuse when ``collection`` is excluded from the view layer: objects in it cannot be made
    active or edited, which operators that build armatures need."""
    def excluded(layer, above=False):
        here = above or layer.exclude
        if layer.collection == collection:
            return here
        return any(excluded(child, here) for child in layer.children)

    if excluded(context.view_layer.layer_collection):
        raise OperatorInputError(
            f"The output collection {collection.name!r} is excluded from the view layer;"
            " tick it in the Outliner (or choose another Output Collection in the add-on preferences)")


def check_editable(id_data):
    """Refuse to write into linked (library) data, which Blender would not save."""
    problem = not_editable(id_data)
    if problem:
        raise OperatorInputError(problem)


def not_editable(id_data):
    """Why ``id_data`` cannot be changed (linked, or a library override Blender keeps read-only), or ''."""
    if id_data.library is not None:
        return f"{id_data.name!r} is linked from {id_data.library.filepath}; make it local first"
    override = getattr(id_data, "override_library", None)
    if override is not None and override.is_system_override:
        return (f"{id_data.name!r} is a library override that is not editable;"
                " make it editable first (the Library Override menu of the Outliner)")
    return ""


def check_unlocked(ob, data_path):
    """Refuse to key a transform channel (``location``, ``rotation_euler``, ``rotation_quaternion``,
    ``scale``) that the user locked with the padlocks of the Transform panel."""
    locks = {
        "location": tuple(ob.lock_location),
        "rotation_euler": tuple(ob.lock_rotation),
        "rotation_quaternion": tuple(ob.lock_rotation) + ((ob.lock_rotation_w,) if ob.lock_rotations_4d else ()),
        "scale": tuple(ob.lock_scale),
    }[data_path]
    if any(locks):
        what = data_path.split("_")[0]
        raise OperatorInputError(f"{ob.name!r} has its {what} locked; unlock it in the Transform panel"
                                 " (the padlocks) to key it")


def is_blend_relative(filepath):
    """Whether ``filepath`` is relative to the .blend ("//...")."""
    return filepath.startswith("//")


def unsaved_fallback(filepath):
    """``filepath`` with a leading "//" made absolute in Blender's temporary folder when the
    .blend has not been saved (so "//" has no folder yet), as Blender's own caches do; other
    paths unchanged.  The temporary folder is removed when Blender quits."""
    if is_blend_relative(filepath) and not bpy.data.filepath:
        return os.path.normpath(os.path.join(bpy.app.tempdir, filepath[2:].lstrip("/\\")))
    return filepath


def temporary_folder_note():
    """What an operator tells the user when :func:`unsaved_fallback` moved its output."""
    return (f"The .blend is not saved yet, so '//' went to Blender's temporary folder {bpy.app.tempdir}"
            " (deleted when Blender quits); save the .blend and bake again to keep the files beside it")


def output_path(filepath, extension):
    """An absolute output path: ``//`` resolved against the .blend, ``extension`` added when missing.

    A folder, a read-only file or a missing folder is refused here, before
    any work is done.  A file the user exports must outlive the session, so
    a ``//`` path in an unsaved .blend is refused rather than written to
    the temporary folder.
    """
    if not filepath.strip():
        raise OperatorInputError("No output file given")
    path = bpy.path.abspath(filepath)
    if is_blend_relative(filepath) and not bpy.data.filepath:
        raise OperatorInputError(f"{filepath!r} is relative to the .blend, which has not been saved yet;"
                                 " save the .blend first or choose a folder")
    if os.path.isdir(path):
        raise OperatorInputError(f"{path!r} is a folder; give a file name")
    if not path.lower().endswith(extension):
        path += extension
    path = os.path.abspath(path)
    folder = os.path.dirname(path)
    if not os.path.isdir(folder):
        raise OperatorInputError(f"Folder {folder!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise OperatorInputError(f"Folder {folder!r} is not writable")
    _files.check_target(path)
    return path


_cancel_requested = threading.Event()


def request_cancel():
    """Ask the running operator to stop at its next progress step (a batch run's Ctrl-C)."""
    _cancel_requested.set()


def cancel_requested():
    return _cancel_requested.is_set()


class Progress:
    """Progress of a long operation: the window manager's progress indicator,
    and the point where a requested cancel stops the work.

    Use as a context manager; ``update(step)`` raises :class:`Cancelled`
    once :func:`request_cancel` was called.  ``show(step)`` only moves the
    bar, for steps that change the scene and so must not stop half-way.
    """

    def __init__(self, context, total):
        self.window_manager, self.total = context.window_manager, max(int(total), 1)

    def __enter__(self):
        self.window_manager.progress_begin(0, self.total)
        return self

    def update(self, step):
        if _cancel_requested.is_set():
            raise Cancelled("Cancelled; nothing was changed")
        self.show(step)

    def show(self, step):
        self.window_manager.progress_update(min(step, self.total))

    def __exit__(self, kind, value, traceback):
        self.window_manager.progress_end()
        return False
