"""``veloce-pin torque``: joint torques of a model (gamma, gamma1, gamma2, gamma3, full) on a states CSV.

See :mod:`veloce_pin.dynamics.torques` for the models and the file formats. Bad input (missing file or
column, non-number, NaN, unreachable pose) is reported as one line naming the file, column and row,
exit code 2.
"""

from __future__ import annotations

from veloce_pin.exceptions import ArgumentError

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "torque"
HELP = "joint torques tau1_Nm..tau4_Nm of a model (gamma, gamma1, gamma2, gamma3, full) on a CSV of Cartesian states"


def add_arguments(p) -> None:
    from veloce_pin.dynamics.settings import CONVENTIONS, FOREARM_MODES, TORQUE_MODELS

    p.add_argument("--model", choices=TORQUE_MODELS, required=True,
                   help="gamma (eq. (7)), gamma1 (eq. (9)), gamma2 (eq. (11)), gamma3 (Gamma^2 + rod rotary inertia) "
                        "or full (closed-chain Pinocchio ID + the drive terms of Gamma^2)")
    p.add_argument("--forearm", choices=FOREARM_MODES, default=None,
                   help="rod model of gamma3 and full (default uniform-rod; point-mass: gamma3 = gamma2)")
    p.add_argument("--convention", choices=CONVENTIONS, default=None,
                   help="J of eq. (9), for gamma1, gamma2, gamma3 and full (default consistent)")
    p.add_argument("--params", metavar="FILE", help="parameter file (YAML/TOML); default: the toolkit's defaults")
    p.add_argument("--states", metavar="STATES.csv", required=True,
                   help="CSV with columns x_m, y_m, z_m, alpha_rad, dx_m_s, ..., ddalpha_rad_s2")
    p.add_argument("--out", metavar="TAU.csv", required=True, help="output CSV (tau1_Nm..tau4_Nm, one row per state)")


def checked_torques(args, p, X, Xd, Xdd):
    """The torques (N, 4) [N m] of ``args.model`` on the states; a state whose torque is not finite (a velocity or
    acceleration so large that the joint motion overflows, a singular pose) or above the credible
    :data:`veloce_pin.measurement.checks.MAX_ABS_TORQUE_NM` raises one DataError naming the states file and its
    data row. numpy's floating-point warnings are not printed: the non-finite rows are reported."""
    import numpy as np

    from veloce_pin.dynamics.torques import model_torque
    from veloce_pin.exceptions import DataError
    from veloce_pin.measurement.checks import MAX_ABS_TORQUE_NM
    from veloce_pin.robot.kinematics import joint_motion

    with np.errstate(all="ignore"):
        try:
            tau = model_torque(p, args.model, X, Xd, Xdd, args.convention or "consistent",
                               args.forearm or "uniform-rod")
        except DataError:  # the full model stops at the first state whose q', q'' is not finite: find it there
            tau = np.hstack(joint_motion(p, X, Xd, Xdd)[1:3])
            if np.isfinite(tau).all():
                raise
    bad = np.flatnonzero(~(np.abs(tau) <= MAX_ABS_TORQUE_NM).all(axis=1))  # NaN counts as bad
    if bad.size:
        raise DataError(f"{args.states}: data row {bad[0] + 1}: the {args.model} torque is not finite or above the "
                        f"credible {MAX_ABS_TORQUE_NM:.0e} N m (velocity or acceleration too large for the joint "
                        "motion, or a singular pose)")
    return tau


def run(args) -> int:
    from veloce_pin.dynamics.torques import read_states, write_torques
    from veloce_pin.files import check_output_file
    from veloce_pin.params import resolve_params

    unused = [opt for opt, given, models in (("--forearm", args.forearm, ("gamma3", "full")),
                                             ("--convention", args.convention, ("gamma1", "gamma2", "gamma3", "full")))
              if given is not None and args.model not in models]
    if unused:
        raise ArgumentError(f"{', '.join(unused)}: no option of the {args.model} model (it would change nothing)")
    check_output_file(args.out, "--out")
    p = resolve_params(args.params)
    X, Xd, Xdd = read_states(args.states, p)
    tau = checked_torques(args, p, X, Xd, Xdd)
    write_torques(args.out, tau)
    print(f"wrote {len(tau)} rows of {args.model} torques to {args.out}")
    return 0
