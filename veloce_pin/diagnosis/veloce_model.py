"""The VELOCE nominal model for the diagnosis engine (issue 5), its effect library, the augmented
parameter file, the simulation gap and the "locate" figure.

Nominal torque (what the drive must be commanded to produce the measured motion)::

    tau_nom = Gamma^2(q, q', q'') / k,   Gamma^2 = Gamma^1 of eq. (9) + F(q') of eq. (10) + ripple(q)   (11)

evaluated on the engine's filtered signals (:func:`veloce_pin.diagnosis.engine.prepare_signals`:
local cubic fits of the measured q on the time stamps, window 50 ms by default): Gamma^1 =
:func:`veloce_pin.identification.friction.rigid_and_actuator_torque` (Cartesian form (6) at X = FK(q),
:func:`veloce_pin.robot.kinematics.cartesian_motion`), F and ripple = :func:`veloce_pin.dynamics.models.friction_torque`
and :func:`veloce_pin.dynamics.models.ripple_torque`, k = ``model_terms.torque_gain``.

One documented deviation from eq. (10): on MEASURED velocities the Coulomb sign(q') is evaluated as
tanh(q' / 0.02 rad/s) (:data:`COULOMB_EPS_RAD_S`, the library's ``coulomb_friction`` width, or the
parameter file's ``coulomb_smoothing_rad_s`` if larger). Below ~0.02 rad/s the sign of a filtered
encoder velocity is decided by quantisation noise, and the plant's friction is itself regularised
(tanh(v / 0.01 rad/s)); with the exact sign the diagnosis of a log from the DEFAULT plant named a
spurious negative Stribeck term on joints 1, 2, 4 (measured: F_s = -0.69, -1.48, -1.15 N m on
scenario 1); with the tanh it names nothing.

Effect library (:func:`veloce_joint_effects` + :meth:`VeloceModel.model_effects`), each a regressor
of the COMMANDED torque with its physical meaning and units:

* ``coulomb_friction`` F_c [N m], ``viscous_friction`` F_v [N m s/rad] (column q': viscous friction
  or rotor damping B, the log cannot tell them apart; reported as their sum),
  ``torque_offset`` tau_0 [N m], ``stribeck_friction`` F_s [N m] (v_s [rad/s] from a grid),
  ``actuator_inertia`` I_a [kg m^2] (column q''), ``torque_gain`` g [-] (tau_cmd = (1 + g) tau_nom,
  i.e. the drive gain k_new = k / (1 + g)) -- the generic ones of :mod:`.effects`;
* ``position_ripple`` a, b [N m]: a sin(2 pi q / P) + b cos(2 pi q / P) with the period P picked from
  :data:`RIPPLE_PERIOD_GRID_RAD` = 2 pi / N, N = 10 ... 100 (cogging of a direct-drive motor). The
  generic long periods (2 pi ... pi / 2) are NOT offered: over the +-0.2 rad the joints travel they
  are smooth functions of q that compete with ``gravity_moment`` and ``torque_offset``;
* ``payload_mass`` m [kg] (one parameter, all joints): d tau / d m_payload = J_m^-T [x'', y'', z'' + g, 0] / k,
  obtained as the difference of two evaluations of Gamma of eq. (6) with the payload 1 kg apart
  (exact: Gamma is linear in the payload mass);
* ``gravity_moment`` delta(m_a r_a) [kg m]: column g cos(q_i) / k (error of the first moment of
  eq. (4)), offered twice, as mutually exclusive variants: per joint, and one delta common to the
  four identical rear arms (``hyper = {"arms": 4}``, a wrong rear-arm mass or centre of mass). The
  common variant is needed: a block candidate (``payload_mass``) improves all joints at once and
  wins a greedy step against any single-joint candidate; with a wrong rear-arm mass hidden in the
  log and only the per-joint variant offered, the engine named a NEGATIVE payload (-0.08 kg) first,
  then gravity_moment on joints 4 and 2 and a spurious actuator inertia on joints 3 and 1.
  Changing ``inertia.rear_arm_mass_kg`` changes m_a r_a only: the rear arm's inertia about its axis
  is its own parameter (``rear_arm_inertia_kgm2``, published) in both the model and the URDF.

* ``forearm_inertia`` c [-] (OPT-IN: offered only when named in ``include``, :data:`OPTIONAL_EFFECTS`):
  an error of the forearm rods' rotational inertia (:meth:`VeloceModel.optional_effects`).

Forearm rods of the nominal model (``VeloceModel(forearm=...)``, default
:data:`veloce_pin.sim.plant.DEFAULT_FOREARM` = ``"uniform-rod"``, the default plant's rods): Gamma^2 of eq. (11)
neglects the rods' rotational inertia (assumption 2: point masses at the rod ends); the default nominal adds
it as the difference of the full closed-chain inverse dynamics with uniform and with point-mass rods at the
measured motion (:meth:`VeloceModel.forearm_column`, every 10th sample + cubic spline; measured 0.28-0.34 s
for the 6.5 s exciting log), so that "consistent" is the default plant's truth and a default-plant log has
nothing to find. Measured with the point-mass nominal (the model of session 1): on the exciting trajectory
the opt-in ``forearm_inertia`` was named on a default-plant log with nothing hidden (c = 0.92, held-out RMS
0.076 -> 0.073 N m per joint), and a hidden actuator inertia of joint 3 came out 10.3 % low (the point-mass
rods carry more inertia, m L^2 / 4 against m L^2 / 12); ``forearm="point-mass"`` keeps that model.

Velocity-nonlinear parameters (Coulomb F_c, Stribeck F_s) are corrected for the bias of fitting them on the
filtered velocity by simulation (:func:`simulation_bias_correction`, default on in :func:`run_diagnosis`).

Rest samples (option ``rest_speed_rad_s`` of :func:`run_diagnosis`, default None = off): samples with
|q'_f| below it leave the fit and the held-out score (:func:`veloce_pin.diagnosis.engine.diagnose`).
Measured on the twelve hidden-effect logs at 0.01 ... 0.05 rad/s: no false alarm, all effects still
named exactly, but the ``stribeck_friction`` case is not fixed (0.05 rad/s: F_s -9.2 % / +4.4 %, held-out
shrink 30 % / 31 %; 0.02 rad/s: -14.6 % / -0.8 %, 53 % / 45 %; off: -19.3 % / -0.4 %, 42 % / 30 %): the
mask removes the low-speed samples that carry the Stribeck torque together with the stiction, and the
shrink is bounded by the ~0.08 N m noise floor. It is therefore not the default.

Low-speed trajectory (:func:`low_speed_trajectory`): constant-velocity joint sweeps at 0.03-0.4 rad/s in both
directions, where Stribeck friction is identified (the scenario path's rest-to-rest quintics cross that range
only while accelerating or decelerating). Measured (hidden F_s = 0.5 N m, v_s = 0.1 rad/s on joints 1-2, torque
noise 0.03 N m, seed 3): named exactly with v_s = 0.1; F_s by least squares 0.437 / 0.468 N m (-12.5 % / -6.5 %;
scenario 1: -19.3 % / -0.4 %), after the simulation bias correction 0.505 / 0.493 N m (+1.0 % / -1.5 %; scenario 1:
+1.9 % / +3.4 %); held-out shrink 72.4 % / 64.7 % (scenario 1: 41 % / 29.5 %, stiction at rest); nothing hidden ->
nothing named.

:func:`augmented_params` turns a :class:`~veloce_pin.diagnosis.engine.DiagnosisResult` into a
:class:`~veloce_pin.params.VeloceParams` (friction, Stribeck, ``model_terms``, ``inertia.payload_kg``)
that every other command loads (``--model FILE``); :func:`simulation_gap` replays the log's controller
and reference on the model (see its doc); :func:`run_diagnosis` does everything and
:func:`diagnosis_case_for_report` is the case of ``veloce-pin reproduce``.
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Sequence

import numpy as np

from veloce_pin.robot import kinematics as K
from veloce_pin.dynamics import models
from veloce_pin.exceptions import (ConvergenceError, ModelError, SimulationError, SingularityError, UnreachablePoseError,
                          VelocePinError)
from veloce_pin.params import VeloceParams, default_params, load_params
from veloce_pin.diagnosis.effects import (STRIBECK_VS_GRID_RAD_S, ActuatorInertia, BlockEffect, ColumnEffect, CoulombFriction, Effect,
                      PositionRipple, Signals, StribeckFriction, TorqueGain, TorqueOffset, ViscousFriction)
from veloce_pin.diagnosis.engine import DiagnosisResult, SelectionCriteria, diagnose, refit

#: Width [rad/s] of tanh(q'/eps) replacing sign(q') on measured velocities (module doc).
COULOMB_EPS_RAD_S = 0.02
#: Ripple periods [rad] tried: 2 pi / N (N = cogging periods per turn).
RIPPLE_PERIODS_PER_REV = (10, 20, 30, 40, 50, 60, 80, 100)
RIPPLE_PERIOD_GRID_RAD = tuple(2 * math.pi / n for n in RIPPLE_PERIODS_PER_REV)
JOINT_NAMES = ("I", "II", "III", "IV")
MODEL_SPECS = ("consistent", "as-published")
#: |velocity| below which a sample counts as "at rest" in the locate statistics [rad/s].
REST_SPEED_RAD_S = 0.02
#: Opt-in model effects (offered only when named in ``include``), see :meth:`VeloceModel.optional_effects`.
OPTIONAL_EFFECTS = ("forearm_inertia",)
#: Every FOREARM_DECIMATION-th filtered sample gets the two closed-chain inverse dynamics of the
#: ``forearm_inertia`` column; the others by a cubic spline in time (the signals are already
#: low-passed by the 50 ms local-polynomial filter, so 10 samples = 10 ms resolve them).
FOREARM_DECIMATION = 10
#: Fixed-point iterations of :func:`simulation_bias_correction` (one replay of the log on the model each).
BIAS_CORRECTION_ITERATIONS = 2


class VeloceViscous(ViscousFriction):
    """``viscous_friction`` with the VELOCE wording: F_v q' and the rotor damping B of eq. (8) share the column."""

    meaning = "viscous friction or rotor damping B (same column q'): F_v q', identified as their sum"


