"""Value noise, turbulence and loops (B.6.1, B.6.2) against a plain scalar oracle and the book's C listing
(built with gcc); bake settings refuse out-of-range values by name."""

import math
import re
import threading

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animtools import noise
from animtools.errors import InvalidInputError
from animtools.noise import RandomNumbers, _noise

import _noise_book_oracle

FIELD = noise.NoiseField()


def spline(u, k):
    """B.6.1's spline with the FP coefficient matrix, written out."""
    c3 = -0.5 * k[0] + 1.5 * k[1] - 1.5 * k[2] + 0.5 * k[3]
    c2 = 1.0 * k[0] - 2.5 * k[1] + 2.0 * k[2] - 0.5 * k[3]
    c1 = -0.5 * k[0] + 0.5 * k[2]
    c0 = k[1]
    return ((c3 * u + c2) * u + c1) * u + c0


def oracle(field, x, y, z, t=None, component=0, period=None):
    """The listing's noise with floor, one point at a time, 64 (or 256) lattice points."""
    perm = [int(v) for v in field.permutation]
    values = [float(v) for v in field.values[component]]

    def wrap(i, axis):
        return i % period[axis] if period and period[axis] else i

    def hash3(ix, iy, iz, h):
        return perm[(ix + perm[(iy + perm[(iz + h) & 255]) & 255]) & 255]

    def noise3(h):
        ix, iy, iz = math.floor(x), math.floor(y), math.floor(z)
        fx, fy, fz = x - ix, y - iy, z - iz
        zknots = []
        for k in range(-1, 3):
            yknots = []
            for j in range(-1, 3):
                xknots = [values[hash3(wrap(ix + i, 0), wrap(iy + j, 1), wrap(iz + k, 2), h)] for i in range(-1, 3)]
                yknots.append(spline(fx, xknots))
            zknots.append(spline(fy, yknots))
        return spline(fz, zknots)

    if t is None:
        return noise3(0)
    it = math.floor(t)
    return spline(t - it, [noise3(perm[wrap(it + m, 3) & 255]) for m in range(-1, 3)])


def random_points(seed, n, scale=20.0, dims=3):
    return np.random.default_rng(seed).uniform(-scale, scale, (n, dims))


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=20)
def test_matches_the_scalar_oracle_including_negative_coordinates(seed):
    points = random_points(seed, 40)
    points[:10] = -np.abs(points[:10])
    expected = [oracle(FIELD, *p) for p in points]
    np.testing.assert_allclose(FIELD.noise(points), expected, atol=1e-12, rtol=0)


def test_other_seeds_and_seeded_permutation_match_the_oracle():
    points = random_points(1, 30)
    for field in (noise.NoiseField(1), noise.NoiseField("smoke", permutation="seeded")):
        np.testing.assert_allclose(field.noise(points), [oracle(field, *p) for p in points], atol=1e-12)


def test_vector_noise_components_match_the_oracle_and_differ():
    points = random_points(2, 30)
    ours = FIELD.vector_noise(points)
    assert ours.shape == (30, 3)
    for c in range(3):
        np.testing.assert_allclose(ours[:, c], [oracle(FIELD, *p, component=c) for p in points], atol=1e-12)
    np.testing.assert_array_equal(ours[:, 0], FIELD.noise(points))
    big = FIELD.vector_noise(random_points(3, 20000))
    # 256 independent values per table: sample correlations have sd ~ 1/16.
    assert np.all(np.abs(np.corrcoef(big.T)[np.triu_indices(3, 1)]) < 0.2)


def test_value_table_comes_from_the_book_generator():
    g = RandomNumbers(noise.DEFAULT_SEED)
    np.testing.assert_array_equal(FIELD.values[0], 1.0 - 2.0 * g.uniform(256))
    np.testing.assert_array_equal(FIELD.permutation, noise.BOOK_PERMUTATION)
    assert sorted(noise.BOOK_PERMUTATION.tolist()) == list(range(256))
    assert noise.BOOK_PERMUTATION[:5].tolist() == [225, 155, 210, 108, 175]
    assert noise.BOOK_PERMUTATION[-3:].tolist() == [97, 204, 52]


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_integer_points_return_the_lattice_values_exactly(dtype):
    ijk = np.random.default_rng(4).integers(-300, 300, (500, 3))
    expected = FIELD.lattice(ijk[:, 0], ijk[:, 1], ijk[:, 2]).astype(dtype)
    np.testing.assert_array_equal(FIELD.noise(ijk.astype(float), dtype=dtype), expected)
    perm = FIELD.permutation
    i, j, k = ijk[0]
    assert FIELD.lattice(i, j, k) == FIELD.values[0][perm[(i + perm[(j + perm[k & 255]) & 255]) & 255]]


