# SPDX-License-Identifier: GPL-3.0-or-later
"""Camera calibration (B.11): a Blender camera from objects at known places and their pixels.

The correspondences come from the scene's list (``Scene.animtools_calibration_points``,
one row per object with its pixel) or from a CSV file of
``object_name,pixel_x,pixel_y`` rows.  Pixels have their origin at the
image's top-left corner, x to the right and y down, and refer to the scene's
render resolution at 100 %.
"""

import csv
import math
import os

import bpy
import numpy as np
from mathutils import Matrix

from ..animtools import calibration
from . import _common, compat

DEFAULT_CAMERA = "Calibrated Camera"


class ANIMTOOLS_PG_calibration_point(bpy.types.PropertyGroup):
    target: bpy.props.PointerProperty(name="Object", type=bpy.types.Object,
                                      description="Object (usually an empty) at a known world position")
    pixel_x: bpy.props.FloatProperty(name="X", precision=2, description="Pixel column, from the left edge")
    pixel_y: bpy.props.FloatProperty(name="Y", precision=2, description="Pixel row, from the top edge")


def _read_csv(path):
    """``[(object_name, pixel_x, pixel_y), ...]`` from a CSV file; a header row is optional."""
    filepath = bpy.path.abspath(path)
    if not os.path.isfile(filepath):
        raise _common.OperatorInputError(f"CSV file {filepath!r} does not exist")
    rows = []
    try:
        with open(filepath, newline="", encoding="utf-8-sig") as handle:
            for line, fields in enumerate(csv.reader(handle), start=1):
                fields = [field.strip() for field in fields]
                if not any(fields) or fields[0].startswith("#"):
                    continue
                if len(fields) != 3:
                    raise _common.OperatorInputError(
                        f"{os.path.basename(filepath)} line {line}: expected object_name,pixel_x,pixel_y, "
                        f"got {len(fields)} field(s)")
                try:
                    pixel = (float(fields[1]), float(fields[2]))
                except ValueError:
                    if not rows and line == 1:
                        continue  # the header
                    raise _common.OperatorInputError(
                        f"{os.path.basename(filepath)} line {line}: pixel coordinates {fields[1]!r}, {fields[2]!r} "
                        "are not numbers") from None
                if not all(math.isfinite(v) for v in pixel):
                    raise _common.OperatorInputError(f"{os.path.basename(filepath)} line {line}: non-finite pixel")
                if not fields[0]:
                    raise _common.OperatorInputError(f"{os.path.basename(filepath)} line {line}: no object name")
                rows.append((fields[0], *pixel))
    except (OSError, UnicodeDecodeError, csv.Error) as error:
        raise _common.OperatorInputError(f"Cannot read {filepath!r}: {error}") from None
    if not rows:
        raise _common.OperatorInputError(f"{os.path.basename(filepath)} holds no object_name,pixel_x,pixel_y rows")
    return rows


def _list_rows(scene):
    rows = []
    for index, row in enumerate(scene.animtools_calibration_points):
        if row.target is None:
            raise _common.OperatorInputError(f"Calibration row {index + 1} has no object")
        rows.append((row.target, row.pixel_x, row.pixel_y))
    return rows


def correspondences(scene, csv_path):
    """Objects (in order), their world positions (n, 3) and pixels (n, 2)."""
    if csv_path.strip():
        named = _read_csv(csv_path)
        missing = [name for name, _, _ in named if name not in bpy.data.objects]
        if missing:
            raise _common.OperatorInputError(
                f"No object named {', '.join(repr(name) for name in dict.fromkeys(missing))}")
        rows = [(bpy.data.objects[name], x, y) for name, x, y in named]
    else:
        rows = _list_rows(scene)
    if not rows:
        raise _common.OperatorInputError("Add calibration points to the list or give a CSV file")
    names = [ob.name for ob, _, _ in rows]
    repeated = sorted({name for name in names if names.count(name) > 1})
    if repeated:
        raise _common.OperatorInputError(f"Each object may appear once; repeated: {', '.join(repeated)}")
    points = np.array([_common.world_matrix(ob)[:3, 3] for ob, _, _ in rows], dtype=np.float64)
    pixels = np.array([(x, y) for _, x, y in rows], dtype=np.float64)
    return [ob for ob, _, _ in rows], points, pixels


def _camera_object(name):
    """The camera object to update (None: create one called ``name`` or the default)."""
    if not name.strip():
        return None
    ob = bpy.data.objects.get(name)
    if ob is None:
        return None
    if ob.type != 'CAMERA':
        raise _common.OperatorInputError(f"{name!r} is a {ob.type.lower()}, not a camera")
    _common.check_editable(ob)
    _common.check_editable(ob.data)
    return ob


