# SPDX-License-Identifier: GPL-3.0-or-later
"""Solve TCB curves again after their keys are moved or edited; upgrade records of loaded files."""

import bpy
from bpy.app.handlers import persistent

from . import tcb_data, tcb_solve, tcb_update


@persistent
def _after_depsgraph_update(scene, depsgraph):
    changed = {update.id.original for update in depsgraph.updates if isinstance(update.id, bpy.types.Action)}
    if changed:
        tcb_update.resolve_changed(changed)


@persistent
def _after_load(filepath):
    # Records of a file saved before 4.4 name slot ''.  They pair with their
    # curve while it is the only one of its channel; storing the slot
    # Blender gave the curve on loading keeps them paired after the action
    # gains more slots.  Records of a file saved before the per-key arrays
    # move their settings into arrays once, here, not in every handler call.
    for action in bpy.data.actions:
        if action.library is None and hasattr(action, "animtools_tcb"):
            tcb_data.adopt_all(action)
            for record, fcurve in tcb_data.pair_records(action):
                if fcurve is not None:
                    tcb_solve.upgrade(record, fcurve)


def register():
    bpy.app.handlers.depsgraph_update_post.append(_after_depsgraph_update)
    bpy.app.handlers.load_post.append(_after_load)


def unregister():
    if _after_depsgraph_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(_after_depsgraph_update)
    if _after_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(_after_load)
