"""Closed forms of Parent's physics primer, Appendix B.7.

These serve twice: as tools (orbital speed, terminal velocity, inertia
tensors and the mass properties of a closed triangle mesh) and as oracles for
the integrators of :mod:`animtools.dynamics` (projectile, damped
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
import numpy.typing as npt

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
    """Result of :func:`circular_motion`, each field ``(..., 2)`` in the (i, j) plane.

    Attributes
    ----------
    position : (..., 2) numpy.ndarray
        ``r (cos theta, sin theta)`` (Eq. B.96).
    velocity : (..., 2) numpy.ndarray
        ``r w (-sin theta, cos theta)`` (Eq. B.99 as corrected).
    acceleration : (..., 2) numpy.ndarray
        ``-w^2 position`` (Eq. B.100).

    Examples
    --------
    >>> from animtools import dynamics
    >>> motion = dynamics.circular_motion(1.0, 2.0, np.pi / 8)
    >>> np.round(motion.position, 6).tolist(), np.round(motion.velocity, 6).tolist()
    ([0.707107, 0.707107], [-1.414214, 1.414214])
    >>> np.round(motion.acceleration, 6).tolist()
    [-2.828427, -2.828427]
    """

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


def circular_motion(radius: npt.ArrayLike, angular_velocity: npt.ArrayLike, t: npt.ArrayLike,
                    phase: npt.ArrayLike = 0.0) -> CircularMotion:
    """Uniform circular motion in the (i, j) plane about the origin.

    Position Eq. B.96 with ``theta = w t + phase`` (B.98), velocity Eq. B.99
    as corrected, acceleration Eq. B.100 (``-w^2 p``).

    Parameters
    ----------
    radius : float or (...) array_like
        Radius r, non-negative.
    angular_velocity : float or (...) array_like
        w in radians per second (negative: clockwise).
    t : float or (...) array_like
        Time; all three broadcast.
    phase : float or (...) array_like, optional
        The angle at t = 0.

    Returns
    -------
    CircularMotion
        Position, velocity and acceleration, each ``(..., 2)``.

    Raises
    ------
    InvalidInputError
        For a negative radius or non-finite input.

    Examples
    --------
    >>> from animtools import dynamics
    >>> motion = dynamics.circular_motion(2.0, 1.0, np.pi / 3)
    >>> np.round(motion.position, 6).tolist()
    [1.0, 1.732051]
    >>> np.round(motion.velocity, 6).tolist(), np.round(motion.acceleration, 6).tolist()
    ([-1.732051, 1.0], [-1.0, -1.732051])
    """
    r = _positive(radius, "radius", allow_zero=True)
    w = as_float_array(angular_velocity, "angular_velocity")
    theta = w * as_float_array(t, "t") + as_float_array(phase, "phase")
    c, s = np.cos(theta), np.sin(theta)
    position = np.stack((r * c, r * s), axis=-1)
    velocity = np.stack((-r * w * s, r * w * c), axis=-1)
    return CircularMotion(position, velocity, -(w * w)[..., None] * position)


def centripetal_acceleration(speed: npt.ArrayLike, radius: npt.ArrayLike) -> float | np.ndarray:
    """Magnitude ``v^2 / r`` of the acceleration of uniform circular motion (Eq. B.101).

    Parameters
    ----------
    speed : float or (...) array_like
        Speed v along the circle.
    radius : float or (...) array_like
        Radius r, positive; broadcasts against ``speed``.

    Returns
    -------
    float or (...) numpy.ndarray
        ``v^2 / r``.

    Raises
    ------
    InvalidInputError
        For a radius that is not positive.

    Examples
    --------
    >>> from animtools import dynamics
    >>> float(dynamics.centripetal_acceleration(3.0, 2.0))
    4.5
    """
    v = as_float_array(speed, "speed")
    return v * v / _positive(radius, "radius")


def _radial(direction):
    return unit_vectors(_vector(direction, "direction"), "direction")


def centripetal_force(mass: npt.ArrayLike, speed: npt.ArrayLike, radius: npt.ArrayLike,
                      direction: npt.ArrayLike | None = None) -> float | np.ndarray:
    """Force ``-m v^2 R / r`` holding a body on its circle (Eqs. B.110-B.111, B.121).

    Parameters
    ----------
    mass, speed, radius : float or (...) array_like
        m (positive), v and r (positive); they broadcast.
    direction : (..., 3) array_like, optional
        R, from the centre towards the body (normalised here).

    Returns
    -------
    float or numpy.ndarray
        The force vector ``(..., 3)``, pointing to the centre; without
        ``direction`` its (positive) magnitude ``m v^2 / r``.

    Raises
    ------
    InvalidInputError
        For a mass or radius that is not positive.
    DegenerateGeometryError
        For a zero direction.

    Examples
    --------
    >>> from animtools import dynamics
    >>> float(dynamics.centripetal_force(2.0, 3.0, 1.5))
    12.0
    >>> np.round(dynamics.centripetal_force(2.0, 3.0, 1.5, direction=[1.0, 2.0, 2.0]), 6).tolist()
    [-4.0, -8.0, -8.0]
    """
    magnitude = _positive(mass, "mass") * centripetal_acceleration(speed, radius)
    return magnitude if direction is None else -magnitude[..., None] * _radial(direction)


def centrifugal_force(mass: npt.ArrayLike, speed: npt.ArrayLike, radius: npt.ArrayLike,
                      direction: npt.ArrayLike | None = None) -> float | np.ndarray:
    """Fictitious force ``+m v^2 R / r`` seen in the rotating frame (Eq. B.122 as corrected).

    B.122 prints ``-(ma) = -m v^2 R / r``, but with ``a = -v^2 R / r``
    (B.121) ``-(ma)`` points outward, along +R, as a centrifugal force does.

    Parameters
    ----------
    mass, speed, radius : float or (...) array_like
        m (positive), v and r (positive); they broadcast.
    direction : (..., 3) array_like, optional
        R, from the centre towards the body (normalised here).

    Returns
    -------
    float or numpy.ndarray
        The force vector ``(..., 3)``, pointing outward; without
        ``direction`` its magnitude ``m v^2 / r``.

    Raises
    ------
    InvalidInputError
        For a mass or radius that is not positive.
    DegenerateGeometryError
        For a zero direction.

    Examples
    --------
    >>> from animtools import dynamics
    >>> np.round(dynamics.centrifugal_force(2.0, 3.0, 1.5, direction=[1.0, 2.0, 2.0]), 6).tolist()
    [4.0, 8.0, 8.0]
    """
    magnitude = _positive(mass, "mass") * centripetal_acceleration(speed, radius)
    return magnitude if direction is None else magnitude[..., None] * _radial(direction)


def gravitational_force(m1: npt.ArrayLike, m2: npt.ArrayLike, r: npt.ArrayLike,
                        G: float = GRAVITATIONAL_CONSTANT) -> float | np.ndarray:
    """Magnitude ``G m1 m2 / r^2`` of Newton's gravitation (Eq. B.108).

    Parameters
    ----------
    m1, m2 : float or (...) array_like
        The two masses in kg, positive.
    r : float or (...) array_like
        Distance between their centres in m, positive.
    G : float, optional
        The gravitational constant.

    Returns
    -------
    float or (...) numpy.ndarray
        The attraction in N.

    Raises
    ------
    InvalidInputError
        For a mass or distance that is not positive.

    Examples
    --------
    The weight of 1 kg at the Earth's surface:

    >>> from animtools import dynamics
    >>> round(float(dynamics.gravitational_force(5.972e24, 1.0, 6.371e6)), 2)
    9.82
    """
    return G * _positive(m1, "m1") * _positive(m2, "m2") / _positive(r, "r") ** 2


def orbital_speed(central_mass: npt.ArrayLike, radius: npt.ArrayLike,
                  G: float = GRAVITATIONAL_CONSTANT) -> float | np.ndarray:
    """Speed ``sqrt(G M / r)`` of a circular orbit (Eq. B.112).

    Parameters
    ----------
    central_mass : float or (...) array_like
        M in kg, positive.
    radius : float or (...) array_like
        Orbit radius in m, positive.
    G : float, optional
        The gravitational constant.

    Returns
    -------
    float or (...) numpy.ndarray
        The speed in m/s.

    Raises
    ------
    InvalidInputError
        For a mass or radius that is not positive.

    Examples
    --------
    A low Earth orbit, 400 km up:

    >>> from animtools import dynamics
    >>> round(float(dynamics.orbital_speed(5.972e24, 6.771e6)))
    7672
    """
    return np.sqrt(G * _positive(central_mass, "central_mass") / _positive(radius, "radius"))


def projectile(t: npt.ArrayLike, position0: npt.ArrayLike, velocity0: npt.ArrayLike,
               gravity: npt.ArrayLike = (0.0, 0.0, -STANDARD_GRAVITY)) -> tuple[np.ndarray, np.ndarray]:
    """Position and velocity under constant gravity (Eq. B.95 with a start).

    ``p = p0 + v0 t + g t^2 / 2`` and ``v = v0 + g t``.

    Parameters
    ----------
    t : float or (...) array_like
        Time since the start; broadcasts against the vectors.
    position0, velocity0 : (..., 3) array_like
        Position and velocity at t = 0.
    gravity : (..., 3) array_like, optional
        The acceleration g.

    Returns
    -------
    position, velocity : (..., 3) numpy.ndarray
        The state at ``t``.

    Raises
    ------
    InvalidInputError
        For wrong shapes or non-finite input.

    Examples
    --------
    >>> from animtools import dynamics
    >>> p, v = dynamics.projectile(1.0, [0.0, 0.0, 0.0], [1.0, 0.0, 10.0], gravity=(0.0, 0.0, -10.0))
    >>> p.tolist(), v.tolist()
    ([1.0, 0.0, 5.0], [1.0, 0.0, 0.0])
    """
    t = as_float_array(t, "t")[..., None]
    p0 = _vector(position0, "position0")
    v0 = _vector(velocity0, "velocity0")
    g = _vector(gravity, "gravity")
    return p0 + v0 * t + 0.5 * g * t * t, v0 + g * t


def stokes_drag_coefficient(radius: npt.ArrayLike, viscosity: npt.ArrayLike) -> float | np.ndarray:
    """``K n = 6 pi R n`` of the linear drag ``F = -K n v`` on a sphere (Eqs. B.116-B.117).

    Parameters
    ----------
    radius : float or (...) array_like
        Sphere radius R in m, positive.
    viscosity : float or (...) array_like
        Dynamic viscosity n of the fluid in Pa s, non-negative.

    Returns
    -------
    float or (...) numpy.ndarray
        The drag coefficient in N s/m.

    Raises
    ------
    InvalidInputError
        For a radius that is not positive or a negative viscosity.

    Examples
    --------
    A 1 cm ball in air:

    >>> from animtools import dynamics
    >>> print(f"{float(dynamics.stokes_drag_coefficient(0.01, 1.8e-5)):.4g}")
    3.393e-06
    """
    return 6.0 * np.pi * _positive(radius, "radius") * _positive(viscosity, "viscosity", allow_zero=True)


def terminal_velocity(mass: npt.ArrayLike, drag: npt.ArrayLike,
                      gravity: npt.ArrayLike = (0.0, 0.0, -STANDARD_GRAVITY)) -> np.ndarray:
    """Terminal velocity ``m g / (K n)`` (Eq. B.119), as a vector along ``gravity``.

    Parameters
    ----------
    mass : float or (...) array_like
        m in kg, positive.
    drag : float or (...) array_like
        The coefficient ``K n`` of :func:`stokes_drag_coefficient`, positive.
    gravity : (..., 3) array_like, optional
        The acceleration g.

    Returns
    -------
    (..., 3) numpy.ndarray
        The velocity at which drag balances gravity.

    Raises
    ------
    InvalidInputError
        For a mass or drag that is not positive.

    Examples
    --------
    >>> from animtools import dynamics
    >>> dynamics.terminal_velocity(2.0, 0.5, gravity=(0.0, 0.0, -9.8)).tolist()
    [0.0, 0.0, -39.2]
    """
    m = _positive(mass, "mass")
    return (m / _positive(drag, "drag"))[..., None] * _vector(gravity, "gravity")


def stokes_fall(t: npt.ArrayLike, mass: npt.ArrayLike, drag: npt.ArrayLike,
                position0: npt.ArrayLike = (0.0, 0.0, 0.0), velocity0: npt.ArrayLike = (0.0, 0.0, 0.0),
                gravity: npt.ArrayLike = (0.0, 0.0, -STANDARD_GRAVITY)) -> tuple[np.ndarray, np.ndarray]:
    """Solution of ``m dv/dt = m g - K n v`` (Eq. B.120) from ``(p0, v0)``.

    ``v = v_T + (v0 - v_T) e^{-t/tau}`` and
    ``p = p0 + v_T t + (v0 - v_T) tau (1 - e^{-t/tau})`` with ``tau = m / (K n)``
    and ``v_T`` the terminal velocity of Eq. B.119.

    Parameters
    ----------
    t : float or (...) array_like
        Time since the start.
    mass, drag : float or (...) array_like
        m and the drag coefficient ``K n``, both positive.
    position0, velocity0 : (..., 3) array_like, optional
        The state at t = 0 (default at rest at the origin).
    gravity : (..., 3) array_like, optional
        The acceleration g.

    Returns
    -------
    position, velocity : (..., 3) numpy.ndarray
        The state at ``t``.

    Raises
    ------
    InvalidInputError
        For a mass or drag that is not positive.

    Examples
    --------
    The speed approaches the terminal ``m g / (K n) = 5`` m/s:

    >>> from animtools import dynamics
    >>> p, v = dynamics.stokes_fall([0.0, 1.0, 10.0], 1.0, 2.0, gravity=(0.0, 0.0, -10.0))
    >>> np.round(v[:, 2], 6).tolist()
    [0.0, -4.323324, -5.0]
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


