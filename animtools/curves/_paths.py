"""Motion along spline paths: the curve through points, travel at a chosen speed,
and orientations that follow the tangent (B.5, B.8.1).
"""

import numpy as np
import numpy.typing as npt

from . import _arclength as arclength
from ..maths import quaternions
from . import _splines as splines
from . import _tcb as tcb
from .._arrays import as_float_array, describe, vector_norm
from ..errors import DegenerateGeometryError, InvalidInputError

__all__ = [
    "arc_length_table",
    "follow_rotations",
    "PATH_KINDS",
    "path_spline",
    "travel",
]

#: Every kind of path :func:`path_spline` builds.
PATH_KINDS = ("catmull_rom", "centripetal", "chordal", "tcb", "bisector", "relative_length",
              "blended_parabolas", "b_spline")


def path_spline(points: npt.ArrayLike, kind: str = "catmull_rom", closed: bool = False,
                tension: npt.ArrayLike = 0.0, continuity: npt.ArrayLike = 0.0,
                bias: npt.ArrayLike = 0.0) -> splines.BezierSpline:
    """The spline of ``kind`` through (or, for 'b_spline', guided by) ``points``.

    Parameters
    ----------
    points : (n, d) array_like
        Points of the path, usually (n, 3).
    kind : str, optional
        One of :data:`PATH_KINDS`: 'catmull_rom' is uniform (B.75, B.76);
        'centripetal' and 'chordal' space the knots by chord length to the
        power 1/2 and 1; 'tcb' takes per-point tension, continuity and bias
        (B.88) on uniform knots; 'bisector' and 'relative_length' are the
        tangent variants of Fig. B.40 and Eqs. B.78-B.79;
        'blended_parabolas' is B.5.8; 'b_spline' the approximating uniform
        cubic B-spline of Eq. B.89.
    closed : bool, optional
        Join the last point to the first (not for blended parabolas and
        B-splines).
    tension, continuity, bias : float or (n,) array_like, optional
        Per-point parameters in [-1, 1], for ``kind='tcb'`` only.

    Returns
    -------
    BezierSpline
        The path; its knots are 0, 1, ..., except for 'centripetal' and
        'chordal', whose knots are cumulative chord lengths to the power.

    Raises
    ------
    InvalidInputError
        If ``points`` is not (n, d) or not finite, ``kind`` is unknown, a
        blended-parabola or B-spline path is to be closed, or there are too
        few points for ``kind``.
    DegenerateGeometryError
        If consecutive points coincide where ``kind`` needs them distinct.

    Examples
    --------
    >>> from animtools import curves
    >>> path = curves.path_spline([[0, 0, 0], [1, 1, 0], [2, 0, 0], [3, 1, 0]])
    >>> path.knots.tolist(), path.control.shape
    ([0.0, 1.0, 2.0, 3.0], (3, 4, 3))
    >>> path.evaluate(1.0).tolist()
    [1.0, 1.0, 0.0]
    >>> curves.path_spline([[0, 0], [1, 0], [1, 1]], kind="chordal", closed=True).knots.shape
    (4,)
    """
    points = as_float_array(points, "points", trailing=(None,))
    if points.ndim != 2:
        raise InvalidInputError(f"points must be (n, d), got shape {points.shape}")
    if kind not in PATH_KINDS:
        raise InvalidInputError(f"kind must be one of {PATH_KINDS}, got {describe(kind)}")
    if closed:
        if kind in ("blended_parabolas", "b_spline"):
            raise InvalidInputError(f"a {kind.replace('_', ' ')} path cannot be closed")
        points = np.concatenate([points, points[:1]])
    end = "closed" if closed else "natural"
    if kind == "catmull_rom":
        return splines.catmull_rom(points, end=end)
    if kind in ("bisector", "relative_length"):
        return splines.catmull_rom(points, end=end, tangents=kind)
    if kind == "centripetal":
        return splines.nonuniform_catmull_rom(points, alpha=0.5, end=end)
    if kind == "chordal":
        return splines.nonuniform_catmull_rom(points, alpha=1.0, end=end)
    if kind == "tcb":
        count = points.shape[0]
        per_point = [np.broadcast_to(np.asarray(p, dtype=np.float64), (count - closed,)) for p in (tension, continuity, bias)]
        if closed:
            per_point = [np.concatenate([p, p[:1]]) for p in per_point]
        return tcb.kochanek_bartels(np.arange(count, dtype=np.float64), points, *per_point, end=end)
    if kind == "blended_parabolas":
        return splines.blended_parabolas(points)
    return splines.b_spline(points)


