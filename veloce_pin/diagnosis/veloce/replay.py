"""Replay of a log on a model, the simulation gap and the simulation bias correction.

:func:`replay` runs the log's controller (eqs. (12)-(14)) on the log's reference with the simulated robot
= the MODEL (:func:`model_plant_config`: the closed-chain plant whose truth is the parameter file, plus the
first-moment extra of ``model_terms`` as an extra joint torque, :func:`first_moment_torque`);
:func:`simulation_gap` compares that replay with the measured log (RMSET / RMSER of eqs. (15)-(16),
joint and commanded-torque gaps); :func:`simulation_bias_correction` corrects the velocity-nonlinear
parameters (Coulomb F_c, Stribeck F_s) for the bias of fitting them on the filtered velocity, by replays.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Callable

import numpy as np

from veloce_pin.diagnosis.engine import DiagnosisResult, refit
from veloce_pin.diagnosis.veloce.augment import augmented_params
from veloce_pin.diagnosis.veloce.nominal import PerLogModel, VeloceModel
from veloce_pin.dynamics import models
from veloce_pin.exceptions import (
    ArgumentError,
    ConvergenceError,
    SimulationError,
    SingularityError,
    UnreachablePoseError,
)
from veloce_pin.identification.settings import DIAGNOSIS_WINDOW_S
from veloce_pin.measurement.filtering import smooth
from veloce_pin.params import VeloceParams, defaults_dict
from veloce_pin.robot import kinematics as K
from veloce_pin.sim.control import CONTROLLERS
from veloce_pin.sim.experiment import rms_errors, run
from veloce_pin.sim.plant import DEFAULT_FOREARM, first_moment_torque, plant_config
from veloce_pin.sim.reduced import make_plant
from veloce_pin.sim.settings import REPLAY_ENGINE
from veloce_pin.sim.trajectories import (
    LOW_SPEED_JOINT_SIGNS,
    SCENARIOS,
    Trajectory,
    low_speed_trajectory,
    point_to_point,
    scenario_params,
)

__all__ = ["BIAS_CORRECTION_ITERATIONS", "first_moment_torque", "model_plant_config", "replay", "simulation_gap",
           "simulation_bias_correction"]

#: Fixed-point iterations of :func:`simulation_bias_correction` (one replay of the log on the model each).
BIAS_CORRECTION_ITERATIONS = 2


def model_plant_config(p: VeloceParams, convention: str = "consistent", encoder_counts_per_rev: int | None = None,
                       forearm: str | None = None):
    """A plant whose truth IS the model ``p`` (the "model" side of the simulation gap).

    ``forearm``: the model's rods (:attr:`VeloceModel.forearm`, default :data:`veloce_pin.sim.plant.DEFAULT_FOREARM`;
    with point-mass rods, assumption 2, the closed-chain dynamics equal model (7) exactly,
    tests/test_compare_models.py), rotor inertia = J of the convention + ``arm_inertia_extra_kgm2``
    (same column q''), damping B, friction (f_c, f_v, d) and Stribeck static = f_c + (f_s - f_c)
    (clipped at 0), v_s, drive gain k, ripple; the first-moment extra goes through
    :func:`first_moment_torque` (the plant's extra joint torque). No torque noise; the encoder resolution of
    the log (quantisation is part of the measured tracking error). The plant regularises sign(v) over
    0.01 rad/s (plant default).
    Returns (plant config, extra joint torque for ``Plant(cfg, extra_torque=...)``, notes).
    """
    forearm = DEFAULT_FOREARM if forearm is None else forearm
    d = p.to_dict()
    dd = defaults_dict()
    d["model_terms"] = dd["model_terms"]
    d["friction"]["stribeck_extra_Nm"] = dd["friction"]["stribeck_extra_Nm"]
    clean = VeloceParams(d, origin=f"{p.origin} (rigid body)")
    f, mt = p.friction, p.model_terms
    J = models.actuator_inertia_kgm2(p, convention) + mt.arm_inertia_extra_kgm2
    notes = []
    if np.any(J < 0):
        notes.append(f"rotor inertia + arm_inertia_extra < 0 on joint(s) {list(np.flatnonzero(J < 0) + 1)}: "
                     "clipped to 0")
    static = f.coulomb_Nm + f.stribeck_extra_Nm
    raw = {
        "forearm": forearm,
        "friction": {"coulomb": f.coulomb_Nm.tolist(), "viscous": f.viscous_Nms_rad.tolist(),
                     "offset": f.offset_Nm.tolist(),
                     "stribeck": {"static": np.maximum(static, 0).tolist(),
                                  "velocity": f.stribeck_velocity_rad_s.tolist()}},
        "actuator": {"rotor_inertia": np.maximum(J, 0).tolist(), "damping": [p.actuator.damping_Nms_rad] * 4,
                     "torque_gain": mt.torque_gain.tolist()},
        "ripple": {"amplitude": mt.ripple_amplitude_Nm.tolist(), "period": mt.ripple_period_rad.tolist()},
        "noise": {"torque_std": 0.0},
    }
    if encoder_counts_per_rev is not None:
        raw["noise"]["encoder_counts_per_rev"] = int(encoder_counts_per_rev)
    cfg = plant_config(raw, source=f"model {p.origin}", base=clean)
    return cfg, first_moment_torque(mt.arm_first_moment_extra_kgm, p.inertia.gravity_m_s2), notes


def _log_reference(log, p: VeloceParams):
    """(scenario, trajectory) to replay from the log's meta: a scenario number, waypoints of
    :func:`veloce_pin.sim.trajectories.point_to_point` or the speed levels of
    :func:`veloce_pin.sim.trajectories.low_speed_trajectory`
    (rebuilt with the parameters ``p``, the controller's) in ``meta['trajectory']``; otherwise the log's
    own ``x_ref`` columns with finite-difference derivatives (uniform sampling only). None if none."""
    meta = log.meta or {}
    sc = meta.get("scenario")
    if sc in SCENARIOS:
        return sc, None
    tm = meta.get("trajectory") or {}
    if "levels_rad_s" in tm and "joint_signs" in tm:  # low_speed_trajectory
        if list(tm["joint_signs"]) != list(LOW_SPEED_JOINT_SIGNS):
            return None, None
        traj = low_speed_trajectory(p, tm["levels_rad_s"], float(tm.get("dt_s", log.t_s[1] - log.t_s[0])))
        return None, traj
    if "waypoints" in tm and "segment_duration_s" in tm:
        dt = float(tm.get("dt_s", log.t_s[1] - log.t_s[0]))
        traj = point_to_point(np.asarray(tm["waypoints"], dtype=float), float(tm["segment_duration_s"]), dt,
                              float(tm.get("rest_s", 0.0)))
        traj.meta.update(tm)
        return None, traj
    if log.x_ref is not None and log.n_samples >= 3:
        # any other reference: the log's own x_ref, differentiated (2nd-order finite differences on the
        # time stamps); replayable only at a uniform sample period (the controller runs at one)
        t = log.t_s
        dts = np.diff(t)
        if np.max(np.abs(dts - dts[0])) <= 1e-9:
            Xd = np.gradient(log.x_ref, t, axis=0, edge_order=2)
            Xdd = np.gradient(Xd, t, axis=0, edge_order=2)
            return None, Trajectory(t, np.array(log.x_ref, dtype=float), Xd, Xdd,
                                    meta={**tm, "rebuilt": "from the log's x_ref by finite differences"})
    return None, None


def _measured_tracking(log, p: VeloceParams):
    X = K.forward_kinematics_path(p, log.q_rad, log.x_ref)
    return rms_errors(log.x_ref - X)


def replay(log, model_params: VeloceParams, convention: str = "consistent",
           controller_params: VeloceParams | None = None, forearm: str | None = None,
           progress: Callable[[float], None] | None = None, engine: str | None = None):
    """Run the log's controller (``meta['controller']``) on its reference (``meta['scenario']``, the
    trajectory in ``meta['trajectory']``: waypoints of a point-to-point path or the levels of
    :func:`veloce_pin.sim.trajectories.low_speed_trajectory`, or else the log's own ``x_ref``,
    :func:`_log_reference`) with the plant = the MODEL ``model_params`` (:func:`model_plant_config`,
    encoder resolution of the log) and the controller's feedforward model ``controller_params``
    (default ``model_params``); ``forearm``: the model's rods (:func:`model_plant_config`); ``progress(fraction)``:
    as in :func:`veloce_pin.sim.experiment.run`; ``engine``: the simulation engine
    (:func:`veloce_pin.sim.reduced.make_plant`, default :data:`veloce_pin.sim.settings.REPLAY_ENGINE`, whose
    comment says why; the
    model's first-moment extra is the reduced engine's compiled drive term, the closed chain's extra joint
    torque :func:`first_moment_torque`). Returns (RunResult or None, scenario or
    None, notes, reason if None); a replay that fails numerically (divergence, FK not converging) is a reason, not an
    exception."""
    meta = log.meta or {}
    ctrl = meta.get("controller")
    if ctrl not in CONTROLLERS:
        return None, None, [], ("the log's meta has no controller (sidecar LOG.csv.json 'controller'): "
                                "nothing to replay")
    ctrl_p = model_params if controller_params is None else controller_params
    sc, traj = _log_reference(log, ctrl_p)
    if sc is None and traj is None:
        return None, None, [], "the log's meta has neither a scenario nor a trajectory to rebuild: nothing to replay"
    cfg, _extra, notes = model_plant_config(model_params, convention, meta.get("encoder_counts_per_rev"), forearm)
    extra_kgm = model_params.model_terms.arm_first_moment_extra_kgm
    try:
        rr = run(ctrl, scenario=sc if traj is None else None, trajectory=traj, plant=cfg, model_params=ctrl_p,
                 convention=meta.get("convention", convention), progress=progress,
                 plant_factory=lambda c: make_plant(c, REPLAY_ENGINE if engine is None else engine,
                                                    first_moment_extra_kgm=extra_kgm))
    except (SimulationError, ConvergenceError, SingularityError, UnreachablePoseError) as exc:
        # e.g. a non-physical augmented model whose simulation diverges or leaves the workspace
        return None, sc, notes, f"the replay on the model failed: {type(exc).__name__}: {exc}"
    if rr.log.n_samples != log.n_samples or np.max(np.abs(rr.log.t_s - log.t_s)) > 1e-9:
        return None, sc, notes, (f"the replay has {rr.log.n_samples} samples, the log {log.n_samples}: "
                                 "the log is not a full run of its reference")
    return rr, sc, notes, ""


def simulation_gap(log, model_params: VeloceParams, convention: str = "consistent",
                   controller_params: VeloceParams | None = None, window_s: float = DIAGNOSIS_WINDOW_S,
                   forearm: str | None = None, progress: Callable[[float], None] | None = None) -> dict:
    """Replay the log's controller (``meta['controller']``) on its reference (:func:`replay`) with the
    plant = the MODEL ``model_params`` (:func:`model_plant_config`) and compare with the measured log.

    The controller is the one that ran: its feedforward model is ``controller_params`` (default:
    ``model_params``; the diagnosis passes the NOMINAL model for both the before and after replays,
    so only the simulated robot changes). Returned numbers:

    * ``rmset_cm`` / ``rmser_deg`` of eqs. (15)-(16) of the replay and of the measured log (pose by FK
      of the measured, quantised joints, both), and their differences (model - measured);
    * ``joint_rms_gap_rad`` (4,): RMS over time of q_model(t) - q_measured(t) [rad] (1 encoder count
      = 2 pi / 20000 = 3.1e-4 rad);
    * ``torque_rms_gap_Nm`` (4,): RMS over time of the commanded torques' difference, both smoothed by
      the diagnosis filter (window ``window_s``): where the feedback had to supply what the model lacks.

    ``progress(fraction)``: the replay's (:func:`replay`). Returns ``{"available": False, "reason": ...}`` if
    the log does not say what to replay.
    """
    if log.x_ref is None:
        return {"available": False,
                "reason": "the log has no x_ref columns: the measured RMSET/RMSER cannot be computed"}
    t0 = time.perf_counter()
    rr, sc, notes, why = replay(log, model_params, convention, controller_params, forearm, progress)
    if rr is None:
        return {"available": False, "reason": why}
    ctrl, ctrl_p = rr.settings["controller"], model_params if controller_params is None else controller_params
    p_track = ctrl_p if sc is None else scenario_params(ctrl_p, sc)
    m_t, m_r = _measured_tracking(log, p_track)
    dq = rr.log.q_rad - log.q_rad
    tau_gap = smooth(log.t_s, rr.log.tau_Nm, window_s) - smooth(log.t_s, log.tau_Nm, window_s)
    return {
        "available": True,
        "controller": ctrl, "scenario": sc, "plant": f"the model ({rr.settings['forearm']} forearms, no torque noise)",
        "rmset_cm": rr.rmset_cm, "rmser_deg": rr.rmser_deg,
        "measured_rmset_cm": m_t, "measured_rmser_deg": m_r,
        "rmset_gap_cm": rr.rmset_cm - m_t, "rmser_gap_deg": rr.rmser_deg - m_r,
        "joint_rms_gap_rad": [float(x) for x in np.sqrt(np.mean(dq ** 2, axis=0))],
        "torque_rms_gap_Nm": [float(x) for x in np.sqrt(np.mean(tau_gap ** 2, axis=0))],
        "notes": notes, "wall_s": time.perf_counter() - t0,
        "_q_model": rr.log.q_rad, "_tau_model": rr.log.tau_Nm,
    }


def simulation_bias_correction(res: DiagnosisResult, model: VeloceModel | PerLogModel, log,
                               controller_params: VeloceParams | None = None,
                               iterations: int = BIAS_CORRECTION_ITERATIONS,
                               progress: Callable[[float], None] | None = None) -> tuple[DiagnosisResult, dict]:
    """Correct the parameters of the selected VELOCITY-NONLINEAR effects (``coulomb_friction``,
    ``stribeck_friction``: ``Effect.velocity_nonlinear``) for the bias of fitting them on the filtered velocity.

    Why: the columns are functions f(q'_f) of the 50 ms-filtered velocity, but the measured torque is the
    filtered f(q') of the TRUE velocity, which fluctuates within the window (with the published gains
    K_p = 4000 N m/rad, K_v = 6 N m s/rad a 20000-count encoder makes the PD chatter at every speed level of
    :func:`veloce_pin.sim.trajectories.low_speed_trajectory`), and the mean of a nonlinear f(q') is not f of
    the mean: the least-squares F_s comes out low. The same columns evaluated on the plant's TRUE velocity and
    filtered recover it (tests/test_diagnosis_veloce.py), so the filter-window fluctuation is the bias. A
    Gaussian-smoothed column E[f(q'_f + n)], n ~ N(0, sigma^2), does not remove it: F_s depends strongly on
    sigma, the joints want different sigma, and the fluctuation is not Gaussian (an oscillation at the higher
    levels, sticking at the lowest).

    Method (indirect inference, a fixed point on the estimator): theta_hat = the LS fit on the log. With
    theta_0 = theta_hat, for k = 0 .. ``iterations`` - 1: replay the log's controller and reference on the
    model augmented with theta_k (:func:`replay`: closed-chain plant with the model's parameters,
    encoder resolution of the log, no torque noise), refit the SAME selected effects on the simulated log
    (:func:`veloce_pin.diagnosis.engine.refit`: same nominal model, filter, split, weights) -> theta_sim,
    and set theta_{k+1} = theta_k + (theta_hat - theta_sim) for the velocity-nonlinear effects: the
    parameter whose simulated log gives the estimate the measured log gave. The other effects keep their
    LS values. Cost: one replay per iteration; ``progress(fraction)`` follows the replays (0 ... 1 over all).

    Several logs diagnosed together (``log`` a list, ``model`` the model of the engine's fit,
    :meth:`VeloceModel.for_logs`): every log is replayed, and the refit is the joint one on all the replays.

    Returns the corrected result (:meth:`DiagnosisResult.with_parameters`, the JSON effect's
    ``correction`` says what changed) and a summary; the input result if nothing is to be corrected or
    the log cannot be replayed (the summary says why)."""
    sel = res.selection
    nl = [bool(getattr(c.effect, "velocity_nonlinear", False)) for c in sel.selected]
    if not any(nl):
        return res, {"applied": False, "reason": "no velocity-nonlinear effect selected"}
    if int(iterations) < 1:
        raise ArgumentError(f"simulation_bias_correction: iterations must be >= 1, got {iterations}")
    ctrl_p = model.base_params if controller_params is None else controller_params
    logs = list(log) if isinstance(log, (list, tuple)) else [log]
    theta_hat = [np.array(t, dtype=float) for t in sel.theta]
    theta_k = [t.copy() for t in theta_hat]
    history = []
    t0 = time.perf_counter()
    n_it = int(iterations)
    for it in range(n_it):
        # augmented_params reads only the selection's parameters: no need to rebuild the residuals here
        aug = augmented_params(replace(res, selection=replace(sel, theta=theta_k)), model)
        step = None if progress is None else (lambda f, it=it: progress((it + f) / n_it))
        sims = []
        for k, lg in enumerate(logs):
            stp = None if step is None else (lambda f, k=k, step=step: step((k + f) / len(logs)))
            rr, _sc, _notes, why = replay(lg, aug.params, model.convention, ctrl_p, model.forearm, stp)
            if rr is None:
                return res, {"applied": False, "reason": why if len(logs) == 1 else f"log {k + 1}: {why}"}
            sims.append(rr.log)
        th_sim = refit(sims[0] if len(sims) == 1 else sims, model, sel.selected, sel.weights, res.heldout_fraction,
                       res.window_s, res.degree, res.rest_speed_rad_s)
        history.append((theta_k, th_sim))
        theta_k = [tk + (th - ts) if f else th for tk, th, ts, f in zip(theta_k, theta_hat, th_sim, nl)]
    notes = []
    for i, (c, f, th, tk) in enumerate(zip(sel.selected, nl, theta_hat, theta_k)):
        if not f:
            notes.append(None)
            continue
        pn = c.effect.param_names
        notes.append({
            "method": "simulation bias correction (fixed point theta <- theta + theta_LS - refit(replay(theta))), "
                      f"{len(history)} iteration(s)",
            "least_squares": {p: float(v) for p, v in zip(pn, th)},
            "iterations": [{"simulated": {p: float(v) for p, v in zip(pn, h[0][i])},
                            "refit_on_simulation": {p: float(v) for p, v in zip(pn, h[1][i])}} for h in history],
            "delta": {p: float(v) for p, v in zip(pn, tk - th)}})
    out = res.with_parameters(theta_k, notes)
    return out, {"applied": True, "iterations": len(history), "wall_s": time.perf_counter() - t0,
                 "effects": [c.label for c, f in zip(sel.selected, nl) if f]}
