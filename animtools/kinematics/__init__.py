"""Denavit-Hartenberg chains: forward kinematics, JSON/CSV tables, joint axes,
rigging and inverse kinematics (Appendix B.4).

Denavit-Hartenberg chains of Parent's Appendix B.4
--------------------------------------------------
``CONVENTIONS``, ``JOINT_TYPES``, ``Joint``, ``DHChain``, ``link_transform``,
``planar_arm``, ``ball_and_socket_joints``, ``ball_and_socket_arm``,
``gimbal_locked``, ``from_json``, ``to_json``, ``from_csv``, ``to_csv``,
``PRESETS``, ``MAX_FILE_JOINTS``

DH frames from joint axis lines: the construction of Parent's B.4.4
-------------------------------------------------------------------
``frames_from_axes``, ``joint_axes``

Bone frames for rigging a DH chain (B.4) as an armature
-------------------------------------------------------
``BoneLayout``, ``joint_frames``, ``bone_layout``, ``posed_bones``,
``target_in_base``, ``TOOL_CORRECTION``

Numerical inverse kinematics of a :class:`~animtools.kinematics.DHChain`
------------------------------------------------------------------------
``IKResult``, ``solve_ik``, ``solve_ik_many``, ``rotation_vector``
"""

from ._chains import (
    CONVENTIONS,
    JOINT_TYPES,
    Joint,
    DHChain,
    link_transform,
    planar_arm,
    ball_and_socket_joints,
    ball_and_socket_arm,
    gimbal_locked,
    from_json,
    to_json,
    from_csv,
    to_csv,
    PRESETS,
    MAX_FILE_JOINTS,
)
from ._axes import (
    frames_from_axes,
    joint_axes,
)
from ._rigging import (
    BoneLayout,
    joint_frames,
    bone_layout,
    posed_bones,
    target_in_base,
    TOOL_CORRECTION,
)
from ._inverse import (
    IKResult,
    solve_ik,
    solve_ik_many,
    rotation_vector,
)

__all__ = [
    "CONVENTIONS",
    "JOINT_TYPES",
    "Joint",
    "DHChain",
    "link_transform",
    "planar_arm",
    "ball_and_socket_joints",
    "ball_and_socket_arm",
    "gimbal_locked",
    "from_json",
    "to_json",
    "from_csv",
    "to_csv",
    "PRESETS",
    "MAX_FILE_JOINTS",
    "frames_from_axes",
    "joint_axes",
    "BoneLayout",
    "joint_frames",
    "bone_layout",
    "posed_bones",
    "target_in_base",
    "TOOL_CORRECTION",
    "IKResult",
    "solve_ik",
    "solve_ik_many",
    "rotation_vector",
]
