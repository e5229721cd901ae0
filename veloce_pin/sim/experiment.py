"""Run one experiment: plant x controller on a reference -> log and the metrics (15)-(16).

The controller's model (``model_params``, default: the toolkit's parameters) and the plant's
truth (:class:`veloce_pin.sim.plant.PlantConfig`) are separate. A scenario's own payload is carried
by the plant AND known to the controller's model (Sec. V-D); the plant file's ``payload_kg``
is carried by the plant only.

Metrics: the platform pose is computed from the MEASURED (quantised) joints by forward
kinematics, e = X_d - X_meas, and

    RMSET = sqrt(1/N sum_i (e_x^2 + e_y^2 + e_z^2))   [reported in cm]       (15)
    RMSER = sqrt(1/N sum_i e_alpha^2)                 [reported in deg]      (16)

summed over the N time samples (the text's "i = 1..4 actuators" is a slip, see the notes).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from veloce_pin.dynamics.models import check_convention
from veloce_pin.exceptions import ArgumentError, DataError, SimulationError
from veloce_pin.measurement.logs import Log
from veloce_pin.params import VeloceParams, default_params
from veloce_pin.robot import kinematics as K
from veloce_pin.sim.control import CONTROLLERS, PDFeedforward, feedforward_table, joint_reference
from veloce_pin.sim.plant import Plant, PlantConfig, load_plant_file
from veloce_pin.sim.reduced import ENGINES, make_plant
from veloce_pin.sim.trajectories import SCENARIOS, Trajectory, check_trajectory, reference_trajectory, scenario_params

__all__ = ["RunResult", "rms_errors", "run"]


@dataclass
class RunResult:
    """Outcome of one run. Units in the names; ``log`` is in the project's log schema."""

    log: Log
    X_meas: np.ndarray          # (N, 4) pose from the measured joints [m, m, m, rad]
    error: np.ndarray           # (N, 4) X_d - X_meas
    rmset_cm: float
    rmser_deg: float
    max_abs_torque_Nm: float
    saturated: bool
    n_saturated: int
    max_closure_gap_m: float
    max_drift_m: float
    wall_s: float
    sim_s: float
    settings: dict = field(default_factory=dict)

    def summary(self) -> dict:
        return {"engine": self.settings.get("engine"), "rmset_cm": self.rmset_cm, "rmser_deg": self.rmser_deg,
                "max_abs_torque_Nm": self.max_abs_torque_Nm,
                "saturated": self.saturated, "n_saturated_samples": self.n_saturated,
                "max_closure_gap_m": self.max_closure_gap_m, "max_integrator_drift_m": self.max_drift_m,
                "wall_s": self.wall_s, "sim_s": self.sim_s, "real_time_factor": self.sim_s / self.wall_s,
                "settings": self.settings}


def rms_errors(error: np.ndarray) -> tuple[float, float]:
    """(RMSET [cm], RMSER [deg]) of eqs. (15)-(16) from e = X_d - X_meas (N, 4) [m, rad], N >= 1."""
    error = np.asarray(error, dtype=float)
    if error.ndim != 2 or error.shape[1] != 4:
        raise ArgumentError(f"error must have shape (N, 4) [m, m, m, rad], got {error.shape}")
    if error.shape[0] == 0:
        raise DataError("error has 0 samples; RMSET / RMSER need at least one")
    if not np.isfinite(error).all():
        raise DataError(f"error has a non-finite value at sample {int(np.flatnonzero(~np.isfinite(error).all(1))[0])}"
                        "; RMSET / RMSER need finite pose errors")
    rmset = math.sqrt(float(np.mean(np.sum(error[:, :3] ** 2, axis=1))))
    rmser = math.sqrt(float(np.mean(error[:, 3] ** 2)))
    return 100.0 * rmset, math.degrees(rmser)


