"""PC2 point caches: the format Blender's Mesh Cache modifier plays back.

A PC2 file is a 32-byte little-endian header (``b"POINTCACHE2\\0"``, int32
version 1, int32 point count, float32 start frame, float32 sample rate,
int32 sample count) followed by one block of point count x 3 float32
coordinates per sample.  :class:`PC2Writer` writes it frame by frame, so a
bake never holds every frame in memory, and fills in the sample count when
it closes.  :func:`merge_pc2` joins the part files of a bake split into
frame chunks (a render farm's tasks) into the one cache a single bake of the
same frames writes, byte for byte.
"""

import math
import os
import struct
from collections.abc import Sequence
from typing import BinaryIO, NamedTuple

import numpy as np
import numpy.typing as npt

from ..errors import InvalidInputError

__all__ = ["PC2Writer", "PC2Header", "read_pc2", "read_pc2_header", "merge_pc2", "MAGIC"]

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


class PC2Header(NamedTuple):
    """What a PC2 file's header says, checked against the file's size.

    Attributes
    ----------
    point_count : int
        Points per sample.
    start_frame : float
        Frame of the first sample.
    sample_rate : float
        Frames between samples.
    samples : int
        Samples in the file.

    Examples
    --------
    >>> from animtools.io import PC2Header
    >>> header = PC2Header(point_count=8, start_frame=1.0, sample_rate=1.0, samples=50)
    >>> header.frames()
    (1.0, 50.0)
    """

    point_count: int
    start_frame: float
    sample_rate: float
    samples: int

    def frames(self) -> tuple[float, float]:
        """(first, last) frame the samples stand for; ``last`` is before ``first`` when there are none."""
        return self.start_frame, self.start_frame + (self.samples - 1) * self.sample_rate


def _checked_header(handle: BinaryIO, path) -> PC2Header:
    """The header of the open file ``handle`` (positioned at 0), refused unless the file's size matches it."""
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
    expected = samples * points * 12
    if body != expected:
        raise InvalidInputError(f"{path}: holds {body} bytes of samples, the header promises {expected}"
                                f" ({samples} samples of {points} points)")
    return PC2Header(points, float(start), float(rate), samples)


def read_pc2_header(path: str | os.PathLike) -> PC2Header:
    """Read and check a PC2 file's header without reading its samples.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    PC2Header
        The point count, start frame, sample rate and sample count.

    Raises
    ------
    InvalidInputError
        If the file is not a PC2 version 1 file, its header is unusable, or
        its size does not match the header.
    OSError
        If the file cannot be opened.

    Examples
    --------
    >>> import os
    >>> import tempfile
    >>> from animtools.io import PC2Writer, read_pc2_header
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = os.path.join(folder, "part.pc2")
    ...     with open(path, "wb") as handle, PC2Writer(handle, 2, start_frame=11.0) as writer:
    ...         for frame in range(5):
    ...             writer.write([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    ...     header = read_pc2_header(path)
    >>> header.point_count, header.samples, header.frames()
    (2, 5, (11.0, 15.0))
    """
    with open(path, "rb") as handle:
        return _checked_header(handle, path)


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
        header = _checked_header(handle, path)
        expected = header.samples * header.point_count * 3
        data = np.fromfile(handle, dtype="<f4", count=expected)
    if data.size != expected:
        # The file shrank while it was read.
        raise InvalidInputError(f"{path}: holds {data.size} floats, the header promises {expected}")
    return header.start_frame, header.sample_rate, data.reshape(header.samples, header.point_count, 3)


#: Bytes copied at a time when parts are joined (one reused buffer): a 100k-vertex cache has 1.2 MB per sample.
_COPY_BLOCK = 1 << 20
#: How far (in samples) a part's start may sit off the sample grid and still be on it (float32 headers).
_GRID_TOLERANCE = 1e-3


def _frame_span(header: PC2Header) -> str:
    first, last = header.frames()
    return f"frames {first:g}-{last:g}"


def _checked_parts(parts, point_count, sample_rate):
    """(path, header) of every part in frame order, refused unless they agree with each other."""
    if not parts:
        raise InvalidInputError("no part files to merge")
    headers = []
    for path in parts:
        header = read_pc2_header(path)
        if header.samples == 0:
            raise InvalidInputError(f"{path}: holds no samples")
        headers.append((os.fspath(path), header))
    headers.sort(key=lambda entry: entry[1].start_frame)
    first_path, first = headers[0]
    points = first.point_count if point_count is None else point_count
    rate = first.sample_rate if sample_rate is None else sample_rate
    for path, header in headers:
        if header.point_count != points:
            source = f"{first_path} has" if point_count is None else "expected"
            raise InvalidInputError(f"{path}: {header.point_count} points per sample, {source} {points}")
        if header.sample_rate != np.float32(rate):
            source = f"{first_path} has" if sample_rate is None else "expected"
            raise InvalidInputError(f"{path}: sample rate {header.sample_rate:g} frames, {source} {rate:g}")
    return headers


