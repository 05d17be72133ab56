"""Value noise, turbulence and fractal sums (B.6.1, B.6.2), vectorised.

The field is the book's (Peachey's) value noise: pseudorandom values in
[-1, 1] on the integer lattice, hashed by a 256-entry permutation,

    INDEX(ix, iy, iz) = PERM(ix + PERM(iy + PERM(iz))),   PERM(i) = perm[i & 255],

and interpolated by the four-point Catmull-Rom spline of B.6.1 (``spline``,
coefficients FP00..FP33) over the 4 x 4 x 4 lattice points around each
point, with floor (not the listing's truncating ``(int)`` cast, see ERRATA)
so that the field is C1 everywhere.  At integer points it returns the
lattice values exactly, and it is periodic with period 256 on every axis.

The value table comes from B.6.3's generator (:class:`RandomNumbers`)
instead of C's ``rand()``, so a seed (int or str) names one field on every
platform; the default seed 665 is the book's ``valueTableInit(665)``.  The
permutation is the book's table by default.

Time-extended noise hashes a fourth lattice axis in front of the chain,
``PERM(ix + PERM(iy + PERM(iz + PERM(it))))``, and splines over 4 x 4 x 4 x 4
points; wrapping ``it`` modulo T cells makes the field periodic in time,
which is what the seamless loops of :meth:`NoiseField.over_time` use.

Amplitude (proved): on [0, 1] the Catmull-Rom weights w0, w3 <= 0 and
w1, w2 >= 0 sum to 1, so sum |w_i| = 1 - 2 (w0 + w3) = 1 + u (1 - u) <= 5/4,
with equality at u = 1/2.  The tensor-product spline therefore stays within
``max|value| * 1.25**d`` in d dimensions (1.953125 in 3-D, 2.44 in 4-D);
``normalize=True`` divides by that bound (times the sum of the octave
amplitudes), so normalised outputs are guaranteed to lie in [-1, 1]
(turbulence in [0, 1]).  Random tables reach only part of the bound: the
largest |noise| measured on 10^7 random points of the default field is
about 1.33 (bound 1.94).

Speed: points are processed in blocks of 8k, split over a few threads
(numpy releases the GIL in its loops), with planar (point axis last)
arrays so that every numpy inner loop runs over the block.  Each numpy
call hands the GIL over, so the kernel makes few, large calls, and it
writes into per-thread scratch arrays (fresh temporaries made the
allocator return and re-fault pages on every block).  The hash chain is
factored through a table holding, for each (z, y) cell, the 16 partial
hashes PERM(y + j + PERM(z + k)) of its lattice columns as bytes: one
16-byte gather per point instead of 16 gathers, with int32 index
arithmetic (vectorised, where int64 conversions are not).
Each lattice row (four consecutive x-neighbours) is stored as the four
coefficients of its spline segment, so one 16-byte (float32) or 32-byte
(float64) gather per row and a polynomial in u, computed as a product of
complex numbers, evaluate the x pass; y and z then use the product
weights wz_k wy_j.  The time slices of an
animation differ only in their hash, so a pass over the points computes
several and they share the cells and weights.  Periodic lattices take a
general (slower) gather path.  ``scripts/bench.py`` times turbulence
against the book's listing compiled with ``gcc -O2``
(``tests/reference/noise_book.c``), which the tests also check values
against to 1e-12.
"""

import math
import os
import threading
from collections.abc import Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe, row_blocks
from ..errors import InvalidInputError
from ._random_numbers import RandomNumbers, integer_seed

__all__ = [
    "BOOK_PERMUTATION",
    "catmull_rom_weights",
    "DEFAULT_SEED",
    "field",
    "fractal",
    "fractal_octaves",
    "loop_time_periods",
    "noise",
    "NoiseField",
    "release",
    "SPLINE_BOUND",
    "TABMASK",
    "TABSIZE",
    "turbulence",
    "turbulence_octaves",
    "vector_noise",
]

TABSIZE = 256
TABMASK = TABSIZE - 1
DEFAULT_SEED = 665
SPLINE_BOUND = 1.25
"""max over u in [0, 1] of sum_i |w_i(u)| for the Catmull-Rom weights (at u = 1/2)."""

#: The book's permutation table (B.6.1, ``perm[TABSIZE]``).
BOOK_PERMUTATION = np.array([
    225, 155, 210, 108, 175, 199, 221, 144, 203, 116, 70, 213, 69, 158, 33, 252, 5, 82, 173,
    133, 222, 139, 174, 27, 9, 71, 90, 246, 75, 130, 91, 191, 169, 138, 2, 151, 194, 235, 81, 7,
    25, 113, 228, 159, 205, 253, 134, 142, 248, 65, 224, 217, 22, 121, 229, 63, 89, 103, 96,
    104, 156, 17, 201, 129, 36, 8, 165, 110, 237, 117, 231, 56, 132, 211, 152, 20, 181, 111,
    239, 218, 170, 163, 51, 172, 157, 47, 80, 212, 176, 250, 87, 49, 99, 242, 136, 189, 162,
    115, 44, 43, 124, 94, 150, 16, 141, 247, 32, 10, 198, 223, 255, 72, 53, 131, 84, 57, 220,
    197, 58, 50, 208, 11, 241, 28, 3, 192, 62, 202, 18, 215, 153, 24, 76, 41, 15, 179, 39, 46,
    55, 6, 128, 167, 23, 188, 106, 34, 187, 140, 164, 73, 112, 182, 244, 195, 227, 13, 35, 77,
    196, 185, 26, 200, 226, 119, 31, 123, 168, 125, 249, 68, 183, 230, 177, 135, 160, 180, 12,
    1, 243, 148, 102, 166, 38, 238, 251, 37, 240, 126, 64, 74, 161, 40, 184, 149, 171, 178, 101,
    66, 29, 59, 146, 61, 254, 107, 42, 86, 154, 4, 236, 232, 120, 21, 233, 209, 45, 98, 193, 114,
    78, 19, 206, 14, 118, 127, 48, 79, 147, 85, 30, 207, 219, 54, 88, 234, 190, 122, 95, 67, 143,
    109, 137, 214, 145, 93, 92, 100, 245, 0, 216, 186, 60, 83, 105, 97, 204, 52,
], dtype=np.int64)
BOOK_PERMUTATION.setflags(write=False)

# Lattice coordinates are converted to int32; beyond 2^31 cells there is no
# fractional part left in float32 anyway (and little in float64).
_LATTICE_LIMIT = 2.0 ** 31
# The kernel's big arrays hold one number per lattice column of a point (the
# 4 x 4 columns of its y and z neighbours), so this many numbers per row is
# what row_blocks needs to keep each of them cache-sized (8k points a block).
_NUMBERS_PER_POINT = 16
_THREADS = max(1, min(4, os.cpu_count() or 1))
_pool = None
# Guards making and releasing the pool, which may happen on different threads.
_pool_lock = threading.Lock()
# Time slices of an animation computed in one pass over the points (they
# share the cells and weights), and how many frames ahead a pass looks for them.
_SLICES_PER_PASS = 4
_LOOKAHEAD_FRAMES = 64
# The column-hash tables of the permutations in use (one 1 MB table each,
# shared by every field of that permutation: all seeds share the book's).
_COLUMN_HASHES = {}


class _Scratch(threading.local):
    """Scratch arrays of one evaluation, one set per thread, reused by every block.

    Fresh multi-megabyte temporaries on every block let the allocator hand
    the pages back to the system and fault them in again (measured: over a
    million page faults in a 100-frame bake, three times slower), so the
    kernel writes into these instead.  Each evaluation makes its own, so
    the memory goes when it ends.
    """

    def __init__(self):
        self.buffers = {}

    def array(self, name, shape, dtype):
        size = math.prod(shape)
        key = (name, np.dtype(dtype))
        buffer = self.buffers.get(key)
        if buffer is None or buffer.size < size:
            buffer = self.buffers[key] = np.empty(size, dtype=dtype)
        return buffer[:size].reshape(shape)


