"""Parsing of each section of a scene into the dataclasses of `romkit.scene.model`.

`parse_scene` checks everything it can, recording each problem under its key path
(`romkit.scene.schema.Checker`), and returns the `Scene` fields, the problems
and the unit warnings; `romkit.scene.model` raises and warns.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from romkit.arm.costs import DEFAULT_WEIGHTS
from romkit.arm.swivel_cost import DENSITY_CHOICES, LIMIT_CHOICES
from romkit.scene.schema import UNIT_SCALE, Checker, item, show, sub
from romkit.scene.specs import (
    BodySpec,
    CandidateSpec,
    CostSpec,
    GraspPointSpec,
    GraspSpec,
    ObjectSpec,
    OutputSpec,
    SolverSpec,
)
from romkit.scene.surface import parse_grasp_point

__all__ = [
    "GRASP_TYPES",
    "MAX_BASINS",
    "MAX_CANDIDATES",
    "MAX_ITERATIONS",
    "MAX_SCAN",
    "MIN_TOLERANCE",
    "SHAPES",
    "TOP_KEYS",
    "parse_scene",
]

TOP_KEYS = ("units", "body", "rom", "objects", "grasp", "candidates", "solver", "cost", "output")
#: Shape parameters of each primitive.
SHAPES: dict[str, tuple[str, ...]] = {
    "sphere": ("radius",),
    "cylinder": ("radius", "height"),
    "box": ("size",),
    "capsule": ("radius", "length"),
}
#: Kamakura grasp types.
GRASP_TYPES = ("PoS", "PoH", "PoI", "Lat", "Tpd", "Tip", "PMF", "CMF", "PE")
_OBJECT_KEYS = ("name", "shape", "position", "orientation")
# Plausible sizes of a graspable object, metres (outside: a unit warning).
_RADIUS = (0.0005, 1.0)
_EXTENT = (0.0005, 3.0)
_STATURE = (0.5, 2.8)
#: Bounds on the numbers that size a solve (docs/scene-format.md, "Limits").
MAX_CANDIDATES = 500
MAX_SCAN = 720
MAX_BASINS = 10
MAX_ITERATIONS = 1000
MIN_TOLERANCE = 1e-12
MAX_FRAME = 10**9


def _missing(*values: object) -> bool:
    """Whether any value is None (a problem was recorded for it)."""
    return any(v is None for v in values)


def _body(chk: Checker, value: object, base: Path) -> tuple[BodySpec | None, str | None]:
    keys = ("skeleton", "frame", "rig", "stature", "mass", "sex", "arm")
    d = chk.mapping(value, "body", keys, expected="a mapping (skeleton or stature, mass, sex)")
    if d is None:
        return None, None
    arm = chk.choice(d.get("arm", "right"), "body.arm", ("left", "right", "both"))
    sex_key = "body.sex"
    if "skeleton" in d:
        if "stature" in d:
            chk.error("body.stature", "not allowed with skeleton (the skeleton gives the lengths)")
        skeleton = chk.path(d["skeleton"], "body.skeleton", base, "a BVH or AMC take")
        frame = chk.integer(d.get("frame", 0), "body.frame", 0, MAX_FRAME)
        mass = chk.number(d.get("mass", 70.0), "body.mass", positive=True)
        sex = chk.choice(d.get("sex", "male"), sex_key, ("male", "female"))
        if _missing(skeleton, frame, mass, sex):
            return None, arm
        rig = chk.path(d["rig"], "body.rig", base, "a rig mapping file") if "rig" in d else None
        return BodySpec("skeleton", skeleton, frame, None, mass, sex, rig), arm
    if not any(k in d for k in ("stature", "mass", "sex")):
        chk.error("body", "expected either skeleton (and frame) or stature, mass and sex")
        return None, arm
    if "frame" in d:
        chk.error("body.frame", "only allowed with skeleton")
    if "rig" in d:
        chk.error("body.rig", "only allowed with skeleton")
    for k in ("stature", "mass", "sex"):
        if k not in d:
            chk.error(f"body.{k}", "missing (an anthropometric body needs stature, mass, sex)")
    stature = chk.length(d["stature"], "body.stature") if "stature" in d else None
    mass = chk.number(d["mass"], "body.mass", positive=True) if "mass" in d else None
    sex = chk.choice(d["sex"], sex_key, ("male", "female")) if "sex" in d else None
    if stature is not None:
        chk.plausible("body.stature", stature, "stature", *_STATURE)
    if _missing(stature, mass, sex):
        return None, arm
    return BodySpec("anthropometric", None, 0, stature, mass, sex), arm


def _object(chk: Checker, value: object, key: str) -> tuple[ObjectSpec | None, dict | None]:
    """The object, and its shape parameters if they alone are valid (else None)."""
    shape_value = value.get("shape") if isinstance(value, Mapping) else None
    shape = shape_value if isinstance(shape_value, str) and shape_value in SHAPES else None
    params = SHAPES[shape] if shape else tuple(dict.fromkeys(sum(SHAPES.values(), ())))
    if shape is None and isinstance(value, Mapping) and "shape" in value:
        chk.choice(shape_value, sub(key, "shape"), SHAPES)
    required = ("name", "shape", "position") + (params if shape else ())
    d = chk.mapping(value, key, _OBJECT_KEYS + params, required)
    if d is None:
        return None, None
    name = chk.string(d["name"], sub(key, "name")) if "name" in d else None
    position = chk.point(d["position"], sub(key, "position")) if "position" in d else None
    rotation = chk.rotation(d.get("orientation"), sub(key, "orientation"))
    out = {}
    for p in params:
        if p not in d:
            continue
        k = sub(key, p)
        if p == "size":
            v = chk.vector(d[p], k, 3, "3 lengths [sx, sy, sz]")
            if v is not None and not np.all(v > 0):
                chk.error(k, f"expected 3 positive lengths [sx, sy, sz], got {show(d[p])}")
                v = None
            if v is not None:
                v = v * chk.scale
                for i in range(3):
                    chk.plausible(k, float(v[i]), "box size", *_EXTENT)
                v.setflags(write=False)
        else:
            v = chk.length(d[p], k)
            if v is not None:
                rng, what = (_RADIUS, "radius") if p == "radius" else (_EXTENT, p)
                chk.plausible(k, v, f"graspable object's {what}", *rng)
        out[p] = v
    if shape is None or len(out) < len(params) or _missing(*out.values()):
        return None, None
    if _missing(name, position, rotation):
        return None, out
    return ObjectSpec(name, shape, position, rotation, out), out


def _objects(chk: Checker, value: object) -> tuple[tuple, list] | tuple[None, None]:
    """The objects (None for each invalid one) and each one's valid shape parameters."""
    seq = chk.sequence(value, "objects", "a list of objects")
    if seq is None:
        return None, None
    if not seq:
        chk.error("objects", "expected at least one object, got an empty list")
        return None, None
    pairs = [_object(chk, v, item("objects", i)) for i, v in enumerate(seq)]
    seen: dict[str, int] = {}
    for i, v in enumerate(seq):
        name = v.get("name") if isinstance(v, Mapping) else None
        if isinstance(name, str) and name in seen:
            chk.error(f"objects[{i}].name", f"duplicate name {name!r} (also objects[{seen[name]}])")
        elif isinstance(name, str):
            seen[name] = i
    return tuple(o for o, _ in pairs), [p for _, p in pairs]


