"""Identification: friction as in Sec. V-B, the base parameters of the full model, exciting trajectories."""
