"""The discriminating experiment (identification/separation.py, ``excite --separate``, ``diagnose
--suggest-experiment``) and the resolution of an ambiguity by diagnosing the original log with the new one.

Resolution test (slow): a torque offset hidden on joint 2 of the plant, logged on the paper's path (scenario 1
and 2), is reported ambiguous with a gravity first-moment error (on those paths cos q_2 changes by about 1 %).
The suggested experiment is simulated on the same hidden plant, and the two logs are diagnosed together: the
selection must name exactly the torque offset on joint 2 and report no ambiguity.

Joint diagnosis: the VELOCE workflow on both logs (``run_diagnosis([LOG1, LOG2], model)``, the CLI's
``veloce-pin diagnose LOG1 LOG2 --model``): each log a segment (filtered, split and parallel-filtered on its own),
each log's nominal torque with its own scenario payload (scenario 2's in its log's samples only).

Scenario 2 used to name two phantom actuator inertias beside the offset (0.0027 / 0.0025 kg m^2, also with nothing
hidden): the cubic fit's q'' is attenuated at the fast path's 4.4 / 8.9 Hz harmonics while the smoothed torque is
not; the diagnosis now takes q'' from a degree-4 fit (test_cubic_filter_apparent_inertia_on_the_fast_path).

Tolerances, fixed before the runs: before, the smallest principal angle between the two signatures on the
paper's paths < 2 deg; after, on the designed trajectory >= the target angle (TARGET_ANGLE_DEG); the joint
diagnosis names exactly {torque_offset on joint 2}, no ambiguity group, tau_0 within 10 % of the truth.
"""
import json
import math

import numpy as np
import pytest

from veloce_pin.cli import main
from veloce_pin.diagnosis import veloce as vm
from veloce_pin.exceptions import ArgumentError
from veloce_pin.identification.separation import (
    TARGET_ANGLE_DEG,
    SeparationPair,
    design_separating_trajectory,
    distinguishability,
    principal_angles_deg,
)
from veloce_pin.params import default_params
from veloce_pin.sim import experiment
from veloce_pin.sim.plant import plant_config
from veloce_pin.sim.trajectories import read_trajectory_csv, reference_trajectory

P0 = default_params()
D0 = P0.friction.offset_Nm.tolist()
NOISE = {"torque_std": 0.03, "seed": 3}
LACKS_OFFSET_2 = {"friction": {"offset_Nm": [D0[0], 0.0, D0[2], D0[3]]}}


def test_principal_angles_hand_values():
    t = np.linspace(0, 1, 200)
    a = np.ones((200, 1))
    b = np.column_stack([np.cos(0.3 * np.sin(2 * np.pi * t))])
    c = np.column_stack([np.sin(2 * np.pi * t)])
    assert principal_angles_deg(a, a)[0] == pytest.approx(0.0, abs=1e-6)
    assert principal_angles_deg(a, c)[0] == pytest.approx(90.0, abs=1e-6)  # zero-mean sine orthogonal to a constant
    small = principal_angles_deg(a, b)[0]
    assert 0.5 < small < 5.0  # cos of a small oscillation is nearly constant
    # projecting out the constant leaves b's variation, orthogonal to the constant's (nothing of a is left)
    assert principal_angles_deg(b, c, O=a).size in (0, 1)


def test_distinguishability_on_paper_paths_is_small():
    ref = reference_trajectory(P0, 1)
    sl = slice(0, None, 10)
    d = distinguishability(P0, ref.t_s[sl], ref.X[sl], ref.Xd[sl], ref.Xdd[sl],
                           [SeparationPair("torque_offset", "gravity_moment", (2,))])
    assert d[0]["theta_min_deg"] < 2.0


def _filter_inertia_slope(acceleration_degree):
    """Per joint: slope [kg m^2] of the filtered residual (tau_f - nominal) on q''_f, on the EXACT scenario-2 motion
    with the plant's exact torque (reduced model of the default plant), samples with |q'_f| > 0.05 rad/s."""
    from veloce_pin.dynamics import reduced
    from veloce_pin.measurement.logs import Log
    from veloce_pin.measurement.signals import prepare_signals
    from veloce_pin.sim.reduced import reduced_model_from_plant
    from veloce_pin.sim.trajectories import SCENARIOS, scenario_params

    ref = reference_trajectory(scenario_params(P0, 2), 2)
    m = reduced_model_from_plant(plant_config({}, source="default plant").with_payload(SCENARIOS[2]["payload_kg"]))
    A, b, q, qd = reduced.mass_and_bias(m, ref.X, ref.Xd)
    tau = np.einsum("nij,nj->ni", A, ref.Xdd) + b + reduced.disturbance_torque(m.drive, q, qd)
    log = Log(t_s=ref.t_s.copy(), q_rad=q, tau_Nm=tau, meta={"robot": "VELOCE", "scenario": 2})
    sig = prepare_signals(log, "diagnosis", window_s=0.05, degree=3, acceleration_degree=acceleration_degree)
    r = sig.tau_Nm - vm.VeloceModel(P0).for_log(log).nominal_torque(sig)
    out = []
    for j in range(4):
        k = np.abs(sig.dq_rad_s[:, j]) > 0.05
        a = sig.ddq_rad_s2[k, j]
        out.append(float(a @ r[k, j] / (a @ a)))
    return np.array(out)


