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

Criterion (presence of a named effect on another joint: "none" vs effect E on joint k, a group of kind
``"undetermined"`` of :mod:`veloce_pin.diagnosis.ambiguity`, item 3). The log names E with parameters theta on
another joint and cannot tell whether k has it too. With a_k E's columns on joint k's rows and P as above
(the other accepted effects projected out, over the fit part), the criterion is the energy of the named size's
torque signature left after the projection,

    E = integral over the fit part of |P a_k theta|^2 dt   [N^2 m^2 s]

(the fit part: the first 1 - ``heldout_fraction`` of the duration, the diagnosis' split). On a log with the
same noise and sampling, the F statistic of the named size on joint k (the selection's own F-test, a true size
theta: its noncentrality / k_p) is proportional to E; the log's group gives F_named and E_named
(:class:`PresenceTest`), so the original log plus a run of the designed trajectory is predicted to reach

    F_joint = F_named (1 + E / E_named),

which decides the joint (absence rejected if the effect is there, the named size rejected if it is not) with
margin when F_joint >= F_target = (sqrt(F_crit) + :data:`DETECTION_Z`)^2: the estimate then lies DETECTION_Z
standard errors inside the rejection region. A duration is accepted when F_joint >= F_target (every test);
minimised: sum over the tests of E_required / E (1 at the target), added to the pairs' sum of cos^2.
"before": E and F_joint = F_named E_path / E_named on the paper's paths (the same formula applied to the
path alone: on the log's own path it reproduces F_named up to the filter's effect on the columns).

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
from veloce_pin.identification.settings import SEPARATION_MAX_ITER
from veloce_pin.measurement.signals import Signals
from veloce_pin.params import VeloceParams, default_params
from veloce_pin.robot import kinematics as K

__all__ = ["DURATIONS_S", "TARGET_ANGLE_DEG", "SEPARATION_BOX", "N_GRID", "DETECTION_Z", "HELDOUT_FRACTION",
           "SeparationPair", "PresenceTest", "SeparationResult", "effect_names", "effect_regressor",
           "principal_angles_deg", "distinguishability", "detectability", "design_separating_trajectory"]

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
#: Standard errors by which the predicted F statistic of a presence test must clear F_crit, on the sqrt(F) scale
#: (ASSUMED 3: one-sided probability 0.9987 that the estimate lands on the decided side; module doc).
DETECTION_Z = 3.0
#: Held-out fraction of the diagnosis split the presence energy is integrated without (the diagnosis' default 0.3;
#: ``veloce-pin diagnose --heldout-fraction``).
HELDOUT_FRACTION = 0.3


@dataclass(frozen=True)
class PresenceTest:
    """Whether ``effect`` of the named size ``theta`` acts on ``joint`` (1-based) too: an undetermined group.

    ``f_named`` [-] and ``energy_named_Nm2s`` [N^2 m^2 s]: the F statistic of the named size on the log and the
    energy of its projected torque over the log's fit part (the group's ``test``, module doc); ``f_crit`` [-]: the
    selection's critical value."""

    effect: str
    joint: int
    theta: tuple[float, ...]
    f_named: float
    energy_named_Nm2s: float
    f_crit: float

    @property
    def f_target(self) -> float:
        """F_target = (sqrt(F_crit) + DETECTION_Z)^2 [-] (module doc)."""
        return float((math.sqrt(self.f_crit) + DETECTION_Z) ** 2)

    @property
    def energy_required_Nm2s(self) -> float:
        """E a new log must add for F_joint = F_target [N^2 m^2 s] (0 if the log already decides it)."""
        return float(max(self.f_target / max(self.f_named, 1e-300) - 1.0, 0.0) * self.energy_named_Nm2s)

    def predicted_f(self, energy_Nm2s: float, with_log: bool = True) -> float:
        """F of the named size predicted on the log plus a run adding ``energy_Nm2s`` (``with_log``), or on that
        run alone."""
        return float(self.f_named * (float(with_log) + energy_Nm2s / max(self.energy_named_Nm2s, 1e-300)))

    @classmethod
    def from_group(cls, g: dict) -> "PresenceTest":
        """From an ``"undetermined"`` group of a diagnosis JSON (``ambiguities``)."""
        if g.get("kind") != "undetermined":
            raise ArgumentError(f"PresenceTest.from_group: a group of kind 'undetermined' is needed, got "
                                f"{g.get('kind', 'rivals')!r}")
        t = g["test"]
        return cls(g["candidates"][1], int(g["joints"][0]), tuple(float(v) for v in t["reference_parameters"].values()),
                   float(t["F_named"]), float(t["energy_named_Nm2s"]), float(t["F_crit"]))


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


