"""Model (7) vs full closed-chain dynamics: point-mass agreement <= 1e-8, uniform-rod gap reported."""

import json
import subprocess
import sys

import numpy as np
import pytest

from veloce_pin.reporting.audit import compare_models


@pytest.mark.parametrize("scenario", [1, 2])
def test_point_mass_full_model_equals_model7(params, scenario):
    r = compare_models(params, forearm="point-mass", scenario=scenario, n_random=200, seed=scenario,
                       trajectory_stride=3 if scenario == 1 else 1)
    assert r["sets"]["random"]["n_samples"] == 200
    assert r["sets"]["trajectory"]["n_samples"] > 500
    assert r["max_rel_err"] <= 1e-8, r["max_rel_err"]
    assert r["sets"]["trajectory"]["max_rel_err"] <= 1e-8
    assert r["max_abs_tau_full_Nm"] > 0.5  # N m: the comparison is not trivially zero


def test_uniform_rod_gap_is_nonzero_and_of_expected_order(params):
    """A uniform rod has 1/3 of the point-mass rods' transverse inertia about its centre: the models must
    differ, by a few per cent of the torque (the rods are 0.4 kg of the moving mass)."""
    r = compare_models(params, forearm="uniform-rod", scenario=2, n_random=50, seed=0, trajectory_stride=2)
    pj = r["per_joint"]
    assert r["max_rel_err"] > 1e-3 and r["max_rel_err"] < 0.3
    assert all(1e-3 < x < 1.0 for x in pj["rms_abs_err_Nm"])  # N m
    assert all(0.5 < x < 30 for x in pj["max_rel_pct"])
    # rod inertia has no effect at rest: the gap is purely inertial
    from veloce_pin.dynamics import models
    from veloce_pin.robot import closed_chain as cc
    from veloce_pin.robot import kinematics as kin
    robot = cc.load_robot(params, forearm="uniform-rod")
    ws = cc.make_workspace(robot)
    X = kin.home_pose(params) + [0.02, -0.03, 0.04, 0.2]
    tau = cc.inverse_dynamics_cartesian(robot, ws, X, np.zeros(4), np.zeros(4))
    assert np.max(np.abs(tau - models.gamma(params, X, np.zeros(4), np.zeros(4)))) < 1e-12


def test_cli_json(params):
    out = subprocess.run([sys.executable, "-m", "veloce_pin.cli", "compare-models", "--forearm", "uniform-rod",
                          "--scenario", "1", "--n-random", "5", "--stride", "50", "--json"],
                         capture_output=True, text=True, check=True)
    r = json.loads(out.stdout)
    for key in ("max_abs_err_Nm", "rms_abs_err_Nm", "max_rel_err", "per_joint", "settings"):
        assert key in r
    assert len(r["per_joint"]["rms_abs_err_Nm"]) == 4
    assert r["settings"]["forearm"] == "uniform-rod" and r["settings"]["scenario"] == 1


def test_cli_urdf_writes_committed_files(tmp_path):
    import os
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    subprocess.run([sys.executable, "-m", "veloce_pin.cli", "urdf", "--out", str(tmp_path)], check=True,
                   capture_output=True)
    for name in ("veloce.urdf", "veloce_closures.yaml"):
        assert (tmp_path / name).read_text() == open(os.path.join(root, "urdf", name)).read()