def damping_regime(stiffness: float, damping: float, mass: float = 1.0) -> str:
    """How ``m x'' + k_d x' + k x = 0`` returns to rest (Eqs. B.135-B.137).

    Compares ``b = k_d / m`` with ``2a``, ``a^2 = k / m``.

    Parameters
    ----------
    stiffness : float
        k, non-negative.
    damping : float
        k_d, non-negative.
    mass : float, optional
        m, positive.

    Returns
    -------
    str
        ``'undamped'``, ``'underdamped'``, ``'critically damped'`` or
        ``'overdamped'``.

    Raises
    ------
    InvalidInputError
        For a negative stiffness or damping or a mass that is not positive.

    Examples
    --------
    >>> from animtools import dynamics
    >>> [dynamics.damping_regime(4.0, c) for c in (0.0, 1.0, 4.0, 10.0)]
    ['undamped', 'underdamped', 'critically damped', 'overdamped']
    """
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


def damped_oscillator(t: npt.ArrayLike, x0: npt.ArrayLike, v0: npt.ArrayLike, stiffness: npt.ArrayLike,
                      damping: npt.ArrayLike = 0.0, mass: npt.ArrayLike = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Displacement and velocity of ``m x'' + k_d x' + k x = 0`` (Eqs. B.135-B.137).

    With ``b = k_d / m``, ``a^2 = k / m``, ``beta = b / 2``:
    ``x = e^{-beta t} (x0 C + (v0 + beta x0) S)`` and
    ``v = e^{-beta t} (v0 C - (beta v0 + a^2 x0) S)``, where C, S are
    cos(dt), sin(dt)/d with ``d = sqrt(a^2 - b^2/4)`` (under-damped, Eq. B.137
    as corrected: envelope ``e^{-bt/2}``), 1, t (critical) or cosh, sinh/s
    with ``s = sqrt(b^2/4 - a^2)`` (over-damped).  ``k = 0`` gives the pure
    damping solution ``x0 + v0 (1 - e^{-bt}) / b``.

    Parameters
    ----------
    t : float or (...) array_like
        Time since the start.
    x0, v0 : float or (...) array_like
        Displacement and velocity at t = 0.
    stiffness, damping : float or (...) array_like, optional
        k and k_d, non-negative (damping default 0).
    mass : float or (...) array_like, optional
        m, positive.  Everything broadcasts.

    Returns
    -------
    x, v : numpy.ndarray
        Displacement and velocity at ``t``.

    Raises
    ------
    InvalidInputError
        For a negative stiffness or damping or a mass that is not positive.

    Examples
    --------
    >>> from animtools import dynamics
    >>> x, v = dynamics.damped_oscillator([0.0, np.pi / 3], 1.0, 0.0, stiffness=1.0)
    >>> np.round(x, 6).tolist(), np.round(v, 6).tolist()
    ([1.0, 0.5], [0.0, -0.866025])
    >>> x, v = dynamics.damped_oscillator(1.0, 1.0, 0.0, stiffness=4.0, damping=4.0)
    >>> round(float(x), 6), round(float(np.exp(-2.0) * 3.0), 6)
    (0.406006, 0.406006)
    """
    t = as_float_array(t, "t")
    x0 = as_float_array(x0, "x0")
    v0 = as_float_array(v0, "v0")
    m = _positive(mass, "mass")
    a2 = _positive(stiffness, "stiffness", allow_zero=True) / m
    beta = 0.5 * _positive(damping, "damping", allow_zero=True) / m
    ec, es = _envelopes(t, beta, a2 - beta * beta)
    return ec * x0 + es * (v0 + beta * x0), ec * v0 - es * (beta * v0 + a2 * x0)


def kinetic_energy(mass: npt.ArrayLike, velocity: npt.ArrayLike) -> float | np.ndarray:
    """Kinetic energy ``K = m |v|^2 / 2`` (Eq. B.125).

    Parameters
    ----------
    mass : float or (...) array_like
        m, positive.
    velocity : (..., 3) array_like
        v.

    Returns
    -------
    float or (...) numpy.ndarray
        K in J.

    Raises
    ------
    InvalidInputError
        For a mass that is not positive or a velocity of the wrong shape.

    Examples
    --------
    >>> from animtools import dynamics
    >>> float(dynamics.kinetic_energy(2.0, [3.0, 4.0, 0.0]))
    25.0
    """
    v = _vector(velocity, "velocity")
    return 0.5 * _positive(mass, "mass") * np.sum(v * v, axis=-1)


def potential_energy(mass: npt.ArrayLike, height: npt.ArrayLike, g: float = STANDARD_GRAVITY) -> float | np.ndarray:
    """Gravitational potential energy ``U = m g h`` (Eq. B.124).

    Parameters
    ----------
    mass : float or (...) array_like
        m, positive.
    height : float or (...) array_like
        h above the reference level.
    g : float, optional
        The magnitude of gravity.

    Returns
    -------
    float or (...) numpy.ndarray
        U in J.

    Raises
    ------
    InvalidInputError
        For a mass that is not positive.

    Examples
    --------
    >>> from animtools import dynamics
    >>> round(float(dynamics.potential_energy(2.0, 10.0, g=9.8)), 6)
    196.0
    """
    return _positive(mass, "mass") * g * as_float_array(height, "height")


def spring_potential_energy(stiffness: npt.ArrayLike, displacement: npt.ArrayLike) -> float | np.ndarray:
    """Energy ``U = k x^2 / 2`` stored in a stretched spring (Eq. B.132).

    Parameters
    ----------
    stiffness : float or (...) array_like
        k, non-negative.
    displacement : float or (...) array_like
        x, the stretch; an array is taken elementwise (it is not summed over
        a trailing axis).

    Returns
    -------
    float or (...) numpy.ndarray
        U in J, of the broadcast shape.

    Raises
    ------
    InvalidInputError
        For a negative stiffness.

    Examples
    --------
    >>> from animtools import dynamics
    >>> round(float(dynamics.spring_potential_energy(100.0, 0.1)), 6)
    0.5
    """
    x = as_float_array(displacement, "displacement")
    return 0.5 * _positive(stiffness, "stiffness", allow_zero=True) * x * x


def work(force: npt.ArrayLike, displacement: npt.ArrayLike) -> float | np.ndarray:
    """Work ``W = F . d`` of a constant force (Eq. B.123, B.124 for the lift ``m g h``).

    Parameters
    ----------
    force, displacement : (..., 3) array_like
        F and d; they broadcast.

    Returns
    -------
    float or (...) numpy.ndarray
        W in J.

    Raises
    ------
    InvalidInputError
        For wrong shapes or non-finite input.

    Examples
    --------
    Only the displacement along the force counts:

    >>> from animtools import dynamics
    >>> round(float(dynamics.work([0.0, 0.0, -19.6], [3.0, 0.0, -10.0])), 6)
    196.0
    """
    return np.sum(_vector(force, "force") * _vector(displacement, "displacement"), axis=-1)


def momentum(masses: npt.ArrayLike, velocities: npt.ArrayLike) -> np.ndarray:
    """Total momentum ``sum m_i v_i`` of a set of bodies (Eq. B.130).

    Parameters
    ----------
    masses : (..., n) array_like
        Positive masses.
    velocities : (..., n, 3) array_like
        Their velocities.

    Returns
    -------
    (..., 3) numpy.ndarray
        The total momentum.

    Raises
    ------
    InvalidInputError
        For a mass that is not positive or wrong shapes.

    Examples
    --------
    >>> from animtools import dynamics
    >>> dynamics.momentum([1.0, 2.0], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]).tolist()
    [1.0, 2.0, 0.0]
    """
    m = _positive(masses, "masses")
    v = _vector(velocities, "velocities")
    return np.sum(m[..., None] * v, axis=-2)


def collide(m1: npt.ArrayLike, v1: npt.ArrayLike, m2: npt.ArrayLike, v2: npt.ArrayLike,
            normal: npt.ArrayLike | None = None, restitution: npt.ArrayLike = 1.0
            ) -> tuple[float | np.ndarray, float | np.ndarray]:
    """Velocities after a collision of two bodies that conserves momentum (Eq. B.130).

    The relative normal velocity is reversed and scaled by ``restitution``
    (1: elastic, kinetic energy kept; 0: perfectly inelastic, the bodies
    move on together along the normal).

    Parameters
    ----------
    m1, m2 : float or (...) array_like
        The masses, positive.
    v1, v2 : float or (...) array_like, or (..., 3) array_like
        Their velocities before the impact: scalars (or arrays of them) for
        a 1-D collision when ``normal`` is None, else 3-vectors.
    normal : (..., 3) array_like, optional
        The contact normal (normalised here); the impulse acts along it
        only, tangential velocities are unchanged.
    restitution : float or (...) array_like, optional
        e in [0, 1].

    Returns
    -------
    v1_after, v2_after : float or numpy.ndarray
        The velocities after the impact, shaped as the inputs.

    Raises
    ------
    InvalidInputError
        For a mass that is not positive or a restitution outside [0, 1].
    DegenerateGeometryError
        For a zero normal.

    Examples
    --------
    Equal masses exchange velocities in an elastic collision and move on
    together in an inelastic one:

    >>> from animtools import dynamics
    >>> [float(v) for v in dynamics.collide(1.0, 2.0, 1.0, 0.0)]
    [0.0, 2.0]
    >>> [float(v) for v in dynamics.collide(1.0, 2.0, 1.0, 0.0, restitution=0.0)]
    [1.0, 1.0]
    >>> v1, v2 = dynamics.collide(1.0, [1.0, 1.0, 0.0], 3.0, [0.0, 0.0, 0.0], normal=[1.0, 0.0, 0.0])
    >>> v1.tolist(), v2.tolist()
    ([-0.5, 1.0, 0.0], [0.5, 0.0, 0.0])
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


