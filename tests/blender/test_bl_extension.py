"""The extension as a user gets it: registration, UI, preferences, the built zip."""

import os
import subprocess
import textwrap
from pathlib import Path

import addon_utils
import bpy
import pytest

import blender_session

CHECKOUT = Path(__file__).resolve().parents[2]
OPERATORS = ("closest_points", "bake_slerp", "tcb_interpolate", "tcb_refresh", "spline_path", "convex_hull",
             "bounding_sphere", "bounding_box", "bounding_slabs", "dh_joint_add", "dh_joint_remove", "dh_joint_move",
             "dh_load_preset", "dh_build_armature", "dh_import", "dh_export", "dh_set_joints", "dh_solve_ik",
             "video_preset", "mass_properties", "calibrate_camera", "calibration_point_add",
             "calibration_point_remove", "bake_dynamics", "dh_from_axes", "bake_noise_displacement",
             "bake_noise_transform", "noise_preview")


def test_operators_are_registered_under_animtools():
    for name in OPERATORS:
        assert hasattr(bpy.types, f"ANIMTOOLS_OT_{name}")
        assert getattr(bpy.ops.animtools, name).idname() == f"ANIMTOOLS_OT_{name}"


@pytest.mark.parametrize("panel, space", [
    ("ANIMTOOLS_PT_view3d", "VIEW_3D"),
    ("ANIMTOOLS_PT_view3d_transforms", "VIEW_3D"),
    ("ANIMTOOLS_PT_view3d_curves", "VIEW_3D"),
    ("ANIMTOOLS_PT_view3d_bounds", "VIEW_3D"),
    ("ANIMTOOLS_PT_view3d_kinematics", "VIEW_3D"),
    ("ANIMTOOLS_PT_graph_editor_tcb", "GRAPH_EDITOR"),
    ("ANIMTOOLS_PT_graph_editor", "GRAPH_EDITOR"),
    ("ANIMTOOLS_PT_view3d_noise", "VIEW_3D"),
    ("ANIMTOOLS_PT_view3d_physics", "VIEW_3D"),
    ("ANIMTOOLS_PT_view3d_camera", "VIEW_3D"),
])
def test_sidebar_tabs_are_called_animtools(panel, space):
    cls = getattr(bpy.types, panel)
    assert (cls.bl_space_type, cls.bl_region_type, cls.bl_category) == (space, 'UI', "AnimTools")


def test_preferences_have_their_defaults(addon_package):
    prefs = bpy.context.preferences.addons[addon_package].preferences
    assert prefs.collection_name == "AnimTools"
    assert prefs.show_equations is True


def _registered(addon_package):
    """Everything the add-on puts into Blender: classes, ID properties, handlers, timers."""
    import inspect
    import sys

    classes = {name for name in dir(bpy.types) if name.startswith("ANIMTOOLS_")}
    id_types = [getattr(bpy.types, name) for name in dir(bpy.types)
                if isinstance(getattr(bpy.types, name), type) and issubclass(getattr(bpy.types, name), bpy.types.ID)]
    properties = {f"{t.__name__}.{p.identifier}" for t in id_types + [bpy.types.WindowManager]
                  for p in t.bl_rna.properties if p.identifier.startswith("animtools")}
    handlers = {f"{name}: {f.__module__}.{f.__name__}" for name in dir(bpy.app.handlers)
                if isinstance(getattr(bpy.app.handlers, name), list)
                for f in getattr(bpy.app.handlers, name) if getattr(f, "__module__", "").startswith(addon_package)}
    functions = [f for name, module in list(sys.modules.items()) if name.startswith(addon_package) and module
                 for f in vars(module).values() if inspect.isfunction(f)]
    timers = {f"{f.__module__}.{f.__name__}" for f in functions if bpy.app.timers.is_registered(f)}
    return classes, properties, handlers, timers


