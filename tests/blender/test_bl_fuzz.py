"""Fuzzing the operators: random properties on a small scene give success or a clear report, and a
report leaves ``bpy.data`` exactly as it was.

An error the operator reports reaches a script as ``RuntimeError("Error: <message>")``;
an exception that escapes ``execute`` reaches it as a RuntimeError too, but
its text is a Python traceback.  The first is fine, the second is a bug.
"""

import atexit
import shutil
import tempfile

import bpy
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from _state import changed_parts, data_state
from _strategies import (calibration_csv_texts, hostile_floats, hostile_ints, name_lists, names, paths,
                         small_frames, vectors)

EXAMPLES = 25
FUZZ = settings(max_examples=EXAMPLES, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
CACHE_FOLDER = tempfile.mkdtemp(prefix="animtools-fuzz-")
atexit.register(shutil.rmtree, CACHE_FOLDER, True)


def build_scene():
    """A fresh small scene: two meshes, empties, a camera, a built Puma 560 (active)."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    scene = bpy.context.scene
    for name, size, location in (("Rock", 1.0, (0.0, 0.0, 0.0)), ("Ball", 0.5, (2.0, 1.0, 0.5))):
        s = size
        mesh = bpy.data.meshes.new(name)
        corners = [(x * s, y * s, z * s) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
        faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        mesh.from_pydata(corners, [], faces)
        ob = bpy.data.objects.new(name, mesh)
        ob.location = location
        scene.collection.objects.link(ob)
        ob.vertex_groups.new(name="Top").add([1, 3, 5, 7], 1.0, 'REPLACE')
    for name, location in (("A", (0, 0, 0)), ("B", (3, 1, 2)), ("C", (1, 4, 0)), ("Goal", (0.4, 0.2, 0.5))):
        ob = bpy.data.objects.new(name, None)
        ob.location = location
        scene.collection.objects.link(ob)
    ob = bpy.data.objects["A"]
    ob.keyframe_insert("location", frame=1)
    ob.location.z = 1.0
    ob.keyframe_insert("location", frame=10)
    camera = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    scene.collection.objects.link(camera)
    assert bpy.ops.animtools.dh_build_armature(source='PUMA560') == {'FINISHED'}
    rig = bpy.context.active_object
    rig.select_set(True)
    bpy.data.objects["Rock"].select_set(True)
    scene.frame_set(1)
    return scene


def run_operator(operator, properties):
    """Run ``bpy.ops.animtools.<operator>(**properties)``: success, or a report that changed nothing."""
    before = data_state()
    try:
        result = getattr(bpy.ops.animtools, operator)(**properties)
    except RuntimeError as error:
        message = str(error)
        assert "Traceback" not in message, f"{operator}({properties}) raised inside the operator:\n{message}"
        assert changed_parts(before, data_state()) == [], f"{operator}({properties}) failed ({message.strip()}) " \
                                                          f"but changed {changed_parts(before, data_state())}"
        return "reported"
    assert result in ({'FINISHED'}, {'CANCELLED'}), result
    if result == {'CANCELLED'}:
        assert changed_parts(before, data_state()) == [], f"{operator}({properties}) cancelled but changed data"
    return "finished"


def _fuzz(operator, strategy):
    @FUZZ
    @given(strategy)
    def check(properties):
        build_scene()
        run_operator(operator, properties)

    check()


def _props(**fields):
    """A dict strategy where each property is present or left at its default."""
    return st.fixed_dictionaries({}, optional=fields)


BOUNDS = dict(objects=name_lists, group=st.sampled_from(['EACH', 'ALL']), use_modifiers=st.booleans(),
              parent=st.booleans(), prefix=st.one_of(st.sampled_from(["", "UCX_", "USP_"]), st.text(max_size=6)))
NOISE = dict(amplitude=hostile_floats, frequency=hostile_floats, octaves=st.integers(1, 24),
             mode=st.sampled_from(['NOISE', 'TURBULENCE', 'FRACTAL']), seed=st.integers(0, 2**31 - 1),
             speed=hostile_floats, loop_period=st.one_of(st.integers(0, 50), st.just(2**31 - 1)),
             frame_start=small_frames, frame_end=small_frames)

STRATEGIES = {
    "bounding_box": _props(kind=st.sampled_from(['AABB', 'OBB']), **BOUNDS),
    "bounding_sphere": _props(method=st.sampled_from(['EXACT', 'RITTER']), add_mesh=st.booleans(), **BOUNDS),
    "bounding_slabs": _props(directions=st.sampled_from(['6', '14', '18', '26']), **BOUNDS),
    "convex_hull": _props(method=st.sampled_from(['FAST', 'GIFT_WRAP']), tolerance=hostile_floats, **BOUNDS),
    "bake_slerp": _props(object=names, target=names, frame_start=hostile_ints, frame_end=small_frames,
                         shortest_path=st.booleans()),
    "spline_path": _props(kind=st.sampled_from(['CATMULL_ROM', 'CENTRIPETAL', 'CHORDAL', 'TCB', 'BISECTOR',
                                                'RELATIVE_LENGTH', 'BLENDED_PARABOLAS', 'B_SPLINE']),
                          source=st.sampled_from(['OBJECTS', 'CURVE', 'VERTICES']), objects=name_lists,
                          closed=st.booleans(), tension=hostile_floats, continuity=hostile_floats,
                          bias=hostile_floats, object=names, frame_start=small_frames, frame_end=small_frames,
                          timing=st.sampled_from(['CONSTANT', 'PARABOLIC', 'SINE']), ease_in=hostile_floats,
                          ease_out=hostile_floats, follow=st.booleans()),
    "tcb_interpolate": _props(tension=hostile_floats, continuity=hostile_floats, bias=hostile_floats,
                              ease_to=hostile_floats, ease_from=hostile_floats,
                              scope=st.sampled_from(['AUTO', 'SELECTED', 'ALL']),
                              rule=st.sampled_from(['TIME_ADJUSTED', 'UNADJUSTED']),
                              end=st.sampled_from(['NATURAL', 'AUTO', 'PARABOLIC']), tolerance=hostile_floats,
                              object=st.one_of(st.just("A"), names)),
    "dh_build_armature": _props(source=st.sampled_from(['ACTIVE', 'PUMA560', 'STANFORD', 'UR5']),
                                armature=names, name=names),
    "dh_set_joints": _props(values=st.one_of(
        st.lists(hostile_floats, min_size=0, max_size=8).map(lambda v: ", ".join(repr(x) for x in v)),
        st.text(max_size=20), st.sampled_from(["[0, 0, 0, 0, 0, 0]", "0 0 0 0 0 0", "(1,2,3,4,5,6)"])),
        keyframe=st.booleans(), armature=names),
    "dh_solve_ik": _props(armature=names, target=names, orientation=st.booleans(), bake=st.booleans(), frame_start=small_frames,
                          frame_end=st.integers(-5, 4), keyframe=st.booleans(), tolerance=hostile_floats,
                          angle_tolerance=hostile_floats, restarts=st.integers(0, 3)),
    "bake_noise_displacement": _props(objects=name_lists, direction=st.sampled_from(['NORMAL', 'X', 'VECTOR']),
                                      space=st.sampled_from(['OBJECT', 'WORLD']),
                                      vertex_group=st.sampled_from(["", "Top", "Nope"]),
                                      output=st.sampled_from(['PC2', 'SHAPE_KEYS']), filepath=paths(CACHE_FOLDER),
                                      **NOISE),
    "bake_noise_transform": _props(objects=name_lists, location=hostile_floats, rotation=hostile_floats,
                                   scale=hostile_floats, **NOISE),
    "noise_preview": st.just({}),
    # Scene range off and steps not below 1e-3 s: a 250-frame bake at 1e-7 s steps would take minutes.
    "bake_dynamics": _props(objects=name_lists, use_scene_range=st.just(False), frame_start=small_frames,
                            frame_end=small_frames, method=st.sampled_from(['EULER', 'RK4', 'SEMI_IMPLICIT_EULER',
                                                                            'VERLET', 'IMPLICIT_EULER']),
                            step_mode=st.sampled_from(['SUBSTEPS', 'STEP']), substeps=st.integers(1, 20),
                            step=st.one_of(st.floats(1e-3, 1.0), st.sampled_from([0.0, -1.0, float("nan"),
                                                                                   float("inf")])), mass=hostile_floats, velocity=vectors(), gravity=vectors(),
                            stiffness=hostile_floats, damping=hostile_floats, drag=hostile_floats,
                            use_ground=st.booleans(), ground_height=hostile_floats, friction=hostile_floats,
                            restitution=hostile_floats),
    "mass_properties": _props(objects=name_lists, density=hostile_floats, use_modifiers=st.booleans()),
    "video_preset": _props(standard=st.sampled_from(['HD_1080P24', 'NTSC', 'PAL', 'HD_720P60', 'HD_1080P2997']),
                           duration=hostile_floats),
    "calibrate_camera": _props(camera=names, sensor_width=hostile_floats, refine=st.booleans(),
                               set_active=st.booleans()),
    "closest_points": _props(object=names, target=names, axis=st.sampled_from(['X', 'Y', 'Z'])),
}


def _enum_items(operator, prop):
    rna = getattr(bpy.ops.animtools, operator).get_rna_type()
    return {item.identifier for item in rna.properties[prop].enum_items}


def test_the_strategies_name_only_real_enum_items():
    # A misspelt enum item would make bpy.ops refuse the call before the operator runs.
    assert {'HD_1080P24', 'NTSC', 'PAL', 'HD_720P60', 'HD_1080P2997'} <= _enum_items("video_preset", "standard")
    assert {'EULER', 'RK4', 'SEMI_IMPLICIT_EULER', 'VERLET', 'IMPLICIT_EULER'} <= _enum_items("bake_dynamics", "method")
    assert {'PUMA560', 'STANFORD', 'UR5'} <= _enum_items("dh_build_armature", "source")


@pytest.mark.parametrize("operator", sorted(STRATEGIES))
def test_operator_succeeds_or_reports_and_changes_nothing(operator):
    _fuzz(operator, STRATEGIES[operator])


def test_noise_preview_with_hostile_panel_settings_reports_and_changes_nothing():
    @FUZZ
    @given(_props(**{k: v for k, v in NOISE.items() if k not in ("frame_start", "frame_end")},
                  direction=st.sampled_from(['NORMAL', 'X', 'VECTOR'])))
    def check(settings_):
        scene = build_scene()
        for key, value in settings_.items():
            setattr(scene.animtools_noise, key, value)
        run_operator("noise_preview", {})

    check()


def test_calibration_csv_files_give_a_camera_or_a_report_that_changes_nothing():
    folder = tempfile.mkdtemp(prefix="animtools-fuzz-csv-")
    atexit.register(shutil.rmtree, folder, True)

    @FUZZ
    @given(calibration_csv_texts(), _props(refine=st.booleans(), camera=st.sampled_from(["", "Cam", "Rock"])))
    def check(data, properties):
        build_scene()
        path = f"{folder}/points.csv"
        with open(path, "wb") as handle:
            handle.write(data)
        run_operator("calibrate_camera", dict(properties, filepath=path))

    check()
