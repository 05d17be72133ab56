"""DH armatures: Blender's evaluated pose is the core's forward kinematics (B.4).

Oracles: the core's float64 forward kinematics and bone layout (themselves
checked against Robotics Toolbox poses in the core tests), the JSON table
read back, and the target's own world matrix for inverse kinematics.
"""

import importlib
import json
import math

import bpy
import numpy as np
import pytest

PRESET_KEYS = ["planar_3r", "ball_and_socket", "puma560", "stanford", "ur5", "panda"]


def build(preset):
    assert bpy.ops.animtools.dh_build_armature(source=preset.upper()) == {'FINISHED'}
    return bpy.context.active_object


def chain_of(core, ob):
    return core.kinematics.DHChain.from_json(json.loads(ob.animtools_dh.source))


def random_q(chain, rng):
    low = np.where(np.isfinite(chain.lower), chain.lower, -math.pi)
    high = np.where(np.isfinite(chain.upper), chain.upper, math.pi)
    return rng.uniform(low, high)


def set_joints(q):
    assert bpy.ops.animtools.dh_set_joints(values=", ".join(repr(float(v)) for v in q)) == {'FINISHED'}


def bone_names(ob):
    dh = ob.animtools_dh
    return [row.bone for row in dh.joints] + [dh.tool_bone]


def pose_matrices(ob):
    bpy.context.view_layer.update()
    return np.array([np.array(ob.pose.bones[name].matrix) for name in bone_names(ob)])


def tool_world(ob):
    bpy.context.view_layer.update()
    return np.array(ob.matrix_world) @ np.array(ob.pose.bones[ob.animtools_dh.tool_bone].matrix)


def scene_snapshot():
    return sorted((ob.name, ob.type, len(ob.data.bones) if ob.type == 'ARMATURE' else 0) for ob in bpy.data.objects)


@pytest.mark.parametrize("preset", PRESET_KEYS)
def test_evaluated_pose_matches_forward_kinematics(core, preset):
    ob = build(preset)
    chain = core.kinematics.PRESETS[preset]
    layout = core.kinematics.bone_layout(chain)
    assert len(ob.data.bones) == chain.n + 1
    rest = np.array([np.array(ob.data.bones[name].matrix_local) for name in bone_names(ob)])
    np.testing.assert_allclose(rest, layout.rest, atol=1e-5)
    rng = np.random.default_rng(5)
    for _ in range(4):
        q = random_q(chain, rng)
        set_joints(q)
        np.testing.assert_allclose(pose_matrices(ob), core.kinematics.posed_bones(chain, q, layout), atol=1e-5)
        # The tool bone's origin and frame are the core's tool pose (bone y = tool z).
        tool = tool_world(ob)
        expected = np.array(ob.matrix_world) @ chain.tool_pose(q)
        np.testing.assert_allclose(tool[:3, 3], expected[:3, 3], atol=1e-5)
        np.testing.assert_allclose(tool[:3, 1], expected[:3, 2], atol=1e-5)


@pytest.mark.parametrize("preset", ["stanford", "panda"])
def test_each_joint_is_one_unlocked_channel(core, preset):
    ob = build(preset)
    chain = core.kinematics.PRESETS[preset]
    for joint, row in zip(chain.joints, ob.animtools_dh.joints):
        bone = ob.pose.bones[row.bone]
        if joint.type == "revolute":
            assert tuple(bone.lock_rotation) == (True, True, False) and all(bone.lock_location)
            assert bone.rotation_mode == 'XYZ'
        else:
            assert tuple(bone.lock_location) == (True, True, False) and all(bone.lock_rotation)
        assert all(bone.lock_scale)
    tool = ob.pose.bones[ob.animtools_dh.tool_bone]
    assert all(tool.lock_rotation) and all(tool.lock_location)