def detectability(p: VeloceParams, t_s, X, Xd, Xdd, tests: Sequence[PresenceTest],
                  others: Sequence[tuple[str, Sequence[int]]] = (), heldout_fraction: float = HELDOUT_FRACTION,
                  _lib=None) -> list[dict]:
    """Per presence test: ``energy_Nm2s`` E (the criterion), ``f_predicted`` F_joint (with the log),
    ``f_alone`` (this motion alone), ``f_target`` on the motion (X, X', X'') (N, 4) at ``t_s`` (module doc);
    ``others``: (name, joints) of the other accepted effects, projected out over the fit part."""
    model, effects = _library(p) if _lib is None else _lib
    t_s = np.asarray(t_s, dtype=float)
    fit = t_s <= t_s[0] + (1.0 - float(heldout_fraction)) * (t_s[-1] - t_s[0])
    names = {pr.effect for pr in tests} | {nm for nm, _ in others}
    sig = _signals(p, model, t_s[fit], X[fit], Xd[fit], Xdd[fit], nominal="torque_gain" in names)
    dt = (t_s[-1] - t_s[0]) / max(t_s.size - 1, 1)
    O = [effect_regressor(effects, sig, nm, jj) for nm, jj in others]
    Qo = _orth(np.hstack(O)) if O else None
    out = []
    for pr in tests:
        y = effect_regressor(effects, sig, pr.effect, (pr.joint,)) @ np.asarray(pr.theta, dtype=float)
        if Qo is not None and Qo.size:
            y = y - Qo @ (Qo.T @ y)
        e = float(y @ y) * dt
        out.append({"effect": pr.effect, "joint": pr.joint, "energy_Nm2s": e,
                    "energy_required_Nm2s": pr.energy_required_Nm2s, "f_predicted": pr.predicted_f(e),
                    "f_alone": pr.predicted_f(e, with_log=False), "f_named": pr.f_named, "f_target": pr.f_target,
                    "f_crit": pr.f_crit})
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
    presence: list[PresenceTest] = field(default_factory=list)
    presence_after: list[dict] = field(default_factory=list)  # detectability on the designed trajectory
    presence_before: dict = field(default_factory=dict)  # reference motion -> detectability (the paper's paths)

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
                "presence": [{"effect": t.effect, "joint": t.joint, "theta": list(t.theta), "f_named": t.f_named,
                              "energy_named_Nm2s": t.energy_named_Nm2s, "f_crit": t.f_crit, "f_target": t.f_target}
                             for t in self.presence],
                "presence_criterion": "energy [N^2 m^2 s] over the fit part of the named size's torque on the joint "
                                      "after projecting out the other accepted effects; F_joint = F_named (1 + E / "
                                      "E_named) predicted for the log plus a run of the trajectory, decided when >= "
                                      "F_target = (sqrt(F_crit) + DETECTION_Z)^2",
                "presence_after": self.presence_after, "presence_before": self.presence_before,
                "after": self.after, "before": self.before, "tried": self.tried,
                "target_angle_deg": self.target_angle_deg, "runtime_s": self.runtime_s,
                "trajectory": {k: ex[k] for k in keep}, "solver": ex["solver"]}


