"""Tests of animtools.bounds (Parent, Appendix B.2.10: bounding shapes).

Oracles are independent of the code under test:

* numpy min/max for the axis-aligned box and the slab constants (Eq. B.32);
* a line-by-line Python transcription of Fig. B.23 for Ritter's sphere, and
  a worked example computed by hand in closed form;
* for the exact sphere, Gaertner's C++ Miniball (MiniballCpp, pinned in
  every test environment), scipy's SLSQP on the equivalent QP, a
  brute force over all support sets of <= 4 points for small sets, and
  always the optimality certificate: every point inside, the support points
  on the sphere, the centre in their convex hull (scipy.optimize.nnls);
* for oriented boxes, boxes of known volume under random rotations and a
  slow brute-force search (scipy ConvexHull, 20000 random rotations,
  scipy Nelder-Mead from the best ones) on irregular shapes.
"""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.optimize import minimize, nnls
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from animtools import bounds
from animtools.bounds import _oriented_box
from animtools.errors import DegenerateGeometryError, InvalidInputError

import _miniball_oracle

EPS = np.finfo(np.float64).eps
# Coordinates near 1e-200 would make the squares in the Fig. B.23
# transcription underflow; extreme scales have tests of their own.
coordinates = st.floats(-100.0, 100.0, allow_nan=False, allow_infinity=False, allow_subnormal=False).map(
    lambda x: 0.0 if abs(x) < 1e-100 else x)
small_clouds = st.integers(1, 40).flatmap(lambda n: arrays(np.float64, (n, 3), elements=coordinates))
tiny_clouds = st.integers(1, 9).flatmap(lambda n: arrays(np.float64, (n, 3), elements=coordinates))
# Small integer coordinates: duplicates, collinear, coplanar and cospherical
# subsets everywhere, the hard cases for a support-set solver.
lattice_clouds = st.integers(1, 12).flatmap(
    lambda n: arrays(np.float64, (n, 3), elements=st.integers(-2, 2).map(float)))


def rotation(seed):
    return Rotation.random(random_state=seed).as_matrix()


