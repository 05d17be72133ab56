"""TCB F-curves in Blender: Blender's own evaluation must be the core's curve."""

import importlib

import bpy
import numpy as np
import pytest

FRAMES = np.array([1.0, 10.0, 14.0, 30.0, 41.0])
VALUES = np.array([[0.0, 3.0, -1.0, 2.0, 0.5], [1.0, 1.5, 4.0, 0.0, -2.0], [5.0, 4.0, 4.5, 6.0, 5.0]])


@pytest.fixture
def modules(addon_package):
    paths = {"compat": "compat", "keyframes": "_keyframes", "tcb_solve": "curves.tcb_solve",
             "tcb_data": "curves.tcb_data", "tcb_update": "curves.tcb_update"}
    return {name: importlib.import_module(f"{addon_package}.operators.{path}") for name, path in paths.items()}


@pytest.fixture
def animated(modules, make_empty):
    """An empty with three location curves keyed at uneven frames."""
    ob = make_empty("Mover")
    bpy.context.view_layer.objects.active = ob
    for index in range(3):
        fcurve = modules["compat"].ensure_fcurve(ob, "location", index)
        modules["keyframes"].write_keys(fcurve, FRAMES, VALUES[index], interpolation='BEZIER')
    return ob


def stored(modules, record, name, position):
    """One stored setting of the record's ``position``-th TCB key."""
    return float(modules["tcb_data"].key_settings(record).values[name][position])


def set_stored(modules, record, position, name, value):
    modules["tcb_data"].set_key_value(record, position, name, value)


def curve(modules, ob, index=0):
    return modules["compat"].find_fcurve(ob, "location", index)


def blender_samples(fcurve, frames):
    return np.array([fcurve.evaluate(frame) for frame in frames])


SAMPLES = np.linspace(FRAMES[0], FRAMES[-1], 801)


def test_blender_plays_the_exact_kochanek_bartels_curve(core, modules, animated):
    result = bpy.ops.animtools.tcb_interpolate(object="Mover", tension=0.3, continuity=-0.2, bias=0.4)
    assert result == {'FINISHED'}
    for index in range(3):
        # End keys take no TCB of their own (one neighbour only).
        parameters = [np.array([0, p, p, p, 0]) for p in (0.3, -0.2, 0.4)]
        expected = core.curves.kochanek_bartels(FRAMES, VALUES[index], *parameters)
        error = np.abs(blender_samples(curve(modules, animated, index), SAMPLES) - expected.evaluate(SAMPLES))
        assert error.max() < 1e-5  # float32 storage of keys and handles
    fcurve = curve(modules, animated)
    assert {key.handle_left_type for key in fcurve.keyframe_points} == {'FREE'}
    assert {key.interpolation for key in fcurve.keyframe_points} == {'BEZIER'}


def test_unselected_keys_keep_their_handles(core, modules, animated):
    fcurve = curve(modules, animated)
    before = modules["tcb_solve"].read_points(fcurve)
    for key, chosen in zip(fcurve.keyframe_points, (False, True, True, False, False)):
        key.select_control_point = chosen
    bpy.ops.animtools.tcb_interpolate(object="Mover", scope='SELECTED', tension=0.5)
    after = modules["tcb_solve"].read_points(fcurve)
    for index in (0, 3, 4):
        np.testing.assert_array_equal(after["handle_left"][index], before["handle_left"][index])
        np.testing.assert_array_equal(after["handle_right"][index], before["handle_right"][index])
        assert after["handle_left_type"][index] == before["handle_left_type"][index]
    record = modules["tcb_solve"].record_for(fcurve)
    assert modules["tcb_data"].key_settings(record).indices.tolist() == [1, 2]
    assert stored(modules, record, "tension", 0) == pytest.approx(0.5)


