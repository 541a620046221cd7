"""Lines and tokens of Acclaim ASF/AMC files, shared by their parsers."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from romkit.errors import ASFParseError
from romkit.io.bounds import MAX_MAGNITUDE


def read_lines(path: str) -> list[str]:
    """The lines of a text file: BOM dropped, UTF-8 or else Latin-1, any newline."""
    with open(path, "rb") as fh:
        raw = fh.read()
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")  # names are ASCII; comments may not be
    return text.replace("\r\n", "\n").replace("\r", "\n").split("\n")


def strip_comment(line: str) -> str:
    """`line` without its ``#`` comment and surrounding white space."""
    h = line.find("#")
    return (line if h < 0 else line[:h]).strip()


def number(tok: str, what: str, path: str, line: int, *, finite: bool = True) -> float:
    """`tok` as a float; `what`, `path` and `line` name it in the error."""
    try:
        v = float(tok)
    except ValueError:
        raise ASFParseError(f"{what}: expected a number, got {tok!r}", path, line) from None
    if finite and not math.isfinite(v):
        raise ASFParseError(f"{what}: expected a finite number, got {tok!r}", path, line)
    if finite and abs(v) > MAX_MAGNITUDE:
        raise ASFParseError(
            f"{what}: expected a magnitude <= {MAX_MAGNITUDE:g}, got {tok!r}", path, line
        )
    return v


def numbers(tokens: list[str], n: int, what: str, path: str, line: int) -> np.ndarray:
    """Exactly `n` finite numbers."""
    if len(tokens) != n:
        shown = " ".join(tokens) if tokens else "nothing"
        raise ASFParseError(
            f"{what}: expected {n} numbers, found {len(tokens)} ({shown!r})", path, line
        )
    return np.array([number(t, what, path, line) for t in tokens])


def axis_order(tok: str, what: str, path: str, line: int) -> str:
    """`tok` as an upper-case axis order, each of X, Y, Z once."""
    order = tok.upper()
    if len(order) != 3 or sorted(order) != ["X", "Y", "Z"]:
        raise ASFParseError(
            f"{what}: expected an axis order such as 'XYZ' (each of X, Y, Z once), got {tok!r}",
            path,
            line,
        )
    return order


def dof_names(
    line: Line, allowed: tuple[str, ...], what: str, shown: str, path: str
) -> tuple[str, ...]:
    """The tokens after the key of `line`, lower case: distinct names from `allowed`.

    `shown` spells the allowed names in the error message.
    """
    names = tuple(t.lower() for t in line.tokens[1:])
    if any(t not in allowed for t in names) or len(set(names)) != len(names):
        raise ASFParseError(
            f"{what}: expected distinct names from {shown}, got {line.rest!r}", path, line.ln
        )
    return names


@dataclass(frozen=True)
class Line:
    """One non-blank line, comment stripped."""

    ln: int  # 1-based line number
    text: str
    tokens: list[str]

    @property
    def head(self) -> str:
        return self.tokens[0]

    @property
    def key(self) -> str:
        return self.tokens[0].lower()

    @property
    def rest(self) -> str:
        """The tokens after the first, joined by spaces."""
        return " ".join(self.tokens[1:])

    @property
    def is_section(self) -> bool:
        """Whether the line opens an ASF section (``:name ...``)."""
        return self.tokens[0].startswith(":")


class LineCursor:
    """The non-blank lines of an ASF file, read front to back."""

    def __init__(self, path: str) -> None:
        lines = read_lines(path)
        self.path = path
        self.last_line = len(lines) - (lines[-1] == "")  # for errors at the end
        self._lines = [
            Line(i + 1, text, text.split())
            for i, raw in enumerate(lines)
            if (text := strip_comment(raw))
        ]
        self._pos = 0

    def peek(self) -> Line | None:
        """The next line, not consumed; None at the end of the file."""
        return self._lines[self._pos] if self._pos < len(self._lines) else None

    def next(self) -> Line | None:
        """The next line, consumed; None at the end of the file."""
        line = self.peek()
        self._pos += line is not None
        return line

    def section_lines(self) -> Iterator[Line]:
        """The lines up to the next section keyword, which is left unread."""
        while (line := self.peek()) is not None and not line.is_section:
            self._pos += 1
            yield line

    def unclosed(self, block: str) -> ASFParseError:
        """The error for `block` left open at the next section keyword or the end of the file."""
        nxt = self.peek()
        if nxt is None:
            return self.error(
                f"expected 'end' to close {block}, reached the end of the file", self.last_line
            )
        return self.error(f"expected 'end' to close {block}, got {nxt.head!r}", nxt.ln)

    def error(self, message: str, ln: int) -> ASFParseError:
        """An `ASFParseError` at line `ln` of this file."""
        return ASFParseError(message, self.path, ln)
