"""``veloce-pin bench [--json]``: time the generated C, the CasADi function, numpy and the full Pinocchio ID."""

from __future__ import annotations

import json
import os

from veloce_pin.dynamics.bench import format_markdown, format_text, run_benchmarks
from veloce_pin.params import resolve_params

NAME = "bench"
HELP = ("benchmark C gamma_ff/gamma1_ff/gamma2_ff/gamma3_ff/regressors vs CasADi-from-Python, numpy and full "
        "Pinocchio ID")


def add_arguments(parser):
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--params", default=None, help="parameter file (YAML/TOML) (default: the defaults)")
    parser.add_argument("--repeats", type=int, default=201, help="C: timed runs (median taken; 1..1001, default 201)")
    parser.add_argument("--samples", type=int, default=1024, help="C: varying samples per run (1..4096, default 1024)")
    parser.add_argument("--variants", action="store_true",
                        help="also build and time gamma2_ff for the trig/algebraic IK with and without CSE")
    parser.add_argument("--write-md", metavar="PATH", default=None, help="also write the figures as Markdown (e.g. codegen/BENCHMARKS.md)")


def run(args) -> int:
    if not 1 <= args.repeats <= 1001:
        raise SystemExit("veloce-pin bench: --repeats must be in 1..1001")
    if not 1 <= args.samples <= 4096:
        raise SystemExit("veloce-pin bench: --samples must be in 1..4096")
    res = run_benchmarks(resolve_params(args.params), repeats=args.repeats, samples=args.samples, variants=args.variants)
    if args.write_md:
        tmp = f"{args.write_md}.tmp{os.getpid()}"
        with open(tmp, "w") as fh:
            fh.write(format_markdown(res))
        os.replace(tmp, args.write_md)
    print(json.dumps(res, indent=2) if args.json else format_text(res))
    return 0
