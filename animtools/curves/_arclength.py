"""Arc length by Gauss-Legendre quadrature (Parent, Appendix B.8.1) and
retiming a curve by distance travelled.

Fig. B.56 finds the Gauss-Legendre abscissas as the roots of the Legendre
polynomial P_n by Newton's method; :func:`gauss_legendre` does the same in
float64 (the listing's ``float`` cannot hold its own epsilon of 1e-11, see
the errata), all roots of one order at once.  :func:`integrate` is
Eq. B.149 over any number of intervals, and :func:`segment_length` is
Fig. B.55: the arc length as the integral of the speed.  Fig. B.55 takes the
square root of a polynomial, the squared speed of a cubic; here the caller
passes the velocity itself, so any curve with a derivative will do.

:class:`ArcLengthTable` tabulates cumulative arc length along a curve and
inverts it (parameter for a given distance); :func:`retime` uses it to move
along the curve at constant speed or with an ease-in/ease-out distance-time
function (:func:`parabolic_ease`, :func:`sine_ease`, Parent Ch. 3).

Callables passed in are *vectorised*: a velocity maps an array of parameters
of shape ``(...)`` to velocity vectors ``(..., d)`` in one call, and every
routine here evaluates it once per step for all the points it needs.
"""

import functools
import operator
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe, first_index, in_unit_interval, vector_norm
from ._easing import parabolic_ease, sine_ease
from ..errors import AnimToolsError, DegenerateGeometryError, InvalidInputError

__all__ = [
    "ArcLengthTable",
    "gauss_legendre",
    "integrate",
    "retime",
    "segment_length",
]

_EPS = np.finfo(np.float64).eps

#: Newton on P_n stops once every root moved by less than this.  Roots lie in
#: (-1, 1), where float64 spacing is at most 1.1e-16, so this is a few ulps:
#: the quadratic convergence gets there in about four steps for any n.
_ROOT_TOLERANCE = 1e-15
_ROOT_ITERATIONS = 100

#: parameter_at stops when the arc length at its parameter is within this
#: fraction of the total length of the target.  The table and the quadrature
#: themselves round at a few eps relative to the total, so this is as tight
#: as the residual can reliably be made, five orders below the 1e-9 promised.
_INVERSE_RTOL = 1e-14
#: Enough for the bisection safeguard to shrink any bracket to a few ulps:
#: the step at least halves every second iteration (see ``parameter_at``).
_INVERSE_ITERATIONS = 200

_RETIME_MODES = ("constant", "parabolic", "sine")


# ---------------------------------------------------------------------------
# argument handling


def _positive_int(value, name):
    if isinstance(value, (bool, np.bool_)):
        raise InvalidInputError(f"{name} must be an integer, got {describe(value)}")
    try:
        value = operator.index(value)
    except TypeError:
        raise InvalidInputError(f"{name} must be an integer, got {describe(value)}") from None
    if value < 1:
        raise InvalidInputError(f"{name} must be at least 1, got {value}")
    return value


def _ease_fraction(value, name):
    array = as_float_array(value, name)
    if array.ndim != 0 or not 0.0 <= array <= 1.0:
        raise InvalidInputError(f"{name} must be a single number in [0, 1], got {describe(value)}")
    return float(array)


def _speed(velocity, u):
    """|velocity(u)|, checking that the callable returned vectors of the right shape."""
    v = as_float_array(velocity(u), "velocity(u)")
    if v.ndim != u.ndim + 1 or v.shape[:-1] != u.shape or v.shape[-1] == 0:
        raise InvalidInputError(
            "velocity must map parameters of shape (...) to vectors of shape (..., d);"
            f" for parameters of shape {u.shape} it returned shape {v.shape}"
        )
    return vector_norm(v)


# ---------------------------------------------------------------------------
# Gauss-Legendre quadrature (Eq. B.149, Figs. B.55 and B.56)


def _legendre_pair(n, z):
    """P_n(z) and P_{n-1}(z) by the three-term recurrence of Fig. B.56.

    (j + 1) P_{j+1} = (2j + 1) z P_j - j P_{j-1}; the recurrence is stable
    upwards on [-1, 1], so no scaling is needed.
    """
    p1 = np.ones_like(z)
    p2 = np.zeros_like(z)
    for j in range(n):
        p1, p2 = ((2 * j + 1) * z * p1 - j * p2) / (j + 1), p1
    return p1, p2


