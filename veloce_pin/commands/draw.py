"""``veloce-pin draw [--pose x y z alpha] --out FILE.png [--frames]``: 3-D drawing of the robot.

Drawn from the Pinocchio closed-chain model's frame placements (:mod:`veloce_pin.robot.drawing`).
An unreachable pose is reported as one line on stderr with exit code 2 (the package's
UnreachablePoseError, naming the chain); no file is written then.
"""

from __future__ import annotations

import math

from veloce_pin.exceptions import ArgumentError

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "draw"
HELP = "draw the robot in 3-D (base, actuators, rear arms, parallelograms, plate halves, tool) to a PNG"

#: resolutions of the PNG a drawing accepts [dots per inch]. ASSUMED: below 10 the 7 x 6 in figure is a few dozen
#: pixels; 1200 (a print resolution) already gives 8400 x 7200 pixels, far more gives a memory error, not a picture
DPI_RANGE = (10, 1200)


def add_arguments(p) -> None:
    p.add_argument("--pose", nargs=4, type=float, metavar=("X_M", "Y_M", "Z_M", "ALPHA_RAD"), default=None,
                   help="platform pose: x, y, z of the upper plate half [m] and tool angle alpha [rad] "
                        "(default: the home pose 0 0 -0.55 0)")
    p.add_argument("--out", metavar="FILE.png", required=True, help="output PNG file (written atomically)")
    p.add_argument("--frames", action="store_true", help="label the main frame names of the model")
    p.add_argument("--params", metavar="FILE", help="parameter file (YAML/TOML); default: the toolkit's defaults")
    p.add_argument("--dpi", type=int, default=100,
                   help=f"resolution of the PNG [dots per inch], {DPI_RANGE[0]}..{DPI_RANGE[1]} (default 100)")


def run(args) -> int:
    if not DPI_RANGE[0] <= args.dpi <= DPI_RANGE[1]:
        raise ArgumentError(f"--dpi must be in {DPI_RANGE[0]}..{DPI_RANGE[1]} dots per inch, got {args.dpi}")
    if args.pose is not None and not all(math.isfinite(v) for v in args.pose):
        raise ArgumentError(f"--pose must be 4 finite numbers (x, y, z [m], alpha [rad]), got {args.pose}")
    from veloce_pin.files import check_figure_file
    from veloce_pin.params import resolve_params
    from veloce_pin.robot.drawing import save_drawing

    check_figure_file(args.out, "--out", formats=("png",))
    print(save_drawing(args.out, args.pose, params=resolve_params(args.params), frames=args.frames, dpi=args.dpi))
    return 0
