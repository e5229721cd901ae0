"""Greedy forward selection of physical effects, judged out of sample: the statistics of the diagnosis
(:func:`veloce_pin.diagnosis.engine.diagnose` builds the residual, the split and the candidates, and calls them).

Inputs: the per-joint residual r = tau_measured - tau_nominal (N, n) [N m] on consistently filtered
signals, a split of the samples into a FIT part and a HELD-OUT part, and a list of candidate
effects (:mod:`veloce_pin.diagnosis.effects`). A per-joint effect becomes one candidate per joint (unless the
fit motion cannot tell it on that joint, ``Effect.not_applicable``: e.g. a position ripple on a joint moving less
than one period); a block effect (e.g. ``rigid_body_parameters``) is one candidate acting on all joints.

Fitting (weighted least squares, fit part only). With the selected columns A (stacked over the
joints) and per-joint weights w_j = 1 / sigma_j^2 (sigma_j^2 = the current fit-part residual
variance of joint j, refreshed after every accepted effect, so joints with small torques count),

    theta = argmin sum_j w_j || r_j - A_j theta ||^2 = (A^T W A)^-1 A^T W r.

Everything is computed from per-joint Gram matrices G_j = A_j^T A_j, b_j = A_j^T r_j built once
per part, so each trial fit is a small solve (columns are scaled to unit diagonal first).

Selection, one effect at a time. At each step every remaining candidate is fitted JOINTLY with the
effects already selected; candidates are ranked by the weighted held-out sum of squares they leave, and
the best-ranked one that passes all of the following is accepted:

1. held-out improvement: the held-out RMS of the joints it acts on (weighted sum over all joints for
   a block effect) falls by at least ``min_heldout_rel_improvement`` (default 2 %), and the
   weighted held-out sum of squares over all joints falls, and the held-out RMS (mean over the
   acted joints) falls by at least ``min_heldout_abs_improvement_Nm`` (default 2 mN m: below that
   an "improvement" is at the level of acceleration-estimation noise, e.g. a torque-gain column
   correlating with the noise of the nominal torque);
2. significance on the fit part: F = ((S0 - S1)/k) / (S1/(N_eff - p)) with p-value < ``alpha``
   (default 1e-3), where S are weighted fit-part sums of squares, k the candidate's parameters,
   p all parameters, and N_eff = n * T_fit / tau_c the number of effectively independent residuals
   (T_fit the fit duration [s], tau_c the decorrelation time [s], default the filter window:
   filtered 1 kHz samples are not independent, and counting them all would make any column
   "significant"; ASSUMPTION: the residual decorrelates within the window. A real arm's residual can be
   much slower, unmodelled slow dynamics included, and the test is then anti-conservative: there the
   held-out tests of 1. are the guard that counts);
3. identifiability: after scaling the columns to unit norm, the part of the candidate's columns not
   explained by the selected columns keeps a squared relative norm (smallest eigenvalue of the Schur
   complement) above ``rank_tol`` = 1e-8 (otherwise it is reported as
   collinear, e.g. actuator inertia of joint 1 with the rigid-body base parameters).

On the physically consistent route (URDF robots, :mod:`veloce_pin.diagnosis.physical`) two rules follow the written
model rather than the least-squares fit: a candidate whose own fitted parameters lie below their physical bounds
(``Effect.bounds``) is not accepted at that step, and once the selection stops it continues on the residual of the
physically consistent refit of what it selected, over the candidates not yet selected, until a round accepts
nothing (:func:`grow_after_physical_refit`): the least-squares rigid-body values may explain, non-physically, what
a physical effect explains.

Pooled out-of-sample score (``diagnose(score="pooled")``, the default of the physically consistent route without
validation logs). The held-out tail of one run may not stand for other motion: it may repeat the fit part, move a
joint in one direction only, or visit configurations the fit part does not. So the fit part is scored too, by
leave-region-out: it is cut into configuration-space regions (:func:`veloce_pin.diagnosis.physical.region_folds`,
the folds of the refit's weight), and every trial fit is repeated once per region on the fit samples outside it
(beyond a guard in time: the fit part's Gram sums minus the left-out samples') and scored inside it. The "held-out"
sums of squares of the tests above are then the tail's (fitted on the whole fit part) plus the regions': every
sample of the log is scored once by a fit that did not see it. The F-test and the final fit use the whole fit part.
A rigid-body candidate the step tests leave out (a least-squares fit of many inertial parameters predicts a
left-out region badly) is judged by its regularised, realisable refit instead (:func:`_rigid_body_by_refit`).

Selection stops when no candidate passes. Variants of one effect (same ``name``, different
grid hyper-parameter) are mutually exclusive on a joint. A log without hidden effect names none:
a column fitted to noise does not lower the held-out error.

Rest mask (optional, ``diagnose(rest_speed_rad_s=...)``, ``select_effects(sample_mask=...)``): the
rows of joint j flagged as not used (e.g. |q'_f,j| below a threshold: friction at rest is static and
no velocity-based effect predicts it) are left out of joint j's fit AND held-out sums; counts, RMS and
N_eff (scaled by each joint's used fraction) follow; the at-rest residual is reported separately.

Standard errors: cov(theta) = (A^T W A)^-1 * s^2 * N_rows / N_eff, with s^2 = S / (N_rows - p) the
weighted residual variance (about 1); the factor N_rows / N_eff inflates the white-noise formula
for the correlation of filtered samples. They remain approximate (model error is not noise).

Building blocks (public for the modules that re-run the selection on other sums: the block bootstrap
:mod:`veloce_pin.diagnosis.stability`, the window choice :mod:`veloce_pin.diagnosis.window`, the review
:mod:`veloce_pin.diagnosis.ambiguity`): :class:`Design` (the candidates' columns and Gram sums), :class:`Sums`
(a design's sums alone), :func:`wls`, :func:`fit_columns`, :func:`scored_sums`, :func:`effective_samples`,
:func:`forward_select`, :func:`final_selection`, :func:`grow_after_physical_refit`, :func:`shifted_sums`,
:func:`fold_values`, :func:`shifted_folds`, :func:`unfiltered_correction`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np
from scipy import stats

from veloce_pin.diagnosis.effects import Effect
from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.measurement.signals import Signals

__all__ = ["SelectionCriteria", "Candidate", "Step", "Selection", "select_effects"]


@dataclass
class SelectionCriteria:
    """Acceptance thresholds of the forward selection (see the module doc)."""

    min_heldout_rel_improvement: float = 0.02
    min_heldout_abs_improvement_Nm: float = 0.002
    alpha: float = 1e-3
    decorrelation_time_s: float = 0.05
    rank_tol: float = 1e-8
    max_steps: int = 80


@dataclass
class Candidate:
    effect: Effect
    joints: tuple[int, ...]  # 0-based joints the effect acts on
    cols: np.ndarray  # global column indices

    @property
    def label(self) -> str:
        j = ",".join(str(k + 1) for k in self.joints)
        return f"{self.effect.describe()} on joint{'s' if len(self.joints) > 1 else ''} {j}"


@dataclass
class Step:
    """One accepted (or the final rejected) candidate."""

    candidate: Candidate
    accepted: bool
    heldout_rms_before_Nm: np.ndarray  # (n,)
    heldout_rms_after_Nm: np.ndarray  # (n,)
    heldout_rel_improvement: float
    f_pvalue: float
    reason: str = ""
    #: 0: selected on the nominal residual; k >= 1: selected on the residual of the k-th physically consistent refit
    #: (:func:`grow_after_physical_refit`), its figures relative to that residual
    selection_round: int = 0


@dataclass
class Selection:
    """Result of :func:`select_effects`."""

    candidates: list[Candidate]
    selected: list[Candidate]
    steps: list[Step]
    rejected: Step | None
    theta: list[np.ndarray]  # per selected candidate, final joint fit
    stderr: list[np.ndarray]
    flags: list[list[str]]
    correction_Nm: np.ndarray  # (N, n) torque added by the selected effects, all samples
    weights: np.ndarray  # (n,) final 1/sigma_j^2 [1/(N m)^2]
    n_eff: float
    skipped: list[str] = field(default_factory=list)
    # (N, n) the same torque with UNFILTERED columns (effects evaluated on the filtered q, q', q'' but not
    # passed through ``column_filter``): the model side of the raw-torque residual [N m]
    correction_unfiltered_Nm: np.ndarray | None = None


class Design:
    """All candidate columns and their per-joint Gram matrices on the fit and held-out parts."""

    def __init__(self, residual, sig: Signals, fit_idx, held_idx, effects: Sequence[Effect], column_filter=None,
                 sample_mask=None, pooled: bool | None = False):
        N, n = residual.shape
        filt = column_filter if column_filter is not None else (lambda X: X)
        self.n = n
        self.residual, self.sample_mask = residual, sample_mask  # kept for resampled Grams
        self.t_s, self.fit_idx, self.held_idx = sig.t_s, np.asarray(fit_idx), np.asarray(held_idx)
        self.q = sig.q_rad  # (N, n) joint positions [rad or m]: the physical refit's configuration-space regions
        self.window_s = float((sig.settings or {}).get("window_s", 0.0))  # filter window [s] (0: unknown)
        self.candidates: list[Candidate] = []
        self.not_tried: list[str] = []  # per-joint candidates the fit motion cannot tell (Effect.not_applicable)
        per_joint_blocks: list[list[tuple[np.ndarray, np.ndarray]]] = [[] for _ in range(n)]
        k0 = 0
        for eff in effects:
            if eff.per_joint:
                for j in range(n):
                    why = eff.not_applicable(sig, j, np.asarray(fit_idx))
                    if why:
                        self.not_tried.append(f"{eff.describe()} on joint {j + 1}: not tried, {why}")
                        continue
                    C = np.asarray(eff.columns(sig, j), dtype=float)
                    if C.ndim == 1:
                        C = C[:, None]
                    if C.shape != (N, eff.n_params):
                        raise ArgumentError(f"effect '{eff.name}' gave columns of shape {C.shape} on joint {j + 1}, "
                                            f"expected ({N}, {eff.n_params})")
                    if not np.all(np.isfinite(C)):
                        raise DataError(f"effect '{eff.describe()}' has non-finite regressor values on joint {j + 1}")
                    C = np.asarray(filt(C), dtype=float).reshape(N, -1)
                    cols = np.arange(k0, k0 + eff.n_params)
                    k0 += eff.n_params
                    self.candidates.append(Candidate(eff, (j,), cols))
                    per_joint_blocks[j].append((cols, C))
            else:
                B = np.asarray(eff.block(sig), dtype=float)
                if B.shape != (N, n, eff.n_params):
                    raise ArgumentError(f"effect '{eff.name}' gave a block of shape {B.shape}, "
                                        f"expected ({N}, {n}, {eff.n_params})")
                if not np.all(np.isfinite(B)):
                    raise DataError(f"effect '{eff.describe()}' has non-finite regressor values")
                B = np.asarray(filt(B.reshape(N, -1)), dtype=float).reshape(B.shape)
                cols = np.arange(k0, k0 + eff.n_params)
                k0 += eff.n_params
                acts = tuple(j for j in range(n) if np.any(B[:, j, :] != 0))
                self.candidates.append(Candidate(eff, acts or tuple(range(n)), cols))
                for j in range(n):
                    per_joint_blocks[j].append((cols, B[:, j, :]))
        self.K = k0
        self.touch = []
        self.M = []
        for j in range(n):
            if per_joint_blocks[j]:
                T = np.concatenate([c for c, _ in per_joint_blocks[j]])
                M = np.column_stack([m for _, m in per_joint_blocks[j]])
            else:
                T, M = np.zeros(0, int), np.zeros((N, 0))
            self.touch.append(T)
            self.M.append(M)
        self.parts = {part: self.gram(idx) for part, idx in (("fit", self.fit_idx), ("held", self.held_idx))}
        self._regions, self._region_sums = None, None
        # the pooled score (diagnose score="pooled"; None: when the fit part can be cut into regions): its folds' sums
        self.folds = None
        if pooled is not False:
            if len(self.regions()) >= 2:
                self.folds = self.region_sums()
            elif pooled:
                raise DataError("score 'pooled': the fit part visits too few distinct configurations to leave a "
                                "region out; score on the held-out part (score 'heldout')")

    def regions(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """The leave-region-out folds of the fit part (:func:`veloce_pin.diagnosis.physical.region_folds`: per
        region, its samples and the samples its fit leaves out), computed once."""
        if self._regions is None:
            from veloce_pin.diagnosis.physical import region_folds

            self._regions = region_folds(self)
        return self._regions

    def region_sums(self) -> list[tuple[tuple, tuple]]:
        """Per fold of :meth:`regions`: (the fit part's sums without the samples the fold leaves out, the region's
        sums), as :meth:`gram`; computed once (the pooled score and the physical refit's choice of lambda)."""
        if self._region_sums is None:
            fit = self.parts["fit"]
            self._region_sums = [(tuple(a - c for a, c in zip(fit, self.gram(left))), self.gram(inside))
                                 for inside, left in self.regions()]
        return self._region_sums

    def gram(self, idx: np.ndarray) -> tuple:
        """(G (n, K, K), b (n, K), r'r (n,), used samples (n,)) per joint on the samples ``idx`` (the rest mask
        applied): the sums every least-squares fit and score of the selection is computed from."""
        n, K = self.n, self.K
        G, b, rr, cnt = np.zeros((n, K, K)), np.zeros((n, K)), np.zeros(n), np.zeros(n)
        for j in range(n):
            ij = idx if self.sample_mask is None else idx[self.sample_mask[idx, j]]
            T, Mj = self.touch[j], self.M[j][ij]
            rj = self.residual[ij, j]
            G[j][np.ix_(T, T)] = Mj.T @ Mj
            b[j, T] = Mj.T @ rj
            rr[j] = rj @ rj
            cnt[j] = ij.size
        return G, b, rr, cnt

    def correction(self, cand: Candidate, theta) -> np.ndarray:
        """(N, n) torque of a candidate with parameters theta."""
        N = self.M[0].shape[0]
        out = np.zeros((N, self.n))
        for j in range(self.n):
            pos = np.flatnonzero(np.isin(self.touch[j], cand.cols))
            if pos.size:
                # touch[j] lists cand.cols in order
                out[:, j] = self.M[j][:, pos] @ theta
        return out


def _sse(part: tuple, cols: np.ndarray, th: np.ndarray) -> np.ndarray:
    """(n,) per-joint sum of squares [N^2 m^2] left on a part (its Gram sums, :meth:`Design.gram`) by the
    columns ``cols`` with parameters ``th``."""
    G, b, rr, _ = part
    return np.maximum(rr - 2 * b[:, cols] @ th + np.einsum("a,jab,b->j", th, G[:, cols][:, :, cols], th), 0.0)


def wls(part: tuple, cols: np.ndarray, w: np.ndarray):
    """Weighted least squares of ``cols`` on a part: theta, the unit-diagonal normal matrix and its scaling."""
    Gp, bp = part[0], part[1]
    G = np.einsum("j,jab->ab", w, Gp[:, cols][:, :, cols])
    b = w @ bp[:, cols]
    d = np.sqrt(np.clip(np.diag(G), 1e-300, None))
    Gs = G / np.outer(d, d)
    try:
        ths = np.linalg.solve(Gs, b / d)
    except np.linalg.LinAlgError:
        ths = np.linalg.lstsq(Gs, b / d, rcond=None)[0]
    return ths / d, Gs, d


def scored_sums(design) -> tuple[np.ndarray, np.ndarray]:
    """(r'r, used samples), per joint, of what the selection scores on: the held-out part, and with leave-region-out
    folds (``design.folds``, the pooled score) the regions too, which together are the fit part."""
    _, _, rr, cnt = design.parts["held"]
    for _, (_, _, rr_k, cnt_k) in getattr(design, "folds", None) or ():
        rr, cnt = rr + rr_k, cnt + cnt_k
    return rr, cnt


def fit_columns(design: Design, cols: np.ndarray, w: np.ndarray):
    """Weighted LS on the fit part; returns theta, the per-joint SSE it leaves on the fit part and the scored
    SSE, the scaled normal matrix and its scaling. The scored SSE is that of the held-out part, plus with
    leave-region-out folds (``design.folds``, the pooled score) the SSE each region's fit leaves in the region."""
    th, Gs, d = wls(design.parts["fit"], cols, w)
    sse_h = _sse(design.parts["held"], cols, th)
    for fit_k, inside in getattr(design, "folds", None) or ():
        sse_h = sse_h + _sse(inside, cols, wls(fit_k, cols, w)[0])
    return th, _sse(design.parts["fit"], cols, th), sse_h, Gs, d


def _identifiable(design: Design, sel_cols: np.ndarray, cand_cols: np.ndarray, w, tol) -> bool:
    """Scaled Schur complement test: the part of the candidate's (unit-scaled) columns orthogonal
    to the selected columns must keep a squared relative norm (eigenvalue) above ``tol``."""
    Gf = design.parts["fit"][0]
    cols = np.concatenate([sel_cols, cand_cols])
    G = np.einsum("j,jab->ab", w, Gf[:, cols][:, :, cols])
    d = np.sqrt(np.diag(G))
    if np.any(d <= 0):
        return False
    Gs = G / np.outer(d, d)
    m = sel_cols.size
    Gcc = Gs[m:, m:]
    if m:
        Gss, Gsc = Gs[:m, :m], Gs[:m, m:]
        Sc = Gcc - Gsc.T @ np.linalg.lstsq(Gss, Gsc, rcond=1e-12)[0]
    else:
        Sc = Gcc
    ev = np.linalg.eigvalsh(0.5 * (Sc + Sc.T))
    return bool(ev[0] > tol)


class _IdentifiableCache:
    """:func:`_identifiable` for all candidates of one step: the weighted, unit-scaled Gram matrix of all columns
    and the pseudo-inverse of its selected block are computed once; the Schur complement of a candidate is then
    Gcc - Gsc^T pinv(Gss) Gsc."""

    def __init__(self, design, sel_cols: np.ndarray, w: np.ndarray):
        G = np.einsum("j,jab->ab", w, design.parts["fit"][0])
        self.d = np.sqrt(np.diag(G))
        dd = np.where(self.d > 0, self.d, 1.0)
        self.Gs = G / np.outer(dd, dd)
        self.sel = sel_cols
        self.P = None
        if sel_cols.size:  # pseudo-inverse of the symmetric selected block (eigenvalues below 1e-12 x largest cut)
            ev, V = np.linalg.eigh(self.Gs[np.ix_(sel_cols, sel_cols)])
            keep = ev > 1e-12 * max(ev[-1], 1e-300)
            self.P = (V[:, keep] / ev[keep]) @ V[:, keep].T

    def test(self, cand_cols: np.ndarray, tol: float) -> bool:
        if np.any(self.d[cand_cols] <= 0) or np.any(self.d[self.sel] <= 0):
            return False
        Sc = self.Gs[np.ix_(cand_cols, cand_cols)]
        if self.P is not None:
            Gsc = self.Gs[np.ix_(self.sel, cand_cols)]
            Sc = Sc - Gsc.T @ self.P @ Gsc
        return bool(np.linalg.eigvalsh(0.5 * (Sc + Sc.T))[0] > tol)


def select_effects(residual_Nm: np.ndarray, sig: Signals, fit_idx: np.ndarray, heldout_idx: np.ndarray,
                   effects: Sequence[Effect], criteria: SelectionCriteria | None = None,
                   column_filter=None, sample_mask: np.ndarray | None = None, pooled: bool = False) -> Selection:
    """Greedy forward selection of ``effects`` explaining ``residual_Nm`` (module doc).

    Parameters
    ----------
    residual_Nm : (N, n) tau_measured - tau_nominal [N m] on the samples of ``sig``.
    sig : the filtered signals (the effects' regressors are built from them).
    fit_idx, heldout_idx : integer indices of the fit and held-out samples (disjoint).
    effects : candidate effects (per-joint ones are tried on every joint).
    column_filter : optional linear filter ``(N, m) -> (N, m)`` applied to every regressor column
        (the same low-pass as the torque in the residual: "parallel filtering").
    sample_mask : optional (N, n) booleans, True where sample i of joint j is used; joint j's rows
        where it is False are left out of BOTH the fit and the held-out sums (e.g. samples at rest,
        :func:`~veloce_pin.diagnosis.engine.diagnose` ``rest_speed_rad_s``). Every joint needs >= 10 used samples
        in each part.
    pooled : score the candidates on the held-out part pooled with leave-region-out on the fit part (module doc,
        :func:`~veloce_pin.diagnosis.engine.diagnose` ``score="pooled"``).
    """
    crit = criteria or SelectionCriteria()
    r = np.asarray(residual_Nm, dtype=float)
    if r.ndim != 2 or r.shape != sig.q_rad.shape:
        raise ArgumentError(f"residual shape {r.shape} does not match the signals {sig.q_rad.shape}")
    if not np.all(np.isfinite(r)):
        i, j = np.argwhere(~np.isfinite(r))[0]
        raise DataError(f"the residual is non-finite at sample {i}, joint {j + 1}")
    fit_idx, heldout_idx = np.asarray(fit_idx), np.asarray(heldout_idx)
    if fit_idx.size < 10 or heldout_idx.size < 10:
        raise DataError(f"too few samples: {fit_idx.size} to fit, {heldout_idx.size} held out")
    n = r.shape[1]
    if sample_mask is not None:
        sample_mask = np.asarray(sample_mask, dtype=bool)
        if sample_mask.shape != r.shape:
            raise ArgumentError(f"sample_mask shape {sample_mask.shape} does not match the residual {r.shape}")
        for part, idx in (("fit", fit_idx), ("held-out", heldout_idx)):
            few = [j + 1 for j in range(n) if np.count_nonzero(sample_mask[idx, j]) < 10]
            if few:
                raise DataError(f"sample_mask leaves fewer than 10 {part} samples on joint(s) {few}")
    design = Design(r, sig, fit_idx, heldout_idx, effects, column_filter, sample_mask, pooled)
    n_eff = effective_samples(design, sig, fit_idx, crit)
    selected, steps, skipped, rejected, sel_cols, w = forward_select(design, crit, n_eff)
    return final_selection(design, sig, selected, steps, skipped, rejected, sel_cols, w, n_eff, column_filter)


def effective_samples(design: Design, sig: Signals, fit_idx: np.ndarray, crit: SelectionCriteria) -> float:
    """N_eff of the F-test (module doc): fit duration / tau_c per joint, times the joint's used fraction."""
    Nf = design.parts["fit"][3]
    T_fit = float(np.sum(np.diff(sig.t_s)[np.clip(fit_idx, 0, sig.n_samples - 2)]))
    # effectively independent residuals: fit duration / tau_c per joint, times the joint's used fraction
    n_eff = float(np.sum(Nf / fit_idx.size)) * max(T_fit / crit.decorrelation_time_s, 1.0)
    return min(n_eff, float(np.sum(Nf)))


def forward_select(design, crit: SelectionCriteria, n_eff: float, allowed: set[int] | None = None,
                   force: bool = False, fast: bool = False, bounded: bool = False):
    """The greedy loop of :func:`select_effects` (module doc) on the Gram matrices ``design.parts``.

    ``design`` needs only ``parts`` and ``candidates`` (so a resampled design, :mod:`veloce_pin.diagnosis.stability`,
    re-selects without rebuilding any column); ``allowed``: indices of the candidates that may be tried (default
    all). ``force``: accept the best-ranked identifiable candidate at every step whatever the tests say (their
    failures stay in the step's ``reason``): the ordering of effects already chosen elsewhere (the bootstrap vote).
    ``fast``: the identifiability test with one pseudo-inverse of the selected block per step
    (:class:`_IdentifiableCache`, the bootstrap's resamples) instead of one least-squares solve per candidate; the
    same test, but not bitwise the same numbers, so the plain selection keeps :func:`_identifiable`.
    ``bounded`` (the selection of a physically consistent refit): a candidate whose own jointly fitted parameters
    lie below their physical lower bounds (``Effect.bounds``, e.g. a negative actuator inertia) is not accepted at
    that step: the refit would set it on its bound, where it adds nothing, and it would have taken the place of a
    physical effect (it may still be accepted at a later step, fitted with other effects).
    Returns (selected, steps, skipped, rejected, sel_cols, w)."""
    _, _, rrf, Nf = design.parts["fit"]
    rrh, Nh = scored_sums(design)
    selected: list[Candidate] = []
    steps: list[Step] = []
    skipped: list[str] = list(getattr(design, "not_tried", ()))
    sel_cols = np.zeros(0, int)
    sse_f_cur, sse_h_cur = rrf.copy(), rrh.copy()
    w = 1.0 / np.maximum(sse_f_cur / Nf, 1e-12)
    rejected = None
    excluded: set[int] = set()
    if allowed is not None:
        excluded = set(range(len(design.candidates))) - set(allowed)
    for _step in range(crit.max_steps):
        trials = []
        ident = _IdentifiableCache(design, sel_cols, w) if fast else None
        for ci, cand in enumerate(design.candidates):
            if ci in excluded:
                continue
            cols = np.concatenate([sel_cols, cand.cols])
            ok = (ident.test(cand.cols, crit.rank_tol) if fast
                  else _identifiable(design, sel_cols, cand.cols, w, crit.rank_tol))
            if not ok:
                excluded.add(ci)
                skipped.append(f"{cand.label}: not identifiable (collinear with the selected effects or zero)")
                continue
            th, sse_f, sse_h, _, _ = fit_columns(design, cols, w)
            trials.append((float(w @ sse_h), ci, cand, sse_f, sse_h, th[sel_cols.size:]))
        if not trials:
            break
        trials.sort(key=lambda x: x[0])
        st = None
        first_fail = None
        for score, ci, cand, sse_f, sse_h, th_c in trials:
            J = list(cand.joints)
            if len(J) == 1:
                rel = 1.0 - np.sqrt(sse_h[J[0]] / max(sse_h_cur[J[0]], 1e-300))
            else:
                rel = 1.0 - np.sqrt((w @ sse_h) / max(w @ sse_h_cur, 1e-300))
            S0, S1 = float(w @ sse_f_cur), float(w @ sse_f)
            k = cand.effect.n_params
            p = sel_cols.size + k
            dof = n_eff - p
            if dof > 0 and S1 > 0:
                F = ((S0 - S1) / k) / (S1 / dof)
                pval = float(stats.f.sf(F, k, dof)) if F > 0 else 1.0
            else:
                pval = 1.0
            reasons = []
            if rel < crit.min_heldout_rel_improvement:
                reasons.append(f"held-out RMS reduction {100 * rel:.2f} % < "
                               f"{100 * crit.min_heldout_rel_improvement:.1f} %")
            abs_gain = float(np.sqrt(np.mean(sse_h_cur[J] / Nh[J])) - np.sqrt(np.mean(sse_h[J] / Nh[J])))
            if abs_gain < crit.min_heldout_abs_improvement_Nm:
                reasons.append(f"held-out RMS reduction {abs_gain * 1e3:.2f} mN m < "
                               f"{crit.min_heldout_abs_improvement_Nm * 1e3:.1f} mN m")
            if score >= w @ sse_h_cur:
                reasons.append("weighted held-out sum of squares does not fall")
            if pval >= crit.alpha:
                reasons.append(f"F-test p = {pval:.3g} >= {crit.alpha:g} (N_eff = {n_eff:.0f})")
            if bounded:
                lo = cand.effect.bounds()
                reasons += [f"{pn} = {v:.4g} {u} below its physical bound {b:g}" for pn, u, v, b in zip(
                    cand.effect.param_names, cand.effect.param_units, th_c, lo) if v < b]
            trial = Step(cand, not reasons, np.sqrt(sse_h_cur / Nh), np.sqrt(sse_h / Nh), float(rel), pval,
                         "; ".join(reasons))
            if not reasons or force:
                st = trial if not reasons else replace(trial, accepted=True)
                break
            if first_fail is None:
                first_fail = trial
        if st is None:
            rejected = first_fail
            break
        cand, sse_f, sse_h = st.candidate, None, None
        for score, ci, c2, sf, sh, _ in trials:
            if c2 is cand:
                sse_f, sse_h = sf, sh
                break
        steps.append(st)
        selected.append(cand)
        sel_cols = np.concatenate([sel_cols, cand.cols])
        for cj, other in enumerate(design.candidates):
            if other.effect.name == cand.effect.name and set(other.joints) & set(cand.joints):
                excluded.add(cj)
        sse_f_cur, sse_h_cur = sse_f, sse_h
        w = 1.0 / np.maximum(sse_f_cur / Nf, 1e-12)

    return selected, steps, skipped, rejected, sel_cols, w


def final_selection(design: Design, sig: Signals, selected, steps, skipped, rejected, sel_cols, w, n_eff,
                    column_filter) -> Selection:
    """Final joint fit of the ``selected`` candidates with refreshed weights: covariance, flags, correction
    (also the refit after the post-selection pruning of :mod:`veloce_pin.diagnosis.ambiguity`)."""
    Nf = design.parts["fit"][3]
    n = design.n
    N = sig.n_samples
    theta, stderr, flags = [], [], []
    correction = np.zeros((N, n))
    if selected:
        th, sse_f, _, Gs, d = fit_columns(design, sel_cols, w)
        w_fin = 1.0 / np.maximum(sse_f / Nf, 1e-12)
        th, sse_f, _, Gs, d = fit_columns(design, sel_cols, w_fin)
        w = w_fin
        p = sel_cols.size
        s2 = float(w @ sse_f) / max(float(np.sum(Nf)) - p, 1)
        inflate = float(np.sum(Nf)) / n_eff
        # a column that is zero on every scored joint (a base parameter of links the scored joints do not carry) has
        # a zero row in the unit-diagonal Gs and no variance to estimate: its parameter stays 0 with stderr 0; the
        # covariance is that of the other columns (dividing pinv's round-off in that row by d^2 ~ 1e-300 overflowed)
        live = np.diag(Gs) > 0
        cov = np.zeros((p, p))
        cov[np.ix_(live, live)] = np.linalg.pinv(Gs[np.ix_(live, live)]) / np.outer(d[live], d[live]) * s2 * inflate
        se_all = np.sqrt(np.clip(np.diag(cov), 0, None))
        pos = 0
        for cand in selected:
            k = cand.cols.size
            t_c, s_c = th[pos:pos + k], se_all[pos:pos + k]
            pos += k
            theta.append(t_c)
            stderr.append(s_c)
            jj = cand.joints[0] if len(cand.joints) == 1 else None
            flags.append(cand.effect.flags(t_c, s_c, jj))
            correction += design.correction(cand, t_c)
    correction_unf = correction if column_filter is None else unfiltered_correction(sig, selected, theta, n)
    return Selection(design.candidates, selected, steps, rejected, theta, stderr, flags, correction, w, n_eff,
                     skipped, correction_unf)


def unfiltered_correction(sig: Signals, selected: Sequence[Candidate], theta: Sequence[np.ndarray],
                          n: int) -> np.ndarray:
    """(N, n) torque [N m] of the selected effects with their fitted parameters, from the effects'
    columns WITHOUT the column filter (the effects evaluated on the filtered q, q', q'' only)."""
    out = np.zeros((sig.n_samples, n))
    for cand, th in zip(selected, theta):
        eff = cand.effect
        if eff.per_joint:
            for j in cand.joints:
                C = np.asarray(eff.columns(sig, j), dtype=float).reshape(sig.n_samples, -1)
                out[:, j] += C @ th
        else:
            B = np.asarray(eff.block(sig), dtype=float)
            out += np.einsum("nja,a->nj", B, th)
    return out


@dataclass
class Sums:
    """A design's sums alone, as :func:`forward_select` reads them: ``parts`` {"fit", "held"} of Gram sums
    (:meth:`Design.gram`), the ``candidates`` and the leave-region-out ``folds`` (None: no pooled score), e.g. those
    of a bootstrap resample or of the residual of effects fixed at refitted values (:func:`shifted_sums`)."""

    parts: dict
    candidates: list
    folds: list | None = None


#: Most selection rounds after a physically consistent refit (:func:`grow_after_physical_refit`). ASSUMPTION: a
#: bound on the work only; the rounds end when a round accepts nothing (3-4 rounds on the real KUKA runs).
MAX_PHYSICAL_ROUNDS = 8


def grow_after_physical_refit(design: Design, sig: Signals, sel: Selection, crit: SelectionCriteria, n_eff: float,
                              column_filter, model, held_is_validation: bool = False) -> tuple[Selection, object]:
    """The selection continued on the residual of its physically consistent refit, until a round accepts nothing:
    (the selection, the :class:`~veloce_pin.diagnosis.physical.PhysicalFit` of exactly that selection or None).

    The forward selection scores candidates with least-squares fits, in which the rigid-body parameters may take
    non-physical values; the written model is the constrained refit (:mod:`veloce_pin.diagnosis.physical`), which
    cannot explain what those values explained (on the real KUKA runs, a spring-like torque of joint 7). So, with
    the selected effects fixed at their refitted values (the residual r - A x_phys, obtained from the Gram matrices:
    b - G x, r'r - 2 b'x + x'G x; on the pooled score each leave-region-out fold's residual is that of the refit
    without the fold's samples, :func:`shifted_folds`), the same greedy selection (same tests, same bounded
    acceptance) is run over the candidates not yet selected; what it accepts joins the selection, the whole
    selection is refitted, and so on. The set only grows, so the rounds end. The steps of round k >= 1 carry
    ``selection_round = k``."""
    from veloce_pin.diagnosis.physical import physical_refit

    rb_model = model if hasattr(model, "standard_parameters") else None
    for k in range(1, MAX_PHYSICAL_ROUNDS + 1):
        sel, pf = _rigid_body_by_refit(design, sig, sel, crit, n_eff, column_filter, rb_model)
        if not sel.selected:
            return sel, None
        pf = pf or physical_refit(design, sel.selected, sel.theta, sel.weights, rb_model, held_is_validation)
        x = np.concatenate(pf.theta)
        cols = np.concatenate([c.cols for c in sel.selected])

        parts = {p: shifted_sums(v, cols, x) for p, v in design.parts.items()}
        folds = design.folds and shifted_folds(design.folds, cols, fold_values(pf, len(design.folds)))
        allowed = {i for i, c in enumerate(design.candidates) if not any(
            c.effect.name == s.effect.name and set(c.joints) & set(s.joints) for s in sel.selected)}
        new, steps, _, rejected, _, _ = forward_select(Sums(parts, design.candidates, folds), crit, n_eff,
                                                       allowed=allowed, bounded=True)
        if not new:
            return replace(sel, rejected=rejected or sel.rejected), pf
        selected = list(sel.selected) + list(new)
        steps = list(sel.steps) + [replace(st, selection_round=k) for st in steps]
        sel = final_selection(design, sig, selected, steps, list(sel.skipped), rejected,
                              np.concatenate([c.cols for c in selected]), sel.weights, n_eff, column_filter)
    return sel, None


def shifted_sums(part: tuple, cols: np.ndarray, x: np.ndarray) -> tuple:
    """A part's sums (:meth:`Design.gram`) for the residual r - A x of the columns ``cols`` with parameters ``x``
    (b - G x, r'r - 2 b'x + x'G x): the residual of effects fixed at refitted values, from the Gram sums."""
    G, b, rr, cnt = part
    Gc = G[:, :, cols]
    return G, b - Gc @ x, rr - 2 * b[:, cols] @ x + np.einsum("a,jab,b->j", x, Gc[:, cols], x), cnt


def fold_values(pf, n_folds: int, slots: Sequence[int] | None = None) -> list[np.ndarray]:
    """Per leave-region-out fold, the values of the refit ``pf`` (a
    :class:`~veloce_pin.diagnosis.physical.PhysicalFit`; ``slots``: which of its candidates, default all) fitted
    WITHOUT the fold's samples (``pf.fold_theta``; its whole-fit values when it has none)."""
    slots = range(len(pf.theta)) if slots is None else slots
    return [np.concatenate([ft[k] for k in slots]) for ft in pf.fold_theta or [pf.theta] * n_folds]


def shifted_folds(folds: list, cols: np.ndarray, xs: Sequence[np.ndarray]) -> list:
    """The leave-region-out folds' sums (``design.folds``) for the residual of the columns ``cols`` at each fold's
    own values ``xs`` (:func:`fold_values`: the refit without the fold's samples), so no region is scored on a
    residual fitted on it."""
    return [(shifted_sums(f, cols, xk), shifted_sums(i, cols, xk)) for (f, i), xk in zip(folds, xs)]


def _rigid_body_by_refit(design: Design, sig: Signals, sel: Selection, crit: SelectionCriteria, n_eff: float,
                         column_filter, model) -> tuple[Selection, object]:
    """The pooled score (``design.folds``): the rigid-body parameters judged by their physically consistent refit,
    (the selection, the refit that accepted them, or None).

    A least-squares fit of the inertial parameters on the fit part minus a region predicts that region badly (many
    parameters, no regularisation), so the step tests seldom accept the rigid-body candidate on the pooled score;
    its written form is the regularised, realisable refit. So a rigid-body candidate the selection left out is
    refitted with it (lambda chosen on the same regions, :func:`veloce_pin.diagnosis.physical.physical_refit`) and
    accepted when the refit's pooled score (its region scores at that lambda plus the tail's, fitted on the whole fit
    part) passes the step's held-out tests against the least-squares pooled score of the selection without it: the
    weighted sum of squares falls, by ``min_heldout_rel_improvement`` on the RMS."""
    from veloce_pin.diagnosis.physical import physical_refit

    rb = [c for c in design.candidates if c.effect.name == "rigid_body_parameters"]
    if not design.folds or model is None or not rb or rb[0] in sel.selected:
        return sel, None
    w, (rr, Nh) = sel.weights, scored_sums(design)
    cols0 = np.concatenate([c.cols for c in sel.selected]) if sel.selected else np.zeros(0, int)
    _, sf0, sse0, _, _ = fit_columns(design, cols0, w) if cols0.size else (None, design.parts["fit"][2], rr, None, None)
    selected = [rb[0]] + list(sel.selected)
    cols = np.concatenate([c.cols for c in selected])
    trial = final_selection(design, sig, selected, list(sel.steps), list(sel.skipped), sel.rejected, cols, w, n_eff,
                            column_filter)
    pf = physical_refit(design, trial.selected, trial.theta, w, model)
    sse1 = pf.scored_sse[pf.lambda_chosen] + _sse(design.parts["held"], cols, np.concatenate(pf.theta))
    rel = 1.0 - np.sqrt(float(w @ sse1) / max(float(w @ sse0), 1e-300))
    if rel < crit.min_heldout_rel_improvement:
        return sel, None
    S0, S1 = float(w @ sf0), float(w @ fit_columns(design, cols, w)[1])
    kp, dof = rb[0].cols.size, n_eff - cols.size
    pval = float(stats.f.sf(((S0 - S1) / kp) / (S1 / dof), kp, dof)) if dof > 0 and S0 > S1 > 0 else 1.0
    step = Step(rb[0], True, np.sqrt(sse0 / Nh), np.sqrt(sse1 / Nh), float(rel), pval,
                f"accepted on the pooled score of its physically consistent refit (lambda = {pf.lambda_chosen:g})")
    return replace(trial, steps=[step] + list(sel.steps)), pf
