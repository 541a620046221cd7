"""Feasible swivel-angle intervals: where all seven IK angles are inside joint limits."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romkit.arm.ik import PreparedIK, WristPose, solve_ik
from romkit.arm.joint_limits import JointLimits
from romkit.arm.model import ArmModel

__all__ = ["FeasibleSwivel", "feasible_swivel"]


@dataclass(frozen=True)
class FeasibleSwivel:
    """Feasible ``phi`` intervals of a batch of wrist poses, in a flat (ragged) layout.

    Attributes
    ----------
    shape : tuple of int
        Leading shape of the poses.
    reachable : ndarray of bool, shape `shape`
    starts, ends : ndarray, shape (k,)
        Closed intervals ``[start, end]`` within ``[-pi, pi]``, sorted by pose then start.
        A feasible arc through ``phi = +-pi`` appears as two intervals, one starting at
        ``-pi`` and one ending at ``pi``.
    pose_index : ndarray of int, shape (k,)
        Flat (C-order) index of the pose each interval belongs to.
    """

    shape: tuple[int, ...]
    reachable: np.ndarray
    starts: np.ndarray
    ends: np.ndarray
    pose_index: np.ndarray

    def intervals(self, index: int | tuple[int, ...] = 0) -> np.ndarray:
        """Intervals of one pose, shape (k_i, 2); `index` is flat or a tuple into `shape`."""
        flat = int(np.ravel_multi_index(index, self.shape)) if isinstance(index, tuple) else index
        sel = self.pose_index == flat
        return np.stack([self.starts[sel], self.ends[sel]], axis=-1)

    @property
    def total_length(self) -> np.ndarray:
        """Summed length of the feasible intervals of each pose, shape `shape`."""
        n = int(np.prod(self.shape, dtype=np.int64))
        out = np.bincount(self.pose_index, self.ends - self.starts, minlength=n)
        return out.reshape(self.shape)

    def contains(self, phi: np.ndarray) -> np.ndarray:
        """Whether each pose's ``phi`` lies in one of its intervals; `phi` shape `shape`."""
        phi = np.broadcast_to(np.asarray(phi, dtype=float), self.shape).reshape(-1)
        hit = np.zeros(phi.size, dtype=bool)
        p = phi[self.pose_index]
        inside = (p >= self.starts) & (p <= self.ends)
        np.logical_or.at(hit, self.pose_index[inside], True)
        return hit.reshape(self.shape)


def _inside(ik: PreparedIK, phi: np.ndarray, limits: JointLimits) -> np.ndarray:
    res = ik.solve(phi)
    return limits.contains(res.angles) & res.reachable


def feasible_swivel(
    arm: ArmModel,
    pose: WristPose,
    limits: JointLimits,
    n: int = 720,
    tol: float = 1e-10,
) -> FeasibleSwivel:
    """Sub-intervals of ``[-pi, pi)`` of ``phi`` where all seven angles are within limits.

    Parameters
    ----------
    arm : ArmModel
    pose : WristPose
        Leading shape ``P``.
    limits : JointLimits
        Closed box on v0..v6.
    n : int
        Number of uniform samples of ``phi`` per pose; intervals (or gaps) narrower than
        ``2 pi / n`` can be missed.
    tol : float
        Width below which each boundary's bracket is bisected (the boundary error).

    Returns
    -------
    FeasibleSwivel

    Notes
    -----
    All poses are sampled at once, then every sign change of the inside-mask between
    neighbouring samples is bisected, all brackets together, until narrower than `tol`.
    Bisection of the mask (not of a continuous function) also handles boundaries that
    are jumps of an angle across the seams of its Euler representation.
    """
    if n < 3:
        raise ValueError(f"Expected `n` >= 3, got {n}")
    shape = pose.shape
    m = int(np.prod(shape, dtype=np.int64))
    flat = pose.reshape(m)
    h = 2 * np.pi / n
    grid = -np.pi + h * np.arange(n)
    col = WristPose(flat.rotation[:, None], flat.position[:, None])
    inside = _inside(PreparedIK(arm, col), grid, limits)  # (m, n)
    reachable = solve_ik(arm, flat, 0.0).reachable
    nxt = np.roll(inside, -1, axis=1)
    pi_idx, k_idx = np.nonzero(inside != nxt)
    lo = grid[k_idx].copy()
    hi = lo + h
    enter = ~inside[pi_idx, k_idx]  # outside at lo -> the boundary starts an interval
    sub = PreparedIK(arm, WristPose(flat.rotation[pi_idx], flat.position[pi_idx]))
    n_iter = int(np.ceil(np.log2(h / tol))) if lo.size else 0
    for _ in range(n_iter):
        mid = 0.5 * (lo + hi)
        same = _inside(sub, mid, limits) == inside[pi_idx, k_idx]
        lo = np.where(same, mid, lo)
        hi = np.where(same, hi, mid)
    b = 0.5 * (lo + hi)
    b = np.where(b > np.pi, b - 2 * np.pi, b)  # bracket after the last sample wraps
    full = np.flatnonzero(inside[:, 0])  # feasible at -pi (= pi): add the wrap ends
    starts = np.concatenate([b[enter], np.full(full.size, -np.pi)])
    s_pose = np.concatenate([pi_idx[enter], full])
    ends = np.concatenate([b[~enter], np.full(full.size, np.pi)])
    e_pose = np.concatenate([pi_idx[~enter], full])
    so = np.lexsort((starts, s_pose))
    eo = np.lexsort((ends, e_pose))
    return FeasibleSwivel(
        shape=shape,
        reachable=reachable.reshape(shape),
        starts=starts[so],
        ends=ends[eo],
        pose_index=s_pose[so].astype(np.intp),
    )