def test_disable_leaves_no_class_property_handler_timer_or_thread_and_enable_restores_them(addon_package, core):
    import threading

    import numpy as np

    # Enough points for the add-on's noise kernel to start its worker threads.
    # (The core tests' own import of the core may have threads of its own.)
    core.noise.release()  # workers from earlier tests: this evaluation starts new ones
    before = set(threading.enumerate())
    core.noise.NoiseField(0).turbulence(np.random.default_rng(0).uniform(-4, 4, (40_000, 3)), 2)
    workers = [t for t in set(threading.enumerate()) - before if t.name.startswith("animtools")]
    assert workers, "the evaluation should have started worker threads"
    classes, properties, handlers, timers = _registered(addon_package)
    assert {"ANIMTOOLS_OT_closest_points", "ANIMTOOLS_PT_view3d", "ANIMTOOLS_UL_dh_joints"} <= classes
    assert {"Object.animtools_dh", "Scene.animtools_noise", "Action.animtools_tcb"} <= properties
    assert handlers, "the TCB and noise-preview handlers should be installed"
    addon_utils.disable(addon_package, default_set=True)
    try:
        assert _registered(addon_package) == (set(), set(), set(), set())
        assert not [t.name for t in workers if t.is_alive()]
        assert not [t.name for t in threading.enumerate() if t.name.startswith("animtools")]
    finally:
        addon_utils.enable(addon_package, default_set=True, persistent=True)
    assert _registered(addon_package) == (classes, properties, handlers, timers)


# The script runs in the fresh Blender.  Its user folder comes from
# BLENDER_USER_RESOURCES, which a Blender executable reads once at start-up:
# setting it from inside the script would be too late there.
INSTALL_SCRIPT = textwrap.dedent("""
    import os, sys
    import bpy
    zip_path = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else sys.argv[1]
    user = os.path.realpath(bpy.utils.resource_path('USER'))
    assert user.startswith(os.path.realpath(os.environ["BLENDER_USER_RESOURCES"])), user
    result = bpy.ops.extensions.package_install_files(
        filepath=zip_path, repo="user_default", enable_on_install=True)
    assert result == {'FINISHED'}, result
    assert "bl_ext.user_default.animtools" in bpy.context.preferences.addons
    a = bpy.data.objects.new("A", None)
    b = bpy.data.objects.new("B", None)
    b.location = (2.0, 0.0, 5.0)
    b.rotation_euler = (1.5707963267948966, 0.0, 0.0)
    for ob in (a, b):
        bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.update()
    assert bpy.ops.animtools.closest_points(object="A", target="B") == {'FINISHED'}
    print("installed-and-ran", bpy.data.objects["Closest A B"]["animtools_distance"])
""")


def test_built_zip_installs_and_enables_in_a_fresh_blender(tmp_path):
    build = subprocess.run(
        blender_session.blender_command(CHECKOUT / "scripts" / "build.py", "--output-dir", str(tmp_path)),
        capture_output=True, text=True)
    assert build.returncode == 0, build.stdout + build.stderr
    (zip_path,) = tmp_path.glob("animtools-*.zip")
    script = tmp_path / "install.py"
    script.write_text(INSTALL_SCRIPT)
    user_resources = tmp_path / "user"
    user_resources.mkdir()
    run = subprocess.run(blender_session.blender_command(script, str(zip_path)), capture_output=True, text=True,
                         env={**os.environ, "BLENDER_USER_RESOURCES": str(user_resources)})
    assert run.returncode == 0, run.stdout + run.stderr
    # The extension landed in this fresh user folder, not in the test session's.
    assert list(user_resources.rglob("animtools/blender_manifest.toml")), run.stdout + run.stderr
    # A's Z axis is the world Z axis; B's, turned a quarter about X, runs
    # parallel to Y through x = 2: the two lines are 2 apart.
    line = next(line for line in run.stdout.splitlines() if line.startswith("installed-and-ran"))
    assert float(line.split()[1]) == pytest.approx(2.0, abs=1e-6)
