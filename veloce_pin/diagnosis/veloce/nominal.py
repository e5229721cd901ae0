"""The VELOCE nominal model of the diagnosis engine and its effect library.

Nominal torque (what the drive must be commanded to produce the measured motion)::

    tau_nom = Gamma^2(q, q', q'') / k,   Gamma^2 = Gamma^1 of eq. (9) + F(q') of eq. (10) + ripple(q)   (11)

evaluated on the engine's filtered signals (:func:`veloce_pin.diagnosis.engine.prepare_signals`:
local cubic fits of the measured q on the time stamps, window 50 ms by default): Gamma^1 =
:func:`veloce_pin.dynamics.models.gamma1` at X = FK(q) (:func:`veloce_pin.robot.kinematics.cartesian_motion`),
F and ripple = THE law of :mod:`veloce_pin.dynamics.friction` (:func:`~veloce_pin.dynamics.friction.friction_torque`,
:func:`~veloce_pin.dynamics.friction.ripple_torque`), k = ``model_terms.torque_gain``.

One documented deviation from eq. (10): on MEASURED velocities the Coulomb sign(q') is evaluated as
tanh(q' / 0.02 rad/s) (:data:`COULOMB_EPS_RAD_S`, the library's ``coulomb_friction`` width, or the
parameter file's ``coulomb_smoothing_rad_s`` if larger). Below ~0.02 rad/s the sign of a filtered
encoder velocity is decided by quantisation noise, and the plant's friction is itself regularised
(tanh(v / 0.01 rad/s)); with the exact sign the diagnosis of a log from the DEFAULT plant names a
spurious negative Stribeck term; with the tanh it names nothing.

Effect library (:func:`veloce_joint_effects` + :meth:`VeloceModel.model_effects`), each a regressor
of the COMMANDED torque with its physical meaning and units:

* ``coulomb_friction`` F_c [N m], ``viscous_friction`` F_v [N m s/rad] (column q': viscous friction
  or rotor damping B, the log cannot tell them apart; reported as their sum),
  ``torque_offset`` tau_0 [N m], ``stribeck_friction`` F_s [N m] (v_s [rad/s] from a grid),
  ``actuator_inertia`` I_a [kg m^2] (column q''), ``torque_gain`` g [-] (tau_cmd = (1 + g) tau_nom,
  i.e. the drive gain k_new = k / (1 + g)) -- the generic ones of :mod:`veloce_pin.diagnosis.effects`;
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
  wins a greedy step against any single-joint candidate, so with a wrong rear-arm mass and only the
  per-joint variant offered the engine would name a (negative) payload first and then spurious
  per-joint terms. Changing ``inertia.rear_arm_mass_kg`` changes m_a r_a only: the rear arm's inertia
  about its axis is its own parameter (``rear_arm_inertia_kgm2``, published) in both the model and the URDF.
* ``forearm_inertia`` c [-] (OPT-IN: offered only when named in ``include``, :data:`OPTIONAL_EFFECTS`):
  an error of the forearm rods' rotational inertia (:meth:`VeloceModel.optional_effects`).

Forearm rods of the nominal model (``VeloceModel(forearm=...)``, default
:data:`veloce_pin.sim.plant.DEFAULT_FOREARM` = ``"uniform-rod"``, the default plant's rods): Gamma^2 of eq. (11)
neglects the rods' rotational inertia (assumption 2: point masses at the rod ends); the default nominal adds
it in closed form, the rod term of Gamma^3 (:func:`veloce_pin.dynamics.rods.rod_inertia_torque`, equal to
the difference of the full closed-chain inverse dynamics with uniform and with point-mass rods) at the
measured motion (:meth:`VeloceModel.forearm_column`), so that "consistent" is the default plant's truth and
a default-plant log has nothing to find. The point-mass rods carry more
transverse inertia about their centre (m L^2 / 4 against the uniform rods' m L^2 / 12): against a
uniform-rod plant that nominal lets the opt-in ``forearm_inertia`` be named and biases a hidden actuator
inertia low; ``forearm="point-mass"`` keeps that model.
"""

from __future__ import annotations

import os
import time
from typing import Sequence

import numpy as np

