"""Numerical optimisation of Parent's Appendix B.9.

Unconstrained minimisation of a smooth ``f: R^n -> R`` by gradient descent,
nonlinear conjugate gradients and Newton's method (B.9.2, Eq. B.166 as
corrected in ERRATA: ``x_n = x_{n-1} - H(x_{n-1})^-1 grad f(x_{n-1})``), and
equality-constrained minimisation by Lagrange multipliers (Eqs. B.168-B.169)
solved by Newton's method on the KKT system.

Every method takes plain callables ``f(x) -> float``, ``grad(x) -> (n,)``
(and ``hess(x) -> (n, n)``) and returns a small named tuple.  A step length
is chosen by backtracking until the Armijo sufficient-decrease condition
holds, which keeps all three unconstrained methods monotone.
"""

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe
from ..errors import InvalidInputError, SingularMatrixError
from ..maths import lstsq_svd, solve

__all__ = [
    "OptimizeResult",
    "ConstrainedResult",
    "gradient_descent",
    "conjugate_gradient",
    "newton",
    "lagrange_equality",
]


class OptimizeResult(NamedTuple):
    """Outcome of an unconstrained minimisation.

    Returned by :func:`gradient_descent`, :func:`conjugate_gradient` and
    :func:`newton`.

    Attributes
    ----------
    x : (n,) ndarray
        The last iterate, the minimum when converged.
    value : float
        ``f(x)``.
    iterations : int
        The number of iterations taken.
    converged : bool
        True when the gradient norm fell to the tolerance (or the iterate
        stopped moving at the limit of float64 precision with a gradient
        that is tiny relative to ``f``).

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import optimize
    >>> f = lambda x: (x[0] - 1.0) ** 2 + 2.0 * (x[1] + 2.0) ** 2
    >>> grad = lambda x: np.array([2.0 * (x[0] - 1.0), 4.0 * (x[1] + 2.0)])
    >>> result = optimize.gradient_descent(f, grad, [0.0, 0.0])
    >>> result.value, bool(result.converged)
    (0.0, True)
    """

    x: np.ndarray
    value: float
    iterations: int
    converged: bool


class ConstrainedResult(NamedTuple):
    """Outcome of :func:`lagrange_equality`.

    Attributes
    ----------
    x : (n,) ndarray
        The last iterate, the constrained minimum when converged.
    value : float
        ``f(x)``.
    iterations : int
        The number of Newton steps taken.
    converged : bool
        True when both the stationarity and the constraint residual are
        within the tolerance.
    multipliers : (k,) ndarray
        The Lagrange multipliers, the lambdas of Eq. B.169.

    Examples
    --------
    Minimise ``x^2 + y^2`` on the line ``x + y = 1``:

    >>> import numpy as np
    >>> from animtools import optimize
    >>> result = optimize.lagrange_equality(
    ...     lambda x: x @ x, lambda x: 2 * x, lambda x: 2 * np.eye(2),
    ...     lambda x: [x[0] + x[1] - 1.0], lambda x: [[1.0, 1.0]], [0.0, 0.0])
    >>> result.x.tolist(), result.multipliers.tolist(), bool(result.converged)
    ([0.5, 0.5], [-1.0], True)
    """

    x: np.ndarray
    value: float
    iterations: int
    converged: bool
    multipliers: np.ndarray


_ARMIJO = 1e-4
_SHRINK = 0.5


def _start(x0):
    x = as_float_array(x0, "x0")
    if x.ndim != 1 or x.size == 0:
        raise InvalidInputError(f"x0 must be a non-empty vector, got shape {x.shape}")
    return x.copy()


def _check_options(tolerance, max_iterations):
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InvalidInputError(f"tolerance must be positive and finite, got {describe(tolerance)}")
    if int(max_iterations) != max_iterations or max_iterations < 1:
        raise InvalidInputError(f"max_iterations must be a positive integer, got {describe(max_iterations)}")
    return float(tolerance), int(max_iterations)


def _value(f, x):
    try:
        value = float(f(x))
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"f must return a number: {exc}") from None
    return value


def _gradient(grad, x):
    g = as_float_array(grad(x), "grad(x)", finite=False)
    if g.shape != x.shape:
        raise InvalidInputError(f"grad(x) must have shape {x.shape}, got {g.shape}")
    return g


