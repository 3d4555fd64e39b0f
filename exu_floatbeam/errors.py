"""Exception hierarchy of exu_floatbeam.

Every error the package raises on purpose derives from :class:`FloatBeamError`;
the concrete classes also derive from the matching builtin, so callers may catch
either ``ParameterError`` or plain ``ValueError`` (``ParameterTypeError`` is both
a ``ParameterError`` and a ``TypeError``).
"""


class FloatBeamError(Exception):
    """Base class of all exu_floatbeam errors."""


class ParameterError(FloatBeamError, ValueError):
    """An argument has an invalid value (names the argument, the value, what was expected)."""


class ParameterTypeError(ParameterError, TypeError):
    """An argument has the wrong type (names the argument, the type received, what was expected)."""


class CurveError(FloatBeamError, ValueError):
    """A substrate curve cannot be built from the given data."""


class SolverError(FloatBeamError, RuntimeError):
    """Time integration failed; the message carries the integrator's message and the time reached."""


class SolutionFileError(FloatBeamError, ValueError):
    """A solution file cannot be read: it is missing, truncated, corrupt or of another format."""


class OutputError(FloatBeamError, OSError):
    """A result file or folder cannot be written (names the path and the reason)."""


class PerformanceWarning(UserWarning):
    """A run takes a slower path than it could (e.g. the numpy path for a part the compiled kernels lack)."""
