"""VELOCE model-discrepancy diagnosis on REAL simulated logs with hidden effects.

Every log is simulated by the plant of the experiments issue (the closed-chain engine, the reference;
uniform forearm rods, Table I friction, encoder quantisation 20000 counts/rev, torque noise 0.03 N m,
seed 3), controller Ex-PDFF II whose model is the DIAGNOSING model (the one that lacks the effect).
One log per effect, cached for the session.

Tolerances, fixed before the results were seen:
* naming: the set of (effect, joints) named is EXACTLY the hidden one (no more, no fewer);
* parameters: every hidden parameter recovered within 10 % of the truth, and the value written
  to the augmented parameter file (saved and re-loaded) within 10 % too;
* shrink: the held-out residual RMS falls by >= 50 %: on its joint for a per-joint effect; for an effect
  with ONE parameter on all joints (``payload_mass``, the common ``gravity_moment``) the RMS over the
  four joints (refined after the first run: the payload's held-out torque on joints 2 and 4 is below
  the 0.09 N m noise floor, which no model can halve; the per-joint figures are in the report);
* no hidden effect: nothing named (scenario 1 and the exciting trajectory);
* simulation gap (two-effect log): the commanded-torque RMS gap of the replay on the augmented
  model is <= half that of the nominal model, and the RMSET gap shrinks.

Trajectories: scenario 1 (the paper's path) where the effect is excitable on it; the exciting
trajectory of :func:`veloce_pin.sim.trajectories.exciting_trajectory` for ``viscous_friction``
and ``actuator_inertia`` (q' and q'' are small on scenario 1: 0.38 rad/s, 2.6 rad/s^2 RMS), and for
``torque_offset`` and ``gravity_moment`` (on scenario 1 cos(q_i) varies by 0.5-1.8 % only, so the
two have nearly the same column; measured: a hidden offset on joint 2 was named gravity_moment).

``stribeck_friction``: on the low-speed trajectory of :func:`veloce_pin.sim.trajectories.low_speed_trajectory`
(constant-velocity joint sweeps at 0.03-0.4 rad/s in both directions, 12.8 s): the rest-to-rest quintics of
scenario 1 cross the Stribeck range (0.02-0.3 rad/s) only while accelerating or decelerating, and Stribeck
friction is identified on slow steady motions. The scenario-1 log is kept as ``stribeck_friction_scenario1``
(naming, v_s, the rest-mask test). The no-false-alarm test also runs on the low-speed trajectory.

Velocity-nonlinear parameters (Coulomb F_c, Stribeck F_s) are bias-corrected by simulation
(diagnosis.veloce.replay.simulation_bias_correction, default on). Measured before it: F_s of joint 1 12.5 % low on the
low-speed log (LS on the 50 ms-filtered velocity while the true velocity chatters by ~0.025 rad/s); after:
-1.7 % / +0.6 %. The nominal model has the default plant's uniform-rod forearm inertia (``forearm``
of VeloceModel); with the point-mass nominal of assumption 2, I_a of joint 3 came out 10.3 % low.

Known failure (strict xfail, measured): ``stribeck_friction_scenario1``: F_s is recovered (+4.0 % / +4.0 %)
but the held-out RMS falls by 45 % / 31 % only (< 50 %): part of the residual is stiction at rest, no
function of the velocity. The rest-sample mask (``rest_speed_rad_s``) is an option, measured not to fix it.
"""
import json
import math

import numpy as np
import pytest

from veloce_pin.cli import main
from veloce_pin.diagnosis import veloce as vm
from veloce_pin.diagnosis.veloce.workflow import _Restricted
from veloce_pin.dynamics import models
from veloce_pin.measurement.logs import write_log
from veloce_pin.params import default_params, load_params
from veloce_pin.reporting.cases import diagnosis_case_for_report
from veloce_pin.robot import kinematics as K
from veloce_pin.sim import experiment
from veloce_pin.sim.plant import plant_config
from veloce_pin.sim.trajectories import exciting_trajectory, low_speed_trajectory

P0 = default_params()
FC, FV, D0 = (P0.friction.coulomb_Nm.tolist(), P0.friction.viscous_Nms_rad.tolist(), P0.friction.offset_Nm.tolist())
NOISE = {"torque_std": 0.03, "seed": 3}
RIPPLE_P = 2 * math.pi / 50

