"""Tests of animtools.quaternions against scipy and the closed forms of B.3.4.

scipy's Rotation stores quaternions scalar-LAST (x, y, z, w); animtools stores
them scalar-first (w, x, y, z).  Every crossing goes through ``to_scipy`` /
``from_scipy`` below.
"""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation, Slerp

from animtools.maths import quaternions as Q
from animtools.errors import DegenerateGeometryError, InvalidInputError

SETTINGS = settings(deadline=None, max_examples=150)


def to_scipy(q):
    q = np.asarray(q, dtype=float)
    return q[..., [1, 2, 3, 0]]


def from_scipy(xyzw):
    xyzw = np.asarray(xyzw, dtype=float)
    return xyzw[..., [3, 0, 1, 2]]


def rot(q):
    return Rotation.from_quat(to_scipy(q))


def hamilton(q1, q2):
    """Literal Hamilton product from the i, j, k multiplication table.

    Written component by component from i^2 = j^2 = k^2 = ijk = -1, not via
    Eq. B.45, so it is an independent check of ``Q.multiply``.
    """
    a1, b1, c1, d1 = q1
    a2, b2, c2, d2 = q2
    return np.array([
        a1 * a2 - b1 * b2 - c1 * c2 - d1 * d2,
        a1 * b2 + b1 * a2 + c1 * d2 - d1 * c2,
        a1 * c2 - b1 * d2 + c1 * a2 + d1 * b2,
        a1 * d2 + b1 * c2 - c1 * b2 + d1 * a2,
    ])


components = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
quats = arrays(np.float64, 4, elements=components).filter(lambda q: np.linalg.norm(q) > 0.1)
vectors = arrays(np.float64, 3, elements=st.floats(-10.0, 10.0, allow_nan=False))
axes = arrays(np.float64, 3, elements=components).filter(lambda a: np.linalg.norm(a) > 0.1)
scales = st.floats(1e-3, 1e3)


def unit(q):
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def random_quats(n, seed):
    return np.random.default_rng(seed).normal(size=(n, 4))


I = np.array([0.0, 1.0, 0.0, 0.0])
J = np.array([0.0, 0.0, 1.0, 0.0])
K = np.array([0.0, 0.0, 0.0, 1.0])


# --- product (Eqs. B.45-B.49) -------------------------------------------------

def test_multiply_basis_table_and_non_commutativity():
    np.testing.assert_array_equal(Q.multiply(I, J), K)
    np.testing.assert_array_equal(Q.multiply(J, I), -K)  # Eq. B.47
    np.testing.assert_array_equal(Q.multiply(J, K), I)
    np.testing.assert_array_equal(Q.multiply(K, I), J)
    np.testing.assert_array_equal(Q.multiply(I, I), -Q.IDENTITY)
    ijk = Q.multiply(Q.multiply(I, J), K)
    np.testing.assert_array_equal(ijk, -Q.IDENTITY)


def test_multiply_non_commutative_general_example():
    p = np.array([1.0, 2.0, 3.0, 4.0])
    q = np.array([0.5, -1.0, 0.0, 2.0])
    # s1 s2 - v1.v2 = 0.5 - 6 = -5.5; s1 v2 + s2 v1 = (0, 1.5, 4); v1 x v2 = (6, -8, 3)
    np.testing.assert_allclose(Q.multiply(p, q), [-5.5, 6.0, -6.5, 7.0], rtol=0, atol=1e-15)
    # Swapping the factors flips only the cross product (Eq. B.47).
    np.testing.assert_allclose(Q.multiply(q, p), [-5.5, -6.0, 9.5, 1.0], rtol=0, atol=1e-15)


@SETTINGS
@given(quats, quats)
def test_multiply_matches_literal_hamilton_product(q1, q2):
    np.testing.assert_allclose(Q.multiply(q1, q2), hamilton(q1, q2), rtol=0, atol=1e-14)


