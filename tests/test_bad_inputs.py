"""Bad and odd inputs for every sub-command: one line naming what is wrong, exit 2; never a traceback, never a
confident wrong result, never a partial or overwritten output.

``CORPUS`` is a table of (case id, command arguments, expected outcome, words of the one stderr line). The
arguments may name ``{d}`` (a folder of prepared inputs: a short PD log, a log at rest, a log with absurd
torques, a 7-joint log, a 10-row log, trajectories sampled every 10 ms or with 2 samples, bad parameter /
plant / map / URDF files, a read-only folder). Run the table against another copy of the package with::

    PYTHONPATH=/path/to/other/src python3 tests/test_bad_inputs.py

which prints how many cases behave (the count the issue asks for, before and after a change).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

#: outcome "error": exit 2 with one stderr line holding every word; "ok": exit 0; "either": 0 or 2 (one line)
ERROR, OK, EITHER = "error", "ok", "either"

#: (id, args, outcome, words in the one stderr line (lower case), files that must NOT exist afterwards)
CORPUS: list[tuple[str, tuple[str, ...], str, tuple[str, ...], tuple[str, ...]]] = [
    # --- output paths ------------------------------------------------------------------------------------
    ("params-write-dir", ("params", "--write", "{d}/adir"), ERROR, ("adir", "folder"), ()),
    ("params-write-readonly", ("params", "--write", "{d}/ro/p.yaml"), ERROR, ("not writable",), ("ro/p.yaml",)),
    ("params-write-parent-file", ("params", "--write", "{d}/afile/p.yaml"), ERROR, ("afile", "is a file"), ()),
    ("simulate-out-dir", ("simulate", "--out", "{d}/adir"), ERROR, ("adir", "folder"), ("adir.json",)),
    ("simulate-out-readonly", ("simulate", "--out", "{d}/ro/x.csv"), ERROR, ("not writable",), ()),
    ("excite-out-dir", ("excite", "--out", "{d}/adir", "--duration", "1", "--max-iter", "1"), ERROR,
     ("adir", "folder"), ()),
    ("excite-out-parent-file", ("excite", "--out", "{d}/afile/t.csv", "--duration", "1", "--max-iter", "1"), ERROR,
     ("is a file",), ()),
    ("draw-out-dir", ("draw", "--out", "{d}/adir.png"), ERROR, ("adir.png", "folder"), ()),
    ("draw-out-readonly", ("draw", "--out", "{d}/ro/x.png"), ERROR, ("not writable",), ("ro/x.png",)),
    ("urdf-out-file", ("urdf", "--out", "{d}/afile"), ERROR, ("afile", "file"), ()),
    ("urdf-out-readonly", ("urdf", "--out", "{d}/ro/u"), ERROR, ("not writable",), ("ro/u",)),
    ("codegen-out-file", ("codegen", "--out", "{d}/afile"), ERROR, ("afile", "file"), ()),
    ("codegen-user-folder", ("codegen", "--out", "{d}/userdir"), ERROR, ("not empty", "--force"),
     ("userdir/veloce_pin.c",)),
    ("codegen-readonly", ("codegen", "--out", "{d}/ro/cg"), ERROR, ("not writable",), ("ro/cg",)),
    ("reproduce-out-file", ("reproduce", "--out", "{d}/afile", "--quiet"), ERROR, ("afile", "file"), ()),
    ("reproduce-user-folder", ("reproduce", "--out", "{d}/userdir", "--quiet"), ERROR, ("not empty",), ()),
    ("reproduce-readonly", ("reproduce", "--out", "{d}/ro/r", "--quiet"), ERROR, ("not writable",), ()),
    ("diagnose-out-file", ("diagnose", "{d}/pd.csv", "--out", "{d}/afile"), ERROR, ("afile", "file"), ()),
    ("diagnose-out-user-folder", ("diagnose", "{d}/pd.csv", "--out", "{d}/userdir"), ERROR, ("not empty",), ()),
    ("identify-out-dir", ("identify", "{d}/pd.csv", "--out", "{d}/adir"), ERROR, ("adir", "folder"), ()),
    ("identify-figure-readonly", ("identify", "{d}/pd.csv", "--validate", "{d}/pd.csv", "--figure", "{d}/ro/f.png"),
     ERROR, ("not writable",), ()),
    ("bench-write-md-dir", ("bench", "--write-md", "{d}/adir"), ERROR, ("adir", "folder"), ()),
    # --- degenerate data -----------------------------------------------------------------------------------
    ("diagnose-at-rest", ("diagnose", "{d}/rest.csv", "--no-simulate"), ERROR, ("motion",), ()),
    ("diagnose-huge-torque", ("diagnose", "{d}/huge.csv", "--no-simulate"), ERROR, ("tau", "n m"), ()),
    ("diagnose-10-rows", ("diagnose", "{d}/ten.csv", "--no-simulate"), ERROR, ("samples",), ()),
    ("diagnose-7-joints", ("diagnose", "{d}/seven.csv", "--no-simulate"), ERROR, ("4 joints", "7"), ()),
    ("identify-friction-7-joints", ("identify-friction", "{d}/seven.csv"), ERROR, ("4", "7 joints"), ()),
    ("identify-friction-at-rest", ("identify-friction", "{d}/rest.csv"), ERROR, ("motion",), ()),
    ("identify-friction-10-rows", ("identify-friction", "{d}/ten.csv"), ERROR, ("samples",), ()),
    ("identify-friction-one-way", ("identify-friction", "{d}/oneway.csv"), ERROR,
     ("oneway.csv", "joint 4", "0 backward", "both ways"), ()),
    ("identify-friction-huge", ("identify-friction", "{d}/huge.csv"), ERROR, ("tau", "n m"), ()),
    ("identify-huge-torque", ("identify", "{d}/huge.csv"), ERROR, ("tau", "n m"), ()),
    ("identify-at-rest", ("identify", "{d}/rest.csv"), ERROR, ("motion",), ()),
    ("identify-10-rows", ("identify", "{d}/ten.csv"), ERROR, ("samples",), ()),
    ("identify-7-joints", ("identify", "{d}/seven.csv"), ERROR, ("4", "7"), ()),
    # --- odd arguments -------------------------------------------------------------------------------------
    ("identify-friction-vmin-negative", ("identify-friction", "{d}/pd.csv", "--v-min", "-1"), ERROR,
     ("--v-min",), ()),
    ("identify-friction-window-zero", ("identify-friction", "{d}/pd.csv", "--window", "0"), ERROR, ("--window",), ()),
    ("identify-window-negative", ("identify", "{d}/pd.csv", "--window", "-0.01"), ERROR, ("--window",), ()),
    ("identify-degree-1", ("identify", "{d}/pd.csv", "--degree", "1"), ERROR, ("--degree", "2..7"), ()),
    ("identify-degree-50", ("identify", "{d}/pd.csv", "--degree", "50"), ERROR, ("--degree",), ()),
    ("identify-decimation-zero", ("identify", "{d}/pd.csv", "--decimation", "0"), ERROR, ("--decimation",), ()),
    ("identify-vmin-nan", ("identify", "{d}/pd.csv", "--v-min", "nan"), ERROR, ("--v-min",), ()),
    ("excite-duration-zero", ("excite", "--out", "{d}/t0.csv", "--duration", "0"), ERROR, ("--duration",),
     ("t0.csv",)),
    ("excite-duration-inf", ("excite", "--out", "{d}/t0.csv", "--duration", "inf"), ERROR, ("--duration",),
     ("t0.csv",)),
    ("excite-max-frequency-zero", ("excite", "--out", "{d}/t0.csv", "--max-frequency", "0"), ERROR,
     ("--max-frequency",), ("t0.csv",)),
    ("excite-max-iter-zero", ("excite", "--out", "{d}/t0.csv", "--max-iter", "0"), ERROR, ("--max-iter",),
     ("t0.csv",)),
    ("simulate-traj-10ms", ("simulate", "--trajectory", "{d}/traj10ms.csv", "--controller", "pd"), ERROR,
     ("0.01", "period"), ()),
    ("simulate-traj-velocity-not-the-derivative", ("simulate", "--trajectory", "{d}/trajzerov.csv", "--controller",
                                                   "ex-pdff-2"), ERROR, ("trajzerov.csv", "not the time derivative"),
     ()),
    ("simulate-traj-2-samples", ("simulate", "--trajectory", "{d}/traj2.csv", "--controller", "pd"), ERROR,
     ("samples",), ()),
    ("simulate-plant-seed-negative", ("simulate", "--plant", "{d}/seed.yaml"), ERROR, ("seed",), ()),
    ("simulate-payload-100kg", ("simulate", "--plant", "{d}/payload100.yaml", "--controller", "pd"), ERROR,
     ("saturate", "127"), ()),
    ("simulate-trajectory-binary", ("simulate", "--trajectory", "{d}/binary.yaml", "--controller", "pd"), ERROR,
     ("binary.yaml", "trajectory"), ()),
    ("simulate-plant-binary", ("simulate", "--plant", "{d}/binary.yaml", "--controller", "pd"), ERROR,
     ("binary.yaml", "plant"), ()),
    ("params-pulses-fraction", ("params", "--params", "{d}/pulses.yaml"), ERROR, ("encoder_pulses_per_rev",
                                                                                  "integer"), ()),
    ("params-section-not-mapping", ("params", "--params", "{d}/geom3.yaml"), ERROR, ("geometry", "mapping"), ()),
    ("params-file-missing", ("params", "--params", "{d}/nope.yaml"), ERROR, ("nope.yaml",), ()),
    ("params-binary", ("params", "--params", "{d}/binary.yaml"), ERROR, ("binary.yaml",), ()),
    ("params-chains-strings", ("params", "--params", "{d}/chains.yaml"), ERROR, ("lower_half_chains",), ()),
    ("params-empty", ("params", "--params", "{d}/empty.yaml"), EITHER, (), ()),
    ("identify-sidecar-scenario-3", ("identify", "{d}/scenario3.csv"), ERROR,
     ("scenario3.csv.json", "'scenario' is 3"), ()),
    ("simulate-plant-empty", ("simulate", "--controller", "pd", "--plant", "{d}/empty.yaml"), ERROR,
     ("empty.yaml", "empty plant file"), ()),
    ("params-list-top", ("params", "--params", "{d}/list.yaml"), ERROR, ("mapping",), ()),
    ("params-nan-value", ("params", "--params", "{d}/nanval.yaml"), ERROR, ("rear_arm_length_m",), ()),
    ("diagnose-lock-duplicate", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--lock", "j1", "j1"), ERROR,
     ("j1", "twice"), ()),
    ("diagnose-urdf-1-joint", ("diagnose", "{d}/pd.csv", "--urdf", "{d}/one.urdf"), ERROR, ("joint",), ()),
    ("diagnose-score-pooled-validate", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--score", "pooled",
                                         "--validate", "{d}/one_b.csv"), ERROR, ("pooled", "validation"), ()),
    ("diagnose-heldout-fraction-with-validate", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--validate",
                                                 "{d}/one_b.csv", "--heldout-fraction", "0.5"), ERROR,
     ("--heldout-fraction", "--validate"), ()),
    ("torque-out-is-the-states", ("torque", "--model", "gamma", "--states", "{d}/pd.csv", "--out", "{d}/pd.csv"),
     ERROR, ("--out", "pd.csv", "is the input --states"), ()),
    ("identify-out-is-the-log-sidecar", ("identify", "{d}/pd.csv", "--out", "{d}/pd.csv.json"),
     ERROR, ("--out", "pd.csv.json", "is the input log's sidecar"), ()),
    ("torque-convention-of-gamma", ("torque", "--model", "gamma", "--convention", "as-published", "--states",
                                    "{d}/st.csv", "--out", "{d}/tau.csv"), ERROR, ("--convention", "gamma"),
     ("tau.csv",)),
    ("params-write-and-json", ("params", "--write", "{d}/pj.yaml", "--json"), ERROR, ("--json", "--write"),
     ("pj.yaml",)),
    ("diagnose-log-given-twice", ("diagnose", "{d}/one.csv", "{d}/one.csv", "--urdf", "{d}/one.urdf"), ERROR,
     ("one.csv", "given twice"), ()),
    ("diagnose-fit-log-as-validation", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--validate",
                                        "{d}/./one.csv"), ERROR, ("one.csv", "given twice"), ()),
    ("diagnose-score-pooled-veloce", ("diagnose", "{d}/pd.csv", "--score", "pooled"), ERROR, ("--score",), ()),
    ("diagnose-score-pooled-1-joint", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--score", "pooled"),
     OK, (), ()),
    ("diagnose-urdf-1-joint-log", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf"), OK, (), ()),
    ("diagnose-apply-bad-fitted-domain", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--apply",
                                          "{d}/baddomain.yaml"), ERROR, ("baddomain.yaml", "fitted_domain", "1:j1"),
     ()),
    ("diagnose-apply-bad-fitted-motion", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--apply",
                                          "{d}/badmotion.yaml"), ERROR, ("badmotion.yaml", "fitted_motion", "scale"),
     ()),
    ("diagnose-npz-no-samples", ("diagnose", "{d}/nosamples.npz", "--urdf", "{d}/one.urdf"), ERROR,
     ("nosamples.npz", "times"), ()),
    ("diagnose-npz-text-torques", ("diagnose", "{d}/texttau.npz", "--urdf", "{d}/one.urdf"), ERROR,
     ("texttau.npz", "torques", "numeric"), ()),
    ("diagnose-torque-not-recorded", ("diagnose", "{d}/flattau.csv", "--no-simulate"), ERROR,
     ("tau2", "no torque was recorded"), ()),
    ("diagnose-torque-not-recorded-unscored", ("diagnose", "{d}/flattau.csv", "--no-simulate", "--joints", "1",
                                               "3", "4"), OK, (), ()),
    ("diagnose-at-rest-names-the-file", ("diagnose", "{d}/rest1.csv", "--urdf", "{d}/one.urdf"), ERROR,
     ("rest1.csv", "no motion"), ()),
    ("diagnose-apply-to-a-log-at-rest", ("diagnose", "{d}/rest1.csv", "--urdf", "{d}/one.urdf", "--apply",
                                         "{d}/nodomain.yaml"), OK, (), ()),
    ("diagnose-one-row-csv", ("diagnose", "{d}/onerow.csv"), ERROR, ("onerow.csv", "1 sample"), ()),
    ("diagnose-panda-folder-empty-files", ("diagnose", "{d}/gazempty", "--urdf", "{d}/one.urdf"), ERROR,
     ("gazempty", "0 sample"), ()),
    ("diagnose-apply-no-fitted-domain", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--apply",
                                         "{d}/nodomain.yaml"), OK, (), ()),
    ("diagnose-veloce-apply-bad-fitted-domain", ("diagnose", "{d}/pd.csv", "--model", "{d}/model.yaml", "--apply",
                                                 "{d}/vdiag/augmented_params.yaml"), ERROR,
     ("augmented_model.yaml", "fitted_domain", "3:q3"), ()),
    ("diagnose-veloce-apply-binary-fitted-domain", ("diagnose", "{d}/pd.csv", "--model", "{d}/model.yaml", "--apply",
                                                    "{d}/vdiagbin/augmented_params.yaml"), ERROR,
     ("augmented_model.yaml",), ()),
    ("diagnose-apply-binary-model", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--apply",
                                     "{d}/binary.yaml"), ERROR, ("binary.yaml",), ()),
    ("diagnose-suggest-experiment-into-folder", ("diagnose", "{d}/pd.csv", "--suggest-experiment", "{d}/adir"),
     ERROR, ("--suggest-experiment", "adir"), ()),
    ("diagnose-heldout-one", ("diagnose", "{d}/pd.csv", "--heldout-fraction", "1"), ERROR, ("--heldout-fraction",),
     ()),
    ("diagnose-heldout-nan", ("diagnose", "{d}/pd.csv", "--heldout-fraction", "nan"), ERROR, ("--heldout-fraction",),
     ()),
    ("diagnose-window-negative", ("diagnose", "{d}/pd.csv", "--window-ms", "-5"), ERROR, ("--window-ms",), ()),
    ("diagnose-window-huge", ("diagnose", "{d}/ten.csv", "--window-ms", "1e9"), ERROR, (), ()),
    ("diagnose-urdf-and-model", ("diagnose", "{d}/pd.csv", "--urdf", "x.urdf", "--model", "consistent"), ERROR,
     ("--urdf",), ()),
    ("diagnose-map-missing", ("diagnose", "{d}/pd.csv", "--map", "{d}/nomap.yaml"), ERROR, ("nomap.yaml",), ()),
    ("diagnose-map-list", ("diagnose", "{d}/pd.csv", "--map", "{d}/list.yaml"), ERROR, ("mapping",), ()),
    # a key given twice: the parsers would keep the last value silently
    ("params-key-twice", ("params", "--params", "{d}/twice.yaml"), ERROR,
     ("twice.yaml", "line 3", "rear_arm_length_m", "twice"), ()),
    ("diagnose-map-key-twice", ("diagnose", "{d}/pd.csv", "--map", "{d}/maptwice.yaml"), ERROR,
     ("maptwice.yaml", "line 2", "q{i}", "twice"), ()),
    ("diagnose-map-json-key-twice", ("diagnose", "{d}/pd.csv", "--map", "{d}/maptwice.json"), ERROR,
     ("maptwice.json", "'t'", "twice"), ()),
    ("diagnose-sidecar-key-twice", ("diagnose", "{d}/sidetwice.csv"), ERROR,
     ("sidetwice.csv.json", "'controller'", "twice"), ()),
    ("diagnose-apply-window-longer-than-the-log", ("diagnose", "{d}/one.csv", "--apply", "{d}/hugewindow.yaml",
                                                   "--json"), ERROR, ("hugewindow.yaml", "filter window 100 s"), ()),
    ("diagnose-apply-sha256-a-number", ("diagnose", "{d}/one.csv", "--apply", "{d}/shaint.yaml"), ERROR,
     ("shaint.yaml", "nominal.sha256", "64 hexadecimal"), ()),
    ("diagnose-apply-signals-preset", ("diagnose", "{d}/one.csv", "--apply", "{d}/badpreset.yaml"), ERROR,
     ("badpreset.yaml", "signals.preset", "'raw'"), ()),
    ("diagnose-apply-key-twice", ("diagnose", "{d}/one.csv", "--apply", "{d}/modeltwice.yaml"), ERROR,
     ("modeltwice.yaml", "joint_names", "twice"), ()),
    ("compare-n-random-negative", ("compare-models", "--n-random", "-1"), ERROR, ("--n-random",), ()),
    ("compare-runs-joint-counts", ("compare-runs", "{d}/one.csv", "{d}/pd.csv"), ERROR, ("joint counts",), ()),
    ("compare-runs-surrogates", ("compare-runs", "{d}/pd.csv", "{d}/pd.csv", "--surrogates", "3"), ERROR,
     ("--surrogates",), ()),
    ("compare-runs-alpha-nan", ("compare-runs", "{d}/pd.csv", "{d}/pd.csv", "--alpha", "nan"), ERROR, ("--alpha",),
     ()),
    ("compare-runs-two-rates", ("compare-runs", "{d}/pd.csv", "{d}/pdhalfrate.csv"), ERROR,
     ("pd.csv", "pdhalfrate.csv", "every 2 ms", "one rate"), ()),
    ("compare-runs-offset-not-tested", ("compare-runs", "{d}/pd.csv", "{d}/pd_repeat.csv", "--effects",
                                        "torque_offset"), ERROR, ("torque_offset", "not tested"), ()),
    ("compare-runs-same-log", ("compare-runs", "{d}/pd.csv", "{d}/pd.csv"), ERROR, ("given twice",), ()),
    ("compare-runs-copied-log", ("compare-runs", "{d}/pd.csv", "{d}/pd_copy.csv"), ERROR,
     ("pd.csv", "pd_copy.csv", "copies of one file"), ()),
    ("compare-runs-repeat", ("compare-runs", "{d}/pd.csv", "{d}/pd_repeat.csv"), OK, (), ()),
    ("compare-stride-zero", ("compare-models", "--stride", "0"), ERROR, ("--stride",), ()),
    ("draw-pose-nan", ("draw", "--out", "{d}/n.png", "--pose", "nan", "0", "-0.55", "0"), ERROR, ("pose",),
     ("n.png",)),
    ("draw-pose-unreachable", ("draw", "--out", "{d}/u.png", "--pose", "0", "0", "-5", "0"), ERROR, ("reach",),
     ("u.png",)),
    ("draw-dpi-zero", ("draw", "--out", "{d}/z.png", "--dpi", "0"), ERROR, ("--dpi",), ("z.png",)),
    ("bench-repeats-zero", ("bench", "--repeats", "0"), ERROR, ("--repeats",), ()),
    ("diagnose-effect-unknown", ("diagnose", "{d}/pd.csv", "--effects", "nonsense", "--no-simulate"), ERROR,
     ("nonsense",), ()),
    ("diagnose-model-missing", ("diagnose", "{d}/pd.csv", "--model", "{d}/nope.yaml"), ERROR, ("nope.yaml",), ()),
    ("diagnose-urdf-missing", ("diagnose", "{d}/pd.csv", "--urdf", "{d}/nope.urdf"), ERROR, ("nope.urdf",), ()),
    ("simulate-model-bad-section", ("simulate", "--model", "{d}/geom3.yaml"), ERROR, ("geometry",), ()),
    ("draw-params-fraction", ("draw", "--out", "{d}/p.png", "--params", "{d}/pulses.yaml"), ERROR,
     ("integer",), ("p.png",)),
    ("identify-validate-on-the-fit-log", ("identify", "{d}/pd.csv", "--validate", "{d}/pd.csv"), ERROR,
     ("--validate", "fitted on"), ()),
    ("identify-validate-missing", ("identify", "{d}/pd.csv", "--validate", "{d}/missing.csv"), ERROR,
     ("missing.csv",), ()),
    ("identify-validate-wrong-joint-count", ("identify", "{d}/pd.csv", "--validate", "{d}/one.csv", "--out",
                                             "{d}/idv.yaml"), ERROR, ("one.csv", "4 joints"), ("idv.yaml",)),
    ("identify-figure-format", ("identify", "{d}/pd.csv", "--validate", "{d}/pd.csv", "--figure", "{d}/f.jpg"),
     ERROR, ("--figure", "f.jpg", ".svg"), ("f.jpg",)),
    ("identify-figure-without-validate", ("identify", "{d}/pd.csv", "--figure", "{d}/f.png"), ERROR, ("--validate",),
     ("f.png",)),
    ("simulate-pd-model-order", ("simulate", "--controller", "pd", "--model-order", "3"), ERROR,
     ("--model-order", "pd"), ()),
    ("simulate-sidecar-is-dir", ("simulate", "--out", "{d}/side.csv"), ERROR, ("side.csv.json", "folder"),
     ("side.csv",)),
    ("params-write-empty", ("params", "--write", ""), ERROR, ("empty",), ()),
    ("friction-v-min-zero-warned", ("identify-friction", "{d}/pd.csv", "--v-min", "0"), OK, (), ()),
    ("compare-models-one-sample", ("compare-models", "--n-random", "0", "--stride", "100000"), ERROR,
     ("1 sample", "none of them moving", "at least 10"), ()),
    ("params-write-csv-name", ("params", "--write", "{d}/pw.csv"), ERROR, ("pw.csv", "yaml, toml or json"),
     ("pw.csv",)),
    ("identify-out-no-suffix", ("identify", "{d}/pd.csv", "--out", "{d}/idparams"), ERROR,
     ("idparams", ".yaml, .yml, .toml, .json"), ("idparams",)),
    ("params-write-trailing-slash", ("params", "--write", "{d}/newdir/"), ERROR, ("folder",), ("newdir",)),
    ("urdf-out-under-file", ("urdf", "--out", "{d}/afile/u"), ERROR, ("is a file",), ()),
    ("simulate-log-missing", ("identify-friction", "{d}/missing.csv"), ERROR, ("missing.csv",), ()),
    ("identify-log-is-folder", ("identify", "{d}/adir"), ERROR, ("adir",), ()),
    ("identify-friction-log-binary", ("identify-friction", "{d}/binary.yaml"), EITHER, ("binary.yaml",), ()),
    # --- model files applied, options of a fit with --apply, parts too short, joints at rest -------------------
    ("diagnose-apply-param-not-a-number", ("diagnose", "{d}/one.csv", "--apply", "{d}/badparam.yaml"), ERROR,
     ("badparam.yaml", "f_v", "not a finite number"), ()),
    ("diagnose-apply-no-parameters", ("diagnose", "{d}/one.csv", "--apply", "{d}/noparams.yaml"), ERROR,
     ("noparams.yaml", "parameters"), ()),
    ("diagnose-apply-effects-not-a-list", ("diagnose", "{d}/one.csv", "--apply", "{d}/notlist.yaml"), ERROR,
     ("notlist.yaml", "1:j1", "list"), ()),
    ("diagnose-apply-joint-not-in-model", ("diagnose", "{d}/one.csv", "--apply", "{d}/badjoint.yaml"), ERROR,
     ("badjoint.yaml", "9:j9"), ()),
    ("diagnose-apply-window-not-a-number", ("diagnose", "{d}/one.csv", "--apply", "{d}/autowindow.yaml"), ERROR,
     ("autowindow.yaml", "signals.window_s"), ()),
    ("diagnose-apply-absurd-parameter", ("diagnose", "{d}/one.csv", "--apply", "{d}/hugeoffset.yaml"), ERROR,
     ("hugeoffset.yaml", "joint 1", "credible"), ()),
    ("diagnose-apply-with-out", ("diagnose", "{d}/one.csv", "--apply", "{d}/nodomain.yaml", "--out", "{d}/aout"),
     ERROR, ("--apply", "--out"), ("aout",)),
    ("diagnose-apply-with-effects-and-lock", ("diagnose", "{d}/one.csv", "--apply", "{d}/nodomain.yaml", "--effects",
                                              "viscous_friction", "--lock", "j1"), ERROR, ("--effects", "--lock"), ()),
    ("diagnose-apply-with-window-and-joints", ("diagnose", "{d}/one.csv", "--apply", "{d}/nodomain.yaml",
                                               "--window-ms", "160", "--joints", "1"), ERROR,
     ("--window-ms", "--joints"), ()),
    ("diagnose-urdf-with-veloce-options", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--forearm",
                                           "point-mass", "--no-simulate"), ERROR, ("--forearm", "--no-simulate",
                                                                                   "veloce model"), ()),
    ("diagnose-urdf-apply-with-forearm", ("diagnose", "{d}/one.csv", "--apply", "{d}/nodomain.yaml", "--forearm",
                                          "point-mass"), ERROR, ("--forearm", "veloce model"), ()),
    ("diagnose-apply-to-zero-torques", ("diagnose", "{d}/zerotau.csv", "--apply", "{d}/vdiag/augmented_params.yaml",
                                        "--model", "{d}/model.yaml"), ERROR, ("zerotau.csv", "no torque"), ()),
    ("diagnose-out-empty", ("diagnose", "{d}/pd.csv", "--out", ""), ERROR, ("--out", "empty"), ()),
    ("diagnose-heldout-part-too-short", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--heldout-fraction",
                                         "0.001"), ERROR, ("held-out part", "0.001", "windows"), ()),
    ("diagnose-fit-part-too-short", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--heldout-fraction",
                                     "0.999"), ERROR, ("fit part", "0.999", "windows"), ()),
    ("diagnose-scored-joint-at-rest", ("diagnose", "{d}/still2.csv", "--no-simulate", "--joints", "2"), ERROR,
     ("still2.csv", "scored joint(s) 2", "--joints"), ()),
    ("diagnose-joint-count-names-the-file", ("diagnose", "{d}/seven.csv", "--urdf", "{d}/one.urdf"), ERROR,
     ("seven.csv", "7 joints"), ()),
    ("compare-runs-zero-torques", ("compare-runs", "{d}/pd.csv", "{d}/zerotau.csv"), ERROR,
     ("zerotau.csv", "no torque"), ()),
    ("identify-names-the-file", ("identify", "{d}/rest.csv"), ERROR, ("rest.csv", "motion"), ()),
    ("diagnose-lock-nan", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--lock", "j1=nan"), ERROR,
     ("j1", "finite"), ()),
    ("diagnose-lock-empty-value", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--lock", "j1="), ERROR,
     ("j1", "finite", "''"), ()),
    ("diagnose-lock-a-joint-named-like-a-link", ("diagnose", "{d}/pd.csv", "--urdf", "{d}/veloce.urdf", "--lock",
                                                 "tool"), ERROR, ("veloce.urdf", "lock tool", "share a name"), ()),
    ("diagnose-lock-outside-the-limits", ("diagnose", "{d}/one.csv", "--urdf", "{d}/one.urdf", "--lock", "j1=5"),
     ERROR, ("one.urdf", "j1", "outside its limits [-3, 3]"), ()),
    ("diagnose-velocity-not-recorded", ("diagnose", "{d}/onedq0.csv", "--urdf", "{d}/one.urdf"), ERROR,
     ("onedq0.csv", "dq1", "no velocity"), ()),
    ("diagnose-short-segment", ("diagnose", "{d}/onegap.csv", "--urdf", "{d}/one.urdf"), ERROR,
     ("onegap.csv", "segment 2 of 2", "3 samples"), ()),
    ("diagnose-panda-damaged-gz", ("diagnose", "{d}/gazbadgz", "--urdf", "{d}/one.urdf"), ERROR,
     ("exciting_traj_torques.txt.gz", "cannot read"), ()),
    ("diagnose-panda-folder-partial", ("diagnose", "{d}/gazpartial", "--urdf", "{d}/one.urdf"), ERROR,
     ("gazpartial", "missing file", "exciting_traj_time"), ()),
    ("identify-friction-names-the-file", ("identify-friction", "{d}/ten.csv"), ERROR, ("ten.csv", "samples"), ()),
]

#: the slow cases (a full run before the check would refuse): only run with --runslow equivalents
SLOW = {"reproduce-out-file", "reproduce-user-folder", "reproduce-readonly",
        "bench-write-md-dir", "bench-repeats-zero"}


def _write(path: Path, text: str) -> None:
    path.write_text(textwrap.dedent(text))


def prepare(d: Path) -> Path:
    """Build the inputs of :data:`CORPUS` in ``d`` (uses the package on sys.path only through the CLI)."""
    from veloce_pin.cli import main

    d.mkdir(parents=True, exist_ok=True)
    if not (d / "pd.csv").exists():
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            assert main(["simulate", "--controller", "pd", "--out", str(d / "pd.csv")]) == 0
    for name in ("pd.csv", "pd.csv.json"):  # a byte-identical copy of the run: the same log by another name
        shutil.copyfile(d / name, d / name.replace("pd", "pd_copy"))
    header, *rows = (d / "pd.csv").read_text().splitlines()
    cols = header.split(",")
    a = np.array([[float(x) for x in r.split(",")] for r in rows])
    side = (d / "pd.csv.json").read_text()

    def save(name, arr, hdr=cols, meta=side):
        (d / name).write_text(",".join(hdr) + "\n" + "\n".join(",".join(repr(float(x)) for x in r) for r in arr)
                              + "\n")
        (d / (name + ".json")).write_text(meta)

    repeat = a.copy()  # a second run of the same motion: its torques 0.1 mN m apart
    for k, c in enumerate(cols):
        if c.startswith("tau"):
            repeat[:, k] += 1e-4 * np.sin(37.0 * a[:, 0] + k)
    save("pd_repeat.csv", repeat)
    rest = a.copy()
    for k, c in enumerate(cols):
        if c != "t_s":
            rest[:, k] = a[0, k]
    save("rest.csv", rest)
    huge = a.copy()
    for k, c in enumerate(cols):
        if c.startswith("tau"):
            huge[:, k] *= 1e300
    save("huge.csv", huge)
    save("ten.csv", a[:10])
    oneway = a.copy()  # joint 4 turning one way only at 0.1 rad/s: Coulomb friction and offset share one column
    oneway[:, cols.index("q4_rad")] = a[0, cols.index("q4_rad")] + 0.1 * (a[:, 0] - a[0, 0])
    save("oneway.csv", oneway)
    save("pdhalfrate.csv", a[::2])  # the same run logged at half the rate
    save("scenario3.csv", a, meta=json.dumps(dict(json.loads(side), scenario=3)))
    save("sidetwice.csv", a, meta=side.rstrip().removesuffix("}").rstrip() + ', "controller": "pd"}\n')
    save("one.csv", a[:, [cols.index("t_s"), cols.index("q1_rad"), cols.index("tau1_Nm")]],
         ["t_s", "q1_rad", "tau1_Nm"], "{}")
    one_b = a[:, [cols.index("t_s"), cols.index("q1_rad"), cols.index("tau1_Nm")]]  # a second run of the motion
    save("one_b.csv", np.column_stack([one_b[:, :2], one_b[:, 2] + 1e-4 * np.sin(37.0 * one_b[:, 0])]),
         ["t_s", "q1_rad", "tau1_Nm"], "{}")
    n7 = ["t_s"] + [f"q{j}_rad" for j in range(1, 8)] + [f"tau{j}_Nm" for j in range(1, 8)]
    q = np.column_stack([a[:, 1:5], a[:, 1:4]])
    t = np.column_stack([a[:, 5:9], a[:, 5:8]])
    save("seven.csv", np.column_stack([a[:, 0], q, t]), n7, "{}")
    (d / "adir").mkdir(exist_ok=True)
    (d / "adir.png").mkdir(exist_ok=True)
    (d / "afile").write_text("x\n")
    (d / "side.csv.json").mkdir(exist_ok=True)
    (d / "userdir").mkdir(exist_ok=True)
    (d / "userdir" / "notes.txt").write_text("mine\n")
    (d / "ro").mkdir(exist_ok=True)
    os.chmod(d / "ro", 0o555)
    if not (d / "traj.csv").exists():
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            assert main(["excite", "--duration", "1", "--max-iter", "2", "--out", str(d / "traj.csv")]) == 0
    lines = (d / "traj.csv").read_text().splitlines()
    (d / "traj10ms.csv").write_text("\n".join(lines[:2] + lines[2::10]) + "\n")
    (d / "traj2.csv").write_text("\n".join(lines[:4]) + "\n")
    zero_v = [",".join(f[:5] + ["0"] * 4 + f[9:]) for f in (ln.split(",") for ln in lines[2:])]
    (d / "trajzerov.csv").write_text("\n".join(lines[:2] + zero_v) + "\n")  # velocities 0 while x moves
    _write(d / "seed.yaml", "noise: {seed: -1}\n")
    _write(d / "payload100.yaml", "payload_kg: 100.0\n")
    import yaml

    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert main(["params", "--write", str(d / "model.yaml")]) == 0
    full = yaml.safe_load((d / "model.yaml").read_text())

    def params_file(name, sec, key, value):
        raw = json.loads(json.dumps(full))
        if key is None:
            raw[sec] = value
        else:
            raw[sec][key] = value
        (d / name).write_text(yaml.safe_dump(raw))

    params_file("pulses.yaml", "actuator", "encoder_pulses_per_rev", 5000.5)
    params_file("geom3.yaml", "geometry", None, 3)
    params_file("nanval.yaml", "geometry", "rear_arm_length_m", float("nan"))
    params_file("chains.yaml", "geometry", "lower_half_chains", ["a", "b"])
    (d / "binary.yaml").write_bytes(b"\x89PNG\r\n\x1a\n\x00\xff\xfe binary")
    (d / "empty.yaml").write_text("")
    (d / "list.yaml").write_text("- 1\n- 2\n")
    (d / "twice.yaml").write_text("geometry:\n  rear_arm_length_m: 0.3\n  rear_arm_length_m: 0.4\n")
    (d / "maptwice.yaml").write_text('q{i}: "q{i}_rad"\nq{i}: "tau{i}_Nm"\n')
    (d / "maptwice.json").write_text('{"t": "t_s", "t": "q1_rad"}\n')
    shutil.copy(Path(__file__).resolve().parents[1] / "urdf" / "veloce.urdf", d / "veloce.urdf")
    from cli_checks import ONE_JOINT_URDF  # tests/ helper

    (d / "one.urdf").write_text(ONE_JOINT_URDF)
    model_file = ("format: veloce_pin augmented model 1\nnominal: {{kind: urdf, urdf: {u}}}\njoint_names: [j1]\n"
                  "signals: {{window_s: 0.05, degree: 3}}\njoints: {{'1:j1': []}}\nblock_effects: []\n")
    for name, joints in (("badparam", "[{effect: viscous_friction, parameters: {F_v: {value: abc}}}]"),
                         ("noparams", "[{effect: viscous_friction}]"), ("notlist", "viscous_friction"),
                         ("hugeoffset", "[{effect: torque_offset, parameters: {tau_0: {value: 1.0e+300}}}]")):
        _write(d / f"{name}.yaml", model_file.format(u=d / "one.urdf").replace("[]}", joints + "}", 1))
    _write(d / "badjoint.yaml", model_file.format(u=d / "one.urdf").replace("'1:j1'", "'9:j9'"))
    _write(d / "modeltwice.yaml", model_file.format(u=d / "one.urdf") + "joint_names: [j2]\n")
    _write(d / "shaint.yaml", model_file.format(u=d / "one.urdf").replace("}\njoint_names",
                                                                          ", sha256: " + "1" * 64 + "}\njoint_names"))
    _write(d / "badpreset.yaml", model_file.format(u=d / "one.urdf").replace("{window_s:", "{preset: raw, window_s:"))
    _write(d / "hugewindow.yaml", model_file.format(u=d / "one.urdf").replace("window_s: 0.05", "window_s: 100.0"))
    _write(d / "autowindow.yaml", model_file.format(u=d / "one.urdf").replace("window_s: 0.05", "window_s: auto"))
    _write(d / "nodomain.yaml", model_file.format(u=d / "one.urdf"))
    _write(d / "baddomain.yaml", model_file.format(u=d / "one.urdf")
           + "fitted_domain: {'1:j1': {q_min_rad: 1.0, q_max_rad: .nan, dq_abs_max_rad_s: 1.0}}\n")
    _write(d / "badmotion.yaml", model_file.format(u=d / "one.urdf")
           + "fitted_motion: {joints: [1], scale: [1.0, -1.0], points_q_rad_dq_rad_s: [[0.0, 0.0]]}\n")
    t = np.arange(200) * 1e-3
    np.savez(d / "nosamples.npz", times=t[:0], positions=np.zeros((0, 1)), torques=np.zeros((0, 1)))
    np.savez(d / "texttau.npz", times=t, positions=np.sin(t)[:, None], torques=np.full((200, 1), "n/a"))
    _write(d / "onerow.csv", "t_s,q1_rad,q2_rad,q3_rad,q4_rad,tau1_Nm,tau2_Nm,tau3_Nm,tau4_Nm\n0,0,0,0,0,0,0,0,0\n")
    header, *rows = (d / "pd.csv").read_text().splitlines()

    def replaced(name, columns, value):  # pd.csv with the given columns set to one value (no sidecar)
        _write(d / name, "\n".join([header] + [",".join(value if c in columns else v for c, v in
                                                         zip(header.split(","), r.split(","))) for r in rows]) + "\n")

    replaced("flattau.csv", {"tau2_Nm"}, "0")
    replaced("still2.csv", {"q2_rad"}, "0.1")
    replaced("zerotau.csv", {f"tau{j}_Nm" for j in range(1, 5)}, "0")
    _write(d / "rest1.csv", "t_s,q1_rad,tau1_Nm\n" + "".join(f"{1e-3 * k:.3f},0.5,{0.01 * (k % 5)}\n"
                                                              for k in range(200)))
    (d / "gazempty").mkdir()
    for stem in ("time", "positions", "velocity", "torques"):
        (d / "gazempty" / f"exciting_traj_{stem}.txt").write_text("")
    shutil.copytree(d / "gazempty", d / "gazbadgz")
    (d / "gazbadgz" / "exciting_traj_torques.txt").unlink()
    (d / "gazbadgz" / "exciting_traj_torques.txt.gz").write_bytes(b"not gzip")
    (d / "gazpartial").mkdir()
    shutil.copy(d / "gazempty" / "exciting_traj_positions.txt", d / "gazpartial")
    one = (d / "one.csv").read_text().splitlines()
    _write(d / "onedq0.csv", "\n".join([one[0] + ",dq1_rad_s"] + [r + ",0" for r in one[1:]]) + "\n")
    tail = [f"{float(r.split(',')[0]) + 100.0!r}," + r.split(",", 1)[1] for r in one[-3:]]
    _write(d / "onegap.csv", "\n".join(one[:-3] + tail) + "\n")
    (d / "vdiag").mkdir()
    shutil.copy(d / "model.yaml", d / "vdiag" / "augmented_params.yaml")
    _write(d / "vdiag" / "augmented_model.yaml", "fitted_domain: {'3:q3': {q_min_rad: 1.0, q_max_rad: 0.5, "
                                                 "dq_abs_max_rad_s: 1.0}}\n")
    (d / "vdiagbin").mkdir()
    shutil.copy(d / "model.yaml", d / "vdiagbin" / "augmented_params.yaml")
    shutil.copy(d / "binary.yaml", d / "vdiagbin" / "augmented_model.yaml")
    return d


def run_case(args: tuple[str, ...], d: Path) -> tuple[int, str, str]:
    """The case through ``veloce_pin.cli.main`` in this process: (exit code, stdout, stderr)."""
    from veloce_pin.cli import main

    out, err = io.StringIO(), io.StringIO()
    argv = [a.replace("{d}", str(d)) for a in args]
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main(argv)
    except SystemExit as exc:  # argparse usage error
        rc = exc.code if isinstance(exc.code, int) else 2
    except BaseException as exc:  # a traceback escaping main
        return 99, out.getvalue(), f"TRACEBACK {type(exc).__name__}: {exc}"
    return rc, out.getvalue(), err.getvalue()


def behaves(case, d: Path) -> tuple[bool, str]:
    """(whether the case behaves, why not)."""
    cid, args, outcome, words, absent = case
    before = {p.name for p in d.iterdir()}
    rc, out, err = run_case(args, d)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    last = lines[-1].lower() if lines else ""
    for rel in absent:
        if (d / rel).exists():
            return False, f"{rel} was written"
    leftovers = [p.name for p in d.iterdir() if p.name not in before and (".tmp" in p.name or ".stage-" in p.name)]
    if leftovers:
        return False, f"left {leftovers}"
    if rc == 0:
        return outcome in (OK, EITHER), "exit 0 (a result for a bad input)" if outcome == ERROR else ""
    if rc != 2:
        return False, f"exit {rc}: {last[:200]}"
    if "internal error" in last or "traceback" in err.lower():
        return False, f"internal error: {last[:200]}"
    # the package and its argparse usage errors print exactly one line
    if len(lines) != 1:
        return False, f"{len(lines)} stderr lines"
    if outcome == OK:
        return False, f"exit 2: {last[:200]}"
    missing = [w for w in words if w not in last]
    if missing:
        return False, f"line lacks {missing}: {last[:200]}"
    return True, ""


@pytest.fixture(scope="module")
def corpus_dir(tmp_path_factory):
    d = prepare(tmp_path_factory.mktemp("bad_inputs"))
    yield d
    os.chmod(d / "ro", 0o755)


def _marks(cid):
    return [pytest.mark.slow] if cid in SLOW else []


@pytest.mark.parametrize("case", [pytest.param(c, id=c[0], marks=_marks(c[0])) for c in CORPUS])
def test_corpus_case(case, corpus_dir):
    if os.geteuid() == 0 and "readonly" in case[0]:
        pytest.skip("root writes into read-only folders")
    ok, why = behaves(case, corpus_dir)
    assert ok, why


@pytest.mark.parametrize("urdf", ["empty.yaml", "binary.yaml", "list.yaml"])
def test_a_file_urdfdom_cannot_parse_gets_one_stderr_line_in_a_real_process(urdf, corpus_dir):
    """urdfdom writes its parse errors to file descriptor 2 (around ``sys.stderr``, so the in-process corpus does
    not see them): run as a user does, the process still prints exactly one line, naming the file, and exits 2."""
    import subprocess

    r = subprocess.run([sys.executable, "-m", "veloce_pin.cli", "diagnose", str(corpus_dir / "one.csv"), "--urdf",
                        str(corpus_dir / urdf)], capture_output=True, text=True, timeout=120)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2 and len(lines) == 1 and urdf in lines[0], r.stderr


@pytest.mark.parametrize("sig, code", [("SIGTERM", 143), ("SIGINT", 130)])
def test_an_interrupted_run_prints_one_line_and_leaves_no_partial_output(sig, code, tmp_path):
    """SIGTERM or Ctrl-C during `reproduce --out DIR` (a run of about a minute): one stderr line, exit 128 + the
    signal, neither DIR nor a staging folder beside it left behind."""
    import signal
    import subprocess

    # SIGINT at its default in the child: a pytest-xdist worker may ignore it, and an ignored SIGINT is inherited
    p = subprocess.Popen([sys.executable, "-m", "veloce_pin.cli", "reproduce", "--out", str(tmp_path / "r"),
                          "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(6.0)  # past the imports, into the work
    assert p.poll() is None, "the run ended before the signal"
    p.send_signal(getattr(signal, sig))
    err = p.communicate(timeout=120)[1]
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert p.returncode == code and len(lines) == 1 and "interrupted" in lines[0], err
    assert sorted(x.name for x in tmp_path.iterdir()) == []


def main(argv=None) -> int:  # pragma: no cover - the before/after count of the corpus
    import tempfile
    d = prepare(Path(tempfile.mkdtemp(prefix="bad_inputs_")))
    cases = [c for c in CORPUS if ("--all" in (argv or sys.argv[1:]) or c[0] not in SLOW)
             and not (os.geteuid() == 0 and "readonly" in c[0])]
    n_ok = 0
    for case in cases:
        t0 = time.perf_counter()
        ok, why = behaves(case, d)
        n_ok += ok
        print(f"{'ok ' if ok else 'BAD'} {case[0]:<36s} {time.perf_counter() - t0:6.1f} s  {why}", flush=True)
    os.chmod(d / "ro", 0o755)
    print(f"{n_ok} of {len(cases)} cases behave")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
