"""Checks shared by the diagnosis tests (not a test module)."""
import numpy as np
import yaml

from veloce_pin.diagnosis.physical import pseudo_inertia


def check_physical_model_file(path, model):
    """A written model file has zero non-physical values: every link's pseudo-inertia PD, friction and actuator
    inertia >= 0, torque gains 1 + g > 0, no flag."""
    spec = yaml.safe_load(open(path))
    n_checked = 0
    for items in spec["joints"].values():
        for it in items:
            assert it["flags"] == [], it
            p = {k: v["value"] for k, v in it["parameters"].items()}
            if it["effect"] in ("coulomb_friction", "viscous_friction", "stribeck_friction", "actuator_inertia"):
                assert all(v >= 0 for v in p.values()), it
            if it["effect"] == "torque_gain":
                assert 1 + p["g"] > 0, it
            n_checked += 1
    for it in spec["block_effects"]:
        assert it["flags"] == [], it
        if it["effect"] == "rigid_body_parameters":
            names = list(it["standard_parameters"])
            vals = np.array([it["standard_parameters"][k] for k in names])
            assert vals.size == 10 * len(model.joint_names) and names == list(model.standard_names())
            for i in range(vals.size // 10):
                assert np.linalg.eigvalsh(pseudo_inertia(vals[10 * i:10 * i + 10]))[0] > 0, f"link {i + 1}"
            n_checked += 1
    assert "physical" in spec
    return n_checked
