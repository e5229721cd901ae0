"""Closed-chain dynamics: mobility 4, assembly, velocity/acceleration maps, FD(ID) round trip, energy."""

import numpy as np
import pinocchio as pin
import pytest

from veloce_pin.dynamics import models
from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.reporting.audit import random_reachable_states
from veloce_pin.robot import closed_chain as cc
from veloce_pin.robot import kinematics as kin


@pytest.fixture(scope="module")
def robots(params):
    return {fm: cc.load_robot(params, forearm=fm) for fm in ("point-mass", "uniform-rod")}


@pytest.fixture(scope="module")
def states(params):
    return random_reachable_states(params, 20, seed=3)


def test_mobility_four_from_closure_jacobian_rank(robots, states):
    r = robots["uniform-rod"]
    ws = cc.make_workspace(r)
    for X in states[0][:10]:
        q = cc.configuration_from_pose(r, X, ws=ws)
        J = cc.closure_jacobian(r, ws, q)
        assert J.shape == (24, 28)
        s = np.linalg.svd(J, compute_uv=False)
        rank = int(np.sum(s > 1e-9 * s[0]))
        assert rank == 24 and r.nv - rank == 4
        # the actuated coordinates parametrise the null space: J_p is invertible
        assert np.linalg.matrix_rank(J[:, r.passive_v], tol=1e-9 * s[0]) == 24


def test_closure_jacobian_matches_finite_differences(robots, states):
    r = robots["point-mass"]
    ws = cc.make_workspace(r)
    q = cc.configuration_from_pose(r, states[0][0], ws=ws)
    q = q + 0.01 * np.random.default_rng(0).normal(size=28)  # off the closed chain is fine for J
    J = cc.closure_jacobian(r, ws, q)

    def gap(qq):
        P, _ = cc._frames_and_jacobian(r, ws, qq, False)
        return (P[:8] - P[8:]).ravel()
    h = 1e-6
    Jn = np.array([(gap(q + h * e) - gap(q - h * e)) / (2 * h) for e in np.eye(28)]).T
    assert np.max(np.abs(J - Jn)) < 1e-8


def test_assembly_closes_loops_and_reproduces_pose(robots, params, states):
    r = robots["point-mass"]
    ws = cc.make_workspace(r)
    for X in states[0]:
        q_a = kin.inverse_kinematics(params, X)
        q, Xa = cc.assemble(r, ws, q_a, X_guess=X + [0.01, -0.01, 0.01, 0.05])
        assert cc.closure_gap_m(r, ws, q) <= 1e-10
        assert np.max(np.abs(Xa - X)) < 1e-11
        assert np.max(np.abs(cc.platform_pose(r, ws, q) - X)) < 1e-11
        assert np.array_equal(q[r.actuated_v], q_a)
        # screw relation: the lower half sits k alpha above its alpha = 0 height, both halves level
        data = ws.data
        pin.framesForwardKinematics(r.model, data, q)
        up = data.oMf[r.model.getFrameId("plate_upper", pin.BODY)]
        lo = data.oMf[r.model.getFrameId("plate_lower", pin.BODY)]
        k = params.screw_k_m_rad
        assert lo.translation[2] - up.translation[2] == pytest.approx(-params.geometry.plate_half_offset_m + k * X[3],
                                                                      abs=1e-12)
        assert np.allclose(up.rotation, np.eye(3), atol=1e-12) and np.allclose(lo.rotation, np.eye(3), atol=1e-12)


def test_newton_polish_from_perturbed_configuration(robots, states):
    r = robots["point-mass"]
    ws = cc.make_workspace(r)
    q0 = cc.configuration_from_pose(r, states[0][1], ws=ws)
    q = q0.copy()
    q[r.passive_v] += 1e-4 * np.random.default_rng(1).normal(size=24)
    q, gap = cc._newton_passive(r, ws, q, 1e-12)
    assert gap <= 1e-12 and np.max(np.abs(q - q0)) < 1e-9


def test_velocity_map_and_drift(robots, params, states):
    r = robots["uniform-rod"]
    ws = cc.make_workspace(r)
    X, Xd, Xdd = (a[2] for a in states)
    q_a, qd, qdd, _, _ = kin.joint_motion(params, X, Xd, Xdd)
    q = cc.configuration_from_pose(r, X, q_a, ws)
    G = cc.velocity_map(r, ws, q)
    assert np.max(np.abs(cc.closure_jacobian(r, ws, q) @ G)) < 1e-12
    v, a = cc.full_motion(r, ws, q, qd, qdd)
    # second-order Taylor path q(t) = q + v t + a t^2 / 2 keeps the loops closed to O(t^3)
    for h in (1e-3, 5e-4):
        gaps = [cc.closure_gap_m(r, ws, pin.integrate(r.model, q, v * t + 0.5 * a * t * t)) for t in (h, -h)]
        assert max(gaps) < 5 * np.max(np.abs(v)) ** 3 * h ** 3 + 1e-13
    # the plate moves as X' says (upper-half frame velocity)
    pin.forwardKinematics(r.model, ws.data, q, v)
    vp = pin.getFrameVelocity(r.model, ws.data, r.plate_frame_id, pin.LOCAL_WORLD_ALIGNED)
    assert np.allclose(vp.linear, Xd[:3], atol=1e-12) and np.allclose(vp.angular, 0, atol=1e-12)
    assert v[r.tool_v] == pytest.approx(Xd[3], abs=1e-12)


