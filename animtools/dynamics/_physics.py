"""Closed forms of Parent's physics primer, Appendix B.7.

These serve twice: as tools (orbital speed, terminal velocity, inertia
tensors and the mass properties of a closed triangle mesh) and as oracles for
the integrators of :mod:`animtools.integrators` (projectile, damped
oscillator, Stokes fall).

Corrections to the printed equations (see ERRATA and the notes below):

* Eq. B.99: ``v = (-r w sin wt) i + (r w cos wt) j``.
* Eq. B.122: the centrifugal force is ``+m v^2 R / r`` (outward): it is
  ``-(m a)`` with ``a = -v^2 R / r`` from Eq. B.121.
* Eq. B.137: with ``b = k_d / m`` the envelope is ``e^{-bt/2}``, not
  ``e^{-bt}`` (``d = sqrt(a^2 - b^2/4)`` is right).
* Eq. B.146: ``I' = I + M (|d|^2 E - d d^T)``; the printed matrix garbles
  the yz and zz entries.

Vectors are ``(..., 3)`` float64 arrays (``(..., 2)`` for the planar
circular motion of B.96); scalars broadcast.
"""

from typing import NamedTuple

import numpy as np

from .._arrays import as_float_array, first_index, unit_vectors, vector_norm
from ..errors import DegenerateGeometryError, InvalidInputError

__all__ = [
    "GRAVITATIONAL_CONSTANT",
    "STANDARD_GRAVITY",
    "CircularMotion",
    "circular_motion",
    "centripetal_acceleration",
    "centripetal_force",
    "centrifugal_force",
    "gravitational_force",
    "orbital_speed",
    "projectile",
    "stokes_drag_coefficient",
    "terminal_velocity",
    "stokes_fall",
    "damping_regime",
    "damped_oscillator",
    "kinetic_energy",
    "potential_energy",
    "spring_potential_energy",
    "work",
    "momentum",
    "collide",
    "box_inertia",
    "sphere_inertia",
    "parallel_axis",
    "rotate_inertia",
    "MassProperties",
    "mesh_mass_properties",
]

#: CODATA 2018 value, N m^2 / kg^2 (the book rounds it to 6.67e-11).
GRAVITATIONAL_CONSTANT = 6.67430e-11
#: m / s^2 (Eq. B.109 rounds it to 9.8).
STANDARD_GRAVITY = 9.80665


def _positive(value, name, allow_zero=False):
    array = as_float_array(value, name)
    bad = array < 0 if allow_zero else array <= 0
    if np.any(bad):
        what = "non-negative" if allow_zero else "positive"
        raise InvalidInputError(f"{name} must be {what}, got {array[bad].flat[0]:g} (first at index {first_index(bad)})")
    return array


def _vector(value, name, size=3):
    return as_float_array(value, name, trailing=(size,))


class CircularMotion(NamedTuple):
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


def circular_motion(radius, angular_velocity, t, phase=0.0):
    """Uniform circular motion in the (i, j) plane about the origin.

    Position Eq. B.96 with ``theta = w t + phase`` (B.98), velocity Eq. B.99
    as corrected, acceleration Eq. B.100 (``-w^2 p``).  Each is ``(..., 2)``.
    """
    r = _positive(radius, "radius", allow_zero=True)
    w = as_float_array(angular_velocity, "angular_velocity")
    theta = w * as_float_array(t, "t") + as_float_array(phase, "phase")
    c, s = np.cos(theta), np.sin(theta)
    position = np.stack((r * c, r * s), axis=-1)
    velocity = np.stack((-r * w * s, r * w * c), axis=-1)
    return CircularMotion(position, velocity, -(w * w)[..., None] * position)


def centripetal_acceleration(speed, radius):
    """Magnitude ``v^2 / r`` of the acceleration of uniform circular motion (Eq. B.101)."""
    v = as_float_array(speed, "speed")
    return v * v / _positive(radius, "radius")


def _radial(direction):
    return unit_vectors(_vector(direction, "direction"), "direction")


def centripetal_force(mass, speed, radius, direction=None):
    """Force ``-m v^2 R / r`` holding a body on its circle (Eqs. B.110-B.111, B.121).

    ``direction`` is R, from the centre towards the body; without it the
    (positive) magnitude ``m v^2 / r`` is returned.
    """
    magnitude = _positive(mass, "mass") * centripetal_acceleration(speed, radius)
    return magnitude if direction is None else -magnitude[..., None] * _radial(direction)


