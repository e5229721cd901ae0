"""Bad arguments to the public measurement API (filters, the signal pipeline, Log, load_log, the friction
identification): one package exception naming the argument, never a raw numpy / scipy / Python error, a huge
allocation or a silently NaN result; and valid calls still work."""

import math

import numpy as np
import pytest

from veloce_pin.exceptions import ArgumentError, DataError, LogFormatError
from veloce_pin.identification.friction import identify_friction
from veloce_pin.measurement import filtering as FL
from veloce_pin.measurement.logs import Log, load_log
from veloce_pin.measurement.signals import prepare_signals

NAN = float("nan")
#: sample period of the synthetic logs [s]
DT_S = 1e-3


def _raises(exc, match, fn):
    with pytest.raises(exc, match=match):
        fn()


@pytest.fixture(scope="module")
def log():
    """A 2 s, 4-joint log sampled every 1 ms with small jitter: slow sines [rad] and torques [N m]."""
    rng = np.random.default_rng(0)
    N = 2000
    t_s = np.cumsum(DT_S + rng.uniform(-1e-4, 1e-4, N))
    w_rad_s = 2 * np.pi * np.array([0.7, 1.1, 1.3, 0.9])
    q_rad = 0.2 * np.sin(w_rad_s * t_s[:, None])
    tau_Nm = np.cos(w_rad_s * t_s[:, None]) + rng.normal(0, 0.01, (N, 4))
    return Log(t_s, q_rad, tau_Nm)


# --- filtering: window, degree -------------------------------------------------------------------------------------
@pytest.mark.parametrize("window_s", [math.inf, NAN, 0.0, -0.1, "0.05"])
def test_prepare_signals_refuses_bad_window(log, window_s):
    _raises(ArgumentError, r"window_s must be a finite number > 0 \[s\]",
            lambda: prepare_signals(log, window_s=window_s))


def test_local_polynomial_refuses_infinite_window(log):
    _raises(ArgumentError, r"window_s .*got inf", lambda: FL.local_polynomial(log.t_s, log.q_rad, window_s=math.inf))


def test_smoothing_matrix_refuses_infinite_window(log):
    _raises(ArgumentError, r"window_s .*got inf", lambda: FL.smoothing_matrix(log.t_s, window_s=math.inf))


@pytest.mark.parametrize("degree", [2.5, 1, 40, True])
def test_prepare_signals_refuses_bad_degree(log, degree):
    _raises(ArgumentError, r"degree must be an integer 2\.\.\d", lambda: prepare_signals(log, degree=degree))


def test_local_polynomial_refuses_fractional_degree(log):
    _raises(ArgumentError, r"degree must be an integer .*got 2\.5",
            lambda: FL.local_polynomial(log.t_s, log.q_rad, degree=2.5))


@pytest.mark.parametrize("decimation", [2.5, 0])
def test_prepare_signals_refuses_bad_decimation(log, decimation):
    _raises(ArgumentError, r"decimation must be an integer >= 1", lambda: prepare_signals(log, decimation=decimation))


@pytest.mark.parametrize("trim_s", [NAN, -1.0])
def test_prepare_signals_refuses_bad_trim(log, trim_s):
    _raises(ArgumentError, r"trim_s must be a finite number >= 0 \[s\]", lambda: prepare_signals(log, trim_s=trim_s))


def test_prepare_signals_refuses_a_non_log():
    _raises(ArgumentError, r"log must be a veloce_pin Log", lambda: prepare_signals(np.zeros((10, 4))))


def test_window_bounds_refuses_negative_degree(log):
    _raises(ArgumentError, r"degree must be an integer .*got -5", lambda: FL.window_bounds(log.t_s, 0.05, -5))


# --- filtering: Butterworth ----------------------------------------------------------------------------------------
def test_butterworth_refuses_nan_input(log):
    y = log.q_rad[:, 0].copy()
    y[5] = NAN
    _raises(DataError, r"signal y has a non-finite value at sample 5",
            lambda: FL.butterworth_zero_phase(log.t_s, y, 10.0))


def test_butterworth_refuses_too_short_input(log):
    _raises(DataError, r"order 4 needs more than \d+ samples", lambda: FL.butterworth_zero_phase(
        log.t_s[:5], log.q_rad[:5, 0], 10.0))


@pytest.mark.parametrize("order", [-2, 0, 2.5, 99])
def test_butterworth_refuses_bad_order(log, order):
    _raises(ArgumentError, r"order must be an integer 1\.\.", lambda: FL.butterworth_zero_phase(
        log.t_s, log.q_rad[:, 0], 10.0, order=order))