def test_ease_is_within_its_reported_bound_and_reapplying_does_not_pile_up_keys(core, modules, animated):
    bpy.ops.animtools.tcb_interpolate(object="Mover", ease_to=0.5, ease_from=0.3, tolerance=1e-3)
    fcurve = curve(modules, animated)
    record = modules["tcb_solve"].record_for(fcurve)
    count = len(fcurve.keyframe_points)
    assert count > len(FRAMES) and len(modules["tcb_data"].inserted_frames(record)) == count - len(FRAMES)
    assert {key.type for key in fcurve.keyframe_points if key.co[0] not in FRAMES} == {'GENERATED'}
    eased = core.curves.eased_kochanek_bartels(FRAMES, VALUES[0], ease_to=[0, .5, .5, .5, .5],
                                            ease_from=[.3, .3, .3, .3, 0])
    error = np.abs(blender_samples(fcurve, SAMPLES) - eased.evaluate(SAMPLES)).max()
    assert record.max_error <= 1e-3
    assert error <= 1e-3 + 1e-5
    bpy.ops.animtools.tcb_interpolate(object="Mover", ease_to=0.5, ease_from=0.3, tolerance=1e-3)
    assert len(fcurve.keyframe_points) == count


def test_moving_a_key_solves_the_curve_again(core, modules, animated):
    bpy.ops.animtools.tcb_interpolate(object="Mover", bias=0.2)
    fcurve = curve(modules, animated)
    key = fcurve.keyframe_points[2]
    key.co = (16.0, 5.0)
    bpy.context.view_layer.update()  # the depsgraph handler notices the edit
    frames = FRAMES.copy()
    values = VALUES[0].copy()
    frames[2], values[2] = 16.0, 5.0
    expected = core.curves.kochanek_bartels(frames, values, 0.0, 0.0, [0, .2, .2, .2, 0])
    error = np.abs(blender_samples(fcurve, SAMPLES) - expected.evaluate(SAMPLES)).max()
    assert error < 1e-5


def test_editing_a_stored_key_updates_the_curve(core, modules, animated):
    bpy.ops.animtools.tcb_interpolate(object="Mover")
    fcurve = curve(modules, animated)
    record = modules["tcb_solve"].record_for(fcurve)
    # What the panel's slider does: the UI tags the action for the depsgraph
    # (a plain Python assignment does not, hence the explicit tag).
    set_stored(modules, record, 2, "tension", 0.9)
    animated.animation_data.action.update_tag()
    bpy.context.view_layer.update()
    tension = np.array([0, 0, 0.9, 0, 0])
    expected = core.curves.kochanek_bartels(FRAMES, VALUES[0], tension)
    assert np.abs(blender_samples(fcurve, SAMPLES) - expected.evaluate(SAMPLES)).max() < 1e-5


def test_an_edit_the_core_refuses_is_logged_and_keeps_the_keys(modules, animated, caplog):
    bpy.ops.animtools.tcb_interpolate(object="Mover")
    fcurve = curve(modules, animated)
    record = modules["tcb_solve"].record_for(fcurve)
    before = modules["tcb_solve"].read_points(fcurve)
    set_stored(modules, record, 2, "tension", 5.0)  # a script's value outside [-1, 1]: the core refuses it by name
    animated.animation_data.action.update_tag()
    with caplog.at_level("WARNING", logger=modules["tcb_update"].__name__):
        bpy.context.view_layer.update()
    assert [r.levelname for r in caplog.records] == ["WARNING"]
    assert "cannot re-solve" in caplog.records[0].getMessage()
    after = modules["tcb_solve"].read_points(fcurve)
    assert all((before[name] == after[name]).all() for name in before)


def test_settings_persist_in_the_blend_file_and_refresh_reproduces_the_keys(modules, animated, tmp_path):
    bpy.ops.animtools.tcb_interpolate(object="Mover", tension=-0.4, ease_from=0.2)
    before = modules["tcb_solve"].read_points(curve(modules, animated))
    path = tmp_path / "tcb.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    ob = bpy.data.objects["Mover"]
    record = modules["tcb_solve"].record_for(curve(modules, ob))
    assert stored(modules, record, "tension", 1) == pytest.approx(-0.4)
    assert stored(modules, record, "ease_from", 1) == pytest.approx(0.2)
    assert bpy.ops.animtools.tcb_refresh() == {'FINISHED'}
    after = modules["tcb_solve"].read_points(curve(modules, ob))
    np.testing.assert_allclose(after["co"], before["co"], atol=1e-5)
    np.testing.assert_allclose(after["handle_right"], before["handle_right"], atol=1e-5)


