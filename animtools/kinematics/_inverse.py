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
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe
from ..errors import InvalidInputError
from ._chains import DHChain

__all__ = ["IKResult", "solve_ik", "solve_ik_many", "rotation_vector"]


class IKResult(NamedTuple):
    """Outcome of :func:`solve_ik`.

    Attributes
    ----------
    q : (n,) ndarray
        The best configuration found, always within the joint limits.
    success : bool
        Whether ``q`` meets both tolerances.
    position_error : float
        Distance from the tool's origin to the target's (length units).
    orientation_error : float
        Angle of the rotation remaining between tool and target (radians);
        0 in position-only mode.
    iterations : int
        Batch iterations: each is one damped step of every descent in the
        batch, so it tracks the run time; 0 means the first start already
        met the tolerances.
    restarts : int
        Random starts used to get ``q``: 0 if it descends from ``q0``, k if
        from the k-th random start, and all of the budget on failure.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import kinematics
    >>> arm = kinematics.planar_arm([1.0, 0.5])
    >>> result = kinematics.solve_ik(arm, arm.tool_pose([0.3, -0.6]))
    >>> result.success, result.restarts, result.position_error < 1e-9
    (True, 0, True)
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


def rotation_vector(r: np.ndarray) -> np.ndarray:
    """Rotation vector (axis times angle, angle in [0, pi]) of a rotation matrix.

    The logarithm of the rotation, the orientation part of the pose error
    that :func:`solve_ik` drives to zero.  The angle comes from
    ``atan2(|v|, (tr R - 1) / 2)`` with ``v`` the skew part, which is
    accurate at every angle; near pi, where the skew part vanishes, the
    axis is read from the symmetric part ``(R + I) / 2 ~ a a^T``.

    Parameters
    ----------
    r : (3, 3) ndarray
        A rotation matrix (orthonormal, determinant 1; not checked).

    Returns
    -------
    (3,) ndarray
        The unit axis times the angle in radians; zero for the identity.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import kinematics
    >>> quarter_turn_about_z = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    >>> print(np.round(kinematics.rotation_vector(quarter_turn_about_z), 6) + 0.0)
    [0.       0.       1.570796]
    >>> half_turn_about_x = np.diag([1.0, -1.0, -1.0])
    >>> print(np.round(kinematics.rotation_vector(half_turn_about_x), 6) + 0.0)
    [3.141593 0.       0.      ]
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
    # Unbounded joints sample [-pi, pi]: one turn of a revolute joint, a
    # few length units of a prismatic one; any finite box will do for a restart.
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


# Damping candidates per slot and iteration.  The sequential line search
# raises lambda until |e| drops; trying several raises at once costs a
# wider forward pass instead of more iterations.
_DAMPING_LADDER = _LAMBDA_UP ** np.arange(_LADDER)


class _Descents:
    """The slots of one batch of damped least squares descents (B.1.2), as parallel arrays.

    Per slot: the configuration ``q`` (k, n), its pose error ``e`` and
    Jacobian ``jac`` (position rows only without ``orientation``), the cost
    ``|e|^2``, the damping ``lam``, the number of accepted ``steps``, and in
    ``origin`` the index of the start it descends from.
    """

    def __init__(self, chain, target, orientation, starts):
        self._kinematics = _stacked_kinematics(chain)
        self._target = target
        self._orientation = orientation
        self._lower, self._upper = chain.lower, chain.upper
        self.q = starts.copy()
        self.e, self.jac = self._evaluate(self.q)
        self.cost = np.einsum("ij,ij->i", self.e, self.e)
        self.lam = np.full(len(starts), _LAMBDA_START)
        self.steps = np.zeros(len(starts), dtype=int)
        self.origin = np.arange(len(starts))

    def _evaluate(self, q):
        pose, jac = self._kinematics.evaluate(q)
        return _pose_errors(self._target, pose, self._orientation), (jac if self._orientation else jac[:, :3])

    def __len__(self):
        return len(self.q)

    def stalled(self, max_iterations):
        """Slots whose damping ran away or that spent their steps, (m,) indices."""
        return np.flatnonzero((self.lam > _LAMBDA_MAX) | (self.steps >= max_iterations))

    def restart(self, slots, starts, first):
        """Slots ``slots`` begin afresh from ``starts``, start indices ``first, first + 1, ...``."""
        self.q[slots] = starts
        self.origin[slots] = np.arange(first, first + len(slots))
        self.e[slots], self.jac[slots] = self._evaluate(self.q[slots])
        self.cost[slots] = np.einsum("ij,ij->i", self.e[slots], self.e[slots])
        self.lam[slots], self.steps[slots] = _LAMBDA_START, 0

    def drop(self, slots):
        """The batch without ``slots``."""
        keep = np.ones(len(self), dtype=bool)
        keep[slots] = False
        self.q, self.e, self.jac, self.cost, self.lam, self.steps, self.origin = (
            x[keep] for x in (self.q, self.e, self.jac, self.cost, self.lam, self.steps, self.origin))

    def _trial_steps(self):
        """The clamped trial configurations (k * ladder, n): every slot with every damping.

        One stacked SVD of the Jacobians (Eq. B.16) gives the damped
        least squares step of every damping value at once.
        """
        u, s, vt = np.linalg.svd(self.jac, full_matrices=False)
        ut_e = np.einsum("kji,kj->ki", u, self.e)
        damping = np.square(self.lam[:, None] * _DAMPING_LADDER)[:, :, None]
        # dq = V diag(s / (s^2 + lambda^2)) U^T e, per slot and damping.
        dq = (s[:, None] / (np.square(s)[:, None] + damping) * ut_e[:, None]) @ vt
        return np.clip(self.q[:, None] + dq, self._lower, self._upper).reshape(-1, self.q.shape[1])

    def step(self):
        """One damped step in every slot: keep the best trial if it lowers the cost, adapt lambda."""
        trial = self._trial_steps()
        e_try, jac_try = self._evaluate(trial)
        cost_try = np.einsum("ij,ij->i", e_try, e_try).reshape(len(self), _LADDER)
        # The candidate with the lowest cost wins if it lowers the cost at all.
        pick = np.argmin(cost_try, axis=1)
        chosen = np.arange(len(self)) * _LADDER + pick
        improved = cost_try.ravel()[chosen] < self.cost
        self.q = np.where(improved[:, None], trial[chosen], self.q)
        self.e = np.where(improved[:, None], e_try[chosen], self.e)
        self.jac = np.where(improved[:, None, None], jac_try[chosen], self.jac)
        self.cost = np.where(improved, cost_try.ravel()[chosen], self.cost)
        self.steps += improved
        self.lam = np.where(improved, np.maximum(self.lam * _DAMPING_LADDER[pick] * _LAMBDA_DOWN, _LAMBDA_MIN),
                            self.lam * (_DAMPING_LADDER[-1] * _LAMBDA_UP))


