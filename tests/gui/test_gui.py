"""The GUI layer: AnimTools in a real Blender window, used as an artist uses it.

One run of ``gui_harness.py`` (an X server of its own, Blender with a
window, ``gui_driver.py`` inside it) serves every test here.  It needs a
Blender 4.2+ executable and Xvfb, xdotool and ImageMagick; where they cannot
be had the tests are skipped with the reason.  ``scripts/test`` runs this
folder as its "gui" job (in Debian 13's userland where the system's own
Blender is too old); by hand, under a Blender executable::

    blender -b --factory-startup --python scripts/run_tests.py -- gui

Screenshots go to $ANIMTOOLS_SCREENSHOTS (else a temporary folder);
with $ANIMTOOLS_PICTURES set, a run that passed also writes the small panel
pictures of the documentation there (``scripts/pictures``).
"""

import json
import os
import struct
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import gui_harness  # noqa: E402


@pytest.fixture(scope="module")
def gui(tmp_path_factory):
    """The results of one GUI run (see gui_harness.run)."""
    screenshots = os.environ.get("ANIMTOOLS_SCREENSHOTS") or tmp_path_factory.mktemp("screenshots")
    try:
        results = gui_harness.run(screenshots)
    except gui_harness.Unavailable as missing:
        pytest.skip(f"no GUI run here: missing {missing}")
    problems = gui_harness.failures(results)
    print(f"\ngui: {gui_harness.summary(results)}; screenshots in {results['screenshot_folder']}")
    if os.environ.get("ANIMTOOLS_GUI_REPORT"):
        Path(os.environ["ANIMTOOLS_GUI_REPORT"]).write_text(json.dumps(gui_harness.report(results)))
    if os.environ.get("ANIMTOOLS_PICTURES") and not problems:
        for path, size in gui_harness.make_pictures(results, os.environ["ANIMTOOLS_PICTURES"]):
            print(f"picture {path}: {size / 1024:.0f} KB")
    return results


def listed(lines):
    return "\n".join(lines)


def test_blender_ran_the_whole_plan(gui):
    problems = [line for line in gui_harness.failures(gui) if line.startswith(("driver:", "the driver", "Blender exited"))]
    assert not problems, listed(problems)


def test_no_python_error_while_drawing_or_running(gui):
    errors = gui_harness.distinct(gui["python_errors"])
    assert not errors, listed(f"{gui['python_errors'].count(error)} times:\n{error}" for error in errors)


def test_every_panel_draws(gui):
    panels = gui["panels"]
    assert panels, "the driver found no AnimTools panel"
    missing = [f"{panel['id']}: {panel.get('reason', 'not drawn')}" for panel in panels if not panel.get("drawn")]
    assert not missing, listed(missing)


def test_every_workflow_does_what_its_buttons_promise(gui):
    assert gui["workflows"], "no workflow ran"
    failed = [f"{workflow['name']}: {failure}" for workflow in gui["workflows"] for failure in workflow["failures"]]
    assert not failed, listed(failed)


def png_size(path):
    """(width, height) from a PNG's header."""
    data = Path(path).read_bytes()[:24]
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is no PNG"
    return struct.unpack(">II", data[16:24])


def test_every_panel_and_workflow_has_its_screenshot(gui):
    folder = Path(gui["screenshot_folder"])
    expected = [panel["screenshot"] for panel in gui["panels"] if panel.get("drawn")]
    expected += [name for workflow in gui["workflows"] for name in workflow["screenshots"]]
    assert expected
    for name in expected:
        assert name.startswith(("panel_", "workflow_")), name
        assert png_size(folder / name) == tuple(gui["screen"]), name
