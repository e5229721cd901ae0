"""Reference trajectories: quintic point-to-point segments through a pick-and-place path (Fig. 4).

The paper does not publish its path (Fig. 4 only shows it). ASSUMED here: 12 straight segments of
equal translational length D through a 3-D up/over/down pattern around the home pose, with the
tool rotating on the horizontal moves, each segment a quintic (rest-to-rest) law of duration T:

    s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5,  tau = t / T,   X(t) = W_k + s(tau) (W_k+1 - W_k)

Peak acceleration of a quintic is (10 / sqrt(3)) D / T^2 = 5.7735 D / T^2. The published pairs
(T = 0.5 s, 1.2 m/s^2) and (T = 0.15 s, 13.3 m/s^2) both give D = 52 mm, so both scenarios run
the same path time-scaled (:data:`SEGMENT_LENGTH_M`). Positions, velocities and accelerations
are analytic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from veloce_pin.robot.kinematics import home_pose
from veloce_pin.params import VeloceParams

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


def reference_waypoints(p: VeloceParams, D: float = SEGMENT_LENGTH_M, rot: float = ROTATION_AMPLITUDE_RAD) -> np.ndarray:
    """Waypoints W_0..W_12 (13, 4) of the pick-and-place pattern around :func:`home_pose` (ASSUMED path).

    Pattern (offsets in units of D; alpha in units of ``rot``): up, across +x while turning to +rot,
    down (place), up, across +y while turning to -rot, down, up, across -x back to 0, down, up,
    across -y, down: it returns to the start. Every segment moves exactly D in translation.
    """
    o = home_pose(p)
    pattern = [
        (0, 0, 0, 0), (0, 0, 1, 0), (1, 0, 1, 1), (1, 0, 0, 1), (1, 0, 1, 1), (1, 1, 1, -1), (1, 1, 0, -1),
        (1, 1, 1, -1), (0, 1, 1, 0), (0, 1, 0, 0), (0, 1, 1, 0), (0, 0, 1, 0), (0, 0, 0, 0),
    ]
    W = np.array([[o[0] + a * D, o[1] + b * D, o[2] + c * D, o[3] + r * rot] for a, b, c, r in pattern])
    return W


def quintic(t: np.ndarray, T: float):
    """(s, s', s'') of the rest-to-rest quintic on [0, T] (clamped outside), s' in 1/s, s'' in 1/s^2."""
    tau = np.clip(np.asarray(t, dtype=float) / T, 0.0, 1.0)
    inside = (np.asarray(t) >= 0) & (np.asarray(t) <= T)
    s = tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)
    sd = np.where(inside, 30 * tau ** 2 * (1 - tau) ** 2 / T, 0.0)
    sdd = np.where(inside, 60 * tau * (1 - tau) * (1 - 2 * tau) / T ** 2, 0.0)
    return s, sd, sdd


def point_to_point(waypoints: np.ndarray, segment_duration_s: float, dt_s: float = 0.001,
                   rest_s: float = 0.0) -> Trajectory:
    """Quintic segments through ``waypoints`` (K, 4), each of ``segment_duration_s``, sampled every
    ``dt_s``; ``rest_s`` of rest at the start and the end."""
    W = np.asarray(waypoints, dtype=float)
    T = float(segment_duration_s)
    n_seg = len(W) - 1
    total = 2 * rest_s + n_seg * T
    n = int(round(total / dt_s)) + 1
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
    return Trajectory(t, X, Xd, Xdd, meta={"segment_duration_s": T, "dt_s": dt_s, "rest_s": rest_s, "n_segments": n_seg})


def reference_trajectory(p: VeloceParams, scenario: int = 1, dt_s: float | None = None, rest_s: float = 0.0) -> Trajectory:
    """The reference path of scenario 1 (T = 0.5 s) or 2 (T = 0.15 s), sampled at the control period."""
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; use 1 or 2")
    dt = p.control.period_s if dt_s is None else dt_s
    traj = point_to_point(reference_waypoints(p), SCENARIOS[scenario]["segment_duration_s"], dt, rest_s)
    traj.meta.update({"scenario": scenario, "path": "pick-and-place, 12 quintic segments of 51.9 mm (ASSUMED)"})
    return traj


def scenario_params(p: VeloceParams, scenario: int) -> VeloceParams:
    """Parameters with the scenario's own payload on the tool (known to the controllers' model)."""
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; use 1 or 2")
    return p.with_overrides({"inertia": {"payload_kg": p.inertia.payload_kg + SCENARIOS[scenario]["payload_kg"]}},
                            origin=f"scenario {scenario} payload")


#: Columns of a trajectory CSV file (units in the names).
TRAJECTORY_COLUMNS = ("t_s", "x_m", "y_m", "z_m", "alpha_rad",
                      "dx_m_s", "dy_m_s", "dz_m_s", "dalpha_rad_s",
                      "ddx_m_s2", "ddy_m_s2", "ddz_m_s2", "ddalpha_rad_s2")


def write_trajectory_csv(path, traj: Trajectory) -> None:
    """Write a trajectory as CSV (header :data:`TRAJECTORY_COLUMNS`), atomically; ``meta`` as a
    first comment line ``# {json}``."""
    import json
    import os

    path = os.fspath(path)
    data = np.column_stack([traj.t_s, traj.X, traj.Xd, traj.Xdd])
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as fh:
        fh.write("# " + json.dumps(traj.meta, default=str) + "\n")
        fh.write(",".join(TRAJECTORY_COLUMNS) + "\n")
        np.savetxt(fh, data, delimiter=",", fmt="%.17g")
    os.replace(tmp, path)


