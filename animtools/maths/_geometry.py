"""Geometric computations of Parent's Appendix B.2 (sections B.2.1-B.2.9).

Vector helpers that numpy lacks (B.2.1-B.2.4), the closest points of two
lines (B.2.6), triangle and polygon areas (B.2.7), the cosine rule (B.2.8)
and barycentric coordinates for triangles and convex polygons (B.2.9).

Every function takes array-likes, works in float64 and broadcasts over
leading dimensions: a point is ``(..., 2)`` or ``(..., 3)``, a polygon is
``(..., n, 2)`` or ``(..., n, 3)``.  Wrong shapes and NaN/inf raise
:class:`~animtools.errors.InvalidInputError`; zero-length vectors, zero-area
triangles and non-convex polygons raise
:class:`~animtools.errors.DegenerateGeometryError`.  ``np.dot`` and
``np.cross`` already cover Eqs. B.19 and B.24-B.25, so they are not wrapped.
"""

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, require_nonzero, vector_norm
from ..errors import DegenerateGeometryError, InvalidInputError

__all__ = [
    "ClosestPoints",
    "angle_between",
    "barycentric",
    "closest_points_between_lines",
    "coordinates_in_frame",
    "distance_point_to_line",
    "interior_angle",
    "length",
    "normalize",
    "polygon_area",
    "polygon_barycentric",
    "project_onto",
    "triangle_area",
]

_EPS = np.finfo(np.float64).eps

# Quantities such as (V.V)(W.W) - (V.W)^2 = |V|^2 |W|^2 sin^2(theta) carry a
# rounding error of a few eps relative to |V|^2 |W|^2.  Below this multiple
# the value is indistinguishable from zero, so the configuration is treated
# as parallel / collinear / degenerate.
_DEGENERACY_TOLERANCE = 64 * _EPS


# ---------------------------------------------------------------------------
# argument handling


def _vectors(value, name, sizes=None):
    """``value`` as a float64 array of vectors whose last axis is in ``sizes``."""
    array = as_float_array(value, name, trailing=(None,))
    if array.shape[-1] == 0 or (sizes is not None and array.shape[-1] not in sizes):
        allowed = " or ".join(str(size) for size in sizes) if sizes else "at least 1"
        raise InvalidInputError(
            f"{name} must have trailing size {allowed}, got shape {array.shape}"
        )
    return array


def _vector_arguments(sizes, **named):
    """Convert several vector arguments that must agree in size and broadcast."""
    arrays = [_vectors(value, name, sizes) for name, value in named.items()]
    described = ", ".join(f"{name} {array.shape}" for name, array in zip(named, arrays))
    if len({array.shape[-1] for array in arrays}) > 1:
        raise InvalidInputError(
            f"vectors must have the same number of components: {described}"
        )
    try:
        np.broadcast_shapes(*(array.shape for array in arrays))
    except ValueError:
        raise InvalidInputError(f"shapes do not broadcast: {described}") from None
    return arrays


def _polygon_vertices(vertices):
    array = as_float_array(vertices, "vertices", trailing=(None, None))
    if array.shape[-1] not in (2, 3):
        raise InvalidInputError(
            f"vertices must have trailing shape (n, 2) or (n, 3), got shape {array.shape}"
        )
    if array.shape[-2] < 3:
        raise InvalidInputError(
            f"a polygon needs at least 3 vertices, got {array.shape[-2]}"
        )
    return array


def _normal_argument(normal, leading_shape, name="normal"):
    normal = _vectors(normal, name, (3,))
    try:
        np.broadcast_shapes(normal.shape[:-1], leading_shape)
    except ValueError:
        raise InvalidInputError(
            f"{name} of shape {normal.shape} does not broadcast against "
            f"leading shape {leading_shape}"
        ) from None
    require_nonzero(vector_norm(normal), name)
    return normal


# ---------------------------------------------------------------------------
# numerical building blocks


def _unit(v, what):
    lengths = vector_norm(v)
    require_nonzero(lengths, what)
    return v / lengths[..., None], lengths


def _dot(a, b):
    return np.sum(a * b, axis=-1)


