"""Bounding spheres of Parent's Appendix B.2.10: Ritter's and the exact one.

* :func:`ritter_sphere` -- Ritter's approximate sphere exactly as Fig. B.23.
* :func:`minimal_sphere` -- the exact minimum enclosing sphere (Welzl's
  move-to-front, Gaertner's pivoting).
"""

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import row_blocks
from ._shared import _binary_exponent, _midpoint, _points, _query_points


class Sphere(NamedTuple):
    """A sphere (ball) ``|P - center| <= radius`` (B.2.10, "Bounding spheres").

    Returned by :func:`ritter_sphere` and :func:`minimal_sphere`.

    Attributes
    ----------
    center : (3,) ndarray
        The centre.
    radius : float
        The radius (0 for a single point).

    Examples
    --------
    >>> from animtools import bounds
    >>> ball = bounds.Sphere(np.zeros(3), 2.0)
    >>> round(ball.volume, 6)
    33.510322
    >>> ball.contains([[0.0, 0.0, 2.0], [1.5, 1.5, 0.0]]).tolist()
    [True, False]
    """

    center: np.ndarray
    radius: float

    @property
    def volume(self) -> float:
        """Volume ``4/3 pi r^3``."""
        return 4.0 / 3.0 * np.pi * self.radius ** 3

    def contains(self, points: npt.ArrayLike, tolerance: float = 0.0) -> np.ndarray:
        """Whether each point is within ``radius + tolerance`` of the centre.

        Parameters
        ----------
        points : (..., 3) array_like
            Points to test; NaN or inf raise InvalidInputError.
        tolerance : float, optional
            Distance added to the radius (default 0: every point the sphere
            was built from is inside).

        Returns
        -------
        (...) ndarray of bool
            True where the point is inside.
        """
        points = _query_points(points)
        return _sphere_distances(points, self.center) <= self.radius + tolerance


def _sphere_distances(points, center):
    """|P - C| in one fixed expression, shared by ``Sphere.contains`` and the constructors.

    Differences beyond 1e140 or below 1e-140 are scaled by a power of two
    first (exact, so the same bits as unscaled where both are in range).
    """
    d = points - center
    exponent = _binary_exponent(d)
    if not -465 < exponent < 465:
        d = np.ldexp(d, -exponent)
    distance = np.sqrt((d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]) + d[..., 2] * d[..., 2])
    return distance if -465 < exponent < 465 else np.ldexp(distance, exponent)


def _enclosing_radius(points, center, radius):
    """``radius``, raised if needed so ``Sphere.contains`` holds for every point.

    The constructions are exact in real arithmetic; this absorbs their last
    few ulps of rounding.
    """
    farthest = 0.0
    # Per row: the point, its difference from the centre and the squares.
    for rows in row_blocks(points.shape[0], 8):
        farthest = max(farthest, float(np.max(_sphere_distances(points[rows], center))))
    return max(float(radius), farthest)


def ritter_sphere(points: npt.ArrayLike) -> Sphere:
    """Ritter's approximate bounding sphere, as Fig. B.23 (errata: ``pli`` is ``p1i``).

    1. Find the points of minimum and maximum x, y and z (first occurrence,
       as the listing's strict comparisons).
    2. Of the three pairs take the most separated; the sphere on it as a
       diameter is the first guess.
    3. Visit every point in order; one outside moves the sphere towards it
       and grows it just enough: the new radius is the mean of the old one
       and the distance, so the old sphere stays inside the new one.

    The result is typically 5-20% larger than :func:`minimal_sphere`.  The
    arithmetic is the listing's, in float64; a final pass absorbs rounding
    (the listing prints "ERROR" there) so that every point is contained.

    Parameters
    ----------
    points : (n, 3) or (3,) array_like
        The point set, n >= 1.

    Returns
    -------
    Sphere
        A sphere containing every point.

    Raises
    ------
    InvalidInputError
        If ``points`` is empty, not (..., 3) numbers, or contains NaN or inf.

    Examples
    --------
    >>> from animtools import bounds
    >>> ball = bounds.ritter_sphere([[-1, 0, 0], [1, 0, 0], [0, 0.5, 0]])
    >>> ball.center.tolist(), ball.radius
    ([0.0, 0.0, 0.0], 1.0)
    """
    original = _points(points)
    # Run on points scaled by a power of two: exact, so the listing's
    # arithmetic is unchanged, but squared distances cannot overflow.
    exponent = _binary_exponent(original)
    points = np.ldexp(original, -exponent)
    (cx, cy, cz), rad = _ritter_grow(points, *_ritter_first_guess(points))
    center = np.ldexp(np.array([cx, cy, cz]), exponent)
    return Sphere(center=center, radius=_enclosing_radius(original, center, np.ldexp(rad, exponent)))


