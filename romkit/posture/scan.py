"""Numerical kernels of the swivel search: feasible arcs, coarse scan, lockstep golden section.

Everything here works on flat arrays of *items* (feasible arcs, scan samples, brackets),
each tagged with the index of the wrist pose it belongs to, so that all candidates are
processed together. `romkit.posture.swivel` assembles them into `search_swivel`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from romkit.arm.feasible import FeasibleSwivel

__all__ = [
    "GOLDEN_RATIO",
    "Arcs",
    "GoldenTrace",
    "ScanBasins",
    "feasible_arcs",
    "golden_iterations",
    "golden_lockstep",
    "group_starts",
    "scan_basins",
]

#: ``(sqrt(5) - 1) / 2``: each golden-section iteration shrinks the bracket by this factor.
GOLDEN_RATIO = (np.sqrt(5.0) - 1.0) / 2.0

#: Evaluator of the kernels: ``f(phi, pose_index) -> (cost, angles)``, shapes (k,), (k, 7).
EvalFn = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
#: Neighbouring scan samples whose angles differ by more than this (radians) are split.
REFINE_ANGLE = np.radians(20.0)
#: At most this many splits (5 deg / 2^7 = 0.04 deg with the default scan).
REFINE_DEPTH = 7


@dataclass(frozen=True)
class Arcs:
    """Feasible arcs of ``phi``, one row per arc, sorted by pose then start.

    Attributes
    ----------
    starts, ends : ndarray, shape (k,)
        ``starts <= ends``; an arc through ``phi = +-pi`` is one arc with ``ends > pi``.
    pose : ndarray of int, shape (k,)
        Flat index of the pose each arc belongs to.
    periodic : ndarray of bool, shape (k,)
        The arc is the whole circle (``ends = starts + 2 pi``): no boundary.
    """

    starts: np.ndarray
    ends: np.ndarray
    pose: np.ndarray
    periodic: np.ndarray

    @property
    def lengths(self) -> np.ndarray:
        """``ends - starts``, shape (k,)."""
        return self.ends - self.starts


@dataclass(frozen=True)
class ScanBasins:
    """Basins found by `scan_basins`, ``m`` of them, sorted by pose, then scan cost.

    Attributes
    ----------
    lo, hi : ndarray, shape (m,)
        Brackets.
    pose : ndarray of int, shape (m,)
    phi, cost : ndarray, shape (m,)
        The basin's scan sample.
    samples : ndarray of int, shape (max pose + 1,)
        Cost evaluations of the scan, per pose.
    """

    lo: np.ndarray
    hi: np.ndarray
    pose: np.ndarray
    phi: np.ndarray
    cost: np.ndarray
    samples: np.ndarray


def group_starts(keys: np.ndarray) -> np.ndarray:
    """Mask of the first element of each run of equal `keys` (sorted), shape (k,)."""
    keys = np.asarray(keys)
    out = np.ones(keys.size, dtype=bool)
    out[1:] = keys[1:] != keys[:-1]
    return out


def feasible_arcs(fs: FeasibleSwivel, margin: float = 0.0) -> Arcs:
    """Arcs of `fs` with the two pieces of an arc through ``+-pi`` joined.

    Parameters
    ----------
    fs : FeasibleSwivel
    margin : float
        Each true boundary is moved this far (radians) into its arc, so that points of
        the arc are inside the limits despite the boundary's bisection error (an arc
        narrower than ``2 margin`` shrinks to its midpoint).

    Returns
    -------
    Arcs
    """
    s, e, p = fs.starts.astype(float), fs.ends.astype(float), fs.pose_index.astype(np.intp)
    if s.size == 0:
        empty = np.zeros(0)
        return Arcs(empty, empty, np.zeros(0, dtype=np.intp), np.zeros(0, dtype=bool))
    first = group_starts(p)
    last = np.append(first[1:], True) if first.size else first
    periodic = (s == -np.pi) & (e == np.pi)
    # the arc ending at +pi and the one starting at -pi (the first of the pose) join
    first_idx = np.flatnonzero(first)
    last_idx = np.flatnonzero(last)
    join = (s[first_idx] == -np.pi) & (e[last_idx] == np.pi) & (first_idx != last_idx)
    e = e.copy()
    e[last_idx[join]] = e[first_idx[join]] + 2 * np.pi
    keep = np.ones(s.size, dtype=bool)
    keep[first_idx[join]] = False
    s, e, p, periodic = s[keep], e[keep], p[keep], periodic[keep]
    if margin > 0:
        mid = 0.5 * (s + e)
        s = np.where(periodic, s, np.minimum(s + margin, mid))
        e = np.where(periodic, e, np.maximum(e - margin, mid))
    return Arcs(s, e, p, periodic)


def _sort_samples(seg, phi, c, v):
    order = np.lexsort((phi, seg))
    return seg[order], phi[order], c[order], v[order]


def scan_basins(
    f: EvalFn,
    arcs: Arcs,
    n_scan: int,
    n_basins: int,
    refine_angle: float = REFINE_ANGLE,
    refine_depth: int = REFINE_DEPTH,
) -> ScanBasins:
    """Coarse scan of every arc at once, and the best few local minima of each pose.

    Each arc gets ``max(3, ceil(length / h) + 1)`` evenly spaced samples, ends included,
    with ``h = 2 pi / n_scan`` (so even a narrow arc is scanned); a periodic arc gets
    ``n_scan + 1`` (the last one is the first turned by ``2 pi``). Then, up to
    `refine_depth` times, the midpoint of every pair of neighbours between which some
    joint angle moves by more than `refine_angle` is added: near the shoulder's gimbal
    lock (humerus along the thorax's lateral axis) the Euler angles, and with them the
    cost, swing over a tiny range of ``phi``. A sample is a basin when its cost is
    finite, below its left neighbour's and not above its right neighbour's (a missing
    neighbour at an arc's end counts as ``+inf``, so a minimum on a boundary is a
    basin). Its bracket reaches from its left to its right neighbour (to itself at an
    arc's end).

    Parameters
    ----------
    f : callable
        ``f(phi, pose) -> (cost, angles)``, shapes (k,) and (k, 7).
    arcs : Arcs
    n_scan : int
        Samples of a full circle.
    n_basins : int
        Basins kept per pose, those with the lowest scan cost.
    refine_angle : float
        Radians.
    refine_depth : int

    Returns
    -------
    ScanBasins
    """
    h = 2 * np.pi / n_scan
    length = arcs.lengths
    n = np.where(arcs.periodic, n_scan + 1, np.maximum(3, np.ceil(length / h - 1e-9) + 1))
    n = n.astype(np.intp)
    seg = np.repeat(np.arange(n.size), n)
    k = np.arange(seg.size) - (np.cumsum(n) - n)[seg]
    phi = arcs.starts[seg] + length[seg] * (k / (n - 1)[seg])
    c, v = f(phi, arcs.pose[seg])
    for _ in range(refine_depth):
        same = seg[1:] == seg[:-1]
        jump = np.abs(v[1:] - v[:-1]).max(axis=-1) > refine_angle
        pair = np.flatnonzero(same & jump)
        if pair.size == 0:
            break
        mid = 0.5 * (phi[pair] + phi[pair + 1])
        cm, vm = f(mid, arcs.pose[seg[pair]])
        seg, phi, c, v = _sort_samples(
            np.concatenate([seg, seg[pair]]),
            np.concatenate([phi, mid]),
            np.concatenate([c, cm]),
            np.concatenate([v, vm]),
        )
    c = np.where(np.isfinite(c), c, np.inf)
    m = seg.size
    idx = np.arange(m)
    first = group_starts(seg)
    last = np.append(first[1:], True) if first.size else first
    per = arcs.periodic[seg]
    last_of = np.flatnonzero(last)[np.cumsum(first) - 1]  # index of the arc's last sample
    has_left = ~first | per
    has_right = ~last
    left = np.where(first, last_of - 1, idx - 1)  # periodic: the sample before the twin
    left = np.where(has_left, left, idx)
    right = np.where(has_right, idx + 1, idx)
    c_left = np.where(has_left, c[left], np.inf)
    c_right = np.where(has_right, c[right], np.inf)
    basin = np.isfinite(c) & (c < c_left) & (c <= c_right) & ~(per & last)
    lo = np.where(first & per, phi[left] - length[seg], phi[left])
    hi = phi[right]
    pose = arcs.pose[seg]
    b = np.flatnonzero(basin)
    b = b[np.lexsort((c[b], pose[b]))]
    start = group_starts(pose[b])
    group_first = np.maximum.accumulate(np.where(start, np.arange(b.size), 0))
    b = b[np.arange(b.size) - group_first < n_basins]
    samples = np.bincount(pose, minlength=int(arcs.pose.max(initial=-1)) + 1)
    return ScanBasins(lo[b], hi[b], pose[b], phi[b], c[b], samples)


def golden_iterations(width: np.ndarray, tol: float, max_iter: int) -> np.ndarray:
    """Golden-section iterations that shrink brackets of `width` below `tol`.

    Each iteration shrinks a bracket by `GOLDEN_RATIO`; the count is the least ``i``
    with ``width * GOLDEN_RATIO ** i <= tol``, clipped to ``[0, max_iter]``.

    Parameters
    ----------
    width : ndarray, shape (m,)
    tol : float
    max_iter : int

    Returns
    -------
    ndarray of int, shape (m,)
    """
    width = np.asarray(width, dtype=float)
    with np.errstate(divide="ignore"):
        need = np.ceil(np.log(tol / np.maximum(width, 1e-300)) / np.log(GOLDEN_RATIO) - 1e-9)
    return np.clip(np.where(width > tol, need, 0), 0, max_iter).astype(np.intp)


@dataclass(frozen=True)
class GoldenTrace:
    """Outcome of `golden_lockstep` for ``m`` brackets.

    Attributes
    ----------
    phi, cost : ndarray, shape (m,)
        Best point evaluated in each bracket (including the given start point).
    iterations : ndarray of int, shape (m,)
    evaluations : ndarray of int, shape (m,)
        Cost evaluations (``2 + iterations``).
    trace_phi, trace_cost : ndarray, shape (n_iter + 1, m)
        Best point so far after the initial pair (row 0) and after each iteration; a
        bracket that has converged repeats its last value.
    """

    phi: np.ndarray
    cost: np.ndarray
    iterations: np.ndarray
    evaluations: np.ndarray
    trace_phi: np.ndarray
    trace_cost: np.ndarray


def golden_lockstep(
    f: EvalFn,
    lo: np.ndarray,
    hi: np.ndarray,
    pose: np.ndarray,
    tol: float,
    max_iter: int,
    phi0: np.ndarray | None = None,
    cost0: np.ndarray | None = None,
) -> GoldenTrace:
    """Golden-section search on many brackets at once, one vectorised step per iteration.

    Bracket ``[a, b]`` with interior points ``x1 = b - g (b - a)``, ``x2 = a + g (b - a)``
    (``g = GOLDEN_RATIO``): if ``f(x1) < f(x2)`` the bracket becomes ``[a, x2]`` and a new
    ``x1`` is evaluated, else ``[x1, b]`` and a new ``x2``. Each bracket runs
    `golden_iterations` iterations (its width below `tol`); all active brackets are
    evaluated in one call of `f` per iteration.

    Parameters
    ----------
    f : callable
        ``f(phi, pose) -> (cost, angles)``, shapes (k,) and (k, 7); the angles are unused.
    lo, hi : ndarray, shape (m,)
        Brackets, ``lo <= hi``.
    pose : ndarray of int, shape (m,)
    tol : float
        Final bracket width, radians.
    max_iter : int
    phi0, cost0 : ndarray, shape (m,), optional
        A point already evaluated in each bracket (the scan sample), kept if best.

    Returns
    -------
    GoldenTrace
    """
    lo, hi = np.asarray(lo, dtype=float).copy(), np.asarray(hi, dtype=float).copy()
    m = lo.size
    n_it = golden_iterations(hi - lo, tol, max_iter)
    w = hi - lo
    x1, x2 = hi - GOLDEN_RATIO * w, lo + GOLDEN_RATIO * w
    both = f(np.concatenate([x1, x2]), np.concatenate([pose, pose]))[0]
    f1, f2 = both[:m].copy(), both[m:].copy()
    best_c = np.full(m, np.inf) if cost0 is None else np.asarray(cost0, dtype=float).copy()
    best_p = np.full(m, np.nan) if phi0 is None else np.asarray(phi0, dtype=float).copy()
    for x, fx in ((x1, f1), (x2, f2)):
        better = fx < best_c
        best_c = np.where(better, fx, best_c)
        best_p = np.where(better, x, best_p)
    n_rows = int(n_it.max(initial=0)) + 1
    trace_p = np.empty((n_rows, m))
    trace_c = np.empty((n_rows, m))
    trace_p[0], trace_c[0] = best_p, best_c
    for i in range(1, n_rows):
        act = np.flatnonzero(n_it >= i)
        a, b = lo[act], hi[act]
        p1, p2, c1, c2 = x1[act], x2[act], f1[act], f2[act]
        left = c1 < c2
        b = np.where(left, p2, b)
        a = np.where(left, a, p1)
        new = np.where(left, b - GOLDEN_RATIO * (b - a), a + GOLDEN_RATIO * (b - a))
        fn = f(new, pose[act])[0]
        lo[act], hi[act] = a, b
        x1[act] = np.where(left, new, p2)
        x2[act] = np.where(left, p1, new)
        f1[act] = np.where(left, fn, c2)
        f2[act] = np.where(left, c1, fn)
        better = fn < best_c[act]
        best_c[act] = np.where(better, fn, best_c[act])
        best_p[act] = np.where(better, new, best_p[act])
        trace_p[i], trace_c[i] = best_p, best_c
    return GoldenTrace(best_p, best_c, n_it, n_it + 2, trace_p, trace_c)
