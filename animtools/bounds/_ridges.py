"""The hull method for meshes: incremental insertion with every ridge at once.

The points are inserted in a fixed order (pseudo-random, after the likely
vertices), and the result is exactly the hull that inserting them one
after another would build.  Each triangle keeps every point that sees it
(its conflict set) and the first of them in that order.  A ridge (the
edge between two triangles) needs only its two triangles to know what
happens to it next: if the first point of both sides is the same, the
ridge is buried; if one side's first point comes first, that side is
replaced by the triangle from the ridge to the point, whose conflict set
is drawn from the two old ones; if neither side has a point, the ridge
is final.  All ridges advance together, one numpy pass per step, and the
chains of dependent steps are short (O(log n) for n points in random
order), so a mesh of thousands of points is hulled in a few dozen
passes, where the quickhull, which must keep its insertions apart, needs
hundreds.  This is the dependence structure Blelloch, Gu,
Shun and Sun found in randomized incremental hulls ("Randomized
incremental convex hull is highly parallel", 2020).

Most of a mesh's points lie inside its hull, and carrying each through
every conflict set it enters costs more than the hull itself.  So after
the hull of the extreme points the builder goes in levels: the farthest
point above each face (a vertex of the final hull) is inserted while the
other points ride along passive, tested against the new triangles but
never inserted; the points the grown hull swallows drop out after a few
tests, and once few are left (or a level swallows few, as on a sphere
where every point is a vertex) the rest are inserted.  Exact copies of a
point are dropped before any of this: they take the same decisions as
the first occurrence, which alone can be a vertex.

Near-degenerate input can make the visibility decisions, taken at a
tolerance, contradict each other (a point's visible triangles not forming
a disk).  The builder checks this for every inserted point and raises
:class:`_Inconsistent`; the caller then uses the quickhull, which repairs
such regions.
"""

import functools

import numpy as np

from .._arrays import row_blocks
from ._grouped import _group_starts, _ranges
from ._hull_frame import _plane_normal, _plane_products, _triangle_planes


class _Inconsistent(Exception):
    """Visibility decisions at the tolerance broke the incremental hull."""


# Constants of a 64-bit multiply-xorshift mix: an order that looks random
# but depends only on the coordinates.
_MIX = tuple(np.uint64(c) for c in (0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F, 0x165667B19E3779F9,
                                     0xBF58476D1CE4E5B9))


@functools.lru_cache(maxsize=32)
def _triples(count):
    """All index triples i < j < k below ``count``, as three arrays."""
    index = np.arange(count)
    i, j, k = np.nonzero((index[:, None, None] < index[None, :, None]) & (index[None, :, None] < index[None, None, :]))
    return i, j, k


def _coordinate_keys(points):
    """A 64-bit hash of each of ``points`` (k, 3); equal coordinates hash alike (-0.0 as 0.0)."""
    bits = np.ascontiguousarray(points + 0.0).view(np.uint64)
    key = bits[:, 0] * _MIX[0]
    key ^= bits[:, 1] * _MIX[1]
    key ^= bits[:, 2] * _MIX[2]
    key ^= key >> np.uint64(29)
    key *= _MIX[3]
    key ^= key >> np.uint64(32)
    return key


def _folded_keys(points):
    """A 64-bit hash of each of ``points`` (k, 3) that separates round coordinates too (-0.0 as 0.0).

    Each coordinate's bits are folded down before they are multiplied in:
    round numbers (a mesh's grid, float32 values) carry their information
    in the high bits, which a product alone never moves to the low ones,
    so :func:`_coordinate_keys` gives many of them one key.
    """
    bits = np.ascontiguousarray(points + 0.0).view(np.uint64)
    key = np.zeros(bits.shape[0], dtype=np.uint64)
    for column in range(3):
        key ^= bits[:, column]
        key ^= key >> np.uint64(31)
        key *= _MIX[column]
    key ^= key >> np.uint64(29)
    key *= _MIX[3]
    key ^= key >> np.uint64(32)
    return key


