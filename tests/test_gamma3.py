"""Gamma^3 = Gamma^2 + rod rotary inertia (veloce_pin.dynamics.rods): premise checked on the URDF and the
closed chain's kinetic energy, equal to the full closed-chain dynamics with uniform rods, equal to Gamma^2
with the rod term off, numpy == CasADi == symbolic Lagrange derivative."""

import numpy as np
import pytest
from conftest import rel_err

from veloce_pin.dynamics import models, rods, symbolic
from veloce_pin.exceptions import ArgumentError
from veloce_pin.reporting.audit import full_inverse_dynamics, random_reachable_states
from veloce_pin.robot import closed_chain as cc
from veloce_pin.robot import kinematics as kin
from veloce_pin.sim.trajectories import reference_trajectory, scenario_params

TOL_FULL = 1e-9
TOL_CASADI = 1e-12


@pytest.fixture(scope="module")
def states(params):
    return random_reachable_states(params, 200, seed=3)


@pytest.fixture(scope="module")
def uniform_robot(params):
    return cc.load_robot(params, forearm="uniform-rod")


def test_urdf_rods_have_no_axial_inertia_and_the_universal_joint_no_inertia(params):
    """The premise of Delta T: axial inertia 0 in both modes, transverse m L^2/12 vs m L^2/4, massless crosses."""
    m, L = params.inertia.forearm_rod_mass_kg, params.geometry.forearm_length_m
    for forearm, div in (("uniform-rod", 12.0), ("point-mass", 4.0)):
        robot = cc.load_robot(params, forearm=forearm)
        model = robot.model
        for i in range(1, 5):
            for r in ("a", "b"):
                u1, u2 = model.getJointId(f"rod_{i}_{r}_u1"), model.getJointId(f"rod_{i}_{r}_u2")
                assert model.inertias[u1].mass == 0.0 and np.all(model.inertias[u1].inertia == 0.0)
                I = model.inertias[u2]
                assert I.mass == pytest.approx(m, rel=1e-15)
                Ic = np.asarray(I.inertia)  # about the centre of mass, rod along z
                assert Ic[2, 2] == 0.0
                assert Ic[0, 0] == pytest.approx(m * L * L / div, rel=1e-14)
                assert Ic[1, 1] == pytest.approx(m * L * L / div, rel=1e-14)


def test_kinetic_energy_difference_is_minus_m_over_12_sum_u_dot_squared(params, states):
    """T_uniform - T_pointmass of the full tree = (1/2) mu sum_i |w_i'|^2 with mu = -2 m / 6 (8 rods)."""
    X, Xd, _ = states
    ru, rp = cc.load_robot(params, forearm="uniform-rod"), cc.load_robot(params, forearm="point-mass")
    wu, wp = cc.make_workspace(ru), cc.make_workspace(rp)
    mu = rods.rod_inertia_coefficient_kg(params)
    assert mu == pytest.approx(-params.inertia.forearm_rod_mass_kg / 3.0, rel=1e-15)
    q_all, qd_all, _, _, _ = kin.joint_motion(params, X, Xd, np.zeros_like(X))
    S = kin._selector(params)
    dE, _ = kin._elbow_derivs(params, q_all)
    wd = np.einsum("ikj,...j->...ik", S, Xd) - dE * qd_all[..., None]
    dT_pred = 0.5 * mu * np.sum(wd * wd, axis=(-1, -2))
    for k in range(40):
        qu = cc.configuration_from_pose(ru, X[k], q_all[k], wu)
        qp = cc.configuration_from_pose(rp, X[k], q_all[k], wp)
        Tu = cc.kinetic_energy_J(ru, wu, qu, cc.velocity_map(ru, wu, qu) @ qd_all[k])
        Tp = cc.kinetic_energy_J(rp, wp, qp, cc.velocity_map(rp, wp, qp) @ qd_all[k])
        assert Tu - Tp == pytest.approx(dT_pred[k], rel=1e-9, abs=1e-15 * Tp)


@pytest.mark.parametrize("scenario", [1, 2])
def test_gamma3_rigid_equals_full_closed_chain_on_the_scenario_trajectory(params, scenario):
    p = scenario_params(params, scenario)
    traj = reference_trajectory(p, scenario)
    robot = cc.load_robot(p, forearm="uniform-rod")
    tf, _ = full_inverse_dynamics(robot, traj.X, traj.Xd, traj.Xdd)
    assert rel_err(rods.gamma3_rigid(p, traj.X, traj.Xd, traj.Xdd), tf) <= TOL_FULL
    # the rod term is what Gamma misses: without it the error is of the order of per cent
    assert rel_err(models.gamma_cartesian(p, traj.X, traj.Xd, traj.Xdd), tf) > 1e-3


