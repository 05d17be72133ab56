# SPDX-License-Identifier: GPL-3.0-or-later
"""``colliders``: game-engine collision volumes for the meshes of a .blend, .obj, .glb or .fbx file.

The file is opened (a .blend) or imported into an empty scene (through
Blender's own importers); every mesh named (by default every mesh that is
not a collider already) gets a convex hull, box, sphere or k-DOP from the
bounds operators, named as Unreal expects (``UCX_<mesh>_00``, ``UBX_``,
``USP_``); then the scene is saved (.blend) or the meshes and their
colliders exported (.fbx, .glb, .obj).  ``{object}`` in the output writes
one file per mesh.  Every file is staged and replaces its target only when
all of them are written.
"""

import contextlib
import json
import os
from pathlib import Path

import bpy

from ..operators import _common, _files, _results
from . import _cli
from ._cli import BakeError, UsageError
from ._commands import check_names_exist, object_names

#: kind -> (operator, default prefix, what the report calls it)
KINDS = {
    "hull": ("convex_hull", "UCX_", "convex hull"),
    "box": ("bounding_box", "UBX_", "box"),
    "sphere": ("bounding_sphere", "USP_", "sphere"),
    "kdop": ("bounding_slabs", "UCX_", "k-DOP"),
}
COLLIDER_PREFIXES = ("UCX_", "UBX_", "USP_", "UCP_")
MESH_FORMATS = (".fbx", ".glb", ".obj")
#: Settings a spec may give, with the check of each value.
SPEC_KEYS = {
    "objects": None, "kind": tuple(KINDS), "planes": ("6", "14", "18", "26"), "box": ("oriented", "aligned"),
    "method": ("fast", "gift_wrap", "exact", "ritter"), "prefix": str, "use_modifiers": bool, "add_mesh": bool,
}