def design_separating_trajectory(pairs: Sequence[SeparationPair], p: VeloceParams | None = None,
                                 others: Sequence[tuple[str, Sequence[int]]] = (), *,
                                 presence: Sequence[PresenceTest] = (), heldout_fraction: float = HELDOUT_FRACTION,
                                 durations_s: Sequence[float] = DURATIONS_S,
                                 target_angle_deg: float = TARGET_ANGLE_DEG, seed: int = 0,
                                 max_iter: int = SEPARATION_MAX_ITER,
                                 box=SEPARATION_BOX, n_grid: int = N_GRID, reference_scenarios: Sequence[int] = (1, 2),
                                 **excitation_kw) -> SeparationResult:
    """Design the shortest trajectory within the robot's limits separating every pair and deciding every presence
    test (module doc).

    ``pairs``: the effects to separate; ``presence``: the undetermined joints to decide (:class:`PresenceTest`);
    ``others``: (name, joints 1-based) of the other accepted effects (projected out); ``heldout_fraction``: the
    diagnosis' split (the presence energy is over the fit part); ``box`` [m, m, m, rad] and ``n_grid``:
    :data:`SEPARATION_BOX`, :data:`N_GRID`; ``excitation_kw``: passed
    to :func:`veloce_pin.identification.excitation.design_exciting_trajectory` (reach_margin, cond_max,
    torque_fraction, max_frequency_hz). ``reference_scenarios``: the paper's
    paths on which the criteria are also reported ("before")."""
    from veloce_pin.sim.trajectories import reference_trajectory, scenario_params

    t0 = time.perf_counter()
    p = default_params() if p is None else p
    pairs = [pr if isinstance(pr, SeparationPair) else SeparationPair(pr[0], pr[1], tuple(pr[2])) for pr in pairs]
    presence = list(presence)
    if not pairs and not presence:
        raise ArgumentError("design_separating_trajectory: no pair of effects to separate and no joint to decide")
    if not 0.0 < float(heldout_fraction) < 1.0:
        raise ArgumentError(f"heldout_fraction must be in (0, 1), got {heldout_fraction}")
    others = [(str(n), tuple(int(j) for j in jj)) for n, jj in others]
    lib = _library(p)
    known = {e.name for e in lib[1]}
    for pr in pairs:
        for nm in (pr.a, pr.b):
            if nm not in known:
                raise ArgumentError(f"unknown effect {nm!r}; known: {', '.join(sorted(known))}")
        if pr.a == pr.b:
            raise ArgumentError(f"--separate needs two different effects, got {pr.a!r} twice")
        if not pr.joints or any(not 1 <= j <= 4 for j in pr.joints) or len(set(pr.joints)) != len(pr.joints):
            raise ArgumentError(f"joints of {pr.a} / {pr.b} must be distinct joints in 1..4 (at least one), got "
                                f"{list(pr.joints)}")
    for pt in presence:
        if pt.effect not in known or not 1 <= pt.joint <= 4:
            raise ArgumentError(f"presence test {pt.effect!r} on joint {pt.joint}: unknown name or joint not in 1..4")
        if not (pt.f_named > 0 and pt.energy_named_Nm2s > 0 and pt.f_crit > 0):
            raise ArgumentError(f"presence test {pt.effect} on joint {pt.joint}: F_named, E_named and F_crit must be "
                                f"> 0, got {pt.f_named}, {pt.energy_named_Nm2s}, {pt.f_crit}")
    for nm, jj in others:
        if nm not in known or any(not 1 <= j <= 4 for j in jj):
            raise ArgumentError(f"other accepted effect {nm!r} on joint {list(jj)}: unknown name or joint not in 1..4")
        for pr in pairs:  # projected out, it would leave nothing of itself to separate
            if nm in (pr.a, pr.b) and set(jj) & set(pr.joints):
                raise ArgumentError(f"other accepted effect {nm!r} on joint(s) {sorted(set(jj) & set(pr.joints))} is "
                                    f"one of the effects to separate ({pr.a} vs {pr.b}) there")
    if not durations_s or any(not (np.isfinite(T) and T > 0) for T in durations_s):
        raise ArgumentError(f"durations_s must be positive durations [s], got {list(durations_s)}")
    need = [pt.energy_required_Nm2s for pt in presence]

    def criterion(t_grid):
        def f(X, Xd, Xdd):
            try:
                v = 0.0
                if pairs:
                    d = distinguishability(p, t_grid, X, Xd, Xdd, pairs, others, _lib=lib)
                    v += float(sum(x["sum_cos2"] for x in d))
                if presence:
                    e = detectability(p, t_grid, X, Xd, Xdd, presence, others, heldout_fraction, _lib=lib)
                    v += float(sum(n / max(x["energy_Nm2s"], 1e-300) for n, x in zip(need, e) if n > 0))
            except (UnreachablePoseError, np.linalg.LinAlgError, FloatingPointError):
                return math.nan
            return v
        return f

    name = " + ".join(x for x, on in (("sum of squared cosines of the principal angles between the candidates' "
                                       "torque signatures", pairs),
                                      ("sum of required / achieved energy of the named sizes' torque on the "
                                       "undetermined joints", presence)) if on)

    def evaluate(pp, t, X, Xd, Xdd, lib_=None):
        a = distinguishability(pp, t, X, Xd, Xdd, pairs, others, _lib=lib_) if pairs else []
        b = detectability(pp, t, X, Xd, Xdd, presence, others, heldout_fraction, _lib=lib_) if presence else []
        return a, b

    def margin(a, b):
        """min over the criteria of achieved / target (>= 1: every pair separated, every joint decided)."""
        r = [x["theta_min_deg"] / target_angle_deg for x in a]
        r += [x["f_predicted"] / x["f_target"] for x in b]
        return min(r)

    tried, best = [], None
    for T in sorted(float(x) for x in durations_s):
        t_grid = np.linspace(0.0, T, n_grid + 2)[1:-1]
        try:
            ex = design_exciting_trajectory(p, T, n_grid=n_grid, seed=seed, max_iter=max_iter, box=box,
                                            objective=criterion(t_grid), objective_name="min " + name,
                                            **excitation_kw)
        except ConvergenceError as exc:
            tried.append({"duration_s": T, "error": str(exc)})
            continue
        tr = ex.trajectory
        sl = slice(0, None, 10)
        after, pres = evaluate(p, tr.t_s[sl], tr.X[sl], tr.Xd[sl], tr.Xdd[sl], lib)
        mg = margin(after, pres)
        tried.append({"duration_s": T, "theta_min_deg": [x["theta_min_deg"] for x in after],
                      "f_predicted": [x["f_predicted"] for x in pres]})
        if best is None or mg > best[0]:
            best = (mg, ex, after, pres)
        if mg >= 1.0:
            best = (mg, ex, after, pres)
            break
    if best is None:
        raise ConvergenceError("separation: no feasible trajectory for any duration tried "
                               f"({', '.join(str(t['duration_s']) for t in tried)} s)")
    before, pres_before = {}, {}
    for sc in reference_scenarios:
        ps = scenario_params(p, sc)
        ref = reference_trajectory(ps, sc)
        sl = slice(0, None, 10)
        a, b = evaluate(ps, ref.t_s[sl], ref.X[sl], ref.Xd[sl], ref.Xdd[sl])
        before[f"scenario {sc}"] = a
        pres_before[f"scenario {sc}"] = b
    return SeparationResult(best[1], pairs, others, best[2], before, tried, float(target_angle_deg),
                            time.perf_counter() - t0, presence, best[3], pres_before)
