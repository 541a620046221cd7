"""Parsing of Acclaim AMC motion files, and their rotations and root translations.

`parse_amc` reads the dof values of every joint of an `ASFSkeleton`;
`local_quaternions` and `root_translations` turn them into the arrays of a
`Motion` (see `romkit.io.asf` for the conventions).
"""

from __future__ import annotations

import math

import numpy as np

from romkit.errors import ASFParseError
from romkit.io.asf_lines import read_lines, strip_comment
from romkit.io.asf_skeleton import ROT_DOFS, TRANS_DOFS, ASFSkeleton, fixed_axis_quat
from romkit.io.bounds import MAX_ANGLE_DEG, MAX_MAGNITUDE, check_magnitudes
from romkit.io.rotations import quat_multiply

__all__ = ["local_quaternions", "parse_amc", "root_translations"]


class _AMCScan:
    """The state of one pass over the lines of an AMC file."""

    def __init__(self, path: str, asf: ASFSkeleton) -> None:
        self.path = path
        self.asf_path = asf.path
        self.asf_angle = asf.angle_unit
        self.names = asf._joint_names()
        self.dofs = asf._joint_dofs()
        self.index = {nm: j for j, nm in enumerate(self.names)}
        n = len(self.names)
        self.ndof = [len(d) for d in self.dofs]
        self.tokens: list[list[str]] = [[] for _ in range(n)]
        self.rows: list[list[int]] = [[] for _ in range(n)]  # file line of each row
        self.last_seen = np.full(n, -1)
        self.required = np.array([k > 0 for k in self.ndof])
        self.n_required = int(self.required.sum())
        self.frame_numbers: list[int] = []
        self.frame_lines: list[int] = []
        self.count = 0  # bones with dofs given in the current frame
        self.angle: str | None = None
        self.frame = -1  # index of the current frame

    def line(self, parts: list[str], ln: int) -> None:
        """One non-blank line, split into tokens."""
        head = parts[0]
        if head.startswith(":"):
            self.keyword(head, ln)
        elif len(parts) == 1 and head.isascii() and head.isdigit():
            self.frame_number(int(head), ln)
        else:
            self.bone_line(head, parts[1:], ln)

    def keyword(self, head: str, ln: int) -> None:
        if self.frame >= 0:
            raise ASFParseError(
                f"expected a frame number or bone line, got keyword {head!r} after the first frame",
                self.path,
                ln,
            )
        kw = head.upper()
        if kw == ":DEGREES":
            self.angle = "deg"
        elif kw == ":RADIANS":
            self.angle = "rad"

    def frame_number(self, num: int, ln: int) -> None:
        if self.frame_numbers and num != self.frame_numbers[-1] + 1:
            raise ASFParseError(
                f"expected frame number {self.frame_numbers[-1] + 1}, got {num}", self.path, ln
            )
        self.check_complete()
        self.frame += 1
        self.count = 0
        self.frame_numbers.append(num)
        self.frame_lines.append(ln)

    def bone_line(self, head: str, vals: list[str], ln: int) -> None:
        j = self.index.get(head)
        if j is None:
            raise ASFParseError(
                f"expected a frame number or a bone of the ASF ({self.asf_path}), "
                f"got unknown {head!r}",
                self.path,
                ln,
            )
        if self.frame < 0:
            raise ASFParseError(
                f"expected a frame number before the first bone line, got {head!r}", self.path, ln
            )
        if len(vals) != self.ndof[j]:
            raise ASFParseError(
                f"bone {head!r}: expected {self.ndof[j]} values for its dofs "
                f"({' '.join(self.dofs[j]) or 'none'}), found {len(vals)}",
                self.path,
                ln,
            )
        if self.last_seen[j] == self.frame:
            raise ASFParseError(
                f"frame {self.frame_numbers[-1]}: bone {head!r} is given twice", self.path, ln
            )
        self.last_seen[j] = self.frame
        if self.ndof[j]:
            self.count += 1
            self.tokens[j].extend(vals)
            self.rows[j].append(ln)

    def check_complete(self) -> None:
        """Raise unless the current frame gave every bone with dofs."""
        if self.frame >= 0 and self.count != self.n_required:
            missing = [
                nm
                for j, nm in enumerate(self.names)
                if self.required[j] and self.last_seen[j] != self.frame
            ]
            raise ASFParseError(
                f"frame {self.frame_numbers[-1]}: expected a line for every bone with dofs, "
                f"found none for {', '.join(repr(m) for m in missing[:5])}"
                + (f" and {len(missing) - 5} more" if len(missing) > 5 else ""),
                self.path,
                self.frame_lines[-1],
            )

    def values(self, j: int) -> np.ndarray:
        """The values of joint `j`, shape (n_frames, n_dof), checked to be finite."""
        nd, toks = self.ndof[j], self.tokens[j]
        if not nd:
            return np.zeros((len(self.frame_numbers), 0))
        try:
            a = np.array(toks, dtype=float)
        except ValueError:
            a = None
        bad = None
        if a is None:
            for k, t in enumerate(toks):
                try:
                    float(t)
                except ValueError:
                    bad = (k, f"expected a number, got {t!r}")
                    break
        else:
            fin = np.isfinite(a)
            if not fin.all():
                k = int(np.flatnonzero(~fin)[0])
                bad = (k, f"expected a finite number, got {toks[k]!r}")
        if bad is not None:
            k, msg = bad
            raise ASFParseError(f"bone {self.names[j]!r}: {msg}", self.path, self.rows[j][k // nd])
        assert a is not None  # a non-numeric token set `bad` above
        a = a.reshape(-1, nd)
        self._check_bounds(j, a)
        return a

    def _check_bounds(self, j: int, a: np.ndarray) -> None:
        """Rotations within `MAX_ANGLE_DEG`, other dofs within `MAX_MAGNITUDE`."""
        deg = (self.angle or self.asf_angle) == "deg"
        rot_limit = MAX_ANGLE_DEG if deg else math.radians(MAX_ANGLE_DEG)
        dofs = self.dofs[j]
        limits = np.array([rot_limit if d in ROT_DOFS else MAX_MAGNITUDE for d in dofs])
        unit = "degrees" if deg else "radians"

        def what(k: int) -> str:
            kind = f" ({unit})" if dofs[k] in ROT_DOFS else ""
            return f"bone {self.names[j]!r}: {dofs[k]}{kind}"

        def raise_at(row: int, message: str) -> ASFParseError:
            return ASFParseError(message, self.path, self.rows[j][row])

        check_magnitudes(a, limits, what, raise_at)


def parse_amc(path: str, asf: ASFSkeleton) -> tuple[list[np.ndarray], np.ndarray, str | None, int]:
    """Values of each joint's dofs, shape (n_frames, n_dof), and frame numbers.

    Returns the per-joint arrays (joint 0 is root), the frame numbers, the
    angle keyword (``"deg"``, ``"rad"`` or None) and the number of lines.
    """
    lines = read_lines(path)
    scan = _AMCScan(path, asf)
    for i, raw in enumerate(lines):
        parts = strip_comment(raw).split()
        if parts:
            scan.line(parts, i + 1)
    scan.check_complete()
    arrays = [scan.values(j) for j in range(len(scan.names))]
    return arrays, np.array(scan.frame_numbers, dtype=np.intp), scan.angle, len(lines)


def local_quaternions(
    asf: ASFSkeleton,
    values: list[np.ndarray],
    pre: np.ndarray,
    post: np.ndarray,
    degrees: bool,
    amc_path: str,
) -> tuple[np.ndarray, list[str]]:
    """Local quaternions ``pre @ M @ post`` of every frame and joint (w >= 0).

    Also returns the notes on nonzero ``l`` (bone length) dof values, which are ignored.
    """
    names = asf._joint_names()
    nf = values[0].shape[0]
    quats = np.empty((nf, len(names), 4))
    notes: list[str] = []
    for j, dof in enumerate(asf._joint_dofs()):
        cols = [k for k, d in enumerate(dof) if d in ROT_DOFS]
        if cols:
            order = "".join(dof[k][1].upper() for k in cols)
            m = fixed_axis_quat(values[j][:, cols] * (1.0 if degrees else 180.0 / math.pi), order)
            q = quat_multiply(quat_multiply(pre[j], m), post[j])
        else:
            q = np.broadcast_to(quat_multiply(pre[j], post[j]), (nf, 4))
        quats[:, j] = q
        if "l" in dof and nf:
            lv = values[j][:, dof.index("l")]
            if np.any(lv != 0):
                notes.append(
                    f"{amc_path}: bone {names[j]!r} has nonzero 'l' (length) dof values "
                    f"(up to {float(np.abs(lv).max()):.6g}); they are ignored"
                )
    # Keep w >= 0 like the BVH reader's quaternions.
    quats *= np.where(quats[..., 3:] < 0, -1.0, 1.0)
    return quats, notes


def root_translations(
    asf: ASFSkeleton, values: list[np.ndarray], scale: float
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Root positions per frame, shape (n_frames, 1, 3), in metres, and ``[0]``.

    The AMC values of the root's ``TX TY TZ`` replace the matching components of
    its ``position``; (None, None) if its ``order`` has no translation.
    """
    tcols = {d: k for k, d in enumerate(asf.root_order) if d in TRANS_DOFS}
    if not tcols:
        return None, None
    nf = values[0].shape[0]
    t = np.broadcast_to(asf.root_position, (nf, 3)).copy()
    for d, k in tcols.items():
        t[:, TRANS_DOFS.index(d)] = values[0][:, k]
    return (t * scale)[:, None, :], np.array([0], dtype=np.intp)
