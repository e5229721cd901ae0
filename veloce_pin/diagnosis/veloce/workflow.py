"""The VELOCE diagnosis workflow: compare, locate, name, add, and show the simulation gap shrink.

:func:`run_diagnosis` fits the effect library of :mod:`veloce_pin.diagnosis.veloce.nominal` to a log with the
generic engine (:func:`veloce_pin.diagnosis.engine.diagnose`), corrects the velocity-nonlinear parameters
by simulation (:func:`~veloce_pin.diagnosis.veloce.replay.simulation_bias_correction`, default on), writes
the augmented parameters (:func:`~veloce_pin.diagnosis.veloce.augment.augmented_params`), replays the
controller on the nominal and the augmented model (:func:`~veloce_pin.diagnosis.veloce.replay.simulation_gap`)
and locates the residual (:func:`~veloce_pin.diagnosis.veloce.locate.locate`).

Rest samples (option ``rest_speed_rad_s`` of :func:`run_diagnosis`, default None = off): samples with
|q'_f| below it leave the fit and the held-out score (:func:`veloce_pin.diagnosis.engine.diagnose`). It is
not the default: the mask also removes the low-speed samples that carry the Stribeck torque together with
the stiction at rest, so it does not make a Stribeck term easier to identify.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from veloce_pin.diagnosis.engine import DiagnosisResult, diagnose
from veloce_pin.diagnosis.report import write_outputs
from veloce_pin.diagnosis.selection import SelectionCriteria
from veloce_pin.diagnosis.veloce.augment import Augmentation, augmented_params
from veloce_pin.diagnosis.veloce.locate import GAP_FIGURE_NAME, LOCATE_FIGURE_NAME, gap_figure, locate, locate_figure
from veloce_pin.diagnosis.veloce.nominal import VeloceModel, load_nominal_model, veloce_joint_effects
from veloce_pin.diagnosis.veloce.replay import simulation_bias_correction, simulation_gap
from veloce_pin.exceptions import ModelError
from veloce_pin.files import output_folder, save_figure, write_json
from veloce_pin.identification.settings import DIAGNOSIS_WINDOW_S
from veloce_pin.params import VeloceParams
from veloce_pin.progress import ProgressBar

__all__ = ["VeloceDiagnosis", "run_diagnosis"]


@dataclass
class VeloceDiagnosis:
    """Result of :func:`run_diagnosis`: the engine result, the augmented model, the simulation gaps."""

    result: DiagnosisResult
    model: VeloceModel
    augmentation: Augmentation
    simulation_gap_before: dict | None
    simulation_gap_after: dict | None
    locate: dict
    log: object = None
    elapsed_s: float = 0.0
    bias_correction: dict | None = None  # summary of :func:`simulation_bias_correction`
    #: several logs diagnosed together: the gaps (before, after) of logs 2, 3, ... (those of log 1 above)
    other_gaps: list = field(default_factory=list)
    n_logs: int = 1

    @property
    def augmented_params(self) -> VeloceParams:
        return self.augmentation.params

    def effects(self) -> list[dict]:
        return self.to_json()["effects"]

    def to_json(self) -> dict:
        """The diagnosis schema: ``effects`` (in the order added: name, joints, parameters, stderr,
        heldout_rms_before_Nm, heldout_rms_after_Nm, ...), ``residual_rms_before_Nm`` /
        ``residual_rms_after_Nm`` (held-out, per joint), ``simulation_gap_before`` / ``_after``,
        ``verdict``, plus ``augmented_parameters``, ``locate``."""
        j = self.result.to_json()

        def clean(g):
            return None if g is None else {k: v for k, v in g.items() if not k.startswith("_")}

        j["simulation_gap_before"] = clean(self.simulation_gap_before)
        j["simulation_gap_after"] = clean(self.simulation_gap_after)
        j["logs"] = self.n_logs
        if self.n_logs > 1:
            j["simulation_gap_other_logs"] = [{"log": k + 2, "before": clean(b), "after": clean(a)}
                                              for k, (b, a) in enumerate(self.other_gaps)]
        j["augmented_parameters"] = {"changes": self.augmentation.changes, "notes": self.augmentation.notes}
        j["locate"] = self.locate
        j["bias_correction"] = self.bias_correction
        j["verdict"] = self.verdict()
        j["elapsed_s"] = self.elapsed_s
        return j

    def verdict(self) -> str:
        v = self.result.verdict()
        gb, ga = self.simulation_gap_before, self.simulation_gap_after
        if gb and ga and gb.get("available") and ga.get("available"):
            b = float(np.sqrt(np.mean(np.square(gb["torque_rms_gap_Nm"]))))
            a = float(np.sqrt(np.mean(np.square(ga["torque_rms_gap_Nm"]))))
            on = " the log" if self.n_logs == 1 else f" log 1 of {self.n_logs}"
            v += (f" Simulation gap (replay of the controller on the model vs{on}): commanded-torque RMS gap "
                  f"{b:.3g} -> {a:.3g} N m, RMSET model - measured {1e4 * gb['rmset_gap_cm']:+.2f} -> "
                  f"{1e4 * ga['rmset_gap_cm']:+.2f} um.")
        return v

    def write_outputs(self, out_dir, *, force: bool = False) -> list[Path]:
        """diagnosis.json (this schema), diagnosis.txt, augmented_model.yaml (engine report),
        augmented_params.yaml (a parameter file every command loads), the figures (written through
        :mod:`veloce_pin.files` as one set, :func:`veloce_pin.files.output_folder`; returns the final paths)."""
        with output_folder(out_dir, force=force, kind="diagnose") as out:
            return [out.final(x) if hasattr(out, "final") else x for x in self._write_outputs(Path(out))]

    def _write_outputs(self, out: Path) -> list[Path]:
        paths = write_outputs(self.result, out)
        write_json(out / "diagnosis.json", self.to_json())
        pp = out / "augmented_params.yaml"
        self.augmented_params.save(pp)
        paths.append(pp)
        paths.append(save_figure(locate_figure(self.result, self.log), out / LOCATE_FIGURE_NAME))
        if self.simulation_gap_before is not None and self.simulation_gap_after is not None:
            fig = gap_figure(self.log, self.simulation_gap_before, self.simulation_gap_after)
            if fig is not None:
                paths.append(save_figure(fig, out / GAP_FIGURE_NAME))
        return paths


def run_diagnosis(log, model: VeloceModel | str | os.PathLike | None = "consistent", *, simulate: bool = True,
                  include=None, heldout_fraction: float = 0.3, window_s: float = DIAGNOSIS_WINDOW_S, degree: int = 3,
                  criteria: SelectionCriteria | None = None, controller_params: VeloceParams | None = None,
                  rest_speed_rad_s: float | None = None, bias_correction: bool = True) -> VeloceDiagnosis:
    """Compare, locate, name, add, show the gap shrink on a VELOCE log.

    ``log``: one log, or a sequence of logs diagnosed together (each a segment of the engine's multi-log fit,
    e.g. the original log and the run of a separating experiment; each log's scenario payload in its own
    samples' nominal torque, :meth:`VeloceModel.for_logs`; the bias correction replays every log, the
    simulation gap is computed per log: log 1 in ``simulation_gap_before`` / ``_after``, the others in
    ``other_gaps``, JSON ``simulation_gap_other_logs``; the locate figures are of log 1).
    ``model``: a :class:`VeloceModel` or a spec for :func:`load_nominal_model`. The scenario payload
    of the log is added (:meth:`VeloceModel.for_log`). ``include``: effect names to offer (None: the
    default library; ``forearm_inertia`` only when named). ``rest_speed_rad_s`` [rad/s]: mask rest
    samples out of fit and score (module doc; default None = off). ``simulate``: replay the controller on the
    nominal and on the augmented model (:func:`simulation_gap`). ``bias_correction``:
    correct Coulomb / Stribeck parameters by simulation (:func:`simulation_bias_correction`; needs a
    replayable log, otherwise skipped and said in the JSON ``bias_correction``). Every replay shows a
    progress bar on stderr when it is a terminal (:class:`veloce_pin.progress.ProgressBar`).
    """
    t0 = time.perf_counter()
    logs = list(log) if isinstance(log, (list, tuple)) else [log]
    if not logs:
        raise ModelError("no log to diagnose")
    for k, lg in enumerate(logs):
        if lg.n_joints != 4:
            raise ModelError(f"the VELOCE model has 4 joints, the log{f' {k + 1}' if len(logs) > 1 else ''} "
                             f"has {lg.n_joints}")
    nominal = model if isinstance(model, VeloceModel) else load_nominal_model(model)
    m = nominal.for_log(logs[0]) if len(logs) == 1 else nominal.for_logs(logs)
    effects = veloce_joint_effects(m.eps_rad_s, include=include)
    fit_logs = logs[0] if len(logs) == 1 else logs
    res = diagnose(fit_logs, _Restricted(m, include), joint_effects=effects,
                   heldout_fraction=heldout_fraction, window_s=window_s, degree=degree, criteria=criteria,
                   rest_speed_rad_s=rest_speed_rad_s)
    bias = {"applied": False, "reason": "off (bias_correction=False)"}
    if bias_correction:
        replays = any(getattr(c.effect, "velocity_nonlinear", False) for c in res.selection.selected)
        with ProgressBar("replay: bias correction", force=None if replays else False) as bar:
            res, bias = simulation_bias_correction(res, m, fit_logs, controller_params, progress=bar)
    aug = augmented_params(res, m)
    gaps = []
    if simulate:
        ctrl_p = nominal.base_params if controller_params is None else controller_params
        for k, lg in enumerate(logs):
            what = "" if len(logs) == 1 else f" (log {k + 1})"
            with ProgressBar(f"replay: nominal model{what}") as bar:
                gb = simulation_gap(lg, nominal.base_params, m.convention, ctrl_p, window_s, m.forearm, progress=bar)
            if gb.get("available") and res.selection.selected:
                with ProgressBar(f"replay: augmented model{what}") as bar:
                    ga = simulation_gap(lg, aug.params, m.convention, ctrl_p, window_s, m.forearm, progress=bar)
            else:
                ga = dict(gb)
            gaps.append((gb, ga))
    gb, ga = gaps[0] if gaps else (None, None)
    out = VeloceDiagnosis(res, m, aug, gb, ga, locate(res, logs[0]), logs[0], bias_correction=bias,
                          other_gaps=gaps[1:], n_logs=len(logs))
    out.elapsed_s = time.perf_counter() - t0
    return out


class _Restricted:
    """The model with its model effects restricted to ``include`` (None: all; the opt-in ones only when named)."""

    def __init__(self, m: VeloceModel, include):
        self._m, self._inc = m, include
        self.name, self.joint_names = m.name, m.joint_names

    def nominal_torque(self, sig):
        return self._m.nominal_torque(sig)

    def model_effects(self):
        effs = self._m.model_effects()
        if self._inc is None:
            return effs
        return [e for e in effs + self._m.optional_effects() if e.name in set(self._inc)]
