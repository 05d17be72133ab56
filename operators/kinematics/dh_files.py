# SPDX-License-Identifier: GPL-3.0-or-later
"""DH tables as files: import a JSON (or CSV) table as a built armature, export one as JSON."""

import os

import bpy
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ...animtools.kinematics import DHChain
from .. import _common, _files, _properties, compat
from . import dh_build, dh_data, dh_rig

#: The largest table file dh_import reads.  A table at the joint limit
#: (:data:`~..animtools.kinematics.MAX_FILE_JOINTS`) is a few megabytes.
MAX_FILE_BYTES = 16 * 1024 * 1024


def read_chain(filepath):
    """The chain in a .json table (or .csv joint rows, modified convention).

    The file must be UTF-8 (a byte-order mark is allowed) and at most
    :data:`MAX_FILE_BYTES` long.  Any problem with it, from a missing file to
    a bad cell, raises OperatorInputError or the core's InvalidInputError.
    """
    if not filepath.strip():
        raise _common.OperatorInputError("No file given")
    path = bpy.path.abspath(filepath)
    if os.path.isdir(path):
        raise _common.OperatorInputError(f"{path!r} is a folder; choose a .json or .csv file")
    if not os.path.isfile(path):
        raise _common.OperatorInputError(f"No file at {path!r}")
    try:
        with open(path, "rb") as handle:
            # Read one byte past the limit rather than trust the size on disk.
            data = handle.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise _common.OperatorInputError(f"Cannot read {path!r}: {error.strerror or error}") from None
    if len(data) > MAX_FILE_BYTES:
        limit = f"{MAX_FILE_BYTES // 2**20} MiB" if MAX_FILE_BYTES >= 2**20 else f"{MAX_FILE_BYTES} bytes"
        raise _common.OperatorInputError(f"{path!r} is larger than {limit}, the most a DH table file may be")
    try:
        # utf-8-sig drops a byte-order mark, which Windows editors write.
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        # Guessing another encoding would import wrong joint names silently.
        raise _common.OperatorInputError(
            f"{path!r} is not UTF-8 text (byte {error.start} is not valid UTF-8); save it as UTF-8") from None
    if path.lower().endswith(".csv"):
        # A file name in the file system's own bytes may not be text.
        name = os.path.splitext(os.path.basename(path))[0].encode("utf-8", "surrogateescape").decode("utf-8", "replace")
        return DHChain.from_csv(text, name=name)
    return DHChain.from_json(text)


class ANIMTOOLS_OT_dh_import(bpy.types.Operator, ImportHelper):
    """Create a DH armature from a table file (JSON; CSV joint rows use the modified convention)"""

    bl_idname = "animtools.dh_import"
    bl_label = "Import DH Table"
    bl_options = {'REGISTER', 'UNDO'}

    filename_ext = ".json"
    filter_glob: bpy.props.StringProperty(default="*.json;*.csv", options={'HIDDEN'},
                                          description="Files the file browser lists: DH tables")
    # ImportHelper's own, but taking "//" (relative to the .blend) as the vocabulary says.
    filepath: compat.file_path_property(name="File Path", description="Filepath used for importing the file")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        chain = read_chain(self.filepath)
        name = chain.name or os.path.splitext(os.path.basename(self.filepath))[0]
        ob = dh_build.build_new(context, chain, name)
        self.report({'INFO'}, f"Imported {ob.name!r} ({_common.count_noun(chain.n, 'joint')}, {chain.convention} DH)"
                              f" into {ob.users_collection[0].name!r}")
        return {'FINISHED'}


class ANIMTOOLS_OT_dh_export(_properties.ArmatureProperty, bpy.types.Operator, ExportHelper):
    """Write a DH armature's table as JSON (meters and radians)"""

    bl_idname = "animtools.dh_export"
    bl_label = "Export DH Table"

    filename_ext = ".json"
    filter_glob: bpy.props.StringProperty(default="*.json", options={'HIDDEN'},
                                          description="Files the file browser lists: DH tables")
    # ExportHelper's own, but taking "//" (relative to the .blend) as the vocabulary says.
    filepath: compat.file_path_property(name="File Path", description="Filepath used for exporting the file")

    @_common.reports_errors
    def execute(self, context):
        ob = dh_rig.dh_armature(context, self.armature)
        # Write only what dh_import reads back: valid, distinct joint names.
        dh_rig.bone_names(ob.animtools_dh)
        text = dh_data.chain_from_table(ob.animtools_dh).to_json() + "\n"
        path = _common.output_path(self.filepath, ".json")
        with _files.atomic_output(path) as temporary:
            with open(temporary, "w", encoding="utf-8") as handle:
                handle.write(text)
        self.report({'INFO'}, f"Wrote {path}")
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_dh_import, ANIMTOOLS_OT_dh_export)
register, unregister = bpy.utils.register_classes_factory(classes)
