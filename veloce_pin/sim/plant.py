"""The simulated VELOCE: the "real robot" of the experiments.

Full closed-chain rigid-body dynamics (URDF tree + 8 loop closures, :mod:`veloce_pin.robot.closed_chain`)
integrated with Pinocchio's constrained forward dynamics, plus what a real drive adds:

* actuator (eq. (8)): rotor inertia J_r (Pinocchio ``armature`` of the actuated joints, built into the
  robot by :func:`veloce_pin.robot.closed_chain.load_robot`), rotor damping B, a torque gain k_tau
  (applied torque = k_tau x commanded torque);
* friction per active joint (eq. (10) + optional Stribeck, THE law
  :func:`veloce_pin.dynamics.friction.friction_torque` with f_x = f_s - f_c):
  F(v) = [f_c + (f_s - f_c) exp(-(v / v_s)^2)] sgn_eps(v) + f_v v + d,
  with sgn_eps(v) = tanh(v / eps): the discontinuity at v = 0 is regularised over eps [rad/s]
  (``friction.smoothing_rad_s``, default :data:`DEFAULT_SMOOTHING_RAD_S` = 0.01 rad/s, ASSUMED), so the
  explicit integrator sees a Lipschitz right-hand side; for |v| > 3 eps it equals the exact sign to better
  than 0.5 % (tanh 3 = 0.995);
* position ripple (cogging): A sin(2 pi q / P) [N m], q in rad, P [rad]
  (:func:`veloce_pin.dynamics.friction.ripple_torque`);
* optional extra joint torques of the caller (``Plant(cfg, extra_torque=f)``, f(q_a, v_a) -> (4,) N m added
  to the applied torque): terms a model has and no plant-file key describes (the diagnosis' replay of a
  model adds its rear-arm first-moment error this way);
* torque saturation at the peak torque (127 N m, reported when hit);
* sensors: incremental encoders quantised to the nearest count (5000 pulses/rev x 4 quadrature =
  20000 counts/rev, ASSUMED x4), optional torque noise (added to the applied torque, N m std).

Integration: RK4 with ``substeps`` sub-steps per control period on the full tree state (q, v)
(nq = nv: all joints are 1-DOF), torque held constant over the period (zero-order hold). At the
end of each control period the state is projected back onto the closure manifold (Newton on the
passive coordinates, v = G v_a); the closure gap BEFORE projection is the integrator's drift
over one period and is reported (``max_drift_m``), the gap after it is ``max_closure_gap_m``.

The truth comes from a plant file (YAML), separate from the controller's parameters::

    payload_kg: 0.2          # extra mass on the tool, unknown to the controller [kg]
    forearm: uniform-rod     # or point-mass
    friction: {coulomb: [4], viscous: [4], offset: [4], stribeck: {static: [4], velocity: [4]}, smoothing_rad_s: 0.01}
    actuator: {rotor_inertia: [4], damping: [4], torque_gain: [4]}
    ripple: {amplitude: [4], period: [4]}
    noise: {encoder_counts_per_rev: 20000, torque_std: 0.0, seed: 0}
    integrator: {substeps: 2}
    parameters: {}           # overrides of the parameter file (see params.py), e.g. {inertia: {rear_arm_mass_kg: 0.35}}

Every key is optional; defaults are the built-in VELOCE truth (the toolkit's default parameters).
"""

from __future__ import annotations

import copy
import os
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np
import scipy.linalg as sla

from veloce_pin.arguments import positive
from veloce_pin.dynamics.friction import friction_torque, ripple_torque
from veloce_pin.dynamics.settings import FOREARM_MODES
from veloce_pin.exceptions import ArgumentError, PlantFileError, SimulationError
from veloce_pin.files import read_document
from veloce_pin.params import VeloceParams, default_params
from veloce_pin.robot import closed_chain as cc
from veloce_pin.robot import kinematics as K

