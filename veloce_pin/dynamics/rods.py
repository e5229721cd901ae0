"""Gamma^3: Gamma^2 of eq. (11) plus the rotary inertia of the forearm rods, in closed form (numpy and CasADi).

Gamma^2 keeps assumption 2 of the paper: each forearm rod (mass m, length L = L_f) is two point masses
m/2 at its ends, i.e. a transverse inertia m L^2/4 about its centre (the URDF's ``"point-mass"`` rod,
:func:`veloce_pin.robot.urdf.rod_inertia_diag_kgm2`). A uniform thin rod (``"uniform-rod"``, the
physical rod) has m L^2/12 transverse and 0 axial inertia. For one rod with ends A (elbow side, moves
with q) and B (plate side, moves with X), u = B - A, |u| = L, centre velocity v_c:

  point masses:  T = (m/4)(|v_A|^2 + |v_B|^2)             = (m/2)|v_c|^2 + (m/8)|u'|^2
  uniform rod:   T = (m/2)|v_c|^2 + (1/2)(m L^2/12)|omega_perp|^2 = (m/2)|v_c|^2 + (m/24)|u'|^2

(|u'| = L |omega_perp|; the spin about the rod axis carries no energy since the axial inertia is 0
in both modes, which is why the URDF's universal joints need no spin coordinate). Hence, per rod,

  T_uniform - T_pointmass = -(m/12) |u'|^2,

and the potential energy is unchanged (same centre of mass). The two rods of parallelogram i are
parallel and of equal length: both have u = w_i = P_i - E_i (the offsets +-s/2 t_i along the
constant actuator axis cancel, the plate halves do not turn), so with n_r = 2 rods per chain

  Delta T = -(n_r m / 12) sum_i |w_i'|^2 = (1/2) mu sum_i |w_i'|^2,   mu = -n_r m / 6  [kg].

Lagrange's equations in X (the 4 independent coordinates; q = IK(X)): with W_i = dw_i/dX
(w_i' = W_i X'), d/dt dDeltaT/dX' - dDeltaT/dX = mu sum_i (W_i' ^T w_i' + W_i^T w_i'') - mu sum_i
(dw_i'/dX)^T w_i'. The first and last terms cancel (W_i is a Jacobian: d W_i[:, j]/dX_k is symmetric
in j, k), leaving the generalised force of a point of "mass" mu at w_i:

  F_X = mu sum_i W_i^T w_i'',   w_i'' = S_i X'' - E'_i q''_i - E''_i q'_i^2

(E'_i = dE_i/dq_i, E''_i = d^2E_i/dq_i^2 of :mod:`veloce_pin.robot.kinematics`, S_i = dP_i/dX).
Mapped to the actuated joints as Gamma^2 maps the plate wrench (virtual work, tau = J_m^-T F_X,
eq. (1)), with W_i = S_i - E'_i J_i (J_i row i of J_m) and J_m^-T sum_i J_i^T a_i = a:

  tau_rod = mu [ J_m^-T sum_i S_i^T w_i''  -  (E'_i . w_i'')_i ]                        [N m]

  Gamma^3 = Gamma^2 + tau_rod.

tau_rod is convention-free (it has no actuator term): Gamma^3 takes the J convention of Gamma^2
(``"consistent"`` / ``"as-published"``, :mod:`veloce_pin.dynamics.models`). With ``forearm="point-mass"``
mu = 0 and Gamma^3 IS Gamma^2 (the same function is called, bit for bit). The rod term has no
gravity part, and it is zero at rest.

:func:`gamma3_rigid` = Gamma of eq. (6) + tau_rod is the rigid-body part, the counterpart of the full
closed-chain inverse dynamics without rotor armature (:func:`veloce_pin.robot.closed_chain.inverse_dynamics`).

CasADi twin (:func:`rod_torque_expression`, :func:`gamma3_function`, :func:`gamma3_ff_function`): the
same closed form written over :func:`veloce_pin.dynamics.symbolic.kinematic_expressions`, J_m^-T as
diag(s) R^-T with the explicit 4x4 inverse (no pivoting), exported to C as ``veloce_gamma3_ff``.
:func:`rod_lagrange_function` builds tau_rod independently, by CasADi differentiation of Delta T
(a check of the closed form, not exported).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from veloce_pin.dynamics import models
from veloce_pin.dynamics import regressors as R
from veloce_pin.dynamics.symbolic import (
    coefficients_from_params,
    gamma_terms,
    inv4,
    kinematic_expressions,
    reach_expression,
)
from veloce_pin.exceptions import ArgumentError
from veloce_pin.params import VeloceParams
from veloce_pin.robot import kinematics as kin
from veloce_pin.robot.urdf import FOREARM_MODES, ROD_TAGS

__all__ = ["FOREARM_MODES", "rod_inertia_coefficient_kg", "rod_inertia_torque", "gamma3_rigid", "gamma3",
           "rod_torque_expression", "gamma3_function", "gamma3_ff_function", "rod_lagrange_function",
           "THETA3", "THETA3_NAMES", "N_THETA3", "theta3_from_params", "regressor3_function"]


def _check_forearm(forearm: str) -> str:
    if forearm not in FOREARM_MODES:
        raise ArgumentError(f"unknown forearm mode {forearm!r}; use one of {FOREARM_MODES}")
    return forearm


def rod_inertia_coefficient_kg(p: VeloceParams, forearm: str = "uniform-rod") -> float:
    """mu [kg] of Delta T = (1/2) mu sum_i |w_i'|^2 (module docstring): -n_r m / 6 for uniform rods
    (n_r = 2 rods per parallelogram, m = ``inertia.forearm_rod_mass_kg`` per rod), 0 for point masses."""
    if _check_forearm(forearm) == "point-mass":
        return 0.0
    return -len(ROD_TAGS) * float(p.inertia.forearm_rod_mass_kg) / 6.0


# ---------------------------------------------------------------------------------------------
# numpy
# ---------------------------------------------------------------------------------------------
def rod_inertia_torque(p: VeloceParams, X, Xd, Xdd, forearm: str = "uniform-rod") -> np.ndarray:
    """tau_rod [N m] (..., 4): the joint torque of the rods' rotary inertia beyond assumption 2.

    tau_rod = mu [J_m^-T sum_i S_i^T w_i'' - (E'_i . w_i'')_i], w_i'' = S_i X'' - E'_i q''_i - E''_i q'_i^2
    (module docstring); zeros for ``forearm="point-mass"``.
    """
    mu = rod_inertia_coefficient_kg(p, forearm)
    X, Xd, Xdd = (np.asarray(a, dtype=float) for a in (X, Xd, Xdd))
    if mu == 0.0:
        return np.zeros(np.broadcast_shapes(X.shape, Xd.shape, Xdd.shape))
    q, qd, qdd, J, _ = kin.joint_motion(p, X, Xd, Xdd)
    S = kin._selector(p)  # S_i = dP_i/dX (4, 3, 4)
    dE, ddE = kin._elbow_derivs(p, q)  # E'_i, E''_i (..., 4, 3) [m/rad, m/rad^2]
    Pdd = np.einsum("ikj,...j->...ik", S, Xdd)
    wdd = Pdd - dE * qdd[..., None] - ddE * (qd * qd)[..., None]  # w_i'' [m/s^2]
    f = np.einsum("ikj,...ik->...j", S, wdd)  # sum_i S_i^T w_i''
    plate = np.linalg.solve(np.swapaxes(J, -1, -2), f[..., None])[..., 0]
    return mu * (plate - np.sum(dE * wdd, axis=-1))


def gamma3_rigid(p: VeloceParams, X, Xd, Xdd, forearm: str = "uniform-rod") -> np.ndarray:
    """Gamma of eq. (6) + tau_rod [N m]: the rigid-body part of Gamma^3 (no actuator, no friction term).

    Equals the full closed-chain inverse dynamics without rotor armature for the ``forearm`` rod model;
    for ``"point-mass"`` it is :func:`veloce_pin.dynamics.models.gamma_cartesian` itself.
    """
    tau = models.gamma_cartesian(p, X, Xd, Xdd)
    if rod_inertia_coefficient_kg(p, forearm) == 0.0:
        return tau
    return tau + rod_inertia_torque(p, X, Xd, Xdd, forearm)


def gamma3(p: VeloceParams, X, Xd, Xdd, convention: models.Convention = "consistent",
           forearm: str = "uniform-rod") -> np.ndarray:
    """Gamma^3 = Gamma^2 of eq. (11) + tau_rod [N m] (..., 4) (module docstring).

    ``convention``: J of eq. (9), as :func:`veloce_pin.dynamics.models.gamma2`; ``forearm``:
    ``"uniform-rod"`` (default, the physical thin rod) or ``"point-mass"`` (rod term off: returns
    :func:`~veloce_pin.dynamics.models.gamma2` unchanged).
    """
    tau = models.gamma2(p, X, Xd, Xdd, convention)
    if rod_inertia_coefficient_kg(p, forearm) == 0.0:
        return tau
    return tau + rod_inertia_torque(p, X, Xd, Xdd, forearm)


# ---------------------------------------------------------------------------------------------
# CasADi twin
# ---------------------------------------------------------------------------------------------
def rod_torque_expression(p: VeloceParams, kin_x, Xdd: ca.SX, mu: float) -> ca.SX:
    """tau_rod (4x1 SX) [N m] over :class:`veloce_pin.dynamics.symbolic.KinematicExpressions` ``kin_x``.

    Same closed form as :func:`rod_inertia_torque`: E'_i = L_a(-sin q u_i + cos q e_z),
    E''_i = -L_a(cos q u_i + sin q e_z), w_i'' = S_i X'' - E'_i q''_i - E''_i q'_i^2, and
    J_m^-T = diag(s) R^-T (R rows w_i^T S_i, s_i = w_i . E'_i).
    """
    u, _, _ = kin.chain_frames(p)
    La, k = float(p.geometry.rear_arm_length_m), float(p.screw_k_m_rad)
    lower = p.lower_half_mask
    f = [0, 0, 0, 0]
    a = []
    for i in range(4):
        ux, uy = float(u[i, 0]), float(u[i, 1])
        kl = k if lower[i] else 0.0
        c, s, qd, qdd = kin_x.cos_q[i], kin_x.sin_q[i], kin_x.qd[i], kin_x.qdd[i]
        dE = [-La * s * ux, -La * s * uy, La * c]
        ddE = [-La * c * ux, -La * c * uy, -La * s]
        Pdd = [Xdd[0], Xdd[1], Xdd[2] + kl * Xdd[3]]
        qd2 = qd * qd
        wdd = [Pdd[j] - dE[j] * qdd - ddE[j] * qd2 for j in range(3)]
        f = [f[0] + wdd[0], f[1] + wdd[1], f[2] + wdd[2], f[3] + kl * wdd[2]]
        a.append(dE[0] * wdd[0] + dE[1] * wdd[1] + dE[2] * wdd[2])
    y = ca.mtimes(inv4(kin_x.R).T, ca.vertcat(*f))  # R^-T sum_i S_i^T w_i''
    return ca.vertcat(*[mu * (kin_x.s[i] * y[i] - a[i]) for i in range(4)])


def _gamma3_expressions(p: VeloceParams, convention: str, forearm: str, formulation: str):
    """(X, Xd, Xdd, Gamma^3 4x1, kin) in SX: Gamma^2 of :func:`veloce_pin.dynamics.symbolic.gamma_terms`
    + tau_rod (skipped when mu = 0, so that Gamma^3 is Gamma^2's expression)."""
    mu = rod_inertia_coefficient_kg(p, forearm)
    X, Xd, Xdd = ca.SX.sym("X", 4), ca.SX.sym("Xd", 4), ca.SX.sym("Xdd", 4)
    kin_x = kinematic_expressions(p, X, Xd, Xdd, formulation=formulation, with_q=False)
    tau = gamma_terms(p, kin_x, Xdd, coefficients_from_params(p, convention))["gamma2"]
    if mu != 0.0:
        tau = tau + rod_torque_expression(p, kin_x, Xdd, mu)
    return X, Xd, Xdd, tau, kin_x


def gamma3_function(p: VeloceParams, convention: str = "consistent", forearm: str = "uniform-rod", *,
                    formulation: str = "trig", cse: bool = True) -> ca.Function:
    """``casadi.Function`` "gamma3": (X, Xd, Xdd) -> tau [N m], Gamma^3 = Gamma^2 + tau_rod (twin of :func:`gamma3`)."""
    X, Xd, Xdd, tau, _ = _gamma3_expressions(p, convention, forearm, formulation)
    return ca.Function("gamma3", [X, Xd, Xdd], [tau], ["X", "Xd", "Xdd"], ["tau"], {"cse": bool(cse)})


def gamma3_ff_function(p: VeloceParams, convention: str = "consistent", forearm: str = "uniform-rod", *,
                       formulation: str = "algebraic", cse: bool = True) -> ca.Function:
    """``casadi.Function`` "gamma3_ff": (X, Xd, Xdd) -> (tau [N m], reach [-]), exported to C as
    ``veloce_gamma3_ff``; like ``gamma2_ff`` of :func:`veloce_pin.dynamics.symbolic.feedforward_functions`,
    tau is the torque COMMAND Gamma^3 / k (``model_terms.torque_gain`` k, division skipped where k = 1)."""
    X, Xd, Xdd, tau, kin_x = _gamma3_expressions(p, convention, forearm, formulation)
    gain = np.asarray(p.model_terms.torque_gain, dtype=float)
    if np.any(gain != 1.0):
        tau = ca.vertcat(*[tau[i] / float(gain[i]) if gain[i] != 1.0 else tau[i] for i in range(4)])
    return ca.Function("gamma3_ff", [X, Xd, Xdd], [ca.densify(tau), reach_expression(kin_x)],
                       ["X", "Xd", "Xdd"], ["tau", "reach"], {"cse": bool(cse)})


def rod_lagrange_function(p: VeloceParams, forearm: str = "uniform-rod") -> ca.Function:
    """``casadi.Function`` "rod_lagrange": (X, Xd, Xdd) -> tau_rod [N m] by symbolic differentiation.

    Delta T(X, X') = (1/2) mu sum_i |w_i'|^2 with w_i(X) = P_i(X) - E_i(q(X)) (trig IK) and
    w_i' = (dw_i/dX) X'; F_X = d/dt dDeltaT/dX' - dDeltaT/dX with d/dt g = (dg/dX) X' + (dg/dX') X'';
    tau_rod = J_m^-T F_X. Independent of the closed form of :func:`rod_inertia_torque` (a check).
    """
    mu = rod_inertia_coefficient_kg(p, forearm)
    X, Xd, Xdd = ca.SX.sym("X", 4), ca.SX.sym("Xd", 4), ca.SX.sym("Xdd", 4)
    kin_x = kinematic_expressions(p, X, Xd, Xdd, formulation="trig")
    u, _, B = kin.chain_frames(p)
    g = p.geometry
    La, rp, e0, k = (float(g.rear_arm_length_m), float(g.plate_radius_m), float(g.plate_half_offset_m),
                     float(p.screw_k_m_rad))
    T = 0
    for i in range(4):
        P = ca.vertcat(X[0] + rp * float(u[i, 0]), X[1] + rp * float(u[i, 1]),
                       X[2] + ((-e0 + k * X[3]) if p.lower_half_mask[i] else 0.0))
        c, s = kin_x.cos_q[i], kin_x.sin_q[i]
        E = ca.vertcat(float(B[i, 0]) + La * c * float(u[i, 0]), float(B[i, 1]) + La * c * float(u[i, 1]), La * s)
        wd = ca.jtimes(P - E, X, Xd)
        T = T + 0.5 * mu * ca.dot(wd, wd)
    dT_dXd = ca.gradient(T, Xd)
    F = ca.jtimes(dT_dXd, X, Xd) + ca.jtimes(dT_dXd, Xd, Xdd) - ca.gradient(T, X)
    tau = ca.mtimes(inv4(kin_x.Jm).T, F)
    return ca.Function("rod_lagrange", [X, Xd, Xdd], [tau], ["X", "Xd", "Xdd"], ["tau"])


# ---------------------------------------------------------------------------------------------
# identification regressor of Gamma^3 (theta of Gamma^2 + the rod parameter mu)
# ---------------------------------------------------------------------------------------------
#: theta of Gamma^3: :data:`veloce_pin.dynamics.regressors.THETA` followed by ``mu_rod`` [kg]
#: (Delta T = (1/2) mu sum_i |w_i'|^2; -n_r m_rod / 6 for uniform rods, 0 for point masses).
THETA3: tuple[tuple[str, str, str], ...] = R.THETA + (
    ("mu_rod", "kg", "rod rotary-inertia parameter: -(rods per chain) m_rod / 6 for uniform rods, 0 for point masses"),)
THETA3_NAMES: tuple[str, ...] = tuple(t[0] for t in THETA3)
N_THETA3 = len(THETA3)


def theta3_from_params(p: VeloceParams, convention: str = "consistent", forearm: str = "uniform-rod") -> np.ndarray:
    """theta of Gamma^3 (:data:`THETA3` order, SI units): theta of Gamma^2, then mu_rod [kg]."""
    return np.append(R.theta_from_params(p, convention), rod_inertia_coefficient_kg(p, forearm))


def regressor3_function(p: VeloceParams, *, formulation: str = "algebraic", cse: bool = True) -> ca.Function:
    """Regressor of Gamma^3: (X, Xd, Xdd) -> (Y3 4 x :data:`N_THETA3`, reach), Gamma^3 = Y3 theta3.

    Columns 0..N_THETA-1 are the Gamma^2 regressor (:func:`veloce_pin.dynamics.regressors.regressor_function`,
    the same expression differentiated), the last is tau_rod / mu (:func:`rod_torque_expression` with mu = 1)
    [N m / kg]. Gamma^3 is linear in mu: the rod rotary inertia can be identified with the rest.
    """
    Y2f = R.regressor_function(p, formulation=formulation, cse=cse)
    X, Xd, Xdd = ca.SX.sym("X", 4), ca.SX.sym("Xd", 4), ca.SX.sym("Xdd", 4)
    kin_x = kinematic_expressions(p, X, Xd, Xdd, formulation=formulation, with_q=False)
    Y2, reach = Y2f(X, Xd, Xdd)
    Y3 = ca.horzcat(Y2, rod_torque_expression(p, kin_x, Xdd, 1.0))
    return ca.Function("regressor3", [X, Xd, Xdd], [ca.densify(Y3), reach], ["X", "Xd", "Xdd"], ["Y", "reach"],
                       {"cse": bool(cse)})
