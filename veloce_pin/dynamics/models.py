"""The paper's dynamic models in numpy: the simplified model (7), Gamma^1 of eq. (9), Gamma^2 of eq. (11).

This is the numeric reference implementation; :mod:`veloce_pin.dynamics.symbolic` builds the same
equations in CasADi and a test holds the two equal. The full closed-chain rigid-body model
(Pinocchio) lives in :mod:`veloce_pin.robot.closed_chain`; a test holds (7) equal to it when the
forearm rods are point masses (assumption 2 of the paper, made exact).

Model (7):   M(q) q'' + C(q, q') q' + G(q) = Gamma
  M = I_a + J_m^-T M_tp J_m^-1,   C = -J_m^-T M_tp J_m^-1 J_m' J_m^-1,
  G = J_m^-T M_tp [0, 0, g, 0]^T + m_a r_a g cos(q)                                eqs. (2)-(7)
Gamma^1 = M'(q) q'' + C q' + G + B q',   M' = M + J                                 eq. (9)
Gamma^2 = Gamma^1 + F(q'),   F = F_c sign(q') + F_v q' + D                          eqs. (10)-(11)
(F and the optional ripple: the one law of :mod:`veloce_pin.dynamics.friction`, with the parameter file's
coefficients and Coulomb smoothing.)

Two conventions for J in M' (eq. (9)):
* ``"consistent"``: J = rotor inertia only (0.0041 kg m^2), because M(q) already holds the rear
  arm's inertia through I_a (eq. (5));
* ``"as-published"``: J = 0.0126 kg m^2 (rotor + rear arm, Sec. V-A), which counts the rear-arm
  inertia 0.0085 kg m^2 a second time.
The gravity first moment m_a r_a of eq. (4) is always the consistent m_ra r_ra + (m_fa/2) L_a
(the literal (m_ra + m_fa/2) r_ra is available as ``VeloceParams.arm_first_moment_as_written_kgm``
for audits only).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from veloce_pin.dynamics import friction
from veloce_pin.dynamics.settings import CONVENTIONS
from veloce_pin.exceptions import ArgumentError, SingularityError
from veloce_pin.params import VeloceParams
from veloce_pin.robot.kinematics import joint_motion

__all__ = ["Convention", "CONVENTIONS", "check_convention", "actuator_inertia_kgm2", "sign_coulomb", "friction_torque",
           "ripple_torque", "mass_matrix", "coriolis_matrix", "gravity_vector", "mcg", "gamma", "gamma_cartesian",
           "gamma1", "gamma2", "feedforward"]

Convention = Literal["consistent", "as-published"]


def check_convention(convention) -> str:
    """``convention`` if it is one of :data:`CONVENTIONS` (J of eqs. (8)-(9)), else one :class:`ArgumentError`."""
    if convention not in CONVENTIONS:
        raise ArgumentError(f"unknown model convention {convention!r}; use one of {CONVENTIONS}")
    return convention


def actuator_inertia_kgm2(p: VeloceParams, convention: Convention) -> float:
    """J of eqs. (8)-(9) in the chosen convention [kg m^2] (see module docstring)."""
    if check_convention(convention) == "consistent":
        return p.actuator.rotor_inertia_kgm2
    return p.actuator.total_inertia_as_published_kgm2


def sign_coulomb(p: VeloceParams, qd: np.ndarray) -> np.ndarray:
    """sign(q') of eq. (10) with the parameter file's ``friction.coulomb_smoothing_rad_s`` (0 by default:
    exact ``np.sign``, sign(0) = 0; > 0: tanh(q' / width)), as the generated C:
    :func:`veloce_pin.dynamics.friction.coulomb_sign` over ``p``."""
    return friction.coulomb_sign(qd, p.friction.coulomb_smoothing_rad_s)


def friction_torque(p: VeloceParams, qd: np.ndarray) -> np.ndarray:
    """F(q') of eq. (10) [N m] per joint (broadcasts over (..., 4)) with the friction of ``p``:
    [F_c + (f_s - f_c) exp(-(q'/v_s)^2)] sign(q') + F_v q' + D (the Stribeck term is zero by default);
    :func:`veloce_pin.dynamics.friction.friction_torque` over ``p``."""
    f = p.friction
    return friction.friction_torque(qd, f.coulomb_Nm, f.viscous_Nms_rad, f.offset_Nm, f.stribeck_extra_Nm,
                                    f.stribeck_velocity_rad_s, smoothing_rad_s=f.coulomb_smoothing_rad_s)


def ripple_torque(p: VeloceParams, q: np.ndarray) -> np.ndarray:
    """Position ripple (cogging) A sin(2 pi q / P) [N m] per joint with the ``model_terms`` of ``p`` (zero by
    default): :func:`veloce_pin.dynamics.friction.ripple_torque` over ``p``."""
    t = p.model_terms
    return friction.ripple_torque(q, t.ripple_amplitude_Nm, t.ripple_period_rad)


def _jacobian_inverse(J: np.ndarray) -> np.ndarray:
    """J_m^-1 (..., 4, 4); a singular J_m (a singular pose of eq. (1)) is a :class:`SingularityError`."""
    try:
        return np.linalg.inv(J)
    except np.linalg.LinAlgError:
        raise SingularityError("J_m of eq. (1) is singular: a singular pose, where model (7) is not defined") from None


def mass_matrix(p: VeloceParams, J: np.ndarray) -> np.ndarray:
    """M(q) of eq. (7) [kg m^2] from J_m (..., 4, 4): I_a + J_m^-T M_tp J_m^-1."""
    Jinv = _jacobian_inverse(J)
    return np.diag(p.arm_inertia_kgm2) + np.swapaxes(Jinv, -1, -2) @ p.plate_mass_matrix @ Jinv


def coriolis_matrix(p: VeloceParams, J: np.ndarray, Jd: np.ndarray) -> np.ndarray:
    """C(q, q') of eq. (7) [kg m^2/s]: -J_m^-T M_tp J_m^-1 J_m' J_m^-1."""
    Jinv = _jacobian_inverse(J)
    return -np.swapaxes(Jinv, -1, -2) @ p.plate_mass_matrix @ Jinv @ Jd @ Jinv


def gravity_vector(p: VeloceParams, q: np.ndarray, J: np.ndarray) -> np.ndarray:
    """G(q) of eq. (7) [N m]: Gamma_Gtp of eq. (2) + Gamma_Ga of eq. (4)."""
    g = p.inertia.gravity_m_s2
    wrench = p.plate_mass_matrix @ np.array([0.0, 0.0, g, 0.0])
    try:
        G_tp = np.linalg.solve(np.swapaxes(J, -1, -2), np.broadcast_to(wrench, np.shape(q))[..., None])[..., 0]
    except np.linalg.LinAlgError:
        _jacobian_inverse(J)  # raises the SingularityError
        raise
    return G_tp + p.arm_first_moment_kgm * g * np.cos(q)


def mcg(p: VeloceParams, X, Xd):
    """(q, q', M, C, G) of model (7) at the Cartesian state (X, X')."""
    q, qd, _, J, Jd = joint_motion(p, X, Xd, np.zeros_like(np.asarray(X, dtype=float)))
    return q, qd, mass_matrix(p, J), coriolis_matrix(p, J, Jd), gravity_vector(p, q, J)


def gamma(p: VeloceParams, X, Xd, Xdd) -> np.ndarray:
    """Gamma of eq. (7) [N m] (..., 4) from a Cartesian reference, in the joint-space form M q'' + C q' + G."""
    q, qd, qdd, J, Jd = joint_motion(p, X, Xd, Xdd)
    M, C, G = mass_matrix(p, J), coriolis_matrix(p, J, Jd), gravity_vector(p, q, J)
    return np.einsum("...ij,...j->...i", M, qdd) + np.einsum("...ij,...j->...i", C, qd) + G


def _gamma_cartesian_from(p: VeloceParams, q, qdd, J, Xdd) -> np.ndarray:
    acc = np.asarray(Xdd, dtype=float) + np.array([0.0, 0.0, p.inertia.gravity_m_s2, 0.0])
    wrench = np.einsum("ij,...j->...i", p.plate_mass_matrix, acc)
    plate = np.linalg.solve(np.swapaxes(J, -1, -2), wrench[..., None])[..., 0]
    return plate + p.arm_inertia_kgm2 * qdd + p.arm_first_moment_kgm * p.inertia.gravity_m_s2 * np.cos(q)


def _actuator_torque(p: VeloceParams, qd, qdd, convention: Convention) -> np.ndarray:
    """J q'' + B q' of eq. (8) [N m]."""
    return actuator_inertia_kgm2(p, convention) * qdd + p.actuator.damping_Nms_rad * qd


def gamma_cartesian(p: VeloceParams, X, Xd, Xdd) -> np.ndarray:
    """Gamma of eq. (6) [N m]: J_m^-T M_tp (X'' + [0,0,g,0]) + I_a q'' + m_a r_a g cos q.

    Same model as :func:`gamma` written in the Cartesian form of eq. (6); needs no J_m'.
    """
    q, _, qdd, J, _ = joint_motion(p, X, Xd, Xdd)
    return _gamma_cartesian_from(p, q, qdd, J, Xdd)


def gamma1(p: VeloceParams, X, Xd, Xdd, convention: Convention = "consistent") -> np.ndarray:
    """Gamma^1 of eq. (9) [N m]: Gamma + J q'' + B q' (actuator dynamics, eq. (8))."""
    q, qd, qdd, J, _ = joint_motion(p, X, Xd, Xdd)
    return _gamma_cartesian_from(p, q, qdd, J, Xdd) + _actuator_torque(p, qd, qdd, convention)


def gamma2(p: VeloceParams, X, Xd, Xdd, convention: Convention = "consistent") -> np.ndarray:
    """Gamma^2 of eq. (11) [N m]: Gamma^1 + F(q') (friction of eq. (10)) + ripple(q).

    The Stribeck and ripple terms come from ``params`` and are zero by default (then this is
    exactly eq. (11)); diagnosis may set them.
    """
    q, qd, qdd, J, _ = joint_motion(p, X, Xd, Xdd)
    return (_gamma_cartesian_from(p, q, qdd, J, Xdd) + _actuator_torque(p, qd, qdd, convention)
            + friction_torque(p, qd) + ripple_torque(p, q))


def feedforward(p: VeloceParams, model: str, X, Xd, Xdd, convention: Convention = "consistent") -> np.ndarray:
    """Feedforward torque COMMAND [N m] of the controller ``model``: ``"gamma"`` (PDFF, eq. (12)),
    ``"gamma1"`` (Ex-PDFF I, eq. (13)) or ``"gamma2"`` (Ex-PDFF II, eq. (14)), divided by the
    drive torque gain ``model_terms.torque_gain`` (1 by default)."""
    if model == "gamma":
        tau = gamma_cartesian(p, X, Xd, Xdd)
    elif model == "gamma1":
        tau = gamma1(p, X, Xd, Xdd, convention)
    elif model == "gamma2":
        tau = gamma2(p, X, Xd, Xdd, convention)
    else:
        raise ArgumentError(f"unknown feedforward model {model!r}; use 'gamma', 'gamma1' or 'gamma2'")
    return tau / p.model_terms.torque_gain