@pytest.mark.parametrize("forearm", ["point-mass", "uniform-rod"])
@pytest.mark.parametrize("rotor", [0.0, 0.0041])
def test_forward_dynamics_of_inverse_dynamics_torques(params, states, forearm, rotor):
    r = cc.load_robot(params, forearm=forearm, rotor_inertia_kgm2=rotor)
    ws = cc.make_workspace(r)
    worst = {"constraint": 0.0, "reduced": 0.0}
    for X, Xd, Xdd in zip(*states):
        q_a, qd, qdd, _, _ = kin.joint_motion(params, X, Xd, Xdd)
        q, _ = cc.assemble(r, ws, q_a, X)
        tau = cc.inverse_dynamics(r, ws, q, qd, qdd)
        for m in worst:
            worst[m] = max(worst[m], float(np.max(np.abs(cc.forward_dynamics(r, ws, q, qd, tau, method=m) - qdd))))
    assert worst["constraint"] <= 1e-9, worst
    assert worst["reduced"] <= 1e-9, worst


def test_armature_is_the_rotor_term_of_eq8(params, states):
    """With rotor armature J the full ID adds exactly J q'' (eq. (8)); pin 4.1 rnea includes armature."""
    r0 = cc.load_robot(params, "uniform-rod")
    rJ = cc.load_robot(params, "uniform-rod", rotor_inertia_kgm2=0.0041)
    w0, wJ = cc.make_workspace(r0), cc.make_workspace(rJ)
    X, Xd, Xdd = (a[4] for a in states)
    q_a, qd, qdd, _, _ = kin.joint_motion(params, X, Xd, Xdd)
    q = cc.configuration_from_pose(r0, X, q_a, w0)
    d = cc.inverse_dynamics(rJ, wJ, q, qd, qdd) - cc.inverse_dynamics(r0, w0, q, qd, qdd)
    assert np.allclose(d, 0.0041 * qdd, rtol=1e-12, atol=1e-13)


def test_inverse_dynamics_cartesian_equals_model7_point_mass(robots, params, states):
    r = robots["point-mass"]
    ws = cc.make_workspace(r)
    X, Xd, Xdd = (a[5] for a in states)
    tau = cc.inverse_dynamics_cartesian(r, ws, X, Xd, Xdd)
    g7 = models.gamma(params, X, Xd, Xdd)
    assert np.max(np.abs(tau - g7)) <= 1e-8 * np.max(np.abs(g7))


def test_power_balance_along_trajectory(params):
    """tau_a . v_a = dE/dt (kinetic + potential of the tree) along scenario 2, central differences."""
    from veloce_pin.sim.trajectories import reference_trajectory
    traj = reference_trajectory(params, 2, dt_s=1e-4)
    r = cc.load_robot(params, "uniform-rod", rotor_inertia_kgm2=0.0041)
    ws = cc.make_workspace(r)
    idx = np.arange(200, len(traj.t_s) - 1, 500)
    dt = traj.t_s[1] - traj.t_s[0]

    def energy(k):
        q_a, qd, _, _, _ = kin.joint_motion(params, traj.X[k], traj.Xd[k], traj.Xdd[k])
        q = cc.configuration_from_pose(r, traj.X[k], q_a, ws)
        v, _ = cc.full_motion(r, ws, q, qd, np.zeros(4))
        return cc.kinetic_energy_J(r, ws, q, v) + cc.potential_energy_J(r, ws, q)
    worst, scale = 0.0, 0.0
    for k in idx:
        q_a, qd, qdd, _, _ = kin.joint_motion(params, traj.X[k], traj.Xd[k], traj.Xdd[k])
        q = cc.configuration_from_pose(r, traj.X[k], q_a, ws)
        power = float(cc.inverse_dynamics(r, ws, q, qd, qdd) @ qd)
        dEdt = (energy(k + 1) - energy(k - 1)) / (2 * dt)
        worst, scale = max(worst, abs(power - dEdt)), max(scale, abs(power))
    assert scale > 0.1  # W: the test moves the robot
    assert worst < 1e-4 * scale


def test_bad_input_is_named(robots, params):
    r = robots["point-mass"]
    ws = cc.make_workspace(r)
    q = cc.configuration_from_pose(r, kin.home_pose(params), ws=ws)
    with pytest.raises(ValueError, match="v_a"):
        cc.inverse_dynamics(r, ws, q, np.array([0, np.nan, 0, 0]), np.zeros(4))
    with pytest.raises(ValueError, match="tau_a"):
        cc.forward_dynamics(r, ws, q, np.zeros(4), np.zeros(3))
    with pytest.raises(ValueError, match="method"):
        cc.forward_dynamics(r, ws, q, np.zeros(4), np.zeros(4), method="magic")
    with pytest.raises(ValueError, match="forearm"):
        cc.load_robot(params, forearm="rubber")
    with pytest.raises(ArgumentError, match="rotor_inertia_kgm2"):
        cc.load_robot(params, rotor_inertia_kgm2=[0.004, 0.004])
    with pytest.raises(ArgumentError, match="rotor_inertia_kgm2"):
        cc.load_robot(params, rotor_inertia_kgm2=-1.0)
    with pytest.raises(DataError, match="v_a"):
        cc.inverse_dynamics(r, ws, q, np.array([0, np.nan, 0, 0]), np.zeros(4))
    with pytest.raises(ArgumentError, match="method"):
        cc.forward_dynamics(r, ws, q, np.zeros(4), np.zeros(4), method="magic")
    J = (0.004, 0.005, 0.006, 0.007)
    rJ = cc.load_robot(params, rotor_inertia_kgm2=J)
    np.testing.assert_array_equal(rJ.model.armature[rJ.actuated_v], J)
    assert rJ.rotor_inertia_kgm2 == J
