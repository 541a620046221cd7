"""Writing anatomical arm angles back into a take: the joints' local rotations."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from romkit.arm.angles import segment_rotations_from_arm_angles
from romkit.arm.rig import ArmRig, arm_rig_from_skeleton
from romkit.arm.take import resolve_arm_rig
from romkit.io.kinematics import forward_kinematics
from romkit.io.motion import Motion
from romkit.io.rotations import matrix_from_quat

__all__ = ["local_rotations_from_arm_angles", "motion_with_arm_angles"]


def local_rotations_from_arm_angles(
    v: np.ndarray, motion: Motion, side: str, *, rig: ArmRig | None = None
) -> np.ndarray:
    """Local rotations of the shoulder, elbow and wrist joints that give angles `v`.

    Parameters
    ----------
    v : array-like, shape (n_frames, 7)
        Anatomical angles, radians.
    motion : Motion
        The take whose thorax, clavicle and in-between joints stay as they are.
    side : {"left", "right"}
    rig : ArmRig, optional

    Returns
    -------
    ndarray, shape (n_frames, 3, 3, 3)
        Local rotation matrices of the shoulder, elbow and hand joints (axis 1;
        the hand joint is `ArmChain.hand_joint`).

    Notes
    -----
    The elbow takes the flexion and the pronation, the hand joint the rest: joints
    between shoulder and elbow or elbow and hand joint (twist bones, a wrist
    joint carrying only forearm twist) keep their local rotations, which the
    angles then include.
    """
    rig = arm_rig_from_skeleton(motion.skeleton, side) if rig is None else rig
    rig = resolve_arm_rig(motion, side, rig)
    v = np.asarray(v, dtype=float)
    if v.shape != (motion.n_frames, 7):
        raise ValueError(f"Expected `v` to have shape ({motion.n_frames}, 7), got {v.shape}")
    sk, c = motion.skeleton, rig.chain
    pose = forward_kinematics(motion)
    R = np.array(pose.rotations)  # world rotations, updated down the arm
    L = _local_matrix_array(motion)
    thorax = R[:, c.thorax] @ rig.thorax_local
    segs = segment_rotations_from_arm_angles(v, side)
    out = np.empty((motion.n_frames, 3, 3, 3))
    path = sk.chain(c.shoulder, c.hand_joint)
    targets = {c.shoulder: 0, c.elbow: 1, c.hand_joint: 2}
    for j in path:
        parent_world = R[:, sk.parents[j]]
        if j in targets:
            k = targets[j]
            world = thorax @ segs[k] @ rig.segment_local[k].T
            local = np.swapaxes(parent_world, -1, -2) @ world
            out[:, k] = local
            R[:, j] = world
        else:
            R[:, j] = parent_world @ L[:, j]
    return out


def _local_matrix_array(motion: Motion) -> np.ndarray:
    return matrix_from_quat(motion.quaternions)


def motion_with_arm_angles(
    motion: Motion, side: str, v: np.ndarray, *, rig: ArmRig | None = None
) -> Motion:
    """A copy of the take with one arm set to the anatomical angles `v` (n_frames, 7)."""
    rig = arm_rig_from_skeleton(motion.skeleton, side) if rig is None else rig
    rig = resolve_arm_rig(motion, side, rig)
    local = local_rotations_from_arm_angles(v, motion, side, rig=rig)
    q = motion.quaternions.copy()
    c = rig.chain
    for k, j in enumerate((c.shoulder, c.elbow, c.hand_joint)):
        q[:, j] = Rotation.from_matrix(local[:, k]).as_quat()
    return motion.replace(quaternions=q)
