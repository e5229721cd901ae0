import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as veloce_pin/__init__.py: tiny matrices only

import numpy as np
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def params():
    from veloce_pin.params import default_params
    return default_params()


def random_states(p, n, seed=0, box_m=0.1, alpha_rad=0.5, speed=1.0, acc=10.0, cond_max=50.0):
    """Random reachable Cartesian states (X, Xd, Xdd), each (n, 4), around the home pose (tool rates 5x)."""
    from veloce_pin.robot.kinematics import random_reachable_states
    return random_reachable_states(p, n, seed, box_m=box_m, alpha_rad=alpha_rad, speed_m_s=speed,
                                   alpha_rate_rad_s=5 * speed, acc_m_s2=acc, alpha_acc_rad_s2=5 * acc,
                                   cond_max=cond_max)


def rel_err(a, b):
    """max over samples of |a - b|_inf / |b|_inf (a, b of shape (N, ...))."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    ax = tuple(range(1, a.ndim))
    return float(np.max(np.max(np.abs(a - b), axis=ax) / np.max(np.abs(b), axis=ax)))