def _worker_pool():
    """The module's thread pool, made on first use (again after :func:`release`)."""
    global _pool
    with _pool_lock:
        if _pool is None:
            _pool = ThreadPoolExecutor(_THREADS, thread_name_prefix="animtools-noise")
        return _pool


def _map(function, count):
    """Run ``function(block_slice)`` over blocks of ``count`` rows, threaded when it pays."""
    blocks = row_blocks(count, _NUMBERS_PER_POINT)
    if len(blocks) < 2 or _THREADS < 2:
        for block in blocks:
            function(block)
        return
    pool = _worker_pool()
    for future in [pool.submit(function, block) for block in blocks]:
        future.result()


def release() -> None:
    """Stop the worker threads and drop the cached noise fields and hash tables.

    All are made again by the next evaluation, which gives the same values
    as before.  The Blender add-on calls this when it is disabled, so
    nothing of it keeps running; the call waits until the worker threads
    have finished.

    Returns
    -------
    None

    Examples
    --------
    >>> from animtools import noise
    >>> before = noise.noise([[0.5, 0.25, 0.125]]).tolist()
    >>> noise.release()
    >>> noise.noise([[0.5, 0.25, 0.125]]).tolist() == before
    True
    """
    global _pool
    with _pool_lock:
        pool, _pool = _pool, None
    if pool is not None:
        pool.shutdown(wait=True)
    _FIELDS.clear()
    _COLUMN_HASHES.clear()


def catmull_rom_weights(u: npt.ArrayLike) -> np.ndarray:
    """Weights of the four knots in B.6.1's ``spline`` (FP matrix) at u, stacked last.

    ``spline(u, k) = sum_i w_i(u) k_i`` with
    w0 = -u/2 + u^2 - u^3/2, w1 = 1 - 5u^2/2 + 3u^3/2,
    w2 = u/2 + 2u^2 - 3u^3/2, w3 = -u^2/2 + u^3/2.  They sum to 1.

    Parameters
    ----------
    u : (...) array_like
        Fractions of the way from knot 1 to knot 2, normally in [0, 1].
        Float input keeps its dtype; anything else becomes float64.

    Returns
    -------
    (..., 4) ndarray
        The weights of knots 0 .. 3 at each ``u``.

    Examples
    --------
    >>> from animtools import noise
    >>> noise.catmull_rom_weights([0.25, 0.5]).tolist()
    [[-0.0703125, 0.8671875, 0.2265625, -0.0234375], [-0.0625, 0.5625, 0.5625, -0.0625]]
    """
    u = np.asarray(u)
    w = np.empty(u.shape + (4,), dtype=u.dtype if u.dtype.kind == "f" else np.float64)
    u2 = u * u
    w[..., 0] = u * ((1.0 - 0.5 * u) * u - 0.5)
    w[..., 1] = u2 * (1.5 * u - 2.5) + 1.0
    w[..., 2] = u * ((2.0 - 1.5 * u) * u + 0.5)
    w[..., 3] = u2 * (0.5 * u - 0.5)
    return w


def _planar_weights(u, w, square, triple_w3):
    """:func:`catmull_rom_weights` of an array into ``w``, stacked first: (4,) + u.shape.

    Rearranged to 13 array operations instead of 18 (the weights are equal
    to rounding): with w3 = (u^3 - u^2) / 2,
    w0 = (u^2 - u) / 2 - w3, w1 = 1 - u^2 + 3 w3, w2 = (u + u^2) / 2 - 3 w3.
    At u = 0 they are exactly (0, 1, 0, 0), so lattice points stay exact.
    """
    half = u.dtype.type(0.5)
    u2 = np.multiply(u, u, out=square)
    np.multiply(u2, u, out=w[3])
    w[3] -= u2
    w[3] *= half
    np.subtract(u2, u, out=w[0])
    w[0] *= half
    w[0] -= w[3]
    np.multiply(w[3], u.dtype.type(3.0), out=triple_w3)
    np.subtract(u.dtype.type(1.0), u2, out=w[1])
    w[1] += triple_w3
    np.add(u, u2, out=w[2])
    w[2] *= half
    w[2] -= triple_w3
    return w


def _check_dtype(dtype):
    dtype = np.dtype(dtype)
    if dtype not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise InvalidInputError(f"dtype must be float32 or float64, got {dtype}")
    return dtype


def _check_periods(period, dims):
    """None or one positive int per axis (an int applies to every axis)."""
    if period is None:
        return None
    values = np.broadcast_to(np.asarray(period, dtype=object), (dims,)) if np.ndim(period) == 0 else list(period)
    if len(values) != dims:
        raise InvalidInputError(f"period must be one int or {dims} of them, got {describe(period)}")
    result = []
    for value in values:
        if value is None:
            result.append(None)
            continue
        if isinstance(value, (bool, np.bool_)) or not float(value).is_integer() or value < 1:
            raise InvalidInputError(f"a period must be a positive integer number of lattice cells, got {describe(value)}")
        result.append(int(value))
    return None if all(v is None for v in result) else tuple(result)


def _check_octave_range(frequencies, amplitudes, magnitude, dtype):
    """Reject octave sets whose top frequency or smallest amplitude leaves the float range."""
    top = frequencies[-1] if frequencies[-1] >= frequencies[0] else frequencies[0]
    if not math.isfinite(top) or top * magnitude >= _LATTICE_LIMIT:
        raise InvalidInputError(
            f"the highest octave's frequency {top:g} times the largest coordinate {magnitude:g} exceeds"
            f" 2^31 lattice cells (or overflows); use fewer octaves or smaller coordinates")
    if frequencies[0] <= 0 or min(frequencies) < np.finfo(dtype).tiny:
        raise InvalidInputError(f"octave frequencies must be positive and representable, got {min(frequencies):g}")
    smallest = min(abs(a) for a in amplitudes)
    if not all(math.isfinite(a) for a in amplitudes) or smallest < np.finfo(dtype).tiny:
        raise InvalidInputError(
            f"an octave amplitude ({smallest:g}) underflows {np.dtype(dtype).name}: use fewer octaves or a larger gain")


def fractal_octaves(octaves: int, lacunarity: float = 2.0, gain: float = 0.5,
                    frequency: float = 1.0) -> tuple[list[float], list[float]]:
    """(frequencies, amplitudes) of a fractal sum: frequency * lacunarity^o, gain^o.

    Octave o = 0 .. octaves - 1 of the fractal (fBm) sum of B.6.2.

    Parameters
    ----------
    octaves : int
        The number of octaves, at least 1.
    lacunarity : float, optional
        The frequency ratio of consecutive octaves, positive.
    gain : float, optional
        The amplitude ratio of consecutive octaves, positive.
    frequency : float, optional
        The frequency of octave 0, positive.

    Returns
    -------
    frequencies, amplitudes : list of float
        One of each per octave.

    Raises
    ------
    InvalidInputError
        If ``octaves`` is not a positive int, a ratio or the frequency is
        not positive and finite, or the octaves overflow the float range.

    Examples
    --------
    >>> from animtools import noise
    >>> noise.fractal_octaves(3)
    ([1.0, 2.0, 4.0], [1.0, 0.5, 0.25])
    """
    if isinstance(octaves, (bool, np.bool_)) or not isinstance(octaves, (int, np.integer)) or octaves < 1:
        raise InvalidInputError(f"octaves must be a positive int, got {describe(octaves)}")
    for name, value in (("lacunarity", lacunarity), ("gain", gain), ("frequency", frequency)):
        if not math.isfinite(value) or value <= 0:
            raise InvalidInputError(f"{name} must be a positive finite number, got {describe(value)}")
    if octaves > 4096:
        raise InvalidInputError(f"octaves={octaves} is far beyond any representable frequency range")
    try:
        frequencies = [float(frequency) * float(lacunarity) ** o for o in range(int(octaves))]
        amplitudes = [float(gain) ** o for o in range(int(octaves))]
    except OverflowError:
        raise InvalidInputError(f"{octaves} octaves with lacunarity {lacunarity:g} and gain {gain:g}"
                                " overflow the float range; use fewer octaves") from None
    return frequencies, amplitudes


