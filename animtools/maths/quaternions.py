"""Quaternions of Parent's Appendix B.3.4 as float64 arrays.

A quaternion is an array whose last axis has length 4, stored ``(w, x, y, z)``:
the book's ``[s, x, y, z]`` (Eq. B.43) and Blender's ``mathutils.Quaternion``
order.  This is *not* scipy's order, which puts the scalar last.

Every function broadcasts over leading dimensions.  Functions that give a
quaternion a rotational meaning (rotating vectors, conversions, slerp) first
divide it by its norm, because any non-zero multiple of a quaternion is the
same rotation (text above Eq. B.58); a zero quaternion has no rotational
meaning and raises :class:`DegenerateGeometryError`.
"""

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, cross3, describe, first_index, row_blocks, unit_vectors, vector_norm
from ..errors import DegenerateGeometryError, InvalidInputError

__all__ = [
    "IDENTITY",
    "angle_between",
    "canonical",
    "conjugate",
    "dot",
    "double",
    "EULER_ORDERS",
    "from_axis_angle",
    "from_euler",
    "from_matrix",
    "hemisphere_of",
    "inverse",
    "multiply",
    "norm",
    "normalize",
    "rotate_vectors",
    "same_rotation",
    "slerp",
    "to_axis_angle",
    "to_euler",
    "to_matrix",
    "turn",
]

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
"""The multiplicative identity ``[1, (0, 0, 0)]`` of Eq. B.49 (read-only)."""
IDENTITY.setflags(write=False)

EULER_ORDERS = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
"""Euler orders, written in the order the three rotations are applied (Blender's rotation modes)."""

# Below this angle slerp's sin(t*omega)/sin(omega) weights are replaced by
# normalised lerp: the two agree to O(omega^3), far below float64 resolution,
# and lerp has no 0/0 at omega == 0.
_SLERP_LERP_ANGLE = 1e-9


def _quat(q, name):
    return as_float_array(q, name, trailing=(4,))


def _multiply(q1, q2):
    w1, v1 = q1[..., :1], q1[..., 1:]
    w2, v2 = q2[..., :1], q2[..., 1:]
    w = w1 * w2 - np.sum(v1 * v2, axis=-1, keepdims=True)
    v = w1 * v2 + w2 * v1 + cross3(v1, v2)
    return np.concatenate((w, v), axis=-1)


def _conjugate(q):
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def multiply(q1: npt.ArrayLike, q2: npt.ArrayLike) -> np.ndarray:
    """Hamilton product ``q1 q2`` of two quaternions (Eq. B.45).

    ``[s1, v1][s2, v2] = [s1 s2 - v1.v2, s1 v2 + s2 v1 + v1 x v2]``.  The
    product is associative (Eq. B.46) but not commutative (Eq. B.47); as a
    rotation ``q1 q2`` applies ``q2`` first, then ``q1`` (Eq. B.55).

    Parameters
    ----------
    q1, q2 : (..., 4) array_like
        Quaternions ``(w, x, y, z)``, unit or not; their leading dimensions
        broadcast against each other.

    Returns
    -------
    (..., 4) ndarray
        The products ``(w, x, y, z)``, of the broadcast leading shape.

    Raises
    ------
    InvalidInputError
        If a last axis is not of length 4 or an entry is NaN or infinite.

    Examples
    --------
    >>> from animtools.maths import quaternions
    >>> i, j = [0, 1, 0, 0], [0, 0, 1, 0]
    >>> quaternions.multiply(i, j).tolist()
    [0.0, 0.0, 0.0, 1.0]
    >>> quaternions.multiply(j, i).tolist()
    [0.0, 0.0, 0.0, -1.0]
    """
    return _multiply(_quat(q1, "q1"), _quat(q2, "q2"))


def conjugate(q: npt.ArrayLike) -> np.ndarray:
    """Conjugate ``[s, -v]``: the inverse of a unit quaternion (Eq. B.50).

    Parameters
    ----------
    q : (..., 4) array_like
        Quaternions ``(w, x, y, z)``.

    Returns
    -------
    (..., 4) ndarray
        ``q`` with its vector part ``(x, y, z)`` negated.

    Raises
    ------
    InvalidInputError
        If the last axis is not of length 4 or an entry is NaN or infinite.

    Examples
    --------
    >>> from animtools.maths import quaternions
    >>> quaternions.conjugate([1, 2, 3, 4]).tolist()
    [1.0, -2.0, -3.0, -4.0]
    """
    return _conjugate(_quat(q, "q"))