@functools.lru_cache(maxsize=64)
def _unit_rule(n):
    """Abscissas (ascending) and weights of the n-point rule on [-1, 1], read-only.

    Fig. B.56 root by root, but Newton runs on all m = (n + 1) // 2 roots of
    the upper half together; the lower half follows by the symmetry of P_n.
    """
    m = (n + 1) // 2
    # The listing's starting guesses: each within the basin of its own root.
    z = np.cos(np.pi * (np.arange(1, m + 1) - 0.25) / (n + 0.5))
    for _ in range(_ROOT_ITERATIONS):
        p_n, p_prev = _legendre_pair(n, z)
        # P_n'(z) = n (z P_n - P_{n-1}) / (z^2 - 1): the listing's pp.
        dz = p_n / (n * (z * p_n - p_prev) / (z * z - 1.0))
        z = z - dz
        if np.max(np.abs(dz)) < _ROOT_TOLERANCE:
            break
    else:  # pragma: no cover - Newton converges in about four steps for every n tried
        raise AnimToolsError(f"Newton iteration for the {n}-point Gauss-Legendre rule did not converge")
    if n % 2:
        # P_n is odd for odd n, so 0 is a root exactly; Newton leaves ~1e-17.
        z[-1] = 0.0
    # The weights from P_n' at the final roots, not at the previous iterate
    # as in the listing.
    p_n, p_prev = _legendre_pair(n, z)
    derivative = n * (z * p_n - p_prev) / (z * z - 1.0)
    w = 2.0 / ((1.0 - z * z) * derivative * derivative)
    # z descends, so -z ascends over the lower half.
    abscissas = np.concatenate([-z, z[::-1][n % 2:]])
    weights = np.concatenate([w, w[::-1][n % 2:]])
    abscissas.flags.writeable = False
    weights.flags.writeable = False
    return abscissas, weights


