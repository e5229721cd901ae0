"""Reference trajectories: the scenarios' pick-and-place path (Fig. 4), an exciting path, a low-speed sweep.

The paper does not publish its path (Fig. 4 only shows it). ASSUMED here: 12 straight segments of
equal translational length D through a 3-D up/over/down pattern around the home pose, with the
tool rotating on the horizontal moves, each segment a quintic (rest-to-rest) law of duration T:

    s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5,  tau = t / T,   X(t) = W_k + s(tau) (W_k+1 - W_k)

Peak acceleration of a quintic is (10 / sqrt(3)) D / T^2 = 5.7735 D / T^2. The published pairs
(T = 0.5 s, 1.2 m/s^2) and (T = 0.15 s, 13.3 m/s^2) both give D = 52 mm, so both scenarios run
the same path time-scaled (:data:`SEGMENT_LENGTH_M`). Positions, velocities and accelerations
are analytic.

Two more references (ASSUMED, not in the paper), used by the diagnosis and the identification:
:func:`exciting_trajectory` (13 quintic segments of +-0.1 m, +-0.18 m in z, +-0.4 rad around the home
pose: the joints travel far enough that g cos(q) varies) and :func:`low_speed_trajectory` (constant-velocity
joint sweeps at 0.03-0.4 rad/s in both directions, where Stribeck friction is identified).
Trajectory files (CSV) are written by :func:`write_trajectory_csv` through :func:`veloce_pin.files.write_atomic`.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from veloce_pin.arguments import finite, non_negative, positive, real_array
from veloce_pin.exceptions import ArgumentError, DataError, LogFormatError, UnreachablePoseError
from veloce_pin.files import write_atomic
from veloce_pin.measurement.readers import parse_number, sniff_separator
from veloce_pin.params import VeloceParams, default_params
from veloce_pin.robot import kinematics as K
from veloce_pin.robot.kinematics import home_pose

__all__ = ["SCENARIOS", "MIN_TRAJECTORY_SAMPLES", "MAX_TRAJECTORY_SAMPLES", "check_trajectory",
           "Trajectory", "reference_waypoints", "quintic", "point_to_point",
           "reference_trajectory", "scenario_params", "EXCITING_OFFSETS", "exciting_trajectory",
           "LOW_SPEED_LEVELS_RAD_S",
           "LOW_SPEED_JOINT_SIGNS", "low_speed_trajectory", "TRAJECTORY_COLUMNS", "write_trajectory_csv",
           "MAX_TIME_STEP_DEVIATION", "first_off_step", "read_trajectory_csv"]

#: Translational length of every segment [m] (ASSUMED from the published T / acceleration pairs).
SEGMENT_LENGTH_M = 0.0519
#: Tool rotation reached on the horizontal moves [rad] (ASSUMED).
ROTATION_AMPLITUDE_RAD = math.radians(30.0)
#: Quintic peak-acceleration factor: max |s''| = 10 / sqrt(3).
QUINTIC_PEAK_ACC = 10.0 / math.sqrt(3.0)

#: Scenarios of Sec. V-C / V-D: segment duration [s], payload [kg], published peak acceleration [m/s^2].
SCENARIOS = {
    1: {"segment_duration_s": 0.5, "payload_kg": 0.0, "published_peak_acc_m_s2": 1.2},
    2: {"segment_duration_s": 0.15, "payload_kg": 0.2, "published_peak_acc_m_s2": 13.3},
}


#: fewest samples of a trajectory a simulation accepts [-]. ASSUMED: 10 control periods; a shorter reference
#: gives an RMSE over a few samples of the start transient, not a tracking figure
MIN_TRAJECTORY_SAMPLES = 10
#: most samples a trajectory builder produces [-]. ASSUMED: 1e7 samples = 2.8 h at the 1 kHz control period (about
#: 1 GB for the 13 float columns, more than any run of the toolkit); a larger count is a slip of unit (a dt_s or a
#: duration in ms instead of s), refused before tens of GiB are allocated
MAX_TRAJECTORY_SAMPLES = 10_000_000


def _sample_count(where: str, total_s: float, dt_s: float) -> int:
    """Samples of a trajectory of ``total_s`` [s] sampled every ``dt_s`` [s] (both checked), at most
    :data:`MAX_TRAJECTORY_SAMPLES`."""
    n = total_s / dt_s + 1
    if not n <= MAX_TRAJECTORY_SAMPLES:
        raise ArgumentError(f"{where}: {total_s:.6g} s sampled every dt_s = {dt_s:.6g} s is {n:.4g} samples, more "
                            f"than {MAX_TRAJECTORY_SAMPLES:.0e} (MAX_TRAJECTORY_SAMPLES); is dt_s in seconds?")
    return int(round(total_s / dt_s)) + 1


def first_off_step(dt_s: np.ndarray, period_s: float) -> int | None:
    """Index of the first time step of ``dt_s`` [s] that is not ``period_s`` [s] within
    :data:`MAX_TIME_STEP_DEVIATION` of it (NaN is off), or None: the one rule of a uniform sampling."""
    with np.errstate(over="ignore", invalid="ignore"):
        off = np.flatnonzero(~(np.abs(dt_s - period_s) <= MAX_TIME_STEP_DEVIATION * period_s))
    return int(off[0]) if off.size else None


@dataclass(frozen=True)
class Trajectory:
    """A Cartesian reference sampled at ``t_s``: X [m, m, m, rad], Xd [m/s, rad/s], Xdd [m/s^2, rad/s^2]."""

    t_s: np.ndarray
    X: np.ndarray
    Xd: np.ndarray
    Xdd: np.ndarray
    meta: dict = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1] - self.t_s[0])

    def peak_translational_acceleration_m_s2(self) -> float:
        return float(np.max(np.linalg.norm(self.Xdd[:, :3], axis=1)))


def check_trajectory(traj, period_s: float, name: str = "trajectory") -> None:
    """Refuse a trajectory a simulation stepping one control period ``period_s`` [s] per sample cannot replay: not a
    :class:`Trajectory`, ``X`` / ``Xd`` / ``Xdd`` not (N, 4) for the N time stamps of ``t_s``
    (:class:`ArgumentError`); fewer than :data:`MIN_TRAJECTORY_SAMPLES` samples, a non-finite value, a time step
    that is not ``period_s`` within :data:`MAX_TIME_STEP_DEVIATION` (a gap, a jitter, another period)
    (:class:`DataError`). One message naming ``name``'s field, the sample and what is expected. Vectorised: O(N)."""
    if not isinstance(traj, Trajectory):
        raise ArgumentError(f"{name} must be a veloce_pin.sim.trajectories.Trajectory, got {type(traj).__name__}")
    t = np.asarray(traj.t_s)
    if t.ndim != 1:
        raise ArgumentError(f"{name}.t_s must be 1-D (N,) [s], got shape {t.shape}")
    n = t.size
    for field_name in ("X", "Xd", "Xdd"):
        shape = np.shape(getattr(traj, field_name))
        if shape != (n, 4):
            raise ArgumentError(f"{name}.{field_name} has shape {shape}; expected ({n}, 4), one row of "
                                f"[x, y, z, alpha] per time stamp of {name}.t_s")
    if n < MIN_TRAJECTORY_SAMPLES:
        raise DataError(f"{name} has {n} samples; a simulated trajectory needs at least {MIN_TRAJECTORY_SAMPLES} "
                        f"(MIN_TRAJECTORY_SAMPLES) at the control period {period_s:g} s")
    for field_name in ("t_s", "X", "Xd", "Xdd"):
        a = real_array(f"{name}.{field_name}", getattr(traj, field_name))
        bad = np.flatnonzero(~np.isfinite(a.reshape(n, -1)).all(axis=1))
        if bad.size:
            raise DataError(f"{name}.{field_name} has a non-finite value at sample {int(bad[0])}; "
                            "a trajectory must be finite")
    k = first_off_step(np.diff(np.asarray(t, dtype=float)), period_s)
    if k is not None:
        raise DataError(f"{name}.t_s: time step {t[k + 1] - t[k]:.9g} s between samples {k} and {k + 1} "
                        f"(t = {t[k]:.9g} s -> {t[k + 1]:.9g} s); the simulation steps one control period per "
                        f"sample, so every step must be {period_s:.9g} s (within {MAX_TIME_STEP_DEVIATION:g} of it)")


