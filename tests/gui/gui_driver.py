"""Inside Blender with a window: show every AnimTools panel and use the main tools as an artist does.

Started by ``gui_harness.py`` (``blender --factory-startup --python
tests/gui/gui_driver.py -- --run DIR --screen WxH``), never on its own.  The
plan is a list of steps, each a generator that yields what it waits for: a
few redraws, a panel drawn, a screenshot taken by the harness, pointer or
key input sent by the harness.  A timer advances the plan, so Blender draws
the window between steps exactly as it does for a user.

What a user clicks in Blender's own UI is clicked for real (the harness
sends the pointer and key events): a sidebar panel's header to open it, a
key in the Graph Editor, a slider to type a value, a menu item.  An
AnimTools button is pressed the way Blender runs one: its operator invoked
(``'INVOKE_DEFAULT'``) in the real editor's sidebar, with the properties the
panel gives the button.  Blender tells Python nothing about where it drew a
panel, so where a click must land is read from a screenshot (see "Reading
the screen").

Results go to ``<run>/results.json``: every panel (drawn or not, its
screenshot and where in it the panel is) and every workflow with the checks
that failed.
"""

import argparse
import csv
import importlib
import json
import math
import os
import struct
import sys
import time
import traceback
from pathlib import Path

import blf
import bpy
import numpy as np
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Matrix, Vector

CHECKOUT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(CHECKOUT / "scripts"))
import blender_session  # noqa: E402

#: Timer period of the plan.
TICK = 0.05
#: How long a panel may take to draw once it is on show.
DRAW_TIMEOUT = 8.0
#: How long the harness may take to answer a picture or an input request.
ANSWER_TIMEOUT = 60.0


def _arguments():
    parser = argparse.ArgumentParser()
    parser.add_argument("--run", required=True)
    parser.add_argument("--screen", default="1920x1080")
    return parser.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])


ARGUMENTS = _arguments()
RUN = Path(ARGUMENTS.run)
SCREEN_WIDTH, SCREEN_HEIGHT = (int(part) for part in ARGUMENTS.screen.split("x"))

RESULTS = {"panels": [], "workflows": [], "driver_errors": [], "notes": [], "log": [], "step_seconds": {}}
#: Panel id -> sequence number of its latest complete draw (see _probe).
DRAWS = {}
#: Panels whose next draw _probe keeps as Blender built it, and what it kept (see drawn_layout).
LAYOUT_WANTED, LAYOUTS = set(), {}
_sequence = [0]


# --- what the plan waits for ----------------------------------------------------------------------

class Wait:
    """Something a step waits for; ``done()`` is polled on every tick."""

    def start(self):
        pass

    def done(self):
        return True


class Redraws(Wait):
    """A few ticks after every area was tagged for redraw."""

    def __init__(self, ticks=3):
        self.ticks = ticks

    def start(self):
        redraw_all()

    def done(self):
        self.ticks -= 1
        return self.ticks <= 0


class Until(Wait):
    """Until ``condition()`` holds or ``timeout`` seconds pass (then ``timed_out``)."""

    def __init__(self, condition, timeout=DRAW_TIMEOUT):
        self.condition, self.timeout, self.timed_out = condition, timeout, False
        self.after = _sequence[0]

    def start(self):
        self.deadline = time.monotonic() + self.timeout
        self.next_redraw = 0.0

    def done(self):
        if self.condition():
            return True
        now = time.monotonic()
        if now > self.deadline:
            self.timed_out = True
            return True
        if now > self.next_redraw:
            # Not on every tick: each redraw of the window costs a software renderer real time.
            redraw_all()
            self.next_redraw = now + 0.4
        return False


class Drawn(Until):
    """Until each of ``panel_ids`` has drawn completely after this wait was made."""

    def __init__(self, panel_ids, timeout=DRAW_TIMEOUT):
        panel_ids = list(panel_ids)
        super().__init__(lambda: all(DRAWS.get(i, -1) > self.after for i in panel_ids), timeout)


class _Request(Wait):
    """A file the harness answers; done when its answer exists."""

    prefix, answer = "", ""

    def __init__(self, name, **content):
        self.name, self.content = name, {"name": name, **content}

    def start(self):
        temporary = RUN / f".{self.prefix}{self.name}.json"
        temporary.write_text(json.dumps(self.content))
        temporary.rename(RUN / f"{self.prefix}{self.name}.json")
        self.deadline = time.monotonic() + ANSWER_TIMEOUT

    def done(self):
        if (RUN / f"{self.answer}{self.name}").exists():
            return True
        if time.monotonic() > self.deadline:
            raise TimeoutError(f"the harness did not answer {self.prefix}{self.name}")
        return False


class Picture(_Request):
    """A screenshot of the whole screen, taken by the harness from outside Blender.

    "panel" and "workflow" pictures go to the screenshot folder; "probe"
    pictures, which only the driver reads, stay in the run folder.
    """

    prefix, answer = "ready_", "shot_"
    taken = set()

    def __init__(self, name, kind, crop=None, **content):
        # Each request needs a name of its own: the answer file says it was served.
        unique, count = name, 1
        while (kind, unique) in Picture.taken:
            count += 1
            unique = f"{name}_{count}"
        Picture.taken.add((kind, unique))
        super().__init__(unique, kind=kind, file=f"{kind}_{unique}.png", crop=crop, rest=rest_point(),
                         scratch=kind == "probe", **content)

    @property
    def path(self):
        return Path((RUN / f"{self.answer}{self.name}").read_text())


class Input(_Request):
    """Pointer and key events sent by the harness: ["click", x, y], ["ctrl_click", x, y], ["move", x, y],
    ["key", "Down"], ["type", "1"] (screen pixels, origin top-left)."""

    prefix, answer = "input_", "done_"
    count = [0]

    def __init__(self, *actions):
        Input.count[0] += 1
        super().__init__(str(Input.count[0]), actions=[list(action) for action in actions], rest=rest_point())


# --- the window, its editors and their sidebars ----------------------------------------------------

def main_window():
    return bpy.context.window_manager.windows[0]


def region(area, kind):
    return next((r for r in area.regions if r.type == kind), None)


def editor(space_type):
    """The main window's biggest area, showing ``space_type`` (switched to it when needed)."""
    areas = sorted(main_window().screen.areas, key=lambda a: a.width * a.height, reverse=True)
    for area in areas:
        if area.type == space_type:
            return area
    area = areas[0]
    area.type = space_type
    return area


def redraw_all():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            area.tag_redraw()


def rest_point():
    """A screen point where the pointer touches nothing: left in the biggest editor's main region."""
    window = main_window()
    areas = sorted(window.screen.areas, key=lambda a: a.width * a.height, reverse=True)
    main = region(areas[0], 'WINDOW') or areas[0]
    return screen_point(window, main.x + main.width * 0.2, main.y + main.height * 0.3)


def screen_point(window, x, y):
    """Screen pixel (origin top-left) of window pixel (x, y) (origin bottom-left)."""
    return int(window.x + x), int(SCREEN_HEIGHT - (window.y + y))


def screen_rect(window, item):
    """[x, top, width, height] on the screen of a window, area or region."""
    x, y = (0, 0) if item == window else (item.x, item.y)
    return [int(window.x + x), int(SCREEN_HEIGHT - (window.y + y + item.height)), int(item.width), int(item.height)]


def sidebar_crop(space):
    return screen_rect(main_window(), region(editor(space), 'UI'))


def override(area, region_type='UI', window=None):
    window = window or main_window()
    return bpy.context.temp_override(window=window, screen=window.screen, area=area,
                                     region=region(area, region_type))


