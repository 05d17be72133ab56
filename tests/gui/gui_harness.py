"""Run AnimTools in a real Blender window on a virtual screen and photograph it.

    python3 tests/gui/gui_harness.py [--screenshots DIR] [--pictures DIR] [--blender PATH]
    blender -b --python tests/gui/gui_harness.py -- [same options]

The harness starts an X server of its own (Xvfb), then Blender with a window,
the checkout's extension enabled, and ``gui_driver.py`` inside it.  The
driver steps through its plan on Blender's timers, so the window draws
between steps, and talks to this side through files in a run folder:

* ``ready_<name>.json``: a screenshot, please.  This side moves the pointer
  (Blender repaints after input), captures the screen from outside Blender
  with ImageMagick's ``import`` and answers with ``shot_<name>``.
* ``input_<n>.json``: pointer clicks and keys for Blender's own UI (a panel
  header, a key in the Graph Editor, a menu), sent with xdotool; answered
  with ``done_<n>``.

Blender's stderr is kept: a Python error raised while drawing a panel only
shows there, as a traceback, and every traceback counts as an error.

Only the standard library is used, so this runs under any Python 3, Blender's
own included (``blender -b --python``), and it needs no bpy.
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
CHECKOUT = HERE.parent.parent
DRIVER = HERE / "gui_driver.py"

#: The virtual screen: the longest panel (Kinematics with an arm's table) fits in its sidebar.
SCREEN = os.environ.get("ANIMTOOLS_GUI_SCREEN") or "1920x1200"
#: Programs the harness runs, and the Debian package of each.
TOOLS = {"Xvfb": "xvfb", "xdotool": "xdotool", "import": "imagemagick", "convert": "imagemagick"}
#: After the pointer moves, how long Blender gets to repaint before the capture.
SETTLE_SECONDS = 0.4
#: After each input event, how long Blender gets to take it in.
INPUT_PAUSE = 0.2
#: A driver that neither asks for a picture nor ends within this long has hung.
STALL_SECONDS = float(os.environ.get("ANIMTOOLS_GUI_STALL") or 240)
#: The oldest Blender with extensions.
MINIMUM_VERSION = (4, 2)

TRACEBACK = re.compile(r"^Traceback \(most recent call last\):", re.MULTILINE)


class Unavailable(Exception):
    """This machine cannot run the GUI layer (no X server, tools or Blender); the message says what is missing."""


def screen_size():
    width, height = (int(part) for part in SCREEN.lower().split("x")[:2])
    return width, height


def blender_version(blender):
    try:
        out = subprocess.run([blender, "--version"], capture_output=True, text=True, timeout=120).stdout
    except (OSError, subprocess.TimeoutExpired):
        return None
    match = re.search(r"^Blender (\d+)\.(\d+)", out, re.MULTILINE)
    return (int(match.group(1)), int(match.group(2))) if match else None


def find_blender(explicit=None):
    """The Blender executable to open a window with: given, $ANIMTOOLS_GUI_BLENDER, $BLENDER,
    the Blender running this script, or ``blender`` on the PATH; Unavailable if none is 4.2+."""
    candidates = [explicit, os.environ.get("ANIMTOOLS_GUI_BLENDER"), os.environ.get("BLENDER")]
    bpy = sys.modules.get("bpy")
    if bpy is not None and getattr(bpy.app, "binary_path", ""):
        candidates.append(bpy.app.binary_path)
    candidates.append(shutil.which("blender"))
    tried = []
    for candidate in filter(None, candidates):
        version = blender_version(candidate)
        if version is not None and version >= MINIMUM_VERSION:
            return candidate
        tried.append(f"{candidate} is {'.'.join(map(str, version)) if version else 'unrunnable'}")
    detail = "; ".join(tried) if tried else "none on the PATH, in $BLENDER or $ANIMTOOLS_GUI_BLENDER"
    raise Unavailable(f"a Blender 4.2+ executable with a window ({detail})")


def check_tools():
    """Unavailable unless every program the harness needs is on the PATH."""
    missing = sorted({f"{tool} ({package})" for tool, package in TOOLS.items() if shutil.which(tool) is None})
    if missing:
        packages = " ".join(sorted({TOOLS[name.split()[0]] for name in missing} | {"xauth", "libgl1-mesa-dri"}))
        raise Unavailable(f"{', '.join(missing)} for a virtual screen and its screenshots "
                          f"(Debian: apt-get install {packages})")


class VirtualScreen:
    """An Xvfb server on a display number it picks itself; closed with the ``with`` block."""

    def __init__(self, width, height, log):
        read, write = os.pipe()
        try:
            self.process = subprocess.Popen(
                ["Xvfb", "-displayfd", str(write), "-screen", "0", f"{width}x{height}x24", "-nolisten", "tcp"],
                pass_fds=(write,), stdout=log, stderr=subprocess.STDOUT)
        finally:
            os.close(write)
        with os.fdopen(read) as pipe:
            number = pipe.readline().strip()
        if not number:
            self.process.kill()
            raise Unavailable(f"a virtual screen (Xvfb ended with code {self.process.wait()}; see {log.name})")
        self.display = f":{number}"

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.process.terminate()
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()


class Camera:
    """Moves the pointer and captures the screen of one display."""

    def __init__(self, display):
        self.env = {**os.environ, "DISPLAY": display}
        self.moves = 0

    def poke(self, point):
        """A small pointer move near ``point``: Blender repaints what changed after an input event."""
        self.moves += 1
        x, y = point[0] + self.moves % 2, point[1]
        self.xdotool("mousemove", str(x), str(y))

    def act(self, action):
        """One input of a driver request: ["click", x, y], ["ctrl_click", x, y], ["move", x, y], ["key", "Down"],
        ["type", "1"].

        Each event is its own xdotool call with a pause after it: Blender
        takes a click's position and modifiers from the events before it,
        so a click sent with its pointer move would land where the pointer was.
        """
        if action[0] in ("click", "ctrl_click"):
            steps = [["mousemove", str(action[1]), str(action[2])]]
            # Ctrl is held well past the click: a busy Blender reads the click late, and
            # takes the modifiers as they are then.
            steps += ([["keydown", "ctrl"], ["click", "1"], ["sleep"], ["sleep"], ["keyup", "ctrl"]]
                      if action[0] == "ctrl_click" else [["click", "1"]])
        elif action[0] == "move":
            steps = [["mousemove", str(action[1]), str(action[2])]]
        elif action[0] == "key":
            steps = [["key", action[1]]]
        elif action[0] == "type":
            steps = [["type", action[1]]]
        else:
            raise ValueError(f"unknown input {action[0]}")
        for step in steps:
            if step != ["sleep"]:
                self.xdotool(*step)
            time.sleep(INPUT_PAUSE)

    def xdotool(self, *arguments):
        subprocess.run(["xdotool", *arguments], env=self.env, check=True, capture_output=True)

    def capture(self, path):
        # Light compression: the screenshots are working files, the pictures are made from them.
        subprocess.run(["import", "-window", "root", "-quality", "10", str(path)], env=self.env, check=True,
                       capture_output=True)


def blender_command(blender, run_folder, width, height):
    return [blender, "--factory-startup", "-noaudio", "--window-geometry", "0", "0", str(width), str(height),
            "--python", str(DRIVER), "--", "--run", str(run_folder), "--screen", f"{width}x{height}"]


def distinct(errors):
    """The errors without repeats (a panel that fails to draw fails on every redraw), first seen first."""
    return list(dict.fromkeys(errors))


def python_errors(stderr_text):
    """Each traceback Blender printed: the traceback's lines up to and including its error line."""
    errors = []
    lines = stderr_text.splitlines()
    for index, line in enumerate(lines):
        if TRACEBACK.match(line):
            end = index + 1
            while end < len(lines) and (lines[end].startswith(" ") or not lines[end].strip()):
                end += 1
            errors.append("\n".join(lines[index:end + 1]))
    return errors


