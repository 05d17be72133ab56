"""The fast hull method: a quickhull that inserts many points per numpy pass.

Faces are triangles with neighbour links; one round offers every face's
farthest outside point, grows the offered points' visible regions
together, keeps those that cannot interfere and inserts them all at once
(Parent B.2.10 builds the same hull by gift wrapping, one face at a time).
"""

from typing import NamedTuple

import numpy as np

from .._arrays import row_blocks, vector_norm
from ..errors import DegenerateGeometryError
from ._faces import _polygons
from ._grouped import _first_max, _group_starts, _ranges
from ._hull_frame import _NUMBERS_PER_ROW, _extreme_indices, _plane_normal, _spread
from ._hull_result import _assemble
from ._planar import _low_dimensional, _quickhull_2d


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
        keep = np.flatnonzero(self.alive[:self.nF])
        capacity = self.capacity
        if keep.size + extra > capacity * 4 // 5:
            capacity = max(64, (keep.size + extra) * 5 // 4)
        renumber = np.full(self.nF, -1, dtype=np.int64)
        renumber[keep] = np.arange(keep.size)
        old = {name: getattr(self, name)[keep] for name in self._FIELDS}
        old["nbr"] = renumber[old["nbr"]]
        self._allocate(capacity)
        n = keep.size
        for name, values in old.items():
            getattr(self, name)[:n] = values
        self.claim[:n] = -1
        self.nF = n
        return renumber

    def _planes(self, ids):
        """Store the planes of faces ``ids`` from their corners."""
        T = np.take(self.tri, ids, axis=0).T
        take = np.take
        ax, bx, cx = take(self.xs, T)
        ay, by, cy = take(self.ys, T)
        az, bz, cz = take(self.zs, T)
        # The cross product of the two edges at the corner opposite the
        # longest edge: its rounding, relative to the area, is the smallest
        # of the three choices (a sliver's normal would otherwise tilt by
        # rounding * long / short edge).
        abx, aby, abz = bx - ax, by - ay, bz - az
        bcx, bcy, bcz = cx - bx, cy - by, cz - bz
        cax, cay, caz = ax - cx, ay - cy, az - cz
        lab = abx * abx + aby * aby + abz * abz
        lbc = bcx * bcx + bcy * bcy + bcz * bcz
        lca = cax * cax + cay * cay + caz * caz
        at_c = (lab >= lbc) & (lab >= lca)            # ab longest: corner c
        at_a = ~at_c & (lbc >= lca)                   # bc longest: corner a
        # Edges leaving the chosen corner, in the face's cyclic order.
        ux = np.where(at_c, cax, np.where(at_a, abx, bcx))
        uy = np.where(at_c, cay, np.where(at_a, aby, bcy))
        uz = np.where(at_c, caz, np.where(at_a, abz, bcz))
        vx = np.where(at_c, -bcx, np.where(at_a, -cax, -abx))
        vy = np.where(at_c, -bcy, np.where(at_a, -cay, -aby))
        vz = np.where(at_c, -bcz, np.where(at_a, -caz, -abz))
        n = np.stack([uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx], axis=1)
        length = vector_norm(n)
        # A face without area gets no plane: it sees nothing and is never
        # visible, so a region around it fails its check and is widened.
        n /= np.where(length > 0, length, np.inf)[:, None]
        nx, ny, nz = n[:, 0], n[:, 1], n[:, 2]
        self.nx[ids], self.ny[ids], self.nz[ids] = nx, ny, nz
        self.w[ids] = -(nx * (ax + bx + cx) + ny * (ay + by + cy) + nz * (az + bz + cz)) / 3.0

    def _distance(self, faces, points):
        """Signed distances of ``points`` above the planes of ``faces`` (pairwise)."""
        take = np.take
        d = take(self.nx, faces) * take(self.xs, points)
        d += take(self.ny, faces) * take(self.ys, points)
        d += take(self.nz, faces) * take(self.zs, points)
        d += take(self.w, faces)
        return d

    def _store(self, pid, face, dist):
        """Append outside sets (points grouped by face) and pick candidates."""
        if pid.size == 0:
            return
        order = np.argsort(face, kind="stable")
        pid, face, dist = pid[order], face[order], dist[order]
        starts = _group_starts(face)
        faces = face[starts]
        counts = np.diff(np.append(starts, pid.size))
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
        live = np.flatnonzero(self.pcount[:self.nF] > 0)
        counts = self.pcount[live]
        kept = self.buffer[_ranges(self.pstart[live], counts)]
        size = self.buffer.size
        while kept.size + extra > size // 2:
            size *= 2
        self.buffer = np.empty(size, dtype=np.int64)
        self.buffer[:kept.size] = kept
        self.pstart[live] = np.cumsum(counts) - counts
        self.used = kept.size

    def assign(self, ids=None, progress=None):
        """Give each point (all, or ``ids``) to the face it is farthest outside.

        ``progress`` (optional) is called as in :meth:`run`, here with the
        points tested so far counting as a tenth of the work.
        """
        faces = np.flatnonzero(self.alive[:self.nF])
        normals = np.vstack([self.nx[faces], self.ny[faces], self.nz[faces]])
        shifts = self.w[faces]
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
            dist = block @ normals
            dist += shifts
            best = np.max(dist, axis=1)
            keep = np.flatnonzero(best > self.eps)
            if keep.size:
                which = np.argmax(dist[keep], axis=1)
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
        active = np.flatnonzero(self.pcount[:self.nF] > 0)
        count = active.size
        tries = self.tries[active]
        # A region that failed its check is regrown with a laxer threshold:
        # faces within the tolerance of the point join it.
        threshold = np.where(tries == 0, self.eps, np.where(tries == 1, 0.0, -self.eps))
        priority = self.rng.permutation(count) + 1
        slot_of_priority = np.empty(count + 1, dtype=np.int64)
        slot_of_priority[priority] = np.arange(count)
        base = np.int64(self.round) << np.int64(32)
        face_priority = np.zeros(self.nF, dtype=np.int64)
        face_priority[active] = priority
        winning = priority > np.max(np.take(face_priority, self.nbr[active]), axis=1)
        return _Contest(active, self.cand[active], threshold, priority, slot_of_priority,
                        base, base + priority, winning)

    def _grow_regions(self, contest):
        """Grow the local maxima's visible regions breadth-first, one ring per pass.

        Returns the (candidate slot, face) pairs claimed, losers included.
        """
        slot = np.flatnonzero(contest.winning)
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
        take, claim, winning = np.take, self.claim, contest.winning
        slot = np.repeat(slot, 3)
        face = take(self.nbr, face, axis=0).ravel()
        key = take(contest.key, slot)
        held = take(claim, face)
        fresh = held != key
        slot, face, key, held = slot[fresh], face[fresh], key[fresh], held[fresh]
        visible = self._distance(face, take(contest.apex, slot)) > take(contest.threshold, slot)
        slot, face, key, held = slot[visible], face[visible], key[visible], held[visible]
        this_round = held >= contest.base
        lost = this_round & (held > key)
        winning[slot[lost]] = False
        beaten = this_round & ~lost
        winning[contest.slot_of_priority[held[beaten] - contest.base]] = False
        stays = ~lost
        slot, face, key = slot[stays], face[stays], key[stays]
        np.maximum.at(claim, face, key)
        won = take(claim, face) == key
        winning[slot[~won]] = False
        slot, face = slot[won], face[won]
        # One entry per face (after the claims each face has one owner).
        entries = np.arange(face.size)
        self.scratch[face] = entries
        single = take(self.scratch, face) == entries
        slot, face = slot[single], face[single]
        alive = take(winning, slot)
        return slot[alive], face[alive]

    def _separate(self, contest, region_slot, region_face):
        """The winners' regions; of two regions that touch (share an edge), only the higher stays."""
        take, winning = np.take, contest.winning
        live = take(winning, region_slot)
        region_slot, region_face = region_slot[live], region_face[live]
        neighbours = take(self.nbr, region_face, axis=0)
        neighbour_claims = take(self.claim, neighbours)
        other = (neighbour_claims >= contest.base) & (neighbour_claims != take(contest.key, region_slot)[:, None])
        if other.any():
            row, col = np.nonzero(other)
            mine = region_slot[row]
            theirs = contest.slot_of_priority[neighbour_claims[row, col] - contest.base]
            both = winning[theirs]
            mine, theirs = mine[both], theirs[both]
            winning[np.where(contest.priority[mine] < contest.priority[theirs], mine, theirs)] = False
            live = take(winning, region_slot)
            region_slot, region_face = region_slot[live], region_face[live]
            neighbours = neighbours[live]
            neighbour_claims = neighbour_claims[live]
        return _Regions(region_slot, region_face, neighbours, neighbour_claims)

    def _horizon(self, contest, regions):
        """The region edges whose far side is not in the region, and the regions' corners."""
        across = regions.neighbour_claims != np.take(contest.key, regions.slot)[:, None]
        row, col = np.nonzero(across)
        corners = np.take(self.tri, regions.face, axis=0)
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
        corner_keys = np.unique(np.repeat(regions.slot, 3) * count + corners.ravel())
        region_vertices = np.bincount(corner_keys // count, minlength=candidates)
        start_keys = np.unique(horizon.slot * count + horizon.start)
        simple = np.bincount(start_keys // count, minlength=candidates) == horizon_edges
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
        if np.any(tries >= 3):
            # Three thresholds failed: rounding cannot tell which faces the
            # point sees at this tolerance (the caller retries with a larger
            # one rather than lose a point that may be outside).
            raise DegenerateGeometryError(
                "a point's visible faces do not form a disk at this tolerance")

    def _insert(self, contest, horizon, regions):
        """Replace each region by the cone from its apex to its horizon."""
        order = np.argsort(horizon.slot, kind="stable")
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
        new = self.nF + np.arange(slot.size)
        self.tri[new, 0] = start
        self.tri[new, 1] = end
        self.tri[new, 2] = apex[slot]
        self.nbr[new, 0] = beyond
        back = np.argmax(self.nbr[beyond] == horizon.inner[:, None], axis=1)
        self.nbr[beyond, back] = new
        # Within a cone, the face after an edge starts where the edge ends.
        start_keys = slot * count + start
        by_start = np.argsort(start_keys)
        self.nbr[new, 1] = new[by_start[np.searchsorted(start_keys[by_start], slot * count + end)]]
        end_keys = slot * count + end
        by_end = np.argsort(end_keys)
        self.nbr[new, 2] = new[by_end[np.searchsorted(end_keys[by_end], start_keys)]]
        self.alive[new] = True
        self.cand[new] = -1
        self.pcount[new] = 0
        self.tries[new] = 0
        self.claim[new] = -1
        self.nF += slot.size
        self._planes(new)
        return new

    def _pass_outside_sets(self, contest, horizon, regions, new):
        """Give the deleted faces' outside points to the new faces of the same apex.

        A point still outside goes to the new face it is farthest above;
        the others are inside now and discarded.
        """
        counts = self.pcount[regions.face]
        pid = self.buffer[_ranges(self.pstart[regions.face], counts)]
        owner = np.repeat(regions.slot, counts)
        self.pcount[regions.face] = 0
        self.cand[regions.face] = -1
        mine = pid != np.take(contest.apex, owner)
        pid, owner = pid[mine], owner[mine]
        if pid.size == 0:
            return
        first_new = np.full(contest.active.size, -1, dtype=np.int64)
        starts = _group_starts(horizon.slot)
        first_new[horizon.slot[starts]] = new[starts]
        cone = np.bincount(horizon.slot, minlength=contest.active.size)
        fan = np.take(cone, owner)
        pair_face = _ranges(np.take(first_new, owner), fan)
        pair_point = np.repeat(pid, fan)
        dist = self._distance(pair_face, pair_point)
        point_starts = np.cumsum(fan) - fan
        first, best = _first_max(dist, point_starts)
        keep = best > self.eps
        self._store(pid[keep], pair_face[first][keep], best[keep])

    def triangles(self):
        """The live faces (f, 3) and their neighbour links (f, 3), renumbered from 0."""
        live = np.flatnonzero(self.alive[:self.nF])
        renumber = np.full(self.nF, -1, dtype=np.int64)
        renumber[live] = np.arange(live.size)
        return self.tri[live], renumber[self.nbr[live]]


def _quickhull_3d(array, frame, progress=None):
    """The quickhull builder for ``_escalating``: a checked-ready hull and its face groups."""
    X, eps = frame.X, frame.eps
    extremes = _extreme_indices(X)
    dimension, simplex = _spread(X, eps, extremes)
    if dimension < 3:
        return _low_dimensional(array, frame, dimension, simplex, _quickhull_2d)
    # Visibility is decided at the (finer) build tolerance, coplanarity at
    # the requested one: see _hull._escalating.
    hull = _Quickhull(X, eps if frame.build_eps is None else frame.build_eps, simplex)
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
