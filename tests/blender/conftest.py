"""Blender tests: the add-on enabled as an extension, each test on an empty scene.

These run inside Blender: under ``blender --python scripts/run_tests.py`` or
under a Python with the bpy module (``python scripts/run_tests.py``).  In a
plain Python without bpy they are skipped, unless ANIMTOOLS_REQUIRE_BLENDER
is set (the runner sets it), where a missing bpy is an error.
"""

import importlib
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
import blender_session  # noqa: E402

blender_session.isolate_user_resources()
try:
    import bpy
except ImportError:
    if os.environ.get("ANIMTOOLS_REQUIRE_BLENDER"):
        raise
    bpy = None

collect_ignore_glob = ["test_*.py"] if bpy is None else []


@pytest.fixture(scope="session")
def addon_package():
    """``bl_ext.<repo>.animtools``, enabled once for the whole run."""
    return blender_session.enable_extension(prefer_checkout=True)


@pytest.fixture(scope="session")
def core(addon_package):
    """The core as Blender sees it, inside the extension package."""
    return importlib.import_module(f"{addon_package}.animtools")


@pytest.fixture(autouse=True)
def empty_scene(addon_package):
    """Each test starts from an empty factory scene with the add-on still enabled."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    assert addon_package in bpy.context.preferences.addons, "read_homefile disabled the add-on"
    yield bpy.context.scene


@pytest.fixture
def make_empty():
    """A factory for selected empties linked into the scene."""

    def make(name, location=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0)):
        ob = bpy.data.objects.new(name, None)
        ob.location = location
        ob.rotation_euler = rotation
        bpy.context.scene.collection.objects.link(ob)
        ob.select_set(True)
        return ob

    return make
