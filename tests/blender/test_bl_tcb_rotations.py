"""TCB on rotations in Blender: every rotation mode plays back the quaternion TCB spline.

Oracles: the core's QuaternionTCB (tested against scipy and the scalar
spline) through the user's keys, and Blender's own evaluation of what the
operator wrote (``FCurve.evaluate`` per channel turned into a rotation by
mathutils, and the depsgraph's evaluated object matrix at a few frames).
"""

import importlib
import math

import bpy
import mathutils
import numpy as np
import pytest

FRAMES = [1.0, 9.0, 14.0, 26.0, 33.0, 47.0]
#: Six rotations, each well away from the one before (degrees, XYZ Euler).
EULERS = np.radians([[0, 0, 0], [40, -20, 90], [80, 30, 160], [10, 75, 250], [-30, 10, 300], [0, -45, 400]])
TOLERANCE = math.radians(0.01)
#: Float32 keys and handles, and mathutils in float32, play back with this much noise.
SLACK = math.radians(0.001)
PROPERTIES = {"QUATERNION": "rotation_quaternion", "AXIS_ANGLE": "rotation_axis_angle"}


@pytest.fixture
def modules(addon_package):
    paths = {"compat": "compat", "tcb_solve": "curves.tcb_solve", "tcb_data": "curves.tcb_data",
             "rotations": "curves.rotations"}
    return {name: importlib.import_module(f"{addon_package}.operators.{path}") for name, path in paths.items()}


def rotation_property(mode):
    return PROPERTIES.get(mode, "rotation_euler")


def set_rotation(owner, mode, euler):
    """Give ``owner`` the rotation of XYZ Euler angles ``euler``, stored in ``mode``."""
    rotation = mathutils.Euler(euler, 'XYZ')
    if mode == "QUATERNION":
        owner.rotation_quaternion = rotation.to_quaternion()
    elif mode == "AXIS_ANGLE":
        axis, angle = rotation.to_quaternion().to_axis_angle()
        owner.rotation_axis_angle = (angle, *axis)
    else:
        compatible = owner.rotation_euler.copy()
        converted = rotation.to_matrix().to_euler(mode, compatible)
        owner.rotation_euler = converted


def key_rotations(ob, mode, eulers=EULERS, frames=FRAMES, owner=None, prefix=""):
    owner = owner or ob
    owner.rotation_mode = mode
    for frame, euler in zip(frames, eulers):
        set_rotation(owner, mode, euler)
        owner.keyframe_insert(rotation_property(mode), frame=frame)
    return [fcurve for fcurve in curves_of(ob) if fcurve.data_path == prefix + rotation_property(mode)]


def curves_of(ob):
    action = ob.animation_data.action
    if hasattr(action, "layers") and action.layers:
        return list(action.layers[0].strips[0].channelbag(ob.animation_data.action_slot).fcurves)
    return list(action.fcurves)


def snapshot(fcurves):
    out = []
    for fcurve in fcurves:
        co = np.empty(2 * len(fcurve.keyframe_points), dtype=np.float32)
        fcurve.keyframe_points.foreach_get("co", co)
        handles = np.empty_like(co)
        fcurve.keyframe_points.foreach_get("handle_right", handles)
        out.append(np.concatenate([co, handles]))
    return out


def user_values(fcurves, frames=FRAMES):
    return np.column_stack([[fcurve.evaluate(frame) for frame in frames] for fcurve in fcurves])


def played(fcurves, mode, frames):
    """Blender's playback of the channels at ``frames``, as mathutils quaternions' (w, x, y, z)."""
    rows = []
    for frame in frames:
        values = [fcurve.evaluate(frame) for fcurve in fcurves]
        if mode == "QUATERNION":
            q = mathutils.Quaternion(values).normalized()
        elif mode == "AXIS_ANGLE":
            q = mathutils.Quaternion(mathutils.Vector(values[1:]).normalized(), values[0])
        else:
            q = mathutils.Euler(values, mode).to_quaternion()
        rows.append(tuple(q))
    return np.array(rows)


def angles_between(a, b):
    dot = np.abs(np.sum(a * b, axis=-1)) / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1))
    return 2.0 * np.arccos(np.clip(dot, 0.0, 1.0))


