"""Generic nominal model of any serial or tree robot from a URDF, and its rigid-body-parameter effect.

Nominal torque: Pinocchio's recursive Newton-Euler, tau = M(q) ddq + C(q, dq) dq + g(q) [N m].

Rigid-body parameters. Pinocchio's joint torque regressor Y(q, dq, ddq) (n x 10 nb) is linear in
the standard inertial parameters of every body, pi_i = [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy,
I_xz, I_yz, I_zz] (pin 4 ordering = ``Inertia.toDynamicParameters()``; kg, kg m, kg m^2, the
inertia about the JOINT frame origin, not the centre of mass), so tau = Y pi. Many columns are
zero or linearly dependent (a body's rotation about its own joint axis only, regrouping along
the chain). A rank-revealing QR with column pivoting of Y stacked over random samples
(W P = Q R) splits the columns into r independent ones (P[:r]) and dependent ones; with
K = R11^-1 R12,

    Y pi = Y_b beta,   beta = pi_indep + K pi_dep,   Y_b = Y[:, P[:r]],

beta are the base parameters (:class:`veloce_pin.dynamics.base_params.BaseParameters`, each written
out as its regrouped combination of standard parameters in ``expressions``). The effect
``rigid_body_parameters`` has
the columns Y_b and identifies delta_beta = beta_true - beta_URDF.

Gravity direction (``gravity_direction``, :class:`GravityDirection`). A base that is not level (or a URDF base frame
rotated from the mounting) turns the gravity vector in the base frame: g' = |g| (u + gamma_1 e_1 + gamma_2 e_2),
u the URDF's downward unit vector, e_1, e_2 two unit vectors perpendicular to it (the base x and y axes for the usual
g = (0, 0, -9.81) m/s^2), gamma [rad] the small tilt angles. The gravity torque is linear in the gravity vector, so to
first order the tilt adds

    delta tau = gamma_1 g(q; |g| e_1) + gamma_2 g(q; |g| e_2),

g(q; a) the generalized gravity of the URDF links under the acceleration field a [N m]. A tilt is not a change of
inertial parameters: on a joint whose axis is parallel to the URDF's gravity (an arm's first joint) g(q; -|g| u) is
zero for every q, and g(q; |g| e_k) is not.

Plausible logs (:meth:`UrdfModel.check_log`). A log whose joint moves over a wider span (max - min) than its URDF
``<limit lower upper>`` allows, by more than :data:`POSITION_LIMIT_MARGIN_FRACTION` of the range plus
:data:`POSITION_LIMIT_MARGIN` (degrees given as rad: 57 times the span), or whose torque exceeds
:data:`EFFORT_LIMIT_FACTOR` times the joint's ``<limit effort>`` (mN m given as N m), is in another unit than the
model: refused with one :class:`~veloce_pin.exceptions.DataError` line naming the log and the joint. The span, not
the positions themselves, is compared: a log whose encoder zero differs from the URDF's (a calibration offset, a
revolute joint unwrapped by whole turns, a simulated motion around zero) keeps its span. A joint without limits
(lower >= upper, continuous) or without an effort (0) is not checked. A log that names its joints must name the
URDF's, and one that names its robot (the Panda reader's ``franka_emika_panda``, a simulated log's ``VELOCE``)
must share a word with the URDF's ``<robot name>`` or file name: a log of another arm with as many joints is
refused, not fitted.
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Sequence

import numpy as np
import pinocchio as pin
from scipy.linalg import qr

from veloce_pin.diagnosis.effects import Effect
from veloce_pin.dynamics.base_params import BaseParameters
from veloce_pin.exceptions import DataError, ModelError
from veloce_pin.measurement.signals import Signals
from veloce_pin.robot.urdf_check import check_urdf_tree

PARAM_KINDS = ("m", "mc_x", "mc_y", "mc_z", "I_xx", "I_xy", "I_yy", "I_xz", "I_yz", "I_zz")
PARAM_UNITS = ("kg", "kg m", "kg m", "kg m", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "kg m^2")
_POSITIVE_KINDS = {"m", "I_xx", "I_yy", "I_zz"}

#: margin by which a logged joint's span (max - min) may exceed its URDF range (upper - lower), as a fraction of the
#: range [-] plus :data:`POSITION_LIMIT_MARGIN` [rad or m] (module doc). ASSUMPTION: 10 % + 0.1 rad: a real log
#: spans at most the range (the shared real KUKA and Panda logs: README, tests/test_implausible_logs.py), a URDF
#: with slightly narrow limits by less than the margin more; degrees given as rad multiply the span by 57, so any motion
#: over more than 1/52 of the range is caught
POSITION_LIMIT_MARGIN_FRACTION = 0.10
POSITION_LIMIT_MARGIN = 0.1
#: largest credible |tau| / URDF ``<limit effort>`` [-] of a logged torque (module doc). ASSUMPTION: 3: a URDF's
#: effort is the rated (continuous or peak) actuator torque, a real log stays below it (the shared KUKA and Panda
#: logs: README), a collision or a peak rating below the motor's short-time torque adds less than a factor 3; mN m
#: given as N m is a factor 1000
EFFORT_LIMIT_FACTOR = 3.0


def example_robot_data_dir() -> Path:
    """``<site-packages>/cmeel.prefix/share/example-robot-data/robots`` (no Python module ships)."""
    import site
    import sysconfig

    roots = list(site.getsitepackages()) + [sysconfig.get_paths()["purelib"]]
    for r in roots:
        p = Path(r) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if p.is_dir():
            return p
    raise ModelError("example-robot-data robots folder not found under site-packages/cmeel.prefix")


def resolve_urdf(path: str | os.PathLike) -> Path:
    """An existing URDF path, or a path relative to the example-robot-data robots folder
    (e.g. ``panda_description/urdf/panda.urdf``)."""
    p = Path(path)
    if p.is_file():
        return p
    try:
        q = example_robot_data_dir() / p
    except ModelError:
        q = None
    if q is not None and q.is_file():
        return q
    raise ModelError(f"URDF file '{path}' not found (also looked under the example-robot-data robots folder)")


def check_urdf(path: Path) -> None:
    """Refuse, before urdfdom reads it, a URDF file whose dynamics would be wrong
    (:func:`veloce_pin.robot.urdf_check.check_urdf_tree`): one :class:`ModelError` line naming the file."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ModelError(f"{path}: not a URDF: not valid XML ({exc})") from None
    check_urdf_tree(root, str(path))


