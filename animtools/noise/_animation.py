"""Animated noise for bakes: vertex displacement and transform wobble (B.6).

Both build on :meth:`animtools.noise.NoiseField.over_time`, the book's value
noise (B.6.1) extended by a time axis that can loop, summed over octaves as
plain noise (one octave), turbulence (B.6.2: ``sum |noise(p f)| / f`` over
doubling frequencies) or a signed fractal sum.  Values are normalised by
the noise's proven bound, so a displacement never exceeds ``amplitude``.
A seed (int or string) names one field on every machine (B.6.3).
"""

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from . import _noise as noise
from . import _random_numbers as random_numbers
from .._arrays import as_float_array, describe
from ..errors import InvalidInputError

__all__ = ["MODES", "DIRECTIONS", "MAX_OCTAVES", "RANGES", "NoiseSettings", "check_number", "displacements",
           "transform_noise", "channel_offsets"]

MODES = ("noise", "turbulence", "fractal")
DIRECTIONS = ("normal", "x", "y", "z", "vector")


#: More octaves than this add nothing a float32 mesh can show: at lacunarity 2
#: octave 24 is 2^23 times finer than the first, and float32 keeps 24 bits.
MAX_OCTAVES = 24

#: The valid range of each numeric setting: (low, low included, high).
RANGES = {
    "amplitude": (0.0, True, math.inf),
    "frequency": (0.0, False, math.inf),
    "speed": (0.0, True, math.inf),
    "loop_period": (0.0, True, math.inf),
    "frame_start": (-math.inf, False, math.inf),
    "lacunarity": (0.0, False, math.inf),
    "gain": (0.0, False, math.inf),
}


def _range_text(low, low_included, high):
    if low == -math.inf and high == math.inf:
        return "a finite number"
    if high == math.inf:
        return f"a finite number {'>=' if low_included else '>'} {low:g}"
    return f"a number from {low:g} to {high:g}"


def _shown(value):
    """``value`` for a message: numbers by ``:g`` (never numpy's repr), other things by type."""
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_)):
        return f"{value:g}" if not isinstance(value, (int, np.integer)) else str(int(value))
    return type(value).__name__


def check_number(name: str, value: object, low: float = -math.inf, low_included: bool = False,
                 high: float = math.inf) -> None:
    """Raise :class:`InvalidInputError` naming ``name`` and its range unless ``value`` is a finite number in it.

    ``high`` is included when finite; a bool is no number.  The message
    shows numbers plainly, never numpy's repr.

    Parameters
    ----------
    name : str
        The setting's name, for the message.
    value : object
        The value to check.
    low : float, optional
        The lower end of the range.
    low_included : bool, optional
        Whether ``value == low`` is allowed.
    high : float, optional
        The upper end of the range, included when finite.

    Returns
    -------
    None

    Raises
    ------
    InvalidInputError
        If ``value`` is not a finite int or float within the range.

    Examples
    --------
    >>> from animtools import noise
    >>> from animtools.errors import InvalidInputError
    >>> noise.check_number("gain", 0.5, 0.0)
    >>> try:
    ...     noise.check_number("gain", -1.0, 0.0)
    ... except InvalidInputError as error:
    ...     print(error)
    gain must be a finite number > 0, got -1
    """
    number = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
    if (not number or not math.isfinite(value) or value < low or (value == low and not low_included)
            or value > high):
        raise InvalidInputError(f"{name} must be {_range_text(low, low_included, high)}, got {_shown(value)}")


