"""Input checks shared by the core: shapes, dtype and finiteness.

Every public function funnels its arguments through these so that a wrong
shape or a NaN becomes an :class:`InvalidInputError` naming the argument,
instead of a numpy broadcasting error or a silent NaN result.
"""

import numpy as np

from .errors import InvalidInputError


def as_float_array(value, name, trailing=None, finite=True):
    """Return ``value`` as a float64 array, checking its trailing shape.

    ``trailing`` is a tuple of required trailing dimensions (``None`` in it
    means any size), e.g. ``(3,)`` for points, ``(4, 4)`` for matrices.
    """
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be numeric: {exc}") from None
    if trailing is not None:
        trailing = tuple(trailing)
        actual = array.shape[array.ndim - len(trailing):] if array.ndim >= len(trailing) else None
        if actual is None or any(want is not None and want != got for want, got in zip(trailing, actual)):
            wanted = "x".join("n" if t is None else str(t) for t in trailing)
            raise InvalidInputError(
                f"{name} must have trailing shape ({wanted}), got shape {array.shape}"
            )
    if finite and not np.all(np.isfinite(array)):
        raise InvalidInputError(f"{name} contains NaN or infinite values")
    return array
