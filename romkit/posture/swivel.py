"""Most natural swivel angle of each candidate wrist pose: scan + golden-section search.

For every candidate wrist pose the arm's posture is a function of the swivel angle
``phi`` only (`romkit.arm.ik.solve_ik`); the search minimises the total naturalness cost
``cost.total(solve_ik(arm, pose, phi).angles)`` over the feasible arcs of ``phi``
(`romkit.arm.feasible.feasible_swivel`: all seven angles within the limits).

Methods
-------
``"golden"``
    The method as published: one golden-section search per candidate, bracketing its
    **longest** feasible arc (an arc through ``phi = +-pi`` counts as one arc; the other
    arcs are ignored). It can miss the minimum when the cost is not unimodal on that
    arc, or when the minimum lies on another arc.
``"robust"`` (default)
    A coarse scan of every feasible arc of every candidate at once (`n_scan` samples
    per full turn, at least 3 per arc, ends included; neighbours between which a joint
    angle jumps by over 20 deg are split, up to 7 times, which resolves the narrow
    features near the shoulder's gimbal lock), then golden-section searches in the
    `n_basins` basins (local minima of the scan) with the lowest scan cost, each
    bracketed by the basin sample's two neighbours. The best point evaluated wins.

In both, the golden-section iterations of all candidates (and basins) run in lockstep:
one vectorised IK + cost evaluation per iteration for every bracket still open. A point
outside the limits (a sliver narrower than the arcs' sampling) costs ``+inf``, so every
answer is within the limits.

Measured against a dense sweep (every 0.05 deg) on 3 x 3000 random reachable candidates
(postures drawn uniformly within the JARM limits, default weights without density):
``robust`` finds the minimum within 1e-6 relative cost on 99.87-99.97 % (every miss is
a feasible sliver narrower than `feasible_swivel`'s 0.5 deg sampling; with
``n_scan=72``, 99.80-99.87 %), ``golden`` on 82-83 %.

Tolerance: `tol` is the final bracket width in radians of ``phi``. Near a smooth
minimum the cost error is of order ``f'' tol^2``, on a boundary of order ``f' tol``;
the default 1e-6 rad is far below the 1e-6 relative cost the method is held to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romkit.arm.costs import NaturalnessCost
from romkit.arm.feasible import feasible_swivel
from romkit.arm.ik import IKReason, PreparedIK, WristPose, solve_ik
from romkit.arm.joint_limits import JointLimits
from romkit.arm.model import ArmModel
from romkit.posture.scan import feasible_arcs, golden_lockstep, group_starts, scan_basins

__all__ = [
    "METHODS",
    "SwivelSearchResult",
    "dense_sweep",
    "infeasible_reasons",
    "search_swivel",
    "wrap_angle",
]

#: Search methods of `search_swivel`.
METHODS = ("robust", "golden")
#: Arc boundaries are moved this far inside (radians): above the bisection error of
#: `feasible_swivel`, so every point searched is within the limits.
ARC_MARGIN = 1e-10
NO_FEASIBLE = "no swivel angle keeps the joints within limits"
NO_FINITE_COST = "the cost is not finite at any feasible swivel angle"


def wrap_angle(phi: np.ndarray) -> np.ndarray:
    """Angles wrapped to ``[-pi, pi)``, same shape."""
    return (np.asarray(phi, dtype=float) + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class SwivelSearchResult:
    """Best swivel angle of each of ``n`` candidate wrist poses.

    Attributes
    ----------
    method : str
    phi : ndarray, shape (n,)
        Swivel angle in ``[-pi, pi)``, radians; NaN for infeasible candidates.
    cost : ndarray, shape (n,)
        Total cost there; ``inf`` for infeasible candidates.
    angles : ndarray, shape (n, 7)
        v0..v6, radians (NaN if infeasible).
    elbow : ndarray, shape (n, 3)
        Elbow joint centre, world coordinates (NaN if infeasible).
    terms : dict of str to ndarray, shape (n,)
        Each cost term, unweighted (NaN if infeasible).
    feasible : ndarray of bool, shape (n,)
    reason : list of str, length n
        Why a candidate is infeasible (``"out of reach by 0.312 m"``, ``"no swivel
        angle keeps the joints within limits (...)"``); ``""`` if feasible.
    iterations : ndarray of int, shape (n,)
        Golden-section iterations of the bracket that gave the answer (0 if infeasible).
    evaluations : ndarray of int, shape (n,)
        Cost evaluations spent on the candidate (scan and all its brackets).
    trace_phi, trace_cost : ndarray, shape (n_iter + 1, n_items)
        Best point so far of every bracket (item) after its initial pair (row 0) and
        after each iteration (repeated once the bracket has converged); ``phi`` unwrapped.
    trace_candidate : ndarray of int, shape (n_items,)
        Candidate of each bracket.
    best : int
        Index of the feasible candidate of least cost, -1 if none is feasible.
    """

    method: str
    phi: np.ndarray
    cost: np.ndarray
    angles: np.ndarray
    elbow: np.ndarray
    terms: dict[str, np.ndarray]
    feasible: np.ndarray
    reason: list[str]
    iterations: np.ndarray
    evaluations: np.ndarray
    trace_phi: np.ndarray
    trace_cost: np.ndarray
    trace_candidate: np.ndarray
    best: int

    def __len__(self) -> int:
        return int(self.phi.size)


def _flat(poses: WristPose) -> WristPose:
    n = int(np.prod(poses.shape, dtype=np.int64))
    return poses.reshape(n)


def infeasible_reasons(
    arm: ArmModel, poses: WristPose, limits: JointLimits, n: int = 720
) -> list[str]:
    """Why each wrist pose has no feasible swivel angle (for poses known to have none).

    Parameters
    ----------
    arm : ArmModel
    poses : WristPose
        Shape (m,).
    limits : JointLimits
    n : int
        Samples of ``phi`` to find the least violation.

    Returns
    -------
    list of str, length m
        ``"out of reach by 0.312 m"``, ``"too close to the shoulder by 0.012 m"`` or
        ``"no swivel angle keeps the joints within limits (least violation at phi =
        40 deg: wrist_radial_deviation 12.3 deg)"``.
    """
    flat = _flat(poses)
    m = flat.shape[0]
    if m == 0:
        return []
    ik0 = solve_ik(arm, flat, 0.0)
    grid = -np.pi + (2 * np.pi / n) * np.arange(n)
    col = WristPose(flat.rotation[:, None], flat.position[:, None])
    v = solve_ik(arm, col, grid).angles  # (m, n, 7)
    over = np.degrees(np.maximum(np.maximum(limits.lower - v, v - limits.upper), 0.0))
    k = np.argmin(over.sum(axis=-1), axis=1)
    out = []
    for i in range(m):
        r = int(ik0.reason[i])
        if r == IKReason.TOO_FAR:
            out.append(f"out of reach by {ik0.miss_distance[i]:.3f} m")
        elif r == IKReason.TOO_CLOSE:
            out.append(f"too close to the shoulder by {ik0.miss_distance[i]:.3f} m")
        else:
            o = over[i, k[i]]
            worst = ", ".join(
                f"{limits.names[j]} {o[j]:.1f} deg" for j in np.argsort(-o) if o[j] > 0
            )
            where = f"least violation at phi = {np.degrees(grid[k[i]]):.0f} deg"
            out.append(f"{NO_FEASIBLE} ({where}: {worst})" if worst else NO_FEASIBLE)
    return out


def _check(method: str, n_scan: int, n_basins: int, tol: float, max_iter: int) -> None:
    if method not in METHODS:
        raise ValueError(f"Expected `method` in {METHODS}, got {method!r}")
    if n_scan < 3:
        raise ValueError(f"Expected `n_scan` >= 3, got {n_scan}")
    if n_basins < 1:
        raise ValueError(f"Expected `n_basins` >= 1, got {n_basins}")
    if not (tol > 0):
        raise ValueError(f"Expected a positive `tol`, got {tol}")
    if max_iter < 0:
        raise ValueError(f"Expected `max_iter` >= 0, got {max_iter}")


def search_swivel(
    arm: ArmModel,
    cost: NaturalnessCost,
    poses: WristPose,
    limits: JointLimits,
    method: str = "robust",
    n_scan: int = 360,
    n_basins: int = 3,
    tol: float = 1e-6,
    max_iter: int = 60,
    n_feasible: int = 720,
) -> SwivelSearchResult:
    """Swivel angle of least total cost for every candidate wrist pose, all at once.

    Parameters
    ----------
    arm : ArmModel
    cost : NaturalnessCost
        Anything with ``total(v)`` and ``terms(v)`` vectorised over (..., 7).
    poses : WristPose
        Candidate wrist poses, shape (n,) (other shapes are flattened, C order).
    limits : JointLimits
        Joint limits defining the feasible swivel arcs.
    method : {"robust", "golden"}
        See the module notes.
    n_scan : int
        ``robust``: scan samples per full turn of ``phi`` (360: every degree; the scan
        is one vectorised call, so its density costs little).
    n_basins : int
        ``robust``: basins refined per candidate.
    tol : float
        Final golden-section bracket width, radians of ``phi``.
    max_iter : int
        Cap on golden-section iterations per bracket (a full turn needs 33 at 1e-6).
    n_feasible : int
        Samples per turn of `feasible_swivel` (arcs narrower than ``2 pi / n_feasible``
        may be missed).

    Returns
    -------
    SwivelSearchResult
    """
    _check(method, n_scan, n_basins, tol, max_iter)
    flat = _flat(poses)
    n = flat.shape[0]

    prepared = PreparedIK(arm, flat)  # the pose-level IK, once for every evaluation

    def f(phi: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ik = prepared.solve(phi, idx)
        c = np.asarray(cost.total(ik.angles), dtype=float)
        # a sliver of violation narrower than the feasible-arc sampling counts as +inf
        return np.where(ik.reachable & limits.contains(ik.angles), c, np.inf), ik.angles

    arcs = feasible_arcs(feasible_swivel(arm, flat, limits, n=n_feasible), ARC_MARGIN)
    evals = np.zeros(n, dtype=np.intp)
    if method == "robust":
        sb = scan_basins(f, arcs, n_scan, n_basins)
        lo, hi, item_pose, phi0, cost0 = sb.lo, sb.hi, sb.pose, sb.phi, sb.cost
        evals[: sb.samples.size] += sb.samples
    else:
        order = np.lexsort((-arcs.lengths, arcs.pose))  # longest arc first, stable on ties
        pick = order[group_starts(arcs.pose[order])]
        lo, hi, item_pose = arcs.starts[pick], arcs.ends[pick], arcs.pose[pick]
        phi0 = cost0 = None
    g = golden_lockstep(f, lo, hi, item_pose, tol, max_iter, phi0, cost0)
    evals += np.bincount(item_pose, g.evaluations, minlength=n).astype(np.intp)
    # winner per candidate: least cost, first item on ties
    order = np.lexsort((np.arange(item_pose.size), g.cost, item_pose))
    win = order[group_starts(item_pose[order])]
    feasible = np.zeros(n, dtype=bool)
    phi = np.full(n, np.nan)
    best_cost = np.full(n, np.inf)
    iterations = np.zeros(n, dtype=np.intp)
    ok = np.isfinite(g.cost[win])
    win = win[ok]
    cand = item_pose[win]
    feasible[cand] = True
    phi[cand] = wrap_angle(g.phi[win])
    iterations[cand] = g.iterations[win]
    angles = np.full((n, 7), np.nan)
    elbow = np.full((n, 3), np.nan)
    names = getattr(cost, "term_names", None) or tuple(cost.terms(np.zeros(7)))
    terms = {k: np.full(n, np.nan) for k in names}
    if cand.size:
        ik = prepared.solve(phi[cand], cand)
        angles[cand], elbow[cand] = ik.angles, ik.elbow
        for k, val in cost.terms(ik.angles).items():
            terms[k][cand] = val
        best_cost[cand] = cost.total(ik.angles)
    reason = [""] * n
    bad = np.flatnonzero(~feasible)
    if bad.size:
        sub = WristPose(flat.rotation[bad], flat.position[bad])
        for i, r in zip(bad, infeasible_reasons(arm, sub, limits, n_feasible), strict=True):
            reason[i] = r
        has_arc = np.isin(bad, arcs.pose)
        for i in bad[has_arc]:  # arcs exist but the cost is not finite on any sample
            reason[i] = NO_FINITE_COST
    best = int(np.argmin(best_cost)) if feasible.any() else -1
    return SwivelSearchResult(
        method=method,
        phi=phi,
        cost=best_cost,
        angles=angles,
        elbow=elbow,
        terms=terms,
        feasible=feasible,
        reason=reason,
        iterations=iterations,
        evaluations=evals,
        trace_phi=g.trace_phi,
        trace_cost=g.trace_cost,
        trace_candidate=item_pose,
        best=best,
    )


def dense_sweep(
    arm: ArmModel,
    cost: NaturalnessCost,
    poses: WristPose,
    limits: JointLimits,
    step_deg: float = 0.05,
    chunk: int = 16,
) -> tuple[np.ndarray, np.ndarray]:
    """Reference minimum by brute force: every ``step_deg`` of ``phi`` within the limits.

    Parameters
    ----------
    arm, cost, poses, limits
        As in `search_swivel`; `poses` shape (n,).
    step_deg : float
        Sweep step, degrees (0.05: 7200 samples per candidate).
    chunk : int
        Candidates evaluated together (bounds memory).

    Returns
    -------
    phi, cost : ndarray, shape (n,)
        Best sample of each candidate; NaN and ``inf`` where no sample is feasible.
    """
    flat = _flat(poses)
    n = flat.shape[0]
    m = round(360.0 / step_deg)
    grid = -np.pi + (2 * np.pi / m) * np.arange(m)
    phi = np.full(n, np.nan)
    best = np.full(n, np.inf)
    for s in range(0, n, chunk):
        sub = WristPose(flat.rotation[s : s + chunk, None], flat.position[s : s + chunk, None])
        ik = solve_ik(arm, sub, grid)
        c = np.where(ik.reachable & limits.contains(ik.angles), cost.total(ik.angles), np.inf)
        k = np.argmin(c, axis=1)
        cb = c[np.arange(c.shape[0]), k]
        best[s : s + chunk] = cb
        phi[s : s + chunk] = np.where(np.isfinite(cb), grid[k], np.nan)
    return phi, best
