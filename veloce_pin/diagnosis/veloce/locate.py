"""Locate: where the nominal residual tau_cmd - Gamma^2 / k of eq. (11) lives, and the diagnosis figures.

:func:`locate` splits the per-joint residual RMS [N m] by rest (|q'_f| < :data:`REST_SPEED_RAD_S`), velocity
reversals, motion, velocity / acceleration / position terciles and reference segments;
:func:`locate_figure` and :func:`gap_figure` build the figures (:class:`matplotlib.figure.Figure`, no
pyplot); the caller saves them with :func:`veloce_pin.files.save_figure` under :data:`LOCATE_FIGURE_NAME`
and :data:`GAP_FIGURE_NAME`.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from veloce_pin.diagnosis.engine import DiagnosisResult
from veloce_pin.measurement.filtering import smooth
from veloce_pin.params import default_params
from veloce_pin.sim.trajectories import SCENARIOS, reference_waypoints

__all__ = ["REST_SPEED_RAD_S", "LOCATE_FIGURE_NAME", "GAP_FIGURE_NAME", "segment_boundaries", "locate",
           "locate_figure", "gap_figure"]

#: |velocity| below which a sample counts as "at rest" in the locate statistics [rad/s].
REST_SPEED_RAD_S = 0.02
#: File names the workflow saves the figures under.
LOCATE_FIGURE_NAME = "diagnosis_locate_veloce.png"
GAP_FIGURE_NAME = "diagnosis_simulation_gap.png"


def segment_boundaries(log) -> np.ndarray:
    """Segment start times [s] of a point-to-point reference from the log's meta (empty if unknown)."""
    meta = log.meta or {}
    tm = meta.get("trajectory") or {}
    T = tm.get("segment_duration_s")
    if T is None and meta.get("scenario") in SCENARIOS:
        T = SCENARIOS[meta["scenario"]]["segment_duration_s"]
    if T is None:
        return np.zeros(0)
    rest = float(tm.get("rest_s", 0.0))
    n_seg = int(tm.get("n_segments", len(reference_waypoints(default_params())) - 1))
    return rest + float(T) * np.arange(n_seg + 1)


def locate(res: DiagnosisResult, log=None) -> dict:
    """Per joint RMS of the nominal residual [N m] at rest (|q'| < 0.02 rad/s), within 20 ms of a
    velocity reversal (sign change of the filtered q' between two samples beyond +-0.02 rad/s),
    while moving, per velocity / acceleration / position tercile and per reference segment."""
    sig, r = res.signals, res.residual_before_Nm
    n = r.shape[1]
    out = {"rest_speed_rad_s": REST_SPEED_RAD_S, "joints": []}
    bounds = segment_boundaries(log) if log is not None else np.zeros(0)
    for j in range(n):
        v, a, q, rj = sig.dq_rad_s[:, j], sig.ddq_rad_s2[:, j], sig.q_rad[:, j], r[:, j]
        rest = np.abs(v) < REST_SPEED_RAD_S
        rev = _reversal_mask(sig.t_s, v)
        mov = ~rest & ~rev

        def rms(m):
            return float(np.sqrt(np.mean(rj[m] ** 2))) if np.any(m) else None

        def terc(x):
            e = np.quantile(x, [0, 1 / 3, 2 / 3, 1])
            return [rms((x >= e[k]) & (x <= e[k + 1])) for k in range(3)]

        item = {"joint": j + 1, "rms_all_Nm": rms(np.ones_like(rest)), "rms_at_rest_Nm": rms(rest),
                "rms_near_reversals_Nm": rms(rev), "rms_moving_Nm": rms(mov), "n_reversals": int(_reversals(v).size),
                "rms_by_velocity_tercile_Nm": terc(v), "rms_by_acceleration_tercile_Nm": terc(a),
                "rms_by_position_tercile_Nm": terc(q)}
        if bounds.size > 1:
            seg = []
            for k in range(bounds.size - 1):
                m = (sig.t_s >= bounds[k]) & (sig.t_s < bounds[k + 1])
                seg.append(rms(m))
            item["rms_by_segment_Nm"] = seg
        out["joints"].append(item)
    return out


