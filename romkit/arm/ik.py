"""Analytic 7-DOF arm IK parameterised by the swivel angle (Tolani et al. 2000; Kallmann 2008).

All geometry is done in the mirrored side frame of `romkit.arm.angles` (``x`` lateral,
``y`` up, ``z`` forward, shoulder at the origin), where left and right arms are the same.

Swivel angle
------------
The elbow lies on a circle about the shoulder-wrist axis ``n``: centre ``a n`` and
radius ``r`` with ``a = (L1^2 - L2^2 + d^2) / (2 d)``, ``r = sqrt(L1^2 - a^2)``. The
elbow is ``a n + r (cos(phi) u + sin(phi) w)`` where ``u`` is the reference direction
and ``w = n x u``. So ``phi`` turns right-handedly about the shoulder-to-wrist axis *in
the side frame*: for a forward reach ``phi = 0`` puts the elbow straight below the axis
and ``phi > 0`` swings it outwards (laterally) and up, on either arm.

The reference is the thorax's down direction ``g = -y`` carried from a fixed axis
`REFERENCE_AXIS` ``n0`` (horizontal, halfway between lateral and forward) to ``n`` by the
smallest rotation taking ``n0`` onto ``n``:

    u(n) = g - (n . g) / (1 + n . n0) (n + n0)

So on every horizontal axis ``u = g`` exactly (projected gravity), and ``u`` turns
smoothly everywhere else, through the hanging arm and overhead alike. A continuous
reference on the whole sphere of axes cannot exist (hairy-ball theorem); this one is
smooth everywhere except at the single direction `SINGULAR_AXIS` ``-n0``: horizontal,
halfway between medial and backward, the wrist inside the upper back, where no recorded
arm goes (69.8 deg from the nearest of 88,178 frames over every arm-bearing take in the
shared mocap set; docs/conventions.md). Relative to parallel transport, ``u`` turns about
``n`` by at most ``tan(theta / 2)`` radians per radian of axis motion, ``theta`` the axis's
angle from ``n0``. For a hanging arm, ``phi = 0`` puts the elbow medial-backward
(``-n0``), ``phi = +45 deg`` straight backward; overhead, ``phi = 0`` is lateral-forward.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numpy.typing import ArrayLike

from romkit.arm.angles import (
    shoulder_angles_from_matrix_entries,
    wrist_angles_from_matrix_entries,
)
from romkit.arm.model import ArmModel
from romkit.arm.wrist_pose import WristPose

__all__ = [
    "REFERENCE_AXIS",
    "SINGULAR_AXIS",
    "IKReason",
    "IKResult",
    "PreparedIK",
    "WristPose",
    "solve_ik",
    "swivel_angle_from_positions",
    "swivel_reference",
]

#: Side-frame axis ``n0`` from which the swivel reference is carried (lateral-forward).
REFERENCE_AXIS = np.array([1.0, 0.0, 1.0]) / np.sqrt(2.0)
#: The one shoulder-wrist direction (side frame) where the reference is undefined.
SINGULAR_AXIS = -REFERENCE_AXIS
_N0X, _N0Z = float(REFERENCE_AXIS[0]), float(REFERENCE_AXIS[2])
_TINY = 1e-12
#: Targets within this distance (metres) of the reachable shell count as reached:
#: a straight arm recorded at full reach lands a rounding error beyond it.
REACH_TOLERANCE = 1e-9


class IKReason(IntEnum):
    """Why a target is (not) reachable."""

    OK = 0
    TOO_FAR = 1
    TOO_CLOSE = 2


@dataclass(frozen=True)
class IKResult:
    """Solutions of `solve_ik`, shape ``B`` = broadcast of the poses' and ``phi``'s shapes.

    Attributes
    ----------
    angles : ndarray, shape (*B, 7)
        v0..v6, radians. For unreachable targets, the posture reaching the nearest point
        of the reachable shell along the shoulder-wrist direction with the target hand
        rotation.
    elbow : ndarray, shape (*B, 3)
        Elbow joint centre, world coordinates.
    reachable : ndarray of bool, shape B
    reason : ndarray of int8, shape B
        `IKReason` codes.
    miss_distance : ndarray, shape B
        Metres by which the wrist target lies outside the reachable shell (0 if reachable).
    phi : ndarray, shape B
        The swivel angles solved for.
    """

    angles: np.ndarray
    elbow: np.ndarray
    reachable: np.ndarray
    reason: np.ndarray
    miss_distance: np.ndarray
    phi: np.ndarray

    @property
    def reason_names(self) -> np.ndarray:
        """`reason` as strings (``"OK"``, ``"TOO_FAR"``, ``"TOO_CLOSE"``), shape B."""
        return np.array([m.name for m in IKReason])[self.reason]


def _reference(nx: np.ndarray, ny: np.ndarray, nz: np.ndarray) -> tuple[np.ndarray, ...]:
    """Components of ``u`` and ``w = n x u`` for unit axes ``n`` (side frame)."""
    den = 1.0 + _N0X * nx + _N0Z * nz  # 1 + n . n0, zero only at SINGULAR_AXIS
    # exactly at the singular axis (horizontal) any perpendicular will do: g itself
    f = np.where(den > _TINY, ny / np.where(den > _TINY, den, 1.0), 0.0)
    ux, uy, uz = f * (nx + _N0X), f * ny - 1.0, f * (nz + _N0Z)
    norm = np.sqrt(ux * ux + uy * uy + uz * uz)  # 1 up to rounding
    ux, uy, uz = ux / norm, uy / norm, uz / norm
    wx, wy, wz = ny * uz - nz * uy, nz * ux - nx * uz, nx * uy - ny * ux
    return ux, uy, uz, wx, wy, wz


def swivel_reference(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Swivel reference ``u`` and ``w = n x u`` for shoulder-wrist axes in the side frame.

    Parameters
    ----------
    axis : array-like, shape (..., 3)
        Shoulder-to-wrist directions in side-frame coordinates (normalised here).

    Returns
    -------
    u, w : ndarray, shape (..., 3)
        Orthonormal directions spanning the elbow circle's plane; ``phi = 0`` is ``u``.
    """
    n = np.asarray(axis, dtype=float)
    if n.shape[-1:] != (3,):
        raise ValueError(f"Expected `axis` to have shape (..., 3), got {n.shape}")
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    c = _reference(n[..., 0], n[..., 1], n[..., 2])
    return np.stack(c[:3], axis=-1), np.stack(c[3:], axis=-1)