def reference_waypoints(p: VeloceParams, D: float = SEGMENT_LENGTH_M,
                        rot: float = ROTATION_AMPLITUDE_RAD) -> np.ndarray:
    """Waypoints W_0..W_12 (13, 4) of the pick-and-place pattern around :func:`home_pose` (ASSUMED path).

    Pattern (offsets in units of D; alpha in units of ``rot``): up, across +x while turning to +rot,
    down (place), up, across +y while turning to -rot, down, up, across -x back to 0, down, up,
    across -y, down: it returns to the start. Every segment moves exactly D in translation.
    """
    D = positive("D", D, "m")
    rot = finite("rot", rot, "rad")
    o = home_pose(p)
    pattern = [
        (0, 0, 0, 0), (0, 0, 1, 0), (1, 0, 1, 1), (1, 0, 0, 1), (1, 0, 1, 1), (1, 1, 1, -1), (1, 1, 0, -1),
        (1, 1, 1, -1), (0, 1, 1, 0), (0, 1, 0, 0), (0, 1, 1, 0), (0, 0, 1, 0), (0, 0, 0, 0),
    ]
    W = np.array([[o[0] + a * D, o[1] + b * D, o[2] + c * D, o[3] + r * rot] for a, b, c, r in pattern])
    return W


def quintic(t: np.ndarray, T: float):
    """(s, s', s'') of the rest-to-rest quintic on [0, T] (clamped outside), s' in 1/s, s'' in 1/s^2."""
    T = positive("T", T, "s")
    tau = np.clip(np.asarray(t, dtype=float) / T, 0.0, 1.0)
    inside = (np.asarray(t) >= 0) & (np.asarray(t) <= T)
    s = tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)
    sd = np.where(inside, 30 * tau ** 2 * (1 - tau) ** 2 / T, 0.0)
    sdd = np.where(inside, 60 * tau * (1 - tau) * (1 - 2 * tau) / T ** 2, 0.0)
    return s, sd, sdd


