# SPDX-License-Identifier: GPL-3.0-or-later
"""Bake noise displacement of meshes (B.6) to a PC2 point cache or to shape keys.

A PC2 bake is written frame by frame into a temporary file that replaces
the target only when every frame is done, and a Mesh Cache modifier (built
into Blender) plays it, so render farms need no add-on.  The mesh is read
once when nothing deforms it; otherwise it is evaluated on every frame and
must keep its vertex count.
"""

import os

import bpy
import numpy as np

from ..animtools import linalg, noise_animation, pc2, transforms
from . import _common, compat, keyframes
from .noise_data import DisplacementProperties, settings_of

CACHE_MODIFIER = "AnimTools Noise Cache"
PREVIEW_KEY = "AnimTools Noise Preview"
#: Shape keys of an earlier shape-key bake are named with this prefix.
BAKED_KEY_PREFIX = "Noise "
SHAPE_KEY_LIMIT = 1000


def noise_meshes(context, names):
    """The named (or selected) objects, all meshes; anything else is refused by name."""
    objects = _common.objects_named_or_selected(names, context)
    if not objects:
        raise _common.OperatorInputError("Select (or name) the meshes to displace")
    others = [ob.name for ob in objects if ob.type != 'MESH']
    if others:
        raise _common.OperatorInputError(f"Only meshes can be displaced; not: {', '.join(others)}")
    for ob in objects:
        _common.check_editable(ob)
        _common.check_editable(ob.data)
        if not len(ob.data.vertices):
            raise _common.OperatorInputError(f"{ob.name!r} has no vertices")
    return objects


def is_deformed(ob):
    """Whether anything but our own cache can move the vertices from frame to frame."""
    if any(m.name != CACHE_MODIFIER for m in ob.modifiers):
        return True
    keys = ob.data.shape_keys
    return keys is not None and any(not _ours(block.name) for block in keys.key_blocks[1:])


def _ours(key_name):
    return key_name == PREVIEW_KEY or key_name.startswith(BAKED_KEY_PREFIX)


def vertex_weights(ob, group_name):
    """Per-vertex weights of a vertex group (0 where a vertex is not in it)."""
    if not group_name:
        return None
    group = ob.vertex_groups.get(group_name)
    if group is None:
        raise _common.OperatorInputError(f"{ob.name!r} has no vertex group {group_name!r}")
    weights = np.zeros(len(ob.data.vertices))
    index = group.index
    for vertex in ob.data.vertices:
        for element in vertex.groups:
            if element.group == index:
                weights[vertex.index] = element.weight
    return weights


def _mesh_arrays(mesh):
    count = len(mesh.vertices)
    points, normals = np.empty(count * 3), np.empty(count * 3)
    mesh.vertices.foreach_get("co", points)
    mesh.vertices.foreach_get("normal", normals)
    return points.reshape(-1, 3), normals.reshape(-1, 3)


