"""``veloce-pin torque``: joint torques of a model (gamma, gamma1, gamma2, gamma3, full) on a states CSV.

See :mod:`veloce_pin.dynamics.torques` for the models and the file formats. Bad input (missing file or
column, non-number, NaN, unreachable pose) is reported as one line naming the file, column and row,
exit code 2.
"""

from __future__ import annotations

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "torque"
HELP = "joint torques tau1_Nm..tau4_Nm of a model (gamma, gamma1, gamma2, gamma3, full) on a CSV of Cartesian states"


def add_arguments(p) -> None:
    from veloce_pin.dynamics.settings import CONVENTIONS, FOREARM_MODES, TORQUE_MODELS

    p.add_argument("--model", choices=TORQUE_MODELS, required=True,
                   help="gamma (eq. (7)), gamma1 (eq. (9)), gamma2 (eq. (11)), gamma3 (Gamma^2 + rod rotary inertia) "
                        "or full (closed-chain Pinocchio ID + the drive terms of Gamma^2)")
    p.add_argument("--forearm", choices=FOREARM_MODES, default="uniform-rod",
                   help="rod model of gamma3 and full (default uniform-rod; point-mass: gamma3 = gamma2)")
    p.add_argument("--convention", choices=CONVENTIONS, default="consistent", help="J of eq. (9) (default consistent)")
    p.add_argument("--params", metavar="FILE", help="parameter file (YAML/TOML); default: the toolkit's defaults")
    p.add_argument("--states", metavar="STATES.csv", required=True,
                   help="CSV with columns x_m, y_m, z_m, alpha_rad, dx_m_s, ..., ddalpha_rad_s2")
    p.add_argument("--out", metavar="TAU.csv", required=True, help="output CSV (tau1_Nm..tau4_Nm, one row per state)")


def run(args) -> int:
    from veloce_pin.dynamics.torques import model_torque, read_states, write_torques
    from veloce_pin.params import resolve_params

    p = resolve_params(args.params)
    X, Xd, Xdd = read_states(args.states, p)
    tau = model_torque(p, args.model, X, Xd, Xdd, args.convention, args.forearm)
    write_torques(args.out, tau)
    print(f"wrote {len(tau)} rows of {args.model} torques to {args.out}")
    return 0
