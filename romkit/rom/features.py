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
from scipy.spatial.transform import Rotation

from romkit.arm.angles import mirror_rotations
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
]

#: The arm joints a ROM model learns, proximal first.
ARM_JOINTS = ("shoulder", "elbow", "wrist")
#: Long axis of every arm segment in its anatomical frame.
DISTAL_AXIS = np.array([0.0, -1.0, 0.0])


def _relative(r_up: np.ndarray, r_fo: np.ndarray, r_ha: np.ndarray) -> dict[str, np.ndarray]:
    mats = {
        "shoulder": r_up,
        "elbow": np.swapaxes(r_up, -1, -2) @ r_fo,
        "wrist": np.swapaxes(r_fo, -1, -2) @ r_ha,
    }
    # one conversion for the three joints (most of its cost is per call, not per matrix)
    flat = np.concatenate([m.reshape(-1, 3, 3) for m in mats.values()])
    # scipy 1.15 and older have no empty Rotation: no frames give no quaternions
    q = Rotation.from_matrix(flat).as_quat() if len(flat) else np.zeros((0, 4))
    return {
        k: part.reshape(m.shape[:-2] + (4,))
        for (k, m), part in zip(mats.items(), np.split(q, 3), strict=True)
    }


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
    """The same joint rotations for anatomical angles `v` of shape (..., 7).

    Each joint's rotation is a product of elementary rotations of its angles (side
    frame, `romkit.arm.angles.segment_rotations_from_arm_angles`): shoulder
    ``Rx(-v0) Rz(v1) Ry(-v2)``, elbow ``Rx(-v3) Ry(-v4)``, wrist ``Rx(-v6) Rz(-v5)``.
    Their quaternions are multiplied out in closed form from the half angles (a few
    elementwise products, ~8x faster than the matrices and `Rotation.from_matrix`, which
    is what the naturalness cost evaluates in every step of the swivel search); a test
    pins them to scipy's. Same rotations as `arm_joint_quaternions` (``q`` or ``-q``).

    Returns
    -------
    dict of str to ndarray, shape (..., 4)
        Scalar-last quaternions keyed by `ARM_JOINTS`.
    """
    v = np.asarray(v, dtype=float)
    if v.shape[-1:] != (7,):
        raise ValueError(f"Expected `v` to have shape (..., 7), got {v.shape}")
    c, s = np.cos(0.5 * v), np.sin(0.5 * v)
    # scalar-last elementary quaternions: about x (s, 0, 0, c), y (0, s, 0, c), z (0, 0, s, c)
    # shoulder: qx(-v0) qz(v1) = (sa cb, -sa sb, ca sb, ca cb), then times qy(-v2)
    sa, ca, sb, cb, sg, cg = -s[..., 0], c[..., 0], s[..., 1], c[..., 1], -s[..., 2], c[..., 2]
    x, y, z, w = sa * cb, -sa * sb, ca * sb, ca * cb
    shoulder = np.stack([x * cg - z * sg, y * cg + w * sg, z * cg + x * sg, w * cg - y * sg], -1)
    # elbow: qx(-v3) qy(-v4) = (sa cg, ca sg, sa sg, ca cg)
    sa, ca, sg, cg = -s[..., 3], c[..., 3], -s[..., 4], c[..., 4]
    elbow = np.stack([sa * cg, ca * sg, sa * sg, ca * cg], -1)
    # wrist: qx(-v6) qz(-v5) = (sa cb, -sa sb, ca sb, ca cb)
    sa, ca, sb, cb = -s[..., 6], c[..., 6], -s[..., 5], c[..., 5]
    wrist = np.stack([sa * cb, -sa * sb, ca * sb, ca * cb], -1)
    return {"shoulder": shoulder, "elbow": elbow, "wrist": wrist}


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
