"""Homogeneous transformations of Parent's Appendix B.3.1-B.3.3.

Matrices act on column vectors, ``Q = M P`` (Eq. B.33), as in Blender's
``Matrix @ Vector``; the translation sits in the last column.  Points and
vectors are float64 arrays of shape (..., 3), matrices (..., 4, 4) or, where
noted, (..., 3, 3); every function broadcasts over leading dimensions.
"""

import numpy as np
import numpy.typing as npt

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


def homogeneous(m3: npt.ArrayLike, t: npt.ArrayLike | None = None) -> np.ndarray:
    """Embed a linear map and a translation in a 4x4 homogeneous matrix (Eq. B.33).

    Builds ``[[m3, t], [0, 0, 0, 1]]`` so that ``M P = m3 p + t`` with
    ``P = [p, 1]``.

    Parameters
    ----------
    m3 : (..., 3, 3) array_like
        Linear maps acting on column vectors.
    t : (..., 3) array_like, optional
        Translations (default zero); broadcasts against ``m3``.

    Returns
    -------
    (..., 4, 4) ndarray
        Homogeneous matrices of the broadcast leading shape.

    Raises
    ------
    InvalidInputError
        If ``m3`` is not (..., 3, 3) or ``t`` not (..., 3), or an entry is
        NaN or infinite.

    Examples
    --------
    >>> from animtools import maths
    >>> maths.homogeneous([[0, -1, 0], [1, 0, 0], [0, 0, 1]], [1, 2, 3]).tolist()
    [[0.0, -1.0, 0.0, 1.0], [1.0, 0.0, 0.0, 2.0], [0.0, 0.0, 1.0, 3.0], [0.0, 0.0, 0.0, 1.0]]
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


def translation_matrix(t: npt.ArrayLike) -> np.ndarray:
    """4x4 translation by ``t``: ``M P = P + t`` (Eq. B.33).

    Parameters
    ----------
    t : (..., 3) array_like
        Translations.

    Returns
    -------
    (..., 4, 4) ndarray
        Homogeneous matrices with the translation in the last column.

    Raises
    ------
    InvalidInputError
        If ``t`` is not (..., 3) or an entry is NaN or infinite.

    Examples
    --------
    >>> from animtools import maths
    >>> move = maths.translation_matrix([1, 2, 3])
    >>> maths.transform_points(move, [[0, 0, 0], [1, 1, 1]]).tolist()
    [[1.0, 2.0, 3.0], [2.0, 3.0, 4.0]]
    """
    t = as_float_array(t, "t", trailing=(3,))
    return homogeneous(np.eye(3), t)


def scale_matrix(s: npt.ArrayLike) -> np.ndarray:
    """4x4 scale about the origin (Eq. B.33).

    Zero and negative factors are allowed: they are valid (if singular or
    mirroring) transformations.

    Parameters
    ----------
    s : float, (..., 1) or (..., 3) array_like
        A uniform scale, uniform scales, or per-axis factors ``(sx, sy, sz)``.

    Returns
    -------
    (..., 4, 4) ndarray
        Homogeneous scale matrices.

    Raises
    ------
    InvalidInputError
        If the last axis of ``s`` is neither 1 nor 3 long, or an entry is
        NaN or infinite.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> np.diag(maths.scale_matrix([1, 2, 3])).tolist()
    [1.0, 2.0, 3.0, 1.0]
    >>> np.diag(maths.scale_matrix(2)).tolist()
    [2.0, 2.0, 2.0, 1.0]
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


