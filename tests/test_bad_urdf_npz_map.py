"""Bad URDF inertials and axes, non-real FloBaRoID .npz arrays and bad --map files: ``diagnose`` exits 2 with one
stderr line naming the file and the link / joint / key, before any fitting; nothing else reaches file descriptor 2
(no urdfdom ``Error:`` line, no numpy warning). Each test writes its own inputs into ``tmp_path``."""

from __future__ import annotations

import numpy as np
import pytest
from cli_checks import ONE_JOINT_URDF, fails  # tests/ helper

from tests.shared_data import shared_data
from veloce_pin.diagnosis.urdf_model import check_urdf
from veloce_pin.measurement.logs import load_log
from veloce_pin.measurement.readers import read_flobaroid_npz

KUKA_URDF = shared_data("kuka-lwr4-flobaroid") / "kuka_lwr4.urdf"
N = 50  # samples of the synthetic logs

def npz_log(path, n_joints: int, **arrays):
    """A FloBaRoID .npz of ``n_joints`` joints moving sinusoidally, arrays replaced by ``arrays``."""
    t = 1.7e9 + np.arange(N) * 4e-3
    q = np.sin(np.outer(t - t[0], np.arange(1, n_joints + 1)))
    d = {"times": t, "positions": q, "velocities": np.cos(q), "torques": 0.1 * q}
    d.update(arrays)
    np.savez(path, **d)
    return path


def one_joint_urdf(tmp_path):
    p = tmp_path / "one.urdf"
    p.write_text(ONE_JOINT_URDF)
    return p


# ------------------------------------------------------------------------------------------------- URDF
@pytest.fixture
def kuka_text():
    if not KUKA_URDF.is_file():
        pytest.skip(f"shared KUKA URDF not found at {KUKA_URDF} (set VELOCE_PIN_SHARED_DATA)")
    return KUKA_URDF.read_text()


def _edit(text: str, element: str, old: str, new: str) -> str:
    """``text`` with the first ``old`` after ``element`` (the start of a link or joint) replaced by ``new``."""
    i = text.index(old, text.index(element))
    return text[:i] + new + text[i + len(old):]


LINK2, JOINT1 = '<link name="lwr_2_link"', '<joint name="lwr_1_joint"'
URDF_CASES = [  # (id, element, old, new, words of the line)
    ("mass-nan", LINK2, '<mass value="2.7"/>', '<mass value="nan"/>', ("lwr_2_link", "mass 'nan'")),
    ("mass-word", LINK2, '<mass value="2.7"/>', '<mass value="heavy"/>', ("lwr_2_link", "mass 'heavy'")),
    ("mass-negative", LINK2, '<mass value="2.7"/>', '<mass value="-2.7"/>', ("lwr_2_link", "mass '-2.7'", ">= 0")),
    ("mass-missing", LINK2, '<mass value="2.7"/>', '<mass/>', ("lwr_2_link", "mass (missing)")),
    ("inertia-negative", LINK2, 'ixx="0.01845"', 'ixx="-5"', ("lwr_2_link", "ixx", "< 0")),
    ("inertia-inf", LINK2, 'izz="0.01602"', 'izz="inf"', ("lwr_2_link", "inertia izz 'inf'")),
    ("inertia-missing-entry", LINK2, ' iyz="0"', "", ("lwr_2_link", "inertia iyz (missing)")),
    ("axis-zero", JOINT1, '<axis xyz="0 -1 0"/>', '<axis xyz="0 0 0"/>', ("lwr_1_joint", "axis xyz '0 0 0'")),
    ("axis-nan", JOINT1, '<axis xyz="0 -1 0"/>', '<axis xyz="0 nan 0"/>', ("lwr_1_joint", "axis xyz")),
    ("joint-origin-nan", JOINT1, 'xyz="0 0 0.2005"', 'xyz="0 0 nan"', ("lwr_1_joint", "origin xyz")),
    ("limits-swapped", JOINT1, 'lower="-2.09439510239" upper="2.09439510239"',
     'lower="2.09439510239" upper="-2.09439510239"', ("lwr_1_joint", "limit lower 2.0944 rad is above upper")),
    ("limit-word", JOINT1, 'upper="2.09439510239"', 'upper="max"', ("lwr_1_joint", "limit upper 'max'")),
    ("inertial-origin-short", LINK2, 'rpy="0 0 0"', 'rpy="0 0"', ("lwr_2_link", "inertial origin rpy")),
]


