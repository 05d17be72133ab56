"""Bone frames for rigging a DH chain (B.4) as an armature.

Each joint becomes one bone whose rest frame is the joint's DH frame at
``q = 0`` and whose posed frame is the same frame with the joint variable
applied, so the variable is a single bone channel: a rotation about the
bone's local z (revolute) or a translation along it (prismatic).  A tool
bone carries the tool frame.

A bone's local y-axis runs along its length, so a bone frame is the DH frame
turned about its own z-axis by a fixed angle (the *correction*) that points
the bone at the next joint.  Because that turn is about z, it commutes with
the joint's rotation ``Rz(q)`` and translation ``Tz(q)``:
``bone(q) = joint_frame(q) @ correction`` for every q.

Which frame carries joint i:

``"modified"`` (Eq. B.63)
    frame i itself, ``base A_1 ... A_i``: its z is joint i's axis and
    ``Rz(theta_i + q_i)`` is the last factor of ``A_i``.
``"standard"``
    frame i-1 screwed along its z-axis by joint i's offset and variable,
    ``frame_{i-1} Rz(theta_i + q) Tz(d_i)`` (or ``Tz(d_i + q)``): the
    standard link transform starts with that screw, so what follows it is
    fixed in the moving link.
"""

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe
from ..errors import InvalidInputError
from ._chains import DHChain
from ..maths import inverse, nearest_rotation

__all__ = ["BoneLayout", "joint_frames", "bone_layout", "posed_bones", "target_in_base", "TOOL_CORRECTION"]

#: The tool bone points along the tool frame's z (the approach direction):
#: Rx(90 degrees) takes the bone's y onto z.
TOOL_CORRECTION = np.array([[1.0, 0.0, 0.0, 0.0],
                            [0.0, 0.0, -1.0, 0.0],
                            [0.0, 1.0, 0.0, 0.0],
                            [0.0, 0.0, 0.0, 1.0]])
TOOL_CORRECTION.setflags(write=False)


class BoneLayout(NamedTuple):
    """Rest frames of the joint bones then the tool bone, in the chain's base space.

    Made by :func:`bone_layout`; :func:`posed_bones` poses it.  The arrays
    are read-only.

    Attributes
    ----------
    rest : (n+1, 4, 4) ndarray
        The bone matrices at ``q = 0``.
    corrections : (n+1, 4, 4) ndarray
        The fixed turns from joint (tool) frame to bone frame:
        ``bone = frame @ correction``.
    lengths : (n+1,) ndarray
        The display lengths, positive.

    Examples
    --------
    >>> from animtools import kinematics
    >>> layout = kinematics.bone_layout(kinematics.planar_arm([1.0, 0.5]))
    >>> layout.rest.shape, layout.corrections.shape, layout.lengths.tolist()
    ((3, 4, 4), (3, 4, 4), [1.0, 0.5, 0.1875])
    """

    rest: np.ndarray
    corrections: np.ndarray
    lengths: np.ndarray


def _screw_z(angle, offset):
    c, s = np.cos(angle), np.sin(angle)
    m = np.zeros(np.shape(angle) + (4, 4))
    m[..., 0, 0], m[..., 0, 1], m[..., 1, 0], m[..., 1, 1] = c, -s, s, c
    m[..., 2, 2] = m[..., 3, 3] = 1.0
    m[..., 2, 3] = offset
    return m


