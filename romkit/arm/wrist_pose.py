"""Wrist poses: the target of the arm's IK (hand rotation and wrist position, world)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["WristPose"]


@dataclass(frozen=True)
class WristPose:
    """Target hand rotation and wrist position in world coordinates.

    Parameters
    ----------
    rotation : array-like, shape (..., 3, 3)
        Hand segment frame (as `ArmModel.forward` returns it).
    position : array-like, shape (..., 3)
        Wrist joint centre, metres. Leading shapes must broadcast with `rotation`'s.
    """

    rotation: np.ndarray
    position: np.ndarray

    def __post_init__(self) -> None:
        r = np.asarray(self.rotation, dtype=float)
        p = np.asarray(self.position, dtype=float)
        if r.shape[-2:] != (3, 3):
            raise ValueError(f"Expected `rotation` to have shape (..., 3, 3), got {r.shape}")
        if p.shape[-1:] != (3,):
            raise ValueError(f"Expected `position` to have shape (..., 3), got {p.shape}")
        np.broadcast_shapes(r.shape[:-2], p.shape[:-1])
        object.__setattr__(self, "rotation", r)
        object.__setattr__(self, "position", p)

    @property
    def shape(self) -> tuple[int, ...]:
        """Broadcast leading shape of the poses."""
        return np.broadcast_shapes(self.rotation.shape[:-2], self.position.shape[:-1])

    @classmethod
    def from_matrix(cls, T: np.ndarray) -> WristPose:
        """Poses from homogeneous transforms.

        Parameters
        ----------
        T : array-like, shape (..., 4, 4)
            The rotation block is the hand frame, the translation column the wrist
            position (metres).

        Returns
        -------
        WristPose
        """
        T = np.asarray(T, dtype=float)
        if T.shape[-2:] != (4, 4):
            raise ValueError(f"Expected `T` to have shape (..., 4, 4), got {T.shape}")
        return cls(T[..., :3, :3], T[..., :3, 3])

    def as_matrix(self) -> np.ndarray:
        """The poses as homogeneous transforms.

        Returns
        -------
        ndarray, shape (..., 4, 4)
        """
        sh = self.shape
        T = np.zeros(sh + (4, 4))
        T[..., :3, :3] = self.rotation
        T[..., :3, 3] = self.position
        T[..., 3, 3] = 1.0
        return T

    def reshape(self, *shape: int) -> WristPose:
        """The same poses with a new leading shape.

        Parameters
        ----------
        *shape : int
            The new leading shape (as `numpy.reshape` takes it; one ``-1`` allowed).

        Returns
        -------
        WristPose
        """
        sh = self.shape
        r = np.broadcast_to(self.rotation, sh + (3, 3)).reshape(*shape, 3, 3)
        p = np.broadcast_to(self.position, sh + (3,)).reshape(*shape, 3)
        return WristPose(r, p)