def run(screenshots=None, blender=None, log=print):
    """Drive the GUI once; the driver's results plus what this side saw.

    ``screenshots`` receives ``panel_<bl_idname>.png`` and ``workflow_<name>.png``
    (default: $ANIMTOOLS_SCREENSHOTS, else a new temporary folder).  Raises
    Unavailable when this machine cannot open a window.
    """
    check_tools()
    blender = find_blender(blender)
    screenshots = Path(screenshots or os.environ.get("ANIMTOOLS_SCREENSHOTS")
                       or tempfile.mkdtemp(prefix="animtools-screenshots-"))
    screenshots.mkdir(parents=True, exist_ok=True)
    run_folder = Path(tempfile.mkdtemp(prefix="animtools-gui-run-"))
    width, height = screen_size()
    started = time.monotonic()
    user_resources = tempfile.mkdtemp(prefix="animtools-gui-user-")
    with open(run_folder / "xvfb.log", "w") as xvfb_log, VirtualScreen(width, height, xvfb_log) as screen:
        camera = Camera(screen.display)
        env = {**os.environ, "DISPLAY": screen.display, "LIBGL_ALWAYS_SOFTWARE": "1",
               # Blender reads it at start-up: the extension repository and the
               # preferences of this run stay out of ~/.config/blender.
               "BLENDER_USER_RESOURCES": user_resources}
        env.pop("ANIMTOOLS_REQUIRE_BLENDER", None)
        with open(run_folder / "blender.out", "w") as out, open(run_folder / "blender.err", "w") as err:
            process = subprocess.Popen(blender_command(blender, run_folder, width, height), env=env,
                                       stdout=out, stderr=err, cwd=str(CHECKOUT))
            try:
                shots, stalled = _serve(process, camera, run_folder, screenshots, log)
            finally:
                if process.poll() is None:  # this side failed: Blender must not outlive the screen
                    process.kill()
                    process.wait()
    stderr_text = (run_folder / "blender.err").read_text(errors="replace")
    results_file = run_folder / "results.json"
    results = json.loads(results_file.read_text()) if results_file.exists() else {
        "panels": [], "workflows": [], "driver_errors": ["the driver wrote no results"]}
    results.update({
        "blender": blender, "exit_code": process.returncode, "stalled": stalled, "screenshots": shots,
        "screenshot_folder": str(screenshots), "run_folder": str(run_folder),
        "python_errors": python_errors(stderr_text), "seconds": round(time.monotonic() - started, 1),
        "screen": [width, height]})
    shutil.rmtree(user_resources, ignore_errors=True)
    if failures(results):
        # Kept for a look: Blender's output, the driver's own screenshots, harness.json.
        (run_folder / "harness.json").write_text(json.dumps(results, indent=1))
    else:
        shutil.rmtree(run_folder, ignore_errors=True)
        results["run_folder"] = None
    return results


