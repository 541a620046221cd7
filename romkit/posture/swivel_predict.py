"""Recorded swivel angles of a take, and their prediction from the wrist pose alone.

Used by ``benchmarks/validate_swivel.py`` (see docs/validation.md).

Every frame of a take is expressed in one arm model's frame (the model placed as in a
reference frame of the take; the trunk moves, so each frame is rotated by
``arm.thorax @ thorax_f^T`` about its shoulder). In that frame the recorded hand
rotation and wrist position are the wrist pose, and the recorded elbow gives the
recorded swivel angle (`romkit.arm.ik.swivel_angle_from_positions`).

Gravity: the trunk of a take leans, so world "up" seen from the thorax changes from
frame to frame. `RecordedSwivel.up` holds, per frame, the world up direction in the
model's coordinates; `predict_swivel` groups frames whose up directions are within a
few degrees and gives each group an arm whose ``up`` is the group's mean, so the
potential-energy term sees the recorded trunk lean (``gravity="thorax"`` instead uses
the thorax's own up axis for every frame: the trunk taken as upright, as
`romkit.arm.score.score_motion` does).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from romkit.arm.costs import NaturalnessCost
from romkit.arm.ik import WristPose, solve_ik, swivel_angle_from_positions
from romkit.arm.joint_limits import JointLimits
from romkit.arm.model import ArmModel, arm_model_from_motion
from romkit.arm.swivel_cost import physical_limits
from romkit.arm.take import arm_trajectory_from_motion, resolve_arm_rig
from romkit.io.kinematics import Pose
from romkit.io.motion import Motion
from romkit.posture.swivel import search_swivel
from romkit.skeleton import chunks
from romkit.skeleton.calibration import Calibration

__all__ = [
    "GRAVITY_MODES",
    "RecordedSwivel",
    "SwivelPrediction",
    "physical_limits",
    "predict_swivel",
    "recorded_swivel",
    "swivel_error_degrees",
]

#: Where "up" is for the potential-energy term: the recorded world up per frame, or
#: the thorax's up axis (trunk upright).
GRAVITY_MODES = ("recorded", "thorax")
#: Up directions are grouped on a cube grid of this spacing (unit vectors): within a
#: group they differ by at most about 4 degrees.
UP_GRID = 0.07
#: Frames searched per `search_swivel` call.
CHUNK = 500


@dataclass(frozen=True)
class RecordedSwivel:
    """One arm of a take, frame by frame, in the arm model's frame.

    Attributes
    ----------
    arm : ArmModel
        Placed as in the reference frame, with the take's bone lengths.
    frames : ndarray of int, shape (n,)
        Frame indices of the take.
    pose : WristPose
        Recorded hand rotation and wrist position, shape (n,).
    elbow : ndarray, shape (n, 3)
        Recorded elbow.
    phi : ndarray, shape (n,)
        Recorded swivel angle, radians.
    radius : ndarray, shape (n,)
        Distance of the recorded elbow from the shoulder-wrist axis, metres.
    up : ndarray, shape (n, 3)
        World up direction in the model's coordinates.
    angles : ndarray, shape (n, 7)
        Recorded arm angles (IK at the recorded swivel angle), radians.
    """

    arm: ArmModel
    frames: np.ndarray
    pose: WristPose
    elbow: np.ndarray
    phi: np.ndarray
    radius: np.ndarray
    up: np.ndarray
    angles: np.ndarray

    def subset(self, keep: np.ndarray) -> RecordedSwivel:
        """The same arm with only the frames `keep` (an index or mask array)."""
        return RecordedSwivel(
            self.arm,
            self.frames[keep],
            WristPose(self.pose.rotation[keep], self.pose.position[keep]),
            self.elbow[keep],
            self.phi[keep],
            self.radius[keep],
            self.up[keep],
            self.angles[keep],
        )


def recorded_swivel(
    motion: Motion,
    side: str,
    frames: np.ndarray | None = None,
    *,
    reference_frame: int | None = None,
    world_up: ArrayLike = (0.0, 1.0, 0.0),
    rig=None,
    calibration: Calibration | None = None,
    pose: Pose | None = None,
) -> RecordedSwivel:
    """Wrist poses, elbows and swivel angles of one arm of a take.

    Parameters
    ----------
    motion : Motion
    side : {"left", "right"}
    frames : array of int, optional
        Frames to keep (all by default), e.g. without an inserted T-pose.
    reference_frame : int, optional
        Frame placing the arm model; the first of `frames` by default.
    world_up : array-like, shape (3,)
        The take's up direction (BVH and ASF/AMC are Y-up).
    rig : ArmRig, RigMapping or path, optional
        The arm's rig or a rig mapping file (docs/rigs.md); detected by default.
    calibration : Calibration, optional
        The take's calibration, if already computed (for a `rig` that is no `ArmRig`).
    pose : Pose, optional
        The whole take's forward kinematics with rotations, if already computed.

    Returns
    -------
    RecordedSwivel

    Notes
    -----
    Without `pose`, the frames are taken `FRAME_CHUNK` at a time, each chunk with its
    own forward kinematics, so memory stays bounded whatever the take's length.
    """
    frames = np.arange(motion.n_frames) if frames is None else np.asarray(frames, dtype=int)
    ref = int(frames[0]) if reference_frame is None else int(reference_frame)
    rig = resolve_arm_rig(motion, side, rig, calibration=calibration, pose=pose)
    arm = arm_model_from_motion(motion, side, frame=ref, rig=rig)
    up = np.asarray(world_up, dtype=float)
    if pose is not None:
        assert pose.rotations is not None, "Expected `pose` with rotations"
        n = frames.size
        run = n > 0 and np.array_equal(frames, np.arange(frames[0], frames[0] + n))
        sel: slice | np.ndarray = slice(int(frames[0]), int(frames[0]) + n) if run else frames
        parts = [_recorded(motion[sel], side, rig, arm, up, pose[sel])]
    else:
        step = chunks.FRAME_CHUNK
        parts = [
            _recorded(motion[frames[k : k + step]], side, rig, arm, up)
            for k in range(0, max(frames.size, 1), step)
        ]
    cat = [np.concatenate([part[i] for part in parts]) for i in range(7)]
    hand, wrist, elbow, phi, angles, radius, up_ = cat
    return RecordedSwivel(arm, frames, WristPose(hand, wrist), elbow, phi, radius, up_, angles)


def _recorded(
    part: Motion, side: str, rig, arm: ArmModel, world_up: np.ndarray, pose: Pose | None = None
) -> tuple:
    """`recorded_swivel`'s per-frame arrays of some frames (hand, wrist, elbow, phi, ...)."""
    traj = arm_trajectory_from_motion(part, side, rig=rig, pose=pose)
    A = arm.thorax @ np.swapaxes(traj.thorax, -1, -2)  # (n, 3, 3)

    def to_model(x: np.ndarray) -> np.ndarray:
        return arm.shoulder + np.einsum("fij,fj->fi", A, x - traj.shoulder)

    elbow, wrist = to_model(traj.elbow), to_model(traj.wrist)
    hand = A @ traj.segments[:, 2]
    phi = swivel_angle_from_positions(arm, elbow, wrist)
    angles = solve_ik(arm, WristPose(hand, wrist), phi).angles
    axis = wrist - arm.shoulder
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    e = elbow - arm.shoulder
    radius = np.linalg.norm(e - np.sum(e * axis, axis=-1, keepdims=True) * axis, axis=-1)
    up = A @ world_up
    up /= np.linalg.norm(up, axis=-1, keepdims=True)
    return hand, wrist, elbow, phi, angles, radius, up