def exact_curve(core, keys_q, frames=FRAMES, **tcb):
    return core.curves.QuaternionTCB(frames, keys_q, **tcb)


@pytest.mark.parametrize("mode", ["QUATERNION", "AXIS_ANGLE", "XYZ", "ZXY"])
def test_every_rotation_mode_plays_back_the_quaternion_spline(core, modules, make_empty, mode):
    ob = make_empty("Turner")
    bpy.context.view_layer.objects.active = ob
    fcurves = key_rotations(ob, mode)
    before = user_values(fcurves)
    keys_q = played(fcurves, mode, FRAMES)
    result = bpy.ops.animtools.tcb_interpolate(object="Turner", tension=0.2, bias=-0.1)
    assert result == {'FINISHED'}
    # User keys are the same rotations (re-expressed only where the channels could not reach them continuously).
    assert angles_between(played(fcurves, mode, FRAMES), keys_q).max() < 1e-6
    counts = {len(fcurve.keyframe_points) for fcurve in fcurves}
    assert len(counts) == 1 and counts.pop() > len(FRAMES)
    tension = np.array([0, 0.2, 0.2, 0.2, 0.2, 0])
    bias = np.array([0, -0.1, -0.1, -0.1, -0.1, 0])
    spline = exact_curve(core, keys_q, tension=tension, bias=bias)
    samples = np.linspace(FRAMES[0], FRAMES[-1], 2000)
    assert angles_between(played(fcurves, mode, samples), spline(samples)).max() <= TOLERANCE + SLACK
    # The depsgraph's own evaluation of the object agrees.
    for frame in (5.5, 20.25, 40.0):
        bpy.context.scene.frame_set(int(frame), subframe=frame - int(frame))
        q = np.array(tuple(ob.matrix_world.to_quaternion()))
        assert angles_between(q, spline(frame)) <= TOLERANCE + SLACK
    record = modules["tcb_solve"].record_for(fcurves[0])
    assert record.rotation_mode == mode
    assert 0.0 < record.max_error <= TOLERANCE + SLACK


@pytest.mark.parametrize("mode", ["AXIS_ANGLE", "ZXY"])
def test_keep_key_forms_leaves_every_user_key_as_it_was(make_empty, mode):
    ob = make_empty("Turner")
    fcurves = key_rotations(ob, mode)
    before = user_values(fcurves)
    assert bpy.ops.animtools.tcb_interpolate(object="Turner", use_key_forms=True) == {'FINISHED'}
    np.testing.assert_array_equal(user_values(fcurves), before)


def test_euler_angles_stay_continuous_between_keys(make_empty):
    ob = make_empty("Spinner")
    fcurves = key_rotations(ob, "XYZ")
    bpy.ops.animtools.tcb_interpolate(object="Spinner")
    samples = np.linspace(FRAMES[0], FRAMES[-1], 4000)
    values = np.column_stack([[fcurve.evaluate(frame) for frame in samples] for fcurve in fcurves])
    # No 360-degree flips: from sample to sample no angle moves by more than a few degrees.
    assert np.abs(np.diff(values, axis=0)).max() < math.radians(5.0)


def test_a_second_solve_replaces_its_generated_keys(make_empty):
    ob = make_empty("Turner")
    fcurves = key_rotations(ob, "QUATERNION")
    bpy.ops.animtools.tcb_interpolate(object="Turner")
    first = snapshot(fcurves)
    bpy.ops.animtools.tcb_interpolate(object="Turner")
    for a, b in zip(first, snapshot(fcurves)):
        np.testing.assert_array_equal(a, b)


def test_moving_a_key_solves_the_whole_rotation_again(core, modules, make_empty):
    ob = make_empty("Turner")
    fcurves = key_rotations(ob, "QUATERNION")
    bpy.ops.animtools.tcb_interpolate(object="Turner")
    key = next(point for point in fcurves[3].keyframe_points if abs(point.co[0] - 14.0) < 1e-6)
    key.co[1] += 0.3
    moved = key.co[1]
    del key  # the re-solve rewrites the keys: a Keyframe reference would dangle
    ob.animation_data.action.update_tag()
    bpy.context.view_layer.update()
    keys_q = played(fcurves, "QUATERNION", FRAMES)
    samples = np.linspace(FRAMES[0], FRAMES[-1], 1500)
    error = angles_between(played(fcurves, "QUATERNION", samples), exact_curve(core, keys_q)(samples))
    assert error.max() <= TOLERANCE + SLACK
    assert fcurves[3].evaluate(14.0) == pytest.approx(moved)


