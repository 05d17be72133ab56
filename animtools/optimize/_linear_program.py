"""Linear programming by the simplex method (B.9, "Hard and soft constraints").

B.9 describes linear programming as a tilted board (the linear objective)
framed by 2x4s (the linear constraints): the optimum lies at a corner of the
frame, and the simplex method walks from corner to corner, each step lowering
the objective.  :func:`linprog` solves ::

    minimise (or maximise)  c^T x
    subject to              A_ub x <= b_ub,   A_eq x = b_eq,   x >= 0

by the two-phase simplex method on a dense tableau: phase 1 minimises the
sum of artificial variables to find a corner of the feasible region (or prove
there is none), phase 2 minimises the objective from there.  Pivots follow
Bland's rule (lowest-index entering and leaving variable), which cannot
cycle on degenerate corners.  Meant for small problems (tens of variables).
"""

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe
from ..errors import AnimToolsError, InvalidInputError

__all__ = ["InfeasibleProblemError", "LinearProgramResult", "UnboundedProblemError", "linprog"]


class InfeasibleProblemError(AnimToolsError, ValueError):
    """No x satisfies all the constraints of a linear program.

    Raised by :func:`linprog` when phase 1 of the simplex method cannot
    drive the artificial variables to zero.  It is also a ``ValueError``.

    Parameters
    ----------
    *args : object
        The message, as for any exception.

    Examples
    --------
    ``x <= -1`` cannot hold for an ``x >= 0``:

    >>> from animtools import optimize
    >>> try:
    ...     optimize.linprog([1.0], A_ub=[[1.0]], b_ub=[-1.0])
    ... except optimize.InfeasibleProblemError as error:
    ...     print(type(error).__name__, isinstance(error, ValueError))
    InfeasibleProblemError True
    """


class UnboundedProblemError(AnimToolsError, ArithmeticError):
    """The objective of a linear program improves without limit over the feasible region.

    Raised by :func:`linprog` when an entering variable can grow forever
    without leaving the feasible region.  It is also an ``ArithmeticError``.

    Parameters
    ----------
    *args : object
        The message, as for any exception.

    Examples
    --------
    Nothing stops ``x`` from growing, so ``-x`` has no minimum:

    >>> from animtools import optimize
    >>> try:
    ...     optimize.linprog([-1.0], A_ub=[[-1.0]], b_ub=[1.0])
    ... except optimize.UnboundedProblemError as error:
    ...     print(type(error).__name__, isinstance(error, ArithmeticError))
    UnboundedProblemError True
    """


class LinearProgramResult(NamedTuple):
    """Optimum of :func:`linprog`.

    Attributes
    ----------
    x : (n,) ndarray
        The optimal point, ``x >= 0``.
    value : float
        ``c^T x`` of the caller's ``c``, also when maximising.
    slack : (m_ub,) ndarray
        ``b_ub - A_ub x``, at least zero up to the tolerance; empty without
        inequality constraints.
    iterations : int
        The number of simplex pivots in both phases.

    Examples
    --------
    >>> from animtools import optimize
    >>> result = optimize.linprog([1.0, 1.0], A_ub=[[-1.0, -1.0]], b_ub=[-2.0])
    >>> result.value, result.slack.tolist(), result.iterations
    (2.0, [0.0], 1)
    """

    x: np.ndarray
    value: float
    slack: np.ndarray
    iterations: int


def _matrix(a, b, n, name):
    if a is None and b is None:
        return np.zeros((0, n)), np.zeros(0)
    if a is None or b is None:
        raise InvalidInputError(f"give both A_{name} and b_{name}, or neither")
    a = as_float_array(a, f"A_{name}")
    b = as_float_array(b, f"b_{name}")
    if a.ndim == 1 and a.size == n:
        a = a[None]
    b = np.atleast_1d(b)
    if a.ndim != 2 or a.shape[1] != n:
        raise InvalidInputError(f"A_{name} must be (m, {n}) to match c, got shape {a.shape}")
    if b.shape != (a.shape[0],):
        raise InvalidInputError(f"b_{name} must have {a.shape[0]} entries, got shape {b.shape}")
    return a, b


