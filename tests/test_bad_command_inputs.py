"""Bad inputs of draw, torque, simulate and urdf: exit 2 with one stderr line naming the file / row / option, no
numpy warning, no output file. Each test builds its own small inputs in ``tmp_path``."""

from __future__ import annotations

import numpy as np
import pytest
from cli_checks import fails  # tests/ helper

from veloce_pin.cli import main
from veloce_pin.dynamics.torques import STATE_COLUMNS
from veloce_pin.params import default_params
from veloce_pin.robot.kinematics import home_pose
from veloce_pin.sim.trajectories import Trajectory, read_trajectory_csv, write_trajectory_csv

N_SAMPLES = 20  # samples of the test trajectories (at the 1 ms control period)


def trajectory(path, **change):
    """A trajectory at rest at the home pose, sampled every 1 ms; ``change``: column -> (row, value), 1-based row."""
    t = np.arange(N_SAMPLES) * default_params().control.period_s
    X = np.tile(home_pose(default_params()), (N_SAMPLES, 1))
    if "t_s" in change:
        row, shift_s = change["t_s"]
        t[row - 1:] += shift_s
    if "z_m" in change:
        row, z = change["z_m"]
        X[row - 1, 2] = z
    zero = np.zeros((N_SAMPLES, 4))
    write_trajectory_csv(path, Trajectory(t, X, zero, zero, {"kind": "test"}))
    return path


def test_draw_dpi_out_of_range(tmp_path, capsys):
    for dpi in ("100000", "5"):
        line = fails(capsys, "draw", "--out", tmp_path / "d.png", "--dpi", dpi)
        assert "--dpi" in line and "1200" in line and dpi in line
    assert not (tmp_path / "d.png").exists()


@pytest.mark.parametrize("model", ["gamma2", "full"])
def test_torque_overflowing_state_names_the_states_file_and_row(tmp_path, capsys, model):
    states = tmp_path / "states.csv"
    rest = [0.0, 0.0, -0.55, 0.0] + [0.0] * 8
    huge = [0.0, 0.0, -0.55, 0.0] + [1e200] * 4 + [1e300] * 4
    states.write_text(",".join(STATE_COLUMNS) + "\n" + "\n".join(",".join(map(repr, r)) for r in (rest, huge)) + "\n")
    line = fails(capsys, "torque", "--model", model, "--states", states, "--out", tmp_path / "tau.csv")
    assert "states.csv: data row 2" in line and "tau.csv" not in line and "not finite" in line
    assert not (tmp_path / "tau.csv").exists()


def test_torque_out_is_a_folder(tmp_path, capsys):
    (tmp_path / "adir").mkdir()
    states = tmp_path / "states.csv"
    states.write_text(",".join(STATE_COLUMNS) + "\n0,0,-0.55,0" + ",0" * 8 + "\n")
    line = fails(capsys, "torque", "--model", "gamma", "--states", states, "--out", tmp_path / "adir")
    assert f"--out {tmp_path / 'adir'}:" in line and "folder" in line and ".tmp" not in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir", "states.csv"]
    assert not any((tmp_path / "adir").iterdir())


def test_simulate_trajectory_with_a_time_gap(tmp_path, capsys):
    path = trajectory(tmp_path / "gap.csv", t_s=(12, 100.0))
    line = fails(capsys, "simulate", "--controller", "pd", "--trajectory", path, "--out", tmp_path / "s.csv")
    assert "gap.csv: column 't_s', data row 12" in line and "control period" in line
    assert not (tmp_path / "s.csv").exists()


def test_simulate_trajectory_sampled_slower_than_the_control_period(tmp_path, capsys):
    path = tmp_path / "sparse.csv"
    trajectory(path)
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:2] + lines[2::10]) + "\n")  # every 10th sample: 10 ms steps
    line = fails(capsys, "simulate", "--controller", "pd", "--trajectory", path)
    assert "sparse.csv: column 't_s', data row 2" in line and "0.01 s" in line and "period" in line


def test_simulate_unreachable_pose_names_the_file_and_row(tmp_path, capsys):
    path = trajectory(tmp_path / "far.csv", z_m=(15, 5.0))
    line = fails(capsys, "simulate", "--controller", "pd", "--trajectory", path)
    assert "far.csv: data row 15" in line and "unreachable" in line


def test_a_trajectory_is_not_uniform_even_without_the_parameters(tmp_path):
    from veloce_pin.exceptions import LogFormatError

    with pytest.raises(LogFormatError, match=r"jitter.csv: column 't_s', data row 5: time step"):
        read_trajectory_csv(trajectory(tmp_path / "jitter.csv", t_s=(5, 1e-4)))


@pytest.mark.parametrize("kind", ["bom", "semicolon", "tab"])
def test_trajectory_with_a_bom_or_another_separator(tmp_path, capsys, kind):
    lines = trajectory(tmp_path / "t.csv").read_text().splitlines()[1:]  # no meta line, as a spreadsheet writes
    sep = {"bom": ",", "semicolon": ";", "tab": "\t"}[kind]
    text = "\n".join(ln.replace(",", sep) for ln in lines) + "\n"
    path = tmp_path / f"{kind}.csv"
    path.write_bytes(("\ufeff" if kind == "bom" else "").encode() + text.encode())
    tr = read_trajectory_csv(path)
    assert tr.X.shape == (N_SAMPLES, 4) and tr.t_s[1] == pytest.approx(1e-3)
    assert main(["simulate", "--controller", "pd", "--trajectory", str(path)]) == 0
    assert capsys.readouterr().err == ""


def test_urdf_refuses_a_user_folder_unless_forced(tmp_path, capsys):
    user = tmp_path / "mine"
    user.mkdir()
    (user / "veloce.urdf").write_text("<robot name='my own'/>\n")
    (user / "notes.txt").write_text("mine\n")
    line = fails(capsys, "urdf", "--out", user)
    assert "mine" in line and "not empty" in line and "--force" in line
    assert (user / "veloce.urdf").read_text() == "<robot name='my own'/>\n"
    assert sorted(p.name for p in user.iterdir()) == ["notes.txt", "veloce.urdf"]
    assert main(["urdf", "--out", str(user), "--force"]) == 0
    out = capsys.readouterr().out.split()
    assert out == [str(user / "veloce.urdf"), str(user / "veloce_closures.yaml")]
    assert "my own" not in (user / "veloce.urdf").read_text() and (user / "notes.txt").read_text() == "mine\n"
    assert main(["urdf", "--out", str(user)]) == 0  # now the folder is veloce-pin's: no --force needed
