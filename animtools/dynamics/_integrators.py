"""Numerical integration of ordinary differential equations, Parent's B.8.2-B.8.3.

Two interfaces share one registry, :data:`METHODS`:

* first-order systems ``y' = f(t, y)`` through :func:`step` and
  :func:`integrate`: explicit Euler (Eq. B.150), midpoint (Eq. B.151 as
  corrected in ERRATA: the update is ``y_n + h f(...)``), fourth-order
  Runge-Kutta (Eq. B.152), implicit Euler (Eq. B.153, solved by
  Newton-Raphson), the semi-implicit Euler of Eq. B.154 taken literally
  (``semi_implicit_euler_general``) and Heun's improved Euler (the rule the
  text of B.155 describes);
* second-order systems ``x'' = a(t, x, v)`` through
  :class:`SecondOrderIntegrator` and :func:`integrate_second_order`: the
  symplectic semi-implicit Euler (velocity first, then position with the
  new velocity), Verlet (Eq. B.156) and leapfrog (Eq. B.157 as corrected:
  ``v(t_{i+1/2}) = v(t_{i-1/2}) + a(t_i) dt``).  Every first-order method is
  also available here, on the packed state ``y = (x, v)``.

``y`` (or ``x`` and ``v``) may carry leading batch dimensions: ``(..., d)``
is a batch of independent d-vectors, and ``f`` must act on each member
independently (the finite-difference Jacobian of implicit Euler relies on
that).  Everything is float64.

A step whose state stops being finite raises
:class:`~animtools.errors.UnstableIntegrationError`, never a NaN result.
"""

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe
from ..errors import InvalidInputError, SingularMatrixError, UnstableIntegrationError
from ..maths import solve

__all__ = [
    "MethodInfo",
    "METHODS",
    "FIRST_ORDER_METHODS",
    "SECOND_ORDER_METHODS",
    "Trajectory",
    "SecondOrderTrajectory",
    "step",
    "integrate",
    "SecondOrderIntegrator",
    "integrate_second_order",
    "step_count",
]


class MethodInfo(NamedTuple):
    """One entry of :data:`METHODS`: what an integration method is and guarantees.

    Attributes
    ----------
    name : str
        The key in :data:`METHODS`, e.g. ``"rk4"``.
    label : str
        A name for a user interface.
    order : int
        The global order of accuracy p (error ~ h^p).
    symplectic : bool
        Whether the map conserves phase-space area, which keeps the energy
        error of a conservative system bounded for all time.
    second_order_only : bool
        The method needs positions and velocities, so it is reached through
        :class:`SecondOrderIntegrator` and :func:`integrate_second_order`
        only.
    equation : str
        The equation of Parent's Appendix B it implements.

    Examples
    --------
    >>> from animtools import dynamics
    >>> info = dynamics.METHODS["verlet"]
    >>> info.label, info.order, info.symplectic, info.equation
    ('Verlet', 2, True, 'Eq. B.156')
    >>> "verlet" in dynamics.FIRST_ORDER_METHODS, "rk4" in dynamics.FIRST_ORDER_METHODS
    (False, True)
    """

    name: str
    label: str
    order: int
    symplectic: bool
    second_order_only: bool
    equation: str


#: Every integration method by name, each described by its :class:`MethodInfo`.
METHODS = {
    info.name: info
    for info in (
        MethodInfo("euler", "Explicit Euler", 1, False, False, "Eq. B.150"),
        MethodInfo("midpoint", "Midpoint (RK2)", 2, False, False, "Eq. B.151 as corrected"),
        MethodInfo("heun", "Heun (improved Euler)", 2, False, False, "B.155 (text)"),
        MethodInfo("rk4", "Runge-Kutta 4", 4, False, False, "Eq. B.152"),
        MethodInfo("implicit_euler", "Implicit Euler", 1, False, False, "Eq. B.153"),
        MethodInfo("semi_implicit_euler_general", "Semi-implicit Euler (B.154 literal)", 1, False, False,
                   "Eq. B.154"),
        MethodInfo("semi_implicit_euler", "Semi-implicit (symplectic) Euler", 1, True, True,
                   "Eq. B.154 on the position update"),
        MethodInfo("verlet", "Verlet", 2, True, True, "Eq. B.156"),
        MethodInfo("leapfrog", "Leapfrog", 2, True, True, "Eq. B.157 as corrected"),
    )
}

