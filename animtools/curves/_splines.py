"""Interpolating and approximating curves of Appendix B.5.

Every cubic here is written in the matrix form ``P(u) = U^T M B``
(Eq. B.70) and converted exactly to cubic Bezier control points, so a whole
curve is one :class:`BezierSpline`: knots in time and four control points
per segment.  That is also how Blender stores an F-curve, so any of these
curves can be written to one without approximation.

Points are float64 arrays (n, d); scalar keys are (n,) and come back (n,).
"""

from functools import lru_cache
from math import comb
from typing import NamedTuple

import numpy as np

from .._arrays import as_float_array, describe, unit_vectors, vector_norm
from ..errors import DegenerateGeometryError, InvalidInputError
from ..maths import inverse

__all__ = [
    "b_spline",
    "B_SPLINE_MATRIX",
    "bezier",
    "BEZIER_MATRIX",
    "bezier_matrix",
    "bezier_points",
    "bezier_through_points",
    "BezierSpline",
    "BLENDED_PARABOLA_MATRIX",
    "blended_parabolas",
    "catmull_rom",
    "CATMULL_ROM_MATRIX",
    "de_casteljau",
    "END_CONDITIONS",
    "evaluate_matrix_form",
    "fcurve_handles",
    "four_point_matrix",
    "FOUR_POINT_THIRDS_MATRIX",
    "HERMITE_MATRIX",
    "hermite_spline",
    "LINEAR_MATRIX",
    "nonuniform_catmull_rom",
    "power_basis",
    "to_bezier",
]

#: Eq. B.70: linear interpolation, B = [P0, P1], U = [u, 1].
LINEAR_MATRIX = np.array([[-1.0, 1.0], [1.0, 0.0]])

#: Eq. B.74: Hermite.  With this M the geometry is B = [P_i, P_{i+1}, P'_i,
#: P'_{i+1}] (the listing prints the two tangents in the other order, which
#: this M does not reproduce: U'(0) M picks the third row of B).
HERMITE_MATRIX = np.array([[2.0, -2.0, 1.0, 1.0], [-3.0, 3.0, -2.0, -1.0], [0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0]])

#: Eq. B.76: Catmull-Rom, B = [P_{i-1}, P_i, P_{i+1}, P_{i+2}].
CATMULL_ROM_MATRIX = 0.5 * np.array([[-1.0, 3.0, -3.0, 1.0], [2.0, -5.0, 4.0, -1.0], [-1.0, 0.0, 1.0, 0.0], [0.0, 2.0, 0.0, 0.0]])

#: Eq. B.82: blended parabolas (identical to Catmull-Rom for even spacing).
BLENDED_PARABOLA_MATRIX = CATMULL_ROM_MATRIX

