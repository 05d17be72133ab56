"""Bone frames for DH armatures: joint frames carry the joint axes, bones point along links.

Oracles: forward kinematics (modified frames are its link frames), the
geometric Jacobian (whose angular columns are the joint axes), and rigid
transform invariants.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animtools import kinematics
from animtools.errors import InvalidInputError
from animtools.kinematics import PRESETS

PRESET_KEYS = sorted(PRESETS)


def random_q(chain, rng, shape=()):
    low = np.where(np.isfinite(chain.lower), chain.lower, -math.pi)
    high = np.where(np.isfinite(chain.upper), chain.upper, math.pi)
    return rng.uniform(low, high, shape + (chain.n,))


@pytest.mark.parametrize("key", PRESET_KEYS)
@pytest.mark.parametrize("convention", ["modified", "standard"])
def test_joint_frame_z_axes_are_the_jacobian_axes(key, convention):
    chain = PRESETS[key].converted(convention)
    q = random_q(chain, np.random.default_rng(1), (5,))
    frames = kinematics.joint_frames(chain, q)
    jacobian = chain.jacobian(q)
    tool = chain.tool_pose(q)[:, None, :3, 3]
    for i, joint in enumerate(chain.joints):
        z = frames[:, i, :3, 2]
        if joint.type == "revolute":
            np.testing.assert_allclose(z, jacobian[:, 3:, i], atol=1e-12)
            # The frame's origin is on the axis: z x (tool - origin) is the linear column.
            np.testing.assert_allclose(np.cross(z, tool[:, 0] - frames[:, i, :3, 3]), jacobian[:, :3, i], atol=1e-12)
        else:
            np.testing.assert_allclose(z, jacobian[:, :3, i], atol=1e-12)


@pytest.mark.parametrize("key", PRESET_KEYS)
def test_modified_joint_frames_are_the_link_frames(key):
    chain = PRESETS[key].converted("modified")
    q = random_q(chain, np.random.default_rng(2), (3,))
    np.testing.assert_array_equal(kinematics.joint_frames(chain, q), chain.forward(q)[:, 1:])


@pytest.mark.parametrize("key", PRESET_KEYS)
@pytest.mark.parametrize("convention", ["modified", "standard"])
def test_one_channel_moves_each_bone(key, convention):
    # Bone i posed = bone i at rest, re-parented, turned about (slid along) its own local z by q_i.
    chain = PRESETS[key].converted(convention)
    layout = kinematics.bone_layout(chain)
    q = random_q(chain, np.random.default_rng(3))
    posed = kinematics.posed_bones(chain, q, layout)
    rest = layout.rest
    parent_rest = np.concatenate((np.eye(4)[None], rest[:-1]))
    parent_posed = np.concatenate((np.eye(4)[None], posed[:-1]))
    for i, joint in enumerate(chain.joints):
        local = np.linalg.inv(parent_posed[i] @ np.linalg.inv(parent_rest[i]) @ rest[i]) @ posed[i]
        expected = np.eye(4)
        if joint.type == "revolute":
            c, s = math.cos(q[i]), math.sin(q[i])
            expected[:2, :2] = [[c, -s], [s, c]]
        else:
            expected[2, 3] = q[i]
        np.testing.assert_allclose(local, expected, atol=1e-9)
    # The tool bone never moves relative to the last joint bone.
    local = np.linalg.inv(posed[-2] @ np.linalg.inv(rest[-2]) @ rest[-1]) @ posed[-1]
    np.testing.assert_allclose(local, np.eye(4), atol=1e-9)


@pytest.mark.parametrize("key", PRESET_KEYS)
def test_bones_lie_across_their_axes_and_have_length(key):
    chain = PRESETS[key]
    layout = kinematics.bone_layout(chain)
    frames = kinematics.joint_frames(chain, np.zeros(chain.n))
    assert np.all(layout.lengths > 0)
    for i in range(chain.n):
        np.testing.assert_allclose(layout.rest[i, :3, 2], frames[i, :3, 2], atol=1e-12)
        np.testing.assert_allclose(layout.rest[i, :3, 3], frames[i, :3, 3], atol=1e-12)
        np.testing.assert_allclose(np.linalg.det(layout.rest[i, :3, :3]), 1.0, atol=1e-12)
    np.testing.assert_allclose(layout.rest[-1, :3, 1], chain.tool_pose(np.zeros(chain.n))[:3, 2], atol=1e-12)


def test_planar_arm_bones_are_its_links():
    chain = PRESETS["planar_3r"]
    layout = kinematics.bone_layout(chain)
    np.testing.assert_allclose(layout.lengths[:3], [1.0, 1.0, 1.0])
    np.testing.assert_allclose(layout.rest[:3, :3, 1], np.tile([1.0, 0.0, 0.0], (3, 1)), atol=1e-12)


def test_ball_joint_bones_get_the_minimum_length():
    chain = PRESETS["ball_and_socket"]
    layout = kinematics.bone_layout(chain)
    np.testing.assert_allclose(layout.lengths[[1, 2]], 0.25)
    assert kinematics.bone_layout(chain, minimum_length=0.5).lengths[1] == 0.5
    with pytest.raises(InvalidInputError, match="minimum_length"):
        kinematics.bone_layout(chain, minimum_length=0.0)


@settings(deadline=None, max_examples=40)
@given(st.floats(0.2, 5.0), st.floats(-math.pi, math.pi), st.lists(st.floats(-3, 3), min_size=3, max_size=3))
def test_target_in_base_is_rigid_and_relative(scale, angle, offset):
    c, s = math.cos(angle), math.sin(angle)
    armature = np.array([[c, -s, 0, offset[0]], [s, c, 0, offset[1]], [0, 0, 1, offset[2]], [0, 0, 0, 1.0]])
    target = np.diag([scale, scale, scale, 1.0])
    target[:3, 3] = [1.0, 2.0, 3.0]
    local = kinematics.target_in_base(armature, target)
    np.testing.assert_allclose(local[:3, :3] @ local[:3, :3].T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(armature[:3, :3] @ local[:3, 3] + armature[:3, 3], [1.0, 2.0, 3.0], atol=1e-12)
