"""Bad arguments to the public simulation API: one package exception naming the argument, never a raw numpy /
Python error, a huge allocation or a silently NaN result; and valid calls still work."""

import math

import numpy as np
import pytest

from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.robot.kinematics import home_pose
from veloce_pin.sim import control as C
from veloce_pin.sim import experiment as E
from veloce_pin.sim import trajectories as T
from veloce_pin.sim.plant import DriveInterface, Plant, load_plant_file

NAN = float("nan")
#: control period of the default parameters [s]
DT_S = 1e-3


def _raises(exc, match, fn):
    with pytest.raises(exc, match=match):
        fn()


@pytest.fixture(scope="module")
def home(params):
    return home_pose(params)


def _at_rest(X0, t_s):
    """A trajectory at rest at the pose X0 [m, m, m, rad], sampled at ``t_s`` [s]."""
    t_s = np.asarray(t_s, dtype=float)
    X = np.tile(X0, (t_s.size, 1))
    return T.Trajectory(t_s, X, np.zeros_like(X), np.zeros_like(X))


# --- trajectory builders ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("dt_s", [0.0, -1e-3, NAN, math.inf])
def test_reference_trajectory_refuses_bad_dt(params, dt_s):
    _raises(ArgumentError, r"dt_s must be a finite number > 0 \[s\]", lambda: T.reference_trajectory(params, 1, dt_s))


def test_reference_trajectory_refuses_a_huge_sample_count(params):
    _raises(ArgumentError, "dt_s.*MAX_TRAJECTORY_SAMPLES", lambda: T.reference_trajectory(params, 1, dt_s=1e-9))


@pytest.mark.parametrize("rest_s", [-1.0, NAN])
def test_reference_trajectory_refuses_bad_rest(params, rest_s):
    _raises(ArgumentError, r"rest_s must be a finite number >= 0 \[s\]",
            lambda: T.reference_trajectory(params, 1, rest_s=rest_s))


@pytest.mark.parametrize("duration_s", [0.0, -0.5, NAN])
def test_point_to_point_refuses_bad_segment_duration(home, duration_s):
    _raises(ArgumentError, r"segment_duration_s must be a finite number > 0 \[s\]",
            lambda: T.point_to_point(np.tile(home, (3, 1)), duration_s))


@pytest.mark.parametrize("W", [np.zeros((3, 3)), np.zeros((1, 4)), np.zeros((0, 4)), np.full((3, 4), NAN)])
def test_point_to_point_refuses_bad_waypoints(W):
    _raises(ArgumentError, "waypoints", lambda: T.point_to_point(W, 0.5))


@pytest.mark.parametrize("kw, match", [({"segment_duration_s": 0.0}, "segment_duration_s"),
                                        ({"dt_s": 0.0}, "dt_s")])
def test_exciting_trajectory_refuses_bad_durations(params, kw, match):
    _raises(ArgumentError, match, lambda: T.exciting_trajectory(params, **kw))


@pytest.mark.parametrize("dt_s", [0.0, NAN])
def test_low_speed_trajectory_refuses_bad_dt(params, dt_s):
    _raises(ArgumentError, "dt_s", lambda: T.low_speed_trajectory(params, dt_s=dt_s))


@pytest.mark.parametrize("levels", [["a"], [], [math.inf], [0.0], 0.1])
def test_low_speed_trajectory_refuses_bad_levels(params, levels):
    _raises(ArgumentError, "levels_rad_s", lambda: T.low_speed_trajectory(params, levels))


def test_quintic_refuses_a_zero_duration():
    _raises(ArgumentError, "T must be a finite number > 0", lambda: T.quintic(np.zeros(3), 0.0))


def test_valid_builders_still_work(params):
    traj = T.reference_trajectory(params, 1)
    assert np.allclose(np.diff(traj.t_s), DT_S) and np.isfinite(traj.X).all()
    traj = T.exciting_trajectory(params, 0.5)
    assert np.isfinite(traj.Xdd).all()
    T.check_trajectory(traj, DT_S)


# --- the experiment runner ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [0, 1, 2])
def test_run_refuses_too_few_samples(home, n):
    _raises(DataError, "trajectory has .* samples.*MIN_TRAJECTORY_SAMPLES",
            lambda: E.run("pd", trajectory=_at_rest(home, np.arange(n) * DT_S)))


