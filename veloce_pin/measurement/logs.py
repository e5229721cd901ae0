"""The project's log schema: one measured or simulated run of an n-joint robot.

A :class:`Log` holds time stamps ``t_s`` (N,) [s], joint positions ``q_rad`` (N, n) [rad], joint
torques ``tau_Nm`` (N, n) [N m] (measured or commanded), and optionally measured joint velocities
``dq_rad_s`` (N, n) [rad/s], reference joint positions ``q_ref_rad`` (N, n) [rad] and the VELOCE
platform reference ``x_ref`` (N, 4) = (x [m], y [m], z [m], alpha [rad]). ``meta`` is a dict of the
run's settings (controller gains, seeds, robot name...), JSON-serialisable.

CSV format (one header row, comma separated, one sample per row)::

    t_s, q1_rad, ..., qn_rad, tau1_Nm, ..., taun_Nm
    [, dq1_rad_s, ..., dqn_rad_s] [, qref1_rad, ..., qrefn_rad]
    [, x_ref_m, y_ref_m, z_ref_m, alpha_ref_rad]

Joints are numbered from 1 and must be consecutive and complete for every group present. Column
order does not matter. The settings go in a JSON sidecar ``LOG.csv.json`` next to the CSV (optional
when reading). :func:`write_log` writes both atomically (:mod:`veloce_pin.files`).

Bring your own log
------------------
:func:`read_csv_mapped` reads any CSV with a header row through a *mapping* from schema columns to
your columns, optionally with a scale factor and an offset (``schema = scale * yours + offset``)::

    {"t_s": "time",                                   # plain rename
     "q1_rad": {"column": "pos_j1_deg", "scale": 0.017453292519943295},
     "tau1_Nm": {"column": "torque_1", "scale": 1.0, "offset": 0.0},
     ...}

The mapping may be given as a dict or as a JSON/YAML file (``veloce-pin diagnose LOG --map MAP.yaml``).
Schema columns not in the mapping are taken under their own name if the CSV has them.

Column patterns (``q{i}: "pos_{i-1}"``, scale/offset per pattern) and short keys are described in
:mod:`veloce_pin.measurement.mapping`.

Logs as they come
-----------------
:func:`load_log` detects the format by content (:mod:`veloce_pin.measurement.readers`): the project
CSV (or a mapped CSV), a FloBaRoID ``.npz``, a ROS 2 bag (``.db3`` folder / MCAP) or ROS 1 bag with
``sensor_msgs/JointState`` (:mod:`veloce_pin.measurement.rosbag`), the Panda gaz2019 folder. A text
file may start with a UTF-8 byte-order mark and use ``;`` or a tab as its separator. A file no
reader takes gives one LogFormatError line naming it and the formats known.

Segments
--------
A log may hold several runs (``Log.segments``: a list of (start, stop) sample ranges). A boundary is
where the time step exceeds :data:`SEGMENT_GAP_STEPS` median steps (a pause between runs), where
:func:`concatenate_logs` joined two logs, or, read with ``time_resets="segment"``, where a file's
time goes backwards (runs concatenated with each run's own clock: the later run is re-timed to
follow the earlier one after a gap, and the boundary kept; by default a backward time is an error,
as a broken clock is more common than a deliberate concatenation). Filtering and derivatives never cross a boundary
(:func:`veloce_pin.measurement.signals.prepare_signals`). A repeated time stamp (a zero step) is
still an error: it is a broken log, not a seam.

Scored joints
-------------
``Log.scored_joints`` (0-based joint indices, or None for all) is the ``--joints`` selection: a
model that needs the full state (a URDF robot's rnea) still gets every joint's q, q', q''; only the
scored / fitted joints are restricted (:attr:`Log.scored_joint_indices`).

Real Panda log
--------------
:func:`load_panda_gaz2019` reads the separate-files format of the Franka Emika Panda excitation log
of Gaz et al. (2019): ``exciting_traj_{time,positions,velocity,torques}.txt[.gz]``.
"""

from __future__ import annotations

import json
import numbers
import os
import re
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from veloce_pin import files
from veloce_pin.arguments import real_array
from veloce_pin.exceptions import ArgumentError, LogFormatError
from veloce_pin.measurement.mapping import expand_mapping, load_mapping, parse_joint_selection
from veloce_pin.measurement.readers import detect_format, parse_number, read_flobaroid_npz, read_text_table

X_REF_COLUMNS = ("x_ref_m", "y_ref_m", "z_ref_m", "alpha_ref_rad")

# Joint-indexed column groups: Log attribute -> the regex of its columns (and their name format, below).
JOINT_COLUMN_PATTERNS = {
    "q_rad": re.compile(r"^q(\d+)_rad$"),
    "tau_Nm": re.compile(r"^tau(\d+)_Nm$"),
    "dq_rad_s": re.compile(r"^dq(\d+)_rad_s$"),
    "q_ref_rad": re.compile(r"^qref(\d+)_rad$"),
}
JOINT_COLUMN_FORMATS = {"q_rad": "q{}_rad", "tau_Nm": "tau{}_Nm", "dq_rad_s": "dq{}_rad_s", "q_ref_rad": "qref{}_rad"}


