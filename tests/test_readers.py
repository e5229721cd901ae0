"""Logs as they come: format detection by content, robust text, FloBaRoID .npz, ROS 2 bags (sqlite3 and MCAP,
written here with rosbags), mapping patterns, --joints, segments (gaps, time resets, concatenation) and the
per-segment signal pipeline."""
from pathlib import Path

import numpy as np
import pytest

from tests.shared_data import shared_data
from tests.test_diagnosis_generic import ZeroModel
from veloce_pin.cli import main
from veloce_pin.exceptions import ArgumentError, DataError, LogFormatError
from veloce_pin.measurement.logs import (
    SEGMENT_GAP_STEPS,
    Log,
    concatenate_logs,
    detect_segments,
    load_log,
    read_csv_mapped,
    write_log,
)
from veloce_pin.measurement.mapping import expand_mapping, parse_joint_selection
from veloce_pin.measurement.readers import KNOWN_FORMATS, detect_format
from veloce_pin.measurement.signals import PRESETS, prepare_signals

HEAD = "t_s,q1_rad,q2_rad,tau1_Nm,tau2_Nm"
ROWS = ["0,0.1,0.2,1,2", "0.001,0.11,0.21,1.5,2.5", "0.002,0.12,0.22,1.25,2.25"]


def _kuka():
    return shared_data("kuka-lwr4-flobaroid")


def _one_line(exc_info):
    msg = str(exc_info.value)
    assert "\n" not in msg
    return msg


# ------------------------------------------------------------------------------------------- text robustness
def test_bom_semicolon_and_tab_csv_read_like_the_plain_one(tmp_path):
    plain = tmp_path / "plain.csv"
    plain.write_text(HEAD + "\n" + "\n".join(ROWS) + "\n")
    ref = load_log(plain)
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    semi = tmp_path / "semi.csv"
    semi.write_text(plain.read_text().replace(",", ";"))
    tab = tmp_path / "tab.csv"
    tab.write_text(plain.read_text().replace(",", "\t"))
    for p in (bom, semi, tab):
        log = load_log(p)
        for a in ("t_s", "q_rad", "tau_Nm"):
            np.testing.assert_array_equal(getattr(log, a), getattr(ref, a))