def _grasp(
    chk: Checker, value: object, objects: tuple | None, params: list | None, raw: object
) -> GraspSpec | None:
    d = chk.mapping(value, "grasp", ("object", "type", "point"), ("object", "type", "point"))
    if d is None:
        return None
    gtype = chk.choice(d["type"], "grasp.type", GRASP_TYPES) if "type" in d else None
    name, obj, shape, shape_params = d.get("object"), None, None, None
    names = [o.get("name") if isinstance(o, Mapping) else None for o in raw or ()]
    if "object" in d and chk.string(name, "grasp.object", "an object's name"):
        if objects is not None and name not in names:
            listed = ", ".join(str(n) for n in names if n is not None) or "none"
            chk.error("grasp.object", f"no object named {name!r}; objects are {listed}")
        elif objects is not None:
            i = names.index(name)
            obj, shape_params = objects[i], params[i]
            shape = raw[i].get("shape") if shape_params is not None else None
    point = None
    if "point" in d:
        point = parse_grasp_point(chk, d["point"], "grasp.point", shape, shape_params)
    if _missing(gtype, obj, point):
        return None
    kind, coords, near = point
    return GraspSpec(name, gtype, GraspPointSpec(kind, coords, near))


def _candidates(chk: Checker, value: object) -> CandidateSpec | None:
    d = chk.mapping({} if value is None else value, "candidates", ("axes", "range", "step"))
    if d is None:
        return None
    axes = d.get("axes", ["Y", "Z"])
    axes = [axes] if isinstance(axes, str) else chk.sequence(axes, "candidates.axes", "Y and/or Z")
    ok_axes = bool(axes) and all(a in ("Y", "Z") for a in axes) and len(set(axes)) == len(axes)
    if axes is not None and not ok_axes:
        chk.error("candidates.axes", f"expected a list of Y and/or Z, got {show(axes)}")
    rng = chk.vector(d.get("range", [-90, 90]), "candidates.range", 2, "[low, high] degrees")
    if rng is not None and not (-360 <= rng[0] <= rng[1] <= 360):
        chk.error("candidates.range", f"expected -360 <= low <= high <= 360, got {show(rng)}")
        rng = None
    step = chk.number(d.get("step", 15), "candidates.step", positive=True)
    if _missing(axes, rng, step) or not ok_axes:
        return None
    total = ((rng[1] - rng[0]) / step + 1) * len(axes)
    if total > MAX_CANDIDATES:
        least = (rng[1] - rng[0]) * len(axes) / (MAX_CANDIDATES - len(axes))
        chk.error(
            "candidates.step",
            f"{show(step)} degrees over {show(list(rng))} about {len(axes)} axes gives "
            f"{total:.4g} candidates; expected at most {MAX_CANDIDATES} (a step >= {least:.3g})",
        )
        return None
    lo, hi = np.radians(rng)
    return CandidateSpec(tuple(axes), (float(lo), float(hi)), float(np.radians(step)))


