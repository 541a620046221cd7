"""Plain frozen dataclasses of a grasp scene's parts, in SI units (metres, radians).

They compare with a tolerance: numbers agree to 1e-12 (relative or absolute), so the
same scene written in cm and in m gives equal specs. `romkit.scene.model` builds them
from scene files; see there and ``docs/scene-format.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, is_dataclass
from pathlib import Path

import numpy as np

from romkit.scene.surface import surface_point

__all__ = [
    "BodySpec",
    "CandidateSpec",
    "CostSpec",
    "GraspPointSpec",
    "GraspSpec",
    "ObjectSpec",
    "OutputSpec",
    "SolverSpec",
]

_RTOL = _ATOL = 1e-12


def _close(a: object, b: object) -> bool:
    if is_dataclass(a) or is_dataclass(b):
        return type(a) is type(b) and a == b
    if isinstance(a, dict) or isinstance(b, dict):
        return (
            isinstance(a, dict)
            and isinstance(b, dict)
            and a.keys() == b.keys()
            and all(_close(a[k], b[k]) for k in a)
        )
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and bool(np.allclose(a, b, rtol=_RTOL, atol=_ATOL))
    if isinstance(a, tuple) or isinstance(b, tuple):
        return (
            isinstance(a, tuple)
            and isinstance(b, tuple)
            and len(a) == len(b)
            and all(_close(x, y) for x, y in zip(a, b, strict=True))
        )
    if isinstance(a, float) or isinstance(b, float):
        if isinstance(a, (bool, str)) or isinstance(b, (bool, str)) or a is None or b is None:
            return False
        return math.isclose(a, b, rel_tol=_RTOL, abs_tol=_ATOL)
    return a == b


class _Spec:
    """Equality of specs: numbers agree to 1e-12 (relative or absolute).

    So the same scene written in cm and in m compares equal. Fields declared with
    ``compare=False`` (where a scene came from) are not compared.
    """

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return all(
            _close(getattr(self, f.name), getattr(other, f.name)) for f in fields(self) if f.compare
        )

    __hash__ = None  # type: ignore[assignment]


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _deg(x: float) -> float:
    return float(np.degrees(x))


@dataclass(frozen=True, eq=False)
class BodySpec(_Spec):
    """The subject.

    Attributes
    ----------
    kind : {"skeleton", "anthropometric"}
    skeleton : Path or None
        Absolute path of the take (BVH, or AMC beside its ASF) for a skeleton body.
    frame : int
        Frame of the take whose posture places the shoulder and thorax (0 for an
        anthropometric body).
    stature : float or None
        Metres, for an anthropometric body.
    mass : float
        Body mass, kg (70 by default for a skeleton body).
    sex : {"male", "female"}
        For de Leva's segment parameters ("male" by default for a skeleton body).
    rig : Path or None
        Rig mapping file of a skeleton body (docs/rigs.md); arms detected if None.
    """

    kind: str
    skeleton: Path | None = None
    frame: int = 0
    stature: float | None = None
    mass: float = 70.0
    sex: str = "male"
    rig: Path | None = None

    def shoulder(self, side: str) -> np.ndarray:
        """World position of an anthropometric body's shoulder (`anthropometric_shoulder`).

        Raises
        ------
        ValueError
            For a skeleton body (its shoulder is the skeleton's, in `frame`).
        """
        if self.kind != "anthropometric":
            raise ValueError("A skeleton body's shoulder comes from the take; see ArmModel")
        from romkit.arm.anthropometry import anthropometric_shoulder

        return anthropometric_shoulder(self.stature, side)


@dataclass(frozen=True, eq=False)
class ObjectSpec(_Spec):
    """One primitive object, in metres.

    Attributes
    ----------
    name : str
    shape : {"sphere", "cylinder", "box", "capsule"}
    position : ndarray, shape (3,)
        Centre, world frame, metres.
    rotation : ndarray, shape (3, 3)
        Local axes as columns (world from local). Cylinders and capsules run along the
        local +Y axis, ``rotation[:, 1]``.
    params : dict
        Metres: sphere ``radius``; cylinder ``radius``, ``height``; box ``size``
        (ndarray (3,), full lengths along the local axes); capsule ``radius``,
        ``length`` (of the straight part, between the centres of the caps).
    """

    name: str
    shape: str
    position: np.ndarray
    rotation: np.ndarray
    params: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _frozen(self.position))
        object.__setattr__(self, "rotation", _frozen(self.rotation))

    @property
    def axis(self) -> np.ndarray:
        """The local +Y axis in world coordinates (a cylinder's or capsule's axis)."""
        return self.rotation[:, 1].copy()

    def surface_point(self, coords: dict) -> tuple[np.ndarray, np.ndarray]:
        """World point and outward normal of surface coordinates (`GraspPointSpec.coords`)."""
        return surface_point(self.shape, self.params, self.position, self.rotation, coords)

    def to_primitive(self):
        """The `romkit.grasp.primitives` shape of this object.

        Cylinders and capsules get the local +Z axis as their angle ``reference``, so
        their ``surface_point`` agrees with `surface_point` here; a `Sphere` has no
        orientation (its surface coordinates are world ones).
        """
        from romkit.grasp import primitives as prim

        p, c = self.params, self.position.copy()
        ref = self.rotation[:, 2].copy()
        if self.shape == "sphere":
            return prim.Sphere(c, p["radius"])
        if self.shape == "cylinder":
            return prim.Cylinder(c, self.axis, p["radius"], p["height"], reference=ref)
        if self.shape == "box":
            return prim.Box(c, self.rotation.copy(), np.asarray(p["size"]) / 2)
        return prim.Capsule(c, self.axis, p["radius"], p["length"], reference=ref)

    def to_dict(self) -> dict:
        """The object as scene data, metres, orientation as a quaternion ``xyzw``."""
        from scipy.spatial.transform import Rotation

        q = Rotation.from_matrix(np.array(self.rotation)).as_quat()  # a writable copy
        d = {"name": self.name, "shape": self.shape, "position": self.position.tolist()}
        d["orientation"] = {"quaternion": [float(x) for x in q]}
        for k, v in self.params.items():
            d[k] = np.asarray(v).tolist() if k == "size" else float(v)
        return d


@dataclass(frozen=True, eq=False)
class GraspPointSpec(_Spec):
    """Where on the object to grasp.

    Attributes
    ----------
    kind : {"surface", "near"}
    coords : dict
        For ``surface``: the shape's surface coordinates, lengths in metres, angles in
        radians (sphere ``polar``, ``azimuth``; cylinder ``height``, ``angle`` or
        ``cap``, ``radius_fraction``, ``angle``; box ``face``, ``u``, ``v``; capsule
        ``t``, ``angle``; see `romkit.scene.surface`). The names and units are
        those of the primitives' ``surface_point``. Empty for ``near``.
    near : ndarray, shape (3,), or None
        For ``near``: a world point, metres, to project onto the surface.
    """

    kind: str
    coords: dict = field(default_factory=dict)
    near: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.near is not None:
            object.__setattr__(self, "near", _frozen(self.near))

    def to_dict(self) -> dict:
        """As scene data (metres, degrees)."""
        if self.kind == "near":
            return {"near": self.near.tolist()}
        plain = ("height", "t", "u", "v", "radius_fraction")
        d = {
            k: (v if k in ("face", "cap") else float(v) if k in plain else _deg(v))
            for k, v in self.coords.items()
        }
        return {"surface": d}


@dataclass(frozen=True, eq=False)
class GraspSpec(_Spec):
    """The grasp: which object, which Kamakura grasp type, where.

    Attributes
    ----------
    object : str
        Name of one of the scene's objects.
    type : {"PoS", "PoH", "PoI", "Lat", "Tpd", "Tip", "PMF", "CMF", "PE"}
    point : GraspPointSpec
    """

    object: str
    type: str
    point: GraspPointSpec


@dataclass(frozen=True, eq=False)
class CandidateSpec(_Spec):
    """Rotations of the grasp frame tried as candidates.

    Attributes
    ----------
    axes : tuple of str
        Axes of the grasp frame, from ``("Y", "Z")``.
    range : tuple of float
        Lowest and highest angle, radians.
    step : float
        Radians.
    """

    axes: tuple[str, ...] = ("Y", "Z")
    range: tuple[float, float] = (-math.pi / 2, math.pi / 2)
    step: float = math.pi / 12

    @property
    def range_degrees(self) -> tuple[float, float]:
        """`range` in degrees (as `romkit.grasp.frames` takes it)."""
        return (_deg(self.range[0]), _deg(self.range[1]))

    @property
    def step_degrees(self) -> float:
        """`step` in degrees."""
        return _deg(self.step)


@dataclass(frozen=True, eq=False)
class SolverSpec(_Spec):
    """Swivel-angle search settings.

    Attributes
    ----------
    method : {"robust", "golden"}
    scan : int
        Coarse samples of phi over the feasible intervals (``robust``).
    basins : int
        Best basins refined by golden-section search (``robust``).
    tolerance : float
        Width of the phi bracket at which golden-section search stops, radians.
    max_iterations : int
        Cap on golden-section iterations.
    limits : {"auto", "learnt", "jarm", "physical"}
        Feasibility box of the search (`romkit.arm.swivel_cost.resolve_limits`).
    """

    method: str = "robust"
    scan: int = 72
    basins: int = 3
    tolerance: float = 1e-6
    max_iterations: int = 200
    limits: str = "auto"


@dataclass(frozen=True, eq=False)
class CostSpec(_Spec):
    """Naturalness cost.

    Attributes
    ----------
    preset : {"marler2009", "seed"}
        Discomfort form.
    weights : dict of str to float
        Every term of `romkit.arm.costs.DEFAULT_WEIGHTS`; terms not given in the scene
        keep their default.
    density : {"auto", "factorised", "joint"}
        The density term (`romkit.arm.swivel_cost.resolve_density_kind`).
    """

    preset: str = "marler2009"
    weights: dict = field(default_factory=dict)
    density: str = "auto"


@dataclass(frozen=True, eq=False)
class OutputSpec(_Spec):
    """What to write.

    Attributes
    ----------
    directory : Path
        Absolute; a relative directory in the scene is relative to the scene file.
    json, bvh : bool
        Write ``result.json``, ``result.bvh``.
    render : str or None
        Image file name (in `directory`) to render the posture to; None: no render.
    """

    directory: Path
    json: bool = True
    bvh: bool = True
    render: str | None = None
