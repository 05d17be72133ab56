"""Gives the core package the extension's version: blender_manifest.toml holds it, once."""

import pathlib
import tomllib

from setuptools import setup

with (pathlib.Path(__file__).parent / "blender_manifest.toml").open("rb") as handle:
    setup(version=tomllib.load(handle)["version"])
