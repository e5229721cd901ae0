"""The real Franka Emika Panda log (Gaz et al. 2019) diagnosed with the example-robot-data URDF."""
import time

import numpy as np
import pytest

from tests.shared_data import shared_data


def _folder():
    return shared_data("panda-gaz2019")


pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not _folder().is_dir(),
                                 reason=f"real Panda log not found at {_folder()} (set VELOCE_PIN_SHARED_DATA)")]


@pytest.fixture(scope="module")
def result():
    from veloce_pin.diagnosis import diagnose
    from veloce_pin.diagnosis.urdf_model import UrdfModel
    from veloce_pin.measurement.logs import load_panda_gaz2019

    t0 = time.perf_counter()
    log = load_panda_gaz2019(_folder())
    model = UrdfModel("panda_description/urdf/panda.urdf", lock=["panda_finger_joint1", "panda_finger_joint2"])
    res = diagnose(log, model, heldout_fraction=0.3)
    return res, time.perf_counter() - t0


def test_panda_heldout_residual_cut_by_60_percent(result):
    res, _ = result  # (the wall time is not asserted: timing belongs in benchmarks)
    j = res.to_json()
    before, after = sum(j["residual_rms_before_Nm"]), sum(j["residual_rms_after_Nm"])
    assert before > 8.0  # the URDF really is off (about 10 N m summed)
    assert after <= 0.4 * before
    assert all(a < b for a, b in zip(j["residual_rms_after_Nm"], j["residual_rms_before_Nm"]))


def test_panda_raw_torque_heldout_residual_cut_by_60_percent(result):
    """The same held-out residual on the RAW measured torque (reference raw figures: about 10.9 N m
    summed for the URDF, 3.2 N m for a plain LS refit, 3.6 N m for the published Gaz et al. model);
    model torque = nominal + selected effects on the filtered motion. Criterion stated before measuring:
    the summed raw held-out RMS falls by >= 60 %, as the smoothed one."""
    res, _ = result
    j = res.to_json()
    before, after = sum(j["residual_rms_raw_before_Nm"]), sum(j["residual_rms_raw_after_Nm"])
    assert before >= sum(j["residual_rms_before_Nm"])  # the raw torque carries the noise the smoother removes
    assert after <= 0.4 * before
    print("raw held-out RMS per joint [N m]: before", [round(x, 3) for x in j["residual_rms_raw_before_Nm"]],
          "after", [round(x, 3) for x in j["residual_rms_raw_after_Nm"]], f"sum {before:.3f} -> {after:.3f}")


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


def _raw_heldout_sum(res) -> float:
    j = res.to_json()
    assert j["heldout_role"] == "tail" and len(j["segments"]) == 1
    return sum(j["residual_rms_raw_after_Nm"])


def test_panda_least_squares_route_not_worse_than_before_the_multi_log_workflow():
    """The unconstrained least-squares route (``physical=False``, ``--least-squares``) at the former fixed 50 ms
    filter window is unchanged by the multi-log / validation workflow: the summed raw held-out RMS is not worse than
    before that workflow (3.24 N m, i.e. 3.24122 N m; bound 3.2413 = that value rounded up; measured 3.201). With the
    window the diagnosis chooses (160 ms) the route gives 1.708 N m."""
    from veloce_pin.diagnosis import diagnose
    from veloce_pin.diagnosis.urdf_model import UrdfModel
    from veloce_pin.measurement.logs import load_panda_gaz2019

    model = UrdfModel("panda_description/urdf/panda.urdf", lock=["panda_finger_joint1", "panda_finger_joint2"])
    res = diagnose(load_panda_gaz2019(_folder()), model, physical=False, window_s=0.05)
    after = _raw_heldout_sum(res)
    print(f"Panda least-squares raw held-out summed RMS {after:.5f} N m")
    assert after <= 3.2413
    assert sum(len(f) for f in res.selection.flags) > 0  # and it has non-physical values (flagged, kept)


