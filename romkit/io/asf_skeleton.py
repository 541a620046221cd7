"""The ASF skeleton model (`ASFBone`, `ASFSkeleton`) and its romkit `Skeleton`.

See `romkit.io.asf` for the kinematics and the two joint-frame conventions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from romkit.io.hierarchy import Skeleton
from romkit.io.kinematics import rest_pose_positions
from romkit.io.rotations import quat_from_euler, quat_multiply

__all__ = ["ASFBone", "ASFSkeleton"]

ROT_DOFS = ("rx", "ry", "rz")
TRANS_DOFS = ("tx", "ty", "tz")
ALL_DOFS = (*ROT_DOFS, *TRANS_DOFS, "l")
_FULL_ROT = ("Zrotation", "Yrotation", "Xrotation")
_IDENTITY_TOL = 1e-9  # rad: a constant rotation this small counts as the identity


@dataclass(frozen=True, eq=False)
class ASFBone:
    """One ``begin ... end`` block of an ASF ``:bonedata`` section.

    Attributes
    ----------
    name : str
    id : int or None
    direction : ndarray, shape (3,)
        Direction of the bone in the world frame at rest, as written.
    length : float
        Length in file units.
    axis : ndarray, shape (3,)
        Axis-frame angles in degrees, in the order of `axis_order`.
    axis_order : str
        Order of the fixed-axis rotations, e.g. ``"XYZ"``.
    dof : tuple of str
        Degrees of freedom in AMC column order, from ``rx ry rz tx ty tz l``.
    limits : ndarray, shape (n_dof, 2)
        ``(min, max)`` per dof (degrees for rotations, file units otherwise);
        ``-inf, inf`` where the file gives none.
    line : int
        Line of the block's ``begin``.
    """

    name: str
    id: int | None
    direction: np.ndarray
    length: float
    axis: np.ndarray
    axis_order: str
    dof: tuple[str, ...]
    limits: np.ndarray
    line: int


@dataclass(frozen=True, eq=False)
class ASFSkeleton:
    """The contents of an ASF file.

    Attributes
    ----------
    path : str
    name : str or None
        The ``:name`` value.
    length_unit : float
        The ``:units length`` multiplier as written (CMU: 0.45), 1.0 if absent.
    mass_unit : float
        The ``:units mass`` value, 1.0 if absent.
    angle_unit : str
        ``"deg"`` or ``"rad"``: the unit of ASF angles (stored here in degrees).
    root_order : tuple of str
        AMC columns of the root, e.g. ``("tx", "ty", "tz", "rx", "ry", "rz")``.
    root_axis : str
        Order of the root's orientation angles, e.g. ``"XYZ"``.
    root_position : ndarray, shape (3,)
        File units.
    root_orientation : ndarray, shape (3,)
        Degrees, in the order of `root_axis`.
    bones : tuple of ASFBone
        Bones in topological order (depth first, children in hierarchy order).
    parents : tuple of str
        Parent of each bone in `bones` (``"root"`` or a bone name).
    """

    path: str
    name: str | None
    length_unit: float
    mass_unit: float
    angle_unit: str
    root_order: tuple[str, ...]
    root_axis: str
    root_position: np.ndarray
    root_orientation: np.ndarray
    bones: tuple[ASFBone, ...]
    parents: tuple[str, ...]
    _index: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        self._index.update({b.name: i for i, b in enumerate(self.bones)})

    def bone(self, name: str) -> ASFBone:
        """The bone called `name`."""
        try:
            return self.bones[self._index[name]]
        except KeyError:
            raise KeyError(f"No bone named {name!r} in {self.path}") from None

    def __repr__(self) -> str:
        return f"ASFSkeleton({len(self.bones)} bones, path={self.path!r})"

    # ------------------------------------------------------------- skeleton
    def _axis_quats(self) -> np.ndarray:
        """C of root (index 0) and of every bone (index 1 + k), shape (1 + n, 4)."""
        q = [fixed_axis_quat(self.root_orientation, self.root_axis)]
        q += [fixed_axis_quat(b.axis, b.axis_order) for b in self.bones]
        return np.array(q)

    def _joint_names(self) -> list[str]:
        """Joint names: ``root``, then the bones."""
        return ["root"] + [b.name for b in self.bones]

    def _joint_dofs(self) -> list[tuple[str, ...]]:
        """AMC columns of each joint: the root's ``order``, then each bone's ``dof``."""
        return [self.root_order] + [b.dof for b in self.bones]

    def joint_parents(self) -> np.ndarray:
        """Parent joint index of each joint (joint 0 is ``root``), shape (1 + n_bones,)."""
        idx = {"root": 0} | {b.name: k + 1 for k, b in enumerate(self.bones)}
        return np.array([-1] + [idx[p] for p in self.parents], dtype=np.intp)

    def to_skeleton(self, scale: float = 1.0, frames: str = "world") -> Skeleton:
        """The romkit `Skeleton` of this ASF (see the notes of `romkit.io.asf`).

        Parameters
        ----------
        scale : float
            Metres per file unit.
        frames : {"world", "axis"}
            Joint-frame convention.
        """
        return build_skeleton(self, scale, frames)[0]


# ---------------------------------------------------------------- rotations
def fixed_axis_quat(angles_deg: np.ndarray, order: str) -> np.ndarray:
    """Quaternion(s) of fixed-axis rotations applied in `order` (angles in degrees).

    Fixed-axis ``XYZ`` is ``Rz @ Ry @ Rx``, the intrinsic ``ZYX`` of the reversed angles.
    """
    a = np.asarray(angles_deg, dtype=float)
    return quat_from_euler(a[..., ::-1], order[::-1].upper(), degrees=True)


def _quat_inv(q: np.ndarray) -> np.ndarray:
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vector(s) `v` by unit quaternion(s) `q`."""
    u, w = q[..., :3], q[..., 3:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _is_identity(q: np.ndarray) -> bool:
    return 2.0 * math.asin(min(1.0, float(np.linalg.norm(q[:3])))) < _IDENTITY_TOL


# ----------------------------------------------------------------- skeleton
def build_skeleton(
    asf: ASFSkeleton, scale: float, frames: str
) -> tuple[Skeleton, np.ndarray, np.ndarray]:
    """Skeleton plus the constant left and right quaternion factors of each joint.

    The local rotation of joint j is ``pre[j] * M_j * post[j]``.
    """
    if frames not in ("axis", "world"):
        raise ValueError(f"Expected `frames` to be 'axis' or 'world', got {frames!r}")
    parents = asf.joint_parents()
    cq = asf._axis_quats()
    pre, post = _constant_factors(cq, parents, frames)
    offsets, es_par, es_off = _offsets(asf, cq, parents, scale, frames)
    channels = _channels(asf._joint_dofs(), pre, post, frames)
    sk = Skeleton(tuple(asf._joint_names()), parents, offsets, tuple(channels), es_par, es_off)
    return sk, pre, post


def _constant_factors(
    cq: np.ndarray, parents: np.ndarray, frames: str
) -> tuple[np.ndarray, np.ndarray]:
    """`pre` and `post` of each joint from the axis quaternions `cq`."""
    n = parents.size
    pre = np.empty((n, 4))
    post = np.empty((n, 4))
    for j in range(n):
        p = parents[j]
        if frames == "axis":
            pre[j] = cq[j] if p < 0 else quat_multiply(_quat_inv(cq[p]), cq[j])
            post[j] = np.array([0.0, 0.0, 0.0, 1.0])
        else:
            pre[j] = cq[j]
            post[j] = _quat_inv(cq[j])
    return pre, post


def _offsets(
    asf: ASFSkeleton, cq: np.ndarray, parents: np.ndarray, scale: float, frames: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rest offsets of the joints, and parents and offsets of the End Sites (metres)."""
    n = parents.size
    offsets = np.zeros((n, 3))
    offsets[0] = asf.root_position * scale
    tips = np.zeros((n, 3))  # d * l of each joint's bone, world frame, file units
    for k, b in enumerate(asf.bones):
        tips[k + 1] = b.direction * b.length
    for j in range(1, n):
        p = parents[j]
        if frames == "axis":
            offsets[j] = _rotate(_quat_inv(cq[p]), tips[p]) * scale
        else:
            offsets[j] = tips[p] * scale
    has_child = np.zeros(n, dtype=bool)
    has_child[parents[parents >= 0]] = True
    es_par = np.flatnonzero(~has_child)
    es_par = es_par[es_par > 0]
    if frames == "axis":
        es_off = np.array([_rotate(_quat_inv(cq[j]), tips[j]) for j in es_par]).reshape(-1, 3)
    else:
        es_off = tips[es_par]
    return offsets, es_par, es_off * scale


def _channels(
    dofs: list[tuple[str, ...]], pre: np.ndarray, post: np.ndarray, frames: str
) -> list[tuple[str, ...]]:
    """BVH channels of each joint (see the module notes of `romkit.io.asf`)."""
    channels = []
    for j, dof in enumerate(dofs):
        rot = [d for d in dof if d in ROT_DOFS]
        # The local rotation pre @ M @ post is M itself, and so spelled by the
        # dof axes, when the constant factors are the identity; a world-frame
        # joint without dofs (pre @ post = identity) has no rotation at all.
        if not rot and frames == "world":
            rch: tuple[str, ...] = ()
        elif _is_identity(pre[j]) and _is_identity(post[j]):
            rch = tuple(f"{d[1].upper()}rotation" for d in reversed(rot))
        else:
            rch = _FULL_ROT
        pch = tuple(f"{d[1].upper()}position" for d in dof if d in TRANS_DOFS)
        channels.append(pch + rch)
    return channels


def rest_extent(asf: ASFSkeleton) -> float:
    """Largest extent of the rest pose (bone starts and tips), file units."""
    sk = build_skeleton(asf, 1.0, "world")[0]
    joints, es = rest_pose_positions(sk)
    pts = np.concatenate([joints, es])
    return float(np.ptp(pts, axis=0).max()) if len(pts) > 1 else 0.0
