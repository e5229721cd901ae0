"""Stable naming (diagnosis/stability.py): block bootstrap of the forward selection, selection frequencies,
majority naming; the nothing-hidden case names nothing; two repeats of one real motion (KUKA LWR4+)."""
import os
from pathlib import Path

import numpy as np
import pytest

from tests.test_diagnosis_generic import EPS, ZeroModel, _excitation
from veloce_pin.diagnosis.stability import NAMING_THRESHOLD, Bootstrap, _blocks, diagnose_stable
from veloce_pin.measurement.logs import Log

FAST = Bootstrap(n_resamples=10)


def test_blocks_cut_the_time_axis_and_merge_a_short_tail():
    t = np.arange(0, 3.3, 0.01)
    blocks = _blocks(t, np.arange(t.size), 1.0)
    assert len(blocks) == 3  # [0, 1), [1, 2), [2, 3.3): the 0.3 s tail is merged into the last block
    assert np.array_equal(np.concatenate(blocks), np.arange(t.size))


@pytest.mark.slow
def test_hidden_offset_and_friction_named_in_every_resample():
    n = 3
    rng, t, q, dq, ddq = _excitation(n, T=15.0, seed=2)
    tau = np.zeros_like(q)
    tau[:, 0] += 0.4
    tau[:, 2] += 0.8 * np.tanh(dq[:, 2] / EPS)
    tau += rng.normal(0, 0.02, tau.shape)
    res, extra = diagnose_stable(Log(t, q, tau, dq_rad_s=dq), ZeroModel(n), bootstrap=FAST)
    named = {(e["name"], tuple(e["joints"])) for e in res.to_json()["effects"]}
    assert named == {("torque_offset", (1,)), ("coulomb_friction", (3,))}
    freq = {(r["effect"], tuple(r["joints"])): r for r in extra["selection_frequency"]}
    for k in named:
        assert freq[k]["frequency"] >= NAMING_THRESHOLD and freq[k]["named"]
    assert all(r["frequency"] < NAMING_THRESHOLD for r in extra["selection_frequency"] if not r["named"])
    assert extra["bootstrap"]["n_resamples"] == FAST.n_resamples
    # seeded: the same log gives the same frequencies
    _, extra2 = diagnose_stable(Log(t, q, tau, dq_rad_s=dq), ZeroModel(n), bootstrap=FAST)
    assert extra2["selection_frequency"] == extra["selection_frequency"]


def test_nothing_hidden_names_nothing():
    n = 2
    rng, t, q, dq, ddq = _excitation(n, T=15.0, seed=4)
    tau = rng.normal(0, 0.05, q.shape)
    res, extra = diagnose_stable(Log(t, q, tau, dq_rad_s=dq), ZeroModel(n), bootstrap=FAST)
    j = res.to_json()
    assert j["effects"] == [] and extra["active_constraints"] == []
    assert j["residual_rms_after_Nm"] == j["residual_rms_before_Nm"]


def _kuka():
    env = os.environ.get("VELOCE_PIN_SHARED_DATA")
    base = Path(env) if env else Path(__file__).resolve().parents[1].parent / "shared" / "data"
    return base / "kuka-lwr4-flobaroid"


def _kuka_log(i):
    # FloBaRoID .npz read directly (times in UNIX epoch seconds, made relative)
    z = np.load(_kuka() / f"measurements_{i}.npz")
    t = z["times"] - z["times"][0]
    return Log(t, z["positions"], z["torques"], dq_rad_s=z["velocities"])


@pytest.fixture(scope="module")
def kuka_named_sets():
    """Named (effect, joints) sets of KUKA runs 1 and 2, diagnosed separately: (bootstrap, one-shot) per run."""
    if not _kuka().is_dir():
        pytest.skip(f"real KUKA LWR4+ runs not found at {_kuka()} (set VELOCE_PIN_SHARED_DATA)")
    from veloce_pin.diagnosis.urdf_model import UrdfModel

    named, one_shot = [], []
    for i in (1, 2):
        res, extra = diagnose_stable(_kuka_log(i), UrdfModel(_kuka() / "kuka_lwr4.urdf"))
        named.append({(e["name"], tuple(e["joints"])) for e in res.to_json()["effects"]})
        one_shot.append({(k, tuple(js)) for k, js in extra["bootstrap"]["one_shot_named"]})
        assert all(not e["flags"] for e in res.to_json()["effects"])  # nothing non-physical in the model
    return named, one_shot


def _agreement(a, b):
    """Joints (of 7) whose named effect sets are the same in a and b."""
    return sum(1 for j in range(1, 8) if {e for e, js in a if j in js} == {e for e, js in b if j in js})


@pytest.mark.slow
def test_kuka_bootstrap_naming_agrees_no_less_than_one_shot(kuka_named_sets):
    named, one_shot = kuka_named_sets
    before, after = _agreement(*one_shot), _agreement(*named)
    print(f"joints whose named sets agree between the two runs: {before}/7 one-shot, {after}/7 bootstrap")
    assert after >= before


@pytest.mark.slow
@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "the named sets of the two KUKA repeats agree on 1 joint of 7 (one-shot and bootstrap alike): the selection "
    "frequencies sit at 0.4-0.7 because ripple periods, Stribeck velocities and offsets are interchangeable on "
    "a periodic excitation"))
def test_kuka_two_repeats_name_the_same_sets_on_every_joint(kuka_named_sets):
    named, _ = kuka_named_sets
    assert _agreement(*named) == 7


@pytest.mark.slow
@pytest.mark.parametrize("name", ["two_effects", "none_exciting"])
def test_veloce_simulated_hidden_effects_named_by_the_vote(name):
    """The simulated VELOCE cases of test_diagnosis_veloce.py through the stable naming: the hidden effects are
    named (each in every resample), the nothing-hidden log names nothing."""
    from tests.test_diagnosis_veloce import CASES, _Cache, _named
    from veloce_pin.diagnosis.veloce import workflow

    rr, pm = _Cache().run(name)
    m = workflow.VeloceModel(pm).for_log(rr.log)
    res, extra = diagnose_stable(rr.log, m, joint_effects=workflow.veloce_joint_effects(m.eps_rad_s), bootstrap=FAST)
    assert _named(res.to_json()) == set(CASES[name][3])
    assert all(r["frequency"] == 1.0 for r in extra["selection_frequency"] if r["named"])
