# SPDX-License-Identifier: GPL-3.0-or-later
"""Bounding volumes of selected meshes as new objects (B.2.10).

Every operator reads world-space vertices in bulk, asks the core for the
volume, and writes a new object into the "AnimTools Bounds" collection.
Source objects are never modified.
"""

import bmesh
import bpy
import numpy as np

from ..animtools import bounds, hull, polytopes
from . import _common

COLLECTION = "AnimTools Bounds"
COLLIDER_PREFIXES = ("UCX_", "UBX_", "USP_")
GROUP_ITEMS = [
    ('EACH', "Each Object", "One volume per selected mesh"),
    ('ALL', "Whole Selection", "One volume around every selected mesh"),
]
KDOP_ITEMS = [(str(k), f"{k}-DOP", f"The standard {k} planes") for k in (6, 14, 18, 26)]


def _source_objects(context, names):
    objects = _common.objects_named_or_selected(names, context)
    meshes = [ob for ob in objects if ob.type == 'MESH']
    if not meshes:
        raise _common.OperatorInputError("Select (or name) at least one mesh object")
    skipped = [ob.name for ob in objects if ob.type != 'MESH']
    return meshes, skipped


def world_vertices(context, ob, use_modifiers):
    """World-space vertex positions (n, 3) of a mesh object, read in bulk."""
    if use_modifiers:
        evaluated = ob.evaluated_get(context.evaluated_depsgraph_get())
        mesh = evaluated.to_mesh()
        try:
            local = _vertex_array(mesh)
        finally:
            evaluated.to_mesh_clear()
    else:
        local = _vertex_array(ob.data)
    return _common.transform_points(ob, local)


def _vertex_array(mesh):
    coordinates = np.empty(len(mesh.vertices) * 3, dtype=np.float64)
    mesh.vertices.foreach_get("co", coordinates)
    return coordinates.reshape(-1, 3)


def mesh_from_polygons(name, vertices, faces):
    """A new mesh with ``vertices`` (n, 3) and polygon ``faces`` (index arrays), built in bulk."""
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(vertices))
    mesh.vertices.foreach_set("co", np.ascontiguousarray(vertices, dtype=np.float32).reshape(-1))
    sizes = np.array([len(face) for face in faces], dtype=np.int32)
    if len(faces):
        mesh.loops.add(int(sizes.sum()))
        mesh.loops.foreach_set("vertex_index", np.concatenate(faces).astype(np.int32))
        mesh.polygons.add(len(faces))
        mesh.polygons.foreach_set("loop_start", np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int32))
        mesh.polygons.foreach_set("loop_total", sizes)
    mesh.update(calc_edges=True)
    mesh.validate()
    return mesh


def _output_name(prefix, source_name):
    if prefix in COLLIDER_PREFIXES:
        # Unreal's collision convention: <prefix><render mesh name>_<number>.
        return f"{prefix}{source_name}_00"
    return f"{prefix}{source_name}"


class BoundsOperator:
    """Shared properties and the per-object / whole-selection loop."""

    bl_options = {'REGISTER', 'UNDO'}

    objects: bpy.props.StringProperty(name="Objects", description="Comma-separated mesh names (empty: selection)")
    group: bpy.props.EnumProperty(name="Volumes", items=GROUP_ITEMS, default='EACH')
    use_modifiers: bpy.props.BoolProperty(name="Modifiers", default=True,
                                          description="Bound the mesh with its modifiers applied")
    parent: bpy.props.BoolProperty(name="Parent to Source", default=False,
                                   description="Parent each volume to its source object, keeping it in place")
    prefix: bpy.props.StringProperty(name="Prefix", default="", description="Name prefix, e.g. UCX_ for game-engine colliders")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        meshes, skipped = _source_objects(context, self.objects)
        window_manager = context.window_manager
        window_manager.progress_begin(0, len(meshes) + 1)
        try:
            groups = ([(ob.name, [ob]) for ob in meshes] if self.group == 'EACH'
                      else [("Selection", meshes)])
            results = []
            for step, (name, members) in enumerate(groups):
                points = np.concatenate([world_vertices(context, ob, self.use_modifiers) for ob in members])
                if len(points) == 0:
                    raise _common.OperatorInputError(f"{name!r} has no vertices")
                results.append((name, members, self.compute(points)))
                window_manager.progress_update(step + 1)
        finally:
            window_manager.progress_end()

        collection = _common.ensure_collection(context, COLLECTION)
        created = []
        for name, members, result in results:
            ob = self.build(_output_name(self.prefix, name), result, collection)
            for key, value in self.figures(result).items():
                ob[key] = value
            ob["animtools_source"] = ", ".join(member.name for member in members)
            if self.parent and len(members) == 1:
                ob.parent = members[0]
                ob.matrix_parent_inverse = members[0].matrix_world.inverted()
            created.append(ob)
        message = f"Created {len(created)} {self.bl_label.lower()}(s)"
        if skipped:
            message += f"; skipped non-meshes: {', '.join(skipped)}"
        self.report({'INFO'}, message)
        return {'FINISHED'}

    def link_mesh(self, name, vertices, faces, collection):
        ob = bpy.data.objects.new(name, mesh_from_polygons(name, vertices, faces))
        ob.display_type = 'WIRE'
        collection.objects.link(ob)
        return ob


