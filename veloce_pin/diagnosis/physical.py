"""Physically consistent refit of the selected effects: realisable link inertias, friction >= 0, gain > 0.

The least-squares fit of the selection (:mod:`veloce_pin.diagnosis.engine`) may return values no robot has: a
negative inertia, a negative friction coefficient, a torque gain 1 + g <= 0. Here the selected effects are refitted
jointly on the fit part under their physical constraints; a constrained value is reported, never silently kept.

Rigid-body parameters. Each link's standard parameters pi_i = [m, h = m c, I] (Pinocchio's ordering, inertia
about the joint frame origin, :mod:`veloce_pin.diagnosis.urdf_model`) are realisable iff its pseudo-inertia

    J_i = [[Sigma, h], [h^T, m]],   Sigma = 1/2 tr(I) 1_3 - I   [kg, kg m, kg m^2]

is positive definite (Wensing, Kim, Slotine 2017). The exact parametrisation of Rucker & Wensing (2022) is used:
J_i = U U^T with U upper triangular with a positive diagonal, U_kk = exp(phi_kk), U_kl = phi_kl (k < l): 10 free
numbers phi_i per link, one-to-one with the positive-definite J_i (log-Cholesky).

Objective (scaled, per fit sample). With the selected columns A, per-joint weights w_j [1/(N m)^2] (the
selection's), x = [delta_beta = B (pi(phi) - pi_URDF), e] (B the base-parameter matrix,
:class:`veloce_pin.dynamics.base_params.BaseParameters`; e the other effects' parameters),

    f = sum_j w_j ||r_j - A_j x||^2 / N_fit + lambda ||Q_r^T u||^2 + MU_NULL ||Q_n^T u||^2,
    u = (pi - pi_URDF) / s,

with s a per-parameter scale (:func:`parameter_scale`), Q_r an orthonormal basis of the directions the data
identify (the row space of B diag(s)) and Q_n of the others (its null space). The first term is the data
(computed from the Gram matrices, no sample is revisited); the second regularises toward the URDF along the
identified directions with the weight lambda chosen by validation; the third keeps the non-identifiable
directions at the URDF (:data:`MU_NULL`). Bounds: each effect's ``bounds()``
(:mod:`veloce_pin.diagnosis.effects`). Solved by :func:`scipy.optimize.least_squares` (trust region reflective,
bounds on e, phi free).

Validation (choice of lambda). For each lambda of :data:`LAMBDA_GRID` the refit is scored by the weighted sum of
squares sum_j w_j ||r_j - A_j x||^2 on the validation samples: the validation logs when given, else the held-out
part of the fitted log; the lambda with the lowest score is kept.

Active constraints. A bound of an effect's parameter is active when the solver ends on it; a link's
positive-definiteness is active when the same problem solved WITHOUT the constraints (linear least squares) gives a
pseudo-inertia with an eigenvalue <= 0 (or when the URDF's own is not positive definite).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from scipy.optimize import least_squares

from veloce_pin.exceptions import ConvergenceError

#: Regularisation weights lambda [-] tried (per fit sample, on scaled parameter deviations u; module doc).
#: ASSUMPTION: a geometric grid from "no regularisation" to a weight at which a 100 % change of a parameter costs
#: as much as the residual of every fit sample; validation picks one.
LAMBDA_GRID = (0.0, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0)
#: Weight [-] keeping the non-identifiable parameter directions at the URDF's values. ASSUMPTION: 1e3 times the
#: largest lambda, so those directions move only as far as positive definiteness forces them.
MU_NULL = 1e3
#: Length scale [m] of a link in the parameter scale (first moments m L, inertias m L^2). ASSUMPTION: 0.1 m, the
#: order of a robot link's centre-of-mass offset and radius of gyration.
LINK_LENGTH_SCALE_M = 0.1
#: Mass floor [kg] of the parameter scale (a link the URDF gives a zero or tiny mass). ASSUMPTION.
LINK_MASS_FLOOR_KG = 0.1


# ----------------------------------------------------------------------------------------------------------------
# Pseudo-inertia and the log-Cholesky parametrisation
# ----------------------------------------------------------------------------------------------------------------
def pseudo_inertia(pi10: np.ndarray) -> np.ndarray:
    """(4, 4) pseudo-inertia J [kg, kg m, kg m^2] of pi = [m, mc_x, mc_y, mc_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]."""
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = np.asarray(pi10, dtype=float)
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    J = np.empty((4, 4))
    J[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    J[:3, 3] = J[3, :3] = (hx, hy, hz)
    J[3, 3] = m
    return J


def from_pseudo_inertia(J: np.ndarray) -> np.ndarray:
    """Inverse of :func:`pseudo_inertia`: I = tr(Sigma) 1_3 - Sigma (tr Sigma = 1/2 tr I)."""
    S = J[:3, :3]
    inertia = np.trace(S) * np.eye(3) - S
    return np.array([J[3, 3], J[0, 3], J[1, 3], J[2, 3], inertia[0, 0], inertia[0, 1], inertia[1, 1],
                     inertia[0, 2], inertia[1, 2], inertia[2, 2]])


_TRIU = np.triu_indices(4, 1)


def pi_from_log_cholesky(phi10: np.ndarray) -> np.ndarray:
    """Standard parameters of J = U U^T, U upper triangular, U_kk = exp(phi[k]) (k < 4), off-diagonal phi[4:]."""
    U = np.zeros((4, 4))
    U[np.arange(4), np.arange(4)] = np.exp(phi10[:4])
    U[_TRIU] = phi10[4:]
    return from_pseudo_inertia(U @ U.T)


def log_cholesky_from_pi(pi10: np.ndarray) -> np.ndarray:
    """Inverse of :func:`pi_from_log_cholesky` (J must be positive definite): U = P chol(P J P) P, P the
    exchange matrix (reversing the order turns the lower Cholesky factor into the upper one)."""
    P = np.eye(4)[::-1]
    U = P @ np.linalg.cholesky(P @ pseudo_inertia(pi10) @ P) @ P
    return np.concatenate([np.log(np.diag(U)), U[_TRIU]])


def nearest_realisable(pi10: np.ndarray, rel_eig: float = 1e-6) -> np.ndarray:
    """pi with its pseudo-inertia's eigenvalues raised to at least ``rel_eig`` times the largest (a URDF link that
    is not realisable is moved to the nearest realisable one before the refit)."""
    J = pseudo_inertia(pi10)
    ev, V = np.linalg.eigh(J)
    floor = rel_eig * max(float(ev[-1]), 1e-12)
    if ev[0] > floor:
        return np.asarray(pi10, dtype=float)
    return from_pseudo_inertia((V * np.maximum(ev, floor)) @ V.T)


def parameter_scale(pi: np.ndarray) -> np.ndarray:
    """(10 nb,) scale s of the standard parameters: per link [M, M L x3, M L^2 x6], M = max(m, LINK_MASS_FLOOR_KG),
    L = LINK_LENGTH_SCALE_M."""
    out = np.empty_like(np.asarray(pi, dtype=float))
    L = LINK_LENGTH_SCALE_M
    for i in range(out.size // 10):
        M = max(float(pi[10 * i]), LINK_MASS_FLOOR_KG)
        out[10 * i:10 * i + 10] = [M] + [M * L] * 3 + [M * L * L] * 6
    return out


# ----------------------------------------------------------------------------------------------------------------
# The refit
# ----------------------------------------------------------------------------------------------------------------
@dataclass
class PhysicalFit:
    """Result of :func:`physical_refit`."""

    theta: list[np.ndarray]  # per selected candidate, the constrained parameters
    active_constraints: list[dict]  # {effect, joint, parameter, bound}
    lambda_chosen: float
    scores: dict  # lambda -> validation weighted sum of squares / samples
    validation: str  # what the weight was chosen on
    standard_parameters: np.ndarray | None = None  # (10 nb,) refitted link parameters (None: not selected)
    notes: list[str] = field(default_factory=list)

    def lines(self) -> list[str]:
        """One text line per active constraint."""
        return [f"active constraint: {c['effect']}" + (f" joint {c['joint']}" if c["joint"] is not None else "")
                + f" {c['parameter']} {c['bound']}" for c in self.active_constraints]

    def to_json(self) -> dict:
        return {"active_constraints": list(self.active_constraints),
                "physical_refit": {"lambda": self.lambda_chosen, "validation": self.validation,
                                   "validation_score_by_lambda": {f"{k:g}": v for k, v in self.scores.items()},
                                   "notes": list(self.notes),
                                   "meaning": "selected effects refitted jointly with friction, Stribeck, actuator "
                                              "inertia >= 0, 1 + g >= MIN_TORQUE_GAIN and every link's "
                                              "pseudo-inertia positive definite (log-Cholesky), regularised toward "
                                              "the URDF along the identified directions with the weight of best "
                                              "validation score"}}


def _weighted(design, part: str, cols: np.ndarray, w: np.ndarray):
    G, b, rr, cnt = design.parts[part]
    return (np.einsum("j,jab->ab", w, G[:, cols][:, :, cols]), w @ b[:, cols], float(w @ rr), float(np.sum(cnt)))


def physical_refit(design, selected: Sequence, theta_ls: Sequence[np.ndarray], weights: np.ndarray,
                   model=None, validation_designs: Sequence = (), lambdas: Sequence[float] = LAMBDA_GRID
                   ) -> PhysicalFit:
    """Refit the ``selected`` candidates of ``design`` (the engine's) under their physical constraints (module doc).

    ``theta_ls``: their least-squares parameters (the start of the bounded effects); ``weights`` (n,) the per-joint
    weights [1/(N m)^2]; ``model``: the :class:`~veloce_pin.diagnosis.urdf_model.UrdfModel` whose
    ``rigid_body_parameters`` may be among ``selected``; ``validation_designs``: designs of validation logs built
    with the same effects (their "held" part scores lambda), else the held-out part of ``design`` does."""
    selected = list(selected)
    w = np.asarray(weights, dtype=float)
    cols = np.concatenate([c.cols for c in selected]) if selected else np.zeros(0, int)
    rb = [k for k, c in enumerate(selected) if c.effect.name == "rigid_body_parameters" and model is not None]
    G, b, _, Nfit = _weighted(design, "fit", cols, w)
    d = np.sqrt(np.clip(np.diag(G), 1e-300, None))
    Gs = G / np.outer(d, d)
    Lc = np.linalg.cholesky(Gs + 1e-10 * np.eye(cols.size))
    z = np.linalg.solve(Lc, b / d)
    sqN = np.sqrt(max(Nfit, 1.0))
    pos = np.cumsum([0] + [c.cols.size for c in selected])
    # bounded effects: every parameter but the rigid body's
    eff_slots = [k for k in range(len(selected)) if k not in rb]
    e_idx = np.concatenate([np.arange(pos[k], pos[k + 1]) for k in eff_slots]) if eff_slots else np.zeros(0, int)
    lo = np.concatenate([selected[k].effect.bounds() for k in eff_slots]) if eff_slots else np.zeros(0)
    e0 = np.concatenate([theta_ls[k] for k in eff_slots]) if eff_slots else np.zeros(0)
    notes, active = [], []
    if rb:
        k_rb = rb[0]
        bp = model.base_parameters()
        B = bp.beta_matrix
        pi0 = model.standard_parameters()
        n_links = pi0.size // 10
        pi_start = pi0.copy()
        for i in range(n_links):
            pi_start[10 * i:10 * i + 10] = nearest_realisable(pi0[10 * i:10 * i + 10])
            if not np.allclose(pi_start[10 * i:10 * i + 10], pi0[10 * i:10 * i + 10]):
                notes.append(f"URDF link of joint {model.joint_names[i]}: pseudo-inertia not positive definite, "
                             f"moved to the nearest realisable one")
                active.append({"effect": "rigid_body_parameters", "joint": i + 1, "parameter": "pseudo_inertia",
                               "bound": "> 0 (URDF value not realisable)"})
        s = parameter_scale(pi0)
        Usv, sv, Vt = np.linalg.svd(B * s, full_matrices=True)
        rank = int(np.sum(sv > 1e-10 * sv[0]))
        Qr, Qn = Vt[:rank].T, Vt[rank:].T
        phi0 = np.concatenate([log_cholesky_from_pi(pi_start[10 * i:10 * i + 10]) for i in range(n_links)])
        rb_idx = np.arange(pos[k_rb], pos[k_rb + 1])
    else:
        n_links, phi0, rb_idx = 0, np.zeros(0), np.zeros(0, int)
    n_phi = phi0.size

    def unpack(v):
        x = np.zeros(cols.size)
        if n_phi:
            pi = np.concatenate([pi_from_log_cholesky(v[10 * i:10 * i + 10]) for i in range(n_links)])
            x[rb_idx] = B @ (pi - pi0)
        else:
            pi = None
        x[e_idx] = v[n_phi:]
        return x, pi

    def dpi_dphi(v):
        Jp = np.zeros((10 * n_links, n_phi))
        for i in range(n_links):
            p = v[10 * i:10 * i + 10]
            for a in range(10):
                h = 1e-6 * max(1.0, abs(p[a]))
                pp, pm = p.copy(), p.copy()
                pp[a] += h
                pm[a] -= h
                Jp[10 * i:10 * i + 10, 10 * i + a] = (pi_from_log_cholesky(pp) - pi_from_log_cholesky(pm)) / (2 * h)
        return Jp

    def solve(lam):
        def fun(v):
            x, pi = unpack(v)
            parts = [(Lc.T @ (d * x) - z) / sqN]
            if n_phi:
                u = (pi - pi0) / s
                parts += [np.sqrt(lam) * (Qr.T @ u), np.sqrt(MU_NULL) * (Qn.T @ u)]
            return np.concatenate(parts)

        def jac(v):
            A = (Lc.T * d) / sqN  # d r1 / d x
            Jv = np.zeros((A.shape[0], n_phi + e_idx.size))
            Jv[:, n_phi:] = A[:, e_idx]
            if not n_phi:
                return Jv
            Jp = dpi_dphi(v)
            Jv[:, :n_phi] = A[:, rb_idx] @ (B @ Jp)
            Ju = Jp / s[:, None]
            Jr = np.zeros((Qr.shape[1] + Qn.shape[1], Jv.shape[1]))
            Jr[:Qr.shape[1], :n_phi] = np.sqrt(lam) * (Qr.T @ Ju)
            Jr[Qr.shape[1]:, :n_phi] = np.sqrt(MU_NULL) * (Qn.T @ Ju)
            return np.vstack([Jv, Jr])

        v0 = np.concatenate([phi0, np.maximum(e0, lo)])
        bl = np.concatenate([np.full(n_phi, -np.inf), lo])
        # a start strictly inside the bounds (trf needs it)
        v0[n_phi:] = np.where(np.isfinite(bl[n_phi:]), np.maximum(v0[n_phi:], bl[n_phi:] + 1e-9), v0[n_phi:])
        res = least_squares(fun, v0, jac=jac, bounds=(bl, np.full(bl.size, np.inf)), method="trf", x_scale="jac",
                            xtol=1e-12, ftol=1e-12, gtol=1e-10, max_nfev=500)
        if res.status < 0:
            raise ConvergenceError(f"physically consistent refit did not converge: {res.message}")
        return res

    def score(x):
        out, n_tot = 0.0, 0.0
        for des in (validation_designs or (design,)):
            Gv, bv, rrv, Nv = _weighted(des, "held", cols, w)
            out += rrv - 2 * bv @ x + x @ Gv @ x
            n_tot += Nv
        return float(out / max(n_tot, 1.0))

    scores, best = {}, None
    grid = list(lambdas) if n_phi else [0.0]
    for lam in grid:
        res = solve(lam)
        x, pi = unpack(res.x)
        scores[float(lam)] = score(x)
        if best is None or scores[float(lam)] < best[0]:
            best = (scores[float(lam)], float(lam), res, x, pi)
    _, lam, res, x, pi = best
    # active bounds of the effects
    for slot, k in enumerate(e_idx):
        if res.active_mask[n_phi + slot] != 0 or x[k] <= lo[slot] + 1e-9 * max(1.0, abs(lo[slot])):
            owner = int(np.searchsorted(pos, k, side="right") - 1)
            c = selected[owner]
            a = k - pos[owner]
            bound = lo[slot]
            txt = f">= {bound:g}" if c.effect.name != "torque_gain" else f"1 + g >= {1 + bound:g}"
            active.append({"effect": c.effect.name, "joint": c.joints[0] + 1 if len(c.joints) == 1 else None,
                           "parameter": c.effect.param_names[a], "bound": txt})
    if n_phi:
        # positive definiteness: active where the unconstrained problem (same lambda, linear) is not realisable
        pi_unc = _unconstrained_pi(Lc, z, d, sqN, B, pi0, s, Qr, Qn, lam, rb_idx, e_idx, cols.size)
        for i in range(n_links):
            ev = np.linalg.eigvalsh(pseudo_inertia(pi_unc[10 * i:10 * i + 10]))
            if ev[0] <= 0 and not any(c["joint"] == i + 1 and c["parameter"] == "pseudo_inertia" for c in active):
                active.append({"effect": "rigid_body_parameters", "joint": i + 1, "parameter": "pseudo_inertia",
                               "bound": f"> 0 (link of joint {model.joint_names[i]}; unconstrained fit: min "
                                        f"eigenvalue {ev[0]:.3g})"})
    theta = [x[pos[k]:pos[k + 1]].copy() for k in range(len(selected))]
    where = "the validation log(s)" if validation_designs else "the held-out part of the fitted log"
    return PhysicalFit(theta, active, lam, scores, where, pi, notes)


def _unconstrained_pi(Lc, z, d, sqN, B, pi0, s, Qr, Qn, lam, rb_idx, e_idx, n_cols):
    """pi of the same objective without bounds or positive definiteness (linear least squares in u, e)."""
    A = (Lc.T * d) / sqN
    n_pi, n_e = pi0.size, e_idx.size
    top = np.hstack([A[:, rb_idx] @ (B * s), A[:, e_idx]])
    reg = np.vstack([np.hstack([np.sqrt(lam) * Qr.T, np.zeros((Qr.shape[1], n_e))]),
                     np.hstack([np.sqrt(MU_NULL) * Qn.T, np.zeros((Qn.shape[1], n_e))])])
    rhs = np.concatenate([z / sqN, np.zeros(n_pi)])
    sol = np.linalg.lstsq(np.vstack([top, reg]), rhs, rcond=None)[0]
    return pi0 + s * sol[:n_pi]


__all__ = ["PhysicalFit", "physical_refit", "pseudo_inertia", "from_pseudo_inertia", "pi_from_log_cholesky",
           "log_cholesky_from_pi", "nearest_realisable", "parameter_scale", "LAMBDA_GRID", "MU_NULL",
           "LINK_LENGTH_SCALE_M", "LINK_MASS_FLOOR_KG"]
