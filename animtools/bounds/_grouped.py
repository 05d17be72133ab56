"""Grouped-array helpers of the hull builders: ranges, groups, first maxima.

Outside sets, faces of one size and rings of one group are stored as
contiguous runs of flat arrays; these helpers address such runs without a
Python loop per group.
"""

import numpy as np


def _ranges(starts, counts):
    """Concatenation of the integer ranges [start, start + count)."""
    ends = counts.cumsum()
    total = int(ends[-1]) if ends.size else 0
    if total == 0:
        return np.empty(0, dtype=np.int64)
    return (starts - ends + counts).repeat(counts) + np.arange(total)


def _group_starts(sorted_keys):
    """Positions where a run of equal ``sorted_keys`` begins."""
    if sorted_keys.size == 0:
        return np.empty(0, dtype=np.int64)
    change = np.empty(sorted_keys.size, dtype=bool)
    change[0] = True
    np.not_equal(sorted_keys[1:], sorted_keys[:-1], out=change[1:])
    return change.nonzero()[0]


def _first_max(values, starts):
    """Per group (contiguous, given by ``starts``): position of the first maximum.

    The first rather than any: duplicated points travel together, in input
    order, so the first maximum is the first occurrence of a coordinate.
    """
    maxima = np.maximum.reduceat(values, starts)
    counts = np.empty(starts.size, dtype=np.int64)
    counts[:-1] = starts[1:] - starts[:-1]
    counts[-1:] = values.size - starts[-1:]
    positions = np.arange(values.size)
    positions[values != maxima.repeat(counts)] = values.size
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
