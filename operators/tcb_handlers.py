# SPDX-License-Identifier: GPL-3.0-or-later
"""Solve TCB curves again after their keys are moved or edited."""

import bpy
from bpy.app.handlers import persistent

from . import tcb_solve


@persistent
def _after_depsgraph_update(scene, depsgraph):
    changed = {update.id.original for update in depsgraph.updates if isinstance(update.id, bpy.types.Action)}
    if changed:
        tcb_solve.resolve_changed(changed)


def register():
    bpy.app.handlers.depsgraph_update_post.append(_after_depsgraph_update)


def unregister():
    if _after_depsgraph_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(_after_depsgraph_update)
