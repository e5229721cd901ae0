"""``veloce-pin urdf --out DIR``: write veloce.urdf and veloce_closures.yaml from the parameters."""

from __future__ import annotations

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "urdf"
HELP = "write the URDF tree (veloce.urdf) and its loop-closure file (veloce_closures.yaml) from the parameters"


def add_arguments(p) -> None:
    p.add_argument("--out", metavar="DIR", default="urdf", help="output folder (default: urdf)")
    p.add_argument("--params", metavar="FILE", help="parameter file (YAML/TOML); default: the toolkit's defaults")
    p.add_argument("--forearm", choices=["uniform-rod", "point-mass"], default="uniform-rod",
                   help="rod inertias written in the URDF (default uniform-rod; the loader can switch)")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty folder veloce-pin did not create (its veloce.urdf and "
                        "veloce_closures.yaml are replaced, its other files kept)")


def run(args) -> int:
    from veloce_pin.files import check_output_folder, output_folder
    from veloce_pin.params import resolve_params
    from veloce_pin.robot.urdf import write_urdf

    check_output_folder(args.out, force=args.force, what="--out", kind="urdf")
    p = resolve_params(args.params)
    with output_folder(args.out, force=args.force, kind="urdf") as out:
        paths = write_urdf(p, out, forearm=args.forearm)
    for path in paths:
        print(out.final(path))
    return 0
