"""BVH reader.

The hierarchy is parsed line by line (it is small); the MOTION block is checked
and converted in a few vectorised numpy passes over its bytes.
"""

from __future__ import annotations

import itertools
import os
import re
import warnings
from collections.abc import Callable

import numpy as np

from romkit.errors import BVHParseError, FrameCountWarning
from romkit.io.bounds import MAX_ANGLE_DEG, MAX_MAGNITUDE, check_magnitudes, frame_time_problem
from romkit.io.bvh_hierarchy import _parse_hierarchy, _skeleton_from_nodes
from romkit.io.bvh_rows import READ_BLOCK, parse_rows, read_header, rows_in_blocks, whole_text
from romkit.io.hierarchy import Skeleton
from romkit.io.kinematics import rest_pose_positions
from romkit.io.motion import EulerChannels, Motion
from romkit.io.units import unit_and_scale

__all__ = ["motion_from_channels", "read_bvh"]

_FRAMES_RE = re.compile(rb"^[ \t]*frames[ \t]*:[ \t]*(\S*)[ \t]*$", re.IGNORECASE)
_FTIME_RE = re.compile(rb"^[ \t]*frame[ \t]+time[ \t]*:[ \t]*(\S*)[ \t]*$", re.IGNORECASE)


def _header_value(line: bytes, regex: re.Pattern, what: str, path: str, lineno: int) -> bytes:
    m = regex.match(line)
    if m is None or not m.group(1):
        got = line.decode("utf-8", "replace").strip()[:40]
        raise BVHParseError(f"expected '{what}: <number>', got {got!r}", path, lineno)
    return m.group(1)


_NUMBER = re.compile(rb"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(inf|infinity|nan)", re.I)


def _locate_bad_token(
    data: bytes, first_line: int, path: str, strict: bool = False
) -> BVHParseError:
    """Slow path, only on error: find the first token that is not a number."""
    for k, line in enumerate(data.split(b"\n")):
        for tok in line.split():
            try:
                float(tok)
                if strict and not _NUMBER.fullmatch(tok):
                    raise ValueError(tok)
            except ValueError:
                shown = tok.decode("utf-8", "replace")[:30]
                return BVHParseError(f"expected a number, got {shown!r}", path, first_line + k)
    return BVHParseError("could not parse the MOTION values", path, first_line)


def _parse_motion_block(
    data: bytes, n_channels: int, first_line: int, path: str, start: int = 0, rows: int = 0
) -> np.ndarray:
    """Parse the data rows after `Frame Time:`, ``data[start:]``.

    The fast path is `romkit.io.bvh_rows.parse_rows` (plain decimals, else
    `np.loadtxt`, which itself rejects rows whose value count changes and tokens that
    are not numbers); any failure, a wrong column count or a non-finite value switches
    to `_diagnose_motion_block`, which finds the line.

    Returns
    -------
    values : ndarray, shape (n_rows, n_channels)
    """
    if n_channels:
        values = parse_rows(data, n_channels, start=start, rows=rows)
        if values is not None:
            return values
    return _diagnose_motion_block(data[start:], n_channels, first_line, path)


def _diagnose_motion_block(data: bytes, n_channels: int, first_line: int, path: str) -> np.ndarray:
    """Check the rows one pass at a time over the bytes and raise at the first bad one.

    Counts the values on every line with numpy (token starts between newlines),
    then parses with `np.fromstring`; returns the values when all is well (the
    case of a skeleton without channels).
    """
    buf = np.frombuffer(data, dtype=np.uint8)
    is_ws = buf <= 32
    prev_ws = np.empty_like(is_ws)
    prev_ws[:1] = True
    prev_ws[1:] = is_ws[:-1]
    starts = np.flatnonzero(~is_ws & prev_ws)
    newlines = np.flatnonzero(buf == 10)
    bounds = np.searchsorted(starts, newlines)
    ends = np.concatenate([bounds, [starts.size]])
    counts = np.diff(np.concatenate([[0], ends]))
    rows = np.flatnonzero(counts)
    bad = rows[counts[rows] != n_channels]
    if bad.size:
        k = int(bad[0])
        raise BVHParseError(
            f"expected {n_channels} values in this motion row, found {int(counts[k])}",
            path,
            first_line + k,
        )
    if n_channels == 0:
        return np.zeros((0, 0))
    try:
        values = np.fromstring(data, sep=" ") if starts.size else np.zeros(0)
    except ValueError:
        raise _locate_bad_token(data, first_line, path) from None
    if values.size != starts.size:
        raise _locate_bad_token(data, first_line, path)
    values = values.reshape(-1, n_channels)
    finite = np.isfinite(values)
    if not finite.all():
        r = int(np.flatnonzero(~finite.all(axis=1))[0])
        raise BVHParseError(
            f"expected finite values, got {float(values[r][~finite[r]][0])!r}",
            path,
            int(rows[r]) + first_line,
        )
    # Every check passed here but not in np.loadtxt: report the first token it refuses.
    raise _locate_bad_token(data, first_line, path, strict=True)