def unit_rows(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def bumpy_shape(seed, n=2000):
    """A Suzanne-sized irregular mesh: a lumpy anisotropic blob with two 'ears'."""
    rng = np.random.default_rng(seed)
    v = unit_rows(rng.normal(size=(n, 3)))
    theta, phi = np.arccos(v[:, 2]), np.arctan2(v[:, 1], v[:, 0])
    radius = (1 + 0.25 * np.sin(3 * theta) * np.cos(2 * phi) + 0.1 * np.sin(7 * phi) * np.sin(theta) ** 2
              + 0.03 * rng.normal(size=n))
    body = v * radius[:, None] * [1.5, 1.0, 0.7]
    ears = [rng.normal(size=(n // 5, 3)) * 0.15 + c for c in ([0.8, 0.9, 0.1], [-0.8, 0.9, 0.1])]
    return np.concatenate([body, *ears]) @ rotation(seed).T + [3.0, -1.0, 2.0]


# --------------------------------------------------------------------------
# Sphere oracles
# --------------------------------------------------------------------------

def circumsphere_in_affine_hull(points):
    """Centre and radius of the smallest sphere through all ``points`` (lstsq)."""
    base = points[0]
    q = points[1:] - base
    if len(q) == 0:
        return base.copy(), 0.0
    u, s, vt = np.linalg.svd(q, full_matrices=False)
    basis = vt[s > 1e-12 * s[0]] if s[0] > 0 else vt[:0]
    if len(basis) == 0:
        return base.copy(), 0.0
    a = 2.0 * q @ basis.T
    coefficients = np.linalg.lstsq(a, np.sum(q * q, axis=1), rcond=None)[0]
    offset = coefficients @ basis
    return base + offset, float(np.linalg.norm(offset))


def brute_force_ball(points):
    """Exact minimal ball by trying every support set of 1 to 4 points."""
    unique = np.unique(points, axis=0)
    scale = np.max(np.abs(unique - unique[0]), initial=0.0)
    best = None
    for size in range(1, min(4, len(unique)) + 1):
        for subset in itertools.combinations(range(len(unique)), size):
            center, radius = circumsphere_in_affine_hull(unique[list(subset)])
            if best is not None and radius >= best[1]:
                continue
            if np.all(np.linalg.norm(unique - center, axis=1) <= radius + 1e-11 * scale):
                best = (center, radius)
    return best


def scipy_ball(points):
    """Minimal ball by scipy's SLSQP on the equivalent quadratic programme.

    With s = t - |c|^2 the constraints |p - c|^2 <= t become linear,
    2 p.c + s >= |p|^2, and the objective |c|^2 + s convex quadratic, which
    SLSQP solves to rounding.  Constraints are added in rounds (the farthest
    violators of the previous solution), so large sets stay cheap;
    coordinates are centred and scaled to about 1 first.
    """
    shift = points.mean(axis=0)
    scale = max(np.max(np.abs(points - shift)), np.finfo(float).tiny)
    p = (points - shift) / scale
    work = np.unique(np.concatenate((np.argsort(-np.sum(p * p, axis=1))[:64], np.argmin(p, 0), np.argmax(p, 0))))
    x = np.zeros(4)
    for _ in range(50):
        q = p[work]
        qq = np.sum(q * q, axis=1)
        x[3] = max(x[3], np.max(qq - 2 * q @ x[:3]))
        x = minimize(lambda x: x[:3] @ x[:3] + x[3], x, jac=lambda x: np.append(2 * x[:3], 1.0), method="SLSQP",
                     constraints={"type": "ineq", "fun": lambda x: 2 * q @ x[:3] + x[3] - qq,
                                  "jac": lambda x: np.column_stack((2 * q, np.ones(len(q))))},
                     options={"ftol": 1e-16, "maxiter": 1000}).x
        distance = np.linalg.norm(p - x[:3], axis=1)
        outside = np.flatnonzero(distance > np.max(distance[work]) * (1 + 1e-12))
        if outside.size == 0:
            break
        work = np.union1d(work, outside[np.argsort(-distance[outside])[:64]])
    return x[:3] * scale + shift, float(np.max(distance)) * scale


def reference_ball(points):
    """Gaertner's Miniball (on coordinates about the mean)."""
    shift = points.mean(axis=0)
    center, r2 = _miniball_oracle.compute(points - shift)
    return center + shift, math.sqrt(r2)


def representable(points):
    """Absolute precision a centre of these coordinates can be given in float64."""
    return 8 * EPS * np.max(np.abs(points))


def assert_minimal_ball_certificate(points, sphere, support):
    """All points inside, support points on the sphere, centre in their hull."""
    slack = 1e-9 * sphere.radius + representable(points)
    assert np.all(sphere.contains(points))
    assert 1 <= len(support) <= 4
    on_sphere = np.linalg.norm(points[support] - sphere.center, axis=1)
    np.testing.assert_allclose(on_sphere, sphere.radius, rtol=0, atol=slack)
    # Convex weights w >= 0 with sum 1 and sum w_i s_i = center (nnls with
    # a heavily weighted row for the sum).
    s = (points[support] - sphere.center) / max(sphere.radius, np.finfo(float).tiny)
    a = np.vstack((s.T, 1e3 * np.ones(len(support))))
    b = np.append(np.zeros(3), 1e3)
    weights, residual = nnls(a, b)
    assert residual <= slack / max(sphere.radius, np.finfo(float).tiny) + 1e-12
    assert np.sum(weights) == pytest.approx(1.0, abs=1e-9)


def sphere_sets():
    rng = np.random.default_rng(20240601)
    r = rotation(5)
    t = rng.uniform(0, 2 * np.pi, 3000)
    lattice = np.array(list(itertools.product(range(-2, 3), repeat=3)), dtype=float)
    return {
        "cube": rng.uniform(-1, 1, (20000, 3)),
        "ball": unit_rows(rng.normal(size=(20000, 3))) * rng.uniform(0, 1, (20000, 1)) ** (1 / 3),
        "sphere_surface": unit_rows(rng.normal(size=(20000, 3))) * 2.5 + [1, 2, 3],
        "gaussian": rng.normal(size=(20000, 3)) * [3.0, 1.0, 0.2],
        "gaussian_1e5": rng.normal(size=(100000, 3)),
        "surface_1e5": unit_rows(rng.normal(size=(100000, 3))),
        "clustered": np.concatenate([rng.normal(size=(2000, 3)) * 1e-3 + c for c in rng.normal(size=(6, 3)) * 10]),
        "coplanar": np.c_[rng.uniform(-1, 1, (3000, 2)), np.zeros(3000)] @ r.T,
        "circle": np.c_[np.cos(t), np.sin(t), np.zeros_like(t)] @ r.T,
        "collinear": rng.uniform(-1, 1, (3000, 1)) * [0.3, -0.5, 0.7] + [10.0, 0, 0],
        "duplicates": np.repeat(rng.normal(size=(7, 3)), 40, axis=0),
        "lattice": lattice,
        "cube_corners": bounds.Box(np.zeros(3), r, np.ones(3)).corners(),
        "offset_1e3": rng.uniform(-1, 1, (5000, 3)) + 1e3,
        "near_coplanar": np.c_[rng.uniform(-1, 1, (3000, 2)), rng.normal(size=3000) * 1e-9] @ r.T,
        "near_collinear": np.c_[rng.uniform(-1, 1, 3000), rng.normal(size=(3000, 2)) * 1e-9],
        "near_cospherical": unit_rows(rng.normal(size=(3000, 3))) * (1 + 1e-12 * rng.normal(size=(3000, 1))),
        "hemisphere": (lambda v: v * np.sign(v[:, 2:3]))(unit_rows(rng.normal(size=(5000, 3)))),
        "two_tight_clusters": np.concatenate((rng.normal(size=(1000, 3)) * 1e-9,
                                              rng.normal(size=(1000, 3)) * 1e-9 + [1, 0, 0])),
        "scale_1e-6": rng.normal(size=(5000, 3)) * 1e-6,
        "scale_1e100": rng.normal(size=(5000, 3)) * 1e100,
        "single": np.array([[1.0, -2.0, 3.0]]),
        "two": np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 2.0]]),
    }


SPHERE_SETS = sphere_sets()


# --------------------------------------------------------------------------
# Axis-aligned boxes
# --------------------------------------------------------------------------

@given(small_clouds)
def test_aabb_matches_numpy_min_max(points):
    box = bounds.aabb(points)
    low, high = points.min(axis=0), points.max(axis=0)
    np.testing.assert_array_equal(box.axes, np.eye(3))
    np.testing.assert_allclose(box.center, (low + high) / 2, rtol=0, atol=4 * EPS * np.abs(points).max())
    np.testing.assert_allclose(box.half_extents, (high - low) / 2, rtol=0, atol=4 * EPS * np.abs(points).max())
    assert np.all(box.contains(points))
    corners = box.corners()
    np.testing.assert_allclose(corners.min(axis=0), low, atol=8 * EPS * np.abs(points).max())
    np.testing.assert_allclose(corners.max(axis=0), high, atol=8 * EPS * np.abs(points).max())


def test_box_volume_corners_matrix_and_contains():
    r = rotation(3)
    box = bounds.Box(center=np.array([1.0, 2.0, 3.0]), axes=r, half_extents=np.array([0.5, 1.0, 2.0]))
    assert box.volume == pytest.approx(8.0)
    assert box.area == pytest.approx(2 * (1 * 2 + 2 * 4 + 4 * 1))
    corners = box.corners()
    assert corners.shape == (8, 3)
    # Every corner is center +- h_i a_i, and the matrix maps the unit cube's
    # corners (homogeneous column vectors) onto them.
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    np.testing.assert_allclose(corners, box.center + (signs * box.half_extents) @ r, atol=1e-14)
    homogeneous = np.c_[signs, np.ones(8)].T
    np.testing.assert_allclose((box.matrix() @ homogeneous)[:3].T, corners, atol=1e-14)
    np.testing.assert_allclose(box.matrix()[3], [0, 0, 0, 1])
    assert np.all(box.contains(corners, tolerance=1e-12))
    inside = box.center + 0.99 * (box.half_extents * [1, -1, 1]) @ r
    outside = box.center + 1.01 * box.half_extents[2] * r[2]
    assert box.contains(inside) and not box.contains(outside)
    assert box.contains(outside, tolerance=0.03)
    assert box.contains(np.stack([[inside, outside]])).shape == (1, 2)


def test_aabb_of_a_single_point_has_zero_extents():
    box = bounds.aabb([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(box.center, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(box.half_extents, [0.0, 0.0, 0.0])
    assert box.volume == 0.0 and box.contains([1.0, 2.0, 3.0])


# --------------------------------------------------------------------------
# Slabs and k-DOPs (Eq. B.32)
# --------------------------------------------------------------------------

@pytest.mark.parametrize("k, count", [(6, 3), (14, 7), (18, 9), (26, 13)])
def test_kdop_direction_sets(k, count):
    directions = bounds.KDOP_DIRECTIONS[k]
    assert directions.shape == (count, 3) and 2 * count == k
    np.testing.assert_allclose(np.linalg.norm(directions, axis=1), 1.0, atol=1e-15)
    # No two directions are parallel (each pair of planes is a new slab).
    cosines = np.abs(directions @ directions.T) - np.eye(count)
    assert cosines.max() < 1 - 1e-6
    # Each set is made of the axes, the cube-corner diagonals (1,1,1)/sqrt3
    # and the cube-edge diagonals (1,1,0)/sqrt2, up to sign.
    nonzero = np.sum(np.abs(directions) > 1e-12, axis=1)
    expected = {6: {1: 3}, 14: {1: 3, 3: 4}, 18: {1: 3, 2: 6}, 26: {1: 3, 2: 6, 3: 4}}[k]
    assert dict(zip(*np.unique(nonzero, return_counts=True))) == expected
    for d, m in zip(directions, nonzero):
        np.testing.assert_allclose(np.abs(d[np.abs(d) > 1e-12]), 1 / math.sqrt(m), atol=1e-15)
    with pytest.raises(ValueError):
        directions[0, 0] = 2.0  # read-only


@pytest.mark.parametrize("k", [6, 14, 18, 26])
@given(points=small_clouds)
@settings(max_examples=40)
def test_kdop_contains_every_point_and_every_plane_touches_one(k, points):
    dop = bounds.kdop(points, k)
    d = points @ bounds.KDOP_DIRECTIONS[k].T
    np.testing.assert_allclose(dop.minimum, d.min(axis=0), rtol=0, atol=4 * EPS * np.abs(points).max())
    np.testing.assert_allclose(dop.maximum, d.max(axis=0), rtol=0, atol=4 * EPS * np.abs(points).max())
    assert np.all(dop.contains(points))
    # Tight: the min and max of every slab are attained, so no plane can move in.
    projections = np.array([dop.normals @ p for p in points])
    slack = 4 * EPS * np.abs(points).max()
    assert np.all(np.min(np.abs(projections - dop.minimum), axis=0) <= slack)
    assert np.all(np.min(np.abs(projections - dop.maximum), axis=0) <= slack)


def test_kdop_six_is_the_aabb_and_more_planes_cut_corners_away():
    rng = np.random.default_rng(1)
    points = unit_rows(rng.normal(size=(500, 3)))
    box = bounds.aabb(points)
    six = bounds.kdop(points, 6)
    np.testing.assert_allclose(six.minimum, box.center - box.half_extents, atol=1e-15)
    np.testing.assert_allclose(six.maximum, box.center + box.half_extents, atol=1e-15)
    # The AABB corner (about (1,1,1)) is cut off by the corner-diagonal slabs.
    corner = box.corners()[-1] * 0.99
    assert six.contains(corner)
    assert not bounds.kdop(points, 14).contains(corner)
    assert not bounds.kdop(points, 26).contains(corner)
    edge_midpoint = np.array([0.95, 0.95, 0.0])
    assert six.contains(edge_midpoint) and not bounds.kdop(points, 18).contains(edge_midpoint)


def test_slabs_for_user_normals_are_normalised_eq_b32():
    points = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [-1.0, 0.5, 2.0]])
    slab = bounds.slabs(points, [[0.0, 0.0, 2.0], [1.0, 1.0, 0.0]])
    np.testing.assert_allclose(slab.normals, [[0, 0, 1], [1 / math.sqrt(2), 1 / math.sqrt(2), 0]])
    # d = P.N with the unit normals (Eq. B.32).
    np.testing.assert_allclose(slab.minimum, [0.0, -0.5 / math.sqrt(2)])
    np.testing.assert_allclose(slab.maximum, [3.0, 3.0 / math.sqrt(2)])
    assert np.all(slab.contains(points))
    assert not slab.contains([0.0, 0.0, 3.1])
    assert slab.contains([0.0, 0.0, 3.1], tolerance=0.2)
    single = bounds.slabs(points, [0.0, 3.0, 0.0])
    assert single.normals.shape == (1, 3) and single.minimum[0] == 0.0 and single.maximum[0] == 2.0


def test_slab_with_a_zero_normal_raises():
    with pytest.raises(DegenerateGeometryError, match="slab normal has zero length"):
        bounds.slabs(np.eye(3), [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    with pytest.raises(InvalidInputError, match="at least one normal"):
        bounds.slabs(np.eye(3), np.zeros((0, 3)))


# --------------------------------------------------------------------------
# Ritter's sphere (Fig. B.23)
# --------------------------------------------------------------------------

def ritter_transcription(pnts):
    """Fig. B.23 line by line in Python floats (``pli`` read as ``p1i``, per the errata)."""
    pnts = [tuple(float(c) for c in p) for p in pnts]
    n = len(pnts)
    minxi = maxxi = minyi = maxyi = minzi = maxzi = 0
    minx = maxx = pnts[0][0]
    miny = maxy = pnts[0][1]
    minz = maxz = pnts[0][2]
    for i in range(1, n):
        x, y, z = pnts[i]
        if x < minx:
            minx, minxi = x, i
        if x > maxx:
            maxx, maxxi = x, i
        if y < miny:
            miny, minyi = y, i
        if y > maxy:
            maxy, maxyi = y, i
        if z < minz:
            minz, minzi = z, i
        if z > maxz:
            maxz, maxzi = z, i

    def dist2(a, b):
        dx, dy, dz = pnts[a][0] - pnts[b][0], pnts[a][1] - pnts[b][1], pnts[a][2] - pnts[b][2]
        return dx * dx + dy * dy + dz * dz

    diam2x, diam2y, diam2z = dist2(minxi, maxxi), dist2(minyi, maxyi), dist2(minzi, maxzi)
    diam2, p1i, p2i = diam2x, minxi, maxxi
    if diam2y > diam2:
        diam2, p1i, p2i = diam2y, minyi, maxyi
    if diam2z > diam2:
        diam2, p1i, p2i = diam2z, minzi, maxzi
    cntrx = (pnts[p1i][0] + pnts[p2i][0]) / 2
    cntry = (pnts[p1i][1] + pnts[p2i][1]) / 2
    cntrz = (pnts[p1i][2] + pnts[p2i][2]) / 2
    rad2 = diam2 / 4
    rad = math.sqrt(rad2)
    for i in range(n):
        dx, dy, dz = pnts[i][0] - cntrx, pnts[i][1] - cntry, pnts[i][2] - cntrz
        d2 = dx * dx + dy * dy + dz * dz
        if d2 > rad2:
            dist = math.sqrt(d2)
            newrad = (rad + dist) / 2
            delta = dist - newrad
            cntrx = (newrad * cntrx + delta * pnts[i][0]) / dist
            cntry = (newrad * cntry + delta * pnts[i][1]) / dist
            cntrz = (newrad * cntrz + delta * pnts[i][2]) / dist
            rad = newrad
            rad2 = rad * rad
    return np.array([cntrx, cntry, cntrz]), rad


def test_ritter_hand_computed_example():
    # Axis pairs: x (-1,0,0)-(1,0,0) d^2=4; y (-1,0,0)-(0,3,0) d^2=10 (the
    # first minimum of y is point 0); z: all zero.  So the start sphere is on
    # the y pair: centre (-1/2, 3/2, 0), r^2 = 5/2.  Point 0 is on it, point 1
    # at d = sqrt(9/2) is outside: r' = (sqrt(5/2) + sqrt(9/2))/2 =
    # (sqrt10 + 3 sqrt2)/4 and the centre moves (d - r')/d of the way to it,
    # to ((1 - sqrt5)/4, (3 + sqrt5)/4, 0).  Points 2 and 3 are then inside
    # (d^2 = (5 + sqrt5)/4 and (23 - 5 sqrt5)/4 < r'^2 = (7 + 3 sqrt5)/4).
    points = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 3.0, 0.0]])
    sphere = bounds.ritter_sphere(points)
    s5 = math.sqrt(5.0)
    np.testing.assert_allclose(sphere.center, [(1 - s5) / 4, (3 + s5) / 4, 0.0], rtol=0, atol=1e-15)
    assert sphere.radius == pytest.approx((math.sqrt(10.0) + 3 * math.sqrt(2.0)) / 4, rel=1e-15)
    # The exact sphere is the circumcircle of the acute triangle of points
    # 0, 1, 3: centre (0, 4/3, 0), radius 5/3; Ritter is 11% larger here.
    exact, support = bounds.minimal_sphere(points, return_support=True)
    np.testing.assert_allclose(exact.center, [0.0, 4.0 / 3.0, 0.0], atol=1e-15)
    assert exact.radius == pytest.approx(5.0 / 3.0, rel=1e-15)
    assert support.tolist() == [0, 1, 3]
    assert sphere.radius / exact.radius == pytest.approx(1.1107, abs=1e-4)


@given(small_clouds)
def test_ritter_is_fig_b23_and_encloses_every_point(points):
    sphere = bounds.ritter_sphere(points)
    center, radius = ritter_transcription(points)
    np.testing.assert_array_equal(sphere.center, center)
    # The listing's radius, raised only by the rounding it reports as "ERROR".
    assert radius <= sphere.radius <= radius * (1 + 8 * EPS) + representable(points)
    assert np.all(sphere.contains(points))
    exact = bounds.minimal_sphere(points)
    assert sphere.radius >= exact.radius * (1 - 1e-12) - representable(points)


def test_ritter_scales_exactly_by_powers_of_two():
    # The listing's squares would underflow at 1e-250 and overflow at 1e250;
    # the implementation runs on power-of-two-scaled coordinates, which is
    # exact, so the result is the listing's, scaled.
    points = np.random.default_rng(4).normal(size=(300, 3))
    base = bounds.ritter_sphere(points)
    for exponent in (-830, 830):
        scaled = bounds.ritter_sphere(np.ldexp(points, exponent))
        np.testing.assert_array_equal(scaled.center, np.ldexp(base.center, exponent))
        assert scaled.radius == np.ldexp(base.radius, exponent)
        assert np.all(scaled.contains(np.ldexp(points, exponent)))


@pytest.mark.parametrize("name", ["cube", "ball", "gaussian", "sphere_surface", "clustered", "lattice"])
def test_ritter_is_larger_than_exact_but_encloses_everything(name):
    points = SPHERE_SETS[name]
    ritter = bounds.ritter_sphere(points)
    exact = bounds.minimal_sphere(points)
    assert np.all(ritter.contains(points))
    ratio = ritter.radius / exact.radius
    assert 1 - 1e-12 <= ratio < 1.4


# --------------------------------------------------------------------------
# Exact minimal sphere
# --------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(SPHERE_SETS))
def test_minimal_sphere_matches_the_reference(name):
    points = SPHERE_SETS[name]
    sphere, support = bounds.minimal_sphere(points, return_support=True)
    center, radius = reference_ball(points)
    slack = 1e-9 * radius + representable(points)
    assert abs(sphere.radius - radius) <= slack
    assert np.linalg.norm(sphere.center - center) <= 1e-6 * radius + representable(points)
    assert_minimal_ball_certificate(points, sphere, support)


@pytest.mark.parametrize("name", ["cube", "sphere_surface", "clustered", "coplanar", "collinear", "duplicates"])
def test_minimal_sphere_matches_scipy_slsqp(name):
    # A second, optimisation-based oracle, beside Miniball.
    points = SPHERE_SETS[name][:3000]
    sphere = bounds.minimal_sphere(points)
    _, radius = scipy_ball(points)
    assert sphere.radius == pytest.approx(radius, rel=1e-9)


def test_minimal_sphere_of_closed_form_sets():
    # Regular tetrahedron: circumsphere through all four vertices.
    tetra = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float) + [5, 6, 7]
    sphere, support = bounds.minimal_sphere(tetra, return_support=True)
    np.testing.assert_allclose(sphere.center, [5, 6, 7], atol=1e-14)
    assert sphere.radius == pytest.approx(math.sqrt(3), rel=1e-15)
    assert support.tolist() == [0, 1, 2, 3]
    # Obtuse triangle: the ball on its longest side, not its circumcircle.
    obtuse = np.array([[-1.0, 0, 0], [1.0, 0, 0], [0.0, 0.2, 0]])
    sphere, support = bounds.minimal_sphere(obtuse, return_support=True)
    np.testing.assert_allclose(sphere.center, [0, 0, 0], atol=1e-16)
    assert sphere.radius == 1.0 and support.tolist() == [0, 1]
    # Collinear: half the longest span; a single point: radius zero.
    line = np.linspace(-2.0, 3.0, 11)[:, None] * [1.0, 2.0, 2.0]
    sphere = bounds.minimal_sphere(line)
    assert sphere.radius == pytest.approx(7.5, rel=1e-15)
    np.testing.assert_allclose(sphere.center, [0.5, 1.0, 1.0], atol=1e-15)
    point = bounds.minimal_sphere([[1.0, 2.0, 3.0]] * 5)
    assert point.radius == 0.0 and point.center.tolist() == [1.0, 2.0, 3.0]


