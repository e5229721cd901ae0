"""The discriminating experiment: a trajectory on which two candidate effects a log could not tell apart
(:mod:`veloce_pin.diagnosis.ambiguity`) have clearly different torque signatures.

Criterion (distinguishability of a pair). For an effect E on joints J, let A_E be its regressor stacked over
the samples and the four joints (rows (sample, joint), one column per parameter and joint: a per-joint effect
has its columns on its joint's rows only), built by the diagnosis' own effect library
(:func:`veloce_pin.diagnosis.veloce.nominal.veloce_joint_effects` and
:meth:`~veloce_pin.diagnosis.veloce.nominal.VeloceModel.model_effects`) from the joint motion of the
trajectory (q, q', q'' of :func:`veloce_pin.robot.kinematics.joint_motion`). With O the columns of the OTHER
effects already accepted (the nominal model has no refitted parameters on VELOCE: it is subtracted, not
projected), P = I - Q_O Q_O^T, the criterion is the set of principal angles theta_k between span(P A_a)
and span(P A_b): cos theta_k are the singular values of Q_a^T Q_b (Q orthonormal bases, columns scaled to
unit norm first, unweighted joints). Reported: theta_min [deg], the SMALLEST principal angle (0 = the log
cannot separate them whatever the noise, 90 = orthogonal signatures); minimised: sum_k cos^2 theta_k (a
smooth bound of cos^2 theta_min), summed over the pairs when several ambiguities are separated at once.

The trajectory is the Fourier series of :mod:`veloce_pin.identification.excitation` with ALL its constraints
(reach margin, cond(J_m), speed, torque, box), optimised by the same solver with this criterion as its
``objective`` argument. As short as it can be: the durations of :data:`DURATIONS_S` are tried in increasing
order and the first whose theta_min reaches ``target_angle_deg`` (every pair) is kept; if none does, the best.

The torque-gain column (the nominal torque) is taken here from Gamma^2 of eq. (11) with point-mass forearms
(assumption 2): the uniform-rod term of the diagnosis' nominal needs the full closed-chain dynamics per
sample, too slow inside an optimiser, and changes that column by a few per cent only.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from veloce_pin.exceptions import ArgumentError, ConvergenceError, UnreachablePoseError
from veloce_pin.identification.excitation import ExcitationResult, design_exciting_trajectory
from veloce_pin.measurement.signals import Signals
from veloce_pin.params import VeloceParams, default_params
from veloce_pin.robot import kinematics as K

__all__ = ["DURATIONS_S", "TARGET_ANGLE_DEG", "SEPARATION_BOX", "N_GRID", "SeparationPair", "SeparationResult",
           "effect_names", "effect_regressor", "principal_angles_deg", "distinguishability",
           "design_separating_trajectory"]

#: Durations T [s] tried, shortest first (ASSUMED ladder: one to four periods of the slowest motion the
#: 1.5 Hz harmonic limit allows; the exciting trajectory of the full identification lasts 6 s).
DURATIONS_S = (2.0, 4.0, 6.0)
#: Smallest principal angle [deg] at which a duration is accepted (ASSUMED 20 deg: sin 20 deg = 0.34, the
#: two explanations then differ by a third of the effect's torque, far above the filtered torque noise).
TARGET_ANGLE_DEG = 20.0
#: Box |X - home| [m, m, m, rad] of the separating trajectory (ASSUMED, larger than the identification's
#: :data:`~veloce_pin.identification.excitation.DEFAULT_BOX`: configuration-dependent columns such as g cos(q)
#: separate from constant ones only over a wide joint range; reach, cond(J_m), speed and torque stay bounded by
#: the designer's constraints).
SEPARATION_BOX = (0.2, 0.2, 0.15, 1.0)
#: Samples of the optimisation grid (the criterion is a smooth function of time: fewer than the identification's 150).
N_GRID = 60


@dataclass(frozen=True)
class SeparationPair:
    """Effects ``a`` and ``b`` to separate on ``joints`` (1-based)."""

    a: str
    b: str
    joints: tuple[int, ...]


def _library(p: VeloceParams):
    from veloce_pin.diagnosis.veloce.nominal import VeloceModel, veloce_joint_effects

    model = VeloceModel(p, forearm="point-mass")
    effects = list(model.model_effects()) + veloce_joint_effects(model.eps_rad_s)
    return model, effects


def effect_names(p: VeloceParams | None = None) -> list[str]:
    """The effect names :func:`effect_regressor` knows (the VELOCE diagnosis library)."""
    _, effects = _library(default_params() if p is None else p)
    return sorted({e.name for e in effects})


def _signals(p: VeloceParams, model, t_s, X, Xd, Xdd, nominal: bool = True) -> Signals:
    q, qd, qdd, _, _ = K.joint_motion(p, X, Xd, Xdd)
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd)) and np.all(np.isfinite(qdd))):
        raise UnreachablePoseError("separation: the trajectory leaves the workspace")
    sig = Signals(np.asarray(t_s, dtype=float), q, qd, qdd, np.zeros_like(q), method="trajectory (exact motion)")
    return sig.with_nominal(model._evaluate(sig)[0]) if nominal else sig


def effect_regressor(effects, sig: Signals, name: str, joints: Sequence[int]) -> np.ndarray:
    """(N n, k) regressor A_E of effect ``name`` on ``joints`` (1-based), rows (sample, joint) (module doc).

    A per-joint variant is used when the library has one (the first grid value for gridded effects: Stribeck
    velocity, ripple period), its columns on each joint of ``joints``; otherwise the block effect."""
    N, n = sig.q_rad.shape
    per = [e for e in effects if e.name == name and e.per_joint]
    blk = [e for e in effects if e.name == name and not e.per_joint]
    if not per and not blk:
        raise ArgumentError(f"unknown effect {name!r}; known: {', '.join(sorted({e.name for e in effects}))}")
    if per:
        e = per[0]
        cols = []
        for j in joints:
            if not 1 <= j <= n:
                raise ArgumentError(f"joint {j} out of range 1..{n}")
            C = np.asarray(e.columns(sig, j - 1), dtype=float).reshape(N, -1)
            Z = np.zeros((N, n, C.shape[1]))
            Z[:, j - 1, :] = C
            cols.append(Z.reshape(N * n, -1))
        return np.hstack(cols)
    B = np.asarray(blk[0].block(sig), dtype=float)
    return B.reshape(N * n, -1)


def _orth(A: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    nrm = np.linalg.norm(A, axis=0)
    A = A[:, nrm > 0] / nrm[nrm > 0]
    if A.shape[1] == 0:
        return A
    U, s, _ = np.linalg.svd(A, full_matrices=False)
    return U[:, s > tol * max(s.max(), 1e-300)]


def principal_angles_deg(A: np.ndarray, B: np.ndarray, O: np.ndarray | None = None) -> np.ndarray:
    """Principal angles [deg] between span(P A) and span(P B), P the projector orthogonal to span(O)
    (ascending; empty if a span vanishes)."""
    if O is not None and O.size:
        Qo = _orth(O)
        A = A - Qo @ (Qo.T @ A)
        B = B - Qo @ (Qo.T @ B)
    Qa, Qb = _orth(A), _orth(B)
    if Qa.shape[1] == 0 or Qb.shape[1] == 0:
        return np.zeros(0)
    s = np.clip(np.linalg.svd(Qa.T @ Qb, compute_uv=False), 0.0, 1.0)
    return np.sort(np.degrees(np.arccos(s)))


def distinguishability(p: VeloceParams, t_s, X, Xd, Xdd, pairs: Sequence[SeparationPair],
                       others: Sequence[tuple[str, Sequence[int]]] = (), _lib=None) -> list[dict]:
    """Per pair: ``theta_min_deg`` (the criterion), all ``angles_deg``, ``sum_cos2`` on the motion
    (X, X', X'') (N, 4) at ``t_s`` (module doc); ``others``: (name, joints) of the other accepted effects."""
    model, effects = _library(p) if _lib is None else _lib
    names = {pr.a for pr in pairs} | {pr.b for pr in pairs} | {nm for nm, _ in others}
    sig = _signals(p, model, t_s, X, Xd, Xdd, nominal="torque_gain" in names)
    O = [effect_regressor(effects, sig, nm, jj) for nm, jj in others]
    Om = np.hstack(O) if O else None
    out = []
    for pr in pairs:
        ang = principal_angles_deg(effect_regressor(effects, sig, pr.a, pr.joints),
                                   effect_regressor(effects, sig, pr.b, pr.joints), Om)
        out.append({"a": pr.a, "b": pr.b, "joints": list(pr.joints),
                    "theta_min_deg": float(ang[0]) if ang.size else 0.0,
                    "angles_deg": [float(x) for x in ang],
                    "sum_cos2": float(np.sum(np.cos(np.radians(ang)) ** 2)) if ang.size else float("inf")})
    return out


@dataclass
class SeparationResult:
    """Outcome of :func:`design_separating_trajectory` (units in the names)."""

    excitation: ExcitationResult
    pairs: list[SeparationPair]
    others: list[tuple[str, tuple[int, ...]]]
    after: list[dict]  # distinguishability on the designed trajectory (fine grid, every 10 ms)
    before: dict  # name of a reference motion -> its distinguishability (e.g. the paper's scenario paths)
    tried: list[dict] = field(default_factory=list)  # per duration tried: duration_s, theta_min_deg per pair
    target_angle_deg: float = TARGET_ANGLE_DEG
    runtime_s: float = 0.0

    @property
    def trajectory(self):
        return self.excitation.trajectory

    def to_dict(self) -> dict:
        ex = self.excitation.to_dict()
        keep = ("max_joint_speed_rad_s", "max_joint_speed_rpm", "max_torque_Nm", "max_jm_condition_number",
                "min_reach_margin", "duration_s", "n_harmonics", "condition_number")
        return {"pairs": [{"a": p.a, "b": p.b, "joints": list(p.joints)} for p in self.pairs],
                "others": [{"name": n, "joints": list(j)} for n, j in self.others],
                "criterion": "smallest principal angle [deg] between the two effects' stacked regressor column spaces "
                             "after projecting out the other accepted effects (0 = indistinguishable, 90 = "
                             "orthogonal); minimised: sum of squared cosines of the principal angles",
                "after": self.after, "before": self.before, "tried": self.tried,
                "target_angle_deg": self.target_angle_deg, "runtime_s": self.runtime_s,
                "trajectory": {k: ex[k] for k in keep}, "solver": ex["solver"]}


def design_separating_trajectory(pairs: Sequence[SeparationPair], p: VeloceParams | None = None,
                                 others: Sequence[tuple[str, Sequence[int]]] = (), *,
                                 durations_s: Sequence[float] = DURATIONS_S,
                                 target_angle_deg: float = TARGET_ANGLE_DEG, seed: int = 0, max_iter: int = 60,
                                 box=SEPARATION_BOX, n_grid: int = N_GRID, reference_scenarios: Sequence[int] = (1, 2),
                                 **excitation_kw) -> SeparationResult:
    """Design the shortest trajectory within the robot's limits separating every pair (module doc).

    ``pairs``: the effects to separate; ``others``: (name, joints 1-based) of the other accepted effects (projected
    out); ``box`` [m, m, m, rad] and ``n_grid``: :data:`SEPARATION_BOX`, :data:`N_GRID`; ``excitation_kw``: passed
    to :func:`veloce_pin.identification.excitation.design_exciting_trajectory` (reach_margin, cond_max,
    torque_fraction, max_frequency_hz). ``reference_scenarios``: the paper's
    paths on which the criterion is also reported ("before")."""
    from veloce_pin.sim.trajectories import reference_trajectory, scenario_params

    t0 = time.perf_counter()
    p = default_params() if p is None else p
    pairs = [pr if isinstance(pr, SeparationPair) else SeparationPair(pr[0], pr[1], tuple(pr[2])) for pr in pairs]
    if not pairs:
        raise ArgumentError("design_separating_trajectory: no pair of effects to separate")
    others = [(str(n), tuple(int(j) for j in jj)) for n, jj in others]
    lib = _library(p)
    known = {e.name for e in lib[1]}
    for pr in pairs:
        for nm in (pr.a, pr.b):
            if nm not in known:
                raise ArgumentError(f"unknown effect {nm!r}; known: {', '.join(sorted(known))}")
        if pr.a == pr.b:
            raise ArgumentError(f"--separate needs two different effects, got {pr.a!r} twice")
        if not pr.joints or any(not 1 <= j <= 4 for j in pr.joints):
            raise ArgumentError(f"joints of {pr.a} / {pr.b} must be in 1..4 (at least one), got {list(pr.joints)}")
    for nm, jj in others:
        if nm not in known or any(not 1 <= j <= 4 for j in jj):
            raise ArgumentError(f"other accepted effect {nm!r} on joints {list(jj)}: unknown name or joint not in 1..4")

    def criterion(t_grid):
        def f(X, Xd, Xdd):
            try:
                d = distinguishability(p, t_grid, X, Xd, Xdd, pairs, others, _lib=lib)
            except (UnreachablePoseError, np.linalg.LinAlgError, FloatingPointError):
                return math.nan
            return float(sum(x["sum_cos2"] for x in d))
        return f

    tried, best = [], None
    for T in sorted(float(x) for x in durations_s):
        t_grid = np.linspace(0.0, T, n_grid + 2)[1:-1]
        try:
            ex = design_exciting_trajectory(p, T, n_grid=n_grid, seed=seed, max_iter=max_iter, box=box,
                                            objective=criterion(t_grid),
                                            objective_name="min sum of squared cosines of the principal angles "
                                                           "between the candidates' torque signatures",
                                            **excitation_kw)
        except ConvergenceError as exc:
            tried.append({"duration_s": T, "error": str(exc)})
            continue
        tr = ex.trajectory
        sl = slice(0, None, 10)
        after = distinguishability(p, tr.t_s[sl], tr.X[sl], tr.Xd[sl], tr.Xdd[sl], pairs, others, _lib=lib)
        tmin = min(x["theta_min_deg"] for x in after)
        tried.append({"duration_s": T, "theta_min_deg": [x["theta_min_deg"] for x in after]})
        if best is None or tmin > best[0]:
            best = (tmin, ex, after)
        if tmin >= target_angle_deg:
            best = (tmin, ex, after)
            break
    if best is None:
        raise ConvergenceError("separation: no feasible trajectory for any duration tried "
                               f"({', '.join(str(t['duration_s']) for t in tried)} s)")
    before = {}
    for sc in reference_scenarios:
        ps = scenario_params(p, sc)
        ref = reference_trajectory(ps, sc)
        sl = slice(0, None, 10)
        before[f"scenario {sc}"] = distinguishability(ps, ref.t_s[sl], ref.X[sl], ref.Xd[sl], ref.Xdd[sl], pairs,
                                                      others)
    return SeparationResult(best[1], pairs, others, best[2], before, tried, float(target_angle_deg),
                            time.perf_counter() - t0)