def test_gamma3_rigid_equals_full_closed_chain_on_random_states(params, states, uniform_robot):
    X, Xd, Xdd = states
    tf, _ = full_inverse_dynamics(uniform_robot, X, Xd, Xdd)
    assert rel_err(rods.gamma3_rigid(params, X, Xd, Xdd), tf) <= TOL_FULL
    # point-mass rods: the rod term is off and model (6) alone is exact
    robot_pm = cc.load_robot(params, forearm="point-mass")
    tf_pm, _ = full_inverse_dynamics(robot_pm, X[:50], Xd[:50], Xdd[:50])
    assert rel_err(rods.gamma3_rigid(params, X[:50], Xd[:50], Xdd[:50], forearm="point-mass"), tf_pm) <= TOL_FULL


def test_gamma3_equals_closed_chain_with_rotor_armature_plus_drive_terms(params, states):
    """Gamma^3 (consistent J) = closed chain with armature J + B q' + friction (the non-rigid terms of Gamma^2)."""
    X, Xd, Xdd = (a[:60] for a in states)
    robot = cc.load_robot(params, forearm="uniform-rod", rotor_inertia_kgm2=params.actuator.rotor_inertia_kgm2)
    tf, _ = full_inverse_dynamics(robot, X, Xd, Xdd)
    _, qd, _, _, _ = kin.joint_motion(params, X, Xd, Xdd)
    drive = params.actuator.damping_Nms_rad * qd + models.friction_torque(params, qd) + models.ripple_torque(
        params, kin.inverse_kinematics(params, X))
    assert rel_err(rods.gamma3(params, X, Xd, Xdd, "consistent"), tf + drive) <= TOL_FULL


@pytest.mark.parametrize("convention", models.CONVENTIONS)
def test_rod_term_off_is_gamma2_exactly(params, states, convention):
    X, Xd, Xdd = states
    assert np.array_equal(rods.gamma3(params, X, Xd, Xdd, convention, forearm="point-mass"),
                          models.gamma2(params, X, Xd, Xdd, convention))
    assert np.array_equal(rods.gamma3_rigid(params, X, Xd, Xdd, forearm="point-mass"),
                          models.gamma_cartesian(params, X, Xd, Xdd))
    assert np.array_equal(rods.rod_inertia_torque(params, X, Xd, Xdd, forearm="point-mass"), np.zeros_like(X))
    # CasADi: the point-mass gamma3_ff is the gamma2_ff expression
    f3 = rods.gamma3_ff_function(params, convention, forearm="point-mass")
    f2 = symbolic.feedforward_functions(params, convention)["gamma2_ff"]
    assert rel_err(symbolic.evaluate(f3, X, Xd, Xdd)[0], symbolic.evaluate(f2, X, Xd, Xdd)[0]) <= 1e-15
    # Gamma^3 - Gamma^2 is the rod term, and it does not depend on the convention
    d = rods.gamma3(params, X, Xd, Xdd, convention) - models.gamma2(params, X, Xd, Xdd, convention)
    assert np.allclose(d, rods.rod_inertia_torque(params, X, Xd, Xdd), rtol=0, atol=1e-12)


@pytest.mark.parametrize("convention", models.CONVENTIONS)
def test_numpy_equals_casadi(params, states, convention):
    X, Xd, Xdd = states
    ref = rods.gamma3(params, X, Xd, Xdd, convention)
    for form in symbolic.FORMULATIONS:
        assert rel_err(symbolic.evaluate(rods.gamma3_function(params, convention, formulation=form), X, Xd, Xdd)[0],
                       ref) <= TOL_CASADI, form
        tau, reach = symbolic.evaluate(rods.gamma3_ff_function(params, convention, formulation=form), X, Xd, Xdd)
        assert rel_err(tau, ref) <= TOL_CASADI, form
        assert np.all(reach >= 0)


def test_numpy_equals_casadi_with_model_terms(params, states):
    """Torque gain (the ff divides by it), Stribeck and ripple pass through Gamma^2 unchanged."""
    q = params.with_overrides({"model_terms": {"torque_gain": [1.0, 0.9, 1.1, 1.0],
                                               "ripple_amplitude_Nm": [0.1, 0.0, 0.0, 0.2]},
                               "friction": {"stribeck_extra_Nm": [0.2, 0.0, 0.1, 0.0]}})
    X, Xd, Xdd = (a[:50] for a in states)
    ref = rods.gamma3(q, X, Xd, Xdd)
    assert rel_err(symbolic.evaluate(rods.gamma3_function(q), X, Xd, Xdd)[0], ref) <= TOL_CASADI
    cmd = symbolic.evaluate(rods.gamma3_ff_function(q), X, Xd, Xdd)[0]
    assert rel_err(cmd, ref / q.model_terms.torque_gain) <= TOL_CASADI


