"""Exciting trajectory design for the full dynamic identification of Gamma^2 (eq. (11)).

Trajectory (Swevers-type finite Fourier series, one per Cartesian coordinate c = x, y, z, alpha)::

    X_c(t) = X_home,c + sum_{k=1..H} a_ck sin(k w t) + b_ck (cos(k w t) - 1),   w = 2 pi / T

with T the duration. X(0) = X(T) = home by construction (period T); the start and the end at
rest (X' = X'' = 0 at t = 0, hence at t = T) are the two linear constraints per coordinate
sum_k k a_ck = 0 and sum_k k^2 b_ck = 0, removed exactly by writing (a_c, b_c) = N z_c with N
an orthonormal basis of their null space (2H - 2 free coefficients z_c per coordinate, in m or rad).

Objective (D-optimality, scale free): maximise

    log det(W^T W) - sum_c log |w_c|^2  =  log det(D^-1 W^T W D^-1),   D = diag(|w_c|)

where W is the BASE regressor (:func:`veloce_pin.dynamics.regressors.base_parameters`, 23 columns)
stacked over a time grid and w_c its columns. Column scaling by the column norms makes the
criterion independent of the parameters' units (and of nominal values); by Hadamard's
inequality it is <= 0, with equality iff the scaled columns are orthogonal (condition number 1).
The reported figure is the 2-norm condition number of the same column-scaled W
(:func:`regressor_condition_number`), for the optimised trajectory and for the paper's reference path.

Constraints on the grid (all from the model's own functions): reachability with margin
(reach_i = 1 - K_i^2 / rho_i^2 >= ``reach_margin``, the IK's acos argument), the Frobenius
condition number ||J_h||_F ||J_h^-1||_F <= ``cond_max`` of J_m with alpha as screw height (an upper
bound of :func:`veloce_pin.robot.kinematics.condition_number`, smooth), a box around the home pose,
joint speed |q'| <= 550 rpm (``actuator.max_speed_rpm``) and |Gamma^2| <= ``torque_fraction`` x 127 N m
(``actuator.peak_torque_Nm``; Gamma^2 of the nominal model, with headroom for the feedback).
The solver is scipy's SLSQP with exact gradients: the regressor and the constraint functions and
their Jacobians w.r.t. (X, X', X'') are CasADi SX functions mapped over the grid; X is linear in z.
After the solve every constraint is re-checked on the fine (control-period) grid and reported.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.linalg
import scipy.optimize

from veloce_pin.dynamics.regressors import base_parameters, regressor_function
from veloce_pin.dynamics.symbolic import (
    coefficients_from_params,
    evaluate,
    gamma_terms,
    inv4,
    kinematic_expressions,
    reach_expression,
)
from veloce_pin.exceptions import ArgumentError, ConvergenceError
from veloce_pin.identification.settings import EXCITATION_DURATION_S as DEFAULT_DURATION_S
from veloce_pin.identification.settings import EXCITATION_MAX_FREQUENCY_HZ as DEFAULT_MAX_FREQUENCY_HZ
from veloce_pin.identification.settings import EXCITATION_MAX_ITER
from veloce_pin.params import VeloceParams, default_params
from veloce_pin.robot import kinematics as K
from veloce_pin.sim.trajectories import Trajectory, reference_trajectory

__all__ = ["DEFAULT_DURATION_S", "DEFAULT_MAX_FREQUENCY_HZ", "DEFAULT_BOX", "CONSTRAINT_NAMES", "FourierSeries",
           "basis", "rest_null_space", "regressor_condition_number", "scaled_condition_number", "ExcitationResult",
           "design_exciting_trajectory"]

DEFAULT_BOX = (0.10, 0.10, 0.10, 1.0)  # |X - home| [m, m, m, rad]
#: fewest samples of the optimisation grid per period of the highest harmonic [-]. ASSUMPTION: 4 (twice Nyquist:
#: a constraint peak between two samples is missed by at most 1 - cos(45 deg) = 29 % of its harmonic's
#: amplitude); a coarser grid leaves the motion between its samples unconstrained
GRID_SAMPLES_PER_PERIOD = 4
#: most harmonics of an exciting trajectory [-]. ASSUMPTION: 100 (e.g. 1.5 Hz over 67 s); the optimisation's cost
#: grows with the square of the coefficient count (4 x 2H), and its null space of the rest conditions is a dense
#: 2H x 2H factorisation
MAX_HARMONICS = 100


@dataclass(frozen=True)
class FourierSeries:
    """The parametrised trajectory (module doc): duration T [s], H harmonics, home pose, and the
    coefficients a (4, H), b (4, H) [m or rad]."""

    duration_s: float
    home: np.ndarray
    a: np.ndarray
    b: np.ndarray

    @property
    def n_harmonics(self) -> int:
        return self.a.shape[1]

    def sample(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(X, X', X'') at the times ``t_s`` [s], each (N, 4)."""
        P, Pd, Pdd = basis(self.duration_s, self.n_harmonics, t_s)
        c = np.concatenate([self.a, self.b], axis=1).T  # (2H, 4)
        return self.home + P @ c, Pd @ c, Pdd @ c

    def trajectory(self, dt_s: float = 0.001, meta: dict | None = None) -> Trajectory:
        n = int(round(self.duration_s / dt_s)) + 1
        t = np.arange(n) * dt_s
        X, Xd, Xdd = self.sample(t)
        m = {"kind": "exciting Fourier series", "duration_s": self.duration_s, "n_harmonics": self.n_harmonics,
             "home": self.home.tolist(), "a": self.a.tolist(), "b": self.b.tolist(), "dt_s": dt_s}
        m.update(meta or {})
        return Trajectory(t, X, Xd, Xdd, meta=m)


