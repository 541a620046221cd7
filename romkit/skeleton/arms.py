"""Find the arm chains of a skeleton from its structure.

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

Names serve only as hints: to tell left from right (``Left``, ``L_``, ``l`` in
ASF ``lhumerus``; otherwise the +X side is taken as left, BVH characters facing
+Z) and to break ties. An explicit mapping always wins.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from romkit.skeleton.kinematics import rest_pose_positions, up_axis
from romkit.skeleton.model import Skeleton

__all__ = ["ArmChain", "find_arm", "find_arms"]

_LEFT = re.compile(r"(^|[^a-z])(left|l(?=[_\-. ]|[A-Z]|humerus|clavicle|radius|wrist|hand))", re.I)
_WRIST = re.compile(r"(hand|wrist)$", re.I)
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
    """

    side: str
    shoulder: int
    elbow: int
    wrist: int
    clavicle: int | None
    thorax: int
    hand_end: int | None = None
    hand_end_site: int | None = None

    def names(self, skeleton: Skeleton) -> dict[str, str | None]:
        """Role -> joint name."""
        roles = {"thorax": self.thorax, "clavicle": self.clavicle, "shoulder": self.shoulder}
        roles |= {"elbow": self.elbow, "wrist": self.wrist, "hand_end": self.hand_end}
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

    def __init__(self, skeleton: Skeleton) -> None:
        self.sk = skeleton
        joints, es = rest_pose_positions(skeleton)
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


def _arm_from_branch(
    g: _Geometry, thorax: int, start: int, side: str
) -> tuple[ArmChain | None, str]:
    path, end_site = g.farthest_path(start)
    # Include the thorax -> branch-start bone so a clavicle starting at the thorax is seen.
    bones = g.bones([thorax, *path], end_site)
    valid: list[int] = []
    wrists: dict[int, int] = {}  # the forearm's end joint of each valid pair
    for i in range(len(bones) - 1):
        (s, _, l_up), (_, w, l_fore) = bones[i], bones[i + 1]
        if s == thorax or w is None:
            continue
        if 0.5 <= l_up / l_fore <= 2.0 and l_up + l_fore > 0.2 * g.height:
            valid.append(i)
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
    after = bones[best + 2] if best + 2 < len(bones) else None
    hand_end = after[1] if after is not None else None
    hand_es = end_site if after is not None and after[1] is None else None
    return ArmChain(side, shoulder, elbow, wrist, clavicle, thorax, hand_end, hand_es), ""


def _candidates(skeleton: Skeleton, root: int | None) -> list[ArmChain]:
    g = _Geometry(skeleton)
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


def find_arms(skeleton: Skeleton, *, root: str | int | None = None) -> list[ArmChain]:
    """Every arm chain detected in the skeleton (empty if it has none)."""
    r = None if root is None else skeleton.index(root)
    return _candidates(skeleton, r)


def find_arm(
    skeleton: Skeleton,
    side: str,
    *,
    mapping: dict[str, str] | None = None,
    root: str | int | None = None,
) -> ArmChain:
    """The arm chain of one side.

    Parameters
    ----------
    skeleton : Skeleton
    side : {"left", "right"}
    mapping : dict, optional
        Explicit joint names for the roles ``"shoulder"``, ``"elbow"``,
        ``"wrist"`` (required) and ``"clavicle"``, ``"thorax"``, ``"hand_end"``
        (optional). Skips detection.
    root : str or int, optional
        Restrict the search to one tree of a forest.

    Returns
    -------
    ArmChain

    Raises
    ------
    ValueError
        If no arm is found on that side, or several are (the message lists the
        candidates and how to choose with `mapping` or `root`).
    """
    if side not in ("left", "right"):
        raise ValueError(f"Expected `side` to be 'left' or 'right', got {side!r}")
    if mapping is not None:
        return _from_mapping(skeleton, side, mapping)
    arms = [a for a in find_arms(skeleton, root=root) if a.side == side]
    if not arms:
        raise ValueError(
            f"No {side} arm found in the skeleton ({skeleton.n_joints} joints): no trunk "
            "branch with an upper arm and forearm of similar length. Give the joints with "
            "mapping={'shoulder': ..., 'elbow': ..., 'wrist': ...}."
        )
    if len(arms) > 1:
        listed = "; ".join(
            f"shoulder={skeleton.names[a.shoulder]!r}, elbow={skeleton.names[a.elbow]!r}, "
            f"wrist={skeleton.names[a.wrist]!r}"
            for a in arms
        )
        raise ValueError(
            f"Ambiguous {side} arm: {len(arms)} candidates ({listed}). Choose one with "
            "root=... or mapping=..."
        )
    return arms[0]


def _from_mapping(skeleton: Skeleton, side: str, mapping: dict[str, str]) -> ArmChain:
    known = {"thorax", "clavicle", "shoulder", "elbow", "wrist", "hand_end"}
    unknown = set(mapping) - known
    if unknown:
        raise ValueError(f"Expected mapping roles from {sorted(known)}, got {sorted(unknown)}")
    missing = {"shoulder", "elbow", "wrist"} - set(mapping)
    if missing:
        raise ValueError(f"Expected mapping to name {sorted(missing)}")
    idx = {k: skeleton.index(v) for k, v in mapping.items() if v is not None}
    chain = skeleton.chain(idx["shoulder"], idx["wrist"])
    if idx["elbow"] not in chain:
        raise ValueError(
            f"Expected the elbow {mapping['elbow']!r} between shoulder {mapping['shoulder']!r} "
            f"and wrist {mapping['wrist']!r}"
        )
    first = idx.get("clavicle", idx["shoulder"])
    thorax = idx.get("thorax", int(skeleton.parents[first]))
    if thorax < 0:
        raise ValueError("Expected the arm to hang from a trunk joint, it starts at a root")
    return ArmChain(
        side,
        idx["shoulder"],
        idx["elbow"],
        idx["wrist"],
        idx.get("clavicle"),
        thorax,
        idx.get("hand_end"),
        None,
    )
