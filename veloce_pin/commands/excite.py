"""``veloce-pin excite [--duration S] --out TRAJ.csv``: design an exciting trajectory for the full
identification of Gamma^2 (eq. (11)), see :mod:`veloce_pin.identification.excitation`.

``veloce-pin excite --separate EFFECT_A EFFECT_B [--joints J ...] [--other NAME:J,J ...] --out TRAJ.csv``: the
shortest trajectory within the same limits on which the two effects' torque signatures are most distinguishable
(smallest principal angle between their regressors, :mod:`veloce_pin.identification.separation`), e.g. for an
ambiguity reported by ``veloce-pin diagnose``."""

from __future__ import annotations

from veloce_pin.exceptions import ArgumentError
from veloce_pin.files import json_text
from veloce_pin.identification.settings import (
    EXCITATION_DURATION_S,
    EXCITATION_MAX_FREQUENCY_HZ,
    EXCITATION_MAX_ITER,
    SEPARATION_MAX_ITER,
)

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "excite"
HELP = "optimise a Fourier-series Cartesian trajectory so that the stacked base regressor is well conditioned"


def add_arguments(parser):
    parser.add_argument("--out", required=True, metavar="TRAJ.csv",
                        help="trajectory CSV to write (veloce-pin simulate --trajectory)")
    parser.add_argument("--duration", type=float, default=None,
                        help=f"duration T [s] (default {EXCITATION_DURATION_S}; with --separate the shortest of "
                             f"2, 4, 6 s that separates, or exactly T when given)")
    parser.add_argument("--max-frequency", type=float, default=EXCITATION_MAX_FREQUENCY_HZ,
                        help=f"highest harmonic [Hz] (default {EXCITATION_MAX_FREQUENCY_HZ}); H = round(f T) harmonics")
    parser.add_argument("--params", default=None,
                        help="parameter file (YAML/TOML) of the model (default: the defaults)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random starting point (default 0)")
    parser.add_argument("--max-iter", type=int, default=None,
                        help=f"SLSQP iteration limit (default {EXCITATION_MAX_ITER}; with --separate "
                             f"{SEPARATION_MAX_ITER} per candidate duration)")
    parser.add_argument("--separate", nargs=2, metavar=("EFFECT_A", "EFFECT_B"), default=None,
                        help="design the experiment separating two candidate effects (diagnosis effect names, e.g. "
                             "torque_offset gravity_moment) instead of the identification trajectory")
    parser.add_argument("--joints", nargs="+", type=int, default=None, metavar="J",
                        help="--separate: the joints (1-based) of the ambiguity (default all four)")
    parser.add_argument("--other", nargs="+", default=[], metavar="NAME:J,J",
                        help="--separate: other accepted effects to project out, e.g. viscous_friction:1,3")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def run(args) -> int:
    from veloce_pin.commands._validate import at_least, positive
    from veloce_pin.files import check_output_file
    from veloce_pin.identification.excitation import design_exciting_trajectory
    from veloce_pin.params import resolve_params
    from veloce_pin.sim.trajectories import write_trajectory_csv

    duration = EXCITATION_DURATION_S if args.duration is None else args.duration
    positive("--duration", duration, "s")
    positive("--max-frequency", args.max_frequency, "Hz")
    if round(args.max_frequency * duration) < 1:
        raise ArgumentError(f"--max-frequency {args.max_frequency} Hz x --duration {duration} s gives "
                            f"H = round(f T) = {round(args.max_frequency * duration)} harmonics; "
                            "at least 1 is needed")
    if args.max_iter is not None:
        at_least("--max-iter", args.max_iter, 1)
    at_least("--seed", args.seed, 0)
    check_output_file(args.out, "--out")
    p = resolve_params(args.params)
    if args.separate:
        return _run_separate(args, p)
    if args.joints or args.other:
        raise ArgumentError("--joints / --other need --separate EFFECT_A EFFECT_B")
    res = design_exciting_trajectory(p, duration, max_frequency_hz=args.max_frequency, seed=args.seed,
                                     max_iter=EXCITATION_MAX_ITER if args.max_iter is None else args.max_iter)
    write_trajectory_csv(args.out, res.trajectory)
    d = dict(res.to_dict(), out=args.out)
    if args.json:
        print(json_text(d))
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


