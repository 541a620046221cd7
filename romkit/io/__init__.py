"""Motion-capture takes: the files (BVH, ASF/AMC) and the data model they decode to.

`Skeleton` (the joint hierarchy), `Motion` (its channels over frames), rotations and
`forward_kinematics` live here, the lowest layer; `romkit.skeleton` builds on them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from romkit._lazy import lazy_exports
from romkit.errors import ASFParseError, BVHParseError, FrameCountWarning, MocapParseError

if TYPE_CHECKING:
    from romkit.io.asf import read_asf_amc
    from romkit.io.bvh import motion_from_channels, read_bvh
    from romkit.io.bvh_write import write_bvh
    from romkit.io.hierarchy import CHANNEL_NAMES, Skeleton
    from romkit.io.kinematics import Pose, forward_kinematics, rest_pose_positions
    from romkit.io.motion import Motion
    from romkit.io.units import UNIT_SCALES, detect_unit

__all__ = [
    "CHANNEL_NAMES",
    "UNIT_SCALES",
    "ASFParseError",
    "BVHParseError",
    "FrameCountWarning",
    "MocapParseError",
    "Motion",
    "Pose",
    "Skeleton",
    "detect_unit",
    "forward_kinematics",
    "motion_from_channels",
    "read_asf_amc",
    "read_bvh",
    "rest_pose_positions",
    "write_bvh",
]

_WHERE = {
    "asf": ("read_asf_amc",),
    "bvh": (
        "motion_from_channels",
        "read_bvh",
    ),
    "bvh_write": ("write_bvh",),
    "hierarchy": ("CHANNEL_NAMES", "Skeleton"),
    "kinematics": ("Pose", "forward_kinematics", "rest_pose_positions"),
    "motion": ("Motion",),
    "units": (
        "UNIT_SCALES",
        "detect_unit",
    ),
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _WHERE)
