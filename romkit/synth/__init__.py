"""Synthetic takes with a known range of motion (ground truth for fitting).

`SyntheticROM` is the truth (box of limits, shoulder swing cone, swing-dependent
axial rotation range, measurement noise), `Exploration` how an arm explores it,
`generate_take` / `write_take` make a take of a CMU-like body and its
``.truth.json``; `read_truth` reads one back.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from romkit._lazy import lazy_exports

if TYPE_CHECKING:
    from romkit.synth.body import HIPS_HEIGHT, rest_motion, synthetic_skeleton
    from romkit.synth.explore import (
        EXPLORATION_STYLES,
        Exploration,
        explore_arm,
        latent_signals,
        positions_from_latent,
        postures_from_positions,
        triangle_wave,
    )
    from romkit.synth.rom import DEFAULT_SIGMA, SyntheticROM, default_swing_knots, humerus_direction
    from romkit.synth.take import (
        IDLE_ARM,
        TRUNK_SWAY,
        TRUTH_FORMAT,
        generate_take,
        read_truth,
        synthetic_arm_angles,
        truth_path,
        write_take,
    )

__all__ = [
    "DEFAULT_SIGMA",
    "EXPLORATION_STYLES",
    "HIPS_HEIGHT",
    "IDLE_ARM",
    "TRUNK_SWAY",
    "TRUTH_FORMAT",
    "Exploration",
    "SyntheticROM",
    "default_swing_knots",
    "explore_arm",
    "generate_take",
    "humerus_direction",
    "latent_signals",
    "positions_from_latent",
    "postures_from_positions",
    "read_truth",
    "rest_motion",
    "synthetic_arm_angles",
    "synthetic_skeleton",
    "triangle_wave",
    "truth_path",
    "write_take",
]

_WHERE = {
    "body": (
        "HIPS_HEIGHT",
        "rest_motion",
        "synthetic_skeleton",
    ),
    "explore": (
        "EXPLORATION_STYLES",
        "Exploration",
        "explore_arm",
        "latent_signals",
        "positions_from_latent",
        "postures_from_positions",
        "triangle_wave",
    ),
    "rom": (
        "DEFAULT_SIGMA",
        "SyntheticROM",
        "default_swing_knots",
        "humerus_direction",
    ),
    "take": (
        "IDLE_ARM",
        "TRUNK_SWAY",
        "TRUTH_FORMAT",
        "generate_take",
        "read_truth",
        "synthetic_arm_angles",
        "truth_path",
        "write_take",
    ),
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _WHERE)
