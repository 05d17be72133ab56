"""Rotation keys under the quaternion Kochanek-Bartels spline, written as per-channel cubic keys.

An F-curve editor animates a rotation one number at a time: four quaternion
components, three Euler angles, or an angle and an axis.  Each channel is a
piecewise cubic, and the rotation played back is built from the channels at
every frame (the quaternion normalised, the axis normalised, the Euler
angles composed).  The book's rotation spline (:class:`QuaternionTCB`, Eq.
B.88 on quaternions, B.3.4) is no such curve, so it is approximated: the
user's keys stay where and what they are, keys are added between them where
the cubic channels would stray from the exact rotation by more than an
angular tolerance, and every channel's value and slope at each key come from
the exact curve.

Channel values follow the rotation continuously from the user key that
starts each segment: quaternion signs, Euler angles (by ``2 pi`` and by the
second Euler solution ``(a + pi, pi - b, c + pi)``) and axis-angle pairs
(``(theta, n)`` and ``(-theta, -n)``, by ``2 pi``) are chosen nearest to
the previous value, as Blender's ``make_compatible`` does.  Where the next
user key stores the same rotation in another form (``-q`` for ``q``, an angle
``2 pi`` away), the continuous channels cannot reach it; the last key before
it then holds its value (constant interpolation) for a moment short enough
to stay within the tolerance, and the channels jump to the user's values.
"""

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe
from ..errors import DegenerateGeometryError, InvalidInputError
from ..maths import quaternions as Q
from ._quaternion_splines import QuaternionTCB
from ._tcb import segment_ease

__all__ = ["MIN_SPACING", "ROTATION_MODES", "RotationKeys", "channel_rotations", "fit_rotation_keys", "rotation_channels"]

ROTATION_MODES = ("quaternion", "axis_angle", *Q.EULER_ORDERS)

# Interior points per piece at which the played-back rotation is compared with the exact one.
_CHECKS_PER_PIECE = 9
# Pieces are split until their checked error is below this share of the
# tolerance, so that the error between the checked points (up to 1% more
# on random keys sampled 10,000 times per segment) stays within it.
_TARGET_SHARE = 0.9
# Rounds of re-expressing keys when a denser chain disagrees, before holds take over.
_REEXPRESSIONS = 32
# Blender merges keys closer than 0.01 frame (BEZT_BINARYSEARCH_THRESH), so keys are kept further apart.
MIN_SPACING = 0.02
# A continuation this close to the next user key's values is the same stored form.
_SAME_FORM = 1e-6


def _channel_count(mode):
    if mode not in ROTATION_MODES:
        raise InvalidInputError(f"mode must be one of {', '.join(ROTATION_MODES)}, got {describe(mode)}")
    return 3 if mode in Q.EULER_ORDERS else 4


def _unit_or(v, fallback):
    length = np.sqrt(np.sum(v * v, axis=-1, keepdims=True))
    return np.where(length > 0.0, v / np.where(length > 0.0, length, 1.0), fallback)


def channel_rotations(values: npt.ArrayLike, mode: str) -> np.ndarray:
    """The rotations channel values stand for, as Blender plays them back.

    Quaternion channels are normalised; axis-angle channels ``(angle, x, y,
    z)`` rotate by ``angle`` about the normalised axis (Eq. B.57); Euler
    channels rotate about fixed axes in the mode's order
    (:func:`~animtools.maths.quaternions.from_euler`).  A zero quaternion or
    axis plays back as no rotation, as in Blender.

    Parameters
    ----------
    values : (..., 3) or (..., 4) array_like
        Channel values: 4 for ``'quaternion'`` (w, x, y, z) and
        ``'axis_angle'`` (angle, x, y, z), 3 for an Euler order: the angles
        about x, y and z in that order whatever the order of rotation, as
        Blender's ``rotation_euler`` holds them.
    mode : {'quaternion', 'axis_angle', 'xyz', 'xzy', 'yxz', 'yzx', 'zxy', 'zyx'}
        The rotation mode (Blender's ``rotation_mode`` in lower case).

    Returns
    -------
    (..., 4) ndarray
        Unit quaternions ``(w, x, y, z)``.

    Raises
    ------
    InvalidInputError
        If ``mode`` is unknown, the last axis does not match it, or a value
        is not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> np.round(curves.channel_rotations([np.pi, 0.0, 0.0, 2.0], "axis_angle"), 6).tolist()
    [0.0, 0.0, 0.0, 1.0]
    >>> curves.channel_rotations([2.0, 0.0, 0.0, 0.0], "quaternion").tolist()
    [1.0, 0.0, 0.0, 0.0]
    """
    width = _channel_count(mode)
    values = as_float_array(values, "values", trailing=(width,))
    if mode == "quaternion":
        return _unit_or(values, Q.IDENTITY)
    if mode == "axis_angle":
        axis = values[..., 1:]
        length = np.sqrt(np.sum(axis * axis, axis=-1, keepdims=True))
        half = 0.5 * values[..., :1]
        turned = np.concatenate((np.cos(half), np.sin(half) * axis / np.where(length > 0.0, length, 1.0)), axis=-1)
        return np.where(length > 0.0, turned, Q.IDENTITY)
    return Q.from_euler(values[..., _sequence(mode)], mode)


