"""Minimum-area rectangle of 2-D points, the oriented box's inner step."""

import numpy as np

_FILTER_ANGLES = np.linspace(0.0, 2.0 * np.pi, 64, endpoint=False)
_FILTER_DIRECTIONS = np.stack((np.cos(_FILTER_ANGLES), np.sin(_FILTER_ANGLES)), axis=1)


def _discard_interior_2d(xy):
    """Drop points strictly inside the polygon of 64 directional extremes.

    Akl-Toussaint: those points cannot be hull vertices, and on a few
    thousand points this leaves the Python hull loop a small fraction.
    """
    if xy.shape[0] <= 32:
        return xy
    # Long blocks, not row_blocks' cache-sized ones: the passes are matrix
    # products 64 directions (or edges) wide, which run 1.4-1.7 times
    # faster on 16k rows (1M numbers) than on the 2k rows that budget gives.
    block = 1 << 14
    if xy.shape[0] > block:
        candidates = np.unique(np.concatenate([start + np.argmax(_FILTER_DIRECTIONS @ xy[start:start + block].T, axis=1)
                                               for start in range(0, xy.shape[0], block)]))
        extremes = candidates[np.argmax(_FILTER_DIRECTIONS @ xy[candidates].T, axis=1)]
    else:
        # Directions by rows: argmax along contiguous memory.
        extremes = np.argmax(_FILTER_DIRECTIONS @ xy.T, axis=1)
    keep_order = np.concatenate(([True], extremes[1:] != extremes[:-1]))
    polygon = xy[extremes[keep_order]]
    if polygon.shape[0] > 1 and np.all(polygon[0] == polygon[-1]):
        polygon = polygon[:-1]
    if polygon.shape[0] < 3:
        return xy
    edges = np.roll(polygon, -1, axis=0) - polygon
    scale = np.max(np.abs(xy - xy[0]))
    # A margin keeps points on or near the polygon's edges: keeping a few
    # extra points costs nothing, losing a hull vertex would.
    margin = 1e-9 * scale * np.max(np.abs(edges))
    # The cross product of each edge with (point - edge start), as one
    # matrix product: (e_x, e_y) x (p - a) = p . (-e_y, e_x) - a . (-e_y, e_x).
    inward = np.stack((-edges[:, 1], edges[:, 0]))
    level = np.einsum("ij,ji->i", polygon, inward) + margin
    kept = []
    for start in range(0, xy.shape[0], block):
        part = xy[start:start + block]
        cross = part @ inward
        cross -= level
        kept.append(part[np.min(cross, axis=1) <= 0.0])
    return np.concatenate(kept)


def _hull_2d(xy):
    """Convex hull vertices (counter-clockwise, no collinear ones) by Andrew's monotone chain."""
    xy = _discard_interior_2d(xy)
    order = np.lexsort((xy[:, 1], xy[:, 0]))
    pts = xy[order]
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)
    pts = pts[keep]
    if len(pts) <= 2:
        return pts
    coords = pts.tolist()

    def chain(sequence):
        out = []
        for p in sequence:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 0:
                    break
                out.pop()
            out.append(p)
        return out

    lower = chain(coords)
    upper = chain(reversed(coords))
    return np.array(lower[:-1] + upper[:-1])


def _min_area_rectangle(xy):
    """Minimum-area enclosing rectangle of 2-D points: (area, unit direction of one side).

    One side of the optimum is collinear with a hull edge (Freeman and
    Shapira), which is what rotating calipers exploit; trying every edge
    direction against every hull vertex in blocks gives the same optimum.
    """
    hull = _hull_2d(xy)
    if len(hull) == 1:
        return 0.0, np.array([1.0, 0.0])
    if len(hull) == 2:
        d = hull[1] - hull[0]
        return 0.0, d / np.hypot(d[0], d[1])
    edges = np.roll(hull, -1, axis=0) - hull
    directions = edges / np.hypot(edges[:, 0], edges[:, 1])[:, None]
    best_area, best_direction = np.inf, directions[0]
    block = max(1, (1 << 20) // len(hull))
    for start in range(0, len(hull), block):
        d = directions[start:start + block]
        along = d @ hull.T
        across = (d[:, 0:1] * hull[:, 1]) - (d[:, 1:2] * hull[:, 0])
        area = np.ptp(along, axis=1) * np.ptp(across, axis=1)
        k = int(np.argmin(area))
        if area[k] < best_area:
            best_area, best_direction = float(area[k]), d[k]
    return best_area, best_direction