def turbulence_octaves(min_frequency: float, max_frequency: float) -> tuple[list[float], list[float]]:
    """B.6.2's frequencies f = MINFREQ, 2 MINFREQ, ... while f < MAXFREQ, amplitudes 1/f.

    Parameters
    ----------
    min_frequency : float
        The book's MINFREQ, the first frequency; positive and finite.
    max_frequency : float
        The book's MAXFREQ; frequencies stay below it.

    Returns
    -------
    frequencies, amplitudes : list of float
        The doubling frequencies and their amplitudes ``1 / f``.

    Raises
    ------
    InvalidInputError
        If a bound is not positive and finite, or ``min_frequency`` is not
        below ``max_frequency``.

    Examples
    --------
    >>> from animtools import noise
    >>> noise.turbulence_octaves(1, 8)
    ([1.0, 2.0, 4.0], [1.0, 0.5, 0.25])
    """
    for name, value in (("min_frequency", min_frequency), ("max_frequency", max_frequency)):
        if not math.isfinite(value) or value <= 0:
            raise InvalidInputError(f"{name} must be a positive finite number, got {describe(value)}")
    if not min_frequency < max_frequency:
        raise InvalidInputError(f"min_frequency ({min_frequency:g}) must be below max_frequency ({max_frequency:g}),"
                                " or the turbulence sums no octave")
    frequencies = []
    f = float(min_frequency)
    while f < max_frequency:
        frequencies.append(f)
        f *= 2.0
    return frequencies, [1.0 / f for f in frequencies]


def loop_time_periods(loop_period: float, speed: float, frequencies: Sequence[float]) -> list[int]:
    """Time-lattice period T_o (in cells) of each octave of a loop of ``loop_period`` frames.

    Octave o would cross ``loop_period * speed * f_o`` time cells in one loop;
    that is rounded to the nearest integer, halves up, and at least 1
    (T_o = max(1, floor(x + 1/2))), and the octave then runs at T_o /
    loop_period cells per frame so that exactly T_o cells pass per loop.  A
    period of 1 cell makes the octave constant in time.

    Parameters
    ----------
    loop_period : float
        Frames per loop.
    speed : float
        Time cells per frame at frequency 1.
    frequencies : sequence of float
        The spatial frequency of each octave.

    Returns
    -------
    list of int
        T_o for each octave, at least 1.

    Examples
    --------
    >>> from animtools import noise
    >>> noise.loop_time_periods(48, 0.05, [1.0, 2.0, 4.0, 8.0])
    [2, 5, 10, 19]
    """
    return [max(1, int(math.floor(loop_period * speed * f + 0.5))) for f in frequencies]


def _column_hashes(permutation):
    """Per lattice cell (z, y), the partial hashes of its 16 lattice columns, as one 16-byte row.

    Row ``z * 256 + y`` holds PERM(y + j + PERM(z + k)) for k, j = -1 .. 2
    (k major) as bytes: a point's 16 column hashes are then one gather of
    a width numpy copies fast, where a table of single hashes needs 16
    gathers and 16 index additions.  1 MB (bytes rather than int16 halve
    it, and the cache misses), shared by every field of the same
    permutation.
    """
    key = permutation.tobytes()
    table = _COLUMN_HASHES.get(key)
    if table is None:
        if len(_COLUMN_HASHES) > 8:
            _COLUMN_HASHES.clear()
        cells = np.arange(TABSIZE)
        offsets = np.arange(-1, 3)
        z = cells[:, None, None, None] + offsets[None, None, :, None]
        y = cells[None, :, None, None] + offsets[None, None, None, :]
        hashes = permutation[(y + permutation[z & TABMASK]) & TABMASK].astype(np.uint8)
        table = _COLUMN_HASHES[key] = np.ascontiguousarray(hashes).reshape(-1).view("V16")
        table.setflags(write=False)
    return table


