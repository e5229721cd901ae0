"""Generic diagnosis: engine on synthetic data, UR5 simulated log with a known hidden effect,
no-hidden-effect log names nothing, bad inputs give clear errors."""
import json

import numpy as np
import pytest

from veloce_pin.cli import main
from veloce_pin.diagnosis import diagnose
from veloce_pin.diagnosis.urdf_model import UrdfModel
from veloce_pin.exceptions import ModelError
from veloce_pin.measurement.logs import Log, write_log

EPS = 0.02  # rad/s, the library's Coulomb smoothing (truth written in the library's form)


class ZeroModel:
    """A nominal model predicting no torque (no Pinocchio): the engine does not depend on one."""

    name = "zero"

    def __init__(self, n):
        self.joint_names = [f"j{k + 1}" for k in range(n)]

    def nominal_torque(self, sig):
        return np.zeros_like(sig.q_rad)

    def model_effects(self):
        return []


def _excitation(n, T=20.0, seed=0, base_hz=0.15, amp=0.6, dt=1e-3):
    """Fourier-series joint trajectory (5 harmonics, period 1 / base_hz [s]) on jittered time stamps (dt +- 0.3 dt
    [s])."""
    rng = np.random.default_rng(seed)
    N = int(round(T / dt))
    t = np.cumsum(dt + rng.uniform(-0.3 * dt, 0.3 * dt, N))
    t -= t[0]
    q, dq, ddq = (np.zeros((N, n)) for _ in range(3))
    for i in range(5):
        w = 2 * np.pi * base_hz * (i + 1)
        a, b = rng.normal(0, amp, n) / (i + 1), rng.normal(0, amp, n) / (i + 1)
        s, c = np.sin(w * t)[:, None], np.cos(w * t)[:, None]
        q += a * s + b * c
        dq += w * (a * c - b * s)
        ddq += -w * w * (a * s + b * c)
    return rng, t, q, dq, ddq


def test_engine_synthetic_offset_and_friction():
    n = 3
    rng, t, q, dq, ddq = _excitation(n, T=15.0, seed=2)
    tau = np.zeros_like(q)
    tau[:, 0] += 0.4  # offset on joint 1
    tau[:, 2] += 0.8 * np.tanh(dq[:, 2] / EPS)  # Coulomb on joint 3
    tau += rng.normal(0, 0.02, tau.shape)
    res = diagnose(Log(t, q, tau, dq_rad_s=dq), ZeroModel(n))
    named = {(e["name"], tuple(e["joints"])) for e in res.to_json()["effects"]}
    assert named == {("torque_offset", (1,)), ("coulomb_friction", (3,))}
    by = {(e["name"], e["joints"][0]): e for e in res.to_json()["effects"]}
    assert abs(by["torque_offset", 1]["parameters"]["tau_0"] - 0.4) < 0.01
    assert abs(by["coulomb_friction", 3]["parameters"]["F_c"] - 0.8) < 0.016
    assert all(s > 0 for e in by.values() for s in e["stderr"].values())


def test_refit_and_with_parameters_are_consistent_with_the_selection():
    """engine.refit of the selected candidates on the SAME log returns the selection's parameters (same design,
    same weights); with_parameters(theta) with those parameters reproduces the effects' torque and residuals,
    and a changed parameter moves the residual by exactly its filtered column."""
    from veloce_pin.diagnosis import refit
    from veloce_pin.exceptions import VelocePinError

    n = 2
    rng, t, q, dq, ddq = _excitation(n, T=12.0, seed=4)
    tau = np.zeros_like(q)
    tau[:, 1] += 0.6 * np.tanh(dq[:, 1] / EPS) + 0.2
    tau += rng.normal(0, 0.02, tau.shape)
    log = Log(t, q, tau, dq_rad_s=dq)
    res = diagnose(log, ZeroModel(n))
    sel = res.selection
    assert {c.effect.name for c in sel.selected} == {"coulomb_friction", "torque_offset"}
    th = refit(log, ZeroModel(n), sel.selected, sel.weights)
    for a, b in zip(th, sel.theta):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)
    same = res.with_parameters(sel.theta, [None] * len(sel.theta))
    np.testing.assert_allclose(same.residual_after_Nm, res.residual_after_Nm, atol=1e-9)
    np.testing.assert_allclose(same.residual_raw_after_Nm, res.residual_raw_after_Nm, atol=1e-9)
    k = [c.effect.name for c in sel.selected].index("torque_offset")
    moved = [np.array(x) for x in sel.theta]
    moved[k] = moved[k] + 0.1
    r2 = res.with_parameters(moved, [None] * len(moved))
    np.testing.assert_allclose(res.residual_after_Nm[:, 1] - r2.residual_after_Nm[:, 1], 0.1, atol=1e-9)
    np.testing.assert_allclose(r2.residual_after_Nm[:, 0], res.residual_after_Nm[:, 0], atol=1e-12)
    with pytest.raises(VelocePinError, match="finite"):
        res.with_parameters([np.array([np.nan])] * len(moved), [None] * len(moved))