def _check_motion_bounds(
    skeleton: Skeleton,
    values: np.ndarray,
    data: bytes | Callable[[], bytes],
    first_line: int,
    path: str,
    start: int = 0,
) -> None:
    """Rotations within `MAX_ANGLE_DEG`, translations within `MAX_MAGNITUDE` (file units).

    `data` is the file's text, or a function that reads it (only to name a bad line).
    """
    cols = [(skeleton.names[j], c) for j, ch in enumerate(skeleton.channels) for c in ch]
    limits = np.array([MAX_ANGLE_DEG if c.endswith("rotation") else MAX_MAGNITUDE for _, c in cols])

    def what(k: int) -> str:
        return f"{cols[k][1]} of {cols[k][0]!r}"

    def raise_at(row: int, message: str) -> BVHParseError:
        # np.loadtxt skips blank lines: the row-th non-blank line holds the row.
        text = data() if callable(data) else data
        nonblank = (i for i, ln in enumerate(text[start:].split(b"\n")) if ln.strip())
        return BVHParseError(
            message, path, first_line + next(itertools.islice(nonblank, row, None))
        )

    check_magnitudes(values, limits, what, raise_at)


def motion_from_channels(
    skeleton: Skeleton,
    values: np.ndarray,
    frame_time: float,
    *,
    scale: float = 1.0,
    unit: str = "m",
    source: str | None = None,
    warnings: tuple[str, ...] = (),
) -> Motion:
    """Build a `Motion` from BVH channel values.

    Parameters
    ----------
    skeleton : Skeleton
        Skeleton with offsets already in metres.
    values : array-like, shape (n_frames, n_channels)
        Channel values in file order: positions in file units, angles in degrees.
    frame_time : float
        Seconds per frame.
    scale : float
        Metres per file unit, applied to position channels.

    Notes
    -----
    Rotation channels of a joint are intrinsic rotations in channel order: the
    channels ``Zrotation Xrotation Yrotation`` give ``R = Rz @ Rx @ Ry``, which is
    `Rotation.from_euler("ZXY", ...)`. The conversion is deferred until the
    rotations are used (see `EulerChannels`). Position channels replace the components
    of the joint's OFFSET they name.
    """
    values = np.asarray(values, dtype=float)
    nf = values.shape[0]
    by_order: dict[str, tuple[list[int], list[list[int]]]] = {}
    trans_joints, trans = [], []
    col = 0
    for j, chans in enumerate(skeleton.channels):
        rot_cols: list[int] = []
        order = ""
        pos: dict[int, int] = {}
        for c in chans:
            if c.endswith("rotation"):
                rot_cols.append(col)
                order += c[0]
            else:
                pos["XYZ".index(c[0])] = col
            col += 1
        if order:
            js, cols = by_order.setdefault(order, ([], []))
            js.append(j)
            cols.append(rot_cols)
        if pos:
            t = np.broadcast_to(skeleton.offsets[j], (nf, 3)).copy()
            for axis, pcol in pos.items():
                t[:, axis] = values[:, pcol] * scale
            trans_joints.append(j)
            trans.append(t)
    groups = [
        (order, np.array(js, dtype=np.intp), np.array(cols, dtype=np.intp))
        for order, (js, cols) in by_order.items()
    ]
    rotations = EulerChannels(values, skeleton.n_joints, groups)
    t_arr = np.stack(trans, axis=1) if trans else np.zeros((nf, 0, 3))
    return Motion(
        skeleton,
        frame_time,
        rotations,
        t_arr,
        np.array(trans_joints, dtype=np.intp),
        unit=unit,
        scale=scale,
        source=source,
        warnings=warnings,
    )


def _body_extent(skeleton: Skeleton, values: np.ndarray) -> float:
    """Largest extent of the rest pose, or of frame 0 when the offsets are degenerate."""
    joints, es = rest_pose_positions(skeleton)
    pts = np.concatenate([joints, es])
    extent = float(np.ptp(pts, axis=0).max()) if len(pts) > 1 else 0.0
    if extent > 0 or values.shape[0] == 0:
        return extent
    from romkit.io.kinematics import forward_kinematics

    p = forward_kinematics(motion_from_channels(skeleton, values[:1], 1.0)).positions[0]
    return float(np.ptp(p, axis=0).max()) if len(p) > 1 else 0.0