class NoiseField:
    """One value-noise field (B.6.1): a seed's lattice table and a permutation.

    The value table is ``1 - 2 * uniform()`` from B.6.3's generator (256
    numbers per component, three components for :meth:`vector_noise`), so
    a seed names the same field on every machine.  The module functions
    (:func:`noise`, :func:`turbulence`, ...) use the cached field of
    :func:`field`.

    Parameters
    ----------
    seed : int or str, optional
        An int >= 0 or a str (hashed by :func:`string_seed`); the default
        665 is the book's ``valueTableInit(665)``.
    permutation : str, optional
        ``"book"`` (the listing's table) or ``"seeded"`` (a Fisher-Yates
        shuffle drawn from the same generator after the values).

    Raises
    ------
    InvalidInputError
        If the seed is neither a non-negative int nor a str, or the
        permutation is neither ``"book"`` nor ``"seeded"``.

    Examples
    --------
    >>> from animtools import noise
    >>> field = noise.NoiseField(665)
    >>> field
    NoiseField(seed=665)
    >>> round(float(field.noise([0.5, 0.25, 0.125])), 6)
    -0.696031
    >>> noise.NoiseField(665, permutation="seeded").permutation.shape
    (256,)
    """

    def __init__(self, seed: int | str = DEFAULT_SEED, permutation: str = "book") -> None:
        self.seed = integer_seed(seed)
        generator = RandomNumbers(self.seed)
        self.values = np.stack([1.0 - 2.0 * generator.uniform(TABSIZE) for _ in range(3)])
        if permutation == "book":
            self.permutation = BOOK_PERMUTATION.copy()
        elif permutation == "seeded":
            self.permutation = generator.permutation(TABSIZE)
        else:
            raise InvalidInputError(f"permutation must be 'book' or 'seeded', got {describe(permutation)}")
        self.values.setflags(write=False)
        self.permutation.setflags(write=False)
        self._build_tables()

    def _build_tables(self):
        p = self.permutation
        lattice = self.values[:, p]  # value at hash h is values[PERM(h)]
        self._lattice = {np.dtype(np.float32): lattice.astype(np.float32), np.dtype(np.float64): lattice}
        self._column_hashes = _column_hashes(p)
        # _coefficients[dtype][c][m] holds (c0, c1, c2, c3) of B.6.1's spline over
        # the lattice row L[m - 1 .. m + 2] (m = ix + hash, 0 .. 511), so that the
        # x pass is one gathered 16- or 32-byte row times the powers of u.
        m = np.arange(2 * TABSIZE)
        knots = np.stack([lattice[:, (m + d) & TABMASK] for d in (-1, 0, 1, 2)], axis=-1)  # (3, 512, 4)
        k0, k1, k2, k3 = (knots[..., i] for i in range(4))
        coefficients = np.stack([k1, -0.5 * k0 + 0.5 * k2, k0 - 2.5 * k1 + 2.0 * k2 - 0.5 * k3,
                                 -0.5 * k0 + 1.5 * k1 - 1.5 * k2 + 0.5 * k3], axis=-1)
        self._coefficients = {}
        for dtype, row in ((np.dtype(np.float32), np.complex128), (np.dtype(np.float64), np.dtype("V32"))):
            table = np.ascontiguousarray(coefficients.astype(dtype))
            self._coefficients[dtype] = [table[c].view(row)[:, 0] for c in range(3)]

    def __repr__(self):
        return f"NoiseField(seed={self.seed})"

    def bound(self, dims: int = 3, components: int = 1) -> float:
        """Proved bound on |noise| in ``dims`` dimensions: max|value| * 1.25^dims.

        Parameters
        ----------
        dims : int, optional
            3 for spatial noise, 4 for time-extended noise.
        components : int, optional
            Over the first ``components`` value tables (1: :meth:`noise`,
            3: :meth:`vector_noise`).

        Returns
        -------
        float
            The bound that ``normalize=True`` divides by.

        Examples
        --------
        >>> from animtools import noise
        >>> round(noise.NoiseField().bound(3), 6)
        1.941678
        """
        values = self.values[:components]
        return float(np.max(np.abs(values))) * SPLINE_BOUND ** dims

    def lattice(self, ix: npt.ArrayLike, iy: npt.ArrayLike, iz: npt.ArrayLike, it: npt.ArrayLike | None = None,
                component: int = 0) -> np.ndarray:
        """The lattice value at integer points (B.6.1 ``lattice``), with floor-wrapped indices.

        Parameters
        ----------
        ix, iy, iz : (...) array_like of int
            Lattice coordinates, broadcast together; any integers (they wrap
            modulo 256).
        it : (...) array_like of int, optional
            The time lattice coordinate of time-extended noise.
        component : int, optional
            Which value table (0, 1 or 2).

        Returns
        -------
        (...) ndarray
            ``values[component][INDEX(ix, iy, iz)]``.

        Examples
        --------
        Noise passes through the lattice values at integer points:

        >>> from animtools import noise
        >>> field = noise.NoiseField()
        >>> float(field.lattice(1, 2, 3)) == float(field.noise([1.0, 2.0, 3.0]))
        True
        """
        h = 0 if it is None else self.permutation[np.asarray(it, dtype=np.int64) & TABMASK]
        p = self.permutation
        index = p[(np.asarray(ix, dtype=np.int64) + p[(np.asarray(iy, dtype=np.int64)
                                                        + p[(np.asarray(iz, dtype=np.int64) + h) & TABMASK]) & TABMASK]) & TABMASK]
        return self.values[component][index]

    # ----- the kernel -------------------------------------------------------

    def _block(self, qt, h, components, periods, out, workspace):
        """Noise of one block of planar 3-D lattice coordinates ``qt`` (3, n) into ``out``.

        ``h`` is None, an int or an int array (n,): the hash of the time
        lattice index, added in front of PERM(iz).  ``out`` is (n,) for one
        component or (n, c).  ``workspace`` is the evaluation's :class:`_Scratch`.
        """
        if periods is not None:
            return self._block_periodic(qt, h, components, periods, out)
        self._lattice_sum(self._cells(qt, workspace), h, components, out, workspace)

    def _cells(self, qt, workspace):
        """What the time slices of a block share: wrapped lattice cells and the spline weights.

        Returns ``(index, wyz, powers)``: the cells (3, n) as int32 modulo
        256, the y-z weight products wz_k wy_j of lattice column k * 4 + j
        (16, n), and the powers (1, -u, u^2, -u^3) of the x fraction (n, 4),
        interleaved like the coefficient rows (the signs make the x pass one
        complex product, see :meth:`_lattice_sum`).  All live in ``workspace``.
        """
        dtype = qt.dtype
        n = qt.shape[1]
        scratch = workspace.array
        cell = np.floor(qt, out=scratch("cell", (3, n), dtype))
        # int32 lattice indices (the coordinates are within 2^31 cells): the
        # float-to-int32 conversion and the index arithmetic are vectorised,
        # where int64 ones are not.
        index = scratch("index", (3, n), np.int32)
        np.copyto(index, cell, casting="unsafe")
        u = np.subtract(qt, cell, out=cell)
        index &= TABMASK
        # y and z weights together, (4, 2, n), then their products for row k * 4 + j.
        w = _planar_weights(u[1:], scratch("w", (4, 2, n), dtype), scratch("u2", (2, n), dtype),
                            scratch("w3x3", (2, n), dtype))
        wyz = np.multiply(w[:, 1][:, None, :], w[:, 0][None, :, :], out=scratch("wyz", (4, 4, n), dtype))
        powers = scratch("powers", (n, 4), dtype)
        powers[:, 0] = 1.0
        np.negative(u[0], out=powers[:, 1])
        np.multiply(u[0], u[0], out=powers[:, 2])
        np.multiply(powers[:, 2], powers[:, 1], out=powers[:, 3])
        return index, wyz.reshape(16, n), powers

    def _lattice_sum(self, cells, h, components, out, workspace):
        """B.6.1's spline over the 4 x 4 x 4 lattice points of each cell of :meth:`_cells`, into ``out``.

        ``h`` (None, an int or an int array (n,)) is the time-lattice hash
        added in front of PERM(iz); the cells themselves are left as they are,
        so several slices can share them.
        """
        index, wyz, powers = cells
        dtype = wyz.dtype
        n = wyz.shape[1]
        scratch = workspace.array
        ix, iy, iz = index
        if h is not None:
            iz = np.add(iz, h, out=scratch("iz", (n,), np.int32))
            iz &= TABMASK
        block = np.left_shift(iz, 8, out=scratch("block", (n,), np.int32))
        block |= iy
        # m[k * 4 + j] = ix + PERM(iy + j - 1 + PERM(iz + k - 1)), the coefficient
        # row of each lattice column: one 16-byte gather of the 16 column hashes,
        # then ix added while they are turned planar.  Few, large numpy calls
        # matter: each call hands the GIL over, which is what limits threads.
        hashes = np.take(self._column_hashes, block, mode="clip", out=scratch("hashes", (n,), "V16"))
        m = np.add(hashes.view(np.uint8).reshape(n, 16).T, ix, out=scratch("m", (16, n), np.int32))
        complex_type = np.complex64 if dtype == np.float32 else np.complex128
        table = self._coefficients[dtype]
        rows = scratch("rows", (16, n), table[0].dtype)
        pairs = rows.view(complex_type).reshape(16, n, 2)
        signed_powers = powers.view(complex_type)
        r = scratch("r", (16, n), dtype)
        for component in range(components):
            np.take(table[component], m, mode="clip", out=rows)
            # x for all 16 rows at once: c0 + c1 u + c2 u^2 + c3 u^3 is
            # Re[(c0 + i c1)(1 - i u)] + Re[(c2 + i c3)(u^2 - i u^3)], so the
            # rows times the signed powers as complex numbers (one vectorised
            # pass, where real products and pair sums took three).
            np.multiply(pairs, signed_powers, out=pairs)
            np.add(pairs[..., 0].real, pairs[..., 1].real, out=r)
            # Then y and z together: sum over rows of wz_k wy_j r_kj.
            r *= wyz
            np.add.reduce(r, axis=0, out=out if out.ndim == 1 else out[:, component])

    def _block_periodic(self, qt, h, components, periods, out):
        """:meth:`_block` with lattice indices wrapped modulo per-axis periods (general gathers)."""
        dtype = qt.dtype
        n = qt.shape[1]
        cell = np.floor(qt)
        u = qt - cell
        index = cell.astype(np.int32)
        offsets = np.arange(-1, 3)
        axis = []
        for d, period in enumerate(periods):
            k = index[d, :, None].astype(np.int64) + offsets
            axis.append((k % period if period is not None else k) & TABMASK)
        p = self.permutation
        hz = 0 if h is None else np.asarray(h, dtype=np.int64).reshape(-1, 1)
        a = p[(axis[2] + hz) & TABMASK]                                   # [n, k]
        b = p[(axis[1][:, None, :] + a[:, :, None]) & TABMASK]          # [n, k, j]
        gather = (axis[0][:, None, None, :] + b[..., None]) & TABMASK    # [n, k, j, i]
        w = catmull_rom_weights(u)  # (3, n, 4)
        for component in range(components):
            v = self._lattice[dtype][component][gather]
            # Separable spline: x, then y, then z (the listing's order).
            r = np.matmul(v.reshape(n, 16, 4), w[0][:, :, None]).reshape(n, 4, 4)
            r = np.matmul(r, w[1][:, :, None])[..., 0]
            wz = w[2]
            value = r[:, 0] * wz[:, 0] + r[:, 1] * wz[:, 1] + r[:, 2] * wz[:, 2] + r[:, 3] * wz[:, 3]
            if out.ndim == 1:
                out[:] = value
            else:
                out[:, component] = value

    def _evaluate(self, points, frequencies, amplitudes, absolute, components, dtype, periods, normalize, name="points"):
        """sum_o a_o N(p f_o) (or |N|) over blocks; points (..., 3) or (..., 4)."""
        dtype = _check_dtype(dtype)
        points = as_float_array(points, name)
        if points.ndim == 0 or points.shape[-1] not in (3, 4):
            raise InvalidInputError(f"{name} must have trailing shape (3) or (4), got shape {points.shape}")
        dims = points.shape[-1]
        periods = _check_periods(periods, dims)
        magnitude = float(np.max(np.abs(points))) if points.size else 0.0
        _check_octave_range(frequencies, amplitudes, magnitude, dtype)
        flat = points.reshape(-1, dims)
        count = flat.shape[0]
        shape = points.shape[:-1] + ((components,) if components > 1 else ())
        out = np.empty((count,) + shape[len(points.shape) - 1:], dtype=dtype)
        spatial = None if periods is None else periods[:3]
        if spatial is not None and all(s is None for s in spatial):
            spatial = None
        time_period = None if periods is None or dims == 3 else periods[3]
        workspace = _Scratch()

        def run(block):
            # Planar (dims, n) coordinates keep every later index operation contiguous.
            p = np.ascontiguousarray(flat[block].T, dtype=dtype)
            total = out[block]
            scratch = np.empty((p.shape[1],) + out.shape[1:], dtype=dtype)
            buffer = np.empty_like(p)
            for o, (f, a) in enumerate(zip(frequencies, amplitudes)):
                if f != 1.0:
                    q = np.multiply(p, dtype.type(f), out=buffer)
                else:
                    q = p
                if dims == 3:
                    self._block(q, None, components, spatial, scratch, workspace)
                else:
                    self._time_block(q, components, spatial, time_period, scratch, workspace)
                if absolute:
                    np.abs(scratch, out=scratch)
                if a != 1.0:
                    scratch *= dtype.type(a)
                if o == 0:
                    total[...] = scratch
                else:
                    total += scratch

        _map(run, count)
        if normalize:
            out *= dtype.type(1.0 / (self.bound(dims, components) * sum(abs(a) for a in amplitudes)))
        return out.reshape(shape)[()]

    def _time_block(self, q, components, spatial, time_period, scratch, workspace):
        """4-D noise of one planar block (4, n) into ``scratch``: 3-D noise on four time slices, then the t spline."""
        t = q[3]
        cell = np.floor(t)
        wt = catmull_rom_weights(t - cell)
        it = cell.astype(np.int64)
        slice_values = np.empty_like(scratch)
        spatial_q = q[:3]
        # The four slices differ only in their hash: the cells and weights are shared.
        cells = None if spatial is not None else self._cells(spatial_q, workspace)
        for l in range(4):
            k = it + (l - 1)
            if time_period is not None:
                k = k % time_period
            h = self.permutation[k & TABMASK]
            if cells is None:
                self._block(spatial_q, h, components, spatial, slice_values, workspace)
            else:
                self._lattice_sum(cells, h, components, slice_values, workspace)
            weight = wt[:, l] if slice_values.ndim == 1 else wt[:, l, None]
            if l == 0:
                np.multiply(slice_values, weight, out=scratch)
            else:
                slice_values *= weight
                scratch += slice_values
        return scratch

    # ----- public evaluation -------------------------------------------------

    def noise(self, points: npt.ArrayLike, dtype: npt.DTypeLike = np.float64,
              period: int | Sequence[int | None] | None = None, normalize: bool = False) -> np.ndarray:
        """Value noise (B.6.1) at points (..., 3), or time-extended at (..., 4) = (x, y, z, t).

        Parameters
        ----------
        points : (..., 3) or (..., 4) array_like
            Points in lattice units; finite, and within 2^31 cells.
        dtype : {numpy.float64, numpy.float32}, optional
            The arithmetic and result type; float32 is about twice as fast.
        period : int or sequence of int or None, optional
            None (the natural period 256), or a positive int of lattice
            cells per axis (one for all axes, or one per axis, None entries
            leaving an axis alone): the lattice indices wrap modulo it, so
            the field repeats with that period.
        normalize : bool, optional
            Divide by :meth:`bound`, so the result lies in [-1, 1].

        Returns
        -------
        (...) ndarray
            The noise at each point (a 0-d array for one point).

        Raises
        ------
        InvalidInputError
            If the points are not (..., 3|4), not finite or too large, or
            ``dtype`` or ``period`` is invalid.

        Examples
        --------
        >>> from animtools import noise
        >>> field = noise.NoiseField()
        >>> field.noise([[0.5, 0.25, 0.125], [1.5, 2.5, 3.5]]).round(6).tolist()
        [-0.696031, 0.210569]
        >>> round(float(field.noise([4.3, 0.2, -3.9], period=4)), 6)
        -0.584034
        """
        return self._evaluate(points, [1.0], [1.0], False, 1, dtype, period, normalize)

    def vector_noise(self, points: npt.ArrayLike, dtype: npt.DTypeLike = np.float64,
                     period: int | Sequence[int | None] | None = None, normalize: bool = False) -> np.ndarray:
        """Three decorrelated noise components at points (..., 3|4) -> (..., 3), for displacement.

        The components share the hash chain and use three independent value
        tables (consecutive draws of the seed's generator); component 0 is
        :meth:`noise`.

        Parameters
        ----------
        points : (..., 3) or (..., 4) array_like
            Points in lattice units, as for :meth:`noise`.
        dtype : {numpy.float64, numpy.float32}, optional
            The arithmetic and result type.
        period : int or sequence of int or None, optional
            Lattice period per axis, as for :meth:`noise`.
        normalize : bool, optional
            Divide by :meth:`bound` of the three tables, into [-1, 1].

        Returns
        -------
        (..., 3) ndarray
            The three components at each point.

        Examples
        --------
        >>> import numpy as np
        >>> from animtools import noise
        >>> np.round(noise.NoiseField().vector_noise([0.5, 0.25, 0.125]), 6).tolist()
        [-0.696031, 0.064215, -0.376326]
        """
        return self._evaluate(points, [1.0], [1.0], False, 3, dtype, period, normalize)

    def turbulence(self, points: npt.ArrayLike, min_frequency: float = 1.0, max_frequency: float = 64.0,
                   dtype: npt.DTypeLike = np.float64, period: int | Sequence[int | None] | None = None,
                   normalize: bool = False, components: int = 1) -> np.ndarray:
        """B.6.2: sum of |noise(p f)| / f for f = min_frequency, 2 min_frequency, ... < max_frequency.

        Parameters
        ----------
        points : (..., 3) or (..., 4) array_like
            Points in lattice units, as for :meth:`noise`.
        min_frequency, max_frequency : float, optional
            The book's MINFREQ and MAXFREQ; the defaults give six octaves
            (f = 1 ... 32), see :func:`turbulence_octaves`.
        dtype : {numpy.float64, numpy.float32}, optional
            The arithmetic and result type.
        period : int or sequence of int or None, optional
            Lattice period per axis, applied to every octave's lattice.
        normalize : bool, optional
            Divide by the bound times sum 1/f, mapping into [0, 1].
        components : {1, 3}, optional
            3 gives vector turbulence.

        Returns
        -------
        (...) or (..., 3) ndarray
            The turbulence at each point.

        Examples
        --------
        >>> from animtools import noise
        >>> round(float(noise.NoiseField().turbulence([0.5, 0.25, 0.125], normalize=True)), 6)
        0.343438
        """
        frequencies, amplitudes = turbulence_octaves(min_frequency, max_frequency)
        return self._evaluate(points, frequencies, amplitudes, True, components, dtype, period, normalize)

    def fractal(self, points: npt.ArrayLike, octaves: int = 6, lacunarity: float = 2.0, gain: float = 0.5,
                frequency: float = 1.0, dtype: npt.DTypeLike = np.float64,
                period: int | Sequence[int | None] | None = None, normalize: bool = False,
                absolute: bool = False, components: int = 1) -> np.ndarray:
        """Fractal sum sum_o gain^o noise(p frequency lacunarity^o) (fBm), o = 0 .. octaves-1.

        Parameters
        ----------
        points : (..., 3) or (..., 4) array_like
            Points in lattice units, as for :meth:`noise`.
        octaves, lacunarity, gain, frequency : optional
            The octaves of :func:`fractal_octaves`.
        dtype : {numpy.float64, numpy.float32}, optional
            The arithmetic and result type.
        period : int or sequence of int or None, optional
            Applies to the lattice of every octave (so only integer
            frequencies keep it).
        normalize : bool, optional
            Divide by the bound times sum gain^o: the result then lies in
            [-1, 1] ([0, 1] with ``absolute``).
        absolute : bool, optional
            Sum |noise| instead (turbulence with free parameters).
        components : {1, 3}, optional
            3 gives a vector fractal.

        Returns
        -------
        (...) or (..., 3) ndarray
            The fractal sum at each point.

        Examples
        --------
        >>> from animtools import noise
        >>> round(float(noise.NoiseField().fractal([0.5, 0.25, 0.125], octaves=4)), 6)
        -1.099708
        """
        frequencies, amplitudes = fractal_octaves(octaves, lacunarity, gain, frequency)
        return self._evaluate(points, frequencies, amplitudes, absolute, components, dtype, period, normalize)

    # ----- animation --------------------------------------------------------

    def time_rates(self, octaves: int = 4, lacunarity: float = 2.0, gain: float = 0.5, frequency: float = 1.0,
                   speed: float = 0.05,
                   loop_period: float | None = None) -> list[tuple[float, float, float, int | None]]:
        """Per octave: (spatial frequency, amplitude, time cells per frame, time period or None).

        Without a loop octave o advances ``speed * f_o`` time cells per frame
        (``speed`` is in cells per frame at frequency 1).  With
        ``loop_period`` P frames it advances T_o / P cells per frame, T_o from
        :func:`loop_time_periods`, and its time lattice wraps every T_o cells.

        Parameters
        ----------
        octaves, lacunarity, gain, frequency : optional
            The octaves of :func:`fractal_octaves`.
        speed : float, optional
            Time cells per frame at frequency 1, at least 0.
        loop_period : float, optional
            Frames per loop, positive; None for no loop.

        Returns
        -------
        list of tuple
            ``(frequency, amplitude, cells per frame, period)`` per octave.

        Examples
        --------
        >>> from animtools import noise
        >>> noise.NoiseField().time_rates(octaves=2, speed=0.5)
        [(1.0, 1.0, 0.5, None), (2.0, 0.5, 1.0, None)]
        """
        frequencies, amplitudes = fractal_octaves(octaves, lacunarity, gain, frequency)
        if not math.isfinite(speed) or speed < 0:
            raise InvalidInputError(f"speed must be a finite number >= 0, got {describe(speed)}")
        if loop_period is None:
            return [(f, a, speed * f, None) for f, a in zip(frequencies, amplitudes)]
        if not math.isfinite(loop_period) or loop_period <= 0:
            raise InvalidInputError(f"loop_period must be a positive number of frames, got {describe(loop_period)}")
        periods = loop_time_periods(loop_period, speed, frequencies)
        return [(f, a, T / loop_period, T) for f, a, T in zip(frequencies, amplitudes, periods)]

    def time_coordinates(self, frames: npt.ArrayLike, rates: Sequence[tuple], frame_start: float = 0.0,
                         loop_period: float | None = None) -> np.ndarray:
        """Time-lattice coordinate of each frame for each octave: array (octaves, frames).

        With a loop the frame is first reduced modulo ``loop_period`` (exact in
        floating point), so frame_start and frame_start + P give the same
        coordinate bit for bit at every octave.

        Parameters
        ----------
        frames : (frames,) array_like
            Frame numbers.
        rates : sequence of tuple
            The octaves of :meth:`time_rates`.
        frame_start : float, optional
            The frame at time coordinate 0.
        loop_period : float, optional
            Frames per loop; None for no loop.

        Returns
        -------
        (octaves, frames) ndarray
            The time coordinate of each octave at each frame.

        Examples
        --------
        >>> from animtools import noise
        >>> field = noise.NoiseField()
        >>> rates = field.time_rates(octaves=2, speed=0.5)
        >>> field.time_coordinates([0, 1, 2], rates).tolist()
        [[0.0, 0.5, 1.0], [0.0, 1.0, 2.0]]
        """
        frames = as_float_array(frames, "frames").reshape(-1) - float(frame_start)
        if loop_period is not None:
            frames = np.mod(frames, float(loop_period))
        return np.array([frames * rate[2] for rate in rates]).reshape(len(rates), -1)

    def over_time(self, points: npt.ArrayLike, frames: npt.ArrayLike, octaves: int = 4, lacunarity: float = 2.0,
                  gain: float = 0.5, frequency: float = 1.0, speed: float = 0.05, loop_period: float | None = None,
                  frame_start: float = 0.0, absolute: bool = False, components: int = 1,
                  dtype: npt.DTypeLike = np.float64,
                  normalize: bool = True) -> Iterator[tuple[float, np.ndarray]]:
        """Yield (frame, values) for each frame: animated fractal noise of fixed points.

        values[...] = sum_o gain^o N4(p f_o, tau_o(frame)) (|N4| with
        ``absolute``), f_o = frequency lacunarity^o, divided by the 4-D bound
        times sum gain^o when ``normalize`` (so within [-1, 1]).  N4 is the
        time-extended noise; tau_o is from :meth:`time_coordinates`.  For a
        loop, octave o's time lattice has period T_o (see
        :meth:`time_rates`) and the sequence repeats exactly after
        ``loop_period`` frames.

        The spatial part is computed once per time-lattice slice and octave
        and kept while the frames need it, so each frame costs a 1-D spline
        over four cached slices per octave.  Slices are computed a few at a
        time, the one a frame lacks with the next ones later frames will
        read, sharing their cells and weights; frames in increasing order
        use the cache best.

        Parameters
        ----------
        points : (..., 3) array_like
            Fixed points in lattice units.
        frames : (frames,) array_like
            Frame numbers, in any order.
        octaves, lacunarity, gain, frequency : optional
            The octaves of :func:`fractal_octaves`.
        speed, loop_period : optional
            The time rates of :meth:`time_rates`.
        frame_start : float, optional
            The frame at time coordinate 0 (and where a loop starts).
        absolute : bool, optional
            Sum |N4| (turbulence) instead of N4.
        components : {1, 3}, optional
            3 gives three decorrelated components.
        dtype : {numpy.float64, numpy.float32}, optional
            The arithmetic and result type.
        normalize : bool, optional
            Divide by the 4-D bound times sum gain^o.

        Yields
        ------
        frame : float
            The frame number.
        values : (...) or (..., 3) ndarray
            The noise of every point at that frame (``points.shape[:-1]``,
            plus 3 for ``components=3``); each yielded array is new.

        Raises
        ------
        InvalidInputError
            If an argument is invalid or the coordinates leave 2^31 lattice
            cells; raised when the first frame is asked for.

        Examples
        --------
        >>> from animtools import noise
        >>> for frame, values in noise.NoiseField().over_time([[0.3, 0.2, 0.1]], [0, 1], octaves=2):
        ...     print(frame, values.round(6).tolist())
        0.0 [0.101708]
        1.0 [0.090864]
        """
        dtype = _check_dtype(dtype)
        points = as_float_array(points, "points", trailing=(3,))
        rates = self.time_rates(octaves, lacunarity, gain, frequency, speed, loop_period)
        frame_values = as_float_array(frames, "frames").reshape(-1)
        taus = self.time_coordinates(frame_values, rates, frame_start, loop_period)
        magnitude = float(np.max(np.abs(points))) if points.size else 0.0
        _check_octave_range([r[0] for r in rates], [r[1] for r in rates], magnitude, dtype)
        if taus.size and float(np.max(np.abs(taus))) >= _LATTICE_LIMIT:
            raise InvalidInputError("the time coordinate exceeds 2^31 lattice cells: lower speed or frames")
        flat = points.reshape(-1, 3)
        shape = points.shape[:-1] + ((3,) if components == 3 else ())
        if components not in (1, 3):
            raise InvalidInputError(f"components must be 1 or 3, got {describe(components)}")
        scale = (dtype.type(1.0 / (self.bound(4, components) * sum(r[1] for r in rates)))
                 if normalize else None)
        workspace = _Scratch()
        octave_slices = [_TimeSlices(self, flat, f, [_time_keys(float(tau), period) for tau in taus[o]],
                                     components, dtype, workspace)
                         for o, (f, _, _, period) in enumerate(rates)]
        term = np.empty((flat.shape[0],) + shape[len(points.shape) - 1:], dtype=dtype)
        value = np.empty_like(term)
        for index, frame in enumerate(frame_values):
            total = None
            for o, (_, a, _, _) in enumerate(rates):
                # The first octave's value becomes the frame's total, so it needs a new array.
                value = self._octave_at(octave_slices[o], index, float(taus[o, index]), dtype,
                                        value if total is not None else None, term)
                if absolute:
                    np.abs(value, out=value)
                if a != 1.0:
                    value *= dtype.type(a)
                if total is None:
                    total, value = value, None
                else:
                    total += value
            if scale is not None:
                total *= scale
            yield float(frame), total.reshape(shape)

    def _octave_at(self, slices, index, tau, dtype, out, term):
        """One octave of N4 at frame ``index`` (time coordinate ``tau``): B.6.1's spline in t over four 3-D slices.

        ``slices`` is the octave's :class:`_TimeSlices`.  The result is
        written into ``out`` (a new array when None), ``term`` is scratch.
        """
        cell = math.floor(tau)
        weights = catmull_rom_weights(np.array(tau - cell)).astype(dtype)
        for l, values in enumerate(slices.at(index)):
            if l == 0:
                out = np.multiply(values, weights[l], out=out)
            else:
                out += np.multiply(values, weights[l], out=term)
        return out

    def animate(self, points: npt.ArrayLike, frames: npt.ArrayLike, **options: object) -> np.ndarray:
        """All frames of :meth:`over_time` stacked: array (frames, ...).

        Parameters
        ----------
        points : (..., 3) array_like
            Fixed points in lattice units.
        frames : (frames,) array_like
            Frame numbers.
        **options
            The keyword arguments of :meth:`over_time`.

        Returns
        -------
        (frames, ...) ndarray
            The values of each frame.

        Examples
        --------
        A loop of 48 frames ends where it starts:

        >>> from animtools import noise
        >>> field = noise.NoiseField()
        >>> values = field.animate([[0.3, 0.3, 0.3]], [0, 1, 48], octaves=2, loop_period=48)
        >>> values.shape, bool(values[0, 0] == values[2, 0])
        ((3, 1), True)
        """
        return np.stack([values for _, values in self.over_time(points, frames, **options)])

    def _slices(self, flat, frequency, time_indices, components, dtype, workspace):
        """3-D noise of points * frequency on each time-lattice slice of ``time_indices``: {index: values}.

        One pass over the point blocks computes every slice, so they share
        each block's cells and weights (:meth:`_cells`).
        """
        shape = (flat.shape[0],) + ((components,) if components > 1 else ())
        slices = {key: np.empty(shape, dtype=dtype) for key in time_indices}
        hashes = {key: int(self.permutation[int(key) & TABMASK]) for key in slices}
        f = dtype.type(frequency)

        def run(block):
            # A copy, always: for a one-point block the transposed view is
            # contiguous already, and scaling it in place would scale the
            # caller's points (again on every pass).
            p = np.array(flat[block].T, dtype=dtype, order="C")
            if frequency != 1.0:
                p *= f
            cells = self._cells(p, workspace)
            for key, values in slices.items():
                self._lattice_sum(cells, hashes[key], components, values[block], workspace)

        _map(run, flat.shape[0])
        return slices


