"""Stable naming (diagnosis/stability.py): block bootstrap of the forward selection, selection frequencies,
majority naming; the nothing-hidden case names nothing; two repeats of one real motion (KUKA LWR4+)."""

import numpy as np
import pytest

from tests.shared_data import shared_data
from tests.test_diagnosis_generic import EPS, ZeroModel, _excitation
from veloce_pin.diagnosis.stability import (
    NAMING_THRESHOLD,
    NAMING_Z,
    Bootstrap,
    canonical_correlation,
    diagnose_stable,
    naming_threshold,
    time_blocks,
)
from veloce_pin.measurement.logs import Log

FAST = Bootstrap(n_resamples=10)


def test_blocks_cut_the_time_axis_and_merge_a_short_tail():
    t = np.arange(0, 3.3, 0.01)
    blocks = time_blocks(t, np.arange(t.size), 1.0)
    assert len(blocks) == 3  # [0, 1), [1, 2), [2, 3.3): the 0.3 s tail is merged into the last block
    assert np.array_equal(np.concatenate(blocks), np.arange(t.size))


def test_naming_threshold_is_one_half_plus_z_standard_errors():
    assert naming_threshold(30) == pytest.approx(0.5 + NAMING_Z * np.sqrt(0.25 / 30))
    assert naming_threshold(30) > naming_threshold(100) > 0.5 and naming_threshold(1) == 1.0
    assert Bootstrap(n_resamples=30).naming_threshold == NAMING_THRESHOLD
    assert Bootstrap(threshold=0.9).naming_threshold == 0.9


def test_canonical_correlation_of_column_spans():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(500, 4))
    X[:, 3] = X[:, 0] + 0.5 * X[:, 1]  # column 3 lies in the span of columns 0 and 1
    G = X.T @ X
    assert canonical_correlation(G, np.array([3]), np.array([0, 1])) == pytest.approx(1.0, abs=1e-9)
    c = canonical_correlation(G, np.array([3]), np.array([0]))
    assert c == pytest.approx(1 / np.sqrt(1.25), abs=0.05)  # cos of the angle between x0 + x1/2 and x0
    assert canonical_correlation(G, np.array([2]), np.array([0, 1])) < 0.15  # independent noise columns
    G0 = G.copy()
    G0[2, :] = G0[:, 2] = 0.0  # a zero column has no family
    assert canonical_correlation(G0, np.array([2]), np.array([0])) == 0.0


def test_laws_of_one_phenomenon_are_one_family_whatever_their_correlation():
    """Coulomb friction and the Stribeck excess of one joint are one family (PHENOMENA) even when their columns are
    uncorrelated; on another joint, or for another effect, only the canonical correlation links."""
    from types import SimpleNamespace

    from veloce_pin.diagnosis.stability import PHENOMENA, _families

    rng = np.random.default_rng(0)
    X = rng.normal(size=(400, 5))  # independent columns: no pair reaches the correlation threshold
    X[:, 4] = X[:, 3] + 0.1 * rng.normal(size=400)  # ... except joint 2's Stribeck and ripple columns
    G = X.T @ X

    def cand(name, joint, col):
        return SimpleNamespace(effect=SimpleNamespace(name=name), joints=(joint,), cols=np.array([col]))

    cands = [cand("coulomb_friction", 0, 0), cand("stribeck_friction", 0, 1), cand("torque_offset", 0, 2),
             cand("stribeck_friction", 1, 3), cand("position_ripple", 1, 4)]
    design = SimpleNamespace(parts={"fit": (G[None], None, None, None)}, candidates=cands)
    fam = {frozenset(f) for f in _families(design, np.ones(1), np.zeros(0, int), 0.7)}
    assert fam == {frozenset({("coulomb_friction", (0,)), ("stribeck_friction", (0,))}),
                   frozenset({("torque_offset", (0,))}),
                   frozenset({("stribeck_friction", (1,)), ("position_ripple", (1,))})}
    alone = {frozenset(f) for f in _families(design, np.ones(1), np.zeros(0, int), 0.7, phenomena=())}
    assert frozenset({("coulomb_friction", (0,))}) in alone and frozenset({("stribeck_friction", (0,))}) in alone
    assert ("coulomb_friction", "stribeck_friction") in PHENOMENA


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
    thr = extra["bootstrap"]["threshold"]
    assert thr == naming_threshold(FAST.n_resamples) > NAMING_THRESHOLD  # fewer resamples, a larger margin
    freq = {(r["effect"], tuple(r["joints"])): r for r in extra["selection_frequency"]}
    for k in named:
        assert freq[k]["family_frequency"] >= thr and freq[k]["named"]
    # not named: its family is below the threshold, or it is a member of a named family other than the named law
    named_fams = {(tuple(r["family"]), tuple(r["joints"])) for r in extra["selection_frequency"] if r["named"]}
    for r in extra["selection_frequency"]:
        if not r["named"]:
            assert r["family_frequency"] < thr or (tuple(r["family"]), tuple(r["joints"])) in named_fams, r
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
    return shared_data("kuka-lwr4-flobaroid")


