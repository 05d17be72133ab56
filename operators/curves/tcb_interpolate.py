# SPDX-License-Identifier: GPL-3.0-or-later
"""Operators that put keys under Kochanek-Bartels (TCB) control (B.5.11)."""

import bpy
import numpy as np

from ...animtools.errors import AnimToolsError
from .. import _common, _properties, compat
from . import rotations, tcb_data, tcb_solve, tcb_update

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
    rotation_tolerance: bpy.props.FloatProperty(
        name="Rotation Tolerance", subtype='ANGLE', default=tcb_data.DEFAULT_ROTATION_TOLERANCE, min=1e-9,
        soft_min=1e-7, precision=4, description=tcb_data.ROTATION_TOLERANCE_DESCRIPTION)
    use_key_forms: bpy.props.BoolProperty(name="Keep Key Forms", default=False,
                                          description=tcb_data.KEY_FORMS_DESCRIPTION)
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
        values = {name: getattr(self, name) for name in tcb_solve.PARAMETERS}
        groups = {}
        plans = []
        for fcurve in curves:
            if rotations.is_rotation(fcurve):
                group = rotations.group_of(fcurve)
                groups.setdefault(rotations.group_key(group), group)
                continue
            plan = self._plan_curve(fcurve, selected_only, values)
            if plan is not None:
                plans.append(plan)
        rotation_plans = []
        for group in groups.values():
            _common.check_editable(group.action)
            records = rotations.records_of(group)
            result = rotations.plan(group, records, (selected_only, values), self.rule, self.rotation_tolerance,
                                    keep_forms=self.use_key_forms)
            if result is not None:
                rotation_plans.append((records, result))
        if not plans and not rotation_plans:
            raise _common.OperatorInputError("No keys selected on the chosen F-curves")

        # Adding a record moves the collection's items, so every record is created first and looked up after.
        for fcurve, action, record, _ in plans:
            if record is None:
                tcb_data.curve_record(action, fcurve, create=True)
        for records, result in rotation_plans:
            for fcurve, record in zip(result.group.fcurves, records):
                if record is None:
                    tcb_data.curve_record(result.group.action, fcurve, create=True)
        for fcurve, action, _, result in plans:
            record = tcb_data.curve_record(action, fcurve)
            tcb_data.adopt(record, action, fcurve)
            tcb_solve.apply(fcurve, record, result, self.rule, self.end, self.tolerance)
        bounds = [rotations.apply(result, rotations.records_of(result.group), self.rule, self.rotation_tolerance,
                                  self.use_key_forms)[0].max_error
                  for _, result in rotation_plans]
        self.report({'INFO'}, self._message(plans, rotation_plans, bounds))
        return {'FINISHED'}

    def _plan_curve(self, fcurve, selected_only, values):
        """(fcurve, action, record, plan) for a value curve, or None if none of its keys is chosen."""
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
            return None
        parameters = tcb_solve.stored_parameters(record, frames)
        parameters.is_tcb[chosen] = True
        for name, value in values.items():
            parameters.values[name][chosen] = value
        return fcurve, action, record, tcb_solve.plan(fcurve, record, parameters, self.rule, self.end,
                                                      self.tolerance)

    @staticmethod
    def _message(plans, rotation_plans, bounds):
        parts = []
        if plans:
            keys = sum(int(result.is_tcb.sum()) for *_, result in plans)
            parts.append(f"TCB on {_common.count_noun(keys, 'key')} of {_common.count_noun(len(plans), 'F-curve')}")
            inserted = sum(len(result.inserted_frames) for *_, result in plans)
            if inserted:
                worst = max(result.max_error for *_, result in plans)
                parts[-1] += f"; ease added {inserted} keys, within {worst:.3g} of the exact curve"
        if rotation_plans:
            keys = sum(len(result.user_frames) for _, result in rotation_plans)
            generated = sum(len(result.inserted_frames) for _, result in rotation_plans)
            parts.append(f"TCB on {_common.count_noun(len(rotation_plans), 'rotation')} "
                         f"({_common.count_noun(keys, 'key')}) as quaternion curves: "
                         f"{_common.count_noun(generated, 'generated key')}, Blender's playback within "
                         f"{rotations.degrees(max(bounds))} of the exact curve")
            moved = sum(result.reexpressed for _, result in rotation_plans)
            if moved:
                parts[-1] += (f"; {_common.count_noun(moved, 'key')} re-expressed in the continuous form "
                              f"(the same rotation)")
        return "; ".join(parts)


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
            for unit in tcb_update.units(action):
                if isinstance(unit, tcb_update.Curve) and unit.fcurve is None:
                    gone.append(f"{action.name!r} {unit.record.data_path}[{unit.record.array_index}]")
                    continue
                try:
                    plans.append((unit, tcb_update.plan_unit(unit)))
                except AnimToolsError as error:
                    failures.append(f"{action.name!r} {error}")
        if failures:
            raise _common.OperatorInputError(
                f"Nothing changed; cannot solve {_common.count_noun(len(failures), 'TCB curve')}: "
                f"{'; '.join(failures)}")
        for unit, result in plans:
            tcb_update.apply_unit(unit, result)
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
