"""Grasp scenes: the YAML file that states a body, objects and the grasp to solve.

`load_scene` reads a scene file with ``yaml.safe_load`` (no Python tags) and validates
it; `scene_from_dict` does the same for data built in code. Every problem is reported
at once, each on its own line naming its key path and what was expected::

    scene.yaml: objects[1].radius: expected a positive number, got -0.02

The result is a `Scene` of plain frozen dataclasses in SI units (metres, radians).
The format is documented in ``docs/scene-format.md``. The parts are defined in
`romkit.scene.specs`, the parsing of each section is in `romkit.scene.parse`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from romkit.arm.anthropometry import (
    SHOULDER_HALF_WIDTH_RATIO,
    SHOULDER_HEIGHT_RATIO,
    anthropometric_shoulder,
)
from romkit.errors import RomkitWarning
from romkit.scene.parse import parse_scene
from romkit.scene.specs import (
    BodySpec,
    CandidateSpec,
    CostSpec,
    GraspPointSpec,
    GraspSpec,
    ObjectSpec,
    OutputSpec,
    SolverSpec,
    _Spec,
)
from romkit.scene.yamlfile import MAX_SCENE_BYTES, MAX_SCENE_DEPTH, read_scene_data

__all__ = [
    "MAX_SCENE_BYTES",
    "MAX_SCENE_DEPTH",
    "SHOULDER_HALF_WIDTH_RATIO",
    "SHOULDER_HEIGHT_RATIO",
    "BodySpec",
    "CandidateSpec",
    "CostSpec",
    "GraspPointSpec",
    "GraspSpec",
    "ObjectSpec",
    "OutputSpec",
    "Scene",
    "SceneError",
    "SceneUnitWarning",
    "SolverSpec",
    "anthropometric_shoulder",
    "load_scene",
    "scene_from_dict",
]


class SceneError(ValueError):
    """A scene file or dict does not follow the scene format.

    Parameters
    ----------
    path : str
        The file (or the `source` given to `scene_from_dict`).
    problems : list of (str, str)
        ``(key path, what was expected)`` for every problem; the key path is ``""``
        for the scene as a whole.

    Attributes
    ----------
    path : str
    key : str
        Key path of the first problem, e.g. ``"objects[1].radius"``.
    problems : list of (str, str)
    """

    def __init__(self, path: str, problems: list[tuple[str, str]]):
        self.path = str(path)
        self.problems = list(problems)
        self.key = self.problems[0][0] if self.problems else ""
        lines = [f"{self.path}: {k}: {m}" if k else f"{self.path}: {m}" for k, m in problems]
        super().__init__("\n".join(lines))

    def __reduce__(self):
        return (type(self), (self.path, self.problems))


class SceneUnitWarning(RomkitWarning):
    """A scene value is valid but looks like it is in another unit than ``units`` says."""


@dataclass(frozen=True, eq=False)
class Scene(_Spec):
    """A validated grasp scene in SI units.

    Attributes
    ----------
    path : Path or None
        The scene file (None for `scene_from_dict`); not compared.
    units : {"m", "cm", "mm"}
        The unit the file was written in (values here are in metres); not compared.
    body : BodySpec
    arm_side : {"left", "right", "both"}
        ``both``: solve both arms and keep the better.
    rom : Path or None
        Absolute path of the learnt ROM model; None for the shipped default.
    objects : tuple of ObjectSpec
    grasp : GraspSpec
    candidates : CandidateSpec
    solver : SolverSpec
    cost : CostSpec
    output : OutputSpec
    """

    path: Path | None = field(compare=False)
    units: str = field(compare=False)
    body: BodySpec
    arm_side: str
    rom: Path | None
    objects: tuple[ObjectSpec, ...]
    grasp: GraspSpec
    candidates: CandidateSpec
    solver: SolverSpec
    cost: CostSpec
    output: OutputSpec

    @property
    def grasp_object(self) -> ObjectSpec:
        """The object named by ``grasp.object``."""
        return next(o for o in self.objects if o.name == self.grasp.object)

    def grasp_point(self) -> tuple[np.ndarray, np.ndarray]:
        """World grasp point and outward unit normal there, metres.

        Surface coordinates are evaluated with `ObjectSpec.surface_point`; a ``near``
        point is projected onto the object with `romkit.grasp.primitives`.
        """
        obj, point = self.grasp_object, self.grasp.point
        if point.kind == "surface":
            return obj.surface_point(point.coords)
        return obj.to_primitive().project(point.near)

    def to_dict(self) -> dict:
        """Scene data (``units: m``, degrees, absolute paths) that gives this scene back.

        ``scene_from_dict(scene.to_dict()) == scene``; the result is plain Python
        (``yaml.safe_dump`` writes it).
        """
        b = self.body
        if b.kind == "skeleton":
            body = {"skeleton": str(b.skeleton), "frame": b.frame}
        else:
            body = {"stature": b.stature}
        body.update(mass=b.mass, sex=b.sex, arm=self.arm_side)
        c, s, o = self.candidates, self.solver, self.output
        rng = [float(np.degrees(x)) for x in c.range]
        return {
            "units": "m",
            "body": body,
            "rom": "default" if self.rom is None else str(self.rom),
            "objects": [obj.to_dict() for obj in self.objects],
            "grasp": {
                "object": self.grasp.object,
                "type": self.grasp.type,
                "point": self.grasp.point.to_dict(),
            },
            "candidates": {
                "axes": list(c.axes),
                "range": rng,
                "step": float(np.degrees(c.step)),
            },
            "solver": {
                "method": s.method,
                "scan": s.scan,
                "basins": s.basins,
                "tolerance": s.tolerance,
                "max_iterations": s.max_iterations,
            },
            "cost": {"preset": self.cost.preset, "weights": dict(self.cost.weights)},
            "output": {
                "directory": str(o.directory),
                "json": o.json,
                "bvh": o.bvh,
                "render": o.render,
            },
        }


def _build(data: object, base_dir: Path, source: str, path: Path | None) -> Scene:
    kwargs, problems, unit_warnings = parse_scene(data, base_dir)
    for key, message in unit_warnings:
        warnings.warn(f"{source}: {key}: {message}", SceneUnitWarning, stacklevel=3)
    if problems:
        raise SceneError(source, problems)
    return Scene(path=path, **kwargs)


def scene_from_dict(
    data: dict, base_dir: str | Path | None = None, source: str = "<dict>"
) -> Scene:
    """Validate scene data built in code (the same format as a scene file).

    Parameters
    ----------
    data : dict
        As ``yaml.safe_load`` gives for a scene file; lists may also be tuples or
        arrays.
    base_dir : path-like, optional
        Directory that relative paths (``body.skeleton``, ``rom``,
        ``output.directory``) are relative to; the working directory by default.
    source : str
        Names the data in error messages.

    Returns
    -------
    Scene
        With ``path=None``.

    Raises
    ------
    SceneError
        Listing every problem, one per line.

    Warns
    -----
    SceneUnitWarning
        For each value that looks like it is in another unit.
    """
    base = Path.cwd() if base_dir is None else Path(base_dir)
    return _build(data, base.resolve(), source, None)


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file (YAML, read with ``yaml.safe_load``).

    Parameters
    ----------
    path : path-like

    Returns
    -------
    Scene
        Relative paths in the file are resolved against the file's directory.

    Raises
    ------
    SceneError
        If the file is not valid YAML (Python tags included: they are refused), repeats
        a key, is larger than `MAX_SCENE_BYTES` or nested deeper than `MAX_SCENE_DEPTH`,
        or is not a valid scene; every problem is listed, one per line.
    FileNotFoundError
        If the file does not exist.

    Warns
    -----
    SceneUnitWarning
        For each value that looks like it is in another unit.
    """
    p = Path(path)
    data, problems = read_scene_data(p)
    if problems:
        raise SceneError(str(p), problems)
    return _build(data, p.parent.resolve(), str(p), p.resolve())
