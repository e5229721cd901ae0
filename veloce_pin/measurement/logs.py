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

Real Panda log
--------------
:func:`load_panda_gaz2019` reads the separate-files format of the Franka Emika Panda excitation log
of Gaz et al. (2019): ``exciting_traj_{time,positions,velocity,torques}.txt[.gz]``.
"""

from __future__ import annotations

import csv
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from veloce_pin import files
from veloce_pin.exceptions import LogFormatError

X_REF_COLUMNS = ("x_ref_m", "y_ref_m", "z_ref_m", "alpha_ref_rad")

# Joint-indexed column groups: regex -> Log attribute.
_GROUPS = {
    "q_rad": re.compile(r"^q(\d+)_rad$"),
    "tau_Nm": re.compile(r"^tau(\d+)_Nm$"),
    "dq_rad_s": re.compile(r"^dq(\d+)_rad_s$"),
    "q_ref_rad": re.compile(r"^qref(\d+)_rad$"),
}
_GROUP_FMT = {"q_rad": "q{}_rad", "tau_Nm": "tau{}_Nm", "dq_rad_s": "dq{}_rad_s", "q_ref_rad": "qref{}_rad"}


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
    """

    t_s: np.ndarray
    q_rad: np.ndarray
    tau_Nm: np.ndarray
    dq_rad_s: np.ndarray | None = None
    q_ref_rad: np.ndarray | None = None
    x_ref: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        t = np.asarray(self.t_s, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise LogFormatError(f"t_s must be a 1-D array of at least 2 samples, got shape {t.shape}")
        object.__setattr__(self, "t_s", t)
        N = t.size
        q = np.asarray(self.q_rad, dtype=float)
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
            a = np.asarray(val, dtype=float)
            if a.shape != (N, width):
                raise LogFormatError(f"{name} must have shape ({N}, {width}), got {a.shape}")
            object.__setattr__(self, name, a)
        object.__setattr__(self, "meta", dict(self.meta or {}))
        _check_finite_and_time(self._columns(), source="log")

    @property
    def n_joints(self) -> int:
        return self.q_rad.shape[1]

    @property
    def n_samples(self) -> int:
        return self.t_s.size

    def _columns(self) -> dict[str, np.ndarray]:
        """Schema column name -> (N,) array, in the canonical CSV order."""
        cols: dict[str, np.ndarray] = {"t_s": self.t_s}
        for attr in ("q_rad", "tau_Nm", "dq_rad_s", "q_ref_rad"):
            a = getattr(self, attr)
            if a is None:
                continue
            for j in range(a.shape[1]):
                cols[_GROUP_FMT[attr].format(j + 1)] = a[:, j]
        if self.x_ref is not None:
            for k, name in enumerate(X_REF_COLUMNS):
                cols[name] = self.x_ref[:, k]
        return cols

    def slice(self, start: int, stop: int) -> "Log":
        """Samples ``start:stop`` as a new Log (same meta)."""
        kw = {a: (None if getattr(self, a) is None else getattr(self, a)[start:stop])
              for a in ("t_s", "q_rad", "tau_Nm", "dq_rad_s", "q_ref_rad", "x_ref")}
        return Log(meta=dict(self.meta), **kw)


def _check_finite_and_time(cols: Mapping[str, np.ndarray], source: str) -> None:
    """Raise LogFormatError naming the column and 1-based data row of the first NaN/inf, and the
    first row where time does not increase."""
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
            f"(t = {float(t[k + 1]):.9g} s after {float(t[k]):.9g} s at row {k + 1})")



def sidecar_path(path: str | os.PathLike) -> Path:
    """``LOG.csv`` -> ``LOG.csv.json`` (the run's settings)."""
    return Path(str(path) + ".json")