def centrifugal_force(mass, speed, radius, direction=None):
    """Fictitious force ``+m v^2 R / r`` seen in the rotating frame (Eq. B.122 as corrected).

    B.122 prints ``-(ma) = -m v^2 R / r``, but with ``a = -v^2 R / r``
    (B.121) ``-(ma)`` points outward, along +R, as a centrifugal force does.
    """
    magnitude = _positive(mass, "mass") * centripetal_acceleration(speed, radius)
    return magnitude if direction is None else magnitude[..., None] * _radial(direction)


def gravitational_force(m1, m2, r, G=GRAVITATIONAL_CONSTANT):
    """Magnitude ``G m1 m2 / r^2`` of Newton's gravitation (Eq. B.108)."""
    return G * _positive(m1, "m1") * _positive(m2, "m2") / _positive(r, "r") ** 2


def orbital_speed(central_mass, radius, G=GRAVITATIONAL_CONSTANT):
    """Speed ``sqrt(G M / r)`` of a circular orbit (Eq. B.112)."""
    return np.sqrt(G * _positive(central_mass, "central_mass") / _positive(radius, "radius"))


def projectile(t, position0, velocity0, gravity=(0.0, 0.0, -STANDARD_GRAVITY)):
    """Position and velocity under constant gravity (Eq. B.95 with a start):
    ``p = p0 + v0 t + g t^2 / 2``, ``v = v0 + g t``.  ``t`` (...) broadcasts
    against the ``(..., 3)`` vectors."""
    t = as_float_array(t, "t")[..., None]
    p0 = _vector(position0, "position0")
    v0 = _vector(velocity0, "velocity0")
    g = _vector(gravity, "gravity")
    return p0 + v0 * t + 0.5 * g * t * t, v0 + g * t


def stokes_drag_coefficient(radius, viscosity):
    """``K n = 6 pi R n`` of the linear drag ``F = -K n v`` on a sphere (Eqs. B.116-B.117)."""
    return 6.0 * np.pi * _positive(radius, "radius") * _positive(viscosity, "viscosity", allow_zero=True)


def terminal_velocity(mass, drag, gravity=(0.0, 0.0, -STANDARD_GRAVITY)):
    """Terminal velocity ``m g / (K n)`` (Eq. B.119), as a vector along ``gravity``.

    ``drag`` is the coefficient ``K n`` of :func:`stokes_drag_coefficient`.
    """
    m = _positive(mass, "mass")
    return (m / _positive(drag, "drag"))[..., None] * _vector(gravity, "gravity")


def stokes_fall(t, mass, drag, position0=(0.0, 0.0, 0.0), velocity0=(0.0, 0.0, 0.0),
                gravity=(0.0, 0.0, -STANDARD_GRAVITY)):
    """Solution of ``m dv/dt = m g - K n v`` (Eq. B.120) from ``(p0, v0)``.

    ``v = v_T + (v0 - v_T) e^{-t/tau}`` and
    ``p = p0 + v_T t + (v0 - v_T) tau (1 - e^{-t/tau})`` with ``tau = m / (K n)``
    and ``v_T`` the terminal velocity of Eq. B.119.  Returns (position, velocity).
    """
    t = as_float_array(t, "t")[..., None]
    m = _positive(mass, "mass")[..., None]
    k = _positive(drag, "drag")[..., None]
    g = _vector(gravity, "gravity")
    p0 = _vector(position0, "position0")
    v0 = _vector(velocity0, "velocity0")
    tau = m / k
    vt = tau * g
    # expm1 keeps 1 - e^{-t/tau} accurate when t << tau.
    grown = -np.expm1(-t / tau)
    return p0 + vt * t + (v0 - vt) * tau * grown, vt + (v0 - vt) * (1.0 - grown)


def damping_regime(stiffness, damping, mass=1.0):
    """'undamped', 'underdamped', 'critically damped' or 'overdamped' for
    ``m x'' + k_d x' + k x = 0`` (Eqs. B.135-B.137): compares ``b = k_d / m``
    with ``2a``, ``a^2 = k / m``.  Scalars only."""
    k = float(_positive(stiffness, "stiffness", allow_zero=True))
    c = float(_positive(damping, "damping", allow_zero=True))
    m = float(_positive(mass, "mass"))
    if c == 0.0:
        return "undamped"
    disc = (c / m) ** 2 / 4.0 - k / m
    if disc < 0:
        return "underdamped"
    return "critically damped" if disc == 0 else "overdamped"


