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

from .._arrays import as_float_array, cross3, describe, first_index, row_blocks, unit_vectors, vector_norm
from ..errors import DegenerateGeometryError, InvalidInputError

__all__ = [
    "IDENTITY",
    "angle_between",
    "canonical",
    "conjugate",
    "dot",
    "double",
    "from_axis_angle",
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
    "to_matrix",
    "turn",
]

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
"""The multiplicative identity ``[1, (0, 0, 0)]`` of Eq. B.49 (read-only)."""
IDENTITY.setflags(write=False)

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


def multiply(q1, q2):
    """Hamilton product ``q1 q2`` (Eq. B.45).

    ``[s1, v1][s2, v2] = [s1 s2 - v1.v2, s1 v2 + s2 v1 + v1 x v2]``.  The
    product is associative (Eq. B.46) but not commutative (Eq. B.47); as a
    rotation ``q1 q2`` applies ``q2`` first, then ``q1`` (Eq. B.55).
    """
    return _multiply(_quat(q1, "q1"), _quat(q2, "q2"))


def conjugate(q):
    """Conjugate ``[s, -v]``: the inverse of a unit quaternion (Eq. B.50)."""
    return _conjugate(_quat(q, "q"))


def norm(q):
    """Magnitude ``sqrt(s^2 + x^2 + y^2 + z^2)`` (Eq. B.48), shape ``(...)``."""
    return vector_norm(_quat(q, "q"))


def normalize(q):
    """Unit quaternion ``q / ||q||`` (Eq. B.52).

    Raises :class:`DegenerateGeometryError` for a zero quaternion.
    """
    return unit_vectors(_quat(q, "q"), "q")


def inverse(q):
    """Multiplicative inverse ``(1/||q||)^2 [s, -v]`` (Eq. B.50).

    ``q q^-1 = q^-1 q = [1, (0, 0, 0)]`` for any non-zero ``q``, unit or not.
    Raises :class:`DegenerateGeometryError` for a zero quaternion.
    """
    q = _quat(q, "q")
    unit = unit_vectors(q, "q")
    # conj(q)/|q|^2 == conj(unit)/|q|; dividing once by |q| avoids squaring
    # a norm that may overflow or underflow.
    return _conjugate(unit) / norm(q)[..., None]


def dot(q1, q2):
    """Four-dimensional dot product ``s1 s2 + v1.v2`` (used in Eq. B.52a)."""
    return np.sum(_quat(q1, "q1") * _quat(q2, "q2"), axis=-1)


def rotate_vectors(q, v):
    """Rotate vectors ``v`` (..., 3) by quaternions ``q`` (..., 4) (Eq. B.54).

    Equals ``v' = q [0, v] q^-1`` (Eqs. B.53-B.54), evaluated in the
    expanded form ``v' = v + s t + u x t`` with ``u`` the vector part of the
    normalised ``q`` and ``t = 2 u x v``: two cross products instead of two
    full Hamilton products.  ``q`` is normalised first, which leaves
    ``q v q^-1`` unchanged; a zero ``q`` raises
    :class:`DegenerateGeometryError`.  ``q`` and ``v`` broadcast against each
    other over their leading dimensions.
    """
    q = unit_vectors(_quat(q, "q"), "q")
    v = as_float_array(v, "v", trailing=(3,))
    s, u = q[..., :1], q[..., 1:]
    t = 2.0 * cross3(u, v)
    return v + s * t + cross3(u, t)


def from_axis_angle(axis, angle):
    """Unit quaternion ``[cos(theta/2), sin(theta/2) a]`` (Eq. B.57).

    ``axis`` (..., 3) is normalised first (a zero axis raises
    :class:`DegenerateGeometryError`); ``angle`` (...) is in radians, right
    handed about the axis.  The two broadcast against each other.
    """
    axis = unit_vectors(as_float_array(axis, "axis", trailing=(3,)), "axis")
    half = 0.5 * as_float_array(angle, "angle")[..., None]
    return np.concatenate(
        (np.broadcast_to(np.cos(half), np.broadcast(half, axis[..., :1]).shape),
         np.sin(half) * axis),
        axis=-1,
    )


def to_axis_angle(q):
    """Axis and angle of the rotation ``q`` (inverse of Eq. B.57).

    Returns ``(axis, angle)``: unit axes (..., 3) and angles (...) in
    ``[0, pi]``, taking ``q`` or ``-q`` (Eq. B.58), whichever has ``s >= 0``.
    The angle is ``2 atan2(|v|, s)``, accurate near 0 and near pi where
    ``acos(s)`` is not.  A rotation by 0 has no axis; by convention it is
    reported as ``(1, 0, 0)`` with angle 0.  At angle pi, ``a`` and ``-a``
    are the same rotation and either may be returned.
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


def to_matrix(q):
    """3x3 rotation matrix of ``q`` (Eq. B.59), shape (..., 3, 3).

    ``q`` is normalised first because Eq. B.59 assumes a unit quaternion; a
    zero quaternion raises :class:`DegenerateGeometryError`.  The matrix
    acts on column vectors: ``to_matrix(q) @ v == rotate_vectors(q, v)``.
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


