"""The core must run in any Python: no Blender module may be imported by it."""

import ast
import os
import re
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

CHECKOUT = Path(__file__).resolve().parents[2]
CORE = CHECKOUT / "animtools"
BLENDER_MODULES = {"bpy", "bmesh", "mathutils", "bpy_extras", "gpu", "aud", "bgl", "blf", "idprop"}


def imported_roots(path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module.split(".")[0]


@pytest.mark.parametrize("path", sorted(CORE.rglob("*.py")), ids=lambda p: p.name)
def test_core_module_imports_no_blender_module(path):
    assert not set(imported_roots(path)) & BLENDER_MODULES


def test_core_imports_with_blender_modules_blocked():
    # Catch indirect imports too (importlib, __import__): make them fail loudly.
    blocker = (
        "import sys\n"
        "for name in %r: sys.modules[name] = None\n"
        "sys.path.insert(0, %r)\n"
        "import animtools, pkgutil, importlib\n"
        "for info in pkgutil.walk_packages(animtools.__path__, 'animtools.'):\n"
        "    importlib.import_module(info.name)\n"
        "print('ok')\n"
    ) % (sorted(BLENDER_MODULES), str(CHECKOUT))
    result = subprocess.run([sys.executable, "-c", blocker], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "ok"


def test_pyproject_packages_the_core_alone(tmp_path):
    # Build from a copy: setuptools leaves build/ and *.egg-info behind.
    source = tmp_path / "source"
    shutil.copytree(CHECKOUT, source, ignore=shutil.ignore_patterns(".git", ".venv", "__pycache__", "demo", "dist"))
    wheels = tmp_path / "wheels"
    result = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
         "--disable-pip-version-check", "--quiet", "--wheel-dir", str(wheels), str(source)],
        capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    (wheel,) = wheels.glob("animtools-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    packaged = {name.split("/")[0] for name in names if not name.split("/")[0].endswith(".dist-info")}
    assert packaged == {"animtools"}
    assert "animtools/maths/_linalg.py" in names
    assert not any(name.startswith(("operators/", "panels/", "tests/")) for name in names)
    # The wheel and the core installed from it carry the manifest's version.
    version = tomllib.loads((CHECKOUT / "blender_manifest.toml").read_text())["version"]
    assert wheel.name.startswith(f"animtools-{version}-")
    installed = tmp_path / "installed"
    zipfile.ZipFile(wheel).extractall(installed)
    reported = subprocess.run([sys.executable, "-c", "import animtools; print(animtools.__version__)"],
                              cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(installed)},
                              capture_output=True, text=True, check=True).stdout.strip()
    assert reported == version


def test_the_version_is_written_once():
    import animtools

    version = tomllib.loads((CHECKOUT / "blender_manifest.toml").read_text())["version"]
    assert animtools.__version__ == version
    tracked = subprocess.run(["git", "ls-files"], cwd=CHECKOUT, capture_output=True, text=True, check=True).stdout
    holders = [name for name in tracked.split()
               if name.endswith((".py", ".toml", ".md", ".txt", ".json")) and (CHECKOUT / name).is_file()
               and re.search(rf"version\s*=\s*['\"]{re.escape(version)}['\"]", (CHECKOUT / name).read_text())]
    assert holders == ["blender_manifest.toml"]
