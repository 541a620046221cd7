"""result.bvh: the reach to a solved grasp, on the scene's body (see docs/blender.md)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from romkit.arm.anthropometry import anthropometric_shoulder
from romkit.arm.model import ArmModel
from romkit.arm.rig import arm_rig_from_skeleton
from romkit.arm.take import arm_angles_from_motion, resolve_arm_rig
from romkit.arm.write_angles import motion_with_arm_angles
from romkit.io.hierarchy import Skeleton
from romkit.io.kinematics import forward_kinematics
from romkit.io.motion import Motion
from romkit.skeleton.hands import find_fingers

__all__ = ["REACH_FRAMES", "RESULT_FPS", "body_skeleton", "grasp_motion", "pose_fingers"]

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

    Returns
    -------
    Skeleton
        Root ``Hips`` with position and rotation channels, every other joint with
        rotation channels only; End Sites at the head, the hands and the feet.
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
    return Skeleton(tuple(names), np.asarray(parents), np.array(offsets, dtype=float),
                    tuple(channels), np.asarray(end_parents),
                    np.array(end_offsets, dtype=float))  # fmt: skip


def _rest_motion(skeleton: Skeleton, n_frames: int) -> Motion:
    """`n_frames` of the rest pose, in metres."""
    q = np.zeros((n_frames, skeleton.n_joints, 4))
    q[..., 3] = 1.0
    trans = np.broadcast_to(skeleton.offsets[0], (n_frames, 1, 3)).copy()
    return Motion(skeleton, 1 / RESULT_FPS, q, trans, np.asarray([0]), unit="m", scale=1.0)


def grasp_motion(solution, n_frames: int = REACH_FRAMES) -> Motion:
    """A take reaching from rest to the winning grasp (smoothstep over `n_frames`).

    At `RESULT_FPS` frames per second. A skeleton body keeps its frame's pose and
    moves the solved arm from that frame's angles; an anthropometric body gets a
    minimal full body (`body_skeleton`) whose solved arm moves from hanging.

    Parameters
    ----------
    solution : SceneSolution
        A solved scene with a successful winner (``solution.best``).
    n_frames : int
        Frames of the take, the first at the start pose and the last at the grasp.

    Returns
    -------
    Motion
        The fingers posed too when the winner has a hand model.

    Raises
    ------
    ValueError
        If the scene has no successful grasp.
    """
    r = solution.best
    if not r.success:
        raise ValueError(f"No grasp to animate: {r.reason}")
    s = np.linspace(0.0, 1.0, n_frames)
    s = s * s * (3 - 2 * s)
    if solution.body_motion is not None:
        base = solution.body_motion[solution.scene.body.frame]
        rig = resolve_arm_rig(solution.body_motion, r.side, solution.scene.body.rig)
    else:
        arms = {side: x.arm for side, x in solution.results.items()}
        base = _rest_motion(body_skeleton(solution.scene.body.stature, arms), 1)
        rig = arm_rig_from_skeleton(base.skeleton, r.side)
    start = arm_angles_from_motion(base, r.side, rig=rig)[0]
    v = start + s[:, None] * (r.angles - start)
    frames = base[np.zeros(n_frames, dtype=int)]
    motion = motion_with_arm_angles(frames, r.side, v, rig=rig)
    hand = r.extra.get("hand") if r.extra else None
    if hand is not None:
        points = hand.forward(np.asarray(r.hand.finger_angles)[r.best]).points
        world = points @ r.poses.rotation[r.best].T + r.poses.position[r.best]
        motion = pose_fingers(motion, rig.chain.hand_joint, world, s)
    return motion.replace(frame_time=1 / RESULT_FPS)


def pose_fingers(motion: Motion, wrist: int, points: np.ndarray, s: np.ndarray) -> Motion:
    """Turn a skeleton's finger joints to the hand model's fingers over a take.

    Parameters
    ----------
    motion : Motion
        Its last frame holds the hand where the hand model's `points` are.
    wrist : int
        The hand joint; its finger chains are found with `find_fingers`.
    points : array-like, shape (5, 4, 3)
        The hand model's digit points (thumb first; `HandModel.forward`) in world
        coordinates, metres.
    s : array-like, shape (n_frames,)
        Share of the way from the take's finger rotations (0) to the hand model's (1).

    Returns
    -------
    Motion
        `motion` unchanged when the skeleton has no five finger chains below `wrist`;
        else with each digit's three joints turned, by the least rotation, so that at
        ``s = 1`` their bones point along the hand model's segments (lengths and the
        twist about each bone stay the skeleton's), slerped in between.
    """
    sk = motion.skeleton
    chains = find_fingers(sk, wrist)
    if chains is None:
        return motion
    last = motion[np.asarray([motion.n_frames - 1])]
    pose = forward_kinematics(last)
    assert pose.rotations is not None  # forward_kinematics computes them by default
    world = np.array(pose.rotations[0])  # (n_joints, 3, 3), updated down each digit
    local = Rotation.from_quat(last.quaternions[0]).as_matrix()
    q = motion.quaternions.copy()
    for chain, pts in zip(chains, np.asarray(points, dtype=float), strict=True):
        for k, (j, bone) in enumerate(zip(chain.joints, chain.bones, strict=True)):
            parent = world[sk.parents[j]]
            now = parent @ local[j]
            target = pts[k + 1] - pts[k]
            turn, _ = Rotation.align_vectors(target[None], (now @ bone)[None])
            world[j] = turn.as_matrix() @ now
            end = Rotation.from_matrix(parent.T @ world[j])
            key = Rotation.from_quat(np.stack([q[0, j], end.as_quat()]))
            q[:, j] = Slerp([0.0, 1.0], key)(np.clip(s, 0.0, 1.0)).as_quat()
    return motion.replace(quaternions=q)
