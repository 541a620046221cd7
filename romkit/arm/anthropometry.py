"""Upper-limb segment parameters from de Leva (1996).

P. de Leva, "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters",
J. Biomech. 29(9):1223-1230, 1996, Table 4 (young adult Caucasians, mean stature
1741 mm for the males, 1735 mm for the females). Endpoints: upper arm from the
shoulder joint centre to the elbow joint centre, forearm from the elbow joint centre
to the wrist joint centre (stylion), hand from the wrist joint centre to the third
metacarpale (MET3, head of the third metacarpal), so the model's hand ends at the
knuckle of the middle finger, not at the fingertip.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "DE_LEVA_1996",
    "DE_LEVA_1996_SOURCE",
    "SHOULDER_HALF_WIDTH_RATIO",
    "SHOULDER_HEIGHT_RATIO",
    "SegmentTable",
    "anthropometric_shoulder",
    "segment_parameters",
]

DE_LEVA_1996_SOURCE = (
    "de Leva P (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters. "
    "J Biomech 29(9):1223-1230, Table 4"
)


@dataclass(frozen=True)
class SegmentTable:
    """de Leva's mean values for upper arm, forearm and hand of one sex.

    Attributes
    ----------
    stature_mm : float
        Mean stature of the sample, mm.
    length_mm : tuple of float, length 3
        Mean segment lengths (upper arm, forearm, hand), mm.
    mass_fraction : tuple of float, length 3
        Segment mass as a fraction of body mass.
    com_fraction : tuple of float, length 3
        Centre-of-mass position from the proximal joint as a fraction of segment length.
    """

    stature_mm: float
    length_mm: tuple[float, float, float]
    mass_fraction: tuple[float, float, float]
    com_fraction: tuple[float, float, float]


DE_LEVA_1996: dict[str, SegmentTable] = {
    "male": SegmentTable(
        stature_mm=1741.0,
        length_mm=(281.7, 268.9, 86.2),
        mass_fraction=(0.0271, 0.0162, 0.0061),
        com_fraction=(0.5772, 0.4574, 0.7900),
    ),
    "female": SegmentTable(
        stature_mm=1735.0,
        length_mm=(275.1, 264.3, 78.0),
        mass_fraction=(0.0255, 0.0138, 0.0056),
        com_fraction=(0.5754, 0.4559, 0.7474),
    ),
}


def segment_parameters(
    stature: float, mass: float, sex: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Segment lengths, masses and centre-of-mass fractions for a subject.

    Lengths scale with stature (``length_mm / stature_mm * stature``), masses with body
    mass; the centre-of-mass fractions are de Leva's.

    Parameters
    ----------
    stature : float
        Standing height, metres.
    mass : float
        Body mass, kg.
    sex : {"male", "female"}

    Returns
    -------
    lengths : ndarray, shape (3,)
        Upper arm, forearm, hand, metres.
    masses : ndarray, shape (3,)
        kg.
    com_fractions : ndarray, shape (3,)
        From the proximal joint, fraction of segment length.
    """
    if sex not in DE_LEVA_1996:
        raise ValueError(f"Expected `sex` to be 'male' or 'female', got {sex!r}")
    if not (np.isfinite(stature) and stature > 0):
        raise ValueError(f"Expected `stature` in metres > 0, got {stature!r}")
    if not (np.isfinite(mass) and mass > 0):
        raise ValueError(f"Expected `mass` in kg > 0, got {mass!r}")
    t = DE_LEVA_1996[sex]
    lengths = np.asarray(t.length_mm) / t.stature_mm * float(stature)
    masses = np.asarray(t.mass_fraction) * float(mass)
    return lengths, masses, np.asarray(t.com_fraction, dtype=float)


#: Shoulder joint height and half shoulder width as fractions of stature (Drillis,
#: Contini & Bluestein 1964, segment lengths as fractions of height, as reproduced in
#: Winter, Biomechanics and Motor Control of Human Movement, 4th ed., 2009, Fig. 4.1:
#: shoulder height 0.818 H, shoulder width 0.259 H).
SHOULDER_HEIGHT_RATIO = 0.818
SHOULDER_HALF_WIDTH_RATIO = 0.129


def anthropometric_shoulder(stature: float, side: str) -> np.ndarray:
    """Shoulder joint centre of an anthropometric body, world frame, metres.

    The world frame of an anthropometric body has its origin on the floor midway
    between the feet, Y up, the subject facing +Z, its left along +X. The shoulder is
    at ``(+-SHOULDER_HALF_WIDTH_RATIO * h, SHOULDER_HEIGHT_RATIO * h, 0)``, ``+`` for
    the left, ``-`` for the right.

    Parameters
    ----------
    stature : float
        Metres.
    side : {"left", "right"}

    Returns
    -------
    ndarray, shape (3,)
    """
    if side not in ("left", "right"):
        raise ValueError(f"Expected `side` to be 'left' or 'right', got {side!r}")
    if not (np.isfinite(stature) and stature > 0):
        raise ValueError(f"Expected `stature` in metres > 0, got {stature!r}")
    sign = 1.0 if side == "left" else -1.0
    h = float(stature)
    return np.array([sign * SHOULDER_HALF_WIDTH_RATIO * h, SHOULDER_HEIGHT_RATIO * h, 0.0])
