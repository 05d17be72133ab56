"""Error messages print numbers plainly, whatever numpy prints for their repr.

numpy 2 prints ``repr(np.float64(-1.0))`` as ``np.float64(-1.0)``, and the
text of a list shows its items' repr, so a message built with ``!r`` or
``str(list)`` would show that to a user.  These tests hand the core's
validating functions numpy scalars and arrays and check that the message
shows the number, on numpy 1 and 2 alike; a source scan keeps new ``!r``
of non-strings out of the core and the operators.
"""

import ast
import pathlib
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from animtools import camera, curves, dynamics, kinematics, maths, noise, optimize
from animtools.kinematics import _inverse as inverse_kinematics
from animtools.maths import quaternions
from animtools._arrays import describe
from animtools.errors import AnimToolsError

ROOT = pathlib.Path(__file__).resolve().parents[2]
NUMPY_REPR = re.compile(r"\b(np|numpy)\.|float64\(|int64\(|array\(")


def _unit_speed(t):
    return np.stack([np.ones_like(t), 0.0 * t, 0.0 * t], axis=-1)


TABLE = curves.ArcLengthTable(_unit_speed, [0.0, 2.0])
CHAIN = kinematics.PRESETS["puma560"]


def _calibration_points():
    rng = np.random.default_rng(1)
    return rng.uniform(-1, 1, (8, 3)) + [0, 0, 5], rng.uniform(100, 500, (8, 2))


POINTS, PIXELS = _calibration_points()

