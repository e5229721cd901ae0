"""The paper's experiments in simulation. Each scenario run simulates the exact closed-chain dynamics
(experiment.run's default engine, the reduced one)."""

import numpy as np
import pytest

from veloce_pin.sim import experiment
from veloce_pin.measurement.logs import read_log, write_log
from veloce_pin.sim.plant import plant_config

CONTROLLERS = ("pdff", "ex-pdff-1", "ex-pdff-2")
EXACT_ENCODERS = {"noise": {"encoder_counts_per_rev": 0}}
FRICTION_FREE = {"friction": {"coulomb": [0] * 4, "viscous": [0] * 4, "offset": [0] * 4, "stribeck": {"static": [0] * 4}},
                 **EXACT_ENCODERS}


@pytest.fixture(scope="module")
def default_runs():
    """Both scenarios, the three controllers, consistent convention, built-in plant (quantised encoders)."""
    return {(sc, c): experiment.run(c, scenario=sc) for sc in (1, 2) for c in CONTROLLERS}


@pytest.mark.slow
@pytest.mark.parametrize("scenario", [1, 2])
def test_ex_pdff_2_beats_both_others(default_runs, scenario):
    r = {c: default_runs[(scenario, c)] for c in CONTROLLERS}
    for metric in ("rmset_cm", "rmser_deg"):
        assert getattr(r["ex-pdff-2"], metric) < getattr(r["ex-pdff-1"], metric)
        assert getattr(r["ex-pdff-2"], metric) < getattr(r["pdff"], metric)
    # errors of the paper's order: hundredths of a mm, tenths of a degree
    for c in CONTROLLERS:
        assert 1e-4 < r[c].rmset_cm < 0.1 and 0.01 < r[c].rmser_deg < 5


@pytest.mark.slow
@pytest.mark.parametrize("scenario", [1, 2])
def test_closure_drift_and_clean_outputs(default_runs, scenario):
    for c in CONTROLLERS:
        r = default_runs[(scenario, c)]
        assert r.max_drift_m <= 1e-9 and r.max_closure_gap_m <= 1e-9
        assert np.all(np.isfinite(r.log.q_rad)) and np.all(np.isfinite(r.log.tau_Nm))
        assert not r.saturated and r.max_abs_torque_Nm < 127


@pytest.mark.slow
@pytest.mark.parametrize("scenario", [1, 2])
def test_ex_pdff_1_compensates_the_rotor(scenario):
    """Ex-PDFF I adds J q'' + B q'. On a friction-free plant with exact encoders and point-mass rods
    (the rigid-body structure of (7) exact) that is all PDFF misses, and Ex-PDFF I must cut the error
    by more than half. (With uniform rods the rods' own inertia stays uncompensated by both and
    dominates: measured 8.8 -> 8.6 um in scenario 2.)"""
    cfg = plant_config({**FRICTION_FREE, "forearm": "point-mass"})
    pd, ex1 = (experiment.run(c, scenario=scenario, plant=cfg) for c in ("pdff", "ex-pdff-1"))
    assert ex1.rmset_cm < 0.5 * pd.rmset_cm


@pytest.mark.slow
def test_as_published_double_count_hurts():
    """J = 0.0126 kg m^2 (as published) counts the rear arm twice: on a friction-free plant with exact
    encoders, Ex-PDFF I as published tracks worse than in the consistent convention."""
    cfg = plant_config(FRICTION_FREE)
    cons = experiment.run("ex-pdff-1", scenario=2, plant=cfg, convention="consistent")
    publ = experiment.run("ex-pdff-1", scenario=2, plant=cfg, convention="as-published")
    assert publ.rmset_cm > 2 * cons.rmset_cm


def test_log_round_trip_and_metrics(tmp_path):
    r = experiment.run("pdff", scenario=2)
    f = tmp_path / "log.csv"
    write_log(f, r.log)
    back = read_log(f)
    np.testing.assert_allclose(back.q_rad, r.log.q_rad, rtol=0, atol=1e-15)
    assert back.meta["controller"] == "pdff" and back.meta["kp_Nm_rad"] == 4000
    rmset, rmser = experiment.rms_errors(r.error)
    assert rmset == r.rmset_cm and rmser == r.rmser_deg
    e = r.error
    assert rmset == pytest.approx(100 * np.sqrt(np.mean(e[:, 0] ** 2 + e[:, 1] ** 2 + e[:, 2] ** 2)))


def test_unknown_controller_and_bad_trajectory():
    with pytest.raises(ValueError, match="unknown controller"):
        experiment.run("lqr", scenario=1)
    with pytest.raises(ValueError, match="scenario"):
        experiment.run("pd", scenario=3)