#: Names of the methods :func:`step` and :func:`integrate` accept.
FIRST_ORDER_METHODS = tuple(name for name, info in METHODS.items() if not info.second_order_only)
#: Names of the methods :class:`SecondOrderIntegrator` accepts: all of them.
SECOND_ORDER_METHODS = tuple(METHODS)


class Trajectory(NamedTuple):
    """Result of :func:`integrate`: the start and every step after it.

    Attributes
    ----------
    t : (N+1,) numpy.ndarray
        The times, from ``t0`` to ``t1``.
    y : (N+1, ...) numpy.ndarray
        The state at each time.

    Examples
    --------
    >>> from animtools import dynamics
    >>> trajectory = dynamics.integrate("euler", lambda t, y: 2.0 * y, [1.0], 0.0, 0.5, 0.25)
    >>> trajectory.t.tolist(), trajectory.y[:, 0].tolist()
    ([0.0, 0.25, 0.5], [1.0, 1.5, 2.25])
    """

    t: np.ndarray
    y: np.ndarray


class SecondOrderTrajectory(NamedTuple):
    """Result of :func:`integrate_second_order`: the start and every step after it.

    Attributes
    ----------
    t : (N+1,) numpy.ndarray
        The times, from ``t0`` to ``t1``.
    x, v : (N+1, ...) numpy.ndarray
        Position and velocity at each time (synchronised, see
        :class:`SecondOrderIntegrator`).

    Examples
    --------
    >>> from animtools import dynamics
    >>> trajectory = dynamics.integrate_second_order(
    ...     "verlet", lambda t, x, v: np.full_like(x, -10.0), [0.0], [10.0], 0.0, 1.0, 0.5)
    >>> trajectory.t.tolist(), trajectory.x[:, 0].tolist(), trajectory.v[:, 0].tolist()
    ([0.0, 0.5, 1.0], [0.0, 3.75, 5.0], [10.0, 5.0, 0.0])
    """

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray


NEWTON_TOLERANCE = 1e-13
NEWTON_MAX_ITERATIONS = 50


def _method(name, second_order):
    info = METHODS.get(name)
    if info is None:
        raise InvalidInputError(f"unknown integration method {describe(name)}; choose one of {', '.join(METHODS)}")
    if info.second_order_only and not second_order:
        raise InvalidInputError(
            f"{name} integrates positions and velocities; use SecondOrderIntegrator or integrate_second_order"
        )
    return info


def _check_step(h):
    try:
        h = float(h)
    except (TypeError, ValueError):
        raise InvalidInputError(f"step size h must be a number, got {describe(h)}") from None
    if not (math.isfinite(h) and h != 0.0):
        raise InvalidInputError(f"step size h must be finite and non-zero, got {describe(h)}")
    return h


def _unstable(reason, t, h):
    return UnstableIntegrationError(
        f"integration became unstable ({reason}) at t = {t:.6g} with step {abs(h):.3g}; "
        f"try a smaller step (e.g. {abs(h) / 4:.3g}) or a more stable method such as implicit_euler",
        time=t,
        step=abs(h),
    )


