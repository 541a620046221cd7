"""Naturalness cost terms of an arm posture (Kyota & Saito, eq. 1-5), each vectorised over v.

Every term takes ``v`` of shape (..., 7) and returns shape (...). `NaturalnessCost`
bundles them with caller-given weights.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from romkit.arm.joint_limits import JointLimits
from romkit.arm.model import ArmModel, segment_directions_from_arm_angles
from romkit.arm.swivel_cost import DENSITY_KINDS, swivel_density_cost, swivel_of

__all__ = [
    "DEFAULT_WEIGHTS",
    "DISCOMFORT_PRESETS",
    "DensityModel",
    "NaturalnessCost",
    "density_cost",
    "discomfort_cost",
    "displacement_cost",
    "potential_energy_cost",
]

#: Weights of the naturalness terms: those that won on held-out real takes in
#: benchmarks/validate_swivel.py (leave-one-take-out prediction of the swivel angle on
#: CMU, OptiTrack and mocapbank takes; see docs/validation_takes.md). Also
#: `romkit.arm.score.DEFAULT_WEIGHTS` (the same dict).
DEFAULT_WEIGHTS: dict[str, float] = {
    "displacement": 1.0,
    "potential": 0.01,
    "discomfort": 1.0,
    "density": 3.0,
}

#: Discomfort presets: ``seed`` as printed in the method's paper, ``marler2009`` default.
DISCOMFORT_PRESETS = ("marler2009", "seed")


class DensityModel(Protocol):
    """Anything giving per-joint probability densities of a posture."""

    def densities(self, v: np.ndarray) -> np.ndarray:
        """Densities ``pdf_j(v)``: `v` (..., 7) -> (..., n_joints), >= 0."""
        ...


def _check_v(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    if v.shape[-1:] != (7,):
        raise ValueError(f"Expected `v` to have shape (..., 7), got {v.shape}")
    return v


def displacement_cost(
    v: np.ndarray, neutral: np.ndarray, weights: np.ndarray | None = None
) -> np.ndarray:
    """Eq. 1: ``sum_i w_i (v_i - neutral_i)^2``.

    Parameters
    ----------
    v : array-like, shape (..., 7)
    neutral : array-like, shape (7,)
    weights : array-like, shape (7,), optional
        Per-angle ``w_i``; ones by default.

    Returns
    -------
    ndarray, shape (...)
    """
    v = _check_v(v)
    dv = v - np.asarray(neutral, dtype=float)
    w = np.ones(7) if weights is None else np.asarray(weights, dtype=float)
    return (dv * dv) @ w


def potential_energy_cost(v: np.ndarray, arm: ArmModel) -> np.ndarray:
    """Eq. 2-3: ``sum_l (m_l g)^2 dh_l^2`` over upper arm, forearm and hand.

    ``dh_l`` is the height (along ``arm.up``) of segment ``l``'s centre of mass above
    its height with the whole arm hanging straight down along gravity, so the term is
    zero there and >= 0 everywhere. With an upright thorax that posture is ``v = 0``.

    Parameters
    ----------
    v : array-like, shape (..., 7)
    arm : ArmModel
        Lengths, masses, centre-of-mass fractions, up direction and gravity.

    Returns
    -------
    ndarray, shape (...), in N^2 m^2.
    """
    v = _check_v(v)
    a = segment_directions_from_arm_angles(v)
    ux, uy, uz = arm.up_in_side()
    l1, l2, l3 = arm.lengths
    f1, f2, f3 = arm.com_fractions
    # 1 + (segment direction . up) is 0 when the segment hangs along gravity
    k1 = 1.0 + a[0] * ux + a[1] * uy + a[2] * uz
    k2 = 1.0 + a[3] * ux + a[4] * uy + a[5] * uz
    k3 = 1.0 + a[6] * ux + a[7] * uy + a[8] * uz
    dh1 = f1 * l1 * k1
    dh2 = l1 * k1 + f2 * l2 * k2
    dh3 = l1 * k1 + l2 * k2 + f3 * l3 * k3
    mg = arm.masses * arm.gravity
    return (mg[0] * dh1) ** 2 + (mg[1] * dh2) ** 2 + (mg[2] * dh3) ** 2


#: Outside this window of the barrier's phase, ``((1 + sin y) / 2)^100 < 1e-25``.
_MARLER_WINDOW = (0.125, 3.017)


def _marler_barrier(p: np.ndarray) -> np.ndarray:
    """``(0.5 sin(5 p + 1.571) + 0.5)^100``, evaluating the sine only where it matters.

    Elsewhere the value is below 1e-25 and returned as 0.
    """
    x = 5.0 * p + 1.571
    y = x - (2 * np.pi) * np.floor(x * (0.5 / np.pi))  # phase in [0, 2 pi)
    inside = (y > _MARLER_WINDOW[0]) & (y < _MARLER_WINDOW[1])
    out = np.zeros_like(y)
    s = np.sin(y[inside])
    s *= 0.5
    s += 0.5
    out[inside] = _pow100(s)
    return out


def _pow100(x: np.ndarray) -> np.ndarray:
    x4 = x * x
    x4 *= x4
    x32 = x4 * x4
    x32 *= x32
    x32 *= x32
    out = x32 * x32  # x^64
    out *= x32  # x^96
    out *= x4
    return out


def discomfort_cost(
    v: np.ndarray,
    limits: JointLimits,
    neutral: np.ndarray,
    gamma: np.ndarray | None = None,
    preset: str = "marler2009",
) -> np.ndarray:
    """Eq. 4, joint discomfort, in one of two presets.

    With ``x = (v - neutral) / (upper - lower)``, ``pU = (upper - v) / (upper - lower)``
    and ``pL = (v - lower) / (upper - lower)``:

    * ``"seed"`` (as the method's paper prints it): ``sum_i gamma_i x_i^2 + G QU_i +
      G QL_i``, ``QU = (0.5 cos(5 pi pU) + 1)^10``, ``QL`` likewise with ``pL``,
      ``G = 0.01``. Its barrier also peaks inside the range (every 0.4 of it).
    * ``"marler2009"`` (default): ``(1/G) sum_i [gamma_i x_i^2 + G QU_i + G QL_i]``,
      ``QU = (0.5 sin(5.0 pU + 1.571) + 0.5)^100``, ``G = 1e6``: the barrier is ~0 until
      the last tenth of the range and 1 at the limit.

    Parameters
    ----------
    v : array-like, shape (..., 7)
    limits : JointLimits
    neutral : array-like, shape (7,)
    gamma : array-like, shape (7,), optional
        ``gamma_i``; ones by default.
    preset : {"marler2009", "seed"}

    Returns
    -------
    ndarray, shape (...)
    """
    v = _check_v(v)
    rng = limits.range
    x = (v - np.asarray(neutral, dtype=float)) / rng
    pu = (limits.upper - v) / rng
    pl = (v - limits.lower) / rng
    g = np.ones(7) if gamma is None else np.asarray(gamma, dtype=float)
    quad = (x * x) @ g
    if preset == "seed":
        big_g = 0.01
        qu = (0.5 * np.cos(5 * np.pi * pu) + 1.0) ** 10
        ql = (0.5 * np.cos(5 * np.pi * pl) + 1.0) ** 10
        return quad + big_g * (qu.sum(axis=-1) + ql.sum(axis=-1))
    if preset == "marler2009":
        big_g = 1e6
        qu = _marler_barrier(pu)
        ql = _marler_barrier(pl)
        return quad / big_g + qu.sum(axis=-1) + ql.sum(axis=-1)
    raise ValueError(f"Expected `preset` in {DISCOMFORT_PRESETS}, got {preset!r}")


#: Forms of eq. 5: ``"capped"`` (default) ``min(1 / (pdf s), c)``; ``"printed"``
#: ``max(1 / (pdf s), c)`` as the method's paper prints it.
DENSITY_FORMS = ("capped", "printed")


def density_cost(
    v: np.ndarray,
    density: DensityModel,
    s: float = 100.0,
    c: float = 100.0,
    form: str = "capped",
) -> np.ndarray:
    """Eq. 5, the inverse learnt density, summed over joints.

    ``"capped"`` (default): ``sum_j min(1 / (pdf_j(v) s), c)``: large where the
    learnt density is low, capped at `c` where it vanishes. ``"printed"``:
    ``sum_j max(1 / (pdf_j(v) s), c)`` exactly as printed; its floor `c` wins
    wherever ``pdf > 1 / (s c)`` (1e-4 with the defaults), i.e. for every posture a
    fitted model finds at all plausible, so the printed term is constant (see
    docs/method.md).

    Parameters
    ----------
    v : array-like, shape (..., 7)
    density : DensityModel
        ``density.densities(v)`` returns shape (..., n_joints).
    s, c : float
        Scale and constant of eq. 5 (100 and 100 by default). In the printed form a
        zero density gives ``inf``.
    form : {"capped", "printed"}

    Returns
    -------
    ndarray, shape (...)
    """
    v = _check_v(v)
    if form not in DENSITY_FORMS:
        raise ValueError(f"Expected `form` in {DENSITY_FORMS}, got {form!r}")
    p = np.asarray(density.densities(v), dtype=float)
    if p.shape[:-1] != v.shape[:-1]:
        raise ValueError(
            f"Expected `densities(v)` to have shape {v.shape[:-1]} + (n_joints,), got {p.shape}"
        )
    with np.errstate(divide="ignore"):
        inv = 1.0 / (p * s)
    if form == "printed":
        return np.maximum(inv, c).sum(axis=-1)
    return np.minimum(inv, c).sum(axis=-1)


@dataclass(frozen=True)
class NaturalnessCost:
    """Weighted sum of the naturalness terms.

    Parameters
    ----------
    arm : ArmModel
        For the potential-energy term.
    limits : JointLimits
        For the discomfort term.
    weights : mapping of str to float
        Weight of each term that is present: ``"displacement"``, ``"potential"``,
        ``"discomfort"`` and, when `density` is given, ``"density"``.
    neutral : array-like, shape (7,)
        Neutral posture (radians); zeros by default.
    joint_weights : array-like, shape (7,), optional
        ``w_i`` of eq. 1.
    gamma : array-like, shape (7,), optional
        ``gamma_i`` of eq. 4.
    preset : {"marler2009", "seed"}
    density : DensityModel or None
        Without it there is no density term.
    density_scale, density_floor : float
        ``s`` and ``c`` of eq. 5.
    density_form : {"capped", "printed"}
        Eq. 5's form (see `density_cost`).
    density_kind : {"factorised", "joint"}
        ``"factorised"``: eq. 5 on the per-joint densities; ``"joint"``:
        ``-log p(phi | wrist pose)`` of the model's swivel density
        (`romkit.arm.swivel_cost`).
    """

    arm: ArmModel
    limits: JointLimits
    weights: Mapping[str, float]
    neutral: np.ndarray = field(default_factory=lambda: np.zeros(7))
    joint_weights: np.ndarray | None = None
    gamma: np.ndarray | None = None
    preset: str = "marler2009"
    density: DensityModel | None = None
    density_scale: float = 100.0
    density_floor: float = 100.0
    density_form: str = "capped"
    density_kind: str = "factorised"

    def __post_init__(self) -> None:
        if self.density_kind not in DENSITY_KINDS:
            raise ValueError(
                f"Expected `density_kind` in {DENSITY_KINDS}, got {self.density_kind!r}"
            )
        if self.density_kind == "joint" and self.density is not None:
            swivel_of(self.density)  # a clear error now rather than at the first call
        if self.preset not in DISCOMFORT_PRESETS:
            raise ValueError(f"Expected `preset` in {DISCOMFORT_PRESETS}, got {self.preset!r}")
        names = set(self.term_names)
        given = set(self.weights)
        if given - names:
            unknown = sorted(given - names)
            raise ValueError(
                f"Expected weights for the terms {sorted(names)}, got unknown {unknown}"
            )
        if names - given:
            raise ValueError(f"Expected a weight for every term, missing {sorted(names - given)}")
        neutral = np.array(self.neutral, dtype=float)
        if neutral.shape != (7,):
            raise ValueError(f"Expected `neutral` to have shape (7,), got {neutral.shape}")
        object.__setattr__(self, "neutral", neutral)

    @property
    def term_names(self) -> tuple[str, ...]:
        """Names of the terms this cost has."""
        base = ("displacement", "potential", "discomfort")
        return base + (("density",) if self.density is not None else ())

    def terms(self, v: np.ndarray) -> dict[str, np.ndarray]:
        """Each term, unweighted; `v` (..., 7) -> dict of arrays of shape (...)."""
        v = _check_v(v)
        out = {
            "displacement": displacement_cost(v, self.neutral, self.joint_weights),
            "potential": potential_energy_cost(v, self.arm),
            "discomfort": discomfort_cost(v, self.limits, self.neutral, self.gamma, self.preset),
        }
        if self.density is not None and self.density_kind == "joint":
            out["density"] = swivel_density_cost(v, self.arm, self.density)
        elif self.density is not None:
            out["density"] = density_cost(
                v, self.density, self.density_scale, self.density_floor, self.density_form
            )
        return out

    def total(self, v: np.ndarray) -> np.ndarray:
        """Weighted sum of the terms, shape (...)."""
        t = self.terms(v)
        return np.asarray(sum(float(self.weights[k]) * t[k] for k in self.term_names))