def test_panda_default_model_has_no_non_physical_value(result, tmp_path):
    """The default (physically consistent) diagnosis writes a model with zero non-physical values."""
    from model_checks import check_physical_model_file  # tests/ helper

    from veloce_pin.diagnosis.report import urdf_nominal_spec, write_outputs
    from veloce_pin.diagnosis.urdf_model import UrdfModel

    res, _ = result
    assert sum(len(f) for f in res.selection.flags) == 0 and res.to_json()["active_constraints"]
    # an effect the physically consistent refit sets on its bound (zero) is reported and not named
    named = {(name, joint) for joint, names in res.effects_by_joint().items() for name in names}
    for label in res.extra["constrained_to_zero"]:
        name, joint = label.split(" ")[0], label.rsplit(" ", 1)[1]
        assert (name, joint) not in named, label
    assert [id(st.candidate) for st in res.selection.steps] == [id(c) for c in res.selection.selected]
    write_outputs(res, tmp_path / "d", nominal=urdf_nominal_spec(
        "panda_description/urdf/panda.urdf", ["panda_finger_joint1", "panda_finger_joint2"]))
    check_physical_model_file(tmp_path / "d" / "augmented_model.yaml", UrdfModel(
        "panda_description/urdf/panda.urdf", lock=["panda_finger_joint1", "panda_finger_joint2"]))


def test_panda_default_raw_heldout_not_worse_than_before_the_multi_log_workflow(result):
    """The default route: held-out raw summed RMS <= 3.2413 N m with zero non-physical values (the other test of
    this module checks the written file). Measured: 1.734 N m with the filter window the diagnosis chooses (160 ms;
    at the former fixed 50 ms the same route gave 3.366 N m: the q'' of a 50 ms window, the derivative of the
    logged velocity, carries noise the rigid-body fit could only absorb with non-physical inertias)."""
    res, _ = result
    assert res.window_choice is not None and res.window_s > 0.05
    after = _raw_heldout_sum(res)
    print(f"Panda raw held-out summed RMS {after:.5f} N m; overlap {res.heldout_overlap['median_distance']:.3g}")
    assert after <= 3.2413


def test_panda_joints_1_to_4_scored_only(result):
    """`--joints 1-4`: the engine scores and fits joints 1-4 only (the URDF rnea still gets all 7 joints' state):
    nothing about joints 5-7 in the result, and the residual of joints 1-4 before equals the full run's."""
    from veloce_pin.diagnosis import diagnose
    from veloce_pin.diagnosis.urdf_model import UrdfModel
    from veloce_pin.measurement.logs import load_log

    full, _ = result
    model = UrdfModel("panda_description/urdf/panda.urdf", lock=["panda_finger_joint1", "panda_finger_joint2"])
    log = load_log(_folder(), joints=["1-4"], joint_names=model.joint_names)
    assert log.scored_joints == (0, 1, 2, 3)
    sub = diagnose(log, model, heldout_fraction=0.3, window_s=full.window_s)  # the full run's filter window
    j = sub.to_json()
    assert j["scored_joints"] == [1, 2, 3, 4] and j["joints"] == list(model.joint_names[:4])
    assert set(j["effects_by_joint"]) == {"1", "2", "3", "4"}
    assert all(set(e["joints"]) <= {1, 2, 3, 4} for e in j["effects"])
    for key in ("residual_rms_before_Nm", "residual_rms_after_Nm", "residual_rms_raw_before_Nm",
                "residual_rms_raw_after_Nm"):
        assert len(j[key]) == 4
    assert np.array_equal(sub.residual_before_Nm, full.residual_before_Nm[:, :4])
    assert np.array_equal(sub.residual_raw_before_Nm, full.residual_raw_before_Nm[:, :4])
    print("joints 1-4: raw held-out summed", round(sum(j["residual_rms_raw_after_Nm"]), 3), "full run's joints 1-4",
          round(sum(full.to_json()["residual_rms_raw_after_Nm"][:4]), 3), "named", sub.effects_by_joint())
