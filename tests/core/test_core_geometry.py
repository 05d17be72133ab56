"""Tests of animtools.geometry (Parent, Appendix B.2.1-B.2.9).

Oracles are independent of the code under test: closed forms (Heron's
formula, the regular n-gon area, bilinear weights on the unit square),
scipy (optimize.minimize, spatial.Delaunay, spatial.ConvexHull,
spatial.transform.Rotation), np.linalg solvers, and the defining
conditions of each construction (B.30's perpendicularity, reproduction of
the point by barycentric weights).
"""

import ast
import math
import pathlib

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.optimize import minimize
from scipy.spatial import ConvexHull, Delaunay
from scipy.spatial.transform import Rotation

from animtools.maths import _geometry as G
from animtools.errors import DegenerateGeometryError, InvalidInputError

SETTINGS = settings(deadline=None, max_examples=120)

coordinates = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
points3 = arrays(np.float64, 3, elements=coordinates)
points2 = arrays(np.float64, 2, elements=coordinates)
directions3 = points3.filter(lambda v: np.linalg.norm(v) > 0.1)
seeds = st.integers(0, 2**32 - 1)

UNIT_SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def heron_squared(v1, v2, v3):
    """Squared area from the squared side lengths (Heron's formula, expanded)."""
    a2 = np.sum(np.subtract(v2, v3) ** 2)
    b2 = np.sum(np.subtract(v1, v3) ** 2)
    c2 = np.sum(np.subtract(v1, v2) ** 2)
    return (2 * (a2 * b2 + b2 * c2 + c2 * a2) - (a2**2 + b2**2 + c2**2)) / 16.0


def shoelace(polygon):
    polygon = np.asarray(polygon, dtype=float)
    total = 0.0
    for i in range(len(polygon)):
        x0, y0 = polygon[i]
        x1, y1 = polygon[(i + 1) % len(polygon)]
        total += x0 * y1 - x1 * y0
    return 0.5 * total


def random_convex_polygon(rng, count=12):
    """Counter-clockwise vertices of the convex hull of random points."""
    points = rng.uniform(-3.0, 3.0, size=(count, 2))
    hull = ConvexHull(points)
    return points[hull.vertices]  # scipy orders 2-D hull vertices counter-clockwise


def random_interior_points(rng, polygon, count=20):
    """Strict convex combinations of the vertices: inside a convex polygon."""
    mix = rng.dirichlet(np.ones(len(polygon)), size=count)
    return mix @ polygon


def regular_polygon(count, radius=1.0):
    angles = 2.0 * np.pi * np.arange(count) / count
    return radius * np.stack([np.cos(angles), np.sin(angles)], axis=-1)


def lift_to_3d(polygon2d, rotation, offset):
    flat = np.column_stack([polygon2d, np.zeros(len(polygon2d))])
    return rotation.apply(flat) + offset


# ---------------------------------------------------------------------------
# module hygiene


def test_geometry_imports_nothing_from_blender():
    source = pathlib.Path(G.__file__).read_text()
    imported = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            imported.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            imported.add(node.module.split(".")[0])
    assert imported <= {"numpy", "typing"}
    assert not imported & {"bpy", "bmesh", "mathutils"}


# ---------------------------------------------------------------------------
# B.2.2 length and normalisation


@SETTINGS
@given(arrays(np.float64, st.tuples(st.integers(1, 4), st.integers(1, 5)), elements=coordinates))
def test_length_matches_hypot(v):
    # math.hypot rescales like the code under test; np.linalg.norm would
    # underflow to 0 for components below 1e-154 that hypothesis finds.
    np.testing.assert_allclose(G.length(v), [math.hypot(*row) for row in v], rtol=1e-14, atol=0)


def test_length_survives_huge_and_tiny_components():
    np.testing.assert_allclose(G.length([3e200, 4e200, 0.0]), 5e200, rtol=1e-15)
    np.testing.assert_allclose(G.length([3e-200, 4e-200, 0.0]), 5e-200, rtol=1e-15)
    assert G.length([0.0, 0.0, 0.0]) == 0.0


@SETTINGS
@given(directions3)
def test_normalize_gives_unit_vector_in_same_direction(v):
    unit = G.normalize(v)
    np.testing.assert_allclose(np.linalg.norm(unit), 1.0, rtol=1e-14)
    np.testing.assert_allclose(np.cross(unit, v), 0.0, atol=1e-12)
    assert np.dot(unit, v) > 0


def test_normalize_tiny_vector_is_not_zero():
    np.testing.assert_allclose(G.normalize([1e-170, 0.0, 1e-170]), [2**-0.5, 0.0, 2**-0.5], rtol=1e-15)


