"""PC2 point caches: round trips, and hostile or damaged files refused before any large allocation."""

import io
import math
import struct
import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animtools.io import MAGIC, PC2Writer, read_pc2
from animtools.errors import InvalidInputError

HEADER = struct.Struct("<12siiffi")


def header(points, samples, start=1.0, rate=1.0, magic=MAGIC, version=1):
    return HEADER.pack(magic, version, points, start, rate, samples)


def write_file(tmp_path, data, name="cache.pc2"):
    path = tmp_path / name
    path.write_bytes(data)
    return path


@settings(max_examples=25)
@given(points=st.integers(1, 40), samples=st.integers(0, 6), start=st.integers(-1000, 1000),
       seed=st.integers(0, 2**32 - 1))
def test_written_samples_read_back_exactly(tmp_path_factory, points, samples, start, seed):
    frames = np.random.default_rng(seed).normal(size=(samples, points, 3)).astype(np.float32)
    path = tmp_path_factory.mktemp("pc2") / "round.pc2"
    with open(path, "wb") as handle, PC2Writer(handle, points, start_frame=start) as writer:
        for frame in frames:
            writer.write(frame)
    read_start, rate, read = read_pc2(path)
    assert (read_start, rate) == (start, 1.0)
    assert read.shape == (samples, points, 3)
    np.testing.assert_array_equal(read, frames)
    # The layout is the format's, byte for byte: header, then float32 triples.
    assert path.read_bytes() == header(points, samples, float(start)) + frames.astype("<f4").tobytes()


def test_a_header_claiming_billions_of_points_is_refused_without_allocating(tmp_path):
    # 2^31 - 1 points x 2^31 - 1 samples would be 5e19 bytes; the file holds 12.
    path = write_file(tmp_path, header(2**31 - 1, 2**31 - 1) + b"\0" * 12)
    tracemalloc.start()
    try:
        with pytest.raises(InvalidInputError, match="header promises"):
            read_pc2(path)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 1 << 20


@pytest.mark.parametrize("points, samples, body", [
    (-1, -1, 12),      # negative counts whose product matches the body
    (-2, -1, 24),
    (0, 5, 0),         # no points
    (3, -2, 0),
])
def test_negative_or_zero_counts_are_refused(tmp_path, points, samples, body):
    path = write_file(tmp_path, header(points, samples) + b"\0" * body)
    with pytest.raises(InvalidInputError, match="claims"):
        read_pc2(path)


@pytest.mark.parametrize("start, rate", [(math.nan, 1.0), (math.inf, 1.0), (0.0, 0.0), (0.0, -1.0),
                                         (0.0, math.nan), (0.0, math.inf)])
def test_unusable_start_frame_or_rate_is_refused(tmp_path, start, rate):
    path = write_file(tmp_path, header(1, 1, start, rate) + b"\0" * 12)
    with pytest.raises(InvalidInputError, match="start frame"):
        read_pc2(path)


@pytest.mark.parametrize("data, message", [
    (b"", "too short"),
    (MAGIC + b"\1\0\0", "too short"),
    (header(1, 1, magic=b"POINTCACHE3\0") + b"\0" * 12, "not a PC2"),
    (header(1, 1, version=2) + b"\0" * 12, "not a PC2"),
    (header(2, 3) + b"\0" * (2 * 3 * 12 - 1), "header promises"),     # truncated mid-float
    (header(2, 3) + b"\0" * (2 * 3 * 12 + 12), "header promises"),    # trailing bytes
])
def test_damaged_files_are_refused(tmp_path, data, message):
    with pytest.raises(InvalidInputError, match=message):
        read_pc2(write_file(tmp_path, data))


@pytest.mark.parametrize("kwargs", [
    {"point_count": 0}, {"point_count": -3}, {"point_count": 2.5}, {"point_count": math.nan},
    {"point_count": 2**31}, {"point_count": True}, {"point_count": "4"},
    {"point_count": 4, "start_frame": math.nan}, {"point_count": 4, "start_frame": 1e39},
    {"point_count": 4, "sample_rate": 0.0}, {"point_count": 4, "sample_rate": -1.0},
    {"point_count": 4, "sample_rate": math.inf}, {"point_count": 4, "sample_rate": 1e-50},
    {"point_count": 4, "start_frame": "soon"},
])
def test_writer_refuses_headers_it_could_not_write_or_read_back(kwargs):
    with pytest.raises(InvalidInputError):
        PC2Writer(io.BytesIO(), **kwargs)


@pytest.mark.parametrize("sample", [
    np.full((2, 3), np.nan), np.full((2, 3), np.inf, dtype=np.float32), np.full((2, 3), 1e39),
    [[1, 2, 3], [4, 5]], np.array([["a"] * 3] * 2), np.zeros((3, 3)), np.zeros((2, 3, 1)),
])
def test_writer_refuses_samples_it_would_store_wrongly(sample):
    writer = PC2Writer(io.BytesIO(), 2)
    with pytest.raises(InvalidInputError):
        writer.write(sample)
    assert writer.samples == 0