def veloce_joint_effects(eps_rad_s: float = COULOMB_EPS_RAD_S, ripple_grid: Sequence[float] = RIPPLE_PERIOD_GRID_RAD,
                         stribeck_grid: Sequence[float] = STRIBECK_VS_GRID_RAD_S, include=None) -> list[Effect]:
    """Per-joint candidates for VELOCE (module doc); ``include``: names to keep."""
    effs: list[Effect] = [CoulombFriction(eps_rad_s), VeloceViscous(), TorqueOffset()]
    effs += [StribeckFriction(v, eps_rad_s) for v in stribeck_grid]
    effs += [ActuatorInertia(), TorqueGain()]
    effs += [PositionRipple(p) for p in ripple_grid]
    if include is not None:
        known = {e.name for e in effs} | {"payload_mass", "gravity_moment"} | set(OPTIONAL_EFFECTS)
        unknown = set(include) - known
        if unknown:
            raise VelocePinError(f"unknown effect name(s) {sorted(unknown)}; known: {sorted(known)}")
        effs = [e for e in effs if e.name in set(include)]
    return effs


class VeloceModel:
    """Nominal model Gamma^2 / k of the VELOCE for :func:`veloce_pin.diagnosis.engine.diagnose`.

    ``params``: the model's parameters (a scenario's payload must already be in them, see
    :meth:`for_log`); ``convention``: J of eq. (9), ``"consistent"`` or ``"as-published"``.
    """

    def __init__(self, params: VeloceParams, convention: str = "consistent", name: str | None = None,
                 eps_rad_s: float = COULOMB_EPS_RAD_S, base_params: VeloceParams | None = None,
                 forearm: str | None = None):
        from veloce_pin.sim.plant import DEFAULT_FOREARM, FOREARMS

        if convention not in models.CONVENTIONS:
            raise ModelError(f"unknown model convention {convention!r}; use one of {models.CONVENTIONS}")
        forearm = DEFAULT_FOREARM if forearm is None else forearm
        if forearm not in FOREARMS:
            raise ModelError(f"unknown forearm model {forearm!r}; use one of {FOREARMS}")
        self.forearm = forearm
        self._name0 = name or f"VELOCE Gamma^2 of eq. (11), {convention} convention ({params.origin})"
        self.params = params
        self.base_params = params if base_params is None else base_params  # without a scenario payload
        self.convention = convention
        self.eps_rad_s = max(float(eps_rad_s), float(params.friction.coulomb_smoothing_rad_s))
        self.joint_names = list(JOINT_NAMES)
        self.name = self._name0 + \
            (", + uniform-rod forearm inertia" if forearm == "uniform-rod" else ", point-mass forearms (assumption 2)")
        self._key = None
        self._cache = None
        self._fkey = None
        self._fcol = None
        self.forearm_column_cost_s = None  # wall time [s] of the last forearm_inertia column

    def for_log(self, log) -> "VeloceModel":
        """The model with the payload of the log's scenario (``log.meta['scenario']``) added: a
        scenario's payload is known to the model (Sec. V-D). Other logs: the model itself."""
        from veloce_pin.sim.trajectories import SCENARIOS, scenario_params

        sc = (log.meta or {}).get("scenario")
        if sc in SCENARIOS and SCENARIOS[sc]["payload_kg"]:
            return VeloceModel(scenario_params(self.base_params, sc), self.convention, self._name0 + f" + scenario {sc} payload",
                               self.eps_rad_s, base_params=self.base_params, forearm=self.forearm)
        return self

    # -- evaluation (cached per Signals: the engine calls with the same q array several times) --
    def _evaluate(self, sig: Signals):
        if self._key is not None and self._key[0] is sig.q_rad and self._key[1] is sig.dq_rad_s:
            return self._cache
        p = self.params
        q, qd, qdd = sig.q_rad, sig.dq_rad_s, sig.ddq_rad_s2
        if q.shape[1] != 4:
            raise ModelError(f"the VELOCE model has 4 joints, the log has {q.shape[1]}")
        X, Xd, Xdd = K.cartesian_motion(p, q, qd, qdd, K.home_pose(p))
        # H = Gamma^1 of eq. (9): identification.rigid_and_actuator_torque is exactly cartesian_motion + gamma1;
        # written out here because X, X', X'' are needed again for the payload column
        H = models.gamma1(p, X, Xd, Xdd, self.convention)
        f = p.friction
        sgn = np.tanh(qd / self.eps_rad_s)
        F = (f.coulomb_Nm * sgn + f.viscous_Nms_rad * qd + f.offset_Nm
             + f.stribeck_extra_Nm * np.exp(-(qd / f.stribeck_velocity_rad_s) ** 2) * sgn)
        k = p.model_terms.torque_gain
        tau = (H + F + models.ripple_torque(p, q)) / k
        p1 = p.with_overrides({"inertia": {"payload_kg": p.inertia.payload_kg + 1.0}}, origin="+1 kg payload (column)")
        dpay = (models.gamma_cartesian(p1, X, Xd, Xdd) - models.gamma_cartesian(p, X, Xd, Xdd)) / k
        self._key, self._cache = (sig.q_rad, sig.dq_rad_s), (tau, dpay, X)
        return self._cache

    def nominal_torque(self, sig: Signals) -> np.ndarray:
        """(N, 4) commanded torque [N m] at the filtered measured motion: Gamma^2 / k of eq. (11), plus
        with ``forearm = "uniform-rod"`` (default, the default plant's rods) the torque of the rods'
        rotational inertia that assumption 2 neglects (:meth:`forearm_column`)."""
        tau = self._evaluate(sig)[0]
        if self.forearm == "uniform-rod":
            tau = tau + self.forearm_column(sig)
        return tau

    def model_effects(self) -> list[Effect]:
        """VELOCE-specific candidates: ``payload_mass`` (block) and ``gravity_moment`` (per joint)."""
        g = self.params.inertia.gravity_m_s2
        k = self.params.model_terms.torque_gain
        payload = BlockEffect("payload_mass", "unknown point mass on the tool (payload), torque J_m^-T [X'' + g e_z, 0] m",
                              ("m",), ("kg",), lambda sig: self._evaluate(sig)[1][:, :, None], nonnegative=())
        grav = ColumnEffect("gravity_moment", "error of the rear-arm gravity first moment m_a r_a of eq. (4), "
                            "torque delta(m_a r_a) g cos(q)", ("delta_ma_ra",), ("kg m",),
                            lambda sig, j: (g * np.cos(sig.q_rad[:, j]) / k[j])[:, None], hyper={})
        grav_all = BlockEffect("gravity_moment", "the same error of the gravity first moment m_a r_a of eq. (4) on all four "
                               "(identical) rear arms, e.g. a wrong rear-arm mass: torque delta(m_a r_a) g cos(q_i)",
                               ("delta_ma_ra",), ("kg m",),
                               lambda sig: (g * np.cos(sig.q_rad) / k)[:, :, None], hyper={"arms": 4})
        return [payload, grav_all, grav]

    def forearm_column(self, sig: Signals, decimation: int = FOREARM_DECIMATION) -> np.ndarray:
        """(N, 4) column of ``forearm_inertia`` [N m per unit c]: tau_uniform - tau_point-mass of the FULL
        closed-chain inverse dynamics (:func:`veloce_pin.robot.closed_chain.inverse_dynamics`, no armature) at
        the filtered measured motion (X = FK(q) of the model), divided by the drive gain k.

        Rigid-body dynamics are linear in the inertia parameters and the two rod models differ only in
        the rods' transverse inertia about their centre (m L^2 / 12 vs m L^2 / 4,
        :func:`veloce_pin.robot.urdf.rod_inertia_diag_kgm2`; same mass and centre), so this column times c is
        exactly the torque of a transverse rod inertia I = I_pm + c (I_uniform - I_pm): c = 0 is
        assumption 2 of the paper (model (7)), c = 1 uniform rods. Evaluated on every
        ``decimation``-th sample (plus the last) and interpolated by a cubic spline in time."""
        if self._fkey is not None and self._fkey[0] is sig.q_rad and self._fkey[1] is sig.dq_rad_s \
                and self._fkey[2] == decimation:
            return self._fcol
        from scipy.interpolate import CubicSpline

        from veloce_pin.robot import closed_chain as cc

        t0 = time.perf_counter()
        X = self._evaluate(sig)[2]
        p = self.params
        ru, rp = cc.load_robot(p, forearm="uniform-rod"), cc.load_robot(p, forearm="point-mass")
        wu, wp = cc.make_workspace(ru), cc.make_workspace(rp)
        N = sig.n_samples
        rows = np.unique(np.r_[np.arange(0, N, max(int(decimation), 1)), N - 1])
        d = np.zeros((rows.size, 4))
        for k, i in enumerate(rows):
            qa, v, a = sig.q_rad[i], sig.dq_rad_s[i], sig.ddq_rad_s2[i]
            tu = cc.inverse_dynamics(ru, wu, cc.configuration_from_pose(ru, X[i], qa, wu), v, a)
            tp = cc.inverse_dynamics(rp, wp, cc.configuration_from_pose(rp, X[i], qa, wp), v, a)
            d[k] = tu - tp
        col = d if rows.size == N else CubicSpline(sig.t_s[rows], d, axis=0)(sig.t_s)
        col = col / p.model_terms.torque_gain
        self._fkey, self._fcol = (sig.q_rad, sig.dq_rad_s, decimation), col
        self.forearm_column_cost_s = time.perf_counter() - t0
        return col

    def optional_effects(self) -> list[Effect]:
        """Opt-in candidates (:data:`OPTIONAL_EFFECTS`, offered only when named in ``include``):

        ``forearm_inertia`` c [-] (one parameter, all joints): an error of the forearm rods' rotational
        inertia, column :meth:`forearm_column`: the rods' transverse inertia is I_nominal + c (I_uniform - I_pm),
        i.e. c = -1 on a point-mass plant against the default (uniform-rod) nominal, c = +1 on a
        uniform-rod plant against a point-mass nominal (``forearm="point-mass"``, assumption 2 of the paper).
        Opt-in: the default nominal already has the default plant's rods."""
        rods = "uniform rods" if self.forearm == "uniform-rod" else "point masses at the rod ends (assumption 2)"
        fore = BlockEffect("forearm_inertia", f"error of the forearm rods' rotational inertia (nominal: {rods}): torque of "
                           "c (I_uniform - I_point-mass) of the rods' transverse inertia, c = -1 point masses / +1 uniform "
                           "rods relative to a uniform / point-mass nominal", ("c",), ("1",),
                           lambda sig: self.forearm_column(sig)[:, :, None])
        return [fore]

    def joint_effects(self, include=None) -> list[Effect]:
        return veloce_joint_effects(self.eps_rad_s, include=include)

    def describe(self) -> str:
        return self.name


