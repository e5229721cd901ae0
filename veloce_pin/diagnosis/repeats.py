"""Did the robot change between two repeats of one motion? A model-free comparison of their torques.

Two runs of one trajectory on one robot give the same torque sample by sample, up to noise, unless the robot changed
between them (a joint warmer, a cable moved, a payload). When their diagnoses name different effects
(:mod:`veloce_pin.diagnosis.stability`), this comparison tells the two causes apart without any model: the URDF, the
rigid body and the selection play no part.

Alignment. Both logs are filtered as the diagnosis filters them (:func:`veloce_pin.measurement.signals.prepare_signals`,
preset ``"diagnosis"``). Run B is interpolated (linearly) onto run A's time stamps shifted by s, relative to each
run's start, s on a grid of A's median sample period within +-:data:`MAX_SHIFT_S`: the s that minimises the mismatch
sum_j RMS(q_A,j - q_B,j) / s_j over the overlap, s_j = max(std(q_A,j), std(q_B,j)), among the shifts whose overlap
covers half of the shorter run. A joint moves when s_j >= :data:`MIN_MOTION_RAD` (in either run: the rule is
symmetric in A and B); the runs are repeats when every moving joint's mismatch RMS / s_j is <= :data:`REPEAT_TOLERANCE`
(else :class:`~veloce_pin.exceptions.DataError` naming the joint, and the run it is at rest in when it moves in one
run only). Refused too, each in one line: runs that share their samples (half of the shorter run's distinct (q, tau)
samples recur exactly in the other, or the aligned torque difference is below float resolution,
:data:`FLOAT_RESOLUTION` of the joint's largest torque, on every joint): one recording, not two repeats; an aligned
overlap shorter than half of either run's duration; an overlap shorter than :data:`MIN_OVERLAP_S` (five times the
largest shift searched: on shorter overlaps unchanged repeats are found changed far more often than ``alpha``). An
overlap shorter than :data:`CALIBRATED_OVERLAP_S` is compared with a warning (``warnings``): there the false-alarm
rate is above ``alpha``.

Difference and columns. Per moving joint j, d_j = tau_A,j - tau_B,j (filtered measured torques) on the overlap,
offset removed: its mean, the offset difference, is reported but not tested (a constant is no function of the motion,
and slow noise has a mean too). The columns are those of the per-joint laws :data:`COMPARED_EFFECTS` of
:mod:`veloce_pin.diagnosis.effects` (every variant) on the runs' mean motion, offset removed; the torque gain's column
is the runs' mean measured torque, which stands for the model torque in a comparison without a model. With Q_j an
orthonormal basis of those columns, the statistic is the fraction of the difference they explain,

    R_j = ||Q_j^T d_j||^2 / ||d_j||^2.

Null: phase-randomised surrogates (Theiler et al., Physica D 58, 1992): d_j's Fourier amplitudes with independent
uniform phases (the zero frequency kept at 0). A surrogate has d_j's spectrum, so slow noise stays as slow, and no
relation to the motion; p_j = (1 + #{surrogates with R >= R_j}) / (1 + S), S = ``n_surrogates``. The test is
conservative: the surrogates keep the spectrum of a real change too. Holm's step-down correction over the moving
joints gives the adjusted p; a joint changed when its adjusted p < ``alpha`` (and above the resolution
floor, below). For each joint, the law whose columns
alone explain the largest fraction of d_j is reported, with the joint fit's coefficients of every column (collinear
laws share a change between them: read them together).

Resolution floor. The test is scale-free: any difference related to the motion, however small (a sample's
interpolation, 1e-9 N m of noise that happens to correlate with the motion), can pass it. A joint is reported changed
only when, besides its adjusted p < ``alpha``, the RMS of the explained part of its difference,
sqrt(R_j) RMS(d_j - mean d_j), is at least :data:`RESOLUTION_FLOOR` times the RMS of the runs' mean torque of that
joint; a significant difference below it is reported as below the resolution floor (``below_resolution_floor``), not
as a change.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from veloce_pin.diagnosis.effects import Effect, default_joint_effects
from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.identification.settings import DIAGNOSIS_WINDOW_S

#: Effects whose change between two runs is tested (module doc). ASSUMPTION: the laws of a joint's friction and
#: transmission that change with its state (temperature, wear, a cable, the torque sensor): Coulomb, viscous,
#: Stribeck friction, a position spring, a torque gain. A ripple (the gear's geometry) or an actuator inertia (a
#: mass) does not change between runs; an offset is no function of the motion (its difference is reported).
COMPARED_EFFECTS = ("coulomb_friction", "viscous_friction", "stribeck_friction", "position_spring", "torque_gain")
#: Largest time shift [s] between the two runs searched by the alignment. ASSUMPTION: 1 s, a trajectory started by
#: hand or by a trigger a little late.
MAX_SHIFT_S = 1.0
#: Largest position mismatch of a repeat [-], RMS(q_A - q_B) / std(q_A) per moving joint after the alignment.
#: ASSUMPTION: 0.05: the same trajectory tracked twice by one controller differs by far less (the KUKA LWR4+ repeats:
#: about 0.001), another trajectory by far more.
REPEAT_TOLERANCE = 0.05
#: Smallest position standard deviation [rad or m] of a joint that moves (a joint at rest has no motion to relate a
#: difference to). ASSUMPTION: 1e-3.
MIN_MOTION_RAD = 1e-3
#: Largest relative difference of the two runs' median sample periods [-]. ASSUMPTION: 1 %: two runs of one
#: controller log at one nominal rate; at different rates the filtered torques differ by the sampling itself (run B
#: is interpolated onto run A's time stamps), which the laws' columns partly explain.
SAME_RATE_TOLERANCE = 0.01
#: Shortest aligned overlap of the two runs [s], and the overlap from which the test holds its nominal false-alarm
#: rate [s] (a shorter one is compared, with a warning). ASSUMPTION: five and fifteen times :data:`MAX_SHIFT_S`. The
#: shift search may slide the runs by up to 1 s, and the surrogates keep the difference's periodogram, which stands
#: for the spectrum of slow noise ("as slow as the motion", correlation times up to about the 1 s searched) only over
#: many correlation times; a short overlap also puts the surrogates' wrap-around (the jump between the difference's
#: end and its start) into every frequency. Measured (199 surrogates, some joint changed after Holm at 0.05): the
#: simulated unchanged repeats of tests/test_repeats.py (1 s slow noise) on 7 of 20 windows of 2 s, 5/20 of 3 s,
#: 3/20 of 5 s, 2/20 of 10 s, 0/24 of 15-20 s; windows of the two KUKA LWR4+ repeats (unchanged on their full 25 s)
#: on 6 of 8 windows of 3 s, 2/5 of 5 s and, in overlapping windows, 1/7 of 10 s, 2/5 of 15 s, 1/3 of 20 s. Below
#: 5 s most short windows of real repeats are "changed": refused; from 5 to 15 s the rate is above alpha but a run of
#: a short trajectory (VELOCE's scenarios last 2-6 s) can only be compared there: said in a warning.
MIN_OVERLAP_S = 5.0 * MAX_SHIFT_S
CALIBRATED_OVERLAP_S = 15.0 * MAX_SHIFT_S
#: Smallest RMS of the explained part of a joint's torque difference that counts as a change, relative to the RMS of
#: the joint's mean torque on the overlap [-]. ASSUMPTION: 0.1 %: below the accuracy of any joint torque sensor
#: (strain-gauge joint sensors: about 0.1-1 % of their range, which exceeds the RMS torque of a run) or torque
#: estimate from motor currents (several %): a smaller difference is no measured difference of the robot, even
#: when it is related to the motion (the same recording re-interpolated 0.5 s later: 2.4e-4 N m on a 20 N m joint).
RESOLUTION_FLOOR = 1e-3
#: Largest aligned torque difference of two logs of one recording, relative to the joint's largest torque [-].
#: ASSUMPTION: 1e-12, some 5000 float64 epsilons: the filter and the interpolation at time stamps equal up to
#: rounding leave differences of a few hundred epsilons, and a sensor resolves nothing near it.
FLOAT_RESOLUTION = 1e-12
#: Number of phase-randomised surrogates per joint. ASSUMPTION: 2000, so a p-value of 0.05 has a Monte-Carlo
#: standard error of 0.005.
N_SURROGATES = 2000


@dataclass
class RepeatComparison:
    """Result of :func:`compare_repeats`."""

    joint_names: list[str]
    shift_s: float  # alignment [s]: run A's sample at t is compared with run B's at t + shift_s (< 0: B started later)
    mismatch: list[float | None]  # per joint RMS(q_A - q_B) / std(q_A) [-] (None: the joint does not move)
    samples: int  # compared samples (the overlap)
    joints: list[dict]  # per joint, module doc
    settings: dict = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)  # e.g. an overlap shorter than CALIBRATED_OVERLAP_S

    @property
    def changed(self) -> list[int]:
        """1-based numbers of the joints whose difference the laws explain beyond the surrogates (adjusted p)."""
        return [k + 1 for k, j in enumerate(self.joints) if j["changed"]]

    @property
    def below_floor(self) -> list[int]:
        """1-based numbers of the joints whose difference is significant but below the resolution floor."""
        return [k + 1 for k, j in enumerate(self.joints) if j.get("significant") and not j["changed"]]

    def to_json(self) -> dict:
        return {"shift_s": self.shift_s, "samples": self.samples, "position_mismatch": self.mismatch,
                "changed_joints": self.changed, "below_resolution_floor_joints": self.below_floor,
                "joints": self.joints, "settings": self.settings, "warnings": list(self.warnings),
                "meaning": "tau_A - tau_B of two repeats of one motion, per joint, regressed on the columns of "
                           f"{', '.join(self.settings.get('effects', COMPARED_EFFECTS))} (offset removed) and "
                           "tested against phase-randomised surrogates of itself (the same spectrum, no relation to "
                           "the motion); p adjusted over the moving joints by Holm's method; a joint changed when "
                           "its adjusted p < alpha and the explained part's RMS is at least the resolution floor "
                           f"({100 * self.settings.get('resolution_floor', RESOLUTION_FLOOR):g} % of the joint's RMS "
                           "torque)"}

    def lines(self) -> list[str]:
        """A text summary, one line per joint."""
        st = self.settings
        span = (f"{st['overlap_s']:.4g} s of run A's {st['duration_a_s']:.4g} s and run B's "
                f"{st['duration_b_s']:.4g} s, " if "overlap_s" in st else "")
        out = [f"Repeats compared on {self.samples} samples ({span}run B shifted by {1e3 * self.shift_s:.1f} ms); "
               f"joints whose torque differs by a change of the robot: "
               f"{', '.join(map(str, self.changed)) or 'none'}"
               + (f"; significant but below the resolution floor ({100 * st.get('resolution_floor', 0):g} % of the "
                  f"joint's RMS torque), no change: {', '.join(map(str, self.below_floor))}" if self.below_floor
                  else ""),
               *self.warnings,
               "  joint  diff RMS [N m]  offset [N m]  explained  p      p (Holm)  largest law"]
        for k, j in enumerate(self.joints):
            if j["p"] is None:
                out.append(f"  {k + 1:5d}  {self.joint_names[k]}: not compared ({j['reason']})")
                continue
            out.append(f"  {k + 1:5d}  {j['rms_difference_Nm']:14.3f}  {j['offset_difference_Nm']:+12.3f}  "
                       f"{j['explained_fraction']:9.3f}  {j['p']:.3f}  {j['p_holm']:.3f}     "
                       f"{j['largest_effect'] or '-'}{'  CHANGED' if j['changed'] else ''}"
                       f"{'  below the resolution floor' if j.get('significant') and not j['changed'] else ''}")
        return out


def _align(ta, qa, tb, qb, moving, sd):
    """(shift s [s], overlap mask on A's samples, B interpolated at A's samples + s as a function) minimising the
    position mismatch scaled by the joints' position standard deviations ``sd`` (module doc), among the shifts whose
    overlap covers half of the shorter run."""
    dt = float(np.median(np.diff(ta)))
    sub = np.arange(0, ta.size, max(1, ta.size // 5000))  # the mismatch is evaluated on at most ~5000 samples
    best = None
    k = int(MAX_SHIFT_S // dt)
    shortest = 0.5 * min(ta[-1], tb[-1])
    for s in dt * np.arange(-k, k + 1):  # whole sample periods, 0 included
        tt = ta[sub] + s
        ov = (tt >= tb[0]) & (tt <= tb[-1])
        if np.count_nonzero(ov) < 2 or np.ptp(ta[sub][ov]) < shortest:
            continue
        qi = np.column_stack([np.interp(tt[ov], tb, qb[:, j]) for j in np.flatnonzero(moving)])
        cost = float(np.sum(np.sqrt(np.mean((qa[sub][ov][:, moving] - qi) ** 2, axis=0)) / sd[moving]))
        if best is None or cost < best[0]:
            best = (cost, float(s))
    if best is None:
        raise DataError(f"the runs do not overlap over half of the shorter run's duration for any time shift "
                        f"within +-{MAX_SHIFT_S:g} s: not repeats of one motion")
    s = best[1]
    ov = (ta + s >= tb[0]) & (ta + s <= tb[-1])
    return s, ov, (lambda y: np.column_stack([np.interp(ta[ov] + s, tb, y[:, j]) for j in range(y.shape[1])]))


def _shared_samples(log_a, log_b) -> tuple[int, int]:
    """How many of the shorter log's distinct (q, tau) samples recur exactly (every joint) in the other log."""
    rows = [{r.tobytes() for r in np.ascontiguousarray(np.column_stack([lg.q_rad, lg.tau_Nm]) + 0.0)}
            for lg in (log_a, log_b)]
    small, big = sorted(rows, key=len)
    return len(small & big), len(small)


