"""veloce_pin: dynamics, identification and model-based control of the VELOCE parallel robot.

Specification: H. Saied et al., "Actuator and Friction Dynamics Formulation in Control of PKMs:
From Design to Real-Time Experiments", IROS 2018. Equation numbers in docstrings refer to it.

The names a user needs are importable from here (``from veloce_pin import gamma2, load_robot``); each is
loaded on first use, so ``import veloce_pin`` (and ``veloce-pin --help``) imports nothing heavy. The
subsystems, one folder each, data flowing one way::

    params          one source of truth: published / ASSUMED values, user files
    robot/          kinematics (IK, FK, J_m of eq. (1)), urdf, closed_chain (Pinocchio), drawing
    dynamics/       friction (THE law of eq. (10)), models (7), (9), (11), rods (Gamma^3), symbolic (CasADi),
                    regressors, base_params, codegen (C), bench
    sim/            plant, control (12)-(14), experiment (15)-(16), trajectories
    measurement/    logs (schema, readers, writers), filtering, signals (ONE Signals + named presets)
    identification/ friction (Sec. V-B), base_parameters, excitation
    diagnosis/      engine, effects, urdf_model, report, veloce/ (nominal, augment, replay, locate, workflow)
    reporting/      reproduce, audit ((7) against the full closed chain), cases
    files, exceptions   the one atomic writer and the error classes
    cli, commands/  the ``veloce-pin`` command line (thin)
"""

import importlib as _importlib
import os as _os

# All linear algebra here is on tiny matrices (4x4 to 28x28) called thousands of times per second of
# simulation; OpenBLAS worker threads only add synchronisation cost on such sizes. Takes effect if numpy
# is not imported yet; an explicit user setting wins.
_os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

__version__ = "0.1.0"

#: public name -> (module, attribute): the short list of what a user needs; everything else stays in its module.
_EXPORTS = {
    "VelocePinError": ("veloce_pin.exceptions", "VelocePinError"),
    "VeloceParams": ("veloce_pin.params", "VeloceParams"),
    "default_params": ("veloce_pin.params", "default_params"),
    "load_params": ("veloce_pin.params", "load_params"),
    "inverse_kinematics": ("veloce_pin.robot.kinematics", "inverse_kinematics"),
    "forward_kinematics": ("veloce_pin.robot.kinematics", "forward_kinematics"),
    "joint_motion": ("veloce_pin.robot.kinematics", "joint_motion"),
    "load_robot": ("veloce_pin.robot.closed_chain", "load_robot"),
    "friction_torque": ("veloce_pin.dynamics.friction", "friction_torque"),
    "gamma": ("veloce_pin.dynamics.models", "gamma"),
    "gamma1": ("veloce_pin.dynamics.models", "gamma1"),
    "gamma2": ("veloce_pin.dynamics.models", "gamma2"),
    "feedforward": ("veloce_pin.dynamics.models", "feedforward"),
    "generate_c": ("veloce_pin.dynamics.codegen", "generate"),
    "load_plant_file": ("veloce_pin.sim.plant", "load_plant_file"),
    "Plant": ("veloce_pin.sim.plant", "Plant"),
    "reference_trajectory": ("veloce_pin.sim.trajectories", "reference_trajectory"),
    "run_experiment": ("veloce_pin.sim.experiment", "run"),
    "Log": ("veloce_pin.measurement.logs", "Log"),
    "load_log": ("veloce_pin.measurement.logs", "load_any"),
    "write_log": ("veloce_pin.measurement.logs", "write_log"),
    "prepare_signals": ("veloce_pin.measurement.signals", "prepare_signals"),
    "identify_friction": ("veloce_pin.identification.friction", "identify_friction"),
    "identify_base_parameters": ("veloce_pin.identification.base_parameters", "identify"),
    "design_exciting_trajectory": ("veloce_pin.identification.excitation", "design_exciting_trajectory"),
    "diagnose": ("veloce_pin.diagnosis.engine", "diagnose"),
    "diagnose_veloce": ("veloce_pin.diagnosis.veloce", "run_diagnosis"),
    "UrdfModel": ("veloce_pin.diagnosis.urdf_model", "UrdfModel"),
    "compare_models": ("veloce_pin.reporting.audit", "compare_models"),
    "reproduce": ("veloce_pin.reporting.reproduce", "reproduce"),
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    """Load a public name on first use (PEP 562)."""
    try:
        module, attr = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'veloce_pin' has no attribute {name!r}") from None
    value = getattr(_importlib.import_module(module), attr)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))
