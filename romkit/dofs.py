"""Names of the arm's seven anatomical degrees of freedom (no dependencies).

Kept apart from `romkit.arm` so that `romkit.rom` can name the DOFs without
importing the arm package (which itself uses `romkit.arm.joint_limits`).
"""

__all__ = ["ARM_DOF_NAMES"]

#: Names of v0..v6, positive direction first.
ARM_DOF_NAMES = (
    "shoulder_flexion",
    "shoulder_abduction",
    "shoulder_internal_rotation",
    "elbow_flexion",
    "forearm_pronation",
    "wrist_palmar_flexion",
    "wrist_radial_deviation",
)