def test_normalize_zero_vectors_raise_with_count():
    with pytest.raises(DegenerateGeometryError, match="zero length in 2 of 3"):
        G.normalize([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


def test_nan_input_raises_invalid_input():
    with pytest.raises(InvalidInputError, match="NaN or infinite"):
        G.normalize([1.0, np.nan, 0.0])
    with pytest.raises(InvalidInputError, match="NaN or infinite"):
        G.closest_points_between_lines([0, 0, 0], [1, 0, 0], [0, np.inf, 0], [0, 1, 0])
    with pytest.raises(InvalidInputError, match="NaN or infinite"):
        G.polygon_barycentric([0.5, np.nan], UNIT_SQUARE)
    with pytest.raises(InvalidInputError, match="NaN or infinite"):
        G.barycentric([0.1, 0.1], [0, 0], [1, 0], [np.nan, 1])


# ---------------------------------------------------------------------------
# B.2.3-B.2.4 angles, projections, frames, distance to a line


@SETTINGS
@given(directions3, directions3)
def test_angle_between_matches_arccos_of_cosine(a, b):
    cosine = np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b))
    assume(abs(cosine) < 0.99)  # arccos is only a good oracle away from 0 and pi
    np.testing.assert_allclose(G.angle_between(a, b), np.arccos(cosine), rtol=1e-12)


def test_angle_between_known_values_and_small_angles():
    np.testing.assert_allclose(G.angle_between([1, 0, 0], [0, 2, 0]), np.pi / 2, rtol=1e-15)
    np.testing.assert_allclose(G.angle_between([1, 0, 0], [-3, 0, 0]), np.pi, rtol=1e-15)
    np.testing.assert_allclose(
        G.angle_between([1, 0, 0], [np.cos(1e-10), np.sin(1e-10), 0]), 1e-10, rtol=1e-6
    )
    # Broadcasting one vector against a batch.
    batch = G.angle_between([0, 0, 1], [[0, 0, 5], [1, 0, 0], [0, 0, -1]])
    np.testing.assert_allclose(batch, [0.0, np.pi / 2, np.pi], atol=1e-15)


def test_angle_between_rejects_zero_and_wrong_shape():
    with pytest.raises(DegenerateGeometryError, match="angle_between: b has zero length in 1 of 1"):
        G.angle_between([1, 0, 0], [0, 0, 0])
    with pytest.raises(InvalidInputError, match="trailing size 3"):
        G.angle_between([1, 0], [0, 1])


@SETTINGS
@given(points3, directions3)
def test_project_onto_is_parallel_and_leaves_orthogonal_remainder(a, b):
    projection = G.project_onto(a, b)
    np.testing.assert_allclose(np.cross(projection, b), 0.0, atol=1e-10)
    np.testing.assert_allclose(np.dot(a - projection, b), 0.0, atol=1e-10)
    np.testing.assert_allclose(projection, np.dot(a, b) / np.dot(b, b) * b, atol=1e-12)


def test_project_onto_known_value_and_zero():
    np.testing.assert_allclose(G.project_onto([3.0, 4.0], [2.0, 0.0]), [3.0, 0.0])
    with pytest.raises(DegenerateGeometryError, match="project_onto: b has zero length"):
        G.project_onto([1.0, 2.0], [0.0, 0.0])


@SETTINGS
@given(seeds, points3)
def test_coordinates_in_frame_match_rotation_and_reconstruct(seed, v):
    matrix = Rotation.random(random_state=seed).as_matrix()
    x_axis, y_axis, z_axis = matrix  # rows are orthonormal axes
    coordinates = G.coordinates_in_frame(v, x_axis, y_axis, z_axis)
    np.testing.assert_allclose(coordinates, matrix @ v, atol=1e-12)
    rebuilt = coordinates[0] * x_axis + coordinates[1] * y_axis + coordinates[2] * z_axis
    np.testing.assert_allclose(rebuilt, v, atol=1e-12)


def test_coordinates_in_frame_rejects_bad_axes():
    with pytest.raises(InvalidInputError, match="must be orthonormal"):
        G.coordinates_in_frame([1, 2, 3], [1, 0, 0], [1, 1, 0], [0, 0, 1])
    with pytest.raises(InvalidInputError, match="must be orthonormal"):
        G.coordinates_in_frame([1, 2, 3], [2, 0, 0], [0, 1, 0], [0, 0, 1])
    with pytest.raises(DegenerateGeometryError, match="y_axis has zero length"):
        G.coordinates_in_frame([1, 2, 3], [1, 0, 0], [0, 0, 0], [0, 0, 1])


