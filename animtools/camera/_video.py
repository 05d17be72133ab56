"""Standards for moving pictures of Parent's Appendix B.10.

* A table of film and video formats (:data:`STANDARDS`, :func:`standard`):
  raster size, pixel aspect, frame rate as an exact fraction, scan lines and
  interlace (Table B.6), with the ``fps`` / ``fps_base`` pair Blender stores
  (``rate = fps / fps_base``, NTSC ``30 / 1.001``).
* Frame <-> SMPTE timecode, with drop-frame timecode for 29.97 and 59.94 fps.
* RGB to YUV (Eq. B.170 for luminance) and to Y'CbCr by ITU-R BT.601 and
  BT.709, full and studio range, with exact inverses.
* Chroma subsampling 4:2:2, 4:2:0 and 4:1:1 and upsampling back.

Colour functions take gamma-encoded R'G'B' in [0, 1] as float64 arrays of
shape (..., 3), as the video standards define them on encoded values.
"""

import math
import re
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe
from ..errors import InvalidInputError

__all__ = [
    "CHROMA_SCHEMES",
    "STANDARDS",
    "VideoStandard",
    "blender_render_settings",
    "frame_to_seconds",
    "frame_to_timecode",
    "frames_to_timecode_fields",
    "rgb_to_yuv",
    "rate_from_blender",
    "rgb_to_ycbcr",
    "standard",
    "subsample_chroma",
    "timecode_fields_to_frames",
    "timecode_to_frame",
    "upsample_chroma",
    "ycbcr_matrix",
    "ycbcr_to_rgb",
    "yuv_to_rgb",
]


# ----------------------------------------------------------------------------
# Formats


@dataclass(frozen=True)
class VideoStandard:
    """One film or video format of Table B.6.

    For an interlaced format each frame holds two fields (odd then even
    scan lines, B.10), so the field rate is twice the frame rate.

    Attributes
    ----------
    name : str
        Key in :data:`STANDARDS`, e.g. 'NTSC'.
    description : str
        What the format is, in words.
    width, height : int
        The digital raster (active picture) in pixels.
    pixel_aspect : tuple of int
        ``(x, y)``: the shape of one pixel, width over height.
    rate : tuple of int
        Frame rate as an exact fraction ``(numerator, denominator)``, e.g.
        ``(30000, 1001)`` for NTSC's 29.97 fps.
    interlaced : bool
        Whether each frame is two fields.
    field_order : str or None
        Which field comes first in time, 'UPPER' or 'LOWER'; None when
        progressive.
    total_lines : int or None
        All scan-line times per frame including blanking (525 for NTSC),
        where the format defines them.
    display_aspect : tuple of int
        ``(w, h)``: the picture's shape on screen.

    Examples
    --------
    >>> from animtools import camera
    >>> ntsc = camera.standard("NTSC")
    >>> ntsc.rate, round(ntsc.fps, 6), round(ntsc.field_rate, 6)
    ((30000, 1001), 29.97003, 59.94006)
    >>> ntsc.width, ntsc.height, ntsc.display_aspect, ntsc.field_order
    (720, 486, (4, 3), 'LOWER')
    >>> ntsc.blender_fps, round(ntsc.blender_fps_base, 6), ntsc.drop_frame
    (30, 1.001, True)
    """

    name: str
    description: str
    width: int
    height: int
    pixel_aspect: tuple[int, int]
    rate: tuple[int, int]
    interlaced: bool
    field_order: str | None
    total_lines: int | None
    display_aspect: tuple[int, int]

    @property
    def fps(self) -> float:
        """Frames per second as a float (29.97002997... for NTSC)."""
        return self.rate[0] / self.rate[1]

    @property
    def rate_fraction(self) -> Fraction:
        """The frame rate as an exact :class:`fractions.Fraction`."""
        return Fraction(*self.rate)

    @property
    def field_rate(self) -> float:
        """Fields per second (Table B.6): twice the frame rate when interlaced."""
        return self.fps * (2 if self.interlaced else 1)

    @property
    def blender_fps(self) -> int:
        """Blender's integer ``render.fps``: the rate rounded to an integer (30 for 29.97)."""
        return _nominal_fps(self.rate)

    @property
    def blender_fps_base(self) -> float:
        """Blender's ``render.fps_base`` with ``blender_fps / blender_fps_base`` = the rate (1.001 for 29.97)."""
        return self.blender_fps * self.rate[1] / self.rate[0]

    @property
    def pixel_aspect_ratio(self) -> float:
        """One pixel's width over its height (10/11 for NTSC)."""
        return self.pixel_aspect[0] / self.pixel_aspect[1]

    @property
    def blender_pixel_aspect(self) -> tuple[float, float]:
        """``(pixel_aspect_x, pixel_aspect_y)`` scaled so the smaller is 1, as Blender requires."""
        x, y = self.pixel_aspect
        smaller = min(x, y)
        return (x / smaller, y / smaller)

    @property
    def drop_frame(self) -> bool:
        """True when drop-frame timecode applies (rates 30000/1001 and 60000/1001)."""
        return _drop_per_minute(self.rate) is not None

    @property
    def visible_lines(self) -> int:
        """Scan lines that carry picture: the raster's height."""
        return self.height