def gauss_legendre(n: int, a: npt.ArrayLike = -1.0, b: npt.ArrayLike = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Abscissas and weights of the n-point Gauss-Legendre rule on [a, b] (Fig. B.56).

    The rule integrates polynomials of degree up to 2n - 1 exactly
    (Eq. B.149 with W(x) = 1).  The rule on [-1, 1] is computed once per n
    and cached; its cost grows as n^2, which is nothing for the orders
    quadrature uses (n up to a few hundred).

    Parameters
    ----------
    n : int
        Number of points, at least 1.
    a, b : float or array_like, optional
        Interval ends, broadcasting against each other; [-1, 1] by default.
        With b < a the weights are negative, so sums over them give the
        oriented integral.

    Returns
    -------
    abscissas : (..., n) ndarray
        Fresh array of shape ``broadcast(a, b).shape + (n,)``, ascending
        when a < b.
    weights : (..., n) ndarray
        The matching weights, same shape.

    Raises
    ------
    InvalidInputError
        If ``n`` is not a positive integer, or ``a`` and ``b`` are not
        finite or do not broadcast.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> x, w = curves.gauss_legendre(2, 0.0, 1.0)
    >>> np.round(x, 6).tolist(), np.round(w, 6).tolist()
    ([0.211325, 0.788675], [0.5, 0.5])
    """
    n = _positive_int(n, "n")
    a = as_float_array(a, "a")
    b = as_float_array(b, "b")
    try:
        a, b = np.broadcast_arrays(a, b)
    except ValueError:
        raise InvalidInputError(f"a {a.shape} and b {b.shape} do not broadcast") from None
    t, w = _unit_rule(n)
    # Halving first keeps (a + b) and (b - a) finite for |a|, |b| near the
    # float64 maximum.
    centre = (0.5 * a + 0.5 * b)[..., None]
    half_width = (0.5 * b - 0.5 * a)[..., None]
    return centre + half_width * t, half_width * w


def integrate(f: Callable[[np.ndarray], npt.ArrayLike], a: npt.ArrayLike, b: npt.ArrayLike,
              n: int = 10) -> np.ndarray | float:
    """Gauss-Legendre quadrature of ``f`` over [a, b] (Eq. B.149).

    Exact for polynomials of degree up to 2n - 1.

    Parameters
    ----------
    f : callable
        Vectorised integrand: it receives an array of abscissas of shape
        ``broadcast(a, b).shape + (n,)`` and returns values of that shape,
        or of that shape followed by trailing dimensions for a vector- or
        matrix-valued integrand.
    a, b : float or array_like
        Interval ends, broadcasting against each other: one integral per
        interval.
    n : int, optional
        Number of quadrature points per interval.

    Returns
    -------
    float or ndarray
        The integrals, shape ``broadcast(a, b).shape + trailing`` (a numpy
        float for a single scalar integral).

    Raises
    ------
    InvalidInputError
        If ``f`` is not callable or returns values of the wrong shape, or
        ``n``, ``a`` or ``b`` are invalid (see :func:`gauss_legendre`).

    Examples
    --------
    Two points integrate a cubic exactly, over one interval or several.

    >>> from animtools import curves
    >>> round(float(curves.integrate(lambda x: x ** 3, 0.0, 2.0, n=2)), 6)
    4.0
    >>> [round(float(v), 6) for v in curves.integrate(lambda x: x ** 2, [0.0, 3.0], 6.0, n=2)]
    [72.0, 63.0]
    """
    if not callable(f):
        raise InvalidInputError(f"f must be callable, got {type(f).__name__}")
    x, w = gauss_legendre(n, a, b)
    values = as_float_array(f(x), "f(x)")
    if values.shape[:x.ndim] != x.shape:
        raise InvalidInputError(
            f"f must return values of shape {x.shape} (+ trailing) for abscissas of shape"
            f" {x.shape}, got shape {values.shape}"
        )
    w = w.reshape(w.shape + (1,) * (values.ndim - x.ndim))
    return np.sum(w * values, axis=x.ndim - 1)[()]


def segment_length(velocity: Callable[[np.ndarray], npt.ArrayLike], u0: npt.ArrayLike, u1: npt.ArrayLike,
                   n: int = 10) -> np.ndarray | float:
    """Arc length from u0 to u1, the integral of |velocity(u)| (Fig. B.55).

    The n-point rule is only as good as the speed is smooth: keep points
    where the curve's derivative jumps (segment joins) at interval ends, as
    :class:`ArcLengthTable` does.

    Parameters
    ----------
    velocity : callable
        The curve's derivative, vectorised: parameters of shape ``(...)`` to
        vectors of shape ``(..., d)``.
    u0, u1 : float or array_like
        Interval ends, broadcasting against each other.
    n : int, optional
        Number of Gauss-Legendre points per interval.

    Returns
    -------
    float or ndarray
        One length per interval, shape ``broadcast(u0, u1).shape``; negative
        where u1 < u0.

    Raises
    ------
    InvalidInputError
        If ``velocity`` is not callable or returns the wrong shape, or the
        interval ends or ``n`` are invalid.

    Examples
    --------
    Half and all of the unit circle:

    >>> import numpy as np
    >>> from animtools import curves
    >>> def circle_velocity(u):
    ...     return np.stack([-np.sin(u), np.cos(u)], axis=-1)
    >>> lengths = curves.segment_length(circle_velocity, 0.0, [np.pi, 2 * np.pi])
    >>> np.round(lengths / np.pi, 6).tolist()
    [1.0, 2.0]
    """
    if not callable(velocity):
        raise InvalidInputError(f"velocity must be callable, got {type(velocity).__name__}")
    return integrate(lambda u: _speed(velocity, u), u0, u1, n)


# ---------------------------------------------------------------------------
# arc-length table and its inverse


class ArcLengthTable:
    """Cumulative arc length along a curve, and its inverse.

    Each knot interval is cut into ``subdivisions`` equal pieces whose
    lengths are found with the ``n``-point Gauss-Legendre rule (Fig. B.55),
    so no quadrature straddles a knot.  :meth:`length_at` and
    :meth:`parameter_at` start from the table and integrate only within one
    piece, so their accuracy is that of the quadrature, not of interpolation
    between table entries.

    Parameters
    ----------
    velocity : callable
        The curve's derivative, vectorised: parameters of shape ``(...)`` to
        vectors of shape ``(..., d)``.
    knots : (k,) array_like
        Parameter breakpoints, strictly increasing, ``k >= 2``: the speed
        must be smooth between consecutive knots and may jump or kink only
        at them (segment joins of a piecewise curve).
    subdivisions : int, optional
        Pieces per knot interval.
    n : int, optional
        Gauss-Legendre points per piece.

    Attributes
    ----------
    velocity : callable
        The ``velocity`` given.
    subdivisions, n : int
        As given.
    knots : (k,) ndarray
        The knots, read-only.
    samples : (subdivisions (k - 1) + 1,) ndarray
        The piece ends, the knots among them, read-only.
    cumulative : ndarray
        Arc length from ``knots[0]`` to each sample (same shape), read-only.
    total_length : float
        Arc length from the first knot to the last.

    Raises
    ------
    InvalidInputError
        If ``velocity`` is not callable or returns the wrong shape, the
        knots are not a 1-D strictly increasing array of at least two
        finite values, or ``subdivisions`` or ``n`` is not a positive
        integer.

    Examples
    --------
    The unit circle, as two half circles:

    >>> import numpy as np
    >>> from animtools import curves
    >>> def circle_velocity(u):
    ...     return np.stack([-np.sin(u), np.cos(u)], axis=-1)
    >>> table = curves.ArcLengthTable(circle_velocity, [0.0, np.pi, 2 * np.pi])
    >>> round(table.total_length / np.pi, 6)
    2.0
    >>> round(float(table.parameter_at(np.pi / 2)) / np.pi, 6)
    0.5
    """

    def __init__(self, velocity: Callable[[np.ndarray], npt.ArrayLike], knots: npt.ArrayLike,
                 subdivisions: int = 16, n: int = 10) -> None:
        if not callable(velocity):
            raise InvalidInputError(f"velocity must be callable, got {type(velocity).__name__}")
        knots = as_float_array(knots, "knots")
        if knots.ndim != 1 or knots.size < 2:
            raise InvalidInputError(f"knots must be a 1-D array of at least 2 values, got shape {knots.shape}")
        steps = np.diff(knots)
        if np.any(steps <= 0):
            raise InvalidInputError(
                "knots must be strictly increasing; knots[i + 1] <= knots[i] at"
                f" i = {int(np.argmax(steps <= 0))}"
            )
        self.velocity = velocity
        self.subdivisions = _positive_int(subdivisions, "subdivisions")
        self.n = _positive_int(n, "n")
        fractions = np.arange(self.subdivisions) / self.subdivisions
        # Knots are copied exactly (fraction 0), never recomputed from their
        # neighbours, so every sample interval lies inside one knot interval.
        samples = np.append((knots[:-1, None] + steps[:, None] * fractions).ravel(), knots[-1])
        pieces = segment_length(velocity, samples[:-1], samples[1:], self.n)
        cumulative = np.concatenate([[0.0], np.cumsum(pieces)])
        for array in (knots, samples, cumulative):
            array.flags.writeable = False
        self.knots = knots
        self.samples = samples
        self.cumulative = cumulative

    def __repr__(self):
        return (
            f"ArcLengthTable(knots={self.knots.size}, samples={self.samples.size},"
            f" n={self.n}, total_length={self.total_length})"
        )

    @property
    def total_length(self) -> float:
        """Arc length from the first knot to the last."""
        return float(self.cumulative[-1])

    def _parameters(self, u):
        u = as_float_array(u, "u")
        outside = (u < self.knots[0]) | (u > self.knots[-1])
        if np.any(outside):
            raise InvalidInputError(
                f"u must lie in [{describe(self.knots[0])}, {describe(self.knots[-1])}], the knot range;"
                f" {np.count_nonzero(outside)} value(s) do not (first at index {first_index(outside)})"
            )
        return u

    def _arc_lengths(self, s):
        s = as_float_array(s, "s")
        total = self.total_length
        if total == 0.0:
            raise DegenerateGeometryError(
                "the curve has zero length, so arc length determines no parameter"
            )
        outside = (s < 0.0) | (s > total)
        if np.any(outside):
            raise InvalidInputError(
                f"s must lie in [0, total_length={describe(total)}]; {np.count_nonzero(outside)} value(s)"
                f" do not (first at index {first_index(outside)})"
            )
        return s

    def _length_from_sample(self, j, u):
        """Arc length at u (which lies in piece j) and the speed there.

        One velocity call: the n abscissas of the integral from sample j to u,
        plus u itself for the speed Newton needs.
        """
        x, w = gauss_legendre(self.n, self.samples[j], u)
        speeds = _speed(self.velocity, np.concatenate([x, u[..., None]], axis=-1))
        return self.cumulative[j] + np.sum(w * speeds[..., :-1], axis=-1), speeds[..., -1]

    def length_at(self, u: npt.ArrayLike) -> np.ndarray | float:
        """Arc length from ``knots[0]`` to parameter ``u``.

        The table's length at the sample below u plus a Gauss-Legendre
        integral from that sample to u, which stays inside one piece.

        Parameters
        ----------
        u : float or array_like
            Parameters in the knot range, any shape.

        Returns
        -------
        float or ndarray
            Arc lengths, the shape of ``u``.

        Raises
        ------
        InvalidInputError
            If a parameter lies outside the knot range or is not finite.

        Examples
        --------
        >>> import numpy as np
        >>> from animtools import curves
        >>> table = curves.ArcLengthTable(lambda u: np.stack([2 * u, 0 * u], axis=-1), [0.0, 1.0])
        >>> np.round(table.length_at([0.5, 1.0]), 6).tolist()
        [0.25, 1.0]
        """
        u = self._parameters(u)
        flat = u.ravel()
        j = np.clip(np.searchsorted(self.samples, flat, side="right") - 1, 0, self.samples.size - 2)
        lengths, _ = self._length_from_sample(j, flat)
        return lengths.reshape(u.shape)[()]

    def parameter_at(self, s: npt.ArrayLike) -> np.ndarray | float:
        """Parameter at which the arc length from ``knots[0]`` equals ``s``.

        The cumulative table brackets each s within one piece; inside it the
        safeguarded Newton iteration of Press et al.'s ``rtsafe`` solves
        length_at(u) = s, with ds/du = speed, for all s at once.  A Newton
        step is taken only if it stays inside the bracket and is less than
        half the step before last; otherwise the bracket is bisected.  So
        zero speed, even over a whole stretch, only slows it to bisection,
        and the iteration always ends.  It stops when length_at(u) is within
        1e-14 of the total length of s, or the bracket is a few ulps wide.

        Where the curve stands still, several parameters share one arc
        length; the table lookup picks the first piece that reaches s.

        Parameters
        ----------
        s : float or array_like
            Arc lengths in ``[0, total_length]``, any shape.

        Returns
        -------
        float or ndarray
            Parameters, the shape of ``s``.

        Raises
        ------
        DegenerateGeometryError
            If the curve has zero length.
        InvalidInputError
            If a length lies outside ``[0, total_length]`` or is not finite.

        Examples
        --------
        On ``(u^2, 0)`` the distance travelled is ``u^2``:

        >>> import numpy as np
        >>> from animtools import curves
        >>> table = curves.ArcLengthTable(lambda u: np.stack([2 * u, 0 * u], axis=-1), [0.0, 1.0])
        >>> np.round(table.parameter_at([0.0, 0.25, 0.81]), 6).tolist()
        [0.0, 0.5, 0.9]
        """
        s = self._arc_lengths(s)
        target = s.ravel()
        j, lo, hi, u = self._bracket(target)
        self._solve_safeguarded_newton(target, j, lo, hi, u)
        return u.reshape(s.shape)[()]

    def _bracket(self, target):
        """Piece j holding each target length, its parameter ends, and a first guess inside."""
        # side="left": cumulative[j] < s <= cumulative[j + 1], so the piece has
        # positive length (s = 0 is clipped into the first piece).
        j = np.clip(np.searchsorted(self.cumulative, target, side="left") - 1, 0, self.samples.size - 2)
        lo = self.samples[j].copy()
        hi = self.samples[j + 1].copy()
        below, above = self.cumulative[j], self.cumulative[j + 1]
        piece = above - below
        # Start from linear interpolation in the table.
        fraction = np.divide(target - below, piece, out=np.zeros_like(target), where=piece > 0)
        u = lo + np.clip(fraction, 0.0, 1.0) * (hi - lo)
        return j, lo, hi, u

    def _solve_safeguarded_newton(self, target, j, lo, hi, u):
        """Refine ``u`` in place until length_at(u) = target, keeping each root in [lo, hi]."""
        step = hi - lo
        step_before = step.copy()
        s_tolerance = _INVERSE_RTOL * self.total_length
        u_tolerance = 4.0 * _EPS * max(abs(self.knots[0]), abs(self.knots[-1]))
        active = np.arange(target.size)
        for _ in range(_INVERSE_ITERATIONS):
            if active.size == 0:
                break
            ua, lo_a, hi_a = u[active], lo[active], hi[active]
            length, speed = self._length_from_sample(j[active], ua)
            g = length - target[active]
            converged = np.abs(g) <= s_tolerance
            # Arc length never decreases, so the sign of g says which side of
            # the root ua is on.
            lo_a = np.where(g < 0, ua, lo_a)
            hi_a = np.where(g > 0, ua, hi_a)
            moving = speed > 0
            newton = ua - g / np.where(moving, speed, 1.0)
            use_newton = (
                moving
                & (newton > lo_a) & (newton < hi_a)
                & (np.abs(2.0 * g) <= np.abs(step_before[active] * speed))
            )
            new_u = np.where(use_newton, newton, lo_a + 0.5 * (hi_a - lo_a))
            step_before[active] = step[active]
            step[active] = np.abs(new_u - ua)
            u[active] = np.where(converged, ua, new_u)
            lo[active], hi[active] = lo_a, hi_a
            converged |= hi_a - lo_a <= u_tolerance
            active = active[~converged]

    def parameter_at_fraction(self, fraction: npt.ArrayLike) -> np.ndarray | float:
        """Parameter at which ``fraction`` of the total length is covered.

        Parameters
        ----------
        fraction : float or array_like
            Fractions in [0, 1], any shape.

        Returns
        -------
        float or ndarray
            Parameters, the shape of ``fraction``.

        Raises
        ------
        DegenerateGeometryError
            If the curve has zero length.
        InvalidInputError
            If a fraction lies outside [0, 1] or is not finite.

        Examples
        --------
        >>> import numpy as np
        >>> from animtools import curves
        >>> table = curves.ArcLengthTable(lambda u: np.stack([2 * u, 0 * u], axis=-1), [0.0, 1.0])
        >>> round(float(table.parameter_at_fraction(0.25)), 6)
        0.5
        """
        fraction = in_unit_interval(fraction, "fraction")
        # fraction <= 1 implies fraction * total <= total in IEEE arithmetic.
        return self.parameter_at(fraction * self.total_length)


# ---------------------------------------------------------------------------
# distance-time functions and retiming (Parent Ch. 3)


def retime(table: ArcLengthTable, times: npt.ArrayLike, mode: str = "constant", ease_in: float = 0.0,
           ease_out: float = 0.0) -> np.ndarray | float:
    """Curve parameters at normalised ``times`` for a chosen speed profile (Parent Ch. 3).

    The distance fraction travelled by time t is turned into a parameter
    with ``table``'s :meth:`~ArcLengthTable.parameter_at_fraction`.

    Parameters
    ----------
    table : ArcLengthTable
        Arc-length table of the curve.
    times : float or array_like
        Time fractions in [0, 1], any shape.
    mode : {'constant', 'parabolic', 'sine'}, optional
        Distance-time function: t itself (constant speed),
        :func:`parabolic_ease` (constant acceleration over ``ease_in``,
        constant speed, constant deceleration over ``ease_out``) or
        :func:`sine_ease`.
    ease_in, ease_out : float, optional
        Fractions of the duration spent accelerating and decelerating, in
        [0, 1] and adding up to at most 1; only for ``mode='parabolic'``.

    Returns
    -------
    float or ndarray
        Curve parameters, the shape of ``times``.

    Raises
    ------
    InvalidInputError
        If ``table`` is not an ArcLengthTable, ``mode`` is unknown, a time
        or ease lies outside [0, 1], or an ease is given with another mode.
    DegenerateGeometryError
        If the curve has zero length.

    Examples
    --------
    On ``(u^2, 0)`` the distance travelled is ``u^2``, so constant speed
    reaches a quarter of the way at ``u = 0.5``:

    >>> import numpy as np
    >>> from animtools import curves
    >>> table = curves.ArcLengthTable(lambda u: np.stack([2 * u, 0 * u], axis=-1), [0.0, 1.0])
    >>> np.round(curves.retime(table, [0.0, 0.25, 1.0]), 6).tolist()
    [0.0, 0.5, 1.0]
    >>> round(float(curves.retime(table, 0.5, mode="parabolic", ease_in=0.2, ease_out=0.2)), 6)
    0.707107
    """
    if not isinstance(table, ArcLengthTable):
        raise InvalidInputError(f"table must be an ArcLengthTable, got {type(table).__name__}")
    if mode not in _RETIME_MODES:
        raise InvalidInputError(f"mode must be one of {_RETIME_MODES}, got {describe(mode)}")
    times = in_unit_interval(times, "times")
    if mode == "parabolic":
        fraction = parabolic_ease(times, ease_in, ease_out)
    else:
        if _ease_fraction(ease_in, "ease_in") or _ease_fraction(ease_out, "ease_out"):
            raise InvalidInputError(
                f"ease_in and ease_out apply to mode='parabolic' only, not mode={describe(mode)}"
            )
        fraction = times if mode == "constant" else sine_ease(times)
    return table.parameter_at_fraction(fraction)
