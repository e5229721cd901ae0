"""The gravity-direction (base tilt) and position-spring candidates of a URDF robot, and the bounded selection of
the physically consistent route, on simulated UR5 logs whose truth the test builds.

Criteria stated before measuring: the tilt columns equal the exact rotated-gravity torque's finite difference to
1e-3 of their largest value; a hidden tilt of (0.010, -0.005) rad is named as ``gravity_direction`` with both angles
within 5 % and the held-out residual cut by at least 80 %; a hidden spring of 2 N m/rad on joint 3 is named there
within 5 %; a hidden NEGATIVE spring (not a passive spring) is never written as a negative stiffness by the default
route, and no written effect of that route is fitted below its physical bound.
"""
import numpy as np
import pinocchio as pin

from tests.test_diagnosis_generic import _excitation
from veloce_pin.diagnosis import diagnose
from veloce_pin.diagnosis.urdf_model import GravityDirection, UrdfModel
from veloce_pin.measurement.logs import Log
from veloce_pin.measurement.signals import prepare_signals

URDF = "ur_description/urdf/ur5_robot.urdf"
NOISE_NM = 0.05  # torque noise of the simulated logs [N m]


def _tilted_gravity(model: UrdfModel, gamma_rad) -> np.ndarray:
    """The URDF's gravity vector turned EXACTLY (a rotation, not the linearisation) by the angles gamma [rad] toward
    the base x and y axes (the effect's e_1, e_2 for g along -z)."""
    g = np.asarray(model.model.gravity.linear, dtype=float)
    assert np.allclose(g / np.linalg.norm(g), [0, 0, -1])
    R = pin.exp3(np.array([gamma_rad[1], -gamma_rad[0], 0.0]))  # -z turned toward +x by gamma_1, toward +y by gamma_2
    return R @ g


def _gravity_torque(model: UrdfModel, g: np.ndarray, q: np.ndarray) -> np.ndarray:
    m = pin.Model(model.model)
    m.gravity.linear = g
    d = m.createData()
    return np.array([pin.computeGeneralizedGravity(m, d, model.config(qi)) for qi in q])


def _log(hidden, seed=7):
    m = UrdfModel(URDF)
    rng, t, q, dq, ddq = _excitation(m.n, seed=seed)
    tau = m.rnea(q, dq, ddq)
    if "tilt" in hidden:
        g0 = np.asarray(m.model.gravity.linear, dtype=float)
        tau += _gravity_torque(m, _tilted_gravity(m, hidden["tilt"]), q) - _gravity_torque(m, g0, q)
    if "spring" in hidden:
        j, k = hidden["spring"]
        tau[:, j] += k * q[:, j]
    return Log(t, q, tau + rng.normal(0, NOISE_NM, tau.shape), dq_rad_s=dq), m


def test_tilt_columns_are_the_derivative_of_the_rotated_gravity_torque():
    m = UrdfModel(URDF)
    _, t, q, dq, _ = _excitation(m.n, T=2.0, seed=1)
    sig = prepare_signals(Log(t, q, np.zeros_like(q), dq_rad_s=dq))
    cols = GravityDirection(m).block(sig)
    g0 = np.asarray(m.model.gravity.linear, dtype=float)
    h = 1e-5  # rad
    for k in range(2):
        gamma = np.zeros(2)
        gamma[k] = h
        fd = (_gravity_torque(m, _tilted_gravity(m, gamma), sig.q_rad) - _gravity_torque(m, g0, sig.q_rad)) / h
        assert np.max(np.abs(cols[:, :, k] - fd)) <= 1e-3 * np.max(np.abs(fd))
    assert np.max(np.abs(cols[:, 0, :])) > 1.0  # joint 1's axis is vertical: no gravity torque, but a tilt one


def test_hidden_tilt_named_with_its_angles():
    gamma = (0.010, -0.005)
    log, m = _log({"tilt": gamma})
    res = diagnose(log, m)
    j = res.to_json()
    e = next(e for e in j["effects"] if e["name"] == "gravity_direction")
    got = [e["parameters"]["gamma_1"], e["parameters"]["gamma_2"]]
    print("tilt", got, [x["name"] for x in j["effects"]])
    assert np.all(np.abs(np.array(got) - gamma) <= 0.05 * np.abs(gamma))
    assert sum(j["residual_rms_after_Nm"]) <= 0.2 * sum(j["residual_rms_before_Nm"])


def test_hidden_spring_named_on_its_joint():
    log, m = _log({"spring": (2, 2.0)})
    j = diagnose(log, m).to_json()
    springs = [e for e in j["effects"] if e["name"] == "position_spring"]
    print("spring", [(e["joints"], e["parameters"]) for e in springs])
    assert [e["joints"] for e in springs] == [[3]]
    assert abs(springs[0]["parameters"]["k"] - 2.0) <= 0.05 * 2.0


def test_negative_spring_is_not_written_and_no_effect_sits_below_its_bound(tmp_path):
    from veloce_pin.diagnosis.report import write_outputs

    log, m = _log({"spring": (2, -2.0)})
    res = diagnose(log, m)
    for c, th in zip(res.selection.selected, res.selection.theta):
        assert np.all(th >= c.effect.bounds()), (res.label(c), th)
    assert sum(len(f) for f in res.selection.flags) == 0
    assert not any(c.effect.name == "position_spring" and c.joints == (2,) and res.selection.theta[k][0] < 0
                   for k, c in enumerate(res.selection.selected))
    assert res.model_file_withheld() is None
    # the least-squares route does fit it, and flags it; its outputs then carry no model file, and say why
    ls_res = diagnose(log, m, physical=False)
    ls = ls_res.to_json()
    neg = [e for e in ls["effects"] if e["name"] == "position_spring" and e["joints"] == [3]]
    assert neg and neg[0]["parameters"]["k"] < 0 and neg[0]["flags"]
    assert "position_spring on joint 3" in ls["model_file_withheld"]
    written = {p.name for p in write_outputs(ls_res, tmp_path / "ls")}
    assert "augmented_model.yaml" not in written and {"diagnosis.json", "diagnosis.txt"} <= written
    assert sorted(p.name for p in (tmp_path / "ls").iterdir() if not p.name.startswith(".")) == sorted(written)
    assert ls["model_file_withheld"] in (tmp_path / "ls" / "diagnosis.txt").read_text()
