"""Simulated VELOCE cross-trajectory test: a hidden effect diagnosed on the exciting trajectory and applied
(without refitting, the augmented parameter file) to scenarios 1 and 2.

The plant has Table I friction; the diagnosing model lacks the Coulomb friction of joints 2 and 4 (the
controller uses that model, as in tests/test_diagnosis_veloce.py). Criterion stated before running: on each
scenario's held-out samples, the ratio after / before of the residual RMS summed over joints 2 and 4 with the
model diagnosed on the EXCITING trajectory is at most the ratio of a diagnosis on that scenario's own log
plus 0.10 (it shrinks the residual as much, within 10 points of the before level).
"""
import json
import shutil

import numpy as np
import pytest

from veloce_pin.diagnosis import veloce as vm
from veloce_pin.diagnosis.apply import apply_model
from veloce_pin.params import default_params
from veloce_pin.sim import experiment
from veloce_pin.sim.plant import plant_config
from veloce_pin.sim.trajectories import exciting_trajectory

P0 = default_params()
FC = P0.friction.coulomb_Nm.tolist()
NOISE = {"torque_std": 0.03, "seed": 3}
HIDDEN_JOINTS = [1, 3]  # 0-based: joints 2 and 4
TOL = 0.10

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs():
    pm = P0.with_overrides({"friction": {"coulomb_Nm": [FC[0], 0.0, FC[2], 0.0]}}, origin="model lacking Coulomb 2, 4")
    cfg = plant_config({"noise": NOISE}, source="hidden Coulomb friction on joints 2 and 4")
    out = {"pm": pm}
    out["exciting"] = experiment.run("ex-pdff-2", trajectory=exciting_trajectory(P0), plant=cfg, model_params=pm).log
    for s in (1, 2):
        out[s] = experiment.run("ex-pdff-2", scenario=s, plant=cfg, model_params=pm).log
    return out


@pytest.fixture(scope="module")
def exciting_diagnosis(runs, tmp_path_factory):
    """The diagnosis on the exciting trajectory and its augmented parameter file (in the diagnosis' output set)."""
    d_exc = vm.run_diagnosis(runs["exciting"], vm.VeloceModel(runs["pm"]), simulate=False)
    out = tmp_path_factory.mktemp("exciting") / "diag"
    d_exc.write_outputs(out)
    return d_exc, out / "augmented_params.yaml"


@pytest.mark.parametrize("scenario", [1, 2])
def test_diagnosed_on_exciting_applied_to_scenario(runs, exciting_diagnosis, scenario):
    pm = runs["pm"]
    d_exc, path = exciting_diagnosis
    named = {(e["name"], tuple(e["joints"])) for e in d_exc.to_json()["effects"]}
    assert {("coulomb_friction", (2,)), ("coulomb_friction", (4,))} <= named
    log = runs[scenario]
    d_own = vm.run_diagnosis(log, vm.VeloceModel(pm), simulate=False)
    res = d_own.result
    nominal = vm.VeloceModel(pm).for_log(log)
    aug = vm.load_nominal_model(path).for_log(log)
    a = apply_model(log, nominal, after_model=aug, window_s=res.window_s, degree=res.degree)
    held = res.heldout_idx
    assert np.allclose(a.residual_before_Nm[held], res.residual_before_Nm[held], atol=1e-9)

    def rms_sum(r):
        return float(np.sum(np.sqrt(np.mean(r[held][:, HIDDEN_JOINTS] ** 2, axis=0))))

    b = rms_sum(res.residual_before_Nm)
    ratio_applied = rms_sum(a.residual_after_Nm) / b
    ratio_own = rms_sum(res.residual_after_Nm) / b
    print(f"scenario {scenario}: held-out RMS on joints 2+4 {b:.4f} N m; after / before: applied from the exciting "
          f"trajectory {ratio_applied:.3f}, diagnosed on the scenario itself {ratio_own:.3f}")
    assert ratio_applied <= ratio_own + TOL


def test_apply_through_the_cli(runs, exciting_diagnosis, tmp_path, capsys):
    """`diagnose LOG --model PARAMS --apply DIR/augmented_params.yaml --json` on scenario 1: the keys, and the same
    figures as :func:`apply_model` (the log through its CSV)."""
    from veloce_pin.cli import main
    from veloce_pin.measurement.logs import write_log

    _, path = exciting_diagnosis
    model_file = tmp_path / "model_without_coulomb.yaml"
    runs["pm"].save(model_file)
    log_path = write_log(tmp_path / "s1.csv", runs[1])
    assert main(["diagnose", str(log_path), "--model", str(model_file), "--apply", str(path), "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    for key in ("residual_rms_raw_before_Nm", "residual_rms_raw_after_Nm", "residual_rms_before_Nm",
                "residual_rms_after_Nm"):
        assert len(j[key]) == 4
    b, a = np.array(j["residual_rms_before_Nm"]), np.array(j["residual_rms_after_Nm"])
    figures = (f"scenario 1, smoothed RMS per joint before {b.round(4)} after {a.round(4)}; raw before "
               f"{np.round(j['residual_rms_raw_before_Nm'], 4)} after {np.round(j['residual_rms_raw_after_Nm'], 4)}")
    assert np.all(a[HIDDEN_JOINTS] < 0.5 * b[HIDDEN_JOINTS])
    # the same figures as the library route on the in-memory log
    nominal = vm.load_nominal_model(model_file).for_log(runs[1])
    ap = apply_model(runs[1], nominal, after_model=vm.load_nominal_model(path).for_log(runs[1])).to_json()
    assert np.allclose(ap["residual_rms_after_Nm"], a, rtol=1e-6)
    # the fitted motion, recorded in the augmented_model.yaml beside the parameter file, is reported per joint; a
    # parameter file copied away from its output set has none
    exc_path = write_log(tmp_path / "exciting.csv", runs["exciting"])
    alone = tmp_path / "alone" / "augmented_params.yaml"
    alone.parent.mkdir()
    shutil.copy(path, alone)
    dom, overlap = {}, {}
    for name, lp, pp in (("scenario 1", log_path, path), ("exciting", exc_path, path), ("alone", log_path, alone)):
        assert main(["diagnose", str(lp), "--model", str(model_file), "--apply", str(pp), "--json"]) == 0
        ja = json.loads(capsys.readouterr().out)
        dom[name], overlap[name] = ja["outside_fitted_domain"], ja["fitted_motion_overlap"]
    print(figures)
    print("outside the exciting trajectory's fitted motion:", dom)
    print("on the exciting trajectory's fitted motion:", {k: v and round(v["fraction_within_threshold"], 3)
                                                          for k, v in overlap.items()})
    assert dom["alone"] is None and overlap["alone"] is None
    # the exciting log contains its own fit part (70 %): most of it repeats the fitted motion; scenario 1, another
    # trajectory inside the same ranges, does not
    assert overlap["exciting"]["repeats"] and not overlap["scenario 1"]["repeats"]
    assert len(dom["scenario 1"]) == 4 and all(row is not None for row in dom["scenario 1"])
    # the exciting log's own fit part lies inside: only its held-out tail (30 %) can leave the range
    assert all(row["outside_q_range_fraction"] <= 0.3 and row["above_dq_max_fraction"] <= 0.3
               for row in dom["exciting"])
