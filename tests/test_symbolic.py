"""CasADi SX models (veloce_pin.dynamics.symbolic) equal the numpy models (veloce_pin.dynamics.models, kinematics).

Tolerance: <= 1e-12 relative (per sample, infinity norm of the error over the infinity norm of
the numpy value) on random reachable states around the home pose (+-0.1 m, +-0.5 rad, condition
number < 50, Xd ~ 1 m/s, Xdd ~ 10 m/s^2). Independent checks: J_m against CasADi's automatic
derivative of the IK, q'' against the second derivative of q(X(t)) by AD.
"""

import casadi as ca
import numpy as np
import pytest
from conftest import rel_err

from veloce_pin.dynamics import models, symbolic
from veloce_pin.dynamics.regressors import exciting_samples
from veloce_pin.exceptions import UnreachablePoseError
from veloce_pin.params import default_params
from veloce_pin.robot import kinematics

TOL = 1e-12




@pytest.fixture(scope="module")
def p():
    return default_params()


@pytest.fixture(scope="module")
def samples(p):
    return exciting_samples(p, 400, seed=11)


@pytest.fixture(scope="module")
def model(p):
    return symbolic.build_model(p, "consistent")


def test_samples_are_reachable_and_well_conditioned(p, samples):
    X, Xd, Xdd = samples
    assert X.shape == (400, 4)
    assert np.max(np.abs(X - kinematics.home_pose(p))[:, :3]) <= 0.1
    assert np.all(kinematics.condition_number(p, X) < 50)
    kinematics.inverse_kinematics(p, X)  # raises if not reachable


def test_inv4_equals_numpy_inverse():
    rng = np.random.default_rng(0)
    A = ca.SX.sym("A", 4, 4)
    f = ca.Function("inv4", [A], [symbolic.inv4(A)])
    for _ in range(50):
        M = rng.normal(size=(4, 4)) + 3 * np.eye(4)
        assert np.max(np.abs(np.array(f(M)) - np.linalg.inv(M))) <= 1e-13 * np.max(np.abs(np.linalg.inv(M)))


def test_kinematics_equal_numpy(p, samples, model):
    X, Xd, Xdd = samples
    q, qd, qdd, J, Jd = kinematics.joint_motion(p, X, Xd, Xdd)
    cq, cqd, cqdd, cJ, cJd = symbolic.evaluate(model.joint_motion, X, Xd, Xdd)
    for name, a, b in (("q", cq, q), ("qd", cqd, qd), ("qdd", cqdd, qdd), ("Jm", cJ, J), ("Jmd", cJd, Jd)):
        assert rel_err(a, b) <= TOL, name
    (ik,) = symbolic.evaluate(model.inverse_kinematics, X)
    assert rel_err(ik, q) <= TOL


def test_mcg_equal_numpy(p, samples, model):
    X, Xd, _ = samples
    q, qd, _, J, Jd = kinematics.joint_motion(p, X, Xd, np.zeros_like(X))
    _, _, M, C, G = symbolic.evaluate(model.mcg, X, Xd)
    assert rel_err(M, models.mass_matrix(p, J)) <= TOL
    assert rel_err(C, models.coriolis_matrix(p, J, Jd)) <= TOL
    assert rel_err(G, models.gravity_vector(p, q, J)) <= TOL
    # M symmetric positive definite (a kinetic energy)
    assert np.max(np.abs(M - np.swapaxes(M, 1, 2))) <= 1e-12 * np.max(np.abs(M))
    assert np.all(np.linalg.eigvalsh(M) > 0)


@pytest.mark.parametrize("convention", ["consistent", "as-published"])
@pytest.mark.parametrize("variant", ["default", "payload+smoothing"])
def test_gammas_equal_numpy(p, samples, convention, variant):
    if variant != "default":
        p = p.with_overrides({"inertia": {"payload_kg": 0.2}, "friction": {"coulomb_smoothing_rad_s": 0.05}})
    m = symbolic.build_model(p, convention)
    X, Xd, Xdd = samples
    ref = {
        "gamma": models.gamma(p, X, Xd, Xdd),
        "gamma_cartesian": models.gamma_cartesian(p, X, Xd, Xdd),
        "gamma1": models.gamma1(p, X, Xd, Xdd, convention),
        "gamma2": models.gamma2(p, X, Xd, Xdd, convention),
    }
    for name, r in ref.items():
        (tau,) = symbolic.evaluate(getattr(m, name), X, Xd, Xdd)
        assert rel_err(tau, r) <= TOL, name
    for name, key in (("gamma_ff", "gamma_cartesian"), ("gamma1_ff", "gamma1"), ("gamma2_ff", "gamma2")):
        tau, reach = symbolic.evaluate(getattr(m, name), X, Xd, Xdd)
        assert rel_err(tau, ref[key]) <= TOL, name
        assert reach.shape == (len(X), 4) and np.all(reach > 0)
    # joint-space form (7) and Cartesian form (6) are the same model
    assert rel_err(ref["gamma_cartesian"], ref["gamma"]) <= 1e-12