def _sequence(mode):
    """Channel indices in the order the Euler rotations apply: channels are by axis (x, y, z), as in Blender."""
    return ["xyz".index(axis) for axis in mode]


def _by_axis(sequence_angles, mode):
    channels = np.empty_like(sequence_angles)
    channels[..., _sequence(mode)] = sequence_angles
    return channels


def _second_euler(channels, mode):
    """The other Euler solution of the same rotation: first and last applied angles + pi, the middle pi - b."""
    angles = channels[..., _sequence(mode)]
    other = angles + np.array([np.pi, 0.0, np.pi])
    other[..., 1] = np.pi - angles[..., 1]
    return _by_axis(other, mode)


def _wrap_towards(angles, reference):
    """``angles`` moved by whole turns to lie within half a turn of ``reference``."""
    return angles + 2.0 * np.pi * np.round((reference - angles) / (2.0 * np.pi))


def _compatible(q, mode, reference, scale):
    """Channel values of unit quaternions ``q`` nearest ``reference`` values, magnitudes ``scale``."""
    if mode == "quaternion":
        sign = np.where(np.sum(q * reference, axis=-1, keepdims=True) < 0.0, -1.0, 1.0)
        return sign * q * scale[..., None]
    if mode == "axis_angle":
        # Blender's default axis-angle rotation is about y.
        reference_axis = _unit_or(reference[..., 1:], np.array([0.0, 1.0, 0.0]))
        vector = q[..., 1:]
        length = np.sqrt(np.sum(vector * vector, axis=-1))
        angle = 2.0 * np.arctan2(length, q[..., 0])
        axis = np.where(length[..., None] > 1e-12, vector / np.maximum(length, 1e-300)[..., None], reference_axis)
        flip = np.sum(axis * reference_axis, axis=-1) < 0.0
        angle = np.where(flip, -angle, angle)
        axis = np.where(flip[..., None], -axis, axis)
        angle = _wrap_towards(angle, reference[..., 0])
        return np.concatenate((angle[..., None], axis * scale[..., None]), axis=-1)
    first = _by_axis(Q.to_euler(q, mode), mode)
    second = _second_euler(first, mode)
    first, second = _wrap_towards(first, reference), _wrap_towards(second, reference)
    nearer_second = np.sum(np.abs(second - reference), axis=-1) < np.sum(np.abs(first - reference), axis=-1)
    return np.where(nearer_second[..., None], second, first)


