"""Joint torques of a named model on a table of Cartesian states (``veloce-pin torque``).

Models (all [N m], joints I..IV, from X = [x, y, z, alpha], X', X''):

* ``"gamma"``: Gamma of eq. (7), in the Cartesian form of eq. (6)
  (:func:`veloce_pin.dynamics.models.gamma_cartesian`, the PDFF feedforward of eq. (12));
* ``"gamma1"``: Gamma^1 of eq. (9); ``"gamma2"``: Gamma^2 of eq. (11) (J ``convention``);
* ``"gamma3"``: Gamma^3 = Gamma^2 + rod rotary inertia for ``forearm`` (:func:`veloce_pin.dynamics.rods.gamma3`);
* ``"full"``: the full closed-chain rigid-body inverse dynamics (Pinocchio,
  :func:`veloce_pin.robot.closed_chain.inverse_dynamics_cartesian`, rods per ``forearm``, no armature)
  plus the non-rigid terms of Gamma^2, Gamma^2 - Gamma (J q'' + B q' of eq. (8), friction of eq. (10),
  ripple): the same drive model as Gamma^2 around the exact mechanism. With uniform rods it equals
  ``"gamma3"`` to rounding.

These are model torques Gamma, not commands (no division by ``model_terms.torque_gain``).

States file (CSV, one header row, any column order, extra columns ignored): :data:`STATE_COLUMNS`;
output: :data:`TORQUE_COLUMNS`, one row per state, ``%.17g`` (round-trips the doubles exactly).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from veloce_pin.dynamics import models, rods
from veloce_pin.dynamics.settings import TORQUE_MODELS
from veloce_pin.exceptions import ArgumentError, DataError, LogFormatError
from veloce_pin.files import write_text
from veloce_pin.measurement.logs import read_csv_columns
from veloce_pin.params import VeloceParams
from veloce_pin.robot import closed_chain as cc
from veloce_pin.robot import kinematics as kin

__all__ = ["TORQUE_MODELS", "STATE_COLUMNS", "TORQUE_COLUMNS", "model_torque", "read_states", "write_torques"]

#: Columns of a states file: X [m, m, m, rad], X' [m/s, m/s, m/s, rad/s], X'' [m/s^2, m/s^2, m/s^2, rad/s^2].
STATE_COLUMNS: tuple[str, ...] = ("x_m", "y_m", "z_m", "alpha_rad", "dx_m_s", "dy_m_s", "dz_m_s", "dalpha_rad_s",
                                  "ddx_m_s2", "ddy_m_s2", "ddz_m_s2", "ddalpha_rad_s2")
TORQUE_COLUMNS: tuple[str, ...] = ("tau1_Nm", "tau2_Nm", "tau3_Nm", "tau4_Nm")


def model_torque(p: VeloceParams, model: str, X, Xd, Xdd, convention: models.Convention = "consistent",
                 forearm: str = "uniform-rod") -> np.ndarray:
    """Torques (N, 4) [N m] of ``model`` (module docstring) at the states (X, X', X''), each (N, 4).

    ``convention`` (J of eq. (9)) applies to gamma1, gamma2, gamma3 and full; ``forearm`` to gamma3 and full.
    """
    if model not in TORQUE_MODELS:
        raise ArgumentError(f"unknown model {model!r}; use one of {TORQUE_MODELS}")
    models.check_convention(convention)
    if forearm not in rods.FOREARM_MODES:
        raise ArgumentError(f"unknown forearm mode {forearm!r}; use one of {rods.FOREARM_MODES}")
    X = np.atleast_2d(kin.as_states("X", X, finite=False))  # a non-finite pose: the IK's UnreachablePoseError
    Xd, Xdd = np.atleast_2d(kin.as_states("Xd", Xd)), np.atleast_2d(kin.as_states("Xdd", Xdd))
    if not X.shape == Xd.shape == Xdd.shape or X.ndim != 2 or len(X) == 0:
        raise ArgumentError(f"X, Xd, Xdd must be (N, 4) of one N >= 1, got {X.shape}, {Xd.shape}, {Xdd.shape}")
    if model == "gamma":
        return models.gamma_cartesian(p, X, Xd, Xdd)
    if model == "gamma1":
        return models.gamma1(p, X, Xd, Xdd, convention)
    if model == "gamma2":
        return models.gamma2(p, X, Xd, Xdd, convention)
    if model == "gamma3":
        return rods.gamma3(p, X, Xd, Xdd, convention, forearm)
    robot = cc.load_robot(p, forearm=forearm)
    ws = cc.make_workspace(robot)
    rigid = np.array([cc.inverse_dynamics_cartesian(robot, ws, X[k], Xd[k], Xdd[k]) for k in range(len(X))])
    return rigid + (models.gamma2(p, X, Xd, Xdd, convention) - models.gamma_cartesian(p, X, Xd, Xdd))


def read_states(path: str | os.PathLike, p: VeloceParams | None = None):
    """(X, X', X'') each (N, 4) from a states CSV (:data:`STATE_COLUMNS`).

    Raises :class:`LogFormatError` naming the file, column and 1-based data row (missing column, not a
    number, NaN/inf) and, when ``p`` is given, :class:`UnreachablePoseError` naming the first data row
    whose pose the inverse kinematics cannot reach.
    """
    path = Path(path)
    if not path.is_file():
        raise LogFormatError(f"{path}: no such states file")
    cols = read_csv_columns(path)
    for name in STATE_COLUMNS:
        if name not in cols:
            raise LogFormatError(f"{path}: missing column '{name}' (a states file needs {', '.join(STATE_COLUMNS)})")
        bad = np.flatnonzero(~np.isfinite(cols[name]))
        if bad.size:
            row = int(bad[0])
            raise LogFormatError(f"{path}: column '{name}', data row {row + 1}: non-finite value {cols[name][row]}")
    A = np.column_stack([cols[n] for n in STATE_COLUMNS])
    X, Xd, Xdd = A[:, 0:4], A[:, 4:8], A[:, 8:12]
    if p is not None:
        kin.reachable_rows(p, X, str(path))
    return X, Xd, Xdd


def write_torques(path: str | os.PathLike, tau: np.ndarray) -> Path:
    """Write torques (N, 4) [N m] as CSV with the header :data:`TORQUE_COLUMNS` (``%.17g``), atomically."""
    tau = np.asarray(tau, dtype=float)
    if tau.ndim != 2 or tau.shape[1] != 4:
        raise ArgumentError(f"torques must have shape (N, 4), got {tau.shape}")
    if not np.all(np.isfinite(tau)):
        row = int(np.argwhere(~np.isfinite(tau))[0, 0])
        raise DataError(f"{path}: torque of state row {row + 1} is not finite (singular pose?)")
    lines = [",".join(TORQUE_COLUMNS)] + [",".join(f"{v:.17g}" for v in r) for r in tau]
    return write_text(path, "\n".join(lines) + "\n")
