"""Base (identifiable) parameters of a model linear in its parameters, tau = Y theta: one class for every robot.

The columns of a regressor Y stacked over exciting samples are rank deficient (parameters that share a
column, zero columns). Choosing r independent columns ``independent`` and writing each dependent column
as a combination of them, W_d = W_b K, gives

    Y theta = Y_b beta,   beta = theta_b + K theta_d = beta_matrix theta,   Y_b = Y[..., independent],

with ``beta_matrix`` (r x n) holding the identity on the independent columns and K on the dependent ones.
Two builders fill it, each with its own column choice:

* VELOCE's Gamma^2 (:func:`veloce_pin.dynamics.regressors.base_parameters`, theta of
  :data:`~veloce_pin.dynamics.regressors.THETA`): a greedy pass in theta order, so that the first
  parameter of each non-separable group names its base parameter (``names`` = ``combinations``);
  ``non_separable``, ``unidentifiable`` and ``singular_values`` are filled;
* a URDF robot (:meth:`veloce_pin.diagnosis.urdf_model.UrdfModel.base_parameters`, Pinocchio's 10
  standard parameters per body): the pivots of a rank-revealing QR; ``beta_nominal`` (the URDF's values)
  and ``positive`` (combinations of masses / diagonal inertias with positive coefficients) are filled.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BaseParameters"]


@dataclass(frozen=True)
class BaseParameters:
    """Base parameters beta = beta_matrix @ theta of a regressor linear in theta (module doc).

    ``independent``: indices into theta of the kept columns (in theta order); ``beta_matrix`` (rank x n);
    ``combinations``: each base parameter written out (e.g. ``"I_a_1 + J_1"``); ``names``: their short
    names; ``units``: their units; ``standard_names``: the n names of theta. Optional (builder-specific,
    module doc): ``non_separable`` (groups of parameter names data cannot separate), ``unidentifiable``
    (parameters with a zero column), ``singular_values`` (of the column-scaled stacked regressor),
    ``beta_nominal`` (rank,) the nominal model's beta, ``positive`` (rank,) bool.
    """

    independent: tuple[int, ...]
    beta_matrix: np.ndarray
    combinations: tuple[str, ...]
    names: tuple[str, ...]
    units: tuple[str, ...]
    standard_names: tuple[str, ...]
    non_separable: tuple[tuple[str, ...], ...] = ()
    unidentifiable: tuple[str, ...] = ()
    singular_values: np.ndarray | None = None
    beta_nominal: np.ndarray | None = None
    positive: np.ndarray | None = None

    @property
    def rank(self) -> int:
        """Number of base parameters."""
        return len(self.independent)

    n_base = rank

    @property
    def indep(self) -> np.ndarray:
        """``independent`` as an index array."""
        return np.asarray(self.independent, dtype=int)

    @property
    def dependent(self) -> np.ndarray:
        """Indices into theta of the other columns (increasing)."""
        return np.setdiff1d(np.arange(self.beta_matrix.shape[1]), self.indep)

    @property
    def K(self) -> np.ndarray:
        """(rank, n - rank): beta = theta[independent] + K @ theta[dependent]."""
        return self.beta_matrix[:, self.dependent]

    @property
    def expressions(self) -> tuple[str, ...]:
        """The base parameters written out (= ``combinations``)."""
        return self.combinations

    def beta(self, theta: np.ndarray) -> np.ndarray:
        """Base-parameter values beta = beta_matrix theta."""
        return self.beta_matrix @ np.asarray(theta, dtype=float)

    from_standard = beta

    def base_regressor(self, Y: np.ndarray) -> np.ndarray:
        """Y_b = Y[..., independent]: tau = Y_b beta for any theta."""
        return np.asarray(Y)[..., list(self.independent)]
