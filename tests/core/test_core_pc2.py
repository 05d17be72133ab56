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


# ---- merge_pc2: part files of a bake split into frame chunks ----

from animtools.io import PC2Header, merge_pc2, read_pc2_header  # noqa: E402


def write_part(path, start, samples, points=3, rate=1.0, seed=0):
    """A part holding frames start, start + rate, ...; sample k of the whole run is a function of its frame."""
    with open(path, "wb") as handle, PC2Writer(handle, points, start_frame=start, sample_rate=rate) as writer:
        for index in range(samples):
            frame = start + index * rate
            writer.write(np.random.default_rng([seed, int(frame * 1000) + 10**6]).normal(size=(points, 3)))
    return path


@settings(max_examples=40, deadline=None)
@given(first=st.integers(-50, 50), total=st.integers(1, 30), cuts=st.sets(st.integers(1, 29), max_size=6),
       order=st.randoms(use_true_random=False))
def test_merged_parts_are_byte_identical_to_one_writer_of_all_frames(tmp_path_factory, first, total, cuts, order):
    folder = tmp_path_factory.mktemp("parts")
    whole = write_part(folder / "whole.pc2", first, total)
    bounds = [0] + sorted(cut for cut in cuts if cut < total) + [total]
    parts = [write_part(folder / f"part{index}.pc2", first + start, end - start)
             for index, (start, end) in enumerate(zip(bounds, bounds[1:]))]
    order.shuffle(parts)
    merged = io.BytesIO()
    header = merge_pc2(parts, merged, frame_start=first, frame_end=first + total - 1, point_count=3)
    assert merged.getvalue() == whole.read_bytes()
    assert header == PC2Header(3, float(first), 1.0, total) == read_pc2_header(whole)


def test_fractional_sample_rates_merge_on_their_grid(tmp_path):
    whole = write_part(tmp_path / "whole.pc2", 1.0, 8, rate=0.25)
    parts = [write_part(tmp_path / "a.pc2", 1.0, 3, rate=0.25), write_part(tmp_path / "b.pc2", 1.75, 5, rate=0.25)]
    merged = io.BytesIO()
    merge_pc2(parts, merged, frame_start=1.0, frame_end=2.75)
    assert merged.getvalue() == whole.read_bytes()


@pytest.mark.parametrize("layout, expected, culprit", [
    # (start, samples[, points, rate]) of each part; the message and the part it names
    ([(1, 5), (7, 4)], "frames 6-6 are missing between", "b.pc2"),
    ([(1, 5), (5, 6)], "overlaps", "b.pc2"),
    ([(1, 5), (1, 5)], "overlaps", ".pc2"),
    ([(1, 5), (6, 5, 4)], "4 points per sample", "b.pc2"),
    ([(1, 5), (6, 5, 3, 2.0)], "sample rate 2 frames", "b.pc2"),
    ([(1, 5), (6, 0)], "holds no samples", "b.pc2"),
    ([(2, 5), (7, 4)], "not at the first frame 1", "a.pc2"),
    ([(1, 5), (6, 4)], "ends at frame 9, before the last frame 10", "b.pc2"),
    ([(1, 5), (6, 6)], "ends at frame 11, beyond the last frame 10", "b.pc2"),
])
def test_merge_refuses_missing_overlapping_or_mismatched_parts_naming_the_part(tmp_path, layout, expected, culprit):
    parts = []
    for name, entry in zip("ab", layout):
        start, samples, points, rate = (*entry, 3, 1.0)[:4] if len(entry) == 2 else (*entry, 1.0)[:4]
        parts.append(write_part(tmp_path / f"{name}.pc2", start, samples, points=points, rate=rate))
    merged = io.BytesIO()
    with pytest.raises(InvalidInputError, match=expected) as error:
        merge_pc2(parts, merged, frame_start=1, frame_end=10)
    assert culprit in str(error.value)
    assert merged.getvalue() == b"", "nothing is written before every part is checked"


def test_merge_refuses_a_part_with_the_wrong_vertex_count_or_a_damaged_part(tmp_path):
    good = write_part(tmp_path / "a.pc2", 1, 5)
    with pytest.raises(InvalidInputError, match=r"a\.pc2: 3 points per sample, expected 42"):
        merge_pc2([good], io.BytesIO(), point_count=42)
    damaged = tmp_path / "b.pc2"
    damaged.write_bytes(write_part(tmp_path / "c.pc2", 6, 5).read_bytes()[:-1])
    with pytest.raises(InvalidInputError, match=r"b\.pc2: holds .* header promises"):
        merge_pc2([good, damaged], io.BytesIO())
    with pytest.raises(InvalidInputError, match="no part files"):
        merge_pc2([], io.BytesIO())


def test_merge_copies_in_blocks_instead_of_loading_the_cache(tmp_path):
    points = 100_000  # 1.2 MB per sample, 24 MB in all
    parts = [write_part(tmp_path / f"{index}.pc2", 1 + 10 * index, 10, points=points) for index in range(2)]
    with open(tmp_path / "merged.pc2", "wb") as handle:
        tracemalloc.start()
        try:
            merge_pc2(parts, handle)
            _, peak = tracemalloc.get_traced_memory()
        finally:
            tracemalloc.stop()
    assert (tmp_path / "merged.pc2").stat().st_size == 32 + 20 * points * 12
    assert peak < 4 << 20