def test_conventions_differ_by_the_double_counted_arm(p, samples):
    X, Xd, Xdd = samples
    a = symbolic.evaluate(symbolic.build_model(p, "consistent").gamma1_ff, X, Xd, Xdd)[0]
    b = symbolic.evaluate(symbolic.build_model(p, "as-published").gamma1_ff, X, Xd, Xdd)[0]
    _, _, qdd, _, _ = kinematics.joint_motion(p, X, Xd, Xdd)
    dJ = p.actuator.total_inertia_as_published_kgm2 - p.actuator.rotor_inertia_kgm2  # 0.0085 kg m^2
    assert np.max(np.abs((b - a) - dJ * qdd)) <= 1e-12 * np.max(np.abs(b))


def test_trig_and_algebraic_formulations_agree(p, samples):
    X, Xd, Xdd = samples
    a = symbolic.evaluate(symbolic.feedforward_functions(p, formulation="algebraic")["gamma2_ff"], X, Xd, Xdd)[0]
    t = symbolic.evaluate(symbolic.feedforward_functions(p, formulation="trig", cse=False)["gamma2_ff"], X, Xd, Xdd)[0]
    assert rel_err(a, t) <= TOL


def test_jacobian_and_qdd_against_automatic_differentiation(p, samples, model):
    """Independent check: J_m = dq/dX by AD of the IK; q'' = d2/dt2 q(X(t)) by AD along X(t)."""
    X, Xd, Xdd = samples
    Xs, Xds, Xdds = ca.SX.sym("X", 4), ca.SX.sym("Xd", 4), ca.SX.sym("Xdd", 4)
    q = model.inverse_kinematics(Xs)
    Jad = ca.jacobian(q, Xs)
    qd = ca.mtimes(Jad, Xds)
    qdd = ca.jtimes(qd, ca.vertcat(Xs, Xds), ca.vertcat(Xds, Xdds))
    f = ca.Function("ad", [Xs, Xds, Xdds], [Jad, qdd], ["X", "Xd", "Xdd"], ["J", "qdd"])
    Jn, qddn = symbolic.evaluate(f, X, Xd, Xdd)
    _, _, qdd_c, J_c, _ = symbolic.evaluate(model.joint_motion, X, Xd, Xdd)
    assert rel_err(J_c, Jn) <= 1e-12
    assert rel_err(qdd_c, qddn) <= 1e-12


def test_sign_is_exact_with_sign_zero(p):
    """Exact Coulomb sign (default width 0): sign(0) = 0, as models.sign_coulomb."""
    v = ca.SX.sym("v")
    f = ca.Function("s", [v], [symbolic._sign(p, v)])
    for x in (-2.0, -1e-300, 0.0, 1e-300, 3.0):
        assert float(f(x)) == float(models.sign_coulomb(p, np.array(x)))


def test_named_inputs_outputs(model):
    f = model.gamma2_ff
    assert f.name_in() == ["X", "Xd", "Xdd"]
    assert f.name_out() == ["tau", "reach"]
    assert model.mcg.name_out() == ["q", "qd", "M", "C", "G"]
    counts = symbolic.instruction_counts(model.functions())
    assert all(v > 0 for v in counts.values())


def test_unreachable_pose_raises_naming_the_chain(model):
    X = np.array([0.0, 0.0, -5.0, 0.0])
    with pytest.raises(UnreachablePoseError, match="chain"):
        symbolic.evaluate(model.gamma2_ff, X, np.zeros(4), np.zeros(4))


def test_bad_shapes_are_rejected(model):
    with pytest.raises(ValueError, match="Xd"):
        symbolic.evaluate(model.gamma2_ff, np.zeros(4), np.zeros(3), np.zeros(4))


