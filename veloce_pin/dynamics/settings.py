"""Names of the model variants, in a module that imports nothing.

The single source of these tuples: :mod:`veloce_pin.dynamics.models` and :mod:`veloce_pin.dynamics.symbolic`
import them from here, and so do the command-line options (``veloce-pin codegen``), whose ``choices``
need them without importing NumPy or CasADi.
"""

from __future__ import annotations

__all__ = ["CONVENTIONS", "FORMULATIONS", "FOREARM_MODES", "TORQUE_MODELS"]

#: the two readings of J in eqs. (8)-(9) (see :mod:`veloce_pin.dynamics.models`)
CONVENTIONS: tuple[str, ...] = ("consistent", "as-published")
#: inverse-kinematics formulation of the symbolic model: "algebraic" (sqrt only) or "trig" (atan2/acos/cos/sin)
FORMULATIONS: tuple[str, ...] = ("algebraic", "trig")
#: forearm rod models: "point-mass" (m/2 at each end: assumption 2 of the paper) or "uniform-rod" (thin uniform rod)
FOREARM_MODES: tuple[str, ...] = ("point-mass", "uniform-rod")
#: models ``veloce-pin torque`` evaluates (see :mod:`veloce_pin.dynamics.torques`)
TORQUE_MODELS: tuple[str, ...] = ("gamma", "gamma1", "gamma2", "gamma3", "full")