@given(st.one_of(tiny_clouds, lattice_clouds.map(lambda p: p[:9])))
@settings(max_examples=200)
def test_minimal_sphere_matches_brute_force_over_support_sets(points):
    sphere, support = bounds.minimal_sphere(points, return_support=True)
    center, radius = brute_force_ball(points)
    slack = 1e-9 * radius + representable(points) * 4
    assert abs(sphere.radius - radius) <= slack
    assert np.all(sphere.contains(points))
    assert np.all(np.abs(np.linalg.norm(points[support] - sphere.center, axis=1) - sphere.radius) <= slack)


@given(st.one_of(small_clouds, lattice_clouds))
@settings(max_examples=200)
def test_minimal_sphere_encloses_every_point_and_matches_the_reference(points):
    sphere, support = bounds.minimal_sphere(points, return_support=True)
    assert np.all(sphere.contains(points))
    _, radius = reference_ball(points)
    assert abs(sphere.radius - radius) <= 1e-9 * radius + 4 * representable(points)
    assert sphere.radius <= bounds.ritter_sphere(points).radius * (1 + 1e-12) + representable(points)


def test_minimal_sphere_is_invariant_under_rigid_motion_and_order():
    rng = np.random.default_rng(7)
    points = rng.normal(size=(5000, 3)) ** 3
    r, t = rotation(11), np.array([3.0, -4.0, 5.0])
    base = bounds.minimal_sphere(points)
    moved = bounds.minimal_sphere(points @ r.T + t)
    shuffled = bounds.minimal_sphere(rng.permutation(points))
    assert moved.radius == pytest.approx(base.radius, rel=1e-12)
    np.testing.assert_allclose(moved.center, base.center @ r.T + t, atol=1e-11 * base.radius)
    assert shuffled.radius == pytest.approx(base.radius, rel=1e-13)


