"""Tests of animtools.hull (Parent, Appendix B.2.10 "Convex hull").

Oracles are independent of the code under test: scipy.spatial.ConvexHull
(Qhull) for vertex sets, volumes and areas; exact constructions whose
hulls are known (a subdivided cube, a cylinder, the Platonic solids, a
cuboctahedron); and the defining properties of a convex polytope (every
point inside, faces planar, strictly convex and counter-clockwise seen from
outside, every edge shared by two faces in opposite directions, Euler's
V - E + F = 2).  The two methods, the book's gift wrapping and the fast
quickhull, are also checked against each other.
"""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull as QhullHull
from scipy.spatial.transform import Rotation

from animtools.bounds import _giftwrap, _hull_frame, _quickhull, _ridges
from animtools.bounds import _hull as H
from animtools.errors import DegenerateGeometryError, InvalidInputError

SETTINGS = settings(deadline=None, max_examples=60)
PHI = (1 + 5**0.5) / 2


# ---------------------------------------------------------------------------
# point sets


def cube_cloud(rng, n):
    return rng.random((n, 3))


def ball_cloud(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1)[:, None] * rng.random((n, 1)) ** (1 / 3)


def sphere_cloud(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1)[:, None]


CLOUDS = {"cube": cube_cloud, "ball": ball_cloud, "sphere": sphere_cloud}


def cube_surface_grid(k=5):
    """k x k grid points on each face of the unit cube (corners repeated)."""
    g = np.linspace(0.0, 1.0, k)
    u, v = (a.ravel() for a in np.meshgrid(g, g))
    faces = []
    for axis in range(3):
        others = [i for i in range(3) if i != axis]
        for level in (0.0, 1.0):
            q = np.empty((k * k, 3))
            q[:, axis] = level
            q[:, others[0]] = u
            q[:, others[1]] = v
            faces.append(q)
    return np.vstack(faces)


def cylinder(segments=32, radius=1.0, height=2.0):
    """Two rings of ``segments`` points (z = 0 and z = height)."""
    t = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring = np.column_stack([radius * np.cos(t), radius * np.sin(t)])
    return np.vstack([np.column_stack([ring, np.zeros(segments)]),
                      np.column_stack([ring, np.full(segments, height)])])


def dodecahedron():
    corners = list(itertools.product((-1, 1), repeat=3))
    for s1, s2 in itertools.product((-1, 1), repeat=2):
        corners += [(0, s1 / PHI, s2 * PHI), (s1 / PHI, s2 * PHI, 0), (s2 * PHI, 0, s1 / PHI)]
    return np.array(corners, dtype=float)


def icosahedron():
    points = []
    for s1, s2 in itertools.product((-1, 1), repeat=2):
        points += [(0, s1, s2 * PHI), (s1, s2 * PHI, 0), (s2 * PHI, 0, s1)]
    return np.array(points, dtype=float)


def cuboctahedron():
    base = set(itertools.permutations((1, 1, 0)))
    return np.unique(np.array([[s * x for s, x in zip(signs, p)] for p in base
                               for signs in itertools.product((-1, 1), repeat=3)], dtype=float), axis=0)


STRUCTURED = {
    "subdivided cube": (cube_surface_grid(5), {4: 6}),
    "cylinder 32": (cylinder(32), {4: 32, 32: 2}),
    "dodecahedron": (dodecahedron(), {5: 12}),
    "icosahedron": (icosahedron(), {3: 20}),
    "cuboctahedron": (cuboctahedron(), {3: 8, 4: 6}),
}


# ---------------------------------------------------------------------------
# checks


def coordinates(points, indices):
    return set(map(tuple, np.asarray(points)[indices]))


def face_sets(hull):
    """Faces as sets of input indices (comparable across methods)."""
    return {frozenset(hull.vertex_indices[f].tolist()) for f in hull.faces}


def face_sizes(hull):
    sizes = {}
    for f in hull.faces:
        sizes[len(f)] = sizes.get(len(f), 0) + 1
    return sizes


def first_occurrences(points):
    _, first = np.unique(points, axis=0, return_index=True)
    return set(first.tolist())


def assert_valid_solid(hull, points, margin=True):
    """The defining properties of a convex polytope with planar faces.

    With ``margin`` every polygon corner also bulges out of its neighbours'
    chord by more than the tolerance (clean input; within the tolerance of
    degenerate input a corner may be flatter, yet still convex).
    """
    V, tol = hull.vertices, hull.tolerance
    assert hull.dimension == 3
    assert V.dtype == np.float64 and V.shape == (hull.vertex_indices.size, 3)
    assert np.array_equal(V, np.asarray(points, dtype=float)[hull.vertex_indices])
    assert np.all(np.diff(hull.vertex_indices) > 0)
    assert hull.normals.shape == (len(hull.faces), 3) and hull.offsets.shape == (len(hull.faces),)
    np.testing.assert_allclose(np.linalg.norm(hull.normals, axis=1), 1.0, rtol=0, atol=1e-12)
    centre = V.mean(axis=0)
    edges = {}
    for face, normal, offset in zip(hull.faces, hull.normals, hull.offsets):
        assert face.dtype.kind == "i" and face.ndim == 1 and len(set(face.tolist())) == face.size >= 3
        ring = V[face] - centre
        level = np.mean(ring @ normal)
        # the plane n . x = d through the face (d in input units carries the
        # rounding of |x|), planar within twice the tolerance
        assert abs(offset - np.mean(V[face] @ normal)) <= 2 * tol + 4e-16 * np.max(np.abs(V))
        assert np.max(np.abs(ring @ normal - level)) <= 2 * tol
        # counter-clockwise seen from outside: Newell's vector area is along
        # the outward normal
        area = np.sum(np.cross(ring, np.roll(ring, -1, axis=0)), axis=0)
        assert area @ normal > 0
        # strictly convex: every corner turns left about the normal, by more
        # than the tolerance
        before = ring - np.roll(ring, 1, axis=0)
        after = np.roll(ring, -1, axis=0) - ring
        turn = np.cross(before, after) @ normal
        assert np.all(turn > 0)
        height = turn / np.linalg.norm(np.roll(ring, -1, axis=0) - np.roll(ring, 1, axis=0), axis=1)
        assert np.all(height > tol) or not margin
        # outward: all vertices below the plane
        assert np.max((V - centre) @ normal - level) <= 2 * tol
        for a, b in zip(face.tolist(), np.roll(face, -1).tolist()):
            assert (a, b) not in edges
            edges[(a, b)] = True
    # every edge has its reverse in another face
    assert all((b, a) in edges for a, b in edges)
    E = len(edges) // 2
    assert len(V) - E + len(hull.faces) == 2
    assert np.all(hull.contains(points))


