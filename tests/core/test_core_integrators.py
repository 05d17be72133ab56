"""Integrators of B.8.2-B.8.3: observed orders of convergence against closed
forms (B.7.1, B.7.10, B.7.16-B.7.17), energy behaviour of symplectic versus
non-symplectic methods, leapfrog's time reversibility, implicit Euler on a
stiff problem, and bad input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animtools import dynamics
from animtools.errors import AnimToolsError, InvalidInputError, UnstableIntegrationError

FIRST = dynamics.FIRST_ORDER_METHODS
ALL = dynamics.SECOND_ORDER_METHODS
STEPS = (20, 40, 80, 160, 320)


def observed_order(errors, steps=STEPS):
    """Least-squares slope of log(error) against log(h)."""
    hs = 1.0 / np.asarray(steps, dtype=float)
    return np.polyfit(np.log(hs), np.log(errors), 1)[0]


def oscillator(t, y):
    return np.stack((y[..., 1], -4.0 * y[..., 0]), axis=-1)


def test_registry_orders_and_flags():
    expected = {"euler": (1, False), "midpoint": (2, False), "heun": (2, False), "rk4": (4, False),
                "implicit_euler": (1, False), "semi_implicit_euler_general": (1, False),
                "semi_implicit_euler": (1, True), "verlet": (2, True), "leapfrog": (2, True)}
    assert {name: (info.order, info.symplectic) for name, info in dynamics.METHODS.items()} == expected
    assert set(dynamics.FIRST_ORDER_METHODS) == set(expected) - {"semi_implicit_euler", "verlet", "leapfrog"}


@pytest.mark.parametrize("method", FIRST)
def test_order_first_order_harmonic_oscillator(method):
    # x'' = -4 x, x(0) = 1, x'(0) = 0: x = cos 2t (B.7.16), on [0, 1].
    errors = []
    for n in STEPS:
        y = dynamics.integrate(method, oscillator, [1.0, 0.0], 0.0, 1.0, 1.0 / n).y[-1]
        errors.append(np.hypot(y[0] - np.cos(2.0), y[1] + 2.0 * np.sin(2.0)))
    assert abs(observed_order(errors) - dynamics.METHODS[method].order) < 0.3


@pytest.mark.parametrize("method", ALL)
def test_order_second_order_damped_oscillator(method):
    # m x'' = -k x - k_d x' (Eq. B.135), under-damped; the velocity-dependent
    # force checks that Verlet and leapfrog keep second order with damping.
    k, c, m = 9.0, 1.2, 1.5
    def accel(t, x, v):
        return (-k * x - c * v) / m
    x_exact, v_exact = dynamics.damped_oscillator(1.0, 0.7, -0.4, k, c, m)
    errors = []
    for n in STEPS:
        tr = dynamics.integrate_second_order(method, accel, [0.7], [-0.4], 0.0, 1.0, 1.0 / n)
        errors.append(np.hypot(tr.x[-1, 0] - x_exact, tr.v[-1, 0] - v_exact))
    assert abs(observed_order(errors) - dynamics.METHODS[method].order) < 0.3


@pytest.mark.parametrize("method", ALL)
def test_order_overdamped_oscillator_positions(method):
    k, c, m = 2.0, 5.0, 1.0
    assert dynamics.damping_regime(k, c, m) == "overdamped"
    times = np.linspace(0.0, 2.0, 5)
    x_exact, _ = dynamics.damped_oscillator(times, 1.0, 1.0, k, c, m)
    errors = []
    for n in STEPS:
        tr = dynamics.integrate_second_order(method, lambda t, x, v: (-k * x - c * v) / m,
                                                [1.0], [1.0], 0.0, 2.0, 1.0 / n)
        errors.append(np.max(np.abs(tr.x[:: n // 2, 0] - x_exact)))
    assert abs(observed_order(errors) - dynamics.METHODS[method].order) < 0.3


@pytest.mark.parametrize("method", FIRST)
def test_order_stokes_fall(method):
    # m dv/dt = m g - K n v (Eq. B.120) for the velocity, as a 3-vector.
    mass, drag, g = 0.2, 0.9, np.array([0.0, 0.0, -9.81])
    v0 = np.array([1.0, 0.0, 2.0])
    _, v_exact = dynamics.stokes_fall(1.0, mass, drag, velocity0=v0, gravity=g)
    errors = []
    for n in STEPS:
        v = dynamics.integrate(method, lambda t, v: g - drag / mass * v, v0, 0.0, 1.0, 1.0 / n).y[-1]
        errors.append(np.linalg.norm(v - v_exact))
    assert abs(observed_order(errors) - dynamics.METHODS[method].order) < 0.3


@pytest.mark.parametrize("method", ALL)
def test_projectile_under_gravity(method):
    # Constant acceleration (B.7.1): second-order methods are exact, the
    # first-order ones err by a multiple of h that halves with h.
    g = np.array([0.0, 0.0, -9.81])
    p0, v0 = np.array([0.0, 1.0, 2.0]), np.array([3.0, 0.0, 4.0])
    p_exact, v_exact = dynamics.projectile(1.0, p0, v0, g)
    errors = []
    for n in (10, 20, 40):
        tr = dynamics.integrate_second_order(method, lambda t, x, v: np.broadcast_to(g, x.shape), p0, v0,
                                                0.0, 1.0, 1.0 / n)
        errors.append(np.linalg.norm(tr.x[-1] - p_exact) + np.linalg.norm(tr.v[-1] - v_exact))
    if dynamics.METHODS[method].order >= 2:
        assert max(errors) < 1e-12
    else:
        assert errors[0] > 1e-3
        np.testing.assert_allclose(errors[0] / errors[1], 2.0, rtol=0.05)
        np.testing.assert_allclose(errors[1] / errors[2], 2.0, rtol=0.05)


def test_nonlinear_implicit_euler_and_rk4():
    # y' = -y^2, y(0) = 1: y = 1 / (1 + t); Newton on a nonlinear residual.
    for method, order in (("implicit_euler", 1), ("rk4", 4), ("midpoint", 2)):
        errors = [abs(dynamics.integrate(method, lambda t, y: -y * y, [1.0], 0.0, 1.0, 1.0 / n).y[-1, 0] - 0.5)
                  for n in STEPS]
        assert abs(observed_order(errors) - order) < 0.3


def harmonic_energy(x, v):
    return 0.5 * (v[..., 0] ** 2 + x[..., 0] ** 2)


@pytest.mark.parametrize("method", ["semi_implicit_euler", "verlet", "leapfrog"])
def test_symplectic_energy_bounded_over_ten_thousand_steps(method):
    h, n = 0.05, 10_000
    tr = dynamics.integrate_second_order(method, lambda t, x, v: -x, [1.0], [0.0], 0.0, n * h, h)
    error = np.abs(harmonic_energy(tr.x, tr.v) - 0.5) / 0.5
    # Bounded by O(h) (symplectic Euler) or O(h^2), with no secular growth:
    # the last thousand steps are no worse than the first thousand.
    assert error.max() < 0.06
    assert error[-1000:].max() < 1.05 * error[:1000].max() + 1e-12


def test_non_symplectic_energy_drifts():
    h, n = 0.05, 10_000
    accel = lambda t, x, v: -x  # noqa: E731
    euler = dynamics.integrate_second_order("euler", accel, [1.0], [0.0], 0.0, n * h, h)
    energy = harmonic_energy(euler.x, euler.v)
    # Explicit Euler multiplies the energy by exactly 1 + h^2 per step.
    np.testing.assert_allclose(energy[1:] / energy[:-1], 1.0 + h * h, rtol=1e-12)
    assert energy[-1] / energy[0] > 1e10
    # RK4 is accurate but dissipative: its energy falls monotonically.
    rk4 = dynamics.integrate_second_order("rk4", accel, [1.0], [0.0], 0.0, n * h, h)
    rk4_energy = harmonic_energy(rk4.x, rk4.v)
    assert np.all(np.diff(rk4_energy) < 0)
    # Heun and midpoint (RK2) gain energy, slowly.
    mid = dynamics.integrate_second_order("midpoint", accel, [1.0], [0.0], 0.0, n * h, h)
    assert harmonic_energy(mid.x, mid.v)[-1] > 0.5 * 1.001


@pytest.mark.parametrize("accel", [lambda t, x, v: -x, lambda t, x, v: -np.sin(x)], ids=["harmonic", "pendulum"])
def test_leapfrog_time_reversible(accel):
    x0, v0 = np.array([1.2, -0.3]), np.array([0.1, 0.8])
    forward = dynamics.SecondOrderIntegrator("leapfrog", accel, 0.0, x0, v0, 0.01).advance(1000)
    assert np.max(np.abs(forward.x - x0)) > 0.1
    back = dynamics.SecondOrderIntegrator("leapfrog", accel, 0.0, forward.x, -forward.v, 0.01).advance(1000)
    np.testing.assert_allclose(back.x, x0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(back.v, -v0, rtol=0, atol=1e-12)


def test_explicit_euler_is_not_reversible():
    accel = lambda t, x, v: -x  # noqa: E731
    forward = dynamics.SecondOrderIntegrator("euler", accel, 0.0, [1.0], [0.0], 0.01).advance(1000)
    back = dynamics.SecondOrderIntegrator("euler", accel, 0.0, forward.x, -forward.v, 0.01).advance(1000)
    assert abs(back.x[0] - 1.0) > 1e-3


def test_verlet_positions_follow_b156_recurrence():
    h, n = 0.02, 200
    accel = lambda t, x, v: -np.sin(x)  # noqa: E731
    tr = dynamics.integrate_second_order("verlet", accel, [1.0], [0.5], 0.0, n * h, h)
    x = [1.0, 1.0 + 0.5 * h + 0.5 * h * h * -np.sin(1.0)]
    for i in range(1, n):
        x.append(2 * x[i] - x[i - 1] - np.sin(x[i]) * h * h)
    np.testing.assert_allclose(tr.x[:, 0], x, rtol=0, atol=1e-13)


def test_implicit_euler_stable_on_stiff_problem_where_explicit_blows_up():
    stiff = lambda t, y: -1000.0 * (y - np.cos(t))  # noqa: E731
    tr = dynamics.integrate("implicit_euler", stiff, [0.0], 0.0, 5.0, 0.1)
    np.testing.assert_allclose(tr.y[-1, 0], np.cos(5.0), atol=0.01)
    with pytest.raises(UnstableIntegrationError, match="smaller step") as info:
        dynamics.integrate("euler", stiff, [0.0], 0.0, 200.0, 0.1)
    assert info.value.step == pytest.approx(0.1)
    assert isinstance(info.value, ArithmeticError) and isinstance(info.value, AnimToolsError)


def test_implicit_euler_user_jacobian_matches_finite_differences():
    f = lambda t, y: np.stack((y[..., 1], -np.sin(y[..., 0]) - 0.3 * y[..., 1]), axis=-1)  # noqa: E731
    def jac(t, y):
        out = np.zeros(y.shape + (2,))
        out[..., 0, 1] = 1.0
        out[..., 1, 0] = -np.cos(y[..., 0])
        out[..., 1, 1] = -0.3
        return out
    y0 = np.array([[1.0, 0.0], [2.5, -1.0], [0.1, 3.0]])
    a = dynamics.integrate("implicit_euler", f, y0, 0.0, 2.0, 0.1).y[-1]
    b = dynamics.integrate("implicit_euler", f, y0, 0.0, 2.0, 0.1, jacobian=jac).y[-1]
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-11)
    # Each member of the batch is the same as integrating it alone.
    for i in range(3):
        alone = dynamics.integrate("implicit_euler", f, y0[i], 0.0, 2.0, 0.1).y[-1]
        np.testing.assert_allclose(a[i], alone, rtol=0, atol=1e-11)


@pytest.mark.parametrize("method", FIRST)
def test_batch_matches_single(method):
    y0 = np.array([[1.0, 0.0], [0.0, 2.0], [-0.5, 0.5]])
    batch = dynamics.integrate(method, oscillator, y0, 0.0, 1.0, 0.05).y[-1]
    for i in range(3):
        single = dynamics.integrate(method, oscillator, y0[i], 0.0, 1.0, 0.05).y[-1]
        np.testing.assert_allclose(batch[i], single, rtol=1e-13, atol=1e-14)


def test_step_agrees_with_integrate_and_lands_on_t1():
    tr = dynamics.integrate("rk4", oscillator, [1.0, 0.0], 0.0, 1.0, 0.1)
    assert tr.t.shape == (11,) and tr.t[-1] == 1.0
    y = np.array([1.0, 0.0])
    for i in range(10):
        y = dynamics.step("rk4", oscillator, tr.t[i], y, 0.1)
    np.testing.assert_allclose(y, tr.y[-1], rtol=1e-14)
    assert dynamics.step_count(0.0, 1.0, 0.3) == 4
    back = dynamics.integrate("rk4", oscillator, tr.y[-1], 1.0, 0.0, 0.1).y[-1]
    np.testing.assert_allclose(back, [1.0, 0.0], atol=1e-5)


@settings(deadline=None, max_examples=50)
@given(st.floats(-3.0, 3.0), st.floats(0.01, 0.5))
def test_rk4_step_is_fourth_order_taylor_polynomial(lam, h):
    # For y' = lam y one RK4 step multiplies by sum_{k<=4} (lam h)^k / k!.
    z = lam * h
    expected = sum(z ** k / math.factorial(k) for k in range(5))
    got = dynamics.step("rk4", lambda t, y: lam * y, 0.0, [1.0], h)[0]
    assert got == pytest.approx(expected, rel=1e-13, abs=1e-15)


@settings(deadline=None, max_examples=50)
@given(st.floats(0.01, 1.9))
def test_leapfrog_conserves_modified_energy(omega_h):
    # Leapfrog exactly conserves H~ = v^2/2 + x^2/2 - h^2 x^2 / 8 ... for
    # x'' = -x the quantity v^2 + (1 - h^2/4) x^2 is invariant.
    h = omega_h
    integ = dynamics.SecondOrderIntegrator("leapfrog", lambda t, x, v: -x, 0.0, [1.0], [0.3], h).advance(200)
    start = 0.3 ** 2 + (1 - h * h / 4) * 1.0
    end = integ.v[0] ** 2 + (1 - h * h / 4) * integ.x[0] ** 2
    assert end == pytest.approx(start, rel=1e-10)


def test_bad_input():
    with pytest.raises(InvalidInputError, match="unknown"):
        dynamics.integrate("rk5", oscillator, [1.0, 0.0], 0, 1, 0.1)
    with pytest.raises(InvalidInputError, match="positions and velocities"):
        dynamics.integrate("verlet", oscillator, [1.0, 0.0], 0, 1, 0.1)
    with pytest.raises(InvalidInputError, match="step size"):
        dynamics.step("euler", oscillator, 0, [1.0, 0.0], 0.0)
    with pytest.raises(InvalidInputError, match="NaN"):
        dynamics.step("euler", oscillator, 0, [np.nan, 0.0], 0.1)
    with pytest.raises(InvalidInputError, match="shape"):
        dynamics.step("euler", lambda t, y: y[:1], 0, [1.0, 0.0], 0.1)
    with pytest.raises(InvalidInputError, match="same shape"):
        dynamics.SecondOrderIntegrator("leapfrog", lambda t, x, v: -x, 0, [1.0, 2.0], [0.0], 0.1)
