"""The ground-truth range of motion of synthetic takes.

A `SyntheticROM` is a set of arm postures, in romkit's anatomical angles v0..v6
(radians, see `romkit.arm.angles` and docs/conventions.md), plus the standard
deviation of the measurement noise added to them. It is the intersection of

1. **the box** ``lower <= v <= upper`` (default: the JARM 1995 clinical limits,
   `romkit.arm.joint_limits.jarm_1995_limits`, in degrees v0 [-50, 180],
   v1 [0, 180], v2 [-60, 80], v3 [-5, 145], v4 [-90, 90], v5 [-70, 90],
   v6 [-55, 25]);
2. **the shoulder swing cone**, a region of the (v0, v1) plane, i.e. of the
   humerus direction ``d = (sin v1, -cos v0 cos v1, sin v0 cos v1)`` in side-frame
   coordinates (lateral, up, forward), bounded above by a piecewise-linear curve::

       v1 <= h(v0) = interp(v0, swing_v0, swing_v1_max)

   (`numpy.interp` through the knots, clamped to the box). The default knots
   follow a horizontal extension of at most 30 deg (JARM) behind the coronal
   plane: h = 60 deg at the extension limit v0 = -50, 180 deg (abduction
   overhead) for v0 in [-30, 0], then for v0 in [0, 90] the curve of constant
   horizontal extension 30 deg, ``h(v0) = 180 deg - atan(sin v0 / tan 30 deg)``
   (129 deg at v0 = 45, 120 deg at v0 = 90), then linearly down to 45 deg at full
   flexion v0 = 180 (arm overhead, tilted at most 45 deg sideways). It removes
   the box's corners where flexion and abduction are both large, which are
   hanging or behind-the-back directions reached with a half turn of twist;
3. **the swing-dependent axial rotation range**: with the humerus elevation
   ``theta = arccos(cos v0 cos v1)`` (0 hanging, pi overhead), ::

       s(theta) = 1 - twist_shrink * clip((theta - twist_plateau) / (pi - twist_plateau), 0, 1)
       s(theta) * lower[2] <= v2 <= s(theta) * upper[2]

   the full internal/external rotation range of the box while the arm is within
   `twist_plateau` (30 deg) of hanging, shrinking linearly with elevation to
   ``1 - twist_shrink`` (half) of it overhead.

The other angles (elbow, forearm, wrist) are limited by the box alone.

The region is defined in the flexion-first chart that romkit measures and
learns in. Directions above the shoulder appear there twice, reached through
flexion or through abduction with humeral twists half a turn apart (Codman's
paradox); the truth keeps both, as people use both.

The measured angles are the postures plus i.i.d. Gaussian noise of standard
deviation `sigma` on each angle, so they fall outside the region by a few
`sigma` at the boundary.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from romkit.arm.angles import ARM_DOF_NAMES
from romkit.arm.joint_limits import JARM_1995_SOURCE, jarm_1995_limits

__all__ = ["DEFAULT_SIGMA", "SyntheticROM", "default_swing_knots", "humerus_direction"]

#: Default standard deviation of the measurement noise, radians (1 deg).
DEFAULT_SIGMA = float(np.radians(1.0))


def default_swing_knots() -> tuple[np.ndarray, np.ndarray]:
    """Knots of the default swing boundary ``v1 <= h(v0)``.

    Returns
    -------
    v0, v1_max : ndarray, shape (11,)
        Radians; `v0` increasing from -50 to 180 deg (see the module notes).
    """
    deg = np.array([-50.0, -30.0, 0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0, 135.0, 180.0])
    h = np.empty_like(deg)
    h[0], h[1] = 60.0, 180.0
    mid = (deg >= 0) & (deg <= 90)
    h[mid] = 180.0 - np.degrees(np.arctan(np.sin(np.radians(deg[mid])) / np.tan(np.radians(30))))
    h[-2:] = np.interp(deg[-2:], [90.0, 180.0], [120.0, 45.0])
    return np.radians(deg), np.radians(h)


def humerus_direction(v0: np.ndarray, v1: np.ndarray) -> np.ndarray:
    """Unit direction of the humerus (shoulder to elbow) in side-frame coordinates.

    Parameters
    ----------
    v0, v1 : array-like, shape (...)
        Shoulder flexion and abduction, radians.

    Returns
    -------
    ndarray, shape (..., 3)
        Components lateral, up, forward: ``(sin v1, -cos v0 cos v1, sin v0 cos v1)``.
    """
    v0, v1 = np.broadcast_arrays(np.asarray(v0, dtype=float), np.asarray(v1, dtype=float))
    c1 = np.cos(v1)
    return np.stack([np.sin(v1), -np.cos(v0) * c1, np.sin(v0) * c1], axis=-1)


def _jarm_lower() -> np.ndarray:
    return jarm_1995_limits().lower.copy()


def _jarm_upper() -> np.ndarray:
    return jarm_1995_limits().upper.copy()


def _knots_v0() -> np.ndarray:
    return default_swing_knots()[0]


def _knots_v1() -> np.ndarray:
    return default_swing_knots()[1]


_ARRAYS = ("lower", "upper", "swing_v0", "swing_v1_max")


@dataclass(frozen=True, eq=False)
class SyntheticROM:
    """A known range of motion of the arm and the noise of its measurement.

    Parameters
    ----------
    lower, upper : array-like, shape (7,)
        Box of limits on v0..v6, radians (default JARM 1995).
    swing_v0 : array-like, shape (k,)
        Increasing v0 knots of the swing boundary, radians.
    swing_v1_max : array-like, shape (k,)
        Largest v1 at each knot, radians; ``h(v0)`` interpolates linearly
        (constant beyond the end knots) and is clamped to the box.
    twist_plateau : float
        Humerus elevation (radians) up to which v2 has its full box range.
    twist_shrink : float
        Fraction, in [0, 1), of the v2 range lost at elevation pi.
    sigma : float
        Standard deviation of the i.i.d. Gaussian noise on each measured angle,
        radians.
    source : str
        Where the box comes from.

    Notes
    -----
    See the module notes for the formulas. Instances compare with `equals`.
    """

    lower: np.ndarray = field(default_factory=_jarm_lower)
    upper: np.ndarray = field(default_factory=_jarm_upper)
    swing_v0: np.ndarray = field(default_factory=_knots_v0)
    swing_v1_max: np.ndarray = field(default_factory=_knots_v1)
    twist_plateau: float = float(np.radians(30.0))
    twist_shrink: float = 0.5
    sigma: float = DEFAULT_SIGMA
    source: str = JARM_1995_SOURCE

    def __post_init__(self) -> None:
        for name in _ARRAYS:
            a = np.array(getattr(self, name), dtype=float).reshape(-1) + 0.0  # no -0.0
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        for name in ("twist_plateau", "twist_shrink", "sigma"):
            object.__setattr__(self, name, float(getattr(self, name)))
        n = len(ARM_DOF_NAMES)
        if self.lower.shape != (n,) or self.upper.shape != (n,):
            raise ValueError(
                f"Expected `lower` and `upper` to have shape ({n},), "
                f"got {self.lower.shape} and {self.upper.shape}"
            )
        if not np.all(np.isfinite(self.lower) & np.isfinite(self.upper)):
            raise ValueError("Expected finite limits")
        if np.any(self.lower >= self.upper):
            bad = int(np.flatnonzero(self.lower >= self.upper)[0])
            raise ValueError(f"Expected lower < upper, got {ARM_DOF_NAMES[bad]} empty")
        k = self.swing_v0.size
        if k < 1 or self.swing_v1_max.shape != (k,) or np.any(np.diff(self.swing_v0) <= 0):
            raise ValueError(
                "Expected increasing `swing_v0` knots and `swing_v1_max` of the same length"
            )
        if not np.all(np.isfinite(self.swing_v0) & np.isfinite(self.swing_v1_max)):
            raise ValueError("Expected finite swing knots")
        if np.any(self.v1_max(self.swing_v0) <= self.lower[1]):
            raise ValueError("Expected the swing boundary above the lower v1 limit at every knot")
        if not (0.0 <= self.twist_plateau < np.pi):
            raise ValueError(f"Expected 0 <= twist_plateau < pi, got {self.twist_plateau}")
        if not (0.0 <= self.twist_shrink < 1.0):
            raise ValueError(f"Expected 0 <= twist_shrink < 1, got {self.twist_shrink}")
        if not (np.isfinite(self.sigma) and self.sigma >= 0):
            raise ValueError(f"Expected a finite sigma >= 0, got {self.sigma}")

    # ------------------------------------------------------------ formulas
    def v1_max(self, v0: np.ndarray) -> np.ndarray:
        """The swing boundary ``h(v0)``: largest abduction at a flexion, radians.

        Parameters
        ----------
        v0 : array-like, shape (...)

        Returns
        -------
        ndarray, shape (...)
            Clamped to ``[lower[1], upper[1]]``.
        """
        h = np.interp(np.asarray(v0, dtype=float), self.swing_v0, self.swing_v1_max)
        return np.clip(h, self.lower[1], self.upper[1])

    @staticmethod
    def elevation(v0: np.ndarray, v1: np.ndarray) -> np.ndarray:
        """Humerus elevation ``arccos(cos v0 cos v1)`` from hanging, radians in [0, pi]."""
        c = np.cos(np.asarray(v0, dtype=float)) * np.cos(np.asarray(v1, dtype=float))
        return np.arccos(np.clip(c, -1.0, 1.0))

    def twist_scale(self, elevation: np.ndarray) -> np.ndarray:
        """Factor ``s(theta)`` of the v2 range at a humerus elevation, shape as input."""
        t = np.asarray(elevation, dtype=float)
        ramp = np.clip((t - self.twist_plateau) / (np.pi - self.twist_plateau), 0.0, 1.0)
        return 1.0 - self.twist_shrink * ramp

    def twist_range(self, v0: np.ndarray, v1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper v2 limit at a shoulder swing, radians, each shape (...)."""
        s = self.twist_scale(self.elevation(v0, v1))
        return s * self.lower[2], s * self.upper[2]

    def swing_inside(self, v0: np.ndarray, v1: np.ndarray, atol: float = 0.0) -> np.ndarray:
        """Mask of swings (v0, v1) inside the swing region, grown by `atol` radians."""
        v0 = np.asarray(v0, dtype=float)
        v1 = np.asarray(v1, dtype=float)
        lo, hi = self.lower - atol, self.upper + atol
        return (
            (v0 >= lo[0])
            & (v0 <= hi[0])
            & (v1 >= lo[1])
            & (v1 <= self.v1_max(np.clip(v0, self.lower[0], self.upper[0])) + atol)
        )

    def inside(self, v: np.ndarray, atol: float = 0.0) -> np.ndarray:
        """Per-angle mask of postures inside the ROM.

        Parameters
        ----------
        v : array-like, shape (..., 7)
            Angles v0..v6, radians.
        atol : float
            Tolerance, radians, by which every limit is widened.

        Returns
        -------
        ndarray of bool, shape (..., 7)
            Column 1 also checks the swing boundary, column 2 the
            swing-dependent twist range.
        """
        v = np.asarray(v, dtype=float)
        if v.shape[-1:] != (7,):
            raise ValueError(f"Expected `v` to have shape (..., 7), got {v.shape}")
        ok = (v >= self.lower - atol) & (v <= self.upper + atol)
        ok[..., 1] &= self.swing_inside(v[..., 0], v[..., 1], atol)
        t_lo, t_hi = self.twist_range(v[..., 0], v[..., 1])
        ok[..., 2] &= (v[..., 2] >= t_lo - atol) & (v[..., 2] <= t_hi + atol)
        return ok

    def contains(self, v: np.ndarray, atol: float = 0.0) -> np.ndarray:
        """True where a posture (..., 7) is inside the ROM; shape (...)."""
        return np.all(self.inside(v, atol), axis=-1)

    def swing_boundary(self, n: int = 400) -> np.ndarray:
        """Points along the boundary of the swing region, counter-clockwise.

        Parameters
        ----------
        n : int
            Number of points, at least 8.

        Returns
        -------
        ndarray, shape (n, 2)
            (v0, v1) in radians, roughly evenly spaced along the closed curve: the
            bottom edge ``v1 = lower[1]``, the edge ``v0 = upper[0]``, the curve
            ``v1 = h(v0)`` back to ``v0 = lower[0]``, and that edge down.
        """
        if n < 8:
            raise ValueError(f"Expected n >= 8, got {n}")
        lo0, hi0, lo1 = self.lower[0], self.upper[0], self.lower[1]
        fine = np.linspace(hi0, lo0, 4096)
        pts = np.concatenate(
            [
                [[lo0, lo1], [hi0, lo1]],
                np.stack([fine, self.v1_max(fine)], axis=-1),
                [[lo0, lo1]],
            ]
        )
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=-1)
        s = np.concatenate([[0.0], np.cumsum(seg)])
        t = np.linspace(0.0, s[-1], n, endpoint=False)
        return np.stack([np.interp(t, s, pts[:, 0]), np.interp(t, s, pts[:, 1])], axis=-1)

    # ---------------------------------------------------------- serialising
    def to_dict(self) -> dict:
        """JSON-ready description; angles in radians (keys ending ``_rad``).

        Returns
        -------
        dict
            Also holds the DOF names, the formulas as text and, for reading only,
            the box in degrees.
        """
        return {
            "units": "rad",
            "dof_names": list(ARM_DOF_NAMES),
            "lower_rad": self.lower.tolist(),
            "upper_rad": self.upper.tolist(),
            "lower_deg": np.round(np.degrees(self.lower), 6).tolist(),
            "upper_deg": np.round(np.degrees(self.upper), 6).tolist(),
            "swing_v0_rad": self.swing_v0.tolist(),
            "swing_v1_max_rad": self.swing_v1_max.tolist(),
            "twist_plateau_rad": self.twist_plateau,
            "twist_shrink": self.twist_shrink,
            "sigma_rad": self.sigma,
            "source": self.source,
            "formulas": {
                "box": "lower <= v <= upper",
                "swing": "v1 <= clip(interp(v0, swing_v0, swing_v1_max), lower[1], upper[1])",
                "elevation": "theta = arccos(cos(v0) * cos(v1))",
                "twist": (
                    "s = 1 - twist_shrink * clip((theta - twist_plateau) / (pi - twist_plateau),"
                    " 0, 1); s * lower[2] <= v2 <= s * upper[2]"
                ),
                "noise": "measured = v + sigma * N(0, 1), i.i.d. per frame and angle",
            },
        }

    @classmethod
    def from_dict(cls, d: dict) -> SyntheticROM:
        """Inverse of `to_dict` (reads only the ``_rad`` values and the scalars).

        Raises
        ------
        ValueError
            If a key is missing or the ROM is invalid.
        """
        try:
            return cls(
                lower=d["lower_rad"],
                upper=d["upper_rad"],
                swing_v0=d["swing_v0_rad"],
                swing_v1_max=d["swing_v1_max_rad"],
                twist_plateau=d["twist_plateau_rad"],
                twist_shrink=d["twist_shrink"],
                sigma=d["sigma_rad"],
                source=d.get("source", ""),
            )
        except KeyError as exc:
            raise ValueError(f"Expected key {exc.args[0]!r} in a synthetic ROM") from None

    def equals(self, other: SyntheticROM) -> bool:
        """True if every field is identical."""
        if not isinstance(other, SyntheticROM):
            return False
        for f in fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray):
                if a.shape != b.shape or not np.array_equal(a, b):
                    return False
            elif a != b:
                return False
        return True