def test_run_refuses_mismatched_lengths(home):
    t = np.arange(50) * DT_S
    X = np.tile(home, (10, 1))
    _raises(ArgumentError, r"trajectory\.X has shape \(10, 4\); expected \(50, 4\)",
            lambda: E.run("pd", trajectory=T.Trajectory(t, X, 0 * X, 0 * X)))


def test_run_refuses_a_gap_in_time(home):
    t = np.arange(50) * DT_S
    t[10:] += 0.5
    _raises(DataError, r"trajectory\.t_s: time step 0\.501 s between samples 9 and 10",
            lambda: E.run("pd", trajectory=_at_rest(home, t)))


def test_run_refuses_another_period(home):
    _raises(DataError, r"trajectory\.t_s.*every step must be 0\.001 s",
            lambda: E.run("pd", trajectory=_at_rest(home, np.arange(50) * 0.01)))


def test_run_refuses_a_non_finite_trajectory(home):
    traj = _at_rest(home, np.arange(50) * DT_S)
    traj.Xd[3, 0] = NAN
    _raises(DataError, r"trajectory\.Xd has a non-finite value at sample 3", lambda: E.run("pdff", trajectory=traj))


def test_run_refuses_a_dict_plant():
    _raises(ArgumentError, "plant must be a PlantConfig.*got dict", lambda: E.run("pd", plant={"payload_kg": 0.1}))


def test_run_refuses_a_path_as_model_params():
    _raises(ArgumentError, "model_params must be a VeloceParams.*'p.yaml'", lambda: E.run("pd", model_params="p.yaml"))


def test_run_refuses_an_unknown_convention():
    _raises(ArgumentError, "unknown model convention 'foo'", lambda: E.run("pdff", convention="foo"))


def test_feedforward_table_refuses_an_unknown_convention(params):
    _raises(ArgumentError, "convention 'foo'",
            lambda: C.feedforward_table(params, "pd", T.reference_trajectory(params, 1), "foo"))


@pytest.mark.parametrize("error, exc, match", [(np.zeros((0, 4)), DataError, "error has 0 samples"),
                                                (np.full((3, 4), NAN), DataError, "error has a non-finite"),
                                                (np.zeros((3, 3)), ArgumentError, r"error must have shape \(N, 4\)")])
def test_rms_errors_refuses_bad_errors(error, exc, match):
    _raises(exc, match, lambda: E.rms_errors(error))


def test_valid_run_still_works(home):
    r = E.run("pd", trajectory=_at_rest(home, np.arange(20) * DT_S))
    assert math.isfinite(r.rmset_cm) and math.isfinite(r.rmser_deg) and len(r.log.t_s) == 20


# --- plant and controller -----------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def plant():
    return Plant(load_plant_file(None))


@pytest.mark.parametrize("dt_s", [0.0, -1e-3, NAN, math.inf])
def test_plant_step_refuses_bad_dt(plant, home, dt_s):
    _raises(ArgumentError, r"dt_s must be a finite number > 0 \[s\]",
            lambda: plant.step(plant.initial_state(home), np.zeros(4), dt_s))


def test_plant_step_refuses_a_torque_of_wrong_shape(plant, home):
    _raises(ArgumentError, r"tau_cmd must have shape \(4,\) \[N m\]",
            lambda: plant.step(plant.initial_state(home), np.zeros(3), DT_S))


def test_drive_interface_refuses_a_torque_of_wrong_shape():
    _raises(ArgumentError, "tau_cmd", lambda: DriveInterface(load_plant_file(None)).applied_torque(np.zeros(5), 0.0))


def test_valid_plant_step_still_works(plant, home):
    s, tau, sat = plant.step(plant.initial_state(home), np.zeros(4), DT_S)
    assert math.isclose(s.t_s, DT_S) and np.isfinite(s.q).all() and not sat


@pytest.mark.parametrize("period_s", [0.0, -1e-3, NAN])
def test_pd_feedforward_refuses_a_bad_period(params, period_s):
    ref = C.joint_reference(params, T.reference_trajectory(params, 1))
    _raises(ArgumentError, r"period_s must be a finite number > 0 \[s\]",
            lambda: C.PDFeedforward(4000, 6, period_s, ref, np.zeros_like(ref.q)))


def test_pd_feedforward_refuses_a_feedforward_of_wrong_length(params):
    ref = C.joint_reference(params, T.reference_trajectory(params, 1))
    _raises(ArgumentError, "ff_Nm has shape", lambda: C.PDFeedforward(4000, 6, DT_S, ref, np.zeros((10, 4))))