class _Tableau:
    """Rows ``[A | b]`` with one basic variable per row, and two cost rows below.

    Pivoting keeps every row expressed in terms of the non-basic variables;
    a cost row holds the reduced costs and (in its last entry) minus the
    current objective value.  The first cost row is the caller's objective
    (phase 2), the last the sum of the artificial variables (phase 1).
    Columns ``0 .. real_columns - 1`` are x and the slacks, the artificial
    variables follow.
    """

    def __init__(self, rows, basis, real_columns, tolerance):
        self.t = rows
        self.basis = basis
        self.real_columns = real_columns
        self.tol = tolerance
        self.pivots = 0

    @property
    def objective_row(self):
        return len(self.basis)

    @property
    def infeasibility_row(self):
        return len(self.basis) + 1

    def pivot(self, row, column):
        t = self.t
        t[row] /= t[row, column]
        others = np.arange(t.shape[0]) != row
        t[others] -= np.outer(t[others, column], t[row])
        t[others, column] = 0.0
        self.basis[row] = column
        self.pivots += 1

    def run(self, cost_row, columns, max_iterations):
        """Minimise the cost in row ``cost_row`` over the allowed ``columns``."""
        m = len(self.basis)
        for _ in range(max_iterations):
            reduced = self.t[cost_row, columns]
            entering = np.flatnonzero(reduced < -self.tol)
            if entering.size == 0:
                return
            column = columns[entering[0]]  # Bland: lowest index
            a = self.t[:m, column]
            rhs = self.t[:m, -1]
            positive = np.flatnonzero(a > self.tol)
            if positive.size == 0:
                raise UnboundedProblemError(
                    "the objective is unbounded: it improves without limit along a feasible direction")
            ratios = rhs[positive] / a[positive]
            best = ratios.min()
            ties = positive[ratios <= best + self.tol * max(1.0, abs(best))]
            # Bland: among tied rows, the one whose basic variable has the lowest index.
            row = ties[np.argmin(np.asarray(self.basis)[ties])]
            self.pivot(row, column)
        raise InvalidInputError(f"simplex did not finish within {max_iterations} pivots")


def _checked_problem(c, A_ub, b_ub, A_eq, b_eq, tolerance):
    """``c`` and the constraint matrices as float arrays, ``(0, n)`` ones where absent."""
    c = as_float_array(c, "c")
    if c.ndim != 1 or c.size == 0:
        raise InvalidInputError(f"c must be a non-empty vector, got shape {c.shape}")
    a_ub, b_ub = _matrix(A_ub, b_ub, c.size, "ub")
    a_eq, b_eq = _matrix(A_eq, b_eq, c.size, "eq")
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InvalidInputError(f"tolerance must be positive, got {describe(tolerance)}")
    return c, a_ub, b_ub, a_eq, b_eq


def _unconstrained_optimum(objective):
    """With ``x >= 0`` the only constraint, x = 0 is optimal unless a cost is negative."""
    if np.any(objective < 0):
        raise UnboundedProblemError("the objective is unbounded: there are no constraints")
    return LinearProgramResult(np.zeros(objective.size), 0.0, np.zeros(0), 0)


def _standard_form(a_ub, b_ub, a_eq, b_eq):
    """``[A_ub I; A_eq 0] (x, s) = b`` with every ``b >= 0``, and which rows were negated.

    Columns are x (n) and one slack per inequality (m_ub).  Rows with b < 0
    are negated so that the artificial variables of phase 1 start as a
    feasible basis.
    """
    m_ub, n = a_ub.shape
    m = m_ub + a_eq.shape[0]
    a = np.zeros((m, n + m_ub))
    a[:m_ub, :n] = a_ub
    a[:m_ub, n:] = np.eye(m_ub)
    a[m_ub:, :n] = a_eq
    b = np.concatenate((b_ub, b_eq))
    negated = b < 0
    a[negated] *= -1.0
    return a, np.abs(b), negated


def _starting_tableau(a, b, negated, objective, tolerance):
    """Tableau of the standard form on a basis of slacks and artificials, both cost rows reduced."""
    m, real_columns = a.shape
    n = objective.size
    # A slack with +1 in a row whose b >= 0 is already a basic variable; only
    # the other rows need artificials.
    basis = [None] * m
    for i in range(real_columns - n):
        if not negated[i]:
            basis[i] = n + i
    needs_artificial = [i for i in range(m) if basis[i] is None]
    width = real_columns + len(needs_artificial)
    t = np.zeros((m + 2, width + 1))
    t[:m, :real_columns] = a
    t[:m, -1] = b
    for k, i in enumerate(needs_artificial):
        t[i, real_columns + k] = 1.0
        basis[i] = real_columns + k
    tableau = _Tableau(t, basis, real_columns, tolerance)
    # The objective row is already in reduced form: the starting basic
    # variables (slacks and artificials) cost nothing in it.
    t[tableau.objective_row, :n] = objective
    # Phase-1 cost: sum of artificials, made reduced by subtracting their rows.
    t[tableau.infeasibility_row, real_columns:width] = 1.0
    for i in needs_artificial:
        t[tableau.infeasibility_row] -= t[i]
    return tableau


def _phase_one(tableau, max_iterations):
    """Minimise the sum of artificials over all columns to reach a corner of the feasible region."""
    constraint_rows = len(tableau.basis)
    tableau.run(tableau.infeasibility_row, np.arange(tableau.t.shape[1] - 1), max_iterations)
    infeasibility = -tableau.t[tableau.infeasibility_row, -1]
    if infeasibility > tableau.tol * max(1, constraint_rows):
        raise InfeasibleProblemError(
            f"the constraints have no common solution with x >= 0 (phase 1 left infeasibility "
            f"{infeasibility:.3g})")
    _drive_out_artificials(tableau)