def _side_axis(arm: ArmModel, wrist: np.ndarray) -> tuple[np.ndarray, ...]:
    c = arm.points_to_side(wrist)
    d = np.linalg.norm(c, axis=-1)
    safe = np.where(d > _TINY, d, 1.0)
    nx = np.where(d > _TINY, c[..., 0] / safe, 0.0)
    ny = np.where(d > _TINY, c[..., 1] / safe, -1.0)
    nz = np.where(d > _TINY, c[..., 2] / safe, 0.0)
    return d, nx, ny, nz


def swivel_angle_from_positions(
    arm: ArmModel,
    elbow: np.ndarray,
    wrist: np.ndarray,
    shoulder: np.ndarray | None = None,
) -> np.ndarray:
    """Swivel angle of given elbow positions.

    Parameters
    ----------
    arm : ArmModel
        Supplies the side frame (and the shoulder position if `shoulder` is None).
    elbow, wrist : array-like, shape (..., 3)
        World positions; broadcast together.
    shoulder : array-like, shape (..., 3), optional
        World shoulder positions, e.g. per frame of a take; default ``arm.shoulder``.

    Returns
    -------
    ndarray, shape (...)
        ``phi`` in ``[-pi, pi]``.
    """
    elbow = np.asarray(elbow, dtype=float)
    wrist = np.asarray(wrist, dtype=float)
    for name, a in (("elbow", elbow), ("wrist", wrist)):
        if a.shape[-1:] != (3,):
            raise ValueError(f"Expected `{name}` to have shape (..., 3), got {a.shape}")
    if shoulder is not None:
        off = arm.shoulder - np.asarray(shoulder, dtype=float)
        elbow, wrist = elbow + off, wrist + off
    _, nx, ny, nz = _side_axis(arm, wrist)
    ux, uy, uz, wx, wy, wz = _reference(nx, ny, nz)
    e = arm.points_to_side(elbow)
    ex, ey, ez = e[..., 0], e[..., 1], e[..., 2]
    return np.arctan2(ex * wx + ey * wy + ez * wz, ex * ux + ey * uy + ez * uz)


