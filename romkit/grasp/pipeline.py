"""Solving a grasp scene: candidates, hand closing, swivel search, the winner.

For the grasp point and type of a scene, the grasp frame (Z the outward normal, X
the axis the fingers wrap around) is turned about its Y and Z axes to give the
candidates; for each the grasp type's palm placement gives a wrist pose, the hand
model closes the fingers on the object, and the swivel angle of least naturalness
cost is searched (all candidates in lockstep). A candidate is feasible when the
arm reaches it within the joint limits and the hand closes on the object without
penetrating it by more than 1 mm; the feasible candidate of least cost wins.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from romkit.arm.costs import NaturalnessCost
from romkit.arm.ik import WristPose
from romkit.arm.joint_limits import JointLimits, jarm_1995_limits
from romkit.arm.model import ArmModel
from romkit.grasp.closing import HandGrasp, close_hand
from romkit.grasp.frames import candidate_angles, candidate_rotations, candidate_wrist_poses
from romkit.grasp.frames import grasp_frame as make_grasp_frame
from romkit.grasp.grasp_types import (
    GRASP_TYPES,
    check_suitability,
    primitive_size,
    wrist_in_grasp_frame,
)
from romkit.grasp.hand import HandModel
from romkit.posture.swivel import SwivelSearchResult, search_swivel

__all__ = ["PENETRATION_TOLERANCE", "GraspResult", "solve_grasp", "wrap_axis_for"]

#: Largest overlap of a finger or palm segment with the object, metres.
PENETRATION_TOLERANCE = 1e-3


def wrap_axis_for(primitive, normal: np.ndarray, up: np.ndarray) -> np.ndarray:
    """The axis the fingers wrap around at a grasp point.

    The axis of a cylinder or capsule; for a box, its longest axis not along the
    normal; for a sphere, the horizontal direction across the normal (world X
    when the normal is vertical).
    """
    n = np.asarray(normal, dtype=float)
    kind = primitive.kind
    if kind in ("cylinder", "capsule"):
        return np.asarray(primitive.axis, dtype=float)
    if kind == "box":
        axes = np.asarray(primitive.rotation, dtype=float).T
        ext = np.asarray(primitive.half_extents, dtype=float).copy()
        ext[np.abs(axes @ n) > 0.9] = -1.0  # not the axis along the normal
        return axes[int(np.argmax(ext))]
    across = np.cross(up, n)
    if np.linalg.norm(across) < 1e-6:
        return np.array([1.0, 0.0, 0.0])
    return across / np.linalg.norm(across)


@dataclass
class GraspResult:
    """The outcome of solving a grasp.

    Attributes
    ----------
    success : bool
        Whether any candidate is feasible.
    reason : str
        Why none is, when `success` is False.
    side : str
    grasp_type : str
    point, normal : ndarray, shape (3,)
        Grasp point and outward normal, world, metres.
    frame : ndarray, shape (3, 3)
        Grasp frame (columns X, Y, Z).
    arm : ArmModel
    best : int
        Winning candidate, -1 if none.
    candidate_axis : ndarray of str, shape (n,)
        Axis each candidate turns the grasp frame about.
    candidate_angle : ndarray, shape (n,)
        Its angle, radians.
    poses : WristPose
        Candidate wrist poses, shape (n,).
    hand : HandGrasp
        Finger closing of every candidate.
    search : SwivelSearchResult
        Swivel search of every candidate (phi, cost, angles, elbow, terms, traces).
    feasible : ndarray of bool, shape (n,)
    reasons : list of str
        Why each infeasible candidate is ("" if feasible).
    extra : dict
        ``cost`` (the NaturalnessCost), ``limits``, ``primitive`` and ``hand`` used.
    """

    success: bool
    reason: str
    side: str
    grasp_type: str
    point: np.ndarray
    normal: np.ndarray
    frame: np.ndarray
    arm: ArmModel
    best: int
    candidate_axis: np.ndarray
    candidate_angle: np.ndarray
    poses: WristPose
    hand: HandGrasp
    search: SwivelSearchResult
    feasible: np.ndarray
    reasons: list[str]
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def n_candidates(self) -> int:
        return int(self.feasible.size)

    @property
    def cost(self) -> float:
        """Total cost of the winner (inf if none)."""
        return float(self.search.cost[self.best]) if self.best >= 0 else float("inf")

    @property
    def angles(self) -> np.ndarray:
        """The winner's 7 arm angles, radians, shape (7,) (NaN if none)."""
        return self.search.angles[self.best] if self.best >= 0 else np.full(7, np.nan)