__all__ = ["FOREARMS", "DEFAULT_FOREARM", "DEFAULT_SMOOTHING_RAD_S", "MAX_JOINT_SPEED_RAD_S", "ExtraTorque",
           "PlantConfig", "PlantState", "DriveInterface", "Plant", "default_plant_dict", "plant_config",
           "load_plant_file", "joint_disturbance_torque", "first_moment_torque", "measured_pose"]

_PER_JOINT = {
    ("friction", "coulomb"), ("friction", "viscous"), ("friction", "offset"),
    ("friction", "stribeck", "static"), ("friction", "stribeck", "velocity"),
    ("actuator", "rotor_inertia"), ("actuator", "damping"), ("actuator", "torque_gain"),
    ("ripple", "amplitude"), ("ripple", "period"),
}
_SCHEMA: dict[str, Any] = {
    "payload_kg": float, "forearm": str,
    "friction": {"coulomb": list, "viscous": list, "offset": list, "stribeck": {"static": list, "velocity": list},
                 "smoothing_rad_s": float},
    "actuator": {"rotor_inertia": list, "damping": list, "torque_gain": list},
    "ripple": {"amplitude": list, "period": list},
    "noise": {"encoder_counts_per_rev": int, "torque_std": float, "seed": int},
    "integrator": {"substeps": int},
    "parameters": dict,
}
FOREARMS = FOREARM_MODES
#: The built-in truth's forearm rods (ASSUMED: uniform thin rods; the paper's model neglects their
#: rotational inertia, assumption 2): also the rods of the diagnosis' nominal model (diagnosis.veloce.nominal).
DEFAULT_FOREARM = "uniform-rod"
#: Width eps [rad/s] of the plant's tanh(v / eps) Coulomb sign (ASSUMED: regularises the integrator's right-hand side).
DEFAULT_SMOOTHING_RAD_S = 0.01
#: An extra joint torque of :class:`Plant`: f(q_a [rad] (4,), v_a [rad/s] (4,)) -> (4,) [N m], added to the
#: applied torque.
ExtraTorque = Callable[[np.ndarray, np.ndarray], np.ndarray]
#: Joint speed [rad/s] above which a simulation is declared diverged (20x the motor's 550 rpm).
MAX_JOINT_SPEED_RAD_S = 100.0


def default_plant_dict(p: VeloceParams | None = None) -> dict[str, Any]:
    """The built-in VELOCE truth as a complete plant dictionary (from the parameters ``p``)."""
    p = default_params() if p is None else p
    f, a = p.friction, p.actuator
    return {
        "payload_kg": 0.0,
        "forearm": DEFAULT_FOREARM,
        "friction": {"coulomb": f.coulomb_Nm.tolist(), "viscous": f.viscous_Nms_rad.tolist(),
                     "offset": f.offset_Nm.tolist(),
                     "stribeck": {"static": f.coulomb_Nm.tolist(), "velocity": [0.1] * 4},
                     "smoothing_rad_s": DEFAULT_SMOOTHING_RAD_S},
        "actuator": {"rotor_inertia": [a.rotor_inertia_kgm2] * 4, "damping": [a.damping_Nms_rad] * 4,
                     "torque_gain": [1.0] * 4},
        "ripple": {"amplitude": [0.0] * 4, "period": [2 * np.pi / 50] * 4},
        "noise": {"encoder_counts_per_rev": 4 * int(a.encoder_pulses_per_rev), "torque_std": 0.0, "seed": 0},
        "integrator": {"substeps": 2},
        "parameters": {},
    }