def load_nominal_model(spec: str | os.PathLike | VeloceParams | None = "consistent", forearm: str | None = None) -> VeloceModel:
    """``"consistent"`` (the toolkit's default parameters = the default plant's truth, J = rotor inertia),
    ``"as-published"`` (same parameters, J = 0.0126 kg m^2 of Sec. V-A) or a parameter file path
    (consistent convention) / :class:`VeloceParams`; ``forearm``: the rods (:class:`VeloceModel`,
    default the default plant's uniform rods)."""
    if spec is None or spec == "consistent":
        return VeloceModel(default_params(), "consistent", "VELOCE default parameters, consistent convention", forearm=forearm)
    if spec == "as-published":
        return VeloceModel(default_params(), "as-published", "VELOCE default parameters, as-published convention (J = 0.0126)",
                           forearm=forearm)
    if isinstance(spec, VeloceParams):
        return VeloceModel(spec, "consistent", forearm=forearm)
    if not os.path.isfile(os.fspath(spec)):
        raise ModelError(f"--model: '{spec}' is neither 'consistent', 'as-published' nor an existing parameter file")
    return VeloceModel(load_params(spec), "consistent", f"VELOCE parameters from {spec}, consistent convention", forearm=forearm)


# =============================================================================================
# Augmented model
# =============================================================================================
@dataclass
class Augmentation:
    """Augmented parameters and the notes on what could not be represented exactly."""

    params: VeloceParams
    changes: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def augmented_params(res: DiagnosisResult, model: VeloceModel) -> Augmentation:
    """The nominal parameters (without a scenario payload) plus the selected effects (module doc).

    Command-side parameters (fitted on tau_cmd) are converted to the Gamma side with the final drive
    gain k_new = k / (1 + g) (1 when ``torque_gain`` is not selected). Non-physical values are kept
    (they are flagged in the diagnosis) except where the parameter file forbids them
    (``viscous_Nms_rad``, ``coulomb_Nm`` >= 0, ``payload_kg`` >= 0: clipped, with a note).
    """
    base = model.base_params
    d = base.to_dict()
    f, mt = d["friction"], d["model_terms"]
    notes: list[str] = []
    changes: list[dict] = []
    sel = res.selection
    k_nom = np.array(mt["torque_gain"], dtype=float)
    k_new = k_nom.copy()
    for cand, th in zip(sel.selected, sel.theta):
        if cand.effect.name == "torque_gain":
            j = cand.joints[0]
            k_new[j] = k_nom[j] / (1.0 + th[0])
    for cand, th in zip(sel.selected, sel.theta):
        e, name = cand.effect, cand.effect.name
        if name == "payload_mass":
            m = float(th[0])
            new = d["inertia"]["payload_kg"] + m
            if new < 0:
                notes.append(f"payload_mass {m:.4g} kg would make inertia.payload_kg negative; clipped to 0")
                new = 0.0
            d["inertia"]["payload_kg"] = new
            changes.append({"effect": name, "key": "inertia.payload_kg", "delta": m, "value": new})
            continue
        if name == "gravity_moment" and len(cand.joints) > 1:
            for j in cand.joints:
                delta = (k_new[j] / k_nom[j]) * th[0]
                mt["arm_first_moment_extra_kgm"][j] = mt["arm_first_moment_extra_kgm"][j] + delta
                changes.append({"effect": name, "joint": j + 1, "key": "model_terms.arm_first_moment_extra_kgm",
                                "delta": float(delta), "value": float(mt["arm_first_moment_extra_kgm"][j])})
            continue
        if name == "forearm_inertia":
            notes.append(f"forearm_inertia c = {th[0]:.4g} (0: point-mass rods of assumption 2, 1: uniform rods): the rods' "
                         "inertia is a property of the closed-chain model (plant file 'forearm', closed_chain.load_robot "
                         "forearm=...), model (7) and the parameter file have no term for it; not written")
            continue
        j = cand.joints[0]
        s = k_new[j]
        key, delta = None, None
        if name == "coulomb_friction":
            key, delta = "coulomb_Nm", s * th[0]
            f[key][j] = f[key][j] + delta
        elif name == "viscous_friction":
            key, delta = "viscous_Nms_rad", s * th[0]
            f[key][j] = f[key][j] + delta
            notes.append(f"joint {j + 1}: viscous_friction {delta:.4g} N m s/rad is viscous friction or rotor damping B "
                         "(same column q'); written to friction.viscous_Nms_rad")
        elif name == "torque_offset":
            key, delta = "offset_Nm", s * th[0]
            f[key][j] = f[key][j] + delta
        elif name == "stribeck_friction":
            key, delta = "stribeck_extra_Nm", s * th[0]
            vs = float(e.hyper["vs_rad_s"])
            if f[key][j] != 0 and abs(f["stribeck_velocity_rad_s"][j] - vs) > 1e-12:
                notes.append(f"joint {j + 1}: the nominal Stribeck velocity {f['stribeck_velocity_rad_s'][j]} rad/s is replaced "
                             f"by {vs} rad/s")
            f[key][j] = f[key][j] + delta
            f["stribeck_velocity_rad_s"][j] = vs
        elif name == "actuator_inertia":
            key, delta = "arm_inertia_extra_kgm2", s * th[0]
            mt[key][j] = mt[key][j] + delta
        elif name == "gravity_moment":
            key, delta = "arm_first_moment_extra_kgm", (k_new[j] / k_nom[j]) * th[0]
            mt[key][j] = mt[key][j] + delta
        elif name == "torque_gain":
            key, delta = "torque_gain", k_new[j] - k_nom[j]
            mt[key][j] = float(k_new[j])
        elif name == "position_ripple":
            P = float(e.hyper["period_rad"])
            a, b = s * th[0], s * th[1]
            if mt["ripple_amplitude_Nm"][j] != 0 and abs(mt["ripple_period_rad"][j] - P) > 1e-12:
                notes.append(f"joint {j + 1}: the nominal ripple (period {mt['ripple_period_rad'][j]:.4g} rad) is replaced")
                mt["ripple_amplitude_Nm"][j] = 0.0
            key, delta = "ripple_amplitude_Nm", a
            mt[key][j] = mt[key][j] + a
            mt["ripple_period_rad"][j] = P
            se_b = sel.stderr[sel.selected.index(cand)][1] * s
            if abs(b) > 3 * se_b:
                notes.append(f"joint {j + 1}: ripple cos part b = {b:.3g} N m (+- {se_b:.2g}) dropped: the parameter file's "
                             "ripple A sin(2 pi q / P) has no phase")
        else:
            notes.append(f"effect {name} on joint {j + 1} has no place in the parameter file; not written")
            continue
        sec = "model_terms" if key in mt else "friction"
        changes.append({"effect": name, "joint": j + 1, "key": f"{sec}.{key}", "delta": float(delta),
                        "value": float((mt if sec == "model_terms" else f)[key][j])})
    for key in ("coulomb_Nm", "viscous_Nms_rad"):
        for j, v in enumerate(f[key]):
            if v < 0:
                notes.append(f"joint {j + 1}: friction.{key} = {v:.4g} < 0 is non-physical; written as 0")
                f[key][j] = 0.0
    for key in ("coulomb_Nm", "viscous_Nms_rad", "offset_Nm", "stribeck_extra_Nm", "stribeck_velocity_rad_s"):
        f[key] = [float(x) for x in f[key]]
    for key in mt:
        mt[key] = [float(x) for x in mt[key]]
    p = VeloceParams(d, origin=f"{base.origin} + diagnosis ({len(sel.selected)} effects)")
    return Augmentation(p, changes, notes)


