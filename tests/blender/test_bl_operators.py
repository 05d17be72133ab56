"""Operators run from scripts with only their properties; failures change nothing."""

import importlib
import math

import bpy
import mathutils
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st


def scene_state():
    """Everything an operator could add or change, to compare before and after."""
    return (
        sorted(bpy.data.objects.keys()), sorted(bpy.data.meshes.keys()), sorted(bpy.data.actions.keys()),
        sorted(bpy.data.collections.keys()),
        [(ob.name, tuple(map(tuple, ob.matrix_world)), ob.rotation_mode) for ob in bpy.data.objects],
    )


class TestClosestPoints:
    def test_segment_joins_the_closest_points_of_skew_axes(self, make_empty):
        # A's Z axis is the world Z axis; B's, turned a quarter about X, runs
        # along Y through (3, 0, 2): closest points (0, 0, 2) and (3, 0, 2).
        make_empty("A")
        make_empty("B", location=(3.0, 1.0, 2.0), rotation=(math.pi / 2, 0.0, 0.0))
        bpy.context.view_layer.update()
        before = [tuple(map(tuple, bpy.data.objects[n].matrix_world)) for n in ("A", "B")]
        assert bpy.ops.animtools.closest_points(object="A", target="B") == {'FINISHED'}
        segment = bpy.data.objects["Closest A B"]
        assert segment["animtools_distance"] == pytest.approx(3.0)
        assert not segment["animtools_parallel"]
        points = [tuple(v.co) for v in segment.data.vertices]
        np.testing.assert_allclose(points, [(0, 0, 2), (3, 0, 2)], atol=1e-6)
        assert segment.users_collection[0].name == "AnimTools"
        assert [tuple(map(tuple, bpy.data.objects[n].matrix_world)) for n in ("A", "B")] == before

    def test_uses_the_selection_when_no_names_are_given(self, make_empty):
        a = make_empty("A")
        make_empty("B", location=(0.0, 4.0, 0.0))
        bpy.context.view_layer.objects.active = a
        assert bpy.ops.animtools.closest_points(axis='X') == {'FINISHED'}
        assert bpy.data.objects["Closest A B"]["animtools_distance"] == pytest.approx(4.0)
        assert bpy.data.objects["Closest A B"]["animtools_parallel"]

    @pytest.mark.parametrize("names, message", [
        (("A", ""), "exactly 2 objects"),
        (("A", "Missing"), "No object named 'Missing'"),
        (("A", "A"), "2 different objects"),
    ])
    def test_bad_input_reports_and_changes_nothing(self, make_empty, names, message):
        make_empty("A")
        bpy.context.view_layer.objects.active = None
        for ob in bpy.data.objects:
            ob.select_set(False)
        before = scene_state()
        with pytest.raises(RuntimeError, match=message):
            bpy.ops.animtools.closest_points(object=names[0], target=names[1])
        assert scene_state() == before


class TestBakeSlerp:
    def world_quaternion(self, name):
        return bpy.data.objects[name].matrix_world.to_quaternion()

    @pytest.mark.parametrize("parented", [False, True])
    def test_keys_follow_mathutils_slerp_and_reach_the_target(self, make_empty, parented):
        source = make_empty("Source", rotation=(0.3, -0.2, 0.1))
        make_empty("Target", location=(2.0, 0.0, 0.0), rotation=(1.1, 0.4, -2.0))
        if parented:
            parent = make_empty("Parent", rotation=(0.0, 0.7, 0.2))
            source.parent = parent
        bpy.context.view_layer.update()
        start = source.matrix_basis.to_quaternion()
        end_world = self.world_quaternion("Target")
        assert bpy.ops.animtools.bake_slerp(object="Source", target="Target",
                                            frame_start=5, frame_end=25) == {'FINISHED'}
        assert source.rotation_mode == 'QUATERNION'
        bpy.context.scene.frame_set(25)
        assert self.world_quaternion("Source").rotation_difference(end_world).angle == pytest.approx(0.0, abs=1e-5)
        end_local = source.matrix_basis.to_quaternion()
        for frame in (5, 9, 15, 24):
            bpy.context.scene.frame_set(frame)
            expected = start.slerp(end_local, (frame - 5) / 20)
            assert source.rotation_quaternion.rotation_difference(expected).angle == pytest.approx(0.0, abs=1e-5)

    def test_long_way_round_turns_more_than_half_a_turn(self, make_empty):
        make_empty("Source")
        make_empty("Target", rotation=(0.0, 0.0, math.radians(60)))
        bpy.ops.animtools.bake_slerp(object="Source", target="Target", frame_start=1, frame_end=3,
                                     shortest_path=False)
        bpy.context.scene.frame_set(2)
        halfway = bpy.data.objects["Source"].rotation_quaternion
        # The short way is 60 degrees about +Z; the long way is 300 about -Z.
        assert halfway.angle == pytest.approx(math.radians(150), abs=1e-5)
        assert halfway.axis.z == pytest.approx(-1.0, abs=1e-5)

    @pytest.mark.parametrize("frames, message", [((10, 10), "must come after"), ((10, 3), "must come after")])
    def test_bad_frame_range_reports_and_changes_nothing(self, make_empty, frames, message):
        make_empty("Source")
        make_empty("Target")
        before = scene_state()
        with pytest.raises(RuntimeError, match=message):
            bpy.ops.animtools.bake_slerp(object="Source", target="Target",
                                         frame_start=frames[0], frame_end=frames[1])
        assert scene_state() == before
        assert bpy.data.objects["Source"].animation_data is None


