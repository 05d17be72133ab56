"""Kochanek-Bartels (tension, continuity, bias) splines of rotation keys.

Parent's Appendix B.5.11 gives the scalar form: the incoming (left) and
outgoing (right) tangents at a key ``P_i`` are blends of the two chords
``D_{i-1} = P_i - P_{i-1}`` and ``D_i = P_{i+1} - P_i`` (Eq. B.88, which
combines tension, Eq. B.85, continuity, Eq. B.86, and bias, Eq. B.87)::

    T^R_i = (1-t)(1+c)(1+b)/2 D_{i-1} + (1-t)(1-c)(1-b)/2 D_i    (outgoing)
    T^L_i = (1-t)(1-c)(1+b)/2 D_{i-1} + (1-t)(1+c)(1-b)/2 D_i    (incoming)

This module is the spherical analogue for unit quaternions ``(w, x, y, z)``
(Appendix B.3.4).  The chords live in the tangent space of the rotation
group, reached by the quaternion logarithm::

    D_{i-1} = log(q_{i-1}^-1 q_i),    D_i = log(q_i^-1 q_{i+1})

Both are 3-vectors in the body frame of ``q_i`` (the axis of a relative
rotation is the same in the frames of both its ends), so Eq. B.88 blends
them as it blends the scalar chords.  Each segment is a spherical cubic
Bezier curve (Eq. B.84 / B.5.10 on the sphere of quaternions) with control
quaternions ``q_i, a_i, b_{i+1}, q_{i+1}``::

    a_i     = q_i     exp( T_out_i    / 3)
    b_{i+1} = q_{i+1} exp(-T_in_{i+1} / 3)

evaluated by de Casteljau's construction (B.5.10) with slerp in place of
linear interpolation.  On a one-parameter subgroup (all keys about one axis)
slerp is linear in the angle, so the construction is exactly the scalar
Bezier/Hermite curve of the angles; elsewhere it is its natural spherical
generalisation.

Logarithm convention: ``log([cos a, sin a n]) = a n`` for a unit axis ``n``
and ``0 <= a <= pi/2`` -- half the rotation vector, since ``[cos a, sin a n]``
rotates by ``2a`` (Eq. B.57).  ``exp`` is its inverse,
``exp(v) = [cos |v|, sin |v| v/|v|]``.  Tangents, chords and
:attr:`QuaternionTCB.tangents_out` are in this half-angle convention;
angular velocities are in ordinary radians per unit time.
"""

import numpy as np
import numpy.typing as npt

from ..maths import quaternions as Q
from .._arrays import as_float_array, cross3, describe, first_index, per_key, row_blocks, unit_vectors, vector_norm
from ..errors import DegenerateGeometryError, InvalidInputError

__all__ = ["QuaternionTCB", "exp", "log"]

RULES = ("time_adjusted", "unadjusted")
END_CONDITIONS = ("chord", "closed")

# Below these arguments the closed forms lose digits to cancellation (or
# divide 0 by 0) and truncated Taylor series take over; the first omitted
# term is below 1e-15 relative at the switch-over.
_SINC_SERIES = 1e-4
_WEIGHT_DERIVATIVE_SERIES = 0.1

# Control quaternions this close (in 4-D angle) to antipodal have no
# well-conditioned great arc between them.
_ANTIPODAL_MARGIN = 1e-6

# A 'closed' key list must end where it starts, up to float32-level noise
# in keys read back from Blender.
_CLOSED_ANGLE_TOLERANCE = 1e-6

# Temporaries per sample in the de Casteljau evaluation, for cache blocking.
_NUMBERS_PER_SAMPLE = 16


def _sinc(x):
    """``sin(x)/x`` for ``x >= 0``, exact 1 at 0 and no 0/0."""
    small = x < _SINC_SERIES
    safe = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x * x / 6.0, np.sin(safe) / safe)