#: Units of the Log's array fields (for the messages of :func:`_log_array`).
_LOG_UNITS = {"t_s": "s", "q_rad": "rad", "tau_Nm": "N m", "dq_rad_s": "rad/s", "q_ref_rad": "rad",
              "x_ref": "m, m, m, rad"}


def _log_array(name: str, value) -> np.ndarray:
    """The Log field ``name`` as a float array (:func:`veloce_pin.arrays.real_array`): text, complex or other
    non-numeric values raise one :class:`LogFormatError` naming the field and its unit."""
    return real_array(name, value, LogFormatError, _LOG_UNITS[name])


def _log_indices(name: str, values) -> tuple[int, ...]:
    """``values`` (a sequence of integers) as a tuple of ints; anything else raises one :class:`LogFormatError`."""
    try:
        items = tuple(values)
    except TypeError:
        raise LogFormatError(f"{name} must be a sequence of integer sample / joint indices, got "
                             f"{values!r:.60}") from None
    bad = [v for v in items if isinstance(v, bool) or not isinstance(v, numbers.Integral)]
    if bad:
        raise LogFormatError(f"{name} must hold integer indices, got {bad[0]!r:.40} in {values!r:.60}")
    return tuple(int(v) for v in items)


@dataclass(frozen=True)
class Log:
    """One run of an n-joint robot (see the module doc for the units and the CSV format).

    Attributes
    ----------
    t_s : (N,) time stamps [s], strictly increasing (sampling may be non-uniform).
    q_rad : (N, n) joint positions [rad].
    tau_Nm : (N, n) joint torques [N m] (measured or commanded).
    dq_rad_s : optional (N, n) measured joint velocities [rad/s].
    q_ref_rad : optional (N, n) reference joint positions [rad].
    x_ref : optional (N, 4) platform reference (x [m], y [m], z [m], alpha [rad]).
    meta : settings of the run (JSON-serialisable dict).
    segment_starts : first sample of each segment (module doc), starting with 0; None: detected from
        the time gaps (:func:`detect_segments`).
    joint_names : optional names of the n joints, in column order (a ROS bag's JointState names).
    scored_joints : optional 0-based indices of the joints to score / fit (``--joints``); None: all.
    """

    t_s: np.ndarray
    q_rad: np.ndarray
    tau_Nm: np.ndarray
    dq_rad_s: np.ndarray | None = None
    q_ref_rad: np.ndarray | None = None
    x_ref: np.ndarray | None = None
    meta: dict = field(default_factory=dict)
    segment_starts: tuple[int, ...] | None = None
    joint_names: tuple[str, ...] | None = None
    scored_joints: tuple[int, ...] | None = None

    def __post_init__(self):
        t = _log_array("t_s", self.t_s)
        if t.ndim != 1 or t.size < 2:
            raise LogFormatError(f"t_s must be a 1-D array of at least 2 samples, got shape {t.shape}")
        object.__setattr__(self, "t_s", t)
        N = t.size
        q = _log_array("q_rad", self.q_rad)
        if q.ndim != 2 or q.shape[0] != N:
            raise LogFormatError(f"q_rad must have shape (N={N}, n), got {q.shape}")
        n = q.shape[1]
        object.__setattr__(self, "q_rad", q)
        for name, width in (("tau_Nm", n), ("dq_rad_s", n), ("q_ref_rad", n), ("x_ref", 4)):
            val = getattr(self, name)
            if val is None:
                if name == "tau_Nm":
                    raise LogFormatError("tau_Nm is required")
                continue
            a = _log_array(name, val)
            if a.shape != (N, width):
                raise LogFormatError(f"{name} must have shape ({N}, {width}), got {a.shape}")
            object.__setattr__(self, name, a)
        if self.meta is not None and not isinstance(self.meta, Mapping):
            raise LogFormatError(f"meta must be a mapping of the run's settings (a JSON object), got "
                                 f"{type(self.meta).__name__} {self.meta!r:.60}")
        object.__setattr__(self, "meta", dict(self.meta or {}))
        _check_finite_and_time(self._columns(), source="log")
        starts = detect_segments(t) if self.segment_starts is None else _log_indices("segment_starts",
                                                                                     self.segment_starts)
        if not starts or starts[0] != 0 or any(b <= a for a, b in zip(starts, starts[1:])) or starts[-1] >= N:
            raise LogFormatError(f"segment_starts must start at 0 and increase strictly below N={N}, got {starts}")
        object.__setattr__(self, "segment_starts", starts)
        if self.joint_names is not None:
            names = tuple(str(x) for x in self.joint_names)
            if len(names) != n:
                raise LogFormatError(f"joint_names must name the {n} joints, got {len(names)}: {names}")
            object.__setattr__(self, "joint_names", names)
        if self.scored_joints is not None:
            sel = tuple(sorted(set(_log_indices("scored_joints", self.scored_joints))))
            if not sel or sel[0] < 0 or sel[-1] >= n:
                raise LogFormatError(f"scored_joints must be 0-based indices in 0..{n - 1}, got {self.scored_joints}")
            object.__setattr__(self, "scored_joints", sel)

    @property
    def n_joints(self) -> int:
        return self.q_rad.shape[1]

    @property
    def n_samples(self) -> int:
        return self.t_s.size

    @property
    def segments(self) -> list[tuple[int, int]]:
        """The segments as (start, stop) sample ranges (``log.t_s[start:stop]``), in time order."""
        ends = self.segment_starts[1:] + (self.n_samples,)
        return list(zip(self.segment_starts, ends))

    @property
    def duration_s(self) -> float:
        """Time covered by the samples [s]: the sum over segments of (last - first stamp); pauses between
        runs are not counted."""
        return float(sum(self.t_s[b - 1] - self.t_s[a] for a, b in self.segments))

    @property
    def n_segments(self) -> int:
        return len(self.segment_starts)

    @property
    def segment_index(self) -> np.ndarray:
        """(N,) int: the segment of each sample (0, 1, ...)."""
        idx = np.zeros(self.n_samples, dtype=int)
        for s in self.segment_starts[1:]:
            idx[s:] += 1
        return idx

    @property
    def scored_joint_indices(self) -> tuple[int, ...]:
        """0-based indices of the joints to score / fit: ``scored_joints``, or every joint."""
        return tuple(range(self.n_joints)) if self.scored_joints is None else self.scored_joints

    def with_scored_joints(self, joints: Sequence[int] | None) -> "Log":
        """The same log with ``scored_joints`` = ``joints`` (0-based indices; None: all)."""
        return replace(self, scored_joints=None if joints is None else tuple(joints))

    def with_joint_order(self, names: Sequence[str]) -> "Log":
        """The same log with its joints in the order of ``names`` (a permutation of ``joint_names``: the columns,
        the names and the scored joints follow); a log without names, or with other names, raises LogFormatError."""
        if self.joint_names is None or sorted(names) != sorted(self.joint_names):
            raise LogFormatError(f"the log's joints {list(self.joint_names or [])} are not the joints {list(names)}")
        idx = [self.joint_names.index(nm) for nm in names]
        cols = {a: None if getattr(self, a) is None else np.asarray(getattr(self, a))[:, idx]
                for a in ("q_rad", "tau_Nm", "dq_rad_s", "q_ref_rad")}
        scored = None if self.scored_joints is None else tuple(sorted(idx.index(j) for j in self.scored_joints))
        return replace(self, **cols, joint_names=tuple(names), scored_joints=scored)

    def _columns(self) -> dict[str, np.ndarray]:
        """Schema column name -> (N,) array, in the canonical CSV order."""
        cols: dict[str, np.ndarray] = {"t_s": self.t_s}
        for attr in ("q_rad", "tau_Nm", "dq_rad_s", "q_ref_rad"):
            a = getattr(self, attr)
            if a is None:
                continue
            for j in range(a.shape[1]):
                cols[JOINT_COLUMN_FORMATS[attr].format(j + 1)] = a[:, j]
        if self.x_ref is not None:
            for k, name in enumerate(X_REF_COLUMNS):
                cols[name] = self.x_ref[:, k]
        return cols

    def slice(self, start: int, stop: int) -> "Log":
        """Samples ``start:stop`` as a new Log (same meta)."""
        kw = {a: (None if getattr(self, a) is None else getattr(self, a)[start:stop])
              for a in ("t_s", "q_rad", "tau_Nm", "dq_rad_s", "q_ref_rad", "x_ref")}
        start, stop, _ = slice(start, stop).indices(self.n_samples)
        starts = (0,) + tuple(k - start for k in self.segment_starts if start < k < stop)
        return Log(meta=dict(self.meta), segment_starts=starts, joint_names=self.joint_names,
                   scored_joints=self.scored_joints, **kw)


