"""The core's quaternions and transforms against Blender's own mathutils.

``core`` is the copy of the core inside the enabled extension, the one the
operators use.
"""

import math

import mathutils
import numpy as np
import pytest

rng = np.random.default_rng(2024)
QUATERNIONS = [tuple(q / np.linalg.norm(q)) for q in rng.normal(size=(25, 4))]
VECTORS = [tuple(v) for v in rng.normal(size=(25, 3))]


def as_array(value):
    return np.array(value, dtype=np.float64)


@pytest.mark.parametrize("q1, q2", list(zip(QUATERNIONS, QUATERNIONS[1:])))
def test_product_matches_mathutils(core, q1, q2):
    expected = mathutils.Quaternion(q1) @ mathutils.Quaternion(q2)
    np.testing.assert_allclose(core.maths.quaternions.multiply(q1, q2), as_array(expected), atol=1e-6)


@pytest.mark.parametrize("q, v", list(zip(QUATERNIONS, VECTORS)))
def test_rotation_of_vectors_and_matrix_match_mathutils(core, q, v):
    quaternion = mathutils.Quaternion(q)
    np.testing.assert_allclose(core.maths.quaternions.rotate_vectors(q, v), as_array(quaternion @ mathutils.Vector(v)),
                               atol=1e-5)
    np.testing.assert_allclose(core.maths.quaternions.to_matrix(q), as_array(quaternion.to_matrix()), atol=1e-6)


@pytest.mark.parametrize("q", QUATERNIONS)
def test_matrix_to_quaternion_matches_mathutils(core, q):
    matrix = mathutils.Quaternion(q).to_matrix()
    ours = core.maths.quaternions.from_matrix(as_array(matrix))
    theirs = as_array(matrix.to_quaternion())
    assert core.maths.quaternions.same_rotation(ours, theirs, atol=1e-6)


@pytest.mark.parametrize("q1, q2", list(zip(QUATERNIONS, QUATERNIONS[2:])))
@pytest.mark.parametrize("t", [0.0, 0.3, 0.5, 0.9, 1.0])
def test_slerp_matches_mathutils(core, q1, q2, t):
    # mathutils' slerp turns the short way, like ours by default.
    expected = mathutils.Quaternion(q1).slerp(mathutils.Quaternion(q2), t)
    assert core.maths.quaternions.same_rotation(core.maths.quaternions.slerp(q1, q2, t), as_array(expected), atol=1e-6)


@pytest.mark.parametrize("axis, angle", [((1, 0, 0), 0.5), ((0.3, -0.2, 0.9), 2.0), ((0, 0, 1), -math.pi)])
def test_axis_angle_matches_mathutils(core, axis, angle):
    expected_q = mathutils.Quaternion(mathutils.Vector(axis).normalized(), angle)
    assert core.maths.quaternions.same_rotation(core.maths.quaternions.from_axis_angle(axis, angle), as_array(expected_q), atol=1e-6)
    expected_m = mathutils.Matrix.Rotation(angle, 3, mathutils.Vector(axis).normalized())
    np.testing.assert_allclose(core.maths.axis_angle_matrix(axis, angle), as_array(expected_m), atol=1e-6)


def random_transform(seed):
    local = np.random.default_rng(seed)
    return mathutils.Matrix.LocRotScale(
        mathutils.Vector(local.normal(size=3)),
        mathutils.Quaternion(tuple(local.normal(size=4))).normalized(),
        mathutils.Vector(local.uniform(0.3, 3.0, size=3)),
    )


@pytest.mark.parametrize("seed", range(10))
def test_inverse_points_and_normals_match_mathutils(core, seed):
    matrix = random_transform(seed)
    point = mathutils.Vector(VECTORS[seed])
    np.testing.assert_allclose(core.maths.inverse(as_array(matrix)), as_array(matrix.inverted()), atol=1e-5)
    np.testing.assert_allclose(core.maths.transform_points(as_array(matrix), as_array(point)),
                               as_array(matrix @ point), atol=1e-5)
    normal_matrix = matrix.to_3x3().inverted().transposed()
    np.testing.assert_allclose(core.maths.transform_normals(as_array(matrix), as_array(point)),
                               as_array((normal_matrix @ point).normalized()), atol=1e-5)


@pytest.mark.parametrize("seed", range(10))
def test_closest_points_match_mathutils(core, seed):
    a, v, b, w = (as_array(x) for x in np.random.default_rng(seed).normal(size=(4, 3)))
    expected = mathutils.geometry.intersect_line_line(*map(mathutils.Vector, (a, a + v, b, b + w)))
    result = core.maths.closest_points_between_lines(a, v, b, w)
    np.testing.assert_allclose(result.point_on_first, as_array(expected[0]), atol=1e-5)
    np.testing.assert_allclose(result.point_on_second, as_array(expected[1]), atol=1e-5)
