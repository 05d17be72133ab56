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
step into ``[min, max]``.

A descent can stall (a local minimum, or pinned at a limit in a wrong
branch), so several run side by side from seeded random configurations
within the limits.  Per iteration the cost is numpy's per-call overhead
rather than arithmetic, so the whole batch shares one stacked SVD and one
stacked forward pass, from which the Jacobians (B.9) come as well; a batch
of a dozen descents costs little more than one.  Results are deterministic
for a given seed.
"""

import functools
import math
from typing import NamedTuple

import numpy as np

from .._arrays import as_float_array, describe
from ..errors import InvalidInputError
from ._chains import DHChain

__all__ = ["IKResult", "solve_ik", "solve_ik_many", "rotation_vector"]


class IKResult(NamedTuple):
    """Outcome of :func:`solve_ik`.

    ``q`` is the best configuration found (always within the joint limits),
    ``success`` whether it meets both tolerances, ``position_error`` (length
    units) and ``orientation_error`` (radians, 0 in position-only mode) its
    residuals.  ``iterations`` counts batch iterations: each is one damped
    step of every descent in the batch, so it tracks the run time, and 0
    means the first start already met the tolerances.  ``restarts`` is the
    number of random starts used to get ``q``: 0 if it descends from
    ``q0``, k if from the k-th random start, and all of the budget on
    failure.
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
_LAMBDA_DOWN = 0.05
# Descents run side by side, and damping values tried per descent and iteration.
_BATCH = 12
_LADDER = 3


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


#: Bounds on the work of one solve: each restart is a damped least squares descent
#: of at most MAX_ITERATIONS steps, and all starts are held in memory at once.
MAX_ITERATIONS = 10_000
MAX_RESTARTS = 10_000


def _options(tolerance, orientation_tolerance, max_iterations, restarts):
    for name, value in (("tolerance", tolerance), ("orientation_tolerance", orientation_tolerance)):
        if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value) and value > 0):
            raise InvalidInputError(f"{name} must be positive and finite, got {describe(value)}")
    for name, value, low, high in (("max_iterations", max_iterations, 1, MAX_ITERATIONS),
                                   ("restarts", restarts, 0, MAX_RESTARTS)):
        if int(value) != value or not low <= value <= high:
            raise InvalidInputError(f"{name} must be a whole number from {low} to {high}, got {describe(value)}")
    return int(max_iterations), int(restarts)


class _StackedKinematics:
    """Tool poses and Jacobians of many configurations of one chain, in a few numpy calls.

    The solver spends its time in per-call overhead, not arithmetic, so the
    link transforms are split into a constant and a joint motion: in the
    modified convention ``A_i(q) = A_i(0) G(q)``, in the standard one
    ``A_i(q) = G(q) A_i(0)``, with ``G = Rz(q)`` (revolute) or ``Tz(q)``
    (prismatic; Tz and Rz commute, so the offset theta stays in ``A_i(0)``).
    ``G`` is linear in ``(cos q, sin q, q, 1)``, so all n links of all
    configurations come from one matrix product with a per-joint basis
    that already holds ``A_i(0)`` (and the base, for the first joint).
    """

    def __init__(self, chain):
        n = chain.n
        prismatic = chain._columns["prismatic"]
        # basis[i, f] is G's coefficient matrix for feature f of joint i.
        g = np.zeros((n, 4, 4, 4))
        revolute = ~prismatic
        g[revolute, 0, 0, 0] = g[revolute, 0, 1, 1] = 1.0  # cos q
        g[revolute, 1, 0, 1], g[revolute, 1, 1, 0] = -1.0, 1.0  # sin q
        g[prismatic, 2, 2, 3] = 1.0  # q
        g[prismatic, 3, 0, 0] = g[prismatic, 3, 1, 1] = 1.0
        g[:, 3, 2, 2] = g[:, 3, 3, 3] = 1.0  # 1
        fixed = chain.link_transforms(np.zeros(n))
        if chain.convention == "modified":
            basis = fixed[:, None] @ g
        else:
            basis = g @ fixed[:, None]
        basis[0] = chain.base @ basis[0]
        self._basis = basis.reshape(n, 4, 16)
        self._tool = chain.tool
        self._base = chain.base
        self._modified = chain.convention == "modified"
        self._prismatic = prismatic[:, None, None] if prismatic.any() else None

    def evaluate(self, q):
        """Tool poses (k, 4, 4) and geometric Jacobians (k, 6, n) at q (k, n); see DHChain.jacobian."""
        q = q.T
        features = np.stack((np.cos(q), np.sin(q), q, np.ones_like(q)), axis=-1)
        links = (features @ self._basis).reshape(q.shape + (4, 4))
        frames = [links[0]]
        for link in links[1:]:
            frames.append(frames[-1] @ link)
        tool = frames[-1] @ self._tool
        # Joint i turns about the z-axis of frame i (modified) or i-1 (standard).
        axes = np.stack(frames if self._modified else [np.broadcast_to(self._base, links[0].shape)] + frames[:-1])
        z = axes[..., :3, 2]
        r = tool[:, :3, 3] - axes[..., :3, 3]
        linear = z[..., _NEXT] * r[..., _AFTER] - z[..., _AFTER] * r[..., _NEXT]
        angular = z
        if self._prismatic is not None:
            linear = np.where(self._prismatic, z, linear)
            angular = np.where(self._prismatic, 0.0, z)
        # (n, k, 6) -> (k, 6, n)
        return tool, np.concatenate((linear, angular), axis=-1).transpose(1, 2, 0)


