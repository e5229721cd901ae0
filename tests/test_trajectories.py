import numpy as np
import pytest

from veloce_pin.robot import kinematics as K
from veloce_pin.sim.trajectories import SCENARIOS, reference_trajectory, scenario_params


@pytest.mark.parametrize("scenario, acc", [(1, 1.2), (2, 13.3)])
def test_peak_acceleration_matches_paper(params, scenario, acc):
    tr = reference_trajectory(params, scenario)
    assert tr.peak_translational_acceleration_m_s2() == pytest.approx(acc, rel=0.05)
    assert tr.meta["segment_duration_s"] == SCENARIOS[scenario]["segment_duration_s"]


@pytest.mark.parametrize("scenario", [1, 2])
def test_analytic_derivatives_consistent(params, scenario):
    tr = reference_trajectory(params, scenario, dt_s=1e-4)
    from scipy.integrate import cumulative_trapezoid
    for a, b in ((tr.X, tr.Xd), (tr.Xd, tr.Xdd)):
        integral = a[0] + cumulative_trapezoid(b, tr.t_s, axis=0, initial=0.0)
        # the trapezoid rule is O(dt^2): at dt = 1e-4 s a wrong derivative would miss by >> 1e-5
        assert np.max(np.abs(integral - a)) <= 1e-5 * np.max(np.abs(a - a[0]))
    # rest to rest, closed path, rotation included, reachable and well conditioned
    assert np.allclose(tr.Xd[[0, -1]], 0) and np.allclose(tr.X[0], tr.X[-1])
    assert np.ptp(tr.X[:, 3]) > 0.5
    assert np.max(K.condition_number(params, tr.X)) < 10


def test_scenario_payload(params):
    assert scenario_params(params, 2).inertia.payload_kg == pytest.approx(0.2)
    assert scenario_params(params, 1).inertia.payload_kg == 0.0