def exp(v: npt.ArrayLike) -> np.ndarray:
    """Unit quaternion ``exp(v) = [cos |v|, sin |v| v/|v|]`` of 3-vectors ``v``.

    Inverse of :func:`log`: ``v = a n`` (half the rotation vector) gives the
    rotation by ``2a`` about ``n`` (Eq. B.57).  ``sin |v| v/|v|`` is computed
    as ``sinc(|v|) v``, exact at ``v = 0`` and accurate for tiny ``v``.

    Parameters
    ----------
    v : (..., 3) array_like
        Log-space vectors: a unit axis times half the rotation angle.  NaN
        or inf raise InvalidInputError.

    Returns
    -------
    (..., 4) ndarray
        Unit quaternions ``(w, x, y, z)``.

    Raises
    ------
    InvalidInputError
        If ``v`` is not (..., 3) or not finite.

    Examples
    --------
    Half the rotation vector of a quarter turn about z, back to its quaternion:

    >>> import numpy as np
    >>> from animtools import curves
    >>> q = curves.exp([0.0, 0.0, np.pi / 4])
    >>> np.round(q, 6).tolist()
    [0.707107, 0.0, 0.0, 0.707107]
    """
    v = as_float_array(v, "v", trailing=(3,))
    angle = vector_norm(v)[..., None]
    return np.concatenate((np.cos(angle), _sinc(angle) * v), axis=-1)


def log(q: npt.ArrayLike) -> np.ndarray:
    """Logarithm ``a n`` of the rotation ``q = [cos a, sin a n]``, shape (..., 3).

    ``q`` is normalised first and replaced by ``-q`` when its scalar part is
    negative, the same rotation (Eq. B.58); so the result is the principal
    logarithm, ``0 <= a <= pi/2``, and twice it is the rotation vector with
    angle in ``[0, pi]``.  ``a = atan2(|v|, w)`` and the result is
    ``v / sinc(a)``, accurate near zero angle where ``acos(w)`` is not.  At
    ``w = 0`` (a half turn) the sign of ``v`` is kept as given.

    Parameters
    ----------
    q : (..., 4) array_like
        Quaternions ``(w, x, y, z)``, any non-zero length.

    Returns
    -------
    (..., 3) ndarray
        Half the rotation vector of each quaternion.

    Raises
    ------
    InvalidInputError
        If ``q`` is not (..., 4) or not finite.
    DegenerateGeometryError
        If a quaternion is zero.

    Examples
    --------
    The sign of the quaternion does not matter: ``q`` and ``-q`` are the
    same quarter turn about z.

    >>> import numpy as np
    >>> from animtools import curves
    >>> half = np.sqrt(0.5)
    >>> v = curves.log([[half, 0.0, 0.0, half], [-half, 0.0, 0.0, -half]])
    >>> np.round(v[:, 2] / np.pi, 6).tolist()
    [0.25, 0.25]
    """
    q = unit_vectors(as_float_array(q, "q", trailing=(4,)), "q")
    return _log_unit(Q.hemisphere_of(q, Q.IDENTITY))


def _log_unit(q):
    """Logarithm of unit quaternions already having ``w >= 0``."""
    v = q[..., 1:]
    angle = np.arctan2(np.sqrt(np.sum(v * v, axis=-1)), q[..., 0])
    return v / _sinc(angle)[..., None]


def _vector_of_product_with_conjugate(a, b):
    """Vector part of ``a conj(b)`` (Eq. B.45 with Eq. B.50 written out)."""
    aw, av = a[..., :1], a[..., 1:]
    bw, bv = b[..., :1], b[..., 1:]
    return bw * av - aw * bv - cross3(av, bv)


def _vector_of_conjugate_product(a, b):
    """Vector part of ``conj(a) b`` (Eq. B.45 with Eq. B.50 written out)."""
    aw, av = a[..., :1], a[..., 1:]
    bw, bv = b[..., :1], b[..., 1:]
    return aw * bv - bw * av - cross3(av, bv)


def _arc_angle(p, q, axis=-1):
    """4-D angle between unit quaternions, accurate near 0 and pi."""
    apart = np.sqrt(np.sum((p - q) ** 2, axis=axis))
    together = np.sqrt(np.sum((p + q) ** 2, axis=axis))
    return 2.0 * np.arctan2(apart, together)


