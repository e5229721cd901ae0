"""The real KUKA LWR4+ runs (FloBaRoID, two repeats of one excitation trajectory) diagnosed with the arm's URDF:
fit on one run and apply the written model to the other, several logs, the held-out repeat warning.

Criteria stated before measuring: fitted on one run (selected on the other run as the validation log) and
applied to the other run, the summed per-joint raw residual RMS is <= 1.30 N m (the issue's acceptance
bound), in both directions; the written model applied to the log it was diagnosed on reproduces the
diagnosis' residuals after to 1e-9 N m; the held-out tail of a run is flagged as a repeat of its fit part.
The .npz is read here with numpy (the CLI reader is :mod:`veloce_pin.measurement.logs`' business).
"""
import json

import numpy as np
import pytest

from tests.shared_data import shared_data


def _folder():
    return shared_data("kuka-lwr4-flobaroid")


pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not (_folder() / "measurements_1.npz").is_file(),
                                 reason=f"real KUKA LWR4+ runs not found at {_folder()} (set VELOCE_PIN_SHARED_DATA)")]

BOUND_NM = 1.30


def _load(k):
    from veloce_pin.measurement.logs import Log

    d = np.load(_folder() / f"measurements_{k}.npz")
    return Log(d["times"] - d["times"][0], d["positions"], d["torques"], dq_rad_s=d["velocities"],
               meta={"source": f"FloBaRoID KUKA LWR4+ measurements_{k}.npz"})


@pytest.fixture(scope="module")
def kuka():
    from veloce_pin.diagnosis.urdf_model import UrdfModel

    return {"model": UrdfModel(_folder() / "kuka_lwr4.urdf"), 1: _load(1), 2: _load(2)}


def _fit_apply(kuka, fit, other, tmp, validate):
    from veloce_pin.diagnosis import diagnose
    from veloce_pin.diagnosis.apply import apply_model
    from veloce_pin.diagnosis.report import load_augmented_model, urdf_nominal_spec, write_outputs

    m = kuka["model"]
    res = diagnose(kuka[fit], m, validation=[kuka[other]] if validate else ())
    write_outputs(res, tmp, nominal=urdf_nominal_spec(m.urdf_path))
    _, effects = load_augmented_model(tmp / "augmented_model.yaml", m)
    return res, effects, apply_model(kuka[other], m, effects)


@pytest.mark.parametrize("fit,other", [(1, 2), (2, 1)])
def test_kuka_fit_on_one_run_applied_to_the_other(kuka, fit, other, tmp_path):
    res, _, a = _fit_apply(kuka, fit, other, tmp_path, validate=True)
    j = a.to_json()
    print(f"fit on run {fit} (validated on run {other}), applied to run {other}: raw summed RMS "
          f"{j['residual_rms_raw_before_sum_Nm']:.3f} -> {j['residual_rms_raw_after_sum_Nm']:.3f} N m, per joint",
          [round(x, 3) for x in j["residual_rms_raw_after_Nm"]], "named", res.effects_by_joint())
    assert j["residual_rms_raw_before_sum_Nm"] > 6.0  # the URDF really is off (about 6.9 N m)
    assert j["residual_rms_raw_after_sum_Nm"] <= BOUND_NM
    assert res.to_json()["heldout_role"] == "validation"
    # the two runs are repeats of one trajectory: the validation log is flagged as such
    assert res.heldout_overlap["repeats"] and res.warnings()


def test_kuka_tail_route_applied_to_the_other_run(kuka, tmp_path):
    """Fit and select on run 1 alone (held-out tail), applied to run 2: better than the URDF by far, and the
    tail is flagged as a repeat of the fit part (a periodic excitation)."""
    res, _, a = _fit_apply(kuka, 1, 2, tmp_path, validate=False)
    j = a.to_json()
    print(f"run 1 alone (tail), applied to run 2: raw summed RMS {j['residual_rms_raw_before_sum_Nm']:.3f} -> "
          f"{j['residual_rms_raw_after_sum_Nm']:.3f} N m")
    assert j["residual_rms_raw_after_sum_Nm"] <= 0.25 * j["residual_rms_raw_before_sum_Nm"]
    jr = res.to_json()
    # the selection continued on the physically consistent refit's residual names joint 7's spring there (one round
    # of selection only: 0.30 N m left on joint 7 of run 2, the least-squares rigid-body values had explained it)
    assert any(e["selection_round"] >= 1 for e in jr["effects"])
    assert j["residual_rms_raw_after_Nm"][6] <= 0.1
    assert jr["heldout_overlap"]["repeats"] and jr["heldout_role"] == "tail"
    assert any("repeat" in w for w in jr["warnings"])
    # a repeat stays inside the motion the written model records: nothing warned, at most 1 % of any joint outside
    from veloce_pin.diagnosis.apply import apply_model
    from veloce_pin.diagnosis.report import fitted_domain, fitted_motion, load_augmented_model

    spec, effects = load_augmented_model(tmp_path / "augmented_model.yaml", kuka["model"])
    ad = apply_model(kuka[2], kuka["model"], effects, domain=fitted_domain(spec, 7), motion=fitted_motion(spec, 7))
    assert ad.domain_lines() == []
    assert all(r["outside_q_range_fraction"] < 0.01 for r in ad.outside_fitted_domain)
    # ... and the applied log is recognised as a repeat of the fitted motion, as the validation log was
    print("run 2 against run 1's fitted motion:", ad.fitted_motion_overlap)
    assert ad.fitted_motion_overlap["repeats"] and "repeat the motion the model was fitted on" in ad.motion_line()


