# SPDX-License-Identifier: GPL-3.0-or-later
"""Meshes in bulk: the one place operators read vertices, normals and triangles, and build meshes.

A reader takes the object and ``evaluated``: True reads the mesh as the
viewport shows it (modifiers, shape keys, drivers), False the object's own
mesh data.  An evaluated mesh is a temporary copy Blender lends out; it is
handed back before the reader returns, so no caller holds it.
"""

import contextlib

import bpy
import numpy as np

from ..animtools import maths
from . import _common


@contextlib.contextmanager
def mesh_of(context, ob, evaluated):
    """The mesh of ``ob`` to read inside the ``with`` block: its evaluated copy or its own data."""
    if not evaluated:
        yield ob.data
        return
    owner = ob.evaluated_get(context.evaluated_depsgraph_get())
    mesh = owner.to_mesh()
    try:
        yield mesh
    finally:
        owner.to_mesh_clear()


def positions(mesh):
    """Object-space vertex positions (n, 3), float64."""
    flat = np.empty(len(mesh.vertices) * 3, dtype=np.float64)
    mesh.vertices.foreach_get("co", flat)
    return flat.reshape(-1, 3)


def vertex_normals(mesh):
    """Vertex normals (n, 3); a vertex in no face gets a zero normal.

    Blender gives such a (loose or wire) vertex its direction from the
    object's origin as its normal, which is no surface direction: with a
    zero normal the core leaves it in place under 'NORMAL' displacement.
    """
    count = len(mesh.vertices)
    normals = np.empty(count * 3, dtype=np.float64)
    mesh.vertices.foreach_get("normal", normals)
    corners = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", corners)
    on_face = np.zeros(count, dtype=bool)
    on_face[corners] = True
    normals = normals.reshape(-1, 3)
    normals[~on_face] = 0.0
    return normals


def triangles(mesh):
    """Vertex indices (t, 3) of the mesh's triangulated faces, in Blender's winding."""
    mesh.calc_loop_triangles()
    flat = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int64)
    mesh.loop_triangles.foreach_get("vertices", flat)
    return flat.reshape(-1, 3)


def vertex_weights(ob, group_name):
    """Per-vertex weights (n,) of the vertex group ``group_name`` (0 outside it); None for no group."""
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


def world_positions(context, ob, evaluated):
    """World-space vertex positions (n, 3) of a mesh object."""
    with mesh_of(context, ob, evaluated) as mesh:
        local = positions(mesh)
    return _common.transform_points(ob, local)


def world_triangles(context, ob, evaluated):
    """World-space vertices (n, 3) and triangles (t, 3) of a mesh object, wound outward."""
    with mesh_of(context, ob, evaluated) as mesh:
        local, faces = positions(mesh), triangles(mesh)
    if maths.determinant(_common.world_matrix(ob)[:3, :3]) < 0:
        # A mirroring transform turns the outward winding inward.
        faces = faces[:, ::-1]
    return _common.transform_points(ob, local), faces


def new_mesh(name, vertices, faces):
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