def test_limits_are_constraints_that_clamp_like_the_core(core):
    ob = build("panda")
    chain = core.kinematics.PRESETS["panda"]
    for joint, row in zip(chain.joints, ob.animtools_dh.joints):
        (constraint,) = ob.pose.bones[row.bone].constraints
        assert constraint.type == 'LIMIT_ROTATION' and constraint.owner_space == 'LOCAL'
        assert constraint.min_z == pytest.approx(joint.min, abs=1e-6)
        assert constraint.max_z == pytest.approx(joint.max, abs=1e-6)
    # Joint 4's range is [-3.0718, -0.0698]: 0.5 lies past the upper end.
    q = np.array([0.3, 0.2, -0.1, 0.5, 0.4, 1.0, 0.2])
    for value, row in zip(q, ob.animtools_dh.joints):
        ob.pose.bones[row.bone].rotation_euler[2] = value
    layout = core.kinematics.bone_layout(chain)
    np.testing.assert_allclose(pose_matrices(ob), core.kinematics.posed_bones(chain, chain.clamp(q), layout), atol=1e-5)


def test_stanford_prismatic_limits_and_wide_revolute_ranges(core):
    ob = build("stanford")
    rows = ob.animtools_dh.joints
    (slide,) = ob.pose.bones[rows[2].bone].constraints
    assert slide.type == 'LIMIT_LOCATION' and slide.use_min_z and slide.use_max_z
    assert slide.min_z == pytest.approx(12 * 0.0254, abs=1e-6)
    ur5 = build("ur5")
    # +-360 degrees allows every orientation: no constraint is needed.
    assert all(len(ur5.pose.bones[row.bone].constraints) == 0 for row in ur5.animtools_dh.joints)


def test_zero_length_links_get_a_display_length(core):
    ob = build("ball_and_socket")
    lengths = [ob.data.bones[name].length for name in bone_names(ob)]
    assert min(lengths) > 0.1


def test_rebuild_keeps_joint_animation_and_follows_renames(core):
    ob = build("puma560")
    chain = core.kinematics.PRESETS["puma560"]
    rng = np.random.default_rng(11)
    poses = {1: random_q(chain, rng), 20: random_q(chain, rng)}
    for frame, q in poses.items():
        bpy.context.scene.frame_set(frame)
        assert bpy.ops.animtools.dh_set_joints(values=str(list(q)), keyframe=True) == {'FINISHED'}
    dh = ob.animtools_dh
    dh.joints[1].name = "shoulder"
    dh.joints[2].a = 0.5
    assert bpy.ops.animtools.dh_build_armature() == {'FINISHED'}
    ob = bpy.data.objects[ob.name]
    assert ob.animtools_dh.joints[1].bone == "shoulder" and "joint2" not in ob.data.bones
    edited = core.kinematics.PRESETS["puma560"]
    edited = edited.replace(joints=tuple(j.replace(a=0.5) if i == 2 else j for i, j in enumerate(edited.joints)))
    layout = core.kinematics.bone_layout(edited)
    for frame, q in poses.items():
        bpy.context.scene.frame_set(frame)
        np.testing.assert_allclose(pose_matrices(ob), core.kinematics.posed_bones(edited, q, layout), atol=1e-5)


def test_export_then_import_round_trips_exactly(core, tmp_path):
    build("panda")
    path = tmp_path / "panda.json"
    assert bpy.ops.animtools.dh_export(filepath=str(path)) == {'FINISHED'}
    exported = core.kinematics.DHChain.from_json(path.read_text())
    assert exported == core.kinematics.PRESETS["panda"]
    assert bpy.ops.animtools.dh_import(filepath=str(path)) == {'FINISHED'}
    imported = bpy.context.active_object
    assert imported.type == 'ARMATURE' and len(imported.data.bones) == 8
    assert core.kinematics.DHChain.from_json(imported.animtools_dh.source) == exported


def test_an_edited_value_exports_as_typed(core, tmp_path):
    ob = build("planar_3r")
    ob.animtools_dh.joints[1].a = 0.25
    path = tmp_path / "arm.json"
    assert bpy.ops.animtools.dh_export(filepath=str(path)) == {'FINISHED'}
    joints = json.loads(path.read_text())["joints"]
    assert joints[1]["a"] == 0.25 and joints[2]["a"] == 1.0


