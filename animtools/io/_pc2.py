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
from typing import BinaryIO

import numpy as np
import numpy.typing as npt

from ..errors import InvalidInputError

__all__ = ["PC2Writer", "read_pc2", "MAGIC"]

MAGIC = b"POINTCACHE2\0"
"""The 12 bytes a PC2 file starts with."""
_HEADER = struct.Struct("<12siiffi")
_INT32_MAX = 2**31 - 1
_FLOAT32_MAX = float(np.finfo(np.float32).max)


class PC2Writer:
    """Write a PC2 point cache sample by sample.

    Use it as a context manager: the header is written at once and its
    sample count filled in when the block ends without an exception (or on
    :meth:`close`), so a bake never holds every frame in memory.  The
    header stores int32 and float32, so the arguments are checked against
    what it can hold.

    Parameters
    ----------
    handle : binary file
        Open for writing and seekable, e.g. ``open(path, "wb")`` or an
        ``io.BytesIO``; the caller closes it.
    point_count : int
        Points per sample, from 1 to 2**31 - 1.
    start_frame : float, optional
        Frame of the first sample, a finite float32.
    sample_rate : float, optional
        Frames between samples, a positive finite float32.

    Attributes
    ----------
    handle, point_count, start_frame, sample_rate
        The arguments, the numbers as int and float.
    samples : int
        Samples written so far.

    Raises
    ------
    InvalidInputError
        If ``point_count``, ``start_frame`` or ``sample_rate`` cannot be
        stored in the header.

    See Also
    --------
    read_pc2

    Examples
    --------
    >>> import io
    >>> import numpy as np
    >>> from animtools.io import PC2Writer
    >>> buffer = io.BytesIO()
    >>> with PC2Writer(buffer, point_count=2, start_frame=1.0) as writer:
    ...     writer.write([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    ...     writer.write([[0.0, 0.5, 0.0], [1.0, 0.5, 0.0]])
    >>> writer.samples, len(buffer.getvalue())
    (2, 80)
    >>> buffer.getvalue()[:12]
    b'POINTCACHE2\\x00'
    """

    def __init__(self, handle: BinaryIO, point_count: int, start_frame: float = 0.0,
                 sample_rate: float = 1.0) -> None:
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

    def write(self, points: npt.ArrayLike) -> None:
        """Append one sample.

        Parameters
        ----------
        points : (point_count, 3) array_like
            Positions, stored as little-endian float32.

        Raises
        ------
        InvalidInputError
            If the shape is wrong, the values are not numbers, or one is
            NaN, infinite or beyond float32's range.
        """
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

    def close(self) -> None:
        """Write the final sample count into the header and flush (the handle stays open)."""
        self._write_header()
        self.handle.flush()

    def __enter__(self) -> "PC2Writer":
        return self

    def __exit__(self, kind, value, traceback) -> bool:
        if kind is None:
            self.close()
        return False


def read_pc2(path: str | os.PathLike) -> tuple[float, float, np.ndarray]:
    """Read a PC2 point cache.

    The header's counts are checked against the file's size before anything
    is allocated, so a damaged or hostile header claiming billions of points
    is refused instead of exhausting memory.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    start_frame : float
        Frame of the first sample.
    sample_rate : float
        Frames between samples.
    samples : (samples, points, 3) numpy.ndarray
        The positions, float32.

    Raises
    ------
    InvalidInputError
        If the file is not a PC2 version 1 file, its header is unusable, or
        its size does not match the header.
    OSError
        If the file cannot be opened.

    See Also
    --------
    PC2Writer

    Examples
    --------
    >>> import os
    >>> import tempfile
    >>> from animtools.io import PC2Writer, read_pc2
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = os.path.join(folder, "wave.pc2")
    ...     with open(path, "wb") as handle, PC2Writer(handle, 1, start_frame=10.0, sample_rate=0.5) as writer:
    ...         for frame in range(3):
    ...             writer.write([[0.0, 0.0, 0.25 * frame]])
    ...     start, rate, samples = read_pc2(path)
    >>> start, rate, samples.shape, samples.dtype.name
    (10.0, 0.5, (3, 1, 3), 'float32')
    >>> samples[:, 0, 2].tolist()
    [0.0, 0.25, 0.5]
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
