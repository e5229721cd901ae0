"""The generic effect library: candidate physical effects a nominal model may miss.

An effect is linear in its parameters theta: its torque contribution is ``A(signals) @ theta``.

* A **per-joint** effect (``per_joint = True``) acts on one joint j at a time; ``columns(sig, j)``
  returns the (N, k) regressor of joint j's torque [N m per unit of parameter]. The engine tries it
  on every joint separately and reports the joints where it is selected.
* A **block** effect (``per_joint = False``) acts on all joints jointly; ``block(sig)`` returns
  (N, n, k) (rigid-body parameters, a payload, ...).

Every effect carries ``name``, ``meaning`` (the physical words for the report), ``param_names``
and ``param_units``, and ``flags(values, stderr)`` returns the non-physical findings (a negative
viscous coefficient, ...). Effects with hyper-parameters chosen from a grid (Stribeck velocity,
ripple period) are generated as one effect object per grid value, sharing the same ``name``; the
engine treats them as mutually exclusive variants and reports the value picked in ``hyper``.

Model-specific effects (the VELOCE ``payload_mass`` or ``gravity_moment``) are built with
:class:`ColumnEffect` / :class:`BlockEffect` from any function of the signals; the engine does not
know where the columns come from.

The friction and ripple columns are those of the one law, :mod:`veloce_pin.dynamics.friction`
(``coulomb_sign``, ``stribeck_shape``, ``ripple_columns``), with the diagnosis' Coulomb smoothing
:data:`COULOMB_EPS_RAD_S`. :class:`Signals` is :class:`veloce_pin.measurement.signals.Signals`
(re-exported here for effect plug-ins).

Sign convention: all torques are joint torques [N m] on the side of the measured torque, so a
friction effect of coefficient F_c > 0 adds F_c * sign(dq) to the torque the motor must deliver.
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from veloce_pin.arguments import non_negative, positive
from veloce_pin.dynamics import friction
from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.measurement.signals import Signals

#: Width eps [rad/s] of tanh(q' / eps) replacing sign(q') in the Coulomb and Stribeck columns, the one
#: source for every diagnosis (generic and VELOCE). ASSUMPTION (not from the paper): about the noise
#: level of a filtered encoder velocity; tanh(q'/eps) = sign(q') within 0.5 % for |q'| > 3 eps. The
#: columns are evaluated on MEASURED (filtered) velocities, whose sign is unreliable near a reversal
#: (a filtered velocity crosses zero smoothly), so the exact sign of the models is not used here.
COULOMB_EPS_RAD_S = 0.02

#: Smallest torque gain 1 + g [-] the physically consistent refit allows (:class:`TorqueGain`). ASSUMPTION: 1 + g
#: must be > 0 (a drive delivering torque against its command is non-physical); below 0.1 (a drive delivering a
#: tenth of its nominal torque constant) the log shows a broken or mis-configured drive, not a model error to fit.
MIN_TORQUE_GAIN = 0.1


class Effect:
    """Base class (see the module doc). Subclasses set the attributes and ``columns`` or ``block``."""

    name: str = "effect"
    meaning: str = ""
    param_names: tuple[str, ...] = ()
    param_units: tuple[str, ...] = ()
    per_joint: bool = True
    hyper: dict = {}
    #: True if the column is a NONLINEAR function of the velocity (Coulomb, Stribeck): fitted on the
    #: filtered velocity it is biased when the true velocity fluctuates within the filter window
    #: (the mean of f(v) is not f of the mean v); the VELOCE workflow corrects such parameters by
    #: simulation (:func:`veloce_pin.diagnosis.veloce_model.simulation_bias_correction`).
    velocity_nonlinear: bool = False

    @property
    def n_params(self) -> int:
        return len(self.param_names)

    def columns(self, sig: Signals, joint: int) -> np.ndarray:  # pragma: no cover - abstract
        """(N, k) regressor of joint ``joint`` (0-based) torque [N m per parameter unit]."""
        raise NotImplementedError

    def block(self, sig: Signals) -> np.ndarray:
        """(N, n, k) regressor on all joints (block effects), zero elsewhere for per-joint ones."""
        raise NotImplementedError

    #: Physical lower bound of each parameter (None: no bound), in ``param_units``; the physically consistent
    #: refit (:mod:`veloce_pin.diagnosis.physical`) constrains the parameters to them.
    lower_bounds: tuple[float | None, ...] | None = None

    def bounds(self) -> np.ndarray:
        """(k,) lower bounds of the parameters (-inf where unbounded, see ``lower_bounds``)."""
        lb = self.lower_bounds or (None,) * self.n_params
        return np.array([-np.inf if v is None else float(v) for v in lb])

    def flags(self, values: np.ndarray, stderr: np.ndarray, joint: int | None = None) -> list[str]:
        """Non-physical findings for identified ``values`` (empty list if none)."""
        return []

    def not_applicable(self, sig: Signals, joint: int, fit_idx: np.ndarray) -> str | None:
        """Why this per-joint effect cannot be told from others on joint ``joint`` of the fit samples ``fit_idx``
        (a reason, the candidate is then not tried), or None (default: always tried)."""
        return None

    def describe(self) -> str:
        h = ", ".join(f"{k}={v:g}" for k, v in self.hyper.items())
        return f"{self.name}" + (f" ({h})" if h else "")


def _neg_flags(effect: Effect, values, stderr, which: Sequence[int], joint) -> list[str]:
    out = []
    for i in which:
        if values[i] < 0:
            sig = "significant" if values[i] < -2 * stderr[i] else "within 2 standard errors of 0"
            where = f" on joint {joint + 1}" if joint is not None else ""
            out.append(f"{effect.name}{where}: {effect.param_names[i]} = {values[i]:.4g} {effect.param_units[i]} "
                       f"< 0 is non-physical ({sig})")
    return out


class CoulombFriction(Effect):
    """Coulomb (dry) friction: tau_f = F_c * tanh(dq / eps) (:func:`veloce_pin.dynamics.friction.coulomb_sign`).

    ``eps_rad_s`` [rad/s] smooths the sign function (tanh(dq/eps) = sign(dq) within 0.5 % for
    |dq| > 3 eps); default :data:`COULOMB_EPS_RAD_S`. F_c [N m] must be >= 0.
    """

    name = "coulomb_friction"
    param_names = ("F_c",)
    param_units = ("N m",)
    lower_bounds = (0.0,)
    velocity_nonlinear = True

    def __init__(self, eps_rad_s: float = COULOMB_EPS_RAD_S):
        self.eps_rad_s = non_negative("eps_rad_s (the sign smoothing)", eps_rad_s, "rad/s")
        self.hyper = {"eps_rad_s": self.eps_rad_s}
        self.meaning = f"dry friction of the joint/transmission, F_c tanh(dq/{self.eps_rad_s:g} rad/s)"

    def columns(self, sig, joint):
        return friction.coulomb_sign(sig.dq_rad_s[:, joint], self.eps_rad_s)[:, None]

    def flags(self, values, stderr, joint=None):
        return _neg_flags(self, values, stderr, [0], joint)


class ViscousFriction(Effect):
    """Viscous friction: tau_f = F_v * dq, F_v [N m s/rad] >= 0.

    Its column (dq) coincides with a rotor/actuator damping term: the log cannot tell them apart,
    the identified F_v is the sum of both.
    """

    name = "viscous_friction"
    meaning = "viscous friction F_v dq (same column as rotor/actuator damping: identified together)"
    param_names = ("F_v",)
    param_units = ("N m s/rad",)
    lower_bounds = (0.0,)

    def columns(self, sig, joint):
        return sig.dq_rad_s[:, joint][:, None]

    def flags(self, values, stderr, joint=None):
        return _neg_flags(self, values, stderr, [0], joint)


class TorqueOffset(Effect):
    """Constant torque offset tau_0 [N m] (sensor bias, asymmetric friction, unmodelled static load)."""

    name = "torque_offset"
    meaning = "constant torque offset (sensor bias or asymmetric friction)"
    param_names = ("tau_0",)
    param_units = ("N m",)

    def columns(self, sig, joint):
        return np.ones((sig.n_samples, 1))


class StribeckFriction(Effect):
    """Stribeck term: tau_f = F_s * exp(-(dq / v_s)^2) * tanh(dq / eps) (the Stribeck extension of
    eq. (10): :func:`veloce_pin.dynamics.friction.stribeck_shape` times ``coulomb_sign``).

    Added to Coulomb friction it gives the static friction F_c + F_s at low speed decaying to F_c
    above v_s. v_s [rad/s] is a hyper-parameter picked from a grid (one effect object per value).
    F_s [N m] >= 0 for the classical Stribeck dip; a negative value is flagged.
    """

    name = "stribeck_friction"
    param_names = ("F_s",)
    param_units = ("N m",)
    lower_bounds = (0.0,)
    velocity_nonlinear = True

    def __init__(self, vs_rad_s: float, eps_rad_s: float = COULOMB_EPS_RAD_S):
        self.vs_rad_s = positive("vs_rad_s (the Stribeck velocity)", vs_rad_s, "rad/s")
        self.eps_rad_s = non_negative("eps_rad_s (the sign smoothing)", eps_rad_s, "rad/s")
        self.hyper = {"vs_rad_s": self.vs_rad_s}
        self.meaning = f"Stribeck (static friction excess) F_s exp(-(dq/{self.vs_rad_s:g} rad/s)^2) sign(dq)"

    def columns(self, sig, joint):
        dq = sig.dq_rad_s[:, joint]
        return (friction.stribeck_shape(dq, self.vs_rad_s) * friction.coulomb_sign(dq, self.eps_rad_s))[:, None]

    def flags(self, values, stderr, joint=None):
        return _neg_flags(self, values, stderr, [0], joint)


class ActuatorInertia(Effect):
    """Rotor/actuator inertia reflected at the joint: tau = I_a * ddq, I_a [kg m^2] >= 0."""

    name = "actuator_inertia"
    meaning = "rotor (actuator) inertia reflected at the joint, I_a ddq"
    param_names = ("I_a",)
    param_units = ("kg m^2",)
    lower_bounds = (0.0,)

    def columns(self, sig, joint):
        return sig.ddq_rad_s2[:, joint][:, None]

    def flags(self, values, stderr, joint=None):
        return _neg_flags(self, values, stderr, [0], joint)


class TorqueGain(Effect):
    """Torque-constant (gain) error of joint j: tau_measured = (1 + g) tau_model.

    Regressor: the NOMINAL model torque tau_nominal (``sig.tau_nominal_Nm``), so r = g tau_nominal,
    g [-] the relative gain error. Not the measured torque itself: that column contains the
    residual it is meant to explain (a fit with g = 1 and the rigid-body parameters cancelling the
    nominal model reproduces any log exactly). With the nominal column, a gain error is, as it
    must be, collinear with a uniform scaling of the rigid-body parameters: once
    ``rigid_body_parameters`` is selected the engine rejects it as not identifiable.
    1 + g <= 0 is non-physical; the physically consistent refit keeps 1 + g >= :data:`MIN_TORQUE_GAIN`.
    """

    name = "torque_gain"
    meaning = "torque constant / gear-ratio error, residual proportional to the nominal model torque"
    param_names = ("g",)
    param_units = ("1",)
    lower_bounds = (MIN_TORQUE_GAIN - 1.0,)  # 1 + g >= MIN_TORQUE_GAIN > 0

    def columns(self, sig, joint):
        if sig.tau_nominal_Nm is None:
            raise DataError("torque_gain needs the nominal model torque in Signals.tau_nominal_Nm "
                            "(use Signals.with_nominal)")
        return sig.tau_nominal_Nm[:, joint][:, None]

    def flags(self, values, stderr, joint=None):
        if 1 + values[0] <= 0:
            return [f"torque_gain on joint {joint + 1}: 1 + g = {1 + values[0]:.3g} <= 0 is non-physical"]
        return []


class PositionRipple(Effect):
    """Position-dependent ripple (cogging, gear eccentricity): a sin(2 pi q / P) + b cos(2 pi q / P).

    The period P [rad] is a hyper-parameter picked from a grid (:func:`ripple_period_grid_rad`).
    Amplitude sqrt(a^2 + b^2) [N m]; columns :func:`veloce_pin.dynamics.friction.ripple_columns`.
    """

    name = "position_ripple"
    param_names = ("a_sin", "b_cos")
    param_units = ("N m", "N m")

    def __init__(self, period_rad: float):
        self.period_rad = positive("period_rad (the ripple period)", period_rad, "rad")
        self.hyper = {"period_rad": self.period_rad}
        self.meaning = f"position ripple of period {self.period_rad:.4g} rad (cogging / transmission)"

    def columns(self, sig, joint):
        return friction.ripple_columns(sig.q_rad[:, joint], self.period_rad)

    def not_applicable(self, sig, joint, fit_idx):
        """A ripple is tried only on a joint whose fit motion spans at least :data:`MIN_RIPPLE_PERIODS_COVERED`
        periods: over a shorter range sin / cos(2 pi q / P) are smooth, nearly polynomial functions of q, as
        collinear with a gravity, offset or rigid-body error as with a ripple, and extrapolate to another motion
        arbitrarily."""
        span = float(np.ptp(sig.q_rad[fit_idx, joint])) if len(fit_idx) else 0.0
        if span < MIN_RIPPLE_PERIODS_COVERED * self.period_rad:
            return (f"the fit part spans {span:.3g} rad on this joint, less than {MIN_RIPPLE_PERIODS_COVERED:g} "
                    f"period(s) of {self.period_rad:.4g} rad")
        return None


class PositionSpring(Effect):
    """Position-proportional torque (a spring: cable harness, gravity-compensation or return spring): tau = k q.

    The motor holds the spring, so the measured torque grows with the deflection: k [N m/rad] >= 0. The spring's
    rest position q_0 adds a constant -k q_0, which is a torque offset (a separate candidate)."""

    name = "position_spring"
    meaning = "spring torque proportional to the joint position, k q (cable harness, compensation spring)"
    param_names = ("k",)
    param_units = ("N m/rad",)
    lower_bounds = (0.0,)

    def columns(self, sig, joint):
        return sig.q_rad[:, joint][:, None]

    def flags(self, values, stderr, joint=None):
        return _neg_flags(self, values, stderr, [0], joint)


class ColumnEffect(Effect):
    """A per-joint effect from any function ``fn(sig, joint) -> (N, k)`` (model-specific columns)."""

    def __init__(self, name: str, meaning: str, param_names: Sequence[str], param_units: Sequence[str],
                 fn: Callable[[Signals, int], np.ndarray], nonnegative: Sequence[int] = (), hyper: dict | None = None):
        self.name, self.meaning = name, meaning
        self.param_names, self.param_units = tuple(param_names), tuple(param_units)
        self._fn, self._nonneg = fn, tuple(nonnegative)
        self.lower_bounds = tuple(0.0 if i in self._nonneg else None for i in range(len(self.param_names)))
        self.hyper = dict(hyper or {})

    def columns(self, sig, joint):
        return np.asarray(self._fn(sig, joint), dtype=float).reshape(sig.n_samples, -1)

    def flags(self, values, stderr, joint=None):
        return _neg_flags(self, values, stderr, self._nonneg, joint)


class BlockEffect(Effect):
    """A block effect on all joints from ``fn(sig) -> (N, n, k)`` (payload, gravity moment, ...)."""

    per_joint = False

    def __init__(self, name: str, meaning: str, param_names: Sequence[str], param_units: Sequence[str],
                 fn: Callable[[Signals], np.ndarray], nonnegative: Sequence[int] = (), hyper: dict | None = None):
        self.name, self.meaning = name, meaning
        self.param_names, self.param_units = tuple(param_names), tuple(param_units)
        self._fn, self._nonneg = fn, tuple(nonnegative)
        self.lower_bounds = tuple(0.0 if i in self._nonneg else None for i in range(len(self.param_names)))
        self.hyper = dict(hyper or {})

    def block(self, sig):
        return np.asarray(self._fn(sig), dtype=float)

    def flags(self, values, stderr, joint=None):
        return _neg_flags(self, values, stderr, self._nonneg, joint)


#: Stribeck velocities v_s [rad/s] tried (ASSUMED grid, spanning the low-speed range of a joint).
STRIBECK_VS_GRID_RAD_S = (0.02, 0.05, 0.1, 0.2, 0.4)
#: Smallest number of ripple periods [-] the fit motion of a joint must span for a position ripple to be tried there
#: (:meth:`PositionRipple.not_applicable`). ASSUMPTION: one full period, the least over which sin and cos of the
#: period are orthogonal to a constant and to a smooth trend in q.
MIN_RIPPLE_PERIODS_COVERED = 1.0
#: Ripple periods per revolution n of the generic library (any robot): P = 2 pi / n for n = 1..4, i.e.
#: eccentricity-type errors of a gear or a link (ASSUMED grid).
GENERIC_RIPPLE_PERIODS_PER_REV = (1, 2, 3, 4)
#: Ripple periods per revolution of VELOCE's direct drives (cogging of the motor, ASSUMED grid): the
#: VELOCE diagnosis uses ``ripple_period_grid_rad(VELOCE_RIPPLE_PERIODS_PER_REV)``.
VELOCE_RIPPLE_PERIODS_PER_REV = (10, 20, 30, 40, 50, 60, 80, 100)


def ripple_period_grid_rad(periods_per_rev: Sequence[int] = GENERIC_RIPPLE_PERIODS_PER_REV) -> tuple[float, ...]:
    """The ripple periods P = 2 pi / n [rad] tried by :class:`PositionRipple`, one per n in ``periods_per_rev``
    (ripple periods per joint revolution): :data:`GENERIC_RIPPLE_PERIODS_PER_REV` (default, any robot) or
    :data:`VELOCE_RIPPLE_PERIODS_PER_REV` (VELOCE's direct drives)."""
    return tuple(2 * math.pi / n for n in periods_per_rev)


#: The generic ripple grid [rad] (2 pi, pi, 2 pi / 3, pi / 2).
RIPPLE_PERIOD_GRID_RAD = ripple_period_grid_rad()


def default_joint_effects(eps_rad_s: float = COULOMB_EPS_RAD_S, stribeck_grid=STRIBECK_VS_GRID_RAD_S,
                          ripple_grid=RIPPLE_PERIOD_GRID_RAD, include=None) -> list[Effect]:
    """The generic per-joint candidates: Coulomb, viscous, offset, Stribeck (grid over v_s),
    actuator inertia, torque gain, position ripple (grid over the period), position spring. ``include``: names to
    keep."""
    effs: list[Effect] = [CoulombFriction(eps_rad_s), ViscousFriction(), TorqueOffset()]
    effs += [StribeckFriction(v, eps_rad_s) for v in stribeck_grid]
    effs += [ActuatorInertia(), TorqueGain()]
    effs += [PositionRipple(p) for p in ripple_grid]
    effs += [PositionSpring()]
    if include is not None:
        include = set(include)
        unknown = include - {e.name for e in effs}
        if unknown:
            raise ArgumentError(f"unknown effect name(s) {sorted(unknown)}; known: {sorted({e.name for e in effs})}")
        effs = [e for e in effs if e.name in include]
    return effs


__all__ = ["Signals", "Effect", "CoulombFriction", "ViscousFriction", "TorqueOffset", "StribeckFriction",
           "ActuatorInertia", "TorqueGain", "PositionRipple", "PositionSpring", "ColumnEffect", "BlockEffect",
           "default_joint_effects", "ripple_period_grid_rad", "COULOMB_EPS_RAD_S", "MIN_TORQUE_GAIN",
           "STRIBECK_VS_GRID_RAD_S", "GENERIC_RIPPLE_PERIODS_PER_REV", "MIN_RIPPLE_PERIODS_COVERED",
           "VELOCE_RIPPLE_PERIODS_PER_REV",
           "RIPPLE_PERIOD_GRID_RAD"]