MODEL_TERMS = {"model_terms": {"arm_inertia_extra_kgm2": [0.001, -0.0005, 0.002, 0.0],
                               "arm_first_moment_extra_kgm": [0.003, 0.0, -0.002, 0.001],
                               "torque_gain": [0.9, 1.0, 1.1, 0.95],
                               "ripple_amplitude_Nm": [0.2, 0.0, 0.1, 0.3],
                               "ripple_period_rad": [0.1, 0.2, 0.15, 0.12566370614359174]},
               "friction": {"stribeck_extra_Nm": [0.15, 0.0, 0.3, 0.05],
                            "stribeck_velocity_rad_s": [0.1, 0.2, 0.05, 0.3],
                            "coulomb_smoothing_rad_s": 0.02}}


@pytest.mark.parametrize("formulation", ["algebraic", "trig"])
def test_model_terms_and_stribeck_equal_numpy(p, samples, formulation):
    """Non-default model terms (I_a / m_a r_a extras, torque gain, ripple) and Stribeck: CasADi == numpy
    (Gamma^2 of eq. (11) + Stribeck + ripple; *_ff = models.feedforward, i.e. divided by the gain)."""
    q = p.with_overrides(MODEL_TERMS)
    X, Xd, Xdd = samples
    Xd = Xd * 0.1  # many joint speeds comparable to the Stribeck velocities (0.05..0.3 rad/s)
    m = symbolic.build_model(q, "consistent", ff_formulation=formulation)
    (tau2,) = symbolic.evaluate(m.gamma2, X, Xd, Xdd)
    ref2 = models.gamma2(q, X, Xd, Xdd)
    assert rel_err(tau2, ref2) <= TOL
    # the Stribeck and ripple terms are really there (not silently dropped)
    plain = q.with_overrides({"model_terms": {"ripple_amplitude_Nm": [0.0] * 4},
                              "friction": {"stribeck_extra_Nm": [0.0] * 4}})
    assert np.max(np.abs(ref2 - models.gamma2(plain, X, Xd, Xdd))) > 0.1
    for name, model in (("gamma_ff", "gamma"), ("gamma1_ff", "gamma1"), ("gamma2_ff", "gamma2")):
        tau, _ = symbolic.evaluate(getattr(m, name), X, Xd, Xdd)
        assert rel_err(tau, models.feedforward(q, model, X, Xd, Xdd)) <= TOL, name


def test_regressor_with_model_terms_is_gamma2_minus_fixed_terms(p, samples):
    """Y theta = Gamma^2 - Stribeck - ripple (the terms not linear in theta); torque gain not in theta."""
    from veloce_pin.dynamics import regressors as R
    q = p.with_overrides(MODEL_TERMS)
    X, Xd, Xdd = samples
    Y, _ = symbolic.evaluate(R.regressor_function(q), X, Xd, Xdd)
    qq, qd, _, _, _ = kinematics.joint_motion(q, X, Xd, Xdd)
    nofric = q.with_overrides({"friction": {"coulomb_Nm": [0.0] * 4, "viscous_Nms_rad": [0.0] * 4,
                                            "offset_Nm": [0.0] * 4}})
    fixed = models.friction_torque(nofric, qd) + models.ripple_torque(q, qq)
    assert rel_err(np.einsum("nij,j->ni", Y, R.theta_from_params(q)), models.gamma2(q, X, Xd, Xdd) - fixed) <= TOL


def test_regenerated_c_with_model_terms_equals_numpy(tmp_path, p):
    """C exported for an identified / diagnosed model (model terms + Stribeck) is the numpy model."""
    import shutil
    if shutil.which("gcc") is None:
        pytest.skip("gcc not installed")
    from veloce_pin.dynamics import codegen
    from veloce_pin.dynamics import regressors as R
    q = p.with_overrides(MODEL_TERMS)
    codegen.generate(tmp_path / "src", q, include_support=False)
    lib = codegen.CLibrary(codegen.compile_shared(tmp_path / "src", tmp_path / "build"))
    X, Xd, Xdd = R.exciting_samples(q, 200, seed=8)
    Xd = Xd * 0.1
    for cname, model in (("veloce_gamma_ff", "gamma"), ("veloce_gamma1_ff", "gamma1"), ("veloce_gamma2_ff", "gamma2")):
        ref = models.feedforward(q, model, X, Xd, Xdd)
        out = np.array([lib.call(cname, X[k], Xd[k], Xdd[k])[1] for k in range(len(X))])
        assert rel_err(out, ref) <= TOL, cname
