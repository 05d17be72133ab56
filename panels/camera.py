# SPDX-License-Identifier: GPL-3.0-or-later
"""The Camera & Video panel: camera calibration from known points, video standards and timecode."""

import bpy

from ..operators import _results
from ..operators.camera import video
from ._common import SidebarTab, draw_tool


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


class ANIMTOOLS_PT_view3d_camera(SidebarTab, bpy.types.Panel):
    bl_label = "Camera & Video"
    bl_idname = "ANIMTOOLS_PT_view3d_camera"
    bl_space_type = 'VIEW_3D'
    bl_parent_id = "ANIMTOOLS_PT_view3d"

    def draw(self, context):
        layout = self.layout
        scene = context.scene
        layout.label(text="Calibration points (pixels from top-left):")
        row = layout.row()
        row.template_list("ANIMTOOLS_UL_calibration_points", "", scene, "animtools_calibration_points",
                          scene, "animtools_calibration_index", rows=4)
        buttons = row.column(align=True)
        buttons.operator("animtools.calibration_point_add", icon='ADD', text="")
        buttons.operator("animtools.calibration_point_remove", icon='REMOVE', text="")
        layout.prop(scene, "animtools_calibration_csv")
        layout.prop_search(scene, "animtools_calibration_camera", bpy.data, "objects")
        row = layout.row(align=True)
        row.prop(scene, "animtools_calibration_use_ransac")
        threshold = row.row(align=True)
        threshold.active = scene.animtools_calibration_use_ransac
        threshold.prop(scene, "animtools_calibration_ransac_threshold", text="px")
        properties = draw_tool(layout, context, "animtools.calibrate_camera", "B.11")
        properties.filepath = scene.animtools_calibration_csv
        properties.camera = scene.animtools_calibration_camera
        properties.use_ransac = scene.animtools_calibration_use_ransac
        properties.ransac_threshold = scene.animtools_calibration_ransac_threshold
        camera = scene.camera
        figures = _results.stored(camera, _results.CALIBRATION) if camera is not None else {}
        if "reprojection_rms" in figures:
            column = layout.column(align=True)
            column.label(text=f"{camera.name}: error {figures['reprojection_rms']:.3g} px RMS")
            if "focal_std" in figures:
                column.label(text=f"Focal length \u00b1 {figures['focal_std']:.2g} px (1 sigma)")
            if figures.get("inliers", 0) < figures.get("points", 0):
                column.label(text=f"{figures['inliers']} of {figures['points']} points inliers", icon='INFO')
            if figures.get("calibration_warning"):
                column.label(text="Poorly determined camera (see the Info log)", icon='ERROR')

        layout.separator()
        layout.operator_menu_enum("animtools.video_preset", "standard", text="Video Standard", icon='RENDER_ANIMATION')
        render = scene.render
        column = layout.column(align=True)
        column.label(text=f"{render.resolution_x} x {render.resolution_y}, "
                          f"{render.fps / render.fps_base:.5g} fps")
        column.label(text=f"Timecode: {video.current_timecode(scene)}", icon='TIME')


classes = (ANIMTOOLS_UL_calibration_points, ANIMTOOLS_PT_view3d_camera)
register, unregister = bpy.utils.register_classes_factory(classes)
