"""Model-free comparison of two repeats of one motion (diagnosis/repeats.py, ``veloce-pin compare-runs``)."""
import json

import numpy as np
import pytest

from tests.shared_data import shared_data
from tests.test_diagnosis_generic import EPS, _excitation
from veloce_pin.diagnosis.repeats import compare_repeats
from veloce_pin.exceptions import DataError
from veloce_pin.measurement.logs import Log, write_log

DT = 5e-3  # s


def _slow_noise(rng, shape, tau_s=1.0, rms=0.1):
    """AR(1) noise of correlation time ``tau_s`` [s] and RMS ``rms`` [N m]: as slow as the motion."""
    a, e, x = np.exp(-DT / tau_s), rng.normal(size=shape), np.zeros(shape)
    for i in range(1, shape[0]):
        x[i] = a * x[i - 1] + e[i]
    return rms * x / x.std(axis=0)


def _runs(d_coulomb_Nm=0.0, seed=0, n=3, shift_s=0.0, other_motion=False):
    """Two runs of one Fourier excitation (3 joints, 25 s): the same friction and gravity-like torque, each with its
    own slow noise (0.1 N m RMS, 1 s correlation) and white noise; run B's Coulomb friction of joint 2 larger by
    ``d_coulomb_Nm``, B started ``shift_s`` later in the motion."""
    rng, t, q, dq, ddq = _excitation(n, T=25.0, seed=seed, dt=DT)
    base = 0.5 * np.tanh(dq / EPS) + 0.2 * dq + 2.0 * np.sin(q)
    logs = []
    for k in (0, 1):
        tau = base + _slow_noise(rng, q.shape) + rng.normal(0, 0.02, q.shape)
        if k == 1:
            tau[:, 1] += d_coulomb_Nm * np.tanh(dq[:, 1] / EPS)
        qk, dqk = (q, dq) if not (k == 1 and other_motion) else (q[::-1], -dq[::-1])
        m = int(round(shift_s / DT)) if k == 1 else 0
        logs.append(Log(t[m:] - t[m], qk[m:], tau[m:], dq_rad_s=dqk[m:]))  # its own clock, from its start
    return logs


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_repeats_of_an_unchanged_robot_show_no_change(seed):
    """Slow noise as slow as the motion, no change: no joint is reported changed (criterion fixed before the run:
    Holm-adjusted p >= 0.05 on every joint, for three seeds)."""
    r = compare_repeats(*_runs(0.0, seed))
    assert r.changed == []
    assert all(0 < j["p"] <= 1 and j["p_holm"] >= j["p"] for j in r.joints)
    assert abs(r.shift_s) < 1e-9 and r.samples > 4000


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_coulomb_change_of_one_joint_is_found_and_named(seed):
    """Run B's Coulomb friction of joint 2 larger by 0.2 N m (twice the slow noise's RMS): joint 2, and only it,
    changed; the law that explains its difference best is Coulomb friction; its fitted change is about -0.2 N m
    (tau_A - tau_B); 0.1 N m is still found."""
    r = compare_repeats(*_runs(0.2, seed))
    assert r.changed == [2]
    j2 = r.joints[1]
    assert j2["largest_effect"] == "coulomb_friction" and j2["largest_effect_fraction"] > 0.5
    assert compare_repeats(*_runs(0.1, seed)).changed == [2]


def test_a_time_shift_between_the_runs_is_found():
    r = compare_repeats(*_runs(0.0, 0, shift_s=0.25))  # B started 0.25 s later in the motion
    assert r.shift_s == pytest.approx(-0.25, abs=DT)
    assert max(m for m in r.mismatch if m is not None) < 0.01


def test_another_motion_is_refused_naming_the_joint():
    with pytest.raises(DataError, match=r"not a repeat of run A's motion: joint 1 positions differ"):
        compare_repeats(*_runs(0.0, 0, other_motion=True))


