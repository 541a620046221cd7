"""Per-candidate reference of `romkit.posture.swivel.search_swivel`, in plain Python loops.

It follows the same algorithm one candidate, one arc, one scan sample and one golden
step at a time, with scalar bookkeeping, so tests can check that the lockstep search
(flat arrays of all candidates and brackets) takes the same decisions. It is slow;
use `search_swivel`.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from romkit.arm.costs import NaturalnessCost
from romkit.arm.feasible import feasible_swivel
from romkit.arm.ik import WristPose, solve_ik
from romkit.arm.joint_limits import JointLimits
from romkit.arm.model import ArmModel
from romkit.posture.scan import GOLDEN_RATIO, REFINE_ANGLE, REFINE_DEPTH, golden_iterations
from romkit.posture.swivel import (
    ARC_MARGIN,
    NO_FINITE_COST,
    SwivelSearchResult,
    _check,
    infeasible_reasons,
    wrap_angle,
)

__all__ = ["search_swivel_single"]


def _arcs(intervals: np.ndarray) -> list[tuple[float, float, bool]]:
    iv = [(float(s), float(e)) for s, e in intervals]
    if len(iv) == 1 and iv[0] == (-math.pi, math.pi):
        return [(-math.pi, math.pi, True)]
    if len(iv) > 1 and iv[0][0] == -math.pi and iv[-1][1] == math.pi:
        iv[-1] = (iv[-1][0], iv[0][1] + 2 * math.pi)
        iv.pop(0)
    out = []
    for s, e in iv:
        mid = 0.5 * (s + e)
        out.append((min(s + ARC_MARGIN, mid), max(e - ARC_MARGIN, mid), False))
    return out


def _scan(f, arcs, n_scan: int, n_basins: int):
    h = 2 * math.pi / n_scan
    basins = []  # (cost, lo, hi, phi) in scan order
    n_evals = 0
    for s, e, periodic in arcs:
        length = e - s
        n = n_scan + 1 if periodic else max(3, math.ceil(length / h - 1e-9) + 1)
        pts = [(p, *f(p)) for p in (s + length * (k / (n - 1)) for k in range(n))]
        for _ in range(REFINE_DEPTH):
            out = [pts[0]]
            for a, b in itertools.pairwise(pts):
                if np.abs(b[2] - a[2]).max() > REFINE_ANGLE:
                    mid = 0.5 * (a[0] + b[0])
                    out.append((mid, *f(mid)))
                out.append(b)
            if len(out) == len(pts):
                break
            pts = out
        n_evals += len(pts)
        phi = [p[0] for p in pts]
        c = [p[1] if math.isfinite(p[1]) else math.inf for p in pts]
        m = len(pts)
        for k in range(m - 1 if periodic else m):  # a periodic arc's last is the first
            if k > 0:
                cl, lo = c[k - 1], phi[k - 1]
            elif periodic:
                cl, lo = c[m - 2], phi[m - 2] - length
            else:
                cl, lo = math.inf, phi[k]
            if k + 1 < m:
                cr, hi = c[k + 1], phi[k + 1]
            else:
                cr, hi = math.inf, phi[k]
            if math.isfinite(c[k]) and c[k] < cl and c[k] <= cr:
                basins.append((c[k], lo, hi, phi[k]))
    basins.sort(key=lambda b: b[0])  # stable: scan order on ties
    return basins[:n_basins], n_evals


def _golden(f, a: float, b: float, tol: float, max_iter: int, phi0: float, c0: float):
    n_it = int(golden_iterations(np.array([b - a]), tol, max_iter)[0])
    g = GOLDEN_RATIO
    x1, x2 = b - g * (b - a), a + g * (b - a)
    f1, f2 = f(x1), f(x2)
    best_p, best_c = phi0, c0
    for x, fx in ((x1, f1), (x2, f2)):
        if fx < best_c:
            best_p, best_c = x, fx
    trace = [(best_p, best_c)]
    for _ in range(n_it):
        if f1 < f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - g * (b - a)
            f1 = new_c = f(x1)
            new = x1
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + g * (b - a)
            f2 = new_c = f(x2)
            new = x2
        if new_c < best_c:
            best_p, best_c = new, new_c
        trace.append((best_p, best_c))
    return best_p, best_c, n_it, trace


def search_swivel_single(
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
    """`search_swivel`, one candidate at a time (same parameters and result).

    The traces are padded per item by repeating its last row, as the lockstep search
    does for converged brackets.
    """
    _check(method, n_scan, n_basins, tol, max_iter)
    flat = poses.reshape(int(np.prod(poses.shape, dtype=np.int64)))
    n = flat.shape[0]
    phi = np.full(n, np.nan)
    iterations = np.zeros(n, dtype=np.intp)
    evals = np.zeros(n, dtype=np.intp)
    traces, owners = [], []
    no_cost = set()
    for i in range(n):
        pose = WristPose(flat.rotation[i : i + 1], flat.position[i : i + 1])

        def f(x: float, pose: WristPose = pose) -> tuple[float, np.ndarray]:
            ik = solve_ik(arm, pose, np.array([x]))
            ok = bool(ik.reachable[0] and limits.contains(ik.angles)[0])
            return (float(cost.total(ik.angles)[0]) if ok else math.inf), ik.angles[0]

        def fc(x: float, f=f) -> float:
            return f(x)[0]

        arcs = _arcs(feasible_swivel(arm, pose, limits, n=n_feasible).intervals(0))
        if method == "robust":
            items, evals[i] = _scan(f, arcs, n_scan, n_basins)
        else:
            items = []
            for s, e, _ in arcs:
                if not items or e - s > items[0][2] - items[0][1]:
                    items = [(math.inf, s, e, math.nan)]
        best = None
        for c0, lo, hi, p0 in items:
            p, c, it, trace = _golden(fc, lo, hi, tol, max_iter, p0, c0)
            evals[i] += 2 + it
            traces.append(trace)
            owners.append(i)
            if best is None or c < best[1]:
                best = (p, c, it)
        if best is not None and math.isfinite(best[1]):
            phi[i], iterations[i] = wrap_angle(best[0]), best[2]
        elif arcs:
            no_cost.add(i)
    feasible = np.isfinite(phi)
    cand = np.flatnonzero(feasible)
    angles = np.full((n, 7), np.nan)
    elbow = np.full((n, 3), np.nan)
    terms = {k: np.full(n, np.nan) for k in cost.term_names}
    total = np.full(n, np.inf)
    for i in cand:
        ik = solve_ik(arm, WristPose(flat.rotation[i], flat.position[i]), phi[i])
        angles[i], elbow[i] = ik.angles, ik.elbow
        for k, val in cost.terms(ik.angles).items():
            terms[k][i] = val
        total[i] = cost.total(ik.angles)
    reason = [""] * n
    for i in np.flatnonzero(~feasible):
        pose = WristPose(flat.rotation[i : i + 1], flat.position[i : i + 1])
        reason[i] = infeasible_reasons(arm, pose, limits, n_feasible)[0]
        if i in no_cost:
            reason[i] = NO_FINITE_COST
    n_rows = max((len(t) for t in traces), default=1)
    trace_phi = np.array([[t[min(r, len(t) - 1)][0] for t in traces] for r in range(n_rows)])
    trace_cost = np.array([[t[min(r, len(t) - 1)][1] for t in traces] for r in range(n_rows)])
    return SwivelSearchResult(
        method=method,
        phi=phi,
        cost=total,
        angles=angles,
        elbow=elbow,
        terms=terms,
        feasible=feasible,
        reason=reason,
        iterations=iterations,
        evaluations=evals,
        trace_phi=trace_phi.reshape(n_rows, len(traces)),
        trace_cost=trace_cost.reshape(n_rows, len(traces)),
        trace_candidate=np.array(owners, dtype=np.intp),
        best=int(np.argmin(total)) if feasible.any() else -1,
    )