@SETTINGS
@given(points3, points3, directions3)
def test_distance_point_to_line_matches_foot_of_perpendicular(p, q, d):
    # Oracle: foot of the perpendicular from the dot-product projection.
    foot = q + np.dot(p - q, d) / np.dot(d, d) * d
    np.testing.assert_allclose(
        G.distance_point_to_line(p, q, d), np.linalg.norm(p - foot), rtol=1e-9, atol=1e-9
    )


def test_distance_point_to_line_known_value_and_zero_direction():
    np.testing.assert_allclose(G.distance_point_to_line([5, 3, 4], [0, 0, 0], [7, 0, 0]), 5.0)
    with pytest.raises(DegenerateGeometryError, match="line_direction has zero length"):
        G.distance_point_to_line([1, 1, 1], [0, 0, 0], [0, 0, 0])


# ---------------------------------------------------------------------------
# B.2.6 closest points between two lines


def skew_distance(a, v, b, w):
    normal = np.cross(v, w)
    return abs(np.dot(np.subtract(b, a), normal)) / np.linalg.norm(normal)


@SETTINGS
@given(points3, directions3, points3, directions3)
def test_closest_points_satisfy_eq_b30_perpendicularity(a, v, b, w):
    sine = np.linalg.norm(np.cross(v, w)) / (np.linalg.norm(v) * np.linalg.norm(w))
    assume(sine > 1e-3)
    result = G.closest_points_between_lines(a, v, b, w)
    assert not result.parallel
    np.testing.assert_allclose(result.point_on_first, a + result.s * v, atol=1e-12)
    np.testing.assert_allclose(result.point_on_second, b + result.t * w, atol=1e-12)
    gap = result.point_on_second - result.point_on_first
    scale = 1.0 + np.linalg.norm(a) + np.linalg.norm(b)
    tolerance = 1e-12 * scale / sine**2
    assert abs(np.dot(gap, v)) / np.linalg.norm(v) < tolerance
    assert abs(np.dot(gap, w)) / np.linalg.norm(w) < tolerance
    np.testing.assert_allclose(result.distance, skew_distance(a, v, b, w), atol=tolerance)


@pytest.mark.parametrize("seed", range(8))
def test_closest_points_match_numerical_minimisation(seed):
    rng = np.random.default_rng(seed)
    a, v, b, w = rng.normal(size=(4, 3))

    def squared_gap(st):
        return np.sum((a + st[0] * v - b - st[1] * w) ** 2)

    found = minimize(squared_gap, x0=[0.0, 0.0], method="BFGS", options={"gtol": 1e-12})
    result = G.closest_points_between_lines(a, v, b, w)
    np.testing.assert_allclose([result.s, result.t], found.x, atol=1e-6)
    np.testing.assert_allclose(result.distance, np.sqrt(found.fun), atol=1e-6)


def test_closest_points_known_skew_lines():
    # x-axis and the line through (2, 0, 3) along y: closest at (2,0,0), (2,0,3).
    result = G.closest_points_between_lines([0, 0, 0], [2, 0, 0], [2, 5, 3], [0, -1, 0])
    np.testing.assert_allclose(result.s, 1.0)
    np.testing.assert_allclose(result.t, 5.0)
    np.testing.assert_allclose(result.point_on_first, [2, 0, 0])
    np.testing.assert_allclose(result.point_on_second, [2, 0, 3])
    np.testing.assert_allclose(result.distance, 3.0)
    assert result.parallel == np.False_


def test_closest_points_intersecting_lines_have_zero_distance():
    result = G.closest_points_between_lines([1, 1, 1], [1, 2, 3], [1, 1, 1], [-1, 0, 2])
    np.testing.assert_allclose(result.distance, 0.0, atol=1e-15)
    np.testing.assert_allclose([result.s, result.t], [0.0, 0.0], atol=1e-15)


