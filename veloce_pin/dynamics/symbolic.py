"""CasADi (SX) mirror of :mod:`veloce_pin.robot.kinematics` and :mod:`veloce_pin.dynamics.models`.

The pin wheel has no ``pinocchio.casadi``, so the expressions are built with CasADi itself, by
following the numpy formulas line by line (same conventions as :mod:`veloce_pin.robot.kinematics`):

* inverse kinematics: for chain i, D = P_i - B_i, a = D.u_i, b = D.e_z,
  K = (|D|^2 + L_a^2 - L_f^2) / (2 L_a), q_i = atan2(b, a) + acos(K / rho), rho^2 = a^2 + b^2;
* J_m of eq. (1) row i = w_i^T S_i / s_i with w_i = P_i - E_i, s_i = w_i . E'_i;
* q' = J_m X' and the closed-form q'' of :func:`veloce_pin.robot.kinematics.joint_motion`
  (no differentiation of q', no iteration);
* M, C, G of eq. (7), Gamma of eq. (7) (joint-space form) and of eq. (6) (Cartesian form, needs
  no J_m'), Gamma^1 of eq. (9) (rotor inertia J and damping B, eq. (8)) and Gamma^2 of eq. (11)
  (Coulomb, viscous and offset friction of eq. (10)).

Two **formulations** of the inverse kinematics give the same numbers (to rounding):

* ``"trig"``: q = atan2(b, a) + acos(K / rho), then cos q and sin q (as numpy does);
* ``"algebraic"`` (default for the feedforward functions exported to C): with
  h = sqrt(rho^2 - K^2), cos q = (a K - b h) / rho^2 and sin q = (b K + a h) / rho^2, which is
  cos/sin of the same angle (acos in [0, pi] gives sin >= 0, the "elbows out" branch). The
  torques need only cos q and sin q, so this removes atan2, acos, sin and cos: one sqrt per chain.

J_m^-T y is written with the explicit 4x4 inverse by 2x2 minors (:func:`inv4`), so the generated
C has no loop and no pivoting. Two **conventions** for J of eq. (9) as in
:mod:`veloce_pin.dynamics.models`: ``"consistent"`` (rotor only) and ``"as-published"`` (J = 0.0126 kg m^2,
counting the rear-arm inertia twice).

Coulomb sign (eq. (10)): ``friction.coulomb_smoothing_rad_s`` = 0 (default) gives the exact
sign with sign(0) = 0, written as (q' > 0) - (q' < 0) (C: ``(0.<x)-(x<0.)``, branch free, equal
to :func:`veloce_pin.dynamics.models.sign_coulomb` for every finite q'); > 0 gives tanh(q' / width) with
the width baked in, as in numpy.

Model terms beyond the paper (from ``params``, zero / unit by default, then the expressions and
the generated C are exactly the paper's): Gamma^2 adds the Stribeck term
(f_s - f_c) exp(-(q'/v_s)^2) sign(q') (``friction.stribeck_extra_Nm``, ``stribeck_velocity_rad_s``)
and the position ripple A sin(2 pi q / P) (``model_terms.ripple_*``), as
:func:`veloce_pin.dynamics.models.gamma2`; the ``*_ff`` functions return the torque COMMAND
Gamma / k (``model_terms.torque_gain`` k), as :func:`veloce_pin.dynamics.models.feedforward`. A term is
written into the expressions only for the joints where it is not at its default (so the default
C is unchanged). These terms are not linear in any parameter of the regressor
(:mod:`veloce_pin.dynamics.regressors`): its Y theta is Gamma^2 minus the Stribeck and ripple terms, and
the torque gain (a divisor) is not in theta.

All parameters are baked into the expressions as constants. Every function is a
``casadi.Function`` with named inputs ``X`` [m, m, m, rad], ``Xd`` [m/s, m/s, m/s, rad/s],
``Xdd`` [m/s^2, m/s^2, m/s^2, rad/s^2] and named outputs (``q`` [rad], ``qd`` [rad/s],
``qdd`` [rad/s^2], ``tau`` [N m], ...). The functions whose name ends in ``_ff`` (the ones
exported to C) also output ``reach`` [-] (4,): reach_i = 1 - K_i^2 / rho_i^2 >= 0 iff chain i
reaches the plate (the IK's acos argument is in [-1, 1]).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import casadi as ca
import numpy as np

from veloce_pin.dynamics.models import actuator_inertia_kgm2, check_convention
from veloce_pin.dynamics.settings import FORMULATIONS
from veloce_pin.exceptions import ArgumentError, UnreachablePoseError
from veloce_pin.params import VeloceParams
from veloce_pin.robot.kinematics import chain_frames

#: Names of the dynamic coefficients the model is linear in (scalars or 4-vectors, one per joint).
COEFFICIENT_KEYS: tuple[str, ...] = ("m_up", "payload", "m_low", "I_tool",
                                     "I_a", "J", "mra", "B", "fc", "fv", "d")


def coefficients_from_params(p: VeloceParams, convention: str = "consistent") -> dict[str, object]:
    """Dynamic coefficients of Gamma^2 (eq. (11)) from the parameters, as floats.

    ``m_up`` [kg]: upper plate group WITHOUT the payload (upper half + tool + half of each rod of
    the upper-half chains); ``payload`` [kg]; ``m_low`` [kg]: lower plate group;
    ``I_tool`` [kg m^2]; per joint (arrays of 4): ``I_a`` [kg m^2] (eq. (5)), ``J`` [kg m^2]
    (eq. (8), per ``convention``), ``mra`` = m_a r_a [kg m] (eq. (4)), ``B`` [N m s/rad],
    ``fc`` [N m], ``fv`` [N m s/rad], ``d`` [N m] (eq. (10)).
    """
    check_convention(convention)
    m_up, m_low = p.plate_masses_kg
    ones = np.ones(4)
    f = p.friction
    return {
        "m_up": m_up - p.inertia.payload_kg,
        "payload": p.inertia.payload_kg,
        "m_low": m_low,
        "I_tool": p.inertia.tool_inertia_kgm2,
        "I_a": p.arm_inertia_kgm2 * ones,
        "J": actuator_inertia_kgm2(p, convention) * ones,
        "mra": p.arm_first_moment_kgm * ones,
        "B": p.actuator.damping_Nms_rad * ones,
        "fc": np.asarray(f.coulomb_Nm, dtype=float),
        "fv": np.asarray(f.viscous_Nms_rad, dtype=float),
        "d": np.asarray(f.offset_Nm, dtype=float),
    }


# ---------------------------------------------------------------------------------------------
# small symbolic helpers
# ---------------------------------------------------------------------------------------------
def inv4(A: ca.SX) -> ca.SX:
    """Explicit inverse of a 4x4 SX matrix by 2x2 minors (Laplace expansion); no pivoting, no loop.

    det = s0 c5 - s1 c4 + s2 c3 + s3 c2 - s4 c1 + s5 c0, with s_k the 2x2 minors of rows 0-1 and
    c_k those of rows 2-3; inverse = adjugate / det.
    """
    a = [[A[i, j] for j in range(4)] for i in range(4)]
    s0 = a[0][0] * a[1][1] - a[1][0] * a[0][1]
    s1 = a[0][0] * a[1][2] - a[1][0] * a[0][2]
    s2 = a[0][0] * a[1][3] - a[1][0] * a[0][3]
    s3 = a[0][1] * a[1][2] - a[1][1] * a[0][2]
    s4 = a[0][1] * a[1][3] - a[1][1] * a[0][3]
    s5 = a[0][2] * a[1][3] - a[1][2] * a[0][3]
    c5 = a[2][2] * a[3][3] - a[3][2] * a[2][3]
    c4 = a[2][1] * a[3][3] - a[3][1] * a[2][3]
    c3 = a[2][1] * a[3][2] - a[3][1] * a[2][2]
    c2 = a[2][0] * a[3][3] - a[3][0] * a[2][3]
    c1 = a[2][0] * a[3][2] - a[3][0] * a[2][2]
    c0 = a[2][0] * a[3][1] - a[3][0] * a[2][1]
    det = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0
    adj = [
        [a[1][1] * c5 - a[1][2] * c4 + a[1][3] * c3, -a[0][1] * c5 + a[0][2] * c4 - a[0][3] * c3,
         a[3][1] * s5 - a[3][2] * s4 + a[3][3] * s3, -a[2][1] * s5 + a[2][2] * s4 - a[2][3] * s3],
        [-a[1][0] * c5 + a[1][2] * c2 - a[1][3] * c1, a[0][0] * c5 - a[0][2] * c2 + a[0][3] * c1,
         -a[3][0] * s5 + a[3][2] * s2 - a[3][3] * s1, a[2][0] * s5 - a[2][2] * s2 + a[2][3] * s1],
        [a[1][0] * c4 - a[1][1] * c2 + a[1][3] * c0, -a[0][0] * c4 + a[0][1] * c2 - a[0][3] * c0,
         a[3][0] * s4 - a[3][1] * s2 + a[3][3] * s0, -a[2][0] * s4 + a[2][1] * s2 - a[2][3] * s0],
        [-a[1][0] * c3 + a[1][1] * c1 - a[1][2] * c0, a[0][0] * c3 - a[0][1] * c1 + a[0][2] * c0,
         -a[3][0] * s3 + a[3][1] * s1 - a[3][2] * s0, a[2][0] * s3 - a[2][1] * s1 + a[2][2] * s0],
    ]
    inv_det = 1.0 / det
    return ca.vertcat(*[ca.horzcat(*[adj[i][j] * inv_det for j in range(4)]) for i in range(4)])


def _sign(p: VeloceParams, qd):
    """sign(q') of eq. (10), the same choice as :func:`veloce_pin.dynamics.models.sign_coulomb`."""
    w = float(p.friction.coulomb_smoothing_rad_s)
    # exact sign written as (q' > 0) - (q' < 0): the same values as np.sign for finite q'
    # (sign(0) = 0), and branch-free comparisons in the generated C
    return (qd > 0) - (qd < 0) if w == 0.0 else ca.tanh(qd / w)


def _plate_mass_matrix(k: float, m_up_total, m_low, I_tool) -> ca.SX:
    """M_tp of eqs. (2)-(3), symbolic in the masses (mirror of ``VeloceParams.plate_mass_matrix``)."""
    m = m_up_total + m_low
    z = ca.SX(0)
    return ca.vertcat(ca.horzcat(m, z, z, z), ca.horzcat(z, m, z, z),
                      ca.horzcat(z, z, m, m_low * k), ca.horzcat(z, z, m_low * k, I_tool + m_low * k * k))


# ---------------------------------------------------------------------------------------------
# kinematics
# ---------------------------------------------------------------------------------------------
@dataclass
class KinematicExpressions:
    """SX expressions of the closed-form kinematics (per-chain lists of scalars and 4x4 matrices).

    q [rad] (``None`` for the algebraic formulation unless requested), cos q and sin q [-],
    qd [rad/s], qdd [rad/s^2], s_i = w_i . E'_i [m^2/rad], R (4x4, rows w_i^T S_i [m]),
    J_m = diag(1/s) R, J_m' (4x4), reach_i = 1 - K_i^2 / rho_i^2 [-].
    """

    q: list | None
    cos_q: list
    sin_q: list
    qd: list
    qdd: list
    s: list
    R: ca.SX
    Jm: ca.SX
    Jmd: ca.SX
    reach: list = field(default_factory=list)


def kinematic_expressions(p: VeloceParams, X: ca.SX, Xd: ca.SX, Xdd: ca.SX, *,
                          formulation: str = "trig", with_q: bool = True) -> KinematicExpressions:
    """Closed-form (q, q', q'', J_m, J_m') of :func:`veloce_pin.robot.kinematics.joint_motion` in SX."""
    if formulation not in FORMULATIONS:
        raise ArgumentError(f"unknown formulation {formulation!r}; use one of {FORMULATIONS}")
    u, _, B = chain_frames(p)
    g = p.geometry
    La, Lf, rp, e0 = (float(g.rear_arm_length_m), float(g.forearm_length_m),
                      float(g.plate_radius_m), float(g.plate_half_offset_m))
    k = float(p.screw_k_m_rad)
    lower = p.lower_half_mask
    x, y, z, al = X[0], X[1], X[2], X[3]
    qs, cs, ss, qds, qdds, svals, rows, drows, reach = [], [], [], [], [], [], [], [], []
    for i in range(4):
        ux, uy = float(u[i, 0]), float(u[i, 1])
        kl = k if lower[i] else 0.0
        # P_i and its derivatives (S_i X', S_i X'')
        P = [x + rp * ux, y + rp * uy, z + ((-e0 + k * al) if lower[i] else 0.0)]
        Pd = [Xd[0], Xd[1], Xd[2] + kl * Xd[3]]
        Pdd = [Xdd[0], Xdd[1], Xdd[2] + kl * Xdd[3]]
        D = [P[0] - float(B[i, 0]), P[1] - float(B[i, 1]), P[2]]
        a = D[0] * ux + D[1] * uy
        b = D[2]
        K = (D[0] * D[0] + D[1] * D[1] + D[2] * D[2] + (La * La - Lf * Lf)) / (2.0 * La)
        rho2 = a * a + b * b
        reach.append(1.0 - K * K / rho2)
        if formulation == "trig":
            q = ca.atan2(b, a) + ca.acos(K / ca.sqrt(rho2))
            c, sn = ca.cos(q), ca.sin(q)
        else:
            h = ca.sqrt(rho2 - K * K)
            c = (a * K - b * h) / rho2
            sn = (b * K + a * h) / rho2
            q = ca.atan2(sn, c) if with_q else None
        qs.append(q)
        cs.append(c)
        ss.append(sn)
        # E_i, E'_i, E''_i (per unit q', q'^2) and w_i = P_i - E_i
        E = [float(B[i, 0]) + La * c * ux, float(B[i, 1]) + La * c * uy, La * sn]
        dE = [-La * sn * ux, -La * sn * uy, La * c]
        ddE = [-La * c * ux, -La * c * uy, -La * sn]
        w = [P[j] - E[j] for j in range(3)]
        s = w[0] * dE[0] + w[1] * dE[1] + w[2] * dE[2]
        row = [w[0], w[1], w[2], kl * w[2]]
        qd = (row[0] * Xd[0] + row[1] * Xd[1] + row[2] * Xd[2] + row[3] * Xd[3]) / s
        wd = [Pd[j] - dE[j] * qd for j in range(3)]
        sd = (wd[0] * dE[0] + wd[1] * dE[1] + wd[2] * dE[2]) + (w[0] * ddE[0] + w[1] * ddE[1] + w[2] * ddE[2]) * qd
        qdd = ((wd[0] * Pd[0] + wd[1] * Pd[1] + wd[2] * Pd[2]) + (w[0] * Pdd[0] + w[1] * Pdd[1] + w[2] * Pdd[2])
               - sd * qd) / s
        Jrow = [r / s for r in row]
        drow = [wd[0], wd[1], wd[2], kl * wd[2]]
        Jdrow = [(drow[j] - Jrow[j] * sd) / s for j in range(4)]
        qds.append(qd)
        qdds.append(qdd)
        svals.append(s)
        rows.append(row)
        drows.append((Jrow, Jdrow))
    R = ca.vertcat(*[ca.horzcat(*r) for r in rows])
    Jm = ca.vertcat(*[ca.horzcat(*jr) for jr, _ in drows])
    Jmd = ca.vertcat(*[ca.horzcat(*jd) for _, jd in drows])
    return KinematicExpressions(q=qs if (formulation == "trig" or with_q) else None, cos_q=cs, sin_q=ss, qd=qds,
                                qdd=qdds, s=svals, R=R, Jm=Jm, Jmd=Jmd, reach=reach)


def _as_vec(v) -> list:
    """A coefficient given as a scalar or 4 values -> list of 4 (floats or SX)."""
    if isinstance(v, ca.SX):
        return [v[i] for i in range(4)] if v.numel() == 4 else [v] * 4
    arr = np.asarray(v, dtype=float) if not isinstance(v, (list, tuple)) else v
    if np.ndim(arr) == 0:
        return [float(arr)] * 4
    return [arr[i] if isinstance(arr[i], ca.SX) else float(arr[i]) for i in range(4)]


# ---------------------------------------------------------------------------------------------
# dynamics (linear in the coefficients; regressors.py differentiates these with respect to them)
# ---------------------------------------------------------------------------------------------
def gamma_terms(p: VeloceParams, kin: KinematicExpressions, Xdd: ca.SX,
                coeffs: Mapping[str, object]) -> dict[str, ca.SX]:
    """Gamma (eq. (6), Cartesian form), Gamma^1 (eq. (9)) and Gamma^2 (eq. (11)) as 4x1 SX [N m].

    ``coeffs`` maps :data:`COEFFICIENT_KEYS` to floats / arrays or SX symbols (the model is linear
    in them): Gamma = diag(s) R^-T M_tp (X'' + [0, 0, g, 0]) + I_a q'' + m_a r_a g cos q, using
    J_m^-T = diag(s) R^-T; Gamma^1 = Gamma + J q'' + B q'; Gamma^2 = Gamma^1 + f_c sign(q') + f_v q' + d
    + Stribeck + ripple (module doc; the last two are constants w.r.t. ``coeffs``).
    """
    gacc = float(p.inertia.gravity_m_s2)
    k = float(p.screw_k_m_rad)
    Mtp = _plate_mass_matrix(k, coeffs["m_up"] + coeffs["payload"], coeffs["m_low"], coeffs["I_tool"])
    acc = ca.vertcat(Xdd[0], Xdd[1], Xdd[2] + gacc, Xdd[3])
    wrench = ca.mtimes(Mtp, acc)
    Rinv = inv4(kin.R)
    y = ca.mtimes(Rinv.T, wrench)  # R^-T M_tp (X'' + g)
    I_a, J, mra, B = (_as_vec(coeffs[n]) for n in ("I_a", "J", "mra", "B"))
    fc, fv, d = (_as_vec(coeffs[n]) for n in ("fc", "fv", "d"))
    f, mt = p.friction, p.model_terms
    g0, g1, g2 = [], [], []
    for i in range(4):
        t0 = kin.s[i] * y[i] + I_a[i] * kin.qdd[i] + mra[i] * gacc * kin.cos_q[i]
        t1 = t0 + J[i] * kin.qdd[i] + B[i] * kin.qd[i]
        t2 = t1 + fc[i] * _sign(p, kin.qd[i]) + fv[i] * kin.qd[i] + d[i]
        if float(f.stribeck_extra_Nm[i]) != 0.0:  # Stribeck (not in eq. (10)); skipped at 0: default C unchanged
            vs = float(f.stribeck_velocity_rad_s[i])
            t2 = t2 + float(f.stribeck_extra_Nm[i]) * ca.exp(-(kin.qd[i] / vs) ** 2) * _sign(p, kin.qd[i])
        if float(mt.ripple_amplitude_Nm[i]) != 0.0:  # position ripple A sin(2 pi q / P) [N m]
            qi = kin.q[i] if kin.q is not None else ca.atan2(kin.sin_q[i], kin.cos_q[i])
            t2 = t2 + float(mt.ripple_amplitude_Nm[i]) * ca.sin(2.0 * np.pi / float(mt.ripple_period_rad[i]) * qi)
        g0.append(t0)
        g1.append(t1)
        g2.append(t2)
    return {"gamma": ca.vertcat(*g0), "gamma1": ca.vertcat(*g1), "gamma2": ca.vertcat(*g2)}


def mcg_expressions(p: VeloceParams, kin: KinematicExpressions, coeffs: Mapping[str, object]):
    """(M, C, G) of eq. (7) in SX: M = I_a + J_m^-T M_tp J_m^-1 [kg m^2],
    C = -J_m^-T M_tp J_m^-1 J_m' J_m^-1 [kg m^2/s], G = J_m^-T M_tp [0,0,g,0] + m_a r_a g cos q [N m]."""
    gacc = float(p.inertia.gravity_m_s2)
    k = float(p.screw_k_m_rad)
    Mtp = _plate_mass_matrix(k, coeffs["m_up"] + coeffs["payload"], coeffs["m_low"], coeffs["I_tool"])
    Jinv = inv4(kin.Jm)
    I_a, mra = _as_vec(coeffs["I_a"]), _as_vec(coeffs["mra"])
    A = ca.mtimes(ca.mtimes(Jinv.T, Mtp), Jinv)
    M = A + ca.diag(ca.vertcat(*I_a))
    C = -ca.mtimes(ca.mtimes(A, kin.Jmd), Jinv)
    G = (ca.mtimes(Jinv.T, ca.mtimes(Mtp, ca.vertcat(0, 0, gacc, 0)))
         + ca.vertcat(*[mra[i] * gacc * kin.cos_q[i] for i in range(4)]))
    return M, C, G


# ---------------------------------------------------------------------------------------------
# the functions
# ---------------------------------------------------------------------------------------------
def _symbols():
    return ca.SX.sym("X", 4), ca.SX.sym("Xd", 4), ca.SX.sym("Xdd", 4)


@dataclass(frozen=True)
class SymbolicModel:
    """Immutable set of ``casadi.Function`` objects of the VELOCE models for one parameter set.

    Attributes (each a ``casadi.Function``, named inputs/outputs, units in the module docstring):

    * ``inverse_kinematics``: X -> q [rad]
    * ``joint_motion``: (X, Xd, Xdd) -> (q, qd, qdd, Jm, Jmd)   (kinematics.joint_motion)
    * ``mcg``: (X, Xd) -> (q, qd, M, C, G)                      (eq. (7))
    * ``gamma``: (X, Xd, Xdd) -> tau, joint-space form M q'' + C q' + G of eq. (7)
    * ``gamma_cartesian``: (X, Xd, Xdd) -> tau, Cartesian form of eq. (6)
    * ``gamma1``, ``gamma2``: eq. (9) and eq. (11), Cartesian form, ``convention``
    * ``gamma_ff``, ``gamma1_ff``, ``gamma2_ff``: (X, Xd, Xdd) -> (tau, reach), the feedforward
      functions exported to C (``ff_formulation``, CSE applied)

    CasADi evaluates them in its own (per-call) work memory, so one model may be shared by
    threads that each call the functions.
    """

    params: VeloceParams
    convention: str
    ff_formulation: str
    inverse_kinematics: ca.Function
    joint_motion: ca.Function
    mcg: ca.Function
    gamma: ca.Function
    gamma_cartesian: ca.Function
    gamma1: ca.Function
    gamma2: ca.Function
    gamma_ff: ca.Function
    gamma1_ff: ca.Function
    gamma2_ff: ca.Function

    def functions(self) -> dict[str, ca.Function]:
        """All functions by name."""
        return {n: getattr(self, n) for n in ("inverse_kinematics", "joint_motion", "mcg", "gamma", "gamma_cartesian",
                                              "gamma1", "gamma2", "gamma_ff", "gamma1_ff", "gamma2_ff")}


def build_model(p: VeloceParams, convention: str = "consistent", *, ff_formulation: str = "algebraic",
                cse: bool = True) -> SymbolicModel:
    """Build every CasADi function of the model for the parameters ``p`` (baked in as constants).

    ``convention`` selects J of eq. (9) (see :mod:`veloce_pin.dynamics.models`), ``ff_formulation`` the IK
    formulation of the ``*_ff`` functions (``"algebraic"``: sqrt only; ``"trig"``: atan2/acos/cos/sin),
    ``cse`` common-subexpression elimination in every function.
    """
    coeffs = coefficients_from_params(p, convention)
    opts = {"cse": bool(cse)}
    X, Xd, Xdd = _symbols()
    kin = kinematic_expressions(p, X, Xd, Xdd, formulation="trig")
    q = ca.vertcat(*kin.q)
    qd, qdd = ca.vertcat(*kin.qd), ca.vertcat(*kin.qdd)
    f_ik = ca.Function("inverse_kinematics", [X], [q], ["X"], ["q"], opts)
    f_jm = ca.Function("joint_motion", [X, Xd, Xdd], [q, qd, qdd, kin.Jm, kin.Jmd],
                       ["X", "Xd", "Xdd"], ["q", "qd", "qdd", "Jm", "Jmd"], opts)
    M, C, G = mcg_expressions(p, kin, coeffs)
    # M, C, G do not depend on X'' (J_m' does not): build mcg without it
    f_mcg_full = ca.Function("mcg_full", [X, Xd, Xdd], [q, qd, M, C, G])
    Xs, Xds = ca.SX.sym("X", 4), ca.SX.sym("Xd", 4)
    f_mcg = ca.Function("mcg", [Xs, Xds], f_mcg_full(Xs, Xds, ca.SX.zeros(4)), ["X", "Xd"], ["q", "qd", "M", "C", "G"],
                        opts)
    tau_joint = ca.mtimes(M, qdd) + ca.mtimes(C, qd) + G
    f_gamma = ca.Function("gamma", [X, Xd, Xdd], [tau_joint], ["X", "Xd", "Xdd"], ["tau"], opts)
    terms = gamma_terms(p, kin, Xdd, coeffs)
    f_gc = ca.Function("gamma_cartesian", [X, Xd, Xdd], [terms["gamma"]], ["X", "Xd", "Xdd"], ["tau"], opts)
    f_g1 = ca.Function("gamma1", [X, Xd, Xdd], [terms["gamma1"]], ["X", "Xd", "Xdd"], ["tau"], opts)
    f_g2 = ca.Function("gamma2", [X, Xd, Xdd], [terms["gamma2"]], ["X", "Xd", "Xdd"], ["tau"], opts)
    ff = feedforward_functions(p, convention, formulation=ff_formulation, cse=cse)
    return SymbolicModel(params=p, convention=convention, ff_formulation=ff_formulation, inverse_kinematics=f_ik,
                         joint_motion=f_jm, mcg=f_mcg, gamma=f_gamma, gamma_cartesian=f_gc, gamma1=f_g1, gamma2=f_g2,
                         gamma_ff=ff["gamma_ff"], gamma1_ff=ff["gamma1_ff"], gamma2_ff=ff["gamma2_ff"])


def reach_expression(kin: KinematicExpressions) -> ca.SX:
    """(4,) reach_i = 1 - K_i^2 / rho_i^2 [-]; >= 0 iff chain i reaches the plate."""
    return ca.vertcat(*kin.reach)


def feedforward_functions(p: VeloceParams, convention: str = "consistent", *, formulation: str = "algebraic",
                          cse: bool = True) -> dict[str, ca.Function]:
    """The feedforward functions exported to C: ``gamma_ff`` (eq. (6)/(7)), ``gamma1_ff`` (eq. (9)),
    ``gamma2_ff`` (eq. (11)); each (X, Xd, Xdd) -> (tau [N m] 4x1, reach [-] 4x1). tau is the torque
    COMMAND, Gamma divided by ``model_terms.torque_gain`` (= :func:`veloce_pin.dynamics.models.feedforward`)."""
    coeffs = coefficients_from_params(p, convention)
    X, Xd, Xdd = _symbols()
    kin = kinematic_expressions(p, X, Xd, Xdd, formulation=formulation, with_q=False)
    terms = gamma_terms(p, kin, Xdd, coeffs)
    gain = np.asarray(p.model_terms.torque_gain, dtype=float)
    if np.any(gain != 1.0):  # torque COMMAND = Gamma / k (models.feedforward); skipped at k = 1
        terms = {n: ca.vertcat(*[v[i] / float(gain[i]) if gain[i] != 1.0 else v[i] for i in range(4)])
                 for n, v in terms.items()}
    reach = reach_expression(kin)
    opts = {"cse": bool(cse)}
    return {f"{n}_ff": ca.Function(f"{n}_ff", [X, Xd, Xdd], [ca.densify(terms[n]), reach],
                                   ["X", "Xd", "Xdd"], ["tau", "reach"], opts)
            for n in ("gamma", "gamma1", "gamma2")}


# ---------------------------------------------------------------------------------------------
# numeric evaluation helpers
# ---------------------------------------------------------------------------------------------
def evaluate(f: ca.Function, *inputs: np.ndarray) -> list[np.ndarray]:
    """Evaluate ``f`` on one sample (inputs (4,)) or a batch (inputs (N, 4)); returns numpy arrays.

    A batch uses ``f.map(N)``; outputs are stacked along a leading axis of length N (matrices as
    (N, rows, cols), vectors as (N, rows)). Raises :class:`UnreachablePoseError` when an ``reach``
    output is negative or any output is not finite (no NaN leaks).
    """
    arrs = [np.asarray(a, dtype=float) for a in inputs]
    if len(arrs) != f.n_in():
        raise ArgumentError(f"{f.name()} takes {f.n_in()} inputs ({', '.join(f.name_in())}), got {len(arrs)}")
    batch = arrs[0].ndim == 2
    for a, name in zip(arrs, f.name_in()):
        if (a.shape[-1] != 4 or a.ndim not in (1, 2) or (a.ndim == 2) != batch
                or (batch and a.shape[0] != arrs[0].shape[0])):
            raise ArgumentError(f"{f.name()}: input {name} must have shape (4,) or (N, 4) like the others, "
                                f"got {a.shape}")
    n = arrs[0].shape[0] if batch else 1
    fm = f.map(n) if batch else f
    outs = fm(*[a.T if batch else a for a in arrs])
    if not isinstance(outs, (list, tuple)):
        outs = [outs]
    res = []
    for o, name in zip(outs, f.name_out()):
        o = np.array(o, dtype=float)
        rows, cols = f.size_out(name)
        if batch:
            o = o.reshape(rows, cols, n, order="F").transpose(2, 0, 1) if cols > 1 else o.T
            if cols == 1 and rows == 1:
                o = o.reshape(n)
        else:
            o = o.reshape(rows, cols) if cols > 1 else o.reshape(rows)
            if rows == 1 and cols == 1:
                o = o.reshape(())
        res.append(o)
    names = list(f.name_out())
    if "reach" in names:
        r = np.atleast_2d(res[names.index("reach")])  # (N, 4)
        bad = ~(r >= 0)
        if np.any(bad):
            idx, chain = (int(v) for v in np.argwhere(bad)[0])
            raise UnreachablePoseError(f"{f.name()}: sample {idx} is unreachable for chain {chain + 1} (reach margin "
                                       f"{r[idx, chain]:.4g} < 0: the forearm cannot reach the plate)")
    for o, name in zip(res, names):
        if not np.all(np.isfinite(o)):
            raise UnreachablePoseError(f"{f.name()}: output {name} is not finite (unreachable or singular pose)")
    return res


def instruction_counts(functions: Mapping[str, ca.Function] | Sequence[ca.Function]) -> dict[str, int]:
    """``n_instructions()`` of each CasADi function (a size measure of the generated code)."""
    items = functions.items() if isinstance(functions, Mapping) else ((f.name(), f) for f in functions)
    return {n: int(f.n_instructions()) for n, f in items}
