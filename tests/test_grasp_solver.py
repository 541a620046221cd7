"""Swivel search: against a dense sweep, lockstep against per-candidate, failure reasons."""

from __future__ import annotations

import numpy as np
import pytest

from romkit.arm import ArmModel, NaturalnessCost, WristPose, feasible_swivel
from romkit.arm.joint_limits import JointLimits, jarm_1995_limits
from romkit.posture.swivel import dense_sweep, search_swivel
from romkit.posture.swivel_reference import search_swivel_single

WEIGHTS = {"displacement": 1.0, "potential": 0.1, "discomfort": 1.0}
LIMITS = jarm_1995_limits()


def _arm(side: str = "right") -> ArmModel:
    return ArmModel.from_anthropometry(1.75, 70.0, "male", side=side, shoulder=[-0.18, 1.45, 0])


def _random_reachable(arm: ArmModel, n: int, seed: int) -> WristPose:
    """Wrist poses of random postures inside the limits: each has a feasible phi."""
    rng = np.random.default_rng(seed)
    fk = arm.forward(rng.uniform(LIMITS.lower, LIMITS.upper, (n, 7)))
    return WristPose(fk.hand_rotation, fk.wrist)


def _cat(*poses: WristPose) -> WristPose:
    return WristPose(
        np.concatenate([p.rotation for p in poses]), np.concatenate([p.position for p in poses])
    )


def test_robust_finds_the_dense_sweep_minimum():
    arm = _arm()
    cost = NaturalnessCost(arm, LIMITS, WEIGHTS)
    poses = _random_reachable(arm, 240, seed=11)
    _, ref = dense_sweep(arm, cost, poses, LIMITS, step_deg=0.05)
    ok = np.isfinite(ref)
    assert ok.sum() >= 200
    rates = {}
    for method in ("robust", "golden"):
        res = search_swivel(arm, cost, poses, LIMITS, method=method)
        assert np.all(res.feasible[ok])
        hit = res.cost[ok] <= ref[ok] * (1 + 1e-6)
        rates[method] = hit.mean()
        # never worse than infeasible, never outside the limits
        assert np.all(LIMITS.contains(res.angles[res.feasible]))
    print(
        f"\nsuccess vs dense sweep (0.05 deg) on {ok.sum()} random reachable candidates: "
        f"robust {rates['robust']:.2%}, golden {rates['golden']:.2%}"
    )
    assert rates["robust"] >= 0.995
    assert rates["golden"] <= rates["robust"]


def test_result_is_a_posture_reaching_the_pose():
    arm = _arm("left")
    cost = NaturalnessCost(arm, LIMITS, WEIGHTS)
    poses = _random_reachable(arm, 30, seed=5)
    res = search_swivel(arm, cost, poses, LIMITS)
    assert len(res) == 30 and res.feasible.all()
    assert all(r == "" for r in res.reason)
    fk = arm.forward(res.angles)
    np.testing.assert_allclose(fk.wrist, poses.position, atol=1e-9)
    np.testing.assert_allclose(fk.hand_rotation, poses.rotation, atol=1e-9)
    np.testing.assert_allclose(fk.elbow, res.elbow, atol=1e-9)
    assert np.all(LIMITS.contains(res.angles))
    total = sum(WEIGHTS[k] * res.terms[k] for k in WEIGHTS)
    np.testing.assert_allclose(total, res.cost, rtol=1e-12)
    assert res.best == int(np.argmin(res.cost))
    assert np.all((res.phi >= -np.pi) & (res.phi < np.pi))
    # traces: one column per bracket, best-so-far never increases, ends at the answer
    n_items = res.trace_candidate.size
    assert res.trace_phi.shape == res.trace_cost.shape == (res.trace_phi.shape[0], n_items)
    assert np.all(np.diff(res.trace_cost, axis=0) <= 0)
    for i in range(30):
        col = res.trace_candidate == i
        assert res.trace_cost[-1, col].min() == pytest.approx(res.cost[i], rel=1e-12)
    assert np.all(res.iterations > 10) and np.all(res.evaluations > res.iterations)


def _special_poses(arm: ArmModel) -> WristPose:
    """Out of reach, too close, and reachable but outside the limits for every phi."""
    sh = arm.shoulder
    fwd = arm.thorax[:, 2]
    l1, l2 = arm.lengths[:2]
    pos = np.stack([sh + (arm.reach + 0.312) * fwd, sh + 0.5 * abs(l1 - l2) * fwd,
                    sh + (abs(l1 - l2) + 0.01) * fwd])  # fmt: skip
    return WristPose(np.broadcast_to(np.eye(3), (3, 3, 3)), pos)