@pytest.mark.parametrize("w", [[2.0, 0.0, 0.0], [-0.5, 0.0, 0.0]])
def test_parallel_lines_pick_s_zero_and_project_a(w):
    a, v, b = np.array([1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), np.array([6.0, 3.0, 4.0])
    result = G.closest_points_between_lines(a, v, b, w)
    assert bool(result.parallel)
    assert result.s == 0.0
    np.testing.assert_allclose(result.point_on_first, a)
    # B + tW is the foot of the perpendicular from A: (1, 3, 4).
    np.testing.assert_allclose(result.point_on_second, [1.0, 3.0, 4.0], atol=1e-14)
    np.testing.assert_allclose(result.t, -5.0 / w[0])
    np.testing.assert_allclose(result.distance, 5.0)


def test_nearly_parallel_lines_use_the_tolerance():
    tiny, modest = 1e-9, 1e-3
    nearly = G.closest_points_between_lines([0, 0, 0], [1, 0, 0], [0, 1, 0], [1, tiny, 0])
    assert bool(nearly.parallel)
    np.testing.assert_allclose(nearly.distance, 1.0, rtol=1e-12)
    skew = G.closest_points_between_lines([0, 0, 0], [1, 0, 0], [0, 1, 1], [1, modest, 0])
    assert not bool(skew.parallel)
    np.testing.assert_allclose(skew.distance, 1.0, rtol=1e-12)
    np.testing.assert_allclose(skew.s, -1.0 / modest, rtol=1e-10)
    # A looser tolerance reclassifies the second pair.
    loose = G.closest_points_between_lines(
        [0, 0, 0], [1, 0, 0], [0, 1, 1], [1, modest, 0], parallel_tolerance=1e-4
    )
    assert bool(loose.parallel) and loose.s == 0.0


def test_closest_points_broadcast_batch_with_mixed_parallel():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(4, 5, 3))
    v = rng.normal(size=(4, 5, 3))
    v[0, 0] = [0.0, 0.0, 1.0]
    w = np.array([0.0, 0.0, -2.0])
    b = np.zeros(3)
    result = G.closest_points_between_lines(a, v, b, w)
    assert result.s.shape == result.t.shape == result.distance.shape == result.parallel.shape == (4, 5)
    assert result.point_on_first.shape == result.point_on_second.shape == (4, 5, 3)
    assert result.parallel[0, 0] and result.parallel.sum() == 1
    np.testing.assert_allclose(result.distance[0, 0], np.linalg.norm(a[0, 0, :2]))
    for index in np.ndindex(4, 5):
        if index != (0, 0):
            np.testing.assert_allclose(
                result.distance[index], skew_distance(a[index], v[index], b, w), atol=1e-12
            )


def test_closest_points_zero_direction_raises():
    with pytest.raises(DegenerateGeometryError, match="direction w has zero length in 1 of 2"):
        G.closest_points_between_lines(
            [0, 0, 0], [1, 0, 0], [0, 1, 0], [[0, 0, 0], [0, 1, 1]]
        )
    with pytest.raises(InvalidInputError, match="shapes do not broadcast"):
        G.closest_points_between_lines(np.zeros((2, 3)), np.ones((3, 3)), [0, 1, 0], [0, 0, 1])


# ---------------------------------------------------------------------------
# B.2.7 areas


def test_triangle_area_2d_is_signed_counter_clockwise_positive():
    assert G.triangle_area([0, 0], [4, 0], [0, 3]) == 6.0
    assert G.triangle_area([0, 0], [0, 3], [4, 0]) == -6.0
    batch = G.triangle_area(np.zeros((2, 2)), [[1, 0], [0, 1]], [[0, 1], [1, 0]])
    np.testing.assert_array_equal(batch, [0.5, -0.5])


@SETTINGS
@given(points3, points3, points3)
def test_triangle_area_3d_matches_heron(v1, v2, v3):
    # Squared: Heron's square root turns rounding into sqrt(eps) errors near zero area.
    np.testing.assert_allclose(G.triangle_area(v1, v2, v3) ** 2, heron_squared(v1, v2, v3), rtol=1e-9, atol=1e-9)


@SETTINGS
@given(points3, points3, points3)
def test_triangle_area_3d_signed_by_normal(v1, v2, v3):
    normal = np.cross(v2 - v1, v3 - v1)
    assume(np.linalg.norm(normal) > 1e-6)
    unsigned = G.triangle_area(v1, v2, v3)
    np.testing.assert_allclose(G.triangle_area(v1, v2, v3, normal=normal), unsigned, rtol=1e-14)
    np.testing.assert_allclose(G.triangle_area(v1, v2, v3, normal=-normal), -unsigned, rtol=1e-14)
    np.testing.assert_allclose(G.triangle_area(v1, v3, v2, normal=normal), -unsigned, rtol=1e-14)


def test_triangle_area_rejects_bad_arguments():
    with pytest.raises(InvalidInputError, match="normal is only used with 3-D"):
        G.triangle_area([0, 0], [1, 0], [0, 1], normal=[0, 0, 1])
    with pytest.raises(DegenerateGeometryError, match="normal has zero length"):
        G.triangle_area([0, 0, 0], [1, 0, 0], [0, 1, 0], normal=[0, 0, 0])
    with pytest.raises(InvalidInputError, match="same number of components"):
        G.triangle_area([0, 0], [1, 0, 0], [0, 1, 0])
    with pytest.raises(InvalidInputError, match="trailing size 2 or 3"):
        G.triangle_area([0, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0])