def test_negative_viscous_is_flagged():
    n = 1
    rng, t, q, dq, ddq = _excitation(n, T=10.0, seed=3)
    tau = -0.5 * dq + rng.normal(0, 0.02, dq.shape)
    res = diagnose(Log(t, q, tau, dq_rad_s=dq), ZeroModel(n))
    e = res.to_json()["effects"][0]
    assert e["name"] == "viscous_friction" and abs(e["parameters"]["F_v"] + 0.5) < 0.01
    assert any("non-physical" in f for f in e["flags"])


def _ur5_log(hidden, seed=0):
    m = UrdfModel("ur_description/urdf/ur5_robot.urdf")
    rng, t, q, dq, ddq = _excitation(m.n, seed=seed)
    tau = m.rnea(q, dq, ddq)
    if hidden:
        for j, (Fc, Fv) in HIDDEN.items():
            tau[:, j] += Fc * np.tanh(dq[:, j] / EPS) + Fv * dq[:, j]
    tau += rng.normal(0, 0.05, tau.shape)  # N m, torque noise
    q_meas = q + rng.normal(0, 1e-5, q.shape)  # rad, encoder noise; no measured velocity
    return Log(t, q_meas, tau), m


HIDDEN = {1: (1.5, 0.8), 3: (0.6, 0.3)}  # 0-based joints 2 and 4: (F_c [N m], F_v [N m s/rad])


def test_ur5_hidden_friction_named_exactly_and_recovered():
    log, m = _ur5_log(hidden=True)
    res = diagnose(log, m)
    j = res.to_json()
    named = sorted((e["name"], tuple(e["joints"])) for e in j["effects"])
    assert named == sorted([("coulomb_friction", (2,)), ("viscous_friction", (2,)),
                            ("coulomb_friction", (4,)), ("viscous_friction", (4,))])
    for e in j["effects"]:
        Fc, Fv = HIDDEN[e["joints"][0] - 1]
        truth = Fc if e["name"] == "coulomb_friction" else Fv
        (val,), (se,) = e["parameters"].values(), e["stderr"].values()
        assert abs(val - truth) < 0.01 * truth  # within 1 %
        assert abs(val - truth) < 4 * se + 1e-3
    assert j["residual_rms_after_Nm"][1] < 0.05 * j["residual_rms_before_Nm"][1]


def test_ur5_no_hidden_effect_names_nothing():
    log, m = _ur5_log(hidden=False)
    j = diagnose(log, m).to_json()
    assert j["effects"] == []
    assert j["residual_rms_after_Nm"] == j["residual_rms_before_Nm"]
    assert "No effect" in j["verdict"]


def ur5_payload_log(seed=5):
    """A UR5 log whose truth carries a hidden 2 kg payload on the last link (a truth model built for the test)."""
    import pinocchio as pin

    m_true = UrdfModel("ur_description/urdf/ur5_robot.urdf")
    last = m_true.model.njoints - 1
    m_true.model.inertias[last] += pin.Inertia(2.0, np.array([0.0, 0.0, 0.05]), np.diag([1e-3, 1e-3, 1e-3]))
    m_true.data = m_true.model.createData()
    rng, t, q, dq, ddq = _excitation(m_true.n, seed=seed)
    tau = m_true.rnea(q, dq, ddq) + rng.normal(0, 0.05, q.shape)
    return Log(t, q, tau, dq_rad_s=dq)


def test_ur5_payload_named_as_rigid_body_parameters():
    res = diagnose(ur5_payload_log(), UrdfModel("ur_description/urdf/ur5_robot.urdf"))
    j = res.to_json()
    assert [e["name"] for e in j["effects"]] == ["rigid_body_parameters"]
    assert sum(j["residual_rms_after_Nm"]) < 0.2 * sum(j["residual_rms_before_Nm"])


def test_bad_inputs_cli(tmp_path, capsys):
    p = tmp_path / "bad.csv"
    p.write_text("t_s,q1_rad,tau1_Nm\n0,1,3\n0.1,1,3\n0.05,1,3\n")
    assert main(["diagnose", str(p), "--urdf", "ur_description/urdf/ur5_robot.urdf"]) == 2
    assert "data row 3" in capsys.readouterr().err
    p.write_text("t_s,q1_rad\n0,1\n0.1,1\n")
    assert main(["diagnose", str(p), "--urdf", "ur_description/urdf/ur5_robot.urdf"]) == 2
    assert "missing column 'tau1_Nm'" in capsys.readouterr().err
    assert main(["diagnose", str(p), "--urdf", "ur_description/urdf/ur5_robot.urdf", "--lock", "no_such_joint"]) == 2
    assert "no_such_joint" in capsys.readouterr().err
    assert main(["diagnose", str(p), "--model", "consistent"]) == 2  # the VELOCE model exists
    assert "missing column 'tau1_Nm'" in capsys.readouterr().err
    with pytest.raises(ModelError, match="nothing.urdf"):
        UrdfModel("nothing.urdf")