def _envelopes(t, beta, sigma):
    """``e^{-beta t} C(t)`` and ``e^{-beta t} S(t)`` for the damped oscillator.

    ``C`` and ``S`` solve ``C'' = -sigma C`` with C(0)=1, C'(0)=0 and S(0)=0,
    S'(0)=1: cos/sin for sigma > 0, cosh/sinh for sigma < 0, 1 and t at
    sigma = 0.  Written so that the regimes join smoothly (sin(st)/s -> t)
    and no large cosh meets a tiny exponential.
    """
    s = np.sqrt(np.abs(sigma))
    u = s * t
    decay = np.exp(-beta * t)
    ec = np.empty(np.broadcast(t, beta, sigma).shape)
    es = np.empty_like(ec)
    t, beta, sigma, s, u, decay = np.broadcast_arrays(t, beta, sigma, s, u, decay)

    under = sigma > 0
    ec[under] = decay[under] * np.cos(u[under])
    es[under] = decay[under] * t[under] * np.sinc(u[under] / np.pi)

    over = ~under
    small = over & (u <= 20.0)
    uu = u[small]
    sinhc = np.ones_like(uu)
    nz = uu != 0
    sinhc[nz] = np.sinh(uu[nz]) / uu[nz]
    ec[small] = decay[small] * np.cosh(uu)
    es[small] = decay[small] * t[small] * sinhc

    large = over & (u > 20.0)
    grow = np.exp((s[large] - beta[large]) * t[large])
    fall = np.exp(-(s[large] + beta[large]) * t[large])
    ec[large] = 0.5 * (grow + fall)
    es[large] = 0.5 * (grow - fall) / s[large]
    return ec, es


def damped_oscillator(t, x0, v0, stiffness, damping=0.0, mass=1.0):
    """Displacement and velocity of ``m x'' + k_d x' + k x = 0`` (Eqs. B.135-B.137).

    With ``b = k_d / m``, ``a^2 = k / m``, ``beta = b / 2``:
    ``x = e^{-beta t} (x0 C + (v0 + beta x0) S)`` and
    ``v = e^{-beta t} (v0 C - (beta v0 + a^2 x0) S)``, where C, S are
    cos(dt), sin(dt)/d with ``d = sqrt(a^2 - b^2/4)`` (under-damped, Eq. B.137
    as corrected: envelope ``e^{-bt/2}``), 1, t (critical) or cosh, sinh/s
    with ``s = sqrt(b^2/4 - a^2)`` (over-damped).  ``k = 0`` gives the pure
    damping solution ``x0 + v0 (1 - e^{-bt}) / b``.  Everything broadcasts.
    """
    t = as_float_array(t, "t")
    x0 = as_float_array(x0, "x0")
    v0 = as_float_array(v0, "v0")
    m = _positive(mass, "mass")
    a2 = _positive(stiffness, "stiffness", allow_zero=True) / m
    beta = 0.5 * _positive(damping, "damping", allow_zero=True) / m
    ec, es = _envelopes(t, beta, a2 - beta * beta)
    return ec * x0 + es * (v0 + beta * x0), ec * v0 - es * (beta * v0 + a2 * x0)


def kinetic_energy(mass, velocity):
    """``K = m |v|^2 / 2`` (Eq. B.125); ``velocity`` is (..., 3)."""
    v = _vector(velocity, "velocity")
    return 0.5 * _positive(mass, "mass") * np.sum(v * v, axis=-1)


def potential_energy(mass, height, g=STANDARD_GRAVITY):
    """Gravitational potential ``U = m g h`` (Eq. B.124)."""
    return _positive(mass, "mass") * g * as_float_array(height, "height")


def spring_potential_energy(stiffness, displacement):
    """``U = k x^2 / 2`` (Eq. B.132); ``displacement`` may be a scalar or (..., 3) if given as such."""
    x = as_float_array(displacement, "displacement")
    return 0.5 * _positive(stiffness, "stiffness", allow_zero=True) * x * x


def work(force, displacement):
    """``W = F . d`` for a constant force (Eq. B.123, B.124 for the lift ``m g h``)."""
    return np.sum(_vector(force, "force") * _vector(displacement, "displacement"), axis=-1)


def momentum(masses, velocities):
    """Total momentum ``sum m_i v_i`` (Eq. B.130) of ``(n,)`` masses and ``(n, 3)`` velocities."""
    m = _positive(masses, "masses")
    v = _vector(velocities, "velocities")
    return np.sum(m[..., None] * v, axis=-2)


