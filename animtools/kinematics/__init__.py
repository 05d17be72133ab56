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

# Each private module lists its public names in its __all__; the package re-exports them.
from . import _chains, _axes, _rigging, _inverse
from ._chains import *  # noqa: F403
from ._axes import *  # noqa: F403
from ._rigging import *  # noqa: F403
from ._inverse import *  # noqa: F403

__all__ = [*_chains.__all__, *_axes.__all__, *_rigging.__all__, *_inverse.__all__]