def test_joint_count_mismatch_and_cli_json(tmp_path, capsys):
    n = 6
    rng, t, q, dq, ddq = _excitation(n, T=6.0, seed=7)
    m = UrdfModel("ur_description/urdf/ur5_robot.urdf")
    log = Log(t, q, m.rnea(q, dq, ddq) + rng.normal(0, 0.05, q.shape))
    p = write_log(tmp_path / "ur5.csv", log)
    assert main(["diagnose", str(p), "--urdf", "ur_description/urdf/ur5_robot.urdf", "--json",
                 "--out", str(tmp_path / "out")]) == 0
    j = json.loads(capsys.readouterr().out)
    assert set(j) >= {"effects", "residual_rms_before_Nm", "residual_rms_after_Nm", "simulation_gap_before",
                      "simulation_gap_after", "verdict"}
    assert j["simulation_gap_before"] is None and len(j["residual_rms_after_Nm"]) == 6
    for f in ("diagnosis.json", "diagnosis.txt", "augmented_model.yaml", "diagnosis_before_after.png",
              "diagnosis_locate.png"):
        assert (tmp_path / "out" / f).stat().st_size > 0
    p3 = write_log(tmp_path / "three.csv", Log(t, q[:, :3], q[:, :3]))
    assert main(["diagnose", str(p3), "--urdf", "ur_description/urdf/ur5_robot.urdf"]) == 2
    assert "3 joints" in capsys.readouterr().err


def _offset_coulomb_log(seed, T=15.0, base_hz=0.15):
    rng, t, q, dq, ddq = _excitation(3, T=T, seed=seed, base_hz=base_hz)
    tau = np.zeros_like(q)
    tau[:, 0] += 0.4
    tau[:, 2] += 0.8 * np.tanh(dq[:, 2] / EPS)
    tau += rng.normal(0, 0.02, tau.shape)
    return Log(t, q, tau, dq_rad_s=dq)


@pytest.mark.slow
def test_heldout_repeat_warning_fires_on_a_periodic_tail_only():
    """A Fourier excitation of period 1 / 0.15 Hz = 6.7 s over 20 s: its tail replays the fit part (warned);
    the same series with a 50 s period over 20 s never repeats (no warning)."""
    periodic = diagnose(_offset_coulomb_log(2, T=20.0, base_hz=0.15), ZeroModel(3))
    fresh = diagnose(_offset_coulomb_log(2, T=20.0, base_hz=0.02), ZeroModel(3))
    jp, jf = periodic.to_json(), fresh.to_json()
    print("median normalised NN distance: periodic", jp["heldout_overlap"]["median_distance"],
          "non-repeating", jf["heldout_overlap"]["median_distance"])
    def repeat(j):
        return [w for w in j["warnings"] if "repeat" in w]

    assert jp["heldout_overlap"]["repeats"] and len(repeat(jp)) == 1
    assert not jf["heldout_overlap"]["repeats"] and repeat(jf) == []
    # (the slow series' tail moves joints 2 and 3 one way only: that is another warning, of its own test)
    assert any("one direction" in w and "joint(s) 2, 3 " in w for w in jf["warnings"])


@pytest.mark.slow
def test_several_logs_and_validation_logs():
    """Two fit logs (segments) and a validation log of other motions: the same effects named, the validation log
    is the held-out part, nothing filtered across a seam, and the written model applied to the validation log
    (no refit) gives the diagnosis' held-out residuals."""
    from veloce_pin.diagnosis.apply import apply_model

    logs = [_offset_coulomb_log(s) for s in (2, 3)]
    val = _offset_coulomb_log(4)
    res = diagnose(logs, ZeroModel(3), validation=[val])
    j = res.to_json()
    named = {(e["name"], tuple(e["joints"])) for e in j["effects"]}
    assert named == {("torque_offset", (1,)), ("coulomb_friction", (3,))}
    assert [g["role"] for g in j["segments"]] == ["fit", "fit", "validation"]
    a, b = j["segments"][2]["samples"]
    assert res.heldout_idx.min() >= a and res.heldout_idx.max() < b
    assert res.fit_idx.max() < a
    # per-log filtering: the first log's signals are those of a diagnosis of that log alone
    alone = diagnose(logs[0], ZeroModel(3))
    n0 = alone.signals.n_samples
    assert np.array_equal(res.signals.q_rad[:n0], alone.signals.q_rad)
    assert np.array_equal(res.residual_before_Nm[:n0], alone.residual_before_Nm)
    assert np.all(np.diff(res.signals.t_s) > 0)
    effects = [(c.effect, c.joints, t) for c, t in zip(res.selection.selected, res.selection.theta)]
    ap = apply_model(val, ZeroModel(3), effects)
    h = res.heldout_idx - a
    assert np.max(np.abs(ap.residual_after_Nm[h] - res.residual_after_Nm[res.heldout_idx])) < 1e-9


