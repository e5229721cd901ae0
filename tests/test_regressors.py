"""Identification regressors (veloce_pin.dynamics.regressors): tau = Y theta reproduces Gamma^2 of eq. (11),
the friction regressor of eq. (18), and the base parameters found by QR over exciting samples."""

import numpy as np
import pytest
from conftest import rel_err

from veloce_pin.dynamics import models, symbolic
from veloce_pin.dynamics import regressors as R
from veloce_pin.params import default_params
from veloce_pin.robot import kinematics

TOL = 1e-12




@pytest.fixture(scope="module")
def p():
    return default_params()


@pytest.fixture(scope="module")
def samples(p):
    return R.exciting_samples(p, 400, seed=5)


def test_theta_layout(p):
    assert R.N_THETA == 32 and len(set(R.THETA_NAMES)) == 32
    assert R.THETA_NAMES[:4] == ("m_up", "payload", "m_low", "I_tool")
    assert all(u for u in R.THETA_UNITS)
    th = R.theta_from_params(p, "consistent")
    m_up, m_low = p.plate_masses_kg
    assert th[0] + th[1] == pytest.approx(m_up) and th[2] == pytest.approx(m_low)
    assert th[R.THETA_NAMES.index("J_1")] == p.actuator.rotor_inertia_kgm2
    th_pub = R.theta_from_params(p, "as-published")
    assert th_pub[R.THETA_NAMES.index("J_3")] == p.actuator.total_inertia_as_published_kgm2
    assert th[R.THETA_NAMES.index("fv_3")] == p.friction.viscous_Nms_rad[2]


@pytest.mark.parametrize("convention", ["consistent", "as-published"])
@pytest.mark.parametrize("overrides",
                         [{}, {"inertia": {"payload_kg": 0.2}, "friction": {"coulomb_smoothing_rad_s": 0.02}}])
def test_Y_theta_reproduces_gamma2(p, samples, convention, overrides):
    p = p.with_overrides(overrides) if overrides else p
    X, Xd, Xdd = samples
    Y, reach = symbolic.evaluate(R.regressor_function(p), X, Xd, Xdd)
    assert Y.shape == (len(X), 4, R.N_THETA)
    tau = Y @ R.theta_from_params(p, convention)
    assert rel_err(tau, models.gamma2(p, X, Xd, Xdd, convention)) <= TOL
    # row-major C layout holds the same numbers
    Yr, _ = symbolic.evaluate(R.regressor_function(p, row_major=True), X[:20], Xd[:20], Xdd[:20])
    assert np.array_equal(Yr.reshape(20, 4, R.N_THETA), Y[:20])


def test_regressor_is_linear_and_structured(p, samples):
    """Per-joint columns only act on their own joint; the friction columns are sign(qd), qd, 1."""
    X, Xd, Xdd = samples
    Y, _ = symbolic.evaluate(R.regressor_function(p), X, Xd, Xdd)
    _, qd, qdd, _, _ = kinematics.joint_motion(p, X, Xd, Xdd)
    for j in range(4):
        for other in range(4):
            col = Y[:, other, R.THETA_NAMES.index(f"fc_{j + 1}")]
            expected = models.sign_coulomb(p, qd[:, j]) if other == j else 0.0
            assert np.all(col == expected)
        assert np.allclose(Y[:, j, R.THETA_NAMES.index(f"J_{j + 1}")], qdd[:, j], rtol=1e-12, atol=0)
        assert np.array_equal(Y[:, j, R.THETA_NAMES.index(f"B_{j + 1}")], Y[:, j, R.THETA_NAMES.index(f"fv_{j + 1}")])
        assert np.all(Y[:, j, R.THETA_NAMES.index(f"d_{j + 1}")] == 1.0)


def test_friction_regressor_eq18(p, samples):
    X, Xd, _ = samples
    A, _ = symbolic.evaluate(R.friction_regressor_function(p), X, Xd)
    _, qd, _, _, _ = kinematics.joint_motion(p, X, Xd, np.zeros_like(X))
    assert A.shape == (len(X), 4, 3)
    assert np.array_equal(A[:, :, 0], np.sign(qd))
    assert rel_err(A[:, :, 1], qd) <= TOL
    f = p.friction
    theta_f = np.stack([f.coulomb_Nm, f.viscous_Nms_rad, f.offset_Nm], axis=1)  # (4, 3)
    assert rel_err(np.einsum("njc,jc->nj", A, theta_f), models.friction_torque(p, qd)) <= TOL
    # stacked over N samples for one joint, as written in eq. (18)
    A2 = R.friction_regressor_stack(qd, p, joint=2)
    assert A2.shape == (len(X), 3) and np.allclose(A2, A[:, 1, :], rtol=1e-12, atol=0)
    with pytest.raises(ValueError, match="joint"):
        R.friction_regressor_stack(qd, p, joint=5)


def test_base_parameters(p):
    b = R.base_parameters(p, n_samples=300, seed=2)
    assert b.rank == 23
    assert b.beta_matrix.shape == (23, 32)
    expected_groups = {("m_up", "payload")} | {(f"I_a_{j}", f"J_{j}") for j in range(1, 5)} | \
        {(f"B_{j}", f"fv_{j}") for j in range(1, 5)}
    assert set(b.non_separable) == expected_groups
    assert "I_a_1 + J_1" in b.combinations and "B_4 + fv_4" in b.combinations and "m_up + payload" in b.combinations
    assert "m_low" in b.combinations and "I_tool" in b.combinations
    assert b.unidentifiable == ()
    # tau = Y_b beta on fresh samples, for two different theta
    X, Xd, Xdd = R.exciting_samples(p, 100, seed=99)
    Y, _ = symbolic.evaluate(R.regressor_function(p), X, Xd, Xdd)
    for conv in ("consistent", "as-published"):
        th = R.theta_from_params(p, conv)
        assert rel_err(b.base_regressor(Y) @ b.beta(th), Y @ th) <= TOL
    # the gap between kept and dropped singular values is huge (structural rank deficiency)
    assert b.singular_values[22] > 1e9 * b.singular_values[23]
