"""Forward kinematics of a `Motion`, vectorised over frames.

Internally every 3x3 rotation is held component-major, ``R[i, l]`` an array over
(joints, frames), so that composing a whole level of the tree is 45 elementwise
multiply-adds on long arrays instead of many tiny matrix products. The loop runs
over the tree's depth levels (so over joints), never over frames.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from romkit.io.hierarchy import Skeleton
from romkit.io.motion import EulerChannels, Motion

__all__ = ["Pose", "forward_kinematics", "rest_pose_positions", "standing_height", "up_axis"]

_AXES = {"X": 0, "Y": 1, "Z": 2}


@dataclass(frozen=True)
class Pose:
    """World transforms of every joint over frames.

    Attributes
    ----------
    positions : ndarray, shape (n_frames, n_joints, 3)
        World position of each joint, metres.
    rotations : ndarray, shape (n_frames, n_joints, 3, 3), or None
        World rotation matrix of each joint's frame (columns are its axes); None when
        not asked for.
    end_sites : ndarray, shape (n_frames, n_end_sites, 3)
        World position of each End Site (empty unless requested).

    Notes
    -----
    The arrays may be strided views of romkit's component-major working arrays;
    use ``np.ascontiguousarray`` if a C-ordered copy is needed.
    """

    positions: np.ndarray
    rotations: np.ndarray | None
    end_sites: np.ndarray

    def __getitem__(self, frames) -> Pose:
        """The transforms at some frames (a slice of frames gives views, not copies)."""
        rotations = None if self.rotations is None else self.rotations[frames]
        return Pose(self.positions[frames], rotations, self.end_sites[frames])


def _elementary(axis: int, c: np.ndarray, s: np.ndarray, ns: np.ndarray) -> list[list]:
    """Symbolic rotation matrix about `axis`: entries are 0, 1 or arrays."""
    if axis == 0:
        return [[1, 0, 0], [0, c, ns], [0, s, c]]
    if axis == 1:
        return [[c, 0, s], [0, 1, 0], [ns, 0, c]]
    return [[c, ns, 0], [s, c, 0], [0, 0, 1]]


def _sym_mul(a, b):
    if (isinstance(a, int) and a == 0) or (isinstance(b, int) and b == 0):
        return 0
    if isinstance(a, int):
        return b
    if isinstance(b, int):
        return a
    return a * b


def _sym_matmul(A: list[list], B: list[list]) -> list[list]:
    out = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]
    for i in range(3):
        for j in range(3):
            acc = 0
            for k in range(3):
                term = _sym_mul(A[i][k], B[k][j])
                if isinstance(term, int) and term == 0:
                    continue
                acc = term if isinstance(acc, int) and acc == 0 else acc + term
            out[i][j] = acc
    return out


def matrices_from_euler_cm(angles_deg: np.ndarray, order: str) -> list[list]:
    """Rotation matrices of intrinsic Euler angles, component-major.

    Parameters
    ----------
    angles_deg : ndarray, shape (len(order), ...)
        Angles in degrees, one leading row per axis of `order`.
    order : str
        Intrinsic axis sequence, e.g. ``"ZXY"`` (``R = Rz @ Rx @ Ry``).

    Returns
    -------
    list of list
        3x3 nested lists whose entries are arrays of shape ``angles_deg.shape[1:]``
        or the integers 0 and 1.
    """
    rad = np.deg2rad(angles_deg)
    c, s = np.cos(rad), np.sin(rad)
    out: Any = None
    for k, axis in enumerate(order):
        e = _elementary(_AXES[axis], c[k], s[k], -s[k])
        out = e if out is None else _sym_matmul(out, e)
    assert out is not None  # `order` has three axes
    return out


class _Plan:
    """Joint order for forward kinematics: by depth, joints with children first.

    In this order every level of the tree is a contiguous slice, so a level is
    composed with in-place array operations; `order[k]` is the joint at slot k.
    """

    def __init__(self, skeleton: Skeleton, need_rotation: np.ndarray) -> None:
        depth = skeleton.depth()
        self.order = np.lexsort((~need_rotation, depth))
        self.slot = np.empty_like(self.order)
        self.slot[self.order] = np.arange(self.order.size)
        par = skeleton.parents[self.order]
        self.parent_slot = np.where(par >= 0, self.slot[np.maximum(par, 0)], -1)
        d = depth[self.order]
        bounds = np.flatnonzero(np.diff(d)) + 1
        starts = np.concatenate([[0], bounds])
        stops = np.concatenate([bounds, [d.size]])
        needed = need_rotation[self.order]
        # (start, stop of the joints needing rotations, stop)
        self.levels = [
            (a, a + int(needed[a:b].sum()), b) for a, b in zip(starts, stops, strict=True)
        ]
        self.need_rotation = need_rotation


def _local_matrices(motion: Motion, frames: slice, plan: _Plan) -> np.ndarray:
    """Local rotations of some frames in plan order, shape (3, 3, n_joints, n_chunk).

    Joints whose world rotation is not needed are left as identity.
    """
    src = motion._quat
    nj = motion.n_joints
    if isinstance(src, EulerChannels):
        angles = src.angles[frames]
        L = np.zeros((3, 3, nj, angles.shape[0]))
        L[0, 0] = L[1, 1] = L[2, 2] = 1.0
        for order, joints, cols in src.groups:
            keep = plan.need_rotation[joints]
            if not keep.any():
                continue
            joints, cols = joints[keep], cols[keep]
            ang = np.ascontiguousarray(np.moveaxis(angles[:, cols], -1, 0).transpose(0, 2, 1))
            m = matrices_from_euler_cm(ang, order)  # entries (k, n_chunk)
            dest = plan.slot[joints]
            for i in range(3):
                for j in range(3):
                    L[i, j, dest] = m[i][j]
        return L
    q = np.moveaxis(np.asarray(src[frames], dtype=float), -1, 0).transpose(0, 2, 1)
    q = q[:, plan.order]
    q = q / np.sqrt((q * q).sum(axis=0))
    x, y, z, w = q
    L = np.empty((3, 3) + x.shape)
    L[0, 0] = 1 - 2 * (y * y + z * z)
    L[0, 1] = 2 * (x * y - w * z)
    L[0, 2] = 2 * (x * z + w * y)
    L[1, 0] = 2 * (x * y + w * z)
    L[1, 1] = 1 - 2 * (x * x + z * z)
    L[1, 2] = 2 * (y * z - w * x)
    L[2, 0] = 2 * (x * z - w * y)
    L[2, 1] = 2 * (y * z + w * x)
    L[2, 2] = 1 - 2 * (x * x + y * y)
    return L


def _local_translations(motion: Motion, frames: slice, plan: _Plan) -> np.ndarray:
    """Local translations of some frames in plan order, shape (3, n_joints, n_chunk)."""
    sk = motion.skeleton
    tr = motion.translations[frames]
    T = np.empty((3, sk.n_joints, tr.shape[0]))
    T[:] = sk.offsets[plan.order].T[:, :, None]
    if motion.translated_joints.size:
        T[:, plan.slot[motion.translated_joints]] = tr.transpose(2, 1, 0)
    return T


def _chain(plan: _Plan, L: np.ndarray, T: np.ndarray, W: np.ndarray, P: np.ndarray) -> None:
    """World rotations W (3, 3, J, n) and positions P (3, J, n) in plan order, in place."""
    for a, r, b in plan.levels:
        par = plan.parent_slot[a:b]
        if par[0] < 0:  # the roots form the first level
            W[:, :, a:b] = L[:, :, a:b]
            P[:, a:b] = T[:, a:b]
            continue
        Wp = W[:, :, par]
        tmp = np.empty((b - a, W.shape[-1]))
        for i in range(3):
            o = P[i, a:b]
            np.multiply(Wp[i, 0], T[0, a:b], out=o)
            o += P[i, par]
            for m in (1, 2):
                np.multiply(Wp[i, m], T[m, a:b], out=tmp)
                o += tmp
            if r == a:
                continue
            for j in range(3):
                o = W[i, j, a:r]
                np.multiply(Wp[i, 0, : r - a], L[0, j, a:r], out=o)
                for m in (1, 2):
                    np.multiply(Wp[i, m, : r - a], L[m, j, a:r], out=tmp[: r - a])
                    o += tmp[: r - a]


#: Frames processed together: small enough for the working arrays to stay in cache
#: (and below the allocator's mmap threshold), large enough to amortise Python.
FK_CHUNK = 256


def forward_kinematics(motion: Motion, *, end_sites: bool = False, rotations: bool = True) -> Pose:
    """World positions and rotations of every joint for every frame.

    Parameters
    ----------
    motion : Motion
        The take.
    end_sites : bool
        Also compute the world positions of the End Sites.
    rotations : bool
        Also return every joint's world rotation. With False, joints without
        children (and without End Sites, if those are asked for) get no local or
        world rotation at all, and ``Pose.rotations`` is None: positions only, faster.

    Returns
    -------
    Pose
        ``positions`` (n_frames, n_joints, 3), ``rotations`` (n_frames, n_joints, 3, 3)
        and ``end_sites`` (n_frames, n_end_sites, 3).

    Notes
    -----
    A joint's world transform is its parent's composed with its local one,
    ``R_j = R_parent @ R_local_j`` and ``p_j = p_parent + R_parent @ t_local_j``,
    where ``t_local_j`` is the rest offset or, where the joint has position
    channels, the animated translation. Roots use their local transform as world.
    For a motion read from BVH, local rotation matrices are built directly from
    the Euler channels, without going through quaternions.
    """
    sk = motion.skeleton
    nf, nj = motion.n_frames, sk.n_joints
    need = np.ones(nj, dtype=bool)
    if not rotations:
        need = np.zeros(nj, dtype=bool)
        need[sk.parents[sk.parents >= 0]] = True
        if end_sites:
            need[sk.end_site_parents] = True
    plan = _Plan(sk, need)
    chunk = min(FK_CHUNK, nf)
    # positions only: the world rotations live one chunk at a time, never the whole take
    W = np.empty((3, 3, nj, nf if rotations else chunk))
    P = np.empty((3, nj, chunk))
    positions = np.empty((nf, nj, 3))
    n_es = sk.end_site_parents.size if end_sites else 0
    es = np.empty((nf, n_es, 3))
    es_par = plan.slot[sk.end_site_parents]
    es_off = sk.end_site_offsets.T[None, :, :, None]  # (1, 3, E, 1)
    for start in range(0, nf, FK_CHUNK):
        f = slice(start, min(start + FK_CHUNK, nf))
        n = f.stop - f.start
        Wf = W[..., f] if rotations else W[..., :n]
        _chain(plan, _local_matrices(motion, f, plan), _local_translations(motion, f, plan),
               Wf, P[..., :n])  # fmt: skip
        positions[f] = P[:, plan.slot, :n].transpose(2, 1, 0)
        if n_es:
            e = P[:, es_par, :n] + (Wf[:, :, es_par] * es_off).sum(axis=1)  # (3, E, n)
            es[f] = e.transpose(2, 1, 0)
    world = W[:, :, plan.slot].transpose(3, 2, 0, 1) if rotations else None
    return Pose(positions, world, es)


def rest_pose_positions(skeleton: Skeleton) -> tuple[np.ndarray, np.ndarray]:
    """World positions of joints and End Sites with every rotation at identity.

    Returns
    -------
    joints : ndarray, shape (n_joints, 3)
    end_sites : ndarray, shape (n_end_sites, 3)
    """
    p = np.zeros((skeleton.n_joints, 3))
    for j, par in enumerate(skeleton.parents):
        p[j] = skeleton.offsets[j] if par < 0 else p[par] + skeleton.offsets[j]
    es = p[skeleton.end_site_parents] + skeleton.end_site_offsets
    return p, es


def up_axis(points: np.ndarray) -> int:
    """The up axis of a rest pose: Y (BVH), unless the body barely extends along Y.

    Parameters
    ----------
    points : array-like, shape (n, 3)

    Returns
    -------
    int
        1 (Y) when the Y extent is at least half the largest extent, otherwise
        the axis of the largest extent (a Z-up file, for example).
    """
    ext = np.ptp(np.asarray(points, dtype=float).reshape(-1, 3), axis=0)
    return 1 if ext[1] >= 0.5 * ext.max() else int(np.argmax(ext))


def standing_height(skeleton: Skeleton, axis: int | None = None) -> float:
    """Extent of the rest pose along the up axis, End Sites included, in metres.

    Parameters
    ----------
    skeleton : Skeleton
    axis : int, optional
        The up axis, 0, 1 or 2; by default found with `up_axis`.
    """
    joints, es = rest_pose_positions(skeleton)
    pts = np.concatenate([joints, es])
    ax = up_axis(pts) if axis is None else axis
    return float(np.ptp(pts[:, ax]))
