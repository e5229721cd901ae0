"""Can a log support an identification or a diagnosis? Checks run before any fit, each with its bound.

A fit on a log that does not excite the model returns numbers with tiny standard errors that mean nothing
(a log at rest "identifies" any payload: the regressor's velocity and acceleration columns are zero and the
gravity column is constant, so the least squares fit the noise). These checks refuse such data with one
line naming the joint and the bound (:class:`veloce_pin.exceptions.DataError`):

* the joint count must match the model's (:data:`n_joints` argument);
* at least :data:`MIN_SAMPLES` samples in every segment (a run between time gaps), and more than one filter
  window (a local-polynomial filter of window ``window_s`` needs ``degree + 1`` samples in every window,
  :func:`veloce_pin.measurement.filtering.window_bounds`, and samples outside the trimmed ends);
* every torque within :data:`MAX_ABS_TORQUE_NM` and every position within :data:`MAX_ABS_POSITION`: beyond
  them the values are a unit or scaling error, and their squares overflow double precision in the normal
  equations (|tau|^2 > 1e308 for |tau| > 1e154); no position jumps between two samples of a segment faster than
  :data:`MAX_JOINT_SPEED_RAD_S` (a glitch, a wrapped or reset encoder: it would pass for an enormous acceleration);
* motion: the peak-to-peak position of a joint above :data:`MIN_JOINT_RANGE_RAD` counts it as moving;
  ``require="any"`` (a model can be compared on the joints that move), ``"scored"`` (diagnosis: one of the
  scored joints, ``Log.scored_joints``, moves, else there is nothing to tell effects apart on; a scored joint at rest
  among moving ones is handled by the diagnosis), ``"all"`` (identification of per-joint friction: a joint that never
  moves has no velocity to fit) or ``"none"`` (a written model applied to a log, which may be at rest);
* torque: a moving joint's torque is not the same value at every sample (a channel that recorded nothing; only the
  scored joints, ``Log.scored_joints``, are checked: an unscored joint, e.g. a torso without a torque sensor, may
  have none), and not every torque of the log is zero; a measured velocity likewise varies on a moving joint;
* a measured velocity is on the scale of the positions' time derivative: per moving joint, the scale
  s = sum(v^2) / sum(v d) of the logged velocity v against the finite difference d of the positions (central, within
  each segment; s is the inverse of the least-squares slope of d on v, so the noise the differencing adds to d
  averages out) lies in [:data:`MIN_VELOCITY_SCALE`, :data:`MAX_VELOCITY_SCALE`]. A scale check, not a sample by
  sample one: a filtered or slightly delayed velocity keeps s near 1, a velocity in another unit (deg/s against rad,
  rad/s against degrees), another joint's channel or a wrong sign does not.
"""

from __future__ import annotations

import numpy as np

from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.measurement.filtering import window_bounds

__all__ = ["MIN_SAMPLES", "MAX_ABS_TORQUE_NM", "MAX_ABS_POSITION", "MAX_JOINT_SPEED_RAD_S", "MIN_JOINT_RANGE_RAD",
           "MIN_VELOCITY_SCALE", "MAX_VELOCITY_SCALE", "velocity_scale", "check_excitation"]

#: fewest samples of a log [-]: a 3rd-degree local polynomial per joint plus held-out data needs a few tens
MIN_SAMPLES = 50

#: largest credible joint torque / force magnitude [N m or N]. ASSUMED bound: no actuator of the robots this
#: toolkit models (VELOCE peak 127 N m, industrial arms a few kN m) comes near it; a larger value is a unit or
#: scaling error, and squared in the normal equations it loses all precision
MAX_ABS_TORQUE_NM = 1e6

#: largest credible joint position magnitude [rad or m]. ASSUMED bound: 1e4 rad is ~1600 turns; beyond it a
#: position is an unwrapped counter in the wrong unit
MAX_ABS_POSITION = 1e4

#: largest credible joint speed between two samples [rad/s or m/s]. ASSUMED bound: ~1900 rpm at a joint's output;
#: no joint of the robots this toolkit models comes near it (VELOCE's direct drives and serial arms stay below
#: ~10 rad/s); a faster jump is a glitch (one sample of another channel), an encoder wrap or reset, not motion
MAX_JOINT_SPEED_RAD_S = 200.0

#: smallest peak-to-peak joint motion that counts as motion [rad]. ASSUMED bound: 10 counts of VELOCE's encoder
#: (5000 pulses/rev x 4 = 20000 counts/rev, 3.1e-4 rad a count); below it the joint is at rest up to quantisation
MIN_JOINT_RANGE_RAD = 10 * 2 * np.pi / 20000

