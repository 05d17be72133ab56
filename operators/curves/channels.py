# SPDX-License-Identifier: GPL-3.0-or-later
"""F-curve channel names as Blender's channel list shows them: "X Location", "W Quaternion Rotation".

Blender names a channel by the animated property's UI name, preceded by the
letter of its array element (X/Y/Z/W for vectors, W/X/Y/Z for quaternions,
R/G/B/A for colors); a channel of a pose bone is prefixed with the bone's
name ("Bone: X Location").  The property is found from the F-curve's data
path on the RNA type the action animates (a driver's, on its own
data-block), so no scene object is needed.
"""

import re

import bpy

#: Array-element letters by property subtype, as Blender's channel list uses them.
_ELEMENT_LETTERS = {
    **dict.fromkeys(("TRANSLATION", "DIRECTION", "VELOCITY", "ACCELERATION", "XYZ", "XYZ_LENGTH", "EULER",
                     "COORDINATES"), "XYZW"),
    **dict.fromkeys(("QUATERNION", "AXISANGLE"), "WXYZ"),
    **dict.fromkeys(("COLOR", "COLOR_GAMMA"), "RGBA"),
}
#: One step of a data path: an identifier, then optionally ``["key"]`` or ``[index]``.
_STEP = re.compile(r'\.?([A-Za-z_][A-Za-z0-9_]*)(?:\[(?:"((?:[^"\\]|\\.)*)"|(\d+))\])?')


def _root_type(fcurve):
    """The RNA type the F-curve's action animates (objects when the action does not say)."""
    action = fcurve.id_data
    if not isinstance(action, bpy.types.Action):
        return type(action)  # a driver's F-curve belongs to the data-block it drives
    id_type = getattr(action, "id_root", "OBJECT") or "OBJECT"
    for slot in getattr(action, "slots", ()):
        if slot.target_id_type not in {"", "UNSPECIFIED"}:
            id_type = slot.target_id_type
            break
    name = {"OBJECT": "Object", "KEY": "Key", "MATERIAL": "Material", "SCENE": "Scene", "WORLD": "World",
            "CAMERA": "Camera", "LIGHT": "Light", "MESH": "Mesh", "ARMATURE": "Armature",
            "NODETREE": "NodeTree", "CURVE": "Curve"}.get(id_type, "Object")
    return getattr(bpy.types, name)


def _resolve(struct, data_path):
    """(property, [(owner struct name, key)]) at the end of ``data_path`` from RNA type ``struct``, or None."""
    position, owners, prop = 0, [], None
    while position < len(data_path):
        match = _STEP.match(data_path, position)
        if match is None or match.end() == position:
            return None
        identifier, key, _ = match.groups()
        prop = struct.bl_rna.properties.get(identifier)
        if prop is None:
            return None
        position = match.end()
        if prop.type in {'POINTER', 'COLLECTION'}:
            struct = prop.fixed_type
            if key is not None:
                owners.append((struct.bl_rna.identifier, key.replace('\\"', '"').replace("\\\\", "\\")))
        elif position < len(data_path):
            return None
    return (prop, owners) if prop is not None else None


def channel_label(fcurve):
    """The channel's name as Blender's channel list gives it, or ``data_path[index]`` when it cannot be told."""
    resolved = _resolve(_root_type(fcurve), fcurve.data_path)
    if resolved is None:
        return f"{fcurve.data_path}[{fcurve.array_index}]"
    prop, owners = resolved
    name = prop.name or prop.identifier
    if getattr(prop, "is_array", False) or getattr(prop, "array_length", 0):
        letters = _ELEMENT_LETTERS.get(prop.subtype, "")
        index = fcurve.array_index
        name = f"{letters[index]} {name}" if index < len(letters) else f"{name} [{index}]"
    bones = [key for owner, key in owners if owner == "PoseBone"]
    return f"{bones[-1]}: {name}" if bones else name
