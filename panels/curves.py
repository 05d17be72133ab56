# SPDX-License-Identifier: GPL-3.0-or-later
"""The Curves panel in the 3D Viewport and the "AnimTools" tab of the Graph Editor sidebar."""

import bpy

from ..operators._common import count_noun
from ..operators.curves import channels, rotations, tcb_data, tcb_solve
from ._common import SidebarTab, draw_tool, split_layout


class ANIMTOOLS_PT_view3d_curves(SidebarTab, bpy.types.Panel):
    bl_label = "Curves"
    bl_idname = "ANIMTOOLS_PT_view3d_curves"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"

    def draw(self, context):
        draw_tool(self.layout, context, "animtools.tcb_interpolate")
        self.layout.operator("animtools.tcb_refresh")
        draw_tool(self.layout, context, "animtools.spline_path")


class ANIMTOOLS_PT_graph_editor(SidebarTab, bpy.types.Panel):
    bl_label = "AnimTools"
    bl_idname = "ANIMTOOLS_PT_graph_editor"
    bl_space_type = 'GRAPH_EDITOR'

    def draw(self, context):
        layout = self.layout
        fcurve = context.active_editable_fcurve
        if fcurve is None:
            layout.label(text="No active F-curve")
        else:
            layout.label(text=f"{channels.channel_label(fcurve)}: {count_noun(len(fcurve.keyframe_points), 'key')}",
                         icon='FCURVE')
        draw_tool(layout, context, "animtools.bake_slerp")


class ANIMTOOLS_PT_graph_editor_tcb(SidebarTab, bpy.types.Panel):
    bl_label = "TCB Keys"
    bl_idname = "ANIMTOOLS_PT_graph_editor_tcb"
    bl_space_type = 'GRAPH_EDITOR'
    bl_parent_id = "ANIMTOOLS_PT_graph_editor"

    def draw(self, context):
        layout = self.layout
        draw_tool(layout, context, "animtools.tcb_interpolate")
        layout.operator("animtools.tcb_refresh")
        fcurve = context.active_editable_fcurve
        if fcurve is None:
            return
        record = tcb_solve.record_for(fcurve)
        if record is None:
            layout.label(text="The active F-curve has no TCB keys")
            return
        column = split_layout(layout.column())
        column.prop(record, "rule")
        inserted = len(tcb_data.inserted_frames(record))
        if record.rotation_mode != 'NONE':
            # A rotation's channels are one quaternion curve: its ends are the spline's chord ends.
            column.prop(record, "rotation_tolerance")
            column.prop(record, "use_key_forms")
            layout.label(text=f"{record.bl_rna.properties['rotation_mode'].enum_items[record.rotation_mode].name}"
                              f" rotation as one quaternion curve", icon='ORIENTATION_GIMBAL')
            layout.label(text=f"{count_noun(inserted, 'generated key')}, within "
                              f"{rotations.degrees(record.max_error)}")
        else:
            column.prop(record, "end")
            column.prop(record, "tolerance")
            if inserted:
                layout.label(text=f"Ease: {count_noun(inserted, 'added key')}, error {record.max_error:.2g}")
        if not tcb_data.has_arrays(record):
            # Settings of a file saved by an older AnimTools, not yet moved into arrays (a panel cannot write).
            layout.label(text="Refresh TCB Curves to edit these keys")
            return
        key = tcb_solve.active_key(fcurve, record, context.scene.frame_current)
        if key is None:
            layout.label(text="Select a TCB key to edit it")
            return
        box = layout.box()
        box.label(text=f"Key at Frame {key.frame:g}")
        column = split_layout(box.column())
        for name in tcb_solve.PARAMETERS:
            # One element of the record's per-key array, drawn as that setting's slider.
            column.prop(record, f'["{tcb_data.array_name(name)}"]', index=key.position, slider=True,
                        text=tcb_data.parameter_label(name))


classes = (ANIMTOOLS_PT_view3d_curves, ANIMTOOLS_PT_graph_editor, ANIMTOOLS_PT_graph_editor_tcb)
register, unregister = bpy.utils.register_classes_factory(classes)
