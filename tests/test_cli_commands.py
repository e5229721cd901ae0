"""Every sub-command of ``veloce-pin`` end to end through :func:`veloce_pin.cli.main`: real output (files
written and read back, numbers in range, JSON keys) and its one-line error path (exit code 2, one stderr line
naming the bad thing).

The runs are kept short and chained as the tools are meant to be used: ``excite`` designs a 2 s exciting
trajectory (few iterations), ``simulate`` runs it under PD and PDFF on a plant whose Coulomb friction differs
from the model's, ``identify-friction`` / ``identify`` / ``diagnose`` read those logs. ``reproduce`` (the whole
report) is slow-marked. Further end-to-end runs of single commands live next to their library tests:
``excite`` (test_excitation.py), ``draw`` (test_drawing.py), ``codegen`` / ``bench`` (test_codegen.py),
``diagnose --model / --urdf`` (test_diagnosis_veloce.py, test_diagnosis_generic.py), ``identify --out``
(test_full_identification.py).
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from veloce_pin.cli import _command_modules, main

#: the plant's Coulomb friction [N m] in these runs: well apart from the model's (the defaults) on every
#: joint, low on joints 1 and 3, high on joints 2 and 4
PLANT_COULOMB_NM = (0.2, 1.0, 0.2, 1.0)
TRAJ_DURATION_S = 2.0
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run_cli(*args: str) -> tuple[int, str, str]:
    """``main(args)`` with stdout and stderr captured: (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in args])
    return rc, out.getvalue(), err.getvalue()


def run_json(*args: str) -> dict:
    rc, out, err = run_cli(*args, "--json")
    assert rc == 0, err
    return json.loads(out)


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """A folder with: model.yaml (``params --write``), plant.yaml, traj.csv (``excite``, 2 s), pd.csv / pdff.csv
    (``simulate`` logs of that trajectory); and the JSON outputs of ``excite`` and of the two ``simulate``."""
    d = tmp_path_factory.mktemp("cli")
    excite = run_json("excite", "--duration", str(TRAJ_DURATION_S), "--max-iter", "20", "--out", d / "traj.csv")
    (d / "plant.yaml").write_text(f"friction: {{coulomb: {list(PLANT_COULOMB_NM)}}}\n"
                                  "noise: {torque_std: 0.02, seed: 3}\n")
    rc, out, err = run_cli("params", "--write", d / "model.yaml")
    assert rc == 0 and "model.yaml" in out, err
    sims = {}
    for ctrl in ("pd", "pdff"):
        sims[ctrl] = run_json("simulate", "--trajectory", d / "traj.csv", "--controller", ctrl, "--plant",
                              d / "plant.yaml", "--model", d / "model.yaml", "--out", d / f"{ctrl}.csv")
    sims["excite"] = excite
    return d, sims


def test_every_command_is_covered():
    covered = {"bench", "codegen", "compare-models", "compare-runs", "diagnose", "draw", "excite", "identify",
               "identify-friction", "params", "reproduce", "simulate", "torque", "urdf"}
    # a new command needs its end-to-end test (torque: tests/test_torque_cli.py; compare-runs: tests/test_repeats.py)
    assert {m.NAME for m in _command_modules()} == covered


# --- one-line error path of every command ---------------------------------------------------------------------

