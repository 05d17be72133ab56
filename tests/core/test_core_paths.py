"""Spline paths, travel along them and tangent-following orientations."""

import numpy as np
import pytest

from animtools import curves

from animtools.maths import quaternions
from animtools.errors import DegenerateGeometryError, InvalidInputError

POINTS = np.array([[0.0, 0.0, 0.0], [2.0, 1.0, 0.5], [3.0, 3.0, 1.0], [1.0, 4.0, 0.0], [-1.0, 2.5, -0.5]])


@pytest.mark.parametrize("kind", [k for k in curves.PATH_KINDS if k != "b_spline"])
def test_interpolating_paths_pass_through_their_points(kind):
    spline = curves.path_spline(POINTS, kind, tension=0.2, bias=-0.1)
    np.testing.assert_allclose(spline.evaluate(spline.knots), POINTS, atol=1e-12)


@pytest.mark.parametrize("kind", ["catmull_rom", "centripetal", "chordal", "tcb", "bisector"])
def test_closed_paths_return_to_the_start_smoothly(kind):
    spline = curves.path_spline(POINTS, kind, closed=True)
    np.testing.assert_allclose(spline.evaluate(spline.knots[-1]), POINTS[0], atol=1e-12)
    width = np.diff(spline.knots)
    leaving = 3 * (spline.control[0, 1] - spline.control[0, 0]) / width[0]
    arriving = 3 * (spline.control[-1, 3] - spline.control[-1, 2]) / width[-1]
    np.testing.assert_allclose(leaving, arriving, atol=1e-12)


def test_b_spline_path_stays_inside_the_control_hull_box():
    spline = curves.path_spline(POINTS, "b_spline")
    samples = spline.evaluate(np.linspace(spline.knots[0], spline.knots[-1], 200))
    assert np.all(samples >= POINTS.min(axis=0) - 1e-12) and np.all(samples <= POINTS.max(axis=0) + 1e-12)


def test_constant_timing_covers_equal_arc_length_per_step():
    spline = curves.path_spline(POINTS, "centripetal")
    positions, tangents = curves.travel(spline, 61)
    table = curves.arc_length_table(spline)
    parameters = np.array([table.parameter_at_fraction(f) for f in np.linspace(0, 1, 61)])
    np.testing.assert_allclose(spline.evaluate(parameters), positions, atol=1e-9)
    steps = np.diff(table.length_at(parameters))
    np.testing.assert_allclose(steps, table.total_length / 60, rtol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(tangents, axis=1), 1.0, atol=1e-12)


def test_parabolic_timing_starts_and_ends_slowly():
    spline = curves.path_spline(POINTS, "catmull_rom")
    positions, _ = curves.travel(spline, 101, timing="parabolic", ease_in=0.3, ease_out=0.3)
    step = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    assert step[0] < 0.2 * step[50] and step[-1] < 0.2 * step[50]


def test_follow_rotations_point_y_along_the_tangent_and_keep_z_up():
    spline = curves.path_spline(POINTS, "catmull_rom")
    _, tangents = curves.travel(spline, 40)
    rotations = curves.follow_rotations(tangents)
    forward = quaternions.rotate_vectors(rotations, [0.0, 1.0, 0.0])
    up = quaternions.rotate_vectors(rotations, [0.0, 0.0, 1.0])
    np.testing.assert_allclose(forward, tangents, atol=1e-12)
    assert np.all(up[:, 2] > 0)
    np.testing.assert_allclose(np.sum(up * tangents, axis=1), 0.0, atol=1e-12)
    assert np.all(np.sum(rotations[1:] * rotations[:-1], axis=1) >= 0)


def test_bad_paths():
    with pytest.raises(InvalidInputError, match="kind must be one of"):
        curves.path_spline(POINTS, "wiggly")
    with pytest.raises(InvalidInputError, match="cannot be closed"):
        curves.path_spline(POINTS, "b_spline", closed=True)
    with pytest.raises(DegenerateGeometryError, match="parallel to the up vector"):
        curves.follow_rotations(np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]))
    with pytest.raises(InvalidInputError, match="at least 2 samples"):
        curves.travel(curves.path_spline(POINTS), 1)