def norm(q: npt.ArrayLike) -> np.ndarray:
    """Magnitude ``sqrt(s^2 + x^2 + y^2 + z^2)`` of quaternions (Eq. B.48).

    Computed without overflow or underflow for very large or small entries.

    Parameters
    ----------
    q : (..., 4) array_like
        Quaternions ``(w, x, y, z)``.

    Returns
    -------
    (...) ndarray
        One non-negative norm per quaternion.

    Raises
    ------
    InvalidInputError
        If the last axis is not of length 4 or an entry is NaN or infinite.

    Examples
    --------
    >>> from animtools.maths import quaternions
    >>> float(quaternions.norm([1, 2, 2, 4]))
    5.0
    """
    return vector_norm(_quat(q, "q"))


def normalize(q: npt.ArrayLike) -> np.ndarray:
    """Unit quaternion ``q / ||q||`` (Eq. B.52).

    Parameters
    ----------
    q : (..., 4) array_like
        Non-zero quaternions ``(w, x, y, z)``.

    Returns
    -------
    (..., 4) ndarray
        Unit quaternions, each the same rotation as its input.

    Raises
    ------
    InvalidInputError
        If the last axis is not of length 4 or an entry is NaN or infinite.
    DegenerateGeometryError
        If a quaternion is zero.

    Examples
    --------
    >>> from animtools.maths import quaternions
    >>> quaternions.normalize([0, 0, 0, 2]).tolist()
    [0.0, 0.0, 0.0, 1.0]
    """
    return unit_vectors(_quat(q, "q"), "q")


def inverse(q: npt.ArrayLike) -> np.ndarray:
    """Multiplicative inverse ``(1/||q||)^2 [s, -v]`` (Eq. B.50).

    ``q q^-1 = q^-1 q = [1, (0, 0, 0)]`` for any non-zero ``q``, unit or not.

    Parameters
    ----------
    q : (..., 4) array_like
        Non-zero quaternions ``(w, x, y, z)``.

    Returns
    -------
    (..., 4) ndarray
        The inverses; for unit quaternions, the conjugates.

    Raises
    ------
    InvalidInputError
        If the last axis is not of length 4 or an entry is NaN or infinite.
    DegenerateGeometryError
        If a quaternion is zero.

    Examples
    --------
    >>> from animtools.maths import quaternions
    >>> quaternions.inverse([1, 1, 1, 1]).tolist()
    [0.25, -0.25, -0.25, -0.25]
    >>> quaternions.multiply([1, 1, 1, 1], [0.25, -0.25, -0.25, -0.25]).tolist()
    [1.0, 0.0, 0.0, 0.0]
    """
    q = _quat(q, "q")
    unit = unit_vectors(q, "q")
    # conj(q)/|q|^2 == conj(unit)/|q|; dividing once by |q| avoids squaring
    # a norm that may overflow or underflow.
    return _conjugate(unit) / norm(q)[..., None]


def dot(q1: npt.ArrayLike, q2: npt.ArrayLike) -> np.ndarray:
    """Four-dimensional dot product ``s1 s2 + v1.v2`` (used in Eq. B.52a).

    Parameters
    ----------
    q1, q2 : (..., 4) array_like
        Quaternions ``(w, x, y, z)``; their leading dimensions broadcast.

    Returns
    -------
    (...) ndarray
        One dot product per pair; for unit quaternions, the cosine of half
        the angle between the rotations (up to sign, Eq. B.58).

    Raises
    ------
    InvalidInputError
        If a last axis is not of length 4 or an entry is NaN or infinite.

    Examples
    --------
    >>> from animtools.maths import quaternions
    >>> float(quaternions.dot([1, 0, 0, 0], [0.5, 0.5, 0.5, 0.5]))
    0.5
    """
    return np.sum(_quat(q1, "q1") * _quat(q2, "q2"), axis=-1)


