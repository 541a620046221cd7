"""Primitive object shapes: sphere, capped cylinder, box and capsule.

All in metres and radians, in world coordinates (``Y`` up). Every shape is a frozen
dataclass with the same interface:

* ``kind``: ``"sphere"``, ``"cylinder"``, ``"box"`` or ``"capsule"``;
* ``signed_distance(points)``: exact Euclidean signed distance, negative inside;
* ``closest_point(points)``, ``normal(points)``: the closest surface point and the
  outward unit normal there (for points on an edge or outside an edge of a box or
  cylinder, the direction from the surface point to the query point);
* ``project(point)``: both for one point;
* ``surface_point(**coords)``: point and normal from shape-specific coordinates, and
  ``surface_coordinates(point)``, its inverse (after projecting onto the surface);
* ``to_dict()``: JSON-ready data, and `primitive_from_dict` to rebuild a shape.

Surface coordinates
-------------------
* sphere: ``polar`` from world ``+Y`` (0 = top), ``azimuth`` around ``+Y`` from world
  ``+Z`` towards ``+X``: the normal is ``(sin p sin a, cos p, sin p cos a)``.
* cylinder: ``height`` along ``axis`` from ``center`` (within ``+-height/2``) and
  ``angle`` around the axis, or ``cap="top"`` (the ``+axis`` end) / ``"bottom"`` with
  ``radius_fraction`` (0 centre .. 1 rim) and ``angle``.
* box: ``face`` (``"+x"``, ``"-x"``, ``"+y"``, ``"-y"``, ``"+z"``, ``"-z"`` in box axes,
  the columns of ``rotation``) and ``u``, ``v`` (metres from the face centre along the
  next two box axes in cyclic order: x faces (y, z), y faces (z, x), z faces (x, y)).
* capsule: ``t`` along ``axis`` from ``center``, within ``+-(length/2 + radius)``
  (beyond ``length/2`` on a hemispherical cap), and ``angle``.

Angles around a cylinder's or capsule's axis ``a`` are measured right-handedly about
``a`` from the reference direction ``u0`` (the ``reference`` field): the radial
direction at ``angle`` is ``cos(angle) u0 + sin(angle) (a x u0)``. By default ``u0`` is
world ``+Z`` made orthogonal to ``a`` (world ``+X`` if ``a`` is within 1e-6 of ``+-Z``);
so for a vertical axis ``+Y`` angle 0 faces ``+Z`` and 90 deg faces ``+X``, as the
sphere's azimuth. A scene whose object has a local frame (axis its local ``+Y``) passes
its local ``+Z`` as ``reference``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from romkit.grasp._checks import (
    check_number,
    check_points,
    check_rotation,
    check_unit,
    check_vector,
    frozen_array,
)
from romkit.grasp.primitive_base import (
    _TOL,
    BOX_FACES,
    KINDS,
    Primitive,
    _bounded,
    _excess_distance,
    _finish_normal,
    _norm,
    _reference,
    _unit_or,
)

__all__ = ["KINDS", "Box", "Capsule", "Cylinder", "Primitive", "Sphere", "primitive_from_dict"]


@dataclass(frozen=True, eq=False)
class Sphere(Primitive):
    """Sphere of `radius` (m) about `center` (3,)."""

    center: np.ndarray
    radius: float
    kind: str = field(default="sphere", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", frozen_array(check_vector(self.center, "center")))
        object.__setattr__(self, "radius", check_number(self.radius, "radius"))

    def signed_distance(self, points):
        return _norm(check_points(points) - self.center) - self.radius

    def _closest(self, p):
        n = _unit_or(p - self.center, np.array([0.0, 1.0, 0.0]))
        return self.center + self.radius * n, n

    def surface_point(self, polar: float, azimuth: float = 0.0):
        """Point and normal, each shape (3,), at `polar` from +Y and `azimuth` (radians)."""
        p = check_number(polar, "polar", positive=False)
        a = check_number(azimuth, "azimuth", positive=False)
        if not -_TOL <= p <= np.pi + _TOL:
            raise ValueError(f"Expected `polar` to be within [0, pi], got {polar!r}")
        n = np.array([np.sin(p) * np.sin(a), np.cos(p), np.sin(p) * np.cos(a)])
        return self.center + self.radius * n, n

    def surface_coordinates(self, point) -> dict:
        """``{"polar", "azimuth"}`` of the projection of `point` (3,)."""
        n = self.project(point)[1]
        return {
            "polar": float(np.arccos(np.clip(n[1], -1, 1))),
            "azimuth": float(np.arctan2(n[0], n[2])),
        }


class _Axial(Primitive):
    """Cylinder and capsule: a reference frame around the axis."""

    def _init_axis(self) -> None:
        object.__setattr__(self, "center", frozen_array(check_vector(self.center, "center")))
        axis = check_unit(self.axis, "axis")
        object.__setattr__(self, "axis", frozen_array(axis))
        object.__setattr__(self, "reference", frozen_array(_reference(axis, self.reference)))
        object.__setattr__(self, "radius", check_number(self.radius, "radius"))

    def _radial(self, angle: float) -> np.ndarray:
        a = check_number(angle, "angle", positive=False)
        return np.cos(a) * self.reference + np.sin(a) * np.cross(self.axis, self.reference)

    def _angle(self, radial: np.ndarray) -> float:
        v = np.cross(self.axis, self.reference)
        return float(np.arctan2(radial @ v, radial @ self.reference))

    def _split(self, p):
        d = p - self.center
        h = d @ self.axis
        rho = d - h[..., None] * self.axis
        return h, _norm(rho), _unit_or(rho, self.reference)


@dataclass(frozen=True, eq=False)
class Cylinder(_Axial):
    """Capped cylinder: `axis` (unit, normalised on input) along the `height`, `center` mid-axis.

    `reference` (optional, (3,)) is the angle-0 direction around the axis (module notes).
    """

    center: np.ndarray
    axis: np.ndarray
    radius: float
    height: float
    reference: np.ndarray | None = None
    kind: str = field(default="cylinder", init=False)

    def __post_init__(self) -> None:
        self._init_axis()
        object.__setattr__(self, "height", check_number(self.height, "height"))

    def _parts(self, p):
        h, r, rhat = self._split(p)
        return h, r, rhat, r - self.radius, np.abs(h) - self.height / 2

    def signed_distance(self, points):
        d = check_points(points) - self.center
        h = d @ self.axis
        r = np.sqrt(np.maximum(_norm(d) ** 2 - h * h, 0.0))
        return _excess_distance(r - self.radius, np.abs(h) - self.height / 2)

    def _closest(self, p):
        h, r, rhat, dx, dy = self._parts(p)
        half = self.height / 2
        sgn = np.where(h >= 0, 1.0, -1.0)
        side = (dx >= dy)[..., None]
        outside = ((dx > 0) | (dy > 0))[..., None]
        a = self.axis
        q_out = self.center + np.clip(h, -half, half)[..., None] * a
        q_out = q_out + np.minimum(r, self.radius)[..., None] * rhat
        q_side = self.center + h[..., None] * a + self.radius * rhat
        q_cap = self.center + (sgn * half)[..., None] * a + r[..., None] * rhat
        q = np.where(outside, q_out, np.where(side, q_side, q_cap))
        n_face = np.where(side, rhat, sgn[..., None] * a)
        n = np.where(outside, _finish_normal(p, q, n_face), n_face)
        return q, n

    def surface_point(self, height: float = 0.0, angle: float = 0.0, cap=None, radius_fraction=1.0):
        """Point and normal, each shape (3,), on the side (`height`, `angle`) or a `cap`.

        Parameters
        ----------
        height : float
            Metres along `axis` from `center`, within ``+-height/2`` (side only).
        angle : float
            Radians around the axis from `reference`.
        cap : {None, "top", "bottom"}
            ``"top"`` is the ``+axis`` end.
        radius_fraction : float
            On a cap, 0 (centre) .. 1 (rim).
        """
        radial = self._radial(angle)
        if cap is None:
            h = _bounded(height, "height", self.height / 2)
            return self.center + h * self.axis + self.radius * radial, radial
        if cap not in ("top", "bottom"):
            raise ValueError(f"Expected `cap` to be 'top', 'bottom' or None, got {cap!r}")
        f = check_number(radius_fraction, "radius_fraction", positive=False)
        if not 0 <= f <= 1:
            raise ValueError(f"Expected `radius_fraction` to be within [0, 1], got {f!r}")
        s = 1.0 if cap == "top" else -1.0
        q = self.center + s * self.height / 2 * self.axis + f * self.radius * radial
        return q, s * self.axis

    def surface_coordinates(self, point) -> dict:
        """Side ``{"height", "angle"}`` or cap ``{"cap", "radius_fraction", "angle"}``."""
        q, n = self.project(point)
        h, r, rhat = self._split(q)
        if abs(n @ self.axis) < 0.5:
            return {"height": float(h), "angle": self._angle(rhat)}
        cap = "top" if n @ self.axis > 0 else "bottom"
        return {"cap": cap, "radius_fraction": float(r / self.radius), "angle": self._angle(rhat)}


@dataclass(frozen=True, eq=False)
class Capsule(_Axial):
    """Segment of `length` (between the hemisphere centres) along `axis`, swept by `radius`."""

    center: np.ndarray
    axis: np.ndarray
    radius: float
    length: float
    reference: np.ndarray | None = None
    kind: str = field(default="capsule", init=False)

    def __post_init__(self) -> None:
        self._init_axis()
        object.__setattr__(self, "length", check_number(self.length, "length"))

    @property
    def endpoints(self) -> tuple[np.ndarray, np.ndarray]:
        """Hemisphere centres ``center -+ length/2 axis``, each shape (3,)."""
        h = self.length / 2 * self.axis
        return self.center - h, self.center + h

    def _foot(self, p):
        t = np.clip((p - self.center) @ self.axis, -self.length / 2, self.length / 2)
        return self.center + t[..., None] * self.axis

    def signed_distance(self, points):
        p = check_points(points)
        return _norm(p - self._foot(p)) - self.radius

    def _closest(self, p):
        n = _unit_or(p - self._foot(p), self.reference)
        return self._foot(p) + self.radius * n, n

    def surface_point(self, t: float = 0.0, angle: float = 0.0):
        """Point and normal, each shape (3,), at `t` (m along `axis`) and `angle` (rad)."""
        t = _bounded(t, "t", self.length / 2 + self.radius)
        radial = self._radial(angle)
        half = self.length / 2
        if abs(t) <= half:
            return self.center + t * self.axis + self.radius * radial, radial
        end = self.center + np.copysign(half, t) * self.axis
        s = min(abs(t) - half, self.radius)
        q = self.center + t * self.axis + np.sqrt(max(self.radius**2 - s * s, 0.0)) * radial
        return q, (q - end) / self.radius

    def surface_coordinates(self, point) -> dict:
        """``{"t", "angle"}`` of the projection of `point` (3,)."""
        q = self.project(point)[0]
        h, r, rhat = self._split(q)
        return {"t": float(h), "angle": self._angle(rhat) if r > 1e-9 else 0.0}


@dataclass(frozen=True, eq=False)
class Box(Primitive):
    """Box of `half_extents` (3,) along its axes, the columns of `rotation` (3, 3)."""

    center: np.ndarray
    rotation: np.ndarray
    half_extents: np.ndarray
    kind: str = field(default="box", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", frozen_array(check_vector(self.center, "center")))
        R = check_rotation(self.rotation, "rotation")
        object.__setattr__(self, "rotation", frozen_array(R))
        h = check_vector(self.half_extents, "half_extents")
        if not np.all(h > 0):
            raise ValueError(f"Expected `half_extents` to be positive numbers, got {h.tolist()}")
        object.__setattr__(self, "half_extents", frozen_array(h))

    def _local(self, p):
        return (p - self.center) @ self.rotation

    def signed_distance(self, points):
        d = np.abs(self._local(check_points(points))) - self.half_extents
        return _excess_distance(d[..., 0], d[..., 1], d[..., 2])

    def _closest(self, p):
        q = self._local(p)
        h = self.half_extents
        d = np.abs(q) - h
        k = np.argmax(d, axis=-1)
        sgn = np.where(np.take_along_axis(q, k[..., None], -1) >= 0, 1.0, -1.0)
        onehot = np.arange(3) == k[..., None]
        q_in = np.where(onehot, sgn * h, q)
        outside = (np.max(d, axis=-1) > 0)[..., None]
        q_l = np.where(outside, np.clip(q, -h, h), q_in)
        n_face = (onehot * sgn) @ self.rotation.T
        world = self.center + q_l @ self.rotation.T
        n = np.where(outside, _finish_normal(p, world, n_face), n_face)
        return world, n

    def surface_point(self, face: str, u: float = 0.0, v: float = 0.0):
        """Point and normal, each shape (3,), at (`u`, `v`) metres on `face`."""
        if face not in BOX_FACES:
            raise ValueError(f"Expected `face` to be one of {', '.join(BOX_FACES)}, got {face!r}")
        k = "xyz".index(face[1])
        s = 1.0 if face[0] == "+" else -1.0
        iu, iv = (k + 1) % 3, (k + 2) % 3
        local = np.zeros(3)
        local[k] = s * self.half_extents[k]
        local[iu] = _bounded(u, "u", self.half_extents[iu])
        local[iv] = _bounded(v, "v", self.half_extents[iv])
        n = np.zeros(3)
        n[k] = s
        return self.center + self.rotation @ local, self.rotation @ n

    def surface_coordinates(self, point) -> dict:
        """``{"face", "u", "v"}`` of the projection of `point` (3,)."""
        q, n = self.project(point)
        nl = self.rotation.T @ n
        k = int(np.argmax(np.abs(nl)))
        face = ("+" if nl[k] > 0 else "-") + "xyz"[k]
        ql = self._local(q)
        return {"face": face, "u": float(ql[(k + 1) % 3]), "v": float(ql[(k + 2) % 3])}


_CLASSES = {"sphere": Sphere, "cylinder": Cylinder, "box": Box, "capsule": Capsule}


def primitive_from_dict(data: dict) -> Primitive:
    """Rebuild a shape from `Primitive.to_dict` output.

    Raises
    ------
    ValueError
        If ``kind`` is missing or unknown.
    """
    kind = data.get("kind") if isinstance(data, dict) else None
    if kind not in _CLASSES:
        raise ValueError(f"Expected `kind` to be one of {', '.join(KINDS)}, got {kind!r}")
    return _CLASSES[kind](**{k: v for k, v in data.items() if k != "kind"})