def box_inertia(mass: npt.ArrayLike, size: npt.ArrayLike) -> np.ndarray:
    """Inertia tensor of a solid box about its centre (Eq. B.144).

    Parameters
    ----------
    mass : float or (...) array_like
        M, positive.
    size : (..., 3) array_like
        The side lengths a, b, c along x, y, z, positive.

    Returns
    -------
    (..., 3, 3) numpy.ndarray
        ``M / 12 diag(b^2 + c^2, a^2 + c^2, a^2 + b^2)``.

    Raises
    ------
    InvalidInputError
        For a mass or side that is not positive.

    Examples
    --------
    >>> from animtools import dynamics
    >>> dynamics.box_inertia(12.0, [1.0, 2.0, 3.0]).tolist()
    [[13.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 5.0]]
    """
    m = _positive(mass, "mass")
    a, b, c = np.moveaxis(_positive(_vector(size, "size"), "size"), -1, 0)
    diagonal = np.stack((b * b + c * c, a * a + c * c, a * a + b * b), axis=-1) * (m / 12.0)[..., None]
    return diagonal[..., :, None] * np.eye(3)


def sphere_inertia(mass: npt.ArrayLike, radius: npt.ArrayLike) -> np.ndarray:
    """Inertia tensor ``2 M R^2 / 5 E`` of a solid sphere about its centre (Eq. B.145).

    Parameters
    ----------
    mass : float or (...) array_like
        M, positive.
    radius : float or (...) array_like
        R, positive.

    Returns
    -------
    (..., 3, 3) numpy.ndarray
        The tensor, a multiple of the identity E.

    Raises
    ------
    InvalidInputError
        For a mass or radius that is not positive.

    Examples
    --------
    >>> from animtools import dynamics
    >>> np.diag(dynamics.sphere_inertia(5.0, 2.0)).tolist()
    [8.0, 8.0, 8.0]
    """
    moment = 0.4 * _positive(mass, "mass") * _positive(radius, "radius") ** 2
    return moment[..., None, None] * np.eye(3)


