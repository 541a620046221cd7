"""Arm chains (`ArmChain`) and how `romkit.skeleton.arms` detects them from a skeleton's structure.

Names mislead across exporters (in CMU files ``LeftShoulder`` is the clavicle
and ``LeftArm`` the humerus; in OptiTrack files ``LeftShoulder`` is the
humerus), so the chain is found from the rest pose's geometry:

1. The trunk is the path from the root to the highest point (the head).
2. Arms are the branches that leave the trunk at the highest branch point that
   has two lateral branches (legs leave lower, at the hips).
3. Along an arm's main path (to its farthest point, the fingertips), the upper
   arm and forearm are the adjacent pair of bones with the largest total length
   whose lengths are within a factor of two of each other. The joint that
   starts the upper arm is the shoulder (humerus), the one that starts the
   forearm is the elbow, the one at the forearm's end the wrist; a bone before
   the upper arm on the branch is the clavicle.
4. The hand joint is the joint that moves the hand segment: the deepest joint at
   the wrist position whose child bone leaves it (CMU BVH: ``LeftFingerBase``,
   not ``LeftHand``, which carries only forearm twist), skipping twist joints.
   A *twist joint* is named like one (``Twist``, ``Roll``) or, when a take is
   given, only ever rotates about its own bone (ASF ``lwrist``). Twist joints
   inside the forearm (``LeftForeArmRoll``) are part of the forearm: their
   rotation composes into pronation. Twist bones beside the chain (CC
   ``*Twist*`` leaf branches) are listed but never used.

The geometry is the rest pose's, or a calibration pose's (see
`romkit.skeleton.calibration`) for rigs whose rest pose is bone-aligned.

Names serve only as hints: to tell left from right (``Left``, ``L_``, ``l`` in
ASF ``lhumerus``; otherwise the +X side is taken as left, BVH characters facing
+Z) and to break ties. An explicit mapping always wins.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass, replace

import numpy as np

from romkit.io.hierarchy import Skeleton
from romkit.io.kinematics import rest_pose_positions, up_axis
from romkit.io.motion import Motion
from romkit.io.rotations import matrix_from_quat
from romkit.skeleton import chunks

__all__ = ["ArmChain"]

_LEFT = re.compile(r"(^|[^a-z])(left|l(?=[_\-. ]|[A-Z]|humerus|clavicle|radius|wrist|hand))", re.I)
_WRIST = re.compile(r"(hand|wrist)$", re.I)
_TWIST = re.compile(r"(twist|roll)", re.I)
_RIGHT = re.compile(
    r"(^|[^a-z])(right|r(?=[_\-. ]|[A-Z]|humerus|clavicle|radius|wrist|hand))", re.I
)


@dataclass(frozen=True)
class ArmChain:
    """The joints of one arm.

    Attributes
    ----------
    side : {"left", "right"}
    shoulder, elbow, wrist : int
        Joints that rotate the upper arm (humerus), the forearm and the hand.
    clavicle : int or None
        Joint that rotates the clavicle, if the skeleton has one.
    thorax : int
        The trunk joint the arm hangs from.
    hand_end : int or None
        A joint at the end of the hand segment (a finger base), if any.
    hand_end_site : int or None
        Index of the End Site ending the hand, when no joint does.
    hand : int or None
        The joint whose rotation moves the hand segment (the wrist's rotation);
        `wrist` when None.
    twists : tuple of int
        Twist joints: inside the chain (their rotation is part of the angles) or
        beside it (leaf twist bones, unused).
    """

    side: str
    shoulder: int
    elbow: int
    wrist: int
    clavicle: int | None
    thorax: int
    hand_end: int | None = None
    hand_end_site: int | None = None
    hand: int | None = None
    twists: tuple[int, ...] = ()

    @property
    def hand_joint(self) -> int:
        """The joint whose rotation is the hand's (`hand`, else `wrist`)."""
        return self.wrist if self.hand is None else self.hand

    def names(self, skeleton: Skeleton) -> dict[str, str | None]:
        """Role -> joint name."""
        roles = {"thorax": self.thorax, "clavicle": self.clavicle, "shoulder": self.shoulder}
        roles |= {"elbow": self.elbow, "wrist": self.wrist, "hand": self.hand_joint}
        roles |= {"hand_end": self.hand_end}
        return {k: (None if v is None else skeleton.names[v]) for k, v in roles.items()}


def _side_of(name: str) -> str | None:
    stem = name.split(":")[-1]
    left = bool(_LEFT.search(stem))
    right = bool(_RIGHT.search(stem))
    if left != right:
        return "left" if left else "right"
    return None


class _Geometry:
    """Rest-pose points of joints and End Sites, with the tree's children lists."""

    def __init__(
        self,
        skeleton: Skeleton,
        points: tuple[np.ndarray, np.ndarray] | None = None,
        motion: Motion | None = None,
    ) -> None:
        self.sk = skeleton
        self.motion = motion
        self._twist: dict[int, bool] = {}
        joints, es = rest_pose_positions(skeleton) if points is None else points
        self.joints = joints
        self.es = es
        n = skeleton.n_joints
        self.children: list[list[int]] = [[] for _ in range(n)]
        for j, p in enumerate(skeleton.parents):
            if p >= 0:
                self.children[p].append(j)
        self.es_of: list[list[int]] = [[] for _ in range(n)]
        for k, p in enumerate(skeleton.end_site_parents):
            self.es_of[p].append(k)
        pts = np.concatenate([joints, es])
        self.up = up_axis(pts)
        self.height = float(np.ptp(pts, axis=0).max()) or 1.0
        self.low = float(pts[:, self.up].min())

    def is_twist(self, j: int, child: int | None, *, by_name: bool = True) -> bool:
        """Whether joint `j` is a twist joint (by name, or by only rotating about its bone).

        By motion: over the take, the bone `j` -> `child` keeps its direction in the
        parent's frame while `j` turns relative to its parent. Both are measured
        against the take's first frame, so a constant rest rotation of any joint (a
        rig change) does not change the answer.
        """
        if by_name and self.named_twist(j):
            return True
        if self.motion is None or child is None or self.motion.n_frames < 2:
            return False
        if j not in self._twist:
            bone = self.sk.offsets[child]
            bone = bone / (np.linalg.norm(bone) or 1.0)
            moved = turned = 0.0
            L0 = d0 = None
            n, step = self.motion.n_frames, chunks.FRAME_CHUNK  # chunks: bounded memory
            for start in range(0, n, step):
                q = np.asarray(self.motion[start : start + step].joint_quaternions(j), float)
                L = matrix_from_quat(q / np.linalg.norm(q, axis=-1, keepdims=True))
                d = L @ bone  # the bone in the parent's frame, per frame
                L0, d0 = (L[:1], d[0]) if L0 is None else (L0, d0)
                moved = max(moved, float(np.linalg.norm(d - d0, axis=-1).max()))
                rel = np.swapaxes(L0, -1, -2) @ L  # turn since the first frame
                cos = np.clip((np.trace(rel, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
                turned = max(turned, float(np.arccos(cos).max()))
            self._twist[j] = bool(turned > 1e-3 and moved < 1e-6)
        return self._twist[j]

    def named_twist(self, j: int) -> bool:
        """Whether joint `j` is named like a twist joint (``Twist``, ``Roll``)."""
        return bool(_TWIST.search(self.sk.names[j].split(":")[-1]))

    def farthest_path(self, start: int) -> tuple[list[int], int | None]:
        """Joint path from `start` to its farthest descendant point, and the End Site ending it."""
        best: tuple[float, list[int], int | None] = (-1.0, [start], None)
        stack = [(start, [start])]
        while stack:
            j, path = stack.pop()
            for k in self.es_of[j]:
                d = float(np.linalg.norm(self.es[k] - self.joints[start]))
                if d > best[0]:
                    best = (d, path, k)
            if not self.children[j]:
                d = float(np.linalg.norm(self.joints[j] - self.joints[start]))
                if d > best[0]:
                    best = (d, path, None)
            for c in self.children[j]:
                stack.append((c, [*path, c]))
        return best[1], best[2]

    def trunk(self, root: int) -> list[int]:
        """Joint path from `root` to the highest point of its tree."""
        members = self.sk.subtree(root)
        best_j, best_h = root, -np.inf
        for j in members:
            hs = [self.joints[j][self.up]] + [self.es[k][self.up] for k in self.es_of[j]]
            if max(hs) > best_h:
                best_j, best_h = j, max(hs)
        return self.sk.chain(root, best_j)

    def bones(self, path: list[int], end_site: int | None) -> list[tuple[int, int | None, float]]:
        """Non-zero bones along a joint path: (start joint, end joint or None, length).

        The start of a bone is the last joint at its start position (the one
        whose rotation moves the bone).
        """
        pts = [self.joints[j] for j in path]
        ids: list[int | None] = list(path)
        if end_site is not None:
            pts.append(self.es[end_site])
            ids.append(None)
        tol = 1e-6 * self.height
        out: list[tuple[int, int | None, float]] = []
        for i in range(len(pts) - 1):
            length = float(np.linalg.norm(pts[i + 1] - pts[i]))
            if length > tol:
                out.append((path[i], ids[i + 1], length))  # a bone starts at a joint
        return out


#: A twist joint found by its motion inside a straight bone is a roll joint (joined into
#: the segment) when the bone after it is at least this share of the bone before it.
ROLL_SPLIT = 0.7


def _pair_ok(g: _Geometry, upper: float, fore: float) -> bool:
    """Whether two bone lengths look like an upper arm and a forearm."""
    return 0.5 <= upper / fore <= 2.0 and upper + fore > 0.2 * g.height


def _merge_twists(g: _Geometry, bones: list, thorax: int) -> tuple[list, list[int]]:
    """Join bones split by a twist joint inside a segment (a roll joint on the bone's line).

    A joint named like a twist joint is always joined; one that is a twist joint by its
    motion only when it sits like a roll joint, near the middle of the joined bone: the
    bone after it at least `ROLL_SPLIT` times as long as the one before. A twist joint
    closer to the segment's end is the end (ASF ``lwrist``, two thirds down the forearm
    and its bone to ``lhand`` half the radius, carries the forearm's twist: the wrist),
    so names change nothing.
    """
    if not bones:
        return [], []
    out, inside = [bones[0]], []
    for b in bones[1:]:
        s, e, length = out[-1]
        if s != thorax and e is not None and b[0] == e and g.is_twist(e, b[1]):
            d0 = g.joints[e] - g.joints[s]
            d1 = (g.joints[b[1]] if b[1] is not None else g.joints[e]) - g.joints[e]
            cos = float(d0 @ d1) / (np.linalg.norm(d0) * np.linalg.norm(d1) or 1.0)
            roll = b[2] >= ROLL_SPLIT * length
            if cos > np.cos(np.radians(10.0)) and (g.named_twist(e) or roll):
                out[-1] = (s, b[1], length + b[2])
                inside.append(e)
                continue
        out.append(b)
    return out, inside


def _arm_from_branch(
    g: _Geometry, thorax: int, start: int, side: str
) -> tuple[ArmChain | None, str]:
    path, end_site = g.farthest_path(start)
    # Include the thorax -> branch-start bone so a clavicle starting at the thorax is seen.
    bones, inside = _merge_twists(g, g.bones([thorax, *path], end_site), thorax)
    nxt = dict(itertools.pairwise(path))
    valid: list[int] = []
    wrists: dict[int, int] = {}  # the forearm's end joint of each valid pair
    for i in range(len(bones) - 1):
        (s, _, l_up), (_, w, l_fore) = bones[i], bones[i + 1]
        if s == thorax or w is None:
            continue
        elbow = bones[i + 1][0]
        if _pair_ok(g, l_up, l_fore) and not g.is_twist(elbow, nxt.get(elbow)):
            valid.append(i)  # an elbow flexes: it is never a twist joint
            wrists[i] = w
    if not valid:
        return None, "no pair of upper-arm and forearm bones of similar length"
    # A wrist named like one wins; otherwise the most distal pair (a clavicle and
    # upper arm can also look alike, the forearm and hand rarely).
    named = [i for i in valid if _WRIST.search(g.sk.names[wrists[i]].split(":")[-1])]
    best = (named or valid)[-1]
    shoulder, elbow, wrist = bones[best][0], bones[best + 1][0], wrists[best]
    clavicle = None
    if best >= 1 and bones[best - 1][0] != thorax:
        clavicle = bones[best - 1][0]
    twists = [j for j in inside if j in path[path.index(shoulder) :]]
    rest = bones[best + 2 :]
    # The hand joint: the start of the first bone past the wrist that is not a
    # twist bone along the forearm (ASF lwrist carries only the forearm's twist).
    while len(rest) > 1 and rest[0][1] is not None and g.is_twist(rest[0][0], rest[0][1]):
        twists.append(rest[0][0])
        rest = rest[1:]
    after = rest[0] if rest else None
    hand = after[0] if after is not None else None
    hand_end = after[1] if after is not None else None
    hand_es = end_site if after is not None and after[1] is None else None
    stop = hand if hand is not None else wrist
    on_chain = set(g.sk.chain(shoulder, stop))
    for j in range(g.sk.n_joints):
        p = int(g.sk.parents[j])
        if p in on_chain and j not in on_chain and j not in twists and p != stop:
            if g.named_twist(j):
                twists.append(j)
    arm = ArmChain(side, shoulder, elbow, wrist, clavicle, thorax, hand_end, hand_es, hand)
    return replace(arm, twists=tuple(twists)), ""


def _candidates(
    skeleton: Skeleton,
    root: int | None,
    points: tuple[np.ndarray, np.ndarray] | None = None,
    motion: Motion | None = None,
) -> list[ArmChain]:
    g = _Geometry(skeleton, points, motion)
    roots = [root] if root is not None else [int(r) for r in skeleton.roots]
    found: list[ArmChain] = []
    for r in roots:
        trunk = g.trunk(r)
        on_trunk = set(trunk)
        # Highest branch point (nearest the head) with at least two side branches
        # that look like arms.
        for t in reversed(trunk):
            branches = [c for c in g.children[t] if c not in on_trunk]
            arms = []
            for c in branches:
                path, es = g.farthest_path(c)
                tip = g.es[es] if es is not None else g.joints[path[-1]]
                if tip[g.up] < g.low + 0.2 * g.height:
                    continue  # a leg: it reaches the feet
                lateral = tip[0] - g.joints[t][0]
                hint = _side_of(skeleton.names[c]) or ("left" if lateral > 0 else "right")
                arm, _ = _arm_from_branch(g, t, c, hint)
                if arm is not None:
                    arms.append(arm)
            if len(arms) >= 2:
                found.extend(arms)
                break
    return found


def _points(calibration) -> tuple[np.ndarray, np.ndarray] | None:
    return None if calibration is None else (calibration.positions, calibration.end_sites)
