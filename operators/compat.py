# SPDX-License-Identifier: GPL-3.0-or-later
"""Everything that differs between the supported Blender versions (4.2 to 5.3).

This is the only module that looks at ``bpy.app.version``.  Mostly that is
animation data: Blender 4.2 and 4.3 keep F-curves on ``Action.fcurves``;
4.4 introduced slotted actions (slot, layer, keyframe strip, channelbag) and
5.0 removed ``Action.fcurves``.  Everything else asks this module for the
F-curves that animate one ID and never touches an Action's layout itself.
File path properties are another difference (:func:`file_path_property`), and
where registered property values are stored (:func:`registered_properties`).
"""

import bpy

#: True on Blender 4.4 and later, where F-curves live in channelbags.
SLOTTED_ACTIONS = bpy.app.version >= (4, 4, 0)

#: Bytes of UTF-8 a data-block (object, mesh, camera...) name keeps: 63 before Blender 5.0, 255 since.
ID_NAME_BYTES = bpy.types.ID.bl_rna.properties["name"].length_max - 1

# Blender 5.0 warns when a path property without this option is given a
# "//" (relative to the .blend) path; 4.2 does not know the option.
_BLEND_RELATIVE = ({'PATH_SUPPORTS_BLEND_RELATIVE'}
                   if "is_path_supports_blend_relative" in bpy.types.Property.bl_rna.properties else set())


#: Whether a property may carry a Python callback (a picker's ``poll``).  The
#: bpy module of Blender 4.2 crashes in interpreter shutdown when one is
#: registered, and that of 4.5 can hang there; the module has no UI whose
#: pickers a poll would filter, so there properties go without.  Blender
#: executables, and the bpy module from 5.0, run them fine.
PROPERTY_CALLBACKS = bool(bpy.app.binary_path) or bpy.app.version >= (5, 0, 0)


def object_pointer(poll, **settings):
    """A PointerProperty to an object whose picker offers only the objects ``poll(owner, ob)`` accepts
    (where :data:`PROPERTY_CALLBACKS` allows; the operators check the choice either way)."""
    if PROPERTY_CALLBACKS:
        settings["poll"] = poll
    return bpy.props.PointerProperty(type=bpy.types.Object, **settings)


def registered_properties(id_data):
    """Where ``id_data`` stores the values of properties registered with bpy.props, as a mapping
    (None when it stores none yet).

    Blender 5.0 keeps them apart from the user's custom properties
    (``ID.bl_system_properties_get``); earlier versions keep both in the ID
    itself.  Reading the raw value is how a setting whose type changed is
    upgraded from an older file.
    """
    if hasattr(id_data, "bl_system_properties_get"):
        return id_data.bl_system_properties_get()
    return id_data


def file_path_property(**settings):
    """A FILE_PATH string property that accepts paths relative to the .blend ("//") on every version."""
    return bpy.props.StringProperty(subtype='FILE_PATH', options=_BLEND_RELATIVE, **settings)


def assigned_action(id_data):
    """The action animating ``id_data``, or None."""
    animation = id_data.animation_data
    return animation.action if animation else None


def ensure_action(id_data, name=None):
    """Return the action animating ``id_data``, creating and assigning one if needed.

    On slotted-action versions the ID also gets a slot of its own, so its
    F-curves never mix with another ID's.
    """
    animation = id_data.animation_data or id_data.animation_data_create()
    action = animation.action
    if action is None:
        action = bpy.data.actions.new(name or f"{id_data.name}Action")
        animation.action = action
    if SLOTTED_ACTIONS and animation.action_slot is None:
        slot = action.slots.new(id_type=id_data.id_type, name=id_data.name)
        animation.action_slot = slot
    return action