@dataclass(frozen=True)
class PlantConfig:
    """A validated plant truth (see the module doc). Arrays are per joint I..IV."""

    params: VeloceParams          # rigid-body truth (parameters + overrides + plant payload)
    forearm: str
    coulomb_Nm: np.ndarray
    viscous_Nms_rad: np.ndarray
    offset_Nm: np.ndarray
    stribeck_static_Nm: np.ndarray
    stribeck_velocity_rad_s: np.ndarray
    smoothing_rad_s: float
    rotor_inertia_kgm2: np.ndarray
    damping_Nms_rad: np.ndarray
    torque_gain: np.ndarray
    ripple_amplitude_Nm: np.ndarray
    ripple_period_rad: np.ndarray
    encoder_counts_per_rev: int
    torque_std_Nm: float
    seed: int
    substeps: int
    extra_payload_kg: float
    source: str
    raw: dict
    base_params: VeloceParams     # parameters the plant file's overrides were applied to

    def with_payload(self, payload_kg: float) -> "PlantConfig":
        """The same plant carrying ``payload_kg`` more on the tool (a scenario's own payload)."""
        raw = copy.deepcopy(self.raw)
        raw["payload_kg"] = float(raw.get("payload_kg", 0.0)) + float(payload_kg)
        return plant_config(raw, source=f"{self.source} + {payload_kg} kg scenario payload", base=self.base_params)


def _check(raw: Any, schema: Mapping[str, Any], path: tuple, source: str) -> None:
    if not isinstance(raw, Mapping):
        raise PlantFileError(f"{source}: '{'.'.join(path) or 'top level'}' must be a mapping")
    for key, val in raw.items():
        name = ".".join(path + (key,))
        if key not in schema:
            raise PlantFileError(f"{source}: unknown key '{name}' (known: {', '.join(schema)})")
        kind = schema[key]
        if isinstance(kind, dict):
            _check(val, kind, path + (key,), source)
        elif path + (key,) in _PER_JOINT:
            if not isinstance(val, (list, tuple)) or len(val) != 4 or not all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x) for x in val):
                raise PlantFileError(f"{source}: '{name}' must be a list of 4 finite numbers (joints I..IV), "
                                     f"got {val!r}")
        elif kind is float:
            if isinstance(val, bool) or not isinstance(val, (int, float)) or not np.isfinite(val):
                raise PlantFileError(f"{source}: '{name}' must be a number, got {val!r}")
        elif kind is int:
            if isinstance(val, bool) or not isinstance(val, int):
                raise PlantFileError(f"{source}: '{name}' must be an integer, got {val!r}")
        elif kind is str:
            if not isinstance(val, str):
                raise PlantFileError(f"{source}: '{name}' must be a string, got {val!r}")
        elif kind is dict and not isinstance(val, Mapping):
            raise PlantFileError(f"{source}: '{name}' must be a mapping")