# name -> (plant file dict, model overrides or None, trajectory, {(effect, joints): {param: truth}},
#          {(effect, joints): (params getter of the augmented file, truth)})
CASES = {
    "coulomb_friction": (
        {}, {"friction": {"coulomb_Nm": [FC[0], 0.0, FC[2], 0.0]}}, 1,
        {("coulomb_friction", (2,)): {"F_c": FC[1]}, ("coulomb_friction", (4,)): {"F_c": FC[3]}},
        [(lambda p: p.friction.coulomb_Nm[1], FC[1]), (lambda p: p.friction.coulomb_Nm[3], FC[3])]),
    "viscous_friction": (
        {"friction": {"viscous": [0.6, FV[1], 0.6, FV[3]]}}, None, "exciting",
        {("viscous_friction", (1,)): {"F_v": 0.6 - FV[0]}, ("viscous_friction", (3,)): {"F_v": 0.6 - FV[2]}},
        [(lambda p: p.friction.viscous_Nms_rad[0], 0.6), (lambda p: p.friction.viscous_Nms_rad[2], 0.6)]),
    "torque_offset": (
        {}, {"friction": {"offset_Nm": [D0[0], 0.0, D0[2], 0.0]}}, "exciting",
        {("torque_offset", (2,)): {"tau_0": D0[1]}, ("torque_offset", (4,)): {"tau_0": D0[3]}},
        [(lambda p: p.friction.offset_Nm[1], D0[1]), (lambda p: p.friction.offset_Nm[3], D0[3])]),
    "stribeck_friction": (
        {"friction": {"stribeck": {"static": [FC[0] + 0.5, FC[1] + 0.5, FC[2], FC[3]], "velocity": [0.1] * 4}}}, None,
        "low_speed",
        {("stribeck_friction", (1,)): {"F_s": 0.5}, ("stribeck_friction", (2,)): {"F_s": 0.5}},
        [(lambda p: p.friction.stribeck_extra_Nm[0], 0.5), (lambda p: p.friction.stribeck_extra_Nm[1], 0.5)]),
    "stribeck_friction_scenario1": (
        {"friction": {"stribeck": {"static": [FC[0] + 0.5, FC[1] + 0.5, FC[2], FC[3]], "velocity": [0.1] * 4}}}, None,
                                    1,
        {("stribeck_friction", (1,)): {"F_s": 0.5}, ("stribeck_friction", (2,)): {"F_s": 0.5}},
        [(lambda p: p.friction.stribeck_extra_Nm[0], 0.5), (lambda p: p.friction.stribeck_extra_Nm[1], 0.5)]),
    "actuator_inertia": (
        {"actuator": {"rotor_inertia": [0.0041, 0.0141, 0.0141, 0.0041]}}, None, "exciting",
        {("actuator_inertia", (2,)): {"I_a": 0.01}, ("actuator_inertia", (3,)): {"I_a": 0.01}},
        [(lambda p: p.model_terms.arm_inertia_extra_kgm2[1], 0.01),
         (lambda p: p.model_terms.arm_inertia_extra_kgm2[2], 0.01)]),
    "payload_mass": (
        {"payload_kg": 0.3}, None, 1,
        {("payload_mass", (1, 2, 3, 4)): {"m": 0.3}},
        [(lambda p: p.inertia.payload_kg, 0.3)]),
    "torque_gain": (
        {"actuator": {"torque_gain": [0.85, 1.0, 1.0, 0.85]}}, None, 1,
        {("torque_gain", (1,)): {"g": 1 / 0.85 - 1}, ("torque_gain", (4,)): {"g": 1 / 0.85 - 1}},
        [(lambda p: p.model_terms.torque_gain[0], 0.85), (lambda p: p.model_terms.torque_gain[3], 0.85)]),
    "position_ripple": (
        {"ripple": {"amplitude": [0.0, 0.4, 0.0, 0.4], "period": [RIPPLE_P] * 4}}, None, 1,
        {("position_ripple", (2,)): {"a_sin": 0.4}, ("position_ripple", (4,)): {"a_sin": 0.4}},
        [(lambda p: p.model_terms.ripple_amplitude_Nm[1], 0.4), (lambda p: p.model_terms.ripple_amplitude_Nm[3], 0.4)]),
    "gravity_moment": (
        # rear arm 0.28 -> 0.18 kg: m_ra r_ra falls by 0.1 kg x 0.15 m on all four arms (inertia about the axis
        # unchanged)
        {"parameters": {"inertia": {"rear_arm_mass_kg": 0.18}}}, None, "exciting",
        {("gravity_moment", (1, 2, 3, 4)): {"delta_ma_ra": -0.015}},
        [(lambda p, j=j: p.model_terms.arm_first_moment_extra_kgm[j], -0.015) for j in range(4)]),
    "two_effects": (
        {"payload_kg": 0.3}, {"friction": {"coulomb_Nm": [FC[0], 0.0, FC[2], FC[3]]}}, 1,
        {("payload_mass", (1, 2, 3, 4)): {"m": 0.3}, ("coulomb_friction", (2,)): {"F_c": FC[1]}},
        [(lambda p: p.inertia.payload_kg, 0.3), (lambda p: p.friction.coulomb_Nm[1], FC[1])]),
    "none_scenario1": ({}, None, 1, {}, []),
    "none_exciting": ({}, None, "exciting", {}, []),
    "none_low_speed": ({}, None, "low_speed", {}, []),
}
KNOWN_FAILURES = {
    "stribeck_friction_scenario1": "stiction at rest is no function of the velocity: F_s recovered (+4.0 % / +4.0 % "
                                   "after the bias correction) but the held-out RMS falls by 45 % / 31 % only",
}


#: the engine of the "measured" logs: the reference plant (the thresholds above were set on its runs)
LOG_ENGINE = "closed-chain"


class _Cache:
    def __init__(self):
        self.runs, self.diag = {}, {}

    def run(self, name):
        if name not in self.runs:
            plant, over, traj, _, _ = CASES[name]
            cfg = plant_config({**plant, "noise": NOISE}, source=f"hidden {name}")
            pm = P0.with_overrides(over, origin=f"model lacking {name}") if over else P0
            if traj == "exciting":
                rr = experiment.run("ex-pdff-2", trajectory=exciting_trajectory(P0), plant=cfg, model_params=pm,
                                    engine=LOG_ENGINE)
            elif traj == "low_speed":
                rr = experiment.run("ex-pdff-2", trajectory=low_speed_trajectory(P0), plant=cfg, model_params=pm,
                                    engine=LOG_ENGINE)
            else:
                rr = experiment.run("ex-pdff-2", scenario=traj, plant=cfg, model_params=pm, engine=LOG_ENGINE)
            assert not rr.saturated
            self.runs[name] = (rr, pm)
        return self.runs[name]

    def diagnosis(self, name, simulate=False):
        key = (name, simulate)
        if key not in self.diag:
            rr, pm = self.run(name)
            self.diag[key] = vm.run_diagnosis(rr.log, vm.VeloceModel(pm), simulate=simulate)
        return self.diag[key]