def basis(duration_s: float, n_harmonics: int, t_s: np.ndarray):
    """Basis (N, 2H) of the series and its 1st / 2nd time derivatives: columns sin(k w t), cos(k w t) - 1."""
    t = np.asarray(t_s, dtype=float)[:, None]
    k = np.arange(1, n_harmonics + 1)[None, :]
    w = 2 * np.pi / duration_s
    s, c = np.sin(k * w * t), np.cos(k * w * t)
    P = np.hstack([s, c - 1.0])
    Pd = np.hstack([k * w * c, -k * w * s])
    Pdd = np.hstack([-(k * w) ** 2 * s, -(k * w) ** 2 * c])
    return P, Pd, Pdd


def rest_null_space(n_harmonics: int) -> np.ndarray:
    """Orthonormal basis N (2H, 2H - 2) of {(a, b): sum k a_k = 0, sum k^2 b_k = 0} (rest at both ends)."""
    k = np.arange(1, n_harmonics + 1, dtype=float)
    C = np.zeros((2, 2 * n_harmonics))
    C[0, :n_harmonics] = k
    C[1, n_harmonics:] = k ** 2
    return scipy.linalg.null_space(C)


# ---------------------------------------------------------------------------------------------
# CasADi per-sample functions: base regressor and constraints, with Jacobians w.r.t. (X, X', X'')
# ---------------------------------------------------------------------------------------------
def _base_regressor_jacobian_function(p: VeloceParams, independent) -> ca.Function:
    X, Xd, Xdd = ca.SX.sym("X", 4), ca.SX.sym("Xd", 4), ca.SX.sym("Xdd", 4)
    Y, _ = regressor_function(p)(X, Xd, Xdd)
    Yb = ca.reshape(Y[:, list(independent)], -1, 1)  # column-major (4 * nb)
    z = ca.vertcat(X, Xd, Xdd)
    return ca.Function("Yb_jac", [X, Xd, Xdd], [Yb, ca.jacobian(Yb, z)], {"cse": True})


