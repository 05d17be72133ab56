"""Solids from planes: k-DOP polytopes (Eq. B.32) and enclosing scales."""

import numpy as np
import pytest

from animtools import bounds
from animtools.errors import DegenerateGeometryError


def test_six_axis_planes_make_the_box():
    normals = np.concatenate([np.eye(3), -np.eye(3)])
    offsets = np.array([1.0, 2.0, 3.0, 1.0, 2.0, 3.0])
    vertices, faces = bounds.halfspace_polytope(normals, offsets)
    assert len(vertices) == 8 and len(faces) == 6
    np.testing.assert_allclose(np.sort(np.abs(vertices), axis=0), np.tile([1.0, 2.0, 3.0], (8, 1)))


@pytest.mark.parametrize("k", [6, 14, 18, 26])
def test_kdop_polytope_contains_the_points_and_touches_every_plane(k):
    points = np.random.default_rng(k).normal(size=(500, 3))
    slabs = bounds.kdop(points, k)
    vertices, faces = bounds.slab_polytope(slabs)
    solid = bounds.convex_hull(vertices)
    assert np.all(solid.contains(points))
    # Every slab plane carries a face of the solid (the k-DOP is tight).
    projections = vertices @ slabs.normals.T
    np.testing.assert_allclose(projections.max(axis=0), slabs.maximum, atol=1e-9)
    np.testing.assert_allclose(projections.min(axis=0), slabs.minimum, atol=1e-9)
    # More planes, tighter solid: never larger than the box of the same points.
    assert solid.volume <= bounds.aabb(points).volume + 1e-9


def test_circumscribing_scale_of_a_cube_and_an_octahedron():
    cube = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    assert bounds.circumscribing_scale(cube) == pytest.approx(1.0)
    octahedron = np.concatenate([np.eye(3), -np.eye(3)])
    assert bounds.circumscribing_scale(octahedron) == pytest.approx(np.sqrt(3.0))


def test_planes_that_bound_nothing_raise():
    normals = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0]])
    with pytest.raises(DegenerateGeometryError, match="bound no solid"):
        bounds.halfspace_polytope(normals, np.ones(4))
