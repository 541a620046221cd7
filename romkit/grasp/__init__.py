"""Grasp synthesis: scenes, primitives, the hand model, candidates and the swivel search."""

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
    from romkit.grasp.scene import Scene, SceneError, load_scene, scene_from_dict
    from romkit.grasp.scene_solve import SceneSolution, result_dict, solve_scene, write_results
    from romkit.grasp.solver import SwivelSearchResult, search_swivel

__all__ = [
    "GRASP_TYPES",
    "Box",
    "Capsule",
    "Cylinder",
    "GraspResult",
    "GraspType",
    "HandGrasp",
    "HandModel",
    "Scene",
    "SceneError",
    "SceneSolution",
    "Sphere",
    "SwivelSearchResult",
    "candidate_rotations",
    "candidate_wrist_poses",
    "close_hand",
    "grasp_frame",
    "load_scene",
    "result_dict",
    "scene_from_dict",
    "search_swivel",
    "solve_grasp",
    "solve_scene",
    "wrist_in_grasp_frame",
    "write_results",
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
    "scene": (
        "Scene",
        "SceneError",
        "load_scene",
        "scene_from_dict",
    ),
    "scene_solve": (
        "SceneSolution",
        "result_dict",
        "solve_scene",
        "write_results",
    ),
    "solver": (
        "SwivelSearchResult",
        "search_swivel",
    ),
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _WHERE)