# =============================================================================================
# Simulation gap: replay the log's controller and reference on a model
# =============================================================================================
class ModelPlant:
    """Factory of a :class:`veloce_pin.sim.plant.Plant` that adds the per-joint first-moment extra
    delta(m_a r_a) g cos(q) of ``model_terms.arm_first_moment_extra_kgm`` (no plant-file key has it)."""

    def __init__(self, extra_first_moment_kgm: np.ndarray, g_m_s2: float):
        self.extra = np.asarray(extra_first_moment_kgm, dtype=float)
        self.g = float(g_m_s2)

    def __call__(self, cfg):
        from veloce_pin.sim.plant import Plant

        extra, g = self.extra, self.g

        class _P(Plant):
            def acceleration(self, q, v, tau_applied):
                return super().acceleration(q, v, tau_applied - extra * g * np.cos(q[self._ia]))

        return _P(cfg)


def model_plant_config(p: VeloceParams, convention: str = "consistent", encoder_counts_per_rev: int | None = None,
                       forearm: str | None = None):
    """A plant whose truth IS the model ``p`` (the "model" side of the simulation gap).

    ``forearm``: the model's rods (:attr:`VeloceModel.forearm`, default :data:`veloce_pin.sim.plant.DEFAULT_FOREARM`;
    with point-mass rods, assumption 2, the closed-chain dynamics equal model (7) exactly,
    tests/test_compare_models.py), rotor inertia = J of the convention + ``arm_inertia_extra_kgm2``
    (same column q''), damping B, friction (f_c, f_v, d) and Stribeck static = f_c + (f_s - f_c)
    (clipped at 0), v_s, drive gain k, ripple; the first-moment extra goes through
    :class:`ModelPlant`. No torque noise; the encoder resolution of the log (quantisation is part of
    the measured tracking error). The plant regularises sign(v) over 0.01 rad/s (plant default).
    """
    from veloce_pin.params import defaults_dict
    from veloce_pin.sim.plant import DEFAULT_FOREARM, plant_config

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
        notes.append(f"rotor inertia + arm_inertia_extra < 0 on joint(s) {list(np.flatnonzero(J < 0) + 1)}: clipped to 0")
    static = f.coulomb_Nm + f.stribeck_extra_Nm
    raw = {
        "forearm": forearm,
        "friction": {"coulomb": f.coulomb_Nm.tolist(), "viscous": f.viscous_Nms_rad.tolist(), "offset": f.offset_Nm.tolist(),
                     "stribeck": {"static": np.maximum(static, 0).tolist(), "velocity": f.stribeck_velocity_rad_s.tolist()}},
        "actuator": {"rotor_inertia": np.maximum(J, 0).tolist(), "damping": [p.actuator.damping_Nms_rad] * 4,
                     "torque_gain": mt.torque_gain.tolist()},
        "ripple": {"amplitude": mt.ripple_amplitude_Nm.tolist(), "period": mt.ripple_period_rad.tolist()},
        "noise": {"torque_std": 0.0},
    }
    if encoder_counts_per_rev is not None:
        raw["noise"]["encoder_counts_per_rev"] = int(encoder_counts_per_rev)
    cfg = plant_config(raw, source=f"model {p.origin}", base=clean)
    return cfg, ModelPlant(mt.arm_first_moment_extra_kgm, p.inertia.gravity_m_s2), notes


def _log_reference(log, p: VeloceParams):
    """(scenario, trajectory) to replay from the log's meta: a scenario number, waypoints of
    :func:`veloce_pin.sim.trajectories.point_to_point` or the speed levels of :func:`low_speed_trajectory`
    (rebuilt with the parameters ``p``, the controller's) in ``meta['trajectory']``; otherwise the log's
    own ``x_ref`` columns with finite-difference derivatives (uniform sampling only). None if none."""
    from veloce_pin.sim.trajectories import SCENARIOS, Trajectory, point_to_point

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
    from veloce_pin.sim.experiment import rms_errors

    X = K.forward_kinematics_path(p, log.q_rad, log.x_ref)
    return rms_errors(log.x_ref - X)


def replay(log, model_params: VeloceParams, convention: str = "consistent",
           controller_params: VeloceParams | None = None, forearm: str | None = None):
    """Run the log's controller (``meta['controller']``) on its reference (``meta['scenario']``, the
    trajectory in ``meta['trajectory']``: waypoints of a point-to-point path or the levels of
    :func:`low_speed_trajectory`, or else the log's own ``x_ref``, :func:`_log_reference`) with the plant = the MODEL ``model_params`` (:func:`model_plant_config`,
    encoder resolution of the log) and the controller's feedforward model ``controller_params``
    (default ``model_params``); ``forearm``: the model's rods (:func:`model_plant_config`). Returns (RunResult or None, scenario or
    None, notes, reason if None); a replay that fails numerically (divergence, FK not converging) is a reason, not an
    exception."""
    from veloce_pin.sim.control import CONTROLLERS
    from veloce_pin.sim.experiment import run

    meta = log.meta or {}
    ctrl = meta.get("controller")
    if ctrl not in CONTROLLERS:
        return None, None, [], ("the log's meta has no controller (sidecar LOG.csv.json 'controller'): nothing to replay")
    ctrl_p = model_params if controller_params is None else controller_params
    sc, traj = _log_reference(log, ctrl_p)
    if sc is None and traj is None:
        return None, None, [], "the log's meta has neither a scenario nor a trajectory to rebuild: nothing to replay"
    cfg, factory, notes = model_plant_config(model_params, convention, meta.get("encoder_counts_per_rev"), forearm)
    try:
        rr = run(ctrl, scenario=sc if traj is None else None, trajectory=traj, plant=cfg, model_params=ctrl_p,
                 convention=meta.get("convention", convention), plant_factory=factory)
    except (SimulationError, ConvergenceError, SingularityError, UnreachablePoseError) as exc:
        # e.g. a non-physical augmented model whose simulation diverges or leaves the workspace
        return None, sc, notes, f"the replay on the model failed: {type(exc).__name__}: {exc}"
    if rr.log.n_samples != log.n_samples or np.max(np.abs(rr.log.t_s - log.t_s)) > 1e-9:
        return None, sc, notes, (f"the replay has {rr.log.n_samples} samples, the log {log.n_samples}: "
                                 "the log is not a full run of its reference")
    return rr, sc, notes, ""


