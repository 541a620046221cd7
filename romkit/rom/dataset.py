"""Gathering the samples a ROM model is fitted on, take by take.

A take's contribution is computed independently of the others (so many files can
be processed in parallel and merged), as a `TakeSamples`: per side, the 7 arm
angles and the shoulder, elbow and wrist rotations of every frame used, after
dropping inserted T-pose frames.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field

import numpy as np

from romkit.arm.rig import ArmRig
from romkit.arm.take import arm_angles_from_motion, arm_chains_from_motion, arm_rig_from_motion
from romkit.io.kinematics import Pose, forward_kinematics
from romkit.io.motion import Motion
from romkit.rom.features import ARM_JOINTS, arm_joint_quaternions, bone_axis
from romkit.rom.takes import inserted_tpose_frames
from romkit.skeleton.calibration import Calibration, calibration_from_motion
from romkit.skeleton.chunks import pose_chunks, shares_one_fk
from romkit.skeleton.rigfile import load_rig

__all__ = ["TakeSamples", "merge_samples", "samples_from_file", "samples_from_motion"]


@dataclass
class TakeSamples:
    """What one or more takes contribute to a fit.

    Attributes
    ----------
    sources : list of dict
        Per take: ``path``, ``frames`` (total), ``used`` (frames used per side),
        ``dropped`` (inserted T-pose frames), ``sides``, ``joints`` (role -> joint name).
    angles : ndarray, shape (n, 7)
        Arm angles of every frame used, both sides pooled (radians).
    joints : dict of str to ndarray, shape (n, 4)
        Side-frame anatomical rotations of `ARM_JOINTS`, aligned with `angles`.
    notes : list of str
        Things worth telling the user (dropped frames, missing arms).
    axes : dict of str to ndarray, shape (3,)
        Bone axes of joints other than `ARM_JOINTS` (whose axis is the distal axis).
    swivel : tuple of ndarray, optional
        ``(X (m, 12), phi (m,))`` of `romkit.rom.swivel_data` when asked for.
    rigs : dict of str to ArmRig
        Of one take: the rig of each arm used (its twist fitted to the frames used), for
        more stages on the same take (the swivel data); empty after `merge_samples`.
    """

    sources: list[dict] = field(default_factory=list)
    angles: np.ndarray = field(default_factory=lambda: np.zeros((0, 7)))
    joints: dict[str, np.ndarray] = field(
        default_factory=lambda: {k: np.zeros((0, 4)) for k in ARM_JOINTS}
    )
    notes: list[str] = field(default_factory=list)
    axes: dict[str, np.ndarray] = field(default_factory=dict)
    swivel: tuple[np.ndarray, np.ndarray] | None = None
    rigs: dict[str, ArmRig] = field(default_factory=dict)

    @property
    def n_samples(self) -> int:
        """Number of arm samples (frames x sides)."""
        return self.angles.shape[0]


def samples_from_motion(
    motion: Motion,
    sides: tuple[str, ...] = ("left", "right"),
    *,
    drop_tpose: bool = True,
    extra_joints: tuple[str, ...] = (),
    rig=None,
    calibration: Calibration | None = None,
    pose: Pose | None = None,
) -> TakeSamples:
    """The samples of one take.

    Parameters
    ----------
    motion : Motion
    sides : tuple of str
        Arms to use; a side the skeleton has no arm for is skipped with a note.
    drop_tpose : bool
        Drop inserted T-pose frames (see `inserted_tpose_frames`).
    extra_joints : tuple of str
        Skeleton joints to fit too, by name: their local rotation relative to the
        rest pose, with the bone axis along their first child (see `bone_axis`).
        Their axes are in ``TakeSamples.axes``.
    rig : RigMapping or path, optional
        A rig mapping file (docs/rigs.md); by default the arms are detected.
    calibration : Calibration, optional
        The take's calibration, if already computed (`calibration_from_motion` with the
        rig's ``rest_frame``).
    pose : Pose, optional
        The whole take's forward kinematics with rotations and End Sites, if already
        computed.

    Notes
    -----
    The forward kinematics of a take that `shares_one_fk` is computed once (or given)
    and shared by the calibration, the rest-twist fit, the angles and the joint
    rotations; a longer take's is computed in chunks of frames by each stage (memory
    bounded whatever the take's length).
    """
    name = motion.source or "<motion>"
    mapping = load_rig(rig)
    notes = []
    dropped = inserted_tpose_frames(motion) if drop_tpose else []
    # inserted frames are the first and/or the last: the frames used are a slice (a view)
    keep = slice(1 if 0 in dropped else 0, motion.n_frames - (motion.n_frames - 1 in dropped))
    if dropped:
        notes.append(f"{name}: dropped inserted T-pose frame(s) {dropped}")
    used_motion = motion[keep]
    full, pose = pose, None
    if full is None and shares_one_fk(motion):  # one FK, shared by every stage
        full = forward_kinematics(motion, end_sites=True)
    if full is not None:
        assert full.rotations is not None  # forward_kinematics computes them by default
        pose = full[keep]
    # else each stage runs over chunks of frames (`pose_chunks`): bounded memory
    rest = mapping.rest_frame if mapping is not None else None
    if calibration is None:
        calibration = calibration_from_motion(motion, rest, pose=full)
    chains, errors = arm_chains_from_motion(motion, rig=mapping, calibration=calibration)
    arm_sides = [side for side in sides if side in chains]
    n_rows = used_motion.n_frames * len(arm_sides)  # filled in place: no concatenated copies
    angles = np.empty((n_rows, 7))
    joints = {k: np.empty((n_rows, 4)) for k in ARM_JOINTS}
    roles: dict[str, dict[str, str | None]] = {}
    used = {}
    rigs = {}
    row = 0
    for side in sides:
        if side not in chains:
            notes.append(f"{name}: no {side} arm used ({errors.get(side)})")
            continue
        arm_rig = arm_rig_from_motion(
            used_motion, side, chain=chains[side], calibration=calibration, pose=pose
        )
        for m, p in pose_chunks(used_motion, pose):
            rows = slice(row, row + m.n_frames)
            angles[rows] = arm_angles_from_motion(m, side, rig=arm_rig, pose=p)
            for k, q in arm_joint_quaternions(m, side, rig=arm_rig, pose=p).items():
                joints[k][rows] = q
            row += m.n_frames
        roles[side] = arm_rig.chain.names(motion.skeleton)
        used[side] = used_motion.n_frames
        rigs[side] = arm_rig
    axes = {}
    for jname in extra_joints:
        if jname not in motion.skeleton:
            notes.append(f"{name}: no joint named {jname!r}, not fitted")
            continue
        j = motion.skeleton.index(jname)
        joints[jname] = np.asarray(used_motion.joint_quaternions(j), dtype=float)
        axes[jname] = bone_axis(motion.skeleton, j)
    src = {
        "path": name,
        "frames": motion.n_frames,
        "used": used,
        "dropped": [int(f) for f in dropped],
        "sides": list(used),
        "joints": roles,
    }
    return TakeSamples([src], angles, joints, notes, axes, rigs=rigs)


def samples_from_file(
    path: str | os.PathLike,
    sides: tuple[str, ...] = ("left", "right"),
    *,
    strict: bool = False,
    drop_tpose: bool = True,
    extra_joints: tuple[str, ...] = (),
    rig=None,
    swivel: bool = False,
) -> TakeSamples:
    """Read a take (BVH or AMC) and gather its samples; runs in a worker process.

    With `swivel`, also the swivel density's training data of the arms used
    (`romkit.rom.swivel_data.swivel_samples_from_motion`).
    """
    from romkit.io.reader import read_motion

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        motion = read_motion(path, strict=strict)
    mapping = load_rig(rig)
    # one FK (of a take not too long) and one calibration scan for the samples and the
    # swivel data
    full = forward_kinematics(motion, end_sites=True) if shares_one_fk(motion) else None
    rest = mapping.rest_frame if mapping is not None else None
    calibration = calibration_from_motion(motion, rest, pose=full)
    samples = samples_from_motion(
        motion,
        sides,
        drop_tpose=drop_tpose,
        extra_joints=extra_joints,
        rig=mapping,
        calibration=calibration,
        pose=full,
    )
    samples.notes[:0] = [f"{path}: {w.message}" for w in caught]
    if swivel:
        from romkit.rom.swivel_data import swivel_samples_from_motion

        used = tuple(samples.sources[0]["sides"]) if samples.sources else ()
        # the samples' rigs and dropped frames: neither twist fit nor T-pose scan again
        samples.swivel = swivel_samples_from_motion(
            motion, used, rig=mapping, calibration=calibration, pose=full, rigs=samples.rigs,
            dropped=samples.sources[0]["dropped"] if samples.sources and drop_tpose else None,
        )  # fmt: skip
    return samples


def merge_samples(parts: list[TakeSamples]) -> TakeSamples:
    """Concatenate the samples of several takes (the reduce step)."""
    if not parts:
        return TakeSamples()
    keys = list(dict.fromkeys(k for p in parts for k in p.joints))
    return TakeSamples(
        [s for p in parts for s in p.sources],
        np.concatenate([p.angles for p in parts]),
        {k: np.concatenate([p.joints[k] for p in parts if k in p.joints]) for k in keys},
        [n for p in parts for n in p.notes],
        {k: a for p in parts for k, a in p.axes.items()},
    )
