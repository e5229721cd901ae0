"""Argument checks: the one conversion of a caller's array to floats and the one rule of a positive number, each
failing with a package error naming the argument (and its unit).

``np.asarray(value, dtype=float)`` raises numpy's own ``ValueError`` / ``TypeError`` on text, a mapping or an object
array, and turns complex numbers into a ``ComplexWarning``; a period or a speed of 0 divides into NaN or inf torques
far from the call. Public functions taking arrays (the kinematics' states, the filters' signals, a log's fields)
convert through :func:`real_array`, and periods, durations, speeds and windows pass :func:`positive` or
:func:`non_negative` (NaN and inf fail both: every comparison with NaN is false).
"""

from __future__ import annotations

import math
import numbers

from veloce_pin.exceptions import ArgumentError

__all__ = ["real_array", "finite", "positive", "non_negative"]


def real_array(name: str, value, error: type[Exception] = ArgumentError, unit: str | None = None):
    """``value`` as a float array (numpy); text, complex, or values that are not numbers raise one ``error`` naming
    ``name`` (``unit``: its unit, in the message) and the first values."""
    import numpy as np  # here: the command-line parser imports this module, and nothing heavy

    a = np.asarray(value) if not isinstance(value, dict) else np.asarray(value, dtype=object)
    if a.dtype.kind not in "biuf":
        try:
            if a.dtype.kind in "cUSV":
                raise TypeError
            a = a.astype(float)
        except (TypeError, ValueError):
            raise error(f"{name} must be an array of real numbers{f' [{unit}]' if unit else ''}, got "
                        f"{type(value).__name__} of dtype {a.dtype} ({np.ravel(a)[:3].tolist()!r:.60})") from None
    return a.astype(float, copy=False)


def _checked(name: str, value, unit: str | None, ok, what: str):
    units = (f" {what}" if what else "") + (f" [{unit}]" if unit else "")
    scalar = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if not scalar:
        import numpy as np

        try:
            arr = real_array(name, value, unit=unit)
        except ArgumentError:
            arr = None
        if arr is None or arr.ndim == 0 or isinstance(value, (str, bytes)):
            raise ArgumentError(f"{name} must be a finite number{units}, got {value!r:.60}")
        if not bool((np.isfinite(arr) & ok(arr)).all()):
            raise ArgumentError(f"{name} must be finite numbers{units}, got {value!r:.60}")
        return arr
    x = float(value)
    if not (math.isfinite(x) and ok(x)):
        raise ArgumentError(f"{name} must be a finite number{units}, got {value!r}")
    return x


def positive(name: str, value, unit: str | None = None):
    """``value`` (a number: as a float; an array: every element) if finite and > 0 [``unit``], else one
    :class:`ArgumentError` naming ``name``, the value and the unit."""
    return _checked(name, value, unit, lambda v: v > 0, "> 0")


def non_negative(name: str, value, unit: str | None = None):
    """As :func:`positive`, for a finite value >= 0 [``unit``]."""
    return _checked(name, value, unit, lambda v: v >= 0, ">= 0")


def finite(name: str, value, unit: str | None = None):
    """As :func:`positive`, for any finite value [``unit``]."""
    return _checked(name, value, unit, lambda v: True, "")