def _serve(process, camera, run_folder, screenshots, log):
    """Answer the driver's requests until Blender ends; (screenshots taken, stalled)."""
    shots, last_progress, rest, last_poke = [], time.monotonic(), (40, 40), 0.0
    stalled = False
    while process.poll() is None:
        for request_file in sorted(run_folder.glob("input_*.json")):
            request = json.loads(request_file.read_text())
            for action in request["actions"]:
                camera.act(action)
                if action[0] in ("click", "ctrl_click", "move"):
                    # The pointer stays by the click until the driver asks for more: Blender
                    # may read a click after later pointer moves, and take it where they went.
                    rest = (action[1], action[2])
            time.sleep(SETTLE_SECONDS)
            request_file.unlink()
            (run_folder / f"done_{request['name']}").write_text("")
            last_progress = time.monotonic()
        for ready in sorted(run_folder.glob("ready_*.json")):
            request = json.loads(ready.read_text())
            rest = tuple(request.get("rest", rest))
            camera.poke(rest)
            time.sleep(SETTLE_SECONDS)
            target = (run_folder if request.get("scratch") else screenshots) / request["file"]
            camera.capture(target)
            if not request.get("scratch"):
                shots.append({**request, "path": str(target)})
                log(f"gui: {request['file']}")
            ready.unlink()
            (run_folder / f"shot_{request['name']}").write_text(str(target))
            last_progress = time.monotonic()
        progress = run_folder / "progress"
        if progress.exists():
            # The driver touches it on every tick, pictures or not (a long bake).
            last_progress = max(last_progress, time.monotonic() - (time.time() - progress.stat().st_mtime))
        if time.monotonic() - last_progress > STALL_SECONDS:
            stalled = True
            process.kill()
            break
        # Blender repaints on input: keep it coming while the driver works.
        if time.monotonic() - last_poke > 0.4:
            camera.poke(rest)
            last_poke = time.monotonic()
        time.sleep(0.05)
    process.wait()
    return shots, stalled