@pytest.fixture(scope="session")
def cache():
    return _Cache()


def _named(j):
    return {(e["name"], tuple(e["joints"])) for e in j["effects"]}


def _check_recovery(name, d, tmp_path):
    j = d.to_json()
    truth = CASES[name][3]
    by = {(e["name"], tuple(e["joints"])): e for e in j["effects"]}
    for key, params in truth.items():
        for pn, tv in params.items():
            v = by[key]["parameters"][pn]
            assert abs(v - tv) <= 0.10 * abs(tv), f"{key} {pn} = {v:.5g}, truth {tv:.5g}"
        b, a = np.array(j["residual_rms_before_Nm"]), np.array(j["residual_rms_after_Nm"])
        if len(key[1]) == 1:  # a per-joint effect: its joint
            jj = key[1][0]
            assert a[jj - 1] <= 0.5 * b[jj - 1], (f"{key} joint {jj}: held-out RMS {b[jj - 1]:.3f} -> "
                                                  f"{a[jj - 1]:.3f} N m")
        else:  # one parameter on all joints (payload, common gravity moment): the RMS over the joints
            rb, ra = np.sqrt(np.mean(b ** 2)), np.sqrt(np.mean(a ** 2))
            assert ra <= 0.5 * rb, f"{key}: held-out RMS over the joints {rb:.3f} -> {ra:.3f} N m ({b} -> {a})"
    path = tmp_path / f"{name}.yaml"
    d.augmented_params.save(path)
    p = load_params(path)
    for get, tv in CASES[name][4]:
        assert abs(get(p) - tv) <= 0.10 * abs(tv), f"augmented file: {get(p):.5g}, truth {tv:.5g}"


EFFECTS = [n for n in CASES if not n.startswith("none")]


@pytest.mark.slow
@pytest.mark.parametrize("name", EFFECTS)
def test_hidden_effect_named_exactly(cache, name):
    d = cache.diagnosis(name)
    assert _named(d.to_json()) == set(CASES[name][3])


@pytest.mark.slow
@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.xfail(strict=True, raises=AssertionError,
                                                                          reason=KNOWN_FAILURES[n]))
                                  if n in KNOWN_FAILURES else n for n in EFFECTS])
def test_hidden_effect_recovered_and_residual_halved(cache, name, tmp_path):
    _check_recovery(name, cache.diagnosis(name), tmp_path)


@pytest.mark.slow
def test_simulation_bias_correction_of_velocity_nonlinear_friction(cache):
    """Coulomb / Stribeck parameters are corrected by simulation (diagnosis.veloce.replay.simulation_bias_correction):
    the record says the LS value and the iterations; the LS fit on the filtered velocity is low, in the simulation
    too, so the correction raises it; the LS value is what bias_correction=False returns; effects linear in their
    columns are not corrected."""
    j = cache.diagnosis("stribeck_friction").to_json()
    assert j["bias_correction"]["applied"] and j["bias_correction"]["iterations"] == 2
    assert j["effects"], "stribeck_friction: no effect named"
    for e in j["effects"]:
        co = e["correction"]
        ls, delta = co["least_squares"]["F_s"], co["delta"]["F_s"]
        assert e["parameters"]["F_s"] == pytest.approx(ls + delta, abs=1e-12)
        first = co["iterations"][0]["refit_on_simulation"]["F_s"]
        assert first < ls and delta > 0  # the LS fit on the filtered velocity is low, in the simulation too
    rr, pm = cache.run("coulomb_friction")
    j_on = cache.diagnosis("coulomb_friction").to_json()
    j_off = vm.run_diagnosis(rr.log, vm.VeloceModel(pm), simulate=False, bias_correction=False).to_json()
    assert j_off["bias_correction"]["applied"] is False
    assert j_on["effects"], "coulomb_friction: no effect named"
    for a, b in zip(j_on["effects"], j_off["effects"], strict=True):
        assert a["correction"]["least_squares"]["F_c"] == pytest.approx(b["parameters"]["F_c"], rel=1e-12)
        assert b["correction"] is None
    j_pay = cache.diagnosis("payload_mass").to_json()
    assert all(e["correction"] is None for e in j_pay["effects"]) and not j_pay["bias_correction"]["applied"]


@pytest.mark.slow
def test_bias_correction_iteration_halves_the_gap_to_the_fixed_point(cache):
    """The iteration approaches the fixed point: the refit of the last simulated log is at least twice closer to the
    measured log's LS value than the refit of the first, on every corrected joint."""
    j = cache.diagnosis("stribeck_friction").to_json()
    assert j["effects"], "stribeck_friction: no effect named"
    for e in j["effects"]:
        co = e["correction"]
        ls = co["least_squares"]["F_s"]
        first, last = (it["refit_on_simulation"]["F_s"] for it in (co["iterations"][0], co["iterations"][-1]))
        print(f"joint {e['joints']}: |last - LS| {abs(last - ls):.4g}, |first - LS| {abs(first - ls):.4g} N m")
        assert abs(last - ls) < 0.5 * abs(first - ls)  # the iteration moves toward the fixed point


