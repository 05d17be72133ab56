"""Build the AnimTools showcase scene headless and render pictures of it.

    python scripts/demo.py [--samples N] [--resolution W H] [--output-dir DIR] [--pictures DIR] [--no-render]
    blender -b --factory-startup --python scripts/demo.py -- [same options]

Writes ``animtools_demo.blend`` and ``animtools_demo.png`` (the whole
showcase, Cycles on the CPU, denoised) to ``demo/`` in the checkout.  With
``--pictures DIR`` it also writes the README's pictures into DIR: one
close-up per capability (``demo_bounds.png``, ``demo_curves.png``, ...) and
``showcase.png``, small enough to commit.

Each capability is one station on a 4 x 2 grid, built by a ``showcase_*``
function that uses the add-on's operators the way a script would and then
draws what the result means (a volume's wires, a path's tube, a robot's
links).  Objects an operator creates are found by comparing the objects
before and after it ran, never by name or collection, so the demo does not
depend on how the add-on names its output or where it puts it.
"""

import argparse
import math
import sys
import time
import zlib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import blender_session  # noqa: E402

blender_session.isolate_user_resources()
import bpy  # noqa: E402  (bpy first: it makes bmesh and mathutils importable)
import bmesh  # noqa: E402
import numpy as np  # noqa: E402
from bpy_extras.object_utils import world_to_camera_view  # noqa: E402
from mathutils import Matrix, Vector  # noqa: E402

#: Station spacing on the floor (m): columns along x, rows along y, row 0 nearest the camera.
CELL_X, CELL_Y = 7.5, 8.5
#: The renders are for people: the size the showcase is meant to be read at.
SHOWCASE_RESOLUTION = (1280, 720)
PICTURE_RESOLUTION = (960, 540)
#: The largest picture file worth committing; a larger render is reduced to a palette.
PICTURE_BYTES = 300_000
SHOWCASE_FRAME = 20
#: The showcase camera's elevation and azimuth (degrees) and focal length (mm).
SHOWCASE_VIEW = (55, 0, 50)
#: Labels are raised from the floor until they face the showcase camera, so they read undistorted.
LABEL_TILT = math.radians(90 - SHOWCASE_VIEW[0])

INK = (0.015, 0.017, 0.022)
FLOOR = (0.5, 0.5, 0.49)


# --- Materials and shapes --------------------------------------------------------------------------------------

def with_nodes(owner):
    """``owner`` (a material or world) with its node tree: Blender 5 makes one, 4.x on ``use_nodes``."""
    if owner.node_tree is None:
        owner.use_nodes = True
    return owner


def material(name, colour, emission=0.0, roughness=0.45, alpha=1.0, metallic=0.0):
    mat = with_nodes(bpy.data.materials.new(name))
    shader = mat.node_tree.nodes["Principled BSDF"]
    shader.inputs["Base Color"].default_value = (*colour, 1.0)
    shader.inputs["Roughness"].default_value = roughness
    shader.inputs["Metallic"].default_value = metallic
    if emission:
        shader.inputs["Emission Color"].default_value = (*colour, 1.0)
        shader.inputs["Emission Strength"].default_value = emission
    if alpha < 1.0:
        shader.inputs["Alpha"].default_value = alpha
    mat.diffuse_color = (*colour, alpha)
    return mat


def link(ob, collection):
    collection.objects.link(ob)
    return ob


_SHAPES = {}


def _shape_mesh(kind):
    """One shared unit mesh per kind; objects scale it, so hundreds of markers cost one mesh each kind."""
    if kind in _SHAPES:
        return _SHAPES[kind]
    shape = bmesh.new()
    if kind == 'CYLINDER':  # radius 1, from z = -0.5 to 0.5
        bmesh.ops.create_cone(shape, cap_ends=True, segments=32, radius1=1.0, radius2=1.0, depth=1.0)
    elif kind == 'CONE':  # pointing along +y, base at y = -0.5
        bmesh.ops.create_cone(shape, cap_ends=True, segments=32, radius1=1.0, radius2=0.0, depth=1.0,
                              matrix=Matrix.Rotation(-math.pi / 2, 4, 'X'))
    elif kind == 'SPHERE':
        bmesh.ops.create_uvsphere(shape, u_segments=32, v_segments=16, radius=1.0)
    elif kind == 'CUBE':  # half-size 1
        bmesh.ops.create_cube(shape, size=2.0)
    mesh = bpy.data.meshes.new(f"Demo {kind.lower()}")
    shape.to_mesh(mesh)
    shape.free()
    if kind != 'CUBE':
        mesh.shade_smooth()
        mesh.set_sharp_from_angle(angle=math.radians(40))
    mesh.materials.append(None)
    _SHAPES[kind] = mesh
    return mesh


def mesh_object(name, mesh, mat, collection):
    """An object of a (possibly shared) one-slot ``mesh`` with its own material, linked to the object."""
    ob = link(bpy.data.objects.new(name, mesh), collection)
    ob.material_slots[0].link = 'OBJECT'
    ob.material_slots[0].material = mat
    return ob


def shape(kind, name, collection, mat, location=(0.0, 0.0, 0.0), scale=1.0):
    """A marker of the shared ``kind`` mesh with its own material."""
    ob = mesh_object(name, _shape_mesh(kind), mat, collection)
    ob.location = location
    ob.scale = (scale,) * 3 if isinstance(scale, (int, float)) else scale
    return ob


def rod(name, start, end, radius, mat, collection):
    """A cylinder from ``start`` to ``end``: how a line, a link or a ray shows in a render."""
    start, end = Vector(start), Vector(end)
    axis = end - start
    ob = shape('CYLINDER', name, collection, mat, (start + end) / 2, (radius, radius, max(axis.length, 1e-6)))
    ob.rotation_mode = 'QUATERNION'
    ob.rotation_quaternion = axis.to_track_quat('Z', 'Y')
    return ob


def tube(name, points, radius, mat, collection):
    """A smooth tube through ``points``: a trajectory or a curve drawn as Blender would play it."""
    curve = bpy.data.curves.new(name, 'CURVE')
    curve.dimensions = '3D'
    curve.bevel_depth = radius
    curve.bevel_resolution = 4
    curve.use_fill_caps = True
    spline = curve.splines.new('POLY')
    spline.points.add(len(points) - 1)
    spline.points.foreach_set("co", [c for p in points for c in (*p, 1.0)])
    curve.materials.append(mat)
    return link(bpy.data.objects.new(name, curve), collection)


