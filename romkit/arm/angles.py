"""The seven anatomical degrees of freedom of the arm and the segment rotations they give.

Frames
------
*Thorax frame* ``T`` (right-handed, the same for both arms): ``X`` the subject's left,
``Y`` up, ``Z`` forward. In the default BVH world (Y up, character facing +Z) it is the
identity, so the right arm's lateral direction is world ``-X``.

*Side frame* (mirrored): ``x`` lateral (towards the arm's own side), ``y`` up, ``z``
forward. For the left arm it is ``T``; for the right arm it is ``T @ diag(-1, 1, 1)``,
a reflection of the lateral axis. All angle formulas are written once, in the side
frame, where the arm is always "a left arm"; a segment rotation ``R`` relative to ``T``
of the right arm is ``S @ R_side @ S`` with ``S = diag(-1, 1, 1)`` (still a proper
rotation). So the same anatomical motion gives the same angles on both sides.

Segment frames coincide with the thorax frame in the zero posture (arm hanging, elbow
straight, palm facing the thigh, thumb forward). In side-frame coordinates every
segment's long axis points distally along ``-y``, the palm faces ``-x`` (medial) and
the thumb (radial side) points along ``+z``.

Euler sequences (intrinsic, side frame; ``Rx``, ``Ry``, ``Rz`` right-handed)
-------------------------------------------------------------------------------
* shoulder: ``R_upper = Rx(-v0) @ Rz(v1) @ Ry(-v2)``: flexion about the thorax lateral
  axis, then abduction about the carried forward axis, then internal rotation about the
  humerus long axis (positive about the distal direction ``-y``).
* elbow and forearm: ``R_fore = R_upper @ Rx(-v3) @ Ry(-v4)``.
* wrist: ``R_hand = R_fore @ Rx(-v6) @ Rz(-v5)``: radial deviation about the carried
  palmar axis, then palmar flexion about the hand's radio-ulnar axis.

Singularities and the representation domain: the shoulder sequence is gimbal-locked at
``cos(v1) = 0``, the humerus along the thorax lateral axis (arm straight out sideways,
or straight into the chest), where flexion and internal rotation turn about the same
axis; there the inverse returns ``v0 = 0`` (or ``pi``) and puts the rest into ``v2``.
Of the two Euler triples of every other rotation the inverse returns the one with the
smaller axial rotation, ``v2`` in ``[-pi/2, pi/2)``; then ``v0`` and ``v1`` are in
``[-pi/2, 3pi/2)``, so flexion to 180 deg is ``v0 = pi`` and abduction to 180 deg is
``v1 = pi``. The seam ``|v2| = pi/2`` is a discontinuity of the representation, not of
the rotation. The forearm + wrist triple (Y-X-Z) is singular only at radial/ulnar
deviation of 90 deg, far outside the anatomical range; ``v6`` is in ``[-pi/2, pi/2]``,
``v4`` and ``v5`` in ``[-pi, pi)``.
"""

from __future__ import annotations

import numpy as np

from romkit.dofs import ARM_DOF_NAMES

__all__ = [
    "ARM_DOF_NAMES",
    "SIDES",
    "anatomical_zero_axes",
    "arm_angles_from_segment_rotations",
    "mirror_rotations",
    "rotation_x",
    "rotation_y",
    "rotation_z",
    "segment_rotations_from_arm_angles",
    "shoulder_angles_from_matrix_entries",
    "side_sign",
    "thorax_from_directions",
    "wrist_angles_from_matrix_entries",
]

SIDES = ("left", "right")

_GIMBAL_EPS = 1e-12


def side_sign(side: str) -> float:
    """``+1.0`` for the left arm, ``-1.0`` for the right: the thorax ``X`` of the lateral axis.

    Raises
    ------
    ValueError
        If `side` is neither ``"left"`` nor ``"right"``.
    """
    if side not in SIDES:
        raise ValueError(f"Expected `side` to be 'left' or 'right', got {side!r}")
    return 1.0 if side == "left" else -1.0