def _hessian(hess, x):
    h = as_float_array(hess(x), "hess(x)")
    if h.shape != (x.size, x.size):
        raise InvalidInputError(f"hess(x) must have shape {(x.size, x.size)}, got {h.shape}")
    return h


def _backtrack(f, x, fx, g, direction, step=1.0, max_halvings=60):
    """Largest ``step * 2^-k`` meeting the Armijo condition; 0 if none does.

    Non-finite trial values count as failures, so a direction that runs
    into an overflow region simply gets a shorter step.
    """
    slope = float(g @ direction)
    for _ in range(max_halvings):
        trial = x + step * direction
        ft = _value(f, trial)
        # ft < fx as well: once step * slope is below f's rounding, the
        # Armijo test alone would accept steps that make no progress.
        if np.isfinite(ft) and ft < fx and ft <= fx + _ARMIJO * step * slope:
            return step, trial, ft
        step *= _SHRINK
    return 0.0, x, fx


def _finite_start(f, grad, x):
    fx = _value(f, x)
    g = _gradient(grad, x)
    if not np.isfinite(fx) or not np.all(np.isfinite(g)):
        raise InvalidInputError("f or grad is not finite at x0")
    return fx, g


def gradient_descent(f: Callable[[np.ndarray], float], grad: Callable[[np.ndarray], npt.ArrayLike],
                     x0: npt.ArrayLike, tolerance: float = 1e-8, max_iterations: int = 100000) -> OptimizeResult:
    """Steepest descent ``x_n = x_{n-1} - t grad f(x_{n-1})`` (B.9.2) with backtracking.

    The step ``t`` is halved until the Armijo condition holds; the trial
    step starts at twice the last accepted one, so the step size adapts to
    the local curvature instead of restarting at 1 every time.

    Parameters
    ----------
    f : callable
        The objective, ``f(x) -> float`` for an (n,) array ``x``.
    grad : callable
        Its gradient, ``grad(x) -> (n,)``.
    x0 : (n,) array_like
        The starting point.
    tolerance : float, optional
        Stop when ``|grad f(x)| <= tolerance``; positive.
    max_iterations : int, optional
        The most iterations, at least 1.

    Returns
    -------
    OptimizeResult
        The last iterate, its value, the iterations and whether it converged.

    Raises
    ------
    InvalidInputError
        If ``x0`` is not a non-empty vector, ``f`` or ``grad`` return
        something of the wrong shape or are not finite at ``x0``, or an
        option is invalid.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import optimize
    >>> f = lambda x: (x[0] - 1.0) ** 2 + 2.0 * (x[1] + 2.0) ** 2
    >>> grad = lambda x: np.array([2.0 * (x[0] - 1.0), 4.0 * (x[1] + 2.0)])
    >>> result = optimize.gradient_descent(f, grad, [0.0, 0.0])
    >>> np.round(result.x, 6).tolist(), bool(result.converged)
    ([1.0, -2.0], True)
    """
    tolerance, max_iterations = _check_options(tolerance, max_iterations)
    x = _start(x0)
    fx, g = _finite_start(f, grad, x)
    step = 1.0
    for iteration in range(max_iterations):
        if np.linalg.norm(g) <= tolerance:
            return OptimizeResult(x, fx, iteration, True)
        step, x_new, f_new = _backtrack(f, x, fx, g, -g, step=min(2.0 * step, 1e10) if step else 1.0)
        if step == 0.0:
            # No decrease is representable along -g: x is a minimum to
            # float64 precision, converged if the gradient is tiny relative to f.
            return OptimizeResult(x, fx, iteration, bool(np.linalg.norm(g) <= 1e-6 * (1 + abs(fx))))
        x, fx = x_new, f_new
        g = _gradient(grad, x)
    return OptimizeResult(x, fx, max_iterations, bool(np.linalg.norm(g) <= tolerance))


