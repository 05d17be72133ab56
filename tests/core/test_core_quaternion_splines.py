"""Tests of animtools.quaternion_splines: Kochanek-Bartels (TCB) rotation splines.

Oracles:

* scipy's Rotation for log/exp (``rotvec = 2 log q``) and for building
  Catmull-Rom control points and de Casteljau slerps independently;
  scipy stores quaternions scalar-LAST (x, y, z, w), animtools scalar-first,
  so every crossing goes through ``to_scipy`` / ``from_scipy``;
* the scalar Kochanek-Bartels curve of Eq. B.88 as a closed-form cubic
  Hermite, written out here: on rotations about one fixed axis the
  quaternion spline must be the rotation by the scalar spline of the angles;
* one-sided finite differences of the rotation for the angular velocity
  at the keys (finite differences are fine in a test, not in the module).
"""


import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation, Slerp

from animtools.maths import quaternions as Q
from animtools.errors import DegenerateGeometryError, InvalidInputError
from animtools.curves import QuaternionTCB, exp, log

SETTINGS = settings(deadline=None, max_examples=100)


def to_scipy(q):
    return np.asarray(q, dtype=float)[..., [1, 2, 3, 0]]


def from_scipy(xyzw):
    return np.asarray(xyzw, dtype=float)[..., [3, 0, 1, 2]]


def rot(q):
    return Rotation.from_quat(to_scipy(q))


def rotation_error(q1, q2):
    """Largest component error between q1 and q2 up to the sign of q (Eq. B.58)."""
    q1, q2 = np.asarray(q1), np.asarray(q2)
    return float(np.max(np.minimum(np.max(np.abs(q1 - q2), axis=-1), np.max(np.abs(q1 + q2), axis=-1))))


def about_axis(axis, theta):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    theta = np.asarray(theta, dtype=float)[..., None]
    return np.concatenate((np.cos(theta / 2), np.sin(theta / 2) * axis), axis=-1)


def random_keys(n, seed, step=1.0):
    """Unit keys whose consecutive rotations differ by at most ``step`` rad."""
    rng = np.random.default_rng(seed)
    rotations = [Rotation.random(random_state=rng)]
    for _ in range(n - 1):
        direction = rng.normal(size=3)
        direction *= rng.uniform(0.1, step) / np.linalg.norm(direction)
        rotations.append(rotations[-1] * Rotation.from_rotvec(direction))
    return from_scipy(Rotation.concatenate(rotations).as_quat())


def random_times(n, seed, low=0.3, high=2.5):
    rng = np.random.default_rng(seed)
    return rng.uniform(-2.0, 2.0) + np.concatenate(([0.0], np.cumsum(rng.uniform(low, high, n - 1))))


def chord(q1, q2):
    """log(q1^-1 q2) through scipy: half the relative rotation vector."""
    return (rot(q1).inv() * rot(q2)).as_rotvec() / 2.0


# --- scalar Kochanek-Bartels oracle (Eq. B.88, Hermite form) --------------------

def scalar_tangents(times, p, tension, continuity, bias, rule, end):
    """Outgoing and incoming tangents per segment (per unit u) of Eq. B.88."""
    n = len(p)
    outgoing, incoming = np.empty(n - 1), np.empty(n - 1)
    for i in range(n):
        if i > 0:
            d_prev, n_prev = p[i] - p[i - 1], times[i] - times[i - 1]
        elif end == "chord":
            d_prev, n_prev = p[1] - p[0], times[1] - times[0]
        else:
            d_prev, n_prev = p[-1] - p[-2], times[-1] - times[-2]
        if i < n - 1:
            d_next, n_next = p[i + 1] - p[i], times[i + 1] - times[i]
        elif end == "chord":
            d_next, n_next = p[-1] - p[-2], times[-1] - times[-2]
        else:
            d_next, n_next = p[1] - p[0], times[1] - times[0]
        # A closed loop's last key is its first; an open curve's end keys
        # keep the bare chord (their parameters are ignored).
        k = 0 if (end == "closed" and i == n - 1) else i
        t, c, b = tension[k], continuity[k], bias[k]
        if end == "chord" and i in (0, n - 1):
            t = c = b = 0.0
        right = (1 - t) * (1 + c) * (1 + b) / 2 * d_prev + (1 - t) * (1 - c) * (1 - b) / 2 * d_next
        left = (1 - t) * (1 - c) * (1 + b) / 2 * d_prev + (1 - t) * (1 + c) * (1 - b) / 2 * d_next
        if rule == "time_adjusted":
            right *= 2 * n_next / (n_prev + n_next)
            left *= 2 * n_prev / (n_prev + n_next)
        if i < n - 1:
            outgoing[i] = right
        if i > 0:
            incoming[i - 1] = left
    return outgoing, incoming


