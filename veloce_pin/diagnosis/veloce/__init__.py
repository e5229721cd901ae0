"""VELOCE model-discrepancy diagnosis: the nominal model of eq. (11) and its effect library
(:mod:`.nominal`), the augmented parameter file (:mod:`.augment`), the replay of a log on a model with the
simulation gap and the simulation bias correction (:mod:`.replay`), where the residual lives and the
figures (:mod:`.locate`), and the whole workflow (:mod:`.workflow`, :func:`run_diagnosis`).

The trajectories the diagnosis uses (:func:`veloce_pin.sim.trajectories.exciting_trajectory`,
:func:`veloce_pin.sim.trajectories.low_speed_trajectory`) live with the other references, the case of
``veloce-pin reproduce`` in :mod:`veloce_pin.reporting.cases`.
"""

from veloce_pin.diagnosis.veloce.augment import Augmentation, augmented_params
from veloce_pin.diagnosis.veloce.locate import gap_figure, locate, locate_figure, segment_boundaries
from veloce_pin.diagnosis.veloce.nominal import (
                                                 COULOMB_EPS_RAD_S,
                                                 OPTIONAL_EFFECTS,
                                                 RIPPLE_PERIOD_GRID_RAD,
                                                 VeloceModel,
                                                 load_nominal_model,
                                                 veloce_joint_effects,
)
from veloce_pin.diagnosis.veloce.replay import (
                                                 first_moment_torque,
                                                 model_plant_config,
                                                 replay,
                                                 simulation_bias_correction,
                                                 simulation_gap,
)
from veloce_pin.diagnosis.veloce.workflow import VeloceDiagnosis, run_diagnosis

__all__ = ["COULOMB_EPS_RAD_S", "OPTIONAL_EFFECTS", "RIPPLE_PERIOD_GRID_RAD", "VeloceModel", "load_nominal_model",
           "veloce_joint_effects", "Augmentation", "augmented_params", "first_moment_torque", "model_plant_config",
           "replay", "simulation_gap", "simulation_bias_correction", "segment_boundaries", "locate", "locate_figure",
           "gap_figure", "VeloceDiagnosis", "run_diagnosis"]