def test_closed_form_equals_symbolic_lagrange_derivative(params, states):
    X, Xd, Xdd = states
    f = rods.rod_lagrange_function(params)
    assert rel_err(symbolic.evaluate(f, X, Xd, Xdd)[0], rods.rod_inertia_torque(params, X, Xd, Xdd)) <= TOL_CASADI


def test_rod_term_is_zero_at_rest_and_broadcasts(params):
    X = kin.home_pose(params) + np.array([0.02, -0.03, 0.04, 0.2])
    z = np.zeros(4)
    assert np.max(np.abs(rods.rod_inertia_torque(params, X, z, z))) < 1e-15
    Xs, Xds, Xdds = random_reachable_states(params, 5, seed=9)
    one = np.array([rods.gamma3(params, Xs[k], Xds[k], Xdds[k]) for k in range(5)])
    assert np.allclose(one, rods.gamma3(params, Xs, Xds, Xdds), rtol=1e-14, atol=0)


def test_bad_forearm_name_raises_argument_error(params):
    z = np.zeros(4)
    with pytest.raises(ArgumentError, match="forearm"):
        rods.gamma3(params, kin.home_pose(params), z, z, forearm="hollow")
    with pytest.raises(ValueError):
        rods.gamma3_ff_function(params, forearm="hollow")


def test_compare_models_cli_gamma3_uniform_rod_json():
    import json
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-m", "veloce_pin.cli", "compare-models", "--model", "gamma3", "--forearm",
                          "uniform-rod", "--scenario", "2", "--n-random", "20", "--stride", "5", "--json"],
                         capture_output=True, text=True, check=True)
    r = json.loads(out.stdout)
    assert r["max_rel_err"] <= TOL_FULL and r["sets"]["trajectory"]["max_rel_err"] <= TOL_FULL
    assert r["max_abs_tau_full_Nm"] > 0.5 and "gamma3_rigid" in r["settings"]["model"]


def test_compare_models_default_is_still_model_7(params):
    from veloce_pin.reporting.audit import compare_models
    r = compare_models(params, forearm="uniform-rod", scenario=2, n_random=5, trajectory_stride=50)
    assert "model" not in r["settings"] and r["max_rel_err"] > 1e-3
    with pytest.raises(ArgumentError, match="model"):
        compare_models(params, model="gamma4", n_random=0, trajectory_stride=50)


# ---------------------------------------------------------------------------------------------
# generated C: veloce_gamma3_ff (same API, error codes and sanitizer checks as the other functions)
# ---------------------------------------------------------------------------------------------
needs_gcc = pytest.mark.skipif(__import__("shutil").which("gcc") is None, reason="gcc not installed")


@pytest.fixture(scope="module")
def clib(tmp_path_factory):
    from veloce_pin.dynamics import codegen
    return codegen.CLibrary(codegen.compile_shared(codegen.committed_dir(), tmp_path_factory.mktemp("build3")))


@needs_gcc
def test_c_gamma3_ff_equals_python_on_1000_random_inputs(clib, params):
    from veloce_pin.dynamics import codegen
    from veloce_pin.dynamics import regressors as R
    X, Xd, Xdd = R.exciting_samples(params, 1000, seed=2025)
    out = np.empty((len(X), 4))
    for k in range(len(X)):
        rc, out[k] = clib.call("veloce_gamma3_ff", X[k], Xd[k], Xdd[k])
        assert rc == 0, k
    assert rel_err(out, rods.gamma3(params, X, Xd, Xdd, "consistent")) <= TOL_CASADI
    cas = symbolic.evaluate(codegen.casadi_functions(params)["gamma3_ff"], X, Xd, Xdd)[0]
    assert rel_err(out, cas) <= TOL_CASADI
    g2 = np.array([clib.call("veloce_gamma2_ff", X[k], Xd[k], Xdd[k])[1] for k in range(len(X))])
    assert np.max(np.abs(out - g2)) > 1e-3  # N m: the rod term is really in the C