def _merge(base: dict, over: Mapping) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), dict) and k != "parameters":
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def plant_config(raw: Mapping[str, Any] | None = None, source: str = "plant",
                 base: VeloceParams | None = None) -> PlantConfig:
    """Validate a (partial) plant dictionary and complete it with the built-in truth."""
    raw = {} if raw is None else raw
    _check(raw, _SCHEMA, (), source)
    base = default_params() if base is None else base
    try:
        params = base.with_overrides(raw.get("parameters", {}), origin=f"{source}: parameters")
    except Exception as exc:  # ParameterError names the key
        raise PlantFileError(str(exc)) from None
    if params.has_model_terms:
        raise PlantFileError(f"{source}: 'parameters.model_terms' and 'parameters.friction.stribeck_*' are model-side "
                             "terms with no rigid-body twin in the URDF; give the plant's truth with the plant file's "
                             "own keys (friction, actuator, ripple, payload_kg) or with inertia / geometry overrides")
    full = _merge(default_plant_dict(params), raw)
    if full["forearm"] not in FOREARMS:
        raise PlantFileError(f"{source}: 'forearm' must be one of {FOREARMS}, got {full['forearm']!r}")
    if full["payload_kg"] < 0:
        raise PlantFileError(f"{source}: 'payload_kg' must be >= 0, got {full['payload_kg']}")
    f, a, r, n = full["friction"], full["actuator"], full["ripple"], full["noise"]
    for name, vals in (("friction.coulomb", f["coulomb"]), ("friction.viscous", f["viscous"]),
                       ("friction.stribeck.static", f["stribeck"]["static"]),
                       ("actuator.rotor_inertia", a["rotor_inertia"]), ("actuator.damping", a["damping"])):
        for j, v in enumerate(vals):
            if v < 0:
                raise PlantFileError(f"{source}: '{name}' joint {j + 1} must be >= 0, got {v} (non-physical)")
    for name, vals in (("friction.stribeck.velocity", f["stribeck"]["velocity"]),
                       ("actuator.torque_gain", a["torque_gain"]), ("ripple.period", r["period"])):
        for j, v in enumerate(vals):
            if v <= 0:
                raise PlantFileError(f"{source}: '{name}' joint {j + 1} must be > 0, got {v}")
    if f["smoothing_rad_s"] <= 0:
        raise PlantFileError(f"{source}: 'friction.smoothing_rad_s' must be > 0 (the plant regularises sign(v))")
    if n["encoder_counts_per_rev"] < 0 or n["torque_std"] < 0:
        raise PlantFileError(f"{source}: 'noise.encoder_counts_per_rev' and 'noise.torque_std' must be >= 0")
    if not 0 <= n["seed"] < 2 ** 32:  # numpy's default_rng takes a non-negative seed
        raise PlantFileError(f"{source}: 'noise.seed' must be an integer in 0 .. 2^32 - 1, got {n['seed']}")
    if full["integrator"]["substeps"] < 1:
        raise PlantFileError(f"{source}: 'integrator.substeps' must be >= 1")
    truth = params.with_overrides({"inertia": {"payload_kg": params.inertia.payload_kg + float(full["payload_kg"])}},
                                  origin=f"{source}: payload_kg")
    arr = lambda v: np.array(v, dtype=float)  # noqa: E731
    return PlantConfig(
        params=truth, forearm=full["forearm"], coulomb_Nm=arr(f["coulomb"]), viscous_Nms_rad=arr(f["viscous"]),
        offset_Nm=arr(f["offset"]), stribeck_static_Nm=arr(f["stribeck"]["static"]),
        stribeck_velocity_rad_s=arr(f["stribeck"]["velocity"]), smoothing_rad_s=float(f["smoothing_rad_s"]),
        rotor_inertia_kgm2=arr(a["rotor_inertia"]), damping_Nms_rad=arr(a["damping"]),
        torque_gain=arr(a["torque_gain"]), ripple_amplitude_Nm=arr(r["amplitude"]), ripple_period_rad=arr(r["period"]),
        encoder_counts_per_rev=int(n["encoder_counts_per_rev"]), torque_std_Nm=float(n["torque_std"]),
        seed=int(n["seed"]),
        substeps=int(full["integrator"]["substeps"]), extra_payload_kg=float(full["payload_kg"]), source=source,
        raw=copy.deepcopy(dict(raw)), base_params=base)


def load_plant_file(path: str | os.PathLike | None) -> PlantConfig:
    """Read a plant YAML file (``None``: the built-in truth). Errors name the file and the key."""
    if path is None:
        return plant_config({}, source="built-in VELOCE truth")
    path = os.fspath(path)
    raw = read_document(path, "plant file", PlantFileError)
    if raw is None:  # an empty file is a mistake more often than a choice
        raise PlantFileError(f"{path}: empty plant file; write {{}} for the built-in VELOCE truth")
    return plant_config(raw, source=path)


