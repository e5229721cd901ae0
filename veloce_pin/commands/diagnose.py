"""``veloce-pin diagnose LOG``: find, in physical words, what the nominal model misses.

LOG is a CSV in the project schema (:mod:`veloce_pin.measurement.logs`), a CSV with other column names read
through ``--map MAP.yaml``, or a folder in the Panda gaz2019 format (detected). The nominal model
is a URDF robot (``--urdf FILE [--lock JOINT[=VALUE] ...]``, Pinocchio rnea) or the VELOCE
closed-chain model (``--model consistent|as-published|PARAMS_FILE``,
:mod:`veloce_pin.diagnosis.veloce`): Gamma^2 of eq. (11) plus the rods' rotational inertia of the
default plant (``--forearm point-mass``: without, assumption 2), the VELOCE effect library (incl.
``payload_mass``, ``gravity_moment``), Coulomb / Stribeck parameters bias-corrected by simulation
(``--no-bias-correction`` keeps least squares), the simulation gap (the log's controller replayed on
the nominal and on the augmented model; ``--no-simulate`` skips it) and, with ``--out``, the
augmented parameter file ``augmented_params.yaml`` that ``--model FILE`` of every command loads.

Several logs (``LOG [LOG ...]``) are fitted together, each a segment (filtered on its own, nothing crosses a
log boundary; with ``--model`` each log's nominal torque carries its own scenario payload, the bias correction
replays every log and the simulation gap is printed per log: e.g. the original log with the simulated run of
the ``--suggest-experiment`` trajectory); ``--validate VLOG ...`` (``--urdf`` only) selects and scores on
other logs instead of the held-out tail of each LOG
(the output warns when the held-out motion repeats the fit part's, e.g. the tail of a periodic excitation).
Without ``--validate`` a URDF diagnosis scores the selection on the tail pooled with leave-region-out on the fit
part (each candidate refitted with a configuration-space region left out and scored inside it), because the tail of
one run may not stand for other motion; ``--score heldout`` scores on the tail alone.
``--stable`` names an effect only when a block bootstrap over time selects it in most resamples (selection
frequencies reported). A URDF diagnosis refits the selected effects under their physical constraints (realisable
link inertias, friction >= 0, gains > 0; the active constraints reported and written: the written model has no
non-physical value); ``--least-squares`` keeps the unconstrained least-squares values instead (non-physical ones
are then flagged, not constrained, and no ``augmented_model.yaml`` is written when a value is flagged or rigid-body
parameters were refitted). ``--joints`` scores and fits a subset of the joints (the nominal model still
gets every joint's state). ``--apply FILE`` evaluates a written model on LOG(s) WITHOUT refitting and prints the
residual RMS of the nominal and of the applied model (``residual_rms_raw_before_Nm`` / ``..._after_Nm``, smoothed
ones likewise): ``DIR/augmented_model.yaml`` of a URDF diagnosis (the file names its URDF, hash and locks;
``--urdf`` optional), or VELOCE's ``DIR/augmented_params.yaml`` with ``--model`` (the nominal it is compared with).
Both warn about the joints whose motion in LOG(s) leaves the motion the model was fitted on (VELOCE: as recorded in
the ``augmented_model.yaml`` beside the parameter file).

Example (fit on run A, validate on run B, apply to run C)::

    veloce-pin diagnose A.csv --urdf robot.urdf --validate B.csv --out out/diag
    veloce-pin diagnose C.csv --urdf robot.urdf --apply out/diag/augmented_model.yaml --json

Example (VELOCE; then the log together with the run of the separating experiment)::

    veloce-pin diagnose log.csv --model consistent --json --out out/diag
    veloce-pin diagnose log.csv --model model.yaml --suggest-experiment sep.csv
    veloce-pin simulate --trajectory sep.csv --model model.yaml --out sep_log.csv
    veloce-pin diagnose log.csv sep_log.csv --model model.yaml

Example (the real Panda log)::

    veloce-pin diagnose PANDA_LOG_FOLDER --urdf panda_description/urdf/panda.urdf \\
        --lock panda_finger_joint1 panda_finger_joint2 --out out/panda
"""

from __future__ import annotations

import json
import time

from veloce_pin.commands._validate import diagnose_args, distinct_logs
from veloce_pin.exceptions import ArgumentError
from veloce_pin.identification.settings import DIAGNOSIS_WINDOW_S