@pytest.mark.slow
def test_apply_cli_on_a_urdf_log(tmp_path, capsys):
    """`diagnose LOG --urdf F --out D` writes the complete model; `diagnose LOG --urdf F --apply D/...` reproduces
    the diagnosis' raw residuals after on the same log; a foreign file is refused with one line."""
    import yaml

    model = UrdfModel("ur_description/urdf/ur5_robot.urdf")
    rng, t, q, dq, ddq = _excitation(6, T=12.0, seed=5, amp=0.4)
    tau = model.rnea(q, dq, ddq) + 0.5 * np.tanh(dq / EPS) * (np.arange(6) == 1) + rng.normal(0, 0.02, q.shape)
    p = tmp_path / "ur5.csv"
    write_log(p, Log(t, q, tau, dq_rad_s=dq))
    assert main(["diagnose", str(p), "--urdf", "ur_description/urdf/ur5_robot.urdf", "--out", str(tmp_path / "d"),
                 "--json"]) == 0
    jd = json.loads(capsys.readouterr().out)
    spec = yaml.safe_load((tmp_path / "d" / "augmented_model.yaml").read_text())
    assert spec["nominal"]["kind"] == "urdf" and len(spec["nominal"]["sha256"]) == 64
    assert spec["signals"]["window_s"] == 0.05
    assert main(["diagnose", str(p), "--urdf", "ur_description/urdf/ur5_robot.urdf", "--apply",
                 str(tmp_path / "d" / "augmented_model.yaml"), "--json"]) == 0
    ja = json.loads(capsys.readouterr().out)
    assert ja["residual_rms_raw_after_sum_Nm"] < ja["residual_rms_raw_before_sum_Nm"]
    assert jd["effects"]
    # the fitted motion is recorded and reported; a log moving joint 2 further is warned about, that joint only
    assert list(spec["fitted_domain"]) == [f"{k + 1}:{n}" for k, n in enumerate(model.joint_names)]
    assert len(ja["outside_fitted_domain"]) == 6
    q2, dq2 = q.copy(), dq.copy()
    q2[:, 1], dq2[:, 1] = 1.5 * q[:, 1], 1.5 * dq[:, 1]
    write_log(tmp_path / "wide.csv", Log(t, q2, tau, dq_rad_s=dq2))
    assert main(["diagnose", str(tmp_path / "wide.csv"), "--urdf", "ur_description/urdf/ur5_robot.urdf", "--apply",
                 str(tmp_path / "d" / "augmented_model.yaml")]) == 0
    out = capsys.readouterr().out.splitlines()
    warned = [x for x in out if "warning:" in x]
    assert len(warned) == 1 and model.joint_names[1] in warned[0] and "outside the fitted position range" in warned[0]
    assert any("note: these logs move differently from the fitted motion" in x for x in out)
    # its own log repeats the fitted motion (the fit part itself, and a tail more than one excitation period on);
    # another trajectory of the same joint ranges does not (criterion: the threshold of the held-out repeat test)
    assert ja["fitted_motion_overlap"]["repeats"] and ja["fitted_motion_overlap"]["fraction_within_threshold"] > 0.9
    assert "*id" not in (tmp_path / "d" / "augmented_model.yaml").read_text()  # no YAML alias
    rng3, t3, q3, dq3, ddq3 = _excitation(6, T=12.0, seed=6, amp=0.4)
    tau3 = model.rnea(q3, dq3, ddq3) + 0.5 * np.tanh(dq3 / EPS) * (np.arange(6) == 1) + rng3.normal(0, 0.02, q3.shape)
    write_log(tmp_path / "other.csv", Log(t3, q3, tau3, dq_rad_s=dq3))
    assert main(["diagnose", str(tmp_path / "other.csv"), "--urdf", "ur_description/urdf/ur5_robot.urdf", "--apply",
                 str(tmp_path / "d" / "augmented_model.yaml"), "--json"]) == 0
    jo = json.loads(capsys.readouterr().out)
    print("fitted motion overlap: own log", ja["fitted_motion_overlap"], "; another trajectory",
          jo["fitted_motion_overlap"])
    assert not jo["fitted_motion_overlap"]["repeats"]
    assert jo["fitted_motion_overlap"]["median_distance"] > 10 * ja["fitted_motion_overlap"]["median_distance"]
    # a log at rest at a pose the fit passed through has no motion to compare: said so, not counted as a repeat
    n_rest = 600
    write_log(tmp_path / "rest.csv", Log(t[:n_rest], np.repeat(q[:1], n_rest, 0),
                                         np.repeat(tau[:1], n_rest, 0) + rng3.normal(0, 0.02, (n_rest, 6)),
                                         dq_rad_s=np.zeros((n_rest, 6))))
    assert main(["diagnose", str(tmp_path / "rest.csv"), "--urdf", "ur_description/urdf/ur5_robot.urdf", "--apply",
                 str(tmp_path / "d" / "augmented_model.yaml")]) == 0
    out = capsys.readouterr().out
    assert "note: no joint of these logs moves" in out and "repeat the motion" not in out, out
    bad = tmp_path / "bad.yaml"
    bad.write_text("nominal: {kind: urdf, urdf: x}\n")
    with pytest.raises(ModelError):
        from veloce_pin.diagnosis.report import load_augmented_model
        load_augmented_model(bad, model)