def arc_length_table(spline: splines.BezierSpline, subdivisions: int = 16) -> arclength.ArcLengthTable:
    """Arc-length table of a spline (Fig. B.55 per piece, knots as breakpoints).

    Parameters
    ----------
    spline : BezierSpline
        The curve; its first derivative is integrated.
    subdivisions : int, optional
        Pieces per knot interval.

    Returns
    -------
    ArcLengthTable
        The table over the spline's knots.

    Examples
    --------
    >>> from animtools import curves
    >>> line = curves.path_spline([[0, 0, 0], [1, 0, 0], [3, 0, 0]])
    >>> round(curves.arc_length_table(line).total_length, 6)
    3.0
    """
    return arclength.ArcLengthTable(lambda u: spline.evaluate(u, 1), spline.knots, subdivisions=subdivisions)


def travel(spline: splines.BezierSpline, count: int, timing: str = "constant", ease_in: float = 0.0,
           ease_out: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Positions and unit tangents at ``count`` evenly spaced times along the whole path.

    Where the path stops (a cusp) the tangent is the last direction seen.

    Parameters
    ----------
    spline : BezierSpline
        The path, (n, d) points.
    count : int
        Number of samples, at least 2; the first and last are the ends.
    timing : {'constant', 'parabolic', 'sine'}, optional
        Speed profile as in :func:`retime`: equal arc length per step, ease
        in over ``ease_in`` and out over ``ease_out`` (fractions of the
        duration), or sinusoidal ease.
    ease_in, ease_out : float, optional
        For ``timing='parabolic'`` only.

    Returns
    -------
    positions : (count, d) ndarray
        Points on the path.
    tangents : (count, d) ndarray
        Unit direction of travel at each point.

    Raises
    ------
    InvalidInputError
        If ``count < 2`` or the timing arguments are invalid.
    DegenerateGeometryError
        If the path has zero length.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> line = curves.path_spline([[0, 0, 0], [1, 0, 0], [3, 0, 0]])
    >>> positions, tangents = curves.travel(line, 5)
    >>> np.round(positions[:, 0], 6).tolist()
    [0.0, 0.75, 1.5, 2.25, 3.0]
    >>> tangents[2].tolist()
    [1.0, 0.0, 0.0]
    """
    if count < 2:
        raise InvalidInputError(f"travel needs at least 2 samples, got {count}")
    table = arc_length_table(spline)
    if table.total_length == 0:
        raise DegenerateGeometryError("the path has zero length")
    times = np.linspace(0.0, 1.0, count)
    parameters = arclength.retime(table, times, mode=timing, ease_in=ease_in, ease_out=ease_out)
    positions = spline.evaluate(parameters)
    velocity = spline.evaluate(parameters, 1)
    speed = vector_norm(velocity)[:, None]
    # Where the path stops (a cusp) keep the last direction seen.
    tangents = np.divide(velocity, speed, out=np.zeros_like(velocity), where=speed > 0)
    for index in np.flatnonzero(speed[:, 0] == 0):
        tangents[index] = tangents[index - 1] if index else tangents[np.argmax(speed[:, 0] > 0)]
    return positions, tangents


def follow_rotations(tangents: npt.ArrayLike, up: npt.ArrayLike = (0.0, 0.0, 1.0)) -> np.ndarray:
    """Quaternions turning +Y along each tangent with +Z as near ``up`` as possible.

    The frame is [right, forward, up'] with right = forward x up; where the
    tangent is parallel to ``up`` the previous frame's right vector is kept.
    Consecutive quaternions are put in one hemisphere (Eq. B.58) so keys
    interpolate without flips.

    Parameters
    ----------
    tangents : (n, 3) array_like
        Directions of travel, e.g. from :func:`travel`; any non-zero length.
    up : (3,) or (n, 3) array_like, optional
        The up direction, +Z by default.

    Returns
    -------
    (n, 4) ndarray
        Unit quaternions ``(w, x, y, z)``.

    Raises
    ------
    InvalidInputError
        If an argument is not (..., 3) or not finite.
    DegenerateGeometryError
        If every tangent is parallel to ``up``.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import curves
    >>> from animtools.maths import quaternions
    >>> tangents = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    >>> rotations = curves.follow_rotations(tangents)
    >>> rotations.shape
    (2, 4)
    >>> bool(np.allclose(quaternions.rotate_vectors(rotations, [0.0, 1.0, 0.0]), tangents))
    True
    """
    forward = as_float_array(tangents, "tangents", trailing=(3,))
    up = np.broadcast_to(as_float_array(up, "up", trailing=(3,)), forward.shape)
    right = np.cross(forward, up)
    length = vector_norm(right)
    if np.all(length < 1e-9):
        raise DegenerateGeometryError("every tangent is parallel to the up vector; choose another up")
    for index in np.flatnonzero(length < 1e-9):
        source = index - 1 if index else int(np.argmax(length >= 1e-9))
        right[index] = right[source]
        length[index] = length[source]
    right = right / length[:, None]
    true_up = np.cross(right, forward)
    rotations = quaternions.from_matrix(np.stack([right, forward, true_up], axis=-1))
    for index in range(1, len(rotations)):
        rotations[index] = quaternions.hemisphere_of(rotations[index], rotations[index - 1])
    return rotations
