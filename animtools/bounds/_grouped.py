"""Grouped-array helpers of the hull builders: ranges, groups, first maxima.

Outside sets, faces of one size and rings of one group are stored as
contiguous runs of flat arrays; these helpers address such runs without a
Python loop per group.
"""

import numpy as np


def _ranges(starts, counts):
    """Concatenation of the integer ranges [start, start + count)."""
    total = int(np.sum(counts))
    if total == 0:
        return np.empty(0, dtype=np.int64)
    ends = np.cumsum(counts)
    return np.repeat(starts - ends + counts, counts) + np.arange(total)


def _group_starts(sorted_keys):
    """Positions where a run of equal ``sorted_keys`` begins."""
    if sorted_keys.size == 0:
        return np.empty(0, dtype=np.int64)
    return np.flatnonzero(np.concatenate(([True], sorted_keys[1:] != sorted_keys[:-1])))


def _first_max(values, starts):
    """Per group (contiguous, given by ``starts``): position of the first maximum.

    The first rather than any: duplicated points travel together, in input
    order, so the first maximum is the first occurrence of a coordinate.
    """
    maxima = np.maximum.reduceat(values, starts)
    counts = np.diff(np.append(starts, values.size))
    positions = np.arange(values.size)
    positions[values != np.repeat(maxima, counts)] = values.size
    return np.minimum.reduceat(positions, starts), maxima


def _faces_by_size(faces, with_index=False):
    """Faces grouped by size as (m, size) arrays (with their positions)."""
    groups = {}
    for i, face in enumerate(faces):
        groups.setdefault(len(face), []).append(i)
    result = {}
    for size, index in sorted(groups.items()):
        index = np.array(index, dtype=np.int64)
        rows = np.array([faces[i] for i in index], dtype=np.int64).reshape(-1, size)
        result[size] = (index, rows) if with_index else rows
    return result