def test_period_256():
    points = random_points(5, 2000)
    shifted = points + np.array([256.0, -512.0, 768.0])
    np.testing.assert_allclose(FIELD.noise(shifted), FIELD.noise(points), atol=1e-11)
    exact = np.round(points * 64) / 64  # dyadic: the shift is exact
    np.testing.assert_array_equal(FIELD.noise(exact + 256.0), FIELD.noise(exact))


def test_user_period_wraps_lattice_and_matches_the_oracle():
    points = random_points(6, 30, scale=10)
    ours = FIELD.noise(points, period=(5, 7, None))
    np.testing.assert_allclose(ours, [oracle(FIELD, *p, period=(5, 7, None)) for p in points], atol=1e-12)
    np.testing.assert_allclose(FIELD.noise(points + [5.0, 14.0, 0.0], period=(5, 7, None)), ours, atol=1e-12)
    np.testing.assert_allclose(FIELD.noise(points, period=256), FIELD.noise(points), atol=1e-15)


def test_truncation_would_be_wrong_floor_is_continuous_at_negative_integers():
    eps = 1e-9
    for x0 in (-1.0, -2.0, -17.0):
        left = FIELD.noise([[x0 - eps, 0.3, -0.7]])
        right = FIELD.noise([[x0 + eps, 0.3, -0.7]])
        assert abs(left - right) < 1e-7


@given(st.integers(0, 2**32 - 1), st.integers(0, 2))
@settings(max_examples=30)
def test_c1_across_integer_boundaries(seed, axis):
    rng = np.random.default_rng(seed)
    base = rng.uniform(-50, 50, 3)
    base[axis] = float(rng.integers(-50, 50))
    h = 1e-6
    e = np.zeros(3)
    e[axis] = 1.0
    pts = np.array([base - 2 * h * e, base - h * e, base, base + h * e, base + 2 * h * e])
    v = FIELD.noise(pts)
    left_slope = (v[2] - v[1]) / h
    right_slope = (v[3] - v[2]) / h
    assert abs(v[3] - v[1]) < 1e-4  # continuous
    assert abs(left_slope - right_slope) < 1e-4  # no kink: first derivative matches


def test_float32_agrees_with_float64():
    points = random_points(7, 20000, scale=8)
    a = FIELD.noise(points)
    b = FIELD.noise(points, dtype=np.float32)
    assert b.dtype == np.float32
    np.testing.assert_allclose(b, a, atol=3e-6)
    ta = FIELD.turbulence(points, 1, 64)
    tb = FIELD.turbulence(points, 1, 64, dtype=np.float32)
    np.testing.assert_allclose(tb, ta, atol=2e-5)


def test_turbulence_is_the_explicit_sum_over_b62_frequencies():
    points = random_points(8, 500, scale=5)
    expected = np.zeros(len(points))
    f = 0.5
    while f < 20.0:
        expected += np.abs(FIELD.noise(points * f)) / f
        f *= 2
    np.testing.assert_allclose(FIELD.turbulence(points, 0.5, 20.0), expected, atol=1e-13)
    p = points[0]
    scalar = sum(abs(oracle(FIELD, *(p * f))) / f for f in (0.5, 1.0, 2.0, 4.0, 8.0, 16.0))
    assert abs(FIELD.turbulence(p, 0.5, 20.0) - scalar) < 1e-12
    assert noise.turbulence_octaves(1, 64)[0] == [1, 2, 4, 8, 16, 32]


def test_fractal_is_the_explicit_sum():
    points = random_points(9, 300, scale=5)
    expected = sum(0.6 ** o * FIELD.noise(points * (0.7 * 2.5 ** o)) for o in range(4))
    np.testing.assert_allclose(FIELD.fractal(points, 4, 2.5, 0.6, 0.7), expected, atol=1e-13)
    absolute = sum(0.5 ** o * np.abs(FIELD.noise(points * 2.0 ** o)) for o in range(3))
    np.testing.assert_allclose(FIELD.fractal(points, 3, absolute=True), absolute, atol=1e-13)


