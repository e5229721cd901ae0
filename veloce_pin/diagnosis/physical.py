"""Physically consistent refit of the selected effects: realisable link inertias, friction >= 0, gain > 0.

The least-squares fit of the selection (:mod:`veloce_pin.diagnosis.selection`) may return values no robot has: a
negative inertia, a negative friction coefficient, a torque gain 1 + g <= 0. Here the selected effects are refitted
jointly on the fit part under their physical constraints; a constrained value is reported, never silently kept.

Rigid-body parameters. Each link's standard parameters pi_i = [m, h = m c, I] (Pinocchio's ordering, inertia
about the joint frame origin, :mod:`veloce_pin.diagnosis.urdf_model`) are realisable iff its pseudo-inertia

    J_i = [[Sigma, h], [h^T, m]],   Sigma = 1/2 tr(I) 1_3 - I   [kg, kg m, kg m^2]

is positive definite (Wensing, Kim, Slotine 2017), a linear matrix inequality in pi_i (J is linear in pi).

Objective (scaled, per fit sample). With the selected columns A, per-joint weights w_j [1/(N m)^2] (the
selection's), x = [delta_beta = B (pi - pi_URDF), e] (B the base-parameter matrix,
:class:`veloce_pin.dynamics.base_params.BaseParameters`; e the other effects' parameters),

    f = sum_j w_j ||r_j - A_j x||^2 / N_fit + lambda ||Q_r^T u||^2 + MU_NULL ||Q_n^T u||^2,
    u = (pi - pi_URDF) / s,

with s a per-parameter scale (:func:`parameter_scale`), Q_r an orthonormal basis of the directions the data
identify (the row space of B diag(s)) and Q_n of the others (its null space). The first term is the data
(computed from the Gram matrices, no sample is revisited); the second regularises toward the URDF along the
identified directions with the weight lambda chosen by validation; the third, with a small weight (:data:`MU_NULL`),
only makes the solution unique: the non-identifiable directions change no torque of any motion (they are the null
space of the base-parameter map, a property of the kinematic structure, not of the trajectory), so they move freely
as far as realisability needs and otherwise stay at the URDF. Bounds: each effect's ``bounds()``
(:mod:`veloce_pin.diagnosis.effects`). f is a convex quadratic and the constraints convex (LMIs and bounds): it is
solved exactly by a log-barrier interior point method, Newton steps on f - mu (sum_i log det J_i + sum_k
log(e_k - lo_k)) with mu decreased geometrically (:data:`BARRIER_MU0` to :data:`BARRIER_MU_MIN`), the
formulation of a conic solver without the dependency.

Validation (choice of lambda, the one-standard-error rule). For each lambda of :data:`LAMBDA_GRID` the refit is
scored by the weighted sum of squares S(lambda) = sum_j w_j ||r_j - A_j x||^2 / N_val of residuals it was not fitted
on:

* with validation logs (another motion of the robot), on their samples, x fitted on the whole fit part;
* else by leave-region-out cross-validation on the fit part. The fit samples are cut into :data:`LAMBDA_CV_REGIONS`
  regions of the configuration space (k-means on the joint positions, each joint scaled by its standard deviation
  over the fit part); for each region, x is fitted on the fit samples outside it that are more than
  :data:`LAMBDA_CV_GUARD_S` (at least the filter window) away in time from every sample inside it (the Gram matrices
  of the fit part minus those of the left-out samples), and scores the samples inside it. Every fit sample is scored
  once, by a fit that never saw that part of the configuration space. The held-out tail of a periodic excitation
  replays the fit part's motion, so it cannot tell a weight that fits this trajectory from one that fits the robot;
  a region the fit has not seen can. (The selection itself is scored on the tail pooled with these same folds by
  default, ``diagnose(score="pooled")``, :mod:`veloce_pin.diagnosis.selection`.)

The scored samples are cut into blocks of :data:`SCORE_BLOCK_S` (nearly independent, as the bootstrap blocks of
:mod:`veloce_pin.diagnosis.stability`); with d_b the per-block difference of the sums of squares between lambda and
the best-scoring lambda*, the standard error of S(lambda) - S(lambda*) is sqrt(B var(d_b)) / N_val (B blocks).
The LARGEST lambda whose score is within one standard error of the best is kept (Hastie, Tibshirani, Friedman,
Elements of Statistical Learning, sec. 7.10): among the weights the validation data cannot tell apart, the one
closest to the URDF. The final x is fitted on the whole fit part with that lambda.

Active constraints. A bound of an effect's parameter is active when the solver ends on it (the value is then set on
the bound) or when the unconstrained solution violates it; a link's positive definiteness is active when its smallest
eigenvalue ends at the boundary or the same problem solved WITHOUT the constraints (linear least squares) gives a
pseudo-inertia with an eigenvalue <= 0 (or when the URDF's own is not positive definite).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from veloce_pin.diagnosis import stability
from veloce_pin.diagnosis.selection import SelectionCriteria

#: Regularisation weights lambda [-] tried (per fit sample, on scaled parameter deviations u; module doc).
#: ASSUMPTION: a geometric grid from "no regularisation" to a weight at which a 100 % change of a parameter costs
#: as much as the residual of every fit sample; validation picks one.
LAMBDA_GRID = (0.0, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0)
#: Weight [-] of the non-identifiable parameter directions' deviation from the URDF (module doc). ASSUMPTION: 1e-6,
#: far below every lambda > 0 and the per-sample data term (about 1): it only makes the solution unique, so those
#: directions, which change no torque, move freely as far as realisability needs.
MU_NULL = 1e-6
#: Configuration-space regions of the leave-region-out choice of lambda (module doc). ASSUMPTION: 4, so each fit
#: leaves out about a quarter of the visited configurations (a motion the fit has not seen) while keeping three
#: quarters of the samples, and the refit runs 4 times per weight.
LAMBDA_CV_REGIONS = 4
#: Guard [s] between a left-out region and the samples its fit uses (module doc): the default decorrelation time of
#: the filtered residual (:class:`veloce_pin.diagnosis.selection.SelectionCriteria`, its ASSUMPTION, 0.05 s), so the
#: scored samples share no filtered noise with the fit.
LAMBDA_CV_GUARD_S = SelectionCriteria.decorrelation_time_s
#: Block length [s] of the validation score's standard error (one-standard-error rule, module doc): the stable-naming
#: bootstrap's block (:data:`veloce_pin.diagnosis.stability.BOOTSTRAP_BLOCK_S`, its ASSUMPTION).
SCORE_BLOCK_S = stability.BOOTSTRAP_BLOCK_S
#: Length scale [m] of a link in the parameter scale (first moments m L, inertias m L^2). ASSUMPTION: 0.1 m, the
#: order of a robot link's centre-of-mass offset and radius of gyration.
LINK_LENGTH_SCALE_M = 0.1
#: Mass floor [kg] of the parameter scale (a link the URDF gives a zero or tiny mass). ASSUMPTION.
LINK_MASS_FLOOR_KG = 0.1
#: Barrier weights mu [-] of the interior point method: start and end (divided by 10 in between). The end value
#: bounds the sub-optimality by mu times the number of constraints, far below the per-sample data term (about 1).
BARRIER_MU0 = 1e-2
BARRIER_MU_MIN = 1e-12
#: Newton iterations per barrier weight (at most).
BARRIER_MAX_NEWTON = 60
#: Slack [scaled parameter units] below which a bound is active (the barrier's end slack is ~ mu / multiplier).
BOUND_ACTIVE_TOL = 1e-6
#: Smallest-to-largest eigenvalue ratio of a pseudo-inertia below which its positive definiteness is active.
PD_ACTIVE_TOL = 1e-6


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
#: ``PhysicalFit.validation`` of a refit without rigid-body parameters: the regularisation weight acts on them only.
NO_WEIGHT = "no rigid-body parameter in the selection: no regularisation weight to choose"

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
    score_stderr: dict = field(default_factory=dict)  # lambda -> standard error of its score minus the best's
    lambda_best_score: float = 0.0  # the lambda of lowest validation score (the chosen one is within 1 SE of it)
    scored_sse: dict = field(default_factory=dict)  # lambda -> (n,) per-joint sum of squares [N^2 m^2], scored samples
    # per leave-region-out fold (the design's regions, in order), the refit at lambda_chosen on the fit part without
    # the fold's samples, per selected candidate as theta; None on validation logs or without folds
    fold_theta: list[list[np.ndarray]] | None = None

    def lines(self) -> list[str]:
        """One text line per active constraint."""
        return [f"active constraint: {c['effect']}" + (f" joint {c['joint']}" if c["joint"] is not None else "")
                + f" {c['parameter']} {c['bound']}" for c in self.active_constraints]

    def to_json(self) -> dict:
        return {"active_constraints": list(self.active_constraints),
                "physical_refit": {"lambda": self.lambda_chosen, "validation": self.validation,
                                   "validation_score_by_lambda": {f"{k:g}": v for k, v in self.scores.items()},
                                   "score_stderr_by_lambda": {f"{k:g}": v for k, v in self.score_stderr.items()},
                                   "lambda_best_score": self.lambda_best_score,
                                   "rule": "the largest lambda whose validation score is within one standard error "
                                           f"({SCORE_BLOCK_S:g} s blocks) of the best",
                                   "notes": list(self.notes),
                                   "meaning": "selected effects refitted jointly with friction, Stribeck, actuator "
                                              "inertia >= 0, 1 + g >= MIN_TORQUE_GAIN and every link's "
                                              "pseudo-inertia positive definite (log-barrier), regularised toward "
                                              "the URDF along the identified directions with the largest weight "
                                              "within one standard error of the best validation score"}}


def _block_ids(design, idx: np.ndarray) -> np.ndarray:
    """(N,) block number of each sample of ``idx`` in ``design`` (-1 elsewhere): the blocks of the stable-naming
    bootstrap (:func:`veloce_pin.diagnosis.stability.time_blocks`, :data:`SCORE_BLOCK_S` long)."""
    out = np.full(design.t_s.size, -1)
    for k, blk in enumerate(stability.time_blocks(design.t_s, np.asarray(idx), SCORE_BLOCK_S)):
        out[blk] = k
    return out


def one_standard_error(block_sums: dict, n_val: float) -> tuple[dict, dict, object]:
    """The one-standard-error rule's figures (module doc) for choices scored by per-block sums of squares
    ``block_sums`` {choice: (B,) sums over the same B blocks} on ``n_val`` scored samples: the scores S = sum / n_val,
    the standard errors sqrt(B var(d_b)) / n_val of S minus the best's (d_b the per-block differences) and the best
    choice. The caller keeps, among the choices within one standard error of the best, the most conservative one."""
    scores = {k: float(np.sum(v) / max(n_val, 1.0)) for k, v in block_sums.items()}
    best = min(scores, key=scores.get)
    se = {k: float(np.sqrt(v.size * np.var(v - block_sums[best])) / max(n_val, 1.0)) for k, v in block_sums.items()}
    return scores, se, best


def region_guard_s(design, guard_s: float = LAMBDA_CV_GUARD_S) -> float:
    """The guard [s] of the leave-region-out folds of ``design``: ``guard_s``, at least the filter window of its
    signals (samples closer than a window share measured samples)."""
    return max(float(guard_s), float(getattr(design, "window_s", 0.0)))


def region_folds(design, n_regions: int = LAMBDA_CV_REGIONS, guard_s: float = LAMBDA_CV_GUARD_S, seed: int = 0
                 ) -> list[tuple[np.ndarray, np.ndarray]]:
    """Leave-region-out folds of the fit part of ``design`` (module doc): per configuration-space region (k-means on
    the fit samples' joint positions [rad or m], each joint divided by its standard deviation), (the fit samples
    inside it, the fit samples its fit leaves out: inside it or within ``guard_s`` [s] of a sample inside it).
    The guard is at least the design's filter window (samples closer than a window share measured samples).
    Empty regions are dropped; there is no fold when the fit part visits fewer distinct configurations than
    ``n_regions``."""
    import warnings

    from scipy.cluster.vq import kmeans2

    guard_s = region_guard_s(design, guard_s)
    fit = np.asarray(design.fit_idx)
    q = design.q[fit]
    z = (q - q.mean(axis=0)) / np.maximum(q.std(axis=0), 1e-12)
    if np.unique(z, axis=0).shape[0] < n_regions:
        return []
    with warnings.catch_warnings():  # a cluster emptied by Lloyd's iterations is dropped below
        warnings.simplefilter("ignore", UserWarning)
        _, label = kmeans2(z, n_regions, seed=seed, minit="++")
    t_fit = design.t_s[fit]
    folds = []
    for k in range(n_regions):
        inside = fit[label == k]
        if inside.size == 0:
            continue
        t_in = np.sort(design.t_s[inside])
        i = np.searchsorted(t_in, t_fit)
        dist = np.minimum(np.abs(t_fit - t_in[np.clip(i - 1, 0, t_in.size - 1)]),
                          np.abs(t_in[np.clip(i, 0, t_in.size - 1)] - t_fit))
        folds.append((inside, fit[dist <= guard_s]))
    return folds


def _weighted(part: tuple, cols: np.ndarray, w: np.ndarray):
    """A part's sums (the engine's ``Design.gram``) on the columns ``cols``, weighted by ``w`` (n,) and summed over
    the joints: (G, b, r'r, used samples)."""
    G, b, rr, cnt = part
    return (np.einsum("j,jab->ab", w, G[:, cols][:, :, cols]), w @ b[:, cols], float(w @ rr), float(np.sum(cnt)))


def _unit_pseudo_inertias() -> np.ndarray:
    """(10, 4, 4) E_a = d J / d pi_a (J is linear in pi)."""
    return np.array([pseudo_inertia(np.eye(10)[a]) for a in range(10)])


def _barrier_newton(H, g, y0, links, lo_idx, lo, mu0=BARRIER_MU0, mu_min=BARRIER_MU_MIN):
    """min y^T H y - 2 g^T y subject to J_i(y) > 0 (links: (index array of y, J_i at y = 0, (10,4,4) dJ/dy)) and
    y[lo_idx] > lo, by a log-barrier interior point method: Newton steps on
    y^T H y - 2 g^T y - mu (sum_i log det J_i + sum_k log(y_k - lo_k)), mu divided by 10 down to ``mu_min``."""
    y = y0.copy()
    # the links' parameter blocks are disjoint: stacked, every link is handled in one batched operation
    if links:
        idx_all = np.array([idx for idx, _, _ in links], dtype=int)
        J0_all, E_all = np.array([J0 for _, J0, _ in links]), np.array([E for _, _, E in links])

    def feasible_terms(y, mu, need_hess):
        val, grad = 0.0, np.zeros_like(y)
        hess = np.zeros((y.size, y.size)) if need_hess else None
        if links:
            J = J0_all + np.einsum("la,laij->lij", y[idx_all], E_all)
            try:
                C = np.linalg.cholesky(J)
            except np.linalg.LinAlgError:
                return None
            val -= mu * 2 * np.sum(np.log(np.diagonal(C, axis1=1, axis2=2)))
            Ci = np.linalg.inv(C)
            Ji = np.transpose(Ci, (0, 2, 1)) @ Ci  # J^-1 from its Cholesky factor
            F = np.einsum("lij,lajk->laik", Ji, E_all)
            grad[idx_all] -= mu * np.einsum("laii->la", F)
            if need_hess:
                Hl = mu * np.einsum("laij,lbji->lab", F, F)
                for i in range(len(links)):
                    hess[np.ix_(idx_all[i], idx_all[i])] += Hl[i]
        sl = y[lo_idx] - lo
        if np.any(sl <= 0):
            return None
        val -= mu * np.sum(np.log(sl))
        grad[lo_idx] -= mu / sl
        if need_hess:
            hess[lo_idx, lo_idx] += mu / sl ** 2
        return val, grad, hess

    mu = mu0
    while True:
        for _ in range(BARRIER_MAX_NEWTON):
            fb = feasible_terms(y, mu, True)
            val = y @ H @ y - 2 * g @ y + fb[0]
            grad = 2 * (H @ y - g) + fb[1]
            Hess = 2 * H + fb[2]
            try:
                step = -np.linalg.solve(Hess, grad)
            except np.linalg.LinAlgError:
                step = -np.linalg.lstsq(Hess, grad, rcond=None)[0]
            dec = float(-grad @ step)
            if dec < 1e-12:
                break
            t = 1.0
            while t > 1e-12:
                yn = y + t * step
                fn = feasible_terms(yn, mu, False)
                if fn is not None and yn @ H @ yn - 2 * g @ yn + fn[0] <= val - 0.25 * t * dec:
                    break
                t *= 0.5
            else:
                break
            y = yn
        if mu <= mu_min:
            return y
        mu *= 0.1


def physical_refit(design, selected: Sequence, theta_ls: Sequence[np.ndarray], weights: np.ndarray,
                   model=None, held_is_validation: bool = False, lambdas: Sequence[float] = LAMBDA_GRID
                   ) -> PhysicalFit:
    """Refit the ``selected`` candidates of ``design`` (the engine's) under their physical constraints (module doc).

    ``theta_ls``: their least-squares parameters (the start of the bounded effects); ``weights`` (n,) the per-joint
    weights [1/(N m)^2]; ``model``: the :class:`~veloce_pin.diagnosis.urdf_model.UrdfModel` whose
    ``rigid_body_parameters`` may be among ``selected``; ``held_is_validation``: the held-out part of ``design`` is
    validation logs (another motion), which then score lambda; else leave-region-out folds of its fit part do
    (:func:`region_folds`)."""
    selected = list(selected)
    w = np.asarray(weights, dtype=float)
    cols = np.concatenate([c.cols for c in selected]) if selected else np.zeros(0, int)
    rb = [k for k, c in enumerate(selected) if c.effect.name == "rigid_body_parameters" and model is not None]
    G, b, c0, Nfit = _weighted(design.parts["fit"], cols, w)
    d = np.sqrt(np.clip(np.diag(G), 1e-300, None))
    Gs, bs = G / np.outer(d, d) / Nfit, b / d / Nfit  # data term per fit sample: xs^T Gs xs - 2 bs^T xs + c0 / N
    pos = np.cumsum([0] + [c.cols.size for c in selected])
    eff_slots = [k for k in range(len(selected)) if k not in rb]
    e_idx = np.concatenate([np.arange(pos[k], pos[k + 1]) for k in eff_slots]) if eff_slots else np.zeros(0, int)
    lo = np.concatenate([selected[k].effect.bounds() for k in eff_slots]) if eff_slots else np.zeros(0)
    e_ls = np.concatenate([theta_ls[k] for k in eff_slots]) if eff_slots else np.zeros(0)
    notes, active = [], []
    n_u = 0
    if rb:
        bp = model.base_parameters()
        B = bp.beta_matrix
        pi0 = model.standard_parameters()
        n_links = pi0.size // 10
        s = parameter_scale(pi0)
        n_u = pi0.size
        _, sv, Vt = np.linalg.svd(B * s, full_matrices=True)
        rank = int(np.sum(sv > 1e-10 * sv[0]))
        Qr, Qn = Vt[:rank].T, Vt[rank:].T
        rb_idx = np.arange(pos[rb[0]], pos[rb[0] + 1])
        E = _unit_pseudo_inertias()
        links, u0 = [], np.zeros(n_u)
        for i in range(n_links):
            sl = slice(10 * i, 10 * i + 10)
            start = nearest_realisable(pi0[sl])
            if not np.allclose(start, pi0[sl]):
                notes.append(f"URDF link of joint {model.joint_names[i]}: pseudo-inertia not positive definite, "
                             f"moved to the nearest realisable one")
                active.append({"effect": "rigid_body_parameters", "joint": i + 1, "parameter": "pseudo_inertia",
                               "bound": "> 0 (URDF value not realisable)"})
            u0[sl] = (start - pi0[sl]) / s[sl]
            links.append((np.arange(10 * i, 10 * i + 10), pseudo_inertia(pi0[sl]), E * s[sl, None, None]))
    else:
        links, u0, rb_idx, n_links = [], np.zeros(0), np.zeros(0, int), 0
    # y = [u, es]: xs[rb] = d[rb] * (B s u), xs[e] = es (the effects' parameters scaled by their column norm)
    T = np.zeros((cols.size, n_u + e_idx.size))
    if rb:
        T[np.ix_(rb_idx, np.arange(n_u))] = d[rb_idx, None] * (B * s)
    T[e_idx, n_u + np.arange(e_idx.size)] = 1.0
    H_data, g = T.T @ Gs @ T, T.T @ bs
    lo_s = lo * d[e_idx]
    fin = np.isfinite(lo_s)
    lo_idx = n_u + np.flatnonzero(fin)
    es0 = e_ls * d[e_idx]
    margin = 1e-2 * np.maximum(1.0, np.abs(es0))
    es0 = np.where(fin & (es0 < lo_s + margin), lo_s + margin, es0)
    y0 = np.concatenate([u0, es0])

    def H_of(lam, H_base=H_data):
        H = H_base.copy()
        if n_u:
            H[:n_u, :n_u] += lam * (Qr @ Qr.T) + MU_NULL * (Qn @ Qn.T)
        return H

    def x_of(y):
        return T @ y / d

    lookup = np.full(max(design.K, int(cols.max()) + 1 if cols.size else 0), -1)
    lookup[cols] = np.arange(cols.size)

    def rows_of(idx):
        """Per joint on samples ``idx``: (the selected effects' columns, their x positions, r, weight)."""
        rows = []
        for j in range(design.n):
            k = lookup[design.touch[j]]
            use = np.ones(idx.size) if design.sample_mask is None else design.sample_mask[idx, j].astype(float)
            rows.append((design.M[j][idx][:, k >= 0], k[k >= 0], design.residual[idx, j], w[j] * use))
        return rows

    def sq_err(rows, x):
        """Per-sample weighted squared residual r - A x, summed over the joints."""
        return sum(wu * (r - M @ x[k]) ** 2 for M, k, r, wu in rows)

    def joint_sse(rows, x):
        """(n,) per-joint (unweighted) sum of squares of r - A x on the used samples [N^2 m^2]."""
        return np.array([np.sum((wu > 0) * (r - M @ x[k]) ** 2) for M, k, r, wu in rows])

    def fold_problem(part, n_in):
        """(H, g) of the data term on a fold's fit sums ``part`` (``n_in`` samples)."""
        G_f, b_f, _, _ = _weighted(part, cols, w)
        return T.T @ (G_f / np.outer(d, d) / n_in) @ T, T.T @ (b_f / d / n_in)

    def fold_refit(problem, lam):
        """x of the refit at ``lam`` on a fold's :func:`fold_problem`."""
        return x_of(_barrier_newton(H_of(lam, problem[0]), problem[1], y0, links, lo_idx, lo_s[fin]))

    lams = [float(lam) for lam in lambdas] if n_u else [0.0]
    fold_xs = None
    folds = [] if held_is_validation or not n_u else design.regions()
    fit_sums = [f for f, _ in design.region_sums()] if folds else []  # the fit part's sums without each fold's
    fold_fit = [float(np.sum(f[3])) for f in fit_sums]  # samples each fold fits
    if len(folds) < 2 or min(fold_fit) <= 0:  # validation logs, no weight to choose, or no region to leave out
        held = np.asarray(design.held_idx)
        rows, ids = rows_of(held), _block_ids(design, held)[held]
        fits = {lam: _barrier_newton(H_of(lam), g, y0, links, lo_idx, lo_s[fin]) for lam in lams}
        sums = {lam: np.bincount(ids, weights=sq_err(rows, x_of(fits[lam]))) for lam in lams}
        jsse = {lam: joint_sse(rows, x_of(fits[lam])) for lam in lams}
        n_val = float(np.sum(design.parts["held"][3]))  # held-out samples (all joints)
        if not n_u:
            where = NO_WEIGHT
        elif held_is_validation:
            where = "the validation log(s)"
        else:
            where = ("the held-out part of the fitted log (the fit part visits too few distinct configurations to "
                     "leave a region out)")
    else:  # leave-region-out on the fit part
        ids_all = _block_ids(design, design.fit_idx)
        sums = {lam: np.zeros(int(ids_all.max()) + 1) for lam in lams}
        jsse = {lam: np.zeros(design.n) for lam in lams}
        fold_xs = {lam: [] for lam in lams}
        for (inside, _), part, n_in in zip(folds, fit_sums, fold_fit):
            rows_in, problem = rows_of(inside), fold_problem(part, n_in)
            for lam in lams:
                x = fold_refit(problem, lam)
                fold_xs[lam].append(x)
                sums[lam] += np.bincount(ids_all[inside], weights=sq_err(rows_in, x), minlength=sums[lam].size)
                jsse[lam] += joint_sse(rows_in, x)
        n_val = Nfit
        fits = {}
        where = (f"leave-region-out on the fit part ({LAMBDA_CV_REGIONS} configuration-space regions, "
                 f"{region_guard_s(design):g} s guard)")
    scores, se, lam_best = one_standard_error(sums, n_val)
    lam = max(k for k in scores if scores[k] - scores[lam_best] <= se[k])
    y = fits[lam] if lam in fits else _barrier_newton(H_of(lam), g, y0, links, lo_idx, lo_s[fin])
    # effects on their bound: the barrier leaves them a vanishing slack; they are set on it and reported
    slack = y[lo_idx] - lo_s[fin]
    y_unc = np.linalg.lstsq(H_of(lam), g, rcond=None)[0]
    for m_, k in enumerate(np.flatnonzero(fin)):
        if slack[m_] <= BOUND_ACTIVE_TOL * max(1.0, abs(lo_s[k])) or y_unc[n_u + k] < lo_s[k]:
            if slack[m_] <= BOUND_ACTIVE_TOL * max(1.0, abs(lo_s[k])):
                y[n_u + k] = lo_s[k]
            col = e_idx[k]
            owner = int(np.searchsorted(pos, col, side="right") - 1)
            c = selected[owner]
            a = col - pos[owner]
            txt = f">= {lo[k]:g}" if c.effect.name != "torque_gain" else f"1 + g >= {1 + lo[k]:g}"
            active.append({"effect": c.effect.name, "joint": c.joints[0] + 1 if len(c.joints) == 1 else None,
                           "parameter": c.effect.param_names[a], "bound": txt})
    x = x_of(y)
    pi = None
    if n_u:
        pi = pi0 + s * y[:n_u]
        pi_unc = pi0 + s * y_unc[:n_u]
        for i in range(n_links):
            ev_unc = np.linalg.eigvalsh(pseudo_inertia(pi_unc[10 * i:10 * i + 10]))[0]
            ev = np.linalg.eigvalsh(pseudo_inertia(pi[10 * i:10 * i + 10]))
            if (ev_unc <= 0 or ev[0] <= PD_ACTIVE_TOL * ev[-1]) and not any(
                    c["joint"] == i + 1 and c["parameter"] == "pseudo_inertia" for c in active):
                active.append({"effect": "rigid_body_parameters", "joint": i + 1, "parameter": "pseudo_inertia",
                               "bound": f"> 0 (link of joint {model.joint_names[i]}; without the constraint: "
                                        f"smallest eigenvalue {ev_unc:.3g})"})
    theta = [x[pos[k]:pos[k + 1]].copy() for k in range(len(selected))]
    if fold_xs is None and getattr(design, "folds", None) and not held_is_validation:  # the pooled score's folds
        fold_xs = {lam: [fold_refit(fold_problem(part, max(float(np.sum(part[3])), 1.0)), lam)
                         for part, _ in design.folds]}
    fold_theta = None if fold_xs is None else [[xk[pos[k]:pos[k + 1]].copy() for k in range(len(selected))]
                                               for xk in fold_xs[lam]]
    return PhysicalFit(theta, active, lam, scores, where, pi, notes, se, lam_best, jsse, fold_theta)


__all__ = ["PhysicalFit", "physical_refit", "pseudo_inertia", "from_pseudo_inertia", "nearest_realisable",
           "parameter_scale", "region_folds", "one_standard_error", "LAMBDA_GRID", "LAMBDA_CV_REGIONS",
           "LAMBDA_CV_GUARD_S", "MU_NULL", "SCORE_BLOCK_S", "LINK_LENGTH_SCALE_M", "LINK_MASS_FLOOR_KG", "NO_WEIGHT"]
