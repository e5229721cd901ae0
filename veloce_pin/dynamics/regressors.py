"""Identification regressors, linear in the parameters: the friction regressor of eq. (18) and the
full regressor Y of Gamma^2 (eq. (11)) with tau = Y(X, X', X'') theta, and its base parameters.

The full parameter vector theta (:data:`THETA`, names and units) holds every parameter Gamma^2 is
linear in, for fixed geometry (lengths, screw lead, gravity and the Coulomb smoothing width are
baked into Y):

* ``m_up`` [kg]: upper plate group without the payload (upper half + tool + half of each rod of
  the upper-half chains), ``payload`` [kg], ``m_low`` [kg]: lower plate group, ``I_tool``
  [kg m^2]: tool inertia about the screw axis (eqs. (2)-(3), through M_tp);
* per joint j = 1..4: ``I_a_j`` [kg m^2] (eq. (5)), ``J_j`` [kg m^2] (eq. (8)), ``mra_j`` = m_a r_a
  [kg m] (eq. (4)), ``B_j`` [N m s/rad] (eq. (8)), ``fc_j`` [N m], ``fv_j`` [N m s/rad], ``d_j``
  [N m] (eq. (10)).

Y is built as the exact Jacobian d Gamma^2 / d theta of the SAME symbolic expression
(:func:`veloce_pin.dynamics.symbolic.gamma_terms`) that gives the feedforward, so tau = Y theta holds by
construction (a test checks it numerically against the numpy :func:`veloce_pin.dynamics.models.gamma2`).

Base parameters (:func:`base_parameters`, a :class:`veloce_pin.dynamics.base_params.BaseParameters`): the
columns of Y stacked over random exciting samples
are rank deficient; QR with column pivoting gives the rank and the independent columns, and
R11^-1 R12 the combinations. Structurally (any data): ``B_j`` and ``fv_j`` share the column q'_j,
``I_a_j`` and ``J_j`` the column q''_j, and ``payload`` and ``m_up`` the same column (both
translate with the upper half): 32 parameters, 23 base parameters.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.linalg

from veloce_pin.dynamics import friction
from veloce_pin.dynamics.base_params import BaseParameters
from veloce_pin.dynamics.symbolic import (
    COEFFICIENT_KEYS,
    _sign,
    coefficients_from_params,
    evaluate,
    gamma_terms,
    kinematic_expressions,
    reach_expression,
)
from veloce_pin.exceptions import ArgumentError, InvariantError
from veloce_pin.params import VeloceParams
from veloce_pin.robot import kinematics

__all__ = ["THETA", "THETA_NAMES", "THETA_UNITS", "N_THETA", "FRICTION_COLUMNS", "FRICTION_PARAMS", "theta_from_params",
           "friction_regressor_function", "regressor_function", "friction_regressor_stack", "exciting_samples",
           "BaseParameters", "stacked_regressor", "base_parameters"]

_GLOBAL = (("m_up", "kg", "upper plate group without payload (upper half + tool + rods/2 of upper-half chains)"),
           ("payload", "kg", "payload on the tool point"),
           ("m_low", "kg", "lower plate group (lower half + rods/2 of lower-half chains)"),
           ("I_tool", "kg m^2", "tool inertia about the screw axis"))
_PER_JOINT = (("I_a", "kg m^2", "arm inertia about the actuator axis, eq. (5)"),
              ("J", "kg m^2", "actuator (rotor) inertia, eq. (8)"),
              ("mra", "kg m", "arm first moment m_a r_a, eq. (4)"),
              ("B", "N m s/rad", "rotor damping, eq. (8)"),
              ("fc", "N m", "Coulomb friction, eq. (10)"),
              ("fv", "N m s/rad", "viscous friction, eq. (10)"),
              ("d", "N m", "torque offset (zero drift), eq. (10)"))

#: theta layout: (name, unit, meaning), 4 global then 7 x 4 per-joint entries (joint index 1..4).
THETA: tuple[tuple[str, str, str], ...] = tuple(_GLOBAL) + tuple(
    (f"{n}_{j}", u, f"{doc}, joint {j}") for n, u, doc in _PER_JOINT for j in range(1, 5))
THETA_NAMES: tuple[str, ...] = tuple(t[0] for t in THETA)
THETA_UNITS: tuple[str, ...] = tuple(t[1] for t in THETA)
N_THETA = len(THETA)

#: Friction regressor columns of eq. (18) and the parameters they multiply.
FRICTION_COLUMNS = ("sign(qd)", "qd", "1")
FRICTION_PARAMS = ("fc", "fv", "d")


def theta_from_params(p: VeloceParams, convention: str = "consistent") -> np.ndarray:
    """theta (:data:`THETA` order, SI units) for the parameters ``p`` and the J ``convention``."""
    c = coefficients_from_params(p, convention)
    vals = [c["m_up"], c["payload"], c["m_low"], c["I_tool"]]
    for n, _, _ in _PER_JOINT:
        vals.extend(np.asarray(c[n], dtype=float).tolist())
    return np.array(vals, dtype=float)


def _theta_symbols() -> tuple[ca.SX, dict[str, object]]:
    th = ca.SX.sym("theta", N_THETA)
    coeffs = {"m_up": th[0], "payload": th[1], "m_low": th[2], "I_tool": th[3]}
    for k, (n, _, _) in enumerate(_PER_JOINT):
        coeffs[n] = ca.vertcat(*[th[4 + 4 * k + j] for j in range(4)])
    if set(coeffs) != set(COEFFICIENT_KEYS):
        raise InvariantError(f"theta layout {sorted(coeffs)} does not match the model coefficients "
                             f"{sorted(COEFFICIENT_KEYS)}")
    return th, coeffs


def friction_regressor_function(p: VeloceParams, *, formulation: str = "algebraic", cse: bool = True,
                                row_major: bool = False) -> ca.Function:
    """Friction regressor of eq. (18) for one sample: (X, Xd) -> (A, reach).

    A (4 x 3) row j = [sign(q'_j), q'_j, 1] multiplies [f_c, f_v, d] of joint j [N m, N m s/rad, N m];
    sign as in :func:`veloce_pin.dynamics.friction.coulomb_sign` with the parameter file's smoothing. With
    ``row_major`` the output is the 12-vector
    A[j * 3 + c] (the C layout).
    """
    X, Xd = ca.SX.sym("X", 4), ca.SX.sym("Xd", 4)
    kin = kinematic_expressions(p, X, Xd, ca.SX.zeros(4), formulation=formulation, with_q=False)
    A = ca.vertcat(*[ca.horzcat(_sign(p, kin.qd[j]), kin.qd[j], ca.SX(1.0)) for j in range(4)])
    A = ca.densify(A)
    out = ca.reshape(A.T, 12, 1) if row_major else A
    return ca.Function("friction_regressor", [X, Xd], [out, reach_expression(kin)],
                       ["X", "Xd"], ["A", "reach"], {"cse": bool(cse)})


def regressor_function(p: VeloceParams, *, formulation: str = "algebraic", cse: bool = True,
                       row_major: bool = False) -> ca.Function:
    """Full regressor of Gamma^2 (eq. (11)): (X, Xd, Xdd) -> (Y, reach), tau = Y theta.

    Y is 4 x :data:`N_THETA` (dense; units of column c: N m per unit of theta_c); with
    ``row_major`` the output is the vector Y[j * N_THETA + c] (the C layout).
    """
    X, Xd, Xdd = ca.SX.sym("X", 4), ca.SX.sym("Xd", 4), ca.SX.sym("Xdd", 4)
    kin = kinematic_expressions(p, X, Xd, Xdd, formulation=formulation, with_q=False)
    th, coeffs = _theta_symbols()
    tau = gamma_terms(p, kin, Xdd, coeffs)["gamma2"]
    Y = ca.densify(ca.jacobian(tau, th))
    if ca.depends_on(Y, th):
        raise InvariantError("Gamma^2 is not linear in theta (regressor depends on theta)")
    out = ca.reshape(Y.T, 4 * N_THETA, 1) if row_major else Y
    return ca.Function("regressor", [X, Xd, Xdd], [out, reach_expression(kin)],
                       ["X", "Xd", "Xdd"], ["Y", "reach"], {"cse": bool(cse)})


def friction_regressor_stack(qd_rad_s: np.ndarray, p: VeloceParams, joint: int) -> np.ndarray:
    """The N x 3 matrix A of eq. (18) for joint ``joint`` (1..4) from joint velocities (N, 4) [rad/s]:
    :func:`veloce_pin.dynamics.friction.friction_columns` with the parameter file's Coulomb smoothing
    (``friction.coulomb_smoothing_rad_s``, 0 by default: the exact sign, as the generated C)."""
    qd = np.asarray(qd_rad_s, dtype=float)
    if qd.ndim != 2 or qd.shape[1] != 4:
        raise ArgumentError(f"qd must have shape (N, 4) [rad/s], got {qd.shape}")
    if joint not in (1, 2, 3, 4):
        raise ArgumentError(f"joint must be 1..4, got {joint}")
    return friction.friction_columns(qd[:, joint - 1], p.friction.coulomb_smoothing_rad_s)


# ---------------------------------------------------------------------------------------------
# base parameters
# ---------------------------------------------------------------------------------------------
def exciting_samples(p: VeloceParams, n: int, seed: int = 0, *, box_m: float = 0.1, box_rad: float = 0.5,
                     vel: float = 1.0, acc: float = 10.0, cond_max: float = 50.0):
    """n random reachable samples (X, Xd, Xdd) for the regressor: :func:`kinematics.random_reachable_states`
    with X' ~ N(0, ``vel``) and X'' ~ N(0, ``acc``) on all four components [m/s, rad/s; m/s^2, rad/s^2]."""
    return kinematics.random_reachable_states(p, n, seed, box_m=box_m, alpha_rad=box_rad, speed_m_s=vel,
                                              alpha_rate_rad_s=vel, acc_m_s2=acc, alpha_acc_rad_s2=acc,
                                              cond_max=cond_max)


def stacked_regressor(p: VeloceParams, n_samples: int = 400, seed: int = 0) -> np.ndarray:
    """Y over ``n_samples`` random exciting samples, stacked to (4 n_samples, N_THETA)."""
    X, Xd, Xdd = exciting_samples(p, n_samples, seed)
    Y, _ = evaluate(regressor_function(p), X, Xd, Xdd)
    return Y.reshape(-1, N_THETA)


def _fmt_coef(c: float) -> str:
    r = round(c)
    return "" if abs(c - 1.0) < 1e-9 else (f"{r:d} " if abs(c - r) < 1e-9 else f"{c:.6g} ")


def base_parameters(p: VeloceParams, n_samples: int = 400, seed: int = 0, rtol: float = 1e-9) -> BaseParameters:
    """Base parameters by QR with column pivoting of the stacked regressor W (4 N x 32).

    Columns are scaled to unit norm first (the units differ); the numerical rank is the number of
    |R_kk| > ``rtol`` |R_00|. Dependent columns are written W_d = W_b K with K = R11^-1 R12, so
    W theta = W_b (theta_b + K theta_d): beta = theta_b + K theta_d. The kept columns are chosen
    by a greedy pass in theta order (a column is kept iff it raises the rank of the kept set), so
    the first parameter of each non-separable group names its base parameter; their number must
    equal the pivoted-QR rank (checked).
    """
    W = stacked_regressor(p, n_samples, seed)
    norms = np.linalg.norm(W, axis=0)
    zero = norms <= 1e-12 * max(norms.max(), 1e-300)
    Ws = W / np.where(zero, 1.0, norms)
    Ws[:, zero] = 0.0
    _, R, piv = scipy.linalg.qr(Ws, mode="economic", pivoting=True)
    diag = np.abs(np.diag(R))
    rank = int(np.sum(diag > rtol * diag[0]))
    # Choose, within the rank-deficient set, the lowest-index representative of each group:
    # greedy pass in theta order keeping a column iff it raises the rank of the kept set.
    kept: list[int] = []
    for c in range(N_THETA):
        if zero[c]:
            continue
        trial = kept + [c]
        sv = np.linalg.svd(Ws[:, trial], compute_uv=False)
        if sv[-1] > rtol * 10 * sv[0] * np.sqrt(len(trial)):
            kept = trial
    if len(kept) != rank:
        raise InvariantError(f"base parameters: greedy selection kept {len(kept)} columns, pivoted QR rank {rank}")
    dep = [c for c in range(N_THETA) if c not in kept]
    Wb = W[:, kept]
    Kmat, *_ = np.linalg.lstsq(Wb, W[:, dep], rcond=None) if dep else (np.zeros((rank, 0)),)
    Kmat = np.where(np.abs(Kmat) < 1e-9, 0.0, Kmat)
    B = np.zeros((rank, N_THETA))
    for r, c in enumerate(kept):
        B[r, c] = 1.0
    for j, c in enumerate(dep):
        B[:, c] = Kmat[:, j]
    combos, groups = [], []
    for r in range(rank):
        terms = [(c, B[r, c]) for c in range(N_THETA) if B[r, c] != 0.0]
        s = " + ".join(f"{_fmt_coef(v)}{THETA_NAMES[c]}" for c, v in terms).replace("+ -", "- ")
        combos.append(s)
        if len(terms) > 1:
            groups.append(tuple(THETA_NAMES[c] for c, _ in terms))
    sv_all = np.linalg.svd(Ws, compute_uv=False)
    return BaseParameters(independent=tuple(kept), beta_matrix=B, combinations=tuple(combos), names=tuple(combos),
                          units=tuple(THETA_UNITS[c] for c in kept), standard_names=THETA_NAMES,
                          non_separable=tuple(groups),
                          unidentifiable=tuple(THETA_NAMES[c] for c in np.flatnonzero(zero)), singular_values=sv_all)
