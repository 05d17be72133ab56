"""Kochanek-Bartels (tension, continuity, bias) keys of B.5.11, with ease.

Keys are values (n,) or points (n, d) at strictly increasing times (frames
for F-curves).  Without ease the curve is a piecewise cubic and comes back as
an exact :class:`~animtools.splines.BezierSpline`; ease retimes each segment
(a parabolic, constant-acceleration retiming that no single cubic can
represent), so an eased curve is evaluated exactly by :class:`EasedSpline`
and turned into cubics within a tolerance by :func:`fit_cubics`.
"""

from typing import NamedTuple

import numpy as np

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


def tcb_tangents(previous, current, following, tension, continuity, bias):
    """Outgoing and incoming tangents (T^R, T^L) at ``current`` (Eq. B.88).

    With chords D- = P_i - P_{i-1} and D+ = P_{i+1} - P_i:
    T^R = (1-t)(1+c)(1+b)/2 D- + (1-t)(1-c)(1-b)/2 D+ and
    T^L = (1-t)(1-c)(1+b)/2 D- + (1-t)(1+c)(1-b)/2 D+.
    All zero gives the Catmull-Rom tangent (Eq. B.75); t alone is Eq. B.85,
    c alone Eq. B.86 and b alone Eq. B.87.  Parameters broadcast per key.
    """
    t, c, b = (np.asarray(x, dtype=np.float64)[..., None] for x in (tension, continuity, bias))
    before, after = current - previous, following - current
    outgoing = (1 - t) * (1 + c) * (1 + b) / 2 * before + (1 - t) * (1 - c) * (1 - b) / 2 * after
    incoming = (1 - t) * (1 - c) * (1 + b) / 2 * before + (1 - t) * (1 + c) * (1 - b) / 2 * after
    return outgoing, incoming


class TCBKeys(NamedTuple):
    """Validated keys and per-key parameters, values as (n, d)."""

    times: np.ndarray
    values: np.ndarray
    tension: np.ndarray
    continuity: np.ndarray
    bias: np.ndarray
    ease_to: np.ndarray
    ease_from: np.ndarray
    scalar: bool


def tcb_keys(times, values, tension=0.0, continuity=0.0, bias=0.0, ease_to=0.0, ease_from=0.0):
    """Check and broadcast keys and their parameters (t, c, b in [-1, 1]; ease in [0, 1])."""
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


