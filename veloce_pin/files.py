"""The one atomic writer: every file the toolkit writes (logs, parameter files, reports, figures, C) goes through it;
and the one reader of the toolkit's own structured inputs (:func:`read_document`: YAML, JSON or TOML parameter,
plant, closure, model and column-mapping files).

A file is written to a temporary sibling in the same folder (same file system), flushed and synced, then
renamed over the target with :func:`os.replace`, which is atomic on POSIX: a reader, or a run killed
half-way, sees either the old complete file or the new complete one, never a truncated mix. The
temporary file is removed if writing fails. The file gets the permissions a plain ``open(path, "w")``
would give (0666 minus the process umask), not the 0600 of :func:`tempfile.mkstemp`.

A run that writes several files (``reproduce``, ``diagnose --out``, ``codegen``, a log and its sidecar)
writes them as one SET through :func:`output_folder`: the files go into a temporary sibling folder
which is swapped with the target only when the run is complete, so an interrupted run leaves the old
complete set or nothing new, never a mix of old and new files (see :func:`output_folder`).

Output paths are checked before any work is done (:func:`check_output_file`, :func:`check_output_folder`):
a read-only folder, a folder where a file is expected, a file where a folder is expected or a parent that
is a file end the command at once with one line naming the path (:class:`OutputError`).
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import json
import math
import os
import re
import shutil
import tempfile
import threading
from pathlib import Path
from typing import IO, Callable, Iterable, Iterator

from veloce_pin.exceptions import OutputError

__all__ = ["read_document", "write_atomic", "write_text", "write_texts", "write_json", "save_figure",
           "check_output_file", "check_figure_file", "FIGURE_FORMATS", "check_output_folder", "output_folder",
           "OutputError", "MARKER_NAME", "finite_json", "json_text", "check_outputs_are_not_inputs", "note_interrupt",
           "interrupt_signal", "raise_if_interrupted"]

#: the file :func:`output_folder` puts into every folder it creates: the toolkit's claim on the folder and the
#: list of the files of its set (so a later run replaces exactly those and keeps the user's own files)
MARKER_NAME = ".veloce-pin-output.json"


#: the signal numbers (SIGINT, SIGTERM) the command line's handlers received during this run (:func:`note_interrupt`)
_INTERRUPTS: list[int] = []


def note_interrupt(signum: int | None) -> None:
    """Record that the run was interrupted by ``signum`` (None: forget earlier interrupts, at the start of a run).
    Called by the command line's signal handlers before they raise the interrupt."""
    if signum is None:
        _INTERRUPTS.clear()
    else:
        _INTERRUPTS.append(int(signum))


def interrupt_signal() -> int | None:
    """The first signal number recorded by :func:`note_interrupt` in this run, or None."""
    return _INTERRUPTS[0] if _INTERRUPTS else None


def raise_if_interrupted() -> None:
    """Raise :class:`KeyboardInterrupt` if the run was interrupted (:func:`note_interrupt`). Called before a file or
    a set is committed: a signal handler's exception raised while Python runs a finaliser or a weakref callback is
    only printed ("Exception ignored in ...") and the run goes on; the output must still not appear."""
    if _INTERRUPTS:
        raise KeyboardInterrupt


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _file_target(path: str | os.PathLike) -> Path:
    """The file a write to ``path`` replaces: a symlink's target (the link stays, as with ``open(path, "w")``).
    An existing target that is not a regular file is refused (:class:`OutputError`): renaming over a device
    (``/dev/null``), a FIFO or a socket would replace the device itself, and a folder is no file."""
    p = Path(path)
    target = Path(os.path.realpath(p)) if p.is_symlink() else p
    if target.is_dir():
        raise OutputError(f"{path}: is an existing folder; give a file name")
    if target.exists() and not target.is_file():
        raise OutputError(f"{path}: is not a regular file (a device, FIFO or socket); give the name of a file")
    return target


def _unwritable(given: str | os.PathLike, exc: OSError) -> OSError:
    """The error of an output ``given`` that the system refuses to write (read-only or missing folder, full disk),
    naming the path given rather than the temporary sibling the system call saw; an :class:`OutputError` as it is."""
    if isinstance(exc, OutputError):
        return exc
    return OutputError(f"{given}: cannot be written ({exc.strerror or exc})")