def _preferred_winner(descents, done):
    """The converged slot to report, given the mask ``done`` of converged slots.

    q0's descent (start 0) if it is among them, so that a warm start keeps
    its branch, else the one with the smallest residual.
    """
    if descents.origin[0] == 0 and done[0]:
        return 0
    winners = np.flatnonzero(done)
    return winners[np.argmin(descents.cost[winners])]


def _search(chain, target, starts, orientation, tolerance, orientation_tolerance, max_iterations, width):
    """Damped least squares descents (B.1.2) from the rows of ``starts``, ``width`` at a time.

    Every slot of the batch runs its own descent with its own damping; one
    iteration takes a step in all of them at once (one stacked SVD, one
    stacked forward pass for all trial steps).  A slot whose descent stalls
    or has taken ``max_iterations`` steps takes the next unused start, so
    the batch stays full until the starts run out.  The search stops at the
    first iteration in which any slot converges.

    Returns (q, e, converged, batch iterations, index of the start q
    descends from or, without success, the number of random starts used).
    """
    count = len(starts)
    descents = _Descents(chain, target, orientation, starts[:min(width, count)])
    used = len(descents)
    best_q, best_e, best_cost = None, None, np.inf
    iterations = 0
    while True:
        done = _converged(descents.e, orientation, tolerance, orientation_tolerance)
        if done.any():
            k = _preferred_winner(descents, done)
            return descents.q[k].copy(), descents.e[k].copy(), True, iterations, int(descents.origin[k])
        k = int(np.argmin(descents.cost))
        if descents.cost[k] < best_cost:
            best_q, best_e, best_cost = descents.q[k].copy(), descents.e[k].copy(), descents.cost[k]

        stalled = descents.stalled(max_iterations)
        fresh, exhausted = stalled[:count - used], stalled[count - used:]
        if fresh.size:
            descents.restart(fresh, starts[used:used + fresh.size], used)
            used += fresh.size
        if exhausted.size:
            # Out of starts: the batch shrinks.
            if exhausted.size == len(descents):
                return best_q, best_e, False, iterations, count - 1
            descents.drop(exhausted)

        iterations += 1
        descents.step()


def _first_start(chain, q0):
    """``q0`` checked and clamped into the limits; by default the middle of the limits."""
    if q0 is None:
        # An infinite limit would make the middle inf or NaN; start those at 0.
        bounded = np.isfinite(chain.lower) & np.isfinite(chain.upper)
        q0 = np.where(bounded, 0.5 * (np.where(bounded, chain.lower, 0.0) + np.where(bounded, chain.upper, 0.0)), 0.0)
    else:
        q0 = as_float_array(q0, "q0")
        if q0.shape != (chain.n,):
            raise InvalidInputError(f"q0 must have shape ({chain.n},), got {q0.shape}")
    return chain.clamp(q0)


