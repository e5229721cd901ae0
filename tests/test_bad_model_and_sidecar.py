"""A model file applied with ``diagnose --apply`` and a log's JSON sidecar are checked key by key: an effect listed
twice, an unknown key, a non-numeric standard error, a unit other than the one the value is read in, a lock that is
not a list, and sidecar settings the run could not have had each get exit 2 and one stderr line naming the file and
the key. The files the toolkit writes itself (``diagnose --out``'s augmented_model.yaml, ``simulate``'s sidecar)
still load. Each test writes its own inputs into ``tmp_path``."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from cli_checks import ONE_JOINT_URDF, fails  # tests/ helper

from veloce_pin.cli import main
from veloce_pin.measurement.logs import read_log

N = 2000  # samples at 1 ms of the one-joint log


def one_joint_log(d):
    """A one-joint log (joint 'j1' of :data:`ONE_JOINT_URDF`, about z: no gravity torque, 0.02 kg m^2 about the
    axis) whose torque is the rigid body's plus viscous friction 0.3 N m s/rad and an offset 0.2 N m; the URDF
    beside it. Returns (log path, URDF path)."""
    t = np.arange(N) * 1e-3
    w1, w2 = 2 * np.pi * 0.7, 2 * np.pi * 1.9
    q = 0.8 * np.sin(w1 * t) + 0.3 * np.sin(w2 * t)
    dq = 0.8 * w1 * np.cos(w1 * t) + 0.3 * w2 * np.cos(w2 * t)
    ddq = -0.8 * w1 ** 2 * np.sin(w1 * t) - 0.3 * w2 ** 2 * np.sin(w2 * t)
    tau = 0.02 * ddq + 0.3 * dq + 0.2
    log = d / "one.csv"
    log.write_text("t_s,q1_rad,tau1_Nm\n" + "".join(f"{a:.17g},{b:.17g},{c:.17g}\n" for a, b, c in zip(t, q, tau)))
    urdf = d / "one.urdf"
    urdf.write_text(ONE_JOINT_URDF)
    return log, urdf


def model_file(d, urdf, **edits):
    """A model file of the one-joint robot with a viscous friction and an offset on joint 1 (the keys
    :func:`veloce_pin.diagnosis.report.augmented_model` writes), changed by ``edits`` (callables on the dict)."""
    spec = {"format": "veloce_pin augmented model 1", "nominal_model": "one",
            "nominal": {"kind": "urdf", "urdf": str(urdf), "lock": []},
            "signals": {"preset": "diagnosis", "window_s": 0.05, "degree": 3, "rest_speed_rad_s": None},
            "joint_names": ["j1"], "scored_joints": [1],
            "joints": {"1:j1": [
                {"effect": "viscous_friction", "meaning": "viscous friction", "hyper": {},
                 "parameters": {"F_v": {"value": 0.3, "stderr": 0.01, "unit": "N m s/rad"}}, "flags": []},
                {"effect": "torque_offset", "meaning": "offset", "hyper": {},
                 "parameters": {"tau_0": {"value": 0.2, "stderr": 0.01, "unit": "N m"}}, "flags": []}]},
            "block_effects": []}
    for edit in edits.values():
        edit(spec)
    p = d / "model.yaml"
    p.write_text(yaml.safe_dump(spec, sort_keys=False))
    return p


def _param(spec, k=0):
    item = spec["joints"]["1:j1"][k]
    return item["parameters"][next(iter(item["parameters"]))]


def test_the_hand_written_model_file_applies(tmp_path, capsys):
    log, urdf = one_joint_log(tmp_path)
    assert main(["diagnose", str(log), "--apply", str(model_file(tmp_path, urdf))]) == 0
    assert "applied (no refit)" in capsys.readouterr().out


MODEL_CASES = [  # (id, edit of the written dict, words of the one line besides the file name)
    ("effect-twice", lambda s: s["joints"]["1:j1"].append(dict(s["joints"]["1:j1"][1])),
     ("joints.1:j1[2]", "torque_offset", "1:j1", "listed twice", "joints.1:j1[1]")),
    ("unknown-parameter", lambda s: s["joints"]["1:j1"][1]["parameters"].update(zzz={"value": 1.0}),
     ("joints.1:j1[1].parameters", "unknown key 'zzz'", "known: tau_0")),
    ("unknown-top-level-key", lambda s: s.update(surprise=1), ("unknown key 'surprise'", "known: format")),
    ("unknown-effect-key", lambda s: s["joints"]["1:j1"][0].update(valu=1.0),
     ("joints.1:j1[0]", "unknown key 'valu'")),
    ("unknown-parameter-entry-key", lambda s: _param(s).update(vaule=2.0),
     ("joints.1:j1[0].parameters.F_v", "unknown key 'vaule'", "value, stderr, unit")),
    ("unknown-signals-key", lambda s: s["signals"].update(window_ms=50), ("signals", "unknown key 'window_ms'")),
    ("unknown-nominal-key", lambda s: s["nominal"].update(urdf_path="x"), ("nominal", "unknown key 'urdf_path'")),
    ("stderr-not-a-number", lambda s: _param(s).update(stderr="x"),
     ("joints.1:j1[0].parameters.F_v.stderr", "'x'", "not a finite number")),
    ("stderr-negative", lambda s: _param(s).update(stderr=-1.0),
     ("joints.1:j1[0].parameters.F_v.stderr", "below 0")),
    ("unit-other", lambda s: _param(s, 1).update(unit="mN m"),
     ("joints.1:j1[1].parameters.tau_0.unit", "'mN m'", "'N m'")),
    ("lock-a-string", lambda s: s["nominal"].update(lock="j1"), ("nominal.lock must be a list of joint names",)),
]


@pytest.mark.parametrize("case", MODEL_CASES, ids=[c[0] for c in MODEL_CASES])
def test_a_bad_model_file_is_one_line_naming_the_file_and_the_key(case, tmp_path, capsys):
    _, edit, words = case
    log, urdf = one_joint_log(tmp_path)
    line = fails(capsys, "diagnose", log, "--apply", model_file(tmp_path, urdf, edit=edit))
    for w in ("model.yaml", *words):
        assert w in line, line


def test_a_lock_string_is_refused_with_urdf_given_too(tmp_path, capsys):
    """``--urdf`` replaces the file's URDF and locks, but the file's own ``nominal.lock`` is still checked."""
    log, urdf = one_joint_log(tmp_path)
    line = fails(capsys, "diagnose", log, "--urdf", urdf, "--apply",
                 model_file(tmp_path, urdf, edit=lambda s: s["nominal"].update(lock="j1")))
    assert "model.yaml" in line and "nominal.lock must be a list of joint names" in line, line


def test_the_model_file_diagnose_writes_applies(tmp_path, capsys):
    """``diagnose --out`` writes augmented_model.yaml with every key the loader knows; ``--apply`` reads it back."""
    log, urdf = one_joint_log(tmp_path)
    assert main(["diagnose", str(log), "--urdf", str(urdf), "--window-ms", "50", "--out", str(tmp_path / "d")]) == 0
    written = tmp_path / "d" / "augmented_model.yaml"
    spec = yaml.safe_load(written.read_text())
    assert any(item["parameters"] for items in spec["joints"].values() for item in items)
    capsys.readouterr()
    assert main(["diagnose", str(log), "--apply", str(written)]) == 0
    assert "applied (no refit)" in capsys.readouterr().out


# ------------------------------------------------------------------------------------------------- sidecars
SIDECAR = {"controller": "ex-pdff-2", "convention": "consistent", "control_period_s": 0.001,
           "encoder_counts_per_rev": 20000, "engine": "reduced", "forearm": "uniform-rod", "kp_Nm_rad": 4000.0,
           "kv_Nms_rad": 6.0, "plant_file": {"payload_kg": 0.2}, "scenario": None, "substeps": 2}

SIDECAR_CASES = [  # (id, key, value, words of the one line besides the sidecar's name and the key)
    ("encoder-negative", "encoder_counts_per_rev", -1, ("integer >= 0",)),
    ("encoder-fraction", "encoder_counts_per_rev", 2000.5, ("integer >= 0",)),
    ("encoder-string", "encoder_counts_per_rev", "20000", ("integer >= 0",)),
    ("kp-negative", "kp_Nm_rad", -5.0, ("> 0",)),
    ("kv-nan", "kv_Nms_rad", float("nan"), ("nan", "> 0")),
    ("kv-huge", "kv_Nms_rad", 1e12, ("<= 1e+09",)),
    ("period-negative", "control_period_s", -1, ("> 0",)),
    ("period-in-ms", "control_period_s", 1.0, ("<= 0.1 s",)),
    ("period-a-word", "control_period_s", "fast", ("'fast'",)),
    ("substeps-zero", "substeps", 0, ("integer >= 1",)),
    ("substeps-bool", "substeps", True, ("integer >= 1",)),
    ("engine-unknown", "engine", "warp", ("reduced, closed-chain",)),
    ("forearm-unknown", "forearm", "rubber", ("point-mass, uniform-rod",)),
    ("convention-unknown", "convention", "foo", ("consistent, as-published",)),
    ("plant-file-payload-negative", "plant_file", {"payload_kg": -1}, ("payload_kg", ">= 0")),
    ("plant-file-not-a-mapping", "plant_file", [1], ("JSON object",)),
    ("scenario-3", "scenario", 3, ("1 or 2",)),
]


@pytest.mark.parametrize("case", SIDECAR_CASES, ids=[c[0] for c in SIDECAR_CASES])
def test_a_bad_sidecar_setting_is_one_line_naming_the_sidecar_and_the_key(case, tmp_path, capsys):
    _, key, value, words = case
    log, urdf = one_joint_log(tmp_path)
    (tmp_path / "one.csv.json").write_text(json.dumps(dict(SIDECAR, **{key: value})))
    line = fails(capsys, "diagnose", log, "--urdf", urdf, "--window-ms", "50")
    for w in ("one.csv.json", f"'{key}'", *words):
        assert w in line, line


@pytest.mark.parametrize("key, value", [("encoder_counts_per_rev", 0), ("encoder_counts_per_rev", None),
                                        ("scenario", 2), ("plant_file", {})])
def test_documented_sidecar_values_are_read(key, value, tmp_path):
    """0 counts per revolution are exact encoders (a plant file's ``noise.encoder_counts_per_rev: 0`` writes it), null
    the model's own resolution; an empty plant file is the built-in truth."""
    log, _ = one_joint_log(tmp_path)
    (tmp_path / "one.csv.json").write_text(json.dumps(dict(SIDECAR, **{key: value})))
    assert read_log(log).meta[key] == value


def test_the_sidecar_simulate_writes_is_read(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert main(["simulate", "--scenario", "2", "--out", str(out)]) == 0
    meta = read_log(out).meta
    assert meta["scenario"] == 2 and meta["encoder_counts_per_rev"] > 0 and meta["substeps"] >= 1