def _ritter_first_guess(points):
    """Fig. B.23 steps 1-2: centre (a 3-list) and squared radius of the sphere on the widest axis pair."""
    lows, highs = np.argmin(points, axis=0), np.argmax(points, axis=0)
    diam2 = -1.0
    p1i = p2i = 0
    for low, high in zip(lows, highs):
        d = points[low] - points[high]
        pair_diam2 = float(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        if pair_diam2 > diam2:
            diam2, p1i, p2i = pair_diam2, int(low), int(high)
    return ((points[p1i] + points[p2i]) / 2).tolist(), diam2 / 4


def _ritter_grow(points, center, rad2):
    """Fig. B.23 step 3: grow the sphere over every point outside it, in order.

    Sequential, but the sphere only changes at a point outside it, so the
    next such point is found by vectorised scans of 4096 points from the
    last one.  Returns the final centre (x, y, z) and radius.
    """
    cx, cy, cz = center
    rad = float(np.sqrt(rad2))
    x, y, z = (np.ascontiguousarray(points[:, j]) for j in range(3))
    n, start, block = points.shape[0], 0, 4096
    while start < n:
        stop = min(start + block, n)
        dx, dy, dz = x[start:stop] - cx, y[start:stop] - cy, z[start:stop] - cz
        outside = np.flatnonzero(dx * dx + dy * dy + dz * dz > rad2)
        if outside.size == 0:
            start = stop
            continue
        i = start + int(outside[0])
        px, py, pz = float(x[i]), float(y[i]), float(z[i])
        dx, dy, dz = px - cx, py - cy, pz - cz
        dist = float(np.sqrt(dx * dx + dy * dy + dz * dz))
        newrad = (rad + dist) / 2
        delta = dist - newrad
        cx = (newrad * cx + delta * px) / dist
        cy = (newrad * cy + delta * py) / dist
        cz = (newrad * cz + delta * pz) / dist
        rad = newrad
        rad2 = rad * rad
        start = i + 1
    return (cx, cy, cz), rad


# ---- exact minimal sphere -------------------------------------------------

# Relative size below which a new boundary point counts as lying in the
# affine hull of the others (Gaertner's "push fails"): its circumsphere
# would be unbounded or meaningless.
_AFFINE_TOLERANCE = 1e-12
# Relative excess (of r^2) a point must have to count as outside: rounding
# in d^2 - r^2 is a few ulps of r^2.
_EXCESS_TOLERANCE = 1e-13


def _circumsphere(boundary):
    """Centre and squared radius of the smallest sphere through 1-4 points.

    Points are Python 3-tuples.  With q_i = b_i - b_0, the centre
    b_0 + x lies in their affine hull and satisfies 2 q_i.x = |q_i|^2;
    a Gram-Schmidt basis of the q_i (twice orthogonalised) turns that into a
    triangular solve, and its pivots are the distances of each point from
    the hull of the previous ones, which detect affine dependence.  Returns
    None when the points are (numerically) affinely dependent.
    """
    b0 = boundary[0]
    if len(boundary) == 1:
        return b0, 0.0
    basis, rows, squares = [], [], []
    for b in boundary[1:]:
        q = [b[0] - b0[0], b[1] - b0[1], b[2] - b0[2]]
        qq = q[0] * q[0] + q[1] * q[1] + q[2] * q[2]
        v = list(q)
        coefficients = [0.0] * len(basis)
        for _ in range(2):
            for j, e in enumerate(basis):
                c = v[0] * e[0] + v[1] * e[1] + v[2] * e[2]
                coefficients[j] += c
                v = [v[0] - c * e[0], v[1] - c * e[1], v[2] - c * e[2]]
        norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) ** 0.5
        if not norm > _AFFINE_TOLERANCE * qq ** 0.5:
            return None
        basis.append([v[0] / norm, v[1] / norm, v[2] / norm])
        rows.append(coefficients + [norm])
        squares.append(qq)
    mu = []
    for row, qq in zip(rows, squares):
        mu.append((0.5 * qq - sum(r * m for r, m in zip(row, mu))) / row[-1])
    x = [sum(m * e[k] for m, e in zip(mu, basis)) for k in range(3)]
    return (b0[0] + x[0], b0[1] + x[1], b0[2] + x[2]), x[0] * x[0] + x[1] * x[1] + x[2] * x[2]


class _Ball:
    """Mutable state of the move-to-front solver: the current ball and its support."""

    __slots__ = ("center", "r2", "support")

    def __init__(self):
        self.center, self.r2, self.support = (0.0, 0.0, 0.0), -1.0, []


def _move_to_front(items, end, boundary, ball):
    """Welzl's algorithm with Gaertner's move-to-front heuristic.

    Computes the smallest ball enclosing ``items[:end]`` with ``boundary``
    on its surface.  ``items`` are (index, x, y, z) tuples, reordered in
    place so that support points drift to the front.  The recursion is over
    the boundary set, so its depth is at most 4 whatever the number of points.
    """
    if len(boundary) == 4:
        return
    k = 0
    while k < end:
        item = items[k]
        cx, cy, cz = ball.center
        dx, dy, dz = item[1] - cx, item[2] - cy, item[3] - cz
        if dx * dx + dy * dy + dz * dz - ball.r2 > _EXCESS_TOLERANCE * max(ball.r2, 0.0):
            pushed = boundary + [item]
            sphere = _circumsphere([p[1:] for p in pushed])
            if sphere is not None:
                ball.center, ball.r2 = sphere
                ball.support = [p[0] for p in pushed]
                _move_to_front(items, k, pushed, ball)
                items.insert(0, items.pop(k))
        k += 1