#: ASSUMED: a time step longer than this many median steps is a pause between runs (a segment
#: boundary). Real drives' jitter and an occasional lost sample stay well below it, while the pause
#: between two runs is seconds; a gap longer than the filter window would otherwise be bridged by one
#: local polynomial fitted across it.
SEGMENT_GAP_STEPS = 20.0

#: What a reader does with a time stamp before the previous one (:func:`load_log`).
TIME_RESETS = ("error", "segment")


def detect_segments(t_s: np.ndarray, gap_steps: float = SEGMENT_GAP_STEPS) -> tuple[int, ...]:
    """First sample of each segment of increasing time stamps ``t_s`` [s]: a new segment starts after
    every step longer than ``gap_steps`` median steps (:data:`SEGMENT_GAP_STEPS`)."""
    t = np.asarray(t_s, dtype=float)
    dt = np.diff(t)
    if dt.size == 0:
        return (0,)
    big = np.flatnonzero(dt > gap_steps * float(np.median(dt)))
    return (0,) + tuple(int(k) + 1 for k in big)


def _seam_gap_s(t_s: np.ndarray, gap_s: float | None) -> float:
    """The time [s] put between two joined runs: ``gap_s``, or twice the detection threshold
    (2 * SEGMENT_GAP_STEPS median steps of ``t_s``) so that the seam is found again after a CSV round trip."""
    if gap_s is not None:
        return float(gap_s)
    dt = np.diff(t_s)
    step = float(np.median(dt[dt > 0])) if (dt > 0).any() else 1.0
    return 2.0 * SEGMENT_GAP_STEPS * step


