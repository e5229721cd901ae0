"""``veloce-pin reproduce``: the toolkit's main job (see :mod:`veloce_pin.reporting.reproduce`)."""

from __future__ import annotations

import sys

from veloce_pin.sim.settings import DEFAULT_ENGINE, ENGINES

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "reproduce"
HELP = ("run the model audit, friction identification and the 2 x 3 experiments; write DIR/report.md with "
        "Tables II-III and Figs. 4-10")


def add_arguments(p):
    p.add_argument("--out", metavar="DIR", default="out/reproduce", help="output folder (default out/reproduce)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty folder veloce-pin did not create (its other files are kept)")
    p.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE,
                   help=f"simulation engine of the runs (default {DEFAULT_ENGINE}, see veloce_pin.sim.settings)")


def run(args) -> int:
    from veloce_pin.files import check_output_folder
    from veloce_pin.progress import ProgressBar
    from veloce_pin.reporting.reproduce import reproduce

    check_output_folder(args.out, force=args.force, what="--out", kind="reproduce")
    bars: dict = {}

    def progress(label, f):
        if args.quiet:
            return
        bar = bars.get(label)
        if bar is None:
            bar = bars[label] = ProgressBar(label, force=True)
        bar(f)
        if f >= 1.0:
            sys.stderr.write("\n")

    def log(msg):
        if not args.quiet:
            print(msg, file=sys.stderr)

    data = reproduce(args.out, progress=progress, log=log, force=args.force, engine=args.engine)
    print(f"wrote {args.out}/report.md ({data['wall_s']:.0f} s)")
    for sc in (1, 2):
        for c in ("pdff", "ex-pdff-1", "ex-pdff-2"):
            r = data["experiments"][f"scenario{sc}/{c}/consistent"]
            print(f"scenario {sc} {c:<10s} RMSET {r['rmset_cm']:.5f} cm  RMSER {r['rmser_deg']:.4f} deg")
    return 0
