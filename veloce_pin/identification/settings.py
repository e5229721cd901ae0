"""Default settings of the identification pipelines, in a module that imports nothing.

The single source of these constants: the pipelines (:mod:`veloce_pin.identification.base_parameters`,
:mod:`veloce_pin.identification.friction`, :mod:`veloce_pin.identification.excitation`) import them from
here, and so do the command-line options (``veloce-pin identify``, ``identify-friction``, ``excite``),
whose help strings show them without importing CasADi, SciPy or Pinocchio. The reasons for each value
are given in the docstring of the pipeline that uses it.
"""

from __future__ import annotations

__all__ = [
    "METHODS", "IV_METHODS", "DEFAULT_WINDOW_S", "DEFAULT_DEGREE", "DEFAULT_DECIMATION", "DEFAULT_V_MIN_RAD_S",
    "TORQUE_TIMINGS", "FRICTION_WINDOW_S", "FRICTION_V_MIN_RAD_S", "EXCITATION_DURATION_S",
    "EXCITATION_MAX_FREQUENCY_HZ", "DIAGNOSIS_WINDOW_S", "MIN_FILTER_DEGREE", "MAX_FILTER_DEGREE",
]

# --- base-parameter identification of Gamma^2, eq. (11) (identification/base_parameters.py) ---
#: estimators: ordinary / weighted least squares, bounded (physical), instrumental variables
METHODS: tuple[str, ...] = ("ols", "wls", "physical", "iv", "physical-iv")
#: methods that need the instruments (the log's reference q_ref_rad)
IV_METHODS: tuple[str, ...] = ("iv", "physical-iv")
#: local-polynomial filter window [s]
DEFAULT_WINDOW_S = 0.1
#: local-polynomial degree [-]
DEFAULT_DEGREE = 4
#: lowest and highest local-polynomial degree the toolkit accepts [-] (the commands' ``--degree``, a model file's
#: ``signals.degree``, the diagnosis): every pipeline takes the second derivative q'', which needs degree >= 2;
#: ASSUMED upper bound: the noise gain of the filter's derivatives grows with the degree; above 7 the second
#: derivative of a 1 kHz encoder signal is noise
MIN_FILTER_DEGREE = 2
MAX_FILTER_DEGREE = 7
#: keep every n-th sample [-] (1 kHz -> 100 Hz)
DEFAULT_DECIMATION = 10
#: rows (sample, joint) with |q'_j| below this are left out [rad/s]
DEFAULT_V_MIN_RAD_S = 0.05
#: "zoh": tau is a command held over the following period (simulated / real drives); "sampled": tau
#: is a torque measured at the time stamp.
TORQUE_TIMINGS: tuple[str, ...] = ("zoh", "sampled")

# --- friction identification of Sec. V-B, eqs. (17)-(18) (identification/friction.py) ---
#: derivative window of the local cubic fit [s]
FRICTION_WINDOW_S = 0.03
#: samples with |q'| below this are left out [rad/s]
FRICTION_V_MIN_RAD_S = 0.05

# --- exciting trajectory design (identification/excitation.py) ---
#: duration T of the Fourier-series trajectory [s]
EXCITATION_DURATION_S = 6.0
#: highest harmonic [Hz]; H = round(f T) harmonics
EXCITATION_MAX_FREQUENCY_HZ = 1.5
#: SLSQP iteration limit of the design [-] (ASSUMED: the optimum's condition number stops improving well before)
EXCITATION_MAX_ITER = 200
#: SLSQP iteration limit of a separating trajectory's design, per candidate duration [-] (identification/separation.py;
#: ASSUMED: up to three durations are tried, each a full design, so fewer iterations each)
SEPARATION_MAX_ITER = 60

# --- model-discrepancy diagnosis (diagnosis/engine.py, diagnosis/window.py) ---
#: filter window [s] where none is given or chosen. ASSUMPTION: 0.05 s, a cubic's -3 dB near 70 Hz; a URDF
#: diagnosis chooses its window by the raw torque (diagnosis/window.py)
DIAGNOSIS_WINDOW_S = 0.05
