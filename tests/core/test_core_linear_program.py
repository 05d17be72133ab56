"""Simplex method (B.9): textbook problems with known optima, Beale's cycling
example, infeasible and unbounded detection, and agreement with
scipy.optimize.linprog (HiGHS) on random feasible bounded problems."""

import numpy as np
import pytest
import scipy.optimize
from hypothesis import given, settings
from hypothesis import strategies as st

from animtools.errors import AnimToolsError, InvalidInputError
from animtools.optimize import InfeasibleProblemError, UnboundedProblemError, linprog


def test_wyndor_glass():
    # Hillier & Lieberman: max 3x + 5y, x <= 4, 2y <= 12, 3x + 2y <= 18 -> (2, 6), 36.
    result = linprog([3, 5], A_ub=[[1, 0], [0, 2], [3, 2]], b_ub=[4, 12, 18], maximize=True)
    np.testing.assert_allclose(result.x, [2, 6], atol=1e-12)
    assert result.value == pytest.approx(36.0)
    np.testing.assert_allclose(result.slack, [2, 0, 0], atol=1e-12)


def test_diet_style_minimum_with_ge_constraints():
    # min 2x + 3y with x + y >= 4, x + 3y >= 6 (as -x - y <= -4 ...): corner (3, 1), value 9.
    result = linprog([2, 3], A_ub=[[-1, -1], [-1, -3]], b_ub=[-4, -6])
    np.testing.assert_allclose(result.x, [3, 1], atol=1e-12)
    assert result.value == pytest.approx(9.0)


def test_equalities_and_redundant_rows():
    # x + y + z = 1 twice (redundant), min x - y + 2z -> y = 1, value -1.
    result = linprog([1, -1, 2], A_eq=[[1, 1, 1], [2, 2, 2]], b_eq=[1, 2])
    np.testing.assert_allclose(result.x, [0, 1, 0], atol=1e-12)
    assert result.value == pytest.approx(-1.0)


def test_beale_cycling_example_terminates_with_bland():
    # Beale (1955): Dantzig's largest-coefficient rule cycles here; optimum -1/20.
    c = [-0.75, 150, -0.02, 6]
    a = [[0.25, -60, -0.04, 9], [0.5, -90, -0.02, 3], [0, 0, 1, 0]]
    result = linprog(c, A_ub=a, b_ub=[0, 0, 1])
    assert result.value == pytest.approx(-0.05, abs=1e-12)
    np.testing.assert_allclose(result.x, [0.04, 0, 1, 0], atol=1e-12)


def test_klee_minty_cube():
    # max sum 2^(n-j) x_j with the Klee-Minty constraints: optimum 5^n at x = (0, ..., 0, 5^n).
    n = 5
    a = np.zeros((n, n))
    for i in range(n):
        a[i, :i] = 2.0 ** (i + 1 - np.arange(i))
        a[i, i] = 1.0
    b = 5.0 ** np.arange(1, n + 1)
    c = 2.0 ** np.arange(n - 1, -1, -1)
    result = linprog(c, A_ub=a, b_ub=b, maximize=True)
    assert result.value == pytest.approx(5.0 ** n)
    np.testing.assert_allclose(result.x, [0, 0, 0, 0, 5.0 ** n], atol=1e-9)


def test_infeasible_detected():
    with pytest.raises(InfeasibleProblemError, match="no common solution"):
        linprog([1, 1], A_ub=[[1, 0], [-1, 0]], b_ub=[1, -2])
    with pytest.raises(InfeasibleProblemError):
        linprog([1], A_eq=[[1]], b_eq=[-1])  # x >= 0
    assert issubclass(InfeasibleProblemError, AnimToolsError)


def test_unbounded_detected():
    with pytest.raises(UnboundedProblemError, match="unbounded"):
        linprog([1, 0], A_ub=[[1, -1]], b_ub=[1], maximize=True)
    with pytest.raises(UnboundedProblemError):
        linprog([-1, 0])
    assert issubclass(UnboundedProblemError, AnimToolsError)


def test_bad_shapes():
    with pytest.raises(InvalidInputError):
        linprog([1, 2], A_ub=[[1, 2, 3]], b_ub=[1])
    with pytest.raises(InvalidInputError):
        linprog([1, 2], A_ub=[[1, 2]], b_ub=[1, 2])
    with pytest.raises(InvalidInputError):
        linprog([1, 2], A_ub=[[1, 2]])
    with pytest.raises(InvalidInputError):
        linprog([np.nan, 1])


@settings(deadline=None, max_examples=50)
@given(st.integers(0, 2**32 - 1), st.integers(1, 6), st.integers(0, 6), st.integers(0, 3), st.booleans())
def test_matches_highs_on_random_feasible_problems(seed, n, m_ub, m_eq, maximize):
    rng = np.random.default_rng(seed)
    x0 = rng.uniform(0, 2, n) * (rng.uniform(size=n) < 0.7)
    a_ub = rng.integers(-5, 6, (m_ub, n)).astype(float)
    b_ub = a_ub @ x0 + rng.uniform(0, 2, m_ub) * (rng.uniform(size=m_ub) < 0.7)
    # A box keeps the problem bounded either way.
    a_ub = np.vstack((a_ub, np.ones(n)))
    b_ub = np.append(b_ub, x0.sum() + 3.0)
    a_eq = rng.integers(-5, 6, (m_eq, n)).astype(float)
    b_eq = a_eq @ x0
    c = rng.integers(-5, 6, n).astype(float)
    kwargs = dict(A_ub=a_ub, b_ub=b_ub, A_eq=a_eq if m_eq else None, b_eq=b_eq if m_eq else None)
    ours = linprog(c, maximize=maximize, **kwargs)
    oracle = scipy.optimize.linprog(-c if maximize else c, bounds=(0, None), method="highs", **kwargs)
    assert oracle.status == 0
    expected = -oracle.fun if maximize else oracle.fun
    assert ours.value == pytest.approx(expected, abs=1e-7 * max(1, abs(expected)))
    assert np.all(ours.x >= 0)
    assert np.all(a_ub @ ours.x <= b_ub + 1e-8)
    if m_eq:
        np.testing.assert_allclose(a_eq @ ours.x, b_eq, atol=1e-8)
    np.testing.assert_allclose(ours.slack, b_ub - a_ub @ ours.x)
