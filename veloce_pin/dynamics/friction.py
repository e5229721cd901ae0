"""The joint friction, ripple and drive-gain laws: written once, used by every model, the plant and every regressor.

Friction of eq. (10), extended by a Stribeck term (not in the paper; zero by default)::

    F(q') = [f_c + f_x exp(-(q'/v_s)^2)] sgn(q') + f_v q' + d                          [N m]
    sgn(q') = sign(q')           (smoothing_rad_s = 0; sign(0) = 0)
            = tanh(q' / eps)     (smoothing_rad_s = eps > 0)

with f_c the Coulomb level [N m], f_x = f_s - f_c the static-friction excess above it [N m] (f_s is the
static level the plant file calls ``friction.stribeck.static``), v_s the Stribeck velocity [rad/s], f_v the
viscous coefficient [N m s/rad] and d a constant offset [N m]. Position ripple (cogging) of amplitude A [N m]
and period P [rad]: A sin(phi), phi = 2 pi q / P (:func:`ripple_phase`); the linear-in-parameters form
a sin(phi) + b cos(phi) has the columns of :func:`ripple_columns`. The eq. (18) regressor of one joint is
A_i = [sgn(q'), q', 1] (:func:`friction_columns`).

v_s > 0, P > 0 and the smoothing width >= 0 are checked where they are set (the parameter file's SPEC, the plant
file, the diagnosis effects' constructors), not in these functions: the plant evaluates them every integration step.

Who uses which ``smoothing_rad_s`` and why (the setting is the caller's, the law is this one):

* 0 (the exact sign) in the paper's models (7)-(11) and the generated C (``friction.coulomb_smoothing_rad_s``
  of the parameter file, 0 by default), in the identification of Sec. V-B and of the base parameters: on
  reference or well-moving velocities the sign is exact;
* ``plant.DEFAULT_SMOOTHING_RAD_S`` (``friction.smoothing_rad_s`` of a plant file, ASSUMED): the plant's
  explicit integrator needs a Lipschitz right-hand side;
* the diagnosis' width for MEASURED (filtered) velocities (``effects.COULOMB_EPS_RAD_S``): near a reversal a
  filtered velocity crosses zero smoothly and its sign is unreliable.

The sums are ordered so that, with f_x = 0, :func:`friction_torque` is bitwise f_c sgn + f_v q' + d.
"""

from __future__ import annotations

import numpy as np

__all__ = ["coulomb_sign", "stribeck_shape", "friction_torque", "friction_columns", "ripple_phase", "ripple_torque",
           "ripple_columns"]


def coulomb_sign(qd, smoothing_rad_s: float = 0.0) -> np.ndarray:
    """sgn(q') of eq. (10): ``np.sign`` (sign(0) = 0) when ``smoothing_rad_s`` is 0, else tanh(q' / smoothing_rad_s)."""
    if smoothing_rad_s == 0:
        return np.sign(qd)
    return np.tanh(np.asarray(qd) / smoothing_rad_s)


def stribeck_shape(qd, velocity_rad_s) -> np.ndarray:
    """exp(-(q' / v_s)^2) [-], the decay of the static-friction excess with speed (v_s [rad/s])."""
    return np.exp(-(np.asarray(qd) / velocity_rad_s) ** 2)


def friction_torque(qd, coulomb_Nm, viscous_Nms_rad, offset_Nm, stribeck_extra_Nm=0.0, stribeck_velocity_rad_s=1.0,
                    smoothing_rad_s: float = 0.0) -> np.ndarray:
    """F(q') of eq. (10) + Stribeck [N m] (module docstring); coefficients broadcast per joint over (..., n)."""
    sgn = coulomb_sign(qd, smoothing_rad_s)
    level = coulomb_Nm + stribeck_extra_Nm * stribeck_shape(qd, stribeck_velocity_rad_s)
    return level * sgn + viscous_Nms_rad * qd + offset_Nm


def friction_columns(qd, smoothing_rad_s: float = 0.0) -> np.ndarray:
    """A_i of eq. (18) for one joint: columns [sgn(q'), q', 1] (N, 3), multiplying [f_c, f_v, d]."""
    qd = np.asarray(qd, dtype=float)
    return np.column_stack([coulomb_sign(qd, smoothing_rad_s), qd, np.ones_like(qd)])


def ripple_phase(q, period_rad) -> np.ndarray:
    """Ripple phase phi = 2 pi q / P [rad] of a joint angle q [rad] for the period P [rad]."""
    return 2 * np.pi * np.asarray(q) / period_rad


def ripple_torque(q, amplitude_Nm, period_rad) -> np.ndarray:
    """Position ripple (cogging) A sin(2 pi q / P) [N m]; q [rad], P [rad]."""
    return amplitude_Nm * np.sin(ripple_phase(q, period_rad))


def ripple_columns(q, period_rad) -> np.ndarray:
    """Columns [sin(phi), cos(phi)] (N, 2) of a ripple a sin(phi) + b cos(phi) [N m] of unknown phase
    (phi = :func:`ripple_phase`); amplitude sqrt(a^2 + b^2) [N m]. Used by the diagnosis, which does not
    know where the cogging's zero lies."""
    ph = ripple_phase(q, period_rad)
    return np.column_stack([np.sin(ph), np.cos(ph)])
