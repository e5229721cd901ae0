"""Robust reading of logs as they come: format detection by content, text decoding, FloBaRoID ``.npz``.

:func:`detect_format` looks at the bytes, never at the file name alone:

* a folder: a ROS 2 bag (``metadata.yaml`` beside ``.db3`` / ``.mcap`` files) or the Panda gaz2019
  folder (:func:`veloce_pin.measurement.logs.is_panda_gaz2019_folder`);
* a file starting with the zip magic ``PK\\x03\\x04``: a numpy ``.npz`` archive (FloBaRoID layout);
* ``SQLite format 3\\0``: a ROS 2 bag's sqlite3 storage file (``.db3``), read through its folder;
* ``\\x89MCAP0\\r\\n``: an MCAP file (ROS 2 bag storage);
* ``#ROSBAG V2.0``: a ROS 1 bag;
* anything else: text, decoded as UTF-8 (a byte-order mark is stripped); bytes that are not UTF-8
  give one line naming the file and the formats known (:data:`KNOWN_FORMATS`).

:func:`read_text_table` splits a headed text table on its separator: ``,`` is the project's; ``;``
and a tab are sniffed from the header line and accepted (the separator used is returned, so a
report can say so); a header with none of them but with blanks gives one line saying which
separator was found and which is expected.

:func:`read_flobaroid_npz` reads the ``.npz`` layout of the FloBaRoID identification toolkit:
``times`` (N,) [s] (UNIX epoch stamps, possibly non-uniform), ``positions`` (N, n) [rad],
``velocities`` (N, n) [rad/s], ``accelerations`` (N, n) [rad/s^2], ``torques`` (N, n) [N m], and
optionally ``target_positions`` (N, n) [rad]. Times are re-based to start at 0 (the epoch of the
first sample goes in the meta as ``t0_unix_s``); the measured velocities are the Log's ``dq_rad_s``
and the target positions its ``q_ref_rad``. The measured accelerations are not used: every
estimator differentiates the filtered signals itself (:mod:`veloce_pin.measurement.signals`), so
both sides of the model see one filter.
"""

from __future__ import annotations

import csv
import io
import os
import zipfile
from pathlib import Path

import numpy as np

from veloce_pin.exceptions import LogFormatError

__all__ = ["KNOWN_FORMATS", "detect_format", "read_text", "read_text_table", "sniff_separator", "parse_number",
           "read_flobaroid_npz", "unknown_format_error"]

#: The formats :func:`veloce_pin.measurement.logs.load_log` reads, for the one-line error message.
KNOWN_FORMATS = ("project CSV (t_s, q1_rad, ..., tau1_Nm, ...), mapped CSV (--map), FloBaRoID .npz, "
                 "ROS 2 bag (.db3 folder / .mcap), ROS 1 .bag, Panda gaz2019 folder")

_MAGIC = (
    (b"PK\x03\x04", "npz"),
    (b"SQLite format 3\x00", "sqlite"),
    (b"\x89MCAP0\r\n", "mcap"),
    (b"#ROSBAG V2.0", "rosbag1"),
)
_SEPARATORS = {",": "comma", ";": "semicolon", "\t": "tab"}


def unknown_format_error(path: str | os.PathLike, why: str) -> LogFormatError:
    """The one-line error for a file no reader takes: the file, why, and the formats known."""
    return LogFormatError(f"{path}: {why}; known formats: {KNOWN_FORMATS}")


def detect_format(path: str | os.PathLike) -> str:
    """The format of ``path`` by content: ``"rosbag2"``, ``"panda-gaz2019"``, ``"npz"``, ``"sqlite"``,
    ``"mcap"``, ``"rosbag1"`` or ``"text"`` (module doc). A missing path raises LogFormatError."""
    p = Path(path)
    if p.is_dir():
        from veloce_pin.measurement.logs import is_panda_gaz2019_folder

        if (p / "metadata.yaml").is_file() or any(p.glob("*.db3")) or any(p.glob("*.mcap")):
            return "rosbag2"
        if is_panda_gaz2019_folder(p):
            return "panda-gaz2019"
        if any(p.glob("exciting_traj_*.txt*")):  # some of the Panda files: name the ones missing
            return "panda-gaz2019"
        raise unknown_format_error(p, "a folder that is neither a ROS 2 bag (metadata.yaml, .db3/.mcap) nor a "
                                      "Panda gaz2019 folder (exciting_traj_{time,positions,velocity,torques}.txt)")
    if not p.is_file():
        raise LogFormatError(f"{p}: no such log file")
    with open(p, "rb") as fh:
        head = fh.read(16)
    for magic, name in _MAGIC:
        if head.startswith(magic):
            return name
    return "text"


def read_text(path: str | os.PathLike, what: str = "log") -> str:
    """The text of ``path`` decoded as UTF-8 with a byte-order mark stripped; binary or non-UTF-8 bytes
    raise one LogFormatError line naming the file, the byte offset and the formats known."""
    p = Path(path)
    data = p.read_bytes()
    if b"\x00" in data[:4096]:
        raise unknown_format_error(p, f"binary content (NUL bytes), not a text {what}")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise unknown_format_error(p, f"not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})") from None