def test_polygon_area_unit_square_and_orientation():
    assert G.polygon_area(UNIT_SQUARE) == 1.0
    assert G.polygon_area(UNIT_SQUARE[::-1]) == -1.0
    # Far from the origin the relative form keeps full precision.
    np.testing.assert_allclose(G.polygon_area(UNIT_SQUARE + 1e8), 1.0, rtol=1e-15)


@pytest.mark.parametrize("count", [3, 4, 5, 6, 17, 100])
def test_polygon_area_regular_polygon_closed_form(count):
    radius = 2.5
    expected = 0.5 * count * radius**2 * np.sin(2.0 * np.pi / count)
    np.testing.assert_allclose(G.polygon_area(regular_polygon(count, radius)), expected, rtol=1e-13)


@SETTINGS
@given(arrays(np.float64, st.tuples(st.integers(3, 9), st.just(2)), elements=coordinates))
def test_polygon_area_2d_matches_shoelace(polygon):
    # Any polygon, even self-intersecting: B.31 is a sum of signed terms.
    np.testing.assert_allclose(G.polygon_area(polygon), shoelace(polygon), rtol=1e-10, atol=1e-10)


@SETTINGS
@given(points2, points2, points2)
def test_polygon_area_of_triangle_equals_triangle_area(v1, v2, v3):
    np.testing.assert_allclose(
        G.polygon_area([v1, v2, v3]), G.triangle_area(v1, v2, v3), rtol=1e-10, atol=1e-10
    )


def test_polygon_area_broadcasts_over_batches():
    batch = np.stack([UNIT_SQUARE, 2.0 * UNIT_SQUARE, UNIT_SQUARE[::-1]])
    np.testing.assert_allclose(G.polygon_area(batch), [1.0, 4.0, -1.0])


@SETTINGS
@given(seeds)
def test_polygon_area_3d_is_invariant_under_rotation(seed):
    rng = np.random.default_rng(seed)
    # An L-shaped (concave) hexagon of area 3 and a random convex polygon.
    l_shape = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)
    convex = random_convex_polygon(rng)
    rotation = Rotation.random(random_state=rng)
    normal = rotation.apply([0.0, 0.0, 1.0])
    offset = rng.normal(size=3) * 10
    for polygon2d in (l_shape, convex):
        expected = shoelace(polygon2d)
        polygon3d = lift_to_3d(polygon2d, rotation, offset)
        np.testing.assert_allclose(G.polygon_area(polygon3d), expected, rtol=1e-10)
        np.testing.assert_allclose(G.polygon_area(polygon3d, normal=normal), expected, rtol=1e-10)
        np.testing.assert_allclose(G.polygon_area(polygon3d, normal=-normal), -expected, rtol=1e-10)
        # Clockwise order: signed negative, but unsigned without a normal.
        np.testing.assert_allclose(G.polygon_area(polygon3d[::-1], normal=normal), -expected, rtol=1e-10)
        np.testing.assert_allclose(G.polygon_area(polygon3d[::-1]), expected, rtol=1e-10)
        # Scaling the normal does not change the sign convention.
        np.testing.assert_allclose(G.polygon_area(polygon3d, normal=7.0 * normal), expected, rtol=1e-10)


def test_polygon_area_rejects_bad_arguments():
    with pytest.raises(InvalidInputError, match="at least 3 vertices, got 2"):
        G.polygon_area([[0, 0], [1, 1]])
    with pytest.raises(InvalidInputError, match="normal is only used with 3-D"):
        G.polygon_area(UNIT_SQUARE, normal=[0, 0, 1])
    with pytest.raises(DegenerateGeometryError, match="normal has zero length"):
        G.polygon_area(lift_to_3d(UNIT_SQUARE, Rotation.identity(), 0.0), normal=[0, 0, 0])
    with pytest.raises(InvalidInputError, match=r"trailing shape \(n, 2\) or \(n, 3\)"):
        G.polygon_area(np.zeros((4, 4)))
    with pytest.raises(InvalidInputError, match="NaN or infinite"):
        G.polygon_area([[0, 0], [1, 0], [np.nan, 1]])


# ---------------------------------------------------------------------------
# B.2.8 cosine rule