def _check_tiling(headers, frame_start, frame_end):
    """Refuse parts that leave a gap, overlap, or do not cover frame_start..frame_end exactly."""
    origin_path, origin = headers[0]
    rate = origin.sample_rate
    if frame_start is not None and origin.start_frame != np.float32(frame_start):
        raise InvalidInputError(f"{origin_path} starts at frame {origin.start_frame:g}, "
                                f"not at the first frame {frame_start:g}: the parts before it are missing")
    covered = 0
    previous_path, previous = origin_path, origin
    for path, header in headers:
        offset = (header.start_frame - origin.start_frame) / rate
        index = round(offset)
        if abs(offset - index) > _GRID_TOLERANCE:
            raise InvalidInputError(f"{path}: starts at frame {header.start_frame:g}, between the samples of "
                                    f"{origin_path} (one every {rate:g} frames)")
        if index < covered:
            raise InvalidInputError(f"{path} ({_frame_span(header)}) overlaps {previous_path} "
                                    f"({_frame_span(previous)})")
        if index > covered:
            gap_start = origin.start_frame + covered * rate
            raise InvalidInputError(f"frames {gap_start:g}-{header.start_frame - rate:g} are missing between "
                                    f"{previous_path} and {path}")
        covered += header.samples
        previous_path, previous = path, header
    last = origin.start_frame + (covered - 1) * rate
    if frame_end is not None and last != np.float32(frame_end):
        where = "beyond" if last > frame_end else "before"
        raise InvalidInputError(f"{previous_path} ends at frame {last:g}, {where} the last frame {frame_end:g}"
                                + (": the parts after it are missing" if last < frame_end else ""))
    return covered


def _copy_samples(path, header, destination, buffer):
    view = memoryview(buffer)
    with open(path, "rb", buffering=0) as source:
        source.seek(_HEADER.size)
        remaining = header.samples * header.point_count * 12
        while remaining:
            count = source.readinto(view[:min(remaining, len(view))])
            if not count:
                raise InvalidInputError(f"{path}: shrank while it was merged")
            destination.write(view[:count])
            remaining -= count


def merge_pc2(parts: Sequence[str | os.PathLike], destination: BinaryIO, *, frame_start: float | None = None,
              frame_end: float | None = None, point_count: int | None = None,
              sample_rate: float | None = None) -> PC2Header:
    """Join PC2 part files, each a run of consecutive samples, into one cache.

    Every part is checked before a byte is written: each must be a valid PC2
    file with samples, all must have the same point count and sample rate,
    and together, in frame order, they must follow each other with no gap
    and no overlap (and cover ``frame_start``..``frame_end`` exactly when
    those are given).  The result is the header of the first part with the
    total sample count, then every part's samples in frame order: the bytes
    a single writer of all those samples would have written.  Parts are
    copied in blocks, so a cache larger than memory merges too.

    Parameters
    ----------
    parts : sequence of str or os.PathLike
        The part files, in any order.
    destination : binary file
        Open for writing, e.g. ``open(path, "wb")``; the caller closes it.
    frame_start, frame_end : float, optional
        The first and last frame the merged cache must hold.
    point_count : int, optional
        The point count every part must have (the mesh's vertex count);
        by default the first part's.
    sample_rate : float, optional
        The frames between samples every part must have; by default the
        first part's.

    Returns
    -------
    PC2Header
        The merged cache's header.

    Raises
    ------
    InvalidInputError
        Naming the part: a file that is not a valid PC2 cache or holds no
        samples, a point count or sample rate that differs, parts that
        overlap or leave a gap, or frames outside ``frame_start``..``frame_end``.
    OSError
        If a part cannot be read or the destination written.

    See Also
    --------
    PC2Writer, read_pc2_header

    Examples
    --------
    >>> import io, os, tempfile
    >>> from animtools.io import PC2Writer, merge_pc2
    >>> def write(path, start, count):
    ...     with open(path, "wb") as handle, PC2Writer(handle, 1, start_frame=start) as writer:
    ...         for frame in range(start, start + count):
    ...             writer.write([[float(frame), 0.0, 0.0]])
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     names = [os.path.join(folder, name) for name in ("b.pc2", "a.pc2")]
    ...     write(names[0], 4, 3)   # frames 4-6
    ...     write(names[1], 1, 3)   # frames 1-3
    ...     merged = io.BytesIO()
    ...     header = merge_pc2(names, merged, frame_start=1, frame_end=6)
    ...     whole = io.BytesIO()
    ...     with PC2Writer(whole, 1, start_frame=1) as writer:
    ...         for frame in range(1, 7):
    ...             writer.write([[float(frame), 0.0, 0.0]])
    >>> header.samples, header.frames(), merged.getvalue() == whole.getvalue()
    (6, (1.0, 6.0), True)
    """
    headers = _checked_parts(parts, point_count, sample_rate)
    samples = _check_tiling(headers, frame_start, frame_end)
    first = headers[0][1]
    merged = PC2Header(first.point_count, first.start_frame, first.sample_rate, samples)
    destination.write(_HEADER.pack(MAGIC, 1, merged.point_count, merged.start_frame, merged.sample_rate, samples))
    buffer = bytearray(_COPY_BLOCK)
    for path, header in headers:
        _copy_samples(path, header, destination, buffer)
    destination.flush()
    return merged
