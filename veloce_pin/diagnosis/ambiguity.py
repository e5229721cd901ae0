"""Post-selection review of a diagnosis: effects that only absorb another one's shape, and the groups of
candidates the log cannot tell apart.

Runs on the result of :func:`veloce_pin.diagnosis.selection.select_effects` (any nominal model, VELOCE or URDF)
and the candidate columns; it composes with whatever selection produced the accepted set.

Notation: S the accepted candidates, W(T) = sum_j w_j SSE_held,j(T) the weighted held-out sum of squares
left by a joint weighted least-squares fit of the candidate set T on the fit part (the selection's own fit,
weights w_j = 1 / sigma_j^2 of the final selection). A **unit** U is the set of accepted candidates sharing
one effect name (e.g. ``viscous_friction`` on joints 1 and 3), or one accepted block effect.

1. **Absorbed effects (pruning).** An accepted BLOCK candidate c (one parameter set acting on several
   joints, e.g. a payload) is dropped, and reported as absorbed by the stronger accepted effect s, when
   (a) on every joint where it acts together with another accepted effect its fitted torque RMS (held-out
   part) is below :data:`ABSORB_TORQUE_RATIO` times that of the strongest co-acting effect s, (b) removing
   it raises the held-out RMS of its joints by less than :data:`ABSORB_MAX_REL_IMPROVEMENT` (relative), and
   so does it on the joints where it acts alone (or by less than the selection's
   ``min_heldout_abs_improvement_Nm``, :class:`~veloce_pin.diagnosis.selection.SelectionCriteria`), and (c) it
   shares at least one joint with s, and s has no more parameters than c (the shape-mismatch argument is
   about one effect's column: a many-parameter block such as the rigid-body parameters follows its own
   torque). Why: every column is evaluated on FILTERED signals, and on a fast path a strong effect's column
   matches its true torque only to within a few per cent (attenuation of the path's harmonics by the
   filter, bias of velocity-nonlinear columns); a second effect whose torque is a small fraction of it on
   the same joints can be that mismatch, and where it is alone it does not earn its place. Only block
   effects: a block is accepted in a greedy step for its gain summed over all its joints, so it can collect
   small mismatches of several joints at once; a per-joint candidate had to earn its own joint's
   improvement beside the effects already there. Candidates are removed one at a time (the smallest torque
   ratio first), refitting after each removal; the remaining set is refitted with the selection's final fit.
2. **Ambiguity groups.** For each unit U, base B = S minus U, gain_U = W(B) - W(S). A rival R for U is,
   for each other effect name E (a different physical effect): a block variant of E, or the per-joint
   candidates of E on U's joints added greedily (one variant per joint, each addition lowering W by at
   least ``min_heldout_rel_improvement`` on its joint), fitted with B; gain_R = W(B) - W(B + R). R joins
   U's group when

       gain_R >= (1 - HELDOUT_MARGIN) gain_U   and   W(B + R) <= (1 + HELDOUT_MARGIN)^2 W(S),

   that is, R removes nearly as much of the held-out sum of squares as U (within HELDOUT_MARGIN of U's gain: a
   weak U does not make every weak rival "alike") and the held-out RMS left with R is within HELDOUT_MARGIN of
   the RMS left with U (a strong U is not matched by a rival that leaves visibly more); the group reports
   cos theta_min(U, R | B), theta_min the smallest principal angle between the spans of U's and R's columns
   after projecting out the columns of B (weighted fit-part inner product <x, y> = sum_j w_j x_j^T y_j;
   the nominal torque is already subtracted from the residual): the largest canonical correlation. The test
   is on what is LEFT: the log explains the residual (nearly) as well with R. The correlation is the
   reason and is reported; it is not a second test (two collinear column sets leave the same residual
   anyway, and a rival of several per-joint columns reaches a high correlation with a one-parameter block
   effect without fitting better).
   The group reports, per candidate, its held-out improvement 1 - sqrt(W(B + X) / W(B)), its fitted
   parameters, and the correlation of each rival with U.
3. **Undetermined extent.** When a per-joint effect E is named on some joints, the same effect (the same
   variant, e.g. the same Stribeck velocity) on each other joint k is tested for whether the log can tell if
   k has it too. Fitted with S (c_k E's candidate on k, k_p its parameter count, theta_k its estimate, M_k the
   weighted fit-part normal matrix of c_k after projecting out S's columns, s_F = W_fit(S + c_k) / (N_eff - p)
   the selection's F-test scale, p the parameter count of S + c_k), the two statistics of the selection's own
   F-test (:func:`~veloce_pin.diagnosis.selection.select_effects`)

       F_0   = theta_k^T M_k theta_k / (k_p s_F)                       (absence: theta = 0)
       F_ref = (theta_k - theta_j)^T M_k (theta_k - theta_j) / (k_p s_F)   (the size theta_j named on joint j)

   are compared with F_crit = F^-1(1 - alpha; k_p, N_eff - p), alpha of the selection (theta_j the named size
   closest to theta_k in that metric). Joint k is
   UNDETERMINED when both F_0 < F_crit and F_ref < F_crit for a named joint j: absence and the named size are
   both inside the selection's confidence region, so "not named" on k is not "not there". It is reported as a
   group of kind ``"undetermined"`` on joint k, candidates ``["none", E]`` (no extra constant: the selection's
   alpha and N_eff). A joint where the named size would have been detected (F_ref >= F_crit) stays silent.
   The group's ``test`` also gives what an experiment must raise to decide it
   (:class:`veloce_pin.identification.separation.PresenceTest`): F_named = theta_j^T M_k theta_j / (k_p s_F),
   the F statistic the named size would produce on joint k if it were the truth (its noncentrality / k_p), and
   E_named = theta_j^T M_k theta_j dt / w_k [N^2 m^2 s], the integral over the fit part of the squared torque of
   the named size on joint k left after projecting out S's columns (dt the sample period): F_named per unit of
   E_named is the log's noise scale, so a log adding E_new raises it to F_named (1 + E_new / E_named).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from veloce_pin.diagnosis.selection import Design, Selection, SelectionCriteria, final_selection, fit_columns
from veloce_pin.exceptions import ArgumentError
from veloce_pin.measurement.signals import Signals

__all__ = ["HELDOUT_MARGIN", "COLLINEAR_COS", "ABSORB_TORQUE_RATIO", "ABSORB_MAX_REL_IMPROVEMENT", "NO_EFFECT",
           "AmbiguityGroup",
           "Review", "review_selection", "canonical_cosine"]

#: A rival removing nearly as much held-out sum of squares as the accepted unit (within this fraction of its gain)
#: AND leaving a held-out RMS within this relative margin of the RMS the accepted unit leaves is indistinguishable
#: on the log (ASSUMED 0.1: a tenth is within what a different noise realisation or held-out tail moves them by).
HELDOUT_MARGIN = 0.1
#: Cosine of the smallest principal angle above which the report calls two effects' columns collinear (ASSUMED
#: 0.99, about 8 degrees: a torque offset and a gravity first moment g cos(q) on a joint that moves by +-0.2 rad
#: are at cos > 0.999); a label in the report, not a membership test (module doc).
COLLINEAR_COS = 0.99
#: Torque ratio below which an accepted effect sharing a joint with a stronger one is taken as absorbing that
#: effect's shape mismatch (ASSUMED 0.2, module doc, item 1).
ABSORB_TORQUE_RATIO = 0.2
#: Relative held-out RMS increase (on all its joints, and on those where it acts alone) below which removing a weak
#: co-acting effect counts as costing nothing (ASSUMED 0.10, 5 x the selection's 2 %: an effect weak where a stronger
#: one acts must show a clear gain of its own to be named; a small per-joint friction term beside a large rigid-body
#: torque that removes most of its joint's residual keeps its name).
ABSORB_MAX_REL_IMPROVEMENT = 0.10


#: Candidate name of "no such effect" in a group of kind ``"undetermined"`` (module doc, item 3).
NO_EFFECT = "none"


@dataclass
class AmbiguityGroup:
    """Candidates the log cannot tell apart: ``accepted`` (the unit the selection named) and its rivals."""

    joints: tuple[int, ...]  # 1-based joints of the accepted unit
    accepted: str  # effect name named by the selection
    candidates: list[str]  # effect names, accepted first
    labels: dict  # name -> "effect on joints ..." (the candidate set of each name)
    correlation: float  # smallest cos(theta_min) between the accepted unit and a rival (all rivals are >= it)
    correlations: dict  # rival name -> cos(theta_min) with the accepted unit
    heldout_improvement: dict  # name -> 1 - sqrt(W(B + X) / W(B)) [-] ("undetermined": on joint k, per joint)
    parameters: dict  # name -> {parameter label: value}
    rival_joints: dict  # name -> 1-based joints of the rival's candidates
    kind: str = "rivals"  # "rivals" (item 2 of the module doc) or "undetermined" (item 3)
    named_joints: tuple[int, ...] = ()  # "undetermined": 1-based joints where the effect is named
    test: dict = field(default_factory=dict)  # "undetermined": F_0, F_ref, F_crit, alpha, reference joint, stderr

    def to_json(self) -> dict:
        return {"joints": list(self.joints), "candidates": list(self.candidates), "accepted": self.accepted,
                "labels": dict(self.labels), "correlation": self.correlation, "correlations": dict(self.correlations),
                "heldout_improvement": dict(self.heldout_improvement), "parameters": dict(self.parameters),
                "rival_joints": {k: list(v) for k, v in self.rival_joints.items()}, "kind": self.kind,
                "named_joints": list(self.named_joints), "test": dict(self.test)}

    def line(self) -> str:
        """The one text line of the group."""
        j = ",".join(map(str, self.joints))
        if self.kind == "undetermined":
            e, t = self.candidates[1], self.test
            nj = ",".join(map(str, self.named_joints))
            par = ", ".join(f"{k} = {v:.4g}" for k, v in self.parameters[e].items())
            return (f"UNDETERMINED on joint {j}: {e} is named on joint{'s' if len(self.named_joints) > 1 else ''} "
                    f"{nj}; the log cannot show whether joint {j} has it too (fitted there {par}, held-out "
                    f"improvement {100 * self.heldout_improvement[e]:.0f} %; absence F = {t['F_0']:.3g} and the "
                    f"size named on joint {t['reference_joint']} F = {t['F_ref']:.3g} both below "
                    f"F_crit = {t['F_crit']:.3g} at alpha = {t['alpha']:g}); a log that excites it more on "
                    f"joint {j} decides it (`veloce-pin diagnose ... --suggest-experiment TRAJ.csv` designs it)")
        imp = ", ".join(f"{n} {100 * self.heldout_improvement[n]:.0f} %" for n in self.candidates)
        return (f"AMBIGUOUS on joint{'s' if len(self.joints) > 1 else ''} {j}: {' | '.join(self.candidates)} explain "
                f"the residual alike (held-out improvement {imp}; correlation of the torque signatures "
                f"{self.correlation:.4f}); `veloce-pin excite --separate {self.candidates[0]} {self.candidates[1]} "
                f"--joints {' '.join(map(str, self.joints))}` designs the experiment that separates them")


@dataclass
class Review:
    """Result of :func:`review_selection`: the pruned selection, what was absorbed, the ambiguity groups."""

    selection: Selection
    absorbed: list[dict] = field(default_factory=list)
    groups: list[AmbiguityGroup] = field(default_factory=list)
    criterion: dict = field(default_factory=dict)

    def to_json(self) -> list[dict]:
        return [g.to_json() for g in self.groups]


def canonical_cosine(design: Design, w: np.ndarray, other_cols, a_cols, b_cols) -> float:
    """cos of the smallest principal angle between span(A) and span(B) after projecting out span(O) in the
    weighted fit-part inner product (module doc); 0 if either part vanishes after the projection."""
    Gf = design.parts["fit"][0]
    O, A, B = (np.asarray(x, dtype=int) for x in (other_cols, a_cols, b_cols))
    cols = np.concatenate([O, A, B])
    G = np.einsum("j,jab->ab", w, Gf[:, cols][:, :, cols])
    d = np.sqrt(np.clip(np.diag(G), 1e-300, None))
    G = G / np.outer(d, d)
    m, a = O.size, A.size
    if m:
        G = G[m:, m:] - G[:m, m:].T @ np.linalg.lstsq(G[:m, :m], G[:m, m:], rcond=1e-12)[0]
    Gaa, Gbb, Gab = G[:a, :a], G[a:, a:], G[:a, a:]

    def inv_sqrt(M):
        ev, V = np.linalg.eigh(0.5 * (M + M.T))
        keep = ev > 1e-12 * max(ev.max(), 1e-300)
        return V[:, keep] / np.sqrt(ev[keep])

    Ia, Ib = inv_sqrt(Gaa), inv_sqrt(Gbb)
    if Ia.size == 0 or Ib.size == 0:
        return 0.0
    s = np.linalg.svd(Ia.T @ Gab @ Ib, compute_uv=False)
    return float(min(s.max(), 1.0))


class _Scorer:
    def __init__(self, design: Design, w: np.ndarray):
        self.design, self.w = design, w
        self.C = design.candidates

    def cols(self, ii) -> np.ndarray:
        return np.concatenate([self.C[i].cols for i in ii]) if len(ii) else np.zeros(0, int)

    def fit(self, ii):
        """(theta, per-joint held-out SSE) of the candidate indices ``ii``."""
        if not len(ii):
            return np.zeros(0), self.design.parts["held"][2].copy()
        th, _, sh, _, _ = fit_columns(self.design, self.cols(ii), self.w)
        return th, sh

    def W(self, ii) -> float:
        return float(self.w @ self.fit(ii)[1])

    def params(self, ii, base) -> dict:
        """Fitted parameters of the candidates ``ii`` when fitted together with ``base``."""
        th, _ = self.fit(list(base) + list(ii))
        out, pos = {}, self.cols(base).size
        for i in ii:
            c = self.C[i]
            for pn in c.effect.param_names:
                out[f"{pn} (joint{'s' if len(c.joints) > 1 else ''} {','.join(str(j + 1) for j in c.joints)})"] = \
                    float(th[pos])
                pos += 1
        return out


def review_selection(selection: Selection, residual_Nm: np.ndarray, sig: Signals, fit_idx: np.ndarray,
                     heldout_idx: np.ndarray, criteria: SelectionCriteria | None = None, column_filter=None,
                     sample_mask: np.ndarray | None = None, prune: bool = True) -> Review:
    """Prune absorbed effects and report the ambiguity groups of ``selection`` (module doc).

    The arguments are those :func:`veloce_pin.diagnosis.selection.select_effects` was called with (the candidate
    columns are rebuilt from ``selection.candidates``' effects, in the same order). ``prune``: drop absorbed
    effects (item 1; False reports the groups of the selection as it is).
    """
    crit = criteria or SelectionCriteria()
    effects = []
    for c in selection.candidates:
        if not any(c.effect is e for e in effects):
            effects.append(c.effect)
    design = Design(np.asarray(residual_Nm, dtype=float), sig, np.asarray(fit_idx), np.asarray(heldout_idx),
                    effects, column_filter, sample_mask)
    if len(design.candidates) != len(selection.candidates):
        raise ArgumentError("review_selection: the candidates do not match the selection's")
    index = {id(c): i for i, c in enumerate(selection.candidates)}
    S = [index[id(c)] for c in selection.selected]
    sc = _Scorer(design, np.asarray(selection.weights, dtype=float))
    C = design.candidates
    Nh = design.parts["held"][3]
    absorbed: list[dict] = []
    while prune and len(S) > 1:
        th, _ = sc.fit(S)
        tq, pos = [], 0
        for i in S:
            k = C[i].cols.size
            tq.append(np.sqrt(np.mean(design.correction(C[i], th[pos:pos + k])[heldout_idx] ** 2, axis=0)))
            pos += k
        worst = None
        for a, i in enumerate(S):
            if C[i].effect.per_joint:
                continue  # only block effects are reviewed for absorption (module doc, item 1)
            shared, ratio, partner = [], 0.0, None
            for j in C[i].joints:
                others = [(tq[b][j], S[b]) for b in range(len(S)) if b != a and j in C[S[b]].joints
                          and C[S[b]].effect.n_params <= C[i].effect.n_params]
                if others:
                    t_s, s_i = max(others)
                    shared.append(j)
                    rj = tq[a][j] / max(t_s, 1e-300)
                    if rj >= ratio:
                        ratio, partner = rj, s_i
            if not shared or ratio >= ABSORB_TORQUE_RATIO:
                continue
            alone = [j for j in C[i].joints if j not in shared]
            rest = [x for x in S if x != i]
            sh_with, sh_without = sc.fit(S)[1], sc.fit(rest)[1]
            J = list(C[i].joints)
            rel_all = 1.0 - np.sqrt(sh_with[J].sum() / max(sh_without[J].sum(), 1e-300))
            if rel_all >= ABSORB_MAX_REL_IMPROVEMENT:
                continue
            if alone:
                rel = 1.0 - np.sqrt(sh_with[alone].sum() / max(sh_without[alone].sum(), 1e-300))
                abs_gain = float(np.sqrt(np.mean(sh_without[alone] / Nh[alone]))
                                 - np.sqrt(np.mean(sh_with[alone] / Nh[alone])))
                if rel >= ABSORB_MAX_REL_IMPROVEMENT and abs_gain >= crit.min_heldout_abs_improvement_Nm:
                    continue
            if worst is None or ratio < worst[0]:
                worst = (ratio, i, partner, shared)
        if worst is None:
            break
        ratio, i, partner, shared = worst
        absorbed.append({"effect": C[i].effect.name, "joints": [j + 1 for j in C[i].joints], "label": C[i].label,
                         "absorbed_by": C[partner].label, "torque_ratio": float(ratio),
                         "shared_joints": [j + 1 for j in shared],
                         "reason": f"torque {100 * ratio:.0f} % of {C[partner].label}'s on the shared joint(s) "
                                   f"(< {100 * ABSORB_TORQUE_RATIO:.0f} %), no gain of its own elsewhere"})
        S = [x for x in S if x != i]
    if absorbed:
        kept = {id(selection.candidates[i]) for i in S}
        steps = [st for st in selection.steps if id(st.candidate) in kept]
        kept_c = [selection.candidates[i] for i in S]
        sel_cols = np.concatenate([c.cols for c in kept_c]) if kept_c else np.zeros(0, int)
        sel = final_selection(design, sig, kept_c, steps, list(selection.skipped), selection.rejected, sel_cols,
                              selection.weights, selection.n_eff, column_filter)
        sc = _Scorer(design, np.asarray(sel.weights, dtype=float))
    else:
        sel = selection
    groups = _groups(sc, S, crit)
    groups += _undetermined(sc, S, crit, float(sel.n_eff))
    criterion = {"heldout_margin": HELDOUT_MARGIN, "collinear_cos": COLLINEAR_COS,
                 "absorb_torque_ratio": ABSORB_TORQUE_RATIO,
                 "absorb_max_rel_improvement": ABSORB_MAX_REL_IMPROVEMENT,
                 "meaning": "a rival joins an accepted effect's group if, fitted with the other accepted effects, "
                            "it removes at least (1 - heldout_margin) of the weighted held-out sum of squares the "
                            "accepted effect removes and leaves a weighted held-out RMS within heldout_margin of the "
                            "one the accepted effect leaves; correlation = cosine of the smallest principal angle "
                            "between their columns after projecting out the other accepted effects (collinear above "
                            "collinear_cos); an accepted effect is absorbed (dropped) if its torque is < "
                            "absorb_torque_ratio times a stronger co-acting effect's on every shared joint and it "
                            "gains < absorb_max_rel_improvement on its joints"}
    return Review(sel, absorbed, groups, criterion)


def _groups(sc: _Scorer, S: list[int], crit: SelectionCriteria) -> list[AmbiguityGroup]:
    C = sc.C
    units: dict = {}
    for i in S:
        key = C[i].effect.name if C[i].effect.per_joint else ("block", i)
        units.setdefault(key, []).append(i)
    out = []
    selected_names = {C[i].effect.name for i in S}
    for U in units.values():
        name = C[U[0]].effect.name
        B = [i for i in S if i not in U]
        WB, WS = sc.W(B), sc.W(S)
        gain_U = WB - WS
        if gain_U <= 0:
            continue
        UJ = sorted({j for i in U for j in C[i].joints})
        ucols = sc.cols(U)
        bcols = sc.cols(B)
        rivals = {}
        by_name: dict = {}
        for ri, rc in enumerate(C):
            if ri in S or rc.effect.name == name or not set(rc.joints) & set(UJ):
                continue
            by_name.setdefault(rc.effect.name, []).append(ri)
        for rname, members in by_name.items():
            if rname in selected_names and any(set(C[m].joints) & set(C[s].joints) for m in members for s in S
                                               if C[s].effect.name == rname):
                members = [m for m in members if not any(set(C[m].joints) & set(C[s].joints) for s in S
                                                         if C[s].effect.name == rname)]
            best = None
            for m in members:
                if not C[m].effect.per_joint:
                    g = WB - sc.W(B + [m])
                    if best is None or g > best[0]:
                        best = (g, [m])
            per = [m for m in members if C[m].effect.per_joint]
            R, WR = [], WB
            sh_cur = sc.fit(B)[1]
            while True:
                step = None
                for m in per:
                    if m in R or any(set(C[m].joints) & set(C[x].joints) for x in R):
                        continue
                    _, sh = sc.fit(B + R + [m])
                    j = C[m].joints[0]
                    rel = 1.0 - np.sqrt(sh[j] / sh_cur[j]) if sh_cur[j] > 0 else 0.0  # nothing left: no gain
                    Wm = float(sc.w @ sh)
                    if rel >= crit.min_heldout_rel_improvement and Wm < WR and (step is None or Wm < step[0]):
                        step = (Wm, m, sh)
                if step is None:
                    break
                WR, m, sh_cur = step
                R.append(m)
            if R and (best is None or WB - WR > best[0]):
                best = (WB - WR, R)
            if best is None or best[0] <= 0:
                continue
            g, R = best
            cos = canonical_cosine(sc.design, sc.w, bcols, ucols, sc.cols(R))
            if g >= (1.0 - HELDOUT_MARGIN) * gain_U and WB - g <= (1.0 + HELDOUT_MARGIN) ** 2 * WS:
                rivals[rname] = (g, R, cos)
        if not rivals:
            continue

        def imp(g):
            return float(1.0 - np.sqrt(max(WB - g, 0.0) / max(WB, 1e-300)))

        order = sorted(rivals, key=lambda k: -rivals[k][0])
        names = [name] + order
        labels = {name: "; ".join(C[i].label for i in U)}
        labels.update({k: "; ".join(C[i].label for i in rivals[k][1]) for k in order})
        out.append(AmbiguityGroup(
            joints=tuple(j + 1 for j in UJ), accepted=name, candidates=names, labels=labels,
            correlation=float(min(rivals[k][2] for k in order)),
            correlations={k: float(rivals[k][2]) for k in order},
            heldout_improvement={name: imp(gain_U), **{k: imp(rivals[k][0]) for k in order}},
            parameters={name: sc.params(U, B), **{k: sc.params(rivals[k][1], B) for k in order}},
            rival_joints={k: tuple(sorted({j + 1 for i in rivals[k][1] for j in C[i].joints})) for k in order}))
    return out


def _undetermined(sc: _Scorer, S: list[int], crit: SelectionCriteria, n_eff: float) -> list[AmbiguityGroup]:
    """Groups of kind ``"undetermined"`` (module doc, item 3): a per-joint effect named on some joints whose
    presence on another joint the log can neither confirm nor exclude."""
    C, w = sc.C, sc.w
    Gf = sc.design.parts["fit"][0]
    th_S, _ = sc.fit(S)
    pos, theta = 0, {}
    for i in S:
        k = C[i].cols.size
        theta[i] = th_S[pos:pos + k]
        pos += k
    named: dict = {}
    for i in S:
        if C[i].effect.per_joint:
            named.setdefault(C[i].effect.name, []).append(i)
    out = []
    sh_S = sc.fit(S)[1]
    scols = sc.cols(S)
    for name, U in named.items():
        UJ = {C[i].joints[0] for i in U}
        for ci, c in enumerate(C):
            if ci in S or c.effect.name != name or c.joints[0] in UJ:
                continue
            refs = [i for i in U if C[i].effect is c.effect]  # the same variant (e.g. Stribeck velocity)
            if not refs:
                continue
            th, sse_f, sse_h, _, _ = fit_columns(sc.design, np.concatenate([scols, c.cols]), w)
            kp, p = c.cols.size, scols.size + c.cols.size
            dof = n_eff - p
            if dof <= 0:
                continue
            cols = np.concatenate([scols, c.cols])
            G = np.einsum("j,jab->ab", w, Gf[:, cols][:, :, cols])
            m = scols.size
            M = G[m:, m:] - (G[m:, :m] @ np.linalg.lstsq(G[:m, :m], G[:m, m:], rcond=1e-12)[0] if m else 0.0)
            if not np.all(np.linalg.eigvalsh(0.5 * (M + M.T)) > 1e-12 * max(np.abs(np.diag(G)).max(), 1e-300)):
                continue  # not identifiable beside S: another question (the selection skips it as collinear)
            s_F = float(w @ sse_f) / dof
            tk = th[m:]
            f_crit = float(stats.f.isf(crit.alpha, kp, dof))
            f0 = float(tk @ M @ tk) / (kp * s_F)
            fr, jref = min((float((tk - theta[i]) @ M @ (tk - theta[i])) / (kp * s_F), i) for i in refs)
            if not (f0 < f_crit and fr < f_crit):
                continue
            q_named = float(theta[jref] @ M @ theta[jref])
            dt_s = float(np.median(np.diff(sc.design.t_s)))
            jk = c.joints[0] + 1
            se = np.sqrt(np.clip(np.diag(np.linalg.pinv(M)), 0.0, None) * s_F)
            jj = c.joints[0]
            rel = float(1.0 - np.sqrt(sse_h[jj] / max(sh_S[jj], 1e-300)))  # on joint k, as the selection scores it
            out.append(AmbiguityGroup(
                joints=(jk,), accepted=NO_EFFECT, candidates=[NO_EFFECT, name],
                labels={NO_EFFECT: f"no {name} on joint {jk} (the selection)", name: c.label},
                correlation=canonical_cosine(sc.design, w, np.zeros(0, int), c.cols, scols) if m else 0.0,
                correlations={name: canonical_cosine(sc.design, w, np.zeros(0, int), c.cols, scols) if m else 0.0},
                heldout_improvement={NO_EFFECT: 0.0, name: rel},
                parameters={NO_EFFECT: {}, name: sc.params([ci], S)},
                rival_joints={name: (jk,)}, kind="undetermined",
                named_joints=tuple(sorted(j + 1 for j in UJ)),
                test={"F_0": f0, "F_ref": fr, "F_crit": f_crit, "alpha": float(crit.alpha), "dof": float(dof),
                      "reference_joint": C[jref].joints[0] + 1,
                      "F_named": q_named / (kp * s_F),
                      "energy_named_Nm2s": q_named / w[c.joints[0]] * dt_s,
                      "reference_parameters": {pn: float(v) for pn, v in zip(c.effect.param_names, theta[jref])},
                      "stderr": {pn: float(v) for pn, v in zip(c.effect.param_names, se)}}))
    return out