def _same_result(a, b, tol=1e-12, raw=True):
    """Two diagnoses agree: named effects, parameters, residuals (the raw ones too with ``raw``), splits and N_eff
    (``tol`` absolute)."""
    ja, jb = a.to_json(), b.to_json()
    assert [(e["name"], e["joints"]) for e in ja["effects"]] == [(e["name"], e["joints"]) for e in jb["effects"]]
    for ea, eb in zip(ja["effects"], jb["effects"]):
        assert all(abs(ea["parameters"][k] - eb["parameters"][k]) <= tol for k in ea["parameters"])
    assert np.array_equal(a.fit_idx, b.fit_idx) and np.array_equal(a.heldout_idx, b.heldout_idx)
    names = ("residual_before_Nm", "residual_after_Nm") + (("residual_raw_before_Nm", "residual_raw_after_Nm")
                                                           if raw else ())
    for name in names:
        assert np.max(np.abs(getattr(a, name) - getattr(b, name))) <= tol, name
    assert abs(a.selection.n_eff - b.selection.n_eff) <= tol * a.selection.n_eff
    assert [g["role"] for g in ja["segments"]] == [g["role"] for g in jb["segments"]]


@pytest.mark.slow
def test_a_concatenated_log_is_diagnosed_as_the_list_of_its_runs():
    """Two runs joined by concatenate_logs (one Log, two segments) give the result of the same runs as a list, to
    1e-12, with the held-out tail of each run and with a validation log; N_eff never counts the gap."""
    from veloce_pin.measurement.logs import concatenate_logs

    runs = [_offset_coulomb_log(s, T=6.0) for s in (2, 3)]
    joined = concatenate_logs(runs, gap_s=30.0)
    assert joined.n_segments == 2
    # the raw residuals: the strict xfail below
    _same_result(diagnose(joined, ZeroModel(3)), diagnose(runs, ZeroModel(3)), raw=False)
    val = _offset_coulomb_log(4, T=6.0)
    res = diagnose(joined, ZeroModel(3), validation=[val])
    _same_result(res, diagnose(runs, ZeroModel(3), validation=[val]), raw=False)
    d = sum(g["duration_s"] for g in res.to_json()["segments"][:2])
    assert res.selection.n_eff <= 3 * d / 0.05  # the 30 s gap is not counted
    # a validation log of two segments is the two validation runs
    _same_result(diagnose(runs[0], ZeroModel(3), validation=[concatenate_logs([runs[1], val])]),
                 diagnose(runs[0], ZeroModel(3), validation=[runs[1], val]))


@pytest.mark.slow
@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "the raw after-residuals of the two routes differ by 1.1e-12 N m: the joined log's second run has its time "
    "stamps 36 s later, so the local-polynomial derivatives behind the raw columns round differently (the error of "
    "q'' grows like ulp(t) / window^2); the smoothed residuals, parameters, splits and N_eff agree to 1e-12"))
def test_a_concatenated_log_gives_the_raw_residuals_of_the_list_to_1e12():
    from veloce_pin.measurement.logs import concatenate_logs

    runs = [_offset_coulomb_log(s, T=6.0) for s in (2, 3)]
    a, b = diagnose(concatenate_logs(runs, gap_s=30.0), ZeroModel(3)), diagnose(runs, ZeroModel(3))
    for name in ("residual_raw_before_Nm", "residual_raw_after_Nm"):
        assert np.max(np.abs(getattr(a, name) - getattr(b, name))) <= 1e-12, name


def _ur5_hidden_log(T=12.0, seed=5):
    model = UrdfModel("ur_description/urdf/ur5_robot.urdf")
    rng, t, q, dq, ddq = _excitation(6, T=T, seed=seed, amp=0.4)
    hidden = 0.5 * np.tanh(dq / EPS) * (np.arange(6) == 1) + 0.3 * np.tanh(dq / EPS) * (np.arange(6) == 4)
    tau = model.rnea(q, dq, ddq) + hidden + rng.normal(0, 0.02, q.shape)
    return model, Log(t, q, tau, dq_rad_s=dq)


