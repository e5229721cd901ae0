"""Command-line guards common to every sub-command: an output file that is one of the inputs is refused before any
work (the input is left byte for byte), a usage error is one line, structured inputs nested absurdly deep or
expanding without end, option values whose cost or meaning is absurd, a run compared with itself (or with its copy),
an input inside the output folder that replaces it, URDF numbers urdfdom does not read and model torques beyond the
credible bound each get one line, exit 2. Each test writes its own inputs into ``tmp_path``."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
from cli_checks import ONE_JOINT_URDF, fails  # tests/ helper

from veloce_pin.cli import main
from veloce_pin.files import MAX_DOCUMENT_DEPTH, read_document
from veloce_pin.measurement.logs import Log, write_log


def _digest(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _one_joint_log(path, n=600, dt_s=5e-3):
    """A one-joint log (its sidecar written too): q = 0.8 sin(2 pi 0.5 t) [rad], tau = 0.2 sin q + friction [N m]."""
    t = np.arange(n) * dt_s
    q = 0.8 * np.sin(2 * np.pi * 0.5 * t)[:, None]
    dq = (0.8 * 2 * np.pi * 0.5 * np.cos(2 * np.pi * 0.5 * t))[:, None]
    write_log(path, Log(t, q, 0.2 * np.sin(q) + 0.05 * np.tanh(dq / 0.01), dq_rad_s=dq))
    return path


@pytest.fixture
def one(tmp_path):
    urdf = tmp_path / "one.urdf"
    urdf.write_text(ONE_JOINT_URDF)
    return _one_joint_log(tmp_path / "log.csv"), urdf


@pytest.mark.parametrize("target", ["log", "sidecar", "urdf"])
def test_an_output_naming_an_input_is_refused_and_the_input_kept(one, target, capsys):
    log, urdf = one
    victim = {"log": log, "sidecar": log.with_name(log.name + ".json"), "urdf": urdf}[target]
    before = _digest(victim)
    if target == "urdf":  # checked before the command runs: whatever the command, nothing is read or written
        line = fails(capsys, "diagnose", log, "--urdf", urdf, "--suggest-experiment", urdf)
    else:
        line = fails(capsys, "identify", log, "--out", victim)
    assert str(victim) in line and "is the input" in line, line
    assert _digest(victim) == before


def test_simulate_onto_its_own_trajectory_is_refused(tmp_path, capsys):
    traj = tmp_path / "traj.csv"
    assert main(["excite", "--out", str(traj), "--duration", "2", "--max-iter", "3"]) == 0
    capsys.readouterr()
    before = _digest(traj)
    line = fails(capsys, "simulate", "--trajectory", traj, "--out", traj)
    assert "--out" in line and "--trajectory" in line and "is the input" in line, line
    assert _digest(traj) == before


def test_params_written_onto_the_file_read_is_refused(tmp_path, capsys):
    p = tmp_path / "p.yaml"
    assert main(["params", "--write", str(p)]) == 0
    capsys.readouterr()
    before = _digest(p)
    line = fails(capsys, "excite", "--params", p, "--out", p, "--duration", "2", "--max-iter", "2")
    assert "--params" in line and "is the input" in line, line
    assert _digest(p) == before


def test_an_input_inside_the_output_folder_it_replaces_is_refused(tmp_path, capsys):
    """``--model DIR/augmented_params.yaml --out DIR``: the run replaces DIR's set of files (its marker lists the
    parameter file), so the input would be lost: refused before any work, the folder byte for byte as it was."""
    from veloce_pin.files import output_folder

    out = tmp_path / "d"
    with output_folder(out, kind="diagnose") as stage:  # a set the toolkit wrote
        assert main(["params", "--write", str(stage / "augmented_params.yaml")]) == 0
    capsys.readouterr()
    before = _digest(out / "augmented_params.yaml")
    log = _one_joint_log(tmp_path / "log.csv")
    line = fails(capsys, "diagnose", log, "--model", out / "augmented_params.yaml", "--out", out)
    assert "--model" in line and "inside the output folder --out" in line, line
    assert _digest(out / "augmented_params.yaml") == before


def test_an_output_inside_another_outputs_folder_or_an_empty_output_path_is_refused(one, tmp_path, capsys):
    log, urdf = one
    line = fails(capsys, "diagnose", log, "--urdf", urdf, "--out", tmp_path / "d",
                 "--suggest-experiment", tmp_path / "d" / "augmented_model.yaml")
    assert "--suggest-experiment" in line and "inside the output folder --out" in line, line
    assert not (tmp_path / "d").exists()
    for argv in (["simulate", "--scenario", "1", "--out", ""], ["identify", log, "--out", ""],
                 ["bench", "--repeats", "1", "--samples", "1", "--write-md", ""]):
        line = fails(capsys, *argv)
        assert "empty path" in line, line


def test_a_hard_link_or_a_copy_of_a_log_counts_as_the_same_log(one, tmp_path, capsys):
    import os
    import shutil

    log, urdf = one
    link, copy = tmp_path / "link.csv", tmp_path / "copy.csv"
    os.link(log, link)
    shutil.copy(log, copy)
    line = fails(capsys, "compare-runs", log, link)
    assert "given twice" in line and str(link) in line, line
    line = fails(capsys, "diagnose", log, "--urdf", urdf, "--validate", copy)
    assert "copies of one file" in line and str(copy) in line, line


def test_the_root_of_the_kinematic_tree_cannot_be_locked(one, capsys):
    log, urdf = one
    line = fails(capsys, "diagnose", log, "--urdf", urdf, "--lock", "universe=0.5")
    assert "no joint named 'universe'" in line, line


def test_a_system_refusal_to_write_names_the_path_given_not_a_temporary_one(tmp_path, monkeypatch):
    import tempfile

    from veloce_pin.exceptions import OutputError
    from veloce_pin.files import output_folder, write_text, write_texts

    def refuse(*args, dir=None, **kwargs):
        raise PermissionError(13, "Permission denied", f"{dir}/.x.tmp")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    monkeypatch.setattr(tempfile, "mkdtemp", refuse)
    for write, path in ((lambda p: write_text(p, "x"), tmp_path / "a.yaml"),
                        (lambda p: write_texts([(p, "x")]), tmp_path / "b.csv"),
                        (lambda p: output_folder(p).__enter__(), tmp_path / "c")):
        with pytest.raises(OutputError) as e:
            write(path)
        assert str(e.value) == f"{path}: cannot be written (Permission denied)"
        assert not path.exists()


def test_yaml_numbers_with_an_exponent_are_numbers_as_in_yaml_1_2(tmp_path, capsys):
    """PyYAML (YAML 1.1) reads 1e6, 24e-4 and 1.0e6 as strings (its floats need a dot and a signed exponent): read as
    the numbers every user means, in every structured input; ints and quoted strings stay as they were."""
    p = tmp_path / "n.yaml"
    p.write_text("a: 1e6\nb: -24e-4\nc: 1.0E6\nd: .5e3\ne: 2.4e-3\nf: 12\ng: '1e6'\nh: 1e\n")
    assert read_document(p, "test", ValueError) == {"a": 1e6, "b": -24e-4, "c": 1e6, "d": 500.0, "e": 2.4e-3, "f": 12,
                                                   "g": "1e6", "h": "1e"}
    plant = tmp_path / "plant.yaml"
    plant.write_text("payload_kg: 1e-1\n")
    assert main(["simulate", "--plant", str(plant), "--out", str(tmp_path / "s.csv")]) == 0
    assert "payload" in (tmp_path / "s.csv.json").read_text()


def test_a_yaml_alias_bomb_is_refused_by_its_size(tmp_path):
    from veloce_pin.files import MAX_DOCUMENT_NODES

    lines = ["a: &a [x, x, x, x, x, x, x, x, x, x]"]
    for k in "bcdefgh":  # each level 10 aliases of the previous one: 10^8 values from a few hundred bytes
        prev = chr(ord(k) - 1)
        lines.append(f"{k}: &{k} [{', '.join(['*' + prev] * 10)}]")
    p = tmp_path / "bomb.yaml"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=f"more than {MAX_DOCUMENT_NODES:,} lists, mappings and values"):
        read_document(p, "model file", ValueError)


@pytest.mark.parametrize("argv, words", [
    (["identify", "x.csv", "--degree", "2.5"], ("argument --degree", "invalid int value", "--help")),
    (["diagnose"], ("required", "LOG")),
    (["no-such-command"], ("invalid choice",)),
])
def test_a_usage_error_is_one_line(argv, words, capsys):
    with pytest.raises(SystemExit) as e:
        main(argv)
    err = capsys.readouterr().err
    assert e.value.code == 2 and len(err.splitlines()) == 1, err
    assert all(w in err for w in words), err


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_a_document_nested_thousands_deep_is_one_line(suffix, tmp_path, capsys):
    p = tmp_path / f"deep{suffix}"
    p.write_text("[" * 5000 + "]" * 5000)
    line = fails(capsys, "params", "--params", p)
    assert str(p) in line and f"deeper than {MAX_DOCUMENT_DEPTH}" in line, line
    ok = tmp_path / f"ok{suffix}"  # at the limit: read
    ok.write_text("[" * MAX_DOCUMENT_DEPTH + "]" * MAX_DOCUMENT_DEPTH)
    assert read_document(ok, "test", ValueError) is not None


@pytest.mark.parametrize("argv, words", [
    (["compare-models", "--n-random", "1000000000"], ("--n-random", "<= 1000000")),
    (["excite", "--out", "{d}/t.csv", "--duration", "1e6"], ("harmonics", "at most 100")),
    (["excite", "--out", "{d}/t.csv", "--max-frequency", "inf"], ("--max-frequency", "finite")),
    (["compare-runs", "{log}", "{log2}", "--seed", "-1"], ("--seed", ">= 0")),
    (["compare-runs", "{log}", "{log2}", "--surrogates", "1000000000"], ("--surrogates", "<= 100000")),
    (["compare-runs", "{log}", "{log}"], ("given twice", "compared with itself")),
])
def test_absurd_option_values_are_one_line(argv, words, one, tmp_path, capsys):
    log, _ = one
    log2 = _one_joint_log(tmp_path / "log2.csv")
    args = [a.format(d=tmp_path, log=log, log2=log2) for a in argv]
    line = fails(capsys, *args)
    assert all(w in line for w in words), line
    assert not (tmp_path / "t.csv").exists()


def test_an_excitation_grid_too_coarse_for_its_harmonics_is_refused():
    from veloce_pin.exceptions import ArgumentError
    from veloce_pin.identification.excitation import GRID_SAMPLES_PER_PERIOD, design_exciting_trajectory

    with pytest.raises(ArgumentError, match=f"need >= {GRID_SAMPLES_PER_PERIOD * 9} samples"):
        design_exciting_trajectory(None, 6.0, n_grid=GRID_SAMPLES_PER_PERIOD * 9 - 1, max_iter=1)


@pytest.mark.parametrize("mass, words", [("1_0", ("link 'arm'", "mass '1_0'")),
                                         ("3e10", ("joint 1", "above the credible"))])
def test_urdf_numbers_urdfdom_misreads_or_absurd_torques_are_one_line(mass, words, one, tmp_path, capfd):
    log, _ = one
    urdf = tmp_path / "bad.urdf"
    urdf.write_text(ONE_JOINT_URDF.replace('<mass value="1"/>', f'<mass value="{mass}"/>'))
    line = fails(capfd, "diagnose", log, "--urdf", urdf, "--out", tmp_path / "d")
    assert all(w in line for w in words), line
    assert not (tmp_path / "d").exists()


def test_torque_above_the_credible_bound_names_the_row(tmp_path, capsys):
    states = tmp_path / "states.csv"
    cols = ["x_m", "y_m", "z_m", "alpha_rad", "dx_m_s", "dy_m_s", "dz_m_s", "dalpha_rad_s",
            "ddx_m_s2", "ddy_m_s2", "ddz_m_s2", "ddalpha_rad_s2"]
    from veloce_pin.params import default_params
    from veloce_pin.robot.kinematics import home_pose

    home = home_pose(default_params())
    rows = [list(home) + [0.0] * 8, list(home) + [1e8, 0, 0, 0] + [0.0] * 4]
    states.write_text(",".join(cols) + "\n" + "\n".join(",".join(f"{v:.9g}" for v in r) for r in rows) + "\n")
    line = fails(capsys, "torque", "--model", "gamma2", "--states", states, "--out", tmp_path / "tau.csv")
    assert "data row 2" in line and "credible" in line, line
    assert not (tmp_path / "tau.csv").exists()


@pytest.mark.parametrize("signum, code", [("SIGINT", 130), ("SIGTERM", 143)])
def test_an_interrupt_lost_in_a_weakref_callback_still_ends_the_run_and_writes_nothing(signum, code, tmp_path):
    """Python only prints an exception a signal handler raises while a weakref callback or a finaliser runs
    ("Exception ignored in ...") and the run goes on: the recorded signal stops the writer before it commits, one
    line, exit 128 + signal. The signal is raised inside a real weakref callback of a real process."""
    import signal
    import subprocess
    import sys

    out = tmp_path / "p.yaml"
    code_text = f"""
