"""The MOTION rows of a big BVH file, parsed a block of bytes at a time.

A 1e6-frame take is ~750 MB of text for ~750 MB of values: read whole, both are held
at once. `romkit.io.bvh.read_bvh` reads a file's header line by line (`read_header`)
and, when more than `READ_BLOCK` bytes of rows follow, parses them in blocks of whole
lines (`rows_in_blocks`) with the same parsers as a small file's, into one
array: the same values, with the text never held whole. A block that does not parse
sends the reader back to the whole text (`whole_text`), to name the bad line.
"""

from __future__ import annotations

import io
import os
import re
import warnings

import numpy as np

from romkit.io.decimals import values_from_decimal_text

__all__ = ["READ_BLOCK", "parse_rows", "read_header", "rows_in_blocks", "whole_text"]

_MOTION_RE = re.compile(rb"^(\xef\xbb\xbf)?[ \t]*MOTION[ \t\r]*$", re.IGNORECASE)
#: A BVH file with more than this many bytes of rows is parsed in blocks of this size:
#: its text is never held whole beside its values.
READ_BLOCK = 1 << 23
#: A header (HIERARCHY to Frame Time) longer than this is read with the rest of the file.
MAX_HEADER = 1 << 25


def read_header(fh) -> tuple[bytes, bool]:
    """The file's bytes up to the second non-blank line after MOTION.

    Parameters
    ----------
    fh : file object
        Opened in binary mode, at the start of the file.

    Returns
    -------
    header : bytes
        The lines read (all of them if the file has no MOTION line or its header is
        longer than `MAX_HEADER`).
    done : bool
        Whether they end with the second non-blank line after MOTION (``Frame Time:``).
    """
    parts, size, after = [], 0, -1
    for line in fh:
        parts.append(line)
        size += len(line)
        if after < 0 and _MOTION_RE.match(line):
            after = 0
        elif after >= 0 and line.strip():
            after += 1
        if after == 2 or size > MAX_HEADER:
            break
    return b"".join(parts), after == 2


def rows_in_blocks(fh, first: bytes, n_channels: int, declared: int) -> np.ndarray | None:
    """The data rows `first` + the rest of `fh`, parsed `READ_BLOCK` bytes at a time.

    Parameters
    ----------
    fh : file object
        Binary, at the bytes after `first`.
    first : bytes
        The rows' bytes already read.
    n_channels : int
        Values per row.
    declared : int
        The rows ``Frames:`` declares (the array is allocated for them; more are kept).

    Returns
    -------
    ndarray, shape (n_rows, n_channels) or None
        The values; None at the first block `np.loadtxt` refuses, or with a wrong
        column count or a non-finite value (or no channels).
    """
    if not n_channels:
        return None
    try:  # hostile `Frames:`: no more rows than the bytes left can hold (2 a value)
        left = os.fstat(fh.fileno()).st_size - fh.tell() + len(first)
        declared = min(declared, left // (2 * n_channels) + 1)
    except (AttributeError, OSError, io.UnsupportedOperation):
        pass
    out = np.empty((max(declared, 0), n_channels))
    extra: list[np.ndarray] = []
    n, carry = 0, first
    while True:
        block = fh.read(READ_BLOCK)
        data = carry + block
        cut = data.rfind(b"\n") + 1 if block else len(data)  # whole lines only
        data, carry = data[:cut], data[cut:]
        if not data.strip():  # no whole line yet (or only blank ones)
            if block:
                continue
            break
        rows = parse_rows(data, n_channels)
        if rows is None:
            return None
        if rows.size:
            k = max(0, min(rows.shape[0], out.shape[0] - n))  # rows beyond `Frames:`: extra
            out[n : n + k] = rows[:k]
            if k < rows.shape[0]:
                extra.append(rows[k:])
            n += rows.shape[0]
        if not block:
            break
    if extra:
        return np.concatenate([out, *extra])
    return out[:n]


def parse_rows(data: bytes, n_channels: int, *, start: int = 0, rows: int = 0) -> np.ndarray | None:
    """The rows of values of ``data[start:]``, or None if they do not parse.

    Plain decimals by `values_from_decimal_text`, anything else by `np.loadtxt`, the
    text read in place.

    Parameters
    ----------
    data : bytes
        Lines of values.
    n_channels : int
        Values per row, at least 1.
    start : int
        Offset of the first line in `data`.
    rows : int
        Rows expected (`Frames:`), to allocate the array at once.

    Returns
    -------
    ndarray, shape (n_rows, n_channels) or None
        The values; None when `np.loadtxt` refuses the text, a row holds another count
        of values or a value is not finite (the caller then names the bad line).
    """
    fast = values_from_decimal_text(data, n_channels, start=start, rows=rows)
    if fast is not None:
        return fast
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "input contained no data"
            buf = io.BytesIO(data)  # shares `data`'s buffer: no copy of the text
            buf.seek(start)
            values = np.loadtxt(buf, dtype=float, comments=None, ndmin=2)
    except ValueError:
        return None
    if values.size == 0:
        return values.reshape(0, n_channels)
    if values.shape[1] != n_channels or not np.isfinite(values).all():
        return None
    return values


def whole_text(fh) -> bytes:
    """The whole file's bytes, without a UTF-8 BOM.

    Parameters
    ----------
    fh : file object
        Binary.

    Returns
    -------
    bytes
    """
    fh.seek(0)
    raw = fh.read()
    return raw[3:] if raw.startswith(b"\xef\xbb\xbf") else raw