def conjugate_gradient(f: Callable[[np.ndarray], float], grad: Callable[[np.ndarray], npt.ArrayLike],
                       x0: npt.ArrayLike, tolerance: float = 1e-8, max_iterations: int = 20000,
                       restart: int | None = None) -> OptimizeResult:
    """Nonlinear conjugate gradients, Polak-Ribiere+ (B.9.2).

    ``beta = max(0, g_n . (g_n - g_{n-1}) / |g_{n-1}|^2)`` and
    ``d_n = -g_n + beta d_{n-1}``; ``beta`` is reset to 0 (a steepest-descent
    restart) every ``restart`` iterations and whenever ``d_n`` is not a
    descent direction, which an inexact line search can cause.

    Parameters
    ----------
    f : callable
        The objective, ``f(x) -> float`` for an (n,) array ``x``.
    grad : callable
        Its gradient, ``grad(x) -> (n,)``.
    x0 : (n,) array_like
        The starting point.
    tolerance : float, optional
        Stop when ``|grad f(x)| <= tolerance``; positive.
    max_iterations : int, optional
        The most iterations, at least 1.
    restart : int, optional
        Restart with steepest descent every this many iterations (default n).

    Returns
    -------
    OptimizeResult
        The last iterate, its value, the iterations and whether it converged.

    Raises
    ------
    InvalidInputError
        If ``x0`` is not a non-empty vector, ``f`` or ``grad`` return
        something of the wrong shape or are not finite at ``x0``, or an
        option is invalid.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import optimize
    >>> f = lambda x: (x[0] - 1.0) ** 2 + 2.0 * (x[1] + 2.0) ** 2
    >>> grad = lambda x: np.array([2.0 * (x[0] - 1.0), 4.0 * (x[1] + 2.0)])
    >>> result = optimize.conjugate_gradient(f, grad, [0.0, 0.0])
    >>> np.round(result.x, 6).tolist(), bool(result.converged)
    ([1.0, -2.0], True)
    """
    tolerance, max_iterations = _check_options(tolerance, max_iterations)
    x = _start(x0)
    restart = x.size if restart is None else int(restart)
    if restart < 1:
        raise InvalidInputError(f"restart must be a positive integer, got {describe(restart)}")
    fx, g = _finite_start(f, grad, x)
    d = -g
    step = 1.0
    for iteration in range(max_iterations):
        if np.linalg.norm(g) <= tolerance:
            return OptimizeResult(x, fx, iteration, True)
        # Start from twice the last accepted step: CG directions keep a
        # similar scale, so this saves most of the halvings.
        step, x_new, f_new = _backtrack(f, x, fx, g, d, step=min(2.0 * step, 1e10) if step else 1.0)
        if step == 0.0:
            if np.array_equal(d, -g):
                return OptimizeResult(x, fx, iteration, bool(np.linalg.norm(g) <= 1e-6 * (1 + abs(fx))))
            d, step = -g, 1.0
            continue
        x, fx = x_new, f_new
        g_new = _gradient(grad, x)
        beta = max(0.0, float(g_new @ (g_new - g)) / float(g @ g))
        if (iteration + 1) % restart == 0:
            beta = 0.0
        d = -g_new + beta * d
        if g_new @ d >= 0:
            d = -g_new
        g = g_new
    return OptimizeResult(x, fx, max_iterations, bool(np.linalg.norm(g) <= tolerance))


