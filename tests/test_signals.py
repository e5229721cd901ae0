"""The one signal pipeline (measurement/signals.py), the one friction/ripple law used by its callers, the one
ripple grid and the one BaseParameters class."""
import math

import numpy as np
import pytest

from veloce_pin.diagnosis import effects as E
from veloce_pin.diagnosis.engine import prepare_signals as diagnosis_signals
from veloce_pin.dynamics import friction, models
from veloce_pin.dynamics.base_params import BaseParameters
from veloce_pin.exceptions import ArgumentError, DataError
from veloce_pin.identification.friction import friction_regressor, joint_derivatives
from veloce_pin.measurement.filtering import local_polynomial, smooth
from veloce_pin.measurement.logs import Log, concatenate_logs
from veloce_pin.measurement.signals import PRESETS, Signals, prepare_acceleration, prepare_signals
from veloce_pin.params import default_params


def _log(n=2, N=3000, dq=False, seed=0):
    rng = np.random.default_rng(seed)
    t = np.cumsum(1e-3 + rng.uniform(-2e-4, 2e-4, N))
    w = 2 * np.pi * np.array([0.7, 1.1])[:n]
    q = np.sin(w * t[:, None])
    tau = np.cos(w * t[:, None]) + rng.normal(0, 0.01, (N, n))
    return Log(t, q, tau, dq_rad_s=w * np.cos(w * t[:, None]) if dq else None)


def test_friction_preset_is_the_local_cubic_of_the_friction_identification():
    log = _log()
    sig = prepare_signals(log, "friction-identification")
    lp = local_polynomial(log.t_s, log.q_rad, window_s=0.03, degree=3)
    assert np.array_equal(sig.index, np.arange(log.t_s.size)) and sig.near_reversal is None
    assert np.array_equal(sig.dq_rad_s, lp.dy) and np.array_equal(sig.ddq_rad_s2, lp.ddy)
    assert np.array_equal(sig.tau_Nm, smooth(log.t_s, log.tau_Nm, window_s=0.03, degree=3))
    assert all(np.array_equal(a, b) for a, b in zip(joint_derivatives(log), (sig.q_rad, sig.dq_rad_s, sig.ddq_rad_s2,
                                                                              sig.tau_Nm)))


def test_base_preset_zoh_trim_decimation_and_reversals():
    log = _log()
    sig = prepare_signals(log, "base-identification")
    t = log.t_s
    keep = np.flatnonzero((t >= t[0] + 0.1) & (t <= t[-1] - 0.1))[::10]
    assert np.array_equal(sig.index, keep) and sig.settings["torque_timing"] == "zoh"
    held = np.vstack([log.tau_Nm[:1], 0.5 * (log.tau_Nm[1:] + log.tau_Nm[:-1])])
    assert np.array_equal(sig.tau_Nm, smooth(t, held, window_s=0.1, degree=4)[keep])
    assert sig.near_reversal.shape == sig.q_rad.shape and sig.near_reversal.any()
    sampled = prepare_signals(log, "base-identification", torque_timing="sampled")
    assert not np.array_equal(sampled.tau_Nm, sig.tau_Nm)
    with pytest.raises(ArgumentError, match="torque timing"):
        prepare_signals(log, "base-identification", torque_timing="late")
    with pytest.raises(DataError, match="too short"):
        prepare_signals(_log(N=300), "base-identification")
    with pytest.raises(ArgumentError, match="preset"):
        prepare_signals(log, "nope")


def test_diagnosis_preset_uses_measured_velocity_and_half_window_trim():
    log = _log(dq=True)
    sig, keep = diagnosis_signals(log)
    fv = local_polynomial(log.t_s, log.dq_rad_s, 0.05, 3, second_derivative=False)
    assert np.array_equal(sig.dq_rad_s, fv.y[keep]) and np.array_equal(sig.ddq_rad_s2, fv.dy[keep])
    assert log.t_s[keep[0]] >= log.t_s[0] + 0.025 and "25 ms trimmed" in sig.method
    full, keep_all = diagnosis_signals(log, trim=False)
    assert keep_all.size == log.t_s.size and "trimmed" not in full.method
    assert PRESETS["diagnosis"]["window_s"] == 0.05


