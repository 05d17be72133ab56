"""Physics primer B.7: closed forms checked against their differential
equations and conservation laws, inertia tensors (B.144-B.147 as corrected)
and the mass properties of closed triangle meshes."""

import numpy as np
import pytest
import scipy.integrate
import scipy.spatial
from hypothesis import given, settings
from hypothesis import strategies as st

from animtools import dynamics
from animtools.errors import DegenerateGeometryError, InvalidInputError

G = dynamics.STANDARD_GRAVITY


def test_circular_motion_b96_b101():
    r, w = 2.5, 1.7
    t = np.linspace(0.0, 4.0, 9)
    motion = dynamics.circular_motion(r, w, t, phase=0.3)
    np.testing.assert_allclose(np.linalg.norm(motion.position, axis=-1), r)
    np.testing.assert_allclose(np.linalg.norm(motion.velocity, axis=-1), r * w)
    np.testing.assert_allclose(np.sum(motion.position * motion.velocity, axis=-1), 0.0, atol=1e-12)
    np.testing.assert_allclose(motion.acceleration, -w * w * motion.position)
    np.testing.assert_allclose(np.linalg.norm(motion.acceleration, axis=-1),
                               dynamics.centripetal_acceleration(r * w, r))
    # Velocity is the derivative of position (Eq. B.99 as corrected: + r w cos j).
    eps = 1e-6
    numeric = (dynamics.circular_motion(r, w, t + eps, 0.3).position
               - dynamics.circular_motion(r, w, t - eps, 0.3).position) / (2 * eps)
    np.testing.assert_allclose(motion.velocity, numeric, atol=1e-8)


def test_orbital_speed_balances_gravity():
    earth, moon_distance = 5.972e24, 3.844e8
    v = dynamics.orbital_speed(earth, moon_distance)
    assert v == pytest.approx(1018.0, rel=0.01)  # the Moon's mean orbital speed, m/s
    np.testing.assert_allclose(dynamics.centripetal_force(7.35e22, v, moon_distance),
                               dynamics.gravitational_force(7.35e22, earth, moon_distance), rtol=1e-12)


def test_centripetal_and_centrifugal_forces_are_opposite():
    direction = np.array([3.0, 4.0, 0.0])
    inward = dynamics.centripetal_force(2.0, 3.0, 1.5, direction)
    outward = dynamics.centrifugal_force(2.0, 3.0, 1.5, direction)
    np.testing.assert_allclose(inward, -2.0 * 9.0 / 1.5 * direction / 5.0)
    np.testing.assert_allclose(outward, -inward)
    assert np.dot(outward, direction) > 0


def test_projectile_and_energy():
    p0, v0 = np.array([0.0, 0.0, 10.0]), np.array([2.0, 0.0, 0.0])
    t = np.sqrt(2 * 10.0 / G)
    p, v = dynamics.projectile(t, p0, v0)
    assert p[2] == pytest.approx(0.0, abs=1e-12)
    # B.126-B.127: falling through h gains v^2 = 2 g h, K = m g h on top of the start.
    m = 3.0
    k_gain = dynamics.kinetic_energy(m, v) - dynamics.kinetic_energy(m, v0)
    assert k_gain == pytest.approx(float(dynamics.potential_energy(m, 10.0)), rel=1e-12)
    assert float(dynamics.work([0.0, 0.0, m * G], [0.0, 0.0, 10.0])) == pytest.approx(m * G * 10.0)
    assert float(dynamics.spring_potential_energy(4.0, 0.5)) == pytest.approx(0.5)


def test_stokes_fall_terminal_velocity_and_ode():
    radius, viscosity, mass = 0.01, 1.5, 0.004
    drag = dynamics.stokes_drag_coefficient(radius, viscosity)
    assert drag == pytest.approx(6 * np.pi * radius * viscosity)
    vt = dynamics.terminal_velocity(mass, drag)
    np.testing.assert_allclose(vt, [0.0, 0.0, -mass * G / (6 * np.pi * radius * viscosity)])
    t = np.linspace(0.0, 1.0, 11)
    p, v = dynamics.stokes_fall(t, mass, drag, velocity0=[1.0, 0.0, 0.0])
    np.testing.assert_allclose(v[-1], vt, atol=1e-9)
    # m dv/dt = m g - K n v (Eq. B.120), and p' = v.
    eps = 1e-6
    p1, v1 = dynamics.stokes_fall(t + eps, mass, drag, velocity0=[1.0, 0.0, 0.0])
    p2, v2 = dynamics.stokes_fall(t - eps, mass, drag, velocity0=[1.0, 0.0, 0.0])
    np.testing.assert_allclose(mass * (v1 - v2) / (2 * eps), mass * np.array([0, 0, -G]) - drag * v, atol=1e-7)
    np.testing.assert_allclose((p1 - p2) / (2 * eps), v, atol=1e-7)