def skew_matrix(a: npt.ArrayLike) -> np.ndarray:
    """Cross-product matrix ``A*`` of Eq. B.42 (corrected): ``skew_matrix(a) @ b == cross(a, b)``.

    ``A* = [[0, -a_z, a_y], [a_z, 0, -a_x], [-a_y, a_x, 0]]``, the third row
    as in the errata, so that ``A* b = a x b`` for a column vector ``b``;
    for vectors ``b`` stored as rows (n, 3), ``b @ A*.T`` crosses each with
    ``a``.  The matrix is antisymmetric, ``A*.T == -A*``, as
    ``b x a == -(a x b)``.

    Parameters
    ----------
    a : (3,) or (..., 3) array_like
        A single 3-vector, or a stack of them.

    Returns
    -------
    (3, 3) or (..., 3, 3) ndarray
        One float64 cross-product matrix per vector.

    Raises
    ------
    InvalidInputError
        If the last axis of ``a`` is not 3 long or an entry is NaN or
        infinite.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> a, b = np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, 6.0])
    >>> maths.skew_matrix(a).tolist()
    [[0.0, -3.0, 2.0], [3.0, 0.0, -1.0], [-2.0, 1.0, 0.0]]
    >>> (maths.skew_matrix(a) @ b).tolist(), np.cross(a, b).tolist()
    ([-3.0, 6.0, -3.0], [-3.0, 6.0, -3.0])
    >>> maths.skew_matrix([[1, 0, 0], [0, 1, 0]]).shape
    (2, 3, 3)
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


def axis_angle_matrix(axis: npt.ArrayLike, angle: npt.ArrayLike) -> np.ndarray:
    """3x3 rotation by ``angle`` about ``axis`` (Eq. B.42, corrected).

    ``M = Â + cos(theta) (I - Â) + sin(theta) A*`` with ``Â = a a^T`` and
    ``A*`` the skew matrix of :func:`skew_matrix`.

    Parameters
    ----------
    axis : (..., 3) array_like
        Rotation axes, normalised here, so any non-zero length will do.
    angle : float or (...) array_like
        Angles in radians, right handed about the axis; broadcasts against
        ``axis``.

    Returns
    -------
    (..., 3, 3) ndarray
        Rotation matrices acting on column vectors.

    Raises
    ------
    InvalidInputError
        If ``axis`` is not (..., 3) or an entry is NaN or infinite.
    DegenerateGeometryError
        If an axis is zero.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> np.round(maths.axis_angle_matrix([0, 0, 2], np.pi / 2), 6).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    a = unit_vectors(as_float_array(axis, "axis", trailing=(3,)), "axis")
    theta = as_float_array(angle, "angle")[..., None, None]
    outer = a[..., :, None] * a[..., None, :]
    return outer + np.cos(theta) * (np.eye(3) - outer) + np.sin(theta) * skew_matrix(a)


def rotation_matrix_4x4(axis: npt.ArrayLike, angle: npt.ArrayLike) -> np.ndarray:
    """4x4 rotation about an axis through the origin (Eqs. B.42, B.33).

    :func:`axis_angle_matrix` embedded by :func:`homogeneous`.

    Parameters
    ----------
    axis : (..., 3) array_like
        Rotation axes of any non-zero length.
    angle : float or (...) array_like
        Angles in radians, right handed about the axis.

    Returns
    -------
    (..., 4, 4) ndarray
        Homogeneous rotation matrices without translation.

    Raises
    ------
    InvalidInputError
        If ``axis`` is not (..., 3) or an entry is NaN or infinite.
    DegenerateGeometryError
        If an axis is zero.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> quarter_z = maths.rotation_matrix_4x4([0, 0, 1], np.pi / 2)
    >>> np.round(maths.transform_points(quarter_z, [1, 0, 0]), 6).tolist()
    [0.0, 1.0, 0.0]
    """
    return homogeneous(axis_angle_matrix(axis, angle))