# What a ``rate`` argument may be: a standard, its name, (numerator,
# denominator), a Fraction or a number.
_RateLike = VideoStandard | str | Fraction | tuple[int, int] | float


def _entry(name, description, width, height, pixel_aspect, rate, interlaced=False, field_order=None,
           total_lines=None, display_aspect=None):
    if display_aspect is None:
        ratio = Fraction(width * pixel_aspect[0], height * pixel_aspect[1])
        display_aspect = (ratio.numerator, ratio.denominator)
    return VideoStandard(name, description, width, height, pixel_aspect, rate, interlaced, field_order,
                         total_lines, display_aspect)


# Rec. 601 samples 525- and 625-line video alike at 13.5 MHz: 720 samples a
# line, of which 704 span the 4:3 picture.  Hence non-square pixels of
# 4/3 * 480/704 = 10/11 (NTSC) and 4/3 * 576/704 = 12/11 (PAL, SECAM).  B.10
# says "approximately 480" of NTSC's 525 lines carry picture; the D1 raster
# digitises 486 of them, DV and DVD 480.
_STANDARD_LIST = (
    _entry("FILM", "35 mm film at 24 fps, 2K scan of the academy frame (0.864 x 0.630 in., B.10)",
           1828, 1332, (1, 1), (24, 1)),
    _entry("FILM_23976", "film transferred to NTSC-rate video (24000/1001 fps), HD raster",
           1920, 1080, (1, 1), (24000, 1001)),
    _entry("NTSC", "NTSC: 525 lines, 2:1 interlaced, 59.94 fields/s, 4:3; Rec. 601 (D1) raster",
           720, 486, (10, 11), (30000, 1001), True, "LOWER", 525, (4, 3)),
    _entry("NTSC_DV", "NTSC DV/DVD raster (720 x 480), 2:1 interlaced, 4:3",
           720, 480, (10, 11), (30000, 1001), True, "LOWER", 525, (4, 3)),
    _entry("NTSC_SQUARE", "NTSC with square pixels: 480 visible lines x 4/3 = 640 (B.10)",
           640, 480, (1, 1), (30000, 1001), True, "LOWER", 525, (4, 3)),
    _entry("PAL", "PAL: 625 lines, 2:1 interlaced, 50 fields/s, 4:3; Rec. 601 raster",
           720, 576, (12, 11), (25, 1), True, "UPPER", 625, (4, 3)),
    _entry("SECAM", "SECAM: 625 lines, 2:1 interlaced, 50 fields/s, 4:3; Rec. 601 raster",
           720, 576, (12, 11), (25, 1), True, "UPPER", 625, (4, 3)),
    _entry("HD_720P60", "HDTV 720p (progressive), 60 fps, 16:9", 1280, 720, (1, 1), (60, 1),
           total_lines=750),
    _entry("HD_720P5994", "HDTV 720p (progressive), 59.94 fps, 16:9", 1280, 720, (1, 1), (60000, 1001),
           total_lines=750),
    _entry("HD_720P50", "HDTV 720p (progressive), 50 fps, 16:9", 1280, 720, (1, 1), (50, 1),
           total_lines=750),
    _entry("HD_1080I", "HDTV 1080i (interlaced), 59.94 fields/s (29.97 frames/s), 16:9",
           1920, 1080, (1, 1), (30000, 1001), True, "UPPER", 1125),
    _entry("HD_1080I60", "HDTV 1080i (interlaced), 60 fields/s, 16:9",
           1920, 1080, (1, 1), (30, 1), True, "UPPER", 1125),
    _entry("HD_1080I50", "HDTV 1080i (interlaced), 50 fields/s, 16:9",
           1920, 1080, (1, 1), (25, 1), True, "UPPER", 1125),
    _entry("HD_1080P24", "HDTV 1080p (progressive), 24 fps, 16:9", 1920, 1080, (1, 1), (24, 1),
           total_lines=1125),
    _entry("HD_1080P25", "HDTV 1080p (progressive), 25 fps, 16:9", 1920, 1080, (1, 1), (25, 1),
           total_lines=1125),
    _entry("HD_1080P2997", "HDTV 1080p (progressive), 29.97 fps, 16:9", 1920, 1080, (1, 1),
           (30000, 1001), total_lines=1125),
    _entry("HD_1080P30", "HDTV 1080p (progressive), 30 fps, 16:9", 1920, 1080, (1, 1), (30, 1),
           total_lines=1125),
)

STANDARDS = {entry.name: entry for entry in _STANDARD_LIST}
"""Every :class:`VideoStandard` by name (read it, do not change it)."""


def standard(name: str | VideoStandard) -> VideoStandard:
    """Look up a film or video format by name.

    Parameters
    ----------
    name : str or VideoStandard
        A key of :data:`STANDARDS`, case-insensitive, with '-' or ' ' for
        '_' (e.g. 'ntsc', 'hd-1080i'); a VideoStandard is returned as is.

    Returns
    -------
    VideoStandard
        The format.

    Raises
    ------
    InvalidInputError
        If no standard has that name (the message lists the known ones).

    Examples
    --------
    >>> from animtools import camera
    >>> camera.standard("hd-1080i").name
    'HD_1080I'
    >>> camera.standard("PAL").rate, camera.standard("PAL").pixel_aspect
    ((25, 1), (12, 11))
    """
    if isinstance(name, VideoStandard):
        return name
    key = str(name).upper().replace("-", "_").replace(" ", "_")
    if key not in STANDARDS:
        raise InvalidInputError(f"unknown video standard {describe(name)}; known: {', '.join(STANDARDS)}")
    return STANDARDS[key]


