"""Damped least squares inverse kinematics on the preset arms: reachable
random poses, joint limits, position-only mode, unreachable targets, bad input."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from animtools.errors import InvalidInputError
from animtools.kinematics import rotation_vector, solve_ik, solve_ik_many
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


# --- the batched search ---------------------------------------------------------

def _sample(chain, rng):
    low = np.where(np.isfinite(chain.lower), chain.lower, -math.pi)
    high = np.where(np.isfinite(chain.upper), chain.upper, math.pi)
    return rng.uniform(low, high)


@pytest.mark.parametrize("convention", ["modified", "standard"])
@pytest.mark.parametrize("name", sorted(PRESETS))
def test_batch_converges_on_every_preset_in_both_conventions(name, convention):
    chain = PRESETS[name].converted(convention)
    rng = np.random.default_rng(11)
    for orientation in (True, False):
        for _ in range(8):
            target = chain.tool_pose(_sample(chain, rng))
            result = solve_ik(chain, target, orientation=orientation)
            assert result.success
            assert chain.within_limits(result.q)
            assert result.position_error <= 1e-9
            np.testing.assert_allclose(chain.tool_pose(result.q)[:3, 3], target[:3, 3], atol=1e-9)
            if orientation:
                assert result.orientation_error <= 1e-9
            else:
                assert result.orientation_error == 0.0


def test_stacked_kinematics_match_the_chain():
    from animtools.kinematics._inverse import _StackedKinematics

    base = PRESETS["puma560"].tool_pose(np.full(6, 0.3))
    tool = PRESETS["puma560"].tool_pose(np.full(6, -0.2))
    rng = np.random.default_rng(4)
    for preset in PRESETS.values():
        for convention in ("modified", "standard"):
            chain = preset.converted(convention).replace(base=base, tool=tool)
            q = np.array([_sample(chain, rng) for _ in range(5)])
            pose, jacobian = _StackedKinematics(chain).evaluate(q)
            np.testing.assert_allclose(pose, chain.tool_pose(q), atol=1e-12)
            np.testing.assert_allclose(jacobian, chain.jacobian(q), atol=1e-12)


@pytest.mark.parametrize("name", ["puma560", "panda", "stanford"])
def test_warm_start_keeps_its_solution(name):
    # q0 is the first member of the first batch: a warm start near a
    # solution returns that solution, not another branch found at random.
    chain = PRESETS[name]
    rng = np.random.default_rng(9)
    for _ in range(10):
        q = chain.clamp(_sample(chain, rng))
        q0 = chain.clamp(q + rng.normal(0.0, 0.01, chain.n))
        result = solve_ik(chain, chain.tool_pose(q), q0=q0)
        assert result.success and result.restarts == 0
        # 6 joints: the same isolated solution; the 7-joint Panda has a
        # self-motion manifold, so a nearby point of it.
        assert np.abs(result.q - q).max() < (1e-6 if chain.n == 6 else 0.05)


def test_start_at_the_solution_returns_it_unchanged():
    chain = PRESETS["ur5"]
    q = np.array([0.1, -1.0, 1.2, -0.5, 0.8, 0.2])
    result = solve_ik(chain, chain.tool_pose(q), q0=q, tolerance=1e-6, orientation_tolerance=1e-6)
    assert result.success and result.iterations == 0 and result.restarts == 0
    np.testing.assert_array_equal(result.q, q)


def test_seed_decides_the_random_starts():
    chain = PRESETS["puma560"]
    # A bad q0 (pinned at limits) makes the result depend on the random starts.
    q0 = chain.lower.copy()
    targets = chain.tool_pose(np.random.default_rng(21).uniform(chain.lower, chain.upper, (5, 6)))
    for target in targets:
        a = solve_ik(chain, target, q0=q0, seed=3)
        b = solve_ik(chain, target, q0=q0, seed=3)
        np.testing.assert_array_equal(a.q, b.q)
        assert a == b._replace(q=a.q)
    results = [solve_ik(chain, targets[0], q0=q0, seed=s) for s in range(6)]
    assert all(r.success for r in results)
    assert len({r.q.round(6).tobytes() for r in results}) > 1


def test_restarts_zero_runs_q0_alone():
    chain = PRESETS["puma560"]
    target = np.eye(4)
    target[:3, 3] = (5.0, 5.0, 5.0)
    result = solve_ik(chain, target, restarts=0)
    assert not result.success and result.restarts == 0
    assert result.iterations <= 20 * 9  # one descent: at most max_iterations accepted steps


def test_tight_limits_are_respected():
    # Limits narrower than the joint motion the target would need: every
    # result (reached or not) stays inside them.
    chain = PRESETS["panda"]
    joints = tuple(j.replace(min=max(j.min, -0.3), max=min(j.max, 0.3)) if j.min < 0.3 and j.max > -0.3 else j
                   for j in chain.joints)
    tight = chain.replace(joints=joints)
    rng = np.random.default_rng(6)
    for _ in range(5):
        target = chain.tool_pose(rng.uniform(chain.lower, chain.upper))
        result = solve_ik(tight, target, restarts=20)
        assert tight.within_limits(result.q)
        assert result.success == (result.position_error <= 1e-9 and result.orientation_error <= 1e-9)


def test_unbounded_limits():
    chain = PRESETS["planar_3r"]
    assert not np.isfinite(chain.lower).any()
    q = np.array([2.5, -2.0, 3.0])
    result = solve_ik(chain, chain.tool_pose(q))
    assert result.success
    np.testing.assert_allclose(chain.tool_pose(result.q), chain.tool_pose(q), atol=1e-9)


def test_unreachable_returns_the_best_residual():
    # Unit planar 3R arm, reach 3: the closest a point at distance 4 can be
    # reached is 1, with the arm stretched towards it.
    chain = PRESETS["planar_3r"]
    target = np.eye(4)
    target[:3, 3] = (4.0 / math.sqrt(2.0), 4.0 / math.sqrt(2.0), 0.0)
    result = solve_ik(chain, target, orientation=False, restarts=15)
    assert not result.success and result.restarts == 15
    assert result.position_error == pytest.approx(1.0, abs=1e-6)
    assert result.position_error == pytest.approx(np.linalg.norm(target[:3, 3] - chain.tool_pose(result.q)[:3, 3]))
