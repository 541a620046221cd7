"""result.bvh: the reach to a solved grasp, on the scene's body (see docs/blender.md)."""

from __future__ import annotations

import numpy as np

from romkit.arm.model import ArmModel
from romkit.arm.take import arm_angles_from_motion, arm_rig_from_skeleton, motion_with_arm_angles
from romkit.grasp.scene import anthropometric_shoulder
from romkit.skeleton.model import Skeleton
from romkit.skeleton.motion import Motion

__all__ = ["REACH_FRAMES", "RESULT_FPS", "body_skeleton", "grasp_motion"]

#: Frame rate of result.bvh: Blender's default, so the reach plays in real time there.
RESULT_FPS = 24
#: Frames of the reach from rest to the grasp in result.bvh (one second).
REACH_FRAMES = RESULT_FPS


#: Body proportions of the anthropometric result skeleton, fractions of stature
#: (Drillis & Contini 1966, rounded): hip joint height, half the hip width, chest
#: (thorax joint) below the shoulders, neck above them, ankle height.
_HIP_HEIGHT, _HIP_HALF_WIDTH, _CHEST_DROP, _NECK, _ANKLE = 0.530, 0.052, 0.100, 0.052, 0.039


def body_skeleton(stature: float, arms: dict[str, ArmModel]) -> Skeleton:
    """A minimal full body for an anthropometric scene: pelvis, spine, head, arms, legs.

    In metres, the world frame of `anthropometric_shoulder` (Y up, facing +Z, left
    +X, feet on the floor), so its rest pose stands upright with the arms hanging:
    the anatomical zero posture. Every rotation channel is ZXY like CMU's BVH files.

    Parameters
    ----------
    stature : float
        Metres.
    arms : dict of str to ArmModel
        The arm of each side (``"left"``, ``"right"``); a side not given gets the
        mirror image of the other.
    """
    h = float(stature)
    some = next(iter(arms.values()))
    rot = ("Zrotation", "Xrotation", "Yrotation")
    pos = ("Xposition", "Yposition", "Zposition")
    names = ["Hips", "Spine", "Chest", "Neck", "Head"]
    parents = [-1, 0, 1, 2, 3]
    chest_y = anthropometric_shoulder(h, "left")[1] - _CHEST_DROP * h
    offsets = [
        [0, _HIP_HEIGHT * h, 0],
        [0, 0.5 * (chest_y - _HIP_HEIGHT * h), 0],
        [0, 0.5 * (chest_y - _HIP_HEIGHT * h), 0],
        [0, (_CHEST_DROP + _NECK) * h, 0],
        [0, 0.05 * h, 0],
    ]
    end_parents, end_offsets = [4], [[0, h - offsets[0][1] - sum(o[1] for o in offsets[1:]), 0]]
    for side in ("left", "right"):
        arm = arms.get(side) or some
        sign = 1.0 if side == "left" else -1.0
        l1, l2, l3 = arm.lengths
        sh = anthropometric_shoulder(h, side) if side not in arms else arm.shoulder
        name = side.capitalize()
        k = len(names)
        names += [f"{name}Arm", f"{name}ForeArm", f"{name}Hand"]
        parents += [2, k, k + 1]
        offsets += [[sh[0], sh[1] - chest_y, sh[2]], [0, -l1, 0], [0, -l2, 0]]
        end_parents.append(k + 2)
        end_offsets.append([0, -l3, 0])
        k = len(names)
        names += [f"{name}UpLeg", f"{name}Leg", f"{name}Foot"]
        parents += [0, k, k + 1]
        shank = 0.5 * (_HIP_HEIGHT - _ANKLE) * h
        offsets += [[sign * _HIP_HALF_WIDTH * h, 0, 0], [0, -shank, 0], [0, -shank, 0]]
        end_parents.append(k + 2)
        end_offsets.append([0, -_ANKLE * h, 0.13 * h])
    channels = [pos + rot] + [rot] * (len(names) - 1)
    return Skeleton(names, parents, np.array(offsets, dtype=float), channels, end_parents,
                    np.array(end_offsets, dtype=float))  # fmt: skip


def _rest_motion(skeleton: Skeleton, n_frames: int) -> Motion:
    """`n_frames` of the rest pose, in metres."""
    q = np.zeros((n_frames, skeleton.n_joints, 4))
    q[..., 3] = 1.0
    trans = np.broadcast_to(skeleton.offsets[0], (n_frames, 1, 3)).copy()
    return Motion(skeleton, 1 / RESULT_FPS, q, trans, [0], unit="m", scale=1.0)


def grasp_motion(solution, n_frames: int = REACH_FRAMES) -> Motion:
    """A take reaching from rest to the winning grasp (smoothstep over `n_frames`).

    At `RESULT_FPS` frames per second. A skeleton body keeps its frame's pose and
    moves the solved arm from that frame's angles; an anthropometric body gets a
    minimal full body (`body_skeleton`) whose solved arm moves from hanging.
    """
    r = solution.best
    if not r.success:
        raise ValueError(f"No grasp to animate: {r.reason}")
    s = np.linspace(0.0, 1.0, n_frames)
    s = s * s * (3 - 2 * s)
    if solution.body_motion is not None:
        base = solution.body_motion[solution.scene.body.frame]
    else:
        arms = {side: x.arm for side, x in solution.results.items()}
        base = _rest_motion(body_skeleton(solution.scene.body.stature, arms), 1)
    rig = arm_rig_from_skeleton(base.skeleton, r.side)
    start = arm_angles_from_motion(base, r.side, rig=rig)[0]
    v = start + s[:, None] * (r.angles - start)
    frames = base[np.zeros(n_frames, dtype=int)]
    return motion_with_arm_angles(frames, r.side, v, rig=rig).replace(frame_time=1 / RESULT_FPS)