def _constraint_function(p: VeloceParams, box, reach_margin, cond_max, torque_fraction) -> ca.Function:
    """g(X, X', X'') >= 0 (17 entries): reach (4), speed (4), torque (4), cond (1), box (4)."""
    X, Xd, Xdd = ca.SX.sym("X", 4), ca.SX.sym("Xd", 4), ca.SX.sym("Xdd", 4)
    kin = kinematic_expressions(p, X, Xd, Xdd, formulation="algebraic", with_q=False)
    tau = gamma_terms(p, kin, Xdd, coefficients_from_params(p))["gamma2"]
    vmax = p.actuator.max_speed_rpm * 2 * np.pi / 60.0  # rad/s
    tmax = torque_fraction * p.actuator.peak_torque_Nm
    Jh = ca.horzcat(kin.Jm[:, :3], kin.Jm[:, 3] / p.screw_k_m_rad)
    kf2 = ca.sumsqr(Jh) * ca.sumsqr(inv4(Jh))
    home = K.home_pose(p)
    g = ca.vertcat(reach_expression(kin) - reach_margin,
                   1 - (ca.vertcat(*kin.qd) / vmax) ** 2,
                   1 - (tau / tmax) ** 2,
                   1 - kf2 / cond_max ** 2,
                   1 - ((X - home) / ca.DM(list(box))) ** 2)
    z = ca.vertcat(X, Xd, Xdd)
    return ca.Function("g_jac", [X, Xd, Xdd], [g, ca.jacobian(g, z)], {"cse": True})


CONSTRAINT_NAMES = ([f"reach margin chain {i}" for i in range(1, 5)] + [f"speed joint {i}" for i in range(1, 5)]
                    + [f"torque joint {i}" for i in range(1, 5)] + ["cond(J_m)"] + [f"box {c}" for c in "xyza"])


def _map_eval(f: ca.Function, X, Xd, Xdd):
    fm = f.map(X.shape[0])
    outs = fm(X.T, Xd.T, Xdd.T)
    return [np.array(o) for o in outs]


def regressor_condition_number(p: VeloceParams, traj: Trajectory, step: int = 10, base=None) -> float:
    """2-norm condition number of the column-norm-scaled BASE regressor stacked over every
    ``step``-th sample of ``traj`` (the same figure the excitation optimises)."""
    base = base_parameters(p) if base is None else base
    sl = slice(0, None, step)
    Y, _ = evaluate(regressor_function(p), traj.X[sl], traj.Xd[sl], traj.Xdd[sl])
    W = base.base_regressor(Y).reshape(-1, base.rank)
    return scaled_condition_number(W)


def scaled_condition_number(W: np.ndarray) -> float:
    """cond(W D^-1), D = column norms (inf if a column is zero)."""
    n = np.linalg.norm(W, axis=0)
    if np.any(n == 0):
        return math.inf
    return float(np.linalg.cond(W / n))


@dataclass
class ExcitationResult:
    """Outcome of :func:`design_exciting_trajectory` (units in the names)."""

    series: FourierSeries
    trajectory: Trajectory
    condition_number: float            # optimised trajectory, fine grid (every 10 ms)
    initial_condition_number: float
    reference_condition_number: float  # paper's reference path (scenario 1), same definition
    log_det_criterion: float
    max_joint_speed_rad_s: float
    max_torque_Nm: float
    max_jm_condition_number: float     # kinematics.condition_number on the fine grid
    min_reach_margin: float
    solver: dict = field(default_factory=dict)
    runtime_s: float = 0.0

    def to_dict(self) -> dict:
        return {"condition_number": self.condition_number, "initial_condition_number": self.initial_condition_number,
                "reference_path_condition_number": self.reference_condition_number,
                "log_det_criterion": self.log_det_criterion, "max_joint_speed_rad_s": self.max_joint_speed_rad_s,
                "max_joint_speed_rpm": self.max_joint_speed_rad_s * 60 / (2 * np.pi),
                "max_torque_Nm": self.max_torque_Nm, "max_jm_condition_number": self.max_jm_condition_number,
                "min_reach_margin": self.min_reach_margin, "duration_s": self.series.duration_s,
                "n_harmonics": self.series.n_harmonics, "solver": self.solver, "runtime_s": self.runtime_s,
                "scaling": "columns of the stacked base regressor scaled to unit norm"}


