"""Standards for moving pictures (B.10): the format table, drop-frame timecode
against published values and 24-hour round trips, colour matrices against the
published BT.601/BT.709 coefficients, and chroma subsampling."""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animtools import camera
from animtools.errors import InvalidInputError

# --- table ------------------------------------------------------------------


def test_table_matches_b10():
    ntsc = camera.standard("NTSC")
    assert ntsc.rate == (30000, 1001) and ntsc.fps == pytest.approx(29.97, abs=1e-4)
    assert ntsc.total_lines == 525 and ntsc.height == 486 and ntsc.interlaced
    assert ntsc.field_rate == pytest.approx(59.94, abs=1e-3)  # Table B.6
    assert ntsc.display_aspect == (4, 3)
    assert ntsc.drop_frame
    for name in ("PAL", "SECAM"):
        entry = camera.standard(name)
        assert entry.total_lines == 625 and (entry.width, entry.height) == (720, 576)
        assert entry.rate == (25, 1) and entry.field_rate == 50 and entry.interlaced
        assert entry.display_aspect == (4, 3) and not entry.drop_frame
    assert camera.standard("film").rate == (24, 1)
    assert camera.standard("NTSC_SQUARE").width == 640  # 480 * 4/3 (B.10)
    hd720 = camera.standard("HD_720P60")
    assert (hd720.width, hd720.height, hd720.interlaced, hd720.display_aspect) == (1280, 720, False, (16, 9))
    hd1080 = camera.standard("hd-1080i")
    assert (hd1080.width, hd1080.height, hd1080.interlaced) == (1920, 1080, True)
    assert hd1080.field_rate == pytest.approx(59.94, abs=1e-3)
    assert camera.standard("HD_720P5994").drop_frame
    assert not camera.standard("HD_1080P24").drop_frame


@pytest.mark.parametrize("name", sorted(camera.STANDARDS))
def test_every_entry_is_consistent(name):
    entry = camera.STANDARDS[name]
    assert entry.name == name
    # Blender: rate = fps / fps_base with an integer fps.
    assert isinstance(entry.blender_fps, int)
    assert entry.blender_fps / entry.blender_fps_base == pytest.approx(entry.fps, rel=1e-15)
    assert min(entry.blender_pixel_aspect) == 1.0
    # Display aspect from raster and pixel shape.
    assert Fraction(entry.width * entry.pixel_aspect[0], entry.height * entry.pixel_aspect[1]) == pytest.approx(
        Fraction(*entry.display_aspect), rel=0.03)
    with pytest.raises(Exception):
        entry.width = 1  # frozen


def test_blender_fps_pairs():
    assert (camera.standard("NTSC").blender_fps, camera.standard("NTSC").blender_fps_base) == (30, pytest.approx(1.001))
    assert camera.standard("HD_720P5994").blender_fps == 60
    assert camera.standard("FILM_23976").blender_fps_base == pytest.approx(1.001)
    assert camera.standard("PAL").blender_fps_base == 1.0


def test_blender_render_settings():
    ntsc = camera.blender_render_settings("NTSC", duration_seconds=10)
    assert (ntsc["resolution_x"], ntsc["resolution_y"]) == (720, 486)
    assert ntsc["pixel_aspect_x"] / ntsc["pixel_aspect_y"] == pytest.approx(10 / 11)
    assert (ntsc["fps"], ntsc["fps_base"]) == (30, pytest.approx(1.001))
    assert ntsc["frame_end"] - ntsc["frame_start"] + 1 == 300  # 299.7 frames, rounded
    pal = camera.blender_render_settings("PAL", duration_seconds=2, frame_start=0)
    assert (pal["frame_start"], pal["frame_end"], pal["pixel_aspect_x"], pal["pixel_aspect_y"]) == (0, 49, 12 / 11, 1.0)
    assert "frame_end" not in camera.blender_render_settings("HD_1080P24")


@pytest.mark.parametrize("duration", [0.0, -1.0, float("nan"), float("inf"), "10", True])
def test_render_settings_refuse_durations_that_are_no_positive_finite_number(duration):
    with pytest.raises(InvalidInputError, match="duration_seconds must be a finite number of seconds > 0"):
        camera.blender_render_settings("PAL", duration_seconds=duration)


