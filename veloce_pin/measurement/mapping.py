"""Column mappings (``--map``) and joint selections (``--joints``).

A mapping takes schema columns (``t_s``, ``qK_rad``, ``tauK_Nm``, ``dqK_rad_s``, ``qrefK_rad``,
``x_ref_m`` ...) from the columns of your CSV, ``schema = scale * yours + offset``. An entry is

* per column: ``q1_rad: "pos_j1"`` or ``q1_rad: {column: "pos_j1_deg", scale: 0.017453292519943295,
  offset: 0.0}``;
* a pattern over the joints: a key holding ``{i}`` (the joint number, from 1), a column holding ``{i}``
  or ``{i-1}`` / ``{i+2}`` (any integer shift), e.g. ``q{i}: "pos_{i-1}"`` or
  ``tau{i}_Nm: {column: "effort_{i}", scale: -1.0}``. ``scale`` (finite, not zero) and ``offset`` (finite) are
  numbers or lists with one number per joint. The pattern expands for i = 1, 2, ... as long as the column
  exists in the CSV, or exactly up to the top-level ``n_joints: N`` when given (then a missing column is an
  error).

Short keys are accepted: ``t`` (``t_s``), ``qK`` (``qK_rad``), ``dqK`` (``dqK_rad_s``), ``tauK``
(``tauK_Nm``), ``qrefK`` (``qrefK_rad``). A per-column entry wins over a pattern for the same schema
column; two per-column entries (or two patterns) of one schema column, e.g. ``q1`` and ``q1_rad``, are an error.
A key that is not a schema column is an error (it would be read into nothing). One column of your CSV read into two
schema columns (``q{i}: "pos_{i-1}"`` and ``tau{i}: "pos_{i-1}"``, a copy-paste slip: the torques would be the
angles) is an error naming both entries.

A joint selection (``--joints 1-6``, ``--joints 1 2 4``, ``--joints a1 a2`` with joint names) is
resolved by :func:`parse_joint_selection` to 0-based joint indices.
"""

from __future__ import annotations

import math
import numbers
import os
import re
from pathlib import Path
from typing import Any, Mapping, Sequence

from veloce_pin import files
from veloce_pin.exceptions import ArgumentError, LogFormatError

__all__ = ["load_mapping", "expand_mapping", "parse_joint_selection", "MappedColumn"]

MappedColumn = tuple[str, str, float, float]  # (schema column, your column, scale, offset)

_SHORT = {"t": "t_s"}
_SHORT_GROUPS = ((re.compile(r"^qref(\d+|\{i\})$"), "qref{}_rad"), (re.compile(r"^dq(\d+|\{i\})$"), "dq{}_rad_s"),
                 (re.compile(r"^tau(\d+|\{i\})$"), "tau{}_Nm"), (re.compile(r"^q(\d+|\{i\})$"), "q{}_rad"))
_SHIFT = re.compile(r"\{i\s*([+-]\s*\d+)?\}")


def load_mapping(mapping: Mapping[str, Any] | str | os.PathLike) -> dict[str, Any]:
    """A column mapping as a dict, from a dict or from a JSON/YAML file (module doc)."""
    if isinstance(mapping, Mapping):
        return dict(mapping)
    p = Path(mapping)
    if not p.is_file():
        raise LogFormatError(f"{p}: no such mapping file")
    m = files.read_document(p, "column mapping", LogFormatError)
    if not isinstance(m, dict):
        raise LogFormatError(f"{p}: the column mapping must be a mapping of schema column -> your column")
    return m


def _canonical(key: str) -> str:
    key = str(key).strip()
    if key in _SHORT:
        return _SHORT[key]
    for pat, fmt in _SHORT_GROUPS:
        m = pat.match(key)
        if m:
            return fmt.format(m.group(1))
    return key


