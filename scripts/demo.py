"""Build the AnimTools showcase scene headless and render a picture of it.

    python scripts/demo.py [--samples N] [--resolution W H] [--output-dir DIR]
    blender -b --factory-startup --python scripts/demo.py -- [same options]

Writes ``animtools_demo.blend`` and ``animtools_demo.png`` (Cycles on the CPU)
to ``demo/`` in the checkout.  Every capability adds one ``showcase_*``
function below; each uses the add-on's operators the way a user would.
"""

import argparse
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import blender_session  # noqa: E402

blender_session.isolate_user_resources()
import bpy  # noqa: E402
import mathutils  # noqa: E402


def material(name, colour, emission=0.0):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    shader = mat.node_tree.nodes["Principled BSDF"]
    shader.inputs["Base Color"].default_value = (*colour, 1.0)
    shader.inputs["Roughness"].default_value = 0.45
    if emission:
        shader.inputs["Emission Color"].default_value = (*colour, 1.0)
        shader.inputs["Emission Strength"].default_value = emission
    return mat


def link(ob, collection):
    collection.objects.link(ob)
    return ob


def add_primitive(operator, collection, mat, **options):
    """A mesh primitive moved from the active collection into ``collection``."""
    operator(**options)
    ob = bpy.context.active_object
    for owner in list(ob.users_collection):
        owner.objects.unlink(ob)
    collection.objects.link(ob)
    ob.data.materials.append(mat)
    return ob


def rod(name, start, end, radius, mat, collection):
    """A cylinder from ``start`` to ``end``: how a line or segment shows in a render."""
    start, end = mathutils.Vector(start), mathutils.Vector(end)
    axis = end - start
    ob = add_primitive(bpy.ops.mesh.primitive_cylinder_add, collection, mat, vertices=24,
                       radius=radius, depth=axis.length, location=(start + end) / 2)
    ob.name = name
    ob.rotation_mode = 'QUATERNION'
    ob.rotation_quaternion = axis.to_track_quat('Z', 'Y')
    return ob


