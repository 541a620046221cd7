"""Re-express a take on a different rig that moves every joint the same way (a test utility).

`rerig` builds, from a take, a second skeleton and take whose joints sit at exactly the
same world positions in every frame, each joint's world frame turned by a constant
rotation ``C_j`` (its rest rotation), and writes it as BVH in another unit and rotation
order, read back with romkit. Options:

- ``rest_rotations``: a random ``C_j`` per joint, so the rest pose (every rotation zero)
  is a random tangle and the rotations carry the pose;
- ``bone_aligned`` (overrides ``rest_rotations``): ``C_j`` takes +Y onto the joint's main
  bone (its longest child offset), then a random spin about it: every main OFFSET points
  along +Y, as in the Character Creator rig of ``iclone/001_01.bvh``;
- ``roll``: a roll joint inserted in each arm's chain halfway between the forearm and
  the hand joint, carrying half of the hand's twist about the forearm bone (as
  ``LeftForeArmRoll`` in MotionBuilder/HumanIK rigs);
- ``leaf_twist``: a leaf twist joint beside it, a child of the forearm joint with an
  End Site, carrying a third of that twist (as ``CC_Base_L_ForearmTwist01``);
- ``rename``: every joint renamed ``bone000``, ``bone001``, ... (no side or role hints);
- ``unit`` and ``order``: the file's length unit and rotation order (``"random"``: one
  of the six orders per joint).

The new world frames are ``W'_j = W_j C_j``; the local rotations and translations
follow as ``W'_p^T W'_j`` and ``W'_p^T (P_j - P_p)``. A joint whose local translation
is not constant over the take (BVH position channels) keeps position channels.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from romkit.io import read_bvh, write_bvh
from romkit.io.hierarchy import Skeleton
from romkit.io.kinematics import forward_kinematics
from romkit.io.motion import Motion
from romkit.skeleton.arms import find_arm

__all__ = ["Rerigged", "rerig", "with_rest_frame"]

ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")
_POS = ("Xposition", "Yposition", "Zposition")


@dataclass(frozen=True)
class Rerigged:
    """A re-rigged take as romkit reads it back.

    Attributes
    ----------
    motion : Motion
        The take read from `path`.
    names : dict
        Original joint name -> new joint name.
    rest : ndarray, shape (n_joints, 3, 3)
        ``C_j`` of every original joint: ``W'_j = W_j C_j``.
    path : Path
    """

    motion: Motion
    names: dict[str, str]
    rest: np.ndarray
    path: Path


def with_rest_frame(motion: Motion) -> Motion:
    """The take with its rest pose prepended as frame 0.

    Every rotation is the identity and every translated joint (position channels) at
    its skeleton offset, so frame 0 is `romkit.io.kinematics.rest_pose_positions`.
    """
    rest = _rest_frame(motion)
    return motion.replace(
        quaternions=np.concatenate([rest.quaternions, motion.quaternions]),
        translations=np.concatenate([rest.translations, motion.translations]),
    )


def _rest_frame(motion: Motion) -> Motion:
    q = np.tile([0.0, 0.0, 0.0, 1.0], (1, motion.n_joints, 1))
    t = motion.skeleton.offsets[motion.translated_joints][None]
    return motion.replace(quaternions=q, translations=t)


def _swing_from_y(d: np.ndarray) -> np.ndarray:
    """Smallest rotation taking +Y onto unit vector `d`."""
    y = np.array([0.0, 1.0, 0.0])
    axis = np.cross(y, d)
    s = np.linalg.norm(axis)
    if s < 1e-12:
        return np.eye(3) if d[1] > 0 else np.diag([1.0, -1.0, -1.0])
    return Rotation.from_rotvec(axis / s * np.arctan2(s, d @ y)).as_matrix()


def _twist_about(L: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Twist angle of rotations `L` (F, 3, 3) about unit `axis` (swing-twist split)."""
    q = Rotation.from_matrix(L).as_quat()
    return 2.0 * np.arctan2(q[:, :3] @ axis, q[:, 3])


