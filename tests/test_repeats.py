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


def test_identical_runs_and_a_joint_at_rest_give_no_nan():
    a, _ = _runs(0.0, 0)
    q = a.q_rad.copy()
    q[:, 2] = 0.3  # joint 3 at rest
    a = Log(a.t_s, q, a.tau_Nm, dq_rad_s=np.where(np.arange(3) == 2, 0.0, a.dq_rad_s))
    r = compare_repeats(a, a)
    j = r.to_json()
    assert r.changed == [] and j["position_mismatch"][2] is None
    assert j["joints"][2]["p"] is None and "does not move" in j["joints"][2]["reason"]
    assert all(jj["p"] == 1.0 and jj["explained_fraction"] == 0.0 for jj in j["joints"][:2])
    assert "NaN" not in json.dumps(j)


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
