"""Tests of curves.fit_rotation_keys and the rotation-mode conversions under it.

Oracles:

* scipy's Rotation for Euler angles (its lower-case sequences are extrinsic,
  Blender's rotation modes), scalar-last quaternions converted here;
* the exact curve: :class:`QuaternionTCB` (tested against scipy and the
  scalar spline in test_core_quaternion_splines) retimed by
  :func:`segment_ease` (tested in test_core_tcb);
* playback written out here as Blender evaluates an F-curve: per channel,
  the cubic Bezier curve through a key, its handles and the next key, with
  the frame solved for the curve parameter by bisection and every number
  stored in float32, then the channels turned into a rotation.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from animtools import curves
from animtools.errors import DegenerateGeometryError, InvalidInputError
from animtools.maths import quaternions as Q

SETTINGS = settings(deadline=None, max_examples=60)
TOLERANCE = np.radians(0.01)
MODES = curves.ROTATION_MODES


def from_scipy(rotation):
    xyzw = rotation.as_quat()
    return xyzw[..., [3, 0, 1, 2]]


def angle(a, b):
    d = np.abs(np.sum(Q.normalize(a) * Q.normalize(b), axis=-1))
    return 2.0 * np.arccos(np.clip(d, 0.0, 1.0))


def float32(a):
    return np.asarray(a, dtype=np.float32).astype(np.float64)


def playback(keys, mode, t):
    """Blender's F-curve evaluation of the keys at frames ``t``, written out independently."""
    i = np.clip(np.searchsorted(keys.frames, t, side="right") - 1, 0, len(keys.frames) - 2)
    x = [float32(keys.frames[i]), float32(keys.right_frames[i]), float32(keys.left_frames[i + 1]),
         float32(keys.frames[i + 1])]
    low, high = np.zeros_like(t), np.ones_like(t)
    for _ in range(60):
        u = 0.5 * (low + high)
        r = 1.0 - u
        at = r ** 3 * x[0] + 3 * r * r * u * x[1] + 3 * r * u * u * x[2] + u ** 3 * x[3]
        low, high = np.where(at < t, u, low), np.where(at < t, high, u)
    u = (0.5 * (low + high))[:, None]
    r = 1.0 - u
    y = (r ** 3 * float32(keys.values[i]) + 3 * r * r * u * float32(keys.right_values[i])
         + 3 * r * u * u * float32(keys.left_values[i + 1]) + u ** 3 * float32(keys.values[i + 1]))
    y = np.where(keys.holds[i][:, None], float32(keys.values[i]), y)
    return curves.channel_rotations(y, mode)


def exact(times, values, mode, ease_to=0.0, ease_from=0.0, **tcb):
    """The exact eased rotation curve, built from the public pieces."""
    spline = curves.QuaternionTCB(times, curves.channel_rotations(values, mode), **tcb)
    ease_to = np.broadcast_to(ease_to, len(times))
    ease_from = np.broadcast_to(ease_from, len(times))

    def at(t):
        segment = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
        width = times[segment + 1] - times[segment]
        s, _ = curves.segment_ease((t - times[segment]) / width, ease_from[segment], ease_to[segment + 1])
        return spline(times[segment] + s * width)
    return at


def in_mode(q, mode):
    """Channel values of quaternions ``q`` in ``mode`` as Blender keys them: each compatible with the one before."""
    if mode == "quaternion":
        return Q.hemisphere_of(q, q[:1]) if len(q) == 1 else np.array(_chained(q, mode))
    return np.array(_chained(q, mode))


def _chained(q, mode):
    if mode == "quaternion":
        first = q[0]
    elif mode == "axis_angle":
        axis, turn = Q.to_axis_angle(q[0])
        first = np.concatenate(([turn], axis))
    else:
        first = curves.rotation_channels(q[0], mode, np.zeros(3))
    values = [first]
    for rotation in q[1:]:
        values.append(curves.rotation_channels(rotation, mode, values[-1]))
    return values


def hold_allowance(times, values, mode, **settings):
    """What a hold costs: the turn within MIN_SPACING before each key (Blender merges closer keys)."""
    curve = exact(times, values, mode, **settings)
    ends = np.asarray(times[1:], dtype=float)
    return float(angle(curve(ends - curves.MIN_SPACING), curve(ends)).max())