def _inertia(value, name="inertia"):
    inertia = as_float_array(value, name, trailing=(3, 3))
    if not np.allclose(inertia, np.swapaxes(inertia, -1, -2), rtol=1e-9,
                       atol=1e-12 * np.max(np.abs(inertia), initial=0.0)):
        raise InvalidInputError(f"{name} must be a symmetric 3x3 matrix")
    return inertia


def parallel_axis(inertia: npt.ArrayLike, mass: npt.ArrayLike, offset: npt.ArrayLike) -> np.ndarray:
    """Inertia about parallel axes through a point ``offset`` from the centre of mass.

    Eq. B.146 as corrected: ``I' = I + M (|d|^2 E - d d^T)`` -- diagonal
    ``I_xx + M (Y^2 + Z^2)`` etc. and off-diagonal ``-I_xy - M X Y`` etc. in
    the signed-matrix form of B.141.

    Parameters
    ----------
    inertia : (..., 3, 3) array_like
        Symmetric inertia tensor about the centre of mass (the rule does not
        chain from an arbitrary point).
    mass : float or (...) array_like
        M, positive.
    offset : (..., 3) array_like
        d, from the centre of mass to the new point; its sign does not
        matter.

    Returns
    -------
    (..., 3, 3) numpy.ndarray
        The inertia about the new point.

    Raises
    ------
    InvalidInputError
        For an asymmetric tensor or a mass that is not positive.

    Examples
    --------
    A sphere turning about an axis 1 m from its centre:

    >>> from animtools import dynamics
    >>> shifted = dynamics.parallel_axis(dynamics.sphere_inertia(5.0, 2.0), 5.0, [0.0, 0.0, 1.0])
    >>> np.diag(shifted).tolist()
    [13.0, 13.0, 8.0]
    """
    inertia = _inertia(inertia)
    m = _positive(mass, "mass")
    d = _vector(offset, "offset")
    dd = np.sum(d * d, axis=-1)
    shift = dd[..., None, None] * np.eye(3) - d[..., :, None] * d[..., None, :]
    return inertia + m[..., None, None] * shift


