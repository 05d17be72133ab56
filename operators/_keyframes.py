# SPDX-License-Identifier: GPL-3.0-or-later
"""Bulk reading and writing of F-curve keys.

``keyframe_insert`` costs time proportional to the keys already on the curve,
so writing n keys one by one is quadratic; ``keyframe_points.add`` plus
``foreach_set`` writes them all at once.
"""

import bpy
import numpy as np

from . import _common, compat

#: Blender keeps key values in single precision.
FLOAT32_MAX = float(np.finfo(np.float32).max)

_INTERPOLATION = {
    item.identifier: item.value
    for item in bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items
}


def check_storable(values, what):
    """Refuse key values that a key cannot hold (NaN, infinite, or beyond single precision).

    Operators that key several curves call this on all their values before
    writing the first key, so a refusal changes nothing.
    """
    values = np.asarray(values, dtype=np.float64)
    bad = ~(np.abs(values) <= FLOAT32_MAX)
    if bad.any():
        finite = np.abs(values[np.isfinite(values)])
        largest = f"; the largest finite one is {finite.max():g}" if finite.size else ""
        raise _common.OperatorInputError(
            f"{what}: {np.count_nonzero(bad)} of {values.size} key values are NaN, infinite or beyond"
            f" single precision ({FLOAT32_MAX:g}){largest}")


def write_keys(fcurve, frames, values, interpolation='LINEAR'):
    """Replace every key of ``fcurve`` with keys at ``frames`` holding ``values``."""
    frames = np.asarray(frames, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    check_storable(values, f"{fcurve.data_path}[{fcurve.array_index}]")
    points = fcurve.keyframe_points
    points.clear()
    points.add(len(frames))
    coordinates = np.empty(2 * len(frames), dtype=np.float32)
    coordinates[0::2] = frames
    coordinates[1::2] = values
    points.foreach_set("co", coordinates)
    points.foreach_set(
        "interpolation", np.full(len(frames), _INTERPOLATION[interpolation], dtype=np.int32)
    )
    fcurve.update()


def read_keys(fcurve):
    """(frames, values) of every key on ``fcurve`` as float64 arrays."""
    coordinates = np.empty(2 * len(fcurve.keyframe_points), dtype=np.float32)
    fcurve.keyframe_points.foreach_get("co", coordinates)
    return coordinates[0::2].astype(np.float64), coordinates[1::2].astype(np.float64)


def write_channels(id_data, data_path, frames, values, group_name="Object Transforms"):
    """Key every component of ``data_path`` at once: ``values`` is (frames, components)."""
    values = np.asarray(values, dtype=np.float64)
    for index in range(values.shape[1]):
        fcurve = compat.ensure_fcurve(id_data, data_path, index, group_name=group_name)
        write_keys(fcurve, frames, values[:, index])


def replace_keys_in_range(fcurve, frames, values, interpolation='LINEAR'):
    """Key ``values`` at ``frames``, replacing only the keys between the first and last frame.

    Keys outside that range keep their values, handles and interpolation.
    """
    frames = np.asarray(frames, dtype=np.float64)
    points = fcurve.keyframe_points
    existing, _ = read_keys(fcurve)
    inside = np.flatnonzero((existing >= frames.min() - 1e-3) & (existing <= frames.max() + 1e-3))
    if len(inside) == len(existing):
        write_keys(fcurve, frames, values, interpolation)
        return
    for index in inside[::-1]:
        points.remove(points[int(index)], fast=True)
    kept = len(points)
    points.add(len(frames))
    coordinates = np.empty(2 * len(points), dtype=np.float32)
    points.foreach_get("co", coordinates)
    coordinates[2 * kept::2] = frames
    coordinates[2 * kept + 1::2] = np.asarray(values, dtype=np.float64)
    points.foreach_set("co", coordinates)
    modes = np.empty(len(points), dtype=np.int32)
    points.foreach_get("interpolation", modes)
    modes[kept:] = _INTERPOLATION[interpolation]
    points.foreach_set("interpolation", modes)
    fcurve.update()
