"""PC2 point caches: the format Blender's Mesh Cache modifier plays back.

A PC2 file is a 32-byte little-endian header (``b"POINTCACHE2\\0"``, int32
version 1, int32 point count, float32 start frame, float32 sample rate,
int32 sample count) followed by one block of point count x 3 float32
coordinates per sample.  :class:`PC2Writer` writes it frame by frame, so a
bake never holds every frame in memory, and fills in the sample count when
it closes.
"""

import struct

import numpy as np

from .errors import InvalidInputError

__all__ = ["PC2Writer", "read_pc2", "MAGIC"]

MAGIC = b"POINTCACHE2\0"
_HEADER = struct.Struct("<12siiffi")


class PC2Writer:
    """Write samples of ``point_count`` points to an open binary file, in order.

    Use as a context manager; the header's sample count is written at the
    end.  Every sample must have shape (point_count, 3).
    """

    def __init__(self, handle, point_count, start_frame=0.0, sample_rate=1.0):
        if int(point_count) != point_count or point_count < 1:
            raise InvalidInputError(f"a point cache needs at least one point, got {point_count!r}")
        if not sample_rate > 0:
            raise InvalidInputError(f"sample_rate must be positive, got {sample_rate!r}")
        self.handle, self.point_count = handle, int(point_count)
        self.start_frame, self.sample_rate = float(start_frame), float(sample_rate)
        self.samples = 0
        self._write_header()

    def _write_header(self):
        self.handle.seek(0)
        self.handle.write(_HEADER.pack(MAGIC, 1, self.point_count, self.start_frame, self.sample_rate, self.samples))

    def write(self, points):
        points = np.asarray(points)
        if points.shape != (self.point_count, 3):
            raise InvalidInputError(f"a sample must have shape ({self.point_count}, 3), got {points.shape}")
        if not np.all(np.isfinite(points)):
            raise InvalidInputError("a sample contains NaN or infinite coordinates")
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
    """(start_frame, sample_rate, samples (samples, points, 3) float32) of a PC2 file."""
    with open(path, "rb") as handle:
        header = handle.read(_HEADER.size)
        if len(header) != _HEADER.size:
            raise InvalidInputError(f"{path}: too short for a PC2 header")
        magic, version, points, start, rate, samples = _HEADER.unpack(header)
        if magic != MAGIC or version != 1:
            raise InvalidInputError(f"{path}: not a PC2 version 1 file")
        data = np.frombuffer(handle.read(), dtype="<f4")
    if data.size != samples * points * 3:
        raise InvalidInputError(f"{path}: holds {data.size} floats, the header promises {samples * points * 3}")
    return start, rate, data.reshape(samples, points, 3)
