"""Simulation: the plant, the controllers of eqs. (12)-(14), experiments and their metrics (15)-(16), trajectories."""
