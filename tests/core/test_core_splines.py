"""Matrix-form curves of B.5 against closed forms, scipy and each other."""

import numpy as np
import pytest
import scipy.interpolate
from hypothesis import given
from hypothesis import strategies as st

from animtools import curves
from animtools.errors import DegenerateGeometryError, InvalidInputError

seeds = st.integers(0, 2**32 - 1)


def random_points(seed, n, d=3):
    return np.random.default_rng(seed).normal(size=(n, d))


def test_power_basis_and_its_derivatives():
    u = np.array([0.0, 0.5, 2.0])
    np.testing.assert_allclose(curves.power_basis(u), np.stack([u**3, u**2, u, np.ones(3)], -1))
    np.testing.assert_allclose(curves.power_basis(u, derivative=1), np.stack([3 * u**2, 2 * u, np.ones(3), 0 * u], -1))
    np.testing.assert_allclose(curves.power_basis(u, derivative=2), np.stack([6 * u, 2 + 0 * u, 0 * u, 0 * u], -1))


def test_linear_matrix_form_is_linear_interpolation():
    p = np.array([[0.0, 1.0], [4.0, -1.0]])
    u = np.linspace(0, 1, 7)
    np.testing.assert_allclose(curves.evaluate_matrix_form(curves.LINEAR_MATRIX, p, u),
                               (1 - u)[:, None] * p[0] + u[:, None] * p[1])


@given(seeds)
def test_hermite_matrix_meets_its_end_conditions(seed):
    p0, p1, t0, t1 = random_points(seed, 4)
    geometry = np.stack([p0, p1, t0, t1])  # B = [P_i, P_i+1, P'_i, P'_i+1] for the printed M
    form = curves.evaluate_matrix_form
    np.testing.assert_allclose(form(curves.HERMITE_MATRIX, geometry, 0.0), p0, atol=1e-14)
    np.testing.assert_allclose(form(curves.HERMITE_MATRIX, geometry, 1.0), p1, atol=1e-14)
    np.testing.assert_allclose(form(curves.HERMITE_MATRIX, geometry, 0.0, 1), t0, atol=1e-14)
    np.testing.assert_allclose(form(curves.HERMITE_MATRIX, geometry, 1.0, 1), t1, atol=1e-13)


def test_every_cubic_basis_converts_exactly_to_bezier():
    geometry = random_points(3, 4)
    u = np.linspace(0, 1, 33)
    for m in (curves.HERMITE_MATRIX, curves.CATMULL_ROM_MATRIX, curves.B_SPLINE_MATRIX,
              curves.FOUR_POINT_THIRDS_MATRIX, curves.BEZIER_MATRIX):
        bezier_points = curves.to_bezier(m, geometry)
        np.testing.assert_allclose(curves.de_casteljau(bezier_points, u),
                                   curves.evaluate_matrix_form(m, geometry, u), atol=1e-12)


def test_four_point_matrix_for_thirds_is_the_corrected_b81():
    np.testing.assert_allclose(curves.four_point_matrix([0, 1 / 3, 2 / 3, 1]), curves.FOUR_POINT_THIRDS_MATRIX,
                               atol=1e-12)


@given(seeds)
def test_four_point_form_passes_through_its_points_at_their_parameters(seed):
    rng = np.random.default_rng(seed)
    parameters = np.sort(rng.uniform(-2, 2, 4))
    if np.min(np.diff(parameters)) < 1e-2:
        parameters = np.array([-1.0, 0.0, 0.5, 2.0])
    points = random_points(seed, 4)
    m = curves.four_point_matrix(parameters)
    np.testing.assert_allclose(curves.evaluate_matrix_form(m, points, parameters), points, atol=1e-9)


def test_four_point_form_rejects_repeated_parameters():
    with pytest.raises(InvalidInputError, match="distinct"):
        curves.four_point_matrix([0, 0.5, 0.5, 1])


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5, 7])
def test_bezier_of_any_degree_matches_de_casteljau_and_scipy_bernstein(degree):
    control = random_points(degree, degree + 1)
    u = np.linspace(0, 1, 41)
    by_matrix = curves.bezier(control, u)
    np.testing.assert_allclose(by_matrix, curves.de_casteljau(control, u), atol=1e-12)
    scipy_curve = scipy.interpolate.BPoly(control[:, None, :], [0.0, 1.0])
    np.testing.assert_allclose(by_matrix, scipy_curve(u), atol=1e-12)
    np.testing.assert_allclose(curves.bezier(control, u, 1), scipy_curve.derivative()(u), atol=1e-10)


def test_cubic_bezier_end_tangents_are_three_times_the_legs():
    p = random_points(5, 4)
    np.testing.assert_allclose(curves.bezier(p, 0.0, 1), 3 * (p[1] - p[0]), atol=1e-13)
    np.testing.assert_allclose(curves.bezier(p, 1.0, 1), 3 * (p[3] - p[2]), atol=1e-13)


