# SPDX-License-Identifier: GPL-3.0-or-later
"""Camera calibration (B.11): a Blender camera from objects at known places and their pixels.

The correspondences come from the scene's list (``Scene.animtools_calibration_points``,
one row per object with its pixel) or from a CSV file of
``object_name,pixel_x,pixel_y`` rows.  Pixels have their origin at the
image's top-left corner, x to the right and y down, and refer to the scene's
render resolution at 100 %.
"""

import collections
import csv
import io
import os

import bpy
import numpy as np
from bpy.app.handlers import persistent
from mathutils import Matrix

from ...animtools import camera
from .. import _common, _names, _results, compat

DEFAULT_CAMERA = "Calibrated Camera"
#: The scene's camera setting: an object picker; files saved before it was one hold the camera's name as text.
CAMERA_SETTING = "animtools_calibration_camera"


def _not_a_camera(point, ob):
    """A calibration point may be any object but a camera (the camera is what is found)."""
    return ob.type != 'CAMERA'


class ANIMTOOLS_PG_calibration_point(bpy.types.PropertyGroup):
    target: compat.object_pointer(_not_a_camera, name="Object",
                                  description="Object (usually an empty) at a known world position")
    pixel_x: bpy.props.FloatProperty(name="X", precision=2, subtype='PIXEL',
                                     description="Pixel column, from the left edge")
    pixel_y: bpy.props.FloatProperty(name="Y", precision=2, subtype='PIXEL',
                                     description="Pixel row, from the top edge")


MAX_CSV_BYTES = 32 * 2 ** 20
"""Largest calibration CSV read: room for ``camera.MAX_POINTS`` rows of
long object names, refused before a byte of a runaway file is parsed."""


def _shown(name, limit=40):
    """``name`` quoted for a message, shortened when a hostile file makes it huge."""
    return repr(name if len(name) <= limit else name[:limit] + "...")


def _too_many(count):
    return _common.OperatorInputError(
        f"{count} calibration points; calibration takes at most {camera.MAX_POINTS} "
        "(a few hundred well-spread points determine a camera)")


def _read_csv(path):
    """Object names, pixels (n, 2) and the line of each row, from a CSV file; a header row is optional.

    The file is decoded whole as UTF-8 (a BOM allowed) and split by the C
    csv parser; the numbers are converted in one vectorised call, and only a
    file that fails is walked row by row to name its first bad line.  Every
    failure (size, encoding, NUL bytes, oversize fields, field counts,
    non-numbers, non-finite numbers, too many rows) is one
    OperatorInputError naming the file and line.
    """
    filepath = bpy.path.abspath(path)
    label = os.path.basename(filepath)
    if not os.path.isfile(filepath):
        raise _common.OperatorInputError(f"CSV file {filepath!r} does not exist")
    try:
        size = os.path.getsize(filepath)
        if size > MAX_CSV_BYTES:
            raise _common.OperatorInputError(
                f"{label} is {size / 2 ** 20:.1f} MiB; a calibration CSV may hold at most "
                f"{camera.MAX_POINTS} rows in {MAX_CSV_BYTES // 2 ** 20} MiB")
        with open(filepath, "rb") as handle:
            data = handle.read()
    except OSError as error:
        raise _common.OperatorInputError(f"Cannot read {filepath!r}: {error.strerror or error}") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise _common.OperatorInputError(
            f"{label} is not UTF-8 text (byte {error.start}); save it as UTF-8") from None
    if "\0" in text:
        raise _common.OperatorInputError(f"{label} contains NUL bytes; it is not a text CSV")
    names, columns, lines = [], [], []
    first = True
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        for fields in reader:
            fields = [field.strip() for field in fields]
            if not any(fields) or fields[0].startswith("#"):
                continue
            if len(fields) != 3:
                raise _common.OperatorInputError(
                    f"{label} line {reader.line_num}: expected object_name,pixel_x,pixel_y, "
                    f"got {len(fields)} field(s)")
            if first:
                first = False
                if not _numbers(fields[1:]):
                    continue  # the header
            if not fields[0]:
                raise _common.OperatorInputError(f"{label} line {reader.line_num}: no object name")
            names.append(fields[0])
            columns.append(fields[1:])
            lines.append(reader.line_num)
            if len(names) > camera.MAX_POINTS:
                raise _too_many(f"{label} holds more than {camera.MAX_POINTS}")
    except csv.Error as error:
        raise _common.OperatorInputError(f"{label} line {reader.line_num}: {error}") from None
    if not names:
        raise _common.OperatorInputError(f"{label} holds no object_name,pixel_x,pixel_y rows")
    try:
        pixels = np.array(columns, dtype=np.float64)
    except ValueError:
        bad = next(i for i, pair in enumerate(columns) if not _numbers(pair))
        raise _common.OperatorInputError(
            f"{label} line {lines[bad]}: pixel coordinates {_shown(columns[bad][0])}, "
            f"{_shown(columns[bad][1])} are not numbers") from None
    finite = np.all(np.isfinite(pixels), axis=1)
    if not np.all(finite):
        bad = int(np.argmin(finite))
        raise _common.OperatorInputError(
            f"{label} line {lines[bad]}: pixel coordinates {columns[bad][0]}, {columns[bad][1]} are not finite")
    return names, pixels, lines


