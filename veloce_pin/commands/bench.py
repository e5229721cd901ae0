"""``veloce-pin bench [--json]``: time the generated C, the CasADi function, numpy and the full Pinocchio ID."""

from __future__ import annotations

from veloce_pin.exceptions import ArgumentError
from veloce_pin.files import json_text

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "bench"
HELP = ("benchmark C gamma_ff/gamma1_ff/gamma2_ff/gamma3_ff/regressors vs CasADi-from-Python, numpy and full "
        "Pinocchio ID")

#: accepted ranges of --repeats and --samples (inclusive)
REPEATS_RANGE = (1, 1001)
SAMPLES_RANGE = (1, 4096)


def add_arguments(parser):
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--params", default=None, help="parameter file (YAML/TOML) (default: the defaults)")
    parser.add_argument("--repeats", type=int, default=201,
                        help="C: timed runs (median taken; %d..%d, default 201)" % REPEATS_RANGE)
    parser.add_argument("--samples", type=int, default=1024,
                        help="C: varying samples per run (%d..%d, default 1024)" % SAMPLES_RANGE)
    parser.add_argument("--variants", action="store_true",
                        help="also build and time gamma2_ff for the trig/algebraic IK with and without CSE")
    parser.add_argument("--engines", action="store_true",
                        help="also time the simulation engines (reduced, closed-chain): one control period, and "
                             "the real-time factor of scenario 1 with Ex-PDFF II on each")
    parser.add_argument("--write-md", metavar="PATH", default=None,
                        help="also write the figures as Markdown (e.g. codegen/BENCHMARKS.md)")


def run(args) -> int:
    for opt, value, (lo, hi) in (("--repeats", args.repeats, REPEATS_RANGE),
                                 ("--samples", args.samples, SAMPLES_RANGE)):
        if not lo <= value <= hi:
            raise ArgumentError(f"{opt} must be in {lo}..{hi}, got {value}")

    from veloce_pin.dynamics.bench import format_markdown, format_text, run_benchmarks
    from veloce_pin.files import check_output_file, write_text
    from veloce_pin.params import resolve_params

    if args.write_md:
        check_output_file(args.write_md, "--write-md")
    res = run_benchmarks(resolve_params(args.params), repeats=args.repeats, samples=args.samples,
                         variants=args.variants)
    text = format_text(res)
    if args.engines:
        from veloce_pin.sim.reduced import engine_benchmarks, format_engine_benchmarks

        res["engines"] = engine_benchmarks()
        text += "\n" + format_engine_benchmarks(res["engines"])
    if args.write_md:
        write_text(args.write_md, format_markdown(res))
    print(json_text(res) if args.json else text)
    return 0