def _import(path):
    """Load the mesh file ``path`` into an empty scene with Blender's importer for its format."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    importers = {".obj": bpy.ops.wm.obj_import, ".fbx": bpy.ops.import_scene.fbx, ".glb": bpy.ops.import_scene.gltf}
    try:
        result = importers[path.suffix.lower()](filepath=str(path))
    except RuntimeError as error:
        raise UsageError(f"cannot import {path}: {str(error).removeprefix('Error: ').strip()}") from None
    if result != {'FINISHED'}:
        raise UsageError(f"cannot import {path}: the importer returned {', '.join(sorted(result))}")


def _open_input(path):
    if path is None:
        return _cli.open_scene(None)
    if path.suffix.lower() in MESH_FORMATS:
        if not path.is_file():
            raise UsageError(f"no such file: {path}")
        _import(path)
        return path
    if path.suffix.lower() != ".blend":
        raise UsageError(f"{path}: colliders read .blend, {', '.join(MESH_FORMATS)} files")
    return _cli.open_scene(path)


def _export(path, objects, suffix):
    """Write ``objects`` (selected for the exporter) to ``path`` in the format of ``suffix``."""
    view_layer = bpy.context.view_layer
    for ob in view_layer.objects:
        ob.select_set(False)
    for ob in objects:
        ob.select_set(True)
    view_layer.objects.active = objects[0]
    if suffix == ".fbx":
        result = bpy.ops.export_scene.fbx(filepath=path, use_selection=True, use_mesh_modifiers=True)
    elif suffix == ".obj":
        result = bpy.ops.wm.obj_export(filepath=path, export_selected_objects=True, export_materials=False)
    else:
        # The glTF exporter adds ".glb" to a name without it; the staged name is moved back.
        named = path + ".glb"
        try:
            result = bpy.ops.export_scene.gltf(filepath=named, export_format='GLB', use_selection=True)
            os.replace(named, path)
        finally:
            with contextlib.suppress(FileNotFoundError):
                os.remove(named)
    if result != {'FINISHED'}:
        raise BakeError(f"the {suffix} exporter returned {', '.join(sorted(result))}")


class CollidersCommand:
    name = "colliders"
    help = "collision volumes (UCX_/UBX_/USP_) for every mesh of a .blend, .obj, .glb or .fbx file"
    scene_help = "the .blend, .obj, .glb or .fbx file (default: the .blend Blender has open)"

    def add_arguments(self, parser):
        parser.add_argument("--objects", nargs="+", action="extend", metavar="NAMES",
                            help="meshes (names or comma-separated lists), * for every mesh that is not"
                                 " a collider already (default *)")
        parser.add_argument("--kind", choices=tuple(KINDS), type=str.lower,
                            help="convex hull (default), box, sphere or k-DOP")
        parser.add_argument("--planes", choices=SPEC_KEYS["planes"], help="planes of a k-DOP (default 18)")
        parser.add_argument("--box", choices=SPEC_KEYS["box"], type=str.lower,
                            help="oriented (default: the smallest) or axis-aligned")
        parser.add_argument("--method", choices=SPEC_KEYS["method"], type=str.lower,
                            help="hull: fast (default) or gift_wrap; sphere: exact (default) or ritter")
        parser.add_argument("--prefix", help="name prefix (default by kind: UCX_ hull and k-DOP, UBX_ box,"
                                             " USP_ sphere; empty: <mesh>_hull etc.)")
        parser.add_argument("--no-modifiers", dest="use_modifiers", action="store_const", const=False,
                            help="bound the meshes without their modifiers")
        parser.add_argument("--sphere-mesh", dest="add_mesh", action="store_const", const=True,
                            help="spheres also get an icosphere mesh that encloses them")
        parser.set_defaults(use_modifiers=None, add_mesh=None)

    def settings(self, options, spec):
        unknown = sorted(set(spec) - set(SPEC_KEYS))
        if unknown:
            raise UsageError(f"unknown colliders setting(s) {unknown}; known: {sorted(SPEC_KEYS)}")
        settings = {}
        for key, rule in SPEC_KEYS.items():
            value = spec.get(key)
            if value is None or rule is None:
                settings[key] = value
            elif isinstance(rule, tuple):
                if str(value).lower() not in rule:
                    raise UsageError(f"{key} must be one of {', '.join(rule)}; got {json.dumps(value)[:60]}")
                settings[key] = str(value).lower()
            elif not isinstance(value, rule):
                raise UsageError(f"{key} must be {'text' if rule is str else 'true or false'};"
                                 f" got {json.dumps(value)[:60]}")
            else:
                settings[key] = value
        for key in SPEC_KEYS:
            if getattr(options, key, None) is not None:
                settings[key] = getattr(options, key)
        settings["kind"] = settings["kind"] or "hull"
        return settings

    def operator_properties(self, settings):
        kind = settings["kind"]
        operator, prefix, _ = KINDS[kind]
        properties = {"group": 'EACH', "prefix": prefix if settings["prefix"] is None else settings["prefix"]}
        if settings["use_modifiers"] is not None:
            properties["use_modifiers"] = settings["use_modifiers"]
        method = settings["method"]
        if method is not None:
            allowed = {"hull": ("fast", "gift_wrap"), "sphere": ("exact", "ritter")}.get(kind, ())
            if method not in allowed:
                raise UsageError(f"--method {method} is not a method of the {kind}"
                                 + (f" (choose from {', '.join(allowed)})" if allowed else ""))
            properties["method"] = method.upper()
        if kind == "kdop":
            properties["directions"] = settings["planes"] or "18"
        elif settings["planes"] is not None:
            raise UsageError("--planes is for --kind kdop")
        if kind == "box":
            properties["kind"] = 'AABB' if settings["box"] == "aligned" else 'OBB'
        elif settings["box"] is not None:
            raise UsageError("--box is for --kind box")
        if settings["add_mesh"] is not None:
            if kind != "sphere":
                raise UsageError("--sphere-mesh is for --kind sphere")
            properties["add_mesh"] = settings["add_mesh"]
        return getattr(bpy.ops.animtools, operator), properties

    def _targets(self, output, source, options):
        """The output path's suffix, checked before any work (its folder must exist and be writable)."""
        suffix = output.suffix.lower()
        if suffix not in (".blend", *MESH_FORMATS):
            raise UsageError(f"{output}: colliders write .blend, {', '.join(MESH_FORMATS)} files")
        if suffix == ".blend" and "{object}" in str(output):
            raise UsageError("a .blend holds the whole scene: {object} in --output is for .fbx, .glb and .obj")
        # Exports make their folders ({scene}/{object}.fbx); a .blend's must exist unless --make-folders.
        _cli.check_output(Path(_cli.placeholders(str(output), source, "probe")),
                          suffix != ".blend" or options.make_folders)
        return suffix

    def run(self, options, spec, progress):
        settings = self.settings(options, spec)
        operator, properties = self.operator_properties(settings)
        source = options.scene or (Path(bpy.data.filepath) if bpy.data.filepath else None)
        if source is None:
            raise UsageError("no scene: give a .blend, .obj, .glb or .fbx file")
        output = options.output or source
        suffix = self._targets(output, source, options)
        progress.status(f"colliders: reading {source}")
        _open_input(options.scene)
        meshes = self._meshes(settings["objects"])
        made = {}
        report = progress.steps(0.1, 0.85, len(meshes))
        progress.status(f"colliders: {_common.count_noun(len(meshes), KINDS[settings['kind']][2])} to make")
        for step, name in enumerate(meshes):
            before = set(bpy.data.objects)
            _cli.run_operator(operator, objects=_common.format_names([name]), **properties)
            made[name] = _replace_earlier([ob for ob in bpy.data.objects if ob not in before], meshes)
            report(step + 1)
            if _common.cancel_requested():
                raise _cli.Interrupted()
        progress.status(f"colliders: writing {output}")
        written = self._write(output, suffix, source, made)
        names = ", ".join(ob.name for obs in made.values() for ob in obs)
        return f"made {names}; wrote {', '.join(written)}"

    def _meshes(self, objects):
        names = object_names(objects if objects is not None else "*")
        if objects is None or objects == "*" or objects == ["*"]:
            # Not the colliders of an earlier run: game-engine names, or volumes AnimTools made.
            made_by_us = _results.key("source")
            names = [name for name in names if not name.startswith(COLLIDER_PREFIXES)
                     and made_by_us not in bpy.data.objects[name]]
        check_names_exist(names)
        others = [name for name in names if bpy.data.objects[name].type != 'MESH']
        if others:
            raise BakeError(f"not meshes: {', '.join(others)}")
        if not names:
            raise BakeError(f"no meshes in {_cli.scene_label()}")
        return names

    def _write(self, output, suffix, source, made):
        if suffix == ".blend":
            path = Path(_cli.placeholders(str(output), source))
            _cli.save_blend(path)
            return [str(path)]
        if "{object}" in str(output):
            files = [(Path(_cli.placeholders(str(output), source, name)), [bpy.data.objects[name], *made[name]])
                     for name in made]
        else:
            files = [(Path(_cli.placeholders(str(output), source)),
                      [ob for name in made for ob in (bpy.data.objects[name], *made[name])])]
        try:
            with _files.staged_outputs() as staged:
                for path, objects in files:
                    _cli.make_folder(path.parent)
                    _export(staged.add(path.resolve()), objects, suffix)
                    if _common.cancel_requested():
                        raise _cli.Interrupted()
        except _files.FileOutputError as error:
            raise BakeError(str(error)) from None
        except RuntimeError as error:
            raise BakeError(f"cannot export: {str(error).removeprefix('Error: ').strip()}") from None
        return [str(path) for path, _ in files]


def _replace_earlier(created, meshes):
    """The objects just created; one that Blender renamed (``UCX_Rock_00.001``) because an earlier
    collider has its name replaces that earlier one, so a rerun gives the same names."""
    kept = []
    for ob in sorted(created, key=lambda ob: len(ob.name)):
        base, dot, number = ob.name.rpartition(".")
        earlier = bpy.data.objects.get(base) if dot and number.isdigit() else None
        if earlier is not None and earlier not in created and earlier.name not in meshes:
            for child in earlier.children_recursive:
                if child not in created:
                    bpy.data.objects.remove(child)
            bpy.data.objects.remove(earlier)
            ob.name = base
        kept.append(ob)
    return kept


COMMANDS = {"colliders": CollidersCommand()}
