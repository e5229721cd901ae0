"""Post-selection review (diagnosis/ambiguity.py): ambiguity groups and absorbed effects.

Fast tests on a synthetic two-joint robot (the generic engine, no VELOCE: the review is post-selection, so the
URDF path gets it unchanged). Slow tests on hidden-effect logs of the PAPER'S PATHS (scenario 1 and 2, the
plant and noise of tests/test_diagnosis_veloce.py, controller Ex-PDFF II with the diagnosing model), the
acceptance of the ambiguity issue, fixed before the runs:

* every hidden case is named exactly, or reported ambiguous with the truth among the group's candidates
  (never a wrong name without a warning); no extra effect named;
* nothing named and no ambiguity on the nothing-hidden logs;
* the extra payload beside a hidden viscous change on scenario 2 is named without the review (prune=False)
  and reported absorbed with it.

A rotor inertia of +0.01 kg m^2 on joints 2 and 3 on scenario 1 (accelerations of 2.6 rad/s^2 RMS): joint 3 is
named, joint 2 is not (no rival explains it; its F-test on the fit part fails). It must be reported UNDETERMINED
(ambiguity.py, item 3): absence and the size named on joint 3 both inside the selection's confidence region.
The experiment designed for joints 2 and 4 (identification/separation.py, PresenceTest), run on the same plant and
diagnosed with the original log, must name exactly the hidden set. Measured: the F statistic of the named size
4.98 / 6.83 on the log (joints 2 / 4; F_crit 11), 5.12 / 6.99 by the same formula on the scenario-1 path, 493 / 733
predicted with the designed 2 s run; joint diagnosis I_a = 0.01088 / 0.01099 kg m^2 on joints 2 / 3, nothing on 1
and 4, no group; design + run + joint diagnosis 16 s.
"""
import numpy as np
import pytest

from veloce_pin.diagnosis import veloce as vm
from veloce_pin.diagnosis.ambiguity import HELDOUT_MARGIN, canonical_cosine, review_selection
from veloce_pin.diagnosis.effects import ColumnEffect, TorqueOffset, ViscousFriction
from veloce_pin.diagnosis.engine import diagnose
from veloce_pin.diagnosis.selection import Design
from veloce_pin.measurement.logs import Log
from veloce_pin.params import default_params
from veloce_pin.sim import experiment
from veloce_pin.sim.plant import plant_config


class _ZeroModel:
    """A generic nominal model (the plug-in API of diagnosis.engine) predicting zero torque."""

    name = "zero"
    joint_names = ["j1", "j2"]

    def nominal_torque(self, sig):
        return np.zeros_like(sig.q_rad)

    def model_effects(self):
        return []


COS = ColumnEffect("gravity_like", "g cos(q) column", ("c",), ("N m",), lambda sig, j: np.cos(sig.q_rad[:, j])[:, None])


def _log(seed=0, offset=0.5, amp=0.05):
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 8.0, 0.002)
    q = np.column_stack([0.1 + amp * np.sin(2 * np.pi * 0.5 * t), 0.5 * np.sin(2 * np.pi * 0.3 * t + 1.0)])
    dq = np.column_stack([amp * np.pi * np.cos(2 * np.pi * 0.5 * t), 0.3 * np.pi * np.cos(2 * np.pi * 0.3 * t + 1.0)])
    tau = np.zeros_like(q)
    tau[:, 0] = offset + 0.02 * rng.standard_normal(t.size)
    tau[:, 1] = 0.4 * dq[:, 1] + 0.02 * rng.standard_normal(t.size)
    return Log(t, q, tau, dq_rad_s=dq)


def test_collinear_candidates_reported_as_one_group():
    res = diagnose(_log(), _ZeroModel(), joint_effects=[TorqueOffset(), ViscousFriction(), COS])
    j = res.to_json()
    named = {(e["name"], tuple(e["joints"])) for e in j["effects"]}
    assert ("viscous_friction", (2,)) in named
    groups = [g for g in j["ambiguities"] if g["joints"] == [1]]
    assert len(groups) == 1, j["ambiguities"]
    g = groups[0]
    assert set(g["candidates"]) == {"torque_offset", "gravity_like"}
    assert g["correlation"] > 0.99
    imp = g["heldout_improvement"]
    a, r = imp[g["accepted"]], imp[[c for c in g["candidates"] if c != g["accepted"]][0]]
    assert r >= (1 - HELDOUT_MARGIN) * a * 0.9
    assert "AMBIGUOUS" in res.verdict()
    assert j["absorbed_effects"] == []