def _hand_reasons(hand: HandGrasp) -> list[str]:
    out = []
    for pen, complete in zip(np.ravel(hand.penetration), np.ravel(hand.complete), strict=True):
        if pen > PENETRATION_TOLERANCE:
            out.append(f"the hand penetrates the object by {1000 * pen:.1f} mm")
        elif not complete:
            out.append("the fingers cannot close on the object (required contacts missing)")
        else:
            out.append("")
    return out


def solve_grasp(
    arm: ArmModel,
    cost: NaturalnessCost,
    primitive,
    point: np.ndarray,
    normal: np.ndarray,
    grasp_type: str,
    hand: HandModel,
    *,
    limits: JointLimits | None = None,
    axes: tuple[str, ...] = ("Y", "Z"),
    range_rad: tuple[float, float] = (-np.pi / 2, np.pi / 2),
    step_rad: float = np.pi / 12,
    method: str = "robust",
    n_scan: int = 360,
    n_basins: int = 3,
    tol: float = 1e-6,
    max_iter: int = 60,
) -> GraspResult:
    """Solve one arm's grasp of a primitive at a surface point.

    Parameters
    ----------
    arm : ArmModel
    cost : NaturalnessCost
    primitive : romkit.grasp.primitives primitive
    point, normal : array-like, shape (3,)
        Grasp point on the surface and its outward normal, world, metres.
    grasp_type : str
        A key of `romkit.grasp.grasp_types.GRASP_TYPES` (Kamakura's PoS, Tpd, ...).
    hand : HandModel
        Of the same side as `arm`.
    limits : JointLimits, optional
        Joint limits of the arm (JARM 1995 by default).
    axes, range_rad, step_rad
        The candidate rotations of the grasp frame.
    method, n_scan, n_basins, tol, max_iter
        The swivel search (`romkit.posture.swivel.search_swivel`).

    Raises
    ------
    ValueError
        If the grasp type is unknown or does not suit the primitive's shape.
    """
    if grasp_type not in GRASP_TYPES:
        raise ValueError(f"Expected a grasp type in {sorted(GRASP_TYPES)}, got {grasp_type!r}")
    gt = GRASP_TYPES[grasp_type]
    check_suitability(gt, primitive.kind)
    limits = jarm_1995_limits() if limits is None else limits
    point = np.asarray(point, dtype=float)
    normal = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    frame = make_grasp_frame(point, normal, wrap_axis_for(primitive, normal, arm.up))
    deg = (float(np.degrees(range_rad[0])), float(np.degrees(range_rad[1])))
    step = float(np.degrees(step_rad))
    rotations = candidate_rotations(axes, deg, step)
    names, angles = candidate_angles(axes, deg, step)
    wg = wrist_in_grasp_frame(gt, hand, primitive_size(primitive, normal))
    poses = candidate_wrist_poses(frame, point, rotations, wg)
    grip = close_hand(hand, gt, primitive, poses.rotation, poses.position)
    search = search_swivel(
        arm, cost, poses, limits, method=method, n_scan=n_scan, n_basins=n_basins, tol=tol,
        max_iter=max_iter,
    )  # fmt: skip
    hand_reasons = _hand_reasons(grip)
    reasons = [r or h for r, h in zip(search.reason, hand_reasons, strict=True)]
    feasible = search.feasible & np.array([h == "" for h in hand_reasons])
    best = int(np.argmin(np.where(feasible, search.cost, np.inf))) if feasible.any() else -1
    reason = ""
    if best < 0:
        kinds = sorted({r.split(" by ")[0] for r in reasons if r})
        reason = f"no feasible candidate out of {feasible.size}: " + "; ".join(kinds)
    return GraspResult(
        best >= 0, reason, arm.side, grasp_type, point, normal, frame, arm, best,
        np.asarray(names), np.radians(angles), poses, grip, search, feasible, reasons,
        {"cost": cost, "limits": limits, "primitive": primitive, "hand": hand},
    )  # fmt: skip
