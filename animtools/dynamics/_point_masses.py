"""Point-mass simulation for baking location keys (B.7 forces, B.8 integrators).

Each object is a point mass ``m`` at ``x`` with velocity ``v`` under

* gravity ``m g`` (Eq. B.102),
* a spring to its rest position, ``-k (x - x_rest)`` (Hooke, Eq. B.113),
  with damping ``-k_d v`` (Eq. B.134; the anchor does not move),
* viscous drag ``-K n v`` (Eq. B.116),
* contact with the ground plane ``z = ground_height``: an impact reverses
  the normal velocity scaled by the restitution e; Coulomb friction
  (Eq. B.115, one coefficient for static and kinetic) removes up to
  ``mu J`` of tangential velocity, J being the normal impulse per unit mass.

The smooth forces are integrated by any method of
:data:`animtools.dynamics.METHODS`; contacts are resolved after every
step: a point that ends a step below the ground (or on it and moving
down) is put back above it -- mirrored and scaled by e if it arrived from the
air, set on the plane with zero normal velocity if it was already resting
there, so that resting contact gives exactly the friction ``mu m g``.

The total energy (kinetic, gravitational and spring potential) can only
fall: nothing feeds energy in.  A run whose state stops being finite, or
whose energy rises by more than ``energy_tolerance`` of the energy in play,
raises :class:`~animtools.errors.UnstableIntegrationError`.
"""

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe, first_index
from ..errors import InvalidInputError, UnstableIntegrationError
from ._integrators import METHODS, SecondOrderIntegrator
from ._physics import STANDARD_GRAVITY

__all__ = ["SimulationResult", "simulate_point_masses", "point_mass_energy"]

DEFAULT_SUBSTEPS = 10

#: Most integration steps (frames x substeps) one run may take.  Each step
#: depends on the one before (contacts make the map nonlinear), so steps
#: cannot be vectorised over time; one costs ~0.1-0.3 ms of numpy calls
#: whatever the object count, so a million is a few minutes at most.
MAX_STEPS = 1_000_000
#: Most object-steps (steps x objects): the per-object cost, ~1 us each.
MAX_OBJECT_STEPS = 100_000_000
# Steps between two progress reports inside a frame.
_PROGRESS_EVERY = 4096


class SimulationResult(NamedTuple):
    """Outcome of :func:`simulate_point_masses`: the run sampled once per frame.

    Attributes
    ----------
    positions : (frames, n, 3) numpy.ndarray
        Positions of the n objects at every frame; frame 0 is the start.
    velocities : (frames, n, 3) numpy.ndarray
        Velocities at the same instants.
    times : (frames,) numpy.ndarray
        Seconds since the start.
    energy : (frames,) numpy.ndarray
        Total energy ``kinetic + potential`` over the objects, in J.
    kinetic : (frames,) numpy.ndarray
        Total kinetic energy (Eq. B.125).
    potential : (frames,) numpy.ndarray
        Total potential energy: gravity relative to the ground plane (or to
        z = 0 without one, Eq. B.124) plus the springs (Eq. B.132).
    energy_drift : float
        ``energy[-1] - energy[0]``.
    relative_energy_drift : float
        ``energy_drift`` divided by the largest energy in play during the
        run.  With damping, drag, friction or e < 1 the physical losses are
        part of it; with none of them it is pure integration error.
    step : float
        The integration step in seconds.
    substeps : int
        Integration steps per frame.
    method : str
        The integration method, a key of :data:`animtools.dynamics.METHODS`.

    Examples
    --------
    >>> from animtools import dynamics
    >>> result = dynamics.simulate_point_masses([[0.0, 0.0, 1.0]], frame_count=3, fps=24, substeps=2)
    >>> result.positions.shape, result.times.tolist()
    ((3, 1, 3), [0.0, 0.041666666666666664, 0.08333333333333333])
    >>> result.substeps, result.method
    (2, 'semi_implicit_euler')
    """

    positions: np.ndarray
    velocities: np.ndarray
    times: np.ndarray
    energy: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    energy_drift: float
    relative_energy_drift: float
    step: float
    substeps: int
    method: str