from veloce_pin.diagnosis.effects import (
    COULOMB_EPS_RAD_S,
    STRIBECK_VS_GRID_RAD_S,
    VELOCE_RIPPLE_PERIODS_PER_REV,
    ActuatorInertia,
    BlockEffect,
    ColumnEffect,
    CoulombFriction,
    Effect,
    PositionRipple,
    Signals,
    StribeckFriction,
    TorqueGain,
    TorqueOffset,
    ViscousFriction,
    ripple_period_grid_rad,
)
from veloce_pin.dynamics import friction as law
from veloce_pin.dynamics import models
from veloce_pin.dynamics.rods import rod_inertia_torque
from veloce_pin.exceptions import ArgumentError, ModelError
from veloce_pin.params import VeloceParams, default_params, load_params
from veloce_pin.robot import kinematics as K
from veloce_pin.sim.plant import DEFAULT_FOREARM, FOREARMS
from veloce_pin.sim.trajectories import SCENARIOS, scenario_params

__all__ = ["COULOMB_EPS_RAD_S", "RIPPLE_PERIOD_GRID_RAD", "OPTIONAL_EFFECTS", "JOINT_NAMES", "VeloceModel",
           "PerLogModel", "load_nominal_model", "veloce_joint_effects"]

#: Ripple periods [rad] tried: 2 pi / N (N = cogging periods per turn of a direct-drive motor).
RIPPLE_PERIOD_GRID_RAD = ripple_period_grid_rad(VELOCE_RIPPLE_PERIODS_PER_REV)
JOINT_NAMES = ("I", "II", "III", "IV")
MODEL_SPECS = ("consistent", "as-published")
#: Opt-in model effects (offered only when named in ``include``), see :meth:`VeloceModel.optional_effects`.
OPTIONAL_EFFECTS = ("forearm_inertia",)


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
            raise ArgumentError(f"unknown effect name(s) {sorted(unknown)}; known: {sorted(known)}")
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

    def for_logs(self, logs) -> "VeloceModel | PerLogModel":
        """The model of several logs diagnosed together (:func:`veloce_pin.diagnosis.engine.diagnose` with a list:
        each log a segment): :meth:`for_log` of the first log if every log has the same scenario payload (one
        model serves all samples), otherwise a :class:`PerLogModel` evaluating each log's samples with the model
        of that log. ``logs`` as the engine splits them (a log of several segments counts as its segments)."""
        from veloce_pin.diagnosis.engine import as_logs

        logs = as_logs(logs)
        if not logs:
            raise ArgumentError("no log to diagnose")
        keys = [self._payload_key(lg) for lg in logs]
        if len(set(keys)) == 1:
            return self.for_log(logs[0])
        return PerLogModel([self.for_log(lg) for lg in logs], [len(lg.t_s) for lg in logs])

    @staticmethod
    def _payload_key(log):
        sc = (log.meta or {}).get("scenario")
        return sc if sc in SCENARIOS and SCENARIOS[sc]["payload_kg"] else None

    def for_log(self, log) -> "VeloceModel":
        """The model with the payload of the log's scenario (``log.meta['scenario']``) added: a
        scenario's payload is known to the model (Sec. V-D). Other logs: the model itself."""
        sc = (log.meta or {}).get("scenario")
        if sc in SCENARIOS and SCENARIOS[sc]["payload_kg"]:
            return VeloceModel(scenario_params(self.base_params, sc), self.convention,
                               self._name0 + f" + scenario {sc} payload", self.eps_rad_s, base_params=self.base_params,
                               forearm=self.forearm)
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
        f, mt = p.friction, p.model_terms
        F = law.friction_torque(qd, f.coulomb_Nm, f.viscous_Nms_rad, f.offset_Nm, f.stribeck_extra_Nm,
                                f.stribeck_velocity_rad_s, self.eps_rad_s)
        k = mt.torque_gain
        tau = (H + F + law.ripple_torque(q, mt.ripple_amplitude_Nm, mt.ripple_period_rad)) / k
        p1 = p.with_overrides({"inertia": {"payload_kg": p.inertia.payload_kg + 1.0}}, origin="+1 kg payload (column)")
        dpay = (models.gamma_cartesian(p1, X, Xd, Xdd) - models.gamma_cartesian(p, X, Xd, Xdd)) / k
        self._key, self._cache = (sig.q_rad, sig.dq_rad_s), (tau, dpay, X, Xd, Xdd)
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
        payload = BlockEffect("payload_mass",
                              "unknown point mass on the tool (payload), torque J_m^-T [X'' + g e_z, 0] m", ("m",),
                              ("kg",), lambda sig: self._evaluate(sig)[1][:, :, None], nonnegative=())
        grav = ColumnEffect("gravity_moment", "error of the rear-arm gravity first moment m_a r_a of eq. (4), "
                            "torque delta(m_a r_a) g cos(q)", ("delta_ma_ra",), ("kg m",),
                            lambda sig, j: (g * np.cos(sig.q_rad[:, j]) / k[j])[:, None], hyper={})
        grav_all = BlockEffect("gravity_moment",
                               "the same error of the gravity first moment m_a r_a of eq. (4) on all four "
                               "(identical) rear arms, e.g. a wrong rear-arm mass: torque delta(m_a r_a) g cos(q_i)",
                               ("delta_ma_ra",), ("kg m",),
                               lambda sig: (g * np.cos(sig.q_rad) / k)[:, :, None], hyper={"arms": 4})
        return [payload, grav_all, grav]

    def forearm_column(self, sig: Signals) -> np.ndarray:
        """(N, 4) column of ``forearm_inertia`` [N m per unit c]: tau_uniform - tau_point-mass of the FULL
        closed-chain inverse dynamics (no armature) at the filtered measured motion (X, X', X'' =
        FK of (q, q', q'') of the model), divided by the drive gain k, in closed form: the rod term tau_rod of
        Gamma^3 (:func:`veloce_pin.dynamics.rods.rod_inertia_torque`, the Lagrange torque of
        Delta T = -(m / 12) sum_rods |u'|^2, equal to that difference to rounding) on every sample.

        Rigid-body dynamics are linear in the inertia parameters and the two rod models differ only in
        the rods' transverse inertia about their centre (m L^2 / 12 vs m L^2 / 4,
        :func:`veloce_pin.robot.urdf.rod_inertia_diag_kgm2`; same mass and centre), so this column times c is
        exactly the torque of a transverse rod inertia I = I_pm + c (I_uniform - I_pm): c = 0 is
        assumption 2 of the paper (model (7)), c = 1 uniform rods."""
        if self._fkey is not None and self._fkey[0] is sig.q_rad and self._fkey[1] is sig.dq_rad_s:
            return self._fcol
        t0 = time.perf_counter()
        _, _, X, Xd, Xdd = self._evaluate(sig)
        p = self.params
        col = rod_inertia_torque(p, X, Xd, Xdd, "uniform-rod") / p.model_terms.torque_gain
        self._fkey, self._fcol = (sig.q_rad, sig.dq_rad_s), col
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
        fore = BlockEffect("forearm_inertia",
                           f"error of the forearm rods' rotational inertia (nominal: {rods}): torque of "
                           "c (I_uniform - I_point-mass) of the rods' transverse inertia, c = -1 point masses / "
                           "+1 uniform rods relative to a uniform / point-mass nominal", ("c",), ("1",),
                           lambda sig: self.forearm_column(sig)[:, :, None])
        return [fore]

    def joint_effects(self, include=None) -> list[Effect]:
        return veloce_joint_effects(self.eps_rad_s, include=include)

    def describe(self) -> str:
        return self.name


