"""LU decomposition, substitution, inverse, determinant and SVD least squares
against numpy.linalg and scipy.linalg."""

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from animtools import maths
from animtools.errors import InvalidInputError, SingularMatrixError

# Subnormal entries make both LAPACK's and our determinant meaningless.
finite = st.floats(-100, 100, allow_nan=False, allow_infinity=False, allow_subnormal=False)


def well_conditioned(n, seed):
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return q @ np.diag(rng.uniform(0.5, 3.0, n)) @ q.T + rng.normal(scale=0.1, size=(n, n))


def permutation_matrix(pivots):
    """P with P @ A = L @ U from LAPACK-style sequential row swaps."""
    n = len(pivots)
    order = np.arange(n)
    for j, p in enumerate(pivots):
        order[[j, p]] = order[[p, j]]
    return np.eye(n)[order]


@given(n=st.integers(1, 9), seed=st.integers(0, 2**32 - 1))
def test_factors_reconstruct_the_matrix(n, seed):
    a = well_conditioned(n, seed)
    f = maths.lu_factor(a)
    lower = np.tril(f.lu, -1) + np.eye(n)
    upper = np.triu(f.lu)
    np.testing.assert_allclose(lower @ upper, permutation_matrix(f.pivots) @ a, atol=1e-12)
    assert f.parity == pytest.approx(np.linalg.det(permutation_matrix(f.pivots)))


@given(n=st.integers(1, 9), seed=st.integers(0, 2**32 - 1), k=st.integers(1, 4))
def test_solve_matches_scipy_and_reuses_the_factorisation(n, seed, k):
    a = well_conditioned(n, seed)
    rhs = np.random.default_rng(seed + 1).normal(size=(n, k))
    expected = scipy.linalg.lu_solve(scipy.linalg.lu_factor(a), rhs)
    f = maths.lu_factor(a)
    np.testing.assert_allclose(maths.lu_solve(f, rhs), expected, rtol=1e-10, atol=1e-12)
    for column in range(k):
        np.testing.assert_allclose(maths.lu_solve(f, rhs[:, column]), expected[:, column], rtol=1e-10, atol=1e-12)


def test_implicit_pivoting_compares_row_scaled_values():
    # Plain partial pivoting picks row 0 (|2| > |1|); scaled by each row's
    # largest entry, row 1 (1/1) beats row 0 (2/1000).
    a = np.array([[2.0, 1000.0], [1.0, 1.0]])
    assert scipy.linalg.lu_factor(a)[1][0] == 0
    assert maths.lu_factor(a).pivots[0] == 1
    np.testing.assert_allclose(maths.solve(a, [1.0, 2.0]), np.linalg.solve(a, [1.0, 2.0]), rtol=1e-13)


def test_forward_substitution_third_row_as_corrected():
    # Eq. B.12 with the errata's sign: y3 = (b3 - L31 y1 - L32 y2) / L33.
    lower = np.array([[1.0, 0, 0], [2.0, 1, 0], [3.0, 4, 1]])
    upper = np.eye(3)
    b = np.array([1.0, 4.0, 20.0])
    f = maths.LUFactorization(lu=np.tril(lower, -1) + upper, pivots=np.arange(3),
                               parity=np.array(1.0), singular=np.array(False))
    y1 = 1.0
    y2 = 4.0 - 2.0 * y1
    y3 = 20.0 - 3.0 * y1 - 4.0 * y2
    np.testing.assert_allclose(maths.lu_solve(f, b), [y1, y2, y3])


@given(hnp.arrays(np.float64, (3, 5, 5), elements=finite))
def test_determinant_matches_numpy(a):
    np.testing.assert_allclose(maths.determinant(a), np.linalg.det(a), rtol=1e-8,
                               atol=1e-8 * np.abs(a).max(initial=1.0) ** 5)


def test_determinant_of_singular_matrix_is_zero_without_error():
    assert maths.determinant([[1.0, 2.0], [2.0, 4.0]]) == 0.0
    assert maths.determinant(np.zeros((3, 3))) == 0.0


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 7))
def test_inverse_matches_numpy(seed, n):
    a = well_conditioned(n, seed)
    np.testing.assert_allclose(maths.inverse(a), np.linalg.inv(a), rtol=1e-10, atol=1e-12)


def test_batched_inverse_of_transforms_matches_numpy():
    rng = np.random.default_rng(7)
    a = rng.normal(size=(5000, 4, 4)) + 4 * np.eye(4)
    inverse = maths.inverse(a)
    np.testing.assert_allclose(inverse, np.linalg.inv(a), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a @ inverse, np.broadcast_to(np.eye(4), a.shape), atol=1e-12)


def test_batch_shape_is_kept_and_input_is_not_modified():
    a = np.random.default_rng(3).normal(size=(2, 3, 4, 4)) + 5 * np.eye(4)
    original = a.copy()
    assert maths.inverse(a).shape == (2, 3, 4, 4)
    assert maths.lu_factor(a).pivots.shape == (2, 3, 4)
    assert maths.determinant(a).shape == (2, 3)
    np.testing.assert_array_equal(a, original)


@pytest.mark.parametrize("matrix", [
    [[1.0, 2.0], [2.0, 4.0]],
    [[0.0, 0.0], [1.0, 1.0]],
    [[1.0, 1.0, 1.0], [1.0, 2.0, 3.0], [2.0, 3.0, 4.0]],
])
def test_singular_matrices_raise(matrix):
    with pytest.raises(SingularMatrixError, match="singular"):
        maths.inverse(matrix)
    with pytest.raises(SingularMatrixError, match="singular"):
        maths.solve(matrix, np.ones(len(matrix)))


