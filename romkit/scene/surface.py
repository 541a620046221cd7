"""Grasp points on a primitive's surface given by shape-specific coordinates.

Every primitive has a local frame: its centre at ``position``, axes the columns of its
``rotation``. Cylinders and capsules run along their local **+Y** axis. Angles around
that axis are measured from local +Z towards local +X (right-handed about +Y), so the
direction at ``angle`` is ``(sin angle, 0, cos angle)``: the same convention as
`romkit.grasp.primitives` with ``reference`` the local +Z axis. Sphere coordinates
are also in the object's local frame (world axes when it has no orientation).

=========  ======================  ===================================================
shape      coordinates             meaning
=========  ======================  ===================================================
sphere     ``polar``, ``azimuth``  polar angle from local +Y (0 = top), azimuth around
                                   +Y as above; the point is ``r (sin p sin a, cos p,
                                   sin p cos a)``
cylinder   ``height``, ``angle``   side: height along the axis from the centre (within
                                   ``+-height/2``), angle around it
cylinder   ``cap``,                a flat end, ``top`` (the local +Y end) or
           ``radius_fraction``,    ``bottom``: 0 (the centre) to 1 (the rim) along the
           ``angle``               radial direction at ``angle``
box        ``face``, ``u``, ``v``  face ``+x``, ``-x``, ``+y``, ``-y``, ``+z`` or ``-z``;
                                   ``u``, ``v`` from the face centre along the face's
                                   next two axes in cyclic order: x faces (y, z),
                                   y faces (z, x), z faces (x, y)
capsule    ``t``, ``angle``        position along the axis from the centre, within
                                   ``+-(length/2 + radius)`` (beyond ``length/2`` the
                                   point is on a hemispherical cap), angle around it
=========  ======================  ===================================================
"""

from __future__ import annotations

import numpy as np

from romkit.scene.schema import Checker, show, sub

__all__ = ["BOX_FACES", "SURFACE_KEYS", "parse_grasp_point", "surface_point"]

#: Coordinates of a surface point on each shape, and which are required.
SURFACE_KEYS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "sphere": (("polar", "azimuth"), ("polar",)),
    "cylinder": (("height", "angle", "cap", "radius_fraction"), ("angle",)),
    "box": (("face", "u", "v"), ("face",)),
    "capsule": (("t", "angle"), ("angle",)),
}
BOX_FACES = ("+x", "-x", "+y", "-y", "+z", "-z")
_TOL = 1e-9


def _face_axes(face: str) -> tuple[int, float, int, int]:
    k = "xyz".index(face[1])
    return k, (1.0 if face[0] == "+" else -1.0), (k + 1) % 3, (k + 2) % 3


def _axial(chk: Checker, value: object, key: str, half: float | None) -> float | None:
    x = chk.length(value, key, positive=False)
    if x is not None and half is not None and abs(x) > half * (1 + _TOL):
        h = half / chk.scale
        chk.error(key, f"expected a number from {-h:g} to {h:g}, got {show(value)}")
        return None
    return x


def _surface(chk: Checker, value: object, key: str, shape: str, params: dict) -> dict | None:
    allowed, required = SURFACE_KEYS[shape]
    d = chk.mapping(value, key, allowed, expected=f"a mapping of {', '.join(allowed)}")
    if d is None:
        return None
    cap = shape == "cylinder" and "cap" in d
    if cap:
        required = ("cap",)
        if "height" in d:
            chk.error(sub(key, "height"), "not allowed with cap")
    elif "radius_fraction" in d:
        chk.error(sub(key, "radius_fraction"), "only allowed with cap")
    for k in required:
        if k not in d:
            chk.error(sub(key, k), "missing (required)")
    out: dict = {}

    def get(name: str, kind: str, default: float = 0.0, **kw) -> None:
        k, v = sub(key, name), d.get(name, default)
        if kind == "angle":
            x = chk.number(v, k, **kw)
            out[name] = None if x is None else float(np.radians(x))
        elif kind == "fraction":
            out[name] = chk.number(v, k, low=0.0, high=1.0)
        else:  # a length within +-kw["half"]
            out[name] = _axial(chk, v, k, kw["half"])

    if shape == "sphere":
        get("polar", "angle", low=0.0, high=180.0)
        get("azimuth", "angle")
    elif cap:
        out["cap"] = chk.choice(d["cap"], sub(key, "cap"), ("top", "bottom"))
        get("radius_fraction", "fraction")
        get("angle", "angle")
    elif shape in ("cylinder", "capsule"):
        if shape == "cylinder":
            get("height", "length", half=params["height"] / 2)
        else:
            get("t", "length", half=params["length"] / 2 + params["radius"])
        get("angle", "angle")
    else:
        face = chk.choice(d["face"], sub(key, "face"), BOX_FACES) if "face" in d else None
        out["face"] = face
        for i, name in enumerate(("u", "v")):
            half = None if face is None else params["size"][_face_axes(face)[2 + i]] / 2
            get(name, "length", half=half)
    missing = any(k not in d for k in required)
    return None if missing or any(v is None for v in out.values()) else out