def write_atomic(path: str | os.PathLike, write: Callable[[IO], None], *, binary: bool = False) -> Path:
    """Write ``path`` atomically: ``write(fh)`` fills a temporary sibling, which then replaces ``path`` (a symlink's
    target; not a device, FIFO or socket: :func:`_file_target`).

    Parent folders are created. ``binary``: the file handle is opened in ``"wb"`` mode, else text mode
    with ``newline=""`` (the bytes written are exactly the characters given, ``\\n`` stays ``\\n``).
    Returns ``path`` as given.
    """
    given, path = Path(path), _file_target(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=str(path.parent))
    except OSError as exc:
        raise _unwritable(given, exc) from exc
    try:
        os.chmod(tmp, 0o666 & ~_umask())
        with (os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", newline="")) as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        raise_if_interrupted()
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise _unwritable(given, exc) from exc
        raise
    return given


def write_texts(items: list[tuple[str | os.PathLike, str]]) -> list[Path]:
    """Write several text files as a group: every temporary sibling is written and synced first, then all are
    renamed into place one after the other, in the order given (no computation in between).

    Used for a file and its companion (a log CSV and its ``.json`` sidecar, sidecar first, CSV last): if the
    run fails or is killed while the contents are produced or written, none of the targets changes; the
    last one (the CSV) appears only when the others are in place, so a new CSV always has its sidecar.
    """
    tmps: list[tuple[str, Path]] = []
    targets = [_file_target(path) for path, _ in items]
    given = None
    try:
        for path, (given, text) in zip(targets, items):
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=str(path.parent))
            tmps.append((tmp, path))
            os.chmod(tmp, 0o666 & ~_umask())
            with os.fdopen(fd, "w", newline="") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
        raise_if_interrupted()
        for (tmp, path), (given, _) in zip(tmps, items):
            os.replace(tmp, path)
    except BaseException as exc:
        for tmp, _ in tmps:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        if isinstance(exc, OSError):
            raise _unwritable(given, exc) from exc
        raise
    return [Path(path) for path, _ in items]


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Write a text file atomically (UTF-8, newlines as given)."""
    return write_atomic(path, lambda fh: fh.write(text))


def finite_json(data, path: str | os.PathLike = "output") -> None:
    """Raise :class:`OutputError` if ``data`` holds a non-finite float (JSON has no NaN / Infinity).

    Every JSON writer of the toolkit calls it: a NaN or an infinity in a result is a failed computation,
    never a number to hand on (the message names the key path).
    """
    def walk(x, where):
        if isinstance(x, dict):
            for k, v in x.items():
                walk(v, f"{where}.{k}")
        elif isinstance(x, (list, tuple)):
            for i, v in enumerate(x):
                walk(v, f"{where}[{i}]")
        else:
            try:
                bad = isinstance(x, (float, int)) and not isinstance(x, bool) and not math.isfinite(x)
                if not bad and hasattr(x, "dtype") and getattr(x, "size", 0):
                    import numpy as np
                    if np.issubdtype(x.dtype, np.number) and not np.isfinite(x).all():
                        bad = True
            except (TypeError, OverflowError):
                bad = False
            if bad:
                raise OutputError(f"{path}: {where.lstrip('.') or 'value'} is not finite ({x!r}); "
                                  "JSON has no NaN / Infinity, the computation failed")
    walk(data, "")


def json_text(data, *, indent: int | None = 2, default=None, source: str = "JSON output") -> str:
    """``json.dumps(data, indent=indent, default=default)``, refused (:func:`finite_json`) if it holds NaN / inf.

    The commands print their ``--json`` results through it: the same text as ``json.dumps`` for finite data.
    """
    text = json.dumps(data, indent=indent, default=default)
    finite_json(json.loads(text), source)
    return text


def write_json(path: str | os.PathLike, data, *, default=float) -> Path:
    """Write ``data`` as indented JSON plus a final newline, atomically; ``default`` converts numpy scalars.

    Non-finite numbers are refused (:func:`finite_json`): the file never holds ``NaN`` or ``Infinity``.
    """
    text = json.dumps(data, indent=2, default=default, allow_nan=True)
    finite_json(json.loads(text), path)
    return write_text(path, text + "\n")


def save_figure(fig, path: str | os.PathLike, *, dpi: int = 110) -> Path:
    """Save a :class:`matplotlib.figure.Figure` atomically; the format follows the file's suffix (``.png``, ...)."""
    fmt = Path(path).suffix.lstrip(".") or "png"
    return write_atomic(path, lambda fh: fig.savefig(fh, dpi=dpi, format=fmt), binary=True)