def test_minimal_sphere_accepts_a_single_point_vector():
    sphere = bounds.minimal_sphere(np.array([1.0, 2.0, 3.0]))
    assert sphere.radius == 0.0 and sphere.contains([1.0, 2.0, 3.0])
    assert bounds.Sphere(np.zeros(3), 1.0).contains([[0.6, 0.8, 0.0], [0.0, 0.0, 1.01]]).tolist() == [True, False]
    assert bounds.Sphere(np.zeros(3), 1.0).contains([0.0, 0.0, 1.01], tolerance=0.02)


# --------------------------------------------------------------------------
# Oriented boxes
# --------------------------------------------------------------------------

def brute_force_box_volume(points, rotations=20000, refine=12):
    """Slow oracle: best of many random rotations, each of the best polished by Nelder-Mead."""
    hull = points[ConvexHull(points).vertices]
    hull = hull - hull.mean(axis=0)
    matrices = Rotation.random(rotations, random_state=0).as_matrix()
    volumes = np.concatenate([
        np.prod(np.ptp(np.einsum("kij,nj->kni", block, hull), axis=1), axis=1)
        for block in np.array_split(matrices, 8)])

    def volume(rotvec):
        local = hull @ Rotation.from_rotvec(rotvec).as_matrix().T
        return np.prod(np.ptp(local, axis=0))

    best = np.inf
    for k in np.argsort(volumes)[:refine]:
        x = Rotation.from_matrix(matrices[k]).as_rotvec()
        for _ in range(2):
            x = minimize(volume, x, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-14, "maxiter": 4000}).x
        best = min(best, volume(x))
    return best


