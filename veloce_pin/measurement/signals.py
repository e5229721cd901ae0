"""The one signal pipeline: a log -> consistently filtered, trimmed, decimated joint signals.

Every estimator of the package (friction identification of Sec. V-B, base-parameter identification of
eq. (11), the model-discrepancy diagnosis) evaluates its model on the SAME kind of signals, built here
by :func:`prepare_signals`:

1. q_f, q'_f, q''_f: the local polynomial of :func:`veloce_pin.measurement.filtering.local_polynomial`
   (degree ``degree``, window ``window_s`` [s], uniform kernel, on the actual time stamps, zero phase)
   of the measured q [rad]. With ``use_measured_velocity`` and a log that has measured velocities, q'_f
   is the same smoother applied to the measured q' [rad/s] and q''_f the first derivative of that fit.
2. tau_f [N m]: the measured (or commanded) torque through the SAME operator (both sides of
   tau = model(q, q', q'') see the same low-pass). ``torque_timing``: ``"sampled"``, the torque is
   taken at its time stamp; ``"zoh"``, the log holds a command applied by the drive over the
   following period (zero-order hold), so the torque acting around t_k is (tau_k-1 + tau_k) / 2, a
   half-period shift, taken before the filter.
3. Trim: ``trim_s`` [s] cut at both ends (one-sided filter windows there): the samples kept are
   t_0 + trim_s <= t <= t_end - trim_s.
4. Decimation: every ``decimation``-th kept sample (the filtered signals are band-limited).
5. Optionally (``reversal_flags``) ``near_reversal`` (n, joints): a sign change of q'_f within
   +-window/2 of the sample (the filtered torque smears a Coulomb jump over the window while sign(q')
   jumps at once).

The named presets (:data:`PRESETS`) are the settings of the three estimators; any setting can be
overridden by a keyword:

* ``"friction-identification"`` (Sec. V-B step 3, :mod:`veloce_pin.identification.friction`): cubic,
  0.03 s, sampled torque, nothing trimmed or decimated here (the estimator trims and leaves out slow
  samples per joint itself);
* ``"base-identification"`` (:mod:`veloce_pin.identification.base_parameters`): degree 4 (the second
  derivative of a cubic fit attenuates the excitation's highest harmonic and biases every inertia up;
  degree 4 does not), 0.1 s, zero-order-hold torque (the simulated and real drives hold the command),
  one window trimmed, decimated by 10, reversal flags;
* ``"diagnosis"`` (:mod:`veloce_pin.diagnosis.engine`): cubic, 0.05 s, sampled torque (a log of
  measured torques), measured velocities when the log has them, half a window trimmed; q'' from q is the second
  derivative of a degree-4 fit (``acceleration_degree``): the cubic's attenuates a fast path's harmonics
  (by about (omega h)^2 / 80 at half-window h), and the missing M q'' reads as an actuator inertia on every joint,
  while the cubic torque smoother's error is of higher order.

Segments: a log of several runs (:attr:`veloce_pin.measurement.logs.Log.segments`: a pause, a time
reset, or logs joined by :func:`veloce_pin.measurement.logs.concatenate_logs`) goes through steps 1-5
SEPARATELY per segment (each segment trimmed at both of its ends, decimated from its own first kept
sample, reversal flags within it), so no filter window and no derivative spans a seam; the results
are concatenated in time order and ``Signals.segment`` gives each sample's segment. A single-segment
log takes exactly the single-run path.

:func:`prepare_acceleration` gives the q''_f of the same pipeline alone (the same samples and values, the same
errors), without filtering the other signals, for a caller that needs nothing else.

The Cartesian motion X, X', X'' of VELOCE (X = FK(q), needs the robot's kinematics) is not computed
here: :func:`veloce_pin.identification.base_parameters.prepare_signals` fills it with
:meth:`Signals.with_cartesian`.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field, replace

import numpy as np

from veloce_pin.arguments import non_negative
from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.identification.settings import (
    DEFAULT_DECIMATION,
    DEFAULT_DEGREE,
    DEFAULT_WINDOW_S,
    DIAGNOSIS_WINDOW_S,
    FRICTION_WINDOW_S,
    MIN_FILTER_DEGREE,
    TORQUE_TIMINGS,
)
from veloce_pin.measurement.filtering import (
    check_degree,
    check_window_s,
    describe_local_polynomial,
    local_polynomial,
    smooth,
)

__all__ = ["Signals", "PRESETS", "TORQUE_TIMINGS", "prepare_signals", "prepare_acceleration"]


#: Settings of the three estimators (module doc); the identification's numbers are defined in
#: :mod:`veloce_pin.identification.settings`, which the command line reads without importing numpy.
#: ``trim_windows``: the trim in windows (trim_s = trim_windows * window_s unless ``trim_s`` is given);
#: ``min_samples``: fewest samples left after trimming and decimation (0: no check).
PRESETS: dict[str, dict] = {
    "friction-identification": dict(window_s=FRICTION_WINDOW_S, degree=3, torque_timing="sampled",
                                    use_measured_velocity=False, trim_windows=0.0, decimation=1,
                                    reversal_flags=False, min_samples=0),
    "base-identification": dict(window_s=DEFAULT_WINDOW_S, degree=DEFAULT_DEGREE, torque_timing="zoh",
                                use_measured_velocity=False, trim_windows=1.0, decimation=DEFAULT_DECIMATION,
                                reversal_flags=True, min_samples=30),
    "diagnosis": dict(window_s=DIAGNOSIS_WINDOW_S, degree=3, torque_timing="sampled", use_measured_velocity=True,
                      trim_windows=0.5, decimation=1, reversal_flags=False, min_samples=0, acceleration_degree=4),
}


@dataclass(frozen=True)
class Signals:
    """Consistently filtered signals a model and its regressors are evaluated on.

    t_s (N,) [s]; q_rad, dq_rad_s, ddq_rad_s2, tau_Nm: (N, n) in rad, rad/s, rad/s^2, N m, all through
    the same zero-phase filter (module doc). Optional:

    * ``method``: one-line description of the pipeline (for reports);
    * ``tau_nominal_Nm`` (N, n) [N m]: a nominal model torque, set by the diagnosis workflow;
    * ``X``, ``Xd``, ``Xdd`` (N, 4): VELOCE's Cartesian motion (x, y, z [m, m/s, m/s^2], alpha [rad,
      rad/s, rad/s^2]), set by the identification (:meth:`with_cartesian`);
    * ``near_reversal`` (N, n) bool: a sign change of q'_f within +-window/2;
    * ``settings``: the pipeline's settings (window, degree, decimation, trim, sample periods, timing);
    * ``index`` (N,): the indices of these samples in the log;
    * ``segment`` (N,) int: the log segment of each sample (0 for a single-run log; module doc).
    """

    t_s: np.ndarray
    q_rad: np.ndarray
    dq_rad_s: np.ndarray
    ddq_rad_s2: np.ndarray
    tau_Nm: np.ndarray
    method: str = ""
    tau_nominal_Nm: np.ndarray | None = None
    X: np.ndarray | None = None
    Xd: np.ndarray | None = None
    Xdd: np.ndarray | None = None
    near_reversal: np.ndarray | None = None
    settings: dict = field(default_factory=dict)
    index: np.ndarray | None = None
    segment: np.ndarray | None = None

    def with_nominal(self, tau_nominal_Nm: np.ndarray) -> "Signals":
        """The same signals with the nominal model torque ``tau_nominal_Nm`` (N, n) [N m]."""
        return replace(self, tau_nominal_Nm=np.asarray(tau_nominal_Nm, dtype=float))

    def with_cartesian(self, X: np.ndarray, Xd: np.ndarray, Xdd: np.ndarray) -> "Signals":
        """The same signals with VELOCE's Cartesian motion X, X', X'' (N, 4) [m, rad and rates]."""
        return replace(self, X=X, Xd=Xd, Xdd=Xdd)

    @property
    def n_joints(self) -> int:
        return self.q_rad.shape[1]

    @property
    def n_samples(self) -> int:
        return self.t_s.size

    def take(self, idx) -> "Signals":
        """Samples ``idx`` (slice, index or boolean array) as new Signals."""
        def sub(a):
            return None if a is None else a[idx]

        return Signals(self.t_s[idx], self.q_rad[idx], self.dq_rad_s[idx], self.ddq_rad_s2[idx], self.tau_Nm[idx],
                       self.method, sub(self.tau_nominal_Nm), sub(self.X), sub(self.Xd), sub(self.Xdd),
                       sub(self.near_reversal), dict(self.settings), sub(self.index), sub(self.segment))

    @property
    def duration_s(self) -> float:
        """Time covered by these samples [s]: the sum over segments of (last - first time stamp), so a
        pause between runs is not counted as data (e.g. for an effective sample count)."""
        return float(sum(self.t_s[b - 1] - self.t_s[a] for a, b in self.segments if b > a))

    @property
    def segments(self) -> list[tuple[int, int]]:
        """(start, stop) ranges of these samples per segment (consecutive runs of ``segment``)."""
        if self.segment is None or self.segment.size == 0:
            return [(0, self.n_samples)]
        cut = np.flatnonzero(np.diff(self.segment) != 0) + 1
        bounds = [0, *cut.tolist(), self.n_samples]
        return list(zip(bounds[:-1], bounds[1:]))


def _near_reversal(t: np.ndarray, dq: np.ndarray, window_s: float) -> np.ndarray:
    """(N, n) bool: a sign change of ``dq`` within +-window_s/2 of each sample (step 5 of the module doc)."""
    sgn = np.sign(dq)
    flip = np.zeros(dq.shape, dtype=bool)
    flip[1:] = sgn[1:] != sgn[:-1]
    cum = np.vstack([np.zeros((1, flip.shape[1])), np.cumsum(flip, axis=0)])
    lo = np.searchsorted(t, t - 0.5 * window_s, side="left")
    hi = np.searchsorted(t, t + 0.5 * window_s, side="right")
    return (cum[hi] - cum[lo + 1]) > 0


def prepare_signals(log, preset: str = "diagnosis", *, window_s: float | None = None, degree: int | None = None,
                    torque_timing: str | None = None, use_measured_velocity: bool | None = None,
                    trim_s: float | None = None, decimation: int | None = None, reversal_flags: bool | None = None,
                    min_samples: int | None = None, acceleration_degree: int | None = None) -> Signals:
    """Signals of ``log`` (a :class:`veloce_pin.measurement.logs.Log`) by the pipeline of the module doc.

    ``preset``: a key of :data:`PRESETS`; the keywords override its settings (``None``: the preset's).
    ``window_s`` [s] and ``degree`` of the local polynomial; ``torque_timing`` in :data:`TORQUE_TIMINGS`;
    ``use_measured_velocity``: smooth the log's measured q' when it has one; ``trim_s`` [s] cut at both
    ends (default: the preset's number of windows); ``decimation`` >= 1; ``reversal_flags``: fill
    ``near_reversal``; ``min_samples``: raise :class:`DataError` if fewer samples are left (over all
    segments). ``acceleration_degree``: degree of the local fit of q whose 2nd derivative is q'' when q' and q''
    come from q (at least ``degree``; the diagnosis preset's 4, module doc). A log of several segments is processed
    segment by segment (module doc).
    """
    o, trim = _options(preset, window_s=window_s, degree=degree, torque_timing=torque_timing,
                       use_measured_velocity=use_measured_velocity, decimation=decimation,
                       reversal_flags=reversal_flags, min_samples=min_samples, acceleration_degree=acceleration_degree,
                       trim_s=trim_s)
    _check_log(log)
    segments = getattr(log, "segments", None)
    if segments is not None and len(segments) > 1:
        return _prepare_segments(log, segments, o, trim)
    return _prepare_one(log, o, trim)


def prepare_acceleration(log, preset: str = "diagnosis", *, window_s: float | None = None, degree: int | None = None,
                         use_measured_velocity: bool | None = None, trim_s: float | None = None,
                         decimation: int | None = None, min_samples: int | None = None,
                         acceleration_degree: int | None = None) -> np.ndarray:
    """q''_f (N, n) [rad/s^2] of :func:`prepare_signals` with the same arguments (the same samples, the same
    values), without filtering q, tau or, when q'' is the derivative of the smoothed measured velocity, q: for a
    caller that needs the acceleration alone (e.g. a choice of the filter window by the acceleration it gives)."""
    o, trim = _options(preset, window_s=window_s, degree=degree, use_measured_velocity=use_measured_velocity,
                       decimation=decimation, min_samples=min_samples, acceleration_degree=acceleration_degree,
                       trim_s=trim_s)
    _check_log(log)
    segments = getattr(log, "segments", None)
    if segments is not None and len(segments) > 1:
        return np.concatenate(_segment_parts(log, segments, o, trim, _acceleration_one))
    return _acceleration_one(log, o, trim)


def _is_int(value) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _options(preset: str, trim_s: float | None, **overrides) -> tuple[dict, float]:
    """The settings of ``preset`` with the keywords that are not None, checked (one :class:`ArgumentError` line
    naming the keyword, its value and its domain), and the trim [s]."""
    if not isinstance(preset, str) or preset not in PRESETS:
        raise ArgumentError(f"unknown signal preset {preset!r}; use one of {', '.join(PRESETS)}")
    o = dict(PRESETS[preset])
    o.update({k: v for k, v in overrides.items() if v is not None})
    o["window_s"] = check_window_s(o["window_s"])
    o["degree"] = check_degree(o["degree"], low=MIN_FILTER_DEGREE)  # every pipeline takes q''
    if o.get("acceleration_degree") is not None:
        o["acceleration_degree"] = check_degree(o["acceleration_degree"], low=MIN_FILTER_DEGREE,
                                                name="acceleration_degree")
    if not _is_int(o["decimation"]) or o["decimation"] < 1:
        raise ArgumentError(f"decimation must be an integer >= 1 (keep every n-th sample [-]), got {o['decimation']!r}")
    if not _is_int(o["min_samples"]) or o["min_samples"] < 0:
        raise ArgumentError(f"min_samples must be an integer >= 0 [samples], got {o['min_samples']!r}")
    if o["torque_timing"] not in TORQUE_TIMINGS:
        raise ArgumentError(f"unknown torque timing {o['torque_timing']!r}; use one of {', '.join(TORQUE_TIMINGS)}")
    if trim_s is None:
        return o, o["trim_windows"] * o["window_s"]
    if not isinstance(trim_s, numbers.Real):  # one duration, not an array
        raise ArgumentError(f"trim_s must be a finite number >= 0 [s] (cut at both ends), got {trim_s!r}")
    return o, non_negative("trim_s", trim_s, "s")


def _check_log(log) -> None:
    """``log`` has the time stamps, positions and torques of a :class:`~veloce_pin.measurement.logs.Log` (else one
    :class:`ArgumentError` line)."""
    if not all(hasattr(log, a) for a in ("t_s", "q_rad", "tau_Nm")):
        raise ArgumentError(f"log must be a veloce_pin Log (veloce_pin.load_log(path) reads one), got "
                            f"{type(log).__name__}")


def _segment_parts(log, segments, o: dict, trim: float, one) -> list:
    """``one(segment_log, o, trim)`` per segment of ``log`` (a failing segment named in its :class:`DataError`), at
    least ``o["min_samples"]`` samples kept over all segments."""
    parts = []
    for k, (a, b) in enumerate(segments):
        try:
            parts.append(one(log.slice(a, b), dict(o, min_samples=0), trim))
        except DataError as exc:
            raise DataError(f"segment {k + 1} (samples {a}..{b - 1}): {exc}") from None
    n_kept = sum(p.n_samples if isinstance(p, Signals) else p.shape[0] for p in parts)
    if n_kept < o["min_samples"]:
        raise DataError(f"log too short: {n_kept} samples left in {len(segments)} segments after trimming {trim} s "
                        f"at each segment's ends and decimating by {o['decimation']}")
    return parts


def _prepare_segments(log, segments, o: dict, trim: float) -> Signals:
    """Steps 1-5 per segment of ``log``, concatenated with the segment index (module doc)."""
    parts = _segment_parts(log, segments, o, trim, _prepare_one)

    def cat(attr):
        vals = [getattr(p, attr) for p in parts]
        return None if vals[0] is None else np.concatenate(vals)

    dt = np.concatenate([np.diff(log.t_s[a:b]) for a, b in segments])
    step = float(np.median(dt))
    settings = dict(parts[0].settings, sample_period_s=step, decimated_period_s=step * o["decimation"],
                    segments=[[int(a), int(b)] for a, b in segments])
    index = np.concatenate([p.index + a for p, (a, _) in zip(parts, segments)])
    segment = np.concatenate([np.full(p.n_samples, k, dtype=int) for k, p in enumerate(parts)])
    method = parts[0].method + f"; {len(segments)} segments filtered separately"
    return Signals(cat("t_s"), cat("q_rad"), cat("dq_rad_s"), cat("ddq_rad_s2"), cat("tau_Nm"), method,
                   near_reversal=cat("near_reversal"), settings=settings, index=index, segment=segment)


def _kept(t: np.ndarray, trim: float, decimation: int, min_samples: int) -> np.ndarray:
    """Indices of the samples kept by steps 3-4 (trim [s] at both ends, every ``decimation``-th), at least
    ``min_samples`` of them (else :class:`DataError`)."""
    keep = np.flatnonzero((t >= t[0] + trim) & (t <= t[-1] - trim))[::decimation]
    if keep.size < min_samples:
        raise DataError(f"log too short: {keep.size} samples left after trimming {trim} s and decimating by "
                        f"{decimation}")
    return keep


def _derivatives(log, o: dict, fq=None):
    """q'_f [rad/s], q''_f [rad/s^2] of step 1 on the whole single-run ``log`` and a description of their source.
    ``fq``: the local fit of q of step 1 when the caller has it; without it, q' is None unless q'' comes with it (the
    acceleration alone, :func:`prepare_acceleration`)."""
    t, window_s, degree = log.t_s, o["window_s"], o["degree"]
    if o["use_measured_velocity"] and log.dq_rad_s is not None:
        fv = local_polynomial(t, log.dq_rad_s, window_s=window_s, degree=degree, second_derivative=False)
        return fv.y, fv.dy, "measured velocity smoothed, acceleration = derivative of its local fit"
    acc_degree = max(degree, o.get("acceleration_degree") or degree)
    if fq is None and acc_degree == degree:
        fq = local_polynomial(t, log.q_rad, window_s=window_s, degree=degree)
    dq = None if fq is None else fq.dy
    if acc_degree == degree:
        return dq, fq.ddy, "velocity and acceleration = 1st and 2nd derivatives of the local fit of q"
    return (dq, local_polynomial(t, log.q_rad, window_s=window_s, degree=acc_degree).ddy,
            f"velocity = 1st derivative of the local fit of q, acceleration = 2nd derivative of a degree "
            f"{acc_degree} local fit (the cubic's attenuates the fast harmonics, an apparent inertia)")


def _acceleration_one(log, o: dict, trim: float) -> np.ndarray:
    """q''_f of steps 1, 3 and 4 on a single-run ``log`` (:func:`prepare_acceleration`)."""
    return _derivatives(log, o)[1][_kept(log.t_s, trim, o["decimation"], o["min_samples"])]


def _prepare_one(log, o: dict, trim: float) -> Signals:
    """Steps 1-5 of the module doc on a single-run ``log``."""
    window_s, degree, decimation = o["window_s"], o["degree"], o["decimation"]
    t = log.t_s
    fq = local_polynomial(t, log.q_rad, window_s=window_s, degree=degree)
    dq, ddq, src = _derivatives(log, o, fq)
    tau_raw = np.asarray(log.tau_Nm, dtype=float)
    if o["torque_timing"] == "zoh":
        # the command tau_k is held on [t_k, t_k+1): the torque acting around t_k is (tau_k-1 + tau_k) / 2
        tau_raw = np.vstack([tau_raw[:1], 0.5 * (tau_raw[1:] + tau_raw[:-1])])
    tau = smooth(t, tau_raw, window_s=window_s, degree=degree)
    keep = _kept(t, trim, decimation, o["min_samples"])
    near = _near_reversal(t, dq, window_s)[keep] if o["reversal_flags"] else None
    dt = float(np.median(np.diff(t)))
    settings = {"window_s": window_s, "degree": degree, "decimation": decimation, "trim_s": trim,
                "sample_period_s": dt, "decimated_period_s": dt * decimation, "torque_timing": o["torque_timing"],
                "filter": f"local polynomial degree {degree}, uniform kernel, window {window_s} s on the time stamps "
                          "(q, q', q''); the same operator on tau (veloce_pin.measurement.filtering)"}
    method = (describe_local_polynomial(window_s, degree) + f"; {src}; torque smoothed by the same operator"
              + (f"; {trim * 1e3:.0f} ms trimmed at both ends" if trim > 0 else ""))
    return Signals(t[keep], fq.y[keep], dq[keep], ddq[keep], tau[keep], method, near_reversal=near,
                   settings=settings, index=keep, segment=np.zeros(keep.size, dtype=int))
