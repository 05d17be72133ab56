"""Value noise, turbulence and fractal sums (B.6.1, B.6.2), vectorised.

The field is the book's (Peachey's) value noise: pseudorandom values in
[-1, 1] on the integer lattice, hashed by a 256-entry permutation,

    INDEX(ix, iy, iz) = PERM(ix + PERM(iy + PERM(iz))),   PERM(i) = perm[i & 255],

and interpolated by the four-point Catmull-Rom spline of B.6.1 (``spline``,
coefficients FP00..FP33) over the 4 x 4 x 4 lattice points around each
point, with floor (not the listing's truncating ``(int)`` cast, see ERRATA)
so that the field is C1 everywhere.  At integer points it returns the
lattice values exactly, and it is periodic with period 256 on every axis.

The value table comes from B.6.3's generator (:mod:`animtools.random_numbers`)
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
factored through a 259 x 259 table of PERM(y + PERM(z)): the 16 partial
hashes of a point's lattice columns are one gather at constant offsets
from one index.  Each lattice row (four consecutive x-neighbours) is
stored as the four coefficients of its spline segment, so one 16-byte
(float32) or 32-byte (float64) gather per row and a polynomial in u
evaluate the x pass; y and z then use the product weights wz_k wy_j.
Periodic lattices take a general (slower) gather path.
"""

import math
import os
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .._arrays import as_float_array, describe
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
_BLOCK = 1 << 13
_THREADS = max(1, min(4, os.cpu_count() or 1))
_executor = None
_HASH_WIDTH = TABSIZE + 3
# Offsets of the 16 lattice columns (z - 1 .. z + 2, y - 1 .. y + 2) in the hash table.
_COLUMN_OFFSETS = np.array([k * _HASH_WIDTH + j for k in range(4) for j in range(4)], dtype=np.intp)[:, None]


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


def _map(function, count):
    """Run ``function(block_slice)`` over blocks of ``count`` rows, threaded when it pays."""
    global _executor
    blocks = [slice(s, min(s + _BLOCK, count)) for s in range(0, count, _BLOCK)]
    if len(blocks) < 2 or _THREADS < 2:
        for block in blocks:
            function(block)
        return
    if _executor is None:
        _executor = ThreadPoolExecutor(_THREADS, thread_name_prefix="animtools-noise")
    for future in [_executor.submit(function, block) for block in blocks]:
        future.result()


def release():
    """Stop the worker threads and drop the cached noise fields.

    They are made again on the next evaluation; the Blender add-on calls
    this when it is disabled, so nothing of it keeps running.
    """
    global _executor
    executor, _executor = _executor, None
    if executor is not None:
        executor.shutdown(wait=True)
    _FIELDS.clear()


def catmull_rom_weights(u):
    """Weights of the four knots in B.6.1's ``spline`` (FP matrix) at u, stacked last.

    spline(u, k) = sum_i w_i(u) k_i with
    w0 = -u/2 + u^2 - u^3/2, w1 = 1 - 5u^2/2 + 3u^3/2,
    w2 = u/2 + 2u^2 - 3u^3/2, w3 = -u^2/2 + u^3/2.
    """
    u = np.asarray(u)
    w = np.empty(u.shape + (4,), dtype=u.dtype if u.dtype.kind == "f" else np.float64)
    u2 = u * u
    w[..., 0] = u * ((1.0 - 0.5 * u) * u - 0.5)
    w[..., 1] = u2 * (1.5 * u - 2.5) + 1.0
    w[..., 2] = u * ((2.0 - 1.5 * u) * u + 0.5)
    w[..., 3] = u2 * (0.5 * u - 0.5)
    return w


def _planar_weights(u, out=None, square=None):
    """:func:`catmull_rom_weights` of an array, stacked first: (4,) + u.shape, same arithmetic."""
    w = np.empty((4,) + u.shape, dtype=u.dtype) if out is None else out
    u2 = np.multiply(u, u, out=square)
    # w0 = u ((1 - u/2) u - 1/2), as in catmull_rom_weights.
    np.multiply(u, u.dtype.type(0.5), out=w[0])
    np.subtract(u.dtype.type(1.0), w[0], out=w[0])
    w[0] *= u
    w[0] -= u.dtype.type(0.5)
    w[0] *= u
    # w1 = u^2 (1.5 u - 2.5) + 1
    np.multiply(u, u.dtype.type(1.5), out=w[1])
    w[1] -= u.dtype.type(2.5)
    w[1] *= u2
    w[1] += u.dtype.type(1.0)
    # w2 = u ((2 - 1.5 u) u + 0.5)
    np.multiply(u, u.dtype.type(1.5), out=w[2])
    np.subtract(u.dtype.type(2.0), w[2], out=w[2])
    w[2] *= u
    w[2] += u.dtype.type(0.5)
    w[2] *= u
    # w3 = u^2 (0.5 u - 0.5)
    np.multiply(u, u.dtype.type(0.5), out=w[3])
    w[3] -= u.dtype.type(0.5)
    w[3] *= u2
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


