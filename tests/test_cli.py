"""The command line: every sub-command is discovered and its help prints (argparse formats help text)."""

import pytest

from veloce_pin.cli import _command_modules, build_parser, main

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