def test_csv_import(core, tmp_path):
    path = tmp_path / "two.csv"
    path.write_text("name,type,a,alpha,d,theta,min,max\nbase,revolute,0,0,0.3,0,-1,1\nslide,prismatic,0.2,1.5707963267948966,0,0,0,0.5\n")
    assert bpy.ops.animtools.dh_import(filepath=str(path)) == {'FINISHED'}
    ob = bpy.context.active_object
    assert [row.joint_type for row in ob.animtools_dh.joints] == ['REVOLUTE', 'PRISMATIC']
    q = np.array([0.4, 0.3])
    set_joints(q)
    chain = core.kinematics.DHChain.from_csv(path.read_text())
    np.testing.assert_allclose(tool_world(ob)[:3, 3], (np.array(ob.matrix_world) @ chain.tool_pose(q))[:3, 3], atol=1e-5)


BAD_TABLES = [
    ({"joints": []}, "empty"),
    ({"joints": [{"a": 1.0, "min": 1.0, "max": -1.0}]}, "greater than max"),
    ({"joints": [{"a": float("nan")}]}, "finite|NaN"),
    ({"joints": [{"type": "ball"}]}, "revolute' or 'prismatic"),
    ({"joints": [{"a": 1.0}], "convention": "craig"}, "convention"),
]


@pytest.mark.parametrize("table, message", BAD_TABLES)
def test_bad_files_are_refused_and_create_nothing(tmp_path, table, message):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(table))
    before = scene_snapshot()
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.animtools.dh_import(filepath=str(path))
    assert scene_snapshot() == before and not bpy.data.armatures


def test_bad_table_edits_leave_the_armature_unchanged():
    ob = build("puma560")
    before = [tuple(map(tuple, b.matrix_local)) for b in ob.data.bones]
    row = ob.animtools_dh.joints[0]
    row.use_limits, row.min_angle, row.max_angle = True, 1.0, -1.0
    with pytest.raises(RuntimeError, match="greater than max"):
        bpy.ops.animtools.dh_build_armature()
    assert [tuple(map(tuple, b.matrix_local)) for b in ob.data.bones] == before
    while len(ob.animtools_dh.joints):
        ob.animtools_dh.joints.remove(0)
    with pytest.raises(RuntimeError, match="empty DH table"):
        bpy.ops.animtools.dh_build_armature()
    assert len(ob.data.bones) == 7


def test_set_joints_refuses_wrong_counts_and_limits(core):
    ob = build("panda")
    before = [tuple(b.rotation_euler) for b in ob.pose.bones]
    with pytest.raises(RuntimeError, match="7 joints; got 3"):
        bpy.ops.animtools.dh_set_joints(values="0.1, 0.2, 0.3")
    with pytest.raises(RuntimeError, match="joint4"):
        bpy.ops.animtools.dh_set_joints(values="0, 0, 0, 0.5, 0, 1, 0")
    with pytest.raises(RuntimeError, match="numbers"):
        bpy.ops.animtools.dh_set_joints(values="0, 0, zero, 0, 0, 1, 0")
    assert [tuple(b.rotation_euler) for b in ob.pose.bones] == before


def joint_channels(ob):
    """The joint variables as the bones hold them (float32), in table order."""
    values = []
    for row in ob.animtools_dh.joints:
        prop = "rotation_euler" if row.joint_type == 'REVOLUTE' else "location"
        values.append(getattr(ob.pose.bones[row.bone], prop)[2])
    return np.array(values)


def test_set_joints_reads_the_text_of_numpy_numbers_on_numpy_1_and_2(core):
    ob = build("stanford")
    chain = core.kinematics.PRESETS["stanford"]
    q = random_q(chain, np.random.default_rng(5))
    texts = {
        "this numpy's list text": str(list(q)),
        # What str(list(q)) gives on numpy 2 (bpy 5.2 and later), built by hand for numpy 1.
        "numpy 2 list text": "[" + ", ".join(f"np.float64({float(v)!r})" for v in q) + "]",
        "numpy 2 float32 tuple": "(" + ", ".join(f"np.float32({float(np.float32(v))!r})" for v in q) + ")",
        "numpy 2 longdouble": ", ".join(f"numpy.longdouble('{float(v)!r}')" for v in q),
    }
    for label, text in texts.items():
        assert bpy.ops.animtools.dh_set_joints(values="0, 0, 0.5, 0, 0, 0") == {'FINISHED'}
        assert bpy.ops.animtools.dh_set_joints(values=text) == {'FINISHED'}, label
        np.testing.assert_allclose(joint_channels(ob), q, rtol=1e-6, atol=1e-7, err_msg=label)
    before = joint_channels(ob)
    for bad in ("[np.float64(0.1), np.float64(nan), 0, 0, 0, 0]", "[np.float64(zero), 0, 0, 0, 0, 0]",
                "[np.float64(0.1)]"):
        with pytest.raises(RuntimeError, match="finite|numbers|6 joints"):
            bpy.ops.animtools.dh_set_joints(values=bad)
    assert np.array_equal(joint_channels(ob), before)