def build_stage(scene):
    stage = bpy.data.collections.new("Stage")
    scene.collection.children.link(stage)
    floor = add_primitive(bpy.ops.mesh.primitive_plane_add, stage, material("Floor", (0.82, 0.82, 0.8)),
                          size=40.0, location=(0.0, 0.0, -0.01))
    floor.name = "Floor"
    focus = link(bpy.data.objects.new("Camera Focus", None), stage)
    focus.location = (0.3, 2.6, 0.6)
    camera = link(bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera")), stage)
    camera.location = (0.3, -13.5, 10.0)
    camera.data.lens = 30
    track = camera.constraints.new('TRACK_TO')
    track.target = focus
    scene.camera = camera
    sun = link(bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN')), stage)
    sun.data.energy = 3.0
    sun.rotation_euler = (math.radians(50), math.radians(10), math.radians(30))
    world = bpy.data.worlds.new("World")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.55, 0.62, 0.72, 1.0)
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.6
    scene.world = world


def label(text, location, collection, size=0.45):
    """Flat text on the floor naming what stands behind it."""
    curve = bpy.data.curves.new(f"Label {text}", 'FONT')
    curve.body = text
    curve.size = size
    curve.align_x = 'CENTER'
    ob = link(bpy.data.objects.new(f"Label {text}", curve), collection)
    ob.location = location
    ob.data.materials.append(bpy.data.materials.get("Label") or material("Label", (0.08, 0.08, 0.1)))
    return ob


def showcase_closest_points(scene):
    """Eq. B.30: the shortest segment between two skew axes."""
    group = bpy.data.collections.new("Closest Points")
    scene.collection.children.link(group)
    first = link(bpy.data.objects.new("Axis A", None), group)
    first.location = (-4.5, 0.0, 1.0)
    first.rotation_euler = (0.0, math.radians(35), 0.0)
    second = link(bpy.data.objects.new("Axis B", None), group)
    second.location = (-3.0, 1.5, 2.5)
    second.rotation_euler = (math.radians(90), 0.0, math.radians(60))
    bpy.context.view_layer.update()
    bpy.ops.animtools.closest_points(object=first.name, target=second.name, axis='Z')
    segment = bpy.data.objects[f"Closest {first.name} {second.name}"]

    grey = material("Axis", (0.15, 0.2, 0.3))
    for ob in (first, second):
        direction = ob.matrix_world.to_3x3().col[2].normalized()
        origin = ob.matrix_world.translation
        rod(f"{ob.name} line", origin - 2.5 * direction, origin + 2.5 * direction, 0.05, grey, group)
    ends = [segment.matrix_world @ v.co for v in segment.data.vertices]
    accent = material("Closest", (1.0, 0.35, 0.05), emission=2.0)
    rod("Closest segment", ends[0], ends[1], 0.07, accent, group)
    for index, point in enumerate(ends):
        add_primitive(bpy.ops.mesh.primitive_uv_sphere_add, group, accent, radius=0.16,
                      location=point).name = f"Closest point {index}"
    label("closest points, Eq. B.30", (-3.8, -1.4, 0.0), group)


def showcase_slerp(scene):
    """B.3.4: a head turning at constant angular speed, shown as ghosts along its path."""
    group = bpy.data.collections.new("Slerp")
    scene.collection.children.link(group)
    head = add_primitive(bpy.ops.mesh.primitive_monkey_add, group, material("Head", (0.2, 0.55, 0.9)),
                         size=1.0, location=(3.5, 0.0, 1.0))
    head.name = "Slerp Head"
    head.rotation_euler = (0.0, 0.0, math.radians(-40))
    target = link(bpy.data.objects.new("Slerp Target", None), group)
    target.rotation_euler = (math.radians(60), math.radians(-30), math.radians(150))
    bpy.context.view_layer.update()
    bpy.ops.animtools.bake_slerp(object=head.name, target=target.name, frame_start=1, frame_end=48)

    ghost_material = material("Ghost", (0.75, 0.85, 1.0))
    for index, frame in enumerate((1, 12, 24, 36, 48)):
        scene.frame_set(frame)
        ghost = link(bpy.data.objects.new(f"Slerp frame {frame}", head.data.copy()), group)
        ghost.data.materials.clear()
        ghost.data.materials.append(ghost_material if frame not in (1, 48) else head.data.materials[0])
        ghost.matrix_world = head.matrix_world.copy()
        ghost.location = (0.6 + 1.7 * index, 2.2, 1.0)
    scene.frame_set(1)
    label("slerp, B.3.4", (4.6, -1.4, 0.0), group)


def trail(name, ob, frames, radius, mat, collection):
    """Small spheres where Blender's own animation puts ``ob`` at each frame."""
    scene = bpy.context.scene
    mesh = None
    for frame in frames:
        scene.frame_set(frame)
        dot = add_primitive(bpy.ops.mesh.primitive_uv_sphere_add, collection, mat, radius=radius,
                            location=ob.matrix_world.translation, segments=12, ring_count=6) if mesh is None else \
            link(bpy.data.objects.new(f"{name} {frame}", mesh), collection)
        if mesh is None:
            mesh = dot.data
        dot.name = f"{name} {frame}"
        dot.location = ob.matrix_world.translation
    scene.frame_set(1)


def showcase_tcb(scene):
    """B.5.11: one set of keys, three tensions, as played back by Blender's F-curves."""
    group = bpy.data.collections.new("TCB")
    scene.collection.children.link(group)
    keys = [(1, 0.0), (10, 2.2), (18, 0.4), (30, 2.6), (40, 0.2)]
    colours = {-0.6: (0.95, 0.3, 0.3), 0.0: (0.3, 0.75, 0.35), 0.8: (0.3, 0.4, 0.95)}
    for row, (tension, colour) in enumerate(colours.items()):
        ball = link(bpy.data.objects.new(f"TCB ball {tension:+.1f}", None), group)
        for frame, height in keys:
            ball.location = (-7.0 + frame * 0.15, 8.5 + row * 1.0, 0.3 + height)
            ball.keyframe_insert("location", frame=frame)
        bpy.ops.animtools.tcb_interpolate(object=ball.name, tension=tension)
        trail(ball.name, ball, range(1, 41), 0.09, material(f"Trail {tension}", colour), group)
    label("TCB tension -0.6, 0, 0.8, B.5.11", (-4.0, 7.2, 0.0), group)


def showcase_spline_path(scene):
    """B.5 and B.8.1: a centripetal Catmull-Rom path, travelled at constant speed."""
    group = bpy.data.collections.new("Spline Path")
    scene.collection.children.link(group)
    stops = []
    for index, location in enumerate([(1.0, 8.0, 0.5), (3.0, 11.0, 2.5), (4.2, 11.1, 2.6), (6.0, 8.5, 0.8), (7.5, 10.5, 1.5)]):
        stop = link(bpy.data.objects.new(f"Path stop {index}", None), group)
        stop.location = location
        stops.append(stop)
    rider = add_primitive(bpy.ops.mesh.primitive_cone_add, group, material("Rider", (0.95, 0.7, 0.1)),
                          radius1=0.25, depth=0.7, location=(0, 0, 0))
    rider.name = "Path rider"
    rider.rotation_euler = (0.0, 0.0, 0.0)
    bpy.context.view_layer.update()
    bpy.ops.animtools.spline_path(objects=",".join(stop.name for stop in stops), kind='CENTRIPETAL',
                                  object=rider.name, frame_start=1, frame_end=40, follow=True)
    path = next(ob for ob in bpy.data.objects if ob.name.startswith("Path Centripetal"))
    for owner in list(path.users_collection):
        owner.objects.unlink(path)
    group.objects.link(path)
    path.data.bevel_depth = 0.035
    path.data.materials.append(material("Path", (0.2, 0.2, 0.25)))
    trail("Path rider", rider, range(1, 41, 3), 0.09, material("Rider trail", (0.95, 0.7, 0.1)), group)
    label("spline path, B.5 + B.8.1", (4.4, 7.2, 0.0), group)


def wireframe(ob, mat, thickness=0.02):
    """Render a volume as its edges, so the mesh inside stays visible."""
    modifier = ob.modifiers.new("Wire", 'WIREFRAME')
    modifier.thickness = thickness
    ob.data.materials.append(mat)
    ob.display_type = 'TEXTURED'


def showcase_bounds(scene):
    """B.2.10: a head's convex hull, oriented box and exact bounding sphere."""
    group = bpy.data.collections.new("Bounds")
    scene.collection.children.link(group)
    skin = material("Bounds head", (0.85, 0.8, 0.75))
    heads = []
    for index, x in enumerate((-1.7, 0.0, 1.7)):
        head = add_primitive(bpy.ops.mesh.primitive_monkey_add, group, skin, size=1.1, location=(x, -3.2, 0.9))
        head.name = f"Bounds head {index}"
        head.rotation_euler = (math.radians(10), 0.0, math.radians(20 * (index - 1)))
        heads.append(head)
    bpy.context.view_layer.update()
    bpy.ops.animtools.convex_hull(objects=heads[0].name)
    bpy.ops.animtools.bounding_box(objects=heads[1].name, kind='OBB')
    bpy.ops.animtools.bounding_sphere(objects=heads[2].name, method='EXACT', add_mesh=True)
    volumes = bpy.data.collections["AnimTools Bounds"]
    colours = {"Convex": (1.0, 0.45, 0.1), "Box": (0.1, 0.3, 1.0), "Sphere": (0.3, 0.75, 0.35)}
    for ob in volumes.objects:
        if ob.type != 'MESH':
            continue
        source = ob.get("animtools_source") or ob.parent.get("animtools_source")
        kind = {heads[0].name: "Convex", heads[1].name: "Box"}.get(source, "Sphere")
        wireframe(ob, material(f"{kind} wire", colours[kind], emission=0.5))
    label("hull, box, sphere, B.2.10", (0.0, -4.6, 0.0), group)


def showcase_kinematics(scene):
    """B.4 + B.1.2: a Puma 560 rigged from its DH table, posed by IK onto a target."""
    group = bpy.data.collections.new("Kinematics")
    scene.collection.children.link(group)
    bpy.ops.animtools.dh_build_armature(source='PUMA560')
    arm = bpy.context.active_object
    for collection in list(arm.users_collection):
        collection.objects.unlink(arm)
    group.objects.link(arm)
    arm.location, arm.scale = (-6.8, 2.8, 0.0), (3.5, 3.5, 3.5)
    target = link(bpy.data.objects.new("IK target", None), group)
    target.location = (-5.8, 1.8, 1.4)
    target.rotation_euler = (math.radians(180), 0.0, 0.0)
    bpy.context.view_layer.update()
    bpy.context.view_layer.objects.active = arm
    bpy.ops.animtools.dh_solve_ik(target=target.name)
    bpy.context.view_layer.update()
    steel = material("Robot", (0.9, 0.55, 0.1))
    for bone in arm.pose.bones:
        start, end = arm.matrix_world @ bone.head, arm.matrix_world @ bone.tail
        link_rod = rod(f"Link {bone.name}", start, end, 0.12, steel, group)
        link_rod.parent, link_rod.parent_type, link_rod.parent_bone = arm, 'BONE', bone.name
        link_rod.matrix_world = link_rod.matrix_world.copy()
    goal = add_primitive(bpy.ops.mesh.primitive_uv_sphere_add, group, material("IK goal", (0.9, 0.1, 0.1), 0.6),
                         radius=0.12, location=target.location)
    goal.name = "IK goal marker"
    label("DH Puma 560 + IK, B.4", (-6.6, 0.4, 0.0), group)


def showcase_noise(scene, cache_folder):
    """B.6: a sphere displaced by looping fractal noise, baked to a PC2 point cache."""
    group = bpy.data.collections.new("Noise")
    scene.collection.children.link(group)
    blob = add_primitive(bpy.ops.mesh.primitive_ico_sphere_add, group, material("Noise blob", (0.3, 0.6, 0.9)),
                         subdivisions=5, radius=1.1, location=(8.0, 2.5, 1.3))
    blob.name = "Noise blob"
    bpy.ops.object.shade_smooth()
    cache = cache_folder / "noise_blob.pc2"
    bpy.ops.animtools.bake_noise_displacement(objects=blob.name, filepath=str(cache), amplitude=0.9, frequency=1.2,
                                              octaves=5, mode='FRACTAL', seed=1986, speed=0.04, loop_period=48,
                                              frame_start=1, frame_end=48)
    label("noise bake, B.6", (8.0, 0.6, 0.0), group)


def showcase_dynamics(scene):
    """B.7 + B.8.3: a ball thrown onto the floor, bouncing under leapfrog integration."""
    group = bpy.data.collections.new("Dynamics")
    scene.collection.children.link(group)
    ball = add_primitive(bpy.ops.mesh.primitive_uv_sphere_add, group, material("Ball", (0.95, 0.8, 0.1)),
                         radius=0.2, location=(-1.2, 10.0, 2.4))
    ball.name = "Bouncing ball"
    bpy.ops.animtools.bake_dynamics(objects=ball.name, use_scene_range=False, frame_start=1, frame_end=60,
                                    method='leapfrog', substeps=20, velocity=(2.2, 0.0, 0.0), restitution=0.7,
                                    friction=0.2, ground_height=0.2)
    trail("Ball at", ball, range(1, 61, 2), 0.06, material("Ball trail", (0.95, 0.8, 0.1), 0.3), group)
    label("leapfrog bounce, B.8.3", (1.0, 9.0, 0.0), group)


def configure_render(scene, samples, resolution):
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'


def main():
    parser = argparse.ArgumentParser(description="Build and render the AnimTools showcase scene.")
    parser.add_argument("--samples", type=int, default=32)
    parser.add_argument("--resolution", type=int, nargs=2, default=(640, 360), metavar=("W", "H"))
    parser.add_argument("--output-dir", type=Path, default=blender_session.CHECKOUT / "demo")
    parser.add_argument("--no-render", action="store_true", help="save the .blend only")
    options = parser.parse_args(blender_session.script_arguments())

    blender_session.enable_extension(prefer_checkout=True)
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    scene = bpy.context.scene
    build_stage(scene)
    showcase_closest_points(scene)
    showcase_slerp(scene)
    showcase_tcb(scene)
    showcase_spline_path(scene)
    showcase_bounds(scene)
    showcase_kinematics(scene)
    showcase_dynamics(scene)
    options.output_dir.mkdir(parents=True, exist_ok=True)
    showcase_noise(scene, options.output_dir)
    scene.frame_set(12)
    configure_render(scene, options.samples, options.resolution)

    options.output_dir.mkdir(parents=True, exist_ok=True)
    blend = options.output_dir / "animtools_demo.blend"
    bpy.context.preferences.filepaths.save_version = 0  # no .blend1 backups beside the output
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    print(f"wrote {blend}")
    if not options.no_render:
        picture = options.output_dir / "animtools_demo.png"
        scene.render.filepath = str(picture)
        bpy.ops.render.render(write_still=True)
        print(f"wrote {picture}")


if __name__ == "__main__":
    main()