__all__ = ["NAME", "HELP", "add_arguments", "run", "ambiguity_lines"]

NAME = "diagnose"
#: the default held-out part of each LOG without --validate [-] (the engine's default)
HELDOUT_FRACTION = 0.3
HELP = "name the effects a nominal model misses in a measured log, add them, and show the held-out residual shrink"


def add_arguments(p) -> None:
    p.add_argument("log", metavar="LOG", nargs="+",
                   help="log(s) to fit on: CSV (project schema) or a Panda gaz2019 folder; several logs are "
                        "segments (filtered separately, nothing crosses a log boundary)")
    p.add_argument("--validate", metavar="VLOG", nargs="+", default=[],
                   help="logs to select and score on (default: the held-out tail of each LOG)")
    p.add_argument("--apply", metavar="FILE",
                   help="evaluate a diagnosed model on LOG(s) without refitting: DIR/augmented_model.yaml (with "
                        "--urdf, or alone: the file names its URDF) or VELOCE's DIR/augmented_params.yaml (with "
                        "--model)")
    p.add_argument("--urdf", metavar="FILE",
                   help="nominal model from a URDF (path, or relative to example-robot-data robots/, "
                        "e.g. panda_description/urdf/panda.urdf)")
    p.add_argument("--lock", metavar="JOINT[=VALUE]", nargs="+", default=[],
                   help="URDF joints to lock (at 0 or VALUE rad/m)")
    p.add_argument("--model", metavar="consistent|as-published|PARAMS_FILE",
                   help="VELOCE closed-chain nominal model (needs veloce_pin.diagnosis.veloce)")
    p.add_argument("--map", metavar="MAP", help="JSON/YAML column mapping for a CSV with other column names "
                                                "(per column, or patterns such as q{i}: pos_{i-1})")
    p.add_argument("--joints", metavar="J", nargs="+",
                   help="score / fit only these joints (numbers from 1, ranges 1-6, or joint names); the model "
                        "still gets every joint's state")
    p.add_argument("--topic", metavar="TOPIC", help="ROS bag: the sensor_msgs/JointState topic (when several)")
    p.add_argument("--heldout-fraction", type=float, default=HELDOUT_FRACTION,
                   help=f"held-out part = the LAST fraction of each LOG's duration (default {HELDOUT_FRACTION}; "
                        "not with --validate)")
    p.add_argument("--window-ms", metavar="MS|auto", default=None,
                   help="local-polynomial filter window [ms], or auto: chosen by the raw torque the filtered motion "
                        "explains (URDF; default auto with --urdf, 50 ms with --model; --apply: the model file's)")
    p.add_argument("--effects", nargs="+", metavar="NAME",
                   help="restrict the per-joint candidates to these effect names")
    p.add_argument("--no-simulate", action="store_true",
                   help="VELOCE: skip the simulation gap (replay of the log's controller on the nominal / "
                        "augmented model)")
    p.add_argument("--forearm", choices=("uniform-rod", "point-mass"), default=None,
                   help="VELOCE: the nominal's forearm rods (default uniform-rod, the default plant's; point-mass = "
                        "assumption 2 of the paper, model (11) exactly)")
    p.add_argument("--no-bias-correction", action="store_true",
                   help="VELOCE: keep the least-squares Coulomb / Stribeck parameters (no simulation bias correction)")
    p.add_argument("--suggest-experiment", metavar="TRAJ.csv", default=None,
                   help="VELOCE: for the ambiguities found, write the trajectory that separates them and decides the "
                        "undetermined joints (veloce-pin excite --separate for every group at once; run it, then "
                        "diagnose both logs)")
    p.add_argument("--stable", action="store_true",
                   help="URDF: name an effect only if a block bootstrap over time selects it in most resamples "
                        "(selection frequencies in the output; slower)")
    p.add_argument("--score", choices=("heldout", "pooled"), default=None,
                   help="URDF: what the selection scores candidates on: heldout (the --validate logs, else the "
                        "held-out tail of each LOG) or pooled (the tail and leave-region-out on the fit part: each "
                        "candidate refitted with a configuration-space region left out and scored inside it; not "
                        "with --validate; with --stable, every resample's score). Default: pooled, but heldout with "
                        "--validate or --least-squares")
    p.add_argument("--least-squares", action="store_true",
                   help="URDF: keep the unconstrained least-squares values (default: the selected effects refitted "
                        "physically consistent, every link's pseudo-inertia positive definite, friction >= 0, "
                        "gains > 0, active constraints in the output; non-physical values are then only flagged, and "
                        "--out writes no model file when one is flagged or the rigid-body parameters were refitted)")
    p.add_argument("--json", action="store_true", help="print the JSON result instead of the text summary")
    p.add_argument("--out", metavar="DIR", help="write diagnosis.json, diagnosis.txt, augmented_model.yaml and figures")
    p.add_argument("--force", action="store_true", help="--out: accept a non-empty folder veloce-pin did not create")