# (call, text the message must show): each call gets numpy scalars or arrays where a
# script would pass numbers it computed with numpy.
CASES = {
    "gauss_legendre n": (lambda: curves.gauss_legendre(np.int64(0)), "got 0"),
    "gauss_legendre fractional n": (lambda: curves.gauss_legendre(np.float64(2.5)), "got 2.5"),
    "length_at outside knots": (lambda: TABLE.length_at(np.float64(-1.0)), "[0.0, 2.0]"),
    "parameter_at outside length": (lambda: TABLE.parameter_at(np.float64(-1.0)), "total_length=1.99"),
    "retime ease": (lambda: curves.retime(TABLE, [0.5], "constant", np.float64(1.5)), "got 1.5"),
    "retime mode": (lambda: curves.retime(TABLE, [0.5], np.float64(1.0)), "got 1.0"),
    "calibrate width": (lambda: camera.calibrate(POINTS, PIXELS, np.float64(-1.0), 720), "got -1.0"),
    "calibrate ransac_iterations": (
        lambda: camera.calibrate(POINTS, PIXELS, 640, 480, ransac_iterations=np.float64(5.5)), "got 5.5"),
    "calibrate ransac_threshold": (
        lambda: camera.calibrate(POINTS, PIXELS, 640, 480, ransac_threshold=np.float64(-2.0)), "got -2.0"),
    "calibrate warn_focal_rsd": (
        lambda: camera.calibrate(POINTS, PIXELS, 640, 480, warn_focal_rsd=np.float64(-0.5)), "got -0.5"),
    "frames_from_axes tolerance": (
        lambda: kinematics.frames_from_axes([[0, 0, 0]], [[0, 0, 1]], tolerance=np.float64(-1.0)), "got -1.0"),
    "frames_from_axes types": (
        lambda: kinematics.frames_from_axes([[0, 0, 0]], [[0, 0, 1]], types=[np.float64(1.0)]), "got 1.0"),
    "parabolic_ease": (lambda: curves.parabolic_ease([0.5], np.float64(0.75), np.float64(0.5)), "0.75 + 0.5"),
    "integrator step": (lambda: dynamics.step_count(0.0, 1.0, np.float64(0.0)), "got 0.0"),
    "integrator span": (lambda: dynamics.step_count(np.float64(np.inf), 1.0, 0.1), "got inf"),
    "ik tolerance": (lambda: inverse_kinematics._options(np.float64(-1.0), 1e-9, 10, 0), "got -1.0"),
    "ik restarts": (lambda: inverse_kinematics._options(1e-9, 1e-9, 10, np.float64(2.5)), "got 2.5"),
    "joint limits": (lambda: kinematics.Joint(min=np.float64(1.0), max=np.float64(-1.0)), "(1.0)"),
    "joint number": (lambda: kinematics.Joint(a=np.array([1.0, 2.0])), "[1.0, 2.0]"),
    "joint name": (lambda: kinematics.Joint(name=np.float64(3.5)), "got 3.5"),
    "lstsq threshold": (lambda: maths.lstsq_svd(np.eye(2), [1.0, 2.0], threshold=np.float64(-1.0)), "got -1.0"),
    "noise octaves": (lambda: noise.fractal_octaves(np.float64(2.5)), "got 2.5"),
    "noise gain": (lambda: noise.fractal_octaves(2, gain=np.float64(-0.5)), "got -0.5"),
    "gradient_descent tolerance": (
        lambda: optimize.gradient_descent(lambda x: 0.0, lambda x: x, [1.0], tolerance=np.float64(-1.0)), "got -1.0"),
    "gradient_descent iterations": (
        lambda: optimize.gradient_descent(lambda x: 0.0, lambda x: x, [1.0], max_iterations=np.float64(2.5)),
        "got 2.5"),
    "quaternion spline times": (
        lambda: curves.QuaternionTCB(np.array([0.0, 2.0, 1.0]), [[1, 0, 0, 0]] * 3), "= 1.0"),
    "from_matrix tolerance": (lambda: quaternions.from_matrix(2 * np.eye(3), np.float64(1e-6)), "1e-06"),
    "bezier degree": (lambda: curves.bezier_matrix(np.float64(2.5)), "got 2.5"),
    "random restarts": (
        lambda: optimize.random_restart_search(lambda x: 0.0, [0.0], [1.0], restarts=np.float64(2.5)),
        "got 2.5"),
    "video frame": (lambda: camera.frame_to_timecode(np.float64(1.5), 24), "got 1.5"),
    "video rate": (lambda: camera.frame_to_timecode(1, np.float64(-24.0)), "got -24.0"),
    "video rate pair": (lambda: camera.frame_to_timecode(1, (np.float64(24.5), np.int64(0))), "(24.5, 0)"),
    "video blender rate": (lambda: camera.rate_from_blender(np.float64(-24.0), np.float64(1.0)), "got -24.0, 1.0"),
    "video bits": (lambda: camera.rgb_to_ycbcr([0.5, 0.5, 0.5], bits=np.float64(9.5)), "got 9.5"),
    "render frame_start": (lambda: camera.blender_render_settings("HD_1080P24", frame_start=np.float64(1.5)),
                           "got 1.5"),
    "bone_layout minimum_length": (lambda: kinematics.bone_layout(CHAIN, np.float64(-1.0)), "got -1.0"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_messages_show_numpy_numbers_plainly(name):
    call, shown = CASES[name]
    with pytest.raises(AnimToolsError) as error:
        call()
    message = str(error.value)
    assert not NUMPY_REPR.search(message), message
    assert shown in message, message


_NUMPY_NUMBERS = st.one_of(
    st.sampled_from([np.float64, np.float32, np.float16]).flatmap(
        lambda kind: st.floats(width=np.finfo(kind).bits).map(kind)),
    st.sampled_from([np.int64, np.int32, np.uint8]).flatmap(
        lambda kind: st.integers(int(np.iinfo(kind).min), int(np.iinfo(kind).max)).map(kind)))


@given(_NUMPY_NUMBERS)
def test_describe_prints_numpy_scalars_as_their_number(value):
    text = describe(value)
    assert not NUMPY_REPR.search(text)
    # The shortest text that reads back as the same number of its own type.
    assert type(value)(text) == value or (np.isnan(value) and text == "nan")
    assert describe([value, value]) == f"[{text}, {text}]"
    assert describe(np.array([value])) == f"[{text}]"


def test_describe_keeps_strings_and_shortens_everything_else():
    assert describe("Cube") == "'Cube'"
    assert describe("x" * 100) == repr("x" * 60) + "... (100 characters)"
    assert describe((np.float64(0.5),)) == "(0.5,)"
    assert describe(np.array(2.5)) == "2.5"
    assert describe(np.eye(2)) == "[[1.0, 0.0], [0.0, 1.0]]"
    assert describe(np.zeros((100, 3))) == "an array of shape (100, 3)"
    assert describe([np.float64(1.0)] * 20) == "a list of 20 items"
    assert describe({"a": np.float64(1.0)}) == "a dict"
    assert describe(np.True_) == "True" and describe(None) == "None"
    assert describe(10**5000) == "a very long integer"


# Modules another task owns are listed with their known `!r`-of-number lines;
# anything new there, or anywhere else, fails.
SCANNED = ["animtools", "operators", "panels", "batch", "scripts/bake.py", "scripts/demo.py", "scripts/bench.py"]
#: Expressions whose value is always a string (a name, a path, a mode's text).
_STRING_NAMES = re.compile(
    r"(^|\.)(name|name_full|filepath|path|template|text|label|what|kind|mode|object_name|target_name|group_name|"
    r"animate|object|armature|target|other|parent|folder|source_name)$"
    r"|^(os\.path\.dirname|os\.fspath|bpy\.path\.abspath)\("
    r"|^(owners\[key\]|trailing\.strip\(\)|value\[:limit\])$")
ALLOWED = set()


def _repr_conversions(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.FormattedValue) and node.conversion == ord("r"):
            yield node.lineno, ast.unparse(node.value)


def test_no_repr_of_numbers_in_messages():
    files = []
    for entry in SCANNED:
        path = ROOT / entry
        files += sorted(path.rglob("*.py")) if path.is_dir() else [path]
    offending = []
    for path in files:
        relative = path.relative_to(ROOT).as_posix()
        for line, expression in _repr_conversions(path):
            if _STRING_NAMES.search(expression) or (relative, expression) in ALLOWED:
                continue
            offending.append(f"{relative}:{line}: {{{expression}!r}}")
    assert not offending, "format with describe() or :g, not !r:\n" + "\n".join(offending)


def test_no_error_is_swallowed_by_a_catch_all():
    # Catch the error you expect: a bare except or `except Exception` hides bugs as "no result".
    # Cleaning up and raising again is fine.
    files = []
    for entry in SCANNED + ["__init__.py"]:
        path = ROOT / entry
        files += sorted(path.rglob("*.py")) if path.is_dir() else [path]
    catch_alls = []
    for path in files:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ExceptHandler) and (
                    node.type is None or (isinstance(node.type, ast.Name) and node.type.id in ("Exception", "BaseException"))
            ) and not (isinstance(node.body[-1], ast.Raise) and node.body[-1].exc is None):
                catch_alls.append(f"{path.relative_to(ROOT).as_posix()}:{node.lineno}")
    assert not catch_alls