def _numbers(texts):
    try:
        for text in texts:
            float(text)
    except ValueError:
        return False
    return True


def _list_rows(scene):
    points = scene.animtools_calibration_points
    if len(points) > camera.MAX_POINTS:
        raise _too_many(f"The list holds {len(points)}")
    rows = []
    for index, row in enumerate(points):
        if row.target is None:
            raise _common.OperatorInputError(f"Calibration row {index + 1} has no object")
        rows.append(row.target)
    x = np.empty(len(points), dtype=np.float64)
    y = np.empty(len(points), dtype=np.float64)
    points.foreach_get("pixel_x", x)
    points.foreach_get("pixel_y", y)
    return rows, np.stack((x, y), axis=1)


def correspondences(scene, csv_path):
    """Objects (in order), their world positions (n, 3) and pixels (n, 2)."""
    if csv_path.strip():
        names, pixels, _ = _read_csv(csv_path)
        # One pass over bpy.data builds the lookup: a name lookup per row
        # would scan the objects again for each of up to MAX_POINTS rows.
        by_name = {ob.name: ob for ob in bpy.data.objects}
        missing = list(dict.fromkeys(name for name in names if name not in by_name))
        if missing:
            shown = ", ".join(_shown(name) for name in missing[:5])
            more = f" and {len(missing) - 5} more" if len(missing) > 5 else ""
            raise _common.OperatorInputError(f"No object named {shown}{more}")
        objects = [by_name[name] for name in names]
    else:
        objects, pixels = _list_rows(scene)
    if not objects:
        raise _common.OperatorInputError("Add calibration points to the list or give a CSV file")
    counts = collections.Counter(ob.name for ob in objects)
    repeated = sorted(name for name, count in counts.items() if count > 1)
    if repeated:
        shown = ", ".join(repeated[:5]) + (f" and {len(repeated) - 5} more" if len(repeated) > 5 else "")
        raise _common.OperatorInputError(f"Each object may appear once; repeated: {shown}")
    points = np.array([ob.matrix_world.translation for ob in objects], dtype=np.float64)
    return objects, points, pixels


def _camera_object(name):
    """The camera object to update (None: create one called ``name`` or the default)."""
    if not name.strip():
        return None
    # A longer name would be cut, and the next run would not find the camera it made.
    _names.check(name.strip(), "the camera", compat.ID_NAME_BYTES)
    ob = bpy.data.objects.get(name)
    if ob is None:
        return None
    if ob.type != 'CAMERA':
        raise _common.OperatorInputError(f"{name!r} is a {ob.type.lower()}, not a camera")
    _common.check_editable(ob)
    _common.check_editable(ob.data)
    return ob


CAMERA_SENSOR_MIN = bpy.types.Camera.bl_rna.properties["sensor_width"].hard_min