def scalar_kb(times, p, tension, continuity, bias, rule, end, query, derivative=False):
    """Cubic Hermite per segment (Eq. B.74 basis), or its time derivative."""
    outgoing, incoming = scalar_tangents(times, p, tension, continuity, bias, rule, end)
    values = []
    for t in np.atleast_1d(query):
        t = min(max(t, times[0]), times[-1])
        i = min(int(np.searchsorted(times, t, side="right")) - 1, len(p) - 2)
        width = times[i + 1] - times[i]
        u = (t - times[i]) / width
        if derivative:
            h00, h10 = (6 * u**2 - 6 * u) / width, (3 * u**2 - 4 * u + 1) / width
            h01, h11 = (-6 * u**2 + 6 * u) / width, (3 * u**2 - 2 * u) / width
        else:
            h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
            h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
        values.append(h00 * p[i] + h10 * outgoing[i] + h01 * p[i + 1] + h11 * incoming[i])
    return np.array(values)


unit_axes = arrays(np.float64, 3, elements=st.floats(-1.0, 1.0)).filter(lambda a: np.linalg.norm(a) > 0.1)
parameter = st.floats(-1.0, 1.0)


def draw_parameters(data, n):
    return [np.array(data.draw(st.lists(parameter, min_size=n, max_size=n))) for _ in range(3)]


# --- log and exp ----------------------------------------------------------------

