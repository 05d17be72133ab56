"""Numerical inverse kinematics of a :class:`~animtools.kinematics.DHChain`.

Damped least squares (Levenberg-Marquardt) on the singular value
decomposition of the Jacobian (Eq. B.16, B.1.2).  With the pose error

    e = [p_target - p ;  log(R_target R^T)]

(the rotation vector of the remaining world-frame rotation; position only
when ``orientation=False``) the step is

    dq = V diag(s_i / (s_i^2 + lambda^2)) U^T e,

the minimiser of ``|J dq - e|^2 + lambda^2 |dq|^2``.  Unlike the truncated
pseudo-inverse of B.1.2 the damping stays smooth through singular values
that pass through zero, so the arm does not jerk near singularities.
``lambda`` adapts: it shrinks after a step that reduces ``|e|`` (towards
Gauss-Newton and quadratic convergence) and grows after one that does not
(towards a short gradient step).  Joint limits are kept by clamping every
step into ``[min, max]``; an attempt that stalls (e.g. pinned at a limit in a
wrong branch) is restarted from a seeded random configuration within the
limits, so results are deterministic.
"""

import math
from typing import NamedTuple

import numpy as np

from ._arrays import as_float_array
from .errors import InvalidInputError
from .kinematics import DHChain

__all__ = ["IKResult", "solve_ik", "solve_ik_many", "rotation_vector"]


class IKResult(NamedTuple):
    """Outcome of :func:`solve_ik`.

    ``q`` is the best configuration found (always within the joint limits),
    ``success`` whether it meets both tolerances, ``position_error`` (length
    units) and ``orientation_error`` (radians, 0 in position-only mode) its
    residuals, ``iterations`` the total over all attempts and ``restarts``
    how many random restarts were used.
    """

    q: np.ndarray
    success: bool
    position_error: float
    orientation_error: float
    iterations: int
    restarts: int


# Damping bounds: below 1e-12 the step is Gauss-Newton to float64 precision;
# above 1e6 (with |J| ~ 1) the step is negligibly short and the attempt stalled.
_LAMBDA_START = 1e-2
_LAMBDA_MIN = 1e-12
_LAMBDA_MAX = 1e6
_LAMBDA_UP = 8.0
_LAMBDA_DOWN = 0.2


def rotation_vector(r):
    """Rotation vector (axis times angle, angle in [0, pi]) of a rotation matrix (3, 3).

    The angle comes from ``atan2(|v|, (tr R - 1) / 2)`` with ``v`` the skew
    part, which is accurate at every angle; near pi, where the skew part
    vanishes, the axis is read from the symmetric part ``(R + I) / 2 ~ a a^T``.
    """
    v = 0.5 * np.array((r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]))
    s = math.sqrt(float(v @ v))
    c = 0.5 * (r[0, 0] + r[1, 1] + r[2, 2] - 1.0)
    angle = math.atan2(s, c)
    if angle < 1e-6:
        # theta / sin(theta) = 1 + theta^2 / 6 to float64 precision here.
        return v * (1.0 + angle * angle / 6.0)
    if angle < math.pi - 1e-3:
        return v * (angle / s)
    # Symmetric part = cos(t) I + (1 - cos(t)) a a^T (Rodrigues).
    b = (0.5 * (r + r.T) - c * np.eye(3)) / (1.0 - c)
    k = int(np.argmax(np.diag(b)))
    axis = b[:, k] / math.sqrt(b[k, k])
    axis /= np.linalg.norm(axis)
    if axis @ v < 0:
        axis = -axis
    return axis * angle


def _pose_error(target, pose, orientation):
    position = target[:3, 3] - pose[:3, 3]
    if not orientation:
        return position
    return np.concatenate((position, rotation_vector(target[:3, :3] @ pose[:3, :3].T)))


def _sample_limits(chain):
    # Unbounded revolute joints sample one turn, unbounded prismatic ones
    # +-1 length unit: any finite box will do for a restart.
    lower = np.where(np.isfinite(chain.lower), chain.lower, -math.pi)
    upper = np.where(np.isfinite(chain.upper), chain.upper, math.pi)
    return lower, upper


def _check_target(target):
    target = as_float_array(target, "target")
    if target.shape != (4, 4):
        raise InvalidInputError(f"target must be a 4x4 pose, got shape {target.shape}")
    r = target[:3, :3]
    if not np.allclose(r.T @ r, np.eye(3), atol=1e-6) or np.linalg.det(r) < 0:
        raise InvalidInputError("target's upper-left 3x3 must be a rotation matrix")
    return target


def _options(tolerance, orientation_tolerance, max_iterations, restarts):
    for name, value in (("tolerance", tolerance), ("orientation_tolerance", orientation_tolerance)):
        if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value) and value > 0):
            raise InvalidInputError(f"{name} must be positive and finite, got {value!r}")
    for name, value, low in (("max_iterations", max_iterations, 1), ("restarts", restarts, 0)):
        if int(value) != value or value < low:
            raise InvalidInputError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(max_iterations), int(restarts)