def assert_same_hull(a, b):
    assert a.dimension == b.dimension
    assert np.array_equal(a.vertex_indices, b.vertex_indices)
    assert len(a.faces) == len(b.faces)
    assert face_sets(a) == face_sets(b)


# ---------------------------------------------------------------------------
# agreement with Qhull


@pytest.mark.parametrize("kind", sorted(CLOUDS))
@pytest.mark.parametrize("n", [10, 100, 1000, 10000])
def test_vertex_set_matches_qhull(kind, n):
    rng = np.random.default_rng(n + len(kind))
    points = CLOUDS[kind](rng, n)
    hull = H.convex_hull(points)
    qhull = QhullHull(points)
    assert set(hull.vertex_indices.tolist()) == set(qhull.vertices.tolist())
    assert hull.volume == pytest.approx(qhull.volume, rel=1e-10)
    assert hull.area == pytest.approx(qhull.area, rel=1e-10)
    assert_valid_solid(hull, points)


@pytest.mark.parametrize("kind", sorted(CLOUDS))
def test_large_cloud_matches_qhull(kind):
    # 1e5 points: every one is a vertex on the sphere, few are in the cube.
    rng = np.random.default_rng(7)
    points = CLOUDS[kind](rng, 100_000)
    hull = H.convex_hull(points)
    qhull = QhullHull(points)
    assert set(hull.vertex_indices.tolist()) == set(qhull.vertices.tolist())
    assert hull.volume == pytest.approx(qhull.volume, rel=1e-10)
    assert hull.area == pytest.approx(qhull.area, rel=1e-10)
    # contains() is O(points x faces): a sample of the points
    assert np.all(hull.contains(points[rng.choice(points.shape[0], 2000, replace=False)]))
    if kind == "sphere":
        assert hull.vertex_indices.size == 100_000


@pytest.mark.parametrize("kind", sorted(CLOUDS))
def test_duplicates_keep_first_occurrence(kind):
    rng = np.random.default_rng(11)
    base = CLOUDS[kind](rng, 500)
    points = np.repeat(base, 4, axis=0)[rng.permutation(2000)]
    hull = H.convex_hull(points)
    qhull = QhullHull(points)
    # Qhull keeps an arbitrary copy; the coordinates must agree, and ours
    # must be the first occurrence of each.
    assert coordinates(points, hull.vertex_indices) == coordinates(points, qhull.vertices)
    assert set(hull.vertex_indices.tolist()) <= first_occurrences(points)
    assert len(coordinates(points, hull.vertex_indices)) == hull.vertex_indices.size
    assert_same_hull(hull, H.gift_wrap_hull(points))
    assert_valid_solid(hull, points)


def test_points_on_faces_and_edges_are_not_vertices():
    rng = np.random.default_rng(3)
    grid = cube_surface_grid(20)
    points = np.vstack([grid, rng.random((3000, 3)), grid[::7]])
    for method in (H.convex_hull, H.gift_wrap_hull):
        hull = method(points)
        assert coordinates(points, hull.vertex_indices) == set(itertools.product((0.0, 1.0), repeat=3))
        assert face_sizes(hull) == {4: 6}
        assert set(QhullHull(points).vertices.tolist()) == set(hull.vertex_indices.tolist()) or \
            coordinates(points, QhullHull(points).vertices) == coordinates(points, hull.vertex_indices)
        assert hull.volume == pytest.approx(1.0, rel=1e-14)
        assert hull.area == pytest.approx(6.0, rel=1e-14)
        assert_valid_solid(hull, points)


def test_random_points_on_cube_surface_match_qhull():
    # Points exactly on the cube's planes but not at its corners: the hull
    # has big coplanar faces plus bevels; Qhull drops the points lying on them.
    rng = np.random.default_rng(5)
    points = rng.random((3000, 3))
    axis = rng.integers(0, 3, 3000)
    points[np.arange(3000), axis] = rng.integers(0, 2, 3000)
    hull = H.convex_hull(points)
    qhull = QhullHull(points)
    assert set(hull.vertex_indices.tolist()) == set(qhull.vertices.tolist())
    assert max(face_sizes(hull)) > 10          # the cube's faces, merged
    assert hull.volume == pytest.approx(qhull.volume, rel=1e-12)
    assert_same_hull(hull, H.gift_wrap_hull(points))
    assert_valid_solid(hull, points)


def test_cube_edges_only_give_the_corners():
    t = np.linspace(0.0, 1.0, 11)
    points = []
    for axis in range(3):
        others = [i for i in range(3) if i != axis]
        for c0, c1 in itertools.product((0.0, 1.0), repeat=2):
            q = np.zeros((11, 3))
            q[:, axis] = t
            q[:, others[0]], q[:, others[1]] = c0, c1
            points.append(q)
    points = np.vstack(points)
    hull = H.convex_hull(points)
    assert hull.vertex_indices.size == 8
    assert set(hull.vertex_indices.tolist()) <= first_occurrences(points)
    assert face_sizes(hull) == {4: 6}
    assert_valid_solid(hull, points)


# ---------------------------------------------------------------------------
# structured shapes: true planar polygons


@pytest.mark.parametrize("name", sorted(STRUCTURED))
@pytest.mark.parametrize("method", [H.convex_hull, H.gift_wrap_hull], ids=["quickhull", "gift_wrap"])
def test_structured_shapes_give_planar_polygons(name, method):
    points, sizes = STRUCTURED[name]
    hull = method(points)
    qhull = QhullHull(points)
    assert face_sizes(hull) == sizes
    assert coordinates(points, hull.vertex_indices) == coordinates(points, qhull.vertices)
    assert hull.volume == pytest.approx(qhull.volume, rel=1e-12)
    assert hull.area == pytest.approx(qhull.area, rel=1e-12)
    assert_valid_solid(hull, points)


