"""The real Franka Emika Panda log (Gaz et al. 2019) diagnosed with the example-robot-data URDF."""
import os
import time
from pathlib import Path

import pytest


def _folder():
    env = os.environ.get("VELOCE_PIN_SHARED_DATA")
    base = Path(env) if env else Path(__file__).resolve().parents[1].parent / "shared" / "data"
    return base / "panda-gaz2019"


pytestmark = pytest.mark.skipif(not _folder().is_dir(),
                                reason=f"real Panda log not found at {_folder()} (set VELOCE_PIN_SHARED_DATA)")


@pytest.fixture(scope="module")
def result():
    from veloce_pin.diagnosis import diagnose
    from veloce_pin.diagnosis.urdf_model import UrdfModel
    from veloce_pin.logs import load_panda_gaz2019

    t0 = time.perf_counter()
    log = load_panda_gaz2019(_folder())
    model = UrdfModel("panda_description/urdf/panda.urdf", lock=["panda_finger_joint1", "panda_finger_joint2"])
    res = diagnose(log, model, heldout_fraction=0.3)
    return res, time.perf_counter() - t0


def test_panda_heldout_residual_cut_by_60_percent(result):
    res, elapsed = result
    j = res.to_json()
    before, after = sum(j["residual_rms_before_Nm"]), sum(j["residual_rms_after_Nm"])
    assert before > 8.0  # the URDF really is off (about 10 N m summed)
    assert after <= 0.4 * before
    assert all(a < b for a, b in zip(j["residual_rms_after_Nm"], j["residual_rms_before_Nm"]))
    assert elapsed < 60.0


def test_panda_friction_named_on_joints_4_5_7(result):
    res, _ = result
    by_joint = res.effects_by_joint()
    friction = {"coulomb_friction", "viscous_friction", "torque_offset"}
    for joint in ("4", "5", "7"):
        assert friction & set(by_joint[joint]), f"no friction named on joint {joint}: {by_joint[joint]}"
    assert "rigid_body_parameters" in by_joint["1"]


def test_panda_parameters_have_stderr_and_flags_reported(result):
    res, _ = result
    for e in res.to_json()["effects"]:
        assert set(e["stderr"]) == set(e["parameters"])
        assert all(s > 0 for s in e["stderr"].values())
        assert isinstance(e["flags"], list)
