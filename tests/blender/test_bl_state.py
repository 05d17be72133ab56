"""The state fingerprint the fuzz tests compare must see every kind of change.

A fingerprint blind to some change would make every "a failure changes
nothing" check unable to fail on it, so each kind gets its own mutation.
"""

import bpy
import pytest

from _state import changed_parts, data_state


@pytest.fixture
def scene():
    """A small scene with one of everything the fingerprint covers."""
    mesh = bpy.data.meshes.new("Box")
    mesh.from_pydata([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 1)], [], [(0, 1, 2), (0, 2, 3)])
    box = bpy.data.objects.new("Box", mesh)
    bpy.context.scene.collection.objects.link(box)
    box.shape_key_add(name="Basis", from_mix=False)
    box.shape_key_add(name="Bump", from_mix=False).value = 0.25
    group = box.vertex_groups.new(name="Top")
    group.add([3], 0.5, 'REPLACE')
    cache = box.modifiers.new("Cache", 'MESH_CACHE')
    cache.filepath = "/tmp/one.pc2"
    box["weight"] = 2.0
    box.keyframe_insert("location", index=0, frame=1)
    box.location.x = 3.0
    box.keyframe_insert("location", index=0, frame=10)
    empty = bpy.data.objects.new("Marker", None)
    bpy.context.scene.collection.objects.link(empty)
    camera = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    bpy.context.scene.collection.objects.link(camera)
    bpy.data.materials.new("Paint")
    assert bpy.ops.animtools.dh_build_armature(source='PUMA560') == {'FINISHED'}
    # Evaluated once, so the animated location already equals its F-curve.
    bpy.context.scene.frame_set(1)
    return bpy.context.scene


def _fcurve(ob):
    action = ob.animation_data.action
    if getattr(action, "layers", None):
        return action.layers[0].strips[0].channelbags[0].fcurves[0]
    return action.fcurves[0]


def _rig():
    return next(ob for ob in bpy.data.objects if ob.type == 'ARMATURE')