def _time_keys(tau, period):
    """The four time-lattice indices whose slices the spline in t at ``tau`` reads (wrapped for a loop)."""
    cell = math.floor(tau)
    return [(cell + l - 1) % period if period is not None else cell + l - 1 for l in range(4)]


class _TimeSlices:
    """The 3-D slices of one octave's time lattice that the frames of an :meth:`NoiseField.over_time` run read.

    A slice is computed when a frame first needs it, together with the
    next few slices later frames will need (up to ``_SLICES_PER_PASS`` in
    one pass: they share the cells and weights, about a fifth of a slice's
    cost), and dropped once the current frame does not read it and it was
    not computed ahead for a later one.  So at most a few slices per
    octave are held, whatever the order of the frames.
    """

    def __init__(self, field, flat, frequency, keys_by_frame, components, dtype, workspace):
        self.field, self.flat, self.frequency = field, flat, frequency
        self.keys_by_frame = keys_by_frame
        self.components, self.dtype, self.workspace = components, dtype, workspace
        self.cache = {}
        self.early = set()

    def at(self, index):
        """The four slices frame ``index`` reads, in the order of the spline's knots."""
        needed = self.keys_by_frame[index]
        self.early.difference_update(needed)
        for key in list(self.cache):
            if key not in needed and key not in self.early:
                del self.cache[key]
        batch = dict.fromkeys(key for key in needed if key not in self.cache)
        if batch:
            for later in self.keys_by_frame[index + 1:index + 1 + _LOOKAHEAD_FRAMES]:
                for key in later:
                    if len(batch) < _SLICES_PER_PASS and key not in self.cache and key not in batch:
                        batch[key] = None
                        self.early.add(key)
                if len(batch) >= _SLICES_PER_PASS:
                    break
            self.cache.update(self.field._slices(self.flat, self.frequency, list(batch), self.components,
                                                 self.dtype, self.workspace))
        return [self.cache[key] for key in needed]


