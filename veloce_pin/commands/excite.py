"""``veloce-pin excite [--duration S] --out TRAJ.csv``: design an exciting trajectory for the full
identification of Gamma^2 (eq. (11)), see :mod:`veloce_pin.identification.excitation`."""

from __future__ import annotations

import json

from veloce_pin.identification.settings import EXCITATION_DURATION_S, EXCITATION_MAX_FREQUENCY_HZ

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "excite"
HELP = "optimise a Fourier-series Cartesian trajectory so that the stacked base regressor is well conditioned"


def add_arguments(parser):
    parser.add_argument("--out", required=True, metavar="TRAJ.csv",
                        help="trajectory CSV to write (veloce-pin simulate --trajectory)")
    parser.add_argument("--duration", type=float, default=EXCITATION_DURATION_S,
                        help=f"duration T [s] (default {EXCITATION_DURATION_S})")
    parser.add_argument("--max-frequency", type=float, default=EXCITATION_MAX_FREQUENCY_HZ,
                        help=f"highest harmonic [Hz] (default {EXCITATION_MAX_FREQUENCY_HZ}); H = round(f T) harmonics")
    parser.add_argument("--params", default=None,
                        help="parameter file (YAML/TOML) of the model (default: the defaults)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random starting point (default 0)")
    parser.add_argument("--max-iter", type=int, default=200, help="SLSQP iteration limit (default 200)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def run(args) -> int:
    from veloce_pin.identification.excitation import design_exciting_trajectory
    from veloce_pin.params import resolve_params
    from veloce_pin.sim.trajectories import write_trajectory_csv

    p = resolve_params(args.params)
    res = design_exciting_trajectory(p, args.duration, max_frequency_hz=args.max_frequency, seed=args.seed,
                                     max_iter=args.max_iter)
    write_trajectory_csv(args.out, res.trajectory)
    d = dict(res.to_dict(), out=args.out)
    if args.json:
        print(json.dumps(d, indent=2))
        return 0
    print(f"wrote {args.out}: {res.series.duration_s} s, {res.series.n_harmonics} harmonics, "
          f"{len(res.trajectory.t_s)} samples")
    print(f"condition number of the column-scaled base regressor: {res.condition_number:.1f} "
          f"(start {res.initial_condition_number:.1f}; paper's reference path: {res.reference_condition_number:.1f})")
    print(f"max joint speed {d['max_joint_speed_rpm']:.0f} rpm (limit 550), max |Gamma^2| {res.max_torque_Nm:.2f} N m "
          f"(limit {res.solver['torque_limit_Nm']:.1f}), max cond(J_m) {res.max_jm_condition_number:.2f}, "
          f"min reach margin {res.min_reach_margin:.3f}")
    print(f"solver: {res.solver['method']}, {res.solver['n_iterations']} iterations, {res.solver['message']}; "
          f"{res.runtime_s:.1f} s")
    return 0