#: (arguments, a word the error line must contain); ``TMP/`` is the test's temporary folder, which holds
#: ``a_file`` (a file, not a folder), ``bad_params.yaml`` (sections missing), ``log.csv`` (a 1-joint log) and
#: ``log4.csv`` (a 4-joint log of 100 samples, moving)
ERROR_CASES = [
    (["bench", "--repeats", "0"], "--repeats"),
    (["compare-runs", "TMP/log.csv", "TMP/log4.csv"], "joint counts"),
    (["codegen", "--params", "TMP/missing.yaml", "--out", "TMP/cg"], "missing.yaml"),
    (["compare-models", "--params", "TMP/missing.yaml"], "missing.yaml"),
    (["diagnose", "TMP/missing.csv", "--model", "consistent"], "missing.csv"),
    (["diagnose", "TMP/log.csv", "--urdf", "x.urdf", "--model", "consistent"], "--urdf"),
    (["diagnose", "TMP/log4.csv", "TMP/log.csv", "--model", "consistent", "--no-simulate"], "log.csv"),
    (["draw", "--out", "TMP/robot.jpg"], ".png"),
    (["draw", "--pose", "2", "0", "-0.5", "0", "--out", "TMP/far.png"], "unreachable"),
    (["excite", "--out", "TMP/traj.csv", "--params", "TMP/missing.yaml"], "missing.yaml"),
    (["identify", "TMP/missing.csv"], "missing.csv"),
    (["identify", "TMP/log.csv", "--figure", "TMP/f.png"], "--validate"),
    (["identify-friction", "TMP/missing.csv"], "missing.csv"),
    (["params", "--params", "TMP/bad_params.yaml"], "geometry"),
    (["reproduce", "--out", "TMP/a_file", "--quiet"], "a_file"),
    (["simulate", "--plant", "TMP/missing.yaml"], "missing.yaml"),
    (["simulate", "--trajectory", "TMP/missing.csv"], "missing.csv"),
    (["torque", "--model", "gamma2", "--states", "TMP/missing.csv", "--out", "TMP/tau.csv"], "missing.csv"),
    (["urdf", "--params", "TMP/missing.yaml", "--out", "TMP/u"], "missing.yaml"),
]


@pytest.mark.parametrize("args, word", ERROR_CASES, ids=[" ".join(a[:2]) for a, _ in ERROR_CASES])
def test_bad_input_is_one_stderr_line_and_exit_2(tmp_path, args, word):
    (tmp_path / "a_file").write_text("not a folder\n")
    (tmp_path / "bad_params.yaml").write_text("inertia: {payload_kg: 0.0}\n")
    (tmp_path / "log.csv").write_text("t_s,q1_rad,tau1_Nm\n0,0,0\n0.001,0,0\n")
    (tmp_path / "log4.csv").write_text("t_s," + ",".join(f"q{j}_rad" for j in range(1, 5)) + ","
                                       + ",".join(f"tau{j}_Nm" for j in range(1, 5)) + "\n"
                                       + "".join(f"{0.001 * k}" + f",{0.01 * k}" * 4 + f",{0.1 * (k % 7)}" * 4 + "\n"
                                                 for k in range(100)))
    rc, out, err = run_cli(*(a.replace("TMP/", f"{tmp_path}/") for a in args))
    lines = err.strip().splitlines()
    assert rc == 2, err
    assert len(lines) == 1 and lines[0].startswith(f"veloce-pin {args[0]}: error: "), err
    assert word in lines[0], lines[0]
    assert "Traceback" not in err
    assert not (tmp_path / "far.png").exists() and not (tmp_path / "robot.jpg").exists()


def test_error_cases_cover_every_command():
    assert {a[0] for a, _ in ERROR_CASES} == {m.NAME for m in _command_modules()}


# --- real output of every command -------------------------------------------------------------------------------

def test_params_write_and_json(work, tmp_path):
    from veloce_pin.params import SPEC, default_params, load_params

    d, _ = work
    assert load_params(d / "model.yaml") == default_params()  # ``params --write`` round-trips
    rows = run_json("params", "--params", d / "model.yaml")
    assert len(rows) == sum(len(e) for e in SPEC.values())
    assert all(set(r) == {"key", "value", "unit", "source", "meaning"} for r in rows)
    by_key = {r["key"]: r for r in rows}
    assert by_key["inertia.payload_kg"]["value"] == 0.0 and by_key["inertia.payload_kg"]["unit"] == "kg"
    rc, out, _ = run_cli("params")
    assert rc == 0 and len(out.strip().splitlines()) == len(rows)