def rounded(low, high):
    # scipy's step-size control itself warns on values like 1e-173.
    return st.floats(low, high).map(lambda x: round(x, 6))


@settings(deadline=None, max_examples=50)
@given(rounded(0.0, 20.0), rounded(0.0, 12.0), rounded(0.2, 3.0), rounded(-2, 2), rounded(-2, 2))
def test_damped_oscillator_matches_numerical_solution(k, c, m, x0, v0):
    t = np.linspace(0.0, 3.0, 7)
    sol = scipy.integrate.solve_ivp(lambda _, y: [y[1], (-k * y[0] - c * y[1]) / m], (0, 3), [x0, v0],
                                    t_eval=t, rtol=1e-12, atol=1e-14, method="DOP853")
    x, v = dynamics.damped_oscillator(t, x0, v0, k, c, m)
    # The tolerance is scipy's (stiff over-damped cases cost it ~1e-8); a
    # wrong regime or envelope would be off by O(1).
    np.testing.assert_allclose(x, sol.y[0], atol=1e-6)
    np.testing.assert_allclose(v, sol.y[1], atol=1e-6)


def test_damping_regimes_join_smoothly_and_b137_envelope():
    k, m = 4.0, 1.0  # a = 2: critical damping at k_d = 4
    assert dynamics.damping_regime(k, 0.0, m) == "undamped"
    assert dynamics.damping_regime(k, 3.0, m) == "underdamped"
    assert dynamics.damping_regime(k, 4.0, m) == "critically damped"
    assert dynamics.damping_regime(k, 5.0, m) == "overdamped"
    t = np.linspace(0.0, 5.0, 21)
    critical = dynamics.damped_oscillator(t, 1.0, 0.5, k, 4.0, m)[0]
    np.testing.assert_allclose(critical, np.exp(-2 * t) * (1 + 2.5 * t), rtol=1e-12)
    for c in (4.0 - 1e-7, 4.0 + 1e-7):
        np.testing.assert_allclose(dynamics.damped_oscillator(t, 1.0, 0.5, k, c, m)[0], critical, atol=1e-7)
    # Under-damped: x = C e^{-bt/2} cos(dt + theta0) with b = k_d / m; the
    # envelope printed in Eq. B.137, e^{-bt}, does not solve Eq. B.136.
    b, d = 1.0, np.sqrt(4.0 - 0.25)
    x = dynamics.damped_oscillator(t, 1.0, -0.5, k, b, m)[0]
    np.testing.assert_allclose(x, np.exp(-b * t / 2) * np.cos(d * t), atol=1e-12)
    printed = np.exp(-b * t) * np.cos(d * t)
    assert np.max(np.abs(printed - x)) > 0.1
    # Damping without a spring: x = C e^{-bt} + D.
    x = dynamics.damped_oscillator(t, 1.0, 2.0, 0.0, 4.0, 2.0)[0]
    np.testing.assert_allclose(x, 1.0 + 2.0 * (1 - np.exp(-2.0 * t)) / 2.0, rtol=1e-12)
    # Long over-damped times neither overflow nor lose the slow mode.
    x = dynamics.damped_oscillator(1e4, 1.0, 0.0, 1.0, 100.0, 1.0)[0]
    slow = -50 + np.sqrt(2500 - 1)
    assert x == pytest.approx(np.exp(slow * 1e4) * (1 - slow / (slow - (-50 - np.sqrt(2499)))) / 1, rel=1e-6)