def test_spline_weight_bound_is_five_quarters():
    u = np.linspace(0, 1, 100001)
    total = np.abs(noise.catmull_rom_weights(u)).sum(-1)
    np.testing.assert_allclose(total, 1 + u * (1 - u), atol=1e-15)
    assert abs(total.max() - 1.25) < 1e-15
    np.testing.assert_allclose(noise.catmull_rom_weights(u).sum(-1), 1.0, atol=1e-15)
    assert FIELD.bound(3) <= 1.25 ** 3


def test_bound_is_attained_by_a_sign_pattern_at_the_cell_centre():
    # Lattice values +-1 matching the weights' signs reach max|value| * 1.25^3.
    w = noise.catmull_rom_weights(np.array(0.5))
    signs = np.sign(w)
    assert abs(np.einsum("i,j,k->", np.abs(w), np.abs(w), np.abs(w)) - 1.25 ** 3) < 1e-15
    assert np.all(signs == [-1, 1, 1, -1])


@given(st.integers(0, 2**32 - 1), st.sampled_from([np.float32, np.float64]))
@settings(max_examples=25)
def test_normalised_outputs_stay_within_bounds(seed, dtype):
    points = random_points(seed, 5000, scale=300)
    assert np.max(np.abs(FIELD.noise(points, normalize=True, dtype=dtype))) <= 1.0
    t = FIELD.turbulence(points, 1, 16, normalize=True, dtype=dtype)
    assert t.min() >= 0.0 and t.max() <= 1.0
    f = FIELD.fractal(points[:1000], 4, normalize=True, dtype=dtype)
    assert np.max(np.abs(f)) <= 1.0
    v = FIELD.noise(np.c_[points[:1000], points[:1000, 0]], normalize=True, dtype=dtype)
    assert np.max(np.abs(v)) <= 1.0
    assert np.max(np.abs(FIELD.noise(points))) <= FIELD.bound(3)


def test_seeds_name_fields():
    points = random_points(10, 100)
    np.testing.assert_array_equal(noise.noise(points, seed=3), noise.NoiseField(3).noise(points))
    np.testing.assert_array_equal(noise.noise(points, seed="rock"), noise.NoiseField("rock").noise(points))
    assert not np.allclose(noise.noise(points, seed=3), noise.noise(points, seed=4))
    assert noise.NoiseField("rock").seed == noise.NoiseField("rock").seed
    from animtools.noise import string_seed
    assert noise.NoiseField("rock").seed == string_seed("rock")


def test_four_d_noise_matches_the_oracle_and_wraps_in_time():
    points = random_points(11, 25, scale=6, dims=4)
    np.testing.assert_allclose(FIELD.noise(points), [oracle(FIELD, *p) for p in points], atol=1e-12)
    periodic = FIELD.noise(points, period=(None, None, None, 3))
    np.testing.assert_allclose(periodic, [oracle(FIELD, *p, period=(None, None, None, 3)) for p in points],
                               atol=1e-12)
    np.testing.assert_allclose(FIELD.noise(points + [0, 0, 0, 3.0], period=(None, None, None, 3)), periodic,
                               atol=1e-12)


@pytest.fixture(scope="module")
def book_listing():
    """The book's noise listing in C (tests/reference/noise_book.c), compiled with gcc -O2."""
    reason = _noise_book_oracle.missing_reason()
    if reason is not None:
        pytest.skip(reason)
    return _noise_book_oracle.load


@pytest.mark.parametrize("field", [FIELD, noise.NoiseField("smoke", permutation="seeded")],
                         ids=["book permutation", "seeded permutation"])
def test_noise_and_turbulence_equal_the_books_c_listing(book_listing, field):
    book = book_listing(field)
    rng = np.random.default_rng(31)
    # Several threaded blocks; negative coordinates, far cells (every table
    # wrap) and exact lattice points among them.
    points = rng.uniform(-300, 300, (20_000, 3))
    points[:500] = np.round(points[:500])
    points[500:1000] = np.round(points[500:1000]) + [[1e-9, -1e-9, 0.5]]
    np.testing.assert_allclose(field.noise(points), book.noise(points), atol=1e-12, rtol=0)
    near = points / 30.0
    np.testing.assert_allclose(field.turbulence(near, 1, 64), book.turbulence(near, 1, 64), atol=1e-12, rtol=0)
    np.testing.assert_allclose(field.turbulence(near[:2000], 0.5, 20.0), book.turbulence(near[:2000], 0.5, 20.0),
                               atol=1e-12, rtol=0)