def rotation_channels(q: npt.ArrayLike, mode: str, reference: npt.ArrayLike) -> np.ndarray:
    """Channel values in ``mode`` of rotations ``q``, each the form nearest its ``reference``.

    The inverse of :func:`channel_rotations` that keeps animation continuous
    (Blender's ``make_compatible``): of the quaternions ``q`` and ``-q``, of
    the two Euler solutions and every angle plus whole turns, of
    ``(theta, n)`` and ``(-theta, -n)``, the one nearest the reference
    values.  Quaternions and axes take the length of the reference's.

    Parameters
    ----------
    q : (..., 4) array_like
        Non-zero quaternions ``(w, x, y, z)``, normalised first.
    mode : {'quaternion', 'axis_angle', 'xyz', 'xzy', 'yxz', 'yzx', 'zxy', 'zyx'}
        The rotation mode.
    reference : (..., 3) or (..., 4) array_like
        Channel values to stay near (for instance the previous frame's),
        broadcasting against ``q``.

    Returns
    -------
    (..., 3) or (..., 4) ndarray
        Channel values.

    Raises
    ------
    InvalidInputError
        If ``mode`` is unknown, a shape does not match, or a value is not
        finite.
    DegenerateGeometryError
        If a quaternion is zero.

    Examples
    --------
    A quarter turn about z, near an Euler reference a full turn away:

    >>> import numpy as np
    >>> from animtools import curves
    >>> from animtools.maths import quaternions
    >>> q = quaternions.from_axis_angle([0, 0, 1], np.pi / 2)
    >>> angles = curves.rotation_channels(q, "xyz", [0.0, 0.0, 2 * np.pi])
    >>> np.round(np.degrees(angles), 6).tolist()
    [0.0, 0.0, 450.0]
    >>> np.round(curves.rotation_channels(q, "quaternion", [0.0, 0.0, 0.0, -2.0]), 6).tolist()
    [-1.414214, -0.0, -0.0, -1.414214]
    """
    width = _channel_count(mode)
    q = Q.normalize(q)
    reference = as_float_array(reference, "reference", trailing=(width,))
    shape = np.broadcast_shapes(q.shape[:-1], reference.shape[:-1])
    q = np.broadcast_to(q, shape + (4,))
    reference = np.broadcast_to(reference, shape + (width,))
    if mode == "quaternion":
        scale = np.sqrt(np.sum(reference * reference, axis=-1))
    elif mode == "axis_angle":
        scale = np.sqrt(np.sum(reference[..., 1:] * reference[..., 1:], axis=-1))
    else:
        scale = np.ones(q.shape[:-1])
    return _compatible(q, mode, reference, np.where(scale > 0.0, scale, 1.0))


class RotationKeys(NamedTuple):
    """Per-channel cubic keys that play back a quaternion TCB spline within a tolerance.

    One row per key, shared by every channel: the user's keys and the keys
    added between them, in frame order.  A key's handles are Blender's: the
    segment from key ``k`` to ``k + 1`` is the cubic Bezier curve through
    ``(frames[k], values[k])``, ``(right_frames[k], right_values[k])``,
    ``(left_frames[k+1], left_values[k+1])``, ``(frames[k+1], values[k+1])``,
    or, where ``holds[k]``, the constant ``values[k]``.

    Attributes
    ----------
    frames : (m,) ndarray
        Key frames, increasing, each exact in float32.
    values : (m, c) ndarray
        Channel values (``c`` is 4 for quaternions and axis-angle, 3 for
        Euler angles); the user's keys keep theirs exactly, unless
        re-expressed in the continuous form (see ``keep_forms``).
    left_frames, right_frames : (m,) ndarray
        Frames of each key's incoming and outgoing handle, a third of the
        way to the neighbouring key.
    left_values, right_values : (m, c) ndarray
        Channel values of the handles.
    is_user : (m,) ndarray of bool
        True for the user's keys, False for the added ones.
    holds : (m,) ndarray of bool
        True where the key holds its value until the next (constant
        interpolation): just before a user key storing its rotation in a
        form the channels cannot reach continuously.
    max_error : float
        Largest angle, in radians, between the rotation the keys play back
        (in float32, as an F-curve stores them) and the exact spline, over
        the points checked.
    spline : QuaternionTCB
        The exact rotation spline through the user's keys (before ease).
    exact : callable
        The exact eased rotation: frames ``(...)`` to unit quaternions
        ``(..., 4)``, what the keys approximate.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> keys = curves.fit_rotation_keys([1, 11, 21], np.radians([[0, 0, 0], [0, 0, 90], [90, 0, 90]]), "xyz")
    >>> bool(keys.max_error <= np.radians(0.01)), int(keys.is_user.sum())
    (True, 3)
    >>> np.round(np.degrees(2 * np.arccos(keys.exact(11.0)[0])), 6).tolist()
    90.0
    """

    frames: np.ndarray
    values: np.ndarray
    left_frames: np.ndarray
    left_values: np.ndarray
    right_frames: np.ndarray
    right_values: np.ndarray
    is_user: np.ndarray
    holds: np.ndarray
    max_error: float
    spline: QuaternionTCB
    exact: Callable[[npt.ArrayLike], np.ndarray]


def _float32(x):
    return np.asarray(x, dtype=np.float32).astype(np.float64)


