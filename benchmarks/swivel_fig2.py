"""Fig. 2 of the seed, measured with the adopted cost (``validate_swivel --by-subject``).

For held-out frames' recorded wrist poses, the adopted cost (default terms plus the
pose-conditioned density with the fold's weight, JARM box) is sampled along the swivel
circle every `STEP_DEG`; the frame's cost is *unimodal on the feasible arc* when the
sampled cost has exactly one local minimum over the feasible samples (an arc's ends
count as walls). Plain golden section (``method="golden"``: one search on the longest
feasible arc) and the robust search (``"robust"``, the default) succeed when their cost
is within `REL_TOL` (relative, at least `ABS_TOL`) of the dense sweep's minimum or
below it. The trunk is taken as upright (the arm's own up) here.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from romkit.arm import NaturalnessCost, WristPose, solve_ik
from romkit.arm.joint_limits import jarm_1995_limits
from romkit.posture.swivel import search_swivel

STEP_DEG = 0.5
REL_TOL = 1e-6
ABS_TOL = 1e-6
FRAMES_PER_ARM = 12


def local_minima(c: np.ndarray) -> np.ndarray:
    """Number of local minima of each row over its finite (feasible) samples, circularly."""
    left, right = np.roll(c, 1, axis=1), np.roll(c, -1, axis=1)
    fin = np.isfinite(c)
    return np.sum(fin & (c <= left) & (c < right), axis=1)


def measure(arm_rec, density, weights: dict, rng: np.random.Generator) -> dict:
    """Counts for up to `FRAMES_PER_ARM` frames of one held-out arm."""
    rec = arm_rec
    arm = dataclasses.replace(rec.arm, up=rec.arm.thorax[:, 1])
    lim = jarm_1995_limits()
    cost = NaturalnessCost(arm, lim, weights, density=density, density_kind="joint")
    n = rec.phi.size
    idx = np.sort(rng.choice(n, min(n, FRAMES_PER_ARM), replace=False))
    pose = WristPose(rec.pose.rotation[idx], rec.pose.position[idx])
    m = round(360.0 / STEP_DEG)
    grid = -np.pi + (2 * np.pi / m) * np.arange(m)
    ik = solve_ik(arm, WristPose(pose.rotation[:, None], pose.position[:, None]), grid)
    c = np.where(ik.reachable & lim.contains(ik.angles), cost.total(ik.angles), np.inf)
    feasible = np.isfinite(c).any(axis=1)
    best = np.min(c, axis=1)
    out = {
        "frames": int(feasible.sum()),
        "unimodal": int(np.sum(feasible & (local_minima(c) == 1))),
    }
    for method in ("golden", "robust"):
        r = search_swivel(arm, cost, pose, lim, method=method)
        got = np.where(r.feasible, r.cost, np.inf)
        ok = got <= best + np.maximum(REL_TOL * np.abs(best), ABS_TOL)
        out[method] = int(np.sum(ok & feasible))
    return out
