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
import numpy.typing as npt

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


def power_basis(u: npt.ArrayLike, degree: int = 3, derivative: int = 0) -> np.ndarray:
    """The row ``U^T = [u^degree ... u 1]`` or its derivatives in u (Eq. B.72).

    Parameters
    ----------
    u : float or array_like
        Curve parameters, any shape.
    degree : int, optional
        Highest power.
    derivative : int, optional
        How many times to differentiate with respect to u.

    Returns
    -------
    (..., degree + 1) ndarray
        One row per parameter, highest power first.

    Examples
    --------
    >>> from animtools import curves
    >>> curves.power_basis(0.5).tolist()
    [0.125, 0.25, 0.5, 1.0]
    >>> curves.power_basis(2.0, derivative=1).tolist()
    [12.0, 4.0, 1.0, 0.0]
    """
    u = np.asarray(u, dtype=np.float64)[..., None]
    powers = np.arange(degree, -1, -1, dtype=np.float64)
    coefficient = np.ones_like(powers)
    for k in range(derivative):
        coefficient = coefficient * np.maximum(powers - k, 0.0)
    exponent = np.maximum(powers - derivative, 0.0)
    return coefficient * np.where(exponent > 0, u ** exponent, 1.0)


def evaluate_matrix_form(m: npt.ArrayLike, geometry: npt.ArrayLike, u: npt.ArrayLike,
                         derivative: int = 0) -> np.ndarray:
    """``U^T M B`` and its derivatives in u (Eqs. B.70, B.72).

    Parameters
    ----------
    m : (k, k) array_like
        The coefficient matrix, e.g. :data:`HERMITE_MATRIX`.
    geometry : (k,) or (k, d) array_like
        The geometry B: values or points in the order the matrix expects.
    u : float or array_like
        Curve parameters, any shape.
    derivative : int, optional
        How many times to differentiate with respect to u.

    Returns
    -------
    ndarray
        ``u.shape + geometry.shape[1:]``.

    Raises
    ------
    InvalidInputError
        If ``m`` is not square-trailing, the arrays are not finite, or
        ``geometry`` does not have one row per column of ``m``.

    Examples
    --------
    >>> from animtools import curves
    >>> curves.evaluate_matrix_form(curves.LINEAR_MATRIX, [[0.0, 0.0], [2.0, 4.0]], [0.25, 0.5]).tolist()
    [[0.5, 1.0], [1.0, 2.0]]
    >>> float(curves.evaluate_matrix_form(curves.HERMITE_MATRIX, [0.0, 1.0, 0.0, 0.0], 0.5))
    0.5
    """
    m = as_float_array(m, "m", trailing=(None, None))
    geometry = as_float_array(geometry, "geometry")
    if geometry.shape[0] != m.shape[1]:
        raise InvalidInputError(f"geometry needs {m.shape[1]} rows for this matrix, got {geometry.shape[0]}")
    coefficients = m @ geometry.reshape(geometry.shape[0], -1)
    values = power_basis(u, m.shape[0] - 1, derivative) @ coefficients
    return values.reshape(np.shape(u) + geometry.shape[1:])