def _reversals(v: np.ndarray) -> np.ndarray:
    """Indices where the filtered velocity changes sign between excursions beyond +-REST_SPEED."""
    s = np.where(v > REST_SPEED_RAD_S, 1, np.where(v < -REST_SPEED_RAD_S, -1, 0))
    nz = np.flatnonzero(s)
    if nz.size < 2:
        return np.zeros(0, int)
    ch = np.flatnonzero(s[nz[1:]] != s[nz[:-1]])
    return ((nz[ch] + nz[ch + 1]) // 2).astype(int)


def _reversal_mask(t, v, half_s: float = 0.02) -> np.ndarray:
    m = np.zeros(v.size, bool)
    for i in _reversals(v):
        m |= np.abs(t - t[i]) <= half_s
    return m


def locate_figure(res: DiagnosisResult, log=None) -> Figure:
    """The figure of :data:`LOCATE_FIGURE_NAME`: per joint, the nominal residual [N m] against time (segment
    boundaries as vertical lines, held-out part shaded), velocity, acceleration and position;
    velocity reversals (red) and rest samples (grey) marked."""
    sig, r = res.signals, res.residual_before_Nm
    n = r.shape[1]
    bounds = segment_boundaries(log) if log is not None else np.zeros(0)
    fig = Figure(figsize=(15, 2.0 * n))
    axes = fig.subplots(n, 4, squeeze=False)
    step = max(1, sig.n_samples // 3000)
    for j in range(n):
        v = sig.dq_rad_s[:, j]
        rest = np.abs(v) < REST_SPEED_RAD_S
        rev = _reversal_mask(sig.t_s, v)
        xs = ((sig.t_s, "t [s]"), (v, "q' [rad/s]"), (sig.ddq_rad_s2[:, j], "q'' [rad/s^2]"),
              (sig.q_rad[:, j], "q [rad]"))
        for k, (x, lab) in enumerate(xs):
            ax = axes[j, k]
            ax.plot(x[::step], r[::step, j], ".", ms=1.2, color="C0", label="residual")
            ax.plot(x[rest], r[rest, j], ".", ms=1.5, color="0.5", label=f"rest |q'| < {REST_SPEED_RAD_S} rad/s")
            ax.plot(x[rev], r[rev, j], ".", ms=1.5, color="C3", label="velocity reversal (+-20 ms)")
            if k == 0:
                for b in bounds:
                    ax.axvline(b, color="0.8", lw=0.5)
                ax.axvspan(sig.t_s[res.heldout_idx[0]], sig.t_s[res.heldout_idx[-1]], color="C1", alpha=0.08)
                ax.set_ylabel(f"joint {j + 1}\nr [N m]")
            if j == n - 1:
                ax.set_xlabel(lab)
            if j == 0 and k == 0:
                ax.legend(fontsize=6, loc="upper right", markerscale=4)
    fig.suptitle(f"Where the residual tau_cmd - Gamma^2/k lives ({res.model_name}); held-out part shaded, "
                 "segment boundaries grey", fontsize=9)
    fig.tight_layout()
    return fig


def gap_figure(log, gap_before: dict, gap_after: dict) -> Figure | None:
    """The figure of :data:`GAP_FIGURE_NAME` (None without two available gaps or a joint reference): per joint,
    the tracking error q_ref - q [rad] of the measured log and of the replays on the nominal and on the
    augmented model, and the smoothed commanded torques [N m]."""
    if not (gap_before.get("available") and gap_after.get("available")) or log.q_ref_rad is None:
        return None
    t = log.t_s
    fig = Figure(figsize=(13, 8))
    axes = fig.subplots(4, 2, squeeze=False, sharex=True)
    for j in range(4):
        ax = axes[j, 0]
        ax.plot(t, 1e3 * (log.q_ref_rad[:, j] - log.q_rad[:, j]), lw=0.6, color="k", label="measured")
        ax.plot(t, 1e3 * (log.q_ref_rad[:, j] - gap_before["_q_model"][:, j]), lw=0.6, color="C0",
                label="nominal model")
        ax.plot(t, 1e3 * (log.q_ref_rad[:, j] - gap_after["_q_model"][:, j]), lw=0.6, color="C2",
                label="augmented model")
        ax.set_ylabel(f"joint {j + 1}\ne [mrad]")
        ax = axes[j, 1]
        ax.plot(t, smooth(t, log.tau_Nm[:, j], 0.05), lw=0.8, color="k")
        ax.plot(t, smooth(t, gap_before["_tau_model"][:, j], 0.05), lw=0.8, color="C0")
        ax.plot(t, smooth(t, gap_after["_tau_model"][:, j], 0.05), lw=0.8, color="C2")
        ax.set_ylabel("tau_cmd [N m]")
    axes[0, 0].legend(fontsize=7)
    axes[0, 0].set_title("tracking error q_ref - q (encoder counts of 0.31 mrad)", fontsize=9)
    axes[0, 1].set_title("commanded torque (smoothed, 50 ms)", fontsize=9)
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.suptitle(f"Simulation gap: RMSET measured {gap_before['measured_rmset_cm'] * 1e4:.1f} um, nominal model "
                 f"{gap_before['rmset_cm'] * 1e4:.1f} um, augmented {gap_after['rmset_cm'] * 1e4:.1f} um", fontsize=9)
    fig.tight_layout()
    return fig
