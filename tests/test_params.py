import numpy as np
import pytest

from veloce_pin.exceptions import ParameterError
from veloce_pin.params import SPEC, TABLE_I, default_params, load_params


def test_every_entry_has_unit_and_source():
    for sec, entries in SPEC.items():
        for key, e in entries.items():
            assert e.unit, f"{sec}.{key} has no unit"
            assert e.source.startswith(("published", "ASSUMED")), f"{sec}.{key}: {e.source}"


def test_published_values_match_paper(params):
    assert params.actuator.rotor_inertia_kgm2 == 0.0041
    assert params.inertia.rear_arm_inertia_kgm2 == 0.0085
    assert params.actuator.total_inertia_as_published_kgm2 == 0.0126
    assert params.actuator.damping_Nms_rad == 0.0024
    assert params.control.kp_Nm_rad == 4000 and params.control.kv_Nms_rad == 6
    np.testing.assert_array_equal(params.friction.coulomb_Nm, TABLE_I["coulomb_Nm"])
    np.testing.assert_array_equal(params.friction.offset_Nm, TABLE_I["offset_Nm"])
    # joint III viscous is non-physical in Table I; the default takes its magnitude (ASSUMED)
    assert TABLE_I["viscous_Nms_rad"][2] < 0 < params.friction.viscous_Nms_rad[2]


@pytest.mark.parametrize("suffix", [".yaml", ".toml", ".json", ".txt"])
def test_round_trip_and_user_file(tmp_path, params, suffix):
    """save writes the format its suffix names (YAML by default), the one load_params reads back; a TOML file written
    by hand loads too."""
    path = tmp_path / f"p{suffix}"
    params.save(path)
    assert load_params(path) == params
    if suffix == ".toml":
        lines = []
        for sec, vals in params.to_dict().items():
            lines.append(f"[{sec}]")
            for k, v in vals.items():
                lines.append(f"{k} = {v!r}")
        path.write_text("\n".join(lines) + "\n")
    q = load_params(path)
    assert q == params
    heavier = q.with_overrides({"inertia": {"plate_upper_mass_kg": 0.3}})
    assert heavier.plate_masses_kg[0] == pytest.approx(params.plate_masses_kg[0] + 0.1)


def _bad(tmp_path, mutate):
    d = default_params().to_dict()
    mutate(d)
    import yaml
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(d))
    return f


@pytest.mark.parametrize("mutate, words", [
    (lambda d: d["inertia"].update(rear_arm_mass_kg=-0.1), ["inertia.rear_arm_mass_kg", "> 0"]),
    (lambda d: d["inertia"].pop("tool_mass_kg"), ["missing key", "inertia.tool_mass_kg"]),
    (lambda d: d["geometry"].update(typo_m=1.0), ["unknown key", "geometry.typo_m"]),
    (lambda d: d["friction"].update(coulomb_Nm=[0.1, 0.2]), ["friction.coulomb_Nm", "list of 4"]),
    (lambda d: d["friction"].update(viscous_Nms_rad=[0.1, -0.2, 0.1, 0.1]), ["viscous_Nms_rad", "joint 2"]),
    (lambda d: d["inertia"].update(rear_arm_inertia_kgm2=0.001), ["rear_arm_inertia_kgm2", "positive definite"]),
    (lambda d: d.pop("control"), ["missing section 'control'"]),
    # beyond any robot: 1e300 kg gave inf / NaN torques; coinciding chains a singular kinematics
    (lambda d: d["inertia"].update(plate_upper_mass_kg=1e300), ["plate_upper_mass_kg", "credible magnitude"]),
    (lambda d: d["geometry"].update(actuator_azimuth_deg=[0.0, 0.0, 180.0, 270.0]),
     ["actuator_azimuth_deg", "joints 1 and 2", "singular"]),
    (lambda d: d["geometry"].update(actuator_azimuth_deg=[0.0, 90.0, 180.0, 359.5]),
     ["actuator_azimuth_deg", "joints 1 and 4", "0.5 deg"]),
    # a length in mm written as m, azimuths written in radians (chains 1.6 deg apart): no usable home pose
    (lambda d: d["geometry"].update(base_radius_m=200.0), ["'geometry'", "cannot reach its own home pose", "chain"]),
    (lambda d: d["geometry"].update(actuator_azimuth_deg=[0.0, 1.5708, 3.1416, 4.7124]),
     ["'geometry'", "near-singular at its home pose", "> 100"]),
])
def test_bad_files_name_the_key(tmp_path, mutate, words):
    f = _bad(tmp_path, mutate)
    with pytest.raises(ParameterError) as exc:
        load_params(f)
    msg = str(exc.value)
    assert str(f) in msg
    for w in words:
        assert w in msg


def test_plate_mass_matrix_coupling(params):
    M = params.plate_mass_matrix
    m_up, m_low = params.plate_masses_kg
    k = params.screw_k_m_rad
    assert M[2, 3] == pytest.approx(m_low * k) and M[0, 3] == 0
    assert M[3, 3] == pytest.approx(params.inertia.tool_inertia_kgm2 + m_low * k * k)
    assert np.all(np.linalg.eigvalsh(M) > 0)