def test_interior_angles_of_3_4_5_triangle():
    a, b, c = np.array([0.0, 0.0]), np.array([4.0, 0.0]), np.array([4.0, 3.0])
    np.testing.assert_allclose(G.interior_angle(a, b, c), np.pi / 2, rtol=1e-15)
    np.testing.assert_allclose(G.interior_angle(b, a, c), np.arctan2(3.0, 4.0), rtol=1e-14)
    np.testing.assert_allclose(G.interior_angle(a, c, b), np.arctan2(4.0, 3.0), rtol=1e-14)


@SETTINGS
@given(st.one_of(st.tuples(points2, points2, points2), st.tuples(points3, points3, points3)))
def test_interior_angles_sum_to_pi_and_match_dot_product(triangle):
    a, b, c = triangle
    assume(min(np.linalg.norm(a - b), np.linalg.norm(b - c), np.linalg.norm(c - a)) > 0.1)
    angles = [G.interior_angle(c, a, b), G.interior_angle(a, b, c), G.interior_angle(b, c, a)]
    np.testing.assert_allclose(sum(angles), np.pi, atol=1e-6)
    cosine = np.dot(a - b, c - b) / (np.linalg.norm(a - b) * np.linalg.norm(c - b))
    assume(abs(cosine) < 0.99)
    np.testing.assert_allclose(angles[1], np.arccos(cosine), rtol=1e-9)


def test_interior_angle_degenerate_and_flat_cases():
    np.testing.assert_allclose(G.interior_angle([0, 0], [1, 0], [2, 0]), np.pi)
    np.testing.assert_allclose(G.interior_angle([2, 0], [1, 0], [3, 0]), 0.0)
    with pytest.raises(DegenerateGeometryError, match="edge from b to a has zero length"):
        G.interior_angle([1, 1, 1], [1, 1, 1], [0, 0, 0])
    with pytest.raises(DegenerateGeometryError, match="edge from b to c has zero length in 1 of 2"):
        G.interior_angle([0, 0], [1, 1], [[1, 1], [2, 3]])


# ---------------------------------------------------------------------------
# B.2.9 barycentric coordinates of a triangle


def triangle_strategy(points):
    def well_shaped(triangle):
        v1, v2, v3 = (np.append(v, 0.0) if len(v) == 2 else v for v in triangle)
        return np.linalg.norm(np.cross(v2 - v1, v3 - v1)) > 0.5

    return st.tuples(points, points, points).filter(well_shaped)


@SETTINGS
@given(triangle_strategy(points2), points2)
def test_barycentric_2d_reproduces_point_and_matches_delaunay(triangle, p):
    v1, v2, v3 = triangle
    weights = G.barycentric(p, v1, v2, v3)
    np.testing.assert_allclose(weights.sum(), 1.0, rtol=1e-12)
    np.testing.assert_allclose(weights @ np.array(triangle), p, atol=1e-9)
    # scipy's Delaunay transform maps x to the first two barycentric coordinates.
    transform = Delaunay(np.array(triangle)).transform[0]
    delaunay_vertices = Delaunay(np.array(triangle)).simplices[0]
    first_two = transform[:2] @ (p - transform[2])
    expected = np.empty(3)
    expected[delaunay_vertices] = [*first_two, 1.0 - first_two.sum()]
    np.testing.assert_allclose(weights, expected, atol=1e-8)


@SETTINGS
@given(triangle_strategy(points3), points3)
def test_barycentric_3d_matches_least_squares_of_projection(triangle, p):
    v1, v2, v3 = triangle
    weights = G.barycentric(p, v1, v2, v3)
    edges = np.column_stack([v2 - v1, v3 - v1])
    (u2, u3), *_ = np.linalg.lstsq(edges, p - v1, rcond=None)
    np.testing.assert_allclose(weights, [1.0 - u2 - u3, u2, u3], atol=1e-8)
    # The weights reproduce the orthogonal projection of p onto the plane.
    normal = np.cross(v2 - v1, v3 - v1)
    normal /= np.linalg.norm(normal)
    projected = p - np.dot(p - v1, normal) * normal
    np.testing.assert_allclose(weights @ np.array(triangle), projected, atol=1e-8)
    np.testing.assert_allclose(G.barycentric(projected + 3.0 * normal, v1, v2, v3), weights, atol=1e-8)


def test_barycentric_vertices_centroid_and_batch():
    triangle = np.array([[1.0, 2.0, 0.5], [4.0, 2.0, -1.0], [0.0, 5.0, 3.0]])
    np.testing.assert_allclose(G.barycentric(triangle, *triangle), np.eye(3), atol=1e-14)
    np.testing.assert_allclose(G.barycentric(triangle.mean(axis=0), *triangle), [1 / 3] * 3, rtol=1e-14)
    batch = np.random.default_rng(0).normal(size=(6, 7, 3))
    weights = G.barycentric(batch, *triangle)
    assert weights.shape == (6, 7, 3)
    # Linear precision: the weights are affine in p.
    np.testing.assert_allclose(weights.sum(axis=-1), 1.0, rtol=1e-13)