def newton(f: Callable[[np.ndarray], float], grad: Callable[[np.ndarray], npt.ArrayLike],
           hess: Callable[[np.ndarray], npt.ArrayLike], x0: npt.ArrayLike, tolerance: float = 1e-10,
           max_iterations: int = 200) -> OptimizeResult:
    """Damped Newton's method, Eq. B.166 as corrected: ``d = -H^-1 grad f``.

    The Newton direction is taken with a backtracking step (full step
    first, so convergence is quadratic near a minimum).  Where H is singular
    or ``d`` is not a descent direction (H not positive definite) the step
    falls back to ``-grad f``.

    Parameters
    ----------
    f : callable
        The objective, ``f(x) -> float`` for an (n,) array ``x``.
    grad : callable
        Its gradient, ``grad(x) -> (n,)``.
    hess : callable
        Its Hessian, ``hess(x) -> (n, n)``.
    x0 : (n,) array_like
        The starting point.
    tolerance : float, optional
        Stop when ``|grad f(x)| <= tolerance``; positive.
    max_iterations : int, optional
        The most iterations, at least 1.

    Returns
    -------
    OptimizeResult
        The last iterate, its value, the iterations and whether it converged.

    Raises
    ------
    InvalidInputError
        If ``x0`` is not a non-empty vector, ``f``, ``grad`` or ``hess`` return
        something of the wrong shape or are not finite at ``x0``, or an
        option is invalid.

    Examples
    --------
    Rosenbrock's valley, from the classic start:

    >>> import numpy as np
    >>> from animtools import optimize
    >>> f = lambda x: (1 - x[0]) ** 2 + 100 * (x[1] - x[0] ** 2) ** 2
    >>> grad = lambda x: np.array([-2 * (1 - x[0]) - 400 * x[0] * (x[1] - x[0] ** 2),
    ...                            200 * (x[1] - x[0] ** 2)])
    >>> hess = lambda x: np.array([[2 - 400 * (x[1] - 3 * x[0] ** 2), -400 * x[0]],
    ...                            [-400 * x[0], 200.0]])
    >>> result = optimize.newton(f, grad, hess, [-1.2, 1.0])
    >>> np.round(result.x, 6).tolist(), bool(result.converged)
    ([1.0, 1.0], True)
    """
    tolerance, max_iterations = _check_options(tolerance, max_iterations)
    x = _start(x0)
    fx, g = _finite_start(f, grad, x)
    for iteration in range(max_iterations):
        if np.linalg.norm(g) <= tolerance:
            return OptimizeResult(x, fx, iteration, True)
        h = _hessian(hess, x)
        try:
            d = -solve(h, g)
        except SingularMatrixError:
            d = None
        if d is None or not np.all(np.isfinite(d)) or g @ d >= 0:
            d = -g
        step, x_new, f_new = _backtrack(f, x, fx, g, d)
        if step == 0.0 and not np.array_equal(d, -g):
            d = -g
            step, x_new, f_new = _backtrack(f, x, fx, g, d)
        if step == 0.0:
            return OptimizeResult(x, fx, iteration, bool(np.linalg.norm(g) <= 1e-6 * (1 + abs(fx))))
        x, fx = x_new, f_new
        g = _gradient(grad, x)
    return OptimizeResult(x, fx, max_iterations, bool(np.linalg.norm(g) <= tolerance))


def _constraint_evaluator(constraints, jac, n):
    """``x -> (c(x), J(x))`` with shapes (k,) and (k, n) checked; a single constraint's J may be (n,)."""

    def evaluate(x):
        c = np.atleast_1d(as_float_array(constraints(x), "constraints(x)"))
        j = as_float_array(jac(x), "jac(x)")
        if c.ndim != 1:
            raise InvalidInputError(f"constraints(x) must be a vector, got shape {c.shape}")
        if j.ndim == 1 and c.size == 1:
            j = j[None, :]
        if j.shape != (c.size, n):
            raise InvalidInputError(f"jac(x) must have shape {(c.size, n)}, got {j.shape}")
        return c, j

    return evaluate


def _lagrangian_hessian(hess, constraint_hess, x, multipliers):
    """``W = hess f + sum_i lambda_i hess c_i``, the curvature of the Lagrangian (Eq. B.169)."""
    w = _hessian(hess, x)
    if constraint_hess is not None:
        k, n = multipliers.size, x.size
        ch = as_float_array(constraint_hess(x), "constraint_hess(x)")
        if ch.shape != (k, n, n):
            raise InvalidInputError(f"constraint_hess(x) must have shape {(k, n, n)}, got {ch.shape}")
        w = w + np.tensordot(multipliers, ch, axes=1)
    return w


def _kkt_step(w, j, g, c):
    """The Newton step ``dx`` and the new multipliers: the solution of the KKT system."""
    n, k = g.size, c.size
    kkt = np.zeros((n + k, n + k))
    kkt[:n, :n] = w
    kkt[:n, n:] = j.T
    kkt[n:, :n] = j
    try:
        solution = solve(kkt, -np.concatenate((g, c)))
    except SingularMatrixError:
        raise InvalidInputError(
            "the KKT matrix is singular: constraint gradients are dependent or f is not"
            " curved on the constraint surface") from None
    return solution[:n], solution[n:]