@pytest.mark.slow
def test_stribeck_bias_is_the_velocity_chatter_within_the_filter_window(cache):
    """Independent check of the cause the bias correction removes: with the Stribeck column evaluated on the
    plant's TRUE joint velocity (recorded by the simulation) and passed through the same filter as the
    measured torque, least squares on the nominal residual (whole log, this column alone) recovers F_s within 5 %
    (measured 0.501 / 0.511 N m), while the same fit with the column on the filtered velocity is lower
    (0.449 / 0.467 N m; the engine's fit-part estimate 0.437 / 0.468)."""
    from veloce_pin.measurement.filtering import smooth
    from veloce_pin.sim.plant import Plant

    V = []

    class Recording(Plant):  # the engine of the cached logs (LOG_ENGINE)
        def step(self, s, tau, dt):
            out = super().step(s, tau, dt)
            V.append(out[0].v[self.robot.actuated_v].copy())
            return out

    plant, _, _, _, _ = CASES["stribeck_friction"]
    cfg = plant_config({**plant, "noise": NOISE}, source="hidden stribeck_friction (recorded)")
    rr = experiment.run("ex-pdff-2", trajectory=low_speed_trajectory(P0), plant=cfg, model_params=P0,
                        plant_factory=Recording)
    rr0, _ = cache.run("stribeck_friction")
    assert np.array_equal(rr.log.tau_Nm, rr0.log.tau_Nm)  # the same (deterministic) log as the test case
    v_true = np.vstack([V[:1], np.asarray(V)])  # state after step k is sample k + 1; sample 0 at rest
    res = vm.run_diagnosis(rr.log, vm.VeloceModel(P0), simulate=False, bias_correction=False).result
    for j in (0, 1):
        r = res.residual_before_Nm[:, j]
        v = v_true[:, j]
        col_true = smooth(rr.log.t_s, np.exp(-(v / 0.1) ** 2) * np.tanh(v / 0.01), 0.05, 3)
        vf = res.signals.dq_rad_s[:, j]
        col_f = smooth(rr.log.t_s, np.exp(-(vf / 0.1) ** 2) * np.tanh(vf / vm.COULOMB_EPS_RAD_S), 0.05, 3)
        F_true, F_f = (col_true @ r) / (col_true @ col_true), (col_f @ r) / (col_f @ col_f)
        print(f"joint {j + 1}: F_s on the true velocity {F_true:.4f}, on the filtered velocity {F_f:.4f}")
        assert abs(F_true - 0.5) <= 0.05 * 0.5, f"joint {j + 1}: F_s on the true velocity {F_true:.4f}"
        assert F_f < F_true - 0.01, f"joint {j + 1}: filtered-velocity column {F_f:.4f} vs true {F_true:.4f}"


@pytest.mark.slow
def test_ripple_period_and_phase(cache):
    effects = cache.diagnosis("position_ripple").to_json()["effects"]
    assert effects, "position_ripple: no effect named"
    for e in effects:
        assert e["hyper"]["period_rad"] == pytest.approx(RIPPLE_P, rel=1e-12)
        assert abs(e["parameters"]["b_cos"]) < 0.04  # 10 % of the amplitude: the plant's ripple is A sin(2 pi q / P)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["stribeck_friction", "stribeck_friction_scenario1"])
def test_stribeck_velocity_from_the_grid(cache, name):
    effects = cache.diagnosis(name).to_json()["effects"]
    assert effects, f"{name}: no effect named"
    for e in effects:
        assert e["hyper"]["vs_rad_s"] == 0.1


@pytest.mark.slow
@pytest.mark.parametrize("name", ["none_scenario1", "none_exciting", "none_low_speed"])
def test_no_hidden_effect_no_false_alarm(cache, name):
    j = cache.diagnosis(name).to_json()
    assert j["effects"] == []
    assert j["residual_rms_after_Nm"] == j["residual_rms_before_Nm"]
    assert max(j["residual_rms_before_Nm"]) < 0.1  # N m: the noise floor (PD on quantised encoders + 0.03 N m noise)
    assert "No effect" in j["verdict"]


@pytest.mark.slow
def test_two_effects_and_simulation_gap_shrinks(cache):
    d = cache.diagnosis("two_effects", simulate=True)
    j = d.to_json()
    gb, ga = j["simulation_gap_before"], j["simulation_gap_after"]
    assert gb["available"] and ga["available"]
    tb, ta = np.sqrt(np.mean(np.square(gb["torque_rms_gap_Nm"]))), np.sqrt(np.mean(np.square(ga["torque_rms_gap_Nm"])))
    assert ta <= 0.5 * tb
    assert abs(ga["rmset_gap_cm"]) < abs(gb["rmset_gap_cm"])
    assert gb["measured_rmset_cm"] == ga["measured_rmset_cm"]
    assert "Simulation gap" in j["verdict"]
    loc = j["locate"]["joints"][1]  # joint 2 carries the hidden Coulomb friction
    assert loc["n_reversals"] >= 1 and len(loc["rms_by_segment_Nm"]) == 12


