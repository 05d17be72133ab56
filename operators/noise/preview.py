# SPDX-License-Identifier: GPL-3.0-or-later
"""Live preview of noise displacement: a shape key showing the current frame, kept up to date."""

import logging

import bpy
import numpy as np
from bpy.app.handlers import persistent

from ...animtools import noise
from ...animtools.errors import AnimToolsError
from .. import _common, _mesh
from .displacement import PREVIEW_KEY, noise_meshes
from .settings import settings_of

log = logging.getLogger(__name__)

#: Why a scene's preview could not follow its last frame change, by scene
#: name; the Noise panel shows it until a frame updates cleanly.
stale_previews = {}


def preview_objects():
    return [ob for ob in bpy.data.objects
            if ob.type == 'MESH' and ob.data.shape_keys and PREVIEW_KEY in ob.data.shape_keys.key_blocks]


def preview_positions(ob, settings, frame, direction):
    """The rest shape of ``ob`` displaced at ``frame`` (float32, (n, 3)); a failure names ``ob``."""
    points, normals = _mesh.positions(ob.data), _mesh.vertex_normals(ob.data)
    try:
        ((_, offset),) = noise.displacements(settings, points, [float(frame)], _common.core_name(direction), normals)
    except AnimToolsError as error:
        raise _common.OperatorInputError(f"{ob.name!r}: {error}") from None
    return (points + offset).astype(np.float32)


def show_preview(ob, positions):
    """Put ``positions`` into the preview shape key of ``ob`` (which must exist) at full weight."""
    block = ob.data.shape_keys.key_blocks[PREVIEW_KEY]
    block.data.foreach_set("co", positions.reshape(-1))
    block.value = 1.0
    ob.data.update()


def remove_preview(ob):
    keys = ob.data.shape_keys
    ob.shape_key_remove(keys.key_blocks[PREVIEW_KEY])
    keys = ob.data.shape_keys
    if keys is not None and len(keys.key_blocks) == 1:
        ob.shape_key_clear()


@persistent
def refresh_previews(scene, depsgraph=None):
    """Follow the frame: every preview that can be computed is updated; the others keep
    their last good shape, and why is logged once and shown in the Noise panel."""
    noise = scene.animtools_noise
    if not noise.preview:
        return
    problems, positions = [], {}
    try:
        settings = settings_of(noise)
    except AnimToolsError as error:
        problems.append(str(error))
    else:
        for ob in preview_objects():
            try:
                positions[ob.name] = preview_positions(ob, settings, scene.frame_current, noise.direction)
            except _common.OperatorInputError as error:
                problems.append(str(error))
    for name, shape in positions.items():
        show_preview(bpy.data.objects[name], shape)
    message = "; ".join(problems)
    if not message:
        stale_previews.pop(scene.name_full, None)
        return
    if stale_previews.get(scene.name_full) != message:
        # Once per new problem: playback would repeat it on every frame.
        log.warning("Noise preview of %r not updated: %s", scene.name_full, message)
    stale_previews[scene.name_full] = message


class ANIMTOOLS_OT_noise_preview(bpy.types.Operator):
    """Show (or hide) the noise displacement of the current frame on the selected meshes, without baking
    (acts on the selection)"""

    bl_idname = "animtools.noise_preview"
    bl_label = "Preview Noise"
    bl_options = {'REGISTER', 'UNDO'}

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        scene = context.scene
        noise = scene.animtools_noise
        if noise.preview:
            for ob in preview_objects():
                remove_preview(ob)
            noise.preview = False
            stale_previews.pop(scene.name_full, None)
            return {'FINISHED'}
        meshes = noise_meshes(context, "")
        settings = settings_of(noise)
        # Every mesh's shape first: a failure on any of them must add no shape key anywhere.
        positions = [preview_positions(ob, settings, scene.frame_current, noise.direction) for ob in meshes]
        for ob, shape in zip(meshes, positions):
            if ob.data.shape_keys is None:
                ob.shape_key_add(name="Basis", from_mix=False)
            if PREVIEW_KEY not in ob.data.shape_keys.key_blocks:
                ob.shape_key_add(name=PREVIEW_KEY, from_mix=False)
            show_preview(ob, shape)
        noise.preview = True
        stale_previews.pop(scene.name_full, None)
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_noise_preview,)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.app.handlers.frame_change_post.append(refresh_previews)


def unregister():
    if refresh_previews in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.remove(refresh_previews)
    _unregister_classes()