# ---------------------------------------------------------------------------------------------
# structured inputs: the one reader
# ---------------------------------------------------------------------------------------------
class _DuplicateKey(ValueError):
    """A mapping key given twice in one YAML or JSON document (the parsers would keep the last value silently)."""


def _unique_pairs(pairs):
    """``object_pairs_hook`` of :func:`json.loads` refusing a key given twice."""
    out = {}
    for k, v in pairs:
        if k in out:
            raise _DuplicateKey(f"key '{k}' given twice in one mapping (one value per key)")
        out[k] = v
    return out


def _unique_key_loader():
    """PyYAML's safe loader, refusing a mapping key given twice (``yaml.safe_load`` keeps the last one silently);
    merge keys (``<<``) keep their meaning."""
    import yaml

    class UniqueKeyLoader(yaml.SafeLoader):
        def construct_mapping(self, node, deep=False):
            if isinstance(node, yaml.MappingNode):
                seen: dict = {}
                for key_node, _ in node.value:
                    if key_node.tag == "tag:yaml.org,2002:merge":
                        continue
                    key = self.construct_object(key_node, deep=True)
                    line = key_node.start_mark.line + 1
                    try:
                        first = seen.get(key)
                    except TypeError:  # an unhashable key: PyYAML's own error follows
                        continue
                    seen[key] = line
                    if first is not None:
                        raise _DuplicateKey(f"line {line}: key '{key}' given twice in one mapping (first on line "
                                            f"{first}; one value per key)")
            return super().construct_mapping(node, deep)

    # YAML 1.2 floats that YAML 1.1 (PyYAML) reads as strings: an exponent without a dot or without a sign (1e6,
    # 24e-4, 1.0e6); the 1.1 forms (2.4e-3, 1.0e+6) and every int are resolved as before
    UniqueKeyLoader.add_implicit_resolver("tag:yaml.org,2002:float", _EXPONENT_FLOAT, list("-+0123456789."))
    return UniqueKeyLoader


#: a decimal number with an exponent (``1e6``, ``-24e-4``, ``1.0E6``, ``.5e3``): a float in YAML 1.2 and JSON
_EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$")


#: deepest nesting of lists and mappings accepted in a structured input [levels]. ASSUMPTION: the toolkit's own
#: documents nest at most a handful of levels (model file: effects > parameters > entry); 32 leaves room for any
#: hand-written file, and refuses the thousand-level ones that exhaust the parsers' (and the readers') recursion
MAX_DOCUMENT_DEPTH = 32


#: most lists, mappings and values in a structured input [-]. ASSUMPTION: the toolkit's documents hold hundreds (a
#: model file of a 7-joint arm: about a thousand); a YAML alias bomb (a few hundred bytes whose aliases expand to
#: 10^8 values) is refused after this many instead of being walked for minutes
MAX_DOCUMENT_NODES = 1_000_000


def _shape(data) -> tuple[int, int]:
    """(nesting depth of lists / mappings in ``data``, a scalar: 0; the count of nodes walked), computed without
    recursion; the walk stops past :data:`MAX_DOCUMENT_DEPTH` levels or :data:`MAX_DOCUMENT_NODES` nodes (an
    aliased node counts each time it is reached, as every reader of the data reaches it)."""
    deepest, count, stack = 0, 0, [(data, 1)]
    while stack and count <= MAX_DOCUMENT_NODES:
        node, d = stack.pop()
        count += 1
        children = node.values() if isinstance(node, dict) else node if isinstance(node, list) else None
        if children is None:
            continue
        deepest = max(deepest, d)
        if d <= MAX_DOCUMENT_DEPTH:
            stack.extend((c, d + 1) for c in children)
    return deepest, count