def point_to_point(waypoints: np.ndarray, segment_duration_s: float, dt_s: float = 0.001,
                   rest_s: float = 0.0) -> Trajectory:
    """Quintic segments through ``waypoints`` (K, 4), each of ``segment_duration_s``, sampled every
    ``dt_s``; ``rest_s`` of rest at the start and the end. Durations [s] finite, ``segment_duration_s`` and
    ``dt_s`` > 0, ``rest_s`` >= 0; at most :data:`MAX_TRAJECTORY_SAMPLES` samples; else :class:`ArgumentError`."""
    W = real_array("waypoints", waypoints, unit="m, m, m, rad")
    if W.ndim != 2 or W.shape[1] != 4 or W.shape[0] < 2:
        raise ArgumentError(f"waypoints must have shape (K, 4) with K >= 2 poses [m, m, m, rad], got {W.shape}")
    if not np.isfinite(W).all():
        raise ArgumentError(f"waypoints: row {int(np.flatnonzero(~np.isfinite(W).all(axis=1))[0])} is not finite")
    T = positive("segment_duration_s", segment_duration_s, "s")
    dt_s = positive("dt_s", dt_s, "s")
    rest_s = non_negative("rest_s", rest_s, "s")
    n_seg = len(W) - 1
    total = 2 * rest_s + n_seg * T
    n = _sample_count("point_to_point", total, dt_s)
    t = np.arange(n) * dt_s
    X = np.empty((n, 4)); Xd = np.zeros((n, 4)); Xdd = np.zeros((n, 4))
    tm = t - rest_s
    k = np.clip(np.floor(tm / T).astype(int), 0, n_seg - 1)
    local = tm - k * T
    s, sd, sdd = quintic(local, T)
    before = tm < 0
    s = np.where(before, 0.0, s); sd = np.where(before, 0.0, sd); sdd = np.where(before, 0.0, sdd)
    delta = W[k + 1] - W[k]
    X[:] = W[k] + s[:, None] * delta
    Xd[:] = sd[:, None] * delta
    Xdd[:] = sdd[:, None] * delta
    return Trajectory(t, X, Xd, Xdd,
                      meta={"segment_duration_s": T, "dt_s": dt_s, "rest_s": rest_s, "n_segments": n_seg})


def reference_trajectory(p: VeloceParams, scenario: int = 1, dt_s: float | None = None,
                         rest_s: float = 0.0) -> Trajectory:
    """The reference path of scenario 1 (T = 0.5 s) or 2 (T = 0.15 s), sampled at the control period."""
    if scenario not in SCENARIOS:
        raise ArgumentError(f"unknown scenario {scenario!r}; use 1 or 2")
    dt = p.control.period_s if dt_s is None else dt_s
    traj = point_to_point(reference_waypoints(p), SCENARIOS[scenario]["segment_duration_s"], dt, rest_s)
    traj.meta.update({"scenario": scenario, "path": "pick-and-place, 12 quintic segments of 51.9 mm (ASSUMED)"})
    return traj