def test_barycentric_of_tiny_triangle_is_not_degenerate():
    triangle = 1e-150 * np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_allclose(G.barycentric(1e-150 * np.array([0.25, 0.5]), *triangle), [0.25, 0.25, 0.5])


def test_barycentric_degenerate_triangle_raises():
    with pytest.raises(DegenerateGeometryError, match="triangle has zero area in 1 of 2"):
        G.barycentric([0.5, 0.5], [0, 0], [[1, 1], [1, 0]], [2, 2])
    with pytest.raises(DegenerateGeometryError, match="triangle has zero area"):
        G.barycentric([0, 0, 0], [1, 1, 1], [1, 1, 1], [1, 1, 1])


# ---------------------------------------------------------------------------
# B.2.9 generalised (Wachspress) coordinates of a convex polygon


def test_wachspress_on_unit_square_is_bilinear():
    grid = np.linspace(0.0, 1.0, 11)
    x, y = np.meshgrid(grid, grid, indexing="ij")
    points = np.stack([x, y], axis=-1)  # includes edges and corners
    weights = G.polygon_barycentric(points, UNIT_SQUARE)
    bilinear = np.stack([(1 - x) * (1 - y), x * (1 - y), x * y, (1 - x) * y], axis=-1)
    assert weights.shape == (11, 11, 4)
    np.testing.assert_allclose(weights, bilinear, atol=1e-14)


@SETTINGS
@given(triangle_strategy(points2), seeds)
def test_wachspress_on_triangle_equals_barycentric(triangle, seed):
    rng = np.random.default_rng(seed)
    triangle = np.array(triangle)
    points = random_interior_points(rng, triangle)
    for ordering in ([0, 1, 2], [2, 1, 0]):  # both orientations
        expected = G.barycentric(points, *triangle[ordering])
        np.testing.assert_allclose(G.polygon_barycentric(points, triangle[ordering]), expected, atol=1e-9)


@SETTINGS
@given(seeds, st.integers(5, 30))
def test_wachspress_on_random_convex_polygon(seed, count):
    rng = np.random.default_rng(seed)
    polygon = random_convex_polygon(rng, count)
    points = random_interior_points(rng, polygon, count=25)
    weights = G.polygon_barycentric(points, polygon)
    assert weights.shape == (25, len(polygon))
    np.testing.assert_allclose(weights.sum(axis=-1), 1.0, rtol=1e-12)
    np.testing.assert_allclose(weights @ polygon, points, atol=1e-10)
    assert np.all(weights >= 0.0)
    # Clockwise order is accepted and gives the same weights per vertex.
    np.testing.assert_allclose(G.polygon_barycentric(points, polygon[::-1])[:, ::-1], weights, atol=1e-12)


@SETTINGS
@given(seeds)
def test_wachspress_3d_polygon_matches_its_2d_original(seed):
    rng = np.random.default_rng(seed)
    polygon2d = random_convex_polygon(rng, 9)
    points2d = random_interior_points(rng, polygon2d)
    rotation = Rotation.random(random_state=rng)
    offset = rng.normal(size=3) * 5
    polygon3d = lift_to_3d(polygon2d, rotation, offset)
    points3d = lift_to_3d(points2d, rotation, offset)
    expected = G.polygon_barycentric(points2d, polygon2d)
    np.testing.assert_allclose(G.polygon_barycentric(points3d, polygon3d), expected, atol=1e-10)
    # Off-plane points take the coordinates of their orthogonal projection.
    lifted = points3d + 2.0 * rotation.apply([0.0, 0.0, 1.0])
    np.testing.assert_allclose(G.polygon_barycentric(lifted, polygon3d), expected, atol=1e-10)


def test_wachspress_edges_and_vertices():
    hexagon = regular_polygon(6, radius=2.0)
    np.testing.assert_allclose(G.polygon_barycentric(hexagon, hexagon), np.eye(6), atol=1e-15)
    np.testing.assert_allclose(G.polygon_barycentric([0.0, 0.0], hexagon), np.full(6, 1 / 6), rtol=1e-13)
    for t in (0.0, 0.25, 0.5, 0.9, 1.0):
        point = (1 - t) * hexagon[2] + t * hexagon[3]
        expected = np.zeros(6)
        expected[2], expected[3] = 1 - t, t
        np.testing.assert_allclose(G.polygon_barycentric(point, hexagon), expected, atol=1e-14)
    # Exactly on the closing edge (vertex 5 to vertex 0).
    closing = 0.3 * hexagon[5] + 0.7 * hexagon[0]
    expected = np.zeros(6)
    expected[5], expected[0] = 0.3, 0.7
    np.testing.assert_allclose(G.polygon_barycentric(closing, hexagon), expected, atol=1e-14)