@pytest.mark.slow
def test_joints_subset_scores_and_fits_those_joints_only():
    """--joints 1-3 on a UR5 log with Coulomb hidden on joints 2 and 5: nothing about joints 4-6 (per-joint figures
    of the scored joints, effects on them only, joint 5's friction not named), the residual before of joints 1-3
    equals the full run's (the nominal torque had every joint's state)."""
    model, log = _ur5_hidden_log()
    full = diagnose(log, model)
    sub = diagnose(log.with_scored_joints((0, 1, 2)), model)
    j = sub.to_json()
    assert j["scored_joints"] == [1, 2, 3] and j["joints"] == list(model.joint_names[:3])
    for key in ("residual_rms_before_Nm", "residual_rms_after_Nm", "residual_rms_raw_before_Nm",
                "residual_rms_raw_after_Nm"):
        assert len(j[key]) == 3
    assert set(j["effects_by_joint"]) == {"1", "2", "3"}
    assert all(set(e["joints"]) <= {1, 2, 3} for e in j["effects"])
    assert ("coulomb_friction", [2]) in [(e["name"], e["joints"]) for e in j["effects"]]
    assert np.array_equal(sub.residual_before_Nm, full.residual_before_Nm[:, :3])
    assert np.array_equal(sub.residual_raw_before_Nm, full.residual_raw_before_Nm[:, :3])
    assert np.array_equal(sub.rms("before"), full.rms("before")[:3])
    # non-contiguous subset: the model's joint numbers in the JSON
    j2 = diagnose(log.with_scored_joints((1, 4)), model).to_json()
    assert j2["scored_joints"] == [2, 5] and set(j2["effects_by_joint"]) == {"2", "5"}
    assert {("coulomb_friction", (2,)), ("coulomb_friction", (5,))} <= {(e["name"], tuple(e["joints"]))
                                                                       for e in j2["effects"]}


