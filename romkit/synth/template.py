"""Synthetic arm angles on the skeleton of a real take (``romkit synth --skeleton TAKE``).

The take's calibration pose (`romkit.skeleton.calibration`: its rest pose, a T/A-pose
frame found in it, or the frame given with ``rest_frame`` / a rig file) is held by the
whole body as frame 0 of the new take; from frame 1 on, the arms take the synthetic
angles, set with `romkit.arm.write_angles.motion_with_arm_angles` on the take's arm rig (its
chains detected or given by the rig mapping, rest twist 0). Reading the new take with
the same rig mapping and ``rest_frame=0`` gives the angles back:
``arm_angles_from_motion(m, side, rig=arm_rig_from_motion(m, side, rig=RIG,
rest_frame=0))[1:]`` (the fitted rest twist is 0: the synthetic elbow bends in the
rig's flexion plane).
"""

from __future__ import annotations

import os

import numpy as np

from romkit.arm.take import arm_angles_from_motion, arm_rig_from_motion
from romkit.arm.write_angles import motion_with_arm_angles
from romkit.io.motion import Motion
from romkit.skeleton.calibration import calibration_from_motion
from romkit.skeleton.rigfile import RigMapping, load_rig

__all__ = ["motion_on_skeleton"]


def _calibration_frame(template: Motion, frame: int | None) -> Motion:
    """One frame of `template`: `frame`, or its rest pose (None)."""
    if frame is not None:
        return template[np.array([frame])]
    sk = template.skeleton
    q = np.zeros((1, sk.n_joints, 4))
    q[..., 3] = 1.0
    t = sk.offsets[template.translated_joints][None]
    return template[np.array([0])].replace(quaternions=q, translations=t)


def motion_on_skeleton(
    template: Motion,
    angles: dict[str, np.ndarray],
    frame_rate: float,
    *,
    rig: RigMapping | str | os.PathLike | dict | None = None,
    rest_frame: int | None = None,
) -> Motion:
    """A take of `template`'s body: its calibration pose, then the arms at `angles`.

    Parameters
    ----------
    template : Motion
        The take whose skeleton (and calibration pose) is used.
    angles : dict of str to ndarray, shape (n_frames, 7)
        ``"left"`` / ``"right"`` -> arm angles per frame, radians.
    frame_rate : float
        Frames per second of the new take.
    rig : RigMapping, path or dict, optional
        The arms' rig mapping (docs/rigs.md); detected by default.
    rest_frame : int, optional
        The template's calibration frame (wins over the rig file's).

    Returns
    -------
    Motion
        ``n_frames + 1`` frames: frame 0 the calibration pose, frames 1.. the angles.

    Raises
    ------
    ValueError
        If an arm of `angles` cannot be found in the template.
    """
    mapping = load_rig(rig)
    if rest_frame is None and mapping is not None:
        rest_frame = mapping.rest_frame
    cal = calibration_from_motion(template, rest_frame)
    n = {v.shape[0] for v in angles.values()}
    if len(n) != 1:
        raise ValueError(f"Expected every side's angles to have the same frames, got {n}")
    base = _calibration_frame(template, cal.frame)
    motion = base[np.zeros(n.pop() + 1, dtype=int)].replace(frame_time=1.0 / float(frame_rate))
    for side, v in angles.items():
        arm = arm_rig_from_motion(template, side, rig=mapping, calibration=cal, fit_twist=False)
        start = arm_angles_from_motion(base, side, rig=arm)
        motion = motion_with_arm_angles(motion, side, np.concatenate([start, v]), rig=arm)
    return motion
