"""Old homes of moved modules (issue 15), importable for one more release.

`MOVED_MODULES` maps each old module name to its new home. A meta path finder
(installed by ``romkit/__init__.py``) makes ``import romkit.grasp.solver`` return a
small stand-in module whose attributes are those of the new home, each access issuing
a DeprecationWarning that names the new home. The old files are gone, so git sees
the moves as renames. docs/architecture.md lists the moves; the stand-ins go in
romkit 0.3 (`romkit._lazy.REMOVED_IN`).

No library module imports an old home (tests/test_architecture.py checks it).
"""

from __future__ import annotations

import importlib
import importlib.machinery
import sys
import types
import warnings
from typing import Any

from romkit._lazy import deprecated_name

__all__ = ["MOVED_MODULES", "install"]

MOVED_MODULES: dict[str, str] = {
    "romkit.arm.swivel_predict": "romkit.posture.swivel_predict",
    "romkit.grasp.scene": "romkit.scene.model",
    "romkit.grasp.scene_parse": "romkit.scene.parse",
    "romkit.grasp.scene_schema": "romkit.scene.schema",
    "romkit.grasp.scene_solve": "romkit.scene.solve",
    "romkit.grasp.scene_specs": "romkit.scene.specs",
    "romkit.grasp.scene_surface": "romkit.scene.surface",
    "romkit.grasp.scene_yaml": "romkit.scene.yamlfile",
    "romkit.grasp.search": "romkit.posture.scan",
    "romkit.grasp.solver": "romkit.posture.swivel",
    "romkit.grasp.solver_reference": "romkit.posture.swivel_reference",
    "romkit.rom.reference": "romkit.arm.joint_limits",
    "romkit.skeleton.kinematics": "romkit.io.kinematics",
    "romkit.skeleton.model": "romkit.io.hierarchy",
    "romkit.skeleton.motion": "romkit.io.motion",
    "romkit.skeleton.rotations": "romkit.io.rotations",
}


class _MovedLoader:
    """Loads the stand-in of one old module name."""

    def __init__(self, new: str) -> None:
        self.new = new

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType | None:
        return None  # the default module object

    def exec_module(self, module: types.ModuleType) -> None:
        old, new = module.__name__, self.new
        module.__doc__ = f"Deprecated old home of :mod:`{new}` (moved in issue 15)."

        def __getattr__(name: str) -> Any:
            if name.startswith("__"):
                raise AttributeError(name)
            value = getattr(importlib.import_module(new), name)
            warnings.warn(
                deprecated_name(f"{old}.{name}", f"{new}.{name}"), DeprecationWarning, stacklevel=2
            )
            return value

        def __dir__() -> list[str]:
            return dir(importlib.import_module(new))

        setattr(module, "__getattr__", __getattr__)  # noqa: B010 (a module's PEP 562 hook)
        setattr(module, "__dir__", __dir__)  # noqa: B010


class _MovedFinder:
    """A meta path finder that knows only the names in `MOVED_MODULES`."""

    def find_spec(
        self, fullname: str, path: object = None, target: object = None
    ) -> importlib.machinery.ModuleSpec | None:
        new = MOVED_MODULES.get(fullname)
        if new is None:
            return None
        return importlib.machinery.ModuleSpec(fullname, _MovedLoader(new))  # type: ignore[arg-type]


def install() -> None:
    """Put the finder of old module names on `sys.meta_path` (once)."""
    if not any(isinstance(f, _MovedFinder) for f in sys.meta_path):
        sys.meta_path.append(_MovedFinder())