class ANIMTOOLS_OT_calibrate_camera(bpy.types.Operator):
    """Create or update a camera whose render puts each listed object on its pixel, and report the pixel error"""

    bl_idname = "animtools.calibrate_camera"
    bl_label = "Calibrate Camera"
    bl_options = {'REGISTER', 'UNDO'}

    camera: bpy.props.StringProperty(
        name="Camera", description=f"Camera object to update or create (empty: a new \"{DEFAULT_CAMERA}\")")
    csv_path: compat.file_path_property(
        name="CSV File",
        description="Rows object_name,pixel_x,pixel_y (header optional); empty: the scene's calibration list")
    sensor_width: bpy.props.FloatProperty(name="Sensor Width", default=36.0, min=0.1, soft_max=100.0,
                                          unit='CAMERA', description="Sensor width in millimetres")
    refine: bpy.props.BoolProperty(name="Refine", default=True,
                                   description="Minimise the pixel error after the linear solution")
    set_active: bpy.props.BoolProperty(name="Make Scene Camera", default=True,
                                       description="Render through the calibrated camera")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        scene = context.scene
        _common.check_editable(scene)
        camera = _camera_object(self.camera)
        objects, points, pixels = correspondences(scene, self.csv_path)
        width, height = scene.render.resolution_x, scene.render.resolution_y
        result = calibration.calibrate(points, pixels, width, height, refine=self.refine)
        settings = calibration.blender_camera_parameters(result, width, height, sensor_width=self.sensor_width)

        if camera is None:
            name = self.camera.strip() or DEFAULT_CAMERA
            camera = bpy.data.objects.new(name, bpy.data.cameras.new(name))
            scene.collection.objects.link(camera)
        data = camera.data
        data.type = 'PERSP'
        for key in ("sensor_fit", "sensor_width", "sensor_height", "lens", "shift_x", "shift_y"):
            setattr(data, key, settings[key])
        render = scene.render
        for key in ("resolution_x", "resolution_y", "pixel_aspect_x", "pixel_aspect_y"):
            setattr(render, key, settings[key])
        camera.matrix_world = Matrix(settings["matrix_world"])
        camera["animtools_reprojection_rms"] = float(result.rms)
        camera["animtools_reprojection_max"] = float(np.max(result.errors))
        if self.set_active:
            scene.camera = camera
        self.report({'INFO'}, f"{camera.name} from {len(objects)} points: reprojection error RMS "
                              f"{result.rms:.4g} px, max {np.max(result.errors):.4g} px")
        return {'FINISHED'}


class ANIMTOOLS_OT_calibration_point_add(bpy.types.Operator):
    """Add the selected objects (or an empty row) to the calibration list"""

    bl_idname = "animtools.calibration_point_add"
    bl_label = "Add Calibration Point"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        points = context.scene.animtools_calibration_points
        listed = {row.target for row in points if row.target is not None}
        new = [ob for ob in context.selected_objects if ob not in listed and ob.type != 'CAMERA']
        for ob in new or [None]:
            row = points.add()
            row.target = ob
        context.scene.animtools_calibration_index = len(points) - 1
        return {'FINISHED'}


class ANIMTOOLS_OT_calibration_point_remove(bpy.types.Operator):
    """Remove the active row of the calibration list"""

    bl_idname = "animtools.calibration_point_remove"
    bl_label = "Remove Calibration Point"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        scene = context.scene
        return 0 <= scene.animtools_calibration_index < len(scene.animtools_calibration_points)

    def execute(self, context):
        scene = context.scene
        scene.animtools_calibration_points.remove(scene.animtools_calibration_index)
        scene.animtools_calibration_index = max(0, min(scene.animtools_calibration_index,
                                                       len(scene.animtools_calibration_points) - 1))
        return {'FINISHED'}


classes = (ANIMTOOLS_PG_calibration_point, ANIMTOOLS_OT_calibrate_camera, ANIMTOOLS_OT_calibration_point_add,
           ANIMTOOLS_OT_calibration_point_remove)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.Scene.animtools_calibration_points = bpy.props.CollectionProperty(
        type=ANIMTOOLS_PG_calibration_point, name="Calibration Points")
    bpy.types.Scene.animtools_calibration_index = bpy.props.IntProperty(name="Active Calibration Point", min=0)
    bpy.types.Scene.animtools_calibration_csv = compat.file_path_property(
        name="CSV File", description="Rows object_name,pixel_x,pixel_y (empty: the list)")
    bpy.types.Scene.animtools_calibration_camera = bpy.props.StringProperty(
        name="Camera", description=f"Camera to update (empty: a new \"{DEFAULT_CAMERA}\")")


def unregister():
    for name in ("animtools_calibration_camera", "animtools_calibration_csv", "animtools_calibration_index",
                 "animtools_calibration_points"):
        delattr(bpy.types.Scene, name)
    _unregister_classes()