def read_trajectory_csv(path) -> Trajectory:
    """Read a trajectory CSV (:func:`write_trajectory_csv`). Errors name the file, column and row:
    missing columns, NaN / inf values, non-increasing time."""
    import json
    import os

    from veloce_pin.exceptions import LogFormatError

    path = os.fspath(path)
    meta: dict = {}
    try:
        with open(path) as fh:
            lines = fh.read().splitlines()
    except OSError as exc:
        raise LogFormatError(f"{path}: cannot read trajectory file ({exc.strerror})") from None
    body = [ln for ln in lines if ln.strip()]
    if body and body[0].startswith("#"):
        try:
            meta = json.loads(body[0][1:].strip())
        except json.JSONDecodeError:
            meta = {}
        body = body[1:]
    if not body:
        raise LogFormatError(f"{path}: empty trajectory file")
    header = [h.strip() for h in body[0].split(",")]
    missing = [c for c in TRAJECTORY_COLUMNS if c not in header]
    if missing:
        raise LogFormatError(f"{path}: missing column(s) {', '.join(missing)} (expected {', '.join(TRAJECTORY_COLUMNS)})")
    idx = [header.index(c) for c in TRAJECTORY_COLUMNS]
    rows = []
    for r, ln in enumerate(body[1:], start=1):
        parts = ln.split(",")
        if len(parts) != len(header):
            raise LogFormatError(f"{path}: data row {r} has {len(parts)} fields, the header has {len(header)}")
        try:
            vals = [float(parts[i]) for i in idx]
        except ValueError:
            raise LogFormatError(f"{path}: data row {r}: a value is not a number") from None
        for c, v in zip(TRAJECTORY_COLUMNS, vals):
            if not np.isfinite(v):
                raise LogFormatError(f"{path}: column '{c}', data row {r}: value is {v}")
        rows.append(vals)
    if len(rows) < 2:
        raise LogFormatError(f"{path}: needs at least 2 samples")
    a = np.array(rows)
    bad = np.nonzero(np.diff(a[:, 0]) <= 0)[0]
    if bad.size:
        raise LogFormatError(f"{path}: column 't_s' is not increasing at data row {int(bad[0]) + 2}")
    meta.setdefault("source", path)
    return Trajectory(a[:, 0], a[:, 1:5], a[:, 5:9], a[:, 9:13], meta=meta)