def _attempt(chain, target, q, orientation, rows, tolerance, orientation_tolerance, max_iterations):
    """One damped least squares descent from ``q``; returns (q, error vector, iterations)."""
    e = _pose_error(target, chain.tool_pose(q), orientation)
    cost = float(e @ e)
    lam = _LAMBDA_START
    iterations = 0
    while iterations < max_iterations:
        if _converged(e, orientation, tolerance, orientation_tolerance):
            break
        iterations += 1
        u, s, vt = np.linalg.svd(chain.jacobian(q)[rows], full_matrices=False)
        ut_e = u.T @ e
        improved = False
        # Several damping levels per Jacobian: the SVD is reused, so a
        # rejected step costs only a forward kinematics evaluation.
        while lam <= _LAMBDA_MAX:
            dq = vt.T @ (s / (s * s + lam * lam) * ut_e)
            q_new = np.clip(q + dq, chain.lower, chain.upper)
            e_new = _pose_error(target, chain.tool_pose(q_new), orientation)
            cost_new = float(e_new @ e_new)
            if cost_new < cost:
                q, e, cost = q_new, e_new, cost_new
                lam = max(lam * _LAMBDA_DOWN, _LAMBDA_MIN)
                improved = True
                break
            lam *= _LAMBDA_UP
        if not improved:
            break
    return q, e, iterations


def _converged(e, orientation, tolerance, orientation_tolerance):
    if np.linalg.norm(e[:3]) > tolerance:
        return False
    return not orientation or np.linalg.norm(e[3:]) <= orientation_tolerance


def solve_ik(chain, target, q0=None, orientation=True, tolerance=1e-9, orientation_tolerance=1e-9,
             max_iterations=20, restarts=100, seed=0):
    """Joint values placing ``chain``'s tool frame at ``target`` (4x4), by damped least squares.

    ``q0`` (default: the middle of the joint limits, 0 where unbounded) is
    clamped into the limits and tried first; then up to ``restarts``
    attempts start from configurations drawn uniformly within the limits
    by ``numpy.random.default_rng(seed)``.  Each attempt runs at most
    ``max_iterations`` Jacobian evaluations: a descent that converges does
    so quadratically within about ten, so a short budget and more restarts
    beat a long budget spent in a local minimum or pinned at a limit.  ``tolerance`` bounds the
    position error (length units) and ``orientation_tolerance`` the angle of
    the remaining rotation (radians).  An unreachable target does not raise:
    the best attempt is returned with ``success=False``.
    """
    if not isinstance(chain, DHChain):
        raise InvalidInputError(f"chain must be a DHChain, got {type(chain).__name__}")
    target = _check_target(target)
    max_iterations, restarts = _options(tolerance, orientation_tolerance, max_iterations, restarts)
    if q0 is None:
        # An infinite limit would make the middle inf or NaN; start those at 0.
        bounded = np.isfinite(chain.lower) & np.isfinite(chain.upper)
        q0 = np.where(bounded, 0.5 * (np.where(bounded, chain.lower, 0.0) + np.where(bounded, chain.upper, 0.0)), 0.0)
    else:
        q0 = as_float_array(q0, "q0")
        if q0.shape != (chain.n,):
            raise InvalidInputError(f"q0 must have shape ({chain.n},), got {q0.shape}")
    rows = slice(None) if orientation else slice(0, 3)
    rng = np.random.default_rng(seed)
    low, high = _sample_limits(chain)
    best = None
    total = 0
    q = chain.clamp(q0)
    for attempt in range(restarts + 1):
        if attempt:
            q = rng.uniform(low, high)
        q, e, iterations = _attempt(chain, target, q, orientation, rows, tolerance,
                                    orientation_tolerance, max_iterations)
        total += iterations
        cost = float(e @ e)
        if best is None or cost < best[1]:
            best = (q, cost, e)
        if _converged(e, orientation, tolerance, orientation_tolerance):
            break
    q, _, e = best
    position_error = float(np.linalg.norm(e[:3]))
    orientation_error = float(np.linalg.norm(e[3:])) if orientation else 0.0
    return IKResult(q=q, success=_converged(e, orientation, tolerance, orientation_tolerance),
                    position_error=position_error, orientation_error=orientation_error,
                    iterations=total, restarts=attempt)


def solve_ik_many(chain, targets, q0=None, warm_start=True, **options):
    """:func:`solve_ik` for each of ``targets`` (m, 4, 4); returns a list of results.

    With ``warm_start`` each solve starts from the previous solution (after
    the first, which starts from ``q0``), which suits a trajectory of
    nearby poses and keeps the joint branch continuous along it.
    """
    targets = as_float_array(targets, "targets", trailing=(4, 4))
    if targets.ndim != 3:
        raise InvalidInputError(f"targets must be (m, 4, 4), got shape {targets.shape}")
    results = []
    for target in targets:
        result = solve_ik(chain, target, q0=q0, **options)
        results.append(result)
        if warm_start and result.success:
            q0 = result.q
    return results