@given(seeds, st.integers(3, 12))
def test_catmull_rom_segments_equal_the_matrix_of_b76(seed, n):
    points = random_points(seed, n)
    curve = curves.catmull_rom(points)
    for i in range(1, n - 2):
        u = np.linspace(0, 1, 9)
        np.testing.assert_allclose(curve.evaluate(i + u),
                                   curves.evaluate_matrix_form(curves.CATMULL_ROM_MATRIX, points[i - 1:i + 3], u),
                                   atol=1e-12)
    np.testing.assert_allclose(curve.evaluate(np.arange(n)), points, atol=1e-13)
    # B.75: the interior tangent is half the chord between the neighbours.
    np.testing.assert_allclose(curve.evaluate(np.arange(1, n - 1), 1), 0.5 * (points[2:] - points[:-2]), atol=1e-12)


def test_bezier_through_points_uses_one_sixth_of_the_neighbour_chord():
    points = random_points(8, 6)
    control = curves.bezier_through_points(points)
    for i in range(1, 4):
        np.testing.assert_allclose(control[i, 1], points[i] + (points[i + 1] - points[i - 1]) / 6, atol=1e-13)
        np.testing.assert_allclose(control[i, 2], points[i + 1] - (points[i + 2] - points[i]) / 6, atol=1e-13)


def test_end_conditions():
    points = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 3.0], [4.0, 0.0]])
    natural = curves.catmull_rom(points, end="natural")
    np.testing.assert_allclose(natural.evaluate([0.0, 3.0], 2), 0.0, atol=1e-12)
    auto = curves.catmull_rom(points, end="auto")
    np.testing.assert_allclose(auto.evaluate(0.0, 1), 0.5 * (2 * points[1] - points[2] - points[0]))  # Eq. B.77
    parabolic = curves.catmull_rom(points, end="parabolic")
    # Slope at 0 of the parabola through the first three points at u = 0, 1, 2.
    np.testing.assert_allclose(parabolic.evaluate(0.0, 1), (-3 * points[0] + 4 * points[1] - points[2]) / 2)
    clamped = curves.catmull_rom(points, end="clamped", start_tangent=[1.0, 0.0], end_tangent=[0.0, -1.0])
    np.testing.assert_allclose(clamped.evaluate([0.0, 3.0], 1), [[1.0, 0.0], [0.0, -1.0]], atol=1e-12)
    with pytest.raises(InvalidInputError, match="needs start_slope and end_slope"):
        curves.catmull_rom(points, end="clamped")


def test_auto_end_condition_gives_zero_tangent_on_even_collinear_points():
    # The errata's caveat about Eq. B.77.
    curve = curves.catmull_rom(np.array([0.0, 1.0, 2.0, 3.0]), end="auto")
    assert curve.evaluate(0.0, 1) == pytest.approx(0.0)


def test_closed_curve_is_periodic_to_second_order_of_the_tangent():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]])
    curve = curves.catmull_rom(square, end="closed")
    np.testing.assert_allclose(curve.evaluate(0.0, 1), curve.evaluate(4.0, 1), atol=1e-13)
    np.testing.assert_allclose(curve.evaluate(0.0, 1), 0.5 * (square[1] - square[3]))
    with pytest.raises(InvalidInputError, match="repeat the first"):
        curves.catmull_rom(square[:-1], end="closed")


def test_bisector_tangents_are_perpendicular_to_the_bisecting_plane():
    points = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 3.0, 0.0], [2.0, 3.0, 1.0]])
    curve = curves.catmull_rom(points, tangents="bisector")
    tangent = curve.evaluate(1.0, 1)
    into, out = points[1] - points[0], points[2] - points[1]
    expected = into / np.linalg.norm(into) + out / np.linalg.norm(out)
    np.testing.assert_allclose(np.cross(tangent, expected), 0.0, atol=1e-12)
    assert np.linalg.norm(tangent) == pytest.approx(np.linalg.norm(0.5 * (points[2] - points[0])))


def test_relative_length_tangents_follow_b78_and_b79():
    points = np.array([[0.0, 0.0], [1.0, 0.0], [5.0, 0.0], [6.0, 1.0]])
    curve = curves.catmull_rom(points, tangents="relative_length")
    chord = points[2] - points[0]
    span = np.linalg.norm(chord)
    eps = 1e-9
    arriving = curve.evaluate(1.0 - eps, 1)  # end of segment 0: Eq. B.78
    leaving = curve.evaluate(1.0 + eps, 1)   # start of segment 1: Eq. B.79
    np.testing.assert_allclose(arriving, 1.0 / span * chord, atol=1e-6)
    np.testing.assert_allclose(leaving, 4.0 / span * chord, atol=1e-6)