def test_a_setting_edited_on_one_channel_applies_to_the_rotation(core, modules, make_empty):
    ob = make_empty("Turner")
    fcurves = key_rotations(ob, "XYZ")
    bpy.ops.animtools.tcb_interpolate(object="Turner")
    records = [modules["tcb_solve"].record_for(fcurve) for fcurve in fcurves]
    # More generated keys after the edit: the stored arrays grow (bpy once wrote past the old ones' end).
    modules["tcb_data"].set_key_value(records[1], 2, "continuity", 0.5)
    ob.animation_data.action.update_tag()
    bpy.context.view_layer.update()
    for record in records:
        assert modules["tcb_data"].key_settings(record).values["continuity"][2] == pytest.approx(0.5)
    keys_q = played(fcurves, "XYZ", FRAMES)
    spline = exact_curve(core, keys_q, continuity=[0, 0, 0.5, 0, 0, 0])
    samples = np.linspace(FRAMES[0], FRAMES[-1], 1500)
    assert angles_between(played(fcurves, "XYZ", samples), spline(samples)).max() <= TOLERANCE + SLACK


def test_ease_retimes_the_rotation(core, make_empty):
    ob = make_empty("Turner")
    fcurves = key_rotations(ob, "QUATERNION")
    bpy.ops.animtools.tcb_interpolate(object="Turner", ease_from=1.0, ease_to=1.0)
    keys_q = played(fcurves, "QUATERNION", FRAMES)
    spline = exact_curve(core, keys_q)
    samples = np.linspace(FRAMES[0], FRAMES[-1], 1500)
    segment = np.clip(np.searchsorted(FRAMES, samples, side="right") - 1, 0, len(FRAMES) - 2)
    start, width = np.array(FRAMES)[segment], np.diff(FRAMES)[segment]
    fraction, _ = core.curves.segment_ease((samples - start) / width, 1.0, 1.0)
    expected = spline(start + fraction * width)
    assert angles_between(played(fcurves, "QUATERNION", samples), expected).max() <= TOLERANCE + SLACK


def test_keys_q_and_minus_q_keep_their_signs_on_request(core, make_empty):
    ob = make_empty("Flipper")
    ob.rotation_mode = 'QUATERNION'
    for frame, angle, sign in ((1, 0.0, 1), (11, 60.0, -1), (21, 120.0, 1)):
        q = mathutils.Quaternion((0.0, 0.0, 1.0), math.radians(angle))
        ob.rotation_quaternion = [sign * c for c in q]
        ob.keyframe_insert("rotation_quaternion", frame=frame)
    fcurves = [f for f in curves_of(ob) if f.data_path == "rotation_quaternion"]
    before = user_values(fcurves, [1, 11, 21])
    assert bpy.ops.animtools.tcb_interpolate(object="Flipper", use_key_forms=True) == {'FINISHED'}
    np.testing.assert_array_equal(user_values(fcurves, [1, 11, 21]), before)
    # By default the key stored as -q becomes q: the same rotation, continuous channels, within the tolerance.
    assert bpy.ops.animtools.tcb_interpolate(object="Flipper") == {'FINISHED'}
    np.testing.assert_allclose(user_values(fcurves, [1, 11, 21]), before * [[1], [-1], [1]], atol=1e-7)
    spline = exact_curve(core, before, frames=[1, 11, 21])
    samples = np.linspace(1, 21, 2000)
    assert angles_between(played(fcurves, "QUATERNION", samples), spline(samples)).max() <= TOLERANCE + SLACK