def test_subdivided_cube_faces_are_the_cube_faces():
    points = cube_surface_grid(5)
    hull = H.convex_hull(points)
    faces = sorted(tuple(sorted(map(tuple, hull.vertices[f]))) for f in hull.faces)
    expected = []
    for axis, level in itertools.product(range(3), (0.0, 1.0)):
        corners = [c for c in itertools.product((0.0, 1.0), repeat=3) if c[axis] == level]
        expected.append(tuple(sorted(corners)))
    assert faces == sorted(expected)
    for normal, offset, face in zip(hull.normals, hull.offsets, hull.faces):
        axis = int(np.argmax(np.abs(normal)))
        assert np.allclose(np.abs(normal), np.eye(3)[axis], atol=1e-15)
        assert offset == pytest.approx(max(0.0, normal[axis]), abs=1e-15)


def test_cylinder_caps_are_32_gons_in_ring_order():
    points = cylinder(32)
    hull = H.convex_hull(points)
    caps = [f for f in hull.faces if len(f) == 32]
    assert len(caps) == 2
    for cap, normal in zip(caps, [n for f, n in zip(hull.faces, hull.normals) if len(f) == 32]):
        ring = hull.vertex_indices[cap]
        assert np.all(np.abs(points[ring, 2] - points[ring[0], 2]) == 0)
        # consecutive ring points, counter-clockwise about the outward normal
        step = np.diff(np.append(ring % 32, ring[0] % 32)) % 32
        assert set(step.tolist()) == ({1} if normal[2] > 0 else {31})
    quads = [hull.vertex_indices[f] for f in hull.faces if len(f) == 4]
    assert len(quads) == 32 and all(len({i % 32 for i in q}) == 2 for q in quads)
    # the prism's volume and lateral area, in closed form
    area32 = 0.5 * 32 * np.sin(2 * np.pi / 32)
    side = 2 * np.sin(np.pi / 32)
    assert hull.volume == pytest.approx(2.0 * area32, rel=1e-13)
    assert hull.area == pytest.approx(2 * area32 + 32 * side * 2.0, rel=1e-13)


def test_pyramid_over_many_coplanar_points():
    rng = np.random.default_rng(8)
    base = np.column_stack([rng.random((2000, 2)), np.zeros(2000)])
    points = np.vstack([base, [[0.5, 0.5, 1.0]]])
    hull = H.convex_hull(points)
    qhull = QhullHull(points)
    assert set(hull.vertex_indices.tolist()) == set(qhull.vertices.tolist())
    bottom = [f for f, n in zip(hull.faces, hull.normals) if n[2] < -0.999]
    assert len(bottom) == 1 and len(bottom[0]) == hull.vertex_indices.size - 1
    assert face_sizes(hull)[3] == len(bottom[0])
    assert_same_hull(hull, H.gift_wrap_hull(points))
    assert_valid_solid(hull, points)


# ---------------------------------------------------------------------------
# the two methods agree


@pytest.mark.parametrize("kind", sorted(CLOUDS))
@pytest.mark.parametrize("n", [50, 300, 2000])
def test_gift_wrap_matches_quickhull_on_clouds(kind, n):
    rng = np.random.default_rng(100 + n)
    points = CLOUDS[kind](rng, n)
    fast = H.convex_hull(points)
    book = H.gift_wrap_hull(points)
    assert_same_hull(fast, book)
    # shared assembly: the same faces give the same arrays
    np.testing.assert_array_equal(fast.vertices, book.vertices)
    assert [f.tolist() for f in fast.faces] == [f.tolist() for f in book.faces]
    np.testing.assert_allclose(fast.normals, book.normals, rtol=0, atol=1e-15)
    assert set(book.vertex_indices.tolist()) == set(QhullHull(points).vertices.tolist())
    assert_valid_solid(book, points)


def test_gift_wrap_first_plane_supports_all_points():
    # B.2.10 steps 1-3: the plane through the highest point, the edge of
    # smallest angle to the horizontal and the third point has every point
    # below it, and its normal points up.
    rng = np.random.default_rng(2)
    points = ball_cloud(rng, 400)
    X = points - points.mean(axis=0)
    p1, p2, normal = _giftwrap._highest_triangle(X, 1e-12)
    assert p1 == int(np.argmax(points[:, 1]))
    assert normal[1] > 0 and np.linalg.norm(normal) == pytest.approx(1.0)
    assert np.max((X - X[p1]) @ normal) <= 1e-12
    assert abs((X[p2] - X[p1]) @ normal) <= 1e-12
    # step 2's edge has the largest y-slope (smallest angle below horizontal)
    rel = np.delete(X - X[p1], p1, axis=0)
    slopes = rel[:, 1] / np.linalg.norm(rel, axis=1)
    assert (X[p2] - X[p1])[1] / np.linalg.norm(X[p2] - X[p1]) == pytest.approx(slopes.max())


# ---------------------------------------------------------------------------
# invariance: the tolerance is relative to the model's size


@SETTINGS
@given(
    rotation=st.integers(0, 2**32 - 1),
    log_scale=st.floats(-6, 6),
    shift=st.floats(-1e3, 1e3),
    shape=st.sampled_from(["subdivided cube", "cylinder 32", "dodecahedron", "cuboctahedron", "cloud"]),
)
def test_rotated_translated_scaled_copies_have_the_same_combinatorics(rotation, log_scale, shift, shape):
    if shape == "cloud":
        points = ball_cloud(np.random.default_rng(4), 300)
    else:
        points = STRUCTURED[shape][0]
    reference = H.convex_hull(points)
    scale = 10.0**log_scale
    # A translation far larger than the model leaves its coordinates with
    # rounding above the tolerance; keep it to a thousand model sizes.
    moved = points @ Rotation.random(random_state=rotation).as_matrix().T * scale + shift * scale
    hull = H.convex_hull(moved)
    assert np.array_equal(hull.vertex_indices, reference.vertex_indices)
    assert face_sets(hull) == face_sets(reference)
    assert hull.volume == pytest.approx(reference.volume * scale**3, rel=1e-9)
    # relative to the bounding-box diagonal (of the moved points)
    assert hull.tolerance == pytest.approx(1e-12 * np.linalg.norm(np.ptp(moved, axis=0)), rel=1e-6)
    if shape != "cloud":
        assert_same_hull(hull, H.gift_wrap_hull(moved))
    assert np.all(hull.contains(moved))