def collide(m1, v1, m2, v2, normal=None, restitution=1.0):
    """Velocities after a collision of two bodies that conserves momentum (Eq. B.130).

    The relative normal velocity is reversed and scaled by ``restitution``
    (1: elastic, kinetic energy kept; 0: perfectly inelastic, the bodies
    move on together along the normal).  1-D when ``normal`` is None (v1,
    v2 scalars or arrays of them); otherwise (..., 3) vectors and the
    impulse acts along ``normal`` only, tangential velocities unchanged.
    Returns ``(v1', v2')``.
    """
    m1 = _positive(m1, "m1")
    m2 = _positive(m2, "m2")
    e = as_float_array(restitution, "restitution")
    if np.any((e < 0) | (e > 1)):
        raise InvalidInputError(f"restitution must lie in [0, 1], got {e}")
    if normal is None:
        v1 = as_float_array(v1, "v1")
        v2 = as_float_array(v2, "v2")
        approach = v1 - v2
        j = (1.0 + e) * approach * m1 * m2 / (m1 + m2)
        return v1 - j / m1, v2 + j / m2
    n = unit_vectors(_vector(normal, "normal"), "normal")
    v1 = _vector(v1, "v1")
    v2 = _vector(v2, "v2")
    approach = np.sum((v1 - v2) * n, axis=-1)
    j = ((1.0 + e) * approach * m1 * m2 / (m1 + m2))[..., None] * n
    return v1 - j / m1[..., None], v2 + j / m2[..., None]


def box_inertia(mass, size):
    """Inertia tensor of a solid box about its centre (Eq. B.144).

    ``size`` is (..., 3), the side lengths a, b, c along x, y, z.
    """
    m = _positive(mass, "mass")
    a, b, c = np.moveaxis(_positive(_vector(size, "size"), "size"), -1, 0)
    diagonal = np.stack((b * b + c * c, a * a + c * c, a * a + b * b), axis=-1) * (m / 12.0)[..., None]
    return diagonal[..., :, None] * np.eye(3)


def sphere_inertia(mass, radius):
    """Inertia tensor ``2 M R^2 / 5 E`` of a solid sphere about its centre (Eq. B.145)."""
    moment = 0.4 * _positive(mass, "mass") * _positive(radius, "radius") ** 2
    return moment[..., None, None] * np.eye(3)


def _inertia(value, name="inertia"):
    inertia = as_float_array(value, name, trailing=(3, 3))
    if not np.allclose(inertia, np.swapaxes(inertia, -1, -2), rtol=1e-9,
                       atol=1e-12 * np.max(np.abs(inertia), initial=0.0)):
        raise InvalidInputError(f"{name} must be a symmetric 3x3 matrix")
    return inertia


def parallel_axis(inertia, mass, offset):
    """Inertia about parallel axes through a point ``offset`` from the centre of mass.

    Eq. B.146 as corrected: ``I' = I + M (|d|^2 E - d d^T)`` -- diagonal
    ``I_xx + M (Y^2 + Z^2)`` etc. and off-diagonal ``-I_xy - M X Y`` etc. in
    the signed-matrix form of B.141.  ``inertia`` must be about the centre
    of mass (the rule does not chain from an arbitrary point).  The sign of
    ``offset`` does not matter.
    """
    inertia = _inertia(inertia)
    m = _positive(mass, "mass")
    d = _vector(offset, "offset")
    dd = np.sum(d * d, axis=-1)
    shift = dd[..., None, None] * np.eye(3) - d[..., :, None] * d[..., None, :]
    return inertia + m[..., None, None] * shift


def rotate_inertia(inertia, rotation):
    """Inertia expressed in a rotated frame, ``R I R^T`` (Eq. B.147; ``R^-1 = R^T``).

    ``rotation`` (..., 3, 3) must be orthogonal with determinant +1 (to 1e-6).
    """
    inertia = _inertia(inertia)
    r = as_float_array(rotation, "rotation", trailing=(3, 3))
    gram = r @ np.swapaxes(r, -1, -2)
    if not np.allclose(gram, np.eye(3), atol=1e-6) or np.any(np.linalg.det(r) <= 0):
        raise InvalidInputError("rotation must be a proper rotation matrix (orthonormal, determinant +1)")
    return r @ inertia @ np.swapaxes(r, -1, -2)


class MassProperties(NamedTuple):
    """Result of :func:`mesh_mass_properties`.

    ``inertia`` is about the centre of mass, axes parallel to the mesh's;
    ``principal_moments`` (ascending) and ``principal_axes`` (columns) are
    its eigen-decomposition.
    """

    volume: float
    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray
    principal_moments: np.ndarray
    principal_axes: np.ndarray


