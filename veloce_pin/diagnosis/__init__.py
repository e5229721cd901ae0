"""Model-discrepancy diagnosis: which physical effects does a nominal model miss in a log?

Plug-in API (generic, no VELOCE dependency):

* a nominal model: any object with ``name``, ``joint_names``, ``nominal_torque(sig) -> (N, n)``
  [N m] and ``model_effects() -> list[Effect]`` (e.g. :class:`urdf_model.UrdfModel`);
* candidate effects: :mod:`effects` (``Effect``, ``ColumnEffect``, ``BlockEffect``, the library);
* signals: :class:`veloce_pin.measurement.signals.Signals` (re-exported here and by :mod:`effects`);
* the workflow :func:`engine.diagnose` and the forward selection :func:`selection.select_effects`;
* output: :mod:`report` (text, YAML, figures) and ``DiagnosisResult.to_json()``;
* a written model on new logs, without refitting, and the motion it was fitted on: :func:`apply.apply_model`;
* two repeats of one motion compared without a model: :func:`repeats.compare_repeats`.
"""

from veloce_pin.diagnosis.effects import BlockEffect, ColumnEffect, Effect, Signals, default_joint_effects
from veloce_pin.diagnosis.engine import DiagnosisResult, diagnose, prepare_signals, refit, split_heldout
from veloce_pin.diagnosis.selection import SelectionCriteria, select_effects

__all__ = ["Effect", "ColumnEffect", "BlockEffect", "Signals", "default_joint_effects", "DiagnosisResult",
           "SelectionCriteria", "diagnose", "prepare_signals", "refit", "select_effects", "split_heldout"]