def test_render_settings_refuse_a_range_past_the_last_frame():
    # 2 s of PAL from frame 100 is frames 100..149.
    assert camera.blender_render_settings("PAL", 2, frame_start=100, last_frame=149)["frame_end"] == 149
    with pytest.raises(InvalidInputError, match=r"end the range at frame 150, past the last frame 149;"
                                                r" from frame 100 the longest duration is 2 s"):
        camera.blender_render_settings("PAL", 2.04, frame_start=100, last_frame=149)
    with pytest.raises(InvalidInputError, match="frame_start must be a whole number"):
        camera.blender_render_settings("PAL", 2, frame_start=1.5)


def test_rate_from_blender_snaps_single_precision_base():
    base32 = float(np.float32(1.001))
    assert base32 != 1.001
    assert camera.rate_from_blender(30, base32) == (30000, 1001)
    assert camera.rate_from_blender(24, float(np.float32(1.001))) == (24000, 1001)
    assert camera.rate_from_blender(60, base32) == (60000, 1001)
    assert camera.rate_from_blender(25, 1.0) == (25, 1)
    assert camera.rate_from_blender(30, 2.0) == (15, 1)
    assert camera.frame_to_timecode(1800, camera.rate_from_blender(30, base32)) == "00:01:00;02"
    with pytest.raises(InvalidInputError):
        camera.rate_from_blender(0, 1.0)


def test_unknown_standard_raises():
    with pytest.raises(InvalidInputError, match="unknown"):
        camera.standard("VHS")


# --- timecode ----------------------------------------------------------------


@pytest.mark.parametrize(
    "frame, timecode",
    [
        (0, "00:00:00;00"),
        (1799, "00:00:59;29"),
        (1800, "00:01:00;02"),
        (3597, "00:01:59;29"),
        (3598, "00:02:00;02"),
        (17981, "00:09:59;29"),
        (17982, "00:10:00;00"),
        (17983, "00:10:00;01"),
        (19782, "00:11:00;02"),
        (107892, "01:00:00;00"),
        (2589407, "23:59:59;29"),
    ],
)
def test_drop_frame_known_values_2997(frame, timecode):
    assert camera.frame_to_timecode(frame, "NTSC") == timecode
    assert camera.timecode_to_frame(timecode, "NTSC") == frame


def test_drop_frame_5994_and_non_drop():
    assert camera.frame_to_timecode(3600, (60000, 1001)) == "00:01:00;04"
    assert camera.frame_to_timecode(35964, 59.94) == "00:10:00;00"
    assert camera.frame_to_timecode(1800, "NTSC", drop_frame=False) == "00:01:00:00"
    assert camera.frame_to_timecode(86400 * 24 - 1, 24) == "23:59:59:23"
    assert camera.frame_to_timecode(90001, "PAL") == "01:00:00:01"
    assert camera.frame_to_timecode(-25, 25) == "-00:00:01:00"
    assert camera.timecode_to_frame("01:00:00:01", 25) == 90001
    assert camera.frame_to_seconds(30000, "NTSC") == pytest.approx(1001.0)
    with pytest.raises(InvalidInputError, match="drop-frame"):
        camera.frame_to_timecode(10, 25, drop_frame=True)


def test_dropped_labels_do_not_exist():
    with pytest.raises(InvalidInputError, match="drop-frame"):
        camera.timecode_to_frame("00:01:00;00", "NTSC")
    with pytest.raises(InvalidInputError, match="drop-frame"):
        camera.timecode_to_frame("00:01:00;03", 59.94)
    assert camera.timecode_to_frame("00:10:00;00", "NTSC") == 17982
    with pytest.raises(InvalidInputError):
        camera.timecode_to_frame("00:61:00:00", 25)
    with pytest.raises(InvalidInputError):
        camera.timecode_to_frame("1 hour", 25)


@pytest.mark.parametrize("rate, drop", [((24, 1), False), ((24000, 1001), False), ((25, 1), False),
                                        ((30000, 1001), True), ((30000, 1001), False), ((30, 1), False),
                                        ((50, 1), False), ((60000, 1001), True), ((60, 1), False)])