def solve_ik(arm: ArmModel, pose: WristPose, phi: ArrayLike) -> IKResult:
    """Joint angles reaching wrist poses with given swivel angles, in closed form.

    Parameters
    ----------
    arm : ArmModel
    pose : WristPose
        Target hand rotations and wrist positions, leading shape ``P``.
    phi : array-like, shape Q
        Swivel angles, radians; ``P`` and ``Q`` broadcast to the result shape ``B``
        (e.g. ``P = (n_pose, 1)`` and ``Q = (n_phi,)`` for every pair). Work that
        depends on the pose only is done once per pose.

    Returns
    -------
    IKResult

    Notes
    -----
    ``v3`` follows from the law of cosines, ``cos v3 = (d^2 - L1^2 - L2^2) / (2 L1 L2)``.
    The upper arm frame has ``-y`` along the upper arm and its ``x`` (the elbow flexion
    axis) along ``n x (cos(phi) u + sin(phi) w)``, defined even with the elbow straight;
    ``v4, v5, v6`` decompose the remaining hand rotation. With the elbow straight
    (``d = L1 + L2``) ``v2`` and ``v4`` share an axis and ``phi`` only sets how the
    twist is split between them. For fixed poses and many swivel angles in turn (a
    search), `PreparedIK` does the pose-level work once.
    """
    return _solve_phi(arm, _PoseTerms.of(arm, pose), phi)


