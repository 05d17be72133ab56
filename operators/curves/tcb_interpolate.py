# SPDX-License-Identifier: GPL-3.0-or-later
"""Operators that put keys under Kochanek-Bartels (TCB) control (B.5.11)."""

import bpy
import numpy as np

from ...animtools.errors import AnimToolsError
from .. import _common, _properties, compat
from . import tcb_data, tcb_solve

SCOPE_ITEMS = [
    ('AUTO', "Auto", "In the Graph Editor the selected keys of the selected F-curves; "
                     "elsewhere every key of the active object's action"),
    ('SELECTED', "Selected Keys", "Only the selected keys (of every F-curve of the object outside the Graph Editor)"),
    ('ALL', "All Keys", "Every key of the chosen F-curves"),
]


def _in_graph_editor(context):
    return context.space_data is not None and context.space_data.type == 'GRAPH_EDITOR'


def _target_curves(context, object_name):
    """(id, slot identifier, fcurves, in_graph_editor) the operator works on."""
    ob = _common.resolve_object(context, object_name)
    in_graph_editor = _in_graph_editor(context)
    if in_graph_editor and not object_name:
        curves = list(getattr(context, "selected_editable_fcurves", None) or [])
        return curves, in_graph_editor
    if ob is None:
        raise _common.OperatorInputError("No object: make one active or name it in 'object'")
    curves = list(compat.fcurves(ob))
    if not curves:
        raise _common.OperatorInputError(f"{ob.name!r} has no animation to interpolate")
    return curves, in_graph_editor


class ANIMTOOLS_OT_tcb_interpolate(_properties.TCBProperties, _properties.EaseProperties, bpy.types.Operator):
    """Interpolate keys with Kochanek-Bartels tension, continuity and bias, written as exact Bezier keys
    (Eq. B.88)"""

    bl_idname = "animtools.tcb_interpolate"
    bl_label = "TCB Interpolate"
    bl_options = {'REGISTER', 'UNDO'}
    reference = "Eq. B.88"

    scope: bpy.props.EnumProperty(name="Keys", items=SCOPE_ITEMS, default='AUTO',
                                  description="Which keys become TCB keys")
    rule: bpy.props.EnumProperty(name="Rule", items=tcb_data.RULE_ITEMS, default='TIME_ADJUSTED',
                                 description=tcb_data.RULE_DESCRIPTION)
    end: bpy.props.EnumProperty(name="Ends", items=tcb_data.END_ITEMS, default='NATURAL',
                                description=tcb_data.END_DESCRIPTION)
    tolerance: bpy.props.FloatProperty(name="Ease Tolerance", default=1e-3, soft_min=1e-7, precision=4,
                                       description="Largest distance allowed between the written keys and the exact eased curve")
    object: bpy.props.StringProperty(name="Object", description="Object whose action to change (empty: active)")

    @classmethod
    def poll(cls, context):
        # In the Graph Editor the button works on the selected curves; elsewhere it can name its object.
        if _in_graph_editor(context) and not getattr(context, "selected_editable_fcurves", None):
            cls.poll_message_set("Select the F-curves (and keys) to interpolate")
            return False
        return True

    @_common.reports_errors
    def execute(self, context):
        curves, in_graph_editor = _target_curves(context, self.object)
        if not curves:
            raise _common.OperatorInputError("No F-curves selected")
        selected_only = self.scope == 'SELECTED' or (self.scope == 'AUTO' and in_graph_editor)
        plans = []
        for fcurve in curves:
            action = tcb_solve.owner_of(fcurve)
            _common.check_editable(action)
            record = tcb_data.curve_record(action, fcurve)
            points = tcb_solve.read_points(fcurve)
            own = ~tcb_solve.split_inserted(points, record)
            frames = points["co"][own, 0].astype(np.float64)
            if not np.all(np.isfinite(points["co"][own])):
                raise _common.OperatorInputError(f"{tcb_solve.describe(fcurve)} has keys that are not finite numbers")
            chosen = points["select_control_point"][own] if selected_only else np.ones(len(frames), dtype=bool)
            if not chosen.any():
                continue
            parameters = tcb_solve.stored_parameters(record, frames)
            parameters.is_tcb[chosen] = True
            for name in tcb_solve.PARAMETERS:
                parameters.values[name][chosen] = getattr(self, name)
            plans.append((fcurve, action, record, tcb_solve.plan(
                fcurve, record, parameters, self.rule, self.end, self.tolerance)))
        if not plans:
            raise _common.OperatorInputError("No keys selected on the chosen F-curves")

        for fcurve, action, record, result in plans:
            if record is None:
                record = tcb_data.curve_record(action, fcurve, create=True)
            else:
                tcb_data.adopt(record, action, fcurve)
            tcb_solve.apply(fcurve, record, result, self.rule, self.end, self.tolerance)
        keys = sum(int(result.is_tcb.sum()) for *_, result in plans)
        inserted = sum(len(result.inserted_frames) for *_, result in plans)
        message = f"TCB on {_common.count_noun(keys, 'key')} of {_common.count_noun(len(plans), 'F-curve')}"
        if inserted:
            worst = max(result.max_error for *_, result in plans)
            message += f"; ease added {inserted} keys, within {worst:.3g} of the exact curve"
        self.report({'INFO'}, message)
        return {'FINISHED'}


class ANIMTOOLS_OT_tcb_refresh(bpy.types.Operator):
    """Solve every TCB curve of the file again from its stored settings"""

    bl_idname = "animtools.tcb_refresh"
    bl_label = "Refresh TCB Curves"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        if not any(len(getattr(action, "animtools_tcb", ())) for action in bpy.data.actions):
            cls.poll_message_set("No TCB curves in this file yet: use TCB Interpolate first")
            return False
        return True

    @_common.reports_errors
    def execute(self, context):
        # Plan every curve before writing any, so one bad record changes nothing.
        plans, failures, gone = [], [], []
        for action in bpy.data.actions:
            if action.library is not None:
                continue
            for record, fcurve in tcb_data.pair_records(action):
                if fcurve is None:
                    gone.append(f"{action.name!r} {record.data_path}[{record.array_index}]")
                    continue
                try:
                    plans.append((action, record, fcurve, tcb_solve.plan(fcurve, record)))
                except AnimToolsError as error:
                    failures.append(f"{action.name!r} {error}")
        if failures:
            raise _common.OperatorInputError(
                f"Nothing changed; cannot solve {_common.count_noun(len(failures), 'TCB curve')}: "
                f"{'; '.join(failures)}")
        for action, record, fcurve, result in plans:
            tcb_solve.apply(fcurve, record, result)
            tcb_data.adopt(record, action, fcurve)
        message = f"Solved {_common.count_noun(len(plans), 'TCB curve')}"
        if gone:
            # Kept, not deleted: the curve may come back (undo, the slot
            # assigned again, or a file back from a version that shows fewer
            # slots), and its settings would otherwise be lost for good.
            self.report({'WARNING'}, f"{message}; kept the settings of {len(gone)} whose F-curve is gone: "
                                     f"{', '.join(gone)}")
        else:
            self.report({'INFO'}, message)
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_tcb_interpolate, ANIMTOOLS_OT_tcb_refresh)
register, unregister = bpy.utils.register_classes_factory(classes)