def simulation_gap(log, model_params: VeloceParams, convention: str = "consistent",
                   controller_params: VeloceParams | None = None, window_s: float = 0.05,
                   forearm: str | None = None) -> dict:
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

    Returns ``{"available": False, "reason": ...}`` if the log does not say what to replay.
    """
    from veloce_pin.measurement.filtering import smooth
    from veloce_pin.sim.trajectories import scenario_params

    if log.x_ref is None:
        return {"available": False, "reason": "the log has no x_ref columns: the measured RMSET/RMSER cannot be computed"}
    t0 = time.perf_counter()
    rr, sc, notes, why = replay(log, model_params, convention, controller_params, forearm)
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


def simulation_bias_correction(res: DiagnosisResult, model: VeloceModel, log, controller_params: VeloceParams | None = None,
                               iterations: int = BIAS_CORRECTION_ITERATIONS) -> tuple[DiagnosisResult, dict]:
    """Correct the parameters of the selected VELOCITY-NONLINEAR effects (``coulomb_friction``,
    ``stribeck_friction``: ``Effect.velocity_nonlinear``) for the bias of fitting them on the filtered velocity.

    Why: the columns are functions f(q'_f) of the 50 ms-filtered velocity, but the measured torque is the
    filtered f(q') of the TRUE velocity, which fluctuates within the window: with the published gains
    (K_p = 4000 N m/rad, K_v = 6 N m s/rad) a 20000-count encoder makes the PD chatter, true q' - q'_f has
    a std of about 0.025 rad/s at every speed level of :func:`low_speed_trajectory`, and the mean of a
    nonlinear f(q') is not f of the mean. Measured (hidden F_s = 0.5 N m on joints 1-2): the LS fit gives
    0.437 / 0.468 N m; the same columns evaluated on the plant's TRUE velocity and filtered give
    0.501 / 0.511 N m, so the filter-window fluctuation is the whole bias. A Gaussian-smoothed column
    E[f(q'_f + n)], n ~ N(0, sigma^2), does not remove it: F_s moves by 25 % between sigma = 0.015 and
    0.025 rad/s, the two joints want different sigma, and the fluctuation is not Gaussian (measured:
    excess kurtosis -0.8 at 0.4 rad/s, an oscillation; at 0.03 rad/s 11 % of the samples below
    0.005 rad/s against 7.6 % for a Gaussian of the same mean and std, sticking).

    Method (indirect inference, a fixed point on the estimator): theta_hat = the LS fit on the log. With
    theta_0 = theta_hat, for k = 0 .. ``iterations`` - 1: replay the log's controller and reference on the
    model augmented with theta_k (:func:`replay`: closed-chain plant with the model's parameters,
    encoder resolution of the log, no torque noise), refit the SAME selected effects on the simulated log
    (:func:`veloce_pin.diagnosis.engine.refit`: same nominal model, filter, split, weights) -> theta_sim,
    and set theta_{k+1} = theta_k + (theta_hat - theta_sim) for the velocity-nonlinear effects: the
    parameter whose simulated log gives the estimate the measured log gave. The other effects keep their
    LS values. Cost: one replay per iteration (~6 s for the 12.8 s low-speed log on 1 core).

    Returns the corrected result (:meth:`DiagnosisResult.with_parameters`, the JSON effect's
    ``correction`` says what changed) and a summary; the input result if nothing is to be corrected or
    the log cannot be replayed (the summary says why)."""
    sel = res.selection
    nl = [bool(getattr(c.effect, "velocity_nonlinear", False)) for c in sel.selected]
    if not any(nl):
        return res, {"applied": False, "reason": "no velocity-nonlinear effect selected"}
    if int(iterations) < 1:
        raise VelocePinError(f"simulation_bias_correction: iterations must be >= 1, got {iterations}")
    ctrl_p = model.base_params if controller_params is None else controller_params
    theta_hat = [np.array(t, dtype=float) for t in sel.theta]
    theta_k = [t.copy() for t in theta_hat]
    history = []
    t0 = time.perf_counter()
    for _ in range(int(iterations)):
        # augmented_params reads only the selection's parameters: no need to rebuild the residuals here
        aug = augmented_params(replace(res, selection=replace(sel, theta=theta_k)), model)
        rr, _sc, _notes, why = replay(log, aug.params, model.convention, ctrl_p, model.forearm)
        if rr is None:
            return res, {"applied": False, "reason": why}
        th_sim = refit(rr.log, model, sel.selected, sel.weights, res.heldout_fraction, res.window_s, res.degree,
                       res.rest_speed_rad_s)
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


# =============================================================================================
# Locate: where the residual lives (time segments, velocity, acceleration, position, reversals, rest)
# =============================================================================================
def segment_boundaries(log) -> np.ndarray:
    """Segment start times [s] of a point-to-point reference from the log's meta (empty if unknown)."""
    from veloce_pin.sim.trajectories import SCENARIOS, reference_waypoints

    meta = log.meta or {}
    tm = meta.get("trajectory") or {}
    T = tm.get("segment_duration_s")
    if T is None and meta.get("scenario") in SCENARIOS:
        T = SCENARIOS[meta["scenario"]]["segment_duration_s"]
    if T is None:
        return np.zeros(0)
    rest = float(tm.get("rest_s", 0.0))
    n_seg = int(tm.get("n_segments", len(reference_waypoints(default_params())) - 1))
    return rest + float(T) * np.arange(n_seg + 1)


def locate(res: DiagnosisResult, log=None) -> dict:
    """Per joint RMS of the nominal residual [N m] at rest (|q'| < 0.02 rad/s), within 20 ms of a
    velocity reversal (sign change of the filtered q' between two samples beyond +-0.02 rad/s),
    while moving, per velocity / acceleration / position tercile and per reference segment."""
    sig, r = res.signals, res.residual_before_Nm
    n = r.shape[1]
    out = {"rest_speed_rad_s": REST_SPEED_RAD_S, "joints": []}
    bounds = segment_boundaries(log) if log is not None else np.zeros(0)
    for j in range(n):
        v, a, q, rj = sig.dq_rad_s[:, j], sig.ddq_rad_s2[:, j], sig.q_rad[:, j], r[:, j]
        rest = np.abs(v) < REST_SPEED_RAD_S
        rev = _reversal_mask(sig.t_s, v)
        mov = ~rest & ~rev

        def rms(m):
            return float(np.sqrt(np.mean(rj[m] ** 2))) if np.any(m) else None

        def terc(x):
            e = np.quantile(x, [0, 1 / 3, 2 / 3, 1])
            return [rms((x >= e[k]) & (x <= e[k + 1])) for k in range(3)]

        item = {"joint": j + 1, "rms_all_Nm": rms(np.ones_like(rest)), "rms_at_rest_Nm": rms(rest),
                "rms_near_reversals_Nm": rms(rev), "rms_moving_Nm": rms(mov), "n_reversals": int(_reversals(v).size),
                "rms_by_velocity_tercile_Nm": terc(v), "rms_by_acceleration_tercile_Nm": terc(a),
                "rms_by_position_tercile_Nm": terc(q)}
        if bounds.size > 1:
            seg = []
            for k in range(bounds.size - 1):
                m = (sig.t_s >= bounds[k]) & (sig.t_s < bounds[k + 1])
                seg.append(rms(m))
            item["rms_by_segment_Nm"] = seg
        out["joints"].append(item)
    return out


def _reversals(v: np.ndarray) -> np.ndarray:
    """Indices where the filtered velocity changes sign between excursions beyond +-REST_SPEED."""
    s = np.where(v > REST_SPEED_RAD_S, 1, np.where(v < -REST_SPEED_RAD_S, -1, 0))
    nz = np.flatnonzero(s)
    if nz.size < 2:
        return np.zeros(0, int)
    ch = np.flatnonzero(s[nz[1:]] != s[nz[:-1]])
    return ((nz[ch] + nz[ch + 1]) // 2).astype(int)


def _reversal_mask(t, v, half_s: float = 0.02) -> np.ndarray:
    m = np.zeros(v.size, bool)
    for i in _reversals(v):
        m |= np.abs(t - t[i]) <= half_s
    return m


def locate_figure(res: DiagnosisResult, out_dir, log=None) -> Path:
    """``diagnosis_locate_veloce.png``: per joint, the nominal residual [N m] against time (segment
    boundaries as vertical lines, held-out part shaded), velocity, acceleration and position;
    velocity reversals (red) and rest samples (grey) marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from veloce_pin.diagnosis.report import _save

    sig, r = res.signals, res.residual_before_Nm
    n = r.shape[1]
    bounds = segment_boundaries(log) if log is not None else np.zeros(0)
    fig, axes = plt.subplots(n, 4, figsize=(15, 2.0 * n), squeeze=False)
    step = max(1, sig.n_samples // 3000)
    for j in range(n):
        v = sig.dq_rad_s[:, j]
        rest = np.abs(v) < REST_SPEED_RAD_S
        rev = _reversal_mask(sig.t_s, v)
        xs = ((sig.t_s, "t [s]"), (v, "q' [rad/s]"), (sig.ddq_rad_s2[:, j], "q'' [rad/s^2]"), (sig.q_rad[:, j], "q [rad]"))
        for k, (x, lab) in enumerate(xs):
            ax = axes[j, k]
            ax.plot(x[::step], r[::step, j], ".", ms=1.2, color="C0", label="residual")
            ax.plot(x[rest], r[rest, j], ".", ms=1.5, color="0.5", label=f"rest |q'| < {REST_SPEED_RAD_S} rad/s")
            ax.plot(x[rev], r[rev, j], ".", ms=1.5, color="C3", label="velocity reversal (+-20 ms)")
            if k == 0:
                for b in bounds:
                    ax.axvline(b, color="0.8", lw=0.5)
                ax.axvspan(sig.t_s[res.heldout_idx[0]], sig.t_s[res.heldout_idx[-1]], color="C1", alpha=0.08)
                ax.set_ylabel(f"joint {j + 1}\nr [N m]")
            if j == n - 1:
                ax.set_xlabel(lab)
            if j == 0 and k == 0:
                ax.legend(fontsize=6, loc="upper right", markerscale=4)
    fig.suptitle(f"Where the residual tau_cmd - Gamma^2/k lives ({res.model_name}); held-out part shaded, "
                 "segment boundaries grey", fontsize=9)
    fig.tight_layout()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    p = _save(fig, out / "diagnosis_locate_veloce.png")
    plt.close(fig)
    return p


def gap_figure(log, gap_before: dict, gap_after: dict, out_dir) -> Path | None:
    """``diagnosis_simulation_gap.png``: per joint, the tracking error q_ref - q [rad] of the measured
    log and of the replays on the nominal and on the augmented model, and the smoothed commanded
    torques [N m]."""
    if not (gap_before.get("available") and gap_after.get("available")) or log.q_ref_rad is None:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from veloce_pin.measurement.filtering import smooth
    from veloce_pin.diagnosis.report import _save

    t = log.t_s
    fig, axes = plt.subplots(4, 2, figsize=(13, 8), squeeze=False, sharex=True)
    for j in range(4):
        ax = axes[j, 0]
        ax.plot(t, 1e3 * (log.q_ref_rad[:, j] - log.q_rad[:, j]), lw=0.6, color="k", label="measured")
        ax.plot(t, 1e3 * (log.q_ref_rad[:, j] - gap_before["_q_model"][:, j]), lw=0.6, color="C0", label="nominal model")
        ax.plot(t, 1e3 * (log.q_ref_rad[:, j] - gap_after["_q_model"][:, j]), lw=0.6, color="C2", label="augmented model")
        ax.set_ylabel(f"joint {j + 1}\ne [mrad]")
        ax = axes[j, 1]
        ax.plot(t, smooth(t, log.tau_Nm[:, j], 0.05), lw=0.8, color="k")
        ax.plot(t, smooth(t, gap_before["_tau_model"][:, j], 0.05), lw=0.8, color="C0")
        ax.plot(t, smooth(t, gap_after["_tau_model"][:, j], 0.05), lw=0.8, color="C2")
        ax.set_ylabel("tau_cmd [N m]")
    axes[0, 0].legend(fontsize=7)
    axes[0, 0].set_title("tracking error q_ref - q (encoder counts of 0.31 mrad)", fontsize=9)
    axes[0, 1].set_title("commanded torque (smoothed, 50 ms)", fontsize=9)
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.suptitle(f"Simulation gap: RMSET measured {gap_before['measured_rmset_cm'] * 1e4:.1f} um, nominal model "
                 f"{gap_before['rmset_cm'] * 1e4:.1f} um, augmented {gap_after['rmset_cm'] * 1e4:.1f} um", fontsize=9)
    fig.tight_layout()
    p = _save(fig, Path(out_dir) / "diagnosis_simulation_gap.png")
    plt.close(fig)
    return p


# =============================================================================================
# An exciting trajectory (richer than the scenario path)
# =============================================================================================
#: Waypoint offsets from the home pose [m, m, m, rad] of :func:`exciting_trajectory` (ASSUMED).
EXCITING_OFFSETS = np.array([
    [0, 0, 0, 0], [0.1, 0, 0.12, 0.4], [-0.1, 0.08, -0.15, -0.4], [0, -0.1, 0.15, 0.3], [0.1, 0.1, -0.12, 0],
    [-0.1, -0.1, 0.1, -0.3], [0.08, -0.08, -0.15, 0.4], [-0.08, 0.1, 0.12, 0], [0, 0, -0.18, 0], [0.1, -0.1, 0.1, -0.4],
    [-0.1, 0, -0.1, 0.3], [0.0, 0.1, 0.15, 0], [0.1, 0.05, -0.15, -0.3], [0, 0, 0, 0]])


def exciting_trajectory(p: VeloceParams | None = None, segment_duration_s: float = 0.5, dt_s: float | None = None):
    """13 quintic segments through :data:`EXCITING_OFFSETS` around the home pose (6.5 s at 0.5 s per
    segment; condition numbers of J_m 2.6 - 4.0). The joints travel -0.7 ... +1.0 rad (std of cos q
    about 0.08, against 0.005 - 0.018 on the scenario path, where g cos(q_i) is nearly a constant
    and ``gravity_moment`` cannot be told from ``torque_offset``), q' RMS about 2.2 rad/s, q'' RMS
    about 16 rad/s^2. The waypoints go into ``meta`` so that a log of it can be replayed."""
    from veloce_pin.sim.trajectories import point_to_point

    p = default_params() if p is None else p
    W = K.home_pose(p) + EXCITING_OFFSETS
    traj = point_to_point(W, segment_duration_s, p.control.period_s if dt_s is None else dt_s)
    traj.meta.update({"waypoints": W.tolist(), "path": "exciting: 13 quintic segments, +-0.1 m, +-0.18 m in z, "
                                                       "+-0.4 rad (ASSUMED, veloce_model.EXCITING_OFFSETS)"})
    return traj


#: Joint-speed levels [rad/s] of :func:`low_speed_trajectory`, in the order run (ASSUMED): each is held in
#: both directions; the order puts levels below, at and above the Stribeck velocities of interest
#: (0.02 - 0.4 rad/s, :data:`~veloce_pin.diagnosis.effects.STRIBECK_VS_GRID_RAD_S`) in the fit part AND
#: a low level in the last 30 % of the log (the engine's held-out part).
LOW_SPEED_LEVELS_RAD_S = (0.1, 0.4, 0.03, 0.2, 0.06)
#: Joint displacement [rad] per hold (hold time = this / level, clipped to LOW_SPEED_HOLD_S) (ASSUMED).
LOW_SPEED_TRAVEL_RAD = 0.1
LOW_SPEED_HOLD_S = (0.4, 1.5)
#: Duration [s] of every velocity transition (quintic smoothstep in VELOCITY: continuous acceleration) (ASSUMED).
LOW_SPEED_RAMP_S = 0.2
#: Direction of each joint's schedule (joints 3, 4 mirrored so the plate does not only translate in z) (ASSUMED).
LOW_SPEED_JOINT_SIGNS = (1.0, 1.0, -1.0, -1.0)


def _velocity_ramp(x):
    """Smoothstep s(x) = 10 x^3 - 15 x^4 + 6 x^5 on x in [0, 1], its integral and its derivative."""
    return (10 * x ** 3 - 15 * x ** 4 + 6 * x ** 5, 2.5 * x ** 4 - 3 * x ** 5 + x ** 6, 30 * x ** 2 - 60 * x ** 3 + 30 * x ** 4)


def low_speed_trajectory(p: VeloceParams | None = None, levels_rad_s: Sequence[float] = LOW_SPEED_LEVELS_RAD_S,
                         dt_s: float | None = None):
    """Slow constant-velocity joint sweeps for friction at low speed (Stribeck), rest to rest.

    Why: the scenario path is rest-to-rest quintics, so the joints cross 0.02 - 0.3 rad/s only while
    accelerating out of or decelerating into rest, and the Stribeck curve is barely sampled in steady
    motion (issue 5: on scenario 1 F_s of joint 1 came out 19 % low). Stribeck friction is identified on
    slow steady motions; this is such a motion.

    Every joint runs the same schedule (signs :data:`LOW_SPEED_JOINT_SIGNS`): for each level v of
    ``levels_rad_s`` [rad/s]: ramp 0 -> +v, hold, ramp +v -> -v (through zero in
    :data:`LOW_SPEED_RAMP_S`), hold, ramp -v -> 0, with holds of LOW_SPEED_TRAVEL_RAD / v clipped to
    LOW_SPEED_HOLD_S [s]; the two holds cancel, so each level returns to the home joint angles. The
    ramps are smoothsteps in velocity (acceleration continuous, zero at their ends; peak
    1.875 dv / T_ramp = 7.5 rad/s^2 for 0.4 -> -0.4 rad/s). The joint motion is defined exactly (analytic
    q, q', q'') and mapped to X, X', X'' by :func:`veloce_pin.robot.kinematics.cartesian_motion`; starts and
    ends at rest at the home pose; sampled at the control period unless ``dt_s`` [s] is given.
    Default: 12.8 s, 0 <= +-(q - q_home) <= 0.23 rad, condition number of J_m <= 2.8.
    """
    from veloce_pin.sim.trajectories import Trajectory

    p = default_params() if p is None else p
    dt = p.control.period_s if dt_s is None else float(dt_s)
    segs = []  # (duration [s], v_start, v_end) of one joint's unit-sign schedule
    for v in levels_rad_s:
        v = float(v)
        if not v > 0:
            raise VelocePinError(f"low_speed_trajectory: speed levels must be > 0 rad/s, got {v}")
        h = float(np.clip(LOW_SPEED_TRAVEL_RAD / v, *LOW_SPEED_HOLD_S))
        segs += [(LOW_SPEED_RAMP_S, 0.0, v), (h, v, v), (LOW_SPEED_RAMP_S, v, -v), (h, -v, -v), (LOW_SPEED_RAMP_S, -v, 0.0)]
    total = sum(s[0] for s in segs)
    n = int(round(total / dt)) + 1
    t = np.arange(n) * dt
    pos, vel, acc = np.zeros(n), np.zeros(n), np.zeros(n)
    t0, q0 = 0.0, 0.0
    for T, va, vb in segs:
        m = (t >= t0 - 1e-12) & (t <= t0 + T + 1e-12)
        x = np.clip((t[m] - t0) / T, 0.0, 1.0)
        sv, si, sd = _velocity_ramp(x)
        vel[m] = va + (vb - va) * sv
        pos[m] = q0 + va * T * x + (vb - va) * T * si
        acc[m] = (vb - va) * sd / T
        q0 += va * T + (vb - va) * T * 0.5  # integral of the smoothstep over [0, 1] = 1/2
        t0 += T
    sg = np.asarray(LOW_SPEED_JOINT_SIGNS)
    X_home = K.home_pose(p)
    q_home = K.inverse_kinematics(p, X_home)
    q = q_home + pos[:, None] * sg
    X, Xd, Xdd = K.cartesian_motion(p, q, vel[:, None] * sg, acc[:, None] * sg, X_home)
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(Xd)) and np.all(np.isfinite(Xdd))):
        raise VelocePinError("low_speed_trajectory: the joint schedule leaves the workspace (non-finite X)")
    return Trajectory(t, X, Xd, Xdd, meta={
        "dt_s": dt, "levels_rad_s": [float(v) for v in levels_rad_s], "joint_signs": sg.tolist(),
        "path": "low speed: constant-velocity joint sweeps in both directions at "
                f"{', '.join(f'{v:g}' for v in levels_rad_s)} rad/s (ASSUMED, veloce_model.low_speed_trajectory)"})


# =============================================================================================
# The whole workflow
# =============================================================================================
@dataclass
class VeloceDiagnosis:
    """Result of :func:`run_diagnosis`: the engine result, the augmented model, the simulation gaps."""

    result: DiagnosisResult
    model: VeloceModel
    augmentation: Augmentation
    simulation_gap_before: dict | None
    simulation_gap_after: dict | None
    locate: dict
    log: object = None
    elapsed_s: float = 0.0
    bias_correction: dict | None = None  # summary of :func:`simulation_bias_correction`

    @property
    def augmented_params(self) -> VeloceParams:
        return self.augmentation.params

    def effects(self) -> list[dict]:
        return self.to_json()["effects"]

    def to_json(self) -> dict:
        """The issue-5 schema: ``effects`` (in the order added: name, joints, parameters, stderr,
        heldout_rms_before_Nm, heldout_rms_after_Nm, ...), ``residual_rms_before_Nm`` /
        ``residual_rms_after_Nm`` (held-out, per joint), ``simulation_gap_before`` / ``_after``,
        ``verdict``, plus ``augmented_parameters``, ``locate``."""
        j = self.result.to_json()

        def clean(g):
            return None if g is None else {k: v for k, v in g.items() if not k.startswith("_")}

        j["simulation_gap_before"] = clean(self.simulation_gap_before)
        j["simulation_gap_after"] = clean(self.simulation_gap_after)
        j["augmented_parameters"] = {"changes": self.augmentation.changes, "notes": self.augmentation.notes}
        j["locate"] = self.locate
        j["bias_correction"] = self.bias_correction
        j["verdict"] = self.verdict()
        j["elapsed_s"] = self.elapsed_s
        return j

    def verdict(self) -> str:
        v = self.result.verdict()
        gb, ga = self.simulation_gap_before, self.simulation_gap_after
        if gb and ga and gb.get("available") and ga.get("available"):
            b = float(np.sqrt(np.mean(np.square(gb["torque_rms_gap_Nm"]))))
            a = float(np.sqrt(np.mean(np.square(ga["torque_rms_gap_Nm"]))))
            v += (f" Simulation gap (replay of the controller on the model vs the log): commanded-torque RMS gap "
                  f"{b:.3g} -> {a:.3g} N m, RMSET model - measured {1e4 * gb['rmset_gap_cm']:+.2f} -> "
                  f"{1e4 * ga['rmset_gap_cm']:+.2f} um.")
        return v

    def write_outputs(self, out_dir) -> list[Path]:
        """diagnosis.json (this schema), diagnosis.txt, augmented_model.yaml (engine report),
        augmented_params.yaml (a parameter file every command loads), the figures."""
        from veloce_pin.measurement.logs import _atomic_write_text
        from veloce_pin.diagnosis.report import write_outputs

        out = Path(out_dir)
        paths = write_outputs(self.result, out)
        _atomic_write_text(out / "diagnosis.json", json.dumps(self.to_json(), indent=2) + "\n")
        pp = out / "augmented_params.yaml"
        self.augmented_params.save(pp)
        paths.append(pp)
        paths.append(locate_figure(self.result, out, self.log))
        if self.simulation_gap_before is not None and self.simulation_gap_after is not None:
            g = gap_figure(self.log, self.simulation_gap_before, self.simulation_gap_after, out)
            if g is not None:
                paths.append(g)
        return paths


def run_diagnosis(log, model: VeloceModel | str | os.PathLike | None = "consistent", *, simulate: bool = True,
                  include=None, heldout_fraction: float = 0.3, window_s: float = 0.05, degree: int = 3,
                  criteria: SelectionCriteria | None = None, controller_params: VeloceParams | None = None,
                  rest_speed_rad_s: float | None = None, bias_correction: bool = True) -> VeloceDiagnosis:
    """Compare, locate, name, add, show the gap shrink (issue 5) on a VELOCE log.

    ``model``: a :class:`VeloceModel` or a spec for :func:`load_nominal_model`. The scenario payload
    of the log is added (:meth:`VeloceModel.for_log`). ``include``: effect names to offer (None: the
    default library; ``forearm_inertia`` only when named). ``rest_speed_rad_s`` [rad/s]: mask rest
    samples out of fit and score (module doc; default None = off). ``simulate``: replay the controller on the
    nominal and on the augmented model (:func:`simulation_gap`, ~1-3 s per replay). ``bias_correction``:
    correct Coulomb / Stribeck parameters by simulation (:func:`simulation_bias_correction`; needs a
    replayable log, otherwise skipped and said in the JSON ``bias_correction``).
    """
    t0 = time.perf_counter()
    if log.n_joints != 4:
        raise ModelError(f"the VELOCE model has 4 joints, the log has {log.n_joints}")
    nominal = model if isinstance(model, VeloceModel) else load_nominal_model(model)
    m = nominal.for_log(log)
    effects = veloce_joint_effects(m.eps_rad_s, include=include)
    res = diagnose(log, _Restricted(m, include), joint_effects=effects, heldout_fraction=heldout_fraction,
                   window_s=window_s, degree=degree, criteria=criteria, rest_speed_rad_s=rest_speed_rad_s)
    bias = {"applied": False, "reason": "off (bias_correction=False)"}
    if bias_correction:
        res, bias = simulation_bias_correction(res, m, log, controller_params)
    aug = augmented_params(res, m)
    gb = ga = None
    if simulate:
        ctrl_p = nominal.base_params if controller_params is None else controller_params
        gb = simulation_gap(log, nominal.base_params, m.convention, ctrl_p, window_s, m.forearm)
        if gb.get("available"):
            ga = simulation_gap(log, aug.params, m.convention, ctrl_p, window_s, m.forearm) if res.selection.selected else dict(gb)
        else:
            ga = dict(gb)
    out = VeloceDiagnosis(res, m, aug, gb, ga, locate(res, log), log, bias_correction=bias)
    out.elapsed_s = time.perf_counter() - t0
    return out


class _Restricted:
    """The model with its model effects restricted to ``include`` (None: all)."""

    def __init__(self, m: VeloceModel, include):
        self._m, self._inc = m, include
        self.name, self.joint_names = m.name, m.joint_names

    def nominal_torque(self, sig):
        return self._m.nominal_torque(sig)

    def model_effects(self):
        effs = self._m.model_effects()
        if self._inc is None:
            return effs
        return [e for e in effs + self._m.optional_effects() if e.name in set(self._inc)]


# =============================================================================================
# The case of `veloce-pin reproduce`
# =============================================================================================
def diagnosis_case_for_report(out_dir, scenario: int | str = "exciting", torque_std_Nm: float = 0.03, seed: int = 11) -> dict:
    """The standard PDFF model (Gamma of eq. (7) + actuator + the default plant's uniform-rod forearm inertia,
    NO friction: f_c = f_v = d = 0) against the
    friction-bearing default plant (Table I friction), run with the standard PDFF controller on
    ``scenario`` (1, 2, or ``"exciting"`` = :func:`exciting_trajectory`, default), torque noise
    ``torque_std_Nm`` [N m], encoder quantisation on.

    Why the exciting trajectory by default: on the scenario path cos(q_i) is nearly constant, so
    a torque offset and a gravity-moment error have the same column; measured on scenario 1 the
    diagnosis named Coulomb friction on all joints but the offsets of joints 2-4 as gravity_moment.

    Writes the log, the frictionless parameter file, the diagnosis outputs and figures into
    ``out_dir``; returns the numbers, the figure paths and a markdown snippet (key ``markdown``).
    """
    from veloce_pin.sim.experiment import run
    from veloce_pin.measurement.logs import write_log
    from veloce_pin.sim.plant import plant_config

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    p0 = default_params()
    p_std = p0.with_overrides({"friction": {"coulomb_Nm": [0.0] * 4, "viscous_Nms_rad": [0.0] * 4, "offset_Nm": [0.0] * 4}},
                              origin="standard PDFF model (no friction)")
    p_std.save(out / "standard_model_params.yaml")
    cfg = plant_config({"noise": {"torque_std": float(torque_std_Nm), "seed": int(seed)}},
                       source="default plant (Table I friction) + torque noise")
    if scenario == "exciting":
        rr = run("pdff", trajectory=exciting_trajectory(p0), plant=cfg, model_params=p_std)
    else:
        rr = run("pdff", scenario=int(scenario), plant=cfg, model_params=p_std)
    write_log(out / "friction_plant_log.csv", rr.log)
    d = run_diagnosis(rr.log, VeloceModel(p_std, "consistent", "standard PDFF model (no friction)"))
    paths = [str(x) for x in d.write_outputs(out)]
    j = d.to_json()
    truth = {"coulomb_friction": p0.friction.coulomb_Nm, "torque_offset": p0.friction.offset_Nm,
             "viscous_friction": p0.friction.viscous_Nms_rad}  # B stays in the standard model (Gamma^1 of eq. (9))
    rows = []
    for e in j["effects"]:
        tv = truth.get(e["name"])
        for pn, val in e["parameters"].items():
            js = ", ".join(map(str, e["joints"]))
            t_txt = f"{tv[e['joints'][0] - 1]:.4g}" if tv is not None and len(e["joints"]) == 1 else "(none in the plant)"
            ls = f" (least squares {e['correction']['least_squares'][pn]:.4g})" if e.get("correction") else ""
            rows.append(f"| {e['name']} | {js} | {pn} = {val:.4g} +- {e['stderr'][pn]:.2g} {e['units'][pn]}{ls} | {t_txt} |")
    gb, ga = j["simulation_gap_before"], j["simulation_gap_after"]
    b, a = j["residual_rms_before_Nm"], j["residual_rms_after_Nm"]
    where = "the exciting trajectory" if scenario == "exciting" else f"scenario {scenario}"
    md = [f"### Diagnosis: standard PDFF model vs the friction-bearing plant ({where})", "",
          f"Log: PDFF on the default plant (Table I friction, encoder quantisation, torque noise {torque_std_Nm} N m); "
          "nominal model = Gamma of eq. (7) + rotor inertia and damping + the rods' rotational inertia (uniform rods, as the "
          "plant), no friction; Coulomb friction bias-corrected by simulation (`simulation_bias_correction`).", "",
          "| effect | joint | fitted | truth (Table I) |", "|---|---|---|---|", *rows, "",
          "| joint | held-out residual RMS before [N m] | after [N m] |", "|---|---|---|",
          *[f"| {k + 1} | {b[k]:.3f} | {a[k]:.3f} |" for k in range(4)], ""]
    if gb and gb.get("available"):
        md += [f"Simulation gap (replay of PDFF on the model vs the log): commanded-torque RMS gap per joint "
               f"{', '.join(f'{x:.3f}' for x in gb['torque_rms_gap_Nm'])} N m before, "
               f"{', '.join(f'{x:.3f}' for x in ga['torque_rms_gap_Nm'])} N m after; RMSET measured "
               f"{1e4 * gb['measured_rmset_cm']:.2f} um, nominal model {1e4 * gb['rmset_cm']:.2f} um, augmented "
               f"{1e4 * ga['rmset_cm']:.2f} um.", ""]
    md += [f"Verdict: {j['verdict']}", ""]
    figs = [x for x in paths if x.endswith(".png")]
    md += [f"![{Path(f).stem}]({Path(f).name})" for f in figs]
    return {"effects": j["effects"], "residual_rms_before_Nm": b, "residual_rms_after_Nm": a,
            "simulation_gap_before": gb, "simulation_gap_after": ga, "verdict": j["verdict"], "figures": figs,
            "files": paths, "markdown": "\n".join(md)}


__all__ = ["COULOMB_EPS_RAD_S", "RIPPLE_PERIOD_GRID_RAD", "VeloceModel", "load_nominal_model", "veloce_joint_effects",
           "augmented_params", "Augmentation", "model_plant_config", "simulation_gap", "locate", "locate_figure",
           "gap_figure", "run_diagnosis", "low_speed_trajectory", "exciting_trajectory", "VeloceDiagnosis", "diagnosis_case_for_report", "OPTIONAL_EFFECTS"]
