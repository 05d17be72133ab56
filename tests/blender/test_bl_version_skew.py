"""TCB keys in a .blend carried between Blender versions, each side run by its own bpy.

One side runs in this process; the other in the other version's bpy
environment (``.venv/bpy-<series>``), which runs this file as a script:
``python test_bl_version_skew.py save|check FILE``.  ``check`` prints its
figures as JSON, so the assertions stay here whichever side checks.
"""

import importlib
import json
import subprocess
import sys
from pathlib import Path

if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
import blender_session  # noqa: E402

blender_session.isolate_user_resources()  # before bpy, for the script run
import bpy  # noqa: E402
import numpy as np  # noqa: E402

FRAMES = np.array([1.0, 10.0, 14.0, 30.0])
VALUES = np.array([[0.0, 3.0, -1.0, 2.0], [1.0, 4.0, 0.5, -2.0], [5.0, 4.0, 6.0, 5.5]])
EASE = dict(ease_to=0.5, ease_from=0.3)
TOLERANCE = 1e-3
SAMPLES = np.linspace(FRAMES[0], FRAMES[-1], 401)
THIS_SERIES = f"{bpy.app.version[0]}.{bpy.app.version[1]}"


def _modules():
    package = blender_session.enable_extension(prefer_checkout=True)
    paths = {"compat": "compat", "keyframes": "_keyframes", "tcb_solve": "curves.tcb_solve",
             "tcb_data": "curves.tcb_data"}
    modules = {name: importlib.import_module(f"{package}.operators.{path}") for name, path in paths.items()}
    modules["core"] = importlib.import_module(f"{package}.animtools")
    return modules


def save(path):
    """An empty keyed on three location curves, TCB with ease (so Generated keys exist), saved."""
    modules = _modules()
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    ob = bpy.data.objects.new("Mover", None)
    bpy.context.scene.collection.objects.link(ob)
    for index, values in enumerate(VALUES):
        fcurve = modules["compat"].ensure_fcurve(ob, "location", index)
        modules["keyframes"].write_keys(fcurve, FRAMES, values, interpolation='BEZIER')
    assert bpy.ops.animtools.tcb_interpolate(object="Mover", tolerance=TOLERANCE, **EASE) == {'FINISHED'}
    bpy.ops.wm.save_as_mainfile(filepath=str(path))


def _eased_error(modules, fcurve, values, tension=0.0):
    eased = modules["core"].curves.eased_kochanek_bartels(FRAMES, values, tension=tension, **EASE)
    played = np.array([fcurve.evaluate(frame) for frame in SAMPLES])
    return float(np.abs(played - eased.evaluate(SAMPLES)).max())


def check(path):
    """Open ``path`` and measure what the audit found broken; returns plain figures."""
    modules = _modules()
    compat, tcb_solve, tcb_data = modules["compat"], modules["tcb_solve"], modules["tcb_data"]
    bpy.ops.wm.open_mainfile(filepath=str(path))
    ob = bpy.data.objects["Mover"]
    action = ob.animation_data.action
    curves = [compat.find_fcurve(ob, "location", index) for index in range(3)]
    figures = {
        "version": THIS_SERIES,
        "record_slots": [record.slot for record in action.animtools_tcb],
        "curve_slots": sorted({slot for slot, _ in compat.action_curves(action)}),
        "keys_on_load": [len(fcurve.keyframe_points) for fcurve in curves],
    }
    records = [tcb_solve.record_for(fcurve) for fcurve in curves]
    figures["paired"] = sum(record is not None for record in records)
    # A stored value changed from a script (no depsgraph tag, so only
    # tcb_refresh can apply it): every curve must follow.
    for record in records:
        if record is not None:
            tcb_data.set_key_value(record, 1, "tension", 0.5)
    figures["refresh"] = sorted(bpy.ops.animtools.tcb_refresh())
    figures["refresh_error"] = [_eased_error(modules, fcurve, values, [0, 0.5, 0, 0])
                                for fcurve, values in zip(curves, VALUES)]

    bpy.ops.animtools.tcb_interpolate(object="Mover", tolerance=TOLERANCE, **EASE)
    figures["keys_after_interpolate"] = [len(fcurve.keyframe_points) for fcurve in curves]
    figures["user_keys"] = [len(tcb_data.key_settings(record).indices) if (record := tcb_solve.record_for(fcurve))
                            else None for fcurve in curves]

    # Edit a user key's value; the depsgraph handler must solve the curve again.
    key = next(key for key in curves[0].keyframe_points if key.co[0] == FRAMES[2])
    key.co = (FRAMES[2], 5.0)
    bpy.context.view_layer.update()
    edited = VALUES[0].copy()
    edited[2] = 5.0
    figures["edit_error"] = _eased_error(modules, curves[0], edited)
    return figures


def _other(series):
    import pytest

    python = blender_session.bpy_python(series)
    if python is None:
        pytest.skip(f"no bpy {series} environment (.venv/bpy-{series}); ./scripts/test creates it")
    return python


def _run(python, *arguments):
    result = subprocess.run([str(python), __file__, *map(str, arguments)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    return result


#: The newest series of the matrix (scripts/test); files move between it and 4.2.
NEWEST = "5.3"


def test_tcb_file_saved_on_4_2_keeps_working_on_the_newest(tmp_path):
    path = tmp_path / "tcb-4.2.blend"
    if THIS_SERIES == "4.2":
        save(path)
        figures = json.loads(_run(_other(NEWEST), "check", path).stdout.strip().splitlines()[-1])
    elif THIS_SERIES == NEWEST:
        _run(_other("4.2"), "save", path)
        figures = check(path)
    else:
        import pytest

        pytest.skip(f"runs on bpy 4.2 and {NEWEST}, this is {THIS_SERIES}")
    assert figures["version"] == NEWEST
    # Blender gives the 4.2 action a slot of its own on loading; the records,
    # saved with slot '', now name it.
    assert figures["curve_slots"] == ["OBLegacy Slot"]
    assert figures["record_slots"] == ["OBLegacy Slot"] * 3
    assert figures["paired"] == 3
    assert figures["refresh"] == ["FINISHED"]
    assert max(figures["refresh_error"]) <= TOLERANCE + 1e-5
    # The Generated ease keys are recognised: re-applying adds none, and
    # only the four keys the user made carry TCB settings.
    assert figures["keys_after_interpolate"] == figures["keys_on_load"]
    assert min(figures["keys_on_load"]) > len(FRAMES)
    assert figures["user_keys"] == [len(FRAMES)] * 3
    assert figures["edit_error"] <= TOLERANCE + 1e-5


def test_file_saved_on_the_newest_cannot_be_opened_on_4_2(tmp_path):
    # Blender 5.0 writes a new file header that 4.2 cannot read (and, in the
    # old header, marks its files for 4.5 or later).  So no 5.0 file brings
    # slot identifiers to 4.2; files from 4.4 and 4.5 can, which
    # test_bl_tcb covers with a record whose slot 4.2 does not know.
    path = tmp_path / f"tcb-{NEWEST}.blend"
    if THIS_SERIES == NEWEST:
        save(path)
    elif THIS_SERIES == "4.2":
        _run(_other(NEWEST), "save", path)
    else:
        import pytest

        pytest.skip(f"runs on bpy 4.2 and {NEWEST}, this is {THIS_SERIES}")
    result = subprocess.run([str(_other("4.2")), __file__, "check", str(path)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode != 0
    assert "Failed to read blend file" in result.stderr


if __name__ == "__main__":
    command, target = sys.argv[1], Path(sys.argv[2])
    if command == "save":
        save(target)
    else:
        print(json.dumps(check(target)))