#: Eq. B.84: cubic Bezier, B = [P0, P1, P2, P3].
BEZIER_MATRIX = np.array([[-1.0, 3.0, -3.0, 1.0], [3.0, -6.0, 3.0, 0.0], [-3.0, 3.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])

#: Eq. B.89: uniform cubic B-spline (the 1/6 included).
B_SPLINE_MATRIX = np.array([[-1.0, 3.0, -3.0, 1.0], [3.0, -6.0, 3.0, 0.0], [-3.0, 0.0, 3.0, 0.0], [1.0, 4.0, 1.0, 0.0]]) / 6.0

#: Eq. B.81 as corrected in the errata: the four-point form for u = 0, 1/3, 2/3, 1.
FOUR_POINT_THIRDS_MATRIX = 0.5 * np.array([[-9.0, 27.0, -27.0, 9.0], [18.0, -45.0, 36.0, -9.0], [-11.0, 18.0, -9.0, 2.0], [2.0, 0.0, 0.0, 0.0]])

for _matrix in (LINEAR_MATRIX, HERMITE_MATRIX, CATMULL_ROM_MATRIX, BEZIER_MATRIX, B_SPLINE_MATRIX,
                FOUR_POINT_THIRDS_MATRIX):
    _matrix.setflags(write=False)

END_CONDITIONS = ("natural", "auto", "parabolic", "clamped", "closed")


def power_basis(u, degree=3, derivative=0):
    """``U^T = [u^degree ... u 1]`` or its derivatives (Eq. B.72), shape (..., degree + 1)."""
    u = np.asarray(u, dtype=np.float64)[..., None]
    powers = np.arange(degree, -1, -1, dtype=np.float64)
    coefficient = np.ones_like(powers)
    for k in range(derivative):
        coefficient = coefficient * np.maximum(powers - k, 0.0)
    exponent = np.maximum(powers - derivative, 0.0)
    return coefficient * np.where(exponent > 0, u ** exponent, 1.0)


def evaluate_matrix_form(m, geometry, u, derivative=0):
    """``U^T M B`` and its derivatives in u (Eqs. B.70, B.72).

    ``m`` is (k, k), ``geometry`` is (k,) or (k, d); ``u`` any shape.
    """
    m = as_float_array(m, "m", trailing=(None, None))
    geometry = as_float_array(geometry, "geometry")
    if geometry.shape[0] != m.shape[1]:
        raise InvalidInputError(f"geometry needs {m.shape[1]} rows for this matrix, got {geometry.shape[0]}")
    coefficients = m @ geometry.reshape(geometry.shape[0], -1)
    values = power_basis(u, m.shape[0] - 1, derivative) @ coefficients
    return values.reshape(np.shape(u) + geometry.shape[1:])


def four_point_matrix(parameters):
    """The coefficient matrix of Eq. B.80 for four points at the given u values.

    It is the inverse of the matrix of powers of the parameters, found by LU
    (B.1.1); ``(0, 1/3, 2/3, 1)`` gives Eq. B.81.
    """
    parameters = as_float_array(parameters, "parameters", trailing=(4,))
    if np.any(np.diff(np.sort(parameters)) == 0):
        raise InvalidInputError(f"the four parameters must be distinct, got {parameters.tolist()}")
    return inverse(power_basis(parameters, 3))


@lru_cache(maxsize=None)
def _bezier_matrix(degree):
    m = np.zeros((degree + 1, degree + 1))
    # Bernstein b_{i,n}(u) = C(n,i) u^i (1-u)^(n-i) expanded in powers of u.
    for i in range(degree + 1):
        for k in range(degree - i + 1):
            power = i + k
            m[degree - power, i] = comb(degree, i) * comb(degree - i, k) * (-1) ** k
    m.setflags(write=False)
    return m


def bezier_matrix(degree):
    """Coefficient matrix of a Bezier curve of any degree (Eq. B.84 is degree 3)."""
    if int(degree) != degree or degree < 1:
        raise InvalidInputError(f"degree must be a whole number of at least 1, got {describe(degree)}")
    return _bezier_matrix(int(degree))


def bezier(control, u, derivative=0):
    """Bezier curve of any degree by its matrix form (B.5.9), at parameters ``u``."""
    control = as_float_array(control, "control")
    return evaluate_matrix_form(bezier_matrix(control.shape[0] - 1), control, u, derivative)


def de_casteljau(control, u):
    """Point of a Bezier curve of any degree by de Casteljau's construction (B.5.10).

    Repeated linear interpolation between consecutive points, the most
    stable way to evaluate.  ``control`` (k, d) or (k,); ``u`` any shape.
    """
    control = as_float_array(control, "control")
    u = np.asarray(u, dtype=np.float64)
    flat = control.reshape(control.shape[0], -1)
    weight = u[..., None, None]
    points = np.broadcast_to(flat, u.shape + flat.shape)
    for _ in range(flat.shape[0] - 1):
        points = points[..., :-1, :] + weight * (points[..., 1:, :] - points[..., :-1, :])
    result = points[..., 0, :]
    return result if control.ndim > 1 else result[..., 0]


def to_bezier(m, geometry):
    """Cubic Bezier control points of the cubic ``U^T M B`` (exact conversion).

    Two cubics with the same power-basis coefficients are the same curve, so
    the Bezier points are ``M_bezier^-1 M B``.  ``geometry`` is (..., 4, d).
    """
    m = as_float_array(m, "m", trailing=(4, 4))
    geometry = as_float_array(geometry, "geometry")
    return _BEZIER_FROM_POWER @ m @ geometry


_BEZIER_FROM_POWER = np.linalg.inv(BEZIER_MATRIX)
_BEZIER_FROM_POWER.setflags(write=False)


class BezierSpline(NamedTuple):
    """A piecewise cubic: segment ``i`` spans ``knots[i]..knots[i+1]`` with
    Bezier control points ``control[i]`` (4, d).

    The curve parameter is the knot parameter (time for F-curves), and
    ``u = (t - knots[i]) / (knots[i+1] - knots[i])`` runs over [0, 1] in each
    segment.  ``scalar`` marks curves built from (n,) values, which evaluate
    to (...,) rather than (..., 1).
    """

    knots: np.ndarray
    control: np.ndarray
    scalar: bool = False

    def locate(self, t):
        """Segment index and local parameter u of each time ``t`` (clamped to the ends)."""
        t = np.asarray(t, dtype=np.float64)
        segment = np.clip(np.searchsorted(self.knots, t, side="right") - 1, 0, len(self.knots) - 2)
        start = self.knots[segment]
        width = self.knots[segment + 1] - start
        u = np.clip((t - start) / width, 0.0, 1.0)
        return segment, u, width

    def evaluate(self, t, derivative=0):
        """Values (derivative 0) or derivatives with respect to t, at any number of times."""
        segment, u, width = self.locate(t)
        c = self.control[segment]
        p0, p1, p2, p3 = c[..., 0, :], c[..., 1, :], c[..., 2, :], c[..., 3, :]
        u = u[..., None]
        v = 1.0 - u
        if derivative == 0:
            result = v * v * (v * p0 + 3.0 * u * p1) + u * u * (3.0 * v * p2 + u * p3)
        elif derivative == 1:
            result = 3.0 * (v * v * (p1 - p0) + 2.0 * u * v * (p2 - p1) + u * u * (p3 - p2)) / width[..., None]
        elif derivative == 2:
            result = 6.0 * (v * (p2 - 2.0 * p1 + p0) + u * (p3 - 2.0 * p2 + p1)) / (width ** 2)[..., None]
        else:
            raise InvalidInputError(f"derivative must be 0, 1 or 2, got {derivative}")
        return result[..., 0] if self.scalar else result


def _points(points, name="points", minimum=2):
    points = as_float_array(points, name)
    if points.ndim not in (1, 2):
        raise InvalidInputError(f"{name} must be (n,) values or (n, d) points, got shape {points.shape}")
    if points.shape[0] < minimum:
        raise InvalidInputError(f"{name} needs at least {minimum} entries, got {points.shape[0]}")
    return points


def _knots(times, count):
    times = as_float_array(times, "times", trailing=(None,))
    if times.shape != (count,):
        raise InvalidInputError(f"times must have one entry per key ({count}), got shape {times.shape}")
    steps = np.diff(times)
    if np.any(steps <= 0):
        index = int(np.argmax(steps <= 0))
        raise InvalidInputError(
            f"times must increase strictly: key {index + 1} at {times[index + 1]:g} "
            f"does not come after key {index} at {times[index]:g}")
    return times


def hermite_spline(times, values, out_slopes, in_slopes, scalar=None):
    """Piecewise Hermite curve (Eq. B.74) from slopes per unit of time, as Bezier.

    Segment i from key i to i+1 leaves with ``out_slopes[i]`` and arrives
    with ``in_slopes[i+1]``; in u the tangents are the slopes times the
    segment's duration, and the Bezier points sit a third of them away.
    """
    values = _points(values, "values")
    scalar = values.ndim == 1 if scalar is None else scalar
    values = values.reshape(values.shape[0], -1)
    times = _knots(times, values.shape[0])
    out_slopes = np.asarray(out_slopes, dtype=np.float64).reshape(values.shape)
    in_slopes = np.asarray(in_slopes, dtype=np.float64).reshape(values.shape)
    width = np.diff(times)[:, None]
    control = np.stack([values[:-1], values[:-1] + out_slopes[:-1] * width / 3.0,
                        values[1:] - in_slopes[1:] * width / 3.0, values[1:]], axis=1)
    return BezierSpline(times, control, scalar)


def _end_tangents(values, times, interior_out, interior_in, end, start_slope, end_slope):
    """Slopes at the two end keys under ``end`` (given the interior ones)."""
    h0, h1 = times[1] - times[0], times[-1] - times[-2]
    if end == "clamped":
        if start_slope is None or end_slope is None:
            raise InvalidInputError("end='clamped' needs start_slope and end_slope")
        shape = values.shape[1:]
        return np.broadcast_to(np.asarray(start_slope, float), shape), np.broadcast_to(np.asarray(end_slope, float), shape)
    if values.shape[0] == 2 or end == "natural":
        # Zero second derivative at the end of a cubic whose other end slope
        # is known: m0 = (3 (P1 - P0) / h - m1) / 2.
        if values.shape[0] == 2:
            chord = (values[1] - values[0]) / h0
            return chord, chord
        first = (3.0 * (values[1] - values[0]) / h0 - interior_in[0]) / 2.0
        last = (3.0 * (values[-1] - values[-2]) / h1 - interior_out[-1]) / 2.0
        return first, last
    if end == "auto":
        # Eq. B.77 (tangent towards the virtual point P1 - (P2 - P1)), per
        # unit of the first segment's parameter, and its mirror at the end.
        first = 0.5 * (2.0 * values[1] - values[2] - values[0]) / h0
        last = 0.5 * (values[-1] + values[-3] - 2.0 * values[-2]) / h1
        return first, last
    if end == "parabolic":
        # Slope at the end of the parabola through the first (last) three keys.
        return (_parabola_end_slope(times[:3], values[:3]),
                _parabola_end_slope(times[-3:][::-1], values[-3:][::-1]))
    raise InvalidInputError(f"end must be one of {END_CONDITIONS}, got {describe(end)}")


def _parabola_end_slope(t, p):
    """Derivative at t[0] of the parabola through (t[k], p[k]) (Eq. B.83 for any spacing)."""
    a, b = t[1] - t[0], t[2] - t[0]
    return (p[1] - p[0]) * b / (a * (b - a)) - (p[2] - p[0]) * a / (b * (b - a))


def _check_loop(values):
    if not np.allclose(values[0], values[-1], rtol=1e-9, atol=1e-12):
        raise InvalidInputError("end='closed' needs the last key to repeat the first (a loop)")


def _interior_tangents(points, tangents):
    """(outgoing, incoming) tangents per unit parameter at ``points[1:-1]``.

    ``standard``: Eq. B.75, half the chord between the neighbours, both ways.
    ``bisector``: the direction of the sum of the unit chords (Fig. B.40),
    with the standard tangent's length (a hairpin keeps the standard one).
    ``relative_length``: Eqs. B.78, B.79, the full neighbour chord scaled by
    each side's share of it, so the curve is G1 rather than C1.
    """
    chord = points[2:] - points[:-2]
    before = points[1:-1] - points[:-2]
    after = points[2:] - points[1:-1]
    if tangents == "standard":
        return 0.5 * chord, 0.5 * chord
    if tangents == "bisector":
        direction = unit_vectors(before, "chord into a point") + unit_vectors(after, "chord out of a point")
        length = vector_norm(direction)[:, None]
        bisector = direction / np.where(length > 0, length, 1.0) * vector_norm(0.5 * chord)[:, None]
        tangent = np.where(length > 0, bisector, 0.5 * chord)
        return tangent, tangent
    if tangents == "relative_length":
        span = vector_norm(chord)[:, None]
        if np.any(span == 0):
            raise DegenerateGeometryError("relative-length tangents need distinct neighbours around every point")
        return vector_norm(after)[:, None] / span * chord, vector_norm(before)[:, None] / span * chord
    raise InvalidInputError(f"tangents must be 'standard', 'bisector' or 'relative_length', got {describe(tangents)}")


def catmull_rom(points, end="natural", tangents="standard", start_tangent=None, end_tangent=None):
    """Uniform Catmull-Rom spline through ``points`` (Eqs. B.75, B.76), as Bezier.

    Knots are 0, 1, ..., n-1.  ``end`` picks the end condition: 'natural'
    (zero second derivative), 'auto' (Eq. B.77), 'parabolic' (through the
    first/last three points), 'clamped' (``start_tangent``/``end_tangent``)
    or 'closed' (the last point repeats the first).  ``tangents`` is
    'standard' (B.75), 'bisector' (Fig. B.40) or 'relative_length'
    (Eqs. B.78, B.79).
    """
    points = _points(points)
    scalar = points.ndim == 1
    points = points.reshape(points.shape[0], -1)
    times = np.arange(points.shape[0], dtype=np.float64)
    if end == "closed":
        _check_loop(points)
        extended = np.concatenate([points[-2:-1], points, points[1:2]])
        outgoing, incoming = _interior_tangents(extended, tangents)
    else:
        outgoing, incoming = _interior_tangents(points, tangents)
        first, last = _end_tangents(points, times, outgoing, incoming, end, start_tangent, end_tangent)
        outgoing = np.concatenate([np.reshape(first, (1, -1)), outgoing, np.reshape(last, (1, -1))])
        incoming = np.concatenate([np.reshape(first, (1, -1)), incoming, np.reshape(last, (1, -1))])
    return hermite_spline(times, points, outgoing, incoming, scalar)


def bezier_through_points(points, end="natural"):
    """Bezier segments interpolating ``points`` (B.5.13, as corrected).

    The inner control points sit at ``b_i + (1/6)(b_{i+1} - b_{i-1})`` and
    ``b_{i+1} - (1/6)(b_{i+2} - b_i)``: with the Catmull-Rom tangent
    (1/2)(b_{i+1} - b_{i-1}) that is the curve of Eq. B.76 (the listing's
    1/3 would double the tangents).  Ends follow ``end`` as in
    :func:`catmull_rom`.  Returns the control points (n - 1, 4, d).
    """
    return catmull_rom(points, end=end).control


def nonuniform_catmull_rom(points, alpha=0.5, end="natural"):
    """Catmull-Rom with knots spaced by chord length to the power ``alpha``.

    ``alpha`` = 0 is uniform, 0.5 centripetal, 1 chordal.  Interior tangents
    are those of the Barry-Goldman pyramid for these knots:
    ``m_i = (P_i - P_{i-1})/dt_{i-1} - (P_{i+1} - P_{i-1})/(dt_{i-1} + dt_i)
    + (P_{i+1} - P_i)/dt_i``.  The curve's parameter is the knot value.
    """
    points = _points(points)
    scalar = points.ndim == 1
    points = points.reshape(points.shape[0], -1)
    steps = vector_norm(np.diff(points, axis=0)) ** alpha
    if np.any(steps == 0):
        raise DegenerateGeometryError("consecutive points must differ for a chord-length parameterisation")
    times = np.concatenate([[0.0], np.cumsum(steps)])
    if end == "closed":
        _check_loop(points)
        extended = np.concatenate([points[-2:-1], points, points[1:2]])
        extended_steps = np.concatenate([steps[-1:], steps, steps[:1]])
    else:
        extended, extended_steps = points, steps
    dt0, dt1 = extended_steps[:-1, None], extended_steps[1:, None]
    m = ((extended[1:-1] - extended[:-2]) / dt0 - (extended[2:] - extended[:-2]) / (dt0 + dt1)
         + (extended[2:] - extended[1:-1]) / dt1)
    if end != "closed":
        first, last = _end_tangents(points, times, m, m, end, None, None)
        m = np.concatenate([np.reshape(first, (1, -1)), m, np.reshape(last, (1, -1))])
    return hermite_spline(times, points, m, m, scalar)


def blended_parabolas(points):
    """Blended parabolas (B.5.8, Eqs. B.82, B.83) through evenly spaced points, as Bezier.

    Interior segments use the matrix of Eq. B.82; the first and last
    segments are the end parabolas of Eq. B.83 through the first and last
    three points (a parabola is a cubic with zero leading coefficient).
    """
    points = _points(points, minimum=3)
    scalar = points.ndim == 1
    points = points.reshape(points.shape[0], -1)
    count = points.shape[0]
    segments = []
    # Eq. B.83 over the first three points with P(0)=p0, P(0.5)=p1, P(1)=p2,
    # restricted to its first half [0, 0.5] and reparameterised to [0, 1].
    first = _parabola_half(points[0], points[1], points[2], first_half=True)
    segments.append(first)
    for i in range(1, count - 2):
        segments.append(to_bezier(BLENDED_PARABOLA_MATRIX, points[i - 1:i + 3]))
    segments.append(_parabola_half(points[-3], points[-2], points[-1], first_half=False))
    control = np.stack(segments)
    return BezierSpline(np.arange(count, dtype=np.float64), control, scalar)


def _parabola_half(p0, p1, p2, first_half):
    # P(s) = a s^2 + b s + c with c = p0, a/4 + b/2 + c = p1, a + b + c = p2.
    c = p0
    a = 2.0 * (p2 - 2.0 * p1 + p0)
    b = p2 - p0 - a
    if first_half:
        # s = u/2: (a/4) u^2 + (b/2) u + c
        coefficients = np.stack([np.zeros_like(a), a / 4.0, b / 2.0, c])
    else:
        # s = (1 + u)/2: (a/4) u^2 + (a/2 + b/2) u + (a/4 + b/2 + c)
        coefficients = np.stack([np.zeros_like(a), a / 4.0, a / 2.0 + b / 2.0, a / 4.0 + b / 2.0 + c])
    return _BEZIER_FROM_POWER @ coefficients


def b_spline(control_points):
    """Uniform cubic B-spline of Eq. B.89 (approximating), as Bezier segments.

    Segment i uses control points i..i+3, so n points give n - 3 segments
    over knots 0..n-3.
    """
    control_points = _points(control_points, "control_points", minimum=4)
    scalar = control_points.ndim == 1
    control_points = control_points.reshape(control_points.shape[0], -1)
    windows = np.stack([control_points[i:i + control_points.shape[0] - 3] for i in range(4)], axis=1)
    control = to_bezier(B_SPLINE_MATRIX, windows)
    return BezierSpline(np.arange(control_points.shape[0] - 2, dtype=np.float64), control, scalar)


def fcurve_handles(spline):
    """Keyframe handles that make an F-curve play ``spline`` exactly.

    An F-curve segment is a cubic Bezier in (frame, value); with the inner
    handles a third of the way along the interval in time, frame is linear
    in the Bezier parameter, so the values follow the Bezier of the spline's
    control points exactly.  Returns ``(left, right)``, each (n_knots, 2) as
    (frame, value).  The first key's left and last key's right handle,
    outside the curve, continue its end slopes.
    """
    if not spline.scalar:
        raise InvalidInputError("F-curve handles need a scalar spline (one value per key)")
    knots = spline.knots
    width = np.diff(knots)
    control = spline.control[..., 0]
    right = np.empty((len(knots), 2))
    left = np.empty((len(knots), 2))
    right[:-1, 0] = knots[:-1] + width / 3.0
    right[:-1, 1] = control[:, 1]
    left[1:, 0] = knots[1:] - width / 3.0
    left[1:, 1] = control[:, 2]
    # Mirror the inner handles at the two ends.
    left[0] = 2.0 * np.array([knots[0], control[0, 0]]) - right[0]
    right[-1] = 2.0 * np.array([knots[-1], control[-1, 3]]) - left[-1]
    return left, right


def bezier_points(spline, closed=False):
    """Points and handles of a Bezier curve object that is exactly ``spline``.

    Returns ``(co, left, right)``: each point's position and its incoming and
    outgoing handle, as Blender's and most packages' Bezier curves store
    them.  Segment i runs from point i's right handle to point i+1's left
    handle.  Open curves mirror the inner handles at the two ends; closed
    ones (last control point back at the first) drop the repeated point and
    wrap the handles.
    """
    control = spline.control
    ends = np.concatenate([control[:, 0], control[-1:, 3]])
    right = np.concatenate([control[:, 1], 2.0 * control[-1:, 3] - control[-1:, 2]])
    left = np.concatenate([2.0 * control[:1, 0] - control[:1, 1], control[:, 2]])
    if closed:
        return ends[:-1], np.concatenate([control[-1:, 2], control[:-1, 2]]), right[:-1]
    return ends, left, right
