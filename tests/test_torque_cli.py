"""``veloce-pin torque`` end to end: states CSV in, tau1_Nm..tau4_Nm CSV out, bad input -> one line, exit 2."""

import subprocess
import sys

import numpy as np
import pytest

from veloce_pin.dynamics import models, rods
from veloce_pin.dynamics.torques import STATE_COLUMNS, TORQUE_COLUMNS, model_torque
from veloce_pin.exceptions import ArgumentError
from veloce_pin.reporting.audit import random_reachable_states


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "veloce_pin.cli", "torque", *args], capture_output=True, text=True)


def _write_states(path, X, Xd, Xdd, *, extra=True, order=None):
    A = np.hstack([X, Xd, Xdd])
    names = list(STATE_COLUMNS)
    idx = list(range(12)) if order is None else order
    head = (["t_s"] if extra else []) + [names[i] for i in idx]
    rows = [",".join(([f"{0.001 * k:.3f}"] if extra else []) + [repr(float(A[k, i])) for i in idx])
            for k in range(len(A))]
    path.write_text(",".join(head) + "\n" + "\n".join(rows) + "\n")
    return path


def _read_tau(path):
    lines = path.read_text().splitlines()
    assert lines[0].split(",") == list(TORQUE_COLUMNS)
    return np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])


@pytest.fixture(scope="module")
def states(params):
    return random_reachable_states(params, 30, seed=11)


@pytest.mark.parametrize("model", ["gamma", "gamma1", "gamma2", "gamma3"])
def test_cli_writes_the_model_torques_exactly(tmp_path, params, states, model):
    X, Xd, Xdd = states
    # columns shuffled and an extra column: order does not matter, extras are ignored
    f = _write_states(tmp_path / "states.csv", X, Xd, Xdd, order=list(range(11, -1, -1)))
    r = _cli("--model", model, "--states", str(f), "--out", str(tmp_path / "tau.csv"))
    assert r.returncode == 0, r.stderr
    ref = {"gamma": models.gamma_cartesian, "gamma1": models.gamma1, "gamma2": models.gamma2,
           "gamma3": rods.gamma3}[model](params, X, Xd, Xdd)
    assert np.array_equal(_read_tau(tmp_path / "tau.csv"), ref)  # %.17g round-trips the doubles


@pytest.mark.slow
def test_cli_full_equals_gamma3_with_uniform_rods_and_gamma2_with_point_masses(tmp_path, params, states):
    X, Xd, Xdd = (a[:12] for a in states)
    f = _write_states(tmp_path / "s.csv", X, Xd, Xdd)
    out = {}
    for model in ("full", "gamma3", "gamma2"):
        for forearm in ("uniform-rod", "point-mass"):
            o = tmp_path / f"{model}_{forearm}.csv"
            rods = ("--forearm", forearm) if model != "gamma2" else ()  # gamma2 has no rods: --forearm is refused
            r = _cli("--model", model, *rods, "--convention", "as-published", "--states", str(f), "--out", str(o))
            assert r.returncode == 0, r.stderr
            out[model, forearm] = _read_tau(o)
    r = _cli("--model", "gamma2", "--forearm", "point-mass", "--states", str(f), "--out", str(tmp_path / "x.csv"))
    assert r.returncode == 2 and "--forearm: no option of the gamma2 model" in r.stderr
    scale = np.max(np.abs(out["full", "uniform-rod"]))
    assert np.max(np.abs(out["full", "uniform-rod"] - out["gamma3", "uniform-rod"])) <= 1e-9 * scale
    assert np.max(np.abs(out["full", "point-mass"] - out["gamma2", "point-mass"])) <= 1e-9 * scale
    assert np.array_equal(out["gamma3", "point-mass"], out["gamma2", "uniform-rod"])  # rod term off: Gamma^2
    assert np.max(np.abs(out["gamma3", "uniform-rod"] - out["gamma2", "uniform-rod"])) > 1e-3


def test_cli_params_file_is_used(tmp_path, params, states):
    X, Xd, Xdd = states
    f = _write_states(tmp_path / "s.csv", X, Xd, Xdd)
    heavy = params.with_overrides({"inertia": {"payload_kg": 0.5}})
    heavy.save(tmp_path / "heavy.yaml")
    r = _cli("--model", "gamma3", "--params", str(tmp_path / "heavy.yaml"), "--states", str(f),
             "--out", str(tmp_path / "t.csv"))
    assert r.returncode == 0, r.stderr
    assert np.array_equal(_read_tau(tmp_path / "t.csv"), rods.gamma3(heavy, X, Xd, Xdd))


def _bad(tmp_path, text, *extra):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    out = tmp_path / "never.csv"
    r = _cli("--model", "gamma2", "--states", str(f), "--out", str(out), *extra)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr, r.stderr
    assert not out.exists()
    return r.stderr


@pytest.mark.slow
def test_cli_bad_input_names_file_column_and_row(tmp_path, params, states):
    X, Xd, Xdd = (a[:4] for a in states)
    good = _write_states(tmp_path / "g.csv", X, Xd, Xdd, extra=False).read_text().splitlines()
    head, rows = good[0], good[1:]
    # missing column
    cols = head.split(",")
    err = _bad(tmp_path, ",".join(cols[:-1]) + "\n" + "\n".join(",".join(r.split(",")[:-1]) for r in rows) + "\n")
    assert "bad.csv" in err and "ddalpha_rad_s2" in err and "missing column" in err
    # not a number in row 3, column dz_m_s
    j = cols.index("dz_m_s")
    r3 = rows[2].split(",")
    r3[j] = "fast"
    err = _bad(tmp_path, "\n".join([head, rows[0], rows[1], ",".join(r3), rows[3]]) + "\n")
    assert "bad.csv" in err and "'dz_m_s'" in err and "row 3" in err and "'fast'" in err
    # NaN in row 2
    r2 = rows[1].split(",")
    r2[cols.index("ddx_m_s2")] = "nan"
    err = _bad(tmp_path, "\n".join([head, rows[0], ",".join(r2), rows[2]]) + "\n")
    assert "'ddx_m_s2'" in err and "row 2" in err
    # unreachable pose in row 4
    r4 = rows[3].split(",")
    r4[cols.index("z_m")] = "-5.0"
    err = _bad(tmp_path, "\n".join([head, rows[0], rows[1], rows[2], ",".join(r4)]) + "\n")
    assert "bad.csv" in err and "row 4" in err and "unreachable" in err
    # ragged row, empty file, missing file
    err = _bad(tmp_path, head + "\n" + rows[0] + ",1.0\n")
    assert "row 1" in err
    err = _bad(tmp_path, "")
    assert "bad.csv" in err
    r = _cli("--model", "gamma", "--states", str(tmp_path / "nope.csv"), "--out", str(tmp_path / "o.csv"))
    assert r.returncode == 2 and "nope.csv" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_cli_unknown_model_is_an_argument_error(tmp_path):
    r = _cli("--model", "gamma4", "--states", "x.csv", "--out", "y.csv")
    assert r.returncode == 2 and "gamma4" in r.stderr


def test_library_rejects_bad_names(params, states):
    X, Xd, Xdd = states
    for kw in ({"model": "gamma9"}, {"model": "gamma3", "forearm": "hollow"}, {"model": "gamma2", "convention": "x"}):
        kw = {"convention": "consistent", **kw}
        with pytest.raises(ArgumentError):
            model_torque(params, kw.pop("model"), X, Xd, Xdd, **kw)
