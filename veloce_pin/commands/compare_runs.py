"""``veloce-pin compare-runs LOG_A LOG_B``: did the robot change between two repeats of one motion?

Model-free (:mod:`veloce_pin.diagnosis.repeats`): the runs are aligned in time, checked to be repeats (the same
positions), and per joint the torque difference tau_A - tau_B is regressed on the columns of the per-joint friction
and transmission laws and tested against phase-randomised surrogates of itself (the same spectrum, no relation to
the motion), Holm-adjusted over the joints. Use it when two repeats diagnosed separately name different effects:
a joint listed as changed differed between the runs; on the others the difference is no more than noise, or (said
so) a significant difference below the resolution floor (0.1 % of the joint's RMS torque). One recording given as
two runs, a joint moving in one run only, or an overlap under half of either run or under 5 s is refused in one
line; an overlap under 15 s is compared with a warning (the false-alarm rate is above alpha there).

Example (two runs of one excitation trajectory)::

    veloce-pin compare-runs run1.npz run2.npz --json
"""

from __future__ import annotations

import json

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "compare-runs"
HELP = "compare two repeats of one motion, model-free: which joints' torques differ by more than noise"


def add_arguments(p) -> None:
    p.add_argument("log_a", metavar="LOG_A", help="first run (any log format diagnose reads)")
    p.add_argument("log_b", metavar="LOG_B", help="second run of the same motion")
    p.add_argument("--map", metavar="MAP", help="JSON/YAML column mapping for CSVs with other column names")
    p.add_argument("--topic", metavar="TOPIC", help="ROS bag: the sensor_msgs/JointState topic (when several)")
    p.add_argument("--effects", nargs="+", metavar="NAME",
                   help="the per-joint laws whose change is tested (default: coulomb_friction viscous_friction "
                        "stribeck_friction position_spring torque_gain)")
    p.add_argument("--surrogates", type=int, default=2000,
                   help="phase-randomised surrogates per joint (default 2000)")
    p.add_argument("--alpha", type=float, default=0.05,
                   help="level of the Holm-adjusted p below which a joint changed (default 0.05)")
    p.add_argument("--seed", type=int, default=0, help="seed of the surrogates (default 0)")
    p.add_argument("--json", action="store_true", help="print the JSON result instead of the text summary")


#: most surrogates per joint [-]. ASSUMPTION: 1e5 resolves a p-value to 1e-5, far below any Holm-adjusted level
#: of a 7-joint arm; more costs time and memory (one spectrum per surrogate) for nothing
MAX_SURROGATES = 100_000


def run(args) -> int:
    from veloce_pin.commands._validate import at_least, distinct_logs, fraction
    from veloce_pin.diagnosis.effects import default_joint_effects
    from veloce_pin.diagnosis.repeats import compare_repeats
    from veloce_pin.measurement.logs import load_log

    at_least("--surrogates", args.surrogates, 19, MAX_SURROGATES, "the p-value's resolution gains nothing beyond")
    at_least("--seed", args.seed, 0)
    fraction("--alpha", args.alpha)
    distinct_logs([args.log_a, args.log_b], "a run compared with itself shows no change whatever the robot")
    effects = default_joint_effects(include=args.effects) if args.effects else None
    a, b = (load_log(p, mapping=args.map, topic=args.topic) for p in (args.log_a, args.log_b))
    r = compare_repeats(a, b, effects=effects, n_surrogates=args.surrogates, alpha=args.alpha, seed=args.seed,
                        sources=(str(args.log_a), str(args.log_b)))
    if args.json:
        print(json.dumps(r.to_json(), indent=2))
    else:
        print("\n".join(r.lines()))
    return 0
