"""Reduced forward dynamics of VELOCE: the 4-DOF exact model (Gamma^3 rigid part + drive) in Cartesian state.

State: the platform pose X = [x, y, z, alpha] [m, m, m, rad] and its rate X' [m/s, m/s, m/s, rad/s]. The
joint angles follow in closed form, q = IK(X), q' = J_m X' (eq. (1)), q'' = J_m X'' + J_m' X'
(:func:`veloce_pin.robot.kinematics.joint_motion`): no forward-kinematics iteration and no loop-closure
drift (the 4 coordinates ARE the closed chain's independent coordinates).

Equation of motion at the actuated joints, for the applied joint torque tau [N m] (after the drive's
gain, saturation and noise):

    Gamma^3_rigid(X, X', X'') + J_r q'' = tau - [B q' + F(q') + ripple(q)]                      (R1)

* Gamma^3_rigid = Gamma of eq. (6) + tau_rod (:func:`veloce_pin.dynamics.rods.gamma3_rigid`): the plate
  and rear arms of eqs. (2)-(6) plus the forearm rods' rotary inertia (uniform rods; zero for point
  masses), i.e. the full closed-chain rigid-body dynamics (Lagrange's equations in X, mapped to the
  joints by virtual work, tau = J_m^-T F_X);
* J_r q'' + B q': the rotor inertia and damping of eq. (8), per joint;
* F(q') + ripple(q): friction of eq. (10) with the Stribeck term and the position ripple, THE laws of
  :mod:`veloce_pin.dynamics.friction` (regularised sign tanh(q'/eps) for the plant's integrator);
* G_e cos(q): optional gravity torque of a first-moment error delta(m_a r_a) [kg m] per rear arm, G_e =
  delta(m_a r_a) g [N m] (:attr:`DriveTerms.first_moment_gravity_Nm`, zero by default): the term of eq. (4)'s
  m_a r_a g cos(q) that a model under diagnosis may carry beyond its rigid-body parameters (the
  closed-chain plant's ``extra_torque`` hook, :func:`veloce_pin.diagnosis.veloce.replay.first_moment_torque`),
  baked into the compiled step as a parameter of D, not a callback.

Gamma^3_rigid + J_r q'' is linear in X'' (q'' and w_i'' are), so (R1) reads A(X) X'' + b(X, X') = tau - D with

    A = J_m^-T M_tp + diag(I_a + J_r) J_m + A_rod,
    A_rod = mu [J_m^-T sum_i S_i^T W_i - (E'_i^T W_i)_i],   W_i = dw_i/dX = S_i - E'_i J_i,
    b = Gamma^3_rigid(X, X', 0) + J_r J_m' X',     D = B q' + F(q') + ripple(q) + G_e cos(q),

(mu, S_i, E'_i, w_i of :mod:`veloce_pin.dynamics.rods`), and X'' = A^-1 (tau - D - b)     (R2).

The rigid-body parameters are the plant's TRUTH (a :class:`~veloce_pin.params.VeloceParams` incl. the payload
on the tool) and :class:`DriveTerms` its per-joint drive; :class:`ReducedModel` holds both.

Implementations of (R2) and of the RK4 step at constant (zero-order-hold) torque over a control period
of ``substeps`` sub-steps (the plant's integrator):

* numpy, the reference: :func:`mass_and_bias` (A, b in the closed form above), :func:`forward_dynamics`,
  :func:`rk4_step`;
* CasADi SX (:func:`acceleration_expression`): A = dGamma/dX'' and b = Gamma(X'' = 0) of the SX twin of
  (R1) (:func:`veloce_pin.dynamics.symbolic.gamma_terms`, :func:`veloce_pin.dynamics.rods.rod_torque_expression`,
  :func:`disturbance_expression`), X'' with the explicit 4x4 inverse
  (:func:`veloce_pin.dynamics.symbolic.inv4`); :func:`step_function` unrolls the whole RK4 period into one
  ``casadi.Function`` (x, tau, dt) -> (x_next, joint);
* the fast path :func:`compiled_step`: that function generated as C, compiled with the strict flags of
  :mod:`veloce_pin.dynamics.codegen`, cached per user (:func:`cache_dir`, keyed by the SHA-256 of the
  source and the compiler command) and called through ctypes, ONE call per control period; without a C
  compiler it falls back to the ``casadi.Function`` (one warning line). The rigid-body parameters are
  baked into the source; the drive (:class:`DriveTerms`) is a runtime input vector (:func:`drive_vector`)
  unless its sign smoothing is 0, so models that differ in their drive only share one compiled library.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from veloce_pin.dynamics import codegen, friction, rods
from veloce_pin.dynamics.symbolic import coefficients_from_params, gamma_terms, inv4, kinematic_expressions
from veloce_pin.exceptions import ArgumentError, CodegenError, SimulationError
from veloce_pin.files import write_atomic, write_text
from veloce_pin.params import VeloceParams
from veloce_pin.robot import kinematics as kin
from veloce_pin.robot.urdf import FOREARM_MODES

__all__ = ["DriveTerms", "ReducedModel", "reduced_model", "disturbance_torque", "mass_and_bias", "forward_dynamics",
           "state_derivative", "rk4_step", "disturbance_expression", "acceleration_expression", "state_function",
           "step_function", "step_source", "cache_dir", "ReducedStep", "compiled_step", "benchmark_step",
           "DRIVE_FIELDS", "N_DRIVE", "drive_vector"]

C_ENTRY = "veloce_reduced_step"
_CG_NAME = "vpr_step"


# ---------------------------------------------------------------------------------------------
# the model
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DriveTerms:
    """What the drive adds at the actuated joints I..IV (each (4,)), the terms of (R1) beyond Gamma^3_rigid.

    Rotor inertia J_r [kg m^2] and damping B [N m s/rad] of eq. (8); friction of eq. (10) + Stribeck
    (:func:`veloce_pin.dynamics.friction.friction_torque`): Coulomb level f_c [N m], viscous f_v [N m s/rad],
    offset d [N m], static excess f_x = f_s - f_c [N m], Stribeck velocity v_s [rad/s], sign smoothing
    eps [rad/s] (scalar; 0 = exact sign); ripple A [N m] of period P [rad]; ``first_moment_gravity_Nm``
    G_e = delta(m_a r_a) g [N m] of a rear-arm first-moment error, torque G_e cos(q) (default 0: none).
    """

    rotor_inertia_kgm2: np.ndarray
    damping_Nms_rad: np.ndarray
    coulomb_Nm: np.ndarray
    viscous_Nms_rad: np.ndarray
    offset_Nm: np.ndarray
    stribeck_extra_Nm: np.ndarray
    stribeck_velocity_rad_s: np.ndarray
    smoothing_rad_s: float
    ripple_amplitude_Nm: np.ndarray
    ripple_period_rad: np.ndarray
    first_moment_gravity_Nm: np.ndarray | None = None

    def __post_init__(self):
        if self.first_moment_gravity_Nm is None:
            object.__setattr__(self, "first_moment_gravity_Nm", np.zeros(4))
        for name in ("rotor_inertia_kgm2", "damping_Nms_rad", "coulomb_Nm", "viscous_Nms_rad", "offset_Nm",
                     "stribeck_extra_Nm", "stribeck_velocity_rad_s", "ripple_amplitude_Nm", "ripple_period_rad",
                     "first_moment_gravity_Nm"):
            a = np.array(getattr(self, name), dtype=float)
            if a.shape != (4,) or not np.all(np.isfinite(a)):
                raise ArgumentError(f"DriveTerms.{name} must be 4 finite numbers (joints I..IV), got {a!r}")
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        if np.any(self.stribeck_velocity_rad_s <= 0) or np.any(self.ripple_period_rad <= 0):
            raise ArgumentError("DriveTerms: stribeck_velocity_rad_s and ripple_period_rad must be > 0")
        if not (np.isfinite(self.smoothing_rad_s) and self.smoothing_rad_s >= 0):
            raise ArgumentError(f"DriveTerms.smoothing_rad_s must be finite and >= 0, got {self.smoothing_rad_s}")
        object.__setattr__(self, "smoothing_rad_s", float(self.smoothing_rad_s))


@dataclass(frozen=True)
class ReducedModel:
    """Rigid-body truth ``params`` (incl. payload), forearm rods (``"uniform-rod"`` / ``"point-mass"``), drive."""

    params: VeloceParams
    forearm: str
    drive: DriveTerms


def reduced_model(params: VeloceParams, forearm: str, drive: DriveTerms) -> ReducedModel:
    """A validated :class:`ReducedModel`."""
    if forearm not in FOREARM_MODES:
        raise ArgumentError(f"unknown forearm mode {forearm!r}; use one of {FOREARM_MODES}")
    if not isinstance(drive, DriveTerms):
        raise ArgumentError(f"drive must be a DriveTerms, got {type(drive).__name__}")
    return ReducedModel(params=params, forearm=forearm, drive=drive)


# ---------------------------------------------------------------------------------------------
# numpy reference
# ---------------------------------------------------------------------------------------------
def disturbance_torque(drive: DriveTerms, q, qd) -> np.ndarray:
    """D = B q' + F(q') + ripple(q) [+ G_e cos(q)] [N m] (..., 4): the torque the drive loses (q [rad],
    q' [rad/s]).

    Summed in the plant's order: B q' + friction + ripple, with the laws of :mod:`veloce_pin.dynamics.friction`;
    the first-moment term G_e cos(q) only where G_e is not 0.
    """
    d = drive
    fr = friction.friction_torque(qd, d.coulomb_Nm, d.viscous_Nms_rad, d.offset_Nm, d.stribeck_extra_Nm,
                                  d.stribeck_velocity_rad_s, d.smoothing_rad_s)
    out = d.damping_Nms_rad * qd + fr + friction.ripple_torque(q, d.ripple_amplitude_Nm, d.ripple_period_rad)
    if np.any(d.first_moment_gravity_Nm != 0.0):
        out = out + d.first_moment_gravity_Nm * np.cos(q)
    return out


def mass_and_bias(m: ReducedModel, X, Xd):
    """(A (..., 4, 4), b (..., 4), q, q') of (R2): Gamma^3_rigid + J_r q'' = A X'' + b (module docstring).

    A [N m per (m/s^2) in columns x, y, z; N m per (rad/s^2) in alpha], b [N m], q [rad], q' [rad/s].
    """
    p, Jr = m.params, m.drive.rotor_inertia_kgm2
    X, Xd = np.asarray(X, dtype=float), np.asarray(Xd, dtype=float)
    q, qd, qdd0, J, _ = kin.joint_motion(p, X, Xd, np.zeros_like(X))  # qdd0 = J_m' X'
    JT = np.swapaxes(J, -1, -2)
    A = np.linalg.solve(JT, np.broadcast_to(p.plate_mass_matrix, J.shape)) + (p.arm_inertia_kgm2 + Jr)[:, None] * J
    mu = rods.rod_inertia_coefficient_kg(p, m.forearm)
    if mu != 0.0:
        S = kin._selector(p)  # S_i = dP_i/dX (4, 3, 4)
        dE, _ = kin._elbow_derivs(p, q)  # E'_i (..., 4, 3)
        W = S - dE[..., :, :, None] * J[..., :, None, :]  # W_i = S_i - E'_i J_i (..., 4, 3, 4)
        f = np.einsum("ikj,...ikl->...jl", S, W)  # sum_i S_i^T W_i
        A = A + mu * (np.linalg.solve(JT, f) - np.einsum("...ik,...ikl->...il", dE, W))
    b = rods.gamma3_rigid(p, X, Xd, np.zeros_like(X), m.forearm) + Jr * qdd0
    return A, b, q, qd


def forward_dynamics(m: ReducedModel, X, Xd, tau) -> np.ndarray:
    """X'' (..., 4) [m/s^2, rad/s^2] of (R2) for the applied joint torque ``tau`` (..., 4) [N m]."""
    A, b, q, qd = mass_and_bias(m, X, Xd)
    r = np.asarray(tau, dtype=float) - disturbance_torque(m.drive, q, qd) - b
    return np.linalg.solve(A, r[..., None])[..., 0]


def state_derivative(m: ReducedModel, x, tau) -> np.ndarray:
    """x' = [X', X''] (8,) of the state x = [X, X'] (8,) under the torque ``tau`` (4,) [N m]."""
    x = np.asarray(x, dtype=float)
    return np.concatenate([x[4:], forward_dynamics(m, x[:4], x[4:], tau)])


def rk4_step(m: ReducedModel, x, tau, dt_s: float, substeps: int) -> np.ndarray:
    """x after one control period ``dt_s`` [s]: classical RK4, ``substeps`` sub-steps, torque held (ZOH)."""
    if int(substeps) < 1:
        raise ArgumentError(f"substeps must be >= 1, got {substeps}")
    x = np.asarray(x, dtype=float)
    h = dt_s / int(substeps)
    for _ in range(int(substeps)):
        k1 = state_derivative(m, x, tau)
        k2 = state_derivative(m, x + 0.5 * h * k1, tau)
        k3 = state_derivative(m, x + 0.5 * h * k2, tau)
        k4 = state_derivative(m, x + h * k3, tau)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


# ---------------------------------------------------------------------------------------------
# CasADi twin
# ---------------------------------------------------------------------------------------------
def _q_of(kin_x, i: int):
    return kin_x.q[i] if kin_x.q is not None else ca.atan2(kin_x.sin_q[i], kin_x.cos_q[i])


#: Order of the drive parameters in the runtime vector of the parametric step (:func:`drive_vector`): ten
#: per-joint arrays of :class:`DriveTerms` (4 each) then the scalar sign smoothing eps [rad/s].
DRIVE_FIELDS = ("rotor_inertia_kgm2", "damping_Nms_rad", "coulomb_Nm", "viscous_Nms_rad", "offset_Nm",
                "stribeck_extra_Nm", "stribeck_velocity_rad_s", "ripple_amplitude_Nm", "ripple_period_rad",
                "first_moment_gravity_Nm")
N_DRIVE = 4 * len(DRIVE_FIELDS) + 1


def drive_vector(drive: DriveTerms) -> np.ndarray:
    """The drive as the runtime parameter vector (:data:`N_DRIVE`,) of the parametric step (:data:`DRIVE_FIELDS`)."""
    return np.concatenate([*(getattr(drive, f) for f in DRIVE_FIELDS), [drive.smoothing_rad_s]])


class _SymbolicDrive:
    """The drive's entries as SX slices of a parameter vector ``d`` (:data:`DRIVE_FIELDS` order)."""

    def __init__(self, d: ca.SX):
        for k, f in enumerate(DRIVE_FIELDS):
            setattr(self, f, [d[4 * k + i] for i in range(4)])
        self.smoothing_rad_s = d[4 * len(DRIVE_FIELDS)]


def _q_of(kin_x, i: int):
    return kin_x.q[i] if kin_x.q is not None else ca.atan2(kin_x.sin_q[i], kin_x.cos_q[i])


def disturbance_expression(drive, kin_x) -> list:
    """D_i = B q'_i + F(q'_i) + ripple(q_i) [+ G_e,i cos(q_i)] [N m] in SX (twin of :func:`disturbance_torque`),
    one per joint.

    Same law and order as :func:`veloce_pin.dynamics.friction.friction_torque`: [f_c + f_x exp(-(q'/v_s)^2)] sgn
    + f_v q' + d, sgn = tanh(q'/eps) (eps > 0) or (q' > 0) - (q' < 0). ``drive``: a :class:`DriveTerms` (numbers
    baked into the expression; the Stribeck, ripple and first-moment terms are written only where their
    amplitude is not 0, they are then exactly 0 in numpy too) or the symbolic drive of a parametric step
    (every term written, sgn = tanh(q'/eps): eps must be > 0 at run time).
    """
    d = drive
    symbolic = not isinstance(d, DriveTerms)
    val = (lambda a, i: a[i]) if symbolic else (lambda a, i: float(a[i]))
    eps = d.smoothing_rad_s
    out = []
    for i in range(4):
        v = kin_x.qd[i]
        sgn = ca.tanh(v / eps) if (symbolic or eps > 0) else (v > 0) - (v < 0)
        level = val(d.coulomb_Nm, i)
        if symbolic or float(d.stribeck_extra_Nm[i]) != 0.0:
            level = level + val(d.stribeck_extra_Nm, i) * ca.exp(-(v / val(d.stribeck_velocity_rad_s, i)) ** 2)
        fr = level * sgn + val(d.viscous_Nms_rad, i) * v + val(d.offset_Nm, i)
        t = val(d.damping_Nms_rad, i) * v + fr
        if symbolic or float(d.ripple_amplitude_Nm[i]) != 0.0:
            t = t + val(d.ripple_amplitude_Nm, i) * ca.sin(2 * np.pi * _q_of(kin_x, i) / val(d.ripple_period_rad, i))
        if symbolic or float(d.first_moment_gravity_Nm[i]) != 0.0:
            t = t + val(d.first_moment_gravity_Nm, i) * kin_x.cos_q[i]
        out.append(t)
    return out


def acceleration_expression(m: ReducedModel, X: ca.SX, Xd: ca.SX, tau: ca.SX, *, formulation: str = "algebraic",
                            drive=None):
    """(X'' 4x1 SX [m/s^2, rad/s^2], kin_x) of (R2): A = dGamma/dX'' and b = Gamma|_{X''=0} of the SX twin
    of Gamma^3_rigid + J_r q'' (exact: the expression is linear in X''), X'' = A^-1 (tau - D - b) (:func:`inv4`).

    ``formulation``: the IK of :func:`veloce_pin.dynamics.symbolic.kinematic_expressions` (``"algebraic"``:
    sqrt only; ``"trig"``: atan2/acos); ``kin_x`` is returned at X'' (its q', cos q, sin q give the joints).
    ``drive``: the drive of (R1) (default ``m.drive``, baked in) or a symbolic one (:func:`disturbance_expression`).
    """
    p = m.params
    drive = m.drive if drive is None else drive
    Jr = drive.rotor_inertia_kgm2
    Xdd = ca.SX.sym("Xdd", 4)
    kin_x = kinematic_expressions(p, X, Xd, Xdd, formulation=formulation, with_q=False)
    tau_rigid = gamma_terms(p, kin_x, Xdd, coefficients_from_params(p))["gamma"]
    mu = rods.rod_inertia_coefficient_kg(p, m.forearm)
    if mu != 0.0:
        tau_rigid = tau_rigid + rods.rod_torque_expression(p, kin_x, Xdd, mu)
    jr = (lambda i: Jr[i]) if not isinstance(drive, DriveTerms) else (lambda i: float(Jr[i]))
    lhs = tau_rigid + ca.vertcat(*[jr(i) * kin_x.qdd[i] for i in range(4)])
    A = ca.jacobian(lhs, Xdd)
    b = ca.substitute(lhs, Xdd, ca.SX.zeros(4))
    r = tau - ca.vertcat(*disturbance_expression(drive, kin_x)) - b
    return ca.mtimes(inv4(A), r), kin_x


def state_function(m: ReducedModel, *, formulation: str = "algebraic", cse: bool = True,
                   parametric: bool = False) -> ca.Function:
    """``casadi.Function`` "reduced_xdot": (x [X, X'] (8), tau (4) [N m]) -> xdot [X', X''] (8) (twin of
    :func:`state_derivative`); ``parametric``: a third input d (:data:`N_DRIVE`) = the drive (:func:`drive_vector`)
    instead of ``m.drive``'s numbers baked in."""
    x, tau = ca.SX.sym("x", 8), ca.SX.sym("tau", 4)
    ins, names, drive = [x, tau], ["x", "tau"], None
    if parametric:
        d = ca.SX.sym("d", N_DRIVE)
        ins, names, drive = ins + [d], names + ["d"], _SymbolicDrive(d)
    Xdd, _ = acceleration_expression(m, x[:4], x[4:], tau, formulation=formulation, drive=drive)
    return ca.Function("reduced_xdot", ins, [ca.vertcat(x[4:], Xdd)], names, ["xdot"], {"cse": bool(cse)})


def step_function(m: ReducedModel, substeps: int, *, formulation: str = "algebraic", cse: bool = True,
                  parametric: bool = False) -> ca.Function:
    """``casadi.Function`` "reduced_step": (x (8), tau (4) [N m], dt [s][, d]) -> (x_next (8), joint (8)).

    One control period of :func:`rk4_step` (RK4, ``substeps`` sub-steps, tau held), unrolled into one SX
    function; ``joint`` = [q (4) [rad], q' (4) [rad/s]] at x_next (closed-form IK, for the encoders).
    ``parametric``: the drive is the input d (:func:`drive_vector`) and not baked in, so one function (and one
    compiled library) serves every drive of the same rigid body, rod model and sub-step count.
    """
    if int(substeps) < 1:
        raise ArgumentError(f"substeps must be >= 1, got {substeps}")
    f = state_function(m, formulation=formulation, cse=False, parametric=parametric)
    x0, tau, dt = ca.SX.sym("x", 8), ca.SX.sym("tau", 4), ca.SX.sym("dt")
    extra = [ca.SX.sym("d", N_DRIVE)] if parametric else []
    h = dt / int(substeps)
    x = x0
    for _ in range(int(substeps)):
        k1 = f(x, tau, *extra)
        k2 = f(x + 0.5 * h * k1, tau, *extra)
        k3 = f(x + 0.5 * h * k2, tau, *extra)
        k4 = f(x + h * k3, tau, *extra)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    kin_x = kinematic_expressions(m.params, x[:4], x[4:], ca.SX.zeros(4), formulation="trig")
    joint = ca.vertcat(*kin_x.q, *kin_x.qd)
    return ca.Function("reduced_step", [x0, tau, dt, *extra], [x, joint], ["x", "tau", "dt"] + ["d"] * bool(extra),
                       ["x_next", "joint"], {"cse": bool(cse)})


# ---------------------------------------------------------------------------------------------
# the fast path: generated C, compiled once per source, loaded with ctypes
# ---------------------------------------------------------------------------------------------
def step_source(m: ReducedModel, substeps: int, *, formulation: str = "algebraic",
                function: ca.Function | None = None, parametric: bool = False) -> str:
    """C source of one control period (:func:`step_function`, rigid-body parameters baked in, the drive
    too unless ``parametric``): ``int veloce_reduced_step(const double x[8], const double tau[4], double dt,
    const double d[N_DRIVE], double x_next[8], double joint[8])`` (``d``: the drive, :func:`drive_vector`,
    read only when ``parametric``), returning 0, or 2 when an output is not finite (unreachable pose,
    singular A). No malloc, no mutable global state (work arrays on the stack). ``function``: that step
    function if already built (it is then not built again; its inputs must match ``parametric``)."""
    f = step_function(m, substeps, formulation=formulation, parametric=parametric) if function is None else function
    g = ca.Function(_CG_NAME, f.sx_in(), f.call(f.sx_in()), f.name_in(), f.name_out(), {"cse": True})
    with tempfile.TemporaryDirectory(prefix="veloce_reduced_") as tmp:
        cg = ca.CodeGenerator("reduced_step.c", {
            "with_header": False, "casadi_real": "double", "casadi_int": "int", "with_export": False,
            "verbose": False, "mex": False, "main": False, "with_mem": False, "prefix": "veloce_rs"})
        cg.add(g)
        cg.generate(tmp + os.sep)
        with open(os.path.join(tmp, "reduced_step.c")) as fh:
            src = codegen._patch(fh.read(), 1)
    sz_w, sz_iw = int(g.sz_w()), int(g.sz_iw())
    sig = (f"int {C_ENTRY}(const double x[8], const double tau[4], double dt, const double d[{N_DRIVE}], "
           "double x_next[8], double joint[8])")
    wrapper = [
        "",
        f"/* {C_ENTRY}: one control period of the reduced VELOCE dynamics (veloce_pin.dynamics.reduced),",
        f" * RK4 with {int(substeps)} sub-steps at constant tau. x = [X, X'], joint = [q, q'] at x_next;",
        " * d = the drive parameters" + (" (veloce_pin.dynamics.reduced.drive_vector). */" if parametric
                                          else ", unused: this step has them baked in. */"),
        "#include <math.h>",
        f"{sig};",
        f"{sig} {{",
        f"  const double *arg[{max(int(g.sz_arg()), 4)}];",
        f"  double *res[{max(int(g.sz_res()), 2)}];",
        f"  int iw[{sz_iw}];" if sz_iw > 0 else "  int *iw = 0;",
        f"  double w[{sz_w}];" if sz_w > 0 else "  double *w = 0;",
        "  int i;",
        "  arg[0] = x; arg[1] = tau; arg[2] = &dt;" + (" arg[3] = d;" if parametric else " (void)d;"),
        "  res[0] = x_next; res[1] = joint;",
        f"  (void){_CG_NAME}(arg, res, iw, w, 0);",
        "  for (i = 0; i < 8; ++i) {",
        "    if (!isfinite(x_next[i]) || !isfinite(joint[i])) return 2;",
        "  }",
        "  return 0;",
        "}",
        "",
    ]
    return src + "\n".join(wrapper)


def cache_dir() -> Path:
    """Per-user folder of the compiled steps: ``$VELOCE_PIN_CACHE_DIR``, else ``$XDG_CACHE_HOME/veloce_pin/reduced``,
    else ``~/.cache/veloce_pin/reduced``."""
    env = os.environ.get("VELOCE_PIN_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "veloce_pin" / "reduced"


def _build_library(src: str, folder: Path | None = None) -> Path:
    """The compiled library of ``src``: from the cache if present, else compiled into it (atomic)."""
    cc = codegen.compiler()
    key = hashlib.sha256("\0".join([src, cc, *codegen.STRICT_CFLAGS]).encode()).hexdigest()[:20]
    folder = (cache_dir() if folder is None else Path(folder)) / key
    lib = folder / "libveloce_reduced_step.so"
    if lib.is_file():
        return lib
    folder.mkdir(parents=True, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix=".build_", dir=str(folder))
    try:
        write_text(Path(tmp) / "reduced_step.c", src)
        built = codegen.compile_shared(tmp, tmp, sources=("reduced_step.c",), lib_name="lib.so")
        data = built.read_bytes()
        write_atomic(lib, lambda fh: fh.write(data), binary=True)
        write_text(folder / "reduced_step.c", src)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return lib


class ReducedStep:
    """One control period of the reduced dynamics: ``step(x, tau, dt_s) -> (x_next (8,), joint (8,))``.

    ``backend`` is ``"c"`` (ctypes call of the compiled library, buffers reused between calls: copy the
    outputs if you keep them) or ``"casadi"`` (the ``casadi.Function``). ``drive``: the drive vector
    (:func:`drive_vector`) passed to a parametric step (None: the function has the drive baked in). Raises
    :class:`SimulationError` when the step returns non-finite values (unreachable pose, singular A). Build with
    :func:`compiled_step`; one instance per simulation (the ctypes buffers are its own, so one instance is not
    for concurrent threads).
    """

    def __init__(self, function: ca.Function, library: Path | None, drive: np.ndarray | None = None):
        self.function, self.library = function, library
        self.backend = "c" if library is not None else "casadi"
        self.parametric = drive is not None
        self._x, self._tau = np.zeros(8), np.zeros(4)
        self._d = np.zeros(N_DRIVE) if drive is None else np.array(drive, dtype=float)
        self._xn, self._joint = np.zeros(8), np.zeros(8)
        if library is not None:
            self._lib = ctypes.CDLL(str(library))
            fn = getattr(self._lib, C_ENTRY)
            dp = ctypes.POINTER(ctypes.c_double)
            fn.restype = ctypes.c_int
            fn.argtypes = [dp, dp, ctypes.c_double, dp, dp, dp]
            self._fn = fn
            self._ptrs = [a.ctypes.data_as(dp) for a in (self._x, self._tau, self._d, self._xn, self._joint)]

    def __call__(self, x, tau, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        if self.backend == "c":
            self._x[:] = x
            self._tau[:] = tau
            px, pt, pd, pxn, pj = self._ptrs
            rc = self._fn(px, pt, float(dt_s), pd, pxn, pj)
            xn, joint = self._xn, self._joint
        else:
            args = [np.asarray(x, dtype=float), np.asarray(tau, dtype=float), float(dt_s)]
            xn_dm, j_dm = self.function(*args, *([self._d] if self.parametric else []))
            xn, joint = np.asarray(xn_dm).ravel(), np.asarray(j_dm).ravel()
            rc = 0 if (np.all(np.isfinite(xn)) and np.all(np.isfinite(joint))) else 2
        if rc != 0:
            raise SimulationError(f"reduced dynamics step: non-finite state from x = {np.asarray(x).tolist()}, "
                                  f"tau = {np.asarray(tau).tolist()} N m (unreachable pose or singular mass matrix)")
        return xn, joint


#: In-process memo of the parametric steps' (function, library): key -> (casadi.Function, Path | None).
_PARAMETRIC_MEMO: dict = {}


def compiled_step(m: ReducedModel, substeps: int, *, backend: str = "auto", formulation: str = "algebraic",
                  folder: str | os.PathLike | None = None, parametric: bool | None = None) -> ReducedStep:
    """The fast path of one control period (:class:`ReducedStep`).

    ``backend``: ``"auto"`` (generated C; the ``casadi.Function`` with one warning line when no C compiler
    is found), ``"c"`` (C or raise :class:`CodegenError`) or ``"casadi"``. ``folder``: the cache
    (default :func:`cache_dir`); a library is compiled once per source (SHA-256 key) and reused.
    ``parametric`` (default: when the sign smoothing eps > 0, as in every plant): the drive is a runtime
    input (:func:`step_function`), so models that differ in their drive only (friction, rotor inertia,
    damping, ripple, first-moment term: what a diagnosis replay changes) share one library; the function
    is also kept in memory for the process. With eps = 0 (exact sign) the drive is baked in.
    """
    if backend not in ("auto", "c", "casadi"):
        raise ArgumentError(f"unknown backend {backend!r}; use 'auto', 'c' or 'casadi'")
    if parametric is None:
        parametric = m.drive.smoothing_rad_s > 0
    elif parametric and not m.drive.smoothing_rad_s > 0:
        raise ArgumentError("a parametric step needs a sign smoothing eps > 0 (tanh(q'/eps)); eps = 0 is baked only")
    drive = drive_vector(m.drive) if parametric else None
    key = None
    if parametric:
        key = (repr(sorted(m.params.to_dict().items())), m.forearm, int(substeps), formulation, backend,
               None if folder is None else str(folder), os.environ.get("CC", ""))
        if key in _PARAMETRIC_MEMO:
            f, lib = _PARAMETRIC_MEMO[key]
            return ReducedStep(f, lib, drive)
    f = step_function(m, substeps, formulation=formulation, parametric=parametric)
    lib = None
    if backend != "casadi":
        try:
            codegen.compiler()
        except CodegenError as exc:
            if backend == "c":
                raise
            warnings.warn(f"veloce_pin reduced dynamics: {exc}; using the CasADi Function (slower)", RuntimeWarning,
                          stacklevel=2)
        else:
            src = step_source(m, substeps, formulation=formulation, function=f, parametric=parametric)
            lib = _build_library(src, None if folder is None else Path(folder))
    if key is not None and (lib is not None or backend == "casadi"):
        _PARAMETRIC_MEMO[key] = (f, lib)
    return ReducedStep(f, lib, drive)


def benchmark_step(step: ReducedStep, x0, tau, dt_s: float, n_periods: int = 2000, repeats: int = 5,
                   reset_every: int = 50) -> dict:
    """Wall time per control period [us] of ``step`` (median over ``repeats`` runs of ``n_periods`` periods),
    plus the backend and the load average of the machine. The state is fed back, tau held, and the state
    is reset to ``x0`` every ``reset_every`` periods (an open-loop torque would drive the robot out of
    its workspace)."""
    x = np.array(x0, dtype=float)
    times = []
    for _ in range(int(repeats)):
        xk = x
        t0 = time.perf_counter()
        for k in range(int(n_periods)):
            if k % reset_every == 0:
                xk = x
            xk, _ = step(xk, tau, dt_s)
        times.append((time.perf_counter() - t0) / int(n_periods))
    return {"backend": step.backend, "us_per_period": 1e6 * float(np.median(times)),
            "us_per_period_min": 1e6 * float(np.min(times)), "n_periods": int(n_periods), "repeats": int(repeats),
            "load_average_1min": os.getloadavg()[0]}