@pytest.mark.parametrize("field", ["1_0", "\u0661\u0662", "\uff11"])
def test_numbers_float_takes_but_no_log_holds_are_refused(tmp_path, field):
    """float() reads '1_0' as 10 and Arabic-Indic or full-width digits as numbers; a log field never is one."""
    rows = list(ROWS)
    parts = rows[1].split(",")
    parts[1] = field
    rows[1] = ",".join(parts)
    p = tmp_path / "odd.csv"
    p.write_text(HEAD + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
    with pytest.raises(LogFormatError, match=f"data row 2: '{field}' is not a number"):
        load_log(p)


def test_leading_blank_lines_are_skipped_and_a_comment_line_is_named(tmp_path):
    p = tmp_path / "blank.csv"
    p.write_text("\n\n" + HEAD + "\n" + "\n".join(ROWS) + "\n")
    assert load_log(p).n_samples == len(ROWS)
    p = tmp_path / "comment.csv"
    p.write_text("# recorded on the test bench\n" + HEAD + "\n" + "\n".join(ROWS) + "\n")
    with pytest.raises(LogFormatError, match="first line is a '#' comment"):
        load_log(p)


def test_blank_separated_and_decimal_comma_say_separator(tmp_path):
    p = tmp_path / "blank.csv"
    p.write_text(HEAD.replace(",", " ") + "\n" + "\n".join(r.replace(",", " ") for r in ROWS) + "\n")
    with pytest.raises(LogFormatError) as ei:
        load_log(p)
    assert "separator ','" in _one_line(ei) and "blanks" in str(ei.value)
    p.write_text(HEAD.replace(",", ";") + "\n0;0,1;0,2;1;2\n0,001;0,11;0,21;1;2\n")
    with pytest.raises(LogFormatError, match="decimal comma"):
        load_log(p)


def test_binary_and_non_utf8_files_give_one_line_with_the_known_formats(tmp_path):
    b = tmp_path / "blob.csv"
    b.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(LogFormatError) as ei:
        load_log(b)
    msg = _one_line(ei)
    assert str(b) in msg and "known formats" in msg and "FloBaRoID .npz" in msg and "ROS 2 bag" in msg
    latin = tmp_path / "latin.csv"
    latin.write_bytes((HEAD + "\n" + "\n".join(ROWS) + "\n# caf\xe9\n").encode("latin-1"))
    with pytest.raises(LogFormatError) as ei:
        load_log(latin)
    assert "not UTF-8" in _one_line(ei) and KNOWN_FORMATS in str(ei.value)
    zipjunk = tmp_path / "bad.npz"
    zipjunk.write_bytes(b"PK\x03\x04" + b"\x00" * 60)
    with pytest.raises(LogFormatError) as ei:
        load_log(zipjunk)
    assert "numpy .npz" in _one_line(ei)
    with pytest.raises(LogFormatError, match="no such log file"):
        load_log(tmp_path / "missing.csv")
    (tmp_path / "folder").mkdir()
    with pytest.raises(LogFormatError) as ei:
        load_log(tmp_path / "folder")
    assert "known formats" in _one_line(ei)


def test_cli_binary_log_is_one_line(tmp_path, capsys):
    b = tmp_path / "blob.bin"
    b.write_bytes(bytes(range(256)))
    assert main(["diagnose", str(b), "--model", "consistent"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "known formats" in err and str(b) in err


def test_cli_joints_and_topic_errors_are_one_line(tmp_path, capsys):
    p = tmp_path / "a.csv"
    p.write_text("t_s,q1_rad,q2_rad,q3_rad,q4_rad,tau1_Nm,tau2_Nm,tau3_Nm,tau4_Nm\n0,0,0,0,0,1,1,1,1\n"
                 "0.001,0,0,0,0,1,1,1,1\n")
    assert main(["diagnose", str(p), "--model", "consistent", "--joints", "2-9"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "outside the joints 1..4" in err
    assert main(["diagnose", str(p), "--model", "consistent", "--topic", "/js"]) == 2
    assert "--topic applies to ROS bags" in capsys.readouterr().err


# ------------------------------------------------------------------------------------------------- FloBaRoID npz
def _npz(tmp_path, N=400, n=3, t0=1.46e9, name="m.npz", **extra):
    rng = np.random.default_rng(2)
    t = t0 + np.cumsum(rng.uniform(3.4e-3, 6.5e-3, N))
    q = np.sin(t[:, None] - t0 + np.arange(n))
    d = dict(times=t, positions=q, velocities=np.cos(t[:, None] - t0 + np.arange(n)),
             accelerations=-q, torques=rng.normal(size=(N, n)), target_positions=q + 0.01)
    d.update(extra)
    p = tmp_path / name
    with open(p, "wb") as fh:
        np.savez(fh, **d)
    return p, d


def test_flobaroid_npz(tmp_path):
    p, d = _npz(tmp_path)
    assert detect_format(p) == "npz"
    log = load_log(p)
    assert log.t_s[0] == 0.0 and log.meta["t0_unix_s"] == d["times"][0] and log.meta["format"] == "flobaroid-npz"
    np.testing.assert_allclose(log.t_s, d["times"] - d["times"][0], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(log.q_rad, d["positions"])
    np.testing.assert_array_equal(log.dq_rad_s, d["velocities"])  # measured velocity is the Log's dq
    np.testing.assert_array_equal(log.tau_Nm, d["torques"])
    np.testing.assert_array_equal(log.q_ref_rad, d["target_positions"])
    assert log.n_segments == 1
    bad, _ = _npz(tmp_path, name="bad.npz")
    with open(bad, "wb") as fh:
        np.savez(fh, times=d["times"], positions=d["positions"])
    with pytest.raises(LogFormatError, match=r"without key\(s\) \['torques'\]"):
        load_log(bad)
    with pytest.raises(ArgumentError, match="--map applies to CSV"):
        load_log(p, mapping={"t_s": "x"})


@pytest.mark.skipif(not _kuka().is_dir(), reason="shared KUKA data (../shared/data/kuka-lwr4-flobaroid) absent")
def test_kuka_flobaroid_logs(tmp_path):
    logs = [load_log(_kuka() / f"measurements_{k}.npz") for k in (1, 2)]
    for log in logs:
        assert log.q_rad.shape == (5027, 7) and log.dq_rad_s.shape == (5027, 7) and log.tau_Nm.shape == (5027, 7)
        dt = np.diff(log.t_s)
        assert 3.0e-3 < dt.min() < 3.5e-3 and abs(np.median(dt) - 5.0e-3) < 1e-5 and 6.5e-3 < dt.max() < 7.0e-3
        assert abs(log.t_s[-1] - 25.13) < 0.01 and log.n_segments == 1
    both = concatenate_logs(logs)
    assert both.segments == [(0, 5027), (5027, 10054)]
    # the raw epoch stamps of the two runs in one file: the real pause between them is a segment boundary
    raw = [np.load(_kuka() / f"measurements_{k}.npz", allow_pickle=False) for k in (1, 2)]
    p = tmp_path / "both.npz"
    with open(p, "wb") as fh:
        np.savez(fh, **{k: np.concatenate([r[k] for r in raw]) for k in ("times", "positions", "velocities",
                                                                              "torques")})
    joined = load_log(p)
    assert joined.segments == [(0, 5027), (5027, 10054)]
    sig = prepare_signals(joined, "diagnosis")
    n1, n2 = (prepare_signals(lg, "diagnosis").n_samples for lg in logs)
    assert sig.segments == [(0, n1), (n1, n1 + n2)] and 5010 < n1 < 5020  # 25 ms (~5 samples) trimmed per end


# ------------------------------------------------------------------------------------------------- ROS 2 bags
def _write_bag(path, storage, topics=("/joint_states",), names=("j1", "j2", "j3"), N=60, shuffle=True,
               extra_velocity=False):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    JointState = ts.types["sensor_msgs/msg/JointState"]
    Header = ts.types["std_msgs/msg/Header"]
    Time = ts.types["builtin_interfaces/msg/Time"]
    plugin = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}[storage]
    truth = {}
    with Writer(path, version=8, storage_plugin=plugin) as w:
        for topic in topics:
            conn = w.add_connection(topic, JointState.__msgtype__, typestore=ts)
            for k in range(N):
                t_ns = 1_700_000_000_000_000_000 + k * 2_000_000 + (k % 3) * 100_000  # ~500 Hz, jittered
                order = list(names)[::-1] if (shuffle and k % 2) else list(names)  # name order changes per message
                q = {nm: 0.1 * (j + 1) + 1e-3 * k for j, nm in enumerate(names)}
                dq = {nm: 0.5 * (j + 1) for j, nm in enumerate(names)}
                tau = {nm: float(j + 1) + 0.01 * k for j, nm in enumerate(names)}
                msg = JointState(header=Header(stamp=Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9), frame_id=""),
                                 name=order, position=np.array([q[nm] for nm in order]),
                                 velocity=np.array([dq[nm] for nm in order] + [0.0] * extra_velocity),
                                 effort=np.array([tau[nm] for nm in order]))
                w.write(conn, t_ns, ts.serialize_cdr(msg, JointState.__msgtype__))
                truth.setdefault(topic, []).append((t_ns, q, dq, tau))
    return truth


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_ros2_bag_joint_state(tmp_path, storage):
    bag = tmp_path / f"bag_{storage}"
    truth = _write_bag(bag, storage)["/joint_states"]
    assert detect_format(bag) == "rosbag2"
    storage_file = next(f for f in bag.iterdir() if f.suffix in (".db3", ".mcap"))
    assert detect_format(storage_file) == {"sqlite3": "sqlite", "mcap": "mcap"}[storage]
    for src in (bag, storage_file):
        log = load_log(src)
        assert log.joint_names == ("j1", "j2", "j3") and log.n_samples == 60 and log.n_segments == 1
        t_ns = np.array([x[0] for x in truth])
        np.testing.assert_allclose(log.t_s, (t_ns - t_ns[0]) * 1e-9, rtol=0, atol=1e-15)  # ns resolution kept
        np.testing.assert_allclose(log.q_rad, [[x[1][nm] for nm in ("j1", "j2", "j3")] for x in truth], atol=1e-15)
        np.testing.assert_allclose(log.tau_Nm, [[x[3][nm] for nm in ("j1", "j2", "j3")] for x in truth], atol=1e-15)
        np.testing.assert_allclose(log.dq_rad_s[:, 2], 1.5, atol=1e-15)
    # the URDF's joint order, not the message order; a name selection resolves against it
    log = load_log(bag, joint_names=["j3", "j1", "j2"], joints=["j1"])
    np.testing.assert_allclose(log.q_rad[:, 0], [x[1]["j3"] for x in truth], atol=1e-15)
    assert log.joint_names == ("j3", "j1", "j2") and log.scored_joints == (1,)
    assert load_log(write_log(tmp_path / f"{storage}.csv", log)).joint_names == ("j3", "j1", "j2")
    with pytest.raises(LogFormatError, match=r"lacks joint\(s\) \['torso'\]"):
        load_log(bag, joint_names=["j1", "torso"])


def test_ros2_bag_naming_a_joint_twice_is_refused(tmp_path):
    """A JointState message naming one joint twice: which of its two columns is the joint's cannot be told."""
    bag = tmp_path / "twice"
    _write_bag(bag, "sqlite3", names=("j1", "j2", "j1"), shuffle=False)
    with pytest.raises(LogFormatError, match=r"message 1 on /joint_states names joint\(s\) \['j1'\] twice"):
        load_log(bag)
    bag = tmp_path / "velocities"  # one velocity more than names: which is whose cannot be told either
    _write_bag(bag, "sqlite3", extra_velocity=True)
    with pytest.raises(LogFormatError, match="has 3 names but 4 velocities"):
        load_log(bag)


def test_ros2_bag_several_topics(tmp_path):
    bag = tmp_path / "two"
    _write_bag(bag, "sqlite3", topics=("/arm/joint_states", "/gripper/joint_states"))
    with pytest.raises(LogFormatError) as ei:
        load_log(bag)
    assert "/arm/joint_states, /gripper/joint_states" in _one_line(ei) and "--topic" in str(ei.value)
    assert load_log(bag, topic="/gripper/joint_states").meta["topic"] == "/gripper/joint_states"
    with pytest.raises(LogFormatError, match="no JointState topic '/nope'"):
        load_log(bag, topic="/nope")
    with pytest.raises(ArgumentError, match="--topic applies to ROS bags"):
        load_log(Path(__file__), topic="/x")


def test_ros1_bag_joint_state(tmp_path):
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS1_NOETIC)
    JointState, Header = ts.types["sensor_msgs/msg/JointState"], ts.types["std_msgs/msg/Header"]
    Time = ts.types["builtin_interfaces/msg/Time"]
    p = tmp_path / "run.bag"
    with Writer(p) as w:
        conn = w.add_connection("/joint_states", JointState.__msgtype__, typestore=ts)
        for k in range(20):
            t_ns = 1_600_000_000_000_000_000 + k * 1_000_000
            msg = JointState(header=Header(seq=k, stamp=Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9), frame_id=""),
                             name=["a", "b"], position=np.array([k, 2.0 * k]), velocity=np.array([]),
                             effort=np.array([0.5, 0.25]))
            w.write(conn, t_ns, ts.serialize_ros1(msg, JointState.__msgtype__))
    assert detect_format(p) == "rosbag1"
    log = load_log(p)
    assert log.joint_names == ("a", "b") and log.dq_rad_s is None  # no velocities in the messages
    np.testing.assert_allclose(log.t_s, np.arange(20) * 1e-3, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(log.q_rad[:, 1], 2.0 * np.arange(20))


# ------------------------------------------------------------------------------------------------- mapping
def test_mapping_patterns(tmp_path):
    p = tmp_path / "arm.csv"
    cols = ["time_ms"] + [f"pos_{j}" for j in range(3)] + [f"eff_{j + 1}" for j in range(3)] + ["extra"]
    rows = [[k] + [10.0 * j + k for j in range(3)] + [j + 0.5 * k for j in range(3)] + [7] for k in range(4)]
    p.write_text(",".join(cols) + "\n" + "\n".join(",".join(str(x) for x in r) for r in rows) + "\n")
    m = {"t": {"column": "time_ms", "scale": 1e-3}, "q{i}": {"column": "pos_{i-1}", "scale": [1.0, 2.0, 3.0]},
         "tau{i}_Nm": {"column": "eff_{i}", "scale": -1.0, "offset": 0.5}, "tau2_Nm": "extra"}
    mp = tmp_path / "map.yaml"
    mp.write_text("t: {column: time_ms, scale: 0.001}\nq{i}: {column: 'pos_{i-1}', scale: [1.0, 2.0, 3.0]}\n"
                  "tau{i}_Nm: {column: 'eff_{i}', scale: -1.0, offset: 0.5}\ntau2_Nm: extra\n")
    for mapping in (m, mp):
        log = read_csv_mapped(p, mapping)
        a = np.array(rows, dtype=float)
        np.testing.assert_allclose(log.t_s, a[:, 0] * 1e-3, rtol=0, atol=1e-15)
        np.testing.assert_allclose(log.q_rad, a[:, 1:4] * [1.0, 2.0, 3.0], rtol=0, atol=1e-15)
        np.testing.assert_allclose(log.tau_Nm[:, [0, 2]], -a[:, [4, 6]] + 0.5, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(log.tau_Nm[:, 1], 7.0)  # the per-column entry wins over the pattern
    got = expand_mapping({"q{i}": "pos_{i-1}", "n_joints": 2}, cols)
    assert [g[:2] for g in got] == [("q1_rad", "pos_0"), ("q2_rad", "pos_1")]
    with pytest.raises(LogFormatError, match=r"missing column 'pos_3' \(pattern 'q\{i\}: pos_\{i-1\}', joint 4\)"):
        expand_mapping({"q{i}": "pos_{i-1}", "n_joints": 4}, cols)
    with pytest.raises(LogFormatError, match="missing column 'p_1'"):
        expand_mapping({"q{i}": "p_{i}"}, cols)
    with pytest.raises(LogFormatError, match=r"needs \{i\}"):
        expand_mapping({"q{i}": "pos_0"}, cols)


def test_seven_joint_arm_mapped_in_three_lines(tmp_path):
    rng = np.random.default_rng(4)
    a = np.column_stack([np.arange(50) * 4e-3, rng.normal(size=(50, 14))])
    p = tmp_path / "arm.csv"
    names = ["time"] + [f"pos_{j}" for j in range(7)] + [f"eff_{j}" for j in range(7)]
    p.write_text(",".join(names) + "\n" + "\n".join(",".join(repr(float(x)) for x in r) for r in a) + "\n")
    mp = tmp_path / "map.yaml"
    mp.write_text("t: time\nq{i}: pos_{i-1}\ntau{i}: eff_{i-1}\n")
    log = load_log(p, mapping=mp)
    assert log.n_joints == 7
    np.testing.assert_array_equal(log.q_rad, a[:, 1:8])
    np.testing.assert_array_equal(log.tau_Nm, a[:, 8:])


def test_joint_selection():
    assert parse_joint_selection(None, 7) is None
    assert parse_joint_selection(["2-7"], 7) == (1, 2, 3, 4, 5, 6)
    assert parse_joint_selection(["1,3", "5"], 7) == (0, 2, 4)
    assert parse_joint_selection(["a2", "1"], 3, ["a1", "a2", "a3"]) == (0, 1)
    for bad, match in ((["0"], "outside"), (["8"], "outside"), (["torso"], "neither"), ([","], "empty"),
                       (["1", "1"], "joint 1 is selected twice"), (["1-3", "2"], "joint 2 is selected twice")):
        with pytest.raises(ArgumentError, match=match):
            parse_joint_selection(bad, 7)
    with pytest.raises(ArgumentError, match="joint 1 is selected twice \\('1' and 'a1'\\)"):
        parse_joint_selection(["1", "a1"], 3, ["a1", "a2", "a3"])


def test_load_log_joints_keeps_the_full_state(tmp_path):
    p = tmp_path / "a.csv"
    p.write_text(HEAD + "\n" + "\n".join(ROWS) + "\n")
    log = load_log(p, joints=["2"])
    assert log.scored_joints == (1,) and log.scored_joint_indices == (1,) and log.q_rad.shape == (3, 2)
    assert load_log(p).scored_joint_indices == (0, 1)
    assert log.slice(0, 2).scored_joints == (1,)


# ------------------------------------------------------------------------------------------------- segments
def _run(N=1500, n=2, seed=0, dt=1e-3, q0=0.0):
    rng = np.random.default_rng(seed)
    t = np.cumsum(dt + rng.uniform(-0.2 * dt, 0.2 * dt, N))
    w = 2 * np.pi * np.array([0.7, 1.1])[:n]
    return Log(t, q0 + np.sin(w * t[:, None]), np.cos(w * t[:, None]) + rng.normal(0, 0.01, (N, n)),
               dq_rad_s=w * np.cos(w * t[:, None]))


def test_segments_from_gaps_and_time_resets(tmp_path):
    t = np.r_[np.arange(100) * 1e-3, 0.099 + SEGMENT_GAP_STEPS * 1e-3 * 1.5 + np.arange(50) * 1e-3]
    assert detect_segments(t) == (0, 100)
    assert detect_segments(np.arange(100) * 1e-3) == (0,)
    # two files concatenated with their own clocks: time goes back -> a new segment, re-timed after a gap
    p = tmp_path / "cat.csv"
    p.write_text(HEAD + "\n" + "\n".join(ROWS + ROWS) + "\n")
    with pytest.raises(LogFormatError, match="not strictly increasing at data row 4.*time_resets='segment'"):
        load_log(p)  # by default a backward time is a broken log
    log = load_log(p, time_resets="segment")
    assert log.segments == [(0, 3), (3, 6)] and log.meta["time_reset_rows"] == [4]
    assert (np.diff(log.t_s) > 0).all() and np.diff(log.t_s)[2] > SEGMENT_GAP_STEPS * 1e-3
    back = load_log(write_log(tmp_path / "back.csv", log))
    assert back.segments == log.segments  # the seam gap is found again after a round trip
    # a repeated stamp is still a broken log, not a seam
    p.write_text(HEAD + "\n" + "\n".join(ROWS + [ROWS[-1]]) + "\n")
    with pytest.raises(LogFormatError, match="'t_s' is not strictly increasing at data row 4"):
        load_log(p, time_resets="segment")
    with pytest.raises(ArgumentError, match="time_resets"):
        load_log(p, time_resets="ignore")
    with pytest.raises(LogFormatError, match="segment_starts"):
        Log(np.arange(5.0), np.zeros((5, 1)), np.zeros((5, 1)), segment_starts=(0, 5))


def test_concatenate_logs_keeps_boundaries():
    a, b = _run(seed=1), _run(seed=2, N=900, q0=0.3)
    ab = concatenate_logs([a, b])
    assert ab.segments == [(0, 1500), (1500, 2400)] and ab.n_samples == 2400
    np.testing.assert_array_equal(ab.q_rad[1500:], b.q_rad)
    np.testing.assert_array_equal(ab.t_s[:1500], a.t_s)
    np.testing.assert_allclose(np.diff(ab.t_s[1500:]), np.diff(b.t_s), rtol=0, atol=1e-12)
    abc = concatenate_logs([ab, a], gap_s=5.0)
    assert abc.segments == [(0, 1500), (1500, 2400), (2400, 3900)]
    assert abs(abc.t_s[2400] - abc.t_s[2399] - 5.0) < 1e-12
    assert list(ab.slice(1000, 2000).segments) == [(0, 500), (500, 1000)]
    with pytest.raises(LogFormatError, match="joints"):
        concatenate_logs([a, _run(n=1)])
    with pytest.raises(LogFormatError, match="every run must have it"):
        concatenate_logs([a, Log(b.t_s, b.q_rad, b.tau_Nm)])


@pytest.mark.parametrize("preset", list(PRESETS))
def test_prepare_signals_filters_each_segment_separately(preset):
    a, b = _run(seed=1), _run(seed=2, N=1200, q0=0.3)  # a position jump of 0.3 rad at the seam
    ab = concatenate_logs([a, b])
    sig = prepare_signals(ab, preset)
    sa, sb = prepare_signals(a, preset), prepare_signals(ab.slice(1500, 2700), preset)
    assert (sig.segment == 0).sum() == sa.n_samples and (sig.segment == 1).sum() == sb.n_samples
    assert sig.segments == [(0, sa.n_samples), (sa.n_samples, sa.n_samples + sb.n_samples)]
    for f in ("q_rad", "dq_rad_s", "ddq_rad_s2", "tau_Nm"):
        np.testing.assert_array_equal(getattr(sig, f), np.vstack([getattr(sa, f), getattr(sb, f)]))
    np.testing.assert_array_equal(sig.index, np.r_[sa.index, sb.index + 1500])
    np.testing.assert_array_equal(sig.t_s, ab.t_s[sig.index])
    # the second run only re-timed: its signals match the run filtered alone to rounding of the shifted stamps
    np.testing.assert_allclose(sb.ddq_rad_s2, prepare_signals(b, preset).ddq_rad_s2, rtol=1e-7, atol=1e-9)
    if sa.near_reversal is not None:
        np.testing.assert_array_equal(sig.near_reversal, np.vstack([sa.near_reversal, sb.near_reversal]))
    # no acceleration spike at the seam: every |q''| stays within the single runs' range
    assert np.abs(sig.ddq_rad_s2).max() <= max(np.abs(sa.ddq_rad_s2).max(), np.abs(sb.ddq_rad_s2).max())
    assert sig.settings["segments"] == [[0, 1500], [1500, 2700]]
    assert abs(ab.duration_s - (a.t_s[-1] - a.t_s[0] + b.t_s[-1] - b.t_s[0])) < 1e-9  # the seam gap not counted
    assert abs(sig.duration_s - (sa.t_s[-1] - sa.t_s[0] + sb.t_s[-1] - sb.t_s[0])) < 1e-12
    assert np.array_equal(sa.segment, np.zeros(sa.n_samples, dtype=int))


def test_prepare_signals_short_segment():
    ab = concatenate_logs([_run(seed=1), _run(seed=2, N=40)])
    with pytest.raises(DataError, match="too short: .* in 2 segments"):
        prepare_signals(ab, "base-identification", min_samples=200)
    sig = prepare_signals(ab, "diagnosis")  # a 40 ms run is shorter than the 2 x 25 ms trimmed: nothing kept
    assert (sig.segment == 1).sum() == 0 and sig.n_samples == prepare_signals(_run(seed=1), "diagnosis").n_samples


def test_csv_with_a_time_gap_is_diagnosed_as_its_two_runs(tmp_path):
    """A CSV holding two runs with a pause between them (segments detected on reading) gives, to 1e-12, the
    diagnosis of the two runs as two logs: per-run filtering, per-run held-out tails, N_eff without the pause."""
    from veloce_pin.diagnosis import diagnose

    a, b = _run(N=4000, seed=1), _run(N=3000, seed=2, q0=0.3)
    p = tmp_path / "two_runs.csv"
    write_log(p, concatenate_logs([a, b], gap_s=20.0))
    log = load_log(p)
    assert log.n_segments == 2
    runs = [log.slice(s, e) for s, e in log.segments]  # the runs as read (same float time stamps)
    one, two = diagnose(log, ZeroModel(2)), diagnose(runs, ZeroModel(2))
    for name in ("residual_before_Nm", "residual_after_Nm", "residual_raw_after_Nm"):
        assert np.max(np.abs(getattr(one, name) - getattr(two, name))) <= 1e-12
    assert np.array_equal(one.fit_idx, two.fit_idx) and np.array_equal(one.heldout_idx, two.heldout_idx)
    assert one.selection.n_eff == two.selection.n_eff
    assert [g["role"] for g in one.to_json()["segments"]] == ["fit", "fit"]
    assert one.selection.n_eff <= 2 * log.duration_s / 0.05  # the 20 s pause is not counted
