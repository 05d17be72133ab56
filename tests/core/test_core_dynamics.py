"""Point-mass simulation for the Blender bake: free fall, bouncing with
restitution, friction, spring-damper against the closed forms of B.7, energy
reporting, instability detection and bad input."""

import numpy as np
import pytest

from animtools import dynamics
from animtools.dynamics import _point_masses
from animtools.errors import InvalidInputError, UnstableIntegrationError

G = dynamics.STANDARD_GRAVITY
GRAVITY = (0.0, 0.0, -G)


@pytest.mark.parametrize("method", dynamics.SECOND_ORDER_METHODS)
def test_free_fall_matches_projectile(method):
    p0 = np.array([[0.0, 0.0, 5.0], [1.0, 2.0, 3.0]])
    v0 = np.array([[1.0, 0.0, 2.0], [0.0, -1.0, 0.0]])
    result = dynamics.simulate_point_masses(p0, v0, [1.0, 3.0], frame_count=25, fps=24, substeps=8, method=method)
    assert result.positions.shape == (25, 2, 3) and result.step == pytest.approx(1 / 192)
    p, v = dynamics.projectile(result.times[:, None], p0, v0)
    error = np.max(np.abs(result.positions - p))
    if dynamics.METHODS[method].order >= 2:
        assert error < 1e-10
        assert abs(result.relative_energy_drift) < 1e-10
    else:
        # First order: the error is g h t / 2 at most.
        assert 1e-4 < error <= G * result.step * 1.0 / 2 * 1.01


@pytest.mark.parametrize("method, tolerance", [("leapfrog", 1e-9), ("rk4", 1e-9), ("verlet", 1e-8),
                                               ("semi_implicit_euler", 1e-2)])
@pytest.mark.parametrize("e", [0.5, 0.8])
def test_bounce_height_ratio_is_e_squared(method, tolerance, e):
    result = dynamics.simulate_point_masses([[0.0, 0.0, 1.5]], frame_count=150, fps=100, substeps=10, method=method,
                                            ground_height=0.5, restitution=e)
    z, vz = result.positions[:, 0, 2], result.velocities[:, 0, 2]
    first = np.argmax(vz > 0)
    assert first > 0
    # Apex of the first rebound from the energy in flight: z + vz^2 / 2g.
    apex = z[first] + vz[first] ** 2 / (2 * G) - 0.5
    assert apex / 1.0 == pytest.approx(e * e, rel=tolerance)
    assert np.all(z >= 0.5)


def test_resting_object_stays_on_the_ground():
    result = dynamics.simulate_point_masses([[0.0, 0.0, 0.2]], frame_count=200, fps=50, ground_height=0.0,
                                            restitution=0.5)
    np.testing.assert_allclose(result.positions[-20:, 0, 2], 0.0, atol=1e-6)
    np.testing.assert_allclose(result.velocities[-20:, 0, 2], 0.0, atol=1e-6)


@pytest.mark.parametrize("method", ["semi_implicit_euler", "leapfrog", "rk4", "implicit_euler"])
def test_friction_stops_sliding_as_closed_form(method):
    mu, speed = 0.4, 3.0
    result = dynamics.simulate_point_masses([[0.0, 0.0, 0.0]], [[speed, 0.0, 0.0]], 2.0, frame_count=60, fps=60,
                                            substeps=20, method=method, ground_height=0.0, friction=mu,
                                            restitution=0.7)
    # Kinetic friction mu m g (Eq. B.115): v = v0 - mu g t, stop at v0^2 / (2 mu g).
    stop_time = speed / (mu * G)
    moving = result.times < stop_time - 0.05
    np.testing.assert_allclose(result.velocities[moving, 0, 0], speed - mu * G * result.times[moving], atol=1e-9)
    stopped = result.times > stop_time + 0.02
    assert np.all(result.velocities[stopped, 0, :2] == 0.0)
    assert result.positions[-1, 0, 0] == pytest.approx(speed ** 2 / (2 * mu * G), rel=5e-3)
    np.testing.assert_allclose(result.positions[:, 0, 2], 0.0, atol=1e-12)


