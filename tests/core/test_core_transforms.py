"""Tests of animtools.transforms (Appendix B.3.1-B.3.3).

Oracles: scipy's Rotation for axis-angle matrices, numpy's cross product and
inverse, and the plane invariant of Eqs. B.35-B.40 for normals.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from animtools.maths import quaternions as Q
from animtools import maths as T
from animtools.errors import DegenerateGeometryError, InvalidInputError, SingularMatrixError

SETTINGS = settings(deadline=None, max_examples=150)

finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
vectors = arrays(np.float64, 3, elements=finite)
axes = arrays(np.float64, 3, elements=st.floats(-1.0, 1.0)).filter(lambda a: np.linalg.norm(a) > 0.1)
factors = st.floats(0.2, 5.0)
shears = st.floats(-2.0, 2.0)


def unit(a):
    a = np.asarray(a, dtype=float)
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def affine(rotvec, scale, shear, t):
    """A well-conditioned affine 4x4: rotation, non-uniform scale, shear, translation."""
    shear_m = np.array([[1.0, shear[0], shear[1]], [0.0, 1.0, shear[2]], [0.0, 0.0, 1.0]])
    linear = Rotation.from_rotvec(rotvec).as_matrix() @ np.diag(scale) @ shear_m
    return T.homogeneous(linear, t)


# --- building matrices ------------------------------------------------------------

def test_translation_matrix_closed_form():
    m = T.translation_matrix([1.0, -2.0, 3.5])
    expected = np.eye(4)
    expected[:3, 3] = [1.0, -2.0, 3.5]
    np.testing.assert_array_equal(m, expected)
    batch = T.translation_matrix(np.arange(15.0).reshape(5, 3))
    assert batch.shape == (5, 4, 4)
    np.testing.assert_array_equal(batch[:, :3, 3], np.arange(15.0).reshape(5, 3))
    np.testing.assert_array_equal(batch[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (5, 1)))


def test_scale_matrix_forms():
    np.testing.assert_array_equal(T.scale_matrix(2.0), np.diag([2.0, 2.0, 2.0, 1.0]))
    np.testing.assert_array_equal(T.scale_matrix([1.0, 2.0, 3.0]), np.diag([1.0, 2.0, 3.0, 1.0]))
    batch = T.scale_matrix([[2.0], [3.0]])  # (..., 1): uniform scales in a batch
    np.testing.assert_array_equal(batch, np.stack([np.diag([2.0, 2.0, 2.0, 1.0]), np.diag([3.0, 3.0, 3.0, 1.0])]))
    per_axis = T.scale_matrix(np.ones((4, 2, 3)))
    assert per_axis.shape == (4, 2, 4, 4)
    with pytest.raises(InvalidInputError, match="trailing shape"):
        T.scale_matrix([1.0, 2.0])


def test_homogeneous_embeds_and_broadcasts():
    m3 = np.arange(9.0).reshape(3, 3)
    m = T.homogeneous(m3, [7.0, 8.0, 9.0])
    np.testing.assert_array_equal(m[:3, :3], m3)
    np.testing.assert_array_equal(m[:3, 3], [7.0, 8.0, 9.0])
    np.testing.assert_array_equal(m[3], [0.0, 0.0, 0.0, 1.0])
    np.testing.assert_array_equal(T.homogeneous(m3)[:3, 3], [0.0, 0.0, 0.0])
    batch = T.homogeneous(m3, np.ones((6, 3)))
    assert batch.shape == (6, 4, 4)
    np.testing.assert_array_equal(batch[:, :3, :3], np.broadcast_to(m3, (6, 3, 3)))


@SETTINGS
@given(vectors, vectors)
def test_skew_matrix_is_cross_product(a, b):
    s = T.skew_matrix(a)
    np.testing.assert_allclose(s @ b, np.cross(a, b), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(s, -s.T)


def test_skew_matrix_corrected_third_row():
    # The seed prints the third row as [-a_z, a_x, 0]; the errata fix it.
    s = T.skew_matrix([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(s, [[0.0, -3.0, 2.0], [3.0, 0.0, -1.0], [-2.0, 1.0, 0.0]])
    batch = T.skew_matrix(np.eye(3))
    assert batch.shape == (3, 3, 3)
    np.testing.assert_array_equal(batch[2], [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


@SETTINGS
@given(axes, st.floats(-2 * np.pi, 2 * np.pi))
def test_axis_angle_matrix_matches_scipy(axis, angle):
    m = T.axis_angle_matrix(axis, angle)
    np.testing.assert_allclose(m, Rotation.from_rotvec(unit(axis) * angle).as_matrix(), rtol=0, atol=1e-13)
    np.testing.assert_allclose(m @ m.T, np.eye(3), rtol=0, atol=1e-13)
    np.testing.assert_allclose(np.linalg.det(m), 1.0, atol=1e-13)
    # Eq. B.42 and Eq. B.59 describe the same rotation.
    np.testing.assert_allclose(m, Q.to_matrix(Q.from_axis_angle(axis, angle)), atol=1e-13)


def test_axis_angle_matrix_closed_forms_and_axis_fixed():
    m = T.axis_angle_matrix([0.0, 0.0, 5.0], np.pi / 2)  # unnormalised axis
    np.testing.assert_allclose(m, [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], atol=1e-15)
    np.testing.assert_allclose(T.axis_angle_matrix([1.0, 0.0, 0.0], np.pi), np.diag([1.0, -1.0, -1.0]), atol=1e-15)
    axis = unit([1.0, -2.0, 0.5])
    np.testing.assert_allclose(T.axis_angle_matrix(axis, 1.234) @ axis, axis, atol=1e-15)


def test_axis_angle_matrix_batches_and_zero_axis():
    angles = np.linspace(-3.0, 3.0, 8)
    m = T.axis_angle_matrix([0.0, 1.0, 0.0], angles)
    assert m.shape == (8, 3, 3)
    np.testing.assert_allclose(m, Rotation.from_rotvec(np.outer(angles, [0.0, 1.0, 0.0])).as_matrix(), atol=1e-15)
    grid = T.axis_angle_matrix(np.eye(3)[:, None, :], angles[None, :])
    assert grid.shape == (3, 8, 3, 3)
    with pytest.raises(DegenerateGeometryError, match="axis"):
        T.axis_angle_matrix([0.0, 0.0, 0.0], 1.0)


def test_rotation_matrix_4x4():
    m = T.rotation_matrix_4x4([0.0, 0.0, 1.0], np.pi / 2)
    assert m.shape == (4, 4)
    np.testing.assert_allclose(m[:3, :3], T.axis_angle_matrix([0.0, 0.0, 1.0], np.pi / 2), atol=0)
    np.testing.assert_array_equal(m[3], [0.0, 0.0, 0.0, 1.0])
    np.testing.assert_array_equal(m[:3, 3], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(T.transform_points(m, [1.0, 0.0, 2.0]), [0.0, 1.0, 2.0], atol=1e-15)


# --- points (Eq. B.33) ----------------------------------------------------------------

@SETTINGS
@given(vectors, vectors)
def test_transform_points_translation(t, p):
    np.testing.assert_allclose(T.transform_points(T.translation_matrix(t), p), p + t, rtol=0, atol=1e-12)


@SETTINGS
@given(axes, st.floats(-np.pi, np.pi), vectors, vectors)
def test_transform_points_rotation_then_translation(axis, angle, t, p):
    r = T.axis_angle_matrix(axis, angle)
    m = T.translation_matrix(t) @ T.homogeneous(r)  # column vectors: rightmost first
    np.testing.assert_allclose(T.transform_points(m, p), r @ p + t, rtol=0, atol=1e-11)


def test_transform_points_matches_literal_homogeneous_product():
    rng = np.random.default_rng(20)
    m = rng.normal(size=(4, 4))
    m[3] = [0.1, -0.2, 0.3, 5.0]  # projective bottom row, w stays away from 0
    p = rng.uniform(-1.0, 1.0, size=(50, 3))
    homog = np.concatenate((p, np.ones((50, 1))), axis=1) @ m.T  # Eq. B.34, row-vector form
    np.testing.assert_allclose(T.transform_points(m, p), homog[:, :3] / homog[:, 3:], rtol=1e-13, atol=1e-14)


def test_transform_points_perspective_divide():
    # A pinhole projection onto z = 1: w' = z.
    project = np.array([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ])
    points = np.array([[2.0, 4.0, 2.0], [-3.0, 1.5, 0.5], [1.0, 1.0, -4.0]])
    expected = np.array([[1.0, 2.0, 1.0], [-6.0, 3.0, 1.0], [-0.25, -0.25, 1.0]])
    np.testing.assert_allclose(T.transform_points(project, points), expected, rtol=1e-15)
    np.testing.assert_allclose(T.transform_points(np.diag([1.0, 1.0, 1.0, 4.0]), [4.0, 8.0, -2.0]), [1.0, 2.0, -0.5])


def test_transform_points_w_zero_raises():
    project = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 1.0, 0]])
    with pytest.raises(DegenerateGeometryError, match=r"w == 0.*\(1,\)"):
        T.transform_points(project, [[1.0, 1.0, 1.0], [1.0, 2.0, 0.0]])
    with pytest.raises(DegenerateGeometryError, match="w == 0"):
        T.transform_points(np.diag([1.0, 1.0, 1.0, 0.0]), [1.0, 2.0, 3.0])


def test_transform_points_broadcasting_and_3x3():
    m = T.translation_matrix(np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]))[:, None]  # (2, 1, 4, 4)
    p = np.arange(15.0).reshape(5, 3)
    out = T.transform_points(m, p)
    assert out.shape == (2, 5, 3)
    np.testing.assert_array_equal(out[0], p + [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(out[1], p + [0.0, 2.0, 0.0])
    r = T.axis_angle_matrix([0.0, 0.0, 1.0], np.pi / 2)
    np.testing.assert_allclose(T.transform_points(r, [1.0, 0.0, 3.0]), [0.0, 1.0, 3.0], atol=1e-15)


# --- vectors ---------------------------------------------------------------------------

@SETTINGS
@given(vectors, st.tuples(factors, factors, factors), st.tuples(shears, shears, shears), vectors, vectors, vectors)
def test_transform_vectors_ignore_translation(rotvec, scale, shear, t, a, b):
    m = affine(rotvec, scale, shear, t)
    # A vector is a difference of points: the translation cancels.
    np.testing.assert_allclose(
        T.transform_vectors(m, a - b), T.transform_points(m, a) - T.transform_points(m, b), rtol=0, atol=1e-9
    )
    np.testing.assert_allclose(T.transform_vectors(m, a), m[:3, :3] @ a, rtol=0, atol=1e-12)


def test_transform_vectors_closed_form():
    m = T.translation_matrix([5.0, 6.0, 7.0]) @ T.scale_matrix([2.0, 3.0, 4.0])
    np.testing.assert_array_equal(T.transform_vectors(m, [1.0, 1.0, 1.0]), [2.0, 3.0, 4.0])
    np.testing.assert_array_equal(T.transform_vectors(m, np.eye(3)), np.diag([2.0, 3.0, 4.0]))
    np.testing.assert_array_equal(T.transform_vectors(np.diag([2.0, 3.0, 4.0]), [1.0, 1.0, 1.0]), [2.0, 3.0, 4.0])


# --- normals (Eqs. B.35-B.41) --------------------------------------------------------------

@SETTINGS
@given(
    vectors,
    st.tuples(factors, factors, factors),
    st.tuples(shears, shears, shears),
    vectors,
    axes,
    vectors,
)
def test_transform_normals_stay_perpendicular_to_tangents(rotvec, scale, shear, t, normal, seed_vector):
    m = affine(rotvec, scale, shear, t)
    n = unit(normal)
    tangent = seed_vector - np.dot(seed_vector, n) * n  # any vector in the plane n.x = 0
    new_n = T.transform_normals(m, n)
    new_t = T.transform_vectors(m, tangent)
    np.testing.assert_allclose(np.linalg.norm(new_n), 1.0, atol=1e-14)
    np.testing.assert_allclose(np.dot(new_n, new_t), 0.0, atol=1e-9 * max(1.0, np.linalg.norm(new_t)))
    # Eq. B.41 exactly, before normalising.
    raw = T.transform_normals(m, n, normalize=False)
    np.testing.assert_allclose(raw, np.linalg.inv(m[:3, :3]).T @ n, rtol=1e-10, atol=1e-12)


def test_transform_normals_plane_equation():
    # Eqs. B.35-B.40: points of the plane n.x + d = 0 map onto a plane with
    # normal (M^-1)^T n, under non-uniform scale and shear.
    m = affine([0.3, -0.5, 0.2], [0.5, 2.0, 3.0], [1.5, -0.7, 0.4], [1.0, -2.0, 0.5])
    n, d = unit([1.0, 2.0, -1.0]), 0.75
    rng = np.random.default_rng(21)
    basis = np.linalg.svd(n[None, :])[2][1:]  # two tangents of the plane
    points = -d * n + rng.normal(size=(20, 2)) @ basis
    moved = T.transform_points(m, points)
    new_n = T.transform_normals(m, n)
    offsets = moved @ new_n
    np.testing.assert_allclose(offsets, offsets[0], atol=1e-12)


def test_transform_normals_differ_from_vectors_under_shear():
    # The naive transform of a normal as a vector is not perpendicular any more.
    m = T.homogeneous([[1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    n = np.array([1.0, 0.0, 0.0])
    tangent = np.array([0.0, 1.0, 0.0])  # sheared to (1, 1, 0)
    naive = T.transform_vectors(m, n)
    assert abs(np.dot(naive, T.transform_vectors(m, tangent))) > 0.5
    np.testing.assert_allclose(T.transform_normals(m, n), unit([1.0, -1.0, 0.0]), atol=1e-15)


def test_transform_normals_rotation_equals_vector_transform_and_ignores_translation():
    r = T.rotation_matrix_4x4([1.0, 2.0, 3.0], 0.9)
    moved = T.translation_matrix([4.0, 5.0, 6.0]) @ r
    n = unit(np.random.default_rng(22).normal(size=(10, 3)))
    np.testing.assert_allclose(T.transform_normals(r, n), T.transform_vectors(r, n), atol=1e-14)
    np.testing.assert_allclose(T.transform_normals(moved, n), T.transform_normals(r, n), atol=1e-14)


def test_transform_normals_scale_closed_form_and_batches():
    s = T.scale_matrix([2.0, 1.0, 0.5])
    np.testing.assert_allclose(T.transform_normals(s, [1.0, 1.0, 1.0], normalize=False), [0.5, 1.0, 2.0], rtol=1e-15)
    ms = T.scale_matrix(np.array([[2.0, 1.0, 1.0], [1.0, 4.0, 1.0]]))[:, None]  # (2, 1, 4, 4)
    out = T.transform_normals(ms, np.eye(3), normalize=False)
    assert out.shape == (2, 3, 3)
    np.testing.assert_allclose(out[0], np.diag([0.5, 1.0, 1.0]), rtol=1e-15)
    np.testing.assert_allclose(out[1], np.diag([1.0, 0.25, 1.0]), rtol=1e-15)


def test_transform_normals_singular_raises():
    with pytest.raises(SingularMatrixError):
        T.transform_normals(T.scale_matrix([1.0, 0.0, 1.0]), [0.0, 1.0, 0.0])
    flatten = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]])
    with pytest.raises(SingularMatrixError):
        T.transform_normals(flatten, [0.0, 0.0, 1.0])


def test_transform_normals_zero_normal_raises_when_normalising():
    with pytest.raises(DegenerateGeometryError, match="zero length"):
        T.transform_normals(np.eye(4), [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(T.transform_normals(np.eye(4), [0.0, 0.0, 0.0], normalize=False), [0.0, 0.0, 0.0])


# --- input validation --------------------------------------------------------------------------

NAN3 = [np.nan, 0.0, 0.0]


@pytest.mark.parametrize(
    "call",
    [
        lambda: T.translation_matrix(NAN3),
        lambda: T.scale_matrix(np.nan),
        lambda: T.scale_matrix([1.0, np.inf, 1.0]),
        lambda: T.homogeneous(np.full((3, 3), np.nan)),
        lambda: T.homogeneous(np.eye(3), NAN3),
        lambda: T.skew_matrix(NAN3),
        lambda: T.axis_angle_matrix(NAN3, 1.0),
        lambda: T.axis_angle_matrix([0.0, 0.0, 1.0], np.nan),
        lambda: T.rotation_matrix_4x4([0.0, 0.0, 1.0], np.inf),
        lambda: T.transform_points(np.eye(4), NAN3),
        lambda: T.transform_points(np.full((4, 4), np.nan), [1.0, 2.0, 3.0]),
        lambda: T.transform_vectors(np.eye(4), NAN3),
        lambda: T.transform_normals(np.eye(4), NAN3),
        lambda: T.transform_normals(np.full((4, 4), np.nan), [0.0, 0.0, 1.0]),
    ],
)
def test_non_finite_input_raises(call):
    with pytest.raises(InvalidInputError, match="NaN or infinite"):
        call()


@pytest.mark.parametrize(
    "call",
    [
        lambda: T.translation_matrix([1.0, 2.0]),
        lambda: T.skew_matrix([1.0, 2.0, 3.0, 4.0]),
        lambda: T.homogeneous(np.eye(4)),
        lambda: T.transform_points(np.eye(2), [1.0, 2.0, 3.0]),
        lambda: T.transform_points(np.eye(4), [1.0, 2.0]),
        lambda: T.transform_vectors(np.ones((3, 4)), [1.0, 2.0, 3.0]),
        lambda: T.transform_normals(np.eye(4), [1.0, 2.0, 3.0, 1.0]),
    ],
)
def test_wrong_shape_raises(call):
    with pytest.raises(InvalidInputError, match="trailing shape"):
        call()


def test_in_parent_space_recovers_the_channels_that_reach_a_world_matrix():
    rng = np.random.default_rng(5)
    parent = T.homogeneous(Rotation.random(random_state=1).as_matrix() * 2.0, rng.normal(size=3))
    basis = T.homogeneous(Rotation.random(random_state=2).as_matrix(), rng.normal(size=3))
    wanted = T.homogeneous(Rotation.random(random_state=3).as_matrix(), rng.normal(size=3))
    result = T.in_parent_space(basis, parent @ basis, parent @ wanted)
    np.testing.assert_allclose(result, wanted, atol=1e-12)