def test_unreachable_and_infeasible_are_reported_not_raised():
    arm = _arm()
    cost = NaturalnessCost(arm, LIMITS, WEIGHTS)
    res = search_swivel(arm, cost, _special_poses(arm), LIMITS)
    assert not res.feasible.any() and res.best == -1
    assert res.reason[0] == "out of reach by 0.312 m"
    assert res.reason[1].startswith("too close to the shoulder by ")
    assert res.reason[2].startswith("no swivel angle keeps the joints within limits")
    assert "elbow_flexion" in res.reason[2]  # the elbow would have to close beyond 145 deg
    assert np.all(np.isnan(res.phi)) and np.all(np.isinf(res.cost))
    assert np.all(np.isnan(res.angles)) and np.all(np.isnan(res.terms["potential"]))
    assert res.trace_phi.shape[1] == 0
    # mixed with feasible candidates: those are solved, the best is among them
    good = _random_reachable(arm, 4, seed=2)
    mixed = search_swivel(arm, cost, _cat(_special_poses(arm), good), LIMITS, method="golden")
    assert mixed.feasible.tolist() == [False] * 3 + [True] * 4
    assert mixed.reason[:3] == res.reason and mixed.best >= 3


def _with_wrapping_arcs(arm: ArmModel, n: int) -> WristPose:
    """Random reachable poses whose feasible set crosses phi = +-pi, and some that do not."""
    poses = _random_reachable(arm, 400, seed=7)
    fs = feasible_swivel(arm, poses, LIMITS)
    wraps = np.zeros(400, dtype=bool)
    wraps[fs.pose_index[fs.starts == -np.pi]] = True
    sel = np.r_[np.flatnonzero(wraps)[: n // 2], np.flatnonzero(~wraps)[: n - n // 2]]
    assert wraps[sel].sum() >= 2
    return WristPose(poses.rotation[sel], poses.position[sel])


def _gimbal_poses(arm: ArmModel) -> WristPose:
    """Poses whose elbow circle passes near the shoulder's gimbal lock (abduction 90 deg)."""
    v = [[30, 89.9, 10, 60, 10, 10, -10], [120, 90.05, -20, 30, 40, -10, 0]]
    fk = arm.forward(np.radians(v))
    return WristPose(fk.hand_rotation, fk.wrist)


@pytest.mark.parametrize("method", ["robust", "golden"])
@pytest.mark.parametrize("side", ["right", "left"])
def test_lockstep_equals_per_candidate_search(method, side):
    arm = _arm(side)
    cost = NaturalnessCost(arm, LIMITS, WEIGHTS)
    poses = _cat(_with_wrapping_arcs(arm, 10), _special_poses(arm), _gimbal_poses(arm))
    kw = {"method": method, "n_scan": 120 if side == "left" else 360}
    a = search_swivel(arm, cost, poses, LIMITS, **kw)
    b = search_swivel_single(arm, cost, poses, LIMITS, **kw)
    _assert_same(a, b)


def test_lockstep_equals_per_candidate_on_the_whole_circle():
    # limits wide enough that every phi is feasible: one periodic arc per candidate
    arm = _arm()
    wide = JointLimits(np.full(7, -5.0), np.full(7, 5.0))
    cost = NaturalnessCost(arm, wide, WEIGHTS)
    poses = _random_reachable(arm, 6, seed=3)
    fs = feasible_swivel(arm, poses, wide)
    assert np.all(fs.starts == -np.pi) and np.all(fs.ends == np.pi)
    for method in ("robust", "golden"):
        a = search_swivel(arm, cost, poses, wide, method=method, n_basins=2)
        b = search_swivel_single(arm, cost, poses, wide, method=method, n_basins=2)
        _assert_same(a, b)
        _, ref = dense_sweep(arm, cost, poses, wide)
        if method == "robust":
            assert np.all(a.cost <= ref * (1 + 1e-6))


def _assert_same(a, b):
    assert a.feasible.tolist() == b.feasible.tolist()
    assert a.reason == b.reason
    assert a.best == b.best
    np.testing.assert_allclose(a.phi, b.phi, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.cost, b.cost, rtol=1e-12)
    np.testing.assert_allclose(a.angles, b.angles, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(a.iterations, b.iterations)
    np.testing.assert_array_equal(a.evaluations, b.evaluations)
    np.testing.assert_array_equal(a.trace_candidate, b.trace_candidate)
    np.testing.assert_allclose(a.trace_phi, b.trace_phi, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.trace_cost, b.trace_cost, rtol=1e-12)


def test_rejects_bad_settings():
    arm = _arm()
    cost = NaturalnessCost(arm, LIMITS, WEIGHTS)
    poses = _random_reachable(arm, 2, seed=0)
    for kw, match in [({"method": "newton"}, "method"), ({"n_scan": 2}, "n_scan"),
                      ({"n_basins": 0}, "n_basins"), ({"tol": 0.0}, "tol")]:  # fmt: skip
        with pytest.raises(ValueError, match=match):
            search_swivel(arm, cost, poses, LIMITS, **kw)
