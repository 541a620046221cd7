"""Length units of motion-capture files and their detection."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["HUMAN_HEIGHT", "UNIT_SCALES", "detect_unit", "scale_from_unit", "unit_and_scale"]

#: Metres per file unit. ``"cmu"`` is the CMU database's unit, 1/0.45 inch.
UNIT_SCALES: dict[str, float] = {
    "m": 1.0,
    "cm": 0.01,
    "mm": 0.001,
    "inch": 0.0254,
    "cmu": 0.0254 / 0.45,
}

#: Typical adult standing height in metres, the target of unit detection.
HUMAN_HEIGHT = 1.7


def scale_from_unit(unit: str) -> float:
    """Metres per `unit`.

    Raises
    ------
    ValueError
        If `unit` is not one of `UNIT_SCALES`.
    """
    try:
        return UNIT_SCALES[unit]
    except KeyError:
        raise ValueError(
            f"Expected `unit` to be one of {sorted(UNIT_SCALES)} or 'auto', got {unit!r}"
        ) from None


def detect_unit(extent: float) -> tuple[str, float]:
    """The unit that makes a body of `extent` file units closest to a human's height.

    Parameters
    ----------
    extent : float
        Largest extent of the skeleton's rest pose (or first frame) in file units.

    Returns
    -------
    unit : str
    scale : float
        Metres per file unit.

    Notes
    -----
    Closeness is measured on a log scale, ``|log(extent * scale / 1.7 m)|``. A
    degenerate skeleton (zero extent) is taken to be in metres.
    """
    if not np.isfinite(extent) or extent <= 0:
        return "m", 1.0
    names = list(UNIT_SCALES)
    err = [abs(np.log(extent * UNIT_SCALES[u] / HUMAN_HEIGHT)) for u in names]
    best = names[int(np.argmin(err))]
    return best, UNIT_SCALES[best]


def unit_and_scale(
    unit: str, scale: float | None, extent: Callable[[], float]
) -> tuple[str, float]:
    """The unit name and metres per file unit a reader was asked for.

    Parameters
    ----------
    unit : {"auto", "m", "cm", "mm", "inch", "cmu"}
        ``"auto"`` detects the unit from the body's size (`detect_unit`).
    scale : float, optional
        Metres per file unit; overrides `unit` (whose name is kept, ``"custom"`` for
        ``"auto"``).
    extent : callable
        Returns the body's extent in file units; called only for ``unit="auto"``.

    Returns
    -------
    unit : str
    scale : float
    """
    if scale is not None:
        scale = float(scale)
        if not (np.isfinite(scale) and scale > 0):
            raise ValueError(f"Expected a positive `scale`, got {scale!r}")
        return ("custom" if unit == "auto" else unit), scale
    if unit == "auto":
        return detect_unit(extent())
    return unit, scale_from_unit(unit)