def solve_ik(chain: DHChain, target: npt.ArrayLike, q0: npt.ArrayLike | None = None, orientation: bool = True,
             tolerance: float = 1e-9, orientation_tolerance: float = 1e-9, max_iterations: int = 20,
             restarts: int = 100, seed: int = 0) -> IKResult:
    """Joint values placing ``chain``'s tool frame at ``target``, by damped least squares.

    The descents (B.1.2, Eq. B.16) run side by side as one batch of up to
    12, q0 first, every one with its own damping; a descent that stalls (a
    local minimum, pinned at a limit) or has taken ``max_iterations``
    steps hands its place to the next start.  A descent that
    converges does so quadratically within about ten steps, so a short
    budget and many starts beat a long budget spent in a local minimum.
    The search ends at the first batch iteration in which a descent
    converges; if several do, the one from q0 is preferred (so a warm start
    keeps the trajectory on its branch), else the smallest residual.  An
    unreachable target does not raise: the best configuration seen is
    returned with ``success=False``.

    Parameters
    ----------
    chain : DHChain
        The chain whose tool frame is placed.
    target : (4, 4) array_like
        The wanted tool pose in the chain's base-parent space (see
        :func:`target_in_base`); its 3x3 part must be a rotation.
    q0 : (n,) array_like, optional
        The first start, clamped into the limits; by default the middle of
        the joint limits (0 where unbounded).
    orientation : bool, optional
        Match the target's orientation too; False matches only its origin.
    tolerance : float, optional
        The largest position error accepted (length units).
    orientation_tolerance : float, optional
        The largest angle of the remaining rotation accepted (radians).
    max_iterations : int, optional
        Accepted steps per descent, 1 to 10,000, before it hands its place
        to the next start.
    restarts : int, optional
        Further starts, 0 to 10,000, drawn uniformly within the limits
        (within [-pi, pi] where unbounded).
    seed : int, optional
        Seed of ``numpy.random.default_rng`` for those starts; the result
        depends on it alone.

    Returns
    -------
    IKResult
        The best configuration, whether it meets the tolerances, its
        residuals and the work spent (see :class:`IKResult`).

    Raises
    ------
    InvalidInputError
        If ``chain`` is not a :class:`DHChain`, ``target`` is not a 4x4
        rigid pose, ``q0`` is not (n,), or an option is out of range.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import kinematics
    >>> puma = kinematics.PRESETS["puma560"]
    >>> target = puma.tool_pose([0.1, 0.2, -0.3, 0.4, 0.5, 0.6])
    >>> result = kinematics.solve_ik(puma, target)
    >>> result.success, bool(np.allclose(puma.tool_pose(result.q), target))
    (True, True)

    Out of reach, the arm stretches towards the target:

    >>> arm = kinematics.planar_arm([1.0, 0.5])
    >>> far = np.eye(4)
    >>> far[0, 3] = 3.0
    >>> result = kinematics.solve_ik(arm, far, orientation=False, restarts=5)
    >>> result.success, round(result.position_error, 6)
    (False, 1.5)
    """
    if not isinstance(chain, DHChain):
        raise InvalidInputError(f"chain must be a DHChain, got {type(chain).__name__}")
    target = _check_target(target)
    max_iterations, restarts = _options(tolerance, orientation_tolerance, max_iterations, restarts)
    first = _first_start(chain, q0)
    low, high = _sample_limits(chain)
    # All starts drawn up front, in the order they are used: the result
    # depends on the seed only, not on how the batch is scheduled.
    starts = np.concatenate((first[None], np.random.default_rng(seed).uniform(low, high, (restarts, chain.n))))
    q, e, success, iterations, used = _search(chain, target, starts, orientation, tolerance,
                                              orientation_tolerance, max_iterations, _BATCH)
    position_error = float(np.linalg.norm(e[:3]))
    orientation_error = float(np.linalg.norm(e[3:])) if orientation else 0.0
    return IKResult(q=q, success=bool(success), position_error=position_error,
                    orientation_error=orientation_error, iterations=iterations, restarts=used)


def solve_ik_many(chain: DHChain, targets: npt.ArrayLike, q0: npt.ArrayLike | None = None,
                  warm_start: bool = True, **options: Any) -> list[IKResult]:
    """:func:`solve_ik` for each of a sequence of targets.

    Parameters
    ----------
    chain : DHChain
        The chain whose tool frame is placed.
    targets : (m, 4, 4) array_like
        The wanted tool poses, in order.
    q0 : (n,) array_like, optional
        The first start of the first solve (see :func:`solve_ik`).
    warm_start : bool, optional
        Start each solve from the previous solution (after the first, which
        starts from ``q0``); a failed solve passes on the start it had.
        This suits a trajectory of nearby poses and keeps the joint branch
        continuous along it.
    **options
        Further keyword arguments of :func:`solve_ik` (``orientation``,
        ``tolerance``, ``restarts``, ``seed``, ...), the same for every solve.

    Returns
    -------
    list of IKResult
        One per target.

    Raises
    ------
    InvalidInputError
        If ``targets`` is not (m, 4, 4), or as :func:`solve_ik`.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import kinematics
    >>> puma = kinematics.PRESETS["puma560"]
    >>> path = np.linspace(0.0, 0.5, 5)[:, None] + np.array([0.1, 0.2, -0.3, 0.4, 0.5, 0.6])
    >>> results = kinematics.solve_ik_many(puma, puma.tool_pose(path), q0=path[0])
    >>> [result.success for result in results]
    [True, True, True, True, True]
    >>> bool(np.allclose([result.q for result in results], path))
    True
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
