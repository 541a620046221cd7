"""The CMU-like body of synthetic takes.

A reduced CMU (cgspeed BVH) hierarchy with CMU joint names: pelvis ``Hips``
(position and rotation channels), trunk ``LowerBack``, ``Spine``, ``Spine1``
(the thorax the arms hang from), ``Neck``, ``Head``; per side the clavicle
``LeftShoulder``, humerus ``LeftArm``, ``LeftForeArm``, ``LeftHand`` (with an End
Site at the fingertips) and the leg ``LeftUpLeg``, ``LeftLeg``, ``LeftFoot``. Rotation
channels ``Zrotation Yrotation Xrotation`` as in CMU files. Proportions of a
1.75 m adult, offsets stored in metres (written in centimetres). The rest pose is
a T-pose with the palms down, character facing +Z, its left along +X, so the
rest arm is v = (0, 90 deg, 0, 0, 0, 0, 0) in romkit's anatomical angles.
"""

from __future__ import annotations

import numpy as np

from romkit.io.hierarchy import Skeleton
from romkit.io.motion import Motion

__all__ = ["HIPS_HEIGHT", "rest_motion", "synthetic_skeleton"]

#: Height of the hips joint above the floor, metres.
HIPS_HEIGHT = 0.95

_ROT = ("Zrotation", "Yrotation", "Xrotation")
_POS = ("Xposition", "Yposition", "Zposition")

# name, parent, offset (cm); the root also has position channels.
_JOINTS = [
    ("Hips", None, (0.0, 95.0, 0.0)),
    ("LeftUpLeg", "Hips", (9.0, -5.0, 0.0)),
    ("LeftLeg", "LeftUpLeg", (0.0, -42.0, 0.0)),
    ("LeftFoot", "LeftLeg", (0.0, -41.0, 0.0)),
    ("RightUpLeg", "Hips", (-9.0, -5.0, 0.0)),
    ("RightLeg", "RightUpLeg", (0.0, -42.0, 0.0)),
    ("RightFoot", "RightLeg", (0.0, -41.0, 0.0)),
    ("LowerBack", "Hips", (0.0, 10.0, 0.0)),
    ("Spine", "LowerBack", (0.0, 12.0, 0.0)),
    ("Spine1", "Spine", (0.0, 13.0, 0.0)),
    ("Neck", "Spine1", (0.0, 20.0, 0.0)),
    ("Head", "Neck", (0.0, 10.0, 0.0)),
    ("LeftShoulder", "Spine1", (3.0, 17.0, 0.0)),
    ("LeftArm", "LeftShoulder", (16.0, 0.0, 0.0)),
    ("LeftForeArm", "LeftArm", (29.0, 0.0, 0.0)),
    ("LeftHand", "LeftForeArm", (26.0, 0.0, 0.0)),
    ("RightShoulder", "Spine1", (-3.0, 17.0, 0.0)),
    ("RightArm", "RightShoulder", (-16.0, 0.0, 0.0)),
    ("RightForeArm", "RightArm", (-29.0, 0.0, 0.0)),
    ("RightHand", "RightForeArm", (-26.0, 0.0, 0.0)),
]
_END_SITES = {
    "LeftFoot": (0.0, -6.0, 14.0),
    "RightFoot": (0.0, -6.0, 14.0),
    "Head": (0.0, 18.0, 0.0),
    "LeftHand": (18.0, 0.0, 0.0),
    "RightHand": (-18.0, 0.0, 0.0),
}


def synthetic_skeleton() -> Skeleton:
    """The CMU-like skeleton of synthetic takes (offsets in metres)."""
    names = [j[0] for j in _JOINTS]
    parents = [-1 if p is None else names.index(p) for _, p, _ in _JOINTS]
    offsets = np.array([o for *_, o in _JOINTS]) * 0.01
    channels = [(_POS + _ROT) if p is None else _ROT for _, p, _ in _JOINTS]
    es_parents = [names.index(n) for n in _END_SITES]
    es_offsets = np.array(list(_END_SITES.values())) * 0.01
    return Skeleton(
        tuple(names), np.array(parents), offsets, tuple(channels), np.array(es_parents), es_offsets
    )


def rest_motion(n_frames: int, frame_rate: float, skeleton: Skeleton | None = None) -> Motion:
    """A take that holds the rest pose, hips at `HIPS_HEIGHT`, file unit cm.

    Parameters
    ----------
    n_frames : int
    frame_rate : float
        Frames per second.
    skeleton : Skeleton, optional
        `synthetic_skeleton()` by default.

    Returns
    -------
    Motion
        Identity local rotations, shape (n_frames, n_joints, 4); the root
        translated to its rest offset.
    """
    sk = synthetic_skeleton() if skeleton is None else skeleton
    q = np.zeros((int(n_frames), sk.n_joints, 4))
    q[..., 3] = 1.0
    root = int(sk.roots[0])
    t = np.broadcast_to(sk.offsets[root], (int(n_frames), 1, 3)).copy()
    return Motion(sk, 1.0 / float(frame_rate), q, t, np.array([root]), unit="cm", scale=0.01)
