"""``veloce-pin identify-friction``: friction identification of Sec. V-B (eqs. (17)-(18)) from a log."""

from __future__ import annotations

from veloce_pin.files import json_text
from veloce_pin.identification.settings import FRICTION_V_MIN_RAD_S, FRICTION_WINDOW_S

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "identify-friction"
HELP = "identify f_c, f_v, d per joint from a PD run log (Sec. V-B, eqs. (17)-(18))"


def add_arguments(p):
    p.add_argument("log", metavar="LOG.csv",
                   help="a VELOCE log (t_s, q1..4_rad, tau1..4_Nm; e.g. from `veloce-pin simulate --controller pd`)")
    p.add_argument("--model", metavar="PARAMS.yaml", help="model for H of step 4 (default: the toolkit's parameters; "
                   "the log's scenario payload, if recorded, is added)")
    p.add_argument("--model-convention", choices=("consistent", "as-published"), default="consistent")
    p.add_argument("--window", type=float, default=FRICTION_WINDOW_S,
                   help=f"derivative window [s] (default {FRICTION_WINDOW_S})")
    p.add_argument("--v-min", type=float, default=FRICTION_V_MIN_RAD_S,
                   help=f"leave out samples with |q'| below this [rad/s] (default {FRICTION_V_MIN_RAD_S})")
    p.add_argument("--json", action="store_true")


def run(args) -> int:
    from veloce_pin.commands._validate import naming_file, non_negative, positive
    from veloce_pin.identification.friction import identify_friction
    from veloce_pin.measurement.logs import read_log
    from veloce_pin.params import default_params, load_params
    from veloce_pin.sim.trajectories import scenario_params

    positive("--window", args.window, "s")
    non_negative("--v-min", args.v_min, "rad/s")
    log = read_log(args.log)
    p = load_params(args.model) if args.model else default_params()
    if log.meta.get("scenario") in (1, 2):
        p = scenario_params(p, int(log.meta["scenario"]))
    with naming_file(args.log):
        est = identify_friction(log, p, args.model_convention, window_s=args.window, v_min_rad_s=args.v_min)
    d = est.to_dict()
    if args.v_min == 0:  # eq. (18) on every sample: the paper's case, whose at-rest samples bias f_c and f_v
        d["warnings"] = ["--v-min 0 keeps the samples at rest, where the friction is static and the sign of q' is "
                         "noise: f_c and f_v are biased (eq. (18) on all samples; the default leaves them out)"]
    if args.json:
        print(json_text(d))
        return 0
    print(f"friction identification (Sec. V-B) of {args.log}")
    print(f"{'joint':>5} {'fc [N m]':>18} {'fv [N m s/rad]':>18} {'d [N m]':>18} {'cond':>7}  flags")
    for j in d["joints"]:
        se = j["stderr"]
        print(f"{j['joint']:>5} {j['fc']:>9.4f} ± {se['fc']:<6.4f} {j['fv']:>9.4f} ± {se['fv']:<6.4f} "
              f"{j['d']:>9.4f} ± {se['d']:<6.4f} {j['condition_number']:>7.2f}  {', '.join(j['non_physical']) or '-'}")
    s = d["settings"]
    print(f"settings: {s['derivatives']}; samples with |q'| < {s['v_min_rad_s']} rad/s left out")
    for w in d.get("warnings", []):
        print(f"warning: {w}")
    return 0
