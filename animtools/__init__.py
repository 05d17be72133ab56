"""animtools core: the algorithms of Parent's Appendix B in numpy.

This package never imports bpy, bmesh or mathutils, so it runs in any Python
with numpy (inside Blender it is ``bl_ext.<repo>.animtools.animtools``).
Arrays are float64 and every function broadcasts over leading dimensions.
"""

from . import bounds, camera, curves, dynamics, errors, io, kinematics, maths, noise, optimize
from .errors import (
    AnimToolsError,
    DegenerateGeometryError,
    InvalidInputError,
    SingularMatrixError,
    UnstableIntegrationError,
)

__all__ = [
    "AnimToolsError",
    "DegenerateGeometryError",
    "InvalidInputError",
    "SingularMatrixError",
    "UnstableIntegrationError",
    "bounds",
    "camera",
    "curves",
    "dynamics",
    "errors",
    "io",
    "kinematics",
    "maths",
    "noise",
    "optimize",
]



def _version():
    """The version, written once: in the extension's ``blender_manifest.toml``.

    The core sits inside the extension (or a checkout) beside that file; a
    core installed alone with pip carries it in its package metadata.
    """
    import pathlib
    import tomllib

    manifest = pathlib.Path(__file__).resolve().parent.parent / "blender_manifest.toml"
    try:
        with manifest.open("rb") as handle:
            return tomllib.load(handle)["version"]
    except FileNotFoundError:
        from importlib import metadata

        return metadata.version("animtools")


__version__ = _version()
