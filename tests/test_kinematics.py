import numpy as np
import pytest
from conftest import random_states

from veloce_pin.exceptions import ConvergenceError, UnreachablePoseError
from veloce_pin.robot import kinematics as K


def test_ik_fk_round_trip(params):
    X, _, _ = random_states(params, 200, seed=1)
    q = K.inverse_kinematics(params, X)
    err = max(np.max(np.abs(K.forward_kinematics(params, qi) - Xi)) for qi, Xi in zip(q, X))
    assert err <= 1e-10


def test_rod_length_holds(params):
    X, _, _ = random_states(params, 50, seed=2)
    q = K.inverse_kinematics(params, X)
    d = np.linalg.norm(K.attachment_points(params, X) - K.elbow_points(params, q), axis=-1)
    np.testing.assert_allclose(d, params.geometry.forearm_length_m, atol=1e-13)


def test_jacobian_equals_finite_differences(params):
    X, _, _ = random_states(params, 50, seed=3)
    h = 1e-6
    worst = 0.0
    for Xi in X:
        J = K.inverse_jacobian(params, Xi)
        Jfd = np.stack([(K.inverse_kinematics(params, Xi + h * e) - K.inverse_kinematics(params, Xi - h * e)) / (2 * h)
                        for e in np.eye(4)], axis=1)
        worst = max(worst, np.max(np.abs(J - Jfd)) / np.max(np.abs(J)))
    assert worst <= 1e-7


def test_closed_form_acceleration_and_jacobian_derivative(params):
    X, Xd, Xdd = random_states(params, 30, seed=4)
    h = 1e-5
    for Xi, Xdi, Xddi in zip(X, Xd, Xdd):
        q, qd, qdd, J, Jd = K.joint_motion(params, Xi, Xdi, Xddi)
        np.testing.assert_allclose(qd, J @ Xdi, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(qdd, J @ Xddi + Jd @ Xdi, rtol=1e-11, atol=1e-11)
        # central differences along the motion X(t) = X + Xd t + Xdd t^2 / 2
        qd_p = K.joint_motion(params, Xi + h * Xdi + h * h / 2 * Xddi, Xdi + h * Xddi, Xddi)[1]
        qd_m = K.joint_motion(params, Xi - h * Xdi + h * h / 2 * Xddi, Xdi - h * Xddi, Xddi)[1]
        np.testing.assert_allclose((qd_p - qd_m) / (2 * h), qdd, rtol=1e-6, atol=1e-6 * np.max(np.abs(qdd)))
        Jp, Jm = K.inverse_jacobian(params, Xi + h * Xdi), K.inverse_jacobian(params, Xi - h * Xdi)
        np.testing.assert_allclose((Jp - Jm) / (2 * h), Jd, atol=1e-6 * np.max(np.abs(Jd)))


def test_unreachable_pose_names_chain(params):
    with pytest.raises(UnreachablePoseError, match="chain 2"):
        K.inverse_kinematics(params, np.array([0.7, 0.0, -0.55, 0.0]))
    with pytest.raises(UnreachablePoseError, match="unreachable"):
        K.inverse_kinematics(params, np.array([0.0, 0.0, -1.5, 0.0]))


def test_fk_failure_is_clear(params):
    q = K.inverse_kinematics(params, K.home_pose(params) + [0.1, -0.1, 0.1, 0.4])
    with pytest.raises(ConvergenceError, match="did not converge"):
        K.forward_kinematics(params, q, X0=[0.0, 0.0, -0.2, 3.0], max_iter=2)
    with pytest.raises(ValueError, match="finite"):
        K.forward_kinematics(params, np.array([0.0, np.nan, 0.0, 0.0]))


def test_condition_number_detects_singularity(params):
    assert K.condition_number(params, K.home_pose(params)) < 5
    # stretched arm: approach the workspace boundary along z (serial singularity, arm and rod aligned)
    z = np.linspace(-0.55, -0.99, 400)
    conds = []
    for zi in z:
        try:
            conds.append(K.condition_number(params, np.array([0, 0, zi, 0])))
        except UnreachablePoseError:
            break
    assert max(conds) > 100
    assert K.is_near_singular(params, np.array([0, 0, z[len(conds) - 1], 0]), cond_max=100)
