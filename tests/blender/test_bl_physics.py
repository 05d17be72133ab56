"""Mass properties of meshes and point-mass dynamics baked to location keys."""

import importlib
import math

import bmesh
import bpy
import numpy as np
import pytest

G = 9.80665
KEYS = ("animtools_volume", "animtools_mass", "animtools_center_of_mass", "animtools_inertia")


@pytest.fixture
def addon(addon_package):
    def module(name):
        return importlib.import_module(f"{addon_package}.operators.{name}")
    return module


def cube(name, size=2.0, location=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0)):
    shape = bmesh.new()
    bmesh.ops.create_cube(shape, size=size)
    mesh = bpy.data.meshes.new(name)
    shape.to_mesh(mesh)
    shape.free()
    ob = bpy.data.objects.new(name, mesh)
    ob.location, ob.rotation_euler, ob.scale = location, rotation, scale
    bpy.context.scene.collection.objects.link(ob)
    ob.select_set(True)
    bpy.context.view_layer.update()
    return ob


# ----------------------------------------------------------------------------
# Mass properties


def test_cube_mass_and_inertia_are_the_closed_forms():
    rho = 500.0
    ob = cube("Cube", location=(1.0, -2.0, 3.0), rotation=(0.3, 0.2, 0.1))
    assert bpy.ops.animtools.mass_properties(objects="Cube", density=rho) == {'FINISHED'}
    mass = 8.0 * rho
    assert ob["animtools_volume"] == pytest.approx(8.0, rel=1e-6)
    assert ob["animtools_mass"] == pytest.approx(mass, rel=1e-6)
    np.testing.assert_allclose(ob["animtools_center_of_mass"], (1.0, -2.0, 3.0), atol=1e-6)
    # A cube's inertia is isotropic, so the rotation leaves it m (2^2 + 2^2) / 12 E.
    np.testing.assert_allclose(np.reshape(ob["animtools_inertia"], (3, 3)),
                               mass * (4.0 + 4.0) / 12.0 * np.eye(3), rtol=1e-5, atol=1e-6 * mass)


def test_scale_and_rotation_are_applied_in_world_axes():
    rho = 1000.0
    # Local box 2 x 4 x 6, turned a quarter about z: world extents 4 x 2 x 6.
    ob = cube("Box", location=(0.0, 5.0, 0.0), rotation=(0.0, 0.0, math.pi / 2), scale=(1.0, 2.0, 3.0))
    bpy.ops.animtools.mass_properties(objects="Box", density=rho)
    mass = 48.0 * rho
    assert ob["animtools_volume"] == pytest.approx(48.0, rel=1e-6)
    assert ob["animtools_mass"] == pytest.approx(mass, rel=1e-6)
    np.testing.assert_allclose(ob["animtools_center_of_mass"], (0.0, 5.0, 0.0), atol=1e-5)
    expected = mass / 12.0 * np.diag([2.0 ** 2 + 6.0 ** 2, 4.0 ** 2 + 6.0 ** 2, 4.0 ** 2 + 2.0 ** 2])
    np.testing.assert_allclose(np.reshape(ob["animtools_inertia"], (3, 3)), expected, rtol=1e-5,
                               atol=1e-6 * expected.max())  # float32 angles: off-diagonals of 1e-8 m


def test_a_mirrored_object_still_has_positive_volume():
    ob = cube("Mirrored", scale=(-1.0, 1.0, 1.0))
    bpy.ops.animtools.mass_properties(objects="Mirrored", density=1.0)
    assert ob["animtools_volume"] == pytest.approx(8.0, rel=1e-6)