def _at_rest(lg, j):
    """``lg`` with joint ``j`` (0-based) held at its first position."""
    q, dq = lg.q_rad.copy(), lg.dq_rad_s.copy()
    q[:, j], dq[:, j] = q[0, j], 0.0
    return Log(lg.t_s, q, lg.tau_Nm, dq_rad_s=dq)


def _cut(lg, t0, t1):
    """The samples of ``lg`` in [t0, t1) [s], on a clock from their start."""
    i = (lg.t_s >= t0) & (lg.t_s < t1)
    return Log(lg.t_s[i] - lg.t_s[i][0], lg.q_rad[i], lg.tau_Nm[i], dq_rad_s=lg.dq_rad_s[i])


def _regular(lg):
    """``lg`` on a regular clock of period DT (a window of a jittered clock has another median period)."""
    return Log(DT * np.arange(lg.t_s.size), lg.q_rad, lg.tau_Nm, dq_rad_s=lg.dq_rad_s)


def _one_error_line(capsys, *argv):
    from veloce_pin.cli import main

    assert main(["compare-runs", *map(str, argv), "--surrogates", "199"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0], err
    return err[0]


def test_a_joint_at_rest_in_both_runs_gives_no_nan():
    a, b = (_at_rest(lg, 2) for lg in _runs(0.0, 0))
    r = compare_repeats(a, b, n_surrogates=199)
    j = r.to_json()
    assert r.changed == [] and j["position_mismatch"][2] is None
    assert j["joints"][2]["p"] is None and "does not move" in j["joints"][2]["reason"]
    assert "NaN" not in json.dumps(j)


def test_one_recording_given_as_two_runs_is_refused(tmp_path, capsys):
    """a copy, a time window of the run (10 s of its 25 s, 2 s in) and the run with its torques changed by 1e-15
    (relative, below float resolution) are one recording, refused; the two simulated repeats are not."""
    a = _regular(_runs(0.0, 0)[0])
    window = _cut(a, 2.0, 12.0)
    tiny = Log(a.t_s, a.q_rad, a.tau_Nm * (1 + 1e-15), dq_rad_s=a.dq_rad_s)
    assert not np.array_equal(tiny.tau_Nm, a.tau_Nm)
    for b in (Log(a.t_s.copy(), a.q_rad.copy(), a.tau_Nm.copy(), dq_rad_s=a.dq_rad_s.copy()), window, tiny):
        for x, y in ((a, b), (b, a)):
            with pytest.raises(DataError, match=r"repeats run A's samples exactly.*the same recording, not a repeat"):
                compare_repeats(x, y, n_surrogates=199)
    pa, pw = write_log(tmp_path / "a.csv", a), write_log(tmp_path / "w.csv", window)
    line = _one_error_line(capsys, pa, pw)
    assert "the same recording" in line and "w.csv" in line and "a.csv" in line


def test_a_joint_at_rest_in_one_run_only_is_refused_naming_the_run(tmp_path, capsys):
    """joint 3 held still in one run and moving in the other: not repeats, whichever run is A."""
    a, b = _runs(0.0, 0)
    with pytest.raises(DataError, match=r"joint 3 is at rest in run A and moves in run B.*not repeats"):
        compare_repeats(_at_rest(a, 2), b, n_surrogates=199)
    with pytest.raises(DataError, match=r"joint 3 is at rest in run B and moves in run A.*not repeats"):
        compare_repeats(a, _at_rest(b, 2), n_surrogates=199)
    pa, pb = write_log(tmp_path / "still3.csv", _at_rest(a, 2)), write_log(tmp_path / "b.csv", b)
    line = _one_error_line(capsys, pb, pa)
    assert "joint 3 is at rest in run B" in line and "still3.csv" in line


def test_a_short_overlap_is_refused_whichever_run_is_short(tmp_path, capsys):
    """3 s of a run against the other's 25 s is refused in either order (less than half of the long run); two 4-s runs
    overlap over half of each but less than MIN_OVERLAP_S = 5 s, refused; two 8-s runs are compared with the warning
    of an overlap under CALIBRATED_OVERLAP_S = 15 s, two 20-s runs without it."""
    from veloce_pin.diagnosis.repeats import CALIBRATED_OVERLAP_S, MIN_OVERLAP_S

    assert (MIN_OVERLAP_S, CALIBRATED_OVERLAP_S) == (5.0, 15.0)
    a, b = (_regular(lg) for lg in _runs(0.0, 0))
    short = _cut(a, 0.0, 3.0)
    with pytest.raises(DataError, match=r"less than half of the 2\d\.\d+ s of run B: not repeats"):
        compare_repeats(short, b, n_surrogates=199)
    with pytest.raises(DataError, match=r"less than half of the 2\d\.\d+ s of run A: not repeats"):
        compare_repeats(b, short, n_surrogates=199)
    with pytest.raises(DataError, match=r"overlap over 3\.\d+ s only, less than 5 s"):
        compare_repeats(_cut(a, 0.0, 4.0), _cut(b, 0.0, 4.0), n_surrogates=199)
    mid = compare_repeats(_cut(a, 0.0, 8.0), _cut(b, 0.0, 8.0), n_surrogates=199)
    assert len(mid.warnings) == 1 and "less than 15 s" in mid.warnings[0] and mid.warnings[0] in mid.lines()
    assert mid.to_json()["warnings"] == mid.warnings
    long = compare_repeats(_cut(a, 0.0, 20.0), _cut(b, 0.0, 20.0), n_surrogates=199)
    assert long.warnings == [] and long.samples > 3900
    pa, pb = write_log(tmp_path / "short.csv", short), write_log(tmp_path / "b.csv", b)
    line = _one_error_line(capsys, pa, pb)
    assert "less than half" in line and "b.csv" in line


@pytest.mark.parametrize("seed", [0, 1])
def test_a_significant_difference_below_the_resolution_floor_is_no_change(seed, capsys):
    """run B is run A plus a Coulomb-friction difference on joint 2 and independent white noise a tenth of it, on
    every joint. The test is scale-free (the same p at any size), so joint 2 is significant both times; at 1e-4 of
    joint 2's RMS torque (a tenth of the 0.1 % floor) it is reported below the resolution floor, not changed; at 1e-2
    (ten times the floor) it changed. The white noise may make another joint significant (Holm's 5 %: joint 3 on
    seed 1): below the floor too in the small case."""
    from veloce_pin.diagnosis.repeats import RESOLUTION_FLOOR

    a, _ = _runs(0.0, seed)
    rng = np.random.default_rng(10 + seed)
    rms2 = float(np.sqrt(np.mean(a.tau_Nm[:, 1] ** 2)))
    coulomb = np.tanh(a.dq_rad_s[:, 1] / EPS)
    out = {}
    for size in (0.1 * RESOLUTION_FLOOR, 10 * RESOLUTION_FLOOR):
        tau = a.tau_Nm + 0.1 * size * rms2 * rng.normal(size=a.tau_Nm.shape)
        tau[:, 1] += size * rms2 * coulomb
        r = compare_repeats(a, Log(a.t_s, a.q_rad, tau, dq_rad_s=a.dq_rad_s), n_surrogates=199, seed=seed)
        assert r.joints[1]["significant"]
        out[size] = r
    low, high = out[0.1 * RESOLUTION_FLOOR], out[10 * RESOLUTION_FLOOR]
    assert low.changed == [] and 2 in low.below_floor and 2 in high.changed and 2 not in high.below_floor
    j2 = low.to_json()["joints"][1]
    assert j2["below_resolution_floor"] and j2["explained_rms_Nm"] < j2["resolution_floor_Nm"]
    text = "\n".join(low.lines())
    assert "CHANGED" not in text and "below the resolution floor" in text.splitlines()[3]
    assert "CHANGED" in "\n".join(high.lines()).splitlines()[3]


def test_different_joint_counts_are_refused():
    a, b = _runs(0.0, 0)
    b2 = Log(b.t_s, b.q_rad[:, :2], b.tau_Nm[:, :2], dq_rad_s=b.dq_rad_s[:, :2])
    with pytest.raises(DataError, match=r"different joint counts \(3 and 2\)"):
        compare_repeats(a, b2)


def test_runs_too_coarse_for_the_fixed_window_say_log_faster():
    """compare-runs has no window option: the remedy it names is the one its user has."""
    a, b = (Log(lg.t_s[::20], lg.q_rad[::20], lg.tau_Nm[::20], dq_rad_s=lg.dq_rad_s[::20]) for lg in _runs(0.0, 0))
    with pytest.raises(DataError, match=r"holds only \d sample.*: log faster \(compare-runs") as e:
        compare_repeats(a, b)
    assert "widen" not in str(e.value)


def test_joints_are_paired_by_name_when_both_runs_name_them():
    """Run B with its joint columns in another order (a bag's JointState order) is the same run once paired by name: a
    Coulomb change of joint 2 is found on joint 2; runs naming other joints are refused."""
    from dataclasses import replace

    a, b = _runs(d_coulomb_Nm=0.3, seed=3)
    names = ("j1", "j2", "j3")
    a = replace(a, joint_names=names)
    b = replace(b, joint_names=names).with_joint_order(("j3", "j1", "j2"))
    assert np.array_equal(b.q_rad[:, 0], a.q_rad[:, 2])  # the columns did move
    r = compare_repeats(a, b, n_surrogates=199)
    assert r.changed == [2] and r.joint_names == list(names)
    with pytest.raises(DataError, match="not one robot's"):
        compare_repeats(a, replace(b, joint_names=("j3", "j1", "elbow")), n_surrogates=199)


def test_cli_compare_runs(tmp_path, capsys):
    from veloce_pin.cli import main

    a, b = _runs(0.2, 0)
    pa, pb = write_log(tmp_path / "a.csv", a), write_log(tmp_path / "b.csv", b)
    assert main(["compare-runs", str(pa), str(pb), "--json", "--surrogates", "500"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["changed_joints"] == [2] and j["settings"]["n_surrogates"] == 500
    assert main(["compare-runs", str(pa), str(pb)]) == 0
    assert "changed" in capsys.readouterr().out.lower()
    assert main(["compare-runs", str(pa), str(pb), "--alpha", "1.5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--alpha must be strictly between 0 and 1" in err[0]
    assert main(["compare-runs", str(pa), str(tmp_path / "none.csv")]) == 2


def _kuka():
    return shared_data("kuka-lwr4-flobaroid")


@pytest.mark.slow
def test_kuka_repeats_show_no_change_the_test_can_prove():
    """The two KUKA LWR4+ repeats (the README's figures): aligned with a one-sample shift, positions within 0.1 % of
    each joint's motion, and no joint's torque difference explained by the laws beyond its surrogates after Holm's
    correction; the smallest unadjusted p are joints 7 and 3. With a single Stribeck velocity (0.1 rad/s) joint 3's
    p is the smallest, below 0.05, and still not after the correction."""
    if not _kuka().is_dir():
        pytest.skip(f"real KUKA LWR4+ runs not found at {_kuka()} (set VELOCE_PIN_SHARED_DATA)")
    from veloce_pin.measurement.logs import load_log

    r = compare_repeats(load_log(_kuka() / "measurements_1.npz"), load_log(_kuka() / "measurements_2.npz"))
    print("\n".join(r.lines()))
    assert 0 < r.shift_s < 0.01 and max(r.mismatch) < 0.001
    assert r.changed == []
    p = [j["p"] for j in r.joints]
    assert sorted(range(7), key=p.__getitem__)[:2] == [6, 2]
    from veloce_pin.diagnosis import effects as fx

    one = [fx.CoulombFriction(), fx.ViscousFriction(), fx.StribeckFriction(0.1), fx.PositionSpring(), fx.TorqueGain()]
    r1 = compare_repeats(load_log(_kuka() / "measurements_1.npz"), load_log(_kuka() / "measurements_2.npz"),
                         effects=one)
    print("\n".join(r1.lines()))
    p1 = [j["p"] for j in r1.joints]
    assert int(np.argmin(p1)) == 2 and p1[2] < 0.05 and r1.changed == []
