"""The kinematics and dynamics API refuses bad arguments with the package's own exception naming the argument: states
that are not numbers, not (..., 4), of mismatched shapes or not finite (a NaN velocity gave NaN torques), a singular
J_m, bad counts for the random-state sampler; valid calls still give the published model's numbers."""

from __future__ import annotations

import numpy as np
import pytest

from veloce_pin.dynamics import models
from veloce_pin.dynamics.torques import model_torque
from veloce_pin.exceptions import ArgumentError, SingularityError, UnreachablePoseError
from veloce_pin.params import default_params
from veloce_pin.robot import kinematics as K

P = default_params()
X = K.home_pose(P)[None, :] + np.array([[0.01, -0.02, 0.01, 0.1]])
Z = np.zeros_like(X)


@pytest.mark.parametrize("args, match", [
    ((X, np.full_like(X, np.nan), Z), "Xd contains NaN or inf"),
    ((X, Z, np.full_like(X, np.inf)), "Xdd contains NaN or inf"),
    ((X, Z[:, :3], Z), r"Xd must have 4 components per state, shape \(\.\.\., 4\), got shape \(1, 3\)"),
    ((X, np.zeros((2, 4)), Z), r"Xd has shape \(2, 4\), the states it goes with \(1, 4\)"),
    ((X, [["a", "b", "c", "d"]], Z), "Xd must be an array of real numbers"),
])
def test_gamma_refuses_bad_cartesian_states(args, match):
    for f in (models.gamma, models.gamma1, models.gamma2, models.gamma_cartesian):
        with pytest.raises(ArgumentError, match=match):
            f(P, *args)


def test_inverse_and_forward_kinematics_refuse_bad_arguments():
    not_numbers = "X must be an array of real numbers"
    for bad, match in ((["a", "b", "c", "d"], not_numbers), ({"x": 1}, not_numbers), (0.3, "X must have 4 components")):
        with pytest.raises(ArgumentError, match=match):
            K.inverse_kinematics(P, bad)
    with pytest.raises(UnreachablePoseError, match="NaN or inf"):  # a pose: unreachable, as before
        K.inverse_kinematics(P, [0.0, np.nan, -0.5, 0.0])
    q = K.inverse_kinematics(P, X[0])
    with pytest.raises(ArgumentError, match=r"X0 must have 4 components per state, .* got shape \(3,\)"):
        K.forward_kinematics(P, q, X0=[0.0, 0.0, -0.55])
    with pytest.raises(ArgumentError, match="max_iter must be >= 1"):
        K.forward_kinematics_batch(P, q[None, :], X[0], max_iter=0)
    with pytest.raises(ArgumentError, match=r"X0 has shape \(2, 4\)"):
        K.forward_kinematics_batch(P, np.repeat(q[None, :], 3, 0), np.zeros((2, 4)))
    with pytest.raises(ArgumentError, match="q, qd, qdd must have one shape"):
        K.cartesian_motion(P, q[None, :], np.zeros((1, 4)), np.zeros((3, 4)))
    np.testing.assert_allclose(K.forward_kinematics(P, q), X[0], atol=1e-10)  # a valid call still works


@pytest.mark.parametrize("kw, match", [(dict(n=-1), "n must be a count"), (dict(n=2.5), "n must be a count"),
                                       (dict(n=3, seed=-1), "seed must be an integer >= 0"),
                                       (dict(n=3, speed_m_s=np.nan), "speed_m_s must be a finite number >= 0")])
def test_the_random_state_sampler_refuses_bad_counts_and_spreads(kw, match):
    with pytest.raises(ArgumentError, match=match):
        K.random_reachable_states(P, **kw)


def test_a_singular_jacobian_is_named():
    with pytest.raises(SingularityError, match="J_m of eq. \\(1\\) is singular"):
        models.mass_matrix(P, np.zeros((4, 4)))
    with pytest.raises(SingularityError, match="singular"):
        models.gravity_vector(P, np.zeros(4), np.zeros((4, 4)))


def test_model_torque_refuses_mismatched_or_empty_states():
    for model in ("gamma", "full"):
        with pytest.raises(ArgumentError, match=r"must be \(N, 4\) of one N >= 1"):
            model_torque(P, model, np.repeat(X, 3, 0), np.zeros((2, 4)), np.zeros((2, 4)))
        with pytest.raises(ArgumentError, match=r"must be \(N, 4\) of one N >= 1"):
            model_torque(P, model, np.zeros((0, 4)), np.zeros((0, 4)), np.zeros((0, 4)))
    np.testing.assert_allclose(model_torque(P, "gamma", X, Z, Z), models.gamma(P, X, Z, Z), rtol=1e-12, atol=1e-12)