def test_matches_the_core_on_a_sphere_and_reads_the_selection(core, addon):
    shape = bmesh.new()
    bmesh.ops.create_uvsphere(shape, u_segments=24, v_segments=12, radius=1.5)
    mesh = bpy.data.meshes.new("Ball")
    shape.to_mesh(mesh)
    shape.free()
    ball = bpy.data.objects.new("Ball", mesh)
    ball.location = (0.5, 0.0, 2.0)
    bpy.context.scene.collection.objects.link(ball)
    ball.select_set(True)
    box = cube("Box")
    bpy.context.view_layer.update()
    bpy.ops.animtools.mass_properties(density=7.0)
    vertices, triangles = addon("_mesh").world_triangles(bpy.context, ball, True)
    assert len(triangles) == 24 * 10 * 2 + 2 * 24
    expected = core.dynamics.mesh_mass_properties(vertices, triangles, 7.0)
    assert ball["animtools_mass"] == pytest.approx(expected.mass, rel=1e-12)
    np.testing.assert_allclose(ball["animtools_inertia"], expected.inertia.reshape(-1), rtol=1e-12)
    # A 24 x 12 UV sphere is a little smaller than the sphere it approximates.
    assert 0.95 * 4 / 3 * math.pi * 1.5 ** 3 < ball["animtools_volume"] < 4 / 3 * math.pi * 1.5 ** 3
    assert box["animtools_mass"] == pytest.approx(56.0, rel=1e-6)


def test_modifiers_are_measured_when_asked():
    ob = cube("Arrayed")
    modifier = ob.modifiers.new("Array", 'ARRAY')
    modifier.count = 3
    bpy.ops.animtools.mass_properties(objects="Arrayed", use_modifiers=True)
    assert ob["animtools_volume"] == pytest.approx(24.0, rel=1e-6)
    np.testing.assert_allclose(ob["animtools_center_of_mass"], (2.0, 0.0, 0.0), atol=1e-5)
    bpy.ops.animtools.mass_properties(objects="Arrayed", use_modifiers=False)
    assert ob["animtools_volume"] == pytest.approx(8.0, rel=1e-6)


def test_open_and_flat_meshes_are_refused_and_nothing_is_written():
    good = cube("Good")
    opened = cube("Open")
    shape = bmesh.new()
    shape.from_mesh(opened.data)
    shape.faces.ensure_lookup_table()
    bmesh.ops.delete(shape, geom=[shape.faces[0]], context='FACES_ONLY')
    shape.to_mesh(opened.data)
    shape.free()
    with pytest.raises(RuntimeError, match="'Open': the mesh is not closed"):
        bpy.ops.animtools.mass_properties(objects="Good,Open")
    cube("Flat", scale=(1.0, 1.0, 0.0))
    with pytest.raises(RuntimeError, match="'Flat': the mesh encloses no volume"):
        bpy.ops.animtools.mass_properties(objects="Good,Flat")
    empty = bpy.data.objects.new("Empty", None)
    bpy.context.scene.collection.objects.link(empty)
    with pytest.raises(RuntimeError, match="at least one mesh"):
        bpy.ops.animtools.mass_properties(objects="Empty")
    for ob in bpy.data.objects:
        assert not any(key in ob for key in KEYS), ob.name
    assert good.name == "Good"


# ----------------------------------------------------------------------------
# Dynamics


def empty(name, location):
    ob = bpy.data.objects.new(name, None)
    ob.location = location
    bpy.context.scene.collection.objects.link(ob)
    ob.select_set(True)
    return ob


def location_keys(addon, ob):
    compat, keyframes = addon("compat"), addon("_keyframes")
    frames = None
    values = []
    for index in range(3):
        fcurve = compat.find_fcurve(ob, "location", index)
        assert fcurve is not None, f"{ob.name} has no location[{index}] curve"
        frames, value = keyframes.read_keys(fcurve)
        values.append(value)
    return frames, np.stack(values, axis=1)


def scene_state():
    scene = bpy.context.scene
    return ({ob.name: (tuple(ob.location), ob.animation_data is not None) for ob in bpy.data.objects},
            len(bpy.data.actions), "animtools_energy_drift" in scene)