def scenario_params(p: VeloceParams, scenario: int) -> VeloceParams:
    """Parameters with the scenario's own payload on the tool (known to the controllers' model)."""
    if scenario not in SCENARIOS:
        raise ArgumentError(f"unknown scenario {scenario!r}; use 1 or 2")
    return p.with_overrides({"inertia": {"payload_kg": p.inertia.payload_kg + SCENARIOS[scenario]["payload_kg"]}},
                            origin=f"scenario {scenario} payload")


# ---------------------------------------------------------------------------------------------
# Exciting and low-speed trajectories (richer than the scenario path; diagnosis and identification)
# ---------------------------------------------------------------------------------------------
#: Waypoint offsets from the home pose [m, m, m, rad] of :func:`exciting_trajectory` (ASSUMED).
EXCITING_OFFSETS = np.array([
    [0, 0, 0, 0], [0.1, 0, 0.12, 0.4], [-0.1, 0.08, -0.15, -0.4], [0, -0.1, 0.15, 0.3], [0.1, 0.1, -0.12, 0],
    [-0.1, -0.1, 0.1, -0.3], [0.08, -0.08, -0.15, 0.4], [-0.08, 0.1, 0.12, 0], [0, 0, -0.18, 0], [0.1, -0.1, 0.1, -0.4],
    [-0.1, 0, -0.1, 0.3], [0.0, 0.1, 0.15, 0], [0.1, 0.05, -0.15, -0.3], [0, 0, 0, 0]])


def exciting_trajectory(p: VeloceParams | None = None, segment_duration_s: float = 0.5,
                        dt_s: float | None = None) -> Trajectory:
    """13 quintic segments through :data:`EXCITING_OFFSETS` around the home pose (6.5 s at 0.5 s per
    segment; condition numbers of J_m 2.6 - 4.0). The joints travel -0.7 ... +1.0 rad (std of cos q
    about 0.08, against 0.005 - 0.018 on the scenario path, where g cos(q_i) is nearly a constant
    and ``gravity_moment`` cannot be told from ``torque_offset``), q' RMS about 2.2 rad/s, q'' RMS
    about 16 rad/s^2. The waypoints go into ``meta`` so that a log of it can be replayed."""
    p = default_params() if p is None else p
    W = K.home_pose(p) + EXCITING_OFFSETS
    traj = point_to_point(W, segment_duration_s, p.control.period_s if dt_s is None else dt_s)
    traj.meta.update({"waypoints": W.tolist(), "path": "exciting: 13 quintic segments, +-0.1 m, +-0.18 m in z, "
                                                       "+-0.4 rad (ASSUMED, trajectories.EXCITING_OFFSETS)"})
    return traj


#: Joint-speed levels [rad/s] of :func:`low_speed_trajectory`, in the order run (ASSUMED): each is held in
#: both directions; the order puts levels below, at and above the Stribeck velocities of interest
#: (0.02 - 0.4 rad/s, the diagnosis' ``STRIBECK_VS_GRID_RAD_S``) in the fit part AND
#: a low level in the last 30 % of the log (the engine's held-out part).
LOW_SPEED_LEVELS_RAD_S = (0.1, 0.4, 0.03, 0.2, 0.06)
#: Joint displacement [rad] per hold (hold time = this / level, clipped to LOW_SPEED_HOLD_S) (ASSUMED).
LOW_SPEED_TRAVEL_RAD = 0.1
#: Shortest and longest hold [s] at one speed level (ASSUMED).
LOW_SPEED_HOLD_S = (0.4, 1.5)
#: Duration [s] of every velocity transition (quintic smoothstep in VELOCITY: continuous acceleration) (ASSUMED).
LOW_SPEED_RAMP_S = 0.2
#: Direction of each joint's schedule (joints 3, 4 mirrored so the plate does not only translate in z) (ASSUMED).
LOW_SPEED_JOINT_SIGNS = (1.0, 1.0, -1.0, -1.0)


