"""Pictures: ROM spheres and volumes, arm poses (pyvista), cost and limit plots (matplotlib).

pyvista functions take ``plotter=None`` and return the plotter, matplotlib ones take
``ax=None`` (or ``axes`` / ``fig``) and return what they drew into, so notebooks can
compose them. Without a display, new plotters render off-screen; `save_png` writes one
to a PNG atomically. Submodules load on first use, so the matplotlib plots do not
import pyvista.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from romkit.viz.plots import (
        plot_candidate_costs,
        plot_endpoint_corner,
        plot_limits,
        plot_swivel_cost,
        plot_swivel_cost_presets,
    )
    from romkit.viz.pose3d import PoseScene, SwivelCircle, plot_pose, pose_scene_from_motion
    from romkit.viz.render import has_display, new_plotter, opengl_available, save_png
    from romkit.viz.rom3d import plot_rom_volume, plot_swing_density
    from romkit.viz.rom_data import hpd_thresholds, swing_directions, swing_marginal

__all__ = [
    "PoseScene",
    "SwivelCircle",
    "has_display",
    "hpd_thresholds",
    "new_plotter",
    "opengl_available",
    "plot_candidate_costs",
    "plot_endpoint_corner",
    "plot_limits",
    "plot_pose",
    "plot_rom_volume",
    "plot_swing_density",
    "plot_swivel_cost",
    "plot_swivel_cost_presets",
    "pose_scene_from_motion",
    "save_png",
    "swing_directions",
    "swing_marginal",
]

_WHERE = {
    "plot_candidate_costs": "plots",
    "plot_endpoint_corner": "plots",
    "plot_limits": "plots",
    "plot_swivel_cost": "plots",
    "plot_swivel_cost_presets": "plots",
    "PoseScene": "pose3d",
    "SwivelCircle": "pose3d",
    "plot_pose": "pose3d",
    "pose_scene_from_motion": "pose3d",
    "has_display": "render",
    "new_plotter": "render",
    "opengl_available": "render",
    "save_png": "render",
    "plot_rom_volume": "rom3d",
    "plot_swing_density": "rom3d",
    "hpd_thresholds": "rom_data",
    "swing_directions": "rom_data",
    "swing_marginal": "rom_data",
}


def __getattr__(name: str):
    try:
        module = _WHERE[name]
    except KeyError:
        raise AttributeError(f"module 'romkit.viz' has no attribute {name!r}") from None
    try:
        imported = importlib.import_module(f"romkit.viz.{module}")
    except ModuleNotFoundError as exc:
        if (exc.name or "").split(".")[0] not in ("pyvista", "vtk", "matplotlib"):
            raise
        raise ModuleNotFoundError(
            f"romkit.viz.{name} needs {exc.name}, part of the optional viz extra: "
            "pip install 'romkit[viz]'",
            name=exc.name,
        ) from exc
    value = getattr(imported, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
