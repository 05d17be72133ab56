"""Damped least squares inverse kinematics on the preset arms: reachable
random poses, joint limits, position-only mode, unreachable targets, bad input."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from animtools.errors import InvalidInputError
from animtools.inverse_kinematics import rotation_vector, solve_ik, solve_ik_many
from animtools.kinematics import PRESETS


def test_rotation_vector_matches_scipy_including_near_pi():
    rng = np.random.default_rng(3)
    for k in range(300):
        rv = rng.normal(size=3)
        angle = rng.uniform(0, math.pi) if k < 200 else math.pi * (1 - 10.0 ** -rng.uniform(1, 12))
        rv *= angle / np.linalg.norm(rv)
        got = rotation_vector(Rotation.from_rotvec(rv).as_matrix())
        np.testing.assert_allclose(got, rv, atol=1e-7)
    np.testing.assert_array_equal(rotation_vector(np.eye(3)), np.zeros(3))


@pytest.mark.parametrize("name", ["puma560", "ur5", "panda"])
def test_random_reachable_poses(name):
    chain = PRESETS[name]
    rng = np.random.default_rng(2024)
    count, reached = 30, 0
    for _ in range(count):
        target = chain.tool_pose(rng.uniform(chain.lower, chain.upper))
        result = solve_ik(chain, target, q0=np.zeros(chain.n))
        # Limits hold on every result, successful or not.
        assert chain.within_limits(result.q)
        if result.success:
            assert np.abs(chain.tool_pose(result.q) - target).max() < 1e-6
            assert result.position_error <= 1e-9 and result.orientation_error <= 1e-9
            reached += 1
    assert reached >= math.ceil(0.97 * count)


def test_starting_at_the_answer_needs_no_restart():
    chain = PRESETS["puma560"]
    q = np.array([0.3, 0.5, -0.4, 0.2, 0.6, -0.1])
    target = chain.tool_pose(q)
    result = solve_ik(chain, target, q0=q + 0.01)
    assert result.success and result.restarts == 0
    assert result.iterations < 10


def test_deterministic_for_a_seed():
    chain = PRESETS["panda"]
    target = chain.tool_pose(np.array([0.5, -0.3, 0.2, -1.5, 0.1, 1.8, 0.4]))
    a = solve_ik(chain, target, seed=7)
    b = solve_ik(chain, target, seed=7)
    np.testing.assert_array_equal(a.q, b.q)
    assert (a.iterations, a.restarts, a.success) == (b.iterations, b.restarts, b.success)


def test_position_only_planar_closed_form():
    chain = PRESETS["planar_3r"]
    # Closed form for unit links: hand at the end of angles 0.3, 0.7, 0.5 cumulated.
    angles = np.cumsum([0.3, 0.4, -0.2])
    point = np.array([np.cos(angles).sum(), np.sin(angles).sum(), 0.0])
    target = np.eye(4)
    target[:3, 3] = point
    result = solve_ik(chain, target, orientation=False)
    assert result.success
    assert result.orientation_error == 0.0
    np.testing.assert_allclose(chain.tool_pose(result.q)[:3, 3], point, atol=1e-9)
    # The orientation of the target is ignored: a rotated target is reached too.
    target[:3, :3] = Rotation.from_rotvec([0.4, -1.0, 0.2]).as_matrix()
    assert solve_ik(chain, target, orientation=False).success


def test_unreachable_target_reports_failure():
    chain = PRESETS["puma560"]
    target = np.eye(4)
    target[:3, 3] = (5.0, 5.0, 5.0)
    result = solve_ik(chain, target, restarts=10)
    assert not result.success
    assert result.position_error > 1.0
    assert result.restarts == 10
    assert chain.within_limits(result.q)
    # Reach is under 1 m, so the best effort points at the target and
    # the residual is the distance beyond the reach.
    assert result.position_error == pytest.approx(
        np.linalg.norm(target[:3, 3] - chain.tool_pose(result.q)[:3, 3]))


def test_solve_many_warm_starts_along_a_path():
    chain = PRESETS["ur5"]
    qs = np.linspace([0.1, -1.0, 1.2, -0.5, 0.8, 0.2], [0.5, -0.7, 1.0, -0.2, 1.1, 0.6], 6)
    results = solve_ik_many(chain, chain.tool_pose(qs), q0=qs[0])
    assert all(r.success for r in results)
    assert all(r.restarts == 0 for r in results)


@pytest.mark.parametrize("target", [
    np.eye(3),
    np.full((4, 4), np.nan),
    np.zeros((2, 4, 4)),
    np.diag([2.0, 1.0, 1.0, 1.0]),  # not a rotation
])
def test_bad_target_raises(target):
    with pytest.raises(InvalidInputError):
        solve_ik(PRESETS["puma560"], target)


def test_bad_options_raise():
    chain, target = PRESETS["puma560"], np.eye(4)
    with pytest.raises(InvalidInputError):
        solve_ik(chain, target, q0=np.zeros(5))
    with pytest.raises(InvalidInputError):
        solve_ik(chain, target, q0=[np.nan] * 6)
    with pytest.raises(InvalidInputError):
        solve_ik(chain, target, tolerance=0.0)
    with pytest.raises(InvalidInputError):
        solve_ik(chain, target, restarts=-1)
    with pytest.raises(InvalidInputError):
        solve_ik(chain, target, max_iterations=0)
    with pytest.raises(InvalidInputError):
        solve_ik("puma560", target)
