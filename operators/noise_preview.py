# SPDX-License-Identifier: GPL-3.0-or-later
"""Live preview of noise displacement: a shape key showing the current frame, kept up to date."""

import bpy
import numpy as np
from bpy.app.handlers import persistent

from ..animtools import noise_animation
from ..animtools.errors import AnimToolsError
from . import _common
from .noise_bake import PREVIEW_KEY, noise_meshes
from .noise_data import settings_of


def preview_objects():
    return [ob for ob in bpy.data.objects
            if ob.type == 'MESH' and ob.data.shape_keys and PREVIEW_KEY in ob.data.shape_keys.key_blocks]


def update_preview(ob, settings, frame, direction):
    """Fill the preview shape key of ``ob`` with its rest shape displaced at ``frame``."""
    mesh = ob.data
    count = len(mesh.vertices)
    points, normals = np.empty(count * 3), np.empty(count * 3)
    mesh.vertices.foreach_get("co", points)
    mesh.vertices.foreach_get("normal", normals)
    points, normals = points.reshape(-1, 3), normals.reshape(-1, 3)
    ((_, offset),) = noise_animation.displacements(settings, points, [float(frame)], direction, normals)
    block = mesh.shape_keys.key_blocks[PREVIEW_KEY]
    block.data.foreach_set("co", (points + offset).astype(np.float32).reshape(-1))
    block.value = 1.0
    mesh.update()


def remove_preview(ob):
    keys = ob.data.shape_keys
    ob.shape_key_remove(keys.key_blocks[PREVIEW_KEY])
    keys = ob.data.shape_keys
    if keys is not None and len(keys.key_blocks) == 1:
        ob.shape_key_clear()


@persistent
def refresh_previews(scene, depsgraph=None):
    noise = scene.animtools_noise
    if not noise.preview:
        return
    try:
        settings = settings_of(noise)
        for ob in preview_objects():
            update_preview(ob, settings, scene.frame_current, noise.direction)
    except AnimToolsError:
        pass  # the panel's settings are being edited; the operator reports them when run


class ANIMTOOLS_OT_noise_preview(bpy.types.Operator):
    """Show (or hide) the noise displacement of the current frame on the selected meshes, without baking"""

    bl_idname = "animtools.noise_preview"
    bl_label = "Preview Noise"
    bl_options = {'REGISTER', 'UNDO'}

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        noise = context.scene.animtools_noise
        if noise.preview:
            for ob in preview_objects():
                remove_preview(ob)
            noise.preview = False
            return {'FINISHED'}
        meshes = noise_meshes(context, "")
        settings = settings_of(noise)
        for ob in meshes:
            if ob.data.shape_keys is None:
                ob.shape_key_add(name="Basis", from_mix=False)
            if PREVIEW_KEY not in ob.data.shape_keys.key_blocks:
                ob.shape_key_add(name=PREVIEW_KEY, from_mix=False)
            update_preview(ob, settings, context.scene.frame_current, noise.direction)
        noise.preview = True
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