def joint_disturbance_torque(cfg: PlantConfig, q_a: np.ndarray, v_a: np.ndarray) -> np.ndarray:
    """Torque the drive loses at the joints [N m]: B v + F(v) (friction + Stribeck, eq. (10)) + ripple(q).

    F is :func:`veloce_pin.dynamics.friction.friction_torque` with the static-friction excess
    f_x = f_s - f_c and the plant's smoothing eps (``cfg.smoothing_rad_s``); q_a [rad], v_a [rad/s]."""
    friction = friction_torque(v_a, cfg.coulomb_Nm, cfg.viscous_Nms_rad, cfg.offset_Nm,
                               cfg.stribeck_static_Nm - cfg.coulomb_Nm, cfg.stribeck_velocity_rad_s,
                               cfg.smoothing_rad_s)
    ripple = ripple_torque(q_a, cfg.ripple_amplitude_Nm, cfg.ripple_period_rad)
    return cfg.damping_Nms_rad * v_a + friction + ripple


def first_moment_torque(extra_first_moment_kgm, g_m_s2: float) -> ExtraTorque:
    """The plant's extra joint torque (:class:`Plant` ``extra_torque``) of a first-moment error
    delta(m_a r_a) [kg m] per rear arm (``model_terms.arm_first_moment_extra_kgm``, no plant-file key has it):
    gravity's torque -delta(m_a r_a) g cos(q) [N m] on each actuated joint (q [rad], g [m/s^2]). The reduced
    engine has the same term compiled into its step (:func:`veloce_pin.sim.reduced.drive_terms_from_plant`)."""
    extra = np.asarray(extra_first_moment_kgm, dtype=float)
    g = float(g_m_s2)

    def torque(q_a: np.ndarray, v_a: np.ndarray) -> np.ndarray:
        # the plant adds it to the applied torque: tau - (extra g cos q), bitwise as tau + (-(extra g cos q))
        return -(extra * g * np.cos(q_a))

    return torque


@dataclass
class PlantState:
    """Full tree state: q (nq,) [rad or m], v (nv,) [rad/s or m/s] at time t_s [s]."""

    q: np.ndarray
    v: np.ndarray
    t_s: float = 0.0


class DriveInterface:
    """The plant's command path and sensors, ONE implementation for every engine (the closed-chain
    :class:`Plant` and :class:`veloce_pin.sim.reduced.ReducedPlant`): what a real drive does to the commanded
    torque before the dynamics see it, and what its encoders report.

    * :meth:`applied_torque`: non-finite check, saturation at the peak torque, torque gain k_tau, then the
      torque noise (ONE draw of 4 normals per control period from the plant's generator, seeded by
      ``noise.seed``, so a run's noise sequence does not depend on the engine);
    * :meth:`encoder`: the actuated angles quantised to the nearest count (2 pi / counts_per_rev [rad]);
    * :meth:`check_finite` / :meth:`check_speed`: the divergence checks (non-finite state; a joint speed
      above :data:`MAX_JOINT_SPEED_RAD_S`).

    One instance per simulation (it owns the noise generator).
    """

    def __init__(self, cfg: PlantConfig):
        self.cfg = cfg
        self.peak_torque_Nm = cfg.params.actuator.peak_torque_Nm
        self._rng = np.random.default_rng(cfg.seed)
        self._res = (2 * np.pi / cfg.encoder_counts_per_rev) if cfg.encoder_counts_per_rev > 0 else 0.0

    def applied_torque(self, tau_cmd: np.ndarray, t_s: float) -> tuple[np.ndarray, bool]:
        """(applied torque [N m] (4,) = k_tau sat(tau_cmd) + noise, saturated flag) for one control period.

        Raises :class:`ArgumentError` for a command not of shape (4,), :class:`SimulationError` for a non-finite
        one (``t_s`` [s] names the time)."""
        tau_cmd = np.asarray(tau_cmd, dtype=float)
        if tau_cmd.shape != (4,):
            raise ArgumentError(f"tau_cmd must have shape (4,) [N m], one torque per actuated joint, got "
                                f"{tau_cmd.shape}")
        if not np.isfinite(tau_cmd).all():
            raise SimulationError(f"non-finite commanded torque at t = {t_s:.4f} s: {tau_cmd}")
        peak = self.peak_torque_Nm
        sat = bool((np.abs(tau_cmd) > peak).any())
        # clipping changes nothing (bitwise) unless a component is out of range: clip only then
        tau_sat = np.clip(tau_cmd, -peak, peak) if sat else tau_cmd
        tau_app = self.cfg.torque_gain * tau_sat
        if self.cfg.torque_std_Nm > 0:
            tau_app = tau_app + self._rng.normal(0.0, self.cfg.torque_std_Nm, 4)
        return tau_app, sat

    def encoder(self, q_a: np.ndarray) -> np.ndarray:
        """Encoder reading [rad] of the actuated angles q_a [rad]: quantised to the nearest count (a copy)."""
        return np.round(q_a / self._res) * self._res if self._res > 0 else np.array(q_a, dtype=float)

    @staticmethod
    def check_finite(q: np.ndarray, v: np.ndarray, t_s: float) -> None:
        """Raise :class:`SimulationError` if the state (q, v) is not finite (``t_s`` [s]: start of the period)."""
        if not (np.isfinite(q).all() and np.isfinite(v).all()):
            raise SimulationError(f"simulation diverged (non-finite state) at t = {t_s:.4f} s; "
                                  f"try more integrator.substeps or check the gains / plant file")

    @staticmethod
    def check_speed(v_a: np.ndarray, t_s: float) -> None:
        """Raise :class:`SimulationError` if a joint speed |v_a| [rad/s] exceeds :data:`MAX_JOINT_SPEED_RAD_S`."""
        if np.abs(v_a).max() > MAX_JOINT_SPEED_RAD_S:
            raise SimulationError(f"simulation diverged at t = {t_s:.4f} s: joint speed "
                                  f"{np.max(np.abs(v_a)):.1f} rad/s")


