"""``veloce-pin reproduce``: the paper's experiments in simulation, written as ``report.md`` + figures.

Steps (each a call into the package; nothing here computes physics):

1. the model audit: simplified model (7) against the full closed-chain dynamics
   (:func:`veloce_pin.reporting.audit.compare_models`), point-mass and uniform-rod forearms, both scenarios;
2. the friction identification of Sec. V-B on a PD run of scenario 1 (with torque noise), against
   the plant's truth and the paper's Table I;
3. the 2 x 3 experiments (PDFF, Ex-PDFF I, Ex-PDFF II; scenarios 1 and 2) in both model
   conventions, Ex-PDFF II with the IDENTIFIED friction as in the paper; Tables II and III beside
   the published numbers, improvements computed the paper's way, 100 (PDFF - Ex) / PDFF;
4. figures like Figs. 4-10;
5. a diagnosis case (:func:`veloce_pin.reporting.cases.diagnosis_case_for_report`) and the paper's friction
   identification problem explained (:func:`veloce_pin.identification.base_parameters.paper_problem_for_report`).

Files are written through :mod:`veloce_pin.files` (report.md, results.json, the figures).
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Callable

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from veloce_pin.dynamics import models
from veloce_pin.files import finite_json, output_folder, save_figure, write_text
from veloce_pin.identification.base_parameters import paper_problem_for_report
from veloce_pin.identification.friction import identify_friction
from veloce_pin.params import TABLE_I, default_params
from veloce_pin.reporting.audit import compare_models
from veloce_pin.reporting.cases import diagnosis_case_for_report
from veloce_pin.robot import kinematics as K
from veloce_pin.sim import experiment
from veloce_pin.sim.control import LABELS
from veloce_pin.sim.plant import plant_config
from veloce_pin.sim.trajectories import reference_trajectory, scenario_params

__all__ = ["PAPER_TABLES", "CONTROLLERS", "IDENTIFICATION_TORQUE_STD_NM", "improvement_pct", "figure_reference_path",
           "figure_tracking", "figure_torques", "torque_budget_Nm", "reproduce"]

#: The paper's Tables II and III: (scenario, controller) -> (RMSET [cm], RMSER [deg]).
PAPER_TABLES = {
    (1, "pdff"): (0.0089, 0.7614), (1, "ex-pdff-1"): (0.0084, 0.7386), (1, "ex-pdff-2"): (0.0072, 0.5661),
    (2, "pdff"): (0.0349, 1.5119), (2, "ex-pdff-1"): (0.0251, 1.4), (2, "ex-pdff-2"): (0.0231, 1.2464),
}
CONTROLLERS = ("pdff", "ex-pdff-1", "ex-pdff-2")
ZOOM_S = {1: (4.5, 5.5), 2: (0.5, 1.5)}  # the paper's zoom windows (Figs. 6 and 9)
#: Torque noise of the identification run [N m] (ASSUMED: the drive's current noise, not published).
IDENTIFICATION_TORQUE_STD_NM = 0.05


def improvement_pct(base: float, new: float) -> float:
    """The paper's improvement: 100 (base - new) / base [%]."""
    return 100.0 * (base - new) / base


def _save(fig: Figure, path: Path) -> Path:
    """Save through :func:`veloce_pin.files.save_figure` (dpi 110) with a tight bounding box."""
    with matplotlib.rc_context({"savefig.bbox": "tight"}):
        return save_figure(fig, path, dpi=110)


def figure_reference_path(out: Path) -> Path:
    """Fig. 4: the desired trajectory in Cartesian space (3-D), coloured by the tool angle."""
    p = default_params()
    tr = reference_trajectory(p, 1)
    fig = Figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    sc = ax.scatter(tr.X[:, 0] * 1e3, tr.X[:, 1] * 1e3, tr.X[:, 2] * 1e3, c=np.degrees(tr.X[:, 3]), s=2, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="alpha [deg]", shrink=0.7)
    ax.set_xlabel("x [mm]"); ax.set_ylabel("y [mm]"); ax.set_zlabel("z [mm]")
    ax.set_title("Fig. 4 (simulated): reference path, 12 quintic segments of 51.9 mm")
    path = out / "fig4_reference_path.png"
    return _save(fig, path)


