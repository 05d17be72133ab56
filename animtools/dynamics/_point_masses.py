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
:data:`animtools.integrators.METHODS`; contacts are resolved after every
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
from typing import NamedTuple

import numpy as np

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
    """Outcome of :func:`simulate_point_masses`.

    ``positions``/``velocities`` are (frames, n, 3), frame 0 being the
    start; ``times`` (frames,) in seconds from the start; ``energy``,
    ``kinetic`` and ``potential`` (frames,) are totals over the objects
    (potential = gravity relative to the ground plane, or to z = 0, plus
    springs).  ``energy_drift`` is ``energy[-1] - energy[0]`` and
    ``relative_energy_drift`` divides it by the largest energy in play
    during the run; with damping, drag, friction or e < 1 the physical
    losses are part of it, with none of them it is pure integration error.
    ``step`` is the integration step in seconds, ``substeps`` per frame.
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


def point_mass_energy(positions, velocities, masses, rest_positions, gravity, stiffness, ground_height=0.0):
    """Kinetic and potential energy per object: ``m |v|^2 / 2`` (Eq. B.125) and
    ``-m g . (x - (0, 0, ground)) + k |x - x_rest|^2 / 2`` (Eqs. B.124, B.132).
    Arrays (..., n, 3) and (n,); returns (kinetic, potential), each (..., n)."""
    x = np.asarray(positions, dtype=np.float64)
    v = np.asarray(velocities, dtype=np.float64)
    g = np.asarray(gravity, dtype=np.float64)
    height = x - np.array([0.0, 0.0, ground_height])
    kinetic = 0.5 * masses * np.sum(v * v, axis=-1)
    stretch = x - rest_positions
    potential = -masses * (height @ g) + 0.5 * stiffness * np.sum(stretch * stretch, axis=-1)
    return kinetic, potential


def simulate_point_masses(positions, velocities=None, masses=1.0, rest_positions=None, *, frame_count,
                          fps=24.0, substeps=None, step=None, method="semi_implicit_euler",
                          gravity=(0.0, 0.0, -STANDARD_GRAVITY), stiffness=0.0, damping=0.0, drag=0.0,
                          ground_height=None, friction=0.0, restitution=0.0, energy_tolerance=0.5,
                          progress=None):
    """Simulate n point masses and sample them once per frame.

    positions, velocities, rest_positions: (n, 3) (velocities default to
    zero, rest positions to the start positions).  masses, stiffness k
    (N/m), damping k_d (N s/m), drag K n (N s/m): one number or one per
    object; masses must be positive, the rest non-negative.
    frame_count: number of frames returned, the first being the start state
    (a Blender range start..end gives ``end - start + 1``).  fps: frames per
    second.  Either ``substeps`` (integration steps per frame, default 10)
    or ``step`` (largest step in seconds; rounded down so that a frame is a
    whole number of steps).  method: a name of
    :data:`animtools.integrators.METHODS`.  gravity: (3,) acceleration.
    ground_height: z of the ground plane, None for no ground; friction
    mu >= 0 and restitution e in [0, 1] act only with a ground.
    energy_tolerance: the run is declared unstable when the total energy
    rises above its start by more than this fraction of the energy in play.
    progress: optional ``progress(done, total)``, called with integration
    steps done after every frame (and every few thousand steps within
    one); whatever it raises stops the run and propagates.

    A run of more than :data:`MAX_STEPS` integration steps
    (``(frame_count - 1) * substeps``), or of more than
    :data:`MAX_OBJECT_STEPS` steps times objects, is refused before it
    starts.

    Returns a :class:`SimulationResult`.  Raises InvalidInputError on bad
    input (zero or negative masses, wrong shapes, ...) and
    UnstableIntegrationError when the run blows up.
    """
    x0 = as_float_array(positions, "positions", trailing=(3,))
    if x0.ndim != 2 or x0.shape[0] == 0:
        raise InvalidInputError(f"positions must have shape (n, 3) with n >= 1, got {x0.shape}")
    n = x0.shape[0]
    v0 = np.zeros_like(x0) if velocities is None else as_float_array(velocities, "velocities", trailing=(3,))
    rest = x0.copy() if rest_positions is None else as_float_array(rest_positions, "rest_positions", trailing=(3,))
    for name, array in (("velocities", v0), ("rest_positions", rest)):
        if array.shape != x0.shape:
            raise InvalidInputError(f"{name} must have the shape of positions {x0.shape}, got {array.shape}")
    m = _per_object(masses, n, "masses", strict=True)
    k = _per_object(stiffness, n, "stiffness")
    c = _per_object(damping, n, "damping") + _per_object(drag, n, "drag")
    g = as_float_array(gravity, "gravity", trailing=(3,))
    if g.shape != (3,):
        raise InvalidInputError(f"gravity must be one 3-vector, got shape {g.shape}")
    if method not in METHODS:
        raise InvalidInputError(f"unknown integration method {describe(method)}; choose one of {', '.join(METHODS)}")
    if int(frame_count) != frame_count or frame_count < 1:
        raise InvalidInputError(f"frame_count must be a positive integer, got {describe(frame_count)}")
    frame_count = int(frame_count)
    fps = float(fps)
    if not (math.isfinite(fps) and fps > 0):
        raise InvalidInputError(f"fps must be positive, got {describe(fps)}")
    substeps = _substeps(substeps, step, fps)
    _check_work(frame_count, substeps, n)
    h = 1.0 / (fps * substeps)
    mu = float(_per_object(friction, 1, "friction")[0])
    e = float(_per_object(restitution, 1, "restitution", high=1.0)[0])
    ground = None if ground_height is None else float(as_float_array(ground_height, "ground_height"))
    tolerance = float(energy_tolerance)
    if not tolerance > 0:
        raise InvalidInputError(f"energy_tolerance must be positive, got {describe(energy_tolerance)}")

    k_m = (k / m)[:, None]
    c_m = (c / m)[:, None]

    def accel(t, x, v):
        return g - k_m * (x - rest) - c_m * v

    def accel_jacobian(t, x, v):
        eye = np.eye(3)
        return -k_m[:, :, None] * eye, -c_m[:, :, None] * eye

    integrator = SecondOrderIntegrator(method, accel, 0.0, x0, v0, h, accel_jacobian)
    xs = np.empty((frame_count, n, 3))
    vs = np.empty_like(xs)
    xs[0], vs[0] = x0, v0
    reference_height = 0.0 if ground is None else ground

    def energies(x, v):
        return point_mass_energy(x, v, m, rest, g, k, reference_height)

    kin0, pot0 = energies(x0, v0)
    grav0 = -m * ((x0 - [0.0, 0.0, reference_height]) @ g)
    energy0 = float(np.sum(kin0 + pot0))
    # Energy "in play": kinetic + spring energy + gravitational energy
    # released so far; a floor keeps an object at rest from dividing by 0.
    floor = 1e-12 * (abs(energy0) + float(np.sum(m)) * (1.0 + float(np.linalg.norm(g))))
    omega_h = float(np.sqrt(np.max(k / m))) * h

    def unstable(reason, t):
        hint = f"; the stiffest spring has omega h = {omega_h:.3g}" if omega_h > 0 else ""
        return UnstableIntegrationError(
            f"the simulation became unstable ({reason}) at t = {t:.4g} s with step {h:.3g} s{hint}; "
            f"use more substeps (e.g. {4 * substeps} per frame), a softer spring, or method 'implicit_euler'",
            time=t, step=h)

    total_steps = (frame_count - 1) * substeps
    with np.errstate(over="ignore", invalid="ignore"):
        for frame in range(1, frame_count):
            for sub in range(substeps):
                if progress is not None and sub and sub % _PROGRESS_EVERY == 0:
                    progress((frame - 1) * substeps + sub, total_steps)
                start_x, start_v = integrator.x, integrator.v
                try:
                    integrator.advance(1)
                except UnstableIntegrationError:
                    raise unstable("the state stopped being finite", integrator.t) from None
                if ground is not None:
                    _resolve_ground(integrator, start_x, start_v, ground, e, mu)
            x, v = integrator.x, integrator.v
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(v))):
                raise unstable("the state stopped being finite", integrator.t)
            kin, pot = energies(x, v)
            grav = -m * ((x - [0.0, 0.0, reference_height]) @ g)
            in_play = float(np.sum(kin + pot - grav) + np.sum(np.abs(grav - grav0)))
            gained = float(np.sum(kin + pot)) - energy0
            if not np.isfinite(gained) or gained > tolerance * max(in_play, floor) + floor:
                raise unstable(f"the energy rose by {gained:.3g} J although nothing feeds energy in",
                               integrator.t)
            xs[frame], vs[frame] = x, v
            if progress is not None:
                progress(frame * substeps, total_steps)

    kin, pot = energies(xs, vs)
    grav = -m * ((xs - [0.0, 0.0, reference_height]) @ g)
    in_play = np.sum(kin + pot - grav, axis=-1) + np.sum(np.abs(grav - grav0), axis=-1)
    kinetic, potential = kin.sum(axis=-1), pot.sum(axis=-1)
    energy = kinetic + potential
    drift = float(energy[-1] - energy[0])
    scale = max(float(np.max(in_play)), floor)
    return SimulationResult(xs, vs, np.arange(frame_count) / fps, energy, kinetic, potential, drift,
                            drift / scale, h, substeps, method)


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


def _resolve_ground(integrator, start_x, start_v, ground, e, mu):
    start_z, start_vz = start_x[:, 2], start_v[:, 2]
    x, v = integrator.x, integrator.v
    z, vz = x[:, 2], v[:, 2]
    touching = (z < ground) | ((z <= ground) & (vz < 0))
    if not np.any(touching):
        return
    x, v = x.copy(), v.copy()
    h = integrator.h
    # An object already on the plane at the start of the step is in resting
    # contact: restitution would make it hop, and the friction would then
    # be (1 + e) mu m g instead of mu m g.
    arrived = touching & (start_z > ground)
    depth = np.maximum(ground - z, 0.0)
    new_z = np.full_like(z, ground)
    new_vz = np.maximum(vz, 0.0)
    if np.any(arrived):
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
        bounce_vz = -e * crossing + az * below
        bounce_z = ground - e * crossing * below + 0.5 * az * below * below
        mirror = arrived & ~exact
        bounce_vz = np.where(mirror, e * np.maximum(-vz, 0.0), bounce_vz)
        bounce_z = np.where(mirror, ground + e * depth, bounce_z)
        # Too slow a bounce to leave the plane within the step: at rest.
        flies = arrived & (bounce_z > ground)
        new_z = np.where(flies, bounce_z, new_z)
        new_vz = np.where(flies, bounce_vz, new_vz)
    impulse = np.where(touching, new_vz - vz, 0.0)
    x[touching, 2] = new_z[touching]
    v[touching, 2] = new_vz[touching]
    if mu > 0:
        tangential = v[:, :2]
        speed = np.sqrt(np.sum(tangential * tangential, axis=-1))
        removed = np.minimum(speed, mu * impulse)
        scale = np.where(speed > 0, 1.0 - removed / np.where(speed > 0, speed, 1.0), 1.0)
        v[:, :2] = tangential * scale[:, None]
        # Static friction: an object at rest on the plane that friction
        # keeps at rest must not creep by the h^2 a the step moved it.
        held = touching & ~arrived & (removed >= speed) & np.all(start_v[:, :2] == 0.0, axis=-1)
        x[held, :2] = start_x[held, :2]
    integrator.set_state(x, v)
