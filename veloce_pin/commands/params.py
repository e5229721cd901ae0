"""``veloce-pin params``: list the parameters (value, unit, published or ASSUMED) or write them to a file."""

from __future__ import annotations

from veloce_pin.exceptions import ArgumentError
from veloce_pin.files import json_text

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "params"
HELP = "list the VELOCE parameters with units and sources, or write them as a YAML file to edit"


def add_arguments(p):
    p.add_argument("--write", metavar="FILE.yaml",
                   help="write the parameters (default or --params) as an editable file: YAML, or TOML / JSON by "
                        "the suffix .toml / .json")
    p.add_argument("--params", metavar="FILE", help="a parameter file to validate and show instead of the defaults")
    p.add_argument("--json", action="store_true")


def run(args) -> int:
    from veloce_pin.files import check_document_file
    from veloce_pin.params import SPEC, default_params, load_params

    if args.write is not None:
        if args.json:
            raise ArgumentError("--json prints the parameter list; --write writes a file (the format by its suffix): "
                                "give one of them")
        check_document_file(args.write, "--write")
    p = load_params(args.params) if args.params else default_params()
    if args.write:
        p.save(args.write)
        print(f"wrote {args.write}")
        return 0
    raw = p.to_dict()
    rows = [{"key": f"{s}.{k}", "value": raw[s][k], "unit": e.unit, "source": e.source, "meaning": e.doc}
            for s, entries in SPEC.items() for k, e in entries.items()]
    if args.json:
        print(json_text(rows))
        return 0
    for r in rows:
        print(f"{r['key']:<44s} {str(r['value']):<34s} [{r['unit']}]  {r['source']}")
    return 0