def keys_of(modules, ob):
    return [modules["tcb_solve"].read_points(curve(modules, ob, i))["co"].copy() for i in range(3)]


@pytest.mark.parametrize("options, message", [
    (dict(tension=1.5), r"tension must lie in \[-1, 1\], got 1.5"),
    (dict(bias=-3.0), "bias must lie"),
    (dict(ease_to=2.0), "ease_to must lie"),
    (dict(ease_to=0.5, tolerance=-1e-3), "tolerance must be positive"),
    (dict(object="Nobody"), "No object named 'Nobody'"),
])
def test_bad_options_report_and_change_nothing(modules, animated, options, message):
    before = keys_of(modules, animated)
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.animtools.tcb_interpolate(**{"object": "Mover", **options})
    for old, new in zip(before, keys_of(modules, animated)):
        np.testing.assert_array_equal(old, new)
    assert not len(animated.animation_data.action.animtools_tcb)


def test_curve_with_one_key_or_non_finite_values_is_refused(modules, animated):
    lonely = modules["compat"].ensure_fcurve(animated, "scale", 0)
    modules["keyframes"].write_keys(lonely, [1.0], [1.0])
    before = keys_of(modules, animated)
    with pytest.raises(RuntimeError, match=r"scale\[0\] has 1 key; TCB needs at least 2"):
        bpy.ops.animtools.tcb_interpolate(object="Mover")
    for old, new in zip(before, keys_of(modules, animated)):
        np.testing.assert_array_equal(old, new)
    # A NaN key written the way another tool could (keyframes.write_keys refuses NaN).
    lonely.keyframe_points.add(1)
    lonely.keyframe_points[1].co = (5.0, float("nan"))
    with pytest.raises(RuntimeError, match="not finite"):
        bpy.ops.animtools.tcb_interpolate(object="Mover")


def test_object_without_animation_is_refused(make_empty):
    make_empty("Still")
    with pytest.raises(RuntimeError, match="has no animation"):
        bpy.ops.animtools.tcb_interpolate(object="Still")


def test_linked_actions_are_refused(modules, animated, tmp_path):
    library = tmp_path / "library.blend"
    bpy.data.libraries.write(str(library), {animated.animation_data.action})
    with bpy.data.libraries.load(str(library), link=True) as (source, target):
        target.actions = list(source.actions)
    linked = target.actions[0]
    holder = bpy.data.objects.new("Holder", None)
    bpy.context.scene.collection.objects.link(holder)
    holder.animation_data_create()
    holder.animation_data.action = linked
    if modules["compat"].SLOTTED_ACTIONS:
        holder.animation_data.action_slot = linked.slots[0]
    with pytest.raises(RuntimeError, match="is linked from"):
        bpy.ops.animtools.tcb_interpolate(object="Holder")


def test_refresh_with_an_invalid_stored_value_fails_naming_the_key_and_changes_nothing(modules, animated):
    bpy.ops.animtools.tcb_interpolate(object="Mover", ease_to=0.4)
    action = animated.animation_data.action
    records = [modules["tcb_solve"].record_for(curve(modules, animated, index)) for index in range(3)]
    set_stored(modules, records[0], 2, "tension", 0.5)  # valid: would change location[0] if anything were written
    set_stored(modules, records[1], 1, "tension", 5.0)  # from a script; soft limits do not stop it
    before = keys_of(modules, animated)
    with pytest.raises(RuntimeError, match=r"location\[1\]: the key at frame 10: tension must lie in \[-1, 1\], got 5"):
        bpy.ops.animtools.tcb_refresh()
    for old, new in zip(before, keys_of(modules, animated)):
        np.testing.assert_array_equal(old, new)
    assert stored(modules, records[1], "tension", 1) == 5.0 and len(action.animtools_tcb) == 3