@settings(deadline=None, max_examples=50)
@given(st.floats(0.1, 10), st.floats(0.1, 10), st.floats(-5, 5), st.floats(-5, 5), st.floats(0, 1))
def test_collision_1d_conserves_momentum(m1, m2, v1, v2, e):
    a, b = dynamics.collide(m1, v1, m2, v2, restitution=e)
    assert m1 * a + m2 * b == pytest.approx(m1 * v1 + m2 * v2, abs=1e-9)
    assert b - a == pytest.approx(-e * (v2 - v1), abs=1e-9)
    before = 0.5 * m1 * v1 ** 2 + 0.5 * m2 * v2 ** 2
    after = 0.5 * m1 * a ** 2 + 0.5 * m2 * b ** 2
    assert after <= before + 1e-9
    if e == 1.0:
        assert after == pytest.approx(before, abs=1e-9)


def test_collision_3d():
    rng = np.random.default_rng(3)
    m1, m2 = np.array([1.0, 2.0, 5.0]), np.array([3.0, 2.0, 0.5])
    v1, v2, n = rng.normal(size=(3, 3)), rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
    a, b = dynamics.collide(m1, v1, m2, v2, normal=n, restitution=[1.0, 0.5, 0.0])
    np.testing.assert_allclose(m1[:, None] * a + m2[:, None] * b, m1[:, None] * v1 + m2[:, None] * v2, atol=1e-12)
    unit = n / np.linalg.norm(n, axis=-1, keepdims=True)
    tangential = lambda v: v - np.sum(v * unit, -1, keepdims=True) * unit  # noqa: E731
    np.testing.assert_allclose(tangential(a), tangential(v1), atol=1e-12)
    np.testing.assert_allclose(np.sum((b - a) * unit, -1), -np.array([1.0, 0.5, 0.0]) * np.sum((v2 - v1) * unit, -1),
                               atol=1e-12)
    kinetic = lambda m, v: 0.5 * m * np.sum(v * v, -1)  # noqa: E731
    assert kinetic(m1, a)[0] + kinetic(m2, b)[0] == pytest.approx(kinetic(m1, v1)[0] + kinetic(m2, v2)[0])
    # Equal masses, elastic, head on: the velocities swap.
    a, b = dynamics.collide(1.0, [1.0, 0, 0], 1.0, [-2.0, 0, 0], normal=[1, 0, 0])
    np.testing.assert_allclose(a, [-2.0, 0, 0]) and np.testing.assert_allclose(b, [1.0, 0, 0])
    np.testing.assert_allclose(dynamics.momentum([1.0, 2.0], [[1, 0, 0], [0, 1, 0]]), [1, 2, 0])


# ---------------------------------------------------------------- inertia


def box_mesh(size, center=(0.0, 0.0, 0.0)):
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
    return outward_hull(corners * size + center)


def outward_hull(points):
    hull = scipy.spatial.ConvexHull(points)
    tri = hull.simplices.copy()
    centre = points[hull.vertices].mean(axis=0)
    normal = np.cross(points[tri[:, 1]] - points[tri[:, 0]], points[tri[:, 2]] - points[tri[:, 0]])
    flip = np.sum(normal * (points[tri[:, 0]] - centre), axis=-1) < 0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    return points, tri