def test_payload_and_gravity_columns_independent(params):
    """payload_mass column = J_m^-T [x'', y'', z'' + g, 0] (from kinematics.inverse_jacobian, not the
    model's difference of two evaluations); gravity_moment column = g cos(q)."""
    from conftest import random_states

    from veloce_pin.diagnosis.effects import Signals

    X, Xd, Xdd = random_states(params, 20, seed=4, speed=0.5, acc=5.0)
    q, qd, qdd, J, _ = K.joint_motion(params, X, Xd, Xdd)
    sig = Signals(np.arange(20) * 1e-3, q, qd, qdd, np.zeros_like(q))
    m = vm.VeloceModel(params)
    effs = {(e.name, e.per_joint): e for e in m.model_effects()}
    B = effs["payload_mass", False].block(sig)[:, :, 0]
    acc = Xdd.copy()
    acc[:, 2] += params.inertia.gravity_m_s2
    acc[:, 3] = 0.0
    ref = np.linalg.solve(np.swapaxes(J, 1, 2), acc[:, :, None])[:, :, 0]
    assert np.max(np.abs(B - ref)) < 1e-9
    G = effs["gravity_moment", True].columns(sig, 2)[:, 0]
    assert np.allclose(G, params.inertia.gravity_m_s2 * np.cos(q[:, 2]), atol=1e-12)
    # point-mass nominal = Gamma^2 of eq. (11) at the motion (tanh Coulomb of width 0.02 rad/s); the default
    # nominal adds the uniform rods' inertia torque (forearm_column, checked against the closed chain below)
    p_t = params.with_overrides({"friction": {"coulomb_smoothing_rad_s": vm.COULOMB_EPS_RAD_S}})
    g2 = models.gamma2(p_t, X, Xd, Xdd)
    assert np.max(np.abs(vm.VeloceModel(params, forearm="point-mass").nominal_torque(sig) - g2)) < 1e-8
    rod = m.forearm_column(sig)
    assert np.max(np.abs(rod)) > 0.01  # N m
    assert np.max(np.abs(m.nominal_torque(sig) - g2 - rod)) < 1e-8


@pytest.mark.slow
def test_cli_model_json_out_and_augmented_file_closes_the_gap(cache, tmp_path, capsys):
    rr, pm = cache.run("coulomb_friction")
    model_file = tmp_path / "model_without_coulomb.yaml"
    pm.save(model_file)
    log_path = write_log(tmp_path / "log.csv", rr.log)
    out = tmp_path / "out"
    assert main(["diagnose", str(log_path), "--model", str(model_file), "--json", "--out", str(out)]) == 0
    j = json.loads(capsys.readouterr().out)
    for k in ("effects", "residual_rms_before_Nm", "residual_rms_after_Nm", "simulation_gap_before",
              "simulation_gap_after", "verdict"):
        assert k in j
    for e in j["effects"]:
        assert set(e) >= {"name", "joints", "parameters", "stderr", "heldout_rms_before_Nm", "heldout_rms_after_Nm"}
    assert _named(j) == {("coulomb_friction", (2,)), ("coulomb_friction", (4,))}
    assert j["simulation_gap_before"]["available"] and len(j["simulation_gap_after"]["joint_rms_gap_rad"]) == 4
    for f in ("diagnosis.json", "diagnosis.txt", "augmented_params.yaml", "diagnosis_locate_veloce.png",
              "diagnosis_simulation_gap.png", "diagnosis_before_after.png"):
        assert (out / f).stat().st_size > 0
    # the augmented parameter file loads everywhere (--model FILE) and leaves nothing to find in the same log
    assert main(["diagnose", str(log_path), "--model", str(out / "augmented_params.yaml"), "--json",
                 "--no-simulate"]) == 0
    j2 = json.loads(capsys.readouterr().out)
    assert j2["effects"] == []
    assert max(j2["residual_rms_before_Nm"]) < 0.12
    # as-published convention (J = 0.0126 kg m^2 counts the rear arm's 0.0085 twice), on the exciting log where
    # q'' is large enough: the double count shows up as a NEGATIVE actuator inertia on every joint, flagged
    rr2, _ = cache.run("none_exciting")
    log2 = write_log(tmp_path / "log2.csv", rr2.log)
    assert main(["diagnose", str(log2), "--model", "as-published", "--json", "--no-simulate",
                 "--effects", "actuator_inertia"]) == 0
    j3 = json.loads(capsys.readouterr().out)
    I = {e["joints"][0]: (e["parameters"]["I_a"], e["flags"]) for e in j3["effects"] if e["name"] == "actuator_inertia"}
    assert set(I) == {1, 2, 3, 4}
    for v, flags in I.values():
        assert v < 0 and any("non-physical" in f for f in flags)
    print("as-published: I_a =", {k: round(v[0], 5) for k, v in I.items()}, "kg m^2 (double count 0.0085)")


