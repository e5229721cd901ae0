"""Argument checks shared by the sub-commands: one :class:`ArgumentError` line naming the option and its domain.

argparse checks types; these check domains (a positive duration, a fraction in (0, 1), no duplicate name).
NaN is never inside a domain (every comparison with NaN is false, so each check is written to fail on it).
"""

from __future__ import annotations

from contextlib import contextmanager

from veloce_pin.arguments import finite, non_negative, positive  # noqa: F401 - the commands' option checks
from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.identification.settings import MAX_FILTER_DEGREE, MIN_FILTER_DEGREE

__all__ = ["MAX_FILTER_DEGREE", "filter_degree", "positive", "non_negative", "at_least", "fraction", "finite",
           "unique_names", "distinct_logs", "diagnose_args", "naming_file"]


def filter_degree(opt: str, value: int) -> int:
    if not MIN_FILTER_DEGREE <= value <= MAX_FILTER_DEGREE:
        raise ArgumentError(f"{opt} must be in {MIN_FILTER_DEGREE}..{MAX_FILTER_DEGREE} (local polynomial degree; "
                            f"q'' needs {MIN_FILTER_DEGREE}), got {value}")
    return value


def at_least(opt: str, value: int, lo: int, hi: int | None = None, why: str = "") -> int:
    """``lo <= value`` (and ``<= hi`` when given; ``why`` says what bounds it)."""
    if not value >= lo:
        raise ArgumentError(f"{opt} must be >= {lo}, got {value}")
    if hi is not None and not value <= hi:
        raise ArgumentError(f"{opt} must be <= {hi}{f' ({why})' if why else ''}, got {value}")
    return value


def fraction(opt: str, value: float) -> float:
    """A fraction strictly between 0 and 1."""
    if not (0.0 < value < 1.0):
        raise ArgumentError(f"{opt} must be strictly between 0 and 1, got {value}")
    return value


def unique_names(opt: str, items) -> None:
    """``NAME`` or ``NAME=VALUE`` items: each NAME once."""
    seen = set()
    for it in items:
        name = str(it).split("=", 1)[0]
        if name in seen:
            raise ArgumentError(f"{opt}: joint {name!r} is given twice")
        seen.add(name)


def distinct_logs(paths, why: str) -> None:
    """Each log given once among ``paths``: the same file by another name (``./a.csv``, a symlink, a hard link) or a
    byte-identical copy counts as the same (a copy holds the same samples: compared, fitted or scored twice it gives
    confident numbers about nothing). One :class:`ArgumentError` line naming both and ``why`` once matters.
    Folders (a bag, a set of text files) are compared by identity only."""
    import filecmp
    import os

    seen: list[tuple[str, str]] = []  # (path given, its resolved path)
    for path in paths:
        real = os.path.realpath(path)
        for other, oreal in seen:
            if real == oreal or (os.path.exists(real) and os.path.exists(oreal) and os.path.samefile(real, oreal)):
                raise ArgumentError(f"the log {path} is given twice (as {other} and {path}): {why}")
            if os.path.isfile(real) and os.path.isfile(oreal) and filecmp.cmp(real, oreal, shallow=False):
                raise ArgumentError(f"the logs {other} and {path} are copies of one file (the same bytes): {why}")
        seen.append((path, real))


def diagnose_args(args) -> None:
    """The domains of ``veloce-pin diagnose``'s numeric options and of ``--lock``."""
    fraction("--heldout-fraction", args.heldout_fraction)
    if args.window_ms not in (None, "auto"):
        try:
            args.window_ms = float(args.window_ms)
        except ValueError:
            raise ArgumentError(f"--window-ms must be a window [ms] or 'auto', got {args.window_ms!r}") from None
        positive("--window-ms", args.window_ms, "ms")
    unique_names("--lock", args.lock or ())


@contextmanager
def naming_file(path):
    """A :class:`DataError` raised inside names the log file ``path`` it is about (the library functions see a
    ``Log``, not its file)."""
    try:
        yield
    except DataError as exc:
        raise DataError(f"{path}: {exc}") from None
