"""Preparing takes for fitting: T-pose detection and the fitted features."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SAMPLES, shared
from scipy.spatial.transform import Rotation

from romkit.arm.angles import segment_rotations_from_arm_angles
from romkit.arm.rig import arm_rig_from_skeleton
from romkit.arm.take import arm_angles_from_motion
from romkit.arm.write_angles import motion_with_arm_angles
from romkit.io import read_bvh
from romkit.rom.features import arm_joint_quaternions, arm_joint_quaternions_from_angles
from romkit.rom.takes import inserted_tpose_frames


@pytest.mark.parametrize(
    ("rel", "frames"),
    [
        ("cmu/01_01.bvh", [0]),
        ("cmu/12_01_walk.bvh", [0]),
        ("optitrack/louise.bvh", []),
        ("optitrack/milad.bvh", []),
        ("mixamo/mocapbank.bvh", []),
    ],
)
def test_inserted_tpose_frames_on_real_takes(rel, frames):
    assert inserted_tpose_frames(read_bvh(shared(rel))) == frames


def test_inserted_tpose_is_found_at_either_end_of_a_take():
    m = read_bvh(SAMPLES / "reach.bvh")
    assert inserted_tpose_frames(m) == []
    q = m.quaternions.copy()
    q[-1, :] = [0.0, 0.0, 0.0, 1.0]  # the rest pose (a T-pose) as the last frame
    assert inserted_tpose_frames(m.replace(quaternions=q)) == [m.n_frames - 1]


@pytest.mark.parametrize("side", ["left", "right"])
def test_arm_joint_rotations_agree_from_take_and_from_angles(side):
    base = read_bvh(SAMPLES / "reach.bvh")
    rig = arm_rig_from_skeleton(base.skeleton, side)
    rng = np.random.default_rng(5)
    v = np.radians(
        rng.uniform(
            [-30, 5, -50, 5, -60, -40, -20], [120, 120, 50, 130, 60, 50, 20], (base.n_frames, 7)
        )
    )
    m = motion_with_arm_angles(base, side, v, rig=rig)  # no carrying angle
    from_take = arm_joint_quaternions(m, side, rig=rig)
    from_v = arm_joint_quaternions_from_angles(arm_angles_from_motion(m, side, rig=rig))
    for k in from_take:
        # Same rotation (q or -q): |<q1, q2>| = 1.
        dots = np.abs(np.sum(from_take[k] * from_v[k], axis=-1))
        np.testing.assert_allclose(dots, 1.0, atol=1e-9, err_msg=k)


def test_joint_quaternions_from_angles_are_scipys_of_the_segment_rotations():
    """The closed-form products equal scipy's quaternions of the relative segment
    rotations (q or -q), over the whole circle of every angle, in any leading shape."""
    rng = np.random.default_rng(7)
    v = rng.uniform(-np.pi, np.pi, (4, 250, 7))
    r_up, r_fo, r_ha = segment_rotations_from_arm_angles(v, "left")
    mats = {
        "shoulder": r_up,
        "elbow": np.swapaxes(r_up, -1, -2) @ r_fo,
        "wrist": np.swapaxes(r_fo, -1, -2) @ r_ha,
    }
    got = arm_joint_quaternions_from_angles(v)
    assert set(got) == set(mats)
    for k, m in mats.items():
        want = Rotation.from_matrix(m.reshape(-1, 3, 3)).as_quat().reshape(4, 250, 4)
        assert got[k].shape == (4, 250, 4)
        np.testing.assert_allclose(np.linalg.norm(got[k], axis=-1), 1.0, atol=1e-12)
        dots = np.abs(np.sum(got[k] * want, axis=-1))
        np.testing.assert_allclose(dots, 1.0, atol=1e-12, err_msg=k)
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 7\), got \(6,\)"):
        arm_joint_quaternions_from_angles(np.zeros(6))
