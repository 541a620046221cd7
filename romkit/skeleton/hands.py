"""Find a hand's five finger chains from the skeleton's structure.

Below the hand (wrist) joint, a skeleton with fingers has five leaf chains. Each
digit is the part of its root-to-leaf path that no other digit shares (a shared
carpal joint belongs to none); its bones are its joints with the next joint or the
End Site that ends it. The thumb is told by position, not name: in the rest pose its
tip is the digit tip closest to the wrist (the thumb starts at the carpus and is the
shortest digit); the other four are ordered index, middle, ring, little by how far
their first moving joint is from the thumb's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romkit.io.hierarchy import Skeleton
from romkit.io.kinematics import rest_pose_positions

__all__ = ["FingerChain", "find_fingers"]

DIGITS = ("thumb", "index", "middle", "ring", "little")


@dataclass(frozen=True)
class FingerChain:
    """The last three bones of one digit.

    Parameters
    ----------
    digit : {"thumb", "index", "middle", "ring", "little"}
    joints : tuple of int, length 3
        Joints rotating the digit's three moving segments, proximal first (for a
        finger: proximal, middle and distal phalanx; for the thumb: metacarpal,
        proximal and distal phalanx).
    bones : ndarray, shape (3, 3)
        Each joint's bone (to the next joint or the End Site), in its own frame.
    """

    digit: str
    joints: tuple[int, int, int]
    bones: np.ndarray


def find_fingers(skeleton: Skeleton, wrist: int) -> tuple[FingerChain, ...] | None:
    """The five finger chains below the joint `wrist`, thumb first; None without them.

    Parameters
    ----------
    skeleton : Skeleton
    wrist : int
        The hand joint (e.g. ``find_arm(...).wrist``).

    Returns
    -------
    tuple of FingerChain, length 5, or None
        None unless there are exactly five leaf chains below `wrist`, each with at
        least three bones of non-zero length.
    """
    n = skeleton.n_joints
    children: list[list[int]] = [[] for _ in range(n)]
    for j, p in enumerate(skeleton.parents):
        if p >= 0:
            children[p].append(j)
    end_site = {int(p): k for k, p in enumerate(skeleton.end_site_parents)}
    paths: list[list[int]] = []
    stack = [[c] for c in children[wrist]]
    while stack:
        path = stack.pop()
        kids = children[path[-1]]
        if not kids:
            paths.append(path)
        stack.extend(path + [c] for c in kids)
    if len(paths) != 5:
        return None
    count: dict[int, int] = {}
    for path in paths:
        for j in path:
            count[j] = count.get(j, 0) + 1
    joints, es = rest_pose_positions(skeleton)
    digits = []
    for path in paths:
        own = [j for j in path if count[j] == 1]
        bones, ends = [], []
        for k, j in enumerate(own):
            if k + 1 < len(own):
                bones.append((j, skeleton.offsets[own[k + 1]]))
                ends.append(joints[own[k + 1]])
            elif j in end_site:
                bones.append((j, skeleton.end_site_offsets[end_site[j]]))
                ends.append(es[end_site[j]])
        bones = bones[-3:]
        if len(bones) < 3 or any(np.linalg.norm(b) < 1e-9 for _, b in bones):
            return None
        digits.append((bones, ends[-1]))
    tip_dist = [np.linalg.norm(tip - joints[wrist]) for _, tip in digits]
    thumb = int(np.argmin(tip_dist))
    base = joints[digits[thumb][0][0][0]]
    rest = sorted(
        (i for i in range(5) if i != thumb),
        key=lambda i: np.linalg.norm(joints[digits[i][0][0][0]] - base),
    )
    out = []
    for name, i in zip(DIGITS, [thumb, *rest], strict=True):
        bones = digits[i][0]
        j0, j1, j2 = (int(j) for j, _ in bones)  # three bones (checked above)
        out.append(FingerChain(name, (j0, j1, j2), np.array([b for _, b in bones])))
    return tuple(out)