def rotate_vectors(q: npt.ArrayLike, v: npt.ArrayLike) -> np.ndarray:
    """Rotate vectors ``v`` by quaternions ``q`` (Eq. B.54).

    Equals ``v' = q [0, v] q^-1`` (Eqs. B.53-B.54), evaluated in the
    expanded form ``v' = v + s t + u x t`` with ``u`` the vector part of the
    normalised ``q`` and ``t = 2 u x v``: two cross products instead of two
    full Hamilton products.  ``q`` is normalised first, which leaves
    ``q v q^-1`` unchanged.

    Parameters
    ----------
    q : (..., 4) array_like
        Non-zero quaternions ``(w, x, y, z)``.
    v : (..., 3) array_like
        Vectors to rotate; the leading dimensions of ``q`` and ``v``
        broadcast against each other.

    Returns
    -------
    (..., 3) ndarray
        The rotated vectors, of the broadcast leading shape.

    Raises
    ------
    InvalidInputError
        If ``q`` is not (..., 4) or ``v`` not (..., 3), or an entry is NaN
        or infinite.
    DegenerateGeometryError
        If a quaternion is zero.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools.maths import quaternions
    >>> quarter_z = quaternions.from_axis_angle([0, 0, 1], np.pi / 2)
    >>> rotated = quaternions.rotate_vectors(quarter_z, [[1, 0, 0], [0, 0, 1]])
    >>> np.round(rotated, 6).tolist()
    [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    q = unit_vectors(_quat(q, "q"), "q")
    v = as_float_array(v, "v", trailing=(3,))
    s, u = q[..., :1], q[..., 1:]
    t = 2.0 * cross3(u, v)
    return v + s * t + cross3(u, t)


def from_axis_angle(axis: npt.ArrayLike, angle: npt.ArrayLike) -> np.ndarray:
    """Unit quaternion ``[cos(theta/2), sin(theta/2) a]`` of an axis and angle (Eq. B.57).

    Parameters
    ----------
    axis : (..., 3) array_like
        Rotation axes, normalised here, so any non-zero length will do.
    angle : float or (...) array_like
        Angles in radians, right handed about the axis; ``axis`` and
        ``angle`` broadcast against each other.

    Returns
    -------
    (..., 4) ndarray
        Unit quaternions ``(w, x, y, z)``, of the broadcast leading shape.

    Raises
    ------
    InvalidInputError
        If ``axis`` is not (..., 3) or an entry is NaN or infinite.
    DegenerateGeometryError
        If an axis is zero.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools.maths import quaternions
    >>> np.round(quaternions.from_axis_angle([0, 0, 2], np.pi), 6).tolist()
    [0.0, 0.0, 0.0, 1.0]
    >>> quaternions.from_axis_angle([0, 0, 1], [0.0, 0.5, 1.0]).shape
    (3, 4)
    """
    axis = unit_vectors(as_float_array(axis, "axis", trailing=(3,)), "axis")
    half = 0.5 * as_float_array(angle, "angle")[..., None]
    return np.concatenate(
        (np.broadcast_to(np.cos(half), np.broadcast(half, axis[..., :1]).shape),
         np.sin(half) * axis),
        axis=-1,
    )


def to_axis_angle(q: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Axis and angle of the rotation ``q`` (inverse of Eq. B.57).

    Of ``q`` and ``-q`` (the same rotation, Eq. B.58) the one with
    ``s >= 0`` is used, so angles lie in ``[0, pi]``.  The angle is
    ``2 atan2(|v|, s)``, accurate near 0 and near pi where ``acos(s)`` is
    not.  A rotation by 0 has no axis; by convention it is reported as
    ``(1, 0, 0)`` with angle 0.  At angle pi, ``a`` and ``-a`` are the same
    rotation and either may be returned.

    Parameters
    ----------
    q : (..., 4) array_like
        Non-zero quaternions ``(w, x, y, z)``; they are normalised first.

    Returns
    -------
    axis : (..., 3) ndarray
        Unit rotation axes.
    angle : (...) ndarray
        Angles in radians, in ``[0, pi]``.

    Raises
    ------
    InvalidInputError
        If the last axis is not of length 4 or an entry is NaN or infinite.
    DegenerateGeometryError
        If a quaternion is zero.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools.maths import quaternions
    >>> axis, angle = quaternions.to_axis_angle([0.5, 0.5, 0.5, 0.5])
    >>> np.round(axis, 6).tolist(), round(float(angle), 6)
    ([0.57735, 0.57735, 0.57735], 2.094395)
    """
    q = unit_vectors(_quat(q, "q"), "q")
    q = np.where(q[..., :1] < 0.0, -q, q)
    v = q[..., 1:]
    length = vector_norm(v)
    angle = 2.0 * np.arctan2(length, q[..., 0])
    no_axis = length == 0.0
    scale = np.where(no_axis, 1.0, np.max(np.abs(v), axis=-1))[..., None]
    scaled = v / scale
    safe = np.where(no_axis, 1.0, np.sqrt(np.sum(scaled * scaled, axis=-1)))[..., None]
    axis = np.where(no_axis[..., None], np.array([1.0, 0.0, 0.0]), scaled / safe)
    return axis, angle


