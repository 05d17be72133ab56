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


def _package_imports(package_folder):
    """{domain package: the other domain packages its modules import}, read from relative imports."""
    edges = {}
    for folder in sorted(p for p in package_folder.iterdir() if (p / "__init__.py").is_file()):
        targets = set()
        for path in folder.glob("*.py"):
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if isinstance(node, ast.ImportFrom) and node.level == 2 and node.module:
                    targets.add(node.module.split(".")[0])
        edges[folder.name] = {t for t in targets if (package_folder / t / "__init__.py").is_file()} - {folder.name}
    return edges


def test_the_core_domains_import_each_other_without_cycles():
    edges = _package_imports(CHECKOUT / "animtools")
    assert set(edges) == {"maths", "curves", "bounds", "kinematics", "optimize", "noise", "dynamics", "camera", "io"}
    assert edges["maths"] == set(), "maths is the base every other domain builds on"
    done, visiting = set(), []

    def visit(package):
        assert package not in visiting, f"import cycle: {' -> '.join(visiting + [package])}"
        if package in done:
            return
        visiting.append(package)
        for target in edges[package]:
            visit(target)
        visiting.pop()
        done.add(package)

    for package in edges:
        visit(package)


def test_no_layer_imports_the_one_above_it():
    upward = []
    for layer, above in (("animtools", ("operators", "panels", "bpy")), ("operators", ("panels",))):
        for path in sorted((CHECKOUT / layer).rglob("*.py")):
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                names = ([alias.name for alias in node.names] if isinstance(node, ast.Import) else
                         [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
                for name in names:
                    if name.split(".")[0] in above and (isinstance(node, ast.Import) or node.level > 0 or
                                                        name.split(".")[0] == "bpy"):
                        upward.append(f"{path.relative_to(CHECKOUT)}:{node.lineno} imports {name}")
    assert not upward
