"""BVH writer."""

from __future__ import annotations

import math
import os

import numpy as np

from romkit.io.atomic import atomic_write
from romkit.io.motion import Motion
from romkit.io.units import scale_from_unit

__all__ = ["euler_from_quat", "write_bvh"]


def euler_from_quat(q: np.ndarray, order: str, degrees: bool = True) -> np.ndarray:
    """Intrinsic Euler angles of rotations for 1 to 3 distinct axes.

    Parameters
    ----------
    q : array-like, shape (n, 4)
        Scalar-last quaternions.
    order : str
        Uppercase axes, e.g. ``"ZXY"`` or ``"ZX"``.

    Returns
    -------
    ndarray, shape (n, len(order))

    Raises
    ------
    ValueError
        If a rotation cannot be written with only the axes in `order` (for fewer
        than three axes), by more than 1e-6 rad.
    """
    q = np.asarray(q, dtype=float).reshape(-1, 4)
    if not order:
        bad = np.abs(q[:, 3]) < 1 - 1e-12
        if np.any(bad):
            raise ValueError("a joint without rotation channels has a non-identity rotation")
        return np.zeros((q.shape[0], 0))
    from scipy.spatial.transform import Rotation  # only when writing: keeps io light

    full = order + "".join(a for a in "XYZ" if a not in order)
    rot = Rotation.from_quat(q)
    ang = rot.as_euler(full, degrees=False)
    if len(order) < 3:
        ang[:, len(order) :] = 0.0
        back = Rotation.from_euler(full, ang)
        err = (back.inv() * rot).magnitude()
        if np.any(err > 1e-6):
            raise ValueError(
                f"rotations need axes beyond the channels {order!r} "
                f"(largest residual {float(err.max()):.3g} rad)"
            )
        ang = ang[:, : len(order)]
    return np.rad2deg(ang) if degrees else ang


def write_bvh(
    motion: Motion,
    path: str | os.PathLike,
    *,
    unit: str | None = None,
    precision: int = 6,
) -> None:
    """Write a motion as BVH, atomically.

    Parameters
    ----------
    motion : Motion
        Any motion; its skeleton's channel layout is written as it is.
    path : str or path-like
        Output file; replaced only once the whole file is written.
    unit : str, optional
        Length unit of the file (``"m"``, ``"cm"``, ...). Default: the unit the
        motion was read in (see Notes for custom scales).
    precision : int
        Decimals of the angles in degrees; positions get enough decimals for a
        resolution of 1e-7 m whatever the unit.

    Notes
    -----
    Euler angles are recomputed from the rotations: the first frame's in the
    canonical ranges of `scipy.spatial.transform.Rotation.as_euler` (first and
    last angle in (-180, 180], the middle one in [-90, 90]), the following ones
    unwrapped across frames (each channel moved by whole turns so that no
    frame-to-frame step exceeds 180 degrees), so an animation tool
    interpolating the channels does not spin a joint the long way round. They
    can differ from a source file's angles by full turns or the equivalent
    alternative triple while the rotations, and so every joint position, are
    the same. A motion read with a custom `scale` is written in file units of
    that scale.
    """
    sk = motion.skeleton
    if unit is None:
        scale = motion.scale if motion.scale > 0 else 1.0
    else:
        scale = scale_from_unit(unit)
    inv = 1.0 / scale
    pos_dec = max(0, math.ceil(-math.log10(scale))) + 7
    offsets = sk.offsets * inv
    es_offsets = sk.end_site_offsets * inv

    nf = motion.n_frames
    children: list[list[int]] = [[] for _ in range(sk.n_joints)]
    for j, p in enumerate(sk.parents):
        if p >= 0:
            children[p].append(j)
    # Channels are written in the hierarchy's depth-first order, as BVH readers expect.
    order_dfs: list[int] = []
    stack = [int(r) for r in reversed(sk.roots)]
    while stack:
        j = stack.pop()
        order_dfs.append(j)
        stack.extend(reversed(children[j]))
    columns: list[np.ndarray] = []
    formats: list[str] = []
    for j in order_dfs:
        chans = sk.channels[j]
        if not chans:
            if motion.n_frames and np.any(np.abs(motion.joint_quaternions(j)[:, 3]) < 1 - 1e-12):
                raise ValueError(
                    f"joint {sk.names[j]!r} has no rotation channels but is rotated; "
                    "cannot write it as BVH"
                )
            continue
        order = "".join(c[0] for c in chans if c.endswith("rotation"))
        try:
            ang = euler_from_quat(motion.joint_quaternions(j), order) if nf else np.zeros((0, 3))
        except ValueError as exc:
            raise ValueError(f"joint {sk.names[j]!r}: {exc}") from None
        if nf:
            ang = np.unwrap(ang, period=360.0, axis=0)
        trans = motion.translation(j) * inv
        k = 0
        for c in chans:
            if c.endswith("rotation"):
                columns.append(ang[:, k])
                formats.append(f"%.{precision}f")
                k += 1
            else:
                columns.append(trans[:, "XYZ".index(c[0])])
                formats.append(f"%.{pos_dec}f")
    data = np.column_stack(columns) if columns else np.zeros((nf, 0))
    # Avoid writing "-0.000000".
    data = np.where(data == 0, 0.0, data)

    def fmt3(v: np.ndarray) -> str:
        return " ".join(f"{x:.{pos_dec}f}" for x in np.where(v == 0, 0.0, v))

    lines: list[str] = ["HIERARCHY"]

    def emit(j: int, depth: int) -> None:
        ind = "\t" * depth
        kw = "ROOT" if sk.parents[j] < 0 else "JOINT"
        lines.append(f"{ind}{kw} {sk.names[j]}")
        lines.append(f"{ind}{{")
        lines.append(f"{ind}\tOFFSET {fmt3(offsets[j])}")
        if sk.channels[j]:
            lines.append(f"{ind}\tCHANNELS {len(sk.channels[j])} {' '.join(sk.channels[j])}")
        for c in children[j]:
            emit(c, depth + 1)
        for off in es_offsets[sk.end_site_parents == j]:
            lines.append(f"{ind}\tEnd Site")
            lines.append(f"{ind}\t{{")
            lines.append(f"{ind}\t\tOFFSET {fmt3(off)}")
            lines.append(f"{ind}\t}}")
        lines.append(f"{ind}}}")

    for r in sk.roots:
        emit(int(r), 0)
    lines.append("MOTION")
    lines.append(f"Frames: {nf}")
    lines.append(f"Frame Time: {motion.frame_time!r}")
    with atomic_write(path, "w", newline="\n") as fh:
        fh.write("\n".join(lines) + "\n")
        if data.shape[1]:
            np.savetxt(fh, data, fmt=formats, delimiter=" ")
        else:
            fh.write("\n" * nf)