def rotate_inertia(inertia: npt.ArrayLike, rotation: npt.ArrayLike) -> np.ndarray:
    """Inertia of a body turned by ``rotation``, ``R I R^T`` (Eq. B.147; ``R^-1 = R^T``).

    Parameters
    ----------
    inertia : (..., 3, 3) array_like
        Symmetric inertia tensor.
    rotation : (..., 3, 3) array_like
        Orthogonal with determinant +1 (to 1e-6).

    Returns
    -------
    (..., 3, 3) numpy.ndarray
        The rotated tensor.

    Raises
    ------
    InvalidInputError
        For an asymmetric tensor or a matrix that is not a proper rotation.

    Examples
    --------
    A quarter turn about z swaps the x and y moments:

    >>> from animtools import dynamics
    >>> quarter_turn = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    >>> turned = dynamics.rotate_inertia(dynamics.box_inertia(12.0, [1.0, 2.0, 3.0]), quarter_turn)
    >>> np.diag(turned).tolist()
    [10.0, 13.0, 5.0]
    """
    inertia = _inertia(inertia)
    r = as_float_array(rotation, "rotation", trailing=(3, 3))
    gram = r @ np.swapaxes(r, -1, -2)
    if not np.allclose(gram, np.eye(3), atol=1e-6) or np.any(np.linalg.det(r) <= 0):
        raise InvalidInputError("rotation must be a proper rotation matrix (orthonormal, determinant +1)")
    return r @ inertia @ np.swapaxes(r, -1, -2)