def test_near_singular_matrix_raises_and_rtol_relaxes_it():
    a = np.array([[1.0, 1.0], [1.0, 1.0 + 1e-14]])
    with pytest.raises(SingularMatrixError, match="rtol=1e-12"):
        maths.inverse(a)
    np.testing.assert_allclose(maths.inverse(a, rtol=1e-15) @ a, np.eye(2), atol=1e-1)


def test_batch_with_singular_members_names_them_or_returns_nan():
    a = np.tile(np.eye(3), (6, 1, 1))
    a[2] = 0.0
    a[4, 1] = a[4, 0]
    with pytest.raises(SingularMatrixError, match=r"index \(2,\); 2 singular") as caught:
        maths.inverse(a)
    assert caught.value.indices == [(2,), (4,)]
    result = maths.inverse(a, on_singular="nan")
    assert np.isnan(result[[2, 4]]).all()
    np.testing.assert_array_equal(result[[0, 1, 3, 5]], np.tile(np.eye(3), (4, 1, 1)))
    f = maths.lu_factor(a, on_singular="nan")
    np.testing.assert_array_equal(f.singular, [False, False, True, False, True, False])
    assert np.isnan(maths.lu_solve(f, np.ones((6, 3)))[2]).all()


@pytest.mark.parametrize("bad, message", [
    (np.ones((2, 3)), "square"),
    (np.ones(3), "trailing shape"),
    ([[1.0, np.nan], [0.0, 1.0]], "NaN"),
    (np.zeros((0, 0)), "empty"),
])
def test_bad_matrices_raise_input_errors(bad, message):
    with pytest.raises(InvalidInputError, match=message):
        maths.inverse(bad)


def test_bad_options_and_right_hand_sides_raise():
    f = maths.lu_factor(np.eye(3))
    with pytest.raises(InvalidInputError, match="shape"):
        maths.lu_solve(f, np.ones(4))
    with pytest.raises(InvalidInputError, match="on_singular"):
        maths.inverse(np.eye(2), on_singular="ignore")


@given(m=st.integers(1, 8), n=st.integers(1, 5), seed=st.integers(0, 2**32 - 1))
def test_least_squares_matches_scipy(m, n, seed):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(m, n))
    b = rng.normal(size=m)
    expected, _, rank, singular_values = scipy.linalg.lstsq(a, b)
    result = maths.lstsq_svd(a, b)
    np.testing.assert_allclose(result.x, expected, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(result.singular_values, singular_values, rtol=1e-12)
    assert result.rank == rank
    assert result.residual == pytest.approx(np.linalg.norm(a @ expected - b), abs=1e-10)


def test_threshold_zeroes_small_singular_values():
    # Two nearly dependent columns: without a threshold the solution explodes.
    a = np.array([[1.0, 1.0], [1.0, 1.0 + 1e-10], [1.0, 1.0 - 1e-10]])
    b = np.array([2.0, 2.0, 2.0 + 1e-6])
    loose = maths.lstsq_svd(a, b)
    trimmed = maths.lstsq_svd(a, b, threshold=1e-6)
    assert loose.rank == 2 and trimmed.rank == 1
    assert np.abs(loose.x).max() > 1e3
    # Rank 1: the minimum-norm solution splits the weight evenly.
    np.testing.assert_allclose(trimmed.x, [1.0, 1.0], atol=1e-6)
    assert trimmed.singular_values[1] < 1e-6  # reported even though zeroed


def test_least_squares_rejects_ambiguous_thresholds():
    with pytest.raises(InvalidInputError, match="not both"):
        maths.lstsq_svd(np.eye(2), np.ones(2), rcond=1e-3, threshold=1e-3)


@given(seed=st.integers(0, 2**32 - 1))
def test_nearest_rotation_strips_scale_and_shear(seed):
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    rotation = Rotation.random(random_state=seed).as_matrix()
    stretch = np.diag(rng.uniform(0.2, 5.0, 3))
    # R @ S with S symmetric positive definite: the polar factor is R exactly.
    np.testing.assert_allclose(maths.nearest_rotation(rotation @ stretch), rotation, atol=1e-10)
    noisy = maths.nearest_rotation(rotation + rng.normal(scale=0.3, size=(3, 3)))
    np.testing.assert_allclose(noisy @ noisy.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(noisy) == pytest.approx(1.0)


def test_nearest_rotation_of_a_reflection_is_proper_and_of_flat_matrix_raises():
    assert np.linalg.det(maths.nearest_rotation(np.diag([1.0, 1.0, -1.0]))) == pytest.approx(1.0)
    with pytest.raises(SingularMatrixError, match="rank below 3"):
        maths.nearest_rotation(np.diag([1.0, 1.0, 0.0]))


@pytest.mark.parametrize("n", [1, 2, 3, 4, 6])
def test_determinant_by_either_method_matches_numpy_on_every_size(n):
    a = np.random.default_rng(n).normal(size=(200, n, n))
    np.testing.assert_allclose(maths.determinant(a), np.linalg.det(a), rtol=1e-10, atol=1e-12)
    # Swapping two rows flips the sign; scaling a row scales the determinant.
    swapped = a[:, ::-1] if n > 1 else a
    sign = (-1) ** (n // 2)
    np.testing.assert_allclose(maths.determinant(swapped), sign * np.linalg.det(a), rtol=1e-10, atol=1e-12)
