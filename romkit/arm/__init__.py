"""The arm: anatomical angles, model and kinematics, swivel-angle IK, naturalness costs."""

from __future__ import annotations

from typing import TYPE_CHECKING

from romkit._lazy import lazy_exports

if TYPE_CHECKING:
    from romkit.arm.angles import (
        ARM_DOF_NAMES,
        anatomical_zero_axes,
        arm_angles_from_segment_rotations,
        mirror_rotations,
        segment_rotations_from_arm_angles,
        thorax_from_directions,
    )
    from romkit.arm.anthropometry import DE_LEVA_1996, DE_LEVA_1996_SOURCE, segment_parameters
    from romkit.arm.costs import (
        DensityModel,
        NaturalnessCost,
        density_cost,
        discomfort_cost,
        displacement_cost,
        potential_energy_cost,
    )
    from romkit.arm.feasible import FeasibleSwivel, feasible_swivel
    from romkit.arm.ik import (
        IKReason,
        IKResult,
        PreparedIK,
        WristPose,
        solve_ik,
        swivel_angle_from_positions,
        swivel_reference,
    )
    from romkit.arm.model import (
        ArmFK,
        ArmModel,
        segment_directions_from_arm_angles,
    )

__all__ = [
    "ARM_DOF_NAMES",
    "DE_LEVA_1996",
    "DE_LEVA_1996_SOURCE",
    "ArmFK",
    "ArmModel",
    "DensityModel",
    "FeasibleSwivel",
    "IKReason",
    "IKResult",
    "NaturalnessCost",
    "PreparedIK",
    "WristPose",
    "anatomical_zero_axes",
    "arm_angles_from_segment_rotations",
    "density_cost",
    "discomfort_cost",
    "displacement_cost",
    "feasible_swivel",
    "mirror_rotations",
    "potential_energy_cost",
    "segment_directions_from_arm_angles",
    "segment_parameters",
    "segment_rotations_from_arm_angles",
    "solve_ik",
    "swivel_angle_from_positions",
    "swivel_reference",
    "thorax_from_directions",
]

_WHERE = {
    "angles": (
        "ARM_DOF_NAMES",
        "anatomical_zero_axes",
        "arm_angles_from_segment_rotations",
        "mirror_rotations",
        "segment_rotations_from_arm_angles",
        "thorax_from_directions",
    ),
    "anthropometry": (
        "DE_LEVA_1996",
        "DE_LEVA_1996_SOURCE",
        "segment_parameters",
    ),
    "costs": (
        "DensityModel",
        "NaturalnessCost",
        "density_cost",
        "discomfort_cost",
        "displacement_cost",
        "potential_energy_cost",
    ),
    "feasible": (
        "FeasibleSwivel",
        "feasible_swivel",
    ),
    "ik": (
        "IKReason",
        "IKResult",
        "PreparedIK",
        "WristPose",
        "solve_ik",
        "swivel_angle_from_positions",
        "swivel_reference",
    ),
    "model": (
        "ArmFK",
        "ArmModel",
        "segment_directions_from_arm_angles",
    ),
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _WHERE)
