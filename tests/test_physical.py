"""Physically consistent refit (diagnosis/physical.py): pseudo-inertia map, the interior point solver, bounded
effects with their active constraints reported, realisable links after a rigid-body refit."""
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from tests.test_diagnosis_generic import ZeroModel, _excitation, ur5_payload_log
from veloce_pin.diagnosis.physical import _barrier_newton, from_pseudo_inertia, nearest_realisable, pseudo_inertia
from veloce_pin.diagnosis.stability import Bootstrap, diagnose_stable
from veloce_pin.measurement.logs import Log

FAST = Bootstrap(n_resamples=6)


def test_pseudo_inertia_matches_pinocchio_and_round_trips():
    for seed in range(5):
        pin.seed(seed)
        rng = np.random.default_rng(seed)  # a realisable body: a solid ellipsoid, moved by a random placement
        inertia = pin.SE3.Random().act(pin.Inertia.FromEllipsoid(*rng.uniform(0.1, 2.0, 4)))
        p = inertia.toDynamicParameters()
        J = pseudo_inertia(p)
        np.testing.assert_allclose(J, inertia.toPseudoInertia().toMatrix(), atol=1e-12)
        np.testing.assert_allclose(from_pseudo_inertia(J), p, atol=1e-12)
        assert np.linalg.eigvalsh(J)[0] > 0


def test_a_bad_link_is_projected_to_a_realisable_one():
    bad = np.array([1.0, 0, 0, 0, -0.1, 0, 0.1, 0, 0, 0.1])  # I_xx < 0
    assert np.linalg.eigvalsh(pseudo_inertia(bad))[0] <= 0
    assert np.linalg.eigvalsh(pseudo_inertia(nearest_realisable(bad)))[0] > 0


def test_barrier_solver_bounds_and_lmi():
    # min ||y - t||^2, y >= 0: the bounded least squares solution is max(t, 0)
    t = np.array([1.0, -2.0, 0.5, -0.1])
    y = _barrier_newton(np.eye(4), t, np.full(4, 1.0), [], np.arange(4), np.zeros(4))
    np.testing.assert_allclose(y, np.maximum(t, 0), atol=1e-8)
    # min ||pi - target||^2 over one link's parameters with its pseudo-inertia >= 0, target not realisable:
    # the solution is realisable, on the boundary, and no feasible point nearby is better
    E = np.array([pseudo_inertia(np.eye(10)[a]) for a in range(10)])
    target = np.array([1.0, 0.0, 0.0, 0.0, -0.05, 0.0, 0.1, 0.0, 0.0, 0.1])
    start = np.array([1.0, 0, 0, 0, 0.1, 0, 0.1, 0, 0, 0.1])
    y = _barrier_newton(np.eye(10), target, start, [(np.arange(10), np.zeros((4, 4)), E)], np.zeros(0, int),
                        np.zeros(0))
    ev = np.linalg.eigvalsh(pseudo_inertia(y))
    assert ev[0] >= -1e-10 and ev[0] < 1e-8 * ev[-1] + 1e-8
    rng = np.random.default_rng(1)
    for _ in range(200):
        p = y + rng.normal(0, 1e-3, 10)
        if np.linalg.eigvalsh(pseudo_inertia(p))[0] >= 0:
            assert np.sum((p - target) ** 2) >= np.sum((y - target) ** 2) - 1e-9


def test_negative_viscous_is_constrained_to_zero_and_reported():
    rng, t, q, dq, ddq = _excitation(1, T=10.0, seed=3)
    tau = -0.5 * dq + 0.3 * np.tanh(dq / 0.02) + rng.normal(0, 0.02, dq.shape)
    res, extra = diagnose_stable(Log(t, q, tau, dq_rad_s=dq), ZeroModel(1), bootstrap=FAST)
    j = res.to_json()
    by = {e["name"]: e for e in j["effects"]}
    # constrained to zero, the viscous term adds no torque: reported, not named (and with F_v = 0 the Coulomb
    # term that only made sense beside a negative viscous one is constrained to zero as well)
    assert "viscous_friction" not in by and "viscous_friction on joint 1" in extra["constrained_to_zero"]
    assert [id(st.candidate) for st in res.selection.steps] == [id(c) for c in res.selection.selected]
    assert all(p >= 0 for e in by.values() for p in e["parameters"].values())
    active = {"effect": "viscous_friction", "joint": 1, "parameter": "F_v", "bound": ">= 0"}
    assert active in extra["active_constraints"]
    assert any("viscous_friction joint 1 F_v >= 0" in line for line in extra["active_constraint_lines"])
    assert all(not e["flags"] for e in j["effects"])  # nothing non-physical is kept


