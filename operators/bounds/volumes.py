# SPDX-License-Identifier: GPL-3.0-or-later
"""Bounding volumes of selected meshes as new objects (B.2.10).

Every operator reads world-space vertices in bulk, asks the core for the
volume, and writes a new object named after its source and kind
(``Cube_hull``, ``Cube_sphere``, ``Cube_box``, ``Cube_kdop18``;
``Selection_hull`` for one volume around the whole selection) into the
output collection of the add-on preferences.  Source objects are never
modified.
"""

import bmesh
import bpy
import numpy as np

from ...animtools import bounds
from .. import _common, _mesh, _names, _results, compat

COLLIDER_PREFIXES = ("UCX_", "UBX_", "USP_")
#: The source name of one volume around the whole selection (``group='ALL'``).
SELECTION_NAME = "Selection"
GROUP_ITEMS = [
    ('EACH', "Each Object", "One volume per selected mesh"),
    ('ALL', "Whole Selection", "One volume around every selected mesh"),
]
KDOP_ITEMS = [(str(k), f"{k}-DOP", f"{k} planes: {description}") for k, description in (
    (6, "the three axes (an axis-aligned box)"), (14, "the axes and the four cube diagonals"),
    (18, "the axes and the six edge diagonals"), (26, "the axes, the cube diagonals and the edge diagonals"))]


def _source_objects(context, names):
    objects = _common.resolve_objects(context, names)
    meshes = [ob for ob in objects if ob.type == 'MESH']
    if not meshes:
        raise _common.OperatorInputError("Select (or name) at least one mesh object")
    skipped = [ob.name for ob in objects if ob.type != 'MESH']
    return meshes, skipped


#: The largest float32: Blender stores locations, scales and vertices in single precision.
FLOAT32_LIMIT = float(np.finfo(np.float32).max)

def _unit_shell():
    """Vertices (n, 3) and faces of a 2-subdivision icosphere whose flat faces enclose the unit sphere."""
    shell = bmesh.new()
    try:
        bmesh.ops.create_icosphere(shell, subdivisions=2, radius=1.0)
        shell.verts.index_update()
        vertices = np.array([tuple(v.co) for v in shell.verts], dtype=np.float64)
        faces = [np.array([v.index for v in face.verts]) for face in shell.faces]
    finally:
        shell.free()
    return vertices * bounds.circumscribing_scale(vertices), faces


#: Steps of the progress bar per volume.
PROGRESS_TICKS = 1000

#: Default vertex limit of the convex hull operator.  The worst case is a
#: mesh whose every vertex is on the hull (a dense UV sphere): 500,000
#: vertices took 22 s and 0.8 GB on a busy two-core machine, 2M took 98 s
#: and 2.6 GB.  Most meshes have far fewer hull vertices and run much
#: faster, so the limit is a property (0 turns it off).
HULL_VERTEX_LIMIT = 500_000


def _output_name(prefix, source_name, suffix):
    """The name of the volume made for ``source_name``: ``<prefix><source>_<suffix>``, within
    Blender's name length (the source name is shortened, never the kind)."""
    if prefix in COLLIDER_PREFIXES:
        # Unreal's collision convention: <prefix><render mesh name>_<number>.
        # A cut name would no longer match its render mesh, so it is refused.
        return _names.check(f"{prefix}{source_name}_00", f"the collider of {source_name!r}", compat.ID_NAME_BYTES)
    ending = f"_{suffix}"
    room = compat.ID_NAME_BYTES - _names.byte_length(prefix + ending)
    name = f"{prefix}{_names.truncated(source_name, max(room, 0))}{ending}"
    return _names.truncated(name, compat.ID_NAME_BYTES)  # a prefix longer than a name holds is cut