def four_point_matrix(parameters: npt.ArrayLike) -> np.ndarray:
    """The coefficient matrix of Eq. B.80 for four points at the given u values.

    It is the inverse of the matrix of powers of the parameters, found by LU
    (B.1.1); ``(0, 1/3, 2/3, 1)`` gives Eq. B.81.

    Parameters
    ----------
    parameters : (4,) array_like
        The distinct curve parameters at which the four points are passed.

    Returns
    -------
    (4, 4) ndarray
        M such that ``U^T M [P0, P1, P2, P3]`` interpolates the points.

    Raises
    ------
    InvalidInputError
        If the parameters are not four distinct finite numbers.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> m = curves.four_point_matrix([0.0, 1 / 3, 2 / 3, 1.0])
    >>> bool(np.allclose(m, curves.FOUR_POINT_THIRDS_MATRIX))
    True
    >>> np.round(m[0], 6).tolist()
    [-4.5, 13.5, -13.5, 4.5]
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


def bezier_matrix(degree: int) -> np.ndarray:
    """Coefficient matrix of a Bezier curve of any degree (Eq. B.84 is degree 3).

    Parameters
    ----------
    degree : int
        At least 1.

    Returns
    -------
    (degree + 1, degree + 1) ndarray
        Read-only and cached; rows are powers of u from the highest down,
        columns control points.

    Raises
    ------
    InvalidInputError
        If ``degree`` is not a whole number of at least 1.

    Examples
    --------
    >>> from animtools import curves
    >>> curves.bezier_matrix(2).tolist()
    [[1.0, -2.0, 1.0], [-2.0, 2.0, 0.0], [1.0, 0.0, 0.0]]
    """
    if int(degree) != degree or degree < 1:
        raise InvalidInputError(f"degree must be a whole number of at least 1, got {describe(degree)}")
    return _bezier_matrix(int(degree))


def bezier(control: npt.ArrayLike, u: npt.ArrayLike, derivative: int = 0) -> np.ndarray:
    """Bezier curve of any degree by its matrix form (B.5.9), at parameters ``u``.

    Parameters
    ----------
    control : (k,) or (k, d) array_like
        Control points, k >= 2 (degree k - 1).
    u : float or array_like
        Curve parameters, any shape, usually in [0, 1].
    derivative : int, optional
        How many times to differentiate with respect to u.

    Returns
    -------
    ndarray
        ``u.shape + control.shape[1:]``.

    Raises
    ------
    InvalidInputError
        If ``control`` is not finite or has fewer than two points.

    Examples
    --------
    >>> from animtools import curves
    >>> curves.bezier([[0, 0], [1, 2], [2, 0]], [0.0, 0.5, 1.0]).tolist()
    [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]
    >>> curves.bezier([[0, 0], [1, 2], [2, 0]], 0.5, derivative=1).tolist()
    [2.0, 0.0]
    """
    control = as_float_array(control, "control")
    return evaluate_matrix_form(bezier_matrix(control.shape[0] - 1), control, u, derivative)


def de_casteljau(control: npt.ArrayLike, u: npt.ArrayLike) -> np.ndarray:
    """Point of a Bezier curve of any degree by de Casteljau's construction (B.5.10).

    Repeated linear interpolation between consecutive points, the most
    stable way to evaluate.

    Parameters
    ----------
    control : (k,) or (k, d) array_like
        Control points.
    u : float or array_like
        Curve parameters, any shape.

    Returns
    -------
    ndarray
        ``u.shape + (d,)`` for points, ``u.shape`` for (k,) values.

    Raises
    ------
    InvalidInputError
        If ``control`` is not finite.

    Examples
    --------
    >>> from animtools import curves
    >>> curves.de_casteljau([[0, 0], [1, 2], [2, 0]], 0.5).tolist()
    [1.0, 1.0]
    >>> curves.de_casteljau([0, 3, 3, 0], [0.0, 0.5]).tolist()
    [0.0, 2.25]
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


def to_bezier(m: npt.ArrayLike, geometry: npt.ArrayLike) -> np.ndarray:
    """Cubic Bezier control points of the cubic ``U^T M B`` (exact conversion).

    Two cubics with the same power-basis coefficients are the same curve, so
    the Bezier points are ``M_bezier^-1 M B``.

    Parameters
    ----------
    m : (4, 4) array_like
        Coefficient matrix of the cubic, e.g. :data:`CATMULL_ROM_MATRIX`.
    geometry : (..., 4) or (..., 4, d) array_like
        Its geometry B, any number of segments stacked in front.

    Returns
    -------
    ndarray
        Bezier control points, the shape of ``geometry``.

    Raises
    ------
    InvalidInputError
        If ``m`` is not (4, 4) or an array is not finite.

    Examples
    --------
    A Hermite segment from 0 to 1 with slope 3 at both ends:

    >>> from animtools import curves
    >>> curves.to_bezier(curves.HERMITE_MATRIX, [0.0, 1.0, 3.0, 3.0]).tolist()
    [0.0, 1.0, 0.0, 1.0]
    """
    m = as_float_array(m, "m", trailing=(4, 4))
    geometry = as_float_array(geometry, "geometry")
    return _BEZIER_FROM_POWER @ m @ geometry