def _channelbag(id_data, ensure):
    animation = id_data.animation_data
    action = animation.action if animation else None
    if action is None or animation.action_slot is None:
        return None
    slot = animation.action_slot
    if not action.layers:
        if not ensure:
            return None
        action.layers.new("Layer")
    layer = action.layers[0]
    if not layer.strips:
        if not ensure:
            return None
        layer.strips.new(type='KEYFRAME')
    strip = layer.strips[0]
    if ensure:
        return strip.channelbag(slot, ensure=True)
    return strip.channelbag(slot)


def fcurves(id_data):
    """The F-curves animating ``id_data`` (a possibly empty sequence)."""
    if SLOTTED_ACTIONS:
        bag = _channelbag(id_data, ensure=False)
        return bag.fcurves if bag else ()
    action = assigned_action(id_data)
    return action.fcurves if action else ()


def find_fcurve(id_data, data_path, index=0):
    """The F-curve of ``id_data`` for ``data_path[index]``, or None."""
    for fcurve in fcurves(id_data):
        if fcurve.data_path == data_path and fcurve.array_index == index:
            return fcurve
    return None


def ensure_fcurve(id_data, data_path, index=0, group_name=None):
    """The F-curve of ``id_data`` for ``data_path[index]``, created if missing."""
    existing = find_fcurve(id_data, data_path, index)
    if existing is not None:
        return existing
    action = ensure_action(id_data)
    if not SLOTTED_ACTIONS:
        if group_name:
            return action.fcurves.new(data_path, index=index, action_group=group_name)
        return action.fcurves.new(data_path, index=index)
    bag = _channelbag(id_data, ensure=True)
    fcurve = bag.fcurves.new(data_path, index=index)
    if group_name:
        group = bag.groups.get(group_name) or bag.groups.new(group_name)
        fcurve.group = group
    return fcurve


def remove_fcurve(id_data, fcurve):
    """Delete one F-curve of ``id_data``."""
    if SLOTTED_ACTIONS:
        _channelbag(id_data, ensure=False).fcurves.remove(fcurve)
    else:
        assigned_action(id_data).fcurves.remove(fcurve)


def action_curves(action):
    """Every F-curve of ``action`` with the identifier of the slot it animates.

    Yields ``(slot_identifier, fcurve)``; on versions without slots the
    identifier is the empty string.
    """
    if not SLOTTED_ACTIONS:
        for fcurve in action.fcurves:
            yield "", fcurve
        return
    for layer in action.layers:
        for strip in layer.strips:
            for bag in getattr(strip, "channelbags", ()):
                identifier = bag.slot.identifier if bag.slot else ""
                for fcurve in bag.fcurves:
                    yield identifier, fcurve


def find_action_fcurve(action, slot_identifier, data_path, index):
    """The F-curve of ``action`` for ``data_path[index]`` in the given slot, or None."""
    for identifier, fcurve in action_curves(action):
        if identifier == slot_identifier and fcurve.data_path == data_path and fcurve.array_index == index:
            return fcurve
    return None


def slot_identifier(id_data):
    """Identifier of the slot through which ``id_data`` is animated ('' without slots)."""
    if not SLOTTED_ACTIONS or id_data.animation_data is None or id_data.animation_data.action_slot is None:
        return ""
    return id_data.animation_data.action_slot.identifier


def fcurve_slot_identifier(action, fcurve):
    """Identifier of the slot whose channelbag holds ``fcurve`` ('' without slots).

    Raises LookupError if ``fcurve`` is not one of ``action``'s F-curves.
    """
    for identifier, candidate in action_curves(action):
        if candidate == fcurve:
            return identifier
    raise LookupError(f"{fcurve.data_path}[{fcurve.array_index}] is not an F-curve of {action.name!r}")


def select_history(bm):
    """The elements of a BMesh's selection history, oldest first.

    Indexed rather than iterated: Debian's Blender 4.3 build (Python 3.13)
    raises "'BMEditSelIter' object is not iterable" on ``for e in
    bm.select_history``.
    """
    history = bm.select_history
    return [history[i] for i in range(len(history))]
