"""A big BVH file's rows parsed in blocks: the same motion, errors and warnings as whole."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from conftest import SAMPLES, all_shared_bvh, shared

import romkit.io.bvh as bvh
import romkit.io.bvh_rows as bvh_rows
from romkit.errors import BVHParseError
from romkit.io.bvh import read_bvh

CASES = ["cmu/01_01.bvh", *(p for p in all_shared_bvh() if p.startswith(("edgecases", "fixtures")))]


def _read(path):
    """Motion (or the error) and the warnings of reading `path`."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            out = read_bvh(path)
        except BVHParseError as exc:
            out = exc
    return out, [str(w.message) for w in caught]


def _small_blocks(monkeypatch, size: int) -> list[int]:
    """Blocks of `size` bytes; the sizes of the reads of the rows."""
    monkeypatch.setattr(bvh, "READ_BLOCK", size)
    monkeypatch.setattr(bvh_rows, "READ_BLOCK", size)
    reads: list[int] = []
    real, real_fast = bvh_rows.np.loadtxt, bvh_rows.values_from_decimal_text

    def loadtxt(buf, *args, **kwargs):
        reads.append(len(buf.getbuffer()))
        return real(buf, *args, **kwargs)

    def fast(data, *args, **kwargs):
        reads.append(len(data))
        return real_fast(data, *args, **kwargs)

    monkeypatch.setattr(bvh_rows.np, "loadtxt", loadtxt)
    monkeypatch.setattr(bvh_rows, "values_from_decimal_text", fast)
    return reads


@pytest.mark.parametrize("name", CASES)
def test_rows_in_blocks_read_as_the_whole_text(monkeypatch, name):
    path = shared(name)
    ref, ref_warn = _read(path)
    reads = _small_blocks(monkeypatch, 97)  # a few lines per block, cut mid-line
    got, got_warn = _read(path)
    assert got_warn == ref_warn
    if isinstance(ref, BVHParseError):
        assert isinstance(got, BVHParseError) and str(got) == str(ref)
        return
    assert not isinstance(got, BVHParseError)
    if ref.n_frames > 3:  # the rows were parsed block by block, no block above the size
        assert len(reads) > 1 and max(reads) <= 2 * 97 + max(map(len, open(path, "rb")))
    np.testing.assert_array_equal(got.quaternions, ref.quaternions)
    np.testing.assert_array_equal(got.translations, ref.translations)
    assert (got.n_frames, got.unit, got.scale) == (ref.n_frames, ref.unit, ref.scale)


def test_bad_values_in_a_block_name_their_line(monkeypatch, tmp_path):
    lines = (SAMPLES / "reach.bvh").read_text().splitlines()
    at = next(i for i, s in enumerate(lines) if s.strip().startswith("Frame Time"))
    row = lines[at + 40].split()
    for bad, why in (("abc", "expected a number"), ("1e9", "expected a magnitude <= 1e+06")):
        changed = list(lines)
        changed[at + 40] = " ".join([bad, *row[1:]])
        path = tmp_path / f"bad_{bad}.bvh"
        path.write_text("\n".join(changed) + "\n")
        ref, _ = _read(path)
        _small_blocks(monkeypatch, 500)
        got, _ = _read(path)
        monkeypatch.undo()
        assert isinstance(ref, BVHParseError) and f"line {at + 41}" in str(ref)
        assert isinstance(got, BVHParseError) and str(got) == str(ref)
        assert why in str(got)