class BoundsOperator:
    """Shared properties and the per-object / whole-selection loop."""

    bl_options = {'REGISTER', 'UNDO'}

    #: Names the volume (``<source>_<suffix>``) and the report ("1 bounding box", "2 bounding boxes").
    suffix = ""
    noun = ("", "")

    objects: bpy.props.StringProperty(
        name="Objects", description="Comma-separated mesh names (empty: the selected meshes); "
                                    "quote a name holding a comma: \"Rock, big\"")
    group: bpy.props.EnumProperty(name="Volumes", items=GROUP_ITEMS, default='EACH',
                                  description="One volume per mesh, or one around them all")
    use_modifiers: bpy.props.BoolProperty(name="Modifiers", default=True,
                                          description="Bound the mesh with its modifiers applied")
    parent: bpy.props.BoolProperty(name="Parent to Source", default=False,
                                   description="Parent each volume to its source object, keeping it in place")
    prefix: bpy.props.StringProperty(
        name="Prefix", default="",
        description="Name prefix; UCX_, UBX_ or USP_ name game-engine colliders UCX_<mesh>_00 as Unreal expects")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        meshes, skipped = _source_objects(context, self.objects)
        groups = ([(ob.name, [ob]) for ob in meshes] if self.group == 'EACH'
                  else [(SELECTION_NAME, meshes)])
        for name, _ in groups:
            _output_name(self.prefix, name, self.suffix)  # a name that cannot be made is refused before any work
        # The bar runs over PROGRESS_TICKS per volume; the core reports its
        # own progress within each, and a cancel stops it (nothing is made).
        ticks = PROGRESS_TICKS
        results = []
        with _common.Progress(context, ticks * len(groups)) as progress:
            for step, (name, members) in enumerate(groups):
                points = np.concatenate([_mesh.world_positions(context, ob, self.use_modifiers) for ob in members])
                if len(points) == 0:
                    raise _common.OperatorInputError(f"{name!r} has no vertices")
                self.check_size(name, points)
                progress.update(step * ticks)

                def report(done, total, base=step * ticks):
                    progress.update(base + ticks * min(done, total) // max(total, 1))

                result = self.compute(points, report)
                # Everything that could refuse runs before the first object is created.
                self.validate_result(name, result)
                results.append((name, members, result))
                progress.update((step + 1) * ticks)

        collection = _common.output_collection(context)
        created = []
        for name, members, result in results:
            ob = self.build(_output_name(self.prefix, name, self.suffix), result, collection)
            _results.store(ob, _results.BOUNDING_VOLUME,
                           {**self.figures(result), "source": ", ".join(member.name for member in members)})
            if self.parent and len(members) == 1:
                ob.parent = members[0]
                ob.matrix_parent_inverse = members[0].matrix_world.inverted()
            created.append(ob)
        message = f"Created {_common.count_noun(len(created), *self.noun)} in {collection.name!r}"
        if skipped:
            message += f"; skipped non-meshes: {', '.join(skipped)}"
        self.report({'INFO'}, message)
        return {'FINISHED'}

    def check_size(self, name, points):
        """Refuse input too large for the method (raise OperatorInputError) before any work."""

    def validate_result(self, name, result):
        """Refuse a result the scene cannot hold (raise OperatorInputError); nothing is created yet."""

    def link_mesh(self, name, vertices, faces, collection):
        ob = bpy.data.objects.new(name, _mesh.new_mesh(name, vertices, faces))
        ob.display_type = 'WIRE'
        collection.objects.link(ob)
        return ob


class ANIMTOOLS_OT_convex_hull(BoundsOperator, bpy.types.Operator):
    """Create the convex hull of the selected meshes, with coplanar faces merged into polygons (B.2.10)"""

    bl_idname = "animtools.convex_hull"
    bl_label = "Convex Hull"
    reference = "B.2.10"
    suffix = "hull"
    noun = ("convex hull", "convex hulls")

    method: bpy.props.EnumProperty(name="Method", default='FAST', description="How the hull is found", items=[
        ('FAST', "Fast", "Quickhull, for real meshes"),
        ('GIFT_WRAP', "Gift Wrapping", "The book's method (B.2.10 steps 1-4): slow, kept as the reference"),
    ])

    tolerance: bpy.props.FloatProperty(
        name="Flatness", default=1e-6, min=1e-12, max=1e-2, precision=7,
        description="Faces closer to coplanar than this fraction of the model's size merge into one polygon "
                    "(Blender stores coordinates in float32, so below about 1e-6 flat faces stay split)")
    max_vertices: bpy.props.IntProperty(
        name="Vertex Limit", default=HULL_VERTEX_LIMIT, min=0,
        description="Refuse meshes with more vertices than this (0: no limit). A dense mesh whose every vertex "
                    "is on the hull takes about 50 microseconds per vertex")

    def check_size(self, name, points):
        if self.max_vertices and len(points) > self.max_vertices:
            raise _common.OperatorInputError(
                f"{name!r} has {len(points):,} vertices, more than the convex hull's limit of "
                f"{self.max_vertices:,} (a dense mesh could take minutes); apply a Decimate modifier first, "
                "use a bounding box or slabs, or raise Vertex Limit")

    def compute(self, points, progress):
        if self.method == 'FAST':
            return bounds.convex_hull(points, tolerance=self.tolerance, progress=progress)
        return bounds.gift_wrap_hull(points, tolerance=self.tolerance)

    def build(self, name, result, collection):
        return self.link_mesh(name, result.vertices, result.faces, collection)

    def figures(self, result):
        return {"volume": float(result.volume), "area": float(result.area), "vertices": len(result.vertices),
                "faces": len(result.faces)}


class ANIMTOOLS_OT_bounding_sphere(BoundsOperator, bpy.types.Operator):
    """Create the bounding sphere of the selected meshes: an Empty with sphere display, and optionally a mesh
    (Ritter's method: Fig. B.23)"""

    bl_idname = "animtools.bounding_sphere"
    bl_label = "Bounding Sphere"
    reference = "Fig. B.23"
    suffix = "sphere"
    noun = ("bounding sphere", "bounding spheres")

    method: bpy.props.EnumProperty(name="Method", default='EXACT', description="How the sphere is found", items=[
        ('EXACT', "Exact", "The smallest sphere around every vertex"),
        ('RITTER', "Ritter", "Ritter's fast approximation (Fig. B.23), a few percent larger"),
    ])
    add_mesh: bpy.props.BoolProperty(name="Low-Poly Mesh", default=False,
                                     description="Also create an icosphere mesh that encloses the sphere")

    def compute(self, points, progress):
        return (bounds.minimal_sphere if self.method == 'EXACT' else bounds.ritter_sphere)(points)

    def validate_result(self, name, result):
        radius = float(result.radius)
        center = np.asarray(result.center, dtype=np.float64)
        # The Empty's scale carries the radius and the shell's vertices sit
        # a little over one radius from the center; Blender keeps both in
        # float32, where anything larger becomes infinite.
        reach = radius * (np.linalg.norm(_unit_shell()[0], axis=1).max() if self.add_mesh else 1.0)
        extent = float(np.max(np.abs(center))) + reach if np.all(np.isfinite(center)) else np.inf
        if not (np.isfinite(radius) and np.isfinite(extent) and extent < FLOAT32_LIMIT):
            what = "its enclosing mesh reaches" if self.add_mesh else "it reaches"
            raise _common.OperatorInputError(
                f"The bounding sphere of {name!r} has radius {radius:g} and {what} {extent:g} from the world "
                f"origin, beyond Blender's single-precision limit of {FLOAT32_LIMIT:g}; scale the mesh down")

    def build(self, name, result, collection):
        empty = bpy.data.objects.new(name, None)
        empty.empty_display_type = 'SPHERE'
        # Blender caps empty_display_size (at 1000); the scale is not capped,
        # so a unit sphere scaled by the radius is drawn exactly at any size.
        empty.empty_display_size = 1.0
        empty.location = tuple(float(c) for c in result.center)
        empty.scale = (float(result.radius),) * 3
        collection.objects.link(empty)
        if self.add_mesh:
            vertices, faces = _unit_shell()
            mesh_name = _names.truncated(name, compat.ID_NAME_BYTES - len("_mesh")) + "_mesh"
            mesh = _mesh.new_mesh(mesh_name, vertices, faces)
            shell_object = bpy.data.objects.new(mesh_name, mesh)
            shell_object.display_type = 'WIRE'
            # A child of the Empty: its scale makes the unit shell enclose the sphere.
            shell_object.parent = empty
            collection.objects.link(shell_object)
        return empty

    def figures(self, result):
        return {"radius": float(result.radius), "center": [float(c) for c in result.center],
                "volume": float(4.0 / 3.0 * np.pi * result.radius ** 3)}


class ANIMTOOLS_OT_bounding_box(BoundsOperator, bpy.types.Operator):
    """Create the axis-aligned or the smallest oriented bounding box of the selected meshes (B.2.10)"""

    bl_idname = "animtools.bounding_box"
    bl_label = "Bounding Box"
    reference = "B.2.10"
    suffix = "box"
    noun = ("bounding box", "bounding boxes")

    kind: bpy.props.EnumProperty(name="Kind", default='OBB', description="Which box", items=[
        ('AABB', "Axis Aligned", "Aligned with the world axes"),
        ('OBB', "Oriented", "The smallest box found over all orientations (never larger than the AABB)"),
    ])

    def compute(self, points, progress):
        return bounds.aabb(points) if self.kind == 'AABB' else bounds.oriented_box(points, progress=progress)

    def build(self, name, result, collection):
        box_hull = bounds.convex_hull(result.corners())
        return self.link_mesh(name, box_hull.vertices, box_hull.faces, collection)

    def figures(self, result):
        return {"volume": float(result.volume), "center": [float(c) for c in result.center],
                "half_extents": [float(h) for h in result.half_extents]}


class ANIMTOOLS_OT_bounding_slabs(BoundsOperator, bpy.types.Operator):
    """Create the k-DOP (bounding slabs: pairs of parallel planes, Eq. B.32) of the selected meshes"""

    bl_idname = "animtools.bounding_slabs"
    bl_label = "Bounding Slabs"
    reference = "Eq. B.32"
    noun = ("k-DOP", "k-DOPs")

    directions: bpy.props.EnumProperty(name="Planes", items=KDOP_ITEMS, default='26',
                                       description="How many planes bound the mesh")

    @property
    def suffix(self):
        return f"kdop{self.directions}"

    def compute(self, points, progress):
        return bounds.kdop(points, int(self.directions))

    def build(self, name, result, collection):
        vertices, faces = bounds.slab_polytope(result)
        return self.link_mesh(name, vertices, faces, collection)

    def figures(self, result):
        return {"planes": 2 * len(result.normals), "minimum": [float(v) for v in result.minimum],
                "maximum": [float(v) for v in result.maximum]}


classes = (ANIMTOOLS_OT_convex_hull, ANIMTOOLS_OT_bounding_sphere, ANIMTOOLS_OT_bounding_box,
           ANIMTOOLS_OT_bounding_slabs)
register, unregister = bpy.utils.register_classes_factory(classes)