@functools.lru_cache(maxsize=8)
def _stacked_kinematics(chain):
    # Chains are immutable and hashable; a trajectory solves one chain many times.
    return _StackedKinematics(chain)


# Index orders for cross products and skew parts: (a x b)_i = a_j b_k - a_k b_j.
_NEXT = np.array([1, 2, 0])
_AFTER = np.array([2, 0, 1])


def _rotation_vectors(r):
    """:func:`rotation_vector` of a stack of rotations (k, 3, 3), shape (k, 3)."""
    v = 0.5 * (r[:, _AFTER, _NEXT] - r[:, _NEXT, _AFTER])
    s = np.sqrt(np.einsum("ij,ij->i", v, v))
    c = 0.5 * (np.einsum("kii->k", r) - 1.0)
    angle = np.arctan2(s, c)
    scale = np.where(angle < 1e-6, 1.0 + angle * angle / 6.0, angle / np.where(s > 0.0, s, 1.0))
    out = v * scale[:, None]
    # Near pi the axis comes from the symmetric part; rare, so one at a time.
    for i in np.flatnonzero(angle >= math.pi - 1e-3):
        out[i] = rotation_vector(r[i])
    return out


def _pose_errors(target, pose, orientation):
    """Errors ``[p_target - p; log(R_target R^T)]`` (k, 6), or the position part (k, 3)."""
    position = target[:3, 3] - pose[:, :3, 3]
    if not orientation:
        return position
    rotation = _rotation_vectors(target[:3, :3] @ np.swapaxes(pose[:, :3, :3], -1, -2))
    return np.concatenate((position, rotation), axis=-1)


def _converged(e, orientation, tolerance, orientation_tolerance):
    """Per row of pose errors e (k, 3 or 6): both residuals within tolerance."""
    ok = np.einsum("ij,ij->i", e[:, :3], e[:, :3]) <= tolerance * tolerance
    if orientation:
        ok &= np.einsum("ij,ij->i", e[:, 3:], e[:, 3:]) <= orientation_tolerance * orientation_tolerance
    return ok