class _Rotation:
    """The exact eased rotation curve, the user's keys and their stored forms."""

    def __init__(self, times, values, mode, tension, continuity, bias, ease_to, ease_from, rule):
        self.mode = mode
        self.times = times
        self.intervals = np.diff(times)
        self.user = values
        self.spline = QuaternionTCB(times, channel_rotations(values, mode), tension, continuity, bias,
                                    rule=rule, end="chord")
        self.ease_from, self.ease_to = ease_from[:-1], ease_to[1:]
        if mode == "quaternion":
            scale = np.linalg.norm(values, axis=-1)
        elif mode == "axis_angle":
            scale = np.linalg.norm(values[:, 1:], axis=-1)
        else:
            scale = np.ones(len(times))
        self.scale = scale

    def segment_of(self, t):
        return np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.times) - 2)

    def exact(self, t, segment):
        """Unit quaternions at ``t`` on ``segment``, retimed by its ease (Eq. B.88 on quaternions, then ease)."""
        u = np.clip((t - self.times[segment]) / self.intervals[segment], 0.0, 1.0)
        s, _ = segment_ease(u, self.ease_from[segment], self.ease_to[segment])
        return self.spline.evaluate(self.times[segment] + s * self.intervals[segment])

    def __call__(self, t):
        t = np.asarray(t, dtype=np.float64)
        return self.exact(t, self.segment_of(t))

    def scale_at(self, t, segment):
        u = np.clip((t - self.times[segment]) / self.intervals[segment], 0.0, 1.0)
        return (1.0 - u) * self.scale[segment] + u * self.scale[segment + 1]

    def channels(self, t, segment, reference):
        return _compatible(self.exact(t, segment), self.mode, reference, self.scale_at(t, segment))


def _chain(rotation, t, segment):
    """Channel values at points ``t``, continuous from each segment's first key.

    The compatibility step is a chain from point to point, so the chain runs
    along each segment's points in frame order: a Python loop over
    positions, each step vectorised over the segments that have a point
    there.
    """
    order = np.lexsort((t, segment))
    t, segment = t[order], segment[order]
    q = rotation.exact(t, segment)
    scale = rotation.scale_at(t, segment)
    counts = np.bincount(segment, minlength=len(rotation.intervals))
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    longest_first = np.argsort(-counts, kind="stable")
    previous = rotation.user[:-1].copy()
    chained = np.empty((len(t), rotation.user.shape[1]))
    for column in range(int(counts.max()) if len(t) else 0):
        rows = longest_first[: np.count_nonzero(counts > column)]
        index = starts[rows] + column
        previous[rows] = chained[index] = _compatible(q[index], rotation.mode, previous[rows], scale[index])
    out = np.empty_like(chained)
    out[order] = chained
    return out


def _slopes(rotation, frames, references, segment, width, side):
    """One-sided d(channel)/d(frame) at ``frames`` on ``segment`` (three-point differences)."""
    h = width * 1e-3 * side
    f0 = rotation.channels(frames, segment, references)
    f1 = rotation.channels(frames + h, segment, f0)
    f2 = rotation.channels(frames + 2.0 * h, segment, f1)
    return (-3.0 * f0 + 4.0 * f1 - f2) / (2.0 * h)[:, None]