def concatenate_logs(logs: Sequence[Log], gap_s: float | None = None) -> Log:
    """One Log of several runs, each a segment (their own segments kept): every run after the first is
    re-timed to start ``gap_s`` [s] after the previous one's end (default: twice the gap detection
    threshold, :data:`SEGMENT_GAP_STEPS`). The runs must have the same joints; optional signals (dq,
    q_ref, x_ref) are kept when every run has them, dropped when none has, an error otherwise. The
    meta is the first run's, with ``concatenated`` listing every run's meta and ``segment_t0_s``."""
    logs = list(logs)
    if not logs:
        raise LogFormatError("concatenate_logs: no logs")
    first = logs[0]
    for k, lg in enumerate(logs[1:], start=2):
        if lg.n_joints != first.n_joints:
            raise LogFormatError(f"concatenate_logs: log {k} has {lg.n_joints} joints, log 1 has {first.n_joints}")
        if lg.joint_names != first.joint_names:
            raise LogFormatError(f"concatenate_logs: log {k} joints {lg.joint_names} differ from {first.joint_names}")
    ts, starts, t0s = [], [], []
    offset_n, end_t = 0, None
    for lg in logs:
        t = lg.t_s
        if end_t is not None:
            t = t - t[0] + end_t + _seam_gap_s(lg.t_s, gap_s)
        t0s.append(float(t[0]))
        ts.append(t)
        starts.extend(s + offset_n for s in lg.segment_starts)
        offset_n += lg.n_samples
        end_t = float(t[-1])
    kw = {}
    for a in ("q_rad", "tau_Nm", "dq_rad_s", "q_ref_rad", "x_ref"):
        have = [getattr(lg, a) is not None for lg in logs]
        if all(have):
            kw[a] = np.vstack([getattr(lg, a) for lg in logs])
        elif any(have):
            raise LogFormatError(f"concatenate_logs: {a} is in logs {[k + 1 for k, h in enumerate(have) if h]} "
                                 f"only; every run must have it or none")
    meta = dict(first.meta)
    meta["concatenated"] = [dict(lg.meta) for lg in logs]
    meta["segment_t0_s"] = t0s
    return Log(t_s=np.concatenate(ts), meta=meta, segment_starts=tuple(starts), joint_names=first.joint_names,
               scored_joints=first.scored_joints, **kw)


def _check_finite_and_time(cols: Mapping[str, np.ndarray], source: str) -> None:
    """Raise LogFormatError naming the column and 1-based data row of the first NaN/inf, and the
    first row where time does not increase; fewer than 2 samples are refused too."""
    if np.size(cols["t_s"]) < 2:
        raise LogFormatError(f"{source}: {np.size(cols['t_s'])} sample(s), at least 2 are needed")
    for name, a in cols.items():
        bad = ~np.isfinite(a)
        if bad.any():
            row = int(np.argmax(bad)) + 1
            raise LogFormatError(f"{source}: column '{name}' has a non-finite value ({a[row - 1]}) at data row {row}")
    t = cols["t_s"]
    dt = np.diff(t)
    if (dt <= 0).any():
        k = int(np.argmax(dt <= 0))
        raise LogFormatError(
            f"{source}: column 't_s' is not strictly increasing at data row {k + 2} "
            f"(t = {float(t[k + 1]):.9g} s after {float(t[k]):.9g} s at row {k + 1})"
            + ("; runs concatenated with their own clocks? give them as separate logs, or read with "
               "time_resets='segment'" if t[k + 1] < t[k] else ""))


def _split_time_resets(t: np.ndarray) -> tuple[np.ndarray, tuple[int, ...]]:
    """Time stamps with every backward jump (runs concatenated, each with its own clock) re-timed so
    that the later run follows the earlier one after a seam gap (:func:`_seam_gap_s`), and the first
    sample of each such run. A zero step is left for :func:`_check_finite_and_time` to report."""
    dt = np.diff(t)
    resets = np.flatnonzero(dt < 0) + 1
    if resets.size == 0:
        return t, (0,)
    t = t.copy()
    bounds = list(resets) + [t.size]
    seam = _seam_gap_s(t, None)
    for a, b in zip(bounds[:-1], bounds[1:]):
        t[a:b] = t[a:b] - t[a] + t[a - 1] + seam
    return t, (0,) + tuple(int(k) for k in resets)