def lagrange_equality(f: Callable[[np.ndarray], float], grad: Callable[[np.ndarray], npt.ArrayLike],
                      hess: Callable[[np.ndarray], npt.ArrayLike], constraints: Callable[[np.ndarray], npt.ArrayLike],
                      jac: Callable[[np.ndarray], npt.ArrayLike], x0: npt.ArrayLike,
                      constraint_hess: Callable[[np.ndarray], npt.ArrayLike] | None = None,
                      tolerance: float = 1e-10, max_iterations: int = 100) -> ConstrainedResult:
    """Minimise f subject to ``c(x) = 0`` via the Lagrangian of Eqs. B.168-B.169.

    The stationarity conditions ``grad f + J^T lambda = 0``, ``c = 0`` are
    solved by Newton's method on the KKT system ::

        [ W  J^T ] [ dx     ]   [ -grad f ]
        [ J   0  ] [ lambda ] = [ -c      ],

    ``W = hess f + sum_i lambda_i hess c_i`` (the last term only when
    ``constraint_hess`` is given; for linear constraints it is zero and one
    step solves a quadratic problem exactly).  The multipliers start at the
    least-squares solution of ``grad f + J^T lambda = 0``.

    Parameters
    ----------
    f : callable
        The objective, ``f(x) -> float`` for an (n,) array ``x``.
    grad : callable
        Its gradient, ``grad(x) -> (n,)``.
    hess : callable
        Its Hessian, ``hess(x) -> (n, n)``.
    constraints : callable
        The k <= n equality constraints, ``constraints(x) -> (k,)``.
    jac : callable
        Their Jacobian, ``jac(x) -> (k, n)`` (an (n,) row for one constraint).
    x0 : (n,) array_like
        The starting point; it need not satisfy the constraints.
    constraint_hess : callable, optional
        The constraints' Hessians, ``constraint_hess(x) -> (k, n, n)``;
        omit for linear constraints.
    tolerance : float, optional
        Stop when both ``|grad f + J^T lambda|`` and ``|c|`` are within it.
    max_iterations : int, optional
        The most Newton steps, at least 1.

    Returns
    -------
    ConstrainedResult
        The last iterate, its value, the steps, whether it converged and
        the multipliers.

    Raises
    ------
    InvalidInputError
        If a callable returns the wrong shape, there are more constraints
        than variables, the KKT matrix is singular, or an option is invalid.

    Examples
    --------
    The lowest point of the plane ``x + y`` on the circle ``x^2 + y^2 = 2``:

    >>> import numpy as np
    >>> from animtools import optimize
    >>> result = optimize.lagrange_equality(
    ...     lambda x: x[0] + x[1], lambda x: np.ones(2), lambda x: np.zeros((2, 2)),
    ...     lambda x: [x @ x - 2.0], lambda x: [2 * x], [-0.5, -1.5],
    ...     constraint_hess=lambda x: 2 * np.eye(2)[None])
    >>> np.round(result.x, 6).tolist(), np.round(result.multipliers, 6).tolist()
    ([-1.0, -1.0], [0.5])
    """
    tolerance, max_iterations = _check_options(tolerance, max_iterations)
    x = _start(x0)
    n = x.size
    c_and_j = _constraint_evaluator(constraints, jac, n)
    c, j = c_and_j(x)
    k = c.size
    if k > n:
        raise InvalidInputError(f"{k} equality constraints on {n} variables leave nothing to minimise")
    g = _gradient(grad, x)
    # Least-squares multipliers of grad f + J^T lambda = 0 to start: with
    # lambda = 0 the constraint curvature would drop out of W, leaving it
    # singular for a linear f.
    multipliers = -lstsq_svd(j.T, g).x
    for iteration in range(max_iterations):
        stationarity = g + j.T @ multipliers
        if iteration > 0 and np.linalg.norm(stationarity) <= tolerance and np.linalg.norm(c) <= tolerance:
            return ConstrainedResult(x, _value(f, x), iteration, True, multipliers)
        w = _lagrangian_hessian(hess, constraint_hess, x, multipliers)
        step, multipliers = _kkt_step(w, j, g, c)
        x = x + step
        c, j = c_and_j(x)
        g = _gradient(grad, x)
        if not np.all(np.isfinite(x)) or not np.all(np.isfinite(g)):
            break
    stationarity = g + j.T @ multipliers
    converged = bool(np.linalg.norm(stationarity) <= tolerance and np.linalg.norm(c) <= tolerance)
    return ConstrainedResult(x, _value(f, x), max_iterations, converged, multipliers)
