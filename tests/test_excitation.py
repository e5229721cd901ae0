"""Exciting trajectory design (veloce_pin.identification.excitation): rest at both ends, derivatives, constraints
re-checked on the fine grid, condition number of the base regressor against the paper's path."""

import numpy as np
import pytest
import scipy.linalg

from veloce_pin.dynamics import models
from veloce_pin.dynamics import regressors as R
from veloce_pin.dynamics.symbolic import evaluate
from veloce_pin.identification import excitation as E
from veloce_pin.params import default_params
from veloce_pin.robot import kinematics as K
from veloce_pin.sim.trajectories import read_trajectory_csv, reference_trajectory


@pytest.fixture(scope="module")
def p():
    return default_params()


@pytest.fixture(scope="module")
def design(p):
    # short design for the tests (4 s, 1.5 Hz -> 6 harmonics)
    return E.design_exciting_trajectory(p, 4.0, n_grid=120, max_iter=80, seed=1)


def _reference_condition_number(p, traj, step=10):
    """The figure E.regressor_condition_number reports, computed here by another route: the base columns of
    the regressor Y stacked over every ``step``-th sample, scaled by an explicit diagonal matrix D^-1 of the
    inverse column norms, and cond = sigma_max / sigma_min from scipy's singular values."""
    base = R.base_parameters(p)
    Y, _ = evaluate(R.regressor_function(p), traj.X[::step], traj.Xd[::step], traj.Xdd[::step])
    W = np.asarray(Y)[..., list(base.independent)].reshape(-1, base.rank)
    s = scipy.linalg.svdvals(W @ np.diag(1.0 / np.sqrt(np.sum(W * W, axis=0))))
    return float(s[0] / s[-1])


def test_null_space_gives_rest_at_both_ends(p):
    rng = np.random.default_rng(0)
    H, T = 7, 5.0
    N = E.rest_null_space(H)
    assert N.shape == (2 * H, 2 * H - 2)
    assert np.allclose(N.T @ N, np.eye(2 * H - 2), atol=1e-12)
    c = N @ rng.normal(size=(2 * H - 2, 4)) * 0.02
    s = E.FourierSeries(T, K.home_pose(p), c[:H].T, c[H:].T)
    X, Xd, Xdd = s.sample(np.array([0.0, T]))
    assert np.max(np.abs(X - K.home_pose(p))) < 1e-15 + 1e-13
    assert np.max(np.abs(Xd)) < 1e-13 and np.max(np.abs(Xdd)) < 1e-12


def test_series_derivatives_against_finite_differences(p):
    rng = np.random.default_rng(1)
    H, T, h = 5, 3.0, 1e-5
    c = rng.normal(size=(4, 2 * H)) * 0.01
    s = E.FourierSeries(T, K.home_pose(p), c[:, :H], c[:, H:])
    t = rng.uniform(0, T, 20)
    X, Xd, Xdd = s.sample(t)
    Xp, Xdp, _ = s.sample(t + h)
    Xm, Xdm, _ = s.sample(t - h)
    assert np.max(np.abs((Xp - Xm) / (2 * h) - Xd)) < 1e-8
    assert np.max(np.abs((Xdp - Xdm) / (2 * h) - Xdd)) < 1e-7


@pytest.mark.slow
def test_design_is_feasible_on_the_fine_grid(p, design):
    tr = design.trajectory
    assert tr.t_s[1] - tr.t_s[0] == pytest.approx(p.control.period_s)
    assert tr.duration_s == pytest.approx(4.0)
    # rest at both ends
    assert np.max(np.abs(tr.Xd[[0, -1]])) < 1e-12 and np.max(np.abs(tr.Xdd[[0, -1]])) < 1e-11
    assert np.allclose(tr.X[[0, -1]], K.home_pose(p), atol=1e-12)
    q, qd, _, _, _ = K.joint_motion(p, tr.X, tr.Xd, tr.Xdd)  # raises if unreachable anywhere
    vmax = p.actuator.max_speed_rpm * 2 * np.pi / 60
    assert np.max(np.abs(qd)) <= vmax
    assert np.max(np.abs(models.gamma2(p, tr.X, tr.Xd, tr.Xdd))) <= 0.5 * p.actuator.peak_torque_Nm
    assert design.max_jm_condition_number <= 20.0
    assert design.min_reach_margin >= 0.05 - 1e-3
    excursion = np.max(np.abs(tr.X - K.home_pose(p)), axis=0)  # per coordinate [m, m, m, rad]
    assert design.solver["box"] == pytest.approx(list(E.DEFAULT_BOX))  # the box below is the one the solver used
    assert np.all(excursion > 0)  # every coordinate is excited
    assert np.all(excursion <= np.array(E.DEFAULT_BOX) * 1.01)


@pytest.mark.slow
def test_optimisation_improves_conditioning_and_beats_the_paper_path(p, design):
    assert design.condition_number < 0.5 * design.initial_condition_number
    assert design.condition_number < 100.0
    # the paper's reference path (scenario 1) is far worse for the same 23 base parameters
    assert design.reference_condition_number > 5 * design.condition_number
    reference = _reference_condition_number(p, reference_trajectory(p, 1))
    assert design.reference_condition_number == pytest.approx(reference, rel=1e-12)
    assert design.condition_number == pytest.approx(_reference_condition_number(p, design.trajectory), rel=1e-12)


def test_scaled_condition_number_is_unit_free():
    rng = np.random.default_rng(2)
    W = rng.normal(size=(200, 5))
    assert E.scaled_condition_number(W * np.array([1e-4, 1, 1e3, 2, 7])) == pytest.approx(E.scaled_condition_number(W),
                                                                                          rel=1e-10)
    W[:, 2] = 0
    assert E.scaled_condition_number(W) == np.inf


@pytest.mark.slow
def test_excite_command_writes_a_readable_trajectory(tmp_path, capsys):
    from veloce_pin.cli import main
    out = tmp_path / "traj.csv"
    rc = main(["excite", "--duration", "2", "--max-iter", "20", "--out", str(out), "--json"])
    assert rc == 0
    import json
    d = json.loads(capsys.readouterr().out)
    tr = read_trajectory_csv(out)
    assert tr.duration_s == pytest.approx(2.0) and tr.X.shape == (2001, 4)
    assert d["condition_number"] == pytest.approx(_reference_condition_number(default_params(), tr), rel=1e-6)
    assert d["reference_path_condition_number"] > d["condition_number"]