def press(area, operator, region_type='UI', **properties):
    """Run a button's operator as Blender does for a click: invoked, in the editor's sidebar.

    Returns (result set, message): the message of an error report, which a
    call from Python receives as a RuntimeError.
    """
    group, name = operator.split(".")
    function = getattr(getattr(bpy.ops, group), name)
    # A panel gives a button the name of the object in a pointer field ("" for none).
    properties = {key: (value.name if isinstance(value, bpy.types.ID) else "" if value is None else value)
                  for key, value in properties.items()}
    with override(area, region_type):
        try:
            return function('INVOKE_DEFAULT', **properties), ""
        except RuntimeError as error:
            return {'CANCELLED'}, str(error).strip()


def show_sidebar_tab(space_type, category):
    """Open the editor's sidebar and pick the tab, as a click on the tab does."""
    area = editor(space_type)
    area.spaces.active.show_region_ui = True

    def sidebar():
        return region(editor(space_type), 'UI')

    # The tabs are made by the sidebar's first draw; until then the category is read-only.
    wait = Until(lambda: sidebar().width > 1 and not sidebar().is_property_readonly("active_panel_category"))
    yield wait
    if wait.timed_out:
        raise RuntimeError(f"the {space_type} sidebar did not open")
    sidebar().active_panel_category = category
    yield Redraws()
    if sidebar().active_panel_category != category:
        raise RuntimeError(f"the {space_type} sidebar shows {sidebar().active_panel_category}, not {category}")


def fresh_scene():
    """The factory scene (cube, camera, light) with the add-on still enabled; the 3D Viewport in front."""
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    yield Redraws()
    select_only(bpy.data.objects["Cube"])


def select_only(*objects):
    for ob in bpy.context.view_layer.objects:
        ob.select_set(ob in objects)
    if objects:
        bpy.context.view_layer.objects.active = objects[0]


# --- the add-on under test ---------------------------------------------------------------------------

class AddOn:
    package = None

    @classmethod
    def module(cls, path=""):
        return importlib.import_module(f"{cls.package}.{path}" if path else cls.package)

    @classmethod
    def preferences(cls):
        return bpy.context.preferences.addons[cls.package].preferences

    @classmethod
    def output_collection(cls):
        return bpy.data.collections.get(cls.preferences().collection_name.strip() or "AnimTools")


def _probe(self, context):
    """Appended to every AnimTools panel's draw: runs only when the panel's own draw finished without error."""
    _sequence[0] += 1
    DRAWS[type(self).bl_idname] = _sequence[0]
    if type(self).bl_idname in LAYOUT_WANTED:
        LAYOUTS[type(self).bl_idname] = {"tree": self.layout.introspect(), "width": context.region.width}


def animtools_classes():
    """Every registered panel class of the add-on, by bl_idname."""
    found, pending = {}, list(bpy.types.Panel.__subclasses__())
    while pending:
        cls = pending.pop()
        pending.extend(cls.__subclasses__())
        if cls.__module__.startswith(AddOn.package + ".") and getattr(cls, "is_registered", False):
            found[cls.bl_idname] = cls
    return found


def animtools_panels():
    """Every AnimTools panel: id, label, space, region, sidebar tab, parent and nesting level."""
    by_id = animtools_classes()

    def ancestors(cls):
        chain = []
        while getattr(cls, "bl_parent_id", "") in by_id:
            cls = by_id[cls.bl_parent_id]
            chain.append(cls)
        return chain

    panels = []
    for cls in by_id.values():
        chain = ancestors(cls)
        top = chain[-1] if chain else cls
        panels.append({"id": cls.bl_idname, "label": cls.bl_label, "space": cls.bl_space_type,
                       "region": cls.bl_region_type, "category": getattr(top, "bl_category", ""),
                       "parent": getattr(cls, "bl_parent_id", ""), "level": len(chain)})
    return panels


def tab_of(panel_id):
    """(space, tab) of an AnimTools panel, and the panels of that tab."""
    panels = animtools_panels()
    panel = next(p for p in panels if p["id"] == panel_id)
    members = [p for p in panels if (p["space"], p["category"]) == (panel["space"], panel["category"])]
    return panel, members


def panel_with(space, word):
    """The id of the AnimTools panel of ``space`` whose id holds ``word``, the shortest such (panels
    may be reorganised: "kinematics" finds the Kinematics panel, not its sub-panels)."""
    found = [p["id"] for p in animtools_panels() if p["space"] == space and word in p["id"].lower()]
    return min(found, key=len, default=None)


# --- reading the screen --------------------------------------------------------------------------
#
# With the factory theme a sidebar is a flat background with each top-level
# panel a flat-coloured box on it; every header has a disclosure triangle
# at a fixed distance from the sidebar's left edge, further in per level of
# nesting, with nothing bright to its left.

#: Pixels into the sidebar of the column that tells the boxes from the background.
PANEL_COLUMN = 8
#: A header's disclosure triangle: the columns it may take (from, to) and the empty gap before
#: its label (up to), for a top-level panel and for a sub-panel at any depth.
TOP_TRIANGLE, SUB_TRIANGLE = (14, 27, 30), (28, 40, 43)
HEADER_HEIGHT = 26


def scaled(pixels):
    return round(pixels * bpy.context.preferences.system.ui_scale)


def screenshot_pixels(path):
    """(height, width, 3) uint8 RGB of a PNG, top row first."""
    image = bpy.data.images.load(str(path), check_existing=False)
    try:
        width, height = image.size
        buffer = np.empty(width * height * 4, dtype=np.float32)
        image.pixels.foreach_get(buffer)
    finally:
        bpy.data.images.remove(image)
    return np.rint(buffer.reshape(height, width, 4)[::-1, :, :3] * 255).astype(np.uint8)


def runs(values):
    """(start, length, value) of each run of equal entries of a 1-d array."""
    if not len(values):
        return []
    change = np.flatnonzero(values[1:] != values[:-1]) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(values)]])
    return [(int(a), int(b - a), values[a]) for a, b in zip(starts, ends)]


def bright(pixels):
    return pixels.min(axis=-1) > 150


def panel_boxes(pixels, crop):
    """(screen top, height) of each top-level panel's box in a sidebar, top to bottom."""
    x, top, width, height = crop
    column = pixels[top:top + height, x + scaled(PANEL_COLUMN)]
    inside = np.any(column != column[0], axis=1)
    return [(top + start, length) for start, length, value in runs(inside) if value and length > scaled(4)]


def headers(pixels, crop, level, rows=None, on=None):
    """Screen y of each header of a top-level panel (``level`` 0) or of a sub-panel (1 and deeper)
    in the sidebar, within ``rows`` (top, height), top down.

    A header is found by its disclosure triangle: a small bright mark in its
    columns, nothing bright left of it and a gap before its label.  With
    ``on``, only headers whose background (at the box column) is one of
    those colours count: a sub-panel's header stands on its parent's body.
    """
    x, top, width, height = crop
    if rows is not None:
        top, height = rows[0], max(rows[1], 0)
    start, end, gap = TOP_TRIANGLE if level == 0 else SUB_TRIANGLE
    band = pixels[top:top + height]
    mark = bright(band[:, x + scaled(start):x + scaled(end)]).any(axis=1)
    before = bright(band[:, x + scaled(PANEL_COLUMN) + 2:x + scaled(start)]).any(axis=1)
    after = bright(band[:, x + scaled(end):x + scaled(gap)]).any(axis=1)
    found = []
    for first, length, value in runs(mark):
        rows_of_mark = slice(first, first + length)
        if not value or not scaled(4) <= length <= scaled(12) or before[rows_of_mark].any() or after[rows_of_mark].any():
            continue
        y = first + length // 2
        if on is None or tuple(int(v) for v in band[y, x + scaled(PANEL_COLUMN)]) in on:
            found.append(top + y)
    return found


def box_width(pixels, crop, box_top):
    """How far from the sidebar's left edge a top-level panel's box reaches (the tabs stand right of it)."""
    x, top, width, height = crop
    row = pixels[box_top + scaled(3), x:x + width]
    background = pixels[box_top - 1, x]
    outside = np.all(row == background, axis=1)
    gaps = [start for start, length, value in runs(outside) if value and start > scaled(PANEL_COLUMN)]
    return gaps[0] + scaled(3) if gaps else width