def test_moving_joint_separates_the_same_pair():
    """With joint 1 moving by +-1.2 rad the offset and cos(q) columns differ: named exactly, no group."""
    res = diagnose(_log(amp=1.2), _ZeroModel(), joint_effects=[TorqueOffset(), ViscousFriction(), COS])
    j = res.to_json()
    named = {(e["name"], tuple(e["joints"])) for e in j["effects"]}
    assert named == {("torque_offset", (1,)), ("viscous_friction", (2,))}, named
    assert j["ambiguities"] == []


def test_canonical_cosine_hand_values():
    res = diagnose(_log(), _ZeroModel(), joint_effects=[TorqueOffset(), ViscousFriction(), COS])
    sel = res.selection
    effects = []
    for c in sel.candidates:
        if not any(c.effect is e for e in effects):
            effects.append(c.effect)
    D = Design(res.residual_before_Nm, res.signals, res.fit_idx, res.heldout_idx, effects)
    by = {(c.effect.name, c.joints): c for c in D.candidates}
    off1, cos1, vis1 = by[("torque_offset", (0,))], by[("gravity_like", (0,))], by[("viscous_friction", (0,))]
    off2 = by[("torque_offset", (1,))]
    w = np.ones(2)
    assert canonical_cosine(D, w, [], off1.cols, cos1.cols) > 0.99
    assert canonical_cosine(D, w, [], off1.cols, off2.cols) == pytest.approx(0.0, abs=1e-12)  # different joints
    assert canonical_cosine(D, w, [], off1.cols, vis1.cols) < 0.2  # constant vs zero-mean velocity
    assert canonical_cosine(D, w, off1.cols, off1.cols, cos1.cols) == 0.0  # nothing left of A after projecting A


def test_review_without_pruning_keeps_the_selection():
    res = diagnose(_log(), _ZeroModel(), joint_effects=[TorqueOffset(), ViscousFriction(), COS])
    rev = review_selection(res.selection, res.residual_before_Nm, res.signals, res.fit_idx, res.heldout_idx,
                           prune=False)
    assert rev.selection is res.selection and rev.absorbed == []


@pytest.mark.slow
def test_per_log_model_evaluates_each_log_with_its_payload():
    """Several VELOCE logs of different scenario payloads (the joint diagnosis of an ambiguity): each log's samples
    of the concatenated signals get the nominal torque of that log's model, to rounding."""
    from veloce_pin.diagnosis.engine import Segments, prepare_signals
    from veloce_pin.diagnosis.veloce.nominal import PerLogModel
    from veloce_pin.sim.trajectories import SCENARIOS

    logs = []
    for sc in (2, 1):
        rr = experiment.run("pd", scenario=sc, model_params=P0)
        logs.append(rr.log.slice(0, 600))  # 0.6 s: held-out parts of 3 filter windows and more (engine.split)
    assert SCENARIOS[2]["payload_kg"] > 0 and not SCENARIOS[1]["payload_kg"]
    nominal = vm.VeloceModel(P0)
    m = nominal.for_logs(logs)
    assert isinstance(m, PerLogModel) and nominal.for_logs([logs[1], logs[1]]) is nominal
    seg = Segments(logs, 0.05, 3, ["fit", "fit"])
    tau = m.nominal_torque(seg.sig)
    a = 0
    for lg in logs:
        s, _ = prepare_signals(lg, 0.05, 3, trim=False)
        np.testing.assert_allclose(tau[a:a + s.n_samples], nominal.for_log(lg).nominal_torque(s), rtol=0, atol=1e-9)
        a += s.n_samples
    assert a == seg.sig.n_samples
    d = vm.run_diagnosis(logs, nominal, simulate=False, bias_correction=False)
    assert d.to_json()["logs"] == 2 and len(d.result.segments) == 2