def _evaluate(f, t, y, name="f"):
    try:
        value = np.asarray(f(t, y), dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must return numbers: {exc}") from None
    if value.shape != y.shape:
        raise InvalidInputError(f"{name} returned shape {value.shape}, expected the state's shape {y.shape}")
    return value


def _finite_difference_jacobian(f, t, y, fy):
    # Batch members are independent, so perturbing component j of every
    # member at once costs d evaluations whatever the batch size.
    d = y.shape[-1]
    jac = np.empty(y.shape + (d,))
    increments = np.sqrt(np.finfo(np.float64).eps) * np.maximum(1.0, np.abs(y))
    for j in range(d):
        shifted = y.copy()
        shifted[..., j] += increments[..., j]
        # The increment actually represented in float64, not the intended one.
        delta = shifted[..., j] - y[..., j]
        jac[..., :, j] = (_evaluate(f, t, shifted) - fy) / delta[..., None]
    return jac


def _implicit_euler(f, t, y, h, jacobian):
    """Eq. B.153, ``y_{n+1} = y_n + h f(t_{n+1}, y_{n+1})``, by Newton-Raphson.

    The residual ``G(z) = z - y_n - h f(t_{n+1}, z)`` has Jacobian
    ``I - h J_f``; the explicit Euler step is the first guess.
    """
    t1 = t + h
    d = y.shape[-1]
    identity = np.eye(d)
    z = y + h * _evaluate(f, t, y)
    for _ in range(NEWTON_MAX_ITERATIONS):
        fz = _evaluate(f, t1, z)
        residual = z - y - h * fz
        if jacobian is None:
            jf = _finite_difference_jacobian(f, t1, z, fz)
        else:
            jf = np.asarray(jacobian(t1, z), dtype=np.float64)
            if jf.shape != z.shape + (d,):
                raise InvalidInputError(f"jacobian returned shape {jf.shape}, expected {z.shape + (d,)}")
        try:
            delta = solve(identity - h * jf, residual)
        except SingularMatrixError:
            raise _unstable("the Newton matrix I - h J of implicit Euler is singular", t, h) from None
        if not np.all(np.isfinite(delta)):
            raise _unstable("Newton-Raphson produced a non-finite update", t, h)
        z = z - delta
        if np.max(np.abs(delta), initial=0.0) <= NEWTON_TOLERANCE * max(1.0, np.max(np.abs(z), initial=0.0)):
            return z
    raise _unstable(f"Newton-Raphson did not converge in {NEWTON_MAX_ITERATIONS} iterations", t, h)


def _first_order_step(name, f, t, y, h, jacobian):
    if name == "euler":
        return y + h * _evaluate(f, t, y)
    if name == "midpoint":
        half = y + 0.5 * h * _evaluate(f, t, y)
        return y + h * _evaluate(f, t + 0.5 * h, half)
    if name == "heun":
        k1 = _evaluate(f, t, y)
        k2 = _evaluate(f, t + h, y + h * k1)
        return y + 0.5 * h * (k1 + k2)
    if name == "rk4":
        k1 = h * _evaluate(f, t, y)
        k2 = h * _evaluate(f, t + 0.5 * h, y + 0.5 * k1)
        k3 = h * _evaluate(f, t + 0.5 * h, y + 0.5 * k2)
        k4 = h * _evaluate(f, t + h, y + k3)
        return y + (k1 + 2.0 * (k2 + k3) + k4) / 6.0
    if name == "semi_implicit_euler_general":
        return y + h * _evaluate(f, t + h, y + h * _evaluate(f, t, y))
    if name == "implicit_euler":
        return _implicit_euler(f, t, y, h, jacobian)
    raise AssertionError(name)  # pragma: no cover - _method filters names


def _state(y0, name="y0"):
    y = as_float_array(y0, name)
    if y.ndim == 0 or y.shape[-1] == 0:
        raise InvalidInputError(f"{name} must be a state vector (or a batch of them), got shape {y.shape}")
    return y.copy()


def step(method: str, f: Callable[[float, np.ndarray], npt.ArrayLike], t: float, y: npt.ArrayLike, h: float,
         jacobian: Callable[[float, np.ndarray], npt.ArrayLike] | None = None) -> np.ndarray:
    """One step of size ``h`` of ``y' = f(t, y)`` from ``(t, y)``.

    Explicit Euler (Eq. B.150), midpoint (Eq. B.151 as corrected), Heun,
    Runge-Kutta 4 (Eq. B.152), implicit Euler (Eq. B.153) or the literal
    semi-implicit Euler of Eq. B.154.

    Parameters
    ----------
    method : str
        A name of :data:`FIRST_ORDER_METHODS`.
    f : callable
        ``f(t, y)`` returning the derivative, of the shape of ``y``; it must
        act on each member of a batch independently.
    t : float
        The time of ``y``.
    y : (..., d) array_like
        The state, or a batch of states.
    h : float
        The step, non-zero (negative steps go back in time).
    jacobian : callable, optional
        ``jacobian(t, y)`` -> ``(..., d, d)``, used by ``implicit_euler``
        only; without it a forward-difference Jacobian is formed.

    Returns
    -------
    (..., d) numpy.ndarray
        ``y(t + h)``.

    Raises
    ------
    InvalidInputError
        For an unknown or second-order-only method, a zero or non-finite
        step, or an ``f`` returning the wrong shape.
    UnstableIntegrationError
        When the new state is not finite or implicit Euler's Newton
        iteration fails.

    Examples
    --------
    >>> from animtools import dynamics
    >>> y1 = dynamics.step("rk4", lambda t, y: -y, 0.0, [1.0], 0.1)
    >>> round(float(y1[0]), 6), bool(abs(y1[0] - np.exp(-0.1)) < 1e-7)
    (0.904837, True)
    """
    info = _method(method, second_order=False)
    h = _check_step(h)
    y = _state(y, "y")
    with np.errstate(over="ignore", invalid="ignore"):
        y1 = _first_order_step(info.name, f, float(t), y, h, jacobian)
    if not np.all(np.isfinite(y1)):
        raise _unstable("the state is no longer finite", float(t) + h, h)
    return y1


def step_count(t0: float, t1: float, h: float) -> int:
    """Number of equal steps no longer than ``|h|`` that cover [t0, t1].

    A span that is a whole number of steps up to rounding (1.0 / 0.1) gains
    no sliver of a step.

    Parameters
    ----------
    t0, t1 : float
        The ends of the interval, finite, in either order.
    h : float
        The largest step, non-zero.

    Returns
    -------
    int
        ``ceil(|t1 - t0| / |h|)``, at least 1, or 0 for an empty interval.

    Raises
    ------
    InvalidInputError
        For a zero or non-finite step or a non-finite end.

    Examples
    --------
    >>> from animtools import dynamics
    >>> dynamics.step_count(0.0, 1.0, 0.1), dynamics.step_count(0.0, 1.0, 0.3), dynamics.step_count(1.0, 1.0, 0.1)
    (10, 4, 0)
    """
    span = float(t1) - float(t0)
    h = abs(_check_step(h))
    if not math.isfinite(span):
        raise InvalidInputError(f"t0 and t1 must be finite, got {describe(t0)}, {describe(t1)}")
    # A span that is a whole number of steps up to rounding (1.0 / 0.1)
    # must not gain a sliver of a step.
    return max(1, math.ceil(abs(span) / h * (1.0 - 1e-12))) if span else 0


def integrate(method: str, f: Callable[[float, np.ndarray], npt.ArrayLike], y0: npt.ArrayLike, t0: float,
              t1: float, h: float, jacobian: Callable[[float, np.ndarray], npt.ArrayLike] | None = None
              ) -> Trajectory:
    """Integrate ``y' = f(t, y)`` from ``y(t0) = y0`` to ``t1``.

    The interval is cut into N = :func:`step_count` ``(t0, t1, h)`` equal
    steps, so the last one lands exactly on ``t1`` (backwards when
    ``t1 < t0``), each taken as by :func:`step`.

    Parameters
    ----------
    method : str
        A name of :data:`FIRST_ORDER_METHODS`.
    f : callable
        ``f(t, y)`` returning the derivative, of the shape of ``y``.
    y0 : (..., d) array_like
        The start state, or a batch of them.
    t0, t1 : float
        Start and end times.
    h : float
        The largest step.
    jacobian : callable, optional
        ``jacobian(t, y)`` -> ``(..., d, d)`` for ``implicit_euler``.

    Returns
    -------
    Trajectory
        The start and all N steps.

    Raises
    ------
    InvalidInputError
        As :func:`step` does.
    UnstableIntegrationError
        When the state stops being finite.

    Examples
    --------
    Implicit Euler stays stable on a stiff decay that explicit Euler would
    blow up with this step:

    >>> from animtools import dynamics
    >>> trajectory = dynamics.integrate("implicit_euler", lambda t, y: -50.0 * y, [1.0], 0.0, 1.0, 0.1)
    >>> len(trajectory.t), round(float(trajectory.y[1, 0]), 6)
    (11, 0.166667)
    """
    info = _method(method, second_order=False)
    n = step_count(t0, t1, h)
    t0, t1 = float(t0), float(t1)
    y = _state(y0)
    times = np.linspace(t0, t1, n + 1)
    hs = (t1 - t0) / n if n else 0.0
    out = np.empty((n + 1,) + y.shape)
    out[0] = y
    with np.errstate(over="ignore", invalid="ignore"):
        for i in range(n):
            y = _first_order_step(info.name, f, times[i], y, hs, jacobian)
            if not np.all(np.isfinite(y)):
                raise _unstable("the state is no longer finite", times[i + 1], hs)
            out[i + 1] = y
    return Trajectory(times, out)


class SecondOrderIntegrator:
    """Steps ``x'' = a(t, x, v)`` with any method of :data:`METHODS`.

    After each :meth:`advance` the attributes ``t``, ``x`` and ``v`` hold the
    state with velocity and position at the same instant (Verlet and
    leapfrog reconstruct it, see below).

    * ``semi_implicit_euler``: ``v_{n+1} = v_n + h a(t_n, x_n, v_n)``, then
      ``x_{n+1} = x_n + h v_{n+1}`` -- Eq. B.154's Euler-predicted value used
      for the position update, which makes the map symplectic.
    * ``verlet``: Eq. B.156, ``x_{i+1} = 2 x_i - x_{i-1} + a_i h^2``, started
      by ``x_1 = x_0 + v_0 h + a_0 h^2 / 2``.  Velocity, needed only for
      velocity-dependent forces and energy, is ``(x_{i+1} - x_i)/h + a_i h/2``,
      accurate to O(h^2).
    * ``leapfrog``: Eq. B.157 as corrected, ``v_{i+1/2} = v_{i-1/2} + a_i h``
      and ``x_{i+1} = x_i + v_{i+1/2} h``, written as half kicks around each
      drift so that runs can start and stop on synchronised velocities
      (consecutive half kicks add up to the full kick of B.157).  It is
      time-reversible when ``a`` does not depend on ``v``; otherwise the
      velocity at the end of the drift is predicted with the previous
      acceleration, which keeps second order.
    * first-order methods act on the packed state ``y = (x, v)``;
      ``accel_jacobian(t, x, v) -> (da/dx, da/dv)``, each ``(..., m, m)``,
      serves implicit Euler.

    :meth:`set_state` replaces ``x`` and ``v`` between steps (a collision
    response, say) and restarts the multistep history of Verlet.

    Parameters
    ----------
    method : str
        A name of :data:`SECOND_ORDER_METHODS`.
    accel : callable
        ``accel(t, x, v)`` returning the acceleration, of the shape of ``x``.
    t0 : float
        The start time.
    x0, v0 : (..., m) array_like
        Start position and velocity, of the same shape.
    h : float
        The step, non-zero.
    accel_jacobian : callable, optional
        ``accel_jacobian(t, x, v)`` -> ``(da/dx, da/dv)``, each
        ``(..., m, m)``, for ``implicit_euler``.

    Raises
    ------
    InvalidInputError
        For an unknown method, a zero step or mismatched shapes.

    Examples
    --------
    A unit spring, ``x'' = -x``, over an eighth of its period with leapfrog:

    >>> from animtools import dynamics
    >>> spring = dynamics.SecondOrderIntegrator("leapfrog", lambda t, x, v: -x, 0.0, [1.0], [0.0], np.pi / 200)
    >>> spring = spring.advance(50)
    >>> round(spring.t, 6), round(float(spring.x[0]), 4), round(float(spring.v[0]), 4)
    (0.785398, 0.7071, -0.7071)
    """

    def __init__(self, method: str, accel: Callable[[float, np.ndarray, np.ndarray], npt.ArrayLike], t0: float,
                 x0: npt.ArrayLike, v0: npt.ArrayLike, h: float,
                 accel_jacobian: Callable[[float, np.ndarray, np.ndarray],
                                          tuple[npt.ArrayLike, npt.ArrayLike]] | None = None) -> None:
        self.info = _method(method, second_order=True)
        self.h = _check_step(h)
        self.accel = accel
        self.accel_jacobian = accel_jacobian
        self.t0 = float(t0)
        self.steps = 0
        x = _state(x0, "x0")
        v = _state(v0, "v0")
        if x.shape != v.shape:
            raise InvalidInputError(f"x0 and v0 must have the same shape, got {x.shape} and {v.shape}")
        self.x, self.v = x, v
        self._previous_x = None
        self._cached_a = None

    @property
    def t(self) -> float:
        """The time of the current state, ``t0 + steps * h``."""
        return self.t0 + self.steps * self.h

    def set_state(self, x: npt.ArrayLike, v: npt.ArrayLike) -> None:
        """Replace position and velocity at the current time.

        Parameters
        ----------
        x, v : (..., m) array_like
            The new state, of the shapes of the current one.

        Raises
        ------
        InvalidInputError
            If a shape differs.
        """
        x = as_float_array(x, "x")
        v = as_float_array(v, "v")
        if x.shape != self.x.shape or v.shape != self.v.shape:
            raise InvalidInputError(f"x and v must keep the shape {self.x.shape}")
        self.x, self.v = x.copy(), v.copy()
        self._previous_x = None
        self._cached_a = None

    def _a_xv(self, t, x, v):
        try:
            value = np.asarray(self.accel(t, x, v), dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"accel must return numbers: {exc}") from None
        if value.shape != x.shape:
            raise InvalidInputError(f"accel returned shape {value.shape}, expected {x.shape}")
        return value

    def _packed_f(self, t, y):
        m = y.shape[-1] // 2
        return np.concatenate((y[..., m:], self._a_xv(t, y[..., :m], y[..., m:])), axis=-1)

    def _packed_jacobian(self, t, y):
        m = y.shape[-1] // 2
        dadx, dadv = (np.asarray(j, dtype=np.float64) for j in self.accel_jacobian(t, y[..., :m], y[..., m:]))
        top = np.concatenate((np.zeros(y.shape[:-1] + (m, m)), np.broadcast_to(np.eye(m), y.shape[:-1] + (m, m))),
                             axis=-1)
        bottom = np.concatenate((np.broadcast_to(dadx, y.shape[:-1] + (m, m)),
                                 np.broadcast_to(dadv, y.shape[:-1] + (m, m))), axis=-1)
        return np.concatenate((top, bottom), axis=-2)

    def _step(self):
        h, t, x, v = self.h, self.t, self.x, self.v
        name = self.info.name
        if name == "semi_implicit_euler":
            v1 = v + h * self._a_xv(t, x, v)
            x1 = x + h * v1
        elif name == "verlet":
            a = self._a_xv(t, x, v)
            if self._previous_x is None:
                x1 = x + h * v + (0.5 * h * h) * a
            else:
                x1 = 2.0 * x - self._previous_x + (h * h) * a
            v1 = (x1 - x) / h + (0.5 * h) * a
            self._previous_x = x
        elif name == "leapfrog":
            a = self._cached_a if self._cached_a is not None else self._a_xv(t, x, v)
            v_half = v + (0.5 * h) * a
            x1 = x + h * v_half
            a1 = self._a_xv(t + h, x1, v_half + (0.5 * h) * a)
            v1 = v_half + (0.5 * h) * a1
            self._cached_a = a1
        else:
            jac = self._packed_jacobian if self.accel_jacobian is not None else None
            y1 = _first_order_step(name, self._packed_f, t, np.concatenate((x, v), axis=-1), h, jac)
            m = x.shape[-1]
            x1, v1 = y1[..., :m], y1[..., m:]
        self.x, self.v = x1, v1
        self.steps += 1

    def advance(self, steps: int = 1) -> "SecondOrderIntegrator":
        """Take ``steps`` steps.

        Parameters
        ----------
        steps : int, optional
            How many, non-negative.

        Returns
        -------
        SecondOrderIntegrator
            ``self``, advanced.

        Raises
        ------
        UnstableIntegrationError
            When the state stops being finite.
        """
        if int(steps) != steps or steps < 0:
            raise InvalidInputError(f"steps must be a non-negative integer, got {describe(steps)}")
        with np.errstate(over="ignore", invalid="ignore"):
            for _ in range(int(steps)):
                self._step()
                if not (np.all(np.isfinite(self.x)) and np.all(np.isfinite(self.v))):
                    raise _unstable("the state is no longer finite", self.t, self.h)
        return self


def integrate_second_order(method: str, accel: Callable[[float, np.ndarray, np.ndarray], npt.ArrayLike],
                           x0: npt.ArrayLike, v0: npt.ArrayLike, t0: float, t1: float, h: float,
                           accel_jacobian: Callable[[float, np.ndarray, np.ndarray],
                                                    tuple[npt.ArrayLike, npt.ArrayLike]] | None = None
                           ) -> SecondOrderTrajectory:
    """Integrate ``x'' = accel(t, x, v)`` from ``(x0, v0)`` at ``t0`` to ``t1``.

    Steps as in :func:`integrate` (N equal steps landing on ``t1``), each
    taken by a :class:`SecondOrderIntegrator`.

    Parameters
    ----------
    method : str
        A name of :data:`SECOND_ORDER_METHODS`.
    accel : callable
        ``accel(t, x, v)`` returning the acceleration, of the shape of ``x``.
    x0, v0 : (..., m) array_like
        Start position and velocity.
    t0, t1 : float
        Start and end times.
    h : float
        The largest step.
    accel_jacobian : callable, optional
        ``accel_jacobian(t, x, v)`` -> ``(da/dx, da/dv)`` for
        ``implicit_euler``.

    Returns
    -------
    SecondOrderTrajectory
        The start and every step, with synchronised velocities.

    Raises
    ------
    InvalidInputError
        As :class:`SecondOrderIntegrator` does.
    UnstableIntegrationError
        When the state stops being finite.

    Examples
    --------
    Verlet (Eq. B.156) is exact for constant gravity:

    >>> from animtools import dynamics
    >>> trajectory = dynamics.integrate_second_order(
    ...     "verlet", lambda t, x, v: np.array([0.0, -9.8]), [0.0, 0.0], [3.0, 9.8], 0.0, 1.0, 0.1)
    >>> np.round(trajectory.x[-1], 6).tolist(), np.round(trajectory.v[-1], 6).tolist()
    ([3.0, 4.9], [3.0, 0.0])
    """
    n = step_count(t0, t1, h)
    hs = (float(t1) - float(t0)) / n if n else _check_step(h)
    integrator = SecondOrderIntegrator(method, accel, t0, x0, v0, hs, accel_jacobian)
    xs = np.empty((n + 1,) + integrator.x.shape)
    vs = np.empty_like(xs)
    xs[0], vs[0] = integrator.x, integrator.v
    for i in range(n):
        integrator.advance(1)
        xs[i + 1], vs[i + 1] = integrator.x, integrator.v
    return SecondOrderTrajectory(np.linspace(float(t0), float(t1), n + 1), xs, vs)