MUTATIONS = {
    "object added": lambda s: bpy.data.objects.new("Extra", None),
    "object renamed": lambda s: setattr(bpy.data.objects["Marker"], "name", "Marker2"),
    "location": lambda s: setattr(bpy.data.objects["Marker"], "location", (0.0, 0.0, 1e-6)),
    "rotation": lambda s: setattr(bpy.data.objects["Marker"], "rotation_euler", (0.0, 0.1, 0.0)),
    "scale": lambda s: setattr(bpy.data.objects["Marker"], "scale", (1.0, 1.0, 2.0)),
    "rotation mode": lambda s: setattr(bpy.data.objects["Marker"], "rotation_mode", 'QUATERNION'),
    "parent": lambda s: setattr(bpy.data.objects["Marker"], "parent", bpy.data.objects["Cam"]),
    "collection link": lambda s: bpy.data.collections.new("Group").objects.link(bpy.data.objects["Marker"]),
    "modifier added": lambda s: bpy.data.objects["Box"].modifiers.new("Wave", 'WAVE'),
    "mesh cache filepath": lambda s: setattr(bpy.data.objects["Box"].modifiers["Cache"], "filepath", "/tmp/two.pc2"),
    "modifier shown": lambda s: setattr(bpy.data.objects["Box"].modifiers["Cache"], "show_viewport", False),
    "vertex moved": lambda s: setattr(bpy.data.meshes["Box"].vertices[2], "co", (1.0, 1.0, 1e-4)),
    "vertex weight": lambda s: bpy.data.objects["Box"].vertex_groups["Top"].add([3], 0.75, 'REPLACE'),
    "shape key value": lambda s: setattr(bpy.data.meshes["Box"].shape_keys.key_blocks["Bump"], "value", 0.5),
    "shape key mute": lambda s: setattr(bpy.data.meshes["Box"].shape_keys.key_blocks["Bump"], "mute", True),
    "shape key point": lambda s: setattr(bpy.data.meshes["Box"].shape_keys.key_blocks["Bump"].data[1], "co",
                                         (1.0, 0.0, 0.5)),
    "shape key added": lambda s: bpy.data.objects["Box"].shape_key_add(name="More", from_mix=False),
    "keyframe value": lambda s: setattr(_fcurve(bpy.data.objects["Box"]).keyframe_points[1], "co", (10.0, 3.5)),
    "keyframe handle": lambda s: setattr(_fcurve(bpy.data.objects["Box"]).keyframe_points[0], "handle_right",
                                         (4.0, 1.0)),
    "keyframe interpolation": lambda s: setattr(_fcurve(bpy.data.objects["Box"]).keyframe_points[0],
                                                "interpolation", 'LINEAR'),
    "keyframe added": lambda s: _fcurve(bpy.data.objects["Box"]).keyframe_points.insert(20.0, 1.0),
    "custom property": lambda s: bpy.data.objects["Box"].__setitem__("weight", 3.0),
    "custom property added": lambda s: bpy.data.objects["Marker"].__setitem__("animtools_mass", 1.0),
    "scene custom property": lambda s: s.__setitem__("animtools_energy_drift", 0.0),
    "DH table value": lambda s: setattr(_rig().animtools_dh.joints[1], "a", 0.5),
    "DH table row added": lambda s: _rig().animtools_dh.joints.add(),
    "DH source": lambda s: setattr(_rig().animtools_dh, "source", ""),
    "pose bone": lambda s: setattr(_rig().pose.bones[0], "rotation_euler", (0.0, 0.0, 0.3)),
    "bone constraint": lambda s: _rig().pose.bones[0].constraints.new('LIMIT_ROTATION'),
    "TCB record": lambda s: bpy.data.objects["Box"].animation_data.action.animtools_tcb.add(),
    "noise settings": lambda s: setattr(s.animtools_noise, "amplitude", 0.2),
    "noise preview flag": lambda s: setattr(s.animtools_noise, "preview", True),
    "calibration list": lambda s: s.animtools_calibration_points.add(),
    "frame current": lambda s: setattr(s, "frame_current", 7),
    "frame range": lambda s: setattr(s, "frame_end", 99),
    "fps": lambda s: setattr(s.render, "fps", 30),
    "fps base": lambda s: setattr(s.render, "fps_base", 1.001),
    "resolution": lambda s: setattr(s.render, "resolution_x", 1280),
    "pixel aspect": lambda s: setattr(s.render, "pixel_aspect_y", 2.0),
    "scene camera": lambda s: setattr(s, "camera", bpy.data.objects["Cam"]),
    "camera lens": lambda s: setattr(bpy.data.cameras["Cam"], "lens", 35.0),
    "camera shift": lambda s: setattr(bpy.data.cameras["Cam"], "shift_x", 0.1),
    "material added": lambda s: bpy.data.materials.new("Other"),
    "mesh added": lambda s: bpy.data.meshes.new("Loose"),
    "action added": lambda s: bpy.data.actions.new("Loose"),
    "empty display": lambda s: setattr(bpy.data.objects["Marker"], "empty_display_size", 3.0),
}


@pytest.mark.parametrize("kind", sorted(MUTATIONS))
def test_the_fingerprint_sees_each_kind_of_change(scene, kind):
    before = data_state()
    MUTATIONS[kind](scene)
    bpy.context.view_layer.update()
    assert changed_parts(before, data_state()), f"{kind} went unnoticed"


def test_the_fingerprint_is_stable_without_changes(scene):
    before = data_state()
    bpy.context.view_layer.update()
    scene.frame_set(scene.frame_current)
    assert data_state() == before


def test_a_cancelled_operator_leaves_the_fingerprint_equal(scene):
    before = data_state()
    with pytest.raises(RuntimeError, match="No object named"):
        bpy.ops.animtools.bounding_box(objects="Nowhere")
    assert changed_parts(before, data_state()) == []