def kochanek_bartels(times, values, tension=0.0, continuity=0.0, bias=0.0, rule="time_adjusted",
                     end="natural", start_slope=None, end_slope=None):
    """The Kochanek-Bartels curve through timed keys (Eqs. B.85-B.88), as exact Bezier segments.

    ``rule='time_adjusted'`` (default) keeps speed continuous in time for
    unevenly spaced keys when c = 0: with N- = t_i - t_{i-1} and
    N+ = t_{i+1} - t_i the outgoing slope (value per unit time) at key i is
    ``T^R_i * 2 / (N- + N+)`` and the incoming one ``T^L_i * 2 / (N- + N+)``.
    ``rule='unadjusted'`` uses T^R and T^L as tangents per segment parameter
    (the book's form, which matches only for evenly spaced keys).

    End keys have one neighbour; ``end`` is 'natural' (zero second
    derivative), 'auto' (Eq. B.77), 'parabolic', 'clamped' (``start_slope``,
    ``end_slope`` per unit time) or 'closed' (the last key repeats the first
    and the curve loops: the ends take the TCB tangent across the join).
    Tension, continuity and bias need a neighbour on both sides, so the end
    keys of an open curve ignore theirs (as the ``splines`` package does).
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


def segment_ease(u, ease_from, ease_to):
    """Fraction of a segment covered at local time ``u``, and its rate, under parabolic ease.

    Constant acceleration from rest over [0, ease_from], constant speed,
    then constant deceleration to rest over [1 - ease_to, 1]
    (:func:`~animtools.easing.parabolic_ease`).  If the two eases of a
    segment add up to more than 1 both are scaled down to sum to 1, as
    animators expect of per-key ease, so the motion never coasts.
    """
    ease_from = np.asarray(ease_from, dtype=np.float64)
    ease_to = np.asarray(ease_to, dtype=np.float64)
    total = ease_from + ease_to
    squeeze = np.where(total > 1.0, total, 1.0)
    return parabolic_ease(u, ease_from / squeeze, ease_to / squeeze, with_speed=True)


class EasedSpline(NamedTuple):
    """A Bezier spline whose segments are retimed by :func:`parabolic_ease`.

    ``ease_from[i]`` and ``ease_to[i]`` belong to segment i (leaving key i,
    arriving at key i+1).  Evaluation is exact.
    """

    spline: BezierSpline
    ease_from: np.ndarray
    ease_to: np.ndarray

    def retime(self, t):
        """Times on the un-eased curve, and their rate d(warped)/dt, for times ``t``."""
        segment, _, _ = self.spline.locate(t)
        return self._retime_on(segment, t)

    def _retime_on(self, segment, t):
        knots = self.spline.knots
        width = knots[segment + 1] - knots[segment]
        u = np.clip((np.asarray(t, dtype=np.float64) - knots[segment]) / width, 0.0, 1.0)
        s, ds = segment_ease(u, self.ease_from[segment], self.ease_to[segment])
        return knots[segment] + s * width, ds

    def evaluate(self, t, derivative=0, segment=None):
        """Values, or first derivatives with respect to t (chain rule through the ease).

        At a key the derivative is the leaving one, unless ``segment`` names
        the segment to evaluate on (ease makes the two sides differ).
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


def eased_kochanek_bartels(times, values, tension=0.0, continuity=0.0, bias=0.0, ease_to=0.0, ease_from=0.0,
                           rule="time_adjusted", end="natural", start_slope=None, end_slope=None):
    """Kochanek-Bartels keys with per-key ease to / ease from (0..1), evaluated exactly."""
    keys = tcb_keys(times, values, tension, continuity, bias, ease_to, ease_from)
    spline = _kochanek_bartels(keys, rule, end, start_slope, end_slope)
    return EasedSpline(spline, keys.ease_from[:-1], keys.ease_to[1:])


class CubicFit(NamedTuple):
    """Result of :func:`fit_cubics`: the spline, the extra keys per segment, the error bound met."""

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


def fit_cubics(eased, tolerance, max_inserted=64, samples=32):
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

    The error is measured at ``samples`` points per piece.  Raises
    InvalidInputError if ``max_inserted`` keys per phase do not suffice.
    """
    if not tolerance > 0:
        raise InvalidInputError(f"tolerance must be positive, got {describe(tolerance)}")
    spline = eased.spline
    knots, control = [], []
    inserted = np.zeros(len(spline.knots) - 1, dtype=np.int64)
    worst = 0.0
    probe = (np.arange(samples) + 0.5) / samples
    for segment in range(len(spline.knots) - 1):
        start, stop = spline.knots[segment], spline.knots[segment + 1]
        ease_from, ease_to = float(eased.ease_from[segment]), float(eased.ease_to[segment])
        if ease_from == 0 and ease_to == 0:
            knots.append(np.array([start]))
            control.append(spline.control[segment:segment + 1])
            continue
        piece, error = _hermite_piece(eased, segment, np.array([start, stop]), probe)
        pieces = [(piece, error)]
        if error > tolerance:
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
        for piece, error in pieces:
            knots.append(piece.knots[:-1])
            control.append(piece.control)
            worst = max(worst, error)
        inserted[segment] = sum(len(piece.knots) - 1 for piece, _ in pieces) - 1
    knots.append(spline.knots[-1:])
    fitted = BezierSpline(np.concatenate(knots), np.concatenate(control), spline.scalar)
    return CubicFit(fitted, inserted, worst)
