"""Names of the model variants, in a module that imports nothing.

The single source of these tuples: :mod:`veloce_pin.dynamics.models` and :mod:`veloce_pin.dynamics.symbolic`
import them from here, and so do the command-line options (``veloce-pin codegen``), whose ``choices``
need them without importing NumPy or CasADi.
"""

from __future__ import annotations

__all__ = ["CONVENTIONS", "FORMULATIONS"]

#: the two readings of J in eqs. (8)-(9) (see :mod:`veloce_pin.dynamics.models`)
CONVENTIONS: tuple[str, ...] = ("consistent", "as-published")
#: inverse-kinematics formulation of the symbolic model: "algebraic" (sqrt only) or "trig" (atan2/acos/cos/sin)
FORMULATIONS: tuple[str, ...] = ("algebraic", "trig")