def _kuka_log(i):
    # FloBaRoID .npz read directly (times in UNIX epoch seconds, made relative)
    z = np.load(_kuka() / f"measurements_{i}.npz")
    t = z["times"] - z["times"][0]
    return Log(t, z["positions"], z["torques"], dq_rad_s=z["velocities"])


@pytest.fixture(scope="module")
def kuka_stable():
    """KUKA runs 1 and 2 diagnosed separately with stable naming: per run the named (effect, joints) set, the
    one-shot set and the diagnosed model's effects (for applying it to the other run)."""
    if not _kuka().is_dir():
        pytest.skip(f"real KUKA LWR4+ runs not found at {_kuka()} (set VELOCE_PIN_SHARED_DATA)")
    from tests.test_generalisation import _effects
    from veloce_pin.diagnosis.urdf_model import UrdfModel

    out = {"named": [], "one_shot": [], "effects": [], "model": UrdfModel(_kuka() / "kuka_lwr4.urdf")}
    for i in (1, 2):
        res, extra = diagnose_stable(_kuka_log(i), out["model"])
        out["named"].append({(e["name"], tuple(e["joints"])) for e in res.to_json()["effects"]})
        out["one_shot"].append({(k, tuple(js)) for k, js in extra["bootstrap"]["one_shot_named"]})
        out["effects"].append(_effects(res))
        assert all(not e["flags"] for e in res.to_json()["effects"])  # nothing non-physical in the model
    return out


@pytest.fixture(scope="module")
def kuka_named_sets(kuka_stable):
    """Named (effect, joints) sets of KUKA runs 1 and 2, diagnosed separately: (bootstrap, one-shot) per run."""
    return kuka_stable["named"], kuka_stable["one_shot"]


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
    "the named sets of the two KUKA repeats agree on 6 joints of 7 (one-shot 0 of 7; bootstrap seeds 1, 2: 5 and 3; "
    "100 resamples: 4 and 5, joints 1-3 moving with the resampling): on joint 3 the family of "
    "friction laws and torque gain is selected in every resample of both runs but run 1 names two members (torque "
    "gain 1.00, Stribeck 0.60) and run 2 one (Coulomb 0.77), a position spring 0.30 / 0.87, the position ripple's "
    "family 0.53 / 0.73; the model-free comparison of the runs (tests/test_repeats.py) finds no joint that changed "
    "(Holm), joint 3's unadjusted p the smallest but one (0.117; 0.033 with a single Stribeck velocity); each run "
    "stays decided on joint 3's spring under every resampling scheme tried (complementary halves, noise surrogates, "
    "a common rigid body, 0.5-3 s blocks: run 2 87-100 %, run 1 10-43 %; README)"))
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


@pytest.mark.slow
def test_kuka_stable_model_beats_the_urdf_and_a_plain_friction_fit_on_the_other_run(kuka_stable):
    """The stable route's model, fitted on one KUKA run and applied without refit to the other, must beat the URDF
    alone and a plain per-joint Coulomb + viscous + offset fit on the same run, in both directions (criteria fixed
    before measuring)."""
    from tests.test_generalisation import _plain_friction
    from veloce_pin.diagnosis.apply import apply_model

    m = kuka_stable["model"]
    logs = [_kuka_log(1), _kuka_log(2)]
    for i in (0, 1):
        other = logs[1 - i]
        stable = apply_model(other, m, kuka_stable["effects"][i]).to_json()
        plain = apply_model(other, m, _plain_friction(logs[i], m)).to_json()["residual_rms_raw_after_sum_Nm"]
        got = stable["residual_rms_raw_after_sum_Nm"]
        print(f"run {i + 1} -> run {2 - i}: stable {got:.3f} N m, plain friction fit {plain:.3f}, "
              f"URDF {stable['residual_rms_raw_before_sum_Nm']:.3f}")
        assert got < plain and got < stable["residual_rms_raw_before_sum_Nm"]
