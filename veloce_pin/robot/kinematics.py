"""VELOCE kinematics (Sec. II-B): closed-form IK, Newton FK, the inverse Jacobian J_m of eq. (1).

Frames and conventions (base frame: z up, gravity along -z, origin at the centre of the circle
of actuator axes):

* chain i (1..4) has azimuth theta_i; ``u_i = (cos theta_i, sin theta_i, 0)`` points outward,
  ``t_i = e_z x u_i`` is the direction of the actuator axis, through ``B_i = R u_i``;
* the rear arm turns by q_i about t_i; q_i > 0 raises it (so that eq. (4) reads
  +m_a r_a g cos q): elbow ``E_i = B_i + L_a (cos q_i u_i + sin q_i e_z)``;
* X = [x, y, z, alpha]: (x, y, z) [m] is the centre of the upper plate half, alpha [rad] the tool
  rotation. Both halves stay level and do not turn (the parallelograms hold them); the lower half
  sits at ``p + (-e0 + k alpha) e_z`` with k = lead / (2 pi) (the screw) and e0 the offset;
* chain i's parallelogram lower edge is centred at ``P_i = p_half(i) + r_p u_i``; both rods of a
  parallelogram satisfy the same equation ``|P_i - E_i| = L_f``.

All functions broadcast over leading dimensions: X of shape (..., 4) gives q of shape (..., 4).
"""

from __future__ import annotations

import numpy as np

from veloce_pin.arguments import real_array
from veloce_pin.exceptions import ArgumentError, ConvergenceError, UnreachablePoseError
from veloce_pin.params import VeloceParams

__all__ = ["chain_frames", "attachment_points", "elbow_points", "inverse_kinematics", "inverse_jacobian",
           "joint_motion", "forward_kinematics", "home_pose", "condition_number", "is_near_singular",
           "forward_kinematics_batch", "forward_kinematics_path", "cartesian_motion", "random_reachable_states",
           "reachable_rows"]

E_Z = np.array([0.0, 0.0, 1.0])