def _build_model(path: Path) -> pin.Model:
    """``pin.buildModelFromUrdf(path)``, after :func:`check_urdf`. urdfdom writes its parse errors straight to file
    descriptor 2, around Python's ``sys.stderr``; they are captured: on failure they join the one :class:`ModelError`
    line, on success (warnings) they are passed on to ``sys.stderr``."""
    import sys
    import tempfile

    check_urdf(path)
    with tempfile.TemporaryFile() as cap:
        sys.stderr.flush()
        saved = os.dup(2)
        os.dup2(cap.fileno(), 2)
        try:
            full, error = pin.buildModelFromUrdf(str(path)), None
        except Exception as exc:  # urdfdom parse errors
            full, error = None, exc
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        cap.seek(0)
        said = cap.read().decode("utf-8", errors="replace")
    if error is None:
        sys.stderr.write(said)
        return full
    detail = " ".join(ln.strip().removeprefix("Error:").strip() for ln in said.splitlines()
                      if ln.strip() and not ln.strip().startswith("at line "))
    raise ModelError(f"{path}: cannot build a Pinocchio model: {' '.join(str(error).split())}"
                     f"{f' (urdfdom: {detail})' if detail else ''}") from error


class UrdfModel:
    """Nominal model of a URDF robot (Pinocchio rnea) with locked joints.

    Parameters
    ----------
    urdf : path of the URDF (or relative to the example-robot-data robots folder).
    lock : joint names to lock, each ``"name"`` (locked at 0 rad / m) or ``"name=value"``.

    The log's joint k (1-based) is the model's k-th remaining 1-dof joint (``joint_names``).
    """

    def __init__(self, urdf: str | os.PathLike, lock: Sequence[str] = ()):
        self.urdf_path = resolve_urdf(urdf)
        full = _build_model(self.urdf_path)
        q0 = pin.neutral(full)
        lock_ids = []
        for item in lock:
            name, eq, val = str(item).partition("=")
            name = name.strip()
            if not full.existJointName(name) or full.getJointId(name) == 0:  # 0: Pinocchio's root "universe"
                known = [n for n in full.names[1:]]
                raise ModelError(f"{self.urdf_path}: no joint named '{name}' to lock (joints: {', '.join(known)})")
            jid = full.getJointId(name)
            j = full.joints[jid]
            if eq:
                try:
                    v = float(val)
                except ValueError:
                    v = float("nan")
                if not np.isfinite(v):
                    raise ModelError(f"lock value of joint '{name}' is not a finite number [rad or m]: '{val}'")
                if j.nq != 1:
                    raise ModelError(f"joint '{name}' has {j.nq} configuration coordinates; only 1-dof joints can be "
                                     f"locked at a value")
                q0[j.idx_q] = v
            if j.nq == 1:  # the locked value must be a configuration of the joint (URDF <limit>, when it gives one)
                lo, hi = float(full.lowerPositionLimit[j.idx_q]), float(full.upperPositionLimit[j.idx_q])
                tol = 1e-9 * max(1.0, abs(lo), abs(hi))
                if lo < hi and not lo - tol <= q0[j.idx_q] <= hi + tol:
                    raise ModelError(f"{self.urdf_path}: lock value {q0[j.idx_q]:g}{'' if eq else ' (the default)'} "
                                     f"of joint '{name}' is outside its limits [{lo:g}, {hi:g}] (URDF <limit>, rad or "
                                     f"m): give {name}=VALUE within them")
            lock_ids.append(jid)
        try:
            self.model = pin.buildReducedModel(full, lock_ids, q0) if lock_ids else full
        except ValueError as exc:  # pin 4.1: a joint and a link of one name ("Several frames match the filter")
            raise ModelError(f"{self.urdf_path}: Pinocchio cannot lock {', '.join(map(str, lock))} in this URDF ("
                             f"{' '.join(str(exc).split())}): a link and a joint share a name; rename one") from None
        self.data = self.model.createData()
        self.joint_names = list(self.model.names[1:])
        self.name = self.model.name or self.urdf_path.stem
        self._qmap = []
        for jid in range(1, self.model.njoints):
            j = self.model.joints[jid]
            if j.nv != 1 or j.nq not in (1, 2):
                raise ModelError(f"{self.urdf_path}: joint '{self.model.names[jid]}' is not a 1-dof joint "
                                 f"(nq={j.nq}, nv={j.nv}); lock it or use a serial/tree robot of 1-dof joints")
            self._qmap.append((j.idx_q, j.nq))
        if not self._qmap:
            raise ModelError(f"{self.urdf_path}: no movable joint (revolute, continuous or prismatic) "
                             f"{'left after locking' if lock_ids else 'in the URDF'}")
        self.n = self.model.nv
        self._cache_key = None
        self._cache = None
        self._tilt_key, self._tilt = None, None
        self._base: BaseParameters | None = None

    # -- configuration -------------------------------------------------------------------------
    def config(self, q_rad: np.ndarray) -> np.ndarray:
        """Pinocchio configuration from the n joint coordinates (continuous joints -> cos, sin)."""
        qc = np.empty(self.model.nq)
        for k, (iq, nq) in enumerate(self._qmap):
            if nq == 1:
                qc[iq] = q_rad[k]
            else:
                qc[iq], qc[iq + 1] = np.cos(q_rad[k]), np.sin(q_rad[k])
        return qc

    def _check(self, q):
        q = np.atleast_2d(np.asarray(q, dtype=float))
        if q.shape[1] != self.n:
            raise ModelError(f"{self.urdf_path.name}: the log has {q.shape[1]} joints, the model has {self.n} "
                             f"({', '.join(self.joint_names)}); lock the extra joints with --lock")
        return q

    def _check_identity(self, log, source: str) -> None:
        """:meth:`check_log`'s joint names and robot name (a log of another robot with as many joints)."""
        names = getattr(log, "joint_names", None)
        if names is not None and sorted(names) != sorted(self.joint_names):
            raise DataError(f"{source}: the log's joints are {', '.join(names)}, the URDF's {self.urdf_path.name} "
                            f"{', '.join(self.joint_names)}: a log of another robot?")
        robot = (getattr(log, "meta", None) or {}).get("robot")
        if isinstance(robot, str) and robot.strip():
            def words(text):
                return {w for w in re.split(r"[^a-z0-9]+", text.lower()) if w}

            if not words(robot) & (words(self.name) | words(self.urdf_path.stem)):
                raise DataError(f"{source}: a log of the robot '{robot}', and the URDF {self.urdf_path.name} is "
                                f"'{self.name}': give the robot's own URDF")

    def check_log(self, log, source: str = "log") -> None:
        """Raise :class:`DataError` if the log's positions ``q_rad`` (N, n) [rad or m] span more of a joint than its
        URDF range allows (beyond the margin) or its torques ``tau_Nm`` (N, n) [N m or N] exceed
        :data:`EFFORT_LIMIT_FACTOR` times the joint's effort (module doc); ``source`` names the log in the line. The
        log's joint k is the model's k-th. A log that names its joints (a bag's JointState names) must name the
        model's; one that names its robot (``meta["robot"]``, e.g. the Panda reader's) must share a word with the
        URDF's ``<robot name>`` or file name (module doc)."""
        self._check_identity(log, source)
        q, tau = self._check(log.q_rad), np.atleast_2d(np.asarray(log.tau_Nm, dtype=float))
        for k, (iq, nq) in enumerate(self._qmap):
            jid = k + 1
            name = self.joint_names[k]
            unit, force = ("m", "N") if self.model.joints[jid].shortname().startswith("JointModelP") else ("rad", "N m")
            lo, hi = float(self.model.lowerPositionLimit[iq]), float(self.model.upperPositionLimit[iq])
            if nq == 1 and np.isfinite(lo) and np.isfinite(hi) and lo < hi:
                span_max = (1 + POSITION_LIMIT_MARGIN_FRACTION) * (hi - lo) + POSITION_LIMIT_MARGIN
                i_lo, i_hi = int(np.argmin(q[:, k])), int(np.argmax(q[:, k]))
                if not q[i_hi, k] - q[i_lo, k] <= span_max:
                    raise DataError(f"{source}: joint {k + 1} ('{name}') moves over {q[i_hi, k] - q[i_lo, k]:.4g} "
                                    f"{unit} (q{k + 1} from {q[i_lo, k]:.4g} at data row {i_lo + 1} to "
                                    f"{q[i_hi, k]:.4g} at row {i_hi + 1}), wider than its URDF limits [{lo:.4g}, "
                                    f"{hi:.4g}] {unit} allow ({span_max:.3g} {unit} with the margin): positions in "
                                    f"another unit (degrees given as rad?)")
            effort = float(self.model.effortLimit[self.model.joints[jid].idx_v])
            if np.isfinite(effort) and effort > 0:
                i = int(np.argmax(np.abs(tau[:, k])))
                if abs(tau[i, k]) > EFFORT_LIMIT_FACTOR * effort:
                    raise DataError(f"{source}: joint {k + 1} ('{name}') reaches tau{k + 1} = {tau[i, k]:.4g} {force} "
                                    f"(data row {i + 1}), {abs(tau[i, k]) / effort:.3g} times its URDF effort limit "
                                    f"{effort:g} {force} (credible: {EFFORT_LIMIT_FACTOR:g} times): torques in another "
                                    f"unit (mN m given as N m?)")

    # -- dynamics ------------------------------------------------------------------------------
    def rnea(self, q_rad, dq_rad_s, ddq_rad_s2) -> np.ndarray:
        """(N, n) joint torques [N m] of the URDF's rigid-body model."""
        q = self._check(q_rad)
        dq, ddq = np.atleast_2d(dq_rad_s), np.atleast_2d(ddq_rad_s2)
        out = np.empty((q.shape[0], self.n))
        for i in range(q.shape[0]):
            out[i] = pin.rnea(self.model, self.data, self.config(q[i]), dq[i], ddq[i])
        return out

    def standard_parameters(self) -> np.ndarray:
        """(10 nb,) URDF inertial parameters in Pinocchio's ordering (module doc)."""
        return np.concatenate([self.model.inertias[i].toDynamicParameters() for i in range(1, self.model.njoints)])

    def standard_names(self) -> list[str]:
        return [f"{k}[{jn}]" for jn in self.joint_names for k in PARAM_KINDS]

    def regressor(self, q_rad, dq_rad_s, ddq_rad_s2) -> np.ndarray:
        """(N, n, 10 nb) joint torque regressor: tau = Y @ pi."""
        q = self._check(q_rad)
        Y = np.empty((q.shape[0], self.n, 10 * self.n))
        for i in range(q.shape[0]):
            Y[i] = pin.computeJointTorqueRegressor(self.model, self.data, self.config(q[i]), dq_rad_s[i], ddq_rad_s2[i])
        return Y

    def base_parameters(self, n_samples: int = 100, seed: int = 0, tol: float = 1e-8) -> BaseParameters:
        """Base parameters from a pivoted QR of the regressor on random samples (module doc).

        Samples: q uniform within the joint limits (or [-pi, pi] rad where unbounded), dq ~ N(0, 2 rad/s),
        ddq ~ N(0, 5 rad/s^2). Column j is dependent if |R_jj| <= tol * |R_00|.

        This is deliberately not :func:`veloce_pin.robot.kinematics.random_reachable_states` (the package's
        sampler of VELOCE's Cartesian states): a serial or tree URDF robot has no closed chain, every joint
        vector within the limits is a valid configuration, and the rank of the regressor only needs
        generic (random) joint states, so they are drawn directly in joint space.
        """
        if self._base is not None:
            return self._base
        rng = np.random.default_rng(seed)
        lo = np.empty(self.n)
        hi = np.empty(self.n)
        for k, (iq, nq) in enumerate(self._qmap):
            a, b = self.model.lowerPositionLimit[iq], self.model.upperPositionLimit[iq]
            ok = nq == 1 and np.isfinite(a) and np.isfinite(b) and b > a and b - a < 100
            lo[k], hi[k] = (a, b) if ok else (-np.pi, np.pi)
        q = lo + (hi - lo) * rng.random((n_samples, self.n))
        dq = 2.0 * rng.standard_normal((n_samples, self.n))
        ddq = 5.0 * rng.standard_normal((n_samples, self.n))
        W = self.regressor(q, dq, ddq).reshape(-1, 10 * self.n)
        _, R, P = qr(W, mode="economic", pivoting=True)
        dR = np.abs(np.diag(R))
        r = int(np.sum(dR > tol * dR[0]))
        indep, dep = P[:r], P[r:]
        K = np.linalg.solve(R[:r, :r], R[:r, r:])
        K[np.abs(K) < 1e-10] = 0.0
        order = np.argsort(indep)  # keep the standard ordering for readability
        indep, K = indep[order], K[order]
        std_names = self.standard_names()
        pi0 = self.standard_parameters()
        names, units, expr, positive = [], [], [], []
        for a in range(r):
            names.append(f"beta{a + 1:02d}:{std_names[indep[a]]}")
            units.append(PARAM_UNITS[indep[a] % 10])
            terms = [std_names[indep[a]]]
            pos = PARAM_KINDS[indep[a] % 10] in _POSITIVE_KINDS
            for b in np.flatnonzero(K[a]):
                c = K[a, b]
                terms.append(f"{'+' if c > 0 else '-'} {abs(c):.6g} {std_names[dep[b]]}")
                pos = pos and c > 0 and PARAM_KINDS[dep[b] % 10] in _POSITIVE_KINDS
            expr.append(" ".join(terms))
            positive.append(pos)
        beta0 = pi0[indep] + K @ pi0[dep]
        B = np.zeros((r, 10 * self.n))
        B[np.arange(r), indep] = 1.0
        B[:, dep] = K
        self._base = BaseParameters(tuple(int(i) for i in indep), B, tuple(expr), tuple(names), tuple(units),
                                    tuple(std_names), beta_nominal=beta0, positive=np.array(positive))
        return self._base

    def _evaluate(self, sig: Signals):
        """rnea and base regressor on ``sig``, computed once per sample and cached."""
        if self._cache_key is sig:
            return self._cache
        q = self._check(sig.q_rad)
        bp = self.base_parameters()
        N = q.shape[0]
        tau = np.empty((N, self.n))
        Yb = np.empty((N, self.n, bp.n_base))
        m, d = self.model, self.data
        for i in range(N):
            qc = self.config(q[i])
            Y = np.reshape(pin.computeJointTorqueRegressor(m, d, qc, sig.dq_rad_s[i], sig.ddq_rad_s2[i]), (m.nv, -1))
            Yb[i] = Y[:, bp.indep]
            tau[i] = pin.rnea(m, d, qc, sig.dq_rad_s[i], sig.ddq_rad_s2[i])
        self._cache_key, self._cache = sig, (tau, Yb)
        return self._cache

    # -- NominalModel protocol ------------------------------------------------------------------
    def nominal_torque(self, sig: Signals) -> np.ndarray:
        """(N, n) rnea torque [N m] on the filtered signals."""
        return self._evaluate(sig)[0]

    def tilt_gravity_torques(self, sig: Signals) -> np.ndarray:
        """(N, n, 2) generalized gravity torques [N m] of the URDF links under |g| e_1 and |g| e_2, the unit vectors
        perpendicular to the URDF's gravity (module doc, ``gravity_direction``); computed once per signals."""
        if self._tilt_key is sig:
            return self._tilt
        q = self._check(sig.q_rad)
        g = np.asarray(self.model.gravity.linear, dtype=float)
        g_norm = float(np.linalg.norm(g))
        if g_norm == 0:
            raise ModelError(f"{self.urdf_path.name}: the model has no gravity; a gravity direction is undefined")
        u = g / g_norm  # downward unit vector
        a = np.eye(3)[0] if abs(u[0]) < 0.9 else np.eye(3)[1]
        e1 = a - (a @ u) * u
        e1 /= np.linalg.norm(e1)
        fields = []
        for e in (e1, np.cross(e1, u)):  # base x, y for g along -z
            m = pin.Model(self.model)  # a copy: the built model is never written
            m.gravity.linear = g_norm * e
            fields.append((m, m.createData()))
        out = np.empty((q.shape[0], self.n, 2))
        for i in range(q.shape[0]):
            qc = self.config(q[i])
            for k, (m, d) in enumerate(fields):
                out[i, :, k] = pin.computeGeneralizedGravity(m, d, qc)
        self._tilt_key, self._tilt = sig, out
        return out

    def model_effects(self) -> list[Effect]:
        """Model-specific candidate effects: ``rigid_body_parameters`` and ``gravity_direction``."""
        return [RigidBodyParameters(self), GravityDirection(self)]

    def describe(self) -> str:
        return f"URDF {self.urdf_path} (Pinocchio rnea), joints {', '.join(self.joint_names)}"