def test_kuka_apply_on_the_same_log_reproduces_the_diagnosis(kuka, tmp_path):
    res, _, _ = _fit_apply(kuka, 1, 2, tmp_path, validate=False)
    from veloce_pin.diagnosis.apply import apply_model
    from veloce_pin.diagnosis.report import load_augmented_model

    _, effects = load_augmented_model(tmp_path / "augmented_model.yaml", kuka["model"])
    a = apply_model(kuka[1], kuka["model"], effects)
    idx = np.concatenate([res.fit_idx, res.heldout_idx])
    assert np.max(np.abs(a.residual_after_Nm[idx] - res.residual_after_Nm[idx])) <= 1e-9
    assert np.max(np.abs(a.residual_raw_after_Nm - res.residual_raw_after_Nm)) <= 1e-9
    assert np.max(np.abs(a.residual_raw_before_Nm - res.residual_raw_before_Nm)) <= 1e-9


def test_kuka_apply_through_the_cli(kuka, tmp_path, capsys):
    """`diagnose LOG --urdf F --out D`, then `diagnose OTHER --urdf F --apply D/augmented_model.yaml --json`
    (the logs written as project CSVs)."""
    from veloce_pin.cli import main
    from veloce_pin.measurement.logs import write_log

    urdf = str(_folder() / "kuka_lwr4.urdf")
    p1, p2 = tmp_path / "run1.csv", tmp_path / "run2.csv"
    write_log(p1, kuka[1])
    write_log(p2, kuka[2])
    assert main(["diagnose", str(p1), "--urdf", urdf, "--validate", str(p2), "--out", str(tmp_path / "d"),
                 "--json"]) == 0
    jd = json.loads(capsys.readouterr().out)
    assert main(["diagnose", str(p1), "--urdf", urdf, "--apply", str(tmp_path / "d" / "augmented_model.yaml"),
                 "--json"]) == 0
    ja = json.loads(capsys.readouterr().out)
    for key in ("residual_rms_raw_before_Nm", "residual_rms_raw_after_Nm", "residual_rms_before_Nm",
                "residual_rms_after_Nm"):
        assert len(ja[key]) == 7 and abs(sum(ja[key]) - ja[key.replace("_Nm", "_sum_Nm")]) < 1e-12
    assert ja["residual_rms_raw_after_sum_Nm"] < 0.3 * ja["residual_rms_raw_before_sum_Nm"]
    assert main(["diagnose", str(p2), "--apply", str(tmp_path / "d" / "augmented_model.yaml"), "--json"]) == 0
    jb = json.loads(capsys.readouterr().out)  # the file names its URDF: --urdf may be left out
    assert abs(jb["residual_rms_raw_after_sum_Nm"] - sum(jd["residual_rms_raw_after_Nm"])) < 1e-6