def _check_closed(triangles, vertex_count):
    if triangles.size == 0:
        raise DegenerateGeometryError("the mesh has no triangles")
    if triangles.min() < 0 or triangles.max() >= vertex_count:
        raise InvalidInputError(f"triangle indices must lie in [0, {vertex_count - 1}]")
    a, b, c = triangles.T
    repeated = (a == b) | (b == c) | (c == a)
    if np.any(repeated):
        raise InvalidInputError(
            f"{np.count_nonzero(repeated)} triangle(s) repeat a vertex (first: triangle {int(np.argmax(repeated))})")
    directed = np.concatenate((triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]))
    keys = directed[:, 0].astype(np.int64) * vertex_count + directed[:, 1]
    unique_keys, counts = np.unique(keys, return_counts=True)
    if np.any(counts > 1):
        raise InvalidInputError(
            f"{np.count_nonzero(counts > 1)} edge(s) are traversed twice in the same direction: the winding is"
            " inconsistent or the mesh is non-manifold (recalculate normals, merge by distance)")
    reverse = directed[:, 1].astype(np.int64) * vertex_count + directed[:, 0]
    unmatched = ~np.isin(reverse, unique_keys)
    if np.any(unmatched):
        raise InvalidInputError(
            f"the mesh is not closed: {np.count_nonzero(unmatched)} boundary edge(s), e.g. between vertices"
            f" {tuple(int(i) for i in directed[np.argmax(unmatched)])}; volume and inertia need a watertight mesh")


def mesh_mass_properties(vertices, triangles, density=1.0, allow_inside_out=False):
    """Volume, mass, centre of mass and inertia of a solid bounded by a closed triangle mesh.

    By the divergence theorem the solid is a sum of signed tetrahedra, one
    per triangle, from a reference point (the mean vertex, which keeps the
    sums well conditioned far from the origin).  For a tetrahedron with
    vertices 0, a, b, c and signed volume ``V = a . (b x c) / 6``, the second
    moment is ``int x x^T dV = V/20 (a a^T + b b^T + c c^T + s s^T)``,
    ``s = a + b + c``; the inertia of Eq. B.142 is then
    ``I = rho (tr(C) E - C)`` with C the second moment about the centre of
    mass.

    ``triangles`` (T, 3) index ``vertices`` (V, 3) and must wind
    counter-clockwise seen from outside (Blender's outward normals).  The
    mesh must be closed and consistently wound (every edge shared by exactly
    two triangles, traversed once each way); disjoint closed shells are
    fine.  A negative total volume means the faces point inward: that raises
    unless ``allow_inside_out`` (then the sign is flipped).  Zero volume raises
    DegenerateGeometryError; non-positive density raises InvalidInputError.
    """
    v = as_float_array(vertices, "vertices", trailing=(3,))
    if v.ndim != 2:
        raise InvalidInputError(f"vertices must have shape (V, 3), got {v.shape}")
    tri = np.asarray(triangles)
    if tri.ndim != 2 or tri.shape[1] != 3 or not (np.issubdtype(tri.dtype, np.integer) or tri.size == 0):
        raise InvalidInputError(f"triangles must be an integer array of shape (T, 3), got {tri.dtype} {tri.shape}")
    density = float(_positive(density, "density"))
    _check_closed(tri, v.shape[0])

    reference = v.mean(axis=0)
    p = v - reference
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    volumes = np.sum(a * np.cross(b, c), axis=-1) / 6.0
    volume = float(np.sum(volumes))
    scale = float(np.max(vector_norm(p), initial=0.0)) ** 3
    if not abs(volume) > 1e-12 * scale:
        raise DegenerateGeometryError(f"the mesh encloses no volume (volume {volume:g})")
    if volume < 0:
        if not allow_inside_out:
            raise InvalidInputError(
                f"the mesh's faces point inward (signed volume {volume:g}); flip or recalculate its normals")
        volumes, volume = -volumes, -volume
    s = a + b + c
    first = np.sum(volumes[:, None] * s, axis=0) / 4.0
    centroid = first / volume
    second = np.einsum("t,tij->ij", volumes / 20.0,
                       a[:, :, None] * a[:, None, :] + b[:, :, None] * b[:, None, :]
                       + c[:, :, None] * c[:, None, :] + s[:, :, None] * s[:, None, :])
    covariance = second - volume * np.outer(centroid, centroid)
    covariance = 0.5 * (covariance + covariance.T)
    inertia = density * (np.trace(covariance) * np.eye(3) - covariance)
    moments, axes = np.linalg.eigh(inertia)
    mass = density * volume
    return MassProperties(volume, mass, reference + centroid, inertia, moments, axes)