class _Problem(NamedTuple):
    """The checked inputs of one run, per object where the physics allows it."""

    start_positions: np.ndarray  # (n, 3)
    start_velocities: np.ndarray  # (n, 3)
    rest_positions: np.ndarray  # (n, 3)
    masses: np.ndarray  # (n,)
    stiffness: np.ndarray  # (n,), k of Eq. B.113
    # Spring damping (Eq. B.134) and drag (Eq. B.116) are both -c v, so
    # they act as one coefficient c = k_d + K n.
    linear_damping: np.ndarray  # (n,)
    gravity: np.ndarray  # (3,)
    method: str
    frame_count: int
    fps: float
    substeps: int
    step: float
    friction: float
    restitution: float
    ground_height: float | None
    energy_tolerance: float


def _per_object(value, n, name, low=0.0, high=np.inf, strict=False):
    array = as_float_array(value, name)
    if array.ndim > 1 or (array.ndim == 1 and array.shape[0] != n):
        raise InvalidInputError(f"{name} must be one number or one per object ({n}), got shape {array.shape}")
    array = np.broadcast_to(array, (n,)).astype(np.float64)
    bad = (array <= low) if strict else (array < low)
    bad |= array > high
    if np.any(bad):
        lower = "above" if strict else "at least"
        raise InvalidInputError(
            f"{name} must be {lower} {low:g}" + (f" and at most {high:g}" if np.isfinite(high) else "")
            + f"; object {first_index(bad)[0]} has {array[bad][0]:g}")
    return array


