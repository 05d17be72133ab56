# SPDX-License-Identifier: GPL-3.0-or-later
"""Bake noise displacement of meshes (B.6) to a PC2 point cache or to shape keys.

A PC2 bake is written frame by frame into a temporary file that replaces
the target only when every frame is done, and a Mesh Cache modifier (built
into Blender) plays it, so render farms need no add-on.  The mesh is read
once when nothing deforms it; otherwise it is evaluated on every frame and
must keep its vertex count.
"""

import os
import time

import bpy
import numpy as np

from ...animtools import maths, noise
from ...animtools.errors import AnimToolsError
from ...animtools.io import PC2Writer
from .. import _common, _files, _keyframes, _mesh, compat
from .settings import DisplacementProperties, settings_of

CACHE_MODIFIER = "AnimTools Noise Cache"
PREVIEW_KEY = "AnimTools Noise Preview"
#: Shape keys of an earlier shape-key bake are named with this prefix.
BAKED_KEY_PREFIX = "Noise "
SHAPE_KEY_LIMIT = 1000


def noise_meshes(context, names):
    """The named (or selected) objects, all meshes; anything else is refused by name."""
    objects = _common.resolve_objects(context, names)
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


def evaluated_arrays(context, ob, expected_count):
    """Evaluated object-space (points, normals) of ``ob`` now; the count must not change."""
    with _mesh.mesh_of(context, ob, evaluated=True) as mesh:
        if len(mesh.vertices) != expected_count:
            raise _common.OperatorInputError(
                f"{ob.name!r} changes its vertex count over time ({expected_count} -> {len(mesh.vertices)});"
                " a point cache needs a fixed count")
        return _mesh.positions(mesh), _mesh.vertex_normals(mesh)


class _Sampler:
    """Object-space positions of one mesh per frame: its rest shape plus noise."""

    def __init__(self, context, ob, operator):
        self.context, self.name, self.operator = context, ob.name, operator
        self.count = len(ob.data.vertices)
        self.deformed = is_deformed(ob) or operator.space == 'WORLD' and ob.animation_data is not None
        self.weights = _mesh.vertex_weights(ob, operator.vertex_group)
        self.settings = settings_of(operator)

    def frames(self, frames):
        """Yield (frame, object-space positions (n, 3) float32); a core error names the mesh."""
        try:
            yield from self._frames(frames)
        except AnimToolsError as error:
            raise _common.OperatorInputError(f"{self.name!r}: {error}") from None

    def _frames(self, frames):
        scene = self.context.scene
        if not self.deformed:
            ob = bpy.data.objects[self.name]
            points, normals = evaluated_arrays(self.context, ob, self.count)
            to_noise, from_noise = self._spaces(ob)
            offsets = noise.displacements(
                self.settings, maths.transform_points(to_noise, points), frames, _common.core_name(self.operator.direction),
                maths.transform_normals(to_noise, normals, normalize=False), self.weights)
            for frame, offset in offsets:
                yield frame, self._back(points, offset, from_noise)
            return
        for frame in frames:
            scene.frame_set(int(frame))
            ob = bpy.data.objects[self.name]
            points, normals = evaluated_arrays(self.context, ob, self.count)
            to_noise, from_noise = self._spaces(ob)
            ((_, offset),) = noise.displacements(
                self.settings, maths.transform_points(to_noise, points), [frame], _common.core_name(self.operator.direction),
                maths.transform_normals(to_noise, normals, normalize=False), self.weights)
            yield frame, self._back(points, offset, from_noise)

    def _spaces(self, ob):
        if self.operator.space == 'WORLD':
            world = _common.world_matrix(ob)
            return world, maths.inverse(world)
        return np.eye(4), None

    @staticmethod
    def _back(points, offset, from_noise):
        if from_noise is not None:
            offset = maths.transform_vectors(from_noise, offset)
        return (points + offset).astype(np.float32)


def cache_paths(template, meshes):
    """(filepath as stored in the modifier, absolute path) of each mesh's PC2 cache.

    ``{object}`` becomes :func:`_files.file_name_for` of the object's name,
    so every object has a file of its own; a ``//`` path in a .blend that
    has not been saved goes to Blender's temporary folder
    (:func:`_common.unsaved_fallback`).  Two meshes of this bake, or a
    mesh and another object's earlier cache, that would still share a file
    (a template without ``{object}``, a case-insensitive file system) are
    refused by name.
    """
    if not template.strip():
        raise _common.OperatorInputError("No cache file given: set the file path")
    if len(meshes) > 1 and "{object}" not in template:
        raise _common.OperatorInputError("Several meshes need '{object}' in the file path, one cache each")
    template = _common.unsaved_fallback(template)
    paths, owners = [], {}
    for ob in meshes:
        filepath = template.replace("{object}", _files.file_name_for(ob.name))
        if os.path.isdir(bpy.path.abspath(filepath)):
            raise _common.OperatorInputError(f"{bpy.path.abspath(filepath)!r} is a folder;"
                                             " the file path needs a file name")
        if not filepath.lower().endswith(".pc2"):
            filepath += ".pc2"
        path = _planned_path(filepath)
        # Case-folded, since macOS and Windows file systems do not tell Rock from rock.
        other = owners.setdefault(os.path.normcase(path).casefold(), ob.name)
        if other != ob.name:
            raise _common.OperatorInputError(f"{other!r} and {ob.name!r} would share the cache {path!r};"
                                             " rename one of them")
        paths.append((filepath, path))
    baked = {ob.name for ob in meshes}
    for ob in bpy.data.objects:
        modifier = ob.modifiers.get(CACHE_MODIFIER) if ob.name not in baked and ob.type == 'MESH' else None
        if modifier is not None and modifier.filepath:
            key = os.path.normcase(os.path.abspath(bpy.path.abspath(modifier.filepath))).casefold()
            if key in owners:
                raise _common.OperatorInputError(
                    f"{ob.name!r} already plays the cache {bpy.path.abspath(modifier.filepath)!r};"
                    f" baking {owners[key]!r} there would change it too. Choose another file path")
    return paths


