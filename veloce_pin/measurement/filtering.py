"""Smoothing and derivatives on NON-UNIFORM time stamps.

Local polynomial regression (a Savitzky-Golay filter generalised to the actual time stamps)
---------------------------------------------------------------------------------------------
For each sample i, fit by least squares a polynomial of degree p in tau = t_j - t_i,

    y(t_j) ~ c0 + c1 tau + c2 tau^2 + ... + cp tau^p,

on all samples j with |t_j - t_i| <= h/2, where h = ``window_s`` [s] is the window width. Then

    y_hat(t_i) = c0,   y_hat'(t_i) = c1,   y_hat''(t_i) = 2 c2.

Nothing assumes a constant step: the design matrix uses the true time stamps. Near the two ends
of the log the window is truncated (one-sided fit: unbiased for a degree-p polynomial, noisier).
For uniform sampling and a uniform kernel this is exactly the Savitzky-Golay filter. An optional
tricube kernel w = (1 - |2 tau/h|^3)^3 gives a smoother frequency response (fewer side lobes).

Frequency response (uniform kernel, p = 2 or 3, uniform step): -3 dB at about f_c ~ 0.9 (p+1) / h
hertz for the smoothed value (h = 0.05 s -> about 50 Hz for p = 2); derivatives have a
correspondingly band-limited differentiator response. The filter is symmetric in the interior,
hence zero-phase: no time lag between the smoothed signals and the true ones.

Zero-phase low-pass for torque
------------------------------
To keep the residual tau - tau_model consistent, the measured torque must see the SAME filter as
the signals the model is evaluated on. :func:`smooth` applies the identical local-polynomial
operator (same window, degree, kernel) to torque that :func:`local_polynomial` applies to q (or
dq); in the diagnosis the torque is smoothed with the same operator used for the velocity (the one
pipeline that does so for every estimator is :func:`veloce_pin.measurement.signals.prepare_signals`).
:func:`butterworth_zero_phase` is also provided (forward-backward Butterworth on a uniform
resampling of the signal at the median step, then linear interpolation back to the original
stamps) for users who prefer a classical cutoff in hertz.

Everything is vectorised: the windows are gathered into an (N, K) index array (K = the largest
number of samples in a window), the normal equations (N, p+1, p+1) are solved in one batch.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from veloce_pin.arguments import positive, real_array
from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.identification.settings import MAX_FILTER_DEGREE

#: Highest Butterworth order :func:`butterworth_zero_phase` accepts [-]. ASSUMED: 10; the forward-backward pass
#: doubles it (a 20th-order magnitude response), beyond which the response rings for many periods and the edge
#: padding of ``sosfiltfilt`` (3 (2 ceil(order / 2) + 1) samples) eats the ends of a short log.
MAX_BUTTERWORTH_ORDER = 10

#: Largest ratio of the uniform grid of :func:`butterworth_zero_phase` (the time span at the median step) to the
#: number of samples given [-]. ASSUMED: 10; jitter or a few lost samples give about 1, while a larger ratio means
#: a pause in the stamps (filter each run separately) or a median step far below the typical one, and the grid
#: then needs memory out of proportion to the data (stamps 1 ns apart followed by a 10 s gap: 10^10 samples).
MAX_RESAMPLING_RATIO = 10.0

#: Local-polynomial working memory per chunk of windows [float64 values] (the (chunk, K, degree + 1) design):
#: ASSUMED 2^21 (16 MB); at most 4096 windows per chunk, and a wide window (K samples each) gets proportionally
#: fewer, so a window spanning the whole log does not allocate (4096, N, degree + 1) at once.
_CHUNK_VALUES = 1 << 21


def check_window_s(window_s, name: str = "window_s") -> float:
    """``window_s`` as a float: a finite real number > 0 [s], else one :class:`ArgumentError` naming ``name``.
    The one window rule of the filters and of every pipeline built on them (NaN and inf fail it)."""
    if not isinstance(window_s, numbers.Real):  # one window, not an array of them
        raise ArgumentError(f"{name} must be a finite number > 0 [s] (the filter window width), got {window_s!r}")
    return positive(name, window_s, "s")


def check_degree(degree, low: int = 0, name: str = "degree") -> int:
    """``degree`` as an int: an integer ``low``..:data:`~veloce_pin.identification.settings.MAX_FILTER_DEGREE`
    (the local polynomial's degree [-]), else one :class:`ArgumentError` naming ``name``."""
    if isinstance(degree, bool) or not isinstance(degree, numbers.Integral) or not low <= degree <= MAX_FILTER_DEGREE:
        raise ArgumentError(f"{name} must be an integer {low}..{MAX_FILTER_DEGREE} (local polynomial degree [-]), "
                            f"got {degree!r}")
    return int(degree)


@dataclass(frozen=True)
class LocalPolyResult:
    """Smoothed signal ``y`` and its derivatives ``dy`` [unit/s] and ``ddy`` [unit/s^2] (all (N, m))."""

    y: np.ndarray
    dy: np.ndarray
    ddy: np.ndarray | None


def _check_time(t: np.ndarray) -> None:
    if t.ndim != 1 or t.size < 2:
        raise DataError(f"time stamps must be a 1-D array of >= 2 samples, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise DataError(f"time stamps contain NaN/inf (first at index {int(np.argmax(~np.isfinite(t)))})")
    dt = np.diff(t)
    if np.any(dt <= 0):
        k = int(np.argmax(dt <= 0))
        raise DataError(f"time stamps are not strictly increasing at index {k + 1}")


def _as_channels(t_s, y) -> tuple[np.ndarray, np.ndarray, bool]:
    """(t (N,), Y (N, m), squeeze): checked time stamps [s] and the signal as columns (squeeze: y was 1-D); the
    signal must have one finite row per time stamp (else :class:`ArgumentError` / :class:`DataError`)."""
    t = real_array("t_s", t_s)
    _check_time(t)
    Y = real_array("y", y)
    squeeze = Y.ndim == 1
    if Y.ndim not in (1, 2):
        raise ArgumentError(f"y must be a (N,) or (N, m) signal, got shape {Y.shape}")
    if Y.shape[0] != t.size:
        raise ArgumentError(f"y has {Y.shape[0]} samples but t_s has {t.size} time stamps")
    if not np.all(np.isfinite(Y)):
        r, c = np.argwhere(~np.isfinite(Y.reshape(t.size, -1)))[0]
        raise DataError(f"signal y has a non-finite value at sample {r}, channel {c}")
    return t, (Y[:, None] if squeeze else Y), squeeze


def _window_design(t: np.ndarray, lo: np.ndarray, hi: np.ndarray, t_c: np.ndarray, half: float, kernel: str,
                   P: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The weighted local-polynomial design of the windows [lo, hi) around the centres t_c [s]:
    sample indices idx (n, K) (clipped to N - 1 where not valid), valid (n, K), W P (n, K, P) and the
    normal matrices A = P^T W P (n, P, P), in time scaled by ``half`` [s] to [-1, 1] for conditioning."""
    K = int((hi - lo).max())
    idx = lo[:, None] + np.arange(K)[None, :]
    valid = idx < hi[:, None]
    idx = np.minimum(idx, t.size - 1)
    tau = (t[idx] - t_c[:, None]) / half
    if kernel == "uniform":
        w = valid.astype(float)
    elif kernel == "tricube":
        w = np.where(valid, np.maximum((1.0 - np.clip(np.abs(tau), 0, 1) ** 3) ** 3, 1e-6), 0.0)
    else:
        raise ArgumentError(f"unknown kernel '{kernel}' (uniform or tricube)")
    powers = np.empty(tau.shape + (P,))  # (n, K, P): tau^0 .. tau^(P-1), by products (faster than **)
    powers[:, :, 0] = 1.0
    for d in range(1, P):
        np.multiply(powers[:, :, d - 1], tau, out=powers[:, :, d])
    Wp = powers * w[:, :, None]
    return idx, valid, Wp, np.matmul(Wp.transpose(0, 2, 1), powers)


def window_bounds(t_s: np.ndarray, window_s: float, degree: int, source: str = "",
                  remedy: str = "widen the window or log faster") -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi): sample i's window [t_i - window_s / 2, t_i + window_s / 2] holds samples lo[i]..hi[i] - 1 of the
    sorted time stamps ``t_s`` [s]. A window holding fewer than ``degree + 1`` samples (the local polynomial's
    fit) raises one :class:`DataError` line, prefixed by ``source`` (the log) when given, naming the time and
    ending with ``remedy`` (what the caller's user can change)."""
    window_s = check_window_s(window_s)
    degree = check_degree(degree)
    t = np.asarray(t_s, dtype=float)
    half = 0.5 * window_s
    lo = np.searchsorted(t, t - half, side="left")
    hi = np.searchsorted(t, t + half, side="right")  # exclusive
    count = hi - lo
    if count.size and count.min() < degree + 1:
        i = int(np.argmin(count))
        raise DataError(f"{source + ': ' if source else ''}the {window_s:g} s filter window holds only {count[i]} "
                        f"sample(s) around t = {t[i]:.6g} s; a degree-{degree} local polynomial needs >= {degree + 1}: "
                        f"{remedy}")
    return lo, hi


def _local_fit(t_s: np.ndarray, y: np.ndarray, window_s: float, degree: int, kernel: str,
               n_deriv: int) -> list[np.ndarray]:
    window_s = check_window_s(window_s)
    degree = check_degree(degree, low=n_deriv)
    t, Y, squeeze = _as_channels(t_s, y)
    half = 0.5 * window_s
    N = t.size
    lo, hi = window_bounds(t, window_s, degree)
    P = degree + 1
    m = Y.shape[1]
    derivs = [np.empty((N, m)) for _ in range(n_deriv + 1)]
    chunk = min(4096, max(1, _CHUNK_VALUES // (int((hi - lo).max()) * max(P, m))))  # bounds (chunk, K, P | m)
    for s0 in range(0, N, chunk):
        s1 = min(N, s0 + chunk)
        idx, _, Wp, A = _window_design(t, lo[s0:s1], hi[s0:s1], t[s0:s1], half, kernel, P)
        B = np.matmul(Wp.transpose(0, 2, 1), Y[idx])  # (n, P, m)
        C = np.linalg.solve(A, B)  # coefficients in scaled time
        fact = 1.0
        for d in range(n_deriv + 1):
            if d > 0:
                fact *= d
            derivs[d][s0:s1] = C[:, d, :] * fact / half ** d
    out = [v[:, 0] if squeeze else v for v in derivs]
    return out


def smoothing_matrix(t_s, window_s: float = 0.05, degree: int = 3, kernel: str = "uniform", deriv: int = 0):
    """The local-polynomial operator as a sparse (N, N) matrix L_d: ``L_d @ y`` equals the d-th
    derivative output of :func:`local_polynomial` (d = 0: :func:`smooth`) for any y.

    Row i holds the weights e_d^T (P^T W P)^-1 P^T W of the window of sample i, so applying the same
    filter to many columns (torque and every regressor column) costs one sparse product.
    """
    from scipy.sparse import csr_matrix

    window_s = check_window_s(window_s)
    degree = check_degree(degree)
    if isinstance(deriv, bool) or not isinstance(deriv, numbers.Integral) or not 0 <= deriv <= degree:
        raise ArgumentError(f"deriv must be a derivative order 0..{degree} (at most the degree {degree}), "
                            f"got {deriv!r}")
    deriv = int(deriv)
    t = real_array("t_s", t_s)
    _check_time(t)
    half = 0.5 * window_s
    N = t.size
    lo, hi = window_bounds(t, window_s, degree)
    P = degree + 1
    idx, valid, Wp, A = _window_design(t, lo, hi, t, half, kernel, P)
    K = idx.shape[1]
    e = np.zeros(P)
    e[deriv] = 1.0
    z = np.linalg.solve(A, np.broadcast_to(e, (N, P))[:, :, None])[:, :, 0]  # A^-1 e_d (A symmetric)
    weights = np.einsum("np,nkp->nk", z, Wp)
    fact = float(np.prod(np.arange(1, deriv + 1))) if deriv else 1.0
    weights *= fact / half ** deriv
    weights[~valid] = 0.0
    rows = np.repeat(np.arange(N), K)
    return csr_matrix((weights.ravel(), (rows, idx.ravel())), shape=(N, N))


def local_polynomial(t_s, y, window_s: float = 0.05, degree: int = 3, kernel: str = "uniform",
                     second_derivative: bool = True) -> LocalPolyResult:
    """Local polynomial smoothing and differentiation on the actual time stamps (module doc).

    Parameters
    ----------
    t_s : (N,) strictly increasing time stamps [s] (non-uniform allowed).
    y : (N,) or (N, m) signal (any unit U).
    window_s : window width h [s] (samples with |t_j - t_i| <= h/2 are used).
    degree : polynomial degree p (>= 2 for a second derivative).
    kernel : "uniform" (Savitzky-Golay) or "tricube".

    Returns y_hat [U], dy_hat [U/s], ddy_hat [U/s^2] (None unless ``second_derivative``).
    """
    nd = 2 if second_derivative else 1
    res = _local_fit(t_s, y, window_s, degree, kernel, nd)
    return LocalPolyResult(y=res[0], dy=res[1], ddy=res[2] if second_derivative else None)


def smooth(t_s, y, window_s: float = 0.05, degree: int = 3, kernel: str = "uniform") -> np.ndarray:
    """Zero-phase local-polynomial low-pass of ``y`` (same operator as :func:`local_polynomial`)."""
    return _local_fit(t_s, y, window_s, degree, kernel, 0)[0]


def butterworth_zero_phase(t_s, y, cutoff_hz: float, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth low-pass for non-uniform stamps.

    Method: linear interpolation onto a uniform grid with the median step dt_med, forward-backward
    ``scipy.signal.sosfiltfilt`` (order ``order``, cutoff ``cutoff_hz`` [Hz]; the forward-backward
    pass doubles the order and gives zero phase), linear interpolation back to the given stamps.

    ``order``: an integer 1..:data:`MAX_BUTTERWORTH_ORDER`; ``cutoff_hz`` below the Nyquist frequency of dt_med.
    The signal must be finite, one row per stamp, and longer than the filter's edge padding; the uniform grid may
    hold at most :data:`MAX_RESAMPLING_RATIO` times the samples given (a pause in the stamps: filter each run
    separately). Each violation is one :class:`ArgumentError` or :class:`DataError` line.
    """
    from scipy.signal import butter, sosfiltfilt

    if isinstance(order, bool) or not isinstance(order, numbers.Integral) or not 1 <= order <= MAX_BUTTERWORTH_ORDER:
        raise ArgumentError(f"order must be an integer 1..{MAX_BUTTERWORTH_ORDER} (Butterworth order [-]), "
                            f"got {order!r}")
    if isinstance(cutoff_hz, bool) or not isinstance(cutoff_hz, numbers.Real):
        raise ArgumentError(f"cutoff_hz must be a number [Hz], got {cutoff_hz!r}")
    t, Y, squeeze = _as_channels(t_s, y)
    dt = float(np.median(np.diff(t)))
    fs = 1.0 / dt
    if not 0 < cutoff_hz < 0.5 * fs:
        raise ArgumentError(f"cutoff_hz = {cutoff_hz} Hz must be in (0, Nyquist = {0.5 * fs:.4g} Hz)")
    span = (t[-1] - t[0]) / dt
    if not span <= MAX_RESAMPLING_RATIO * t.size:
        raise DataError(f"the time stamps span {t[-1] - t[0]:.6g} s, {span:.3g} median steps of {dt:.3g} s for "
                        f"{t.size} samples (more than {MAX_RESAMPLING_RATIO:g} x): the uniform resampling would "
                        "need too much memory; the stamps have a pause or a burst of tiny steps (filter each run "
                        "separately, or use local_polynomial on the stamps)")
    n = int(np.floor(span)) + 1
    sos = butter(int(order), cutoff_hz, btype="low", fs=fs, output="sos")
    # sosfiltfilt's default edge padding (scipy.signal.sosfiltfilt): 3 (2 sections + 1 - trailing zeros) samples
    n_taps = 2 * sos.shape[0] + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    if n <= 3 * n_taps:
        raise DataError(f"a zero-phase Butterworth of order {order} needs more than {3 * n_taps} samples at the "
                        f"median step {dt:.3g} s, got {n}: give a longer signal or a lower order")
    tu = t[0] + dt * np.arange(n)
    Yu = np.column_stack([np.interp(tu, t, Y[:, k]) for k in range(Y.shape[1])])
    Fu = sosfiltfilt(sos, Yu, axis=0)
    F = np.column_stack([np.interp(t, tu, Fu[:, k]) for k in range(Y.shape[1])])
    return F[:, 0] if squeeze else F


def describe_local_polynomial(window_s: float, degree: int, kernel: str = "uniform") -> str:
    """One sentence stating the method (for reports)."""
    return (f"local polynomial least squares (degree {degree}, {kernel} kernel, window {window_s * 1e3:.0f} ms) "
            f"fitted on the actual non-uniform time stamps; value, 1st and 2nd derivatives from the "
            f"polynomial coefficients; zero-phase in the interior, one-sided (truncated window) at the ends")


__all__ = ["check_window_s", "check_degree", "MAX_BUTTERWORTH_ORDER", "MAX_RESAMPLING_RATIO", "window_bounds",
           "smoothing_matrix", "LocalPolyResult", "local_polynomial", "smooth", "butterworth_zero_phase",
           "describe_local_polynomial"]
