"""URDF generator and loader: committed files == generator output, yourdfpy loads it, the loader's tree."""

import os

import numpy as np
import pytest
import yaml

from veloce_pin.exceptions import ModelError
from veloce_pin.robot import urdf as U

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
URDF_PATH = os.path.join(ROOT, "urdf", U.URDF_NAME)
CLOSURES_PATH = os.path.join(ROOT, "urdf", U.CLOSURES_NAME)


def test_committed_files_equal_generator(params):
    with open(URDF_PATH) as fh:
        assert fh.read() == U.urdf_text(params), "urdf/veloce.urdf is stale: run `veloce-pin urdf --out urdf`"
    with open(CLOSURES_PATH) as fh:
        stale = "urdf/veloce_closures.yaml is stale: run `veloce-pin urdf --out urdf`"
        assert fh.read() == U.closures_text(params), stale


def test_write_urdf_deterministic(tmp_path, params):
    a = U.write_urdf(params, tmp_path / "a")
    b = U.write_urdf(params, tmp_path / "b")
    for x, y in zip(a, b):
        assert open(x).read() == open(y).read()
    assert not [f for f in os.listdir(tmp_path / "a") if ".tmp" in f]


def test_yourdfpy_loads_urdf():
    yourdfpy = pytest.importorskip("yourdfpy")
    r = yourdfpy.URDF.load(URDF_PATH, load_meshes=False, build_scene_graph=True)
    # 4 actuators + 16 universal angles + 6 plate + tool + nut
    assert r.num_actuated_joints == 28
    names = set(r.link_map)
    c = yaml.safe_load(open(CLOSURES_PATH))
    for pair in c["loop_closures"]:
        assert pair["frame1"] in names and pair["frame2"] in names
    assert r.joint_map["nut"].type == "continuous"
    assert r.link_map["rod_1_a"].inertial.mass == pytest.approx(0.05)


def test_closure_file_content(params):
    c = U.closures_dict(params)
    assert len(c["loop_closures"]) == 8
    assert c["helical_joints"][0]["joint"] == "nut"
    assert c["helical_joints"][0]["pitch_m_rad"] == pytest.approx(-params.geometry.screw_lead_m / (2 * np.pi),
                                                                  rel=1e-14)
    assert c["actuated_joints"] == [f"actuator_{i}" for i in range(1, 5)]
    # chains 2 and 4 on the lower half (params), 1 and 3 on the upper half
    halves = {p["name"]: p["frame2"].split("_sphere")[0] for p in c["loop_closures"]}
    assert halves["chain_2_rod_a"] == "plate_lower" and halves["chain_1_rod_b"] == "plate_upper"


def test_rod_inertia_modes():
    assert U.rod_inertia_diag_kgm2(0.05, 0.7, "point-mass") == pytest.approx((0.05 * 0.49 / 4, 0.05 * 0.49 / 4, 0.0))
    assert U.rod_inertia_diag_kgm2(0.05, 0.7, "uniform-rod") == pytest.approx((0.05 * 0.49 / 12, 0.05 * 0.49 / 12, 0.0))
    with pytest.raises(ValueError, match="forearm"):
        U.rod_inertia_diag_kgm2(0.05, 0.7, "spaghetti")


def test_loader_tree_structure(params):
    from veloce_pin.robot import closed_chain as cc
    r = cc.load_robot_files(URDF_PATH, CLOSURES_PATH, forearm="uniform-rod")
    m = r.model
    assert (m.nq, m.nv) == (28, 28)
    assert len(r.constraint_models) == 8
    assert r.actuated_v.tolist() == [0, 5, 10, 15] and len(r.passive_v) == 24
    assert m.joints[m.getJointId("nut")].shortname() == "JointModelHZ"
    # total mass: 4 rear arms + 8 rods + plate halves + tool + payload
    i = params.inertia
    total = (4 * i.rear_arm_mass_kg + 8 * i.forearm_rod_mass_kg + i.plate_upper_mass_kg + i.plate_lower_mass_kg
             + i.tool_mass_kg + i.payload_kg)
    assert sum(m.inertias[j].mass for j in range(m.njoints)) == pytest.approx(total, rel=1e-14)
    # the in-memory loader is the same model as the committed files
    r2 = cc.load_robot(params, forearm="uniform-rod")
    assert [n for n in r2.model.names] == [n for n in m.names]
    for j in range(m.njoints):
        assert np.allclose(r2.model.inertias[j].matrix(), m.inertias[j].matrix(), atol=1e-15)


def test_loader_errors(tmp_path, params):
    from veloce_pin.robot import closed_chain as cc
    c = U.closures_dict(params)
    c["loop_closures"][3]["frame2"] = "plate_nowhere_sphere"
    (tmp_path / "veloce_closures.yaml").write_text(yaml.safe_dump(c))
    (tmp_path / "veloce.urdf").write_text(U.urdf_text(params))
    with pytest.raises(ModelError, match="plate_nowhere_sphere"):
        cc.load_robot_files(tmp_path / "veloce.urdf")
    (tmp_path / "bad.urdf").write_text("<robot><link name='a'/>")
    with pytest.raises(ModelError, match="bad.urdf"):
        cc.load_robot_files(tmp_path / "bad.urdf", tmp_path / "veloce_closures.yaml")
    with pytest.raises(ModelError, match="missing.yaml"):
        cc.load_robot_files(tmp_path / "veloce.urdf", tmp_path / "missing.yaml")