def sampled_positions(ob, frames, steps=1):
    """Where Blender's own evaluation puts ``ob`` at ``frames``, ``steps`` samples per frame."""
    scene = bpy.context.scene
    points = []
    for frame in frames:
        for step in range(steps if frame != frames[-1] else 1):
            scene.frame_set(frame, subframe=step / steps)
            points.append(ob.matrix_world.translation.copy())
    scene.frame_set(SHOWCASE_FRAME)
    return points


def outline(ob, wire, fill, thickness=0.03):
    """Draw a volume as coloured edges over a faint skin, so the mesh inside stays visible."""
    ob.data.materials.clear()
    ob.data.materials.append(fill)
    ob.data.materials.append(wire)
    modifier = ob.modifiers.new("Demo Wire", 'WIREFRAME')
    modifier.thickness = thickness
    modifier.use_replace = False
    modifier.use_even_offset = False  # even thickness spikes out at the thin slivers a hull can have
    modifier.material_offset = 1
    ob.display_type = 'TEXTURED'


# --- Operators -------------------------------------------------------------------------------------------------

def run(operator, **properties):
    """Run an AnimTools operator as a script does; the objects it created, in creation order.

    The add-on names its output after the source and files it under the
    Output Collection preference; comparing before and after needs neither.
    """
    before = {ob.name_full for ob in bpy.data.objects}
    # Operators read world matrices, which Blender computes only when the scene is evaluated.
    bpy.context.view_layer.update()
    result = operator(**properties)
    if result != {'FINISHED'}:
        raise RuntimeError(f"{operator.idname_py()} returned {result}; see the report above")
    return [ob for ob in bpy.data.objects if ob.name_full not in before]


# --- The stage and its stations --------------------------------------------------------------------------------

class Station:
    """One capability: a collection of what it shows, at one cell of the floor's grid."""

    def __init__(self, scene, title, column, row):
        self.collection = bpy.data.collections.new(title)
        scene.collection.children.link(self.collection)
        self.origin = Vector((column * CELL_X, row * CELL_Y, 0.0))
        #: Objects the operators made: they stay in the add-on's collection, but belong to this station.
        self.made = []
        #: The placards: the showcase needs them, a close-up has its caption in the README.
        self.labels = []

    def at(self, x, y, z=0.0):
        return self.origin + Vector((x, y, z))

    def adopt(self, objects):
        self.made.extend(ob.name_full for ob in objects)
        return objects

    def objects(self):
        named = [bpy.data.objects.get(name) for name in self.made]
        return [ob for ob in self.collection.all_objects] + [ob for ob in named if ob is not None]

    def label(self, title, subtitle):
        """A title and a line of detail on a placard at the front of the station, facing the camera."""
        placard = bpy.data.materials.get("Label") or label_material()
        for text, size, y in ((title, 0.6, -1.5), (subtitle, 0.38, -2.2)):
            curve = bpy.data.curves.new(f"Label {text}", 'FONT')
            curve.body = text
            curve.size = size
            curve.extrude = 0.012
            curve.align_x, curve.align_y = 'CENTER', 'BOTTOM'
            curve.materials.append(placard)
            ob = link(bpy.data.objects.new(f"Label {text}", curve), self.collection)
            ob.location = self.at(0.0, y, 0.02)
            ob.rotation_euler = (LABEL_TILT, 0.0, 0.0)
            ob.visible_shadow = False  # a shadow would print the text again, blurred, on the floor
            self.labels.append(ob.name_full)


def label_material():
    """Matte ink: no highlight from the sky, so text stays black on the light floor from any angle."""
    mat = material("Label", INK, roughness=1.0)
    mat.node_tree.nodes["Principled BSDF"].inputs["Specular IOR Level"].default_value = 0.0
    return mat


