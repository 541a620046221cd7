"""Fitting a swing-twist density with numpy only: statistics, bandwidths, table, state.

What `romkit.rom.density.SwingTwistDensity` does to fit, without the estimator: the
estimator (a scikit-learn `BaseEstimator`, whose import costs about a second) calls these
functions, and `romkit fit` (`romkit.rom.fitting`, `RomModel.fit`) calls them directly, so
fitting a model imports no scikit-learn. `romkit.rom.density_state.state_of_density`
takes a `FittedTable` as it takes a fitted `SwingTwistDensity`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from romkit.rom.density_bandwidth import select_bandwidths
from romkit.rom.grid import SwingTwistGrid, SwingTwistStats, bone_frame, smooth_table
from romkit.rom.swing_twist import swing_twist_from_quat

__all__ = ["DENSITY_DEFAULTS", "FittedTable", "fit_table", "quat_stats", "stats_of_bone"]

#: `SwingTwistDensity`'s defaults, for the parameters these functions take.
DENSITY_DEFAULTS: dict[str, Any] = {
    "bandwidth": "cv",
    "twist_bandwidth": "cv",
    "cv": 5,
    "cv_max_samples": 2000,
    "grid": (180, 360, 120),
    "keep_samples": True,
    "singular_tol": 1e-6,
    "random_state": 0,
}


def quat_stats(
    q: np.ndarray,
    axis: Any,
    w: np.ndarray | None = None,
    *,
    grid: tuple[int, int, int] = DENSITY_DEFAULTS["grid"],
    cv_max_samples: int = DENSITY_DEFAULTS["cv_max_samples"],
    keep_samples: bool = DENSITY_DEFAULTS["keep_samples"],
    singular_tol: float = DENSITY_DEFAULTS["singular_tol"],
    random_state: Any = DENSITY_DEFAULTS["random_state"],
) -> SwingTwistStats:
    """Statistics of quaternions about a bone axis (`SwingTwistDensity.accumulate`).

    Parameters
    ----------
    q : ndarray, shape (n, 4)
        Quaternions, scalar-last, finite.
    axis : array-like, shape (3,)
        Bone axis at rest (the twist axis).
    w : ndarray, shape (n,), optional
        Non-negative weights (default ones).
    grid, cv_max_samples, keep_samples, singular_tol, random_state
        As `SwingTwistDensity`'s parameters.

    Returns
    -------
    SwingTwistStats
    """
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != 4 or q.shape[0] < 1:
        raise ValueError(f"Expected `X` to have shape (n >= 1, 4), got {q.shape}")
    bad = np.flatnonzero(~np.isfinite(q).all(axis=1))
    if bad.size:
        raise ValueError(f"Expected `X` to hold finite quaternions, got NaN or inf in row {bad[0]}")
    w = np.ones(q.shape[0]) if w is None else np.asarray(w, dtype=float)
    f = bone_frame(axis)
    d, tau, sing = swing_twist_from_quat(q, f[2], singular_tol)
    return stats_of_bone(d @ f.T, tau, w, sing, f, grid=grid, cv_max_samples=cv_max_samples,
                         keep_samples=keep_samples, random_state=random_state)  # fmt: skip


def stats_of_bone(
    d_bone: np.ndarray,
    tau: np.ndarray,
    w: np.ndarray,
    sing: np.ndarray,
    frame: np.ndarray,
    *,
    grid: tuple[int, int, int],
    cv_max_samples: int,
    keep_samples: bool,
    random_state: Any,
) -> SwingTwistStats:
    """Statistics of bone-frame swing directions and twists, singular samples left out.

    Parameters
    ----------
    d_bone : ndarray, shape (n, 3)
        Unit swing directions in the bone frame.
    tau : ndarray, shape (n,)
        Twists, radians.
    w : ndarray, shape (n,)
        Non-negative weights.
    sing : ndarray of bool, shape (n,)
        Singular samples (dropped, counted in ``extra["n_singular"]``).
    frame : ndarray, shape (3, 3)
        The bone frame (`bone_frame`).
    grid, cv_max_samples, keep_samples, random_state
        As `SwingTwistDensity`'s parameters.

    Returns
    -------
    SwingTwistStats
    """
    ok = ~sing & (w > 0)
    st = SwingTwistStats.from_samples(
        d_bone[ok], tau[ok], w[ok], SwingTwistGrid(*grid), frame, cv_max_samples, random_state
    )
    st.extra["n_singular"] = int(np.count_nonzero(sing))
    if keep_samples:
        st.extra["samples"] = (d_bone[ok], tau[ok], w[ok])
    return st


class FittedTable:
    """A density fitted from statistics: bandwidths (chosen, then capped) and the table.

    Holds what `SwingTwistDensity.fit_stats` sets, under the same names, so
    `romkit.rom.density_state.state_of_density` takes either.

    Parameters
    ----------
    stats : SwingTwistStats
        Merged statistics with their kept subsample.
    bandwidth, twist_bandwidth, cv, cv_max_samples, singular_tol
        As `SwingTwistDensity`'s parameters.

    Attributes
    ----------
    bandwidth_, twist_bandwidth_ : float
        The concentrations of the table, capped at one table cell.
    bandwidth_capped_ : tuple of bool
        Whether they were capped.
    cv_bandwidths_, cv_scores_, cv_twist_bandwidths_, cv_twist_scores_ : ndarray
        Grids searched and mean held-out log-likelihoods (empty when not ``"cv"``).
    table_ : ndarray, float32
        `smooth_table` of the statistics.
    stats_ : SwingTwistStats
    frame_, grid_, n_frames_, n_singular_
        The statistics' bone frame, grid, samples and singular samples.
    """

    def __init__(
        self,
        stats: SwingTwistStats,
        bandwidth: Any = "cv",
        twist_bandwidth: Any = "cv",
        cv: Any = 5,
        cv_max_samples: int = DENSITY_DEFAULTS["cv_max_samples"],
        singular_tol: float = DENSITY_DEFAULTS["singular_tol"],
    ) -> None:
        if stats.total_weight <= 0:
            raise ValueError("Expected statistics of at least one non-singular sample")
        self.bandwidth, self.twist_bandwidth, self.cv = bandwidth, twist_bandwidth, cv
        self.cv_max_samples, self.singular_tol = cv_max_samples, singular_tol
        chosen = select_bandwidths(stats, bandwidth, twist_bandwidth, cv)
        self.cv_bandwidths_, self.cv_scores_ = chosen.cv_bandwidths, chosen.cv_scores
        self.cv_twist_bandwidths_ = chosen.cv_twist_bandwidths
        self.cv_twist_scores_ = chosen.cv_twist_scores
        # A kernel narrower than a table cell means nothing for the table (and makes
        # the density spiky): cap the concentrations at one cell's spread.
        d_theta, _, d_tau = stats.grid.spacing
        kappa_max, nu_max = 1.0 / d_theta**2, 1.0 / d_tau**2
        kappa, nu = chosen.kappa, chosen.nu
        self.bandwidth_capped_ = (bool(kappa > kappa_max), bool(nu > nu_max))
        self.bandwidth_ = float(min(kappa, kappa_max))
        self.twist_bandwidth_ = float(min(nu, nu_max))
        self.stats_ = stats
        self.frame_, self.grid_ = stats.frame, stats.grid
        self.n_frames_ = stats.n_frames
        self.n_singular_ = int(stats.extra.get("n_singular", 0))
        self.table_ = smooth_table(stats.counts, stats.grid, self.bandwidth_, self.twist_bandwidth_)


def fit_table(stats: SwingTwistStats, params: dict[str, Any] | None = None) -> FittedTable:
    """Bandwidths and table of statistics (`SwingTwistDensity.fit_stats`).

    Parameters
    ----------
    stats : SwingTwistStats
        Merged statistics with their kept subsample.
    params : dict, optional
        `SwingTwistDensity` parameters (defaults `DENSITY_DEFAULTS`); ``axis``, ``grid``,
        ``keep_samples`` and ``random_state`` are the statistics' and are ignored here.

    Returns
    -------
    FittedTable
    """
    unknown = set(params or {}) - set(DENSITY_DEFAULTS) - {"axis"}
    if unknown:
        raise TypeError(f"Unknown SwingTwistDensity parameter(s): {sorted(unknown)}")
    p = {**DENSITY_DEFAULTS, **(params or {})}
    return FittedTable(stats, p["bandwidth"], p["twist_bandwidth"], p["cv"],
                       p["cv_max_samples"], p["singular_tol"])  # fmt: skip
