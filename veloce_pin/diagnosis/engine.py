"""Generic model-discrepancy engine: the workflow of :func:`diagnose`, logs -> filtered signals -> nominal residual
-> selection -> result.

The logs (each a segment, below) are filtered, the nominal model's torque is computed on the filtered motion and
passed through the same filter, and the residual r = tau_measured - tau_nominal (N, n) [N m] is split into a FIT
part and a HELD-OUT part; the candidate effects (:mod:`veloce_pin.diagnosis.effects`) are then selected on it, one
at a time, by the tests of :mod:`veloce_pin.diagnosis.selection` (weighted least squares on the fit part, held-out
improvement, F-test with an effective sample count, identifiability; the physically consistent route, the pooled
out-of-sample score, the rest mask, standard errors), or by the block bootstrap of
:mod:`veloce_pin.diagnosis.stability` (``stable=True``).

Baseline. Every result also carries a plain per-joint Coulomb + viscous + offset least-squares fit on the same fit
part, scored on the same held-out samples (``baseline_plain_friction``): the simplest model a diagnosis has to
beat; a warning says so when the diagnosed model is worse on the held-out raw torque.

Several logs, roles (:func:`diagnose` ``log=[...]``, ``validation=[...]``). A log of several segments (runs joined
in one file, a time gap) is first split into one log per segment (:func:`as_logs`). Each log is a SEGMENT: its
signals are filtered on their own, the parallel filter is block diagonal (one block per log), half a window
at both ends of every segment is left out, and the time stamps of segment k > 0 are shifted to start
:data:`SEGMENT_GAP_S` after segment k - 1 ends, so T_fit (hence N_eff) sums the segments' fit durations and
never counts a gap. The FIT logs give the fit part; the VALIDATION logs, when given, are the held-out part
(selection and score), otherwise the last ``heldout_fraction`` of every fit log is. Whether the held-out
motion repeats the fit part's is measured (:func:`motion_overlap`) and reported with a warning.

Scored joints (``Log.scored_joints``, ``--joints``): the nominal torque is computed on every joint's state, then
the residual, the signals the per-joint effects read and the rows of the block effects are restricted to the scored
joints, so the selection, the fit and every per-joint figure concern those joints only.

Applying a diagnosed model to other logs without refitting, and the motion it was fitted on:
:mod:`veloce_pin.diagnosis.apply`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from veloce_pin.diagnosis.effects import COULOMB_EPS_RAD_S, Effect
from veloce_pin.diagnosis.selection import (
    Candidate,
    Design,
    Selection,
    SelectionCriteria,
    effective_samples,
    final_selection,
    fit_columns,
    forward_select,
    grow_after_physical_refit,
    select_effects,
    unfiltered_correction,
)
from veloce_pin.exceptions import ArgumentError, DataError, InvariantError, ModelError
from veloce_pin.identification.settings import DIAGNOSIS_WINDOW_S, MAX_FILTER_DEGREE, MIN_FILTER_DEGREE
from veloce_pin.measurement.checks import MAX_ABS_TORQUE_NM, check_excitation
from veloce_pin.measurement.filtering import smoothing_matrix
from veloce_pin.measurement.signals import Signals
from veloce_pin.measurement.signals import prepare_signals as _prepare_signals

__all__ = ["prepare_signals", "split_heldout", "motion_overlap", "motion_scale", "trajectory_overlap",
           "DiagnosisResult", "diagnose", "refit", "SEGMENT_GAP_S", "REPEAT_DISTANCE_THRESHOLD",
           "one_direction_joints", "ONE_DIRECTION_SPEED_RAD_S", "ONE_DIRECTION_FRACTION"]


def prepare_signals(log, window_s: float = DIAGNOSIS_WINDOW_S, degree: int = 3,
                    trim: bool = True) -> tuple[Signals, np.ndarray]:
    """The diagnosis' signals of a :class:`veloce_pin.measurement.logs.Log` and the indices of the kept samples.

    A thin wrapper of :func:`veloce_pin.measurement.signals.prepare_signals` with the ``"diagnosis"``
    preset: local polynomial fits on the actual time stamps, all with the SAME window ``window_s`` [s],
    degree and kernel; q_f = smoothed q; with measured velocities dq_f = smoothed measured dq and
    ddq = its 1st derivative, otherwise the 1st and 2nd derivatives of the q fit; tau_f = the measured
    torque through the same operator. With ``trim``, half a window is dropped at both ends (one-sided
    fits there).
    """
    sig = _prepare_signals(log, "diagnosis", window_s=window_s, degree=degree, trim_s=None if trim else 0.0)
    return sig, sig.index


def split_heldout(t_s: np.ndarray, heldout_fraction: float = 0.3, gap_s: float = 0.0,
                  edge_s: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Fit = the first (1 - f) of the DURATION, held-out = the last f; ``gap_s`` [s] before the
    held-out start is left out of both (filtered samples across the boundary share data), and
    ``edge_s`` [s] at both ends of the log (one-sided filter windows)."""
    if not 0.0 < heldout_fraction < 1.0:
        raise ArgumentError(f"heldout_fraction must be in (0, 1), got {heldout_fraction}")
    t0, t1 = t_s[0], t_s[-1]
    tc = t1 - heldout_fraction * (t1 - t0)
    fit = np.flatnonzero((t_s < tc - gap_s) & (t_s >= t0 + edge_s))
    held = np.flatnonzero((t_s >= tc) & (t_s <= t1 - edge_s))
    return fit, held


#: Held-out motion closer than this to the fit part's counts as a repeat (ASSUMED): the RMS over the 2 n
#: coordinates of (q, q'), each scaled by its standard deviation over the fit part, of the distance to the
#: nearest fit sample. A periodic excitation's tail sits at the noise level of this distance; a different
#: trajectory of the same joint ranges lies far above (in 2 n dimensions random states are rarely close).
REPEAT_DISTANCE_THRESHOLD = 0.05


