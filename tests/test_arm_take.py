"""Anatomical angles of skeleton takes: meaning, round trips, twist, real takes."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SAMPLES, shared
from scipy.spatial.transform import Rotation

from romkit.arm import ArmModel, WristPose, solve_ik, swivel_angle_from_positions
from romkit.arm.model import arm_model_from_motion
from romkit.arm.rig import arm_rig_from_skeleton
from romkit.arm.take import arm_angles_from_motion, arm_rig_from_motion, arm_trajectory_from_motion
from romkit.arm.write_angles import motion_with_arm_angles
from romkit.io import read_bvh
from romkit.skeleton import find_arm, forward_kinematics

DEG = np.pi / 180


@pytest.fixture(scope="module")
def sample():
    return read_bvh(SAMPLES / "reach.bvh")


def posed(motion, side, v_deg):
    """The sample's first frame with one arm at angles v (degrees)."""
    m = motion[:1]
    rig = arm_rig_from_skeleton(m.skeleton, side)
    return motion_with_arm_angles(m, side, np.radians([v_deg]), rig=rig), rig


def arm_points(motion, side):
    arm = find_arm(motion.skeleton, side)
    p = forward_kinematics(motion).positions[0]
    return p[arm.shoulder], p[arm.elbow], p[arm.wrist]


@pytest.mark.parametrize("side", ["left", "right"])
def test_meaning_of_the_angles_on_a_skeleton(sample, side):
    # The sample faces +Z with its left on +X; its thorax is nearly upright.
    lateral = 1.0 if side == "left" else -1.0
    thorax = arm_trajectory_from_motion(sample[:1], side).thorax[0]
    fwd, up, left = thorax[:, 2], thorax[:, 1], thorax[:, 0]
    cases = {
        "flexion 90: arm forward": ([90, 0, 0, 0, 0, 0, 0], fwd),
        "abduction 90: arm sideways": ([0, 90, 0, 0, 0, 0, 0], lateral * left),
        "flexion 180: arm overhead": ([180, 0, 0, 0, 0, 0, 0], up),
        "rest: arm down": ([0, 0, 0, 0, 0, 0, 0], -up),
    }
    for name, (v, direction) in cases.items():
        m, _ = posed(sample, side, v)
        s, e, w = arm_points(m, side)
        d = (w - s) / np.linalg.norm(w - s)
        np.testing.assert_allclose(d, direction, atol=1e-9, err_msg=name)
    # Elbow at 90 deg with the arm hanging: the forearm points forward.
    m, _ = posed(sample, side, [0, 0, 0, 90, 0, 0, 0])
    s, e, w = arm_points(m, side)
    np.testing.assert_allclose((w - e) / np.linalg.norm(w - e), fwd, atol=1e-9)


@pytest.mark.parametrize("side", ["left", "right"])
def test_angles_rotations_angles_round_trip(sample, side):
    rng = np.random.default_rng(3)
    n = sample.n_frames
    v = np.radians(
        rng.uniform([-40, 10, -60, 5, -80, -60, -20], [150, 150, 60, 140, 80, 70, 20], (n, 7))
    )
    rig = arm_rig_from_skeleton(sample.skeleton, side)
    m = motion_with_arm_angles(sample, side, v, rig=rig)
    np.testing.assert_allclose(arm_angles_from_motion(m, side, rig=rig), v, atol=1e-9)
    # Only that arm changed.
    other = "right" if side == "left" else "left"
    np.testing.assert_allclose(
        arm_angles_from_motion(m, other, rig=arm_rig_from_skeleton(m.skeleton, other)),
        arm_angles_from_motion(sample, other, rig=arm_rig_from_skeleton(m.skeleton, other)),
        atol=1e-12,
    )


def test_twist_in_elbow_or_wrist_joint_is_pronation(sample):
    side = "right"
    v = np.radians([[30, 20, 10, 60, 0, 15, 5]])
    m, rig = posed(sample, side, np.degrees(v[0]))
    arm = rig.chain
    sk = m.skeleton
    axis_fore = sk.offsets[arm.wrist] / np.linalg.norm(sk.offsets[arm.wrist])
    twist = Rotation.from_rotvec(0.7 * axis_fore)  # about the forearm bone, local frame
    q = m.quaternions.copy()
    # Store the twist in the elbow joint ...
    q_elbow = q.copy()
    q_elbow[:, arm.elbow] = (Rotation.from_quat(q[:, arm.elbow]) * twist).as_quat()
    q_wrist = q.copy()
    # ... or the same twist in the wrist joint (conjugated so the hand ends up alike).
    q_wrist[:, arm.wrist] = (twist * Rotation.from_quat(q[:, arm.wrist])).as_quat()
    a = arm_angles_from_motion(m.replace(quaternions=q_elbow), side, rig=rig)
    b = arm_angles_from_motion(m.replace(quaternions=q_wrist), side, rig=rig)
    np.testing.assert_allclose(a, b, atol=1e-9)
    assert abs(a[0, 4] - v[0, 4]) == pytest.approx(0.7, abs=1e-9)