def point_mass_energy(positions: npt.ArrayLike, velocities: npt.ArrayLike, masses: np.ndarray | float,
                      rest_positions: npt.ArrayLike, gravity: npt.ArrayLike, stiffness: np.ndarray | float,
                      ground_height: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and potential energy of each point mass.

    Kinetic ``m |v|^2 / 2`` (Eq. B.125); potential
    ``-m g . (x - (0, 0, ground_height)) + k |x - x_rest|^2 / 2`` (Eqs. B.124
    and B.132), the energy :func:`simulate_point_masses` accounts for.
    Inputs are not checked, and ``masses`` and ``stiffness`` are used as
    given, so they must be numbers or numpy arrays (not lists).

    Parameters
    ----------
    positions, velocities : (..., n, 3) array_like
        Positions and velocities of the n objects (any leading dimensions,
        e.g. frames).
    masses, stiffness : float or (n,) numpy.ndarray
        Masses and spring stiffnesses.
    rest_positions : (n, 3) array_like
        Rest positions of the springs.
    gravity : (3,) array_like
        The acceleration of gravity.
    ground_height : float, optional
        Height at which the gravitational energy is zero.

    Returns
    -------
    kinetic, potential : (..., n) numpy.ndarray
        Per-object energies in J.

    Examples
    --------
    >>> from animtools import dynamics
    >>> kinetic, potential = dynamics.point_mass_energy(
    ...     [[0.0, 0.0, 2.0]], [[3.0, 0.0, 4.0]], np.array([2.0]), [[0.0, 0.0, 1.0]],
    ...     (0.0, 0.0, -10.0), np.array([100.0]))
    >>> kinetic.tolist(), potential.tolist()
    ([25.0], [90.0])
    """
    x = np.asarray(positions, dtype=np.float64)
    v = np.asarray(velocities, dtype=np.float64)
    g = np.asarray(gravity, dtype=np.float64)
    height = x - np.array([0.0, 0.0, ground_height])
    kinetic = 0.5 * masses * np.sum(v * v, axis=-1)
    stretch = x - rest_positions
    potential = -masses * (height @ g) + 0.5 * stiffness * np.sum(stretch * stretch, axis=-1)
    return kinetic, potential


def simulate_point_masses(positions: npt.ArrayLike, velocities: npt.ArrayLike | None = None,
                          masses: npt.ArrayLike = 1.0, rest_positions: npt.ArrayLike | None = None, *,
                          frame_count: int, fps: float = 24.0, substeps: int | None = None,
                          step: float | None = None, method: str = "semi_implicit_euler",
                          gravity: npt.ArrayLike = (0.0, 0.0, -STANDARD_GRAVITY), stiffness: npt.ArrayLike = 0.0,
                          damping: npt.ArrayLike = 0.0, drag: npt.ArrayLike = 0.0,
                          ground_height: float | None = None, friction: float = 0.0, restitution: float = 0.0,
                          energy_tolerance: float = 0.5,
                          progress: Callable[[int, int], object] | None = None) -> SimulationResult:
    """Simulate n point masses and sample them once per frame.

    Forces as in the module introduction: gravity (Eq. B.102), a damped
    spring to the rest position (Eqs. B.113, B.134), drag (Eq. B.116) and an
    optional ground plane with restitution and Coulomb friction (Eq. B.115).

    Parameters
    ----------
    positions : (n, 3) array_like
        Start positions, n >= 1.
    velocities, rest_positions : (n, 3) array_like, optional
        Start velocities (default zero) and spring rest positions (default
        the start positions).
    masses : float or (n,) array_like, optional
        Masses in kg, positive.
    frame_count : int
        Number of frames returned, the first being the start state (a
        Blender range start..end gives ``end - start + 1``).
    fps : float, optional
        Frames per second.
    substeps, step : optional
        Either ``substeps``, integration steps per frame (default 10), or
        ``step``, the largest step in seconds (shortened so that a frame is a
        whole number of steps); not both.
    method : str, optional
        A name of :data:`animtools.dynamics.METHODS`.
    gravity : (3,) array_like, optional
        The acceleration of gravity.
    stiffness, damping, drag : float or (n,) array_like, optional
        Spring stiffness k (N/m), spring damping k_d and drag K n (N s/m),
        all non-negative.
    ground_height : float or None, optional
        z of the ground plane; None for no ground.
    friction, restitution : float, optional
        Coulomb coefficient mu >= 0 and restitution e in [0, 1]; they act
        only with a ground.
    energy_tolerance : float, optional
        The run is declared unstable when the total energy rises above its
        start by more than this fraction of the energy in play.
    progress : callable, optional
        ``progress(done, total)`` with integration steps done, called after
        every frame (and every few thousand steps within one); whatever it
        raises stops the run and propagates.

    Returns
    -------
    SimulationResult
        Positions, velocities and energies at every frame.

    Raises
    ------
    InvalidInputError
        On bad input (zero or negative masses, wrong shapes, an unknown
        method, ...) and for a run of more than :data:`MAX_STEPS`
        integration steps (``(frame_count - 1) * substeps``) or more than
        :data:`MAX_OBJECT_STEPS` steps times objects, before it starts.
    UnstableIntegrationError
        When the state stops being finite or the energy rises.

    Examples
    --------
    A ball dropped from 1 m bounces on the ground, losing energy at each
    impact:

    >>> from animtools import dynamics
    >>> result = dynamics.simulate_point_masses(
    ...     [[0.0, 0.0, 1.0]], frame_count=49, fps=24, ground_height=0.0, restitution=0.5)
    >>> heights = result.positions[:, 0, 2]
    >>> bool(heights.min() >= 0.0), round(float(heights[-1]), 3)
    (True, 0.0)
    >>> bool(result.energy[-1] < 0.01 * result.energy[0])
    True

    Without a ground, leapfrog (second order) follows the free fall of
    Eq. B.95 exactly:

    >>> fall = dynamics.simulate_point_masses([[0.0, 0.0, 1.0]], frame_count=25, fps=24, method="leapfrog")
    >>> round(float(fall.positions[-1, 0, 2]), 6), round(1.0 - dynamics.STANDARD_GRAVITY / 2, 6)
    (-3.903325, -3.903325)
    """
    problem = _validated_problem(
        positions, velocities, masses, rest_positions, frame_count=frame_count, fps=fps, substeps=substeps,
        step=step, method=method, gravity=gravity, stiffness=stiffness, damping=damping, drag=drag,
        ground_height=ground_height, friction=friction, restitution=restitution, energy_tolerance=energy_tolerance)
    accel, accel_jacobian = _smooth_acceleration(problem)
    integrator = SecondOrderIntegrator(problem.method, accel, 0.0, problem.start_positions,
                                       problem.start_velocities, problem.step, accel_jacobian)
    ledger = _EnergyLedger(problem)
    frame_positions, frame_velocities = _run_frames(integrator, problem, ledger, progress)
    energy, kinetic, potential, drift, relative_drift = ledger.totals(frame_positions, frame_velocities)
    return SimulationResult(frame_positions, frame_velocities, np.arange(problem.frame_count) / problem.fps,
                            energy, kinetic, potential, drift, relative_drift, problem.step, problem.substeps,
                            problem.method)


# -- validation -------------------------------------------------------------

def _validated_problem(positions, velocities, masses, rest_positions, *, frame_count, fps, substeps, step, method,
                       gravity, stiffness, damping, drag, ground_height, friction, restitution, energy_tolerance):
    """Check every input of :func:`simulate_point_masses`, in the order its messages promise."""
    start_positions, start_velocities, rest = _start_state(positions, velocities, rest_positions)
    count = start_positions.shape[0]
    object_masses = _per_object(masses, count, "masses", strict=True)
    object_stiffness = _per_object(stiffness, count, "stiffness")
    linear_damping = _per_object(damping, count, "damping") + _per_object(drag, count, "drag")
    g = as_float_array(gravity, "gravity", trailing=(3,))
    if g.shape != (3,):
        raise InvalidInputError(f"gravity must be one 3-vector, got shape {g.shape}")
    if method not in METHODS:
        raise InvalidInputError(f"unknown integration method {describe(method)}; choose one of {', '.join(METHODS)}")
    frame_count, fps, substeps = _frame_timing(frame_count, fps, substeps, step)
    _check_work(frame_count, substeps, count)
    mu = float(_per_object(friction, 1, "friction")[0])
    e = float(_per_object(restitution, 1, "restitution", high=1.0)[0])
    ground = None if ground_height is None else float(as_float_array(ground_height, "ground_height"))
    tolerance = float(energy_tolerance)
    if not tolerance > 0:
        raise InvalidInputError(f"energy_tolerance must be positive, got {describe(energy_tolerance)}")
    return _Problem(start_positions, start_velocities, rest, object_masses, object_stiffness, linear_damping, g,
                    method, frame_count, fps, substeps, 1.0 / (fps * substeps), mu, e, ground, tolerance)


def _start_state(positions, velocities, rest_positions):
    """Start positions, start velocities and rest positions, all (n, 3)."""
    start_positions = as_float_array(positions, "positions", trailing=(3,))
    if start_positions.ndim != 2 or start_positions.shape[0] == 0:
        raise InvalidInputError(f"positions must have shape (n, 3) with n >= 1, got {start_positions.shape}")
    start_velocities = (np.zeros_like(start_positions) if velocities is None
                        else as_float_array(velocities, "velocities", trailing=(3,)))
    rest = (start_positions.copy() if rest_positions is None
            else as_float_array(rest_positions, "rest_positions", trailing=(3,)))
    for name, array in (("velocities", start_velocities), ("rest_positions", rest)):
        if array.shape != start_positions.shape:
            raise InvalidInputError(
                f"{name} must have the shape of positions {start_positions.shape}, got {array.shape}")
    return start_positions, start_velocities, rest


def _frame_timing(frame_count, fps, substeps, step):
    """``(frame_count, fps, substeps)`` checked and as int, float, int."""
    if int(frame_count) != frame_count or frame_count < 1:
        raise InvalidInputError(f"frame_count must be a positive integer, got {describe(frame_count)}")
    fps = float(fps)
    if not (math.isfinite(fps) and fps > 0):
        raise InvalidInputError(f"fps must be positive, got {describe(fps)}")
    return int(frame_count), fps, _substeps(substeps, step, fps)


def _substeps(substeps, step, fps):
    if substeps is not None and step is not None:
        raise InvalidInputError("give either substeps or step, not both")
    if step is not None:
        step = float(step)
        if not (math.isfinite(step) and step > 0):
            raise InvalidInputError(f"step must be positive, got {describe(step)}")
        return max(1, math.ceil(1.0 / (fps * step) * (1.0 - 1e-12)))
    if substeps is None:
        return DEFAULT_SUBSTEPS
    if int(substeps) != substeps or substeps < 1:
        raise InvalidInputError(f"substeps must be a positive integer, got {describe(substeps)}")
    return int(substeps)


def _check_work(frame_count, substeps, n):
    steps = (frame_count - 1) * substeps
    fitting = max(1, MAX_STEPS // max(frame_count - 1, 1))
    if steps > MAX_STEPS:
        raise InvalidInputError(
            f"{frame_count - 1} frames x {substeps} substeps is {steps:,} integration steps, more than the "
            f"limit of {MAX_STEPS:,} (each step follows the last, so this would take many minutes); "
            f"use at most {fitting:,} substeps per frame, a larger step, or bake a shorter range")
    if steps * n > MAX_OBJECT_STEPS:
        fitting = max(1, MAX_OBJECT_STEPS // max((frame_count - 1) * n, 1))
        raise InvalidInputError(
            f"{steps:,} integration steps for {n:,} objects is {steps * n:,} object-steps, more than the "
            f"limit of {MAX_OBJECT_STEPS:,}; use at most {fitting:,} substeps per frame, fewer objects, "
            f"or bake a shorter range")


# -- the smooth forces and the step loop --------------------------------------

def _smooth_acceleration(problem):
    """``a = g - (k/m)(x - x_rest) - (c/m) v`` and its Jacobian (Eqs. B.102, B.113, B.116, B.134)."""
    g, rest = problem.gravity, problem.rest_positions
    stiffness_per_mass = (problem.stiffness / problem.masses)[:, None]
    damping_per_mass = (problem.linear_damping / problem.masses)[:, None]

    def accel(t, x, v):
        return g - stiffness_per_mass * (x - rest) - damping_per_mass * v

    def accel_jacobian(t, x, v):
        eye = np.eye(3)
        return -stiffness_per_mass[:, :, None] * eye, -damping_per_mass[:, :, None] * eye

    return accel, accel_jacobian


def _run_frames(integrator, problem, ledger, progress):
    """Positions and velocities (frames, n, 3) at every frame, frame 0 being the start."""
    frame_count, substeps = problem.frame_count, problem.substeps
    ground, restitution, friction = problem.ground_height, problem.restitution, problem.friction
    frame_positions = np.empty((frame_count,) + problem.start_positions.shape)
    frame_velocities = np.empty_like(frame_positions)
    frame_positions[0], frame_velocities[0] = problem.start_positions, problem.start_velocities
    total_steps = (frame_count - 1) * substeps
    with np.errstate(over="ignore", invalid="ignore"):
        for frame in range(1, frame_count):
            for substep in range(substeps):
                if progress is not None and substep and substep % _PROGRESS_EVERY == 0:
                    progress((frame - 1) * substeps + substep, total_steps)
                start_x, start_v = integrator.x, integrator.v
                try:
                    integrator.advance(1)
                except UnstableIntegrationError:
                    raise _instability(problem, "the state stopped being finite", integrator.t) from None
                if ground is not None:
                    _resolve_ground(integrator, start_x, start_v, ground, restitution, friction)
            ledger.check_frame(integrator.x, integrator.v, integrator.t)
            frame_positions[frame], frame_velocities[frame] = integrator.x, integrator.v
            if progress is not None:
                progress(frame * substeps, total_steps)
    return frame_positions, frame_velocities


def _instability(problem, reason, time):
    """The UnstableIntegrationError of a run at ``time``, with the remedies that fit it."""
    h = problem.step
    omega_h = float(np.sqrt(np.max(problem.stiffness / problem.masses))) * h
    hint = f"; the stiffest spring has omega h = {omega_h:.3g}" if omega_h > 0 else ""
    return UnstableIntegrationError(
        f"the simulation became unstable ({reason}) at t = {time:.4g} s with step {h:.3g} s{hint}; "
        f"use more substeps (e.g. {4 * problem.substeps} per frame), a softer spring, or method 'implicit_euler'",
        time=time, step=h)


# -- energy bookkeeping -------------------------------------------------------

class _EnergyLedger:
    """The energy of one run: the check after every frame and the totals of the result.

    Gravity is measured from the ground plane (z = 0 without one).  The
    energy "in play" is the kinetic plus spring energy plus the gravitational
    energy released so far; a floor keeps an object at rest from dividing
    by zero.
    """

    def __init__(self, problem):
        self._problem = problem
        self._reference_height = 0.0 if problem.ground_height is None else problem.ground_height
        kinetic, potential = self.energies(problem.start_positions, problem.start_velocities)
        self._start_gravitational = self._gravitational(problem.start_positions)
        self._start_energy = float(np.sum(kinetic + potential))
        self.floor = 1e-12 * (abs(self._start_energy)
                              + float(np.sum(problem.masses)) * (1.0 + float(np.linalg.norm(problem.gravity))))

    def energies(self, x, v):
        """Kinetic and potential energy per object, (..., n) each."""
        p = self._problem
        return point_mass_energy(x, v, p.masses, p.rest_positions, p.gravity, p.stiffness, self._reference_height)

    def _gravitational(self, x):
        return -self._problem.masses * ((x - [0.0, 0.0, self._reference_height]) @ self._problem.gravity)

    def _in_play(self, kinetic, potential, x):
        gravitational = self._gravitational(x)
        return (np.sum(kinetic + potential - gravitational, axis=-1)
                + np.sum(np.abs(gravitational - self._start_gravitational), axis=-1))

    def check_frame(self, x, v, time):
        """Raise UnstableIntegrationError if the state is not finite or the energy rose too much."""
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(v))):
            raise _instability(self._problem, "the state stopped being finite", time)
        kinetic, potential = self.energies(x, v)
        in_play = float(self._in_play(kinetic, potential, x))
        gained = float(np.sum(kinetic + potential)) - self._start_energy
        if not np.isfinite(gained) or gained > self._problem.energy_tolerance * max(in_play, self.floor) + self.floor:
            raise _instability(self._problem, f"the energy rose by {gained:.3g} J although nothing feeds energy in",
                               time)

    def totals(self, frame_positions, frame_velocities):
        """``(energy, kinetic, potential, drift, relative drift)`` of a run's frames."""
        kinetic, potential = self.energies(frame_positions, frame_velocities)
        in_play = self._in_play(kinetic, potential, frame_positions)
        kinetic_total, potential_total = kinetic.sum(axis=-1), potential.sum(axis=-1)
        energy = kinetic_total + potential_total
        drift = float(energy[-1] - energy[0])
        return energy, kinetic_total, potential_total, drift, drift / max(float(np.max(in_play)), self.floor)


# -- ground contact -----------------------------------------------------------

def _resolve_ground(integrator, start_x, start_v, ground, restitution, friction):
    """Put the points that ended the step under the ground back on or above it, then apply friction."""
    x, v = integrator.x, integrator.v
    z, vz = x[:, 2], v[:, 2]
    touching = (z < ground) | ((z <= ground) & (vz < 0))
    if not np.any(touching):
        return
    x, v = x.copy(), v.copy()
    # An object already on the plane at the start of the step is in resting
    # contact: restitution would make it hop, and the friction would then
    # be (1 + e) mu m g instead of mu m g.
    arrived = touching & (start_x[:, 2] > ground)
    new_z = np.full_like(z, ground)
    new_vz = np.maximum(vz, 0.0)
    if np.any(arrived):
        new_z, new_vz = _bounce(z, vz, start_v[:, 2], arrived, new_z, new_vz, ground, restitution, integrator.h)
    impulse = np.where(touching, new_vz - vz, 0.0)
    x[touching, 2] = new_z[touching]
    v[touching, 2] = new_vz[touching]
    if friction > 0:
        _apply_friction(x, v, start_x, start_v, touching & ~arrived, impulse, friction)
    integrator.set_state(x, v)


def _bounce(z, vz, start_vz, arrived, resting_z, resting_vz, ground, restitution, h):
    """Height and normal velocity at the end of the step, the ``arrived`` points having bounced."""
    depth = np.maximum(ground - z, 0.0)
    # Treat the normal acceleration as constant over the step, find the
    # speed and the time at which the plane was crossed, bounce there and
    # fly on for the rest of the step: exact under gravity alone, where
    # a plain mirror would gain about g h (1 + e) / (e v) of the energy.
    az = (vz - start_vz) / h
    crossing_sq = vz * vz + 2.0 * az * depth
    exact = arrived & (crossing_sq >= 0.0) & (vz < 0)
    crossing = -np.sqrt(np.where(exact, crossing_sq, 0.0))
    safe_az = np.where(np.abs(az) > 0, az, 1.0)
    below = np.where(np.abs(az) > 0, (vz - crossing) / safe_az,
                     depth / np.where(vz < 0, -vz, 1.0))
    below = np.clip(np.where(exact, below, 0.0), 0.0, h)
    bounce_vz = -restitution * crossing + az * below
    bounce_z = ground - restitution * crossing * below + 0.5 * az * below * below
    mirror = arrived & ~exact
    bounce_vz = np.where(mirror, restitution * np.maximum(-vz, 0.0), bounce_vz)
    bounce_z = np.where(mirror, ground + restitution * depth, bounce_z)
    # Too slow a bounce to leave the plane within the step: at rest.
    flies = arrived & (bounce_z > ground)
    return np.where(flies, bounce_z, resting_z), np.where(flies, bounce_vz, resting_vz)


def _apply_friction(x, v, start_x, start_v, resting, impulse, friction):
    """Coulomb friction (Eq. B.115): take up to ``mu J`` off the tangential speed, in place."""
    tangential = v[:, :2]
    speed = np.sqrt(np.sum(tangential * tangential, axis=-1))
    removed = np.minimum(speed, friction * impulse)
    scale = np.where(speed > 0, 1.0 - removed / np.where(speed > 0, speed, 1.0), 1.0)
    v[:, :2] = tangential * scale[:, None]
    # Static friction: an object at rest on the plane that friction
    # keeps at rest must not creep by the h^2 a the step moved it.
    held = resting & (removed >= speed) & np.all(start_v[:, :2] == 0.0, axis=-1)
    x[held, :2] = start_x[held, :2]