#: Options of a fit, refused with ``--apply``: (argparse dest, flag, default).
_FIT_ONLY = (("validate", "--validate", []), ("stable", "--stable", False),
             ("least_squares", "--least-squares", False), ("score", "--score", None), ("effects", "--effects", None),
             ("heldout_fraction", "--heldout-fraction", HELDOUT_FRACTION),
             ("suggest_experiment", "--suggest-experiment", None),
             ("out", "--out", None), ("force", "--force", False),
             ("no_bias_correction", "--no-bias-correction", False), ("no_simulate", "--no-simulate", False))


#: Options of the VELOCE model (``--model``), refused with a URDF robot: (argparse dest, flag, default).
_VELOCE_ONLY = (("forearm", "--forearm", None), ("no_bias_correction", "--no-bias-correction", False),
                ("no_simulate", "--no-simulate", False), ("suggest_experiment", "--suggest-experiment", None))


def _window_s(args, default: float | None = DIAGNOSIS_WINDOW_S):
    """The filter window [s] of ``--window-ms``: ``"auto"`` as given (only a URDF fit takes it, :func:`run`),
    ``default`` when not given (None lets the URDF fit choose)."""
    if args.window_ms is None:
        return default
    return "auto" if args.window_ms == "auto" else float(args.window_ms) * 1e-3


def run(args) -> int:
    from veloce_pin.diagnosis.effects import default_joint_effects
    from veloce_pin.diagnosis.engine import diagnose
    from veloce_pin.diagnosis.report import text_summary, urdf_nominal_spec, write_outputs
    from veloce_pin.files import check_output_file, check_output_folder

    t0 = time.perf_counter()
    diagnose_args(args)
    if args.apply:
        fit_only = [flag for dest, flag, default in _FIT_ONLY if getattr(args, dest) != default]
        fit_only += ["--window-ms (the model file's window applies)"] if args.window_ms is not None and not args.model \
            else []
        fit_only += ["--joints (every joint of the model is applied and scored)"] if args.joints else []
        fit_only += ["--lock without --urdf (the model file's locks apply)"] if args.lock and not args.urdf else []
        if fit_only:
            raise ArgumentError(f"--apply evaluates a written model (no fit, no output files): "
                                f"{', '.join(fit_only)} do(es) not apply")
    if args.out is not None:  # refused before any work (veloce_pin.files.check_output_folder)
        check_output_folder(args.out, force=args.force, what="--out", kind="diagnose")
    if args.suggest_experiment is not None:
        check_output_file(args.suggest_experiment, what="--suggest-experiment")
    if args.urdf and args.model:
        raise ArgumentError("give either --urdf FILE or --model, not both")
    distinct_logs([*args.log, *args.validate], "each log is fitted or scored once (twice it would count its samples "
                  "twice, or score the fit on its own data)")
    veloce_only = [flag for dest, flag, default in _VELOCE_ONLY if getattr(args, dest) != default]
    if veloce_only and not args.model and (args.urdf or args.apply):
        raise ArgumentError(f"{', '.join(veloce_only)}: option(s) of the VELOCE model (--model), not of a URDF robot")
    if args.validate and args.heldout_fraction != HELDOUT_FRACTION:
        raise ArgumentError("--heldout-fraction splits each LOG when no --validate logs are given; with --validate the "
                            "validation logs are the held-out part")
    if args.score is not None and (args.apply or not args.urdf):
        raise ArgumentError("--score is an option of a URDF fit (--urdf, no --apply)")
    if (args.stable or args.least_squares) and not args.urdf:
        raise ArgumentError("--stable / --least-squares need --urdf (the VELOCE workflow has its own bias correction)")
    if args.window_ms == "auto" and (args.apply or not args.urdf):
        raise ArgumentError("--window-ms auto is chosen by a URDF fit (--urdf, no --apply); give a window [ms]")
    if args.apply and not args.model:
        return _run_apply_urdf(args)
    if args.urdf:
        from veloce_pin.diagnosis.urdf_model import UrdfModel
        model = UrdfModel(args.urdf, lock=args.lock)
    else:
        if args.lock:
            raise ArgumentError("--lock needs --urdf")
        return _run_veloce(args, t0)
    logs = [_load(args, p, model) for p in args.log]
    vlogs = [_load(args, p, model) for p in args.validate]
    joint_effects = default_joint_effects(include=args.effects) if args.effects else None
    res = diagnose(logs[0] if len(logs) == 1 else logs, model, joint_effects=joint_effects,
                   heldout_fraction=args.heldout_fraction, window_s=_window_s(args, None), validation=vlogs,
                   stable=args.stable, physical=not args.least_squares, score=args.score)
    if args.out:
        write_outputs(res, args.out, nominal=urdf_nominal_spec(args.urdf, args.lock), force=args.force)
    res.elapsed_s = time.perf_counter() - t0
    if args.json:
        print(json.dumps(res.to_json(), indent=2))
    else:
        print(text_summary(res))
        for line in ambiguity_lines(res.to_json()):
            print(line)
        print(f"(wall time {res.elapsed_s:.1f} s{', outputs in ' + args.out if args.out else ''})")
    return 0