class PerLogModel:
    """The VELOCE nominal model of several logs with different scenario payloads, diagnosed together.

    ``models``: one :class:`VeloceModel` per log (:meth:`VeloceModel.for_log`, the log's payload added);
    ``n_samples``: the logs' sample counts, in the order the engine concatenates them (each log a segment, filtered
    on its own and not trimmed: :class:`veloce_pin.diagnosis.engine.Segments`). :meth:`nominal_torque` evaluates
    each segment's samples with its log's model. The model effects are those of the first model: their columns do
    not depend on the payload (the payload column is the difference of Gamma for payloads 1 kg apart, exact since
    Gamma is linear in the payload mass; the gravity-moment and forearm columns do not contain it)."""

    def __init__(self, models: Sequence[VeloceModel], n_samples: Sequence[int]):
        if len(models) != len(n_samples) or not models:
            raise ArgumentError("PerLogModel: one model per log is needed")
        m0 = models[0]
        for m in models[1:]:
            if (m.convention, m.forearm, m.eps_rad_s) != (m0.convention, m0.forearm, m0.eps_rad_s):
                raise ModelError("PerLogModel: the logs' models differ in more than the scenario payload")
        self.models, self.n_samples = list(models), [int(n) for n in n_samples]
        self.base_params, self.params, self.convention = m0.base_params, m0.params, m0.convention
        self.forearm, self.eps_rad_s, self.joint_names = m0.forearm, m0.eps_rad_s, list(m0.joint_names)
        self.name = "; ".join(f"log {k + 1}: {m.name}" for k, m in enumerate(self.models))
        self._key = self._tau = None

    def for_logs(self, logs):
        """The same per-log construction for other logs (e.g. replays of these logs)."""
        return VeloceModel(self.base_params, self.convention, eps_rad_s=self.eps_rad_s,
                           forearm=self.forearm).for_logs(logs)

    def nominal_torque(self, sig: Signals) -> np.ndarray:
        """(N, 4) commanded torque [N m]: each log's samples by its model (:meth:`VeloceModel.nominal_torque`)."""
        if self._key is not None and self._key[0] is sig.q_rad and self._key[1] is sig.dq_rad_s:
            return self._tau
        if sig.n_samples != sum(self.n_samples):
            raise ModelError(f"PerLogModel: the signals have {sig.n_samples} samples, the logs "
                             f"{' + '.join(map(str, self.n_samples))}")
        out, a = [], 0
        for m, n in zip(self.models, self.n_samples):
            out.append(m.nominal_torque(_rows(sig, a, a + n)))
            a += n
        self._key, self._tau = (sig.q_rad, sig.dq_rad_s), np.concatenate(out)
        return self._tau

    def model_effects(self) -> list[Effect]:
        return self.models[0].model_effects()

    def optional_effects(self) -> list[Effect]:
        return self.models[0].optional_effects()

    def joint_effects(self, include=None) -> list[Effect]:
        return veloce_joint_effects(self.eps_rad_s, include=include)

    def describe(self) -> str:
        return self.name


