"""Operators run from scripts with only their properties; failures change nothing."""

import math

import bpy
import mathutils
import numpy as np
import pytest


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
        assert bpy.ops.animtools.closest_points(first="A", second="B") == {'FINISHED'}
        segment = bpy.data.objects["Closest A B"]
        assert segment["distance"] == pytest.approx(3.0)
        assert not segment["parallel"]
        points = [tuple(v.co) for v in segment.data.vertices]
        np.testing.assert_allclose(points, [(0, 0, 2), (3, 0, 2)], atol=1e-6)
        assert segment.users_collection[0].name == "AnimTools"
        assert [tuple(map(tuple, bpy.data.objects[n].matrix_world)) for n in ("A", "B")] == before

    def test_uses_the_selection_when_no_names_are_given(self, make_empty):
        a = make_empty("A")
        make_empty("B", location=(0.0, 4.0, 0.0))
        bpy.context.view_layer.objects.active = a
        assert bpy.ops.animtools.closest_points(axis='X') == {'FINISHED'}
        assert bpy.data.objects["Closest A B"]["distance"] == pytest.approx(4.0)
        assert bpy.data.objects["Closest A B"]["parallel"]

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
            bpy.ops.animtools.closest_points(first=names[0], second=names[1])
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
        assert bpy.ops.animtools.bake_slerp(source="Source", target="Target",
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
        bpy.ops.animtools.bake_slerp(source="Source", target="Target", frame_start=1, frame_end=3,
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
            bpy.ops.animtools.bake_slerp(source="Source", target="Target",
                                         frame_start=frames[0], frame_end=frames[1])
        assert scene_state() == before
        assert bpy.data.objects["Source"].animation_data is None


@pytest.mark.parametrize("operator", ["closest_points", "bake_slerp", "spline_path"])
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