def blender_render_settings(name: str | VideoStandard, duration_seconds: float | None = None,
                            frame_start: int = 1, last_frame: int | None = None) -> dict:
    """Blender render settings for a standard, as plain numbers.

    Every argument is checked before anything is returned, so a caller that
    applies the dict only on success changes nothing on bad input.

    Parameters
    ----------
    name : str or VideoStandard
        The format (see :func:`standard`).
    duration_seconds : float or None, optional
        Length of the frame range, a finite number > 0; None leaves
        ``frame_end`` out.
    frame_start : int, optional
        First frame of the range, a whole number.
    last_frame : int or None, optional
        Blender's largest frame number: the range must end by it.

    Returns
    -------
    dict
        ``resolution_x``, ``resolution_y``, ``resolution_percentage``
        (100), ``pixel_aspect_x``, ``pixel_aspect_y`` (the smaller 1),
        ``fps`` (int) and ``fps_base`` (``fps / fps_base`` is the exact
        rate), ``frame_start``, and, with ``duration_seconds``,
        ``frame_end`` so that the range holds the whole frames of that
        duration (``round(duration * rate)`` frames, at least one).

    Raises
    ------
    InvalidInputError
        If the standard is unknown, ``frame_start`` is not a whole number,
        the duration is not a finite positive number, or the range would
        end past ``last_frame``.

    Examples
    --------
    >>> from animtools import camera
    >>> settings = camera.blender_render_settings("NTSC", duration_seconds=10)
    >>> settings["fps"], round(settings["fps_base"], 6), settings["frame_end"]
    (30, 1.001, 300)
    >>> settings["resolution_x"], settings["resolution_y"], settings["pixel_aspect_y"]
    (720, 486, 1.1)
    """
    entry = standard(name)
    if (isinstance(frame_start, (bool, np.bool_)) or not isinstance(frame_start, (int, float, np.integer, np.floating))
            or not float(frame_start).is_integer()):
        raise InvalidInputError(f"frame_start must be a whole number, got {describe(frame_start)}")
    aspect_x, aspect_y = entry.blender_pixel_aspect
    settings = {
        "resolution_x": entry.width,
        "resolution_y": entry.height,
        "resolution_percentage": 100,
        "pixel_aspect_x": float(aspect_x),
        "pixel_aspect_y": float(aspect_y),
        "fps": entry.blender_fps,
        "fps_base": float(entry.blender_fps_base),
        "frame_start": int(frame_start),
    }
    if duration_seconds is not None:
        number = isinstance(duration_seconds, (int, float, np.integer, np.floating)) and not isinstance(
            duration_seconds, (bool, np.bool_))
        if not (number and math.isfinite(duration_seconds) and duration_seconds > 0):
            shown = f"{duration_seconds:g}" if number else type(duration_seconds).__name__
            raise InvalidInputError(f"duration_seconds must be a finite number of seconds > 0, got {shown}")
        count = max(1, int(round(Fraction(duration_seconds) * entry.rate_fraction)))
        frame_end = int(frame_start) + count - 1
        if last_frame is not None and frame_end > last_frame:
            longest = Fraction(int(last_frame) - int(frame_start) + 1) / entry.rate_fraction
            raise InvalidInputError(
                f"{duration_seconds:g} s at {entry.fps:g} fps would end the range at frame {frame_end:g}, past the"
                f" last frame {int(last_frame)}; from frame {int(frame_start)} the longest duration is"
                f" {float(longest):g} s")
        settings["frame_end"] = frame_end
    return settings


def rate_from_blender(fps: float, fps_base: float = 1.0) -> tuple[int, int]:
    """Exact frame rate of Blender's ``render.fps`` / ``render.fps_base``.

    Blender stores ``fps_base`` in single precision (1.001 reads back as
    1.00100004...), so rates within 0.006 fps of an NTSC-family rate
    (23.976, 29.97, 59.94, ...) snap to it, and others to the nearest
    fraction with denominator up to 1001.

    Parameters
    ----------
    fps : float
        ``render.fps``, positive.
    fps_base : float, optional
        ``render.fps_base``, positive.

    Returns
    -------
    tuple of int
        ``(numerator, denominator)`` of the rate.

    Raises
    ------
    InvalidInputError
        If either number is not positive and finite.

    Examples
    --------
    >>> from animtools import camera
    >>> camera.rate_from_blender(30, 1.00100004)
    (30000, 1001)
    >>> camera.rate_from_blender(25)
    (25, 1)
    """
    if not (np.isfinite(fps) and np.isfinite(fps_base) and fps > 0 and fps_base > 0):
        raise InvalidInputError(f"fps and fps_base must be positive, got {describe(fps)}, {describe(fps_base)}")
    return _rate(float(fps) / float(fps_base))


# ----------------------------------------------------------------------------
# Timecode