def build_stage(scene):
    stage = bpy.data.collections.new("Stage")
    scene.collection.children.link(stage)
    floor_mesh = bpy.data.meshes.new("Floor")
    floor_mesh.from_pydata([(-60, -40, 0), (60, -40, 0), (60, 80, 0), (-60, 80, 0)], [], [(0, 1, 2, 3)])
    floor_mesh.materials.append(material("Floor", FLOOR, roughness=0.9))
    link(bpy.data.objects.new("Floor", floor_mesh), stage)
    # Light from behind the camera's left, high enough that shadows fall short and read as contact.
    sun = link(bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN')), stage)
    sun.data.energy = 3.4
    sun.data.angle = math.radians(6)
    sun.rotation_euler = (math.radians(38), math.radians(-14), math.radians(-28))
    world = with_nodes(bpy.data.worlds.new("World"))
    background = world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (0.78, 0.82, 0.88, 1.0)
    background.inputs["Strength"].default_value = 0.4
    scene.world = world
    camera = link(bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera")), stage)
    scene.camera = camera
    return stage


# --- The capabilities ------------------------------------------------------------------------------------------

def showcase_maths(scene, station):
    """Two of the maths tools side by side: closest points (left) and slerp (right)."""
    closest_points(station, station.at(-1.9, 0.0))
    slerp(scene, station, station.at(1.9, 0.0))
    station.label("Closest points, slerp", "skew axes (B.30), quaternions (B.3.4)")


def closest_points(station, centre):
    """Eq. B.30: the shortest segment between two skew axes."""
    first = link(bpy.data.objects.new("Axis A", None), station.collection)
    first.location = centre + Vector((-0.5, 0.4, 1.1))
    first.rotation_euler = (0.0, math.radians(60), math.radians(15))
    second = link(bpy.data.objects.new("Axis B", None), station.collection)
    second.location = centre + Vector((0.6, 1.4, 2.3))
    second.rotation_euler = (math.radians(80), 0.0, math.radians(-40))
    bpy.context.view_layer.update()
    segment = next(ob for ob in station.adopt(run(bpy.ops.animtools.closest_points, object=first.name,
                                                  target=second.name, axis='Z')) if ob.type == 'MESH')

    line = material("Axis", (0.12, 0.18, 0.32), roughness=0.3)
    for ob in (first, second):
        direction = ob.matrix_world.to_3x3().col[2].normalized()
        origin = ob.matrix_world.translation
        rod(f"{ob.name} line", origin - 2.0 * direction, origin + 2.0 * direction, 0.06, line, station.collection)
    ends = [segment.matrix_world @ v.co for v in segment.data.vertices]
    accent = material("Closest", (1.0, 0.32, 0.04), emission=1.5)
    rod("Closest segment", ends[0], ends[1], 0.075, accent, station.collection)
    for index, point in enumerate(ends):
        shape('SPHERE', f"Closest point {index}", station.collection, accent, point, 0.17)
        rod(f"Closest drop {index}", point, (point.x, point.y, 0.0), 0.012, line, station.collection)


def slerp(scene, station, centre):
    """B.3.4: a head turning at constant angular speed, shown as its poses on an arc."""
    head_mesh = _monkey_mesh("Slerp head")
    ends, middle = material("Slerp ends", (0.15, 0.45, 0.9)), material("Slerp steps", (0.62, 0.74, 0.95))
    head = mesh_object("Slerp Head", head_mesh, ends, station.collection)
    head.location = centre + Vector((0.0, 2.5, 1.0))
    head.scale = (0.45,) * 3
    head.rotation_euler = (0.0, 0.0, math.radians(-50))
    head.hide_render = True  # its poses are shown by the copies below
    target = link(bpy.data.objects.new("Slerp Target", None), station.collection)
    target.rotation_euler = (math.radians(55), math.radians(-25), math.radians(140))
    bpy.context.view_layer.update()
    run(bpy.ops.animtools.bake_slerp, object=head.name, target=target.name, frame_start=1, frame_end=48)

    frames = (1, 12, 24, 36, 48)
    for index, frame in enumerate(frames):
        scene.frame_set(frame)
        ghost = mesh_object(f"Slerp frame {frame}", head_mesh,
                            ends if frame in (frames[0], frames[-1]) else middle, station.collection)
        ghost.matrix_world = head.matrix_world.copy()
        angle = math.radians(180 * index / (len(frames) - 1))
        ghost.location = centre + Vector((-1.35 * math.cos(angle), 0.3 + 1.5 * math.sin(angle), 0.6))
    scene.frame_set(SHOWCASE_FRAME)


def showcase_tcb(scene, station):
    """B.5.11: one set of keys, three tensions, drawn as Blender's F-curves play them."""
    keys = [(1, 0.0), (10, 2.0), (18, 0.5), (30, 2.4), (40, 0.3)]
    tensions = {-0.7: (0.9, 0.22, 0.2), 0.0: (0.2, 0.62, 0.3), 0.8: (0.22, 0.35, 0.9)}
    key_material = material("TCB key", INK, roughness=0.3)
    for row, (tension, colour) in enumerate(tensions.items()):
        mat = material(f"TCB {tension:+.1f}", colour, emission=0.25)
        ball = shape('SPHERE', f"TCB ball {tension:+.1f}", station.collection, mat, scale=0.13)
        place = [station.at(-3.0 + (frame - 1) * 0.155, 1.3 - row * 0.95, 0.35 + height) for frame, height in keys]
        for (frame, _), location in zip(keys, place):
            ball.location = location
            ball.keyframe_insert("location", frame=frame)
        run(bpy.ops.animtools.tcb_interpolate, object=ball.name, tension=tension)
        tube(f"TCB curve {tension:+.1f}", sampled_positions(ball, list(range(1, 41)), steps=4), 0.035, mat,
             station.collection)
        for index, location in enumerate(place):
            shape('CUBE', f"TCB key {tension:+.1f} {index}", station.collection, key_material, location, 0.085)
    tcb_rotations(station)
    station.label("TCB keys", "tension -0.7, 0, 0.8; a rotation as one quaternion curve (blue)")


#: Rotation keys (frame, XYZ Euler degrees) for the turning pointers.
ROTATION_KEYS = [(1, (0, 0, 0)), (12, (70, 0, 80)), (22, (0, 60, 170)), (32, (-50, 20, 250)), (40, (0, 0, 330))]


def sampled_tips(ob, local, frames, steps=1):
    """Where Blender's own evaluation puts the point ``local`` of ``ob`` at ``frames``."""
    scene = bpy.context.scene
    points = []
    for frame in frames:
        for step in range(steps if frame != frames[-1] else 1):
            scene.frame_set(frame, subframe=step / steps)
            points.append(ob.matrix_world @ Vector(local))
    scene.frame_set(SHOWCASE_FRAME)
    return points


def tcb_rotations(station):
    """B.3.4 with B.5.11: the same rotation keys played by Blender's per-channel Bezier (orange) and,
    after TCB Interpolate, by the quaternion TCB curve (blue), each with the trail of its pointer's tip."""
    for x, name, colour, use_tcb in ((-1.7, "Bezier", (0.9, 0.45, 0.12), False),
                                     (1.7, "TCB", (0.2, 0.45, 0.92), True)):
        mat = material(f"Rotation {name}", colour, emission=0.25)
        pointer = shape('CONE', f"Rotation pointer {name}", station.collection, mat, station.at(x, 3.9, 3.0))
        pointer.scale = (0.2, 1.9, 0.2)
        pointer.rotation_mode = 'XYZ'
        for frame, degrees in ROTATION_KEYS:
            pointer.rotation_euler = [math.radians(d) for d in degrees]
            pointer.keyframe_insert("rotation_euler", frame=frame)
        if use_tcb:
            run(bpy.ops.animtools.tcb_interpolate, object=pointer.name)
        frames = list(range(ROTATION_KEYS[0][0], ROTATION_KEYS[-1][0] + 1))
        tube(f"Rotation trail {name}", sampled_tips(pointer, (0.0, 0.5, 0.0), frames, steps=4), 0.04, mat,
             station.collection)


def showcase_spline_path(scene, station):
    """B.5 and B.8.1: a centripetal Catmull-Rom path, travelled at constant speed."""
    pole = material("Path stop", (0.2, 0.2, 0.24), roughness=0.3)
    stops = []
    for index, (x, y, z) in enumerate([(-2.8, -0.4, 0.4), (-1.3, 2.0, 1.7), (0.0, 2.2, 1.8), (1.3, -0.2, 0.6),
                                       (2.8, 1.6, 1.3)]):
        stop = link(bpy.data.objects.new(f"Path stop {index}", None), station.collection)
        stop.location = station.at(x, y, z)
        stops.append(stop)
        shape('SPHERE', f"Path stop marker {index}", station.collection, pole, stop.location, 0.11)
        rod(f"Path stop pole {index}", stop.location, (stop.location.x, stop.location.y, 0.0), 0.02, pole,
            station.collection)
    rider_colour = (0.95, 0.62, 0.05)
    rider = shape('CONE', "Path rider", station.collection, material("Rider", rider_colour), scale=(0.3, 0.7, 0.3))
    bpy.context.view_layer.update()
    made = station.adopt(run(bpy.ops.animtools.spline_path, objects=",".join(stop.name for stop in stops),
                             kind='CENTRIPETAL', object=rider.name, frame_start=1, frame_end=40, follow=True))
    for path in made:
        if path.type == 'CURVE':
            path.data.bevel_depth = 0.03
            path.data.bevel_resolution = 3
            path.data.materials.clear()
            path.data.materials.append(material("Path", (0.3, 0.3, 0.36), roughness=0.35))
    ghost = material("Rider ghost", (0.98, 0.85, 0.55))
    for frame in range(1, 41, 6):
        scene.frame_set(frame)
        copy = shape('CONE', f"Path rider {frame}", station.collection, ghost)
        copy.matrix_world = rider.matrix_world.copy()
        copy.scale = (0.17, 0.4, 0.17)
    scene.frame_set(SHOWCASE_FRAME)
    station.label("Spline path", "centripetal, constant speed, B.5")


def showcase_bounds(scene, station):
    """B.2.10 and Eq. B.32: a convex hull, an oriented box, the exact sphere and an 18-DOP around a head."""
    skin = material("Bounds head", (0.8, 0.74, 0.66))
    head_mesh = _monkey_mesh("Bounds head")
    volumes = [("hull", bpy.ops.animtools.convex_hull, {}, (1.0, 0.42, 0.08)),
               ("box", bpy.ops.animtools.bounding_box, {"kind": 'OBB'}, (0.12, 0.32, 1.0)),
               ("sphere", bpy.ops.animtools.bounding_sphere, {"method": 'EXACT'}, (0.15, 0.65, 0.25)),
               ("18-DOP", bpy.ops.animtools.bounding_slabs, {"directions": '18'}, (0.75, 0.15, 0.7))]
    for index, (kind, operator, options, colour) in enumerate(volumes):
        head = mesh_object(f"Bounds head {index}", head_mesh, skin, station.collection)
        head.location = station.at(-2.5 + 1.67 * index, 1.0, 0.9)
        head.scale = (0.58,) * 3
        head.rotation_euler = (math.radians(-15), math.radians(10 * (index - 1.5)), math.radians(25 * (index - 1.5)))
        bpy.context.view_layer.update()
        wire = material(f"Bounds {kind} wire", colour, emission=0.8)
        fill = material(f"Bounds {kind} fill", colour, alpha=0.12, roughness=0.2)
        for volume in station.adopt(run(operator, objects=head.name, **options)):
            if volume.type == 'MESH' and volume.parent is None:
                outline(volume, wire, fill)
            elif volume.type == 'EMPTY':
                # The sphere is an Empty (its centre and radius), which renders as nothing.
                wire_sphere(f"{head.name} sphere", volume.matrix_world.translation,
                            volume.matrix_world.to_scale().x, wire, fill, station.collection)
    station.label("Bounding volumes", "hull, box, sphere, 18-DOP, B.2.10")


def _monkey_mesh(name):
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_monkey(bm)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    mesh.materials.append(None)
    return mesh


def wire_sphere(name, centre, radius, wire, fill, collection, thickness=0.018):
    """A sphere drawn as 12 meridians and 5 parallels of thin tubes over a faint skin."""
    curve = bpy.data.curves.new(f"{name} wires", 'CURVE')
    curve.dimensions = '3D'
    curve.bevel_depth = thickness
    curve.bevel_resolution = 2
    ring = [2 * math.pi * i / 64 for i in range(64)]
    loops = [[Matrix.Rotation(math.pi * meridian / 12, 3, 'Z') @ Vector((math.sin(a), 0.0, math.cos(a)))
              for a in ring] for meridian in range(12)]
    for parallel in range(1, 6):
        latitude = math.pi * parallel / 6 - math.pi / 2
        loops.append([Vector((math.cos(latitude) * math.cos(a), math.cos(latitude) * math.sin(a),
                              math.sin(latitude))) for a in ring])
    for loop in loops:
        spline = curve.splines.new('POLY')
        spline.points.add(len(loop) - 1)
        spline.points.foreach_set("co", [c for p in loop for c in (*(centre + radius * p), 1.0)])
        spline.use_cyclic_u = True
    curve.materials.append(wire)
    link(bpy.data.objects.new(f"{name} wires", curve), collection)
    shape('SPHERE', f"{name} skin", collection, fill, centre, radius)


def showcase_kinematics(scene, station):
    """B.4 + B.9: a Puma 560 built from its DH table, posed by IK so its tool meets a target."""
    made = station.adopt(run(bpy.ops.animtools.dh_build_armature, source='PUMA560'))
    arm = next(ob for ob in made if ob.type == 'ARMATURE')
    size = 3.8
    arm.location, arm.scale = station.at(-1.8, 1.9, 0.0), (size,) * 3
    target = link(bpy.data.objects.new("IK target", None), station.collection)
    target.location = arm.location + size * Vector((0.62, -0.38, 0.32))  # within the Puma's reach
    target.rotation_euler = (math.radians(180), 0.0, math.radians(30))
    bpy.context.view_layer.update()
    run(bpy.ops.animtools.dh_solve_ik, armature=arm.name, target=target.name)
    bpy.context.view_layer.update()
    draw_robot(arm, station.collection)

    # The target: a small frame (x red, y green, z blue) on a stand, where the tool arrives.
    stand = material("IK stand", (0.35, 0.36, 0.4), roughness=0.5)
    rod("IK stand", (target.location.x, target.location.y, 0.0), target.location - Vector((0, 0, 0.55)), 0.16,
        stand, station.collection)
    frame = target.matrix_world.to_3x3()
    for axis, colour in zip(range(3), ((0.9, 0.08, 0.05), (0.1, 0.7, 0.1), (0.1, 0.25, 0.95))):
        rod(f"IK target {'xyz'[axis]}", target.location, target.location + 0.6 * frame.col[axis], 0.035,
            material(f"IK axis {axis}", colour, emission=0.6), station.collection)
    station.label("DH robot, IK", "Puma 560 reaching a target, B.4")


def draw_robot(arm, collection):
    """Solid links and joints on a DH armature's bones, parented to them so they follow any pose.

    A link runs from a bone's head along the bone to its end and on to the
    next joint; a joint is a short cylinder along the bone's z (the axis a
    revolute joint turns about).  Joints that share a place (the wrist) get a
    sphere.
    """
    body = material("Robot link", (0.93, 0.5, 0.08), roughness=0.35)
    joint_material = material("Robot joint", (0.16, 0.17, 0.2), roughness=0.3, metallic=0.6)
    world = arm.matrix_world
    scale = world.to_scale().x
    bones = {bone.name: bone for bone in arm.pose.bones}
    tool_bone = arm.animtools_dh.tool_bone
    radius = 0.055 * scale

    def attach(ob, bone_name):
        # Blender hangs a bone's child on the bone's tail; the inverse of that frame keeps the part in place.
        bone = bones[bone_name]
        ob.parent, ob.parent_type, ob.parent_bone = arm, 'BONE', bone_name
        ob.matrix_parent_inverse = (world @ bone.matrix @ Matrix.Translation((0.0, bone.length, 0.0))).inverted()

    def head(bone):
        return world @ bone.head

    first = next(bone for bone in arm.pose.bones if bone.parent is None)
    base = head(first)
    floor_point = Vector((base.x, base.y, 0.0))
    for ob in (rod("Robot pedestal", floor_point, base, radius * 1.35, body, collection),
               rod("Robot foot", floor_point, floor_point + Vector((0, 0, 0.08)), radius * 3.2, joint_material,
                   collection)):
        ob.parent = arm
        ob.matrix_parent_inverse = world.inverted()

    for name, bone in bones.items():
        children = [child for child in bone.children]
        start, end = head(bone), world @ bone.tail
        if name == tool_bone:
            attach(rod("Robot flange", start, end, radius * 0.55, joint_material, collection), name)
            attach(shape('SPHERE', "Robot tool tip", collection,
                         material("Robot tip", (0.9, 0.1, 0.08), emission=0.8), end, radius * 0.45), name)
            continue
        for child in children:
            following = head(child)
            if (following - start).length > 1e-4:
                # Along the bone, then across to the next joint (the DH offset d or a).
                corner = end if (end - start).dot(following - start) > 0 and \
                    (following - end).length < (following - start).length else following
                attach(rod(f"Robot link {name}", start, corner, radius, body, collection), name)
                if (following - corner).length > 1e-4:
                    attach(rod(f"Robot offset {name}", corner, following, radius, body, collection), name)
                    attach(shape('SPHERE', f"Robot elbow {name}", collection, body, corner, radius), name)
        axis = (world.to_3x3() @ bone.matrix.to_3x3()).col[2].normalized()
        width = radius * 1.5
        attach(rod(f"Robot joint {name}", start - width * axis, start + width * axis, radius * 1.25,
                   joint_material, collection), name)
        attach(shape('SPHERE', f"Robot hub {name}", collection, joint_material, start, radius * 1.15), name)


def showcase_noise(scene, station, cache_folder):
    """B.6: a ball and a patch of ground displaced by looping fractal noise, baked to PC2 point caches."""
    blob = mesh_object("Noise ball", _ico_mesh("Noise ball", 5), material("Noise ball", (0.25, 0.55, 0.9),
                                                                          roughness=0.3), station.collection)
    blob.location = station.at(-1.6, 1.2, 1.35)
    ground = link(bpy.data.objects.new("Noise ground", _grid_mesh("Noise ground", 96, 3.2)), station.collection)
    ground.location = station.at(1.9, 0.9, 0.02)
    ground.data.materials.append(material("Noise ground", (0.45, 0.62, 0.3), roughness=0.7))
    bpy.context.view_layer.update()
    run(bpy.ops.animtools.bake_noise_displacement, objects=blob.name, filepath=str(cache_folder / "noise_ball.pc2"),
        amplitude=0.45, frequency=1.3, octaves=5, mode='FRACTAL', seed=1986, speed=0.04, loop_period=24,
        frame_start=1, frame_end=24)
    run(bpy.ops.animtools.bake_noise_displacement, objects=ground.name,
        filepath=str(cache_folder / "noise_ground.pc2"), amplitude=0.9, frequency=0.6, octaves=6,
        mode='TURBULENCE', direction='Z', seed=7, speed=0.03, loop_period=24, frame_start=1, frame_end=24)
    station.label("Noise bake", "looping fractal noise to PC2, B.6")


def _ico_mesh(name, subdivisions):
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=subdivisions, radius=1.0)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    mesh.materials.append(None)
    return mesh


def _grid_mesh(name, cuts, size):
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=cuts, y_segments=cuts, size=size / 2)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    return mesh


