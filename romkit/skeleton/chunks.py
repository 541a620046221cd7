"""A take in chunks of frames, each with its forward kinematics.

Whole-take forward kinematics with rotations holds ``n_frames x n_joints x 9`` floats
(2.2 GB for 1e6 frames of a 31-joint skeleton). The per-frame stages that need world
rotations (arm angles, joint rotations, the rig's twist fit) run over `pose_chunks`
instead: a take of at most `FRAME_CHUNK` frames is one chunk with one FK (shared by
every stage), a longer one is cut into chunks of that many frames, each vectorised, so
their memory is bounded whatever the take's length.
"""

from __future__ import annotations

from collections.abc import Iterator

from romkit.io.kinematics import Pose, forward_kinematics
from romkit.io.motion import Motion

__all__ = ["FRAME_CHUNK", "SHARED_JOINTS", "pose_chunks", "shares_one_fk"]

#: Frames per chunk: FK with rotations of a 31-joint skeleton is ~100 MB per chunk.
FRAME_CHUNK = 1 << 15
#: `shares_one_fk`: up to ``FRAME_CHUNK * SHARED_JOINTS`` joint-frames (4.2e6, ~400 MB
#: of positions and rotations; 135k frames of a 31-joint skeleton) a take's forward
#: kinematics is computed once and shared by every per-frame stage of a fit.
SHARED_JOINTS = 128


def shares_one_fk(motion: Motion) -> bool:
    """Whether a take is short enough for one whole-take FK shared by every stage.

    Parameters
    ----------
    motion : Motion

    Returns
    -------
    bool
        ``n_frames * n_joints <= FRAME_CHUNK * SHARED_JOINTS``; longer takes are
        processed in chunks of `FRAME_CHUNK` frames (`pose_chunks`), memory bounded.
    """
    return motion.n_frames * len(motion.skeleton.names) <= FRAME_CHUNK * SHARED_JOINTS


def pose_chunks(
    motion: Motion,
    pose: Pose | None = None,
    *,
    chunk: int | None = None,
    end_sites: bool = False,
    rotations: bool = True,
) -> Iterator[tuple[Motion, Pose]]:
    """The take's frames in chunks, each with its forward kinematics.

    Parameters
    ----------
    motion : Motion
    pose : Pose, optional
        The whole take's forward kinematics with rotations, if already computed: then
        the take is one chunk with this pose.
    chunk : int, optional
        Frames per chunk of a take without `pose` (default `FRAME_CHUNK`); a take of at
        most this many frames is one chunk.
    end_sites : bool
        Also compute the End Sites' positions.
    rotations : bool
        Also compute the world rotations (see `forward_kinematics`); False for
        positions only.

    Yields
    ------
    motion : Motion
        The chunk's frames (a view of the take's).
    pose : Pose
        Their forward kinematics.
    """
    chunk = FRAME_CHUNK if chunk is None else int(chunk)
    if chunk < 1:
        raise ValueError(f"Expected `chunk` >= 1, got {chunk}")
    if pose is not None:
        yield motion, pose
        return
    n = motion.n_frames
    if n <= chunk:
        yield motion, forward_kinematics(motion, end_sites=end_sites, rotations=rotations)
        return
    for start in range(0, n, chunk):
        part = motion[start : start + chunk]
        yield part, forward_kinematics(part, end_sites=end_sites, rotations=rotations)
