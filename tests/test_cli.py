"""The command line: every sub-command is discovered and its help prints (argparse formats help text); errors are
one stderr line (exit 2 for bad input, 1 for a bug), ``--debug`` shows the traceback; the parser is light."""

import pytest

from veloce_pin.cli import _command_modules, build_parser, main
from veloce_pin.exceptions import ArgumentError, VelocePinError

NAMES = sorted(m.NAME for m in _command_modules())


def test_all_commands_discovered():
    for name in ("compare-models", "urdf", "codegen", "bench", "simulate", "identify-friction", "reproduce",
                 "diagnose", "excite", "identify", "draw", "params"):
        assert name in NAMES


def test_top_level_help(capsys):
    with pytest.raises(SystemExit) as exc:
        build_parser().parse_args(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in NAMES:
        assert name in out


@pytest.mark.parametrize("name", NAMES)
def test_sub_command_help(capsys, name):
    with pytest.raises(SystemExit) as exc:
        main([name, "--help"])
    assert exc.value.code == 0
    assert "usage: veloce-pin " + name in capsys.readouterr().out


def test_package_error_is_one_line_exit_2(capsys, tmp_path):
    assert main(["params", "--params", str(tmp_path / "missing.yaml")]) == 2
    err = capsys.readouterr().err
    assert "missing.yaml" in err and "Traceback" not in err


def _raise(exc):
    def run(args):
        raise exc
    return run


def test_debug_flag_reraises_package_errors(tmp_path):
    with pytest.raises(VelocePinError, match="missing.yaml"):
        main(["--debug", "params", "--params", str(tmp_path / "missing.yaml")])


def test_unexpected_error_is_one_internal_error_line_exit_1(capsys, monkeypatch):
    from veloce_pin.commands import params as params_cmd

    monkeypatch.setattr(params_cmd, "run", _raise(KeyError("no_such_key")))
    assert main(["params"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("veloce-pin params: internal error: KeyError: 'no_such_key'")
    assert "--debug" in err
    with pytest.raises(KeyError, match="no_such_key"):
        main(["--debug", "params"])


def test_argument_error_and_os_error_exit_2(capsys, monkeypatch):
    from veloce_pin.commands import params as params_cmd

    for exc in (ArgumentError("--x must be positive,\n got -1"), FileNotFoundError(2, "No such file", "f.csv")):
        monkeypatch.setattr(params_cmd, "run", _raise(exc))
        assert main(["params"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("veloce-pin params: error: ")


def test_parser_building_imports_nothing_heavy():
    """``veloce-pin --help`` stays fast: building the parser (every add_arguments) loads no numerical library."""
    import subprocess
    import sys

    heavy = ("numpy", "scipy", "casadi", "pinocchio", "matplotlib", "yaml")
    code = ("import sys; from veloce_pin.cli import build_parser; build_parser(); "
            f"print(sorted(m for m in {heavy!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