def _keys(rotation, frames, is_user, holds):
    """The keys (a :class:`RotationKeys` without error) for knots at ``frames``."""
    count = len(frames)
    segment = rotation.segment_of(frames)
    # Pieces run from knot k to k+1 and belong to the segment of their middle.
    piece_segment = rotation.segment_of(0.5 * (frames[:-1] + frames[1:]))
    widths = np.diff(frames)
    # Interior points make the chain dense enough to follow fast turns.
    inner = frames[:-1, None] + widths[:, None] * np.array([0.25, 0.5, 0.75])
    ends = rotation.times[1:]
    points = np.concatenate((frames[~is_user], inner.reshape(-1), ends))
    point_segment = np.concatenate((segment[~is_user], np.repeat(piece_segment, 3),
                                    np.arange(len(ends))))
    chained = _chain(rotation, points, point_segment)
    values = np.empty((count, rotation.user.shape[1]))
    values[is_user] = rotation.user
    values[~is_user] = chained[: np.count_nonzero(~is_user)]
    continuation = chained[-len(ends):]

    # The value each piece starts from and ends at, in its own segment's form.
    start_values = values[:-1]
    end_values = values[1:].copy()
    ends_at_user = is_user[1:]
    end_values[ends_at_user] = continuation[piece_segment[ends_at_user]]
    out_slopes = _slopes(rotation, frames[:-1], start_values, piece_segment, widths, 1.0)
    in_slopes = _slopes(rotation, frames[1:], end_values, piece_segment, widths, -1.0)
    held = holds[:-1]
    out_slopes[held] = 0.0
    in_slopes[held] = 0.0

    right_frames = np.concatenate((frames[:-1] + widths / 3.0, [frames[-1] + widths[-1] / 3.0]))
    left_frames = np.concatenate(([frames[0] - widths[0] / 3.0], frames[1:] - widths / 3.0))
    right_values = np.concatenate((values[:-1] + out_slopes * (widths / 3.0)[:, None],
                                   values[-1:] + in_slopes[-1:] * widths[-1] / 3.0))
    left_values = np.concatenate((values[:1] - out_slopes[:1] * widths[0] / 3.0,
                                  values[1:] - in_slopes * (widths / 3.0)[:, None]))
    mismatch = _differs(continuation, rotation.user[1:])
    return (frames, values, _float32(left_frames), _float32(left_values), _float32(right_frames),
            _float32(right_values)), mismatch, continuation


def _played(rotation, keys, holds, t, piece):
    """The rotation the keys play back at ``t`` inside ``piece``, modelled in float32 as Blender stores them."""
    frames, values, left_frames, left_values, right_frames, right_values = keys
    values = _float32(values)
    u = ((t - frames[piece]) / (frames[piece + 1] - frames[piece]))[:, None]
    r = 1.0 - u
    curve = (r * r * r * values[piece] + 3.0 * r * r * u * right_values[piece]
             + 3.0 * r * u * u * left_values[piece + 1] + u * u * u * values[piece + 1])
    curve = np.where(holds[piece][:, None], values[piece], curve)
    return channel_rotations(curve, rotation.mode)


def _piece_errors(rotation, keys, holds):
    frames = keys[0]
    pieces = len(frames) - 1
    u = np.arange(1, _CHECKS_PER_PIECE + 1) / (_CHECKS_PER_PIECE + 1)
    piece = np.repeat(np.arange(pieces), len(u))
    t = (frames[:-1, None] + np.diff(frames)[:, None] * u).reshape(-1)
    segment = rotation.segment_of(0.5 * (frames[piece] + frames[piece + 1]))
    error = Q.angle_between(_played(rotation, keys, holds, t, piece), rotation.exact(t, segment))
    return error.reshape(pieces, len(u)).max(axis=1)


def _ease_breakpoints(rotation):
    """Frames where a segment's ease changes phase; the curve is smooth between them."""
    total = rotation.ease_from + rotation.ease_to
    squeeze = np.where(total > 1.0, total, 1.0)
    start = rotation.times[:-1]
    found = []
    for fraction in (rotation.ease_from / squeeze, 1.0 - rotation.ease_to / squeeze):
        inside = (fraction > 1e-6) & (fraction < 1.0 - 1e-6)
        found.append(start[inside] + fraction[inside] * rotation.intervals[inside])
    return np.concatenate(found)


def _hold_frames(rotation, segments, tolerance, min_spacing):
    """Where to start holding before the user key ending each of ``segments``: within half the tolerance.

    The longest lead of the form ``N / 2^k`` over which the rotation turns
    by at most half the tolerance (ease can make the end slow or still).
    """
    end = rotation.times[segments + 1]
    leads = 0.25 * rotation.intervals[segments][:, None] * 0.5 ** np.arange(40)
    rows = np.repeat(segments, leads.shape[1])
    turned = Q.angle_between(rotation.exact((end[:, None] - leads).reshape(-1), rows),
                    rotation.exact(np.repeat(end, leads.shape[1]), rows)).reshape(leads.shape)
    within = turned <= 0.5 * tolerance
    lead = np.take_along_axis(leads, np.argmax(within, axis=1)[:, None], axis=1)[:, 0]
    return _float32(end - np.maximum(lead, min_spacing))


def _insert(frames, is_user, holds, new_frames, new_holds):
    frames = np.concatenate((frames, new_frames))
    is_user = np.concatenate((is_user, np.zeros(len(new_frames), dtype=bool)))
    holds = np.concatenate((holds, new_holds))
    order = np.argsort(frames, kind="stable")
    return frames[order], is_user[order], holds[order]