@pytest.mark.parametrize("preset", ["diagnosis", "base-identification", "friction-identification"])
@pytest.mark.parametrize("dq", [False, True])
def test_acceleration_alone_is_the_pipelines_bit_for_bit(preset, dq):
    """prepare_acceleration: the q'' of prepare_signals (same samples, same values, same errors) without the other
    filters, on one run and on two runs joined as segments; the reference is the full pipeline itself."""
    one = _log(dq=dq)
    two = concatenate_logs([_log(dq=dq, N=1500, seed=1), _log(dq=dq, N=1800, seed=2)])
    for log in (one, two):
        for kw in ({}, {"trim_s": 0.0}, {"window_s": 0.08, "degree": 4}):
            ref = prepare_signals(log, preset, **kw).ddq_rad_s2
            got = prepare_acceleration(log, preset, **kw)
            assert got.shape == ref.shape and np.array_equal(got, ref), (preset, dq, kw)
    for log in (_log(dq=dq, N=40), concatenate_logs([_log(dq=dq, N=40), _log(dq=dq, N=40, seed=3)])):
        with pytest.raises(DataError) as full:
            prepare_signals(log, preset, window_s=0.05, min_samples=100)
        with pytest.raises(DataError) as alone:
            prepare_acceleration(log, preset, window_s=0.05, min_samples=100)
        assert str(alone.value) == str(full.value)


def test_signals_take_and_with_fields():
    sig = prepare_signals(_log(), "base-identification")
    X = np.zeros((sig.n_samples, 4))
    s2 = sig.with_cartesian(X, X + 1, X + 2).with_nominal(sig.tau_Nm * 2)
    sub = s2.take(slice(0, 5))
    assert sub.n_samples == 5 and sub.Xd.shape == (5, 4) and sub.near_reversal.shape == (5, 2)
    assert sub.index.shape == (5,) and sub.tau_nominal_Nm.shape == (5, 2)
    assert E.Signals is Signals  # effect plug-ins import it from diagnosis.effects


def test_models_and_effects_use_the_one_law():
    p = default_params().with_overrides({"friction": {"coulomb_smoothing_rad_s": 0.01}})
    qd = np.linspace(-0.5, 0.5, 101)[:, None] * np.ones(4)
    f = p.friction
    law = friction.friction_torque(qd, f.coulomb_Nm, f.viscous_Nms_rad, f.offset_Nm, f.stribeck_extra_Nm,
                                   f.stribeck_velocity_rad_s, smoothing_rad_s=0.01)
    assert np.array_equal(models.friction_torque(p, qd), law)
    assert np.array_equal(friction_regressor(qd[:, 0]), friction.friction_columns(qd[:, 0]))
    sig = Signals(np.arange(101) * 1e-3, qd, qd, qd, qd)
    assert np.array_equal(E.CoulombFriction().columns(sig, 1)[:, 0], np.tanh(qd[:, 1] / E.COULOMB_EPS_RAD_S))
    assert np.array_equal(E.PositionRipple(0.5).columns(sig, 0), friction.ripple_columns(qd[:, 0], 0.5))


def test_ripple_grids():
    assert E.RIPPLE_PERIOD_GRID_RAD == (2 * np.pi, np.pi, 2 * np.pi / 3, np.pi / 2)
    veloce = E.ripple_period_grid_rad(E.VELOCE_RIPPLE_PERIODS_PER_REV)
    assert veloce[0] == 2 * math.pi / 10 and len(veloce) == len(E.VELOCE_RIPPLE_PERIODS_PER_REV)


def test_base_parameters_class():
    B = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.0]])
    bp = BaseParameters((0, 1), B, ("a + 0.5 c", "b"), ("a + 0.5 c", "b"), ("kg", "kg"), ("a", "b", "c"))
    assert bp.rank == bp.n_base == 2 and np.array_equal(bp.dependent, [2]) and np.array_equal(bp.K, [[0.5], [0.0]])
    theta = np.array([1.0, 2.0, 4.0])
    assert np.array_equal(bp.beta(theta), [3.0, 2.0]) and bp.expressions == bp.combinations
    Y = np.array([[1.0, 2.0, 0.5], [3.0, 4.0, 1.5]])  # column c = 0.5 column a: W_d = W_b K
    assert np.allclose(bp.base_regressor(Y) @ bp.beta(theta), Y @ theta)