def test_kuka_multi_log_diagnosis(kuka):
    """Both runs fitted together (two segments): the F-test's N_eff counts the two fit durations, not the gap
    between the runs, and the held-out part is the tail of each run."""
    from veloce_pin.diagnosis import diagnose

    res = diagnose([kuka[1], kuka[2]], kuka["model"])
    j = res.to_json()
    assert [g["role"] for g in j["segments"]] == ["fit", "fit"]
    t = res.signals.t_s
    T_fit = float(np.sum(np.diff(t)[np.clip(res.fit_idx, 0, t.size - 2)]))
    d1, d2 = (g["duration_s"] for g in j["segments"])
    assert T_fit <= 0.7 * (d1 + d2) + 1e-9  # no gap counted
    assert res.selection.n_eff <= 7 * (d1 + d2) / 0.05
    assert res.heldout_idx.size > 0 and res.heldout_overlap["repeats"]
    assert sum(j["residual_rms_raw_after_Nm"]) < 0.3 * sum(j["residual_rms_raw_before_Nm"])
    # the refit's line says whether a regularisation weight was chosen: only with rigid-body parameters selected
    from veloce_pin.diagnosis.physical import NO_WEIGHT
    from veloce_pin.diagnosis.report import text_summary

    rigid = any(e["name"] == "rigid_body_parameters" for e in j["effects"])
    line = next(x for x in text_summary(res).splitlines() if x.startswith("Physically consistent refit"))
    assert ("lambda = " in line) == rigid and (NO_WEIGHT in line) != rigid, line
    print("two runs fitted together: named", res.effects_by_joint(), "N_eff", round(res.selection.n_eff))


def test_kuka_concatenated_runs_are_the_two_log_route(kuka):
    """The two runs joined in ONE log (concatenate_logs: two segments) give the two-log route's result to 1e-12:
    same N_eff of the F-test (the segments' fit durations, never the gap), same selection, same residuals."""
    from veloce_pin.diagnosis import diagnose
    from veloce_pin.measurement.logs import concatenate_logs

    joined = concatenate_logs([kuka[1], kuka[2]])
    one = diagnose(joined, kuka["model"])
    two = diagnose([joined.slice(a, b) for a, b in joined.segments], kuka["model"])
    assert one.selection.n_eff == two.selection.n_eff
    assert one.effects_by_joint() == two.effects_by_joint()
    for name in ("residual_before_Nm", "residual_after_Nm", "residual_raw_before_Nm", "residual_raw_after_Nm"):
        assert np.max(np.abs(getattr(one, name) - getattr(two, name))) <= 1e-12, name
    # and the runs as loaded (the second run's own time stamps): the same N_eff and selection
    listed = diagnose([kuka[1], kuka[2]], kuka["model"])
    assert abs(listed.selection.n_eff - one.selection.n_eff) <= 1e-9 * one.selection.n_eff
    assert listed.effects_by_joint() == one.effects_by_joint()
    print("N_eff concatenated", one.selection.n_eff, "two logs", listed.selection.n_eff)


def test_kuka_physical_model_file_has_no_non_physical_value(kuka, tmp_path):
    """The default (physically consistent) fit on run 1: the written model has zero non-physical values (every
    link's pseudo-inertia PD,
    friction >= 0, gains > 0, no flag), the active constraints are reported, and applied (no refit) it reproduces
    the diagnosis on run 1 and beats the URDF by far on run 2."""
    from model_checks import check_physical_model_file  # tests/ helper

    from veloce_pin.diagnosis import diagnose
    from veloce_pin.diagnosis.apply import apply_model
    from veloce_pin.diagnosis.report import load_augmented_model, urdf_nominal_spec, write_outputs

    m = kuka["model"]
    plain = diagnose(kuka[1], m, physical=False)
    assert sum(len(f) for f in plain.selection.flags) > 0  # the plain LS fit has non-physical values
    res = diagnose(kuka[1], m)
    j = res.to_json()
    assert j["active_constraints"] and j["active_constraint_lines"]
    assert sum(len(f) for f in res.selection.flags) == 0
    write_outputs(res, tmp_path / "d", nominal=urdf_nominal_spec(m.urdf_path))
    check_physical_model_file(tmp_path / "d" / "augmented_model.yaml", m)
    _, effects = load_augmented_model(tmp_path / "d" / "augmented_model.yaml", m)
    same = apply_model(kuka[1], m, effects)
    assert np.max(np.abs(same.residual_raw_after_Nm - res.residual_raw_after_Nm)) <= 1e-9
    a = apply_model(kuka[2], m, effects).to_json()
    print(f"physically consistent fit on run 1, applied to run 2: raw summed "
          f"{a['residual_rms_raw_after_sum_Nm']:.3f} N m; "
          f"{len(j['active_constraints'])} active constraints")
    assert a["residual_rms_raw_after_sum_Nm"] <= 0.3 * a["residual_rms_raw_before_sum_Nm"]