# Slerp weights and their derivatives.  slerp(p, q, u) = f(1-u, w) p + f(u, w) q
# with f(u, w) = sin(u w)/sin(w) and w the arc angle.  Flooring w at a tiny
# angle turns the 0/0 of coincident points into the limit f = u (sin x == x
# there) without a branch; the weights' error from the floor is O(w^2).
_TINY_ANGLE = 1e-150


def _weight_dw_over_w(u, w, f):
    """(d f/d w) / w for ``f = f(u, w)``: even and smooth in w, no 0/0 at 0.

    The closed form subtracts two terms of size u w to get one of size
    u (1 - u^2) w^3 / 3, so below w = 0.1 the series of
    ln f = ln u - ln sinc w + ln sinc(u w) takes over; its first omitted
    term is below 1e-15 relative there.
    """
    small = w < _WEIGHT_DERIVATIVE_SERIES
    ws = np.where(small, 1.0, w)
    sin_w = np.sin(ws)
    exact = (u * np.cos(u * ws) * sin_w - np.sin(u * ws) * np.cos(ws)) / (ws * sin_w * sin_w)
    u2, w2 = u * u, w * w
    # d ln f / d w / w = sum_k 2k c_k (1 - u^2k) w^(2k-2), c_k the moduli of
    # the ln sinc coefficients (1/6, 1/180, 1/2835, 1/37800, 1/467775).
    total, power_u, power_w = 0.0, 1.0, 1.0
    for coefficient in (1.0 / 3.0, 1.0 / 45.0, 2.0 / 945.0, 1.0 / 4725.0, 2.0 / 93555.0):
        power_u = power_u * u2
        total = total + coefficient * (1.0 - power_u) * power_w
        power_w = power_w * w2
    return np.where(small, f * total, exact)


def _slerp_level(p, q, u, v, derivative, w=None, inv_sin=None, dp=None, dq=None):
    """One de Casteljau level: slerp(p, q, u) along the arc p to q, unflipped.

    Component-major layout so that every operation runs over long
    contiguous rows: ``p, q`` (k, 4, m) hold k pairs of quaternions for m
    samples, ``u`` and ``v = 1 - u`` are (m,).  ``w`` and ``inv_sin`` (k, m)
    are the arc angles and ``1/sin w`` when the points are fixed (first
    level).  With ``derivative`` the u-derivative of the result is returned
    too, by the chain rule through the weights and, when ``dp, dq`` (the
    points' own u-derivatives) are given, through the arc angle:
    ``w w' = -(p.q)' w / sin w``.
    """
    if w is None:
        w = np.maximum(_arc_angle(p, q, axis=1), _TINY_ANGLE)
        inv_sin = 1.0 / np.sin(w)
    fa = np.sin(v * w) * inv_sin
    fb = np.sin(u * w) * inv_sin
    r = fa[:, None] * p + fb[:, None] * q
    if not derivative:
        return r, None
    w_over_sin = w * inv_sin
    da = -np.cos(v * w) * w_over_sin
    db = np.cos(u * w) * w_over_sin
    if dp is None:
        return r, da[:, None] * p + db[:, None] * q
    w_dw = -(np.sum(dp * q, axis=1) + np.sum(p * dq, axis=1)) * w_over_sin
    da = da + _weight_dw_over_w(v, w, fa) * w_dw
    db = db + _weight_dw_over_w(u, w, fb) * w_dw
    dr = da[:, None] * p + fa[:, None] * dp + db[:, None] * q + fb[:, None] * dq
    return r, dr


def _read_only(array):
    array = np.array(array, dtype=np.float64)
    array.setflags(write=False)
    return array


def _check_choice(name, value, choices):
    if value not in choices:
        raise InvalidInputError(f"{name} must be one of {choices}, got {describe(value)}")


