"""The ``density: joint`` term of the naturalness cost: ``-log p(phi | wrist pose)``.

`romkit.rom.conditional.SwivelDensity` gives the density of the swivel angle given the
wrist pose in the shoulder's side frame. For arm postures `v` the arm's forward
kinematics give the wrist pose and the swivel angle; the term is
``-log(p + NLL_FLOOR)`` (nats; the floor keeps it finite where no training frame is
near). Evaluated with numpy from the density's stored arrays.
"""

from __future__ import annotations

import numpy as np

from romkit.arm.ik import swivel_angle_from_positions
from romkit.arm.joint_limits import DEFAULT_PHYSICAL_BOUNDS, JointLimits, jarm_1995_limits
from romkit.arm.model import ArmModel

__all__ = [
    "DENSITY_CHOICES",
    "DENSITY_KINDS",
    "LIMIT_CHOICES",
    "NLL_FLOOR",
    "physical_limits",
    "pose_features",
    "resolve_density_kind",
    "resolve_limits",
    "swivel_density_cost",
    "swivel_of",
]

#: ``density`` of the cost: the factorised joint densities (eq. 5) or the
#: pose-conditioned swivel density.
DENSITY_KINDS = ("factorised", "joint")
#: What a scene's ``cost.density`` may say: a kind, or ``"auto"``.
DENSITY_CHOICES = ("auto", *DENSITY_KINDS)
#: The kind ``"auto"`` prefers when the model has a swivel density (docs/method.md).
AUTO_KIND = "joint"
#: Density floor of the term (per radian).
NLL_FLOOR = 1e-3


def swivel_of(density):
    """The `SwivelDensity` of a `RomModel` (its ``swivel``) or the density itself.

    Parameters
    ----------
    density : RomModel or SwivelDensity

    Returns
    -------
    SwivelDensity

    Raises
    ------
    ValueError
        If there is no fitted swivel density.
    """
    sw = getattr(density, "swivel", density)
    if sw is None or not hasattr(sw, "score_samples") or not hasattr(sw, "phi_"):
        raise ValueError(
            "Expected a ROM model with a swivel density for `density: joint` "
            "(fit one with `romkit fit` on takes), got none"
        )
    return sw


def pose_features(position: np.ndarray, rotation: np.ndarray, reach: float) -> np.ndarray:
    """Features of wrist poses in the side frame: ``(x / reach, R flattened)``.

    Parameters
    ----------
    position : array-like, shape (..., 3)
        Wrist relative to the shoulder, side-frame coordinates, metres.
    rotation : array-like, shape (..., 3, 3)
        Hand rotation in the side frame.
    reach : float
        Upper arm plus forearm length, metres.

    Returns
    -------
    ndarray, shape (..., 12)
    """
    p = np.asarray(position, dtype=float)
    r = np.asarray(rotation, dtype=float)
    if p.shape[-1:] != (3,):
        raise ValueError(f"Expected `position` to have shape (..., 3), got {p.shape}")
    if r.shape[-2:] != (3, 3):
        raise ValueError(f"Expected `rotation` to have shape (..., 3, 3), got {r.shape}")
    r = np.broadcast_to(r, p.shape[:-1] + (3, 3))
    return np.concatenate([p / float(reach), r.reshape(r.shape[:-2] + (9,))], axis=-1)


def resolve_density_kind(choice: str, model) -> str:
    """The density kind a cost uses for a scene's ``cost.density`` and a model.

    ``"auto"``: `AUTO_KIND` when the model carries a swivel density (a model fitted
    with `romkit fit` on takes), else ``"factorised"`` (e.g. the shipped default
    model, fitted on synthetic takes, has none).

    Parameters
    ----------
    choice : {"auto", "factorised", "joint"}
    model : RomModel or None

    Returns
    -------
    str
        ``"factorised"`` or ``"joint"``.
    """
    if choice not in DENSITY_CHOICES:
        raise ValueError(f"Expected `density` in {DENSITY_CHOICES}, got {choice!r}")
    if choice != "auto":
        return choice
    return AUTO_KIND if getattr(model, "swivel", None) is not None else "factorised"


#: What a scene's ``solver.limits`` may say.
LIMIT_CHOICES = ("auto", "learnt", "jarm", "physical")


def resolve_limits(choice: str, model) -> JointLimits:
    """The feasibility box of the swivel search for a scene's ``solver.limits``.

    ``"learnt"``: the model's learnt box (``model.feasible``, fitted by `romkit fit`);
    ``"jarm"``: JARM 1995; ``"physical"``: the angles' domains; ``"auto"``: the learnt
    box when the model has one, else JARM 1995 (docs/method.md).

    Parameters
    ----------
    choice : {"auto", "learnt", "jarm", "physical"}
    model : RomModel or None

    Returns
    -------
    JointLimits
    """
    if choice not in LIMIT_CHOICES:
        raise ValueError(f"Expected `limits` in {LIMIT_CHOICES}, got {choice!r}")
    learnt = getattr(model, "feasible", None)
    if choice == "learnt" and learnt is None:
        raise ValueError(
            "Expected a ROM model with a learnt feasibility box for `limits: learnt` "
            "(fit one with `romkit fit` on takes), got none"
        )
    if learnt is not None and choice in ("learnt", "auto"):
        return learnt
    if choice == "physical":
        return physical_limits()
    return jarm_1995_limits()


def physical_limits() -> JointLimits:
    """The box of the angle representation's domains: every IK posture is inside it.

    Returns
    -------
    JointLimits
    """
    names = tuple(DEFAULT_PHYSICAL_BOUNDS)
    lo = [DEFAULT_PHYSICAL_BOUNDS[n][0] for n in names]
    hi = [DEFAULT_PHYSICAL_BOUNDS[n][1] for n in names]
    return JointLimits(np.array(lo), np.array(hi), names, "physical domain of the arm angles")


def swivel_density_cost(v: np.ndarray, arm: ArmModel, density) -> np.ndarray:
    """``-log(p(phi | wrist pose) + NLL_FLOOR)`` of arm postures.

    Parameters
    ----------
    v : array-like, shape (..., 7)
        Anatomical angles, radians.
    arm : ArmModel
    density : RomModel or SwivelDensity

    Returns
    -------
    ndarray, shape (...)
    """
    sw = swivel_of(density)
    v = np.asarray(v, dtype=float)
    if v.shape[-1:] != (7,):
        raise ValueError(f"Expected `v` to have shape (..., 7), got {v.shape}")
    fk = arm.forward(v)
    phi = swivel_angle_from_positions(arm, fk.elbow, fk.wrist)
    X = pose_features(
        arm.points_to_side(fk.wrist), arm.rotations_to_side(fk.hand_rotation), arm.reach
    )
    lp = sw.score_samples(X.reshape(-1, X.shape[-1]), phi.reshape(-1)).reshape(v.shape[:-1])
    return -np.logaddexp(lp, np.log(NLL_FLOOR))
