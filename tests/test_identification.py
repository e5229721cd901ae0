"""Friction identification of Sec. V-B on a simulated PD run with torque noise and encoder quantisation."""

import numpy as np
import pytest

from veloce_pin.identification.friction import friction_regressor, identify_friction, least_squares
from veloce_pin.sim import experiment
from veloce_pin.sim.plant import plant_config
from veloce_pin.sim.trajectories import scenario_params


@pytest.fixture(scope="module")
def pd_log():
    cfg = plant_config({"noise": {"torque_std": 0.05, "seed": 3}})
    return experiment.run("pd", scenario=1, plant=cfg).log, cfg


@pytest.mark.slow
def test_friction_recovered_within_5_percent_or_3_sigma(pd_log, params):
    log, cfg = pd_log
    est = identify_friction(log, scenario_params(params, 1))
    for name, truth, value, se in (("fc", cfg.coulomb_Nm, est.fc_Nm, est.stderr[:, 0]),
                                   ("fv", cfg.viscous_Nms_rad, est.fv_Nms_rad, est.stderr[:, 1]),
                                   ("d", cfg.offset_Nm, est.d_Nm, est.stderr[:, 2])):
        err = np.abs(value - truth)
        ok = (err <= 0.05 * np.abs(truth)) | (err <= 3 * se)
        assert np.all(ok), f"{name}: estimate {value}, truth {truth}, stderr {se}"
    assert all(not f for f in est.non_physical)
    assert np.all(est.condition_number < 20)


def test_least_squares_and_non_physical_flag():
    rng = np.random.default_rng(0)
    qd = rng.normal(size=2000)
    A = friction_regressor(qd)
    y = A @ [0.3, -0.2, 0.1] + rng.normal(0, 0.01, 2000)
    th, se, cond, rms = least_squares(A, y)
    np.testing.assert_allclose(th, [0.3, -0.2, 0.1], atol=4 * se.max())
    assert 0.008 < rms < 0.012 and cond < 5