# ---------------------------------------------------------------------------------------------------------
# Hidden-effect logs of the paper's paths
# ---------------------------------------------------------------------------------------------------------
P0 = default_params()
FC, FV, D0 = (P0.friction.coulomb_Nm.tolist(), P0.friction.viscous_Nms_rad.tolist(), P0.friction.offset_Nm.tolist())
NOISE = {"torque_std": 0.03, "seed": 3}
# name -> (plant file dict, model overrides or None, scenario, hidden {(effect, 1-based joints)})
CASES = {
    "inertia_s2": ({"actuator": {"rotor_inertia": [0.0041, 0.0141, 0.0141, 0.0041]}}, None, 2,
                   {("actuator_inertia", (2,)), ("actuator_inertia", (3,))}),
    "inertia_s1": ({"actuator": {"rotor_inertia": [0.0041, 0.0141, 0.0141, 0.0041]}}, None, 1,
                   {("actuator_inertia", (2,)), ("actuator_inertia", (3,))}),
    "offset_s1": ({}, {"friction": {"offset_Nm": [D0[0], 0.0, D0[2], D0[3]]}}, 1, {("torque_offset", (2,))}),
    "offset_s2": ({}, {"friction": {"offset_Nm": [D0[0], 0.0, D0[2], D0[3]]}}, 2, {("torque_offset", (2,))}),
    "viscous_s1": ({"friction": {"viscous": [0.6, FV[1], 0.6, FV[3]]}}, None, 1,
                   {("viscous_friction", (1,)), ("viscous_friction", (3,))}),
    "viscous_s2": ({"friction": {"viscous": [0.6, FV[1], 0.6, FV[3]]}}, None, 2,
                   {("viscous_friction", (1,)), ("viscous_friction", (3,))}),
    "coulomb_s1": ({}, {"friction": {"coulomb_Nm": [FC[0], 0.0, FC[2], FC[3]]}}, 1, {("coulomb_friction", (2,))}),
    "coulomb_s2": ({}, {"friction": {"coulomb_Nm": [FC[0], 0.0, FC[2], FC[3]]}}, 2, {("coulomb_friction", (2,))}),
    "payload_s1": ({"payload_kg": 0.3}, None, 1, {("payload_mass", (1, 2, 3, 4))}),
    "payload_s2": ({"payload_kg": 0.3}, None, 2, {("payload_mass", (1, 2, 3, 4))}),
    "none_s1": ({}, None, 1, set()),
    "none_s2": ({}, None, 2, set()),
}
KNOWN_FAILURES: dict = {}


class _Cache:
    def __init__(self):
        self.logs, self.diag = {}, {}

    def log(self, name):
        if name not in self.logs:
            plant, over, sc, _ = CASES[name]
            cfg = plant_config({**plant, "noise": NOISE}, source=f"hidden {name}")
            pm = P0.with_overrides(over, origin=f"model lacking {name}") if over else P0
            rr = experiment.run("ex-pdff-2", scenario=sc, plant=cfg, model_params=pm)
            assert not rr.saturated
            self.logs[name] = (rr.log, pm)
        return self.logs[name]

    def diagnosis(self, name, prune=True):
        key = (name, prune)
        if key not in self.diag:
            log, pm = self.log(name)
            if prune:
                d = vm.run_diagnosis(log, vm.VeloceModel(pm), simulate=False, bias_correction=False)
                self.diag[key] = d.to_json()
            else:
                m = vm.VeloceModel(pm).for_log(log)
                res = diagnose(log, m, joint_effects=vm.veloce_joint_effects(m.eps_rad_s), prune_absorbed=False)
                self.diag[key] = res.to_json()
        return self.diag[key]


@pytest.fixture(scope="module")
def cache():
    return _Cache()


def _named(j):
    return {(e["name"], tuple(e["joints"])) for e in j["effects"]}


@pytest.mark.slow
@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.xfail(strict=True, raises=AssertionError,
                                                                          reason=KNOWN_FAILURES[n]))
                                  if n in KNOWN_FAILURES else n for n in CASES])
