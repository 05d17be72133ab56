# SPDX-License-Identifier: GPL-3.0-or-later
"""Noise displacement bakes, whole or in frame chunks, and the merge of the chunks' part files.

``noise`` without ``--chunk`` is the Bake Noise Displacement operator on the
scene, saved.  With ``--chunk A-B`` it writes only frames A..B of the bake,
as a part file ``<cache>.parts/<A>-<B>.pc2`` beside the cache, and saves no
.blend (a farm runs the chunks of one scene at the same time).  ``merge``
checks the parts and joins them into the cache (``animtools.io.merge_pc2``),
attaches the Mesh Cache modifier as the bake does, and saves the scene: the
cache is byte for byte the one a single ``noise`` run of the frames writes.

A part is sampled by the operator's own code (``displacement._Sampler`` and
``write_pc2``).  The operator itself cannot bake a chunk: its first frame is
also the noise's time origin, so a run over frames A..B alone would start
the motion again at A.
"""

import contextlib
import os
from pathlib import Path
from types import SimpleNamespace

import bpy
import numpy as np

from ..animtools.errors import AnimToolsError
from ..animtools.io import merge_pc2
from ..operators import _common, _files
from ..operators.noise import displacement, settings as noise_settings
from . import _cli, _commands
from ._cli import BakeError, Interrupted, UsageError
from ._commands import NOISE_SETTINGS, OperatorCommand, Setting, default_of, operator_properties, parse_frames

PARTS_SUFFIX = ".parts"


def parts_folder(cache_path):
    """The folder holding the part files of the cache ``cache_path``."""
    return cache_path + PARTS_SUFFIX


def part_path(cache_path, first, last):
    """The part file of frames first..last of the cache ``cache_path``."""
    return os.path.join(parts_folder(cache_path), f"{first:06d}-{last:06d}.pc2")


def part_files(cache_path):
    """The part files beside ``cache_path`` (temporary files of a running or killed task left out)."""
    folder = parts_folder(cache_path)
    try:
        names = os.listdir(folder)
    except (FileNotFoundError, NotADirectoryError):
        return []
    return sorted(os.path.join(folder, name) for name in names
                  if name.lower().endswith(".pc2") and not name.startswith("."))


def _bake_values(properties):
    """Every property of the operator: the given ones over its defaults, each as the operator holds it.

    An operator keeps a float property in single precision within its hard
    limits, and its bake computes with that value; a part bake must too, or
    its samples would differ from the whole bake's in the last bits.
    """
    operator = bpy.ops.animtools.bake_noise_displacement
    rna = operator_properties(operator)
    values = {key: default_of(operator, key) for key in rna}
    values.update(properties)
    for key, value in values.items():
        prop = rna[key]
        if prop.type in ('FLOAT', 'INT') and not getattr(prop, "is_array", False):
            value = min(max(value, prop.hard_min), prop.hard_max)
            values[key] = float(np.float32(value)) if prop.type == 'FLOAT' else int(value)
    return values


def _meshes_and_caches(values):
    """(meshes, [(stored filepath, absolute path)]) of a PC2 bake, checked as the operator checks them."""
    try:
        meshes = displacement.noise_meshes(bpy.context, values["objects"])
        _common.frame_range(values["frame_start"], values["frame_end"])
        noise_settings.settings_of(SimpleNamespace(**values))
    except (_common.OperatorInputError, AnimToolsError) as error:
        raise BakeError(str(error)) from None
    if values["output"] != 'PC2':
        return meshes, None
    try:
        paths = displacement.cache_paths(values["filepath"], meshes)
    except (_common.OperatorInputError, _files.FileOutputError) as error:
        raise UsageError(str(error)) from None
    return meshes, paths


class NoiseCommand(OperatorCommand):
    """``noise``: the operator over the whole range, or one chunk of it as a part file."""

    def add_arguments(self, parser):
        super().add_arguments(parser)
        parser.add_argument("--chunk", metavar="FIRST-LAST",
                            help="bake only these frames of the range, into <cache>.parts/ (a farm task);"
                                 " no .blend is saved; `merge` joins the parts")

    def run(self, options, spec, progress):
        properties = self.properties(options, spec)
        properties.setdefault("objects", "*")
        chunk = parse_frames(options.chunk, "--chunk") if options.chunk is not None else None
        if chunk is not None and options.output is not None:
            raise UsageError("a --chunk bake writes a part file and saves no .blend; --output is for merge")
        scene = _cli.open_scene(options.scene)
        if "filepath" in properties:
            properties["filepath"] = _cli.placeholders(properties["filepath"], scene)
        properties = self.resolve_names(properties)
        values = _bake_values(properties)
        meshes, paths = _meshes_and_caches(values)
        if chunk is not None:
            return self._bake_part(values, meshes, paths, chunk, progress)
        output = _cli.output_path(options, scene)
        _cli.check_output(output, options.make_folders)
        progress.fraction(0.05)
        progress.status(f"noise: baking {_common.count_noun(len(meshes), 'mesh', 'meshes')}")
        with progress.following(0.05, 0.9):
            _cli.run_operator(self.operator, **properties)
        progress.status(f"noise: saving {output}")
        _cli.save_blend(output)
        return f"{self.summary(properties)}; saved {output}"

    def _bake_part(self, values, meshes, paths, chunk, progress):
        start, end = values["frame_start"], values["frame_end"]
        first, last = chunk
        if paths is None:
            raise UsageError("--chunk bakes part of a PC2 point cache; shape keys are not split into parts")
        if first > last or first < start or last > end:
            raise UsageError(f"the chunk {first}-{last} is outside the frames {start}-{end}")
        parts = [part_path(path, first, last) for _, path in paths]
        for part in parts:
            _cli.check_output(Path(part))
        frames = np.arange(first, last + 1, dtype=np.float64)
        context = bpy.context
        # The noise's time origin stays the bake's first frame (settings.frame_start), whatever the chunk.
        settings = SimpleNamespace(**values)
        scene, current = context.scene, context.scene.frame_current
        operator_class = displacement.ANIMTOOLS_OT_bake_noise_displacement
        report = progress.steps(0.05, 0.95, len(frames) * len(meshes))
        progress.status(f"noise: baking frames {first}-{last} of {start}-{end}")
        paused = operator_class._pause_our_layers(meshes)
        try:
            samplers = [displacement._Sampler(context, ob, settings) for ob in meshes]
            with _files.staged_outputs() as staged:
                for index, (sampler, part) in enumerate(zip(samplers, parts)):
                    _cli.make_folder(os.path.dirname(part))
                    offset = index * len(frames)
                    displacement.write_pc2(staged.add(part), sampler, frames,
                                           lambda step, offset=offset: _step(report, offset + step))
        except (_common.OperatorInputError, AnimToolsError, _files.FileOutputError) as error:
            raise BakeError(str(error)) from None
        finally:
            operator_class._restore_layers(paused)
            scene.frame_set(current)
        names = ", ".join(os.path.relpath(part, os.path.dirname(os.path.dirname(part))) for part in parts)
        return f"baked frames {first}-{last} of {_common.count_noun(len(meshes), 'mesh', 'meshes')}: {names}"