def motion_overlap(sig: Signals, fit_idx: np.ndarray, held_idx: np.ndarray,
                   threshold: float = REPEAT_DISTANCE_THRESHOLD, max_points: int = 20000) -> dict:
    """How much of the held-out motion the fit part has already seen (:func:`trajectory_overlap` of the held-out
    samples' (q, q') against the fit part's, scaled by the fit part's :func:`motion_scale`).

    ``repeats`` is True when the median distance is below ``threshold`` (:data:`REPEAT_DISTANCE_THRESHOLD`): then
    the held-out part replays motion of the fit part (e.g. the tail of a periodic excitation) and its score
    measures interpolation, not generalisation. Both parts are decimated by a uniform stride to at most
    ``max_points`` samples (a cost cap).
    """
    z = np.hstack([sig.q_rad, sig.dq_rad_s])
    fi = fit_idx[::max(1, fit_idx.size // max_points)]
    hi = held_idx[::max(1, held_idx.size // max_points)]
    return trajectory_overlap(z[fi], motion_scale(z[fit_idx]), z[hi], threshold)


def motion_scale(z: np.ndarray) -> np.ndarray:
    """(2 n,) the standard deviation of each coordinate of the motion z = (q, q') (M, 2 n) [rad, rad/s]; 1 for a
    coordinate that does not move (so it is compared unscaled)."""
    sd = np.std(z, axis=0)
    return np.where(sd > 0, sd, 1.0)


def trajectory_overlap(z_ref: np.ndarray, scale: np.ndarray, z: np.ndarray,
                       threshold: float = REPEAT_DISTANCE_THRESHOLD) -> dict:
    """How close the motion ``z`` (M, 2 n) lies to a reference motion ``z_ref`` (K, 2 n), both (q, q') [rad, rad/s].

    Each coordinate is divided by ``scale`` (:func:`motion_scale` of the reference, dimensionless); for every sample
    i of ``z``, d_i = min over reference samples k of ||z_i - z_k|| / sqrt(2 n). Reported: the median d_i, the
    fraction of the samples with d_i below ``threshold`` and ``repeats`` (median below it: the motion replays the
    reference, and a score on it flatters).
    """
    from scipy.spatial import cKDTree

    tree = cKDTree(z_ref / scale)
    d = tree.query(z / scale, k=1)[0] / np.sqrt(z.shape[1])
    med = float(np.median(d))
    return {"median_distance": med, "fraction_within_threshold": float(np.mean(d < threshold)),
            "threshold": float(threshold), "repeats": bool(med < threshold),
            "meaning": "nearest-neighbour distance of the (q, q') trajectory to the reference one (the fit part's), "
                       "RMS over the coordinates each scaled by the reference's standard deviation; below the "
                       "threshold the motion repeats the reference and a score on it flatters"}


#: A held-out joint counts as MOVING at |q'| above this [rad/s] (ASSUMED: 3 times the Coulomb smoothing width
#: :data:`veloce_pin.diagnosis.effects.COULOMB_EPS_RAD_S`, where tanh(q'/eps) is within 0.5 % of sign(q')).
ONE_DIRECTION_SPEED_RAD_S = 3 * COULOMB_EPS_RAD_S
#: A held-out joint moves in ONE DIRECTION when fewer than this fraction of its moving samples go the other way
#: (ASSUMED: 5 %, a reversal too short to weigh in a held-out score).
ONE_DIRECTION_FRACTION = 0.05


def one_direction_joints(sig: Signals, held_idx: np.ndarray, speed_rad_s: float = ONE_DIRECTION_SPEED_RAD_S,
                         fraction: float = ONE_DIRECTION_FRACTION) -> list[int]:
    """0-based joints that the held-out samples move in one direction only (module constants above).

    On such a joint sign(q') is constant over the held-out part, so Coulomb friction F_c sign(q') and a torque
    offset tau_0 have the same held-out column: the score cannot tell them apart, and where the two nearly cancel
    (tau_0 = -F_c in that direction) it can reject both although the fit part shows them."""
    dq = sig.dq_rad_s[np.asarray(held_idx)]
    out = []
    for j in range(dq.shape[1]):
        moving = dq[:, j][np.abs(dq[:, j]) > speed_rad_s]
        if moving.size and min(np.mean(moving > 0), np.mean(moving < 0)) < fraction:
            out.append(j)
    return out


def _num(x) -> float | None:
    """float for JSON, None for NaN / inf."""
    return float(x) if np.isfinite(x) else None


@dataclass
class DiagnosisResult:
    """Everything the report and the JSON need (see :meth:`to_json`)."""

    model_name: str
    joint_names: list[str]
    signals: Signals
    fit_idx: np.ndarray
    heldout_idx: np.ndarray
    residual_before_Nm: np.ndarray  # (N, n) tau_f - tau_nominal
    residual_after_Nm: np.ndarray  # (N, n) after the selected effects
    selection: Selection
    heldout_fraction: float
    elapsed_s: float = 0.0
    sample_mask: np.ndarray | None = None  # (N, n) True = used in fit and score (None: all samples)
    rest_speed_rad_s: float | None = None  # |q'_f| below which samples were masked as "at rest" [rad/s]
    # (N, n) residual on the RAW (unfiltered) measured torque [N m]: tau_measured - tau_nominal (nominal
    # evaluated on the filtered q, q', q'', not smoothed), and minus the selected effects' unfiltered torque.
    # Reported only; the selection criterion stays the smoothed residual above.
    residual_raw_before_Nm: np.ndarray | None = None
    residual_raw_after_Nm: np.ndarray | None = None
    window_s: float = DIAGNOSIS_WINDOW_S  # filter window [s] and local-polynomial degree of the signals
    degree: int = 3
    # per selected candidate: None, or how its parameters were corrected after the LS fit
    # (:meth:`with_parameters`, e.g. the simulation bias correction of the VELOCE workflow)
    corrections: list | None = None
    # the logs as segments (:meth:`Segments.info`), the held-out role ("tail": the last part of every fit
    # log; "validation": separate logs) and how close the held-out motion comes to the fit part's
    # (:func:`motion_overlap`)
    segments: list | None = None
    heldout_role: str = "tail"
    heldout_overlap: dict | None = None
    # what the selection scored candidates on (:func:`diagnose` ``score``): "heldout" or "pooled"
    selection_score: str = "heldout"
    # post-selection review (:class:`veloce_pin.diagnosis.ambiguity.Review`): absorbed effects, ambiguity groups
    review: object | None = None
    # scored joints (``--joints``): the 1-based number in the model of each column (None: 1..n, every joint) and
    # the model's joint names (None: ``joint_names``); candidates' joints stay column indices
    joint_numbers: list[int] | None = None
    model_joint_names: list[str] | None = None
    # the plain per-joint friction baseline (:func:`_plain_friction_baseline`) on the same held-out samples
    baseline: dict | None = None
    # how the filter window was chosen (:class:`veloce_pin.diagnosis.window.WindowChoice`; None: given)
    window_choice: object | None = None
    # opt-in refinements (:func:`diagnose` ``stable`` / ``physical``): their JSON keys (``selection_frequency``,
    # ``bootstrap``, ``active_constraints``, ``physical_refit``, ``active_constraint_lines``,
    # ``standard_parameters``), added to :meth:`to_json`
    extra: dict | None = None
    # the selected effects refitted under their physical constraints (True), left at their least-squares values
    # although the nominal has link inertial parameters to constrain them (False: ``diagnose(physical=False)``), or
    # None (a nominal whose candidates are changes of modelled quantities, VELOCE's): :func:`diagnose` ``physical``
    physical: bool | None = None

    def model_file_withheld(self) -> str | None:
        """Why no model file (``augmented_model.yaml``, :func:`veloce_pin.diagnosis.report.write_outputs`) is
        written for this result, or None (one is). A written model has no non-physical value: a result left at
        least squares although its nominal has link inertial parameters to constrain (:attr:`physical` False) gets
        none when a value is flagged non-physical or when it carries rigid-body base parameters (no refit checked
        that realisable link inertias produce them)."""
        if self.physical is not False:
            return None
        flags = [f for fl in self.selection.flags for f in fl]
        if flags:
            why = f"{len(flags)} non-physical value(s) flagged (first: {flags[0]})"
        elif any(c.effect.name == "rigid_body_parameters" for c in self.selection.selected):
            why = "rigid-body base parameters no refit checked realisable"
        else:
            return None
        return (f"augmented_model.yaml not written: the least-squares model has {why}; the physically consistent "
                "refit (without --least-squares) writes one")

    def numbers(self) -> list[int]:
        """The 1-based model joint number of each column."""
        return list(self.joint_numbers) if self.joint_numbers else list(range(1, len(self.joint_names) + 1))

    def label(self, cand: Candidate) -> str:
        """:attr:`Candidate.label` with the model's joint numbers."""
        nums = self.numbers()
        j = ",".join(str(nums[k]) for k in cand.joints)
        return f"{cand.effect.describe()} on joint{'s' if len(cand.joints) > 1 else ''} {j}"

    def with_parameters(self, theta: Sequence[np.ndarray], corrections: Sequence[dict | None]) -> "DiagnosisResult":
        """The same result with the selected candidates' parameters replaced by ``theta`` (one array per
        selected candidate): the effects' torque, the residuals after and the flags follow;
        ``corrections`` (one dict or None per candidate) say what was changed and why. The selection
        record (steps, their held-out RMS, stderr) is the LS fit's."""
        sel = self.selection
        if len(theta) != len(sel.selected) or len(corrections) != len(sel.selected):
            raise ArgumentError(f"with_parameters: {len(theta)} parameter sets / {len(corrections)} notes for "
                                f"{len(sel.selected)} selected effects")
        theta = [np.asarray(t, dtype=float) for t in theta]
        for c, t in zip(sel.selected, theta):
            if t.shape != (c.effect.n_params,) or not np.all(np.isfinite(t)):
                raise ArgumentError(f"with_parameters: {c.label} needs {c.effect.n_params} finite values, got {t}")
        n = self.residual_before_Nm.shape[1]
        unf = unfiltered_correction(self.signals, sel.selected, theta, n)
        corr = smoothing_matrix(self.signals.t_s, self.window_s, self.degree) @ unf
        flags = [c.effect.flags(t, s, c.joints[0] if len(c.joints) == 1 else None)
                 for c, t, s in zip(sel.selected, theta, sel.stderr)]
        sel2 = replace(sel, theta=theta, flags=flags, correction_Nm=corr, correction_unfiltered_Nm=unf)
        raw_after = None if self.residual_raw_before_Nm is None else self.residual_raw_before_Nm - unf
        return replace(self, selection=sel2, residual_after_Nm=self.residual_before_Nm - corr,
                       residual_raw_after_Nm=raw_after, corrections=list(corrections))

    def rms(self, which: str = "before", part: str = "held", at_rest: bool = False, raw: bool = False) -> np.ndarray:
        """Per-joint residual RMS [N m] on the ``part`` ("held" or "fit") samples USED by the
        selection (the sample mask), or, with ``at_rest``, on the masked-out ones (NaN if none).
        ``raw``: on the raw (unfiltered) measured torque instead of the smoothed one (NaN if not computed)."""
        if raw:
            r = self.residual_raw_before_Nm if which == "before" else self.residual_raw_after_Nm
            if r is None:
                return np.full(self.residual_before_Nm.shape[1], np.nan)
        else:
            r = self.residual_before_Nm if which == "before" else self.residual_after_Nm
        return _used_rms(r, self.heldout_idx if part == "held" else self.fit_idx, self.sample_mask, at_rest)

    def masked_fraction(self) -> np.ndarray:
        """(n,) fraction of the fit + held-out samples left out per joint (0 without a mask)."""
        n = self.residual_before_Nm.shape[1]
        if self.sample_mask is None:
            return np.zeros(n)
        idx = np.concatenate([self.fit_idx, self.heldout_idx])
        return 1.0 - np.mean(self.sample_mask[idx], axis=0)

    def effects_by_joint(self) -> dict[str, list[str]]:
        nums = self.numbers()
        out = {str(k): [] for k in nums}
        for c in self.selection.selected:
            for j in c.joints:
                out[str(nums[j])].append(c.effect.name)
        return out

    def verdict(self) -> str:
        b, a = self.rms("before").sum(), self.rms("after").sum()
        if not self.selection.selected:
            return (f"No effect improves the held-out fit significantly: the nominal model explains the log "
                    f"(held-out residual RMS summed over joints {b:.3g} N m).")
        names = []
        for c in self.selection.selected:
            names.append(self.label(c))
        nflag = sum(len(f) for f in self.selection.flags)
        groups = [] if self.review is None else self.review.groups
        amb = "".join(
            f" UNDETERMINED on joint(s) {','.join(map(str, g.joints))}: whether {g.candidates[1]} acts there too "
            f"(see ambiguities)." if g.kind == "undetermined" else
            f" AMBIGUOUS on joint(s) {','.join(map(str, g.joints))}: {' | '.join(g.candidates)} explain the "
            f"residual alike (see ambiguities)." for g in groups)
        return (f"{len(names)} effect(s) added ({'; '.join(names)}); summed held-out residual RMS "
                f"{b:.3g} -> {a:.3g} N m ({100 * (1 - a / b):.0f} % lower)"
                + (f"; {nflag} non-physical value(s) flagged." if nflag else "; no non-physical value flagged.") + amb)

    def _heldout_text(self) -> str:
        nseg = len(self.segments) if self.segments else 1
        if self.heldout_role == "validation":
            nv = sum(1 for g in self.segments if g["role"] == "validation")
            return (f"{nv} validation log(s) ({self.heldout_idx.size} samples), fit on {nseg - nv} other log(s) "
                    f"({self.fit_idx.size} samples)")
        if nseg == 1:
            txt = (f"last {100 * self.heldout_fraction:.0f} % of the log duration "
                   f"({self.heldout_idx.size} samples), fit on the first part ({self.fit_idx.size} samples)")
        else:
            txt = (f"last {100 * self.heldout_fraction:.0f} % of the duration of each of the {nseg} logs "
                   f"({self.heldout_idx.size} samples), fit on their first parts ({self.fit_idx.size} samples)")
        if self.selection_score == "pooled":
            txt += "; the selection scored on it pooled with leave-region-out on the fit part"
        return txt

    def warnings(self) -> list[str]:
        """One line per caveat of the score: a held-out part that repeats the fit part's motion; one that moves a
        joint in one direction only (:func:`one_direction_joints`); a diagnosis worse than the plain per-joint
        friction baseline on the held-out raw torque."""
        out = []
        ov = self.heldout_overlap
        if ov and ov["repeats"]:
            what = "the validation log(s) repeat" if self.heldout_role == "validation" else "the held-out tail repeats"
            out.append(f"WARNING: {what} motion of the fit part (median normalised nearest-neighbour distance "
                       f"{ov['median_distance']:.3g} < {ov['threshold']:g}): the held-out score flatters; validate "
                       f"on a log of a different trajectory (--validate)"
                       + (" or pool the selection's score with leave-region-out (--score pooled)"
                          if self.heldout_role == "tail" and self.selection_score == "heldout" else ""))
        one_way = one_direction_joints(self.signals, self.heldout_idx)
        if one_way:
            names = ", ".join(str(self.numbers()[j]) for j in one_way)
            out.append(f"WARNING: the held-out part moves joint(s) {names} in one direction only (fewer than "
                       f"{100 * ONE_DIRECTION_FRACTION:g} % of the samples faster than {ONE_DIRECTION_SPEED_RAD_S:g} "
                       f"rad/s go the other way): it cannot tell Coulomb friction from a torque offset there and may "
                       f"reject both; validate on a log that reverses them (--validate)")
        b = self.baseline
        if b and self.selection.selected:
            after = float(np.sum(self.rms("after", raw=True)))
            if after > b["residual_rms_raw_sum_Nm"] * (1 + 1e-9):  # (equal: the same law, to rounding)
                out.append(f"WARNING: on the held-out raw torque the diagnosed model ({after:.4g} N m summed) is "
                           f"worse than {b['what']} ({b['residual_rms_raw_sum_Nm']:.4g} N m)")
        return out

    def _rest_json(self) -> dict | None:
        if self.sample_mask is None:
            return None

        def lst(x):
            return [None if not np.isfinite(v) else float(v) for v in x]

        return {"rest_speed_rad_s": self.rest_speed_rad_s,
                "meaning": "samples with |q'_f| below rest_speed_rad_s (filtered velocity, per joint) are left out of "
                           "the fit AND of every held-out score: at rest friction is static (stiction balances the "
                           "applied torque) and no velocity-based effect predicts it; their residual is reported here",
                "masked_fraction": [float(x) for x in self.masked_fraction()],
                "heldout_rms_at_rest_before_Nm": lst(self.rms("before", "held", at_rest=True)),
                "heldout_rms_at_rest_after_Nm": lst(self.rms("after", "held", at_rest=True))}

    def to_json(self) -> dict:
        """The diagnosis JSON schema, shared with the VELOCE command."""
        sel = self.selection
        effects = []
        corrs = self.corrections or [None] * len(sel.selected)
        for st, cand, th, se, fl, co in zip(sel.steps, sel.selected, sel.theta, sel.stderr, sel.flags, corrs):
            effects.append({
                "name": cand.effect.name,
                "joints": [self.numbers()[j] for j in cand.joints],
                "meaning": cand.effect.meaning,
                "hyper": dict(cand.effect.hyper),
                "parameters": {p: float(v) for p, v in zip(cand.effect.param_names, th)},
                "stderr": {p: float(v) for p, v in zip(cand.effect.param_names, se)},
                "units": {p: u for p, u in zip(cand.effect.param_names, cand.effect.param_units)},
                "flags": list(fl),
                "heldout_rms_before_Nm": [float(x) for x in st.heldout_rms_before_Nm],
                "heldout_rms_after_Nm": [float(x) for x in st.heldout_rms_after_Nm],
                "heldout_rel_improvement": st.heldout_rel_improvement,
                "f_test_pvalue": st.f_pvalue,
                "selection_round": st.selection_round,
                "correction": co,
            })
        rej = sel.rejected
        out = {
            "model": self.model_name,
            "joints": list(self.joint_names),
            "scored_joints": self.numbers(),
            "effects": effects,
            "effects_by_joint": self.effects_by_joint(),
            "residual_rms_before_Nm": [float(x) for x in self.rms("before")],
            "residual_rms_after_Nm": [float(x) for x in self.rms("after")],
            "residual_rms_before_fit_part_Nm": [float(x) for x in self.rms("before", "fit")],
            "residual_rms_after_fit_part_Nm": [float(x) for x in self.rms("after", "fit")],
            "residual_rms_raw_before_Nm": [_num(x) for x in self.rms("before", raw=True)],
            "residual_rms_raw_after_Nm": [_num(x) for x in self.rms("after", raw=True)],
            "simulation_gap_before": None,
            "simulation_gap_after": None,
            "verdict": self.verdict(),
            "first_rejected": None if rej is None else {"candidate": self.label(rej.candidate), "reason": rej.reason},
            "rest_mask": self._rest_json(),
            "segments": self.segments,
            "heldout_role": self.heldout_role,
            "selection_score": self.selection_score,
            "heldout_overlap": self.heldout_overlap,
            "warnings": self.warnings(),
            "baseline_plain_friction": self.baseline,
            "window_choice": None if self.window_choice is None else self.window_choice.to_json(),
            "ambiguities": [] if self.review is None else self.review.to_json(),
            "absorbed_effects": [] if self.review is None else list(self.review.absorbed),
            "model_file_withheld": self.model_file_withheld(),
            "method": {
                "signals": self.signals.method,
                "heldout": self._heldout_text(),
                "selection": "greedy forward selection, weighted least squares on the fit part; accept if the held-out "
                             "RMS of the acted joints falls by >= threshold and an F-test on the fit part with "
                             f"N_eff = {sel.n_eff:.0f} effective residuals is significant",
                "raw_residual": "residual_rms_raw_*: held-out RMS on the RAW (unfiltered) measured torque, model "
                                "torque = nominal + selected effects evaluated on the filtered q, q', q'' (not "
                                "smoothed); reported only, the selection uses the smoothed residual_rms_*",
                "stderr": "from (A^T W A)^-1 scaled by the residual variance and N_rows/N_eff (correlated samples)",
                "scored_joints": "per-joint lists and 'joints' are of the scored joints (scored_joints: their "
                                 "numbers in the model; --joints); the nominal model had every joint's state",
            },
            "elapsed_s": self.elapsed_s,
        }
        if self.extra:
            out.update(self.extra)
        return out


def diagnose(log, model, joint_effects: Sequence[Effect] | None = None, extra_effects: Sequence[Effect] = (),
             heldout_fraction: float = 0.3, window_s: float | str | None = None, degree: int = 3,
             criteria: SelectionCriteria | None = None, rest_speed_rad_s: float | None = None,
             validation=(), stable: bool = False, physical: bool | None = None, bootstrap=None,
             prune_absorbed: bool = True, score: str | None = None) -> DiagnosisResult:
    """Run the whole model-discrepancy workflow on ``log`` with any nominal ``model``.

    ``log``: one :class:`~veloce_pin.measurement.logs.Log` or a sequence of logs to FIT on;
    ``validation``: logs to select and score on. Each log is a segment (filtered on its own, no
    derivative, split or duration across a seam; the F-test's N_eff sums the fit durations of the
    segments). Without ``validation`` the held-out part is the last ``heldout_fraction`` of every fit
    log's duration; whether it replays motion of the fit part is measured (:func:`motion_overlap`) and
    reported (``to_json()['heldout_overlap']``): a tail that repeats the fit part flatters the score.

    ``model`` must provide ``name`` (str), ``joint_names`` (n names in log order),
    ``nominal_torque(sig) -> (N, n)`` [N m] and ``model_effects() -> list[Effect]`` (its own
    candidates, e.g. rigid-body parameters). ``joint_effects`` defaults to
    :func:`veloce_pin.diagnosis.effects.default_joint_effects`; ``extra_effects`` are appended.

    ``rest_speed_rad_s`` [rad/s] (default None: no mask): samples of joint j with |q'_f,j| below it
    (filtered velocity) are left out of the fit and of every held-out score of joint j
    (``select_effects`` ``sample_mask``), as friction identification leaves out near-zero velocities
    (Sec. V-B, :mod:`veloce_pin.identification.friction`): at rest the friction is static, it balances
    whatever torque is applied and no function of the velocity predicts it. A joint with fewer than
    10 moving samples in the fit or held-out part is not masked. The masked fraction and the
    at-rest residual are reported (``DiagnosisResult.to_json()['rest_mask']``).

    Scored joints: a log with ``scored_joints`` (``--joints``) is scored and fitted on those joints only (the
    nominal torque still uses every joint's state); ``to_json()['scored_joints']`` gives their numbers.

    ``stable`` (opt-in): stable naming by a block bootstrap (:func:`veloce_pin.diagnosis.stability.select_stable`,
    settings ``bootstrap``), the JSON gets ``selection_frequency`` and ``bootstrap``. ``physical``: the selected
    effects refitted under their physical constraints (:func:`veloce_pin.diagnosis.physical.physical_refit`: every
    link's pseudo-inertia positive definite, friction >= 0, 1 + g > 0; the regularisation weight chosen on the
    validation logs, else by leave-region-out on the fit part), the JSON gets ``active_constraints``,
    ``physical_refit`` and ``standard_parameters``. Default (None): on for a nominal model with link inertial parameters
    (``model.standard_parameters``, a URDF robot), whose candidates are then absolute physical quantities (the
    nominal has no friction, so a friction coefficient < 0 is non-physical); off for a nominal that already models
    friction and drives (VELOCE's), whose candidates are changes of modelled quantities and may be negative.

    ``window_s`` [s]: the filter window of the signals. ``"auto"``: chosen by the raw measured torque that the
    acceleration filtered with it explains (:func:`veloce_pin.diagnosis.window.choose_window`; JSON
    ``window_choice``). Default (None):
    ``"auto"`` for a nominal model with link inertial parameters (a URDF robot, whose logs come from any sensor and
    sampling), :data:`veloce_pin.identification.settings.DIAGNOSIS_WINDOW_S` otherwise.

    ``score``: what the selection scores candidates on. ``"heldout"``: the held-out part (the validation logs, else
    the tail). ``"pooled"`` (no validation logs; with ``stable``, every resample's score): the tail pooled with
    leave-region-out on the fit part (module doc; the folds of the refit's choice of lambda,
    :func:`veloce_pin.diagnosis.physical.region_folds`), so an effect is named for what it predicts on motion its
    fit did not see, which the tail of one run may not show (a joint moved one way only, a repeat of the fit
    motion). Default (None): ``"pooled"`` on the physically consistent route without validation logs when the fit
    part visits enough distinct configurations, else ``"heldout"``.

    After the selection, :func:`veloce_pin.diagnosis.ambiguity.review_selection` drops the effects that only
    absorb a stronger effect's shape (``prune_absorbed``; JSON ``absorbed_effects``) and groups the candidates
    the log cannot tell apart (JSON ``ambiguities``).
    """
    import time

    from veloce_pin.diagnosis.effects import default_joint_effects

    t0 = time.perf_counter()
    if (isinstance(degree, bool) or not isinstance(degree, (int, np.integer))
            or not MIN_FILTER_DEGREE <= degree <= MAX_FILTER_DEGREE):
        raise ArgumentError(f"degree must be an integer {MIN_FILTER_DEGREE}..{MAX_FILTER_DEGREE} (local polynomial "
                            f"degree), got {degree!r}")
    window_choice = None
    if window_s is None:
        window_s = "auto" if hasattr(model, "standard_parameters") else DIAGNOSIS_WINDOW_S
    every = [(f"log {k}", lg) for k, lg in enumerate(as_logs(log), 1)]
    every += [(f"validation log {k}", lg) for k, lg in enumerate(as_logs(validation), 1)]

    def check(window, limits: bool):  # every scored joint of every log must move (checks.check_excitation)
        for name, lg in every:
            source = f"diagnosis: {name if len(every) > 1 else 'log'}"
            check_excitation(lg, n_joints=len(model.joint_names), window_s=window, degree=degree, require="scored",
                             source=source)
            if limits and hasattr(model, "check_log"):  # a URDF's position and effort limits (UrdfModel.check_log)
                model.check_log(lg, source=source)

    if isinstance(window_s, str):
        if window_s != "auto":
            raise ArgumentError(f"window_s must be a window [s] or 'auto', got {window_s!r}")
        from veloce_pin.diagnosis.window import choose_window

        check(None, limits=True)  # a log no window can help, refused as it is
        window_choice = choose_window(log, model, validation, degree, heldout_fraction)
        window_s = window_choice.window_s
        check(window_s, limits=False)  # the limits do not depend on the window
    else:
        check(window_s, limits=True)
    if score not in (None, "heldout", "pooled"):
        raise ArgumentError(f"score must be 'heldout' or 'pooled', got {score!r}")
    if score == "pooled" and as_logs(validation):
        raise ArgumentError("score 'pooled' pools the tail with the fit logs' own regions: it takes no validation logs")
    pr = Problem(log, model, window_s, degree, heldout_fraction, rest_speed_rad_s, validation)
    sig, r = pr.sig, pr.residual
    crit = criteria or SelectionCriteria(decorrelation_time_s=window_s)
    effects = list(model.model_effects()) + list(default_joint_effects() if joint_effects is None else joint_effects)
    effects += list(extra_effects)
    effects = pr.effects(effects)
    if physical is None:
        physical = hasattr(model, "standard_parameters")
    extra, design, grown = None, None, (None, None)
    if score is None and (not physical or pr.validation):
        score = "heldout"
    pooled = None if score is None else score == "pooled"  # None: pooled if the fit part can be cut into regions
    if stable:
        from veloce_pin.diagnosis.stability import select_stable

        st = select_stable(r, sig, pr.fit, pr.held, effects, crit, pr.column_filter, pr.mask, bootstrap, pooled,
                           model if physical and hasattr(model, "standard_parameters") else None)
        sel, design = st.selection, st.design
        score = "pooled" if design.folds else "heldout"
        extra = {"selection_frequency": st.frequency_json(), "bootstrap": st.method_json()}
    elif physical:  # the plain selection (the operations of select_effects), keeping its design for the refit
        design = Design(r, sig, pr.fit, pr.held, effects, pr.column_filter, pr.mask, pooled)
        score = "pooled" if design.folds else "heldout"
        n_eff = effective_samples(design, sig, pr.fit, crit)
        sel = final_selection(design, sig, *forward_select(design, crit, n_eff, bounded=True), n_eff,
                              pr.column_filter)
        grown = grow_after_physical_refit(design, sig, sel, crit, n_eff, pr.column_filter, model, pr.validation)
        sel = grown[0]
    else:
        sel = select_effects(r, sig, pr.fit, pr.held, effects, crit, column_filter=pr.column_filter,
                             sample_mask=pr.mask, pooled=pooled)
    # post-selection review (diagnosis.ambiguity): absorbed effects dropped, indistinguishable rivals grouped
    from veloce_pin.diagnosis.ambiguity import review_selection
    review = review_selection(sel, r, sig, pr.fit, pr.held, crit, pr.column_filter, pr.mask, prune=prune_absorbed)
    sel = review.selection
    res = DiagnosisResult(model.name, list(pr.joint_names), sig, pr.fit, pr.held, r, r - sel.correction_Nm, sel,
                          heldout_fraction, sample_mask=pr.mask,
                          rest_speed_rad_s=None if rest_speed_rad_s is None else float(rest_speed_rad_s),
                          residual_raw_before_Nm=pr.residual_raw,
                          residual_raw_after_Nm=pr.residual_raw - sel.correction_unfiltered_Nm,
                          window_s=float(window_s), degree=int(degree), segments=pr.segments.info(),
                          heldout_role="validation" if pr.validation else "tail", selection_score=score,
                          heldout_overlap=motion_overlap(sig, pr.fit, pr.held),
                          joint_numbers=None if pr.joints is None else [j + 1 for j in pr.joints],
                          model_joint_names=None if pr.joints is None else list(model.joint_names),
                          review=review, window_choice=window_choice)
    res.baseline = _plain_friction_baseline(pr, r)
    if physical:
        # the last round's refit is that of the final selection unless the review changed it
        res = _physical(res, design, model, extra, grown[1] if sel is grown[0] else None, pr.validation)
    else:
        res.extra = extra
    res.physical = True if physical else (False if hasattr(model, "standard_parameters") else None)
    res.elapsed_s = time.perf_counter() - t0
    return res


def _used_rms(r: np.ndarray, idx: np.ndarray, mask: np.ndarray | None, at_rest: bool = False) -> np.ndarray:
    """(n,) per-joint RMS [N m] of ``r`` on the samples ``idx`` the (N, n) ``mask`` uses (True), or with ``at_rest``
    on those it leaves out; NaN for a joint without such samples (and, with no mask, for ``at_rest``)."""
    if mask is None:
        return np.full(r.shape[1], np.nan) if at_rest else np.sqrt(np.mean(r[idx] ** 2, axis=0))
    out = np.full(r.shape[1], np.nan)
    for j in range(r.shape[1]):
        m = mask[idx, j] != at_rest
        if np.any(m):
            out[j] = np.sqrt(np.mean(r[idx[m], j] ** 2))
    return out


def _plain_friction_baseline(pr, residual: np.ndarray) -> dict:
    """The baseline a diagnosis must beat: a plain per-joint Coulomb + viscous + offset least-squares fit on the same
    fit part (every joint, no selection, no rigid-body refit), scored on the same held-out samples: per-joint RMS
    [N m] of the smoothed and of the raw residual."""
    from veloce_pin.diagnosis.effects import CoulombFriction, TorqueOffset, ViscousFriction

    design = Design(residual, pr.sig, pr.fit, pr.held, [CoulombFriction(), ViscousFriction(), TorqueOffset()],
                    pr.column_filter, pr.mask)
    cands = design.candidates
    cols = np.concatenate([c.cols for c in cands])
    th, _, sse_h, _, _ = fit_columns(design, cols, np.ones(design.n))
    theta = [th[np.searchsorted(cols, c.cols)] for c in cands]
    raw = pr.residual_raw - unfiltered_correction(pr.sig, cands, theta, design.n)
    Nh = design.parts["held"][3]
    raw_rms = _used_rms(raw, pr.held, pr.mask)
    smooth = np.sqrt(sse_h / np.maximum(Nh, 1))
    return {"what": "a plain per-joint Coulomb + viscous + offset least-squares fit",
            "residual_rms_Nm": [float(x) for x in smooth], "residual_rms_sum_Nm": float(np.sum(smooth)),
            "residual_rms_raw_Nm": [float(x) for x in raw_rms], "residual_rms_raw_sum_Nm": float(np.sum(raw_rms)),
            "meaning": "held-out residual RMS of the baseline fitted on the same fit part (no selection, no "
                       "rigid-body refit), smoothed and raw as residual_rms_* / residual_rms_raw_*"}


def _physical(res: DiagnosisResult, design: Design, model, extra: dict | None, pf=None,
              held_is_validation: bool = False) -> DiagnosisResult:
    """``res`` with its selected effects refitted under their physical constraints
    (:func:`veloce_pin.diagnosis.physical.physical_refit` on ``design``: lambda scored on its held-out part when that
    is validation logs, else by leave-region-out on its fit part); the JSON keys of the refit added to ``extra``."""
    from veloce_pin.diagnosis.physical import physical_refit

    extra = dict(extra or {})
    sel = res.selection
    if not sel.selected:
        extra.update({"active_constraints": [], "active_constraint_lines": [], "standard_parameters": None})
        return replace(res, extra=extra)
    rb_model = model if hasattr(model, "standard_parameters") else None
    if pf is None:  # else: the refit of this very selection, already computed (grow_after_physical_refit)
        pf = physical_refit(design, sel.selected, sel.theta, sel.weights, rb_model, held_is_validation)
    # an effect the constraints set to zero (every parameter on a zero lower bound, e.g. a Stribeck excess F_s >= 0
    # whose least-squares value was negative) adds no torque: it is not named. The other parameters are the same
    # constrained optimum with it removed (its parameters are already fixed at 0), so nothing is refitted.
    zero = [bool(np.all(c.effect.bounds() == 0) and np.all(t == 0)) for c, t in zip(sel.selected, pf.theta)]
    extra["constrained_to_zero"] = [res.label(c) for c, z in zip(sel.selected, zero) if z]
    theta = [t for t, z in zip(pf.theta, zero) if not z]
    if any(zero):
        keep = [k for k, z in enumerate(zero) if not z]
        kept = {id(sel.selected[k]) for k in keep}
        steps = [st for st in sel.steps if id(st.candidate) in kept]  # the record of the named effects only
        sel = replace(sel, selected=[sel.selected[k] for k in keep], theta=[sel.theta[k] for k in keep],
                      stderr=[sel.stderr[k] for k in keep], flags=[sel.flags[k] for k in keep], steps=steps)
        res = replace(res, selection=sel)
    note = {"method": "physically consistent refit (diagnosis.physical)", "lambda": pf.lambda_chosen}
    res = res.with_parameters(theta, [dict(note) for _ in sel.selected])
    extra.update(pf.to_json())
    extra["active_constraint_lines"] = pf.lines()
    # the refitted link parameters (Pinocchio's ordering, model.standard_names()): what a written model carries
    extra["standard_parameters"] = None if pf.standard_parameters is None else {
        k: float(v) for k, v in zip(model.standard_names(), pf.standard_parameters)}
    return replace(res, extra=extra)


#: Shortest fit or held-out part, in filter windows [-] (:meth:`Problem.split`). ASSUMPTION: 3 windows, as a log
#: must last (:func:`veloce_pin.measurement.checks.check_excitation`): the filtered residual of a part then holds a
#: few independent values per joint (neighbours within a window share data).
MIN_PART_WINDOWS = 3

#: Time inserted between two concatenated segments [s] (ASSUMED, any value > the filter window works):
#: each log's time stamps are shifted to start this long after the previous log's end, so the concatenated
#: time axis stays increasing; no filter, derivative, split or duration ever spans the seam (module doc).
SEGMENT_GAP_S = 1.0


def as_logs(logs) -> list:
    """A single log or a sequence of logs, as a list of single-segment logs.

    A log of several segments (:attr:`~veloce_pin.measurement.logs.Log.segments`: runs joined by
    :func:`~veloce_pin.measurement.logs.concatenate_logs`, a CSV with a time gap) becomes one log per segment
    (:meth:`~veloce_pin.measurement.logs.Log.slice`), so that it is treated exactly as the same runs given as a
    list: the one segment mechanism of :class:`Segments` (filtering, splits and N_eff per segment, never the gap)."""
    if logs is None:
        return []
    seq = list(logs) if isinstance(logs, (list, tuple)) else [logs]
    out = []
    for lg in seq:
        segs = getattr(lg, "segments", None)
        if segs is not None and len(segs) > 1:
            out.extend(lg.slice(a, b) for a, b in segs)
        else:
            out.append(lg)
    return out


def _scored_joints(logs, n: int) -> tuple[int, ...] | None:
    """The 0-based joints the logs ask to score / fit (``Log.scored_joints``, ``--joints``); None: all ``n``."""
    sels = {getattr(lg, "scored_joints", None) for lg in logs}
    if len(sels) > 1:
        raise ArgumentError(f"the logs score different joints ({sorted(str(s) for s in sels)}); give one --joints")
    sel = sels.pop() if sels else None
    if sel is None or tuple(sel) == tuple(range(n)):
        return None
    return tuple(int(j) for j in sel)


def restrict_signals(sig: Signals, joints: Sequence[int]) -> Signals:
    """The signals of the ``joints`` columns only (time, Cartesian motion, settings kept)."""
    J = list(joints)

    def sub(a):
        return None if a is None else a[:, J]

    return replace(sig, q_rad=sig.q_rad[:, J], dq_rad_s=sig.dq_rad_s[:, J], ddq_rad_s2=sig.ddq_rad_s2[:, J],
                   tau_Nm=sig.tau_Nm[:, J], tau_nominal_Nm=sub(sig.tau_nominal_Nm),
                   near_reversal=sub(sig.near_reversal))


class _ScoredRowsBlock(Effect):
    """A block effect of the nominal model restricted to the rows of the scored joints.

    Its regressor needs every joint's state (e.g. the rigid-body regressor of the URDF rnea), so it is
    evaluated on the FULL signals (``full_sig``) and only the rows ``joints`` are kept; name, parameters,
    bounds and flags are the wrapped effect's (a written model names the wrapped effect)."""

    per_joint = False

    def __init__(self, effect: Effect, full_sig: Signals, joints: Sequence[int]):
        self.effect, self._sig, self._rows = effect, full_sig, list(joints)
        self.name, self.meaning, self.hyper = effect.name, effect.meaning, effect.hyper
        self.param_names, self.param_units = effect.param_names, effect.param_units
        self.lower_bounds, self.velocity_nonlinear = effect.lower_bounds, effect.velocity_nonlinear

    def block(self, sig: Signals) -> np.ndarray:
        if sig.n_samples != self._sig.n_samples or not np.array_equal(sig.t_s, self._sig.t_s):
            raise InvariantError("a scored-joints block effect evaluated on other signals than its own")
        return np.asarray(self.effect.block(self._sig), dtype=float)[:, self._rows, :]

    def bounds(self) -> np.ndarray:
        return self.effect.bounds()

    def flags(self, values, stderr, joint=None) -> list[str]:
        return self.effect.flags(values, stderr, joint)

    def __getattr__(self, name):  # e.g. ``base`` (the base-parameter set of the rigid-body effect)
        if name == "effect":
            raise AttributeError(name)
        return getattr(self.effect, name)


def _concat_signals(sigs: Sequence[Signals], offsets: Sequence[float]) -> Signals:
    """One Signals of several segments (per-log filtered), time stamps shifted by ``offsets`` [s]."""
    if len(sigs) == 1 and offsets[0] == 0.0:
        return sigs[0]

    def cat(name):
        vals = [getattr(s, name) for s in sigs]
        return None if any(v is None for v in vals) else np.concatenate(vals)

    t = np.concatenate([s.t_s + o for s, o in zip(sigs, offsets)])
    index, k0 = [], 0
    for s in sigs:
        index.append(s.index + k0)
        k0 += int(s.index[-1]) + 1 if s.index is not None and s.index.size else s.n_samples
    settings = dict(sigs[0].settings)
    settings["segments"] = len(sigs)
    return Signals(t, cat("q_rad"), cat("dq_rad_s"), cat("ddq_rad_s2"), cat("tau_Nm"),
                   sigs[0].method + f"; filtered per log ({len(sigs)} segments, nothing crosses a log boundary)",
                   near_reversal=cat("near_reversal"), settings=settings,
                   index=None if any(s.index is None for s in sigs) else np.concatenate(index))


class Segments:
    """Per-log filtered signals of several logs, concatenated (roles ``"fit"`` / ``"validation"``).

    Each log is a segment: its signals are filtered on its own (:func:`prepare_signals`), the
    smoothing operator of the parallel filtering is block diagonal (one block per log), and the time
    stamps of segment k > 0 are shifted to start :data:`SEGMENT_GAP_S` after segment k - 1's end.
    With one log this is exactly the single-log set-up (same operator, same time stamps).
    """

    def __init__(self, logs, window_s, degree, roles: Sequence[str]):
        from scipy.sparse import block_diag

        sigs, Ls, offsets, raw = [], [], [], []
        end = None
        for log in logs:
            s, _ = prepare_signals(log, window_s, degree, trim=False)
            off = 0.0 if end is None else end + SEGMENT_GAP_S - float(s.t_s[0])
            end = float(s.t_s[-1]) + off
            sigs.append(s)
            offsets.append(off)
            Ls.append(smoothing_matrix(s.t_s, window_s, degree))
            raw.append(np.asarray(log.tau_Nm, dtype=float))
        self.sig = _concat_signals(sigs, offsets)
        self.L = Ls[0] if len(Ls) == 1 else block_diag(Ls, format="csr")
        self.tau_raw = raw[0] if len(raw) == 1 else np.concatenate(raw)
        self.bounds = []
        k0 = 0
        for s, role in zip(sigs, roles):
            self.bounds.append((k0, k0 + s.n_samples, role))
            k0 += s.n_samples

    def info(self) -> list[dict]:
        """JSON description of the segments (sample ranges in the concatenated signals, roles, durations [s])."""
        t = self.sig.t_s
        return [{"segment": k + 1, "role": role, "samples": [int(a), int(b)], "duration_s": float(t[b - 1] - t[a])}
                for k, (a, b, role) in enumerate(self.bounds)]


class Problem:
    """Filtered signals, nominal residual, fit / held-out split and rest mask of the logs (the common
    set-up of :func:`diagnose` and :func:`refit`).

    Scored joints (``Log.scored_joints``, ``--joints``): the nominal torque is computed on every joint's state,
    then ``sig``, ``residual``, ``residual_raw`` and ``joint_names`` keep the scored joints only (``joints``, 0-based
    in the model; ``full_sig`` the signals of every joint); :meth:`effects` restricts the block effects' rows.

    ``log``: one log or a sequence of logs to FIT on; ``validation``: logs to select and score on (none:
    the held-out part is the last ``heldout_fraction`` of the duration of every fit log). Each log is a
    segment (:class:`Segments`); half a window at both ends of every segment is left out of fit and
    held-out parts (one-sided filter windows), and with a held-out tail a window before it too."""

    def __init__(self, log, model, window_s, degree, heldout_fraction, rest_speed_rad_s, validation=()):
        logs, vlogs = as_logs(log), as_logs(validation)
        if not logs:
            raise ArgumentError("no log to fit on")
        n = logs[0].n_joints
        for lg in logs + vlogs:
            if lg.n_joints != n:
                raise DataError(f"the logs have different joint counts ({n} and {lg.n_joints})")
        if len(model.joint_names) != n:
            raise ModelError(f"the log has {n} joints but the model '{model.name}' has {len(model.joint_names)} "
                             f"({', '.join(model.joint_names)})")
        seg = Segments(logs + vlogs, window_s, degree, ["fit"] * len(logs) + ["validation"] * len(vlogs))
        self.segments = seg
        sig = seg.sig
        L = seg.L
        self.column_filter = lambda X: L @ X
        tau_nom_raw = np.asarray(model.nominal_torque(sig), dtype=float)
        if tau_nom_raw.shape != sig.q_rad.shape or not np.all(np.isfinite(tau_nom_raw)):
            raise ModelError(f"the nominal model '{model.name}' returned a torque of shape {tau_nom_raw.shape} "
                             f"or with NaN/inf; expected finite ({sig.n_samples}, {n})")
        if (big := np.abs(tau_nom_raw) > MAX_ABS_TORQUE_NM).any():
            i, j = (int(v) for v in np.argwhere(big)[0])
            raise ModelError(f"the nominal model '{model.name}' gives joint {j + 1} a torque of "
                             f"{tau_nom_raw[i, j]:.3g} N m on this log, above the credible {MAX_ABS_TORQUE_NM:.0e} N m "
                             f"(a mass or inertia out of range, or a unit error, in the model)")
        tau_nom = self.column_filter(tau_nom_raw)
        sig = replace(sig, method=sig.method + "; parallel filtering: the nominal torque and every effect column are "
                      "passed through the same local-polynomial smoother as the measured torque; half a window "
                      "excluded at both ends", tau_nominal_Nm=tau_nom_raw)
        self.residual = sig.tau_Nm - tau_nom
        self.residual_raw = seg.tau_raw - tau_nom_raw  # raw measured torque (same samples)
        self.full_sig, self.joints = sig, _scored_joints(logs + vlogs, n)
        self.joint_names = list(model.joint_names)
        if self.joints is not None:  # --joints: score / fit these only (the nominal torque had every joint's state)
            J = list(self.joints)
            sig = restrict_signals(sig, J)
            self.residual, self.residual_raw = self.residual[:, J], self.residual_raw[:, J]
            self.joint_names = [self.joint_names[j] for j in J]
            n = len(J)
        self.n, self.sig = n, sig
        self.validation = bool(vlogs)
        self.heldout_fraction = heldout_fraction
        self.fit, self.held = self.split(window_s)
        self.mask = None
        if rest_speed_rad_s is not None:
            if not float(rest_speed_rad_s) >= 0:
                raise ArgumentError(f"rest_speed_rad_s must be >= 0 rad/s, got {rest_speed_rad_s}")
            mask = np.abs(sig.dq_rad_s) >= float(rest_speed_rad_s)
            for j in range(n):
                if np.count_nonzero(mask[self.fit, j]) < 10 or np.count_nonzero(mask[self.held, j]) < 10:
                    mask[:, j] = True  # (nearly) never moving: keep all its samples rather than none
            self.mask = mask

    def split(self, window_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(fit, held-out) sample indices for a filter window ``window_s`` [s] (class doc): half a window left out at
        both ends of every segment and, before a held-out tail, a window. Each part must last
        :data:`MIN_PART_WINDOWS` windows (summed over the segments), else a :class:`DataError`."""
        fit, held = self._split(window_s)
        t = self.sig.t_s
        for name, idx in (("fit", fit), ("held-out", held)):
            consecutive = np.diff(idx) == 1
            d = float(np.sum(t[idx[1:][consecutive]] - t[idx[:-1][consecutive]])) if idx.size > 1 else 0.0
            if d < MIN_PART_WINDOWS * window_s:
                how = (f"held-out fraction {self.heldout_fraction:g}" if not self.validation else
                       "the validation log(s)" if name == "held-out" else "the fit log(s)")
                raise DataError(f"the {name} part ({how}) lasts {d:.3g} s, less than {MIN_PART_WINDOWS} filter "
                                f"windows of {1e3 * window_s:g} ms: too short to fit or score on")
        return fit, held

    def _split(self, window_s: float) -> tuple[np.ndarray, np.ndarray]:
        t, vlogs = self.sig.t_s, self.validation
        if len(self.segments.bounds) == 1 and not vlogs:
            return split_heldout(t, self.heldout_fraction, gap_s=window_s, edge_s=0.5 * window_s)
        fit, held = [], []
        for a, b, role in self.segments.bounds:
            if role == "fit" and not vlogs:
                f, h = split_heldout(t[a:b], self.heldout_fraction, gap_s=window_s, edge_s=0.5 * window_s)
            else:  # the whole segment, but half a window at both ends
                ts = t[a:b]
                f = h = np.flatnonzero((ts >= ts[0] + 0.5 * window_s) & (ts <= ts[-1] - 0.5 * window_s))
            (fit if role == "fit" else held).append(f + a)
            if role == "fit" and not vlogs:
                held.append(h + a)
        return np.concatenate(fit), np.concatenate(held)

    def effects(self, effects: Sequence[Effect], full_sig: Signals | None = None) -> list[Effect]:
        """The candidate effects on the scored joints: block effects restricted to their rows
        (:class:`_ScoredRowsBlock`, evaluated on ``full_sig``, default the problem's signals of every joint);
        per-joint effects read the restricted signals' columns as they are."""
        if self.joints is None:
            return list(effects)
        full = self.full_sig if full_sig is None else full_sig
        return [e if e.per_joint else _ScoredRowsBlock(e, full, self.joints) for e in effects]


def refit(log, model, selected: Sequence[Candidate], weights: np.ndarray, heldout_fraction: float = 0.3,
          window_s: float = DIAGNOSIS_WINDOW_S, degree: int = 3, rest_speed_rad_s: float | None = None,
          validation=()) -> list[np.ndarray]:
    """Fit the GIVEN candidates (no selection) on another ``log`` with the same nominal ``model``,
    filtering, split, rest mask and per-joint ``weights`` [1/(N m)^2]; the parameters per candidate
    (the fit part only, as in :func:`~veloce_pin.diagnosis.selection.select_effects`). Used to measure an
    estimator's bias on a simulated log whose truth is known."""
    pr = Problem(log, model, window_s, degree, heldout_fraction, rest_speed_rad_s, validation)
    if pr.joints is not None:
        raise ArgumentError("refit: the log scores a subset of the joints (--joints); refit scores every joint")
    effects: list[Effect] = []
    for c in selected:
        if not any(c.effect is e for e in effects):
            effects.append(c.effect)
    design = Design(pr.residual, pr.sig, pr.fit, pr.held, effects, pr.column_filter, pr.mask)
    cols = []
    for c in selected:
        match = [d for d in design.candidates if d.effect is c.effect and d.joints == c.joints]
        if not match:
            raise ArgumentError(f"refit: {c.label} does not act on the same joints in the new log")
        cols.append(match[0].cols)
    th = fit_columns(design, np.concatenate(cols), np.asarray(weights, dtype=float))[0]
    out, pos = [], 0
    for c in cols:
        out.append(th[pos:pos + c.size])
        pos += c.size
    return out
