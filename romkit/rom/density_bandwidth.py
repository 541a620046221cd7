"""Bandwidths of a swing-twist density: held-out likelihood over a grid, or rules of thumb.

Used by `romkit.rom.density.SwingTwistDensity.fit_stats`; the cross-validation runs on the
kept subsample of the statistics (``keep_dir``, ``keep_tau``, ``keep_w``), so its cost does
not grow with the take.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romkit.rom.grid import SwingTwistStats
from romkit.rom.kernels import (
    CV_FACTORS,
    fold_labels,
    heldout_scores,
    rot_kappa_circle,
    rot_kappa_sphere,
    vm_kappa_estimate,
    vmf_kappa_estimate,
)
from romkit.rom.norms import log_vm_norm, log_vmf_norm
from romkit.rom.sphere import select_kappa_sphere

__all__ = ["Bandwidths", "select_bandwidths"]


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
    stats: SwingTwistStats, bandwidth: str | float, twist_bandwidth: str | float, cv: object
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
    if bandwidth == "cv" and cv_ok:
        grid = rot_k * CV_FACTORS
        kappa, scores = select_kappa_sphere(d, w, cv, grid)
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
        ks = kappa * np.minimum(d @ d.T - 1.0, 0.0)
        ct = np.cos(tau[:, None] - tau[None, :]) - 1.0
        scores = heldout_scores(ct, w, fold_labels(m, cv), grid, log_vm_norm, ks,
                                float(log_vmf_norm(kappa)))  # fmt: skip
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
