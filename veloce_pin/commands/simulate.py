"""``veloce-pin simulate``: one run of the plant with a controller of eqs. (12)-(14)."""

from __future__ import annotations

from veloce_pin.dynamics.settings import CONVENTIONS
from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.files import json_text
from veloce_pin.sim.settings import DEFAULT_ENGINE, ENGINES

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "simulate"
HELP = ("simulate PD / PDFF / Ex-PDFF I / Ex-PDFF II on the plant (reduced or closed-chain engine); print RMSET / "
        "RMSER, write the log")

#: the controllers of eqs. (12)-(14) (:func:`veloce_pin.sim.experiment.run`)
CONTROLLERS = ("pd", "pdff", "ex-pdff-1", "ex-pdff-2")


def add_arguments(p):
    src = p.add_mutually_exclusive_group()
    src.add_argument("--scenario", type=int, choices=(1, 2), default=None,
                     help="reference of scenario 1 (T = 0.5 s) or 2 (T = 0.15 s, 0.2 kg payload); default 1")
    src.add_argument("--trajectory", metavar="TRAJ.csv",
                     help="a trajectory file (e.g. from `veloce-pin excite`), no scenario payload")
    p.add_argument("--controller", choices=CONTROLLERS, default="ex-pdff-2")
    p.add_argument("--plant", metavar="PLANT.yaml", help="plant truth file (default: the built-in VELOCE truth)")
    p.add_argument("--model", metavar="PARAMS.yaml",
                   help="controller's parameter file (default: the toolkit's parameters)")
    p.add_argument("--model-convention", choices=CONVENTIONS, default="consistent")
    p.add_argument("--model-order", type=int, choices=(2, 3), default=2,
                   help="3: the feedforward adds the forearm rods' rotary inertia (Ex-PDFF II: Gamma^3); default 2")
    p.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE,
                   help="simulation engine: reduced (the 4-DOF exact dynamics, compiled) or closed-chain (the URDF "
                        f"tree with its loop closures, the reference); default {DEFAULT_ENGINE} "
                        "(veloce_pin.sim.settings.DEFAULT_ENGINE says why)")
    p.add_argument("--out", metavar="LOG.csv", help="write the log (CSV + LOG.csv.json sidecar with the settings)")
    p.add_argument("--json", action="store_true", help="print a JSON object instead of text")


def check_holding_torque(plant, traj, scenario, model_params=None) -> None:
    """Refuse a plant that cannot hold its load at the start pose: the gravity torque of Gamma (eq. (7), zero
    velocity and acceleration) of the plant's truth (its payload and the scenario's) at the first reference pose
    above the actuators' peak torque [N m] means the drives saturate from the first sample and the robot
    drops the load; the run would end in a kinematics failure instead of a tracking result."""
    import numpy as np

    from veloce_pin.dynamics.models import gamma
    from veloce_pin.params import default_params
    from veloce_pin.sim.plant import load_plant_file
    from veloce_pin.sim.trajectories import SCENARIOS, reference_trajectory, scenario_params

    cfg = load_plant_file(plant)
    if traj is None:
        base = default_params() if model_params is None else model_params
        traj = reference_trajectory(scenario_params(base, scenario), scenario)
        if SCENARIOS[scenario]["payload_kg"]:
            cfg = cfg.with_payload(SCENARIOS[scenario]["payload_kg"])
    z = np.zeros(4)
    tau = np.abs(gamma(cfg.params, traj.X[0], z, z))
    peak = cfg.params.actuator.peak_torque_Nm
    if (tau > peak).any():
        j = int(np.argmax(tau))
        raise DataError(f"plant {plant}: holding the start pose with {cfg.params.inertia.payload_kg:g} kg payload "
                        f"needs |tau{j + 1}| = {tau[j]:.1f} N m, above the actuators' peak torque {peak:g} N m: "
                        "the drives saturate and the robot cannot hold the load (not simulated)")


def run(args) -> int:
    from veloce_pin.files import check_output_file
    from veloce_pin.measurement.logs import write_log
    from veloce_pin.params import default_params, load_params
    from veloce_pin.progress import ProgressBar
    from veloce_pin.sim.experiment import run as run_experiment
    from veloce_pin.sim.trajectories import MIN_TRAJECTORY_SAMPLES, read_trajectory_csv

    if args.controller == "pd":  # no feedforward: these would change nothing
        unused = [f for f, on in (("--model-order", args.model_order != 2),
                                  ("--model-convention", args.model_convention != "consistent")) if on]
        if unused:
            raise ArgumentError(f"{', '.join(unused)}: option(s) of the feedforward; the pd controller has none")
    if args.out:
        check_output_file(args.out, "--out")
        check_output_file(str(args.out) + ".json", "--out sidecar")
    model = load_params(args.model) if args.model else None
    # sampled at the control period and reachable, checked by row (the simulator steps one period per sample)
    traj = read_trajectory_csv(args.trajectory, model or default_params()) if args.trajectory else None
    if traj is not None and len(traj.t_s) < MIN_TRAJECTORY_SAMPLES:
        raise DataError(f"{args.trajectory}: only {len(traj.t_s)} samples ({traj.duration_s:.4g} s); a simulated "
                        f"trajectory needs at least {MIN_TRAJECTORY_SAMPLES} samples at the control period")
    scenario = None if traj is not None else (args.scenario or 1)
    if args.plant:
        check_holding_torque(args.plant, traj, scenario, model)
    label = f"{args.controller} " + (f"scenario {scenario}" if traj is None else "trajectory")
    with ProgressBar(label) as bar:
        res = run_experiment(args.controller, scenario=scenario, trajectory=traj, plant=args.plant,
                             model_params=model, convention=args.model_convention, progress=bar,
                             model_order=args.model_order, engine=args.engine)
    if args.out:
        write_log(args.out, res.log)
    out = res.summary()
    out["log"] = args.out
    if args.json:
        print(json_text(out, default=str))
    else:
        print(f"{label}: RMSET = {res.rmset_cm:.5f} cm, RMSER = {res.rmser_deg:.4f} deg, "
              f"max |tau| = {res.max_abs_torque_Nm:.2f} N m{' (SATURATED)' if res.saturated else ''}, "
              f"closure gap <= {res.max_closure_gap_m:.1e} m, {res.sim_s:.2f} s simulated in {res.wall_s:.2f} s"
              + (f"; log: {args.out}" if args.out else ""))
    return 0
