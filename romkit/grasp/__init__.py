"""Grasp synthesis: primitives, the hand model, candidates, closing and solving one grasp.

The scene file format and solving a scene moved to `romkit.scene`, the swivel search
to `romkit.posture` (docs/architecture.md); their old names here still resolve, with a
DeprecationWarning, for one release.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from romkit._lazy import lazy_exports

if TYPE_CHECKING:
    from romkit.grasp.closing import HandGrasp, close_hand
    from romkit.grasp.frames import candidate_rotations, candidate_wrist_poses, grasp_frame
    from romkit.grasp.grasp_types import GRASP_TYPES, GraspType, wrist_in_grasp_frame
    from romkit.grasp.hand import HandModel
    from romkit.grasp.pipeline import GraspResult, solve_grasp
    from romkit.grasp.primitives import Box, Capsule, Cylinder, Sphere

__all__ = [
    "GRASP_TYPES",
    "Box",
    "Capsule",
    "Cylinder",
    "GraspResult",
    "GraspType",
    "HandGrasp",
    "HandModel",
    "Sphere",
    "candidate_rotations",
    "candidate_wrist_poses",
    "close_hand",
    "grasp_frame",
    "solve_grasp",
    "wrist_in_grasp_frame",
]

_WHERE = {
    "closing": (
        "HandGrasp",
        "close_hand",
    ),
    "frames": (
        "candidate_rotations",
        "candidate_wrist_poses",
        "grasp_frame",
    ),
    "grasp_types": (
        "GRASP_TYPES",
        "GraspType",
        "wrist_in_grasp_frame",
    ),
    "hand": ("HandModel",),
    "pipeline": (
        "GraspResult",
        "solve_grasp",
    ),
    "primitives": (
        "Box",
        "Capsule",
        "Cylinder",
        "Sphere",
    ),
}

# Moved to higher layers (issue 15): resolve with a DeprecationWarning until romkit 0.3.
_MOVED = {
    **dict.fromkeys(("Scene", "SceneError", "load_scene", "scene_from_dict"), "romkit.scene.model"),
    **dict.fromkeys(
        ("SceneSolution", "result_dict", "solve_scene", "write_results"), "romkit.scene.solve"
    ),
    **dict.fromkeys(("SwivelSearchResult", "search_swivel"), "romkit.posture.swivel"),
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _WHERE, _MOVED)
