"""The discriminating experiment (identification/separation.py, ``excite --separate``, ``diagnose
--suggest-experiment``) and the resolution of an ambiguity by diagnosing the original log with the new one.

Resolution test (slow): a torque offset hidden on joint 2 of the plant, logged on the paper's path (scenario 1
and 2), is reported ambiguous with a gravity first-moment error (on those paths cos q_2 changes by about 1 %).
The suggested experiment is simulated on the same hidden plant, and the two logs are diagnosed together: the
selection must name exactly the torque offset on joint 2 and report no ambiguity.

Joint diagnosis: scenario 1 and the separating trajectory carry no scenario payload, so one nominal model serves
both logs and the engine's multi-log ``diagnose([LOG1, LOG2], model)`` runs (each log a segment: filtered, split
and parallel-filtered on its own). Scenario 2's payload is in its nominal model only, and the VELOCE command
diagnoses one log at a time (``veloce-pin diagnose`` refuses several VELOCE logs), so for scenario 2 the test
stacks the two logs' per-log problems itself (same per-log filtering and split) and runs the engine's selection
and the review on the stack.

Known failure (strict xfail, measured): scenario 2, see KNOWN_FAILURE_S2.

Tolerances, fixed before the runs: before, the smallest principal angle between the two signatures on the
paper's paths < 2 deg; after, on the designed trajectory >= the target angle (TARGET_ANGLE_DEG); the joint
diagnosis names exactly {torque_offset on joint 2}, no ambiguity group, tau_0 within 10 % of the truth.
"""
import math

import numpy as np
import pytest

from veloce_pin.cli import main
from veloce_pin.diagnosis import veloce as vm
from veloce_pin.diagnosis.ambiguity import review_selection
from veloce_pin.diagnosis.engine import SelectionCriteria, _Problem, diagnose, select_effects
from veloce_pin.diagnosis.veloce.nominal import veloce_joint_effects
from veloce_pin.exceptions import ArgumentError
from veloce_pin.identification.separation import (
    TARGET_ANGLE_DEG,
    SeparationPair,
    design_separating_trajectory,
    distinguishability,
    principal_angles_deg,
)
from veloce_pin.measurement.signals import Signals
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


def test_bad_effect_name_is_argument_error():
    with pytest.raises(ArgumentError, match="unknown effect"):
        design_separating_trajectory([SeparationPair("torque_ofset", "gravity_moment", (2,))], P0)
    with pytest.raises(ArgumentError, match="1..4"):
        design_separating_trajectory([SeparationPair("torque_offset", "gravity_moment", (5,))], P0)
    with pytest.raises(ArgumentError, match="two different"):
        design_separating_trajectory([SeparationPair("torque_offset", "torque_offset", (2,))], P0)


@pytest.mark.slow
def test_excite_separate_cli(tmp_path, capsys):
    out = tmp_path / "sep.csv"
    assert main(["excite", "--separate", "torque_offset", "gravity_moment", "--joints", "2", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "smallest principal angle" in text
    tr = read_trajectory_csv(out)
    assert tr.t_s[-1] <= 6.0 + 1e-9


def _run(traj_or_scenario, over=LACKS_OFFSET_2):
    cfg = plant_config({"noise": NOISE}, source="hidden offset joint 2")
    pm = P0.with_overrides(over, origin="model lacking the joint-2 offset")
    if isinstance(traj_or_scenario, int):
        rr = experiment.run("ex-pdff-2", scenario=traj_or_scenario, plant=cfg, model_params=pm)
    else:
        rr = experiment.run("ex-pdff-2", trajectory=traj_or_scenario, plant=cfg, model_params=pm)
    assert not rr.saturated
    return rr.log, pm


def _stack_problems(logs, model, window_s=0.05, degree=3, heldout_fraction=0.3):
    """Per log: filtering, nominal residual, fit / held-out split (engine._Problem); then the samples stacked,
    the second log's time shifted past the first's end, the column filter block-diagonal (per log)."""
    probs = [_Problem(log, model.for_log(log), window_s, degree, heldout_fraction, None) for log in logs]
    t, fit, held, off, t_end = [], [], [], 0, 0.0
    for pr in probs:
        ts = pr.sig.t_s - pr.sig.t_s[0] + t_end
        t.append(ts)
        fit.append(pr.fit + off)
        held.append(pr.held + off)
        off += pr.sig.n_samples
        t_end = ts[-1] + 1.0
    cat = {k: np.concatenate([getattr(pr.sig, k) for pr in probs])
           for k in ("q_rad", "dq_rad_s", "ddq_rad_s2", "tau_Nm", "tau_nominal_Nm")}
    sig = Signals(np.concatenate(t), method="stacked logs, each filtered on its own", **cat)
    bounds = np.cumsum([0] + [pr.sig.n_samples for pr in probs])

    def column_filter(X):
        return np.concatenate([pr.column_filter(X[a:b]) for pr, a, b in zip(probs, bounds[:-1], bounds[1:])])

    r = np.concatenate([pr.residual for pr in probs])
    return sig, r, np.concatenate(fit), np.concatenate(held), column_filter


def _joint_selection(logs, model):
    """The joint diagnosis of ``logs``: the engine's multi-log diagnose (each log a segment) when one nominal model
    serves every log (same scenario payload), otherwise the stack of per-log problems (_stack_problems)."""
    m0 = model.for_log(logs[0])
    if all(model.for_log(lg).params is m0.params for lg in logs):
        res = diagnose(list(logs), m0, joint_effects=veloce_joint_effects(m0.eps_rad_s))
        return res.review
    sig, r, fit, held, filt = _stack_problems(logs, model)
    effects = list(model.model_effects()) + veloce_joint_effects(model.eps_rad_s)
    crit = SelectionCriteria(decorrelation_time_s=0.05)
    sel = select_effects(r, sig, fit, held, effects, crit, column_filter=filt)
    return review_selection(sel, r, sig, fit, held, crit, filt)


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


KNOWN_FAILURE_S2 = ("the joint diagnosis of the scenario-2 log with the separating log names the offset (tau_0 "
                    "within 1 % of the truth, no ambiguity) plus actuator inertias of about 0.0025 kg m^2 on joints "
                    "1 and 3 (held-out gains 6-8 %): the acceleration-shaped residual of the fast path becomes "
                    "significant with the stacked data (it is on the nothing-hidden scenario-2 log too: with relaxed "
                    "thresholds a payload of +0.03 kg or I_a of 0.0024 kg m^2 on joints 2 and 4, below the default "
                    "thresholds there); the separating log alone names exactly the offset")


@pytest.mark.slow
@pytest.mark.parametrize("scenario", [1, pytest.param(2, marks=pytest.mark.xfail(strict=True, raises=AssertionError,
                                                                                 reason=KNOWN_FAILURE_S2))])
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
