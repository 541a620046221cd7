"""Reading and writing motion-capture files."""

from __future__ import annotations

from typing import TYPE_CHECKING

from romkit._lazy import lazy_exports
from romkit.errors import ASFParseError, BVHParseError, FrameCountWarning, MocapParseError

if TYPE_CHECKING:
    from romkit.io.asf import read_asf_amc
    from romkit.io.bvh import motion_from_channels, read_bvh
    from romkit.io.bvh_write import write_bvh
    from romkit.io.units import UNIT_SCALES, detect_unit

__all__ = [
    "UNIT_SCALES",
    "ASFParseError",
    "BVHParseError",
    "FrameCountWarning",
    "MocapParseError",
    "detect_unit",
    "motion_from_channels",
    "read_asf_amc",
    "read_bvh",
    "write_bvh",
]

_WHERE = {
    "asf": ("read_asf_amc",),
    "bvh": (
        "motion_from_channels",
        "read_bvh",
    ),
    "bvh_write": ("write_bvh",),
    "units": (
        "UNIT_SCALES",
        "detect_unit",
    ),
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _WHERE)