def sidecar_path(path: str | os.PathLike) -> Path:
    """``LOG.csv`` -> ``LOG.csv.json`` (the run's settings)."""
    return Path(str(path) + ".json")


def write_log(path: str | os.PathLike, log: Log) -> Path:
    """Write ``log`` as CSV (17 significant digits: exact float round trip) plus the JSON sidecar.

    The pair is written as a group (:func:`veloce_pin.files.write_texts`: both temporary files complete,
    then the sidecar renamed into place, the CSV last), so a crash never leaves a half-written log nor a
    new CSV without its sidecar. Returns the CSV path.
    """
    path = Path(path)
    cols = log._columns()
    names = list(cols)
    data = np.column_stack([cols[k] for k in names])
    lines = [",".join(names)]
    fmt = ",".join(["%.17g"] * len(names))
    lines.extend(fmt % tuple(row) for row in data)
    try:
        meta_text = json.dumps(log.meta, indent=2, sort_keys=True, default=_json_default)
    except TypeError as exc:
        raise LogFormatError(f"{path}: meta is not JSON-serialisable: {exc}") from exc
    files.finite_json(json.loads(meta_text), sidecar_path(path))
    files.write_texts([(sidecar_path(path), meta_text + "\n"), (path, "\n".join(lines) + "\n")])
    return path


def _json_default(o: Any):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(f"{type(o).__name__} is not JSON-serialisable")


def read_csv_columns(path: Path) -> dict[str, np.ndarray]:
    """Read a headed CSV into name -> float column; errors name the column and 1-based data row.

    The text is decoded and split by :func:`veloce_pin.measurement.readers.read_text_table` (byte-order
    mark stripped, separator ``,`` / ``;`` / tab sniffed, binary content refused in one line)."""
    if not path.is_file():
        raise LogFormatError(f"{path}: no such log file")
    header, rows, sep = read_text_table(path)
    if len(set(header)) != len(header):
        dup = sorted({h for h in header if header.count(h) > 1})
        raise LogFormatError(f"{path}: duplicate column(s) {dup} in the header")
    if not rows:
        raise LogFormatError(f"{path}: no data rows")
    m = len(header)
    for i, r in enumerate(rows):
        if len(r) != m:
            raise LogFormatError(f"{path}: data row {i + 1} has {len(r)} fields, the header has {m}"
                                 f" (separator {sep!r})")
    cols: dict[str, np.ndarray] = {}
    for c, name in enumerate(header):
        vals = np.empty(len(rows))
        for i, r in enumerate(rows):
            s = r[c].strip()
            try:
                vals[i] = parse_number(s)
            except ValueError:
                hint = ""
                if sep == ";" and "," in s:
                    hint = " (decimal comma? use '.' as the decimal point)"
                raise LogFormatError(f"{path}: column '{name}', data row {i + 1}: '{s}' is not a number"
                                     f"{hint}") from None
        cols[name] = vals
    return cols


def _joint_group(cols: Mapping[str, np.ndarray], attr: str, source: str) -> dict[int, np.ndarray]:
    pat = JOINT_COLUMN_PATTERNS[attr]
    found = {}
    for name, a in cols.items():
        m = pat.match(name)
        if m:
            found[int(m.group(1))] = a
    if found:
        idx = sorted(found)
        expect = list(range(1, len(idx) + 1))
        if idx != expect:
            missing = sorted(set(range(1, max(idx) + 1)) - set(idx))
            extra = [i for i in idx if i < 1]
            what = (f"missing column(s) {[JOINT_COLUMN_FORMATS[attr].format(i) for i in missing]}" if missing
                    else f"bad joint number(s) {extra}")
            raise LogFormatError(f"{source}: inconsistent joint numbering in the {attr} columns: {what}")
    return found