def _insertion_order(points):
    """A pseudo-random order of ``points`` (k, 3), fixed by their coordinates.

    Equal points hash alike and the sort is stable, so duplicates stay in
    input order: the first occurrence is inserted first and its copies,
    then on the hull, are never inserted.
    """
    return _coordinate_keys(points).argsort(kind="stable")


# Bits of the bucket table that looks for equal coordinates.
_COPY_TABLE_BITS = 18


def _later_copies(X, candidates):
    """The ``candidates`` (ascending indices into X) whose coordinates an earlier candidate has.

    A copy is never a vertex (the first occurrence is) and takes exactly
    the decisions of its original, so it can be dropped before the work;
    a hash collision between different points only keeps a copy.
    """
    key = _folded_keys(X[candidates])
    # Only keys that share a bucket of a small table can be equal: the
    # full sort runs on those few.
    bucket = (key >> np.uint64(64 - _COPY_TABLE_BITS)).astype(np.intp)
    crowded = (np.bincount(bucket, minlength=1 << _COPY_TABLE_BITS)[bucket] > 1).nonzero()[0]
    if not crowded.size:
        return candidates[:0]
    candidates, key = candidates[crowded], key[crowded]
    # Sorted by key, indices ascending within a run of equal keys: each
    # member against the run's first.  A member that differs (a hash
    # collision) starts a run of its own in the next round.
    order = key.argsort(kind="stable")
    key, candidates = key[order], candidates[order]
    copies = []
    for _ in range(_COLLISION_ROUNDS):
        starts = _group_starts(key)
        counts = np.diff(np.append(starts, key.size))
        first = candidates[starts].repeat(counts)
        equal = (X[candidates] == X[first]).all(axis=1)
        copies.append(candidates[equal & (candidates != first)])
        other = (~equal).nonzero()[0]
        if not other.size:
            break
        key, candidates = key[other], candidates[other]
    return np.sort(np.concatenate(copies))


# Rounds of _later_copies: a copy is missed only where this many different
# points share its key.
_COLLISION_ROUNDS = 4