def test_named_exactly_or_ambiguous_with_the_truth(cache, name):
    j = cache.diagnosis(name)
    truth = CASES[name][3]
    named = _named(j)
    groups = j["ambiguities"]
    if not truth:
        assert not named and not groups, (named, groups)
        return
    covered = set()
    for key in named:
        if key in truth:
            covered.add(key)
            continue
        # a wrong name is allowed only as the accepted member of a group holding the truth on the same joints
        g = [g for g in groups if g["accepted"] == key[0] and set(key[1]) <= set(g["joints"])]
        assert g, f"{name}: {key} named, not hidden, no warning (groups {groups})"
        hits = {t for t in truth if t[0] in g[0]["candidates"] and set(t[1]) <= set(g[0]["joints"])}
        assert hits, f"{name}: {key} reported ambiguous but the truth {truth} is not among {g[0]['candidates']}"
        covered |= hits
    # a hidden effect not named must be reported: among the candidates of a group on its joints
    for t in truth - covered:
        if any(t[0] in g["candidates"] and set(t[1]) <= set(g["joints"]) for g in groups):
            covered.add(t)
    assert covered == truth, f"{name}: named {named}, groups {groups}, truth {truth}"
    if named == truth:  # named exactly: no joint left undetermined
        assert not [g for g in groups if g["kind"] == "undetermined"], groups


@pytest.mark.slow
def test_extra_payload_beside_viscous_is_absorbed(cache, monkeypatch):
    """The review's absorbed-effect rule on a real false name: with q'' from the CUBIC fit (the diagnosis' earlier
    setting, whose attenuated q'' on the fast path leaves an apparent inertia), the scenario-2 viscous case names
    an extra payload without the review and the review absorbs it; with the default degree-4 q'' the false
    payload is not named at all (the cause gone)."""
    from veloce_pin.measurement import signals

    assert _named(cache.diagnosis("viscous_s2", prune=False)) == CASES["viscous_s2"][3]  # default: no false name
    monkeypatch.setitem(signals.PRESETS, "diagnosis", dict(signals.PRESETS["diagnosis"], acceleration_degree=3))
    log, pm = cache.log("viscous_s2")
    m = vm.VeloceModel(pm).for_log(log)
    raw = diagnose(log, m, joint_effects=vm.veloce_joint_effects(m.eps_rad_s), prune_absorbed=False).to_json()
    assert ("payload_mass", (1, 2, 3, 4)) in _named(raw)  # the false name without the review
    j = vm.run_diagnosis(log, vm.VeloceModel(pm), simulate=False, bias_correction=False).to_json()
    assert _named(j) == CASES["viscous_s2"][3]
    assert [a["effect"] for a in j["absorbed_effects"]] == ["payload_mass"]


# ---------------------------------------------------------------------------------------------------------
# Undetermined joints decided by a designed experiment (identification/separation.py, PresenceTest)
# ---------------------------------------------------------------------------------------------------------
def test_presence_energy_hand_value_and_prediction():
    """E = theta^2 * integral over the fit part of q''_k^2 dt for the rotor inertia on joint k with nothing
    projected out (its column is q''_k); F_joint = F_named (1 + E / E_named); a rival group is refused."""
    from veloce_pin.exceptions import ArgumentError
    from veloce_pin.identification.separation import PresenceTest, detectability
    from veloce_pin.robot import kinematics as K
    from veloce_pin.sim.trajectories import reference_trajectory

    ref = reference_trajectory(P0, 1)
    sl = slice(0, None, 10)
    t, X, Xd, Xdd = ref.t_s[sl], ref.X[sl], ref.Xd[sl], ref.Xdd[sl]
    pt = PresenceTest("actuator_inertia", 2, (0.01,), f_named=5.0, energy_named_Nm2s=0.003, f_crit=11.0)
    d = detectability(P0, t, X, Xd, Xdd, [pt], heldout_fraction=0.3)[0]
    qdd = K.joint_motion(P0, X, Xd, Xdd)[2][:, 1]
    fit = t <= t[0] + 0.7 * (t[-1] - t[0])
    e = 0.01 ** 2 * float(np.sum(qdd[fit] ** 2)) * (t[-1] - t[0]) / (t.size - 1)
    assert d["energy_Nm2s"] == pytest.approx(e, rel=1e-6)
    assert d["f_predicted"] == pytest.approx(5.0 * (1 + e / 0.003), rel=1e-9)
    assert d["f_alone"] == pytest.approx(5.0 * e / 0.003, rel=1e-9)
    assert pt.f_target == pytest.approx((np.sqrt(11.0) + 3.0) ** 2)
    assert pt.energy_required_Nm2s == pytest.approx((pt.f_target / 5.0 - 1.0) * 0.003)
    with pytest.raises(ArgumentError, match="undetermined"):
        PresenceTest.from_group({"kind": "rivals", "candidates": ["a", "b"], "joints": [1], "test": {}})


