"""Full dynamic identification of Gamma^2 (eq. (11)): the 23 base parameters from a log.

Pipeline (:func:`identify`)
---------------------------
1. Signals (:func:`prepare_signals`, the ``"base-identification"`` preset of the one pipeline
   :func:`veloce_pin.measurement.signals.prepare_signals`): the MEASURED joint angles q (encoder) and
   the COMMANDED torque tau of the log. q', q'' by the local polynomial of degree 4 on the time stamps
   (window ``window_s`` = 0.1 s by default, -3 dB near 0.9 (p+1)/h = 45 Hz). Degree 4, not 3: the
   second derivative of a degree-3 (= degree-2) fit attenuates the excitation's highest harmonic
   noticeably, which biases every inertia up by as much, while degree 4 keeps it unattenuated to
   within rounding. The filter removes the quantisation noise of the 20000 counts/rev encoder, whose
   raw double difference is orders of magnitude larger than q''. tau goes through the SAME operator
   (both sides of tau = Y beta see the same filter); with ``torque_timing="zoh"`` (default: a
   command held by the drive over the next period) the torque acting around t_k is taken as
   (tau_k-1 + tau_k) / 2 first (a half-period shift, which would otherwise appear as a
   systematic residual). One window is trimmed at each end (one-sided fits).
2. Decimation by ``decimation`` (default 10: 1 kHz -> 100 Hz, still > 20 x the signal bandwidth):
   the filtered signals are band-limited, so the dropped samples carry little new information;
   the residuals of neighbouring kept samples remain correlated (the window spans 5 of them),
   which the HAC standard errors below account for.
3. The pose X = FK(q) (Newton, started from the log's reference pose when present) and X', X''
   (:func:`veloce_pin.robot.kinematics.cartesian_motion`), then the full regressor Y (4 x 32) of
   :func:`veloce_pin.dynamics.regressors.regressor_function` at the measured motion (CasADi, mapped over the
   samples) and its base columns Y_b (:func:`veloce_pin.dynamics.regressors.base_parameters`, 23 columns):
   m_up + payload, m_low, I_tool, per joint I_a + J, m_a r_a, B + f_v, f_c, d.
   The Stribeck and ripple terms of the model (fixed, zero by default) are subtracted from tau
   (they are not linear in theta); the torque gain (a divisor, not linear) multiplies tau (the
   drive applies k tau).
4. Rows (sample, joint) with |q'_j| < ``v_min_rad_s`` (0.05 rad/s) are left out: there the sign of
   the ESTIMATED velocity is decided by the encoder noise while the plant's friction is smooth
   through zero (tanh(v / 0.01 rad/s)), so sign(q') would be wrong half of the time. So are the rows
   within +-window/2 of a sign change of q'_j (``exclude_reversals``): the filtered torque smears the
   Coulomb jump 2 f_c over the whole window while sign(q') jumps at once, a systematic residual that
   would bias f_c and every parameter correlated with it.
5. Estimation on the stacked system A beta = y, columns scaled to unit norm for the solve:
   ``ols``: least squares; ``wls``: rows of joint j weighted by 1 / sigma_j^2 (residual variance of
   joint j), iterated to a fixed point (<= 20 passes, relative change < 1e-9); ``physical``: the WLS
   weights, then bounded least squares (``scipy.optimize.lsq_linear``, method ``bvls``, an exact
   active-set solver) with m_up + payload, m_low, I_tool, I_a + J >= 0, f_c >= 0 and
   B + f_v >= B (the published rotor damping, so f_v >= 0); m_a r_a and d are free.
5b. Instrumental variables (IDIM-IV, Janot, Gautier et al.): ``iv`` and ``physical-iv``. Why: the log's
   torque is the COMMAND of a closed loop, tau = ff + K_p (q_d - q_meas) + K_v (...), so it carries
   the loop's reaction to the noise (encoder quantisation: K_p = 4000 N m/rad x 1 count = 1.26 N m;
   torque noise: the reaction to the motion it causes), and the motion in the regressor carries the
   same noise-driven component. The equation error is then correlated with A and least squares is
   biased, worst for the weakly excited I_tool; the bias remains with the TRUE joint angles in the
   regressor, so it is not an errors-in-variables effect of the encoder alone. Instruments: Z = the base
   regressor on the REFERENCE motion
   (the log's ``q_ref_rad`` through the same filter, trimming and decimation,
   :func:`instrument_signals`), independent of both noises and strongly correlated with A (the
   tracking error is ~0.07 mrad). ``iv``: beta = (Z^T W A)^-1 Z^T W y, W the joint weights
   iterated on the residuals y - A beta as for ``wls``. ``physical-iv``: the same weights, then
   bounded 2SLS: bvls (bounds of ``physical``) on the projection A_Z = Z (Z^T W Z)^-1 Z^T W A, which
   equals ``iv`` when no bound is active (tested). Needs a log with the reference (qref1..4_rad).
6. Standard errors: sandwich covariance (A^T W A)^-1 S (A^T W A)^-1 with S the Newey-West (Bartlett)
   estimate of the covariance of the per-sample scores sum_j w_j a_kj e_kj over
   L = ceil(2 window / (decimation dt)) lags: valid for residuals correlated in time (filtering)
   and across joints; the i.i.d. formula sigma^2 (A^T W A)^-1 is reported too (``stderr_iid``).
   For ``physical`` the covariance is that of the free parameters; parameters at a bound get
   stderr 0 and are listed in ``at_bound``. Correlation = cov / (se se^T). For the IV methods the
   same sandwich with A_Z in place of A and the residuals of A itself, i.e.
   (Z^T W A)^-1 S_Z (A^T W Z)^-1, S_Z the Newey-West covariance of the scores of Z; ``stderr_iid``
   = sigma^2 (Z^T W A)^-1 Z^T W Z (A^T W Z)^-1. The IV HAC stderr is optimistic (the Newey-West
   estimate of S_Z from one log underestimates the scatter of the estimates over noise realisations,
   most for the weakly excited I_tool), while ``stderr_iid`` is not; for the IV methods the reported
   ``stderr`` is therefore the larger of the two, per parameter.

Writing a parameter file (:meth:`BaseEstimate.as_params`)
-----------------------------------------------------------
Each base parameter goes into ONE entry of :mod:`veloce_pin.params`, the rest of the nominal file
kept, so that ``models.gamma2(p_identified)`` reproduces Y_b beta exactly (tested):

* m_up + payload -> ``inertia.plate_upper_mass_kg`` = beta - tool_mass - payload_kg - n_up m_rod
  (``VeloceParams.plate_masses_kg``); ``payload_kg`` stays the nominal (known) one, so an unknown
  payload is absorbed into the plate and a scenario's own payload is added on top later;
* m_low -> ``inertia.plate_lower_mass_kg`` = beta - n_low m_rod;  I_tool -> ``inertia.tool_inertia_kgm2``;
* I_a + J -> ``model_terms.arm_inertia_extra_kgm2`` = beta - J(convention) - (I_ra + m_rod L_a^2):
  J (the rotor) is kept nominal, the identified difference goes to the arm;
* m_a r_a -> ``model_terms.arm_first_moment_extra_kgm`` = beta - (m_ra r_ra + m_rod L_a);
* B + f_v -> ``friction.viscous_Nms_rad`` = beta - B (rotor damping kept nominal);
* f_c -> ``friction.coulomb_Nm``; d -> ``friction.offset_Nm``.

Non-physical values (f_c < 0, f_v < 0, a non-positive mass) cannot be written (the parameter file
refuses them): :meth:`as_params` raises :class:`NonPhysicalEstimateError` naming the parameter,
with ``ols``/``wls`` pointing at ``--method physical``. The torque gain is not identified (not
linear in the parameters: it scales tau as a whole) and stays nominal.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import scipy.optimize

from veloce_pin import files
from veloce_pin.dynamics import friction, models
from veloce_pin.dynamics.models import actuator_inertia_kgm2
from veloce_pin.dynamics.regressors import THETA_NAMES, THETA_UNITS, BaseParameters, base_parameters, regressor_function
from veloce_pin.dynamics.symbolic import evaluate
from veloce_pin.exceptions import ArgumentError, ConvergenceError, DataError, InvariantError, ParameterError
from veloce_pin.identification.settings import (
    DEFAULT_DECIMATION,
    DEFAULT_DEGREE,
    DEFAULT_V_MIN_RAD_S,
    DEFAULT_WINDOW_S,
    IV_METHODS,
    METHODS,
    TORQUE_TIMINGS,
)
from veloce_pin.measurement.checks import check_excitation
from veloce_pin.measurement.logs import Log
from veloce_pin.measurement.signals import Signals
from veloce_pin.measurement.signals import prepare_signals as _pipeline
from veloce_pin.params import N_CHAINS, VeloceParams, default_params
from veloce_pin.robot import kinematics as K

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["METHODS", "IV_METHODS", "TORQUE_TIMINGS", "DEFAULT_WINDOW_S", "DEFAULT_DEGREE", "DEFAULT_DECIMATION",
           "DEFAULT_V_MIN_RAD_S", "NonPhysicalEstimateError", "prepare_signals", "instrument_signals",
           "fixed_model_terms",
           "base_regressor_at", "nominal_beta", "BaseEstimate", "physical_bounds", "params_from_beta", "identify",
           "plant_theta", "predicted_command", "validate", "validation_figure", "paper_problem_for_report",
           "paper_problem_figure", "STRIBECK_JOINT3"]



class NonPhysicalEstimateError(ParameterError):
    """An estimate cannot be written as a parameter file (negative friction, non-positive mass)."""


def prepare_signals(log: Log, p: VeloceParams, *, window_s: float = DEFAULT_WINDOW_S, degree: int = DEFAULT_DEGREE,
                    decimation: int = DEFAULT_DECIMATION, trim_s: float | None = None,
                    torque_timing: str = "zoh") -> Signals:
    """Steps 1-3 of the module doc: the ``"base-identification"`` pipeline of
    :func:`veloce_pin.measurement.signals.prepare_signals` (filtering, zero-order-hold torque timing,
    trimming of ``trim_s`` [s] (default one window), decimation, reversal flags), then the Cartesian
    motion X = FK(q), X', X'' (:func:`veloce_pin.robot.kinematics.cartesian_motion`, Newton started
    from the log's reference pose where present, else the home pose)."""
    if log.n_joints != N_CHAINS:
        raise ArgumentError(f"full identification needs a 4-joint VELOCE log, got {log.n_joints} joints")
    sig = _pipeline(log, "base-identification", window_s=window_s, degree=degree, decimation=decimation,
                    trim_s=trim_s, torque_timing=torque_timing)
    X0 = log.x_ref[sig.index] if log.x_ref is not None else K.home_pose(p)
    X, Xd, Xdd = K.cartesian_motion(p, sig.q_rad, sig.dq_rad_s, sig.ddq_rad_s2, X0)
    return sig.with_cartesian(X, Xd, Xdd)


