"""The ``:bonedata`` section of an ASF file: bone blocks, read and then checked."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from romkit.errors import ASFParseError
from romkit.io.asf_lines import Line, LineCursor, axis_order, dof_names, number, numbers
from romkit.io.asf_skeleton import ALL_DOFS, ROT_DOFS, TRANS_DOFS, ASFBone

__all__ = ["BoneDraft", "finish_bones", "parse_bonedata"]

_LIMIT_RE = re.compile(r"\(\s*([^\s()]+)\s+([^\s()]+)\s*\)")


@dataclass
class BoneDraft:
    """A bone block as written, before its checks."""

    line: int
    name: str | None = None
    id: int | None = None
    direction: np.ndarray | None = None
    length: float | None = None
    axis: np.ndarray | None = None
    axis_order: str | None = None
    dof: tuple[str, ...] = ()
    dof_line: int = 0
    limits: list[tuple[str, str, int]] = field(default_factory=list)
    limits_line: int = 0
    end_line: int = 0
    name_line: int = 0


def parse_bonedata(cur: LineCursor) -> list[BoneDraft]:
    """The bone blocks of a ``:bonedata`` section, up to the next section keyword."""
    drafts: list[BoneDraft] = []
    bone: BoneDraft | None = None
    last_key: str | None = None
    for line in cur.section_lines():
        if bone is None:
            if line.key != "begin":
                raise cur.error(
                    f"expected 'begin' to open a bone block, got {line.text[:40]!r}", line.ln
                )
            bone = BoneDraft(line.ln)
            last_key = None
        elif line.key == "end":
            bone.end_line = line.ln
            drafts.append(bone)
            bone = None
        elif line.key == "begin":
            raise cur.error(
                f"expected 'end' to close the bone block begun on line {bone.line}, "
                "got another 'begin'",
                line.ln,
            )
        elif line.head.startswith("(") and last_key == "limits":
            bone.limits += _limit_pairs(line.text, cur.path, line.ln)
        else:
            last_key = line.key
            _bone_line(cur, bone, line)
    if bone is not None:
        raise cur.unclosed(f"the bone block begun on line {bone.line}")
    return drafts


def _bone_line(cur: LineCursor, d: BoneDraft, line: Line) -> None:
    """One ``key values`` line inside a bone block."""
    key, tokens, ln, path = line.key, line.tokens, line.ln, cur.path
    if key == "name":
        if len(tokens) != 2:
            raise cur.error(f"name: expected one bone name, got {line.rest or 'nothing'!r}", ln)
        d.name = tokens[1]
        d.name_line = ln
    elif key == "id":
        d.id = int(numbers(tokens[1:], 1, "id", path, ln)[0])
    elif key == "direction":
        d.direction = numbers(tokens[1:], 3, "direction", path, ln)
    elif key == "length":
        d.length = float(numbers(tokens[1:], 1, "length", path, ln)[0])
        if d.length < 0:
            raise cur.error(f"length: expected a non-negative number, got {tokens[1]!r}", ln)
    elif key == "axis":
        if len(tokens) != 5:
            raise cur.error(
                "axis: expected 3 angles and an axis order such as "
                f"'0 0 20 XYZ', got {line.rest or 'nothing'!r}",
                ln,
            )
        d.axis = numbers(tokens[1:4], 3, "axis", path, ln)
        d.axis_order = axis_order(tokens[4], "axis", path, ln)
    elif key == "dof":
        d.dof = dof_names(line, ALL_DOFS, "dof", "rx ry rz tx ty tz l", path)
        d.dof_line = ln
    elif key == "limits":
        d.limits_line = ln
        d.limits += _limit_pairs(line.text[len(line.head) :], path, ln)
    # Other keys (bodymass, cofmass, ...) carry nothing romkit uses.


def _limit_pairs(text: str, path: str, ln: int) -> list[tuple[str, str, int]]:
    s = text.strip()
    pairs = [(m.group(1), m.group(2), ln) for m in _LIMIT_RE.finditer(s)]
    rest = _LIMIT_RE.sub("", s).strip()
    if rest or not pairs:
        raise ASFParseError(
            f"limits: expected '(min max)' pairs, got {s[:40] or 'nothing'!r}", path, ln
        )
    return pairs


def finish_bones(drafts: list[BoneDraft], ang: float, path: str) -> dict[str, ASFBone]:
    """The bones by name, checked; `ang` is degrees per ASF angle unit."""
    bones: dict[str, ASFBone] = {}
    for d in drafts:
        b = _finish_bone(d, ang, path)
        if b.name == "root":
            raise ASFParseError("expected no bone named 'root' (it is the root)", path, d.name_line)
        if b.name in bones:
            raise ASFParseError(
                f"expected unique bone names, {b.name!r} is also declared in the block "
                f"begun on line {bones[b.name].line}",
                path,
                d.name_line,
            )
        trans = [x for x in b.dof if x in TRANS_DOFS]
        if trans:
            raise ASFParseError(
                f"dof of bone {b.name!r}: translation dofs ({' '.join(trans)}) are supported "
                "only on the root",
                path,
                d.dof_line,
            )
        bones[b.name] = b
    return bones


def _finish_bone(d: BoneDraft, ang: float, path: str) -> ASFBone:
    for key, val in (
        ("name", d.name),
        ("direction", d.direction),
        ("length", d.length),
        ("axis", d.axis),
    ):
        if val is None:
            what = f"bone {d.name!r}" if d.name else "bone block"
            raise ASFParseError(
                f"{what} (begun on line {d.line}): expected a '{key}' line before 'end'",
                path,
                d.end_line,
            )
    # every required key was checked present above
    assert d.name is not None and d.direction is not None and d.length is not None
    assert d.axis is not None and d.axis_order is not None
    return ASFBone(
        d.name,
        d.id,
        d.direction,
        float(d.length),
        d.axis * ang,
        d.axis_order,
        d.dof,
        _bone_limits(d, ang, path),
        d.line,
    )


def _bone_limits(d: BoneDraft, ang: float, path: str) -> np.ndarray:
    """``(min, max)`` of each dof: degrees for rotations, file units otherwise."""
    limits = np.tile([-np.inf, np.inf], (len(d.dof), 1))
    if not d.limits:
        return limits
    if len(d.limits) != len(d.dof):
        raise ASFParseError(
            f"limits of bone {d.name!r}: expected {len(d.dof)} (min max) pairs, one per "
            f"dof, found {len(d.limits)}",
            path,
            d.limits_line,
        )
    for k, (lo, hi, ln) in enumerate(d.limits):
        f = ang if d.dof[k] in ROT_DOFS else 1.0
        limits[k] = (
            number(lo, "limits", path, ln, finite=False) * f,
            number(hi, "limits", path, ln, finite=False) * f,
        )
        if math.isnan(limits[k, 0]) or math.isnan(limits[k, 1]):
            raise ASFParseError("limits: expected numbers, got 'nan'", path, ln)
    return limits