def _holm(p: Sequence[float]) -> list[float]:
    """Holm's step-down adjusted p-values (monotone, at most 1)."""
    p = np.asarray(p, dtype=float)
    order = np.argsort(p)
    adj, run = np.empty_like(p), 0.0
    for rank, i in enumerate(order):
        run = max(run, min(1.0, (p.size - rank) * p[i]))
        adj[i] = run
    return adj.tolist()


def compare_repeats(log_a, log_b, effects: Sequence[Effect] | None = None, n_surrogates: int = N_SURROGATES,
                    alpha: float = 0.05, seed: int = 0, joint_names: Sequence[str] | None = None,
                    sources: tuple[str, str] = ("run A", "run B")) -> RepeatComparison:
    """Compare two repeats ``log_a``, ``log_b`` (:class:`veloce_pin.measurement.logs.Log`) of one motion (module doc).

    ``effects``: the per-joint laws tested (default :data:`COMPARED_EFFECTS` of the generic library);
    ``n_surrogates`` phase-randomised surrogates per joint (seeded by ``seed``); ``alpha``: the level of the Holm-
    adjusted p below which a joint changed; ``sources``: the runs' names in the errors of their checks (e.g. the
    files; :func:`veloce_pin.measurement.checks.check_excitation`: samples, bounds, motion, recorded torque)."""
    from veloce_pin.measurement.checks import check_excitation
    from veloce_pin.measurement.signals import prepare_signals

    if log_a.n_joints != log_b.n_joints:
        raise DataError(f"the runs have different joint counts ({log_a.n_joints} and {log_b.n_joints})")
    na, nb = log_a.joint_names, log_b.joint_names
    if na and nb and tuple(na) != tuple(nb):  # both name their joints: paired by name, not by column
        if sorted(na) != sorted(nb):
            raise DataError(f"{sources[0]} has the joints {list(na)}, {sources[1]} {list(nb)}: not one robot's")
        log_b = log_b.with_joint_order(na)
    for name, lg in zip(sources, (log_a, log_b)):  # the signals are the diagnosis preset's (window, degree 3)
        check_excitation(lg, require="any", window_s=DIAGNOSIS_WINDOW_S, source=name,
                         remedy="log faster (compare-runs filters with the diagnosis preset's fixed window)")
    dt = [float(np.median(np.diff(lg.t_s))) for lg in (log_a, log_b)]
    if abs(dt[0] - dt[1]) > SAME_RATE_TOLERANCE * max(dt):
        raise DataError(f"{sources[0]} is sampled every {1e3 * dt[0]:.4g} ms, {sources[1]} every {1e3 * dt[1]:.4g} "
                        f"ms: repeats are compared sample by sample at one rate (resample one run to the other's)")
    if n_surrogates < 19 or not 0 < alpha < 1:
        raise ArgumentError(f"n_surrogates >= 19 and 0 < alpha < 1; got {n_surrogates}, {alpha}")
    effects = [e for e in (default_joint_effects(include=COMPARED_EFFECTS) if effects is None else effects)
               if e.per_joint]
    if not effects:
        raise ArgumentError("no per-joint effect to compare the runs with")
    if any(e.name == "torque_offset" for e in effects):
        raise ArgumentError("torque_offset is not tested: a constant is no function of the motion, so the offset is "
                            "removed from the runs' difference first and reported (offset_difference_Nm)")
    label = [src if src == f"run {ab}" else f"run {ab} ({src})" for src, ab in zip(sources, "AB")]
    same, distinct = _shared_samples(log_a, log_b)
    if same >= 0.5 * distinct:
        raise DataError(f"{label[1]} repeats {label[0]}'s samples exactly ({same} of the shorter run's {distinct} "
                        f"distinct samples recur in the other): the same recording, not a repeat")
    sa, sb = prepare_signals(log_a, "diagnosis"), prepare_signals(log_b, "diagnosis")
    n = sa.n_joints
    names = list(joint_names or log_a.joint_names or [f"joint {k + 1}" for k in range(n)])
    ta, tb = sa.t_s - sa.t_s[0], sb.t_s - sb.t_s[0]
    sd_ab = np.vstack([sa.q_rad.std(axis=0), sb.q_rad.std(axis=0)])
    sd = sd_ab.max(axis=0)  # symmetric in A and B: a joint moving in one run only is checked (and refused)
    moving = sd >= MIN_MOTION_RAD
    if not np.any(moving):
        raise DataError(f"no joint moves in either run (position standard deviation < {MIN_MOTION_RAD:g} rad): "
                        f"nothing to compare the torques against")
    shift, ov, at_a = _align(ta, sa.q_rad, tb, sb.q_rad, moving, sd)
    qb, dqb, ddqb, taub = (at_a(getattr(sb, k)) for k in ("q_rad", "dq_rad_s", "ddq_rad_s2", "tau_Nm"))
    qa, taua = sa.q_rad[ov], sa.tau_Nm[ov]
    mismatch = [float(np.sqrt(np.mean((qa[:, j] - qb[:, j]) ** 2)) / sd[j]) if moving[j] else None
                for j in range(n)]
    for j in np.flatnonzero(moving):
        if mismatch[j] > REPEAT_TOLERANCE:
            rest = int(np.argmin(sd_ab[:, j]))
            if sd_ab[rest, j] < MIN_MOTION_RAD:
                raise DataError(f"{names[j]} is at rest in {label[rest]} and moves in {label[1 - rest]} "
                                f"(position standard deviations {sd_ab[rest, j]:.3g} and {sd_ab[1 - rest, j]:.3g} "
                                f"rad, at rest below {MIN_MOTION_RAD:g}): the runs are not repeats of one motion")
            raise DataError(f"run B is not a repeat of run A's motion: {names[j]} positions differ by "
                            f"{mismatch[j] * sd[j]:.3g} rad RMS after the best time shift ({1e3 * shift:.0f} ms), "
                            f"{100 * mismatch[j]:.1f} % of the joint's motion (a repeat: at most "
                            f"{100 * REPEAT_TOLERANCE:g} %)")
    d = taua - taub
    scale = np.maximum(np.abs(taua).max(axis=0), np.abs(taub).max(axis=0))
    if np.all(np.abs(d) <= FLOAT_RESOLUTION * scale):
        raise DataError(f"{label[1]} repeats {label[0]}'s samples exactly (aligned torque difference below float "
                        f"resolution on every joint): the same recording, not a repeat")
    overlap = float(np.ptp(ta[ov]))
    for k, dur in enumerate((ta[-1], tb[-1])):
        if overlap < 0.5 * dur:
            raise DataError(f"the runs overlap over {overlap:.3g} s at the best time shift ({1e3 * shift:.0f} ms), "
                            f"less than half of the {dur:.3g} s of {label[k]}: not repeats of one motion")
    if overlap < MIN_OVERLAP_S:
        raise DataError(f"the runs overlap over {overlap:.3g} s only, less than {MIN_OVERLAP_S:g} s (five times the "
                        f"+-{MAX_SHIFT_S:g} s shift search): too short to tell a change from slow noise; record "
                        f"longer runs")
    warnings = [] if overlap >= CALIBRATED_OVERLAP_S else [
        f"warning: the runs overlap over {overlap:.3g} s, less than {CALIBRATED_OVERLAP_S:g} s: on overlaps this "
        f"short unchanged repeats are found changed more often than alpha = {alpha:g} (simulated repeats with 1 s "
        f"slow noise: 3 of 20 at 5 s, 2 of 20 at 10 s); read a CHANGED joint as a hint, and record longer runs"]
    mean = type(sa)(ta[ov], 0.5 * (qa + qb), 0.5 * (sa.dq_rad_s[ov] + dqb), 0.5 * (sa.ddq_rad_s2[ov] + ddqb),
                    0.5 * (taua + taub)).with_nominal(0.5 * (taua + taub))
    rng = np.random.default_rng(seed)
    rows, p_moving = [], []
    for j in range(n):
        if not moving[j]:
            rows.append({"joint": names[j], "p": None, "reason": "the joint does not move", "changed": False})
            continue
        blocks = [(e, e.columns(mean, j)) for e in effects]
        X = np.column_stack([c for _, c in blocks])
        X = X - X.mean(axis=0)
        keep = np.linalg.norm(X, axis=0) > 1e-12 * max(float(np.linalg.norm(X)), 1e-300)
        y = d[:, j] - d[:, j].mean()
        yy = float(y @ y)
        floor = RESOLUTION_FLOOR * float(np.sqrt(np.mean(mean.tau_Nm[:, j] ** 2)))
        row = {"joint": names[j], "rms_difference_Nm": float(np.sqrt(np.mean(d[:, j] ** 2))),
               "offset_difference_Nm": float(d[:, j].mean()), "resolution_floor_Nm": floor, "changed": False}
        if not np.any(keep) or yy <= 1e-24 * max(1.0, float(np.sum(taua[:, j] ** 2))):
            row.update(p=1.0, explained_fraction=0.0, explained_rms_Nm=0.0, below_resolution_floor=True,
                       largest_effect=None, largest_effect_fraction=0.0, coefficients={},
                       reason="no difference to explain" if np.any(keep) else "the laws' columns are zero")
            rows.append(row)
            p_moving.append(1.0)
            continue
        U, sv, _ = np.linalg.svd(X[:, keep], full_matrices=False)
        Q = U[:, sv > 1e-10 * sv[0]]
        r2 = float(np.sum((Q.T @ y) ** 2) / yy)
        amp = np.abs(np.fft.rfft(y))
        exceed = 0
        for start in range(0, n_surrogates, 500):  # in batches: (batch, N) surrogates
            ph = rng.uniform(0.0, 2 * np.pi, (min(500, n_surrogates - start), amp.size))
            ph[:, 0] = 0.0
            ys = np.fft.irfft(amp * np.exp(1j * ph), n=y.size, axis=1)
            exceed += int(np.sum(np.sum((ys @ Q) ** 2, axis=1) >= r2 * np.sum(ys ** 2, axis=1)))
        alone = {}
        for e, c in blocks:
            Xe = c - c.mean(axis=0)
            if np.linalg.norm(Xe) > 0:
                alone[e.name] = max(alone.get(e.name, 0.0), float(
                    np.sum((Xe @ np.linalg.lstsq(Xe, y, rcond=None)[0]) ** 2) / yy))
        coef = np.linalg.lstsq(X, y, rcond=None)[0]
        labels = [f"{e.name}{''.join(f' {k}={v:g}' for k, v in e.hyper.items() if k != 'eps_rad_s')}:{pn} [{u}]"
                  for e, c in blocks for pn, u in zip(e.param_names, e.param_units)]
        explained = float(np.sqrt(r2 * yy / y.size))
        row.update(p=(1 + exceed) / (1 + n_surrogates), explained_fraction=r2, explained_rms_Nm=explained,
                   below_resolution_floor=bool(explained < floor),
                   largest_effect=max(alone, key=alone.get), largest_effect_fraction=max(alone.values()),
                   coefficients={lab: float(v) for lab, v in zip(labels, coef)})
        rows.append(row)
        p_moving.append(row["p"])
    adj = iter(_holm(p_moving))
    for row in rows:
        if row["p"] is not None:
            row["p_holm"] = next(adj)
            row["significant"] = row["p_holm"] < alpha  # changed only above the resolution floor (module doc)
            row["changed"] = row["significant"] and not row["below_resolution_floor"]
    return RepeatComparison(names, shift, mismatch, int(np.count_nonzero(ov)), rows,
                            {"effects": sorted({e.name for e in effects}), "n_surrogates": int(n_surrogates),
                             "alpha": float(alpha), "seed": int(seed), "max_shift_s": MAX_SHIFT_S,
                             "repeat_tolerance": REPEAT_TOLERANCE, "signals": sa.method,
                             "resolution_floor": RESOLUTION_FLOOR, "min_overlap_s": MIN_OVERLAP_S,
                             "calibrated_overlap_s": CALIBRATED_OVERLAP_S,
                             "duration_a_s": float(ta[-1]), "duration_b_s": float(tb[-1]),
                             "overlap_s": overlap}, warnings)


__all__ = ["RepeatComparison", "compare_repeats", "COMPARED_EFFECTS", "MAX_SHIFT_S", "REPEAT_TOLERANCE",
           "MIN_MOTION_RAD", "N_SURROGATES", "SAME_RATE_TOLERANCE", "MIN_OVERLAP_S", "CALIBRATED_OVERLAP_S",
           "RESOLUTION_FLOOR", "FLOAT_RESOLUTION"]
