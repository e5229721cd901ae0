"""``veloce-pin codegen --out DIR``: write the C99 sources of the feedforward models and regressors."""

from __future__ import annotations

import shlex

from veloce_pin.dynamics.settings import CONVENTIONS, FORMULATIONS
from veloce_pin.files import json_text

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "codegen"
HELP = ("write C99 code (gamma_ff, gamma1_ff, gamma2_ff, gamma3_ff, friction and full regressors) with Makefile, "
        "README, example, bench")


def add_arguments(parser):
    parser.add_argument("--out", default="codegen", help="output directory (created if needed; default: codegen)")
    parser.add_argument("--params", default=None,
                        help="parameter file (YAML/TOML) to bake in (default: the defaults)")
    parser.add_argument("--convention", choices=CONVENTIONS, default="consistent",
                        help="J of eq. (9) (default: consistent)")
    parser.add_argument("--formulation", choices=FORMULATIONS, default="algebraic",
                        help="IK formulation: algebraic (sqrt only, default) or trig (atan2/acos/cos/sin)")
    parser.add_argument("--no-cse", action="store_true", help="disable common-subexpression elimination")
    parser.add_argument("--force", action="store_true",
                        help="write into a non-empty folder veloce-pin did not create (its other files, and its own "
                             "README.md / Makefile / .gitignore, are kept)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def run(args) -> int:
    from veloce_pin.dynamics.codegen import generate
    from veloce_pin.files import check_output_folder
    from veloce_pin.params import resolve_params

    check_output_folder(args.out, force=args.force, kind="codegen")
    p = resolve_params(args.params)
    res = generate(args.out, p, convention=args.convention, formulation=args.formulation, cse=not args.no_cse,
                   force=args.force)
    if args.json:
        print(json_text({"out_dir": str(res.out_dir), "files": list(res.files),
                          "n_instructions": res.n_instructions}))
    else:
        print(f"wrote {len(res.files)} files to {res.out_dir}: {', '.join(res.files)}")
        for k, v in res.n_instructions.items():
            print(f"  {k}: {v} CasADi instructions")
        print(f"build: make -C {shlex.quote(str(res.out_dir))}")  # a shell command the user can paste
    return 0
