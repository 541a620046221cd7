"""Anatomical arm angles of a take: the arm's rig from a take, its trajectory and angles.

`romkit.arm.rig` builds an `ArmRig` from a skeleton's rest pose (its assumptions are
documented there and in docs/conventions.md); this module finds the arms of a take,
fits the rig's upper-arm twist to the take, and carries the rig along the take's
joint rotations to give each frame's thorax, joint centres, segment frames and angles.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace

import numpy as np

from romkit._lazy import lazy_exports
from romkit.arm.angles import arm_angles_from_segment_rotations, mirror_rotations
from romkit.arm.rig import ArmRig, arm_rig_from_skeleton
from romkit.io.kinematics import Pose, forward_kinematics
from romkit.io.motion import Motion
from romkit.skeleton.arms import ArmChain, find_arm
from romkit.skeleton.calibration import Calibration, calibration_from_motion
from romkit.skeleton.chunks import pose_chunks
from romkit.skeleton.rigfile import RigMapping, load_rig

__all__ = [
    "ArmRig",
    "ArmTrajectory",
    "arm_angles_from_motion",
    "arm_chains_from_motion",
    "arm_rig_from_motion",
    "arm_rig_from_skeleton",
    "arm_trajectory_from_motion",
    "resolve_arm_rig",
]


#: Elbow flexion (degrees) the 90th percentile of a take must reach before its
#: flexion plane is trusted to set the upper arm's twist.
MIN_FLEXION_FOR_TWIST = 30.0


def arm_chains_from_motion(
    motion: Motion,
    *,
    rig: RigMapping | str | os.PathLike | dict | None = None,
    calibration: Calibration | None = None,
) -> tuple[dict[str, ArmChain], dict[str, str]]:
    """Both arms' chains of a take, by side, and why a side has none.

    Parameters
    ----------
    motion : Motion
    rig : RigMapping, path or dict, optional
        A rig mapping (see `romkit.skeleton.rigfile`); sides it leaves out are
        detected.
    calibration : Calibration, optional
        By default `calibration_from_motion` with the rig's ``rest_frame``.

    Returns
    -------
    chains : dict of str to ArmChain
        ``"left"`` / ``"right"`` -> the arm's joints, for each side found.
    errors : dict of str to str
        Side -> why no arm was detected on it (sides the rig maps raise instead).

    Raises
    ------
    ValueError
        If a side the rig maps does not form an arm (naming the rig file).
    """
    mapping = load_rig(rig)
    if calibration is None:
        rest = mapping.rest_frame if mapping is not None else None
        calibration = calibration_from_motion(motion, rest)
    chains, errors = {}, {}
    for side in ("left", "right"):
        roles = mapping.side(side) if mapping is not None else None
        try:
            chains[side] = find_arm(
                motion.skeleton, side, mapping=roles, calibration=calibration, motion=motion
            )
        except ValueError as exc:
            if roles is not None:
                assert mapping is not None  # roles come from the mapping
                raise ValueError(f"{mapping.where()}: {exc}") from None
            errors[side] = str(exc)
    return chains, errors


def arm_rig_from_motion(
    motion: Motion,
    side: str,
    *,
    chain: ArmChain | None = None,
    fit_twist: bool = True,
    rig: RigMapping | str | os.PathLike | dict | None = None,
    rest_frame: int | None = None,
    calibration: Calibration | None = None,
    pose: Pose | None = None,
) -> ArmRig:
    """The `ArmRig` of one arm, with the upper arm's calibration twist fitted to the take.

    The elbow is a hinge: in the upper arm's frame the forearm moves in one plane,
    the flexion plane, whose normal is the flexion axis (the segment's x axis).
    Rest poses do not always hold the upper arm with zero internal rotation, so
    the twist about the upper arm's long axis is chosen to put the measured
    flexion plane's normal on that axis (the smallest eigenvector of the forearm
    directions' scatter across it), with the sign that makes the median elbow
    flexion positive. Takes whose elbow barely bends (90th percentile below
    `MIN_FLEXION_FOR_TWIST` degrees) keep the calibration-pose assumption.

    Parameters
    ----------
    motion : Motion
    side : {"left", "right"}
    chain : ArmChain, optional
        The arm's joints (wins over `rig`).
    fit_twist : bool
        Set to False to keep the calibration-pose assumption.
    rig : RigMapping, path or dict, optional
        A rig mapping file (see docs/rigs.md); by default the arms are detected.
    rest_frame : int, optional
        The calibration frame (wins over the rig file's ``rest_frame``); by default
        the rest pose, or a T/A-pose frame of the take if the rest pose is
        bone-aligned (see `romkit.skeleton.calibration`).
    calibration : Calibration, optional
        An already computed calibration (wins over `rest_frame`).
    pose : Pose, optional
        The take's forward kinematics with rotations, if already computed.
    """
    mapping = load_rig(rig)
    if rest_frame is None and mapping is not None:
        rest_frame = mapping.rest_frame
    if calibration is None:
        calibration = calibration_from_motion(motion, rest_frame, pose=pose)
    if chain is None:
        chains, errors = arm_chains_from_motion(motion, rig=mapping, calibration=calibration)
        if side not in chains:
            raise ValueError(errors.get(side, f"No {side} arm found"))
        chain = chains[side]
        other = chains.get("right" if side == "left" else "left")
    else:
        other = None
    rig_ = arm_rig_from_skeleton(
        motion.skeleton, side, chain=chain, calibration=calibration, other=other
    )
    rig_ = replace(rig_, calibration=calibration)
    if not fit_twist or motion.n_frames < 3:
        return rig_
    # One FK shared by both passes for a take of one chunk; a longer take in chunks.
    u = np.concatenate(
        [_forearm_in_upper_arm(m, side, rig_, p) for m, p in pose_chunks(motion, pose)]
    )
    flexion = np.degrees(np.arccos(np.clip(-u[:, 1], -1.0, 1.0)))
    if np.percentile(flexion, 90) < MIN_FLEXION_FOR_TWIST:
        return rig_
    xz = u[:, [0, 2]]
    _, vec = np.linalg.eigh(xz.T @ xz)
    e = vec[:, 0]
    cands = []
    for alpha in (np.arctan2(-e[1], e[0]), np.arctan2(e[1], -e[0])):
        cand = arm_rig_from_skeleton(
            motion.skeleton, side, chain=chain, twist=alpha, calibration=calibration, other=other
        )
        cands.append(replace(cand, calibration=calibration))
    v3 = np.concatenate(
        [
            np.stack([arm_angles_from_motion(m, side, rig=c, pose=p)[:, 3] for c in cands], 1)
            for m, p in pose_chunks(motion, pose)
        ]
    )
    med = np.median(v3, axis=0)
    return cands[1] if med[1] > med[0] else cands[0]


def _forearm_in_upper_arm(motion: Motion, side: str, rig: ArmRig, pose: Pose) -> np.ndarray:
    """Unit forearm directions in the upper arm's side-frame coordinates, (n_frames, 3)."""
    traj = arm_trajectory_from_motion(motion, side, rig=rig, pose=pose)
    rel = np.swapaxes(traj.thorax, -1, -2) @ traj.segments[:, 0]
    ru = mirror_rotations(rel, side)  # upper arm in side-frame coordinates
    fore = np.einsum("fji,fj->fi", traj.thorax, traj.wrist - traj.elbow)
    fore *= np.array([1.0 if side == "left" else -1.0, 1.0, 1.0])
    return np.einsum("fji,fj->fi", ru, fore / np.linalg.norm(fore, axis=-1, keepdims=True))


def resolve_arm_rig(
    motion: Motion,
    side: str,
    rig: ArmRig | RigMapping | str | os.PathLike | dict | None = None,
    *,
    pose: Pose | None = None,
    calibration: Calibration | None = None,
) -> ArmRig:
    """`rig` itself if it is an `ArmRig`, otherwise `arm_rig_from_motion` with that mapping.

    Parameters
    ----------
    motion : Motion
    side : {"left", "right"}
    rig : ArmRig, RigMapping, path or dict, optional
        An `ArmRig` (returned as is), or a rig mapping (file) for
        `arm_rig_from_motion`; by default the arm is detected.
    pose : Pose, optional
        The take's forward kinematics with rotations, if already computed.
    calibration : Calibration, optional
        The take's calibration, if already computed (`calibration_from_motion`).

    Returns
    -------
    ArmRig
    """
    if isinstance(rig, ArmRig):
        return rig
    return arm_rig_from_motion(motion, side, rig=rig, pose=pose, calibration=calibration)


@dataclass(frozen=True)
class ArmTrajectory:
    """An arm over the frames of a take, in world coordinates.

    Attributes
    ----------
    thorax : ndarray, shape (n_frames, 3, 3)
        Thorax frame (columns left, up, forward).
    shoulder, elbow, wrist, hand_end : ndarray, shape (n_frames, 3)
        Joint centres; `hand_end` is the wrist plus the hand length along the hand.
    segments : ndarray, shape (n_frames, 3, 3, 3)
        World frames of upper arm, forearm and hand (axis 1).
    """

    thorax: np.ndarray
    shoulder: np.ndarray
    elbow: np.ndarray
    wrist: np.ndarray
    hand_end: np.ndarray
    segments: np.ndarray


def arm_trajectory_from_motion(
    motion: Motion,
    side: str,
    *,
    rig: ArmRig | RigMapping | str | os.PathLike | None = None,
    pose: Pose | None = None,
) -> ArmTrajectory:
    """Thorax frame, joint centres and segment frames of an arm in every frame."""
    rig = arm_rig_from_skeleton(motion.skeleton, side) if rig is None else rig
    rig = resolve_arm_rig(motion, side, rig)
    pose = forward_kinematics(motion) if pose is None else pose
    c = rig.chain
    R = pose.rotations
    if R is None:
        raise ValueError("Expected `pose` with rotations (forward_kinematics(rotations=True))")
    thorax = R[:, c.thorax] @ rig.thorax_local
    joints = (c.shoulder, c.elbow, c.hand_joint)
    segments = np.stack([R[:, j] @ rig.segment_local[k] for k, j in enumerate(joints)], axis=1)
    p = pose.positions
    wrist = np.ascontiguousarray(p[:, c.wrist])
    hand_end = wrist - rig.lengths[2] * segments[:, 2, :, 1]
    return ArmTrajectory(
        thorax,
        np.ascontiguousarray(p[:, c.shoulder]),
        np.ascontiguousarray(p[:, c.elbow]),
        wrist,
        hand_end,
        segments,
    )


def arm_angles_from_motion(
    motion: Motion,
    side: str,
    *,
    rig: ArmRig | RigMapping | str | os.PathLike | dict | None = None,
    pose: Pose | None = None,
) -> np.ndarray:
    """The 7 anatomical angles of one arm in every frame of a take.

    Parameters
    ----------
    motion : Motion
    side : {"left", "right"}
    rig : ArmRig, RigMapping or path, optional
        An `ArmRig`, or a rig mapping (file) for `arm_rig_from_motion`; by
        default `arm_rig_from_motion` detects the arm.
    pose : Pose, optional
        The take's forward kinematics, if already computed.

    Returns
    -------
    ndarray, shape (n_frames, 7)
        v0..v6 in radians (see `romkit.arm.angles`). Twist stored in the elbow or
        in the wrist joint counts as pronation either way.
    """
    rig = resolve_arm_rig(motion, side, rig, pose=pose)
    traj = arm_trajectory_from_motion(motion, side, rig=rig, pose=pose)
    rel = np.swapaxes(traj.thorax, -1, -2)[:, None] @ traj.segments  # (F, 3, 3, 3)
    return arm_angles_from_segment_rotations(rel[:, 0], rel[:, 1], rel[:, 2], side)


# Moved out (issue 15): resolve with a DeprecationWarning until romkit 0.3.
_MOVED = {
    "arm_model_from_motion": "romkit.arm.model",
    "local_rotations_from_arm_angles": "romkit.arm.write_angles",
    "motion_with_arm_angles": "romkit.arm.write_angles",
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), {}, _MOVED)