def _solver(chk: Checker, value: object) -> SolverSpec | None:
    keys = ("method", "scan", "basins", "tolerance", "max_iterations", "limits")
    d = chk.mapping({} if value is None else value, "solver", keys)
    if d is None:
        return None
    s = SolverSpec()
    vals = (
        chk.choice(d.get("method", s.method), "solver.method", ("robust", "golden")),
        chk.integer(d.get("scan", s.scan), "solver.scan", 3, MAX_SCAN),
        chk.integer(d.get("basins", s.basins), "solver.basins", 1, MAX_BASINS),
        chk.number(
            d.get("tolerance", s.tolerance), "solver.tolerance", low=MIN_TOLERANCE, high=1.0
        ),
        chk.integer(
            d.get("max_iterations", s.max_iterations), "solver.max_iterations", 1, MAX_ITERATIONS
        ),
        chk.choice(d.get("limits", s.limits), "solver.limits", LIMIT_CHOICES),
    )
    return None if _missing(*vals) else SolverSpec(*vals)


def _cost(chk: Checker, value: object) -> CostSpec | None:
    d = chk.mapping({} if value is None else value, "cost", ("preset", "weights", "density"))
    if d is None:
        return None
    preset = chk.choice(d.get("preset", "marler2009"), "cost.preset", ("marler2009", "seed"))
    w = chk.mapping(
        {} if d.get("weights") is None else d["weights"], "cost.weights", DEFAULT_WEIGHTS
    )
    weights = dict(DEFAULT_WEIGHTS)
    ok = w is not None
    for k, v in (w or {}).items():
        x = chk.number(v, f"cost.weights.{k}", nonnegative=True)
        ok = ok and x is not None
        weights[k] = x
    density = chk.choice(d.get("density", "auto"), "cost.density", DENSITY_CHOICES)
    ok = ok and density is not None
    return CostSpec(preset, weights, density) if ok and preset is not None else None


def _output(chk: Checker, value: object, base: Path) -> OutputSpec | None:
    keys = ("directory", "json", "bvh", "render")
    d = chk.mapping({} if value is None else value, "output", keys)
    if d is None:
        return None
    directory = chk.string(d.get("directory", "out"), "output.directory", "a directory path")
    render = d.get("render")
    if render is not None:
        render = chk.string(render, "output.render", "null or an image file name")
    vals = (
        chk.boolean(d.get("json", True), "output.json"),
        chk.boolean(d.get("bvh", True), "output.bvh"),
    )
    if directory is None or _missing(*vals) or (d.get("render") is not None and render is None):
        return None
    p = Path(directory).expanduser()
    return OutputSpec((p if p.is_absolute() else base / p).resolve(), *vals, render)


def parse_scene(
    data: object, base: Path
) -> tuple[dict, list[tuple[str, str]], list[tuple[str, str]]]:
    """Check scene data; returns ``(Scene fields but path, problems, unit warnings)``."""
    if not isinstance(data, Mapping):
        got = "an empty file" if data is None else show(data)
        return (
            {},
            [("", f"expected a mapping of scene keys ({', '.join(TOP_KEYS)}), got {got}")],
            [],
        )
    units = data.get("units")
    unit_ok = isinstance(units, str) and units in UNIT_SCALE
    chk = Checker(units if unit_ok else "m")
    if "units" in data and not unit_ok:
        chk.error("units", f"expected one of m, cm, mm, got {show(units)}")
    d = chk.mapping(data, "", TOP_KEYS, ("units", "body", "objects", "grasp"))
    body, arm = _body(chk, d["body"], base) if "body" in d else (None, None)
    rom = d.get("rom", "default")
    rom = None if rom == "default" else chk.path(rom, "rom", base, "default or a learnt ROM model")
    objects, params = _objects(chk, d["objects"]) if "objects" in d else (None, None)
    grasp = None
    if "grasp" in d:
        raw = list(d["objects"]) if objects is not None else None
        grasp = _grasp(chk, d["grasp"], objects, params, raw)
    fields = {
        "units": units,
        "body": body,
        "arm_side": arm,
        "rom": rom,
        "objects": objects,
        "grasp": grasp,
        "candidates": _candidates(chk, d.get("candidates")),
        "solver": _solver(chk, d.get("solver")),
        "cost": _cost(chk, d.get("cost")),
        "output": _output(chk, d.get("output"), base),
    }
    return fields, chk.errors, chk.warnings if unit_ok else []