def test_a_pose_bone_rotation(core, modules):
    armature = bpy.data.armatures.new("Rig")
    ob = bpy.data.objects.new("Rig", armature)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    bpy.ops.object.mode_set(mode='EDIT')
    bone = armature.edit_bones.new("Arm")
    bone.tail = (0.0, 1.0, 0.0)
    bpy.ops.object.mode_set(mode='OBJECT')
    pose_bone = ob.pose.bones["Arm"]
    fcurves = key_rotations(ob, "QUATERNION", owner=pose_bone, prefix='pose.bones["Arm"].')
    keys_q = played(fcurves, "QUATERNION", FRAMES)
    assert bpy.ops.animtools.tcb_interpolate(object="Rig") == {'FINISHED'}
    samples = np.linspace(FRAMES[0], FRAMES[-1], 1000)
    assert angles_between(played(fcurves, "QUATERNION", samples), exact_curve(core, keys_q)(samples)).max() \
        <= TOLERANCE + SLACK
    assert modules["rotations"].describe(modules["rotations"].group_of(fcurves[0])) == "Rig: Arm: Quaternion Rotation"


def test_settings_survive_saving_and_refresh_reproduces_the_keys(modules, make_empty, tmp_path):
    ob = make_empty("Turner")
    fcurves = key_rotations(ob, "YXZ")
    bpy.ops.animtools.tcb_interpolate(object="Turner", tension=0.3, rotation_tolerance=math.radians(0.05))
    before = snapshot(fcurves)
    path = tmp_path / "rotation.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    ob = bpy.data.objects["Turner"]
    fcurves = [f for f in curves_of(ob) if f.data_path == "rotation_euler"]
    record = modules["tcb_solve"].record_for(fcurves[2])
    assert record.rotation_mode == "YXZ"
    assert record.rotation_tolerance == pytest.approx(math.radians(0.05))
    assert modules["tcb_data"].key_settings(record).values["tension"][1] == pytest.approx(0.3)
    assert bpy.ops.animtools.tcb_refresh() == {'FINISHED'}
    for a, b in zip(before, snapshot(fcurves)):
        np.testing.assert_allclose(a, b, atol=1e-5)


def _refused(name, message):
    action = bpy.data.objects[name].animation_data.action
    fcurves = curves_of(bpy.data.objects[name])
    before = snapshot(fcurves)
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.animtools.tcb_interpolate(object=name)
    for a, b in zip(before, snapshot(fcurves)):
        np.testing.assert_array_equal(a, b)
    assert len(action.animtools_tcb) == 0


def test_a_single_key_is_refused(make_empty):
    ob = make_empty("Still")
    key_rotations(ob, "QUATERNION", eulers=EULERS[:1], frames=FRAMES[:1])
    _refused("Still", "has 1 key; TCB needs at least 2")


def test_keys_on_only_some_channels_are_refused(make_empty):
    ob = make_empty("Partial")
    fcurves = key_rotations(ob, "XYZ")
    fcurves[1].keyframe_points.remove(fcurves[1].keyframe_points[2])
    _refused("Partial", "keyed on different frames")


def test_a_missing_channel_is_refused(modules, make_empty):
    ob = make_empty("Partial")
    fcurves = key_rotations(ob, "XYZ")
    modules["compat"].remove_fcurve(ob, fcurves[0])
    _refused("Partial", "keyed on 2 of its 3 channels")


def test_a_rotation_mode_changed_between_keys_is_refused(make_empty):
    ob = make_empty("Changed")
    key_rotations(ob, "XYZ", eulers=EULERS[:3], frames=FRAMES[:3])
    key_rotations(ob, "QUATERNION", eulers=EULERS[3:], frames=FRAMES[3:])
    _refused("Changed", "rotation mode changed between keys")


def test_keys_blender_does_not_play_are_refused(make_empty):
    ob = make_empty("Unplayed")
    key_rotations(ob, "XYZ")
    ob.rotation_mode = 'QUATERNION'
    _refused("Unplayed", "Rotation Mode is Quaternion")


def test_a_zero_quaternion_is_refused(make_empty):
    ob = make_empty("Zero")
    fcurves = key_rotations(ob, "QUATERNION")
    for fcurve in fcurves:
        fcurve.keyframe_points[2].co[1] = 0.0
    _refused("Zero", "key at time 14 has a zero quaternion")


def test_a_nan_key_is_refused(make_empty):
    ob = make_empty("Broken")
    fcurves = key_rotations(ob, "ZYX")
    fcurves[2].keyframe_points[3].co[1] = float("nan")
    _refused("Broken", "frame 26 is not a finite number")