def figure_tracking(runs: dict, scenario: int, out: Path, zoom: tuple[float, float] | None) -> Path:
    """Figs. 5/6 (scenario 1) and 8/9 (scenario 2): translational and rotational tracking errors."""
    fig = Figure(figsize=(8, 5.5))
    axs = fig.subplots(2, 1, sharex=True)
    for c in CONTROLLERS:
        r = runs[c]
        t = r.log.t_s
        m = np.ones_like(t, bool) if zoom is None else (t >= zoom[0]) & (t <= zoom[1])
        axs[0].plot(t[m], 1e3 * np.linalg.norm(r.error[m, :3], axis=1), lw=0.8, label=LABELS[c])
        axs[1].plot(t[m], np.degrees(r.error[m, 3]), lw=0.8, label=LABELS[c])
    axs[0].set_ylabel("|e_xyz| [mm]"); axs[1].set_ylabel("e_alpha [deg]"); axs[1].set_xlabel("t [s]")
    axs[0].legend(loc="upper right", fontsize=8)
    n = {1: (5, 6), 2: (8, 9)}[scenario][0 if zoom is None else 1]
    axs[0].set_title(f"Fig. {n} (simulated): scenario {scenario}, platform tracking error"
                     + (f", zoom {zoom[0]}-{zoom[1]} s" if zoom else ""))
    path = out / f"fig{n}_scenario{scenario}_tracking{'_zoom' if zoom else ''}.png"
    return _save(fig, path)


def figure_torques(runs: dict, scenario: int, out: Path, peak_Nm: float) -> Path:
    """Figs. 7 / 10: control torques of the three controllers against the motor's peak torque."""
    fig = Figure(figsize=(8, 7))
    axs = fig.subplots(4, 1, sharex=True)
    for c in CONTROLLERS:
        r = runs[c]
        for j in range(4):
            axs[j].plot(r.log.t_s, r.log.tau_Nm[:, j], lw=0.6, label=LABELS[c])
    tmax = max(float(np.max(np.abs(runs[c].log.tau_Nm))) for c in CONTROLLERS)
    for j in range(4):
        axs[j].set_ylabel(f"tau_{j + 1} [N m]")
        axs[j].axhline(peak_Nm, color="r", lw=0.8, ls="--"); axs[j].axhline(-peak_Nm, color="r", lw=0.8, ls="--")
        axs[j].set_ylim(-1.3 * tmax, 1.3 * tmax)
    axs[0].legend(loc="upper right", fontsize=7, ncol=3)
    axs[-1].set_xlabel("t [s]")
    n = 7 if scenario == 1 else 10
    axs[0].set_title(f"Fig. {n} (simulated): scenario {scenario}, control torques "
                     f"(limit +-{peak_Nm:g} N m, red, off scale)")
    path = out / f"fig{n}_scenario{scenario}_torques.png"
    return _save(fig, path)


def _table_rows(results: dict, scenario: int, ctrl: str) -> list[str]:
    """Rows of a Table II/III: simulated vs published, with improvements of the paper's form."""
    rows = []
    for conv in ("consistent", "as-published"):
        base = results[(scenario, "pdff", conv)]
        ex = results[(scenario, ctrl, conv)]
        pb, pe = PAPER_TABLES[(scenario, "pdff")], PAPER_TABLES[(scenario, ctrl)]
        rows.append(f"| {scenario} | {conv} | Standard PDFF | {base['rmset_cm']:.5f} | {base['rmser_deg']:.4f} | "
                    f"{pb[0]:.4f} | {pb[1]:.4f} |")
        rows.append(f"| | | {LABELS[ctrl]} | {ex['rmset_cm']:.5f} | {ex['rmser_deg']:.4f} | {pe[0]:.4f} | "
                    f"{pe[1]:.4f} |")
        rows.append(f"| | | Improvements | {improvement_pct(base['rmset_cm'], ex['rmset_cm']):.2f} % | "
                    f"{improvement_pct(base['rmser_deg'], ex['rmser_deg']):.2f} % | "
                    f"{improvement_pct(pb[0], pe[0]):.2f} % | "
                    f"{improvement_pct(pb[1], pe[1]):.2f} % |")
    return rows