@needs_gcc
def test_c_gamma3_ff_reports_unreachable_and_nonfinite(clib):
    z = np.zeros(4)
    rc, tau = clib.call("veloce_gamma3_ff", np.array([0.0, 0.0, -5.0, 0.0]), z, z)
    assert rc == 1 and np.all(np.isnan(tau))
    rc, _ = clib.call("veloce_gamma3_ff", np.array([np.nan, 0.0, -0.55, 0.0]), z, z)
    assert rc == 1
    rc, _ = clib.call("veloce_gamma3_ff", np.array([0.0, 0.0, -0.55, 0.0]), np.array([np.inf, 0, 0, 0]), z)
    assert rc == 2


STRESS3_C = r"""
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include "veloce_pin.h"
/* usage: stress3 N inputs.bin refs.bin ; inputs: N x (X, Xd, Xdd); refs: N x gamma3 */
int main(int argc, char **argv) {
  int n, k, i, bad = 0;
  double *in, *ref, err = 0.0, tau[4];
  FILE *f;
  if (argc != 4) return 2;
  n = atoi(argv[1]);
  in = malloc(sizeof(double) * 12 * (size_t)n); ref = malloc(sizeof(double) * 4 * (size_t)n);
  if (!in || !ref) return 3;
  f = fopen(argv[2], "rb");
  if (!f || fread(in, sizeof(double), 12 * (size_t)n, f) != 12 * (size_t)n) return 4;
  fclose(f);
  f = fopen(argv[3], "rb");
  if (!f || fread(ref, sizeof(double), 4 * (size_t)n, f) != 4 * (size_t)n) return 5;
  fclose(f);
  for (k = 0; k < n; ++k) {
    const double *X = in + 12 * k;
    double e = 0.0, m = 0.0;
    bad |= veloce_gamma3_ff(X, X + 4, X + 8, tau);
    for (i = 0; i < 4; ++i) {
      if (fabs(tau[i] - ref[4 * k + i]) > e) e = fabs(tau[i] - ref[4 * k + i]);
      if (fabs(ref[4 * k + i]) > m) m = fabs(ref[4 * k + i]);
    }
    if (e / m > err) err = e / m;
  }
  {
    const double far[4] = {0.0, 0.0, -5.0, 0.0};
    if (veloce_gamma3_ff(far, in + 4, in + 8, tau) != VELOCE_ERR_UNREACHABLE) bad |= 8;
  }
  printf("%d %.3e\n", bad, err);
  free(in); free(ref);
  return bad;
}
"""


@needs_gcc
def test_c_gamma3_ff_under_address_and_undefined_sanitizers(tmp_path, params):
    import subprocess
    n = 20_000
    from veloce_pin.dynamics import codegen
    from veloce_pin.dynamics import regressors as R
    X, Xd, Xdd = R.exciting_samples(params, n, seed=78)
    np.ascontiguousarray(np.hstack([X, Xd, Xdd])).tofile(tmp_path / "in.bin")
    np.ascontiguousarray(rods.gamma3(params, X, Xd, Xdd)).tofile(tmp_path / "ref.bin")
    (tmp_path / "stress3.c").write_text(STRESS3_C)
    exe = codegen.compile_program(codegen.committed_dir(), tmp_path / "stress3.c", tmp_path / "stress3",
                                  extra_flags=("-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
                                               "-fno-omit-frame-pointer"))
    r = subprocess.run([str(exe), str(n), str(tmp_path / "in.bin"), str(tmp_path / "ref.bin")],
                       capture_output=True, text=True, timeout=600,
                       env={"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0", "UBSAN_OPTIONS": "print_stacktrace=1",
                            "PATH": "/usr/bin:/bin"})
    assert r.returncode == 0, r.stdout + r.stderr
    assert "runtime error" not in r.stderr and "AddressSanitizer" not in r.stderr, r.stderr
    bad, err = r.stdout.split()
    assert bad == "0" and float(err) <= TOL_CASADI, r.stdout


@needs_gcc
def test_c_bench_times_gamma3_ff(tmp_path):
    from veloce_pin.dynamics import bench, codegen
    res = bench.run_c_bench(codegen.committed_dir(), tmp_path, repeats=3, samples=64)
    assert res["c_gamma3_ff_ns"] > 0 and res["c_gamma2_ff_ns"] > 0
    fake = {k: 1.0 for k in ("python_casadi_us", "numpy_us", "pinocchio_full_id_us",
                             "ratio_python_casadi_over_c_gamma2_ff", "ratio_numpy_over_c_gamma2_ff",
                             "ratio_full_id_over_c_gamma2_ff",
                             "ratio_full_id_over_c_gamma3_ff")}
    machine = {"cpu_model": "x", "cpu_count": 1, "platform": "p", "gcc": "g", "cflags": "f"}
    text = bench.format_text({**fake, **res, "c_samples": 64, "c_repeats": 3, "n_instructions": {}, "targets_met": {},
                              "machine": machine})
    assert "gamma3_ff" in text