def test_round_trip_over_24_hours(rate, drop):
    base = round(rate[0] / rate[1])
    dropped = 2 * base // 30 if drop else 0
    # Every label from 00:00:00:00 to 23:59:59:(base - 1).
    frames = np.arange(144 * (600 * base - 9 * dropped))
    h, m, s, f = camera.frames_to_timecode_fields(frames, rate, drop)
    np.testing.assert_array_equal(camera.timecode_fields_to_frames(h, m, s, f, rate, drop), frames)
    # Labels increase strictly (no label used twice) and stay within a day.
    label = ((h * 60 + m) * 60 + s) * base + f
    assert np.all(np.diff(label) > 0)
    assert (h[-1], m[-1], s[-1], f[-1]) == (23, 59, 59, base - 1)
    if drop:
        minute_start = (s == 0) & (m % 10 != 0)
        assert f[minute_start].min() == dropped
        # Drop-frame labels stay within ~0.15 s of wall-clock time: drift
        # builds up within each ten minutes, and 0.0864 s remains per day.
        wall = frames * rate[1] / rate[0]
        error = label / base - wall
        assert np.max(np.abs(error)) < 0.15
        assert error[-1] == pytest.approx(0.0864, abs=1e-3)


@settings(deadline=None, max_examples=50)
@given(st.integers(0, 10_000_000), st.sampled_from(["NTSC", "HD_720P5994", "PAL", "FILM", "HD_1080P2997"]))
def test_string_round_trip(frame, name):
    assert camera.timecode_to_frame(camera.frame_to_timecode(frame, name), name) == frame


# --- colour -------------------------------------------------------------------