@pytest.mark.slow
def test_cli_stable_and_physical_on_a_urdf_log(tmp_path, capsys):
    """`diagnose --stable` (physically consistent by default on a URDF): selection frequencies and active
    constraints in the JSON and the text, the
    written model has no non-physical value, and `--apply` of it reproduces the diagnosis' residuals after."""
    from model_checks import check_physical_model_file  # tests/ helper

    from veloce_pin.diagnosis.apply import apply_model
    from veloce_pin.diagnosis.report import load_augmented_model

    model, log = _ur5_hidden_log()
    p = tmp_path / "ur5.csv"
    write_log(p, log)
    urdf = "ur_description/urdf/ur5_robot.urdf"
    assert main(["diagnose", str(p), "--urdf", urdf, "--stable", "--out", str(tmp_path / "d"),
                 "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["selection_frequency"] and all(0 < r["frequency"] <= 1 for r in j["selection_frequency"])
    named = {(e["name"], tuple(e["joints"])) for e in j["effects"]}
    assert {(r["effect"], tuple(r["joints"])) for r in j["selection_frequency"] if r["named"]} >= (
        named - {(n, jj) for n, jj in named if n == "rigid_body_parameters"}) - {("stribeck_friction", (2,))}
    assert {("coulomb_friction", (2,)), ("coulomb_friction", (5,))} <= named
    assert "physical_refit" in j and isinstance(j["active_constraints"], list)
    assert all(e["flags"] == [] for e in j["effects"])
    check_physical_model_file(tmp_path / "d" / "augmented_model.yaml", model)
    text = (tmp_path / "d" / "diagnosis.txt").read_text()
    assert "Selection frequency" in text and "Physically consistent refit" in text
    # the written (constrained) model applied to the same log reproduces the diagnosis' residuals after
    res = diagnose(log, model, stable=True)
    _, effects = load_augmented_model(tmp_path / "d" / "augmented_model.yaml", model)
    a = apply_model(log, model, effects)
    assert np.max(np.abs(a.residual_raw_after_Nm - res.residual_raw_after_Nm)) <= 1e-9
    assert abs(sum(res.to_json()["residual_rms_raw_after_Nm"]) - sum(j["residual_rms_raw_after_Nm"])) <= 1e-9
    assert main(["diagnose", str(p), "--urdf", urdf, "--apply", str(tmp_path / "d" / "augmented_model.yaml"),
                 "--least-squares"]) == 2
    capsys.readouterr()


def test_defaults_unchanged_by_the_opt_in_flags():
    """Without --stable, on a nominal without link parameters (physical refit off by default), the result has no
    refinement key (the plain selection)."""
    j = diagnose(_offset_coulomb_log(2), ZeroModel(3)).to_json()
    assert "selection_frequency" not in j and "active_constraints" not in j and j["scored_joints"] == [1, 2, 3]


def test_plain_friction_baseline_reported_on_the_same_heldout_samples():
    """The baseline every diagnosis reports (a plain per-joint Coulomb + viscous + offset fit on the same fit part):
    on a log whose torque IS that law plus 0.02 N m white noise, its raw held-out RMS is the noise level per joint
    (0.02 N m within 10 %, stated before measuring), the diagnosis that names the same law scores the same within
    5 % and is not warned about; an empty selection is compared with nothing."""
    rng, t, q, dq, ddq = _excitation(3, T=15.0, seed=4)
    tau = 0.5 * np.tanh(dq / EPS) + 0.3 * dq + np.array([0.2, -0.1, 0.4]) + rng.normal(0, 0.02, q.shape)
    res = diagnose(Log(t, q, tau, dq_rad_s=dq), ZeroModel(3), physical=False)
    j = res.to_json()
    b = j["baseline_plain_friction"]
    np.testing.assert_allclose(b["residual_rms_raw_Nm"], 0.02, rtol=0.1)
    assert len(b["residual_rms_Nm"]) == 3 and b["residual_rms_sum_Nm"] < b["residual_rms_raw_sum_Nm"]
    after = sum(j["residual_rms_raw_after_Nm"])
    assert abs(after - b["residual_rms_raw_sum_Nm"]) <= 0.05 * b["residual_rms_raw_sum_Nm"]
    assert not [w for w in j["warnings"] if "worse than" in w]
    empty = diagnose(Log(t, q, rng.normal(0, 0.02, q.shape), dq_rad_s=dq), ZeroModel(3)).to_json()
    assert empty["effects"] == [] and not [w for w in empty["warnings"] if "worse than" in w]


def test_one_direction_held_out_joint_is_warned():
    """Joint 1 reverses in the fit part but only goes one way in the held-out tail, where its truth
    tau = 0.5 + 0.5 sign(q') (an offset and a Coulomb friction that cancel when q' < 0) leaves nothing to score:
    the diagnosis is warned that its held-out part cannot tell Coulomb friction from an offset on joint 1 (and
    only on joint 1: joint 2 reverses everywhere)."""
    from veloce_pin.diagnosis.engine import ONE_DIRECTION_SPEED_RAD_S, one_direction_joints

    dt, T = 1e-3, 20.0
    t = np.arange(int(T / dt)) * dt
    w = 2 * np.pi * 0.4
    tail = t >= 0.7 * T - 0.5  # the last 30 % (and a filter window before it)
    q1 = np.where(tail, np.sin(w * (0.7 * T - 0.5)) - 0.3 * (t - (0.7 * T - 0.5)), np.sin(w * t))
    dq1 = np.where(tail, -0.3, w * np.cos(w * t))
    q2, dq2 = 0.5 * np.sin(1.3 * w * t), 0.65 * w * np.cos(1.3 * w * t)
    q, dq = np.column_stack([q1, q2]), np.column_stack([dq1, dq2])
    rng = np.random.default_rng(0)
    tau = np.column_stack([0.5 + 0.5 * np.tanh(dq1 / EPS), 0.3 * np.tanh(dq2 / EPS)]) + rng.normal(0, 0.01, q.shape)
    res = diagnose(Log(t, q, tau, dq_rad_s=dq), ZeroModel(2))
    assert one_direction_joints(res.signals, res.heldout_idx) == [0]
    assert one_direction_joints(res.signals, res.fit_idx) == []
    warned = [x for x in res.warnings() if "one direction" in x]
    assert len(warned) == 1 and "joint(s) 1 " in warned[0] and f"{ONE_DIRECTION_SPEED_RAD_S:g} rad/s" in warned[0]
    assert warned[0] in res.to_json()["warnings"]


def test_the_written_model_records_its_fitted_motion_and_apply_reports_leaving_it(tmp_path):
    """The model file records each joint's fit-part position range and largest speed; applied to a log whose joint 1
    moves twice as far and twice as fast (joints 2, 3 unchanged), the report gives the fraction of samples outside
    the range as counted on the raw positions (within 0.01, the filter's effect, stated before running), joints 2, 3
    about none; a file without the record reports None, and a broken record is refused naming the key."""
    import yaml

    from veloce_pin.diagnosis.apply import FITTED_MOTION_POINTS, apply_model
    from veloce_pin.diagnosis.report import augmented_model, fitted_domain, fitted_motion

    log = _offset_coulomb_log(2)
    res = diagnose(log, ZeroModel(3))
    spec = yaml.safe_load(yaml.safe_dump(augmented_model(res)))  # as written and read back
    dom = fitted_domain(spec, 3, "m.yaml")
    fit_t = (log.t_s >= res.signals.t_s[res.fit_idx[0]]) & (log.t_s <= res.signals.t_s[res.fit_idx[-1]])
    for j in range(3):
        assert abs(dom[j]["q_min_rad"] - log.q_rad[fit_t, j].min()) < 1e-3
        assert abs(dom[j]["q_max_rad"] - log.q_rad[fit_t, j].max()) < 1e-3
        assert abs(dom[j]["dq_abs_max_rad_s"] - np.abs(log.dq_rad_s[fit_t, j]).max()) < 2e-2
    q, dq = log.q_rad.copy(), log.dq_rad_s.copy()
    q[:, 0] *= 2.0
    dq[:, 0] *= 2.0
    wide = Log(log.t_s, q, log.tau_Nm, dq_rad_s=dq)
    effects = [(c.effect, c.joints, t) for c, t in zip(res.selection.selected, res.selection.theta)]
    ap = apply_model(wide, ZeroModel(3), effects, domain=dom)
    rows = ap.to_json()["outside_fitted_domain"]
    qi = q[ap.idx, 0]
    expected = np.mean((qi < dom[0]["q_min_rad"]) | (qi > dom[0]["q_max_rad"]))
    assert expected > 0.2
    assert abs(rows[0]["outside_q_range_fraction"] - expected) < 0.01
    assert abs(rows[0]["beyond_q_range_max_rad"] - max(qi.max() - dom[0]["q_max_rad"],
                                                       dom[0]["q_min_rad"] - qi.min())) < 2e-3
    assert rows[0]["above_dq_max_fraction"] > 0.05
    assert all(rows[j]["outside_q_range_fraction"] < 0.01 for j in (1, 2))
    lines = ap.domain_lines()
    assert len(lines) == 1 and lines[0].startswith(f"j1: {100 * expected:.0f}") and "extrapolated" in lines[0]
    assert apply_model(wide, ZeroModel(3), effects).to_json()["outside_fitted_domain"] is None
    del spec["fitted_domain"]
    assert fitted_domain(spec, 3, "m.yaml") is None
    bad = {"fitted_domain": {"2:j2": {"q_min_rad": 1.0, "q_max_rad": 0.0, "dq_abs_max_rad_s": 1.0}}}
    with pytest.raises(ModelError, match=r"m.yaml: fitted_domain '2:j2'"):
        fitted_domain(bad, 3, "m.yaml")
    with pytest.raises(ModelError, match=r"fitted_domain '1:j1': needs"):
        fitted_domain({"fitted_domain": {"1:j1": {"q_min_rad": 0.0}}}, 3, "m.yaml")
    # the fitted motion's points: the same as the fit part's (q, q') at a stride, the log itself repeats them and
    # the wide log does not; a file without them reports None; a broken record is refused naming the key
    fm = fitted_motion(spec, 3, "m.yaml")
    assert fm.joints == (0, 1, 2) and fm.points.shape == (FITTED_MOTION_POINTS, 6)
    z_fit = np.hstack([res.signals.q_rad[res.fit_idx], res.signals.dq_rad_s[res.fit_idx]])
    assert np.allclose(fm.points[0], z_fit[0], rtol=1e-5) and np.allclose(fm.points[-1], z_fit[-1], rtol=1e-5)
    assert np.allclose(fm.scale, np.std(z_fit, axis=0), rtol=1e-5)
    own = apply_model(log, ZeroModel(3), effects, motion=fm).to_json()["fitted_motion_overlap"]
    new = apply_model(wide, ZeroModel(3), effects, motion=fm)
    assert own["repeats"] and not new.fitted_motion_overlap["repeats"]
    assert new.motion_line().startswith("note: these logs move differently")
    del spec["fitted_motion"]
    assert fitted_motion(spec, 3, "m.yaml") is None
    good = {"joints": [1], "scale": [1.0, 1.0], "points_q_rad_dq_rad_s": [[0.0, 0.0]]}
    assert fitted_motion({"fitted_motion": good}, 3, "m.yaml").joints == (0,)
    for key, value, what in (("scale", [1.0, 0.0], "scale"), ("joints", [4], "joints"),
                             ("points_q_rad_dq_rad_s", [[0.0, float("nan")]], "points"), ("scale", "x", "needs")):
        with pytest.raises(ModelError, match=rf"m.yaml: fitted_motion: {what}"):
            fitted_motion({"fitted_motion": dict(good, **{key: value})}, 3, "m.yaml")


def test_a_model_written_with_any_accepted_degree_loads_and_a_degree_beyond_it_is_refused(tmp_path, capsys):
    """The filter degree has one bound (identification.settings.MAX_FILTER_DEGREE): a model the library writes with
    the highest accepted degree is applied by the CLI; diagnose refuses a degree above it before any work."""
    from cli_checks import ONE_JOINT_URDF  # tests/ helper

    from veloce_pin.diagnosis.report import urdf_nominal_spec, write_outputs
    from veloce_pin.exceptions import ArgumentError
    from veloce_pin.identification.settings import MAX_FILTER_DEGREE

    urdf = tmp_path / "one.urdf"
    urdf.write_text(ONE_JOINT_URDF)
    model = UrdfModel(urdf)
    rng, t, q, dq, ddq = _excitation(1, T=8.0, seed=3, amp=0.8)
    tau = model.rnea(q, dq, ddq) + 0.3 * np.tanh(dq / EPS) + rng.normal(0, 0.01, q.shape)
    log = Log(t, q, tau, dq_rad_s=dq)
    write_log(tmp_path / "one.csv", log)
    res = diagnose(log, model, window_s=0.08, degree=MAX_FILTER_DEGREE, physical=False, score="heldout")
    write_outputs(res, tmp_path / "d", urdf_nominal_spec(urdf))
    assert main(["diagnose", str(tmp_path / "one.csv"), "--urdf", str(urdf), "--apply",
                 str(tmp_path / "d" / "augmented_model.yaml"), "--json"]) == 0
    ja = json.loads(capsys.readouterr().out)
    assert ja["residual_rms_raw_after_sum_Nm"] < ja["residual_rms_raw_before_sum_Nm"]
    for bad in (MAX_FILTER_DEGREE + 1, 1, 3.0, True):  # 1: q'' needs degree 2
        with pytest.raises(ArgumentError, match="degree must be an integer"):
            diagnose(log, model, degree=bad)