def from_matrix(m, tolerance=1e-6):
    """Unit quaternion of a rotation matrix (Eqs. B.60-B.62, corrected).

    ``m`` is (..., 3, 3), or (..., 4, 4) of which the upper-left 3x3 is used.
    Following the errata, the diagonal of Eq. B.59 gives

        4 s^2 = 1 + m00 + m11 + m22        4 x^2 = 1 + m00 - m11 - m22
        4 y^2 = 1 - m00 + m11 - m22        4 z^2 = 1 - m00 - m11 + m22

    and the off-diagonal terms give the products ``4sx = m21 - m12``,
    ``4sy = m02 - m20``, ``4sz = m10 - m01``, ``4xy = m01 + m10``,
    ``4xz = m02 + m20``, ``4yz = m12 + m21``.  Shepperd's method takes the
    square root only of the largest of the four squares (at least 1/4) and
    divides the products by it, so no component is found by dividing by a
    small number and signs come out consistent.  The result is normalised
    and has ``w >= 0``.

    Raises :class:`InvalidInputError` unless ``m`` is a rotation within
    ``tolerance``: ``max |m^T m - I| <= tolerance`` and ``det m > 0``.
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


def double(p, q):
    """Rotation ``r`` with ``q`` half-way between ``p`` and ``r`` (Eq. B.52a).

    ``r = 2 (p.q) q - p`` reflects ``p`` through ``q`` on the unit sphere of
    quaternions, so ``slerp(p, r, 0.5, shortest_path=False) == q`` whenever
    ``p.q >= 0``.  ``p`` and ``q`` are normalised first, since the formula
    holds only for unit quaternions; the result is then a unit quaternion.
    """
    p = unit_vectors(_quat(p, "p"), "p")
    q = unit_vectors(_quat(q, "q"), "q")
    return 2.0 * np.sum(p * q, axis=-1, keepdims=True) * q - p


def canonical(q):
    """Representative of ``{q, -q}`` (Eq. B.58) with ``s >= 0``.

    If ``s == 0`` the first non-zero component decides the sign, so that
    ``canonical(q)`` and ``canonical(-q)`` are the same array bit for bit
    (negative zeros are cleared).  The magnitude is left unchanged; a zero
    quaternion is returned as zeros.
    """
    q = _quat(q, "q")
    first = np.argmax(q != 0.0, axis=-1)
    leading = np.take_along_axis(q, first[..., None], axis=-1)
    return np.where(leading < 0.0, -q, q) + 0.0


def hemisphere_of(q, reference):
    """``q`` or ``-q`` (the same rotation, Eq. B.58), whichever has ``q.reference >= 0``.

    Interpolating from ``reference`` to the result turns the short way;
    to its negation, the long way.
    """
    q = _quat(q, "q")
    reference = _quat(reference, "reference")
    return np.where(np.sum(q * reference, axis=-1, keepdims=True) < 0.0, -q, q)


def same_rotation(q1, q2, atol=1e-12):
    """Whether ``q1`` and ``q2`` represent the same rotation (Eq. B.58).

    Both are normalised; they are the same rotation if every component of
    ``q1 - q2`` or every component of ``q1 + q2`` is within ``atol``.
    Returns a boolean array of the broadcast leading shape.  A zero
    quaternion raises :class:`DegenerateGeometryError`.
    """
    a = unit_vectors(_quat(q1, "q1"), "q1")
    b = unit_vectors(_quat(q2, "q2"), "q2")
    return np.all(np.abs(a - b) <= atol, axis=-1) | np.all(np.abs(a + b) <= atol, axis=-1)


def angle_between(q1, q2):
    """Angle of the rotation ``q1^-1 q2`` (Eqs. B.45, B.50), in ``[0, pi]``.

    This is the smallest angle that turns orientation ``q1`` into ``q2``;
    ``q`` and ``-q`` give the same answer.  It is computed as
    ``2 atan2(|v|, |s|)`` of the relative quaternion, which keeps full
    precision for tiny angles where ``2 acos(|q1.q2|)`` loses half the
    digits.  Both inputs are normalised first.
    """
    a = unit_vectors(_quat(q1, "q1"), "q1")
    b = unit_vectors(_quat(q2, "q2"), "q2")
    relative = _multiply(_conjugate(a), b)
    return 2.0 * np.arctan2(vector_norm(relative[..., 1:]), np.abs(relative[..., 0]))


def slerp(q1, q2, t, shortest_path=True):
    """Spherical linear interpolation from ``q1`` (t=0) to ``q2`` (t=1).

    Slerp is Chapter 3.1's; Appendix B supplies its pieces: the dot product
    of Eq. B.52a, normalisation (Eq. B.52) and the double cover (Eq. B.58).

    ``slerp = (sin((1-t) w) q1 + sin(t w) q2) / sin(w)`` with ``w`` the
    four-dimensional angle between the normalised inputs (computed as
    ``2 atan2(|q1 - q2|, |q1 + q2|)``, accurate at every angle).  The result
    moves at constant angular speed along the great arc.  Below an angle of
    1e-9 the normalised linear interpolation is used instead; the two agree
    to rounding there and lerp has no 0/0.

    With ``shortest_path`` (the default) ``q2`` is first replaced by ``-q2``
    when ``q1.q2 < 0`` (the same rotation, Eq. B.58), so the path turns by at
    most pi.  Without it, interpolating between antipodal quaternions has no
    defined great arc and raises :class:`DegenerateGeometryError`.

    ``t`` may lie outside [0, 1] (extrapolation).  ``q1``, ``q2`` (..., 4) and
    ``t`` (...) broadcast; the result has shape ``broadcast + (4,)``.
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


def turn(start, end, t, long_way=False):
    """Rotations turning from ``start`` to ``end`` at constant angular speed, and the angle turned.

    The short way unless ``long_way``: q and -q are one rotation
    (Eq. B.58), and which of the two ``end`` is taken decides the direction
    round.  ``t`` in [0, 1] runs from start to end.
    """
    start = unit_vectors(_quat(start, "start"), "start")
    end = hemisphere_of(unit_vectors(_quat(end, "end"), "end"), start)
    angle = angle_between(start, end)
    if long_way:
        end, angle = -end, 2.0 * np.pi - angle
    return slerp(start, end, t, shortest_path=False), angle