def joint_frames(chain: DHChain, q: npt.ArrayLike) -> np.ndarray:
    """The frame each joint moves about, with every variable applied.

    Joint i rotates about (or slides along) the z-axis of frame i of the
    result, and the result's frame i already includes ``q_i``.  In the
    modified convention these are the DH link frames 1..n of
    :meth:`DHChain.forward`; in the standard one frame i-1 screwed by
    joint i's offset and variable.

    Parameters
    ----------
    chain : DHChain
        The chain.
    q : (..., n) array_like
        Joint variables.

    Returns
    -------
    (..., n, 4, 4) ndarray
        World poses of the joint frames.

    Raises
    ------
    InvalidInputError
        If ``chain`` is not a :class:`DHChain` or ``q`` is invalid.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import kinematics
    >>> frames = kinematics.joint_frames(kinematics.planar_arm([1.0, 0.5]), [0.0, np.pi / 2])
    >>> print(np.round(frames[1], 6) + 0.0)
    [[ 0. -1.  0.  1.]
     [ 1.  0.  0.  0.]
     [ 0.  0.  1.  0.]
     [ 0.  0.  0.  1.]]
    """
    if not isinstance(chain, DHChain):
        raise InvalidInputError(f"chain must be a DHChain, got {type(chain).__name__}")
    frames = chain.forward(q)
    if chain.convention == "modified":
        return frames[..., 1:, :, :]
    q = chain._q(q)
    prismatic = np.array([j.type == "prismatic" for j in chain.joints])
    theta = np.array([j.theta for j in chain.joints]) + np.where(prismatic, 0.0, q)
    d = np.array([j.d for j in chain.joints]) + np.where(prismatic, q, 0.0)
    return frames[..., :-1, :, :] @ _screw_z(theta, d)


def _turn_about_z(direction):
    # The turn about z taking the bone's y-axis (0, 1, 0) onto ``direction``
    # (a unit vector in the frame's xy-plane).
    psi = math.atan2(-direction[0], direction[1])
    return _screw_z(np.float64(psi), 0.0)


def _joint_bones(frames, steps, negligible, minimum_length):
    """Corrections (n, 4, 4) and lengths (n,) of the joint bones.

    Bone i points along ``steps[i]`` (to the next joint) projected onto
    frame i's xy-plane, or along x where that projection is ``negligible``.
    """
    n = len(frames)
    corrections = np.empty((n, 4, 4))
    lengths = np.empty(n)
    for i in range(n):
        local = frames[i, :3, :3].T @ steps[i]
        planar = np.array([local[0], local[1], 0.0])
        extent = float(np.hypot(local[0], local[1]))
        if extent > negligible:
            corrections[i] = _turn_about_z(planar / extent)
            lengths[i] = max(extent, 0.5 * minimum_length)
        else:
            corrections[i] = _turn_about_z(np.array([1.0, 0.0, 0.0]))
            lengths[i] = minimum_length
    return corrections, lengths


def bone_layout(chain: DHChain, minimum_length: float | None = None) -> BoneLayout:
    """Rest frames, corrections and display lengths of the joint and tool bones.

    Joint bone i points from its origin towards the next joint's origin (the
    tool's for the last joint) projected onto the plane normal to its axis,
    and is that long; where the projection vanishes (zero-length links, as
    inside a ball-and-socket joint, B.4.3) it points along the frame's
    x-axis with ``minimum_length``.  The tool bone points along the tool
    frame's z-axis (:data:`TOOL_CORRECTION`) and is ``minimum_length`` long.

    Parameters
    ----------
    chain : DHChain
        The chain to rig.
    minimum_length : float, optional
        Length of bones that have no link to span (and the least length of
        the others is half of it); by default a quarter of the median
        non-zero link length (0.1 for a chain without any).

    Returns
    -------
    BoneLayout
        The n joint bones then the tool bone.

    Raises
    ------
    InvalidInputError
        If ``minimum_length`` is not positive and finite.

    Examples
    --------
    Inside the ball joint of the book's arm the links have zero length, so
    those bones get the minimum length:

    >>> from animtools import kinematics
    >>> layout = kinematics.bone_layout(kinematics.PRESETS["ball_and_socket"])
    >>> layout.lengths.tolist()
    [1.0, 0.25, 0.25, 1.0, 1.0, 0.25]
    """
    frames = joint_frames(chain, np.zeros(chain.n))
    tool = chain.tool_pose(np.zeros(chain.n))
    origins = np.concatenate((frames[:, :3, 3], tool[None, :3, 3]))
    steps = np.diff(origins, axis=0)
    step_lengths = np.linalg.norm(steps, axis=1)
    scale = float(np.max(np.abs(origins - origins[0]))) if len(origins) else 0.0
    negligible = 1e-9 * max(scale, 1.0)
    significant = step_lengths > negligible
    if minimum_length is None:
        minimum_length = 0.25 * float(np.median(step_lengths[significant])) if significant.any() else 0.1
    elif not (math.isfinite(minimum_length) and minimum_length > 0.0):
        raise InvalidInputError(f"minimum_length must be positive and finite, got {describe(minimum_length)}")

    joint_corrections, joint_lengths = _joint_bones(frames, steps, negligible, minimum_length)
    corrections = np.concatenate((joint_corrections, TOOL_CORRECTION[None]))
    lengths = np.append(joint_lengths, minimum_length)
    rest = np.concatenate((frames, tool[None]), axis=0) @ corrections
    for array in (rest, corrections, lengths):
        array.setflags(write=False)
    return BoneLayout(rest, corrections, lengths)