def _strictly_increasing_times(times):
    """Key times (n,) with ``n >= 2`` and their intervals (n-1,), all positive."""
    times = as_float_array(times, "times")
    if times.ndim != 1:
        raise InvalidInputError(f"times must be one-dimensional, got shape {times.shape}")
    n = times.size
    if n < 2:
        raise InvalidInputError(f"a spline needs at least 2 keys, got {n}")
    intervals = np.diff(times)
    not_increasing = intervals <= 0.0
    if np.any(not_increasing):
        i = first_index(not_increasing)[0]
        raise InvalidInputError(
            f"times must be strictly increasing (times[{i + 1}] = {describe(times[i + 1])} "
            f"after times[{i}] = {describe(times[i])})"
        )
    return times, intervals


def _unit_keys(quaternions, n):
    """The n key quaternions normalised, as a fresh (n, 4) array."""
    keys = as_float_array(quaternions, "quaternions", trailing=(4,))
    if keys.shape != (n, 4):
        raise InvalidInputError(
            f"quaternions must have shape ({n}, 4) to match times, got shape {keys.shape}"
        )
    return unit_vectors(keys, "quaternions")


def _chain_shortest_arcs(keys):
    """Negate keys in place so each lies in the hemisphere of the one before (Eq. B.58)."""
    # Flip signs cumulatively: once a key is negated, the next one must be
    # compared with the negated key.
    dots = np.sum(keys[:-1] * keys[1:], axis=-1)
    signs = np.cumprod(np.where(dots < 0.0, -1.0, 1.0))
    keys[1:] *= signs[:, None]
    return keys


def _close_loop(keys, parameters):
    """Check that a closed key list ends where it starts; the last key takes the first's parameters."""
    n = keys.shape[0]
    if n < 3:
        raise InvalidInputError(
            f"end='closed' needs at least 3 keys (the last repeating the first), got {n}")
    if Q.angle_between(keys[0], keys[-1]) > _CLOSED_ANGLE_TOLERANCE:
        raise InvalidInputError(
            "end='closed' needs the last key to be the same rotation as the first "
            f"(they differ by {describe(float(Q.angle_between(keys[0], keys[-1])))} rad)"
        )
    # The last key is the first one again, as in the scalar TCB curves.
    for array in parameters:
        array[-1] = array[0]


def _chords_around_keys(chords, intervals, end):
    """Chords ``D_{i-1}, D_i`` and intervals ``N_{i-1}, N_i`` on either side of every key.

    The end keys lack one neighbour: 'chord' repeats their single chord,
    'closed' wraps round to the other end of the loop.
    """
    if end == "chord":
        before, after = chords[:1], chords[-1:]
        interval_before, interval_after = intervals[:1], intervals[-1:]
    else:
        before, after = chords[-1:], chords[:1]
        interval_before, interval_after = intervals[-1:], intervals[:1]
    chord_in = np.concatenate((before, chords))      # D_{i-1} at key i
    chord_out = np.concatenate((chords, after))      # D_i at key i
    n_in = np.concatenate((interval_before, intervals))
    n_out = np.concatenate((intervals, interval_after))
    return chord_in, chord_out, n_in, n_out


def _segment_tangents(keys, intervals, parameters, rule, end):
    """Log-space tangents ``T_out_i`` leaving and ``T_in_{i+1}`` reaching each segment (Eq. B.88)."""
    chords = _log_unit(Q.multiply(Q.conjugate(keys[:-1]), keys[1:]))  # (n-1, 3)
    chord_in, chord_out, n_in, n_out = _chords_around_keys(chords, intervals, end)
    t, c, b = (array[:, None] for array in parameters)
    right = (1 - t) * (1 + c) * (1 + b) / 2 * chord_in + (1 - t) * (1 - c) * (1 - b) / 2 * chord_out
    left = (1 - t) * (1 - c) * (1 + b) / 2 * chord_in + (1 - t) * (1 + c) * (1 - b) / 2 * chord_out
    if rule == "time_adjusted":
        right = right * (2 * n_out / (n_in + n_out))[:, None]
        left = left * (2 * n_in / (n_in + n_out))[:, None]
    if end == "chord":
        # Tension, continuity and bias shape the corner between two
        # chords; an end key has no corner, so it keeps the bare chord.
        right[0], left[-1] = chords[0], chords[-1]
    return right[:-1], left[1:]


