"""Analytic swivel-angle IK: round trips, reachability, reference continuity, feasible phi."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from romkit.arm import (
    ArmModel,
    IKReason,
    WristPose,
    feasible_swivel,
    solve_ik,
    swivel_angle_from_positions,
    swivel_reference,
    thorax_from_directions,
)
from romkit.arm.ik import REFERENCE_AXIS, SINGULAR_AXIS, PreparedIK
from romkit.arm.joint_limits import JointLimits, jarm_1995_limits

SIDES = ("left", "right")


def wrap(a: np.ndarray) -> np.ndarray:
    return np.mod(a + np.pi, 2 * np.pi) - np.pi


def tilted_arm(side: str) -> ArmModel:
    t = thorax_from_directions([0.1, 1.0, -0.2], [1.0, 0.1, 0.3])
    return ArmModel.from_anthropometry(
        1.62, 55.0, "female", side=side, shoulder=[0.3, 1.3, 0.5], thorax=t
    )


def sample_angles(rng: np.random.Generator, n: int) -> np.ndarray:
    """Anatomically plausible angles inside the inverse's domain, away from its seams."""
    v = np.column_stack(
        [
            rng.uniform(-0.8, 2.9, n),
            rng.uniform(-0.3, 2.9, n),
            rng.uniform(-1.4, 1.4, n),
            rng.uniform(0.05, 2.5, n),
            rng.uniform(-1.6, 1.6, n),
            rng.uniform(-1.3, 1.5, n),
            rng.uniform(-1.0, 0.5, n),
        ]
    )
    return v[np.abs(np.cos(v[:, 1])) > 0.05]


@pytest.mark.parametrize("side", SIDES)
def test_fk_of_ik_reproduces_wrist_pose(side):
    rng = np.random.default_rng(10)
    arm = tilted_arm(side)
    fk = arm.forward(sample_angles(rng, 4000))
    phi = rng.uniform(-np.pi, np.pi, fk.wrist.shape[0])
    res = solve_ik(arm, WristPose(fk.hand_rotation, fk.wrist), phi)
    assert res.reachable.all() and (res.miss_distance == 0).all()
    back = arm.forward(res.angles)
    np.testing.assert_allclose(back.wrist, fk.wrist, atol=1e-9, rtol=0)
    np.testing.assert_allclose(back.hand_rotation, fk.hand_rotation, atol=1e-9, rtol=0)
    np.testing.assert_allclose(back.elbow, res.elbow, atol=1e-9, rtol=0)
    # the measured swivel angle is the one asked for
    measured = swivel_angle_from_positions(arm, back.elbow, back.wrist)
    np.testing.assert_allclose(wrap(measured - phi), 0.0, atol=1e-9)


@pytest.mark.parametrize("side", SIDES)
def test_ik_of_fk_at_measured_phi_returns_angles(side):
    rng = np.random.default_rng(11)
    arm = tilted_arm(side)
    v = sample_angles(rng, 4000)
    fk = arm.forward(v)
    phi = swivel_angle_from_positions(arm, fk.elbow, fk.wrist)
    res = solve_ik(arm, WristPose(fk.hand_rotation, fk.wrist), phi)
    np.testing.assert_allclose(res.angles, v, atol=1e-9, rtol=0)
    np.testing.assert_allclose(res.elbow, fk.elbow, atol=1e-12)


def test_elbow_circle_geometry_and_law_of_cosines():
    arm = ArmModel.from_anthropometry(1.8, 80, "male", side="left")
    l1, l2 = arm.lengths[:2]
    d = 0.4
    wrist = arm.shoulder + np.array([0.0, 0.0, d])
    pose = WristPose(np.eye(3), wrist)
    phi = np.linspace(-np.pi, np.pi, 13)
    res = solve_ik(arm, pose, phi)
    np.testing.assert_allclose(np.linalg.norm(res.elbow - arm.shoulder, axis=-1), l1)
    np.testing.assert_allclose(np.linalg.norm(res.elbow - wrist, axis=-1), l2)
    a = (l1**2 - l2**2 + d**2) / (2 * d)
    np.testing.assert_allclose(res.elbow[:, 2], a)
    r = math.sqrt(l1**2 - a**2)
    # forward reach: phi = 0 elbow straight below the axis, phi = +90 deg lateral (+X, left)
    np.testing.assert_allclose(res.elbow[6], [0, -r, a], atol=1e-12)  # phi = 0
    np.testing.assert_allclose(res.elbow[9], [r, 0, a], atol=1e-12)  # phi = pi / 2
    np.testing.assert_allclose(
        res.angles[:, 3], math.pi - math.acos((l1**2 + l2**2 - d**2) / (2 * l1 * l2))
    )