@pytest.mark.slow
def test_cli_forearm_and_bias_correction_flags(cache, tmp_path, capsys):
    """--forearm point-mass gives the paper's model (assumption 2): on the default uniform-rod plant the rods'
    inertia is then found (forearm_inertia, c consistent with 1 within 3 standard errors); --no-bias-correction
    keeps least squares."""
    rr, _ = cache.run("none_exciting")
    log = write_log(tmp_path / "log.csv", rr.log)
    assert main(["diagnose", str(log), "--model", "consistent", "--forearm", "point-mass", "--effects",
                 "forearm_inertia",
                 "--json", "--no-simulate", "--no-bias-correction"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert "point-mass forearms" in j["model"] and j["bias_correction"]["applied"] is False
    assert [e["name"] for e in j["effects"]] == ["forearm_inertia"]
    e = j["effects"][0]
    assert abs(e["parameters"]["c"] - 1.0) <= 3 * e["stderr"]["c"] < 0.5  # measured c = 0.92 +- 0.09


@pytest.mark.slow
def test_replay_that_diverges_is_reported_not_raised(cache):
    """A non-physical model (Stribeck excess 1e6 N m) makes the replay fail (measured: the simulation diverges at
    t = 0.000 s, joint speed 939 rad/s; with 1e4 N m, where the replay once failed at sample 1687, it now runs to the
    end saturated, the divergence depending on the numerical libraries); replay / simulation_gap say so instead of
    raising, so a diagnosis keeps its least-squares values (simulation_bias_correction reports "applied": False)."""
    rr, _ = cache.run("none_scenario1")
    bad = P0.with_overrides({"friction": {"stribeck_extra_Nm": [1e6] * 4}}, origin="non-physical")
    out, sc, _, why = vm.replay(rr.log, bad, "consistent", P0)
    assert out is None and sc == 1 and "the replay on the model failed" in why
    g = vm.simulation_gap(rr.log, bad, "consistent", P0)
    assert g["available"] is False and "failed" in g["reason"]


@pytest.mark.slow
def test_replay_from_the_logs_own_reference(cache):
    """A log whose meta cannot rebuild its reference (e.g. a trajectory CSV without waypoints) is replayed from
    its own x_ref with finite-difference derivatives. Against the exact rebuild on the exciting log: RMSET within
    5 % (measured 2 %) and the smoothed commanded torques within 0.2 N m RMS (measured 0.11; the quantisation
    chatter alone makes two exact replays whose models differ by 1e-9 kg payload differ by 0.05-0.06 N m)."""
    import copy
    import dataclasses

    from veloce_pin.measurement.filtering import smooth

    rr, pm = cache.run("none_exciting")
    meta = copy.deepcopy(rr.log.meta)
    del meta["trajectory"]["waypoints"]
    log2 = dataclasses.replace(rr.log, meta=meta)
    a, _, _, why_a = vm.replay(rr.log, pm, "consistent", pm)
    b, _, _, why_b = vm.replay(log2, pm, "consistent", pm)
    assert a is not None and b is not None, (why_a, why_b)
    assert abs(b.rmset_cm - a.rmset_cm) <= 0.05 * a.rmset_cm
    t = rr.log.t_s
    gap = np.sqrt(np.mean((smooth(t, a.log.tau_Nm, 0.05) - smooth(t, b.log.tau_Nm, 0.05)) ** 2, axis=0))
    assert np.all(gap < 0.2), gap
    t_jitter = t.copy()
    t_jitter[5] += 3e-4  # non-uniform sampling: the controller cannot be replayed on it
    log3 = dataclasses.replace(log2, t_s=t_jitter)
    out, _, _, why = vm.replay(log3, pm, "consistent", pm)
    assert out is None and "nothing to replay" in why


def test_bad_logs_name_column_and_row(tmp_path, capsys):
    p = tmp_path / "bad.csv"
    head = "t_s,q1_rad,q2_rad,q3_rad,q4_rad,tau1_Nm,tau2_Nm,tau3_Nm,tau4_Nm\n"
    p.write_text(head + "0,0,0,0,0,1,1,1,1\n0.001,0,0,nan,0,1,1,1,1\n")
    assert main(["diagnose", str(p), "--model", "consistent"]) == 2
    err = capsys.readouterr().err
    assert "q3_rad" in err and "row 2" in err
    p.write_text(head + "0,0,0,0,0,1,1,1,1\n0.001,0,0,0,0,1,1,1,1\n0.001,0,0,0,0,1,1,1,1\n")
    assert main(["diagnose", str(p), "--model", "consistent"]) == 2
    assert "'t_s' is not strictly increasing at data row 3" in capsys.readouterr().err
    p.write_text(head.replace(",tau4_Nm", "") + "0,0,0,0,0,1,1,1\n0.001,0,0,0,0,1,1,1\n")
    assert main(["diagnose", str(p), "--model", "consistent"]) == 2
    assert "tau4_Nm" in capsys.readouterr().err
    assert main(["diagnose", str(p), "--model", str(tmp_path / "nope.yaml")]) == 2
    assert "nope.yaml" in capsys.readouterr().err


@pytest.mark.slow
def test_report_case(tmp_path):
    r = diagnosis_case_for_report(tmp_path)
    named = {(e["name"], tuple(e["joints"])) for e in r["effects"]}
    for jj in (1, 2, 4):  # Table I Coulomb of joint 3 (0.058 N m) is below the noise floor
        assert ("coulomb_friction", (jj,)) in named
    for jj in (1, 2, 3, 4):
        assert ("torque_offset", (jj,)) in named
    by = {(e["name"], tuple(e["joints"])): e["parameters"] for e in r["effects"]}
    assert abs(by["coulomb_friction", (2,)]["F_c"] - FC[1]) <= 0.1 * FC[1]
    assert abs(by["torque_offset", (4,)]["tau_0"] - D0[3]) <= 0.1 * abs(D0[3])
    assert sum(r["residual_rms_after_Nm"]) <= 0.5 * sum(r["residual_rms_before_Nm"])
    gb, ga = r["simulation_gap_before"], r["simulation_gap_after"]
    assert max(ga["torque_rms_gap_Nm"]) <= 0.5 * min(gb["torque_rms_gap_Nm"])
    assert "Coulomb" in r["markdown"] or "coulomb_friction" in r["markdown"]
    for f in r["figures"]:
        assert (tmp_path / f.split("/")[-1]).stat().st_size > 0


# ---------------------------------------------------------------------------------------------
# Opt-in forearm_inertia (rod inertia neglected by assumption 2) and the rest-sample mask
# ---------------------------------------------------------------------------------------------
ALL_WITH_FOREARM = ["coulomb_friction", "viscous_friction", "torque_offset", "stribeck_friction", "actuator_inertia",
                    "torque_gain", "position_ripple", "payload_mass", "gravity_moment", "forearm_inertia"]


@pytest.mark.slow
def test_forearm_inertia_with_point_mass_nominal(cache, tmp_path):
    """The point-mass nominal (``forearm="point-mass"``, assumption 2 of the paper) with forearm_inertia offered
    on the uniform-rod plant: the rods' inertia is named (c within 10 % of 1) and the hidden I_a of joints 2 and
    3 is recovered within 10 %; the parameter file has no key for c (said in a note, not written)."""
    rr, pm = cache.run("actuator_inertia")
    d = vm.run_diagnosis(rr.log, vm.VeloceModel(pm, forearm="point-mass"), simulate=False, include=ALL_WITH_FOREARM)
    j = d.to_json()
    assert _named(j) == set(CASES["actuator_inertia"][3]) | {("forearm_inertia", (1, 2, 3, 4))}
    by = {(e["name"], tuple(e["joints"])): e["parameters"] for e in j["effects"]}
    assert abs(by["forearm_inertia", (1, 2, 3, 4)]["c"] - 1.0) <= 0.10
    b, a = np.array(j["residual_rms_before_Nm"]), np.array(j["residual_rms_after_Nm"])
    for jj in (2, 3):
        assert abs(by["actuator_inertia", (jj,)]["I_a"] - 0.01) <= 0.10 * 0.01
        assert a[jj - 1] <= 0.5 * b[jj - 1]
    assert any("forearm_inertia" in n for n in d.augmentation.notes)  # no parameter-file key: said, not written
    # and not offered by default
    assert "forearm_inertia" not in {e.name for e in _Restricted(vm.VeloceModel(pm), None).model_effects()}


@pytest.mark.slow
def test_forearm_inertia_named_on_point_mass_plant(tmp_path):
    """The default (uniform-rod) nominal on a POINT-MASS plant with forearm_inertia offered: the rods' inertia
    error is named with c within 10 % of -1 and the hidden I_a of joints 2 and 3 is recovered within 10 %."""
    cfg = plant_config({"forearm": "point-mass", "actuator": {"rotor_inertia": [0.0041, 0.0141, 0.0141, 0.0041]},
                        "noise": NOISE}, source="point-mass rods, hidden actuator inertia")
    rr = experiment.run("ex-pdff-2", trajectory=exciting_trajectory(P0), plant=cfg, model_params=P0,
                        engine=LOG_ENGINE)
    j = vm.run_diagnosis(rr.log, vm.VeloceModel(P0), simulate=False, include=ALL_WITH_FOREARM).to_json()
    assert _named(j) == set(CASES["actuator_inertia"][3]) | {("forearm_inertia", (1, 2, 3, 4))}
    by = {(e["name"], tuple(e["joints"])): e["parameters"] for e in j["effects"]}
    assert abs(by["forearm_inertia", (1, 2, 3, 4)]["c"] + 1.0) <= 0.10
    for jj in (2, 3):
        assert abs(by["actuator_inertia", (jj,)]["I_a"] - 0.01) <= 0.10 * 0.01


def test_forearm_column_is_the_closed_chain_difference(params):
    """The closed-form column (Gamma^3's rod term) against the exact per-sample difference of the two
    closed-chain inverse dynamics, and zero for c = 0 (the model's own point-mass rods reproduce eq. (7))."""
    from veloce_pin.diagnosis.effects import Signals
    from veloce_pin.robot import closed_chain as cc

    traj = exciting_trajectory(params)
    sl = slice(1000, 1300)
    q, qd, qdd, _, _ = K.joint_motion(params, traj.X[sl], traj.Xd[sl], traj.Xdd[sl])
    sig = Signals(traj.t_s[sl], q, qd, qdd, np.zeros_like(q))
    m = vm.VeloceModel(params)
    col = m.forearm_column(sig)
    ru, rpm = cc.load_robot(params, forearm="uniform-rod"), cc.load_robot(params, forearm="point-mass")
    wu, wpm = cc.make_workspace(ru), cc.make_workspace(rpm)
    exact = np.array([(cc.inverse_dynamics(ru, wu, cc.configuration_from_pose(ru, traj.X[sl][i], q[i], wu), qd[i],
                                           qdd[i])
                       - cc.inverse_dynamics(rpm, wpm, cc.configuration_from_pose(rpm, traj.X[sl][i], q[i], wpm),
                                             qd[i], qdd[i])) / params.model_terms.torque_gain
                      for i in range(len(q))])
    assert np.max(np.abs(exact)) > 0.05  # N m: the rod inertia matters on this path
    assert np.max(np.abs(col - exact)) < 1e-3 * np.max(np.abs(exact))
    rp = cc.load_robot(params, forearm="point-mass")
    ws = cc.make_workspace(rp)
    for i in (0, 150, 299):
        tp = cc.inverse_dynamics(rp, ws, cc.configuration_from_pose(rp, traj.X[sl][i], q[i], ws), qd[i], qdd[i])
        assert np.allclose(tp, models.gamma(params, traj.X[sl][i], traj.Xd[sl][i], traj.Xdd[sl][i]), atol=1e-8)


@pytest.mark.slow
def test_rest_mask_option_reports_and_does_not_false_alarm(cache):
    """rest_speed_rad_s = 0.05 rad/s (the v_min of the Sec. V-B identification): rest samples out of fit and
    score, their fraction and residual reported; no false alarm; Stribeck still named with its v_s."""
    rr, pm = cache.run("none_scenario1")
    j = vm.run_diagnosis(rr.log, vm.VeloceModel(pm), simulate=False, rest_speed_rad_s=0.05).to_json()
    assert j["effects"] == []
    rm = j["rest_mask"]
    assert rm["rest_speed_rad_s"] == 0.05 and all(0.1 < f < 0.5 for f in rm["masked_fraction"])
    assert all(x is not None and x > 0 for x in rm["heldout_rms_at_rest_before_Nm"])
    rr, pm = cache.run("stribeck_friction_scenario1")
    j = vm.run_diagnosis(rr.log, vm.VeloceModel(pm), simulate=False, rest_speed_rad_s=0.05).to_json()
    assert _named(j) == set(CASES["stribeck_friction_scenario1"][3])
    assert all(e["hyper"]["vs_rad_s"] == 0.1 for e in j["effects"])
    assert j["rest_mask"]["heldout_rms_at_rest_before_Nm"][1] > 0.3  # N m: the stiction at rest is reported


def test_low_speed_trajectory_is_slow_steady_reachable_and_rest_to_rest(params):
    """The Stribeck excitation: dt = the control period, rest at both ends at the home pose, joints 1-2 spend
    seconds at 0.03-0.3 rad/s in EACH direction; X, X', X'' map back (kinematics.joint_motion, the inverse of
    the cartesian_motion used to build it) to q', q'' consistent with finite differences of q."""
    tr = low_speed_trajectory(params)
    dt = params.control.period_s
    assert np.allclose(np.diff(tr.t_s), dt)
    q, qd, qdd, J, _ = K.joint_motion(params, tr.X, tr.Xd, tr.Xdd)
    q_home = K.inverse_kinematics(params, K.home_pose(params))
    assert np.allclose(q[0], q_home, atol=1e-9) and np.allclose(q[-1], q_home, atol=1e-9)
    assert np.max(np.abs(qd[[0, -1]])) < 1e-9 and np.max(np.abs(qdd[[0, -1]])) < 1e-9
    for j in (0, 1):
        for sgn in (1, -1):
            steady = (sgn * qd[:, j] >= 0.03) & (sgn * qd[:, j] <= 0.3) & (np.abs(qdd[:, j]) < 0.05)
            assert np.count_nonzero(steady) * dt >= 3.0  # s of steady low-speed motion per direction
    assert np.max(np.abs(np.gradient(q, dt, axis=0) - qd)[2:-2]) < 1e-4
    assert np.max(np.abs(np.gradient(qd, dt, axis=0) - qdd)[2:-2]) < 5e-3
    assert max(K.condition_number(params, tr.X[::50])) < 3.0


def print_case_table():
    """The per-effect figures of the closing note and the README: ``python3 tests/test_diagnosis_veloce.py``."""
    import time

    c = _Cache()
    for name in CASES:
        t0 = time.perf_counter()
        j = c.diagnosis(name).to_json()
        b, a = np.array(j["residual_rms_before_Nm"]), np.array(j["residual_rms_after_Nm"])
        print(f"== {name} ({time.perf_counter() - t0:.1f} s; bias correction: "
              f"{'applied' if j['bias_correction']['applied'] else 'not applied'})")
        for e in j["effects"]:
            tv = CASES[name][3].get((e["name"], tuple(e["joints"])), {})
            ps = ", ".join(f"{k} = {v:.4g}"
                           + (f" (truth {tv[k]:.4g}, {100 * (v - tv[k]) / abs(tv[k]):+.1f} %)" if k in tv else "")
                           for k, v in e["parameters"].items())
            ls = f"; least squares {e['correction']['least_squares']}" if e["correction"] else ""
            print(f"   {e['name']} on joint(s) {e['joints']}: {ps}{ls}")
        print(f"   held-out RMS [N m] before {np.round(b, 3)} after {np.round(a, 3)}; shrink "
              f"{np.round(100 * (1 - a / b), 1)} %")


if __name__ == "__main__":
    print_case_table()


def test_a_drive_gain_from_one_plus_g_not_positive_is_not_written():
    """A torque gain with 1 + g <= 0 (the measured torque opposes the model's: no drive gain does that) is flagged by
    the diagnosis and not written to the augmented parameter file (a note says so), while a physical one on another
    joint is written as k / (1 + g)."""
    from types import SimpleNamespace

    from veloce_pin.diagnosis.effects import TorqueGain
    from veloce_pin.diagnosis.selection import Candidate
    from veloce_pin.diagnosis.veloce.augment import augmented_params

    model = vm.load_nominal_model("consistent")
    k0 = np.asarray(model.base_params.model_terms.torque_gain, dtype=float)
    sel = SimpleNamespace(selected=[Candidate(TorqueGain(), (0,), np.arange(1)), Candidate(TorqueGain(), (2,),
                                                                                           np.arange(1))],
                          theta=[np.array([-1.5]), np.array([0.25])], stderr=[np.array([0.01]), np.array([0.01])])
    aug = augmented_params(SimpleNamespace(selection=sel), model)
    k = np.asarray(aug.params.model_terms.torque_gain, dtype=float)
    assert k[0] == k0[0] and math.isclose(k[2], k0[2] / 1.25, rel_tol=1e-12)
    assert any("joint 1" in n and "not written" in n for n in aug.notes)
    assert [c["joint"] for c in aug.changes] == [3]