def test_set_joint_values_takes_a_sequence(core, addon_package):
    dh_pose = importlib.import_module(f"{addon_package}.operators.kinematics.dh_pose")
    errors = importlib.import_module(f"{addon_package}.operators._common")
    ob = build("stanford")
    chain = core.kinematics.PRESETS["stanford"]
    rng = np.random.default_rng(6)
    q = random_q(chain, rng)
    dh_pose.set_joint_values(ob, q)
    np.testing.assert_allclose(joint_channels(ob), q, rtol=1e-6, atol=1e-7)
    tool, expected = tool_world(ob), np.array(ob.matrix_world) @ chain.tool_pose(q)
    np.testing.assert_allclose(tool[:3, 3], expected[:3, 3], atol=1e-5)  # bone y is the tool's z
    np.testing.assert_allclose(tool[:3, 1], expected[:3, 2], atol=1e-5)
    keyed = random_q(chain, rng).astype(np.float32)
    dh_pose.set_joint_values(ob.name, list(keyed), keyframe=True, frame=7)
    bpy.context.scene.frame_set(7)
    np.testing.assert_allclose(joint_channels(ob), keyed, rtol=1e-6)
    before = joint_channels(ob)
    beyond = q.copy()
    beyond[2] = chain.upper[2] + 1.0  # the prismatic joint's limit
    for bad, match in ((q[:3], "6 joints; got 3"), (beyond, "limits"), (np.full(6, np.nan), "finite"),
                       (["0.1"] * 6, "numbers"), (np.zeros((2, 3)), "flat"), (42, "flat")):
        with pytest.raises(errors.OperatorInputError, match=match):
            dh_pose.set_joint_values(ob, bad)
    with pytest.raises(errors.OperatorInputError, match="No object named 'Nobody'"):
        dh_pose.set_joint_values("Nobody", q)
    assert np.array_equal(joint_channels(ob), before)


def make_target(name, matrix):
    import mathutils

    target = bpy.data.objects.new(name, None)
    bpy.context.scene.collection.objects.link(target)
    target.matrix_world = mathutils.Matrix(np.asarray(matrix).tolist())
    return target


@pytest.mark.parametrize("preset", ["puma560", "panda"])
def test_solve_ik_reaches_a_reachable_pose(core, preset):
    ob = build(preset)
    ob.location = (0.5, -0.2, 0.1)
    ob.rotation_euler = (0.0, 0.0, 0.7)
    bpy.context.view_layer.update()
    chain = core.kinematics.PRESETS[preset]
    goal = np.array(ob.matrix_world) @ chain.tool_pose(random_q(chain, np.random.default_rng(3)))
    make_target("Goal", goal)
    bpy.context.view_layer.objects.active = ob
    assert bpy.ops.animtools.dh_solve_ik(target="Goal") == {'FINISHED'}
    reached = tool_world(ob)
    np.testing.assert_allclose(reached[:3, 3], goal[:3, 3], atol=1e-5)
    # Bone y is the tool's z; bone x is the tool's x.
    np.testing.assert_allclose(reached[:3, 1], goal[:3, 2], atol=1e-5)
    np.testing.assert_allclose(reached[:3, 0], goal[:3, 0], atol=1e-5)


def test_solve_ik_position_only(core):
    ob = build("puma560")
    make_target("Point", np.array([[1, 0, 0, 0.3], [0, 1, 0, 0.2], [0, 0, 1, 0.5], [0, 0, 0, 1.0]]))
    bpy.context.view_layer.objects.active = ob
    assert bpy.ops.animtools.dh_solve_ik(target="Point", orientation=False) == {'FINISHED'}
    np.testing.assert_allclose(tool_world(ob)[:3, 3], [0.3, 0.2, 0.5], atol=1e-5)


