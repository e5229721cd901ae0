"""Full base-parameter identification (veloce_pin.identification.base_parameters): the parameter-file mapping
reproduces Y_b beta exactly, recovery on a simulated exciting log, physical bounds, the identify
command, and the end-to-end case (identified model improves Ex-PDFF II on scenario 2)."""

import json

import numpy as np
import pytest

from veloce_pin.dynamics import models
from veloce_pin.dynamics.regressors import base_parameters, exciting_samples, regressor_function
from veloce_pin.dynamics.symbolic import evaluate
from veloce_pin.exceptions import VelocePinError
from veloce_pin.identification import base_parameters as F
from veloce_pin.identification.excitation import design_exciting_trajectory
from veloce_pin.measurement.logs import write_log
from veloce_pin.params import default_params, load_params
from veloce_pin.sim import experiment, plant


@pytest.fixture(scope="module")
def p():
    return default_params()


@pytest.fixture(scope="module")
def base(p):
    return base_parameters(p)


@pytest.fixture(scope="module")
def exciting(p):
    return design_exciting_trajectory(p, 6.0, seed=0).trajectory


def test_parameter_file_mapping_reproduces_y_beta(p, base, tmp_path):
    """models.gamma2 with the written parameters == Y_b beta (to rounding), for a perturbed beta,
    with a known payload taken out; and the file round-trips through load_params."""
    rng = np.random.default_rng(3)
    beta0 = F.nominal_beta(p, base)
    beta = beta0 * (1 + 0.3 * rng.uniform(-1, 1, beta0.size))
    lb, _ = F.physical_bounds(base, p)
    beta = np.maximum(beta, lb)
    beta[0] += 0.2  # identified with a known 0.2 kg payload on the tool
    q = F.params_from_beta(p, base, beta, known_payload_kg=0.2)
    assert q.inertia.payload_kg == 0.0
    X, Xd, Xdd = exciting_samples(p, 300, seed=5)
    Y, _ = evaluate(regressor_function(p), X, Xd, Xdd)
    tau_beta = base.base_regressor(Y) @ beta
    # the written file carries the known payload again when the scenario adds it
    q_with = q.with_overrides({"inertia": {"payload_kg": 0.2}})
    tau = models.gamma2(q_with, X, Xd, Xdd)
    assert np.max(np.abs(tau - tau_beta)) <= 1e-12 * np.max(np.abs(tau_beta))
    assert np.max(np.abs(F.nominal_beta(q_with, base) - beta)) <= 1e-14 * np.max(np.abs(beta)) + 1e-15
    q.save(tmp_path / "id.yaml")
    assert load_params(tmp_path / "id.yaml") == q


def test_non_physical_estimates_are_refused(p, base):
    beta = F.nominal_beta(p, base)
    i = base.combinations.index("B_3 + fv_3")
    bad = beta.copy(); bad[i] = -0.2
    with pytest.raises(F.NonPhysicalEstimateError, match="joint 3.*f_v < 0.*physical"):
        F.params_from_beta(p, base, bad, method="ols")
    bad = beta.copy(); bad[0] = 0.1
    with pytest.raises(F.NonPhysicalEstimateError, match="plate_upper_mass_kg"):
        F.params_from_beta(p, base, bad)


@pytest.fixture(scope="module")
def noisy_run(p, exciting):
    """Point-mass forearms (model structure exact), encoder quantisation 20000 counts/rev, 0.1 N m torque noise."""
    cfg = plant.plant_config({"forearm": "point-mass", "noise": {"torque_std": 0.1, "seed": 1}})
    return cfg, experiment.run("ex-pdff-2", trajectory=exciting, plant=cfg, model_params=p)


@pytest.fixture(scope="module")
def estimates(p, base, noisy_run):
    _, run = noisy_run
    sig = F.prepare_signals(run.log, p)
    zs = F.instrument_signals(run.log, p, sig)
    return {m: F.identify(run.log, p, m, base=base, signals=sig, instruments=zs) for m in F.METHODS}


def _z_and_rel(est, truth):
    return (est.beta - truth) / est.stderr, (est.beta - truth) / np.abs(truth)