def _log_from_columns(cols: Mapping[str, np.ndarray], source: str, meta: dict | None = None,
                      joint_names: Sequence[str] | None = None, time_resets: str = "error") -> Log:
    if "t_s" not in cols:
        raise LogFormatError(f"{source}: missing column 't_s'")
    groups = {a: _joint_group(cols, a, source) for a in JOINT_COLUMN_PATTERNS}
    if not groups["q_rad"]:
        raise LogFormatError(f"{source}: missing column 'q1_rad' (no joint position columns qK_rad)")
    n = len(groups["q_rad"])
    for attr in ("tau_Nm", "dq_rad_s", "q_ref_rad"):
        g = groups[attr]
        if attr == "tau_Nm" and not g:
            raise LogFormatError(f"{source}: missing column 'tau1_Nm' (no joint torque columns tauK_Nm)")
        if g and len(g) != n:
            fmt = JOINT_COLUMN_FORMATS[attr]
            if len(g) < n:
                raise LogFormatError(f"{source}: missing column '{fmt.format(len(g) + 1)}' "
                                     f"({n} position columns but {len(g)} {attr} columns)")
            raise LogFormatError(f"{source}: column '{fmt.format(n + 1)}' has no matching 'q{n + 1}_rad' "
                                 f"({n} position columns)")
    present = [c for c in X_REF_COLUMNS if c in cols]
    if present and len(present) != 4:
        missing = [c for c in X_REF_COLUMNS if c not in cols]
        raise LogFormatError(f"{source}: missing column '{missing[0]}' (x_ref needs all of {list(X_REF_COLUMNS)})")
    # Validate (names column and row) before building the arrays.
    used = {"t_s": cols["t_s"]}
    for attr, g in groups.items():
        for j in sorted(g):
            used[JOINT_COLUMN_FORMATS[attr].format(j)] = g[j]
    for c in present:
        used[c] = cols[c]
    t_s, starts = cols["t_s"], None
    if time_resets not in TIME_RESETS:
        raise ArgumentError(f"time_resets must be one of {', '.join(TIME_RESETS)}, got {time_resets!r}")
    if time_resets == "segment" and np.isfinite(t_s).all():
        t_s, resets = _split_time_resets(t_s)
        if len(resets) > 1:
            used["t_s"] = t_s
            starts = tuple(sorted(set(detect_segments(t_s)) | set(resets)))
            meta = dict(meta or {})
            meta["time_reset_rows"] = [k + 1 for k in resets[1:]]
    _check_finite_and_time(used, source)

    def stack(attr):
        g = groups[attr]
        return np.column_stack([g[j] for j in sorted(g)]) if g else None

    x_ref = np.column_stack([cols[c] for c in X_REF_COLUMNS]) if present else None
    if joint_names is None:  # a log written from a bag keeps its joint names in the sidecar's meta
        named = (meta or {}).get("joint_names")
        if isinstance(named, list) and len(named) == n and all(isinstance(x, str) for x in named):
            joint_names = named
    return Log(t_s=t_s, q_rad=stack("q_rad"), tau_Nm=stack("tau_Nm"), dq_rad_s=stack("dq_rad_s"),
               q_ref_rad=stack("q_ref_rad"), x_ref=x_ref, meta=meta or {}, segment_starts=starts,
               joint_names=None if joint_names is None else tuple(joint_names))


#: Longest control period [s] a log sidecar's ``control_period_s`` may give. ASSUMPTION: 0.1 s; a joint-torque
#: control loop runs at 10 Hz or faster (VELOCE at 1 kHz, industrial arms at 125 Hz .. 8 kHz, and the simulator
#: with the published gains diverges from 0.01 s on), so a larger value is a period in ms written as s.
MAX_CONTROL_PERIOD_S = 0.1


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _in_range(high: float):
    """A test: a number (not a bool) > 0 and <= ``high`` (NaN and infinities fail)."""
    return lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and 0 < v <= high


def _check_sidecar(meta: dict, sc: Path) -> None:
    """The settings a log sidecar gives (the keys :func:`veloce_pin.sim.experiment.run` writes), checked key by key
    when present: one :class:`LogFormatError` naming the sidecar and the key. The scenario (its payload), the
    encoder resolution and the model convention are read by the diagnosis' replay; the gains, the control period,
    the sub-steps, the engine, the rods and the plant file describe the run and must be values it could have had
    (the plant file by the plant file's own rules, :func:`veloce_pin.sim.plant.plant_config`). Other keys (notes,
    a trajectory, a column mapping) are the user's."""
    from veloce_pin.dynamics.settings import CONVENTIONS, FOREARM_MODES
    from veloce_pin.params import MAX_PARAMETER_MAGNITUDE
    from veloce_pin.sim.settings import ENGINES

    rules = {  # key: (test, what a valid value is)
        "scenario": (lambda v: v is None or (not isinstance(v, bool) and v in (1, 2)),
                     "a run of the paper's scenarios is 1 or 2 (a number), any other run has none (null)"),
        "encoder_counts_per_rev": (lambda v: v is None or (_is_int(v) and v >= 0),
                                   "the run's encoder resolution is an integer >= 0 counts per revolution (0: exact "
                                   "encoders, as a plant file's noise.encoder_counts_per_rev) or null (the model's)"),
        "kp_Nm_rad": (_in_range(MAX_PARAMETER_MAGNITUDE),
                      f"the run's proportional gain is a number > 0 and <= {MAX_PARAMETER_MAGNITUDE:g} N m/rad"),
        "kv_Nms_rad": (_in_range(MAX_PARAMETER_MAGNITUDE),
                       f"the run's derivative gain is a number > 0 and <= {MAX_PARAMETER_MAGNITUDE:g} N m s/rad"),
        "control_period_s": (_in_range(MAX_CONTROL_PERIOD_S),
                             f"the run's control period is a number > 0 and <= {MAX_CONTROL_PERIOD_S:g} s (in "
                             "seconds, not ms)"),
        "substeps": (lambda v: _is_int(v) and v >= 1, "the integrator's sub-steps per control period are an "
                                                       "integer >= 1"),
        "convention": (lambda v: isinstance(v, str) and v in CONVENTIONS,
                       f"the model convention is one of {', '.join(CONVENTIONS)}"),
        "engine": (lambda v: isinstance(v, str) and v in ENGINES, f"the engine is one of {', '.join(ENGINES)}"),
        "forearm": (lambda v: isinstance(v, str) and v in FOREARM_MODES,
                    f"the forearm rods are one of {', '.join(FOREARM_MODES)}"),
        "plant_file": (lambda v: isinstance(v, dict), "the run's plant file is a JSON object (plant-file keys)"),
    }
    for key, (ok, what) in rules.items():
        if key in meta and not ok(meta[key]):
            raise LogFormatError(f"{sc}: '{key}' is {meta[key]!r:.60}; {what}")
    if "plant_file" in meta:
        from veloce_pin.sim.plant import plant_config

        plant_config(meta["plant_file"], source=f"{sc}: 'plant_file'")


