"""Skeletons, motions and forward kinematics."""

from __future__ import annotations

from typing import TYPE_CHECKING

from romkit._lazy import lazy_exports

if TYPE_CHECKING:
    from romkit.skeleton.arms import ArmChain, find_arm, find_arms
    from romkit.skeleton.kinematics import (
        Pose,
        forward_kinematics,
        rest_pose_positions,
        standing_height,
        up_axis,
    )
    from romkit.skeleton.model import CHANNEL_NAMES, Skeleton
    from romkit.skeleton.motion import Motion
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
    "kinematics": (
        "Pose",
        "forward_kinematics",
        "rest_pose_positions",
        "standing_height",
        "up_axis",
    ),
    "model": (
        "CHANNEL_NAMES",
        "Skeleton",
    ),
    "motion": ("Motion",),
    "summary": (
        "TakeSummary",
        "format_summary",
        "summarize_motion",
    ),
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _WHERE)
