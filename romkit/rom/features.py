"""What the ROM model is fitted on: joint rotations in anatomical or rest-pose frames.

Arm joints are expressed in the anatomical frames of `romkit.arm` and in side-frame
coordinates (where every arm is a left arm), so left and right arms of any skeleton
pool into one model, and a model fitted on CMU takes applies to a Mixamo skeleton
or an anthropometric `ArmModel`:

- ``shoulder``: the upper arm relative to the thorax frame (zero: arm hanging);
- ``elbow``: the forearm relative to the upper arm;
- ``wrist``: the hand relative to the forearm.

The bone axis of all three, for the swing-twist split, is the segment's distal
axis ``(0, -1, 0)``. Other joints use their local rotation relative to the rest
pose, with the bone axis along their first child's rest offset.
"""

from __future__ import annotations

import numpy as np

from romkit.arm.angles import mirror_rotations, segment_rotations_from_arm_angles
from romkit.arm.rig import ArmRig
from romkit.arm.take import arm_trajectory_from_motion, resolve_arm_rig
from romkit.io.hierarchy import Skeleton
from romkit.io.kinematics import Pose
from romkit.io.motion import Motion

__all__ = [
    "ARM_JOINTS",
    "DISTAL_AXIS",
    "arm_joint_quaternions",
    "arm_joint_quaternions_from_angles",
    "bone_axis",
    "quat_from_matrix",
]

#: The arm joints a ROM model learns, proximal first.
ARM_JOINTS = ("shoulder", "elbow", "wrist")
#: Long axis of every arm segment in its anatomical frame.
DISTAL_AXIS = np.array([0.0, -1.0, 0.0])


def quat_from_matrix(m: np.ndarray) -> np.ndarray:
    """Scalar-last quaternions of rotation matrices, with numpy only.

    The method of `scipy.spatial.transform.Rotation.from_matrix` (Markley 2008: the
    largest of ``w, x, y, z`` from the diagonal, the others from the off-diagonal
    terms), so the same quaternions, sign included, to rounding; without the import of
    ``scipy.spatial`` (about half a second), which `romkit fit` otherwise needs for this
    alone.

    Parameters
    ----------
    m : ndarray, shape (n, 3, 3)
        Rotation matrices.

    Returns
    -------
    ndarray, shape (n, 4)
        Unit quaternions, scalar-last.
    """
    m = np.asarray(m, dtype=float)
    diag = np.stack([m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=1)
    trace = diag.sum(axis=1)
    choice = np.argmax(np.column_stack([diag, trace]), axis=1)
    q = np.empty((m.shape[0], 4))
    for i in range(3):  # the largest is x, y or z
        j, k = (i + 1) % 3, (i + 2) % 3
        s = choice == i
        mi = m[s]
        q[s, i] = 1.0 - trace[s] + 2.0 * mi[:, i, i]
        q[s, j] = mi[:, j, i] + mi[:, i, j]
        q[s, k] = mi[:, k, i] + mi[:, i, k]
        q[s, 3] = mi[:, k, j] - mi[:, j, k]
    s = choice == 3  # the largest is w
    mw = m[s]
    q[s, 0] = mw[:, 2, 1] - mw[:, 1, 2]
    q[s, 1] = mw[:, 0, 2] - mw[:, 2, 0]
    q[s, 2] = mw[:, 1, 0] - mw[:, 0, 1]
    q[s, 3] = 1.0 + trace[s]
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _relative(r_up: np.ndarray, r_fo: np.ndarray, r_ha: np.ndarray) -> dict[str, np.ndarray]:
    mats = {
        "shoulder": r_up,
        "elbow": np.swapaxes(r_up, -1, -2) @ r_fo,
        "wrist": np.swapaxes(r_fo, -1, -2) @ r_ha,
    }
    out = {}
    for k, m in mats.items():
        flat = m.reshape(-1, 3, 3)
        q = quat_from_matrix(flat)
        out[k] = q.reshape(m.shape[:-2] + (4,))
    return out


def arm_joint_quaternions(
    motion: Motion, side: str, *, rig: ArmRig | None = None, pose: Pose | None = None
) -> dict[str, np.ndarray]:
    """Shoulder, elbow and wrist rotations of one arm in every frame.

    Returns
    -------
    dict of str to ndarray, shape (n_frames, 4)
        Scalar-last quaternions in side-frame anatomical coordinates (see the
        module notes), keyed by `ARM_JOINTS`.
    """
    rig = resolve_arm_rig(motion, side, rig, pose=pose)
    traj = arm_trajectory_from_motion(motion, side, rig=rig, pose=pose)
    rel = np.swapaxes(traj.thorax, -1, -2)[:, None] @ traj.segments  # thorax coords
    side_rel = mirror_rotations(rel, side)
    return _relative(side_rel[:, 0], side_rel[:, 1], side_rel[:, 2])


def arm_joint_quaternions_from_angles(v: np.ndarray) -> dict[str, np.ndarray]:
    """The same joint rotations for anatomical angles `v` of shape (..., 7)."""
    r_up, r_fo, r_ha = segment_rotations_from_arm_angles(v, "left")  # side frame
    return _relative(r_up, r_fo, r_ha)


def bone_axis(skeleton: Skeleton, joint: int) -> np.ndarray:
    """Unit rest direction of a joint's bone in its own frame (first child or End Site).

    Falls back to ``(0, 1, 0)`` for a joint with neither.
    """
    kids = skeleton.children(joint)
    if kids:
        off = skeleton.offsets[kids[0]]
    else:
        es = skeleton.end_sites_of(joint)
        off = es[0] if len(es) else np.array([0.0, 1.0, 0.0])
    n = np.linalg.norm(off)
    return off / n if n > 1e-12 else np.array([0.0, 1.0, 0.0])