class RigidBodyParameters(Effect):
    """Errors of the URDF link inertial parameters, as base parameters delta_beta (module doc)."""

    name = "rigid_body_parameters"
    per_joint = False

    def __init__(self, model: UrdfModel):
        self.model = model
        bp = model.base_parameters()
        self.base = bp
        self.param_names = tuple(bp.names)
        self.param_units = tuple(bp.units)
        self.hyper = {}
        self.meaning = (f"errors in the link inertial parameters (masses, centres of mass, inertias) of the URDF, "
                        f"identified as {bp.n_base} base-parameter corrections delta_beta")

    def block(self, sig: Signals) -> np.ndarray:
        return self.model._evaluate(sig)[1]

    def flags(self, values, stderr, joint=None) -> list[str]:
        out = []
        beta = self.base.beta_nominal + values
        for a in np.flatnonzero(self.base.positive & (beta <= 0)):
            out.append(f"rigid_body_parameters: {self.base.names[a]} = {beta[a]:.4g} {self.base.units[a]} "
                       f"(URDF {self.base.beta_nominal[a]:.4g} + delta {values[a]:.4g} +- {stderr[a]:.2g}) <= 0, but "
                       f"it is a positive combination of masses / diagonal inertias: {self.base.expressions[a]}")
        return out


