# SPDX-License-Identifier: GPL-3.0-or-later
"""Solve stored TCB curves again: value curves one by one, a rotation's channels together.

The depsgraph handler and Refresh TCB Curves both go through :func:`units`,
which pairs each action's records with their F-curves and gathers the
channels of a rotation solved as one quaternion curve into one unit.
"""

import logging
from typing import NamedTuple

from ...animtools.errors import AnimToolsError
from . import rotations, tcb_data, tcb_solve

_log = logging.getLogger(__name__)


class Curve(NamedTuple):
    """A value curve's record and F-curve (None if the curve is gone)."""

    record: object
    fcurve: object


class Rotation(NamedTuple):
    """A rotation's channels and their records, by array index."""

    group: rotations.Group
    records: list


def units(action):
    """The action's stored TCB curves as units to solve, in record order."""
    found, seen = [], set()
    for record, fcurve in tcb_data.pair_records(action):
        if fcurve is None or record.rotation_mode == 'NONE' or not rotations.is_rotation(fcurve):
            found.append(Curve(record, fcurve))
            continue
        group = rotations.group_of(fcurve)
        key = rotations.group_key(group)
        if key not in seen:
            seen.add(key)
            found.append(Rotation(group, rotations.records_of(group)))
    return found


def changed_channels(unit):
    """Indices of a rotation's channels whose keys or settings changed since the last solve."""
    return [index for index, (fcurve, record) in enumerate(zip(unit.group.fcurves, unit.records))
            if fcurve is not None and record is not None
            and tcb_solve.signature(tcb_solve.read_frames_and_values(fcurve), record) != record.signature]


def plan_unit(unit, changed=None):
    """Plan a unit from its stored settings (AnimToolsError if it cannot be solved)."""
    if isinstance(unit, Curve):
        return tcb_solve.plan(unit.fcurve, unit.record)
    source = changed[0] if changed else None
    moved = changed[0] if changed and len(changed) == 1 else None
    return rotations.plan(unit.group, unit.records, frames_from=moved, source=source)


def apply_unit(unit, result):
    """Write a unit's plan; returns the error bound achieved."""
    if isinstance(unit, Curve):
        tcb_solve.apply(unit.fcurve, unit.record, result)
        if unit.record.id_data.library is None:
            tcb_data.adopt(unit.record, unit.record.id_data, unit.fcurve)
        return result.max_error
    return rotations.apply(result, unit.records)[0].max_error


def resolve_changed(actions):
    """Solve again every stored curve whose keys or settings changed since its last solve."""
    if tcb_solve.is_solving():
        return
    for action in actions:
        if not hasattr(action, "animtools_tcb") or action.library is not None:
            continue
        # A depsgraph update names the action, never which of its F-curves
        # changed, so every stored curve of it is checked; the signature
        # costs two foreach_get and a hash of arrays per curve.
        for unit in units(action):
            if isinstance(unit, Curve):
                if unit.fcurve is None or (tcb_solve.signature(tcb_solve.read_frames_and_values(unit.fcurve),
                                                               unit.record) == unit.record.signature):
                    continue
                changed = None
            else:
                changed = changed_channels(unit)
                if not changed:
                    continue
            try:
                apply_unit(unit, plan_unit(unit, changed))
            except AnimToolsError as error:
                # A handler has no operator to report through; the log reaches the console.
                _log.warning("cannot re-solve %r: %s", action.name, error)