def _search(chain, target, starts, orientation, tolerance, orientation_tolerance, max_iterations, width):
    """Damped least squares descents (B.1.2) from the rows of ``starts``, ``width`` at a time.

    Every slot of the batch runs its own descent with its own damping; one
    iteration takes a step in all of them at once (one stacked SVD, one
    stacked forward pass for all trial steps).  A slot whose descent stalls
    or has spent ``max_iterations`` Jacobian evaluations takes the next
    unused start, so the batch stays full until the starts run out.  The
    search stops at the first iteration in which any slot converges.

    Returns (q, e, converged, batch iterations, index of the start q
    descends from or, without success, the number of random starts used).
    """
    count, n = starts.shape
    width = min(width, count)
    kinematics = _stacked_kinematics(chain)
    # Damping candidates per slot and iteration.  The sequential line search
    # raises lambda until |e| drops; trying several raises at once costs a
    # wider forward pass instead of more iterations.
    ladder = _LAMBDA_UP ** np.arange(_LADDER)

    def evaluate(q):
        pose, jac = kinematics.evaluate(q)
        return _pose_errors(target, pose, orientation), (jac if orientation else jac[:, :3])

    q = starts[:width].copy()
    e, jac = evaluate(q)
    cost = np.einsum("ij,ij->i", e, e)
    lam = np.full(width, _LAMBDA_START)
    steps = np.zeros(width, dtype=int)
    origin = np.arange(width)
    used = width
    best_q, best_e, best_cost = None, None, np.inf
    iterations = 0
    while True:
        done = _converged(e, orientation, tolerance, orientation_tolerance)
        if done.any():
            winners = np.flatnonzero(done)
            # q0 (start 0) wins ties, so that a warm start keeps its branch.
            k = 0 if origin[0] == 0 and done[0] else winners[np.argmin(cost[winners])]
            return q[k].copy(), e[k].copy(), True, iterations, int(origin[k])
        k = int(np.argmin(cost))
        if cost[k] < best_cost:
            best_q, best_e, best_cost = q[k].copy(), e[k].copy(), cost[k]

        retire = np.flatnonzero((lam > _LAMBDA_MAX) | (steps >= max_iterations))
        if retire.size:
            fresh = retire[:count - used]
            if fresh.size:
                q[fresh] = starts[used:used + fresh.size]
                origin[fresh] = np.arange(used, used + fresh.size)
                used += fresh.size
                e[fresh], jac[fresh] = evaluate(q[fresh])
                cost[fresh] = np.einsum("ij,ij->i", e[fresh], e[fresh])
                lam[fresh], steps[fresh] = _LAMBDA_START, 0
            if fresh.size < retire.size:
                # Out of starts: the batch shrinks.
                keep = np.ones(len(q), dtype=bool)
                keep[retire[fresh.size:]] = False
                if not keep.any():
                    return best_q, best_e, False, iterations, count - 1
                q, e, jac, cost, lam, steps, origin = (x[keep] for x in (q, e, jac, cost, lam, steps, origin))

        iterations += 1
        u, s, vt = np.linalg.svd(jac, full_matrices=False)
        ut_e = np.einsum("kji,kj->ki", u, e)
        damping = np.square(lam[:, None] * ladder)[:, :, None]
        # dq = V diag(s / (s^2 + lambda^2)) U^T e, per slot and damping.
        dq = (s[:, None] / (np.square(s)[:, None] + damping) * ut_e[:, None]) @ vt
        trial = np.clip(q[:, None] + dq, chain.lower, chain.upper).reshape(-1, n)
        e_try, jac_try = evaluate(trial)
        cost_try = np.einsum("ij,ij->i", e_try, e_try).reshape(len(q), _LADDER)
        # The candidate with the lowest cost wins if it lowers the cost at all.
        pick = np.argmin(cost_try, axis=1)
        chosen = np.arange(len(q)) * _LADDER + pick
        improved = cost_try.ravel()[chosen] < cost
        q = np.where(improved[:, None], trial[chosen], q)
        e = np.where(improved[:, None], e_try[chosen], e)
        jac = np.where(improved[:, None, None], jac_try[chosen], jac)
        cost = np.where(improved, cost_try.ravel()[chosen], cost)
        steps += improved
        lam = np.where(improved, np.maximum(lam * ladder[pick] * _LAMBDA_DOWN, _LAMBDA_MIN),
                       lam * (ladder[-1] * _LAMBDA_UP))


def solve_ik(chain, target, q0=None, orientation=True, tolerance=1e-9, orientation_tolerance=1e-9,
             max_iterations=20, restarts=100, seed=0):
    """Joint values placing ``chain``'s tool frame at ``target`` (4x4), by damped least squares.

    ``q0`` (default: the middle of the joint limits, 0 where unbounded) is
    clamped into the limits and is the first start; up to ``restarts``
    further starts are drawn uniformly within the limits by
    ``numpy.random.default_rng(seed)``.  The descents (B.1.2) run side by
    side as one batch of up to ``_BATCH`` (12, q0 first), every one with its
    own damping; a descent that stalls (a local minimum, pinned at a limit)
    or spends ``max_iterations`` Jacobian evaluations hands its place to the
    next start.  A descent that converges does so quadratically within
    about ten steps, so a short budget and many starts beat a long budget
    spent in a local minimum.  The search ends at the first batch iteration
    in which a descent converges; if several do, the one from q0 is
    preferred (so a warm start keeps the trajectory on its branch), else
    the smallest residual.  ``tolerance`` bounds the position error (length
    units) and ``orientation_tolerance`` the angle of the remaining
    rotation (radians).  An unreachable target does not raise: the best
    configuration seen is returned with ``success=False``.

    ``iterations`` and ``restarts`` of the result are explained at
    :class:`IKResult`.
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
    low, high = _sample_limits(chain)
    # All starts drawn up front, in the order they are used: the result
    # depends on the seed only, not on how the batch is scheduled.
    starts = np.concatenate((chain.clamp(q0)[None], np.random.default_rng(seed).uniform(low, high, (restarts, chain.n))))
    q, e, success, iterations, used = _search(chain, target, starts, orientation, tolerance,
                                              orientation_tolerance, max_iterations, _BATCH)
    position_error = float(np.linalg.norm(e[:3]))
    orientation_error = float(np.linalg.norm(e[3:])) if orientation else 0.0
    return IKResult(q=q, success=bool(success), position_error=position_error,
                    orientation_error=orientation_error, iterations=iterations, restarts=used)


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
