"""Reduced forward dynamics (veloce_pin.dynamics.reduced): equal to the closed chain's constrained forward
dynamics with the same armature and drive losses, numpy == CasADi == generated C, the compiled-step cache and
the fallback without a C compiler."""

import os
import shutil

import casadi as ca
import numpy as np
import pytest
from conftest import rel_err

from veloce_pin.dynamics import reduced, rods
from veloce_pin.exceptions import ArgumentError, SimulationError
from veloce_pin.robot import closed_chain as cc
from veloce_pin.robot import kinematics as kin
from veloce_pin.sim import plant as P
from veloce_pin.sim.reduced import drive_terms_from_plant, reduced_model_from_plant

TOL_CLOSED_CHAIN = 1e-9
TOL_TWIN = 1e-12
DT_S = 1e-3
HAS_CC = shutil.which(os.environ.get("CC", "gcc")) is not None

#: a plant far from the defaults: payload, per-joint rotor inertia / damping, Stribeck, offsets, ripple
PLANT = {"payload_kg": 0.3,
         "friction": {"coulomb": [0.3, 0.5, 0.4, 0.2], "viscous": [0.1, 0.05, 0.2, 0.08],
                      "offset": [0.01, -0.02, 0.03, 0.0],
                      "stribeck": {"static": [0.5, 0.6, 0.6, 0.3], "velocity": [0.2, 0.1, 0.3, 0.15]}},
         "actuator": {"rotor_inertia": [0.004, 0.0045, 0.0038, 0.005], "damping": [0.01, 0.02, 0.015, 0.005]},
         "ripple": {"amplitude": [0.05, 0.02, 0.03, 0.04], "period": [0.12, 0.13, 0.2, 0.1]}}


@pytest.fixture(scope="module", params=["uniform-rod", "point-mass"])
def cfg(request):
    return P.plant_config({**PLANT, "forearm": request.param}, source="test plant")


@pytest.fixture(scope="module")
def lib_dir(tmp_path_factory):
    """One library cache for the tests that need a compiled step (the cache test has its own, empty one)."""
    return tmp_path_factory.mktemp("reduced_libs")


@pytest.fixture(scope="module")
def model(cfg):
    return reduced_model_from_plant(cfg)


@pytest.fixture(scope="module")
def states(cfg):
    """200 random reachable states (X, X') and random applied torques tau [N m]."""
    X, Xd, _ = kin.random_reachable_states(cfg.params, 200, seed=11)
    tau = np.random.default_rng(5).normal(0.0, 10.0, (200, 4))
    return X, Xd, tau


def test_disturbance_is_the_plants(cfg, model, states):
    X, Xd, _ = states
    q, qd, _, _, _ = kin.joint_motion(cfg.params, X, Xd, np.zeros_like(X))
    qd = qd + np.linspace(-0.05, 0.05, len(qd))[:, None]  # also inside the tanh smoothing band
    assert np.array_equal(reduced.disturbance_torque(model.drive, q, qd), P.joint_disturbance_torque(cfg, q, qd))


@pytest.mark.parametrize("smoothing", [None, 0.0])
def test_casadi_disturbance_equals_the_friction_law(cfg, model, states, smoothing):
    drive = model.drive
    if smoothing is not None:  # the exact sign as well
        drive = reduced.DriveTerms(**{**drive.__dict__, "smoothing_rad_s": smoothing})
    X, Xd, _ = states
    Xs, Xds = ca.SX.sym("X", 4), ca.SX.sym("Xd", 4)
    from veloce_pin.dynamics.symbolic import kinematic_expressions
    kin_x = kinematic_expressions(cfg.params, Xs, Xds, ca.SX.zeros(4), formulation="algebraic", with_q=False)
    f = ca.Function("D", [Xs, Xds], [ca.vertcat(*reduced.disturbance_expression(drive, kin_x))])
    got = np.asarray(f.map(len(X))(X.T, Xd.T)).T
    q, qd, _, _, _ = kin.joint_motion(cfg.params, X, Xd, np.zeros_like(X))
    assert rel_err(got, reduced.disturbance_torque(drive, q, qd)) <= TOL_TWIN


def test_mass_and_bias_is_gamma3_rigid_plus_rotor_inertia(cfg, model, states):
    X, Xd, _ = states
    Xdd = np.random.default_rng(2).normal(0.0, 10.0, X.shape)
    A, b, q, qd = reduced.mass_and_bias(model, X, Xd)
    _, _, qdd, _, _ = kin.joint_motion(cfg.params, X, Xd, Xdd)
    want = rods.gamma3_rigid(cfg.params, X, Xd, Xdd, cfg.forearm) + cfg.rotor_inertia_kgm2 * qdd
    assert rel_err(np.einsum("nij,nj->ni", A, Xdd) + b, want) <= TOL_TWIN


