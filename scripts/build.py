"""Build the extension zip with Blender's own tool and validate it.

    python scripts/build.py [--output-dir DIR]   # writes animtools-<version>.zip (default: dist/)
    python scripts/build.py --check              # build to a temporary folder, validate, list

Outside a git checkout it packs the source folder as it is; inside one, only
the files git tracks.  Run it with a Python that has the bpy module (or under ``blender --python``,
arguments after ``--``): the builder and validator, ``blender_ext.py``, ship
inside Blender, and the list of valid tags is Blender's own.
"""

import argparse
import glob
import importlib.util
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import blender_session  # noqa: E402

# Nothing of these may reach a user's Blender.
FORBIDDEN_IN_ZIP = ("tests/", "scripts/", "demo/", ".venv/", ".git/", "__pycache__/", "pyproject.toml")


def blender_scripts_directory():
    if blender_session.inside_blender_executable():
        import bpy

        return Path(bpy.utils.system_resource('SCRIPTS'))
    spec = importlib.util.find_spec("bpy")
    if spec is None or not spec.submodule_search_locations:
        sys.exit("error: this needs the bpy module (or a Blender executable)")
    found = glob.glob(str(Path(spec.submodule_search_locations[0]) / "*" / "scripts"))
    if not found:
        sys.exit("error: no scripts folder inside the bpy module")
    return Path(found[0])


def run_blender_ext(*arguments):
    scripts = blender_scripts_directory()
    tool = scripts / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"
    tags = scripts / "modules" / "_bpy_internal" / "extensions" / "tags.py"
    command, *rest = arguments
    result = subprocess.run([sys.executable, str(tool), command, *rest, "--valid-tags", str(tags)],
                            capture_output=True, text=True)
    output = (result.stdout + result.stderr).strip()
    if result.returncode != 0:
        sys.exit(f"error: blender_ext.py {command} failed:\n{output}")
    return output


def tracked_files():
    """The files git tracks, so scratch files in a working tree never ship."""
    result = subprocess.run(["git", "ls-files", "-z"], cwd=blender_session.CHECKOUT,
                            capture_output=True, text=True)
    if result.returncode != 0:
        return None
    return [name for name in result.stdout.split("\0") if name]


def build(output_dir):
    output_dir.mkdir(parents=True, exist_ok=True)
    before = set(output_dir.glob("*.zip"))
    with tempfile.TemporaryDirectory() as staging:
        source = blender_session.CHECKOUT
        names = tracked_files()
        if names is not None:
            for name in names:
                if (source / name).is_file():
                    (Path(staging) / name).parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(source / name, Path(staging) / name)
            source = Path(staging)
        print(run_blender_ext("build", "--source-dir", str(source), "--output-dir", str(output_dir)))
    built = sorted(set(output_dir.glob("*.zip")) - before) or sorted(output_dir.glob("animtools-*.zip"))
    if not built:
        sys.exit(f"error: no zip appeared in {output_dir}")
    return built[-1]


def check(zip_path):
    print(run_blender_ext("validate", str(zip_path)))
    names = zipfile.ZipFile(zip_path).namelist()
    leaked = [name for name in names if any(part in name for part in FORBIDDEN_IN_ZIP)]
    if leaked:
        sys.exit(f"error: the zip carries files users must not get: {leaked[:5]}")
    for required in ("blender_manifest.toml", "__init__.py", "animtools/__init__.py",
                     "operators/__init__.py", "panels/__init__.py"):
        if required not in names:
            sys.exit(f"error: the zip lacks {required}")
    print(f"{zip_path.name}: valid, {len(names)} files")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--output-dir", type=Path, default=blender_session.CHECKOUT / "dist")
    parser.add_argument("--check", action="store_true", help="build to a temporary folder and validate")
    options = parser.parse_args(blender_session.script_arguments())
    if options.check:
        with tempfile.TemporaryDirectory() as folder:
            check(build(Path(folder)))
    else:
        print(build(options.output_dir))


if __name__ == "__main__":
    main()