class Plant:
    """The simulated robot: ``Plant(cfg, extra_torque=None)``, then :meth:`initial_state`, :meth:`step`,
    :meth:`measure`.

    ``extra_torque``: an optional :data:`ExtraTorque` f(q_a, v_a) -> (4,) [N m] added to the applied joint
    torque at every evaluation of the dynamics (module doc). The Pinocchio model is immutable once built
    (the rotor inertia J_r of eq. (8) per joint is its armature, set when the robot is built); the
    integrator's scratch (Pinocchio data, constraint data, random generator) lives on this object, one
    per simulation.
    """

    engine = "closed-chain"

    def __init__(self, cfg: PlantConfig, extra_torque: ExtraTorque | None = None):
        self.cfg = cfg
        self.extra_torque = extra_torque
        self.robot = cc.load_robot(cfg.params, forearm=cfg.forearm, rotor_inertia_kgm2=cfg.rotor_inertia_kgm2)
        model = self.robot.model
        self.ws = cc.make_workspace(self.robot)  # kinematics: closure gaps, projection, platform pose
        # dynamics: its own Pinocchio data and constraint datas, looser proximal settings (3 iterations, 1e-12)
        self._dyn = cc.make_workspace(self.robot, mu=1e-10, accuracy=1e-12, max_iter=3)
        self._ia = np.asarray(self.robot.actuated_v)
        self._ip = np.asarray(self.robot.passive_v)
        self._tau = np.zeros(model.nv)
        self.io = DriveInterface(cfg)
        self.max_drift_m = 0.0
        self.max_closure_gap_m = 0.0
        self.peak_torque_Nm = self.io.peak_torque_Nm

    # --- state -----------------------------------------------------------------------------
    def initial_state(self, X0: np.ndarray) -> PlantState:
        """The robot at rest at the pose X0 [m, m, m, rad], closures assembled."""
        q = cc.configuration_from_pose(self.robot, np.asarray(X0, dtype=float))
        self.max_closure_gap_m = max(self.max_closure_gap_m, cc.closure_gap_m(self.robot, self.ws, q))
        return PlantState(q=q, v=np.zeros(self.robot.model.nv))

    def platform_pose(self, s: PlantState) -> np.ndarray:
        """True platform pose X [m, m, m, rad] read from the Pinocchio frames."""
        return cc.platform_pose(self.robot, self.ws, s.q)

    def joint_positions(self, s: PlantState) -> np.ndarray:
        return s.q[self._ia].copy()

    def measure(self, s: PlantState) -> np.ndarray:
        """Encoder reading [rad]: the actuated angles quantised to the nearest count."""
        return self.io.encoder(s.q[self._ia])

    # --- dynamics --------------------------------------------------------------------------
    def acceleration(self, q: np.ndarray, v: np.ndarray, tau_applied: np.ndarray) -> np.ndarray:
        """Tree acceleration a (nv,) from pin.constraintDynamics with the joint torques
        tau_applied [+ extra_torque(q_a, v_a)] - (B v + F(v) + ripple(q)) on the actuated joints (closures as
        constraints)."""
        tau = self._tau
        tau[:] = 0.0
        q_a, v_a = q[self._ia], v[self._ia]
        if self.extra_torque is not None:
            tau_applied = tau_applied + self.extra_torque(q_a, v_a)
        tau[self._ia] = tau_applied - joint_disturbance_torque(self.cfg, q_a, v_a)
        return cc.tree_acceleration(self.robot, self._dyn, q, v, tau)

    def _project(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """One Newton step on the passive coordinates (q_p -= J_p^-1 gap) and v = G v_a with the
        same factorisation; returns the gap before projection (the integrator's drift) [m]."""
        e, J = cc.closure_gap_and_jacobian(self.robot, self.ws, q)
        drift = float(np.max(np.linalg.norm(e.reshape(-1, 3), axis=1)))
        lu = sla.lu_factor(J[:, self._ip], check_finite=False)
        q = q.copy(); v = v.copy()
        q[self._ip] -= sla.lu_solve(lu, e, check_finite=False)
        v[self._ip] = -sla.lu_solve(lu, J[:, self._ia] @ v[self._ia], check_finite=False)
        return q, v, drift

    def step(self, s: PlantState, tau_cmd: np.ndarray, dt_s: float) -> tuple[PlantState, np.ndarray, bool]:
        """Advance one control period with the commanded torque held (ZOH).

        Returns (new state, applied torque [N m] after saturation/gain/noise, saturated flag).
        Raises :class:`ArgumentError` unless ``dt_s`` [s] is finite and > 0, :class:`SimulationError` if the state
        becomes non-finite or diverges.
        """
        positive("dt_s", dt_s, "s")
        tau_app, sat = self.io.applied_torque(tau_cmd, s.t_s)
        q, v = s.q, s.v
        h = dt_s / self.cfg.substeps
        for _ in range(self.cfg.substeps):
            k1v = self.acceleration(q, v, tau_app); k1q = v
            k2q = v + 0.5 * h * k1v; k2v = self.acceleration(q + 0.5 * h * k1q, k2q, tau_app)
            k3q = v + 0.5 * h * k2v; k3v = self.acceleration(q + 0.5 * h * k2q, k3q, tau_app)
            k4q = v + h * k3v; k4v = self.acceleration(q + h * k3q, k4q, tau_app)
            q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
            v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
            self.io.check_finite(q, v, s.t_s)
        q, v, drift = self._project(q, v)
        self.max_drift_m = max(self.max_drift_m, drift)
        gap = cc.closure_gap_m(self.robot, self.ws, q)
        self.max_closure_gap_m = max(self.max_closure_gap_m, gap)
        self.io.check_speed(v[self._ia], s.t_s)
        return PlantState(q=q, v=v, t_s=s.t_s + dt_s), tau_app, sat


def measured_pose(p: VeloceParams, q_meas: np.ndarray, X_guess: np.ndarray) -> np.ndarray:
    """Platform pose computed from the measured joints (FK of eq. (1)'s kinematics), for (15)-(16)."""
    return K.forward_kinematics(p, q_meas, X_guess, tol_m=1e-12)
