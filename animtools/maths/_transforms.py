"""Homogeneous transformations of Parent's Appendix B.3.1-B.3.3.

Matrices act on column vectors, ``Q = M P`` (Eq. B.33), as in Blender's
``Matrix @ Vector``; the translation sits in the last column.  Points and
vectors are float64 arrays of shape (..., 3), matrices (..., 4, 4) or, where
noted, (..., 3, 3); every function broadcasts over leading dimensions.
"""

import numpy as np

from .._arrays import as_float_array, first_index, unit_vectors
from ..errors import DegenerateGeometryError, InvalidInputError
from ._linalg import inverse

__all__ = [
    "axis_angle_matrix",
    "homogeneous",
    "rotation_matrix_4x4",
    "scale_matrix",
    "skew_matrix",
    "transform_normals",
    "transform_points",
    "transform_vectors",
    "translation_matrix",
    "in_parent_space",
]


def _matrix(m, name="m"):
    m = as_float_array(m, name, trailing=(None, None))
    if m.shape[-2:] not in ((3, 3), (4, 4)):
        raise InvalidInputError(f"{name} must have trailing shape (3x3) or (4x4), got shape {m.shape}")
    return m


def _apply(a, v):
    # matmul broadcasts the batch dimensions of a (..., 3, 3) against those
    # of v (..., 3) only once v is a column (..., 3, 1).
    return (a @ v[..., None])[..., 0]


def homogeneous(m3, t=None):
    """Embed a linear map (..., 3, 3) and a translation (..., 3) in 4x4.

    Builds ``[[m3, t], [0, 0, 0, 1]]`` so that ``M P = m3 p + t`` (Eq. B.33
    with ``P = [p, 1]``).  ``t`` defaults to zero; the two broadcast.
    """
    m3 = as_float_array(m3, "m3", trailing=(3, 3))
    if t is None:
        t = np.zeros(3)
    t = as_float_array(t, "t", trailing=(3,))
    batch = np.broadcast_shapes(m3.shape[:-2], t.shape[:-1])
    out = np.zeros(batch + (4, 4))
    out[..., :3, :3] = m3
    out[..., :3, 3] = t
    out[..., 3, 3] = 1.0
    return out


def translation_matrix(t):
    """4x4 translation by ``t`` (..., 3): ``M P = P + t`` (Eq. B.33)."""
    t = as_float_array(t, "t", trailing=(3,))
    return homogeneous(np.eye(3), t)


def scale_matrix(s):
    """4x4 scale about the origin (Eq. B.33).

    ``s`` is a scalar (uniform scale), an array (..., 1) of uniform scales,
    or an array (..., 3) of per-axis factors.  Zero and negative factors are
    allowed: they are valid (if singular or mirroring) transformations.
    """
    s = as_float_array(s, "s")
    if s.ndim == 0:
        s = s[None]
    if s.shape[-1] not in (1, 3):
        raise InvalidInputError(
            f"s must be a scalar or have trailing shape (1) or (3), got shape {s.shape}"
        )
    factors = np.broadcast_to(s, s.shape[:-1] + (3,))
    return homogeneous(factors[..., :, None] * np.eye(3))


def skew_matrix(a):
    """Cross-product matrix ``A*`` of Eq. B.42 (corrected), shape (..., 3, 3).

    ``A* = [[0, -a_z, a_y], [a_z, 0, -a_x], [-a_y, a_x, 0]]``, the third row
    as in the errata, so that ``A* b = a x b``.
    """
    a = as_float_array(a, "a", trailing=(3,))
    x, y, z = a[..., 0], a[..., 1], a[..., 2]
    zero = np.zeros_like(x)
    return np.stack(
        [
            np.stack([zero, -z, y], axis=-1),
            np.stack([z, zero, -x], axis=-1),
            np.stack([-y, x, zero], axis=-1),
        ],
        axis=-2,
    )