def transform_points(m: npt.ArrayLike, p: npt.ArrayLike) -> np.ndarray:
    """Transform points by a matrix (Eq. B.33).

    For a 4x4 ``m`` the point is extended to ``[p, 1]`` and the result
    divided by its ``w`` (the perspective divide).  A 3x3 ``m`` is applied
    as a linear map.

    Parameters
    ----------
    m : (..., 4, 4) or (..., 3, 3) array_like
        Matrices acting on column vectors.
    p : (..., 3) array_like
        Points; broadcasts against ``m``'s leading dimensions.

    Returns
    -------
    (..., 3) ndarray
        The transformed points.

    Raises
    ------
    InvalidInputError
        If ``m`` is not (..., 3, 3) or (..., 4, 4), ``p`` not (..., 3), or an
        entry is NaN or infinite.
    DegenerateGeometryError
        If a point lands on ``w == 0`` (or so near it that the division
        overflows): it lies at infinity.

    Examples
    --------
    >>> from animtools import maths
    >>> maths.transform_points(maths.translation_matrix([1, 2, 3]), [1, 1, 1]).tolist()
    [2.0, 3.0, 4.0]
    >>> perspective = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 0]]
    >>> maths.transform_points(perspective, [2, 4, 2]).tolist()
    [1.0, 2.0, 1.0]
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


def transform_vectors(m: npt.ArrayLike, v: npt.ArrayLike) -> np.ndarray:
    """Transform direction vectors by a matrix (Eq. B.33 with w = 0).

    A vector is the homogeneous ``[v, 0]`` (B.3.2), so translation has no effect and
    only the upper-left 3x3 of a 4x4 ``m`` is applied.  (For a projective
    ``m`` the bottom row would give the vector a ``w``; it is ignored.)
    Lengths are not preserved under scale.  For surface normals use
    :func:`transform_normals`.

    Parameters
    ----------
    m : (..., 4, 4) or (..., 3, 3) array_like
        Matrices acting on column vectors.
    v : (..., 3) array_like
        Direction vectors; broadcasts against ``m``'s leading dimensions.

    Returns
    -------
    (..., 3) ndarray
        The transformed vectors.

    Raises
    ------
    InvalidInputError
        If ``m`` is not (..., 3, 3) or (..., 4, 4), ``v`` not (..., 3), or an
        entry is NaN or infinite.

    Examples
    --------
    >>> from animtools import maths
    >>> maths.transform_vectors(maths.translation_matrix([5, 5, 5]), [1, 0, 0]).tolist()
    [1.0, 0.0, 0.0]
    """
    m = _matrix(m)
    v = as_float_array(v, "v", trailing=(3,))
    return _apply(m[..., :3, :3], v)


def transform_normals(m: npt.ArrayLike, n: npt.ArrayLike, normalize: bool = True) -> np.ndarray:
    """Transform surface normals by the inverse transpose of a matrix (Eqs. B.35-B.41).

    A normal is transformed by ``(M^-1)^T`` (Eq. B.41), which keeps it
    perpendicular to every tangent transformed by ``M`` (Eq. B.40), even
    under non-uniform scale and shear.  Normals are directions through the
    origin (the plane ``[a, b, c, 0]``), so only the upper-left 3x3 of a
    4x4 affine ``m`` matters.

    Parameters
    ----------
    m : (..., 4, 4) or (..., 3, 3) array_like
        Matrices acting on column vectors (points and tangents).
    n : (..., 3) array_like
        Surface normals; broadcasts against ``m``'s leading dimensions.
    normalize : bool, optional
        Return unit normals (the default) rather than the raw product.

    Returns
    -------
    (..., 3) ndarray
        The transformed normals.

    Raises
    ------
    InvalidInputError
        If ``m`` is not (..., 3, 3) or (..., 4, 4), ``n`` not (..., 3), or an
        entry is NaN or infinite.
    SingularMatrixError
        If an upper-left 3x3 is singular (a scale by zero, a projection).
    DegenerateGeometryError
        With ``normalize``, if a transformed normal is zero.

    Examples
    --------
    >>> from animtools import maths
    >>> stretch_y = maths.scale_matrix([1, 4, 1])
    >>> maths.transform_normals(stretch_y, [1, 1, 0], normalize=False).tolist()
    [1.0, 0.25, 0.0]
    """
    m = _matrix(m)
    n = as_float_array(n, "n", trailing=(3,))
    inverse_transpose = np.swapaxes(inverse(m[..., :3, :3]), -1, -2)
    out = _apply(inverse_transpose, n)
    if normalize:
        out = unit_vectors(out, "transformed normal")
    return out


def in_parent_space(basis: npt.ArrayLike, world: npt.ArrayLike, other_world: npt.ArrayLike) -> np.ndarray:
    """``other_world`` expressed in the space an object's own transform ``basis`` lives in.

    An object's world matrix is ``parent_frame @ basis``; the same frame
    turns any world matrix into the values the object's own channels would
    need to reach it.

    Parameters
    ----------
    basis : (..., 4, 4) or (..., 3, 3) array_like
        The object's own transform (Blender's ``matrix_basis``).
    world : (..., 4, 4) or (..., 3, 3) array_like
        The object's world matrix for that ``basis``.
    other_world : (..., 4, 4) or (..., 3, 3) array_like
        The world matrix to reach.

    Returns
    -------
    (..., 4, 4) or (..., 3, 3) ndarray
        The ``basis`` that would put the object at ``other_world``.

    Raises
    ------
    InvalidInputError
        If a matrix has another shape or holds NaN or infinity.
    SingularMatrixError
        If ``basis`` or the parent frame is singular.

    Examples
    --------
    >>> from animtools import maths
    >>> basis = maths.translation_matrix([1, 0, 0])
    >>> world = maths.translation_matrix([1, 5, 0])
    >>> target = maths.translation_matrix([3, 5, 0])
    >>> maths.in_parent_space(basis, world, target)[:3, 3].tolist()
    [3.0, 0.0, 0.0]
    """
    basis = _matrix(basis, "basis")
    parent_frame = _matrix(world, "world") @ inverse(basis)
    return inverse(parent_frame) @ _matrix(other_world, "other_world")