def test_refresh_reports_and_keeps_a_record_whose_curve_is_gone(core, modules, animated, capfd):
    bpy.ops.animtools.tcb_interpolate(object="Mover", tension=0.3)
    modules["compat"].remove_fcurve(animated, curve(modules, animated, 2))
    record = modules["tcb_solve"].record_for(curve(modules, animated, 0))
    set_stored(modules, record, 1, "tension", -0.5)
    capfd.readouterr()
    assert bpy.ops.animtools.tcb_refresh() == {'FINISHED'}
    report = capfd.readouterr().out
    assert "Solved 2 TCB curves; kept the settings of 1 whose F-curve is gone: 'MoverAction' location[2]" in report
    records = animated.animation_data.action.animtools_tcb
    assert sorted(r.array_index for r in records) == [0, 1, 2]
    expected = core.curves.kochanek_bartels(FRAMES, VALUES[0], [0, -0.5, 0.3, 0.3, 0])
    assert np.abs(blender_samples(curve(modules, animated), SAMPLES) - expected.evaluate(SAMPLES)).max() < 1e-5


@pytest.mark.parametrize("stored_slot", ["", "OBElsewhere"])
def test_a_record_whose_slot_is_not_the_curves_still_pairs_with_it(core, modules, animated, stored_slot):
    # '' is what 4.2 and 4.3 write; a slot 4.2 does not know comes from a
    # 4.4+ file, or from a slot renamed since.
    bpy.ops.animtools.tcb_interpolate(object="Mover", tolerance=1e-3, ease_from=0.5)
    counts = [len(curve(modules, animated, index).keyframe_points) for index in range(3)]
    assert min(counts) > len(FRAMES)
    for record in animated.animation_data.action.animtools_tcb:
        record.slot = stored_slot
    record = modules["tcb_solve"].record_for(curve(modules, animated, 1))
    assert record is not None and record.array_index == 1
    set_stored(modules, record, 1, "tension", 0.6)
    assert bpy.ops.animtools.tcb_refresh() == {'FINISHED'}
    eased = core.curves.eased_kochanek_bartels(FRAMES, VALUES[1], tension=[0, 0.6, 0, 0, 0], ease_from=0.5)
    assert np.abs(blender_samples(curve(modules, animated, 1), SAMPLES) - eased.evaluate(SAMPLES)).max() < 1e-3 + 1e-5
    bpy.ops.animtools.tcb_interpolate(object="Mover", tolerance=1e-3, ease_from=0.5)
    assert [len(curve(modules, animated, index).keyframe_points) for index in range(3)] == counts
    records = animated.animation_data.action.animtools_tcb
    assert [len(modules["tcb_data"].key_settings(r).indices) for r in records] == [len(FRAMES)] * 3
    # Solving stores the slot the curve is in now; without slots the stored one stays.
    identifier = modules["compat"].slot_identifier(animated) or stored_slot
    assert [r.slot for r in animated.animation_data.action.animtools_tcb] == [identifier] * 3


def test_records_saved_without_a_slot_take_the_curves_slot_on_load(modules, animated, tmp_path):
    bpy.ops.animtools.tcb_interpolate(object="Mover", tension=0.2)
    for record in animated.animation_data.action.animtools_tcb:
        record.slot = ""
    path = tmp_path / "legacy.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    ob = bpy.data.objects["Mover"]
    identifier = modules["compat"].slot_identifier(ob)
    assert [r.slot for r in ob.animation_data.action.animtools_tcb] == [identifier] * 3


