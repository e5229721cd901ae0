"""Cases of ``veloce-pin reproduce`` built from the other packages (each returns numbers, files and markdown).

:func:`diagnosis_case_for_report`: the diagnosis of a friction-bearing plant's log with a frictionless
standard PDFF model (:mod:`veloce_pin.diagnosis.veloce`).
"""

from __future__ import annotations

from pathlib import Path

from veloce_pin.diagnosis.veloce import VeloceModel, run_diagnosis
from veloce_pin.files import output_folder
from veloce_pin.measurement.logs import write_log
from veloce_pin.params import default_params
from veloce_pin.sim.experiment import run
from veloce_pin.sim.plant import plant_config
from veloce_pin.sim.trajectories import exciting_trajectory

__all__ = ["diagnosis_case_for_report"]


def diagnosis_case_for_report(out_dir, scenario: int | str = "exciting", torque_std_Nm: float = 0.03,
                              seed: int = 11) -> dict:
    """The standard PDFF model (Gamma of eq. (7) + actuator + the default plant's uniform-rod forearm inertia,
    NO friction: f_c = f_v = d = 0) against the
    friction-bearing default plant (Table I friction), run with the standard PDFF controller on
    ``scenario`` (1, 2, or ``"exciting"`` = :func:`exciting_trajectory`, default), torque noise
    ``torque_std_Nm`` [N m], encoder quantisation on.

    Why the exciting trajectory by default: on the scenario path cos(q_i) is nearly constant, so
    a torque offset and a gravity-moment error have nearly the same column and an offset can be named
    as ``gravity_moment``.

    Writes the log, the frictionless parameter file, the diagnosis outputs and figures into
    ``out_dir``; returns the numbers, the figure paths and a markdown snippet (key ``markdown``).
    """
    # one set: inside reproduce's own set this writes straight into it
    with output_folder(out_dir, kind="reproduce") as stage:
        res = _diagnosis_case(Path(stage), scenario, torque_std_Nm, seed)
    if hasattr(stage, "final"):  # the paths the files have once the set is in place
        for key in ("files", "figures"):
            res[key] = [str(stage.final(f)) for f in res[key]]
    return res


def _diagnosis_case(out: Path, scenario, torque_std_Nm: float, seed: int) -> dict:
    p0 = default_params()
    no_friction = {"coulomb_Nm": [0.0] * 4, "viscous_Nms_rad": [0.0] * 4, "offset_Nm": [0.0] * 4}
    p_std = p0.with_overrides({"friction": no_friction}, origin="standard PDFF model (no friction)")
    p_std.save(out / "standard_model_params.yaml")
    cfg = plant_config({"noise": {"torque_std": float(torque_std_Nm), "seed": int(seed)}},
                       source="default plant (Table I friction) + torque noise")
    if scenario == "exciting":
        rr = run("pdff", trajectory=exciting_trajectory(p0), plant=cfg, model_params=p_std)
    else:
        rr = run("pdff", scenario=int(scenario), plant=cfg, model_params=p_std)
    write_log(out / "friction_plant_log.csv", rr.log)
    d = run_diagnosis(rr.log, VeloceModel(p_std, "consistent", "standard PDFF model (no friction)"))
    paths = [str(x) for x in d.write_outputs(out)]
    j = d.to_json()
    truth = {"coulomb_friction": p0.friction.coulomb_Nm, "torque_offset": p0.friction.offset_Nm,
             "viscous_friction": p0.friction.viscous_Nms_rad}  # B stays in the standard model (Gamma^1 of eq. (9))
    rows = []
    for e in j["effects"]:
        tv = truth.get(e["name"])
        for pn, val in e["parameters"].items():
            js = ", ".join(map(str, e["joints"]))
            one = tv is not None and len(e["joints"]) == 1
            t_txt = f"{tv[e['joints'][0] - 1]:.4g}" if one else "(none in the plant)"
            ls = f" (least squares {e['correction']['least_squares'][pn]:.4g})" if e.get("correction") else ""
            rows.append(f"| {e['name']} | {js} | {pn} = {val:.4g} +- {e['stderr'][pn]:.2g} {e['units'][pn]}{ls} | "
                        f"{t_txt} |")
    gb, ga = j["simulation_gap_before"], j["simulation_gap_after"]
    b, a = j["residual_rms_before_Nm"], j["residual_rms_after_Nm"]
    where = "the exciting trajectory" if scenario == "exciting" else f"scenario {scenario}"
    md = [f"### Diagnosis: standard PDFF model vs the friction-bearing plant ({where})", "",
          f"Log: PDFF on the default plant (Table I friction, encoder quantisation, torque noise {torque_std_Nm} "
          "N m); nominal model = Gamma of eq. (7) + rotor inertia and damping + the rods' rotational inertia (uniform "
          "rods, as the plant), no friction; Coulomb friction bias-corrected by simulation "
          "(`simulation_bias_correction`).", "",
          "| effect | joint | fitted | truth (Table I) |", "|---|---|---|---|", *rows, "",
          "| joint | held-out residual RMS before [N m] | after [N m] |", "|---|---|---|",
          *[f"| {k + 1} | {b[k]:.3f} | {a[k]:.3f} |" for k in range(4)], ""]
    if gb and gb.get("available"):
        md += [f"Simulation gap (replay of PDFF on the model vs the log): commanded-torque RMS gap per joint "
               f"{', '.join(f'{x:.3f}' for x in gb['torque_rms_gap_Nm'])} N m before, "
               f"{', '.join(f'{x:.3f}' for x in ga['torque_rms_gap_Nm'])} N m after; RMSET measured "
               f"{1e4 * gb['measured_rmset_cm']:.2f} um, nominal model {1e4 * gb['rmset_cm']:.2f} um, augmented "
               f"{1e4 * ga['rmset_cm']:.2f} um.", ""]
    md += [f"Verdict: {j['verdict']}", ""]
    figs = [x for x in paths if x.endswith(".png")]
    md += [f"![{Path(f).stem}]({Path(f).name})" for f in figs]
    return {"effects": j["effects"], "residual_rms_before_Nm": b, "residual_rms_after_Nm": a,
            "simulation_gap_before": gb, "simulation_gap_after": ga, "verdict": j["verdict"], "figures": figs,
            "files": paths, "markdown": "\n".join(md)}