def _velocity_ramp(x):
    """Smoothstep s(x) = 10 x^3 - 15 x^4 + 6 x^5 on x in [0, 1], its integral and its derivative."""
    return (10 * x ** 3 - 15 * x ** 4 + 6 * x ** 5, 2.5 * x ** 4 - 3 * x ** 5 + x ** 6,
            30 * x ** 2 - 60 * x ** 3 + 30 * x ** 4)


def low_speed_trajectory(p: VeloceParams | None = None, levels_rad_s: Sequence[float] = LOW_SPEED_LEVELS_RAD_S,
                         dt_s: float | None = None) -> Trajectory:
    """Slow constant-velocity joint sweeps for friction at low speed (Stribeck), rest to rest.

    Why: the scenario path is rest-to-rest quintics, so the joints cross 0.02 - 0.3 rad/s only while
    accelerating out of or decelerating into rest, and the Stribeck curve is barely sampled in steady
    motion. Stribeck friction is identified on slow steady motions; this is such a motion.

    Every joint runs the same schedule (signs :data:`LOW_SPEED_JOINT_SIGNS`): for each level v of
    ``levels_rad_s`` [rad/s]: ramp 0 -> +v, hold, ramp +v -> -v (through zero in
    :data:`LOW_SPEED_RAMP_S`), hold, ramp -v -> 0, with holds of LOW_SPEED_TRAVEL_RAD / v clipped to
    LOW_SPEED_HOLD_S [s]; the two holds cancel, so each level returns to the home joint angles. The
    ramps are smoothsteps in velocity (acceleration continuous, zero at their ends; peak
    1.875 dv / T_ramp = 7.5 rad/s^2 for 0.4 -> -0.4 rad/s). The joint motion is defined exactly (analytic
    q, q', q'') and mapped to X, X', X'' by :func:`veloce_pin.robot.kinematics.cartesian_motion`; starts and
    ends at rest at the home pose; sampled at the control period unless ``dt_s`` [s] is given.
    Default: 12.8 s, 0 <= +-(q - q_home) <= 0.23 rad, condition number of J_m <= 2.8.
    """
    p = default_params() if p is None else p
    dt = p.control.period_s if dt_s is None else positive("dt_s", dt_s, "s")
    try:
        levels_rad_s = list(levels_rad_s)
    except TypeError:
        raise ArgumentError(f"levels_rad_s must be a sequence of speeds [rad/s], got {levels_rad_s!r}") from None
    if not levels_rad_s:
        raise ArgumentError("levels_rad_s is empty; give at least one speed level [rad/s]")
    segs = []  # (duration [s], v_start, v_end) of one joint's unit-sign schedule
    for v in levels_rad_s:
        v = positive("levels_rad_s: a speed level", v, "rad/s")
        h = float(np.clip(LOW_SPEED_TRAVEL_RAD / v, *LOW_SPEED_HOLD_S))
        segs += [(LOW_SPEED_RAMP_S, 0.0, v), (h, v, v), (LOW_SPEED_RAMP_S, v, -v), (h, -v, -v),
                 (LOW_SPEED_RAMP_S, -v, 0.0)]
    total = sum(s[0] for s in segs)
    n = _sample_count("low_speed_trajectory", total, dt)
    t = np.arange(n) * dt
    pos, vel, acc = np.zeros(n), np.zeros(n), np.zeros(n)
    t0, q0 = 0.0, 0.0
    for T, va, vb in segs:
        m = (t >= t0 - 1e-12) & (t <= t0 + T + 1e-12)
        x = np.clip((t[m] - t0) / T, 0.0, 1.0)
        sv, si, sd = _velocity_ramp(x)
        vel[m] = va + (vb - va) * sv
        pos[m] = q0 + va * T * x + (vb - va) * T * si
        acc[m] = (vb - va) * sd / T
        q0 += va * T + (vb - va) * T * 0.5  # integral of the smoothstep over [0, 1] = 1/2
        t0 += T
    sg = np.asarray(LOW_SPEED_JOINT_SIGNS)
    X_home = K.home_pose(p)
    q_home = K.inverse_kinematics(p, X_home)
    q = q_home + pos[:, None] * sg
    X, Xd, Xdd = K.cartesian_motion(p, q, vel[:, None] * sg, acc[:, None] * sg, X_home)
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(Xd)) and np.all(np.isfinite(Xdd))):
        raise UnreachablePoseError("low_speed_trajectory: the joint schedule leaves the workspace (non-finite X)")
    return Trajectory(t, X, Xd, Xdd, meta={
        "dt_s": dt, "levels_rad_s": [float(v) for v in levels_rad_s], "joint_signs": sg.tolist(),
        "path": "low speed: constant-velocity joint sweeps in both directions at "
                f"{', '.join(f'{v:g}' for v in levels_rad_s)} rad/s (ASSUMED, trajectories.low_speed_trajectory)"})