def posed_bones(chain: DHChain, q: npt.ArrayLike, layout: BoneLayout) -> np.ndarray:
    """Bone matrices for joint variables ``q``, joint bones then tool.

    Parameters
    ----------
    chain : DHChain
        The chain ``layout`` was made for.
    q : (..., n) array_like
        Joint variables.
    layout : BoneLayout
        From :func:`bone_layout`; only its corrections are used.

    Returns
    -------
    (..., n+1, 4, 4) ndarray
        ``joint_frames(chain, q)`` and the tool pose, each times its
        correction; at ``q = 0`` this is ``layout.rest``.

    Raises
    ------
    InvalidInputError
        If ``q`` is invalid.

    Examples
    --------
    Turning the shoulder of a planar arm 90 degrees points its bone (local
    y) along world y and carries the elbow bone to (0, 1, 0):

    >>> import numpy as np
    >>> from animtools import kinematics
    >>> arm = kinematics.planar_arm([1.0, 0.5])
    >>> bones = kinematics.posed_bones(arm, [np.pi / 2, 0.0], kinematics.bone_layout(arm))
    >>> print(np.round(bones[0, :3, 1], 6) + 0.0, np.round(bones[1, :3, 3], 6) + 0.0)
    [0. 1. 0.] [0. 1. 0.]
    """
    frames = joint_frames(chain, q)
    tool = chain.tool_pose(q)[..., None, :, :]
    return np.concatenate((frames, tool), axis=-3) @ layout.corrections


def target_in_base(armature_world: npt.ArrayLike, target_world: npt.ArrayLike) -> np.ndarray:
    """Targets given in the world, as rigid poses in the armature's space.

    The chain lives in armature space, so a world pose is taken through the
    armature's inverse world matrix; scale and shear (of either object) are
    then removed by snapping the 3x3 part to the nearest rotation (Eq. B.16),
    since a tool frame can only reach an orthonormal orientation.

    Parameters
    ----------
    armature_world : (..., 4, 4) array_like
        The armature object's world matrix (invertible; scale allowed).
    target_world : (..., 4, 4) array_like
        The target's world matrix; broadcasts against ``armature_world``.

    Returns
    -------
    (..., 4, 4) ndarray
        Rigid poses for :func:`solve_ik`.

    Raises
    ------
    InvalidInputError
        If a matrix is not (..., 4, 4) or not finite.

    Examples
    --------
    An armature at (1, 0, 0) scaled 2 sees a target at (3, 2, 0) at (1, 1, 0):

    >>> import numpy as np
    >>> from animtools import kinematics
    >>> armature = np.diag([2.0, 2.0, 2.0, 1.0])
    >>> armature[:3, 3] = [1.0, 0.0, 0.0]
    >>> target = np.eye(4)
    >>> target[:3, 3] = [3.0, 2.0, 0.0]
    >>> print(np.round(kinematics.target_in_base(armature, target), 6) + 0.0)
    [[1. 0. 0. 1.]
     [0. 1. 0. 1.]
     [0. 0. 1. 0.]
     [0. 0. 0. 1.]]
    """
    armature_world = as_float_array(armature_world, "armature_world", trailing=(4, 4))
    target_world = as_float_array(target_world, "target_world", trailing=(4, 4))
    local = inverse(armature_world) @ target_world
    rigid = np.zeros(local.shape)
    rigid[..., :3, :3] = nearest_rotation(local)
    rigid[..., :3, 3] = local[..., :3, 3]
    rigid[..., 3, 3] = 1.0
    return rigid