@pytest.mark.parametrize("side", ["left", "right"])
def test_rest_pose_twist_is_recovered_from_a_take(sample, side):
    rng = np.random.default_rng(4)
    n = 200
    v = np.radians(
        rng.uniform([-20, 10, -40, 10, -30, -20, -10], [90, 80, 40, 120, 30, 20, 10], (n, 7))
    )
    base = sample[np.arange(n) % sample.n_frames]
    true_twist = 0.6
    rig_true = arm_rig_from_skeleton(base.skeleton, side, twist=true_twist)
    m = motion_with_arm_angles(base, side, v, rig=rig_true)
    fitted = arm_rig_from_motion(m, side)
    assert fitted.twist == pytest.approx(true_twist, abs=1e-6)
    np.testing.assert_allclose(arm_angles_from_motion(m, side), v, atol=1e-6)
    # The rest-pose assumption alone gets the angles wrong here.
    plain = arm_rig_from_skeleton(base.skeleton, side)
    assert np.abs(arm_angles_from_motion(m, side, rig=plain) - v).max() > 0.1


@pytest.mark.parametrize(
    ("rel", "side"),
    [
        ("cmu/01_01.bvh", "left"),
        ("cmu/01_01.bvh", "right"),
        ("optitrack/louise.bvh", "left"),
        ("optitrack/louise.bvh", "right"),
        ("mixamo/freebvh_mixamo.bvh", "right"),
    ],
)
def test_ik_reconstructs_recorded_elbow_on_real_takes(rel, side):
    m = read_bvh(shared(rel))
    traj = arm_trajectory_from_motion(m, side)
    arm = arm_model_from_motion(m, side, frame=0)
    # Express every frame in the arm model's frame (the take's trunk moves).
    A = arm.thorax @ np.swapaxes(traj.thorax, -1, -2)  # (F, 3, 3)

    def to_model(x):
        return arm.shoulder + np.einsum("fij,fj->fi", A, x - traj.shoulder)

    elbow, wrist = to_model(traj.elbow), to_model(traj.wrist)
    hand = A @ traj.segments[:, 2]
    phi = swivel_angle_from_positions(arm, elbow, wrist)
    res = solve_ik(arm, WristPose(hand, wrist), phi)
    assert res.reachable.all()
    err = np.linalg.norm(res.elbow - elbow, axis=-1)
    assert err.max() < 1e-8  # metres; rounding near the straight arm of the T-pose
    # IK's angles reproduce the recorded hand orientation exactly.
    fk = arm.forward(res.angles)
    np.testing.assert_allclose(fk.hand_rotation, hand, atol=1e-9)
    np.testing.assert_allclose(fk.wrist, wrist, atol=1e-9)


def test_ik_on_a_take_with_varying_bone_lengths_misses_by_that_much():
    # milad.bvh's position channels let bone lengths vary by a few millimetres, so a
    # rigid arm can only reconstruct its elbow to about that variation.
    m = read_bvh(shared("optitrack/milad.bvh"))
    traj = arm_trajectory_from_motion(m, "left")
    arm = arm_model_from_motion(m, "left", frame=0)
    A = arm.thorax @ np.swapaxes(traj.thorax, -1, -2)
    elbow = arm.shoulder + np.einsum("fij,fj->fi", A, traj.elbow - traj.shoulder)
    wrist = arm.shoulder + np.einsum("fij,fj->fi", A, traj.wrist - traj.shoulder)
    res = solve_ik(
        arm,
        WristPose(A @ traj.segments[:, 2], wrist),
        swivel_angle_from_positions(arm, elbow, wrist),
    )
    upper = np.linalg.norm(traj.elbow - traj.shoulder, axis=-1)
    fore = np.linalg.norm(traj.wrist - traj.elbow, axis=-1)
    spread = max(np.ptp(upper), np.ptp(fore))
    err = np.linalg.norm(res.elbow - elbow, axis=-1)
    assert 1e-4 < spread < 0.02
    assert err.max() < 2 * spread


def test_arm_model_from_skeleton_uses_the_bone_lengths(sample):
    arm = ArmModel.from_skeleton(sample, "right", frame=10)
    np.testing.assert_allclose(arm.lengths, [0.29, 0.26, 0.18], atol=1e-12)
    traj = arm_trajectory_from_motion(sample[10], "right")
    np.testing.assert_allclose(arm.shoulder, traj.shoulder[0])
    np.testing.assert_allclose(arm.thorax, traj.thorax[0])
    # Angles measured on the take, put through the model's FK, give the take's elbow.
    v = arm_angles_from_motion(sample[10], "right")
    np.testing.assert_allclose(arm.forward(v[0]).elbow, traj.elbow[0], atol=1e-9)
    rest = ArmModel.from_skeleton(sample.skeleton, "left")
    assert rest.side == "left" and rest.masses[0] == pytest.approx(0.0271 * 70)