def to_matrix(q: npt.ArrayLike) -> np.ndarray:
    """3x3 rotation matrix of a quaternion (Eq. B.59).

    ``q`` is normalised first because Eq. B.59 assumes a unit quaternion.
    The matrix acts on column vectors:
    ``to_matrix(q) @ v == rotate_vectors(q, v)``.

    Parameters
    ----------
    q : (..., 4) array_like
        Non-zero quaternions ``(w, x, y, z)``.

    Returns
    -------
    (..., 3, 3) ndarray
        Rotation matrices.

    Raises
    ------
    InvalidInputError
        If the last axis is not of length 4 or an entry is NaN or infinite.
    DegenerateGeometryError
        If a quaternion is zero.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools.maths import quaternions
    >>> quarter_z = quaternions.from_axis_angle([0, 0, 1], np.pi / 2)
    >>> np.round(quaternions.to_matrix(quarter_z), 6).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    q = unit_vectors(_quat(q, "q"), "q")
    s, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    sx, sy, sz = s * x, s * y, s * z
    rows = (
        (1.0 - 2.0 * (yy + zz), 2.0 * (xy - sz), 2.0 * (xz + sy)),
        (2.0 * (xy + sz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - sx)),
        (2.0 * (xz - sy), 2.0 * (yz + sx), 1.0 - 2.0 * (xx + yy)),
    )
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def from_matrix(m: npt.ArrayLike, tolerance: float = 1e-6) -> np.ndarray:
    """Unit quaternion of a rotation matrix (Eqs. B.60-B.62, corrected).

    Following the errata, the diagonal of Eq. B.59 gives

        4 s^2 = 1 + m00 + m11 + m22        4 x^2 = 1 + m00 - m11 - m22
        4 y^2 = 1 - m00 + m11 - m22        4 z^2 = 1 - m00 - m11 + m22

    and the off-diagonal terms give the products ``4sx = m21 - m12``,
    ``4sy = m02 - m20``, ``4sz = m10 - m01``, ``4xy = m01 + m10``,
    ``4xz = m02 + m20``, ``4yz = m12 + m21``.  Shepperd's method takes the
    square root only of the largest of the four squares (at least 1/4) and
    divides the products by it, so no component is found by dividing by a
    small number and signs come out consistent.

    Parameters
    ----------
    m : (..., 3, 3) or (..., 4, 4) array_like
        Rotation matrices acting on column vectors; of a 4x4 only the
        upper-left 3x3 is used.
    tolerance : float, optional
        How far ``m`` may be from a rotation: ``max |m^T m - I|`` must not
        exceed it, and ``det m`` must be positive.

    Returns
    -------
    (..., 4) ndarray
        Unit quaternions ``(w, x, y, z)`` with ``w >= 0``.

    Raises
    ------
    InvalidInputError
        If ``m`` is not (..., 3, 3) or (..., 4, 4), holds NaN or infinity, or
        is not a rotation within ``tolerance`` (the message gives the first
        index).

    Examples
    --------
    >>> import numpy as np
    >>> from animtools.maths import quaternions
    >>> quarter_z = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    >>> np.round(quaternions.from_matrix(quarter_z), 6).tolist()
    [0.707107, 0.0, 0.0, 0.707107]
    """
    m = as_float_array(m, "m", trailing=(None, None))
    if m.shape[-2:] == (4, 4):
        m = m[..., :3, :3]
    elif m.shape[-2:] != (3, 3):
        raise InvalidInputError(f"m must have trailing shape (3x3) or (4x4), got shape {m.shape}")
    flat = m.reshape(-1, 9)
    q = np.empty((flat.shape[0], 4))
    bad = np.empty(flat.shape[0], dtype=bool)
    for block in row_blocks(flat.shape[0]):
        # Entries as contiguous rows: every step below is a pass over memory
        # the cache already holds.
        entries = np.ascontiguousarray(flat[block].T)
        q[block], bad[block] = _shepperd(entries, tolerance)
    if np.any(bad):
        raise InvalidInputError(
            f"m is not a rotation matrix within tolerance {describe(tolerance)} "
            f"(first at index {first_index(bad.reshape(m.shape[:-2]))}): it must be orthogonal with det +1"
        )
    return q.reshape(m.shape[:-2] + (4,))


def _shepperd(entries, tolerance):
    """Quaternions (n, 4) and a not-a-rotation mask from matrix entries (9, n)."""
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = entries
    columns = ((m00, m10, m20), (m01, m11, m21), (m02, m12, m22))
    gram_error = np.zeros(entries.shape[1])
    for i in range(3):
        for j in range(i, 3):
            product = sum(a * b for a, b in zip(columns[i], columns[j])) - (1.0 if i == j else 0.0)
            gram_error = np.maximum(gram_error, np.abs(product))
    # det m = column 0 . (column 1 x column 2), the triple product of Eq. B.8.
    det = (m00 * (m11 * m22 - m21 * m12) - m01 * (m10 * m22 - m20 * m12) + m02 * (m10 * m21 - m20 * m11))
    bad = (gram_error > tolerance) | (det <= 0.0)
    # 4 q_i q_j for every pair: the diagonal from the diagonal of Eq. B.59,
    # the rest from sums and differences of its off-diagonal terms.
    ww, xx = 1.0 + m00 + m11 + m22, 1.0 + m00 - m11 - m22
    yy, zz = 1.0 - m00 + m11 - m22, 1.0 - m00 - m11 + m22
    wx, wy, wz = m21 - m12, m02 - m20, m10 - m01
    xy, xz, yz = m01 + m10, m02 + m20, m12 + m21
    products = (
        (ww, wx, wy, wz),
        (wx, xx, xy, xz),
        (wy, xy, yy, yz),
        (wz, xz, yz, zz),
    )
    # Shepperd: use the row of the largest square, the only square root
    # taken, so nothing is divided by a small number (at least 1/4 of 4).
    best = np.argmax(np.stack((ww, xx, yy, zz)), axis=0)
    chosen = [best == i for i in range(4)]
    largest = np.select(chosen, [ww, xx, yy, zz])
    scale = 0.5 / np.sqrt(np.maximum(largest, np.finfo(np.float64).tiny))
    q = np.stack([np.select(chosen, [row[j] for row in products]) * scale for j in range(4)], axis=-1)
    # The divisions above are exact for an orthogonal m; normalising absorbs
    # the drift of a matrix that is orthogonal only within ``tolerance``.
    q /= np.sqrt(np.sum(q * q, axis=-1, keepdims=True))
    return np.where(q[:, :1] < 0.0, -q, q), bad


def double(p: npt.ArrayLike, q: npt.ArrayLike) -> np.ndarray:
    """Rotation ``r`` with ``q`` half-way between ``p`` and ``r`` (Eq. B.52a).

    ``r = 2 (p.q) q - p`` reflects ``p`` through ``q`` on the unit sphere of
    quaternions, so ``slerp(p, r, 0.5, shortest_path=False) == q`` whenever
    ``p.q >= 0``.  ``p`` and ``q`` are normalised first, since the formula
    holds only for unit quaternions.

    Parameters
    ----------
    p, q : (..., 4) array_like
        Non-zero quaternions ``(w, x, y, z)``; their leading dimensions
        broadcast.

    Returns
    -------
    (..., 4) ndarray
        Unit quaternions ``r``.

    Raises
    ------
    InvalidInputError
        If a last axis is not of length 4 or an entry is NaN or infinite.
    DegenerateGeometryError
        If a quaternion is zero.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools.maths import quaternions
    >>> eighth_z = quaternions.from_axis_angle([0, 0, 1], np.pi / 4)
    >>> quarter_z = quaternions.double(quaternions.IDENTITY, eighth_z)
    >>> np.round(quarter_z, 6).tolist()
    [0.707107, 0.0, 0.0, 0.707107]
    """
    p = unit_vectors(_quat(p, "p"), "p")
    q = unit_vectors(_quat(q, "q"), "q")
    return 2.0 * np.sum(p * q, axis=-1, keepdims=True) * q - p


def canonical(q: npt.ArrayLike) -> np.ndarray:
    """Representative of ``{q, -q}`` (Eq. B.58) with ``s >= 0``.

    If ``s == 0`` the first non-zero component decides the sign, so that
    ``canonical(q)`` and ``canonical(-q)`` are the same array bit for bit
    (negative zeros are cleared).  The magnitude is left unchanged.

    Parameters
    ----------
    q : (..., 4) array_like
        Quaternions ``(w, x, y, z)``, unit or not.

    Returns
    -------
    (..., 4) ndarray
        ``q`` or ``-q``, whichever has its first non-zero component
        positive; a zero quaternion is returned as zeros.

    Raises
    ------
    InvalidInputError
        If the last axis is not of length 4 or an entry is NaN or infinite.

    Examples
    --------
    >>> from animtools.maths import quaternions
    >>> quaternions.canonical([-1, 0, 0, 0]).tolist()
    [1.0, 0.0, 0.0, 0.0]
    >>> quaternions.canonical([0, -1, 2, 0]).tolist()
    [0.0, 1.0, -2.0, 0.0]
    """
    q = _quat(q, "q")
    first = np.argmax(q != 0.0, axis=-1)
    leading = np.take_along_axis(q, first[..., None], axis=-1)
    return np.where(leading < 0.0, -q, q) + 0.0


def hemisphere_of(q: npt.ArrayLike, reference: npt.ArrayLike) -> np.ndarray:
    """``q`` or ``-q`` (the same rotation, Eq. B.58), whichever has ``q.reference >= 0``.

    Interpolating from ``reference`` to the result turns the short way;
    to its negation, the long way.

    Parameters
    ----------
    q : (..., 4) array_like
        Quaternions ``(w, x, y, z)``.
    reference : (..., 4) array_like
        Quaternions whose hemisphere to pick; broadcasts against ``q``.

    Returns
    -------
    (..., 4) ndarray
        ``q`` or ``-q``, unchanged in magnitude.

    Raises
    ------
    InvalidInputError
        If a last axis is not of length 4 or an entry is NaN or infinite.

    Examples
    --------
    >>> from animtools.maths import quaternions
    >>> quaternions.hemisphere_of([-0.5, 0.5, 0.5, -0.5], quaternions.IDENTITY).tolist()
    [0.5, -0.5, -0.5, 0.5]
    """
    q = _quat(q, "q")
    reference = _quat(reference, "reference")
    return np.where(np.sum(q * reference, axis=-1, keepdims=True) < 0.0, -q, q)


def same_rotation(q1: npt.ArrayLike, q2: npt.ArrayLike, atol: float = 1e-12) -> np.ndarray:
    """Whether ``q1`` and ``q2`` represent the same rotation (Eq. B.58).

    Both are normalised; they are the same rotation if every component of
    ``q1 - q2`` or every component of ``q1 + q2`` is within ``atol``.

    Parameters
    ----------
    q1, q2 : (..., 4) array_like
        Non-zero quaternions ``(w, x, y, z)``; their leading dimensions
        broadcast.
    atol : float, optional
        Absolute tolerance on each component of the unit quaternions.

    Returns
    -------
    (...) ndarray of bool
        One answer per pair, of the broadcast leading shape.

    Raises
    ------
    InvalidInputError
        If a last axis is not of length 4 or an entry is NaN or infinite.
    DegenerateGeometryError
        If a quaternion is zero.

    Examples
    --------
    >>> from animtools.maths import quaternions
    >>> q = quaternions.from_axis_angle([1, 0, 0], 1.0)
    >>> bool(quaternions.same_rotation(q, -2 * q))
    True
    >>> bool(quaternions.same_rotation(q, quaternions.conjugate(q)))
    False
    """
    a = unit_vectors(_quat(q1, "q1"), "q1")
    b = unit_vectors(_quat(q2, "q2"), "q2")
    return np.all(np.abs(a - b) <= atol, axis=-1) | np.all(np.abs(a + b) <= atol, axis=-1)


def angle_between(q1: npt.ArrayLike, q2: npt.ArrayLike) -> np.ndarray:
    """Angle of the rotation ``q1^-1 q2`` (Eqs. B.45, B.50), in ``[0, pi]``.

    This is the smallest angle that turns orientation ``q1`` into ``q2``;
    ``q`` and ``-q`` give the same answer.  It is computed as
    ``2 atan2(|v|, |s|)`` of the relative quaternion, which keeps full
    precision for tiny angles where ``2 acos(|q1.q2|)`` loses half the
    digits.

    Parameters
    ----------
    q1, q2 : (..., 4) array_like
        Non-zero quaternions ``(w, x, y, z)``, normalised first; their
        leading dimensions broadcast.

    Returns
    -------
    (...) ndarray
        Angles in radians.

    Raises
    ------
    InvalidInputError
        If a last axis is not of length 4 or an entry is NaN or infinite.
    DegenerateGeometryError
        If a quaternion is zero.

    Examples
    --------
    >>> from animtools.maths import quaternions
    >>> turned = quaternions.from_axis_angle([0, 1, 0], 0.25)
    >>> round(float(quaternions.angle_between(quaternions.IDENTITY, -turned)), 6)
    0.25
    """
    a = unit_vectors(_quat(q1, "q1"), "q1")
    b = unit_vectors(_quat(q2, "q2"), "q2")
    relative = _multiply(_conjugate(a), b)
    return 2.0 * np.arctan2(vector_norm(relative[..., 1:]), np.abs(relative[..., 0]))


def slerp(q1: npt.ArrayLike, q2: npt.ArrayLike, t: npt.ArrayLike, shortest_path: bool = True) -> np.ndarray:
    """Spherical linear interpolation from ``q1`` (t=0) to ``q2`` (t=1).

    Slerp is Chapter 3.1's; Appendix B supplies its pieces: the dot product
    of Eq. B.52a, normalisation (Eq. B.52) and the double cover (Eq. B.58).
    ``slerp = (sin((1-t) w) q1 + sin(t w) q2) / sin(w)`` with ``w`` the
    four-dimensional angle between the normalised inputs (computed as
    ``2 atan2(|q1 - q2|, |q1 + q2|)``, accurate at every angle), so the
    result moves at constant angular speed along the great arc.  Below an
    angle of 1e-9 the normalised linear interpolation is used instead; the
    two agree to rounding there and lerp has no 0/0.

    Parameters
    ----------
    q1, q2 : (..., 4) array_like
        Non-zero quaternions ``(w, x, y, z)``, normalised first.
    t : float or (...) array_like
        Interpolation parameters; values outside [0, 1] extrapolate.
        ``q1``, ``q2`` and ``t`` broadcast against each other.
    shortest_path : bool, optional
        Replace ``q2`` by ``-q2`` (the same rotation, Eq. B.58) where
        ``q1.q2 < 0``, so the path turns by at most pi.

    Returns
    -------
    (..., 4) ndarray
        Unit quaternions of shape ``broadcast + (4,)``.

    Raises
    ------
    InvalidInputError
        If a last axis is not of length 4 or an entry is NaN or infinite.
    DegenerateGeometryError
        If a quaternion is zero, or without ``shortest_path`` the inputs are
        antipodal (no defined great arc).

    Examples
    --------
    >>> import numpy as np
    >>> from animtools.maths import quaternions
    >>> quarter_z = quaternions.from_axis_angle([0, 0, 1], np.pi / 2)
    >>> halfway = quaternions.slerp(quaternions.IDENTITY, quarter_z, 0.5)
    >>> np.round(halfway, 6).tolist()
    [0.92388, 0.0, 0.0, 0.382683]
    >>> quaternions.slerp(quaternions.IDENTITY, quarter_z, [0.0, 0.25, 1.0]).shape
    (3, 4)
    """
    a = unit_vectors(_quat(q1, "q1"), "q1")
    b = unit_vectors(_quat(q2, "q2"), "q2")
    t = as_float_array(t, "t")[..., None]
    if shortest_path:
        b = hemisphere_of(b, a)
    apart = vector_norm(a - b)[..., None]
    together = vector_norm(a + b)[..., None]
    omega = 2.0 * np.arctan2(apart, together)
    antipodal = np.pi - omega < _SLERP_LERP_ANGLE
    if np.any(antipodal):
        raise DegenerateGeometryError(
            "slerp between antipodal quaternions without shortest_path has no "
            f"defined arc (first at index {first_index(antipodal[..., 0])})"
        )
    small = omega < _SLERP_LERP_ANGLE
    sin_omega = np.where(small, 1.0, np.sin(omega))
    wa = np.where(small, 1.0 - t, np.sin((1.0 - t) * omega) / sin_omega)
    wb = np.where(small, t, np.sin(t * omega) / sin_omega)
    result = wa * a + wb * b
    # Slerp output is unit up to rounding; lerp output is not, and
    # renormalising both keeps callers from accumulating drift.
    return result / np.sqrt(np.sum(result * result, axis=-1, keepdims=True))


def turn(
    start: npt.ArrayLike, end: npt.ArrayLike, t: npt.ArrayLike, long_way: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Rotations turning from ``start`` to ``end`` at constant angular speed, and the angle turned.

    The short way unless ``long_way``: q and -q are one rotation
    (Eq. B.58), and which of the two ``end`` is taken decides the direction
    round.

    Parameters
    ----------
    start, end : (..., 4) array_like
        Non-zero quaternions ``(w, x, y, z)``, normalised first.
    t : float or (...) array_like
        Parameters in [0, 1] running from ``start`` to ``end``; broadcasts
        against the quaternions' leading dimensions.
    long_way : bool, optional
        Turn the other way round, through ``2 pi`` minus the short angle.

    Returns
    -------
    rotations : (..., 4) ndarray
        Unit quaternions along the turn at each ``t``.
    angle : (...) ndarray
        The whole angle turned from ``start`` to ``end``, in radians.

    Raises
    ------
    InvalidInputError
        If a last axis is not of length 4 or an entry is NaN or infinite.
    DegenerateGeometryError
        If a quaternion is zero.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools.maths import quaternions
    >>> quarter_z = quaternions.from_axis_angle([0, 0, 1], np.pi / 2)
    >>> rotations, angle = quaternions.turn(quaternions.IDENTITY, quarter_z, [0.0, 0.5, 1.0])
    >>> rotations.shape, round(float(angle), 6)
    ((3, 4), 1.570796)
    >>> _, angle = quaternions.turn(quaternions.IDENTITY, quarter_z, 0.5, long_way=True)
    >>> round(float(angle), 6)
    4.712389
    """
    start = unit_vectors(_quat(start, "start"), "start")
    end = hemisphere_of(unit_vectors(_quat(end, "end"), "end"), start)
    angle = angle_between(start, end)
    if long_way:
        end, angle = -end, 2.0 * np.pi - angle
    return slerp(start, end, t, shortest_path=False), angle