@dataclass(frozen=True)
class _PoseTerms:
    """What `solve_ik` computes from the poses alone, leading shape ``P``."""

    d: np.ndarray
    reason: np.ndarray
    miss: np.ndarray
    v3: np.ndarray
    c3: np.ndarray
    s3: np.ndarray
    alpha: np.ndarray
    rho: np.ndarray
    axes: tuple[np.ndarray, ...]  # nx, ny, nz, ux, uy, uz, wx, wy, wz
    dots: tuple[np.ndarray, ...]  # n, u, w . hand column j, j = 0, 1, 2 (9 arrays)

    @classmethod
    def of(cls, arm: ArmModel, pose: WristPose) -> _PoseTerms:
        l1, l2 = float(arm.lengths[0]), float(arm.lengths[1])
        d, nx, ny, nz = _side_axis(arm, pose.position)
        d_max, d_min = l1 + l2, abs(l1 - l2)
        too_far = d > d_max + REACH_TOLERANCE
        too_close = d < d_min - REACH_TOLERANCE
        reason = np.where(too_far, IKReason.TOO_FAR, np.where(too_close, IKReason.TOO_CLOSE, 0))
        miss = np.where(too_far, d - d_max, np.where(too_close, d_min - d, 0.0))
        dc = np.clip(d, max(d_min, _TINY), d_max)
        cos3 = np.clip((dc * dc - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0)
        alpha = np.clip((l1 * l1 - l2 * l2 + dc * dc) / (2 * dc * l1), -1.0, 1.0)  # a / L1
        ux, uy, uz, wx, wy, wz = _reference(nx, ny, nz)
        rh = np.broadcast_to(arm.rotations_to_side(pose.rotation), d.shape + (3, 3))
        h = [(rh[..., 0, j], rh[..., 1, j], rh[..., 2, j]) for j in range(3)]  # hand columns
        # pose-level dot products of n, u, w with each hand column
        dots = [a * hx + b * hy + c * hz for hx, hy, hz in h
                for a, b, c in ((nx, ny, nz), (ux, uy, uz), (wx, wy, wz))]  # fmt: skip
        return cls(
            d, reason, miss, np.arccos(cos3), cos3, np.sqrt(1.0 - cos3 * cos3), alpha,
            np.sqrt(1.0 - alpha * alpha), (nx, ny, nz, ux, uy, uz, wx, wy, wz), tuple(dots),
        )  # fmt: skip

    def take(self, index: np.ndarray) -> _PoseTerms:
        """The terms of poses `index` (an index into the first axis)."""
        i = index
        return _PoseTerms(
            self.d[i], self.reason[i], self.miss[i], self.v3[i], self.c3[i], self.s3[i],
            self.alpha[i], self.rho[i], tuple(x[i] for x in self.axes),
            tuple(x[i] for x in self.dots),
        )  # fmt: skip


class PreparedIK:
    """`solve_ik` for fixed poses and many swivel angles: the pose-level work done once.

    ``PreparedIK(arm, poses).solve(phi, index)`` equals ``solve_ik(arm,
    WristPose(poses.rotation[index], poses.position[index]), phi)`` (poses of one leading
    axis) to the last bit, in about half the time.

    Parameters
    ----------
    arm : ArmModel
    pose : WristPose
        Leading shape ``P``.
    """

    def __init__(self, arm: ArmModel, pose: WristPose) -> None:
        self.arm = arm
        self.terms = _PoseTerms.of(arm, pose)

    def solve(self, phi: ArrayLike, index: np.ndarray | None = None) -> IKResult:
        """Solutions at swivel angles `phi`, for all poses or for poses `index`.

        Parameters
        ----------
        phi : array-like
            Radians; broadcasts with ``P`` (or with `index`'s shape).
        index : array of int, optional
            Poses to solve (into the first axis of ``P``), each as often as wanted.

        Returns
        -------
        IKResult
        """
        terms = self.terms if index is None else self.terms.take(index)
        return _solve_phi(self.arm, terms, phi)


def _solve_phi(arm: ArmModel, t: _PoseTerms, phi: ArrayLike) -> IKResult:
    l1 = float(arm.lengths[0])
    phi = np.asarray(phi, dtype=float)
    c3, s3, alpha, rho = t.c3, t.s3, t.alpha, t.rho
    nx, ny, nz, ux, uy, uz, wx, wy, wz = t.axes
    dots = {(a, j): t.dots[3 * j + k] for j in range(3) for k, a in enumerate("nuw")}
    cp, sp = np.cos(phi), np.sin(phi)
    # elbow offset direction u_phi and upper-arm frame columns (x, col1, col2)
    upx, upy, upz = cp * ux + sp * wx, cp * uy + sp * wy, cp * uz + sp * wz
    col1x, col1y, col1z = -alpha * nx - rho * upx, -alpha * ny - rho * upy, -alpha * nz - rho * upz
    col2x, col2y, col2z = rho * nx - alpha * upx, rho * ny - alpha * upy, rho * nz - alpha * upz
    x0 = cp * wx - sp * ux
    v0, v1, v2 = shoulder_angles_from_matrix_entries(x0, col1x, col2x, col1y, col1z, col2y, col2z)

    def m(i: int, j: int) -> np.ndarray:  # (R_upper^T R_hand)[i, j]
        uphi = cp * dots["u", j] + sp * dots["w", j]
        if i == 0:
            return cp * dots["w", j] - sp * dots["u", j]
        if i == 1:
            return -alpha * dots["n", j] - rho * uphi
        return rho * dots["n", j] - alpha * uphi

    m10, m11, m12, m20, m21, m22 = m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1), m(2, 2)
    v4, v5, v6 = wrist_angles_from_matrix_entries(
        h02=m(0, 2),
        h22=s3 * m12 + c3 * m22,
        h12=c3 * m12 - s3 * m22,
        h10=c3 * m10 - s3 * m20,
        h11=c3 * m11 - s3 * m21,
        h00=m(0, 0),
        h20=s3 * m10 + c3 * m20,
    )
    shape = np.broadcast_shapes(t.d.shape, phi.shape)
    angles = np.empty(shape + (7,))
    for k, a in enumerate((v0, v1, v2, t.v3, v4, v5, v6)):
        angles[..., k] = a
    el = l1 * np.stack(np.broadcast_arrays(-col1x, -col1y, -col1z), axis=-1)
    elbow = arm.points_from_side(el)
    return IKResult(
        angles=angles,
        elbow=elbow,
        reachable=np.broadcast_to(t.reason == 0, shape),
        reason=np.broadcast_to(t.reason.astype(np.int8), shape),
        miss_distance=np.broadcast_to(t.miss, shape),
        phi=np.broadcast_to(phi, shape),
    )