def showcase_dynamics(scene, station):
    """B.7 + B.8.3: a ball thrown onto the floor, bouncing under leapfrog integration."""
    colour = (0.95, 0.72, 0.05)
    ball = shape('SPHERE', "Bouncing ball", station.collection, material("Ball", colour, roughness=0.3),
                 station.at(-3.1, 1.0, 3.4), 0.28)
    bpy.context.view_layer.update()
    run(bpy.ops.animtools.bake_dynamics, objects=ball.name, use_scene_range=False, frame_start=1, frame_end=72,
        method='LEAPFROG', substeps=20, velocity=(2.3, 0.0, 0.0), restitution=0.72, friction=0.1,
        ground_height=0.28)
    frames = list(range(1, 73))
    path = sampled_positions(ball, frames)
    tube("Ball trajectory", path, 0.025, material("Ball trajectory", (0.55, 0.42, 0.05)), station.collection)
    dots = material("Ball frames", colour, emission=0.4)
    for frame, point in zip(frames[::3], path[::3]):
        shape('SPHERE', f"Ball at {frame}", station.collection, dots, point, 0.075)
    station.label("Dynamics", "leapfrog bounce, B.7 + B.8.3")


def showcase_camera(scene, station):
    """B.11: a camera recovered from 13 markers and the pixels a reference camera sees them at."""
    board = material("Calibration board", (0.7, 0.7, 0.68), roughness=0.8)
    dot = material("Calibration marker", INK, roughness=0.4)
    rig_origin = station.at(0.6, 2.2, 0.0)
    # A corner of two boards: markers on two planes, which a camera needs (one plane leaves it undetermined).
    for name, location, scale in (("Calibration wall", (0.0, 0.0, 1.4), (1.6, 0.04, 1.4)),
                                  ("Calibration side", (1.64, -1.2, 1.4), (0.04, 1.2, 1.4))):
        shape('CUBE', name, station.collection, board, rig_origin + Vector(location), scale)
    markers = []
    wall = [(x, -0.06, z) for x in (-1.1, -0.2, 0.7) for z in (0.6, 1.5, 2.4)]
    side = [(1.58, y, z) for y in (-0.5, -1.8) for z in (0.9, 2.0)]
    for index, location in enumerate(wall + side):
        markers.append(shape('SPHERE', f"Marker {index + 1:02d}", station.collection, dot,
                             rig_origin + Vector(location), 0.08))

    reference = link(bpy.data.objects.new("Reference Camera", bpy.data.cameras.new("Reference Camera")),
                     station.collection)
    reference.data.lens = 28
    reference.location = station.at(-1.6, -1.6, 1.9)
    reference.rotation_euler = (rig_origin + Vector((0.3, -0.6, 1.3)) - reference.location) \
        .to_track_quat('-Z', 'Y').to_euler()
    bpy.context.view_layer.update()
    width, height = scene.render.resolution_x, scene.render.resolution_y
    points = scene.animtools_calibration_points
    points.clear()
    pixels = []
    for marker in markers:
        seen = world_to_camera_view(scene, reference, marker.matrix_world.translation)
        row = points.add()
        row.target = marker
        row.pixel_x, row.pixel_y = seen.x * width, (1.0 - seen.y) * height
        pixels.append((row.pixel_x, row.pixel_y))
    made = station.adopt(run(bpy.ops.animtools.calibrate_camera, camera="Calibrated Camera", set_active=False))
    calibrated = next(ob for ob in made if ob.type == 'CAMERA')
    bpy.context.view_layer.update()
    draw_camera(scene, calibrated, pixels, markers, station.collection)
    station.label("Camera calibration", "13 markers and their pixels, B.11")


