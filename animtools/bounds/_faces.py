"""Merging the coplanar triangles of a closed convex surface into polygons.

The quickhull builds triangles; a hull's faces are the planar polygons
they tile.  Neighbours that are coplanar within the tolerance are joined
into groups, each group must be a planar disk with a single boundary, and
its boundary, without the vertices where fewer than three faces meet, is
the polygon: as in Parent B.2.10 after step 4, the points on one
supporting plane form one convex face.
"""

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import vector_norm
from ..errors import DegenerateGeometryError, InvalidInputError
from ._grouped import _group_starts
from ._hull_frame import _checked_points, _dot3, _local_frame, _norm3, _relative_tolerance


def _link(tri, count):
    """Neighbour across each edge of a closed, consistently oriented mesh."""
    F = tri.shape[0]
    u = tri.ravel()
    v = np.roll(tri, -1, axis=1).ravel()
    keys = u * count + v
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    twins = v * count + u
    where = np.searchsorted(sorted_keys, twins)
    where = np.minimum(where, keys.size - 1)
    found = sorted_keys[where] == twins
    unique = np.all(sorted_keys[1:] != sorted_keys[:-1]) if keys.size > 1 else True
    if not (found.all() and unique):
        raise DegenerateGeometryError(
            "triangles do not form a closed, consistently oriented surface"
            f" ({int(np.count_nonzero(~found))} edge(s) without a twin)")
    return (order[where] // 3).reshape(F, 3)


def _components(count, a, b):
    """Connected-component labels of the graph with edges (a, b)."""
    labels = np.arange(count)
    while a.size:
        la, lb = labels[a], labels[b]
        differ = la != lb
        if not differ.any():
            break
        a, b, la, lb = a[differ], b[differ], la[differ], lb[differ]
        # Hook roots onto smaller labels, then compress paths completely.
        np.minimum.at(labels, np.maximum(la, lb), np.minimum(la, lb))
        while True:
            compressed = labels[labels]
            if np.array_equal(compressed, labels):
                break
            labels = compressed
    return labels


def _triangle_planes(X, tri):
    """Unit normals, plane offsets, doubled areas and longest edges of the triangles.

    By coordinate column, not as (F, 3) rows: a dense mesh has two
    triangles per point, and numpy's reductions along a row of three
    numbers are several times slower than the same sums written out
    (:func:`_norm3`, :func:`_dot3` keep the results bit for bit).
    """
    columns = X[:, 0], X[:, 1], X[:, 2]
    a, b, c = ([column[corner] for column in columns] for corner in tri.T)
    ab = [q - p for p, q in zip(a, b)]
    bc = [q - p for p, q in zip(b, c)]
    ca = [p - q for p, q in zip(a, c)]
    across = [-value for value in ca]
    nx = ab[1] * across[2] - ab[2] * across[1]
    ny = ab[2] * across[0] - ab[0] * across[2]
    nz = ab[0] * across[1] - ab[1] * across[0]
    lengths = _norm3(nx, ny, nz)
    safe = np.where(lengths > 0, lengths, 1.0)
    normals = np.empty((tri.shape[0], 3))
    normals[:, 0], normals[:, 1], normals[:, 2] = nx / safe, ny / safe, nz / safe
    centroid = [(p + q + r) / 3.0 for p, q, r in zip(a, b, c)]
    offsets = _dot3(normals[:, 0], normals[:, 1], normals[:, 2], *centroid)
    longest = np.maximum(np.maximum(_norm3(*ab), _norm3(*bc)), _norm3(*ca))
    return normals, offsets, lengths, longest


def _coplanar_groups(X, tri, nbr, eps, normals, offsets, lengths, longest):
    """Group labels of triangles joined across every edge judged flat within ``eps``."""
    F = tri.shape[0]
    # Each shared edge once: slot i of face f, whose neighbour g > f has
    # f at its slot j.
    f, i, g = [], [], []
    faces = np.arange(F)
    for slot in range(3):
        other = nbr[:, slot]
        once = (faces < other).nonzero()[0]
        f.append(once)
        i.append(np.full(once.size, slot))
        g.append(other[once])
    f, i, g = np.concatenate(f), np.concatenate(i), np.concatenate(g)
    j = np.where(nbr[g, 0] == f, 0, np.where(nbr[g, 1] == f, 1, 2))
    far_f = tri[f, (i + 2) % 3]
    far_g = tri[g, (j + 2) % 3]
    columns = X[:, 0], X[:, 1], X[:, 2]
    normal_columns = normals[:, 0], normals[:, 1], normals[:, 2]
    below_g = _dot3(*(n[g] for n in normal_columns), *(x[far_f] for x in columns)) - offsets[g]
    below_f = _dot3(*(n[f] for n in normal_columns), *(x[far_g] for x in columns)) - offsets[f]
    # Error of "far vertex of f against g's plane" ~ rounding * (height of
    # f over the edge) / (smallest height of g) ~ A_f L_g / (A_g |e|), with
    # A the doubled areas and L the longest edges; compare the two.
    use_g = lengths[f] ** 2 * longest[g] <= lengths[g] ** 2 * longest[f]
    flat = np.where(use_g, below_g, below_f) >= -eps
    return _components(F, f[flat], g[flat]) if flat.any() else np.arange(F)


def _polygons(X, tri, nbr, eps):
    """Merge coplanar neighbours of a closed triangulated convex surface.

    Two triangles sharing an edge are coplanar when the far vertex of one
    lies no more than ``eps`` below the other's plane (a hull has no concave
    edges beyond the tolerance, so this also absorbs them).  The test uses
    the better-conditioned direction: a thin triangle's plane tilts by the
    coordinates' rounding over its small height, so its partner's far
    vertex is judged against it only when that is the smaller error.
    Each connected group must be a planar disk; one that is not stays as
    triangles.  A vertex survives only if at least three polygons meet
    there: the others lie inside a face or on an edge, and are dropped
    from the rings.

    Returns ``(vertex ids, {size: (m, size) rings})``.
    """
    F = tri.shape[0]
    normals, offsets, lengths, longest = _triangle_planes(X, tri)
    labels = _coplanar_groups(X, tri, nbr, eps, normals, offsets, lengths, longest)
    for _attempt in range(3):
        rings, bad = _rings(X, tri, nbr, labels, normals, lengths, eps)
        if bad.size == 0:
            return rings
        split = np.isin(labels, bad)
        labels = np.where(split, np.arange(F), labels)
    raise DegenerateGeometryError("could not merge coplanar hull faces")


def _rings(X, tri, nbr, labels, normals, lengths, eps):
    """Polygon rings of the triangle groups ``labels``, or the bad groups.

    Returns ``((vertex ids, {size: rings}), [])`` when every merged group is
    a planar disk with a single boundary, else ``(None, bad group labels)``.
    """
    sizes = np.bincount(labels, minlength=tri.shape[0])
    merged_face = sizes[labels] > 1
    bad = _nonplanar_groups(X, tri, labels, sizes, merged_face, normals, lengths, eps)
    start, end, group, hull_vertex = _group_boundaries(tri, nbr, labels, X.shape[0])
    in_merged = sizes[group] > 1
    boundary = _trace_boundaries(start[in_merged], end[in_merged], group[in_merged], X.shape[0])
    rings = {}
    if boundary is not None:
        bad.extend(boundary.bad)
        if not bad:
            rings, too_small = _boundary_rings(boundary, hull_vertex)
            bad.extend(too_small)
    if bad:
        return None, np.unique(np.array(bad, dtype=np.int64))
    _add_single_triangles(rings, tri[~merged_face], hull_vertex)
    used = np.zeros(X.shape[0], dtype=bool)
    for r in rings.values():
        used[r.ravel()] = True
    return (np.flatnonzero(used), rings), np.empty(0, dtype=np.int64)


def _nonplanar_groups(X, tri, labels, sizes, merged_face, normals, lengths, eps):
    """Labels of merged groups whose vertices stray more than 2 ``eps`` from the group's plane.

    Group planes come from area-weighted normals; every member vertex must
    lie on the plane, or chains of nearly coplanar triangles could drift.
    """
    F = tri.shape[0]
    bad = []
    groups = np.flatnonzero(sizes > 1)
    if groups.size == 0:
        return bad
    members = np.flatnonzero(merged_face)
    weighted = normals[members] * lengths[members, None]
    total = np.zeros((F, 3))
    np.add.at(total, labels[members], weighted)
    norm = vector_norm(total[groups])
    if np.any(norm == 0):
        bad.extend(groups[norm == 0].tolist())
    plane = np.zeros((F, 3))
    plane[groups] = total[groups] / np.where(norm > 0, norm, 1.0)[:, None]
    heights = np.einsum("ijk,ik->ij", X[tri[members]], plane[labels[members]])
    level = np.zeros(F)
    count = np.zeros(F)
    np.add.at(level, labels[members], heights.sum(axis=1))
    np.add.at(count, labels[members], 3)
    level[groups] /= count[groups]
    spread = np.abs(heights - level[labels[members]][:, None]).max(axis=1)
    worst = np.zeros(F)
    np.maximum.at(worst, labels[members], spread)
    bad.extend(groups[worst[groups] > 2 * eps].tolist())
    return bad


def _group_boundaries(tri, nbr, labels, vertex_count):
    """Boundary half-edges between groups (start, end, group) and the hull vertices.

    A vertex where three or more groups meet is a hull vertex: each meeting
    adds one boundary edge leaving it, provided every group is a disk
    (which the ring tracing checks).
    """
    u = tri.ravel()
    v = np.roll(tri, -1, axis=1).ravel()
    own = np.repeat(labels, 3)
    boundary = labels[nbr.ravel()] != own
    start, end, group = u[boundary], v[boundary], own[boundary]
    hull_vertex = np.bincount(start, minlength=vertex_count) >= 3
    return start, end, group, hull_vertex


class _Boundary(NamedTuple):
    """The boundary edges of the merged groups, sorted by (group, start vertex)."""

    start: np.ndarray        # start vertex of each edge
    group: np.ndarray        # its group label
    first_edge: np.ndarray   # position of each group's first edge
    edge_count: np.ndarray   # edges per group
    steps_to_end: np.ndarray  # edges from each edge to its group's terminal one
    bad: list                # groups whose boundary is not a single loop


def _trace_boundaries(start, end, group, vertex_count):
    """Follow each merged group's boundary from edge to edge (None without edges).

    Pointer jumping finds, for every edge, how many steps it is from the
    edge that returns to the group's first one; a group whose edges do not
    all reach it in one loop (pinched at a vertex, broken, or several
    loops) is bad.
    """
    keys = group * vertex_count + start
    order = np.argsort(keys, kind="stable")
    keys, start, end, group = keys[order], start[order], end[order], group[order]
    if keys.size == 0:
        return None
    bad = []
    pinched = keys[1:] == keys[:-1]
    bad.extend(np.unique(group[1:][pinched]).tolist())
    successor = np.searchsorted(keys, group * vertex_count + end)
    successor = np.minimum(successor, keys.size - 1)
    broken = keys[successor] != group * vertex_count + end
    bad.extend(np.unique(group[broken]).tolist())
    first_edge = _group_starts(group)
    edge_count = np.diff(np.append(first_edge, group.size))
    group_first = np.repeat(first_edge, edge_count)
    terminal = (successor == group_first) | broken
    pointer = np.where(terminal, np.arange(keys.size), successor)
    steps = np.where(terminal, 0, 1)
    for _ in range(int(np.ceil(np.log2(max(2, edge_count.max())))) + 1):
        steps = steps + steps[pointer]
        pointer = pointer[pointer]
    # One ring per group: every edge reaches the group's last edge.
    looped = terminal[pointer] & (steps[group_first] == np.repeat(edge_count, edge_count) - 1)
    bad.extend(np.unique(group[~looped]).tolist())
    return _Boundary(start, group, first_edge, edge_count, steps, bad)


def _boundary_rings(boundary, hull_vertex):
    """The groups' rings of hull vertices, by size, and the groups left with fewer than 3."""
    first_edge, edge_count = boundary.first_edge, boundary.edge_count
    position = np.repeat(edge_count - 1, edge_count) - boundary.steps_to_end
    slot = np.repeat(first_edge, edge_count) + position
    ordered = np.empty_like(boundary.start)
    ordered[slot] = boundary.start
    kept = hull_vertex[ordered]
    ordered_groups = np.repeat(np.arange(first_edge.size), edge_count)[kept]
    ordered = ordered[kept]
    ring_sizes = np.bincount(ordered_groups, minlength=first_edge.size)
    if np.any(ring_sizes < 3):
        return {}, boundary.group[first_edge[ring_sizes < 3]].tolist()
    rings = {}
    ring_starts = np.concatenate(([0], np.cumsum(ring_sizes)[:-1]))
    for size in np.unique(ring_sizes):
        which = np.flatnonzero(ring_sizes == size)
        index = ring_starts[which][:, None] + np.arange(size)[None, :]
        rings[int(size)] = ordered[index]
    return rings, []


def _add_single_triangles(rings, single, hull_vertex):
    """Add the unmerged triangles ``single`` to ``rings[3]`` (in place)."""
    if not single.size:
        return
    dropped = ~hull_vertex[single]
    if dropped.any():
        # A lone triangle with a vertex where fewer than three faces
        # meet (possible only within the tolerance): keep its others.
        lone = dropped.any(axis=1)
        for row in single[lone]:
            rest = row[hull_vertex[row]]
            if rest.size >= 3:
                rings.setdefault(3, np.empty((0, 3), dtype=np.int64))
                rings[3] = np.vstack([rings[3], rest[None, :]])
        single = single[~lone]
    previous = rings.get(3)
    rings[3] = single if previous is None else np.vstack([single, previous])


def merge_coplanar(points: npt.ArrayLike, triangles: npt.ArrayLike,
                   tolerance: float | None = None) -> list[np.ndarray]:
    """Merge the coplanar triangles of a closed convex surface into polygons.

    Adjacent triangles whose far vertices lie within the tolerance of each
    other's planes are merged; vertices where fewer than three polygons
    meet (inside a face or on an edge) are dropped, as in a hull built by
    :func:`convex_hull` (B.2.10: coplanar points form one polygon).

    Parameters
    ----------
    points : (n, 3) array_like
        Vertex coordinates; NaN or inf raise InvalidInputError.
    triangles : (t, 3) array_like of int
        Indices into ``points``, t >= 4, counter-clockwise seen from
        outside, every edge shared by exactly two triangles (e.g. a hull
        from scipy or :meth:`ConvexHull.triangles`).
    tolerance : float, optional
        Planarity tolerance relative to the bounding-box diagonal of
        ``points``; default :data:`DEFAULT_TOLERANCE`.

    Returns
    -------
    list of (m,) ndarray of int
        Strictly convex polygons, indices into ``points``, counter-clockwise
        seen from outside.

    Raises
    ------
    InvalidInputError
        If ``triangles`` is not an integer (t >= 4, 3) array of valid
        indices, or ``points`` or ``tolerance`` is invalid.
    DegenerateGeometryError
        If all points coincide or the triangles do not form a closed,
        consistently oriented surface.

    Examples
    --------
    >>> import itertools
    >>> from animtools import bounds
    >>> cube = bounds.convex_hull(list(itertools.product((0.0, 1.0), repeat=3)))
    >>> triangles = cube.triangles()
    >>> len(triangles)
    12
    >>> [len(polygon) for polygon in bounds.merge_coplanar(cube.vertices, triangles)]
    [4, 4, 4, 4, 4, 4]
    """
    array = _checked_points(points)
    relative = _relative_tolerance(tolerance)
    tri = np.asarray(triangles)
    if tri.ndim != 2 or tri.shape[1] != 3 or tri.shape[0] < 4 or not np.issubdtype(tri.dtype, np.integer):
        raise InvalidInputError(f"triangles must be an integer array (t >= 4, 3), got shape {tri.shape}")
    tri = tri.astype(np.int64)
    if tri.min() < 0 or tri.max() >= array.shape[0]:
        raise InvalidInputError("triangles index outside points")
    frame = _local_frame(array, relative)
    if frame is None:
        raise DegenerateGeometryError("all points coincide: there is no surface to merge")
    nbr = _link(tri, array.shape[0])
    _, rings = _polygons(frame.X, tri, nbr, frame.eps)
    return [row for size in sorted(rings) for row in rings[size]]
