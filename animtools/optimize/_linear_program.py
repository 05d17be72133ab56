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

from .._arrays import as_float_array, describe
from ..errors import AnimToolsError, InvalidInputError

__all__ = ["InfeasibleProblemError", "LinearProgramResult", "UnboundedProblemError", "linprog"]


class InfeasibleProblemError(AnimToolsError, ValueError):
    """No x satisfies all the constraints."""


class UnboundedProblemError(AnimToolsError, ArithmeticError):
    """The objective improves without limit over the feasible region."""


class LinearProgramResult(NamedTuple):
    """Optimum of :func:`linprog`.

    ``value`` is ``c^T x`` (of the caller's ``c``, also when maximising),
    ``slack`` is ``b_ub - A_ub x`` (>= 0) and ``iterations`` counts pivots in
    both phases.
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
    """Rows ``[A | b]`` with one basic variable per row, and cost rows below.

    Pivoting keeps every row expressed in terms of the non-basic variables;
    a cost row holds the reduced costs and (in its last entry) minus the
    current objective value.
    """

    def __init__(self, rows, basis, tolerance):
        self.t = rows
        self.basis = basis
        self.tol = tolerance
        self.pivots = 0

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


def linprog(c, A_ub=None, b_ub=None, A_eq=None, b_eq=None, maximize=False, tolerance=1e-9,
            max_iterations=10000):
    """Optimise ``c^T x`` subject to ``A_ub x <= b_ub``, ``A_eq x = b_eq``, ``x >= 0`` (B.9).

    Two-phase simplex with Bland's rule.  ``maximize=True`` maximises.
    Returns a :class:`LinearProgramResult`; raises
    :class:`InfeasibleProblemError` when no point satisfies the constraints
    and :class:`UnboundedProblemError` when the optimum is infinite.
    ``tolerance`` is the pivoting and feasibility threshold relative to the
    problem's scale (its largest coefficient).
    """
    c = as_float_array(c, "c")
    if c.ndim != 1 or c.size == 0:
        raise InvalidInputError(f"c must be a non-empty vector, got shape {c.shape}")
    n = c.size
    a_ub, b_ub = _matrix(A_ub, b_ub, n, "ub")
    a_eq, b_eq = _matrix(A_eq, b_eq, n, "eq")
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InvalidInputError(f"tolerance must be positive, got {describe(tolerance)}")
    m_ub, m_eq = a_ub.shape[0], a_eq.shape[0]
    m = m_ub + m_eq
    objective = -c if maximize else c
    if m == 0:
        if np.any(objective < 0):
            raise UnboundedProblemError("the objective is unbounded: there are no constraints")
        return LinearProgramResult(np.zeros(n), 0.0, np.zeros(0), 0)

    # Columns: x (n), slacks (m_ub), artificials (m).  Rows with b < 0 are
    # negated so every right-hand side is >= 0 and the artificials start
    # as a feasible basis.
    a = np.zeros((m, n + m_ub))
    a[:m_ub, :n] = a_ub
    a[:m_ub, n:] = np.eye(m_ub)
    a[m_ub:, :n] = a_eq
    b = np.concatenate((b_ub, b_eq))
    flip = b < 0
    a[flip] *= -1.0
    b = np.abs(b)
    scale = max(1.0, np.max(np.abs(a)), np.max(b, initial=0.0), np.max(np.abs(c)))
    tol = tolerance * scale

    # A slack with +1 in a row whose b >= 0 is already a basic variable; only
    # the other rows need artificials.
    basis = [None] * m
    for i in range(m_ub):
        if not flip[i]:
            basis[i] = n + i
    needs = [i for i in range(m) if basis[i] is None]
    n_art = len(needs)
    width = n + m_ub + n_art
    t = np.zeros((m + 2, width + 1))
    t[:m, :n + m_ub] = a
    t[:m, -1] = b
    for k, i in enumerate(needs):
        t[i, n + m_ub + k] = 1.0
        basis[i] = n + m_ub + k
    phase2, phase1 = m, m + 1
    t[phase2, :n] = objective
    # Phase-1 cost: sum of artificials, made reduced by subtracting their rows.
    t[phase1, n + m_ub:width] = 1.0
    for i in needs:
        t[phase1] -= t[i]
    tableau = _Tableau(t, basis, tol)
    # The phase-2 row is already in reduced form: the starting basic
    # variables (slacks and artificials) cost nothing in it.
    all_columns = np.arange(width)
    tableau.run(phase1, all_columns, max_iterations)
    if -t[phase1, -1] > tol * max(1, m):
        raise InfeasibleProblemError(
            f"the constraints have no common solution with x >= 0 (phase 1 left infeasibility "
            f"{-t[phase1, -1]:.3g})")
    # Drive artificials still in the basis (at zero) out of it; a row with no
    # other non-zero entry is a redundant equality and is dropped.
    keep = np.ones(m, dtype=bool)
    for i in range(m):
        if tableau.basis[i] >= n + m_ub:
            candidates = np.flatnonzero(np.abs(t[i, :n + m_ub]) > tol)
            if candidates.size:
                tableau.pivot(i, candidates[0])
            else:
                keep[i] = False
    if not np.all(keep):
        rows = np.concatenate((np.flatnonzero(keep), [phase2, phase1]))
        tableau.t = t = t[rows]
        tableau.basis = [bv for bv, k in zip(tableau.basis, keep) if k]
        phase2 = int(np.count_nonzero(keep))
    real_columns = np.arange(n + m_ub)
    tableau.run(phase2, real_columns, max_iterations)
    solution = np.zeros(n + m_ub)
    for i, bv in enumerate(tableau.basis):
        if bv < n + m_ub:
            solution[bv] = t[i, -1]
    x = np.maximum(solution[:n], 0.0)
    slack = b_ub - a_ub @ x
    return LinearProgramResult(x=x, value=float(c @ x), slack=slack, iterations=tableau.pivots)
