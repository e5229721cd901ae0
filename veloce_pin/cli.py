"""The ``veloce-pin`` command line.

Thin by design: each sub-command is a module in :mod:`veloce_pin.commands` that defines

* ``NAME`` (the sub-command, e.g. ``"compare-models"``) and ``HELP`` (one line),
* ``add_arguments(parser)`` (argparse options),
* ``run(args) -> int`` (parse nothing, call the package, print text or JSON, return the exit code).

Modules are discovered automatically, so adding a command never edits this file. Errors of the
package (:class:`veloce_pin.exceptions.VelocePinError`) are printed as one clear line on stderr
with exit code 2; no traceback for bad input.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

from veloce_pin import commands as _commands_pkg
from veloce_pin.exceptions import VelocePinError


def _command_modules():
    mods = []
    for info in sorted(pkgutil.iter_modules(_commands_pkg.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"{_commands_pkg.__name__}.{info.name}")
        if hasattr(mod, "NAME") and hasattr(mod, "run"):
            mods.append(mod)
    return mods


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="veloce-pin",
        description="Dynamics, identification and model-based control of the VELOCE parallel robot.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for mod in _command_modules():
        # argparse %-formats help strings (not descriptions): escape a literal % in HELP
        p = sub.add_parser(mod.NAME, help=mod.HELP.replace("%", "%%"), description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except VelocePinError as exc:
        print(f"veloce-pin {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` and closed: not an error
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