# ---------------------------------------------------------------------------------------------
# Ex-PDFF with Gamma^3 (model order 3)
# ---------------------------------------------------------------------------------------------
def test_feedforward_table_model_order_3_feeds_gamma3(params):
    from veloce_pin.sim.control import feedforward_table
    p = scenario_params(params, 2).with_overrides({"model_terms": {"torque_gain": [1.0, 0.95, 1.0, 1.05]}})
    traj = reference_trajectory(p, 2)
    for ctrl, model in (("pdff", "gamma"), ("ex-pdff-1", "gamma1"), ("ex-pdff-2", "gamma2")):
        ff2 = feedforward_table(p, ctrl, traj)
        assert np.array_equal(ff2, models.feedforward(p, model, traj.X, traj.Xd, traj.Xdd))  # default unchanged
        ff3 = feedforward_table(p, ctrl, traj, model_order=3)
        rod = rods.rod_inertia_torque(p, traj.X, traj.Xd, traj.Xdd) / p.model_terms.torque_gain
        assert np.allclose(ff3 - ff2, rod, rtol=0, atol=1e-14)
    assert rel_err(feedforward_table(p, "ex-pdff-2", traj, "as-published", model_order=3),
                   rods.gamma3(p, traj.X, traj.Xd, traj.Xdd, "as-published") / p.model_terms.torque_gain) <= 1e-14
    assert np.array_equal(feedforward_table(p, "pd", traj, model_order=3), np.zeros((len(traj.t_s), 4)))
    with pytest.raises(ArgumentError, match="model order"):
        feedforward_table(p, "ex-pdff-2", traj, model_order=4)


def test_simulate_cli_model_order_3(tmp_path):
    import json
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "veloce_pin.cli", "simulate", "--scenario", "2", "--controller",
                        "ex-pdff-2", "--model-order", "3", "--json"], capture_output=True, text=True, check=True)
    res = json.loads(r.stdout)
    assert res["settings"]["model_order"] == 3 and 0 < res["rmset_cm"] < 0.05


# ---------------------------------------------------------------------------------------------
# regressor of Gamma^3 (rod parameter mu)
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("convention", models.CONVENTIONS)
def test_regressor3_times_theta3_is_gamma3(params, convention):
    from veloce_pin.dynamics import regressors as R
    X, Xd, Xdd = R.exciting_samples(params, 300, seed=5)
    Y3, _ = symbolic.evaluate(rods.regressor3_function(params), X, Xd, Xdd)
    assert Y3.shape == (300, 4, rods.N_THETA3) and rods.THETA3_NAMES[-1] == "mu_rod"
    for forearm in rods.FOREARM_MODES:
        th = rods.theta3_from_params(params, convention, forearm)
        assert rel_err(Y3 @ th, rods.gamma3(params, X, Xd, Xdd, convention, forearm)) <= TOL_CASADI
    Y2, _ = symbolic.evaluate(R.regressor_function(params), X, Xd, Xdd)
    assert rel_err(Y3[..., :R.N_THETA], Y2) <= 1e-15


def test_rod_parameter_is_identifiable_and_recovered_from_gamma3_torques(params):
    """mu_rod adds one base parameter (its column is outside the span of Gamma^2's) and least squares
    on Gamma^3 torques over the base columns returns it."""
    from veloce_pin.dynamics import regressors as R
    X, Xd, Xdd = R.exciting_samples(params, 400, seed=0)
    Y3, _ = symbolic.evaluate(rods.regressor3_function(params), X, Xd, Xdd)
    W = Y3.reshape(-1, rods.N_THETA3)
    base = R.base_parameters(params)
    Wb = np.column_stack([W[:, list(base.independent)], W[:, -1]])
    sv = np.linalg.svd(Wb / np.linalg.norm(Wb, axis=0), compute_uv=False)
    assert sv[-1] > 1e-6 * sv[0]  # rank base.rank + 1
    tau = rods.gamma3(params, X, Xd, Xdd).reshape(-1)
    sol, *_ = np.linalg.lstsq(Wb, tau, rcond=None)
    mu = rods.rod_inertia_coefficient_kg(params)
    assert sol[-1] == pytest.approx(mu, rel=1e-8)
    assert np.allclose(sol[:-1], base.beta(R.theta_from_params(params)), rtol=1e-7, atol=1e-10)
