# SPDX-License-Identifier: GPL-3.0-or-later
"""Build (or rebuild) an armature from a DH table, or a new one from a preset."""

import bpy

from ...animtools.kinematics import PRESETS
from .. import _common, _properties
from . import dh_data, dh_rig
from .dh_table import PRESET_ITEMS, preset_label

SOURCE_ITEMS = [('ACTIVE', "Active Armature", "Rebuild the active armature from its DH table")] + PRESET_ITEMS


def _new_name(source):
    """The name a new armature built from ``source`` (a preset identifier) gets: the preset's label."""
    return preset_label(_common.core_name(source))


def build_new(context, chain, name, at_origin=False):
    """A new armature object holding ``chain``'s table, built; removed again if building fails.

    It goes into the output collection, at the 3D cursor, or at the world
    origin when the chain's base is already in world coordinates
    (``at_origin``).
    """
    # Refuse joint names that cannot be bone names before adding anything.
    dh_rig.bone_names_for([joint.name for joint in chain.joints])
    ob = dh_rig.new_armature_object(context, name or chain.name or "DH Chain")
    if at_origin:
        ob.location = (0.0, 0.0, 0.0)
    try:
        dh_data.fill_table(ob.animtools_dh, chain)
        return dh_rig.build(context, ob, chain)
    except BaseException:
        armature = ob.data
        bpy.data.objects.remove(ob)
        bpy.data.armatures.remove(armature)
        raise


class ANIMTOOLS_OT_dh_build_armature(_properties.ArmatureProperty, bpy.types.Operator):
    """Give the armature one bone per DH joint (rest frame = the joint's DH frame, Eq. B.63) and a tool bone,
    or build a new armature from a published table"""

    bl_idname = "animtools.dh_build_armature"
    bl_label = "Build DH Armature"
    bl_options = {'REGISTER', 'UNDO'}
    reference = "Eq. B.63"

    source: bpy.props.EnumProperty(name="From", items=SOURCE_ITEMS, default='ACTIVE',
                                   description="Rebuild the active armature, or build a new one from a preset")
    name: bpy.props.StringProperty(name="Name", description="Name of a new armature (empty: the preset's name)")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        if self.source != 'ACTIVE':
            ob = build_new(context, PRESETS[_common.core_name(self.source)], self.name or _new_name(self.source))
        else:
            ob = dh_rig.dh_armature(context, self.armature)
            chain = dh_data.chain_from_table(ob.animtools_dh)
            ob = dh_rig.build(context, ob, chain)
        self.report({'INFO'}, f"Built {ob.name!r}: {_common.count_noun(len(ob.animtools_dh.joints), 'joint')}"
                              " and a tool bone")
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_dh_build_armature,)
register, unregister = bpy.utils.register_classes_factory(classes)
