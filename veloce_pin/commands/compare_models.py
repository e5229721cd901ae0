"""``veloce-pin compare-models``: Gamma of eq. (7) against the full closed-chain rigid-body dynamics.

Along the scenario's reference trajectory and at random reachable states (see
:mod:`veloce_pin.reporting.audit`). With ``--forearm point-mass`` (assumption 2 of the paper, exact) the
two models agree to rounding; with ``--forearm uniform-rod`` the gap is the error of assumption 2.
"""

from __future__ import annotations

from veloce_pin.files import json_text

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "compare-models"
HELP = "compare the paper's model (7) with the full closed-chain Pinocchio dynamics (errors per joint, N m and %)"


def add_arguments(p) -> None:
    p.add_argument("--forearm", choices=["point-mass", "uniform-rod"], default="point-mass",
                   help="forearm rod model of the full dynamics (default point-mass)")
    p.add_argument("--scenario", type=int, choices=[1, 2], default=1,
                   help="reference trajectory / payload (default 1)")
    p.add_argument("--params", metavar="FILE", help="parameter file (YAML/TOML); default: the toolkit's defaults")
    p.add_argument("--n-random", type=int, default=200, help="random reachable states (default 200)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--stride", type=int, default=1, help="use every STRIDE-th trajectory sample (default 1)")
    p.add_argument("--model", choices=["gamma", "gamma3"], default="gamma",
                   help="model held against the full dynamics: gamma (eq. (7), default) or gamma3 (eq. (6) + rod "
                        "rotary inertia for --forearm, the rigid-body part of Gamma^3)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def _text(r: dict) -> str:
    s = r["settings"]
    pj = r["per_joint"]
    name, sym = ("model (7)", "tau_7") if "model" not in s else ("Gamma^3 (rigid part)", "tau_G3")
    lines = [f"{name} vs full closed-chain dynamics: forearm {s['forearm']}, scenario {s['scenario']} "
             f"(payload {s['payload_kg']} kg), {s['trajectory_samples']} trajectory + {s['n_random']} "
             "random samples",
             f"  max |tau_full - {sym}| = {r['max_abs_err_Nm']:.3e} N m, RMS {r['rms_abs_err_Nm']:.3e} N m, "
             f"max relative error {r['max_rel_err']:.3e} (of max |tau_full| = {r['max_abs_tau_full_Nm']:.4g} N m)",
             "  joint   max err [N m]   RMS err [N m]   max err [%]   RMS err [%]"]
    for j in range(4):
        lines.append(f"  {j + 1:5d}   {pj['max_abs_err_Nm'][j]:13.3e}   {pj['rms_abs_err_Nm'][j]:13.3e}   "
                     f"{pj['max_rel_pct'][j]:11.4f}   {pj['rms_rel_pct'][j]:11.4f}")
    for name, st in r["sets"].items():
        lines.append(f"  {name:10s}: max {st['max_abs_err_Nm']:.3e} N m, RMS {st['rms_abs_err_Nm']:.3e} N m, "
                     f"max rel {st['max_rel_err']:.3e} ({st['n_samples']} samples)")
    lines.append(f"  full closed-chain inverse dynamics: {r['cost_per_sample_us']:.0f} us per sample "
                 "(Python + Pinocchio)")
    return "\n".join(lines)


#: most random states compared [-]. ASSUMPTION: 1e6 (tens of MB per (n, 4) array; the comparison's statistics
#: settle within a few hundred states)
MAX_RANDOM_STATES = 1_000_000


def run(args) -> int:
    from veloce_pin.commands._validate import at_least
    from veloce_pin.params import resolve_params
    from veloce_pin.reporting.audit import compare_models

    at_least("--n-random", args.n_random, 0, MAX_RANDOM_STATES, "memory: several (n, 4) arrays per model")
    at_least("--stride", args.stride, 1)
    at_least("--seed", args.seed, 0)
    r = compare_models(resolve_params(args.params), forearm=args.forearm, scenario=args.scenario,
                       n_random=args.n_random, seed=args.seed, trajectory_stride=args.stride,
                       model=args.model)
    print(json_text(r) if args.json else _text(r))
    return 0