def evaluated_arrays(context, ob, expected_count):
    """Evaluated object-space (points, normals) of ``ob`` now; the count must not change."""
    evaluated = ob.evaluated_get(context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    try:
        if len(mesh.vertices) != expected_count:
            raise _common.OperatorInputError(
                f"{ob.name!r} changes its vertex count over time ({expected_count} -> {len(mesh.vertices)});"
                " a point cache needs a fixed count")
        return _mesh_arrays(mesh)
    finally:
        evaluated.to_mesh_clear()


class _Sampler:
    """Object-space positions of one mesh per frame: its rest shape plus noise."""

    def __init__(self, context, ob, operator):
        self.context, self.name, self.operator = context, ob.name, operator
        self.count = len(ob.data.vertices)
        self.deformed = is_deformed(ob) or operator.space == 'WORLD' and ob.animation_data is not None
        self.weights = vertex_weights(ob, operator.vertex_group)
        self.settings = settings_of(operator)

    def frames(self, frames):
        """Yield (frame, object-space positions (n, 3) float32)."""
        scene = self.context.scene
        if not self.deformed:
            ob = bpy.data.objects[self.name]
            points, normals = evaluated_arrays(self.context, ob, self.count)
            to_noise, from_noise = self._spaces(ob)
            offsets = noise_animation.displacements(
                self.settings, transforms.transform_points(to_noise, points), frames, self.operator.direction,
                transforms.transform_normals(to_noise, normals), self.weights)
            for frame, offset in offsets:
                yield frame, self._back(points, offset, from_noise)
            return
        for frame in frames:
            scene.frame_set(int(frame))
            ob = bpy.data.objects[self.name]
            points, normals = evaluated_arrays(self.context, ob, self.count)
            to_noise, from_noise = self._spaces(ob)
            ((_, offset),) = noise_animation.displacements(
                self.settings, transforms.transform_points(to_noise, points), [frame], self.operator.direction,
                transforms.transform_normals(to_noise, normals), self.weights)
            yield frame, self._back(points, offset, from_noise)

    def _spaces(self, ob):
        if self.operator.space == 'WORLD':
            world = _common.world_matrix(ob)
            return world, linalg.inverse(world)
        return np.eye(4), None

    @staticmethod
    def _back(points, offset, from_noise):
        if from_noise is not None:
            offset = transforms.transform_vectors(from_noise, offset)
        return (points + offset).astype(np.float32)


def cache_path(template, ob, count):
    """The PC2 path for ``ob``: ``{object}`` is replaced by its name; relative to the .blend with //."""
    if count > 1 and "{object}" not in template:
        raise _common.OperatorInputError("Several meshes need '{object}' in the file path, one cache each")
    filepath = template.replace("{object}", bpy.path.clean_name(ob.name))
    if filepath.startswith("//") and not bpy.data.filepath:
        raise _common.OperatorInputError(f"{filepath!r} is relative to the .blend, which has not been saved yet")
    folder = os.path.dirname(bpy.path.abspath(filepath))
    if folder and not os.path.isdir(folder):
        try:
            os.makedirs(folder)
        except OSError as error:
            raise _common.OperatorInputError(f"Cannot create folder {folder!r}: {error}") from None
    return filepath, _common.output_path(filepath, ".pc2")


def write_pc2(path, sampler, frames, progress):
    """Write every frame of ``sampler`` into ``path`` atomically; returns seconds (noise, writing)."""
    import time

    noise_seconds = write_seconds = 0.0
    with _common.atomic_output(path) as temporary:
        with open(temporary, "wb") as handle:
            with pc2.PC2Writer(handle, sampler.count, start_frame=frames[0]) as writer:
                start = time.perf_counter()
                for step, (_, positions) in enumerate(sampler.frames(frames)):
                    middle = time.perf_counter()
                    writer.write(positions)
                    end = time.perf_counter()
                    noise_seconds += middle - start
                    write_seconds += end - middle
                    start = end
                    progress(step)
    return noise_seconds, write_seconds


def attach_cache(ob, filepath, frame_start):
    """Add (or update) the Mesh Cache modifier that plays ``filepath``, last in the stack."""
    modifier = ob.modifiers.get(CACHE_MODIFIER) or ob.modifiers.new(CACHE_MODIFIER, 'MESH_CACHE')
    modifier.cache_format = 'PC2'
    modifier.filepath = filepath
    modifier.frame_start = frame_start
    modifier.play_mode = 'SCENE'
    modifier.time_mode = 'FRAME'
    modifier.deform_mode = 'OVERWRITE'
    modifier.forward_axis, modifier.up_axis = 'POS_Y', 'POS_Z'
    modifier.show_viewport = modifier.show_render = True
    ob.modifiers.move(list(ob.modifiers).index(modifier), len(ob.modifiers) - 1)


def write_shape_keys(ob, samples):
    """One shape key per frame, keyed to weight 1 on its frame and 0 on its neighbours."""
    mesh = ob.data
    if mesh.shape_keys is None:
        ob.shape_key_add(name="Basis", from_mix=False)
    for frame, positions in samples:
        name = f"{BAKED_KEY_PREFIX}{int(frame):04d}"
        block = mesh.shape_keys.key_blocks.get(name) or ob.shape_key_add(name=name, from_mix=False)
        block.data.foreach_set("co", positions.reshape(-1))
        block.value = 0.0
        fcurve = compat.ensure_fcurve(mesh.shape_keys, f'key_blocks["{name}"].value', 0, group_name="Noise")
        keyframes.write_keys(fcurve, [frame - 1, frame, frame + 1], [0.0, 1.0, 0.0])


class ANIMTOOLS_OT_bake_noise_displacement(DisplacementProperties, bpy.types.Operator):
    """Displace the selected meshes by animated noise and bake it to a point cache or shape keys"""

    bl_idname = "animtools.bake_noise_displacement"
    bl_label = "Bake Noise Displacement"
    bl_options = {'REGISTER', 'UNDO'}

    objects: bpy.props.StringProperty(name="Objects", description="Comma-separated mesh names (empty: selection)")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        meshes = noise_meshes(context, self.objects)
        frames = _common.frame_range(self.frame_start, self.frame_end)
        settings_of(self)  # bad settings stop here, before anything is touched
        if self.output == 'SHAPE_KEYS' and len(frames) > SHAPE_KEY_LIMIT:
            raise _common.OperatorInputError(f"{len(frames)} frames is too many shape keys; bake to a point cache")
        scene = context.scene
        current = scene.frame_current
        window_manager = context.window_manager
        window_manager.progress_begin(0, len(frames) * len(meshes))
        paused = self._pause_our_layers(meshes)
        try:
            reports = [self._bake_one(context, ob, frames, len(meshes), index, window_manager)
                       for index, ob in enumerate(meshes)]
        finally:
            self._restore_layers(paused)
            scene.frame_set(current)
            window_manager.progress_end()
        for ob, (filepath, _) in zip(meshes, reports):
            if filepath is not None:
                attach_cache(bpy.data.objects[ob.name], filepath, self.frame_start)
        noise_seconds = sum(r[1][0] for r in reports)
        write_seconds = sum(r[1][1] for r in reports)
        self.report({'INFO'}, f"Baked {len(frames)} frames of {len(meshes)} mesh(es):"
                              f" noise {noise_seconds:.2f} s, writing {write_seconds:.2f} s")
        return {'FINISHED'}

    def _bake_one(self, context, ob, frames, count, index, window_manager):
        sampler = _Sampler(context, ob, self)
        offset = index * len(frames)

        def progress(step):
            window_manager.progress_update(offset + step)

        if self.output == 'PC2':
            filepath, path = cache_path(self.filepath, ob, count)
            return filepath, write_pc2(path, sampler, frames, progress)
        samples = list(sampler.frames(frames))
        write_shape_keys(bpy.data.objects[ob.name], samples)
        return None, (0.0, 0.0)

    @staticmethod
    def _pause_our_layers(meshes):
        # An earlier bake's cache and the preview must not feed the new one.
        paused = []
        for ob in meshes:
            modifier = ob.modifiers.get(CACHE_MODIFIER)
            if modifier is not None and modifier.show_viewport:
                modifier.show_viewport = False
                paused.append((ob.name, "modifier"))
            keys = ob.data.shape_keys
            for block in (keys.key_blocks if keys else ()):
                if _ours(block.name) and not block.mute:
                    block.mute = True
                    paused.append((ob.name, block.name))
        return paused

    @staticmethod
    def _restore_layers(paused):
        for name, kind in paused:
            ob = bpy.data.objects[name]
            if kind == "modifier":
                ob.modifiers[CACHE_MODIFIER].show_viewport = True
            elif ob.data.shape_keys and kind in ob.data.shape_keys.key_blocks:
                ob.data.shape_keys.key_blocks[kind].mute = False


classes = (ANIMTOOLS_OT_bake_noise_displacement,)
register, unregister = bpy.utils.register_classes_factory(classes)
