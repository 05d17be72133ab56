# SPDX-License-Identifier: GPL-3.0-or-later
"""Volume, mass, centre of mass and inertia tensor of closed meshes (B.7, Eqs. B.141-B.142).

Each mesh is triangulated through ``loop_triangles``, read in bulk, put in
world space (object scale included) and handed to the core.  The results
are written as custom properties on the object itself, only after every
selected mesh has been measured.
"""

import bpy
import numpy as np

from ...animtools import dynamics, maths
from ...animtools.errors import AnimToolsError
from .. import _common

#: Custom properties written on each measured object.
KEYS = ("animtools_volume", "animtools_mass", "animtools_density", "animtools_center_of_mass",
        "animtools_inertia", "animtools_principal_moments")


def _mesh_arrays(mesh):
    coordinates = np.empty(len(mesh.vertices) * 3, dtype=np.float64)
    mesh.vertices.foreach_get("co", coordinates)
    mesh.calc_loop_triangles()
    triangles = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int64)
    mesh.loop_triangles.foreach_get("vertices", triangles)
    return coordinates.reshape(-1, 3), triangles.reshape(-1, 3)


def world_triangles(context, ob, use_modifiers):
    """World-space vertices (V, 3) and triangles (T, 3) of a mesh object, wound outward."""
    if use_modifiers:
        evaluated = ob.evaluated_get(context.evaluated_depsgraph_get())
        mesh = evaluated.to_mesh()
        try:
            local, triangles = _mesh_arrays(mesh)
        finally:
            evaluated.to_mesh_clear()
    else:
        local, triangles = _mesh_arrays(ob.data)
    matrix = _common.world_matrix(ob)
    if maths.determinant(matrix[:3, :3]) < 0:
        # A mirroring transform turns the outward winding inward.
        triangles = triangles[:, ::-1]
    return _common.transform_points(ob, local), triangles


def measured(ob):
    """The stored mass properties of ``ob`` as a dict, or None if it has not been measured."""
    if "animtools_volume" not in ob:
        return None
    return {key.removeprefix("animtools_"): ob[key] for key in KEYS if key in ob}


class ANIMTOOLS_OT_mass_properties(bpy.types.Operator):
    """Store the volume, mass, centre of mass and inertia tensor (world axes) of the selected closed meshes"""

    bl_idname = "animtools.mass_properties"
    bl_label = "Mass Properties"
    bl_options = {'REGISTER', 'UNDO'}

    objects: bpy.props.StringProperty(name="Objects", description="Comma-separated mesh names (empty: selection)")
    density: bpy.props.FloatProperty(name="Density", default=1000.0, soft_min=1e-9, soft_max=25000.0,
                                     description="Mass per unit volume (kg/m^3 when a unit is a metre; water 1000)")
    use_modifiers: bpy.props.BoolProperty(name="Modifiers", default=True,
                                          description="Measure the mesh with its modifiers applied")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        objects = _common.objects_named_or_selected(self.objects, context)
        meshes = [ob for ob in objects if ob.type == 'MESH']
        if not meshes:
            raise _common.OperatorInputError("Select (or name) at least one mesh object")
        skipped = [ob.name for ob in objects if ob.type != 'MESH']
        results = []
        for ob in meshes:
            _common.check_editable(ob)
            vertices, triangles = world_triangles(context, ob, self.use_modifiers)
            try:
                results.append((ob, dynamics.mesh_mass_properties(vertices, triangles, _common.as_given(self.density))))
            except AnimToolsError as error:
                raise _common.OperatorInputError(f"{ob.name!r}: {error}") from None

        for ob, result in results:
            ob["animtools_volume"] = float(result.volume)
            ob["animtools_mass"] = float(result.mass)
            ob["animtools_density"] = float(self.density)
            ob["animtools_center_of_mass"] = [float(v) for v in result.center_of_mass]
            ob["animtools_inertia"] = [float(v) for v in np.asarray(result.inertia).reshape(-1)]
            ob["animtools_principal_moments"] = [float(v) for v in result.principal_moments]
        if len(results) == 1:
            result = results[0][1]
            message = f"{results[0][0].name}: volume {result.volume:.6g}, mass {result.mass:.6g}"
        else:
            message = f"Measured {len(results)} meshes, total mass {sum(r.mass for _, r in results):.6g}"
        if skipped:
            message += f"; skipped non-meshes: {', '.join(skipped)}"
        self.report({'INFO'}, message)
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_mass_properties,)
register, unregister = bpy.utils.register_classes_factory(classes)