def ambiguity_lines(j: dict) -> list[str]:
    """One text line per ambiguity group and per absorbed effect of a diagnosis JSON
    (:mod:`veloce_pin.diagnosis.ambiguity`)."""
    from veloce_pin.diagnosis.ambiguity import AmbiguityGroup

    out = [f"absorbed (not named): {a['label']}: {a['reason']}" for a in j.get("absorbed_effects", [])]
    for g in j.get("ambiguities", []):
        out.append(AmbiguityGroup(tuple(g["joints"]), g["accepted"], g["candidates"], g["labels"], g["correlation"],
                                  g["correlations"], g["heldout_improvement"], g["parameters"],
                                  g["rival_joints"], g.get("kind", "rivals"), tuple(g.get("named_joints", ())),
                                  g.get("test", {})).line())
    return out


def _suggest_experiment(j: dict, params, path, heldout_fraction: float) -> dict:
    """``--suggest-experiment``: one trajectory separating every ambiguity group of the diagnosis JSON ``j`` and
    deciding every undetermined joint (:func:`veloce_pin.identification.separation.design_separating_trajectory`:
    rivals by the smallest principal angle, undetermined joints by the predicted F statistic of the named size),
    the other accepted effects projected out; written to ``path``."""
    from veloce_pin.commands.excite import separation_lines
    from veloce_pin.identification.separation import PresenceTest, SeparationPair, design_separating_trajectory
    from veloce_pin.sim.trajectories import write_trajectory_csv

    groups = [g for g in j.get("ambiguities", []) if g.get("kind", "rivals") == "rivals"]
    undetermined = [g for g in j.get("ambiguities", []) if g.get("kind") == "undetermined"]
    if not groups and not undetermined:
        return {"written": None, "reason": "no ambiguity: nothing to separate"}
    pairs = [SeparationPair(g["accepted"], r, tuple(g["joints"])) for g in groups for r in g["candidates"][1:]]
    presence = [PresenceTest.from_group(g) for g in undetermined]
    others = [(e["name"], tuple(e["joints"])) for e in j["effects"]
              if not any(e["name"] == g["accepted"] and set(e["joints"]) <= set(g["joints"]) for g in groups)]
    res = design_separating_trajectory(pairs, params, others, presence=presence, heldout_fraction=heldout_fraction)
    write_trajectory_csv(path, res.trajectory)
    return dict(res.to_dict(), written=str(path), lines=separation_lines(res))