def _rate(rate):
    """``rate`` as (numerator, denominator) from a standard, its name, a pair or a number."""
    if isinstance(rate, (VideoStandard, str)):
        return standard(rate).rate
    if isinstance(rate, Fraction):
        fraction = rate
    elif isinstance(rate, (tuple, list)) and len(rate) == 2:
        try:
            fraction = Fraction(int(rate[0]), int(rate[1]))
        except (TypeError, ValueError, ZeroDivisionError):
            raise InvalidInputError(f"rate must be (numerator, denominator) integers, got {describe(rate)}") from None
    else:
        try:
            value = float(rate)
        except (TypeError, ValueError):
            raise InvalidInputError(f"rate must be a standard, a fraction or a number, got {describe(rate)}") from None
        if not math.isfinite(value):
            raise InvalidInputError(f"rate must be finite, got {describe(rate)}")
        # 29.97 and 59.94 as typed by people mean the NTSC-family rates.
        for nominal in (24, 30, 48, 60, 120):
            if abs(value - nominal / 1.001) < 0.006:
                return (nominal * 1000, 1001)
        fraction = Fraction(value).limit_denominator(1001)
    if fraction <= 0:
        raise InvalidInputError(f"rate must be positive, got {describe(rate)}")
    return (fraction.numerator, fraction.denominator)


def _nominal_fps(rate):
    return max(1, int(round(rate[0] / rate[1])))


def _drop_per_minute(rate):
    """Frame labels dropped per minute for drop-frame timecode, or None where DF is undefined."""
    if rate == (30000, 1001):
        return 2
    if rate == (60000, 1001):
        return 4
    return None


def _resolve_drop(rate, drop_frame):
    drop = _drop_per_minute(rate)
    if drop_frame is None:
        return drop or 0
    if drop_frame and drop is None:
        raise InvalidInputError(
            f"drop-frame timecode is defined only for 30000/1001 and 60000/1001 fps, not {rate[0]}/{rate[1]}")
    return drop if drop_frame else 0


def _as_frames(frames):
    array = np.asarray(frames)
    if array.dtype.kind == "f":
        if not np.all(np.isfinite(array)) or np.any(array != np.round(array)):
            raise InvalidInputError("frames must be whole numbers")
        array = array.astype(np.int64)
    elif array.dtype.kind not in "iu":
        raise InvalidInputError(f"frames must be integers, got dtype {array.dtype}")
    if np.any(array < 0):
        raise InvalidInputError("frames must be non-negative (timecode counts from 00:00:00:00)")
    return array.astype(np.int64)


