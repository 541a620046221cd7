"""Generate `reach.bvh`: a small synthetic take made by romkit itself.

A CMU-like upper body and legs (offsets in centimetres, rest pose a T-pose,
character facing +Z, left = +X) whose arms move smoothly: the right arm reaches
forward and up while the elbow bends and the forearm turns, the left arm
swings. The motion is a sum of sinusoids with the amplitudes below, so the
joint angles of every frame are known in closed form (the ground truth is the
`ANGLES_DEG` functions). Run from the repository root:

    python mocap_samples/generate_reach.py

The output is deterministic; the test suite checks that the committed file
matches what this script writes.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from romkit.io import write_bvh
from romkit.skeleton import Motion, Skeleton
from romkit.io.rotations import quat_from_euler

N_FRAMES = 240
FRAME_TIME = 1.0 / 60.0

# name, parent, offset (cm), channels
JOINTS = [
    ("Hips", None, (0.0, 95.0, 0.0), "pos+ZXY"),
    ("Spine", "Hips", (0.0, 10.0, 0.0), "ZXY"),
    ("Chest", "Spine", (0.0, 25.0, 0.0), "ZXY"),
    ("Neck", "Chest", (0.0, 20.0, 0.0), "ZXY"),
    ("Head", "Neck", (0.0, 10.0, 0.0), "ZXY"),
    ("LeftCollar", "Chest", (3.0, 17.0, 0.0), "ZXY"),
    ("LeftArm", "LeftCollar", (16.0, 0.0, 0.0), "ZXY"),
    ("LeftForeArm", "LeftArm", (29.0, 0.0, 0.0), "ZXY"),
    ("LeftHand", "LeftForeArm", (26.0, 0.0, 0.0), "ZXY"),
    ("RightCollar", "Chest", (-3.0, 17.0, 0.0), "ZXY"),
    ("RightArm", "RightCollar", (-16.0, 0.0, 0.0), "ZXY"),
    ("RightForeArm", "RightArm", (-29.0, 0.0, 0.0), "ZXY"),
    ("RightHand", "RightForeArm", (-26.0, 0.0, 0.0), "ZXY"),
    ("LeftUpLeg", "Hips", (9.0, -5.0, 0.0), "ZXY"),
    ("LeftLeg", "LeftUpLeg", (0.0, -42.0, 0.0), "ZXY"),
    ("LeftFoot", "LeftLeg", (0.0, -41.0, 0.0), "ZXY"),
    ("RightUpLeg", "Hips", (-9.0, -5.0, 0.0), "ZXY"),
    ("RightLeg", "RightUpLeg", (0.0, -42.0, 0.0), "ZXY"),
    ("RightFoot", "RightLeg", (0.0, -41.0, 0.0), "ZXY"),
]
END_SITES = {
    "Head": (0.0, 18.0, 0.0),
    "LeftHand": (18.0, 0.0, 0.0),
    "RightHand": (-18.0, 0.0, 0.0),
    "LeftFoot": (0.0, -6.0, 14.0),
    "RightFoot": (0.0, -6.0, 14.0),
}


def angles_deg(t: np.ndarray) -> dict[str, np.ndarray]:
    """Ground-truth local Euler angles (Z, X, Y intrinsic, degrees) per animated joint."""
    s = 2 * np.pi * t / (N_FRAMES * FRAME_TIME)  # one cycle over the take
    z = np.zeros_like(t)
    return {
        # Channels Z, X, Y (intrinsic ZXY). From the T-pose the arms are lowered (Z),
        # turned about the bone (X) and swung forward (Y); the right elbow bends
        # between 5 and 75 degrees, the left between 5 and 35.
        "RightArm": np.stack([55 - 35 * np.sin(s), 20 * np.sin(2 * s), 35 + 25 * np.cos(s)], -1),
        "RightForeArm": np.stack([z, 10 * np.sin(s), 40 + 35 * np.sin(s + 1.0)], -1),
        "RightHand": np.stack([15 * np.sin(3 * s), 30 * np.sin(s), z], -1),
        "LeftArm": np.stack([-(65 + 10 * np.sin(s)), 10 * np.sin(s), 25 * np.sin(s)], -1),
        "LeftForeArm": np.stack([z, z, -(20 + 15 * np.sin(2 * s))], -1),
        "Spine": np.stack([3 * np.sin(s), 2 * np.sin(2 * s), 5 * np.sin(s)], -1),
    }


def make_motion() -> Motion:
    """The take as a `Motion` (metres)."""
    names = [j[0] for j in JOINTS]
    parents = [-1 if j[1] is None else names.index(j[1]) for j in JOINTS]
    offsets = np.array([j[2] for j in JOINTS]) * 0.01
    rot = ("Zrotation", "Xrotation", "Yrotation")
    pos = ("Xposition", "Yposition", "Zposition")
    channels = [pos + rot if c.startswith("pos") else rot for *_, c in JOINTS]
    es_par = [names.index(n) for n in END_SITES]
    es_off = np.array(list(END_SITES.values())) * 0.01
    sk = Skeleton(names, parents, offsets, channels, es_par, es_off)

    t = np.arange(N_FRAMES) * FRAME_TIME
    q = np.zeros((N_FRAMES, len(names), 4))
    q[..., 3] = 1.0
    for name, ang in angles_deg(t).items():
        q[:, names.index(name)] = quat_from_euler(ang, "ZXY", degrees=True)
    root = np.stack([0.02 * np.sin(2 * np.pi * t / 4), 0.95 + 0.01 * np.sin(np.pi * t), 0 * t], -1)
    return Motion(sk, FRAME_TIME, q, root[:, None, :], [0], unit="cm", scale=0.01)


def main(out: str | Path | None = None) -> Path:
    """Write the take; returns its path."""
    path = Path(out) if out else Path(__file__).with_name("reach.bvh")
    write_bvh(make_motion(), path, unit="cm")
    return path


if __name__ == "__main__":
    print(main(sys.argv[1] if len(sys.argv) > 1 else None))