class _RidgeHull:
    """Triangles with conflict sets, advanced one step per ridge per pass.

    Points are numbered in insertion order (0 first).  A point not yet
    given a place in that order is passive, numbered ``passive`` (the
    number of input points) plus its index: it rides in the conflict sets
    but is never inserted, and a triangle whose first point is passive
    stays (see :meth:`_pass`).  ``none`` (larger than every number) is the
    first point of an empty conflict set.  A ridge task ``(t1, t2, a, b)``
    is the edge a -> b of triangle t1 and b -> a of t2.  The two other edges of a new triangle (a, b, p) are
    half-ridges keyed by the apex p and their other end, and become tasks
    when p's neighbouring triangle across them appears.
    """

    def __init__(self, eps, count):
        self.eps = eps
        self.passive = count
        self.none = 2 * count
        self.count = 0               # triangles made so far
        self._allocate(64)
        self.buffer = np.empty(1024, dtype=np.int64)
        self.used = 0
        # The history the disk check needs: each new triangle's successor
        # around its apex.
        self.after_in, self.after_out = [], []
        self.pending = (np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64))
        self.settled = []

    def _allocate(self, capacity):
        """Room for ``capacity`` triangles, keeping those made so far."""
        old = getattr(self, "tri", None)
        self.capacity = capacity
        fields = {"tri": ((capacity, 3), np.int64), "nx": (capacity, np.float64), "ny": (capacity, np.float64),
                  "nz": (capacity, np.float64), "w": (capacity, np.float64), "cstart": (capacity, np.int64),
                  "ccount": (capacity, np.int64), "cmin": (capacity, np.int64), "maker": (capacity, np.int64)}
        for name, (shape, dtype) in fields.items():
            array = np.empty(shape, dtype=dtype)
            if old is not None:
                array[:self.count] = getattr(self, name)[:self.count]
            setattr(self, name, array)

    def set_points(self, X, order):
        """The coordinates by number: ``X[order]`` first, then every point of X by its passive number."""
        if not hasattr(self, "xs"):
            self.xs, self.ys, self.zs = (np.empty(self.none) for _ in range(3))
            for column, values in enumerate((self.xs, self.ys, self.zs)):
                values[self.passive:] = X[:, column]
            self.numbered = 0
        # The order only grows: the numbers given before keep their points.
        added = order[self.numbered:]
        for column, values in enumerate((self.xs, self.ys, self.zs)):
            values[self.numbered:order.size] = X[added, column]
        self.numbered = order.size

    def _add_triangles(self, tri, maker):
        """Append triangles (k, 3) with their planes; returns their ids.

        ``maker`` is the apex point that made them, -1 for the seed.
        """
        first, k = self.count, tri.shape[0]
        if first + k > self.capacity:
            self._allocate(max(2 * self.capacity, first + k))
        end = first + k
        self.tri[first:end] = tri
        self.maker[first:end] = maker
        self.cmin[first:end] = self.none
        self.ccount[first:end] = 0
        self.nx[first:end], self.ny[first:end], self.nz[first:end], self.w[first:end] = _triangle_planes(
            self.xs, self.ys, self.zs, tri.T)
        self.count = end
        return np.arange(first, end)

    def _distance(self, triangles, points):
        """Signed distances of ``points`` above the planes of ``triangles`` (pairwise)."""
        d = self.nx[triangles] * self.xs[points]
        d += self.ny[triangles] * self.ys[points]
        d += self.nz[triangles] * self.zs[points]
        d += self.w[triangles]
        return d

    def _store(self, ids, owner, point, counts=None):
        """Conflict sets of triangles ``ids``: ``point`` grouped by ``owner`` (positions in ids)."""
        k = ids.size
        if counts is None:
            counts = np.bincount(owner, minlength=k)
        size = point.size
        if self.used + size > self.buffer.size:
            grown = np.empty(max(2 * self.buffer.size, 2 * (self.used + size)), dtype=np.int64)
            grown[:self.used] = self.buffer[:self.used]
            self.buffer = grown
        starts = counts.cumsum() - counts
        self.buffer[self.used:self.used + size] = point
        self.cstart[ids] = starts + self.used
        self.ccount[ids] = counts
        least = np.full(k, self.none, dtype=np.int64)
        filled = (counts > 0).nonzero()[0]
        if filled.size:
            least[filled] = np.minimum.reduceat(point, starts[filled])
        self.cmin[ids] = least
        self.used += size

    def seed(self, a, b, c, d):
        """The tetrahedron on points a, b, c, d, with d behind the plane of a, b, c.

        Its six ridges wait for :meth:`restart` to become the first tasks.
        """
        tri = np.array([[a, b, c], [b, a, d], [c, b, d], [a, c, d]], dtype=np.int64)
        self._add_triangles(tri, -1)
        across = ((1, 2, 3), (0, 3, 2), (0, 1, 3), (0, 2, 1))
        ridges = [(f, g, tri[f, s], tri[f, (s + 1) % 3]) for f in range(4) for s, g in enumerate(across[f]) if f < g]
        self.settled = [tuple(np.array(field, dtype=np.int64) for field in zip(*ridges))]

    def seed_hull(self, count):
        """The hull of points 0 .. count - 1 at once, if they are in general position.

        Every triple is a candidate face; it is one when all other points
        lie farther than the tolerance below its plane (or all above: then
        it is turned round).  Returns False, and adds nothing, when a plane
        with no point beyond it holds a fourth point within the tolerance
        or the faces found do not close: the points are then inserted pass
        by pass.
        """
        i, j, k = _triples(count)
        px, py, pz = self.xs[:count], self.ys[:count], self.zs[:count]
        ux, uy, uz = px[j] - px[i], py[j] - py[i], pz[j] - pz[i]
        vx, vy, vz = px[k] - px[i], py[k] - py[i], pz[k] - pz[i]
        normals = np.empty((3, i.size))
        normals[0], normals[1], normals[2] = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
        length = np.sqrt((normals * normals).sum(axis=0))
        spanned = length > 0
        normals /= np.where(spanned, length, 1.0)
        # Heights of every point over every triple's plane, (count, triples);
        # a triple's own corners come out within rounding of zero.
        height = px[:, None] * normals[0] + py[:, None] * normals[1] + pz[:, None] * normals[2]
        height -= normals[0] * px[i] + normals[1] * py[i] + normals[2] * pz[i]
        above = (height > self.eps).sum(axis=0)
        below = (height < -self.eps).sum(axis=0)
        others = count - 3
        face = spanned & ((above == others) | (below == others))
        flat = spanned & ((above == 0) | (below == 0)) & ~face
        if flat.any():
            return False
        # Counter-clockwise from outside: the others below.
        tri = np.stack((i, j, k), axis=1)[face]
        turn = (above[face] == others).nonzero()[0]
        tri[turn, 1], tri[turn, 2] = tri[turn, 2], tri[turn, 1].copy()
        if tri.shape[0] != 2 * count - 4:
            return False
        start = tri.ravel()
        end = tri[:, [1, 2, 0]].ravel()
        keys = start * count + end
        order = keys.argsort()
        twin = order[np.minimum(keys[order].searchsorted(end * count + start), keys.size - 1)]
        if (keys[twin] != end * count + start).any() or (keys[order][1:] == keys[order][:-1]).any():
            return False
        once = (start < end).nonzero()[0]
        self._add_triangles(tri, -1)
        self.settled = [(once // 3, twin[once] // 3, start[once], end[once])]
        return True

    def conflicts(self, points):
        """Which live triangles each of ``points`` (insertion numbers, ascending) sees.

        Returns ``(owner, point, height)``: positions among the live
        triangles (ascending; points ascending within each), the points,
        and how far above the plane each is.
        """
        live = (self.cmin[:self.count] >= self.passive).nonzero()[0]
        owners, found, heights = [], [], []
        for rows in row_blocks(points.size, max(1, live.size)):
            block = points[rows]
            d = self._distance(live[:, None], block[None, :])
            tri_pos, point_pos = np.divmod(np.flatnonzero(d > self.eps), block.size)
            owners.append(tri_pos)
            found.append(block[point_pos])
            heights.append(d[tri_pos, point_pos])
        if not owners:
            return (np.empty(0, dtype=np.int64),) * 2 + (np.empty(0),)
        owner = np.concatenate(owners)
        order = owner.argsort(kind="stable")
        return owner[order], np.concatenate(found)[order], np.concatenate(heights)[order]

    def restart(self, owner, point):
        """Give the live triangles the conflict sets ``owner``, ``point`` (see :meth:`conflicts`).

        The ridges of the current hull become the tasks again: the hull so
        far is that of the points numbered before these, and inserting
        these goes on from it.
        """
        if self.pending[0].size:
            raise _Inconsistent("a half-ridge was never matched")
        self.tasks = tuple(np.concatenate(field) for field in zip(*self.settled))
        self.settled = []
        live = (self.cmin[:self.count] >= self.passive).nonzero()[0]
        self._store(live, owner, point)

    def run(self, progress=None, points=0, total=0):
        """Advance all ridges until every one is final.

        ``progress(done, total)`` is called after every pass, ``done`` from
        a tenth of ``total`` up as the first point still to be inserted
        goes through the ``points`` in order.
        """
        while self.tasks[0].size:
            self._pass()
            if progress is not None and self.tasks[0].size:
                first = int(min(self.cmin[self.tasks[0]].min(), self.cmin[self.tasks[1]].min(), points))
                progress(total // 10 + (total - total // 10) * first // max(1, points), total)

    def _pass(self):
        """One step of every ridge task."""
        t1, t2, a, b = self.tasks
        m1, m2 = self.cmin[t1], self.cmin[t2]
        # Final for now when neither side has a point to insert (passive
        # points wait for a later restart); buried when both go to one point.
        settled = np.minimum(m1, m2) >= self.passive
        final = settled | (m1 == m2)
        if final.any():
            self.settled.append((t1[settled], t2[settled], a[settled], b[settled]))
            grow = (~final).nonzero()[0]
            t1, t2, a, b, m1, m2 = t1[grow], t2[grow], a[grow], b[grow], m1[grow], m2[grow]
            if not grow.size:
                self.tasks = (grow, grow, grow, grow)
                return
        # The side whose first point comes first is replaced.
        swap = m2 < m1
        if swap.any():
            t1, t2 = np.where(swap, t2, t1), np.where(swap, t1, t2)
            a, b = np.where(swap, b, a), np.where(swap, a, b)
            apex = np.minimum(m1, m2)
        else:
            apex = m1
        k = apex.size
        tri = np.empty((k, 3), dtype=np.int64)
        tri[:, 0], tri[:, 1], tri[:, 2] = a, b, apex
        new = self._add_triangles(tri, apex)
        self._new_conflicts(new, t1, t2)
        self._match_half_ridges(new, a, b, apex)
        tasks = self.tasks
        self.tasks = (np.concatenate((new, tasks[0])), np.concatenate((t2, tasks[1])),
                      np.concatenate((a, tasks[2])), np.concatenate((b, tasks[3])))

    def _new_conflicts(self, own, t1, t2):
        """Conflict sets of the new triangles ``own``: the points of both old sides that see them.

        A point that sees the new triangle sees t1 or t2.  Those of t1 are
        all taken; those of t2 only if they do not see t1 (the same test,
        bit for bit, that built t1's set), so no point is taken twice.
        """
        eps, k = self.eps, own.size
        # Interleaved, t1's set then t2's for each new triangle: the points
        # come out grouped by new triangle, in the order they are stored.
        counts = np.empty((k, 2), dtype=np.int64)
        counts[:, 0], counts[:, 1] = self.ccount[t1], self.ccount[t2]
        starts = np.empty((k, 2), dtype=np.int64)
        starts[:, 0], starts[:, 1] = self.cstart[t1], self.cstart[t2]
        per_new = counts[:, 0] + counts[:, 1]
        counts = counts.ravel()
        point = self.buffer[_ranges(starts.ravel(), counts)]
        # The new planes repeated over their pairs (read in order) rather
        # than gathered per pair: the same numbers, faster.
        d = self.nx[own].repeat(per_new) * self.xs[point]
        d += self.ny[own].repeat(per_new) * self.ys[point]
        d += self.nz[own].repeat(per_new) * self.zs[point]
        d += self.w[own].repeat(per_new)
        sees = (d > eps).nonzero()[0]
        # Run 2 s + 1 holds t2's points for new triangle s.
        run = np.arange(2 * k).repeat(counts)[sees]
        from_t2 = (run & 1).nonzero()[0]
        if from_t2.size:
            sees_t1 = self._distance(t1[run[from_t2] >> 1], point[sees[from_t2]]) > eps
            if sees_t1.any():
                keep = np.ones(sees.size, dtype=bool)
                keep[from_t2[sees_t1]] = False
                sees, run = sees[keep], run[keep]
        self._store(own, run >> 1, point[sees])

    def _match_half_ridges(self, new, a, b, apex):
        """Pair the new triangles' edges at their apex with those waiting; matches become tasks.

        Triangle (a, b, p) has b -> p (key (p, b), kind 0) and p -> a (key
        (p, a), kind 1); a kind-0 key meets the kind-1 key of the same
        pair.  A key seen twice with the same kind means a point's horizon
        passes a vertex twice: its visible region is no disk.
        """
        span = self.none
        keys = np.concatenate((self.pending[0], (apex * span + b) * 2, (apex * span + a) * 2 + 1))
        owners = np.concatenate((self.pending[1], new, new))
        order = keys.argsort()
        keys, owners = keys[order], owners[order]
        same = keys[1:] == keys[:-1]
        if same.any():
            raise _Inconsistent("a point's horizon passes a vertex twice")
        pair = ((keys[1:] >> 1) == (keys[:-1] >> 1)).nonzero()[0]
        lone = np.ones(keys.size, dtype=bool)
        lone[pair] = False
        lone[pair + 1] = False
        self.pending = (keys[lone], owners[lone])
        into, out = owners[pair], owners[pair + 1]
        base = keys[pair] >> 1
        point = base // span
        self.after_in.append(into)
        self.after_out.append(out)
        # Ridge v -> p of the triangle entering p, p -> v of the one leaving.
        self.tasks = (into, out, base - point * span, point)

    def triangles(self):
        """The final triangles (f, 3) and their neighbours (f, 3), after the disk checks.

        Raises _Inconsistent if some inserted point's visible triangles did
        not form a disk (:meth:`_check_disks`), or an edge was left unmatched.
        """
        if self.pending[0].size:
            raise _Inconsistent("a half-ridge was never matched")
        self._check_disks()
        count = self.count
        alive = (self.cmin[:count] >= self.passive).nonzero()[0]
        renumber = np.full(count, -1, dtype=np.int64)
        renumber[alive] = np.arange(alive.size)
        t1, t2, a, b = (np.concatenate(field) for field in zip(*self.settled))
        if t1.size * 2 != alive.size * 3:
            raise _Inconsistent("the final triangles do not close")
        tri = self.tri[alive]
        nbr = np.full((alive.size, 3), -1, dtype=np.int64)
        for triangle, start, other in ((renumber[t1], a, renumber[t2]), (renumber[t2], b, renumber[t1])):
            slot = (tri[triangle] == start[:, None]).argmax(axis=1)
            nbr[triangle, slot] = other
        if (nbr < 0).any():
            raise _Inconsistent("a final triangle lacks a neighbour")
        return tri, nbr

    def _check_disks(self):
        """Every inserted point replaced a disk of triangles by a cone (see :meth:`triangles`).

        The triangles a point replaced are those whose conflict sets it
        headed; its horizon passes no vertex twice (checked as the
        half-ridges met).  Any region of a sphere is a sphere with holes,
        one per boundary loop, so one loop makes it a disk: counting the
        loops the point's new triangles form around it is enough.
        """
        # Only numbered points are ever inserted: counts over them, not over X.
        count, points = self.count, self.numbered
        made = (self.maker[:count] >= 0).nonzero()[0]
        apex = self.maker[made]
        horizon = np.bincount(apex, minlength=points)
        replaced = np.bincount(self.cmin[:count][self.cmin[:count] < points], minlength=points)
        loops = self._horizon_loops(made, apex, points, int(horizon.max()) if horizon.size else 1)
        inserted = (horizon > 0) | (replaced > 0)
        if ((horizon[inserted] < 3) | (replaced[inserted] == 0) | (loops[inserted] != 1)).any():
            raise _Inconsistent("a point's visible triangles do not form a disk")

    def _horizon_loops(self, made, apex_group, groups, longest):
        """Number of loops the new triangles of each point form around it.

        ``apex_group`` is the group of each of the ``made`` triangles and
        ``longest`` bounds a loop's length.
        """
        successor = np.arange(self.count)
        if self.after_in:
            successor[np.concatenate(self.after_in)] = np.concatenate(self.after_out)
        # Each loop takes the smallest triangle id on it as its label.
        label = np.arange(self.count)
        step = successor
        for _ in range(int(np.ceil(np.log2(max(2, longest)))) + 1):
            label = np.minimum(label, label[step])
            step = step[step]
        heads = label[made] == made
        return np.bincount(apex_group[heads], minlength=groups)


def _ridge_hull(X, eps, simplex, extremes, limit, progress=None):
    """The hull of ``X`` by :class:`_RidgeHull`: triangles (f, 3) into X and their neighbours.

    The simplex and the other extreme points go first, so the hull of the
    extremes is built from them alone (:func:`_extremes_hull`); one pass
    over all points then finds those outside it.  The rest go in levels:
    the farthest point above each face (extreme in the face's direction,
    so a vertex of the final hull) is inserted while the others ride along
    passive in the conflict sets, so a point the grown hull swallows is
    dropped after a few tests, before it is carried from triangle to
    triangle; once few points are left per face, they all go, the farthest
    ones first and the others in their pseudo-random order.  Returns None,
    before the work that grows with them, if more than ``limit`` distinct
    points are outside the extremes' hull (a dense sphere: every triangle
    keeping all the points that see it then costs more than the
    quickhull's rounds).  Raises _Inconsistent when the visibility
    decisions contradict each other (the caller falls back to the
    quickhull).
    """
    n = X.shape[0]
    hull, order = _extremes_hull(X, eps, simplex, extremes)
    if _sampled_outside(hull, X) > _CLEARLY_OVER * limit:
        return None
    face, point, height = _seen_faces(hull, X)
    # Sets of points as masks over X: no sorting.
    outside = np.zeros(n, dtype=bool)
    outside[point] = True
    copies = _later_copies(X, outside.nonzero()[0])
    if copies.size:
        outside[copies] = False
        kept = outside[point].nonzero()[0]
        face, point, height = face[kept], point[kept], height[kept]
    if np.count_nonzero(outside) > limit:
        return None
    live_faces = int(face.max()) + 1 if face.size else 0
    pruning = True
    for level in range(_LEVELS + 1):
        final = (not pruning or level == _LEVELS
                 or np.count_nonzero(outside) <= _POINTS_PER_FACE * live_faces)
        farthest = _farthest_per_face(face, point, height, n)
        later = np.empty(0, dtype=np.int64)
        if final:
            outside[farthest] = False
            later = outside.nonzero()[0]
        order = _restart_with(hull, X, order, face, point, (farthest, later))
        if final:
            break
        hull.run()
        riding = np.count_nonzero(outside)
        face, point, height, live_faces = _waiting(hull)
        outside[:] = False
        outside[point] = True
        # Points on the final hull (a sphere) are not swallowed: once a
        # level drops few of the points riding along, carrying them
        # passive again costs more than inserting them.
        pruning = np.count_nonzero(outside) < _KEPT_FRACTION * riding
    if progress is not None:
        progress(n // 10, n)
    hull.run(progress, order.size, n)
    tri, nbr = hull.triangles()
    return order[tri], nbr


# Every this many points one is sampled to see whether far more than the
# limit lie outside the extremes' hull, and far more means this many times.
_SAMPLE_STRIDE = 16
_CLEARLY_OVER = 1.5


def _sampled_outside(hull, X):
    """About how many points of X lie outside the hull, from every :data:`_SAMPLE_STRIDE`-th.

    A dense sphere (every point outside) then goes to the quickhull
    without the full pass over its points; copies are not looked for, so
    a cloud of many copies over the limit does too.
    """
    if X.shape[0] < 64 * _SAMPLE_STRIDE:
        return 0
    live = (hull.cmin[:hull.count] >= hull.passive).nonzero()[0]
    normals = np.empty((live.size, 3))
    normals[:, 0], normals[:, 1], normals[:, 2] = hull.nx[live], hull.ny[live], hull.nz[live]
    limit = (hull.eps - hull.w[live])[:, None]
    outside = 0
    sample = X[::_SAMPLE_STRIDE]
    for rows in row_blocks(sample.shape[0], max(1, live.size // 8)):
        outside += int(np.count_nonzero((_plane_products(normals, sample[rows]) > limit).any(axis=0)))
    return outside * _SAMPLE_STRIDE


def _farthest_per_face(face, point, height, n):
    """The point farthest above each face (``face`` sorted), the first of equal ones; sorted, unique.

    Equal coordinates give equal heights bit for bit, so of duplicated
    points the first occurrence is taken.
    """
    if not point.size:
        return point
    starts = _group_starts(face)
    top = np.maximum.reduceat(height, starts)
    counts = np.diff(np.append(starts, face.size))
    candidate = np.where(height == top.repeat(counts), point, n)
    return np.unique(np.minimum.reduceat(candidate, starts))


def _waiting(hull):
    """The passive points in the live triangles' conflict sets after a level.

    Returns ``(face, point, height, live)``: positions among the live
    triangles (ascending), indices into X, heights above the planes taken
    as the builder takes them, and the number of live triangles.
    """
    live = (hull.cmin[:hull.count] >= hull.passive).nonzero()[0]
    counts = hull.ccount[live]
    number = hull.buffer[_ranges(hull.cstart[live], counts)]
    face = np.arange(live.size).repeat(counts)
    height = hull._distance(live[face], number)
    return face, number - hull.passive, height, live.size


def _extremes_hull(X, eps, simplex, extremes):
    """The :class:`_RidgeHull` of the extreme points, and their indices in insertion order.

    The simplex comes first (turned so its fourth point is behind the
    plane of the first three), then the other extremes.  In general
    position their hull is found at once (:meth:`_RidgeHull.seed_hull`);
    otherwise they are inserted into the simplex pass by pass.
    """
    a, b, c, d = simplex
    if (X[d] - X[a]) @ _plane_normal(X, a, b, c) > 0:
        b, c = c, b
    simplex = np.array([a, b, c, d], dtype=np.int64)
    others = np.setdiff1d(extremes, simplex)
    order = np.concatenate((simplex, others[_insertion_order(X[others])]))
    hull = _RidgeHull(eps, X.shape[0])
    hull.set_points(X, order)
    if not hull.seed_hull(order.size):
        hull.seed(0, 1, 2, 3)
        hull.restart(*hull.conflicts(np.arange(4, order.size))[:2])
        hull.run()
    return hull, order


def _restart_with(hull, X, order, face, point, groups):
    """Number the ``groups`` of points next (each in its pseudo-random order) and restart ``hull`` on them.

    ``face``, ``point`` are the pairs :func:`_seen_faces` or
    :func:`_waiting` found; they become the conflict sets, the points not
    numbered passive.  Returns the new insertion order.
    """
    inserted = np.concatenate([group[_insertion_order(X[group])] for group in groups])
    number = np.arange(hull.passive, hull.passive + X.shape[0])
    number[inserted] = np.arange(order.size, order.size + inserted.size)
    order = np.concatenate((order, inserted))
    hull.set_points(X, order)
    hull.restart(face, number[point])
    return order


# Levels of farthest points inserted before all the rest, and how many
# points per face may remain for the rest to go at once.
_LEVELS = 3
_POINTS_PER_FACE = 4
# Another level of farthest points runs only while the last one left fewer
# than this fraction of the points riding along outside.
_KEPT_FRACTION = 0.85


def _seen_faces(hull, X):
    """Which live faces each point of X sees, and how far above.

    Returns ``(face, point, height)`` sorted by face (positions among the
    live faces), points ascending within a face.  A matrix product per
    block finds the pairs; its rounding differs from the pairwise
    distances by ulps, so it only rules pairs out with a margin of half the
    tolerance, and the height of each pair left is then taken exactly as
    :meth:`_RidgeHull._distance` takes it (bit for bit, so the later tests
    on these points agree with it).
    """
    live = (hull.cmin[:hull.count] >= hull.passive).nonzero()[0]
    nx, ny, nz, w = hull.nx[live], hull.ny[live], hull.nz[live], hull.w[live]
    normals = np.empty((live.size, 3))
    normals[:, 0], normals[:, 1], normals[:, 2] = nx, ny, nz
    # The margin folded into the offsets: one comparison per product.
    limit = (hull.eps / 2 - w)[:, None]
    # X's coordinates by column (contiguous) sit behind the passive numbers.
    xs, ys, zs = (values[hull.passive:] for values in (hull.xs, hull.ys, hull.zs))
    faces, points, heights = [], [], []
    # Blocks of about a million products; most points see no face, and
    # only the pairs that may are taken one by one.
    for rows in row_blocks(X.shape[0], max(1, live.size // 8)):
        near = _plane_products(normals, X[rows]) > limit
        # A flat index and a division: several times faster than the
        # two-dimensional nonzero, the same pairs in the same order.
        f, j = np.divmod(np.flatnonzero(near), rows.stop - rows.start)
        if f.size == 0:
            continue
        j += rows.start
        d = nx[f] * xs[j]
        d += ny[f] * ys[j]
        d += nz[f] * zs[j]
        d += w[f]
        above = (d > hull.eps).nonzero()[0]
        faces.append(f[above])
        points.append(j[above])
        heights.append(d[above])
    if not faces:
        return np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64), np.empty(0)
    if len(faces) == 1:
        return faces[0], points[0], heights[0]
    face = np.concatenate(faces)
    order = face.argsort(kind="stable")
    return face[order], np.concatenate(points)[order], np.concatenate(heights)[order]