#: Columns of a trajectory CSV file (units in the names).
TRAJECTORY_COLUMNS = ("t_s", "x_m", "y_m", "z_m", "alpha_rad",
                      "dx_m_s", "dy_m_s", "dz_m_s", "dalpha_rad_s",
                      "ddx_m_s2", "ddy_m_s2", "ddz_m_s2", "ddalpha_rad_s2")


def write_trajectory_csv(path, traj: Trajectory) -> None:
    """Write a trajectory as CSV (header :data:`TRAJECTORY_COLUMNS`), atomically; ``meta`` as a
    first comment line ``# {json}``."""
    data = np.column_stack([traj.t_s, traj.X, traj.Xd, traj.Xdd])

    def write(fh):
        fh.write("# " + json.dumps(traj.meta, default=str) + "\n")
        fh.write(",".join(TRAJECTORY_COLUMNS) + "\n")
        np.savetxt(fh, data, delimiter=",", fmt="%.17g")

    write_atomic(path, write)


#: largest deviation of a trajectory file's time step from its sampling period, as a fraction of the period [-].
#: ASSUMED: times printed with 17 significant digits differ from a uniform grid by rounding only (about 1e-11 of a
#: 1 ms step at 100 s); more is a gap or a jitter, which the simulator (one control period per sample) would replay
#: as if it were uniform
MAX_TIME_STEP_DEVIATION = 1e-6
#: Largest mismatch [-] between a trajectory file's velocity (acceleration) column and the finite-difference
#: derivative of its position (velocity) column, relative to the column's peak. ASSUMED: 10 %; finite differences
#: at the control period follow a path closely (the fastest, scenario 2's 0.15 s segments, within a few % of the
#: peak acceleration where the jerk is largest), a column that is not the derivative (zeros, another unit, another
#: path) misses by far more.
MAX_DERIVATIVE_MISMATCH = 0.10