def _carry(mode, old, new, value):
    """``value`` moved by the change of form that takes ``old`` to ``new`` (two forms of one rotation).

    The compatibility step commutes with these changes (a sign, a branch,
    whole turns), so a chain started from ``new`` instead of ``old`` ends
    at the carried form of where it ended before.
    """
    if mode == "quaternion":
        return value if np.dot(old, new) >= 0.0 else -value
    turn = 2.0 * np.pi
    if mode == "axis_angle":
        flip = -1.0 if np.dot(old[1:], new[1:]) < 0.0 else 1.0
        moved = flip * value
        moved[..., 0] += turn * np.round((new[0] - flip * old[0]) / turn)
        return moved
    second = _second_euler(old, mode)
    wrapped = lambda d: np.abs(d - turn * np.round(d / turn)).sum()  # noqa: E731
    use_second = wrapped(new - second) < wrapped(new - old)
    base = second if use_second else old
    moved = _second_euler(value, mode) if use_second else value.copy()
    return moved + turn * np.round((new - base) / turn)


def _differs(a, b):
    """Rows of ``a`` and ``b`` that are not the same stored form (beyond rounding)."""
    return np.max(np.abs(a - b), axis=-1) > _SAME_FORM * (1.0 + np.max(np.abs(b), axis=-1))


def _carried(rotation, forms, continuation):
    """Keys re-expressed so that each is where the segment before it ends, chained from the first key.

    ``continuation[k]`` is where segment ``k`` ends when chained from
    ``forms[k]``.  A change of form only starts at a key the channels do
    not reach; it then applies to every later key (the chain commutes with
    it), so the loop runs once per such key, each step vectorised.
    """
    carried = forms.copy()
    starts = np.flatnonzero(_differs(continuation, forms[1:])) + 1
    for key, following in zip(starts, [*starts[1:], len(forms)]):
        target = _carry(rotation.mode, forms[key - 1], carried[key - 1], continuation[key - 1])
        carried[key:following] = _carry(rotation.mode, forms[key], target, forms[key:following])
    return carried


def _continuous_forms(rotation):
    """The user's keys re-expressed so that every channel runs on continuously from the first key.

    Each segment's continuation is found from the key's stored form (one
    vectorised chain for all segments), then carried (:func:`_carried`).
    """
    samples = rotation.times[:-1, None] + rotation.intervals[:, None] * (np.arange(1, 17) / 16.0)
    segments = np.repeat(np.arange(len(rotation.intervals)), 16)
    continuation = _chain(rotation, samples.reshape(-1), segments).reshape(len(rotation.intervals), 16, -1)[:, -1]
    forms = _carried(rotation, rotation.user, continuation)
    if rotation.mode == "axis_angle" and abs(np.sin(0.5 * forms[0, 0])) < 1e-9:
        # A first key at angle 0 is the same rotation about any axis: take the axis it leaves along,
        # or the channels would have to turn the axis round in no time.
        start = rotation.times[:1] + 1e-6 * rotation.intervals[:1]
        leaving = _chain(rotation, start, np.zeros(1, dtype=np.int64))[0]
        forms[0, 1:] = leaving[1:] / max(np.linalg.norm(leaving[1:]), 1e-300) * rotation.scale[0]
    return forms


def _check_inputs(times, values, mode):
    width = _channel_count(mode)
    times = as_float_array(times, "times")
    values = as_float_array(values, "values", trailing=(width,))
    if times.ndim != 1 or len(times) < 2:
        raise InvalidInputError(f"a rotation curve needs at least 2 keys, got {times.size}")
    if len(values) != len(times):
        raise InvalidInputError(f"values has {len(values)} keys for {len(times)} times")
    if np.any(np.diff(times) <= 0.0):
        raise InvalidInputError("times must increase strictly from key to key")
    stored = values if mode == "quaternion" else values[:, 1:] if mode == "axis_angle" else None
    if stored is not None:
        zero = np.flatnonzero(~np.any(stored != 0.0, axis=-1))
        if len(zero):
            what = "quaternion" if mode == "quaternion" else "axis"
            raise DegenerateGeometryError(
                f"the key at time {times[zero[0]]:g} has a zero {what}, which is no rotation")
    return times, values