#: band [-] of the scale s of a logged velocity against the finite-difference derivative of the logged positions
#: (module doc). ASSUMPTION: [0.5, 2]: a measured velocity gives s near 1 (the shared real KUKA and Panda logs:
#: README), and a filter or a delay lowers <v, d> by cos(omega delay) only (s = 2 at a phase lag of
#: 60 degrees); a unit error is a factor 57 (deg against rad), 1000 (mrad) or 2 pi (rev), a sign error negative
MIN_VELOCITY_SCALE = 0.5
MAX_VELOCITY_SCALE = 2.0


def velocity_scale(t_s, q, dq, segments=None) -> np.ndarray:
    """(n,) scale s = sum(v^2) / sum(v d) [-] of the logged velocities ``dq`` (N, n) [rad/s] against the central
    finite difference d = dq/dt of the positions ``q`` (N, n) [rad] at the time stamps ``t_s`` (N,) [s], each segment
    (``segments``: (start, stop) sample ranges, None: one) differenced on its own (module doc). 1 for a velocity
    that is the positions' derivative; inf or negative where sum(v d) <= 0."""
    t, q, dq = np.asarray(t_s, dtype=float), np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
    d = np.vstack([np.gradient(q[a:b], t[a:b], axis=0) for a, b in (segments or [(0, t.size)])])
    vv, vd = np.sum(dq * dq, axis=0), np.sum(dq * d, axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(vd > 0, vv / np.where(vd > 0, vd, 1.0), -np.inf)


def check_excitation(log, *, n_joints: int | None = None, window_s: float | None = None, degree: int = 3,
                     require: str = "any", source: str = "log",
                     remedy: str = "widen the window or log faster") -> None:
    """Raise :class:`DataError` if ``log`` cannot support a fit (module doc); return None if it can.

    ``log``: a :class:`veloce_pin.measurement.logs.Log` (``t_s`` [s], ``q_rad`` (N, n), ``tau_Nm`` (N, n)).
    ``n_joints``: the model's joint count (None: not checked). ``window_s`` [s]: the filter window the
    caller uses (None: not checked) with its local-polynomial ``degree``; ``remedy`` ends the message of a
    window holding too few samples (what the caller's user can change: a command without a window option says
    so). ``require``: ``"any"``, ``"scored"``, ``"all"`` or ``"none"`` of the joints must move (module doc).
    """
    if require not in ("any", "scored", "all", "none"):
        raise ArgumentError(f"check_excitation: require must be any, scored, all or none, got {require!r}")
    t = np.asarray(log.t_s, dtype=float)
    q = np.asarray(log.q_rad, dtype=float)
    tau = np.asarray(log.tau_Nm, dtype=float)
    if n_joints is not None and q.shape[1] != n_joints:
        raise DataError(f"{source}: the model has {n_joints} joints, the log has {q.shape[1]} joints")
    n = t.size
    if n < MIN_SAMPLES:
        raise DataError(f"{source}: only {n} samples; at least {MIN_SAMPLES} are needed (filter, fit, held-out part)")
    segments = getattr(log, "segments", None) or [(0, n)]
    for k, (a, b) in enumerate(segments, 1):  # each segment (a run between time gaps) is filtered on its own
        if b - a < MIN_SAMPLES:
            raise DataError(f"{source}: segment {k} of {len(segments)} (data rows {a + 1}-{b}, t = {t[a]:.6g}-"
                            f"{t[b - 1]:.6g} s, split from the others by a time gap) has only {b - a} samples; at "
                            f"least {MIN_SAMPLES} are needed (drop it or close the gap)")
    if window_s is not None:
        duration = float(t[-1] - t[0])
        if not np.isfinite(window_s) or window_s <= 0:
            raise DataError(f"{source}: filter window {window_s} s must be a positive number")
        if 3 * window_s >= duration:
            raise DataError(f"{source}: the log lasts {duration:.4g} s, too few samples for the filter window "
                            f"{window_s:.4g} s (needs a duration above 3 windows: both trimmed ends and one inside)")
        for k, (a, b) in enumerate(segments, 1):  # every window must hold the polynomial's samples
            window_bounds(t[a:b], window_s, degree, source if len(segments) == 1 else f"{source}: segment {k}",
                          remedy)
    for name, a, bound, unit in (("tau", tau, MAX_ABS_TORQUE_NM, "N m"), ("q", q, MAX_ABS_POSITION, "rad")):
        if not np.isfinite(a).all():
            j = int(np.argwhere(~np.isfinite(a))[0][1])
            raise DataError(f"{source}: {name}{j + 1} holds a non-finite value")
        peak = np.abs(a).max(axis=0)
        if (peak > bound).any():
            j = int(np.argmax(peak > bound))
            raise DataError(f"{source}: |{name}{j + 1}| reaches {peak[j]:.3g} {unit}, above the credible bound "
                            f"{bound:.0e} {unit} (a unit or scaling error)")
    for k, (a, b) in enumerate(segments):  # a jump no joint can make between two samples of one segment
        with np.errstate(divide="ignore", invalid="ignore"):
            speed = np.abs(np.diff(q[a:b], axis=0)) / np.diff(t[a:b])[:, None]
        if (speed > MAX_JOINT_SPEED_RAD_S).any():
            i, j = (int(x) for x in np.argwhere(speed > MAX_JOINT_SPEED_RAD_S)[0])
            i += a
            raise DataError(f"{source}: q{j + 1} jumps by {q[i + 1, j] - q[i, j]:.4g} rad between data rows {i + 1} "
                            f"and {i + 2} (t = {t[i]:.6g} s): {speed[i - a, j]:.3g} rad/s, above the credible "
                            f"{MAX_JOINT_SPEED_RAD_S:g} rad/s: a glitch, an encoder wrap or reset, not motion")
    if not np.any(tau):
        raise DataError(f"{source}: every torque sample is 0: no torque was recorded")
    moving = np.ptp(q, axis=0) > MIN_JOINT_RANGE_RAD
    scored = np.zeros(q.shape[1], dtype=bool)
    scored[list(getattr(log, "scored_joints", None) or range(q.shape[1]))] = True
    if require == "all" and not moving.all():
        still = ", ".join(str(j + 1) for j in np.flatnonzero(~moving))
        raise DataError(f"{source}: no motion of joint(s) {still} (peak-to-peak position <= "
                        f"{MIN_JOINT_RANGE_RAD:.2g} rad); the log does not excite what is identified")
    if require == "scored" and moving.any() and not moving[scored].any():
        still = ", ".join(str(j + 1) for j in np.flatnonzero(scored))
        raise DataError(f"{source}: no motion of the scored joint(s) {still} (peak-to-peak position <= "
                        f"{MIN_JOINT_RANGE_RAD:.2g} rad): nothing to tell effects apart on; score joints that move "
                        f"(--joints)")
    if require in ("any", "scored") and not moving.any():
        raise DataError(f"{source}: no motion (every joint's peak-to-peak position <= {MIN_JOINT_RANGE_RAD:.2g} "
                        "rad): a log at rest cannot tell any effect from another")
    # a channel that keeps one value while its joint moves recorded nothing: a measured velocity (every joint), a
    # torque (the scored joints)
    dq = getattr(log, "dq_rad_s", None)
    channels = [] if dq is None else [("the measured velocity dq", np.asarray(dq, dtype=float), moving, "rad/s",
                                       "velocity", " (drop the velocity column)")]
    channels.append(("tau", tau, moving & scored, "N m", "torque",
                     " (a moving joint's torque varies with its inertia and friction)"))
    for label, a, rows, unit, what, why in channels:
        flat = rows & (np.ptp(a, axis=0) == 0)
        if flat.any():
            j = int(np.argmax(flat))
            raise DataError(f"{source}: {label}{j + 1} is {float(a[0, j]):.6g} {unit} at every sample while joint "
                            f"{j + 1} moves: no {what} was recorded on it{why}")
    if dq is not None and moving.any():  # the measured velocity's scale against the positions' derivative
        s = velocity_scale(t, q, dq, segments)
        off = moving & ~((s >= MIN_VELOCITY_SCALE) & (s <= MAX_VELOCITY_SCALE))
        if off.any():
            j = int(np.argmax(off))
            what = (f"is {s[j]:.3g} times the time derivative of q{j + 1}" if np.isfinite(s[j]) else
                    f"does not follow the time derivative of q{j + 1} (opposite sign or unrelated)")
            raise DataError(f"{source}: the measured velocity dq{j + 1} {what} (s = sum(v^2)/sum(v d) over the log, "
                            f"d the positions' finite-difference derivative; credible {MIN_VELOCITY_SCALE:g}.."
                            f"{MAX_VELOCITY_SCALE:g}): velocities in another unit than the positions, or another "
                            f"joint's channel")