def _euler_axes(order):
    if order not in EULER_ORDERS:
        raise InvalidInputError(f"order must be one of {', '.join(EULER_ORDERS)}, got {describe(order)}")
    i, j, k = ("xyz".index(axis) for axis in order)
    # +1 when (i, j, k) is a cyclic turn of (x, y, z): the sign pattern of the matrix entries.
    parity = 1.0 if (j - i) % 3 == 1 else -1.0
    return i, j, k, parity


def from_euler(angles: npt.ArrayLike, order: str = "xyz") -> np.ndarray:
    """Unit quaternion of Euler angles applied about fixed axes in ``order`` (Eq. B.57 composed by Eq. B.45).

    ``order="xyz"`` rotates by ``angles[0]`` about x, then by ``angles[1]``
    about the fixed y axis, then by ``angles[2]`` about fixed z:
    ``q = q_z q_y q_x``, the matrix ``R_z R_y R_x``.  This is Blender's
    rotation mode of the same name (``'XYZ'``) and scipy's lower-case
    (extrinsic) sequences.  The angles are listed in the order of ``order``'s
    letters, so ``angles[0]`` is always the first rotation applied.

    Parameters
    ----------
    angles : (..., 3) array_like
        Angles in radians, right handed.
    order : {'xyz', 'xzy', 'yxz', 'yzx', 'zxy', 'zyx'}, optional
        The axes in the order the rotations are applied.

    Returns
    -------
    (..., 4) ndarray
        Unit quaternions ``(w, x, y, z)`` with the same leading shape.

    Raises
    ------
    InvalidInputError
        If ``angles`` is not (..., 3), an entry is NaN or infinite, or
        ``order`` is unknown.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools.maths import quaternions
    >>> q = quaternions.from_euler([np.pi / 2, 0.0, np.pi / 2], "xyz")
    >>> (np.round(quaternions.rotate_vectors(q, [0.0, 1.0, 0.0]), 6) + 0.0).tolist()
    [0.0, 0.0, 1.0]
    """
    angles = as_float_array(angles, "angles", trailing=(3,))
    i, j, k, _ = _euler_axes(order)
    half = 0.5 * angles
    turns = np.zeros(angles.shape[:-1] + (3, 4))
    turns[..., 0] = np.cos(half)
    for position, axis in enumerate((i, j, k)):
        turns[..., position, 1 + axis] = np.sin(half[..., position])
    return _multiply(turns[..., 2, :], _multiply(turns[..., 1, :], turns[..., 0, :]))