def frames_to_timecode_fields(frames: npt.ArrayLike, rate: _RateLike, drop_frame: bool | None = None
                              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Timecode fields ``(hours, minutes, seconds, frames)`` of frame counts.

    Timecode counts at the nominal integer rate (30 for 29.97).  With
    drop-frame the labels ``;00`` and ``;01`` (``;00``-``;03`` at 59.94) are
    skipped at the start of every minute except minutes divisible by ten,
    which keeps the label within a frame of wall-clock time: frame 1800 at
    29.97 is 00:01:00;02 and frame 17982 is 00:10:00;00.  Hours are not
    wrapped at 24.

    Parameters
    ----------
    frames : (...) array_like of int
        Frame counts >= 0 (whole-valued floats are accepted).
    rate : VideoStandard, str, tuple of int, Fraction or float
        The frame rate (see :func:`frame_to_timecode`).
    drop_frame : bool or None, optional
        Use drop-frame timecode; None (the default) uses it for 30000/1001
        and 60000/1001 fps, the only rates that define it.

    Returns
    -------
    hours, minutes, seconds, frames : (...) numpy.ndarray of int
        The four fields, each shaped like ``frames``.

    Raises
    ------
    InvalidInputError
        If a frame is negative or not whole, the rate is unusable, or
        ``drop_frame`` is True for a rate without drop-frame timecode.

    Examples
    --------
    >>> from animtools import camera
    >>> fields = camera.frames_to_timecode_fields([1799, 1800, 17982], 29.97)
    >>> [f.tolist() for f in fields]
    [[0, 0, 0], [0, 1, 10], [59, 0, 0], [29, 2, 0]]
    """
    rate = _rate(rate)
    drop = _resolve_drop(rate, drop_frame)
    base = _nominal_fps(rate)
    frames = _as_frames(frames)
    label = frames
    if drop:
        per_minute = 60 * base - drop
        per_ten_minutes = 10 * 60 * base - 9 * drop
        tens, rest = np.divmod(frames, per_ten_minutes)
        # The first minute of each ten keeps all its labels; later minutes
        # lose ``drop`` labels each.
        skipped = 9 * drop * tens + drop * np.maximum(0, (rest - drop) // per_minute)
        label = frames + skipped
    f = label % base
    seconds = label // base
    return seconds // 3600, (seconds // 60) % 60, seconds % 60, f


def timecode_fields_to_frames(hours: npt.ArrayLike, minutes: npt.ArrayLike, seconds: npt.ArrayLike,
                              frames: npt.ArrayLike, rate: _RateLike, drop_frame: bool | None = None
                              ) -> np.ndarray:
    """Frame counts of timecode fields (inverse of :func:`frames_to_timecode_fields`).

    Parameters
    ----------
    hours, minutes, seconds, frames : (...) array_like of int
        The fields, broadcast together; minutes and seconds below 60 and
        frames below the nominal rate.
    rate : VideoStandard, str, tuple of int, Fraction or float
        The frame rate (see :func:`frame_to_timecode`).
    drop_frame : bool or None, optional
        Read the fields as drop-frame timecode; None (the default) does for
        30000/1001 and 60000/1001 fps.

    Returns
    -------
    (...) numpy.ndarray of int
        The frame counts.

    Raises
    ------
    InvalidInputError
        If a field is out of range or negative, or names a label that
        drop-frame timecode skips.

    Examples
    --------
    >>> from animtools import camera
    >>> camera.timecode_fields_to_frames([0, 0], [1, 10], [0, 0], [2, 0], "NTSC").tolist()
    [1800, 17982]
    >>> int(camera.timecode_fields_to_frames(0, 1, 0, 0, 25))
    1500
    """
    rate = _rate(rate)
    drop = _resolve_drop(rate, drop_frame)
    base = _nominal_fps(rate)
    h, m, s, f = (_as_frames(v) for v in (hours, minutes, seconds, frames))
    if np.any(m >= 60) or np.any(s >= 60) or np.any(f >= base):
        raise InvalidInputError(f"timecode fields out of range (minutes, seconds < 60, frames < {base})")
    total_minutes = 60 * h + m
    if drop and np.any((s == 0) & (f < drop) & (total_minutes % 10 != 0)):
        raise InvalidInputError(
            f"drop-frame timecode has no frames ;00 to ;{drop - 1:02d} at the start of minutes not divisible by 10")
    label = (total_minutes * 60 + s) * base + f
    return label - drop * (total_minutes - total_minutes // 10)


def frame_to_timecode(frame: int, rate: _RateLike, drop_frame: bool | None = None) -> str:
    """SMPTE timecode string of a frame count.

    Frame 0 is 00:00:00:00; a Blender caller passes
    ``scene.frame_current - scene.frame_start``.  Negative frames get a
    leading '-'.

    Parameters
    ----------
    frame : int
        The frame count, a whole number.
    rate : VideoStandard, str, tuple of int, Fraction or float
        A :class:`VideoStandard`, its name, ``(numerator, denominator)``, a
        Fraction, or a number (29.97 and 59.94 are read as 30000/1001 and
        60000/1001).
    drop_frame : bool or None, optional
        Use drop-frame timecode (see :func:`frames_to_timecode_fields`);
        None (the default) uses it where the rate defines it.

    Returns
    -------
    str
        ``'HH:MM:SS:FF'``, or ``'HH:MM:SS;FF'`` for drop-frame.

    Raises
    ------
    InvalidInputError
        If ``frame`` is not whole, the rate is unusable, or ``drop_frame``
        is True for a rate without drop-frame timecode.

    Examples
    --------
    >>> from animtools import camera
    >>> camera.frame_to_timecode(1800, "NTSC")
    '00:01:00;02'
    >>> camera.frame_to_timecode(1800, 25), camera.frame_to_timecode(-3, 24)
    ('00:01:12:00', '-00:00:00:03')
    """
    if int(frame) != frame:
        raise InvalidInputError(f"frame must be a whole number, got {describe(frame)}")
    frame = int(frame)
    sign = "-" if frame < 0 else ""
    rate_pair = _rate(rate)
    drop = _resolve_drop(rate_pair, drop_frame)
    h, m, s, f = (int(v) for v in frames_to_timecode_fields(abs(frame), rate_pair, bool(drop)))
    width = len(str(_nominal_fps(rate_pair) - 1))
    return f"{sign}{h:02d}:{m:02d}:{s:02d}{';' if drop else ':'}{f:0{max(2, width)}d}"


_TIMECODE = re.compile(r"^\s*(-?)(\d+):(\d{1,2}):(\d{1,2})([:;.,])(\d+)\s*$")


def timecode_to_frame(timecode: str, rate: _RateLike, drop_frame: bool | None = None) -> int:
    """Frame count of a timecode string (inverse of :func:`frame_to_timecode`).

    Parameters
    ----------
    timecode : str
        ``'HH:MM:SS:FF'``, or with ';' (or ',' or '.') before the frames
        field for drop-frame; a leading '-' negates it.
    rate : VideoStandard, str, tuple of int, Fraction or float
        The frame rate (see :func:`frame_to_timecode`).
    drop_frame : bool or None, optional
        Read the timecode as drop-frame; None (the default) lets the
        separator decide.

    Returns
    -------
    int
        The frame count.

    Raises
    ------
    InvalidInputError
        If the string is not a timecode, a field is out of range, or it
        names a label that drop-frame timecode skips.

    Examples
    --------
    >>> from animtools import camera
    >>> camera.timecode_to_frame("00:01:00;02", 29.97)
    1800
    >>> camera.timecode_to_frame("00:01:00:00", 25)
    1500
    """
    match = _TIMECODE.match(str(timecode))
    if not match:
        raise InvalidInputError(f"timecode must look like HH:MM:SS:FF or HH:MM:SS;FF, got {describe(timecode)}")
    sign, h, m, s, separator, f = match.groups()
    if drop_frame is None:
        drop_frame = separator in ";.,"
    frame = int(timecode_fields_to_frames(int(h), int(m), int(s), int(f), rate, drop_frame))
    return -frame if sign else frame


def frame_to_seconds(frame: npt.ArrayLike, rate: _RateLike) -> np.ndarray:
    """Time of frames in seconds at the exact rate, ``frame * denominator / numerator``.

    Parameters
    ----------
    frame : (...) array_like
        Frame counts (fractions of frames allowed).
    rate : VideoStandard, str, tuple of int, Fraction or float
        The frame rate (see :func:`frame_to_timecode`).

    Returns
    -------
    (...) numpy.ndarray
        Seconds, float64.

    Raises
    ------
    InvalidInputError
        If ``frame`` holds NaN or inf or the rate is unusable.

    Examples
    --------
    >>> from animtools import camera
    >>> camera.frame_to_seconds([0, 30000], (30000, 1001)).tolist()
    [0.0, 1001.0]
    >>> float(camera.frame_to_seconds(48, "FILM"))
    2.0
    """
    numerator, denominator = _rate(rate)
    return as_float_array(frame, "frame") * denominator / numerator


# ----------------------------------------------------------------------------
# Colour


# U and V scale B - Y and R - Y so the composite signal's excursion stays
# within limits: U_max = 0.436 and V_max = 0.615 (ITU-R BT.470 / BT.1700).
_U_SCALE = 0.436 / (1.0 - 0.114)
_V_SCALE = 0.615 / (1.0 - 0.299)

_LUMA = {"BT.601": (0.299, 0.114), "BT.709": (0.2126, 0.0722)}


def _colour(rgb, name):
    return as_float_array(rgb, name, trailing=(3,))


def _yuv_matrix():
    y = np.array([0.299, 0.587, 0.114])
    return np.stack((y, _U_SCALE * (np.array([0.0, 0.0, 1.0]) - y), _V_SCALE * (np.array([1.0, 0.0, 0.0]) - y)))


def rgb_to_yuv(rgb: npt.ArrayLike) -> np.ndarray:
    """Analogue YUV of gamma-encoded R'G'B' (Eq. B.170 for Y).

    ``Y = 0.299 R + 0.587 G + 0.114 B`` (Eq. B.170), ``U = 0.492 (B - Y)``
    and ``V = 0.877 (R - Y)``.  B.10 calls U and V scaled versions of B - Y
    and R - Y; the scales are BT.470's (U in [-0.436, 0.436], V in
    [-0.615, 0.615]).

    Parameters
    ----------
    rgb : (..., 3) array_like
        R'G'B' in [0, 1]; NaN or inf raise InvalidInputError.

    Returns
    -------
    (..., 3) numpy.ndarray
        ``(Y, U, V)``.

    Raises
    ------
    InvalidInputError
        If ``rgb`` does not end in 3 or holds NaN or inf.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import camera
    >>> (np.round(camera.rgb_to_yuv([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), 6) + 0.0).tolist()
    [[0.299, -0.147138, 0.615], [0.114, 0.436, -0.100014]]
    """
    return _colour(rgb, "rgb") @ _yuv_matrix().T


def yuv_to_rgb(yuv: npt.ArrayLike) -> np.ndarray:
    """R'G'B' of analogue YUV (inverse of :func:`rgb_to_yuv`).

    Parameters
    ----------
    yuv : (..., 3) array_like
        ``(Y, U, V)``; NaN or inf raise InvalidInputError.

    Returns
    -------
    (..., 3) numpy.ndarray
        R'G'B', unclipped.

    Raises
    ------
    InvalidInputError
        If ``yuv`` does not end in 3 or holds NaN or inf.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import camera
    >>> yuv = camera.rgb_to_yuv([0.2, 0.5, 0.8])
    >>> (np.round(camera.yuv_to_rgb(yuv), 6) + 0.0).tolist()
    [0.2, 0.5, 0.8]
    """
    return _colour(yuv, "yuv") @ np.linalg.inv(_yuv_matrix()).T


def _standard_name(standard_name):
    key = str(standard_name).upper().replace(" ", "").replace("_", ".")
    key = {"601": "BT.601", "BT601": "BT.601", "709": "BT.709", "BT709": "BT.709"}.get(key, key)
    if key not in _LUMA:
        raise InvalidInputError(f"standard must be 'BT.601' or 'BT.709', got {describe(standard_name)}")
    return key


def ycbcr_matrix(standard: str = "BT.601") -> np.ndarray:
    """Matrix from R'G'B' to ``(Y', Pb, Pr)`` with Y' in [0, 1] and Pb, Pr in [-0.5, 0.5].

    ``Y' = Kr R' + (1 - Kr - Kb) G' + Kb B'`` (Eq. B.170 for BT.601's
    Kr = 0.299, Kb = 0.114; BT.709 has Kr = 0.2126, Kb = 0.0722),
    ``Pb = (B' - Y') / (2 (1 - Kb))``, ``Pr = (R' - Y') / (2 (1 - Kr))``.

    Parameters
    ----------
    standard : str, optional
        'BT.601' (the default) or 'BT.709' ('601', 'bt709', ... also do).

    Returns
    -------
    (3, 3) numpy.ndarray
        Rows Y', Pb, Pr.

    Raises
    ------
    InvalidInputError
        If the standard is neither BT.601 nor BT.709.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import camera
    >>> np.round(camera.ycbcr_matrix("BT.709"), 4).tolist()
    [[0.2126, 0.7152, 0.0722], [-0.1146, -0.3854, 0.5], [0.5, -0.4542, -0.0458]]
    """
    kr, kb = _LUMA[_standard_name(standard)]
    y = np.array([kr, 1.0 - kr - kb, kb])
    pb = (np.array([0.0, 0.0, 1.0]) - y) / (2.0 * (1.0 - kb))
    pr = (np.array([1.0, 0.0, 0.0]) - y) / (2.0 * (1.0 - kr))
    return np.stack((y, pb, pr))


def _range_terms(value_range, bits):
    if int(bits) != bits or not 8 <= bits <= 16:
        raise InvalidInputError(f"bits must be an integer from 8 to 16, got {describe(bits)}")
    bits = int(bits)
    scale = 2.0 ** (bits - 8)
    key = str(value_range).lower()
    if key in ("studio", "limited", "tv", "video"):
        # Y' in 16..235 and Cb, Cr in 16..240 at 8 bits (BT.601 / BT.709).
        return np.array([16.0, 128.0, 128.0]) * scale, np.array([219.0, 224.0, 224.0]) * scale
    if key in ("full", "pc", "jpeg"):
        # JFIF: codes 0..2^bits-1 for Y', chroma centred on 2^(bits-1).
        peak = 2.0 ** bits - 1.0
        return np.array([0.0, 2.0 ** (bits - 1), 2.0 ** (bits - 1)]), np.array([peak, peak, peak])
    raise InvalidInputError(f"value_range must be 'full' or 'studio', got {describe(value_range)}")


def rgb_to_ycbcr(rgb: npt.ArrayLike, standard: str = "BT.601", value_range: str = "studio",
                 bits: int = 8) -> np.ndarray:
    """Digital Y'CbCr code values (unrounded floats) of R'G'B'.

    Studio range at 8 bits: ``Y = 16 + 219 Y'``, ``Cb = 128 + 224 Pb``,
    ``Cr = 128 + 224 Pr`` (e.g. BT.601 ``Y = 16 + 65.481 R + 128.553 G +
    24.966 B``); full range (JFIF): ``Y = 255 Y'``, ``Cb = 128 + 255 Pb``.
    Other bit depths scale the codes by ``2^(bits - 8)`` (studio) or use
    ``2^bits - 1`` and ``2^(bits - 1)`` (full).  See :func:`ycbcr_matrix`.

    Parameters
    ----------
    rgb : (..., 3) array_like
        Gamma-encoded R'G'B' in [0, 1]; NaN or inf raise InvalidInputError.
    standard : str, optional
        'BT.601' (the default) or 'BT.709'.
    value_range : str, optional
        'studio' (also 'limited', 'tv', 'video'; the default) or 'full'
        (also 'pc', 'jpeg').
    bits : int, optional
        Bit depth from 8 to 16.

    Returns
    -------
    (..., 3) numpy.ndarray
        ``(Y, Cb, Cr)`` code values.

    Raises
    ------
    InvalidInputError
        If ``rgb`` does not end in 3 or holds NaN or inf, or the standard,
        range or bit depth is unknown.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import camera
    >>> (np.round(camera.rgb_to_ycbcr([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [1.0, 0.0, 0.0]]), 3) + 0.0).tolist()
    [[16.0, 128.0, 128.0], [235.0, 128.0, 128.0], [81.481, 90.203, 240.0]]
    >>> np.round(camera.rgb_to_ycbcr([1.0, 1.0, 1.0], value_range="full", bits=10), 3).tolist()
    [1023.0, 512.0, 512.0]
    """
    offset, scale = _range_terms(value_range, bits)
    return offset + (_colour(rgb, "rgb") @ ycbcr_matrix(standard).T) * scale


def ycbcr_to_rgb(ycbcr: npt.ArrayLike, standard: str = "BT.601", value_range: str = "studio",
                 bits: int = 8) -> np.ndarray:
    """R'G'B' of Y'CbCr code values (inverse of :func:`rgb_to_ycbcr`).

    Nothing is clipped, so it round-trips exactly.

    Parameters
    ----------
    ycbcr : (..., 3) array_like
        ``(Y, Cb, Cr)`` code values; NaN or inf raise InvalidInputError.
    standard : str, optional
        'BT.601' (the default) or 'BT.709'.
    value_range : str, optional
        'studio' (the default) or 'full'.
    bits : int, optional
        Bit depth from 8 to 16.

    Returns
    -------
    (..., 3) numpy.ndarray
        R'G'B', unclipped.

    Raises
    ------
    InvalidInputError
        As :func:`rgb_to_ycbcr`.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import camera
    >>> (np.round(camera.ycbcr_to_rgb([[16.0, 128.0, 128.0], [235.0, 128.0, 128.0]]), 6) + 0.0).tolist()
    [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]
    """
    offset, scale = _range_terms(value_range, bits)
    normalised = (_colour(ycbcr, "ycbcr") - offset) / scale
    return normalised @ np.linalg.inv(ycbcr_matrix(standard)).T


# ----------------------------------------------------------------------------
# Chroma subsampling

CHROMA_SCHEMES = {"4:4:4": (1, 1), "4:2:2": (1, 2), "4:2:0": (2, 2), "4:1:1": (1, 4)}
"""Chroma block (rows, columns) per scheme: 4:2:2 halves the horizontal chroma
rate, 4:2:0 halves both, 4:1:1 quarters the horizontal rate."""


def _block(scheme):
    if scheme not in CHROMA_SCHEMES:
        raise InvalidInputError(f"scheme must be one of {', '.join(CHROMA_SCHEMES)}, got {describe(scheme)}")
    return CHROMA_SCHEMES[scheme]


def _block_mean(channel, rows, columns):
    h, w = channel.shape[-2:]
    row_starts = np.arange(0, h, rows)
    column_starts = np.arange(0, w, columns)
    sums = np.add.reduceat(np.add.reduceat(channel, row_starts, axis=-2), column_starts, axis=-1)
    row_counts = np.minimum(rows, h - row_starts)
    column_counts = np.minimum(columns, w - column_starts)
    return sums / np.outer(row_counts, column_counts)


def subsample_chroma(image: npt.ArrayLike, scheme: str = "4:2:0") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split a Y'CbCr image into full-size luma and subsampled chroma.

    Each chroma plane is the mean over its block (see
    :data:`CHROMA_SCHEMES`); partial blocks at the right and bottom edges
    average the pixels they have.  B.10 describes 4:1:1 as halving both
    directions; that is 4:2:0 (see the errata), and 4:1:1 here is the
    DV-NTSC scheme of one chroma sample per four pixels of a row.

    Parameters
    ----------
    image : (h, w, 3) array_like
        Y'CbCr (or any three channels), ``h, w >= 1``; NaN or inf raise
        InvalidInputError.
    scheme : str, optional
        '4:4:4', '4:2:2', '4:2:0' (the default) or '4:1:1'.

    Returns
    -------
    y : (h, w) numpy.ndarray
        The luma plane.
    cb, cr : (ceil(h / rows), ceil(w / columns)) numpy.ndarray
        The chroma planes, one value per block of the scheme.

    Raises
    ------
    InvalidInputError
        If ``image`` is not (h, w, 3) or the scheme is unknown.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import camera
    >>> image = np.zeros((2, 4, 3))
    >>> image[..., 1] = np.arange(8).reshape(2, 4)
    >>> y, cb, cr = camera.subsample_chroma(image, "4:2:0")
    >>> y.shape, cb.tolist()
    ((2, 4), [[2.5, 4.5]])
    """
    image = as_float_array(image, "image", trailing=(3,))
    if image.ndim != 3 or image.shape[0] == 0 or image.shape[1] == 0:
        raise InvalidInputError(f"image must be (h, w, 3) with h, w >= 1, got shape {image.shape}")
    rows, columns = _block(scheme)
    return (image[..., 0].copy(), _block_mean(image[..., 1], rows, columns),
            _block_mean(image[..., 2], rows, columns))


