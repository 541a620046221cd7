"""Rows of plain decimal numbers parsed with numpy word arithmetic, correctly rounded.

The MOTION block of a BVH file is hundreds of thousands of numbers such as ``-17.3198``.
`np.loadtxt` parses them one character at a time; `values_from_decimal_text` parses
them a few vectorised passes at a time, about twice as fast, and returns the same
float64 values, bit for bit:

1. The token boundaries come from one comparison of the bytes with the space.
2. Each token, at most 16 bytes, is read right-aligned into two little-endian 64-bit
   words (a gather of unaligned words from the bytes).
3. In those words, byte-parallel ("SWAR") arithmetic finds the digits, the dot and the
   sign, checks the token's grammar (``[+-]?(digits[.digits*] | .digits)``), and
   combines the digits to the integer ``X`` they spell, the dot read as a ``0``.
4. With ``f`` digits after the dot, the mantissa is ``M = (X - R) / 10 + R`` with
   ``R = X mod 10**f``, an exact integer; the value is ``M / 10**f``. Both are exact in
   float64 when ``M < 2**53`` (checked), so the one division rounds correctly: the
   value is the float nearest the decimal, as `float` and `np.loadtxt` give.

Anything outside that grammar (an exponent, ``nan``, a 17-byte token, a stray byte, a
lone carriage return) makes the function return None, and the caller falls back to
`np.loadtxt`, which parses it or reports it. The text is parsed in chunks of whole lines
(`CHUNK` bytes), so the temporaries stay a small part of the values array.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CHUNK", "values_from_decimal_text"]

#: Bytes of whole lines parsed at a time.
CHUNK = 1 << 17
#: The longest token the fast path reads (two 64-bit words).
_WIDTH = 16

_U = np.uint64
_ONES = _U(0x0101010101010101)
_HIGH = _U(0x8080808080808080)
_LOW7 = _U(0x7F7F7F7F7F7F7F7F)
_ZEROS = _U(0x3030303030303030)  # "0" in every byte
_DOTS = _U(0x2E2E2E2E2E2E2E2E)  # "." in every byte
_UNDER_TEN = _U(0x7676767676767676)  # 0x80 - 10 in every byte
_POSITIONS = _U(0x0706050403020100)  # byte k holds k
#: _TOP[n]: a word whose n most significant bytes are 0xFF (n = 0 .. 8).
_TOP = np.array([((1 << (8 * n)) - 1) << (8 * (8 - n)) for n in range(9)], dtype=np.uint64)
_POW10_INT = 10 ** np.arange(_WIDTH, dtype=np.uint64)
_POW10 = 10.0 ** np.arange(_WIDTH)


def values_from_decimal_text(
    data: bytes, n_columns: int, *, start: int = 0, rows: int = 0
) -> np.ndarray | None:
    """The numbers of ``data[start:]``, `n_columns` per non-blank line, or None.

    Parameters
    ----------
    data : bytes
        Text of lines of numbers separated by spaces or tabs; lines end in ``\\n`` or
        ``\\r\\n``; blank lines are skipped.
    n_columns : int
        Numbers per non-blank line, at least 1.
    start : int
        Offset of the first line in `data` (the text is not copied).
    rows : int
        Rows expected (e.g. a BVH file's ``Frames:``): the array is allocated for them
        at once; more or fewer are fine.

    Returns
    -------
    ndarray, shape (n_rows, n_columns) or None
        The values, equal to `float` of each token. None if any token is not a plain
        decimal of at most 16 bytes with fewer than 2**53 as its digits, if a byte is
        neither such a token's nor a separator, or if a line does not hold `n_columns`
        numbers: the caller then parses the text another way (and reports the error).
    """
    if n_columns < 1:
        raise ValueError(f"Expected `n_columns` >= 1, got {n_columns}")
    n, pos, end = 0, start, len(data)
    rows = min(max(rows, 0), (end - pos) // (2 * n_columns) + 1)  # 2 bytes a value at least
    out = np.empty((rows, n_columns))
    extra: list[np.ndarray] = []
    while pos < end:
        cut = data.rfind(b"\n", pos, pos + CHUNK) + 1 if pos + CHUNK < end else end
        if cut <= pos:  # a line longer than CHUNK: the rest at once
            cut = end
        values = _chunk_values(np.frombuffer(data, np.uint8, cut - pos, pos), n_columns)
        if values is None:
            return None
        k = max(0, min(len(values), len(out) - n))
        out[n : n + k] = values[:k]
        if k < len(values):
            extra.append(values[k:])
        n += len(values)
        pos = cut
    if extra:
        return np.concatenate([out, *extra])
    return out if n == len(out) else out[:n].copy()  # fewer rows: do not hold the rest


def _chunk_values(b: np.ndarray, n_columns: int) -> np.ndarray | None:
    """`values_from_decimal_text` of whole lines `b` (uint8): shape (n_rows, n_columns)."""
    if not _separators_ok(b):
        return None
    starts, ends = _token_bounds(b)
    if starts.size == 0:
        return np.zeros((0, n_columns))
    if not _rows_ok(b, starts, n_columns):
        return None
    length = ends - starts
    if int(length.max()) > _WIDTH:
        return None
    first = b[starts]
    values = _token_values(*_words(b, ends), length, first)
    if values is None:
        return None
    return values.reshape(-1, n_columns)


def _separators_ok(b: np.ndarray) -> bool:
    """Whether every byte below the space is a tab, a newline or the CR of a CRLF."""
    controls = np.count_nonzero(b < 32)
    if not controls:
        return True
    tabs, newlines, crs = (np.count_nonzero(b == c) for c in (9, 10, 13))
    if controls != tabs + newlines + crs:
        return False
    return not crs or crs == np.count_nonzero((b[:-1] == 13) & (b[1:] == 10))


def _token_bounds(b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (exclusive) of each run of bytes above the space."""
    tok = b > 32
    edge = np.empty(b.size + 1, dtype=bool)
    edge[0] = tok[0]
    np.greater(tok[1:], tok[:-1], out=edge[1:-1])
    edge[-1] = False
    starts = np.flatnonzero(edge)
    edge[0] = False
    np.greater(tok[:-1], tok[1:], out=edge[1:-1])
    edge[-1] = tok[-1]
    return starts, np.flatnonzero(edge)


def _rows_ok(b: np.ndarray, starts: np.ndarray, n_columns: int) -> bool:
    """Whether every line holding tokens holds `n_columns` of them."""
    before = np.searchsorted(starts, np.flatnonzero(b == 10))  # tokens before each newline
    per_line = np.diff(before, prepend=0, append=starts.size)
    return bool(np.all((per_line == 0) | (per_line == n_columns)))


def _words(b: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The 16 bytes before each end as two little-endian words (high, low), spaces before `b`."""
    padded = np.concatenate([np.full(_WIDTH, 32, dtype=np.uint8), b])
    words: np.ndarray = np.ndarray((padded.size - 7,), dtype="<u8", buffer=padded, strides=(1,))
    return words[ends], words[ends + 8]  # padded[e : e + 16] is b[e - 16 : e]


def _count_high(x: np.ndarray) -> np.ndarray:
    """The number of bytes of each word whose top bit is set."""
    return ((x >> _U(7)) * _ONES) >> _U(56)


def _digits_of(x: np.ndarray) -> np.ndarray:
    """The number the 8 digit bytes of each word spell (first byte the most significant).

    Combines pairs, quads and octets of digits in place (`x` is overwritten).
    """
    for shift, keep in ((8, 0x00FF00FF00FF00FF), (16, 0x0000FFFF0000FFFF), (32, 0xFFFFFFFF)):
        lower = x >> _U(shift)
        x *= _U(10 ** (shift // 8))
        x += lower
        x &= _U(keep)
    return x


def _token_values(
    high: np.ndarray, low: np.ndarray, length: np.ndarray, first: np.ndarray
) -> np.ndarray | None:
    """The values of right-aligned tokens in (high, low) words, or None if one is not a decimal.

    The temporaries are a handful of arrays of one word per token, updated in place.
    """
    x = np.zeros_like(high)  # the digits' number, the dot read as a 0 (< 10**16: exact)
    n_dots, n_other, frac = np.zeros_like(high), np.zeros_like(high), np.zeros_like(high)
    for k, word in enumerate((high, low)):
        inside = _TOP[np.maximum(length - 8, 0) if k == 0 else np.minimum(length, 8)]
        t = word ^ _ZEROS  # a digit byte becomes its value; every other byte is >= 10
        other = t & _LOW7
        other += _UNDER_TEN
        other |= t
        other &= _HIGH
        other &= inside  # the token's bytes that are not digits
        dot = word ^ _DOTS
        y = dot & _LOW7
        y += _LOW7
        dot |= y
        dot |= _LOW7
        np.invert(dot, out=dot)
        dot &= inside  # exact zero-byte test: the token's dot
        del y
        n_other += _count_high(other)
        count = _count_high(dot)
        n_dots += count
        dot >>= _U(7)
        dot *= _POSITIONS
        dot >>= _U(56)
        frac += dot  # digits after the dot in its word (and the 8 of `low` if in `high`)
        if k == 0:
            count *= _U(8)
            frac += count
        del dot, count
        other >>= _U(7)
        other *= _U(0xFF)
        np.invert(other, out=other)
        t &= other
        t &= inside  # the digit bytes, every other byte 0
        del other, inside
        x *= _U(100000000)
        x += _digits_of(t)
        del t
    sign = (first == 45) | (first == 43)
    if (
        int(n_dots.max()) > 1
        or not np.array_equal(n_other, n_dots + sign)  # only a dot and a leading sign
        or bool((n_other >= length.astype(np.uint64)).any())  # no digit
    ):
        return None
    del n_other, sign
    rem = x % _POW10_INT[frac]  # the digits after the dot
    mantissa = np.where(n_dots == 1, (x - rem) // _U(10) + rem, x)  # without the dot's 0
    del x, rem
    if int(mantissa.max()) >= 1 << 53:  # not exact in float64
        return None
    values = mantissa.astype(np.float64)
    values /= _POW10[frac]
    np.negative(values, out=values, where=first == 45)
    return values