class ANIMTOOLS_OT_calibrate_camera(bpy.types.Operator):
    """Create or update a camera whose render puts each listed object on its pixel, and report the pixel error
    (B.11)"""

    bl_idname = "animtools.calibrate_camera"
    bl_label = "Calibrate Camera"
    bl_options = {'REGISTER', 'UNDO'}
    reference = "B.11"

    camera: bpy.props.StringProperty(
        name="Camera", description=f"Camera object to update or create (empty: a new \"{DEFAULT_CAMERA}\")")
    filepath: compat.file_path_property(
        name="CSV File",
        description="Rows object_name,pixel_x,pixel_y (header optional); empty: the scene's calibration list")
    sensor_width: bpy.props.FloatProperty(name="Sensor Width", default=36.0, soft_min=1.0, soft_max=100.0,
                                          unit='CAMERA', description="Sensor width in millimeters")
    refine: bpy.props.BoolProperty(name="Refine", default=True,
                                   description="Minimise the pixel error after the linear solution")
    set_active: bpy.props.BoolProperty(name="Make Scene Camera", default=True,
                                       description="Render through the calibrated camera")
    use_ransac: bpy.props.BoolProperty(
        name="Reject Outliers (RANSAC)", default=False,
        description="Find the camera from random sets of 6 points and fit it to the points that agree "
                    "within the threshold, ignoring mismatched or mistyped pixels")
    ransac_threshold: bpy.props.FloatProperty(
        name="Outlier Threshold", default=3.0, soft_min=0.01, soft_max=50.0, precision=2, subtype='PIXEL',
        description="Reprojection error in pixels beyond which a point counts as an outlier (RANSAC)")
    ransac_seed: bpy.props.IntProperty(
        name="Seed", default=0, min=0,
        description="Seed of RANSAC's random draws: the same seed gives the same camera")

    poll = classmethod(_common.poll_object_mode)

    @_common.reports_errors
    def execute(self, context):
        scene = context.scene
        _common.check_editable(scene)
        camera_ob = _camera_object(self.camera)
        # Blender's cameras hold sensor widths from 1 mm and would clamp a smaller one silently.
        sensor_width = _common.as_given(self.sensor_width)
        if not sensor_width >= CAMERA_SENSOR_MIN:
            raise _common.OperatorInputError(f"Sensor width must be at least {CAMERA_SENSOR_MIN:g} mm"
                                             f" (Blender's cameras hold no less), got {self.sensor_width:g}")
        objects, points, pixels = correspondences(scene, self.filepath)
        width, height = scene.render.resolution_x, scene.render.resolution_y
        threshold = _common.as_given(self.ransac_threshold) if self.use_ransac else None
        result = camera.calibrate(points, pixels, width, height, refine=self.refine,
                                  ransac_threshold=threshold, seed=self.ransac_seed)
        settings = camera.blender_camera_parameters(result, width, height, sensor_width=sensor_width)

        if camera_ob is None:
            name = self.camera.strip() or DEFAULT_CAMERA
            camera_ob = bpy.data.objects.new(name, bpy.data.cameras.new(name))
            _common.output_collection(context).objects.link(camera_ob)
        data = camera_ob.data
        data.type = 'PERSP'
        for key in ("sensor_fit", "sensor_width", "sensor_height", "lens", "shift_x", "shift_y"):
            setattr(data, key, settings[key])
        render = scene.render
        for key in ("resolution_x", "resolution_y", "pixel_aspect_x", "pixel_aspect_y"):
            setattr(render, key, settings[key])
        camera_ob.matrix_world = Matrix(settings["matrix_world"])
        largest = float(np.max(result.errors[result.inliers]))
        std = result.std
        _results.store(camera_ob, _results.CALIBRATION, {
            "reprojection_rms": float(result.rms), "reprojection_max": largest,
            "focal_std": float(max(std["fx"], std["fy"])), "inliers": result.inlier_count, "points": len(objects),
            "calibration_warning": "; ".join(result.warnings)})
        if self.set_active:
            scene.camera = camera_ob
        outliers = len(objects) - result.inlier_count
        used = (f"{result.inlier_count} of {_common.count_noun(len(objects), 'point')} "
                f"({_common.count_noun(outliers, 'outlier')})" if self.use_ransac
                else _common.count_noun(len(objects), 'point'))
        self.report({'INFO'}, f"{camera_ob.name} from {used}: reprojection error RMS {result.rms:.4g} px, "
                              f"max {largest:.4g} px; focal length {result.fx:.5g} \u00b1 {std['fx']:.2g} px")
        for warning in result.warnings:
            self.report({'WARNING'}, f"{camera_ob.name}: {warning}")
        return {'FINISHED'}