def _rows(sig: Signals, a: int, b: int) -> Signals:
    """Samples a:b of ``sig`` (every per-sample array sliced)."""
    from dataclasses import fields, replace

    n = sig.n_samples
    upd = {f.name: getattr(sig, f.name)[a:b] for f in fields(sig)
           if isinstance(getattr(sig, f.name), np.ndarray) and getattr(sig, f.name).shape[:1] == (n,)}
    return replace(sig, **upd)


def load_nominal_model(spec: str | os.PathLike | VeloceParams | None = "consistent",
                       forearm: str | None = None) -> VeloceModel:
    """``"consistent"`` (the toolkit's default parameters = the default plant's truth, J = rotor inertia),
    ``"as-published"`` (same parameters, J = 0.0126 kg m^2 of Sec. V-A) or a parameter file path
    (consistent convention) / :class:`VeloceParams`; ``forearm``: the rods (:class:`VeloceModel`,
    default the default plant's uniform rods)."""
    if spec is None or spec == "consistent":
        return VeloceModel(default_params(), "consistent", "VELOCE default parameters, consistent convention",
                           forearm=forearm)
    if spec == "as-published":
        return VeloceModel(default_params(), "as-published",
                           "VELOCE default parameters, as-published convention (J = 0.0126)", forearm=forearm)
    if isinstance(spec, VeloceParams):
        return VeloceModel(spec, "consistent", forearm=forearm)
    if not os.path.isfile(os.fspath(spec)):
        raise ModelError(f"--model: '{spec}' is neither 'consistent', 'as-published' nor an existing parameter file")
    return VeloceModel(load_params(spec), "consistent", f"VELOCE parameters from {spec}, consistent convention",
                       forearm=forearm)