def test_exp_log_identity_and_half_turn():
    np.testing.assert_array_equal(exp([0.0, 0.0, 0.0]), [1.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(log([1.0, 0.0, 0.0, 0.0]), [0.0, 0.0, 0.0])
    # [cos a, sin a n] with a = pi/2: a rotation by pi, log = (pi/2) n.
    np.testing.assert_allclose(log([0.0, 0.0, 0.6, 0.8]), [0.0, 0.6 * np.pi / 2, 0.8 * np.pi / 2], atol=1e-15)
    np.testing.assert_allclose(exp([0.0, 0.0, np.pi / 2]), [0.0, 0.0, 0.0, 1.0], atol=1e-16)


@SETTINGS
@given(arrays(np.float64, 3, elements=st.floats(-0.9, 0.9)))
def test_log_inverts_exp(v):
    assume(np.linalg.norm(v) < np.pi / 2 - 1e-3)
    np.testing.assert_allclose(log(exp(v)), v, rtol=0, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(exp(v)), 1.0, rtol=0, atol=1e-15)


@SETTINGS
@given(arrays(np.float64, 4, elements=st.floats(-1.0, 1.0)).filter(lambda q: np.linalg.norm(q) > 0.1),
       st.floats(1e-3, 1e3))
def test_exp_inverts_log_up_to_sign_and_scale(q, scale):
    unit = q / np.linalg.norm(q)
    expected = unit if unit[0] >= 0 else -unit
    np.testing.assert_allclose(exp(log(q * scale)), expected, rtol=0, atol=1e-14)


def test_log_matches_scipy_rotvec_and_exp_matches_from_rotvec():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(200, 4))  # half of them with w < 0
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    rotvec = Rotation.from_quat(to_scipy(q)).as_rotvec()
    np.testing.assert_allclose(2.0 * log(q), rotvec, rtol=0, atol=1e-14)
    v = rng.normal(size=(200, 3))
    expected = from_scipy(Rotation.from_rotvec(2.0 * v).as_quat())
    assert rotation_error(exp(v), expected) < 1e-14
    # Below a half turn in rotvec terms the representatives agree exactly (w > 0).
    small = v / np.linalg.norm(v, axis=-1, keepdims=True) * rng.uniform(0, 1.5, (200, 1))
    np.testing.assert_allclose(exp(small), from_scipy(Rotation.from_rotvec(2.0 * small).as_quat()),
                               rtol=0, atol=1e-15)


def test_exp_and_log_near_zero_angle_keep_relative_precision():
    n = np.array([2.0, -3.0, 6.0]) / 7.0
    for a in (1e-5, 1e-9, 1e-13, 1e-200):
        q = np.concatenate(([np.cos(a)], np.sin(a) * n))
        np.testing.assert_allclose(log(q), a * n, rtol=1e-15, atol=0)
        np.testing.assert_allclose(exp(a * n)[1:], np.sin(a) * n, rtol=1e-15, atol=0)
        assert exp(a * n)[0] == np.cos(a)


def test_log_and_exp_broadcast_and_reject_bad_input():
    v = np.random.default_rng(3).normal(size=(2, 5, 3)) * 0.3
    assert exp(v).shape == (2, 5, 4)
    assert log(exp(v)).shape == (2, 5, 3)
    with pytest.raises(DegenerateGeometryError, match="zero length"):
        log([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match="NaN"):
        log([np.nan, 0.0, 0.0, 1.0])
    with pytest.raises(InvalidInputError, match="NaN"):
        exp([np.nan, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match=r"trailing shape \(3\)"):
        exp([0.0, 0.0, 0.0, 0.0])


# --- interpolation: keys, unit output, clamping, shapes --------------------------

@pytest.mark.parametrize("end", ["chord", "closed"])
def test_curve_passes_through_every_key_and_is_unit(end):
    n = 7
    keys = random_keys(n, 11) * np.random.default_rng(1).uniform(0.5, 3.0, (n, 1))  # non-unit input
    if end == "closed":
        keys[-1] = -keys[0] * 2.0
    times = random_times(n, 12)
    rng = np.random.default_rng(13)
    tension, continuity, bias = (rng.uniform(-0.9, 0.9, n) for _ in range(3))
    spline = QuaternionTCB(times, keys, tension, continuity, bias, end=end)
    unit_keys = keys / np.linalg.norm(keys, axis=-1, keepdims=True)
    at_keys = spline.evaluate(times)
    assert rotation_error(at_keys, unit_keys) <= 1e-15
    np.testing.assert_allclose(at_keys, spline.keys, rtol=0, atol=1e-15)
    samples = spline.evaluate(np.linspace(times[0], times[-1], 5001))
    np.testing.assert_allclose(np.linalg.norm(samples, axis=-1), 1.0, rtol=0, atol=4.5e-16)
    # The path of quaternions never jumps to the other sheet (q to -q).
    assert np.min(np.sum(samples[1:] * samples[:-1], axis=-1)) > 0.99


def test_times_outside_the_keys_clamp_and_shapes_follow_t():
    keys, times = random_keys(4, 21), random_times(4, 22)
    spline = QuaternionTCB(times, keys, tension=0.3)
    np.testing.assert_allclose(spline.evaluate([times[0] - 10.0, times[0] - 1e-9]), [spline.keys[0]] * 2,
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(spline.evaluate(times[-1] + 3.0), spline.keys[-1], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(spline.angular_velocity([times[0] - 1.0, times[-1] + 1.0]), np.zeros((2, 3)))
    assert spline.evaluate(times[1]).shape == (4,)
    grid = np.linspace(times[0], times[-1], 6).reshape(2, 3)
    assert spline.evaluate(grid).shape == (2, 3, 4)
    assert spline.angular_velocity(grid).shape == (2, 3, 3)
    np.testing.assert_array_equal(spline.evaluate(grid)[1, 2], spline.evaluate(grid[1, 2]))
    assert spline(times[2]).shape == (4,)
    assert spline.control_points.shape == (3, 4, 4)
    with pytest.raises(ValueError):
        spline.control_points[0, 0, 0] = 2.0


def test_tension_one_is_slerp_with_smoothstep_timing():
    # Zero tangents at both interior keys of a segment put a_i = q_i and
    # b_{i+1} = q_{i+1}: all four control points lie on one great arc, so the
    # curve is slerp at 3u^2 - 2u^3.  (End keys keep their chords.)
    keys = random_keys(6, 31, step=2.8)
    keys[2] *= -1.0  # the short arc must still be taken
    times = random_times(6, 32)
    spline = QuaternionTCB(times, keys, tension=1.0)
    np.testing.assert_array_equal(spline.tangents_out[1:], 0.0)
    np.testing.assert_array_equal(spline.tangents_in[:-1], 0.0)
    query = np.linspace(times[1], times[4], 301)
    i = np.clip(np.searchsorted(times, query, side="right") - 1, 1, 3)
    u = (query - times[i]) / (times[i + 1] - times[i])
    expected = Q.slerp(keys[i], keys[i + 1], 3 * u**2 - 2 * u**3)
    assert rotation_error(spline.evaluate(query), expected) < 1e-14


# --- strong oracle: one fixed axis is the scalar spline of the angles -------------

@SETTINGS
@given(st.data())
def test_one_axis_keys_follow_scalar_kochanek_bartels(data):
    n = data.draw(st.integers(2, 7))
    axis = data.draw(unit_axes)
    steps = np.array(data.draw(st.lists(st.floats(0.2, 3.0), min_size=n - 1, max_size=n - 1)))
    times = data.draw(st.floats(-5.0, 5.0)) + np.concatenate(([0.0], np.cumsum(steps)))
    increments = data.draw(st.lists(st.floats(-0.8, 0.8), min_size=n - 1, max_size=n - 1))
    theta = data.draw(st.floats(-3.0, 3.0)) + np.concatenate(([0.0], np.cumsum(increments)))
    tension, continuity, bias = draw_parameters(data, n)
    rule = data.draw(st.sampled_from(["time_adjusted", "unadjusted"]))
    spline = QuaternionTCB(times, about_axis(axis, theta), tension, continuity, bias, rule=rule)
    query = np.concatenate((np.linspace(times[0] - 0.5, times[-1] + 0.5, 97), times))
    angles = scalar_kb(times, theta, tension, continuity, bias, rule, "chord", query)
    assert rotation_error(spline.evaluate(query), about_axis(axis, angles)) < 1e-10


@SETTINGS
@given(st.data())
def test_one_axis_closed_keys_follow_scalar_kochanek_bartels(data):
    n = data.draw(st.integers(3, 7))
    axis = data.draw(unit_axes)
    steps = np.array(data.draw(st.lists(st.floats(0.2, 3.0), min_size=n - 1, max_size=n - 1)))
    times = np.concatenate(([0.0], np.cumsum(steps)))
    increments = np.array(data.draw(st.lists(st.floats(-0.4, 0.4), min_size=n - 1, max_size=n - 1)))
    increments -= increments.mean()  # back to the first angle: a closed loop
    theta = data.draw(st.floats(-3.0, 3.0)) + np.concatenate(([0.0], np.cumsum(increments)))
    tension, continuity, bias = draw_parameters(data, n)
    rule = data.draw(st.sampled_from(["time_adjusted", "unadjusted"]))
    spline = QuaternionTCB(times, about_axis(axis, theta), tension, continuity, bias, rule=rule, end="closed")
    query = np.linspace(times[0], times[-1], 97)
    angles = scalar_kb(times, theta, tension, continuity, bias, rule, "closed", query)
    assert rotation_error(spline.evaluate(query), about_axis(axis, angles)) < 1e-10


@pytest.mark.parametrize("spread", [0.04, 0.3, 0.8])
def test_one_axis_angular_velocity_is_the_scalar_rate_times_the_axis(spread):
    # Small chords exercise the small-angle series of the slerp derivative.
    rng = np.random.default_rng(int(spread * 100))
    n = 7
    axis = np.array([1.0, -2.0, 2.0]) / 3.0
    times = random_times(n, 45)
    theta = np.concatenate(([0.3], 0.3 + np.cumsum(rng.uniform(-spread, spread, n - 1))))
    tension, continuity, bias = (rng.uniform(-1, 1, n) for _ in range(3))
    spline = QuaternionTCB(times, about_axis(axis, theta), tension, continuity, bias)
    query = np.concatenate((np.linspace(times[0], times[-1], 301), times[:-1]))
    rate = scalar_kb(times, theta, tension, continuity, bias, "time_adjusted", "chord", query, derivative=True)
    scale = np.max(np.abs(rate))
    for frame in ("world", "body"):
        np.testing.assert_allclose(spline.angular_velocity(query, frame=frame), rate[:, None] * axis,
                                   rtol=0, atol=1e-13 * scale)


def test_one_axis_full_turn_closed_loop_crosses_to_the_other_sheet():
    # Nine keys a full turn about z: the quaternion chain ends at -q_0 (double
    # cover), yet the loop closes like the scalar spline on 0..2 pi.
    theta = np.linspace(0.0, 2.0 * np.pi, 9)
    times = np.array([0.0, 0.5, 1.5, 2.0, 3.5, 4.0, 4.2, 5.0, 6.0])
    rng = np.random.default_rng(41)
    tension, continuity, bias = (rng.uniform(-0.8, 0.8, 9) for _ in range(3))
    spline = QuaternionTCB(times, about_axis([0, 0, 1], theta), tension, continuity, bias, end="closed")
    np.testing.assert_allclose(spline.keys[-1], -spline.keys[0], atol=1e-15)
    query = np.linspace(0.0, 6.0, 301)
    angles = scalar_kb(times, theta, tension, continuity, bias, "time_adjusted", "closed", query)
    assert rotation_error(spline.evaluate(query), about_axis([0, 0, 1], angles)) < 1e-10


@pytest.mark.parametrize("rule", ["time_adjusted", "unadjusted"])
def test_chord_end_tangents_are_the_bare_chords(rule):
    keys, times = random_keys(4, 51), random_times(4, 52)
    tension, continuity, bias = np.array([0.3, 0.2, 0, -0.4]), np.array([0.5, 0, 0.1, 0.7]), np.array([-0.6, 0, 0, 0.2])
    spline = QuaternionTCB(times, keys, tension, continuity, bias, rule=rule)
    np.testing.assert_allclose(spline.tangents_out[0], chord(keys[0], keys[1]), rtol=0, atol=1e-14)
    np.testing.assert_allclose(spline.tangents_in[-1], chord(keys[2], keys[3]), rtol=0, atol=1e-14)
    # The end keys' own parameters change nothing; an interior key's do.
    query = np.linspace(times[0], times[-1], 101)
    same = QuaternionTCB(times, keys, [0, 0.2, 0, 0], [0, 0, 0.1, 0], [0, 0, 0, 0], rule=rule)
    np.testing.assert_array_equal(same.evaluate(query), spline.evaluate(query))
    other = QuaternionTCB(times, keys, [0, 0.7, 0, 0], [0, 0, 0.1, 0], [0, 0, 0, 0], rule=rule)
    assert rotation_error(other.evaluate(query), spline.evaluate(query)) > 1e-3


# --- Catmull-Rom special case, built independently with scipy ---------------------

def scipy_de_casteljau(points, u):
    """Spherical Bezier point by de Casteljau with scipy's Slerp (rotations)."""
    level = list(points)
    while len(level) > 1:
        level = [Slerp([0.0, 1.0], Rotation.concatenate([a, b]))(u) for a, b in zip(level[:-1], level[1:])]
    return level[0]


def test_uniform_default_parameters_unadjusted_is_spherical_catmull_rom():
    n = 6
    keys = random_keys(n, 61, step=1.2)
    keys[[1, 4]] *= -1.0
    times = 0.7 + 1.3 * np.arange(n)
    spline = QuaternionTCB(times, keys, rule="unadjusted")
    rotations = [rot(q) for q in keys]
    chords = [chord(keys[i], keys[i + 1]) for i in range(n - 1)]
    tangents = [chords[0]] + [(chords[i - 1] + chords[i]) / 2 for i in range(1, n - 1)] + [chords[-1]]
    for i in range(n - 1):
        a = rotations[i] * Rotation.from_rotvec(2 * tangents[i] / 3)
        b = rotations[i + 1] * Rotation.from_rotvec(-2 * tangents[i + 1] / 3)
        controls = spline.control_points[i]
        for mine, reference in zip(controls, [rotations[i], a, b, rotations[i + 1]]):
            assert rotation_error(mine, from_scipy(reference.as_quat())) < 1e-14
        for u in np.linspace(0.0, 1.0, 9):
            expected = scipy_de_casteljau([rotations[i], a, b, rotations[i + 1]], u)
            got = rot(spline.evaluate(times[i] + u * 1.3))
            assert (expected.inv() * got).magnitude() < 1e-12
    # With uniform spacing the time adjustment factor is 1: the rules agree.
    adjusted = QuaternionTCB(times, keys, rule="time_adjusted")
    query = np.linspace(times[0], times[-1], 200)
    np.testing.assert_allclose(adjusted.evaluate(query), spline.evaluate(query), rtol=0, atol=1e-15)


# --- angular velocity and continuity at the keys -----------------------------------

def one_sided_body_velocity(spline, t, side, h=1e-5):
    """Body angular velocity from one side, second-order one-sided difference."""
    base = rot(spline.evaluate(t))
    f1 = (base.inv() * rot(spline.evaluate(t + side * h))).as_rotvec()
    f2 = (base.inv() * rot(spline.evaluate(t + side * 2 * h))).as_rotvec()
    return side * (4 * f1 - f2) / (2 * h)


def test_angular_velocity_matches_central_differences_in_both_frames():
    n = 6
    keys, times = random_keys(n, 71, step=2.0), random_times(n, 72)
    rng = np.random.default_rng(73)
    spline = QuaternionTCB(times, keys, *(rng.uniform(-1, 1, n) for _ in range(3)))
    query = rng.uniform(times[0] + 1e-3, times[-1] - 1e-3, 300)
    query = query[np.min(np.abs(query[:, None] - times[None, :]), axis=1) > 1e-4]  # keys are kinks
    h = 1e-6
    q, q_plus, q_minus = spline.evaluate(query), spline.evaluate(query + h), spline.evaluate(query - h)
    derivative = (q_plus - q_minus) / (2 * h)
    world = 2 * Q.multiply(derivative, Q.conjugate(q))[:, 1:]
    body = 2 * Q.multiply(Q.conjugate(q), derivative)[:, 1:]
    scale = np.max(np.abs(world))
    assert scale > 0.5
    np.testing.assert_allclose(spline.angular_velocity(query), world, rtol=0, atol=1e-7 * scale)
    np.testing.assert_allclose(spline.angular_velocity(query, frame="body"), body, rtol=0, atol=1e-7 * scale)
    np.testing.assert_allclose(Q.rotate_vectors(q, spline.angular_velocity(query, frame="body")),
                               spline.angular_velocity(query), rtol=0, atol=1e-13 * scale)


def test_angular_velocity_at_keys_is_twice_the_tangent_over_the_interval():
    n = 5
    keys, times = random_keys(n, 81), random_times(n, 82)
    rng = np.random.default_rng(83)
    spline = QuaternionTCB(times, keys, *(rng.uniform(-1, 1, n) for _ in range(3)))
    intervals = np.diff(times)
    # Right-hand limits at the keys t_0..t_{n-2}, left-hand at t_{n-1}.
    np.testing.assert_allclose(spline.angular_velocity(times[:-1], frame="body"),
                               2 * spline.tangents_out / intervals[:, None], rtol=0, atol=1e-13)
    np.testing.assert_allclose(spline.angular_velocity(times[-1], frame="body"),
                               2 * spline.tangents_in[-1] / intervals[-1], rtol=0, atol=1e-13)
    for i in range(1, n - 1):
        np.testing.assert_allclose(one_sided_body_velocity(spline, times[i], -1),
                                   2 * spline.tangents_in[i - 1] / intervals[i - 1], rtol=0, atol=1e-6)


def test_zero_tangents_give_zero_angular_velocity_at_the_keys():
    keys, times = random_keys(4, 85), random_times(4, 86)
    spline = QuaternionTCB(times, keys, tension=1.0)
    np.testing.assert_allclose(spline.angular_velocity(times[1:3]), np.zeros((2, 3)), rtol=0, atol=1e-15)
    assert np.linalg.norm(spline.angular_velocity(times[0])) > 0.05  # an end key keeps its chord
    middle = (times[1] + times[2]) / 2
    # Smoothstep slerp: peak speed 1.5 angle / interval at the middle.
    expected = 1.5 * Q.angle_between(keys[1], keys[2]) / (times[2] - times[1])
    np.testing.assert_allclose(np.linalg.norm(spline.angular_velocity(middle)), expected, rtol=1e-13)


@pytest.mark.parametrize("seed", range(4))
def test_zero_continuity_gives_continuous_angular_velocity(seed):
    n = 6
    keys, times = random_keys(n, 100 + seed, step=1.5), random_times(n, 200 + seed, 0.2, 3.0)
    rng = np.random.default_rng(300 + seed)
    spline = QuaternionTCB(times, keys, tension=rng.uniform(-1, 0.7, n), continuity=0.0, bias=rng.uniform(-1, 1, n))
    for i in range(1, n - 1):
        left = one_sided_body_velocity(spline, times[i], -1)
        right = one_sided_body_velocity(spline, times[i], +1)
        assert np.linalg.norm(right) > 1e-2
        np.testing.assert_allclose(left, right, rtol=0, atol=1e-6 * max(1.0, np.linalg.norm(right)))


@pytest.mark.parametrize("seed", range(4))
def test_nonzero_continuity_makes_angular_velocity_jump_by_eq_b88(seed):
    n = 6
    keys, times = random_keys(n, 400 + seed, step=1.5), random_times(n, 500 + seed, 0.2, 3.0)
    rng = np.random.default_rng(600 + seed)
    tension, bias = rng.uniform(-0.9, 0.9, n), rng.uniform(-0.9, 0.9, n)
    continuity = rng.choice([-1.0, 1.0], n) * rng.uniform(0.3, 1.0, n)
    spline = QuaternionTCB(times, keys, tension, continuity, bias)
    for i in range(1, n - 1):
        jump = one_sided_body_velocity(spline, times[i], +1) - one_sided_body_velocity(spline, times[i], -1)
        d_prev, d_next = chord(keys[i - 1], keys[i]), chord(keys[i], keys[i + 1])
        t, c, b = tension[i], continuity[i], bias[i]
        # T^R - T^L of Eq. B.88, turned into a rate by the time adjustment.
        difference = (1 - t) * c * ((1 + b) * d_prev - (1 - b) * d_next)
        expected = 2 * 2 / (times[i + 1] - times[i - 1]) * difference
        assert np.linalg.norm(expected) > 1e-2
        np.testing.assert_allclose(jump, expected, rtol=0, atol=1e-6 * max(1.0, np.linalg.norm(expected)))


def test_unadjusted_rule_breaks_continuity_only_for_uneven_spacing():
    keys = random_keys(3, 91)
    uneven = QuaternionTCB([0.0, 1.0, 3.0], keys, rule="unadjusted")
    left = one_sided_body_velocity(uneven, 1.0, -1)
    right = one_sided_body_velocity(uneven, 1.0, +1)
    # Same per-u tangent over intervals 1 and 2: the rate halves.
    np.testing.assert_allclose(right, left / 2, rtol=0, atol=1e-6)
    assert np.linalg.norm(left) > 0.1
    adjusted = QuaternionTCB([0.0, 1.0, 3.0], keys)
    np.testing.assert_allclose(one_sided_body_velocity(adjusted, 1.0, +1),
                               one_sided_body_velocity(adjusted, 1.0, -1), rtol=0, atol=1e-6)


# --- hemisphere (double cover) --------------------------------------------------------

@SETTINGS
@given(st.integers(0, 2**32 - 1), st.lists(st.booleans(), min_size=6, max_size=6), st.floats(0.1, 5.0))
def test_negated_keys_give_the_same_rotations(seed, flips, scale):
    n = 6
    keys, times = random_keys(n, seed, step=2.5), random_times(n, seed + 1)
    rng = np.random.default_rng(seed + 2)
    tension, continuity, bias = (rng.uniform(-0.5, 0.5, n) for _ in range(3))
    flipped = np.where(np.array(flips)[:, None], -keys, keys) * scale
    reference = QuaternionTCB(times, keys, tension, continuity, bias)
    spline = QuaternionTCB(times, flipped, tension, continuity, bias)
    assert np.all(np.sum(spline.keys[1:] * spline.keys[:-1], axis=-1) >= 0.0)
    query = np.linspace(times[0], times[-1], 101)
    assert rotation_error(spline.evaluate(query), reference.evaluate(query)) < 1e-13
    np.testing.assert_allclose(spline.angular_velocity(query), reference.angular_velocity(query),
                               rtol=0, atol=1e-11)
    np.testing.assert_allclose(spline.tangents_out, reference.tangents_out, rtol=0, atol=1e-13)


def test_each_segment_takes_the_short_way():
    # 170 degrees forward is the same rotation as 190 degrees backward; the
    # segment must turn by 170 degrees, and the curve stays on that arc.
    keys = about_axis([1, 0, 0], [0.0, np.radians(190.0)])
    spline = QuaternionTCB([0.0, 1.0], keys)
    angles = Q.angle_between(keys[0], spline.evaluate(np.linspace(0, 1, 101)))
    assert np.max(angles) <= np.radians(170.0) + 1e-12
    np.testing.assert_allclose(2 * np.linalg.norm(spline.tangents_out[0]), np.radians(170.0), rtol=1e-14)
    axis, _ = Q.to_axis_angle(Q.multiply(Q.conjugate(keys[0]), spline.evaluate(0.5)))
    np.testing.assert_allclose(axis, [-1.0, 0.0, 0.0], atol=1e-12)


# --- closed end condition --------------------------------------------------------------

def closed_keys(n, seed):
    keys = random_keys(n, seed, step=1.2)
    keys[-1] = keys[0] * (-1.0 if seed % 2 else 1.0)
    return keys


@pytest.mark.parametrize("seed", range(4))
def test_closed_curve_joins_with_matching_rotation_and_angular_velocity(seed):
    n = 6
    keys, times = closed_keys(n, 700 + seed), random_times(n, 800 + seed)
    rng = np.random.default_rng(900 + seed)
    tension, continuity, bias = (rng.uniform(-0.8, 0.8, n) for _ in range(3))
    continuity[0] = 0.0  # the last key's is ignored: it is the first key again
    spline = QuaternionTCB(times, keys, tension, continuity, bias, end="closed")
    np.testing.assert_array_equal(spline.continuity[[0, -1]], [0.0, 0.0])
    assert rotation_error(spline.evaluate(times[0]), spline.evaluate(times[-1])) < 1e-15
    start, end = spline.angular_velocity([times[0], times[-1]])
    assert np.linalg.norm(start) > 1e-2
    np.testing.assert_allclose(start, end, rtol=0, atol=1e-12)
    np.testing.assert_allclose(one_sided_body_velocity(spline, times[0], +1),
                               one_sided_body_velocity(spline, times[-1], -1), rtol=0, atol=1e-6)


@pytest.mark.parametrize("seed", range(4))
def test_closed_curve_is_one_period_of_the_periodically_extended_keys(seed):
    n = 5
    keys, times = closed_keys(n, 1000 + seed), random_times(n, 1100 + seed)
    rng = np.random.default_rng(1200 + seed)
    tension, continuity, bias = (rng.uniform(-1, 1, n) for _ in range(3))
    closed = QuaternionTCB(times, keys, tension, continuity, bias, end="closed")
    for a in (tension, continuity, bias):
        a[-1] = a[0]  # what the closed curve uses for its last key
    period = times[-1] - times[0]
    tiled = lambda a: np.concatenate((a[:-1], a[:-1], a))  # noqa: E731
    extended = QuaternionTCB(
        np.concatenate((times[:-1] - period, times[:-1], times + period)),
        tiled(keys), tiled(tension), tiled(continuity), tiled(bias))
    query = np.linspace(times[0], times[-1], 201)
    assert rotation_error(closed.evaluate(query), extended.evaluate(query)) < 1e-13
    inner = query[1:-1]  # at the very ends the two curves take one-sided limits from different sides
    np.testing.assert_allclose(closed.angular_velocity(inner), extended.angular_velocity(inner), rtol=0, atol=1e-11)


# --- many samples -------------------------------------------------------------------------

def test_a_million_samples_independent_of_order_and_chunking():
    n = 12
    keys, times = random_keys(n, 1300), random_times(n, 1301)
    rng = np.random.default_rng(1302)
    spline = QuaternionTCB(times, keys, *(rng.uniform(-1, 1, n) for _ in range(3)))
    query = rng.uniform(times[0] - 1, times[-1] + 1, 1_000_000)
    result = spline.evaluate(query)
    order = np.argsort(query)
    pieces = np.concatenate([spline.evaluate(chunk) for chunk in np.array_split(query[order], 7)])
    np.testing.assert_array_equal(pieces, result[order])
    np.testing.assert_allclose(np.linalg.norm(result, axis=-1), 1.0, rtol=0, atol=4.5e-16)
    check = rng.choice(query.size, 50, replace=False)
    np.testing.assert_array_equal(spline.evaluate(query[check]), result[check])


# --- bad input --------------------------------------------------------------------------------

KEYS3 = about_axis([0, 0, 1], [0.0, 0.5, 1.0])
TIMES3 = [0.0, 1.0, 2.0]


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(times=[0.0], quaternions=KEYS3[:1]), InvalidInputError, "at least 2 keys"),
    (dict(times=[0.0, 1.0, 1.0]), InvalidInputError, r"strictly increasing \(times\[2\]"),
    (dict(times=[0.0, 2.0, 1.0]), InvalidInputError, "strictly increasing"),
    (dict(times=[[0.0, 1.0, 2.0]]), InvalidInputError, "one-dimensional"),
    (dict(times=[0.0, np.nan, 2.0]), InvalidInputError, "times contains NaN"),
    (dict(quaternions=np.where(np.eye(3, 4, dtype=bool), np.nan, KEYS3)), InvalidInputError,
     "quaternions contains NaN"),
    (dict(quaternions=np.vstack((KEYS3[:2], np.zeros(4)))), DegenerateGeometryError,
     "quaternions has zero length"),
    (dict(quaternions=KEYS3[:2]), InvalidInputError, r"shape \(3, 4\) to match times"),
    (dict(quaternions=KEYS3[:, :3]), InvalidInputError, r"trailing shape \(4\)"),
    (dict(tension=1.5), InvalidInputError, r"tension must lie in \[-1, 1\]"),
    (dict(continuity=[0.0, -1.01, 0.0]), InvalidInputError, r"continuity must lie in \[-1, 1\], got -1.01 \(first at key 1\)"),
    (dict(bias=[0.0, 0.0, 2.0]), InvalidInputError, r"bias must lie in \[-1, 1\], got 2 \(first at key 2\)"),
    (dict(bias=[0.0, np.nan, 0.0]), InvalidInputError, "bias contains NaN"),
    (dict(tension=[0.0, 0.0]), InvalidInputError, r"tension must be one number or one per key \(3\)"),
    (dict(rule="cardinal"), InvalidInputError, "rule must be one of"),
    (dict(end="clamped"), InvalidInputError, "end must be one of"),
    (dict(end="closed"), InvalidInputError, "same rotation as the first"),
    (dict(end="closed", times=[0.0, 1.0], quaternions=np.vstack((KEYS3[:1], -KEYS3[:1]))),
     InvalidInputError, "closed' needs at least 3 keys"),
])
def test_bad_input_raises(kwargs, error, match):
    arguments = dict(times=TIMES3, quaternions=KEYS3)
    arguments.update(kwargs)
    with pytest.raises(error, match=match):
        QuaternionTCB(**arguments)


def test_bounds_of_the_parameters_are_accepted():
    spline = QuaternionTCB(TIMES3, KEYS3, tension=[-1.0, 1.0, 0.0], continuity=[1.0, -1.0, 1.0],
                           bias=[-1.0, 1.0, -1.0])
    np.testing.assert_array_equal(spline.tension, [-1.0, 1.0, 0.0])
    assert rotation_error(spline.evaluate(TIMES3), KEYS3) < 1e-15


@pytest.mark.parametrize("later", [(np.pi / 4) / (1 - np.pi / 4), 5.0])
def test_tangents_reaching_round_the_sphere_raise(later):
    # Key 1 turns 3 rad after key 0; tension -1, continuity = bias = 1 make
    # T_out_1 = 4 D_0 times the time factor 2 N_1/(N_0 + N_1).  With
    # N_1 = (pi/4)/(1 - pi/4) a third of it is exactly pi (a_1 = -q_1);
    # with N_1 = 5 it wraps beyond.
    keys = about_axis([1, 0, 0], [0.0, 3.0, 3.0])
    with pytest.raises(DegenerateGeometryError, match="tangents are too long.*segment 1"):
        QuaternionTCB([0.0, 1.0, 1.0 + later], keys, tension=[0, -1, 0], continuity=[0, 1, 0], bias=[0, 1, 0])


def test_bad_evaluation_input_raises():
    spline = QuaternionTCB(TIMES3, KEYS3)
    with pytest.raises(InvalidInputError, match="t contains NaN"):
        spline.evaluate([0.5, np.nan])
    with pytest.raises(InvalidInputError, match="t must be numeric"):
        spline.evaluate("soon")
    with pytest.raises(InvalidInputError, match="frame must be"):
        spline.angular_velocity(0.5, frame="local")


@pytest.mark.parametrize("seed", range(5))
def test_interior_segments_match_the_splines_package(seed):
    # An independent implementation (splines 0.3.3, evenly spaced keys);
    # its end condition differs from ours, so only segments away from the
    # ends are compared.
    import splines.quaternion as package

    rng = np.random.default_rng(seed)
    n = 9
    keys = rng.normal(size=(n, 4))
    keys /= np.linalg.norm(keys, axis=1, keepdims=True)
    for i in range(1, n):
        if np.dot(keys[i], keys[i - 1]) < 0:
            keys[i] = -keys[i]
    times = np.arange(n, dtype=float)
    parameters = rng.uniform(-1, 1, (n, 3))
    parameters[[0, -1]] = 0.0
    theirs = package.KochanekBartels([package.UnitQuaternion.from_unit_xyzw(np.roll(k, -1)) for k in keys],
                                     times, tcb=parameters[1:-1], endconditions="natural")
    ours = QuaternionTCB(times, keys, *parameters.T, rule="unadjusted")
    query = np.linspace(1.0, n - 2.0, 97)
    expected = np.array([q.wxyz for q in theirs.evaluate(query)])
    got = ours.evaluate(query)
    same_sign = np.sign(np.sum(got * expected, axis=1))[:, None]
    np.testing.assert_allclose(got, same_sign * expected, atol=1e-12)