def _step(report, step):
    if _common.cancel_requested():
        raise Interrupted()
    report(step)


class MergeCommand(OperatorCommand):
    """``merge``: the part files of every mesh joined into its cache, the modifiers attached, the scene saved."""

    def add_arguments(self, parser):
        super().add_arguments(parser)
        parser.add_argument("--remove-parts", action="store_true",
                            help="delete the part files once the caches and the .blend are saved")

    def run(self, options, spec, progress):
        properties = self.properties(options, spec)
        properties.setdefault("objects", "*")
        scene = _cli.open_scene(options.scene)
        output = _cli.output_path(options, scene)
        _cli.check_output(output, options.make_folders)
        if "filepath" in properties:
            properties["filepath"] = _cli.placeholders(properties["filepath"], scene)
        properties = self.resolve_names(properties)
        values = _bake_values(properties)
        meshes, paths = _meshes_and_caches(values)
        if paths is None:
            raise UsageError("merge joins PC2 point caches; this bake writes shape keys")
        start, end = values["frame_start"], values["frame_end"]
        found = []
        for ob, (_, path) in zip(meshes, paths):
            parts = part_files(path)
            if not parts:
                raise BakeError(f"no part files for {ob.name!r} in {parts_folder(path)}; run the chunk bakes first")
            found.append(parts)
        progress.status(f"merge: joining the parts of {_common.count_noun(len(meshes), 'mesh', 'meshes')}")
        try:
            with _files.staged_outputs() as staged:
                for index, (ob, (_, path), parts) in enumerate(zip(meshes, paths, found)):
                    with open(staged.add(path), "wb") as handle:
                        merge_pc2(parts, handle, frame_start=start, frame_end=end,
                                  point_count=len(ob.data.vertices), sample_rate=1.0)
                    progress.fraction(0.05 + 0.8 * (index + 1) / len(meshes))
                    if _common.cancel_requested():
                        raise Interrupted()
        except (AnimToolsError, _files.FileOutputError) as error:
            raise BakeError(str(error)) from None
        for ob, (filepath, _) in zip(meshes, paths):
            displacement.attach_cache(bpy.data.objects[ob.name], filepath, start)
        progress.status(f"merge: saving {output}")
        _cli.save_blend(output)
        if options.remove_parts:
            for (_, path), parts in zip(paths, found):
                for part in parts:
                    with contextlib.suppress(FileNotFoundError):
                        os.remove(part)
                with contextlib.suppress(OSError):
                    os.rmdir(parts_folder(path))
        caches = ", ".join(path for _, path in paths)
        return f"merged frames {start}-{end} into {caches}; saved {output}"


_OBJECTS = Setting("--objects", "objects", "names",
                   help="meshes (names or comma-separated lists), * for every mesh (default *)")
_CACHE = Setting("--cache", "filepath", help="PC2 path; {object} is the object's name, {scene} the scene file's,"
                                             " // the .blend's folder")
_DISPLACEMENT = [
    Setting("--direction", "direction", "choice"),
    Setting("--space", "space", "choice"),
    Setting("--vertex-group", "vertex_group"),
    Setting("--output-kind", "output", "choice", help="a PC2 point cache (default) or shape keys"),
]

COMMANDS = {
    "noise": NoiseCommand(
        "noise", "bake_noise_displacement", "bake noise displacement of meshes to PC2 caches or shape keys (B.6)", [
            _OBJECTS, *NOISE_SETTINGS, *_DISPLACEMENT, _CACHE,
        ], frames=True,
        summary=lambda c, p: f"baked noise on {_commands._count(p, 'mesh', 'meshes')} over frames {_commands._frames_text(c, p)}"),
    "merge": MergeCommand(
        "merge", "bake_noise_displacement",
        "join the part files of a chunked noise bake into its PC2 caches (takes the bake's own options;"
        " objects, frames and cache say which parts)", [
            _OBJECTS, *NOISE_SETTINGS, *_DISPLACEMENT, _CACHE,
        ], frames=True),
}