@pytest.mark.parametrize("method", ["rk4", "verlet", "leapfrog"])
def test_free_fall_is_the_closed_form_at_every_keyed_frame(addon, method):
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 49
    ball = empty("Ball", (1.0, 2.0, 50.0))
    assert bpy.ops.animtools.bake_dynamics(method=method.upper(), substeps=4, use_ground=False) == {'FINISHED'}
    frames, values = location_keys(addon, ball)
    np.testing.assert_array_equal(frames, np.arange(1, 50))
    t = (frames - 1) / 24.0
    np.testing.assert_allclose(values[:, 2], 50.0 - G * t ** 2 / 2, atol=2e-5)
    np.testing.assert_allclose(values[:, :2], np.broadcast_to([1.0, 2.0], (49, 2)), atol=0)
    # Gravity alone conserves energy; these methods are exact for it.
    assert abs(scene["animtools_energy_drift"]) < 1e-9


@pytest.mark.parametrize("method", ["euler", "midpoint", "heun", "implicit_euler", "semi_implicit_euler_general",
                                    "semi_implicit_euler"])
def test_every_integrator_keys_the_cores_run(core, addon, method):
    scene = bpy.context.scene
    a = empty("A", (0.0, 0.0, 3.0))
    b = empty("B", (1.0, 0.0, 5.0))
    b["animtools_mass"] = 3.0
    bpy.ops.animtools.bake_dynamics(method=method.upper(), use_scene_range=False, frame_start=5, frame_end=60,
                                    step_mode='STEP', step=0.01, mass=2.0, velocity=(1.0, 0.0, 2.0),
                                    stiffness=4.0, damping=0.3, drag=0.2, use_ground=True, ground_height=0.5,
                                    friction=0.4, restitution=0.6)
    expected = core.dynamics.simulate_point_masses(
        [(0.0, 0.0, 3.0), (1.0, 0.0, 5.0)], [(1.0, 0.0, 2.0)] * 2, [2.0, 3.0], frame_count=56, fps=24.0, step=0.01,
        method=method, stiffness=4.0, damping=0.3, drag=0.2, ground_height=0.5, friction=0.4, restitution=0.6)
    for index, ob in enumerate((a, b)):
        frames, values = location_keys(addon, ob)
        np.testing.assert_array_equal(frames, np.arange(5, 61))
        np.testing.assert_allclose(values, expected.positions[:, index], atol=1e-5)
        assert np.all(values[:, 2] >= 0.5 - 1e-6)
    # The operator's properties are float32 (0.3 is 0.30000001...).
    assert scene["animtools_energy_drift"] == pytest.approx(expected.relative_energy_drift, rel=1e-6)
    assert scene["animtools_dynamics_step"] == pytest.approx(expected.step)
    # Damping, drag, friction and e < 1 only take energy out.
    assert scene["animtools_energy_drift"] < 0


def test_mass_property_and_drag_give_stokes_fall(core, addon):
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = 1, 48
    heavy = empty("Heavy", (0.0, 0.0, 100.0))
    heavy["animtools_mass"] = 4.0
    light = empty("Light", (2.0, 0.0, 100.0))
    bpy.ops.animtools.bake_dynamics(method='RK4', substeps=10, mass=0.5, drag=1.5, use_ground=False)
    for ob, mass in ((heavy, 4.0), (light, 0.5)):
        frames, values = location_keys(addon, ob)
        t = (frames - 1) / 24.0
        position, _ = core.dynamics.stokes_fall(t, mass, 1.5, position0=(0.0, 0.0, 100.0))
        np.testing.assert_allclose(values[:, 2], position[:, 2], atol=3e-5)
    # Terminal speeds m g / K n differ eightfold: the masses were read.
    assert location_keys(addon, heavy)[1][-1, 2] < location_keys(addon, light)[1][-1, 2] - 5.0


def test_damped_spring_is_the_closed_form(core, addon):
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = 1, 72
    ob = empty("Bob", (0.0, 0.0, 0.0))
    bpy.ops.animtools.bake_dynamics(method='RK4', substeps=8, mass=2.0, velocity=(3.0, 0.0, 0.0),
                                    gravity=(0.0, 0.0, 0.0), stiffness=50.0, damping=1.0, use_ground=False)
    frames, values = location_keys(addon, ob)
    x, _ = core.dynamics.damped_oscillator((frames - 1) / 24.0, 0.0, 3.0, 50.0, 1.0, 2.0)
    np.testing.assert_allclose(values[:, 0], x, atol=1e-5)


