"""The word-arithmetic decimal parser: the floats `float` gives, or None (then np.loadtxt)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from conftest import SAMPLES, all_shared_bvh, shared

import romkit.io.bvh_rows as bvh_rows
import romkit.io.decimals as decimals
from romkit.errors import FrameCountWarning
from romkit.io.bvh import read_bvh
from romkit.io.decimals import values_from_decimal_text


def _floats(text: bytes, n_columns: int) -> np.ndarray:
    """The reference: Python's `float` of every token (correctly rounded by definition)."""
    return np.array([float(t) for t in text.split()]).reshape(-1, n_columns)


def _random_tokens(rng: np.random.Generator, n: int) -> list[str]:
    """Plain decimals of every shape the grammar allows, up to 16 bytes."""
    out = []
    for _ in range(n):
        sign = rng.choice(["", "", "-", "+"])
        n_int = int(rng.integers(0, 9))
        n_frac = int(rng.integers(0, 9))
        whole = "".join(rng.choice(list("0123456789"), n_int))
        frac = "".join(rng.choice(list("0123456789"), n_frac))
        form = rng.integers(3)  # "a.b", "a" or "a." (".b" when there is no whole part)
        if not whole and not frac:
            whole = str(rng.integers(10))
        if form == 0 or not whole:
            tok = f"{whole}.{frac}" if frac or whole else whole
        elif form == 1:
            tok = whole + frac
        else:
            tok = whole + "."
        out.append((sign + tok)[:16])
    # 16 digits reach 2**53 (not exact in float64: np.loadtxt's job, test_edge_tokens)
    return [t for t in out if any(c.isdigit() for c in t) and sum(c.isdigit() for c in t) < 16]