def icosphere(subdivisions):
    t = (1 + 5 ** 0.5) / 2
    v = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
         [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
         [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11],
         [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    vertices = [np.array(p, float) / np.linalg.norm(p) for p in v]
    faces = f
    for _ in range(subdivisions):
        cache, new_faces = {}, []

        def middle(i, j):
            key = (min(i, j), max(i, j))
            if key not in cache:
                p = vertices[i] + vertices[j]
                vertices.append(p / np.linalg.norm(p))
                cache[key] = len(vertices) - 1
            return cache[key]
        for a, b, c in faces:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            new_faces += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        faces = new_faces
    return np.array(vertices), np.array(faces)


def test_box_and_sphere_closed_forms():
    np.testing.assert_allclose(dynamics.box_inertia(12.0, [1.0, 2.0, 3.0]), np.diag([13.0, 10.0, 5.0]))
    np.testing.assert_allclose(dynamics.sphere_inertia(5.0, 2.0), 8.0 * np.eye(3))
    assert dynamics.box_inertia([1.0, 2.0], [[1, 1, 1], [1, 1, 1]]).shape == (2, 3, 3)


def test_box_mesh_matches_b144():
    size, centre, density = np.array([2.0, 3.0, 0.5]), np.array([10.0, -4.0, 7.0]), 2.5
    props = dynamics.mesh_mass_properties(*box_mesh(size, centre), density=density)
    assert props.volume == pytest.approx(3.0, rel=1e-13)
    assert props.mass == pytest.approx(7.5, rel=1e-13)
    np.testing.assert_allclose(props.center_of_mass, centre, atol=1e-12)
    np.testing.assert_allclose(props.inertia, dynamics.box_inertia(7.5, size), atol=1e-12)
    np.testing.assert_allclose(props.principal_moments, np.sort(np.diag(dynamics.box_inertia(7.5, size))))


def test_rotated_box_mesh_matches_rotate_inertia():
    rng = np.random.default_rng(7)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    rotation = q * np.sign(np.linalg.det(q))
    size = np.array([1.0, 2.0, 4.0])
    points, tri = box_mesh(size)
    props = dynamics.mesh_mass_properties(points @ rotation.T + [1.0, 2.0, 3.0], tri, density=1.0)
    expected = dynamics.rotate_inertia(dynamics.box_inertia(8.0, size), rotation)
    np.testing.assert_allclose(props.inertia, expected, atol=1e-11)


def test_icosphere_converges_to_b145():
    errors = []
    for level in range(4):
        v, f = icosphere(level)
        props = dynamics.mesh_mass_properties(v, f, density=3.0)
        exact = dynamics.sphere_inertia(props.mass, 1.0)
        errors.append(np.max(np.abs(props.inertia - exact)) / exact[0, 0])
        # The polyhedron is inscribed: less volume than the sphere, symmetric inertia.
        assert props.volume < 4 / 3 * np.pi
        np.testing.assert_allclose(props.center_of_mass, 0.0, atol=1e-12)
        np.testing.assert_allclose(props.principal_moments, props.principal_moments[0], rtol=1e-10)
    # Inscribed-polyhedron error falls ~4x per subdivision (O(edge^2)).
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert ratios[0] > 3.0 and np.all(ratios[1:] > 3.7) and errors[-1] < 7e-3
    # Against the sphere of the same volume the error is smaller still.
    v, f = icosphere(3)
    props = dynamics.mesh_mass_properties(v, f)
    radius = (props.volume * 3 / (4 * np.pi)) ** (1 / 3)
    np.testing.assert_allclose(props.inertia, dynamics.sphere_inertia(props.mass, radius), rtol=2e-3, atol=1e-12)


def test_mesh_against_monte_carlo():
    rng = np.random.default_rng(11)
    points, tri = outward_hull(rng.normal(size=(20, 3)) * [1.0, 0.6, 0.3] + [0.4, -0.2, 0.1])
    props = dynamics.mesh_mass_properties(points, tri, density=2.0)
    hull = scipy.spatial.Delaunay(points)
    low, high = points.min(axis=0), points.max(axis=0)
    samples = rng.uniform(low, high, size=(400_000, 3))
    inside = samples[hull.find_simplex(samples) >= 0]
    box_volume = np.prod(high - low)
    volume = box_volume * len(inside) / len(samples)
    assert props.volume == pytest.approx(volume, rel=0.01)
    np.testing.assert_allclose(props.center_of_mass, inside.mean(axis=0), atol=0.01)
    r = inside - props.center_of_mass
    mc = 2.0 * volume * np.mean(np.sum(r * r, -1)[:, None, None] * np.eye(3) - r[:, :, None] * r[:, None, :], axis=0)
    np.testing.assert_allclose(props.inertia, mc, atol=0.02 * np.max(np.abs(mc)))


def test_mesh_properties_translation_invariant():
    v, f = icosphere(1)
    v = v * [1.0, 2.0, 0.5] + [0.3, 0.0, 0.0]
    v[:, 0] += 0.3 * v[:, 1] ** 2  # break the symmetry
    a = dynamics.mesh_mass_properties(v, f)
    shift = np.array([1000.0, -250.0, 40.0])
    b = dynamics.mesh_mass_properties(v + shift, f)
    np.testing.assert_allclose(b.center_of_mass, a.center_of_mass + shift, rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(b.inertia, a.inertia, rtol=1e-9, atol=1e-11)
    assert b.volume == pytest.approx(a.volume, rel=1e-12)


def point_cloud_inertia(points, masses, about):
    r = points - about
    return np.einsum("n,nij->ij", masses, np.sum(r * r, -1)[:, None, None] * np.eye(3) - r[:, :, None] * r[:, None, :])


def test_parallel_axis_corrected_b146():
    rng = np.random.default_rng(5)
    points, masses = rng.normal(size=(50, 3)), rng.uniform(0.5, 2.0, 50)
    com = masses @ points / masses.sum()
    about_com = point_cloud_inertia(points, masses, com)
    target = np.array([1.0, -2.0, 0.5])
    expected = point_cloud_inertia(points, masses, target)
    np.testing.assert_allclose(dynamics.parallel_axis(about_com, masses.sum(), target - com), expected, rtol=1e-12)
    np.testing.assert_allclose(dynamics.parallel_axis(about_com, masses.sum(), com - target), expected, rtol=1e-12)
    # The printed B.146 (zz entry I_zz + M X^2 + Y^2) is not this.
    X, Y, _ = target - com
    assert abs(about_com[2, 2] + masses.sum() * X ** 2 + Y ** 2 - expected[2, 2]) > 1e-3


@settings(deadline=None, max_examples=50)
@given(st.lists(st.floats(-3, 3), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 0.1),
       st.integers(0, 2 ** 31))
def test_rotate_inertia_invariants(q, seed):
    w, x, y, z = np.array(q) / np.linalg.norm(q)
    rotation = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    rng = np.random.default_rng(seed)
    points, masses = rng.normal(size=(10, 3)), rng.uniform(0.5, 2.0, 10)
    inertia = point_cloud_inertia(points, masses, np.zeros(3))
    rotated = dynamics.rotate_inertia(inertia, rotation)
    assert np.trace(rotated) == pytest.approx(np.trace(inertia), rel=1e-12)
    np.testing.assert_allclose(np.linalg.eigvalsh(rotated), np.linalg.eigvalsh(inertia), rtol=1e-10, atol=1e-12)
    # R I R^T is the inertia of the rotated body.
    np.testing.assert_allclose(rotated, point_cloud_inertia(points @ rotation.T, masses, np.zeros(3)),
                               rtol=1e-10, atol=1e-10)


def test_mesh_errors():
    points, tri = box_mesh([1.0, 1.0, 1.0])
    with pytest.raises(InvalidInputError, match="not closed"):
        dynamics.mesh_mass_properties(points, tri[1:])
    with pytest.raises(InvalidInputError, match="inward"):
        dynamics.mesh_mass_properties(points, tri[:, ::-1])
    flipped_props = dynamics.mesh_mass_properties(points, tri[:, ::-1], allow_inside_out=True)
    assert flipped_props.volume == pytest.approx(1.0)
    one_flipped = tri.copy()
    one_flipped[0] = one_flipped[0, ::-1]
    with pytest.raises(InvalidInputError, match="inconsistent"):
        dynamics.mesh_mass_properties(points, one_flipped)
    with pytest.raises(InvalidInputError, match="positive"):
        dynamics.mesh_mass_properties(points, tri, density=0.0)
    with pytest.raises(InvalidInputError, match="indices"):
        dynamics.mesh_mass_properties(points, tri + 1)
    with pytest.raises(InvalidInputError, match="repeat"):
        dynamics.mesh_mass_properties(points, np.vstack((tri, [[0, 0, 1]])))
    with pytest.raises(DegenerateGeometryError, match="no volume"):
        dynamics.mesh_mass_properties(points[:3], np.array([[0, 1, 2], [0, 2, 1]]))
    with pytest.raises(InvalidInputError, match="integer"):
        dynamics.mesh_mass_properties(points, tri.astype(float))
    with pytest.raises(InvalidInputError, match="rotation"):
        dynamics.rotate_inertia(np.eye(3), np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(InvalidInputError, match="symmetric"):
        dynamics.parallel_axis([[1, 2, 0], [0, 1, 0], [0, 0, 1]], 1.0, [0, 0, 0])
    with pytest.raises(InvalidInputError, match="positive"):
        dynamics.box_inertia(-1.0, [1, 1, 1])
    with pytest.raises(InvalidInputError, match="restitution"):
        dynamics.collide(1.0, 1.0, 1.0, 0.0, restitution=1.5)
