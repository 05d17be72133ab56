# SPDX-License-Identifier: GPL-3.0-or-later
"""Volume, mass, center of mass and inertia tensor of closed meshes (B.7, Eqs. B.141-B.142).

Each mesh is triangulated through ``loop_triangles``, read in bulk, put in
world space (object scale included) and handed to the core.  The results
are written as custom properties on the object itself, only after every
selected mesh has been measured.
"""

import bpy
import numpy as np

from ...animtools import dynamics
from ...animtools.errors import AnimToolsError
from .. import _common, _mesh, _results


def measured(ob):
    """The stored mass properties of ``ob`` as a dict, or None if it has not been measured."""
    if _results.read(ob, "density") is None:  # bounding volumes store a volume too, never a density
        return None
    return _results.stored(ob, _results.MASS_PROPERTIES)


#: kg m^2 in lb ft^2, for inertia in the imperial unit system (Blender has no unit for it).
_LB_FT2_PER_KG_M2 = 1.0 / 0.45359237 / 0.3048 ** 2


def in_scene_units(scene, category, value, digits=5):
    """``value`` (in scene units: Blender units, radians, kg) as Blender shows it in ``scene``'s unit system,
    e.g. "8 m³", "250 g", "25 cm"; a plain number when the scene has no unit system."""
    units = scene.unit_settings
    scale = units.scale_length if units.system != 'NONE' else 1.0
    power = {"LENGTH": 1, "AREA": 2, "VOLUME": 3}.get(category, 0)
    text = bpy.utils.units.to_string(units.system, category, float(value) * scale ** power, precision=digits)
    return text.strip()


def inertia_unit(scene):
    """(unit label, factor from kg and Blender units squared) of moments of inertia in ``scene``'s unit system."""
    units = scene.unit_settings
    if units.system == 'NONE':
        return "", 1.0
    if units.system == 'IMPERIAL':
        return "lb ft\u00b2", units.scale_length ** 2 * _LB_FT2_PER_KG_M2
    return "kg m\u00b2", units.scale_length ** 2


class ANIMTOOLS_OT_mass_properties(bpy.types.Operator):
    """Store the volume, mass, center of mass and inertia tensor (world axes) of the selected closed meshes
    (Eq. B.142)"""

    bl_idname = "animtools.mass_properties"
    bl_label = "Mass Properties"
    bl_options = {'REGISTER', 'UNDO'}
    reference = "Eq. B.142"

    objects: bpy.props.StringProperty(
        name="Objects", description="Comma-separated mesh names (empty: the selected meshes); "
                                    "quote a name holding a comma: \"Rock, big\"")
    density: bpy.props.FloatProperty(name="Density", default=1000.0, soft_min=1e-9, soft_max=25000.0, precision=1,
                                     description="Mass per cubic unit in kg (kg/m\u00b3 at Unit Scale 1; water 1000)")
    use_modifiers: bpy.props.BoolProperty(name="Modifiers", default=True,
                                          description="Measure the mesh with its modifiers applied")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        objects = _common.resolve_objects(context, self.objects)
        meshes = [ob for ob in objects if ob.type == 'MESH']
        if not meshes:
            raise _common.OperatorInputError("Select (or name) at least one mesh object")
        skipped = [ob.name for ob in objects if ob.type != 'MESH']
        results = []
        for ob in meshes:
            _common.check_editable(ob)
            vertices, triangles = _mesh.world_triangles(context, ob, self.use_modifiers)
            try:
                results.append((ob, dynamics.mesh_mass_properties(vertices, triangles, _common.as_given(self.density))))
            except AnimToolsError as error:
                raise _common.OperatorInputError(f"{ob.name!r}: {error}") from None

        for ob, result in results:
            _results.store(ob, _results.MASS_PROPERTIES, {
                "volume": float(result.volume), "mass": float(result.mass), "density": float(self.density),
                "center_of_mass": [float(v) for v in result.center_of_mass],
                "inertia": [float(v) for v in np.asarray(result.inertia).reshape(-1)],
                "principal_moments": [float(v) for v in result.principal_moments]})
        scene = context.scene
        if len(results) == 1:
            result = results[0][1]
            message = (f"{results[0][0].name}: volume {in_scene_units(scene, 'VOLUME', result.volume)}, "
                       f"mass {in_scene_units(scene, 'MASS', result.mass)}")
        else:
            total = sum(r.mass for _, r in results)
            message = (f"Measured {_common.count_noun(len(results), 'mesh', 'meshes')}, "
                       f"total mass {in_scene_units(scene, 'MASS', total)}")
        if skipped:
            message += f"; skipped non-meshes: {', '.join(skipped)}"
        self.report({'INFO'}, message)
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_mass_properties,)
register, unregister = bpy.utils.register_classes_factory(classes)
