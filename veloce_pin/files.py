"""The one atomic writer: every file the toolkit writes (logs, parameter files, reports, figures, C) goes through it.

A file is written to a temporary sibling in the same folder (same file system), flushed and synced, then
renamed over the target with :func:`os.replace`, which is atomic on POSIX: a reader, or a run killed
half-way, sees either the old complete file or the new complete one, never a truncated mix. The
temporary file is removed if writing fails. The file gets the permissions a plain ``open(path, "w")``
would give (0666 minus the process umask), not the 0600 of :func:`tempfile.mkstemp`.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import IO, Callable

__all__ = ["write_atomic", "write_text", "write_json", "save_figure"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: str | os.PathLike, write: Callable[[IO], None], *, binary: bool = False) -> Path:
    """Write ``path`` atomically: ``write(fh)`` fills a temporary sibling, which then replaces ``path``.

    Parent folders are created. ``binary``: the file handle is opened in ``"wb"`` mode, else text mode
    with ``newline=""`` (the bytes written are exactly the characters given, ``\\n`` stays ``\\n``).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=str(path.parent))
    try:
        os.chmod(tmp, 0o666 & ~_umask())
        with (os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", newline="")) as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return path


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Write a text file atomically (UTF-8, newlines as given)."""
    return write_atomic(path, lambda fh: fh.write(text))


def write_json(path: str | os.PathLike, data, *, default=float) -> Path:
    """Write ``data`` as indented JSON plus a final newline, atomically; ``default`` converts numpy scalars."""
    return write_text(path, json.dumps(data, indent=2, default=default) + "\n")


def save_figure(fig, path: str | os.PathLike, *, dpi: int = 110) -> Path:
    """Save a :class:`matplotlib.figure.Figure` atomically; the format follows the file's suffix (``.png``, ...)."""
    fmt = Path(path).suffix.lstrip(".") or "png"
    return write_atomic(path, lambda fh: fig.savefig(fh, dpi=dpi, format=fmt), binary=True)