@dataclass(frozen=True)
class NoiseSettings:
    """What a noise bake computes; every field is checked on construction.

    :data:`RANGES` lists the valid values of the numbers.  A value outside
    its range raises :class:`InvalidInputError` naming the setting and the
    range; nothing is clamped.

    Attributes
    ----------
    amplitude : float
        The largest offset (values are normalised to [-1, 1] first), >= 0.
    frequency : float
        Lattice cells per unit length, > 0.
    octaves : int
        A whole number from 1 to :data:`MAX_OCTAVES` (ignored by "noise").
    mode : str
        One of :data:`MODES`: "noise" (one octave), "turbulence" (B.6.2:
        |noise| over doubling frequencies, amplitudes 1/f) or "fractal" (a
        signed sum with ``lacunarity`` and ``gain``).
    seed : int or str
        Names the field: a str or a whole number >= 0.
    speed : float
        Time cells per frame at the base frequency, >= 0.
    loop_period : float
        Frames after which the motion repeats exactly; 0 for no loop.
    frame_start : float
        The frame at which the time (and a loop) starts.
    lacunarity : float
        The frequency ratio of consecutive octaves ("fractal"), > 0.
    gain : float
        The amplitude ratio of consecutive octaves ("fractal"), > 0.

    Examples
    --------
    >>> from animtools import noise
    >>> from animtools.errors import InvalidInputError
    >>> settings = noise.NoiseSettings(amplitude=0.5, octaves=3, loop_period=24)
    >>> settings.mode, settings.octaves
    ('fractal', 3)
    >>> try:
    ...     noise.NoiseSettings(octaves=0)
    ... except InvalidInputError as error:
    ...     print(error)
    octaves must be a whole number from 1 to 24, got 0
    """

    amplitude: float = 0.1
    frequency: float = 1.0
    octaves: int = 4
    mode: str = "fractal"
    seed: int | str = 0
    speed: float = 0.05
    loop_period: float = 0.0
    frame_start: float = 1.0
    lacunarity: float = 2.0
    gain: float = 0.5

    def __post_init__(self):
        for name, (low, low_included, high) in RANGES.items():
            check_number(name, getattr(self, name), low, low_included, high)
        octaves = self.octaves
        whole = isinstance(octaves, (int, np.integer)) and not isinstance(octaves, (bool, np.bool_)) or (
            isinstance(octaves, (float, np.floating)) and math.isfinite(octaves) and float(octaves).is_integer())
        if not whole or not 1 <= octaves <= MAX_OCTAVES:
            raise InvalidInputError(f"octaves must be a whole number from 1 to {MAX_OCTAVES}, got {_shown(octaves)}")
        if self.mode not in MODES:
            raise InvalidInputError(f"mode must be one of {', '.join(MODES)}, got {describe(self.mode)}")
        if isinstance(self.seed, str):
            return
        if isinstance(self.seed, (bool, np.bool_)) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            given = _shown(self.seed) if isinstance(self.seed, (int, np.integer)) else type(self.seed).__name__
            raise InvalidInputError(f"seed must be a string or an int >= 0, got {given}")
        try:
            random_numbers.integer_seed(int(self.seed))
        except InvalidInputError as error:
            raise InvalidInputError(f"seed: {error}") from None

    def _over_time(self, points, frames, components, dtype):
        if self.mode == "noise":
            octaves, absolute, lacunarity, gain = 1, False, self.lacunarity, self.gain
        elif self.mode == "turbulence":
            # B.6.2: amplitude 1/f over doubling frequencies.
            octaves, absolute, lacunarity, gain = int(self.octaves), True, 2.0, 0.5
        else:
            octaves, absolute, lacunarity, gain = int(self.octaves), False, self.lacunarity, self.gain
        return noise.field(self.seed).over_time(
            points, frames, octaves=octaves, lacunarity=lacunarity, gain=gain, frequency=self.frequency,
            speed=self.speed, loop_period=self.loop_period or None, frame_start=self.frame_start,
            absolute=absolute, components=components, dtype=dtype, normalize=True)


