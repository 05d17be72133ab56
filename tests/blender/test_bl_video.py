"""Video standards: render settings equal the core's; timecode of the current frame."""

import importlib

import bpy
import pytest


def render_state(scene):
    render = scene.render
    return (render.resolution_x, render.resolution_y, render.resolution_percentage, render.pixel_aspect_x,
            render.pixel_aspect_y, render.fps, render.fps_base, scene.frame_start, scene.frame_end)


@pytest.fixture
def timecode(addon_package):
    return importlib.import_module(f"{addon_package}.operators.camera.video").current_timecode


def test_ntsc_sets_raster_pixel_aspect_rate_and_a_minute_of_frames(core):
    scene = bpy.context.scene
    scene.frame_start = 101
    scene.render.resolution_percentage = 50
    assert bpy.ops.animtools.video_preset(standard='NTSC', duration=60.0) == {'FINISHED'}
    render = scene.render
    assert (render.resolution_x, render.resolution_y, render.resolution_percentage) == (720, 486, 100)
    # 10:11 pixels: Blender wants the smaller side 1.
    assert (render.pixel_aspect_x, render.pixel_aspect_y) == pytest.approx((1.0, 1.1), rel=1e-6)
    assert render.fps == 30
    assert render.fps / render.fps_base == pytest.approx(30000 / 1001, rel=1e-7)
    assert core.camera.rate_from_blender(render.fps, render.fps_base) == (30000, 1001)
    # 60 s at 29.97 fps is round(1798.2) = 1798 frames from frame 101.
    assert (scene.frame_start, scene.frame_end) == (101, 101 + 1798 - 1)
    expected = core.camera.blender_render_settings('NTSC', 60.0, frame_start=101)
    assert scene.frame_end == expected["frame_end"]


@pytest.mark.parametrize("name", ["FILM", "PAL", "HD_720P5994", "HD_1080I", "HD_1080P25"])
def test_every_setting_is_the_cores(core, name):
    scene = bpy.context.scene
    bpy.ops.animtools.video_preset(standard=name, duration=10.0)
    expected = core.camera.blender_render_settings(name, 10.0, frame_start=scene.frame_start)
    render = scene.render
    for key in ("resolution_x", "resolution_y", "fps"):
        assert getattr(render, key) == expected[key]
    for key in ("pixel_aspect_x", "pixel_aspect_y", "fps_base"):
        assert getattr(render, key) == pytest.approx(expected[key], rel=1e-6)
    assert scene.frame_end == expected["frame_end"]
    assert core.camera.rate_from_blender(render.fps, render.fps_base) == core.camera.standard(name).rate


def test_zero_duration_keeps_the_frame_range():
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 7, 77
    bpy.ops.animtools.video_preset(standard='PAL', duration=0.0)
    assert (scene.frame_start, scene.frame_end) == (7, 77)
    assert (scene.render.resolution_x, scene.render.resolution_y, scene.render.fps) == (720, 576, 25)
    assert (scene.render.pixel_aspect_x, scene.render.pixel_aspect_y) == pytest.approx((12 / 11, 1.0), rel=1e-6)


def test_drop_frame_timecode_counts_from_the_start_frame(timecode):
    scene = bpy.context.scene
    bpy.ops.animtools.video_preset(standard='NTSC_DV')
    scene.frame_start = 1
    scene.frame_current = 1
    assert timecode(scene) == "00:00:00;00"
    scene.frame_current = 1 + 1799
    assert timecode(scene) == "00:00:59;29"
    scene.frame_current = 1 + 1800  # ;00 and ;01 are skipped at the minute
    assert timecode(scene) == "00:01:00;02"
    scene.frame_current = 1 + 17982  # ... but not at ten minutes
    assert timecode(scene) == "00:10:00;00"
    bpy.ops.animtools.video_preset(standard='HD_720P5994')
    scene.frame_current = 1 + 3600
    assert timecode(scene) == "00:01:00;04"


def test_non_drop_timecode(timecode):
    scene = bpy.context.scene
    bpy.ops.animtools.video_preset(standard='PAL')
    scene.frame_start = 10
    scene.frame_current = 10 + 25 * 61 + 3
    assert timecode(scene) == "00:01:01:03"
    bpy.ops.animtools.video_preset(standard='HD_1080I60')
    scene.frame_current = 10 + 30 * 3600 + 29
    assert timecode(scene) == "01:00:00:29"
    scene.frame_current = 9
    assert timecode(scene) == "-00:00:00:01"


def test_bad_standard_leaves_the_scene_unchanged():
    scene = bpy.context.scene
    before = render_state(scene)
    with pytest.raises(TypeError):
        bpy.ops.animtools.video_preset(standard='VHS')
    assert render_state(scene) == before


@pytest.mark.parametrize("duration, message", [
    (1e9, "would end the range at frame 2.4e\\+10, past the last frame 1048574"),
    (float("inf"), "past the last frame 1048574"),  # Blender stores inf as 3.4e38
    (-5.0, "duration_seconds must be a finite number of seconds > 0, got -5"),
    (float("nan"), "got nan"),
])
def test_bad_duration_is_refused_before_anything_changes(duration, message):
    scene = bpy.context.scene
    scene.render.fps, scene.render.resolution_x = 25, 640
    before = render_state(scene)
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.animtools.video_preset(standard='HD_1080P24', duration=duration)
    assert render_state(scene) == before


def test_longest_duration_reaches_the_last_frame_exactly(core):
    scene = bpy.context.scene
    scene.frame_start = 1
    last = type(scene).bl_rna.properties["frame_end"].hard_max
    assert bpy.ops.animtools.video_preset(standard='PAL', duration=last / 25) == {'FINISHED'}
    assert scene.frame_end == last
    with pytest.raises(RuntimeError, match="longest duration is 41943 s"):
        bpy.ops.animtools.video_preset(standard='PAL', duration=(last + 1) / 25)
    assert scene.frame_end == last