def upsample_chroma(y: npt.ArrayLike, cb: npt.ArrayLike, cr: npt.ArrayLike, scheme: str = "4:2:0") -> np.ndarray:
    """Rebuild an image from :func:`subsample_chroma`'s planes.

    Each chroma value is repeated over its block.

    Parameters
    ----------
    y : (h, w) array_like
        The luma plane.
    cb, cr : (ceil(h / rows), ceil(w / columns)) array_like
        The chroma planes of ``scheme``.
    scheme : str, optional
        '4:4:4', '4:2:2', '4:2:0' (the default) or '4:1:1'.

    Returns
    -------
    (h, w, 3) numpy.ndarray
        The Y'CbCr image.

    Raises
    ------
    InvalidInputError
        If the planes' shapes do not fit the scheme, they hold NaN or inf,
        or the scheme is unknown.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import camera
    >>> image = np.zeros((2, 4, 3))
    >>> image[..., 1] = np.arange(8).reshape(2, 4)
    >>> planes = camera.subsample_chroma(image, "4:2:2")
    >>> camera.upsample_chroma(*planes, "4:2:2")[..., 1].tolist()
    [[0.5, 0.5, 2.5, 2.5], [4.5, 4.5, 6.5, 6.5]]
    """
    y = as_float_array(y, "y")
    cb = as_float_array(cb, "cb")
    cr = as_float_array(cr, "cr")
    if y.ndim != 2:
        raise InvalidInputError(f"y must be (h, w), got shape {y.shape}")
    rows, columns = _block(scheme)
    h, w = y.shape
    expected = (-(-h // rows), -(-w // columns))
    for name, plane in (("cb", cb), ("cr", cr)):
        if plane.shape != expected:
            raise InvalidInputError(f"{name} must have shape {expected} for {scheme} and luma {y.shape}, "
                                    f"got {plane.shape}")
    def grow(plane):
        return np.repeat(np.repeat(plane, rows, axis=0), columns, axis=1)[:h, :w]
    return np.stack((y, grow(cb), grow(cr)), axis=-1)
