"""Optimisation of B.9: Rosenbrock, convex quadratics, an equality-constrained
quadratic with a closed form, and agreement with scipy.optimize.minimize."""

import numpy as np
import pytest
import scipy.optimize

from animtools import optimize
from animtools.errors import InvalidInputError


def rosenbrock(x):
    return (1 - x[0]) ** 2 + 100 * (x[1] - x[0] ** 2) ** 2


def rosenbrock_grad(x):
    return np.array([-2 * (1 - x[0]) - 400 * x[0] * (x[1] - x[0] ** 2), 200 * (x[1] - x[0] ** 2)])


def rosenbrock_hess(x):
    return np.array([[2 - 400 * (x[1] - 3 * x[0] ** 2), -400 * x[0]], [-400 * x[0], 200.0]])


def quadratic(n, seed, condition=50.0):
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    a = q @ np.diag(np.geomspace(1.0, condition, n)) @ q.T
    b = rng.normal(size=n)
    return a, b, (lambda x: 0.5 * x @ a @ x - b @ x), (lambda x: a @ x - b), (lambda x: a)


START = np.array([-1.2, 1.0])


def test_newton_rosenbrock():
    result = optimize.newton(rosenbrock, rosenbrock_grad, rosenbrock_hess, START)
    assert result.converged
    np.testing.assert_allclose(result.x, [1.0, 1.0], atol=1e-10)
    assert result.iterations < 50


def test_conjugate_gradient_rosenbrock():
    result = optimize.conjugate_gradient(rosenbrock, rosenbrock_grad, START, tolerance=1e-8)
    assert result.converged
    np.testing.assert_allclose(result.x, [1.0, 1.0], atol=1e-6)


def test_gradient_descent_rosenbrock():
    # Steepest descent zig-zags down the banana valley (the slow convergence
    # B.9.2 warns about), so it gets a looser tolerance and many steps.
    result = optimize.gradient_descent(rosenbrock, rosenbrock_grad, START, tolerance=1e-5)
    assert result.converged
    np.testing.assert_allclose(result.x, [1.0, 1.0], atol=1e-4)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("method", ["gradient_descent", "conjugate_gradient", "newton"])