def instrument_signals(log: Log, p: VeloceParams, sig: Signals) -> Signals:
    """Signals of the REFERENCE motion for the instruments of ``iv`` / ``physical-iv`` (step 5b of
    the module doc): the log's ``q_ref_rad`` [rad] through the same filter, trimming and decimation
    as ``sig`` (its settings), so that Z is sampled at the same time stamps as the regressor."""
    if log.q_ref_rad is None:
        raise DataError("instrumental-variable identification needs the reference joint angles: the log has no "
                        "columns qref1_rad..qref4_rad (q_ref_rad); use --method physical / ols / wls on this log")
    if not np.all(np.isfinite(log.q_ref_rad)):
        row = int(np.flatnonzero(~np.all(np.isfinite(log.q_ref_rad), axis=1))[0])
        raise DataError(f"the log's reference joint angles (qref1_rad..qref4_rad) are not finite at row {row}")
    st = sig.settings
    ref_log = Log(t_s=log.t_s, q_rad=log.q_ref_rad, tau_Nm=log.tau_Nm, q_ref_rad=log.q_ref_rad, x_ref=log.x_ref,
                  meta=log.meta)
    zs = prepare_signals(ref_log, p, window_s=st["window_s"], degree=st["degree"], decimation=st["decimation"],
                         trim_s=st["trim_s"], torque_timing=st["torque_timing"])
    if zs.t_s.shape != sig.t_s.shape or not np.array_equal(zs.t_s, sig.t_s):
        raise ArgumentError("instrument signals are not sampled like the regressor (different log for the signals?)")
    return zs