def chain_frames(p: VeloceParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(u, t, B): outward unit vectors u_i, axis directions t_i, axis points B_i [m]; each (4, 3)."""
    def build():
        th = np.deg2rad(p.geometry.actuator_azimuth_deg)
        u = np.stack([np.cos(th), np.sin(th), np.zeros(4)], axis=1)
        t = np.cross(E_Z, u)
        out = (u, t, p.geometry.base_radius_m * u)
        for a in out:
            a.setflags(write=False)
        return out
    return p.cached("chain_frames", build)


def _selector(p: VeloceParams) -> np.ndarray:
    """S_i (4, 3, 4): dP_i/dX. Rows of the lower-half chains have k in the (z, alpha) slot."""
    def build():
        S = np.zeros((4, 3, 4))
        S[:, :, :3] = np.eye(3)
        S[p.lower_half_mask, 2, 3] = p.screw_k_m_rad
        S.setflags(write=False)
        return S
    return p.cached("selector", build)


def attachment_points(p: VeloceParams, X: np.ndarray) -> np.ndarray:
    """P_i [m], shape (..., 4, 3): centres of the parallelograms' lower edges for pose X."""
    X = np.asarray(X, dtype=float)
    u, _, _ = chain_frames(p)
    g = p.geometry
    pos = X[..., None, :3] + g.plate_radius_m * u  # (..., 4, 3)
    dz = (-g.plate_half_offset_m + p.screw_k_m_rad * X[..., 3])[..., None]  # (..., 1)
    pos = pos.copy()
    pos[..., 2] = pos[..., 2] + np.where(p.lower_half_mask, dz, 0.0)
    return pos


def elbow_points(p: VeloceParams, q: np.ndarray) -> np.ndarray:
    """E_i [m], shape (..., 4, 3): centres of the parallelograms' upper edges for joint angles q."""
    q = np.asarray(q, dtype=float)
    u, _, B = chain_frames(p)
    La = p.geometry.rear_arm_length_m
    return B + La * (np.cos(q)[..., None] * u + np.sin(q)[..., None] * E_Z)


def _elbow_derivs(p: VeloceParams, q: np.ndarray):
    """dE/dq and d2E/dq2, each (..., 4, 3)."""
    u, _, _ = chain_frames(p)
    La = p.geometry.rear_arm_length_m
    c, s = np.cos(q)[..., None], np.sin(q)[..., None]
    return La * (-s * u + c * E_Z), -La * (c * u + s * E_Z)


def as_states(name: str, a, like: np.ndarray | None = None, finite: bool = True) -> np.ndarray:
    """``a`` as a float array (..., 4) of 4-component states named ``name`` (X [m, m, m, rad], q [rad] and their
    rates), of the shape of ``like`` when given, finite when ``finite``: else one :class:`ArgumentError` naming it
    (numpy's own errors on a string, a mapping, a scalar or a mismatched shape name no argument)."""
    arr = real_array(name, a, unit="m, m, m, rad or rad, and their rates")
    if arr.ndim == 0 or arr.shape[-1] != 4:
        raise ArgumentError(f"{name} must have 4 components per state, shape (..., 4), got shape {arr.shape}")
    if like is not None and arr.shape != like.shape:
        raise ArgumentError(f"{name} has shape {arr.shape}, the states it goes with {like.shape}")
    if finite and not np.all(np.isfinite(arr)):
        raise ArgumentError(f"{name} contains NaN or inf: states must be finite")
    return arr


def inverse_kinematics(p: VeloceParams, X: np.ndarray) -> np.ndarray:
    """Closed-form IK: q [rad] (..., 4) for X = [x, y, z, alpha] (..., 4) (elbows out).

    For chain i, with D = P_i - B_i, a = D.u_i, b = D.e_z, c = D.t_i, the rod equation
    |P_i - E_i|^2 = L_f^2 becomes a cos q + b sin q = K, K = (|D|^2 + L_a^2 - L_f^2) / (2 L_a),
    so q = atan2(b, a) + acos(K / sqrt(a^2 + b^2)).
    Raises :class:`UnreachablePoseError` naming the chain when |K| > sqrt(a^2 + b^2).
    """
    X = as_states("X", X, finite=False)
    if not np.all(np.isfinite(X)):
        raise UnreachablePoseError("pose X contains NaN or inf")
    u, t, B = chain_frames(p)
    g = p.geometry
    D = attachment_points(p, X) - B
    a = np.sum(D * u, axis=-1)
    b = D[..., 2]
    K = (np.sum(D * D, axis=-1) + g.rear_arm_length_m ** 2 - g.forearm_length_m ** 2) / (2 * g.rear_arm_length_m)
    rho = np.hypot(a, b)
    ratio = K / rho
    bad = np.abs(ratio) > 1.0
    if np.any(bad):
        idx = np.argwhere(bad)[0]
        chain = int(idx[-1]) + 1
        raise UnreachablePoseError(
            f"pose X = {np.round(np.atleast_2d(X)[tuple(idx[:-1])] if X.ndim > 1 else X, 6).tolist()} is unreachable "
            f"for chain {chain}: the forearm (L_f = {g.forearm_length_m} m) cannot reach the plate "
            f"(|K|/rho = {abs(ratio[tuple(idx)]):.4f} > 1)")
    return np.arctan2(b, a) + np.arccos(ratio)


def reachable_rows(p: VeloceParams, X: np.ndarray, source: str) -> np.ndarray:
    """:func:`inverse_kinematics` of the rows X (N, 4) of a file ``source``: q [rad] (N, 4), or an
    :class:`UnreachablePoseError` naming the file and the first unreachable data row (1-based)."""
    try:
        return inverse_kinematics(p, X)
    except UnreachablePoseError:
        for k, x in enumerate(np.asarray(X, dtype=float), start=1):
            try:
                inverse_kinematics(p, x)
            except UnreachablePoseError as exc:
                raise UnreachablePoseError(f"{source}: data row {k} (columns x_m..alpha_rad): {exc}") from None
        raise


def inverse_jacobian(p: VeloceParams, X: np.ndarray, q: np.ndarray | None = None) -> np.ndarray:
    """J_m of eq. (1), q' = J_m X', shape (..., 4, 4) [rad/m in columns x, y, z; rad/rad in alpha].

    Row i: J_i = w_i^T S_i / (w_i . E'_i), with w_i = P_i - E_i and S_i = dP_i/dX.
    """
    q = inverse_kinematics(p, X) if q is None else as_states("q", q)
    w = attachment_points(p, X) - elbow_points(p, q)
    dE, _ = _elbow_derivs(p, q)
    s = np.sum(w * dE, axis=-1)  # (..., 4)
    rows = np.einsum("...ik,ikj->...ij", w, _selector(p))
    return rows / s[..., None]


def joint_motion(p: VeloceParams, X, Xd, Xdd):
    """(q, q', q'', J_m, J_m') from a Cartesian reference (X, X', X''), closed form (no iteration).

    Differentiating w_i . P'_i = (w_i . E'_i) q'_i once more gives
    q''_i = [w'_i . P'_i + w_i . P''_i - (w'_i . E'_i + w_i . E''_i q'_i) q'_i] / (w_i . E'_i),
    with w'_i = P'_i - E'_i q'_i; and J_m' row i = (w'^T S_i - J_i s'_i) / s_i, s'_i = w'_i.E'_i + w_i.E''_i q'_i.
    Units: q [rad], q' [rad/s], q'' [rad/s^2]; J_m' [rad/(m s)] and [1/s].
    """
    X = as_states("X", X, finite=False)  # a non-finite pose: inverse_kinematics' UnreachablePoseError
    Xd, Xdd = as_states("Xd", Xd, X), as_states("Xdd", Xdd, X)
    q = inverse_kinematics(p, X)
    S = _selector(p)
    w = attachment_points(p, X) - elbow_points(p, q)
    dE, ddE = _elbow_derivs(p, q)
    s = np.sum(w * dE, axis=-1)
    rows = np.einsum("...ik,ikj->...ij", w, S)
    J = rows / s[..., None]
    qd = np.einsum("...ij,...j->...i", J, Xd)
    Pd = np.einsum("ikj,...j->...ik", S, Xd)
    Pdd = np.einsum("ikj,...j->...ik", S, Xdd)
    wd = Pd - dE * qd[..., None]
    sd = np.sum(wd * dE, axis=-1) + np.sum(w * ddE, axis=-1) * qd
    qdd = (np.sum(wd * Pd, axis=-1) + np.sum(w * Pdd, axis=-1) - sd * qd) / s
    Jd = (np.einsum("...ik,ikj->...ij", wd, S) - J * sd[..., None]) / s[..., None]
    return q, qd, qdd, J, Jd


def forward_kinematics(p: VeloceParams, q: np.ndarray, X0: np.ndarray | None = None, *,
                       tol_m: float = 1e-13, max_iter: int = 50) -> np.ndarray:
    """Forward kinematics q [rad] (4,) -> X (4,) by Newton on the 4 rod equations.

    f_i(X) = |P_i(X) - E_i(q_i)|^2 - L_f^2 = 0, df_i/dX = 2 w_i^T S_i. Starts from X0 (default:
    the reference home pose); raises :class:`ConvergenceError` when |f| does not fall below
    ``tol_m`` [m^2 ... scaled as m] within ``max_iter`` iterations or the Jacobian is singular.
    """
    q = as_states("q", q)
    if q.shape != (4,):
        raise ArgumentError(f"q must be 4 finite joint angles [rad], got {q!r}")
    X = home_pose(p) if X0 is None else np.array(as_states("X0", X0, q), dtype=float)
    if not max_iter >= 1:
        raise ArgumentError(f"max_iter must be >= 1, got {max_iter}")
    E = elbow_points(p, q)
    S = _selector(p)
    Lf = p.geometry.forearm_length_m
    res = np.inf
    for it in range(max_iter):
        w = attachment_points(p, X) - E
        f = np.sum(w * w, axis=-1) - Lf ** 2
        res = np.max(np.abs(f)) / (2 * Lf)  # ~ length error [m]
        if res < tol_m:
            return X
        A = 2 * np.einsum("ik,ikj->ij", w, S)
        try:
            step = np.linalg.solve(A, f)
        except np.linalg.LinAlgError:
            raise ConvergenceError(f"forward kinematics: singular Jacobian at iteration {it} "
                                   f"for q = {q.tolist()}") from None
        # damped step: never more than 5 cm / 0.5 rad at once
        scale = max(1.0, np.max(np.abs(step[:3])) / 0.05, abs(step[3]) / 0.5)
        X = X - step / scale
        if not np.all(np.isfinite(X)):
            break
    raise ConvergenceError(f"forward kinematics did not converge for q = {q.tolist()} rad (residual {res:.3g} m "
                           f"after {max_iter} iterations)")


def home_pose(p: VeloceParams) -> np.ndarray:
    """A well-conditioned pose in the middle of the workspace [m, m, m, rad] (used as FK start).

    Height ASSUMED: z = -0.55 m, where the rods make about 60 deg with the horizontal for the
    default geometry; it scales with L_a + L_f for other geometries.
    """
    g = p.geometry
    return np.array([0.0, 0.0, -0.55 * (g.rear_arm_length_m + g.forearm_length_m), 0.0])


def condition_number(p: VeloceParams, X: np.ndarray) -> np.ndarray:
    """2-norm condition number of J_m with alpha expressed as the screw height k alpha [m].

    J_m mixes rad/m and rad/rad; scaling the alpha column by 1/k makes it homogeneous
    (all columns rad/m). Large values (> ~1e3) mean a near-singular pose.
    """
    J = inverse_jacobian(p, X)
    Jh = J.copy()
    Jh[..., :, 3] /= p.screw_k_m_rad
    return np.linalg.cond(Jh)


def is_near_singular(p: VeloceParams, X: np.ndarray, cond_max: float = 1e3) -> np.ndarray:
    """True where :func:`condition_number` exceeds ``cond_max``."""
    return condition_number(p, X) > cond_max


def forward_kinematics_batch(p: VeloceParams, q: np.ndarray, X0: np.ndarray, *, tol_m: float = 1e-12,
                             max_iter: int = 30) -> np.ndarray:
    """Vectorised Newton FK for many samples at once: q (N, 4) [rad], initial guesses X0 (N, 4).

    Same equations as :func:`forward_kinematics`; meant for guesses close to the solution (e.g. the
    reference pose of a tracking run). Raises :class:`ConvergenceError` naming the first sample
    that did not converge.
    """
    q = np.atleast_2d(as_states("q", q))
    X0 = as_states("X0", X0)
    if X0.shape not in (q.shape, (4,)):
        raise ArgumentError(f"X0 has shape {X0.shape}: one guess (4,) or one per sample {q.shape}")
    if not max_iter >= 1:
        raise ArgumentError(f"max_iter must be >= 1, got {max_iter}")
    X = np.array(np.broadcast_to(X0, q.shape), dtype=float)
    E = elbow_points(p, q)
    S = _selector(p)
    Lf = p.geometry.forearm_length_m
    for _ in range(max_iter):
        w = attachment_points(p, X) - E
        f = np.sum(w * w, axis=-1) - Lf ** 2
        res = np.max(np.abs(f), axis=-1) / (2 * Lf)
        if np.all(res < tol_m):
            return X
        A = 2 * np.einsum("nik,ikj->nij", w, S)
        step = np.linalg.solve(A, f[..., None])[..., 0]
        scale = np.maximum(1.0, np.maximum(np.max(np.abs(step[:, :3]), axis=1) / 0.05, np.abs(step[:, 3]) / 0.5))
        X = X - step / scale[:, None]
    bad = int(np.argmax(~(res < tol_m)))
    raise ConvergenceError(f"forward kinematics did not converge for sample {bad} (q = {q[bad].tolist()} rad, "
                           f"residual {res[bad]:.3g} m)")


def forward_kinematics_path(p: VeloceParams, q: np.ndarray, X0: np.ndarray | None = None) -> np.ndarray:
    """FK along a joint path q (N, 4) [rad] -> X (N, 4).

    ``X0`` may be one pose (4,) (each sample then warm-starts from the previous solution) or
    guesses for every sample (N, 4) (then one vectorised Newton solve, :func:`forward_kinematics_batch`).
    """
    q = np.asarray(q, dtype=float)
    if X0 is not None and np.ndim(X0) == 2:
        return forward_kinematics_batch(p, q, X0)
    X = np.empty_like(q)
    guess = home_pose(p) if X0 is None else np.asarray(X0, dtype=float)
    for i, qi in enumerate(q):
        guess = forward_kinematics(p, qi, guess, tol_m=1e-12)
        X[i] = guess
    return X


def cartesian_motion(p: VeloceParams, q, qd, qdd, X0: np.ndarray | None = None):
    """(X, X', X'') from joint motion (q, q', q'') (N, 4): FK, X' = J_m^-1 q', X'' = J_m^-1 (q'' - J_m' X').

    The inverse of :func:`joint_motion` (used to evaluate the Cartesian-form models on measured data).
    """
    q = np.atleast_2d(as_states("q", q))
    qd, qdd = np.atleast_2d(as_states("qd", qd)), np.atleast_2d(as_states("qdd", qdd))
    if not qd.shape == qdd.shape == q.shape:
        raise ArgumentError(f"q, qd, qdd must have one shape (N, 4), got {q.shape}, {qd.shape}, {qdd.shape}")
    X = forward_kinematics_path(p, q, X0)
    J = inverse_jacobian(p, X, q)
    Xd = np.linalg.solve(J, qd[..., None])[..., 0]
    _, _, _, J, Jd = joint_motion(p, X, Xd, np.zeros_like(X))
    Xdd = np.linalg.solve(J, (qdd - np.einsum("nij,nj->ni", Jd, Xd))[..., None])[..., 0]
    return X, Xd, Xdd


def random_reachable_states(p: VeloceParams, n: int, seed: int = 0, *, box_m: float = 0.1, alpha_rad: float = 0.5,
                            speed_m_s: float = 1.0, alpha_rate_rad_s: float = 1.0, acc_m_s2: float = 10.0,
                            alpha_acc_rad_s2: float = 10.0, cond_max: float = 50.0):
    """(X, X', X''), each (n, 4): random reachable, well-conditioned Cartesian states around :func:`home_pose`.

    X uniform in home_pose +- [box_m, box_m, box_m, alpha_rad] [m, rad], drawn in batches and kept
    when the IK is real and :func:`condition_number` < ``cond_max``; X' and X'' normal per component
    with standard deviations ``speed_m_s`` [m/s] (x, y, z) / ``alpha_rate_rad_s`` [rad/s] and
    ``acc_m_s2`` [m/s^2] / ``alpha_acc_rad_s2`` [rad/s^2]. Used by the tests, the model comparison
    and the identification (the one sampler of the package).
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ArgumentError(f"n must be a count of states (an integer >= 0), got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ArgumentError(f"seed must be an integer >= 0, got {seed!r}")
    spreads = {"box_m": box_m, "alpha_rad": alpha_rad, "speed_m_s": speed_m_s, "alpha_rate_rad_s": alpha_rate_rad_s,
               "acc_m_s2": acc_m_s2, "alpha_acc_rad_s2": alpha_acc_rad_s2, "cond_max": cond_max}
    for name, v in spreads.items():
        if not (isinstance(v, (int, float, np.floating, np.integer)) and np.isfinite(v) and v >= 0):
            raise ArgumentError(f"{name} must be a finite number >= 0, got {v!r}")
    rng = np.random.default_rng(seed)
    half = np.array([box_m, box_m, box_m, alpha_rad])
    keep = np.empty((0, 4))
    draws = 0
    while keep.shape[0] < n:
        draws += 2 * n
        if draws > 200 * n + 1000:
            raise UnreachablePoseError(f"random_reachable_states: only {keep.shape[0]} of {n} reachable poses in "
                                       f"{draws} draws "
                                       f"(box {box_m} m, alpha {alpha_rad} rad, cond_max {cond_max})")
        X = home_pose(p) + rng.uniform(-1.0, 1.0, (2 * n, 4)) * half
        try:
            inverse_kinematics(p, X)  # the whole batch at once (raises if any is unreachable)
        except UnreachablePoseError:
            ok = np.ones(len(X), dtype=bool)
            for i, x in enumerate(X):
                try:
                    inverse_kinematics(p, x)
                except UnreachablePoseError:
                    ok[i] = False
            X = X[ok]
        if len(X):
            X = X[condition_number(p, X) < cond_max]
        keep = np.vstack([keep, X])
    Xd = rng.standard_normal((n, 4)) * [speed_m_s, speed_m_s, speed_m_s, alpha_rate_rad_s]
    Xdd = rng.standard_normal((n, 4)) * [acc_m_s2, acc_m_s2, acc_m_s2, alpha_acc_rad_s2]
    return keep[:n], Xd, Xdd
