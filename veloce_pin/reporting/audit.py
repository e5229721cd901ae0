"""Model (7) of the paper against the full closed-chain rigid-body dynamics (Pinocchio).

Gamma of eq. (7) (:func:`veloce_pin.dynamics.models.gamma`, the paper's simplified model under assumption 2)
is compared with the exact closed-chain inverse dynamics tau_full = G^T rnea(q, v, a)
(:func:`veloce_pin.robot.closed_chain.inverse_dynamics`, no rotor armature: eq. (7) has no actuator term)
on two sets of samples:

* the reference trajectory of the chosen scenario (:func:`veloce_pin.sim.trajectories.reference_trajectory`,
  with the scenario's payload, :func:`~veloce_pin.sim.trajectories.scenario_params`);
* ``n_random`` random reachable states (:func:`random_reachable_states`).

With point-mass rods the two models are the same Lagrangian and agree to rounding; with uniform rods
the gap is the error of assumption 2. Errors (per joint j, over the samples s):
``max_abs_err_Nm[j] = max_s |tau_full - tau_7|``, ``rms_abs_err_Nm[j]`` (RMS over s),
``max_rel_err = max_{s,j} |tau_full - tau_7| / max_{s,j} |tau_full|``, and the per-joint percentages
``max_rel_pct[j] = 100 max_s|err| / max_s|tau_full|`` and ``rms_rel_pct[j] = 100 rms(err) / rms(tau_full)``.
"""

from __future__ import annotations

import time

import numpy as np

from veloce_pin.dynamics import models, rods
from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.params import VeloceParams, default_params
from veloce_pin.robot import closed_chain as cc
from veloce_pin.robot import kinematics as kin
from veloce_pin.sim.trajectories import reference_trajectory, scenario_params

__all__ = ["RANDOM_DEFAULTS", "COMPARED_MODELS", "random_reachable_states", "full_inverse_dynamics", "error_stats",
           "compare_models"]

#: Models :func:`compare_models` can hold against the closed chain: eq. (7), and Gamma^3's rigid-body part.
COMPARED_MODELS: tuple[str, ...] = ("gamma", "gamma3")

#: Default size of the random-state box and of the random rates (see :func:`random_reachable_states`).
RANDOM_DEFAULTS = dict(box_m=0.1, alpha_rad=0.5, speed_m_s=1.0, acc_m_s2=10.0, alpha_rate_rad_s=5.0,
                       alpha_acc_rad_s2=50.0, cond_max=50.0)


def random_reachable_states(p: VeloceParams, n: int, seed: int = 0, **kw):
    """Random states of the comparison: THE sampler :func:`veloce_pin.robot.kinematics.random_reachable_states`
    with the comparison's settings as arguments, :data:`RANDOM_DEFAULTS` overridden by ``kw``. The only
    difference is the scaling of the rates: here ``speed_m_s`` / ``acc_m_s2`` are the RMS NORMS of the
    translational rate vectors (each of the 3 components gets sigma / sqrt(3)), and the rotation rates are
    larger (5 rad/s, 50 rad/s^2), to exercise the screw (tool) inertia the model (7) audit compares."""
    o = {**RANDOM_DEFAULTS, **kw}
    s3 = np.sqrt(3.0)
    return kin.random_reachable_states(p, n, seed, box_m=o["box_m"], alpha_rad=o["alpha_rad"],
                                       speed_m_s=o["speed_m_s"] / s3, alpha_rate_rad_s=o["alpha_rate_rad_s"],
                                       acc_m_s2=o["acc_m_s2"] / s3,
                                       alpha_acc_rad_s2=o["alpha_acc_rad_s2"], cond_max=o["cond_max"])


def full_inverse_dynamics(robot: cc.VeloceRobot, X, Xd, Xdd, ws: cc.Workspace | None = None):
    """tau_full (n, 4) [N m] of the closed chain at the Cartesian states, and the mean cost per sample [us]."""
    ws = cc.make_workspace(robot) if ws is None else ws
    X, Xd, Xdd = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (X, Xd, Xdd))
    qa, qd, qdd, _, _ = kin.joint_motion(robot.params, X, Xd, Xdd)
    out = np.empty((len(X), 4))
    t_id = 0.0
    for k in range(len(X)):
        q = cc.configuration_from_pose(robot, X[k], qa[k], ws)
        t0 = time.perf_counter()
        out[k] = cc.inverse_dynamics(robot, ws, q, qd[k], qdd[k])
        t_id += time.perf_counter() - t0
    return out, 1e6 * t_id / max(len(X), 1)


