# SPDX-License-Identifier: GPL-3.0-or-later
"""The Camera & Video panel: camera calibration from known points, video standards and timecode."""

import bpy

from ..operators import _results
from ..operators.camera import video
from ._common import SidebarTab, draw_tool, split_layout


class ANIMTOOLS_UL_calibration_points(bpy.types.UIList):
    """One row per calibration point: the object and its pixel (origin top-left, y down)."""

    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        if self.layout_type in {'DEFAULT', 'COMPACT'}:
            row = layout.row(align=True)
            row.prop(item, "target", text="")
            row.prop(item, "pixel_x", text="X")
            row.prop(item, "pixel_y", text="Y")
        else:
            layout.label(text="", icon='EMPTY_AXIS')


def _draw_figures(layout, camera):
    figures = _results.stored(camera, _results.CALIBRATION) if camera is not None else {}
    if "reprojection_rms" not in figures:
        return
    column = layout.column(align=True)
    column.label(text=f"{camera.name}: {figures['reprojection_rms']:.3g} px RMS error")
    if "focal_std" in figures:
        column.label(text=f"Focal length \u00b1 {figures['focal_std']:.2g} px (1 sigma)")
    if figures.get("inliers", 0) < figures.get("points", 0):
        column.label(text=f"{figures['inliers']} of {figures['points']} points fit", icon='INFO')
    if figures.get("calibration_warning"):
        column.label(text="Poorly determined (see the Info log)", icon='ERROR')


class ANIMTOOLS_PT_view3d_camera(SidebarTab, bpy.types.Panel):
    bl_label = "Camera & Video"
    bl_idname = "ANIMTOOLS_PT_view3d_camera"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        scene = context.scene
        layout.label(text="Calibration Points (pixels from top-left)")
        row = layout.row()
        row.template_list("ANIMTOOLS_UL_calibration_points", "", scene, "animtools_calibration_points",
                          scene, "animtools_calibration_index", rows=4)
        buttons = row.column(align=True)
        buttons.operator("animtools.calibration_point_add", icon='ADD', text="")
        buttons.operator("animtools.calibration_point_remove", icon='REMOVE', text="")
        settings = split_layout(layout.column())
        settings.prop(scene, "animtools_calibration_csv")
        settings.prop(scene, "animtools_calibration_camera")
        settings.prop(scene, "animtools_calibration_use_ransac", text="Reject Outliers")
        threshold = settings.row()
        threshold.active = scene.animtools_calibration_use_ransac
        threshold.prop(scene, "animtools_calibration_ransac_threshold", text="Threshold")
        properties = draw_tool(layout, context, "animtools.calibrate_camera")
        properties.filepath = scene.animtools_calibration_csv
        camera = scene.animtools_calibration_camera
        properties.camera = camera.name if camera is not None else ""
        properties.use_ransac = scene.animtools_calibration_use_ransac
        properties.ransac_threshold = scene.animtools_calibration_ransac_threshold
        _draw_figures(layout, scene.camera)

        layout.separator()
        layout.operator_menu_enum("animtools.video_preset", "standard", text="Video Standard", icon='RENDER_ANIMATION')
        render = scene.render
        column = layout.column(align=True)
        column.label(text=f"{render.resolution_x} x {render.resolution_y}, "
                          f"{render.fps / render.fps_base:.5g} fps")
        column.label(text=f"Timecode {video.current_timecode(scene)}", icon='TIME')


classes = (ANIMTOOLS_UL_calibration_points, ANIMTOOLS_PT_view3d_camera)
register, unregister = bpy.utils.register_classes_factory(classes)
