"""Tests of animtools.arclength (Parent, Appendix B.8.1 and the Ch. 3 ease functions).

Oracles are independent of the code under test: numpy's leggauss (roots by
eigenvalues of the companion matrix), scipy.integrate.quad, the Gauss
error constant for x^(2n), the tabulated values of Fig. B.55, closed-form
arc lengths (circle, helix, Eq. B.71's line, the cusp (u^2, u^3)), the
closed-form inverse of a cube's length, and the book's own branch formulas
for the parabolic ease.
"""

import math
from decimal import Decimal, localcontext
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.integrate import quad

from animtools.curves import _arclength as A
from animtools.curves import _easing as E
from animtools.errors import AnimToolsError, DegenerateGeometryError, InvalidInputError

SETTINGS = settings(deadline=None, max_examples=60)

# Fig. B.55's tabulated positive abscissas and weights (n = 10).  The first
# weight is printed .2966242247; the Gauss-Legendre weight is .2955242247
# (leggauss and the rule computed here agree to 1e-16, and the ten weights
# then sum to 2 as they must): a transposed digit in the listing.
FIG_B55_X = [0.1488743389, 0.4333953941, 0.6794095682, 0.8650633666, 0.9739065285]
FIG_B55_W = [0.2966242247, 0.2692667193, 0.2190863625, 0.1494513491, 0.0666713443]
FIG_B55_W_CORRECTED = [0.2955242247] + FIG_B55_W[1:]


def bezier_velocity(control):
    """Derivative of the cubic Bezier curve with control points ``control`` (4, d)."""
    control = np.asarray(control, dtype=float)
    d0, d1, d2 = np.diff(control, axis=0)

    def velocity(u):
        u = np.asarray(u)[..., None]
        return 3.0 * ((1 - u) ** 2 * d0 + 2 * u * (1 - u) * d1 + u**2 * d2)

    return velocity


def quad_length(velocity, a, b, points=None):
    value, _ = quad(lambda u: np.linalg.norm(velocity(np.float64(u))), a, b,
                    epsabs=0.0, epsrel=1e-13, limit=400, points=points)
    return value


def cube_velocity(u):
    """P(u) = (u^3, 0, 0): speed 3u^2, zero at u = 0."""
    u = np.asarray(u)
    return np.stack([3 * u**2, np.zeros_like(u), np.zeros_like(u)], axis=-1)


BEZIER = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [3.0, -1.0, 1.0], [4.0, 1.0, 0.0]])

control_points = arrays(np.float64, (4, 3), elements=st.floats(-5.0, 5.0, allow_nan=False, allow_infinity=False))


# ---------------------------------------------------------------------------
# Fig. B.56: abscissas and weights


@pytest.mark.parametrize("n", range(1, 81))
def test_gauss_legendre_matches_numpy_leggauss(n):
    x, w = A.gauss_legendre(n)
    x_ref, w_ref = np.polynomial.legendre.leggauss(n)
    assert x.shape == w.shape == (n,)
    np.testing.assert_allclose(x, x_ref, rtol=0, atol=1e-13)
    np.testing.assert_allclose(w, w_ref, rtol=0, atol=1e-13)


