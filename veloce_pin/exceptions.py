"""Exceptions of veloce_pin.

Every error names what was wrong: the file, key, chain, frame, column or row. All inherit from
:class:`VelocePinError`, so a caller can catch the package's errors in one clause.
"""


class VelocePinError(Exception):
    """Base class of every error raised by veloce_pin."""


class ParameterError(VelocePinError, ValueError):
    """A parameter file or override is wrong: unknown key, missing key, wrong shape, non-physical value."""


class UnreachablePoseError(VelocePinError, ValueError):
    """The inverse kinematics has no real solution for a chain (the pose is outside the workspace)."""


class ConvergenceError(VelocePinError, RuntimeError):
    """An iterative solver (forward kinematics, loop-closure assembly) did not converge."""


class SingularityError(VelocePinError, ValueError):
    """A configuration is singular or too badly conditioned for the requested computation."""


class ModelError(VelocePinError, ValueError):
    """A URDF, closure file or Pinocchio model is inconsistent (missing frame, joint or link)."""


class LogFormatError(VelocePinError, ValueError):
    """A log file is malformed: missing column, NaN, non-increasing time (names the column and row)."""


class SimulationError(VelocePinError, RuntimeError):
    """A simulation diverged or produced a non-finite state."""


class PlantFileError(ParameterError):
    """A plant (truth) file has an unknown key, a wrong length or a non-physical value."""


class ArgumentError(VelocePinError, ValueError):
    """A function or command argument has a value outside its domain (unknown name, wrong shape, out of range)."""


class DataError(VelocePinError, ValueError):
    """The data cannot support the requested computation: too few samples, no motion, non-finite values."""


class CodegenError(VelocePinError, RuntimeError):
    """Generating, compiling or running the C code failed (compiler missing, unexpected CasADi output)."""


class InvariantError(VelocePinError, AssertionError):
    """An internal consistency check failed (a bug, not bad input): the message says which invariant."""


class OutputError(VelocePinError, OSError):
    """An output path cannot be written: read-only folder, a folder where a file is expected, a parent that is
    a file, a non-empty folder the toolkit did not create (names the path and the reason)."""
