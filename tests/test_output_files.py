"""Outputs are whole or absent: output paths checked first, output SETS swapped in as a whole
(:func:`veloce_pin.files.output_folder`), runs killed mid-write, file modes following the umask, no NaN in JSON;
property-based tests (hypothesis) of the readers and of the CLI's error path."""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from veloce_pin import files
from veloce_pin.cli import main
from veloce_pin.exceptions import LogFormatError, ModelError, OutputError, ParameterError, PlantFileError

REPO = Path(__file__).resolve().parents[1]
HYP = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def run_cli(*args) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in args])
    return rc, out.getvalue(), err.getvalue()


# ------------------------------------------------------------------------------------------------
# output paths
# ------------------------------------------------------------------------------------------------
def test_check_output_file(tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "f").write_text("x")
    assert files.check_output_file(tmp_path / "new.csv") == tmp_path / "new.csv"
    assert files.check_output_file(tmp_path / "sub" / "deeper" / "new.csv")  # missing parents are created later
    for bad, word in ((tmp_path / "d", "folder"), (tmp_path / "f" / "x.csv", "is a file"), ("", "empty")):
        with pytest.raises(OutputError, match=word):
            files.check_output_file(bad)
    assert not list(tmp_path.glob("sub"))  # the check creates nothing


def test_a_device_fifo_or_socket_is_never_replaced_and_a_symlink_is_written_through(tmp_path, capsys):
    """Renaming over a device (``--out /dev/null``), a FIFO or a socket would replace the special file itself: refused
    before any work, by the check and by the writer; a symlink's target is written (the link stays a link)."""
    import socket

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    sock_path = tmp_path / "sock"
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(sock_path))
    try:
        for special in (fifo, sock_path):
            with pytest.raises(OutputError, match="not a regular file"):
                files.check_output_file(special)
            with pytest.raises(OutputError, match="not a regular file"):
                files.write_text(special, "x")
            with pytest.raises(OutputError, match="not a regular file"):
                files.write_texts([(tmp_path / "other.txt", "y"), (special, "x")])
            assert not (tmp_path / "other.txt").exists()  # the group is refused whole, before writing
        assert main(["params", "--write", str(fifo)]) == 2
        assert "not a regular file" in capsys.readouterr().err
        assert fifo.is_fifo() and sock_path.is_socket()
    finally:
        sock.close()
    (tmp_path / "target.yaml").write_text("old\n")
    (tmp_path / "link.yaml").symlink_to("target.yaml")
    assert main(["params", "--write", str(tmp_path / "link.yaml")]) == 0
    assert (tmp_path / "link.yaml").is_symlink() and "geometry" in (tmp_path / "target.yaml").read_text()


