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

import numpy as np

from .._arrays import as_float_array, cross3, describe, unit_vectors, vector_norm
from ..errors import InvalidInputError
from ._chains import CONVENTIONS, JOINT_TYPES, DHChain, Joint

__all__ = ["frames_from_axes", "joint_axes"]


def joint_axes(chain, q=None):
    """World joint axis lines of ``chain`` at ``q`` (zeros by default).

    Returns ``(points, directions)``, each (..., n, 3): the origin of the
    frame whose z-axis is joint i's axis (frame i in the modified
    convention, frame i-1 in the standard one) and that z-axis, the
    direction about which positive q turns right-handedly (or slides).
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


def frames_from_axes(points, directions, types=None, names=None, convention="modified",
                     tolerance=1e-9, *, tool_pose=None):
    """A DH chain whose joints move about (or along) given world lines (B.4.4).

    ``points`` and ``directions`` are (n, 3), n >= 1: joint i's axis is the
    line through ``points[i]`` along ``directions[i]`` (any length but
    zero), and positive q_i turns right-handedly about that direction (or
    slides along it).  ``types`` is None (all revolute), one type for all,
    or one per joint; ``names`` defaults to ``joint1 .. jointn``.

    Frames, modified numbering (B.4.4 steps 1-3):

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
    pose.  Lines count as parallel when the sine of their angle is at most
    ``tolerance``, and as meeting when they pass within ``tolerance`` times
    ``max(1, largest |coordinate|)`` of each other.

    ``convention="standard"`` returns the same mechanism as standard DH rows
    (same base, tool and joint axes; standard frame i then sits where x_i
    meets line i+1).  ``tool_pose``, a world pose of the tool at q = 0,
    sets the chain's ``tool`` so that ``tool_pose(0)`` returns it; without it
    the tool frame is the last frame.

    Raises DegenerateGeometryError for a zero direction and
    InvalidInputError for wrong shapes, non-finite numbers, no axes, an
    unknown type or convention, or a tolerance that is not positive.
    """
    points = as_float_array(points, "points", trailing=(3,))
    directions = as_float_array(directions, "directions", trailing=(3,))
    if points.ndim != 2:
        raise InvalidInputError(f"points must have shape (n, 3), got shape {points.shape}")
    if directions.shape != points.shape:
        raise InvalidInputError(f"directions must have the shape of points {points.shape}, got {directions.shape}")
    n = points.shape[0]
    if n < 1:
        raise InvalidInputError("frames_from_axes needs at least one joint axis, got none")
    if convention not in CONVENTIONS:
        raise InvalidInputError(f"convention must be 'modified' or 'standard', got {describe(convention)}")
    try:
        tolerance = float(tolerance)
    except (TypeError, ValueError):
        raise InvalidInputError(f"tolerance must be a number, got {describe(tolerance)}") from None
    if not (math.isfinite(tolerance) and tolerance > 0):
        raise InvalidInputError(f"tolerance must be positive and finite, got {describe(tolerance)}")
    types = _per_joint(types, n, "types", lambda i: "revolute", JOINT_TYPES)
    names = _per_joint(names, n, "names", lambda i: f"joint{i + 1}")
    if tool_pose is not None:
        tool_pose = as_float_array(tool_pose, "tool_pose", trailing=(4, 4))
        if tool_pose.shape != (4, 4) or not np.array_equal(tool_pose[3], [0.0, 0.0, 0.0, 1.0]):
            raise InvalidInputError(f"tool_pose must be one homogeneous 4x4 transform, got {tool_pose.tolist()}")

    z = unit_vectors(directions, "directions")
    reach = tolerance * max(1.0, float(np.max(np.abs(points))))

    # All consecutive pairs at once: their cross products, sines and the
    # parameters of the feet of their common perpendiculars.
    normal = cross3(z[:-1], z[1:])
    sine = vector_norm(normal)
    cosine = np.sum(z[:-1] * z[1:], axis=-1)
    gap = points[1:] - points[:-1]
    along_this = np.sum(gap * z[:-1], axis=-1)
    along_next = np.sum(gap * z[1:], axis=-1)
    skew = sine > tolerance
    # 1 - cos^2 loses digits for nearly parallel lines; |z x z'|^2 does not.
    denominator = np.where(skew, sine * sine, 1.0)
    s = (along_this - cosine * along_next) / denominator
    t = (cosine * along_this - along_next) / denominator

    origins = np.empty((n, 3))
    xs = np.empty((n, 3))
    # Where the previous x-axis meets line i: d_i = 0 puts the origin there.
    foot = points[0]
    for i in range(n - 1):
        if skew[i]:
            unit_normal = normal[i] / sine[i]
            distance = gap[i] @ unit_normal
            origins[i] = points[i] + s[i] * z[i]
            xs[i] = unit_normal if abs(distance) <= reach else math.copysign(1.0, distance) * unit_normal
            foot = points[i + 1] + t[i] * z[i + 1]
            continue
        origins[i] = foot
        offset = points[i + 1] - foot
        across = offset - (offset @ z[i]) * z[i]
        if vector_norm(across) > reach:
            xs[i] = _perpendicular_part(across, z[i])
        elif i == 0:
            xs[i] = _some_perpendicular(z[i])
        else:
            xs[i] = _perpendicular_part(xs[i - 1], z[i])
        # The foot on the next line is the projection of this origin onto
        # it: along x_i for parallel lines, the same point for colinear ones.
        foot = points[i + 1] + ((foot - points[i + 1]) @ z[i + 1]) * z[i + 1]
    origins[-1] = foot
    xs[-1] = _some_perpendicular(z[0]) if n == 1 else _perpendicular_part(xs[-2], z[-1])

    # The DH rows are the screws between consecutive frames (Eq. B.63):
    # a along x_{i-1}, alpha about it, d along z_i, theta about it.
    step = origins[1:] - origins[:-1]
    a = np.sum(step * xs[:-1], axis=-1)
    alpha = np.arctan2(np.sum(cross3(z[:-1], z[1:]) * xs[:-1], axis=-1), cosine)
    d = np.sum(step * z[1:], axis=-1)
    theta = np.arctan2(np.sum(cross3(xs[:-1], xs[1:]) * z[1:], axis=-1), np.sum(xs[:-1] * xs[1:], axis=-1))
    rows = [(0.0, 0.0, 0.0, 0.0)] + list(zip(a.tolist(), alpha.tolist(), d.tolist(), theta.tolist()))
    joints = tuple(Joint(a=ra, alpha=ral, d=rd, theta=rt, type=kind, name=name)
                   for (ra, ral, rd, rt), kind, name in zip(rows, types, names))

    base = np.eye(4)
    base[:3, 0], base[:3, 1], base[:3, 2], base[:3, 3] = xs[0], cross3(z[0], xs[0]), z[0], origins[0]
    chain = DHChain(joints, "modified", base, np.eye(4), "from joint axes (B.4.4)")
    if tool_pose is not None:
        # Against the chain's own last frame, so that its rounding cancels.
        tool = _rigid_inverse(chain.forward(np.zeros(n))[-1]) @ tool_pose
        tool[3] = (0.0, 0.0, 0.0, 1.0)
        chain = chain.replace(tool=tool)
    return chain.converted(convention)
