"""BVH reader, the HIERARCHY section: joints, offsets and channels, parsed line by line.

`romkit.io.bvh` reads the MOTION block and puts the take together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romkit.errors import BVHParseError
from romkit.io.bounds import MAX_MAGNITUDE
from romkit.io.hierarchy import CHANNEL_NAMES, Skeleton

__all__: list[str] = []  # used by romkit.io.bvh

_CHANNEL_LOOKUP = {c.lower(): c for c in CHANNEL_NAMES}


@dataclass
class _Node:
    name: str
    parent: int
    line: int
    offset: list[float] | None = None
    channels: tuple[str, ...] = ()
    end_site: bool = False


def _floats(tokens: list[str], n: int, what: str, path: str, line: int) -> list[float]:
    if len(tokens) != n:
        raise BVHParseError(f"{what}: expected {n} numbers, found {len(tokens)}", path, line)
    try:
        vals = [float(t) for t in tokens]
    except ValueError:
        raise BVHParseError(
            f"{what}: expected {n} numbers, got {' '.join(tokens)!r}", path, line
        ) from None
    if not all(np.isfinite(vals)):
        raise BVHParseError(
            f"{what}: expected finite numbers, got {' '.join(tokens)!r}", path, line
        )
    if max(abs(v) for v in vals) > MAX_MAGNITUDE:
        raise BVHParseError(
            f"{what}: expected magnitudes <= {MAX_MAGNITUDE:g}, got {' '.join(tokens)!r}",
            path,
            line,
        )
    return vals


def _parse_hierarchy(lines: list[str], path: str) -> tuple[list[_Node], int]:
    """Parse from HIERARCHY to MOTION. Returns the nodes and the MOTION line index."""
    i = 0
    n = len(lines)
    while i < n and not lines[i].strip():
        i += 1
    if i == n or lines[i].split()[0].upper() != "HIERARCHY":
        got = lines[i].strip()[:40] if i < n else "end of file"
        raise BVHParseError(f"expected 'HIERARCHY', got {got!r}", path, i + 1 if i < n else None)
    i += 1
    nodes: list[_Node] = []
    stack: list[int] = []  # indices into nodes of the open blocks
    pending: int | None = None  # a node declared, waiting for its '{'

    def open_block(lineno: int) -> None:
        nonlocal pending
        if pending is None:
            raise BVHParseError("expected ROOT, JOINT or End Site before '{'", path, lineno)
        stack.append(pending)
        pending = None

    while i < n:
        raw = lines[i]
        lineno = i + 1
        i += 1
        text = raw.strip()
        if not text:
            continue
        tokens = text.split()
        kw = tokens[0].upper()
        if pending is not None and kw != "{":
            raise BVHParseError(
                f"expected '{{' after {nodes[pending].name!r}, got {text[:40]!r}", path, lineno
            )
        if kw in ("ROOT", "JOINT"):
            name = text[len(tokens[0]) :].strip()
            opens = name.endswith("{")
            if opens:
                name = name[:-1].strip()
            if not name:
                raise BVHParseError(f"expected a joint name after {tokens[0]}", path, lineno)
            if kw == "ROOT" and stack:
                raise BVHParseError(
                    f"expected ROOT only at the top level, got it inside {nodes[stack[-1]].name!r}",
                    path,
                    lineno,
                )
            if kw == "JOINT" and not stack:
                raise BVHParseError("expected JOINT inside a ROOT block", path, lineno)
            parent = stack[-1] if stack else -1
            if parent >= 0 and nodes[parent].end_site:
                raise BVHParseError("expected no JOINT inside an End Site", path, lineno)
            nodes.append(_Node(name, parent, lineno))
            pending = len(nodes) - 1
            if opens:
                open_block(lineno)
        elif kw == "END":
            if len(tokens) < 2 or tokens[1].upper().rstrip("{") != "SITE":
                raise BVHParseError(f"expected 'End Site', got {text[:40]!r}", path, lineno)
            if not stack or nodes[stack[-1]].end_site:
                raise BVHParseError("expected End Site inside a joint block", path, lineno)
            nodes.append(_Node("End Site", stack[-1], lineno, end_site=True))
            pending = len(nodes) - 1
            if text.endswith("{"):
                open_block(lineno)
        elif text == "{":
            open_block(lineno)
        elif text == "}":
            if not stack:
                raise BVHParseError("unbalanced '}': no block is open", path, lineno)
            node = nodes[stack.pop()]
            if node.offset is None:
                raise BVHParseError(f"expected an OFFSET in {node.name!r}", path, node.line)
        elif kw == "OFFSET":
            if not stack:
                raise BVHParseError("expected OFFSET inside a block", path, lineno)
            node = nodes[stack[-1]]
            if node.offset is not None:
                raise BVHParseError(f"expected one OFFSET in {node.name!r}, got two", path, lineno)
            node.offset = _floats(tokens[1:], 3, "OFFSET", path, lineno)
        elif kw == "CHANNELS":
            if not stack or nodes[stack[-1]].end_site:
                raise BVHParseError("expected CHANNELS inside a joint block", path, lineno)
            node = nodes[stack[-1]]
            if node.channels:
                raise BVHParseError(
                    f"expected one CHANNELS line in {node.name!r}, got two", path, lineno
                )
            try:
                count = int(tokens[1]) if len(tokens) > 1 else -1
            except ValueError:
                count = -1
            if count < 0 or count > 6:
                raise BVHParseError(
                    "CHANNELS: expected a channel count from 0 to 6, got "
                    f"{tokens[1] if len(tokens) > 1 else 'nothing'!r}",
                    path,
                    lineno,
                )
            names = tokens[2:]
            if len(names) != count:
                raise BVHParseError(
                    f"CHANNELS: expected {count} channel names, found {len(names)}", path, lineno
                )
            canon = []
            for c in names:
                cc = _CHANNEL_LOOKUP.get(c.lower())
                if cc is None:
                    raise BVHParseError(
                        f"CHANNELS: expected names from {', '.join(CHANNEL_NAMES)} "
                        f"(any case), got {c!r}",
                        path,
                        lineno,
                    )
                if cc in canon:
                    raise BVHParseError(f"CHANNELS: channel {c!r} given twice", path, lineno)
                canon.append(cc)
            node.channels = tuple(canon)
        elif kw == "MOTION":
            if stack:
                raise BVHParseError(
                    f"expected '}}' to close {nodes[stack[-1]].name!r} before MOTION", path, lineno
                )
            if not any(not nd.end_site for nd in nodes):
                raise BVHParseError("expected at least one ROOT before MOTION", path, lineno)
            return nodes, i - 1
        else:
            raise BVHParseError(
                "expected ROOT, JOINT, End Site, OFFSET, CHANNELS, '{', '}' or MOTION, "
                f"got {text[:40]!r}",
                path,
                lineno,
            )
    if stack:
        raise BVHParseError(f"unexpected end of file inside {nodes[stack[-1]].name!r}", path, n)
    raise BVHParseError("expected a MOTION section, reached the end of the file", path, n)


def _skeleton_from_nodes(nodes: list[_Node], path: str) -> Skeleton:
    joint_index: dict[int, int] = {}
    names: list[str] = []
    parents: list[int] = []
    offsets: list[np.ndarray] = []
    channels: list[tuple[str, ...]] = []
    es_par, es_off = [], []
    seen: dict[str, int] = {}
    for k, nd in enumerate(nodes):
        if nd.end_site:
            es_par.append(joint_index[nd.parent])
            es_off.append(nd.offset)
            continue
        if nd.name in seen:
            raise BVHParseError(
                f"expected unique joint names, {nd.name!r} is also declared on line "
                f"{seen[nd.name]}",
                path,
                nd.line,
            )
        seen[nd.name] = nd.line
        joint_index[k] = len(names)
        names.append(nd.name)
        parents.append(-1 if nd.parent < 0 else joint_index[nd.parent])
        offsets.append(np.asarray(nd.offset, dtype=float))  # checked present when parsed
        channels.append(nd.channels)
    return Skeleton(
        tuple(names),
        np.array(parents, dtype=np.intp),
        np.array(offsets, dtype=float).reshape(-1, 3),
        tuple(channels),
        np.array(es_par, dtype=np.intp),
        np.array(es_off, dtype=float).reshape(-1, 3),
    )