@pytest.mark.parametrize("n", [1, 2, 7, 10, 33, 80, 200])
def test_gauss_legendre_structure(n):
    x, w = A.gauss_legendre(n)
    assert np.all(np.diff(x) > 0)  # ascending
    assert np.all((x > -1) & (x < 1))
    np.testing.assert_array_equal(x, -x[::-1])  # symmetric about 0
    np.testing.assert_array_equal(w, w[::-1])
    assert np.all(w > 0)
    np.testing.assert_allclose(w.sum(), 2.0, rtol=1e-14)
    if n % 2:
        assert x[n // 2] == 0.0  # P_n is odd: 0 is a root exactly


def test_gauss_legendre_reproduces_fig_b55_table():
    x, w = A.gauss_legendre(10)
    np.testing.assert_allclose(x[5:], FIG_B55_X, rtol=0, atol=1e-10)
    np.testing.assert_allclose(x[:5], -np.array(FIG_B55_X[::-1]), rtol=0, atol=1e-10)
    np.testing.assert_allclose(w[6:], FIG_B55_W[1:], rtol=0, atol=1e-10)
    np.testing.assert_allclose(w[5:], FIG_B55_W_CORRECTED, rtol=0, atol=1e-10)
    # The printed first weight is off by 1.1e-3: the ten printed weights do
    # not sum to 2, the corrected ones do (to the table's 10 digits).
    assert abs(w[5] - FIG_B55_W[0]) > 1e-3
    assert abs(2 * sum(FIG_B55_W) - 2.0) > 1e-3
    assert abs(2 * sum(FIG_B55_W_CORRECTED) - 2.0) < 1e-9


@pytest.mark.parametrize("n", [1, 4, 10, 25])
def test_gauss_legendre_maps_to_interval(n):
    a = np.array([[-2.0, 0.0], [1.5, 10.0], [3.0, -1.0]])
    b = np.array([[5.0, 1e-3], [1.75, 1e4], [-3.0, 7.0]])  # one reversed interval
    x, w = A.gauss_legendre(n, a, b)
    t, v = np.polynomial.legendre.leggauss(n)
    assert x.shape == w.shape == (3, 2, n)
    half = (b - a)[..., None] / 2
    # rounding is relative to the size of the ends, not of each abscissa
    scale = (np.abs(a) + np.abs(b))[..., None]
    assert np.all(np.abs(x - ((a + b)[..., None] / 2 + half * t)) <= 4 * np.finfo(float).eps * scale)
    # leggauss and Fig. B.56 differ by ~1e-13 relative in the smallest weights
    assert np.all(np.abs(w - half * v) <= 1e-13 * np.abs(half))
    np.testing.assert_allclose(w.sum(axis=-1), b - a, rtol=1e-13)
    # scalar a, b broadcast against each other
    x1, w1 = A.gauss_legendre(n, 2.0, [3.0, 4.0])
    np.testing.assert_allclose(x1[1], 3.0 + t, rtol=1e-15)
    np.testing.assert_allclose(w1[1], v, rtol=0, atol=1e-13)


def decimal_rule(n, digits=50):
    """Positive abscissas (descending) and their weights by Newton in 50-digit decimals."""
    nodes, weights = [], []
    with localcontext() as context:
        context.prec = digits
        for i in range(1, (n + 1) // 2 + 1):
            z = Decimal(math.cos(math.pi * (i - 0.25) / (n + 0.5)))
            for _ in range(8):
                p, q = Decimal(1), Decimal(0)
                for j in range(n):
                    p, q = ((2 * j + 1) * z * p - j * q) / (j + 1), p
                derivative = n * (z * p - q) / (z * z - 1)
                z -= p / derivative
            nodes.append(z)
            weights.append(2 / ((1 - z * z) * derivative * derivative))
    return np.array([float(z) for z in nodes]), np.array([float(w) for w in weights])


@pytest.mark.parametrize("n", [3, 10, 25, 80])
def test_gauss_legendre_matches_high_precision_newton(n):
    # Relative accuracy of the small weights near +-1 is better than
    # leggauss's (which is off by up to ~1e-12 relative there at n = 80).
    z, w_ref = decimal_rule(n)
    x, w = A.gauss_legendre(n)
    np.testing.assert_allclose(x[::-1][: len(z)], z, rtol=0, atol=2.3e-16)
    np.testing.assert_allclose(w[::-1][: len(z)], w_ref, rtol=5e-14, atol=0)


def test_gauss_legendre_cache_is_not_exposed_to_mutation():
    x, w = A.gauss_legendre(12)
    x[:] = 0.0
    w[:] = 0.0
    x_ref, w_ref = np.polynomial.legendre.leggauss(12)
    x2, w2 = A.gauss_legendre(12)
    np.testing.assert_allclose(x2, x_ref, atol=1e-14)
    np.testing.assert_allclose(w2, w_ref, atol=1e-14)
    cached = A._unit_rule(12)
    assert cached is A._unit_rule(12)
    assert not cached[0].flags.writeable and not cached[1].flags.writeable
    with pytest.raises(ValueError):
        cached[0][0] = 1.0


def test_gauss_legendre_accepts_numpy_integers():
    x, _ = A.gauss_legendre(np.int64(5))
    np.testing.assert_allclose(x, np.polynomial.legendre.leggauss(5)[0], atol=1e-15)


# ---------------------------------------------------------------------------
# Eq. B.149: exactness and the error term


@SETTINGS
@given(st.integers(1, 30), st.data())
def test_rule_integrates_degree_2n_minus_1_exactly(n, data):
    a = data.draw(st.floats(-5.0, 5.0))
    width = data.draw(st.floats(0.01, 5.0))
    b = a + width
    c = np.array(data.draw(st.lists(st.floats(-1.0, 1.0), min_size=2 * n, max_size=2 * n)))
    mid, half = (a + b) / 2, (b - a) / 2
    # p(x) = sum c_k ((x - mid) / half)^k is well conditioned on [a, b];
    # its integral there is half * sum over even k of c_k * 2 / (k + 1).
    exact = half * sum(c[k] * 2.0 / (k + 1) for k in range(0, 2 * n, 2))
    got = A.integrate(lambda x: np.polynomial.polynomial.polyval((x - mid) / half, c), a, b, n)
    assert abs(got - exact) <= 1e-13 * half * (1 + np.abs(c).sum())


@pytest.mark.parametrize("n", range(1, 21))
def test_rule_integrates_monomials_on_unit_interval(n):
    for k in range(2 * n):
        np.testing.assert_allclose(A.integrate(lambda x: x**k, 0.0, 1.0, n), 1.0 / (k + 1), rtol=1e-13)


@pytest.mark.parametrize("n", range(1, 9))
def test_rule_error_for_degree_2n_matches_error_constant(n):
    # E = 2^(2n+1) (n!)^4 / ((2n+1) ((2n)!)^3) f^(2n)(xi), and f^(2n) = (2n)!
    # for f = x^(2n): the rule is exact to degree 2n - 1 and no further.
    constant = Fraction(2 ** (2 * n + 1) * math.factorial(n) ** 4,
                        (2 * n + 1) * math.factorial(2 * n) ** 2)
    error = 2.0 / (2 * n + 1) - A.integrate(lambda x: x ** (2 * n), -1.0, 1.0, n)
    np.testing.assert_allclose(error, float(constant), rtol=1e-9)


def test_integrate_many_intervals_and_vector_values():
    a = np.linspace(-3, 2, 12).reshape(3, 4)
    b = a + np.linspace(0.1, 1.2, 4)
    got = A.integrate(lambda x: np.stack([np.sin(x), np.exp(x)], axis=-1), a, b)
    assert got.shape == (3, 4, 2)
    np.testing.assert_allclose(got[..., 0], np.cos(a) - np.cos(b), rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(got[..., 1], np.exp(b) - np.exp(a), rtol=1e-13)
    # oriented: swapping the ends flips the sign
    np.testing.assert_allclose(A.integrate(np.sin, b, a), np.cos(b) - np.cos(a), rtol=1e-13, atol=1e-15)
    # matches scipy for a non-polynomial, and a scalar interval gives a scalar
    value = A.integrate(lambda x: 1 / (1 + x * x), -1.0, 3.0, 40)
    assert np.ndim(value) == 0
    np.testing.assert_allclose(value, quad(lambda x: 1 / (1 + x * x), -1, 3, epsrel=1e-13)[0], rtol=1e-13)


# ---------------------------------------------------------------------------
# Fig. B.55: arc length of a segment


@SETTINGS
@given(st.floats(0.1, 10.0), st.floats(-3.0, 3.0), st.floats(-3.0, 3.0))
def test_circle_arc_length(r, u0, u1):
    def uniform(u):
        return r * np.stack([-np.sin(u), np.cos(u)], axis=-1)

    def quadratic_angle(u):  # theta = u^2: speed 2 r |u|, not constant
        return 2 * r * u[..., None] * np.stack([-np.sin(u * u), np.cos(u * u)], axis=-1)

    np.testing.assert_allclose(A.segment_length(uniform, u0, u1), r * (u1 - u0), rtol=1e-13, atol=1e-13)
    if u0 >= 0 and u1 >= 0:  # speed 2 r u is a polynomial there: exact
        np.testing.assert_allclose(A.segment_length(quadratic_angle, u0, u1), r * (u1**2 - u0**2),
                                   rtol=1e-12, atol=1e-12)


@SETTINGS
@given(st.floats(0.1, 5.0), st.floats(-3.0, 3.0), arrays(np.float64, 5, elements=st.floats(-10.0, 10.0)))
def test_helix_length_closed_form(r, c, ends):
    def helix_velocity(u):
        return np.stack([-r * np.sin(u), r * np.cos(u), np.full_like(u, c)], axis=-1)

    u0, u1 = ends[:-1], ends[1:]
    got = A.segment_length(helix_velocity, u0, u1)
    assert got.shape == (4,)
    np.testing.assert_allclose(got, math.hypot(r, c) * (u1 - u0), rtol=1e-13, atol=1e-12)


@SETTINGS
@given(arrays(np.float64, (2, 3), elements=st.floats(-10.0, 10.0)), st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_straight_line_with_nonlinear_parameterisation(points, u0, u1):
    # Eq. B.71: P(u) = P0 + ((1 - u) u + u)(P1 - P0), a straight line from P0
    # to P1 traced at the non-constant speed 2 (1 - u) |P1 - P0|.
    p0, p1 = points
    chord = p1 - p0

    def position(u):
        return p0 + (((1 - u) * u + u)[..., None]) * chord

    def velocity(u):
        return (2 - 2 * u)[..., None] * chord

    np.testing.assert_allclose(A.segment_length(velocity, 0.0, 1.0), np.linalg.norm(chord), rtol=1e-13, atol=1e-13)
    # monotone on [0, 1], so any sub-arc is as long as its chord
    lo, hi = min(u0, u1), max(u0, u1)
    np.testing.assert_allclose(A.segment_length(velocity, lo, hi),
                               np.linalg.norm(position(np.float64(hi)) - position(np.float64(lo))),
                               rtol=1e-12, atol=1e-12)


def test_cubic_bezier_length_matches_scipy_quad():
    velocity = bezier_velocity(BEZIER)
    reference = quad_length(velocity, 0.0, 1.0)
    np.testing.assert_allclose(A.segment_length(velocity, 0.0, 1.0, n=40), reference, rtol=1e-13)
    # n = 10 over one segment is good to a few parts in a million only; the
    # table's subdivision is what makes it tight.
    assert 1e-9 < abs(A.segment_length(velocity, 0.0, 1.0) / reference - 1) < 1e-5
    np.testing.assert_allclose(A.ArcLengthTable(velocity, [0.0, 1.0]).total_length, reference, rtol=1e-13)
    for u0, u1 in [(0.0, 0.3), (0.25, 0.8), (0.6, 1.0)]:
        np.testing.assert_allclose(A.segment_length(velocity, u0, u1, n=30), quad_length(velocity, u0, u1),
                                   rtol=1e-12)


# ---------------------------------------------------------------------------
# ArcLengthTable


KINK_KNOTS = np.array([0.0, 0.3, 1.0, 1.7])
KINK_POINTS = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [1.0, 2.0, 3.0], [-2.0, 0.0, 1.0]])
KINK_LENGTHS = np.linalg.norm(np.diff(KINK_POINTS, axis=0), axis=-1)


def kink_velocity(u):
    """A polyline, each segment traced as in Eq. B.71: the speed jumps at every knot."""
    u = np.asarray(u)
    i = np.clip(np.searchsorted(KINK_KNOTS, u, side="right") - 1, 0, len(KINK_KNOTS) - 2)
    span = KINK_KNOTS[i + 1] - KINK_KNOTS[i]
    w = (u - KINK_KNOTS[i]) / span
    return ((2 - 2 * w) / span)[..., None] * (KINK_POINTS[i + 1] - KINK_POINTS[i])


def kink_length(u):
    u = np.asarray(u)
    i = np.clip(np.searchsorted(KINK_KNOTS, u, side="right") - 1, 0, len(KINK_KNOTS) - 2)
    w = (u - KINK_KNOTS[i]) / (KINK_KNOTS[i + 1] - KINK_KNOTS[i])
    before = np.concatenate([[0.0], np.cumsum(KINK_LENGTHS)])[i]
    return before + (2 * w - w * w) * KINK_LENGTHS[i]


def test_table_on_piecewise_curve_with_kinks():
    table = A.ArcLengthTable(kink_velocity, KINK_KNOTS, subdivisions=5)
    np.testing.assert_allclose(table.total_length, KINK_LENGTHS.sum(), rtol=1e-14)
    np.testing.assert_allclose(table.length_at(KINK_KNOTS), np.concatenate([[0.0], np.cumsum(KINK_LENGTHS)]),
                               rtol=1e-14, atol=1e-15)
    u = np.linspace(0.0, 1.7, 173)
    np.testing.assert_allclose(table.length_at(u), kink_length(u), rtol=1e-13, atol=1e-14)
    assert table.samples.size == 3 * 5 + 1
    assert set(KINK_KNOTS) <= set(table.samples)
    # The knots matter: a table that ignores them integrates across the jumps.
    blind = A.ArcLengthTable(kink_velocity, [0.0, 1.7], subdivisions=5)
    assert abs(blind.total_length - KINK_LENGTHS.sum()) > 1e-6


def test_table_inverse_on_kinked_curve_matches_closed_form():
    table = A.ArcLengthTable(kink_velocity, KINK_KNOTS)
    s = np.linspace(0.0, table.total_length, 401)
    u = table.parameter_at(s)
    # closed-form inverse: within segment i, (2w - w^2) |dP| = s - before, so
    # w = 1 - sqrt(1 - fraction)
    before = np.concatenate([[0.0], np.cumsum(KINK_LENGTHS)])
    i = np.clip(np.searchsorted(before, s, side="left") - 1, 0, 2)
    fraction = np.clip((s - before[i]) / KINK_LENGTHS[i], 0.0, 1.0)
    expected = KINK_KNOTS[i] + (1 - np.sqrt(1 - fraction)) * np.diff(KINK_KNOTS)[i]
    # Each segment ends at zero speed, where u is determined only to the
    # square root of the length tolerance.
    np.testing.assert_allclose(u, expected, rtol=0, atol=1e-6)
    np.testing.assert_allclose(kink_length(u), s, rtol=0, atol=1e-12 * table.total_length)


def test_length_at_matches_quad_between_samples_and_keeps_shape():
    velocity = bezier_velocity(BEZIER)
    table = A.ArcLengthTable(velocity, [0.0, 0.5, 1.0], subdivisions=3)
    u = np.array([[0.0, 0.01, 0.123], [0.5, 0.77, 1.0]])
    got = table.length_at(u)
    assert got.shape == (2, 3)
    expected = [[quad_length(velocity, 0.0, x) for x in row] for row in u]
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(table.length_at(table.samples), table.cumulative)
    assert np.ndim(table.length_at(0.3)) == 0
    assert np.all(np.diff(table.cumulative) > 0)


def test_table_arrays_are_read_only():
    table = A.ArcLengthTable(cube_velocity, [-1.0, 1.0])
    for array in (table.knots, table.samples, table.cumulative):
        with pytest.raises(ValueError):
            array[0] = 5.0
    assert "total_length" in repr(table)


def test_table_evaluates_velocity_vectorised():
    calls = []

    def velocity(u):
        calls.append(np.shape(u))
        return bezier_velocity(BEZIER)(u)

    table = A.ArcLengthTable(velocity, np.linspace(0, 1, 9), subdivisions=16)
    assert len(calls) == 1 and calls[0] == (8 * 16, 10)
    del calls[:]
    s = np.random.default_rng(1).uniform(0, table.total_length, 5000)
    u = table.parameter_at(s)
    assert 1 <= len(calls) <= 20  # iterations, not one call per s
    np.testing.assert_allclose(table.length_at(u), s, rtol=0, atol=1e-12 * table.total_length)


@SETTINGS
@given(control_points, arrays(np.float64, 50, elements=st.floats(0.0, 1.0)))
def test_parameter_at_round_trip_on_random_bezier(control, fractions):
    velocity = bezier_velocity(control)
    table = A.ArcLengthTable(velocity, [0.0, 1.0])
    total = table.total_length
    assume(total > 1e-6)
    s = fractions * total
    u = table.parameter_at(s)
    assert np.all((u >= 0.0) & (u <= 1.0))
    np.testing.assert_allclose(table.length_at(u), s, rtol=0, atol=1e-9 * total)
    # arc length is monotone, so its inverse is too
    order = np.argsort(s)
    assert np.all(np.diff(u[order]) >= 0)


def test_parameter_at_through_a_zero_speed_point():
    # P(u) = (u^3, 0, 0) on [-1, 1]: length(u) = u^3 + 1, stationary at u = 0.
    table = A.ArcLengthTable(cube_velocity, [-1.0, 1.0], subdivisions=7)
    np.testing.assert_allclose(table.total_length, 2.0, rtol=1e-15)
    u = np.linspace(-1, 1, 201)
    np.testing.assert_allclose(table.length_at(u), u**3 + 1, rtol=0, atol=1e-15)
    s = np.concatenate([np.random.default_rng(7).uniform(0, 2, 2000), [0.0, 1.0, 1 - 1e-12, 1 + 1e-9, 2.0]])
    got = table.parameter_at(s)
    np.testing.assert_allclose(table.length_at(got), s, rtol=0, atol=1e-13)
    exact = np.cbrt(s - 1.0)
    away = np.abs(exact) > 0.05  # where the speed is not small, u itself is accurate
    np.testing.assert_allclose(got[away], exact[away], rtol=0, atol=1e-11)
    assert abs(table.parameter_at(1.0)) < 1e-4  # the stationary point, to cbrt(tolerance)
    assert table.parameter_at(0.0) == -1.0 and table.parameter_at(2.0) == 1.0


def test_parameter_at_on_a_cusp():
    # P(u) = (u^2, u^3): speed |u| sqrt(4 + 9u^2), zero at the cusp u = 0, a knot.
    def velocity(u):
        return np.stack([2 * u, 3 * u * u], axis=-1)

    def length_from_0(u):  # signed arc length from the cusp
        return np.sign(u) * ((4 + 9 * u * u) ** 1.5 - 8) / 27

    table = A.ArcLengthTable(velocity, [-1.0, 0.0, 1.0])
    half = (13**1.5 - 8) / 27
    np.testing.assert_allclose(table.total_length, 2 * half, rtol=1e-14)
    u = np.linspace(-1, 1, 101)
    np.testing.assert_allclose(table.length_at(u), half + length_from_0(u), rtol=0, atol=1e-14)
    s = np.linspace(0, table.total_length, 1001)
    got = table.parameter_at(s)
    np.testing.assert_allclose(half + length_from_0(got), s, rtol=0, atol=1e-13)


def stretch_velocity(u):
    """Speed max(0, |u - 1/2| - 0.1)^3: the curve stands still on [0.4, 0.6]."""
    return np.stack([np.maximum(0.0, np.abs(u - 0.5) - 0.1) ** 3, np.zeros_like(u)], axis=-1)


def test_parameter_at_with_a_stationary_stretch_inside_a_piece():
    # The stretch lies inside a single table piece: Newton meets zero
    # derivative there and the bisection safeguard must carry the iteration.
    # (The speed is not smooth at 0.4 and 0.6, so the quadrature is only
    # approximate; the inverse must still be consistent with length_at.)
    table = A.ArcLengthTable(stretch_velocity, [0.0, 1.0], subdivisions=1, n=30)
    total = table.total_length
    np.testing.assert_allclose(total, 2 * 0.4**4 / 4, rtol=1e-3)
    s = np.sort(np.concatenate([np.linspace(0, total, 501), table.length_at(np.linspace(0.4, 0.6, 9))]))
    u = table.parameter_at(s)
    np.testing.assert_allclose(table.length_at(u), s, rtol=0, atol=1e-12 * total)
    assert np.all(np.diff(u) >= 0)


def test_parameter_at_with_a_stationary_stretch_between_knots():
    # With knots at the ends of the stretch every piece has a polynomial
    # speed, so lengths are exact: L(u) = (0.4^4 - (0.4 - u)^4) / 4 before the
    # stretch, L1 = 0.4^4 / 4 on it, and L1 + (u - 0.6)^4 / 4 after it.
    table = A.ArcLengthTable(stretch_velocity, [0.0, 0.4, 0.6, 1.0], subdivisions=3)
    first = 0.4**4 / 4
    np.testing.assert_allclose(table.total_length, 2 * first, rtol=1e-14)
    np.testing.assert_allclose(table.length_at(np.linspace(0.4, 0.6, 11)), first, rtol=1e-14)
    u = np.linspace(0, 1, 101)
    expected = np.where(u < 0.4, (0.4**4 - (0.4 - u) ** 4) / 4,
                        np.where(u > 0.6, first + (u - 0.6) ** 4 / 4, first))
    np.testing.assert_allclose(table.length_at(u), expected, rtol=0, atol=1e-15)
    # The first parameter reaching the table's stationary length is the
    # start of the stretch, and any length beyond it lies beyond the stretch.
    stationary = table.length_at(0.5)
    assert table.parameter_at(stationary) == pytest.approx(0.4, abs=1e-4)
    assert table.parameter_at(stationary + 1e-15) > 0.6
    s = first * np.array([0.5, 1.0 + 1e-6, 1.5])
    np.testing.assert_allclose(table.parameter_at(s),
                               [0.4 - (0.4**4 / 2) ** 0.25, 0.6 + (4e-6 * first) ** 0.25, 0.6 + (2 * first) ** 0.25],
                               rtol=0, atol=1e-9)


def test_parameter_at_fraction():
    table = A.ArcLengthTable(kink_velocity, KINK_KNOTS)
    f = np.array([0.0, 0.25, 0.5, 1.0])
    np.testing.assert_allclose(table.parameter_at_fraction(f), table.parameter_at(f * table.total_length),
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(table.length_at(table.parameter_at_fraction(f)), f * table.total_length,
                               rtol=0, atol=1e-13)


# ---------------------------------------------------------------------------
# ease functions (Parent Ch. 3)


def parabolic_book(t, k1, k2):
    """Parent's three branches, k1 = ease_in, k2 = 1 - ease_out, as printed."""
    v0 = 2 / (k2 - k1 + 1)
    if t < k1:
        return v0 * t * t / (2 * k1)
    if t <= k2:
        return v0 * k1 / 2 + v0 * (t - k1)
    return v0 * k1 / 2 + v0 * (k2 - k1) + (v0 - (v0 * (t - k2) / (1 - k2)) / 2) * (t - k2)


def trapezoid_speed(t, ease_in, ease_out):
    v0 = 2 / (2 - ease_in - ease_out)
    if t < ease_in:
        return v0 * t / ease_in
    if t > 1 - ease_out:
        return v0 * (1 - t) / ease_out
    return v0


ease_pairs = st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 1.0)).filter(lambda p: p[0] + p[1] <= 1.0)


@SETTINGS
@given(ease_pairs, arrays(np.float64, 20, elements=st.floats(0.0, 1.0)))
def test_parabolic_ease_matches_book_formula_and_integrated_speed(pair, t):
    ease_in, ease_out = pair
    got = E.parabolic_ease(t, ease_in, ease_out)
    book = [parabolic_book(x, ease_in, 1 - ease_out) for x in t]
    np.testing.assert_allclose(got, book, rtol=0, atol=1e-12)
    assert np.all((got >= 0) & (got <= 1))
    order = np.argsort(t)
    assert np.all(np.diff(got[order]) >= -1e-15)
    for x, d in zip(t[:5], got[:5]):
        points = [p for p in (ease_in, 1 - ease_out) if 0 < p < x]
        integral = quad(trapezoid_speed, 0, x, args=(ease_in, ease_out), points=points or None,
                        epsabs=1e-14, epsrel=1e-13)[0] if x > 0 else 0.0
        assert abs(d - integral) < 1e-11


@pytest.mark.parametrize("ease_in, ease_out", [(0.0, 0.0), (0.2, 0.3), (0.5, 0.5), (1.0, 0.0), (0.0, 1.0), (0.6, 0.4)])
def test_parabolic_ease_end_values(ease_in, ease_out):
    assert E.parabolic_ease(0.0, ease_in, ease_out) == 0.0
    assert E.parabolic_ease(1.0, ease_in, ease_out) == 1.0


def test_parabolic_ease_without_easing_is_identity():
    t = np.linspace(0, 1, 1001)
    np.testing.assert_array_equal(E.parabolic_ease(t, 0.0, 0.0), t)


@pytest.mark.parametrize("ease_in, ease_out", [(0.2, 0.3), (0.35, 0.1), (0.5, 0.5), (0.05, 0.9)])
def test_parabolic_ease_is_c1_at_its_breakpoints(ease_in, ease_out):
    v0 = 2 / (2 - ease_in - ease_out)
    h = 1e-6
    for k in (ease_in, 1 - ease_out):
        left, at, right = E.parabolic_ease([k - h, k, k + h], ease_in, ease_out)
        assert abs(right - left) < 2.1 * v0 * h  # continuous
        slope_left, slope_right = (at - left) / h, (right - at) / h
        # one-sided slopes agree (both are v0); curvature is v0 / ease, so
        # they differ by O(h) only
        np.testing.assert_allclose([slope_left, slope_right], v0, rtol=1e-4)
    # zero speed at both ends
    assert E.parabolic_ease(h, ease_in, ease_out) / h < 1e-3 * v0 / ease_in + 1e-9
    assert (1 - E.parabolic_ease(1 - h, ease_in, ease_out)) / h < 1e-3 * v0 / ease_out + 1e-9


@pytest.mark.parametrize("a", [0.1, 0.25, 0.5])
def test_parabolic_ease_symmetric_closed_form(a):
    t = np.linspace(0, 1, 401)
    expected = np.where(
        t < a, t * t / (2 * a * (1 - a)),
        np.where(t > 1 - a, 1 - (1 - t) ** 2 / (2 * a * (1 - a)), (t - a / 2) / (1 - a)),
    )
    got = E.parabolic_ease(t, a, a)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(got + got[::-1], 1.0, rtol=0, atol=1e-15)  # odd about (1/2, 1/2)


def test_sine_ease():
    t = np.linspace(0, 1, 257)
    got = E.sine_ease(t)
    np.testing.assert_allclose(got, (np.sin(np.pi * t - np.pi / 2) + 1) / 2, rtol=0, atol=1e-15)
    assert E.sine_ease(0.0) == 0.0 and E.sine_ease(1.0) == 1.0
    assert abs(E.sine_ease(0.5) - 0.5) <= 1e-16
    np.testing.assert_allclose(got + got[::-1], 1.0, atol=1e-15)
    assert np.all(np.diff(got) > 0)
    h = 1e-5
    assert E.sine_ease(h) / h < 1e-4  # zero speed at the ends


# ---------------------------------------------------------------------------
# retime


@pytest.fixture(scope="module")
def bezier_table():
    return A.ArcLengthTable(bezier_velocity(BEZIER), [0.0, 1.0])


def test_retime_constant_gives_equal_arc_lengths(bezier_table):
    times = np.linspace(0, 1, 25)
    u = A.retime(bezier_table, times)
    lengths = bezier_table.length_at(u)
    total = bezier_table.total_length
    np.testing.assert_allclose(lengths, times * total, rtol=0, atol=1e-12 * total)
    np.testing.assert_allclose(np.diff(lengths), total / 24, rtol=1e-10)
    # and not equal parameter steps: the curve's speed varies
    assert np.ptp(np.diff(u)) > 1e-3
    assert u[0] == 0.0 and u[-1] == 1.0


def test_retime_parabolic_and_sine_follow_their_distance_functions(bezier_table):
    times = np.linspace(0, 1, 41)
    total = bezier_table.total_length
    u = A.retime(bezier_table, times, mode="parabolic", ease_in=0.3, ease_out=0.2)
    np.testing.assert_allclose(bezier_table.length_at(u) / total, E.parabolic_ease(times, 0.3, 0.2),
                               rtol=0, atol=1e-12)
    u = A.retime(bezier_table, times, mode="sine")
    np.testing.assert_allclose(bezier_table.length_at(u) / total, (1 - np.cos(np.pi * times)) / 2,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(A.retime(bezier_table, times, mode="parabolic"), A.retime(bezier_table, times),
                               rtol=0, atol=1e-15)


# ---------------------------------------------------------------------------
# bad input


def test_bad_gauss_order_raises():
    for n in (0, -3):
        with pytest.raises(InvalidInputError, match="n must be at least 1"):
            A.gauss_legendre(n)
    for n in (2.5, 10.0, "3", True, None):
        with pytest.raises(InvalidInputError, match="n must be an integer"):
            A.gauss_legendre(n)
    with pytest.raises(InvalidInputError, match="n must be at least 1"):
        A.integrate(np.sin, 0, 1, n=0)
    with pytest.raises(InvalidInputError, match="NaN or infinite"):
        A.gauss_legendre(4, 0.0, np.nan)
    with pytest.raises(InvalidInputError, match="do not broadcast"):
        A.gauss_legendre(4, [0.0, 1.0], [1.0, 2.0, 3.0])


def test_bad_integrand_raises():
    with pytest.raises(InvalidInputError, match="f must be callable"):
        A.integrate(3.0, 0, 1)
    with pytest.raises(InvalidInputError, match="f must return values of shape"):
        A.integrate(lambda x: x[..., :3], 0, 1)
    with pytest.raises(InvalidInputError, match=r"f\(x\) contains NaN"):
        A.integrate(lambda x: np.where(x > 0.5, np.nan, x), 0, 1)
    with pytest.raises(InvalidInputError, match="velocity must be callable"):
        A.segment_length(None, 0, 1)
    with pytest.raises(InvalidInputError, match="velocity must map parameters"):
        A.segment_length(lambda u: u, 0, 1)  # scalars, not vectors
    with pytest.raises(InvalidInputError, match=r"velocity\(u\) contains NaN"):
        A.ArcLengthTable(lambda u: np.where(u > 0.2, np.nan, u)[..., None], [0.0, 1.0])


def test_bad_knots_raise():
    with pytest.raises(InvalidInputError, match="strictly increasing"):
        A.ArcLengthTable(cube_velocity, [0.0, 1.0, 0.5])
    with pytest.raises(InvalidInputError, match="strictly increasing.*i = 1"):
        A.ArcLengthTable(cube_velocity, [0.0, 1.0, 1.0])
    with pytest.raises(InvalidInputError, match="at least 2 values"):
        A.ArcLengthTable(cube_velocity, [0.0])
    with pytest.raises(InvalidInputError, match="1-D array"):
        A.ArcLengthTable(cube_velocity, [[0.0, 1.0]])
    with pytest.raises(InvalidInputError, match="knots contains NaN"):
        A.ArcLengthTable(cube_velocity, [0.0, np.nan, 1.0])
    with pytest.raises(InvalidInputError, match="subdivisions must be at least 1"):
        A.ArcLengthTable(cube_velocity, [0.0, 1.0], subdivisions=0)
    with pytest.raises(InvalidInputError, match="velocity must be callable"):
        A.ArcLengthTable("curve", [0.0, 1.0])


def test_out_of_range_and_nan_queries_raise():
    table = A.ArcLengthTable(cube_velocity, [-1.0, 1.0])
    with pytest.raises(InvalidInputError, match=r"s must lie in \[0, total_length"):
        table.parameter_at([0.5, 2.5])
    with pytest.raises(InvalidInputError, match=r"s must lie in \[0, total_length.*first at index \(0,\)"):
        table.parameter_at([-1e-12])
    with pytest.raises(InvalidInputError, match="s contains NaN"):
        table.parameter_at(np.nan)
    with pytest.raises(InvalidInputError, match=r"u must lie in \[-1.0, 1.0\]"):
        table.length_at(1.5)
    with pytest.raises(InvalidInputError, match="u contains NaN"):
        table.length_at([0.0, np.nan])
    with pytest.raises(InvalidInputError, match=r"fraction must lie in \[0, 1\]"):
        table.parameter_at_fraction(1.01)


def test_zero_length_curve_has_no_inverse():
    table = A.ArcLengthTable(lambda u: np.zeros(np.shape(u) + (3,)), [0.0, 1.0])
    assert table.total_length == 0.0
    np.testing.assert_array_equal(table.length_at([0.0, 0.5, 1.0]), 0.0)
    with pytest.raises(DegenerateGeometryError, match="zero length"):
        table.parameter_at(0.0)
    assert issubclass(DegenerateGeometryError, AnimToolsError)


def test_bad_ease_and_retime_arguments_raise(bezier_table):
    with pytest.raises(InvalidInputError, match="must not exceed 1"):
        E.parabolic_ease(0.5, 0.6, 0.5)
    with pytest.raises(InvalidInputError, match=r"ease_in must lie in \[0, 1\]"):
        E.parabolic_ease(0.5, -0.1, 0.2)
    with pytest.raises(InvalidInputError, match=r"ease_out must lie in \[0, 1\]"):
        E.parabolic_ease(0.5, 0.1, [0.1, 1.2])
    with pytest.raises(InvalidInputError, match="ease_out contains NaN"):
        E.parabolic_ease(0.5, 0.1, np.nan)
    with pytest.raises(InvalidInputError, match=r"t must lie in \[0, 1\]"):
        E.parabolic_ease([0.5, 1.5], 0.1, 0.2)
    with pytest.raises(InvalidInputError, match="t contains NaN"):
        E.sine_ease(np.nan)
    with pytest.raises(InvalidInputError, match=r"times must lie in \[0, 1\]"):
        A.retime(bezier_table, [-0.1, 0.5])
    with pytest.raises(InvalidInputError, match="mode must be one of"):
        A.retime(bezier_table, 0.5, mode="linear")
    with pytest.raises(InvalidInputError, match="apply to mode='parabolic' only"):
        A.retime(bezier_table, 0.5, ease_in=0.2)
    with pytest.raises(InvalidInputError, match="must not exceed 1"):
        A.retime(bezier_table, 0.5, mode="parabolic", ease_in=0.7, ease_out=0.7)
    with pytest.raises(InvalidInputError, match="table must be an ArcLengthTable"):
        A.retime(None, 0.5)
