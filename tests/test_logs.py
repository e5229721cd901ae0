"""Log schema: round trip, validation errors naming column/row, mapped CSV, Panda loader."""
import json
import os

import numpy as np
import pytest

from tests.shared_data import shared_data
from veloce_pin.exceptions import LogFormatError
from veloce_pin.measurement.logs import Log, load_any, load_panda_gaz2019, read_csv_mapped, read_log, write_log


def _log(n=3, N=50, extras=True):
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(0.5e-3, 1.5e-3, N))
    kw = dict(dq_rad_s=rng.normal(size=(N, n)), q_ref_rad=rng.normal(size=(N, n)),
              x_ref=rng.normal(size=(N, 4))) if extras else {}
    return Log(t, rng.normal(size=(N, n)), rng.normal(size=(N, n)), meta={"kp": [1.0, 2.0], "seed": 3}, **kw)


def test_round_trip_exact(tmp_path):
    log = _log()
    p = write_log(tmp_path / "run.csv", log)
    back = read_log(p)
    for a in ("t_s", "q_rad", "tau_Nm", "dq_rad_s", "q_ref_rad", "x_ref"):
        np.testing.assert_array_equal(getattr(back, a), getattr(log, a))
    assert back.meta == {"kp": [1.0, 2.0], "seed": 3}
    header = p.read_text().splitlines()[0].split(",")
    assert header[:4] == ["t_s", "q1_rad", "q2_rad", "q3_rad"] and "alpha_ref_rad" in header and "dq3_rad_s" in header
    assert sorted(os.listdir(tmp_path)) == ["run.csv", "run.csv.json"]  # no temp files left


def test_sidecar_optional(tmp_path):
    p = write_log(tmp_path / "a.csv", _log(extras=False))
    (tmp_path / "a.csv.json").unlink()
    back = read_log(p)
    assert back.meta == {} and back.dq_rad_s is None and back.n_joints == 3


def _write(tmp_path, text):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    return p


def test_missing_column(tmp_path):
    p = _write(tmp_path, "t_s,q1_rad,q2_rad,tau1_Nm\n0,1,2,3\n0.1,1,2,3\n")
    with pytest.raises(LogFormatError, match="missing column 'tau2_Nm'"):
        read_log(p)
    p = _write(tmp_path, "q1_rad,tau1_Nm\n1,3\n1,3\n")
    with pytest.raises(LogFormatError, match="missing column 't_s'"):
        read_log(p)


def test_nan_names_column_and_row(tmp_path):
    p = _write(tmp_path, "t_s,q1_rad,tau1_Nm\n0,1,3\n0.1,1,3\n0.2,nan,3\n")
    with pytest.raises(LogFormatError, match=r"column 'q1_rad'.*data row 3"):
        read_log(p)
    p = _write(tmp_path, "t_s,q1_rad,tau1_Nm\n0,1,3\n0.1,1,x\n")
    with pytest.raises(LogFormatError, match=r"column 'tau1_Nm', data row 2"):
        read_log(p)


def test_non_increasing_time_names_row(tmp_path):
    p = _write(tmp_path, "t_s,q1_rad,tau1_Nm\n0,1,3\n0.1,1,3\n0.1,1,3\n")
    with pytest.raises(LogFormatError, match=r"'t_s' is not strictly increasing at data row 3"):
        read_log(p)


def test_inconsistent_numbering(tmp_path):
    p = _write(tmp_path, "t_s,q1_rad,q3_rad,tau1_Nm,tau3_Nm\n0,1,2,3,4\n0.1,1,2,3,4\n")
    with pytest.raises(LogFormatError, match="inconsistent joint numbering.*q2_rad"):
        read_log(p)


def test_mapped_csv(tmp_path):
    p = tmp_path / "mine.csv"
    p.write_text("time_ms,pos_deg,torque\n0,0,1\n1,90,2\n2,180,3\n")
    mapping = {"t_s": {"column": "time_ms", "scale": 1e-3}, "q1_rad": {"column": "pos_deg", "scale": np.pi / 180},
               "tau1_Nm": "torque"}
    mp = tmp_path / "map.json"
    mp.write_text(json.dumps(mapping))
    log = read_csv_mapped(p, mp)
    np.testing.assert_allclose(log.t_s, [0, 1e-3, 2e-3])
    np.testing.assert_allclose(log.q_rad[:, 0], [0, np.pi / 2, np.pi])
    np.testing.assert_allclose(log.tau_Nm[:, 0], [1, 2, 3])
    with pytest.raises(LogFormatError, match="missing column 'nope'"):
        read_csv_mapped(p, {"t_s": "nope"})


def _shared():
    return shared_data("panda-gaz2019")


@pytest.mark.skipif(not _shared().is_dir(), reason="shared Panda data (../shared/data/panda-gaz2019) absent")
def test_load_panda():
    log = load_panda_gaz2019(_shared())
    assert log.q_rad.shape == (20544, 7) and log.dq_rad_s.shape == (20544, 7)
    assert abs(log.t_s[-1] - 21.0) < 0.1
    assert abs(log.tau_Nm[0, 1] - (-14.3208)) < 1e-9  # joint 2 holds about -14.3 N m at rest
    assert load_any(_shared()).n_samples == 20544
