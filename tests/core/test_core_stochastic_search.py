"""Random-restart compass search and differential evolution (B.9) on
non-smooth objectives with known optima, reproducibility with a seed, and
bound handling."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animtools.errors import InvalidInputError
from animtools.optimize import differential_evolution, random_restart_search

CENTRE = np.array([1.3, -2.2, 0.7, 3.1, -0.4])
LOWER, UPPER = -5 * np.ones(5), 5 * np.ones(5)


def l1(x):
    return float(np.abs(x - CENTRE).sum())


def staircase(x):
    # Zero on the box |x - c| < 1/2, flat steps elsewhere: no gradient anywhere.
    return float(np.floor(2 * np.abs(x - CENTRE)).sum())


def bumpy(x):
    # |x| plus ripples: many local minima at the integers, global 0 at 0.
    return float(np.sum(np.abs(x) + 2 * (1 - np.cos(2 * np.pi * x))))


@pytest.mark.parametrize("search", ["restart", "de"])
def test_l1_minimum(search):
    if search == "restart":
        result = random_restart_search(l1, LOWER, UPPER, restarts=3, seed=4)
        tolerance = 1e-7
    else:
        result = differential_evolution(l1, LOWER, UPPER, generations=300, seed=4)
        tolerance = 1e-7
    assert result.value < tolerance
    np.testing.assert_allclose(result.x, CENTRE, atol=tolerance)
    assert result.value == pytest.approx(l1(result.x))
    assert result.evaluations > 0


@pytest.mark.parametrize("seed", range(3))
def test_staircase_minimum(seed):
    for result in (random_restart_search(staircase, LOWER, UPPER, restarts=20, seed=seed),
                   differential_evolution(staircase, LOWER, UPPER, generations=200, seed=seed)):
        assert result.value == 0.0
        assert np.all(np.abs(result.x - CENTRE) < 0.5)


def test_de_stops_early_on_a_flat_population():
    result = differential_evolution(staircase, LOWER, UPPER, generations=1000, seed=1)
    assert result.iterations < 1000 and result.value == 0.0


@pytest.mark.parametrize("seed", range(3))
def test_multimodal_global_minimum(seed):
    lower, upper = -5 * np.ones(3), 5 * np.ones(3)
    result = differential_evolution(bumpy, lower, upper, generations=250, seed=seed)
    assert result.value < 1e-5
    np.testing.assert_allclose(result.x, 0.0, atol=1e-5)
    # A single compass search is easily trapped at an integer; restarts help.
    single = random_restart_search(bumpy, lower, upper, restarts=1, seed=seed, x0=[3.0, -2.0, 4.0])
    assert single.value > 1.0
    many = random_restart_search(bumpy, lower, upper, restarts=60, seed=seed)
    assert many.value < single.value


def test_reproducible_with_seed():
    a = differential_evolution(bumpy, -np.ones(2) * 4, np.ones(2) * 4, generations=50, seed=123)
    b = differential_evolution(bumpy, -np.ones(2) * 4, np.ones(2) * 4, generations=50, seed=123)
    np.testing.assert_array_equal(a.x, b.x)
    assert a.value == b.value and a.evaluations == b.evaluations
    c = random_restart_search(bumpy, -np.ones(2) * 4, np.ones(2) * 4, restarts=5, seed=np.random.default_rng(9))
    d = random_restart_search(bumpy, -np.ones(2) * 4, np.ones(2) * 4, restarts=5, seed=np.random.default_rng(9))
    np.testing.assert_array_equal(c.x, d.x)
    e = differential_evolution(bumpy, -np.ones(2) * 4, np.ones(2) * 4, generations=5, seed=124)
    assert not np.array_equal(a.x, e.x)


@settings(deadline=None, max_examples=50)
@given(st.lists(st.floats(-3, 3), min_size=1, max_size=3), st.integers(0, 1000))
def test_optimum_on_the_boundary(shift, seed):
    # min sum |x - s| over [0, 1]^n: x = clip(s, 0, 1), value sum of the excess.
    s = np.array(shift)
    lower, upper = np.zeros(s.size), np.ones(s.size)
    def f(x):
        return float(np.abs(x - s).sum())
    expected = np.clip(s, 0, 1)
    result = random_restart_search(f, lower, upper, restarts=2, seed=seed)
    assert np.all((result.x >= 0) & (result.x <= 1))
    assert result.value == pytest.approx(f(expected), abs=1e-7)
    np.testing.assert_allclose(result.x, expected, atol=1e-7)


def test_samples_stay_in_bounds_and_nan_is_worst():
    seen = []
    def f(x):
        seen.append(x.copy())
        return np.nan if x[0] > 0.5 else float(np.sum((x - 0.25) ** 2))
    result = differential_evolution(f, [0, 0], [1, 2], generations=60, seed=0)
    seen = np.array(seen)
    assert np.all(seen >= [0, 0]) and np.all(seen <= [1, 2])
    assert result.x[0] <= 0.5
    np.testing.assert_allclose(result.x, [0.25, 0.25], atol=1e-3)


def test_bad_arguments():
    with pytest.raises(InvalidInputError):
        differential_evolution(l1, UPPER, LOWER)
    with pytest.raises(InvalidInputError):
        random_restart_search(l1, LOWER, UPPER, restarts=0)
    with pytest.raises(InvalidInputError):
        differential_evolution(l1, LOWER, UPPER, crossover=1.5)
    with pytest.raises(InvalidInputError):
        random_restart_search(lambda x: "low", LOWER, UPPER, restarts=1)