def fixed_model_terms(p: VeloceParams, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """Stribeck + ripple torque [N m] of the model ``p`` (not linear in theta; zero by default): the law of
    :mod:`veloce_pin.dynamics.friction` with f_c = f_v = d = 0 and ``p``'s Stribeck and ripple terms."""
    f = p.friction
    stribeck = friction.friction_torque(qd, 0.0, 0.0, 0.0, f.stribeck_extra_Nm, f.stribeck_velocity_rad_s,
                                        smoothing_rad_s=f.coulomb_smoothing_rad_s)
    return stribeck + models.ripple_torque(p, q)


def base_regressor_at(p: VeloceParams, base: BaseParameters, sig: Signals) -> np.ndarray:
    """Y_b (n, 4, n_base) at the measured motion of ``sig``."""
    Y, _ = evaluate(regressor_function(p), sig.X, sig.Xd, sig.Xdd)
    return base.base_regressor(Y)


def nominal_beta(p: VeloceParams, base: BaseParameters, convention: str = "consistent") -> np.ndarray:
    from veloce_pin.dynamics.regressors import theta_from_params
    return base.beta(theta_from_params(p, convention))


def base_names(base: BaseParameters) -> list[str]:
    return list(base.combinations)


def base_units(base: BaseParameters) -> list[str]:
    return [THETA_UNITS[c] for c in base.independent]


@dataclass
class BaseEstimate:
    """Identified base parameters (order and names of :class:`veloce_pin.dynamics.regressors.BaseParameters`)."""

    method: str
    names: list
    units: list
    beta: np.ndarray
    stderr: np.ndarray          # HAC sandwich (module doc)
    stderr_iid: np.ndarray
    correlation: np.ndarray
    covariance: np.ndarray
    nominal: np.ndarray         # beta of the model the identification started from
    residual_rms_Nm: np.ndarray  # (4,) per joint, on the rows used
    joint_weights: np.ndarray   # (4,) 1 / sigma_j^2 used (1 for ols)
    at_bound: list
    condition_number: float     # of the column-scaled stacked base regressor
    n_rows: int
    n_samples: int
    base: BaseParameters = field(repr=False)
    model_params: VeloceParams = field(repr=False)
    convention: str = "consistent"
    settings: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        rows = []
        for i, n in enumerate(self.names):
            rel = abs(self.stderr[i] / self.beta[i]) if self.beta[i] != 0 else math.inf
            rows.append({"name": n, "unit": self.units[i], "estimate": float(self.beta[i]),
                         "stderr": float(self.stderr[i]),
                         "stderr_iid": float(self.stderr_iid[i]),
                         "relative_stderr": float(rel) if math.isfinite(rel) else None,
                         "nominal": float(self.nominal[i]), "at_bound": n in self.at_bound})
        return {"method": self.method, "parameters": rows, "correlation": np.round(self.correlation, 6).tolist(),
                "residual_rms_Nm": self.residual_rms_Nm.tolist(), "joint_weights": self.joint_weights.tolist(),
                "condition_number": self.condition_number, "n_rows": self.n_rows, "n_samples": self.n_samples,
                "convention": self.convention, "settings": self.settings,
                "non_physical": self.non_physical()}

    def non_physical(self) -> list[str]:
        """Names of estimates outside the physical ranges of :func:`physical_bounds`."""
        lb, ub = physical_bounds(self.base, self.model_params, self.convention)
        return [self.names[i] for i in range(len(self.beta)) if self.beta[i] < lb[i] - 1e-12 or self.beta[i] > ub[i]]

    def as_params(self, p: VeloceParams | None = None) -> VeloceParams:
        """A parameter set with these estimates written in (module doc), from ``p`` (default: the model used).

        The payload known during the identification (``model_params.inertia.payload_kg``, e.g. a
        scenario's) is taken out of m_up + payload; the written file keeps ``p``'s own payload_kg."""
        return params_from_beta(self.model_params if p is None else p, self.base, self.beta, self.convention,
                                origin=f"identified ({self.method})", method=self.method,
                                known_payload_kg=float(self.model_params.inertia.payload_kg))


def physical_bounds(base: BaseParameters, p: VeloceParams, convention: str = "consistent"):
    """(lb, ub) of the base parameters for ``physical`` (module doc, step 5)."""
    lb = np.full(base.rank, -np.inf)
    ub = np.full(base.rank, np.inf)
    for r, c in enumerate(base.independent):
        name = THETA_NAMES[c]
        stem = name.rsplit("_", 1)[0] if name[-1].isdigit() else name
        if stem in ("m_up", "m_low", "I_tool", "I_a", "fc"):
            lb[r] = 0.0
        elif stem == "B":
            lb[r] = float(p.actuator.damping_Nms_rad)  # B + f_v >= B  <=>  f_v >= 0
    return lb, ub


def params_from_beta(p: VeloceParams, base: BaseParameters, beta: np.ndarray, convention: str = "consistent", *,
                     origin: str = "identified", method: str = "",
                     known_payload_kg: float | None = None) -> VeloceParams:
    """Write base-parameter values into a parameter set (mapping of the module doc); ``known_payload_kg``
    [kg] is the payload the identified m_up + payload contains knowingly (default: ``p``'s)."""
    g, i = p.geometry, p.inertia
    vals = {THETA_NAMES[c]: float(beta[r]) for r, c in enumerate(base.independent)}
    expected = {"m_up", "m_low", "I_tool"} | {f"{n}_{j}" for n in ("I_a", "mra", "B", "fc", "d") for j in range(1, 5)}
    if set(vals) != expected:
        raise InvariantError(f"unexpected base parameters {sorted(vals)}; the mapping to params.py expects "
                             f"{sorted(expected)}")
    n_low = int(p.lower_half_mask.sum())
    hint = {"ols": " (use --method physical)", "wls": " (use --method physical)",
            "iv": " (use --method physical-iv)"}.get(method, "")

    def need(cond, what):
        if not cond:
            raise NonPhysicalEstimateError(f"{origin}: {what}: cannot be written to a parameter file{hint}")

    known = i.payload_kg if known_payload_kg is None else known_payload_kg
    up = vals["m_up"] - i.tool_mass_kg - known - (N_CHAINS - n_low) * i.forearm_rod_mass_kg
    low = vals["m_low"] - n_low * i.forearm_rod_mass_kg
    need(up > 0, f"m_up + payload = {vals['m_up']:.6g} kg leaves plate_upper_mass_kg = {up:.6g} kg <= 0")
    need(low > 0, f"m_low = {vals['m_low']:.6g} kg leaves plate_lower_mass_kg = {low:.6g} kg <= 0")
    need(vals["I_tool"] > 0, f"I_tool = {vals['I_tool']:.6g} kg m^2 <= 0")
    Jr = actuator_inertia_kgm2(p, convention)
    Ia0 = i.rear_arm_inertia_kgm2 + i.forearm_rod_mass_kg * g.rear_arm_length_m ** 2
    mra0 = i.rear_arm_mass_kg * i.rear_arm_com_m + i.forearm_rod_mass_kg * g.rear_arm_length_m
    B = float(p.actuator.damping_Nms_rad)
    Ia_extra, mra_extra, fv, fc, d = [], [], [], [], []
    for j in range(1, 5):
        Ia_extra.append(vals[f"I_a_{j}"] - Jr - Ia0)
        mra_extra.append(vals[f"mra_{j}"] - mra0)
        fv.append(vals[f"B_{j}"] - B)
        fc.append(vals[f"fc_{j}"])
        d.append(vals[f"d_{j}"])
        need(fv[-1] >= 0, f"joint {j}: B + f_v = {vals[f'B_{j}']:.6g} N m s/rad < B = {B} gives f_v < 0")
        need(fc[-1] >= 0, f"joint {j}: f_c = {fc[-1]:.6g} N m < 0")
    over = {"inertia": {"plate_upper_mass_kg": up, "plate_lower_mass_kg": low, "tool_inertia_kgm2": vals["I_tool"]},
            "model_terms": {"arm_inertia_extra_kgm2": Ia_extra, "arm_first_moment_extra_kgm": mra_extra},
            "friction": {"viscous_Nms_rad": fv, "coulomb_Nm": fc, "offset_Nm": d}}
    return p.with_overrides(over, origin=origin)


# ---------------------------------------------------------------------------------------------
# estimation
# ---------------------------------------------------------------------------------------------
def _hac_cov(A, e, w, sample, n_lags):
    """Sandwich covariance with Newey-West scores per time sample (module doc, step 6)."""
    Aw = A * w[:, None]
    bread = np.linalg.pinv(A.T @ Aw)
    ns = int(sample.max()) + 1
    g = np.zeros((ns, A.shape[1]))
    np.add.at(g, sample, Aw * e[:, None])
    S = g.T @ g
    for lag in range(1, n_lags + 1):
        wl = 1.0 - lag / (n_lags + 1.0)
        G = g[lag:].T @ g[:-lag]
        S += wl * (G + G.T)
    return bread @ S @ bread


def _solve(As, y, w, lb=None, ub=None):
    sw = np.sqrt(w)
    if lb is None:
        x, *_ = np.linalg.lstsq(As * sw[:, None], y * sw, rcond=None)
        return x, np.zeros(As.shape[1], dtype=bool)
    res = scipy.optimize.lsq_linear(As * sw[:, None], y * sw, bounds=(lb, ub), method="bvls", tol=1e-12,
                                    lsmr_tol="auto", max_iter=2000)
    if res.status < 0 or not np.all(np.isfinite(res.x)):
        raise ConvergenceError(f"bounded least squares failed: {res.message}")
    return res.x, (res.active_mask != 0)


def identify(log: Log, model_params: VeloceParams | None = None, method: str = "ols", *, convention: str = "consistent",
             window_s: float = DEFAULT_WINDOW_S, degree: int = DEFAULT_DEGREE, decimation: int = DEFAULT_DECIMATION,
             v_min_rad_s: float = DEFAULT_V_MIN_RAD_S, exclude_reversals: bool = True, torque_timing: str = "zoh",
             base: BaseParameters | None = None, signals: Signals | None = None,
             instruments: Signals | None = None) -> BaseEstimate:
    """Identify the base parameters of Gamma^2 (eq. (11)) from ``log`` (module doc).

    ``model_params``: the model whose geometry, fixed terms and nominal values are used (default:
    the toolkit's; give the scenario's parameters for a scenario log); ``method`` in :data:`METHODS`.
    ``signals`` / ``instruments``: precomputed :func:`prepare_signals` / :func:`instrument_signals`
    of the same log (the instruments are used by ``iv`` and ``physical-iv`` only).
    """
    if method not in METHODS:
        raise ArgumentError(f"unknown identification method {method!r}; use one of {', '.join(METHODS)}")
    p = default_params() if model_params is None else model_params
    check_excitation(log, n_joints=4, window_s=window_s, degree=degree, source="identify")
    base = base_parameters(p) if base is None else base
    sig = (prepare_signals(log, p, window_s=window_s, degree=degree, decimation=decimation, torque_timing=torque_timing)
           if signals is None else signals)
    Yb = base_regressor_at(p, base, sig)  # (n, 4, nb)
    use_iv = method in IV_METHODS
    if use_iv:
        zsig = instrument_signals(log, p, sig) if instruments is None else instruments
        if zsig.t_s.shape != sig.t_s.shape or not np.array_equal(zsig.t_s, sig.t_s):
            raise ArgumentError("instruments and signals have different time stamps (prepared from different logs "
                                "or settings)")
        Zb = base_regressor_at(p, base, zsig)
    y = sig.tau_Nm * p.model_terms.torque_gain - fixed_model_terms(p, sig.q_rad, sig.dq_rad_s)
    n, _, nb = Yb.shape
    rows = _moving_rows(sig, v_min_rad_s, exclude_reversals).ravel()
    A = Yb.reshape(-1, nb)[rows]
    yv = y.ravel()[rows]
    joint = np.tile(np.arange(4), n)[rows]
    sample = np.repeat(np.arange(n), 4)[rows]
    for j in range(4):
        if np.sum(joint == j) < nb:
            raise DataError(f"joint {j + 1}: only {int(np.sum(joint == j))} samples with |q'| >= {v_min_rad_s} rad/s; "
                            "the log does not excite it (use an exciting trajectory, `veloce-pin excite`)")
    norms = np.linalg.norm(A, axis=0)
    if np.any(norms == 0):
        raise DataError(f"base parameter(s) {[base.combinations[i] for i in np.flatnonzero(norms == 0)]} "
                        "not excited by the log")
    As = A / norms
    cond = float(np.linalg.cond(As))
    if use_iv:
        Zs = Zb.reshape(-1, nb)[rows]
        zn = np.linalg.norm(Zs, axis=0)
        if np.any(zn == 0):
            raise DataError(f"instrument column(s) {[base.combinations[i] for i in np.flatnonzero(zn == 0)]} "
                            "are zero on the reference motion")
        Zs = Zs / zn

    def solve(wrow, lb=None, ub=None):
        """(x, active, As_eff): As_eff = the regressor the (bounded) least squares sees: As itself, or its
        projection on the instruments Z (Z^T W Z)^-1 Z^T W As (2SLS: the IV estimate when unbounded)."""
        if not use_iv:
            return (*_solve(As, yv, wrow, lb, ub), As)
        Ah = Zs @ np.linalg.solve(Zs.T @ (Zs * wrow[:, None]), Zs.T @ (As * wrow[:, None]))
        if lb is None:  # exact IV normal equations (Z^T W As) x = Z^T W y
            x = np.linalg.solve(Zs.T @ (As * wrow[:, None]), Zs.T @ (wrow * yv))
            return x, np.zeros(nb, dtype=bool), Ah
        return (*_solve(Ah, yv, wrow, lb, ub), Ah)

    wj = np.ones(4)
    xs, active, Aeff = solve(wj[joint])
    if method in ("wls", "physical", "iv", "physical-iv"):
        for _ in range(20):
            r = yv - As @ xs  # residuals with the regressor itself (also for IV)
            sig2 = np.array([np.mean(r[joint == j] ** 2) for j in range(4)])
            wj_new = 1.0 / np.maximum(sig2, 1e-300)
            wj_new /= wj_new.max()
            xs_new, _, Aeff = solve(wj_new[joint])
            done = np.max(np.abs(xs_new - xs)) <= 1e-9 * max(np.max(np.abs(xs)), 1e-300)
            wj, xs = wj_new, xs_new
            if done:
                break
    if method in ("physical", "physical-iv"):
        lb, ub = physical_bounds(base, p, convention)
        xs, active, Aeff = solve(wj[joint], lb * norms, ub * norms)
    beta = xs / norms
    e = yv - As @ xs
    w = wj[joint]
    free = ~active
    n_lags = int(math.ceil(2 * window_s / sig.settings["decimated_period_s"]))
    cov = np.zeros((nb, nb))
    cov_iid = np.zeros((nb, nb))
    if free.any():
        # the sandwich with the regressor the solver saw (for IV: the projection on Z, which gives
        # (Z^T W A)^-1 S_Z (A^T W Z)^-1), unscaled, and the residuals of the regressor itself
        Af = (Aeff * norms)[:, free]
        cf = _hac_cov(Af, e, w, sample, n_lags)
        cov[np.ix_(free, free)] = cf
        dof = max(len(yv) - int(free.sum()), 1)
        s2 = float(np.sum(w * e * e)) / dof
        cov_iid[np.ix_(free, free)] = s2 * np.linalg.pinv(Af.T @ (Af * w[:, None]))
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    se_iid = np.sqrt(np.maximum(np.diag(cov_iid), 0.0))
    if method in IV_METHODS:
        # the IV HAC sandwich is optimistic (module doc step 6):
        # report the larger of the two estimates per parameter, and scale the covariance to match
        scale = np.where(se > 0, np.maximum(se, se_iid) / np.where(se > 0, se, 1.0), 1.0)
        se = np.maximum(se, se_iid)
        cov = cov * np.outer(scale, scale)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    corr = np.where(np.outer(se, se) > 0, corr, 0.0)
    np.fill_diagonal(corr, np.where(se > 0, 1.0, 0.0))
    rms = np.array([math.sqrt(float(np.mean(e[joint == j] ** 2))) for j in range(4)])
    settings = dict(sig.settings)
    settings.update({"v_min_rad_s": v_min_rad_s, "exclude_reversals": exclude_reversals, "method": method,
                     "hac_lags": n_lags, "model_params": p.origin,
                     "solver": {"ols": "numpy.linalg.lstsq (column-scaled)", "wls": "iterated weighted lstsq",
                                "physical": "scipy.optimize.lsq_linear bvls, WLS weights",
                                "iv": "instrumental variables (Z = base regressor on the reference q_ref), "
                                      "iterated joint weights",
                                "physical-iv": "bounded 2SLS: scipy.optimize.lsq_linear bvls on the projection of the "
                                               "regressor on the reference instruments, IV weights"}[method],
                     "stderr": "HAC sandwich (Newey-West, Bartlett) over time samples; stderr_iid: "
                               "sigma^2 (A^T W A)^-1"})
    return BaseEstimate(method=method, names=base_names(base), units=base_units(base), beta=beta, stderr=se,
                        stderr_iid=se_iid,
                        correlation=corr, covariance=cov, nominal=nominal_beta(p, base, convention),
                        residual_rms_Nm=rms,
                        joint_weights=wj, at_bound=[base.combinations[i] for i in np.flatnonzero(active)],
                        condition_number=cond, n_rows=int(len(yv)), n_samples=int(n), base=base, model_params=p,
                        convention=convention, settings=settings)


# ---------------------------------------------------------------------------------------------
# truth of a simulated plant, validation
# ---------------------------------------------------------------------------------------------
def plant_theta(cfg) -> np.ndarray:
    """theta (:data:`veloce_pin.dynamics.regressors.THETA`) of a plant's truth
    (:class:`veloce_pin.sim.plant.PlantConfig`):
    rigid body from ``cfg.params`` (incl. its payload), J = the plant's rotor inertia, B its damping,
    friction its f_c, f_v, d. Exact for Gamma^2 only with point-mass forearms and no Stribeck / ripple."""
    from veloce_pin.dynamics.symbolic import coefficients_from_params
    c = coefficients_from_params(cfg.params, "consistent")
    c = dict(c, J=cfg.rotor_inertia_kgm2, B=cfg.damping_Nms_rad, fc=cfg.coulomb_Nm, fv=cfg.viscous_Nms_rad,
             d=cfg.offset_Nm)
    vals = [c["m_up"], c["payload"], c["m_low"], c["I_tool"]]
    for n in ("I_a", "J", "mra", "B", "fc", "fv", "d"):
        vals.extend(np.broadcast_to(np.asarray(c[n], dtype=float), (4,)).tolist())
    return np.array(vals)


def predicted_command(p: VeloceParams, sig: Signals, convention: str = "consistent") -> np.ndarray:
    """Torque command [N m] the model ``p`` predicts at the measured motion: Gamma^2 / k (models.feedforward)."""
    return models.feedforward(p, "gamma2", sig.X, sig.Xd, sig.Xdd, convention)


def _moving_rows(sig: Signals, v_min_rad_s: float, exclude_reversals: bool) -> np.ndarray:
    """(n, 4) bool: the rows :func:`identify` fits, |q'| >= v_min and (optionally) away from reversals."""
    rows = np.abs(sig.dq_rad_s) >= v_min_rad_s
    if exclude_reversals and sig.near_reversal is not None:
        rows &= ~sig.near_reversal
    return rows


def validate(log: Log, models_by_name: dict, p_geometry: VeloceParams | None = None, *, convention: str = "consistent",
             window_s: float = DEFAULT_WINDOW_S, degree: int = DEFAULT_DEGREE, decimation: int = DEFAULT_DECIMATION,
             v_min_rad_s: float = DEFAULT_V_MIN_RAD_S, figure: str | None = None) -> dict:
    """Predicted (Gamma^2 / k of each parameter set at the measured motion) against measured
    (filtered commanded) torque on ``log``, with the identification's own filter: residual RMS per
    joint [N m] for each model over ALL samples (``residual_rms_Nm``) and over the MOVING samples the
    identification would fit (``residual_rms_moving_Nm``: |q'| >= v_min, away from velocity
    reversals, where sign(q') of a filtered velocity is unreliable), and an optional figure
    (PNG/PDF/SVG, atomic). ``models_by_name``: e.g. {"nominal": p0, "identified": p1}."""
    first = next(iter(models_by_name.values()))
    p0 = first if p_geometry is None else p_geometry
    sig = prepare_signals(log, p0, window_s=window_s, degree=degree, decimation=decimation)
    moving = _moving_rows(sig, v_min_rad_s, True)
    out = {"n_samples": int(len(sig.t_s)), "moving_fraction": moving.mean(axis=0).tolist(), "settings": sig.settings,
           "models": {}}
    preds = {}
    for name, pm in models_by_name.items():
        pred = predicted_command(pm, sig, convention)
        r = sig.tau_Nm - pred
        preds[name] = pred
        out["models"][name] = {"residual_rms_Nm": np.sqrt(np.mean(r ** 2, axis=0)).tolist(),
                               "residual_rms_moving_Nm": [float(np.sqrt(np.mean(r[moving[:, j], j] ** 2)))
                                                          for j in range(4)],
                               "residual_rms_total_Nm": float(np.sqrt(np.mean(r ** 2))),
                               "measured_rms_Nm": np.sqrt(np.mean(sig.tau_Nm ** 2, axis=0)).tolist()}
    if figure is not None:
        files.save_figure(validation_figure(sig, preds), figure)
        out["figure"] = os.fspath(figure)
    return out


def validation_figure(sig: Signals, preds: dict) -> Figure:
    """Measured (filtered command) against predicted torque [N m] per joint over time [s], for each model of
    ``preds`` (name -> (n, 4) predicted command at the samples of ``sig``) with its residual RMS."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 9))
    axes = fig.subplots(4, 1, sharex=True)
    for j, ax in enumerate(axes):
        ax.plot(sig.t_s, sig.tau_Nm[:, j], "k-", lw=1.2, label="measured (filtered command)")
        for (name, pred), style in zip(preds.items(), ("C3--", "C0-", "C2:", "C1-.")):
            rms = float(np.sqrt(np.mean((sig.tau_Nm[:, j] - pred[:, j]) ** 2)))
            ax.plot(sig.t_s, pred[:, j], style, lw=1.0, label=f"{name} (residual RMS {rms:.3f} N m)")
        ax.set_ylabel(f"tau {j + 1} [N m]")
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("Validation: predicted Gamma^2 (eq. (11)) vs measured torque")
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------------
# the paper's friction problem, for the report of `veloce-pin reproduce`
# ---------------------------------------------------------------------------------------------
#: Plant with a Stribeck-type joint III (ASSUMED, to show the mechanism): static friction 0.6 N m
#: decaying to f_c = 0.0584 N m over v_s = 1 rad/s. eq. (10) has no such term.
STRIBECK_JOINT3 = {"static_Nm": 0.6, "velocity_rad_s": 1.0}


def paper_problem_for_report(out_dir, *, torque_std_Nm: float = 0.1, seed: int = 7, duration_s: float = 6.0) -> dict:
    """Friction identification on the paper's reference path (scenario 1, PD run as Sec. V-B) and on
    the optimised exciting trajectory, same plant, same noise (encoder 20000 counts/rev, torque noise
    ``torque_std_Nm``): condition numbers, f_v estimates with standard errors and their sign, for
    (a) eq. (18) with all samples (sign of the filtered noisy velocity), (b) eq. (18) without the
    |q'| < 0.05 rad/s samples (:func:`veloce_pin.identification.friction.identify_friction`), (c) the base
    parameters by ``ols`` and (d) by ``physical``. Two plants: the built-in truth (eq. (10) friction)
    and one with a Stribeck-type joint III (:data:`STRIBECK_JOINT3`, ASSUMED). Writes
    ``paper_problem.json`` and ``paper_problem.png`` in ``out_dir``; returns numbers, paths and a
    markdown snippet (four closed-loop simulations and their identifications)."""
    from veloce_pin.identification.excitation import design_exciting_trajectory
    from veloce_pin.identification.friction import identify_friction
    from veloce_pin.sim import experiment
    from veloce_pin.sim import plant as plant_mod

    os.makedirs(out_dir, exist_ok=True)
    p = default_params()
    base = base_parameters(p)
    design = design_exciting_trajectory(p, duration_s, seed=0)
    from veloce_pin.sim.trajectories import reference_trajectory
    trajs = {"paper path (scenario 1)": reference_trajectory(p, 1), "exciting trajectory": design.trajectory}
    conds = {"paper path (scenario 1)": design.reference_condition_number,
             "exciting trajectory": design.condition_number}
    st = p.friction.coulomb_Nm.copy()
    st[2] = STRIBECK_JOINT3["static_Nm"]
    plants = {"built-in truth": {"noise": {"torque_std": torque_std_Nm, "seed": seed}},
              "Stribeck joint III (ASSUMED)": {"noise": {"torque_std": torque_std_Nm, "seed": seed},
                                               "friction": {"stribeck": {
                                                   "static": st.tolist(),
                                                   "velocity": [0.1, 0.1, STRIBECK_JOINT3["velocity_rad_s"], 0.1]}}}}
    results = {}
    for pname, raw in plants.items():
        cfg = plant_mod.plant_config(raw, source=pname)
        true_fv = cfg.viscous_Nms_rad
        results[pname] = {"true_fv_Nms_rad": true_fv.tolist(), "cases": {}}
        for tname, traj in trajs.items():
            log = experiment.run("pd", trajectory=traj, plant=cfg, model_params=p).log
            case = {"base_regressor_condition_number": conds[tname]}
            for label, vmin in (("eq18_all_samples", 0.0), ("eq18_vmin_0.05", 0.05)):
                e = identify_friction(log, p, v_min_rad_s=vmin)
                case[label] = {"fv": e.fv_Nms_rad.tolist(), "fv_stderr": e.stderr[:, 1].tolist(),
                               "fc": e.fc_Nm.tolist(),
                               "condition_number": e.condition_number.tolist(),
                               "fv_physical": (e.fv_Nms_rad >= 0).tolist()}
            sig = prepare_signals(log, p)
            for m in ("ols", "physical"):
                est = identify(log, p, m, base=base, signals=sig)
                idx = [est.names.index(f"B_{j} + fv_{j}") for j in range(1, 5)]
                fv = est.beta[idx] - p.actuator.damping_Nms_rad
                case[f"base_{m}"] = {"fv": fv.tolist(), "fv_stderr": est.stderr[idx].tolist(),
                                     "fv_physical": (fv >= -1e-12).tolist(), "at_bound": est.at_bound,
                                     "condition_number": est.condition_number}
            results[pname]["cases"][tname] = case
    fig_path = os.path.join(os.fspath(out_dir), "paper_problem.png")
    files.save_figure(paper_problem_figure(results), fig_path)
    out = {"condition_numbers": conds, "plants": results, "figure": fig_path,
           "settings": {"torque_std_Nm": torque_std_Nm, "seed": seed, "encoder_counts_per_rev": 20000,
                        "controller": "pd (Sec. V-B step 1)", "excitation": design.to_dict()}}
    out["markdown"] = _paper_markdown(out)
    json_path = os.path.join(os.fspath(out_dir), "paper_problem.json")
    files.write_json(json_path, out)
    out["json"] = json_path
    return out


_CASE_LABELS = (("eq18_all_samples", "eq. (18), all samples"), ("eq18_vmin_0.05", "eq. (18), abs(q') >= 0.05 rad/s"),
                ("base_ols", "base params, ols"), ("base_physical", "base params, physical"))


def _paper_markdown(out: dict) -> str:
    L = ["### Why the paper's viscous estimate can come out negative", "",
         f"Condition number of the column-scaled base regressor (23 base parameters): paper's path "
         f"{out['condition_numbers']['paper path (scenario 1)']:.0f}, optimised exciting trajectory "
         f"{out['condition_numbers']['exciting trajectory']:.0f}. Same plant noise for both "
         f"(encoder 20000 counts/rev, {out['settings']['torque_std_Nm']} N m torque noise).", ""]
    for pname, r in out["plants"].items():
        L += [f"**Plant: {pname}** (true f_v = {', '.join(f'{v:.4f}' for v in r['true_fv_Nms_rad'])} N m s/rad)", "",
              "| trajectory | method | f_v joint I | II | III | IV |", "|---|---|---|---|---|---|"]
        for tname, case in r["cases"].items():
            for key, label in _CASE_LABELS:
                c = case[key]
                cells = [f"{v:+.4f} ± {s:.4f}{'' if ok else ' **(<0)**'}"
                         for v, s, ok in zip(c["fv"], c["fv_stderr"], c["fv_physical"])]
                L.append(f"| {tname} | {label} | " + " | ".join(cells) + " |")
        L.append("")
    L += ["Reading: with eq. (10) friction, using every sample (sign of a noisy velocity near rest, where the "
          "true friction is smooth) biases f_v UP, not down; dropping the slow samples recovers f_v on both paths. "
          "The paper's negative joint-III value is reproduced when the joint's friction decreases with speed over "
          "the path's low speeds (a Stribeck effect, not in eq. (10)): the straight line of eq. (18) then has a "
          "negative slope. On the exciting trajectory (higher speeds) the joint-III estimates move to about 0 "
          "within their standard errors, and `physical` never returns f_v < 0 (it sits at the bound); none "
          "recovers the true f_v while the model lacks the Stribeck term.", ""]
    return "\n".join(L)


def paper_problem_figure(results: dict) -> Figure:
    """f_v estimates [N m s/rad] (bars, +-2 stderr) per joint, case and trajectory against the true f_v, one
    panel per plant (``results``: the ``plants`` entry of :func:`paper_problem_for_report`)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 4.2))
    axes = fig.subplots(1, len(results), sharey=True)
    for ax, (pname, r) in zip(np.atleast_1d(axes), results.items()):
        x = np.arange(4)
        k = 0
        n_bars = len(r["cases"]) * len(_CASE_LABELS)
        width = 0.8 / n_bars
        for tname, case in r["cases"].items():
            for key, label in _CASE_LABELS:
                c = case[key]
                ax.bar(x - 0.4 + (k + 0.5) * width, c["fv"], width, yerr=2 * np.asarray(c["fv_stderr"]),
                       label=f"{'paper' if 'paper' in tname else 'exciting'}: {label}", capsize=1)
                k += 1
        ax.plot(x, r["true_fv_Nms_rad"], "k_", ms=30, mew=2, label="true f_v")
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xticks(x, ["I", "II", "III", "IV"])
        ax.set_title(pname)
        ax.set_ylabel("f_v [N m s/rad] (bars: +-2 stderr)")
    np.atleast_1d(axes)[-1].legend(fontsize=6, loc="upper right")
    fig.tight_layout()
    return fig
