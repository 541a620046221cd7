"""The base of the primitive shapes (`Primitive`) and the helpers they share.

The shapes and their conventions are documented in `romkit.grasp.primitives`.
"""

from __future__ import annotations

import numpy as np

from romkit.grasp._checks import (
    check_number,
    check_points,
    check_unit,
    check_vector,
)

__all__ = ["BOX_FACES", "KINDS", "Primitive"]

KINDS = ("sphere", "cylinder", "box", "capsule")
BOX_FACES = ("+x", "-x", "+y", "-y", "+z", "-z")
_EPS = 1e-12
_TOL = 1e-9


def _norm(v: np.ndarray) -> np.ndarray:
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    return np.sqrt(x * x + y * y + z * z)


def _excess_distance(*d: np.ndarray) -> np.ndarray:
    """Signed distance to a box-like region from the excesses ``d_i`` over its half sizes.

    ``d_i = |x_i| - h_i`` per axis (a box's three; a capped cylinder's radial and axial
    ones): the norm of the positive parts outside, the largest (negative) one inside.
    """
    m, sq = d[0], np.maximum(d[0], 0.0) ** 2
    for di in d[1:]:
        m = np.maximum(m, di)
        sq = sq + np.maximum(di, 0.0) ** 2
    return np.sqrt(sq) + np.minimum(m, 0.0)


def _unit_or(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    n = _norm(v)[..., None]
    return np.where(n > _EPS, v / np.maximum(n, _EPS), fallback)


def _bounded(x: object, name: str, half: float) -> float:
    x = check_number(x, name, positive=False)
    if abs(x) > half * (1 + _TOL) + _EPS:
        raise ValueError(f"Expected `{name}` to be within +-{half:g}, got {x!r}")
    return x


def _reference(axis: np.ndarray, reference: object) -> np.ndarray:
    if reference is None:
        e = np.array([1.0, 0.0, 0.0]) if abs(axis[2]) > 1 - 1e-6 else np.array([0.0, 0.0, 1.0])
    else:
        e = check_unit(reference, "reference")
    u = e - (e @ axis) * axis
    n = np.linalg.norm(u)
    if n < 1e-6:
        raise ValueError(f"Expected `reference` not parallel to `axis`, got {e.tolist()}")
    return u if abs(n - 1.0) < 1e-14 else u / n


class Primitive:
    """Shared interface of the shapes; see the module notes."""

    kind: str

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Exact signed distance to the surface, negative inside.

        Parameters
        ----------
        points : array-like, shape (..., 3)

        Returns
        -------
        ndarray, shape (...)
        """
        raise NotImplementedError

    def _closest(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def closest_point(self, points: np.ndarray) -> np.ndarray:
        """Closest surface point, shape (..., 3), of `points` (..., 3)."""
        return self._closest(check_points(points))[0]

    def normal(self, points: np.ndarray) -> np.ndarray:
        """Outward unit normal, shape (..., 3), at the closest surface point of `points`."""
        return self._closest(check_points(points))[1]

    def project(self, point: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Closest surface point and outward unit normal of one point.

        Parameters
        ----------
        point : array-like, shape (3,)

        Returns
        -------
        surface_point, normal : ndarray, shape (3,)
        """
        q, n = self._closest(check_vector(point, "point"))
        return q, n

    def to_dict(self) -> dict:
        """JSON-ready ``{"kind": ..., field: value}`` (lists for arrays)."""
        d = {"kind": self.kind}
        for k, v in self.__dict__.items():
            if not k.startswith("_"):
                d[k] = np.asarray(v).tolist() if isinstance(v, np.ndarray) else v
        return d


def _finish_normal(p, q, n_face):
    """Outward normal: direction q -> p when p is off the surface outside, else n_face."""
    return _unit_or(p - q, n_face)