def draw_camera(scene, camera, pixels, markers, collection):
    """The calibrated camera as a body, its frustum, its image plane with the pixels, and rays through them.

    Each ray leaves the camera through a marker's pixel on the image plane;
    it meets the marker only if the calibration is right.
    """
    world = camera.matrix_world
    centre = world.translation
    frame = [Vector(corner) for corner in camera.data.view_frame(scene=scene)]  # tr, br, bl, tl at depth -z
    depth = -frame[0].z
    plane = 0.8 / depth  # the drawn image plane, 0.8 m in front of the camera
    dark = material("Camera body", (0.1, 0.1, 0.12), roughness=0.35)
    edge = material("Camera frustum", (0.1, 0.45, 0.85), emission=0.7)
    ray = material("Camera ray", (0.95, 0.4, 0.1), emission=1.2)
    screen = material("Camera image", (0.95, 0.95, 1.0), alpha=0.35, roughness=0.2)
    body = shape('CUBE', "Calibrated camera body", collection, dark, scale=(0.16, 0.12, 0.2))
    body.matrix_world = world @ Matrix.Translation((0, 0, 0.2)) @ Matrix.Diagonal((0.16, 0.12, 0.2, 1.0))
    rod("Calibrated camera lens", world @ Vector((0, 0, -0.02)), world @ Vector((0, 0, -0.14)), 0.07, dark, collection)
    # The frustum's edges stop at the nearest marker (a camera looks down its -z): drawn to the farthest,
    # a wide lens's edges would reach far past the rig.
    reach = min(-(world.inverted() @ marker.matrix_world.translation).z for marker in markers) / depth
    far = [world @ (corner * reach * 1.05) for corner in frame]
    near = [world @ (corner * plane) for corner in frame]
    for index, (a, b) in enumerate(zip(near, near[1:] + near[:1])):
        rod(f"Image plane edge {index}", a, b, 0.012, edge, collection)
    for index, corner in enumerate(far):
        rod(f"Frustum edge {index}", centre, corner, 0.01, edge, collection)
    image = bpy.data.meshes.new("Calibrated image plane")
    image.from_pydata([tuple(p) for p in near], [], [(0, 1, 2, 3)])
    image.materials.append(screen)
    link(bpy.data.objects.new("Calibrated image plane", image), collection)

    width, height = scene.render.resolution_x, scene.render.resolution_y
    top_right, bottom_right, bottom_left, top_left = frame
    for index, ((x, y), marker) in enumerate(zip(pixels, markers)):
        local = top_left + (x / width) * (top_right - top_left) + (y / height) * (bottom_left - top_left)
        on_plane = world @ (local * plane)
        depth_of_marker = -(world.inverted() @ marker.matrix_world.translation).z
        end = world @ (local * (depth_of_marker / depth))
        rod(f"Ray {index + 1:02d}", centre, end, 0.008, ray, collection)
        shape('SPHERE', f"Pixel {index + 1:02d}", collection, ray, on_plane, 0.028)


