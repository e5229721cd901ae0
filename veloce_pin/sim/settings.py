"""Names of the simulation engines, in a module that imports nothing.

The single source of these names: :mod:`veloce_pin.sim.reduced` (:func:`~veloce_pin.sim.reduced.make_plant`),
:func:`veloce_pin.sim.experiment.run` and ``veloce-pin simulate --engine``, whose ``choices`` need them
without importing NumPy or Pinocchio.
"""

from __future__ import annotations

__all__ = ["ENGINES", "DEFAULT_ENGINE", "REPLAY_ENGINE"]

#: The simulation engines: ``"reduced"`` (:class:`veloce_pin.sim.reduced.ReducedPlant`, the 4-DOF exact
#: dynamics in the platform coordinates, compiled) and ``"closed-chain"`` (:class:`veloce_pin.sim.plant.Plant`,
#: the URDF tree with its loop closures through Pinocchio, the reference).
ENGINES: tuple[str, ...] = ("reduced", "closed-chain")

#: Engine of :func:`veloce_pin.sim.experiment.run`, ``veloce-pin simulate`` and ``reproduce``
#: when none is named: ``"reduced"``. Why: both engines integrate the SAME equations of motion (the
#: closed chain's constrained dynamics has exactly 4 degrees of freedom; the reduced model's accelerations equal
#: the closed chain's to rounding for any state and torque, tests/test_reduced.py) with the same RK4 step
#: length, command path and sensors (:class:`veloce_pin.sim.plant.DriveInterface`). Two runs then differ only
#: by rounding and by RK4's truncation error in two coordinate systems (platform coordinates, or the tree's
#: with the closure projection); the encoder quantisation turns that into an occasional count flip, and the
#: engines' RMSET / RMSER differ by about as much as a change of the RK4 sub-step count (or of the torque
#: noise seed) changes either engine's: a spread no simulation of a quantised loop can resolve. The reduced
#: engine has no closure drift to project away and costs one compiled call per control period, against four
#: constrained forward dynamics of the 28-coordinate tree per RK4 sub-step plus a closure projection, so it is
#: the faster by far. The closed chain stays the reference: the tests of the plant itself and of the URDF
#: model use it, and so does ``--engine closed-chain``.
DEFAULT_ENGINE: str = "reduced"

#: Engine of the diagnosis' replays of a log on a model (:func:`veloce_pin.diagnosis.veloce.replay.replay`: the
#: simulation gap and the simulation bias correction) when none is named: ``"closed-chain"``. Why: what a replay
#: is compared with is the statistics of one quantised, chattering run (the refit of a replayed log, the
#: held-out residual of a diagnosed log), and which count flips a run has depends on the engine's rounding; the
#: diagnosis' acceptance thresholds were set on closed-chain runs, some of them with little margin, so the
#: replays keep that engine. And a non-physical model (e.g. a huge Stribeck excess) makes the closed chain's
#: integration fail, which the replay reports, while the reduced engine integrates it without failing.
#: ``engine="reduced"`` is available for a faster replay.
REPLAY_ENGINE: str = "closed-chain"
