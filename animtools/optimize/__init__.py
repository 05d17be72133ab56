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

# Each private module lists its public names in its __all__; the package re-exports them.
from . import _minimize, _linear_program, _stochastic_search
from ._minimize import *  # noqa: F403
from ._linear_program import *  # noqa: F403
from ._stochastic_search import *  # noqa: F403

__all__ = [*_minimize.__all__, *_linear_program.__all__, *_stochastic_search.__all__]
