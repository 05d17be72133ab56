"""Kochanek-Bartels keys (B.5.11) against the splines package, closed forms and invariants."""

import numpy as np
import pytest
import splines as splines_package
from hypothesis import given
from hypothesis import strategies as st

from animtools import curves
from animtools.errors import InvalidInputError

seeds = st.integers(0, 2**32 - 1)


def one_sided_slopes(curve):
    """Exact slopes per unit time leaving and arriving at each interior key, from the Bezier legs."""
    width = np.diff(curve.knots)[:, None]
    leaving = 3 * (curve.control[1:, 1] - curve.control[1:, 0]) / width[1:]
    arriving = 3 * (curve.control[:-1, 3] - curve.control[:-1, 2]) / width[:-1]
    return leaving[..., 0] if curve.scalar else leaving, arriving[..., 0] if curve.scalar else arriving


def random_keys(seed, n, d=None, even=True):
    rng = np.random.default_rng(seed)
    times = np.arange(n, dtype=float) * 3.0 if even else np.concatenate([[0.0], np.cumsum(rng.uniform(0.5, 4.0, n - 1))])
    values = rng.normal(size=(n,) if d is None else (n, d))
    t, c, b = rng.uniform(-1, 1, (3, n))
    return times, values, t, c, b


@given(seeds, st.integers(3, 12), st.sampled_from([None, 1, 3]))
def test_matches_the_splines_package_on_evenly_spaced_keys(seed, n, d):
    times, values, t, c, b = random_keys(seed, n, d)
    theirs = splines_package.KochanekBartels(values, times, tcb=np.stack([t, c, b], 1)[1:-1], endconditions="natural")
    ours = curves.kochanek_bartels(times, values, t, c, b)
    x = np.linspace(times[0], times[-1], 301)
    np.testing.assert_allclose(ours.evaluate(x), theirs.evaluate(x), atol=1e-12)
    np.testing.assert_allclose(ours.evaluate(x, 1), theirs.evaluate(x, 1), atol=1e-11)


def test_zero_parameters_are_catmull_rom_and_keys_are_interpolated():
    times, values, *_ = random_keys(3, 7)
    curve = curves.kochanek_bartels(times, values)
    np.testing.assert_allclose(curve.evaluate(times), values, atol=1e-13)
    # Slope per frame at interior keys: (P_{i+1} - P_{i-1}) / (2 * spacing).
    np.testing.assert_allclose(curve.evaluate(times[1:-1], 1), (values[2:] - values[:-2]) / 6.0, atol=1e-13)


def test_tangents_are_eq_b88():
    previous, current, following = np.array([[0.0]]), np.array([[1.0]]), np.array([[3.0]])
    t, c, b = 0.2, -0.4, 0.6
    outgoing, incoming = curves.tcb_tangents(previous, current, following, t, c, b)
    assert outgoing[0, 0] == pytest.approx((1 - t) * (1 + c) * (1 + b) / 2 * 1 + (1 - t) * (1 - c) * (1 - b) / 2 * 2)
    assert incoming[0, 0] == pytest.approx((1 - t) * (1 - c) * (1 + b) / 2 * 1 + (1 - t) * (1 + c) * (1 - b) / 2 * 2)