class ANIMTOOLS_OT_calibration_point_add(bpy.types.Operator):
    """Add the selected objects that are not cameras (or an empty row) to the calibration list"""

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
        if not 0 <= scene.animtools_calibration_index < len(scene.animtools_calibration_points):
            cls.poll_message_set("The calibration list has no active row")
            return False
        return True

    def execute(self, context):
        scene = context.scene
        scene.animtools_calibration_points.remove(scene.animtools_calibration_index)
        scene.animtools_calibration_index = max(0, min(scene.animtools_calibration_index,
                                                       len(scene.animtools_calibration_points) - 1))
        return {'FINISHED'}


classes = (ANIMTOOLS_PG_calibration_point, ANIMTOOLS_OT_calibrate_camera, ANIMTOOLS_OT_calibration_point_add,
           ANIMTOOLS_OT_calibration_point_remove)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def _is_camera(scene, ob):
    return ob.type == 'CAMERA'


def upgrade_camera_setting(scene):
    """Turn the camera name an older file stored as text into the camera picker's object
    (none when that object is gone or is no camera)."""
    storage = compat.registered_properties(scene)
    old = storage.get(CAMERA_SETTING) if storage is not None and scene.library is None else None
    if not isinstance(old, str):
        return
    del storage[CAMERA_SETTING]
    ob = bpy.data.objects.get(old)
    setattr(scene, CAMERA_SETTING, ob if ob is not None and ob.type == 'CAMERA' else None)


@persistent
def _upgrade_after_load(filepath):
    for scene in bpy.data.scenes:
        upgrade_camera_setting(scene)


def register():
    _register_classes()
    bpy.types.Scene.animtools_calibration_points = bpy.props.CollectionProperty(
        type=ANIMTOOLS_PG_calibration_point, name="Calibration Points",
        description="Objects at known world positions and the pixels they appear at")
    bpy.types.Scene.animtools_calibration_index = bpy.props.IntProperty(
        name="Active Calibration Point", min=0, description="The selected row of the calibration list")
    bpy.types.Scene.animtools_calibration_csv = compat.file_path_property(
        name="CSV File", description="Rows object_name,pixel_x,pixel_y (empty: the list)")
    bpy.types.Scene.animtools_calibration_camera = compat.object_pointer(
        _is_camera, name="Camera",
        description=f"Camera to update (empty: a new \"{DEFAULT_CAMERA}\")")
    bpy.types.Scene.animtools_calibration_use_ransac = bpy.props.BoolProperty(
        name="Reject Outliers (RANSAC)", default=False,
        description="Calibrate from the points that agree with one camera, ignoring gross outliers")
    bpy.types.Scene.animtools_calibration_ransac_threshold = bpy.props.FloatProperty(
        name="Outlier Threshold", default=3.0, min=0.01, soft_max=50.0, precision=2, subtype='PIXEL',
        description="Reprojection error in pixels beyond which a point counts as an outlier")
    bpy.app.handlers.load_post.append(_upgrade_after_load)


def unregister():
    if _upgrade_after_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(_upgrade_after_load)
    for name in ("animtools_calibration_ransac_threshold", "animtools_calibration_use_ransac",
                 "animtools_calibration_camera", "animtools_calibration_csv", "animtools_calibration_index",
                 "animtools_calibration_points"):
        delattr(bpy.types.Scene, name)
    _unregister_classes()
