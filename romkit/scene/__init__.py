"""Scenes: the scene file format (YAML/JSON), solving a scene and writing its results.

A scene (docs/scene-format.md) names a body, objects and grasps; `load_scene` parses
and validates it, `solve_scene` solves each grasp with `romkit.grasp` and
`write_results` writes result.json, the BVH and pictures.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from romkit._lazy import lazy_exports

if TYPE_CHECKING:
    from romkit.scene.model import Scene, SceneError, load_scene, scene_from_dict
    from romkit.scene.solve import SceneSolution, result_dict, solve_scene, write_results

__all__ = [
    "Scene",
    "SceneError",
    "SceneSolution",
    "load_scene",
    "result_dict",
    "scene_from_dict",
    "solve_scene",
    "write_results",
]

_WHERE = {
    "model": ("Scene", "SceneError", "load_scene", "scene_from_dict"),
    "solve": ("SceneSolution", "result_dict", "solve_scene", "write_results"),
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _WHERE)