def _read_sidecar(path: Path) -> dict:
    sc = sidecar_path(path)
    if not sc.is_file():
        return {}
    meta = files.read_document(sc, "JSON sidecar", LogFormatError)
    if not isinstance(meta, dict):
        raise LogFormatError(f"{sc}: the sidecar must hold a JSON object, got {type(meta).__name__}")
    _check_sidecar(meta, sc)
    return meta


def read_log(path: str | os.PathLike, time_resets: str = "error") -> Log:
    """Read a CSV log in the project schema (and its ``.json`` sidecar if present).

    Raises LogFormatError for: missing columns, non-numeric or non-finite values (naming the column
    and the 1-based data row), non-increasing time (naming the row), inconsistent joint numbering.
    """
    path = Path(path)
    cols = read_csv_columns(path)
    return _log_from_columns(cols, str(path), _read_sidecar(path), time_resets=time_resets)


def read_csv_mapped(path: str | os.PathLike, mapping: Mapping[str, Any] | str | os.PathLike,
                    time_resets: str = "error") -> Log:
    """Read a user CSV whose columns have other names/units, through ``mapping`` (module doc).

    Each entry ``schema_column: your_column`` or ``schema_column: {column, scale=1, offset=0}``
    gives ``schema = scale * yours + offset``; patterns over the joints (``q{i}: "pos_{i-1}"``) are
    expanded by :func:`veloce_pin.measurement.mapping.expand_mapping`. Unmapped schema columns are read
    under their own name.
    """
    path = Path(path)
    m = load_mapping(mapping)
    by = "column mapping" if isinstance(mapping, Mapping) else str(mapping)
    raw = read_csv_columns(path)
    cols: dict[str, np.ndarray] = {}
    taken = set()
    for target, src, scale, offset in expand_mapping(m, list(raw), source=str(path), map_source=by):
        with np.errstate(over="ignore", invalid="ignore"):  # a non-finite result is refused by name and row
            cols[target] = scale * raw[src] + offset
        taken.add(src)
    for name, a in raw.items():
        if name not in cols and name not in taken:
            cols[name] = a
    meta = _read_sidecar(path)
    meta.setdefault("column_mapping", {k: v for k, v in m.items()})
    return _log_from_columns(cols, f"{path} (mapped by {by})", meta, time_resets=time_resets)


# ---------------------------------------------------------------------------------------------
# Franka Emika Panda, Gaz et al. 2019 (separate files)
_GAZ_FILES = {"t": "exciting_traj_time", "q": "exciting_traj_positions",
              "dq": "exciting_traj_velocity", "tau": "exciting_traj_torques"}


def _gaz_file(folder: Path, stem: str) -> Path | None:
    for ext in (".txt.gz", ".txt"):
        p = folder / (stem + ext)
        if p.is_file():
            return p
    return None


def is_panda_gaz2019_folder(path: str | os.PathLike) -> bool:
    """True if ``path`` is a folder holding the four files of the Gaz et al. 2019 format."""
    p = Path(path)
    return p.is_dir() and all(_gaz_file(p, s) is not None for s in _GAZ_FILES.values())