def test_convex_quadratic_minimiser(method, seed):
    n = 2 + seed
    a, b, f, grad, hess = quadratic(n, seed)
    expected = np.linalg.solve(a, b)
    x0 = np.zeros(n)
    if method == "newton":
        result = optimize.newton(f, grad, hess, x0)
        assert result.iterations <= 2  # exact on a quadratic: one full step
    else:
        # A gradient of 1e-8 is about the smallest that f's own rounding
        # lets a line search resolve at this scale.
        result = getattr(optimize, method)(f, grad, x0, tolerance=1e-8)
    assert result.converged
    np.testing.assert_allclose(result.x, expected, atol=1e-7)
    assert result.value == pytest.approx(f(expected), abs=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_agrees_with_scipy_on_random_convex_problems(seed):
    # A strictly convex non-quadratic: quadratic plus a log-sum-exp term.
    rng = np.random.default_rng(100 + seed)
    n = 3 + seed % 3
    a, b, fq, gq, hq = quadratic(n, seed, condition=10.0)
    c = rng.normal(size=(4, n))

    def f(x):
        return fq(x) + np.log(np.sum(np.exp(c @ x)))

    def grad(x):
        p = np.exp(c @ x)
        p /= p.sum()
        return gq(x) + c.T @ p

    def hess(x):
        p = np.exp(c @ x)
        p /= p.sum()
        return a + c.T @ (np.diag(p) - np.outer(p, p)) @ c

    x0 = rng.normal(size=n)
    reference = scipy.optimize.minimize(f, x0, jac=grad, hess=hess, method="trust-exact", tol=1e-12).x
    for result in (optimize.newton(f, grad, hess, x0),
                   optimize.conjugate_gradient(f, grad, x0, tolerance=1e-8),
                   optimize.gradient_descent(f, grad, x0, tolerance=1e-8)):
        assert result.converged
        np.testing.assert_allclose(result.x, reference, atol=1e-6)


def test_newton_falls_back_to_gradient_where_hessian_is_indefinite():
    # f = x^4/4 - x^2/2 + y^2 has H indefinite at x = 0.1; the Newton step
    # there points uphill, and the method must still reach a minimum x = +-1.
    f = lambda v: v[0] ** 4 / 4 - v[0] ** 2 / 2 + v[1] ** 2
    grad = lambda v: np.array([v[0] ** 3 - v[0], 2 * v[1]])
    hess = lambda v: np.array([[3 * v[0] ** 2 - 1, 0.0], [0.0, 2.0]])
    result = optimize.newton(f, grad, hess, [0.1, 0.5])
    assert result.converged
    np.testing.assert_allclose(np.abs(result.x), [1.0, 0.0], atol=1e-10)
    assert result.value == pytest.approx(-0.25)


def test_lagrange_closed_form():
    # min x^2 + y^2 s.t. x + y = 1 -> (0.5, 0.5), lambda = -1.
    result = optimize.lagrange_equality(
        lambda x: x @ x, lambda x: 2 * x, lambda x: 2 * np.eye(2),
        lambda x: np.array([x[0] + x[1] - 1]), lambda x: np.array([[1.0, 1.0]]), [3.0, -7.0])
    assert result.converged
    np.testing.assert_allclose(result.x, [0.5, 0.5], atol=1e-12)
    np.testing.assert_allclose(result.multipliers, [-1.0], atol=1e-12)
    assert result.value == pytest.approx(0.5)


@pytest.mark.parametrize("seed", range(4))
def test_lagrange_random_equality_constrained_quadratic(seed):
    rng = np.random.default_rng(seed)
    n, k = 5, 2
    a, b, f, grad, hess = quadratic(n, seed)
    m = rng.normal(size=(k, n))
    r = rng.normal(size=k)
    kkt = np.block([[a, m.T], [m, np.zeros((k, k))]])
    expected = np.linalg.solve(kkt, np.concatenate((b, r)))[:n]
    result = optimize.lagrange_equality(f, grad, hess, lambda x: m @ x - r, lambda x: m, np.zeros(n))
    assert result.converged
    np.testing.assert_allclose(result.x, expected, atol=1e-10)


def test_lagrange_nonlinear_constraint_with_curvature():
    # min x + y on the unit circle -> (-1/sqrt2, -1/sqrt2).
    result = optimize.lagrange_equality(
        lambda x: x[0] + x[1], lambda x: np.ones(2), lambda x: np.zeros((2, 2)),
        lambda x: np.array([x @ x - 1]), lambda x: 2 * x[None, :], [-0.5, -1.0],
        constraint_hess=lambda x: 2 * np.eye(2)[None])
    assert result.converged
    np.testing.assert_allclose(result.x, [-2 ** -0.5, -2 ** -0.5], atol=1e-10)


def test_bad_input_raises():
    f, grad = (lambda x: x @ x), (lambda x: 2 * x)
    with pytest.raises(InvalidInputError):
        optimize.gradient_descent(f, grad, [np.nan, 1.0])
    with pytest.raises(InvalidInputError):
        optimize.conjugate_gradient(f, grad, np.zeros((2, 2)))
    with pytest.raises(InvalidInputError):
        optimize.newton(f, grad, lambda x: np.eye(3), [1.0, 2.0])
    with pytest.raises(InvalidInputError):
        optimize.gradient_descent(f, lambda x: np.ones(3), [1.0, 2.0])
    with pytest.raises(InvalidInputError):
        optimize.gradient_descent(f, grad, [1.0], tolerance=-1)
    with pytest.raises(InvalidInputError):
        optimize.newton(f, grad, lambda x: 2 * np.eye(1), [1.0], max_iterations=0)
    with pytest.raises(InvalidInputError):
        optimize.gradient_descent(lambda x: np.inf, grad, [1.0])
    with pytest.raises(InvalidInputError):  # dependent constraints
        optimize.lagrange_equality(f, grad, lambda x: 2 * np.eye(2), lambda x: np.array([x[0], 2 * x[0]]),
                                   lambda x: np.array([[1.0, 0.0], [2.0, 0.0]]), [1.0, 1.0])
    with pytest.raises(InvalidInputError):
        optimize.lagrange_equality(f, grad, lambda x: 2 * np.eye(2), lambda x: np.array([x[0]]),
                                   lambda x: np.ones((1, 3)), [1.0, 1.0])