@pytest.mark.parametrize("case", URDF_CASES, ids=[c[0] for c in URDF_CASES])
def test_bad_urdf_value_is_one_line_naming_the_link_or_joint(case, kuka_text, tmp_path, capfd):
    _, element, old, new, words = case
    urdf = tmp_path / "bad.urdf"
    urdf.write_text(_edit(kuka_text, element, old, new))
    line = fails(capfd, "diagnose", npz_log(tmp_path / "log.npz", 7), "--urdf", urdf)
    for w in ("bad.urdf", *words):
        assert w in line, line


def test_urdf_that_is_not_xml_is_one_line(kuka_text, tmp_path, capfd):
    urdf = tmp_path / "cut.urdf"
    urdf.write_text(kuka_text[: len(kuka_text) // 2])
    line = fails(capfd, "diagnose", npz_log(tmp_path / "log.npz", 7), "--urdf", urdf)
    assert "cut.urdf" in line and "not valid XML" in line, line


def test_urdf_without_movable_joint_is_one_line(tmp_path, capfd):
    urdf = tmp_path / "fixed.urdf"
    urdf.write_text('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="fixed"><parent link="a"/>'
                    '<child link="b"/></joint></robot>')
    line = fails(capfd, "diagnose", npz_log(tmp_path / "log.npz", 1), "--urdf", urdf)
    assert "fixed.urdf" in line and "no movable joint" in line, line


def test_valid_urdfs_pass_the_check(kuka_text, tmp_path):
    """The shared KUKA URDF, a massless link with zero inertia, an inertia that is zero up to round-off and an
    indefinite one of non-negative moments pass."""
    (tmp_path / "kuka.urdf").write_text(kuka_text)
    check_urdf(tmp_path / "kuka.urdf")
    text = ONE_JOINT_URDF.replace('<link name="base"/>', '<link name="base"><inertial><mass value="0"/><inertia '
                                  'ixx="0" ixy="0" ixz="2.4e-35" iyy="0" iyz="0" izz="0"/></inertial></link>')
    (tmp_path / "zero.urdf").write_text(text)
    check_urdf(tmp_path / "zero.urdf")
    # non-negative moments with an inconsistent product (indefinite, as in some published URDFs) are accepted
    (tmp_path / "indefinite.urdf").write_text(kuka_text.replace('ixy="0"', 'ixy="0.5"', 1))
    check_urdf(tmp_path / "indefinite.urdf")


@pytest.mark.parametrize("attr, value, words", [("mass", "abc", ("mass 'abc'", "finite number >= 0")),
                                                 ("izz", "-0.5", ("izz = -0.5", "< 0"))])
def test_veloce_urdf_loader_applies_the_same_rules(tmp_path, attr, value, words):
    """VELOCE's own URDF loader (closed_chain.load_robot_files) refuses what the generic one refuses, naming the file
    and the link (it used to raise a bare ValueError on a word for a mass)."""
    import re
    import shutil
    from pathlib import Path

    from veloce_pin.exceptions import ModelError
    from veloce_pin.robot.closed_chain import load_robot_files

    urdf = Path(__file__).resolve().parents[1] / "urdf"
    text = (urdf / "veloce.urdf").read_text()
    pattern = r'<mass value="[^"]*"' if attr == "mass" else r'izz="[^"]*"'
    bad = re.sub(pattern, (f'<mass value="{value}"' if attr == "mass" else f'izz="{value}"'), text, count=1)
    assert bad != text
    (tmp_path / "veloce.urdf").write_text(bad)
    shutil.copy(urdf / "veloce_closures.yaml", tmp_path)
    with pytest.raises(ModelError) as err:
        load_robot_files(tmp_path / "veloce.urdf")
    msg = str(err.value)
    assert str(tmp_path / "veloce.urdf") in msg and "link '" in msg and all(w in msg for w in words), msg


# ------------------------------------------------------------------------------------------------- FloBaRoID .npz
NPZ_CASES = [  # (key, array of N samples of 1 joint)
    ("torques", np.full((N, 1), 1 + 2j)),
    ("torques", np.ones((N, 1), dtype=bool)),
    ("torques", np.full((N, 1), "1.0")),
    ("torques", np.full((N, 1), 1.0, dtype=object)),
    ("velocities", np.full((N, 1), 1j)),
    ("times", np.arange(N).astype("datetime64[ms]")),
]


@pytest.mark.parametrize("key, array", NPZ_CASES, ids=[f"{k}-{a.dtype}" for k, a in NPZ_CASES])
def test_npz_array_that_is_not_real_numbers_is_one_line(key, array, tmp_path, capfd):
    log = npz_log(tmp_path / "bad.npz", 1, **{key: array})
    line = fails(capfd, "diagnose", log, "--urdf", one_joint_urdf(tmp_path))
    assert "bad.npz" in line and f"'{key}'" in line and "numeric" in line, line


def test_npz_integer_arrays_are_read_as_numbers(tmp_path):
    p = npz_log(tmp_path / "int.npz", 1, times=np.arange(N), positions=np.arange(N, dtype=np.int32)[:, None],
                torques=np.ones((N, 1), dtype=np.uint8))
    cols, _ = read_flobaroid_npz(p)
    np.testing.assert_array_equal(cols["q1_rad"], np.arange(N))
    assert cols["tau1_Nm"].dtype == float


# ------------------------------------------------------------------------------------------------- --map
def mapped_csv(tmp_path):
    p = tmp_path / "mine.csv"
    t = np.arange(N) * 4e-3
    p.write_text("time,pos_0,eff_0\n" + "".join(f"{a:.17g},{np.sin(a):.17g},{np.cos(a):.17g}\n" for a in t))
    return p


MAP_CASES = [  # (id, map file text, words of the line besides the map file)
    ("unknown-key", "t: time\nq{i}: pos_{i-1}\ntau{i}: eff_{i-1}\ntau_1_Nm: eff_0\n",
     ("'tau_1_Nm'", "not a column", "tauK_Nm", "{i}")),
    ("scale-bool", "t: time\nq{i}: {column: 'pos_{i-1}', scale: true}\ntau{i}: eff_{i-1}\n", ("'q{i}'", "scale")),
    ("scale-word", "t: time\nq{i}: {column: 'pos_{i-1}', scale: deg}\ntau{i}: eff_{i-1}\n", ("'q{i}'", "'deg'")),
    ("scale-zero", "t: time\nq{i}: pos_{i-1}\ntau{i}: {column: 'eff_{i-1}', scale: 0}\n", ("'tau{i}'", "non-zero")),
    ("offset-nan", "t: {column: time, offset: .nan}\nq{i}: pos_{i-1}\ntau{i}: eff_{i-1}\n", ("'t'", "offset")),
    ("spec-typo", "t: time\nq1: {column: pos_0, scal: 2}\ntau1: eff_0\n", ("'q1'", "scal")),
    ("list-long", "t: time\nq{i}: {column: 'pos_{i-1}', offset: [0.0, 1.0]}\ntau{i}: eff_{i-1}\n",
     ("'q{i}'", "2 offsets", "1 joint(s)")),
    ("list-short", "t: time\nq{i}: {column: 'pos_{i-1}', scale: []}\ntau{i}: eff_{i-1}\n", ("'q{i}'", "joint 1")),
    ("n-joints", "n_joints: 0\nt: time\nq{i}: pos_{i-1}\ntau{i}: eff_{i-1}\n", ("'n_joints'",)),
    ("missing-column", "t: time\nq{i}: position_{i}\ntau{i}: eff_{i-1}\n", ("mine.csv", "position_1")),
    ("no-time", "q{i}: pos_{i-1}\ntau{i}: eff_{i-1}\n", ("mine.csv", "t_s")),
    # a short key and its long form are one schema column: the later entry would replace the earlier silently
    ("alias-twice", "t: time\nq1: pos_0\nq1_rad: eff_0\ntau1: eff_0\n", ("'q1'", "'q1_rad'", "both map")),
    ("pattern-alias-twice", "t: time\nq{i}: pos_{i-1}\nq{i}_rad: eff_{i-1}\ntau{i}: eff_{i-1}\n",
     ("'q{i}'", "'q{i}_rad'", "both map")),
    ("key-twice", "t: time\nq{i}: pos_{i-1}\ntau{i}: eff_{i-1}\nt: eff_0\n", ("line 4", "'t'", "twice")),
]


@pytest.mark.parametrize("case", MAP_CASES, ids=[c[0] for c in MAP_CASES])
def test_bad_map_is_one_line_naming_the_map_file_and_entry(case, tmp_path, capfd):
    _, text, words = case
    (tmp_path / "m.yaml").write_text(text)
    line = fails(capfd, "diagnose", mapped_csv(tmp_path), "--urdf", one_joint_urdf(tmp_path), "--map",
                 tmp_path / "m.yaml")
    for w in ("m.yaml", *words):
        assert w in line, line


def test_map_scale_in_exponent_notation_is_a_number(tmp_path):
    """PyYAML (YAML 1.1) reads ``1e-3`` as text: it is still taken as the number."""
    (tmp_path / "m.yaml").write_text("t: {column: time, scale: 1e3}\nq{i}: pos_{i-1}\ntau{i}: eff_{i-1}\n")
    log = load_log(mapped_csv(tmp_path), mapping=tmp_path / "m.yaml")
    np.testing.assert_allclose(log.t_s, np.arange(N) * 4.0, rtol=1e-12)