def test_butterworth_refuses_signal_shorter_than_stamps(log):
    _raises(ArgumentError, r"y has 1997 samples but t_s has 2000", lambda: FL.butterworth_zero_phase(
        log.t_s, log.q_rad[:-3, 0], 10.0))


def test_butterworth_refuses_stamps_that_need_a_huge_grid():
    t_s = np.array([0.0, 1e-9, 2e-9, 3e-9, 10.0])  # 1 ns steps then a 10 s gap: 10^10 grid samples
    _raises(DataError, r"time stamps span 10 s", lambda: FL.butterworth_zero_phase(t_s, np.arange(5.0), 1e6))


def test_butterworth_refuses_text_cutoff(log):
    _raises(ArgumentError, r"cutoff_hz must be a number \[Hz\]", lambda: FL.butterworth_zero_phase(
        log.t_s, log.q_rad[:, 0], "10"))


# --- Log and load_log ----------------------------------------------------------------------------------------------
def test_log_refuses_text_time_stamps():
    _raises(LogFormatError, r"t_s must be an array of real numbers \[s\]",
            lambda: Log(t_s=np.array(["a", "b"]), q_rad=np.zeros((2, 4)), tau_Nm=np.zeros((2, 4))))


def test_log_refuses_complex_positions(log):
    _raises(LogFormatError, r"q_rad must be an array of real numbers \[rad\]",
            lambda: Log(t_s=log.t_s, q_rad=log.q_rad.astype(complex), tau_Nm=log.tau_Nm))


def test_log_refuses_meta_that_is_not_a_mapping(log):
    _raises(LogFormatError, r"meta must be a mapping", lambda: Log(log.t_s, log.q_rad, log.tau_Nm, meta=[1, 2]))


def test_log_refuses_text_segment_starts(log):
    _raises(LogFormatError, r"segment_starts must hold integer indices",
            lambda: Log(log.t_s, log.q_rad, log.tau_Nm, segment_starts=("a",)))


def test_log_refuses_text_scored_joints(log):
    _raises(LogFormatError, r"scored_joints must hold integer indices",
            lambda: Log(log.t_s, log.q_rad, log.tau_Nm, scored_joints=("x",)))


@pytest.mark.parametrize("path", [None, 5])
def test_load_log_refuses_a_non_path(path):
    _raises(ArgumentError, r"load_log: path must be the path of a log file", lambda: load_log(path))


# --- friction identification ---------------------------------------------------------------------------------------
def test_identify_friction_refuses_a_path_as_parameters(log):
    _raises(ArgumentError, r"model_params must be VeloceParams or None .*str 'p\.yaml'",
            lambda: identify_friction(log, "p.yaml"))


@pytest.mark.parametrize("kw, match", [(dict(window_s=math.inf), r"window_s must be a finite number > 0"),
                                       (dict(v_min_rad_s=NAN), r"v_min_rad_s must be a finite number >= 0 \[rad/s\]"),
                                       (dict(trim_s=-1.0), r"trim_s must be a finite number >= 0 \[s\]")])
def test_identify_friction_refuses_bad_numbers(log, kw, match):
    _raises(ArgumentError, match, lambda: identify_friction(log, **kw))


# --- valid calls ---------------------------------------------------------------------------------------------------
def test_valid_calls_still_work(log):
    sig = prepare_signals(log, "base-identification", window_s=0.1, degree=np.int64(4), decimation=np.int64(10),
                          trim_s=0.1)
    assert sig.n_samples > 100 and np.all(np.isfinite(sig.ddq_rad_s2))
    lp = FL.local_polynomial(log.t_s, log.q_rad, window_s=0.05, degree=3)
    assert np.all(np.isfinite(lp.ddy))
    f = FL.butterworth_zero_phase(log.t_s, log.q_rad, cutoff_hz=20.0)
    assert f.shape == log.q_rad.shape and np.all(np.isfinite(f))
    L = FL.smoothing_matrix(log.t_s, window_s=0.05, degree=3, deriv=1)
    np.testing.assert_allclose(L @ log.q_rad, lp.dy, rtol=1e-9, atol=1e-6)
    lg = Log(log.t_s.tolist(), log.q_rad, log.tau_Nm, meta={"run": 1}, segment_starts=np.array([0]),
             scored_joints=[np.int64(1), 0])
    assert lg.scored_joints == (0, 1) and lg.segment_starts == (0,)


def test_a_window_spanning_the_log_is_filtered_in_bounded_chunks(log):
    y = 1.0 + 2.0 * log.t_s  # a line: any window and degree reproduce it
    np.testing.assert_allclose(FL.smooth(log.t_s, y, window_s=1e6, degree=3), y, rtol=1e-9)