def test_kuka_joint7_spring_and_base_tilt_reproduced_on_both_runs(kuka):
    """Diagnosed separately (each selected on the other run), both runs name the same position spring on joint 7
    (its stiffness agrees within 3 combined standard errors and is positive) and a gravity direction error of the
    same sign."""
    from veloce_pin.diagnosis import diagnose

    found = {}
    for k in (1, 2):
        res = diagnose(kuka[k], kuka["model"], validation=[kuka[3 - k]])
        found[k] = {(c.effect.name, c.joints): (th, se) for c, th, se in
                    zip(res.selection.selected, res.selection.theta, res.selection.stderr)
                    if c.effect.name in ("position_spring", "gravity_direction")}
        print(f"run {k}:", {key: (np.round(v[0], 4).tolist(), np.round(v[1], 4).tolist())
                            for key, v in found[k].items()})
    (k1, s1), (k2, s2) = found[1][("position_spring", (6,))], found[2][("position_spring", (6,))]
    assert k1[0] > 0 and k2[0] > 0 and abs(k1[0] - k2[0]) <= 3 * np.hypot(s1[0], s2[0])
    g1 = next(v[0] for key, v in found[1].items() if key[0] == "gravity_direction")
    g2 = next(v[0] for key, v in found[2].items() if key[0] == "gravity_direction")
    assert np.all(np.sign(g1) == np.sign(g2))