def _load(args, path, model=None, fit: bool = True):
    """One log in any known format, with the command's ``--map``, ``--joints`` and ``--topic``. A log to ``fit`` on
    (or to select on) is checked here, the file named in the error
    (:func:`veloce_pin.measurement.checks.check_excitation`: joint count, samples, bounds, motion of every scored
    joint, recorded torque, measured velocity on the positions' scale, a ``--window-ms`` window; the engine checks the
    window it chooses); a log a written model is applied to may be at rest, but must have recorded a torque. With a
    URDF ``model``, its joints name the log's and its limits bound the positions and torques
    (:meth:`veloce_pin.diagnosis.urdf_model.UrdfModel.check_log`)."""
    from veloce_pin.measurement.checks import check_excitation
    from veloce_pin.measurement.logs import load_log

    joint_names = None if model is None else model.joint_names
    log = load_log(path, mapping=args.map, joints=args.joints, topic=args.topic, joint_names=joint_names)
    window_s = _window_s(args, None) if fit else None  # a window given in ms is checked here, naming the file
    check_excitation(log, n_joints=None if joint_names is None else len(joint_names),
                     window_s=window_s if isinstance(window_s, float) else None,
                     require="scored" if fit else "none", source=str(path))
    if model is not None:
        model.check_log(log, source=str(path))
    return log


def _print_applied(a, as_json: bool) -> None:
    j = a.to_json()
    if as_json:
        print(json.dumps(j, indent=2))
        return
    print(f"Diagnosed model {a.source} applied (no refit) to {len(a.segments)} log(s) of {a.model_name}, "
          f"{j['samples']} samples")
    print("  joint  raw: before    after   smoothed: before    after   [N m RMS]")
    for i in range(len(a.joint_names)):
        print(f"  {i + 1:5d} {j['residual_rms_raw_before_Nm'][i]:13.3f} {j['residual_rms_raw_after_Nm'][i]:8.3f} "
              f"{j['residual_rms_before_Nm'][i]:18.3f} {j['residual_rms_after_Nm'][i]:8.3f}")
    print(f"  {'sum':>5s} {j['residual_rms_raw_before_sum_Nm']:13.3f} {j['residual_rms_raw_after_sum_Nm']:8.3f} "
          f"{j['residual_rms_before_sum_Nm']:18.3f} {j['residual_rms_after_sum_Nm']:8.3f}")
    for line in a.domain_lines():
        print(f"  warning: {line}")
    motion = a.motion_line()
    if motion:
        print(f"  {motion}")


def _run_apply_urdf(args) -> int:
    """``--apply DIR/augmented_model.yaml``: the URDF (``--urdf`` or the file's) + the written effects on LOG(s)."""
    from veloce_pin.diagnosis.apply import apply_model
    from veloce_pin.diagnosis.report import (
        fitted_domain,
        fitted_motion,
        load_augmented_model,
        nominal_lock,
        nominal_urdf,
        read_model_file,
        signal_settings,
    )
    from veloce_pin.diagnosis.urdf_model import UrdfModel

    head = read_model_file(args.apply)
    urdf = nominal_urdf(head, args.apply)  # the nominal entry checked before it is used
    lock = args.lock if args.urdf else nominal_lock(head, args.apply)
    model = UrdfModel(args.urdf or urdf, lock=lock)
    spec, effects = load_augmented_model(args.apply, model, document=head)
    window_s, degree = signal_settings(spec, args.apply)
    logs = [_load(args, p, model, fit=False) for p in args.log]
    a = apply_model(logs, model, effects, window_s=window_s, degree=degree, source=str(args.apply),
                    domain=fitted_domain(spec, len(model.joint_names), args.apply),
                    motion=fitted_motion(spec, len(model.joint_names), args.apply))
    _print_applied(a, args.json)
    return 0