def test_phi_sign_is_lateral_on_both_sides():
    for side, lateral in (("left", 1.0), ("right", -1.0)):
        arm = ArmModel.from_anthropometry(1.7, 70, "male", side=side)
        pose = WristPose(np.eye(3), [0.1 * lateral, -0.1, 0.35])
        res = solve_ik(arm, pose, np.array([0.0, 0.5, -0.5]))
        centre_x = res.elbow[0, 0]  # not exactly the axis: compare +phi with -phi
        assert res.elbow[1, 0] * lateral > centre_x * lateral > res.elbow[2, 0] * lateral
        assert res.elbow[1, 1] > res.elbow[0, 1]  # swinging out also raises the elbow


@pytest.mark.parametrize("side", SIDES)
def test_broadcasting_poses_against_phi(side):
    rng = np.random.default_rng(12)
    arm = tilted_arm(side)
    fk = arm.forward(sample_angles(rng, 6))
    phi = np.linspace(-3, 3, 5)
    grid = solve_ik(arm, WristPose(fk.hand_rotation[:, None], fk.wrist[:, None]), phi)
    assert grid.angles.shape == (len(fk.wrist), 5, 7) and grid.elbow.shape == (len(fk.wrist), 5, 3)
    assert grid.reachable.shape == grid.reason.shape == grid.phi.shape == (len(fk.wrist), 5)
    for j, p in enumerate(phi):
        single = solve_ik(arm, WristPose(fk.hand_rotation, fk.wrist), p)
        np.testing.assert_allclose(grid.angles[:, j], single.angles, atol=1e-14)
    via_matrix = solve_ik(
        arm, WristPose.from_matrix(WristPose(fk.hand_rotation, fk.wrist).as_matrix()), 0.3
    )
    np.testing.assert_allclose(
        via_matrix.angles, solve_ik(arm, WristPose(fk.hand_rotation, fk.wrist), 0.3).angles
    )


def test_unreachable_targets_report_miss_distance():
    arm = ArmModel(
        side="right", shoulder=np.zeros(3), thorax=np.eye(3), lengths=[0.3, 0.25, 0.08],
        masses=[2, 1, 0.5], com_fractions=[0.5, 0.5, 0.5],
    )  # fmt: skip
    direction = np.array([-0.6, 0.0, 0.8])
    dist = np.array([0.7, 0.55, 0.3, 0.06, 0.0, 0.02])  # reach 0.55, inner shell 0.05
    pose = WristPose(np.eye(3), dist[:, None] * direction)
    res = solve_ik(arm, pose, 0.0)
    np.testing.assert_array_equal(res.reachable, [False, True, True, True, False, False])
    np.testing.assert_array_equal(
        res.reason, [IKReason.TOO_FAR, 0, 0, 0, IKReason.TOO_CLOSE, IKReason.TOO_CLOSE]
    )
    np.testing.assert_allclose(res.miss_distance, [0.15, 0, 0, 0, 0.05, 0.03], atol=1e-12)
    assert list(res.reason_names[:2]) == ["TOO_FAR", "OK"]
    # the returned posture is the nearest one: arm stretched towards the target
    fk = arm.forward(res.angles[0])
    np.testing.assert_allclose(fk.wrist, 0.55 * direction, atol=1e-12)
    assert np.isfinite(res.angles).all()