@pytest.mark.parametrize("components", [1, 3])
def test_time_slices_computed_together_equal_one_at_a_time(components, monkeypatch):
    # A pass computes a frame's missing slices with the next ones later frames
    # need; frames out of order and a loop revisit slices already dropped.
    points = random_points(22, 3000, scale=6)
    frames = np.r_[np.arange(0.0, 30.0), [5.0, 29.0, 0.0, 47.5, 12.25]]
    options = dict(octaves=3, speed=0.4, loop_period=48, components=components, dtype=np.float64)
    together = FIELD.animate(points, frames, **options)
    monkeypatch.setattr(_noise, "_SLICES_PER_PASS", 1)
    alone = FIELD.animate(points, frames, **options)
    np.testing.assert_array_equal(together, alone)
    explicit = FIELD.animate(points, [frames[-1]], **options)
    np.testing.assert_array_equal(together[-1:], explicit)


@pytest.mark.parametrize("count", [1, 8193])
def test_over_time_leaves_the_points_alone_and_a_one_point_block_is_no_different(count):
    # A one-point block (one point, or the last of 8193) once scaled the
    # caller's array in place on every slice, and so gave other values.
    points = random_points(23, count, scale=6)
    given = points.copy()
    frames = np.arange(0.0, 12.0)
    options = dict(octaves=3, speed=0.5, dtype=np.float64)
    alone = FIELD.animate(points, frames, **options)
    np.testing.assert_array_equal(points, given)
    with_neighbour = FIELD.animate(np.r_[points[-1:], points[-1:]], frames, **options)
    np.testing.assert_allclose(alone[:, -1], with_neighbour[:, 0], atol=1e-14, rtol=0)
    wobble = noise.transform_noise(noise.NoiseSettings(octaves=3, speed=0.5), ["Cube"], frames, {"location": 1.0})
    pair = noise.transform_noise(noise.NoiseSettings(octaves=3, speed=0.5), ["Cube", "Sphere"], frames,
                                 {"location": 1.0})
    np.testing.assert_allclose(wobble["location"][0], pair["location"][0], atol=1e-14, rtol=0)


def test_loop_periods_round_half_up_and_at_least_one():
    assert noise.loop_time_periods(100, 0.05, [1, 2, 4, 0.01, 0.1, 0.3]) == [5, 10, 20, 1, 1, 2]
    assert noise.loop_time_periods(10, 0.25, [1]) == [3]  # 2.5 rounds up


@pytest.mark.parametrize("absolute,components", [(False, 1), (True, 1), (False, 3)])
def test_loop_is_exact_at_every_octave(absolute, components):
    points = random_points(12, 300, scale=4)
    period = 48
    frames = np.arange(0, 2 * period + 1) + 10.0
    values = FIELD.animate(points, frames, octaves=6, speed=0.07, loop_period=period, frame_start=10.0,
                           absolute=absolute, components=components)
    np.testing.assert_array_equal(values[period], values[0])
    np.testing.assert_array_equal(values[2 * period], values[0])
    np.testing.assert_array_equal(values[period + 5], values[5])
    assert not np.allclose(values[1], values[0])
    # Each octave alone loops too.
    rates = FIELD.time_rates(6, speed=0.07, loop_period=period)
    for o, (f, a, rate, T) in enumerate(rates):
        assert rate * period == T
        taus = FIELD.time_coordinates([10.0, 10.0 + period], [rates[o]], 10.0, period)
        assert taus[0, 0] == taus[0, 1] == 0.0


def test_over_time_matches_explicit_four_d_sum():
    points = random_points(13, 200, scale=3)
    frames = [0.0, 1.5, 7.0, 33.0]
    kw = dict(octaves=3, lacunarity=2.0, gain=0.5, frequency=0.8, speed=0.1, loop_period=40)
    got = FIELD.animate(points, frames, normalize=False, **kw)
    rates = FIELD.time_rates(**kw)
    for index, frame in enumerate(frames):
        expected = np.zeros(len(points))
        for f, a, rate, T in rates:
            tau = (frame % 40) * rate
            four = np.c_[points * f, np.full(len(points), tau)]
            expected += a * FIELD.noise(four, period=(None, None, None, T))
        np.testing.assert_allclose(got[index], expected, atol=1e-13)
    normalised = FIELD.animate(points, frames, **kw)
    np.testing.assert_allclose(normalised, got / (FIELD.bound(4) * 1.75), atol=1e-15)
    assert np.max(np.abs(normalised)) <= 1