def test_two_slots_of_one_action_keep_their_own_records(modules, animated, make_empty):
    compat = modules["compat"]
    if not compat.SLOTTED_ACTIONS:
        pytest.skip("one action animates one ID before 4.4")
    other = make_empty("Other")
    other.animation_data_create()
    other.animation_data.action = animated.animation_data.action
    for index in range(3):
        modules["keyframes"].write_keys(compat.ensure_fcurve(other, "location", index), FRAMES, VALUES[2 - index],
                                        interpolation='BEZIER')
    assert compat.slot_identifier(other) != compat.slot_identifier(animated)
    bpy.ops.animtools.tcb_interpolate(object="Mover", tension=0.3)
    bpy.ops.animtools.tcb_interpolate(object="Other", tension=-0.3)
    action = animated.animation_data.action
    assert len(action.animtools_tcb) == 6
    record_for = modules["tcb_solve"].record_for
    assert stored(modules, record_for(curve(modules, animated)), "tension", 1) == pytest.approx(0.3)
    assert stored(modules, record_for(curve(modules, other)), "tension", 1) == pytest.approx(-0.3)
    # Renaming a slot changes its identifier; its records still find its curves.
    animated.animation_data.action_slot.name_display = "Renamed"
    assert stored(modules, record_for(curve(modules, animated)), "tension", 1) == pytest.approx(0.3)
    assert stored(modules, record_for(curve(modules, other)), "tension", 1) == pytest.approx(-0.3)
    assert bpy.ops.animtools.tcb_refresh() == {'FINISHED'}
    assert {r.slot for r in action.animtools_tcb} == {compat.slot_identifier(animated), compat.slot_identifier(other)}


def test_a_driver_curve_has_no_record(modules, animated):
    # The Graph Editor's panel also draws in the Drivers editor.
    bpy.ops.animtools.tcb_interpolate(object="Mover")
    driver = animated.driver_add("scale", 0)
    assert modules["tcb_solve"].record_for(driver) is None


def test_a_file_with_the_old_per_key_collections_keeps_every_setting(modules, animated, tmp_path):
    # Before the per-key arrays, a record kept one collection item per key.
    tcb_data, tcb_solve = modules["tcb_data"], modules["tcb_solve"]
    bpy.ops.animtools.tcb_interpolate(object="Mover", tension=-0.4, ease_from=0.2, tolerance=1e-3)
    fcurve = curve(modules, animated)
    record = tcb_solve.record_for(fcurve)
    settings, inserted = tcb_data.key_settings(record), tcb_data.inserted_frames(record)
    assert len(inserted)
    for position, index in enumerate(settings.indices):
        key = record.keys.add()
        key.frame, key.index = settings.frames[position], int(index)
        for name in tcb_data.PARAMETERS:
            setattr(key, name, settings.values[name][position])
    for frame in inserted:
        record.inserted.add().frame = frame
    for name in ("key_frame", "key_index", "inserted_frame", *map(tcb_data.array_name, tcb_data.PARAMETERS)):
        del record[name]
    assert not tcb_data.has_arrays(record)
    record.signature = tcb_solve.legacy_signature(tcb_solve.read_frames_and_values(fcurve), record)
    path = tmp_path / "per-key.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    fcurve = curve(modules, bpy.data.objects["Mover"])
    record = tcb_solve.record_for(fcurve)
    assert tcb_data.has_arrays(record) and not len(record.keys) and not len(record.inserted)
    loaded = tcb_data.key_settings(record)
    np.testing.assert_array_equal(loaded.indices, settings.indices)
    for name in tcb_data.PARAMETERS:
        np.testing.assert_allclose(loaded.values[name], settings.values[name], atol=1e-7)
    np.testing.assert_allclose(tcb_data.inserted_frames(record), inserted, atol=1e-4)
    # Unedited since its last solve, so the handler has nothing to solve again.
    assert record.signature == tcb_solve.signature(tcb_solve.read_frames_and_values(fcurve), record)


def test_the_panel_key_is_the_selected_tcb_key(modules, animated):
    bpy.ops.animtools.tcb_interpolate(object="Mover")
    fcurve = curve(modules, animated)
    for key, chosen in zip(fcurve.keyframe_points, (False, False, False, True, False)):
        key.select_control_point = chosen
    key = modules["tcb_solve"].active_key(fcurve, modules["tcb_solve"].record_for(fcurve), 1)
    assert (key.position, key.frame, key.index) == (3, FRAMES[3], 3)