def _cross_2d(a, b):
    """z-component of the cross product of 2-D vectors (Eq. B.25 with z = 0)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _newell_normal(vertices):
    """Newell's normal of polygons ``(..., n, 3)``: twice the vector area.

    The sum of cross products of consecutive vertices equals Newell's
    per-component formula; it points along the counter-clockwise side and
    is defined even for slightly non-planar polygons.
    """
    # Centring first: the vector area is translation invariant, and small
    # coordinates keep the cross products free of cancellation.
    centred = vertices - np.mean(vertices, axis=-2, keepdims=True)
    return np.sum(np.cross(centred, np.roll(centred, -1, axis=-2)), axis=-2)


# ---------------------------------------------------------------------------
# B.2.1-B.2.4 vectors


def length(v: npt.ArrayLike) -> np.ndarray:
    """Length |A| of each vector along the last axis (Eq. B.18).

    Overflow- and underflow-safe.

    Parameters
    ----------
    v : (..., k) array_like
        Vectors of any number ``k >= 1`` of components.

    Returns
    -------
    (...) ndarray
        One non-negative length per vector.

    Raises
    ------
    InvalidInputError
        If ``v`` has no components or holds NaN or infinity.

    Examples
    --------
    >>> from animtools import maths
    >>> maths.length([[1, 2, 2], [0, 0, 5]]).tolist()
    [3.0, 5.0]
    """
    return vector_norm(_vectors(v, "v"))


def normalize(v: npt.ArrayLike) -> np.ndarray:
    """Unit vector A / |A| along each vector (Eq. B.18, ``normalizeVector`` of Fig. B.12).

    Parameters
    ----------
    v : (..., k) array_like
        Non-zero vectors of any number ``k >= 1`` of components.

    Returns
    -------
    (..., k) ndarray
        Unit vectors.

    Raises
    ------
    InvalidInputError
        If ``v`` has no components or holds NaN or infinity.
    DegenerateGeometryError
        If a vector has zero length (the message says how many).

    Examples
    --------
    >>> from animtools import maths
    >>> maths.normalize([[3, 4], [0, 2]]).tolist()
    [[0.6, 0.8], [0.0, 1.0]]
    """
    unit, _ = _unit(_vectors(v, "v"), "normalize: v")
    return unit


def angle_between(a: npt.ArrayLike, b: npt.ArrayLike) -> np.ndarray:
    """Angle in [0, pi] between 3-D vectors (Eqs. B.23 and B.28, Figs. B.5, B.10).

    B.23 gives the cosine and B.28 the sine; ``atan2(|a x b|, a . b)`` uses
    both, so it stays accurate near 0 and pi where ``arccos`` of the dot
    product loses half the digits.

    Parameters
    ----------
    a, b : (..., 3) array_like
        Non-zero vectors; their leading dimensions broadcast.

    Returns
    -------
    (...) ndarray
        Angles in radians.

    Raises
    ------
    InvalidInputError
        If a last axis is not 3 long, the shapes do not broadcast, or an
        entry is NaN or infinite.
    DegenerateGeometryError
        If a vector is zero.

    Examples
    --------
    >>> from animtools import maths
    >>> round(float(maths.angle_between([1, 0, 0], [1, 1, 0])), 6)
    0.785398
    """
    a, b = _vector_arguments((3,), a=a, b=b)
    a_unit, _ = _unit(a, "angle_between: a")
    b_unit, _ = _unit(b, "angle_between: b")
    return np.arctan2(vector_norm(np.cross(a_unit, b_unit)), _dot(a_unit, b_unit))


def project_onto(a: npt.ArrayLike, b: npt.ArrayLike) -> np.ndarray:
    """Vector projection of ``a`` onto ``b``: (A . B^) B^ (Fig. B.7).

    Parameters
    ----------
    a : (..., k) array_like
        Vectors to project, of any number of components.
    b : (..., k) array_like
        Non-zero directions to project onto; broadcasts against ``a``.

    Returns
    -------
    (..., k) ndarray
        The components of ``a`` along ``b``.

    Raises
    ------
    InvalidInputError
        If the sizes differ, the shapes do not broadcast, or an entry is NaN
        or infinite.
    DegenerateGeometryError
        If a ``b`` is zero.

    Examples
    --------
    >>> from animtools import maths
    >>> maths.project_onto([2, 3, 4], [0, 0, 5]).tolist()
    [0.0, 0.0, 4.0]
    """
    a, b = _vector_arguments(None, a=a, b=b)
    b_unit, _ = _unit(b, "project_onto: b")
    return _dot(a, b_unit)[..., None] * b_unit


def coordinates_in_frame(
    v: npt.ArrayLike,
    x_axis: npt.ArrayLike,
    y_axis: npt.ArrayLike,
    z_axis: npt.ArrayLike,
    tolerance: float = 1e-6,
) -> np.ndarray:
    """Coordinates of 3-D vector ``v`` along orthonormal axes (Fig. B.8).

    Each coordinate is the dot product of ``v`` with one axis.

    Parameters
    ----------
    v : (..., 3) array_like
        Vectors to express in the frame.
    x_axis, y_axis, z_axis : (..., 3) array_like
        The frame's orthonormal axes; all four arguments broadcast.
    tolerance : float, optional
        Largest ``|R R^T - I|`` (R the rows of axes) accepted as orthonormal.

    Returns
    -------
    (..., 3) ndarray
        The coordinates ``(v.x_axis, v.y_axis, v.z_axis)``.

    Raises
    ------
    InvalidInputError
        If a last axis is not 3 long, the shapes do not broadcast, an entry is
        NaN or infinite, or the axes are not orthonormal within ``tolerance``.
    DegenerateGeometryError
        If an axis is zero.

    Examples
    --------
    >>> from animtools import maths
    >>> maths.coordinates_in_frame([1, 2, 3], [0, 1, 0], [-1, 0, 0], [0, 0, 1]).tolist()
    [2.0, -1.0, 3.0]
    """
    v, x_axis, y_axis, z_axis = _vector_arguments(
        (3,), v=v, x_axis=x_axis, y_axis=y_axis, z_axis=z_axis
    )
    for name, axis in (("x_axis", x_axis), ("y_axis", y_axis), ("z_axis", z_axis)):
        require_nonzero(vector_norm(axis), f"coordinates_in_frame: {name}")
    frame = np.stack(np.broadcast_arrays(x_axis, y_axis, z_axis), axis=-2)
    gram = frame @ np.swapaxes(frame, -1, -2)
    worst = np.max(np.abs(gram - np.eye(3)), initial=0.0)
    if worst > tolerance:
        raise InvalidInputError(
            f"coordinates_in_frame: axes must be orthonormal, |R R^T - I| reaches "
            f"{worst:.3g} > tolerance {tolerance:g}"
        )
    return np.einsum("...ij,...j->...i", frame, v)


def distance_point_to_line(
    p: npt.ArrayLike, line_point: npt.ArrayLike, line_direction: npt.ArrayLike
) -> np.ndarray:
    """Perpendicular distance from 3-D point ``p`` to a line (Fig. B.11).

    |(P - Q) x D^| by Eq. B.28.

    Parameters
    ----------
    p : (..., 3) array_like
        Points.
    line_point : (..., 3) array_like
        A point Q on each line.
    line_direction : (..., 3) array_like
        Non-zero directions D of the lines, of any length; all three
        arguments broadcast.

    Returns
    -------
    (...) ndarray
        Distances.

    Raises
    ------
    InvalidInputError
        If a last axis is not 3 long, the shapes do not broadcast, or an
        entry is NaN or infinite.
    DegenerateGeometryError
        If a direction is zero.

    Examples
    --------
    >>> from animtools import maths
    >>> float(maths.distance_point_to_line([0, 3, 4], [5, 0, 0], [2, 0, 0]))
    5.0
    """
    p, line_point, line_direction = _vector_arguments(
        (3,), p=p, line_point=line_point, line_direction=line_direction
    )
    direction, _ = _unit(line_direction, "distance_point_to_line: line_direction")
    return vector_norm(np.cross(p - line_point, direction))


# ---------------------------------------------------------------------------
# B.2.6 closest points between two lines


class ClosestPoints(NamedTuple):
    """Result of :func:`closest_points_between_lines`: P1 = A + sV and P2 = B + tW (Eq. B.30).

    Attributes
    ----------
    s : (...) ndarray
        Parameter of P1 along the first line, in units of its ``v``.
    t : (...) ndarray
        Parameter of P2 along the second line, in units of its ``w``.
    point_on_first : (..., 3) ndarray
        P1, the point of the first line closest to the second.
    point_on_second : (..., 3) ndarray
        P2, the point of the second line closest to the first.
    distance : (...) ndarray
        ``|P2 - P1|``, the distance between the lines.
    parallel : (...) ndarray of bool
        Lines treated as parallel; for them ``s = 0`` (P1 = A).

    Examples
    --------
    >>> from animtools import maths
    >>> parallel = maths.closest_points_between_lines([0, 0, 0], [1, 0, 0], [3, 1, 0], [2, 0, 0])
    >>> bool(parallel.parallel), float(parallel.s), float(parallel.t)
    (True, 0.0, -1.5)
    >>> parallel.point_on_first.tolist(), parallel.point_on_second.tolist(), float(parallel.distance)
    ([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1.0)
    """

    s: np.ndarray
    t: np.ndarray
    point_on_first: np.ndarray
    point_on_second: np.ndarray
    distance: np.ndarray
    parallel: np.ndarray


def closest_points_between_lines(
    a: npt.ArrayLike,
    v: npt.ArrayLike,
    b: npt.ArrayLike,
    w: npt.ArrayLike,
    parallel_tolerance: float = _DEGENERACY_TOLERANCE,
) -> ClosestPoints:
    """Closest points P1 = A + sV and P2 = B + tW of two 3-D lines (Eq. B.30, Fig. B.13).

    Solves the perpendicularity conditions (P2 - P1) . V = 0 and
    (P2 - P1) . W = 0 of Eq. B.30.  B.30's numerators and denominator
    (V.V)(W.W) - (V.W)^2 are evaluated through the Binet-Cauchy identity
    (X x Y).(Z x U) = (X.Z)(Y.U) - (X.U)(Y.Z) with unit directions: equal in
    exact arithmetic, but the cross products do not cancel catastrophically
    when the lines are nearly parallel.  For parallel lines every point of
    the first line is equally close, so s = 0 (P1 = A) and t is the
    projection of A onto the second line.

    Parameters
    ----------
    a, v : (..., 3) array_like
        A point A on the first line and its non-zero direction V.
    b, w : (..., 3) array_like
        A point B on the second line and its non-zero direction W; all four
        arguments broadcast.
    parallel_tolerance : float, optional
        Lines count as parallel when sin^2 of their angle,
        ((V.V)(W.W) - (V.W)^2) / ((V.V)(W.W)), is at most this (default
        64 eps, where that determinant is rounding noise).

    Returns
    -------
    ClosestPoints
        ``s``, ``t``, ``distance``, ``parallel`` (...) and the points (..., 3).

    Raises
    ------
    InvalidInputError
        If a last axis is not 3 long, the shapes do not broadcast, or an
        entry is NaN or infinite.
    DegenerateGeometryError
        If a direction is zero.

    Examples
    --------
    >>> from animtools import maths
    >>> skew = maths.closest_points_between_lines([0, 0, 0], [1, 0, 0], [0, 1, 1], [0, 0, 1])
    >>> float(skew.s), float(skew.t), float(skew.distance)
    (0.0, -1.0, 1.0)
    """
    a, v, b, w = _vector_arguments((3,), a=a, v=v, b=b, w=w)
    v_unit, v_length = _unit(v, "closest_points_between_lines: direction v")
    w_unit, w_length = _unit(w, "closest_points_between_lines: direction w")
    offset = b - a
    common_normal = np.cross(v_unit, w_unit)
    denominator = _dot(common_normal, common_normal)
    parallel = denominator <= parallel_tolerance
    safe_denominator = np.where(parallel, 1.0, denominator)
    s_unit = np.where(
        parallel, 0.0, _dot(np.cross(offset, w_unit), common_normal) / safe_denominator
    )
    t_unit = np.where(
        parallel,
        -_dot(offset, w_unit),
        _dot(np.cross(offset, v_unit), common_normal) / safe_denominator,
    )
    # The parameters above belong to unit directions; rescale to V and W.
    s = s_unit / v_length
    t = t_unit / w_length
    point_on_first = a + s[..., None] * v
    point_on_second = b + t[..., None] * w
    distance = vector_norm(point_on_second - point_on_first)
    return ClosestPoints(s, t, point_on_first, point_on_second, distance, parallel)


# ---------------------------------------------------------------------------
# B.2.7 areas


def triangle_area(
    v1: npt.ArrayLike, v2: npt.ArrayLike, v3: npt.ArrayLike, normal: npt.ArrayLike | None = None
) -> np.ndarray:
    """Area of triangles (V1, V2, V3) from the cross product (Fig. B.14).

    2-D vertices give the signed area, the z-component of
    (V2 - V1) x (V3 - V1) halved: positive counter-clockwise.  3-D vertices
    give the unsigned area |(V2 - V1) x (V3 - V1)| / 2, or with ``normal``
    that area signed by whether the cross product points along the normal
    (its dot product with the normal), as B.2.7 describes.

    Parameters
    ----------
    v1, v2, v3 : (..., 2) or (..., 3) array_like
        The vertices, all of the same size; they broadcast.
    normal : (..., 3) array_like, optional
        Non-zero reference normals for signing 3-D areas; not allowed with
        2-D vertices.

    Returns
    -------
    (...) ndarray
        The areas.

    Raises
    ------
    InvalidInputError
        If the vertices are not all 2-D or all 3-D, the shapes do not
        broadcast, an entry is NaN or infinite, or ``normal`` is given with
        2-D vertices.
    DegenerateGeometryError
        If ``normal`` is zero.

    Examples
    --------
    >>> from animtools import maths
    >>> float(maths.triangle_area([0, 0], [0, 1], [1, 0]))
    -0.5
    >>> float(maths.triangle_area([0, 0, 0], [0, 2, 0], [2, 0, 0]))
    2.0
    >>> float(maths.triangle_area([0, 0, 0], [0, 2, 0], [2, 0, 0], normal=[0, 0, 1]))
    -2.0
    """
    v1, v2, v3 = _vector_arguments((2, 3), v1=v1, v2=v2, v3=v3)
    first_edge, second_edge = v2 - v1, v3 - v1
    if v1.shape[-1] == 2:
        if normal is not None:
            raise InvalidInputError(
                "normal is only used with 3-D vertices; 2-D areas are signed "
                "counter-clockwise positive"
            )
        return 0.5 * _cross_2d(first_edge, second_edge)
    doubled_area = np.cross(first_edge, second_edge)
    area = 0.5 * vector_norm(doubled_area)
    if normal is None:
        return area
    leading = np.broadcast_shapes(v1.shape, v2.shape, v3.shape)[:-1]
    normal = _normal_argument(normal, leading)
    return np.sign(_dot(doubled_area, normal)) * area


def polygon_area(vertices: npt.ArrayLike, normal: npt.ArrayLike | None = None) -> np.ndarray:
    """Area of polygons (Eq. B.31, Figs. B.15, B.16).

    2-D: the sum over edges of Eq. B.31, 1/2 sum(x_i y_(i+1) - x_(i+1) y_i).
    As printed, B.31 (area under each edge, (y_i + y_(i+1))/2 (x_(i+1) - x_i))
    is positive for clockwise polygons; it is negated here so that
    counter-clockwise is positive, as for :func:`triangle_area`.

    3-D: as the text after Fig. B.16 says, a fan of triangles from the first
    vertex to every other edge, each signed against ``normal`` as in
    :func:`triangle_area`.  Without ``normal`` Newell's normal is used and
    the unsigned area returned.

    Parameters
    ----------
    vertices : (..., n, 2) or (..., n, 3) array_like
        Polygons of ``n >= 3`` vertices in order round the boundary.
    normal : (..., 3) array_like, optional
        Non-zero reference normals for signing 3-D areas; not allowed with
        2-D vertices.

    Returns
    -------
    (...) ndarray
        The areas: signed in 2-D and with ``normal``, unsigned otherwise.

    Raises
    ------
    InvalidInputError
        If a polygon has fewer than 3 vertices, they are neither 2-D nor 3-D,
        an entry is NaN or infinite, or ``normal`` is given with 2-D vertices.
    DegenerateGeometryError
        If ``normal`` is zero.

    Examples
    --------
    >>> from animtools import maths
    >>> rectangle = [[0, 0], [2, 0], [2, 1], [0, 1]]
    >>> float(maths.polygon_area(rectangle)), float(maths.polygon_area(rectangle[::-1]))
    (2.0, -2.0)
    >>> raised = [[0, 0, 1], [2, 0, 1], [2, 1, 1], [0, 1, 1]]
    >>> float(maths.polygon_area(raised, normal=[0, 0, -1]))
    -2.0
    """
    vertices = _polygon_vertices(vertices)
    # The area is translation invariant; measuring from the first vertex
    # keeps the products small for a polygon far from the origin.
    relative = vertices - vertices[..., :1, :]
    if vertices.shape[-1] == 2:
        if normal is not None:
            raise InvalidInputError(
                "normal is only used with 3-D vertices; 2-D areas are signed "
                "counter-clockwise positive"
            )
        x, y = relative[..., 0], relative[..., 1]
        x_next, y_next = np.roll(x, -1, axis=-1), np.roll(y, -1, axis=-1)
        return 0.5 * np.sum(x * y_next - x_next * y, axis=-1)
    fan = np.cross(relative[..., 1:-1, :], relative[..., 2:, :])
    if normal is None:
        reference = _newell_normal(vertices)
    else:
        reference = _normal_argument(normal, vertices.shape[:-2])
    signs = np.sign(np.sum(fan * reference[..., None, :], axis=-1))
    area = 0.5 * np.sum(signs * vector_norm(fan), axis=-1)
    return np.abs(area) if normal is None else area


# ---------------------------------------------------------------------------
# B.2.8 cosine rule


def interior_angle(a: npt.ArrayLike, b: npt.ArrayLike, c: npt.ArrayLike) -> np.ndarray:
    """Interior angle at vertex ``b`` of triangle (a, b, c) by the cosine rule (Fig. B.17).

    cos(phi) = (|A|^2 + |B|^2 - |C|^2) / (2 |A| |B|) with A = a - b,
    B = c - b and C the opposite side a - c; the cosine is clipped to
    [-1, 1] so rounding cannot push arccos out of its domain.

    Parameters
    ----------
    a, b, c : (..., k) array_like
        The triangle's vertices, of any number of components; they
        broadcast.

    Returns
    -------
    (...) ndarray
        Angles in radians, in [0, pi].

    Raises
    ------
    InvalidInputError
        If the sizes differ, the shapes do not broadcast, or an entry is NaN
        or infinite.
    DegenerateGeometryError
        If an edge at ``b`` has zero length.

    Examples
    --------
    >>> from animtools import maths
    >>> round(float(maths.interior_angle([1, 0, 0], [0, 0, 0], [-1, 1, 0])), 6)
    2.356194
    """
    a, b, c = _vector_arguments(None, a=a, b=b, c=c)
    side_to_a = vector_norm(a - b)
    side_to_c = vector_norm(c - b)
    opposite = vector_norm(a - c)
    require_nonzero(side_to_a, "interior_angle: edge from b to a")
    require_nonzero(side_to_c, "interior_angle: edge from b to c")
    cosine = (side_to_a**2 + side_to_c**2 - opposite**2) / (2.0 * side_to_a * side_to_c)
    return np.arccos(np.clip(cosine, -1.0, 1.0))


# ---------------------------------------------------------------------------
# B.2.9 barycentric coordinates


def barycentric(p: npt.ArrayLike, v1: npt.ArrayLike, v2: npt.ArrayLike, v3: npt.ArrayLike) -> np.ndarray:
    """Barycentric coordinates (u1, u2, u3) of points w.r.t. triangles (Fig. B.18).

    Solves P - V1 = u2 (V2 - V1) + u3 (V3 - V1), u1 = 1 - u2 - u3, by least
    squares through the 2x2 normal equations (Gram matrix of the edges).  In
    2-D that is the exact solution; in 3-D it gives the coordinates of the
    orthogonal projection of P onto the triangle's plane.

    Parameters
    ----------
    p : (..., 2) or (..., 3) array_like
        Points.
    v1, v2, v3 : (..., 2) or (..., 3) array_like
        The triangles' vertices, the same size as ``p``; all broadcast.

    Returns
    -------
    (..., 3) ndarray
        ``(u1, u2, u3)``, summing to one, so that
        ``P = u1 V1 + u2 V2 + u3 V3`` (for the projection of P in 3-D).

    Raises
    ------
    InvalidInputError
        If the arguments are not all 2-D or all 3-D, the shapes do not
        broadcast, or an entry is NaN or infinite.
    DegenerateGeometryError
        If a triangle has zero area.

    Examples
    --------
    >>> from animtools import maths
    >>> maths.barycentric([0.25, 0.25], [0, 0], [1, 0], [0, 1]).tolist()
    [0.5, 0.25, 0.25]
    >>> maths.barycentric([0.5, 0.5, 7], [0, 0, 0], [1, 0, 0], [0, 1, 0]).tolist()
    [0.0, 0.5, 0.5]
    """
    p, v1, v2, v3 = _vector_arguments((2, 3), p=p, v1=v1, v2=v2, v3=v3)
    first_edge, second_edge, to_point = v2 - v1, v3 - v1, p - v1
    # Dividing by the longer edge makes the Gram entries O(1), so tiny or
    # huge triangles neither underflow nor overflow in the determinant.
    scale = np.maximum(vector_norm(first_edge), vector_norm(second_edge))[..., None]
    safe_scale = np.where(scale > 0, scale, 1.0)
    first_edge, second_edge, to_point = (
        first_edge / safe_scale,
        second_edge / safe_scale,
        to_point / safe_scale,
    )
    g11 = _dot(first_edge, first_edge)
    g12 = _dot(first_edge, second_edge)
    g22 = _dot(second_edge, second_edge)
    r1 = _dot(to_point, first_edge)
    r2 = _dot(to_point, second_edge)
    determinant = g11 * g22 - g12**2
    degenerate = determinant <= _DEGENERACY_TOLERANCE * g11 * g22
    if np.any(degenerate):
        raise DegenerateGeometryError(
            f"barycentric: triangle has zero area in {np.count_nonzero(degenerate)} "
            f"of {degenerate.size} case(s)"
        )
    u2 = (g22 * r1 - g12 * r2) / determinant
    u3 = (g11 * r2 - g12 * r1) / determinant
    return np.stack([1.0 - u2 - u3, u2, u3], axis=-1)


def _project_to_polygon_plane(vertices, points):
    """2-D coordinates of polygon vertices and points in the polygon's plane."""
    centre = np.mean(vertices, axis=0)
    extent = np.max(vector_norm(vertices - centre))
    normal = _newell_normal(vertices)
    normal_length = vector_norm(normal)
    if normal_length <= _DEGENERACY_TOLERANCE * extent**2:
        raise DegenerateGeometryError("polygon_barycentric: polygon has zero area")
    unit_normal = normal / normal_length
    # Crossing with the coordinate axis least aligned with the normal keeps
    # the in-plane axis far from a zero cross product.
    helper_axis = np.eye(3)[np.argmin(np.abs(unit_normal))]
    first_axis = np.cross(unit_normal, helper_axis)
    first_axis /= vector_norm(first_axis)
    second_axis = np.cross(unit_normal, first_axis)
    basis = np.stack([first_axis, second_axis], axis=-1)
    return (vertices - centre) @ basis, (points - centre) @ basis


def _check_strictly_convex(edges, edge_lengths, orientation):
    """Raise unless every corner of the (2-D) polygon turns the same way."""
    count = len(edges)
    previous_edges = np.roll(edges, 1, axis=0)
    turn_sine = (
        orientation
        * _cross_2d(previous_edges, edges)
        / (np.roll(edge_lengths, 1) * edge_lengths)
    )
    reflex = np.flatnonzero(turn_sine < -_DEGENERACY_TOLERANCE)
    if reflex.size:
        which = (
            f"vertex {reflex[0]} is reflex"
            if reflex.size == 1
            else f"vertices {', '.join(map(str, reflex))} are reflex"
        )
        raise DegenerateGeometryError(
            f"polygon_barycentric needs a strictly convex polygon: {which}"
        )
    flat = np.flatnonzero(np.abs(turn_sine) <= _DEGENERACY_TOLERANCE)
    if flat.size:
        raise DegenerateGeometryError(
            "polygon_barycentric needs a strictly convex polygon: vertex "
            f"{flat[0]} is collinear with its neighbours"
        )
    # All corners turning one way still allows a star polygon that winds
    # twice; a convex polygon turns through exactly 2 pi in total.
    turning = np.arctan2(
        orientation * _cross_2d(previous_edges, edges), _dot(previous_edges, edges)
    )
    if np.sum(turning) > 3.0 * np.pi:
        raise DegenerateGeometryError(
            "polygon_barycentric needs a strictly convex polygon: the "
            f"{count} vertices wind around more than once (self-intersecting)"
        )


def _single_polygon_and_points(p, vertices):
    """Checked ``vertices`` (n, 2 or 3) of one polygon and ``p`` of the same size."""
    vertices = _polygon_vertices(vertices)
    if vertices.ndim != 2:
        raise InvalidInputError(
            f"vertices must be a single polygon (n, 2) or (n, 3), got shape {vertices.shape}"
        )
    size = vertices.shape[1]
    p = as_float_array(p, "p", trailing=(None,))
    if p.shape[-1] != size:
        raise InvalidInputError(
            f"p must have trailing size {size} to match vertices {vertices.shape}, "
            f"got shape {p.shape}"
        )
    return vertices, p


def _unit_plane_coordinates(vertices, p):
    """2-D polygon and points, centred on the polygon and divided by its extent."""
    if vertices.shape[1] == 3:
        plane_vertices, plane_points = _project_to_polygon_plane(vertices, p)
    else:
        plane_vertices, plane_points = vertices, p
    # Working in units of the polygon's size makes the tolerances of
    # polygon_barycentric absolute and keeps products of areas far from
    # overflow or underflow.
    centre = np.mean(plane_vertices, axis=0)
    extent = np.max(vector_norm(plane_vertices - centre))
    if extent == 0:
        raise DegenerateGeometryError("polygon_barycentric: polygon has zero area")
    return (plane_vertices - centre) / extent, (plane_points - centre) / extent


def _oriented_convex_edges(polygon):
    """Edges (n, 2), their lengths and the orientation (+1 counter-clockwise) of a 2-D polygon.

    Raises DegenerateGeometryError for a zero-length edge, a zero area or a
    polygon that is not strictly convex.
    """
    count = len(polygon)
    edges = np.roll(polygon, -1, axis=0) - polygon
    edge_lengths = vector_norm(edges)
    zero_edges = np.flatnonzero(edge_lengths == 0)
    if zero_edges.size:
        start = zero_edges[0]
        raise DegenerateGeometryError(
            f"polygon_barycentric: edge from vertex {start} to vertex "
            f"{(start + 1) % count} has zero length"
        )
    signed_area = 0.5 * np.sum(_cross_2d(polygon, np.roll(polygon, -1, axis=0)))
    if abs(signed_area) <= _DEGENERACY_TOLERANCE:
        raise DegenerateGeometryError("polygon_barycentric: polygon has zero area")
    # Clockwise polygons flip the sign of every area; multiplying by the
    # orientation makes all of them positive inside.
    orientation = np.sign(signed_area)
    _check_strictly_convex(edges, edge_lengths, orientation)
    return edges, edge_lengths, orientation


def _point_edge_areas(polygon, points, orientation):
    """Areas A_i(P) of the triangles (P, V_i, V_(i+1)), shape (..., n), positive inside."""
    to_vertices = polygon - points[..., None, :]
    return 0.5 * orientation * _cross_2d(to_vertices, np.roll(to_vertices, -1, axis=-2))


def _normalised_wachspress_weights(edges, edge_area, on_edge, orientation):
    """Wachspress weights C_i / (A_(i-1) A_i) summing to one, and where their sum vanishes.

    Points on an edge get placeholder weights (their A_i is replaced by 1);
    ``on_pole`` (..., 1) marks points whose weights could not be normalised.
    """
    corner_area = 0.5 * orientation * _cross_2d(np.roll(edges, 1, axis=0), edges)
    safe_area = np.where(on_edge, 1.0, edge_area)
    weights = corner_area / (np.roll(safe_area, 1, axis=-1) * safe_area)
    total = np.sum(weights, axis=-1, keepdims=True)
    # Inside, every weight is positive; outside, terms of both signs can
    # cancel, and where the sum is rounding noise the point is on a pole.
    magnitude = np.sum(np.abs(weights), axis=-1, keepdims=True)
    on_pole = np.abs(total) <= _DEGENERACY_TOLERANCE * magnitude
    return weights / np.where(on_pole, 1.0, total), on_pole


def _interpolation_along_nearest_edge(polygon, points, edges, edge_lengths, distance_to_edge, on_edge):
    """Weights (..., n) interpolating linearly along the nearest edge a point lies on.

    On (the line of) edge k only w_k and w_(k+1) survive in the limit, and
    linear precision forces them to be the linear interpolation along it.
    Rows of points on no edge are meaningless.
    """
    count = len(polygon)
    nearest_edge = np.argmin(np.where(on_edge, distance_to_edge, np.inf), axis=-1)
    edge_start = polygon[nearest_edge]
    edge_vector = edges[nearest_edge]
    along = _dot(points - edge_start, edge_vector) / edge_lengths[nearest_edge] ** 2
    vertex_index = np.arange(count)
    is_edge_start = vertex_index == nearest_edge[..., None]
    is_edge_end = vertex_index == (nearest_edge[..., None] + 1) % count
    return (1.0 - along)[..., None] * is_edge_start + along[..., None] * is_edge_end


def polygon_barycentric(p: npt.ArrayLike, vertices: npt.ArrayLike) -> np.ndarray:
    """Generalised barycentric (Wachspress) coordinates in a convex polygon (B.2.9).

    B.2.9 notes that triangle barycentric coordinates extend "by a direct
    generalization" to convex polygons; Wachspress coordinates are that
    extension: w_i = C_i / (A_(i-1)(P) A_i(P)), normalised to sum to one,
    where C_i is the area of the corner triangle (V_(i-1), V_i, V_(i+1)) and
    A_i(P) the area of (P, V_i, V_(i+1)).  They are positive inside, linear
    along edges, reproduce P (sum w_i V_i = P) and equal barycentric
    coordinates on a triangle.  Points on an edge (where A_i = 0 makes the
    formula 0/0) get linear interpolation along that edge, so a vertex gets
    a unit vector.  Outside the polygon the rational extension is returned.

    Parameters
    ----------
    p : (..., 2) or (..., 3) array_like
        Points, the same size as the vertices.
    vertices : (n, 2) or (n, 3) array_like
        One strictly convex polygon, planar if 3-D, in either orientation.
        3-D polygons and points are projected orthogonally onto the plane of
        Newell's normal.

    Returns
    -------
    (..., n) ndarray
        One weight per vertex for each point, summing to one.

    Raises
    ------
    InvalidInputError
        If ``vertices`` is not a single polygon of at least 3 vertices in 2-D
        or 3-D, ``p`` does not match its size, or an entry is NaN or
        infinite.
    DegenerateGeometryError
        If the polygon is concave (naming the reflex vertex), has collinear
        corners or zero-length edges, intersects itself or has zero area, or
        a point outside lies on a pole of the coordinates.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> weights = maths.polygon_barycentric([0.25, 0.5], square)
    >>> np.round(weights, 6).tolist()
    [0.375, 0.125, 0.125, 0.375]
    >>> np.round(weights @ square, 6).tolist()
    [0.25, 0.5]
    >>> np.round(maths.polygon_barycentric([[0.5, 0], [1, 1]], square), 6).tolist()
    [[0.5, 0.5, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
    """
    vertices, p = _single_polygon_and_points(p, vertices)
    polygon, points = _unit_plane_coordinates(vertices, p)
    edges, edge_lengths, orientation = _oriented_convex_edges(polygon)
    edge_area = _point_edge_areas(polygon, points, orientation)
    distance_to_edge = 2.0 * np.abs(edge_area) / edge_lengths
    on_edge = distance_to_edge <= _DEGENERACY_TOLERANCE
    weights, on_pole = _normalised_wachspress_weights(edges, edge_area, on_edge, orientation)
    edge_weights = _interpolation_along_nearest_edge(
        polygon, points, edges, edge_lengths, distance_to_edge, on_edge
    )
    use_edge = np.any(on_edge, axis=-1, keepdims=True)
    undefined = on_pole[..., 0] & ~use_edge[..., 0]
    if np.any(undefined):
        raise DegenerateGeometryError(
            f"polygon_barycentric: {np.count_nonzero(undefined)} point(s) outside the "
            "polygon lie on a pole of the Wachspress coordinates"
        )
    return np.where(use_edge, edge_weights, weights)