def read_bvh(
    path: str | os.PathLike,
    *,
    strict: bool = False,
    unit: str = "auto",
    scale: float | None = None,
) -> Motion:
    """Read a BVH file.

    Parameters
    ----------
    path : str or path-like
        The file.
    strict : bool
        Make a mismatch between ``Frames:`` and the rows present an error
        instead of a `FrameCountWarning`.
    unit : {"auto", "m", "cm", "mm", "inch", "cmu"}
        Length unit of the file. ``"auto"`` picks the one that gives the body a
        human standing height (see `romkit.io.units.detect_unit`).
    scale : float, optional
        Metres per file unit; overrides `unit`.

    Returns
    -------
    Motion
        Offsets and translations in metres; ``motion.unit`` and ``motion.scale``
        record the file's unit.

    Raises
    ------
    BVHParseError
        If the file is malformed; the message names the file, the 1-based line
        and what was expected.
    """
    spath = os.fspath(path)
    with open(spath, "rb") as fh:
        raw, done = read_header(fh)  # up to the Frame Time line; the rows are still in `fh`
        big = done and os.fstat(fh.fileno()).st_size - fh.tell() > READ_BLOCK
        if not big:  # a small file is parsed in one piece
            raw += fh.read()
        return _read_bvh(raw, fh if big else None, spath, strict=strict, unit=unit, scale=scale)


def _read_bvh(
    raw: bytes, fh, spath: str, *, strict: bool, unit: str, scale: float | None
) -> Motion:
    """`read_bvh` of the file's bytes `raw`: all of them, or the header and `fh` at the rows."""
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    m = re.search(rb"^[ \t]*MOTION[ \t\r]*$", raw, re.MULTILINE | re.IGNORECASE)
    head_end = m.end() if m else len(raw)
    try:
        head = raw[:head_end].decode("utf-8")
    except UnicodeDecodeError as exc:
        bad_line = raw[: exc.start].count(b"\n") + 1
        raise BVHParseError("expected UTF-8 text, got undecodable bytes", spath, bad_line) from None
    lines = head.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    nodes, motion_idx = _parse_hierarchy(lines, spath)
    skel_file = _skeleton_from_nodes(nodes, spath)

    # Frames: and Frame Time: are the next two non-blank lines after MOTION.
    nl = raw.find(b"\n", head_end)
    pos = len(raw) if nl < 0 else nl + 1  # start of the line after MOTION
    lineno = motion_idx + 1
    header_vals = []
    for regex, what in ((_FRAMES_RE, "Frames"), (_FTIME_RE, "Frame Time")):
        while True:
            nl = raw.find(b"\n", pos)
            if nl < 0 and pos >= len(raw):
                raise BVHParseError(
                    f"expected '{what}:', reached the end of the file", spath, lineno
                )
            line_end = len(raw) if nl < 0 else nl
            line = raw[pos:line_end].rstrip(b"\r")
            pos = line_end + 1
            lineno += 1
            if line.strip():
                break
        header_vals.append(_header_value(line, regex, what, spath, lineno))
    try:
        declared = int(header_vals[0])
    except ValueError:
        declared = -1
    if declared < 0:
        raise BVHParseError(
            "Frames: expected a non-negative whole number, got "
            f"{header_vals[0].decode(errors='replace')!r}",
            spath,
            lineno - 1,
        )
    try:
        frame_time = float(header_vals[1])
    except ValueError:
        frame_time = float("nan")
    if problem := frame_time_problem(frame_time):
        raise BVHParseError(
            f"Frame Time: {problem}, got {header_vals[1].decode(errors='replace')!r}",
            spath,
            lineno,
        )
    del head, lines  # the header is parsed; the text is held once, as `raw`
    n_ch = skel_file.n_channels
    values, whole = None, fh is None
    if not whole:  # a big file: its rows parsed in blocks, the text never held whole
        values = rows_in_blocks(fh, raw[pos:], n_ch, declared)
        if values is None:  # a bad row: the whole text, to name its line
            raw, whole = whole_text(fh), True
    if values is None:
        values = _parse_motion_block(raw, n_ch, lineno + 1, spath, start=pos, rows=declared)
    text: bytes | Callable[[], bytes] = raw if whole else (lambda: whole_text(fh))  # bad lines
    _check_motion_bounds(skel_file, values, text, lineno + 1, spath, start=pos)
    del raw, text  # parsed: drop the text before building the motion
    if n_ch == 0:
        values = np.zeros((declared, 0))
    found = values.shape[0]
    notes: list[str] = []
    if found != declared:
        msg = f"{spath}: Frames: declares {declared} frames, found {found} complete rows"
        if strict:
            raise BVHParseError(
                f"Frames: declares {declared} frames, found {found} complete rows", spath, None
            )
        warnings.warn(msg + f"; using the {found} rows present", FrameCountWarning, stacklevel=2)
        notes.append(msg)

    unit_name, scale = unit_and_scale(unit, scale, lambda: _body_extent(skel_file, values))
    skel = skel_file.scaled(scale)
    return motion_from_channels(
        skel, values, frame_time, scale=scale, unit=unit_name, source=spath, warnings=tuple(notes)
    )
