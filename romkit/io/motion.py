"""The `Motion`: a skeleton animated over frames."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from romkit.io.hierarchy import Skeleton
from romkit.io.rotations import quat_from_euler

if TYPE_CHECKING:
    from scipy.spatial.transform import Rotation

__all__ = ["EulerChannels", "Motion"]


class EulerChannels:
    """Rotations kept as Euler channel values, converted to quaternions on demand.

    Parameters
    ----------
    angles : ndarray, shape (n_frames, n_channels)
        Channel values in degrees (only the rotation columns are used).
    n_joints : int
    groups : list of (str, ndarray, ndarray)
        ``(order, joints, columns)``: the joints (shape (k,)) whose rotation
        channels have this intrinsic `order`, and their columns (shape (k, len(order))).

    Notes
    -----
    The BVH reader returns motions backed by this so that loading a take costs
    little more than parsing its numbers; ``Motion.quaternions`` converts all
    joints once, ``Motion.rotation(joint)`` converts only that joint.
    """

    def __init__(self, angles: np.ndarray, n_joints: int, groups: list) -> None:
        self.angles = angles
        self.n_joints = n_joints
        self.groups = groups

    @property
    def shape(self) -> tuple[int, int, int]:
        return (self.angles.shape[0], self.n_joints, 4)

    def __getitem__(self, frames) -> EulerChannels:
        return EulerChannels(self.angles[frames], self.n_joints, self.groups)

    def joint(self, j: int) -> np.ndarray:
        """Quaternions of one joint, shape (n_frames, 4)."""
        for order, joints, cols in self.groups:
            hit = np.flatnonzero(joints == j)
            if hit.size:
                return quat_from_euler(self.angles[:, cols[hit[0]]], order, degrees=True)
        q = np.zeros((self.angles.shape[0], 4))
        q[:, 3] = 1.0
        return q

    def to_array(self) -> np.ndarray:
        """Quaternions of all joints, shape (n_frames, n_joints, 4)."""
        q = np.zeros(self.shape)
        q[..., 3] = 1.0
        for order, joints, cols in self.groups:
            q[:, joints] = quat_from_euler(self.angles[:, cols], order, degrees=True)
        return q


class Motion:
    """Local joint rotations and translations of a skeleton over frames.

    Parameters
    ----------
    skeleton : Skeleton
        The joint tree; offsets in metres.
    frame_time : float
        Seconds per frame, kept at the precision of the source file.
    quaternions : array-like, shape (n_frames, n_joints, 4), or EulerChannels
        Local rotation of each joint relative to its parent, unit quaternions,
        scalar-last (``x, y, z, w``) as in `scipy.spatial.transform.Rotation`.
    translations : array-like, shape (n_frames, n_translated, 3), optional
        Local translations, in metres, of the joints listed in `translated_joints`.
        They replace those joints' rest offsets (BVH position channels).
    translated_joints : array-like of int, shape (n_translated,), optional
        Joint indices that `translations` belongs to, increasing.
    unit : str
        Length unit of the source file (``"m"``, ``"cm"``, ``"mm"``, ``"inch"``,
        ``"cmu"`` or ``"custom"``); the data here are always in metres.
    scale : float
        Metres per source unit, the factor applied when reading.
    source : str or None
        Path the motion was read from.
    warnings : tuple of str
        Warnings raised while reading, kept for reports.

    Notes
    -----
    A motion is not modified in place; `replace` and slicing return new motions.
    """

    def __init__(
        self,
        skeleton: Skeleton,
        frame_time: float,
        quaternions: np.ndarray | EulerChannels,
        translations: np.ndarray | None = None,
        translated_joints: np.ndarray | None = None,
        *,
        unit: str = "m",
        scale: float = 1.0,
        source: str | None = None,
        warnings: tuple[str, ...] = (),
    ) -> None:
        sk = skeleton
        q: np.ndarray | EulerChannels
        shape: tuple[int, ...]
        if isinstance(quaternions, EulerChannels):
            q = quaternions
            shape = q.shape
        else:
            q = np.asarray(quaternions, dtype=float)
            shape = q.shape
        if len(shape) != 3 or tuple(shape[1:]) != (sk.n_joints, 4):
            raise ValueError(
                f"Expected `quaternions` to have shape (n_frames, {sk.n_joints}, 4), "
                f"got {tuple(shape)}"
            )
        nf = shape[0]
        tj = np.zeros(0, np.intp) if translated_joints is None else translated_joints
        tj = np.asarray(tj, dtype=np.intp).reshape(-1)
        t = np.zeros((nf, tj.size, 3)) if translations is None else translations
        t = np.asarray(t, dtype=float)
        if t.shape != (nf, tj.size, 3):
            raise ValueError(
                f"Expected `translations` to have shape ({nf}, {tj.size}, 3), got {t.shape}"
            )
        if tj.size and (np.any(np.diff(tj) <= 0) or tj[0] < 0 or tj[-1] >= sk.n_joints):
            raise ValueError(
                f"Expected increasing joint indices in `translated_joints`, got {tj.tolist()}"
            )
        ft = float(frame_time)
        if not (np.isfinite(ft) and ft > 0):
            raise ValueError(f"Expected a positive finite `frame_time`, got {frame_time!r}")
        self.skeleton = sk
        self.frame_time = ft
        self._quat = q
        self.translations = t
        self.translated_joints = tj
        self.unit = unit
        self.scale = float(scale)
        self.source = source
        self.warnings = tuple(warnings)

    # -------------------------------------------------------------- properties
    @property
    def quaternions(self) -> np.ndarray:
        """Local rotations, shape (n_frames, n_joints, 4), scalar-last."""
        q = self._quat
        if isinstance(q, EulerChannels):
            q = self._quat = q.to_array()
        return q

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return self._quat.shape[0]

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return self.skeleton.n_joints

    @property
    def frame_rate(self) -> float:
        """Frames per second."""
        return 1.0 / self.frame_time

    @property
    def duration(self) -> float:
        """Seconds from the first to the last frame."""
        return max(self.n_frames - 1, 0) * self.frame_time

    @property
    def times(self) -> np.ndarray:
        """Time of each frame in seconds, shape (n_frames,)."""
        return np.arange(self.n_frames) * self.frame_time

    def joint_quaternions(self, joint: str | int) -> np.ndarray:
        """Local rotation of one joint over all frames, shape (n_frames, 4)."""
        j = self.skeleton.index(joint)
        if isinstance(self._quat, EulerChannels):
            return self._quat.joint(j)
        return self._quat[:, j]

    def rotation(self, joint: str | int) -> Rotation:
        """Local rotation of one joint over all frames, a `Rotation` of length n_frames."""
        from scipy.spatial.transform import Rotation  # only when asked: keeps io light

        return Rotation.from_quat(self.joint_quaternions(joint))

    def local_translations(self) -> np.ndarray:
        """Local translation of every joint, shape (n_frames, n_joints, 3).

        Rest offsets, replaced by the animated translation where a joint has
        position channels.
        """
        out = np.broadcast_to(self.skeleton.offsets, (self.n_frames, self.n_joints, 3)).copy()
        if self.translated_joints.size:
            out[:, self.translated_joints] = self.translations
        return out

    def translation(self, joint: str | int) -> np.ndarray:
        """Local translation of one joint over all frames, shape (n_frames, 3)."""
        j = self.skeleton.index(joint)
        k = int(np.searchsorted(self.translated_joints, j))
        if k < self.translated_joints.size and self.translated_joints[k] == j:
            return self.translations[:, k].copy()
        return np.broadcast_to(self.skeleton.offsets[j], (self.n_frames, 3)).copy()

    # ---------------------------------------------------------------- slicing
    def __len__(self) -> int:
        return self.n_frames

    def __getitem__(self, frames: int | slice | np.ndarray) -> Motion:
        """Frames of the motion as a new `Motion` (an int gives a one-frame motion)."""
        if isinstance(frames, (int, np.integer)):
            i = int(frames)
            if not -self.n_frames <= i < self.n_frames:
                raise IndexError(f"Expected a frame index below {self.n_frames}, got {i}")
            i %= self.n_frames
            frames = slice(i, i + 1)
        return self.replace(quaternions=self._quat[frames], translations=self.translations[frames])

    def replace(self, **changes) -> Motion:
        """A copy with some constructor arguments changed."""
        args: dict[str, Any] = dict(
            skeleton=self.skeleton,
            frame_time=self.frame_time,
            quaternions=self._quat,
            translations=self.translations,
            translated_joints=self.translated_joints,
            unit=self.unit,
            scale=self.scale,
            source=self.source,
            warnings=self.warnings,
        )
        unknown = set(changes) - set(args)
        if unknown:
            raise TypeError(f"Unknown Motion fields: {sorted(unknown)}")
        args.update(changes)
        return Motion(**args)

    def __repr__(self) -> str:
        src = f", source={self.source!r}" if self.source else ""
        return (
            f"Motion({self.n_frames} frames @ {self.frame_rate:.6g} fps, "
            f"{self.n_joints} joints, unit={self.unit!r}{src})"
        )
