"""Vectorised rotation conversions on plain arrays (quaternions scalar-last).

These agree with `scipy.spatial.transform.Rotation` (the tests pin that) and
exist because the BVH reader converts millions of Euler triples: composing the
elementary half-angle quaternions in numpy is about 20 times faster than
`Rotation.from_euler` on large batches.
"""

from __future__ import annotations

import numpy as np

__all__ = ["matrix_from_quat", "quat_from_euler", "quat_multiply"]

_AXIS = {"X": 0, "Y": 1, "Z": 2}


def quat_multiply(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product ``p * q`` of scalar-last quaternions.

    Parameters
    ----------
    p, q : array-like, shape (..., 4)

    Returns
    -------
    ndarray, shape (..., 4)
    """
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    px, py, pz, pw = np.moveaxis(p, -1, 0)
    qx, qy, qz, qw = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
            pw * qw - px * qx - py * qy - pz * qz,
        ],
        axis=-1,
    )


def _mul(p: tuple, q: tuple) -> tuple:
    px, py, pz, pw = p
    qx, qy, qz, qw = q
    return (
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
        pw * qw - px * qx - py * qy - pz * qz,
    )


def quat_from_euler(angles: np.ndarray, order: str, degrees: bool = False) -> np.ndarray:
    """Quaternions from intrinsic Euler angles.

    Parameters
    ----------
    angles : array-like, shape (..., len(order))
        Angles of the rotations in `order`.
    order : str
        One to three uppercase axis letters, e.g. ``"ZXY"``: intrinsic rotations,
        so ``"ZXY"`` is ``R = Rz(a0) @ Rx(a1) @ Ry(a2)`` (as `Rotation.from_euler`
        with uppercase letters).
    degrees : bool
        Angles in degrees instead of radians.

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions, scalar-last, with ``w >= 0``.
    """
    if not (1 <= len(order) <= 3) or any(c not in _AXIS for c in order):
        raise ValueError(f"Expected `order` of 1 to 3 letters from 'XYZ', got {order!r}")
    a = np.asarray(angles, dtype=float)
    if a.shape[-1:] != (len(order),):
        raise ValueError(
            f"Expected `angles` to have shape (..., {len(order)}) for order {order!r}, "
            f"got {a.shape}"
        )
    lead = a.shape[:-1]
    half = np.moveaxis(a.reshape(-1, len(order)), -1, 0) * (np.pi / 360 if degrees else 0.5)
    s, c = np.sin(half), np.cos(half)
    zero = np.zeros_like(c[0])
    out: tuple | None = None
    for k, axis in enumerate(order):
        e = [zero, zero, zero, c[k]]
        e[_AXIS[axis]] = s[k]
        out = tuple(e) if out is None else _mul(out, tuple(e))
    assert out is not None  # `order` has three axes
    q = np.empty((c.shape[1], 4))
    sign = np.where(out[3] < 0, -1.0, 1.0)
    for i in range(4):
        np.multiply(out[i], sign, out=q[:, i])
    return q.reshape(lead + (4,))


def matrix_from_quat(q: np.ndarray) -> np.ndarray:
    """Rotation matrices from unit quaternions.

    Parameters
    ----------
    q : array-like, shape (..., 4)
        Scalar-last quaternions; normalised here.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (4,):
        raise ValueError(f"Expected `q` to have shape (..., 4), got {q.shape}")
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = np.moveaxis(q, -1, 0)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    m = np.empty(q.shape[:-1] + (3, 3))
    m[..., 0, 0] = 1 - 2 * (yy + zz)
    m[..., 0, 1] = 2 * (xy - wz)
    m[..., 0, 2] = 2 * (xz + wy)
    m[..., 1, 0] = 2 * (xy + wz)
    m[..., 1, 1] = 1 - 2 * (xx + zz)
    m[..., 1, 2] = 2 * (yz - wx)
    m[..., 2, 0] = 2 * (xz - wy)
    m[..., 2, 1] = 2 * (yz + wx)
    m[..., 2, 2] = 1 - 2 * (xx + yy)
    return m
