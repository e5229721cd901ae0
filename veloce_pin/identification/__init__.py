"""Identification: friction as in Sec. V-B of the paper, the base parameters of the full model, exciting trajectories."""