_FIELDS = {}


def field(seed: int | str = DEFAULT_SEED, permutation: str = "book") -> NoiseField:
    """The :class:`NoiseField` of a seed, built once and cached.

    The cache holds up to 65 fields and is emptied by :func:`release`.

    Parameters
    ----------
    seed : int or str, optional
        The field's seed, as for :class:`NoiseField`.
    permutation : str, optional
        ``"book"`` or ``"seeded"``, as for :class:`NoiseField`.

    Returns
    -------
    NoiseField
        The same object for the same seed and permutation.

    Examples
    --------
    >>> from animtools import noise
    >>> noise.field(7) is noise.field(7)
    True
    """
    key = (integer_seed(seed), permutation)
    if key not in _FIELDS:
        if len(_FIELDS) > 64:
            _FIELDS.clear()
        _FIELDS[key] = NoiseField(key[0], permutation)
    return _FIELDS[key]


def noise(points: npt.ArrayLike, seed: int | str = DEFAULT_SEED, dtype: npt.DTypeLike = np.float64,
          period: int | Sequence[int | None] | None = None, normalize: bool = False) -> np.ndarray:
    """Value noise (B.6.1) of ``field(seed)`` at points (..., 3) or (..., 4).

    Peachey's value noise: lattice values hashed by the permutation and
    interpolated by the Catmull-Rom spline over the 4 x 4 x 4 points around
    each point; see :meth:`NoiseField.noise`.

    Parameters
    ----------
    points : (..., 3) or (..., 4) array_like
        Points in lattice units, ``(x, y, z)`` or ``(x, y, z, t)``.
    seed : int or str, optional
        Names the field (see :func:`field`).
    dtype : {numpy.float64, numpy.float32}, optional
        The arithmetic and result type.
    period : int or sequence of int or None, optional
        Lattice cells per axis after which the field repeats.
    normalize : bool, optional
        Divide by the proved bound, into [-1, 1].

    Returns
    -------
    (...) ndarray
        The noise at each point.

    Raises
    ------
    InvalidInputError
        If the points are not (..., 3|4), not finite or beyond 2^31 cells,
        or the seed, ``dtype`` or ``period`` is invalid.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import noise
    >>> round(float(noise.noise([0.5, 0.25, 0.125])), 6)
    -0.696031
    >>> noise.noise([[0.5, 0.25, 0.125], [1.5, 2.5, 3.5]], dtype=np.float32).dtype.name
    'float32'
    """
    return field(seed).noise(points, dtype=dtype, period=period, normalize=normalize)


