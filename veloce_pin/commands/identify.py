"""``veloce-pin identify LOG.csv [--method ols|wls|physical|iv|physical-iv] [--json] [--out PARAMS.yaml]``: the base
parameters of Gamma^2 (eq. (11)) from a log, see :mod:`veloce_pin.identification.base_parameters`."""

from __future__ import annotations

from veloce_pin.exceptions import ArgumentError
from veloce_pin.files import json_text
from veloce_pin.identification.settings import (
    DEFAULT_DECIMATION,
    DEFAULT_DEGREE,
    DEFAULT_V_MIN_RAD_S,
    DEFAULT_WINDOW_S,
    METHODS,
    TORQUE_TIMINGS,
)

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "identify"
HELP = "identify the 23 base parameters of Gamma^2 (inertial, actuator, friction) from a log; write a parameter file"


def add_arguments(parser):
    parser.add_argument("log", metavar="LOG.csv",
                        help="a VELOCE log (t_s, q1..4_rad, tau1..4_Nm), e.g. from `veloce-pin simulate`")
    parser.add_argument("--method", choices=METHODS, default="physical",
                        help="ols, wls (joints weighted by 1/residual variance, iterated), physical (bounded, "
                             "default), iv / physical-iv (instrumental variables on the log's reference "
                             "qref1..4_rad: no closed-loop noise bias; physical-iv is bounded)")
    parser.add_argument("--model", metavar="PARAMS.yaml", default=None,
                        help="model the log is identified against (geometry, nominal values; default: the defaults; "
                             "a scenario payload recorded in the log is added)")
    parser.add_argument("--out", metavar="PARAMS.yaml", default=None, help="write the identified parameter file")
    parser.add_argument("--window", type=float, default=DEFAULT_WINDOW_S,
                        help=f"filter window [s] (default {DEFAULT_WINDOW_S})")
    parser.add_argument("--degree", type=int, default=DEFAULT_DEGREE,
                        help=f"local polynomial degree (default {DEFAULT_DEGREE})")
    parser.add_argument("--decimation", type=int, default=DEFAULT_DECIMATION,
                        help=f"keep every n-th sample (default {DEFAULT_DECIMATION})")
    parser.add_argument("--v-min", type=float, default=DEFAULT_V_MIN_RAD_S,
                        help=f"leave out rows with |q'| below [rad/s] (default {DEFAULT_V_MIN_RAD_S})")
    parser.add_argument("--torque-timing", choices=TORQUE_TIMINGS, default="zoh",
                        help="zoh: commanded torque held over the period (default)")
    parser.add_argument("--validate", metavar="LOG2.csv", default=None,
                        help="another log to validate on (nominal vs identified)")
    parser.add_argument("--figure", metavar="FIG.png", default=None,
                        help="validation figure (with --validate): .png, .pdf or .svg")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def _joined(values) -> str:
    return ", ".join(f"{v:.4f}" for v in values)


def run(args) -> int:
    if args.figure and not args.validate:
        raise ArgumentError("--figure needs --validate LOG2.csv (the figure shows the validation)")

    from veloce_pin.commands._validate import (
        at_least,
        distinct_logs,
        filter_degree,
        naming_file,
        non_negative,
        positive,
    )
    from veloce_pin.files import check_document_file, check_figure_file
    from veloce_pin.identification.base_parameters import identify, validate
    from veloce_pin.measurement.checks import check_excitation
    from veloce_pin.measurement.logs import read_log
    from veloce_pin.params import resolve_params
    from veloce_pin.sim.trajectories import scenario_params

    positive("--window", args.window, "s")
    filter_degree("--degree", args.degree)
    at_least("--decimation", args.decimation, 1)
    non_negative("--v-min", args.v_min, "rad/s")
    if args.out:
        check_document_file(args.out, "--out")
    if args.figure:
        check_figure_file(args.figure, "--figure")
    log = read_log(args.log)
    vlog = None
    if args.validate:
        distinct_logs([args.log, args.validate], "--validate is the log fitted on: a validation scores the model "
                      "on another run")
    if args.validate:  # checked before the fit: a bad validation log leaves no --out file behind
        vlog = read_log(args.validate)
        with naming_file(args.validate):
            check_excitation(vlog, n_joints=4, window_s=args.window, degree=args.degree, require="all",
                             source="validation log")
    p_user = resolve_params(args.model)
    p = scenario_params(p_user, int(log.meta["scenario"])) if log.meta.get("scenario") in (1, 2) else p_user
    with naming_file(args.log):
        est = identify(log, p, args.method, window_s=args.window, degree=args.degree, decimation=args.decimation,
                       v_min_rad_s=args.v_min, torque_timing=args.torque_timing)
    d = est.to_dict()
    if args.out or args.validate:
        # NonPhysicalEstimateError (a ParameterError) ends the command with exit code 2 (veloce_pin.cli)
        p_id = est.as_params(p_user)  # the log's known scenario payload is taken out (file keeps the model's)
        if vlog is not None:
            p_nom, p_v = p_user, p_id
            if vlog.meta.get("scenario") in (1, 2):
                p_nom, p_v = (scenario_params(x, int(vlog.meta["scenario"])) for x in (p_user, p_id))
            with naming_file(args.validate):
                d["validation"] = validate(vlog, {"nominal": p_nom, "identified": p_v}, figure=args.figure)
        if args.out:  # last: a run that fails writes no parameter file
            p_id.save(args.out)
            d["out"] = args.out
    if args.json:
        print(json_text(d))
        return 0
    print(f"base-parameter identification ({est.method}) of {args.log}: {est.n_rows} rows, "
          f"cond {est.condition_number:.1f}, residual RMS per joint {_joined(est.residual_rms_Nm)} N m")
    print(f"{'base parameter':<16} {'estimate':>12} {'stderr':>10} {'rel':>7} {'nominal':>12}  unit")
    for r in d["parameters"]:
        rel = "" if r["relative_stderr"] is None else f"{100 * r['relative_stderr']:.2f}%"
        flag = "  (at bound)" if r["at_bound"] else ""
        print(f"{r['name']:<16} {r['estimate']:>12.6g} {r['stderr']:>10.3g} {rel:>7} {r['nominal']:>12.6g}  "
              f"{r['unit']}{flag}")
    if d["non_physical"]:
        print(f"NON-PHYSICAL: {', '.join(d['non_physical'])} (use --method physical)")
    if "out" in d:
        print(f"wrote {d['out']}")
    if "validation" in d:
        for name, m in d["validation"]["models"].items():
            print(f"validation {name}: residual RMS per joint {_joined(m['residual_rms_Nm'])} N m "
                  f"(moving samples: {_joined(m['residual_rms_moving_Nm'])} N m)")
    return 0