def test_reduced_equals_closed_chain_forward_dynamics(cfg, model, states):
    """X'' and q'' of (R2) against pin.constraintDynamics of the 28-coordinate tree (same rods, armature, losses)."""
    X, Xd, tau = states
    p = cfg.params
    Xdd = reduced.forward_dynamics(model, X, Xd, tau)
    q, qd, qdd, J, Jd = kin.joint_motion(p, X, Xd, Xdd)
    robot = cc.load_robot(p, forearm=cfg.forearm)
    robot.model.armature[robot.actuated_v] = cfg.rotor_inertia_kgm2  # this test's own robot instance
    ws = cc.make_workspace(robot)
    qdd_cc = np.empty_like(qdd)
    for k in range(len(X)):
        qf = cc.configuration_from_pose(robot, X[k], q[k], ws)
        qdd_cc[k] = cc.forward_dynamics(robot, ws, qf, qd[k], tau[k] - P.joint_disturbance_torque(cfg, q[k], qd[k]))
    Xdd_cc = np.linalg.solve(J, (qdd_cc - np.einsum("nij,nj->ni", Jd, Xd))[..., None])[..., 0]
    assert rel_err(qdd, qdd_cc) <= TOL_CLOSED_CHAIN
    assert rel_err(Xdd, Xdd_cc) <= TOL_CLOSED_CHAIN
    if cfg.forearm == "uniform-rod":  # the rods' rotary inertia matters: without it the error is large
        m_pm = reduced.reduced_model(p, "point-mass", model.drive)
        assert rel_err(reduced.forward_dynamics(m_pm, X, Xd, tau), Xdd_cc) > 1e-4


@pytest.mark.parametrize("formulation", ["algebraic", "trig"])
def test_casadi_state_derivative_equals_numpy(model, states, formulation):
    X, Xd, tau = states
    f = reduced.state_function(model, formulation=formulation)
    x = np.hstack([X, Xd])
    got = np.asarray(f.map(len(x))(x.T, tau.T)).T
    want = np.array([reduced.state_derivative(model, x[k], tau[k]) for k in range(len(x))])
    assert rel_err(got, want) <= TOL_TWIN


def _reference_steps(model, states, n, substeps):
    X, Xd, tau = states
    x = np.hstack([X, Xd])[:n]
    return x, tau[:n], np.array([reduced.rk4_step(model, x[k], tau[k], DT_S, substeps) for k in range(n)])


@pytest.mark.slow
@pytest.mark.skipif(not HAS_CC, reason="no C compiler")
def test_compiled_step_equals_reference_step(cfg, model, states, lib_dir):
    x, tau, want = _reference_steps(model, states, 40, cfg.substeps)
    step = reduced.compiled_step(model, cfg.substeps, backend="c", folder=lib_dir)
    assert step.backend == "c" and step.library.parent.parent == lib_dir
    fun = reduced.step_function(model, cfg.substeps)
    got, joint = np.empty_like(want), np.empty_like(want)
    for k in range(len(x)):
        xn, jn = step(x[k], tau[k], DT_S)
        got[k], joint[k] = xn, jn
        xc, _ = fun(x[k], tau[k], DT_S)
        assert rel_err(xn[None], np.asarray(xc).T) <= TOL_TWIN
    assert rel_err(got, want) <= TOL_TWIN
    q, qd, _, _, _ = kin.joint_motion(cfg.params, want[:, :4], want[:, 4:], np.zeros((len(x), 4)))
    assert rel_err(joint, np.hstack([q, qd])) <= TOL_TWIN
    # the step moves the state: the comparison is not trivially x == x
    assert np.max(np.abs(want[:, 4:] - x[:, 4:])) > 1e-3


@pytest.mark.slow
@pytest.mark.skipif(not HAS_CC, reason="no C compiler")
def test_compiled_library_is_cached_by_source_hash(cfg, model, tmp_path):
    a = reduced.compiled_step(model, cfg.substeps, backend="c", folder=tmp_path)
    stamp = a.library.stat().st_mtime_ns
    b = reduced.compiled_step(model, cfg.substeps, backend="c", folder=tmp_path)
    assert b.library == a.library and b.library.stat().st_mtime_ns == stamp
    c = reduced.compiled_step(model, cfg.substeps + 1, backend="c", folder=tmp_path)
    assert c.library != a.library
    assert sorted(d.name for d in tmp_path.iterdir()) == sorted({a.library.parent.name, c.library.parent.name})