def test_simulate_trajectory_plant_model_out(work):
    from veloce_pin.measurement.logs import read_log

    d, sims = work
    for ctrl, s in ((c, sims[c]) for c in ("pd", "pdff")):
        assert s["log"] == str(d / f"{ctrl}.csv")
        assert s["settings"]["plant_file"]["friction"]["coulomb"] == list(PLANT_COULOMB_NM)
        assert "model.yaml" in s["settings"]["model_params"]
        assert s["sim_s"] == pytest.approx(TRAJ_DURATION_S, abs=1e-9) and not s["saturated"]
        # a few cm of motion tracked to well under a millimetre (PD and PDFF with the toolkit's gains)
        assert 0.0 < s["rmset_cm"] < 0.1
        log = read_log(d / f"{ctrl}.csv")
        assert log.t_s.size == round(TRAJ_DURATION_S / 1e-3) + 1 and log.q_rad.shape == (log.t_s.size, 4)
        assert log.meta["controller"] == ctrl
        assert np.all(np.isfinite(log.tau_Nm)) and log.q_ref_rad is not None
        # the log's tracking error is the one reported (RMS of q - q_ref over the run, much below 1 deg)
        assert np.sqrt(np.mean((log.q_rad - log.q_ref_rad) ** 2)) < math.radians(1.0)
    assert (d / "pd.csv.json").is_file()


def test_identify_friction_on_the_pd_log(work):
    from veloce_pin.params import default_params

    d, _ = work
    j = run_json("identify-friction", d / "pd.csv", "--window", "0.04", "--v-min", "0.06")
    assert set(j) >= {"joints", "settings"} and len(j["joints"]) == 4
    assert j["settings"]["v_min_rad_s"] == 0.06 and "window 0.04 s" in j["settings"]["derivatives"]
    fc = np.array([r["fc"] for r in j["joints"]])
    fv = np.array([r["fv"] for r in j["joints"]])
    dd = np.array([r["d"] for r in j["joints"]])
    assert np.all(fc > 0) and np.all(fv > 0) and all(r["non_physical"] == [] for r in j["joints"])
    # the plant's Coulomb friction is low on joints 1, 3 and high on 2, 4 (5x): the estimates order the same way
    assert min(fc[1], fc[3]) > max(fc[0], fc[2])
    # the offsets d (the plant's, = the defaults, 0.18 .. 0.59 N m in magnitude) keep their signs
    assert np.array_equal(np.sign(dd), np.sign(default_params().friction.offset_Nm))


def test_identify_validate_figure_out(work, tmp_path):
    from veloce_pin.params import load_params

    d, _ = work
    fig, out = tmp_path / "validation.png", tmp_path / "identified.yaml"
    j = run_json("identify", d / "pdff.csv", "--validate", d / "pd.csv", "--figure", fig, "--out", out)
    assert set(j) >= {"parameters", "residual_rms_Nm", "condition_number", "validation", "out"}
    assert fig.read_bytes()[:8] == PNG_MAGIC and j["validation"]["figure"] == str(fig)
    p_id = load_params(out)
    assert np.all(p_id.friction.coulomb_Nm > 0)
    m = j["validation"]["models"]
    # the identified model has the plant's friction, the nominal the defaults': it fits the OTHER log better
    assert np.all(np.array(m["identified"]["residual_rms_Nm"]) < np.array(m["nominal"]["residual_rms_Nm"]))
    rc, text, _ = run_cli("identify", d / "pdff.csv", "--method", "ols")
    assert rc == 0 and "base-parameter identification (ols)" in text