def axis_angle_matrix(axis, angle):
    """3x3 rotation by ``angle`` about ``axis`` (Eq. B.42, corrected).

    ``M = Â + cos(theta) (I - Â) + sin(theta) A*`` with ``Â = a a^T`` and
    ``A*`` the skew matrix of :func:`skew_matrix`.  ``axis`` (..., 3) is
    normalised first (a zero axis raises :class:`DegenerateGeometryError`);
    ``angle`` (...) is in radians, right handed.  Shape (..., 3, 3).
    """
    a = unit_vectors(as_float_array(axis, "axis", trailing=(3,)), "axis")
    theta = as_float_array(angle, "angle")[..., None, None]
    outer = a[..., :, None] * a[..., None, :]
    return outer + np.cos(theta) * (np.eye(3) - outer) + np.sin(theta) * skew_matrix(a)


def rotation_matrix_4x4(axis, angle):
    """4x4 rotation about an axis through the origin (Eqs. B.42, B.33)."""
    return homogeneous(axis_angle_matrix(axis, angle))


def transform_points(m, p):
    """Transform points ``p`` (..., 3) by ``m`` (Eq. B.33), shape (..., 3).

    For a 4x4 ``m`` the point is extended to ``[p, 1]`` and the result
    divided by its ``w`` (the perspective divide); a point that lands on
    ``w == 0`` (or so near it that the division overflows) is at infinity
    and raises :class:`DegenerateGeometryError`.  A 3x3 ``m`` is applied
    as a linear map.
    """
    m = _matrix(m)
    p = as_float_array(p, "p", trailing=(3,))
    if m.shape[-1] == 3:
        return _apply(m, p)
    xyz = _apply(m[..., :3, :3], p) + m[..., :3, 3]
    w = np.sum(m[..., 3, :3] * p, axis=-1) + m[..., 3, 3]
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        out = xyz / w[..., None]
    at_infinity = (w == 0.0) | ~np.all(np.isfinite(out), axis=-1)
    if np.any(at_infinity):
        raise DegenerateGeometryError(
            "transformed point has homogeneous w == 0 and lies at infinity "
            f"(first at index {first_index(at_infinity)})"
        )
    return out


def transform_vectors(m, v):
    """Transform direction vectors ``v`` (..., 3) by ``m`` (Eq. B.33, w = 0).

    A vector is the homogeneous ``[v, 0]`` (B.3.2), so translation has no effect and
    only the upper-left 3x3 of a 4x4 ``m`` is applied.  (For a projective
    ``m`` the bottom row would give the vector a ``w``; it is ignored.)
    Lengths are not preserved under scale.  For surface normals use
    :func:`transform_normals`.
    """
    m = _matrix(m)
    v = as_float_array(v, "v", trailing=(3,))
    return _apply(m[..., :3, :3], v)


def transform_normals(m, n, normalize=True):
    """Transform surface normals ``n`` (..., 3) by ``m`` (Eqs. B.35-B.41).

    A normal is transformed by ``(M^-1)^T`` (Eq. B.41), which keeps it
    perpendicular to every tangent transformed by ``M`` (Eq. B.40), even
    under non-uniform scale and shear.  Normals are directions through the
    origin (the plane ``[a, b, c, 0]``), so only the upper-left 3x3 of a
    4x4 affine ``m`` matters.  With ``normalize`` the results are unit
    length (a zero normal then raises :class:`DegenerateGeometryError`).

    A singular upper-left 3x3 (a scale by zero, a projection) has no
    inverse and raises :class:`~animtools.errors.SingularMatrixError`.
    """
    m = _matrix(m)
    n = as_float_array(n, "n", trailing=(3,))
    inverse_transpose = np.swapaxes(inverse(m[..., :3, :3]), -1, -2)
    out = _apply(inverse_transpose, n)
    if normalize:
        out = unit_vectors(out, "transformed normal")
    return out


def in_parent_space(basis, world, other_world):
    """``other_world`` expressed in the space an object's own transform ``basis`` lives in.

    An object's world matrix is ``parent_frame @ basis``; the same frame
    turns any world matrix into the values the object's own channels would
    need to reach it.
    """
    basis = _matrix(basis, "basis")
    parent_frame = _matrix(world, "world") @ inverse(basis)
    return inverse(parent_frame) @ _matrix(other_world, "other_world")
