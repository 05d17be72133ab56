"""Random-sampling optimisation of B.9 for objectives without useful derivatives.

B.9 closes with the other family of numerical methods: sample the parameter
space at random, sample more densely where low values turn up, and keep some
randomness so that the global minimum is found in the limit (the idea behind
genetic algorithms).  Two such searches within a box ``lower <= x <= upper``:

* :func:`random_restart_search` -- a derivative-free local search (compass
  search: try +-step along each axis, halve the step when nothing improves)
  started from many random points; the best local result wins.
* :func:`differential_evolution` -- an evolutionary strategy (DE/rand/1/bin,
  Storn and Price): a population whose members are replaced by mutated
  crosses of others whenever the offspring is no worse.

Neither needs ``f`` to be smooth or even continuous.  Both draw from a numpy
``Generator`` (``seed`` may be an int or a Generator), so a seeded run is
reproducible.
"""

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe
from ..errors import InvalidInputError

__all__ = ["SearchResult", "differential_evolution", "random_restart_search"]


class SearchResult(NamedTuple):
    """Outcome of :func:`random_restart_search` or :func:`differential_evolution`.

    Attributes
    ----------
    x : (n,) ndarray
        The best point found.
    value : float
        ``f(x)``.
    evaluations : int
        How many times ``f`` was called.
    iterations : int
        Restarts or generations run.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import optimize
    >>> f = lambda x: float(np.sum((x - [1.0, -2.0]) ** 2) + abs(x[0] - 1.0))  # kinked at the minimum
    >>> result = optimize.random_restart_search(f, [-5, -5], [5, 5], restarts=3, seed=0)
    >>> result.iterations, round(result.value, 6)
    (3, 0.0)
    """

    x: np.ndarray
    value: float
    evaluations: int
    iterations: int


def _bounds(lower, upper):
    lower = as_float_array(lower, "lower")
    upper = as_float_array(upper, "upper")
    lower, upper = np.broadcast_arrays(np.atleast_1d(lower), np.atleast_1d(upper))
    if lower.ndim != 1:
        raise InvalidInputError(f"lower and upper must be vectors, got shape {lower.shape}")
    if np.any(upper <= lower):
        raise InvalidInputError("every upper bound must exceed its lower bound")
    return lower.astype(np.float64), upper.astype(np.float64)


def _generator(seed):
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(seed)


def _evaluator(f):
    count = [0]

    def evaluate(x):
        count[0] += 1
        try:
            value = float(f(x))
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"f must return a number: {exc}") from None
        # NaN compares false with everything, so it would never be replaced;
        # treat it as the worst possible value instead.
        return value if value == value else np.inf

    return evaluate, count


def _positive_int(value, name, minimum=1):
    if int(value) != value or value < minimum:
        raise InvalidInputError(f"{name} must be an integer >= {minimum}, got {describe(value)}")
    return int(value)


def _compass(evaluate, x, fx, lower, upper, step, min_step, max_evaluations):
    """Compass (coordinate pattern) search from ``x`` until the step shrinks below ``min_step``."""
    n = x.size
    used = 0
    while np.any(step >= min_step) and used < max_evaluations:
        improved = False
        for i in range(n):
            if step[i] < min_step[i]:
                continue
            for direction in (1.0, -1.0):
                trial = x.copy()
                trial[i] = np.clip(x[i] + direction * step[i], lower[i], upper[i])
                if trial[i] == x[i]:
                    continue
                value = evaluate(trial)
                used += 1
                if value < fx:
                    x, fx, improved = trial, value, True
                    break
        if not improved:
            step = step * 0.5
    return x, fx


def random_restart_search(f: Callable[[np.ndarray], float], lower: npt.ArrayLike, upper: npt.ArrayLike,
                          restarts: int = 20, initial_step: float = 0.25, tolerance: float = 1e-9,
                          max_local_evaluations: int = 20000, seed: int | np.random.Generator | None = None,
                          x0: npt.ArrayLike | None = None) -> SearchResult:
    """Minimise ``f`` over a box by compass search from random starts (B.9).

    Each run starts at a uniform random point of the box (the first at
    ``x0`` if given) and tries ``+-step`` along each axis; the step is
    halved whenever no axis move improves.  Moves are clipped to the box.

    Parameters
    ----------
    f : callable
        The objective, ``f(x) -> float`` for an (n,) array ``x``; NaN counts
        as the worst value.
    lower, upper : (n,) array_like
        The box; each upper bound must exceed its lower bound (scalars are
        broadcast).
    restarts : int, optional
        The number of runs, at least 1.
    initial_step : float, optional
        The first step, as a fraction of the box width per axis, in (0, 1].
    tolerance : float, optional
        A run ends when its step falls below this fraction of the width;
        ``0 < tolerance < initial_step``.
    max_local_evaluations : int, optional
        A run also ends after about this many evaluations.
    seed : int or numpy.random.Generator, optional
        Seeds the random draws (None: fresh entropy).
    x0 : (n,) array_like, optional
        The start of the first run (clipped to the box).

    Returns
    -------
    SearchResult
        The best point over all runs; ``iterations`` is ``restarts``.

    Raises
    ------
    InvalidInputError
        If the box, an option or ``x0`` is invalid, or ``f`` does not
        return a number.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import optimize
    >>> f = lambda x: float(np.sum((x - [1.0, -2.0]) ** 2) + abs(x[0] - 1.0))  # kinked at the minimum
    >>> result = optimize.random_restart_search(f, [-5, -5], [5, 5], restarts=5, seed=0)
    >>> np.round(result.x, 6).tolist()
    [1.0, -2.0]
    """
    lower, upper = _bounds(lower, upper)
    restarts = _positive_int(restarts, "restarts")
    max_local_evaluations = _positive_int(max_local_evaluations, "max_local_evaluations")
    if not (0 < initial_step <= 1) or not (0 < tolerance < initial_step):
        raise InvalidInputError("need 0 < tolerance < initial_step <= 1 (fractions of the box width)")
    rng = _generator(seed)
    evaluate, count = _evaluator(f)
    width = upper - lower
    best_x, best_value = None, np.inf
    for run in range(restarts):
        if run == 0 and x0 is not None:
            start = np.clip(as_float_array(x0, "x0"), lower, upper)
            if start.shape != lower.shape:
                raise InvalidInputError(f"x0 must have shape {lower.shape}, got {start.shape}")
        else:
            start = lower + rng.uniform(size=lower.size) * width
        x, fx = _compass(evaluate, start, evaluate(start), lower, upper, initial_step * width,
                         tolerance * width, max_local_evaluations)
        if best_x is None or fx < best_value:
            best_x, best_value = x, fx
    return SearchResult(x=best_x, value=float(best_value), evaluations=count[0], iterations=restarts)