def parse_grasp_point(
    chk: Checker, value: object, key: str, shape: str | None, params: dict | None
) -> tuple[str, dict, np.ndarray | None] | None:
    """Check ``grasp.point``; returns ``(kind, coords, near)`` in SI, or None.

    `shape` and `params` are those of the grasped object (None if it is invalid, in
    which case surface coordinates are not checked).
    """
    d = chk.mapping(value, key, ("surface", "near"), (), "a mapping with surface or near")
    if d is None:
        return None
    if len(d) != 1:
        if d or not value:  # (an unknown key alone has been reported already)
            chk.error(key, "expected exactly one of surface, near")
        return None
    if "near" in d:
        near = chk.point(d["near"], sub(key, "near"))
        return None if near is None else ("near", {}, near)
    if shape is None or params is None:
        return None
    coords = _surface(chk, d["surface"], sub(key, "surface"), shape, params)
    return None if coords is None else ("surface", coords, None)


def surface_point(
    shape: str, params: dict, position: np.ndarray, rotation: np.ndarray, coords: dict
) -> tuple[np.ndarray, np.ndarray]:
    """World point and outward unit normal of the surface coordinates `coords`.

    Parameters
    ----------
    shape : {"sphere", "cylinder", "box", "capsule"}
    params : dict
        Shape parameters in metres (``radius``, ``height``, ``size``, ``length``).
    position : ndarray, shape (3,)
    rotation : ndarray, shape (3, 3)
        Local axes as columns.
    coords : dict
        As stored in `GraspPointSpec.coords` (metres, radians, ``face``).

    Returns
    -------
    point, normal : ndarray, shape (3,)
    """
    if shape == "sphere":
        p, a = coords["polar"], coords["azimuth"]
        n = np.array([np.sin(p) * np.sin(a), np.cos(p), np.sin(p) * np.cos(a)])
        local = params["radius"] * n
    elif shape == "box":
        k, sign, iu, iv = _face_axes(coords["face"])
        local = np.zeros(3)
        local[k] = sign * params["size"][k] / 2
        local[iu], local[iv] = coords["u"], coords["v"]
        n = np.zeros(3)
        n[k] = sign
    elif "cap" in coords:
        sign = 1.0 if coords["cap"] == "top" else -1.0
        a = coords["angle"]
        local = coords["radius_fraction"] * params["radius"] * np.array([np.sin(a), 0.0, np.cos(a)])
        local[1] = sign * params["height"] / 2
        n = np.array([0.0, sign, 0.0])
    else:
        r, a = params["radius"], coords["angle"]
        y = coords["height"] if shape == "cylinder" else coords["t"]
        radial = np.array([np.sin(a), 0.0, np.cos(a)])
        half = params["length"] / 2 if shape == "capsule" else np.inf
        if abs(y) <= half:
            local, n = r * radial + [0.0, y, 0.0], radial
        else:  # on a cap of the capsule
            cap = np.copysign(half, y)
            dy = np.clip(y - cap, -r, r)
            local = np.sqrt(max(r * r - dy * dy, 0.0)) * radial + [0.0, y, 0.0]
            n = (local - [0.0, cap, 0.0]) / r
    return position + rotation @ local, rotation @ n
