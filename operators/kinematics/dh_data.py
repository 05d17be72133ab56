# SPDX-License-Identifier: GPL-3.0-or-later
"""DH tables stored on armature objects (``Object.animtools_dh``), saved in the .blend.

The table holds one row per joint (Table B.1) in the chain's convention, a
base and a tool transform, and, once the armature is built, the bone each
joint drives.  Blender stores floats in single precision; a table that came
from a file or preset also keeps that source in double precision, and any
value the user has not edited since is read back from it, so an imported
table exports exactly as it was read.
"""

import json
import math

import bpy
import numpy as np

from ...animtools.kinematics import DHChain, Joint
from .. import _common, compat

CONVENTION_ITEMS = [
    ('MODIFIED', "Modified (Craig)", "Tx(a) Rx(alpha) Tz(d) Rz(theta), the book's Eq. B.63: joint i turns about z_i"),
    ('STANDARD', "Standard", "Rz(theta) Tz(d) Tx(a) Rx(alpha), classic Denavit-Hartenberg: joint i turns about z_(i-1)"),
]
TYPE_ITEMS = [
    ('REVOLUTE', "Revolute", "The joint variable adds to theta", 'DRIVER_ROTATIONAL_DIFFERENCE', 0),
    ('PRISMATIC', "Prismatic", "The joint variable adds to d", 'EMPTY_SINGLE_ARROW', 1),
]
_UNBOUNDED = 1.0e38
CONVENTION_DESCRIPTION = "Order of the four DH transforms from one joint frame to the next"
IDENTITY = tuple(float(v) for v in np.eye(4).reshape(-1))


def _ik_target_poll(chain, ob):
    """An IK target the picker offers: not the armature itself, nor anything carried by its bones
    (solving would move the target it chases)."""
    armature = chain.id_data
    while ob is not None:
        if ob == armature:
            return False
        if ob.parent == armature and ob.parent_type == 'BONE':
            return False
        ob = ob.parent
    return True


class ANIMTOOLS_PG_dh_joint(bpy.types.PropertyGroup):
    # ``name`` (from PropertyGroup) is the joint's name.
    joint_type: bpy.props.EnumProperty(name="Type", items=TYPE_ITEMS, default='REVOLUTE',
                                       description="What the joint variable moves: theta (revolute) or d (prismatic)")
    a: bpy.props.FloatProperty(name="a", subtype='DISTANCE', description="Link length (Table B.1)")
    alpha: bpy.props.FloatProperty(name="alpha", subtype='ANGLE', description="Link twist (Table B.1)")
    d: bpy.props.FloatProperty(name="d", subtype='DISTANCE',
                               description="Link offset; for a prismatic joint the offset its variable adds to")
    theta: bpy.props.FloatProperty(name="theta", subtype='ANGLE',
                                   description="Joint angle; for a revolute joint the offset its variable adds to")
    use_limits: bpy.props.BoolProperty(name="Limits", description="Bound the joint variable")
    min_angle: bpy.props.FloatProperty(name="Min", subtype='ANGLE', default=-math.pi,
                                       description="Smallest angle the revolute joint turns to")
    max_angle: bpy.props.FloatProperty(name="Max", subtype='ANGLE', default=math.pi,
                                       description="Largest angle the revolute joint turns to")
    min_distance: bpy.props.FloatProperty(name="Min", subtype='DISTANCE', default=0.0,
                                          description="Shortest extension of the prismatic joint")
    max_distance: bpy.props.FloatProperty(name="Max", subtype='DISTANCE', default=1.0,
                                          description="Longest extension of the prismatic joint")
    bone: bpy.props.StringProperty(name="Bone", description="The bone this joint drives (set when built)")


class ANIMTOOLS_PG_dh_chain(bpy.types.PropertyGroup):
    convention: bpy.props.EnumProperty(name="Convention", items=CONVENTION_ITEMS, default='MODIFIED',
                                       description=CONVENTION_DESCRIPTION)
    joints: bpy.props.CollectionProperty(type=ANIMTOOLS_PG_dh_joint, name="Joints",
                                         description="One row per joint, base to tool (Table B.1)")
    active_index: bpy.props.IntProperty(name="Active Joint", min=0, description="The joint shown below the table")
    chain_name: bpy.props.StringProperty(name="Chain", description="Name of the mechanism")
    base: bpy.props.FloatVectorProperty(name="Base", size=16, default=IDENTITY,
                                        description="Frame 0 in armature space, row-major 4x4")
    tool: bpy.props.FloatVectorProperty(name="Tool", size=16, default=IDENTITY,
                                        description="Tool frame in the last link frame, row-major 4x4")
    tool_bone: bpy.props.StringProperty(name="Tool Bone", description="The bone at the tool frame (set when built)")
    source: bpy.props.StringProperty(name="Source", options={'HIDDEN'},
                                     description="The table as loaded, in double precision (JSON)")
    ik_target: compat.object_pointer(_ik_target_poll, name="IK Target",
                                     description="Object the tool should reach (not the armature, nor an object"
                                                 " its bones carry)")
    ik_orientation: bpy.props.BoolProperty(name="Match Orientation", default=True,
                                           description="Reach the target's orientation as well as its position")