def test_kuka_leave_region_out_weight_is_the_best_on_motion_it_never_saw(kuka):
    """The first half of run 1 alone: its held-out tail is motion the fit part does not visit (not flagged as a
    repeat). The rigid-body refit's weight chosen by leave-region-out on the fit part, which never sees the tail,
    scores on the tail within 5 % of the best weight of the grid (criterion fixed before measuring; measured: it is
    the best, lambda = 1), below the URDF and below the unregularised least-squares refit."""
    from veloce_pin.diagnosis import engine, physical, selection

    run1 = _load(1)
    half = run1.slice(0, run1.t_s.size // 2)
    m = kuka["model"]
    pr = engine.Problem(half, m, 0.05, 3, 0.3, None)
    design = selection.Design(pr.residual, pr.sig, pr.fit, pr.held, pr.effects(list(m.model_effects())),
                              pr.column_filter, pr.mask)
    assert not engine.motion_overlap(pr.sig, pr.fit, pr.held)["repeats"]
    # and that tail moves joint 1 one way only (the diagnosis warns: there it cannot tell Coulomb from an offset)
    assert 0 in engine.one_direction_joints(pr.sig, pr.held)
    rb = [c for c in design.candidates if c.effect.name == "rigid_body_parameters"]
    Gh, bh, rrh, cnt = design.parts["held"]
    _, _, rrf, cntf = design.parts["fit"]
    w = cntf / rrf  # 1 / sigma_j^2 of the nominal residual [1/(N m)^2], the selection's first weights
    cols = rb[0].cols

    def tail_rms_sum(x):
        sse = rrh - 2 * bh[:, cols] @ x + np.einsum("a,jab,b->j", x, Gh[:, cols][:, :, cols], x)
        return float(np.sum(np.sqrt(np.maximum(sse, 0) / cnt)))

    ls = selection.fit_columns(design, cols, w)[0]
    by_lambda = {lam: tail_rms_sum(physical.physical_refit(design, rb, [ls], w, m, lambdas=[lam]).theta[0])
                 for lam in physical.LAMBDA_GRID}
    cv = physical.physical_refit(design, rb, [ls], w, m)
    chosen = tail_rms_sum(cv.theta[0])
    print("tail summed RMS [N m]: URDF", round(tail_rms_sum(np.zeros(cols.size)), 3), "least squares",
          round(tail_rms_sum(ls), 3), "by lambda", {k: round(v, 3) for k, v in by_lambda.items()},
          "chosen", cv.lambda_chosen, round(chosen, 3))
    assert cv.validation.startswith("leave-region-out")
    assert chosen <= 1.05 * min(by_lambda.values())
    assert chosen < tail_rms_sum(np.zeros(cols.size)) and chosen < tail_rms_sum(ls)


def test_kuka_half_run_pooled_score_beats_every_baseline_on_the_other_run(kuka):
    """The first half of run 1 alone, applied to run 2 without refit. Its tail moves joint 1 one way only, where
    Coulomb friction and the torque offset cancel: scored on that tail alone (``score="heldout"``), the selection
    names nothing on joint 1 and loses to the plain friction fit. With the default pooled score (the tail and
    leave-region-out on the fit part, whose regions move joint 1 both ways), the diagnosis must beat the URDF
    alone, the plain per-joint friction fit and a friction-only selection (the acceptance criteria of a different
    trajectory, fixed before measuring), and the tail-only route."""
    from tests.test_generalisation import _effects, _NoRigidBody, _plain_friction
    from veloce_pin.diagnosis import diagnose
    from veloce_pin.diagnosis.apply import apply_model
    from veloce_pin.diagnosis.effects import default_joint_effects

    m = kuka["model"]
    run1 = kuka[1]
    half = run1.slice(0, run1.t_s.size // 2)
    res = diagnose(half, m)
    assert res.to_json()["selection_score"] == "pooled"
    tail_only = diagnose(half, m, score="heldout")
    friction_only = diagnose(half, _NoRigidBody(m), joint_effects=default_joint_effects(
        include=["coulomb_friction", "viscous_friction", "stribeck_friction"]))
    models = {"pooled": _effects(res), "tail only": _effects(tail_only),
              "plain friction fit": _plain_friction(half, m), "friction-only selection": _effects(friction_only)}
    rms = {k: apply_model(kuka[2], m, e).to_json()["residual_rms_raw_after_sum_Nm"] for k, e in models.items()}
    rms["URDF alone"] = apply_model(kuka[2], m, []).to_json()["residual_rms_raw_before_sum_Nm"]
    print({k: round(v, 3) for k, v in rms.items()})
    for base in ("URDF alone", "plain friction fit", "friction-only selection", "tail only"):
        assert rms["pooled"] < rms[base], (base, rms)
    # the half run covers less of joints 2 and 5 than run 2 moves: applied there, those joints are warned (a quarter
    # of the samples or more outside the fitted position range), joints 1, 3, 4, 6 are not (joint 7, 1.1 % above the
    # fitted speed against the 1 % warning level, is left unasserted)
    from veloce_pin.diagnosis.apply import motion_domain, motion_samples

    ad = apply_model(kuka[2], m, models["pooled"], domain=motion_domain(res.signals, res.fit_idx),
                     motion=motion_samples(res.signals, res.fit_idx, range(7)))
    warned = {int(line.split("_")[1]) + 1 for line in ad.domain_lines()}
    print("warned joints", sorted(warned), [round(r["outside_q_range_fraction"], 3) for r in ad.outside_fitted_domain])
    assert {2, 5} <= warned and not warned & {1, 3, 4, 6}
    assert all(ad.outside_fitted_domain[j]["outside_q_range_fraction"] >= 0.25 for j in (1, 4))
    # the half run's fit part (8.6 s) is less than one period of the excitation (12.6 s): run 2 is not all a repeat
    # of it, unlike of the whole run 1 (99 % of the samples on the fitted motion)
    print("run 2 against the half run's fitted motion:", ad.fitted_motion_overlap)
    assert ad.fitted_motion_overlap["fraction_within_threshold"] < 0.9


def test_kuka_fitted_on_two_first_halves_beats_every_baseline_on_the_second_halves(kuka):
    """Several logs fitted together (the acceptance's "fitted on the runs you have"): the first halves of runs 1
    and 2 as two segments, applied without refit to the second halves (motion the fit never saw). The diagnosis must
    beat, on the mean over the two second halves, the URDF alone, a plain per-joint friction fit on the same halves
    and a friction-only selection (criteria fixed before measuring)."""
    from tests.test_generalisation import _effects, _NoRigidBody, _plain_friction
    from veloce_pin.diagnosis import diagnose
    from veloce_pin.diagnosis.apply import apply_model
    from veloce_pin.diagnosis.effects import default_joint_effects
    from veloce_pin.measurement.logs import concatenate_logs

    m = kuka["model"]
    halves = [[r.slice(0, r.t_s.size // 2), r.slice(r.t_s.size // 2, r.t_s.size)] for r in (kuka[1], kuka[2])]
    fit, other = [h[0] for h in halves], [h[1] for h in halves]
    res = diagnose(fit, m)
    assert len(res.to_json()["segments"]) == 2
    friction_only = diagnose(fit, _NoRigidBody(m), joint_effects=default_joint_effects(
        include=["coulomb_friction", "viscous_friction", "stribeck_friction"]))
    models = {"diagnosis": _effects(res), "plain friction fit": _plain_friction(concatenate_logs(fit, gap_s=10.0), m),
              "friction-only selection": _effects(friction_only), "URDF alone": []}
    rms = {k: np.mean([apply_model(o, m, e).to_json()["residual_rms_raw_after_sum_Nm"] for o in other])
           for k, e in models.items()}
    print({k: round(float(v), 3) for k, v in rms.items()})
    for base in ("URDF alone", "plain friction fit", "friction-only selection"):
        assert rms["diagnosis"] < rms[base], (base, rms)