@pytest.mark.parametrize("offset", [0.0, 1e-17, 1e-15, 1e-13, 1e-10, 1e-7])
def test_wachspress_near_an_edge_is_continuous(offset):
    # Points approaching the bottom edge of the unit square stay bilinear.
    x, y = 0.37, offset
    weights = G.polygon_barycentric([x, y], UNIT_SQUARE)
    bilinear = [(1 - x) * (1 - y), x * (1 - y), x * y, (1 - x) * y]
    np.testing.assert_allclose(weights, bilinear, atol=1e-13)
    assert np.all(np.isfinite(weights))


def test_wachspress_outside_point_gets_rational_extension():
    # On the unit square Wachspress stays bilinear outside too.
    x, y = 1.5, -0.25
    np.testing.assert_allclose(
        G.polygon_barycentric([x, y], UNIT_SQUARE),
        [(1 - x) * (1 - y), x * (1 - y), x * y, (1 - x) * y],
        atol=1e-13,
    )


def test_wachspress_concave_polygon_names_the_reflex_vertex():
    arrow = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 0.5], [0.0, 2.0]])
    with pytest.raises(DegenerateGeometryError, match="vertex 3 is reflex"):
        G.polygon_barycentric([1.0, 0.25], arrow)
    with pytest.raises(DegenerateGeometryError, match="vertex 1 is reflex"):
        G.polygon_barycentric([1.0, 0.25], arrow[::-1])  # clockwise: v3 is now index 1
    l_shape = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)
    rotation = Rotation.from_euler("xyz", [0.3, -0.2, 1.0])
    with pytest.raises(DegenerateGeometryError, match="vertex 3 is reflex"):
        G.polygon_barycentric([0.5, 0.5, 0.0], lift_to_3d(l_shape, rotation, 0.0))


def test_wachspress_rejects_other_non_convex_polygons():
    with pytest.raises(DegenerateGeometryError, match="vertex 1 is collinear"):
        G.polygon_barycentric([0.5, 0.5], [[0, 0], [0.5, 0], [1, 0], [1, 1], [0, 1]])
    pentagram = regular_polygon(5)[[0, 2, 4, 1, 3]]
    with pytest.raises(DegenerateGeometryError, match="self-intersecting"):
        G.polygon_barycentric([0.0, 0.0], pentagram)
    with pytest.raises(DegenerateGeometryError, match="zero length"):
        G.polygon_barycentric([0.5, 0.5], [[0, 0], [1, 0], [1, 0], [1, 1], [0, 1]])
    with pytest.raises(DegenerateGeometryError, match="zero area"):
        G.polygon_barycentric([0.5, 0.0, 0.0], [[0, 0, 0], [1, 0, 0], [2, 0, 0]])
    # Wachspress coordinates of a quadrilateral have a pole on the line
    # through the intersections of opposite edge lines; for this kite those
    # are (-2, -3) and (2, -3), so the pole is the line y = -3.
    kite = np.array([[0.0, -1.0], [1.0, 0.0], [0.0, 3.0], [-1.0, 0.0]])
    with pytest.raises(DegenerateGeometryError, match="1 point.* on a pole"):
        G.polygon_barycentric([[0.0, 0.0], [0.7, -3.0]], kite)
    # Just off the pole the rational extension is finite and still affine.
    near = G.polygon_barycentric([0.0, -2.9], kite)
    np.testing.assert_allclose(near.sum(), 1.0, rtol=1e-12)
    np.testing.assert_allclose(near @ kite, [0.0, -2.9], atol=1e-12)


def test_wachspress_rejects_bad_shapes():
    with pytest.raises(InvalidInputError, match="at least 3 vertices, got 2"):
        G.polygon_barycentric([0.0, 0.0], [[0, 0], [1, 0]])
    with pytest.raises(InvalidInputError, match="p must have trailing size 2"):
        G.polygon_barycentric([0.0, 0.0, 0.0], UNIT_SQUARE)
    with pytest.raises(InvalidInputError, match="single polygon"):
        G.polygon_barycentric([0.5, 0.5], np.stack([UNIT_SQUARE, UNIT_SQUARE]))