def table(ob):
    """The DH table of ``ob`` (None for objects that are not armatures)."""
    return ob.animtools_dh if ob is not None and ob.type == 'ARMATURE' else None


def has_table(ob):
    return table(ob) is not None and len(ob.animtools_dh.joints) > 0


def _exact(stored, source):
    # A value the user has not touched is the float32 rounding of its source.
    if source is not None and np.float32(source) == np.float32(stored):
        return float(source)
    return float(stored)


def _limit_fields(joint_type):
    return ("min_angle", "max_angle") if joint_type == 'REVOLUTE' else ("min_distance", "max_distance")


def chain_limits(row, original=None):
    """(min, max) of a row's joint variable; infinite where unbounded."""
    if not row.use_limits:
        return -math.inf, math.inf
    original = original or {}
    low_field, high_field = _limit_fields(row.joint_type)
    low = _exact(getattr(row, low_field), original.get("min"))
    high = _exact(getattr(row, high_field), original.get("max"))
    # fill_table stores the missing side of a one-sided limit as +-3e38.
    return (-math.inf if low <= -_UNBOUNDED else low), (math.inf if high >= _UNBOUNDED else high)


def chain_from_table(dh):
    """The core :class:`DHChain` a table describes (the core validates it)."""
    try:
        source = json.loads(dh.source) if dh.source else {}
    except ValueError:
        source = {}
    rows = source.get("joints", [])
    joints = []
    for i, row in enumerate(dh.joints):
        original = rows[i] if i < len(rows) and isinstance(rows[i], dict) else {}
        values = {key: _exact(getattr(row, key), original.get(key)) for key in ("a", "alpha", "d", "theta")}
        low, high = chain_limits(row, original)
        joints.append(Joint(type=_common.core_name(row.joint_type), min=low, max=high, name=row.name, **values))

    def matrix(field):
        stored = np.array(getattr(dh, field), dtype=np.float64)
        original = np.array(source[field], dtype=np.float64).reshape(-1) if source.get(field) else None
        if original is not None and original.shape == (16,) and np.array_equal(np.float32(original), np.float32(stored)):
            stored = original
        return stored.reshape(4, 4)

    return DHChain(tuple(joints), _common.core_name(dh.convention), matrix("base"), matrix("tool"), dh.chain_name)


def fill_table(dh, chain):
    """Write ``chain`` into the table, replacing its rows (bone names are kept by position)."""
    bones = [row.bone for row in dh.joints]
    dh.joints.clear()
    dh.convention = _common.blender_name(chain.convention)
    dh.chain_name = chain.name
    dh.base = tuple(chain.base.reshape(-1))
    dh.tool = tuple(chain.tool.reshape(-1))
    for i, joint in enumerate(chain.joints):
        row = dh.joints.add()
        row.name = joint.name or f"joint{i + 1}"
        row.joint_type = _common.blender_name(joint.type)
        row.a, row.alpha, row.d, row.theta = joint.a, joint.alpha, joint.d, joint.theta
        row.use_limits = math.isfinite(joint.min) or math.isfinite(joint.max)
        low_field, high_field = _limit_fields(row.joint_type)
        # A one-sided limit keeps the other side as wide as a float allows.
        setattr(row, low_field, joint.min if math.isfinite(joint.min) else -3.0e38)
        setattr(row, high_field, joint.max if math.isfinite(joint.max) else 3.0e38)
        row.bone = bones[i] if i < len(bones) else ""
    dh.active_index = 0
    dh.source = chain.to_json(indent=None)


classes = (ANIMTOOLS_PG_dh_joint, ANIMTOOLS_PG_dh_chain)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.Object.animtools_dh = bpy.props.PointerProperty(
        type=ANIMTOOLS_PG_dh_chain, name="DH Table", description="The armature's Denavit-Hartenberg table (AnimTools)")


def unregister():
    del bpy.types.Object.animtools_dh
    _unregister_classes()