def test_check_output_folder(tmp_path):
    (tmp_path / "f").write_text("x")
    (tmp_path / "user").mkdir()
    (tmp_path / "user" / "mine.txt").write_text("mine")
    with pytest.raises(OutputError, match="existing file"):
        files.check_output_folder(tmp_path / "f")
    with pytest.raises(OutputError, match="is a file"):
        files.check_output_folder(tmp_path / "f" / "out")
    with pytest.raises(OutputError, match="--force"):
        files.check_output_folder(tmp_path / "user")
    files.check_output_folder(tmp_path / "user", force=True)
    files.check_output_folder(tmp_path / "new")
    assert not (tmp_path / "new").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_folder(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    os.chmod(ro, 0o555)
    try:
        with pytest.raises(OutputError, match="not writable"):
            files.check_output_file(ro / "x.csv")
        with pytest.raises(OutputError, match="not writable"):
            files.check_output_folder(ro / "out")
    finally:
        os.chmod(ro, 0o755)


# ------------------------------------------------------------------------------------------------
# output sets
# ------------------------------------------------------------------------------------------------
def _names(d: Path) -> set[str]:
    return {p.name for p in d.iterdir()}


def test_output_folder_creates_replaces_and_keeps_user_files(tmp_path):
    out = tmp_path / "out"
    with files.output_folder(out) as stage:
        assert not out.exists() and Path(stage).parent == tmp_path
        files.write_text(Path(stage) / "a.txt", "1")
        files.write_text(Path(stage) / "b.txt", "1")
    assert _names(out) == {"a.txt", "b.txt", files.MARKER_NAME}
    assert json.loads((out / files.MARKER_NAME).read_text())["files"] == ["a.txt", "b.txt"]
    (out / "notes.txt").write_text("the user's")  # a file of the user in the toolkit's folder
    with files.output_folder(out) as stage:
        files.write_text(Path(stage) / "a.txt", "2")
    # b.txt of the old set is gone (the set is replaced as a whole); the user's notes are kept
    assert _names(out) == {"a.txt", "notes.txt", files.MARKER_NAME}
    assert (out / "a.txt").read_text() == "2" and (out / "notes.txt").read_text() == "the user's"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no stage left


def test_a_set_of_another_command_is_not_replaced_without_force(tmp_path, capsys):
    """The marker names the command whose set the folder holds: another command's run into it is refused before any
    work (it deleted the generated C of `codegen --out` without a word), and with --force the other set is kept."""
    out = tmp_path / "out"
    with files.output_folder(out, kind="codegen") as stage:
        files.write_text(Path(stage) / "veloce_pin.c", "/* C */")
    assert json.loads((out / files.MARKER_NAME).read_text())["set"] == "codegen"
    with pytest.raises(OutputError, match="holds the output of `veloce-pin codegen`"):
        files.check_output_folder(out, kind="diagnose")
    assert main(["urdf", "--out", str(out)]) == 2
    assert "holds the output of `veloce-pin codegen`" in capsys.readouterr().err
    with files.output_folder(out, kind="diagnose", force=True) as stage:
        files.write_text(Path(stage) / "diagnosis.json", "{}")
    assert _names(out) == {"veloce_pin.c", "diagnosis.json", files.MARKER_NAME}
    with files.output_folder(out, kind="diagnose") as stage:  # the same kind replaces its own set, keeps the rest
        files.write_text(Path(stage) / "diagnosis.txt", "")
    assert _names(out) == {"veloce_pin.c", "diagnosis.txt", files.MARKER_NAME}


def test_output_folder_failure_leaves_old_set(tmp_path):
    out = tmp_path / "out"
    with files.output_folder(out) as stage:
        files.write_text(Path(stage) / "a.txt", "old")
    with pytest.raises(KeyError):
        with files.output_folder(out) as stage:
            files.write_text(Path(stage) / "a.txt", "new")
            raise KeyError("the run fails half-way")
    assert (out / "a.txt").read_text() == "old"
    assert _names(tmp_path) == {"out"}


def test_output_folder_user_folder_needs_force_and_keeps_files(tmp_path):
    user = tmp_path / "user"
    user.mkdir()
    (user / "README.md").write_text("my readme")
    (user / "data.csv").write_text("1,2")
    with pytest.raises(OutputError, match="not empty"):
        with files.output_folder(user):
            pytest.fail("must not start")
    with files.output_folder(user, force=True, keep_existing=("README.md",)) as stage:
        files.write_text(Path(stage) / "README.md", "generated")
        files.write_text(Path(stage) / "code.c", "int x;")
    assert (user / "README.md").read_text() == "my readme"
    assert (user / "data.csv").read_text() == "1,2" and (user / "code.c").read_text() == "int x;"
    assert json.loads((user / files.MARKER_NAME).read_text())["files"] == ["code.c"]


def test_nested_output_folder_is_the_stage(tmp_path):
    with files.output_folder(tmp_path / "out") as stage:
        with files.output_folder(stage) as inner:
            assert os.fspath(inner) == os.fspath(stage)
            files.write_text(Path(inner) / "x.txt", "x")
    assert (tmp_path / "out" / "x.txt").read_text() == "x"


_CHILD = textwrap.dedent("""
    import os, sys, time
    from pathlib import Path
    from veloce_pin import files
    out, n = sys.argv[1], int(sys.argv[2])
    with files.output_folder(out) as stage:
        for i in range(n):
            files.write_text(Path(stage) / f"part{i:03d}.txt", f"{sys.argv[3]} {i}\\n" * 20000)
            if i == 2:
                print("ready", flush=True)
                time.sleep(60)
    """)


def _kill_when_ready(cmd, env):
    """Start a writer child, SIGKILL it once it prints "ready" (mid-write), and reap it."""
    child = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "ready"
        child.send_signal(signal.SIGKILL)
        child.wait(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()


@pytest.mark.parametrize("previous", [False, True])
def test_killed_run_leaves_old_set_or_nothing(tmp_path, previous):
    """A child writing a large set is SIGKILLed mid-write: the target holds the old complete set (or does not
    exist); the next run removes the dead run's stage."""
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    if previous:
        r = subprocess.run([sys.executable, "-c", _CHILD.replace("time.sleep(60)", "pass"), str(out), "5", "old"],
                           env=env, capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        old = {p.name: p.read_bytes() for p in out.iterdir()}
    _kill_when_ready([sys.executable, "-c", _CHILD, str(out), "10", "new"], env)
    if previous:
        assert {p.name: p.read_bytes() for p in out.iterdir()} == old
    else:
        assert not out.exists()
    stages = [p for p in tmp_path.iterdir() if ".stage-" in p.name]
    assert stages  # the dead run's stage, never mixed into out
    with files.output_folder(out) as stage:
        files.write_text(Path(stage) / "x.txt", "x")
    assert not [p for p in tmp_path.iterdir() if ".stage-" in p.name]


def test_killed_log_writer_leaves_old_pair(tmp_path):
    """measurement.logs.write_log killed while the pair's contents are written: the old CSV + sidecar stay."""
    code = textwrap.dedent("""
        import sys, time
        import numpy as np
        from veloce_pin import files
        from veloce_pin.measurement.logs import Log, write_log
        n = int(sys.argv[2])
        t = np.arange(n) * 1e-3
        log = Log(t, np.ones((n, 4)) * float(sys.argv[3]), np.zeros((n, 4)), meta={"v": sys.argv[3]})
        if sys.argv[3] == "new":
            real = files.os.fsync
            def slow(fd):
                print("ready", flush=True)
                time.sleep(60)
            files.os.fsync = slow
        write_log(sys.argv[1], log)
        """).replace('float(sys.argv[3])', '(1.0 if sys.argv[3] == "old" else 2.0)')
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    path = tmp_path / "log.csv"
    r = subprocess.run([sys.executable, "-c", code, str(path), "1000", "old"], env=env, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    before = (path.read_bytes(), (tmp_path / "log.csv.json").read_bytes())
    _kill_when_ready([sys.executable, "-c", code, str(path), "200000", "new"], env)
    assert (path.read_bytes(), (tmp_path / "log.csv.json").read_bytes()) == before


# ------------------------------------------------------------------------------------------------
# file modes and JSON
# ------------------------------------------------------------------------------------------------
def test_modes_follow_umask(tmp_path):
    old = os.umask(0o027)
    try:
        p = files.write_text(tmp_path / "a.txt", "x")
        q, r = files.write_texts([(tmp_path / "b.json", "{}"), (tmp_path / "b.csv", "t\n")])
        with files.output_folder(tmp_path / "set") as stage:
            files.write_text(Path(stage) / "c.txt", "x")
    finally:
        os.umask(old)
    for f in (p, q, r, tmp_path / "set" / "c.txt", tmp_path / "set" / files.MARKER_NAME):
        assert f.stat().st_mode & 0o777 == 0o640, f
    assert (tmp_path / "set").stat().st_mode & 0o777 == 0o750


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_json_writer_refuses_non_finite(tmp_path, bad):
    with pytest.raises(OutputError, match=r"a\.b\[1\]"):
        files.write_json(tmp_path / "x.json", {"a": {"b": [1.0, bad]}})
    assert not list(tmp_path.iterdir())


def test_codegen_force_keeps_user_files(tmp_path):
    from veloce_pin.dynamics import codegen

    user = tmp_path / "cg"
    user.mkdir()
    mine = {"README.md": "my project\n", "Makefile": "all:\n\techo mine\n", ".gitignore": "*.tmp\n",
            "main.c": "int main(void) { return 0; }\n"}
    for k, v in mine.items():
        (user / k).write_text(v)
    rc, _, err = run_cli("codegen", "--out", user)
    assert rc == 2 and "--force" in err and len(err.strip().splitlines()) == 1
    assert not (user / "veloce_pin.c").exists()
    rc, _, err = run_cli("codegen", "--out", user, "--force")
    assert rc == 0, err
    for k, v in mine.items():
        assert (user / k).read_text() == v, k
    for k in codegen.SOURCES:
        assert (user / k).is_file()
    # the folder is now the toolkit's: a second run without --force is accepted and keeps the user's files
    rc, _, err = run_cli("codegen", "--out", user)
    assert rc == 0, err
    for k, v in mine.items():
        assert (user / k).read_text() == v, k


# ------------------------------------------------------------------------------------------------
# property-based: readers raise their own error (one line) or succeed, never anything else
# ------------------------------------------------------------------------------------------------
_scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True),
                     st.text(max_size=8))
_values = st.recursive(_scalars, lambda c: st.one_of(st.lists(c, max_size=5),
                                                      st.dictionaries(st.text(max_size=8), c, max_size=4)),
                       max_leaves=12)


@pytest.fixture(scope="module")
def full_params():
    from veloce_pin.params import default_params
    return default_params().to_dict()


@HYP
@given(section=st.sampled_from(["geometry", "inertia", "actuator", "friction", "model_terms", "control", "extra"]),
       key=st.text(max_size=30), value=_values, use_known_key=st.booleans())
def test_parameter_file_property(tmp_path, full_params, section, key, value, use_known_key):
    from veloce_pin.params import load_params

    raw = json.loads(json.dumps(full_params))
    if use_known_key and section in raw:
        key = sorted(raw[section])[len(key) % len(raw[section])]
    raw.setdefault(section, {})
    raw[section][key] = value
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(raw))
    try:
        load_params(path)
    except ParameterError as exc:
        assert "\n" not in str(exc).strip() or str(path) in str(exc)


@HYP
@given(text=st.one_of(st.text(max_size=200), st.binary(max_size=200).map(lambda b: b.decode("latin-1"))))
def test_parameter_file_text_property(tmp_path, text):
    from veloce_pin.params import load_params

    path = tmp_path / "p.yaml"
    path.write_bytes(text.encode("utf-8", "surrogatepass"))
    with pytest.raises(ParameterError):
        load_params(path)


@HYP
@given(raw=st.dictionaries(st.sampled_from(["friction", "actuator", "ripple", "noise", "payload_kg", "forearm",
                                            "integrator", "parameters", "other"]), _values, max_size=3))
def test_plant_file_property(raw):
    from veloce_pin.sim.plant import plant_config

    try:
        plant_config(raw, source="plant.yaml")
    except PlantFileError:
        pass


@HYP
@given(key=st.sampled_from(["actuated_joints", "loop_closures", "helical_joints", "gravity_m_s2", "forearm_rods",
                            "plate_frame", "tool_frame", "tool_point"]), value=_values)
def test_closure_file_property(tmp_path, key, value):
    from veloce_pin.robot.closed_chain import load_robot_files

    closures = yaml.safe_load((REPO / "urdf" / "veloce_closures.yaml").read_text())
    closures[key] = value
    (tmp_path / "veloce.urdf").write_text((REPO / "urdf" / "veloce.urdf").read_text())
    (tmp_path / "veloce_closures.yaml").write_text(yaml.safe_dump(closures))
    try:
        load_robot_files(tmp_path / "veloce.urdf")
    except ModelError:
        pass


_traj_header = ("t_s,x_m,y_m,z_m,alpha_rad,dx_m_s,dy_m_s,dz_m_s,dalpha_rad_s,ddx_m_s2,ddy_m_s2,ddz_m_s2,"
                "ddalpha_rad_s2")


@HYP
@given(rows=st.lists(st.lists(st.one_of(st.floats(), st.text(max_size=4)), min_size=0, max_size=14), max_size=6),
       header=st.booleans())
def test_trajectory_csv_property(tmp_path, rows, header):
    from veloce_pin.sim.trajectories import read_trajectory_csv

    path = tmp_path / "t.csv"
    body = [_traj_header] if header else []
    body += [",".join(str(v) for v in r) for r in rows]
    path.write_text("\n".join(body) + "\n")
    try:
        read_trajectory_csv(path)
    except LogFormatError:
        pass


@HYP
@given(value=_values, suffix=st.sampled_from([".json", ".yaml"]))
def test_map_file_property(tmp_path, value, suffix):
    from veloce_pin.measurement.logs import load_mapping

    path = tmp_path / f"map{suffix}"
    path.write_text(json.dumps(value) if suffix == ".json" else yaml.safe_dump(value))
    try:
        assert isinstance(load_mapping(path), dict)
    except LogFormatError:
        pass


# ------------------------------------------------------------------------------------------------
# property-based: the CLI's error path
# ------------------------------------------------------------------------------------------------
_numbers = st.one_of(st.floats(), st.integers(-10**9, 10**9)).map(str)
_word = st.one_of(_numbers, st.text(alphabet="abc-=./_ 0", max_size=8))

_FAST_COMMANDS = [
    ("identify-friction", ["{log}"], ["--window", "--v-min", "--model-convention"]),
    ("identify", ["{log}"], ["--window", "--degree", "--decimation", "--v-min", "--method", "--torque-timing"]),
    ("params", [], ["--params", "--write"]),
    ("excite", ["--out", "{d}/t.csv", "--max-iter", "1", "--max-frequency", "0"], ["--duration", "--seed"]),
    ("diagnose", ["{log}", "--no-simulate", "--no-bias-correction"], ["--heldout-fraction", "--window-ms", "--lock"]),
]


@pytest.fixture(scope="module")
def small_log(tmp_path_factory):
    import numpy as np

    from veloce_pin.measurement.logs import Log, write_log

    d = tmp_path_factory.mktemp("cli_prop")
    t = np.arange(20) * 1e-3
    path = d / "log.csv"
    write_log(path, Log(t, np.outer(t, np.ones(4)), np.ones((20, 4))))  # 20 samples: refused before any fit
    return d, path


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cmd=st.sampled_from(_FAST_COMMANDS), data=st.data())
def test_cli_error_path_property(small_log, cmd, data):
    """Any generated bad argument: exit 0 or exit 2 with ONE stderr line; never a traceback, never exit 1."""
    d, log = small_log
    name, fixed, options = cmd
    opt = data.draw(st.sampled_from(options))
    value = data.draw(_word)
    argv = [name] + [a.replace("{log}", str(log)).replace("{d}", str(d)) for a in fixed] + [opt, value]
    try:
        with contextlib.chdir(d):  # a generated --write path lands in the test's folder
            rc, out, err = run_cli(*argv)
    except SystemExit as exc:  # argparse: usage + one error line, exit 2
        assert exc.code == 2
        return
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc in (0, 2), (argv, err)
    if rc == 2:
        assert len(lines) == 1 and "internal error" not in lines[0] and "Traceback" not in err, (argv, err)
