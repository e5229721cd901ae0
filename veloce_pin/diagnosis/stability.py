"""Stable naming of effects: a block bootstrap over time of the forward selection.

One forward selection (:func:`veloce_pin.diagnosis.engine.select_effects`) is a sequence of hard decisions on one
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
its identifiability test with one pseudo-inverse per step (``engine._forward_select(fast=True)``).

Frequency. For each (effect name, joints) — the grid variants of an effect (Stribeck velocity, ripple period) count
as one effect — the selection frequency is the fraction of resamples that select it. Named: frequency
>= :data:`NAMING_THRESHOLD`; for a family of interchangeable laws (:data:`FAMILIES`) the frequency of any member
counts too and names the canonical member. The named effects (on each, the variant the resamples pick most
often) are then fitted jointly on all fit samples, ordered greedily by their held-out score
(:func:`engine._forward_select` with ``force``), so the steps report what each adds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from veloce_pin.diagnosis import engine
from veloce_pin.diagnosis.effects import Effect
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
#: Smallest selection frequency of a named effect. ASSUMPTION (a majority with a margin): an effect selected in
#: 50 % of the resamples is as likely absent as present; 0.6 asks for a clear majority while keeping effects a
#: single resample may miss by chance (with 30 resamples the frequency's standard error is <= 0.09).
NAMING_THRESHOLD = 0.6
#: Families of effects that explain the same physics with different laws, so that the resamples split their
#: votes between the members: a family selected (any member) in a majority names its FIRST member, the canonical
#: law, on those joints; any member in a majority on its own is named too. Dry friction: a Stribeck term is an
#: excess over Coulomb friction at low speed (eq. (10) extended,
#: :class:`~veloce_pin.diagnosis.effects.StribeckFriction`), and with v_s near the joint speeds its column is
#: nearly the Coulomb one, so data pick either; the canonical representation of dry friction is Coulomb, Stribeck
#: on top when it is itself in a majority.
FAMILIES = {"dry_friction": ("coulomb_friction", "stribeck_friction")}


@dataclass(frozen=True)
class Bootstrap:
    """Settings of the block bootstrap (module doc)."""

    n_resamples: int = BOOTSTRAP_RESAMPLES
    block_s: float = BOOTSTRAP_BLOCK_S
    seed: int = BOOTSTRAP_SEED
    threshold: float = NAMING_THRESHOLD


@dataclass
class StableSelection:
    """Result of :func:`select_stable`."""

    selection: engine.Selection  # the named effects, fitted jointly (least squares)
    one_shot: engine.Selection  # the plain selection on all samples (what select_effects names)
    frequency: dict[tuple[str, tuple[int, ...]], float]  # (effect name, 0-based joints) -> selection frequency
    named: list[engine.Candidate]
    design: object  # the engine's design (candidate columns and Gram matrices), for refits
    bootstrap: Bootstrap
    n_blocks: tuple[int, int]  # blocks in the fit and held-out parts
    elapsed_s: float = 0.0
    variant_counts: dict[int, int] = field(default_factory=dict)  # candidate index -> resamples selecting it
    family_frequency: dict[tuple[str, tuple[int, ...]], float] = field(default_factory=dict)  # FAMILIES

    def frequency_json(self) -> list[dict]:
        """``selection_frequency``: one entry per (effect, joints) selected at least once, most frequent first."""
        named = {(c.effect.name, c.joints) for c in self.named}
        rows = [{"effect": k[0], "joints": [j + 1 for j in k[1]], "frequency": float(f), "named": k in named}
                for k, f in self.frequency.items()]
        rows += [{"effect": k[0], "joints": [j + 1 for j in k[1]], "frequency": float(f),
                  "named": (FAMILIES[k[0]][0], k[1]) in named, "family": list(FAMILIES[k[0]])}
                 for k, f in self.family_frequency.items()]
        rows.sort(key=lambda r: (-r["frequency"], r["effect"], r["joints"]))
        return rows

    def method_json(self) -> dict:
        b = self.bootstrap
        return {"n_resamples": b.n_resamples, "block_s": b.block_s, "seed": b.seed, "threshold": b.threshold,
                "blocks_fit": self.n_blocks[0], "blocks_heldout": self.n_blocks[1],
                "one_shot_named": sorted([c.effect.name, [j + 1 for j in c.joints]] for c in self.one_shot.selected),
                "meaning": f"block bootstrap over time ({b.block_s:g} s blocks of the fit and held-out parts, "
                           f"{b.n_resamples} resamples with replacement, seed {b.seed}); the selection is re-run on "
                           f"each resample and an (effect, joints) is named only if selected in >= "
                           f"{100 * b.threshold:.0f} % of them",
                "elapsed_s": self.elapsed_s}


def _blocks(t_s: np.ndarray, idx: np.ndarray, block_s: float) -> list[np.ndarray]:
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


@dataclass
class _Resampled:
    """The two attributes :func:`engine._forward_select` reads."""

    parts: dict
    candidates: list


def _key(c: engine.Candidate) -> tuple[str, tuple[int, ...]]:
    return c.effect.name, tuple(c.joints)


def select_stable(residual_Nm: np.ndarray, sig: Signals, fit_idx: np.ndarray, heldout_idx: np.ndarray,
                  effects: Sequence[Effect], criteria: engine.SelectionCriteria | None = None,
                  column_filter=None, sample_mask: np.ndarray | None = None,
                  bootstrap: Bootstrap | None = None) -> StableSelection:
    """:func:`veloce_pin.diagnosis.engine.select_effects` (same arguments) with stable naming (module doc).

    Returns the plain selection (``one_shot``), the selection frequency of every (effect, joints) and the
    selection of the named effects (``selection``), whose ``steps`` order them by the held-out score."""
    t0 = time.perf_counter()
    bs = bootstrap or Bootstrap()
    if bs.n_resamples < 1 or not bs.block_s > 0 or not 0 < bs.threshold <= 1:
        raise ArgumentError(f"bootstrap settings: n_resamples >= 1, block_s > 0 s, 0 < threshold <= 1; got {bs}")
    crit = criteria or engine.SelectionCriteria()
    fit_idx, heldout_idx = np.asarray(fit_idx), np.asarray(heldout_idx)
    design = engine._Design(np.asarray(residual_Nm, dtype=float), sig, fit_idx, heldout_idx, effects, column_filter,
                            sample_mask)
    n_eff = engine._effective_samples(design, sig, fit_idx, crit)
    # the plain selection, as select_effects makes it (same design, same operations)
    one_shot = engine._final_selection(design, sig, *engine._forward_select(design, crit, n_eff), n_eff, column_filter)
    grams = {p: _BlockGrams(design, _blocks(sig.t_s, idx, bs.block_s))
             for p, idx in (("fit", fit_idx), ("held", heldout_idx))}
    rng = np.random.default_rng(bs.seed)
    counts_by_key: dict[tuple, int] = {}
    family_counts: dict[tuple, int] = {}
    variant_counts: dict[int, int] = {}
    index = {id(c): i for i, c in enumerate(design.candidates)}
    for _ in range(bs.n_resamples):
        parts = {}
        for p, g in grams.items():
            c = np.bincount(rng.integers(0, g.n_blocks, g.n_blocks), minlength=g.n_blocks).astype(float)
            parts[p] = g.part(c)
        sel = engine._forward_select(_Resampled(parts, design.candidates), crit, n_eff, fast=True)[0]
        for c in sel:
            counts_by_key[_key(c)] = counts_by_key.get(_key(c), 0) + 1
            variant_counts[index[id(c)]] = variant_counts.get(index[id(c)], 0) + 1
        for fam, members in FAMILIES.items():  # a family counts once per resample and joint set
            for joints in {tuple(c.joints) for c in sel if c.effect.name in members}:
                family_counts[(fam, joints)] = family_counts.get((fam, joints), 0) + 1
    frequency = {k: v / bs.n_resamples for k, v in counts_by_key.items()}
    family_frequency = {k: v / bs.n_resamples for k, v in family_counts.items()}
    one_shot_keys = {_key(c): c for c in one_shot.selected}
    allowed = set()
    for k, f in frequency.items():
        if f < bs.threshold:
            continue
        variants = [i for i, c in enumerate(design.candidates) if _key(c) == k]
        # the variant picked most often; a tie goes to the one-shot selection's variant, then to the grid order
        shot = one_shot_keys.get(k)
        allowed.add(max(variants, key=lambda i: (variant_counts.get(i, 0), design.candidates[i] is shot, -i)))
    for (fam, joints), f in family_frequency.items():  # a family in a majority: its canonical member is named
        canon = [i for i, c in enumerate(design.candidates) if _key(c) == (FAMILIES[fam][0], joints)]
        if f >= bs.threshold and canon and not any(_key(design.candidates[i]) == _key(design.candidates[canon[0]])
                                                   for i in allowed):
            allowed.add(canon[0])
    selected, steps, skipped, rejected, sel_cols, w = engine._forward_select(design, crit, n_eff, allowed=allowed,
                                                                             force=True)
    selection = engine._final_selection(design, sig, selected, steps, skipped, None, sel_cols, w, n_eff,
                                        column_filter)
    selection.rejected = one_shot.rejected
    return StableSelection(selection, one_shot, frequency, list(selected), design, bs,
                           (grams["fit"].n_blocks, grams["held"].n_blocks), time.perf_counter() - t0, variant_counts,
                           family_frequency)


__all__ = ["Bootstrap", "StableSelection", "select_stable", "BOOTSTRAP_BLOCK_S", "BOOTSTRAP_RESAMPLES",
           "BOOTSTRAP_SEED", "NAMING_THRESHOLD", "FAMILIES"]


def diagnose_stable(log, model, joint_effects: Sequence[Effect] | None = None, extra_effects: Sequence[Effect] = (),
                    heldout_fraction: float = 0.3, window_s: float = 0.05, degree: int = 3,
                    criteria: engine.SelectionCriteria | None = None, rest_speed_rad_s: float | None = None,
                    validation_logs: Sequence = (), bootstrap: Bootstrap | None = None, physical: bool = True):
    """:func:`veloce_pin.diagnosis.engine.diagnose` with stable naming (``stable=True``: :func:`select_stable`) and,
    with ``physical``, the physically consistent refit (:func:`veloce_pin.diagnosis.physical.physical_refit`);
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