def _solve_small(items):
    """Exact minimal ball of a few hundred (index, x, y, z) items (reordered in place)."""
    ball = _Ball()
    _move_to_front(items, len(items), [], ball)
    return ball


def _spread_violators(dx, dy, dz, excess, outside, batch):
    """Up to ``batch`` outside points: the worst overall and the worst per direction cone.

    Taking only the farthest points would pick neighbours of one spot; one
    per cone (octant x dominant axis) spreads the batch around the sphere,
    which is what fixes the support in few rounds.
    """
    if outside.size <= batch:
        return outside
    e = excess[outside]
    half = batch // 2
    worst = outside[np.argpartition(e, -half)[-half:]]
    vx, vy, vz = dx[outside], dy[outside], dz[outside]
    cone = ((vx > 0) + 2 * (vy > 0) + 4 * (vz > 0)) * 3 + np.argmax(np.abs(np.stack((vx, vy, vz))), axis=0)
    order = np.argsort(-e, kind="stable")
    _, first = np.unique(cone[order], return_index=True)
    return np.unique(np.concatenate((worst, outside[order[first]])))


def minimal_sphere(points: npt.ArrayLike,
                   return_support: bool = False) -> Sphere | tuple[Sphere, np.ndarray]:
    """The smallest sphere enclosing a point set (exact up to rounding).

    The book (B.2.10, "Bounding spheres") calls the optimal sphere expensive
    and offers Ritter's method (:func:`ritter_sphere`) instead; this is the
    exact one.  The expected-linear algorithm of Welzl (with Gaertner's
    move-to-front heuristic) runs on a small working set: the extreme
    points along 7 directions first, then repeatedly the points one
    vectorised pass finds outside the current ball (the worst ones, spread
    over directions), Gaertner's pivoting in batches.  The radius grows
    strictly each round, and the round with no point outside ends it; the
    ball is then determined by a support set of at most 4 points.
    Coordinates are taken relative to the bounding-box centre and each
    circumsphere relative to its first point, so clouds far from the origin
    keep their precision.

    Parameters
    ----------
    points : (n, 3) or (3,) array_like
        The point set, n >= 1.
    return_support : bool, optional
        Also return the support set.

    Returns
    -------
    Sphere
        Its radius is the largest distance from the centre to any point, so
        ``contains`` holds for all points.
    support : (s,) ndarray of int
        With ``return_support=True``: sorted indices of the (at most 4)
        points on the sphere that determine it.

    Raises
    ------
    InvalidInputError
        If ``points`` is empty, not (..., 3) numbers, or contains NaN or inf.

    Examples
    --------
    >>> from animtools import bounds
    >>> square = [[1, 1, 0], [1, -1, 0], [-1, 1, 0], [-1, -1, 0], [0.2, 0.1, 0.3]]
    >>> ball, support = bounds.minimal_sphere(square, return_support=True)
    >>> bool(np.allclose(ball.center, 0.0)), round(ball.radius, 6)
    (True, 1.414214)
    >>> len(support) <= 4
    True
    """
    points = _points(points)
    origin = _midpoint(points)
    relative = points - origin
    exponent = _binary_exponent(relative)
    x, y, z = (np.ldexp(relative[:, j], -exponent) for j in range(3))
    ball = _minimal_ball(x, y, z)
    center = origin + np.ldexp(np.array(ball.center), exponent)
    sphere = Sphere(center=center, radius=_enclosing_radius(points, center, 0.0))
    if return_support:
        return sphere, np.array(sorted(ball.support), dtype=np.intp)
    return sphere


def _minimal_ball(x, y, z):
    """The exact minimal :class:`_Ball` of the points with coordinates ``x, y, z``.

    The solver runs on a working set: the extremes along 7 directions,
    then the batch of outside points each vectorised pass finds.
    """
    s, t = x + y, x - y
    seeds = [x, y, z, s + z, s - z, t + z, t - z]
    first = np.unique([f(v) for v in seeds for f in (np.argmin, np.argmax)])
    items = [(int(i), float(x[i]), float(y[i]), float(z[i])) for i in first]
    in_working_set = set(int(i) for i in first)

    ball = _solve_small(items)
    for _ in range(1000):
        cx, cy, cz = ball.center
        dx, dy, dz = x - cx, y - cy, z - cz
        excess = (dx * dx + dy * dy + dz * dz) - ball.r2
        outside = np.flatnonzero(excess > _EXCESS_TOLERANCE * ball.r2)
        if outside.size == 0:
            break
        batch = [int(i) for i in _spread_violators(dx, dy, dz, excess, outside, 32) if int(i) not in in_working_set]
        if not batch:
            # Only points the solver judged to be on the sphere (within
            # rounding) remain outside: the ball is final.
            break
        in_working_set.update(batch)
        # New points go to the front: they are the likeliest support points
        # (Gaertner's pivot is moved to the front the same way).
        items[:0] = [(i, float(x[i]), float(y[i]), float(z[i])) for i in batch]
        ball = _solve_small(items)
    return ball