def _planned_path(filepath):
    """The absolute path of a cache; a missing folder is made when the bake writes it."""
    path = os.path.abspath(bpy.path.abspath(filepath))
    if os.path.isdir(path):
        raise _common.OperatorInputError(f"{path!r} is a folder; the file path needs a file name")
    _files.check_target(path)
    parent = os.path.dirname(path)
    while not os.path.isdir(parent):
        if os.path.exists(parent):
            raise _common.OperatorInputError(f"Cannot create folder {os.path.dirname(path)!r}:"
                                             f" {parent!r} is a file")
        parent = os.path.dirname(parent)
    if not os.access(parent, os.W_OK):
        raise _common.OperatorInputError(f"Cannot create folder {os.path.dirname(path)!r}:"
                                         f" {parent!r} is not writable")
    return path


def make_folders(paths):
    for _, path in paths:
        try:
            os.makedirs(os.path.dirname(path), exist_ok=True)
        except OSError as error:
            raise _common.OperatorInputError(f"Cannot create folder {os.path.dirname(path)!r}:"
                                             f" {error.strerror}") from None


def write_pc2(temporary, sampler, frames, progress):
    """Write every frame of ``sampler`` into the file ``temporary``; returns seconds (noise, writing)."""
    noise_seconds = write_seconds = 0.0
    with open(temporary, "wb") as handle:
        with PC2Writer(handle, sampler.count, start_frame=frames[0]) as writer:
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
        _keyframes.write_keys(fcurve, [frame - 1, frame, frame + 1], [0.0, 1.0, 0.0])


class ANIMTOOLS_OT_bake_noise_displacement(DisplacementProperties, bpy.types.Operator):
    """Displace the selected meshes by animated noise and bake it to a point cache or shape keys
    (value noise and turbulence, B.6.1-B.6.2)"""

    bl_idname = "animtools.bake_noise_displacement"
    bl_label = "Bake Noise Displacement"
    bl_options = {'REGISTER', 'UNDO'}
    reference = "B.6.1-B.6.2"

    objects: bpy.props.StringProperty(
        name="Objects", description="Comma-separated mesh names (empty: the selection); "
                                    "quote a name holding a comma: \"Rock, big\"")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        meshes = noise_meshes(context, self.objects)
        frames = _common.frame_range(self.frame_start, self.frame_end)
        settings_of(self)  # bad settings stop here, before anything is touched
        if self.output == 'SHAPE_KEYS' and len(frames) > SHAPE_KEY_LIMIT:
            raise _common.OperatorInputError(f"{len(frames)} frames is too many shape keys; bake to a point cache")
        paths = cache_paths(self.filepath, meshes) if self.output == 'PC2' else None
        samplers = [_Sampler(context, ob, self) for ob in meshes]
        scene = context.scene
        current = scene.frame_current
        paused = self._pause_our_layers(meshes)
        try:
            with _common.Progress(context, len(frames) * len(meshes)) as progress:
                if paths is not None:
                    make_folders(paths)
                    timings = self._bake_caches(samplers, paths, frames, progress)
                else:
                    shapes = [list(self._steps(sampler.frames(frames), index * len(frames), progress))
                              for index, sampler in enumerate(samplers)]
        finally:
            self._restore_layers(paused)
            scene.frame_set(current)
        # Every file is in place (or none is); only now does the scene change.
        if paths is not None:
            for ob, (filepath, _) in zip(meshes, paths):
                attach_cache(bpy.data.objects[ob.name], filepath, self.frame_start)
            noise_seconds, write_seconds = (sum(t[i] for t in timings) for i in (0, 1))
            detail = f": noise {noise_seconds:.2f} s, writing {write_seconds:.2f} s"
            if _common.unsaved_fallback(self.filepath) != self.filepath:
                detail += ". " + _common.temporary_folder_note()
        else:
            for ob, samples in zip(meshes, shapes):
                write_shape_keys(bpy.data.objects[ob.name], samples)
            detail = " to shape keys"
        self.report({'INFO'}, f"Baked {_common.count_noun(len(frames), 'frame')} of "
                              f"{_common.count_noun(len(meshes), 'mesh', 'meshes')}{detail}")
        return {'FINISHED'}

    @staticmethod
    def _bake_caches(samplers, paths, frames, progress):
        """Write every mesh's cache; they replace the old caches together, after the last frame."""
        timings = []
        with _files.staged_outputs() as staged:
            for index, (sampler, (_, path)) in enumerate(zip(samplers, paths)):
                offset = index * len(frames)
                timings.append(write_pc2(staged.add(path), sampler, frames,
                                         lambda step, offset=offset: progress.update(offset + step)))
        return timings

    @staticmethod
    def _steps(samples, offset, progress):
        for step, sample in enumerate(samples):
            progress.update(offset + step)
            yield sample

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
register, _unregister_classes = bpy.utils.register_classes_factory(classes)


def unregister():
    _unregister_classes()
    # The noise kernel's idle worker threads and cached fields go with the add-on.
    noise.release()