def run(controller: str, *, scenario: int | None = 1, trajectory: Trajectory | None = None,
        plant: PlantConfig | str | None = None, model_params: VeloceParams | None = None,
        convention: str = "consistent", progress: Callable[[float], None] | None = None,
        plant_factory: Callable[[PlantConfig], Plant] | None = None, model_order: int = 2,
        engine: str | None = None) -> RunResult:
    """Simulate ``controller`` (``pd``, ``pdff``, ``ex-pdff-1``, ``ex-pdff-2``) on a scenario's
    reference (or on ``trajectory``, e.g. an exciting one, with no scenario payload).

    ``model_params``: the controller's model, a :class:`VeloceParams` (e.g. with identified friction; a file:
    :func:`veloce_pin.params.load_params`); ``plant``: a plant file path or a :class:`PlantConfig` (a dict:
    :func:`veloce_pin.sim.plant.plant_config`) (default: built-in truth). ``trajectory``: sampled at the control
    period, at least :data:`~veloce_pin.sim.trajectories.MIN_TRAJECTORY_SAMPLES` samples
    (:func:`~veloce_pin.sim.trajectories.check_trajectory`). ``convention``: one of
    :data:`veloce_pin.dynamics.settings.CONVENTIONS`. ``progress(fraction)`` is called now and then.
    ``plant_factory(cfg)`` builds the simulated robot (default :class:`Plant`; e.g.
    ``lambda c: Plant(c, extra_torque=f)`` for a model-side joint torque term, as the diagnosis' replay of a
    model does). ``progress`` is e.g. a :class:`veloce_pin.progress.ProgressBar`. ``model_order`` 3: the
    feedforward adds the forearm rods' rotary inertia (Gamma^3, :func:`veloce_pin.sim.control.feedforward_table`).
    ``engine``: ``"reduced"`` or ``"closed-chain"`` (:data:`veloce_pin.sim.settings.ENGINES`; None:
    :data:`veloce_pin.sim.settings.DEFAULT_ENGINE`, whose comment gives the reason for the default), the
    simulated robot when no ``plant_factory`` is given (:func:`veloce_pin.sim.reduced.make_plant`); the
    result's ``engine`` is the plant's (``plant.engine``).
    """
    if controller not in CONTROLLERS:
        raise ArgumentError(f"unknown controller {controller!r}; use one of {', '.join(CONTROLLERS)}")
    if model_params is not None and not isinstance(model_params, VeloceParams):
        raise ArgumentError(f"model_params must be a VeloceParams or None, got {type(model_params).__name__} "
                            f"{model_params!r:.60}; read a parameter file with veloce_pin.params.load_params")
    if plant is not None and not isinstance(plant, (PlantConfig, str, os.PathLike)):
        raise ArgumentError(f"plant must be a PlantConfig, a plant file path or None, got {type(plant).__name__} "
                            f"{plant!r:.60}; build a PlantConfig from a dict with veloce_pin.sim.plant.plant_config")
    check_convention(convention)
    if engine is not None and engine not in ENGINES:
        raise ArgumentError(f"unknown engine {engine!r}; use one of {', '.join(ENGINES)}")
    base = default_params() if model_params is None else model_params
    cfg = plant if isinstance(plant, PlantConfig) else load_plant_file(plant)
    if trajectory is None:
        if scenario not in SCENARIOS:
            raise ArgumentError(f"unknown scenario {scenario!r}; use 1 or 2")
        p_ctrl = scenario_params(base, scenario)
        cfg = cfg.with_payload(SCENARIOS[scenario]["payload_kg"]) if SCENARIOS[scenario]["payload_kg"] else cfg
        traj = reference_trajectory(p_ctrl, scenario)
    else:
        p_ctrl, traj = base, trajectory
    dt = p_ctrl.control.period_s
    check_trajectory(traj, dt)
    ref = joint_reference(p_ctrl, traj)
    ff = feedforward_table(p_ctrl, controller, traj, convention, model_order)
    ctrl = PDFeedforward(p_ctrl.control.kp_Nm_rad, p_ctrl.control.kv_Nms_rad, dt, ref, ff)

    sim = make_plant(cfg, engine) if plant_factory is None else plant_factory(cfg)
    engine_used = getattr(sim, "engine", "closed-chain")
    state = sim.initial_state(traj.X[0])
    N = len(traj.t_s)
    q_meas = np.empty((N, 4)); tau_cmd = np.empty((N, 4))
    n_sat = 0
    t0 = time.perf_counter()
    for k in range(N):
        qm = sim.measure(state)
        tau = ctrl(k, qm)
        q_meas[k], tau_cmd[k] = qm, tau
        if k < N - 1:
            state, _, sat = sim.step(state, tau, dt)
            n_sat += int(sat)
        if progress is not None and k % 200 == 0:
            progress(k / N)
    # pose from the measured joints (FK, Newton started at the reference pose), for (15)-(16)
    X_meas = K.forward_kinematics_path(p_ctrl, q_meas, traj.X)
    wall = time.perf_counter() - t0
    if progress is not None:
        progress(1.0)
    if not (np.all(np.isfinite(q_meas)) and np.all(np.isfinite(tau_cmd))):
        raise SimulationError("non-finite values in the simulated log")
    err = traj.X - X_meas
    rmset, rmser = rms_errors(err)
    settings = {"controller": controller, "scenario": scenario if trajectory is None else None,
                "trajectory": traj.meta, "convention": convention, "kp_Nm_rad": p_ctrl.control.kp_Nm_rad,
                "kv_Nms_rad": p_ctrl.control.kv_Nms_rad, "control_period_s": dt, "plant": cfg.source,
                "plant_file": cfg.raw, "model_params": p_ctrl.origin, "forearm": cfg.forearm,
                "encoder_counts_per_rev": cfg.encoder_counts_per_rev, "substeps": cfg.substeps,
                "velocity_estimate": "backward difference of encoder readings, unfiltered", "engine": engine_used}
    if model_order != 2:  # only when set: the default settings (and logs) stay as they were
        settings["model_order"] = model_order
    log = Log(t_s=traj.t_s.copy(), q_rad=q_meas, tau_Nm=tau_cmd, q_ref_rad=ref.q, x_ref=traj.X.copy(),
              meta={"robot": "VELOCE", **settings})
    return RunResult(log=log, X_meas=X_meas, error=err, rmset_cm=rmset, rmser_deg=rmser,
                     max_abs_torque_Nm=float(np.max(np.abs(tau_cmd))), saturated=n_sat > 0, n_saturated=n_sat,
                     max_closure_gap_m=sim.max_closure_gap_m, max_drift_m=sim.max_drift_m, wall_s=wall,
                     sim_s=float(traj.t_s[-1] - traj.t_s[0]), settings=settings)
