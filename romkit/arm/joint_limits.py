"""Clinical reference ranges of motion of the upper limb, mapped onto the arm angles v0..v6.

Two tables are kept, each measure with its value in degrees as published:

* ``JARM_1995``: Japanese Association of Rehabilitation Medicine and Japanese
  Orthopaedic Association, "Joint range of motion display and measurement method"
  (revised 1995), Jpn J Rehabil Med 32(4):207-217, 1995.
* ``AAOS_1965``: American Academy of Orthopaedic Surgeons, "Joint Motion: Method of
  Measuring and Recording", AAOS, Chicago, 1965 (reprinted Churchill Livingstone,
  Edinburgh, 1966), average ranges of the adult.

Each measure names the angle (index into v0..v6) and the sign it bounds. Horizontal
flexion and extension are measured with the arm abducted to 90 deg; in the
flexion-first Euler sequence of `romkit.arm.angles` they are values of ``v1`` *at*
``v0 = 90 deg`` (``v1 = 90 - horizontal_flexion`` and ``v1 = 90 + horizontal_extension``),
so they are kept in the tables but cannot be part of the box of limits (``dof`` is None).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romkit.dofs import ARM_DOF_NAMES

__all__ = [
    "AAOS_1965",
    "AAOS_1965_SOURCE",
    "DEFAULT_PHYSICAL_BOUNDS",
    "JARM_1995",
    "JARM_1995_SOURCE",
    "REFERENCE_TABLES",
    "ClinicalMeasure",
    "JointLimits",
    "aaos_1965_limits",
    "jarm_1995_limits",
    "limits_from_reference",
]

JARM_1995_SOURCE = (
    "Japanese Association of Rehabilitation Medicine / Japanese Orthopaedic Association, "
    "Joint range of motion display and measurement method (revised 1995), "
    "Jpn J Rehabil Med 32(4):207-217, 1995"
)
AAOS_1965_SOURCE = (
    "American Academy of Orthopaedic Surgeons, Joint Motion: Method of Measuring and "
    "Recording, AAOS, Chicago, 1965 (Churchill Livingstone, Edinburgh, 1966)"
)


@dataclass(frozen=True)
class ClinicalMeasure:
    """One clinical range-of-motion value.

    Attributes
    ----------
    joint : str
        ``"shoulder"``, ``"elbow"``, ``"forearm"`` or ``"wrist"``.
    motion : str
        The clinical motion, e.g. ``"flexion"``, ``"horizontal_extension"``.
    degrees : float
        The published range from the zero position, in degrees (>= 0).
    dof : int or None
        Index of the arm angle it bounds, None if it is not a bound of one angle.
    sign : int
        +1 if it bounds that angle from above (upper limit ``+degrees``), -1 from
        below (lower limit ``-degrees``); 0 when `dof` is None.
    """

    joint: str
    motion: str
    degrees: float
    dof: int | None
    sign: int


def _table(rows: list[tuple[str, str, float, int | None, int]]) -> tuple[ClinicalMeasure, ...]:
    return tuple(ClinicalMeasure(*r) for r in rows)


JARM_1995 = _table(
    [
        ("shoulder", "flexion", 180.0, 0, +1),
        ("shoulder", "extension", 50.0, 0, -1),
        ("shoulder", "abduction", 180.0, 1, +1),
        ("shoulder", "adduction", 0.0, 1, -1),
        ("shoulder", "internal_rotation", 80.0, 2, +1),
        ("shoulder", "external_rotation", 60.0, 2, -1),
        ("shoulder", "horizontal_flexion", 135.0, None, 0),
        ("shoulder", "horizontal_extension", 30.0, None, 0),
        ("elbow", "flexion", 145.0, 3, +1),
        ("elbow", "extension", 5.0, 3, -1),
        ("forearm", "pronation", 90.0, 4, +1),
        ("forearm", "supination", 90.0, 4, -1),
        ("wrist", "flexion", 90.0, 5, +1),
        ("wrist", "extension", 70.0, 5, -1),
        ("wrist", "radial_deviation", 25.0, 6, +1),
        ("wrist", "ulnar_deviation", 55.0, 6, -1),
    ]
)

AAOS_1965 = _table(
    [
        ("shoulder", "flexion", 180.0, 0, +1),
        ("shoulder", "extension", 60.0, 0, -1),
        ("shoulder", "abduction", 180.0, 1, +1),
        ("shoulder", "adduction", 0.0, 1, -1),
        ("shoulder", "internal_rotation", 70.0, 2, +1),
        ("shoulder", "external_rotation", 90.0, 2, -1),
        ("shoulder", "horizontal_flexion", 135.0, None, 0),
        ("shoulder", "horizontal_extension", 45.0, None, 0),
        ("elbow", "flexion", 150.0, 3, +1),
        ("elbow", "extension", 0.0, 3, -1),
        ("forearm", "pronation", 80.0, 4, +1),
        ("forearm", "supination", 80.0, 4, -1),
        ("wrist", "flexion", 80.0, 5, +1),
        ("wrist", "extension", 70.0, 5, -1),
        ("wrist", "radial_deviation", 20.0, 6, +1),
        ("wrist", "ulnar_deviation", 30.0, 6, -1),
    ]
)

REFERENCE_TABLES: dict[str, tuple[tuple[ClinicalMeasure, ...], str]] = {
    "jarm1995": (JARM_1995, JARM_1995_SOURCE),
    "aaos1965": (AAOS_1965, AAOS_1965_SOURCE),
}


@dataclass(frozen=True)
class JointLimits:
    """A box of lower and upper limits on the arm angles.

    Parameters
    ----------
    lower, upper : array-like, shape (n,)
        Limits in radians, ``lower <= upper``.
    names : tuple of str, length n
        Name of each angle.
    source : str
        Where the values come from.
    """

    lower: np.ndarray
    upper: np.ndarray
    names: tuple[str, ...] = ARM_DOF_NAMES
    source: str = ""

    def __post_init__(self) -> None:
        lo = np.array(self.lower, dtype=float).reshape(-1)
        hi = np.array(self.upper, dtype=float).reshape(-1)
        names = tuple(self.names)
        if lo.shape != hi.shape or lo.shape != (len(names),):
            raise ValueError(
                f"Expected `lower` and `upper` to have shape ({len(names)},), "
                f"got {lo.shape} and {hi.shape}"
            )
        if np.any(~(lo <= hi)):
            bad = int(np.flatnonzero(~(lo <= hi))[0])
            raise ValueError(f"Expected lower <= upper, got {lo[bad]} > {hi[bad]} for {names[bad]}")
        lo.setflags(write=False)
        hi.setflags(write=False)
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        object.__setattr__(self, "names", names)

    @classmethod
    def from_degrees(
        cls,
        lower: np.ndarray,
        upper: np.ndarray,
        names: tuple[str, ...] = ARM_DOF_NAMES,
        source: str = "",
    ) -> JointLimits:
        """Limits given in degrees (the boundary unit)."""
        return cls(np.radians(lower), np.radians(upper), names, source)

    @property
    def lower_degrees(self) -> np.ndarray:
        """Lower limits in degrees, shape (n,)."""
        return np.degrees(self.lower)

    @property
    def upper_degrees(self) -> np.ndarray:
        """Upper limits in degrees, shape (n,)."""
        return np.degrees(self.upper)

    @property
    def range(self) -> np.ndarray:
        """``upper - lower`` in radians, shape (n,)."""
        return self.upper - self.lower

    def inside(self, v: np.ndarray) -> np.ndarray:
        """Per-angle mask of ``lower <= v <= upper``.

        Parameters
        ----------
        v : array-like, shape (..., n)

        Returns
        -------
        ndarray of bool, shape (..., n)
        """
        v = np.asarray(v, dtype=float)
        if v.shape[-1:] != self.lower.shape:
            raise ValueError(f"Expected `v` to have shape (..., {self.lower.size}), got {v.shape}")
        return (v >= self.lower) & (v <= self.upper)

    def contains(self, v: np.ndarray) -> np.ndarray:
        """True where every angle is inside its limits; shape (...)."""
        return np.all(self.inside(v), axis=-1)


def limits_from_reference(name: str) -> JointLimits:
    """The box of limits on v0..v6 given by a reference table.

    Parameters
    ----------
    name : {"jarm1995", "aaos1965"}

    Returns
    -------
    JointLimits
        In radians, with the table's source string.
    """
    try:
        table, source = REFERENCE_TABLES[name]
    except KeyError:
        raise ValueError(
            f"Expected a reference table in {sorted(REFERENCE_TABLES)}, got {name!r}"
        ) from None
    lo = np.full(len(ARM_DOF_NAMES), np.nan)
    hi = np.full(len(ARM_DOF_NAMES), np.nan)
    for m in table:
        if m.dof is None:
            continue
        if m.sign > 0:
            hi[m.dof] = m.degrees
        else:
            lo[m.dof] = -m.degrees
    return JointLimits.from_degrees(lo, hi, ARM_DOF_NAMES, source)


def jarm_1995_limits() -> JointLimits:
    """Limits from the JARM 1995 table (the default of the method)."""
    return limits_from_reference("jarm1995")


def aaos_1965_limits() -> JointLimits:
    """Limits from the AAOS 1965 table."""
    return limits_from_reference("aaos1965")


#: Physical bounds ``(A, B)`` of v0..v6 in radians: the domains of the angle
#: representation (`romkit.arm.angles`), closed.
DEFAULT_PHYSICAL_BOUNDS: dict[str, tuple[float, float]] = {
    "shoulder_flexion": (-np.pi / 2, 3 * np.pi / 2),
    "shoulder_abduction": (-np.pi / 2, 3 * np.pi / 2),
    "shoulder_internal_rotation": (-np.pi / 2, np.pi / 2),
    "elbow_flexion": (-np.pi, np.pi),
    "forearm_pronation": (-np.pi, np.pi),
    "wrist_palmar_flexion": (-np.pi, np.pi),
    "wrist_radial_deviation": (-np.pi / 2, np.pi / 2),
}