def failures(results):
    """Every reason the run failed, as lines (empty when it passed)."""
    errors = results.get("python_errors", [])
    problems = [f"Python error in Blender ({errors.count(error)} times):\n{error}" for error in distinct(errors)]
    problems += [f"driver: {error}" for error in results.get("driver_errors", [])]
    if results.get("stalled"):
        problems.append(f"the driver stalled for {STALL_SECONDS:g} s (see {results.get('run_folder')})")
    if results.get("exit_code") not in (0, None):
        problems.append(f"Blender exited with code {results.get('exit_code')}")
    for panel in results.get("panels", []):
        if not panel.get("drawn"):
            problems.append(f"panel {panel['id']} was not drawn: {panel.get('reason', 'no draw seen')}")
    for workflow in results.get("workflows", []):
        problems += [f"workflow {workflow['name']}: {message}" for message in workflow.get("failures", [])]
    if not results.get("panels"):
        problems.append("no panel was drawn")
    if not results.get("workflows"):
        problems.append("no workflow ran")
    return problems


def report(results):
    """The counts scripts/test prints on its "gui" line."""
    panels, workflows = results.get("panels", []), results.get("workflows", [])
    return {"panels": len(panels), "panels_drawn": sum(1 for panel in panels if panel.get("drawn")),
            "workflows": len(workflows), "workflows_passed": sum(1 for w in workflows if not w.get("failures")),
            "python_errors": len(distinct(results.get("python_errors", []))),
            "screenshots": len(results.get("screenshots", [])), "seconds": results.get("seconds", 0)}


def summary(results):
    """One line: how many panels and workflows, errors and screenshots."""
    panels = results.get("panels", [])
    workflows = results.get("workflows", [])
    passed = sum(1 for workflow in workflows if not workflow.get("failures"))
    return (f"{sum(1 for panel in panels if panel.get('drawn'))} of {len(panels)} panels drawn, "
            f"{passed} of {len(workflows)} workflows passed, "
            f"{len(distinct(results.get('python_errors', [])))} distinct Python errors, "
            f"{len(results.get('screenshots', []))} screenshots in {results.get('seconds', 0):g} s")


# --- pictures for the documentation -------------------------------------------------------------

def make_pictures(results, folder, margin=3):
    """Small PNGs of the panel screenshots in ``folder``, each cropped to its panel (where the
    driver found it in the pixels, else to the sidebar): 8-bit palette, no metadata.

    Returns [(path, bytes)] of the pictures written.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    shots = {shot["file"]: shot for shot in results.get("screenshots", [])}
    written = []
    for panel in results.get("panels", []):
        shot = shots.get(panel.get("screenshot"))
        crop = panel.get("picture_crop")
        if shot is None or not crop:
            continue
        x, top, width, height = crop
        # A margin round the panel, all on the screen.
        left, top = max(x, 0), max(top - margin, 0)
        width = min(x + width, results["screen"][0]) - left
        height = min(crop[1] + height + margin, results["screen"][1]) - top
        x = left
        target = folder / shot["file"]
        _write_picture(shot["path"], f"{width}x{height}+{x}+{top}", target)
        written.append((str(target), target.stat().st_size))
    # A panel that is gone (renamed, removed) takes its old picture with it.
    kept = {Path(path).name for path, _ in written}
    for old in folder.glob("panel_*.png"):
        if old.name not in kept:
            old.unlink()
    return written


def _write_picture(source, geometry, target):
    # An 8-bit palette keeps a flat-coloured panel far below 100 KB; the
    # anti-aliased text survives 256 colours well.
    subprocess.run(["convert", str(source), "-crop", geometry, "+repage", "-strip", "-colors", "256",
                    f"PNG8:{target}"], check=True, capture_output=True)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--screenshots", help="folder for the screenshots (default: $ANIMTOOLS_SCREENSHOTS or a temporary one)")
    parser.add_argument("--pictures", help="also write cropped, small panel pictures here")
    parser.add_argument("--blender", help="the Blender executable (default: see find_blender)")
    if argv is None:
        argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    arguments = parser.parse_args(argv)
    try:
        results = run(arguments.screenshots, arguments.blender)
    except Unavailable as missing:
        print(f"gui: cannot run here, missing {missing}", file=sys.stderr)
        return 2
    problems = failures(results)
    for problem in problems:
        print(f"FAILED {problem}", file=sys.stderr)
    print(f"gui: {summary(results)}; screenshots in {results['screenshot_folder']}")
    if arguments.pictures and not problems:
        for path, size in make_pictures(results, arguments.pictures):
            print(f"picture {path}: {size / 1024:.0f} KB")
    return 1 if problems else 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    sys.exit(code)
