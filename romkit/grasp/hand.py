"""A kinematic hand: five digits with Buchholz et al. (1992) proportions.

Hand frame
----------
The geometry is given in the hand segment frame of `romkit.arm` (the frame whose
rotation the arm's wrist pose gives), with the wrist joint centre at the origin, in
side-frame coordinates (`romkit.arm.angles`): at zero posture the hand's long axis
points distally along ``-y``, the palm faces ``-x`` and the thumb (radial side) is
``+z`` for a **left** hand. A right hand is the mirror image through ``x -> -x``
(``side="right"``: its palm faces ``+x``; the radial side is still ``+z``), exactly as
the arm's right side is mirrored, so the same angles give the same anatomical posture.

Joints (radians), 4 per digit, in `HAND_JOINT_NAMES` order
----------------------------------------------------------
* thumb: ``cmc_abduction`` (palmar abduction, positive away from the palm),
  ``cmc_flexion`` (across the palm towards the little finger; it also stands in for
  opposition), ``mcp_flexion``, ``ip_flexion``;
* fingers (index, middle, ring, little): ``mcp_abduction`` (positive spreads the
  finger away from the middle finger; the middle finger's is radial),
  ``mcp_flexion``, ``pip_flexion``, ``dip_flexion`` (`couple_dip` sets DIP = 2/3 PIP).

Each digit is a chain: a fixed base frame, the abduction about the base's local ``x``,
then the three flexions about the carried local ``-z`` (so positive flexion turns the
segment towards the palm side). The finger metacarpals are fixed (a flat palm); the
thumb's metacarpal moves with the CMC joint. Segments are capsules (axis from joint
centre to joint centre, or to the fingertip, and a radius) for contact checks; the
palm is the four finger metacarpal capsules. Fingers do not collide with each other.
See `romkit.grasp.hand_data` for the numbers and their sources.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from romkit.arm.angles import rotation_x, rotation_y, side_sign
from romkit.grasp import hand_data as hd
from romkit.grasp._checks import check_number, frozen_array

__all__ = ["HAND_JOINT_NAMES", "SEGMENT_NAMES", "HandModel", "HandPose", "HandSegments"]

HAND_JOINT_NAMES = hd.HAND_JOINT_NAMES
SEGMENT_NAMES = hd.SEGMENT_NAMES
N_JOINTS = len(HAND_JOINT_NAMES)
DIP_RATIO = 2.0 / 3.0


class HandPose(NamedTuple):
    """Forward kinematics of the hand, hand-frame coordinates, metres.

    Attributes
    ----------
    points : ndarray, shape (..., 5, 4, 3)
        Per digit (thumb, index, middle, ring, little): the chain's joint centres and
        its tip: thumb CMC, MCP, IP, tip; finger MCP, PIP, DIP, tip.
    rotations : ndarray, shape (..., 5, 3, 3, 3)
        The three moving segments' frames (columns; local ``-y`` along the segment).
    """

    points: np.ndarray
    rotations: np.ndarray


class HandSegments(NamedTuple):
    """Capsule-like segments for contact checks.

    Attributes
    ----------
    names : tuple of str, length 19
        `SEGMENT_NAMES`: the 15 moving digit segments, then the 4 finger metacarpals.
    start, end : ndarray, shape (..., 19, 3)
        Axis endpoints (proximal, distal).
    radius : ndarray, shape (19,)
        Metres.
    """

    names: tuple[str, ...]
    start: np.ndarray
    end: np.ndarray
    radius: np.ndarray


def _thumb_base() -> np.ndarray:
    rho = np.radians(hd.THUMB_RADIAL_DEG)
    tau = np.radians(hd.THUMB_PRONATION_DEG)
    d0 = np.array([0.0, -np.cos(rho), np.sin(rho)])  # metacarpal, distal-radial
    n0 = np.array([0.0, -np.sin(rho), -np.cos(rho)])  # flexion direction, in the palm plane
    n = np.cos(tau) * n0 + np.sin(tau) * np.array([-1.0, 0.0, 0.0])  # pronated: palmar too
    x, y = -n, -d0
    return np.stack([x, y, np.cross(x, y)], axis=-1)


def _left_geometry(L: float):
    """Base positions (5, 3), base rotations (5, 3, 3), lengths (5, 3), radii (19,),
    metacarpal starts and ends (4, 3), for a left hand of length `L`."""
    base_p = np.zeros((5, 3))
    base_R = np.zeros((5, 3, 3))
    lengths = np.zeros((5, 3))
    mc_start = np.zeros((4, 3))
    mc_end = np.zeros((4, 3))
    base_p[0] = np.asarray(hd.THUMB_CMC) * L
    base_R[0] = _thumb_base()
    lengths[0] = np.asarray(hd.BUCHHOLZ_1992["thumb"]) * L
    for i, d in enumerate(hd.DIGITS[1:]):
        ratios = hd.BUCHHOLZ_1992[d]
        lm = ratios[0]
        dz = hd.FINGER_MCP_Z[i] - hd.FINGER_CMC_Z[i]
        sigma = np.arcsin(dz / lm)
        cmc = np.array([0.0, -hd.CARPAL_FRACTION, hd.FINGER_CMC_Z[i]]) * L
        mcp = cmc + lm * L * np.array([0.0, -np.cos(sigma), np.sin(sigma)])
        mc_start[i], mc_end[i] = cmc, mcp
        base_p[i + 1] = mcp
        base_R[i + 1] = rotation_x(-sigma)
        lengths[i + 1] = np.asarray(ratios[1:]) * L
    radii = np.concatenate(
        [np.asarray(hd.SEGMENT_RADII[d]) for d in hd.DIGITS] + [np.full(4, hd.PALM_HALF_THICKNESS)]
    )
    return base_p, base_R, lengths, radii * L, mc_start, mc_end


@dataclass(frozen=True, eq=False)
class HandModel:
    """Kinematic hand of a given `length` (m, wrist crease to middle fingertip) and `side`.

    Build one from stature with `HandModel.from_stature` (``L = 0.108 H``).

    Attributes
    ----------
    length : float
        Hand length, metres (default 0.19, about a 1.76 m adult).
    side : {"left", "right"}
    """

    length: float = 0.19
    side: str = "left"
    _geo: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "length", check_number(self.length, "length"))
        side_sign(self.side)
        geo = tuple(frozen_array(a) for a in _left_geometry(self.length))
        object.__setattr__(self, "_geo", geo)

    @classmethod
    def from_stature(cls, stature: float, side: str = "left") -> HandModel:
        """Hand of length ``0.108 * stature`` (Drillis & Contini 1966)."""
        return cls(hd.HAND_LENGTH_PER_STATURE * check_number(stature, "stature"), side)

    # -- constants -------------------------------------------------------------------

    @property
    def mirror(self) -> np.ndarray:
        """``diag(+-1, 1, 1)``: left-hand geometry to this side's hand frame."""
        return np.array([side_sign(self.side), 1.0, 1.0])

    @property
    def joint_names(self) -> tuple[str, ...]:
        return HAND_JOINT_NAMES

    @property
    def segment_names(self) -> tuple[str, ...]:
        return SEGMENT_NAMES

    @property
    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper joint limits, radians, each shape (20,)."""
        return hd.limits_array()

    @property
    def segment_lengths(self) -> np.ndarray:
        """Moving segment lengths, metres, shape (5, 3) (thumb: metacarpal, proximal, distal)."""
        return self._geo[2].copy()

    @property
    def metacarpals(self) -> tuple[np.ndarray, np.ndarray]:
        """Finger CMC and MCP joint centres (index..little), hand frame, each shape (4, 3)."""
        return self._geo[4] * self.mirror, self._geo[5] * self.mirror

    @property
    def radii(self) -> np.ndarray:
        """Segment radii, metres, shape (19,), `SEGMENT_NAMES` order."""
        return self._geo[3].copy()

    @property
    def palm_normal(self) -> np.ndarray:
        """Unit normal out of the palm, hand frame, shape (3,): ``-x`` left, ``+x`` right."""
        return np.array([-1.0, 0.0, 0.0]) * self.mirror

    @property
    def palm_centre(self) -> np.ndarray:
        """Point on the palm's surface over the middle of the middle metacarpal, shape (3,)."""
        a, b = self._geo[4][1], self._geo[5][1]
        c = 0.5 * (a + b) - np.array([self._geo[3][-3], 0.0, 0.0])
        return c * self.mirror

    # -- angles ----------------------------------------------------------------------

    def angles(self, values: dict | None = None, couple_dip: bool = False) -> np.ndarray:
        """Joint angle vector, shape (20,), from ``{joint name: radians}`` (others 0).

        Raises
        ------
        ValueError
            For an unknown joint name.
        """
        out = np.zeros(N_JOINTS)
        for k, v in (values or {}).items():
            if k not in HAND_JOINT_NAMES:
                raise ValueError(
                    f"Expected a joint name of {', '.join(HAND_JOINT_NAMES)}, got {k!r}"
                )
            out[HAND_JOINT_NAMES.index(k)] = check_number(v, k, positive=False)
        return couple_dip_angles(out) if couple_dip else out

    def clip(self, angles: np.ndarray) -> np.ndarray:
        """`angles` (..., 20) clipped to the joint limits."""
        lo, hi = self.limits
        return np.clip(_check_angles(angles), lo, hi)

    # -- kinematics ------------------------------------------------------------------

    def forward(self, angles: np.ndarray) -> HandPose:
        """Joint centres, tips and segment frames for joint angles.

        Parameters
        ----------
        angles : array-like, shape (..., 20)
            Radians, `HAND_JOINT_NAMES` order (not clipped to the limits).

        Returns
        -------
        HandPose
            ``points`` (..., 5, 4, 3) and ``rotations`` (..., 5, 3, 3, 3), hand frame.
        """
        points, rot = self._chain(angles, rotations=True)
        return HandPose(points, rot)

    def _chain(self, angles, rotations: bool):
        """Points (..., 5, 4, 3) and, if asked, the segment frames (..., 5, 3, 3, 3).

        The three flexion joints of a digit turn about the same local ``z`` with nothing
        between them, so segment k's frame is the base frame ``B`` (abduction, then the
        thumb's conjunct twist) turned by the cumulative flexion ``Q_k``:
        ``B Rz(-Q_k)``, whose columns are ``cos Q_k b0 - sin Q_k b1``,
        ``sin Q_k b0 + cos Q_k b1`` and ``b2`` (one product per digit instead of three).
        """
        q = _check_angles(angles).reshape(np.shape(angles)[:-1] + (5, 4))
        base_p, base_R, lengths = self._geo[0], self._geo[1], self._geo[2]
        sign = np.array([hd.ABDUCTION_SIGN[d] for d in hd.DIGITS])
        B = base_R @ rotation_x(sign * q[..., 0])
        # opposition: the thumb metacarpal pronates with palmar abduction (conjunct rotation)
        twist = np.zeros(5)
        twist[0] = hd.THUMB_CONJUNCT_ROTATION
        B = B @ rotation_y(twist * q[..., 0])
        Q = np.cumsum(q[..., 1:], axis=-1)[..., None]  # (..., 5, 3, 1)
        c, s = np.cos(Q), np.sin(Q)
        b0, b1 = B[..., None, :, 0], B[..., None, :, 1]  # (..., 5, 1, 3)
        y = s * b0 + c * b1  # (..., 5, 3, 3): segment k's y axis, along the bone (-y)
        pts = np.empty(q.shape[:-1] + (4, 3))
        pts[..., 0, :] = base_p
        pts[..., 1:, :] = base_p[:, None, :] - np.cumsum(y * lengths[..., None], axis=-2)
        rot = None
        if rotations:
            rot = np.empty(q.shape[:-1] + (3, 3, 3))
            rot[..., 0] = c * b0 - s * b1
            rot[..., 1] = y
            rot[..., 2] = B[..., None, :, 2]
        if self.side == "right":
            m = self.mirror
            pts = pts * m
            if rot is not None:
                rot = rot * m[:, None] * m[None, :]
        return pts, rot

    def segments(self, angles: np.ndarray) -> HandSegments:
        """Capsule segments for contact checks, hand frame.

        Parameters
        ----------
        angles : array-like, shape (..., 20)

        Returns
        -------
        HandSegments
            ``start``, ``end`` shape (..., 19, 3); ``radius`` shape (19,).
        """
        pts = self._chain(angles, rotations=False)[0]
        lead = pts.shape[:-3]
        start, end = np.empty(lead + (19, 3)), np.empty(lead + (19, 3))
        # the digits' 15 segments, written through (..., 5, 3, 3) views of the first 15 rows
        start[..., :15, :].reshape(lead + (5, 3, 3))[...] = pts[..., :3, :]
        end[..., :15, :].reshape(lead + (5, 3, 3))[...] = pts[..., 1:, :]
        start[..., 15:, :], end[..., 15:, :] = self.metacarpals
        return HandSegments(SEGMENT_NAMES, start, end, self.radii)

    def fingertips(self, angles: np.ndarray) -> np.ndarray:
        """Fingertip (distal segment end) positions, hand frame, shape (..., 5, 3)."""
        return self._chain(angles, rotations=False)[0][..., 3, :]


def _check_angles(angles) -> np.ndarray:
    a = np.asarray(angles, dtype=float)
    if a.ndim == 0 or a.shape[-1] != N_JOINTS:
        raise ValueError(f"Expected `angles` to have shape (..., {N_JOINTS}), got {a.shape}")
    return a


def couple_dip_angles(angles: np.ndarray, ratio: float = DIP_RATIO) -> np.ndarray:
    """Copy of `angles` (..., 20) with every finger's DIP set to ``ratio`` x its PIP."""
    a = _check_angles(angles).copy()
    for d in range(1, 5):
        a[..., 4 * d + 3] = ratio * a[..., 4 * d + 2]
    return a