def mirror_rotations(R: np.ndarray, side: str) -> np.ndarray:
    """Convert rotations between thorax-frame and side-frame coordinates.

    The map ``R -> S @ R @ S`` with ``S = diag(-1, 1, 1)`` for the right arm (identity
    for the left); it is its own inverse.

    Parameters
    ----------
    R : array-like, shape (..., 3, 3)
    side : {"left", "right"}

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    R = _check_matrices(R, "R")
    if side_sign(side) > 0:
        return R.copy()
    s = np.array([-1.0, 1.0, 1.0])
    return R * s[:, None] * s[None, :]


def _check_matrices(R: np.ndarray, name: str) -> np.ndarray:
    R = np.asarray(R, dtype=float)
    if R.shape[-2:] != (3, 3):
        raise ValueError(f"Expected `{name}` to have shape (..., 3, 3), got {R.shape}")
    return R


def _check_angles(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    if v.shape[-1:] != (7,):
        raise ValueError(f"Expected `v` to have shape (..., 7), got {v.shape}")
    return v


def _elementary(angle: np.ndarray, axis: int) -> np.ndarray:
    a = np.asarray(angle, dtype=float)
    c, s = np.cos(a), np.sin(a)
    m = np.zeros(a.shape + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m[..., axis, axis] = 1.0
    m[..., i, i] = c
    m[..., j, j] = c
    m[..., i, j] = -s
    m[..., j, i] = s
    return m


def rotation_x(angle: np.ndarray) -> np.ndarray:
    """Right-handed rotation about ``x``; `angle` shape (...) -> (..., 3, 3)."""
    return _elementary(angle, 0)


def rotation_y(angle: np.ndarray) -> np.ndarray:
    """Right-handed rotation about ``y``; `angle` shape (...) -> (..., 3, 3)."""
    return _elementary(angle, 1)


def rotation_z(angle: np.ndarray) -> np.ndarray:
    """Right-handed rotation about ``z``; `angle` shape (...) -> (..., 3, 3)."""
    return _elementary(angle, 2)


def anatomical_zero_axes(side: str) -> dict[str, np.ndarray]:
    """Unit directions of the zero posture in thorax-frame coordinates.

    Parameters
    ----------
    side : {"left", "right"}

    Returns
    -------
    dict of str to ndarray, shape (3,)
        ``"lateral"`` (towards the arm's side), ``"up"``, ``"forward"``, ``"distal"``
        (every segment's long axis, ``-up``), ``"palmar"`` (palm normal, medial: the
        palm faces the thigh) and ``"radial"`` (thumb side, forward). They are also the
        segment-frame axes of every segment, since segment frames equal the thorax
        frame at ``v = 0``.
    """
    s = side_sign(side)
    return {
        "lateral": np.array([s, 0.0, 0.0]),
        "up": np.array([0.0, 1.0, 0.0]),
        "forward": np.array([0.0, 0.0, 1.0]),
        "distal": np.array([0.0, -1.0, 0.0]),
        "palmar": np.array([-s, 0.0, 0.0]),
        "radial": np.array([0.0, 0.0, 1.0]),
    }


def segment_rotations_from_arm_angles(
    v: np.ndarray, side: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rotations of upper arm, forearm and hand relative to the thorax frame.

    Parameters
    ----------
    v : array-like, shape (..., 7)
        Anatomical angles v0..v6 in radians (see the module notes).
    side : {"left", "right"}

    Returns
    -------
    R_upper, R_fore, R_hand : ndarray, shape (..., 3, 3)
        Each segment frame's axes (columns) in thorax-frame coordinates; identity at
        ``v = 0``.
    """
    v = _check_angles(v)
    side_sign(side)
    r_up = rotation_x(-v[..., 0]) @ rotation_z(v[..., 1]) @ rotation_y(-v[..., 2])
    r_fo = r_up @ rotation_x(-v[..., 3]) @ rotation_y(-v[..., 4])
    r_ha = r_fo @ rotation_x(-v[..., 6]) @ rotation_z(-v[..., 5])
    return mirror_rotations(r_up, side), mirror_rotations(r_fo, side), mirror_rotations(r_ha, side)


def shoulder_angles_from_matrix_entries(
    r00: np.ndarray,
    r01: np.ndarray,
    r02: np.ndarray,
    r11: np.ndarray,
    r21: np.ndarray,
    r12: np.ndarray,
    r22: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Shoulder angles (v0, v1, v2) from entries of the side-frame ``R_upper``.

    Parameters
    ----------
    r00, r01, r02, r11, r21, r12, r22 : ndarray, shape (...)
        Entries ``R[i, j]`` of ``Rx(-v0) @ Rz(v1) @ Ry(-v2)``.

    Returns
    -------
    v0, v1, v2 : ndarray, shape (...)
        On the domain of the module notes (small-axial-rotation branch, gimbal lock
        resolved with ``v0 = 0``).
    """
    cb = np.hypot(r00, r02)
    v1 = np.arctan2(-r01, cb)
    v0 = np.arctan2(-r21, r11)
    v2 = np.arctan2(-r02, r00)
    lock = cb < _GIMBAL_EPS
    if np.any(lock):
        sigma = np.where(r01 < 0, 1.0, -1.0)  # sign of sin(v1)
        psi = np.arctan2(r12, r22)  # v0 - sigma * v2
        v0 = np.where(lock, 0.0, v0)
        v2 = np.where(lock, -sigma * psi, v2)
        v2 = np.where(lock, np.mod(v2 + np.pi, 2 * np.pi) - np.pi, v2)
    flip = (v2 >= np.pi / 2) | (v2 < -np.pi / 2)
    v2 = np.where(flip, v2 - np.copysign(np.pi, v2), v2)
    v0 = np.where(flip, v0 + np.pi, v0)
    v1 = np.where(flip, np.pi - v1, v1)
    v0 = np.mod(v0 + np.pi / 2, 2 * np.pi) - np.pi / 2
    v1 = np.mod(v1 + np.pi / 2, 2 * np.pi) - np.pi / 2
    return v0, v1, v2


def wrist_angles_from_matrix_entries(
    h02: np.ndarray,
    h22: np.ndarray,
    h12: np.ndarray,
    h10: np.ndarray,
    h11: np.ndarray,
    h00: np.ndarray,
    h20: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pronation and wrist angles (v4, v5, v6) from ``H = Ry(-v4) @ Rx(-v6) @ Rz(-v5)``.

    ``H`` is the hand rotation relative to the flexed (unpronated) forearm,
    ``Rx(v3) @ R_upper.T @ R_hand`` in the side frame.

    Parameters
    ----------
    h02, h22, h12, h10, h11, h00, h20 : ndarray, shape (...)
        Entries ``H[i, j]``.

    Returns
    -------
    v4, v5, v6 : ndarray, shape (...)
    """
    c6 = np.hypot(h10, h11)
    v6 = np.arctan2(h12, c6)
    v4 = np.arctan2(-h02, h22)
    v5 = np.arctan2(-h10, h11)
    lock = c6 < _GIMBAL_EPS
    if np.any(lock):
        v4 = np.where(lock, np.arctan2(h20, h00), v4)
        v5 = np.where(lock, 0.0, v5)
    return v4, v5, v6


def arm_angles_from_segment_rotations(
    R_upper: np.ndarray, R_fore: np.ndarray, R_hand: np.ndarray, side: str
) -> np.ndarray:
    """Anatomical angles from segment rotations relative to the thorax frame.

    Parameters
    ----------
    R_upper, R_fore, R_hand : array-like, shape (..., 3, 3)
        Segment frames in thorax-frame coordinates (as returned by
        `segment_rotations_from_arm_angles`); broadcast together.
    side : {"left", "right"}

    Returns
    -------
    ndarray, shape (..., 7)
        v0..v6 in radians, on the domain given in the module notes.

    Notes
    -----
    Only the forearm's long axis is used: ``v3`` is the angle of that axis in the upper
    arm's flexion plane (a carrying angle is ignored), and all twist between upper arm
    and hand, wherever a skeleton stores it (elbow or wrist joint), becomes pronation
    ``v4``. The hand rotation relative to the upper arm is always reproduced exactly.
    """
    ru = mirror_rotations(_check_matrices(R_upper, "R_upper"), side)
    rf = mirror_rotations(_check_matrices(R_fore, "R_fore"), side)
    rh = mirror_rotations(_check_matrices(R_hand, "R_hand"), side)
    v0, v1, v2 = shoulder_angles_from_matrix_entries(
        ru[..., 0, 0], ru[..., 0, 1], ru[..., 0, 2], ru[..., 1, 1], ru[..., 2, 1],
        ru[..., 1, 2], ru[..., 2, 2],
    )  # fmt: skip
    fu = np.einsum("...ji,...j->...i", ru, -rf[..., :, 1])  # forearm axis in upper-arm frame
    v3 = np.arctan2(fu[..., 2], -fu[..., 1])
    m = np.swapaxes(ru, -1, -2) @ rh
    c3, s3 = np.cos(v3), np.sin(v3)
    h = {
        "h02": m[..., 0, 2],
        "h22": s3 * m[..., 1, 2] + c3 * m[..., 2, 2],
        "h12": c3 * m[..., 1, 2] - s3 * m[..., 2, 2],
        "h10": c3 * m[..., 1, 0] - s3 * m[..., 2, 0],
        "h11": c3 * m[..., 1, 1] - s3 * m[..., 2, 1],
        "h00": m[..., 0, 0],
        "h20": s3 * m[..., 1, 0] + c3 * m[..., 2, 0],
    }
    v4, v5, v6 = wrist_angles_from_matrix_entries(**h)
    return np.stack(np.broadcast_arrays(v0, v1, v2, v3, v4, v5, v6), axis=-1)


def thorax_from_directions(up: np.ndarray, left: np.ndarray) -> np.ndarray:
    """Thorax rotation from an up direction and a direction towards the subject's left.

    ``Y`` is `up` normalised, ``X`` is `left` made orthogonal to it, ``Z = X x Y``
    (forward).

    Parameters
    ----------
    up, left : array-like, shape (..., 3)
        E.g. neck minus pelvis, and left shoulder minus right shoulder.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Columns: left, up, forward, in world coordinates.
    """
    up = np.asarray(up, dtype=float)
    left = np.asarray(left, dtype=float)
    for name, a in (("up", up), ("left", left)):
        if a.shape[-1:] != (3,):
            raise ValueError(f"Expected `{name}` to have shape (..., 3), got {a.shape}")
    y = up / np.linalg.norm(up, axis=-1, keepdims=True)
    x = left - np.sum(left * y, axis=-1, keepdims=True) * y
    x = x / np.linalg.norm(x, axis=-1, keepdims=True)
    z = np.cross(x, y)
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)
