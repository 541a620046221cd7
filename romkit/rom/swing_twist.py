"""Swing-twist decomposition of joint rotations (quaternions scalar-last, radians).

Convention
----------
A rotation ``q`` of a bone whose rest direction is the unit vector ``axis`` (in the parent
frame) is split as ``q = q_swing * q_twist``:

* ``q_twist`` is a rotation by ``tau`` about ``axis`` and is applied **first**, about the
  rest bone axis (so it spins the bone about its own long axis without moving it);
* ``q_swing`` is the minimal rotation (axis perpendicular to ``axis``) taking ``axis`` to
  the swing direction ``d = R(q) axis``, the bone's direction after the rotation.

The swing is represented by ``d`` (a unit vector, 2 degrees of freedom), the twist by
``tau`` in ``[-pi, pi)``. The swing angle is ``arccos(d . axis)``. At a swing of 180 deg the
twist is undefined (every ``q_swing`` axis perpendicular to ``axis`` works): such rotations
are flagged in ``singular`` and get ``tau = NaN``.

The twist is ``tau = 2 atan2(v . axis, w)`` for ``q = (v, w)``, wrapped, so ``q`` and
``-q`` give the same twist.
"""

from __future__ import annotations

import numpy as np

__all__ = ["quat_from_swing_twist", "swing_angle", "swing_twist_from_quat", "wrap_angle"]


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Wrap angles to ``[-pi, pi)``.

    Parameters
    ----------
    a : array-like
        Angles, radians.

    Returns
    -------
    ndarray
        The same angles modulo 2 pi, in ``[-pi, pi)``, same shape.
    """
    return (np.asarray(a, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def _unit_axis(axis) -> np.ndarray:
    a = np.asarray(axis, dtype=float)
    if a.shape[-1:] != (3,):
        raise ValueError(f"Expected `axis` to have shape (..., 3), got {a.shape}")
    n = np.linalg.norm(a, axis=-1, keepdims=True)
    if np.any(n == 0) or not np.all(np.isfinite(n)):
        raise ValueError("Expected `axis` to be a finite non-zero vector")
    return a / n


def _rotate(v: np.ndarray, w: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Rotate vectors ``x`` by unit quaternions ``(v, w)`` (shapes broadcast)."""
    t = 2.0 * np.cross(v, x)
    return x + w[..., None] * t + np.cross(v, t)


def swing_twist_from_quat(
    q: np.ndarray, axis, singular_tol: float = 1e-6
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split rotations into a swing direction and a twist angle about `axis`.

    Parameters
    ----------
    q : array-like, shape (..., 4)
        Rotations as quaternions, scalar-last (need not be normalised; they are).
    axis : array-like, shape (3,) or (..., 3)
        The bone axis at rest, in the frame `q` rotates in (normalised here).
    singular_tol : float
        A rotation is singular when its swing angle is within `singular_tol` radians of pi.

    Returns
    -------
    d : ndarray, shape (..., 3)
        Swing direction ``R(q) axis`` (unit vectors).
    tau : ndarray, shape (...)
        Twist about `axis` in ``[-pi, pi)``, applied before the swing; NaN where singular.
    singular : ndarray of bool, shape (...)
        Swing within `singular_tol` of 180 deg (twist undefined).
    """
    q = np.asarray(q, dtype=float)
    if q.ndim == 0 or q.shape[-1] != 4:
        raise ValueError(f"Expected `q` to have shape (..., 4), got {q.shape}")
    a = _unit_axis(axis)
    norm = np.linalg.norm(q, axis=-1)
    if np.any(norm == 0) or not np.all(np.isfinite(norm)):
        raise ValueError("Expected `q` to hold finite non-zero quaternions")
    q = q / norm[..., None]
    v, w = q[..., :3], q[..., 3]
    p = np.sum(v * a, axis=-1)
    d = _rotate(v, w, np.broadcast_to(a, v.shape))
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    # |(p, w)| = cos(swing / 2) = sin((pi - swing) / 2)
    singular = np.hypot(p, w) < np.sin(0.5 * singular_tol)
    tau = wrap_angle(2.0 * np.arctan2(p, w))
    tau = np.where(singular, np.nan, tau)
    return d, tau, singular


def swing_angle(d: np.ndarray, axis) -> np.ndarray:
    """Swing angle ``arccos(d . axis)``.

    Parameters
    ----------
    d : array-like, shape (..., 3)
        Unit swing directions.
    axis : array-like, shape (3,) or (..., 3)
        The bone axis at rest (normalised here).

    Returns
    -------
    ndarray, shape (...)
        Radians, in ``[0, pi]``.
    """
    a = _unit_axis(axis)
    return np.arccos(np.clip(np.sum(np.asarray(d, dtype=float) * a, axis=-1), -1.0, 1.0))


def _perpendicular(a: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to each unit vector in ``a`` (..., 3)."""
    e = np.zeros_like(a)
    idx = np.argmin(np.abs(a), axis=-1)
    np.put_along_axis(e, idx[..., None], 1.0, axis=-1)
    p = np.cross(a, e)
    return p / np.linalg.norm(p, axis=-1, keepdims=True)


def quat_from_swing_twist(d: np.ndarray, tau: np.ndarray, axis) -> np.ndarray:
    """Rotations from swing directions and twists (inverse of `swing_twist_from_quat`).

    Parameters
    ----------
    d : array-like, shape (..., 3)
        Swing directions (normalised here).
    tau : array-like, shape (...)
        Twist about `axis`, radians, applied before the swing.
    axis : array-like, shape (3,) or (..., 3)
        The bone axis at rest.

    Returns
    -------
    q : ndarray, shape (..., 4)
        Unit quaternions, scalar-last, with ``w >= 0``. Where ``d = -axis`` the swing
        axis is an arbitrary (deterministic) perpendicular of `axis`.
    """
    d = np.asarray(d, dtype=float)
    if d.ndim == 0 or d.shape[-1] != 3:
        raise ValueError(f"Expected `d` to have shape (..., 3), got {d.shape}")
    tau = np.asarray(tau, dtype=float)
    if tau.shape != d.shape[:-1]:
        raise ValueError(f"Expected `tau` to have shape {d.shape[:-1]}, got {tau.shape}")
    a = np.broadcast_to(_unit_axis(axis), d.shape)
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    c = np.sum(a * d, axis=-1)
    # minimal rotation a -> d: (a x d, 1 + a.d), normalised; antipodal: pi about a perpendicular
    sv = np.cross(a, d)
    sw = 1.0 + c
    anti = sw < 1e-12
    if np.any(anti):
        sv = np.where(anti[..., None], _perpendicular(a), sv)
        sw = np.where(anti, 0.0, sw)
    sn = np.sqrt(np.sum(sv * sv, axis=-1) + sw * sw)
    sv, sw = sv / sn[..., None], sw / sn
    tv, tw = np.sin(0.5 * tau)[..., None] * a, np.cos(0.5 * tau)
    # Hamilton product swing * twist
    qv = sw[..., None] * tv + tw[..., None] * sv + np.cross(sv, tv)
    qw = sw * tw - np.sum(sv * tv, axis=-1)
    q = np.concatenate([qv, qw[..., None]], axis=-1)
    return np.where(q[..., 3:] < 0, -q, q)