@pytest.mark.slow
@pytest.mark.parametrize("method", ("ols", "wls", "physical"))
def test_recovery_within_3_stderr_and_2_percent(base, noisy_run, estimates, method):
    """Every base parameter but I_tool within 3 standard errors (2 % where precise); I_tool biased upward
    beyond 3 standard errors by the closed loop, and not by the instrumental-variable estimate."""
    cfg, _ = noisy_run
    truth = base.beta(F.plant_theta(cfg))
    est = estimates[method]
    assert est.at_bound == []
    z, rel = _z_and_rel(est, truth)
    precise = est.stderr / np.abs(truth) < 0.005
    assert precise.sum() >= 2  # the criterion is not vacuous (measured: fc_2, fc_4)
    assert np.all(np.abs(rel[precise]) <= 0.02), [(n, r) for n, r, k in zip(est.names, rel, precise) if k]
    others = [k for k, n in enumerate(est.names) if n != "I_tool"]
    assert np.all(np.abs(z[others]) <= 3.0), sorted(zip(np.abs(z).round(2), est.names))[-3:]
    # I_tool (the smallest contribution: alpha'' is seen through the 8 mm/rad screw) is biased upward by
    # least squares on this closed-loop log, by quantisation and by torque noise, also with the TRUE joint
    # angles in the regressor (so not an errors-in-variables effect of the encoder): the commanded torque
    # carries the loop's reaction to the noise (K_p x quantisation error), correlated with the motion it
    # causes. The physical statement: ols/wls/physical are biased upward beyond 3 standard errors (the
    # acceptance bound of every other parameter), the instrumental-variable estimate of the same log is
    # within 3 standard errors (the instruments, the reference motion, are uncorrelated with the noise).
    k = est.names.index("I_tool")
    assert z[k] > 3.0, f"{method}: I_tool = truth {rel[k]:+.1%} (z = {z[k]:.2f}), not biased upward beyond 3 stderr"
    z_iv, _ = _z_and_rel(estimates["iv"], truth)
    assert abs(z_iv[k]) <= 3.0, f"iv: I_tool z = {z_iv[k]:.2f}"


@pytest.mark.slow
@pytest.mark.parametrize("method", F.IV_METHODS)
def test_iv_recovers_every_base_parameter(base, noisy_run, estimates, method):
    """The identification criterion, for EVERY base parameter including I_tool: within 3 standard errors,
    and within 2 % where the relative standard error is below 0.5 % (instruments: the base
    regressor on the reference motion q_ref, uncorrelated with the encoder and torque noise)."""
    cfg, _ = noisy_run
    truth = base.beta(F.plant_theta(cfg))
    est = estimates[method]
    assert est.at_bound == []
    z, rel = _z_and_rel(est, truth)
    precise = est.stderr / np.abs(truth) < 0.005
    assert precise.sum() >= 2  # not vacuous (measured: B_4 + fv_4, fc_2, fc_4)
    assert np.all(np.abs(rel[precise]) <= 0.02), [(n, r) for n, r, k in zip(est.names, rel, precise) if k]
    assert np.all(np.abs(z) <= 3.0), sorted(zip(np.abs(z).round(2), est.names))[-3:]


@pytest.mark.slow
def test_physical_iv_equals_iv_when_no_bound_is_active(estimates):
    """Two formulations of the same estimate: the IV normal equations (Z^T W A) beta = Z^T W y and the
    bounded 2SLS (bvls on the projection of A on Z) with no active bound; same covariance."""
    a, b = estimates["iv"], estimates["physical-iv"]
    assert b.at_bound == []
    assert np.allclose(a.beta, b.beta, rtol=1e-8, atol=0.0)
    assert np.allclose(a.stderr, b.stderr, rtol=1e-6, atol=0.0)
    assert np.allclose(a.joint_weights, b.joint_weights, rtol=1e-6)


@pytest.mark.slow
def test_iv_needs_the_reference_in_the_log(p, base, noisy_run):
    _, run = noisy_run
    log = run.log
    bare = type(log)(t_s=log.t_s, q_rad=log.q_rad, tau_Nm=log.tau_Nm, x_ref=log.x_ref, meta=log.meta)
    with pytest.raises(VelocePinError, match="qref1_rad"):
        F.identify(bare, p, "iv", base=base)
    with pytest.raises(ValueError, match="unknown identification method 'ivx'"):
        F.identify(log, p, "ivx", base=base)


@pytest.mark.slow
def test_stderr_correlation_and_residuals(estimates):
    for est in estimates.values():
        assert np.all(est.stderr > 0) and np.all(np.isfinite(est.stderr))
        C = est.correlation
        assert np.allclose(np.diag(C), 1.0) and np.allclose(C, C.T) and np.max(np.abs(C)) <= 1 + 1e-12
        # residual RMS per joint: a few hundredths of a N m (0.1 N m white noise, filtered)
        assert np.all(est.residual_rms_Nm < 0.08) and np.all(est.residual_rms_Nm > 0.005)
        assert est.condition_number < 100
    w = estimates["wls"].joint_weights
    assert w.max() == 1.0 and np.all(w > 0.3)


def test_physical_never_returns_non_physical_values(p, base):
    """A log with the wrong friction sign everywhere: ols goes non-physical, physical stays in bounds."""
    X, Xd, Xdd = exciting_samples(p, 400, seed=9)
    Y, _ = evaluate(regressor_function(p), X, Xd, Xdd)
    Yb = base.base_regressor(Y)
    beta = F.nominal_beta(p, base)
    for name in ("B_2 + fv_2", "fc_3", "m_low"):
        beta[base.combinations.index(name)] *= -1.0
    lb, ub = F.physical_bounds(base, p)
    rng = np.random.default_rng(0)
    tau = Yb @ beta + 0.01 * rng.standard_normal((400, 4))
    A = Yb.reshape(-1, base.rank)
    n = np.linalg.norm(A, axis=0)
    x_ols, _ = F._solve(A / n, tau.ravel(), np.ones(A.shape[0]))
    x_ph, active = F._solve(A / n, tau.ravel(), np.ones(A.shape[0]), lb * n, ub * n)
    assert np.any(x_ols / n < lb - 1e-9)
    assert np.all(x_ph / n >= lb - 1e-15)
    assert {base.combinations[i] for i in np.flatnonzero(active)} >= {"B_2 + fv_2", "fc_3", "m_low"}