def parse_number(text: str) -> float:
    """One field of a text table as a float: :func:`float` for plain ASCII notation (``-1.5e-3``, ``nan``, ``inf``:
    the callers refuse non-finite values by name), ValueError for what ``float`` also takes but no log holds, digit-
    group underscores (``1_0`` is 10) and non-ASCII digits (Arabic-Indic, full-width)."""
    if not text.isascii() or "_" in text:
        raise ValueError(f"not a plain number: {text!r}")
    return float(text)


def sniff_separator(header_line: str) -> str:
    """The separator of a header line among ``,`` ``;`` and tab: the most frequent one, "" when none occurs."""
    counts = {s: header_line.count(s) for s in _SEPARATORS}
    best = max(counts, key=lambda s: counts[s])
    return best if counts[best] > 0 else ""


def read_text_table(path: str | os.PathLike) -> tuple[list[str], list[list[str]], str]:
    """(header, data rows, separator) of a headed text table (module doc); blank lines are skipped.

    The separator is sniffed from the header line among ``,`` ``;`` and tab (``,`` expected). A header
    without any of them but with blanks (a space-separated table) raises one line saying so.
    """
    p = Path(path)
    text = read_text(p)
    lines = text.splitlines()
    first = next((ln for ln in lines if ln.strip()), None)
    if first is None:
        raise LogFormatError(f"{p}: empty file (no header row)")
    if first.lstrip().startswith("#"):
        raise LogFormatError(f"{p}: the first line is a '#' comment; a log's first line is its header (the column "
                             f"names), and comment lines are not read")
    sep = sniff_separator(first)
    if not sep:
        if len(first.split()) > 1:
            raise LogFormatError(f"{p}: the header row is separated by blanks; expected the separator ',' "
                                 f"(';' and tab are also accepted)")
        sep = ","
    reader = csv.reader(io.StringIO(text, newline=""), delimiter=sep)
    header, *rows = [r for r in reader if r and any(c.strip() for c in r)]  # the header: the first non-blank row
    return [h.strip() for h in header], rows, sep


#: FloBaRoID ``.npz`` arrays (N, n) read, and the schema columns they give (besides ``times`` -> ``t_s``)
_NPZ_GROUPS = {"positions": "q{}_rad", "torques": "tau{}_Nm", "velocities": "dq{}_rad_s",
               "target_positions": "qref{}_rad"}


def _npz_floats(z, key: str, p: Path) -> np.ndarray:
    """Array ``key`` of the open ``.npz`` ``z`` as floats; LogFormatError naming the file and the key unless it holds
    real numbers (integer or floating point: not bool, complex, text or objects)."""
    try:
        a = np.asarray(z[key])
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:  # an object array, a damaged member
        raise LogFormatError(f"{p}: '{key}' is not a readable numeric array ({exc})") from None
    if a.dtype.kind not in "iuf":
        raise LogFormatError(f"{p}: '{key}' is not numeric (dtype {a.dtype}): integer or floating-point values "
                             f"expected")
    return a.astype(float)


def read_flobaroid_npz(path: str | os.PathLike) -> tuple[dict[str, np.ndarray], dict]:
    """Schema columns (``t_s``, ``qK_rad``, ``dqK_rad_s``, ``tauK_Nm``, ``qrefK_rad``) and meta of a
    FloBaRoID ``.npz`` (module doc), read with ``numpy.load(allow_pickle=False)``; the arrays used must hold
    real numbers (integer or floating point)."""
    p = Path(path)
    try:
        z = np.load(p, allow_pickle=False)
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
        raise unknown_format_error(p, f"a zip archive but not a readable numpy .npz ({exc})") from None
    with z:
        keys = sorted(z.files)
        need = ("times", "positions", "torques")
        missing = [k for k in need if k not in keys]
        if missing:
            raise LogFormatError(f"{p}: .npz without key(s) {missing} (FloBaRoID layout: times, positions, "
                                 f"velocities, accelerations, torques); keys found: {keys}")
        arrays = {k: _npz_floats(z, k, p) for k in ("times", *_NPZ_GROUPS) if k in keys}
    t = arrays["times"].ravel()
    if t.size < 2:
        raise LogFormatError(f"{p}: 'times' has {t.size} sample(s), at least 2 are needed")
    q = arrays["positions"]
    if q.ndim != 2 or q.shape[0] != t.size:
        raise LogFormatError(f"{p}: 'positions' has shape {q.shape}, expected ({t.size}, n) like 'times'")
    n = q.shape[1]
    cols: dict[str, np.ndarray] = {"t_s": t - t[0]}
    for key, fmt in _NPZ_GROUPS.items():
        if key not in arrays:
            continue
        a = arrays[key]
        if a.shape != (t.size, n):
            raise LogFormatError(f"{p}: '{key}' has shape {a.shape}, expected ({t.size}, {n}) like 'positions'")
        for j in range(n):
            cols[fmt.format(j + 1)] = a[:, j]
    meta = {"format": "flobaroid-npz", "file": str(p), "t0_unix_s": float(t[0]), "npz_keys": keys}
    return cols, meta