def test_static_friction_holds_against_a_weak_spring():
    # Spring pull k d = 1 N < mu m g = 4.9 N: the object never moves.
    result = dynamics.simulate_point_masses([[0.0, 0.0, 0.0]], masses=1.0, rest_positions=[[0.1, 0.0, 0.0]],
                                            stiffness=10.0, frame_count=48, ground_height=0.0, friction=0.5)
    np.testing.assert_allclose(result.positions[:, 0, :2], 0.0, atol=1e-12)


@pytest.mark.parametrize("method, atol", [("rk4", 1e-8), ("leapfrog", 2e-4), ("verlet", 2e-4), ("midpoint", 2e-4),
                                          ("implicit_euler", 2e-2), ("semi_implicit_euler", 2e-2)])
@pytest.mark.parametrize("damping", [0.8, 8.0, 20.0], ids=["under", "critical", "over"])
def test_spring_damper_matches_damped_oscillator(method, atol, damping):
    m, k = 2.0, 8.0  # critical damping at k_d = 2 sqrt(k m) = 8
    rest = np.array([[0.0, 0.0, 2.0]])
    start = np.array([[0.3, 0.0, 2.0]])
    result = dynamics.simulate_point_masses(start, [[0.0, 0.5, 0.0]], m, rest, frame_count=48, fps=24, substeps=20,
                                            method=method, stiffness=k, damping=damping / 2, drag=damping / 2)
    t = result.times
    # Gravity moves the equilibrium down by m g / k.
    sag = m * G / k
    x, _ = dynamics.damped_oscillator(t, 0.3, 0.0, k, damping, m)
    y, _ = dynamics.damped_oscillator(t, 0.0, 0.5, k, damping, m)
    z, _ = dynamics.damped_oscillator(t, sag, 0.0, k, damping, m)
    expected = np.stack((x, y, 2.0 - sag + z), axis=-1)
    np.testing.assert_allclose(result.positions[:, 0], expected, atol=atol)
    # Damping only takes energy out.
    assert np.all(np.diff(result.energy) <= 1e-12)


def test_symplectic_energy_drift_small_euler_large():
    kwargs = dict(masses=1.0, rest_positions=[[0.0, 0.0, 0.0]], stiffness=40.0, gravity=(0, 0, 0), frame_count=240,
                  fps=24, substeps=4)
    leap = dynamics.simulate_point_masses([[1.0, 0.0, 0.0]], method="leapfrog", **kwargs)
    assert abs(leap.relative_energy_drift) < 0.01
    np.testing.assert_allclose(leap.energy[0], 20.0)
    euler = dynamics.simulate_point_masses([[1.0, 0.0, 0.0]], method="euler", energy_tolerance=1e9, **kwargs)
    assert euler.relative_energy_drift > 0.5


def test_stiff_spring_with_huge_step_is_reported():
    kwargs = dict(masses=1.0, rest_positions=[[0.0, 0.0, 0.0]], stiffness=1e6, frame_count=48, fps=24, substeps=1)
    for method in ("semi_implicit_euler", "leapfrog", "rk4", "euler"):
        with pytest.raises(UnstableIntegrationError, match="substeps") as info:
            dynamics.simulate_point_masses([[0.1, 0.0, 0.0]], method=method, **kwargs)
        assert info.value.step == pytest.approx(1 / 24)
    # Implicit Euler damps the same run instead.
    calm = dynamics.simulate_point_masses([[0.1, 0.0, 0.0]], method="implicit_euler", **kwargs)
    assert np.all(np.isfinite(calm.positions)) and calm.energy[-1] < calm.energy[0]
    # With enough substeps the symplectic method is fine: omega h = 1000 / 24 / 40 ~ 1.04 < 2.
    fine = dynamics.simulate_point_masses([[0.1, 0.0, 0.0]], method="leapfrog", **{**kwargs, "substeps": 40})
    assert abs(fine.relative_energy_drift) < 0.5