def parse_other(specs) -> list[tuple[str, tuple[int, ...]]]:
    """``NAME:J,J`` -> (name, joints); a bare NAME acts on all four joints."""
    out = []
    for spec in specs:
        name, _, jj = str(spec).partition(":")
        try:
            joints = tuple(int(j) for j in jj.split(",")) if jj else (1, 2, 3, 4)
        except ValueError:
            raise ArgumentError(f"--other {spec!r}: expected NAME:J,J (e.g. viscous_friction:1,3)") from None
        out.append((name, joints))
    return out


def separation_lines(res) -> list[str]:
    """Text lines of a :class:`veloce_pin.identification.separation.SeparationResult` (criterion before / after)."""
    L = []
    for k, pt in enumerate(res.presence):
        a = res.presence_after[k]
        before = "; ".join(f"{name} {v[k]['f_alone']:.3g}" for name, v in res.presence_before.items())
        th = ", ".join(f"{x:.4g}" for x in pt.theta)
        L.append(f"{pt.effect} on joint {pt.joint} (named size {th}): F statistic of the named size on the log "
                 f"{pt.f_named:.3g}, predicted with a run of the designed trajectory {a['f_predicted']:.3g} (that run "
                 f"alone {a['f_alone']:.3g}; paper's paths alone: {before}; F_crit {pt.f_crit:.3g}, decided from "
                 f"{pt.f_target:.3g}); energy of its torque signature {a['energy_Nm2s']:.3g} N^2 m^2 s (needed "
                 f"{pt.energy_required_Nm2s:.3g}, the log's {pt.energy_named_Nm2s:.3g})")
    for k, pr in enumerate(res.pairs):
        before = "; ".join(f"{name} {v[k]['theta_min_deg']:.2f} deg" for name, v in res.before.items())
        L.append(f"{pr.a} vs {pr.b} on joint(s) {', '.join(map(str, pr.joints))}: smallest principal angle between "
                 f"their torque signatures {res.after[k]['theta_min_deg']:.2f} deg on the designed trajectory "
                 f"(paper's paths: {before})")
    ex = res.excitation
    tried = ", ".join(f"{t['duration_s']:g} s" for t in res.tried)
    target = " and ".join(x for x, on in ((f"{res.target_angle_deg:g} deg", res.pairs),
                                          ("F_joint >= F_target", res.presence)) if on)
    L.append(f"trajectory {ex.series.duration_s:g} s ({tried} "
             f"tried, target {target}), max joint speed {ex.max_joint_speed_rad_s:.2f} rad/s, "
             f"max |Gamma^2| {ex.max_torque_Nm:.2f} N m, max cond(J_m) {ex.max_jm_condition_number:.2f}, min reach "
             f"margin {ex.min_reach_margin:.3f}; {res.runtime_s:.1f} s")
    return L


def _run_separate(args, p) -> int:
    from veloce_pin.identification.separation import SeparationPair, design_separating_trajectory
    from veloce_pin.sim.trajectories import write_trajectory_csv

    joints = tuple(args.joints) if args.joints else (1, 2, 3, 4)
    durations = {} if args.duration is None else {"durations_s": (args.duration,)}
    max_iter = SEPARATION_MAX_ITER if args.max_iter is None else args.max_iter
    res = design_separating_trajectory([SeparationPair(args.separate[0], args.separate[1], joints)], p,
                                       parse_other(args.other), seed=args.seed, max_iter=max_iter,
                                       max_frequency_hz=args.max_frequency, **durations)
    write_trajectory_csv(args.out, res.trajectory)
    if args.json:
        print(json_text(dict(res.to_dict(), out=args.out)))
        return 0
    print(f"wrote {args.out}")
    for line in separation_lines(res):
        print(line)
    return 0
