"""The ``veloce-pin`` command line.

Thin by design: each sub-command is a module in :mod:`veloce_pin.commands` that defines

* ``NAME`` (the sub-command, e.g. ``"compare-models"``) and ``HELP`` (one line),
* ``add_arguments(parser)`` (argparse options; imports nothing heavy, so that ``--help`` is fast:
  defaults shown in help strings come from the light modules :mod:`veloce_pin.identification.settings`
  and :mod:`veloce_pin.dynamics.settings`),
* ``run(args) -> int`` (parse nothing, import and call the package, print text or JSON, return the exit code).

Modules are discovered automatically, so adding a command never edits this file.

Errors:

* bad input (an error of the package, :class:`veloce_pin.exceptions.VelocePinError`, or a file that
  cannot be opened, :class:`OSError`) is printed as one line ``veloce-pin COMMAND: error: ...`` on
  stderr, exit code 2;
* any other exception is a bug: one line ``veloce-pin COMMAND: internal error: ...`` on stderr, exit code 1;
* ``veloce-pin --debug COMMAND ...`` re-raises both instead (full traceback);
* argparse's own usage errors (an unknown option, a word for a number) are one line too, pointing to ``--help``
  instead of printing the usage block, exit code 2;
* an output file that is one of the command's input files (or an input log's sidecar), an input inside an output
  folder, an output inside another output's folder, or an empty output path is refused before the command runs
  (:func:`veloce_pin.files.check_outputs_are_not_inputs`): the options named in :data:`OUTPUT_OPTIONS` are outputs,
  every other option or argument naming an existing file is an input;
* Ctrl-C (SIGINT) or SIGTERM: one line ``veloce-pin COMMAND: interrupted ...``, exit code 130 / 143; the output
  being written is removed on the way out (:func:`veloce_pin.files.output_folder`), so none is left half-written.
  The handlers also record the signal (:func:`veloce_pin.files.note_interrupt`): Python only prints an exception
  raised while it runs a finaliser or a weakref callback ("Exception ignored in ...") and goes on, so the writers
  check the record before committing anything and the run ends as interrupted all the same (that printed
  traceback is suppressed: the one line says it).
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import signal
import sys
import threading

from veloce_pin import commands as _commands_pkg
from veloce_pin.exceptions import VelocePinError

__all__ = ["build_parser", "main", "OUTPUT_OPTIONS"]

#: the argparse destinations that name a file a command writes, in every command (module doc)
OUTPUT_OPTIONS = ("out", "figure", "write", "write_md", "suggest_experiment")


def _command_modules():
    mods = []
    for info in sorted(pkgutil.iter_modules(_commands_pkg.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"{_commands_pkg.__name__}.{info.name}")
        if hasattr(mod, "NAME") and hasattr(mod, "run"):
            mods.append(mod)
    return mods


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line usage error (module doc); its sub-command parsers are of this class too."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="veloce-pin",
        description="Dynamics, identification and model-based control of the VELOCE parallel robot.",
    )
    parser.add_argument("--debug", action="store_true",
                        help="show the full traceback of an error instead of the one-line message")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for mod in _command_modules():
        # argparse %-formats help strings (not descriptions): escape a literal % in HELP
        p = sub.add_parser(mod.NAME, help=mod.HELP.replace("%", "%%"), description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised as an interrupt so that the writers' cleanup runs as on Ctrl-C."""


def _raise_terminated(signum, frame):
    from veloce_pin.files import note_interrupt

    note_interrupt(signum)
    raise _Terminated()


def _raise_interrupt(signum, frame):
    from veloce_pin.files import note_interrupt

    note_interrupt(signum)
    raise KeyboardInterrupt


def _paths(value) -> list[str]:
    """The path-like strings of an argparse value (a string, a path or a list of them)."""
    items = value if isinstance(value, (list, tuple)) else [value]
    return [os.fspath(v) for v in items if isinstance(v, (str, os.PathLike)) and os.fspath(v)]


def _check_outputs(args: argparse.Namespace) -> None:
    from veloce_pin.exceptions import OutputError
    from veloce_pin.files import check_outputs_are_not_inputs

    outputs, inputs = {}, {}
    for dest, value in vars(args).items():
        if dest.startswith("_") or dest == "command":
            continue
        label = dest.upper() if dest in ("log", "log_a", "log_b") else f"--{dest.replace('_', '-')}"
        if dest in OUTPUT_OPTIONS and isinstance(value, str) and not value.strip():
            raise OutputError(f"{label}: empty path; give a file or folder name")
        for k, path in enumerate(_paths(value)):
            (outputs if dest in OUTPUT_OPTIONS else inputs)[label if k == 0 else f"{label} #{k + 1}"] = path
    check_outputs_are_not_inputs(outputs, inputs)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from veloce_pin.files import interrupt_signal, note_interrupt

    note_interrupt(None)
    on_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _raise_terminated) if on_main_thread else None
    # Ctrl-C recorded too (unless ignored, e.g. in the background): an interrupt raised inside a finaliser is lost
    own_sigint = on_main_thread and signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if own_sigint:
        signal.signal(signal.SIGINT, _raise_interrupt)
    unraisable = sys.unraisablehook

    def quiet_lost_interrupt(info):  # the lost interrupt is reported by the one line below, not as a traceback
        if not (issubclass(info.exc_type, KeyboardInterrupt) and interrupt_signal() is not None):
            unraisable(info)

    sys.unraisablehook = quiet_lost_interrupt

    def interrupted(terminated: bool) -> int:
        how = "SIGTERM" if terminated else "SIGINT"
        print(f"veloce-pin {args.command}: interrupted ({how}); no partial output left", file=sys.stderr)
        return 143 if how == "SIGTERM" else 130

    try:
        _check_outputs(args)
        code = int(args._run(args) or 0)
        if interrupt_signal() is not None:  # its exception was swallowed (module doc): the run still ends as one
            return interrupted(interrupt_signal() == signal.SIGTERM)
        return code
    except KeyboardInterrupt as exc:
        if args.debug:
            raise
        return interrupted(isinstance(exc, _Terminated) or interrupt_signal() == signal.SIGTERM)
    except BrokenPipeError:  # output piped into `head` and closed: not an error
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return 0
    except (VelocePinError, OSError) as exc:
        if args.debug:
            raise
        print(f"veloce-pin {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except Exception as exc:
        if args.debug:
            raise
        print(f"veloce-pin {args.command}: internal error: {type(exc).__name__}: {_one_line(exc)} "
              "(run with --debug for the traceback)", file=sys.stderr)
        return 1
    finally:
        if on_main_thread:
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)
        if own_sigint:
            signal.signal(signal.SIGINT, signal.default_int_handler)
        sys.unraisablehook = unraisable


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