def error_stats(tau_full: np.ndarray, tau_7: np.ndarray) -> dict:
    """Error figures (see module docstring) of tau_7 against tau_full, both (n, 4) [N m]."""
    err = tau_full - tau_7
    if not (np.all(np.isfinite(err))):
        raise DataError("non-finite torques in the comparison")
    abs_err = np.abs(err)
    scale = float(np.max(np.abs(tau_full)))
    max_full_j = np.max(np.abs(tau_full), axis=0)
    rms_full_j = np.sqrt(np.mean(tau_full ** 2, axis=0))
    rms_err_j = np.sqrt(np.mean(err ** 2, axis=0))
    return {
        "n_samples": int(len(err)),
        "max_abs_err_Nm": float(abs_err.max()),
        "rms_abs_err_Nm": float(np.sqrt(np.mean(err ** 2))),
        "max_rel_err": float(abs_err.max() / scale),
        "max_abs_tau_full_Nm": scale,
        "per_joint": {
            "max_abs_err_Nm": abs_err.max(axis=0).tolist(),
            "rms_abs_err_Nm": rms_err_j.tolist(),
            "max_abs_tau_full_Nm": max_full_j.tolist(),
            "rms_tau_full_Nm": rms_full_j.tolist(),
            "max_rel_pct": (100 * abs_err.max(axis=0) / max_full_j).tolist(),
            "rms_rel_pct": (100 * rms_err_j / rms_full_j).tolist(),
        },
    }


#: fewest samples a model comparison uses [-]. ASSUMPTION: 10, as a simulated trajectory must have
#: (:data:`veloce_pin.sim.trajectories.MIN_TRAJECTORY_SAMPLES`): one state at rest compares gravity only and its
#: "agreement to 1e-15" says nothing on the inertia and Coriolis terms
MIN_COMPARED_SAMPLES = 10


def compare_models(params: VeloceParams | None = None, forearm: str = "point-mass", scenario: int = 1,
                   n_random: int = 200, seed: int = 0, trajectory_stride: int = 1, model: str = "gamma") -> dict:
    """Compare Gamma of eq. (7) with the full closed-chain inverse dynamics; returns a JSON-able dict.

    ``model``: ``"gamma"`` (default, eq. (7)) or ``"gamma3"``: the rigid-body part of Gamma^3,
    Gamma of eq. (6) + the rod rotary inertia for the same ``forearm``
    (:func:`veloce_pin.dynamics.rods.gamma3_rigid`; the settings then name it under ``"model"``).

    Top-level error keys (``max_abs_err_Nm``, ``rms_abs_err_Nm``, ``max_rel_err``, ``per_joint``)
    are over all samples (trajectory + random); ``sets`` holds the same for each set alone.
    ``cost_per_sample_us``: mean wall time of one :func:`closed_chain.inverse_dynamics` call.
    """
    p0 = default_params() if params is None else params
    p = scenario_params(p0, scenario)
    if trajectory_stride < 1:
        raise ArgumentError(f"trajectory_stride must be >= 1, got {trajectory_stride}")
    if n_random < 0:
        raise ArgumentError(f"n_random must be >= 0, got {n_random}")
    if model not in COMPARED_MODELS:
        raise ArgumentError(f"unknown model {model!r}; use one of {COMPARED_MODELS}")
    robot = cc.load_robot(p, forearm=forearm)
    ws = cc.make_workspace(robot)
    traj = reference_trajectory(p, scenario)
    sl = slice(None, None, trajectory_stride)
    sets = {"trajectory": (traj.X[sl], traj.Xd[sl], traj.Xdd[sl])}
    if n_random:
        sets["random"] = random_reachable_states(p, n_random, seed)
    n = sum(len(X) for X, _, _ in sets.values())
    moving = any(np.any(np.abs(Xd) > 0) and np.any(np.abs(Xdd) > 0) for _, Xd, Xdd in sets.values())
    if n < MIN_COMPARED_SAMPLES or not moving:
        raise ArgumentError(f"the comparison would use {n} sample(s){'' if moving else ', none of them moving'}: at "
                            f"least {MIN_COMPARED_SAMPLES}, some with velocity and acceleration, are needed to test "
                            f"the inertia and Coriolis terms, not gravity alone (a smaller trajectory stride or more "
                            f"random states)")
    results, fulls, sevens, costs = {}, [], [], []
    for name, (X, Xd, Xdd) in sets.items():
        tf, cost = full_inverse_dynamics(robot, X, Xd, Xdd, ws)
        t7 = models.gamma(p, X, Xd, Xdd) if model == "gamma" else rods.gamma3_rigid(p, X, Xd, Xdd, forearm)
        results[name] = error_stats(tf, t7)
        fulls.append(tf); sevens.append(t7); costs.append((cost, len(X)))
    out = error_stats(np.vstack(fulls), np.vstack(sevens))
    out["sets"] = results
    out["cost_per_sample_us"] = sum(c * n for c, n in costs) / sum(n for _, n in costs)
    out["settings"] = {
        "forearm": forearm, "scenario": scenario, "payload_kg": p.inertia.payload_kg, "n_random": n_random,
        "seed": seed, "trajectory_samples": int(len(sets["trajectory"][0])), "trajectory_stride": trajectory_stride,
        "random_state_ranges": RANDOM_DEFAULTS, "params": str(p.origin),
        "model_7": "veloce_pin.dynamics.models.gamma (eq. (7)), consistent I_a and m_a r_a",
        "full_model": "veloce_pin.robot.closed_chain.inverse_dynamics, tau = G^T rnea, no rotor armature",
    }
    if model == "gamma3":
        out["settings"]["model"] = ("veloce_pin.dynamics.rods.gamma3_rigid: Gamma of eq. (6) + rod rotary inertia "
                                    f"({forearm}) (the rigid-body part of Gamma^3)")
    return out
