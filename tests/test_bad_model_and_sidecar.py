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


# ------------------------------------------------------------------------------- a written model with blocks
TWO_JOINT_URDF = """<robot name="two">
  <link name="base"/>
  <link name="l1"><inertial><mass value="2"/><origin xyz="0.05 0.02 0.1"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><origin xyz="0.2 0 0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
</robot>
"""
TWO_N = 6000  # samples at 1 ms of the two-joint log


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The model file ``diagnose --out`` writes for a two-joint arm (joint 1 about z, joint 2 about y) whose log has
    link 2 heavier than its URDF (1.5 kg, not 1 kg) and gravity tilted by (0.03, -0.02) rad: it holds the
    rigid_body_parameters block with standard_parameters (block_effects[0]) and the gravity_direction block
    (block_effects[1]), both on joints 1, 2. Returns (log path, the written dict), made once for the module."""
    import pinocchio as pin

    from veloce_pin.diagnosis.urdf_model import UrdfModel

    d = tmp_path_factory.mktemp("two")
    (d / "two.urdf").write_text(TWO_JOINT_URDF)
    (d / "true.urdf").write_text(TWO_JOINT_URDF.replace('<mass value="1"/>', '<mass value="1.5"/>'))
    truth = UrdfModel(d / "true.urdf")
    t = np.arange(TWO_N) * 1e-3
    q, dq, ddq = (np.zeros((TWO_N, 2)) for _ in range(3))
    for j, (a, f1, f2) in enumerate(((0.8, 0.7, 1.9), (0.6, 0.5, 1.3))):
        w1, w2 = 2 * np.pi * f1, 2 * np.pi * f2
        q[:, j] = a * np.sin(w1 * t) + 0.3 * np.sin(w2 * t)
        dq[:, j] = a * w1 * np.cos(w1 * t) + 0.3 * w2 * np.cos(w2 * t)
        ddq[:, j] = -a * w1 ** 2 * np.sin(w1 * t) - 0.3 * w2 ** 2 * np.sin(w2 * t)
    tilted = pin.Model(truth.model)
    tilted.gravity.linear = pin.exp3(np.array([-0.02, -0.03, 0.0])) @ truth.model.gravity.linear
    data = tilted.createData()
    tau = truth.rnea(q, dq, ddq) + np.array(
        [pin.computeGeneralizedGravity(tilted, data, truth.config(x)) - pin.computeGeneralizedGravity(
            truth.model, truth.data, truth.config(x)) for x in q])
    tau += np.random.default_rng(0).normal(0.0, 0.01, tau.shape)
    log = d / "two.csv"
    log.write_text("t_s,q1_rad,q2_rad,tau1_Nm,tau2_Nm\n" + "".join(
        ",".join(f"{v:.17g}" for v in (a, *b, *c)) + "\n" for a, b, c in zip(t, q, tau)))
    assert main(["diagnose", str(log), "--urdf", str(d / "two.urdf"), "--window-ms", "50", "--out",
                 str(d / "out")]) == 0
    spec = yaml.safe_load((d / "out" / "augmented_model.yaml").read_text())
    assert [b["effect"] for b in spec["block_effects"]] == ["rigid_body_parameters", "gravity_direction"]
    assert all(b["joints"] == [1, 2] for b in spec["block_effects"]) and spec["block_effects"][0]["standard_parameters"]
    return log, spec


def _edited(written, tmp_path, edit):
    """The written model of :func:`written` changed by ``edit`` (a callable on a copy of the dict), in ``tmp_path``."""
    import copy

    spec = copy.deepcopy(written[1])
    edit(spec)
    p = tmp_path / "model.yaml"
    p.write_text(yaml.safe_dump(spec, sort_keys=False))
    return p


def _add(key, effect, hyper, **values):
    """An edit appending a per-joint effect with parameter ``values`` to ``joints[key]``."""
    item = {"effect": effect, "hyper": hyper, "parameters": {k: {"value": v} for k, v in values.items()}}
    return lambda s: s["joints"].setdefault(key, []).append(item)


def _rigid(s):
    return s["block_effects"][0]


def _base(s, k=0):
    return _rigid(s)["base_parameters"][k]


def _positive_combination(s):
    """An edit making the first base parameter that is a positive combination of masses / diagonal inertias negative
    (urdf + delta = -1 in its unit), identified consistent, the standard parameters removed."""
    from veloce_pin.diagnosis.urdf_model import UrdfModel

    bp = UrdfModel(s["nominal"]["urdf"]).base_parameters()
    a = int(np.flatnonzero(bp.positive)[0])
    b = _base(s, a)
    b["delta"], b["identified"] = -1.0 - b["urdf"], -1.0
    del _rigid(s)["standard_parameters"]


def _shift_delta_and_identified(s):
    _base(s)["delta"] += 1.0
    _base(s)["identified"] += 1.0


def _set(getter, key, value):
    return lambda s: getter(s).__setitem__(key, value)


WRITTEN_CASES = [  # (id, edit of the written dict, words of the one line besides the file name)
    # wrong types in nominal / joint_names: refused before the nominal model is built
    ("nominal-a-list", lambda s: s.update(nominal=["urdf"]), ("nominal: expected a mapping",)),
    ("nominal-a-string", lambda s: s.update(nominal="urdf"), ("nominal: expected a mapping",)),
    ("nominal-kind-a-number", lambda s: s["nominal"].update(kind=5), ("nominal.kind", "5")),
    ("nominal-urdf-missing", lambda s: s["nominal"].pop("urdf"), ("nominal.urdf", "None")),
    ("nominal-urdf-null", lambda s: s["nominal"].update(urdf=None), ("nominal.urdf", "None")),
    ("nominal-urdf-a-number", lambda s: s["nominal"].update(urdf=5), ("nominal.urdf", "5")),
    ("nominal-urdf-a-list", lambda s: s["nominal"].update(urdf=["two.urdf"]), ("nominal.urdf", "['two.urdf']")),
    ("nominal-urdf-empty", lambda s: s["nominal"].update(urdf=""), ("nominal.urdf", "non-empty string")),
    ("joint-names-a-number", lambda s: s.update(joint_names=5), ("joint_names", "5", "list of joint names")),
    ("joint-names-null", lambda s: s.update(joint_names=None), ("joint_names", "None", "list of joint names")),
    # values below an effect's physical bound, a tilt beyond the small angles, links that are not realisable
    ("coulomb-negative", _add("2:j2", "coulomb_friction", {"eps_rad_s": 0.02}, F_c=-50.0),
     ("joints.2:j2[0].parameters.F_c.value", "-50", ">= 0 N m", "a diagnosis never writes it")),
    ("viscous-negative", _add("2:j2", "viscous_friction", {}, F_v=-50.0),
     ("joints.2:j2[0].parameters.F_v.value", "-50", ">= 0 N m s/rad")),
    ("stribeck-negative", _add("2:j2", "stribeck_friction", {"vs_rad_s": 0.1}, F_s=-5.0),
     ("joints.2:j2[0].parameters.F_s.value", "-5", ">= 0 N m")),
    ("actuator-inertia-negative", _add("2:j2", "actuator_inertia", {}, I_a=-10.0),
     ("joints.2:j2[0].parameters.I_a.value", "-10", ">= 0 kg m^2")),
    ("torque-gain-sign-flipped", _add("2:j2", "torque_gain", {}, g=-5.0),
     ("joints.2:j2[0].parameters.g.value", "-5", "1 + g > 0")),
    ("tilt-3-rad", lambda s: s["block_effects"][1]["parameters"]["gamma_1"].update(value=3.0),
     ("block_effects[1].parameters.gamma_1.value", "3 rad", "0.2 rad")),
    ("link-mass-negative", _set(lambda s: _rigid(s)["standard_parameters"], "m[j2]", -5.0),
     ("block_effects[0].standard_parameters", "joint j2", "m[j2] = -5 kg", "not physically realisable")),
    ("base-parameter-not-realisable", _positive_combination,
     ("block_effects[0].base_parameters", "not realisable", "<= 0")),
    # the written rigid-body values besides delta: checked against the URDF and delta, not ignored
    ("delta-edited-alone", lambda s: _base(s).update(delta=-100.0),
     ("block_effects[0].base_parameters.beta01", ".identified", "not urdf + delta")),
    ("identified-edited", lambda s: _base(s).update(identified=-100.0),
     ("block_effects[0].base_parameters.beta01", ".identified", "-100.0")),
    ("urdf-value-edited", lambda s: _base(s).update(urdf=_base(s)["urdf"] + 1.0),
     ("block_effects[0].base_parameters.beta01", ".urdf", "not the URDF's value")),
    ("expression-edited", lambda s: _base(s).update(expression="m[foo]"),
     ("block_effects[0].base_parameters.beta01", ".expression", "'m[foo]'")),
    ("standard-parameters-disagree", _shift_delta_and_identified,
     ("block_effects[0].standard_parameters", "beta01", "disagree")),
    ("standard-parameters-a-string", lambda s: _rigid(s).update(standard_parameters="heavy"),
     ("block_effects[0].standard_parameters", "expected a mapping", "'heavy'")),
    ("standard-parameters-unknown-name", _set(lambda s: _rigid(s)["standard_parameters"], "m[nope]", 1.0),
     ("block_effects[0].standard_parameters", "'m[nope]'")),
    ("standard-parameters-on-the-tilt", lambda s: s["block_effects"][1].update(standard_parameters={}),
     ("block_effects[1].standard_parameters", "only rigid_body_parameters")),
    # hyper-parameters, the fitted motion and the joints an effect acts on
    ("hyper-misspelt", _add("2:j2", "coulomb_friction", {"eps_rads": 0.5}, F_c=1.0),
     ("joints.2:j2[0].hyper", "unknown key 'eps_rads'", "known: eps_rad_s")),
    ("hyper-on-an-effect-without", lambda s: s["joints"]["1:j1"][0].update(hyper={"vs_rad_s": 1.0}),
     ("joints.1:j1[0].hyper", "unknown key 'vs_rad_s'", "known: none")),
    ("eps-beside-hyper-not-stribeck", lambda s: s["joints"]["1:j1"][0].update(eps_rad_s=0.5),
     ("joints.1:j1[0]", "eps_rad_s beside hyper", "position_spring")),
    ("fitted-domain-wrong-name", lambda s: s["fitted_domain"].update({"1:wrong": s["fitted_domain"].pop("1:j1")}),
     ("fitted_domain", "'1:wrong'", "1:j1")),
    ("fitted-domain-unknown-key", lambda s: s["fitted_domain"]["1:j1"].update(extra=1),
     ("fitted_domain.1:j1", "unknown key 'extra'")),
    ("fitted-domain-joint-twice", lambda s: s["fitted_domain"].update({"1": dict(s["fitted_domain"]["1:j1"])}),
     ("fitted_domain '1'", "joint 1 is recorded twice")),
    ("fitted-motion-unknown-key", lambda s: s["fitted_motion"].update(extra=1),
     ("fitted_motion", "unknown key 'extra'")),
    ("fitted-motion-joint-a-fraction", lambda s: s["fitted_motion"].update(joints=[1.5, 2]),
     ("fitted_motion: joints", "integers", "1.5")),
    ("joint-key-not-a-decimal", lambda s: s["joints"].update({"\u00b2:j2": []}), ("joints", "'\u00b2:j2'")),
    ("block-joints-repeated", lambda s: _rigid(s).update(joints=[1, 1, 2]),
     ("block_effects[0].joints", "[1, 1, 2]", "distinct")),
    ("block-joints-not-those-acted-on", lambda s: s["block_effects"][1].update(joints=[1]),
     ("block_effects[1].joints", "[1]", "'gravity_direction' acts on ([1, 2])")),
    ("whole-robot-effect-under-a-joint",
     lambda s: s["joints"]["1:j1"].append({k: v for k, v in s["block_effects"][1].items() if k != "joints"}),
     ("joints.1:j1[1]", "'gravity_direction' acts on the whole robot", "block_effects")),
]


def test_the_written_model_with_blocks_applies(written, tmp_path, capsys):
    """The unedited written model (rigid-body and tilt blocks) passes every check below and applies."""
    log, _ = written
    assert main(["diagnose", str(log), "--apply", str(_edited(written, tmp_path, lambda s: None))]) == 0
    assert "applied (no refit)" in capsys.readouterr().out


@pytest.mark.parametrize("case", WRITTEN_CASES, ids=[c[0] for c in WRITTEN_CASES])
def test_an_edited_written_model_is_one_line_naming_the_file_and_the_key(case, written, tmp_path, capsys):
    _, edit, words = case
    line = fails(capsys, "diagnose", written[0], "--apply", _edited(written, tmp_path, edit))
    for w in ("model.yaml", *words):
        assert w in line, line


def test_a_tilt_beyond_the_small_angles_is_flagged_so_never_written(written):
    """The writer's rule is the reader's: a fitted gravity tilt beyond MAX_GRAVITY_TILT_RAD is flagged (a flagged
    result writes no model file), one within it is not."""
    from veloce_pin.diagnosis.urdf_model import MAX_GRAVITY_TILT_RAD, GravityDirection, UrdfModel

    eff = GravityDirection(UrdfModel(written[0].parent / "two.urdf"))
    assert eff.flags(np.array([0.5 * MAX_GRAVITY_TILT_RAD, -0.5 * MAX_GRAVITY_TILT_RAD]), np.zeros(2)) == []
    flags = eff.flags(np.array([0.0, -1.5 * MAX_GRAVITY_TILT_RAD]), np.zeros(2))
    assert len(flags) == 1 and "gamma_2" in flags[0] and "small angles" in flags[0], flags