def displacements(settings: NoiseSettings, points: npt.ArrayLike, frames: npt.ArrayLike, direction: str = "normal",
                  normals: npt.ArrayLike | None = None, weights: npt.ArrayLike | None = None,
                  dtype: npt.DTypeLike = np.float32) -> Iterator[tuple[float, np.ndarray]]:
    """Noise displacement of fixed points, frame by frame: an iterator of ``(frame, offsets)``.

    The first frame is computed before this returns, so bad settings raise
    before a caller writes anything.

    Parameters
    ----------
    settings : NoiseSettings
        What to compute.
    points : (n, 3) array_like
        The rest positions, n >= 1.
    frames : (frames,) array_like
        Frame numbers.
    direction : str, optional
        One of :data:`DIRECTIONS`: "normal" (scalar noise along
        ``normals``, which are normalised; a point with a zero normal stays
        in place), "x", "y", "z" (along that axis) or "vector" (three
        decorrelated components).
    normals : (n, 3) array_like, optional
        Needed for "normal".
    weights : (n,) array_like, optional
        Scale each point's offset (a vertex-group mask).
    dtype : {numpy.float32, numpy.float64}, optional
        The arithmetic and offset type.

    Returns
    -------
    iterator of (float, (n, 3) ndarray)
        Each frame number with the offsets of the points at that frame.

    Raises
    ------
    InvalidInputError
        If the settings, points, direction, normals or weights are invalid.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import noise
    >>> settings = noise.NoiseSettings(amplitude=0.5, octaves=3, loop_period=24)
    >>> points = [[0.3, 0.2, 0.1], [1.3, 0.7, 2.1]]
    >>> normals = [[0.0, 0.0, 2.0], [0.0, 0.0, 0.0]]
    >>> for frame, offsets in noise.displacements(settings, points, [1, 25], "normal", normals,
    ...                                           dtype=np.float64):
    ...     print(frame, np.round(offsets, 4).tolist())
    1.0 [[0.0, 0.0, 0.0594], [0.0, 0.0, 0.0]]
    25.0 [[0.0, 0.0, 0.0594], [0.0, 0.0, 0.0]]
    """
    if not isinstance(settings, NoiseSettings):
        raise InvalidInputError(f"settings must be NoiseSettings, got {type(settings).__name__}")
    points = as_float_array(points, "points", trailing=(3,))
    if points.ndim != 2 or not len(points):
        raise InvalidInputError(f"points must be a non-empty (n, 3) array, got shape {points.shape}")
    if direction not in DIRECTIONS:
        raise InvalidInputError(f"direction must be one of {DIRECTIONS}, got {describe(direction)}")
    if direction == "normal":
        if normals is None:
            raise InvalidInputError("direction 'normal' needs normals")
        normals = as_float_array(normals, "normals", trailing=(3,))
        if normals.shape != points.shape:
            raise InvalidInputError(f"normals must match points {points.shape}, got {normals.shape}")
        # A zero normal has no direction (a vertex in no face: callers pass zero
        # for those), so that point stays in place rather than raising.
        lengths = np.linalg.norm(normals, axis=1, keepdims=True)
        normals = np.divide(normals, lengths, out=np.zeros_like(normals), where=lengths > 0)
    scale = np.full(len(points), settings.amplitude, dtype=dtype)
    if weights is not None:
        weights = as_float_array(weights, "weights")
        if weights.shape != (len(points),):
            raise InvalidInputError(f"weights must have shape ({len(points)},), got {weights.shape}")
        scale *= weights.astype(dtype)
    components = 3 if direction == "vector" else 1
    stream = settings._over_time(points, frames, components, dtype)
    first = next(stream, None)
    return _offsets(first, stream, direction, normals, scale, dtype)


def _offsets(first, stream, direction, normals, scale, dtype):
    if first is None:
        return
    for frame, values in _chain(first, stream):
        if direction == "vector":
            yield frame, values * scale[:, None]
            continue
        values = values * scale
        if direction == "normal":
            yield frame, (normals * values[:, None]).astype(dtype)
        else:
            offsets = np.zeros((len(values), 3), dtype=dtype)
            offsets[:, "xyz".index(direction)] = values
            yield frame, offsets