def test_fallback_without_a_c_compiler(cfg, model, states, monkeypatch, tmp_path):
    monkeypatch.setenv("CC", "no-such-compiler-veloce")
    with pytest.warns(RuntimeWarning, match="CasADi Function") as rec:
        step = reduced.compiled_step(model, cfg.substeps, folder=tmp_path)
    assert len(rec) == 1 and "\n" not in str(rec[0].message)
    assert step.backend == "casadi" and not any(tmp_path.iterdir())
    x, tau, want = _reference_steps(model, states, 5, cfg.substeps)
    got = np.array([step(x[k], tau[k], DT_S)[0] for k in range(len(x))])
    assert rel_err(got, want) <= TOL_TWIN


@pytest.mark.parametrize("backend", ["casadi", "c"])
def test_step_from_an_unreachable_pose_raises(model, backend, lib_dir):
    if backend == "c" and not HAS_CC:
        pytest.skip("no C compiler")
    step = reduced.compiled_step(model, 2, backend=backend, folder=lib_dir)
    with pytest.raises(SimulationError, match="non-finite"):
        step(np.array([0.0, 0.0, -5.0, 0.0, 0, 0, 0, 0]), np.zeros(4), DT_S)


def test_bad_arguments(cfg, model):
    with pytest.raises(ArgumentError, match="rotor_inertia_kgm2"):
        reduced.DriveTerms(**{**drive_terms_from_plant(cfg).__dict__, "rotor_inertia_kgm2": [0.1, 0.2]})
    with pytest.raises(ArgumentError, match="forearm"):
        reduced.reduced_model(cfg.params, "rope", model.drive)
    with pytest.raises(ArgumentError, match="backend"):
        reduced.compiled_step(model, 2, backend="fortran")
    with pytest.raises(ArgumentError, match="substeps"):
        reduced.rk4_step(model, np.zeros(8), np.zeros(4), DT_S, 0)


def test_benchmark_step_reports_a_time_per_period(model, cfg):
    """The benchmark runs (no speed assertion here: speed is measured by reduced.benchmark_step, not tested)."""
    step = reduced.compiled_step(model, cfg.substeps, backend="casadi")
    X0 = kin.home_pose(cfg.params)
    _, b, q, qd = reduced.mass_and_bias(model, X0, np.zeros(4))
    out = reduced.benchmark_step(step, np.r_[X0, np.zeros(4)], b + reduced.disturbance_torque(model.drive, q, qd),
                                 DT_S, n_periods=20, repeats=1)
    assert out["backend"] == "casadi" and out["us_per_period"] > 0


@pytest.mark.slow
@pytest.mark.skipif(not HAS_CC, reason="no C compiler")
def test_parametric_step_serves_every_drive_with_one_library(cfg, model, states, lib_dir):
    """The drive is a runtime input of the compiled step: two drives of the same rigid body share one library,
    and each equals its own numpy reference step (and the step with the drive baked in)."""
    other = reduced.DriveTerms(**{**model.drive.__dict__, "coulomb_Nm": model.drive.coulomb_Nm * 1.7,
                                  "rotor_inertia_kgm2": model.drive.rotor_inertia_kgm2 * 0.6,
                                  "first_moment_gravity_Nm": np.array([0.05, -0.02, 0.0, 0.03])})
    m2 = reduced.reduced_model(model.params, model.forearm, other)
    a = reduced.compiled_step(model, cfg.substeps, backend="c", folder=lib_dir, parametric=True)
    b = reduced.compiled_step(m2, cfg.substeps, backend="c", folder=lib_dir, parametric=True)
    baked = reduced.compiled_step(m2, cfg.substeps, backend="c", folder=lib_dir, parametric=False)
    assert a.parametric and b.parametric and not baked.parametric
    assert a.library == b.library and baked.library != a.library
    for mm, step in ((model, a), (m2, b)):
        x, tau, want = _reference_steps(mm, states, 20, cfg.substeps)
        got = np.array([step(x[k], tau[k], DT_S)[0].copy() for k in range(len(x))])
        assert rel_err(got, want) <= TOL_TWIN
    got_baked = np.array([baked(x[k], tau[k], DT_S)[0].copy() for k in range(len(x))])
    assert rel_err(got_baked, want) <= TOL_TWIN