def test_objects_are_independent_and_step_rounds_to_whole_substeps():
    p = np.array([[0.0, 0.0, 1.0], [2.0, 0.0, 3.0], [0.0, 1.0, 0.5]])
    v = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 4.0], [0.0, -2.0, 1.0]])
    kwargs = dict(rest_positions=p + 0.2, stiffness=[5.0, 0.0, 30.0], drag=[0.1, 0.5, 0.0], ground_height=0.0,
                  friction=0.3, restitution=0.6, frame_count=30, fps=30, step=0.01)
    together = dynamics.simulate_point_masses(p, v, [1.0, 2.0, 0.5], **kwargs)
    assert together.substeps == 4 and together.step == pytest.approx(1 / 120)
    for i, mass in enumerate([1.0, 2.0, 0.5]):
        alone = dynamics.simulate_point_masses(p[i:i + 1], v[i:i + 1], mass,
                                               **{**kwargs, "rest_positions": p[i:i + 1] + 0.2,
                                                  "stiffness": kwargs["stiffness"][i], "drag": kwargs["drag"][i]})
        np.testing.assert_allclose(together.positions[:, i], alone.positions[:, 0], rtol=1e-13, atol=1e-13)


def test_bad_input():
    p = [[0.0, 0.0, 1.0]]
    with pytest.raises(InvalidInputError, match="masses must be above 0"):
        dynamics.simulate_point_masses(p, masses=0.0, frame_count=2)
    with pytest.raises(InvalidInputError, match="object 1 has -1"):
        dynamics.simulate_point_masses(p * 2, masses=[1.0, -1.0], frame_count=2)
    with pytest.raises(InvalidInputError, match="one per object"):
        dynamics.simulate_point_masses(p * 2, masses=[1.0, 1.0, 1.0], frame_count=2)
    with pytest.raises(InvalidInputError, match="NaN"):
        dynamics.simulate_point_masses([[np.nan, 0, 0]], frame_count=2)
    with pytest.raises(InvalidInputError, match="restitution"):
        dynamics.simulate_point_masses(p, frame_count=2, ground_height=0.0, restitution=1.2)
    with pytest.raises(InvalidInputError, match="either"):
        dynamics.simulate_point_masses(p, frame_count=2, substeps=2, step=0.01)
    with pytest.raises(InvalidInputError, match="unknown"):
        dynamics.simulate_point_masses(p, frame_count=2, method="rk45")
    with pytest.raises(InvalidInputError, match="frame_count"):
        dynamics.simulate_point_masses(p, frame_count=0)
    with pytest.raises(InvalidInputError, match="shape"):
        dynamics.simulate_point_masses(p, velocities=[[0, 0, 0], [0, 0, 0]], frame_count=2)
    with pytest.raises(InvalidInputError, match="stiffness"):
        dynamics.simulate_point_masses(p, frame_count=2, stiffness=-1.0)


def test_a_run_beyond_the_step_limits_is_refused_before_it_starts():
    # 250 frames at 100,000 substeps took over six minutes; now it is refused at once.
    with pytest.raises(InvalidInputError, match=r"249 frames x 100000 substeps is 24,900,000 integration steps.*"
                                                r"at most 4,016 substeps"):
        dynamics.simulate_point_masses([[0.0, 0.0, 1.0]], frame_count=250, substeps=100_000)
    many = np.zeros((_point_masses.MAX_OBJECT_STEPS // 1000 + 1, 3))
    with pytest.raises(InvalidInputError, match="object-steps"):
        dynamics.simulate_point_masses(many, frame_count=11, substeps=100)
    # At the limit itself the run goes ahead (2 frames: one frame of MAX_STEPS substeps is allowed).
    _point_masses._check_work(2, _point_masses.MAX_STEPS, 1)


def test_progress_counts_every_step_and_may_stop_the_run():
    calls = []
    result = dynamics.simulate_point_masses([[0.0, 0.0, 1.0]], frame_count=4, substeps=5000,
                                            progress=lambda done, total: calls.append((done, total)))
    assert result.positions.shape == (4, 1, 3)
    done = [d for d, _ in calls]
    assert all(total == 15000 for _, total in calls)
    assert done == sorted(done) and done[-1] == 15000
    assert {5000, 10000, 4096, 9096} <= set(done)     # every frame, and within a long one

    class Stop(Exception):
        pass

    def stop(done, total):
        if done >= 4096:
            raise Stop

    with pytest.raises(Stop):
        dynamics.simulate_point_masses([[0.0, 0.0, 1.0]], frame_count=4, substeps=5000, progress=stop)
