"""veloce_pin: dynamics, identification and model-based control of the VELOCE parallel robot.

Specification: H. Saied et al., "Actuator and Friction Dynamics Formulation in Control of PKMs:
From Design to Real-Time Experiments", IROS 2018. Equation numbers in docstrings refer to it.
"""

import os as _os

# All linear algebra here is on tiny matrices (4x4 to 28x28) called thousands of times per second
# of simulation; OpenBLAS worker threads only add synchronisation cost (seen here: a 24x24 LU solve
# at 0.7 ms instead of 5 us on a loaded 2-core machine). Takes effect if numpy is not imported yet;
# an explicit user setting wins.
_os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

__version__ = "0.1.0"