def to_euler(q: npt.ArrayLike, order: str = "xyz") -> np.ndarray:
    """Euler angles in ``order`` of the rotation ``q`` (inverse of :func:`from_euler`).

    The angles come from the rotation matrix (Eq. B.59): the middle angle
    lies in ``[-pi/2, pi/2]`` and the other two in ``(-pi, pi]``.  Every
    rotation has a second set, ``(a + pi, pi - b, c + pi)``, and any angle
    may change by a multiple of ``2 pi``; this function returns the one
    described.  In gimbal lock (middle angle ``+-pi/2``) the first and last
    axes coincide and the third angle is reported as 0.

    Parameters
    ----------
    q : (..., 4) array_like
        Non-zero quaternions ``(w, x, y, z)``, normalised first.
    order : {'xyz', 'xzy', 'yxz', 'yzx', 'zxy', 'zyx'}, optional
        The axes in the order the rotations are applied.

    Returns
    -------
    (..., 3) ndarray
        Angles in radians, the first applied first.

    Raises
    ------
    InvalidInputError
        If the last axis is not of length 4, an entry is NaN or infinite, or
        ``order`` is unknown.
    DegenerateGeometryError
        If a quaternion is zero.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools.maths import quaternions
    >>> q = quaternions.from_euler([0.1, -0.2, 0.3], "zyx")
    >>> np.round(quaternions.to_euler(q, "zyx"), 6).tolist()
    [0.1, -0.2, 0.3]
    """
    i, j, k, parity = _euler_axes(order)
    m = to_matrix(q)
    cos_middle = np.hypot(m[..., i, i], m[..., j, i])
    middle = np.arctan2(-parity * m[..., k, i], cos_middle)
    locked = cos_middle < 1e-12
    first = np.where(locked, np.arctan2(-parity * m[..., j, k], m[..., j, j]),
                     np.arctan2(parity * m[..., k, j], m[..., k, k]))
    last = np.where(locked, 0.0, np.arctan2(parity * m[..., j, i], m[..., i, i]))
    return np.stack((first, middle, last), axis=-1)
