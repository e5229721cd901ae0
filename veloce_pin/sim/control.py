"""Controllers of eqs. (12)-(14): PD with computed feedforward from the REFERENCE trajectory.

    tau = Gamma_ff(q_d, q_d', q_d'') + K_p e + K_v e',   e = q_d - q                      (12)-(14)

Gamma_ff is Gamma of eq. (7) (standard PDFF), Gamma^1 of eq. (9) (Ex-PDFF I) or Gamma^2 of
eq. (11) (Ex-PDFF II). As the paper notes, the feedforward depends on the reference only, so it is
computed off-line for the whole trajectory (:func:`feedforward_table`) and read per period.
``"pd"`` is the plain PD of the friction-identification run (Sec. V-B, step 1).

Velocity estimation (documented choice): the rate error is the backward difference of the
position error, e'_k = (e_k - e_{k-1}) / T_s with e_k = q_d(t_k) - q_meas,k, unfiltered; the
reference and the encoder reading go through the same operator. (One count per period is
2 pi / 20000 / 1 ms = 0.31 rad/s of quantisation noise, what K_v sees on the real robot.)

Why not e' = q_d'(t_k) - (q_k - q_{k-1}) / T_s: the backward difference estimates the velocity at
t_k - T_s/2, so that variant injects K_v (T_s/2) q'' = 6 x 0.0005 = 0.003 kg m^2 of spurious
inertia feedforward -- 73 % of the rotor inertia 0.0041 kg m^2 that Ex-PDFF I adds on purpose: with it a
plain PDFF already compensates most of J and Ex-PDFF I counts the rotor inertia almost twice. With the error
difference used here the controllers compare as physics expects.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from veloce_pin.arguments import positive
from veloce_pin.dynamics import models, rods
from veloce_pin.exceptions import ArgumentError
from veloce_pin.params import VeloceParams
from veloce_pin.robot.kinematics import joint_motion
from veloce_pin.sim.trajectories import Trajectory

__all__ = ["CONTROLLERS", "MODEL_ORDERS", "LABELS", "JointReference", "joint_reference",
           "feedforward_table", "PDFeedforward"]

#: controller name -> feedforward model of :func:`veloce_pin.dynamics.models.feedforward` (None: no feedforward).
CONTROLLERS: dict[str, str | None] = {"pd": None, "pdff": "gamma", "ex-pdff-1": "gamma1", "ex-pdff-2": "gamma2"}
#: 2: feedforward of the paper's models (7), (9), (11); 3: plus the forearm rods' rotary inertia (Gamma^3).
MODEL_ORDERS: tuple[int, ...] = (2, 3)
LABELS = {"pd": "PD", "pdff": "Standard PDFF", "ex-pdff-1": "Ex-PDFF I", "ex-pdff-2": "Ex-PDFF II"}


@dataclass(frozen=True)
class JointReference:
    """Joint reference from a Cartesian one (closed-form IK): q_d [rad], q_d' [rad/s], q_d'' [rad/s^2]."""

    t_s: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def joint_reference(p: VeloceParams, traj: Trajectory) -> JointReference:
    q, qd, qdd, _, _ = joint_motion(p, traj.X, traj.Xd, traj.Xdd)
    return JointReference(traj.t_s, q, qd, qdd)


def feedforward_table(p: VeloceParams, controller: str, traj: Trajectory, convention: str = "consistent",
                      model_order: int = 2) -> np.ndarray:
    """Gamma_ff [N m] (N, 4) along the reference for ``controller`` (zeros for ``"pd"``).

    ``model_order`` 3 adds the rotary inertia of uniform forearm rods, tau_rod / k
    (:func:`veloce_pin.dynamics.rods.rod_inertia_torque`), to the feedforward: Ex-PDFF II then feeds
    Gamma^3 = Gamma^2 + tau_rod forward (Ex-PDFF I: Gamma^1 + tau_rod); 2 (default): the paper's models.
    """
    if controller not in CONTROLLERS:
        raise ArgumentError(f"unknown controller {controller!r}; use one of {', '.join(CONTROLLERS)}")
    if model_order not in MODEL_ORDERS:
        raise ArgumentError(f"unknown model order {model_order!r}; use one of {MODEL_ORDERS}")
    models.check_convention(convention)
    model = CONTROLLERS[controller]
    if model is None:
        return np.zeros((len(traj.t_s), 4))
    ff = models.feedforward(p, model, traj.X, traj.Xd, traj.Xdd, convention)
    if model_order == 3:
        ff = ff + rods.rod_inertia_torque(p, traj.X, traj.Xd, traj.Xdd, "uniform-rod") / p.model_terms.torque_gain
    return ff


class PDFeedforward:
    """The discrete controller of eqs. (12)-(14); one instance per run (holds the last reading).

    ``period_s`` [s]: the control period T_s of the rate error, finite and > 0; ``ff_Nm`` (N, 4): one feedforward
    row per sample of ``ref``; else :class:`ArgumentError`."""

    def __init__(self, kp_Nm_rad: float, kv_Nms_rad: float, period_s: float, ref: JointReference, ff_Nm: np.ndarray):
        self.kp, self.kv, self.T = float(kp_Nm_rad), float(kv_Nms_rad), positive("period_s", period_s, "s")
        self.ref, self.ff = ref, np.asarray(ff_Nm, dtype=float)
        if self.ff.shape != np.shape(ref.q):
            raise ArgumentError(f"ff_Nm has shape {self.ff.shape}; expected {np.shape(ref.q)}, one row per sample "
                                "of the joint reference")
        self._e_prev: np.ndarray | None = None

    def __call__(self, k: int, q_meas: np.ndarray) -> np.ndarray:
        """Torque command [N m] at sample k from the encoder reading q_meas [rad]."""
        e = self.ref.q[k] - q_meas
        # first sample: no previous reading; robot and reference start at rest
        ed = np.zeros(4) if self._e_prev is None else (e - self._e_prev) / self.T
        self._e_prev = e
        return self.ff[k] + self.kp * e + self.kv * ed