def random_rotations(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def near_gimbal_lock(times, values, mode, degrees=5.0, **settings):
    """Whether the exact curve's middle Euler angle comes within ``degrees`` of +-90 degrees."""
    t = np.linspace(times[0], times[-1], 20_000)
    middle = Q.to_euler(exact(times, values, mode, **settings)(t), mode)[:, 1]
    return bool(np.max(np.abs(middle)) > np.radians(90.0 - degrees))


def largest_playback_error(times, values, mode, keys, samples=20_000, **settings):
    t = np.linspace(times[0], times[-1], samples)
    return float(angle(playback(keys, mode, t), exact(times, values, mode, **settings)(t)).max())


# --- Euler angles ----------------------------------------------------------------------------------------------

@SETTINGS
@given(arrays(np.float64, (5, 3), elements=st.floats(-7.0, 7.0)), st.sampled_from(Q.EULER_ORDERS))
def test_from_euler_matches_scipy_extrinsic_sequences(angles, order):
    expected = from_scipy(Rotation.from_euler(order, angles))
    assert np.allclose(angle(Q.from_euler(angles, order), expected), 0.0, atol=1e-7)


@SETTINGS
@given(arrays(np.float64, (5, 3), elements=st.floats(-7.0, 7.0)), st.sampled_from(Q.EULER_ORDERS))
def test_to_euler_gives_the_same_rotation_in_its_ranges(angles, order):
    q = Q.from_euler(angles, order)
    found = Q.to_euler(q, order)
    assert np.allclose(angle(Q.from_euler(found, order), q), 0.0, atol=1e-7)
    assert np.all(np.abs(found[:, 1]) <= np.pi / 2 + 1e-12)
    assert np.all(np.abs(found[:, [0, 2]]) <= np.pi + 1e-12)
    second = found + [np.pi, 0.0, np.pi]
    second[:, 1] = np.pi - found[:, 1]
    assert np.allclose(angle(Q.from_euler(second, order), q), 0.0, atol=1e-7)


def test_to_euler_in_gimbal_lock_reports_the_third_angle_as_zero():
    q = Q.from_euler([0.3, np.pi / 2, 0.2], "xyz")
    found = Q.to_euler(q, "xyz")
    assert found[2] == 0.0 and abs(found[1] - np.pi / 2) < 1e-7
    assert angle(Q.from_euler(found, "xyz"), q) < 1e-7


def test_euler_orders_are_checked():
    with pytest.raises(InvalidInputError, match="order must be one of"):
        Q.from_euler([0, 0, 0], "xyx")


# --- channels and rotations -------------------------------------------------------------------------------------

def test_channel_rotations_normalise_as_blender_plays_back():
    assert np.allclose(curves.channel_rotations([0.0, 0.0, 0.0, 3.0], "quaternion"), [0, 0, 0, 1])
    assert np.allclose(curves.channel_rotations([0.0, 0.0, 0.0, 0.0], "quaternion"), [1, 0, 0, 0])
    half = curves.channel_rotations([np.pi, 0.0, 5.0, 0.0], "axis_angle")
    assert np.allclose(half, [0, 0, 1, 0], atol=1e-15)
    assert np.allclose(curves.channel_rotations([1.0, 0.0, 0.0, 0.0], "axis_angle"), [1, 0, 0, 0])
    with pytest.raises(InvalidInputError, match="mode must be one of"):
        curves.channel_rotations([1, 0, 0, 0], "euler")


@SETTINGS
@given(arrays(np.float64, (4, 3), elements=st.floats(-7.0, 7.0)), st.sampled_from(Q.EULER_ORDERS))
def test_euler_channels_are_by_axis_as_blender_holds_them(channels, order):
    # Blender's rotation_euler holds the angles about x, y, z whatever the order; scipy takes them in order.
    in_order = channels[:, ["xyz".index(axis) for axis in order]]
    expected = from_scipy(Rotation.from_euler(order, in_order))
    assert np.allclose(angle(curves.channel_rotations(channels, order), expected), 0.0, atol=1e-7)
    back = curves.rotation_channels(expected, order, channels)
    np.testing.assert_allclose(back, channels, atol=1e-7)


def _all_forms(q, mode, reference):
    """Every stored form of ``q`` near ``reference`` (whole turns up to two away), by brute force."""
    forms = []
    turns = np.arange(-3, 4) * 2.0 * np.pi
    if mode == "quaternion":
        scale = np.linalg.norm(reference)
        return [q * scale, -q * scale]
    if mode == "axis_angle":
        axis, half_turns = Q.to_axis_angle(q)
        scale = np.linalg.norm(reference[1:])
        for sign in (1.0, -1.0):
            for turn in turns:
                forms.append(np.concatenate(([sign * half_turns + turn], sign * axis * scale)))
        return forms
    order = ["xyz".index(axis) for axis in mode]
    first = curves.rotation_channels(q, mode, np.zeros(3))
    second = first.copy()
    second[order[0]] += np.pi
    second[order[1]] = np.pi - first[order[1]]
    second[order[2]] += np.pi
    for base in (first, second):
        for a in turns:
            for b in turns:
                for c in turns:
                    forms.append(base + [a, b, c])
    return forms


@SETTINGS
@given(st.integers(0, 2 ** 32 - 1), st.sampled_from(MODES))
def test_rotation_channels_choose_the_form_nearest_the_reference(seed, mode):
    rng = np.random.default_rng(seed)
    q = random_rotations(rng, 1)[0]
    width = 3 if mode in Q.EULER_ORDERS else 4
    reference = rng.uniform(-8.0, 8.0, width)
    if mode == "axis_angle":
        reference[1:] = random_rotations(rng, 1)[0][1:] * rng.uniform(0.5, 2.0)
    chosen = curves.rotation_channels(q, mode, reference)
    assert angle(curves.channel_rotations(chosen, mode), q) < 1e-7
    if mode == "quaternion":
        assert np.isclose(np.linalg.norm(chosen), np.linalg.norm(reference))
        assert np.dot(chosen, reference) >= 0.0
        return
    distance = np.abs(chosen - reference).sum() if mode != "axis_angle" else abs(chosen[0] - reference[0])
    best = min(np.abs(form - reference).sum() if mode != "axis_angle" else abs(form[0] - reference[0])
               for form in _all_forms(q, mode, reference)
               if mode != "axis_angle" or np.dot(form[1:], reference[1:]) >= 0.0)
    assert distance <= best + 1e-9


# --- fitting -----------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("mode", MODES)
def test_random_keys_play_back_within_the_tolerance_continuously(mode):
    rng = np.random.default_rng(MODES.index(mode))
    n = 20
    times = float32(np.cumsum(rng.uniform(5.0, 15.0, n)))
    values = in_mode(random_rotations(rng, n), mode)
    tcb = dict(tension=rng.uniform(-0.5, 0.5, n), continuity=rng.uniform(-0.5, 0.5, n),
               bias=rng.uniform(-0.5, 0.5, n))
    ease = dict(ease_to=rng.uniform(0.0, 0.6, n), ease_from=rng.uniform(0.0, 0.6, n))
    keys = curves.fit_rotation_keys(times, values, mode, **tcb, **ease)
    assert np.array_equal(keys.frames[keys.is_user], times)
    # Keys are the same rotations, re-expressed only where the channels could not reach them continuously.
    assert np.all(angle(curves.channel_rotations(keys.values[keys.is_user], mode),
                        curves.channel_rotations(values, mode)) < 1e-6)
    assert not keys.holds.any()
    assert np.all(np.diff(keys.frames) >= curves.MIN_SPACING)
    assert np.array_equal(float32(keys.frames), keys.frames)
    measured = largest_playback_error(times, values, mode, keys, **tcb, **ease)
    if mode in Q.EULER_ORDERS and near_gimbal_lock(times, values, mode, **tcb, **ease):
        # Euler angles turn without bound near gimbal lock; keys 0.02 frame apart cannot always follow.
        # The bound reported must then be the one played.
        assert measured <= 1.05 * keys.max_error
    else:
        assert keys.max_error <= TOLERANCE
        assert measured <= TOLERANCE
    # Continuous: between neighbouring keys no channel jumps (by a turn, a sign or an Euler branch).
    assert np.abs(np.diff(keys.values, axis=0)).max() < 1.0


@pytest.mark.parametrize("mode", MODES)
def test_random_keys_keep_their_stored_forms_on_request(mode):
    rng = np.random.default_rng(10 + MODES.index(mode))
    times = np.arange(10) * 8.0
    values = in_mode(random_rotations(rng, 10), mode)
    if mode == "quaternion":
        values = values * rng.choice([-1.0, 1.0], size=(10, 1))
    keys = curves.fit_rotation_keys(times, values, mode, keep_forms=True)
    assert np.array_equal(keys.values[keys.is_user], values)
    assert keys.max_error <= max(TOLERANCE, hold_allowance(times, values, mode))


@pytest.mark.parametrize("mode", MODES)
def test_keys_170_degrees_apart(mode):
    turns = np.radians(170.0) * np.arange(6)
    q = Q.from_axis_angle([1.0, 2.0, 0.5], turns)
    times = np.arange(6) * 12.0 + 1.0
    values = in_mode(q, mode)
    keys = curves.fit_rotation_keys(times, values, mode)
    assert keys.max_error <= TOLERANCE
    assert largest_playback_error(times, values, mode, keys) <= TOLERANCE


def test_a_repeated_key_is_a_still_segment_on_a_zero_length_chord():
    q = Q.from_euler(np.radians([[0, 0, 0], [0, 0, 90], [0, 0, 90], [90, 0, 90]]), "xyz")
    times = np.array([1.0, 11.0, 21.0, 31.0])
    keys = curves.fit_rotation_keys(times, q, "quaternion", tension=1.0)
    assert largest_playback_error(times, q, "quaternion", keys, tension=1.0) <= TOLERANCE
    # Tension 1 zeroes every tangent, so the repeated key's segment does not move.
    middle = np.linspace(11.0, 21.0, 50)
    assert np.all(angle(playback(keys, "quaternion", middle), q[1]) < TOLERANCE)


def test_q_then_minus_q_is_held_just_before_the_key_that_stores_the_other_sign():
    q = Q.from_axis_angle([0.0, 0.0, 1.0], np.radians([0.0, 60.0, 120.0]))
    values = q * np.array([[1.0], [-1.0], [1.0]])
    times = np.array([1.0, 13.0, 25.0])
    keys = curves.fit_rotation_keys(times, values, "quaternion", keep_forms=True)
    assert np.array_equal(keys.values[keys.is_user], values)
    assert keys.holds.sum() == 2
    held = np.flatnonzero(keys.holds)
    assert np.all(keys.is_user[held + 1]) and not keys.is_user[held].any()
    allowance = hold_allowance(times, values, "quaternion")
    assert keys.max_error <= allowance
    assert largest_playback_error(times, values, "quaternion", keys) <= allowance * 1.01
    # The same rotation keyed with one sign needs no hold, and meets the tolerance.
    same_sign = curves.fit_rotation_keys(times, q, "quaternion", keep_forms=True)
    assert not same_sign.holds.any() and same_sign.max_error <= TOLERANCE
    # By default the key stored as -q is re-expressed as q: continuous, within the tolerance.
    default = curves.fit_rotation_keys(times, values, "quaternion")
    np.testing.assert_allclose(default.values[default.is_user], q, atol=1e-15)
    assert not default.holds.any() and default.max_error <= TOLERANCE


def test_euler_keys_a_whole_turn_apart_keep_their_angles():
    values = np.radians([[0.0, 0.0, 0.0], [0.0, 0.0, 370.0], [0.0, 0.0, 20.0]])
    times = np.array([1.0, 11.0, 21.0])
    keys = curves.fit_rotation_keys(times, values, "xyz", keep_forms=True)
    assert np.array_equal(keys.values[keys.is_user], values)
    assert keys.holds.sum() == 2
    # Between the keys the angles move the short way, continuously from the key before.
    first = keys.is_user.cumsum() == 1
    assert np.all(np.abs(np.diff(keys.values[first, 2])) < np.radians(20.0))
    allowance = hold_allowance(times, values, "xyz")
    assert largest_playback_error(times, values, "xyz", keys) <= max(allowance * 1.01, TOLERANCE)
    default = curves.fit_rotation_keys(times, values, "xyz")
    np.testing.assert_allclose(np.degrees(default.values[default.is_user, 2]), [0.0, 10.0, 20.0], atol=1e-9)
    assert default.max_error <= TOLERANCE


def test_keys_about_one_axis_need_no_added_keys_in_euler():
    values = np.column_stack((np.zeros(8), np.zeros(8), np.radians(np.arange(8) * 35.0)))
    times = np.arange(8) * 6.0
    keys = curves.fit_rotation_keys(times, values, "xyz", tension=0.4, bias=-0.3)
    assert keys.is_user.all()
    assert np.all(keys.values[:, :2] == 0.0)
    assert largest_playback_error(times, values, "xyz", keys, tension=0.4, bias=-0.3) <= TOLERANCE


def test_ease_out_of_a_key_starts_from_rest():
    values = Q.from_axis_angle([0.0, 1.0, 0.0], np.radians([0.0, 90.0, 180.0]))
    times = np.array([0.0, 10.0, 20.0])
    keys = curves.fit_rotation_keys(times, values, "quaternion", ease_from=[1.0, 0.0, 0.0])
    assert keys.max_error <= TOLERANCE
    early = playback(keys, "quaternion", np.array([0.01, 0.02]))
    turned = angle(early, values[0])
    # From rest the angle grows with the square of the time.
    assert turned[1] == pytest.approx(4.0 * turned[0], rel=0.05)
    assert largest_playback_error(times, values, "quaternion", keys, ease_from=[1.0, 0.0, 0.0]) <= TOLERANCE


def test_a_tighter_tolerance_adds_keys_and_is_met():
    rng = np.random.default_rng(7)
    values = random_rotations(rng, 6)
    times = np.arange(6) * 8.0
    counts = []
    for tolerance in np.radians([1.0, 0.1, 0.01, 0.001]):
        keys = curves.fit_rotation_keys(times, values, "quaternion", tolerance=tolerance)
        assert keys.max_error <= tolerance
        counts.append(len(keys.frames))
    assert counts == sorted(counts) and counts[-1] > counts[0]


@pytest.mark.parametrize(("times", "values", "mode", "error", "match"), [
    ([1.0], [[1, 0, 0, 0]], "quaternion", InvalidInputError, "at least 2 keys"),
    ([1.0, 2.0], [[1, 0, 0, 0], [np.nan, 0, 0, 0]], "quaternion", InvalidInputError, "NaN|finite"),
    ([1.0, 2.0], [[1, 0, 0, 0], [0, 0, 0, 0]], "quaternion", DegenerateGeometryError, "time 2 has a zero quaternion"),
    ([1.0, 2.0], [[0, 0, 0, 1], [1, 0, 0, 0]], "axis_angle", DegenerateGeometryError, "time 2 has a zero axis"),
    ([2.0, 1.0], [[0, 0, 0], [0, 0, 1]], "xyz", InvalidInputError, "increase"),
    ([1.0, 2.0], [[0, 0, 0], [0, 0, 1]], "euler", InvalidInputError, "mode must be one of"),
    ([1.0, 2.0], [[0, 0, 0, 1], [0, 0, 1, 0]], "xyz", InvalidInputError, "values"),
])
def test_bad_input_is_refused_with_a_message(times, values, mode, error, match):
    with pytest.raises(error, match=match):
        curves.fit_rotation_keys(times, values, mode)


def test_tolerance_and_ease_are_checked():
    with pytest.raises(InvalidInputError, match="tolerance must be positive"):
        curves.fit_rotation_keys([0, 1], [[0, 0, 0], [0, 0, 1]], "xyz", tolerance=0.0)
    with pytest.raises(InvalidInputError, match="ease_to must lie in"):
        curves.fit_rotation_keys([0, 1], [[0, 0, 0], [0, 0, 1]], "xyz", ease_to=1.5)