class MassProperties(NamedTuple):
    """Result of :func:`mesh_mass_properties`.

    Attributes
    ----------
    volume : float
        Enclosed volume.
    mass : float
        ``density * volume``.
    center_of_mass : (3,) numpy.ndarray
        In the mesh's coordinates.
    inertia : (3, 3) numpy.ndarray
        Inertia tensor about the centre of mass, axes parallel to the
        mesh's.
    principal_moments : (3,) numpy.ndarray
        Eigenvalues of ``inertia``, ascending.
    principal_axes : (3, 3) numpy.ndarray
        The matching eigenvectors, as columns.

    Examples
    --------
    >>> from animtools import dynamics
    >>> corners = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    >>> properties = dynamics.mesh_mass_properties(corners, faces, density=6.0)
    >>> round(properties.mass, 6), properties.principal_axes.shape
    (1.0, (3, 3))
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


def mesh_mass_properties(vertices: npt.ArrayLike, triangles: npt.ArrayLike, density: float = 1.0,
                         allow_inside_out: bool = False) -> MassProperties:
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
    fine.

    Parameters
    ----------
    vertices : (V, 3) array_like
        Vertex positions.
    triangles : (T, 3) array_like of int
        Vertex indices of each triangle.
    density : float, optional
        rho, positive.
    allow_inside_out : bool, optional
        Accept a mesh whose faces point inward (negative total volume) and
        flip its sign, instead of raising.

    Returns
    -------
    MassProperties
        Volume, mass, centre of mass, inertia and its principal frame.

    Raises
    ------
    InvalidInputError
        For bad shapes or indices, a non-positive density, a mesh that is
        not closed or consistently wound, or inward faces without
        ``allow_inside_out``.
    DegenerateGeometryError
        For a mesh without triangles or enclosing no volume.

    Examples
    --------
    The tetrahedron with corners at the origin and the unit points:

    >>> from animtools import dynamics
    >>> corners = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    >>> properties = dynamics.mesh_mass_properties(corners, faces)
    >>> round(properties.volume, 6), np.round(properties.center_of_mass, 6).tolist()
    (0.166667, [0.25, 0.25, 0.25])
    >>> np.round(np.diag(properties.inertia), 6).tolist()
    [0.0125, 0.0125, 0.0125]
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
