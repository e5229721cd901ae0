"""The filter window chosen by the raw torque (veloce_pin.diagnosis.window) on simulated UR5 logs whose truth the
test knows: the URDF's rigid body, Coulomb + viscous friction on joints 2 and 4, torque noise 0.05 N m, encoder noise
1e-5 rad, 20 s at 1 kHz; the logged velocity exact or with white noise of 0.02 rad/s (about what differencing
1e-5 rad encoder readings at 1 kHz gives)."""
import json

import numpy as np
import pytest

from tests.test_diagnosis_generic import EPS, HIDDEN, _excitation
from veloce_pin.cli import main
from veloce_pin.diagnosis import diagnose
from veloce_pin.diagnosis.urdf_model import UrdfModel
from veloce_pin.diagnosis.window import WINDOW_GRID_S, choose_window
from veloce_pin.measurement.logs import Log, write_log

VELOCITY_NOISE_RAD_S = 0.02


def _log(velocity_noise_rad_s, T=20.0, seed=3):
    m = UrdfModel("ur_description/urdf/ur5_robot.urdf")
    rng, t, q, dq, ddq = _excitation(m.n, T=T, seed=seed)
    tau = m.rnea(q, dq, ddq)
    for j, (Fc, Fv) in HIDDEN.items():
        tau[:, j] += Fc * np.tanh(dq[:, j] / EPS) + Fv * dq[:, j]
    tau += rng.normal(0, 0.05, tau.shape)
    dq_meas = dq + rng.normal(0, velocity_noise_rad_s, dq.shape)
    return Log(t, q + rng.normal(0, 1e-5, q.shape), tau, dq_rad_s=dq_meas), m


def test_exact_motion_keeps_the_narrowest_window():
    """Exact velocities: no window explains the raw torque clearly better than 50 ms (measured: every score within
    0.1 % of the others), so the narrowest is kept."""
    log, m = _log(0.0)
    c = choose_window(log, m)
    assert c.window_s == min(WINDOW_GRID_S)
    assert max(c.scores.values()) <= 1.05 * min(c.scores.values())


def test_noisy_velocity_widens_the_window():
    """A noisy logged velocity (its derivative is the acceleration): the score falls steeply from 50 ms (measured
    4.33 -> 1.05 at 240 ms) and a wider window is chosen; the scores are reported per window and finite."""
    log, m = _log(VELOCITY_NOISE_RAD_S)
    c = choose_window(log, m)
    assert c.window_s >= 0.12
    assert c.scores[min(WINDOW_GRID_S)] > 2 * c.scores[c.window_s]
    assert all(np.isfinite(v) for v in c.scores.values())
    j = c.to_json()
    assert j["window_s"] == c.window_s and set(j["scores"]) == {f"{h:g}" for h in c.scores}


def test_a_window_the_log_cannot_hold_is_not_tried():
    """A 1 s log cannot hold a 0.4 s window (the excitation check needs a duration above 3 windows): that window is
    listed as not tried, with the reason, and the choice is made among the others."""
    log, m = _log(VELOCITY_NOISE_RAD_S, T=1.0)
    c = choose_window(log, m, grid=(0.05, 0.08, 0.4))
    assert set(c.scores) == {0.05, 0.08}
    assert len(c.not_tried) == 1 and c.not_tried[0].startswith("400 ms:") and "3 windows" in c.not_tried[0]


@pytest.mark.slow
def test_the_chosen_window_lowers_the_raw_heldout_residual_and_keeps_the_named_effects():
    """The whole diagnosis on the noisy-velocity log: with the chosen window the held-out raw summed RMS is lower
    than with a fixed 50 ms window (measured 0.558 against 4.348 N m) and the named effects are the truth's
    (Coulomb + viscous on joints 2 and 4) on both."""
    log, m = _log(VELOCITY_NOISE_RAD_S)
    auto, fixed = diagnose(log, m), diagnose(log, m, window_s=0.05)
    assert auto.window_choice is not None and auto.window_s > 0.05 and fixed.window_choice is None

    def raw(r):
        return sum(r.to_json()["residual_rms_raw_after_Nm"])

    assert raw(auto) < 0.5 * raw(fixed)
    truth = {"2": ["coulomb_friction", "viscous_friction"], "4": ["coulomb_friction", "viscous_friction"]}
    for r in (auto, fixed):
        named = {k: sorted(v) for k, v in r.effects_by_joint().items() if v}
        assert named == truth
    assert auto.to_json()["window_choice"]["window_s"] == auto.window_s


def test_cli_window_option(tmp_path, capsys):
    """``--window-ms``: a number [ms] or auto; auto is the default of a URDF fit (the JSON says how it chose) and is
    refused where no fit chooses it (VELOCE's --model); anything else is one line, exit 2."""
    log, _ = _log(0.0, T=4.0)
    p = write_log(tmp_path / "log.csv", log)
    assert main(["diagnose", str(p), "--urdf", "ur_description/urdf/ur5_robot.urdf", "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["window_choice"]["window_s"] == 0.05 and "window 50 ms" in j["method"]["signals"]
    assert main(["diagnose", str(p), "--urdf", "ur_description/urdf/ur5_robot.urdf", "--window-ms", "80",
                 "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["window_choice"] is None and "window 80 ms" in j["method"]["signals"]
    for bad, what in ((["--window-ms", "fast"], "--window-ms must be a window [ms] or 'auto'"),
                      (["--window-ms", "-5"], "--window-ms must be a finite number > 0"),
                      (["--window-ms", "auto", "--model", "consistent"], "--window-ms auto is chosen by a URDF fit")):
        args = ["diagnose", str(p)] + bad
        if "--model" not in bad:
            args += ["--urdf", "ur_description/urdf/ur5_robot.urdf"]
        assert main(args) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and what in err, err


def test_scored_joints_and_validation_logs():
    """``--joints`` (the reference model's rows restricted to the scored joints, the nominal torque on every joint's
    state) and validation logs (scored there, fitted on the fit log): the noisy-velocity log still widens the window,
    the exact one keeps 50 ms."""
    from dataclasses import replace

    noisy, m = _log(VELOCITY_NOISE_RAD_S, T=8.0)
    exact, _ = _log(0.0, T=8.0, seed=4)
    sub = choose_window(replace(noisy, scored_joints=(1, 3)), m)
    assert sub.window_s >= 0.12 and sub.scores[0.05] > 2 * sub.scores[sub.window_s]
    val = choose_window(exact, m, validation=[_log(0.0, T=8.0, seed=5)[0]])
    assert val.window_s == 0.05 and val.where == "the validation log(s)"