def vector_noise(points: npt.ArrayLike, seed: int | str = DEFAULT_SEED, dtype: npt.DTypeLike = np.float64,
                 period: int | Sequence[int | None] | None = None, normalize: bool = False) -> np.ndarray:
    """Three decorrelated noise components (..., 3) of ``field(seed)``; see :meth:`NoiseField.vector_noise`.

    Parameters
    ----------
    points : (..., 3) or (..., 4) array_like
        Points in lattice units.
    seed : int or str, optional
        Names the field (see :func:`field`).
    dtype : {numpy.float64, numpy.float32}, optional
        The arithmetic and result type.
    period : int or sequence of int or None, optional
        Lattice cells per axis after which the field repeats.
    normalize : bool, optional
        Divide by the proved bound, into [-1, 1].

    Returns
    -------
    (..., 3) ndarray
        Three components per point; the first is :func:`noise`.

    Examples
    --------
    >>> from animtools import noise
    >>> v = noise.vector_noise([[0.5, 0.25, 0.125]])
    >>> v.shape, bool(v[0, 0] == noise.noise([0.5, 0.25, 0.125]))
    ((1, 3), True)
    """
    return field(seed).vector_noise(points, dtype=dtype, period=period, normalize=normalize)


def turbulence(points: npt.ArrayLike, min_frequency: float = 1.0, max_frequency: float = 64.0,
               seed: int | str = DEFAULT_SEED, dtype: npt.DTypeLike = np.float64, period: int | Sequence[int | None] | None = None,
               normalize: bool = False, components: int = 1) -> np.ndarray:
    """B.6.2 turbulence with MINFREQ/MAXFREQ as parameters: sum of |noise(p f)| / f.

    f = min_frequency, 2 min_frequency, ... < max_frequency; see
    :meth:`NoiseField.turbulence`.

    Parameters
    ----------
    points : (..., 3) or (..., 4) array_like
        Points in lattice units.
    min_frequency, max_frequency : float, optional
        The book's MINFREQ and MAXFREQ (by default six octaves, f = 1 ... 32).
    seed : int or str, optional
        Names the field (see :func:`field`).
    dtype : {numpy.float64, numpy.float32}, optional
        The arithmetic and result type.
    period : int or sequence of int or None, optional
        Lattice cells per axis after which every octave repeats.
    normalize : bool, optional
        Divide by the bound times sum 1/f, into [0, 1].
    components : {1, 3}, optional
        3 gives vector turbulence.

    Returns
    -------
    (...) or (..., 3) ndarray
        The turbulence at each point, >= 0.

    Raises
    ------
    InvalidInputError
        If the points or options are invalid (see :func:`noise`,
        :func:`turbulence_octaves`).

    Examples
    --------
    >>> from animtools import noise
    >>> round(float(noise.turbulence([0.5, 0.25, 0.125], normalize=True)), 6)
    0.343438
    """
    return field(seed).turbulence(points, min_frequency, max_frequency, dtype=dtype, period=period,
                                  normalize=normalize, components=components)