def test_float32_mesh_needs_a_float32_tolerance():
    # Blender stores coordinates in float32: a rotated cylinder's caps are
    # planar only to ~1e-7 of its size, so the faces merge at 1e-6.
    R = Rotation.from_euler("xyz", [0.3, 1.1, -0.7]).as_matrix()
    points = (cylinder(32) @ R.T).astype(np.float32).astype(np.float64)
    hull = H.convex_hull(points, tolerance=1e-6)
    assert face_sizes(hull) == {4: 32, 32: 2}
    assert hull.vertex_indices.size == 64
    assert_same_hull(hull, H.gift_wrap_hull(points, tolerance=1e-6))
    assert np.all(hull.contains(points))
    fine = H.convex_hull(points)
    assert len(fine.faces) > 34                 # not planar at 1e-12
    assert fine.vertex_indices.size == 64


def test_tolerance_merges_nearly_coplanar_faces():
    # A cube whose top face is bent by 1e-9 of its size: two triangles at
    # the default tolerance, one quad at 1e-8.
    points = np.array(list(itertools.product((0.0, 1.0), repeat=3)))
    points[-1, 2] += 1e-9 * np.sqrt(3)
    exact = H.convex_hull(points)
    loose = H.convex_hull(points, tolerance=1e-8)
    assert face_sizes(exact) == {3: 2, 4: 5} or face_sizes(exact) == {3: 4, 4: 4}
    assert face_sizes(loose) == {4: 6}
    assert loose.tolerance == pytest.approx(1e-8 * np.sqrt(3), rel=1e-6)


# ---------------------------------------------------------------------------
# degenerate input