def _bezier_control_quaternions(keys, tangents_out, tangents_in):
    """Control quaternions ``[q_i, a_i, b_{i+1}, q_{i+1}]`` (n-1, 4, 4) and their leg angles (n-1, 3)."""
    control = np.stack((
        keys[:-1],
        Q.multiply(keys[:-1], exp(tangents_out / 3.0)),
        Q.multiply(keys[1:], exp(-tangents_in / 3.0)),
        keys[1:],
    ), axis=1)
    leg_angles = _arc_angle(control[:, :-1], control[:, 1:])
    # A leg of pi has no arc; a third of a tangent beyond pi wraps round
    # the sphere, and the arc to it would leave the key the other way.
    too_long = np.any(leg_angles > np.pi - _ANTIPODAL_MARGIN, axis=-1)
    too_long |= np.maximum(vector_norm(tangents_out), vector_norm(tangents_in)) / 3.0 > np.pi - _ANTIPODAL_MARGIN
    if np.any(too_long):
        raise DegenerateGeometryError(
            "tangents are too long: Bezier control quaternions of segment "
            f"{first_index(too_long)[0]} are (nearly) antipodal or wrap round the sphere; "
            "lower the magnitudes of tension, continuity or bias"
        )
    return control, leg_angles


class QuaternionTCB:
    """Kochanek-Bartels spline through rotation keys (Eq. B.88 on quaternions).

    The tension, continuity and bias of Eqs. B.85-B.87 shape tangents in
    the log space of the keys; each segment is a spherical cubic Bezier
    curve evaluated by de Casteljau's construction (B.5.10) with slerp.
    Calling the spline is :meth:`evaluate`.

    Parameters
    ----------
    times : (n,) array_like
        Key times, strictly increasing, ``n >= 2``.
    quaternions : (n, 4) array_like
        Key rotations ``(w, x, y, z)``, normalised on input (any non-zero
        multiple is the same rotation).
    tension, continuity, bias : float or (n,) array_like, optional
        ``t``, ``c`` and ``b`` of Eq. B.88 (the tension of Eq. B.85,
        continuity of Eq. B.86 and bias of Eq. B.87 combined), one for all
        keys or one per key, each in ``[-1, 1]``.  All zero by default.
    rule : {'time_adjusted', 'unadjusted'}, optional
        Whether tangents are adjusted for unevenly spaced keys (see Notes).
    end : {'chord', 'closed'}, optional
        What the end keys use for their missing neighbour (see Notes).

    Raises
    ------
    InvalidInputError
        If an argument has the wrong shape, is not finite, lies outside its
        range, or ``rule`` or ``end`` is unknown; if times do not increase;
        if ``end='closed'`` has fewer than 3 keys or a last key that is not
        the first rotation again.
    DegenerateGeometryError
        If a quaternion is zero, or the tangents are so long that the
        Bezier construction breaks down (see Notes).

    See Also
    --------
    kochanek_bartels : the same spline for values and points.

    Notes
    -----
    Shortest arcs: each key is first replaced by ``q`` or ``-q`` (Eq. B.58),
    whichever lies in the hemisphere of the previous (replaced) key, so every
    segment turns by at most pi and the chords ``D_i = log(q_i^-1 q_{i+1})``
    have length at most pi/2.  The curve follows this chain and is continuous
    as a path of quaternions: it never jumps from ``q`` to ``-q``.  The first
    key keeps the sign it was given; :attr:`keys` holds the chain.

    Tangents (log space, per unit of the segment parameter ``u``): ``T^R_i``
    and ``T^L_i`` from Eq. B.88 on the chords.  With
    ``N_{i-1} = t_i - t_{i-1}`` and ``N_i = t_{i+1} - t_i``:

    * ``rule='time_adjusted'`` (default, Kochanek and Bartels' adjustment for
      unevenly spaced keys): segment ``i`` starts with
      ``T_out_i = T^R_i 2 N_i / (N_{i-1} + N_i)`` and segment ``i-1`` ends with
      ``T_in_i = T^L_i 2 N_{i-1} / (N_{i-1} + N_i)``.  With ``c = 0`` the
      angular velocity is then continuous at the key whatever the spacing.
    * ``rule='unadjusted'``: ``T_out_i = T^R_i`` and ``T_in_i = T^L_i``.

    End keys lack one chord:

    * ``end='chord'`` (default): the end tangent is the single chord,
      ``T_out_0 = D_0`` and ``T_in_{n-1} = D_{n-2}`` (what Eq. B.88 gives at
      default parameters if the missing neighbour mirrors the existing one).
      Tension, continuity and bias need a neighbour on both sides, so the
      two end keys ignore theirs, as :func:`kochanek_bartels` does.  (The
      scalar curves' 'natural' end, a zero second derivative, has no simple
      spherical analogue and is not offered here.)
    * ``end='closed'``: cyclic keys, at least 3.  The last key must be the
      same rotation as the first (within 1e-6 rad; its sign does not
      matter) and is the first key again: it takes the first key's tension,
      continuity and bias, its own are ignored (as in
      :func:`kochanek_bartels`).  Neighbours wrap: key 0 uses ``D_{n-2}``
      and ``N_{n-2}`` as its incoming chord and interval, key ``n-1`` uses
      ``D_0`` and ``N_0``, so start and end join like an interior key.
      Times outside the key range still clamp (no wrapping).

    Segment ``i`` (``t_i <= t <= t_{i+1}``) is the spherical cubic Bezier
    curve of :attr:`control_points` ``[q_i, a_i, b_{i+1}, q_{i+1}]``, with
    ``a_i = q_i exp(T_out_i/3)`` and ``b_{i+1} = q_{i+1} exp(-T_in_{i+1}/3)``,
    evaluated at ``u = (t - t_i)/(t_{i+1} - t_i)`` by de Casteljau's
    construction (B.5.10) with three levels of slerp, each along the shorter
    great arc between the two points it joins (no hemisphere flip: the
    control polygon is followed as built).  Since ``d/du`` at ``u = 0`` of
    the construction is ``q_i T_out_i``, the curve leaves ``q_i`` with body
    angular velocity ``2 T_out_i / N_i`` and reaches ``q_{i+1}`` with
    ``2 T_in_{i+1} / N_i``.

    Tangents so long that two consecutive control quaternions are (nearly)
    antipodal, or that a third of a tangent exceeds pi (so that
    ``exp(T/3)`` wraps round and the arc would leave the key backwards),
    raise :class:`DegenerateGeometryError`; this needs segments turning by
    around a half turn or more combined with tension near -1 or extreme
    continuity/bias.

    Examples
    --------
    Keys a quarter turn apart about z: with default parameters the spline
    turns at a steady rate, so half way to the second key it has turned by
    45 degrees, at pi/2 radians per unit time.

    >>> import numpy as np
    >>> from animtools import curves
    >>> half = np.sqrt(0.5)
    >>> keys = [[1.0, 0.0, 0.0, 0.0], [half, 0.0, 0.0, half], [0.0, 0.0, 0.0, 1.0]]
    >>> spline = curves.QuaternionTCB([0.0, 1.0, 2.0], keys)
    >>> q = spline(0.5)
    >>> round(float(np.degrees(2.0 * np.arctan2(q[3], q[0]))), 6)
    45.0
    >>> round(float(spline.angular_velocity(1.5)[2] / np.pi), 6)
    0.5
    """

    def __init__(self, times: npt.ArrayLike, quaternions: npt.ArrayLike, tension: npt.ArrayLike = 0.0,
                 continuity: npt.ArrayLike = 0.0, bias: npt.ArrayLike = 0.0,
                 rule: str = "time_adjusted", end: str = "chord") -> None:
        _check_choice("rule", rule, RULES)
        _check_choice("end", end, END_CONDITIONS)
        times, intervals = _strictly_increasing_times(times)
        keys = _unit_keys(quaternions, times.size)
        parameters = [per_key(value, times.size, name, -1.0, 1.0) for value, name in
                      ((tension, "tension"), (continuity, "continuity"), (bias, "bias"))]
        keys = _chain_shortest_arcs(keys)
        if end == "closed":
            _close_loop(keys, parameters)
        tangents_out, tangents_in = _segment_tangents(keys, intervals, parameters, rule, end)
        control, leg_angles = _bezier_control_quaternions(keys, tangents_out, tangents_in)

        self._times = _read_only(times)
        self._intervals = _read_only(intervals)
        self._keys = _read_only(keys)
        self._tension, self._continuity, self._bias = (_read_only(a) for a in parameters)
        self._tangents_out = _read_only(tangents_out)
        self._tangents_in = _read_only(tangents_in)
        self._control = _read_only(control)
        # Component-major copies for _casteljau, with the leg angles floored
        # as _slerp_level expects.
        floored = np.maximum(leg_angles, _TINY_ANGLE)
        self._control_by_component = _read_only(control.transpose(1, 2, 0))
        self._leg_angles_by_leg = _read_only(floored.T)
        self._leg_inv_sin_by_leg = _read_only(1.0 / np.sin(floored.T))
        self._rule = rule
        self._end = end

    # --- read-only views ---------------------------------------------------

    times = property(lambda self: self._times, doc="Key times (n,).")
    keys = property(lambda self: self._keys,
                    doc="Unit key quaternions (n, 4) after the shortest-arc sign chaining.")
    tension = property(lambda self: self._tension, doc="Per-key tension (n,) as used (closed: the last is the first's).")
    continuity = property(lambda self: self._continuity, doc="Per-key continuity (n,) as used.")
    bias = property(lambda self: self._bias, doc="Per-key bias (n,) as used.")
    rule = property(lambda self: self._rule, doc="'time_adjusted' or 'unadjusted'.")
    end = property(lambda self: self._end, doc="'chord' or 'closed'.")
    control_points = property(
        lambda self: self._control,
        doc="Bezier control quaternions (n-1, 4, 4): ``[q_i, a_i, b_{i+1}, q_{i+1}]`` per segment.")
    tangents_out = property(
        lambda self: self._tangents_out,
        doc="Log-space tangent ``T_out_i`` (n-1, 3) leaving key i, body frame, per unit u.")
    tangents_in = property(
        lambda self: self._tangents_in,
        doc="Log-space tangent ``T_in_{i+1}`` (n-1, 3) arriving at key i+1, body frame, per unit u.")

    # --- evaluation ----------------------------------------------------------

    def _locate(self, t):
        segment = np.clip(np.searchsorted(self._times, t, side="right") - 1, 0, self._times.size - 2)
        u = np.clip((t - self._times[segment]) / self._intervals[segment], 0.0, 1.0)
        return segment, u

    def _casteljau(self, segment, u, derivative):
        """Points (m, 4) and, with ``derivative``, their u-derivatives (m, 4)."""
        # np.take, not fancy indexing: indexing the last axis returns a
        # non-contiguous array, and every later pass over it would be strided.
        control = np.take(self._control_by_component, segment, axis=2)   # (4, 4, m)
        w = np.take(self._leg_angles_by_leg, segment, axis=1)             # (3, m)
        inv_sin = np.take(self._leg_inv_sin_by_leg, segment, axis=1)
        v = 1.0 - u
        r, dr = _slerp_level(control[:-1], control[1:], u, v, derivative, w=w, inv_sin=inv_sin)
        for _ in range(2):
            r, dr = _slerp_level(r[:-1], r[1:], u, v, derivative,
                                 dp=None if dr is None else dr[:-1], dq=None if dr is None else dr[1:])
        r = r[0].T
        # Each slerp is unit only up to rounding; renormalising keeps callers
        # from accumulating drift.
        r = r / np.sqrt(np.sum(r * r, axis=-1, keepdims=True))
        return r, None if dr is None else dr[0].T

    def _blocks(self, t, width, compute):
        t = as_float_array(t, "t")
        flat = t.reshape(-1)
        out = np.empty((flat.size, width))
        for block in row_blocks(flat.size, _NUMBERS_PER_SAMPLE):
            out[block] = compute(flat[block])
        return out.reshape(t.shape + (width,))

    def evaluate(self, t: npt.ArrayLike) -> np.ndarray:
        """Unit quaternions of the spline at times ``t``.

        Times before ``t_0`` or after ``t_{n-1}`` give the end keys.  At a key
        time the result is that key of :attr:`keys` (to rounding).

        Parameters
        ----------
        t : (...) array_like
            Times, any shape.

        Returns
        -------
        (..., 4) ndarray
            Unit quaternions ``(w, x, y, z)``, on the sign chain of :attr:`keys`.

        Raises
        ------
        InvalidInputError
            If ``t`` is not finite.

        Examples
        --------
        >>> import numpy as np
        >>> from animtools import curves
        >>> half = np.sqrt(0.5)
        >>> spline = curves.QuaternionTCB([0.0, 1.0], [[1.0, 0.0, 0.0, 0.0], [half, half, 0.0, 0.0]])
        >>> spline.evaluate([[0.0, 0.5], [1.0, 7.0]]).shape
        (2, 2, 4)
        >>> np.round(spline.evaluate(1.0), 6).tolist()
        [0.707107, 0.707107, 0.0, 0.0]
        """
        def compute(t):
            segment, u = self._locate(t)
            return self._casteljau(segment, u, derivative=False)[0]
        return self._blocks(t, 4, compute)

    __call__ = evaluate

    def angular_velocity(self, t: npt.ArrayLike, frame: str = "world") -> np.ndarray:
        """Angular velocity in radians per unit time, analytically.

        ``q'`` is the time derivative of the de Casteljau construction by the
        chain rule through every slerp (no finite differences).  At an
        interior key time the outgoing segment's value is returned (the
        right-hand limit), at ``t_{n-1}`` the left-hand one; outside
        ``[t_0, t_{n-1}]`` the clamped rotation is constant and the result
        is zero.

        Parameters
        ----------
        t : (...) array_like
            Times, any shape.
        frame : {'world', 'body'}, optional
            'world' gives ``2 vec(q' q^-1)`` (fixed axes), 'body' gives
            ``2 vec(q^-1 q')`` (axes of the rotating frame).

        Returns
        -------
        (..., 3) ndarray
            Angular velocity vectors: axis times radians per unit time.

        Raises
        ------
        InvalidInputError
            If ``frame`` is unknown or ``t`` is not finite.

        Examples
        --------
        A quarter turn about x in two units of time: pi/4 radians per unit
        time, about x in either frame.

        >>> import numpy as np
        >>> from animtools import curves
        >>> half = np.sqrt(0.5)
        >>> spline = curves.QuaternionTCB([0.0, 2.0], [[1.0, 0.0, 0.0, 0.0], [half, half, 0.0, 0.0]])
        >>> np.round(spline.angular_velocity([0.5, 1.5], frame="body") / np.pi, 6).tolist()
        [[0.25, 0.0, 0.0], [0.25, 0.0, 0.0]]
        """
        if frame not in ("world", "body"):
            raise InvalidInputError(f"frame must be 'world' or 'body', got {describe(frame)}")

        def compute(t):
            segment, u = self._locate(t)
            r, dr = self._casteljau(segment, u, derivative=True)
            if frame == "world":
                vector = _vector_of_product_with_conjugate(dr, r)
            else:
                vector = _vector_of_conjugate_product(r, dr)
            inside = (t >= self._times[0]) & (t <= self._times[-1])
            scale = np.where(inside, 2.0 / self._intervals[segment], 0.0)
            return vector * scale[:, None]
        return self._blocks(t, 3, compute)