def fractal(points: npt.ArrayLike, octaves: int = 6, lacunarity: float = 2.0, gain: float = 0.5,
            frequency: float = 1.0, seed: int | str = DEFAULT_SEED, dtype: npt.DTypeLike = np.float64,
            period: int | Sequence[int | None] | None = None, normalize: bool = False, absolute: bool = False,
            components: int = 1) -> np.ndarray:
    """Fractal (fBm) sum of noise octaves: sum_o gain^o noise(p frequency lacunarity^o).

    See :meth:`NoiseField.fractal` and :func:`fractal_octaves`.

    Parameters
    ----------
    points : (..., 3) or (..., 4) array_like
        Points in lattice units.
    octaves : int, optional
        The number of octaves, at least 1.
    lacunarity, gain : float, optional
        The frequency and amplitude ratios of consecutive octaves.
    frequency : float, optional
        The frequency of the first octave.
    seed : int or str, optional
        Names the field (see :func:`field`).
    dtype : {numpy.float64, numpy.float32}, optional
        The arithmetic and result type.
    period : int or sequence of int or None, optional
        Lattice cells per axis after which every octave's lattice repeats.
    normalize : bool, optional
        Divide by the bound times sum gain^o, into [-1, 1] ([0, 1] with
        ``absolute``).
    absolute : bool, optional
        Sum |noise| instead.
    components : {1, 3}, optional
        3 gives a vector fractal.

    Returns
    -------
    (...) or (..., 3) ndarray
        The fractal sum at each point.

    Raises
    ------
    InvalidInputError
        If the points or options are invalid (see :func:`noise`,
        :func:`fractal_octaves`).

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import noise
    >>> points = np.random.default_rng(0).uniform(-9, 9, (1000, 3))
    >>> bool(np.all(np.abs(noise.fractal(points, normalize=True)) <= 1))
    True
    >>> round(float(noise.fractal([0.5, 0.25, 0.125], octaves=4)), 6)
    -1.099708
    """
    return field(seed).fractal(points, octaves, lacunarity, gain, frequency, dtype=dtype, period=period,
                               normalize=normalize, absolute=absolute, components=components)
