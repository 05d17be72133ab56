"""The fast hull method: a quickhull that inserts many points per numpy pass.

Faces are triangles with neighbour links; one round offers every face's
farthest outside point, grows the offered points' visible regions
together, keeps those that cannot interfere and inserts them all at once
(Parent B.2.10 builds the same hull by gift wrapping, one face at a time).
:func:`_quickhull_3d`, the builder :func:`~animtools.bounds.convex_hull`
runs, first tries the incremental hull of ``_ridges``, which needs far
fewer passes, and keeps this one for dense spheres and for input whose
visibility decisions it cannot settle.
"""

from typing import NamedTuple

import numpy as np

from .._arrays import row_blocks
from ..errors import DegenerateGeometryError
from ._faces import _polygons
from ._grouped import _first_max, _group_starts, _ranges
from ._hull_frame import (_NUMBERS_PER_ROW, _extreme_indices, _plane_normal, _plane_products, _spread,
                          _triangle_planes)
from ._hull_result import _assemble, _consistent
from ._planar import _low_dimensional, _quickhull_2d
from ._ridges import _Inconsistent, _ridge_hull


class _Contest(NamedTuple):
    """The points offered in one round and the keys their claims carry.

    Candidate ``slot`` k belongs to face ``active[k]``.  A face's claim is
    the key of the candidate that holds it; keys of this round are at
    least ``base``, so older claims read as free.
    """

    active: np.ndarray            # (K,) faces with outside points
    apex: np.ndarray              # (K,) their farthest point, the one offered
    threshold: np.ndarray         # (K,) height above which a face is visible to it
    priority: np.ndarray          # (K,) distinct 1..K: the higher wins a face
    slot_of_priority: np.ndarray  # (K + 1,) the candidate slot holding each priority
    base: np.int64                # the round number << 32
    key: np.ndarray               # (K,) base + priority
    winning: np.ndarray           # (K,) bool, still to be inserted (updated in place)


class _Regions(NamedTuple):
    """The faces each winning candidate sees, one row per (candidate, face)."""

    slot: np.ndarray              # candidate slot
    face: np.ndarray              # face it sees (and will delete)
    neighbours: np.ndarray        # (m, 3) faces across the face's edges
    neighbour_claims: np.ndarray  # (m, 3) claims on those faces


class _Horizon(NamedTuple):
    """Region edges whose far side is outside the region: one new face each."""

    slot: np.ndarray              # candidate slot
    inner: np.ndarray             # region face on the edge
    start: np.ndarray             # edge start vertex (in the inner face's order)
    end: np.ndarray               # edge end vertex
    beyond: np.ndarray            # face across the edge, which stays


