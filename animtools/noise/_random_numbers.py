"""The book's random number generator (B.6.3), reproducible on every platform.

Gasch's generator is a subtractive lagged-Fibonacci generator (lags 55 and
24, in the family of Knuth's), followed by a shuffle through a 42-entry
table.  Everything is integer arithmetic modulo 10^9, so the sequence is the
same on every machine and every Python; it replaces C's ``rand()`` in the
value table of the noise (B.6.1), which differed between platforms.

Fixes to the listing (see ERRATA.md):

* the state ``r`` needs 101 entries (indices 1..100; ``r[0]`` is unused);
* ``t = r[i] ^ r[j]`` is the subtraction ``r[i] - r[j]``: the following
  ``if (t < 0) t += 1000000000`` only makes sense for a subtraction (an
  exclusive or of two non-negative numbers is never negative, and can exceed
  the range 0..999999999 the comments promise);
* ``init_rand`` returns nothing; a seed string longer than 85 characters is
  an error here instead of a silent no-op;
* the range is 0..999999999 (values are kept modulo 10^9).

Seeds: a string is hashed to an integer with 64-bit FNV-1a over its UTF-8
bytes (:func:`string_seed`, not Python's salted ``hash``); an integer
``n >= 0`` seeds ``init_rand`` with its decimal digits.  Seeding only ever
feeds ``init_rand`` the characters ``0-9`` after the book's prefix, which
keeps every intermediate of the initialisation within 0..10^9 (a 32-bit
integer), as the book intended.
"""

from collections.abc import MutableSequence

import numpy as np

from ..errors import InvalidInputError

__all__ = [
    "integer_seed",
    "MODULUS",
    "RandomNumbers",
    "string_seed",
]

MODULUS = 1_000_000_000
"""Every number the generator returns lies in 0..MODULUS - 1."""

_FNV_OFFSET = 0xCBF29CE484222325
_FNV_PRIME = 0x100000001B3
_MAX_SEED_DIGITS = 85


def string_seed(text: str) -> int:
    """The integer seed a string names: 64-bit FNV-1a over its UTF-8 bytes.

    Unlike Python's ``hash``, which is salted per process, the result is
    the same in every session and on every machine.

    Parameters
    ----------
    text : str
        Any text (other objects are converted by ``str``).

    Returns
    -------
    int
        A seed in 0 .. 2^64 - 1.

    Examples
    --------
    >>> from animtools import noise
    >>> noise.string_seed("hello")
    11831194018420276491
    >>> noise.string_seed("")  # the FNV offset basis
    14695981039346656037
    """
    value = _FNV_OFFSET
    for byte in str(text).encode("utf-8"):
        value = ((value ^ byte) * _FNV_PRIME) & 0xFFFFFFFFFFFFFFFF
    return value


def integer_seed(seed: int | str) -> int:
    """The non-negative integer a seed (int or str) stands for.

    Parameters
    ----------
    seed : int or str
        An int in 0 .. 10^85 - 1 (returned as it is) or a str (hashed by
        :func:`string_seed`).

    Returns
    -------
    int
        The seed as a Python int.

    Raises
    ------
    InvalidInputError
        If ``seed`` is a bool, a float or another type, negative, or has
        more than 85 digits.

    Examples
    --------
    >>> from animtools import noise
    >>> noise.integer_seed(42), noise.integer_seed("hello")
    (42, 11831194018420276491)
    """
    if isinstance(seed, str):
        return string_seed(seed)
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise InvalidInputError(f"seed must be an int or a str, got {type(seed).__name__}")
    seed = int(seed)
    if seed < 0 or len(str(seed)) > _MAX_SEED_DIGITS:
        raise InvalidInputError(f"an integer seed must lie in 0..10^{_MAX_SEED_DIGITS} - 1, got {seed}")
    return seed


