"""The skeleton's anatomy: its arm chains, hands, calibration pose, rig files, take summaries.

`Skeleton`, `Motion` and `forward_kinematics` (the data model the readers produce) live in
`romkit.io` and are re-exported here.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from romkit._lazy import lazy_exports

if TYPE_CHECKING:
    from romkit.io.hierarchy import CHANNEL_NAMES, Skeleton
    from romkit.io.kinematics import (
        Pose,
        forward_kinematics,
        rest_pose_positions,
        standing_height,
        up_axis,
    )
    from romkit.io.motion import Motion
    from romkit.skeleton.arms import ArmChain, find_arm, find_arms
    from romkit.skeleton.summary import TakeSummary, format_summary, summarize_motion

__all__ = [
    "CHANNEL_NAMES",
    "ArmChain",
    "Motion",
    "Pose",
    "Skeleton",
    "TakeSummary",
    "find_arm",
    "find_arms",
    "format_summary",
    "forward_kinematics",
    "rest_pose_positions",
    "standing_height",
    "summarize_motion",
    "up_axis",
]

_WHERE = {
    "arms": (
        "ArmChain",
        "find_arm",
        "find_arms",
    ),
    "romkit.io.kinematics": (
        "Pose",
        "forward_kinematics",
        "rest_pose_positions",
        "standing_height",
        "up_axis",
    ),
    "romkit.io.hierarchy": (
        "CHANNEL_NAMES",
        "Skeleton",
    ),
    "romkit.io.motion": ("Motion",),
    "summary": (
        "TakeSummary",
        "format_summary",
        "summarize_motion",
    ),
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _WHERE)