def _check_target(where: str, key: str, target: str) -> None:
    """LogFormatError unless ``target`` (the canonical ``key``, ``{i}`` for a pattern) is a column of the log
    schema."""
    from veloce_pin.measurement.logs import JOINT_COLUMN_FORMATS, JOINT_COLUMN_PATTERNS, X_REF_COLUMNS

    col = target.replace("{i}", "1")
    if col == "t_s" or col in X_REF_COLUMNS or any(pat.match(col) for pat in JOINT_COLUMN_PATTERNS.values()):
        return
    valid = ", ".join(["t_s", *(f.format("K") for f in JOINT_COLUMN_FORMATS.values()), *X_REF_COLUMNS])
    read = "" if target == str(key).strip() else f" (read as '{target}')"
    raise LogFormatError(f"{where}: not a column of the log schema{read}; valid: {valid} (K = 1, 2, ... or {{i}} "
                         f"for a pattern; short keys t, qK, dqK, tauK, qrefK)")


def _spec(where: str, spec: Any) -> tuple[str, Any, Any]:
    if isinstance(spec, str):
        return spec, 1.0, 0.0
    if (isinstance(spec, Mapping) and isinstance(spec.get("column"), str)
            and set(spec) <= {"column", "scale", "offset"}):
        return spec["column"], spec.get("scale", 1.0), spec.get("offset", 0.0)
    raise LogFormatError(f"{where}: expected a column name or {{column, scale, offset}}, got {spec!r}")


def _number(where: str, what: str, v: Any, j: int | None) -> float:
    at = ""
    if isinstance(v, (list, tuple)):
        if j is None:
            raise LogFormatError(f"{where}: a list of {what}s needs a pattern over the joints")
        if j - 1 >= len(v):
            raise LogFormatError(f"{where}: {len(v)} {what}s for joint {j}")
        v, at = v[j - 1], f" (joint {j})"
    if isinstance(v, str):  # YAML 1.1 (PyYAML) reads 1e-3 as text
        try:
            v = float(v)
        except ValueError:
            pass
    if (not isinstance(v, numbers.Real) or isinstance(v, bool) or not math.isfinite(v)
            or (what == "scale" and v == 0)):
        rule = "a finite non-zero number" if what == "scale" else "a finite number"
        raise LogFormatError(f"{where}: {what} {v!r}{at} is not {rule}")
    return float(v)


def _fill(template: str, i: int) -> str:
    return _SHIFT.sub(lambda m: str(i + int(m.group(1).replace(" ", "") if m.group(1) else 0)), template)


