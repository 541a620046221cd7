"""`ArmModel`: segment lengths, masses, shoulder and thorax placement, forward kinematics.

World frame: BVH convention, ``Y`` up; a character facing ``+Z`` has its left along
``+X``. The model's ``thorax`` rotation has the thorax axes as columns (subject's left,
up, forward) in world coordinates; its default, the identity, is that upright
character, whose right arm's lateral direction is world ``-X``.

Extension point: `ArmModel` is a plain frozen dataclass. A skeleton-based constructor
only has to supply ``shoulder``, ``thorax`` (e.g. via `thorax_from_directions`) and
``lengths`` (and may keep de Leva masses via `dataclasses.replace` on the result of
`ArmModel.from_anthropometry`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from romkit.arm.angles import (
    segment_rotations_from_arm_angles,
    side_sign,
    thorax_from_directions,
)
from romkit.arm.anthropometry import segment_parameters

if TYPE_CHECKING:
    from romkit.arm.rig import ArmRig
    from romkit.io.hierarchy import Skeleton
    from romkit.io.motion import Motion

__all__ = [
    "ArmFK",
    "ArmModel",
    "arm_model_from_motion",
    "segment_directions_from_arm_angles",
    "thorax_from_directions",
]

STANDARD_GRAVITY = 9.80665


def segment_directions_from_arm_angles(v: np.ndarray) -> tuple[np.ndarray, ...]:
    """Distal unit directions of upper arm, forearm and hand in the side frame.

    Component-wise closed form of ``R_seg @ (0, -1, 0)`` (the fast path of the costs).

    Parameters
    ----------
    v : ndarray, shape (..., 7)

    Returns
    -------
    tuple of 9 ndarray, shape (...)
        ``(a1x, a1y, a1z, a2x, a2y, a2z, a3x, a3y, a3z)``.
    """
    s0, c0 = np.sin(v[..., 0]), np.cos(v[..., 0])
    s1, c1 = np.sin(v[..., 1]), np.cos(v[..., 1])
    s2, c2 = np.sin(v[..., 2]), np.cos(v[..., 2])
    s3, c3 = np.sin(v[..., 3]), np.cos(v[..., 3])
    s4, c4 = np.sin(v[..., 4]), np.cos(v[..., 4])
    s5, c5 = np.sin(v[..., 5]), np.cos(v[..., 5])
    s6, c6 = np.sin(v[..., 6]), np.cos(v[..., 6])
    s1c2, s1s2 = s1 * c2, s1 * s2
    r00, r10, r20 = c1 * c2, c0 * s1c2 + s0 * s2, c0 * s2 - s0 * s1c2
    a1x, a1y, a1z = s1, -c0 * c1, s0 * c1
    r02, r12, r22 = -c1 * s2, s0 * c2 - c0 * s1s2, s0 * s1s2 + c0 * c2
    a2x, a2y, a2z = c3 * a1x + s3 * r02, c3 * a1y + s3 * r12, c3 * a1z + s3 * r22
    hx, hy, hz = -s5, -c5 * c6, c5 * s6
    p, q, r = c4 * hx - s4 * hz, hy, s4 * hx + c4 * hz
    q, r = c3 * q + s3 * r, c3 * r - s3 * q
    a3x = p * r00 - q * a1x + r * r02
    a3y = p * r10 - q * a1y + r * r12
    a3z = p * r20 - q * a1z + r * r22
    return a1x, a1y, a1z, a2x, a2y, a2z, a3x, a3y, a3z


@dataclass(frozen=True)
class ArmFK:
    """World positions and hand rotation of an arm posture.

    Attributes
    ----------
    shoulder, elbow, wrist, hand_end : ndarray, shape (..., 3)
        Joint centres and the hand's end point (MET3 for de Leva lengths), metres.
    hand_rotation : ndarray, shape (..., 3, 3)
        Hand segment frame in world coordinates (identity relative to the thorax at
        ``v = 0``).
    """

    shoulder: np.ndarray
    elbow: np.ndarray
    wrist: np.ndarray
    hand_end: np.ndarray
    hand_rotation: np.ndarray


@dataclass(frozen=True)
class ArmModel:
    """One arm: placement, segment lengths and inertial parameters.

    Parameters
    ----------
    side : {"left", "right"}
    shoulder : array-like, shape (3,)
        Shoulder joint centre in world coordinates, metres.
    thorax : array-like, shape (3, 3)
        Thorax frame in world coordinates: a proper rotation whose columns are the
        subject's left, up and forward.
    lengths : array-like, shape (3,)
        Upper arm (shoulder-elbow), forearm (elbow-wrist), hand (wrist-hand end), metres.
    masses : array-like, shape (3,)
        Segment masses, kg.
    com_fractions : array-like, shape (3,)
        Centre of mass of each segment from its proximal joint, fraction of its length.
    up : array-like, shape (3,)
        World up (opposite to gravity); default ``(0, 1, 0)``.
    gravity : float
        m/s^2.
    """

    side: str
    shoulder: np.ndarray
    thorax: np.ndarray
    lengths: np.ndarray
    masses: np.ndarray
    com_fractions: np.ndarray
    up: np.ndarray = (0.0, 1.0, 0.0)  # type: ignore[assignment]
    gravity: float = STANDARD_GRAVITY

    def __post_init__(self) -> None:
        side_sign(self.side)
        arrays = {
            "shoulder": (self.shoulder, (3,)),
            "thorax": (self.thorax, (3, 3)),
            "lengths": (self.lengths, (3,)),
            "masses": (self.masses, (3,)),
            "com_fractions": (self.com_fractions, (3,)),
            "up": (self.up, (3,)),
        }
        for name, (value, shape) in arrays.items():
            a = np.array(value, dtype=float)
            if a.shape != shape:
                raise ValueError(f"Expected `{name}` to have shape {shape}, got {a.shape}")
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        t = self.thorax
        if not (np.allclose(t.T @ t, np.eye(3), atol=1e-9) and np.linalg.det(t) > 0):
            raise ValueError("Expected `thorax` to be a proper rotation matrix")
        if np.any(self.lengths <= 0):
            raise ValueError(f"Expected positive `lengths`, got {self.lengths}")
        up = self.up / np.linalg.norm(self.up)
        up.setflags(write=False)
        object.__setattr__(self, "up", up)

    @classmethod
    def from_anthropometry(
        cls,
        stature: float,
        mass: float,
        sex: str,
        side: str = "right",
        shoulder: np.ndarray | None = None,
        thorax: np.ndarray | None = None,
    ) -> ArmModel:
        """An arm with de Leva (1996) segment parameters.

        Parameters
        ----------
        stature : float
            Metres.
        mass : float
            kg.
        sex : {"male", "female"}
        side : {"left", "right"}
        shoulder : array-like, shape (3,), optional
            World position of the shoulder joint centre; the origin by default.
        thorax : array-like, shape (3, 3), optional
            Thorax frame; identity by default (upright, facing +Z).
        """
        lengths, masses, com = segment_parameters(stature, mass, sex)
        return cls(
            side=side,
            shoulder=np.zeros(3) if shoulder is None else shoulder,
            thorax=np.eye(3) if thorax is None else thorax,
            lengths=lengths,
            masses=masses,
            com_fractions=com,
        )

    @classmethod
    def from_skeleton(
        cls,
        motion,
        side: str = "right",
        frame: int = 0,
        *,
        mass: float = 70.0,
        sex: str = "male",
        rig=None,
    ) -> ArmModel:
        """An arm with a skeleton's segment lengths, placed as in one frame of a take.

        Parameters
        ----------
        motion : Motion or Skeleton
            A take (shoulder position and thorax frame of `frame`) or a skeleton
            (its rest pose).
        side : {"left", "right"}
        frame : int
        mass : float
            Body mass, kg, for de Leva's segment masses.
        sex : {"male", "female"}
        rig : ArmRig, RigMapping or path, optional
            The arm's rig or a rig mapping file (docs/rigs.md).

        See Also
        --------
        arm_model_from_motion
        """
        return arm_model_from_motion(motion, side, frame, mass=mass, sex=sex, rig=rig)

    # ----------------------------------------------------------------- frames
    @property
    def side_frame(self) -> np.ndarray:
        """Mirrored side frame in world coordinates, shape (3, 3).

        Columns: lateral (towards this arm's side), up, forward. Its determinant is
        -1 for the right arm.
        """
        return self.thorax * np.array([side_sign(self.side), 1.0, 1.0])

    @property
    def reach(self) -> float:
        """Largest shoulder-wrist distance, ``lengths[0] + lengths[1]``."""
        return float(self.lengths[0] + self.lengths[1])

    def points_to_side(self, x: np.ndarray) -> np.ndarray:
        """World points (..., 3) to side-frame coordinates relative to the shoulder."""
        return (np.asarray(x, dtype=float) - self.shoulder) @ self.side_frame

    def points_from_side(self, c: np.ndarray) -> np.ndarray:
        """Side-frame coordinates (..., 3) relative to the shoulder to world points."""
        return np.asarray(c, dtype=float) @ self.side_frame.T + self.shoulder

    def rotations_to_side(self, R: np.ndarray) -> np.ndarray:
        """World segment rotations (..., 3, 3) to side-frame segment rotations."""
        s = np.array([side_sign(self.side), 1.0, 1.0])
        return (self.side_frame.T @ np.asarray(R, dtype=float)) * s

    def rotations_from_side(self, R: np.ndarray) -> np.ndarray:
        """Side-frame segment rotations (..., 3, 3) to world rotations."""
        s = np.array([side_sign(self.side), 1.0, 1.0])
        return self.side_frame @ (np.asarray(R, dtype=float) * s)

    def up_in_side(self) -> np.ndarray:
        """World up in side-frame coordinates, shape (3,)."""
        return self.side_frame.T @ self.up

    # ---------------------------------------------------------------- kinematics
    def forward(self, v: np.ndarray) -> ArmFK:
        """Forward kinematics, batched over any leading shape.

        Parameters
        ----------
        v : array-like, shape (..., 7)
            Anatomical angles, radians.

        Returns
        -------
        ArmFK
            Positions (..., 3) and hand rotation (..., 3, 3) in world coordinates.
        """
        r_up, r_fo, r_ha = segment_rotations_from_arm_angles(v, self.side)
        l1, l2, l3 = self.lengths
        t = self.thorax
        # thorax-frame rotations; distal axis is -Y of each segment frame
        e = self.shoulder - l1 * (r_up[..., :, 1] @ t.T)
        w = e - l2 * (r_fo[..., :, 1] @ t.T)
        h = w - l3 * (r_ha[..., :, 1] @ t.T)
        sh = np.broadcast_to(self.shoulder, e.shape).copy()
        return ArmFK(sh, e, w, h, t @ r_ha)


def arm_model_from_motion(
    motion: Motion | Skeleton,
    side: str,
    frame: int = 0,
    *,
    mass: float = 70.0,
    sex: str = "male",
    rig: ArmRig | None = None,
) -> ArmModel:
    """An `ArmModel` with the skeleton's segment lengths, placed as in one frame.

    Parameters
    ----------
    motion : Motion or Skeleton
        A take (the shoulder and thorax of `frame`) or a skeleton (its rest pose).
    side : {"left", "right"}
    frame : int
    mass : float
        Body mass in kg for de Leva's segment masses (70 kg by default).
    sex : {"male", "female"}
        For de Leva's mass fractions and centres of mass.
    rig : ArmRig, optional

    Notes
    -----
    A skeleton without a hand segment (no joint or End Site beyond the wrist)
    gets de Leva's hand length for its height.
    """
    # the rig and the take's trajectory: imported here, they are only needed for this
    from romkit.arm.rig import arm_rig_from_skeleton
    from romkit.arm.take import arm_trajectory_from_motion, resolve_arm_rig
    from romkit.io.kinematics import rest_pose_positions, standing_height
    from romkit.io.motion import Motion

    sk = motion.skeleton if isinstance(motion, Motion) else motion
    if isinstance(motion, Motion):
        rig = resolve_arm_rig(motion, side, rig)
    elif rig is None:
        rig = arm_rig_from_skeleton(sk, side)
    if isinstance(motion, Motion):
        traj = arm_trajectory_from_motion(motion[frame], side, rig=rig)
        shoulder, thorax = traj.shoulder[0], traj.thorax[0]
    else:
        shoulder = rest_pose_positions(sk)[0][rig.chain.shoulder]
        thorax = rig.thorax_local
    stature = rig.calibration.height() if rig.calibration is not None else standing_height(sk)
    lengths_dl, masses, com = segment_parameters(stature, mass, sex)
    lengths = rig.lengths.copy()
    if lengths[2] <= 0:
        lengths[2] = lengths_dl[2]
    return ArmModel(side, shoulder, thorax, lengths, masses, com)