def rerig(
    motion: Motion,
    path: str | Path,
    *,
    rest_rotations: bool = False,
    bone_aligned: bool = False,
    roll: bool = False,
    leaf_twist: bool = False,
    rename: bool = False,
    unit: str = "cm",
    order: str | None = None,
    seed: int = 0,
    wrists: tuple[str, str] | None = None,
) -> Rerigged:
    """Re-express `motion` on another rig, write it to `path` (BVH) and read it back.

    Parameters
    ----------
    motion : Motion
    path : str or Path
        The BVH file to write.
    rest_rotations, bone_aligned, roll, leaf_twist, rename : bool
        See the module docstring.
    unit : str
        Length unit of the file, e.g. ``"inch"``.
    order : str, optional
        Rotation order of every joint (``"ZXY"``...), ``"random"`` per joint, or None to
        keep each joint's own (``"ZXY"`` for joints without rotation channels).
    seed : int
        Seed of the random rest rotations and orders.
    wrists : (str, str), optional
        The left and right hand joints the twist joints go before or beside; found with
        `romkit.skeleton.arms.find_arm` by default.

    Returns
    -------
    Rerigged
    """
    rng = np.random.default_rng(seed)
    sk = motion.skeleton
    n = sk.n_joints
    nf = motion.n_frames
    rest = _rest_frame(motion)
    both = motion.replace(
        quaternions=np.concatenate([motion.quaternions, rest.quaternions]),
        translations=np.concatenate([motion.translations, rest.translations]),
    )
    pose = forward_kinematics(both, end_sites=True)  # frame nf: the rest pose
    W, P, E = pose.rotations, pose.positions, pose.end_sites
    local_t = sk.offsets  # each joint's rest offset from its parent
    C = np.tile(np.eye(3), (n, 1, 1))
    if rest_rotations:
        C = Rotation.random(n, random_state=rng.integers(2**32)).as_matrix()
    if bone_aligned:
        for j in range(n):
            offs = [local_t[c] for c in sk.children(j)]
            offs += list(sk.end_site_offsets[sk.end_site_parents == j])
            main = max(offs, key=np.linalg.norm, default=np.zeros(3))
            d = main / np.linalg.norm(main) if np.linalg.norm(main) > 1e-9 else np.eye(3)[1]
            spin = Rotation.from_rotvec([0.0, rng.uniform(-np.pi, np.pi), 0.0]).as_matrix()
            C[j] = _swing_from_y(d) @ spin
    # Twist joints: (parent joint q, hand joint h, share of h's twist about the forearm)
    extra = {"roll": [], "leaf": []}
    if roll or leaf_twist:
        for i, side in enumerate(("left", "right")):
            h = find_arm(sk, side).wrist if wrists is None else sk.index(wrists[i])
            q = int(sk.parents[h])
            axis = local_t[h] / np.linalg.norm(local_t[h])
            tau = _twist_about(np.swapaxes(W[:, q], -1, -2) @ W[:, h], axis)
            if roll:
                extra["roll"].append((q, h, axis, tau / 2))
            if leaf_twist:
                extra["leaf"].append((q, h, axis, tau / 3))
    # New joints: (name, parent new index, world rotations, world positions, end sites)
    joints: list[tuple[str, int, np.ndarray, np.ndarray, list[np.ndarray]]] = []
    new_of = {}
    rolls = {h: (q, axis, ang) for q, h, axis, ang in extra["roll"]}
    for j in range(n):
        parent = new_of.get(int(sk.parents[j]), -1)
        if j in rolls:
            q, axis, ang = rolls[j]
            spin = Rotation.from_rotvec(ang[:, None] * axis).as_matrix()
            joints.append(
                (sk.names[q] + "Roll", new_of[q], W[:, q] @ spin, (P[:, q] + P[:, j]) / 2, [])
            )
            parent = len(joints) - 1
        new_of[j] = len(joints)
        ends = [E[:, k] for k in np.flatnonzero(sk.end_site_parents == j)]
        joints.append((sk.names[j], parent, W[:, j] @ C[j], P[:, j], ends))
    for q, h, axis, ang in extra["leaf"]:
        spin = Rotation.from_rotvec(ang[:, None] * axis).as_matrix()
        tip = P[:, q] + 0.5 * (P[:, h] - P[:, q])
        joints.append((sk.names[q] + "Twist", new_of[q], W[:, q] @ spin, P[:, q], [tip]))
    # depth-first order, the order of a BVH file's hierarchy
    kids = [[k for k, jt in enumerate(joints) if jt[1] == i] for i in range(len(joints))]
    dfs, stack = [], [k for k, jt in enumerate(joints) if jt[1] < 0][::-1]
    while stack:
        k = stack.pop()
        dfs.append(k)
        stack.extend(kids[k][::-1])
    pos = {k: i for i, k in enumerate(dfs)}
    joints = [(jt[0], pos.get(jt[1], -1), *jt[2:]) for jt in (joints[k] for k in dfs)]
    new_of = {j: pos[k] for j, k in new_of.items()}
    names = [f"bone{k:03d}" for k in range(len(joints))] if rename else [j[0] for j in joints]
    parents = [j[1] for j in joints]
    translated_src = set(int(i) for i in motion.translated_joints)
    old_of = {v: k for k, v in new_of.items()}
    quats, offsets, channels, trans, tj = [], [], [], [], []
    es_parents, es_offsets = [], []
    for k, (_, p, Wk, Pk, ends) in enumerate(joints):
        Wp = Wk if p < 0 else None
        if p < 0:
            L, t = Wk, Pk
        else:
            Wp = joints[p][2]
            L = np.swapaxes(Wp, -1, -2) @ Wk
            t = np.einsum("fji,fj->fi", Wp, Pk - joints[p][3])
        quats.append(Rotation.from_matrix(L[:nf]).as_quat())
        moving = np.ptp(t[:nf], axis=0).max() > 1e-9 or old_of.get(k, -1) in translated_src
        moving = moving or p < 0
        if order == "random":
            rot_order = ORDERS[rng.integers(len(ORDERS))]
        elif order is not None:
            rot_order = order
        else:
            src = sk.channels[old_of[k]] if k in old_of else ()
            rot_order = "".join(c[0] for c in src if c.endswith("rotation")) or "ZXY"
            rot_order = rot_order if len(rot_order) == 3 else "ZXY"
        channels.append((_POS if moving else ()) + tuple(a + "rotation" for a in rot_order))
        offsets.append(t[nf])  # the rest pose's
        if moving:
            trans.append(t[:nf])
            tj.append(k)
        for e in ends:
            es_parents.append(k)
            es_offsets.append(np.einsum("ji,j->i", Wk[nf], e[nf] - Pk[nf]))
    new_sk = Skeleton(
        names,
        parents,
        np.array(offsets),
        channels,
        np.array(es_parents, dtype=np.intp),
        np.array(es_offsets).reshape(-1, 3),
    )
    new = Motion(
        new_sk,
        motion.frame_time,
        np.stack(quats, axis=1),
        np.stack(trans, axis=1) if trans else None,
        np.array(tj, dtype=np.intp),
    )
    path = Path(path)
    with warnings.catch_warnings():  # Euler angles at gimbal lock still give the rotation
        warnings.filterwarnings("ignore", "Gimbal lock", UserWarning)
        write_bvh(new, path, unit=unit, precision=9)
    back = read_bvh(path, unit=unit)
    mapping = {sk.names[j]: names[new_of[j]] for j in range(n)}
    return Rerigged(back, mapping, C, path)