def expand_mapping(mapping: Mapping[str, Any], columns: Sequence[str], source: str = "log",
                   map_source: str = "column mapping") -> list[MappedColumn]:
    """The mapping's entries as (schema column, your column, scale, offset), patterns expanded over
    the joints against the CSV's ``columns`` (module doc). A key that is not a schema column, a scale or offset
    that is not a finite number (or a zero scale) and a missing column raise LogFormatError naming ``map_source``
    (the mapping file) and the entry."""
    have = set(columns)
    n_fixed = mapping.get("n_joints")
    if n_fixed is not None and (not isinstance(n_fixed, int) or isinstance(n_fixed, bool) or n_fixed < 1):
        raise LogFormatError(f"{map_source}: mapping entry 'n_joints': expected a positive integer, got {n_fixed!r}")
    explicit: dict[str, MappedColumn] = {}
    patterned: dict[str, MappedColumn] = {}
    owner: dict[str, str] = {}  # schema column (or pattern) -> the one key that maps it
    entry: dict[str, str] = {}  # expanded schema column -> the key that maps it
    for key, spec in mapping.items():
        if key == "n_joints":
            continue
        where = f"{map_source}: mapping entry '{key}'"
        target = _canonical(key)
        _check_target(where, key, target)
        src, scale, offset = _spec(where, spec)
        first = owner.setdefault(target, key)
        if first != key:  # a short key and its long form: the later entry would replace the earlier silently
            raise LogFormatError(f"{map_source}: mapping entries '{first}' and '{key}' both map the schema column "
                                 f"'{target}' (one entry per column)")
        if "{i" not in target:
            if _SHIFT.search(src):
                raise LogFormatError(f"{where}: the column '{src}' has {{i}} but the key has not")
            if src not in have:
                raise LogFormatError(f"{source}: missing column '{src}' (mapped to '{target}' by {map_source})")
            explicit[target] = (target, src, _number(where, "scale", scale, None),
                                _number(where, "offset", offset, None))
            entry[target] = key
            continue
        if not _SHIFT.search(src):
            raise LogFormatError(f"{where}: a pattern key needs {{i}} (or {{i-1}}...) in its column")
        i = 1
        while n_fixed is None or i <= n_fixed:
            col = _fill(src, i)
            if col not in have:
                if n_fixed is not None or i == 1:
                    raise LogFormatError(f"{source}: missing column '{col}' (pattern '{key}: {src}', joint {i}) "
                                         f"named by {map_source}")
                break
            tgt = _fill(target, i)
            patterned[tgt] = (tgt, col, _number(where, "scale", scale, i), _number(where, "offset", offset, i))
            entry.setdefault(tgt, key)  # a per-column entry wins over a pattern (module doc)
            i += 1
        for what, v in (("scale", scale), ("offset", offset)):  # one value per joint, no more
            if isinstance(v, (list, tuple)) and len(v) != i - 1:
                raise LogFormatError(f"{where}: {len(v)} {what}s for the {i - 1} joint(s) the pattern expands to "
                                     f"(one per joint)")
    patterned.update(explicit)
    reader: dict[str, str] = {}  # your column -> the schema column that reads it
    for tgt, src, _, _ in patterned.values():  # one column of yours is one quantity (module doc)
        first = reader.setdefault(src, tgt)
        if first != tgt:
            a, b = (f"'{entry[c]}'" + ("" if entry[c] == c else f" ({c})") for c in (first, tgt))
            raise LogFormatError(f"{map_source}: mapping entries {a} and {b} both read the column '{src}' of "
                                 f"{source}: one column is one quantity (a copy-paste slip?)")
    return list(patterned.values())


def parse_joint_selection(specs: Sequence[str] | str | None, n_joints: int,
                          joint_names: Sequence[str] | None = None) -> tuple[int, ...] | None:
    """0-based joint indices of a ``--joints`` selection, sorted, or None for all joints.

    Each item is a 1-based joint number (``3``), a range (``1-6``), a comma list (``1,2,4``) or a joint
    name from ``joint_names`` (the URDF's, or the log's). An unknown name, a number out of 1..n_joints
    or an empty selection raises ArgumentError, and so does a joint selected twice (``1 1``, ``1-3 2``, a number
    and its name): a repeated joint is a typing error, not a weight.
    """
    if specs is None:
        return None
    items = [specs] if isinstance(specs, str) else list(specs)
    names = list(joint_names) if joint_names is not None else []
    out: dict[int, str] = {}  # 0-based joint -> the token that selected it

    def add(js, tok):
        for j in js:
            if j in out:
                raise ArgumentError(f"--joints: joint {j + 1} is selected twice ('{out[j]}' and '{tok}')")
            out[j] = tok

    for item in items:
        for tok in (x.strip() for x in str(item).split(",")):
            if not tok:
                continue
            if tok in names:
                add([names.index(tok)], tok)
                continue
            m = re.fullmatch(r"(\d+)(?:-(\d+))?", tok)
            if not m:
                known = f"; joint names: {', '.join(names)}" if names else ""
                raise ArgumentError(f"--joints: '{tok}' is neither a joint number 1..{n_joints}, a range "
                                    f"like 1-6, nor a joint name{known}")
            a, b = int(m.group(1)), int(m.group(2) or m.group(1))
            if not 1 <= a <= b <= n_joints:
                raise ArgumentError(f"--joints: '{tok}' is outside the joints 1..{n_joints}")
            add(range(a - 1, b), tok)
    if not out:
        raise ArgumentError("--joints: empty joint selection")
    return tuple(sorted(out))
