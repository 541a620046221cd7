"""Training data of the pose-conditioned swivel density, from a take.

For each arm of a take: the wrist pose of every frame in the shoulder's side frame
(`romkit.rom.conditional.pose_features`) and the recorded swivel angle, the frames whose
elbow is within `MIN_RADIUS` of the shoulder-wrist axis left out (there the swivel
angle is ill-defined), and CMU's inserted T-pose frame dropped.
"""

from __future__ import annotations

import numpy as np

from romkit.arm.rig import ArmRig
from romkit.arm.swivel_cost import pose_features
from romkit.arm.take import resolve_arm_rig
from romkit.io.kinematics import Pose
from romkit.io.motion import Motion
from romkit.posture.swivel_predict import recorded_swivel
from romkit.rom.takes import inserted_tpose_frames
from romkit.skeleton import chunks
from romkit.skeleton.calibration import Calibration

__all__ = ["MIN_RADIUS", "swivel_samples_from_motion"]

#: Frames whose recorded elbow is closer than this to the shoulder-wrist axis (metres)
#: are not used.
MIN_RADIUS = 0.05


def swivel_samples_from_motion(
    motion: Motion,
    sides: tuple[str, ...] = ("left", "right"),
    *,
    rig=None,
    calibration: Calibration | None = None,
    pose: Pose | None = None,
    rigs: dict[str, ArmRig] | None = None,
    dropped: list[int] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Pose features and swivel angles of a take's arms, both sides pooled.

    Parameters
    ----------
    motion : Motion
    sides : tuple of str
    rig : ArmRig, RigMapping or path, optional
    calibration : Calibration, optional
        The take's calibration, if already computed (`calibration_from_motion`).
    pose : Pose, optional
        The whole take's forward kinematics with rotations, if already computed: then
        the frames are one chunk with it.
    rigs : dict of str to ArmRig, optional
        Already fitted rigs per side (``TakeSamples.rigs``); they win over `rig`.
    dropped : list of int, optional
        The take's inserted T-pose frames, if already found (`inserted_tpose_frames`).

    Returns
    -------
    X : ndarray, shape (n, 12)
    phi : ndarray, shape (n,)
        Radians.
    """
    dropped = inserted_tpose_frames(motion) if dropped is None else dropped
    keep = np.setdiff1d(np.arange(motion.n_frames), dropped)
    X = np.empty((keep.size * len(sides), 12))  # filled in place: no concatenated copy
    phi = np.empty(X.shape[0])
    n = 0
    for side in sides:
        if not keep.size:
            break
        arm_rig = (rigs or {}).get(side) or resolve_arm_rig(
            motion, side, rig, calibration=calibration, pose=pose
        )
        # chunks of frames, each placed by the same reference frame: only the features
        # and angles are kept, never the whole take's recorded swivel
        step = keep.size if pose is not None else chunks.FRAME_CHUNK
        for start in range(0, keep.size, max(step, 1)):
            part = keep[start : start + step]
            rec = recorded_swivel(
                motion, side, part, reference_frame=int(keep[0]), rig=arm_rig, pose=pose
            )
            ok = rec.radius >= MIN_RADIUS
            arm = rec.arm
            k = int(ok.sum())
            X[n : n + k] = pose_features(
                arm.points_to_side(rec.pose.position[ok]),
                arm.rotations_to_side(rec.pose.rotation[ok]),
                arm.reach,
            )
            phi[n : n + k] = rec.phi[ok]
            n += k
    return X[:n], phi[:n]