def read_document(path: str | os.PathLike, what: str, error: type[Exception]):
    """The data of a YAML file, or of a JSON (``.json``) or TOML (``.toml``) one by its suffix; None when a YAML
    file is empty. A missing or unreadable file, bytes that are not UTF-8 text, a syntax error, a mapping key
    given twice (which the parsers would resolve silently to the last value), lists and mappings nested deeper
    than :data:`MAX_DOCUMENT_DEPTH` or more than :data:`MAX_DOCUMENT_NODES` of them raise one ``error`` line naming
    the file and ``what`` it should be."""
    import tomllib
    import yaml

    p = os.fspath(path)
    try:
        with open(p, "rb") as fh:
            text = fh.read().decode("utf-8-sig")
    except OSError as exc:
        raise error(f"{p}: cannot read {what} ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise error(f"{p}: not a text (UTF-8) {what} (byte offset {exc.start})") from None
    suffix = Path(p).suffix.lower()
    kind = {".json": "JSON", ".toml": "TOML"}.get(suffix, "YAML")
    too_deep = f"{p}: lists or mappings nested deeper than {MAX_DOCUMENT_DEPTH} levels: not a {what}"
    try:
        if kind == "JSON":
            data = json.loads(text, object_pairs_hook=_unique_pairs)
        elif kind == "TOML":
            data = tomllib.loads(text)
        else:
            data = yaml.load(text, Loader=_unique_key_loader())  # noqa: S506 - a SafeLoader subclass
    except _DuplicateKey as exc:
        raise error(f"{p}: {exc} ({what})") from None
    except (yaml.YAMLError, json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise error(f"{p}: not valid {kind} ({what}): {' '.join(str(exc).split())}") from None
    except RecursionError:
        raise error(too_deep) from None
    depth, nodes = _shape(data)
    if depth > MAX_DOCUMENT_DEPTH:
        raise error(too_deep)
    if nodes > MAX_DOCUMENT_NODES:
        raise error(f"{p}: more than {MAX_DOCUMENT_NODES:,} lists, mappings and values (YAML aliases expanding "
                    f"without end?): not a {what}")
    return data


# ---------------------------------------------------------------------------------------------
# output paths: checked before any work is done
# ---------------------------------------------------------------------------------------------
def _check_parent(path: Path, what: str) -> None:
    anc = path.parent
    while anc != anc.parent and not anc.exists():
        anc = anc.parent
    if anc.exists() and not anc.is_dir():
        raise OutputError(f"{what} {path}: {anc} is a file, not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise OutputError(f"{what} {path}: folder {anc} is not writable")


def check_output_file(path: str | os.PathLike, what: str = "output file") -> Path:
    """Check that ``path`` can be written as a FILE; raise :class:`OutputError` (one line, naming it) if not.

    Refused: an empty name, an existing folder, a device, FIFO or socket (:func:`_file_target`; a symlink is
    checked as its target), a parent that is a file, a read-only (or missing and not creatable) parent folder, an
    existing file that is not writable. Creates nothing. Returns ``path`` as given.
    """
    if path is None or os.fspath(path) == "":
        raise OutputError(f"{what}: empty path")
    given = Path(path)
    if os.fspath(path).endswith(os.sep) and not given.is_dir():
        raise OutputError(f"{what} {given}: ends with '{os.sep}' (a folder); give a file name")
    try:
        p = _file_target(given)
    except OutputError as exc:
        raise OutputError(f"{what} {exc}") from None
    _check_parent(p, what)
    if p.exists() and not os.access(p, os.W_OK):
        raise OutputError(f"{what} {given}: the existing file is not writable")
    return given


def _inside(path: Path, folder: Path) -> bool:
    """``path`` lies strictly inside ``folder`` (both resolved: symlinks, ``..``; neither need exist)."""
    p, f = os.path.realpath(path), os.path.realpath(folder)
    return p != f and os.path.commonpath([p, f]) == f


def check_outputs_are_not_inputs(outputs: dict[str, str | os.PathLike],
                                 inputs: dict[str, str | os.PathLike]) -> None:
    """Refuse, in one :class:`OutputError` line naming both paths, an output that would destroy an input or another
    output: an output file that is one of the command's input files, or the JSON sidecar of one (``LOG.csv.json``,
    read with ``LOG.csv``); an input inside an output folder that holds a set the toolkit wrote (its
    :data:`MARKER_NAME`: the run replaces that set, e.g. ``--model DIR/augmented_params.yaml --out DIR``; the user's
    own files in a folder given with ``force`` are carried over, :func:`output_folder`); an output inside another
    output's folder (the folder is written as one set: a file written into it separately could replace one of the
    set's). ``outputs`` and ``inputs`` map an option label (``"--out"``, ``"LOG"``) to a path; an input that is not
    an existing file or folder is skipped (a word, e.g. ``--model consistent``, is none). Files are compared by
    identity (:func:`os.path.samefile`: hard links and symlinks included)."""
    files = []
    for label, path in inputs.items():
        files.append((label, Path(path)))
        files.append((f"{label}'s sidecar", Path(str(path) + ".json")))
    for out_label, out in outputs.items():
        o = Path(out)
        for label, inp in files:
            if inp.exists() and _inside(inp, o) and o.is_dir() and _marker(o) is not None:
                raise OutputError(f"{label} {inp} is inside the output folder {out_label} {out}, whose set of files "
                                  f"the run replaces: copy it elsewhere or write to another folder")
        for other_label, other in outputs.items():
            if other_label != out_label and _inside(Path(other), o):
                raise OutputError(f"{other_label} {other} is inside the output folder {out_label} {out}, which is "
                                  f"written as one set of files: give a path outside it")
        if not o.is_file():
            continue
        for label, inp in files:
            if inp.is_file() and os.path.samefile(o, inp):
                raise OutputError(f"{out_label} {out} is the input {label} {inp}: writing it would destroy the "
                                  f"input; give another output path")


#: the formats a figure file is written in (:func:`save_figure` by the suffix; :func:`check_figure_file`)
FIGURE_FORMATS = ("png", "pdf", "svg")


#: the suffixes a structured document (parameter file) is written with, each read back by :func:`read_document`
DOCUMENT_SUFFIXES = (".yaml", ".yml", ".toml", ".json")


def check_document_file(path: str | os.PathLike, what: str = "output file") -> Path:
    """:func:`check_output_file` for a structured document written in the format of its suffix (YAML, TOML, JSON:
    :data:`DOCUMENT_SUFFIXES`): another suffix (``.csv``, none) is one :class:`OutputError` line naming it, before
    any work (a YAML file under a ``.csv`` name would be read as a log)."""
    p = check_output_file(path, what)
    if Path(path).suffix.lower() not in DOCUMENT_SUFFIXES:
        raise OutputError(f"{what} {path}: a parameter file is written as YAML, TOML or JSON by its suffix; give a "
                          f"file name ending in {', '.join(DOCUMENT_SUFFIXES)}")
    return p


def check_figure_file(path: str | os.PathLike, what: str = "figure", formats: tuple[str, ...] = FIGURE_FORMATS) -> Path:
    """:func:`check_output_file` for a figure, whose format is its suffix: one of ``formats``, else one
    :class:`OutputError` line naming it (before any work: matplotlib would fail on it after the computation)."""
    if Path(path).suffix.lower().lstrip(".") not in formats:
        raise OutputError(f"{what} {path}: a figure is written as {' or '.join(f.upper() for f in formats)}; give a "
                          f"file name ending in {' or '.join('.' + f for f in formats)}")
    return check_output_file(path, what)


def check_output_folder(path: str | os.PathLike, *, force: bool = False, what: str = "output folder",
                        kind: str | None = None) -> Path:
    """Check that ``path`` can receive an output set (:func:`output_folder`) of ``kind`` (the command writing it,
    e.g. ``"codegen"``); raise :class:`OutputError` if not.

    Refused: an empty name, an existing file, a parent that is a file, a read-only parent (the set is
    built in a sibling folder and renamed, so the PARENT must be writable), and, unless ``force``, a
    non-empty folder that the toolkit did not create (no :data:`MARKER_NAME` in it) or that holds the set of
    another kind (its marker names it): the user's own files, and another command's, are not this run's to replace
    (with ``force`` they are kept). Creates nothing.
    """
    if path is None or os.fspath(path) == "":
        raise OutputError(f"{what}: empty path")
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputError(f"{what} {p}: is an existing file, not a folder")
    if _is_active_stage(p):
        return p
    _check_parent(p.absolute(), what)
    if p.is_dir():
        if not os.access(p, os.W_OK | os.X_OK):
            raise OutputError(f"{what} {p}: the folder is not writable")
        if not force and not (p / MARKER_NAME).is_file() and any(p.iterdir()):
            raise OutputError(f"{what} {p}: the folder is not empty and was not written by veloce-pin "
                              f"(no {MARKER_NAME}); choose an empty or new folder, or pass --force "
                              "(the folder's other files are kept)")
        other = _marker_kind(p)
        if not force and kind is not None and other not in (None, kind):
            raise OutputError(f"{what} {p}: the folder holds the output of `veloce-pin {other}` (its {MARKER_NAME}), "
                              f"not of {kind}; choose another folder, or pass --force (its files are then kept)")
    return p


# ---------------------------------------------------------------------------------------------
# output sets: a staging sibling swapped with the target at the end
# ---------------------------------------------------------------------------------------------
_ACTIVE: set[str] = set()
_ACTIVE_LOCK = threading.Lock()


def _is_active_stage(path: Path) -> bool:
    try:
        a = os.path.realpath(path)
    except OSError:
        return False
    with _ACTIVE_LOCK:
        return any(a == s or a.startswith(s + os.sep) for s in _ACTIVE)


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap two paths with Linux renameat2(RENAME_EXCHANGE); False where not available."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    r = fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange)
    if r == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP if hasattr(errno, "ENOTSUP") else errno.EINVAL):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _marker(folder: Path) -> dict | None:
    try:
        d = json.loads((folder / MARKER_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return d if isinstance(d, dict) else None


def _marker_files(folder: Path, kind: str | None = None) -> set[str] | None:
    """The files of the set in ``folder`` (its marker), None without a readable marker; a set of another ``kind``
    than the new one has no files to replace (they are kept as the folder's other files)."""
    d = _marker(folder)
    if d is None or (kind is not None and d.get("set") not in (None, kind)):
        return None
    try:
        return set(d.get("files", []))
    except TypeError:
        return None


def _marker_kind(folder: Path) -> str | None:
    """The kind of the set in ``folder`` (its marker's ``set``; None: no marker, or one written without a kind)."""
    d = _marker(folder)
    kind = None if d is None else d.get("set")
    return kind if isinstance(kind, str) else None


def _copy_entry(src: Path, dst: Path) -> None:
    if src.is_dir() and not src.is_symlink():
        shutil.copytree(src, dst, symlinks=True)
    elif src.is_symlink():
        os.symlink(os.readlink(src), dst)
    else:
        try:
            os.link(src, dst)
        except OSError:
            shutil.copy2(src, dst)


def _remove_stale_stages(target: Path) -> None:
    """Remove staging folders of killed runs (``.NAME.stage-PID-*`` whose process is gone)."""
    prefix = f".{target.name}.stage-"
    try:
        entries = list(target.parent.iterdir())
    except OSError:
        return
    for e in entries:
        if not e.name.startswith(prefix):
            continue
        try:
            pid = int(e.name[len(prefix):].split("-", 1)[0])
            os.kill(pid, 0)
            continue  # that run is still going
        except ProcessLookupError:
            pass
        except (ValueError, PermissionError, OSError):
            continue
        shutil.rmtree(e, ignore_errors=True)


class OutputFolder(os.PathLike):
    """The staging folder of :func:`output_folder` (a path-like: write the run's files into it)."""

    def __init__(self, stage: Path, target: Path):
        self.stage, self.target = stage, target

    def __fspath__(self) -> str:
        return os.fspath(self.stage)

    def __truediv__(self, other) -> Path:
        return self.stage / other

    def final(self, path: str | os.PathLike) -> Path:
        """The path a file written at ``path`` (inside the stage) will have once the set is in place."""
        return self.target / Path(path).relative_to(self.stage)


@contextlib.contextmanager
def output_folder(path: str | os.PathLike, *, force: bool = False, keep_existing: Iterable[str] = (),
                  relocate: Iterable[str] = (), kind: str | None = None) -> Iterator[Path]:
    """Write a SET of files atomically: yield a temporary sibling folder, swap it with ``path`` at the end.

    Guarantees: while the run goes and if it is killed, ``path`` holds the previous complete set
    untouched (or does not exist); at the end the new set appears as a whole, by one
    ``renameat2(RENAME_EXCHANGE)`` on Linux (two renames elsewhere, with a moment where ``path`` is
    absent but never mixed). On an exception the stage is removed and ``path`` is untouched. Staging
    folders of killed runs are removed by the next run.

    The user's files: a folder the toolkit did not create (no :data:`MARKER_NAME`) is refused when
    non-empty, unless ``force`` (:func:`check_output_folder`). Every entry of the existing folder that
    is not in the previous set's marker and not written by this run is carried over into the new set
    (hard link or copy), so the user's own files are kept. ``keep_existing``: file names that are the
    user's when they exist outside the previous set and differ from the new file (codegen's
    ``README.md``, ``Makefile``, ``.gitignore``): the user's version is kept, the new one is dropped.
    ``relocate``: suffixes of text files (e.g. ``.json``, ``.md``) in which the staging path is
    replaced by the final path (writers that record the paths of their files). Nested use on the
    stage itself (a writer called by a writer) yields the path unchanged.

    The marker lists the files of the set (sorted, deterministic: regenerating gives the same bytes) and its
    ``kind`` (the command that writes it): a folder holding another kind's set is refused unless ``force``
    (:func:`check_output_folder`), and then its files are kept like the user's.
    """
    target = Path(path)
    if _is_active_stage(target):
        yield target
        return
    check_output_folder(target, force=force, kind=kind)
    # a symlink to a folder: the set replaces the folder it points to (the link stays)
    target = Path(os.path.realpath(target) if target.is_symlink() else os.path.abspath(target))
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        _remove_stale_stages(target)
        stage = Path(tempfile.mkdtemp(prefix=f".{target.name}.stage-{os.getpid()}-", dir=str(target.parent)))
    except OSError as exc:
        raise _unwritable(path, exc) from exc
    real = os.path.realpath(stage)
    with _ACTIVE_LOCK:
        _ACTIVE.add(real)
    try:
        same_parent = stage.parent == Path(os.path.abspath(path)).parent
        rel_stage = Path(path).parent / stage.name if same_parent and not Path(path).is_absolute() else stage
        try:
            yield OutputFolder(rel_stage, Path(path))
        finally:
            with _ACTIVE_LOCK:
                _ACTIVE.discard(real)
        raise_if_interrupted()
        _commit(stage, target, Path(path), rel_stage, tuple(keep_existing), tuple(relocate), kind)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise


def _commit(stage: Path, target: Path, given: Path, rel_stage: Path, keep_existing: tuple, relocate: tuple,
            kind: str | None) -> None:
    produced = sorted(e.name for e in stage.iterdir() if e.name != MARKER_NAME)
    if relocate:
        pairs = [(os.fspath(stage), os.fspath(target))]
        if rel_stage != stage:
            pairs.insert(0, (os.fspath(rel_stage), os.fspath(given)))
        for f in stage.rglob("*"):
            if f.is_file() and f.suffix in relocate:
                text = f.read_text(encoding="utf-8")
                new = text
                for a, b in pairs:
                    new = new.replace(a, b)
                if new != text:
                    write_text(f, new)
    if target.is_dir():
        previous = _marker_files(target, kind) or set()
        for e in target.iterdir():
            if e.name == MARKER_NAME or e.name in previous:
                continue
            dst = stage / e.name
            if e.name in produced:
                if e.name in keep_existing and e.is_file() and dst.is_file() and e.read_bytes() != dst.read_bytes():
                    dst.unlink()
                    produced.remove(e.name)
                    _copy_entry(e, dst)
                continue
            _copy_entry(e, dst)
    write_json(stage / MARKER_NAME, {"written_by": "veloce-pin", **({"set": kind} if kind else {}), "files": produced})
    os.chmod(stage, 0o777 & ~_umask())
    if not target.exists():
        os.rename(stage, target)
        return
    if _exchange(stage, target):
        shutil.rmtree(stage, ignore_errors=True)  # the old set, now at the staging path
        return
    old = target.with_name(f".{target.name}.old-{os.getpid()}")
    os.rename(target, old)
    os.rename(stage, target)
    shutil.rmtree(old, ignore_errors=True)
