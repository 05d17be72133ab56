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

    ``rest`` (n+1, 4, 4) are the bone matrices at ``q = 0``; ``corrections``
    (n+1, 4, 4) the fixed turns from joint (tool) frame to bone frame;
    ``lengths`` (n+1,) the display lengths, positive.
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


def joint_frames(chain, q):
    """The frame each joint moves about, with every variable applied: (..., n, 4, 4).

    Joint i rotates about (or slides along) the z-axis of frame i of the
    result, and the result's frame i already includes ``q_i``.  In the
    modified convention these are the DH link frames 1..n of
    :meth:`DHChain.forward`.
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


def bone_layout(chain, minimum_length=None):
    """Rest frames, corrections and display lengths of the joint and tool bones.

    Joint bone i points from its origin towards the next joint's origin (the
    tool's for the last joint) projected onto the plane normal to its axis,
    and is that long; where the projection vanishes (zero-length links, as
    inside a ball-and-socket joint, B.4.3) it points along the frame's
    x-axis with ``minimum_length``, by default a quarter of the median
    non-zero link length (0.1 for a chain without any).
    """
    frames = joint_frames(chain, np.zeros(chain.n))
    tool = chain.tool_pose(np.zeros(chain.n))
    origins = np.concatenate((frames[:, :3, 3], tool[None, :3, 3]))
    steps = np.diff(origins, axis=0)
    step_lengths = np.linalg.norm(steps, axis=1)
    scale = float(np.max(np.abs(origins - origins[0]))) if len(origins) else 0.0
    significant = step_lengths > 1e-9 * max(scale, 1.0)
    if minimum_length is None:
        minimum_length = 0.25 * float(np.median(step_lengths[significant])) if significant.any() else 0.1
    elif not (math.isfinite(minimum_length) and minimum_length > 0.0):
        raise InvalidInputError(f"minimum_length must be positive and finite, got {describe(minimum_length)}")

    corrections = np.empty((chain.n + 1, 4, 4))
    lengths = np.empty(chain.n + 1)
    for i in range(chain.n):
        rotation = frames[i, :3, :3]
        local = rotation.T @ steps[i]
        planar = np.array([local[0], local[1], 0.0])
        extent = float(np.hypot(local[0], local[1]))
        if extent > 1e-9 * max(scale, 1.0):
            corrections[i] = _turn_about_z(planar / extent)
            lengths[i] = max(extent, 0.5 * minimum_length)
        else:
            corrections[i] = _turn_about_z(np.array([1.0, 0.0, 0.0]))
            lengths[i] = minimum_length
    corrections[-1] = TOOL_CORRECTION
    lengths[-1] = minimum_length
    rest = np.concatenate((frames, tool[None]), axis=0) @ corrections
    for array in (rest, corrections, lengths):
        array.setflags(write=False)
    return BoneLayout(rest, corrections, lengths)


def posed_bones(chain, q, layout):
    """Bone matrices (..., n+1, 4, 4) for joint variables ``q``, joint bones then tool."""
    frames = joint_frames(chain, q)
    tool = chain.tool_pose(q)[..., None, :, :]
    return np.concatenate((frames, tool), axis=-3) @ layout.corrections


def target_in_base(armature_world, target_world):
    """Targets (..., 4, 4) given in the world, as rigid poses in the armature's space.

    The chain lives in armature space, so a world pose is taken through the
    armature's inverse world matrix; scale and shear (of either object) are
    then removed by snapping the 3x3 part to the nearest rotation (Eq. B.16),
    since a tool frame can only reach an orthonormal orientation.
    """
    armature_world = as_float_array(armature_world, "armature_world", trailing=(4, 4))
    target_world = as_float_array(target_world, "target_world", trailing=(4, 4))
    local = inverse(armature_world) @ target_world
    rigid = np.zeros(local.shape)
    rigid[..., :3, :3] = nearest_rotation(local)
    rigid[..., :3, 3] = local[..., :3, 3]
    rigid[..., 3, 3] = 1.0
    return rigid
