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
    """Random reachable Cartesian states (X, Xd, Xdd), each (n, 4), around the home pose."""
    from veloce_pin import kinematics as K
    rng = np.random.default_rng(seed)
    X0 = K.home_pose(p)
    out = []
    while len(out) < n:
        X = X0 + rng.uniform(-1, 1, 4) * [box_m, box_m, box_m, alpha_rad]
        try:
            if K.condition_number(p, X) > cond_max:
                continue
        except Exception:
            continue
        out.append(X)
    X = np.array(out)
    Xd = rng.normal(size=(n, 4)) * [speed, speed, speed, 5 * speed]
    Xdd = rng.normal(size=(n, 4)) * [acc, acc, acc, 5 * acc]
    return X, Xd, Xdd
