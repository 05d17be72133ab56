"""The book's noise listing in C (tests/reference/noise_book.c), built with ``gcc -O2`` and loaded by ctypes.

A test-only anchor for the core's value noise and turbulence (B.6.1, B.6.2):
the tests compare values with it, ``scripts/bench.py`` times the core beside
it.  The library is compiled once per process into a temporary folder; it
runs on one thread.

    book = _noise_book_oracle.load(noise.NoiseField())   # None without gcc
    book.turbulence(points, 1.0, 64.0)
"""

import ctypes
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

SOURCE = Path(__file__).resolve().parent / "reference" / "noise_book.c"
FLAGS = ("-O2", "-shared", "-fPIC", "-fno-semantic-interposition")

_library = None
# Kept for the life of the process: the temporary folder goes with it.
_build_folder = None
_build_error = None


def missing_reason():
    """Why the reference cannot be built here (no gcc, or gcc failed), or None when it can."""
    if shutil.which("gcc") is None:
        return "gcc is not on the PATH (the book's C listing is the reference)"
    library()
    return _build_error


def library():
    """The compiled listing (built on first use), or None when it cannot be built here."""
    global _library, _build_folder, _build_error
    if _library is not None or _build_error is not None or shutil.which("gcc") is None:
        return _library
    _build_folder = tempfile.TemporaryDirectory(prefix="animtools-noise-book-")
    target = Path(_build_folder.name) / "noise_book.so"
    # -fno-semantic-interposition lets gcc inline lattice() and spline() into
    # noise() as it does in a program; in a shared library it otherwise may
    # not (they could be replaced at load time), which made the anchor a
    # third slower than the listing compiled into an executable.
    build = subprocess.run(["gcc", *FLAGS, str(SOURCE), "-o", str(target), "-lm"], capture_output=True, text=True)
    if build.returncode != 0:
        _build_error = f"gcc could not build {SOURCE.name}: {build.stderr.strip()[:300]}"
        return None
    compiled = ctypes.CDLL(str(target))
    double_p = ctypes.POINTER(ctypes.c_double)
    compiled.valueTableInit.argtypes = [double_p]
    compiled.set_permutation.argtypes = [ctypes.POINTER(ctypes.c_ubyte)]
    compiled.noise.argtypes = [ctypes.c_double] * 3
    compiled.noise.restype = ctypes.c_double
    compiled.noise_points.argtypes = [double_p, ctypes.c_long, double_p]
    compiled.turbulence_points.argtypes = [double_p, ctypes.c_long, ctypes.c_double, ctypes.c_double, double_p]
    _library = compiled
    return _library


def _pointer(array, kind):
    return array.ctypes.data_as(ctypes.POINTER(kind))


class BookNoise:
    """The listing's ``noise`` and ``turbulence`` over the lattice values and permutation of a field.

    The C side keeps one table at a time, so each call hands the field's
    tables over first (256 numbers each).
    """

    def __init__(self, compiled, values, permutation):
        self._compiled = compiled
        self._values = np.ascontiguousarray(values, dtype=np.float64)
        self._permutation = np.ascontiguousarray(permutation, dtype=np.uint8)
        if self._values.shape != (256,) or self._permutation.shape != (256,):
            raise ValueError("the value table and the permutation have 256 entries each")

    def _prepare(self, points):
        self._compiled.valueTableInit(_pointer(self._values, ctypes.c_double))
        self._compiled.set_permutation(_pointer(self._permutation, ctypes.c_ubyte))
        points = np.ascontiguousarray(points, dtype=np.float64)
        flat = points.reshape(-1, 3)
        return points.shape[:-1], flat, np.empty(flat.shape[0])

    def noise(self, points):
        """B.6.1 noise at points (..., 3)."""
        shape, flat, out = self._prepare(points)
        self._compiled.noise_points(_pointer(flat, ctypes.c_double), flat.shape[0], _pointer(out, ctypes.c_double))
        return out.reshape(shape)

    def turbulence(self, points, min_frequency=1.0, max_frequency=64.0):
        """B.6.2 turbulence, sum of |noise(p f)| / f for f = min_frequency, 2 min_frequency, ... < max_frequency."""
        shape, flat, out = self._prepare(points)
        self._compiled.turbulence_points(_pointer(flat, ctypes.c_double), flat.shape[0], float(min_frequency),
                                         float(max_frequency), _pointer(out, ctypes.c_double))
        return out.reshape(shape)


def load(field, component=0):
    """:class:`BookNoise` over ``field``'s value table ``component`` and permutation, or None without gcc."""
    compiled = library()
    if compiled is None:
        return None
    return BookNoise(compiled, field.values[component], field.permutation)