class ANIMTOOLS_OT_convex_hull(BoundsOperator, bpy.types.Operator):
    """Create the convex hull of the selected meshes, with coplanar faces merged into polygons"""

    bl_idname = "animtools.convex_hull"
    bl_label = "Convex Hull"

    method: bpy.props.EnumProperty(name="Method", default='FAST', items=[
        ('FAST', "Fast", "Quickhull, for real meshes"),
        ('GIFT_WRAP', "Gift Wrapping", "The book's method (B.2.10 steps 1-4): slow, kept as the reference"),
    ])

    tolerance: bpy.props.FloatProperty(
        name="Flatness", default=1e-6, min=1e-12, max=1e-2, precision=8,
        description="Faces closer to coplanar than this fraction of the model's size merge into one polygon "
                    "(Blender stores coordinates in float32, so below about 1e-6 flat faces stay split)")

    def compute(self, points):
        return (hull.convex_hull if self.method == 'FAST' else hull.gift_wrap_hull)(points, tolerance=self.tolerance)

    def build(self, name, result, collection):
        return self.link_mesh(name, result.vertices, result.faces, collection)

    def figures(self, result):
        return {"volume": float(result.volume), "area": float(result.area), "vertices": len(result.vertices),
                "faces": len(result.faces)}


class ANIMTOOLS_OT_bounding_sphere(BoundsOperator, bpy.types.Operator):
    """Create the bounding sphere of the selected meshes (an Empty with sphere display, and optionally a mesh)"""

    bl_idname = "animtools.bounding_sphere"
    bl_label = "Bounding Sphere"

    method: bpy.props.EnumProperty(name="Method", default='EXACT', items=[
        ('EXACT', "Exact", "The smallest sphere around every vertex"),
        ('RITTER', "Ritter", "Ritter's fast approximation (Fig. B.23), a few percent larger"),
    ])
    add_mesh: bpy.props.BoolProperty(name="Low-Poly Mesh", default=False,
                                     description="Also create an icosphere mesh that encloses the sphere")

    def compute(self, points):
        return (bounds.minimal_sphere if self.method == 'EXACT' else bounds.ritter_sphere)(points)

    def build(self, name, result, collection):
        empty = bpy.data.objects.new(name, None)
        empty.empty_display_type = 'SPHERE'
        empty.location = tuple(result.center)
        empty.empty_display_size = float(result.radius)
        collection.objects.link(empty)
        if self.add_mesh:
            shell = bmesh.new()
            try:
                bmesh.ops.create_icosphere(shell, subdivisions=2, radius=1.0)
                mesh = bpy.data.meshes.new(f"{name} mesh")
                shell.to_mesh(mesh)
            finally:
                shell.free()
            vertices = _vertex_array(mesh)
            # Scaled so its flat faces enclose the sphere, not just its corners.
            scale = float(result.radius) * polytopes.circumscribing_scale(vertices)
            mesh.vertices.foreach_set("co", (vertices * scale).astype(np.float32).reshape(-1))
            mesh.update()
            shell_object = bpy.data.objects.new(f"{name} mesh", mesh)
            shell_object.display_type = 'WIRE'
            shell_object.parent = empty
            collection.objects.link(shell_object)
        return empty

    def figures(self, result):
        return {"radius": float(result.radius), "center": [float(c) for c in result.center],
                "volume": float(4.0 / 3.0 * np.pi * result.radius ** 3)}


class ANIMTOOLS_OT_bounding_box(BoundsOperator, bpy.types.Operator):
    """Create the axis-aligned or the smallest oriented bounding box of the selected meshes"""

    bl_idname = "animtools.bounding_box"
    bl_label = "Bounding Box"

    kind: bpy.props.EnumProperty(name="Kind", default='OBB', items=[
        ('AABB', "Axis Aligned", "Aligned with the world axes"),
        ('OBB', "Oriented", "The smallest box found over all orientations (never larger than the AABB)"),
    ])

    def compute(self, points):
        return bounds.aabb(points) if self.kind == 'AABB' else bounds.oriented_box(points)

    def build(self, name, result, collection):
        box_hull = hull.convex_hull(result.corners())
        return self.link_mesh(name, box_hull.vertices, box_hull.faces, collection)

    def figures(self, result):
        return {"volume": float(result.volume), "center": [float(c) for c in result.center],
                "half_extents": [float(h) for h in result.half_extents]}


class ANIMTOOLS_OT_bounding_slabs(BoundsOperator, bpy.types.Operator):
    """Create the k-DOP (bounding slabs, Eq. B.32) of the selected meshes"""

    bl_idname = "animtools.bounding_slabs"
    bl_label = "Bounding Slabs"

    directions: bpy.props.EnumProperty(name="Planes", items=KDOP_ITEMS, default='26')

    def compute(self, points):
        return bounds.kdop(points, int(self.directions))

    def build(self, name, result, collection):
        vertices, faces = polytopes.slab_polytope(result)
        return self.link_mesh(name, vertices, faces, collection)

    def figures(self, result):
        return {"planes": 2 * len(result.normals), "minimum": [float(v) for v in result.minimum],
                "maximum": [float(v) for v in result.maximum]}


classes = (ANIMTOOLS_OT_convex_hull, ANIMTOOLS_OT_bounding_sphere, ANIMTOOLS_OT_bounding_box,
           ANIMTOOLS_OT_bounding_slabs)
register, unregister = bpy.utils.register_classes_factory(classes)