def test_first_moment_term_equals_the_closed_chain_extra_torque(cfg, states):
    """The reduced engine's compiled first-moment term G_e cos(q) is the closed-chain plant's extra_torque
    (first_moment_torque): same accelerations to TOL_CLOSED_CHAIN."""
    X, Xd, tau = (a[:30] for a in states)
    extra = np.array([0.012, -0.008, 0.02, 0.005])  # kg m
    m = reduced_model_from_plant(cfg, first_moment_extra_kgm=extra)
    assert np.array_equal(m.drive.first_moment_gravity_Nm, extra * cfg.params.inertia.gravity_m_s2)
    Xdd = reduced.forward_dynamics(m, X, Xd, tau)
    q, qd, qdd, _, _ = kin.joint_motion(cfg.params, X, Xd, Xdd)
    plant = P.Plant(cfg, extra_torque=P.first_moment_torque(extra, cfg.params.inertia.gravity_m_s2))
    qdd_cc = np.empty_like(qdd)
    for k in range(len(X)):
        qf = cc.configuration_from_pose(plant.robot, X[k], q[k], plant.ws)
        vf = np.zeros(plant.robot.model.nv)
        vf[plant.robot.actuated_v] = qd[k]
        _, vf, _ = plant._project(qf, vf)  # the passive velocities of the closure, v = G v_a
        qdd_cc[k] = plant.acceleration(qf, vf, tau[k])[plant.robot.actuated_v]
    assert rel_err(qdd, qdd_cc) <= TOL_CLOSED_CHAIN
    m0 = reduced_model_from_plant(cfg)
    assert rel_err(reduced.forward_dynamics(m0, X, Xd, tau), Xdd) > 1e-6  # the term matters


def test_engines_share_the_command_path_and_sensors(cfg):
    """Both engines: the same DriveInterface (saturation flag, gain, noise draw per period, quantised encoder),
    the same interface, and the same first steps from rest (same torque sequence) to rounding."""
    from veloce_pin.sim.reduced import ReducedPlant, make_plant

    noisy = P.plant_config({**PLANT, "forearm": cfg.forearm, "noise": {"torque_std": 0.05, "seed": 4}}, source="n")
    a, b = make_plant(noisy, "reduced"), make_plant(noisy, "closed-chain")
    assert isinstance(a, ReducedPlant) and isinstance(b, P.Plant)
    assert (a.engine, b.engine) == ("reduced", "closed-chain")
    X0 = kin.home_pose(noisy.params)
    sa, sb = a.initial_state(X0), b.initial_state(X0)
    assert np.array_equal(a.measure(sa), b.measure(sb))
    tau = np.array([3.0, -2.0, 200.0, 1.0])  # joint 3 saturates
    for k in range(5):
        sa, ta, sat_a = a.step(sa, tau, DT_S)
        sb, tb, sat_b = b.step(sb, tau, DT_S)
        assert np.array_equal(ta, tb) and sat_a and sat_b
        assert rel_err(a.joint_positions(sa)[None], b.joint_positions(sb)[None]) <= 1e-9
        assert rel_err(a.platform_pose(sa)[None], b.platform_pose(sb)[None]) <= 1e-9
    assert a.max_drift_m == 0.0 and a.max_closure_gap_m == 0.0
    with pytest.raises(ArgumentError, match="engine"):
        make_plant(noisy, "lagrange")
    with pytest.raises(ArgumentError, match="extra_torque"):
        make_plant(noisy, "reduced", extra_torque=lambda q, v: 0 * q)


@pytest.mark.parametrize("engine", ["reduced", "closed-chain"])
def test_simulate_engine_option_reports_engine_and_real_time_factor(engine, capsys):
    """``simulate --engine``: the result JSON names the engine and has sim_s, wall_s, real_time_factor; the
    log's settings say which engine simulated it (no speed assertion: speed is benchmarked, not tested)."""
    import json

    from veloce_pin.cli import main
    from veloce_pin.sim import experiment
    from veloce_pin.sim.trajectories import point_to_point

    traj = point_to_point(np.array([[0.0, 0.0, -0.55, 0.0], [0.02, 0.0, -0.55, 0.0]]), 0.05, DT_S)
    r = experiment.run("pd", trajectory=traj, engine=engine)
    assert r.settings["engine"] == engine and r.summary()["engine"] == engine
    if engine == "reduced":
        assert main(["simulate", "--scenario", "1", "--controller", "pd", "--engine", engine, "--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        assert out["engine"] == engine and out["sim_s"] == pytest.approx(6.0)
        assert out["real_time_factor"] == pytest.approx(out["sim_s"] / out["wall_s"])
    with pytest.raises(ArgumentError, match="engine"):
        experiment.run("pd", trajectory=traj, engine="lagrange")
