# SPDX-License-Identifier: GPL-3.0-or-later
"""Closest points between two objects' axes (Eq. B.30) as a measuring segment."""

import bpy

from ...animtools import maths
from .. import _common, _results

_AXES = [('X', "X", "The object's local X axis"), ('Y', "Y", "The object's local Y axis"),
         ('Z', "Z", "The object's local Z axis")]


class ANIMTOOLS_OT_closest_points(bpy.types.Operator):
    """Create a segment between the closest points of two objects' axis lines, and report their distance
    (Eq. B.30)"""

    bl_idname = "animtools.closest_points"
    bl_label = "Closest Points"
    bl_options = {'REGISTER', 'UNDO'}
    reference = "Eq. B.30"

    object: bpy.props.StringProperty(name="Object", description="First object (empty: the active object)")
    target: bpy.props.StringProperty(name="Target", description="Second object (empty: the other selected one)")
    axis: bpy.props.EnumProperty(name="Axis", items=_AXES, default='Z',
                                 description="Local axis through each object's origin that defines its line")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        first, second = _common.resolve_objects(context, (self.object, self.target), fallback='ACTIVE_FIRST',
                                                count=2, what="Closest points")
        column = "XYZ".index(self.axis)
        m1, m2 = _common.world_matrix(first), _common.world_matrix(second)
        result = maths.closest_points_between_lines(m1[:3, 3], m1[:3, column], m2[:3, 3], m2[:3, column])

        collection = _common.output_collection(context)
        name = f"Closest {first.name} {second.name}"
        mesh = bpy.data.meshes.new(name)
        mesh.from_pydata([tuple(result.point_on_first), tuple(result.point_on_second)], [(0, 1)], [])
        segment = bpy.data.objects.new(name, mesh)
        _results.store(segment, _results.CLOSEST_POINTS, {
            "distance": float(result.distance), "parameter_first": float(result.s),
            "parameter_second": float(result.t), "parallel": bool(result.parallel)})
        collection.objects.link(segment)

        note = " (axes are parallel: one of many closest pairs)" if result.parallel else ""
        self.report({'INFO'}, f"Distance {float(result.distance):.6g}{note}")
        return {'FINISHED'}


classes = (ANIMTOOLS_OT_closest_points,)
register, unregister = bpy.utils.register_classes_factory(classes)