def test_reference_is_down_carried_by_the_smallest_rotation():
    # independent construction: scipy's rotation about n0 x n by the angle between them
    rng = np.random.default_rng(13)
    n = rng.normal(size=(5000, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    n = n[n @ SINGULAR_AXIS < math.cos(math.radians(1.0))]
    k = np.cross(REFERENCE_AXIS, n)
    angle = np.arctan2(np.linalg.norm(k, axis=1), n @ REFERENCE_AXIS)
    rot = Rotation.from_rotvec(k / np.linalg.norm(k, axis=1, keepdims=True) * angle[:, None])
    u, w = swivel_reference(n)
    np.testing.assert_allclose(u, rot.apply([0.0, -1.0, 0.0]), atol=1e-12)
    np.testing.assert_allclose(w, np.cross(n, u), atol=1e-12)
    # horizontal axes: exactly projected gravity, i.e. straight down
    a = rng.uniform(-np.pi, np.pi, 500)
    a = a[np.abs(wrap(a + 3 * np.pi / 4)) > 1e-3]  # not at the singular axis itself
    u, _ = swivel_reference(np.stack([np.cos(a), 0 * a, np.sin(a)], -1))
    np.testing.assert_allclose(u, np.tile([0.0, -1.0, 0.0], (a.size, 1)), atol=1e-12)
    # hanging: medial-backward (phi = 45 deg straight back); overhead: lateral-forward
    u, w = swivel_reference(np.array([[0, -1.0, 0], [0, 1.0, 0]]))
    np.testing.assert_allclose(u, [-REFERENCE_AXIS, REFERENCE_AXIS], atol=1e-12)
    np.testing.assert_allclose(np.cos(np.pi / 4) * (u[0] + w[0]), [0, 0, -1.0], atol=1e-12)
    # at the singular axis itself some perpendicular unit vector is returned
    u, w = swivel_reference(SINGULAR_AXIS)
    assert abs(u @ SINGULAR_AXIS) < 1e-12 and abs(np.linalg.norm(u) - 1) < 1e-12


def test_reference_continuous_through_hanging_and_overhead():
    # |du| <= |dn| / cos(theta / 2), theta the axis's angle from REFERENCE_AXIS (the tilt
    # of the plane plus at most tan(theta / 2) of turning about n per radian of axis motion)
    t = np.linspace(-1.6, 1.6, 6401)
    paths = {
        "sagittal, forward through hanging to backward": np.stack(
            [0 * t, -np.cos(t), np.sin(t)], -1
        ),
        "coronal, lateral through hanging to medial": np.stack([np.sin(t), -np.cos(t), 0 * t], -1),
        "sagittal, forward over the top to backward": np.stack([0 * t, np.cos(t), np.sin(t)], -1),
        "coronal, lateral over the top to medial": np.stack([np.sin(t), np.cos(t), 0 * t], -1),
    }
    a = np.linspace(-np.pi, np.pi, 6401)
    for tilt in np.radians([1.0, 15.0, 30.0, 45.0, 60.0]):
        for sign, where in ((-1.0, "below"), (1.0, "above")):
            c = np.stack(
                [np.sin(tilt) * np.cos(a), sign * np.cos(tilt) + 0 * a, np.sin(tilt) * np.sin(a)],
                -1,
            )
            paths[f"circle {np.degrees(tilt):.0f} deg {where}"] = c
    for name, n in paths.items():
        u, _ = swivel_reference(n)
        dn = np.arccos(np.clip(np.sum(n[1:] * n[:-1], axis=-1), -1, 1))
        du = np.arccos(np.clip(np.sum(u[1:] * u[:-1], axis=-1), -1, 1))
        theta = np.arccos(np.minimum(n[1:] @ REFERENCE_AXIS, n[:-1] @ REFERENCE_AXIS))
        assert np.all(du <= dn / np.cos(theta / 2) * (1 + 1e-6) + 1e-12), name


def test_reference_singular_only_at_its_singular_axis():
    # a small loop about SINGULAR_AXIS: the reference turns twice about the axis (index 2,
    # the sphere's Euler characteristic), so the singularity is real and the only one
    e1 = np.array([0.0, 1.0, 0.0])
    e2 = np.cross(SINGULAR_AXIS, e1)
    a = np.linspace(0, 2 * np.pi, 2001)
    eps = 0.01
    n = np.cos(eps) * SINGULAR_AXIS + np.sin(eps) * (
        np.cos(a)[:, None] * e1 + np.sin(a)[:, None] * e2
    )
    u, _ = swivel_reference(n)
    winding = np.sum(wrap(np.diff(np.arctan2(u @ e2, u @ e1)))) / (2 * np.pi)
    assert abs(abs(winding) - 2) < 1e-6
    # about any other axis, even the hanging and the overhead arm, it does not turn
    for c in (np.array([0, -1.0, 0]), np.array([0, 1.0, 0]), REFERENCE_AXIS):
        f1 = np.cross(c, [0.3, 0.1, 0.9])
        f1 /= np.linalg.norm(f1)
        f2 = np.cross(c, f1)
        n = np.cos(eps) * c + np.sin(eps) * (np.cos(a)[:, None] * f1 + np.sin(a)[:, None] * f2)
        u, _ = swivel_reference(n)
        winding = np.sum(wrap(np.diff(np.arctan2(u @ f2, u @ f1)))) / (2 * np.pi)
        assert abs(winding) < 1e-6


def test_phi_continuous_along_motion_through_hanging():
    # the arm swings from flexion to extension through hanging, elbow bent, abduction small
    arm = ArmModel.from_anthropometry(1.7, 70, "male", side="right")
    t = np.linspace(0, 1, 3001)
    v = np.zeros((t.size, 7))
    v[:, 0] = np.radians(60 - 100 * t)
    v[:, 1] = np.radians(10 * np.sin(3 * t))
    v[:, 3] = np.radians(70.0)
    fk = arm.forward(v)
    phi = swivel_angle_from_positions(arm, fk.elbow, fk.wrist)
    assert np.max(np.abs(wrap(np.diff(phi)))) < 0.01


def _dense_inside(arm, pose, limits, phi):
    res = solve_ik(arm, WristPose(pose.rotation[None], pose.position[None]), phi)
    return limits.contains(res.angles) & res.reachable


@pytest.mark.parametrize("side", SIDES)
def test_feasible_swivel_matches_dense_sampling(side):
    rng = np.random.default_rng(14)
    arm = tilted_arm(side)
    limits = jarm_1995_limits()
    v = sample_angles(rng, 60)
    v = v[limits.contains(v)][:12]
    fk = arm.forward(v)
    poses = WristPose(fk.hand_rotation.reshape(3, 4, 3, 3), fk.wrist.reshape(3, 4, 3))
    fs = feasible_swivel(arm, poses, limits)
    assert fs.shape == (3, 4) and fs.reachable.all()
    phi = np.linspace(-np.pi, np.pi, 20001)
    flat = poses.reshape(12)
    n_boundaries = 0
    for i in range(12):  # a loop over test cases, checking each against brute force
        pose = WristPose(flat.rotation[i], flat.position[i])
        dense = _dense_inside(arm, pose, limits, phi)
        iv = fs.intervals(i)
        assert iv.shape[0] >= 1  # the recorded phi itself is feasible
        claimed = np.any((phi[:, None] >= iv[:, 0]) & (phi[:, None] <= iv[:, 1]), axis=1)
        edges = np.concatenate([iv[:, 0], iv[:, 1]])
        near = np.min(np.abs(phi[:, None] - edges[None]), axis=1) < 1e-7
        np.testing.assert_array_equal(claimed[~near], dense[~near])
        inner = edges[np.abs(np.abs(edges) - np.pi) > 1e-12]  # true boundaries, not +-pi
        n_boundaries += inner.size
        a = _dense_inside(arm, pose, limits, inner - 1e-9)
        b = _dense_inside(arm, pose, limits, inner + 1e-9)
        assert np.all(a != b)
    assert n_boundaries > 0
    np.testing.assert_allclose(
        fs.total_length.reshape(-1)[0], np.sum(np.diff(fs.intervals(0), axis=1))
    )
    measured = swivel_angle_from_positions(arm, fk.elbow, fk.wrist).reshape(3, 4)
    assert fs.contains(measured).all()


def test_feasible_swivel_edge_cases():
    arm = ArmModel.from_anthropometry(1.7, 70, "male", side="left")
    wide = JointLimits(np.full(7, -10.0), np.full(7, 10.0))
    pose = WristPose(np.eye(3), np.array([[0.0, -0.3, 0.3], [0.0, 0.0, 2.0]]))
    fs = feasible_swivel(arm, pose, wide, n=90)
    np.testing.assert_allclose(fs.intervals(0), [[-np.pi, np.pi]])
    assert fs.intervals(1).shape == (0, 2)
    np.testing.assert_array_equal(fs.reachable, [True, False])
    tight = JointLimits(np.zeros(7), np.full(7, 1e-3))
    assert feasible_swivel(arm, pose, tight, n=90).intervals(0).shape == (0, 2)


@pytest.mark.parametrize("side", SIDES)
def test_prepared_ik_is_solve_ik_bit_for_bit(side):
    """The pose-level work done once, then any phi and any subset of the poses: the
    same numbers as solving from scratch (reachable, too far and too close alike)."""
    arm = tilted_arm(side)
    rng = np.random.default_rng(11)
    n = 40
    rot = Rotation.random(n, random_state=3).as_matrix()
    # wrists from inside the shell to beyond full reach
    dirs = rng.normal(size=(n, 3))
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    reach = arm.lengths[0] + arm.lengths[1]
    pos = arm.shoulder + dirs * rng.uniform(0.0, 1.2 * reach, (n, 1))
    poses = WristPose(rot, pos)
    prepared = PreparedIK(arm, poses)
    idx = np.r_[rng.permutation(n), rng.integers(0, n, 10)]  # every pose, some twice
    phi = rng.uniform(-np.pi, np.pi, idx.size)
    got = prepared.solve(phi, idx)
    want = solve_ik(arm, WristPose(rot[idx], pos[idx]), phi)
    for name in ("angles", "elbow", "reachable", "reason", "miss_distance", "phi"):
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name), err_msg=name)
    assert {0, 1} <= set(want.reason.tolist())  # both reachable and too-far poses
    full = prepared.solve(0.3)
    np.testing.assert_array_equal(full.angles, solve_ik(arm, poses, 0.3).angles)