def write_log(path: str | os.PathLike, log: Log) -> Path:
    """Write ``log`` as CSV (17 significant digits: exact float round trip) plus the JSON sidecar.

    Both files are written atomically (:func:`veloce_pin.files.write_text`: a temporary file in the
    target folder, then renamed), so a crash never leaves a half-written log. Returns the CSV path.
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
    files.write_text(sidecar_path(path), meta_text + "\n")
    files.write_text(path, "\n".join(lines) + "\n")
    return path


def _json_default(o: Any):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(f"{type(o).__name__} is not JSON-serialisable")


def _read_csv_columns(path: Path) -> dict[str, np.ndarray]:
    """Read a headed CSV into name -> float column; errors name the column and 1-based data row."""
    if not path.is_file():
        raise LogFormatError(f"{path}: no such log file")
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        try:
            header = next(reader)
        except StopIteration:
            raise LogFormatError(f"{path}: empty file (no header row)") from None
        header = [h.strip() for h in header]
        if len(set(header)) != len(header):
            dup = sorted({h for h in header if header.count(h) > 1})
            raise LogFormatError(f"{path}: duplicate column(s) {dup} in the header")
        rows = [r for r in reader if r and any(c.strip() for c in r)]
    if not rows:
        raise LogFormatError(f"{path}: no data rows")
    m = len(header)
    for i, r in enumerate(rows):
        if len(r) != m:
            raise LogFormatError(f"{path}: data row {i + 1} has {len(r)} fields, the header has {m}")
    cols: dict[str, np.ndarray] = {}
    for c, name in enumerate(header):
        vals = np.empty(len(rows))
        for i, r in enumerate(rows):
            s = r[c].strip()
            try:
                vals[i] = float(s)
            except ValueError:
                raise LogFormatError(f"{path}: column '{name}', data row {i + 1}: '{s}' is not a number") from None
        cols[name] = vals
    return cols


def _joint_group(cols: Mapping[str, np.ndarray], attr: str, source: str) -> dict[int, np.ndarray]:
    pat = _GROUPS[attr]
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
            what = (f"missing column(s) {[_GROUP_FMT[attr].format(i) for i in missing]}" if missing
                    else f"bad joint number(s) {extra}")
            raise LogFormatError(f"{source}: inconsistent joint numbering in the {attr} columns: {what}")
    return found


def _log_from_columns(cols: Mapping[str, np.ndarray], source: str, meta: dict | None = None) -> Log:
    if "t_s" not in cols:
        raise LogFormatError(f"{source}: missing column 't_s'")
    groups = {a: _joint_group(cols, a, source) for a in _GROUPS}
    if not groups["q_rad"]:
        raise LogFormatError(f"{source}: missing column 'q1_rad' (no joint position columns qK_rad)")
    n = len(groups["q_rad"])
    for attr in ("tau_Nm", "dq_rad_s", "q_ref_rad"):
        g = groups[attr]
        if attr == "tau_Nm" and not g:
            raise LogFormatError(f"{source}: missing column 'tau1_Nm' (no joint torque columns tauK_Nm)")
        if g and len(g) != n:
            fmt = _GROUP_FMT[attr]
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
            used[_GROUP_FMT[attr].format(j)] = g[j]
    for c in present:
        used[c] = cols[c]
    _check_finite_and_time(used, source)

    def stack(attr):
        g = groups[attr]
        return np.column_stack([g[j] for j in sorted(g)]) if g else None

    x_ref = np.column_stack([cols[c] for c in X_REF_COLUMNS]) if present else None
    return Log(t_s=cols["t_s"], q_rad=stack("q_rad"), tau_Nm=stack("tau_Nm"), dq_rad_s=stack("dq_rad_s"),
               q_ref_rad=stack("q_ref_rad"), x_ref=x_ref, meta=meta or {})


def _read_sidecar(path: Path) -> dict:
    sc = sidecar_path(path)
    if not sc.is_file():
        return {}
    try:
        meta = json.loads(sc.read_text())
    except json.JSONDecodeError as exc:
        raise LogFormatError(f"{sc}: invalid JSON sidecar: {exc}") from exc
    if not isinstance(meta, dict):
        raise LogFormatError(f"{sc}: the sidecar must hold a JSON object, got {type(meta).__name__}")
    return meta


def read_log(path: str | os.PathLike) -> Log:
    """Read a CSV log in the project schema (and its ``.json`` sidecar if present).

    Raises LogFormatError for: missing columns, non-numeric or non-finite values (naming the column
    and the 1-based data row), non-increasing time (naming the row), inconsistent joint numbering.
    """
    path = Path(path)
    cols = _read_csv_columns(path)
    return _log_from_columns(cols, str(path), _read_sidecar(path))


def load_mapping(mapping: Mapping[str, Any] | str | os.PathLike) -> dict[str, Any]:
    """A column mapping as a dict, from a dict or from a JSON/YAML file (see the module doc)."""
    if isinstance(mapping, Mapping):
        return dict(mapping)
    p = Path(mapping)
    if not p.is_file():
        raise LogFormatError(f"{p}: no such mapping file")
    text = p.read_text()
    try:
        if p.suffix.lower() == ".json":
            m = json.loads(text)
        else:
            import yaml
            m = yaml.safe_load(text)
    except Exception as exc:  # JSON or YAML syntax error
        raise LogFormatError(f"{p}: cannot parse the column mapping: {exc}") from exc
    if not isinstance(m, dict):
        raise LogFormatError(f"{p}: the column mapping must be a mapping of schema column -> your column")
    return m


def read_csv_mapped(path: str | os.PathLike, mapping: Mapping[str, Any] | str | os.PathLike) -> Log:
    """Read a user CSV whose columns have other names/units, through ``mapping`` (module doc).

    Each entry ``schema_column: your_column`` or ``schema_column: {column, scale=1, offset=0}``
    gives ``schema = scale * yours + offset``. Unmapped schema columns are read under their own name.
    """
    path = Path(path)
    m = load_mapping(mapping)
    raw = _read_csv_columns(path)
    cols: dict[str, np.ndarray] = {}
    taken = set()
    for target, spec in m.items():
        if isinstance(spec, str):
            src, scale, offset = spec, 1.0, 0.0
        elif isinstance(spec, Mapping) and "column" in spec:
            src = spec["column"]
            try:
                scale = float(spec.get("scale", 1.0))
                offset = float(spec.get("offset", 0.0))
            except (TypeError, ValueError):
                raise LogFormatError(f"mapping entry '{target}': scale/offset must be numbers") from None
        else:
            raise LogFormatError(f"mapping entry '{target}': expected a column name or {{column, scale, offset}}")
        if src not in raw:
            raise LogFormatError(f"{path}: missing column '{src}' (mapped to '{target}')")
        cols[target] = scale * raw[src] + offset
        taken.add(src)
    for name, a in raw.items():
        if name not in cols and name not in taken:
            cols[name] = a
    meta = _read_sidecar(path)
    meta.setdefault("column_mapping", {k: v for k, v in m.items()})
    return _log_from_columns(cols, f"{path} (mapped)", meta)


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
            arrays[key] = np.loadtxt(p, dtype=float).ravel()
        except ValueError as exc:
            raise LogFormatError(f"{p}: not a column of numbers: {exc}") from exc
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


def load_any(path: str | os.PathLike, mapping: Mapping[str, Any] | str | os.PathLike | None = None) -> Log:
    """A folder in the Panda gaz2019 format, a mapped CSV (if ``mapping``), or a schema CSV."""
    p = Path(path)
    if p.is_dir():
        if is_panda_gaz2019_folder(p):
            return load_panda_gaz2019(p)
        raise LogFormatError(f"{p}: a folder but not in the Panda gaz2019 format "
                             f"(needs {', '.join(s + '.txt[.gz]' for s in _GAZ_FILES.values())})")
    if mapping is not None:
        return read_csv_mapped(p, mapping)
    return read_log(p)


__all__ = ["Log", "write_log", "read_log", "read_csv_mapped", "load_mapping", "load_panda_gaz2019",
           "is_panda_gaz2019_folder", "load_any", "sidecar_path", "X_REF_COLUMNS"]

