"""The compatibility module: F-curves on legacy (4.2) and slotted (4.4+) actions, file path properties."""

import importlib
import warnings

import bpy
import numpy as np
import pytest


@pytest.fixture
def compat(addon_package):
    return importlib.import_module(f"{addon_package}.operators.compat")


@pytest.fixture
def keyframes(addon_package):
    return importlib.import_module(f"{addon_package}.operators._keyframes")


def test_the_version_flag_matches_the_api(compat):
    assert compat.SLOTTED_ACTIONS == ("slots" in bpy.types.Action.bl_rna.properties)
    assert compat.SLOTTED_ACTIONS == (bpy.app.version >= (4, 4, 0))


def test_file_path_properties_take_blend_relative_paths_without_warnings():
    # Blender 5.0 warns on "//" paths unless the property says it supports them.
    scene = bpy.context.scene
    calibrate = bpy.context.window_manager.operator_properties_last("animtools.calibrate_camera")
    bake = bpy.context.window_manager.operator_properties_last("animtools.bake_noise_displacement")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scene.animtools_noise.filepath = "//noise/{object}.pc2"
        scene.animtools_calibration_csv = "//points.csv"
        calibrate.filepath = "//points.csv"
        bake.filepath = "//bake.pc2"
    assert (scene.animtools_noise.filepath, scene.animtools_calibration_csv, calibrate.filepath, bake.filepath) == (
        "//noise/{object}.pc2", "//points.csv", "//points.csv", "//bake.pc2")


def test_ensure_fcurve_creates_once_and_animates_the_object(compat, keyframes, make_empty):
    ob = make_empty("Mover")
    assert list(compat.fcurves(ob)) == []
    assert compat.find_fcurve(ob, "location", 1) is None
    fcurve = compat.ensure_fcurve(ob, "location", 1, group_name="Object Transforms")
    assert compat.ensure_fcurve(ob, "location", 1) == fcurve
    assert compat.find_fcurve(ob, "location", 1) == fcurve
    assert [(f.data_path, f.array_index) for f in compat.fcurves(ob)] == [("location", 1)]
    assert fcurve.group.name == "Object Transforms"

    keyframes.write_keys(fcurve, [1, 11], [0.0, 5.0])
    bpy.context.scene.frame_set(6)
    assert ob.location[1] == pytest.approx(2.5)
    if compat.SLOTTED_ACTIONS:
        assert ob.animation_data.action_slot is not None
        assert ob.animation_data.action_slot.target_id_type == 'OBJECT'


def test_two_objects_on_one_action_keep_their_own_curves(compat, keyframes, make_empty):
    first, second = make_empty("First"), make_empty("Second")
    action = compat.ensure_action(first)
    if compat.SLOTTED_ACTIONS:
        second.animation_data_create()
        second.animation_data.action = action
    keyframes.write_keys(compat.ensure_fcurve(first, "location", 0), [1, 2], [1.0, 1.0])
    keyframes.write_keys(compat.ensure_fcurve(second, "location", 2), [1, 2], [7.0, 7.0])
    assert [(f.data_path, f.array_index) for f in compat.fcurves(first)] == [("location", 0)]
    bpy.context.scene.frame_set(1)
    assert second.location[2] == pytest.approx(7.0)
    if compat.SLOTTED_ACTIONS:
        assert second.animation_data.action == first.animation_data.action
        assert [(f.data_path, f.array_index) for f in compat.fcurves(second)] == [("location", 2)]


def test_remove_fcurve(compat, make_empty):
    ob = make_empty("Mover")
    fcurve = compat.ensure_fcurve(ob, "scale", 0)
    compat.remove_fcurve(ob, fcurve)
    assert compat.find_fcurve(ob, "scale", 0) is None


def test_bulk_write_replaces_keys_and_reads_back_float32_exactly(compat, keyframes, make_empty):
    ob = make_empty("Mover")
    fcurve = compat.ensure_fcurve(ob, "location", 0)
    keyframes.write_keys(fcurve, [0, 1, 2], [9.0, 9.0, 9.0])
    frames = np.arange(10000, dtype=np.float64)
    values = np.sin(frames * 0.01)
    keyframes.write_keys(fcurve, frames, values, interpolation='CONSTANT')
    read_frames, read_values = keyframes.read_keys(fcurve)
    np.testing.assert_array_equal(read_frames, frames)
    np.testing.assert_array_equal(read_values, values.astype(np.float32))
    assert {key.interpolation for key in fcurve.keyframe_points} == {'CONSTANT'}
    assert fcurve.evaluate(1234.5) == pytest.approx(np.float32(values[1234]))