_BEZIER_FROM_POWER = np.linalg.inv(BEZIER_MATRIX)
_BEZIER_FROM_POWER.setflags(write=False)


class BezierSpline(NamedTuple):
    """A piecewise cubic curve, four Bezier control points per segment.

    Segment ``i`` spans ``knots[i]..knots[i+1]`` with control points
    ``control[i]``.  The curve parameter is the knot parameter (time for F-curves), and
    ``u = (t - knots[i]) / (knots[i+1] - knots[i])`` runs over [0, 1] in each
    segment.  Every spline of this package comes back as one.

    Attributes
    ----------
    knots : (n,) ndarray
        Segment ends, strictly increasing.
    control : (n - 1, 4, d) ndarray
        Four Bezier control points per segment.
    scalar : bool
        Marks curves built from (n,) values, which evaluate to (...,) rather
        than (..., 1).

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> line = curves.BezierSpline(np.array([0.0, 2.0]), np.array([[[0.0], [1.0], [2.0], [3.0]]]), True)
    >>> line.evaluate([0.0, 1.0, 2.0]).tolist()
    [0.0, 1.5, 3.0]
    >>> float(line.evaluate(1.0, derivative=1))
    1.5
    """

    knots: np.ndarray
    control: np.ndarray
    scalar: bool = False

    def locate(self, t: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Segment index and local parameter u of each time ``t`` (clamped to the ends).

        Parameters
        ----------
        t : float or array_like
            Times, any shape.

        Returns
        -------
        segment : ndarray of int
            Index of the segment holding each time, the shape of ``t``.
        u : ndarray
            Local parameter in [0, 1].
        width : ndarray
            Length of each time's segment in knot units.

        Examples
        --------
        >>> import numpy as np
        >>> from animtools import curves
        >>> spline = curves.catmull_rom([0.0, 1.0, 0.0])
        >>> segment, u, width = spline.locate([0.5, 1.0, 9.0])
        >>> segment.tolist(), u.tolist(), width.tolist()
        ([0, 1, 1], [0.5, 0.0, 1.0], [1.0, 1.0, 1.0])
        """
        t = np.asarray(t, dtype=np.float64)
        segment = np.clip(np.searchsorted(self.knots, t, side="right") - 1, 0, len(self.knots) - 2)
        start = self.knots[segment]
        width = self.knots[segment + 1] - start
        u = np.clip((t - start) / width, 0.0, 1.0)
        return segment, u, width

    def evaluate(self, t: npt.ArrayLike, derivative: int = 0) -> np.ndarray:
        """Values (derivative 0) or derivatives with respect to t, at any number of times.

        Times outside the knots clamp to the end points (and the end
        segments' derivatives there).

        Parameters
        ----------
        t : float or array_like
            Times, any shape.
        derivative : {0, 1, 2}, optional
            0 for values, 1 or 2 for derivatives with respect to t.

        Returns
        -------
        ndarray
            ``t.shape`` for a scalar spline, ``t.shape + (d,)`` otherwise.

        Raises
        ------
        InvalidInputError
            If ``derivative`` is not 0, 1 or 2.

        Examples
        --------
        >>> import numpy as np
        >>> from animtools import curves
        >>> spline = curves.catmull_rom([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
        >>> spline.evaluate([0.0, 1.0]).tolist()
        [[0.0, 0.0], [1.0, 1.0]]
        >>> np.round(spline.evaluate(1.0, derivative=1), 6).tolist()
        [1.0, 0.0]
        """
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


def hermite_spline(times: npt.ArrayLike, values: npt.ArrayLike, out_slopes: npt.ArrayLike,
                   in_slopes: npt.ArrayLike, scalar: bool | None = None) -> BezierSpline:
    """Piecewise Hermite curve (Eq. B.74) from slopes per unit of time, as Bezier.

    Segment i from key i to i+1 leaves with ``out_slopes[i]`` and arrives
    with ``in_slopes[i+1]``; in u the tangents are the slopes times the
    segment's duration, and the Bezier points sit a third of them away.

    Parameters
    ----------
    times : (n,) array_like
        Key times, strictly increasing.
    values : (n,) or (n, d) array_like
        Key values or points, at least 2.
    out_slopes, in_slopes : array_like
        Slopes per unit time leaving and arriving at each key, the shape of
        ``values`` (``out_slopes[-1]`` and ``in_slopes[0]`` are unused).
    scalar : bool, optional
        Whether the spline evaluates to (...,) values; by default when
        ``values`` is (n,).

    Returns
    -------
    BezierSpline
        Knots at the key times.

    Raises
    ------
    InvalidInputError
        If the times or values are invalid.

    Examples
    --------
    >>> from animtools import curves
    >>> step = curves.hermite_spline([0, 2], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0])
    >>> step.control.tolist(), float(step.evaluate(1.0))
    ([[[0.0], [0.0], [1.0], [1.0]]], 0.5)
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


def catmull_rom(points: npt.ArrayLike, end: str = "natural", tangents: str = "standard",
                start_tangent: npt.ArrayLike | None = None,
                end_tangent: npt.ArrayLike | None = None) -> BezierSpline:
    """Uniform Catmull-Rom spline through ``points`` (Eqs. B.75, B.76), as Bezier.

    Parameters
    ----------
    points : (n,) or (n, d) array_like
        Values or points to pass through, at least 2; knots are 0, 1, ..., n-1.
    end : {'natural', 'auto', 'parabolic', 'clamped', 'closed'}, optional
        End condition: zero second derivative, Eq. B.77, the parabola
        through the first/last three points, ``start_tangent`` and
        ``end_tangent``, or a loop (the last point repeats the first).
    tangents : {'standard', 'bisector', 'relative_length'}, optional
        Interior tangents: Eq. B.75, the bisector of Fig. B.40, or the
        relative-length tangents of Eqs. B.78, B.79 (G1 rather than C1).
    start_tangent, end_tangent : float or (d,) array_like, optional
        End tangents for ``end='clamped'``.

    Returns
    -------
    BezierSpline
        One segment per pair of consecutive points.

    Raises
    ------
    InvalidInputError
        If ``points`` is invalid, ``end`` or ``tangents`` is unknown,
        'clamped' lacks a tangent, or 'closed' does not repeat its first point.
    DegenerateGeometryError
        If 'bisector' or 'relative_length' meets coincident points.

    Examples
    --------
    >>> from animtools import curves
    >>> spline = curves.catmull_rom([[0, 0], [1, 1], [2, 0], [3, 1]])
    >>> spline.knots.tolist(), spline.control.shape
    ([0.0, 1.0, 2.0, 3.0], (3, 4, 2))
    >>> spline.evaluate(1.5).tolist()
    [1.5, 0.5]
    >>> flat_ends = curves.catmull_rom([0.0, 1.0, 0.0, 1.0], end="clamped", start_tangent=0.0, end_tangent=0.0)
    >>> flat_ends.evaluate([0.0, 3.0], derivative=1).tolist()
    [0.0, 0.0]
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


def bezier_through_points(points: npt.ArrayLike, end: str = "natural") -> np.ndarray:
    """Bezier segments interpolating ``points`` (B.5.13, as corrected).

    The inner control points sit at ``b_i + (1/6)(b_{i+1} - b_{i-1})`` and
    ``b_{i+1} - (1/6)(b_{i+2} - b_i)``: with the Catmull-Rom tangent
    (1/2)(b_{i+1} - b_{i-1}) that is the curve of Eq. B.76 (the listing's
    1/3 would double the tangents).

    Parameters
    ----------
    points : (n,) or (n, d) array_like
        Values or points, at least 2.
    end : str, optional
        End condition as in :func:`catmull_rom`.

    Returns
    -------
    (n - 1, 4, d) ndarray
        Control points per segment ((n - 1, 4, 1) for values).

    Raises
    ------
    InvalidInputError
        As :func:`catmull_rom`.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> np.round(curves.bezier_through_points([0.0, 1.0, 3.0])[:, :, 0], 6).tolist()
    [[0.0, 0.25, 0.5, 1.0], [1.0, 1.5, 2.25, 3.0]]
    """
    return catmull_rom(points, end=end).control


def nonuniform_catmull_rom(points: npt.ArrayLike, alpha: float = 0.5, end: str = "natural") -> BezierSpline:
    """Catmull-Rom with knots spaced by chord length to the power ``alpha``.

    Interior tangents are those of the Barry-Goldman pyramid for these
    knots:
    ``m_i = (P_i - P_{i-1})/dt_{i-1} - (P_{i+1} - P_{i-1})/(dt_{i-1} + dt_i)
    + (P_{i+1} - P_i)/dt_i``.  The curve's parameter is the knot value.

    Parameters
    ----------
    points : (n,) or (n, d) array_like
        Values or points to pass through, at least 2.
    alpha : float, optional
        0 is uniform, 0.5 centripetal, 1 chordal.
    end : str, optional
        End condition as in :func:`catmull_rom` ('clamped' is not offered).

    Returns
    -------
    BezierSpline
        Knots at the cumulative powered chord lengths, starting at 0.

    Raises
    ------
    InvalidInputError
        If ``points`` is invalid or ``end`` unknown.
    DegenerateGeometryError
        If consecutive points coincide.

    Examples
    --------
    >>> from animtools import curves
    >>> chordal = curves.nonuniform_catmull_rom([[0, 0], [1, 0], [1, 4]], alpha=1.0)
    >>> chordal.knots.tolist(), chordal.evaluate(5.0).tolist()
    ([0.0, 1.0, 5.0], [1.0, 4.0])
    >>> curves.nonuniform_catmull_rom([[0, 0], [1, 0], [1, 4]]).knots.tolist()
    [0.0, 1.0, 3.0]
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


def blended_parabolas(points: npt.ArrayLike) -> BezierSpline:
    """Blended parabolas (B.5.8, Eqs. B.82, B.83) through evenly spaced points, as Bezier.

    Interior segments use the matrix of Eq. B.82; the first and last
    segments are the end parabolas of Eq. B.83 through the first and last
    three points (a parabola is a cubic with zero leading coefficient).

    Parameters
    ----------
    points : (n,) or (n, d) array_like
        Values or points, at least 3; knots are 0, 1, ..., n-1.

    Returns
    -------
    BezierSpline
        One segment per pair of consecutive points.

    Raises
    ------
    InvalidInputError
        If ``points`` is not finite or has fewer than 3 entries.

    Examples
    --------
    Samples of ``x^2`` come back on the parabola itself:

    >>> from animtools import curves
    >>> spline = curves.blended_parabolas([0.0, 1.0, 4.0, 9.0])
    >>> [round(float(v), 6) for v in spline.evaluate([0.5, 1.5, 2.5])]
    [0.25, 2.25, 6.25]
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


def b_spline(control_points: npt.ArrayLike) -> BezierSpline:
    """Uniform cubic B-spline of Eq. B.89 (approximating), as Bezier segments.

    Segment i uses control points i..i+3, so n points give n - 3 segments
    over knots 0..n-3.

    Parameters
    ----------
    control_points : (n,) or (n, d) array_like
        Control values or points, at least 4.

    Returns
    -------
    BezierSpline
        The curve, which passes near but in general not through the points.

    Raises
    ------
    InvalidInputError
        If the points are not finite or fewer than 4.

    Examples
    --------
    >>> from animtools import curves
    >>> spline = curves.b_spline([0.0, 0.0, 6.0, 6.0, 6.0])
    >>> spline.knots.tolist(), spline.evaluate([0.0, 1.0, 2.0]).tolist()
    ([0.0, 1.0, 2.0], [1.0, 5.0, 6.0])
    """
    control_points = _points(control_points, "control_points", minimum=4)
    scalar = control_points.ndim == 1
    control_points = control_points.reshape(control_points.shape[0], -1)
    windows = np.stack([control_points[i:i + control_points.shape[0] - 3] for i in range(4)], axis=1)
    control = to_bezier(B_SPLINE_MATRIX, windows)
    return BezierSpline(np.arange(control_points.shape[0] - 2, dtype=np.float64), control, scalar)


def fcurve_handles(spline: BezierSpline) -> tuple[np.ndarray, np.ndarray]:
    """Keyframe handles that make an F-curve play ``spline`` exactly.

    An F-curve segment is a cubic Bezier in (frame, value); with the inner
    handles a third of the way along the interval in time, frame is linear
    in the Bezier parameter, so the values follow the Bezier of the spline's
    control points exactly.  The first key's left and last key's right
    handle, outside the curve, continue its end slopes.

    Parameters
    ----------
    spline : BezierSpline
        A scalar spline, knots in frames.

    Returns
    -------
    left : (n_knots, 2) ndarray
        Each key's left handle as (frame, value).
    right : (n_knots, 2) ndarray
        Each key's right handle.

    Raises
    ------
    InvalidInputError
        If the spline is not scalar.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> left, right = curves.fcurve_handles(curves.kochanek_bartels([0, 3, 6], [0.0, 1.0, 0.0]))
    >>> np.round(right, 6).tolist()
    [[1.0, 0.5], [4.0, 1.0], [7.0, -0.5]]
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


def bezier_points(spline: BezierSpline, closed: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points and handles of a Bezier curve object that is exactly ``spline``.

    Each point gets its position and its incoming and outgoing handle, as
    Blender's and most packages' Bezier curves store them.  Segment i runs
    from point i's right handle to point i+1's left handle.  Open curves
    mirror the inner handles at the two ends; closed ones drop the repeated
    point and wrap the handles.

    Parameters
    ----------
    spline : BezierSpline
        The curve, (n, d) points.
    closed : bool, optional
        Whether the spline is a loop (last control point back at the first).

    Returns
    -------
    co : (m, d) ndarray
        Point positions; m is the number of knots, one fewer when closed.
    left : (m, d) ndarray
        Incoming handles.
    right : (m, d) ndarray
        Outgoing handles.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> co, left, right = curves.bezier_points(curves.catmull_rom([[0, 0], [3, 3], [6, 0]]))
    >>> co.tolist()
    [[0.0, 0.0], [3.0, 3.0], [6.0, 0.0]]
    >>> np.round(right, 6).tolist()
    [[1.0, 1.5], [4.0, 3.0], [7.0, -1.5]]
    """
    control = spline.control
    ends = np.concatenate([control[:, 0], control[-1:, 3]])
    right = np.concatenate([control[:, 1], 2.0 * control[-1:, 3] - control[-1:, 2]])
    left = np.concatenate([2.0 * control[:1, 0] - control[:1, 1], control[:, 2]])
    if closed:
        return ends[:-1], np.concatenate([control[-1:, 2], control[:-1, 2]]), right[:-1]
    return ends, left, right
