"""Range of motion: learnt joint densities and limits, and clinical reference limits."""

from __future__ import annotations

from typing import TYPE_CHECKING

from romkit._lazy import lazy_exports

if TYPE_CHECKING:
    from romkit.arm.joint_limits import (
        AAOS_1965,
        AAOS_1965_SOURCE,
        JARM_1995,
        JARM_1995_SOURCE,
        REFERENCE_TABLES,
        ClinicalMeasure,
        JointLimits,
        aaos_1965_limits,
        jarm_1995_limits,
        limits_from_reference,
    )
    from romkit.rom.circular import CircularKDE
    from romkit.rom.density import SwingTwistDensity
    from romkit.rom.fitting import FitResult, fit_takes
    from romkit.rom.hinge import HingeDensity
    from romkit.rom.limits import (
        ConvergenceWarning,
        EndpointEstimator,
        LearntLimits,
        estimate_limits,
    )
    from romkit.rom.model import RomModel
    from romkit.rom.modelfile import RomModelFileError
    from romkit.rom.sphere import SphereKDE
    from romkit.rom.swing_twist import quat_from_swing_twist, swing_twist_from_quat
    from romkit.rom.takes import inserted_tpose_frames

__all__ = [
    "AAOS_1965",
    "AAOS_1965_SOURCE",
    "JARM_1995",
    "JARM_1995_SOURCE",
    "REFERENCE_TABLES",
    "CircularKDE",
    "ClinicalMeasure",
    "ConvergenceWarning",
    "EndpointEstimator",
    "FitResult",
    "HingeDensity",
    "JointLimits",
    "LearntLimits",
    "RomModel",
    "RomModelFileError",
    "SphereKDE",
    "SwingTwistDensity",
    "aaos_1965_limits",
    "estimate_limits",
    "fit_takes",
    "inserted_tpose_frames",
    "jarm_1995_limits",
    "limits_from_reference",
    "quat_from_swing_twist",
    "swing_twist_from_quat",
]

_WHERE = {
    "circular": ("CircularKDE",),
    "density": ("SwingTwistDensity",),
    "fitting": (
        "FitResult",
        "fit_takes",
    ),
    "hinge": ("HingeDensity",),
    "limits": (
        "ConvergenceWarning",
        "EndpointEstimator",
        "LearntLimits",
        "estimate_limits",
    ),
    "model": ("RomModel",),
    "modelfile": ("RomModelFileError",),
    "romkit.arm.joint_limits": (
        "AAOS_1965",
        "AAOS_1965_SOURCE",
        "JARM_1995",
        "JARM_1995_SOURCE",
        "REFERENCE_TABLES",
        "ClinicalMeasure",
        "JointLimits",
        "aaos_1965_limits",
        "jarm_1995_limits",
        "limits_from_reference",
    ),
    "sphere": ("SphereKDE",),
    "swing_twist": (
        "quat_from_swing_twist",
        "swing_twist_from_quat",
    ),
    "takes": ("inserted_tpose_frames",),
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _WHERE)
