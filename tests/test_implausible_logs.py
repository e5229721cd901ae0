"""Logs and inputs in another unit than the model, or inconsistent with themselves: a position far outside a URDF
joint's limits (degrees given as rad), a torque far above its effort limit (mN m given as N m), a logged velocity
that is not on the scale of the positions' derivative, a trajectory whose position steps under all-zero derivative
columns, one CSV column read by two ``--map`` entries. Each is refused with one line naming the file and the joint,
column or entry, and so is a log of another robot (its robot or joint names); the real KUKA LWR4+ and Franka Panda
logs (shared data, skipped where absent) pass every check."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from cli_checks import ONE_JOINT_URDF, fails  # tests/ helper

from tests.shared_data import shared_data
from veloce_pin.diagnosis.urdf_model import EFFORT_LIMIT_FACTOR, UrdfModel
from veloce_pin.exceptions import DataError, LogFormatError
from veloce_pin.measurement.checks import (
    MAX_VELOCITY_SCALE,
    MIN_VELOCITY_SCALE,
    check_excitation,
    velocity_scale,
)
from veloce_pin.measurement.logs import Log, load_log
from veloce_pin.sim.trajectories import TRAJECTORY_COLUMNS, read_trajectory_csv

KUKA = shared_data("kuka-lwr4-flobaroid")
PANDA = shared_data("panda-gaz2019")
PANDA_URDF, PANDA_LOCK = "panda_description/urdf/panda.urdf", ["panda_finger_joint1", "panda_finger_joint2"]
N, DT = 400, 4e-3  # samples and step [s] of the synthetic one-joint logs


def one_joint_urdf(tmp_path):
    p = tmp_path / "one.urdf"
    p.write_text(ONE_JOINT_URDF)  # joint 'j1', limits [-3, 3] rad, effort 10 N m
    return p


def npz_log(path, q_scale=1.0, tau_scale=1.0, dq_scale=1.0):
    """A FloBaRoID .npz of one joint, q = 1.5 sin(2 t) rad with its derivative as velocity and a few N m of torque,
    each scaled (a unit error; ``q_scale`` scales the velocity too: the joint's unit)."""
    t = np.arange(N) * DT
    q = 1.5 * np.sin(2 * t)[:, None]
    np.savez(path, times=1.7e9 + t, positions=q_scale * q, velocities=q_scale * dq_scale * 3.0 * np.cos(2 * t)[:, None],
             torques=tau_scale * (2.0 * q + 0.3 * np.cos(2 * t)[:, None]))
    return path


def kuka_logs():
    if not KUKA.is_dir():
        pytest.skip(f"shared KUKA LWR4+ data not found at {KUKA} (set VELOCE_PIN_SHARED_DATA)")
    return [load_log(KUKA / f"measurements_{k}.npz") for k in (1, 2)]


# ------------------------------------------------------------------------------------------------- URDF limits
def test_positions_in_degrees_are_refused_naming_log_and_joint(tmp_path, capfd):
    log = npz_log(tmp_path / "deg.npz", q_scale=180 / np.pi)
    line = fails(capfd, "diagnose", log, "--urdf", one_joint_urdf(tmp_path))
    for w in ("deg.npz", "joint 1 ('j1')", "moves over 90.27 rad", "[-3, 3] rad", "degrees"):
        assert w in line, line


def test_a_span_just_wider_than_the_range_passes_and_an_offset_is_no_unit_error(tmp_path):
    """Within the margin (10 % of the range + 0.1 rad: a span up to 6.7 rad on +-3 rad) the span is credible; a
    motion shifted off the limits (an encoder zero that is not the URDF's, a whole turn) keeps its span and passes."""
    model = UrdfModel(one_joint_urdf(tmp_path))
    span = float(np.ptp(load_log(npz_log(tmp_path / "base.npz")).q_rad))  # of the unscaled log [rad]
    model.check_log(load_log(npz_log(tmp_path / "near.npz", q_scale=6.6 / span)), source="near")
    with pytest.raises(DataError, match=r"near: joint 1 .* moves over 6\.8 rad"):
        model.check_log(load_log(npz_log(tmp_path / "far.npz", q_scale=6.8 / span)), source="near")
    shifted = load_log(npz_log(tmp_path / "turn.npz"))
    shifted = Log(shifted.t_s, shifted.q_rad + 2 * np.pi, shifted.tau_Nm, dq_rad_s=shifted.dq_rad_s)
    model.check_log(shifted, source="turn")


def test_torques_in_mNm_are_refused_naming_log_joint_and_effort(tmp_path, capfd):
    log = npz_log(tmp_path / "mNm.npz", tau_scale=1000.0)
    line = fails(capfd, "diagnose", log, "--urdf", one_joint_urdf(tmp_path))
    for w in ("mNm.npz", "joint 1 ('j1')", "tau1", "effort limit 10 N m", "mN m"):
        assert w in line, line
    model = UrdfModel(one_joint_urdf(tmp_path))  # 3 N m peak against 10 N m: 0.3, fine; x 10: 3.0, at the bound
    model.check_log(load_log(npz_log(tmp_path / "ok.npz", tau_scale=EFFORT_LIMIT_FACTOR * 10 / 3.3)))


def test_a_joint_without_limits_or_effort_is_not_checked(tmp_path):
    urdf = tmp_path / "free.urdf"
    urdf.write_text(ONE_JOINT_URDF.replace('lower="-3" upper="3" effort="10"', 'lower="0" upper="0" effort="0"'))
    UrdfModel(urdf).check_log(load_log(npz_log(tmp_path / "big.npz", q_scale=100.0, tau_scale=100.0)))


# ------------------------------------------------------------------------------------------------- velocity scale
def test_velocities_inconsistent_with_the_positions_are_refused(tmp_path, capfd):
    log = npz_log(tmp_path / "vel.npz", dq_scale=50.0)
    line = fails(capfd, "diagnose", log, "--urdf", one_joint_urdf(tmp_path))
    for w in ("vel.npz", "dq1", "50", "time derivative of q1"):
        assert w in line, line
    for scale in (-1.0, 0.3, 2.5):  # a sign error, too small, too large
        with pytest.raises(DataError, match="dq1"):
            check_excitation(load_log(npz_log(tmp_path / "v.npz", dq_scale=scale)), source="v")


def test_velocity_scale_is_a_scale_check_not_a_sample_check(tmp_path):
    """A velocity delayed by 50 ms, filtered, noisy, on positions quantised to 1e-3 rad: still about 1."""
    t = np.arange(N) * DT
    rng = np.random.default_rng(0)
    q = np.round(1.5 * np.sin(2 * t) / 1e-3) * 1e-3
    dq = 3.0 * np.cos(2 * (t - 0.05)) + 0.05 * rng.standard_normal(N)
    s = velocity_scale(t, q[:, None], dq[:, None])
    assert 0.95 < s[0] < 1.05, s
    lg = Log(t, q[:, None], np.cos(t)[:, None], dq_rad_s=dq[:, None])
    check_excitation(lg, source="delayed")


# ------------------------------------------------------------------------------------------------- trajectories
def _trajectory(path, z, dz, ddz, dt=1e-3):
    n = z.size
    cols = {c: np.zeros(n) for c in TRAJECTORY_COLUMNS}
    cols.update(t_s=np.arange(n) * dt, z_m=z, dz_m_s=dz, ddz_m_s2=ddz)
    rows = np.column_stack([cols[c] for c in TRAJECTORY_COLUMNS])
    path.write_text(",".join(TRAJECTORY_COLUMNS) + "\n" + "".join(",".join(f"{v:.17g}" for v in r) + "\n"
                                                                  for r in rows))
    return path


def test_a_position_step_under_zero_derivative_columns_is_refused(tmp_path):
    z = np.where(np.arange(2000) < 1000, -0.55, -0.50)
    with pytest.raises(LogFormatError) as err:
        read_trajectory_csv(_trajectory(tmp_path / "jump.csv", z, 0 * z, 0 * z))
    msg = str(err.value)
    assert "jump.csv" in msg and "'dz_m_s'" in msg and "data row 1001" in msg and "not the time derivative" in msg


def test_an_acceleration_junction_still_passes(tmp_path):
    """A bang-bang acceleration (jumps at the junctions) with its exact velocity and position: the one-sided
    differences are allowed where a derivative jumps."""
    t = np.arange(600) * 1e-3
    a = np.where(t < 0.3, 2.0, -2.0)
    v = np.where(t < 0.3, 2.0 * t, 0.6 - 2.0 * (t - 0.3))
    z = np.where(t < 0.3, t ** 2, 0.09 + 0.6 * (t - 0.3) - (t - 0.3) ** 2) - 0.55
    read_trajectory_csv(_trajectory(tmp_path / "bang.csv", z, v, a))


# ------------------------------------------------------------------------------------------------- --map
def test_one_csv_column_read_by_two_map_entries_is_refused(tmp_path, capfd):
    csv = tmp_path / "mine.csv"
    t = np.arange(N) * DT
    csv.write_text("time,pos_0,eff_0\n" + "".join(f"{a:.17g},{np.sin(a):.17g},{np.cos(a):.17g}\n" for a in t))
    (tmp_path / "m.yaml").write_text('t: time\nq{i}: "pos_{i-1}"\ntau{i}: "pos_{i-1}"\n')
    line = fails(capfd, "diagnose", csv, "--urdf", one_joint_urdf(tmp_path), "--map", tmp_path / "m.yaml")
    for w in ("m.yaml", "'q{i}' (q1_rad)", "'tau{i}' (tau1_Nm)", "'pos_0'"):
        assert w in line, line
    (tmp_path / "m2.yaml").write_text("t: time\nq1: pos_0\ntau1: pos_0\n")
    line = fails(capfd, "diagnose", csv, "--urdf", one_joint_urdf(tmp_path), "--map", tmp_path / "m2.yaml")
    assert "m2.yaml" in line and "'q1' (q1_rad)" in line and "'tau1' (tau1_Nm)" in line, line


# ------------------------------------------------------------------------------------------------- real logs
def test_real_kuka_and_panda_logs_pass_the_plausibility_checks():
    logs = [(lg, UrdfModel(KUKA / "kuka_lwr4.urdf")) for lg in kuka_logs()]
    if not PANDA.is_dir():
        pytest.skip(f"shared Panda gaz2019 data not found at {PANDA} (set VELOCE_PIN_SHARED_DATA)")
    panda = UrdfModel(PANDA_URDF, lock=PANDA_LOCK)
    logs.append((load_log(PANDA, joint_names=panda.joint_names), panda))
    for lg, model in logs:
        check_excitation(lg, n_joints=model.n, source="real")
        model.check_log(lg, source="real")
        s = velocity_scale(lg.t_s, lg.q_rad, lg.dq_rad_s, lg.segments)
        assert np.all((0.99 < s) & (s < 1.01)), s  # far inside the band
        assert MIN_VELOCITY_SCALE < 0.99 and MAX_VELOCITY_SCALE > 1.01


def test_a_log_of_another_robot_is_refused_by_its_robot_or_joint_names(tmp_path):
    """A log naming its robot must share a word with the URDF's robot or file name, a log naming its joints must name
    the URDF's; the real Panda log with the KUKA URDF (seven joints each) is refused, with the Panda URDF it passes
    (the test above)."""
    model = UrdfModel(one_joint_urdf(tmp_path))  # <robot name="one">, joint 'j1'
    t = np.arange(N) * DT
    q = 1.5 * np.sin(2 * t)[:, None]
    base = dict(t_s=t, q_rad=q, tau_Nm=0.1 * q)
    for meta in ({"robot": "one"}, {"robot": "One arm"}, {}, {"robot": ""}):
        model.check_log(Log(**base, meta=meta), source="ok")
    model.check_log(Log(**base, joint_names=("j1",)), source="ok")
    with pytest.raises(DataError, match="a log of the robot 'franka_emika_panda', and the URDF one.urdf is 'one'"):
        model.check_log(Log(**base, meta={"robot": "franka_emika_panda"}), source="x")
    with pytest.raises(DataError, match="the log's joints are panda_joint1, the URDF's one.urdf j1"):
        model.check_log(Log(**base, joint_names=("panda_joint1",)), source="x")
    if not (KUKA.is_dir() and PANDA.is_dir()):
        pytest.skip("shared KUKA or Panda data not found (set VELOCE_PIN_SHARED_DATA)")
    kuka = UrdfModel(KUKA / "kuka_lwr4.urdf")
    with pytest.raises(DataError, match="'franka_emika_panda', and the URDF kuka_lwr4.urdf is 'kuka-lwr'"):
        kuka.check_log(load_log(PANDA, joint_names=kuka.joint_names), source="panda")


def test_one_scored_joint_of_a_real_log_prints_no_numpy_warning(tmp_path, capfd):
    """``diagnose --joints 1`` on 3 s of KUKA run 1: the base parameters of the links joint 1 does not carry have
    all-zero columns; their covariance used to overflow (a RuntimeWarning on stderr)."""
    from veloce_pin.cli import main

    lg = kuka_logs()[0]
    raw = np.load(KUKA / "measurements_1.npz")
    keep = np.asarray(raw["times"]) - raw["times"][0] <= 3.0
    np.savez(tmp_path / "k3.npz", **{k: np.asarray(raw[k])[keep] for k in ("times", "positions", "velocities",
                                                                            "torques")})
    assert lg.n_joints == 7
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rc = main(["diagnose", str(tmp_path / "k3.npz"), "--urdf", str(KUKA / "kuka_lwr4.urdf"), "--joints", "1"])
    err = capfd.readouterr().err
    assert rc == 0 and err.strip() == "", err
