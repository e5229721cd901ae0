"""The plant's truth as a reduced model (:mod:`veloce_pin.dynamics.reduced`), and the two engines timed side by side.

:func:`reduced_model_from_plant` reads a :class:`veloce_pin.sim.plant.PlantConfig`: the rigid-body truth
``params`` (parameters + overrides + the plant's payload), the forearm rod model, and the per-joint drive
(rotor inertia, damping, friction with f_x = f_s - f_c, sign smoothing, ripple). The torque gain, the
saturation, the torque noise and the encoder quantisation act outside the dynamics (on the command and
on the reading) and are not part of it.

:func:`benchmark_engines` times, in one run, one control period of the compiled reduced step and of the
closed-chain :class:`~veloce_pin.sim.plant.Plant` (RK4 on the 28-coordinate tree with
``pin.constraintDynamics`` and the closure projection) from the same state and torque.

:class:`ReducedPlant` is the reduced simulation engine: the same interface as the closed-chain
:class:`~veloce_pin.sim.plant.Plant` (``initial_state``, ``step``, ``measure``, ``platform_pose``,
``joint_positions``, ``max_drift_m``, ``max_closure_gap_m``) and the SAME command path and sensors
(:class:`veloce_pin.sim.plant.DriveInterface`: saturation, gain, torque noise, encoder quantisation,
divergence checks), with the dynamics of one control period in one call of the compiled step
(:func:`veloce_pin.dynamics.reduced.compiled_step`). :func:`make_plant` builds the plant of an engine
(:data:`ENGINES`, :data:`DEFAULT_ENGINE`).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

import numpy as np

from veloce_pin.dynamics import reduced
from veloce_pin.exceptions import ArgumentError, SimulationError
from veloce_pin.robot import kinematics as kin
from veloce_pin.sim.plant import DriveInterface, ExtraTorque, Plant, PlantConfig, first_moment_torque
from veloce_pin.sim.settings import DEFAULT_ENGINE, ENGINES

__all__ = ["ENGINES", "DEFAULT_ENGINE", "drive_terms_from_plant", "reduced_model_from_plant", "ReducedState",
           "ReducedPlant", "make_plant", "benchmark_engines", "engine_benchmarks", "format_engine_benchmarks"]



def drive_terms_from_plant(cfg: PlantConfig, first_moment_extra_kgm=None) -> reduced.DriveTerms:
    """The drive of (R1) from the plant file's friction, actuator and ripple entries.

    ``first_moment_extra_kgm``: an optional rear-arm first-moment error delta(m_a r_a) [kg m] (4,) (a model's
    ``model_terms.arm_first_moment_extra_kgm``, no plant-file key has it): the drive term G_e cos(q) with
    G_e = delta(m_a r_a) g [N m], g of ``cfg.params`` (the closed-chain plant's
    :func:`veloce_pin.sim.plant.first_moment_torque`)."""
    g_e = None
    if first_moment_extra_kgm is not None:
        g_e = np.asarray(first_moment_extra_kgm, dtype=float) * float(cfg.params.inertia.gravity_m_s2)
    return reduced.DriveTerms(
        rotor_inertia_kgm2=cfg.rotor_inertia_kgm2, damping_Nms_rad=cfg.damping_Nms_rad, coulomb_Nm=cfg.coulomb_Nm,
        viscous_Nms_rad=cfg.viscous_Nms_rad, offset_Nm=cfg.offset_Nm,
        stribeck_extra_Nm=cfg.stribeck_static_Nm - cfg.coulomb_Nm, stribeck_velocity_rad_s=cfg.stribeck_velocity_rad_s,
        smoothing_rad_s=cfg.smoothing_rad_s, ripple_amplitude_Nm=cfg.ripple_amplitude_Nm,
        ripple_period_rad=cfg.ripple_period_rad, first_moment_gravity_Nm=g_e)


def reduced_model_from_plant(cfg: PlantConfig, first_moment_extra_kgm=None) -> reduced.ReducedModel:
    """:class:`veloce_pin.dynamics.reduced.ReducedModel` of the plant's truth (``cfg.params``, ``cfg.forearm``);
    ``first_moment_extra_kgm``: as :func:`drive_terms_from_plant`."""
    return reduced.reduced_model(cfg.params, cfg.forearm, drive_terms_from_plant(cfg, first_moment_extra_kgm))


@dataclass
class ReducedState:
    """State of :class:`ReducedPlant`: x = [X, X'] (8,) [m, m, m, rad; m/s, m/s, m/s, rad/s], the actuated
    joints q_a (4,) [rad] and q_a' (4,) [rad/s] at x (closed-form IK), time t_s [s]."""

    x: np.ndarray
    q_a: np.ndarray
    v_a: np.ndarray
    t_s: float = 0.0


class ReducedPlant:
    """The reduced simulation engine: ``ReducedPlant(cfg, first_moment_extra_kgm=None)``, then
    :meth:`initial_state`, :meth:`step`, :meth:`measure` (the interface of :class:`veloce_pin.sim.plant.Plant`).

    Dynamics: (R1)-(R2) of :mod:`veloce_pin.dynamics.reduced` with the plant's truth
    (:func:`reduced_model_from_plant`), one control period = one call of the compiled RK4 step (``substeps``
    sub-steps, torque held), ``backend`` as :func:`veloce_pin.dynamics.reduced.compiled_step`. Command path
    and sensors: :class:`veloce_pin.sim.plant.DriveInterface`, the closed-chain plant's own. The four platform
    coordinates are the chain's independent coordinates, so there is no closure to drift or project:
    ``max_drift_m`` and ``max_closure_gap_m`` stay 0. ``first_moment_extra_kgm``: the gravity torque of a
    rear-arm first-moment error, a parameter of the compiled step (:func:`drive_terms_from_plant`).
    """

    engine = "reduced"

    def __init__(self, cfg: PlantConfig, first_moment_extra_kgm=None, backend: str = "auto"):
        self.cfg = cfg
        self.model = reduced_model_from_plant(cfg, first_moment_extra_kgm)
        self._step = reduced.compiled_step(self.model, cfg.substeps, backend=backend)
        self.io = DriveInterface(cfg)
        self.peak_torque_Nm = self.io.peak_torque_Nm
        self.max_drift_m = 0.0
        self.max_closure_gap_m = 0.0

    def initial_state(self, X0: np.ndarray) -> ReducedState:
        """The robot at rest at the pose X0 [m, m, m, rad]."""
        X0 = np.array(X0, dtype=float)
        q, qd, _, _, _ = kin.joint_motion(self.cfg.params, X0, np.zeros(4), np.zeros(4))
        return ReducedState(x=np.concatenate([X0, np.zeros(4)]), q_a=np.array(q, dtype=float), v_a=qd)

    def platform_pose(self, s: ReducedState) -> np.ndarray:
        """True platform pose X [m, m, m, rad]."""
        return s.x[:4].copy()

    def joint_positions(self, s: ReducedState) -> np.ndarray:
        return s.q_a.copy()

    def measure(self, s: ReducedState) -> np.ndarray:
        """Encoder reading [rad]: the actuated angles quantised to the nearest count."""
        return self.io.encoder(s.q_a)

    def step(self, s: ReducedState, tau_cmd: np.ndarray, dt_s: float) -> tuple[ReducedState, np.ndarray, bool]:
        """Advance one control period with the commanded torque held (ZOH); as
        :meth:`veloce_pin.sim.plant.Plant.step`: (new state, applied torque [N m], saturated flag), and
        :class:`SimulationError` if the state becomes non-finite or diverges."""
        tau_app, sat = self.io.applied_torque(tau_cmd, s.t_s)
        try:
            xn, joint = self._step(s.x, tau_app, dt_s)
        except SimulationError as exc:
            raise SimulationError(f"simulation diverged (non-finite state) at t = {s.t_s:.4f} s; try more "
                                  f"integrator.substeps or check the gains / plant file ({exc})") from None
        q_a, v_a = joint[:4].copy(), joint[4:].copy()
        self.io.check_speed(v_a, s.t_s)
        return ReducedState(x=xn.copy(), q_a=q_a, v_a=v_a, t_s=s.t_s + dt_s), tau_app, sat


def make_plant(cfg: PlantConfig, engine: str | None = None, *, first_moment_extra_kgm=None,
               extra_torque: ExtraTorque | None = None):
    """The simulated robot of ``engine`` (:data:`ENGINES`; None: :data:`DEFAULT_ENGINE`) for the truth ``cfg``.

    A rear-arm first-moment error ``first_moment_extra_kgm`` [kg m] (4,) is the compiled drive term of the
    reduced engine and ``extra_torque`` of the closed-chain one
    (:func:`veloce_pin.sim.plant.first_moment_torque`: the same torque -delta g cos(q)).
    ``extra_torque`` (any f(q_a, v_a)) is for the closed-chain engine only: a Python callback per RK4 stage
    has no place in the compiled step."""
    engine = DEFAULT_ENGINE if engine is None else engine
    if engine not in ENGINES:
        raise ArgumentError(f"unknown engine {engine!r}; use one of {', '.join(ENGINES)}")
    if engine == "reduced":
        if extra_torque is not None:
            raise ArgumentError("extra_torque is a closed-chain engine hook; the reduced engine takes the "
                                "first-moment term as first_moment_extra_kgm")
        return ReducedPlant(cfg, first_moment_extra_kgm)
    if first_moment_extra_kgm is not None:
        if extra_torque is not None:
            raise ArgumentError("give first_moment_extra_kgm or extra_torque, not both")
        extra_torque = first_moment_torque(first_moment_extra_kgm, cfg.params.inertia.gravity_m_s2)
    return Plant(cfg, extra_torque=extra_torque)


def benchmark_engines(cfg: PlantConfig, X0=None, *, n_reduced: int = 2000, n_closed_chain: int = 100,
                      repeats: int = 3, backend: str = "auto") -> dict:
    """Wall time per control period [us] of the compiled reduced step and of the closed-chain plant's step.

    Both start at rest at ``X0`` (default: the home pose) with the torque that holds the reduced model
    there (gravity + friction offset), the control period of ``cfg.params`` and ``cfg.substeps`` sub-steps;
    medians over ``repeats`` runs. Also reports the load average (the machine may be shared).
    """
    p = cfg.params
    X0 = kin.home_pose(p) if X0 is None else np.asarray(X0, dtype=float)
    dt = float(p.control.period_s)
    m = reduced_model_from_plant(cfg)
    _, b, q, qd = reduced.mass_and_bias(m, X0, np.zeros(4))
    tau = b + reduced.disturbance_torque(m.drive, q, qd)
    step = reduced.compiled_step(m, cfg.substeps, backend=backend)
    x0 = np.concatenate([X0, np.zeros(4)])
    res_r = reduced.benchmark_step(step, x0, tau, dt, n_reduced, repeats)
    plant = Plant(cfg)
    times = []
    for _ in range(int(repeats)):
        s = plant.initial_state(X0)
        t0 = time.perf_counter()
        for _ in range(int(n_closed_chain)):
            s, _, _ = plant.step(s, tau, dt)
        times.append((time.perf_counter() - t0) / int(n_closed_chain))
    cc_us = 1e6 * float(np.median(times))
    return {"reduced": res_r, "closed_chain": {"us_per_period": cc_us, "us_per_period_min": 1e6 * float(np.min(times)),
                                               "n_periods": int(n_closed_chain), "repeats": int(repeats)},
            "ratio_closed_chain_over_reduced": cc_us / res_r["us_per_period"], "control_period_s": dt,
            "substeps": int(cfg.substeps), "load_average_1min": os.getloadavg()[0], "cpu_count": os.cpu_count()}


def engine_benchmarks(cfg: PlantConfig | None = None, *, controller: str = "ex-pdff-2", scenario: int = 1,
                      repeats: int = 3) -> dict:
    """The engine figures of ``veloce-pin bench --engines``: per-period step time of both engines
    (:func:`benchmark_engines`) and, in the same run, the real-time factor sim_s / wall_s of a whole
    experiment (``controller`` on ``scenario``, :func:`veloce_pin.sim.experiment.run`) on each engine, their
    RMSET [cm] / RMSER [deg] and the speed ratio. ``cfg``: the plant (default: the built-in truth)."""
    from veloce_pin.sim.experiment import run
    from veloce_pin.sim.plant import load_plant_file

    cfg = load_plant_file(None) if cfg is None else cfg
    out = {"step": benchmark_engines(cfg, repeats=repeats), "experiment": {}}
    for engine in ENGINES:
        r = run(controller, scenario=scenario, plant=cfg, engine=engine)
        out["experiment"][engine] = {"sim_s": r.sim_s, "wall_s": r.wall_s, "real_time_factor": r.sim_s / r.wall_s,
                                     "rmset_cm": r.rmset_cm, "rmser_deg": r.rmser_deg}
    e = out["experiment"]
    out["experiment"]["controller"], out["experiment"]["scenario"] = controller, scenario
    out["experiment"]["speed_ratio_reduced_over_closed_chain"] = \
        e["reduced"]["real_time_factor"] / e["closed-chain"]["real_time_factor"]
    out["load_average_1min"] = os.getloadavg()[0]
    return out


def format_engine_benchmarks(res: dict) -> str:
    """Text lines of :func:`engine_benchmarks`."""
    st, ex = res["step"], res["experiment"]
    lines = [f"simulation engines (load average {res['load_average_1min']:.2f}, {st['cpu_count']} CPUs):",
             f"  one control period ({st['control_period_s'] * 1e3:g} ms, {st['substeps']} RK4 sub-steps): reduced "
             f"({st['reduced']['backend']}) {st['reduced']['us_per_period']:.1f} us, closed-chain "
             f"{st['closed_chain']['us_per_period']:.1f} us (x{st['ratio_closed_chain_over_reduced']:.1f})"]
    for engine in ENGINES:
        r = ex[engine]
        lines.append(f"  scenario {ex['scenario']} {ex['controller']} on {engine}: {r['sim_s']:.2f} s simulated in "
                     f"{r['wall_s']:.3f} s, real-time factor {r['real_time_factor']:.1f}; RMSET {r['rmset_cm']:.6f} cm,"
                     f" RMSER {r['rmser_deg']:.5f} deg")
    lines.append(f"  real-time factor ratio reduced / closed-chain: {ex['speed_ratio_reduced_over_closed_chain']:.1f}")
    return "\n".join(lines)
