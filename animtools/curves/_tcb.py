"""Kochanek-Bartels (tension, continuity, bias) keys of B.5.11, with ease.

Keys are values (n,) or points (n, d) at strictly increasing times (frames
for F-curves).  Without ease the curve is a piecewise cubic and comes back as
an exact :class:`BezierSpline`; ease retimes each segment
(a parabolic, constant-acceleration retiming that no single cubic can
represent), so an eased curve is evaluated exactly by :class:`EasedSpline`
and turned into cubics within a tolerance by :func:`fit_cubics`.
"""

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import describe, per_key
from ._easing import parabolic_ease
from ..errors import InvalidInputError
from ._splines import BezierSpline, _check_loop, _end_tangents, _knots, _points, hermite_spline

__all__ = [
    "CubicFit",
    "eased_kochanek_bartels",
    "EasedSpline",
    "fit_cubics",
    "kochanek_bartels",
    "RULES",
    "segment_ease",
    "tcb_keys",
    "tcb_tangents",
    "TCBKeys",
]

RULES = ("time_adjusted", "unadjusted")


def tcb_tangents(previous: np.ndarray, current: np.ndarray, following: np.ndarray,
                 tension: npt.ArrayLike, continuity: npt.ArrayLike,
                 bias: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Outgoing and incoming tangents (T^R, T^L) at ``current`` (Eq. B.88).

    With chords D- = P_i - P_{i-1} and D+ = P_{i+1} - P_i:
    T^R = (1-t)(1+c)(1+b)/2 D- + (1-t)(1-c)(1-b)/2 D+ and
    T^L = (1-t)(1-c)(1+b)/2 D- + (1-t)(1+c)(1-b)/2 D+.
    All zero gives the Catmull-Rom tangent (Eq. B.75); t alone is Eq. B.85,
    c alone Eq. B.86 and b alone Eq. B.87.

    Parameters
    ----------
    previous, current, following : (k, d) ndarray
        Keys P_{i-1}, P_i and P_{i+1}, one row per key i (arrays: they are
        subtracted as given).
    tension, continuity, bias : float or (k,) array_like
        ``t``, ``c`` and ``b`` per key (not range-checked here; see
        :func:`tcb_keys`).

    Returns
    -------
    outgoing : (k, d) ndarray
        T^R, the tangent leaving each key, per unit of the segment parameter.
    incoming : (k, d) ndarray
        T^L, the tangent arriving at each key.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> keys = np.array([[0.0], [1.0], [3.0]])
    >>> out, into = curves.tcb_tangents(keys[:-2], keys[1:-1], keys[2:], 0.0, 0.0, 0.0)
    >>> out.tolist(), into.tolist()
    ([[1.5]], [[1.5]])
    >>> out, into = curves.tcb_tangents(keys[:-2], keys[1:-1], keys[2:], 0.0, 1.0, 0.0)
    >>> out.tolist(), into.tolist()
    ([[1.0]], [[2.0]])
    """
    t, c, b = (np.asarray(x, dtype=np.float64)[..., None] for x in (tension, continuity, bias))
    before, after = current - previous, following - current
    outgoing = (1 - t) * (1 + c) * (1 + b) / 2 * before + (1 - t) * (1 - c) * (1 - b) / 2 * after
    incoming = (1 - t) * (1 - c) * (1 + b) / 2 * before + (1 - t) * (1 + c) * (1 - b) / 2 * after
    return outgoing, incoming


class TCBKeys(NamedTuple):
    """Validated keys and per-key parameters, as :func:`tcb_keys` returns them.

    Attributes
    ----------
    times : (n,) ndarray
        Key times, strictly increasing.
    values : (n, d) ndarray
        Key values; scalar keys are stored as (n, 1).
    tension, continuity, bias : (n,) ndarray
        Per-key parameters of Eq. B.88, in [-1, 1].
    ease_to, ease_from : (n,) ndarray
        Per-key ease into and out of the key, in [0, 1].
    scalar : bool
        True when the keys were given as (n,) values.

    Examples
    --------
    >>> from animtools import curves
    >>> keys = curves.tcb_keys([0, 1, 2], [0.0, 1.0, 0.0], tension=0.5)
    >>> keys.values.shape, keys.tension.tolist(), keys.scalar
    ((3, 1), [0.5, 0.5, 0.5], True)
    """

    times: np.ndarray
    values: np.ndarray
    tension: np.ndarray
    continuity: np.ndarray
    bias: np.ndarray
    ease_to: np.ndarray
    ease_from: np.ndarray
    scalar: bool


def tcb_keys(times: npt.ArrayLike, values: npt.ArrayLike, tension: npt.ArrayLike = 0.0,
             continuity: npt.ArrayLike = 0.0, bias: npt.ArrayLike = 0.0, ease_to: npt.ArrayLike = 0.0,
             ease_from: npt.ArrayLike = 0.0) -> TCBKeys:
    """Check and broadcast keys and their parameters.

    Parameters
    ----------
    times : (n,) array_like
        Key times, strictly increasing.
    values : (n,) or (n, d) array_like
        Key values or points, at least 2.
    tension, continuity, bias : float or (n,) array_like, optional
        One for all keys or one per key, in [-1, 1].
    ease_to, ease_from : float or (n,) array_like, optional
        One for all keys or one per key, in [0, 1].

    Returns
    -------
    TCBKeys
        Float64 arrays, values as (n, d).

    Raises
    ------
    InvalidInputError
        If a shape is wrong, a value is not finite or out of range, or the
        times do not increase.

    Examples
    --------
    >>> from animtools import curves
    >>> keys = curves.tcb_keys([0, 1, 2], [[0, 0], [1, 1], [2, 0]], bias=[0.0, 0.5, 0.0])
    >>> keys.values.shape, keys.bias.tolist(), keys.ease_to.tolist()
    ((3, 2), [0.0, 0.5, 0.0], [0.0, 0.0, 0.0])
    """
    values = _points(values, "values")
    scalar = values.ndim == 1
    values = values.reshape(values.shape[0], -1)
    count = values.shape[0]
    times = _knots(times, count)
    return TCBKeys(
        times, values,
        per_key(tension, count, "tension", -1.0, 1.0),
        per_key(continuity, count, "continuity", -1.0, 1.0),
        per_key(bias, count, "bias", -1.0, 1.0),
        per_key(ease_to, count, "ease_to", 0.0, 1.0),
        per_key(ease_from, count, "ease_from", 0.0, 1.0),
        scalar,
    )


def kochanek_bartels(times: npt.ArrayLike, values: npt.ArrayLike, tension: npt.ArrayLike = 0.0,
                     continuity: npt.ArrayLike = 0.0, bias: npt.ArrayLike = 0.0, rule: str = "time_adjusted",
                     end: str = "natural", start_slope: npt.ArrayLike | None = None,
                     end_slope: npt.ArrayLike | None = None) -> BezierSpline:
    """The Kochanek-Bartels curve through timed keys (Eqs. B.85-B.88), as exact Bezier segments.

    Parameters
    ----------
    times : (n,) array_like
        Key times (frames for F-curves), strictly increasing.
    values : (n,) or (n, d) array_like
        Key values or points, at least 2.
    tension, continuity, bias : float or (n,) array_like, optional
        ``t``, ``c`` and ``b`` of Eq. B.88, one for all keys or one per key,
        in [-1, 1].  Tension, continuity and bias need a neighbour on both
        sides, so the end keys of an open curve ignore theirs.
    rule : {'time_adjusted', 'unadjusted'}, optional
        'time_adjusted' keeps speed continuous in time for unevenly spaced
        keys when c = 0: with N- = t_i - t_{i-1} and N+ = t_{i+1} - t_i the
        outgoing slope (value per unit time) at key i is
        ``T^R_i * 2 / (N- + N+)`` and the incoming one
        ``T^L_i * 2 / (N- + N+)``.  'unadjusted' uses T^R and T^L as
        tangents per segment parameter (the book's form, which matches only
        for evenly spaced keys).
    end : {'natural', 'auto', 'parabolic', 'clamped', 'closed'}, optional
        The end keys' slopes: zero second derivative, Eq. B.77, the
        parabola through the end three keys, ``start_slope`` and
        ``end_slope``, or a loop (the last key repeats the first and the
        ends take the TCB tangent across the join).
    start_slope, end_slope : float or (d,) array_like, optional
        Slopes per unit time at the two ends, for ``end='clamped'``.

    Returns
    -------
    BezierSpline
        Knots at the key times, one cubic segment per pair of keys.

    Raises
    ------
    InvalidInputError
        If the keys or parameters are invalid (see :func:`tcb_keys`),
        ``rule`` or ``end`` is unknown, 'clamped' lacks a slope, or a
        'closed' curve does not repeat its first key or has fewer than 3.

    Examples
    --------
    Interior keys of an evenly spaced curve get the Catmull-Rom slope;
    full tension flattens it.

    >>> from animtools import curves
    >>> spline = curves.kochanek_bartels([0, 1, 2, 3], [0.0, 1.0, 3.0, 4.0])
    >>> spline.evaluate([1.0, 2.0]).tolist(), spline.evaluate(1.0, derivative=1).tolist()
    ([1.0, 3.0], 1.5)
    >>> tense = curves.kochanek_bartels([0, 1, 2, 3], [0.0, 1.0, 3.0, 4.0], tension=1.0)
    >>> tense.evaluate(1.0, derivative=1).tolist()
    0.0
    """
    keys = tcb_keys(times, values, tension, continuity, bias)
    return _kochanek_bartels(keys, rule, end, start_slope, end_slope)


def _kochanek_bartels(keys, rule, end, start_slope, end_slope):
    if rule not in RULES:
        raise InvalidInputError(f"rule must be one of {RULES}, got {describe(rule)}")
    times, values = keys.times, keys.values
    steps = np.diff(times)
    if end == "closed":
        _check_loop(values)
        if values.shape[0] < 3:
            raise InvalidInputError("a closed curve needs at least 3 keys (the last repeating the first)")
        previous = np.concatenate([values[-2:-1], values[:-1]])
        following = np.concatenate([values[1:], values[1:2]])
        current = values
        step_before = np.concatenate([steps[-1:], steps])
        step_after = np.concatenate([steps, steps[:1]])
        parameters = (keys.tension, keys.continuity, keys.bias)
        parameters = tuple(np.concatenate([p[:-1], p[:1]]) for p in parameters)
        outgoing, incoming = tcb_tangents(previous, current, following, *parameters)
        out_slope, in_slope = _slopes(outgoing, incoming, step_before, step_after, rule)
        return hermite_spline(times, values, out_slope, in_slope, keys.scalar)

    if values.shape[0] > 2:
        outgoing, incoming = tcb_tangents(values[:-2], values[1:-1], values[2:],
                                          keys.tension[1:-1], keys.continuity[1:-1], keys.bias[1:-1])
        out_slope, in_slope = _slopes(outgoing, incoming, steps[:-1], steps[1:], rule)
    else:
        out_slope = in_slope = np.zeros((0, values.shape[1]))
    first, last = _end_tangents(values, times, out_slope, in_slope, end, start_slope, end_slope)
    first, last = np.reshape(first, (1, -1)), np.reshape(last, (1, -1))
    out_slope = np.concatenate([first, out_slope, last])
    in_slope = np.concatenate([first, in_slope, last])
    return hermite_spline(times, values, out_slope, in_slope, keys.scalar)


def _slopes(outgoing, incoming, step_before, step_after, rule):
    """Tangents of Eq. B.88 as slopes per unit time for each side of a key."""
    before, after = step_before[:, None], step_after[:, None]
    if rule == "time_adjusted":
        scale = 2.0 / (before + after)
        return outgoing * scale, incoming * scale
    # Unadjusted: T^R is the tangent per unit u of the segment after the key,
    # T^L per unit u of the segment before it.
    return outgoing / after, incoming / before


def segment_ease(u: npt.ArrayLike, ease_from: npt.ArrayLike,
                 ease_to: npt.ArrayLike) -> tuple[np.ndarray | float, np.ndarray | float]:
    """Fraction of a segment covered at local time ``u``, and its rate, under parabolic ease.

    Constant acceleration from rest over [0, ease_from], constant speed,
    then constant deceleration to rest over [1 - ease_to, 1]
    (:func:`parabolic_ease`).  If the two eases of a segment add up to more
    than 1 both are scaled down to sum to 1, as animators expect of per-key
    ease, so the motion never coasts.

    Parameters
    ----------
    u : float or array_like
        Local times in [0, 1].
    ease_from : float or array_like
        Ease out of the segment's first key, in [0, 1], broadcasting with ``u``.
    ease_to : float or array_like
        Ease into its last key, in [0, 1].

    Returns
    -------
    fraction : float or ndarray
        Fraction of the segment covered, the broadcast shape.
    rate : float or ndarray
        Its derivative with respect to ``u``.

    Raises
    ------
    InvalidInputError
        If a value lies outside [0, 1] or is not finite.

    Examples
    --------
    >>> from animtools import curves
    >>> fraction, rate = curves.segment_ease([0.25, 0.5], 0.5, 0.5)
    >>> fraction.tolist(), rate.tolist()
    ([0.125, 0.5], [1.0, 2.0])
    """
    ease_from = np.asarray(ease_from, dtype=np.float64)
    ease_to = np.asarray(ease_to, dtype=np.float64)
    total = ease_from + ease_to
    squeeze = np.where(total > 1.0, total, 1.0)
    return parabolic_ease(u, ease_from / squeeze, ease_to / squeeze, with_speed=True)


class EasedSpline(NamedTuple):
    """A Bezier spline whose segments are retimed by :func:`parabolic_ease`.

    Evaluation is exact; :func:`fit_cubics` turns it into plain cubics.

    Attributes
    ----------
    spline : BezierSpline
        The un-eased curve.
    ease_from : (n - 1,) ndarray
        Ease leaving key i, for segment i.
    ease_to : (n - 1,) ndarray
        Ease arriving at key i + 1, for segment i.

    Examples
    --------
    Full ease out of the first key: the first segment starts from rest and
    covers a quarter of its time's worth of curve by its middle.

    >>> import numpy as np
    >>> from animtools import curves
    >>> eased = curves.eased_kochanek_bartels([0, 1, 2], [0.0, 1.0, 0.0], ease_from=[1.0, 0.0, 0.0])
    >>> eased.ease_from.tolist(), eased.ease_to.tolist()
    ([1.0, 0.0], [0.0, 0.0])
    >>> warped, rate = eased.retime(0.5)
    >>> float(warped), float(rate)
    (0.25, 1.0)
    >>> float(eased.evaluate(0.0, derivative=1))
    0.0
    """

    spline: BezierSpline
    ease_from: np.ndarray
    ease_to: np.ndarray

    def retime(self, t: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Times on the un-eased curve, and their rate d(warped)/dt, for times ``t``.

        Parameters
        ----------
        t : float or array_like
            Times, any shape; outside the knots they clamp to the ends.

        Returns
        -------
        warped : ndarray
            Times on :attr:`spline`, the shape of ``t``.
        rate : ndarray
            d(warped)/dt, same shape.
        """
        segment, _, _ = self.spline.locate(t)
        return self._retime_on(segment, t)

    def _retime_on(self, segment, t):
        knots = self.spline.knots
        width = knots[segment + 1] - knots[segment]
        u = np.clip((np.asarray(t, dtype=np.float64) - knots[segment]) / width, 0.0, 1.0)
        s, ds = segment_ease(u, self.ease_from[segment], self.ease_to[segment])
        return knots[segment] + s * width, ds

    def evaluate(self, t: npt.ArrayLike, derivative: int = 0, segment: npt.ArrayLike | None = None) -> np.ndarray:
        """Values, or first derivatives with respect to t (chain rule through the ease).

        Parameters
        ----------
        t : float or array_like
            Times, any shape; outside the knots they clamp to the ends.
        derivative : {0, 1}, optional
            0 for values, 1 for first derivatives.
        segment : int or array_like of int, optional
            The segment to evaluate on, broadcasting against ``t``.  By
            default the one containing t; at a key that is the leaving one,
            and ease makes the two sides' derivatives differ.

        Returns
        -------
        ndarray
            ``t.shape`` for a scalar spline, ``t.shape + (d,)`` otherwise.

        Raises
        ------
        InvalidInputError
            If ``derivative`` is not 0 or 1.

        Examples
        --------
        >>> from animtools import curves
        >>> eased = curves.eased_kochanek_bartels([0, 1, 2], [0.0, 1.0, 0.0], ease_to=[0.0, 1.0, 0.0])
        >>> eased.evaluate([0.0, 1.0, 2.0]).tolist()
        [0.0, 1.0, 0.0]
        >>> float(eased.evaluate(1.0, derivative=1, segment=0))
        0.0
        """
        if derivative not in (0, 1):
            raise InvalidInputError(f"derivative must be 0 or 1 for an eased curve, got {derivative}")
        if segment is None:
            segment, _, _ = self.spline.locate(t)
        segment = np.broadcast_to(segment, np.shape(t))
        warped, ds = self._retime_on(segment, t)
        c = self.spline.control[segment]
        width = self.spline.knots[segment + 1] - self.spline.knots[segment]
        s = ((warped - self.spline.knots[segment]) / width)[..., None]
        r = 1.0 - s
        if derivative == 0:
            value = r * r * (r * c[..., 0, :] + 3.0 * s * c[..., 1, :]) + s * s * (3.0 * r * c[..., 2, :] + s * c[..., 3, :])
        else:
            value = 3.0 * (r * r * (c[..., 1, :] - c[..., 0, :]) + 2.0 * s * r * (c[..., 2, :] - c[..., 1, :])
                           + s * s * (c[..., 3, :] - c[..., 2, :])) * (ds / width)[..., None]
        return value[..., 0] if self.spline.scalar else value


def eased_kochanek_bartels(times: npt.ArrayLike, values: npt.ArrayLike, tension: npt.ArrayLike = 0.0,
                           continuity: npt.ArrayLike = 0.0, bias: npt.ArrayLike = 0.0,
                           ease_to: npt.ArrayLike = 0.0, ease_from: npt.ArrayLike = 0.0,
                           rule: str = "time_adjusted", end: str = "natural",
                           start_slope: npt.ArrayLike | None = None,
                           end_slope: npt.ArrayLike | None = None) -> EasedSpline:
    """Kochanek-Bartels keys with per-key ease to / ease from, evaluated exactly (B.5.11).

    The curve is that of :func:`kochanek_bartels`; each segment is then
    retimed by :func:`segment_ease` with the ease from its first key and
    the ease to its last.

    Parameters
    ----------
    times, values, tension, continuity, bias, rule, end, start_slope, end_slope
        As for :func:`kochanek_bartels`.
    ease_to : float or (n,) array_like, optional
        Ease arriving at each key, in [0, 1]: the segment before it slows
        to rest over that fraction of its time.
    ease_from : float or (n,) array_like, optional
        Ease leaving each key, in [0, 1]: the segment after it starts from
        rest.

    Returns
    -------
    EasedSpline
        The curve and its per-segment eases.

    Raises
    ------
    InvalidInputError
        As :func:`kochanek_bartels`, or if an ease lies outside [0, 1].

    Examples
    --------
    >>> from animtools import curves
    >>> eased = curves.eased_kochanek_bartels([0, 1, 2], [0.0, 1.0, 0.0], ease_from=0.5)
    >>> eased.ease_from.tolist(), eased.ease_to.tolist()
    ([0.5, 0.5], [0.0, 0.0])
    >>> eased.evaluate([0.0, 1.0, 2.0]).tolist()
    [0.0, 1.0, 0.0]
    """
    keys = tcb_keys(times, values, tension, continuity, bias, ease_to, ease_from)
    spline = _kochanek_bartels(keys, rule, end, start_slope, end_slope)
    return EasedSpline(spline, keys.ease_from[:-1], keys.ease_to[1:])


class CubicFit(NamedTuple):
    """Result of :func:`fit_cubics`.

    Attributes
    ----------
    spline : BezierSpline
        The cubic segments, the original keys among their knots.
    inserted : (n - 1,) ndarray of int
        Extra keys added inside each original segment.
    max_error : float
        The largest error measured.

    Examples
    --------
    >>> from animtools import curves
    >>> plain = curves.eased_kochanek_bartels([0, 1, 2], [0.0, 1.0, 0.0])
    >>> fit = curves.fit_cubics(plain, 1e-6)
    >>> fit.inserted.tolist(), fit.max_error
    ([0, 0], 0.0)
    """

    spline: BezierSpline
    inserted: np.ndarray
    max_error: float


def _ease_breakpoints(ease_from, ease_to):
    """Local times where a segment's parabolic ease changes phase (inside (0, 1))."""
    total = ease_from + ease_to
    squeeze = total if total > 1.0 else 1.0
    points = sorted({ease_from / squeeze, 1.0 - ease_to / squeeze} - {0.0, 1.0})
    return [u for u in points if 0.0 < u < 1.0]


def _hermite_piece(eased, segment, local, probe):
    """Hermite cubics through the eased curve at ``local`` times, and their worst error."""
    values = eased.evaluate(local, segment=segment)
    slopes = eased.evaluate(local, 1, segment=segment)
    piece = hermite_spline(local, values, slopes, slopes, eased.spline.scalar)
    check = (local[:-1, None] + probe[None, :] * np.diff(local)[:, None]).reshape(-1)
    error = float(np.max(np.abs(piece.evaluate(check) - eased.evaluate(check, segment=segment))))
    return piece, error


def _fit_eased_segment(eased, segment, tolerance, max_inserted, probe):
    """``(piece, error)`` pairs of Hermite cubics covering one eased segment within ``tolerance``."""
    start, stop = eased.spline.knots[segment], eased.spline.knots[segment + 1]
    piece, error = _hermite_piece(eased, segment, np.array([start, stop]), probe)
    if not error > tolerance:
        return [(piece, error)]
    ease_from, ease_to = float(eased.ease_from[segment]), float(eased.ease_to[segment])
    phases = [start] + [start + u * (stop - start) for u in _ease_breakpoints(ease_from, ease_to)] + [stop]
    pieces = []
    for low, high in zip(phases[:-1], phases[1:]):
        for extra in range(max_inserted + 1):
            piece, error = _hermite_piece(eased, segment, np.linspace(low, high, extra + 2), probe)
            if error <= tolerance:
                break
        else:
            raise InvalidInputError(
                f"segment {segment} needs more than {max_inserted} extra keys per phase "
                f"for tolerance {tolerance:g}")
        pieces.append((piece, error))
    return pieces


def fit_cubics(eased: EasedSpline, tolerance: float, max_inserted: int = 64, samples: int = 32) -> CubicFit:
    """Cubic Bezier segments within ``tolerance`` of an eased curve.

    Segments without ease are copied exactly.  For an eased segment the
    values and slopes are exact at every key, and cubics join them:

    * if the segment's own cubic through its two keys is close enough, no
      key is added;
    * otherwise keys go where the ease changes phase (end of acceleration,
      start of deceleration), where the eased curve's second derivative
      jumps, and each phase gets the fewest evenly spaced extra keys that
      bring it within ``tolerance``.  Inside a phase the curve is a
      polynomial, so the error falls with the fourth power of the spacing.

    Parameters
    ----------
    eased : EasedSpline
        The curve to approximate.
    tolerance : float
        Largest error allowed, positive, in the curve's values.
    max_inserted : int, optional
        Most extra keys tried per phase of a segment.
    samples : int, optional
        Points per piece at which the error is measured.

    Returns
    -------
    CubicFit
        The spline, the extra keys per segment and the largest error met.

    Raises
    ------
    InvalidInputError
        If ``tolerance`` is not positive, or ``max_inserted`` keys per phase
        do not suffice.

    Examples
    --------
    Full ease out of the first key needs extra keys in the first segment
    only:

    >>> import numpy as np
    >>> from animtools import curves
    >>> eased = curves.eased_kochanek_bartels([0, 1, 2], [0.0, 1.0, 0.0], ease_from=[1.0, 0.0, 0.0])
    >>> fit = curves.fit_cubics(eased, 1e-3)
    >>> fit.inserted.tolist(), np.round(fit.spline.knots, 6).tolist()
    ([4, 0], [0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 2.0])
    >>> fit.max_error < 1e-3
    True
    """
    if not tolerance > 0:
        raise InvalidInputError(f"tolerance must be positive, got {describe(tolerance)}")
    spline = eased.spline
    knots, control = [], []
    inserted = np.zeros(len(spline.knots) - 1, dtype=np.int64)
    worst = 0.0
    probe = (np.arange(samples) + 0.5) / samples
    for segment in range(len(spline.knots) - 1):
        if float(eased.ease_from[segment]) == 0 and float(eased.ease_to[segment]) == 0:
            knots.append(spline.knots[segment:segment + 1])
            control.append(spline.control[segment:segment + 1])
            continue
        pieces = _fit_eased_segment(eased, segment, tolerance, max_inserted, probe)
        for piece, error in pieces:
            knots.append(piece.knots[:-1])
            control.append(piece.control)
            worst = max(worst, error)
        inserted[segment] = sum(len(piece.knots) - 1 for piece, _ in pieces) - 1
    knots.append(spline.knots[-1:])
    fitted = BezierSpline(np.concatenate(knots), np.concatenate(control), spline.scalar)
    return CubicFit(fitted, inserted, worst)