# --- Rendering -------------------------------------------------------------------------------------------------

def configure_render(scene, samples, resolution):
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = samples
    scene.cycles.use_adaptive_sampling = True
    scene.cycles.adaptive_threshold = 0.03
    scene.cycles.use_denoising = True
    scene.cycles.denoiser = 'OPENIMAGEDENOISE'
    # Diffuse, opaque props: a few bounces light them fully and keep two CPU cores fast.
    scene.cycles.max_bounces = 3
    scene.cycles.diffuse_bounces = scene.cycles.glossy_bounces = 1
    scene.cycles.transmission_bounces = scene.cycles.transparent_max_bounces = 6
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    settings = scene.render.image_settings
    settings.file_format = 'PNG'
    settings.color_mode = 'RGB'
    settings.color_depth = '8'
    settings.compression = 100
    for stamp in ("date", "time", "render_time", "frame", "frame_range", "memory", "hostname", "camera", "lens",
                  "scene", "marker", "filename", "sequencer_strip", "note"):
        setattr(scene.render, f"use_stamp_{stamp}", False)
    # Standard keeps the props' colours as chosen (AgX and Filmic grey them), and the contrast look
    # makes the ink black and the floor light.
    scene.view_settings.view_transform = 'Standard'
    try:
        scene.view_settings.look = 'Medium High Contrast'
    except TypeError:  # a colour configuration whose looks have other names
        scene.view_settings.look = 'None'


