"""Sane bounds on the numbers of motion-capture files (see ``docs/io.md``, "Bounds").

Finite numbers that no real take holds (an OFFSET of 1e308, a rotation of a million
degrees, a frame time of a day) are errors naming the file and line, not silent
inf/NaN positions downstream. The readers call `check_magnitudes` on their parsed
values; the line of the first offending value is found only when there is one.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = [
    "MAX_ANGLE_DEG",
    "MAX_FRAME_TIME",
    "MAX_MAGNITUDE",
    "MIN_FRAME_TIME",
    "check_magnitudes",
    "frame_time_problem",
]

#: Largest magnitude of a length or translation, in the file's units (1 km in mm).
MAX_MAGNITUDE = 1e6
#: Largest magnitude of a rotation value, degrees (100 turns).
MAX_ANGLE_DEG = 36000.0
#: Shortest and longest frame time, seconds (100 kHz to one frame a minute).
MIN_FRAME_TIME = 1e-5
MAX_FRAME_TIME = 60.0


def frame_time_problem(frame_time: float) -> str | None:
    """What is wrong with a frame time in seconds, or None.

    Parameters
    ----------
    frame_time : float
        Seconds per frame.

    Returns
    -------
    str or None
        The problem (for an error message), or None if the frame time is positive
        and within `MIN_FRAME_TIME` to `MAX_FRAME_TIME`.
    """
    if not np.isfinite(frame_time) or frame_time <= 0:
        return "expected a positive number of seconds"
    if not MIN_FRAME_TIME <= frame_time <= MAX_FRAME_TIME:
        return f"expected {MIN_FRAME_TIME:g} to {MAX_FRAME_TIME:g} seconds per frame"
    return None


def check_magnitudes(
    values: np.ndarray,
    limits: np.ndarray,
    what: Callable[[int], str],
    raise_at: Callable[[int, str], Exception],
) -> None:
    """Raise at the first row with a value beyond its column's limit.

    Parameters
    ----------
    values : ndarray, shape (n_rows, n_cols)
    limits : ndarray, shape (n_cols,)
        Largest allowed magnitude of each column.
    what : callable
        Column index to a description (``"Xrotation of 'RightArm' (degrees)"``).
    raise_at : callable
        ``(row, message) -> exception`` naming the file and the row's line.
    """
    if values.size == 0:
        return
    # Column extremes first (no temporary the size of `values`); rows only when needed.
    cols = np.flatnonzero((values.max(axis=0) > limits) | (-values.min(axis=0) > limits))
    if not cols.size:
        return
    over = np.abs(values[:, cols]) > limits[cols]
    row = int(np.flatnonzero(over.any(axis=1))[0])
    col = int(cols[np.flatnonzero(over[row])[0]])
    raise raise_at(
        row,
        f"{what(col)}: expected a magnitude <= {limits[col]:g}, got {values[row, col]:.6g}",
    )