def read_trajectory_csv(path, p: VeloceParams | None = None) -> Trajectory:
    """Read a trajectory CSV (:func:`write_trajectory_csv`; a UTF-8 byte-order mark is stripped and the separator
    ``,`` / ``;`` / tab is sniffed from the header, as for logs). Errors name the file, column and row: missing
    columns, NaN / inf values, a time that does not increase or a time step that differs from the first one by
    more than :data:`MAX_TIME_STEP_DEVIATION` of it (a gap). With ``p`` (the simulation's parameters), every time
    step must be the control period ``p.control.period_s`` [s] and every pose reachable (the first row that is not
    is named)."""
    path = os.fspath(path)
    meta: dict = {}
    try:
        with open(path, encoding="utf-8-sig") as fh:
            lines = fh.read().splitlines()
    except OSError as exc:
        raise LogFormatError(f"{path}: cannot read trajectory file ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise LogFormatError(f"{path}: not a text (UTF-8) trajectory CSV (byte offset {exc.start})") from None
    body = [ln for ln in lines if ln.strip()]
    if body and body[0].startswith("#"):
        try:
            meta = json.loads(body[0][1:].strip())
        except json.JSONDecodeError:
            meta = {}
        body = body[1:]
    if not body:
        raise LogFormatError(f"{path}: empty trajectory file")
    sep = sniff_separator(body[0]) or ","
    header = [h.strip() for h in body[0].split(sep)]
    missing = [c for c in TRAJECTORY_COLUMNS if c not in header]
    if missing:
        raise LogFormatError(f"{path}: missing column(s) {', '.join(missing)} "
                             f"(expected {', '.join(TRAJECTORY_COLUMNS)}, separated by {sep!r})")
    idx = [header.index(c) for c in TRAJECTORY_COLUMNS]
    rows = []
    for r, ln in enumerate(body[1:], start=1):
        parts = ln.split(sep)
        if len(parts) != len(header):
            raise LogFormatError(f"{path}: data row {r} has {len(parts)} fields, the header has {len(header)}")
        try:
            vals = [parse_number(parts[i].strip()) for i in idx]
        except ValueError:
            raise LogFormatError(f"{path}: data row {r}: a value is not a number") from None
        for c, v in zip(TRAJECTORY_COLUMNS, vals):
            if not np.isfinite(v):
                raise LogFormatError(f"{path}: column '{c}', data row {r}: value is {v}")
        rows.append(vals)
    if len(rows) < 2:
        raise LogFormatError(f"{path}: needs at least 2 samples")
    a = np.array(rows)
    t = a[:, 0]
    with np.errstate(over="ignore", invalid="ignore"):  # a step that overflows (inf) is reported below, not warned
        dt = np.diff(t)
    period = dt[0] if p is None else p.control.period_s
    bad = np.nonzero(dt <= 0)[0]
    if bad.size:
        raise LogFormatError(f"{path}: column 't_s' is not increasing at data row {int(bad[0]) + 2}")
    k = first_off_step(dt, period)
    if k is not None:
        raise LogFormatError(f"{path}: column 't_s', data row {k + 2}: time step {dt[k]:.9g} s (t = {t[k + 1]:.9g} s "
                             f"after {t[k]:.9g} s); a trajectory needs "
                             + (f"one sample per control period, {period:.9g} s" if p is not None else
                                f"a uniform sampling (its first step is {period:.9g} s)"))
    if p is not None:  # an unreachable pose is named before a derivative that does not fit it
        K.reachable_rows(p, a[:, 1:5], path)
    _check_derivatives(path, t, a[:, 1:13])
    meta.setdefault("source", path)
    return Trajectory(t, a[:, 1:5], a[:, 5:9], a[:, 9:13], meta=meta)


def _check_derivatives(path, t: np.ndarray, cols: np.ndarray) -> None:
    """The velocity and acceleration columns must be the derivatives of the positions (the controllers feed them
    forward as such): on the interior samples, |X' - dX/dt| within :data:`MAX_DERIVATIVE_MISMATCH` of the column's
    peak, likewise X'' against dX'/dt, dX/dt being the central difference or, where the path's derivative jumps (the
    acceleration at a segment's junction), one of the one-sided ones; and every one-sided difference (the slope
    between two samples) within the same bound of the column at one of its two samples: a one-sided difference is
    allowed for a derivative that jumps, not for a position that does (a step of X between two samples, under a
    derivative column of zeros, matches the flat side of it at every sample). Else one LogFormatError names the file,
    the column and the data row. An all-zero derivative column is a value, not "not given": it must fit too."""
    if t.size < 5:
        return
    with np.errstate(all="ignore"):
        for k in range(8):  # X' against X, X'' against X'
            x, given = cols[:, k], cols[1:-1, 4 + k]
            fd = np.gradient(x, t)[1:-1]
            back, fwd = np.diff(x)[:-1] / np.diff(t)[:-1], np.diff(x)[1:] / np.diff(t)[1:]
            scale = max(float(np.max(np.abs(given))), float(np.max(np.abs(fd))), 1e-9)
            err = np.minimum(np.abs(given - fd), np.minimum(np.abs(given - back), np.abs(given - fwd)))
            # the slope between samples i and i + 1 (i = 0 .. N-2) against the column at either sample
            slope, col = np.diff(x) / np.diff(t), cols[:, 4 + k]
            step_err = np.minimum(np.abs(col[:-1] - slope), np.abs(col[1:] - slope))
            bound = MAX_DERIVATIVE_MISMATCH * scale
            if not float(np.max(err)) <= bound:
                i = int(np.argmax(err))
                value, diff_i, row = given[i], fd[i], i + 2
            elif not float(np.max(step_err)) <= bound:
                i = int(np.argmax(step_err))
                row = i + 1 if abs(col[i] - slope[i]) > abs(col[i + 1] - slope[i]) else i + 2
                value, diff_i = col[row - 1], slope[i]
            else:
                continue
            name, of = TRAJECTORY_COLUMNS[5 + k], TRAJECTORY_COLUMNS[1 + k]
            raise LogFormatError(f"{path}: column '{name}', data row {row}: {value:.6g} is not the time "
                                 f"derivative of '{of}' ({diff_i:.6g} by finite differences; the columns must be "
                                 f"consistent within {100 * MAX_DERIVATIVE_MISMATCH:g} % of the peak)")
