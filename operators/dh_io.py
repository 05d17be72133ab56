# SPDX-License-Identifier: GPL-3.0-or-later
"""DH tables as files: import a JSON (or CSV) table as a built armature, export one as JSON."""

import os

import bpy
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ..animtools.kinematics import DHChain
from . import _common, dh_build, dh_data, dh_rig


def read_chain(filepath):
    """The chain in a .json table (or .csv joint rows, modified convention)."""
    path = bpy.path.abspath(filepath)
    if not os.path.isfile(path):
        raise _common.OperatorInputError(f"No file at {path!r}")
    try:
        with open(path, encoding="utf-8") as handle:
            text = handle.read()
    except (OSError, UnicodeDecodeError) as error:
        raise _common.OperatorInputError(f"Cannot read {path!r}: {error}") from None
    if path.lower().endswith(".csv"):
        return DHChain.from_csv(text, name=os.path.splitext(os.path.basename(path))[0])
    return DHChain.from_json(text)


class ANIMTOOLS_OT_dh_import(bpy.types.Operator, ImportHelper):
    """Create a DH armature from a table file (JSON; CSV joint rows use the modified convention)"""

    bl_idname = "animtools.dh_import"
    bl_label = "Import DH Table"
    bl_options = {'REGISTER', 'UNDO'}

    filename_ext = ".json"
    filter_glob: bpy.props.StringProperty(default="*.json;*.csv", options={'HIDDEN'})

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        chain = read_chain(self.filepath)
        name = chain.name or os.path.splitext(os.path.basename(self.filepath))[0]
        ob = dh_build.build_new(context, chain, name)
        self.report({'INFO'}, f"Imported {ob.name!r} ({chain.n} joints, {chain.convention} DH)")
        return {'FINISHED'}


class ANIMTOOLS_OT_dh_export(bpy.types.Operator, ExportHelper):
    """Write the active armature's DH table as JSON (metres and radians)"""

    bl_idname = "animtools.dh_export"
    bl_label = "Export DH Table"

    filename_ext = ".json"
    filter_glob: bpy.props.StringProperty(default="*.json", options={'HIDDEN'})

    @classmethod
    def poll(cls, context):
        if not dh_data.has_table(context.active_object):
            cls.poll_message_set("The active object must be an armature with a DH table")
            return False
        return True

    @_common.reports_errors
    def execute(self, context):
        ob = dh_rig.dh_armature(context)
        text = dh_data.chain_from_table(ob.animtools_dh).to_json() + "\n"
        path = _common.output_path(self.filepath, ".json")
        with _common.atomic_output(path) as temporary:
            with open(temporary, "w", encoding="utf-8") as handle:
                handle.write(text)
        self.report({'INFO'}, f"Wrote {path}")
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_dh_import, ANIMTOOLS_OT_dh_export)
register, unregister = bpy.utils.register_classes_factory(classes)