#: Largest |gamma| [rad] of a :class:`GravityDirection` tilt angle. ASSUMED: the effect is the first-order
#: (small-angle) expansion of a turned gravity vector, whose neglected terms are about gamma^2 / 2 of the gravity
#: torque: 2 % at 0.2 rad (11.5 deg), while a robot base is mounted level within a few degrees; beyond it the linear
#: model is no tilt any more (a larger fitted value is flagged, so no model file holds it).
MAX_GRAVITY_TILT_RAD = 0.2


class GravityDirection(Effect):
    """A tilt of the gravity vector in the base frame (module doc): delta tau = sum_k gamma_k g(q; |g| e_k)."""

    name = "gravity_direction"
    per_joint = False
    param_names = ("gamma_1", "gamma_2")
    param_units = ("rad", "rad")

    def __init__(self, model: UrdfModel):
        self.model = model
        self.hyper = {}
        self.meaning = ("gravity direction error (base not level, or the base frame rotated from the mounting): "
                        "small tilt angles gamma_1, gamma_2 of the gravity vector toward the two axes perpendicular "
                        "to the URDF's gravity (the base x and y axes for g along -z)")

    def block(self, sig: Signals) -> np.ndarray:
        return self.model.tilt_gravity_torques(sig)

    def flags(self, values, stderr, joint=None) -> list[str]:
        return [f"gravity_direction: {name} = {v:.4g} rad is beyond the small angles of the first-order tilt model "
                f"(|gamma| <= {MAX_GRAVITY_TILT_RAD:g} rad)"
                for name, v in zip(self.param_names, np.asarray(values, dtype=float))
                if not abs(v) <= MAX_GRAVITY_TILT_RAD]


__all__ = ["UrdfModel", "RigidBodyParameters", "GravityDirection", "BaseParameters", "example_robot_data_dir",
           "resolve_urdf", "check_urdf", "PARAM_KINDS", "PARAM_UNITS", "POSITION_LIMIT_MARGIN_FRACTION",
           "POSITION_LIMIT_MARGIN", "EFFORT_LIMIT_FACTOR", "MAX_GRAVITY_TILT_RAD"]