@given(seeds, st.integers(3, 9), st.sampled_from([0.0, 0.5, 1.0]))
def test_nonuniform_catmull_rom_interpolates_with_chord_knots(seed, n, alpha):
    points = random_points(seed, n, 2)
    curve = curves.nonuniform_catmull_rom(points, alpha=alpha)
    expected_knots = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1) ** alpha)])
    np.testing.assert_allclose(curve.knots, expected_knots, rtol=1e-12)
    np.testing.assert_allclose(curve.evaluate(curve.knots), points, atol=1e-12)
    if alpha == 0.0:
        np.testing.assert_allclose(curve.control, curves.catmull_rom(points).control, atol=1e-12)


def test_centripetal_catmull_rom_matches_barry_goldman_pyramid():
    # Independent construction by repeated linear interpolation (Barry-Goldman).
    p = np.array([[0.0, 0.0], [1.0, 1.0], [1.2, 1.1], [3.0, 0.0]])
    curve = curves.nonuniform_catmull_rom(p, alpha=0.5)
    t = curve.knots
    x = np.linspace(t[1], t[2], 11)

    def lerp(a, b, ta, tb):
        return ((tb - x)[:, None] * a + (x - ta)[:, None] * b) / (tb - ta)

    a1, a2, a3 = lerp(p[0], p[1], t[0], t[1]), lerp(p[1], p[2], t[1], t[2]), lerp(p[2], p[3], t[2], t[3])
    b1, b2 = lerp(a1, a2, t[0], t[2]), lerp(a2, a3, t[1], t[3])
    np.testing.assert_allclose(curve.evaluate(x), lerp(b1, b2, t[1], t[2]), atol=1e-12)


def test_blended_parabolas_interior_is_catmull_rom_and_ends_are_parabolas():
    points = random_points(4, 6)
    curve = curves.blended_parabolas(points)
    np.testing.assert_allclose(curve.evaluate(np.arange(6.0)), points, atol=1e-13)
    np.testing.assert_allclose(curve.control[1:-1], curves.catmull_rom(points).control[1:-1], atol=1e-13)
    # First segment: the parabola through p0, p1, p2 at s = 0, 1/2, 1 (Eq. B.83), on s in [0, 1/2].
    u = np.linspace(0, 1, 5)
    s = u / 2
    c = points[0]
    a = 2 * (points[2] - 2 * points[1] + points[0])
    b = points[2] - points[0] - a
    np.testing.assert_allclose(curve.evaluate(u), a * s[:, None] ** 2 + b * s[:, None] + c, atol=1e-12)


def test_uniform_b_spline_matches_scipy():
    control = random_points(6, 7, 2)
    curve = curves.b_spline(control)
    knots = np.arange(-3.0, 8.0)  # scipy's uniform cubic B-spline over control points 0..6
    reference = scipy.interpolate.BSpline(knots, control, 3)
    x = np.linspace(0, 4, 37)
    np.testing.assert_allclose(curve.evaluate(x), reference(x), atol=1e-12)


def test_spline_derivatives_match_scipy_piecewise_polynomial():
    values = np.array([0.0, 2.0, -1.0, 0.5, 3.0])
    curve = curves.nonuniform_catmull_rom(values[:, None], alpha=0.0)
    reference = scipy.interpolate.BPoly(np.moveaxis(curve.control, 0, 1), curve.knots)
    x = np.linspace(0, 4, 50)
    for order in range(3):
        np.testing.assert_allclose(curve.evaluate(x, order), reference(x, order), atol=1e-10)


def test_bad_input():
    with pytest.raises(InvalidInputError, match="at least 2"):
        curves.catmull_rom([[1.0, 2.0]])
    with pytest.raises(InvalidInputError, match="NaN"):
        curves.catmull_rom([[0.0, 0.0], [np.nan, 1.0]])
    with pytest.raises(InvalidInputError, match="end must be one of"):
        curves.catmull_rom(np.eye(3), end="wobbly")
    with pytest.raises(DegenerateGeometryError, match="consecutive points must differ"):
        curves.nonuniform_catmull_rom([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]])
    with pytest.raises(InvalidInputError, match="degree"):
        curves.bezier_matrix(0)


@pytest.mark.parametrize("closed", [False, True])
def test_bezier_points_give_every_segment_its_control_points(closed):
    points = random_points(12, 5)
    if closed:
        points = np.concatenate([points, points[:1]])
    spline = curves.catmull_rom(points, end="closed" if closed else "natural")
    co, left, right = curves.bezier_points(spline, closed)
    count = len(co)
    assert count == (len(points) - 1 if closed else len(points))
    for segment, c in enumerate(spline.control):
        a, b = segment, (segment + 1) % count
        np.testing.assert_allclose([co[a], right[a], left[b], co[b]], c, atol=1e-13)
