"""Property-based fuzzing: mutated BVH files load or raise BVHParseError, nothing else."""

from __future__ import annotations

import tempfile
import warnings
from pathlib import Path

import numpy as np
from conftest import SAMPLES
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from romkit.errors import BVHParseError
from romkit.io import read_bvh, write_bvh
from romkit.skeleton import forward_kinematics


def _base_text() -> bytes:
    """A small valid file: the first 3 frames of the sample take."""
    m = read_bvh(SAMPLES / "reach.bvh")[:3]
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "b.bvh"
        write_bvh(m, p)
        return p.read_bytes()


BASE_BYTES = _base_text()
BASE_LINES = BASE_BYTES.split(b"\n")

NASTY = [
    b"",
    b"{",
    b"}",
    b"nan",
    b"inf",
    b"-",
    b"1e999",
    b"-1e999",
    b"1e-400",
    b"0x1f",
    b"1,5",
    b"ROOT",
    b"JOINT",
    b"JOINT X",
    b"End",
    b"End Site",
    b"Site",
    b"OFFSET",
    b"CHANNELS",
    b"CHANNELS 7",
    b"CHANNELS -1",
    b"MOTION",
    b"HIERARCHY",
    b"Frames:",
    b"Frames: -3",
    b"Frames: 99999999999999999999",
    b"Frame Time: 0",
    b"Frame Time: -1",
    b"Xrotation",
    b"xposition",
    b"\xff\xfe",
    b"\x00",
    b"\t",
    b"\r",
    b"3",
    b"-0",
    b"1.5e-05",
    b"\xef\xbb\xbf",
]

mutation = st.one_of(
    st.tuples(st.just("delete_token"), st.integers(0, 10**6)),
    st.tuples(st.just("duplicate_token"), st.integers(0, 10**6)),
    st.tuples(st.just("alter_token"), st.integers(0, 10**6), st.sampled_from(NASTY)),
    st.tuples(st.just("alter_random"), st.integers(0, 10**6), st.binary(max_size=6)),
    st.tuples(st.just("delete_line"), st.integers(0, 10**6)),
    st.tuples(st.just("duplicate_line"), st.integers(0, 10**6)),
    st.tuples(st.just("swap_lines"), st.integers(0, 10**6), st.integers(0, 10**6)),
)


def mutate(lines: list[bytes], op: tuple) -> list[bytes]:
    lines = list(lines)
    kind = op[0]
    if kind in ("delete_line", "duplicate_line", "swap_lines"):
        i = op[1] % len(lines)
        if kind == "delete_line":
            del lines[i]
        elif kind == "duplicate_line":
            lines.insert(i, lines[i])
        else:
            j = op[2] % len(lines)
            lines[i], lines[j] = lines[j], lines[i]
        return lines or [b""]
    spots = [(li, ti) for li, ln in enumerate(lines) for ti in range(len(ln.split()))]
    if not spots:
        return lines
    li, ti = spots[op[1] % len(spots)]
    toks = lines[li].split()
    if kind == "delete_token":
        del toks[ti]
    elif kind == "duplicate_token":
        toks.insert(ti, toks[ti])
    else:
        toks[ti] = op[2]
    lines[li] = b" ".join(toks)
    return lines


@settings(
    max_examples=400,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(st.lists(mutation, min_size=1, max_size=4))
def test_mutated_file_loads_or_raises_parse_error(tmp_path_factory, ops):
    lines = BASE_LINES
    for op in ops:
        lines = mutate(lines, op)
    path = tmp_path_factory.mktemp("fuzz") / "m.bvh"
    path.write_bytes(b"\n".join(lines))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            m = read_bvh(path)
        except BVHParseError as exc:
            assert str(path) in str(exc)
            return
    # Whatever loaded is a usable motion.
    p = forward_kinematics(m).positions
    assert p.shape == (m.n_frames, m.n_joints, 3)
    assert np.isfinite(p).all()


def test_base_is_valid():
    m = read_bvh_bytes(BASE_BYTES)
    assert m.n_frames == 3


def read_bvh_bytes(data: bytes):
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "x.bvh"
        p.write_bytes(data)
        return read_bvh(p)