class _Quickhull:
    """Quickhull that inserts many independent points per numpy pass.

    Faces are triangles with neighbour links.  Every face with outside
    points offers its farthest one.  The offered points grow their visible
    regions together (a breadth-first search over face links, one numpy
    pass per ring); a point is inserted in this pass only if no
    higher-priority point's region overlaps or touches its own, so the
    insertions do not interfere and give a hull that inserting them one
    after another would give.  Outside sets only pass from deleted faces to
    the new faces of the same point, which is enough: a point outside the
    new hull sees one of them.
    """

    _FIELDS = ("tri", "nbr", "nx", "ny", "nz", "w", "alive", "cand", "cdist",
               "pstart", "pcount", "tries", "claim")

    def __init__(self, X, eps, simplex):
        self.X = X
        # Coordinates by column: 1-D gathers (np.take) are several times
        # faster than gathering rows of an (n, 3) array.
        self.xs, self.ys, self.zs = (np.ascontiguousarray(X[:, i]) for i in range(3))
        self.eps = eps
        self.count = X.shape[0]
        self._allocate(64)
        a, b, c, d = simplex
        if (X[d] - X[a]) @ _plane_normal(X, a, b, c) > 0:
            b, c = c, b
        self.tri[:4] = [[a, b, c], [b, a, d], [c, b, d], [a, c, d]]
        self.nbr[:4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]]
        self.alive[:4] = True
        self.nF = 4
        self._planes(np.arange(4))
        self.buffer = np.empty(1024, dtype=np.int64)
        self.used = 0
        self.round = 0
        self.rng = np.random.default_rng(0x5EED)

    def _allocate(self, capacity):
        self.capacity = capacity
        self.tri = np.zeros((capacity, 3), dtype=np.int64)
        self.nbr = np.zeros((capacity, 3), dtype=np.int64)
        # Face planes n . x + w = 0, by component.
        self.nx = np.zeros(capacity)
        self.ny = np.zeros(capacity)
        self.nz = np.zeros(capacity)
        self.w = np.zeros(capacity)
        self.alive = np.zeros(capacity, dtype=bool)
        self.cand = np.full(capacity, -1, dtype=np.int64)
        self.cdist = np.zeros(capacity)
        self.pstart = np.zeros(capacity, dtype=np.int64)
        self.pcount = np.zeros(capacity, dtype=np.int64)
        self.tries = np.zeros(capacity, dtype=np.int64)
        self.claim = np.full(capacity, -1, dtype=np.int64)
        self.scratch = np.zeros(capacity, dtype=np.int64)

    def _reserve(self, extra):
        """Room for ``extra`` new faces; dead faces are squeezed out first.

        Returns the renumbering of the old face ids (None if nothing moved).
        The capacity keeps a quarter of slack over the live faces: enough
        that compaction is rare, while a sphere whose every point is a
        vertex (two faces per point) holds ~2.5 faces per point, not the
        8 to 16 that doubling on a worst-case bound gave.
        """
        if self.nF + extra <= self.capacity:
            return None
        keep = self.alive[:self.nF].nonzero()[0]
        n = keep.size
        renumber = np.full(self.nF, -1, dtype=np.int64)
        renumber[keep] = np.arange(n)
        old = {name: getattr(self, name) for name in self._FIELDS}
        if n + extra > self.capacity * 4 // 5:
            self._allocate(max(64, (n + extra) * 5 // 4))
        else:
            # Enough room once the dead faces are gone: squeeze them out in
            # place (through copies), and clear the slots behind the live ones.
            old = {name: values[:self.nF].copy() for name, values in old.items()}
            self.alive[n:self.nF] = False
        for name, values in old.items():
            values.take(keep, axis=0, out=getattr(self, name)[:n])
        self.nbr[:n] = renumber[self.nbr[:n]]
        self.claim[:n] = -1
        self.nF = n
        return renumber

    def _planes(self, ids):
        """Store the planes of faces ``ids`` from their corners."""
        self.nx[ids], self.ny[ids], self.nz[ids], self.w[ids] = _triangle_planes(
            self.xs, self.ys, self.zs, self.tri[ids].T)

    def _distance(self, faces, points):
        """Signed distances of ``points`` above the planes of ``faces`` (pairwise)."""
        d = self.nx[faces] * self.xs[points]
        d += self.ny[faces] * self.ys[points]
        d += self.nz[faces] * self.zs[points]
        d += self.w[faces]
        return d

    def _store(self, pid, face, dist):
        """Append outside sets (points grouped by face) and pick candidates."""
        if pid.size == 0:
            return
        order = face.argsort(kind="stable")
        pid, face, dist = pid[order], face[order], dist[order]
        starts = _group_starts(face)
        faces = face[starts]
        counts = np.empty(starts.size, dtype=np.int64)
        counts[:-1] = starts[1:] - starts[:-1]
        counts[-1] = pid.size - starts[-1]
        self._reserve_buffer(pid.size)
        self.buffer[self.used:self.used + pid.size] = pid
        self.pstart[faces] = self.used + starts
        self.pcount[faces] = counts
        self.used += pid.size
        first, maxima = _first_max(dist, starts)
        self.cand[faces] = pid[first]
        self.cdist[faces] = maxima

    def _reserve_buffer(self, extra):
        """Room for ``extra`` more entries in the outside-set buffer, squeezing out dead ones."""
        if self.used + extra <= self.buffer.size:
            return
        live = (self.pcount[:self.nF] > 0).nonzero()[0]
        counts = self.pcount[live]
        kept = self.buffer[_ranges(self.pstart[live], counts)]
        size = self.buffer.size
        while kept.size + extra > size // 2:
            size *= 2
        self.buffer = np.empty(size, dtype=np.int64)
        self.buffer[:kept.size] = kept
        self.pstart[live] = counts.cumsum() - counts
        self.used = kept.size

    def assign(self, ids=None, progress=None):
        """Give each point (all, or ``ids``) to the face it is farthest outside.

        ``progress`` (optional) is called as in :meth:`run`, here with the
        points tested so far counting as a tenth of the work.
        """
        faces = self.alive[:self.nF].nonzero()[0]
        normals = np.empty((faces.size, 3))
        normals[:, 0], normals[:, 1], normals[:, 2] = self.nx[faces], self.ny[faces], self.nz[faces]
        shifts = self.w[faces][:, None]
        total = self.count if ids is None else ids.size
        out_p, out_f, out_d = [], [], []
        for number, rows in enumerate(row_blocks(total, _NUMBERS_PER_ROW)):
            if progress is not None and number % 16 == 0:
                progress(rows.start // 10, self.count)
            if ids is None:
                block_ids = np.arange(rows.start, rows.stop)
                block = self.X[rows]
            else:
                block_ids = ids[rows]
                block = self.X[block_ids]
            # (faces, points): the reductions then run along contiguous rows.
            dist = _plane_products(normals, block)
            dist += shifts
            best = dist.max(axis=0)
            keep = (best > self.eps).nonzero()[0]
            if keep.size:
                which = dist[:, keep].argmax(axis=0)
                out_p.append(block_ids[keep])
                out_f.append(faces[which])
                out_d.append(best[keep])
        if out_p:
            self._store(np.concatenate(out_p), np.concatenate(out_f), np.concatenate(out_d))

    def run(self, progress=None):
        """Insert points until none is outside.

        ``progress(done, total)`` (optional) is called after every round
        with ``total`` the number of points and ``done`` those no longer
        outside any face (a tenth is the assignment pass's); whatever it
        raises stops the work and propagates.
        """
        while self._round():
            if progress is not None:
                outside = int(self.pcount[:self.nF].sum())
                progress(self.count // 10 + (self.count - outside) * 9 // 10, self.count)
        if progress is not None:
            progress(self.count, self.count)

    def _round(self):
        """Insert one batch of independent points; False when none is outside."""
        if not self.pcount[:self.nF].any():
            return False
        self.round += 1
        contest = self._contest()
        regions = self._separate(contest, *self._grow_regions(contest))
        horizon, corners = self._horizon(contest, regions)
        horizon, regions = self._keep_disks(contest, regions, horizon, corners)
        if horizon.slot.size:
            # One new face per horizon edge: reserve exactly that (the
            # compaction renumbers the faces this round refers to).
            renumber = self._reserve(horizon.slot.size)
            if renumber is not None:
                horizon = horizon._replace(inner=renumber[horizon.inner], beyond=renumber[horizon.beyond])
                regions = regions._replace(face=renumber[regions.face])
            self._insert(contest, horizon, regions)
        return True

    def _contest(self):
        """Offer every face's farthest point, with random priorities.

        Random priorities (seeded: the result is reproducible) keep the
        winners spread out; farthest-first would let neighbouring big faces
        block each other.  An active neighbour face lies in its own point's
        region and next to ours, so a candidate with a higher-priority
        neighbour cannot win: only local maxima search their regions.
        """
        active = (self.pcount[:self.nF] > 0).nonzero()[0]
        count = active.size
        tries = self.tries[active]
        # A region that failed its check is regrown with a laxer threshold:
        # faces within the tolerance of the point join it.
        threshold = np.full(count, self.eps)
        if tries.any():
            threshold[tries == 1] = 0.0
            threshold[tries >= 2] = -self.eps
        priority = self.rng.permutation(count) + 1
        slot_of_priority = np.empty(count + 1, dtype=np.int64)
        slot_of_priority[priority] = np.arange(count)
        base = np.int64(self.round) << np.int64(32)
        face_priority = np.zeros(self.nF, dtype=np.int64)
        face_priority[active] = priority
        around = face_priority[self.nbr[active]]
        winning = (priority > around[:, 0]) & (priority > around[:, 1]) & (priority > around[:, 2])
        return _Contest(active, self.cand[active], threshold, priority, slot_of_priority,
                        base, base + priority, winning)

    def _grow_regions(self, contest):
        """Grow the local maxima's visible regions breadth-first, one ring per pass.

        Returns the (candidate slot, face) pairs claimed, losers included.
        """
        slot = contest.winning.nonzero()[0]
        face = contest.active[slot]
        self.claim[face] = contest.key[slot]
        region_slots, region_faces = [slot], [face]
        while slot.size:
            slot, face = self._claim_ring(contest, slot, face)
            if slot.size:
                region_slots.append(slot)
                region_faces.append(face)
        return np.concatenate(region_slots), np.concatenate(region_faces)

    def _claim_ring(self, contest, slot, face):
        """Claim the visible neighbours of the frontier faces; return the new frontier.

        Where two candidates reach the same face, the lower priority loses
        the round (its region would overlap the higher one's).
        """
        claim, winning = self.claim, contest.winning
        slot = slot.repeat(3)
        face = self.nbr[face].ravel()
        key = contest.key[slot]
        held = claim[face]
        fresh = (held != key).nonzero()[0]
        slot, face, key, held = slot[fresh], face[fresh], key[fresh], held[fresh]
        visible = (self._distance(face, contest.apex[slot]) > contest.threshold[slot]).nonzero()[0]
        slot, face, key, held = slot[visible], face[visible], key[visible], held[visible]
        this_round = held >= contest.base
        lost = this_round & (held > key)
        winning[slot[lost]] = False
        beaten = this_round & ~lost
        winning[contest.slot_of_priority[held[beaten] - contest.base]] = False
        stays = ~lost
        slot, face, key = slot[stays], face[stays], key[stays]
        np.maximum.at(claim, face, key)
        won = claim[face] == key
        winning[slot[~won]] = False
        slot, face = slot[won], face[won]
        # One entry per face (after the claims each face has one owner).
        entries = np.arange(face.size)
        self.scratch[face] = entries
        single = self.scratch[face] == entries
        slot, face = slot[single], face[single]
        alive = winning[slot]
        return slot[alive], face[alive]

    def _separate(self, contest, region_slot, region_face):
        """The winners' regions; of two regions that touch (share an edge), only the higher stays."""
        winning = contest.winning
        live = winning[region_slot]
        region_slot, region_face = region_slot[live], region_face[live]
        neighbours = self.nbr[region_face]
        neighbour_claims = self.claim[neighbours]
        other = (neighbour_claims >= contest.base) & (neighbour_claims != contest.key[region_slot][:, None])
        if other.any():
            row, col = np.nonzero(other)
            mine = region_slot[row]
            theirs = contest.slot_of_priority[neighbour_claims[row, col] - contest.base]
            both = winning[theirs]
            mine, theirs = mine[both], theirs[both]
            winning[np.where(contest.priority[mine] < contest.priority[theirs], mine, theirs)] = False
            live = winning[region_slot]
            region_slot, region_face = region_slot[live], region_face[live]
            neighbours = neighbours[live]
            neighbour_claims = neighbour_claims[live]
        return _Regions(region_slot, region_face, neighbours, neighbour_claims)

    def _horizon(self, contest, regions):
        """The region edges whose far side is not in the region, and the regions' corners."""
        across = regions.neighbour_claims != contest.key[regions.slot][:, None]
        row, col = across.nonzero()
        corners = self.tri[regions.face]
        horizon = _Horizon(slot=regions.slot[row], inner=regions.face[row], start=corners[row, col],
                           end=corners[row, (col + 1) % 3], beyond=regions.neighbours[row, col])
        return horizon, corners

    def _keep_disks(self, contest, regions, horizon, corners):
        """Drop the regions that are not a disk with a simple horizon.

        Always a disk in exact arithmetic; within the tolerance a face may
        be missed.  A disk of F triangles, H horizon edges and V vertices
        has Euler characteristic V - (3F + H) / 2 + F = 1, and a simple
        horizon leaves each of its vertices once.
        """
        count, candidates = self.count, contest.active.size
        region_faces = np.bincount(regions.slot, minlength=candidates)
        horizon_edges = np.bincount(horizon.slot, minlength=candidates)
        region_vertices = _distinct_per_group(regions.slot.repeat(3), corners.ravel(), count, candidates)
        simple = _distinct_per_group(horizon.slot, horizon.start, count, candidates) == horizon_edges
        disk = (2 * region_vertices - region_faces - horizon_edges == 2) & simple & (horizon_edges >= 3)
        winning = contest.winning
        failed = winning & ~disk
        if failed.any():
            self._failed(contest.active[failed])
            winning &= disk
            keep = winning[horizon.slot]
            horizon = _Horizon(*(field[keep] for field in horizon))
            keep = winning[regions.slot]
            regions = _Regions(*(field[keep] for field in regions))
        return horizon, regions

    def _failed(self, faces):
        """Count a failed region check against ``faces``; a third failure gives up."""
        tries = self.tries[faces] + 1
        self.tries[faces] = tries
        if (tries >= 3).any():
            # Three thresholds failed: rounding cannot tell which faces the
            # point sees at this tolerance (the caller retries with a larger
            # one rather than lose a point that may be outside).
            raise DegenerateGeometryError(
                "a point's visible faces do not form a disk at this tolerance")

    def _insert(self, contest, horizon, regions):
        """Replace each region by the cone from its apex to its horizon."""
        order = horizon.slot.argsort(kind="stable")
        horizon = _Horizon(*(field[order] for field in horizon))
        new = self._add_cones(contest.apex, horizon)
        self.alive[regions.face] = False
        self._pass_outside_sets(contest, horizon, regions, new)

    def _add_cones(self, apex, horizon):
        """New faces (edge start, edge end, apex), linked to each other and beyond the horizon.

        ``horizon`` is sorted by candidate, so each cone's faces are
        consecutive.  Returns the new face ids.
        """
        count = self.count
        slot, start, end, beyond = horizon.slot, horizon.start, horizon.end, horizon.beyond
        first, last = self.nF, self.nF + slot.size
        new = np.arange(first, last)
        tri, nbr = self.tri[first:last], self.nbr[first:last]
        tri[:, 0], tri[:, 1], tri[:, 2] = start, end, apex[slot]
        nbr[:, 0] = beyond
        # The slot of the deleted face in each face beyond the horizon.
        across = self.nbr[beyond]
        back = np.where(across[:, 0] == horizon.inner, 0, np.where(across[:, 1] == horizon.inner, 1, 2))
        self.nbr[beyond, back] = new
        # Within a cone, the face after an edge starts where the edge ends;
        # the horizon is a simple loop, so the face before is its inverse.
        start_keys = slot * count + start
        by_start = start_keys.argsort()
        after = by_start[start_keys[by_start].searchsorted(slot * count + end)]
        nbr[:, 1] = new[after]
        nbr[after, 2] = new
        self.alive[first:last] = True
        self.cand[first:last] = -1
        self.pcount[first:last] = 0
        self.tries[first:last] = 0
        self.claim[first:last] = -1
        self.nF = last
        self.nx[first:last], self.ny[first:last], self.nz[first:last], self.w[first:last] = _triangle_planes(
            self.xs, self.ys, self.zs, tri.T)
        return new

    def _pass_outside_sets(self, contest, horizon, regions, new):
        """Give the deleted faces' outside points to the new faces of the same apex.

        A point still outside goes to the new face it is farthest above;
        the others are inside now and discarded.
        """
        counts = self.pcount[regions.face]
        pid = self.buffer[_ranges(self.pstart[regions.face], counts)]
        owner = regions.slot.repeat(counts)
        self.pcount[regions.face] = 0
        self.cand[regions.face] = -1
        mine = (pid != contest.apex[owner]).nonzero()[0]
        pid, owner = pid[mine], owner[mine]
        if pid.size == 0:
            return
        first_new = np.full(contest.active.size, -1, dtype=np.int64)
        starts = _group_starts(horizon.slot)
        first_new[horizon.slot[starts]] = new[starts]
        cone = np.bincount(horizon.slot, minlength=contest.active.size)
        fan = cone[owner]
        pair_face = _ranges(first_new[owner], fan)
        # Each point's coordinates gathered once and repeated over its fan
        # (the same numbers as gathering them per pair, read in order).
        dist = self.nx[pair_face] * self.xs[pid].repeat(fan)
        dist += self.ny[pair_face] * self.ys[pid].repeat(fan)
        dist += self.nz[pair_face] * self.zs[pid].repeat(fan)
        dist += self.w[pair_face]
        point_starts = fan.cumsum() - fan
        first, best = _first_max(dist, point_starts)
        keep = best > self.eps
        self._store(pid[keep], pair_face[first][keep], best[keep])

    def triangles(self):
        """The live faces (f, 3) and their neighbour links (f, 3), renumbered from 0."""
        live = self.alive[:self.nF].nonzero()[0]
        renumber = np.full(self.nF, -1, dtype=np.int64)
        renumber[live] = np.arange(live.size)
        return self.tri[live], renumber[self.nbr[live]]


def _distinct_per_group(group, values, span, groups):
    """Number of distinct ``values`` (each < ``span``) in every group 0 .. groups - 1."""
    keys = group * span + values
    keys.sort()
    first = np.empty(keys.size, dtype=bool)
    first[:1] = True
    np.not_equal(keys[1:], keys[:-1], out=first[1:])
    return np.bincount(keys[first] // span, minlength=groups)


def _quickhull_3d(array, frame, progress=None):
    """The quickhull builder for ``_escalating``: a checked-ready hull and its face groups.

    The ridge-parallel incremental hull (``_ridges``) is tried first; it
    gives a hull already checked, or leaves the input to the quickhull when
    more than :data:`_RIDGE_POINTS` points lie outside the hull of the
    extreme points or its decisions are inconsistent.
    """
    X, eps = frame.X, frame.eps
    extremes = _extreme_indices(X)
    dimension, simplex = _spread(X, eps, extremes)
    if dimension < 3:
        return _low_dimensional(array, frame, dimension, simplex, _quickhull_2d)
    # Visibility is decided at the (finer) build tolerance, coplanarity at
    # the requested one: see _hull._escalating.
    build_eps = eps if frame.build_eps is None else frame.build_eps
    progress = _never_back(progress)
    hull = _checked_ridge_hull(array, frame, build_eps, simplex, extremes, progress)
    if hull is not None:
        return hull
    hull = _Quickhull(X, build_eps, simplex)
    # The hull of the extreme points first: one pass over all points then
    # drops every point inside it, most of a solid cloud.
    others = np.setdiff1d(extremes, simplex)
    if others.size:
        hull.assign(others)
        hull.run()
    hull.assign(progress=progress)
    hull.run(progress)
    tri, nbr = hull.triangles()
    del hull            # its face arrays hold ~2.5 faces per point: free them before merging
    vertex_ids, rings = _polygons(X, tri, nbr, eps)
    del tri, nbr
    return _assemble(array, frame, 3, vertex_ids, rings, with_groups=True)


# Up to this many points outside the extremes' hull the ridge-parallel
# incremental hull builds the hull: it needs a few dozen numpy passes where
# the quickhull needs hundreds.  But every triangle keeps all the points
# its plane has below them (some 80 per point of a sphere over the whole
# build, against the quickhull's one set per point), so past this the
# quickhull is as fast and needs a tenth of the memory.
_RIDGE_POINTS = 50_000


def _checked_ridge_hull(array, frame, build_eps, simplex, extremes, progress):
    """The hull by ``_ridges``, if its decisions are consistent and the result planar and convex; else None."""
    try:
        built = _ridge_hull(frame.X, build_eps, simplex, extremes, _RIDGE_POINTS, progress)
        if built is None:
            return None
        vertex_ids, rings = _polygons(frame.X, *built, frame.eps)
    except (_Inconsistent, DegenerateGeometryError):
        return None
    hull, groups = _assemble(array, frame, 3, vertex_ids, rings, with_groups=True)
    return hull if _consistent(hull, groups, frame) else None


def _never_back(progress):
    """``progress`` that never reports less done than it already has (the quickhull may restart the count)."""
    if progress is None:
        return None
    reached = [0]

    def forward(done, total):
        reached[0] = max(reached[0], done)
        return progress(reached[0], total)

    return forward