def _chain(first, rest):
    yield first
    yield from rest


def channel_offsets(names: Sequence[str], seed: int | str,
                    channels: Sequence[str] = ("location", "rotation", "scale")) -> np.ndarray:
    """Lattice points (objects, channels, 3), one per object and channel, from their names.

    Each comes from the B.6.3 generator seeded by the name (and channel), so
    objects in a crowd sample unrelated parts of the field, and the same
    name gets the same motion in every file and on every machine.

    Parameters
    ----------
    names : sequence of str
        The objects' names.
    seed : int or str
        The bake's seed, mixed into every name.
    channels : sequence of str, optional
        The transform channels.

    Returns
    -------
    (objects, channels, 3) ndarray
        Points in [0, 256)^3.

    Examples
    --------
    An object's offsets do not depend on the other objects:

    >>> from animtools import noise
    >>> offsets = noise.channel_offsets(["Cube", "Sphere"], 0)
    >>> offsets.shape, offsets[:1].tolist() == noise.channel_offsets(["Cube"], 0).tolist()
    ((2, 3, 3), True)
    """
    offsets = np.empty((len(names), len(channels), 3))
    for i, name in enumerate(names):
        for j, channel in enumerate(channels):
            generator = random_numbers.RandomNumbers(random_numbers.string_seed(f"{seed}/{name}/{channel}"))
            offsets[i, j] = np.asarray(generator.uniform(3)) * 256.0
    return offsets


def transform_noise(settings: NoiseSettings, names: Iterable[str], frames: npt.ArrayLike,
                    amplitudes: Mapping[str, float]) -> dict[str, np.ndarray]:
    """Wobble for object transforms: {channel: (objects, frames, 3)} of offsets.

    Each object and channel follows its own vector noise (see
    :func:`channel_offsets`), looping like the displacement bake does.

    Parameters
    ----------
    settings : NoiseSettings
        What to compute (``amplitude`` is not used; see ``amplitudes``).
    names : iterable of str
        The objects' names, at least one.
    frames : (frames,) array_like
        Frame numbers.
    amplitudes : mapping of str to float
        Maps channel names ("location", "rotation", "scale") to the largest
        offset of that channel (length, radians, scale factor), >= 0.

    Returns
    -------
    dict of str to (objects, frames, 3) ndarray
        The offsets of each channel of ``amplitudes``.

    Raises
    ------
    InvalidInputError
        If the settings are not NoiseSettings, a channel is unknown or its
        amplitude invalid, or there are no names.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import noise
    >>> settings = noise.NoiseSettings(octaves=3, loop_period=24)
    >>> wobble = noise.transform_noise(settings, ["Cube", "Sphere"], [1, 2, 3], {"location": 0.2})
    >>> wobble["location"].shape, bool(np.all(np.abs(wobble["location"]) <= 0.2))
    ((2, 3, 3), True)
    """
    if not isinstance(settings, NoiseSettings):
        raise InvalidInputError(f"settings must be NoiseSettings, got {type(settings).__name__}")
    channels = tuple(amplitudes)
    if not channels or set(channels) - {"location", "rotation", "scale"}:
        raise InvalidInputError(f"amplitudes must name channels among location, rotation, scale, got {channels}")
    for channel in channels:
        check_number(f"{channel} amplitude", amplitudes[channel], 0.0, True)
    names = list(names)
    if not names:
        raise InvalidInputError("transform noise needs at least one object")
    frames = as_float_array(frames, "frames").reshape(-1)
    # The offsets are lattice coordinates; over_time multiplies by frequency.
    points = channel_offsets(names, settings.seed, channels).reshape(-1, 3) / settings.frequency
    values = np.stack([v for _, v in settings._over_time(points, frames, 3, np.float64)], axis=1)
    values = values.reshape(len(names), len(channels), len(frames), 3)
    return {channel: values[:, j] * float(amplitudes[channel]) for j, channel in enumerate(channels)}
