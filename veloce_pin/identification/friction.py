"""Friction identification of Sec. V-B, steps 1-7 (eqs. (17)-(18)).

1. run a plain PD on the reference (``experiment.run("pd", ...)``);
2. take the commanded torque tau and the measured (encoder) q from the log;
3. estimate q' and q'' from q: local cubic polynomial fitted on the actual time stamps over a
   window of ``window_s`` (default 0.03 s, zero phase), the torque smoothed by the same operator so
   that both sides of (17) see the same filter: the ``"friction-identification"`` preset of the one
   signal pipeline :func:`veloce_pin.measurement.signals.prepare_signals`;
4. H = M'(q) q'' + C(q, q') q' + G(q) + B q' (Gamma^1 of eq. (9), i.e. (11) without friction),
   evaluated in the Cartesian form of eq. (6) at the pose X = FK(q);
5. Y = tau - H = F_c sign(q') + F_v q' + D                                                  (17)
6. stack over the N samples, per joint i: Y_i = A_i [f_c, f_v, d]^T, A_i = [sign(q'), q', 1]   (18)
   (:func:`veloce_pin.dynamics.friction.friction_columns`, the exact sign);
7. least squares X = (A^T A)^-1 A^T Y (solved by ``numpy.linalg.lstsq``), with standard errors
   sigma_hat^2 diag((A^T A)^-1), sigma_hat^2 = |r|^2 / (N - 3), and the condition number of A.

Samples with |q'| < ``v_min_rad_s`` (default 0.05 rad/s) are left out: near rest the sign of the
estimated velocity is decided by encoder noise and the true friction is static, so they carry no
information on (f_c, f_v, d) but bias them. Because B q' is in H, f_v is the viscous coefficient
alone; were B left out of H, the estimate would be f_v + B (they share the column q').
Estimates with f_v < 0 or f_c < 0 are flagged ``non_physical`` (Table I's joint III case).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from veloce_pin.arguments import non_negative
from veloce_pin.dynamics import friction, models
from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.identification.settings import FRICTION_V_MIN_RAD_S as DEFAULT_V_MIN_RAD_S
from veloce_pin.identification.settings import FRICTION_WINDOW_S as DEFAULT_WINDOW_S
from veloce_pin.measurement.checks import check_excitation
from veloce_pin.measurement.filtering import check_window_s
from veloce_pin.measurement.logs import Log
from veloce_pin.measurement.signals import prepare_signals
from veloce_pin.params import VeloceParams, default_params
from veloce_pin.robot.kinematics import cartesian_motion

__all__ = ["DEFAULT_WINDOW_S", "DEFAULT_V_MIN_RAD_S", "FrictionEstimate", "params_with_friction", "joint_derivatives",
           "rigid_and_actuator_torque", "friction_regressor", "least_squares", "identify_friction",
           "MIN_SAMPLES_PER_DIRECTION"]

#: fewest kept samples per direction of motion of a joint [-]: with the joint moving one way only, sign(q') is
#: constant and the Coulomb column of eq. (18) equals the offset's (f_c and d then trade freely). ASSUMED: 10
MIN_SAMPLES_PER_DIRECTION = 10


@dataclass(frozen=True)
class FrictionEstimate:
    """Per joint (arrays of 4): f_c [N m], f_v [N m s/rad], d [N m], their standard errors, flags."""

    fc_Nm: np.ndarray
    fv_Nms_rad: np.ndarray
    d_Nm: np.ndarray
    stderr: np.ndarray            # (4, 3): standard errors of (f_c, f_v, d)
    condition_number: np.ndarray  # (4,): cond(A_i) of eq. (18)
    n_samples: np.ndarray         # (4,): samples used per joint
    residual_rms_Nm: np.ndarray   # (4,)
    non_physical: list            # per joint: list of flagged names, e.g. ["fv < 0"]
    settings: dict

    def to_dict(self) -> dict:
        joints = []
        for i in range(4):
            joints.append({"joint": i + 1, "fc": float(self.fc_Nm[i]), "fv": float(self.fv_Nms_rad[i]),
                           "d": float(self.d_Nm[i]),
                           "stderr": {"fc": float(self.stderr[i, 0]), "fv": float(self.stderr[i, 1]),
                                      "d": float(self.stderr[i, 2])},
                           "condition_number": float(self.condition_number[i]), "n_samples": int(self.n_samples[i]),
                           "residual_rms_Nm": float(self.residual_rms_Nm[i]),
                           "non_physical": list(self.non_physical[i])})
        return {"joints": joints, "units": {"fc": "N m", "fv": "N m s/rad", "d": "N m"}, "settings": self.settings}

    def as_params(self, p: VeloceParams) -> VeloceParams:
        """``p`` with its friction replaced by these estimates (used by Ex-PDFF II, as the paper did).

        Non-physical values (f_c < 0, f_v < 0) are NOT passed on: they are set to 0 (see
        :func:`params_with_friction`) and stay visible in :attr:`non_physical`.
        """
        return params_with_friction(p, self.fc_Nm, self.fv_Nms_rad, self.d_Nm)


def params_with_friction(p: VeloceParams, fc, fv, d) -> VeloceParams:
    """``p`` with friction (f_c, f_v, d) per joint; negative f_c / f_v are non-physical and set to 0
    (the flags of :class:`FrictionEstimate` report them)."""
    fc = np.maximum(np.asarray(fc, dtype=float), 0.0)
    fv = np.maximum(np.asarray(fv, dtype=float), 0.0)
    return p.with_overrides({"friction": {"coulomb_Nm": fc.tolist(), "viscous_Nms_rad": fv.tolist(),
                                          "offset_Nm": np.asarray(d, dtype=float).tolist()}},
                            origin="identified friction")


def joint_derivatives(log: Log, window_s: float = DEFAULT_WINDOW_S):
    """(q_hat [rad], q'_hat [rad/s], q''_hat [rad/s^2], tau_hat [N m]), each (N, 4), from the log by the
    local cubic filter of step 3: :func:`veloce_pin.measurement.signals.prepare_signals` with the
    ``"friction-identification"`` preset (all samples, sampled torque)."""
    sig = prepare_signals(log, "friction-identification", window_s=window_s)
    return sig.q_rad, sig.dq_rad_s, sig.ddq_rad_s2, sig.tau_Nm


def rigid_and_actuator_torque(p: VeloceParams, q, qd, qdd, convention: str = "consistent", X0=None) -> np.ndarray:
    """H of step 4 [N m] (N, 4): Gamma^1 of eq. (9) at the measured motion."""
    X, Xd, Xdd = cartesian_motion(p, q, qd, qdd, X0)
    return models.gamma1(p, X, Xd, Xdd, convention)


def friction_regressor(qd: np.ndarray) -> np.ndarray:
    """A_i of eq. (18) for one joint: columns [sign(q'), q', 1] (N, 3), exact sign (q' [rad/s] of a
    well-moving joint): :func:`veloce_pin.dynamics.friction.friction_columns` with no smoothing."""
    return friction.friction_columns(qd)


def least_squares(A: np.ndarray, y: np.ndarray):
    """(theta, stderr, cond, residual rms) of y = A theta by least squares (step 7)."""
    theta, *_ = np.linalg.lstsq(A, y, rcond=None)
    r = y - A @ theta
    dof = max(len(y) - A.shape[1], 1)
    sigma2 = float(r @ r) / dof
    cov = sigma2 * np.linalg.pinv(A.T @ A)
    return theta, np.sqrt(np.diag(cov)), float(np.linalg.cond(A)), float(np.sqrt(np.mean(r ** 2)))


def identify_friction(log: Log, model_params: VeloceParams | None = None, convention: str = "consistent",
                      window_s: float = DEFAULT_WINDOW_S, v_min_rad_s: float = DEFAULT_V_MIN_RAD_S,
                      trim_s: float | None = None) -> FrictionEstimate:
    """Identify (f_c, f_v, d) per joint from a log (steps 2-7; see the module doc).

    ``model_params`` is the model used for H (default: the toolkit's parameters; for a scenario
    with payload pass the scenario's parameters). ``trim_s`` (default: one window) is cut at both
    ends, where the filter is one-sided. ``v_min_rad_s`` >= 0 [rad/s] and ``trim_s`` >= 0 [s] finite.
    """
    if not isinstance(log, Log):
        raise ArgumentError(f"log must be a veloce_pin Log (veloce_pin.load_log(path) reads one), got "
                            f"{type(log).__name__} {log!r:.60}")
    if model_params is not None and not isinstance(model_params, VeloceParams):
        raise ArgumentError(f"model_params must be VeloceParams or None (veloce_pin.load_params(path) reads a "
                            f"parameter file), got {type(model_params).__name__} {model_params!r:.60}")
    window_s = check_window_s(window_s)
    non_negative("v_min_rad_s", v_min_rad_s, "rad/s")  # 0: eq. (18) on all samples, the paper's biased case
    if trim_s is not None:
        non_negative("trim_s", trim_s, "s")
    p = default_params() if model_params is None else model_params
    if log.n_joints != 4:
        raise ArgumentError(f"friction identification needs a 4-joint VELOCE log, got {log.n_joints} joints")
    check_excitation(log, n_joints=4, window_s=window_s, require="all", source="friction identification")
    q, qd, qdd, tau = joint_derivatives(log, window_s)
    X0 = None if log.x_ref is None else log.x_ref[0]
    H = rigid_and_actuator_torque(p, q, qd, qdd, convention, X0)
    Y = tau - H
    trim = window_s if trim_s is None else trim_s
    keep_t = (log.t_s >= log.t_s[0] + trim) & (log.t_s <= log.t_s[-1] - trim)
    est = np.zeros((4, 3)); se = np.zeros((4, 3)); cond = np.zeros(4); n = np.zeros(4, int); rms = np.zeros(4)
    flags = []
    for i in range(4):
        m = keep_t & (np.abs(qd[:, i]) >= v_min_rad_s)
        if m.sum() < MIN_SAMPLES_PER_DIRECTION:
            raise DataError(f"joint {i + 1}: only {int(m.sum())} samples with |q'| >= {v_min_rad_s} rad/s; "
                            "the trajectory does not move it")
        up, down = int(np.sum(qd[m, i] > 0)), int(np.sum(qd[m, i] < 0))
        if min(up, down) < MIN_SAMPLES_PER_DIRECTION:  # sign(q') constant: f_c and d share one column of (18)
            raise DataError(f"joint {i + 1}: {up} samples move it forward and {down} backward with |q'| >= "
                            f"{v_min_rad_s} rad/s; at least {MIN_SAMPLES_PER_DIRECTION} each way are needed to tell "
                            "the Coulomb friction f_c from the offset d (eq. (18)): move the joint both ways")
        est[i], se[i], cond[i], rms[i] = least_squares(friction_regressor(qd[m, i]), Y[m, i])
        n[i] = int(m.sum())
        f = []
        if est[i, 0] < 0:
            f.append("fc < 0")
        if est[i, 1] < 0:
            f.append("fv < 0")
        flags.append(f)
    settings = {"window_s": window_s, "v_min_rad_s": v_min_rad_s, "trim_s": trim, "convention": convention,
                "derivatives": f"local cubic polynomial on the time stamps, window {window_s} s (zero phase)",
                "H": "Gamma^1 of eq. (9) incl. B q' (so fv excludes the rotor damping B)", "model_params": p.origin}
    return FrictionEstimate(est[:, 0], est[:, 1], est[:, 2], se, cond, n, rms, flags, settings)