def test_random_decimals_equal_float_bit_for_bit():
    rng = np.random.default_rng(7)
    toks = _random_tokens(rng, 60_000)
    toks = toks[: len(toks) // 6 * 6]
    seps = rng.choice([" ", "  ", "\t", " \t "], len(toks))
    lines = [
        "".join(f"{t}{s}" for t, s in zip(toks[i : i + 6], seps[i : i + 6], strict=True))
        for i in range(0, len(toks), 6)
    ]
    text = ("\n".join(lines) + "\n").encode()
    got = values_from_decimal_text(text, 6)
    want = _floats(text, 6)
    assert got is not None and got.shape == want.shape == (len(toks) // 6, 6)
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(np.signbit(got), np.signbit(want))  # -0.0 stays -0.0


@pytest.mark.parametrize(
    "tok",
    [
        "0",
        "-0",
        "-0.000",
        "+5",
        "5.",
        "-5.",
        ".5",
        "-.5",
        "007.50",
        "123456789.1234567",
        "0.00000000000001",
        "9007199254740991",
        "-900719925474099.1",
        "1234567890123456",
    ],
)
def test_edge_tokens(tok):
    text = f"{tok} 1\n".encode()
    got = values_from_decimal_text(text, 2)
    digits = int(tok.replace(".", "").replace("-", "").replace("+", ""))
    if digits >= 2**53 or len(tok) > 16:
        assert got is None  # longer than 16 bytes or not exact in float64: np.loadtxt's job
        return
    assert got is not None
    assert got[0, 0] == float(tok) and np.signbit(got[0, 0]) == np.signbit(float(tok))


@pytest.mark.parametrize(
    "text",
    [
        b"1e5 1\n",
        b"nan 1\n",
        b"inf 1\n",
        b"1.2.3 1\n",
        b"--1 1\n",
        b"+-1 1\n",
        b"- 1\n",
        b". 1\n",
        b"-. 1\n",
        b"1-2 1\n",
        b"0x10 1\n",
        b"1,5 1\n",
        b"1/2 1\n",
        b"12345678901234567 1\n",
        b"9007199254740993 1\n",
        b"1\x0c 1\n",
        b"1 1\r2 2\n",
        b"1\x00 1\n",
        b"1\xc3\xa9 1\n",
        b"1 2 3\n",
        b"1\n",
        b"1 2\n1 2 3\n",
    ],
)
def test_anything_else_is_left_to_loadtxt(text):
    assert values_from_decimal_text(text, 2) is None


def test_layout_chunks_and_row_hints(monkeypatch):
    text = b"\n\n1 2\r\n\t-3.5  4.\r\n\n5 6"  # blank lines, CRLF, tabs, no final newline
    want = np.array([[1, 2], [-3.5, 4], [5, 6]])
    for hint in (0, 2, 3, 10**15):  # fewer, as many or (hostile) far more rows than found
        np.testing.assert_array_equal(values_from_decimal_text(text, 2, rows=hint), want)
    np.testing.assert_array_equal(values_from_decimal_text(b"x\n" + text, 2, start=2), want)
    assert values_from_decimal_text(b"\n \n", 2).shape == (0, 2)
    with pytest.raises(ValueError, match="n_columns"):
        values_from_decimal_text(text, 0)
    big = (SAMPLES / "reach.bvh").read_bytes()
    start = big.index(b"\n", big.index(b"Frame Time")) + 1
    n = len(big[start:].split(b"\n")[0].split())
    whole = values_from_decimal_text(big, n, start=start)
    monkeypatch.setattr(decimals, "CHUNK", 50)  # lines longer than a chunk, cut anywhere
    np.testing.assert_array_equal(values_from_decimal_text(big, n, start=start), whole)
    np.testing.assert_array_equal(whole, _floats(big[start:], n))


@pytest.mark.parametrize("name", [p for p in all_shared_bvh() if not p.startswith("edgecases")])
def test_real_takes_parse_as_float_does(name):
    raw = shared(name).read_bytes()
    start = raw.index(b"\n", raw.index(b"Frame Time")) + 1
    n = len(raw[start:].split(b"\n", 1)[0].split())
    got = values_from_decimal_text(raw, n, start=start)
    assert got is not None, "the real takes are plain decimals"
    np.testing.assert_array_equal(got, _floats(raw[start:], n))


def test_read_bvh_same_motion_without_the_fast_path(monkeypatch):
    path = shared("cmu/01_01.bvh")
    fast = read_bvh(path)
    monkeypatch.setattr(bvh_rows, "values_from_decimal_text", lambda *a, **k: None)
    slow = read_bvh(path)
    np.testing.assert_array_equal(fast.quaternions, slow.quaternions)
    np.testing.assert_array_equal(fast.translations, slow.translations)


def test_hostile_frame_count_allocates_nothing_big(tmp_path):
    text = (SAMPLES / "reach.bvh").read_text()
    at = text.index("Frames:")
    end = text.index("\n", at)
    path = tmp_path / "huge.bvh"
    path.write_text(text[:at] + "Frames: 999999999999999" + text[end:])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        m = read_bvh(path)
    assert m.n_frames == read_bvh(SAMPLES / "reach.bvh").n_frames
    assert any(issubclass(w.category, FrameCountWarning) for w in caught)


def test_mutated_text_is_parsed_right_or_refused():
    # Random byte edits of a real motion block: the fast path either refuses the text
    # (None: np.loadtxt then parses or reports it) or returns exactly what a line-by-line
    # `float` parse gives; it never returns a wrong value or a wrong row.
    raw = (SAMPLES / "reach.bvh").read_bytes()
    start = raw.index(b"\n", raw.index(b"Frame Time")) + 1
    lines = raw[start:].split(b"\n")[:6]
    block = b"\n".join(lines) + b"\n"
    n = len(lines[0].split())
    rng = np.random.default_rng(3)
    alphabet = list(b"0123456789.-+ \t\n\r") + [0, 11, 12, 44, 47, 95, 101, 69, 97, 255]
    accepted = 0
    for _ in range(3000):
        text = bytearray(block)
        for _ in range(int(rng.integers(1, 4))):
            at = int(rng.integers(len(text)))
            op, byte = rng.integers(3), int(rng.choice(alphabet))
            if op == 0:
                text[at] = byte
            elif op == 1:
                text.insert(at, byte)
            else:
                del text[at]
        got = values_from_decimal_text(bytes(text), n)
        if got is None:
            continue
        accepted += 1
        rows = [ln.split() for ln in bytes(text).split(b"\n") if ln.split()]
        assert all(len(r) == n for r in rows), bytes(text)
        want = np.array([[float(t) for t in r] for r in rows]).reshape(-1, n)
        np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(np.signbit(got), np.signbit(want))
    assert 300 < accepted < 3000  # both branches are exercised
