"""A diagnosis that holds on another trajectory, on a simulated 7-joint arm whose truth the test knows.

Truth: example-robot-data's Panda URDF with every link's mass scaled by U(0.8, 1.2), its centre of mass moved by
N(0, 1 cm) per axis and its rotational inertia scaled by U(0.7, 1.3) (realisable by construction), Coulomb, viscous
friction and a torque offset on every joint, and an effect OUTSIDE the candidate library: load-dependent friction
0.05 |tau_rigid| tanh(q'/0.02 rad/s) (friction growing with the transmitted torque, as in gears). Sensor noise
0.05 N m. Two different excitations (5-harmonic Fourier series of different coefficients): A, 25 s of a 10 s
period (2.5 repeats, the structure of a periodic identification run) and B, 20 s of an 8 s period; 200 Hz.

Fitted on one and applied (no refit) to the other, in both directions, as the cross-trajectory acceptance of a real
arm asks: the default diagnosis (physically consistent refit) must beat the URDF alone, a plain per-joint
Coulomb + viscous + offset least-squares fit and a friction-only selection by at least 10 % each (criterion stated
before the test was written), and its summed error over the four cases must not exceed the unconstrained
least-squares refit's (measured on the prototype with 4 seeds: 1.98 against 2.25 N m mean, 12 % lower; the
least-squares refit absorbs the unmodelled friction into non-physical link parameters, which do not transfer).
"""
import numpy as np
import pinocchio as pin
import pytest

from tests.test_diagnosis_generic import _excitation
from veloce_pin.diagnosis import diagnose
from veloce_pin.diagnosis.apply import apply_model
from veloce_pin.diagnosis.effects import CoulombFriction, TorqueOffset, ViscousFriction, default_joint_effects
from veloce_pin.diagnosis.engine import refit
from veloce_pin.diagnosis.selection import Candidate
from veloce_pin.diagnosis.urdf_model import UrdfModel
from veloce_pin.measurement.logs import Log

pytestmark = pytest.mark.slow

URDF, LOCK = "panda_description/urdf/panda.urdf", ["panda_finger_joint1", "panda_finger_joint2"]
EPS_RAD_S = 0.02  # smoothing velocity of the truth's Coulomb and load-dependent friction [rad/s]
MU_LOAD = 0.05  # load-dependent friction coefficient of the truth [-]
NOISE_NM = 0.05  # torque sensor noise [N m]
MARGIN = 0.9  # the diagnosis must be at most 90 % of every baseline's summed raw RMS


class _NoRigidBody:
    """The URDF nominal model without its rigid-body candidate (the friction-only baselines)."""

    def __init__(self, model):
        self.model, self.name, self.joint_names = model, model.name, model.joint_names

    def nominal_torque(self, sig):
        return self.model.nominal_torque(sig)

    def model_effects(self):
        return []


def _truth(seed):
    rng = np.random.default_rng(seed)
    m = UrdfModel(URDF, lock=LOCK)
    for i in range(1, m.model.njoints):
        inertia = m.model.inertias[i]
        rot = inertia.inertia * rng.uniform(0.7, 1.3)
        m.model.inertias[i] = pin.Inertia(inertia.mass * rng.uniform(0.8, 1.2), inertia.lever + rng.normal(0, 0.01, 3),
                                          0.5 * (rot + rot.T))
    m.data = m.model.createData()
    return m


def _log(truth, seed, T, period_s):
    n = truth.n
    rng, t, q, dq, ddq = _excitation(n, T=T, seed=seed, base_hz=1.0 / period_s, amp=0.5, dt=0.005)
    tau_rb = truth.rnea(q, dq, ddq)
    sgn = np.tanh(dq / EPS_RAD_S)
    tau = (tau_rb + np.linspace(0.8, 0.3, n) * sgn + np.linspace(0.6, 0.1, n) * dq + np.linspace(-0.3, 0.3, n)
           + MU_LOAD * np.abs(tau_rb) * sgn + rng.normal(0, NOISE_NM, q.shape))
    return Log(t, q, tau, dq_rad_s=dq)


def _effects(res):
    sel = res.selection
    return [(c.effect, c.joints, th) for c, th in zip(sel.selected, sel.theta)]


def _plain_friction(log, model):
    fx = [CoulombFriction(), ViscousFriction(), TorqueOffset()]
    cands = [Candidate(e, (j,), np.arange(1)) for j in range(model.n) for e in fx]
    th = refit(log, _NoRigidBody(model), cands, np.ones(model.n))
    return [(c.effect, c.joints, t) for c, t in zip(cands, th)]


@pytest.fixture(scope="module")
def cases():
    nominal = UrdfModel(URDF, lock=LOCK)
    out = []
    for seed in (0, 1):
        truth = _truth(100 + seed)
        A, B = _log(truth, 10 + seed, 25.0, 10.0), _log(truth, 20 + seed, 20.0, 8.0)
        for name, fit, test in ((f"seed {seed} A->B", A, B), (f"seed {seed} B->A", B, A)):
            friction_only = diagnose(fit, _NoRigidBody(nominal), joint_effects=default_joint_effects(
                include=["coulomb_friction", "viscous_friction", "stribeck_friction"]))
            res = diagnose(fit, nominal)
            models = {"plain friction fit": _plain_friction(fit, nominal),
                      "friction-only selection": _effects(friction_only),
                      "least squares": _effects(ls := diagnose(fit, nominal, physical=False)),
                      "diagnosis": _effects(res)}
            windows = {"diagnosis": res.window_s, "least squares": ls.window_s}  # each model on its own signals
            rms = {k: apply_model(test, nominal, e, window_s=windows.get(k, 0.05)).to_json()[
                "residual_rms_raw_after_sum_Nm"] for k, e in models.items()}
            rms["URDF alone"] = apply_model(test, nominal, []).to_json()["residual_rms_raw_before_sum_Nm"]
            print(name, {k: round(v, 3) for k, v in rms.items()})
            out.append((name, rms, res))
    return out


def test_diagnosis_beats_every_baseline_on_the_other_trajectory(cases):
    for name, rms, _ in cases:
        for base in ("URDF alone", "plain friction fit", "friction-only selection"):
            assert rms["diagnosis"] <= MARGIN * rms[base], (name, base, rms)


def test_physically_consistent_refit_transfers_better_than_least_squares(cases):
    assert sum(r["diagnosis"] for _, r, _ in cases) <= sum(r["least squares"] for _, r, _ in cases)
    for _, _, res in cases:  # and the model it would write has no non-physical value
        assert sum(len(f) for f in res.selection.flags) == 0 and res.extra["active_constraints"] is not None