@given(seeds, st.integers(3, 10))
def test_time_adjusted_rule_gives_the_stated_slopes_on_uneven_keys(seed, n):
    times, values, t, c, b = random_keys(seed, n, even=False)
    curve = curves.kochanek_bartels(times, values, t, c, b)
    outgoing, incoming = curves.tcb_tangents(values[:-2, None], values[1:-1, None], values[2:, None],
                                          t[1:-1], c[1:-1], b[1:-1])
    scale = 2.0 / (times[2:] - times[:-2])
    leaving, arriving = one_sided_slopes(curve)
    np.testing.assert_allclose(leaving, outgoing[:, 0] * scale, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(arriving, incoming[:, 0] * scale, rtol=1e-12, atol=1e-12)


@given(seeds, st.integers(3, 10))
def test_zero_continuity_keeps_speed_continuous_in_time(seed, n):
    times, values, t, _, b = random_keys(seed, n, 2, even=False)
    curve = curves.kochanek_bartels(times, values, t, 0.0, b)
    leaving, arriving = one_sided_slopes(curve)
    np.testing.assert_allclose(leaving, arriving, rtol=1e-12, atol=1e-12)


def test_unadjusted_rule_breaks_speed_continuity_on_uneven_keys():
    times = np.array([0.0, 1.0, 5.0])
    values = np.array([0.0, 1.0, 2.0])
    leaving, arriving = one_sided_slopes(curves.kochanek_bartels(times, values, rule="unadjusted"))
    assert arriving[0] == pytest.approx(1.0)   # T = 1 per unit u of a 1-frame segment
    assert leaving[0] == pytest.approx(0.25)   # the same T over 4 frames
    leaving, arriving = one_sided_slopes(curves.kochanek_bartels(times, values))
    assert leaving[0] == pytest.approx(arriving[0])


def test_full_tension_flattens_the_key():
    times, values, *_ = random_keys(9, 5)
    curve = curves.kochanek_bartels(times, values, tension=1.0)
    np.testing.assert_allclose(curve.evaluate(times[1:-1], 1), 0.0, atol=1e-12)


def test_closed_keys_loop_smoothly():
    times = np.array([0.0, 10.0, 25.0, 30.0, 40.0])
    values = np.array([1.0, 3.0, -2.0, 0.0, 1.0])
    curve = curves.kochanek_bartels(times, values, 0.1, 0.0, -0.3, end="closed")
    width = np.diff(curve.knots)
    start = 3 * (curve.control[0, 1] - curve.control[0, 0]) / width[0]
    finish = 3 * (curve.control[-1, 3] - curve.control[-1, 2]) / width[-1]
    np.testing.assert_allclose(start, finish, rtol=1e-12)
    with pytest.raises(InvalidInputError, match="repeat the first"):
        curves.kochanek_bartels(times, values + np.arange(5), end="closed")


def test_segment_ease_closed_form():
    u = np.linspace(0, 1, 1001)
    s, ds = curves.segment_ease(u, 0.3, 0.2)
    speed = 2.0 / (2.0 - 0.5)
    assert s[0] == 0.0 and s[-1] == pytest.approx(1.0)
    assert np.all(np.diff(s) >= 0)
    np.testing.assert_allclose(ds[[0, -1]], 0.0, atol=1e-12)
    middle = (u > 0.3) & (u < 0.8)
    np.testing.assert_allclose(ds[middle], speed)
    np.testing.assert_allclose(np.gradient(s, u)[1:-1], ds[1:-1], atol=2e-3)
    identity, one = curves.segment_ease(u, 0.0, 0.0)
    np.testing.assert_allclose(identity, u)
    np.testing.assert_allclose(one, 1.0)
    # Eases adding up to more than 1 are scaled to meet in the middle.
    s, ds = curves.segment_ease(np.array([0.5]), 0.9, 0.9)
    assert s[0] == pytest.approx(0.5) and ds[0] == pytest.approx(2.0)


def test_eased_curve_keeps_its_keys_and_comes_to_rest():
    times = np.array([0.0, 10.0, 20.0])
    values = np.array([0.0, 5.0, 0.0])
    eased = curves.eased_kochanek_bartels(times, values, ease_to=[0.0, 0.5, 0.0], ease_from=[0.4, 0.0, 0.0])
    np.testing.assert_allclose(eased.evaluate(times), values, atol=1e-13)
    assert eased.evaluate(0.0, 1) == pytest.approx(0.0, abs=1e-12)   # eases from key 0
    assert eased.evaluate(10.0 - 1e-9, 1) == pytest.approx(0.0, abs=1e-6)  # eases into key 1
    plain = curves.kochanek_bartels(times, values)
    # Ease retimes but keeps the path: every eased value is a value of the plain segment.
    warped, _ = eased.retime(np.array([3.0, 7.0]))
    np.testing.assert_allclose(eased.evaluate([3.0, 7.0]), plain.evaluate(warped))


def test_fit_cubics_meets_its_tolerance_and_needs_fewer_keys_when_looser():
    times = np.array([0.0, 12.0, 30.0, 40.0])
    values = np.array([0.0, 4.0, -3.0, 1.0])
    eased = curves.eased_kochanek_bartels(times, values, 0.2, 0.1, 0.0, ease_to=[0, 0.6, 0.3, 0.2],
                                       ease_from=[0.5, 0.2, 0.0, 0])
    x = np.linspace(0, 40, 40001)
    counts = []
    for tolerance in (1e-2, 1e-4, 1e-6):
        fit = curves.fit_cubics(eased, tolerance)
        error = np.max(np.abs(fit.spline.evaluate(x) - eased.evaluate(x)))
        assert error <= tolerance * 1.05
        assert fit.max_error <= tolerance
        np.testing.assert_allclose(fit.spline.evaluate(times), values, atol=1e-12)
        counts.append(int(fit.inserted.sum()))
    assert 0 < counts[0] < counts[1] < counts[2]
    # Hermite pieces converge with the fourth power of the spacing: a
    # hundredfold tighter tolerance costs about 100 ** (1/4) ~ 3x the keys.
    assert counts[1] < 5 * counts[0] and counts[2] < 5 * counts[1]


def test_fit_cubics_on_a_straight_eased_segment_needs_one_key_and_is_exact():
    # Two keys make a straight line; with ease it is linear then quadratic in
    # time, so one key where deceleration starts makes two exact cubics.
    eased = curves.eased_kochanek_bartels([0.0, 10.0], [0.0, 1.0], ease_to=[0.0, 0.25])
    fit = curves.fit_cubics(eased, 1e-9)
    assert fit.inserted.tolist() == [1]
    np.testing.assert_allclose(fit.spline.knots, [0.0, 7.5, 10.0])
    assert fit.max_error < 1e-12
    # A loose tolerance accepts the segment's own cubic.
    assert curves.fit_cubics(eased, 1.0).inserted.tolist() == [0]


def test_fit_cubics_copies_uneased_segments_exactly():
    times, values, t, c, b = random_keys(4, 5)
    eased = curves.eased_kochanek_bartels(times, values, t, c, b)
    fit = curves.fit_cubics(eased, 1e-9)
    np.testing.assert_array_equal(fit.spline.control, eased.spline.control)
    assert fit.inserted.sum() == 0


@pytest.mark.parametrize("kwargs, message", [
    (dict(times=[0, 1], values=[1.0, 2.0, 3.0]), "one entry per key"),
    (dict(times=[0, 0, 1], values=[1.0, 2.0, 3.0]), "increase strictly"),
    (dict(times=[0], values=[1.0]), "at least 2"),
    (dict(times=[0, 1, 2], values=[1.0, np.inf, 3.0]), "NaN or infinite"),
    (dict(times=[0, 1, 2], values=[1.0, 2.0, 3.0], tension=1.5), r"tension must lie in \[-1, 1\], got 1.5"),
    (dict(times=[0, 1, 2], values=[1.0, 2.0, 3.0], bias=[0, 0, -2]), "bias must lie"),
    (dict(times=[0, 1, 2], values=[1.0, 2.0, 3.0], continuity=[0, 0]), "one per key"),
    (dict(times=[0, 1, 2], values=[1.0, 2.0, 3.0], rule="bent"), "rule must be one of"),
])
def test_bad_keys_raise(kwargs, message):
    with pytest.raises(InvalidInputError, match=message):
        curves.kochanek_bartels(**kwargs)


def test_bad_ease_and_tolerance_raise():
    with pytest.raises(InvalidInputError, match="ease_to must lie in"):
        curves.eased_kochanek_bartels([0, 1], [0.0, 1.0], ease_to=[0, 1.2])
    eased = curves.eased_kochanek_bartels([0, 1], [0.0, 1.0], ease_to=[0, 0.5])
    with pytest.raises(InvalidInputError, match="tolerance must be positive"):
        curves.fit_cubics(eased, 0.0)