def colour_at(pixels, crop, y):
    """The colour of the box column at screen row ``y``."""
    return tuple(int(v) for v in pixels[y, crop[0] + scaled(PANEL_COLUMN)])


def first_slider(pixels, crop):
    """Screen point inside the topmost number slider (its blue fill) of a sidebar, or None."""
    x, top, width, height = crop
    # The tabs at the sidebar's right edge are left out.
    area = pixels[top:top + height, x:x + width - scaled(30)].astype(int)
    blue = (area[:, :, 2] > 150) & (area[:, :, 2] - area[:, :, 0] > 50)
    lines = np.flatnonzero(blue.sum(axis=1) >= 4)
    if not len(lines):
        return None
    first = last = lines[0]
    while last + 1 < len(blue) and blue[last + 1].sum() >= 4:
        last += 1
    columns = np.flatnonzero(blue[first:last + 1].any(axis=0))
    return int(x + columns[0] + 6), int(top + (first + last) // 2)


def probe(space, name):
    """A screenshot for the driver's own eyes: the pixels."""
    shot = Picture(name, "probe", crop=sidebar_crop(space))
    yield shot
    return screenshot_pixels(shot.path)


# --- panels: open, photograph, close ------------------------------------------------------------

#: The object a panel is shown with (the panels show what the active object allows).
PANEL_SUBJECTS = {"kinematics": "Puma 560"}


def showcase_scene():
    """A scene that fills every panel: TCB keys, a measured mesh, a Puma arm."""
    yield from fresh_scene()
    view = editor('VIEW_3D')
    key_cube(bpy.data.objects["Cube"])
    for operator, properties in (("animtools.tcb_interpolate", {}), ("animtools.mass_properties", {}),
                                 ("animtools.dh_build_armature", {"source": 'PUMA560'})):
        select_only(bpy.data.objects["Cube"])
        result, message = press(view, operator, **properties)
        if result != {'FINISHED'}:
            RESULTS["notes"].append(f"showcase: {operator} did not finish: {message or result}")
    select_only(bpy.data.objects["Cube"])
    yield Redraws()


def panel_subject(panel):
    for word, name in PANEL_SUBJECTS.items():
        if word in panel["id"].lower() and name in bpy.data.objects:
            return bpy.data.objects[name]
    return bpy.data.objects.get("Cube")


def drawn_since(panels, after):
    return [p["id"] for p in panels if DRAWS.get(p["id"], -1) > after]


def children_of(members, panel_id):
    return [p for p in members if p["parent"] == panel_id]


def descendants_of(members, panel_id):
    found = children_of(members, panel_id)
    for child in list(found):
        found += descendants_of(members, child["id"])
    return found


class Sidebar:
    """One editor's sidebar on one tab: where its panels' headers are, and clicks on them."""

    def __init__(self, space, members):
        self.space, self.members = space, members
        # Header rows found so far: panel id -> screen y of its header.
        self.header = {}

    def box_index(self, panel_id):
        top = panel_id
        parents = {p["id"]: p["parent"] for p in self.members}
        while parents.get(top):
            top = parents[top]
        order = sorted((p for p in self.members if not p["parent"]), key=lambda p: DRAWS.get(p["id"], 1e9))
        return [p["id"] for p in order].index(top)

    def scope(self, pixels, panel_id):
        """Rows of a panel below its header, within its box."""
        crop = sidebar_crop(self.space)
        boxes = panel_boxes(pixels, crop)
        index = self.box_index(panel_id)
        if index >= len(boxes):
            raise RuntimeError(f"{len(boxes)} panel boxes seen in the {self.space} sidebar; "
                               f"{panel_id} belongs in number {index + 1}")
        box_top, box_height = boxes[index]
        start = self.header.get(panel_id, box_top) + scaled(HEADER_HEIGHT) // 2
        return start, box_top + box_height - start

    def body_colour(self, pixels, panel_id):
        """The colour a panel's sub-panel headers stand on: its body's, just under its header."""
        crop = sidebar_crop(self.space)
        return colour_at(pixels, crop, self.header[panel_id] + scaled(HEADER_HEIGHT) // 2 + scaled(3))

    def top_header(self, pixels, panel_id):
        crop = sidebar_crop(self.space)
        boxes = panel_boxes(pixels, crop)
        index = self.box_index(panel_id)
        found = headers(pixels, crop, 0, boxes[index]) if index < len(boxes) else []
        if not found:
            raise RuntimeError(f"no header of {panel_id} found in the {self.space} sidebar")
        self.header[panel_id] = found[0]
        return found[0]

    def click(self, y, ctrl=False):
        # On the header's label: left of the drag handle, right of the triangle.
        x = sidebar_crop(self.space)[0] + scaled(90)
        yield Input(["ctrl_click" if ctrl else "click", x, y])
        yield Redraws()

    def collapse(self, panel_id):
        """Close every sub-panel of a top-level panel: Ctrl-click on its header, as a user does.

        Ctrl-click on an open panel sets all its sub-panels (and theirs) to
        the opposite of its first sub-panel's state: one or two clicks.  A
        click Blender took without the Ctrl closed the panel instead: a plain
        click opens it again.
        """
        children = descendants_of(self.members, panel_id)
        if not children:
            return
        for attempt in range(5):
            wait = Until(lambda: False, timeout=1.2)
            yield wait
            parent_open = DRAWS.get(panel_id, -1) > wait.after
            if parent_open and not drawn_since(children, wait.after):
                return
            pixels = yield from probe(self.space, f"collapse_{panel_id}")
            yield from self.click(self.top_header(pixels, panel_id), ctrl=parent_open)
        raise RuntimeError(f"the sub-panels of {panel_id} would not close")

    def open(self, panel_id):
        """Open the closed sub-panel ``panel_id`` (its parent open): click the headers under the
        parent until it draws, closing again any other sub-panel opened on the way."""
        panel = next(p for p in self.members if p["id"] == panel_id)
        siblings = children_of(self.members, panel["parent"])
        pixels = yield from probe(self.space, f"open_{panel_id}")
        crop = sidebar_crop(self.space)
        if not next(p for p in self.members if p["id"] == panel["parent"])["parent"]:
            self.top_header(pixels, panel["parent"])
        on = {self.body_colour(pixels, panel["parent"])} if panel["parent"] in self.header else None
        found = headers(pixels, crop, panel["level"], self.scope(pixels, panel["parent"]), on)
        # Its place among its siblings' headers, as the panel step saw it, is tried first.
        hint = HEADER_PLACES.get(panel_id)
        if hint is not None and hint < len(found):
            found.insert(0, found.pop(hint))
        for y in found:
            wait = Until(lambda: bool(drawn_since(siblings, wait.after)), timeout=2.5)
            yield from self.click(y)
            yield wait
            opened = drawn_since(siblings, wait.after)
            if panel_id in opened:
                self.header[panel_id] = y
                return True
            if opened:
                yield from self.click(y)
        return False

    def shut(self, panel_id):
        yield from self.click(self.header[panel_id])


#: Panel id -> the place of its header among its siblings' (0: first), as the panel step found them.
HEADER_PLACES = {}


def panels_step():
    panels = animtools_panels()
    RESULTS["panels"] = panels
    if not panels:
        raise RuntimeError("the add-on registered no panels")
    yield from showcase_scene()
    tabs = list(dict.fromkeys((p["space"], p["category"]) for p in panels))
    for space, category in tabs:
        members = [p for p in panels if (p["space"], p["category"]) == (space, category)]
        if any(p["region"] != 'UI' for p in members):
            for panel in members:
                panel["reason"] = f"region {panel['region']} is not a sidebar; this driver shows sidebars"
            continue
        yield from show_sidebar_tab(space, category)
        if space == 'GRAPH_EDITOR':
            yield from select_graph_key(bpy.data.objects["Cube"], 20)
        sidebar = Sidebar(space, members)
        tops = [p for p in members if not p["parent"]]
        wait = Drawn([p["id"] for p in tops])
        yield wait
        # Blender makes a panel when its poll first passes; with each subject active once, the
        # collapse below closes every panel, those shown for an armature included.
        for name in dict.fromkeys([*PANEL_SUBJECTS.values(), "Cube"]):
            if name in bpy.data.objects:
                select_only(bpy.data.objects[name])
                yield Until(lambda: False, timeout=0.8)
        for parent in sorted(tops, key=lambda p: DRAWS.get(p["id"], 1e9)):
            if DRAWS.get(parent["id"], -1) <= wait.after:
                parent["reason"] = "never drawn (closed, or a poll that failed; see python_errors)"
                continue
            parent["drawn"] = True
            yield from sidebar.collapse(parent["id"])
            pixels = yield from probe(space, f"top_{parent['id']}")
            sidebar.top_header(pixels, parent["id"])
            yield from photograph(sidebar, parent)
            yield from each_child(sidebar, parent)
    for panel in panels:
        panel.setdefault("drawn", False)
        if not panel["drawn"]:
            panel.setdefault("reason", "its header was not found or did not open it (a poll that failed?)")
    editor('VIEW_3D')
    yield from preferences_step()


def each_child(sidebar, parent):
    """Open each sub-panel of ``parent`` in turn (a click on its header), photograph it, close it."""
    children = children_of(sidebar.members, parent["id"])
    if not children:
        return
    pixels = yield from probe(sidebar.space, f"children_{parent['id']}")
    crop = sidebar_crop(sidebar.space)
    rows = headers(pixels, crop, parent["level"] + 1, sidebar.scope(pixels, parent["id"]),
                   {sidebar.body_colour(pixels, parent["id"])})
    seen = set()
    for place, y in enumerate(rows):
        # A click opens a closed sub-panel; one that was open (it appeared after the collapse,
        # when its poll first passed) closes, and a second click opens it.
        showing = seen
        for attempt in range(2):
            wait = Until(lambda: bool(set(drawn_since(children, wait.after)) - showing), timeout=2.5)
            yield from sidebar.click(y)
            yield wait
            new = [i for i in drawn_since(children, wait.after) if i not in showing]
            RESULTS["log"].append(f"click {y} under {parent['id']}: showing {sorted(showing)}, then {new}")
            if new:
                break
        if not new:
            RESULTS["notes"].append(f"{sidebar.space}: the header at y {y} under {parent['id']} opened nothing")
            continue
        child = next(p for p in children if p["id"] == new[0])
        seen.add(child["id"])
        HEADER_PLACES[child["id"]] = place
        sidebar.header[child["id"]] = y
        subject = panel_subject(child)
        if subject is not None and bpy.context.view_layer.objects.active != subject:
            select_only(subject)
        drawn = Drawn([child["id"]])
        yield drawn
        child["drawn"] = not drawn.timed_out
        # Its own sub-panels were closed with the rest; it is shown as it opens.
        yield from photograph(sidebar, child)
        yield from each_child(sidebar, child)
        # Back to what the parent was shown with: its sub-panels' headers stay where they were.
        select_only(panel_subject(parent))
        yield from sidebar.shut(child["id"])


def photograph(sidebar, panel):
    """The panel's screenshot and its picture crop: from its header down to the next header at its
    level or above, or its box's end."""
    yield Redraws()
    crop = sidebar_crop(sidebar.space)
    shot = Picture(panel["id"], "panel", crop=crop, id=panel["id"])
    yield shot
    panel["screenshot"] = shot.content["file"]
    pixels = screenshot_pixels(shot.path)
    boxes = panel_boxes(pixels, crop)
    index = sidebar.box_index(panel["id"])
    if index >= len(boxes):
        panel["picture_crop"] = crop
        RESULTS["notes"].append(f"{panel['id']}: its box was not found in the pixels; its picture is the sidebar")
        return
    box_top, box_height = boxes[index]
    width = box_width(pixels, crop, box_top)
    if not panel["parent"]:
        panel["picture_crop"] = [crop[0], box_top, width, box_height]
        return
    half = scaled(HEADER_HEIGHT) // 2
    start = sidebar.header[panel["id"]] - half
    below = (start + 2 * half, box_top + box_height - start - 2 * half)
    # The next header of a sibling or of an ancestor's sibling ends it: they stand on the bodies above it.
    ancestors, node = [], panel
    while node["parent"]:
        node = next(p for p in sidebar.members if p["id"] == node["parent"])
        ancestors.append(node["id"])
    on = {sidebar.body_colour(pixels, ancestor) for ancestor in ancestors}
    following = headers(pixels, crop, panel["level"], below, on)
    end = min(following) - half if following else box_top + box_height
    panel["picture_crop"] = [crop[0], start, width, end - start]
    panel["bottom_visible"] = end < crop[1] + crop[3]


def show_panel(panel_id):
    """Open a panel and everything above it (for a workflow's screenshot); False when it would not open."""
    if panel_id is None:
        return False
    panel, members = tab_of(panel_id)
    yield from show_sidebar_tab(panel["space"], panel["category"])
    sidebar = Sidebar(panel["space"], members)
    chain = [panel]
    while chain[-1]["parent"]:
        chain.append(next(p for p in members if p["id"] == chain[-1]["parent"]))
    for node in reversed(chain[:-1]):
        wait = Drawn([node["id"]], timeout=1.5)
        yield wait
        if wait.timed_out:
            if not (yield from sidebar.open(node["id"])):
                return False
    return True


def preferences_step():
    """The add-on's preferences, expanded in Edit > Preferences > Add-ons."""
    record = {"id": "preferences", "label": "Preferences", "space": 'PREFERENCES', "region": 'WINDOW',
              "category": "", "parent": "", "level": 0}
    RESULTS["panels"].append(record)
    preferences_class = type(AddOn.preferences())
    drawn = []
    original = preferences_class.draw

    def draw(self, context):
        original(self, context)
        drawn.append(True)

    # The Add-ons section calls the class's draw by name each time, so this
    # wrapper sees every complete draw (Blender prints an error's traceback).
    preferences_class.draw = draw
    try:
        bpy.context.window_manager.addon_search = "AnimTools"
        # Blender opens the window around the pointer: from the middle of the screen it is all on it.
        yield Input(["move", SCREEN_WIDTH // 2, SCREEN_HEIGHT // 2])
        with bpy.context.temp_override(window=main_window()):
            bpy.ops.screen.userpref_show(section='ADDONS')
        bpy.ops.preferences.addon_expand(module=AddOn.package)
        wait = Until(lambda: bool(drawn))
        yield wait
        record["drawn"] = not wait.timed_out
        if wait.timed_out:
            record["reason"] = "the add-on's preferences never drew"
        window = bpy.context.window_manager.windows[-1]
        if window != main_window():
            yield Redraws()
            crop = screen_rect(window, window)
            yield Picture("preferences", "panel", crop=crop, id="preferences")
            record["screenshot"] = "panel_preferences.png"
            record["picture_crop"] = crop
            with bpy.context.temp_override(window=window):
                bpy.ops.wm.window_close()
            yield Redraws()
    finally:
        preferences_class.draw = original


# --- workflows ---------------------------------------------------------------------------------------

class Workflow:
    """One workflow's outcome: the checks that failed and what was seen."""

    def __init__(self, name):
        self.record = {"name": name, "checks": 0, "failures": [], "notes": [], "screenshots": []}
        RESULTS["workflows"].append(self.record)

    def check(self, ok, message):
        self.record["checks"] += 1
        if not ok:
            self.record["failures"].append(message)
        return bool(ok)

    def note(self, message):
        self.record["notes"].append(message)

    def picture(self, name):
        self.record["screenshots"].append(f"workflow_{name}.png")
        return Picture(name, "workflow")

    def pressed(self, result, message, operator):
        """Check that a button finished; False (with its message) when it did not."""
        return self.check(result == {'FINISHED'}, f"{operator} did not finish: {message or result}")

    def show(self, word, space='VIEW_3D'):
        """Open the panel whose id holds ``word``, so the workflow's screenshot shows it."""
        panel_id = panel_with(space, word)
        if not (yield from show_panel(panel_id)):
            self.note(f"could not open the {word} panel for the screenshot")


def close(a, b, tolerance):
    return all(abs(x - y) <= tolerance for x, y in zip(a, b))


def in_output_collection(flow, name):
    """Check that ``name`` exists and is in the Output Collection, itself in the scene; the object or None."""
    ob = bpy.data.objects.get(name)
    if not flow.check(ob is not None, f"no object named {name} (objects: {', '.join(sorted(bpy.data.objects.keys()))})"):
        return None
    collection = AddOn.output_collection()
    wanted = AddOn.preferences().collection_name
    flow.check(collection is not None and ob.name in collection.objects,
               f"{name} is in {', '.join(c.name for c in ob.users_collection)}, not in the Output Collection {wanted}")
    if collection is not None:
        flow.check(collection in bpy.context.scene.collection.children_recursive,
                   f"the Output Collection {wanted} is not in the scene")
    return ob


def bounds_step():
    flow = Workflow("bounds")
    yield from fresh_scene()
    yield from flow.show("bounds")
    view = editor('VIEW_3D')
    buttons = [("animtools.convex_hull", {}, "Cube_hull"), ("animtools.bounding_sphere", {}, "Cube_sphere"),
               ("animtools.bounding_box", {}, "Cube_box"), ("animtools.bounding_slabs", {}, "Cube_kdop26"),
               ("animtools.convex_hull", {"prefix": "UCX_"}, "UCX_Cube_00"),
               ("animtools.bounding_box", {"prefix": "UBX_"}, "UBX_Cube_00"),
               ("animtools.bounding_sphere", {"prefix": "USP_"}, "USP_Cube_00")]
    for operator, properties, expected in buttons:
        select_only(bpy.data.objects["Cube"])
        result, message = press(view, operator, **properties)
        yield Redraws()
        if flow.pressed(result, message, f"{operator} {properties.get('prefix', '')}".strip()):
            ob = in_output_collection(flow, expected)
            if ob is not None:
                check_volume(flow, expected, ob)
    # One hull round two cubes: "Whole Selection" picked in the operator's redo panel.
    other = bpy.data.objects.new("Cube.right", bpy.data.objects["Cube"].data)
    other.location = (3.0, 0.0, 0.0)
    bpy.context.scene.collection.objects.link(other)
    select_only(bpy.data.objects["Cube"], other)
    result, message = press(view, "animtools.convex_hull", group='ALL')
    yield Redraws()
    if flow.pressed(result, message, "animtools.convex_hull group=ALL"):
        hull = in_output_collection(flow, "Selection_hull")
        if hull is not None:
            points = [hull.matrix_world @ v.co for v in hull.data.vertices]
            spans = [(min(p[i] for p in points), max(p[i] for p in points)) for i in range(3)]
            flow.check(len(points) == 8 and close([c for span in spans for c in span], (-1, 4, -1, 1, -1, 1), 1e-5),
                       f"the hull of both cubes has {len(points)} vertices spanning {spans}, not the box -1..4 x -1..1 x -1..1")
    yield flow.picture("bounds")


def check_volume(flow, name, ob):
    """The volume around the default cube (corners at +-1), against its closed form."""
    if name.endswith("_sphere") or name.startswith("USP_"):
        flow.check(ob.type == 'EMPTY' and ob.empty_display_type == 'SPHERE', f"{name} is no sphere empty")
        radius = ob.matrix_world.to_scale()[0] * ob.empty_display_size
        flow.check(abs(radius - math.sqrt(3)) < 1e-5, f"{name} has radius {radius:g}, not sqrt(3)")
        flow.check(ob.matrix_world.translation.length < 1e-6, f"{name} is not centred on the cube")
        return
    if not flow.check(ob.type == 'MESH', f"{name} is a {ob.type}, not a mesh"):
        return
    points = [ob.matrix_world @ v.co for v in ob.data.vertices]
    if name.endswith("_kdop26"):  # the cube is its own 26-DOP
        lows = [min(p[i] for p in points) for i in range(3)]
        highs = [max(p[i] for p in points) for i in range(3)]
        flow.check(close(lows, (-1, -1, -1), 1e-5) and close(highs, (1, 1, 1), 1e-5),
                   f"{name} spans {lows} to {highs}, not the cube")
        return
    corners = {(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)}
    found = {tuple(round(c) for c in p) for p in points}
    exact = all(close(p, [round(c) for c in p], 1e-5) for p in points)
    flow.check(len(points) == 8 and found == corners and exact,
               f"{name} has vertices {[tuple(round(c, 4) for c in p) for p in points]}, not the cube's corners")
    if name.endswith("_hull") or name.startswith("UCX_"):
        flow.check(len(ob.data.polygons) == 6, f"{name} has {len(ob.data.polygons)} faces, not the cube's 6")


TCB_FRAMES = (1, 20, 40, 60)
TCB_VALUES = (0.0, 1.0, 3.0, 6.0)


def key_cube(cube):
    """Keys on location x that rise at every key, so no key has a flat tangent of its own."""
    for frame, value in zip(TCB_FRAMES, TCB_VALUES):
        cube.location.x = value
        cube.keyframe_insert("location", index=0, frame=frame)


def location_curve(ob):
    return AddOn.module("operators.compat").find_fcurve(ob, "location", 0)


def tcb_step():
    flow = Workflow("tcb")
    yield from fresh_scene()
    key_cube(bpy.data.objects["Cube"])
    yield from flow.show("curves")
    result, message = press(editor('VIEW_3D'), "animtools.tcb_interpolate")
    yield Redraws()
    if not flow.pressed(result, message, "animtools.tcb_interpolate"):
        return
    keys = location_curve(bpy.data.objects["Cube"]).keyframe_points
    flow.check([tuple(k.co) for k in keys] == list(zip(map(float, TCB_FRAMES), TCB_VALUES)),
               f"the keys moved: {[tuple(k.co) for k in keys]}")
    flow.check({k.handle_left_type for k in keys} == {'FREE'}, "the TCB keys have no free handles")
    flow.check(abs(keys[1].handle_right[1] - keys[1].co[1]) > 1e-3, "the rising key at frame 20 is flat before any edit")

    # In the Graph Editor: click the key, then type a tension into the sidebar's TCB Keys panel.
    graph = editor('GRAPH_EDITOR')
    yield from show_sidebar_tab('GRAPH_EDITOR', tab_of(graph_panel())[0]["category"])
    yield from select_graph_key(bpy.data.objects["Cube"], 20)
    fcurve = location_curve(bpy.data.objects["Cube"])
    with override(graph):
        flow.check(bpy.context.active_editable_fcurve == fcurve, "clicking the key did not make its F-curve active")
    tcb_solve = AddOn.module("operators.curves.tcb_solve")
    key = tcb_solve.active_key(fcurve, tcb_solve.record_for(fcurve), bpy.context.scene.frame_current)
    if not flow.check(key is not None and key.frame == 20, "the TCB Keys panel has no active key at frame 20"):
        yield flow.picture("tcb_graph_editor")
        return
    # The panel's first slider is Tension: a click starts typing, Return sets the value.
    crop = sidebar_crop('GRAPH_EDITOR')
    slider = first_slider((yield from probe('GRAPH_EDITOR', "tension_slider")), crop)
    if not flow.check(slider is not None, "no slider in the Graph Editor's sidebar"):
        return
    yield Input(["click", *slider], ["key", "ctrl+a"], ["type", "1"], ["key", "Return"])
    yield Redraws(5)
    fcurve = location_curve(bpy.data.objects["Cube"])
    tension = key_tension(fcurve, 20)
    if flow.check(tension is not None, "the key at frame 20 lost its TCB settings"):
        flow.check(tension == 1.0, f"typing 1 into the first slider left the key's tension at {tension:g}")
    point = fcurve.keyframe_points[1]
    # Kochanek-Bartels: tension 1 scales both tangents of the key to zero (Eq. B.88).
    flow.check(abs(point.handle_left[1] - point.co[1]) < 1e-5 and abs(point.handle_right[1] - point.co[1]) < 1e-5,
               f"after tension 1 the key at frame 20 has handles {tuple(point.handle_left)} {tuple(point.handle_right)},"
               " not flat: the curve was not solved again")
    yield Redraws()
    yield flow.picture("tcb_graph_editor")
    editor('VIEW_3D')


def key_tension(fcurve, frame):
    """The stored tension of the TCB key at ``frame`` (None: no such key), however the record keeps it."""
    tcb_solve = AddOn.module("operators.curves.tcb_solve")
    record = tcb_solve.record_for(fcurve)
    key = tcb_solve.active_key(fcurve, record, frame) if record is not None else None
    if key is None or key.frame != frame:
        return None
    if hasattr(key, "tension"):
        return key.tension
    tcb_data = AddOn.module("operators.curves.tcb_data")
    return record[tcb_data.array_name("tension")][key.position]


def graph_panel():
    return next(p["id"] for p in animtools_panels() if p["space"] == 'GRAPH_EDITOR')


def select_graph_key(ob, frame):
    """Click the key of ``ob``'s location x at ``frame`` in the Graph Editor, as a user selects it."""
    select_only(ob)
    graph = editor('GRAPH_EDITOR')
    graph.spaces.active.mode = 'FCURVES'
    bpy.context.scene.frame_current = frame
    yield Redraws()
    with override(graph, 'WINDOW'):
        bpy.ops.graph.view_all()
    yield Redraws()
    key = next(k for k in location_curve(ob).keyframe_points if k.co[0] == frame)
    main = region(editor('GRAPH_EDITOR'), 'WINDOW')
    x, y = main.view2d.view_to_region(key.co[0], key.co[1], clip=False)
    yield Input(["click", *screen_point(main_window(), main.x + x, main.y + y)])
    yield Redraws()


# --- legible at the default sidebar width ---------------------------------------------------------
#
# Blender tells Python nothing about where it put a button, but a layout's
# introspect() gives, during a real draw in the real window, every button
# with the text it shows and the layouts it sits in; blf measures that text
# in the interface font.  Blender cuts text that does not fit ("al…").

#: The interface font's size in points (Blender's default widget style) and the room a button
#: needs around its text, an icon and a small icon button, in unscaled pixels.
WIDGET_POINTS, TEXT_PADDING, ICON_WIDTH = 11, 12, 20
#: A sidebar's width outside a panel's content: the tab column and the panel's margins.
PANEL_OVERHEAD = 47
#: Width a list takes from the panel's content: its buttons column on the right, the scrollbar and
#: the list's frame.
LIST_OVERHEAD = 46
#: Share of a row Blender's split layout gives the label (UI_ITEM_PROP_SEP_DIVIDE).
SPLIT_LABEL_SHARE = 0.4


def text_width(text):
    blf.size(0, WIDGET_POINTS * bpy.context.preferences.system.ui_scale)
    return blf.dimensions(0, text)[0]


def needed_width(button):
    """Pixels a button needs to show its text uncut (an icon button: its icon)."""
    text = button.get("draw_string", "")
    return text_width(text) + scaled(TEXT_PADDING) if text else scaled(ICON_WIDTH)


def layout_buttons(node, ancestors=()):
    """(button, the layouts it sits in, outermost first) of an introspected layout."""
    for item in node if isinstance(node, list) else node.get("items", []):
        if isinstance(item.get("type"), str):
            yield from layout_buttons(item, ancestors + (item,))
        else:
            yield item, ancestors


def is_label(button):
    return "rna" not in button and "operator" not in button and bool(button.get("draw_string"))


def drawn_layout(panel_id):
    """What Blender built for ``panel_id`` in its next draw ({"tree": introspected, "width": of its
    sidebar}); the panel must be on show."""
    LAYOUTS.pop(panel_id, None)
    LAYOUT_WANTED.add(panel_id)
    try:
        wait = Until(lambda: panel_id in LAYOUTS)
        yield wait
    finally:
        LAYOUT_WANTED.discard(panel_id)
    if wait.timed_out:
        raise RuntimeError(f"{panel_id} did not draw")
    return LAYOUTS[panel_id]


def list_rows(list_class, panel_id):
    """The panel's layout in its next draw, and each row its UIList drew then (introspected), by item name."""
    rows, original = {}, list_class.draw_item

    # Every parameter by name: Blender passes a Python draw_item only as many as its code declares.
    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        original(self, context, layout, data, item, icon, active_data, active_property, index, flt_flag)
        rows[item.name] = layout.introspect()

    list_class.draw_item = draw_item  # Blender looks draw_item up on the class at each row
    try:
        drawn = yield from drawn_layout(panel_id)
    finally:
        list_class.draw_item = original
    return drawn, rows


def check_list_rows(flow, rows, width):
    """Each row of a list shows its buttons uncut: every one fits an equal share of the list's width
    (enough whatever the layout, as then all of them fit side by side)."""
    room = width - scaled(PANEL_OVERHEAD) - scaled(LIST_OVERHEAD)
    for name, tree in rows.items():
        buttons = [button for button, _ in layout_buttons(tree)]
        share = room / max(len(buttons), 1)
        cut = [f"'{b.get('draw_string', '')}' needs {needed_width(b):.0f}" for b in buttons if needed_width(b) > share]
        flow.check(not cut, f"the list row of {name} shows {len(buttons)} buttons in about {room:.0f} px "
                            f"({share:.0f} each): {', '.join(cut)}")


def check_labelled_field(flow, tree, width, rna, label, unit, inset=0):
    """The field of ``rna`` ("Struct.prop") sits in a split row beside its label, shows ``unit`` and
    has a tooltip, and label and value fit their columns."""
    content = width - scaled(PANEL_OVERHEAD) - scaled(inset)
    for button, ancestors in layout_buttons(tree):
        if button.get("rna", "").partition("[")[0] != rna:
            continue
        splits = [node for node in ancestors if node["type"] == "LAYOUT_SPLIT"]
        labels = [b for b, _ in layout_buttons(splits[-1]) if is_label(b)] if splits else []
        if not labels:
            continue
        value = button.get("draw_string", "")
        flow.check(labels[0]["draw_string"] == label, f"{rna} is labelled '{labels[0]['draw_string']}', not '{label}'")
        flow.check(unit in value, f"{rna} shows '{value}', without its unit {unit}")
        flow.check(bool(button.get("tip")), f"{rna} has no tooltip")
        flow.check(needed_width(labels[0]) <= SPLIT_LABEL_SHARE * content,
                   f"the label '{label}' needs {needed_width(labels[0]):.0f} of {SPLIT_LABEL_SHARE * content:.0f} px")
        flow.check(needed_width(button) <= (1 - SPLIT_LABEL_SHARE) * content,
                   f"{rna} shows '{value}': {needed_width(button):.0f} of {(1 - SPLIT_LABEL_SHARE) * content:.0f} px")
        return
    flow.check(False, f"no field of {rna} beside a label in the panel")


def dh_table_step(armature):
    """The Puma's DH table at the default sidebar width: each joint's a, alpha, d and theta readable
    and editable, with labels and units."""
    flow = Workflow("dh_table_readable")
    select_only(bpy.data.objects[armature])
    yield from flow.show("kinematics")
    panel = panel_with('VIEW_3D', "kinematics")
    list_class = AddOn.module("panels.kinematics").ANIMTOOLS_UL_dh_joints
    dh = bpy.data.objects[armature].animtools_dh
    for index in range(len(dh.joints)):
        # A click on a row makes it the active joint.
        dh.active_index = index
        drawn, rows = yield from list_rows(list_class, panel)
        if index == 0:
            flow.note(f"sidebar {drawn['width']} px wide at interface scale {bpy.context.preferences.system.ui_scale:g}")
            flow.check(len(rows) >= 4, f"the list drew {len(rows)} rows, not at least 4 of the Puma's 6 joints")
            check_list_rows(flow, rows, drawn["width"])
        row = dh.joints[index]
        joint = "ANIMTOOLS_PG_dh_joint"
        for field, label, unit in (("a", "a", "m"), ("alpha", "alpha", "\u00b0"), ("d", "d", "m"),
                                   ("theta", "theta", "\u00b0")):
            check_labelled_field(flow, drawn["tree"], drawn["width"], f"{joint}.{field}", label, unit, inset=12)
        low, high = ("min_angle", "max_angle") if row.joint_type == 'REVOLUTE' else ("min_distance", "max_distance")
        unit = "\u00b0" if row.joint_type == 'REVOLUTE' else "m"
        for field, label in ((low, "Min"), (high, "Max")):
            check_labelled_field(flow, drawn["tree"], drawn["width"], f"{joint}.{field}", label, unit, inset=12)
    dh.active_index = 0
    yield Redraws()
    yield flow.picture("dh_table")


def puma_step():
    flow = Workflow("puma_preset")
    yield from fresh_scene()
    yield from flow.show("kinematics")
    view = editor('VIEW_3D')
    with override(view):
        bpy.ops.wm.call_menu(name="ANIMTOOLS_MT_dh_new_armature")
    yield Redraws()
    yield flow.picture("puma_menu")
    # The menu opens with its first item under the pointer: down to the Puma's row, then Return.
    presets = list(AddOn.module("animtools.kinematics").PRESETS)
    yield Input(*[["key", "Down"]] * presets.index("puma560"), ["key", "Return"])
    yield Redraws()
    built = [ob.name for ob in bpy.data.objects if ob.type == 'ARMATURE']
    flow.check(built == ["Puma 560"], f"choosing Puma 560 in the menu built {', '.join(built) or 'nothing'}")
    ob = in_output_collection(flow, "Puma 560")
    if ob is None:
        return
    flow.check(ob.type == 'ARMATURE', f"Puma 560 is a {ob.type}")
    flow.check(len(ob.animtools_dh.joints) == 6, f"the Puma's DH table has {len(ob.animtools_dh.joints)} joints, not 6")
    flow.check(len(ob.data.bones) == 7, f"the Puma has {len(ob.data.bones)} bones, not 6 joints and a tool")
    flow.check(bpy.context.view_layer.objects.active == ob, "the new armature is not the active object")
    yield Redraws()
    yield flow.picture("puma_preset")
    yield from dh_table_step(ob.name)
    yield from ik_step(ob.name)


#: A pose of the Puma 560 its tool can reach (joint values in table order, radians).
IK_POSE = (0.4, -0.6, 0.3, 0.2, 0.8, -0.3)


def tool_matrix(armature):
    ob = bpy.data.objects[armature]
    return ob.matrix_world @ ob.pose.bones[ob.animtools_dh.tool_bone].matrix


def ik_step(armature):
    flow = Workflow("ik_to_empty")
    view = editor('VIEW_3D')
    ob = bpy.data.objects[armature]
    # The goal: where the chain's tool frame is at IK_POSE, by the core's forward kinematics.
    chain = AddOn.module("operators.kinematics.dh_data").chain_from_table(ob.animtools_dh)
    goal = bpy.data.objects.new("Goal", None)
    goal.empty_display_type = 'ARROWS'
    bpy.context.scene.collection.objects.link(goal)
    goal.matrix_world = ob.matrix_world @ Matrix([[float(v) for v in row] for row in chain.tool_pose(IK_POSE)])
    # Blender's own pose at IK_POSE, to compare the solution with.
    result, message = press(view, "animtools.dh_set_joints", armature=armature, values=", ".join(map(str, IK_POSE)))
    flow.pressed(result, message, "animtools.dh_set_joints")
    bpy.context.view_layer.update()
    reached = tool_matrix(armature).copy()
    press(view, "animtools.dh_set_joints", armature=armature, values="0, 0, 0, 0, 0, 0")
    bpy.context.view_layer.update()
    select_only(bpy.data.objects[armature])
    yield from flow.show("kinematics_ik")
    dh = bpy.data.objects[armature].animtools_dh
    dh.ik_target = bpy.data.objects["Goal"]  # picked in the panel's Target field
    yield Redraws()
    # The panel's Solve button, with the target and orientation of the table's fields.
    result, message = press(view, "animtools.dh_solve_ik", target=dh.ik_target, orientation=dh.ik_orientation,
                            bake=False)
    yield Redraws()
    if flow.pressed(result, message, "animtools.dh_solve_ik"):
        bpy.context.view_layer.update()
        solved = tool_matrix(armature)
        miss = (solved.translation - reached.translation).length
        flow.check(miss < 1e-4, f"the tool bone is {miss:g} m from where it is at the goal's pose")
        turn = solved.to_quaternion().rotation_difference(reached.to_quaternion()).angle
        flow.check(turn < 1e-3, f"the tool bone is turned {math.degrees(turn):g} degrees from the goal's orientation")
    yield flow.picture("ik_to_empty")


def noise_steps():
    yield from noise_bake("noise_unsaved", saved=False)
    yield from noise_bake("noise_saved", saved=True)


def check_path_field(flow, tree, width, rna):
    """The path field of ``rna`` has a row of its own (no label column beside it) and shows its path uncut."""
    content = width - scaled(PANEL_OVERHEAD)
    found = [(button, ancestors) for button, ancestors in layout_buttons(tree)
             if button.get("rna", "").partition("[")[0] == rna]
    if not flow.check(len(found) == 1, f"{len(found)} fields of {rna} in the panel, not 1"):
        return
    (button, ancestors), = found
    path = button.get("draw_string", "")
    in_split = any(node["type"] == "LAYOUT_SPLIT" for node in ancestors)
    room = (1 - SPLIT_LABEL_SHARE if in_split else 1) * content - scaled(ICON_WIDTH)
    flow.check(not in_split, f"the path '{path}' shares its row with a label column")
    flow.check(needed_width(button) <= room, f"the path '{path}' needs {needed_width(button):.0f} of {room:.0f} px")


def noise_bake(name, saved):
    flow = Workflow(name)
    yield from fresh_scene()
    yield from flow.show("noise")
    if not saved:
        drawn = yield from drawn_layout(panel_with('VIEW_3D', "noise"))
        check_path_field(flow, drawn["tree"], drawn["width"], "ANIMTOOLS_PG_noise_settings.filepath")
    settings = bpy.context.scene.animtools_noise
    settings.frame_start, settings.frame_end = 1, 10  # typed into the panel's Start and End
    folder = RUN / name
    folder.mkdir(exist_ok=True)
    if saved:
        bpy.ops.wm.save_as_mainfile(filepath=str(folder / "noise.blend"))
        yield Redraws()
    operator = "animtools.bake_noise_displacement"
    select_only(bpy.data.objects["Cube"])
    result, message = press(editor('VIEW_3D'), operator, **button_properties(operator, settings))
    yield Redraws()
    cube = bpy.data.objects["Cube"]
    cache = cube.modifiers.get(AddOn.module("operators.noise.displacement").CACHE_MODIFIER)
    if not saved and result != {'FINISHED'}:
        # Refusing is fine in an unsaved file, when the user is told why and nothing changed.
        flow.note(f"refused in an unsaved file: {message}")
        flow.check(bool(message), "the bake was cancelled without a message")
        flow.check(cache is None and cube.data.shape_keys is None, "a refused bake changed the cube")
    elif flow.pressed(result, message, operator):
        if flow.check(cache is not None, "the bake added no Mesh Cache modifier"):
            path = Path(bpy.path.abspath(cache.filepath))
            flow.note(f"cache written to {path}")
            if saved:
                flow.check(path == folder / "noise" / "Cube.pc2", f"the cache is {path}, not beside the .blend")
            check_pc2(flow, path, vertices=len(cube.data.vertices), frames=10)
    yield flow.picture(name)


def button_properties(operator, source):
    """The properties a panel button copies from a settings group: every one both have."""
    group, name = operator.split(".")
    wanted = set(getattr(getattr(bpy.ops, group), name).get_rna_type().properties.keys()) - {"rna_type"}
    return {key: getattr(source, key) for key in source.bl_rna.properties.keys() if key in wanted}


def check_pc2(flow, path, vertices, frames):
    """A PC2 file: 'POINTCACHE2', version 1, the point and sample counts, 12 bytes per point and sample."""
    if not flow.check(path.is_file(), f"no cache file at {path}"):
        return
    data = path.read_bytes()
    signature, version, points, start, rate, samples = struct.unpack("<12siiffi", data[:32])
    flow.check(signature.rstrip(b"\0") == b"POINTCACHE2" and version == 1, f"{path.name} is no PC2 file")
    flow.check((points, samples) == (vertices, frames),
               f"{path.name} holds {points} points x {samples} frames, not {vertices} x {frames}")
    flow.check(len(data) == 32 + 12 * points * samples, f"{path.name} has {len(data)} bytes")


def video_step():
    flow = Workflow("video_preset")
    yield from fresh_scene()
    yield from flow.show("camera")
    result, message = press(editor('VIEW_3D'), "animtools.video_preset", standard='NTSC')
    yield Redraws()
    if flow.pressed(result, message, "animtools.video_preset standard=NTSC"):
        render = bpy.context.scene.render
        # NTSC (Rec. 601): 720 x 486, 30000/1001 frames per second, pixels 10:11.
        flow.check((render.resolution_x, render.resolution_y) == (720, 486),
                   f"NTSC gave {render.resolution_x} x {render.resolution_y}")
        flow.check(render.fps == 30 and abs(render.fps_base - 1.001) < 1e-6,
                   f"NTSC gave {render.fps} / {render.fps_base:g} fps")
        aspect = render.pixel_aspect_x / render.pixel_aspect_y
        flow.check(abs(aspect - 10 / 11) < 1e-6, f"NTSC pixels are {aspect:g} wide, not 10/11")
    yield flow.picture("video_preset")


CALIBRATION_POINTS = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, 0, 1), (0, 1, 1), (1, 1, 1.5),
                      (-1, 0.5, 0.5), (0.5, -1, 0.2)]


def calibration_step():
    flow = Workflow("calibration_csv")
    yield from fresh_scene()
    yield from flow.show("camera")
    scene = bpy.context.scene
    reference = bpy.data.objects["Camera"]
    rows = []
    for index, point in enumerate(CALIBRATION_POINTS):
        empty = bpy.data.objects.new(f"Marker {index}", None)
        empty.location = point
        scene.collection.objects.link(empty)
        # Where the factory camera sees the marker: pixels from the top-left corner, y down.
        u, v, _ = world_to_camera_view(scene, reference, Vector(point))
        rows.append((empty.name, u * scene.render.resolution_x, (1 - v) * scene.render.resolution_y))
    path = RUN / "calibration.csv"
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["object", "pixel_x", "pixel_y"])
        writer.writerows((name, f"{x:.6f}", f"{y:.6f}") for name, x, y in rows)
    scene.animtools_calibration_csv = str(path)  # the panel's CSV File field
    yield Redraws()
    result, message = press(editor('VIEW_3D'), "animtools.calibrate_camera", filepath=scene.animtools_calibration_csv,
                            camera=scene.animtools_calibration_camera,
                            use_ransac=scene.animtools_calibration_use_ransac,
                            ransac_threshold=scene.animtools_calibration_ransac_threshold)
    yield Redraws()
    if flow.pressed(result, message, "animtools.calibrate_camera"):
        made = [ob for ob in bpy.data.objects if ob.type == 'CAMERA' and ob != reference]
        if flow.check(len(made) == 1, f"calibration made {len(made)} new cameras, not 1"):
            camera = in_output_collection(flow, made[0].name)
            if camera is not None:
                miss = (camera.matrix_world.translation - reference.matrix_world.translation).length
                flow.check(miss < 1e-3, f"the calibrated camera is {miss:g} m from the camera that saw the markers")
                flow.check(abs(camera.data.lens - reference.data.lens) < 1e-2,
                           f"calibrated lens {camera.data.lens:g} mm, the camera's {reference.data.lens:g} mm")
                flow.check(scene.camera == camera, "the calibrated camera is not the scene camera")
    yield flow.picture("calibration_csv")


# --- running the plan ------------------------------------------------------------------------------

def setup_step():
    preferences = bpy.context.preferences
    preferences.view.use_save_prompt = False  # the run ends with quit; its user folder is thrown away
    # Opaque sidebars: panels stand on a flat background, in the pictures and to the pixel reading.
    preferences.system.use_region_overlap = False
    AddOn.package = blender_session.enable_extension(prefer_checkout=True)
    for cls in animtools_classes().values():
        cls.append(_probe)
    RESULTS["package"] = AddOn.package
    RESULTS["blender"] = bpy.app.version_string
    RESULTS["ui_scale"] = preferences.system.ui_scale
    yield Redraws()


PLAN = [("setup", setup_step), ("panels", panels_step), ("bounds", bounds_step), ("tcb", tcb_step),
        ("puma", puma_step), ("noise", noise_steps), ("video", video_step), ("calibration", calibration_step)]
if os.environ.get("ANIMTOOLS_GUI_STEPS"):
    # For work on a step: ANIMTOOLS_GUI_STEPS=tcb,puma (the set-up always runs).
    _chosen = {"setup", *os.environ["ANIMTOOLS_GUI_STEPS"].split(",")}
    PLAN = [(name, step) for name, step in PLAN if name in _chosen]


class Runner:
    def __init__(self, plan):
        self.plan = list(plan)
        self.current = self.waiting = self.name = None
        self.first_workflow = 0
        self.started = time.monotonic()

    def tick(self):
        try:
            (RUN / "progress").touch()
            if self.waiting is None or self.waiting.done():
                self.advance()
        except Exception:  # noqa: BLE001 - recorded as the step's failure (not swallowed); the plan goes on
            self.fail(traceback.format_exc())
        if self.current is None and not self.plan:
            self.finish()
            return None
        return TICK

    def advance(self):
        while True:
            if self.current is None:
                if not self.plan:
                    return
                self.name, step = self.plan.pop(0)
                self.first_workflow = len(RESULTS["workflows"])
                self.started = time.monotonic()
                self.current = step()
            try:
                self.waiting = next(self.current)
            except StopIteration:
                self.ended()
                continue
            self.waiting.start()
            return

    def fail(self, text):
        message = f"step {self.name}: {text.strip()}"
        if len(RESULTS["workflows"]) > self.first_workflow:
            RESULTS["workflows"][-1]["failures"].append(message)
        elif self.name in ("setup", "panels"):
            RESULTS["driver_errors"].append(message)
        else:
            Workflow(self.name).record["failures"].append(message)
        if self.current is not None:
            self.current.close()
        self.ended()
        if self.name == "setup":
            self.plan.clear()  # without the add-on nothing else can run

    def ended(self):
        RESULTS["step_seconds"][self.name] = round(time.monotonic() - self.started, 1)
        self.current = self.waiting = None

    def finish(self):
        (RUN / "results.json").write_text(json.dumps(RESULTS, indent=1))
        bpy.app.timers.register(quit_blender, first_interval=0.2, persistent=True)


def quit_blender():
    with bpy.context.temp_override(window=main_window()):
        bpy.ops.wm.quit_blender()


bpy.app.timers.register(Runner(PLAN).tick, first_interval=0.5, persistent=True)