class RandomNumbers:
    """B.6.3's generator: ``next()`` returns integers in 0..999999999.

    The same seed gives the same sequence everywhere.  The object is also
    an endless iterator over the numbers.  Not for cryptography.

    Parameters
    ----------
    seed : int or str, optional
        An int >= 0 or a str (hashed by :func:`string_seed`).

    Raises
    ------
    InvalidInputError
        If the seed is not a valid int or str (see :func:`integer_seed`).

    Examples
    --------
    >>> from animtools import noise
    >>> generator = noise.RandomNumbers(665)
    >>> [generator.next() for _ in range(3)]
    [513031735, 518321558, 842528687]
    >>> generator.seed(665).integers(3).tolist()
    [513031735, 518321558, 842528687]
    """

    def __init__(self, seed: int | str = 0) -> None:
        self.seed(seed)

    def seed(self, seed: int | str) -> "RandomNumbers":
        """Re-seed (``init_rand``): an int >= 0 or a str (hashed by FNV-1a).

        Parameters
        ----------
        seed : int or str
            The new seed.

        Returns
        -------
        RandomNumbers
            The generator itself, restarted.
        """
        self.seed_value = integer_seed(seed)
        buf = ("aEbFcGdHeI" + str(self.seed_value)).ljust(98, "0").encode("ascii")
        r = [0] * 101
        for i in range(1, 98):
            r[i] = buf[i] * 8171717 + i * 997
        i, j = 97, 12
        for _ in range(1, 998):
            r[i] -= r[j]
            if r[i] < 0:
                r[i] += MODULUS
            i -= 1
            j -= 1
            if i == 0:
                i = 97
            if j == 0:
                j = 97
        r[98], r[99], r[100] = 55, 24, 77
        self._r = r
        return self

    def next(self) -> int:
        """The next number in 0..999999999 (the listing's ``rand``).

        Returns
        -------
        int
            The next number of the sequence.
        """
        r = self._r
        i, j = r[98], r[99]
        t = r[i] - r[j]
        if t < 0:
            t += MODULUS
        r[i] = t
        r[98] -= 1
        r[99] -= 1
        if r[98] == 0:
            r[98] = 55
        if r[99] == 0:
            r[99] = 55
        # Bays-Durham shuffle through r[56..97]: the previous output picks
        # the slot, which breaks up the lagged-Fibonacci lattice structure.
        k = r[100] % 42 + 56
        r[100] = r[k]
        r[k] = t
        return r[100]

    __next__ = next

    def __iter__(self):
        return self

    def integers(self, count: int) -> np.ndarray:
        """The next ``count`` numbers as an int64 array.

        Parameters
        ----------
        count : int
            How many numbers.

        Returns
        -------
        (count,) ndarray of int64
            The numbers, in 0..999999999.
        """
        return np.array([self.next() for _ in range(int(count))], dtype=np.int64)

    def uniform(self, count: int | None = None) -> float | np.ndarray:
        """Floats in [0, 1): next() / 10^9 (one float, or an array of ``count``).

        Parameters
        ----------
        count : int, optional
            How many numbers; None for one float.

        Returns
        -------
        float or (count,) ndarray
            The uniform numbers.

        Examples
        --------
        >>> from animtools import noise
        >>> noise.RandomNumbers(665).uniform(2).tolist()
        [0.513031735, 0.518321558]
        """
        if count is None:
            return self.next() / MODULUS
        return self.integers(count) / MODULUS

    def rand_int(self, low: int, high: int) -> int:
        """An integer in low..high inclusive (the listing's ``rand_int``).

        ``low + next() % (high - low + 1)``, as in the book: the modulo bias is
        below (high - low + 1) / 10^9.

        Parameters
        ----------
        low, high : int
            The range, both ends included; at most 10^9 values.

        Returns
        -------
        int
            A number in ``low .. high``.

        Raises
        ------
        InvalidInputError
            If ``high < low`` or the range holds more than 10^9 values.
        """
        span = int(high) - int(low) + 1
        if span < 1 or span > MODULUS:
            raise InvalidInputError(f"rand_int needs low <= high with at most 10^9 values, got {low}..{high}")
        return int(low) + self.next() % span

    def permutation(self, n: int) -> np.ndarray:
        """A reproducible permutation of 0..n-1 (Fisher-Yates with rand_int).

        Parameters
        ----------
        n : int
            The length, at least 0.

        Returns
        -------
        (n,) ndarray of int64
            0 .. n - 1 in shuffled order.

        Examples
        --------
        >>> from animtools import noise
        >>> noise.RandomNumbers(665).permutation(5).tolist()
        [4, 1, 3, 2, 0]
        """
        n = int(n)
        if n < 0:
            raise InvalidInputError(f"permutation length must be >= 0, got {n}")
        items = list(range(n))
        self.shuffle(items)
        return np.array(items, dtype=np.int64)

    def shuffle(self, items: MutableSequence) -> MutableSequence:
        """Shuffle a list in place, reproducibly (Fisher-Yates, from the end).

        Parameters
        ----------
        items : mutable sequence
            The list to shuffle.

        Returns
        -------
        mutable sequence
            ``items`` itself.
        """
        for i in range(len(items) - 1, 0, -1):
            j = self.rand_int(0, i)
            items[i], items[j] = items[j], items[i]
        return items