def _mapped_copy(src, dst):
    """The log with other column names, positions in degrees (the ``--map`` case of ``diagnose``)."""
    with open(src, newline="") as fh:
        rows = list(csv.reader(fh))
    idx = [rows[0].index(k) for k in ["t_s"] + [f"q{j}_rad" for j in range(1, 5)] + [f"tau{j}_Nm" for j in range(1, 5)]]
    with open(dst, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time"] + [f"pos{j}_deg" for j in range(1, 5)] + [f"torque{j}" for j in range(1, 5)])
        for r in rows[1:]:
            v = [float(r[i]) for i in idx]
            w.writerow([repr(v[0])] + [repr(math.degrees(x)) for x in v[1:5]] + [repr(x) for x in v[5:]])
    return {"t_s": "time", **{f"q{j}_rad": {"column": f"pos{j}_deg", "scale": math.pi / 180} for j in range(1, 5)},
            **{f"tau{j}_Nm": f"torque{j}" for j in range(1, 5)}}


def test_diagnose_map_effects_heldout_window_no_simulate_json_out(work, tmp_path):
    d, _ = work
    mapping = _mapped_copy(d / "pdff.csv", tmp_path / "mapped.csv")
    (tmp_path / "map.json").write_text(json.dumps(mapping))
    out = tmp_path / "diag"
    j = run_json("diagnose", tmp_path / "mapped.csv", "--map", tmp_path / "map.json", "--model", d / "model.yaml",
                 "--effects", "coulomb_friction", "viscous_friction", "--heldout-fraction", "0.4",
                 "--window-ms", "40", "--no-simulate", "--out", out)
    assert set(j) >= {"effects", "residual_rms_before_Nm", "residual_rms_after_Nm", "verdict", "method"}
    assert "window 40 ms" in j["method"]["signals"] and "last 40 %" in j["method"]["heldout"]
    assert j["simulation_gap_before"] is None and j["simulation_gap_after"] is None
    # the plant's Coulomb friction differs from the model's on every joint: found there, nothing else allowed
    assert j["effects"] and {e["name"] for e in j["effects"]} <= {"coulomb_friction", "viscous_friction"}
    assert "coulomb_friction" in {e["name"] for e in j["effects"]}
    for e in j["effects"]:  # each step lowers the held-out RMS of the joints it acts on
        before, after = np.array(e["heldout_rms_before_Nm"]), np.array(e["heldout_rms_after_Nm"])
        acted = np.array(e["joints"]) - 1
        assert np.all(after[acted] < before[acted])
    assert np.all(np.array(j["residual_rms_after_Nm"]) <= np.array(j["residual_rms_before_Nm"]))
    for f in ("diagnosis.json", "diagnosis.txt", "augmented_params.yaml", "diagnosis_before_after.png"):
        assert (out / f).stat().st_size > 0
    written = json.loads((out / "diagnosis.json").read_text())
    assert [(e["name"], e["joints"]) for e in written["effects"]] == [(e["name"], e["joints"]) for e in j["effects"]]


@pytest.mark.slow
def test_diagnose_several_veloce_logs_each_with_its_payload(work, tmp_path):
    """``diagnose LOG1 LOG2 --model``: a scenario-2 log (its 0.2 kg payload in the nominal model of its samples
    only) and the 2 s trajectory's log, fitted together: two segments, each log's model named, the plant's Coulomb
    friction found (nothing but friction named), the simulation gap printed per log."""
    d, _ = work
    s2 = tmp_path / "s2.csv"
    rc, _, err = run_cli("simulate", "--scenario", "2", "--controller", "pdff", "--plant", d / "plant.yaml",
                         "--model", d / "model.yaml", "--out", s2)
    assert rc == 0, err
    j = run_json("diagnose", s2, d / "pdff.csv", "--model", d / "model.yaml", "--effects", "coulomb_friction",
                 "viscous_friction", "--no-simulate")
    assert j["logs"] == 2 and [g["role"] for g in j["segments"]] == ["fit", "fit"]
    assert "log 1:" in j["model"] and "scenario 2 payload" in j["model"].split("log 2:")[0]
    assert "scenario 2 payload" not in j["model"].split("log 2:")[1]
    assert {e["name"] for e in j["effects"]} <= {"coulomb_friction", "viscous_friction"}
    assert "coulomb_friction" in {e["name"] for e in j["effects"]}
    assert np.all(np.array(j["residual_rms_after_Nm"]) < np.array(j["residual_rms_before_Nm"]))
    rc, out, err = run_cli("diagnose", s2, d / "pdff.csv", "--model", d / "model.yaml", "--effects",
                           "coulomb_friction", "viscous_friction")
    assert rc == 0, err
    assert "simulation_gap_before (log 2)" in out and "log 1 of 2" in out


def test_codegen_params_and_convention(work, tmp_path):
    d, _ = work
    j = run_json("codegen", "--out", tmp_path / "cg", "--params", d / "model.yaml", "--convention", "as-published")
    assert j["out_dir"] == str(tmp_path / "cg")
    for f in ("veloce_pin.c", "veloce_pin.h", "Makefile", "README.md"):
        assert f in j["files"] and (tmp_path / "cg" / f).stat().st_size > 0
    assert set(j["n_instructions"]) >= {"gamma_ff", "gamma1_ff", "gamma2_ff", "regressor"}
    assert all(n > 0 for n in j["n_instructions"].values())
    header = (tmp_path / "cg" / "veloce_pin.h").read_text()
    assert '#define VELOCE_CONVENTION "as-published"' in header and "model.yaml" in header


def test_compare_models_point_mass_agrees_to_rounding():
    j = run_json("compare-models", "--n-random", "3", "--stride", "200", "--seed", "1")
    assert j["settings"]["forearm"] == "point-mass" and j["settings"]["n_random"] == 3
    assert j["max_rel_err"] < 1e-9  # assumption 2 holds exactly for point-mass rods: model (7) is exact
    assert len(j["per_joint"]["max_abs_err_Nm"]) == 4


def test_urdf_writes_a_tree_and_its_closures(tmp_path):
    import yaml

    rc, out, err = run_cli("urdf", "--out", tmp_path / "u", "--forearm", "point-mass")
    assert rc == 0, err
    paths = out.split()
    assert {p.rsplit("/", 1)[-1] for p in paths} == {"veloce.urdf", "veloce_closures.yaml"}
    root = ET.parse(tmp_path / "u" / "veloce.urdf").getroot()
    assert root.tag == "robot" and len(root.findall("joint")) > 4 and len(root.findall("link")) > 4
    closures = yaml.safe_load((tmp_path / "u" / "veloce_closures.yaml").read_text())
    assert closures


def test_draw_writes_a_png(tmp_path):
    rc, out, err = run_cli("draw", "--out", tmp_path / "home.png", "--dpi", "40")
    assert rc == 0, err
    assert (tmp_path / "home.png").read_bytes()[:8] == PNG_MAGIC


def test_excite_designed_trajectory(work):
    from veloce_pin.sim.trajectories import read_trajectory_csv

    d, sims = work
    j = sims["excite"]
    tr = read_trajectory_csv(d / "traj.csv")
    assert tr.duration_s == pytest.approx(TRAJ_DURATION_S) and j["out"] == str(d / "traj.csv")
    assert j["duration_s"] == TRAJ_DURATION_S and j["n_harmonics"] == 3  # H = round(1.5 Hz x 2 s)
    # the design improves on its random start and on the paper's reference path (a cond. number is >= 1)
    assert 1.0 <= j["condition_number"] < min(j["initial_condition_number"], j["reference_path_condition_number"])
    assert j["max_joint_speed_rpm"] <= 550.0 and j["min_reach_margin"] >= 0.05 - 1e-3


def test_bench_minimal(tmp_path):
    md = tmp_path / "BENCH.md"
    j = run_json("bench", "--repeats", "1", "--samples", "1", "--write-md", md)
    assert "machine" in j and md.read_text().strip()


@pytest.mark.slow
def test_reproduce_writes_the_report(tmp_path):
    """The whole reproduction (audit, friction identification, 2 x 3 experiments): report.md, Tables and Figs."""
    rc, out, err = run_cli("reproduce", "--out", tmp_path / "rep", "--quiet")
    assert rc == 0, err
    lines = out.strip().splitlines()
    assert lines[0].startswith(f"wrote {tmp_path / 'rep'}/report.md")
    assert len(lines) == 7  # one line per scenario x controller
    for line in lines[1:]:
        rmset_cm = float(line.split("RMSET")[1].split()[0])
        assert 0.0 < rmset_cm < 1.0
    report = (tmp_path / "rep" / "report.md").read_text()
    assert "Table II" in report and "Table III" in report
    assert any(f.suffix == ".png" for f in (tmp_path / "rep").rglob("*"))
