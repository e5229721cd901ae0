"""Choice of the filter window by the raw measured torque it explains.

The diagnosis evaluates every model on the filtered motion q_f, q'_f, q''_f: local polynomials of window h [s]
(:mod:`veloce_pin.measurement.signals`, the ``"diagnosis"`` preset). A narrow window passes the noise of q'' (on an arm
that logs its velocity, the derivative of a measured velocity, itself a numerical derivative); a wide one
attenuates the motion's fastest harmonics. Neither error shows on the smoothed residual, because the measured torque
goes through the same filter, but both show on the RAW measured torque, which is the same for every h. Per window h
of :data:`WINDOW_GRID_S`,

    S(h) = sum_j w_j || tau_raw,j - tau_nom,j(h) - Y_j(h) theta(h) ||^2 / N_val

scores the window by what the motion it gives explains of the raw torque out of sample. The window is judged by the
acceleration it gives: tau_nom(h) and Y(h) are evaluated on q_f, q'_f of the narrowest window and q''_f of window h
(so a velocity-dependent law, a Coulomb friction's sign, is not reshaped by h). Y(h) are the unfiltered columns of a
fixed linear reference model: the nominal model's own block effects (for a URDF robot its rigid-body base parameters
and gravity direction) with a Coulomb + viscous + offset friction per joint, the standard joint-space identification
model; theta(h) is its weighted least-squares fit, w_j = 1 / the variance of joint j's raw nominal residual at the
narrowest window (the same weights for every h). Out of sample means:

* on the validation logs, theta(h) fitted on the whole fit part;
* else on the fit part itself, cut into :data:`WINDOW_CV_FOLDS` consecutive pieces in time, each scored by the fit
  on the fit samples more than h away from it (the filtered signals of samples closer than h share measured
  samples). The held-out tail is not used: it is what the diagnosis reports.

Every window is scored on the same samples (those every window's fit or validation part holds). Rule: the NARROWEST
window whose score is within one standard error (blocks of :data:`veloce_pin.diagnosis.physical.SCORE_BLOCK_S`,
:func:`veloce_pin.diagnosis.physical.one_standard_error`) or :data:`WINDOW_SCORE_TOL` of the best: a window is
widened only when the raw torque says the wider one explains it clearly better, beyond the noise of the score. A
grid window the log's sampling or duration cannot hold (:func:`veloce_pin.measurement.checks.check_excitation`) is
not tried.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from veloce_pin.diagnosis.selection import Design, wls
from veloce_pin.exceptions import DataError

__all__ = ["WindowChoice", "choose_window", "WINDOW_GRID_S", "WINDOW_SCORE_TOL", "WINDOW_CV_FOLDS"]

#: Filter windows [s] tried (module doc). ASSUMPTION: from 0.05 s (a cubic's -3 dB near 70 Hz: every rigid-body
#: harmonic of an arm's excitation passes, a narrower window only passes more noise) to 0.32 s (-3 dB near 11 Hz),
#: about x1.5 apart; the raw torque decides within it.
WINDOW_GRID_S = (0.05, 0.08, 0.12, 0.16, 0.24, 0.32)
#: Relative score difference [-] below which two windows count as equally good (module doc). ASSUMPTION: 5 % of the
#: mean square (about 2.5 % of the RMS, the order of the selection's 2 % acceptance threshold): a wider window also
#: lowers the F-test's effective sample count and widens the guards, which a smaller gain does not pay for. Set
#: after one simulated case with exact motion (README, "The filter window", gives its figures).
WINDOW_SCORE_TOL = 0.05
#: Consecutive pieces of the fit part scored in turn without validation logs (module doc). ASSUMPTION: 5, so each
#: fit keeps about four fifths of the fit samples.
WINDOW_CV_FOLDS = 5
#: The rule, for the reports.
_RULE = (f"the narrowest window within one standard error (1 s blocks) or {100 * WINDOW_SCORE_TOL:g} % of the best "
         "score")


@dataclass
class WindowChoice:
    """The window chosen (``window_s`` [s]) and the scores S(h) [-] of every window tried, with the standard errors
    of S(h) - S(best) (module doc)."""

    window_s: float
    scores: dict = field(default_factory=dict)
    stderr: dict = field(default_factory=dict)
    best_s: float = 0.0
    where: str = ""
    not_tried: list = field(default_factory=list)

    def line(self) -> str:
        """One line for the text summary."""
        s = ", ".join(f"{1e3 * h:g} ms {v:.4g}" for h, v in self.scores.items())
        return (f"{1e3 * self.window_s:g} ms, chosen by the raw torque that the acceleration it gives explains "
                f"through a least-squares rigid-body + friction fit, scored on {self.where} (weighted mean square of "
                f"the residual per sample: {s}; {_RULE}, {1e3 * self.best_s:g} ms)")

    def to_json(self) -> dict:
        return {"window_s": self.window_s, "best_s": self.best_s,
                "scores": {f"{h:g}": v for h, v in self.scores.items()},
                "stderr": {f"{h:g}": v for h, v in self.stderr.items()}, "where": self.where,
                "not_tried": list(self.not_tried),
                "rule": _RULE + ", the score S being the out-of-sample weighted mean square of the raw torque "
                        "residual of a least-squares rigid-body + Coulomb + viscous + offset fit on the acceleration "
                        "filtered with the window"}


def _time_folds(t_s: np.ndarray, idx: np.ndarray, n_folds: int, guard_s: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """``idx`` cut into ``n_folds`` consecutive pieces of equal sample count: per piece (its samples, the samples of
    ``idx`` its fit leaves out: within ``guard_s`` [s] of the piece's time span)."""
    out = []
    for piece in np.array_split(idx, n_folds):
        if piece.size == 0:
            continue
        t0, t1 = t_s[piece[0]] - guard_s, t_s[piece[-1]] + guard_s
        out.append((piece, idx[(t_s[idx] >= t0) & (t_s[idx] <= t1)]))
    return out


def _with_acceleration(pr0, ddq_rad_s2: np.ndarray, model, effects):
    """The raw nominal residual [N m], the signals and the reference effects of ``pr0`` (the narrowest window's
    :class:`veloce_pin.diagnosis.engine.Problem`) with the joint accelerations ``ddq_rad_s2`` (N, n) of window h:
    the window is judged by the acceleration it gives, q and q' stay those of the narrowest window, so a velocity-
    dependent law's shape does not change with h (module doc)."""
    from dataclasses import replace

    from veloce_pin.diagnosis import engine

    full = replace(pr0.full_sig, ddq_rad_s2=ddq_rad_s2)
    tau_nom = np.asarray(model.nominal_torque(full), dtype=float)
    full = replace(full, tau_nominal_Nm=tau_nom)
    raw = pr0.segments.tau_raw - tau_nom
    if pr0.joints is None:
        return raw, full, list(effects)
    J = list(pr0.joints)
    return raw[:, J], engine.restrict_signals(full, J), pr0.effects(effects, full)


def _widest_split(pr, grid, logs, built_s: float) -> tuple[float, tuple[np.ndarray, np.ndarray]]:
    """The widest window [s] of ``grid`` the logs' durations and fit / held-out parts hold, and its (fit, held-out)
    split (the samples every window is scored on; ``built_s``, the window ``pr`` was built with, holds)."""
    for h in sorted(grid, reverse=True):
        if all(3 * h < lg.t_s[-1] - lg.t_s[0] for lg in logs):
            try:
                return h, pr.split(h)
            except DataError:
                continue
    return built_s, pr.split(built_s)


def choose_window(log, model, validation=(), degree: int = 3, heldout_fraction: float = 0.3,
                  grid: Sequence[float] = WINDOW_GRID_S) -> WindowChoice:
    """The filter window [s] of the diagnosis of ``log`` (one log or a sequence; ``validation`` logs as in
    :func:`veloce_pin.diagnosis.engine.diagnose`) chosen by the raw torque it explains (module doc). The grid is
    walked from the narrowest window up and left once two windows in a row score worse than the best by more than
    their standard errors (the score of a window wider than the noise needs grows with the distortion)."""
    from veloce_pin.diagnosis import engine, stability
    from veloce_pin.diagnosis.effects import CoulombFriction, TorqueOffset, ViscousFriction
    from veloce_pin.diagnosis.physical import SCORE_BLOCK_S, one_standard_error
    from veloce_pin.measurement.checks import check_excitation
    from veloce_pin.measurement.signals import prepare_acceleration

    logs = engine.as_logs(log) + engine.as_logs(validation)
    ref = [e for e in model.model_effects() if not e.per_joint] + [CoulombFriction(), ViscousFriction(), TorqueOffset()]
    grid = sorted(float(x) for x in grid)
    pr0 = scored = block_ids = w = widest = None
    sums, not_tried = {}, []
    for i, h in enumerate(grid):
        if pr0 is not None and h > widest:  # its fit or held-out part too short: for any wider one too
            not_tried.append(f"{1e3 * h:g} ms: the fit or held-out part lasts less than {engine.MIN_PART_WINDOWS} "
                             "windows")
            break
        try:  # the log's sampling (samples per window) and duration must hold the window
            for lg in logs:
                check_excitation(lg, window_s=h, source="log")
            if pr0 is None:
                pr = engine.Problem(log, model, h, degree, heldout_fraction, None, validation)
                ddq = pr.full_sig.ddq_rad_s2
            else:  # each log filtered on its own, as the problem's segments (engine.Segments)
                ddq = np.concatenate([prepare_acceleration(lg, window_s=h, degree=degree, trim_s=0.0)
                                      for lg in logs])
        except DataError as e:
            not_tried.append(f"{1e3 * h:g} ms: {e}")
            if pr0 is None:
                continue  # too few samples in the window: a wider one may hold enough
            break  # too short a log for this window: for any wider one too
        if pr0 is None:  # the narrowest window: q, q' of every window; the scored samples: the widest's split
            pr0 = pr
            widest, parts = _widest_split(pr, grid, logs, h)
            scored = parts[1 if pr.validation else 0]
            t = pr.sig.t_s
            block_ids = np.full(t.size, -1)
            for k, blk in enumerate(stability.time_blocks(t, scored, SCORE_BLOCK_S)):
                block_ids[blk] = k
            # weights 1 / variance of the raw nominal residual (narrowest window), the same for every window
            w = 1.0 / np.maximum(np.var(pr.residual_raw[scored], axis=0), 1e-12)
        raw, sig, effects = _with_acceleration(pr0, ddq, model, ref)
        n_blocks = int(block_ids.max()) + 1
        fit = pr0.fit if pr0.validation else scored
        design = Design(raw, sig, fit, scored, effects)  # unfiltered columns
        cols = np.arange(design.K)
        if pr0.validation:
            pieces = [(scored, wls(design.parts["fit"], cols, w)[0])]
        else:
            pieces = [(inside, wls(tuple(a - c for a, c in zip(design.parts["fit"], design.gram(left))),
                                   cols, w)[0])
                      for inside, left in _time_folds(t, scored, WINDOW_CV_FOLDS, h)]
        s = np.zeros(n_blocks)
        for inside, th in pieces:
            for j in range(design.n):
                e = design.residual[inside, j] - design.M[j][inside] @ th[design.touch[j]]
                s += w[j] * np.bincount(block_ids[inside], weights=e * e, minlength=n_blocks)
        if not np.all(np.isfinite(s)):
            raise DataError(f"the raw torque residual of the {1e3 * h:g} ms filter window is not finite")
        sums[h] = s
        scores, se, best = one_standard_error(sums, float(scored.size))
        tried = list(sums)
        if len(tried) >= 3 and best not in tried[-2:] and all(
                scores[k] - scores[best] > max(se[k], WINDOW_SCORE_TOL * scores[best]) for k in tried[-2:]):
            not_tried += [f"{1e3 * k:g} ms: not needed, two narrower windows scored worse than the best"
                          for k in grid[i + 1:]]
            break
    if pr0 is None:
        raise DataError(f"no filter window of {', '.join(f'{1e3 * h:g}' for h in grid)} ms fits the log(s): "
                        f"{not_tried[-1]}")
    chosen = min(h for h in scores if scores[h] - scores[best] <= max(se[h], WINDOW_SCORE_TOL * scores[best]))
    where = ("the validation log(s)" if pr0.validation else
             f"the fit part, {WINDOW_CV_FOLDS} consecutive pieces each scored by the fit without it")
    return WindowChoice(chosen, scores, se, best, where, not_tried)