def rendered_points(objects, most=400):
    """Up to ``most`` world-space vertices of each of ``objects`` that shows in a render.

    Vertices, not bounding boxes: the box of a rotated head or a curve is
    far larger than what the camera sees, and a picture framed on boxes is
    mostly floor.
    """
    depsgraph = bpy.context.evaluated_depsgraph_get()
    points = []
    for ob in objects:
        if ob.type not in {'MESH', 'CURVE', 'FONT'} or ob.hide_render:
            continue
        evaluated = ob.evaluated_get(depsgraph)
        mesh = evaluated.to_mesh()
        try:
            count = len(mesh.vertices)
            if count:
                local = np.empty(count * 3, dtype=np.float32)
                mesh.vertices.foreach_get("co", local)
                chosen = local.reshape(count, 3)[::max(1, count // most)]
                world = np.array(evaluated.matrix_world, dtype=np.float64)
                points.extend(Vector(p) for p in chosen @ world[:3, :3].T + world[:3, 3])
        finally:
            evaluated.to_mesh_clear()
    return points


def frame_camera(scene, camera, points, elevation, azimuth, lens, margin=1.1):
    """Aim ``camera`` down ``elevation`` degrees from ``azimuth`` and pull it back until ``points`` fit."""
    camera.data.lens = lens
    camera.data.clip_end = 500.0
    direction = Vector((math.sin(math.radians(azimuth)) * math.cos(math.radians(elevation)),
                        -math.cos(math.radians(azimuth)) * math.cos(math.radians(elevation)),
                        math.sin(math.radians(elevation))))
    camera.rotation_mode = 'QUATERNION'
    camera.rotation_quaternion = (-direction).to_track_quat('-Z', 'Y')
    camera.data.shift_x = camera.data.shift_y = 0.0
    centre = sum(points, Vector()) / len(points)
    spread = [centre + margin * (point - centre) for point in points]
    depsgraph = bpy.context.evaluated_depsgraph_get()
    location, _ = camera.camera_fit_coords(depsgraph, [c for point in spread for c in point])
    camera.location = location
    bpy.context.view_layer.update()
    # The fit fills the tighter direction; a lens shift centres the props in the other one too.
    seen = [world_to_camera_view(scene, camera, point) for point in spread]
    width, height = scene.render.resolution_x, scene.render.resolution_y
    middle_x = (min(v.x for v in seen) + max(v.x for v in seen)) / 2 - 0.5
    middle_y = (min(v.y for v in seen) + max(v.y for v in seen)) / 2 - 0.5
    # Shifts are fractions of the frame's longer side.
    camera.data.shift_x = middle_x * min(1.0, width / height)
    camera.data.shift_y = middle_y * min(1.0, height / width)


#: Close-ups for the README: file name, the stations shown, and the view (elevation, azimuth, lens).
PICTURES = [
    ("demo_bounds.png", ["bounds"], (24, -8, 50)),
    ("demo_curves.png", ["tcb", "spline_path"], (24, -14, 50)),
    ("demo_kinematics.png", ["kinematics"], (22, -24, 45)),
    ("demo_noise.png", ["noise"], (26, -10, 50)),
    ("demo_dynamics.png", ["dynamics"], (18, -6, 50)),
    ("demo_camera.png", ["camera"], (26, -48, 40)),
]


def render(scene, path):
    started = time.monotonic()
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    seconds = time.monotonic() - started
    print(f"wrote {path} ({scene.render.resolution_x}x{scene.render.resolution_y}, {seconds:.1f} s, "
          f"{path.stat().st_size / 1000:.0f} kB)")
    return seconds


def render_pictures(scene, stations, folder, resolution):
    """The showcase and each close-up into ``folder``, only the stations shown visible in each."""
    folder.mkdir(parents=True, exist_ok=True)
    stage = {ob.name_full for ob in bpy.data.collections["Stage"].objects}
    showcase_camera = scene.camera
    closeup = bpy.data.objects.new("Close-up Camera", bpy.data.cameras.new("Close-up Camera"))
    bpy.data.collections["Stage"].objects.link(closeup)
    scene.render.resolution_x, scene.render.resolution_y = resolution
    timings = {"showcase.png": render(scene, folder / "showcase.png")}
    hidden = {ob.name_full: ob.hide_render for ob in bpy.data.objects}
    try:
        scene.camera = closeup
        for filename, shown, (elevation, azimuth, lens) in PICTURES:
            members = {ob.name_full for key in shown for ob in stations[key].objects()} \
                - {name for key in shown for name in stations[key].labels}
            for ob in bpy.data.objects:
                ob.hide_render = hidden[ob.name_full] or (ob.name_full not in members and ob.name_full not in stage)
            bpy.context.view_layer.update()
            visible = [bpy.data.objects[name] for name in members]
            frame_camera(scene, closeup, rendered_points(visible), elevation, azimuth, lens)
            timings[filename] = render(scene, folder / filename)
    finally:
        for ob in bpy.data.objects:
            ob.hide_render = hidden.get(ob.name_full, ob.hide_render)
        scene.camera = showcase_camera
        bpy.data.objects.remove(closeup)
    for filename in timings:
        shrink_png(folder / filename, PICTURE_BYTES)
    return timings


# --- Small PNGs ------------------------------------------------------------------------------------------------

def shrink_png(path, limit):
    """Rewrite ``path`` as a 256-colour palette PNG when it is larger than ``limit`` bytes.

    Renders of flat props on a plain floor hold few colours; a palette
    picked from the picture itself keeps them and makes the file several
    times smaller, so the committed pictures stay small.
    """
    if path.stat().st_size <= limit:
        return
    image = bpy.data.images.load(str(path))
    try:
        width, height = image.size
        pixels = np.empty(width * height * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
    finally:
        bpy.data.images.remove(image)
    rgb = np.round(pixels.reshape(height, width, 4)[::-1, :, :3] * 255).astype(np.uint8)  # Blender's rows go up
    palette = _palette(rgb.reshape(-1, 3), 256)
    indices = _nearest(_dithered(rgb).reshape(-1, 3), palette.astype(np.float32))
    _write_palette_png(path, indices.astype(np.uint8).reshape(height, width), palette)
    print(f"  reduced to a palette: {path.stat().st_size / 1000:.0f} kB")


def _palette(colours, size, rounds=12, weight_power=0.3):
    """``size`` colours for ``colours`` (n, 3) uint8, by weighted k-means over 15-bit colour bins.

    A bin weighs its pixel count to a small power: by count alone the floor
    would take most entries and a small prop's shading would collapse to
    flat bands.
    """
    bins = colours.astype(np.int64) >> 3
    keys = (bins[:, 0] << 10) | (bins[:, 1] << 5) | bins[:, 2]
    _, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    points = np.stack([np.bincount(inverse, colours[:, channel].astype(np.float64)) for channel in range(3)],
                      axis=1) / counts[:, None]
    weights = counts.astype(np.float64) ** weight_power
    size = min(size, len(points))
    # k-means++ seeds: each next seed far from those taken, so no colour region starts without one.
    rng = np.random.default_rng(0)
    chosen = [rng.choice(len(points), p=weights / weights.sum())]
    distance = ((points - points[chosen[0]]) ** 2).sum(axis=1)
    for _ in range(size - 1):
        odds = weights * distance
        chosen.append(rng.choice(len(points), p=odds / odds.sum()) if odds.sum() > 0 else int(np.argmax(weights)))
        distance = np.minimum(distance, ((points - points[chosen[-1]]) ** 2).sum(axis=1))
    centres = points[chosen].copy()
    for _ in range(rounds):
        nearest = _nearest(points.astype(np.float32), centres.astype(np.float32))
        mass = np.bincount(nearest, weights, size)
        for channel in range(3):
            total = np.bincount(nearest, weights * points[:, channel], size)
            centres[:, channel] = np.where(mass > 0, total / np.maximum(mass, 1e-12), centres[:, channel])
    return np.round(centres).astype(np.uint8)


def _dithered(rgb, amplitude=6.0):
    """``rgb`` (h, w, 3) plus a 4 x 4 Bayer pattern: where a gradient falls between two palette
    entries, it becomes a fine mix of both instead of a band."""
    bayer = (np.array([[0, 8, 2, 10], [12, 4, 14, 6], [3, 11, 1, 9], [15, 7, 13, 5]]) + 0.5) / 16 - 0.5
    height, width = rgb.shape[:2]
    pattern = np.tile(bayer, (height // 4 + 1, width // 4 + 1))[:height, :width]
    return np.clip(rgb.astype(np.float32) + amplitude * pattern[..., None], 0, 255)


def _nearest(colours, centres, block=65_536):
    found = np.empty(len(colours), dtype=np.int64)
    squared = (centres ** 2).sum(axis=1)
    for start in range(0, len(colours), block):
        chunk = colours[start:start + block]
        found[start:start + block] = np.argmin(squared[None, :] - 2.0 * chunk @ centres.T, axis=1)
    return found


def _write_palette_png(path, indices, palette):
    def chunk(kind, data):
        return (len(data).to_bytes(4, "big") + kind + data
                + zlib.crc32(kind + data).to_bytes(4, "big"))

    height, width = indices.shape
    header = width.to_bytes(4, "big") + height.to_bytes(4, "big") + bytes((8, 3, 0, 0, 0))
    rows = np.hstack((np.zeros((height, 1), dtype=np.uint8), indices)).tobytes()  # filter 0 on every row
    data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"PLTE", palette.tobytes())
            + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))
    partial = path.with_suffix(".partial.png")
    partial.write_bytes(data)
    partial.replace(path)


# --- Main ------------------------------------------------------------------------------------------------------

def build(scene, cache_folder):
    build_stage(scene)
    layout = {
        "bounds": (showcase_bounds, "Bounds", -1.5, 0),
        "maths": (showcase_maths, "Maths", -0.5, 0),
        "noise": (lambda scene, station: showcase_noise(scene, station, cache_folder), "Noise", 0.5, 0),
        "dynamics": (showcase_dynamics, "Dynamics", 1.5, 0),
        "kinematics": (showcase_kinematics, "Kinematics", -1.5, 1),
        "tcb": (showcase_tcb, "TCB", -0.5, 1),
        "spline_path": (showcase_spline_path, "Spline Path", 0.5, 1),
        "camera": (showcase_camera, "Camera", 1.5, 1),
    }
    stations = {}
    for key, (showcase, title, column, row) in layout.items():
        stations[key] = Station(scene, title, column, row)
        showcase(scene, stations[key])
    scene.frame_set(SHOWCASE_FRAME)
    everything = [ob for station in stations.values() for ob in station.objects()]
    frame_camera(scene, scene.camera, rendered_points(everything), *SHOWCASE_VIEW, margin=1.03)
    return stations


def main():
    parser = argparse.ArgumentParser(description="Build and render the AnimTools showcase scene.")
    parser.add_argument("--samples", type=int, default=16, help="Cycles samples per pixel (denoised)")
    parser.add_argument("--resolution", type=int, nargs=2, default=SHOWCASE_RESOLUTION, metavar=("W", "H"))
    parser.add_argument("--output-dir", type=Path, default=blender_session.CHECKOUT / "demo")
    parser.add_argument("--pictures", type=Path, metavar="DIR",
                        help="also render showcase.png and one close-up per capability into DIR (for the README)")
    parser.add_argument("--picture-resolution", type=int, nargs=2, default=PICTURE_RESOLUTION, metavar=("W", "H"))
    parser.add_argument("--no-render", action="store_true", help="save the .blend only")
    options = parser.parse_args(blender_session.script_arguments())

    started = time.monotonic()
    blender_session.enable_extension(prefer_checkout=True)
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    scene = bpy.context.scene
    # The resolution is set first: the calibration's pixels refer to it.
    configure_render(scene, options.samples, options.resolution)
    options.output_dir.mkdir(parents=True, exist_ok=True)
    stations = build(scene, options.output_dir.resolve())
    print(f"built the scene in {time.monotonic() - started:.1f} s")

    blend = options.output_dir / "animtools_demo.blend"
    bpy.context.preferences.filepaths.save_version = 0  # no .blend1 backups beside the output
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    print(f"wrote {blend}")
    if options.no_render:
        return
    render(scene, options.output_dir / "animtools_demo.png")
    if options.pictures:
        render_pictures(scene, stations, options.pictures, options.picture_resolution)


if __name__ == "__main__":
    main()