def fit_rotation_keys(times: npt.ArrayLike, values: npt.ArrayLike, mode: str, tension: npt.ArrayLike = 0.0,
                      continuity: npt.ArrayLike = 0.0, bias: npt.ArrayLike = 0.0, ease_to: npt.ArrayLike = 0.0,
                      ease_from: npt.ArrayLike = 0.0, rule: str = "time_adjusted",
                      tolerance: float = float(np.radians(0.01)), max_inserted: int = 256,
                      min_spacing: float = MIN_SPACING, keep_forms: bool = False) -> RotationKeys:
    """Per-channel cubic keys playing back the quaternion TCB spline through rotation keys.

    The rotation keys, in any rotation mode, become quaternions and the
    quaternion Kochanek-Bartels spline (:class:`QuaternionTCB`, Eq. B.88 on
    quaternions) runs through them, each segment retimed by its keys' ease
    (:func:`segment_ease`, as the scalar curves' ease).  The result is what
    an F-curve per channel can hold: cubic Bezier keys, the user's keys with
    their values exactly, and keys added between them (halving the pieces
    that stray, and at the ease phase changes) until the rotation played
    back, in float32, stays within ``tolerance`` of the exact curve at every
    point checked (9 per piece).  Values and slopes at every key are the
    exact curve's, in the continuous form described in the module notes.

    Parameters
    ----------
    times : (n,) array_like
        Key frames, strictly increasing, ``n >= 2``.
    values : (n, 3) or (n, 4) array_like
        The user's channel values per key in ``mode``.
    mode : {'quaternion', 'axis_angle', 'xyz', 'xzy', 'yxz', 'yzx', 'zxy', 'zyx'}
        The rotation mode of the channels.
    tension, continuity, bias : float or (n,) array_like, optional
        Per-key parameters of Eq. B.88, each in [-1, 1].
    ease_to, ease_from : float or (n,) array_like, optional
        Per-key ease into and out of each key, in [0, 1].
    rule : {'time_adjusted', 'unadjusted'}, optional
        How tangents treat unevenly spaced keys (:class:`QuaternionTCB`).
    tolerance : float, optional
        Largest angle allowed, in radians (default 0.01 degree).
    max_inserted : int, optional
        Most keys added per segment; the bound achieved is reported in
        :attr:`RotationKeys.max_error` either way.
    min_spacing : float, optional
        Closest two keys may be, in frames (default :data:`MIN_SPACING`,
        0.02: Blender merges keys within 0.01 frame of each other).  Near
        a user key that needs a hold, or an axis-angle key at angle 0, the
        rotation may then turn by more than ``tolerance`` within this
        spacing; :attr:`RotationKeys.max_error` says by how much.
    keep_forms : bool, optional
        Keep every user key's stored values even where the channels cannot
        reach them continuously (a key stored as ``-q``, Euler angles a
        whole turn or the other solution away): the key before then holds
        for ``min_spacing`` and the channels jump.  By default such keys are
        re-expressed in the continuous form, the same rotation
        (:attr:`RotationKeys.values` of the user keys shows it), and every
        channel is continuous.

    Returns
    -------
    RotationKeys
        The keys, their handles and the error bound achieved.

    Raises
    ------
    InvalidInputError
        If fewer than 2 keys are given, times do not increase, a value is
        not finite or a parameter lies outside its range.
    DegenerateGeometryError
        If a quaternion (or an axis-angle axis) is zero, or the tangents are
        too long for the spherical Bezier construction.

    Examples
    --------
    Two keys a half turn apart and back: the played-back rotation stays
    within 0.01 degree of the exact spline.

    >>> import numpy as np
    >>> from animtools import curves
    >>> keys = curves.fit_rotation_keys([0, 10, 20], [[1, 0, 0, 0], [0, 0, 0, 1], [1, 0, 0, 0]], "quaternion")
    >>> bool(np.degrees(keys.max_error) <= 0.01), keys.values[keys.is_user].tolist()[1]
    (True, [0.0, 0.0, 0.0, 1.0])
    """
    times, values = _check_inputs(times, values, mode)
    ease = [np.broadcast_to(as_float_array(e, name), times.shape).copy()
            for e, name in ((ease_to, "ease_to"), (ease_from, "ease_from"))]
    for e, name in zip(ease, ("ease_to", "ease_from")):
        if np.any((e < 0.0) | (e > 1.0)):
            raise InvalidInputError(f"{name} must lie in [0, 1]")
    if not tolerance > 0.0:
        raise InvalidInputError(f"tolerance must be positive, got {tolerance:g}")
    rotation = _Rotation(times, values, mode, tension, continuity, bias, ease[0], ease[1], rule)
    if not keep_forms:
        rotation.user = _continuous_forms(rotation)

    frames = _float32(times)
    is_user = np.ones(len(frames), dtype=bool)
    holds = np.zeros(len(frames), dtype=bool)
    breaks = np.unique(_float32(_ease_breakpoints(rotation)))
    # A phase change closer to a key than Blender keeps keys apart is left to the piece around it.
    nearest = np.abs(frames[np.clip(np.searchsorted(frames, breaks), 0, len(frames) - 1)] - breaks)
    nearest = np.minimum(nearest, np.abs(frames[np.clip(np.searchsorted(frames, breaks) - 1, 0, len(frames) - 1)]
                                         - breaks))
    breaks = breaks[nearest >= min_spacing]
    breaks = breaks[np.concatenate(([True], np.diff(breaks) >= min_spacing))[:len(breaks)]]
    frames, is_user, holds = _insert(frames, is_user, holds, breaks, np.zeros(len(breaks), dtype=bool))
    inserted = np.zeros(len(times) - 1, dtype=np.int64)
    holding = np.zeros(len(times) - 1, dtype=bool)
    reexpressions = 0
    while True:
        keys, mismatch, continuation = _keys(rotation, frames, is_user, holds)
        carried = mismatch.any() and not keep_forms and reexpressions < _REEXPRESSIONS
        if carried:
            # Denser points chose another branch (near Euler gimbal lock): follow them.  A change of form
            # leaves the played rotation as it was, so this pass's errors still hold, except on the pieces
            # ending at a re-expressed key; the next pass writes the new forms.
            reexpressions += 1
            rotation.user = _carried(rotation, rotation.user, continuation)
            reached_otherwise, mismatch = mismatch, np.zeros_like(mismatch)
        new_holds = np.flatnonzero(mismatch & ~holding)
        if len(new_holds):
            hold_at = _hold_frames(rotation, new_holds, tolerance, min_spacing)
            holding[new_holds] = True
            # A knot already inside the lead becomes the hold itself.
            piece_before_end = np.searchsorted(frames, times[new_holds + 1]) - 1
            already = frames[piece_before_end] >= hold_at
            holds[piece_before_end[already]] = True
            frames, is_user, holds = _insert(frames, is_user, holds, hold_at[~already],
                                             np.ones(np.count_nonzero(~already), dtype=bool))
            continue
        errors = _piece_errors(rotation, keys, holds)
        widths = np.diff(frames)
        segment = rotation.segment_of(0.5 * (frames[:-1] + frames[1:]))
        split = (errors > _TARGET_SHARE * tolerance) & ~holds[:-1] & (widths >= 2.0 * min_spacing) & (inserted[segment] < max_inserted)
        if carried:
            # A piece ending at a key its segment did not reach mixed two forms: measured again next pass.
            ends_segment = np.cumsum(is_user)[1:] - 2
            split &= ~(is_user[1:] & reached_otherwise[np.clip(ends_segment, 0, len(reached_otherwise) - 1)])
        if not split.any():
            if carried:
                continue
            break
        # A cubic with exact end slopes errs as the fourth power of its width:
        # cut each straying piece into as many equal parts as that predicts.
        parts = np.clip(np.ceil(1.1 * (errors[split] / (_TARGET_SHARE * tolerance)) ** 0.25), 2, 16).astype(np.int64)
        piece = np.repeat(np.flatnonzero(split), parts - 1)
        fraction = (np.arange(len(piece)) - np.repeat(np.cumsum(parts - 1) - (parts - 1), parts - 1) + 1) \
            / np.repeat(parts, parts - 1)
        cuts = _float32(frames[piece] + fraction * widths[piece])
        room = (cuts >= frames[piece] + min_spacing) & (cuts <= frames[piece + 1] - min_spacing)
        cuts = np.unique(cuts[room])
        if not len(cuts):
            break
        np.add.at(inserted, segment[split], parts - 1)
        frames, is_user, holds = _insert(frames, is_user, holds, cuts, np.zeros(len(cuts), dtype=bool))
    return RotationKeys(*keys, is_user, holds, float(errors.max()), rotation.spline, rotation)
