"""Random numbers, Perlin-style noise and turbulence, and their animation
(Appendix B.6).

Value noise, turbulence and fractal sums (B.6.1, B.6.2), vectorised
-------------------------------------------------------------------
``BOOK_PERMUTATION``, ``catmull_rom_weights``, ``DEFAULT_SEED``, ``field``,
``fractal``, ``fractal_octaves``, ``loop_time_periods``, ``noise``,
``NoiseField``, ``release``, ``SPLINE_BOUND``, ``TABMASK``, ``TABSIZE``,
``turbulence``, ``turbulence_octaves``, ``vector_noise``

The book's random number generator (B.6.3), reproducible on every platform
--------------------------------------------------------------------------
``integer_seed``, ``MODULUS``, ``RandomNumbers``, ``string_seed``

Animated noise for bakes: vertex displacement and transform wobble (B.6)
------------------------------------------------------------------------
``MODES``, ``DIRECTIONS``, ``MAX_OCTAVES``, ``RANGES``, ``NoiseSettings``,
``check_number``, ``displacements``, ``transform_noise``, ``channel_offsets``
"""

# Each private module lists its public names in its __all__; the package re-exports them.
from . import _noise, _random_numbers, _animation
from ._noise import *  # noqa: F403
from ._random_numbers import *  # noqa: F403
from ._animation import *  # noqa: F403

__all__ = [
    *_noise.__all__,
    *_random_numbers.__all__,
    *_animation.__all__,
]
