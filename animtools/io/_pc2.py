"""PC2 point caches: the format Blender's Mesh Cache modifier plays back.

A PC2 file is a 32-byte little-endian header (``b"POINTCACHE2\\0"``, int32
version 1, int32 point count, float32 start frame, float32 sample rate,
int32 sample count) followed by one block of point count x 3 float32
coordinates per sample.  :class:`PC2Writer` writes it frame by frame, so a
bake never holds every frame in memory, and fills in the sample count when
it closes.
"""

import math
import os
import struct

import numpy as np

from ..errors import InvalidInputError

__all__ = ["PC2Writer", "read_pc2", "MAGIC"]

MAGIC = b"POINTCACHE2\0"
_HEADER = struct.Struct("<12siiffi")
_INT32_MAX = 2**31 - 1
_FLOAT32_MAX = float(np.finfo(np.float32).max)


class PC2Writer:
    """Write samples of ``point_count`` points to an open binary file, in order.

    Use as a context manager; the header's sample count is written at the
    end.  Every sample must have shape (point_count, 3).
    """

    def __init__(self, handle, point_count, start_frame=0.0, sample_rate=1.0):
        # The header stores int32 and float32: anything else could not be read back.
        if (isinstance(point_count, bool) or not isinstance(point_count, (int, np.integer))
                or not 1 <= point_count <= _INT32_MAX):
            raise InvalidInputError(f"a point cache needs a whole number of points in [1, {_INT32_MAX}], "
                                    f"got {point_count}")
        try:
            start_frame, sample_rate = float(start_frame), float(sample_rate)
        except (TypeError, ValueError):
            raise InvalidInputError("start_frame and sample_rate must be numbers") from None
        if not abs(start_frame) <= _FLOAT32_MAX:
            raise InvalidInputError(f"start_frame must be a finite float32, got {start_frame:g}")
        if not 0 < sample_rate <= _FLOAT32_MAX or np.float32(sample_rate) == 0:
            raise InvalidInputError(f"sample_rate must be a positive finite float32, got {sample_rate:g}")
        self.handle, self.point_count = handle, int(point_count)
        self.start_frame, self.sample_rate = start_frame, sample_rate
        self.samples = 0
        self._write_header()

    def _write_header(self):
        self.handle.seek(0)
        self.handle.write(_HEADER.pack(MAGIC, 1, self.point_count, self.start_frame, self.sample_rate, self.samples))

    def write(self, points):
        try:
            points = np.asarray(points)
        except (TypeError, ValueError) as error:
            raise InvalidInputError(f"a sample must be an array of numbers: {error}") from None
        if points.dtype.kind not in "fiu":
            raise InvalidInputError(f"a sample must hold numbers, got dtype {points.dtype}")
        if points.shape != (self.point_count, 3):
            raise InvalidInputError(f"a sample must have shape ({self.point_count}, 3), got {points.shape}")
        # Float32 samples (what a bake hands in) need only the finiteness
        # check; wider ones could also overflow float32 into infinity.
        finite = np.isfinite(points) if points.dtype == np.float32 else np.abs(points) <= _FLOAT32_MAX
        if not np.all(finite):
            raise InvalidInputError("a sample contains NaN, infinite or float32-overflowing coordinates")
        self.handle.seek(0, 2)
        self.handle.write(np.ascontiguousarray(points, dtype="<f4").tobytes())
        self.samples += 1

    def close(self):
        self._write_header()
        self.handle.flush()

    def __enter__(self):
        return self

    def __exit__(self, kind, value, traceback):
        if kind is None:
            self.close()
        return False


def read_pc2(path):
    """(start_frame, sample_rate, samples (samples, points, 3) float32) of a PC2 file.

    The header's counts are checked against the file's size before anything
    is allocated, so a damaged or hostile header claiming billions of points
    is refused instead of exhausting memory.
    """
    with open(path, "rb") as handle:
        header = handle.read(_HEADER.size)
        if len(header) != _HEADER.size:
            raise InvalidInputError(f"{path}: {len(header)} bytes is too short for a PC2 header ({_HEADER.size})")
        magic, version, points, start, rate, samples = _HEADER.unpack(header)
        if magic != MAGIC or version != 1:
            raise InvalidInputError(f"{path}: not a PC2 version 1 file")
        if points < 1 or samples < 0:
            raise InvalidInputError(f"{path}: the header claims {points} points and {samples} samples")
        if not (math.isfinite(start) and math.isfinite(rate) and rate > 0):
            raise InvalidInputError(f"{path}: the header's start frame {start:g} or sample rate {rate:g} is unusable")
        body = os.fstat(handle.fileno()).st_size - _HEADER.size
        expected = samples * points * 3
        if body != expected * 4:
            raise InvalidInputError(f"{path}: holds {body} bytes of samples, the header promises {expected * 4}"
                                    f" ({samples} samples of {points} points)")
        data = np.fromfile(handle, dtype="<f4", count=expected)
    if data.size != expected:
        # The file shrank while it was read.
        raise InvalidInputError(f"{path}: holds {data.size} floats, the header promises {expected}")
    return float(start), float(rate), data.reshape(samples, points, 3)