@SETTINGS
@given(quats, quats)
def test_multiply_is_rotation_composition_like_scipy(q1, q2):
    # R(q1 q2) = R(q1) R(q2): q2 is applied first (Eq. B.55).
    expected = (rot(q1) * rot(q2)).as_matrix()
    np.testing.assert_allclose(Q.to_matrix(Q.multiply(q1, q2)), expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(Q.to_matrix(q1) @ Q.to_matrix(q2), expected, rtol=0, atol=1e-12)


@SETTINGS
@given(quats, quats, quats, scales)
def test_multiply_is_associative(q1, q2, q3, scale):
    # Eq. B.46 holds for non-unit quaternions too.
    q1 = q1 * scale
    left = Q.multiply(Q.multiply(q1, q2), q3)
    right = Q.multiply(q1, Q.multiply(q2, q3))
    np.testing.assert_allclose(left, right, rtol=1e-12, atol=1e-12 * scale)


def test_multiply_broadcasts_against_scipy():
    a = random_quats(5, 1).reshape(5, 1, 4)
    b = random_quats(3, 2)
    product = Q.multiply(a, b)
    assert product.shape == (5, 3, 4)
    for i in range(5):
        expected = (rot(a[i, 0]) * rot(b)).as_matrix()
        np.testing.assert_allclose(Q.to_matrix(product[i]), expected, rtol=0, atol=1e-12)


def test_identity_is_neutral_and_read_only():
    q = np.array([0.3, -1.2, 4.0, 0.5])
    np.testing.assert_array_equal(Q.multiply(q, Q.IDENTITY), q)  # Eq. B.49
    np.testing.assert_array_equal(Q.multiply(Q.IDENTITY, q), q)
    np.testing.assert_array_equal(Q.IDENTITY, [1.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError):
        Q.IDENTITY[0] = 2.0


def test_conjugate_negates_vector_part():
    np.testing.assert_array_equal(Q.conjugate([1.0, 2.0, -3.0, 4.0]), [1.0, -2.0, 3.0, -4.0])
    batch = random_quats(6, 3)
    np.testing.assert_array_equal(Q.conjugate(batch)[:, 0], batch[:, 0])
    np.testing.assert_array_equal(Q.conjugate(batch)[:, 1:], -batch[:, 1:])


def test_norm_closed_form_and_extreme_magnitudes():
    np.testing.assert_allclose(Q.norm([1.0, 2.0, 2.0, 4.0]), 5.0, rtol=1e-15)  # Eq. B.48
    np.testing.assert_allclose(Q.norm([[0.0, 3.0, 0.0, 4.0], [0.0, 0.0, 0.0, 0.0]]), [5.0, 0.0])
    # Squaring 1e-200 underflows and 1e200 overflows; the norm must not.
    np.testing.assert_allclose(Q.norm([0.0, 3e-200, 4e-200, 0.0]), 5e-200, rtol=1e-15)
    np.testing.assert_allclose(Q.norm([0.0, 3e200, 4e200, 0.0]), 5e200, rtol=1e-15)


@SETTINGS
@given(quats, scales)
def test_normalize_gives_unit_quaternion_in_same_direction(q, scale):
    n = Q.normalize(q * scale)
    np.testing.assert_allclose(np.linalg.norm(n), 1.0, rtol=0, atol=1e-15)  # Eq. B.52
    np.testing.assert_allclose(n, unit(q), rtol=0, atol=1e-15)


def test_normalize_tiny_quaternion():
    np.testing.assert_allclose(Q.normalize([0.0, 0.0, 3e-300, 4e-300]), [0.0, 0.0, 0.6, 0.8], rtol=1e-15)


def test_normalize_zero_raises():
    with pytest.raises(DegenerateGeometryError, match="zero length"):
        Q.normalize([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(DegenerateGeometryError, match=r"\(1,\)"):
        Q.normalize([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])


# --- inverse (Eqs. B.50, B.51) --------------------------------------------------

@SETTINGS
@given(quats, scales)
def test_inverse_of_non_unit_quaternion(q, scale):
    q = q * scale
    inv = Q.inverse(q)
    np.testing.assert_allclose(Q.multiply(q, inv), Q.IDENTITY, rtol=0, atol=1e-13)
    np.testing.assert_allclose(Q.multiply(inv, q), Q.IDENTITY, rtol=0, atol=1e-13)
    # atol: subnormal components keep only a few significant bits.
    np.testing.assert_allclose(inv, Q.conjugate(q) / np.dot(q, q), rtol=1e-13, atol=1e-300)


@SETTINGS
@given(quats, quats)
def test_inverse_distributes_over_product(p, q):
    np.testing.assert_allclose(
        Q.inverse(Q.multiply(p, q)), Q.multiply(Q.inverse(q), Q.inverse(p)), rtol=1e-11, atol=1e-11
    )  # Eq. B.51


def test_inverse_of_unit_is_conjugate_and_zero_raises():
    q = unit([0.2, 0.4, -0.4, 0.8])
    np.testing.assert_allclose(Q.inverse(q), Q.conjugate(q), rtol=0, atol=1e-16)
    with pytest.raises(DegenerateGeometryError):
        Q.inverse([0.0, 0.0, 0.0, 0.0])


# --- rotating vectors (Eqs. B.53-B.56) ---------------------------------------------

@SETTINGS
@given(quats, vectors, scales)
def test_rotate_vectors_equals_literal_q_v_q_inverse(q, v, scale):
    q = q * scale
    v_quat = np.concatenate(([0.0], v))  # Eq. B.53
    literal = hamilton(hamilton(q, v_quat), Q.conjugate(q) / np.dot(q, q))
    np.testing.assert_allclose(literal[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(Q.rotate_vectors(q, v), literal[1:], rtol=0, atol=1e-12)


@SETTINGS
@given(quats, vectors)
def test_rotate_vectors_matches_scipy_apply(q, v):
    np.testing.assert_allclose(Q.rotate_vectors(q, v), rot(q).apply(v), rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(Q.rotate_vectors(q, v)), np.linalg.norm(v), atol=1e-12)


@SETTINGS
@given(quats, quats, vectors)
def test_rotate_vectors_compound_and_inverse(p, q, v):
    # Eq. B.55: Rot_q(Rot_p(v)) = Rot_qp(v); Eq. B.56: Rot^-1(Rot(v)) = v.
    np.testing.assert_allclose(
        Q.rotate_vectors(q, Q.rotate_vectors(p, v)), Q.rotate_vectors(Q.multiply(q, p), v), atol=1e-11
    )
    np.testing.assert_allclose(Q.rotate_vectors(Q.inverse(q), Q.rotate_vectors(q, v)), v, atol=1e-11)


def test_rotate_vectors_closed_form_and_broadcasting():
    quarter_z = [np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)]
    np.testing.assert_allclose(Q.rotate_vectors(quarter_z, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-15)
    q = random_quats(2, 4).reshape(2, 1, 4)
    v = np.random.default_rng(5).normal(size=(5, 3))
    out = Q.rotate_vectors(q, v)
    assert out.shape == (2, 5, 3)
    for i in range(2):
        np.testing.assert_allclose(out[i], rot(q[i, 0]).apply(v), atol=1e-12)


def test_rotate_vectors_zero_quaternion_raises():
    with pytest.raises(DegenerateGeometryError):
        Q.rotate_vectors([0.0, 0.0, 0.0, 0.0], [1.0, 2.0, 3.0])


# --- axis-angle (Eq. B.57) -------------------------------------------------------------

def test_from_axis_angle_closed_form():
    q = Q.from_axis_angle([0.0, 0.0, 2.0], np.pi / 2)  # axis is normalised
    np.testing.assert_allclose(q, [np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)], atol=1e-16)
    np.testing.assert_allclose(Q.from_axis_angle([1.0, 0.0, 0.0], np.pi), [0.0, 1.0, 0.0, 0.0], atol=1e-16)


@SETTINGS
@given(axes, st.floats(-2 * np.pi, 2 * np.pi))
def test_from_axis_angle_matches_scipy_from_rotvec(axis, angle):
    q = Q.from_axis_angle(axis, angle)
    expected = Rotation.from_rotvec(unit(axis) * angle)
    np.testing.assert_allclose(np.linalg.norm(q), 1.0, atol=1e-15)
    assert Q.same_rotation(q, from_scipy(expected.as_quat()), atol=1e-12)
    np.testing.assert_allclose(Q.to_matrix(q), expected.as_matrix(), atol=1e-12)


def test_from_axis_angle_broadcasts_and_rejects_zero_axis():
    angles = np.linspace(0.0, np.pi, 7)
    q = Q.from_axis_angle([0.0, 1.0, 0.0], angles)
    assert q.shape == (7, 4)
    np.testing.assert_allclose(q[:, 0], np.cos(angles / 2))
    np.testing.assert_allclose(q[:, 2], np.sin(angles / 2))
    many = Q.from_axis_angle(np.eye(3), 1.0)
    assert many.shape == (3, 4)
    np.testing.assert_allclose(many[:, 1:], np.eye(3) * np.sin(0.5))
    with pytest.raises(DegenerateGeometryError, match="axis"):
        Q.from_axis_angle([0.0, 0.0, 0.0], 1.0)


@SETTINGS
@given(axes, st.floats(1e-6, np.pi - 1e-6))
def test_axis_angle_round_trip(axis, angle):
    out_axis, out_angle = Q.to_axis_angle(Q.from_axis_angle(axis, angle))
    np.testing.assert_allclose(out_angle, angle, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(out_axis, unit(axis), atol=1e-9)


@SETTINGS
@given(quats)
def test_to_axis_angle_matches_scipy_rotvec(q):
    axis, angle = Q.to_axis_angle(q)
    assert 0.0 <= angle <= np.pi
    np.testing.assert_allclose(np.linalg.norm(axis), 1.0, atol=1e-14)
    expected = rot(q).as_rotvec()
    assume(np.linalg.norm(expected) < np.pi - 1e-6)  # at pi the axis sign is a free choice
    np.testing.assert_allclose(axis * angle, expected, atol=1e-12)


def test_to_axis_angle_conventions():
    axis, angle = Q.to_axis_angle(Q.IDENTITY)
    np.testing.assert_array_equal(axis, [1.0, 0.0, 0.0])
    assert angle == 0.0
    axis, angle = Q.to_axis_angle([-3.0, 0.0, 0.0, 0.0])  # -identity, unnormalised
    np.testing.assert_array_equal(axis, [1.0, 0.0, 0.0])
    assert angle == 0.0
    # A negative angle comes back as the positive angle about the opposite axis.
    axis, angle = Q.to_axis_angle(Q.from_axis_angle([0.0, 0.0, 1.0], -0.5))
    np.testing.assert_allclose(axis, [0.0, 0.0, -1.0], atol=1e-15)
    np.testing.assert_allclose(angle, 0.5, rtol=1e-15)
    axis, angle = Q.to_axis_angle(Q.from_axis_angle([0.0, 1.0, 0.0], np.pi))
    np.testing.assert_allclose(np.abs(axis), [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(angle, np.pi, rtol=1e-15)


def test_to_axis_angle_tiny_angle_keeps_precision():
    # 2 acos(w) would return 0 here: cos(5e-11) rounds to 1.
    axis, angle = Q.to_axis_angle(Q.from_axis_angle([1.0, 2.0, 2.0], 1e-10))
    np.testing.assert_allclose(angle, 1e-10, rtol=1e-12)
    np.testing.assert_allclose(axis, [1 / 3, 2 / 3, 2 / 3], rtol=1e-12)


def test_to_axis_angle_batch_shapes():
    q = random_quats(12, 6).reshape(3, 4, 4)
    axis, angle = Q.to_axis_angle(q)
    assert axis.shape == (3, 4, 3) and angle.shape == (3, 4)
    np.testing.assert_allclose(
        (axis * angle[..., None]).reshape(-1, 3), rot(q.reshape(-1, 4)).as_rotvec(), atol=1e-12
    )


# --- matrix conversions (Eqs. B.59-B.62) -----------------------------------------------

@SETTINGS
@given(quats, scales)
def test_to_matrix_matches_scipy(q, scale):
    m = Q.to_matrix(q * scale)  # normalises first
    np.testing.assert_allclose(m, rot(q).as_matrix(), rtol=0, atol=1e-13)
    np.testing.assert_allclose(m @ m.T, np.eye(3), atol=1e-13)
    np.testing.assert_allclose(np.linalg.det(m), 1.0, atol=1e-13)


@SETTINGS
@given(quats, vectors)
def test_to_matrix_agrees_with_rotate_vectors(q, v):
    np.testing.assert_allclose(Q.to_matrix(q) @ v, Q.rotate_vectors(q, v), atol=1e-12)


def test_to_matrix_closed_form():
    m = Q.to_matrix(Q.from_axis_angle([0.0, 0.0, 1.0], np.pi / 2))
    np.testing.assert_allclose(m, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    assert Q.to_matrix(random_quats(6, 7).reshape(2, 3, 4)).shape == (2, 3, 3, 3)


def test_from_matrix_matches_scipy_on_random_rotations():
    rotations = Rotation.random(2000, random_state=11)
    q = Q.from_matrix(rotations.as_matrix())
    assert q.shape == (2000, 4)
    assert np.all(q[:, 0] >= 0.0)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-15)
    assert np.all(Q.same_rotation(q, from_scipy(rotations.as_quat()), atol=1e-12))
    np.testing.assert_allclose(Q.to_matrix(q), rotations.as_matrix(), rtol=0, atol=1e-12)


def _hard_rotations():
    rng = np.random.default_rng(12)
    random_axes = unit(rng.normal(size=(20, 3)))
    axes_ = np.concatenate((np.eye(3), -np.eye(3), unit([[1.0, 1.0, 0.0], [1.0, 1.0, 1.0]]), random_axes))
    angles = [np.pi, np.pi - 1e-8, np.pi - 1e-12, -np.pi, 1e-8, 1e-12, 1e-15, 0.0, np.pi / 2]
    axis = np.repeat(axes_, len(angles), axis=0)
    angle = np.tile(angles, len(axes_))
    return axis, angle


def test_from_matrix_hard_cases_round_trip():
    # Rotations by pi (w = 0: B.61's divide-by-s fails) and tiny angles
    # (x, y, z = 0: the diagonal formulas of B.62 lose every digit).
    axis, angle = _hard_rotations()
    q = Q.from_axis_angle(axis, angle)
    m = Q.to_matrix(q)
    back = Q.from_matrix(m)
    assert np.all(back[:, 0] >= 0.0)
    assert np.all(Q.same_rotation(back, q, atol=1e-12))
    np.testing.assert_allclose(Q.to_matrix(back), m, rtol=0, atol=1e-12)


def test_from_matrix_hard_cases_match_scipy():
    axis, angle = _hard_rotations()
    expected = Rotation.from_rotvec(axis * angle[:, None])
    q = Q.from_matrix(expected.as_matrix())
    assert np.all(Q.same_rotation(q, from_scipy(expected.as_quat()), atol=1e-12))


def test_from_matrix_pi_rotations_closed_form():
    for k, m in enumerate((np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]), np.diag([-1.0, -1.0, 1.0]))):
        expected = np.zeros(4)
        expected[k + 1] = 1.0
        np.testing.assert_allclose(Q.from_matrix(m), expected, atol=1e-16)
    np.testing.assert_array_equal(Q.from_matrix(np.eye(3)), [1.0, 0.0, 0.0, 0.0])


def test_from_matrix_keeps_precision_of_small_components():
    # Near angle pi, w is small and must come from off-diagonal differences,
    # not from sqrt(1 + trace) which cancels catastrophically.
    q = Q.from_axis_angle(unit([1.0, -2.0, 0.5]), np.pi - 2e-9)
    back = Q.from_matrix(Q.to_matrix(q))
    np.testing.assert_allclose(back[0], q[0], rtol=1e-6)
    small = Q.from_axis_angle(unit([0.3, 0.1, -2.0]), 2e-9)
    back = Q.from_matrix(Q.to_matrix(small))
    np.testing.assert_allclose(back[1:], small[1:], rtol=1e-6)


def test_from_matrix_accepts_4x4_and_batches():
    rotations = Rotation.random(6, random_state=13)
    m4 = np.zeros((6, 4, 4))
    m4[:, :3, :3] = rotations.as_matrix()
    m4[:, :3, 3] = [1.0, 2.0, 3.0]
    m4[:, 3, 3] = 1.0
    np.testing.assert_allclose(Q.from_matrix(m4), Q.from_matrix(rotations.as_matrix()), atol=0)
    assert Q.from_matrix(rotations.as_matrix().reshape(2, 3, 3, 3)).shape == (2, 3, 4)


@pytest.mark.parametrize(
    "m",
    [
        np.diag([1.0, 1.0, -1.0]),  # reflection: orthogonal, det -1
        -np.eye(3),
        2.0 * np.eye(3),  # scale
        [[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],  # shear
        np.zeros((3, 3)),
        np.diag([1.0, 1.0, 1.0 + 1e-4]),
    ],
)
def test_from_matrix_rejects_non_rotations(m):
    with pytest.raises(InvalidInputError, match="not a rotation"):
        Q.from_matrix(m)


def test_from_matrix_tolerance_and_batch_rejection():
    m = Rotation.from_rotvec([0.3, -0.2, 0.9]).as_matrix()
    nudged = m + 1e-9
    q = Q.from_matrix(nudged)  # within the default tolerance
    assert Q.same_rotation(q, Q.from_matrix(m), atol=1e-8)
    with pytest.raises(InvalidInputError, match="not a rotation"):
        Q.from_matrix(nudged, tolerance=1e-12)
    batch = np.stack([np.eye(3), np.diag([1.0, -1.0, 1.0])])
    with pytest.raises(InvalidInputError, match=r"\(1,\)"):
        Q.from_matrix(batch)


def test_from_matrix_rejects_wrong_shape():
    with pytest.raises(InvalidInputError, match="trailing shape"):
        Q.from_matrix(np.eye(2))


# --- double (Eq. B.52a) -------------------------------------------------------------------

def test_double_closed_form():
    p = Q.IDENTITY
    q = Q.from_axis_angle([0.0, 0.0, 1.0], 0.4)
    np.testing.assert_allclose(Q.double(p, q), Q.from_axis_angle([0.0, 0.0, 1.0], 0.8), atol=1e-15)


@SETTINGS
@given(quats, quats)
def test_double_puts_q_halfway(p, q):
    p, q = unit(p), unit(q)
    if np.dot(p, q) < 0.0:
        q = -q
    # At p.q = 0, r = -p and the arc from p to r is undefined.
    assume(np.dot(p, q) > 1e-2)
    r = Q.double(p, q)
    np.testing.assert_allclose(r, 2.0 * np.dot(p, q) * q - p, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(r), 1.0, atol=1e-14)
    np.testing.assert_allclose(Q.slerp(p, r, 0.5, shortest_path=False), q, atol=1e-12)
    # As rotations, r = q p^-1 q: the rotation from p to q applied twice.
    expected = rot(q) * rot(p).inv() * rot(q)
    np.testing.assert_allclose(Q.to_matrix(r), expected.as_matrix(), atol=1e-12)
    half = Q.angle_between(p, q)
    # Rotation angles live in [0, pi], so doubling past pi wraps around.
    np.testing.assert_allclose(Q.angle_between(p, r), min(2 * half, 2 * np.pi - 2 * half), atol=1e-11)


def test_double_normalises_inputs():
    p = Q.from_axis_angle([1.0, 0.0, 0.0], 0.2)
    q = Q.from_axis_angle([1.0, 0.0, 0.0], 0.5)
    np.testing.assert_allclose(Q.double(3.0 * p, 0.5 * q), Q.double(p, q), atol=1e-15)
    with pytest.raises(DegenerateGeometryError):
        Q.double(p, [0.0, 0.0, 0.0, 0.0])


# --- dot, canonical, same_rotation ------------------------------------------------------------

def test_dot_closed_form_and_broadcast():
    assert Q.dot([1.0, 2.0, 3.0, 4.0], [0.5, -1.0, 2.0, 0.25]) == 5.5
    out = Q.dot(np.eye(4)[:, None, :], np.eye(4)[None, :, :])
    np.testing.assert_array_equal(out, np.eye(4))


signed = st.sampled_from([0.0, -0.0, 1.0, -1.0, 0.5, -0.25, 1e-300])
maybe_zero_quats = arrays(np.float64, 4, elements=signed)


@SETTINGS
@given(maybe_zero_quats)
def test_canonical_maps_q_and_minus_q_to_same_array(q):
    a, b = Q.canonical(q), Q.canonical(-q)
    assert a.tobytes() == b.tobytes()  # bit for bit, so no stray -0.0
    if np.any(q != 0):
        assert a[0] >= 0.0
        first = a[np.flatnonzero(a)[0]]
        assert first > 0.0
        assert np.array_equal(a, q) or np.array_equal(a, -q)
    else:
        np.testing.assert_array_equal(a, np.zeros(4))


def test_canonical_examples_and_batches():
    np.testing.assert_array_equal(Q.canonical([-0.5, 1.0, 0.0, 0.0]), [0.5, -1.0, 0.0, 0.0])
    np.testing.assert_array_equal(Q.canonical([0.0, -1.0, 2.0, 0.0]), [0.0, 1.0, -2.0, 0.0])
    np.testing.assert_array_equal(Q.canonical([0.0, 0.0, 0.0, -2.0]), [0.0, 0.0, 0.0, 2.0])
    q = random_quats(50, 8).reshape(5, 10, 4)
    np.testing.assert_array_equal(Q.canonical(q), Q.canonical(-q))
    assert np.all(Q.canonical(q)[..., 0] >= 0.0)


@SETTINGS
@given(quats, st.floats(0.01, 100.0))
def test_same_rotation_on_q_and_minus_q(q, scale):
    assert Q.same_rotation(q, -q)  # Eq. B.58
    assert Q.same_rotation(q, scale * q)
    assert Q.same_rotation(-scale * q, q)
    np.testing.assert_allclose(Q.to_matrix(-q), Q.to_matrix(q), atol=1e-15)


def test_same_rotation_distinguishes_and_respects_atol():
    q = Q.from_axis_angle([0.0, 1.0, 0.0], 0.7)
    nearby = Q.from_axis_angle([0.0, 1.0, 0.0], 0.7 + 1e-6)
    assert not Q.same_rotation(q, nearby)
    assert Q.same_rotation(q, nearby, atol=1e-6)
    assert not Q.same_rotation(I, J)
    out = Q.same_rotation(np.stack([q, -q, nearby]), q)
    np.testing.assert_array_equal(out, [True, True, False])


# --- angle_between ----------------------------------------------------------------------------

def test_angle_between_closed_forms():
    assert Q.angle_between(Q.IDENTITY, Q.from_axis_angle([0.0, 0.0, 1.0], 1.0)) == pytest.approx(1.0, rel=1e-15)
    assert Q.angle_between(Q.IDENTITY, [0.0, 1.0, 0.0, 0.0]) == pytest.approx(np.pi, rel=1e-15)
    q = unit([0.3, -0.1, 0.8, 0.2])
    assert Q.angle_between(q, -q) == 0.0
    # An angle of 3 one way is the same as 2 pi - 3 the other way.
    a = Q.from_axis_angle([1.0, 0.0, 0.0], 0.2)
    b = Q.from_axis_angle([1.0, 0.0, 0.0], 0.2 + 4.0)
    assert Q.angle_between(a, b) == pytest.approx(2 * np.pi - 4.0, rel=1e-14)


@SETTINGS
@given(quats, quats)
def test_angle_between_matches_scipy(q1, q2):
    angle = Q.angle_between(q1, q2)
    assert 0.0 <= angle <= np.pi
    np.testing.assert_allclose(angle, (rot(q1).inv() * rot(q2)).magnitude(), atol=1e-12)
    np.testing.assert_allclose(Q.angle_between(q2, q1), angle, atol=1e-14)


def test_angle_between_tiny_angle():
    # 2 acos(|q1.q2|) returns 0 at this size (the dot product rounds to 1).
    q1 = unit([0.4, -0.3, 0.2, 0.8])
    q2 = Q.multiply(q1, Q.from_axis_angle([0.0, 1.0, 0.0], 1e-10))
    assert 2.0 * np.arccos(min(1.0, abs(np.dot(q1, q2)))) == 0.0
    np.testing.assert_allclose(Q.angle_between(q1, q2), 1e-10, rtol=1e-5)


# --- slerp --------------------------------------------------------------------------------------

@SETTINGS
@given(quats, quats)
def test_slerp_endpoints(q1, q2):
    u1, u2 = unit(q1), unit(q2)
    np.testing.assert_allclose(Q.slerp(q1, q2, 0.0), u1, atol=1e-14)
    assume(np.linalg.norm(u1 + u2) > 1e-6)  # antipodal pairs have no arc without shortest_path
    np.testing.assert_allclose(Q.slerp(q1, q2, 0.0, shortest_path=False), u1, atol=1e-14)
    np.testing.assert_allclose(Q.slerp(q1, q2, 1.0, shortest_path=False), u2, atol=1e-12)
    # The shortest path ends at u2 or -u2, whichever is in u1's hemisphere.
    end = Q.slerp(q1, q2, 1.0)
    np.testing.assert_allclose(end, u2 if np.dot(u1, u2) >= 0 else -u2, atol=1e-12)


@SETTINGS
@given(quats, quats, st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_slerp_constant_angular_speed(q1, q2, t1, t2):
    total = Q.angle_between(q1, q2)
    a, b = Q.slerp(q1, q2, t1), Q.slerp(q1, q2, t2)
    np.testing.assert_allclose(np.linalg.norm(a), 1.0, atol=1e-14)
    np.testing.assert_allclose(Q.angle_between(a, b), abs(t1 - t2) * total, atol=1e-11)


@SETTINGS
@given(quats, quats)
def test_slerp_matches_scipy_slerp(q1, q2):
    times = np.linspace(0.0, 1.0, 9)
    ours = Q.slerp(q1, q2, times)
    expected = Slerp([0.0, 1.0], Rotation.from_quat(np.stack([to_scipy(q1), to_scipy(q2)])))(times)
    assume(Q.angle_between(q1, q2) < np.pi - 1e-6)  # at pi both directions are shortest
    assert ours.shape == (9, 4)
    np.testing.assert_allclose(Q.to_matrix(ours), expected.as_matrix(), atol=1e-12)


def test_slerp_shortest_path_versus_long_way():
    q1 = Q.IDENTITY
    q2 = -Q.from_axis_angle([0.0, 0.0, 1.0], 1.0)  # same rotation as +, other hemisphere
    short = Q.slerp(q1, q2, 0.5)
    long = Q.slerp(q1, q2, 0.5, shortest_path=False)
    np.testing.assert_allclose(short, Q.from_axis_angle([0.0, 0.0, 1.0], 0.5), atol=1e-15)
    # The long way turns by 2 pi - 1 in total, against the axis.
    np.testing.assert_allclose(long, Q.from_axis_angle([0.0, 0.0, 1.0], -(2 * np.pi - 1.0) / 2), atol=1e-15)
    assert Q.angle_between(q1, short) == pytest.approx(0.5, rel=1e-14)
    assert Q.angle_between(q1, long) == pytest.approx(np.pi - 0.5, rel=1e-14)
    assert not Q.same_rotation(short, long, atol=1e-3)


def test_slerp_antipodal():
    q = unit([0.1, 0.7, -0.3, 0.2])
    np.testing.assert_allclose(Q.slerp(q, -q, np.linspace(0, 1, 5)), np.tile(q, (5, 1)), atol=1e-15)
    with pytest.raises(DegenerateGeometryError, match="antipodal"):
        Q.slerp(q, -q, 0.5, shortest_path=False)


@pytest.mark.parametrize("angle", [1e-7, 1e-10, 1e-14, 0.0])
def test_slerp_tiny_angles(angle):
    # Both sides of the lerp fallback at 1e-9: finite, unit, and in between.
    q1 = Q.from_axis_angle([1.0, 2.0, 3.0], 0.4)
    q2 = Q.multiply(q1, Q.from_axis_angle([0.0, 0.0, 1.0], angle))
    out = Q.slerp(q1, q2, [0.0, 0.25, 0.5, 1.0])
    assert np.all(np.isfinite(out))
    np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0, atol=1e-15)
    np.testing.assert_allclose(out[0], q1, atol=1e-15)
    np.testing.assert_allclose(out[-1], q2, atol=1e-15)
    expected_mid = Q.multiply(q1, Q.from_axis_angle([0.0, 0.0, 1.0], angle / 2))
    np.testing.assert_allclose(out[2], expected_mid, atol=1e-15)


def test_slerp_broadcasting_and_extrapolation():
    q1 = random_quats(3, 9)
    q2 = random_quats(3, 10)
    t = np.linspace(0.0, 1.0, 5)[:, None]
    out = Q.slerp(q1, q2, t)
    assert out.shape == (5, 3, 4)
    for j in range(3):
        np.testing.assert_allclose(out[:, j], Q.slerp(q1[j], q2[j], t[:, 0]), atol=1e-15)
    a = Q.from_axis_angle([0.0, 1.0, 0.0], 0.1)
    b = Q.from_axis_angle([0.0, 1.0, 0.0], 0.4)
    np.testing.assert_allclose(Q.slerp(a, b, 2.0), Q.from_axis_angle([0.0, 1.0, 0.0], 0.7), atol=1e-15)
    np.testing.assert_allclose(Q.slerp(a, b, -1.0), Q.from_axis_angle([0.0, 1.0, 0.0], -0.2), atol=1e-15)


# --- input validation ----------------------------------------------------------------------------

NAN_Q = [np.nan, 0.0, 0.0, 1.0]
GOOD_Q = [1.0, 0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    "call",
    [
        lambda: Q.multiply(NAN_Q, GOOD_Q),
        lambda: Q.multiply(GOOD_Q, NAN_Q),
        lambda: Q.conjugate(NAN_Q),
        lambda: Q.norm(NAN_Q),
        lambda: Q.normalize(NAN_Q),
        lambda: Q.inverse(NAN_Q),
        lambda: Q.rotate_vectors(NAN_Q, [1.0, 0.0, 0.0]),
        lambda: Q.rotate_vectors(GOOD_Q, [np.inf, 0.0, 0.0]),
        lambda: Q.from_axis_angle([np.nan, 0.0, 1.0], 1.0),
        lambda: Q.from_axis_angle([0.0, 0.0, 1.0], np.nan),
        lambda: Q.to_axis_angle(NAN_Q),
        lambda: Q.to_matrix(NAN_Q),
        lambda: Q.from_matrix(np.full((3, 3), np.nan)),
        lambda: Q.double(NAN_Q, GOOD_Q),
        lambda: Q.dot(NAN_Q, GOOD_Q),
        lambda: Q.canonical(NAN_Q),
        lambda: Q.same_rotation(NAN_Q, GOOD_Q),
        lambda: Q.angle_between(GOOD_Q, NAN_Q),
        lambda: Q.slerp(NAN_Q, GOOD_Q, 0.5),
        lambda: Q.slerp(GOOD_Q, GOOD_Q, np.nan),
    ],
)
def test_non_finite_input_raises(call):
    with pytest.raises(InvalidInputError, match="NaN or infinite"):
        call()


@pytest.mark.parametrize(
    "call",
    [
        lambda: Q.multiply([1.0, 0.0, 0.0], GOOD_Q),
        lambda: Q.normalize(np.ones((2, 3))),
        lambda: Q.rotate_vectors(GOOD_Q, [1.0, 0.0]),
        lambda: Q.from_axis_angle([1.0, 0.0, 0.0, 0.0], 1.0),
        lambda: Q.to_matrix(1.0),
    ],
)
def test_wrong_shape_raises(call):
    with pytest.raises(InvalidInputError, match="trailing shape"):
        call()


def test_hemisphere_of_picks_the_sign_facing_the_reference():
    rng = np.random.default_rng(11)
    q = rng.normal(size=(500, 4))
    reference = rng.normal(size=(500, 4))
    flipped = Q.hemisphere_of(q, reference)
    assert np.all(np.sum(flipped * reference, axis=-1) >= 0.0)
    assert np.all(Q.same_rotation(flipped, q))
    # Interpolating towards the flipped quaternion never turns more than pi.
    halfway = Q.slerp(reference, flipped, 0.5, shortest_path=False)
    assert np.all(Q.angle_between(reference, halfway) <= np.pi / 2 + 1e-12)


def test_turn_goes_the_short_or_the_long_way():
    start = Q.IDENTITY
    end = Q.from_axis_angle([0.0, 0.0, 1.0], np.radians(60))
    short, short_angle = Q.turn(start, -end, np.array([0.0, 0.5, 1.0]))  # -end: same rotation
    assert short_angle == pytest.approx(np.radians(60))
    assert Q.same_rotation(short[1], Q.from_axis_angle([0.0, 0.0, 1.0], np.radians(30)))
    long, long_angle = Q.turn(start, end, np.array([0.0, 0.5, 1.0]), long_way=True)
    assert long_angle == pytest.approx(np.radians(300))
    assert Q.same_rotation(long[1], Q.from_axis_angle([0.0, 0.0, 1.0], np.radians(-150)))
    assert Q.same_rotation(long[2], end) and Q.same_rotation(long[0], start)