def up_groups(up: np.ndarray, grid: float = UP_GRID) -> list[tuple[np.ndarray, np.ndarray]]:
    """Frames grouped by up direction: a list of (indices, mean unit up)."""
    key = np.round(np.asarray(up) / grid).astype(np.int64)
    _, inverse = np.unique(key, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    out = []
    for g in range(int(inverse.max()) + 1 if inverse.size else 0):
        idx = np.flatnonzero(inverse == g)
        m = up[idx].mean(axis=0)
        out.append((idx, m / np.linalg.norm(m)))
    return out


def arms_by_gravity(
    rec: RecordedSwivel, gravity: str = "recorded"
) -> list[tuple[np.ndarray, ArmModel]]:
    """(frame indices into `rec`, arm model) pairs, the arm's ``up`` set per `gravity`."""
    if gravity not in GRAVITY_MODES:
        raise ValueError(f"Expected `gravity` in {GRAVITY_MODES}, got {gravity!r}")
    n = rec.phi.shape[0]
    if gravity == "thorax":
        return [(np.arange(n), dataclasses.replace(rec.arm, up=rec.arm.thorax[:, 1]))]
    return [(idx, dataclasses.replace(rec.arm, up=u)) for idx, u in up_groups(rec.up)]


@dataclass(frozen=True)
class SwivelPrediction:
    """Predicted swivel angles of a `RecordedSwivel`'s frames.

    Attributes
    ----------
    phi : ndarray, shape (n,)
        Radians, in ``[-pi, pi)``.
    elbow : ndarray, shape (n, 3)
    relaxed : ndarray of bool, shape (n,)
        Frames with no swivel angle inside `limits`, searched in the relaxed box.
    """

    phi: np.ndarray
    elbow: np.ndarray
    relaxed: np.ndarray


def predict_swivel(
    rec: RecordedSwivel,
    make_cost: Callable[[ArmModel], NaturalnessCost],
    limits: JointLimits,
    *,
    relaxed: JointLimits | None = None,
    gravity: str = "recorded",
    method: str = "robust",
    chunk: int = CHUNK,
) -> SwivelPrediction:
    """Swivel angle of least cost for every frame's recorded wrist pose.

    Parameters
    ----------
    rec : RecordedSwivel
    make_cost : callable
        ``make_cost(arm)`` gives the cost for an arm (the arm's ``up`` differs by
        frame group, see `gravity`).
    limits : JointLimits
        The search's feasible box.
    relaxed : JointLimits, optional
        Box for the frames with no feasible swivel angle in `limits`;
        `physical_limits` by default.
    gravity : {"recorded", "thorax"}
    method : str
        Of `romkit.posture.swivel.search_swivel`.
    chunk : int
        Frames per search call.
    """

    relaxed = physical_limits() if relaxed is None else relaxed
    n = rec.phi.shape[0]
    phi = np.full(n, np.nan)
    elbow = np.full((n, 3), np.nan)
    used_relaxed = np.zeros(n, dtype=bool)
    for idx, arm in arms_by_gravity(rec, gravity):
        cost = make_cost(arm)
        for s in range(0, idx.size, chunk):
            sub = idx[s : s + chunk]
            pose = WristPose(rec.pose.rotation[sub], rec.pose.position[sub])
            res = search_swivel(arm, cost, pose, limits, method=method)
            phi[sub], elbow[sub] = res.phi, res.elbow
            bad = sub[~res.feasible]
            if bad.size:
                pose = WristPose(rec.pose.rotation[bad], rec.pose.position[bad])
                res = search_swivel(arm, cost, pose, relaxed, method=method)
                phi[bad], elbow[bad] = res.phi, res.elbow
                used_relaxed[bad] = True
    return SwivelPrediction(phi, elbow, used_relaxed)


def swivel_error_degrees(predicted: np.ndarray, recorded: np.ndarray) -> np.ndarray:
    """Absolute wrapped difference of swivel angles, degrees in ``[0, 180]``."""
    d = np.asarray(predicted, dtype=float) - np.asarray(recorded, dtype=float)
    return np.degrees(np.abs((d + np.pi) % (2 * np.pi) - np.pi))
