import numpy as np
import pytest
import yaml

from veloce_pin.exceptions import PlantFileError, SimulationError
from veloce_pin.robot import closed_chain as cc
from veloce_pin.robot.kinematics import home_pose
from veloce_pin.sim.plant import (
    Plant,
    joint_disturbance_torque,
    load_plant_file,
    plant_config,
)


def test_default_truth_is_the_toolkit_parameters(params):
    cfg = load_plant_file(None)
    np.testing.assert_array_equal(cfg.coulomb_Nm, params.friction.coulomb_Nm)
    np.testing.assert_array_equal(cfg.rotor_inertia_kgm2, [params.actuator.rotor_inertia_kgm2] * 4)
    assert cfg.forearm == "uniform-rod" and cfg.encoder_counts_per_rev == 20000
    assert cfg.params.inertia.payload_kg == 0.0


def test_plant_file_and_payload(tmp_path):
    f = tmp_path / "plant.yaml"
    f.write_text(yaml.safe_dump({"payload_kg": 0.2, "forearm": "point-mass",
                                 "friction": {"coulomb": [0.1, 0.2, 0.3, 0.4]},
                                 "parameters": {"inertia": {"rear_arm_mass_kg": 0.3}}}))
    cfg = load_plant_file(f)
    assert cfg.params.inertia.payload_kg == pytest.approx(0.2)
    assert cfg.params.inertia.rear_arm_mass_kg == 0.3
    np.testing.assert_array_equal(cfg.coulomb_Nm, [0.1, 0.2, 0.3, 0.4])
    assert cfg.with_payload(0.2).params.inertia.payload_kg == pytest.approx(0.4)


@pytest.mark.parametrize("raw, words", [
    ({"frcition": {}}, ["unknown key 'frcition'"]),
    ({"friction": {"coulomb": [0.1, 0.2]}}, ["friction.coulomb", "list of 4"]),
    ({"friction": {"stribeck": {"velocity": [0.1, 0.1, 0.0, 0.1]}}}, ["friction.stribeck.velocity", "joint 3"]),
    ({"actuator": {"damping": [0.0, -1.0, 0.0, 0.0]}}, ["actuator.damping", "joint 2", "non-physical"]),
    ({"noise": {"encoder_counts_per_rev": 2.5}}, ["noise.encoder_counts_per_rev", "integer"]),
    ({"forearm": "rubber"}, ["forearm"]),
    ({"parameters": {"inertia": {"plate_upper_mass_kg": -1}}}, ["inertia.plate_upper_mass_kg"]),
    ({"parameters": {"model_terms": {"torque_gain": [1, 1, 2, 1]}}}, ["model-side"]),
])
def test_bad_plant_files_name_the_key(tmp_path, raw, words):
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(raw))
    with pytest.raises(PlantFileError) as exc:
        load_plant_file(f)
    for w in words:
        assert w in str(exc.value)
    assert str(f) in str(exc.value)


def test_friction_model_and_regularised_sign():
    """F(v) = [f_c + (f_s - f_c) exp(-(v / v_s)^2)] tanh(v / eps) + f_v v + d, plus the ripple A sin(2 pi q / P),
    against values worked out by hand (the module doc's law), for f_c = 0.5 N m, f_s = 1 N m, v_s = 0.1 rad/s,
    eps = 0.01 rad/s, f_v = 0.2 N m s/rad, no damping, d = (0.1, -0.1, 0.05, 0.3) N m, A = 0.5 N m on joint 1
    with P = 0.1 rad at q_1 = 0.025 rad (a quarter period: sin = 1):

    * v = +0.5 rad/s: tanh(50) = 1 to 1e-43, exp(-25) = 1.3887943864964021e-11, so
      F = 0.5 + 0.5 exp(-25) + 0.1 + 0.1 (+ 0.5 ripple) = 1.2 + 0.5 exp(-25);
    * v = -0.5 rad/s: the odd part changes sign, F = -0.5 - 0.5 exp(-25) - 0.1 - 0.1 = -0.7 - 0.5 exp(-25);
    * v = 1e-6 rad/s: tanh(1e-4) = 1e-4 - 1e-12 / 3 + O(1e-20), exp(-1e-10) = 1 - 1e-10 + O(1e-20), so
      F = (1 - 5e-11)(1e-4 - 3.33e-13) + 2e-7 + 0.05 = 0.050100199999661666668 (the sign is regularised);
    * v = 0: only the offset, F = d = 0.3.
    """
    cfg = plant_config({"friction": {"coulomb": [0.5] * 4, "viscous": [0.2] * 4, "offset": [0.1, -0.1, 0.05, 0.3],
                                     "stribeck": {"static": [1.0] * 4, "velocity": [0.1] * 4}, "smoothing_rad_s": 0.01},
                        "actuator": {"damping": [0.0] * 4},
                        "ripple": {"amplitude": [0.5, 0, 0, 0], "period": [0.1] * 4}})
    v = np.array([0.5, -0.5, 1e-6, 0.0])
    q = np.array([0.025, 0.0, 0.0, 0.0])
    tau = joint_disturbance_torque(cfg, q, v)
    exp_m25 = 1.3887943864964021e-11  # exp(-25)
    expect = np.array([1.2 + 0.5 * exp_m25, -0.7 - 0.5 * exp_m25, 0.050100199999661666668, 0.3])
    np.testing.assert_allclose(tau, expect, rtol=1e-14)
    assert abs(tau[3] - 0.3) < 1e-15  # at rest only the offset


