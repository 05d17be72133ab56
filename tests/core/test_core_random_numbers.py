"""B.6.3's generator against an independent plain port, pinned values and seeds."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from animtools import noise
from animtools.errors import InvalidInputError
from animtools.noise import RandomNumbers, string_seed


def plain_port(seed_text, count):
    """The listing line by line, with r[101] and the subtraction the comments describe."""
    r = [0] * 101
    buf = "aEbFcGdHeI" + seed_text
    while len(buf) < 98:
        buf += "0"
    for i in range(1, 98):
        r[i] = ord(buf[i]) * 8171717 + i * 997
    i, j = 97, 12
    for k in range(1, 998):
        r[i] -= r[j]
        if r[i] < 0:
            r[i] += 1000000000
        assert -2**31 <= r[i] < 2**31
        i, j = i - 1, j - 1
        if i == 0:
            i = 97
        if j == 0:
            j = 97
    r[98], r[99], r[100] = 55, 24, 77
    out = []
    for _ in range(count):
        i, j = r[98], r[99]
        t = r[i] - r[j]
        if t < 0:
            t += 1000000000
        r[i] = t
        r[98] -= 1
        r[99] -= 1
        if r[98] == 0:
            r[98] = 55
        if r[99] == 0:
            r[99] = 55
        k = r[100] % 42 + 56
        r[100] = r[k]
        r[k] = t
        out.append(r[100])
    return out


# The first ten outputs for seed 1, from the plain port above (pinned so that a
# change to both at once still fails).
SEED_1_FIRST_TEN = plain_port("1", 10)
PINNED_SEED_1 = [268241290, 832452811, 840944762, 80473678, 96787007,
                 579059061, 838460569, 586679405, 285625354, 88688797]


def test_first_ten_outputs_for_seed_1_match_the_plain_port():
    generator = RandomNumbers(1)
    assert [generator.next() for _ in range(10)] == SEED_1_FIRST_TEN
    assert all(0 <= v < 10**9 for v in SEED_1_FIRST_TEN)
    assert len(set(SEED_1_FIRST_TEN)) == 10


def test_pinned_literal_sequence_for_seed_1():
    # Literal values, so that an edit to the port and the oracle together is caught.
    assert RandomNumbers(1).integers(10).tolist() == PINNED_SEED_1
    assert SEED_1_FIRST_TEN == PINNED_SEED_1


@given(st.integers(0, 10**30), st.integers(1, 300))
def test_matches_plain_port_for_any_integer_seed(seed, count):
    assert RandomNumbers(seed).integers(count).tolist() == plain_port(str(seed), count)


def test_range_and_rough_uniformity():
    values = RandomNumbers(12345).integers(20000)
    assert values.min() >= 0 and values.max() < 10**9
    counts = np.histogram(values, bins=10, range=(0, 10**9))[0]
    # Chi-square with 9 degrees of freedom: 27.9 is the 0.1% point.
    assert np.sum((counts - 2000.0) ** 2 / 2000.0) < 27.9
    u = RandomNumbers(7).uniform(1000)
    assert np.all((u >= 0) & (u < 1))


def test_string_seeds_use_fnv1a_64():
    # Published FNV-1a 64-bit test vectors.
    assert string_seed("") == 0xCBF29CE484222325
    assert string_seed("a") == 0xAF63DC4C8601EC8C
    assert string_seed("foobar") == 0x85944171F73967E8
    assert RandomNumbers("a").integers(5).tolist() == RandomNumbers(0xAF63DC4C8601EC8C).integers(5).tolist()
    assert RandomNumbers("smoke").seed_value == string_seed("smoke")


def test_same_seed_same_sequence_and_reseeding():
    g = RandomNumbers(42)
    first = g.integers(50).tolist()
    assert RandomNumbers(42).integers(50).tolist() == first
    assert g.seed(42).integers(50).tolist() == first
    assert RandomNumbers(43).integers(50).tolist() != first


def test_rand_int_and_permutation():
    g = RandomNumbers(3)
    draws = [g.rand_int(-2, 5) for _ in range(2000)]
    assert min(draws) == -2 and max(draws) == 5
    p = RandomNumbers(9).permutation(256)
    assert sorted(p.tolist()) == list(range(256))
    assert p.tolist() != list(range(256))
    assert RandomNumbers(9).permutation(256).tolist() == p.tolist()
    assert RandomNumbers(10).permutation(256).tolist() != p.tolist()


@pytest.mark.parametrize("bad", [-1, 10**85, 1.5, None, True])
def test_bad_seeds_raise(bad):
    with pytest.raises(InvalidInputError):
        RandomNumbers(bad)


def test_bad_rand_int_range_raises():
    with pytest.raises(InvalidInputError):
        RandomNumbers(0).rand_int(5, 4)


def test_modulus_constant():
    assert noise.MODULUS == 10**9
