"""DH frames from joint axis lines: the construction of Parent's B.4.4.

Given the world axis line of every joint (a point on it and a direction),
:func:`frames_from_axes` places one frame per joint with its z-axis on the
line (B.4.4 step 1), its x-axis along the common perpendicular to the next
line (step 2) and its y-axis by the right-hand rule (step 3), and reads the
DH table off those frames.  :func:`joint_axes` is the inverse direction: the
world axis lines of a chain at some ``q``.

Numbering follows the modified convention of :mod:`animtools.kinematics`
(Eq. B.63): frame i sits on joint i's axis and x_i is the perpendicular from
z_i to z_{i+1}, so row i+1 holds the length a_i and twist alpha_i of that
perpendicular, and row i holds d_i, theta_i measured along z_i from x_{i-1}
to x_i.  Standard DH tables are obtained from the same frames through
:meth:`~animtools.kinematics.DHChain.converted`.
"""

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, cross3, describe, unit_vectors, vector_norm
from ..errors import InvalidInputError
from ._chains import CONVENTIONS, JOINT_TYPES, DHChain, Joint

__all__ = ["frames_from_axes", "joint_axes"]


def joint_axes(chain: DHChain, q: npt.ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
    """World joint axis lines of ``chain`` at ``q``, the input of :func:`frames_from_axes`.

    Parameters
    ----------
    chain : DHChain
        The chain.
    q : (..., n) array_like, optional
        Joint variables; zeros by default.

    Returns
    -------
    points : (..., n, 3) ndarray
        A point on each joint's axis: the origin of the frame whose z-axis
        it is (frame i in the modified convention, frame i-1 in the
        standard one).
    directions : (..., n, 3) ndarray
        That z-axis, the unit direction about which positive q turns
        right-handedly (or along which it slides).

    Raises
    ------
    InvalidInputError
        If ``chain`` is not a :class:`DHChain` or ``q`` is invalid.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import kinematics
    >>> points, directions = kinematics.joint_axes(kinematics.planar_arm([1.0, 0.5]), [np.pi / 2, 0.0])
    >>> print(np.round(points, 6) + 0.0)
    [[0. 0. 0.]
     [0. 1. 0.]]
    >>> directions.tolist()
    [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]
    """
    if not isinstance(chain, DHChain):
        raise InvalidInputError(f"chain must be a DHChain, got {type(chain).__name__}")
    frames = chain.forward(np.zeros(chain.n) if q is None else q)
    axis_frames = frames[..., 1:, :, :] if chain.convention == "modified" else frames[..., :-1, :, :]
    return axis_frames[..., :3, 3].copy(), axis_frames[..., :3, 2].copy()


def _some_perpendicular(z):
    # Crossing with the world axis least aligned with z keeps the result
    # well away from zero, whatever z is.
    helper = np.zeros(3)
    helper[np.argmin(np.abs(z))] = 1.0
    x = cross3(z, helper)
    return x / vector_norm(x)


def _perpendicular_part(v, z):
    # Re-orthogonalising stops rounding in "x is perpendicular to z" from
    # accumulating along a chain of inherited x-axes.
    v = v - (v @ z) * z
    return v / vector_norm(v)


def _per_joint(value, n, what, default, allowed=None):
    if value is None:
        return [default(i) for i in range(n)]
    if isinstance(value, str):
        value = [value] * n if allowed is not None else None
    try:
        items = list(value)
    except TypeError:
        items = None
    if items is None or len(items) != n:
        raise InvalidInputError(f"{what} must be one string per axis ({n}), got {describe(value)}")
    for i, item in enumerate(items):
        if not isinstance(item, str):
            raise InvalidInputError(f"{what}[{i}] must be a string, got {describe(item)}")
        if allowed is not None and item not in allowed:
            raise InvalidInputError(f"{what}[{i}] must be one of {list(allowed)}, got {describe(item)}")
    return items


def _rigid_inverse(m):
    out = np.eye(4)
    out[:3, :3] = m[:3, :3].T
    out[:3, 3] = -m[:3, :3].T @ m[:3, 3]
    return out


def _axis_lines(points, directions):
    # The points and directions of n >= 1 axis lines, checked as one table.
    points = as_float_array(points, "points", trailing=(3,))
    directions = as_float_array(directions, "directions", trailing=(3,))
    if points.ndim != 2:
        raise InvalidInputError(f"points must have shape (n, 3), got shape {points.shape}")
    if directions.shape != points.shape:
        raise InvalidInputError(f"directions must have the shape of points {points.shape}, got {directions.shape}")
    if points.shape[0] < 1:
        raise InvalidInputError("frames_from_axes needs at least one joint axis, got none")
    return points, directions


def _positive_tolerance(tolerance):
    try:
        tolerance = float(tolerance)
    except (TypeError, ValueError):
        raise InvalidInputError(f"tolerance must be a number, got {describe(tolerance)}") from None
    if not (math.isfinite(tolerance) and tolerance > 0):
        raise InvalidInputError(f"tolerance must be positive and finite, got {describe(tolerance)}")
    return tolerance


def _one_rigid_pose(tool_pose):
    tool_pose = as_float_array(tool_pose, "tool_pose", trailing=(4, 4))
    if tool_pose.shape != (4, 4) or not np.array_equal(tool_pose[3], [0.0, 0.0, 0.0, 1.0]):
        raise InvalidInputError(f"tool_pose must be one homogeneous 4x4 transform, got {tool_pose.tolist()}")
    return tool_pose


class _NeighbourLines(NamedTuple):
    """How each axis line i of n lies against line i+1: arrays over the n-1 pairs.

    ``normal`` is ``z_i x z_{i+1}``, ``sine`` its length and ``cosine`` the
    dot product; ``offset`` runs from point i to point i+1.  For skew pairs
    the common perpendicular meets line i at ``points[i] + foot_on_this * z_i``
    and line i+1 at ``points[i+1] + foot_on_next * z_{i+1}``.
    """

    normal: np.ndarray
    sine: np.ndarray
    cosine: np.ndarray
    offset: np.ndarray
    skew: np.ndarray
    foot_on_this: np.ndarray
    foot_on_next: np.ndarray


def _neighbour_lines(points, z, tolerance):
    """The relative placement of consecutive axis lines, all pairs at once."""
    normal = cross3(z[:-1], z[1:])
    sine = vector_norm(normal)
    cosine = np.sum(z[:-1] * z[1:], axis=-1)
    offset = points[1:] - points[:-1]
    along_this = np.sum(offset * z[:-1], axis=-1)
    along_next = np.sum(offset * z[1:], axis=-1)
    skew = sine > tolerance
    # 1 - cos^2 loses digits for nearly parallel lines; |z x z'|^2 does not.
    denominator = np.where(skew, sine * sine, 1.0)
    foot_on_this = (along_this - cosine * along_next) / denominator
    foot_on_next = (cosine * along_this - along_next) / denominator
    return _NeighbourLines(normal, sine, cosine, offset, skew, foot_on_this, foot_on_next)


def _frame_towards_skew_line(i, points, z, pairs, reach):
    """B.4.4 step 2 for lines i, i+1 that are not parallel: their unique common perpendicular.

    Returns frame i's origin (the perpendicular's foot on line i), its
    x-axis, and the foot on line i+1, where the next frame's origin goes.
    """
    unit_normal = pairs.normal[i] / pairs.sine[i]
    distance = pairs.offset[i] @ unit_normal
    origin = points[i] + pairs.foot_on_this[i] * z[i]
    # Pointing from line i to line i+1 makes a_i > 0; lines that meet keep z_i x z_{i+1}.
    x_axis = unit_normal if abs(distance) <= reach else math.copysign(1.0, distance) * unit_normal
    next_foot = points[i + 1] + pairs.foot_on_next[i] * z[i + 1]
    return origin, x_axis, next_foot


def _frame_towards_parallel_line(i, points, z, foot, previous_x, reach):
    """B.4.4 step 2 for a line i+1 parallel to line i: the perpendicular through ``foot``.

    ``foot`` is where the previous x-axis meets line i (so d_i = 0) and
    ``previous_x`` that x-axis (None for the first line).  Colinear lines
    have no perpendicular of their own and inherit ``previous_x``.
    Returns frame i's origin, its x-axis and the foot on line i+1.
    """
    offset = points[i + 1] - foot
    across = offset - (offset @ z[i]) * z[i]
    if vector_norm(across) > reach:
        x_axis = _perpendicular_part(across, z[i])
    elif previous_x is None:
        x_axis = _some_perpendicular(z[i])
    else:
        x_axis = _perpendicular_part(previous_x, z[i])
    # The foot on the next line is the projection of this origin onto
    # it: along x_i for parallel lines, the same point for colinear ones.
    next_foot = points[i + 1] + ((foot - points[i + 1]) @ z[i + 1]) * z[i + 1]
    return foot, x_axis, next_foot


def _frames_on_common_perpendiculars(points, z, pairs, reach):
    """Origins and x-axes (n, 3) of the frames on the n lines (B.4.4 step 2).

    Frame i's x-axis runs along the common perpendicular of lines i and
    i+1 and its origin is that perpendicular's foot on line i; the last
    frame keeps the previous x-axis where it meets the last line.
    """
    n = len(points)
    origins = np.empty((n, 3))
    x_axes = np.empty((n, 3))
    # Where the previous x-axis meets line i: d_i = 0 puts the origin there.
    foot = points[0]
    for i in range(n - 1):
        if pairs.skew[i]:
            origins[i], x_axes[i], foot = _frame_towards_skew_line(i, points, z, pairs, reach)
        else:
            previous_x = x_axes[i - 1] if i > 0 else None
            origins[i], x_axes[i], foot = _frame_towards_parallel_line(i, points, z, foot, previous_x, reach)
    origins[-1] = foot
    x_axes[-1] = _some_perpendicular(z[0]) if n == 1 else _perpendicular_part(x_axes[-2], z[-1])
    return origins, x_axes


def _dh_rows_between_frames(origins, x_axes, z, pairs):
    """The DH rows (a, alpha, d, theta) of the n frames, row 1 all zeros (Eq. B.63).

    Each row is the screw from one frame to the next: a along x_{i-1},
    alpha about it, d along z_i, theta about it.
    """
    step = origins[1:] - origins[:-1]
    a = np.sum(step * x_axes[:-1], axis=-1)
    alpha = np.arctan2(np.sum(pairs.normal * x_axes[:-1], axis=-1), pairs.cosine)
    d = np.sum(step * z[1:], axis=-1)
    theta = np.arctan2(np.sum(cross3(x_axes[:-1], x_axes[1:]) * z[1:], axis=-1),
                       np.sum(x_axes[:-1] * x_axes[1:], axis=-1))
    return [(0.0, 0.0, 0.0, 0.0)] + list(zip(a.tolist(), alpha.tolist(), d.tolist(), theta.tolist()))


def _chain_through_frames(rows, types, names, origin, x_axis, z_axis, tool_pose):
    """The modified-convention chain whose frame 0 (= frame 1) is the first frame.

    The right-hand rule completes the first frame (B.4.4 step 3); the tool
    is ``tool_pose`` relative to the last frame, or the last frame itself.
    """
    joints = tuple(Joint(a=a, alpha=alpha, d=d, theta=theta, type=kind, name=name)
                   for (a, alpha, d, theta), kind, name in zip(rows, types, names))
    base = np.eye(4)
    base[:3, 0], base[:3, 1], base[:3, 2], base[:3, 3] = x_axis, cross3(z_axis, x_axis), z_axis, origin
    chain = DHChain(joints, "modified", base, np.eye(4), "from joint axes (B.4.4)")
    if tool_pose is None:
        return chain
    # Against the chain's own last frame, so that its rounding cancels.
    tool = _rigid_inverse(chain.forward(np.zeros(len(joints)))[-1]) @ tool_pose
    tool[3] = (0.0, 0.0, 0.0, 1.0)
    return chain.replace(tool=tool)


def frames_from_axes(points: npt.ArrayLike, directions: npt.ArrayLike,
                     types: str | Sequence[str] | None = None, names: Sequence[str] | None = None,
                     convention: str = "modified", tolerance: float = 1e-9, *,
                     tool_pose: npt.ArrayLike | None = None) -> DHChain:
    """A DH chain whose joints move about (or along) given world lines (B.4.4).

    Joint i's axis is the line through ``points[i]`` along ``directions[i]``,
    and positive q_i turns right-handedly about that direction (or slides
    along it).  Frames, modified numbering (B.4.4 steps 1-3):

    * z_i is the unit direction of line i (step 1).
    * x_i is the common perpendicular from line i to line i+1 (step 2) and
      the origin of frame i is its foot on line i.  Skew lines have a
      unique perpendicular; x_i points from line i to line i+1, so
      ``a_i > 0``.  Intersecting lines get ``x_i = z_i x z_{i+1}`` through
      the intersection, ``a_i = 0``.  Parallel lines have a family of
      perpendiculars: the one through the foot of x_{i-1} is taken, so
      ``d_i = 0``.  Colinear lines keep ``x_i = x_{i-1}`` (``a_i = 0``,
      ``alpha_i`` 0, or pi if the directions are opposite).
    * Frame 0 coincides with frame 1 (so row 1 is all zeros and the world
      pose of frame 1 at q = 0 is ``base``); the last frame keeps the
      previous x-axis and sits where it meets the last line (zero angle and
      displacement), as the text before step 1 says.  For lack of a
      previous x-axis, frame 1's origin on a line parallel to the next one
      is ``points[0]``, and a lone or colinear first line gets some x
      perpendicular to it.

    Because every frame is placed at the input pose, the joint offsets
    (``theta`` for revolute, ``d`` for prismatic joints) make q = 0 that
    pose.

    ``convention="standard"`` returns the same mechanism as standard DH rows
    (same base, tool and joint axes; standard frame i then sits where x_i
    meets line i+1).

    Parameters
    ----------
    points : (n, 3) array_like
        A point on each joint's axis line, n >= 1.
    directions : (n, 3) array_like
        Each line's direction, any length but zero.
    types : str or sequence of str, optional
        ``"revolute"`` or ``"prismatic"``: one for all joints or one per
        joint; None makes all revolute.
    names : sequence of str, optional
        One name per joint; by default ``joint1 .. jointn``.
    convention : {"modified", "standard"}, optional
        The convention of the returned rows.
    tolerance : float, optional
        Lines count as parallel when the sine of their angle is at most
        this, and as meeting when they pass within this times
        ``max(1, largest |coordinate|)`` of each other.
    tool_pose : (4, 4) array_like, optional
        A world pose of the tool at q = 0; the chain's ``tool`` is set so
        that ``tool_pose(0)`` returns it.  Without it the tool frame is the
        last frame.

    Returns
    -------
    DHChain
        Base at frame 1's pose, q = 0 at the input pose.

    Raises
    ------
    DegenerateGeometryError
        For a zero direction.
    InvalidInputError
        For wrong shapes, non-finite numbers, no axes, an unknown type or
        convention, a wrong number of types or names, or a tolerance that
        is not positive.

    Examples
    --------
    Three parallel vertical axes 1 and 0.5 apart make the planar arm's rows:

    >>> import numpy as np
    >>> from animtools import kinematics
    >>> arm = kinematics.frames_from_axes([[0, 0, 0], [1, 0, 0], [1.5, 0, 0]], [[0, 0, 1]] * 3)
    >>> [(joint.name, joint.a, joint.d) for joint in arm.joints]
    [('joint1', 0.0, 0.0), ('joint2', 1.0, 0.0), ('joint3', 0.5, 0.0)]

    The axis lines of any chain at any pose rebuild the same mechanism:

    >>> ur5 = kinematics.PRESETS["ur5"]
    >>> q = np.linspace(-1.0, 1.0, 6)
    >>> points, directions = kinematics.joint_axes(ur5, q)
    >>> rebuilt = kinematics.frames_from_axes(points, directions, tool_pose=ur5.tool_pose(q))
    >>> bool(np.allclose(rebuilt.tool_pose(np.full(6, 0.3)), ur5.tool_pose(q + 0.3)))
    True
    """
    points, directions = _axis_lines(points, directions)
    n = points.shape[0]
    if convention not in CONVENTIONS:
        raise InvalidInputError(f"convention must be 'modified' or 'standard', got {describe(convention)}")
    tolerance = _positive_tolerance(tolerance)
    types = _per_joint(types, n, "types", lambda i: "revolute", JOINT_TYPES)
    names = _per_joint(names, n, "names", lambda i: f"joint{i + 1}")
    if tool_pose is not None:
        tool_pose = _one_rigid_pose(tool_pose)

    z = unit_vectors(directions, "directions")  # step 1
    reach = tolerance * max(1.0, float(np.max(np.abs(points))))
    pairs = _neighbour_lines(points, z, tolerance)
    origins, x_axes = _frames_on_common_perpendiculars(points, z, pairs, reach)
    rows = _dh_rows_between_frames(origins, x_axes, z, pairs)
    chain = _chain_through_frames(rows, types, names, origins[0], x_axes[0], z[0], tool_pose)
    return chain.converted(convention)