@pytest.mark.slow
def test_undetermined_inertia_decided_by_the_suggested_experiment(cache):
    """Scenario 1, rotor inertia +0.01 kg m^2 hidden on joints 2 and 3: joint 3 named, joints 2 and 4
    undetermined. The experiment designed for the undetermined joints (predicted F of the named size >= F_target),
    run on the same plant and diagnosed jointly with the original log, names exactly the hidden set (inertia on 2
    and 3, nothing on 1 and 4) with no group left. Before: the paper's scenario-1 path alone gives F below F_crit
    on both joints (the log's own verdict)."""
    import time

    from veloce_pin.identification.separation import PresenceTest, design_separating_trajectory

    t0 = time.perf_counter()
    log, pm = cache.log("inertia_s1")
    j = cache.diagnosis("inertia_s1")
    und = [g for g in j["ambiguities"] if g["kind"] == "undetermined"]
    assert sorted(g["joints"][0] for g in und) == [2, 4], j["ambiguities"]
    tests = [PresenceTest.from_group(g) for g in und]
    sep = design_separating_trajectory([], pm, [(e["name"], tuple(e["joints"])) for e in j["effects"]],
                                       presence=tests)
    for x in sep.presence_before["scenario 1"]:
        assert x["f_alone"] < x["f_crit"], sep.presence_before
    for x in sep.presence_after:
        assert x["f_predicted"] >= x["f_target"], sep.presence_after
    plant, _, sc, truth = CASES["inertia_s1"]
    cfg = plant_config({**plant, "noise": NOISE}, source="hidden inertia_s1")
    rr = experiment.run("ex-pdff-2", trajectory=sep.trajectory, plant=cfg, model_params=pm)
    assert not rr.saturated
    both = vm.run_diagnosis([log, rr.log], vm.VeloceModel(pm), simulate=False, bias_correction=False).to_json()
    assert _named(both) == truth, both["effects"]
    assert not both["ambiguities"], both["ambiguities"]
    for e in both["effects"]:
        assert e["parameters"]["I_a"] == pytest.approx(0.01, rel=0.15)
    print(f"design + run + joint diagnosis: {time.perf_counter() - t0:.1f} s")


@pytest.mark.slow
def test_suggest_experiment_cli_designs_for_undetermined_joints(cache, tmp_path, capsys):
    """``veloce-pin diagnose LOG --model M --suggest-experiment TRAJ.csv`` on the scenario-1 rotor-inertia log
    (only undetermined groups): the trajectory is written, one presence criterion per undetermined joint, each
    predicted to reach its F target."""
    import json

    from veloce_pin.cli import main
    from veloce_pin.measurement.logs import write_log
    from veloce_pin.sim.trajectories import read_trajectory_csv

    log, pm = cache.log("inertia_s1")
    model_file = tmp_path / "model.yaml"
    pm.save(model_file)
    lp = write_log(tmp_path / "s1.csv", log)
    out = tmp_path / "sep.csv"
    assert main(["diagnose", str(lp), "--model", str(model_file), "--no-simulate", "--suggest-experiment", str(out),
                 "--json"]) == 0
    se = json.loads(capsys.readouterr().out)["suggested_experiment"]
    assert se["written"] == str(out) and read_trajectory_csv(out).t_s[-1] <= 6.0 + 1e-9
    decided = [(x["effect"], x["joint"]) for x in se["presence_after"]]
    assert decided == [("actuator_inertia", 2), ("actuator_inertia", 4)], decided
    assert all(x["f_predicted"] >= x["f_target"] for x in se["presence_after"]), se["presence_after"]
    assert not se["pairs"]