def load_panda_gaz2019(folder: str | os.PathLike, n_joints: int = 7) -> Log:
    """Load the Panda excitation log of Gaz et al. (2019) into a :class:`Log`.

    Files (``.txt`` or ``.txt.gz``): ``exciting_traj_time`` (N time stamps [s]),
    ``exciting_traj_positions`` [rad], ``exciting_traj_velocity`` [rad/s], ``exciting_traj_torques``
    [N m], one value per line, ``n_joints`` lines per sample. The measured velocity goes in
    ``dq_rad_s``. Samples whose time stamp repeats the previous one are NOT dropped silently: a
    non-increasing time raises LogFormatError naming the row.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise LogFormatError(f"{folder}: not a folder (expected the Panda gaz2019 files)")
    arrays = {}
    for key, stem in _GAZ_FILES.items():
        p = _gaz_file(folder, stem)
        if p is None:
            raise LogFormatError(f"{folder}: missing file '{stem}.txt[.gz]'")
        try:
            with warnings.catch_warnings():  # an empty file: refused below with the sample count, not warned
                warnings.simplefilter("ignore", UserWarning)
                arrays[key] = np.loadtxt(p, dtype=float).ravel()
        except ValueError as exc:
            raise LogFormatError(f"{p}: not a column of numbers: {exc}") from exc
        except (OSError, EOFError) as exc:  # a damaged .gz (gzip.BadGzipFile is an OSError) or an unreadable file
            raise LogFormatError(f"{p}: cannot read ({' '.join(str(exc).split()) or type(exc).__name__})") from None
    N = arrays["t"].size
    for key in ("q", "dq", "tau"):
        a = arrays[key]
        if a.size != N * n_joints:
            raise LogFormatError(f"{folder}: '{_GAZ_FILES[key]}' has {a.size} values, expected "
                                 f"{N} samples x {n_joints} joints = {N * n_joints}")
        arrays[key] = a.reshape(N, n_joints)
    names = {"q": "q{}_rad", "dq": "dq{}_rad_s", "tau": "tau{}_Nm"}
    cols = {"t_s": arrays["t"]}
    for key, fmt in names.items():
        for j in range(n_joints):
            cols[fmt.format(j + 1)] = arrays[key][:, j]
    _check_finite_and_time(cols, str(folder))
    meta = {"robot": "franka_emika_panda", "source": "Gaz et al. 2019, RA-L (FrankaEmikaPandaDynModel)",
            "format": "panda-gaz2019", "folder": str(folder)}
    return Log(t_s=arrays["t"], q_rad=arrays["q"], tau_Nm=arrays["tau"], dq_rad_s=arrays["dq"], meta=meta)


def load_log(path: str | os.PathLike, mapping: Mapping[str, Any] | str | os.PathLike | None = None,
             joints: Sequence[str] | str | None = None, topic: str | None = None,
             joint_names: Sequence[str] | None = None, time_resets: str = "error") -> Log:
    """Read a log in any known format, detected by content (module doc, "Logs as they come").

    ``mapping``: a column mapping for a CSV with other column names (``--map``; CSV only).
    ``topic``: the JointState topic of a ROS bag (``--topic``; needed when the bag has several).
    ``joint_names``: the model's joint names (a URDF's), used to order a bag's joints by name and to
    resolve joint names in ``joints``. ``joints``: the ``--joints`` selection
    (:func:`veloce_pin.measurement.mapping.parse_joint_selection`), stored as ``Log.scored_joints``.
    ``time_resets`` (:data:`TIME_RESETS`): ``"error"`` (default: a time stamp before the previous one is
    an error naming the row, as for any broken log) or ``"segment"`` (runs concatenated in one file,
    each with its own clock: every backward jump starts a segment, module doc).
    Every failure is one LogFormatError (or ArgumentError for a bad option) line.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ArgumentError(f"load_log: path must be the path of a log file or folder (str or os.PathLike), got "
                            f"{type(path).__name__} {path!r:.60}")
    if topic is not None and not isinstance(topic, str):
        raise ArgumentError(f"topic must be a ROS topic name (str) or None, got {type(topic).__name__} {topic!r:.60}")
    p = Path(path)
    fmt = detect_format(p)
    if mapping is not None and fmt != "text":
        raise ArgumentError(f"--map applies to CSV logs; {p} is a {fmt} log")
    if topic is not None and fmt not in ("rosbag2", "mcap", "sqlite", "rosbag1"):
        raise ArgumentError(f"--topic applies to ROS bags; {p} is a {fmt} log")
    if fmt == "panda-gaz2019":
        log = load_panda_gaz2019(p)
    elif fmt == "npz":
        cols, meta = read_flobaroid_npz(p)
        log = _log_from_columns(cols, str(p), meta, time_resets=time_resets)
    elif fmt in ("rosbag2", "mcap", "sqlite", "rosbag1"):
        from veloce_pin.measurement.rosbag import read_joint_state_bag

        cols, meta = read_joint_state_bag(p, topic=topic, joint_names=joint_names)
        log = _log_from_columns(cols, f"{p} ({meta['topic']})", meta, joint_names=meta["joint_names"],
                                time_resets=time_resets)
    elif mapping is not None:
        log = read_csv_mapped(p, mapping, time_resets=time_resets)
    else:
        log = read_log(p, time_resets=time_resets)
    if joints is not None:
        names = joint_names if joint_names is not None else log.joint_names
        log = log.with_scored_joints(parse_joint_selection(joints, log.n_joints, names))
    return log


def load_any(path: str | os.PathLike, mapping: Mapping[str, Any] | str | os.PathLike | None = None) -> Log:
    """:func:`load_log` without the options (kept for existing callers)."""
    return load_log(path, mapping=mapping)


__all__ = ["Log", "write_log", "read_log", "read_csv_mapped", "load_mapping", "load_panda_gaz2019",
           "is_panda_gaz2019_folder", "load_any", "load_log", "concatenate_logs", "detect_segments",
           "SEGMENT_GAP_STEPS", "TIME_RESETS", "sidecar_path", "X_REF_COLUMNS"]
