"""Stable naming of effects: a block bootstrap over time of the forward selection.

One forward selection (:func:`veloce_pin.diagnosis.selection.select_effects`) is a sequence of hard decisions on one
realisation of the noise and of the unmodelled dynamics: two repeats of one motion can name different effects when
several candidates explain nearly the same part of the residual. An effect is therefore named only if the selection
picks it on most resamples of the log.

Block bootstrap. The fit part and the held-out part are each cut into consecutive blocks of ``block_s`` [s]
(default :data:`BOOTSTRAP_BLOCK_S`, about 1 s: much longer than the decorrelation time of the filtered residual,
so the correlation between neighbouring samples is kept inside a block). A resample draws, separately in each part,
as many blocks as the part has, uniformly with replacement; block b drawn c_b times contributes c_b times its
per-joint Gram matrices,

    G_j* = sum_b c_b A_jb^T A_jb,   b_j* = sum_b c_b A_jb^T r_jb,   (r^T r)_j* = sum_b c_b r_jb^T r_jb,

so a resample costs no column evaluation: the candidate columns are built once, and the greedy selection alone
is re-run on (G*, b*, r^T r*) with the same criteria and the same N_eff (the resample covers the same duration),
its identifiability test with one pseudo-inverse per step (``selection.forward_select(fast=True)``).

Score of the resamples: that of the diagnosis (``engine.diagnose(score=...)``). On the pooled score (the tail pooled
with leave-region-out on the fit part, the default of the physically consistent route) every fold's sums are
resampled the same way: per block b of the fit part (sums F_b) and region k, the sums of b's samples inside the
region (I_bk) and of those the region's fit leaves out (L_bk), so fold k of a resample is fitted on sum_b c_b (F_b -
L_bk) and scored on sum_b c_b I_bk. Every sample of the resample is then scored by a fit that did not see it, as in
the one-shot selection, and a candidate is named for what it predicts over the whole log, not over a tail of a few
blocks. The rigid-body parameters are not voted on the pooled score: a least-squares fit of tens of inertial
parameters without one region predicts that region badly, so the step tests would seldom accept them in any
resample. Whether they are named is decided on the whole log as the one-shot route decides it
(``selection.grow_after_physical_refit``: their physically consistent refit's pooled score). Their values are fixed
at the physically consistent refit of the rigid body with the reference effects :data:`REFERENCE_EFFECTS` on every
joint (the standard joint-space identification model; weights 1 / sigma_j^2 of that model's own least-squares
residual), not with the one-shot selection's effects and weights: those are the hard decisions the bootstrap is
there to average, and a rigid body refitted with them would carry them into every resample. The resamples vote on
the other candidates on the residual left by those values, each fold on that of the refit without the fold's
samples (JSON: the rigid body comes first in ``selection_frequency``, named, with no frequency).
On the physically consistent route the resamples apply the one-shot route's bounded acceptance (a candidate whose
own fitted value lies below its physical bound is not accepted).

Frequency. For each (effect name, joints) — the grid variants of an effect (Stribeck velocity, ripple period) count
as one effect — the selection frequency is the fraction of resamples that select it.

Families of interchangeable laws, decided on the log itself. Two effects on one joint are interchangeable when
the log cannot tell their columns apart once the shared effects are fitted: with A and B the weighted, stacked
columns of two candidates on joint j (fit part, the one-shot selection's weights 1 / sigma_j^2) after projecting
out the columns of the named effects acting on several joints (the shared background, e.g. the rigid-body
parameters: a torque-gain or actuator-inertia column is judged by what the background leaves of it), their
first canonical correlation

    rho(A, B) = sigma_max( (A^T A)^-1/2 A^T B (B^T B)^-1/2 )   (the cosine of the smallest angle between spans)

is computed for every pair of variants; two effects are linked when the largest rho over their variants is
>= :data:`FAMILY_CORRELATION`, or when both are laws of one phenomenon (:data:`PHENOMENA`: Coulomb friction and the
Stribeck excess, the high- and low-speed laws of a joint's dry friction, whose columns correlate little on a joint
that moves fast most of the time), and a family is a connected component of the links on a joint (a single effect
is its own family; an effect acting on several joints is always its own family). A resample selects a family
when it selects any member. The resamples split their votes between the members of a family (which member a
resample picks is a coin toss on near-identical columns), so the family's frequency is what decides.

Named: a family whose frequency is significantly above one half, f >= :func:`naming_threshold` (n_resamples) =
1/2 + z sqrt(1/4 / n_resamples) (z = :data:`NAMING_Z`: the one-sided test against f = 1/2 with the binomial
standard error of a frequency from n_resamples resamples). It names k members, k the number of members the
resamples select together (the largest k such that >= k members are selected in at least that fraction of the
resamples; e.g. Coulomb and viscous friction both present), in the order of :func:`_ranked`: repeatedly, of the
members left, the simplest law (the fewest parameters, then the first in the candidate list: the library lists
the simplest laws first, Coulomb, viscous, offset, Stribeck, actuator inertia, torque gain, ripple) among those
the resamples do not select significantly less often than the most selected one. "Significantly" is a paired
sign test over the resamples: with a the resamples that select the top member and not m, b those that select m
and not the top one, m is tied when a - b <= z sqrt(a + b). A member the resamples clearly prefer (a torque gain
picked in 90 % of them against an actuator inertia in 0 %) is named, and a coin toss between near-identical
columns goes to the simplest law by a rule that does not depend on the noise, so two repeats of one motion name
the same law; comparing each member with one half instead, as a threshold on its own frequency, would let two
members at 0.6 and 0.7 decide differently on two repeats.
On the named effect, its variant is the one the resamples pick most often (a tie goes to the one-shot
selection's variant, then to the grid order). The named effects are then fitted jointly on all fit samples,
ordered greedily by the selection's score (:func:`selection.forward_select` with ``force``), so the steps report
what each adds.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from veloce_pin.diagnosis import engine
from veloce_pin.diagnosis.effects import Effect
from veloce_pin.diagnosis.selection import (
    Candidate,
    Design,
    Selection,
    SelectionCriteria,
    Sums,
    effective_samples,
    final_selection,
    fold_values,
    forward_select,
    grow_after_physical_refit,
    shifted_folds,
    shifted_sums,
)
from veloce_pin.exceptions import ArgumentError
from veloce_pin.measurement.signals import Signals

#: Bootstrap block length [s]. ASSUMPTION: about 1 s, 20 times the default decorrelation time of the filtered
#: residual (the 50 ms filter window), so resampled blocks are nearly independent, and short enough that a log of
#: tens of seconds gives tens of blocks to resample.
BOOTSTRAP_BLOCK_S = 1.0
#: Number of bootstrap resamples. ASSUMPTION: 30 gives a selection frequency with a standard error of at most
#: sqrt(0.25 / 30) = 0.09 at a cost of 30 re-selections (each as long as the plain selection loop).
BOOTSTRAP_RESAMPLES = 30
#: Seed of the resampling (a fixed seed: the same log gives the same named set).
BOOTSTRAP_SEED = 0
#: z of the naming test (:func:`naming_threshold`). ASSUMPTION: 1.645, the one-sided 95 % quantile of the normal
#: law: a family is named when its selection frequency exceeds one half by more than the Monte-Carlo error of a
#: frequency estimated from the resamples.
NAMING_Z = 1.645
#: Smallest first canonical correlation [-] of two effects' columns (after the shared background is projected
#: out) for them to be one family (module doc). ASSUMPTION: 1/sqrt(2) = 0.707, i.e. rho^2 >= 1/2: more than half
#: of the squared norm of one effect's (unit) column is a multiple of the other's, the two are more alike than
#: different.
FAMILY_CORRELATION = math.sqrt(0.5)
#: Effects fitted with the rigid body, on every joint that has them, for the rigid-body values the pooled
#: resamples are fixed at (module doc). ASSUMPTION: per-joint Coulomb and viscous friction and a torque offset, the
#: standard model of joint-space dynamic identification: what every joint of a geared arm has, whatever else the
#: log shows.
REFERENCE_EFFECTS = ("coulomb_friction", "viscous_friction", "torque_offset")
#: Effects that are laws of one phenomenon, one family on every joint whatever their columns' correlation (module
#: doc). ASSUMPTION: Coulomb friction and the Stribeck excess, the two laws of a joint's dry friction. The Stribeck
#: column is the Coulomb column restricted to low speed (exp(-(dq/v_s)^2) tanh(dq/eps)): a resample that finds dry
#: friction on a joint fits it with the one law or the other according to where in speed its blocks show it, so the
#: resamples split their votes between two effects that answer one question, whether the joint has dry friction.
PHENOMENA = (("coulomb_friction", "stribeck_friction"),)


def naming_threshold(n_resamples: int) -> float:
    """Smallest selection frequency [-] of a named family: 1/2 + :data:`NAMING_Z` sqrt(1/4 / n_resamples) (the
    frequency is significantly above one half), at most 1."""
    return min(1.0, 0.5 + NAMING_Z * math.sqrt(0.25 / n_resamples))


#: The naming threshold of the default number of resamples (:func:`naming_threshold`).
NAMING_THRESHOLD = naming_threshold(BOOTSTRAP_RESAMPLES)


@dataclass(frozen=True)
class Bootstrap:
    """Settings of the block bootstrap (module doc)."""

    n_resamples: int = BOOTSTRAP_RESAMPLES
    block_s: float = BOOTSTRAP_BLOCK_S
    seed: int = BOOTSTRAP_SEED
    threshold: float | None = None  # None: naming_threshold(n_resamples)
    family_correlation: float = FAMILY_CORRELATION
    phenomena: tuple[tuple[str, ...], ...] = PHENOMENA  # effect names always one family on a joint (module doc)

    @property
    def naming_threshold(self) -> float:
        return naming_threshold(self.n_resamples) if self.threshold is None else self.threshold


Key = tuple[str, tuple[int, ...]]  # (effect name, 0-based joints)


@dataclass
class StableSelection:
    """Result of :func:`select_stable`."""

    selection: Selection  # the named effects, fitted jointly (least squares)
    one_shot: Selection  # the one-shot selection on all samples (what diagnose names without stable)
    frequency: dict[Key, float]  # (effect name, 0-based joints) -> selection frequency
    named: list[Candidate]
    design: object  # the engine's design (candidate columns and Gram matrices), for refits
    bootstrap: Bootstrap
    n_blocks: tuple[int, int]  # blocks in the fit and held-out parts
    elapsed_s: float = 0.0
    variant_counts: dict[int, int] = field(default_factory=dict)  # candidate index -> resamples selecting it
    families: list[tuple[Key, ...]] = field(default_factory=list)  # module doc; members in candidate order
    family_frequency: dict[tuple[Key, ...], float] = field(default_factory=dict)  # family -> selection frequency
    fixed: list[Key] = field(default_factory=list)  # decided on the whole log, not voted (module doc)

    def frequency_json(self) -> list[dict]:
        """``selection_frequency``: one entry per (effect, joints) selected at least once or in a named family, most
        frequent family first: its own ``frequency``, its family (``family``: the members' names on the same
        joints, itself included) and the family's ``family_frequency``; ``named``: it is the family's named law.
        An effect decided on the whole log (``fixed``: the rigid body on the pooled score) comes first, named, with
        no frequency (None) and ``decided_on`` saying how."""
        named = {_key(c) for c in self.named}
        fam_of = {k: f for f in self.families for k in f}
        rows = [{"effect": k[0], "joints": [j + 1 for j in k[1]], "frequency": None, "named": True, "family": [k[0]],
                 "family_frequency": None,
                 "decided_on": "the whole log, by the pooled score of its physically consistent refit; its values "
                               "those of its refit with " + ", ".join(REFERENCE_EFFECTS) + " on every joint"}
                for k in self.fixed]
        voted = []
        for k in sorted((set(self.frequency) | named) - set(self.fixed)):
            f = fam_of.get(k, (k,))
            voted.append({"effect": k[0], "joints": [j + 1 for j in k[1]], "frequency": float(self.frequency.get(k, 0)),
                          "named": k in named, "family": [m[0] for m in f],
                          "family_frequency": float(self.family_frequency.get(f, self.frequency.get(k, 0)))})
        voted.sort(key=lambda r: (-r["family_frequency"], -r["frequency"], r["effect"], r["joints"]))
        return rows + voted

    def method_json(self) -> dict:
        b = self.bootstrap
        thr = b.naming_threshold
        return {"n_resamples": b.n_resamples, "block_s": b.block_s, "seed": b.seed, "threshold": thr,
                "family_correlation": b.family_correlation, "phenomena": [list(p) for p in b.phenomena],
                "blocks_fit": self.n_blocks[0], "blocks_heldout": self.n_blocks[1],
                "one_shot_named": sorted([c.effect.name, [j + 1 for j in c.joints]] for c in self.one_shot.selected),
                "meaning": f"block bootstrap over time ({b.block_s:g} s blocks of the fit and held-out parts, "
                           f"{b.n_resamples} resamples with replacement, seed {b.seed}); the selection is re-run on "
                           f"each resample; effects of one joint whose columns have a canonical correlation >= "
                           f"{b.family_correlation:g} (shared effects projected out), or laws of one phenomenon "
                           f"({'; '.join(', '.join(p) for p in b.phenomena) or 'none'}), are one family, and a family "
                           f"selected in >= {100 * thr:.0f} % of the resamples names the laws the resamples prefer "
                           f"(a tie in a paired sign test goes to the simplest law); scored on "
                           + (f"the tail pooled with leave-region-out on the fit part, the rigid body decided on the "
                              f"whole log and fixed at its refit with {', '.join(REFERENCE_EFFECTS)}"
                              if self.design.folds else "the held-out part"),
                "score": "pooled" if self.design.folds else "heldout",
                "elapsed_s": self.elapsed_s}


def named_families(st: StableSelection) -> set[tuple[Key, ...]]:
    """The families of ``st`` whose selection frequency reaches the naming threshold."""
    thr = st.bootstrap.naming_threshold
    return {f for f in st.families if st.family_frequency.get(f, 0.0) >= thr}


def time_blocks(t_s: np.ndarray, idx: np.ndarray, block_s: float) -> list[np.ndarray]:
    """``idx`` cut into consecutive blocks of ``block_s`` [s] (a last block shorter than half is merged)."""
    if idx.size == 0:
        return []
    ids = np.floor((t_s[idx] - t_s[idx[0]]) / block_s).astype(int)
    out = [idx[ids == b] for b in np.unique(ids)]
    if len(out) > 1 and t_s[out[-1][-1]] - t_s[out[-1][0]] < 0.5 * block_s:
        tail = out.pop()
        out[-1] = np.concatenate([out[-1], tail])
    return out


class _BlockGrams:
    """Per-block, per-joint Gram matrices of one part of a design (only the columns touching each joint)."""

    def __init__(self, design, blocks: Sequence[np.ndarray]):
        n, r, mask = design.n, design.residual, design.sample_mask
        self.K, self.touch, self.n_blocks = design.K, design.touch, len(blocks)
        self.G, self.b, self.rr, self.cnt = [], [], np.zeros((len(blocks), n)), np.zeros((len(blocks), n))
        for j in range(n):
            T = design.touch[j]
            Gj = np.zeros((len(blocks), T.size, T.size))
            bj = np.zeros((len(blocks), T.size))
            for k, ib in enumerate(blocks):
                ij = ib if mask is None else ib[mask[ib, j]]
                Mj, rj = design.M[j][ij], r[ij, j]
                Gj[k], bj[k] = Mj.T @ Mj, Mj.T @ rj
                self.rr[k, j], self.cnt[k, j] = rj @ rj, ij.size
            self.G.append(Gj)
            self.b.append(bj)

    def part(self, counts: np.ndarray):
        """(G, b, rr, cnt) of the resample that draws block k ``counts[k]`` times."""
        n = len(self.touch)
        G, b = np.zeros((n, self.K, self.K)), np.zeros((n, self.K))
        for j, T in enumerate(self.touch):
            G[j][np.ix_(T, T)] = np.tensordot(counts, self.G[j], axes=1)
            b[j, T] = counts @ self.b[j]
        return G, b, counts @ self.rr, counts @ self.cnt


class _Resampler:
    """The block Gram sums of a design's fit and held-out parts and, with the pooled score (``design.folds``), of its
    leave-region-out folds (per region, the blocks' samples inside it and those its fit leaves out): a resample's
    sums, fold sums included, are weighted sums of them (module doc). ``shift``: (cols, pf, slots), candidates of the
    refit ``pf`` (a :class:`~veloce_pin.diagnosis.physical.PhysicalFit`; their slots in it, their columns ``cols``)
    fixed at their refitted values: the resamples' sums are those of the residual they leave, each fold's that of
    the refit without the fold's samples (``selection.shifted_folds``)."""

    def __init__(self, design, t_s: np.ndarray, block_s: float, shift: tuple | None = None):
        self.candidates = design.candidates
        blocks = {p: time_blocks(t_s, idx, block_s) for p, idx in (("fit", design.fit_idx), ("held", design.held_idx))}
        self.grams = {p: _BlockGrams(design, b) for p, b in blocks.items()}
        self.folds = [tuple(_BlockGrams(design, [np.intersect1d(b, s) for b in blocks["fit"]])
                            for s in (left, inside)) for inside, left in design.regions()] if design.folds else []
        self.shift = None  # (cols, the whole-fit values, each fold's values): the same for every resample
        if shift is not None:
            cols, pf, slots = shift
            self.shift = (cols, np.concatenate([pf.theta[k] for k in slots]),
                          fold_values(pf, len(self.folds), slots))

    @property
    def n_blocks(self) -> tuple[int, int]:
        return self.grams["fit"].n_blocks, self.grams["held"].n_blocks

    def resampled(self, counts: dict[str, np.ndarray]) -> Sums:
        """The design of the resample that draws block k of part p ``counts[p][k]`` times."""
        parts = {p: g.part(counts[p]) for p, g in self.grams.items()}
        folds = [(tuple(a - c for a, c in zip(parts["fit"], left.part(counts["fit"]))), inside.part(counts["fit"]))
                 for left, inside in self.folds]
        if self.shift is not None:
            cols, x, xs = self.shift
            parts = {p: shifted_sums(v, cols, x) for p, v in parts.items()}
            folds = shifted_folds(folds, cols, xs)
        return Sums(parts, self.candidates, folds or None)

    def draw(self, rng: np.random.Generator) -> Sums:
        """A resample: in each part, as many blocks as it has, drawn uniformly with replacement."""
        return self.resampled({p: np.bincount(rng.integers(0, g.n_blocks, g.n_blocks),
                                              minlength=g.n_blocks).astype(float) for p, g in self.grams.items()})


def _key(c: Candidate) -> Key:
    return c.effect.name, tuple(c.joints)


def _inv_sqrt(M: np.ndarray) -> np.ndarray:
    """M^-1/2 of a symmetric positive semi-definite M on its range (eigenvalues below 1e-10 x largest cut)."""
    ev, V = np.linalg.eigh(0.5 * (M + M.T))
    keep = ev > 1e-10 * max(ev[-1] if ev.size else 0.0, 1e-300)
    return (V[:, keep] / np.sqrt(ev[keep])) @ V[:, keep].T


def canonical_correlation(G: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """First canonical correlation [-] of the column sets ``a`` and ``b`` of the Gram matrix ``G`` (module doc);
    0 when either has no column left (zero after the projection)."""
    Ia, Ib = _inv_sqrt(G[np.ix_(a, a)]), _inv_sqrt(G[np.ix_(b, b)])
    if not np.any(Ia) or not np.any(Ib):
        return 0.0
    return float(min(np.linalg.svd(Ia @ G[np.ix_(a, b)] @ Ib, compute_uv=False)[0], 1.0))


def _families(design, w: np.ndarray, background: np.ndarray, rho_min: float,
              phenomena: Sequence[Sequence[str]] = PHENOMENA) -> list[tuple[Key, ...]]:
    """The families of the candidates of ``design`` (module doc): fit-part Gram weighted by ``w`` [1/(N m)^2], the
    ``background`` columns projected out; two effects of one joint are linked when their first canonical correlation
    is >= ``rho_min`` or when both names are in one set of ``phenomena``; members in candidate order."""
    G = np.einsum("j,jab->ab", w, design.parts["fit"][0])
    if background.size:
        Gpp = G[np.ix_(background, background)]
        G = G - G[:, background] @ np.linalg.pinv(Gpp, rcond=1e-10, hermitian=True) @ G[background, :]
    variants: dict[Key, list[np.ndarray]] = {}
    for c in design.candidates:
        variants.setdefault(_key(c), []).append(c.cols)
    keys = list(variants)
    parent = {k: k for k in keys}

    def root(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for i, ka in enumerate(keys):
        if len(ka[1]) != 1:
            continue
        for kb in keys[i + 1:]:
            if kb[1] != ka[1] or root(ka) == root(kb):
                continue
            if (any({ka[0], kb[0]} <= set(p) for p in phenomena)
                    or max(canonical_correlation(G, ca, cb) for ca in variants[ka] for cb in variants[kb]) >= rho_min):
                parent[root(kb)] = root(ka)
    groups: dict[Key, list[Key]] = {}
    for k in keys:
        groups.setdefault(root(k), []).append(k)
    return [tuple(g) for g in groups.values()]


def _ranked(family, picks, simplicity) -> list:
    """The members of ``family`` in naming order: repeatedly, of the members left, the simplest one that the
    resamples do not select significantly less often than the most often selected one (a paired sign test)."""
    left, order = list(family), []
    n = {m: sum(1 for ks in picks if m in ks) for m in family}
    while left:
        top = max(left, key=n.get)

        def tied(m):
            a = sum(1 for ks in picks if top in ks and m not in ks)
            b = sum(1 for ks in picks if m in ks and top not in ks)
            return a - b <= NAMING_Z * math.sqrt(a + b)

        pick = min((m for m in left if tied(m)), key=simplicity)
        order.append(pick)
        left.remove(pick)
    return order


def select_stable(residual_Nm: np.ndarray, sig: Signals, fit_idx: np.ndarray, heldout_idx: np.ndarray,
                  effects: Sequence[Effect], criteria: SelectionCriteria | None = None,
                  column_filter=None, sample_mask: np.ndarray | None = None,
                  bootstrap: Bootstrap | None = None, pooled: bool | None = False, model=None) -> StableSelection:
    """:func:`veloce_pin.diagnosis.selection.select_effects` (same arguments) with stable naming (module doc).

    ``pooled``: the design's score (``selection.Design``: False the held-out part, True / None the pooled score, None
    when the fit part can be cut into regions). ``model``: the nominal model of a physically consistent route (a URDF
    robot, ``model.standard_parameters``): bounded acceptance, and on the pooled score the rigid body decided on the
    whole log (module doc).

    Returns the one-shot selection (``one_shot``: what ``diagnose`` names without ``stable``, on a URDF robot its
    rounds after the physical refit included), the selection frequency of every (effect, joints) and
    the selection of the named effects (``selection``), whose ``steps`` order them by the selection's score."""
    t0 = time.perf_counter()
    bs = bootstrap or Bootstrap()
    if (bs.n_resamples < 1 or not bs.block_s > 0 or not 0 < bs.naming_threshold <= 1
            or not 0 < bs.family_correlation <= 1):
        raise ArgumentError(f"bootstrap settings: n_resamples >= 1, block_s > 0 s, 0 < threshold <= 1, "
                            f"0 < family_correlation <= 1; got {bs}")
    thr = bs.naming_threshold
    crit = criteria or SelectionCriteria()
    fit_idx, heldout_idx = np.asarray(fit_idx), np.asarray(heldout_idx)
    design = Design(np.asarray(residual_Nm, dtype=float), sig, fit_idx, heldout_idx, effects, column_filter,
                    sample_mask, pooled)
    n_eff = effective_samples(design, sig, fit_idx, crit)
    # the one-shot selection, as diagnose makes it without stable (same design, same operations)
    bounded = model is not None
    one_shot = final_selection(design, sig, *forward_select(design, crit, n_eff, bounded=bounded),
                               n_eff, column_filter)
    fixed: list[Candidate] = []
    shift = None
    if model is not None:
        one_shot, _ = grow_after_physical_refit(design, sig, one_shot, crit, n_eff, column_filter, model)
        if design.folds:  # the pooled score: the rigid body decided on the whole log (module doc)
            fixed = [c for c in one_shot.selected if c.effect.name == "rigid_body_parameters"]
        if fixed:  # fixed at its refit with the reference effects (module doc)
            from veloce_pin.diagnosis.physical import physical_refit

            reference = {i for i, c in enumerate(design.candidates)
                         if len(c.joints) == 1 and c.effect.name in REFERENCE_EFFECTS}
            # those the log identifies (a joint at rest has no friction column), none tested, after the rigid body
            ref = fixed + forward_select(design, replace(crit, max_steps=len(reference)), n_eff,
                                         allowed=reference, force=True)[0]
            ref_sel = final_selection(design, sig, ref, [], [], None, np.concatenate([c.cols for c in ref]),
                                      one_shot.weights, n_eff, column_filter)
            shift = (fixed[0].cols, physical_refit(design, ref, ref_sel.theta, ref_sel.weights, model), [0])
    voted = {i for i, c in enumerate(design.candidates) if not any(c is f for f in fixed)}
    resampler = _Resampler(design, sig.t_s, bs.block_s, shift)
    rng = np.random.default_rng(bs.seed)
    index = {id(c): i for i, c in enumerate(design.candidates)}
    picks: list[set[Key]] = []
    variant_counts: dict[int, int] = {}
    for _ in range(bs.n_resamples):
        sel = forward_select(resampler.draw(rng), crit, n_eff, allowed=voted, fast=True, bounded=bounded)[0]
        picks.append({_key(c) for c in sel})
        for c in sel:
            variant_counts[index[id(c)]] = variant_counts.get(index[id(c)], 0) + 1
    n_picked: dict[Key, int] = {}
    for ks in picks:
        for k in ks:
            n_picked[k] = n_picked.get(k, 0) + 1
    frequency = {k: v / bs.n_resamples for k, v in n_picked.items()}
    # the shared background: named effects acting on several joints (each its own family)
    background = [c.cols for c in design.candidates if len(c.joints) > 1 and frequency.get(_key(c), 0.0) >= thr]
    background += [c.cols for c in fixed]
    families = _families(design, one_shot.weights,
                         np.concatenate(background) if background else np.zeros(0, int), bs.family_correlation,
                         bs.phenomena)
    family_frequency = {f: sum(1 for ks in picks if ks.intersection(f)) / bs.n_resamples for f in families}
    first = {}
    for i, c in enumerate(design.candidates):
        first.setdefault(_key(c), i)
    one_shot_keys = {_key(c): c for c in one_shot.selected}
    allowed = {index[id(c)] for c in fixed}
    for f, ff in family_frequency.items():
        if ff < thr:
            continue
        # k: how many members the resamples select together (the largest k selected in >= thr of them)
        counts = np.array([len(ks.intersection(f)) for ks in picks])
        k_named = max(k for k in range(1, len(f) + 1) if k == 1 or np.mean(counts >= k) >= thr)
        order = _ranked(f, picks, lambda m: (design.candidates[first[m]].effect.n_params, first[m]))
        for k in order[:k_named]:
            variants = [i for i, c in enumerate(design.candidates) if _key(c) == k]
            # the variant picked most often; a tie goes to the one-shot selection's variant, then to the grid order
            shot = one_shot_keys.get(k)
            allowed.add(max(variants, key=lambda i: (variant_counts.get(i, 0), design.candidates[i] is shot, -i)))
    selected, steps, skipped, _, sel_cols, w = forward_select(design, crit, n_eff, allowed=allowed, force=True)
    named = final_selection(design, sig, selected, steps, skipped, None, sel_cols, w, n_eff, column_filter)
    named.rejected = one_shot.rejected
    return StableSelection(named, one_shot, frequency, list(selected), design, bs,
                           resampler.n_blocks, time.perf_counter() - t0, variant_counts, families, family_frequency,
                           [_key(c) for c in fixed])


__all__ = ["Bootstrap", "StableSelection", "select_stable", "naming_threshold", "named_families",
           "canonical_correlation", "BOOTSTRAP_BLOCK_S", "BOOTSTRAP_RESAMPLES", "BOOTSTRAP_SEED", "NAMING_THRESHOLD",
           "NAMING_Z", "FAMILY_CORRELATION", "REFERENCE_EFFECTS", "PHENOMENA"]


def diagnose_stable(log, model, joint_effects: Sequence[Effect] | None = None, extra_effects: Sequence[Effect] = (),
                    heldout_fraction: float = 0.3, window_s: float | str | None = None, degree: int = 3,
                    criteria: SelectionCriteria | None = None, rest_speed_rad_s: float | None = None,
                    validation_logs: Sequence = (), bootstrap: Bootstrap | None = None, physical: bool = True):
    """:func:`veloce_pin.diagnosis.engine.diagnose` (its ``window_s`` default) with stable naming (``stable=True``:
    :func:`select_stable`) and, with ``physical``, the physically consistent refit
    (:func:`veloce_pin.diagnosis.physical.physical_refit`);
    ``validation_logs`` are the diagnosis' validation logs (selection, score and the refit's lambda on them).

    Returns (result, extra): ``result`` the :class:`~veloce_pin.diagnosis.engine.DiagnosisResult` of the named
    effects with the constrained parameters (``corrections`` say so), ``extra`` its JSON keys of the refinements
    (``result.extra``, in ``result.to_json()``): ``selection_frequency``, ``bootstrap``, ``active_constraints``,
    ``physical_refit`` (with ``physical``), ``active_constraint_lines`` (one text line each) and
    ``standard_parameters`` (the refitted link inertial parameters by standard name [kg, kg m, kg m^2], None
    without a rigid-body refit)."""
    res = engine.diagnose(log, model, joint_effects, extra_effects, heldout_fraction, window_s, degree, criteria,
                          rest_speed_rad_s, validation=validation_logs, stable=True, physical=physical,
                          bootstrap=bootstrap)
    extra = dict(res.extra or {})
    if not physical:
        extra.update({"active_constraints": [], "active_constraint_lines": []})
    return res, extra


__all__ += ["diagnose_stable"]