def design_exciting_trajectory(p: VeloceParams | None = None, duration_s: float = DEFAULT_DURATION_S, *,
                               max_frequency_hz: float = DEFAULT_MAX_FREQUENCY_HZ, n_grid: int | None = None,
                               box=DEFAULT_BOX, reach_margin: float = 0.05, cond_max: float = 20.0,
                               torque_fraction: float = 0.5, seed: int = 0, max_iter: int = EXCITATION_MAX_ITER,
                               dt_s: float | None = None, objective=None,
                               objective_name: str = "") -> ExcitationResult:
    """Optimise the Fourier coefficients (module doc) for a well-conditioned base regressor, or for
    another criterion.

    ``objective``: None (default) = the D-optimal criterion of the module doc with its exact gradient
    (the full identification of eq. (11), ``veloce-pin excite``); or a callable ``f(X, X', X'') -> float``
    [-] of the motion on the optimisation grid (each (n_grid, 4)) to MINIMISE under the same constraints
    and parametrisation, its gradient taken by forward differences in the Fourier coefficients (step
    1e-6 m / rad: the coefficients are O(1e-2)), e.g. the distinguishability of two candidate effects'
    torque signatures (:mod:`veloce_pin.identification.separation`, ``veloce-pin excite --separate``);
    ``objective_name`` describes it in the result's metadata. Non-finite values (a step out of the
    workspace) are rejected like the default criterion's.

    ``duration_s`` T [s]; H = max(2, round(``max_frequency_hz`` T)) harmonics, at most
    :data:`MAX_HARMONICS`; ``n_grid`` samples of the objective / constraint grid (None: the larger of 150 and
    :data:`GRID_SAMPLES_PER_PERIOD` H; fewer than that is refused); ``seed`` of the random start (amplitudes
    ~1 cm / 0.05 rad).

    The random start draws the free Fourier coefficients z ~ N(0, (0.01 m)^2) per translation and
    N(0, (0.05 rad)^2) for alpha, not states with
    :func:`veloce_pin.robot.kinematics.random_reachable_states` (the package's state sampler): the
    optimisation variable is a whole trajectory (coefficients of a rest-to-rest Fourier series around the
    home pose), and a small random one is feasible and breaks the symmetry of z = 0 (home at rest).
    """
    t_start = time.perf_counter()
    p = default_params() if p is None else p
    if not duration_s > 0:
        raise ArgumentError(f"duration_s must be > 0 s, got {duration_s}")
    if not (math.isfinite(max_frequency_hz) and max_frequency_hz > 0):
        raise ArgumentError(f"max_frequency_hz must be a positive finite number [Hz], got {max_frequency_hz}")
    dt = p.control.period_s if dt_s is None else dt_s
    H = max(2, int(round(max_frequency_hz * duration_s)))
    if H > MAX_HARMONICS:
        raise ArgumentError(f"{H} harmonics (max frequency {max_frequency_hz:g} Hz x duration {duration_s:g} s): at "
                            f"most {MAX_HARMONICS}; lower the frequency or the duration")
    n_grid = max(150, GRID_SAMPLES_PER_PERIOD * H) if n_grid is None else n_grid
    if GRID_SAMPLES_PER_PERIOD * H > n_grid:
        raise ArgumentError(f"{H} harmonics (max frequency {max_frequency_hz:g} Hz x duration {duration_s:g} s) need "
                            f">= {GRID_SAMPLES_PER_PERIOD * H} samples of the optimisation grid, which has {n_grid}: "
                            f"between its samples the constraints would go unchecked; lower the frequency or the "
                            f"duration (f T <= {n_grid // GRID_SAMPLES_PER_PERIOD})")
    N = rest_null_space(H)  # (2H, m)
    m = N.shape[1]
    home = K.home_pose(p)
    base = base_parameters(p)
    tg = np.linspace(0.0, duration_s, n_grid + 2)[1:-1]  # the ends are at rest by construction
    P, Pd, Pdd = (B @ N for B in basis(duration_s, H, tg))  # (n, m)
    fY = _base_regressor_jacobian_function(p, base.independent)
    fg = _constraint_function(p, box, reach_margin, cond_max, torque_fraction)
    nb = base.rank
    ng = len(CONSTRAINT_NAMES)

    def motion(z):
        Z = z.reshape(4, m).T  # (m, 4): column c = coordinate c
        return home + P @ Z, Pd @ Z, Pdd @ Z

    def chain(jac, n_out):
        """jac (n_out, 12 n) from the map -> d out / d z (n, n_out, 4 m)."""
        J = jac.reshape(n_out, len(tg), 12).transpose(1, 0, 2)  # (n, n_out, 12)
        Jx, Jxd, Jxdd = J[..., 0:4], J[..., 4:8], J[..., 8:12]
        # d X_c / d z_(c, j) = P[i, j]
        out = (Jx[..., :, None] * P[:, None, None, :] + Jxd[..., :, None] * Pd[:, None, None, :]
               + Jxdd[..., :, None] * Pdd[:, None, None, :])  # (n, n_out, 4, m)
        return out.reshape(len(tg), n_out, 4 * m)

    cache = {}

    def evaluate_all(z):
        key = z.tobytes()
        if key not in cache:
            cache.clear()
            X, Xd, Xdd = motion(z)
            Yb, dYb = _map_eval(fY, X, Xd, Xdd)
            g, dg = _map_eval(fg, X, Xd, Xdd)
            cache[key] = (Yb, dYb, g, dg)
        return cache[key]

    def logdet_objective(z):
        Yb, dYb, _, _ = evaluate_all(z)
        W = Yb.T.reshape(len(tg), nb, 4).transpose(0, 2, 1).reshape(-1, nb)  # rows (sample, joint)
        A = W.T @ W
        cn2 = np.sum(W * W, axis=0)
        if not np.all(np.isfinite(W)):  # a trial step left the workspace (NaN from the IK): reject it
            return 1e3, np.zeros_like(z)
        sign, logdet = np.linalg.slogdet(A)
        if sign <= 0:
            return 1e3, np.zeros_like(z)
        f = -(logdet - np.sum(np.log(cn2))) / nb
        Gw = -(2 * W @ np.linalg.inv(A) - 2 * W / cn2) / nb  # d f / d W (rows sample-joint)
        # column-major Yb index = col * 4 + joint
        G = Gw.reshape(len(tg), 4, nb).transpose(0, 2, 1).reshape(len(tg), 4 * nb)
        D = chain(dYb, 4 * nb)  # (n, 4 nb, 4 m)
        grad = np.einsum("nr,nrz->z", G, D)
        return float(f), grad

    def custom_objective(z):
        f0 = float(objective(*motion(z)))
        if not np.isfinite(f0):
            return 1e3, np.zeros_like(z)
        grad = np.zeros_like(z)
        for i in range(z.size):
            zp = z.copy()
            zp[i] += 1e-6
            fi = float(objective(*motion(zp)))
            grad[i] = (fi - f0) / 1e-6 if np.isfinite(fi) else 0.0
        return f0, grad

    if objective is None:
        objective_fn = logdet_objective
    else:
        objective_fn = custom_objective
    iterates = []

    def cons(z):
        _, _, g, _ = evaluate_all(z)
        return g.T.ravel()

    def record(z):
        iterates.append(z.copy())

    def cons_jac(z):
        _, _, _, dg = evaluate_all(z)
        return chain(dg, ng).reshape(-1, 4 * m)

    rng = np.random.default_rng(seed)
    scale = np.repeat(np.array([0.01, 0.01, 0.01, 0.05]), m)
    z0 = rng.standard_normal(4 * m) * scale
    X0, Xd0, Xdd0 = motion(z0)
    c0 = _cond_on(p, base, X0, Xd0, Xdd0)
    if not cons(z0).min() >= 0:
        raise ConvergenceError("excitation: the random starting point is not feasible (lower the start amplitude)")
    res = scipy.optimize.minimize(objective_fn, z0, jac=True, method="SLSQP", callback=record,
                                  constraints=[{"type": "ineq", "fun": cons, "jac": cons_jac}],
                                  options={"maxiter": max_iter, "ftol": 1e-7})
    iterates.append(res.x.copy())
    # SQP iterates may violate the constraints (and between the grid points a constraint may be
    # violated even when the grid is feasible): each candidate is shrunk, z -> s z (z = 0 is the
    # home pose at rest, feasible), to the largest s in (0, 1] (bisection) feasible on a grid 4 x
    # denser than the optimisation grid, then re-checked on the fine control-period grid.
    t_chk = np.linspace(0.0, duration_s, 4 * n_grid + 1)
    t_fine = np.arange(int(round(duration_s / dt)) + 1) * dt
    Pc = [B @ N for B in basis(duration_s, H, t_chk)]
    Pf = [B @ N for B in basis(duration_s, H, t_fine)]

    def feasible(zz, B):
        Z = zz.reshape(4, m).T
        gf = _map_eval(fg, home + B[0] @ Z, B[1] @ Z, B[2] @ Z)[0]
        return bool(np.all(np.isfinite(gf)) and gf.min() >= 0.0)

    def repaired(zc):
        if feasible(zc, Pc):
            return 1.0
        lo, hi = 0.0, 1.0
        for _ in range(14):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if feasible(mid * zc, Pc) else (lo, mid)
        return lo

    cands = [z0] + iterates[-10:]
    scored = []
    for zc in cands:
        s = repaired(zc)
        scored.append((objective_fn(s * zc)[0] if objective is None else float(objective(*motion(s * zc))), s, zc))
    scored.sort(key=lambda r: r[0])
    for _, shrink, zc in scored:
        z = shrink * zc
        for _ in range(20):
            if feasible(z, Pf):
                break
            shrink *= 0.99
            z = shrink * zc
        else:
            continue
        break
    else:
        raise ConvergenceError("excitation: could not make the trajectory feasible on the fine grid")
    Z = z.reshape(4, m).T
    coef = N @ Z  # (2H, 4)
    series = FourierSeries(duration_s=float(duration_s), home=home, a=coef[:H].T.copy(), b=coef[H:].T.copy())
    runtime = time.perf_counter() - t_start
    traj = series.trajectory(dt, meta={"objective": objective_name if objective is not None else
                                       "max log det of the column-normalised base information matrix",
                                       "solver": "scipy SLSQP", "seed": seed})
    # re-check on the fine grid
    q, qd, _, _, _ = K.joint_motion(p, traj.X, traj.Xd, traj.Xdd)
    from veloce_pin.dynamics.models import gamma2
    tau = gamma2(p, traj.X, traj.Xd, traj.Xdd)
    fY_cheap = regressor_function(p)
    Yf, reach = evaluate(fY_cheap, traj.X[::10], traj.Xd[::10], traj.Xdd[::10])
    cond = scaled_condition_number(base.base_regressor(Yf).reshape(-1, nb))
    ref = reference_trajectory(p, 1)
    cref = regressor_condition_number(p, ref, 10, base)
    g_final = cons(z)
    solver = {"method": "scipy.optimize.minimize SLSQP", "success": bool(res.success), "message": str(res.message),
              "shrink_factor": float(shrink), "final_iterate_used": bool(np.array_equal(zc, res.x)),
              "n_iterations": int(res.nit), "n_variables": int(4 * m), "n_constraints": int(len(g_final)),
              "min_grid_constraint": float(g_final.min()),
              "active_constraint": CONSTRAINT_NAMES[int(np.argmin(g_final.reshape(len(tg), ng).min(axis=0)))],
              "grid_samples": int(len(tg)), "n_harmonics": H, "max_frequency_hz": H / duration_s,
              "box": list(box), "reach_margin": reach_margin, "cond_max_frobenius": cond_max,
              "torque_limit_Nm": torque_fraction * p.actuator.peak_torque_Nm,
              "speed_limit_rad_s": p.actuator.max_speed_rpm * 2 * np.pi / 60}
    log_det = -float(res.fun) * nb if objective is None else -logdet_objective(z)[0] * nb
    if objective is not None:
        solver["objective"] = objective_name
        solver["objective_value"] = float(objective(*motion(z)))
    return ExcitationResult(series=series, trajectory=traj, condition_number=cond, initial_condition_number=c0,
                            reference_condition_number=cref, log_det_criterion=log_det,
                            max_joint_speed_rad_s=float(np.max(np.abs(qd))), max_torque_Nm=float(np.max(np.abs(tau))),
                            max_jm_condition_number=float(np.max(K.condition_number(p, traj.X))),
                            min_reach_margin=float(np.min(reach)), solver=solver, runtime_s=runtime)


def _cond_on(p, base, X, Xd, Xdd) -> float:
    try:
        Y, _ = evaluate(regressor_function(p), X, Xd, Xdd)
    except Exception:  # unreachable start: no figure
        return math.inf
    return scaled_condition_number(base.base_regressor(Y).reshape(-1, base.rank))