def test_energy_is_conserved_without_friction_and_torque():
    """Passive plant (no friction, no damping, zero torque) falling from rest under gravity:
    the Pinocchio energy (incl. rotor armature) stays constant -- an independent check of the
    constrained integration and of the projection."""
    cfg = plant_config({"friction": {"coulomb": [0] * 4, "viscous": [0] * 4, "offset": [0] * 4,
                                     "stribeck": {"static": [0] * 4}},
                        "actuator": {"damping": [0] * 4}, "noise": {"encoder_counts_per_rev": 0},
                        "integrator": {"substeps": 4}})
    pl = Plant(cfg)
    s = pl.initial_state(home_pose(cfg.params) + [0.01, -0.02, 0.0, 0.2])
    E0 = cc.kinetic_energy_J(pl.robot, pl.ws, s.q, s.v) + cc.potential_energy_J(pl.robot, pl.ws, s.q)
    Es = []
    for _ in range(150):
        s, _, _ = pl.step(s, np.zeros(4), 1e-3)
        Es.append(cc.kinetic_energy_J(pl.robot, pl.ws, s.q, s.v) + cc.potential_energy_J(pl.robot, pl.ws, s.q))
    KE = cc.kinetic_energy_J(pl.robot, pl.ws, s.q, s.v)
    assert KE > 0.05  # it really fell [J]
    assert np.max(np.abs(np.array(Es) - E0)) <= 1e-6 * KE
    assert pl.max_drift_m <= 1e-9 and pl.max_closure_gap_m <= 1e-12


def test_encoder_quantisation():
    pl = Plant(plant_config({}))
    s = pl.initial_state(home_pose(pl.cfg.params))
    qm = pl.measure(s)
    res = 2 * np.pi / 20000
    np.testing.assert_allclose(qm / res, np.round(qm / res), atol=1e-9)
    assert np.max(np.abs(qm - pl.joint_positions(s))) <= res / 2 + 1e-15


def test_divergence_is_reported_not_nan():
    pl = Plant(plant_config({}))
    s = pl.initial_state(home_pose(pl.cfg.params))
    with pytest.raises(SimulationError, match="non-finite commanded torque"):
        pl.step(s, np.array([np.nan, 0, 0, 0]), 1e-3)


def test_saturation_is_reported():
    pl = Plant(plant_config({}))
    s = pl.initial_state(home_pose(pl.cfg.params))
    _, applied, sat = pl.step(s, np.array([500.0, 0, 0, 0]), 1e-3)
    assert sat and applied[0] == pytest.approx(127.0)


def test_rotor_inertia_is_built_into_the_robot_per_joint():
    """The plant's robot is built with its per-joint rotor inertia as armature (closed_chain.load_robot), so nothing
    writes into a built model; the values are exactly the plant file's."""
    J = [0.0041, 0.005, 0.0045, 0.0041]
    plant = Plant(plant_config({"actuator": {"rotor_inertia": J}}))
    r = plant.robot
    np.testing.assert_array_equal(r.model.armature[r.actuated_v], J)
    assert np.all(r.model.armature[r.passive_v] == 0.0)
    assert r.rotor_inertia_kgm2 == tuple(J)


def test_extra_torque_hook_is_added_to_the_applied_torque():
    """Plant(cfg, extra_torque=f): the dynamics see tau_applied + f(q_a, v_a), bitwise the same as passing that
    torque directly; f is called with the actuated joint angles and rates."""
    cfg = plant_config({})
    seen = []

    def extra(q_a, v_a):
        seen.append((q_a.copy(), v_a.copy()))
        return -(np.array([0.01, -0.02, 0.005, 0.0]) * 9.81 * np.cos(q_a))

    hooked, plain = Plant(cfg, extra_torque=extra), Plant(cfg)
    s = plain.initial_state(home_pose(cfg.params))
    v = np.zeros(hooked.robot.nv)
    v[hooked.robot.actuated_v] = [0.3, -0.2, 0.1, 0.4]
    tau = np.array([0.5, -0.3, 0.2, 0.1])
    a_hook = hooked.acceleration(s.q, v, tau)
    q_a = s.q[hooked.robot.actuated_v]
    np.testing.assert_array_equal(seen[0][0], q_a)
    np.testing.assert_array_equal(seen[0][1], [0.3, -0.2, 0.1, 0.4])
    a_plain = plain.acceleration(s.q, v, tau - np.array([0.01, -0.02, 0.005, 0.0]) * 9.81 * np.cos(q_a))
    np.testing.assert_array_equal(a_hook, a_plain)