@pytest.mark.parametrize("method", [H.convex_hull, H.gift_wrap_hull], ids=["quickhull", "gift_wrap"])
class TestDegenerate:
    def test_empty_input_raises(self, method):
        for empty in ([], np.empty((0, 3))):
            with pytest.raises(InvalidInputError, match="empty"):
                method(empty)

    def test_nan_and_inf_raise_with_counts(self, method):
        points = np.zeros((6, 3))
        points[1, 0] = np.nan
        points[4, 1:] = [np.inf, -np.inf]
        with pytest.raises(InvalidInputError, match=r"3 NaN or infinite coordinate\(s\) in 2 of 6 point\(s\) \(first at index 1\)"):
            method(points)

    def test_wrong_shape_raises(self, method):
        with pytest.raises(InvalidInputError, match=r"shape \(n, 3\)"):
            method(np.zeros((4, 2)))
        with pytest.raises(InvalidInputError, match="numeric"):
            method([["a", "b", "c"]])

    def test_bad_tolerance_raises(self, method):
        for bad in (-1e-9, np.nan, 1.0, "x"):
            with pytest.raises(InvalidInputError, match="tolerance"):
                method(np.eye(3), tolerance=bad)

    def test_single_point(self, method):
        for points in ([[1.0, 2.0, 3.0]], [[1.0, 2.0, 3.0]] * 5):
            hull = method(points)
            assert hull.dimension == 0
            assert hull.vertex_indices.tolist() == [0]
            assert hull.vertices.tolist() == [[1.0, 2.0, 3.0]]
            assert hull.faces == [] and hull.normals.shape == (0, 3) and hull.offsets.shape == (0,)
            assert hull.volume == 0.0 and hull.area == 0.0
            assert hull.contains([[1.0, 2.0, 3.0], [1.0, 2.0, 3.1]]).tolist() == [True, False]

    def test_two_points_and_duplicates(self, method):
        points = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]
        hull = method(points)
        assert hull.dimension == 1
        assert hull.vertex_indices.tolist() == [0, 1]
        assert hull.faces == [] and hull.volume == 0.0 and hull.area == 0.0

    def test_collinear_points_give_a_segment(self, method):
        t = np.array([0.3, -1.0, 2.0, 0.0, 1.5, 2.0, -1.0])
        points = np.outer(t, [1.0, 2.0, 3.0]) + [5.0, 5.0, 5.0]
        hull = method(points)
        assert hull.dimension == 1
        assert hull.vertex_indices.tolist() == [1, 2]          # first occurrences of the ends
        assert hull.faces == [] and hull.volume == 0.0
        inside = hull.contains(np.array([[5.0, 5.0, 5.0], [5.0, 5.0, 5.1], [8.0, 11.0, 14.0]]))
        assert inside.tolist() == [True, False, False]

    def test_three_points_give_a_triangle(self, method):
        hull = method([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
        assert hull.dimension == 2
        assert [f.tolist() for f in hull.faces] == [[0, 2, 1]]
        np.testing.assert_array_equal(hull.normals, [[0.0, 0.0, 1.0]])
        assert hull.offsets.tolist() == [0.0]
        assert hull.area == 0.5 and hull.volume == 0.0

    def test_coplanar_points_give_one_polygon(self, method):
        grid = np.column_stack([np.mgrid[0:5, 0:5].reshape(2, -1).T, np.zeros(25)])
        hull = method(grid)
        assert hull.dimension == 2
        assert hull.vertex_indices.tolist() == [0, 4, 20, 24]
        assert len(hull.faces) == 1 and len(hull.faces[0]) == 4
        assert hull.area == pytest.approx(16.0) and hull.volume == 0.0
        assert hull.normals[0].tolist() == [0.0, 0.0, 1.0]
        assert np.all(hull.contains(grid))
        assert not hull.contains([[2.0, 2.0, 1e-3]]) and not hull.contains([[4.5, 2.0, 0.0]])

    def test_tilted_disk_is_one_ccw_polygon(self, method):
        t = np.linspace(0.0, 2 * np.pi, 40, endpoint=False)
        R = Rotation.from_euler("xyz", [0.4, 0.2, 0.9]).as_matrix()
        disk = np.column_stack([np.cos(t), np.sin(t), np.zeros(40)])
        inner = 0.5 * disk[::3]
        points = np.vstack([disk, inner]) @ R.T + [1.0, 2.0, 3.0]
        hull = method(points)
        assert hull.dimension == 2
        assert hull.vertex_indices.tolist() == list(range(40))
        (face,) = hull.faces
        normal = hull.normals[0]
        # the canonical side: its largest component is positive
        assert normal[np.argmax(np.abs(normal))] > 0
        assert abs(abs(normal @ R[:, 2]) - 1.0) < 1e-12
        ring = hull.vertices[face]
        turn = np.cross(ring - np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0) - ring) @ normal
        assert np.all(turn > 0)
        assert hull.area == pytest.approx(0.5 * 40 * np.sin(2 * np.pi / 40), rel=1e-12)
        assert np.all(hull.contains(points))

    def test_tetrahedron_and_coplanar_quad(self, method):
        tetra = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        hull = method(tetra)
        assert hull.dimension == 3 and hull.vertex_indices.tolist() == [0, 1, 3, 4]
        assert face_sizes(hull) == {3: 4}
        assert hull.volume == pytest.approx(1 / 6)
        assert_valid_solid(hull, tetra)
        square = method([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
        assert square.dimension == 2 and [f.tolist() for f in square.faces] == [[0, 1, 2, 3]]

    def test_huge_and_tiny_coordinates(self, method):
        corners = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
        for scale in (1e-200, 1e150, 1e300):
            hull = method(corners * scale)
            assert hull.dimension == 3 and face_sizes(hull) == {4: 6}
            assert np.all(np.isfinite(hull.normals)) and np.all(np.isfinite(hull.offsets))
            assert hull.tolerance == pytest.approx(1e-12 * 2 * np.sqrt(3) * scale, rel=1e-9)


# integer lattices: exact coplanarity, collinearity and duplicates everywhere
lattice = st.integers(1, 40).flatmap(
    lambda n: st.lists(st.tuples(*[st.integers(-2, 2)] * 3), min_size=n, max_size=n))


@SETTINGS
@given(points=lattice, flat=st.booleans())
def test_lattice_points_both_methods_agree(points, flat):
    points = np.array(points, dtype=float)
    if flat:
        points[:, 2] = points[:, 0] - points[:, 1]   # exactly coplanar
    fast = H.convex_hull(points)
    book = H.gift_wrap_hull(points)
    assert_same_hull(fast, book)
    centred = points - points.mean(axis=0)
    rank = np.linalg.matrix_rank(centred) if len(points) > 1 else 0
    assert fast.dimension == rank
    assert set(fast.vertex_indices.tolist()) <= first_occurrences(points)
    assert np.all(fast.contains(points))
    if rank == 3:
        qhull = QhullHull(points)
        assert coordinates(points, fast.vertex_indices) == coordinates(points, qhull.vertices)
        assert fast.volume == pytest.approx(qhull.volume, rel=1e-12)
        assert_valid_solid(fast, points)


def test_noisy_near_degenerate_input_gets_a_consistent_hull():
    # A lattice rotated, shrunk to 1e-6 and moved to ~1: its coplanar points
    # are off their planes by rounding, ~1e-11 of the model's size, just
    # above the tolerance.  The result is consistent at the tolerance it
    # reports, which may be larger than asked for.
    for seed in range(5):
        rng = np.random.default_rng(seed)
        base = rng.integers(-3, 4, (30, 3)).astype(float)
        points = base @ Rotation.random(random_state=seed).as_matrix().T * 1e-6 + rng.normal(size=3)
        diagonal = np.linalg.norm(np.ptp(points, axis=0))
        for method in (H.convex_hull, H.gift_wrap_hull):
            hull = method(points)
            assert hull.tolerance >= 1e-12 * diagonal * (1 - 1e-9)
            assert hull.tolerance <= 1e-6 * diagonal * (1 + 1e-9)
            if hull.dimension == 3:
                assert_valid_solid(hull, points, margin=False)
            assert np.all(hull.contains(points))


# ---------------------------------------------------------------------------
# methods of the result and merge_coplanar


def test_triangles_fan_the_faces():
    points = cylinder(32)
    hull = H.convex_hull(points)
    triangles = hull.triangles()
    assert triangles.shape == (sum(len(f) - 2 for f in hull.faces), 3)
    assert triangles.dtype == np.int64
    V = hull.vertices
    normals = np.cross(V[triangles[:, 1]] - V[triangles[:, 0]], V[triangles[:, 2]] - V[triangles[:, 0]])
    # every triangle keeps its face's outward orientation
    owner = np.repeat(np.arange(len(hull.faces)), [len(f) - 2 for f in hull.faces])
    assert np.all(np.einsum("ij,ij->i", normals, hull.normals[owner]) > 0)
    # and together they enclose the same volume as Qhull's triangulation
    assert QhullHull(points).volume == pytest.approx(hull.volume, rel=1e-13)
    edges = {}
    for a, b, c in triangles.tolist():
        for e in ((a, b), (b, c), (c, a)):
            edges[e] = edges.get(e, 0) + 1
    assert all(count == 1 and (b, a) in edges for (a, b), count in edges.items())


def test_contains_rejects_outside_points():
    rng = np.random.default_rng(9)
    points = ball_cloud(rng, 1000)
    hull = H.convex_hull(points)
    centre = hull.vertices.mean(axis=0)
    grown = centre + 1.001 * (hull.vertices - centre)
    shrunk = centre + 0.999 * (hull.vertices - centre)
    assert not np.any(hull.contains(grown))
    assert np.all(hull.contains(shrunk))
    assert hull.contains(centre) and hull.contains(centre[None, None, :]).shape == (1, 1)
    qhull = QhullHull(points)
    probes = rng.uniform(-1.1, 1.1, (5000, 3))
    inside_qhull = np.all(probes @ qhull.equations[:, :3].T + qhull.equations[:, 3] <= 1e-12, axis=1)
    np.testing.assert_array_equal(hull.contains(probes), inside_qhull)
    assert np.count_nonzero(hull.contains(grown, tolerance=1.0)) == grown.shape[0]


def test_merge_coplanar_turns_qhull_triangles_into_polygons():
    for points, sizes in (STRUCTURED["subdivided cube"], STRUCTURED["cylinder 32"], STRUCTURED["dodecahedron"]):
        qhull = QhullHull(points)
        tri = qhull.simplices.copy()
        # orient Qhull's triangles counter-clockwise seen from outside
        n = np.cross(points[tri[:, 1]] - points[tri[:, 0]], points[tri[:, 2]] - points[tri[:, 0]])
        flip = np.einsum("ij,ij->i", n, qhull.equations[:, :3]) < 0
        tri[flip] = tri[flip][:, ::-1]
        polygons = H.merge_coplanar(points, tri)
        got = {}
        for p in polygons:
            got[len(p)] = got.get(len(p), 0) + 1
        assert got == sizes
        assert {frozenset(p.tolist()) for p in polygons} == face_sets(H.convex_hull(points))


def test_merge_coplanar_rejects_open_or_bad_triangles():
    points = cube_surface_grid(2)
    hull = H.convex_hull(points)
    tri = hull.vertex_indices[hull.triangles()]
    with pytest.raises(DegenerateGeometryError, match="closed"):
        H.merge_coplanar(points, tri[:-1])
    with pytest.raises(InvalidInputError, match="integer"):
        H.merge_coplanar(points, tri.astype(float))
    with pytest.raises(InvalidInputError, match="outside"):
        H.merge_coplanar(points, tri + 100)


def test_gift_wrapping_refuses_work_beyond_its_limit_and_names_the_fast_method():
    # 20,000 points all on the hull took 258 s; the wrap now stops within its budget.
    rng = np.random.default_rng(20)
    points = rng.normal(size=(20_000, 3))
    points /= np.linalg.norm(points, axis=1)[:, None]
    with pytest.raises(InvalidInputError, match=r"limit of 10,000,000 faces x points.*use convex_hull"):
        H.gift_wrap_hull(points)
    # Many points but a small hull stays within the budget, and equals Qhull's.
    cube = np.concatenate([rng.uniform(-1, 1, (20_000, 3)), np.array(list(itertools.product((-1.0, 1.0), repeat=3)))])
    book = H.gift_wrap_hull(cube)
    assert set(book.vertex_indices.tolist()) == set(QhullHull(cube).vertices.tolist())


def uv_sphere(segments, rings):
    """A Blender-style UV sphere (two poles and rings of segments), in float32."""
    theta = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    phi = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring = np.column_stack([np.cos(phi), np.sin(phi)])
    body = np.column_stack([(np.sin(theta)[:, None, None] * ring[None]).reshape(-1, 2),
                            np.repeat(np.cos(theta), segments)])
    return np.vstack([[0.0, 0.0, 1.0], body, [0.0, 0.0, -1.0]]).astype(np.float32).astype(np.float64)


def assert_convex_and_containing(hull, points):
    """Vectorised checks for big hulls: containment, planarity, convexity at every edge."""
    tol = hull.tolerance
    assert hull.dimension == 3
    V = hull.vertices
    tri = hull.triangles()
    owner = np.repeat(np.arange(len(hull.faces)), [len(f) - 2 for f in hull.faces])
    normals = hull.normals[owner]
    centre = V.mean(axis=0)
    levels = (hull.offsets - hull.normals @ centre)[owner]
    # planar: every corner on its face's plane within twice the tolerance
    assert np.max(np.abs(np.einsum("ijk,ik->ij", V[tri] - centre, normals) - levels[:, None])) <= 2 * tol
    # convex: across every edge the other triangle's far corner is below this plane
    u, v = tri.ravel(), np.roll(tri, -1, axis=1).ravel()
    far = np.roll(tri, -2, axis=1).ravel()
    keys = u * len(V) + v
    order = np.argsort(keys)
    twin = order[np.searchsorted(keys[order], v * len(V) + u)]
    assert np.array_equal(keys[twin], v * len(V) + u)        # closed: every edge has its reverse
    face = np.repeat(np.arange(len(tri)), 3)
    above = np.einsum("ij,ij->i", V[far[twin]] - centre, normals[face]) - levels[face]
    assert np.max(above) <= 2 * tol
    E = len(u) // 2 - sum(len(f) - 3 for f in hull.faces)   # fan diagonals are no edges
    assert len(V) - E + len(hull.faces) == 2
    # A closed surface convex at every edge is a convex polytope, so its
    # vertices are inside; the other points are tested against every plane.
    dropped = np.setdiff1d(np.arange(len(points)), hull.vertex_indices)
    assert np.all(hull.contains(points[dropped]))


def test_a_dense_uv_sphere_at_a_tolerance_like_its_facet_sag_is_convex():
    # The audit's 2M-vertex sphere failed with "no consistent convex hull up
    # to a relative tolerance of 1e-05"; a 250 x 125 sphere at 6.4e-5 failed
    # the same way: visibility decided at that tolerance made triangles along
    # one ring whose plane lay 45 tolerances below the next ring.
    points = uv_sphere(250, 125)
    diagonal = np.linalg.norm(np.ptp(points, axis=0))
    hull = H.convex_hull(points, tolerance=6.4e-5)
    assert hull.tolerance == pytest.approx(6.4e-5 * diagonal, rel=1e-9)      # not escalated
    assert_convex_and_containing(hull, points)
    qhull = QhullHull(points)
    assert set(hull.vertex_indices.tolist()) <= set(qhull.vertices.tolist())
    assert abs(hull.volume - qhull.volume) <= qhull.area * 2 * hull.tolerance


def test_a_dense_uv_sphere_at_the_operators_tolerance_matches_qhull():
    points = uv_sphere(250, 125)
    hull = H.convex_hull(points, tolerance=1e-6)
    assert_convex_and_containing(hull, points)
    qhull = QhullHull(points)
    assert set(hull.vertex_indices.tolist()) == set(qhull.vertices.tolist())
    assert abs(hull.volume - qhull.volume) <= qhull.area * 2 * hull.tolerance


def test_progress_reaches_the_total_and_an_exception_stops_the_hull():
    points = sphere_cloud(np.random.default_rng(3), 20_000)
    calls = []
    hull = H.convex_hull(points, progress=lambda done, total: calls.append((done, total)))
    assert set(hull.vertex_indices.tolist()) == set(QhullHull(points).vertices.tolist())
    done = [d for d, _ in calls]
    assert len(calls) > 10 and all(total == 20_000 for _, total in calls)
    assert done == sorted(done) and done[-1] == 20_000 and done[0] < 20_000 // 2

    class Stop(Exception):
        pass

    seen = []

    def stop(done, total):
        seen.append(done)
        if done >= total // 2:
            raise Stop

    with pytest.raises(Stop):
        H.convex_hull(points, progress=stop)
    assert seen[-1] < 20_000


def test_the_quickhull_keeps_little_slack_in_its_face_arrays():
    # Reserving for 3x the live faces, then doubling, held 8 to 16 faces per
    # point of a sphere (3.4 kB per point at 31k); now ~2.5.
    points = sphere_cloud(np.random.default_rng(5), 5000)
    frame = _hull_frame._local_frame(points, H.DEFAULT_TOLERANCE)
    dimension, simplex = _hull_frame._spread(frame.X, frame.eps, _hull_frame._extreme_indices(frame.X))
    quick = _quickhull._Quickhull(frame.X, frame.eps, simplex)
    quick.assign()
    quick.run()
    live = np.count_nonzero(quick.alive[:quick.nF])
    assert live == 2 * 5000 - 4
    assert quick.capacity <= 1.6 * live


# ---------------------------------------------------------------------------
# the two builders of convex_hull: the ridge-parallel incremental hull and
# the quickhull it falls back to


def dented_head(segments=24, rings=15):
    """A low-poly head-like mesh: a UV sphere with bumps and dents, subdivided once, in float32.

    Like a game mesh: most points inside the hull or on its flat parts.
    """
    theta = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    phi = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    grid = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1)
    radius = 1.0 + 0.3 * np.sin(3 * p) * np.sin(2 * t) - 0.2 * np.exp(-((p - 1.0) ** 2 + (t - 1.2) ** 2) * 8)
    body = grid * radius[..., None]
    # One subdivision: edge midpoints and quad centres (on the coarse faces).
    around = np.roll(body, -1, axis=1)
    below = body[1:]
    points = [body.reshape(-1, 3), ((body + around) / 2).reshape(-1, 3), ((body[:-1] + below) / 2).reshape(-1, 3),
              ((body[:-1] + around[:-1] + below + np.roll(below, -1, axis=1)) / 4).reshape(-1, 3),
              [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]]
    return np.vstack(points).astype(np.float32).astype(np.float64)


def quickhull_only(monkeypatch):
    """Make convex_hull skip the incremental builder (as for more than _RIDGE_POINTS outside points)."""
    monkeypatch.setattr(_quickhull, "_RIDGE_POINTS", -1)


@pytest.mark.parametrize("name", ["head", "head at 1e-6", "cube grid", "cylinder f32", "duplicates", "ball"])
def test_the_incremental_builder_gives_the_quickhulls_hull(name, monkeypatch):
    rng = np.random.default_rng(21)
    tolerance = None
    if name.startswith("head"):
        points = dented_head()
        tolerance = 1e-6 if name.endswith("1e-6") else None
    elif name == "cube grid":
        points = np.vstack([cube_surface_grid(9), rng.random((500, 3))])
    elif name == "cylinder f32":
        points = (cylinder(48) @ Rotation.from_euler("xyz", [0.3, 1.1, -0.7]).as_matrix().T).astype(np.float32)
        points, tolerance = points.astype(np.float64), 1e-6
    elif name == "duplicates":
        points = np.repeat(sphere_cloud(rng, 400), 3, axis=0)[rng.permutation(1200)]
    else:
        points = ball_cloud(rng, 5000)
    fast = H.convex_hull(points, tolerance=tolerance)
    quickhull_only(monkeypatch)
    reference = H.convex_hull(points, tolerance=tolerance)
    assert_same_hull(fast, reference)
    np.testing.assert_allclose(fast.normals[np.lexsort(fast.normals.T)], reference.normals[np.lexsort(reference.normals.T)],
                               rtol=0, atol=1e-12)
    if tolerance is None:
        assert set(fast.vertex_indices.tolist()) <= first_occurrences(points)
        assert coordinates(points, fast.vertex_indices) == coordinates(points, QhullHull(points).vertices)
        assert_valid_solid(fast, points, margin=False)
    else:
        # Merged at a float32 tolerance a polygon's corner may turn back
        # within it: planar and convex at every edge is what holds.
        assert_convex_and_containing(fast, points)


def test_a_mesh_is_hulled_by_the_incremental_builder_without_the_quickhull(monkeypatch):
    points = dented_head()

    def no_quickhull(*args, **kwargs):
        raise AssertionError("a small mesh must not need the quickhull")

    monkeypatch.setattr(_quickhull, "_Quickhull", no_quickhull)
    hull = H.convex_hull(points)
    assert set(hull.vertex_indices.tolist()) == set(QhullHull(points).vertices.tolist())
    assert_valid_solid(hull, points, margin=False)


def test_inconsistent_incremental_decisions_fall_back_to_the_quickhull(monkeypatch):
    points = sphere_cloud(np.random.default_rng(22), 3000)
    reference = H.convex_hull(points)

    def inconsistent(self):
        raise _ridges._Inconsistent("a point's visible triangles do not form a disk")

    monkeypatch.setattr(_ridges._RidgeHull, "_check_disks", inconsistent)
    calls = []
    hull = H.convex_hull(points, progress=lambda done, total: calls.append(done))
    assert_same_hull(hull, reference)
    # The restart in the quickhull does not report less done than before.
    assert calls == sorted(calls) and calls[-1] == 3000


def test_the_incremental_order_depends_on_the_coordinates_and_keeps_duplicates_in_order():
    rng = np.random.default_rng(23)
    points = rng.normal(size=(50, 3))
    points[[10, 30, 40]] = points[5]
    points[7] = -0.0
    points[8] = 0.0
    order = _ridges._insertion_order(points)
    assert sorted(order.tolist()) == list(range(50))
    position = np.argsort(order)
    assert position[5] < position[10] < position[30] < position[40]
    assert position[7] < position[8]                  # -0.0 equals 0.0: input order
    # The same coordinates come in the same order whatever the input order.
    shuffled = points[rng.permutation(50)]
    again = _ridges._insertion_order(shuffled)
    assert [tuple(p) for p in points[order]] == [tuple(p) for p in shuffled[again]]


def test_gift_wrapping_refuses_at_once_when_its_budget_is_below_four_faces(monkeypatch):
    monkeypatch.setattr(_giftwrap, "GIFT_WRAP_WORK_LIMIT", 30)

    def never(*args):
        raise AssertionError("the wrap must not start")

    monkeypatch.setattr(_giftwrap, "_highest_triangle", never)
    with pytest.raises(InvalidInputError, match="use convex_hull"):
        H.gift_wrap_hull(np.random.default_rng(24).normal(size=(10, 3)))


def bumpy_surface(rng, n, noise=0.002):
    """A scan-like closed surface: sphere directions pushed out by smooth bumps, float32 coordinates."""
    directions = sphere_cloud(rng, n)
    waves = rng.normal(size=(12, 3)) * 3.0
    radius = 1.0 + 0.05 * np.sin(directions @ waves.T + rng.uniform(0, 6, 12)).sum(axis=1)
    radius += noise * rng.normal(size=n)
    return (directions * radius[:, None] + [0.3, -0.1, 0.2]).astype(np.float32).astype(np.float64)


def spy_restarts(monkeypatch):
    """Record, for every restart of the incremental builder, (entries, passive entries)."""
    restarts = []
    original = _ridges._RidgeHull.restart

    def restart(self, owner, point):
        restarts.append((point.size, int(np.count_nonzero(point >= self.passive))))
        return original(self, owner, point)

    monkeypatch.setattr(_ridges._RidgeHull, "restart", restart)
    return restarts


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_points_riding_passive_through_the_levels_give_qhulls_vertices(seed, monkeypatch):
    points = bumpy_surface(np.random.default_rng(30 + seed), 6000)
    restarts = spy_restarts(monkeypatch)
    hull = H.convex_hull(points)
    # Some levels carried passive points, and the last inserted them all.
    assert any(passive > 0 for _, passive in restarts) and restarts[-1][1] == 0
    assert set(hull.vertex_indices.tolist()) == set(QhullHull(points).vertices.tolist())
    assert_valid_solid(hull, points, margin=False)
    # Without the levels (every point outside the extremes' hull inserted
    # at once) the builder gives the same hull.
    monkeypatch.setattr(_ridges, "_LEVELS", 0)
    assert_same_hull(H.convex_hull(points), hull)


def test_levels_stop_when_the_points_riding_along_are_not_swallowed(monkeypatch):
    # Every point on a sphere is a vertex: one level drops almost none.
    points = sphere_cloud(np.random.default_rng(33), 4000)
    restarts = spy_restarts(monkeypatch)
    hull = H.convex_hull(points)
    passive_levels = [entry for entry in restarts if entry[1] > 0]
    assert len(passive_levels) == 1
    assert set(hull.vertex_indices.tolist()) == set(QhullHull(points).vertices.tolist())


@pytest.mark.parametrize("bits", [1, 18])
def test_later_copies_are_exactly_the_repeated_coordinates(bits, monkeypatch):
    monkeypatch.setattr(_ridges, "_COPY_TABLE_BITS", bits)
    rng = np.random.default_rng(34)
    distinct = np.round(rng.normal(size=(300, 3)), 1)     # some coincide by rounding
    points = distinct[rng.integers(0, 300, 1500)]
    points[[3, 9]] = [0.0, 0.0, 0.0]
    points[[5, 11]] = [-0.0, 0.0, -0.0]                   # -0.0 equals 0.0
    candidates = np.sort(rng.choice(1500, 1000, replace=False))
    copies = _ridges._later_copies(points, candidates)
    _, first = np.unique(points[candidates] + 0.0, axis=0, return_index=True)
    assert copies.tolist() == np.setdiff1d(candidates, candidates[first]).tolist()


def test_colliding_hashes_never_drop_a_first_occurrence(monkeypatch):
    # Keys from the x coordinate alone: different points collide, and a run
    # of equal keys mixes them; only true copies may go.
    original = _ridges._folded_keys
    monkeypatch.setattr(_ridges, "_folded_keys", lambda points: original(points * [1.0, 0.0, 0.0]))
    rng = np.random.default_rng(35)
    base = bumpy_surface(rng, 800)
    base[:, 0] = np.round(base[:, 0], 1)                  # few distinct x: long mixed runs
    points = np.repeat(base, 3, axis=0)[rng.permutation(2400)]
    copies = _ridges._later_copies(points, np.arange(2400))
    assert set(copies.tolist()) <= set(range(2400)) - first_occurrences(points)
    hull = H.convex_hull(points)
    assert set(hull.vertex_indices.tolist()) <= first_occurrences(points)
    assert coordinates(points, hull.vertex_indices) == coordinates(points, QhullHull(points).vertices)


@settings(deadline=None, max_examples=20)
@given(seed=st.integers(0, 2**32 - 1), copies=st.integers(1, 4), noise=st.sampled_from([0.0, 1e-4, 0.002, 0.02]))
def test_scan_like_clouds_with_copies_give_qhulls_vertices(seed, copies, noise):
    rng = np.random.default_rng(seed)
    base = bumpy_surface(rng, 800, noise)
    inner = base * rng.uniform(0.5, 1.0, (800, 1))        # points inside, pruned on the way
    points = np.repeat(np.vstack([base, inner]), copies, axis=0)
    points = points[rng.permutation(points.shape[0])]
    hull = H.convex_hull(points)
    assert set(hull.vertex_indices.tolist()) <= first_occurrences(points)
    assert coordinates(points, hull.vertex_indices) == coordinates(points, QhullHull(points).vertices)
    assert_valid_solid(hull, points, margin=False)


def test_a_sample_sends_a_dense_sphere_to_the_quickhull_without_the_full_pass(monkeypatch):
    points = sphere_cloud(np.random.default_rng(36), 3000)
    monkeypatch.setattr(_quickhull, "_RIDGE_POINTS", 1000)

    def full_pass(*args):
        raise AssertionError("the sample shows far more than the limit outside")

    monkeypatch.setattr(_ridges, "_seen_faces", full_pass)
    hull = H.convex_hull(points)
    assert set(hull.vertex_indices.tolist()) == set(QhullHull(points).vertices.tolist())
    # Just over the limit the sample is not clear: the full pass decides.
    monkeypatch.undo()
    monkeypatch.setattr(_quickhull, "_RIDGE_POINTS", 2500)
    calls = spy_restarts(monkeypatch)
    assert_same_hull(H.convex_hull(points), hull)
    assert not calls                               # over 2500 outside: no restart, the quickhull built it