def test_torque_gain_is_kept_above_its_floor():
    from veloce_pin.diagnosis.effects import MIN_TORQUE_GAIN, TorqueGain

    assert TorqueGain().bounds()[0] == pytest.approx(MIN_TORQUE_GAIN - 1.0)
    assert MIN_TORQUE_GAIN > 0


@pytest.mark.slow
def test_ur5_payload_refit_keeps_every_link_realisable():
    from veloce_pin.diagnosis.urdf_model import UrdfModel

    model = UrdfModel("ur_description/urdf/ur5_robot.urdf")
    res, extra = diagnose_stable(ur5_payload_log(), model, bootstrap=FAST)
    j = res.to_json()
    assert [e["name"] for e in j["effects"]] == ["rigid_body_parameters"]
    assert sum(j["residual_rms_after_Nm"]) < 0.2 * sum(j["residual_rms_before_Nm"])
    pi = np.asarray(list(extra["standard_parameters"].values()))
    for i in range(pi.size // 10):  # J >= 0 (Wensing et al.): on the boundary at most, to rounding
        ev = np.linalg.eigvalsh(pseudo_inertia(pi[10 * i:10 * i + 10]))
        assert ev[0] >= -1e-12 * ev[-1]
    assert not j["effects"][0]["flags"]
    # delta_beta written is the base-parameter image of the realisable standard parameters
    bp = model.base_parameters()
    np.testing.assert_allclose(bp.beta(pi) - bp.beta_nominal, list(j["effects"][0]["parameters"].values()),
                               rtol=1e-9, atol=1e-12)


@pytest.mark.slow
def test_stable_route_with_a_joint_at_rest_refits_without_its_friction_columns():
    """A joint the log never moves (q' = 0 exactly: its Coulomb and viscous columns are zero) on the stable pooled
    route, whose rigid body is fixed at its refit with the reference friction effects: those columns are left out
    of that refit (no overflow, no NaN), and the hidden payload is still named."""
    import warnings

    from veloce_pin.diagnosis.urdf_model import UrdfModel

    m_true = UrdfModel("ur_description/urdf/ur5_robot.urdf")
    last = m_true.model.njoints - 1
    m_true.model.inertias[last] += pin.Inertia(2.0, np.array([0.0, 0.0, 0.05]), np.diag([1e-3, 1e-3, 1e-3]))
    m_true.data = m_true.model.createData()
    rng, t, q, dq, ddq = _excitation(m_true.n, seed=5)
    q[:, 5], dq[:, 5], ddq[:, 5] = 0.3, 0.0, 0.0  # the wrist's last joint at rest [rad]
    tau = m_true.rnea(q, dq, ddq) + rng.normal(0, 0.05, q.shape)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        res, _ = diagnose_stable(Log(t, q, tau, dq_rad_s=dq), UrdfModel("ur_description/urdf/ur5_robot.urdf"),
                                 bootstrap=FAST)
    j = res.to_json()
    assert "rigid_body_parameters" in [e["name"] for e in j["effects"]]
    assert np.all(np.isfinite(j["residual_rms_after_Nm"]))
    assert sum(j["residual_rms_after_Nm"]) < 0.2 * sum(j["residual_rms_before_Nm"])


def test_barrier_solver_matches_an_independent_conic_solver():
    """The log-barrier interior point method (physical.py, no conic-solver dependency) reaches the optimum of the
    same convex problem as cvxpy with the Clarabel conic solver (an LMI per link, bounds): on the UR5 payload
    refit, for every regularisation weight tried, the objective y^T H y - 2 g^T y agrees to 1e-6 relative (stated
    before measuring; measured on the Panda log: 5e-9) and the barrier's solution is feasible."""
    cp = pytest.importorskip("cvxpy", reason="cvxpy (a test dependency, pyproject [test]) is not installed")
    import veloce_pin.diagnosis.physical as ph
    from veloce_pin.diagnosis import diagnose
    from veloce_pin.diagnosis.urdf_model import UrdfModel

    calls = []

    def spy(H, g, y0, links, lo_idx, lo, **kw):
        y = _barrier_newton(H, g, y0, links, lo_idx, lo, **kw)
        calls.append((H, g, links, lo_idx, lo, y))
        return y

    mp = pytest.MonkeyPatch()
    mp.setattr(ph, "_barrier_newton", spy)
    try:
        diagnose(ur5_payload_log(), UrdfModel("ur_description/urdf/ur5_robot.urdf"))
    finally:
        mp.undo()
    assert len(calls) >= len(ph.LAMBDA_GRID)  # every weight of the grid, once per refit (selection rounds, final)
    for H, g, links, lo_idx, lo, yb in calls:
        ev, V = np.linalg.eigh(0.5 * (H + H.T))
        R = (V * np.sqrt(np.clip(ev, 0, None))).T
        y = cp.Variable(g.size)
        cons = [0.5 * (J + J.T) >> 0 for J in
                (J0 + sum(y[idx[a]] * E[a] for a in range(10)) for idx, J0, E in links)]
        if lo_idx.size:
            cons.append(y[lo_idx] >= lo)
        prob = cp.Problem(cp.Minimize(cp.sum_squares(R @ y) - 2 * g @ y), cons)
        prob.solve(solver="CLARABEL")
        f_c = float(yb @ H @ yb - 2 * g @ yb)
        assert abs(f_c - prob.value) <= 1e-6 * abs(prob.value), (f_c, prob.value)
        for idx, J0, E in links:  # feasible: J >= 0 to rounding (recomputed here in another summation order)
            ev = np.linalg.eigvalsh(J0 + np.tensordot(yb[idx], E, axes=1))
            assert ev[0] >= -1e-12 * ev[-1]
        assert np.all(yb[lo_idx] >= lo)


def test_leave_region_out_score_equals_refits_on_designs_built_from_scratch():
    """The tail route's lambda score (leave-region-out: the Gram matrices of the fit part minus those of the left-out
    samples) equals, summed over the folds, the refit on a design BUILT ON the fold's own fit samples and scored on
    its region. Tolerance fixed before the run: 1e-6 relative (the two solve the same problem with different column
    scalings in the barrier). The folds partition the fit part and no sample a fold fits on lies within the guard of
    its region."""
    import veloce_pin.diagnosis.physical as ph
    from veloce_pin.diagnosis import engine, selection
    from veloce_pin.diagnosis.effects import CoulombFriction
    from veloce_pin.diagnosis.urdf_model import UrdfModel

    model = UrdfModel("ur_description/urdf/ur5_robot.urdf")
    pr = engine.Problem(ur5_payload_log(), model, 0.05, 3, 0.3, None)
    effects = pr.effects(list(model.model_effects()) + [CoulombFriction()])

    def build(fit, held):
        des = selection.Design(pr.residual, pr.sig, fit, held, effects, pr.column_filter, pr.mask)
        cands = [c for c in des.candidates if c.effect.name == "rigid_body_parameters"
                 or (c.effect.name == "coulomb_friction" and c.joints == (1,))]
        return des, cands

    design, cands = build(pr.fit, pr.held)
    theta0 = [np.zeros(c.cols.size) for c in cands]
    w = np.ones(design.n)
    folds = ph.region_folds(design)
    assert len(folds) == ph.LAMBDA_CV_REGIONS
    inside_all = np.sort(np.concatenate([inside for inside, _ in folds]))
    np.testing.assert_array_equal(inside_all, np.sort(pr.fit))  # a partition of the fit part
    t = pr.sig.t_s
    for inside, left_out in folds:
        assert np.all(np.isin(inside, left_out))
        train = np.setdiff1d(pr.fit, left_out)
        gap = np.min(np.abs(t[train][:, None] - t[inside][None, :]))
        assert gap > ph.LAMBDA_CV_GUARD_S
    for lam in (0.0, 1e-2):
        cv = ph.physical_refit(design, cands, theta0, w, model, lambdas=[lam])
        assert cv.validation.startswith("leave-region-out")
        sse, sse_j = 0.0, np.zeros(design.n)
        for inside, left_out in folds:
            des_k, cands_k = build(np.setdiff1d(pr.fit, left_out), inside)
            assert [c.cols.tolist() for c in cands_k] == [c.cols.tolist() for c in cands]
            pf = ph.physical_refit(des_k, cands_k, theta0, w, model, held_is_validation=True, lambdas=[lam])
            sse += pf.scores[lam] * float(np.sum(des_k.parts["held"][3]))
            sse_j += pf.scored_sse[lam]
        n_fit = float(np.sum(design.parts["fit"][3]))
        assert cv.scores[lam] == pytest.approx(sse / n_fit, rel=1e-6)
        np.testing.assert_allclose(cv.scored_sse[lam], sse_j, rtol=1e-6)  # per joint, as the pooled score reads it


def test_region_folds_of_a_fit_part_with_too_few_configurations_are_none():
    """A fit part that visits 3 distinct configurations cannot be cut into 4 regions: no fold (the refit then scores
    its weight on the held-out part and says why), not a NaN from the clustering."""
    from types import SimpleNamespace

    import veloce_pin.diagnosis.physical as ph

    t = np.arange(300) * 0.01
    q = np.repeat(np.array([[0.0, 1.0], [0.5, -1.0], [1.0, 0.0]]), 100, axis=0)
    design = SimpleNamespace(q=q, t_s=t, fit_idx=np.arange(300))
    assert ph.region_folds(design, n_regions=4) == []
    folds = ph.region_folds(design, n_regions=3)
    assert sorted(inside.size for inside, _ in folds) == [100, 100, 100]


def test_pooled_selection_score_equals_fits_on_designs_built_from_scratch():
    """``diagnose(score="pooled")``: a trial fit's scored sum of squares (the tail's, fitted on the fit part, plus per
    region the fit part's Gram sums minus the left-out samples', scored on the region's) equals, per joint, the tail
    SSE of the plain design plus the sum over the folds of a least-squares fit on a design BUILT ON the fold's own
    fit samples and scored on its region. Tolerance fixed before the run: 1e-9 relative (the same normal equations,
    summed in another order)."""
    import veloce_pin.diagnosis.physical as ph
    from veloce_pin.diagnosis import engine, selection
    from veloce_pin.diagnosis.effects import CoulombFriction, TorqueOffset
    from veloce_pin.diagnosis.urdf_model import UrdfModel

    model = UrdfModel("ur_description/urdf/ur5_robot.urdf")
    pr = engine.Problem(ur5_payload_log(), model, 0.05, 3, 0.3, None)
    effects = pr.effects(list(model.model_effects()) + [CoulombFriction(), TorqueOffset()])
    design = selection.Design(pr.residual, pr.sig, pr.fit, pr.held, effects, pr.column_filter, pr.mask, pooled=True)
    plain = selection.Design(pr.residual, pr.sig, pr.fit, pr.held, effects, pr.column_filter, pr.mask)
    assert design.folds is not None and len(design.folds) >= 2
    rr, cnt = selection.scored_sums(design)  # the tail and the regions, which partition the fit part
    np.testing.assert_allclose(rr, plain.parts["fit"][2] + plain.parts["held"][2], rtol=1e-12)
    np.testing.assert_array_equal(cnt, plain.parts["fit"][3] + plain.parts["held"][3])
    cols = np.concatenate([c.cols for c in design.candidates if c.effect.name != "rigid_body_parameters"][:5])
    w = np.linspace(1.0, 2.0, design.n)
    _, _, sse_pooled, _, _ = selection.fit_columns(design, cols, w)
    ref = selection.fit_columns(plain, cols, w)[2]
    for inside, left_out in ph.region_folds(design):
        des_k = selection.Design(pr.residual, pr.sig, np.setdiff1d(pr.fit, left_out), inside, effects,
                                 pr.column_filter, pr.mask)
        ref += selection.fit_columns(des_k, cols, w)[2]
    np.testing.assert_allclose(sse_pooled, ref, rtol=1e-9)


def test_resampled_pooled_sums_equal_grams_on_the_resampled_samples():
    """``diagnose(stable=True)`` on the pooled score: a bootstrap resample's sums (fit, tail, and per region the fit
    without the left-out samples and the region's) equal the Gram sums of the design on the resample's samples
    themselves, each block's samples repeated as often as the resample draws it; with a candidate fixed at refitted
    values, those of a design built on the residual it leaves (each fold's at the fold's own refit). Tolerance fixed
    before the run: 1e-9 relative (the same products, summed in another order)."""
    from veloce_pin.diagnosis import engine, selection
    from veloce_pin.diagnosis.effects import CoulombFriction, TorqueOffset
    from veloce_pin.diagnosis.stability import _Resampler, time_blocks

    log = ur5_payload_log()
    pr = engine.Problem(log, ZeroModel(log.n_joints), 0.05, 3, 0.3, None)
    effects = pr.effects([CoulombFriction(), TorqueOffset()])
    design = selection.Design(pr.residual, pr.sig, pr.fit, pr.held, effects, pr.column_filter, pr.mask, pooled=True)
    assert design.folds is not None and len(design.folds) >= 2
    rs = _Resampler(design, pr.sig.t_s, 1.0)
    rng = np.random.default_rng(3)
    counts = {p: rng.integers(0, 3, n).astype(float) for p, n in zip(("fit", "held"), rs.n_blocks)}
    got = rs.resampled(counts)
    samples = {p: np.concatenate([np.repeat(b, int(c)) for b, c in zip(time_blocks(pr.sig.t_s, idx, 1.0), counts[p])])
               for p, idx in (("fit", pr.fit), ("held", pr.held))}

    def close(a, b):
        for x, y in zip(a, b):
            np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-9 * np.max(np.abs(y)))

    for p in ("fit", "held"):
        close(got.parts[p], design.gram(samples[p]))
    for (fit_k, inside_k), (inside, left) in zip(got.folds, design.regions()):
        close(fit_k, design.gram(samples["fit"][~np.isin(samples["fit"], left)]))
        close(inside_k, design.gram(samples["fit"][np.isin(samples["fit"], inside)]))
    # a candidate fixed at refitted values: the parts at the whole-fit value, each fold at its own (made-up values)
    c = design.candidates[0]
    pf = SimpleNamespace(theta=[np.array([0.3])], fold_theta=[[np.array([0.1 + 0.05 * k])] for k in range(len(
        design.folds))])
    got = _Resampler(design, pr.sig.t_s, 1.0, (c.cols, pf, [0])).resampled(counts)

    def gram_of(x, idx):  # the Gram sums of a design built on the residual r - A x itself
        return selection.Design(pr.residual - design.correction(c, x), pr.sig, pr.fit, pr.held, effects,
                                pr.column_filter, pr.mask).gram(idx)

    for p in ("fit", "held"):
        close(got.parts[p], gram_of(pf.theta[0], samples[p]))
    for (fit_k, inside_k), (inside, left), ft in zip(got.folds, design.regions(), pf.fold_theta):
        close(fit_k, gram_of(ft[0], samples["fit"][~np.isin(samples["fit"], left)]))
        close(inside_k, gram_of(ft[0], samples["fit"][np.isin(samples["fit"], inside)]))


def test_score_pooled_refuses_validation_logs():
    from veloce_pin.diagnosis import diagnose
    from veloce_pin.exceptions import ArgumentError

    log = ur5_payload_log()
    with pytest.raises(ArgumentError, match="pooled"):
        diagnose(log, ZeroModel(log.n_joints), score="pooled", validation=[log])
    with pytest.raises(ArgumentError, match="score must be"):
        diagnose(log, ZeroModel(log.n_joints), score="tails")