def test_eq_b170_luminance_and_yuv():
    rgb = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1], [0.2, 0.5, 0.7]])
    yuv = camera.rgb_to_yuv(rgb)
    np.testing.assert_allclose(yuv[:, 0], 0.299 * rgb[:, 0] + 0.587 * rgb[:, 1] + 0.114 * rgb[:, 2])
    np.testing.assert_allclose(yuv[3], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(yuv[2, 1], 0.436, atol=1e-12)  # U max
    np.testing.assert_allclose(yuv[0, 2], 0.615, atol=1e-12)  # V max
    np.testing.assert_allclose(yuv[:, 1], 0.492 * (rgb[:, 2] - yuv[:, 0]), rtol=1e-3, atol=1e-12)
    np.testing.assert_allclose(yuv[:, 2], 0.877 * (rgb[:, 0] - yuv[:, 0]), rtol=1e-3, atol=1e-12)
    np.testing.assert_allclose(camera.yuv_to_rgb(yuv), rgb, atol=1e-14)


# Published 8-bit studio-range coefficients (ITU-R BT.601, BT.709; R'G'B' in [0, 1]).
PUBLISHED = {
    "BT.601": [[65.481, 128.553, 24.966], [-37.797, -74.203, 112.0], [112.0, -93.786, -18.214]],
    "BT.709": [[46.559, 156.629, 15.812], [-25.664, -86.336, 112.0], [112.0, -101.730, -10.270]],
}


@pytest.mark.parametrize("name", ["BT.601", "BT.709"])
def test_studio_range_matches_published_coefficients(name):
    rgb = np.random.default_rng(0).uniform(0, 1, (200, 3))
    expected = np.array([16.0, 128.0, 128.0]) + rgb @ np.array(PUBLISHED[name]).T
    np.testing.assert_allclose(camera.rgb_to_ycbcr(rgb, name), expected, atol=2e-3)
    np.testing.assert_allclose(camera.rgb_to_ycbcr([1, 1, 1], name), [235, 128, 128], atol=1e-12)
    np.testing.assert_allclose(camera.rgb_to_ycbcr([0, 0, 0], name), [16, 128, 128], atol=1e-12)


def test_full_range_matches_jfif():
    rgb = np.random.default_rng(1).uniform(0, 1, (100, 3))
    r, g, b = (255 * rgb).T
    expected = np.stack((0.299 * r + 0.587 * g + 0.114 * b,
                         128 - 0.168736 * r - 0.331264 * g + 0.5 * b,
                         128 + 0.5 * r - 0.418688 * g - 0.081312 * b), axis=1)
    np.testing.assert_allclose(camera.rgb_to_ycbcr(rgb, "BT.601", "full"), expected, atol=1e-4)
    ten_bit = camera.rgb_to_ycbcr([1, 1, 1], "BT.709", "studio", bits=10)
    np.testing.assert_allclose(ten_bit, [940, 512, 512])


@settings(deadline=None, max_examples=50)
@given(st.lists(st.floats(0, 1), min_size=3, max_size=3), st.sampled_from(["BT.601", "BT.709"]),
       st.sampled_from(["full", "studio"]), st.sampled_from([8, 10, 12]))
def test_ycbcr_round_trip(rgb, name, value_range, bits):
    codes = camera.rgb_to_ycbcr(rgb, name, value_range, bits)
    np.testing.assert_allclose(camera.ycbcr_to_rgb(codes, name, value_range, bits), rgb, atol=1e-12)


def test_ycbcr_matrix_rows():
    for name, (kr, kb) in (("BT.601", (0.299, 0.114)), ("BT.709", (0.2126, 0.0722))):
        m = camera.ycbcr_matrix(name)
        np.testing.assert_allclose(m[0], [kr, 1 - kr - kb, kb])
        np.testing.assert_allclose(m @ [1, 1, 1], [1, 0, 0], atol=1e-15)
        np.testing.assert_allclose(m[1, 2], 0.5)
        np.testing.assert_allclose(m[2, 0], 0.5)
    with pytest.raises(InvalidInputError):
        camera.ycbcr_matrix("BT.2020")
    with pytest.raises(InvalidInputError):
        camera.rgb_to_ycbcr([0, 0, 0], value_range="wide")


# --- chroma subsampling ------------------------------------------------------------


@pytest.mark.parametrize("scheme, shape", [("4:2:2", (4, 3)), ("4:2:0", (3, 3)), ("4:1:1", (4, 2))])
def test_subsampling_shapes_and_constant_blocks(scheme, shape):
    rows, columns = camera.CHROMA_SCHEMES[scheme]
    rng = np.random.default_rng(2)
    blocks = rng.uniform(0, 1, shape + (2,))
    image = np.empty((shape[0] * rows, shape[1] * columns, 3))
    image[..., 0] = rng.uniform(0, 1, image.shape[:2])
    image[..., 1:] = np.repeat(np.repeat(blocks, rows, axis=0), columns, axis=1)
    y, cb, cr = camera.subsample_chroma(image, scheme)
    assert cb.shape == shape and cr.shape == shape
    np.testing.assert_array_equal(y, image[..., 0])
    np.testing.assert_allclose(cb, blocks[..., 0], atol=1e-15)
    np.testing.assert_allclose(cr, blocks[..., 1], atol=1e-15)
    np.testing.assert_allclose(camera.upsample_chroma(y, cb, cr, scheme), image, atol=1e-15)


@pytest.mark.parametrize("scheme", ["4:2:2", "4:2:0", "4:1:1"])
def test_subsampling_averages_blocks_and_keeps_mean(scheme):
    rng = np.random.default_rng(3)
    image = rng.uniform(0, 1, (8, 16, 3))
    y, cb, cr = camera.subsample_chroma(image, scheme)
    rows, columns = camera.CHROMA_SCHEMES[scheme]
    assert cb[0, 0] == pytest.approx(image[:rows, :columns, 1].mean())
    assert cb.size * rows * columns == 8 * 16
    np.testing.assert_allclose([cb.mean(), cr.mean()], image[..., 1:].reshape(-1, 2).mean(axis=0))
    rebuilt = camera.upsample_chroma(y, cb, cr, scheme)
    np.testing.assert_allclose(rebuilt[..., 1:].reshape(-1, 2).mean(axis=0), image[..., 1:].reshape(-1, 2).mean(axis=0))
    # Subsampling twice changes nothing more.
    again = camera.subsample_chroma(rebuilt, scheme)
    np.testing.assert_allclose(again[1], cb)


def test_partial_edge_blocks():
    image = np.zeros((3, 5, 3))
    image[..., 1] = np.arange(15).reshape(3, 5)
    y, cb, cr = camera.subsample_chroma(image, "4:2:0")
    assert cb.shape == (2, 3)
    assert cb[1, 2] == 14.0  # lone corner pixel
    assert cb[0, 2] == pytest.approx((4 + 9) / 2)
    assert camera.upsample_chroma(y, cb, cr, "4:2:0").shape == (3, 5, 3)
    with pytest.raises(InvalidInputError, match="scheme"):
        camera.subsample_chroma(image, "4:4:0")
    with pytest.raises(InvalidInputError):
        camera.upsample_chroma(y, cb[:1], cr, "4:2:0")
