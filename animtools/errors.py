"""Exception types raised by the animtools core.

Every error the core raises on bad input derives from :class:`AnimToolsError`,
so a Blender operator can catch that one type and turn its message into a
report (the way Rigify turns ``MetarigError`` into one).  Each subclass also
derives from the closest built-in exception, so plain-Python callers can catch
``ValueError`` or ``ArithmeticError`` as they are used to.
"""


class AnimToolsError(Exception):
    """Base class of every error raised by the animtools core."""


class InvalidInputError(AnimToolsError, ValueError):
    """Input has the wrong shape, is not finite, or is out of range."""


class SingularMatrixError(AnimToolsError, ArithmeticError):
    """A matrix is singular or too close to singular to factor reliably.

    ``indices`` holds the positions (in the leading batch dimensions) of the
    offending matrices, so a caller with a batch can find them.
    """

    def __init__(self, message, indices=()):
        super().__init__(message)
        self.indices = indices


class DegenerateGeometryError(AnimToolsError, ValueError):
    """Geometry lacks the extent an operation needs.

    Raised for a zero-length vector or axis, a zero-area polygon, or a concave
    polygon where only convex ones are defined.
    """


class UnstableIntegrationError(AnimToolsError, ArithmeticError):
    """A time integration blew up: its state stopped being finite, its energy
    grew although nothing feeds energy in, or an implicit step's Newton
    iteration failed to converge.

    ``time`` is the simulated time at which it was detected and ``step`` the
    step size in use, so a caller can suggest a smaller one.
    """

    def __init__(self, message, time=None, step=None):
        super().__init__(message)
        self.time = time
        self.step = step
