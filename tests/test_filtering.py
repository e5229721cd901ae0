"""Local polynomial derivatives on jittered (non-uniform) time stamps against analytic signals."""

import numpy as np
import pytest

from veloce_pin.exceptions import VelocePinError
from veloce_pin.measurement.filtering import butterworth_zero_phase, local_polynomial, smooth, smoothing_matrix


def _stamps(N=20000, seed=0):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.uniform(0.6e-3, 1.4e-3, N))  # 1 ms +- 40 % jitter


def test_analytic_derivatives_on_jittered_stamps():
    t = _stamps()
    f = np.array([0.3, 1.0, 2.0])  # Hz
    w = 2 * np.pi * f
    y = np.sin(np.outer(t, w))
    r = local_polynomial(t, y, window_s=0.05, degree=3)
    inner = (t > t[0] + 0.05) & (t < t[-1] - 0.05)
    # degree-3 fit, h = 50 ms: bias of the 2nd derivative ~ w^4 h^2 / 80 relative to w^2; measured errors
    # (measured on this seed: 4e-5, 8e-5 w, 7.4e-3 w^2 at 2 Hz)
    np.testing.assert_allclose(r.y[inner], y[inner], atol=1e-4)
    np.testing.assert_allclose(r.dy[inner] / w, np.cos(np.outer(t, w))[inner], atol=2e-4)
    np.testing.assert_allclose(r.ddy[inner] / w ** 2, -y[inner], atol=1e-2)
    # the 0.3 Hz channel is nearly exact
    assert np.abs(r.ddy[inner, 0] / w[0] ** 2 + y[inner, 0]).max() < 1e-3


def test_cubic_is_exact_including_edges():
    t = _stamps(3000, 1)
    y = 2 - t + 0.5 * t ** 2 - 0.1 * t ** 3
    r = local_polynomial(t, y, window_s=0.04, degree=3)
    np.testing.assert_allclose(r.dy, -1 + t - 0.3 * t ** 2, atol=1e-8)
    np.testing.assert_allclose(r.ddy, 1 - 0.6 * t, atol=1e-6)


def test_noise_reduction_and_operator_matches():
    t = _stamps(5000, 2)
    rng = np.random.default_rng(3)
    noise = rng.normal(0, 1, (t.size, 2))
    s = smooth(t, noise, 0.05, 3)
    assert s.std() < 0.35 * noise.std()  # ~ sqrt(16/50) for a cubic fit on ~50 samples
    L = smoothing_matrix(t, 0.05, 3)
    np.testing.assert_allclose(L @ noise, s, atol=1e-12)
    L2 = smoothing_matrix(t, 0.05, 3, deriv=2)
    np.testing.assert_allclose(L2 @ noise, local_polynomial(t, noise, 0.05, 3).ddy, rtol=1e-9, atol=1e-6)


def test_long_multichannel_log_channels_are_independent():
    """A long 7-channel log (the fit's cost is a benchmark matter, not asserted here): every output has the
    input's shape, is finite, and each channel equals the fit of that channel alone (the channels share the
    window design only)."""
    t = _stamps()
    y = np.random.default_rng(0).normal(size=(t.size, 7))
    r = local_polynomial(t, y, 0.05, 3)
    for out in (r.y, r.dy, r.ddy):
        assert out.shape == y.shape and np.all(np.isfinite(out))
    for j in (0, 6):
        rj = local_polynomial(t, y[:, j], 0.05, 3)
        for a, b in ((r.y, rj.y), (r.dy, rj.dy), (r.ddy, rj.ddy)):
            np.testing.assert_allclose(a[:, j], np.reshape(b, -1), rtol=1e-12, atol=1e-12 * np.abs(b).max())


def test_butterworth_zero_phase():
    t = _stamps(10000, 4)
    y = np.sin(2 * np.pi * 1.0 * t)
    f = butterworth_zero_phase(t, y, cutoff_hz=20)
    inner = slice(500, -500)
    # a lag of one 1 ms step would leave 6e-3 at 1 Hz: zero phase leaves much less
    assert np.abs(f[inner] - y[inner]).max() < 1e-3
    tu = np.arange(10000) * 1e-3
    hf = butterworth_zero_phase(tu, np.sin(2 * np.pi * 200 * tu), cutoff_hz=20)
    assert np.abs(hf[inner]).max() < 1e-3  # 200 Hz removed by the 20 Hz low-pass


def test_errors():
    t = _stamps(100)
    with pytest.raises(VelocePinError, match="widen the window"):
        local_polynomial(t, np.zeros(100), window_s=0.002, degree=3)
    with pytest.raises(VelocePinError, match="not strictly increasing"):
        local_polynomial(np.r_[t[:5], t[4], t[6:]], np.zeros(100), 0.05)
    with pytest.raises(VelocePinError, match="non-finite"):
        local_polynomial(t, np.r_[np.nan, np.zeros(99)], 0.05)
