"""Ease-in / ease-out retimings (Parent Ch. 3, used by B.5.11's ease and arc length).

Each maps a time fraction t in [0, 1] to the distance fraction covered, 0 at
t = 0 and 1 at t = 1, with zero speed wherever the ease is active.
"""

import numpy as np
import numpy.typing as npt

from .._arrays import describe, in_unit_interval
from ..errors import InvalidInputError

__all__ = [
    "parabolic_ease",
    "sine_ease",
]

_EPS = np.finfo(np.float64).eps


def sine_ease(t: npt.ArrayLike) -> np.ndarray | float:
    """Sinusoidal ease-in/ease-out, (1 - cos(pi t)) / 2, for t in [0, 1].

    Parent's (sin(pi t - pi/2) + 1) / 2: the distance fraction covered at
    time fraction t, with zero speed at both ends.

    Parameters
    ----------
    t : float or array_like
        Time fractions in [0, 1], any shape.

    Returns
    -------
    float or ndarray
        Distance fractions, the shape of ``t`` (a numpy float for a scalar).

    Raises
    ------
    InvalidInputError
        If a time lies outside [0, 1] or is not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> np.round(curves.sine_ease([0.0, 0.25, 0.5, 1.0]), 6).tolist()
    [0.0, 0.146447, 0.5, 1.0]
    """
    t = in_unit_interval(t, "t")
    return (0.5 - 0.5 * np.cos(np.pi * t))[()]


def parabolic_ease(t: npt.ArrayLike, ease_in: npt.ArrayLike, ease_out: npt.ArrayLike,
                   with_speed: bool = False) -> np.ndarray | float | tuple[np.ndarray | float, np.ndarray | float]:
    """Distance fraction covered at time fraction t with parabolic ease-in/ease-out.

    Constant acceleration: the speed rises linearly from 0 over [0, ease_in],
    stays at v0 = 2 / (2 - ease_in - ease_out), and falls linearly to 0 over
    [1 - ease_out, 1]; v0 makes the distance 1 at t = 1.  The distance is

    * v0 t^2 / (2 ease_in) for t <= ease_in,
    * v0 (t - ease_in / 2) in between,
    * 1 - v0 (1 - t)^2 / (2 ease_out) for t >= 1 - ease_out,

    monotone and C1; with ease_in = ease_out = 0 it is the identity.

    Parameters
    ----------
    t : float or array_like
        Time fractions in [0, 1].
    ease_in, ease_out : float or array_like
        Fractions of the duration spent accelerating and decelerating, in
        [0, 1], broadcasting against ``t``; they must not add up to more
        than 1.
    with_speed : bool, optional
        Also return the speed d(distance)/dt.

    Returns
    -------
    distance : float or ndarray
        Distance fractions, the broadcast shape (a numpy float for scalars).
    speed : float or ndarray
        d(distance)/dt, same shape; only with ``with_speed``.

    Raises
    ------
    InvalidInputError
        If a value lies outside [0, 1] or is not finite, or
        ``ease_in + ease_out`` exceeds 1.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> np.round(curves.parabolic_ease([0.1, 0.5, 0.9], 0.2, 0.2), 6).tolist()
    [0.03125, 0.5, 0.96875]
    >>> distance, speed = curves.parabolic_ease(0.5, 0.2, 0.2, with_speed=True)
    >>> round(float(speed), 6)
    1.25
    """
    t = in_unit_interval(t, "t")
    ease_in = in_unit_interval(ease_in, "ease_in")
    ease_out = in_unit_interval(ease_out, "ease_out")
    too_much = ease_in + ease_out > 1.0 + 4.0 * _EPS
    if np.any(too_much):
        raise InvalidInputError(
            f"ease_in + ease_out must not exceed 1, got {describe(np.broadcast_to(ease_in, too_much.shape)[too_much][0])}"
            f" + {describe(np.broadcast_to(ease_out, too_much.shape)[too_much][0])}")
    return _parabolic(t, ease_in, ease_out, with_speed)


def _parabolic(t, ease_in, ease_out, with_speed):
    v0 = 2.0 / (2.0 - ease_in - ease_out)
    # Each branch is evaluated everywhere but used only on its own stretch;
    # clamping the time to that stretch keeps t / ease_in at most 1, which
    # cannot overflow however small ease_in is.  The last branch is measured
    # back from t = 1 so that d(1) = 1 exactly.
    safe_in = np.where(ease_in > 0, ease_in, 1.0)
    safe_out = np.where(ease_out > 0, ease_out, 1.0)
    start = np.minimum(t, ease_in)
    end = np.minimum(1.0 - t, ease_out)
    accelerating = np.where(ease_in > 0, v0 * start * (start / (2.0 * safe_in)), t)
    decelerating = np.where(ease_out > 0, 1.0 - v0 * end * (end / (2.0 * safe_out)), t)
    in_start, in_end = t < ease_in, t > 1.0 - ease_out
    distance = np.clip(np.where(in_start, accelerating, np.where(in_end, decelerating, v0 * (t - 0.5 * ease_in))),
                       0.0, 1.0)[()]
    if not with_speed:
        return distance
    speed = np.where(in_start, v0 * start / safe_in, np.where(in_end, v0 * end / safe_out, v0))[()]
    return distance, speed