def test_parented_objects_fall_in_world_space(addon):
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = 1, 25
    parent = bpy.data.objects.new("Parent", None)
    parent.location, parent.rotation_euler, parent.scale = (5.0, 0.0, 10.0), (0.4, 0.0, 1.0), (2.0, 2.0, 2.0)
    bpy.context.scene.collection.objects.link(parent)
    child = empty("Child", (1.0, 1.0, 1.0))
    child.parent = parent
    bpy.context.view_layer.update()
    start = np.array(child.matrix_world.translation)
    bpy.ops.animtools.bake_dynamics(objects="Child", method='VERLET', use_ground=False)
    for frame in (1, 13, 25):
        bpy.context.scene.frame_set(frame)
        t = (frame - 1) / 24.0
        np.testing.assert_allclose(np.array(child.matrix_world.translation), start - [0, 0, G * t * t / 2],
                                   atol=1e-4)
    assert parent.animation_data is None


def test_unstable_steps_and_bad_masses_leave_the_scene_unchanged():
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = 1, 100
    a = empty("A", (0.0, 0.0, 1.0))
    empty("B", (0.0, 1.0, 1.0))
    before = scene_state()
    with pytest.raises(RuntimeError, match="unstable"):
        bpy.ops.animtools.bake_dynamics(method='EULER', substeps=1, stiffness=1.0e5, use_ground=False)
    assert scene_state() == before
    a["animtools_mass"] = 0.0
    with pytest.raises(RuntimeError, match="'A' has mass 0 from its animtools_mass property"):
        bpy.ops.animtools.bake_dynamics()
    del a["animtools_mass"]
    with pytest.raises(RuntimeError, match="'A' has mass -1 from the default mass"):
        bpy.ops.animtools.bake_dynamics(mass=-1.0)
    a["animtools_mass"] = "heavy"
    with pytest.raises(RuntimeError, match="must be a number"):
        bpy.ops.animtools.bake_dynamics()
    del a["animtools_mass"]
    with pytest.raises(RuntimeError, match="must come after"):
        bpy.ops.animtools.bake_dynamics(use_scene_range=False, frame_start=10, frame_end=10)
    with pytest.raises(RuntimeError, match="No object named 'Ghost'"):
        bpy.ops.animtools.bake_dynamics(objects="Ghost")
    # 99 frames x 100,000 substeps would run for minutes: refused before the first step.
    with pytest.raises(RuntimeError, match="more than the limit of 1,000,000"):
        bpy.ops.animtools.bake_dynamics(substeps=100_000)
    assert scene_state() == before


@pytest.mark.parametrize("settings, message", [
    (dict(velocity=(0.0, -math.inf, 0.0)), "velocities contains NaN or infinite values"),
    (dict(gravity=(0.0, 3.0e38, 0.0), use_ground=False), "key values are NaN, infinite or beyond single precision"),
    (dict(restitution=1.5), "restitution must be at least 0 and at most 1"),
    (dict(friction=-0.5), "friction must be at least 0"),
    (dict(drag=-1.0), "must be at least 0"),
    (dict(step_mode='STEP', step=-0.01), "step"),
    (dict(substeps=0), "substeps"),
])
def test_script_values_are_refused_not_clamped_and_nothing_is_keyed(settings, message):
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = 1, 40
    empty("A", (0.0, 0.0, 1.0))
    before = scene_state()
    with pytest.raises(RuntimeError, match=message) as raised:
        bpy.ops.animtools.bake_dynamics(**settings)
    assert "Traceback" not in str(raised.value)
    assert scene_state() == before


def test_mass_properties_refuse_a_non_positive_or_infinite_density():
    ob = cube("Cube")
    for density in (-1.0, 0.0, math.inf):
        with pytest.raises(RuntimeError, match="density"):
            bpy.ops.animtools.mass_properties(objects="Cube", density=density)
    assert not any(key in ob for key in KEYS)