def test_over_time_without_loop_and_out_of_order_frames():
    points = random_points(14, 100, scale=3)
    forward = FIELD.animate(points, [0, 1, 2, 3, 50], octaves=2, speed=0.3)
    backward = FIELD.animate(points, [50, 3, 2, 1, 0], octaves=2, speed=0.3)
    np.testing.assert_array_equal(forward, backward[::-1])
    f0 = FIELD.noise(np.c_[points, np.full(100, 50 * 0.3)])
    f1 = FIELD.noise(np.c_[points * 2, np.full(100, 50 * 0.6)])
    np.testing.assert_allclose(forward[-1], (f0 + 0.5 * f1) / (FIELD.bound(4) * 1.5), atol=1e-13)


def test_shapes_and_scalars():
    assert np.ndim(FIELD.noise([0.5, 0.5, 0.5])) == 0
    assert FIELD.noise(np.zeros((2, 5, 3))).shape == (2, 5)
    assert FIELD.vector_noise(np.zeros((2, 5, 3))).shape == (2, 5, 3)
    assert FIELD.noise(np.zeros((0, 3))).shape == (0,)
    big = random_points(15, 70000)  # several blocks, threaded
    np.testing.assert_array_equal(FIELD.noise(big)[-5:], FIELD.noise(big[-5:]))


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_threaded_blocks_with_reused_scratch_equal_small_single_block_calls(dtype):
    # 70001 points: several blocks over the thread pool, a short last block,
    # each thread's scratch arrays reused; small calls run in one block each.
    points = random_points(16, 70001, scale=20)
    chunks = range(0, len(points), 997)
    for evaluate in (lambda p: FIELD.turbulence(p, 1, 16, dtype=dtype),
                     lambda p: FIELD.vector_noise(p, dtype=dtype)):
        whole = evaluate(points)
        pieces = np.concatenate([evaluate(points[start:start + 997]) for start in chunks])
        np.testing.assert_array_equal(whole, pieces)


def test_release_stops_the_worker_threads_and_drops_the_fields_and_the_next_call_works():
    def pool_threads():
        return [t for t in threading.enumerate() if t.name.startswith("animtools-noise") and t.is_alive()]

    points = random_points(18, 40000, scale=20)  # five blocks: the pool evaluates them
    before = noise.turbulence(points, 1, 8, dtype=np.float32)
    cached = noise.field()
    if _noise._THREADS > 1:
        assert pool_threads(), "the evaluation should have run on the thread pool"
    noise.release()
    assert pool_threads() == []
    assert noise.field() is not cached
    np.testing.assert_array_equal(noise.turbulence(points, 1, 8, dtype=np.float32), before)
    if _noise._THREADS > 1:
        assert pool_threads(), "the next evaluation should make a new pool"
    noise.release()
    noise.release()  # releasing twice is harmless
    assert pool_threads() == []


@pytest.mark.parametrize("call", [
    lambda: FIELD.fractal(np.zeros((2, 3)), octaves=2000),
    lambda: FIELD.fractal(np.ones((2, 3)), octaves=40, lacunarity=2.0),
    lambda: FIELD.fractal(np.zeros((2, 3)), octaves=1100, gain=0.5, lacunarity=1.0),
    lambda: FIELD.fractal(np.zeros((2, 3)), octaves=200, gain=0.5, lacunarity=1.0, dtype=np.float32),
    lambda: FIELD.fractal(np.zeros((2, 3)), octaves=0),
    lambda: FIELD.fractal(np.zeros((2, 3)), octaves=2.5),
    lambda: FIELD.turbulence(np.zeros((2, 3)), 4.0, 4.0),
    lambda: FIELD.turbulence(np.zeros((2, 3)), 0.0, 4.0),
    lambda: FIELD.noise(np.zeros((2, 2))),
    lambda: FIELD.noise([[np.nan, 0, 0]]),
    lambda: FIELD.noise(np.zeros((2, 3)), dtype=np.int32),
    lambda: FIELD.noise(np.zeros((2, 3)), period=0),
    lambda: FIELD.noise(np.zeros((2, 3)), period=2.5),
    lambda: FIELD.noise([[3e9, 0, 0]]),
    lambda: noise.NoiseField(permutation="other"),
    lambda: FIELD.animate(np.zeros((2, 3)), [0], loop_period=0),
    lambda: FIELD.animate(np.zeros((2, 3)), [0], speed=-1),
])
def test_bad_input_raises(call):
    with pytest.raises(InvalidInputError):
        call()