def assert_valid_box(box, points):
    np.testing.assert_allclose(box.axes @ box.axes.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(box.axes) == pytest.approx(1.0, abs=1e-12)
    assert np.all(box.half_extents >= 0)
    assert np.all(box.contains(points))


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_oriented_box_finds_a_rotated_box_exactly(seed):
    rng = np.random.default_rng(seed)
    half = rng.uniform(0.2, 3.0, 3)
    truth = bounds.Box(rng.uniform(-5, 5, 3), rotation(seed), half)
    corners = truth.corners()
    box = bounds.oriented_box(corners)
    assert_valid_box(box, corners)
    assert box.volume == pytest.approx(truth.volume, rel=1e-6)
    np.testing.assert_allclose(np.sort(box.half_extents), np.sort(half), rtol=1e-6)
    np.testing.assert_allclose(box.center, truth.center, atol=1e-6)
    assert box.volume <= bounds.aabb(corners).volume


def test_oriented_box_of_a_filled_rotated_box():
    rng = np.random.default_rng(9)
    truth = bounds.Box(np.array([1.0, 2.0, 3.0]), rotation(21), np.array([2.0, 0.7, 0.3]))
    inside = truth.center + (rng.uniform(-1, 1, (3000, 3)) * truth.half_extents) @ truth.axes
    points = np.concatenate((truth.corners(), inside))
    box = bounds.oriented_box(points)
    assert_valid_box(box, points)
    assert box.volume == pytest.approx(truth.volume, rel=1e-6)


def test_pca_is_arbitrary_on_a_cube_and_the_search_is_not():
    # A cube's covariance is isotropic and stays so with points added along
    # the body diagonal -- which then becomes the principal axis.  The box
    # around that axis is at least sqrt3 x (min rectangle of the hexagonal
    # shadow, 2 sqrt(2/3) x sqrt2) = 4 times the cube.
    r = rotation(4)
    cube = bounds.Box(np.array([0.5, -1.0, 2.0]), r, np.ones(3))
    diagonal = cube.center + np.linspace(-0.9, 0.9, 400)[:, None] * (r[0] + r[1] + r[2])
    points = np.concatenate((cube.corners(), diagonal))
    pca = bounds.pca_box(points)
    box = bounds.oriented_box(points)
    assert_valid_box(pca, points)
    assert_valid_box(box, points)
    assert pca.volume >= 3.9 * cube.volume
    assert box.volume == pytest.approx(cube.volume, rel=1e-6)
    plain = bounds.oriented_box(cube.corners())
    assert plain.volume == pytest.approx(cube.volume, rel=1e-6)
    assert bounds.oriented_box(points, method="pca").volume == pytest.approx(min(pca.volume, bounds.aabb(points).volume))


@pytest.mark.parametrize("seed", [0, 1])
def test_oriented_box_within_one_percent_of_brute_force_on_a_suzanne_like_mesh(seed):
    points = bumpy_shape(seed)
    box = bounds.oriented_box(points)
    assert_valid_box(box, points)
    oracle = brute_force_box_volume(points)
    assert box.volume <= oracle * 1.01
    assert box.volume <= bounds.aabb(points).volume
    assert box.volume <= bounds.pca_box(points).volume * (1 + 1e-9)


def l_shape(seed):
    rng = np.random.default_rng(seed)
    arms = [rng.uniform(-1, 1, (300, 3)) * [2.0, 0.3, 0.5],
            rng.uniform(-1, 1, (300, 3)) * [0.3, 1.5, 0.5] + [1.7, 1.2, 0.0]]
    return np.concatenate(arms) @ rotation(seed + 50).T


def cylinder(seed):
    rng = np.random.default_rng(seed)
    t = rng.uniform(0, 2 * np.pi, 800)
    return np.c_[0.4 * np.cos(t), 0.4 * np.sin(t), rng.uniform(-2, 2, 800)] @ rotation(seed + 60).T


@pytest.mark.parametrize("shape", [l_shape, cylinder])
def test_oriented_box_within_one_percent_of_brute_force_on_other_shapes(shape):
    points = shape(1)
    box = bounds.oriented_box(points)
    assert_valid_box(box, points)
    assert box.volume <= brute_force_box_volume(points, rotations=10000, refine=8) * 1.01


def test_oriented_box_without_a_hull_falls_back_and_a_broken_hull_is_not_hidden(monkeypatch):
    points = bumpy_shape(3, n=1500)
    with_hull = bounds.oriented_box(points)

    def flat_hull(points):
        raise DegenerateGeometryError("flat")

    monkeypatch.setattr(_oriented_box, "convex_hull", flat_hull)
    without = bounds.oriented_box(points)
    assert_valid_box(without, points)
    assert without.volume == pytest.approx(with_hull.volume, rel=0.01)

    def broken_hull(points):
        raise RuntimeError("half-written")

    # Only "no 3-D hull" falls back; any other hull error is a bug to surface.
    monkeypatch.setattr(_oriented_box, "convex_hull", broken_hull)
    with pytest.raises(RuntimeError, match="half-written"):
        bounds.oriented_box(points)
    monkeypatch.undo()
    # A slab: its thin side's hull vertices have tiny normal cones, which
    # direction sampling misses; they must be found again.
    rng = np.random.default_rng(3)
    slab = rng.uniform(-1, 1, (400, 3)) * [3.0, 1.0, 0.05] @ rotation(8).T
    box = bounds.oriented_box(slab)
    assert_valid_box(box, slab)
    assert box.volume <= brute_force_box_volume(slab, rotations=5000, refine=6) * 1.01


@given(points=arrays(np.float64, st.tuples(st.integers(1, 30), st.just(3)), elements=coordinates))
@settings(max_examples=20)
def test_oriented_box_is_never_larger_than_the_aabb_and_contains_every_point(points):
    box = bounds.oriented_box(points)
    assert_valid_box(box, points)
    assert box.volume <= bounds.aabb(points).volume
    assert box.volume <= bounds.pca_box(points).volume * (1 + 1e-9) + 1e-9


def test_oriented_box_of_degenerate_sets():
    r = rotation(6)
    # A single point and duplicates: zero extents.
    for points in ([[1.0, 2.0, 3.0]], [[1.0, 2.0, 3.0]] * 4):
        box = bounds.oriented_box(points)
        np.testing.assert_array_equal(box.half_extents, 0.0)
        np.testing.assert_array_equal(box.center, [1.0, 2.0, 3.0])
    # Collinear: one half-extent is half the length, two are (about) zero.
    line = np.linspace(-1.0, 2.0, 50)[:, None] * r[0] + [4.0, 5.0, 6.0]
    box = bounds.oriented_box(line)
    assert_valid_box(box, line)
    extents = np.sort(box.half_extents)
    assert extents[2] == pytest.approx(1.5, rel=1e-12) and extents[1] <= 1e-12
    # Coplanar rotated rectangle: zero thickness, and the in-plane rectangle
    # is the minimum-area one (its own sides).
    rng = np.random.default_rng(2)
    rectangle = bounds.Box(np.array([1.0, 1.0, 1.0]), r, np.array([2.0, 0.5, 0.0]))
    planar = np.concatenate((rectangle.corners(),
                             rectangle.center + (rng.uniform(-1, 1, (200, 3)) * [2.0, 0.5, 0.0]) @ r))
    box = bounds.oriented_box(planar)
    assert_valid_box(box, planar)
    extents = np.sort(box.half_extents)
    assert extents[0] <= 1e-12
    np.testing.assert_allclose(extents[1:], [0.5, 2.0], rtol=1e-9)
    # Planar in an axis plane: the AABB has zero volume too; the flat box
    # with the smaller rectangle wins (regular 12-gon: side-aligned square of
    # half-width cos 15 degrees, smaller than the unit AABB square).
    angles = np.arange(12) * np.pi / 6
    dodecagon = np.c_[np.cos(angles), np.sin(angles), np.zeros(12)]
    box = bounds.oriented_box(dodecagon)
    assert_valid_box(box, dodecagon)
    np.testing.assert_allclose(np.sort(box.half_extents), [0, np.cos(np.pi / 12), np.cos(np.pi / 12)], atol=1e-12)


def test_oriented_box_at_extreme_scales():
    rng = np.random.default_rng(12)
    shape = rng.normal(size=(300, 3)) * [3.0, 1.0, 0.3] @ rotation(12).T
    reference = bounds.oriented_box(shape).volume
    for scale in (1e-100, 1e100):
        box = bounds.oriented_box(shape * scale)
        assert np.all(box.contains(shape * scale))
        assert np.prod(box.half_extents / scale) * 8 == pytest.approx(reference, rel=1e-6)


def test_pca_box_follows_the_covariance():
    rng = np.random.default_rng(13)
    r = rotation(13)
    points = (rng.normal(size=(5000, 3)) * [5.0, 2.0, 0.5]) @ r
    box = bounds.pca_box(points)
    assert_valid_box(box, points)
    # Axes sorted by decreasing variance, each +- a row of r.
    np.testing.assert_allclose(np.abs(np.sum(box.axes * r, axis=1)), 1.0, atol=1e-3)


# --------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------

@pytest.mark.parametrize("function", [bounds.aabb, bounds.pca_box, bounds.oriented_box, bounds.ritter_sphere,
                                      bounds.minimal_sphere, lambda p: bounds.kdop(p, 14),
                                      lambda p: bounds.slabs(p, [0.0, 0.0, 1.0])])
def test_bad_points_raise(function):
    with pytest.raises(InvalidInputError, match="at least one point"):
        function(np.zeros((0, 3)))
    with pytest.raises(InvalidInputError, match="NaN or infinite"):
        function([[0.0, 0.0, 0.0], [np.nan, 1.0, 2.0]])
    with pytest.raises(InvalidInputError, match="NaN or infinite"):
        function([[0.0, 0.0, np.inf]])
    with pytest.raises(InvalidInputError, match=r"trailing shape \(3\)"):
        function(np.zeros((4, 2)))
    with pytest.raises(InvalidInputError, match="numeric"):
        function([["a", "b", "c"]])


def test_bad_options_raise():
    with pytest.raises(InvalidInputError, match=r"k must be one of \[6, 14, 18, 26\]"):
        bounds.kdop(np.eye(3), 8)
    with pytest.raises(InvalidInputError, match="method must be 'search' or 'pca'"):
        bounds.oriented_box(np.eye(3), method="exact")
    with pytest.raises(InvalidInputError, match="NaN"):
        bounds.Sphere(np.zeros(3), 1.0).contains([np.nan, 0.0, 0.0])


def test_the_box_search_looks_at_a_capped_subset_of_a_dense_hull(monkeypatch):
    # Every point of a dense sphere is a hull vertex: the search used to run on
    # all of them (80k points took 261 s); it now sees at most a few thousand.
    rng = np.random.default_rng(17)
    sphere = rng.normal(size=(6000, 3))
    sphere /= np.linalg.norm(sphere, axis=1)[:, None]
    subset = _oriented_box._search_subset(sphere)
    assert len(subset) <= 2 * _oriented_box._SEARCH_POINTS
    # Past _HULL_POINTS the hull is not even built: directional extremes stand in.
    def no_hull(points):
        raise AssertionError("the hull of a cloud this large must not be built")
    monkeypatch.setattr(_oriented_box, "convex_hull", no_hull)
    big = np.repeat(sphere, _oriented_box._HULL_POINTS // 6000 + 1, axis=0)
    assert len(_oriented_box._search_subset(big)) <= 2 * _oriented_box._SEARCH_POINTS


def rotated_ellipsoid(segments, rings):
    """A float32 UV sphere scaled to semi-axes (1, 2, 3) and rotated: its best box has volume 48."""
    theta = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    phi = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring = np.column_stack([np.cos(phi), np.sin(phi)])
    body = np.column_stack([(np.sin(theta)[:, None, None] * ring[None]).reshape(-1, 2),
                            np.repeat(np.cos(theta), segments)])
    points = np.vstack([[0.0, 0.0, 1.0], body, [0.0, 0.0, -1.0]]) * (1.0, 2.0, 3.0)
    rotation = Rotation.from_euler("xyz", [0.3, 0.5, 0.7]).as_matrix()
    return (points @ rotation.T).astype(np.float32).astype(np.float64)


def test_a_dense_ellipsoid_box_touches_all_points_a_few_times_only(monkeypatch):
    # The 2M-vertex sphere took over five minutes: every round of the search
    # refitted a 2-D rectangle to all points.  Now only the last one does.
    points = rotated_ellipsoid(160, 80)
    sizes = []
    original = _oriented_box._axis_box

    def counting(subset, axis):
        sizes.append(len(subset))
        return original(subset, axis)

    monkeypatch.setattr(_oriented_box, "_axis_box", counting)
    box = bounds.oriented_box(points)
    assert sum(size > 4 * _oriented_box._SEARCH_POINTS for size in sizes) <= 1
    assert max(size for size in sizes if size < len(points)) <= 4 * _oriented_box._SEARCH_POINTS
    assert np.all(box.contains(points))
    assert 48.0 * 0.999 < box.volume < 48.0 * 1.01


def test_box_progress_is_monotone_and_an_exception_stops_the_search():
    points = rotated_ellipsoid(60, 30)
    calls = []
    box = bounds.oriented_box(points, progress=lambda done, total: calls.append((done, total)))
    assert np.all(box.contains(points))
    done = [d for d, _ in calls]
    assert len(calls) > 10 and done == sorted(done) and done[-1] == calls[-1][1]
    assert len({total for _, total in calls}) == 1

    class Stop(Exception):
        pass

    def stop(done, total):
        if done >= total // 3:
            raise Stop

    with pytest.raises(Stop):
        bounds.oriented_box(points, progress=stop)
