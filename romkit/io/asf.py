"""Acclaim ASF/AMC reader (the CMU motion-capture database's native format).

An ASF file describes the skeleton, an AMC file the motion of that skeleton.
`read_asf` parses the skeleton into an `ASFSkeleton`; `read_asf_amc` reads both
files into an ordinary `Motion`.

ASF kinematics
--------------
Every bone ``b`` has a unit ``direction`` d_b and a ``length`` l_b given in the
world frame of the rest pose, and an ``axis`` frame C_b: the rotation, relative
to the world, of the frame its degrees of freedom turn about. The motion rotation
M_b of a frame is built from the AMC values of the bone's rotational dofs. Both
C_b and M_b are *fixed-axis* (extrinsic) rotations applied in the order written:
``axis 10 20 30 XYZ`` is ``C = Rz(30) @ Ry(20) @ Rx(10)`` and ``dof rx ry rz``
with values ``a b c`` is ``M = Rz(c) @ Ry(b) @ Rx(a)``. A bone starts where its
parent bone ends (bones hanging from ``root`` start at the root position), and
with ``T_root = C_root @ M_root @ C_root^-1`` and ``T_b = T_parent @ C_b @ M_b
@ C_b^-1`` its end is ``end_b = start_b + T_b @ d_b * l_b``. The root's ``axis``
line gives the order of its ``orientation`` angles, which play the part of C_root.

Frame conventions
-----------------
Every bone becomes a joint of the same name placed at the bone's *start* (where
its parent bone ends), plus a joint ``root`` at the root position. So the joint
``lhumerus`` sits at the shoulder and turns the upper arm, like BVH's
``LeftArm``. Two choices of joint frame are offered; joint world positions are
the same in both.

``frames="world"`` (default): every joint frame is parallel to the world frame in
the ASF rest pose, as in CMU's own BVH conversions. The joint frame of bone b is
T_b, so in romkit's terms, for joint b with parent joint p:

* local rotation ``C_b @ M_b @ C_b^-1`` (root: ``C_root @ M_root @ C_root^-1``);
* rest offset ``d_p * l_p`` (zero for bones hanging from root; the root's offset
  is its ``position``);
* an End Site at ``d_b * l_b`` on every bone without children.

All identity rotations give the ASF rest pose, and the local rotations of a CMU
take equal those of its BVH conversion (`rest_pose_positions` and
`standing_height` are meaningful).

``frames="axis"``: the joint frame of bone b is its axis frame carried along by
the motion, F_b = T_b @ C_b:

* local rotation ``C_p^-1 @ C_b @ M_b`` (root: ``C_root @ M_root``);
* rest offset ``C_p^-1 @ d_p * l_p``;
* End Site at ``C_b^-1 @ d_b * l_b``.

Here the dofs turn the joint about its own axes, after the constant rotation
``C_p^-1 @ C_b`` between parent and child axis frames (identity along most of a
CMU limb: the knee, ``ltibia``, is then a pure rotation about its local X). All
identity rotations do not give the rest pose in this convention.

Channels
--------
The skeleton's ``channels`` describe the rotation each joint's local quaternion
can take, in BVH's intrinsic spelling, so that `write_bvh` can write the motion:
where the constant part of the local rotation is the identity they are the
bone's rotational dofs in reverse order (``dof rx ry rz`` gives ``Zrotation
Yrotation Xrotation``, equal to M_b); otherwise all three ``Zrotation Yrotation
Xrotation``. The root also gets the position channels its ``order`` line names.
The dofs, limits and axes of the file are kept on `ASFSkeleton`.

Other notes
-----------
* Lengths: the numbers of the files are multiplied by the chosen unit's metres per
  file unit. CMU's ``:units length 0.45`` means file lengths are in 1/0.45 inch,
  romkit's unit ``"cmu"`` (``unit="auto"`` detects it from the body's size).
* Angles: ASF angles (axis, orientation, limits) follow ``:units angle deg|rad``;
  AMC values follow ``:DEGREES`` or ``:RADIANS`` (default: the ASF's unit).
* Root translation: the AMC values of the root's ``TX TY TZ`` replace the
  matching components of its ``position``.
* AMC files carry no frame rate; CMU captured at 120 fps, the default.
* The ``l`` (bone length) dof is read and ignored; nonzero values are reported
  in ``Motion.warnings`` and as a `RomkitWarning`. Translation dofs on bones other
  than the root are not supported (`ASFParseError`).
* CMU's BVH conversions of the same takes (e.g. ``01_01.bvh``) give the thorax
  and the two wrist bones zero length (``Neck``, ``LeftShoulder``,
  ``LeftFingerBase``, ``LThumb``, ... have ``OFFSET 0 0 0``), so joints above
  those bones sit a few centimetres apart from this reader's; the rotations agree.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from romkit.errors import RomkitWarning
from romkit.io.amc import local_quaternions, parse_amc, root_translations
from romkit.io.asf_parse import read_asf
from romkit.io.asf_skeleton import ASFBone, ASFSkeleton, build_skeleton, rest_extent
from romkit.io.motion import Motion
from romkit.io.units import unit_and_scale

__all__ = [
    "ASFBone",
    "ASFSkeleton",
    "read_asf",
    "read_asf_amc",
    "read_asf_skeleton",
]


def read_asf_amc(
    asf_path: str | os.PathLike,
    amc_path: str | os.PathLike,
    *,
    unit: str = "auto",
    scale: float | None = None,
    frame_time: float = 1.0 / 120.0,
    frames: str = "world",
) -> Motion:
    """Read an ASF skeleton and an AMC motion of it.

    Parameters
    ----------
    asf_path, amc_path : str or path-like
        The skeleton and motion files.
    unit : {"auto", "m", "cm", "mm", "inch", "cmu"}
        Length unit of the numbers in the ASF and AMC. ``"auto"`` picks the one
        that gives the rest pose a human size (see `romkit.io.units.detect_unit`);
        CMU files (``:units length 0.45``) come out as ``"cmu"``.
    scale : float, optional
        Metres per file unit; overrides `unit`.
    frame_time : float
        Seconds per frame (AMC files do not store it; CMU captured at 120 fps).
    frames : {"world", "axis"}
        Joint-frame convention: joint frames parallel to the world in the rest
        pose (default) or each bone's ASF axis frame. See the module notes.

    Returns
    -------
    Motion
        One joint per bone plus ``root``, at the bone's start, lengths in metres.
        ``motion.source`` is the AMC path.

    Raises
    ------
    ASFParseError
        If either file is malformed; the message names the file, the 1-based line,
        what was expected and what was found.
    """
    asf = read_asf(asf_path)
    amc = os.fspath(amc_path)
    values, _, amc_angle, _ = parse_amc(amc, asf)
    unit_name, scale = _unit_and_scale(asf, unit, scale)
    sk, pre, post = build_skeleton(asf, scale, frames)
    degrees = (amc_angle or asf.angle_unit) == "deg"
    quats, notes = local_quaternions(asf, values, pre, post, degrees, amc)
    translations, tj = root_translations(asf, values, scale)
    for msg in notes:
        warnings.warn(msg, RomkitWarning, stacklevel=2)
    return Motion(
        sk,
        frame_time,
        quats,
        translations,
        tj,
        unit=unit_name,
        scale=scale,
        source=amc,
        warnings=tuple(notes),
    )


def read_asf_skeleton(
    asf_path: str | os.PathLike, *, unit: str = "auto", frames: str = "world"
) -> Motion:
    """An ASF skeleton alone, as a `Motion` with no frames (its rest pose).

    Lets `romkit info` describe a skeleton file; units as in `read_asf_amc`.
    """
    asf = read_asf(asf_path)
    unit_name, scale = _unit_and_scale(asf, unit, None)
    sk = build_skeleton(asf, scale, frames)[0]
    return Motion(
        sk,
        1.0 / 120.0,
        np.zeros((0, sk.n_joints, 4)),
        unit=unit_name,
        scale=scale,
        source=os.fspath(asf_path),
    )


def _unit_and_scale(asf: ASFSkeleton, unit: str, scale: float | None) -> tuple[str, float]:
    """The unit name and metres per file unit that `read_asf_amc` was asked for."""
    return unit_and_scale(unit, scale, lambda: rest_extent(asf))