@pytest.mark.parametrize("operator", ["closest_points", "bake_slerp"])
def test_operators_refuse_to_run_outside_object_mode(operator):
    mesh = bpy.data.objects.new("Mesh", bpy.data.meshes.new("Mesh"))
    bpy.context.scene.collection.objects.link(mesh)
    bpy.context.view_layer.objects.active = mesh
    assert getattr(bpy.ops.animtools, operator).poll()
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        assert not getattr(bpy.ops.animtools, operator).poll()
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')


def test_spline_path_runs_in_mesh_edit_mode_only_for_vertices(make_empty):
    for index, point in enumerate([(0, 0, 0), (1, 0, 0), (2, 1, 0)]):
        make_empty(f"P{index}", location=point)
    mesh = bpy.data.objects.new("Mesh", bpy.data.meshes.new("Mesh"))
    bpy.context.scene.collection.objects.link(mesh)
    bpy.context.view_layer.objects.active = mesh
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        assert bpy.ops.animtools.spline_path.poll()
        before = scene_state()
        with pytest.raises(RuntimeError, match="only the mesh-vertex source"):
            bpy.ops.animtools.spline_path(source='OBJECTS', objects="P0,P1,P2")
        assert scene_state() == before and bpy.context.mode == 'EDIT_MESH'
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')
    curve = bpy.data.objects.new("Curve", bpy.data.curves.new("Curve", 'CURVE'))
    bpy.context.scene.collection.objects.link(curve)
    bpy.context.view_layer.objects.active = curve
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        assert bpy.context.mode == 'EDIT_CURVE' and not bpy.ops.animtools.spline_path.poll()
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')


class TestObjectNames:
    """``objects`` lists: plain comma-separated names, and quoted names for anything else."""

    @pytest.fixture
    def common(self, addon_package):
        return importlib.import_module(f"{addon_package}.operators._common")

    @pytest.mark.parametrize("text, names", [
        ("A,B,C", ["A", "B", "C"]),
        ("A, B, C", ["A", "B", "C"]),
        ("  A ,, B , ", ["A", "B"]),
        ("", []),
        ('"Rock, big", Tree', ["Rock, big", "Tree"]),
        ('" Tree", "Bush "', [" Tree", "Bush "]),
        ('"say ""hi""", x', ['say "hi"', "x"]),
        ('it"s, "a"', ['it"s', "a"]),
        ('""', [""]),
    ])
    def test_parse(self, common, text, names):
        assert common.parse_names(text) == names

    @pytest.mark.parametrize("text, message", [
        ('"Rock, big', "Unterminated quote"),
        ('"Rock" big, Tree', "Unexpected 'big' after the quoted name 'Rock'"),
    ])
    def test_malformed_lists_are_refused(self, common, text, message):
        with pytest.raises(common.OperatorInputError, match=message):
            common.parse_names(text)

    # The functions are pure: the per-test empty scene does not matter to them.
    @settings(max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(st.lists(st.text(st.sampled_from(' ,"\tAb') | st.characters(), max_size=10), max_size=6))
    def test_format_then_parse_gives_the_names_back(self, common, names):
        assert common.parse_names(common.format_names(names)) == names

    def test_plain_names_are_written_plainly(self, common):
        assert common.format_names(["A", "B.001", "C d"]) == "A, B.001, C d"
        assert common.format_names(["Rock, big", " Tree", '"Q"']) == '"Rock, big", " Tree", """Q"""'

    def test_any_name_reaches_the_operator(self, common, make_empty):
        names = ["Rock, big", " Tree", 'say "hi"', "Plain"]
        for index, name in enumerate(names):
            make_empty(name, location=(index, index * index, 0.0))
        assert [ob.name for ob in bpy.data.objects] == sorted(names)  # Blender kept every name as given
        assert bpy.ops.animtools.spline_path(objects=common.format_names(names)) == {'FINISHED'}
        path = next(ob for ob in bpy.data.objects if ob.name.startswith("Path"))
        co = [tuple(p.co) for p in path.data.splines[0].bezier_points]
        np.testing.assert_allclose(co, [(i, i * i, 0.0) for i in range(4)], atol=1e-6)

    def test_an_exact_name_is_found_when_the_list_reading_is_not(self, common, make_empty):
        rock = make_empty("Rock, big")
        quote = make_empty('"Quote')
        assert common.objects_named("Rock, big") == [rock]
        assert common.objects_named('"Quote') == [quote]
        rock_alone, big = make_empty("Rock"), make_empty("big")
        assert common.objects_named("Rock, big") == [rock_alone, big]
        with pytest.raises(common.OperatorInputError, match="No object named 'Nope'"):
            common.objects_named("Rock, Nope")
