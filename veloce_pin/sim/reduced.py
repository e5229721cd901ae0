"""The plant's truth as a reduced model (:mod:`veloce_pin.dynamics.reduced`), and the two engines timed side by side.

:func:`reduced_model_from_plant` reads a :class:`veloce_pin.sim.plant.PlantConfig`: the rigid-body truth
``params`` (parameters + overrides + the plant's payload), the forearm rod model, and the per-joint drive
(rotor inertia, damping, friction with f_x = f_s - f_c, sign smoothing, ripple). The torque gain, the
saturation, the torque noise and the encoder quantisation act outside the dynamics (on the command and
on the reading) and are not part of it.

:func:`benchmark_engines` times, in one run, one control period of the compiled reduced step and of the
closed-chain :class:`~veloce_pin.sim.plant.Plant` (RK4 on the 28-coordinate tree with
``pin.constraintDynamics`` and the closure projection) from the same state and torque.
"""

from __future__ import annotations

import os
import time

import numpy as np

from veloce_pin.dynamics import reduced
from veloce_pin.robot import kinematics as kin
from veloce_pin.sim.plant import Plant, PlantConfig

__all__ = ["drive_terms_from_plant", "reduced_model_from_plant", "benchmark_engines"]


def drive_terms_from_plant(cfg: PlantConfig) -> reduced.DriveTerms:
    """The drive of (R1) from the plant file's friction, actuator and ripple entries."""
    return reduced.DriveTerms(
        rotor_inertia_kgm2=cfg.rotor_inertia_kgm2, damping_Nms_rad=cfg.damping_Nms_rad, coulomb_Nm=cfg.coulomb_Nm,
        viscous_Nms_rad=cfg.viscous_Nms_rad, offset_Nm=cfg.offset_Nm,
        stribeck_extra_Nm=cfg.stribeck_static_Nm - cfg.coulomb_Nm, stribeck_velocity_rad_s=cfg.stribeck_velocity_rad_s,
        smoothing_rad_s=cfg.smoothing_rad_s, ripple_amplitude_Nm=cfg.ripple_amplitude_Nm,
        ripple_period_rad=cfg.ripple_period_rad)


def reduced_model_from_plant(cfg: PlantConfig) -> reduced.ReducedModel:
    """:class:`veloce_pin.dynamics.reduced.ReducedModel` of the plant's truth (``cfg.params``, ``cfg.forearm``)."""
    return reduced.reduced_model(cfg.params, cfg.forearm, drive_terms_from_plant(cfg))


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
