"""Optimisation: descent methods, Newton, Lagrange multipliers, linear
programming and stochastic search (Appendix B.6).

Numerical optimisation of Parent's Appendix B.9
-----------------------------------------------
``OptimizeResult``, ``ConstrainedResult``, ``gradient_descent``,
``conjugate_gradient``, ``newton``, ``lagrange_equality``

Linear programming by the simplex method (B.9, "Hard and soft constraints")
---------------------------------------------------------------------------
``InfeasibleProblemError``, ``LinearProgramResult``, ``UnboundedProblemError``,
``linprog``

Random-sampling optimisation of B.9 for objectives without useful derivatives
-----------------------------------------------------------------------------
``SearchResult``, ``differential_evolution``, ``random_restart_search``
"""

from ._minimize import (
    OptimizeResult,
    ConstrainedResult,
    gradient_descent,
    conjugate_gradient,
    newton,
    lagrange_equality,
)
from ._linear_program import (
    InfeasibleProblemError,
    LinearProgramResult,
    UnboundedProblemError,
    linprog,
)
from ._stochastic_search import (
    SearchResult,
    differential_evolution,
    random_restart_search,
)

__all__ = [
    "OptimizeResult",
    "ConstrainedResult",
    "gradient_descent",
    "conjugate_gradient",
    "newton",
    "lagrange_equality",
    "InfeasibleProblemError",
    "LinearProgramResult",
    "UnboundedProblemError",
    "linprog",
    "SearchResult",
    "differential_evolution",
    "random_restart_search",
]