import gc, signal, sys, weakref
from veloce_pin import cli
from veloce_pin.commands import params
real_run = params.run
def run(args):
    class Obj: pass
    obj = Obj()
    ref = weakref.ref(obj, lambda r: signal.raise_signal(signal.{signum}))
    del obj; gc.collect()
    return real_run(args)
params.run = run
sys.exit(cli.main(["params", "--write", {str(out)!r}]))
"""
    # SIGINT at its default in the child: a pytest-xdist worker may ignore it, and an ignored SIGINT is inherited
    r = subprocess.run([sys.executable, "-c", code_text], capture_output=True, text=True, timeout=120,
                       preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert r.returncode == code and r.stderr.splitlines() == [
        f"veloce-pin params: interrupted ({signum}); no partial output left"], r.stderr
    assert list(tmp_path.iterdir()) == []


def test_friction_identification_on_every_sample_is_warned_about(tmp_path, capsys):
    """--v-min 0 (eq. (18) on every sample, the paper's case) runs, with a warning that the samples at rest bias
    f_c and f_v; the default threshold gives none."""
    log = tmp_path / "s.csv"
    assert main(["simulate", "--scenario", "1", "--out", str(log)]) == 0
    capsys.readouterr()
    assert main(["identify-friction", str(log), "--v-min", "0"]) == 0
    out = capsys.readouterr().out
    assert "warning: --v-min 0 keeps the samples at rest" in out and "biased" in out, out
    assert main(["identify-friction", str(log)]) == 0
    assert "warning" not in capsys.readouterr().out
