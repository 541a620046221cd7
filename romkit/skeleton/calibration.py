"""The calibration pose: where a skeleton's arm geometry and thorax frame are read.

Most exporters (CMU, OptiTrack, Mixamo) build the rest pose, every rotation at
identity, as a T-pose or an A-pose: its joint positions show the body, and romkit
reads the arms, the thorax frame and the standing height from it. Other rigs have a
rest pose that is no body pose at all: *bone-aligned* rigs (Character Creator /
iClone, and other exports whose OFFSETs all point along one axis while the
rotations carry the pose) have every limb pointing the same way, and a rig whose
joints carry arbitrary rest rotations has a tangle. The calibration is therefore
the candidate most like a T-pose, an A-pose or the anatomical position
(`calibration_scores`: both elbows straight, both upper arms in the plane of the
shoulders and the spine, neither raised overhead):

- ``rest_frame`` given by the user (``--rest-frame N``, ``rest_frame=`` or the
  ``rest_frame`` key of a rig file) always wins;
- otherwise, of the rest pose and every frame of the take, the one with the lowest
  score, provided it is at most 1 (both elbows within `MAX_ELBOW_FLEXION` degrees
  of straight, both upper arms within `MAX_OUT_OF_PLANE` degrees of that plane);
  the rest pose wins ties, a bone-aligned rest pose never counts;
- otherwise the rest pose.

Only joint world positions decide, so two rigs that move every joint to the same
place (whatever their rest rotations, names or units) calibrate on the same pose.
At the calibration pose the arms are assumed to have no internal rotation and no
pronation (see `romkit.arm.take`). The choices are recorded in docs/rigs.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romkit.io.hierarchy import Skeleton
from romkit.io.kinematics import Pose, forward_kinematics, rest_pose_positions, up_axis
from romkit.io.motion import Motion
from romkit.skeleton import chunks
from romkit.skeleton.chunks import pose_chunks

__all__ = [
    "MAX_ABDUCTION",
    "MAX_ELBOW_FLEXION",
    "MAX_OUT_OF_PLANE",
    "MIN_SPINE",
    "Calibration",
    "calibration_from_motion",
    "calibration_scores",
    "find_calibration_frame",
    "is_bone_aligned",
    "rest_calibration",
]

#: A calibration frame found in a take has both elbows this close to straight (deg).
MAX_ELBOW_FLEXION = 20.0
#: ... and both upper arms this close to the plane of the shoulders and the spine (deg).
MAX_OUT_OF_PLANE = 25.0
#: ... and neither upper arm raised more than this from the spine's down direction (deg).
MAX_ABDUCTION = 120.0
#: ... and a spine (root to the shoulders' midpoint) at least this many upper arms long.
MIN_SPINE = 0.75
#: A rest pose is bone-aligned when this share of its bone length points one way.
BONE_ALIGNED_SHARE = 0.5


@dataclass(frozen=True)
class Calibration:
    """The pose a skeleton's arm geometry and thorax frame are read in.

    Parameters
    ----------
    frame : int or None
        Frame of the take, None for the rest pose.
    positions : ndarray, shape (n_joints, 3)
        World joint positions, metres.
    rotations : ndarray, shape (n_joints, 3, 3)
        World joint rotations (identity for the rest pose).
    end_sites : ndarray, shape (n_end_sites, 3)
        World End Site positions.
    source : {"rest pose", "given", "found"}
        The rest pose, a frame given by the user, or a T/A-pose frame found in the take.
    bone_aligned : bool
        Whether the skeleton's rest pose is bone-aligned.
    """

    frame: int | None
    positions: np.ndarray
    rotations: np.ndarray
    end_sites: np.ndarray
    source: str
    bone_aligned: bool = False

    def describe(self) -> str:
        """One line for `romkit info`.

        Returns
        -------
        str
            For example ``"rest pose (no rotation)"`` or ``"frame 0 (given; rest pose)"``.
        """
        rest = "bone-aligned rest pose" if self.bone_aligned else "rest pose"
        if self.source == "rest pose":
            return f"{rest} (no rotation)"
        how = "given" if self.source == "given" else "T/A-pose found in the take"
        return f"frame {self.frame} ({how}; {rest})"

    def height(self) -> float:
        """Extent of the pose along its up axis, End Sites included, metres.

        Returns
        -------
        float
            Metres (`up_axis` of the joint and End Site positions).
        """
        pts = np.concatenate([self.positions, self.end_sites])
        return float(np.ptp(pts[:, up_axis(pts)]))


def is_bone_aligned(skeleton: Skeleton) -> bool:
    """Whether the rest pose has its limbs pointing the same way as its spine.

    True when at least `BONE_ALIGNED_SHARE` of the total bone length (joint and End
    Site offsets) lies within 10 degrees of one axis direction and every root sits
    at the start of the body along it (within 10% of its extent): at zero rotation
    the legs, the spine and the arms all point along that direction, so the rest
    pose is no T-pose (the limbs point straight up).

    Parameters
    ----------
    skeleton : Skeleton

    Returns
    -------
    bool
    """
    off = np.concatenate([skeleton.offsets[skeleton.parents >= 0], skeleton.end_site_offsets])
    length = np.linalg.norm(off, axis=-1)
    if length.sum() <= 0:
        return False
    unit = off / np.maximum(length, 1e-300)[:, None]
    joints, es = rest_pose_positions(skeleton)
    pts = np.concatenate([joints, es])
    for d in np.concatenate([np.eye(3), -np.eye(3)]):
        share = length[unit @ d > np.cos(np.radians(10.0))].sum() / length.sum()
        if share < BONE_ALIGNED_SHARE:
            continue
        proj = pts @ d
        span = float(np.ptp(proj)) or 1.0
        if np.all(proj[skeleton.roots] - proj.min() <= 0.1 * span):
            return True
    return False


def rest_calibration(skeleton: Skeleton) -> Calibration:
    """The rest pose as a calibration (identity rotations).

    Parameters
    ----------
    skeleton : Skeleton

    Returns
    -------
    Calibration
        ``frame`` None, ``source`` ``"rest pose"``, the rest pose's joint and End Site
        positions in metres, and ``bone_aligned`` from `is_bone_aligned`.
    """
    joints, es = rest_pose_positions(skeleton)
    rot = np.broadcast_to(np.eye(3), (skeleton.n_joints, 3, 3))
    return Calibration(None, joints, rot, es, "rest pose", is_bone_aligned(skeleton))


def _frame_calibration(motion: Motion, frame: int, source: str, aligned: bool) -> Calibration:
    sub = forward_kinematics(motion[frame : frame + 1], end_sites=True)
    es = sub.end_sites[0] if sub.end_sites.shape[1] else np.zeros((0, 3))
    assert sub.rotations is not None  # forward_kinematics computes them by default
    return Calibration(
        int(frame), np.array(sub.positions[0]), np.array(sub.rotations[0]), es, source, aligned
    )


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-12)
    b = b / np.maximum(np.linalg.norm(b, axis=-1, keepdims=True), 1e-12)
    return np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0)))


def calibration_from_motion(
    motion: Motion,
    rest_frame: int | None = None,
    *,
    pose: Pose | None = None,
) -> Calibration:
    """The calibration pose of a take (see the module notes).

    Parameters
    ----------
    motion : Motion
    rest_frame : int, optional
        A frame to use, given by the user (negative counts from the end).
    pose : Pose, optional
        The take's forward kinematics, if already computed (positions suffice).

    Returns
    -------
    Calibration

    Raises
    ------
    ValueError
        If `rest_frame` is outside the take.
    """
    aligned = is_bone_aligned(motion.skeleton)
    if rest_frame is not None:
        n = motion.n_frames
        if not -n <= int(rest_frame) < n:
            raise ValueError(
                f"Expected `rest_frame` in [0, {n}) for {motion.source or 'the take'}, "
                f"got {rest_frame}"
            )
        return _frame_calibration(motion, int(rest_frame) % n, "given", aligned)
    rest = rest_calibration(motion.skeleton)
    if motion.n_frames == 0:
        return rest
    found = find_calibration_frame(motion, pose=pose, rest=rest)
    return rest if found is None else found


def _arm_pair(motion: Motion, points: tuple[np.ndarray, np.ndarray]):
    """Left and right arm chains detected in a pose (joint and End Site positions), or None."""
    from romkit.skeleton.arms import find_arms

    cal = Calibration(None, points[0], np.empty((0, 3, 3)), points[1], "found")
    by_side = {a.side: a for a in find_arms(motion.skeleton, calibration=cal, motion=motion)}
    if set(by_side) != {"left", "right"}:
        return None
    return by_side["left"], by_side["right"]


def calibration_scores(skeleton: Skeleton, positions: np.ndarray, pair) -> np.ndarray:
    """How far each pose is from a T-pose, an A-pose or the anatomical position.

    Parameters
    ----------
    skeleton : Skeleton
    positions : ndarray, shape (n, n_joints, 3)
        World joint positions of the poses.
    pair : (ArmChain, ArmChain)
        The left and right arms.

    Returns
    -------
    ndarray, shape (n,)
        The largest over both arms of elbow flexion / `MAX_ELBOW_FLEXION` and the upper
        arm's angle from the plane of the shoulders and the spine / `MAX_OUT_OF_PLANE`;
        infinite where an upper arm is raised more than `MAX_ABDUCTION` degrees from the
        spine's down direction (arms overhead, as in a bone-aligned rest pose), the
        spine (root to the shoulders' midpoint) is shorter than `MIN_SPINE` upper arms
        (legs taken for arms) or the trunk is degenerate. A pose is a calibration
        pose when its score is at most 1.
    """
    p = positions
    root = int([pair[0].thorax, *skeleton.ancestors(pair[0].thorax)][-1])
    mid = 0.5 * (p[:, pair[0].shoulder] + p[:, pair[1].shoulder])
    left = p[:, pair[0].shoulder] - p[:, pair[1].shoulder]
    spine = mid - p[:, root]
    normal = np.cross(left, spine)
    size = np.linalg.norm(normal, axis=-1)
    scale = np.maximum(np.sum(spine * spine, axis=-1), 1e-300)
    score = np.where(size > 1e-9 * scale, 0.0, np.inf)
    normal = normal / np.maximum(size, 1e-300)[:, None]
    spine_length = np.linalg.norm(spine, axis=-1)
    for a in pair:
        upper = p[:, a.elbow] - p[:, a.shoulder]
        short = spine_length < MIN_SPINE * np.linalg.norm(upper, axis=-1)
        score = np.where(short, np.inf, score)
        flex = _angle(upper, p[:, a.wrist] - p[:, a.elbow])
        out = np.abs(90.0 - _angle(upper, normal))
        raised = _angle(upper, -spine) > MAX_ABDUCTION
        arm = np.maximum(flex / MAX_ELBOW_FLEXION, out / MAX_OUT_OF_PLANE)
        score = np.maximum(score, np.where(raised, np.inf, arm))
    return score


class _Scan:
    """Passes over a take's joint positions: chunk by chunk (`pose_chunks`) for a long take.

    A take of one chunk (or one whose positions are given) has its FK computed once and
    kept; a longer one gets one positions-only FK per chunk and pass, so memory stays
    bounded. Scores already computed for a pair of arms are kept, not recomputed.
    """

    def __init__(self, motion: Motion, pose: Pose | None) -> None:
        if pose is not None and pose.positions.shape[0] != motion.n_frames:
            pose = None
        if pose is None and motion.n_frames <= chunks.FRAME_CHUNK:
            pose = forward_kinematics(motion, rotations=False)
        self.motion, self.pose = motion, pose
        self.scored: list[tuple[object, np.ndarray]] = []

    def _positions(self):
        start = 0
        for _, p in pose_chunks(self.motion, self.pose, rotations=False):
            n = p.positions.shape[0]
            yield slice(start, start + n), p.positions
            start += n

    def most_upright(self) -> int:
        """The frame with the largest extent along the up axis (that of the first frame)."""
        extent, ax = np.empty(self.motion.n_frames), None
        for f, p in self._positions():
            ax = up_axis(p[0]) if ax is None else ax
            extent[f] = np.ptp(p[:, :, ax], axis=1)
        return int(np.argmax(extent))

    def scores(self, pairs: list) -> list[np.ndarray]:
        """`calibration_scores` of every frame for each pair of arms (one pass for the new)."""
        new = [pr for i, pr in enumerate(pairs) if self._get(pr) is None and pr not in pairs[:i]]
        if new:
            out = [np.empty(self.motion.n_frames) for _ in new]
            for f, p in self._positions():
                for o, pr in zip(out, new, strict=True):
                    o[f] = calibration_scores(self.motion.skeleton, p, pr)
            self.scored += list(zip(new, out, strict=True))
        return [self._get(pr) for pr in pairs]  # type: ignore[misc]

    def _get(self, pair) -> np.ndarray | None:
        return next((sc for pr, sc in self.scored if pr == pair), None)


def find_calibration_frame(
    motion: Motion, *, pose: Pose | None = None, rest: Calibration | None = None
) -> Calibration | None:
    """The take's most T/A-pose-like frame, if it beats the rest pose (see the module notes).

    Parameters
    ----------
    motion : Motion
    pose : Pose, optional
        The take's forward kinematics, if already computed (positions suffice).
    rest : Calibration, optional
        The rest pose, a candidate too; `rest_calibration` by default.

    Returns
    -------
    Calibration or None
        The frame (``source`` ``"found"``), or None when the rest pose scores at least
        as well (`calibration_scores`) or no frame scores at most 1.
    """
    sk = motion.skeleton
    rest = rest_calibration(sk) if rest is None else rest
    aligned = rest.bone_aligned
    scan = _Scan(motion, pose)
    pair = _arm_pair(motion, (rest.positions, rest.end_sites))
    s_rest = np.inf
    if pair is not None and not aligned:  # a bone-aligned rest pose has its arms up
        s_rest = float(calibration_scores(sk, rest.positions[None], pair)[0])
    if not s_rest <= 1.0:
        # Find the arms in probe frames (the most upright one, with the largest extent
        # along the up axis, and eight spread over the take); keep the arms under which
        # some frame scores best.
        probes = [scan.most_upright()]
        probes += [int(f) for f in np.linspace(0, motion.n_frames - 1, 8).round()]
        cands = []
        for f in dict.fromkeys(probes):
            probe = _frame_calibration(motion, f, "found", aligned)
            cand = _arm_pair(motion, (probe.positions, probe.end_sites))
            if cand is not None:
                cands.append(cand)
        pair, best_score = None, np.inf
        for cand, score in zip(cands, scan.scores(cands), strict=True):  # one pass for all
            top = float(score.min())
            if pair is None or top < best_score:
                pair, best_score = cand, top
    if pair is None:
        return None
    # The arms found in the best frame score the frames again, until they agree
    # (the arms seen in the rest pose and in a frame of the same pose are the same).
    for _ in range(3):
        [score] = scan.scores([pair])
        best = int(np.argmin(score))
        if not score[best] < s_rest or score[best] > 1.0:
            return None
        cal = _frame_calibration(motion, best, "found", aligned)
        again = _arm_pair(motion, (cal.positions, cal.end_sites))
        if again is None or again == pair:
            break
        pair = again
    return cal