def test_unreachable_and_self_targets_change_nothing(core):
    ob = build("puma560")
    make_target("Far", np.array([[1, 0, 0, 5.0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]))
    bpy.context.view_layer.objects.active = ob
    before = pose_matrices(ob)
    with pytest.raises(RuntimeError, match="out of reach"):
        bpy.ops.animtools.dh_solve_ik(target="Far", restarts=3)
    with pytest.raises(RuntimeError, match="another object"):
        bpy.ops.animtools.dh_solve_ik(target=ob.name)
    with pytest.raises(RuntimeError, match="No object named"):
        bpy.ops.animtools.dh_solve_ik(target="Ghost")
    # Values a hard limit would have clamped silently are refused by the core.
    make_target("Near", np.array([[1, 0, 0, 0.3], [0, 1, 0, 0.2], [0, 0, 1, 0.5], [0, 0, 0, 1.0]]))
    for settings, message in ((dict(restarts=20_000), "restarts must be a whole number from 0 to 10000"),
                              (dict(tolerance=-1e-5), "tolerance must be positive"),
                              (dict(angle_tolerance=float("inf")), "orientation_tolerance must be positive")):
        with pytest.raises(RuntimeError, match=message):
            bpy.ops.animtools.dh_solve_ik(target="Near", **settings)
    np.testing.assert_array_equal(pose_matrices(ob), before)


def test_bake_ik_follows_an_animated_target_and_reports_unreachable_frames(core, addon_package):
    ob = build("puma560")
    chain = core.kinematics.PRESETS["puma560"]
    rng = np.random.default_rng(8)
    start = random_q(chain, rng)
    target = make_target("Mover", chain.tool_pose(start))
    poses = {}
    for frame in range(1, 11):
        # A smooth reachable path: the tool pose along a straight line in joint space.
        q = start + (frame - 1) * 0.03
        poses[frame] = chain.tool_pose(chain.clamp(q))
        import mathutils

        target.matrix_world = mathutils.Matrix(poses[frame].tolist())
        target.keyframe_insert("location", frame=frame)
        target.keyframe_insert("rotation_euler", frame=frame)
    target.location = (5.0, 0.0, 0.0)
    target.keyframe_insert("location", frame=12)
    bpy.context.view_layer.objects.active = ob
    assert bpy.ops.animtools.dh_solve_ik(target="Mover", bake=True, frame_start=1, frame_end=12,
                                         orientation=False, restarts=2) == {'FINISHED'}
    for frame in (1, 5, 10):
        bpy.context.scene.frame_set(frame)
        target_world = np.array(bpy.data.objects["Mover"].matrix_world)
        np.testing.assert_allclose(tool_world(ob)[:3, 3], target_world[:3, 3], atol=1e-4)
    compat = importlib.import_module(f"{addon_package}.operators.compat")
    curves = list(compat.fcurves(ob))
    assert len(curves) == chain.n
    keyed = {round(p.co[0]) for fc in curves for p in fc.keyframe_points}
    assert 12 not in keyed and {1, 10} <= keyed


def test_a_cancelled_ik_bake_keys_nothing_and_leaves_the_frame(addon_package):
    common = importlib.import_module(f"{addon_package}.operators._common")
    ob = build("puma560")
    make_target("Goal", np.array([[1, 0, 0, 0.3], [0, 1, 0, 0.2], [0, 0, 1, 0.5], [0, 0, 0, 1.0]]))
    bpy.context.view_layer.objects.active = ob
    bpy.context.scene.frame_set(3)
    before = pose_matrices(ob)
    common.request_cancel()  # what a batch run's Ctrl-C does
    try:
        with pytest.raises(RuntimeError, match="Cancelled; nothing was changed"):
            bpy.ops.animtools.dh_solve_ik(target="Goal", bake=True, frame_start=1, frame_end=20, orientation=False)
    finally:
        common._cancel_requested.clear()
    assert ob.animation_data is None or ob.animation_data.action is None
    assert bpy.context.scene.frame_current == 3
    np.testing.assert_array_equal(pose_matrices(ob), before)




def test_from_axes_turns_about_the_empties_z_axes(core, make_empty):
    chain = core.kinematics.PRESETS["puma560"]
    points, directions = core.kinematics.joint_axes(chain)
    import mathutils

    for i, (point, direction) in enumerate(zip(points, directions)):
        rotation = mathutils.Vector(direction.tolist()).to_track_quat('Z', 'Y').to_euler()
        make_empty(f"Axis{i}", location=tuple(point), rotation=tuple(rotation))
    make_empty("Hand", location=tuple(chain.tool_pose(np.zeros(6))[:3, 3]))
    bpy.context.view_layer.update()
    assert bpy.ops.animtools.dh_from_axes(objects=",".join(f"Axis{i}" for i in range(6)), tool="Hand") == {'FINISHED'}
    ob = bpy.context.active_object
    assert [row.name for row in ob.animtools_dh.joints] == [f"Axis{i}" for i in range(6)]
    q = random_q(chain, np.random.default_rng(4))
    set_joints(q)
    built = chain_of(core, ob)
    got_points, got_directions = core.kinematics.joint_axes(built, q)
    want_points, want_directions = core.kinematics.joint_axes(chain, q)
    np.testing.assert_allclose(got_directions, want_directions, atol=1e-6)
    # Same lines: the offset between the points lies along the axis.
    offsets = got_points - want_points
    np.testing.assert_allclose(np.cross(offsets, want_directions), 0.0, atol=1e-6)
    np.testing.assert_allclose(tool_world(ob)[:3, 3], chain.tool_pose(q)[:3, 3], atol=1e-5)


def test_from_axes_refuses_bad_types_and_no_axes(make_empty):
    make_empty("Only")
    with pytest.raises(RuntimeError, match="one letter R"):
        bpy.ops.animtools.dh_from_axes(objects="Only", types="RX")
    bpy.data.objects.remove(bpy.data.objects["Only"])
    with pytest.raises(RuntimeError, match="Select \\(or name\\) the empties"):
        bpy.ops.animtools.dh_from_axes()
    assert not bpy.data.armatures


def joint_curves(ob):
    compat = importlib.import_module(f"{type(ob.animtools_dh).__module__.split('.operators.')[0]}.operators.compat")
    return list(compat.fcurves(ob))


def rig_state(ob):
    """Bones, their rest frames and parents, the joint F-curves and the table, as plain values."""
    bones = [(b.name, b.parent.name if b.parent else None, tuple(map(tuple, b.matrix_local))) for b in ob.data.bones]
    curves = sorted((fc.data_path, fc.array_index, tuple(tuple(p.co) for p in fc.keyframe_points))
                    for fc in joint_curves(ob))
    rows = [(row.name, row.bone, row.a) for row in ob.animtools_dh.joints]
    return bones, curves, rows, ob.animtools_dh.tool_bone, sorted(bpy.data.objects.keys())


def keyed_puma(core):
    ob = build("puma560")
    chain = core.kinematics.PRESETS["puma560"]
    rng = np.random.default_rng(2)
    for frame in (1, 10):
        bpy.context.scene.frame_set(frame)
        assert bpy.ops.animtools.dh_set_joints(values=str(list(random_q(chain, rng))), keyframe=True) == {'FINISHED'}
    return ob


@pytest.mark.parametrize("names, message", [
    ({1: "Ж" * 40}, "joint 2, 'ЖЖ.*80 bytes long in UTF-8; Blender keeps at most 63"),
    ({1: "x" * 64}, "joint 2, 'x+', is 64 bytes"),
    ({1: "x" * 63 + "a", 2: "x" * 63 + "b"}, "joint 2"),
    ({1: "y" * 63, 2: "y" * 63}, "Joints 2 and 3 are both named 'y+'"),
    ({1: "joint3"}, "Joints 2 and 3 are both named 'joint3'"),
    ({1: " elbow", 2: "elbow "}, "Joints 2 and 3 are both named 'elbow'"),
])
def test_a_rename_blender_cannot_hold_is_refused_and_changes_nothing(core, names, message):
    ob = keyed_puma(core)
    for index, name in names.items():
        ob.animtools_dh.joints[index].name = name
    before = rig_state(ob)
    assert len(before[1]) == 6  # one keyed F-curve per joint
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.animtools.dh_build_armature()
    assert rig_state(ob) == before
    # Once the name is fixed the bone, and its animation, follow it.
    for index in names:
        ob.animtools_dh.joints[index].name = f"fixed{index}"
    assert bpy.ops.animtools.dh_build_armature() == {'FINISHED'}
    ob = bpy.data.objects[ob.name]
    paths = {fc.data_path for fc in joint_curves(ob)}
    assert {f'pose.bones["fixed{index}"].rotation_euler' for index in names} <= paths
    assert len(ob.data.bones) == 7 and not any("." in b.name for b in ob.data.bones)


def test_names_at_the_byte_limit_build(core):
    ob = keyed_puma(core)
    ob.animtools_dh.joints[1].name = "x" * 63
    ob.animtools_dh.joints[2].name = "Ж" * 31  # 62 bytes
    assert bpy.ops.animtools.dh_build_armature() == {'FINISHED'}
    ob = bpy.data.objects[ob.name]
    assert [row.bone for row in ob.animtools_dh.joints][1:3] == ["x" * 63, "Ж" * 31]
    assert {"x" * 63, "Ж" * 31} <= set(ob.data.bones.keys())


def test_a_joint_named_tool_moves_the_tool_bone_aside(core):
    ob = build("planar_3r")
    ob.animtools_dh.joints[0].name = "tool"
    assert bpy.ops.animtools.dh_build_armature() == {'FINISHED'}
    ob = bpy.data.objects[ob.name]
    assert ob.animtools_dh.joints[0].bone == "tool" and ob.animtools_dh.tool_bone == "tool.001"


def test_rename_onto_a_bone_that_is_not_a_joint_is_refused(core):
    ob = keyed_puma(core)
    bpy.ops.object.mode_set(mode='EDIT')
    extra = ob.data.edit_bones.new("prop")
    extra.tail = (0.0, 0.0, 1.0)
    bpy.ops.object.mode_set(mode='OBJECT')
    ob.animtools_dh.joints[3].name = "prop"
    before = rig_state(ob)
    with pytest.raises(RuntimeError, match="'prop' already belongs to a bone that is not a DH joint"):
        bpy.ops.animtools.dh_build_armature()
    assert rig_state(ob) == before


def test_rebuild_keeps_other_bones_exactly(core):
    ob = build("ur5")
    bpy.ops.object.mode_set(mode='EDIT')
    extra = ob.data.edit_bones.new("prop")
    extra.head, extra.tail, extra.roll = (0.1, 0.2, 0.3), (0.4, -0.5, 1.1), 0.7
    extra.parent = ob.data.edit_bones["joint3"]
    bpy.ops.object.mode_set(mode='OBJECT')
    before = (tuple(ob.data.bones["prop"].head_local), tuple(ob.data.bones["prop"].tail_local),
              tuple(map(tuple, ob.data.bones["prop"].matrix_local)))
    ob.animtools_dh.joints[1].a = -0.3
    assert bpy.ops.animtools.dh_build_armature() == {'FINISHED'}
    ob = bpy.data.objects[ob.name]
    prop = ob.data.bones["prop"]
    assert (tuple(prop.head_local), tuple(prop.tail_local)) == before[:2]
    # Leaving edit mode recomputes every rest matrix from head, tail and roll in float32.
    np.testing.assert_allclose(np.array(prop.matrix_local), np.array(before[2]), atol=1e-6)
    assert prop.parent.name == "joint3"


def test_joint_add_picks_a_free_name():
    ob = build("planar_3r")
    dh = ob.animtools_dh
    dh.joints[0].name, dh.joints[1].name, dh.joints[2].name = "joint1", "joint4", "joint5"
    dh.active_index = 2
    assert bpy.ops.animtools.dh_joint_add() == {'FINISHED'}
    assert [row.name for row in dh.joints] == ["joint1", "joint4", "joint5", "joint6"]
    assert bpy.ops.animtools.dh_build_armature() == {'FINISHED'}


def test_export_refuses_a_table_it_could_not_import(tmp_path):
    ob = build("planar_3r")
    ob.animtools_dh.joints[2].name = ob.animtools_dh.joints[0].name
    path = tmp_path / "arm.json"
    with pytest.raises(RuntimeError, match="Joints 1 and 3 are both named"):
        bpy.ops.animtools.dh_export(filepath=str(path))
    assert not path.exists()