def reproduce(out_dir: str | os.PathLike, progress: Callable[[str, float], None] | None = None,
              log: Callable[[str], None] = lambda s: None, *, force: bool = False,
              engine: str | None = None) -> dict:
    """Run everything and write ``out_dir/report.md``, ``out_dir/results.json`` and the figures.

    ``progress(label, fraction)`` is called during the long simulations. ``engine``: the simulation engine
    of the PD identification run and the experiments (:func:`veloce_pin.sim.experiment.run`; None: its
    default, :data:`veloce_pin.sim.settings.DEFAULT_ENGINE`). Returns the results dict.
    The files are written as one set (:func:`veloce_pin.files.output_folder`): a killed run leaves the
    previous complete report or nothing new; ``force`` accepts a non-empty folder that veloce-pin did not
    create (its other files are kept). The paths recorded in the JSON / Markdown files name ``out_dir``.
    """
    with output_folder(out_dir, force=force, relocate=(".json", ".md"), kind="reproduce") as out:
        data = _reproduce_into(Path(out), progress, log, engine)
    return _relocate(data, os.fspath(out), os.fspath(out.target))


def _relocate(x, stage: str, final: str):
    """``x`` with the staging folder's path replaced by the final one in every str / Path (types kept)."""
    if isinstance(x, dict):
        return {k: _relocate(v, stage, final) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return type(x)(_relocate(v, stage, final) for v in x)
    if isinstance(x, str):
        return x.replace(stage, final)
    if isinstance(x, Path):
        return Path(os.fspath(x).replace(stage, final))
    return x


def _reproduce_into(out: Path, progress, log, engine: str | None) -> dict:
    t_start = time.perf_counter()
    p = default_params()
    prog = (lambda label: (lambda f: progress(label, f))) if progress else (lambda label: None)

    # 1. model audit -------------------------------------------------------------------------
    log("model comparison (7) vs full closed chain ...")
    audit = {}
    for forearm in ("point-mass", "uniform-rod"):
        for sc in (1, 2):
            audit[(forearm, sc)] = compare_models(scenario_params(p, sc), forearm=forearm, scenario=sc, n_random=200,
                                                  trajectory_stride=5)

    # 2. friction identification (Sec. V-B) ----------------------------------------------------
    log("friction identification: PD run, scenario 1 ...")
    id_plant = plant_config({"noise": {"torque_std": IDENTIFICATION_TORQUE_STD_NM, "seed": 1}},
                            source="built-in truth + torque noise")
    pd_run = experiment.run("pd", scenario=1, plant=id_plant, progress=prog("PD (identification)"), engine=engine)
    fest = identify_friction(pd_run.log, scenario_params(p, 1))
    p_identified = fest.as_params(p)

    # 3. experiments ---------------------------------------------------------------------------
    results: dict = {}
    runs: dict = {}
    for sc in (1, 2):
        for conv in ("consistent", "as-published"):
            for c in CONTROLLERS:
                if c == "pdff" and conv == "as-published":
                    # Gamma of eq. (7) has no J: PDFF is the same run in both conventions
                    results[(sc, c, conv)] = results[(sc, c, "consistent")]
                    continue
                log(f"scenario {sc}, {LABELS[c]}, {conv} ...")
                r = experiment.run(c, scenario=sc, model_params=p_identified if c == "ex-pdff-2" else p,
                                   convention=conv, progress=prog(f"S{sc} {c} {conv}"), engine=engine)
                results[(sc, c, conv)] = r.summary()
                if conv == "consistent":
                    runs[(sc, c)] = r

    # 4. figures -------------------------------------------------------------------------------
    log("figures ...")
    figs = {"fig4": figure_reference_path(out)}
    peak = p.actuator.peak_torque_Nm
    for sc in (1, 2):
        rs = {c: runs[(sc, c)] for c in CONTROLLERS}
        figs[f"s{sc}_tracking"] = figure_tracking(rs, sc, out, None)
        figs[f"s{sc}_zoom"] = figure_tracking(rs, sc, out, ZOOM_S[sc])
        figs[f"s{sc}_torques"] = figure_torques(rs, sc, out, peak)

    # 5. the diagnosis case and the paper's identification problem -----------------------------
    log("veloce_pin.reporting.cases.diagnosis_case_for_report ...")
    diag = diagnosis_case_for_report(out)
    log("veloce_pin.identification.base_parameters.paper_problem_for_report ...")
    paper_problem = paper_problem_for_report(out)

    wall = time.perf_counter() - t_start
    md = _markdown(audit, fest, results, figs, out, diag, paper_problem, wall, pd_run)
    write_text(out / "report.md", md)
    data = {
        "model_comparison": {f"{k[0]}/scenario{k[1]}": {kk: v[kk] for kk in ("max_abs_err_Nm", "rms_abs_err_Nm",
                                                                              "max_rel_err", "per_joint")}
                             for k, v in audit.items()},
        "friction_identification": fest.to_dict(),
        "experiments": {f"scenario{k[0]}/{k[1]}/{k[2]}": v for k, v in results.items()},
        "paper": {f"scenario{k[0]}/{k[1]}": {"rmset_cm": v[0], "rmser_deg": v[1]} for k, v in PAPER_TABLES.items()},
        "diagnosis": None if diag is None else {k: v for k, v in diag.items() if k != "markdown"},
        "paper_problem": None if paper_problem is None else {k: v for k, v in paper_problem.items() if k != "markdown"},
        "wall_s": wall,
    }
    text = json.dumps(data, indent=2, default=str)
    finite_json(json.loads(text), out / "results.json")
    write_text(out / "results.json", text)
    return data


def _ordering(results: dict, sc: int, conv: str) -> str:
    v = [(results[(sc, c, conv)]["rmset_cm"], results[(sc, c, conv)]["rmser_deg"]) for c in CONTROLLERS]
    t = "RMSET " + (" > ".join(LABELS[c] for c in CONTROLLERS) if v[0][0] > v[1][0] > v[2][0] else
                    ", ".join(f"{LABELS[c]} {x[0]:.5f}" for c, x in zip(CONTROLLERS, v)))
    r = "RMSER " + (" > ".join(LABELS[c] for c in CONTROLLERS) if v[0][1] > v[1][1] > v[2][1] else
                    ", ".join(f"{LABELS[c]} {x[1]:.4f}" for c, x in zip(CONTROLLERS, v)))
    return f"{t}; {r}"


def torque_budget_Nm(scenario: int) -> dict:
    """RMS over the reference of scenario ``scenario`` [N m], mean over the joints, of the terms
    Ex-PDFF I adds (J q'', B q') and of the friction F(q') that only Ex-PDFF II compensates."""
    p = scenario_params(default_params(), scenario)
    tr = reference_trajectory(p, scenario)
    q, qd, qdd, _, _ = K.joint_motion(p, tr.X, tr.Xd, tr.Xdd)
    rms = lambda a: float(np.mean(np.sqrt(np.mean(a ** 2, axis=0))))  # noqa: E731
    return {"rotor_inertia": rms(models.actuator_inertia_kgm2(p, "consistent") * qdd),
            "rear_arm_double_count": rms(p.inertia.rear_arm_inertia_kgm2 * qdd),
            "damping": rms(p.actuator.damping_Nms_rad * qd), "friction": rms(models.friction_torque(p, qd)),
            "gamma": rms(models.gamma_cartesian(p, tr.X, tr.Xd, tr.Xdd))}


def _markdown(audit, fest, results, figs, out, diag, paper_problem, wall, pd_run) -> str:
    rel = lambda path: os.path.relpath(path, out)  # noqa: E731
    p = default_params()
    b1, b2 = torque_budget_Nm(1), torque_budget_Nm(2)
    reduced = pd_run.settings.get("engine") == "reduced"
    plant_text = ("the exact closed-chain rigid-body dynamics in its 4 independent coordinates (reduced engine: "
                  "Gamma^3's rigid part + drive, compiled RK4; the reference engine, the URDF tree + 8 loop closures "
                  "with Pinocchio constrained dynamics, is `--engine closed-chain`)" if reduced else
                  "the full closed-chain rigid-body model (URDF tree + 8 loop closures, Pinocchio constrained "
                  "dynamics, RK4)")
    L = ["# VELOCE in simulation: the experiments of Saied et al. (IROS 2018)", "",
         f"Generated by `veloce-pin reproduce`. The plant is {plant_text} with uniform forearm rods, "
         "rotor inertia and damping, Table-I friction (joint III viscous taken positive), "
         "torque saturation and 20000-count encoders. The controllers use the paper's models (7), (9), (11) "
         "with the toolkit's parameters; geometry and masses not published by the paper are ASSUMED "
         "(see `veloce_pin/params.py`).", ""]
    # audit
    L += ["## 1. Simplified model (7) against the full closed-chain dynamics", "",
          "| forearm rods | scenario | max abs gap [N m] per joint | RMS gap [N m] per joint | max rel. gap |",
          "|---|---|---|---|---|"]
    for (forearm, sc), a in audit.items():
        pj = a["per_joint"]
        L.append(f"| {forearm} | {sc} | {', '.join(f'{x:.3g}' for x in pj['max_abs_err_Nm'])} | "
                 f"{', '.join(f'{x:.3g}' for x in pj['rms_abs_err_Nm'])} | {a['max_rel_err']:.2e} |")
    L += ["", "With point-mass rods (the paper's assumption 2, made exact) the two models are the same "
          "Lagrangian and agree to round-off; with uniform rods the rods' own rotational inertia is what (7) "
          "misses.", ""]
    # friction identification
    f = fest.to_dict()
    L += ["## 2. Friction identification (Sec. V-B, eqs. (17)-(18))", "",
          f"PD-only run of scenario 1 (torque noise {IDENTIFICATION_TORQUE_STD_NM} N m std, ASSUMED), "
          f"{f['settings']['derivatives']}; samples with |q'| < {f['settings']['v_min_rad_s']} rad/s left out.", "",
          "| joint | f_c [N m] (truth) | f_v [N m s/rad] (truth) | d [N m] (truth) | cond(A) | flags | "
          "paper's Table I (f_c, f_v, d) |",
          "|---|---|---|---|---|---|---|"]
    for j in f["joints"]:
        i = j["joint"] - 1
        s = j["stderr"]
        L.append(f"| {j['joint']} | {j['fc']:.4f} ± {s['fc']:.4f} ({p.friction.coulomb_Nm[i]:.4f}) | "
                 f"{j['fv']:.4f} ± {s['fv']:.4f} ({p.friction.viscous_Nms_rad[i]:.4f}) | {j['d']:.4f} ± {s['d']:.4f} "
                 f"({p.friction.offset_Nm[i]:.4f}) | {j['condition_number']:.2f} | "
                 f"{', '.join(j['non_physical']) or '-'} | "
                 f"{TABLE_I['coulomb_Nm'][i]}, {TABLE_I['viscous_Nms_rad'][i]}, {TABLE_I['offset_Nm'][i]} |")
    L += ["", "Ex-PDFF II below uses these identified values, as the paper did.", ""]
    # tables
    for sec, ctrl, name in ((3, "ex-pdff-1", "II"), (4, "ex-pdff-2", "III")):
        L += [f"## {sec}. Table {name}: control performance of {LABELS[ctrl]} (simulated vs published)", "",
              "| scenario | convention | control | RMSET [cm] | RMSER [deg] | paper RMSET [cm] | paper RMSER [deg] |",
              "|---|---|---|---|---|---|---|"]
        for sc in (1, 2):
            L += _table_rows(results, sc, ctrl)
        L.append("")
    sat = [f"{k}" for k, v in results.items() if v["saturated"]]
    tq = max(v["max_abs_torque_Nm"] for v in results.values())
    gap = max(v["max_closure_gap_m"] for v in results.values())
    drift = max(v["max_integrator_drift_m"] for v in results.values())
    rtf = [results[(1, c, "consistent")]["real_time_factor"] for c in CONTROLLERS]
    L += [f"Largest commanded torque {tq:.2f} N m (limit {p.actuator.peak_torque_Nm:g} N m; saturated runs: "
          f"{', '.join(sat) or 'none'}); "
          + ("no loop closure to drift or project (reduced engine); " if reduced else
             f"loop-closure gap <= {gap:.1e} m after projection, integrator drift per period <= {drift:.1e} m; ") +
          f"scenario 1 ran {min(rtf):.1f}-{max(rtf):.1f}x faster than real time.", ""]
    # honest comparison
    L += ["## 5. Where the simulation agrees with the paper, and where not", "",
          f"- Ordering, consistent convention: scenario 1: {_ordering(results, 1, 'consistent')}; "
          f"scenario 2: {_ordering(results, 2, 'consistent')}.",
          f"- Ordering, as-published convention: scenario 1: {_ordering(results, 1, 'as-published')}; "
          f"scenario 2: {_ordering(results, 2, 'as-published')}.",
          "- Agreement: the errors have the paper's size (hundredths of a millimetre in translation, tenths of a "
          "degree in rotation: they sit at the encoder resolution, 2 pi / 20000 rad = 0.3 mrad at the motor) and "
          "Ex-PDFF II, which compensates friction and the offsets d, is clearly the best in both scenarios.",
          f"- Disagreement: Ex-PDFF I gains little or nothing here, where the paper reports 5.6 % and 28 %. In the "
          f"plant the rotor inertia is the published 0.0041 kg m^2: along the reference, J q'' is "
          f"{b1['rotor_inertia']:.3f} N m RMS in scenario 1 and {b2['rotor_inertia']:.3f} N m in scenario 2 (B q': "
          f"{b2['damping']:.4f} N m), against {b1['friction']:.2f} and {b2['friction']:.2f} N m RMS of friction and "
          f"offset that PDFF and Ex-PDFF I both leave uncompensated (mean over the joints). The tracking error adds "
          f"these roughly in quadrature, so removing J q'' changes it by about 1 % at most, less than the spread "
          f"caused by encoder quantisation. On a friction-free plant with exact encoders and point-mass rods "
          f"Ex-PDFF I cuts the error by more than half (`tests/test_experiments.py`); with uniform rods the rods' "
          f"own inertia, missed by both, dominates there too. The paper's 28 % "
          f"needs an actuator effect larger than the published J; the as-published J = 0.0126 kg m^2 counts the "
          f"rear arm's 0.0085 kg m^2 ({b2['rear_arm_double_count']:.3f} N m RMS in scenario 2) a second time (it is "
          f"already in M(q) through eq. (5)), and in simulation that double count makes Ex-PDFF I worse, not better.",
          "- The controller's rate error is the backward difference of the position error. Differencing only the "
          "encoder (and comparing with q_d' at the sample) lags by half a period and injects K_v T/2 q'' = "
          "0.003 kg m^2 of spurious inertia feedforward, 73 % of the rotor inertia: a PDFF implemented that way "
          "already compensates most of J by accident (see `veloce_pin/control.py`).",
          "- The paper's path, duration and masses are not published; ours are assumptions, so only orders of "
          "magnitude and orderings can be compared, not digits.", ""]
    L += ["## 6. Figures", "", f"![Fig. 4]({rel(figs['fig4'])})", ""]
    for sc in (1, 2):
        L += [f"![tracking S{sc}]({rel(figs[f's{sc}_tracking'])})", f"![zoom S{sc}]({rel(figs[f's{sc}_zoom'])})",
              f"![torques S{sc}]({rel(figs[f's{sc}_torques'])})", ""]
    if diag is not None:
        L += ["## 7. Diagnosis case", "", diag.get("markdown", ""), ""]
    if paper_problem is not None:
        L += ["## 8. Why the paper's Table I has a negative viscous coefficient", "", paper_problem.get("markdown", ""),
              ""]
    L += [f"_Report generated in {wall:.0f} s._", ""]
    return "\n".join(L)
