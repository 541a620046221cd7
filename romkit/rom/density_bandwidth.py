"""Bandwidths of a swing-twist density: held-out likelihood over a grid, or rules of thumb.

Used by `romkit.rom.density.SwingTwistDensity.fit_stats`; the cross-validation runs on the
kept subsample of the statistics (``keep_dir``, ``keep_tau``, ``keep_w``, at most
``max_keep``, 2000, samples), so its cost does not grow with the take. Each candidate's
held-out log-likelihood is the weighted mean over `CV_HELDOUT_ROWS` evenly strided samples
of the subsample (every fold in proportion), each scored by all samples of the other
folds: an unbiased estimate of the mean over all of them at half the cost (on the
CMU, OptiTrack, Mixamo and iClone takes of ``../shared``, 59 of 60 choices equal the
all-samples ones; the other is one grid step away, both beyond the table's cap).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romkit.rom.grid import SwingTwistStats
from romkit.rom.kernels_cv import fold_labels, heldout_scores, subsample_index
from romkit.rom.kernels_rot import (
    CV_FACTORS,
    rot_kappa_circle,
    rot_kappa_sphere,
    vm_kappa_estimate,
    vmf_kappa_estimate,
)
from romkit.rom.norms import log_vm_norm, log_vmf_norm

__all__ = ["CV_HELDOUT_ROWS", "Bandwidths", "select_bandwidths"]

#: Held-out samples scored per candidate bandwidth (evenly strided over the subsample).
CV_HELDOUT_ROWS = 1000


@dataclass(frozen=True)
class Bandwidths:
    """The chosen concentrations and, where cross-validated, the grids and scores.

    Parameters
    ----------
    kappa, nu : float
        vMF concentration of the swing kernel and von Mises concentration of the twist
        kernel (before the cap at one table cell).
    cv_bandwidths, cv_scores : ndarray, shape (k,)
        The swing grid and its mean held-out log-likelihoods (empty when not
        cross-validated).
    cv_twist_bandwidths, cv_twist_scores : ndarray, shape (k,)
        The same for the twist.
    """

    kappa: float
    nu: float
    cv_bandwidths: np.ndarray
    cv_scores: np.ndarray
    cv_twist_bandwidths: np.ndarray
    cv_twist_scores: np.ndarray


def select_bandwidths(
    stats: SwingTwistStats,
    bandwidth: str | float,
    twist_bandwidth: str | float,
    cv: object,
    heldout_rows: int = CV_HELDOUT_ROWS,
) -> Bandwidths:
    """Concentrations of the swing and twist kernels for these statistics.

    Parameters
    ----------
    stats : SwingTwistStats
        Merged statistics with their kept subsample.
    bandwidth, twist_bandwidth : {"cv", "rot"} or float
        ``"cv"``: the grid point of best held-out likelihood (``rot * CV_FACTORS``);
        ``"rot"``: the rule of thumb; a float: that concentration.
    cv : int or cross-validation splitter
        The folds (fewer samples than folds fall back to the rule of thumb).
    heldout_rows : int
        Held-out samples scored per candidate (all when the subsample has no more).

    Returns
    -------
    Bandwidths
    """
    d, tau, w = stats.keep_dir, stats.keep_tau, stats.keep_w
    m = d.shape[0]
    sphere_grid = sphere_scores = twist_grid = twist_scores = np.empty(0)
    rot_k = rot_kappa_sphere(vmf_kappa_estimate(d, w), m)
    # Too few samples for the folds: the rule of thumb, as for "rot".
    cv_ok = m >= 4 and not (isinstance(cv, int) and m < cv)
    if cv_ok and "cv" in (bandwidth, twist_bandwidth):
        labels = fold_labels(m, cv)
        rows = subsample_index(m, heldout_rows)
        # einsum, not BLAS: a BLAS product starts threads that spin on afterwards
        g = np.minimum(np.einsum("ik,jk->ij", d[rows], d) - 1.0, 0.0)
    if bandwidth == "cv" and cv_ok:
        grid = rot_k * CV_FACTORS
        scores = heldout_scores(g, w, labels, grid, log_vmf_norm, rows=rows)
        kappa = float(grid[int(np.nanargmax(scores))])
        sphere_grid, sphere_scores = grid, scores
    elif isinstance(bandwidth, str):
        if bandwidth not in ("cv", "rot"):
            raise ValueError(f"Expected `bandwidth` 'cv', 'rot' or a float, got {bandwidth!r}")
        kappa = rot_k
    else:
        kappa = float(bandwidth)
    rot_n = rot_kappa_circle(vm_kappa_estimate(tau, w), m)
    if twist_bandwidth == "cv" and cv_ok:
        grid = rot_n * CV_FACTORS
        ct = np.cos(tau[rows, None] - tau[None, :]) - 1.0
        scores = heldout_scores(ct, w, labels, grid, log_vm_norm, kappa * g,
                                float(log_vmf_norm(kappa)), rows)  # fmt: skip
        nu = float(grid[int(np.nanargmax(scores))])
        twist_grid, twist_scores = grid, scores
    elif isinstance(twist_bandwidth, str):
        if twist_bandwidth not in ("cv", "rot"):
            got = twist_bandwidth
            raise ValueError(f"Expected `twist_bandwidth` 'cv', 'rot' or a float, got {got!r}")
        nu = rot_n
    else:
        nu = float(twist_bandwidth)
    if not (kappa > 0 and nu > 0):
        raise ValueError(f"Expected positive bandwidths, got kappa={kappa}, nu={nu}")
    return Bandwidths(float(kappa), float(nu), sphere_grid, sphere_scores, twist_grid, twist_scores)
