"""Applying a diagnosed model to other logs, without refitting, and the motion it was fitted on.

:func:`apply_model` evaluates a diagnosed model on logs it was NOT fitted on: the nominal model (the "before"
torque) and either the nominal model plus the written effects with their written parameters
(:func:`veloce_pin.diagnosis.report.load_augmented_model`) or another nominal model (e.g. VELOCE's augmented
parameters) as the "after" torque. Each log is a segment, filtered on its own with the diagnosis' window and
degree (:mod:`veloce_pin.diagnosis.engine`); the residual RMS before / after is reported on the raw measured torque
(model on the filtered q, q', q'') and on the smoothed torque, on every sample but half a filter window at both ends
of each log (:class:`AppliedModel`).

The fitted motion is written with the model in two forms. :func:`motion_domain` is, per joint, the fit part's
position range and largest speed; :func:`domain_excursion` measures how far an applied log leaves it, where a
position-dependent effect or a friction law is extrapolated. :func:`motion_samples` keeps points of the fit part's
(q, q') trajectory (:class:`FittedMotion`); against them an applied log's motion is measured as the diagnosis
measures a held-out part (:func:`veloce_pin.diagnosis.engine.trajectory_overlap`): a log that repeats the fitted
motion shows how the model holds on a repeat, not on another trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from veloce_pin.diagnosis.effects import Effect
from veloce_pin.diagnosis.engine import (
    ONE_DIRECTION_SPEED_RAD_S,
    Segments,
    as_logs,
    motion_scale,
    trajectory_overlap,
)
from veloce_pin.diagnosis.selection import Candidate, unfiltered_correction
from veloce_pin.exceptions import ArgumentError, DataError, ModelError
from veloce_pin.identification.settings import DIAGNOSIS_WINDOW_S
from veloce_pin.measurement.checks import MAX_ABS_TORQUE_NM, check_excitation
from veloce_pin.measurement.signals import Signals

__all__ = ["apply_model", "AppliedModel", "motion_domain", "domain_excursion", "DOMAIN_WARNING_FRACTION",
           "FittedMotion", "motion_samples", "FITTED_MOTION_POINTS"]


@dataclass
class AppliedModel:
    """Residuals of a nominal model and of the augmented model on logs they were NOT fitted on
    (:func:`apply_model`); scored on ``idx`` (every sample but half a filter window at both ends of each log)."""

    model_name: str
    joint_names: list[str]
    signals: Signals
    idx: np.ndarray
    residual_before_Nm: np.ndarray  # (N, n) smoothed torque - smoothed nominal torque [N m]
    residual_after_Nm: np.ndarray  # (N, n) ... - smoothed augmented-model torque [N m]
    residual_raw_before_Nm: np.ndarray  # (N, n) raw measured torque - nominal torque [N m]
    residual_raw_after_Nm: np.ndarray  # (N, n) raw measured torque - augmented-model torque [N m]
    segments: list
    source: str = ""
    effects: list = field(default_factory=list)  # labels of the applied effects
    # per joint, how far these logs leave the motion the model was fitted on (:func:`domain_excursion`); None
    # when the model file records no fitted motion
    outside_fitted_domain: list | None = None
    # how close these logs' motion lies to the fitted motion's points (:func:`trajectory_overlap`); None when the
    # model file keeps none
    fitted_motion_overlap: dict | None = None

    def rms(self, which: str = "before", raw: bool = False) -> np.ndarray:
        """(n,) residual RMS [N m] on the scored samples."""
        if raw:
            r = self.residual_raw_before_Nm if which == "before" else self.residual_raw_after_Nm
        else:
            r = self.residual_before_Nm if which == "before" else self.residual_after_Nm
        return np.sqrt(np.mean(r[self.idx] ** 2, axis=0))

    def to_json(self) -> dict:
        out = {"model": self.model_name, "joints": list(self.joint_names), "applied": self.source,
               "effects": list(self.effects), "segments": self.segments, "samples": int(self.idx.size)}
        for raw in (True, False):
            for which in ("before", "after"):
                x = self.rms(which, raw)
                key = f"residual_rms{'_raw' if raw else ''}_{which}"
                out[key + "_Nm"] = [float(v) for v in x]
                out[key + "_sum_Nm"] = float(np.sum(x))
        out["outside_fitted_domain"] = self.outside_fitted_domain
        out["fitted_motion_overlap"] = self.fitted_motion_overlap
        out["meaning"] = ("the diagnosed model applied WITHOUT refitting: residual RMS per joint of the nominal model "
                          "(before) and of the nominal model + the written effects (after) on these logs, on the RAW "
                          "measured torque (model evaluated on the filtered q, q', q'') and on the smoothed torque "
                          "(parallel filtering, as the diagnosis); every sample but half a filter window at both ends "
                          "of each log")
        return out

    def domain_lines(self) -> list[str]:
        """One warning line per joint whose motion leaves the fitted one (:attr:`outside_fitted_domain`) for at least
        :data:`DOMAIN_WARNING_FRACTION` of the samples."""
        out = []
        for name, row in zip(self.joint_names, self.outside_fitted_domain or []):
            if row and max(row["outside_q_range_fraction"], row["above_dq_max_fraction"]) >= DOMAIN_WARNING_FRACTION:
                out.append(f"{name}: {100 * row['outside_q_range_fraction']:.1f} % of the samples lie outside the "
                           f"fitted position range (at most {row['beyond_q_range_max_rad']:.3g} rad beyond it), "
                           f"{100 * row['above_dq_max_fraction']:.1f} % above the fitted largest speed: the effects "
                           f"there are extrapolated")
        return out

    def motion_line(self) -> str | None:
        """One line on how these logs' motion relates to the fitted one (:attr:`fitted_motion_overlap`; None without a
        record): a warning when most samples repeat it (the residuals after then show, on those, the model on a
        repeat of its fit motion), else a note; both give the share of the samples on the fitted motion."""
        o = self.fitted_motion_overlap
        if not o:
            return None
        if o.get("at_rest"):
            return f"note: {o['meaning']}"
        share = f"{100 * o['fraction_within_threshold']:.0f} % of the samples"
        dist = f"median normalised distance {o['median_distance']:.3g}, threshold {o['threshold']:g}"
        if o["repeats"]:
            return (f"warning: {share} repeat the motion the model was fitted on ({dist}): there the residuals after "
                    f"show the model on a repeat, not on another trajectory")
        return f"note: these logs move differently from the fitted motion ({share} on it, {dist})"


#: Fraction [-] of an applied log's samples outside the fitted position range, or above the fitted largest speed,
#: from which :meth:`AppliedModel.domain_lines` warns. ASSUMPTION: 1 %, so that the filter's overshoot at a range end
#: (a few samples) is not warned about, while a motion that leaves the fitted one for a sizeable part is.
DOMAIN_WARNING_FRACTION = 0.01


def motion_domain(sig: Signals, idx: np.ndarray) -> list[dict]:
    """The motion a model is fitted on, per joint: the range of the filtered positions (``q_min_rad``,
    ``q_max_rad`` [rad, m for a prismatic joint]) and the largest filtered speed (``dq_abs_max_rad_s`` [rad/s, m/s])
    over the samples ``idx`` (not empty)."""
    q, dq = sig.q_rad[idx], np.abs(sig.dq_rad_s[idx])
    return [{"q_min_rad": float(q[:, j].min()), "q_max_rad": float(q[:, j].max()),
             "dq_abs_max_rad_s": float(dq[:, j].max())} for j in range(q.shape[1])]


def domain_excursion(domain: Sequence[dict | None], sig: Signals, idx: np.ndarray) -> list[dict | None]:
    """Per joint, how far the samples ``idx`` of ``sig`` leave a fitted motion ``domain`` (:func:`motion_domain`;
    None for a joint it does not record): the fraction of the samples outside the position range
    (``outside_q_range_fraction``), the largest distance beyond it [rad] (``beyond_q_range_max_rad``) and the
    fraction above the largest fitted speed (``above_dq_max_fraction``); None as well without samples. A
    position-dependent effect (spring, ripple) or a friction law fitted on that motion is extrapolated there."""
    out = []
    for j, d in enumerate(domain):
        q, dq = sig.q_rad[idx, j], np.abs(sig.dq_rad_s[idx, j])
        if d is None or q.size == 0:
            out.append(None)
            continue
        beyond = np.maximum(d["q_min_rad"] - q, q - d["q_max_rad"])
        out.append({"outside_q_range_fraction": float(np.mean(beyond > 0)),
                    "beyond_q_range_max_rad": float(max(beyond.max(), 0.0)),
                    "above_dq_max_fraction": float(np.mean(dq > d["dq_abs_max_rad_s"]))})
    return out


#: Points of the fit part's (q, q') trajectory a written model keeps (:func:`motion_samples`). ASSUMPTION: 500, a
#: uniform stride over the fit samples: dense enough that a repeat of the fit motion stays well below
#: :data:`veloce_pin.diagnosis.engine.REPEAT_DISTANCE_THRESHOLD` (the stride adds at most half the path between
#: two kept points to the nearest-neighbour distance), small enough for the model file (500 x 2 n numbers).
FITTED_MOTION_POINTS = 500


@dataclass(frozen=True)
class FittedMotion:
    """Points of the motion a model was fitted on (:func:`motion_samples`): ``joints`` the 0-based model joints,
    ``scale`` (2 m,) each coordinate's standard deviation over the fit part [rad, rad/s] (q of the m joints, then q'),
    ``points`` (K, 2 m) [rad, rad/s]."""

    joints: tuple[int, ...]
    scale: np.ndarray
    points: np.ndarray

    def overlap(self, sig: Signals, idx: np.ndarray) -> dict | None:
        """:func:`veloce_pin.diagnosis.engine.trajectory_overlap` of the samples ``idx`` of ``sig`` (model joints)
        against these points; None without samples. Logs at rest (no joint above
        :data:`~veloce_pin.diagnosis.engine.ONE_DIRECTION_SPEED_RAD_S` on any sample) have no motion to compare: a
        record saying so (``at_rest``, ``repeats`` False), not a distance (a pose the fit passed through is near
        the fitted points, yet no repeat of their motion)."""
        if len(idx) == 0:
            return None
        j = list(self.joints)
        dq = sig.dq_rad_s[idx][:, j]
        if not np.any(np.abs(dq) > ONE_DIRECTION_SPEED_RAD_S):
            return {"at_rest": True, "repeats": False,
                    "meaning": f"no joint of these logs moves faster than {ONE_DIRECTION_SPEED_RAD_S:g} rad/s: "
                               "no motion to compare with the fitted one"}
        return trajectory_overlap(self.points, self.scale, np.hstack([sig.q_rad[idx][:, j], dq]))


def motion_samples(sig: Signals, idx: np.ndarray, joints: Sequence[int],
                   n_points: int = FITTED_MOTION_POINTS) -> FittedMotion:
    """The fitted motion as points: the filtered (q, q') of the samples ``idx`` (not empty) of ``sig``, whose columns
    are the model joints ``joints`` (0-based), at a uniform stride to at most ``n_points`` points, with the scale
    of all of ``idx`` (:func:`veloce_pin.diagnosis.engine.motion_scale`)."""
    z = np.hstack([sig.q_rad[idx], sig.dq_rad_s[idx]])
    keep = np.unique(np.linspace(0, len(idx) - 1, min(n_points, len(idx))).round().astype(int))
    return FittedMotion(tuple(int(j) for j in joints), motion_scale(z), z[keep])


def _inner_samples(seg: Segments, window_s: float) -> np.ndarray:
    """Indices of every sample but half a window at both ends of each segment."""
    out = []
    for a, b, _ in seg.bounds:
        ts = seg.sig.t_s[a:b]
        out.append(a + np.flatnonzero((ts >= ts[0] + 0.5 * window_s) & (ts <= ts[-1] - 0.5 * window_s)))
    return np.concatenate(out)


def apply_model(log, model, effects: Sequence[tuple[Effect, Sequence[int], np.ndarray]] = (), after_model=None,
                window_s: float = DIAGNOSIS_WINDOW_S, degree: int = 3, source: str = "",
                domain: Sequence[dict | None] | None = None, motion: FittedMotion | None = None) -> AppliedModel:
    """Evaluate a diagnosed model on ``log`` (one log or a sequence, each a segment) without refitting.

    The nominal ``model`` (the :func:`diagnose` protocol) gives the "before" torque; the "after" torque
    is either ``model``'s plus the ``effects`` (tuples (effect, 0-based joints, parameters) as
    written by :func:`veloce_pin.diagnosis.report.augmented_model` and rebuilt by
    :func:`veloce_pin.diagnosis.report.load_augmented_model`), or the torque of ``after_model`` (e.g.
    the VELOCE model of an augmented parameter file). Signals, window [s] and degree as in
    :func:`diagnose`; with the same log and the written model this reproduces the diagnosis'
    residuals after (same filtering, same columns, same parameters). ``domain``: the motion the model was fitted
    on (:func:`motion_domain`, per joint of the model), reported against these logs' (:func:`domain_excursion`);
    ``motion``: its points (:func:`motion_samples`), against which these logs' motion is measured
    (:meth:`FittedMotion.overlap`).
    """
    logs = as_logs(log)
    if not logs:
        raise ArgumentError("no log to apply the model to")
    n = logs[0].n_joints
    for m in (model, after_model):
        if m is not None and len(m.joint_names) != n:
            raise ModelError(f"the log has {n} joints but the model '{m.name}' has {len(m.joint_names)}")
    if domain is not None and len(domain) != n:
        raise ArgumentError(f"apply_model: the fitted motion has {len(domain)} joints, the log {n}")
    if motion is not None and (not motion.joints or max(motion.joints) >= n or min(motion.joints) < 0):
        raise ArgumentError(f"apply_model: the fitted motion's joints {[j + 1 for j in motion.joints]} are not "
                            f"joints 1..{n} of the log")
    for k, lg in enumerate(logs, 1):  # the model's filter window must leave samples in every log
        check_excitation(lg, window_s=window_s, degree=degree, require="none",
                         source=f"{source or 'apply_model'}: log {k}" if len(logs) > 1 else (source or "apply_model"))
    seg = Segments(logs, window_s, degree, ["apply"] * len(logs))
    sig, L = seg.sig, seg.L
    tau_nom_raw = np.asarray(model.nominal_torque(sig), dtype=float)
    sig = replace(sig, tau_nominal_Nm=tau_nom_raw)  # the torque_gain column (as in :func:`diagnose`)
    raw_before = seg.tau_raw - tau_nom_raw
    before = sig.tau_Nm - L @ tau_nom_raw
    labels = []
    if after_model is not None:
        if effects:
            raise ArgumentError("apply_model: give effects or after_model, not both")
        tau_aft_raw = np.asarray(after_model.nominal_torque(sig), dtype=float)
        raw_after = seg.tau_raw - tau_aft_raw
        after = sig.tau_Nm - L @ tau_aft_raw
        labels.append(f"model {after_model.name}")
    else:
        cands, theta = [], []
        for eff, joints, th in effects:
            th = np.asarray(th, dtype=float)
            if th.shape != (eff.n_params,):
                raise ArgumentError(f"apply_model: {eff.describe()} needs {eff.n_params} parameters, got {th.shape}")
            c = Candidate(eff, tuple(int(j) for j in joints), np.arange(eff.n_params))
            cands.append(c)
            theta.append(th)
            labels.append(c.label)
        with np.errstate(all="ignore"):  # a non-finite or absurd torque is refused below, naming the joint
            unf = unfiltered_correction(sig, cands, theta, n)
        raw_after = raw_before - unf
        after = before - L @ unf
    bad = ~(np.abs(seg.tau_raw - raw_after) <= MAX_ABS_TORQUE_NM)  # the applied model's torque; NaN counts as bad
    if bad.any():
        j = int(np.argwhere(bad)[0][1])
        raise DataError(f"{source or 'apply_model'}: the applied model's torque on joint {j + 1} is not finite or "
                        f"above the credible {MAX_ABS_TORQUE_NM:.0e} N m (a parameter value out of range)")
    idx = _inner_samples(seg, window_s)
    return AppliedModel(model.name, list(model.joint_names), sig, idx, before, after, raw_before, raw_after,
                        seg.info(), source, labels, None if domain is None else domain_excursion(domain, sig, idx),
                        None if motion is None else motion.overlap(sig, idx))