def test_identify_command_writes_a_loadable_parameter_file(tmp_path, capsys, noisy_run, p, estimates):
    from veloce_pin.cli import main
    _, run = noisy_run
    write_log(tmp_path / "log.csv", run.log)
    out = tmp_path / "id.yaml"
    rc = main(["identify", str(tmp_path / "log.csv"), "--method", "physical", "--out", str(out), "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    q = load_params(out)
    assert len(d["parameters"]) == 23 and d["method"] == "physical" and d["non_physical"] == []
    est = {r["name"]: r["estimate"] for r in d["parameters"]}
    assert q.friction.coulomb_Nm[1] == pytest.approx(est["fc_2"], rel=1e-12)
    assert q.friction.viscous_Nms_rad[3] + q.actuator.damping_Nms_rad == pytest.approx(est["B_4 + fv_4"], rel=1e-12)
    assert sum(q.plate_masses_kg) == pytest.approx(est["m_up + payload"] + est["m_low"], rel=1e-12)
    # the instrumental-variable method from the command line (the CSV log carries qref1..4_rad)
    rc = main(["identify", str(tmp_path / "log.csv"), "--method", "physical-iv", "--json"])
    assert rc == 0
    d_iv = json.loads(capsys.readouterr().out)
    assert d_iv["method"] == "physical-iv" and d_iv["non_physical"] == [] and len(d_iv["parameters"]) == 23
    est_iv = np.array([r["estimate"] for r in d_iv["parameters"]])
    assert np.allclose(est_iv, estimates["physical-iv"].beta, rtol=1e-9, atol=0.0)  # CSV round trip is %.17g


@pytest.mark.slow
def test_end_to_end_identified_model_beats_nominal_on_scenario_2(p, base, exciting):
    """Truth != nominal: plate halves 25 % heavier, 0.15 kg unknown payload, friction 30 % off, uniform
    rods (the model's point-mass forearm assumption is NOT exact). Identify (physical) from an exciting
    run, then Ex-PDFF II on scenario 2 with the nominal and with the identified parameters."""
    f = p.friction
    cfg = plant.plant_config({"forearm": "uniform-rod", "payload_kg": 0.15, "noise": {"torque_std": 0.1, "seed": 5},
                              "parameters": {"inertia": {"plate_upper_mass_kg": 0.25, "plate_lower_mass_kg": 0.25}},
                              "friction": {"coulomb": (1.3 * f.coulomb_Nm).tolist(),
                                           "viscous": (1.3 * f.viscous_Nms_rad).tolist(),
                                           "stribeck": {"static": (1.3 * f.coulomb_Nm).tolist(),
                                                        "velocity": [0.1] * 4}}})
    log = experiment.run("ex-pdff-2", trajectory=exciting, plant=cfg, model_params=p).log
    est = F.identify(log, p, "physical", base=base)
    p_id = est.as_params(p)
    m_up, _ = p_id.plate_masses_kg
    assert m_up == pytest.approx(p.plate_masses_kg[0] + 0.05 + 0.15, rel=0.05)  # heavier plate + payload found
    nominal = experiment.run("ex-pdff-2", scenario=2, plant=cfg, model_params=p)
    identified = experiment.run("ex-pdff-2", scenario=2, plant=cfg, model_params=p_id)
    assert identified.rmset_cm < nominal.rmset_cm
    assert identified.rmser_deg < nominal.rmser_deg


@pytest.mark.slow
def test_paper_problem_for_report(tmp_path):
    """Item 4 (~45 s): condition numbers, the negative joint-III viscous estimate of eq. (18) on the
    paper's path with a Stribeck-type joint, physical never negative; files written."""
    d = F.paper_problem_for_report(tmp_path)
    assert d["condition_numbers"]["paper path (scenario 1)"] > 5 * d["condition_numbers"]["exciting trajectory"]
    strib = d["plants"]["Stribeck joint III (ASSUMED)"]["cases"]
    c = strib["paper path (scenario 1)"]["eq18_vmin_0.05"]
    assert c["fv"][2] < -3 * c["fv_stderr"][2]
    o = strib["paper path (scenario 1)"]["base_ols"]
    assert o["fv"][2] < -3 * o["fv_stderr"][2]
    for plant_res in d["plants"].values():
        for case in plant_res["cases"].values():
            assert all(v >= -1e-12 for v in case["base_physical"]["fv"])
    truth = d["plants"]["built-in truth"]["cases"]
    for case in truth.values():  # eq. (10) friction: every method gives f_v > 0
        for key in ("eq18_all_samples", "eq18_vmin_0.05", "base_ols"):
            assert all(v > 0 for v in case[key]["fv"])
    assert (tmp_path / "paper_problem.json").exists() and (tmp_path / "paper_problem.png").exists()
    assert "| paper path (scenario 1) |" in d["markdown"]
