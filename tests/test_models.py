import numpy as np
import pytest
from conftest import random_states

from veloce_pin.dynamics import models as M
from veloce_pin.robot import kinematics as K
from veloce_pin.sim.trajectories import reference_trajectory, scenario_params


def test_joint_space_form_equals_cartesian_form(params):
    """Eq. (7) (M q'' + C q' + G) and eq. (6) (Cartesian projection) are the same model."""
    X, Xd, Xdd = random_states(params, 300, seed=5)
    a, b = M.gamma(params, X, Xd, Xdd), M.gamma_cartesian(params, X, Xd, Xdd)
    assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a))


def test_energy_balance_along_trajectory(params):
    """Power of Gamma (7) equals d/dt of T + V of the simplified model (independent check).

    T = 1/2 I_a |q'|^2 + 1/2 X'^T M_tp X',  V = g [M_tp X]_z + m_a r_a g sum sin q.
    """
    p = scenario_params(params, 2)
    tr = reference_trajectory(p, 2, dt_s=1e-4)
    q, qd, _, _, _ = K.joint_motion(p, tr.X, tr.Xd, tr.Xdd)
    tau = M.gamma(p, tr.X, tr.Xd, tr.Xdd)
    Mtp, g = p.plate_mass_matrix, p.inertia.gravity_m_s2
    E = (0.5 * np.sum(p.arm_inertia_kgm2 * qd ** 2, 1) + 0.5 * np.einsum("ni,ij,nj->n", tr.Xd, Mtp, tr.Xd)
         + g * (tr.X @ Mtp[2]) + g * np.sum(p.arm_first_moment_kgm * np.sin(q), 1))
    power = np.sum(tau * qd, 1)
    dE = np.gradient(E, tr.t_s)
    assert np.max(np.abs(power - dE)[2:-2]) <= 1e-4 * np.max(np.abs(power))


def test_gamma1_gamma2_add_actuator_and_friction(params):
    X, Xd, Xdd = random_states(params, 50, seed=6)
    _, qd, qdd, _, _ = K.joint_motion(params, X, Xd, Xdd)
    g0 = M.gamma(params, X, Xd, Xdd)
    for conv, J in (("consistent", 0.0041), ("as-published", 0.0126)):
        g1 = M.gamma1(params, X, Xd, Xdd, conv)
        np.testing.assert_allclose(g1 - g0, J * qdd + 0.0024 * qd, atol=1e-12)
        g2 = M.gamma2(params, X, Xd, Xdd, conv)
        f = params.friction
        np.testing.assert_allclose(g2 - g1, f.coulomb_Nm * np.sign(qd) + f.viscous_Nms_rad * qd + f.offset_Nm,
                                   atol=1e-12)
    with pytest.raises(ValueError, match="convention"):
        M.gamma1(params, X, Xd, Xdd, "paper")


def test_smooth_coulomb_option(params):
    p = params.with_overrides({"friction": {"coulomb_smoothing_rad_s": 0.01}})
    np.testing.assert_allclose(M.sign_coulomb(p, np.array([0.01, -1.0, 0.0])), [np.tanh(1.0), np.tanh(-100.0), 0.0])