def fractal_octaves(octaves, lacunarity=2.0, gain=0.5, frequency=1.0):
    """(frequencies, amplitudes) of a fractal sum: frequency * lacunarity^o, gain^o."""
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


def turbulence_octaves(min_frequency, max_frequency):
    """B.6.2's frequencies f = MINFREQ, 2 MINFREQ, ... while f < MAXFREQ, amplitudes 1/f."""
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


def loop_time_periods(loop_period, speed, frequencies):
    """Time-lattice period T_o (in cells) of each octave of a loop of ``loop_period`` frames.

    Octave o would cross ``loop_period * speed * f_o`` time cells in one loop;
    that is rounded to the nearest integer, halves up, and at least 1
    (T_o = max(1, floor(x + 1/2))), and the octave then runs at T_o /
    loop_period cells per frame so that exactly T_o cells pass per loop.  A
    period of 1 cell makes the octave constant in time.
    """
    return [max(1, int(math.floor(loop_period * speed * f + 0.5))) for f in frequencies]


class NoiseField:
    """One value-noise field (B.6.1): a seed's lattice table and a permutation.

    ``NoiseField(seed=665, permutation="book")``.  ``seed`` is an int >= 0
    or a str; the value table is ``1 - 2 * uniform()`` from B.6.3's generator
    (256 numbers per component, three components for :meth:`vector_noise`).
    ``permutation`` is ``"book"`` (the listing's table) or ``"seeded"`` (a
    Fisher-Yates shuffle drawn from the same generator after the values).
    """

    def __init__(self, seed=DEFAULT_SEED, permutation="book"):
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
        self._perm16 = p.astype(np.int16)
        lattice = self.values[:, p]  # value at hash h is values[PERM(h)]
        self._lattice = {np.dtype(np.float32): lattice.astype(np.float32), np.dtype(np.float64): lattice}
        # _hash2[(z + 1) * 259 + y + 1] = PERM(y + PERM(z)) for z, y in -1 .. 257
        # (intp): the 16 partial hashes of a point's lattice columns are 16
        # gathers at constant offsets from one base index.
        z = np.arange(-1, TABSIZE + 2)[:, None]
        y = np.arange(-1, TABSIZE + 2)[None, :]
        self._hash2 = np.ascontiguousarray(p[(y + p[z & TABMASK]) & TABMASK].astype(np.intp)).reshape(-1)
        # _coefficients[dtype][c][m] holds (c0, c1, c2, c3) of B.6.1's spline over
        # the lattice row L[m - 1 .. m + 2] (m = ix + hash, 0 .. 511), so that the
        # x pass is a Horner evaluation of one gathered 16- or 32-byte row.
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

    def bound(self, dims=3, components=1):
        """Proved bound on |noise| in ``dims`` dimensions: max|value| * 1.25^dims.

        Over the first ``components`` value tables (1: :meth:`noise`, 3: :meth:`vector_noise`).
        """
        values = self.values[:components]
        return float(np.max(np.abs(values))) * SPLINE_BOUND ** dims

    def lattice(self, ix, iy, iz, it=None, component=0):
        """The lattice value at integer points (B.6.1 ``lattice``), with floor-wrapped indices."""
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
        dtype = qt.dtype
        n = qt.shape[1]
        scratch = workspace.array
        cell = np.floor(qt, out=scratch("cell", (3, n), dtype))
        index = scratch("index", (3, n), np.intp)
        np.copyto(index, cell, casting="unsafe")
        u = np.subtract(qt, cell, out=cell)
        index &= TABMASK
        ix, iy, iz = index
        if h is not None:
            iz += h
            iz &= TABMASK
        base = np.multiply(iz, _HASH_WIDTH, out=scratch("base", (n,), np.intp))
        base += iy
        # m[k * 4 + j] = ix + PERM(iy + j - 1 + PERM(iz + k - 1)), the coefficient
        # row of each lattice column, from one gather.  Few, large numpy calls
        # matter: each call hands the GIL over, which is what limits threads.
        columns = np.add(base, _COLUMN_OFFSETS, out=scratch("columns", (16, n), np.intp))
        m = np.take(self._hash2, columns, mode="clip", out=scratch("m", (16, n), np.intp))
        m += ix
        # y and z weights together, (4, 2, n), then their products for row k * 4 + j.
        w = _planar_weights(u[1:], out=scratch("w", (4, 2, n), dtype), square=scratch("u2", (2, n), dtype))
        wyz = np.multiply(w[:, 1][:, None, :], w[:, 0][None, :, :], out=scratch("wyz", (4, 4, n), dtype))
        wyz = wyz.reshape(16, n)
        # Powers (1, u, u^2, u^3) of the x fraction, interleaved like the rows.
        powers = scratch("powers", (n, 4), dtype)
        powers[:, 0] = 1.0
        powers[:, 1] = u[0]
        np.multiply(u[0], u[0], out=powers[:, 2])
        np.multiply(powers[:, 2], u[0], out=powers[:, 3])
        complex_type = np.complex64 if dtype == np.float32 else np.complex128
        table = self._coefficients[dtype]
        rows = scratch("rows", (16, n), table[0].dtype)
        z = scratch("z", (16, n), complex_type)
        r = scratch("r", (16, n), dtype)
        for component in range(components):
            np.take(table[component], m, mode="clip", out=rows)
            c = rows.view(dtype).reshape(16, n, 4)
            # x: (c0 + c2 u^2) + (c1 u + c3 u^3) for all 16 rows at once; the
            # pairs are added as complex numbers (contiguous, vectorised).
            c *= powers
            pairs = c.view(complex_type).reshape(16, n, 2)
            np.add(pairs[..., 0], pairs[..., 1], out=z)
            np.add(z.real, z.imag, out=r)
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
        for l in range(4):
            k = it + (l - 1)
            if time_period is not None:
                k = k % time_period
            h = self.permutation[k & TABMASK]
            self._block(spatial_q, h, components, spatial, slice_values, workspace)
            weight = wt[:, l] if slice_values.ndim == 1 else wt[:, l, None]
            if l == 0:
                np.multiply(slice_values, weight, out=scratch)
            else:
                slice_values *= weight
                scratch += slice_values
        return scratch

    # ----- public evaluation -------------------------------------------------

    def noise(self, points, dtype=np.float64, period=None, normalize=False):
        """Value noise (B.6.1) at points (..., 3), or time-extended at (..., 4) = (x, y, z, t).

        ``period``: None (the natural period 256), or a positive int of
        lattice cells per axis (one for all axes, or one per axis, None
        entries leaving an axis alone): the lattice indices wrap modulo it, so
        the field repeats with that period.  ``normalize`` divides by
        :meth:`bound`, so the result lies in [-1, 1].  Returns (...).
        """
        return self._evaluate(points, [1.0], [1.0], False, 1, dtype, period, normalize)

    def vector_noise(self, points, dtype=np.float64, period=None, normalize=False):
        """Three decorrelated noise components at points (..., 3|4) -> (..., 3), for displacement.

        The components share the hash chain and use three independent value
        tables (consecutive draws of the seed's generator); component 0 is
        :meth:`noise`.
        """
        return self._evaluate(points, [1.0], [1.0], False, 3, dtype, period, normalize)

    def turbulence(self, points, min_frequency=1.0, max_frequency=64.0, dtype=np.float64, period=None,
                   normalize=False, components=1):
        """B.6.2: sum of |noise(p f)| / f for f = min_frequency, 2 min_frequency, ... < max_frequency.

        The book's MINFREQ and MAXFREQ are the parameters; the defaults give
        six octaves (f = 1 ... 32).  ``normalize`` divides by the bound times
        sum 1/f, mapping into [0, 1].  ``components=3`` gives vector turbulence.
        """
        frequencies, amplitudes = turbulence_octaves(min_frequency, max_frequency)
        return self._evaluate(points, frequencies, amplitudes, True, components, dtype, period, normalize)

    def fractal(self, points, octaves=6, lacunarity=2.0, gain=0.5, frequency=1.0, dtype=np.float64, period=None,
                normalize=False, absolute=False, components=1):
        """Fractal sum sum_o gain^o noise(p frequency lacunarity^o) (fBm), o = 0 .. octaves-1.

        ``absolute`` sums |noise| instead (turbulence with free parameters).
        ``normalize`` divides by the bound times sum gain^o: the result then
        lies in [-1, 1] ([0, 1] with ``absolute``).  A ``period`` applies to
        the lattice of every octave (so only integer frequencies keep it).
        """
        frequencies, amplitudes = fractal_octaves(octaves, lacunarity, gain, frequency)
        return self._evaluate(points, frequencies, amplitudes, absolute, components, dtype, period, normalize)

    # ----- animation --------------------------------------------------------

    def time_rates(self, octaves=4, lacunarity=2.0, gain=0.5, frequency=1.0, speed=0.05, loop_period=None):
        """Per octave: (spatial frequency, amplitude, time cells per frame, time period or None).

        Without a loop octave o advances ``speed * f_o`` time cells per frame
        (``speed`` is in cells per frame at frequency 1).  With
        ``loop_period`` P frames it advances T_o / P cells per frame, T_o from
        :func:`loop_time_periods`, and its time lattice wraps every T_o cells.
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

    def time_coordinates(self, frames, rates, frame_start=0.0, loop_period=None):
        """Time-lattice coordinate of each frame for each octave: array (octaves, frames).

        With a loop the frame is first reduced modulo ``loop_period`` (exact in
        floating point), so frame_start and frame_start + P give the same
        coordinate bit for bit at every octave.
        """
        frames = as_float_array(frames, "frames").reshape(-1) - float(frame_start)
        if loop_period is not None:
            frames = np.mod(frames, float(loop_period))
        return np.array([frames * rate[2] for rate in rates]).reshape(len(rates), -1)

    def over_time(self, points, frames, octaves=4, lacunarity=2.0, gain=0.5, frequency=1.0, speed=0.05,
                  loop_period=None, frame_start=0.0, absolute=False, components=1, dtype=np.float64,
                  normalize=True):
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
        over four cached slices per octave; frames in increasing order use
        the cache best.  Values are (points.shape[:-1]) or (..., 3) for
        ``components=3``; each yielded array is new.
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
        caches = [dict() for _ in rates]
        workspace = _Scratch()
        term = np.empty((flat.shape[0],) + shape[len(points.shape) - 1:], dtype=dtype)
        value = np.empty_like(term)
        for index, frame in enumerate(frame_values):
            total = None
            for o, (f, a, _, period) in enumerate(rates):
                tau = float(taus[o, index])
                cell = math.floor(tau)
                weights = catmull_rom_weights(np.array(tau - cell)).astype(dtype)
                needed = [(cell + l - 1) % period if period is not None else cell + l - 1 for l in range(4)]
                cache = caches[o]
                for key in list(cache):
                    if key not in needed:
                        del cache[key]
                for l, key in enumerate(needed):
                    if key not in cache:
                        cache[key] = self._slice(flat, f, key, components, dtype, workspace)
                    if l == 0:
                        value = np.multiply(cache[key], weights[l], out=value if total is not None else None)
                    else:
                        value += np.multiply(cache[key], weights[l], out=term)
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

    def animate(self, points, frames, **options):
        """All frames of :meth:`over_time` stacked: array (frames, ...)."""
        return np.stack([values for _, values in self.over_time(points, frames, **options)])

    def _slice(self, flat, frequency, time_index, components, dtype, workspace):
        """3-D noise of points * frequency on the time-lattice slice ``time_index``."""
        out = np.empty((flat.shape[0],) + ((components,) if components > 1 else ()), dtype=dtype)
        h = int(self.permutation[int(time_index) & TABMASK])
        f = dtype.type(frequency)

        def run(block):
            p = np.ascontiguousarray(flat[block].T, dtype=dtype)
            if frequency != 1.0:
                p *= f
            self._block(p, h, components, None, out[block], workspace)

        _map(run, flat.shape[0])
        return out


_FIELDS = {}


def field(seed=DEFAULT_SEED, permutation="book"):
    """The :class:`NoiseField` of a seed, built once and cached."""
    key = (integer_seed(seed), permutation)
    if key not in _FIELDS:
        if len(_FIELDS) > 64:
            _FIELDS.clear()
        _FIELDS[key] = NoiseField(key[0], permutation)
    return _FIELDS[key]


def noise(points, seed=DEFAULT_SEED, dtype=np.float64, period=None, normalize=False):
    """Value noise (B.6.1) of ``field(seed)`` at points (..., 3) or (..., 4); see :meth:`NoiseField.noise`."""
    return field(seed).noise(points, dtype=dtype, period=period, normalize=normalize)


def vector_noise(points, seed=DEFAULT_SEED, dtype=np.float64, period=None, normalize=False):
    """Three decorrelated noise components (..., 3); see :meth:`NoiseField.vector_noise`."""
    return field(seed).vector_noise(points, dtype=dtype, period=period, normalize=normalize)


def turbulence(points, min_frequency=1.0, max_frequency=64.0, seed=DEFAULT_SEED, dtype=np.float64, period=None,
               normalize=False, components=1):
    """B.6.2 turbulence with MINFREQ/MAXFREQ as parameters; see :meth:`NoiseField.turbulence`."""
    return field(seed).turbulence(points, min_frequency, max_frequency, dtype=dtype, period=period,
                                  normalize=normalize, components=components)


def fractal(points, octaves=6, lacunarity=2.0, gain=0.5, frequency=1.0, seed=DEFAULT_SEED, dtype=np.float64,
            period=None, normalize=False, absolute=False, components=1):
    """Fractal (fBm) sum of noise octaves; see :meth:`NoiseField.fractal`."""
    return field(seed).fractal(points, octaves, lacunarity, gain, frequency, dtype=dtype, period=period,
                               normalize=normalize, absolute=absolute, components=components)