def _drive_out_artificials(tableau):
    """Pivot artificials still basic (at zero) out; drop the redundant equality rows that have nothing else."""
    t = tableau.t
    keep = np.ones(len(tableau.basis), dtype=bool)
    for i in range(len(tableau.basis)):
        if tableau.basis[i] >= tableau.real_columns:
            candidates = np.flatnonzero(np.abs(t[i, :tableau.real_columns]) > tableau.tol)
            if candidates.size:
                tableau.pivot(i, candidates[0])
            else:
                keep[i] = False
    if not np.all(keep):
        rows = np.concatenate((np.flatnonzero(keep), [tableau.objective_row, tableau.infeasibility_row]))
        tableau.t = t[rows]
        tableau.basis = [variable for variable, kept in zip(tableau.basis, keep) if kept]


def _phase_two(tableau, max_iterations):
    """Minimise the objective from phase 1's corner, artificials no longer allowed to enter."""
    tableau.run(tableau.objective_row, np.arange(tableau.real_columns), max_iterations)


def _result(tableau, c, a_ub, b_ub):
    """The basic variables' values as x, with the caller's objective value and the slacks."""
    solution = np.zeros(tableau.real_columns)
    for i, variable in enumerate(tableau.basis):
        if variable < tableau.real_columns:
            solution[variable] = tableau.t[i, -1]
    x = np.maximum(solution[:c.size], 0.0)
    slack = b_ub - a_ub @ x
    return LinearProgramResult(x=x, value=float(c @ x), slack=slack, iterations=tableau.pivots)


def linprog(c: npt.ArrayLike, A_ub: npt.ArrayLike | None = None, b_ub: npt.ArrayLike | None = None,
            A_eq: npt.ArrayLike | None = None, b_eq: npt.ArrayLike | None = None, maximize: bool = False,
            tolerance: float = 1e-9, max_iterations: int = 10000) -> LinearProgramResult:
    """Optimise ``c^T x`` subject to ``A_ub x <= b_ub``, ``A_eq x = b_eq``, ``x >= 0`` (B.9).

    The two-phase simplex method with Bland's rule: phase 1 finds a corner
    of the feasible region, phase 2 walks along its edges to the optimum.

    Parameters
    ----------
    c : (n,) array_like
        The objective's coefficients.
    A_ub, b_ub : (m_ub, n) and (m_ub,) array_like, optional
        Inequality constraints ``A_ub x <= b_ub``; give both or neither.  A
        single constraint may be given as an (n,) row.
    A_eq, b_eq : (m_eq, n) and (m_eq,) array_like, optional
        Equality constraints ``A_eq x = b_eq``; give both or neither.
        Redundant equalities are dropped.
    maximize : bool, optional
        Maximise ``c^T x`` instead of minimising it.
    tolerance : float, optional
        The pivoting and feasibility threshold, relative to the problem's
        scale (its largest coefficient).
    max_iterations : int, optional
        The most pivots each phase may take.

    Returns
    -------
    LinearProgramResult
        The optimal x, ``c^T x``, the inequality slacks and the pivot count.

    Raises
    ------
    InfeasibleProblemError
        If no x >= 0 satisfies the constraints.
    UnboundedProblemError
        If the optimum is infinite.
    InvalidInputError
        If a shape does not match ``c``, only one of a pair ``A``, ``b`` is
        given, a value is not finite, ``tolerance`` is not positive, or a
        phase needs more than ``max_iterations`` pivots.

    Examples
    --------
    Maximise ``3 x + 2 y`` with ``x + y <= 4``, ``x + 3 y <= 6`` and ``x <= 3``:

    >>> from animtools import optimize
    >>> result = optimize.linprog([3.0, 2.0], A_ub=[[1, 1], [1, 3], [1, 0]], b_ub=[4, 6, 3],
    ...                           maximize=True)
    >>> result.x.tolist(), result.value
    ([3.0, 1.0], 11.0)
    """
    c, a_ub, b_ub, a_eq, b_eq = _checked_problem(c, A_ub, b_ub, A_eq, b_eq, tolerance)
    objective = -c if maximize else c
    if a_ub.shape[0] + a_eq.shape[0] == 0:
        return _unconstrained_optimum(objective)
    a, b, negated = _standard_form(a_ub, b_ub, a_eq, b_eq)
    scale = max(1.0, np.max(np.abs(a)), np.max(b, initial=0.0), np.max(np.abs(c)))
    tableau = _starting_tableau(a, b, negated, objective, tolerance * scale)
    _phase_one(tableau, max_iterations)
    _phase_two(tableau, max_iterations)
    return _result(tableau, c, a_ub, b_ub)