@pytest.mark.slow
def test_cubic_filter_apparent_inertia_on_the_fast_path():
    """Why the diagnosis takes q'' from a degree-4 fit: on the exact scenario-2 motion and torque, the second
    derivative of the cubic fit (window 0.05 s) leaves a q''-shaped residual (an apparent actuator inertia on every
    joint), the diagnosis preset's degree-4 q'' does not."""
    cubic = _filter_inertia_slope(3)
    assert np.all(cubic > 0.0015), cubic  # measured 0.0022-0.0027 kg m^2
    assert np.all(np.abs(_filter_inertia_slope(None)) < 0.0005)  # the preset's; rotor inertia 0.0041


def test_bad_effect_name_is_argument_error():
    with pytest.raises(ArgumentError, match="unknown effect"):
        design_separating_trajectory([SeparationPair("torque_ofset", "gravity_moment", (2,))], P0)
    with pytest.raises(ArgumentError, match="1..4"):
        design_separating_trajectory([SeparationPair("torque_offset", "gravity_moment", (5,))], P0)
    with pytest.raises(ArgumentError, match="two different"):
        design_separating_trajectory([SeparationPair("torque_offset", "torque_offset", (2,))], P0)
    with pytest.raises(ArgumentError, match="distinct"):
        design_separating_trajectory([SeparationPair("torque_offset", "gravity_moment", (2, 2))], P0)
    # projecting out one of the two effects leaves nothing of it to separate (the angle came out 90 deg)
    with pytest.raises(ArgumentError, match="one of the effects to separate"):
        design_separating_trajectory([SeparationPair("torque_offset", "gravity_moment", (2,))], P0,
                                     [("gravity_moment", (1, 2))])
    with pytest.raises(ArgumentError, match="durations_s"):
        design_separating_trajectory([SeparationPair("torque_offset", "gravity_moment", (2,))], P0, durations_s=())


@pytest.mark.slow
def test_excite_separate_cli(tmp_path, capsys):
    out = tmp_path / "sep.csv"
    assert main(["excite", "--separate", "torque_offset", "gravity_moment", "--joints", "2", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "smallest principal angle" in text
    tr = read_trajectory_csv(out)
    assert tr.t_s[-1] <= 6.0 + 1e-9
    # a --duration given is the duration designed (it used to be ignored for the 2-4-6 s ladder)
    assert main(["excite", "--separate", "torque_offset", "gravity_moment", "--joints", "2", "--duration", "4",
                 "--max-iter", "5", "--json", "--out", str(out)]) == 0
    j = json.loads(capsys.readouterr().out)
    assert [t["duration_s"] for t in j["tried"]] == [4.0]
    assert read_trajectory_csv(out).t_s[-1] == pytest.approx(4.0, abs=0.01)


def _run(traj_or_scenario, over=LACKS_OFFSET_2):
    cfg = plant_config({"noise": NOISE}, source="hidden offset joint 2")
    pm = P0.with_overrides(over, origin="model lacking the joint-2 offset")
    if isinstance(traj_or_scenario, int):
        rr = experiment.run("ex-pdff-2", scenario=traj_or_scenario, plant=cfg, model_params=pm)
    else:
        rr = experiment.run("ex-pdff-2", trajectory=traj_or_scenario, plant=cfg, model_params=pm)
    assert not rr.saturated
    return rr.log, pm


def _joint_selection(logs, model):
    """The joint diagnosis of ``logs`` (module doc): the review of the VELOCE workflow on all of them."""
    return vm.run_diagnosis(list(logs), model, simulate=False, bias_correction=False).result.review


@pytest.fixture(scope="module")
def resolved():
    out = {}
    for sc in (1, 2):
        log, pm = _run(sc)
        model = vm.VeloceModel(pm)
        d = vm.run_diagnosis(log, model, simulate=False, bias_correction=False).to_json()
        groups = d["ambiguities"]
        pairs = [SeparationPair(g["accepted"], r, tuple(g["joints"])) for g in groups for r in g["candidates"][1:]]
        sep = design_separating_trajectory(pairs, pm) if pairs else None
        rev = _joint_selection([log, _run(sep.trajectory)[0]], model) if sep else None
        out[sc] = (d, sep, rev)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("scenario", [1, 2])
def test_offset_ambiguity_reported_then_resolved(resolved, scenario):
    d, sep, rev = resolved[scenario]
    named = {(e["name"], tuple(e["joints"])) for e in d["effects"]}
    truth = ("torque_offset", (2,))
    groups = d["ambiguities"]
    # named exactly, or reported ambiguous with the truth among the candidates
    assert named == {truth} or any(truth[0] in g["candidates"] and g["joints"] == [2] for g in groups), (named, groups)
    assert groups, "on the paper's path the offset and the gravity moment of joint 2 are collinear: must be reported"
    assert sep is not None
    for name, dd in sep.before.items():
        assert all(x["theta_min_deg"] < 2.0 for x in dd), (name, dd)
    assert min(x["theta_min_deg"] for x in sep.after) >= TARGET_ANGLE_DEG
    joint = {(c.effect.name, c.joints) for c in rev.selection.selected}
    assert joint == {("torque_offset", (1,))}, [c.label for c in rev.selection.selected]
    assert not rev.groups, [g.line() for g in rev.groups]
    k = [i for i, c in enumerate(rev.selection.selected) if c.effect.name == "torque_offset"][0]
    assert math.isclose(rev.selection.theta[k][0], D0[1], rel_tol=0.10)