@pytest.mark.parametrize("dtype,atol", [(np.float64, 1e-12), (np.float32, 3e-6)])
def test_far_coordinates_three_components_and_time_match_the_oracle(dtype, atol):
    # Far from the origin every table wrap (ix + hash up to 510, iz + h) is exercised.
    rng = np.random.default_rng(21)
    points = rng.uniform(-2000, 2000, (60, 4))
    if dtype == np.float32:
        points = points.astype(np.float32).astype(np.float64)
        points[:, :3] /= 100.0
    ours = FIELD.vector_noise(points[:, :3], dtype=dtype)
    for c in range(3):
        np.testing.assert_allclose(ours[:, c], [oracle(FIELD, *p[:3], component=c) for p in points], atol=atol)
    np.testing.assert_allclose(FIELD.noise(points, dtype=dtype), [oracle(FIELD, *p) for p in points], atol=atol)


# --- bake settings (noise_animation) ---------------------------------------------------------------

SETTING_RANGES = {  # the closed form of each valid range, independent of the module's table
    "amplitude": lambda v: v >= 0, "frequency": lambda v: v > 0, "speed": lambda v: v >= 0,
    "loop_period": lambda v: v >= 0, "frame_start": lambda v: True, "lacunarity": lambda v: v > 0,
    "gain": lambda v: v > 0,
}


@settings(max_examples=60)
@given(st.sampled_from(sorted(SETTING_RANGES)), st.floats(allow_nan=True, allow_infinity=True))
def test_settings_accept_exactly_their_range_and_name_it_otherwise(name, value):
    valid = math.isfinite(value) and SETTING_RANGES[name](value)
    if valid:
        assert getattr(noise.NoiseSettings(**{name: value}), name) == value
    else:
        with pytest.raises(InvalidInputError, match=rf"^{name} must be a finite number( >=? 0)?, got "):
            noise.NoiseSettings(**{name: value})


@pytest.mark.parametrize("field, value, message", [
    ("amplitude", -1.0, "amplitude must be a finite number >= 0, got -1"),
    ("amplitude", math.inf, "amplitude must be a finite number >= 0, got inf"),
    ("amplitude", True, "amplitude must be a finite number >= 0, got bool"),
    ("frequency", 0.0, "frequency must be a finite number > 0, got 0"),
    ("octaves", 99, "octaves must be a whole number from 1 to 24, got 99"),
    ("octaves", 0, "octaves must be a whole number from 1 to 24, got 0"),
    ("octaves", 2.5, "octaves must be a whole number from 1 to 24, got 2.5"),
    ("octaves", math.nan, "octaves must be a whole number from 1 to 24, got nan"),
    ("seed", -1, "seed must be a string or an int >= 0, got -1"),
    ("seed", 1.0, "seed must be a string or an int >= 0, got float"),
    ("mode", "PERLIN", "mode must be one of noise, turbulence, fractal"),
])
def test_out_of_range_settings_are_refused_by_name_and_range(field, value, message):
    with pytest.raises(InvalidInputError, match=f"^{re.escape(message)}"):
        noise.NoiseSettings(**{field: value})


def test_the_ends_of_the_ranges_are_valid():
    ends = noise.NoiseSettings(amplitude=0.0, octaves=noise.MAX_OCTAVES, speed=0.0, seed="rock")
    assert (ends.amplitude, ends.octaves, ends.speed) == (0.0, 24, 0.0)
    assert noise.NoiseSettings(octaves=1, seed=0).octaves == 1


@pytest.mark.parametrize("amplitude, shown", [(-0.5, "-0.5"), (math.nan, "nan"), (math.inf, "inf")])
def test_transform_amplitudes_are_refused_by_channel(amplitude, shown):
    with pytest.raises(InvalidInputError, match=f"^rotation amplitude must be a finite number >= 0, got {shown}"):
        noise.transform_noise(noise.NoiseSettings(), ["A"], [1.0, 2.0],
                                        {"location": 0.1, "rotation": amplitude})


def test_a_zero_normal_leaves_its_point_in_place():
    points = np.array([[0.3, 0.2, 0.1], [1.5, 0.25, 0.75]])
    normals = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 2.0]])
    ((_, offset),) = noise.displacements(noise.NoiseSettings(amplitude=0.5), points, [3.0],
                                                   "normal", normals, dtype=np.float64)
    ((_, along_z),) = noise.displacements(noise.NoiseSettings(amplitude=0.5), points, [3.0],
                                                    "z", dtype=np.float64)
    np.testing.assert_array_equal(offset[0], 0.0)
    np.testing.assert_array_equal(offset[1], along_z[1])
    assert along_z[1, 2] != 0