def _run_veloce(args, t0) -> int:
    """``--model consistent|as-published|PARAMS_FILE``: the VELOCE workflow
    (:func:`veloce_pin.diagnosis.veloce.run_diagnosis`), incl. the simulation gap and the
    augmented parameter file ``augmented_params.yaml`` in ``--out``."""
    from veloce_pin.diagnosis import veloce as mod
    from veloce_pin.diagnosis.report import text_summary
    from veloce_pin.exceptions import ModelError

    model = mod.load_nominal_model(args.model or "consistent", forearm=args.forearm)
    if args.apply:
        return _run_apply_veloce(args, model)
    if args.validate:
        raise ArgumentError("--validate needs --urdf (the VELOCE workflow fits on every LOG given, each with its "
                            "scenario payload and controller replay)")
    logs = [_load(args, p) for p in args.log]
    for p, lg in zip(args.log, logs):
        if lg.n_joints != 4:
            raise ModelError(f"{p}: the VELOCE model has 4 joints, this log has {lg.n_joints}")
    d = mod.run_diagnosis(logs[0] if len(logs) == 1 else logs, model, simulate=not args.no_simulate,
                          include=args.effects,
                          heldout_fraction=args.heldout_fraction, window_s=_window_s(args),
                          bias_correction=not args.no_bias_correction)
    if args.out:
        d.write_outputs(args.out, force=args.force)
    d.elapsed_s = time.perf_counter() - t0
    j = d.to_json()
    if args.suggest_experiment:
        j["suggested_experiment"] = _suggest_experiment(j, model.base_params, args.suggest_experiment,
                                                          args.heldout_fraction)
    if args.json:
        print(json.dumps(j, indent=2))
    else:
        print(text_summary(d.result))
        for line in ambiguity_lines(j):
            print(line)
        se = j.get("suggested_experiment")
        if se:
            print(f"suggested experiment: {se['written'] or se['reason']}")
            for line in se.get("lines", []):
                print(f"  {line}")
        gaps = [("", j["simulation_gap_before"], j["simulation_gap_after"])]
        gaps += [(f" (log {o['log']})", o["before"], o["after"]) for o in j.get("simulation_gap_other_logs", [])]
        if len(gaps) > 1:
            gaps[0] = (" (log 1)",) + gaps[0][1:]
        for what, *pair in gaps:
            for key, g in zip(("simulation_gap_before", "simulation_gap_after"), pair):
                if g and g.get("available"):
                    print(f"{key}{what}: RMSET model {1e4 * g['rmset_cm']:.2f} um vs measured "
                          f"{1e4 * g['measured_rmset_cm']:.2f} um; commanded-torque RMS gap per joint "
                          f"{', '.join(f'{x:.3f}' for x in g['torque_rms_gap_Nm'])} N m")
                elif g:
                    print(f"{key}{what}: not computed ({g.get('reason')})")
        for n in j["augmented_parameters"]["notes"]:
            print(f"note: {n}")
        if j["simulation_gap_before"] and j["simulation_gap_before"].get("available"):
            print(f"Verdict with the simulation gap: {j['verdict']}")
        where = f", outputs in {args.out} (augmented_params.yaml loads with --model)" if args.out else ""
        print(f"(wall time {d.elapsed_s:.1f} s{where})")
    return 0


def _run_apply_veloce(args, nominal) -> int:
    """``--model SPEC --apply DIR/augmented_params.yaml``: the VELOCE nominal model vs the augmented parameter file
    on LOG(s), each with the scenario payload of its log (:meth:`VeloceModel.for_log`), no refit."""
    from veloce_pin.diagnosis import veloce as mod
    from veloce_pin.diagnosis.apply import apply_model

    aug = mod.load_nominal_model(args.apply, forearm=args.forearm)
    logs = [_load(args, p, fit=False) for p in args.log]
    payloads = {json.dumps(lg.meta.get("scenario"), default=str, sort_keys=True) for lg in logs}
    if len(payloads) > 1:
        raise ArgumentError("--apply with the VELOCE model: the logs are of different scenarios (payloads); apply one "
                            "log at a time")
    a = apply_model(logs, nominal.for_log(logs[0]), after_model=aug.for_log(logs[0]),
                    window_s=_window_s(args), source=str(args.apply), **_veloce_fitted_motion(args.apply))
    _print_applied(a, args.json)
    return 0


def _veloce_fitted_motion(params_path) -> dict:
    """The motion a VELOCE augmented parameter file was fitted on, as :func:`apply_model`'s ``domain`` and
    ``motion``: the ``fitted_domain`` and ``fitted_motion`` of the engine's ``augmented_model.yaml`` that the same
    diagnosis wrote beside it (one output set, :func:`veloce_pin.files.output_folder`); none without that file (the
    parameter file itself holds parameters only, so a copied-away file has no recorded motion and none is
    reported)."""
    from pathlib import Path

    from veloce_pin.diagnosis.report import fitted_domain, fitted_motion, read_model_file

    path = Path(params_path).with_name("augmented_model.yaml")
    if not path.is_file():
        return {}
    spec = read_model_file(path)
    spec = spec if isinstance(spec, dict) else {}
    return {"domain": fitted_domain(spec, 4, path), "motion": fitted_motion(spec, 4, path)}