def differential_evolution(f: Callable[[np.ndarray], float], lower: npt.ArrayLike, upper: npt.ArrayLike,
                           population: int | None = None, generations: int = 300, mutation: float = 0.7,
                           crossover: float = 0.9, tolerance: float = 0.0,
                           seed: int | np.random.Generator | None = None) -> SearchResult:
    """Minimise ``f`` over a box by differential evolution (DE/rand/1/bin).

    A population, uniform in the box at first, evolves: for each member a
    mutant ``a + mutation (b - c)`` of three other random members is
    crossed with it, each coordinate taken from the mutant with probability
    ``crossover`` (one at least), reflected back into the box, and replaces
    the member if it is no worse (a whole generation is bred before any
    replacement).  This is B.9's scheme of random sampling drawn towards
    low values while keeping randomness.

    Parameters
    ----------
    f : callable
        The objective, ``f(x) -> float`` for an (n,) array ``x``; NaN counts
        as the worst value.
    lower, upper : (n,) array_like
        The box; each upper bound must exceed its lower bound (scalars are
        broadcast).
    population : int, optional
        The number of members, at least 4 (default ``max(15, 10 n)``).
    generations : int, optional
        The most generations, at least 1.
    mutation : float, optional
        The differential weight, in (0, 2].
    crossover : float, optional
        The crossover probability, in [0, 1].
    tolerance : float, optional
        Stop early when the spread of the population's values is at most this.
    seed : int or numpy.random.Generator, optional
        Seeds the random draws (None: fresh entropy).

    Returns
    -------
    SearchResult
        The best member; ``iterations`` is the generations run.

    Raises
    ------
    InvalidInputError
        If the box or an option is invalid, or ``f`` does not return a
        number.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import optimize
    >>> f = lambda x: float(np.sum((x - [1.0, -2.0]) ** 2) + abs(x[0] - 1.0))  # kinked at the minimum
    >>> result = optimize.differential_evolution(f, [-5, -5], [5, 5], population=20, tolerance=1e-12, seed=0)
    >>> np.round(result.x, 3).tolist(), result.iterations < 300
    ([1.0, -2.0], True)
    """
    lower, upper = _bounds(lower, upper)
    n = lower.size
    population = max(15, 10 * n) if population is None else _positive_int(population, "population", 4)
    generations = _positive_int(generations, "generations")
    if not (0 < mutation <= 2) or not (0 <= crossover <= 1):
        raise InvalidInputError("need 0 < mutation <= 2 and 0 <= crossover <= 1")
    rng = _generator(seed)
    evaluate, count = _evaluator(f)
    width = upper - lower
    members = lower + rng.uniform(size=(population, n)) * width
    values = np.array([evaluate(x) for x in members])
    generation = 0
    rows = np.arange(population)
    for generation in range(1, generations + 1):
        # Three distinct partners per member, none the member itself: draw
        # from the population minus one and step over the member's index.
        partners = np.argsort(rng.uniform(size=(population, population - 1)), axis=1)[:, :3]
        partners += partners >= rows[:, None]
        a, b, c = (members[partners[:, j]] for j in range(3))
        mutants = a + mutation * (b - c)
        take = rng.uniform(size=(population, n)) < crossover
        take[rows, rng.integers(n, size=population)] = True
        trials = np.where(take, mutants, members)
        # Reflect, then clip what a long jump still leaves outside.
        trials = np.where(trials < lower, 2 * lower - trials, trials)
        trials = np.where(trials > upper, 2 * upper - trials, trials)
        trials = np.clip(trials, lower, upper)
        # The whole generation is bred from the old population, then
        # selected: each member keeps its place unless its trial is no worse.
        trial_values = np.array([evaluate(x) for x in trials])
        better = trial_values <= values
        members[better] = trials[better]
        values[better] = trial_values[better]
        if np.all(np.isfinite(values)) and values.max() - values.min() <= tolerance:
            break
    best = int(np.argmin(values))
    return SearchResult(x=members[best].copy(), value=float(values[best]), evaluations=count[0],
                        iterations=generation)
