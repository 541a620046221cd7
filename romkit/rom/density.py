"""Swing-twist density of a ball joint: ``p(d, tau) = p(d) p(tau | d)``.

With a vMF kernel ``K`` (concentration ``kappa``) on the swing direction ``d`` and a von
Mises kernel ``V`` (``nu``) on the twist ``tau``,
``p(d) = sum_i w_i K(d . d_i)`` and
``p(tau | d) = sum_i w_i K(d . d_i) V(tau - tau_i) / sum_i w_i K(d . d_i)``: each sample's
twist is weighted by its swing kernel weight at ``d``, so the twist range follows the
swing. Their product is the product-kernel KDE on S^2 x S^1, normalised over the sphere
(area) times the circle. The swing-twist convention is `romkit.rom.swing_twist`'s.

Evaluation is from a table (`romkit.rom.grid`) by default, or exact (unbinned, from the
samples kept by `fit`) with ``exact=True``.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted

from romkit.rom.density_fit import FittedTable, stats_of_bone
from romkit.rom.density_sample import sample_density
from romkit.rom.density_state import density_from_state, state_of_density
from romkit.rom.grid import SwingTwistStats, bone_frame
from romkit.rom.kernels import (
    MeanScoreMixin,
    check_n_features,
    check_quat_rows,
    check_weights,
    log_vm_norm,
    log_vmf_norm,
    logsumexp_dot,
)
from romkit.rom.sphere import check_unit_vectors
from romkit.rom.swing_twist import swing_twist_from_quat
from romkit.rom.table import SwingTwistTable

__all__ = ["SwingTwistDensity"]


class SwingTwistDensity(MeanScoreMixin, BaseEstimator):
    """Kernel density of a ball joint's rotations in swing-twist coordinates.

    Parameters
    ----------
    axis : array-like, shape (3,)
        Bone axis at rest in the frame the rotations act in (the twist axis).
    bandwidth : {"cv", "rot"} or float
        Swing kernel concentration ``kappa`` (see `SphereKDE`).
    twist_bandwidth : {"cv", "rot"} or float
        Twist kernel concentration ``nu``; ``"cv"`` maximises the held-out log-likelihood
        of the joint density given the chosen ``kappa``; ``"rot"`` is the circle's rule of
        thumb on the twists' marginal.
    cv : int or "loo"
        Folds (contiguous in time) of the bandwidth selection.
    cv_max_samples : int
        Size of the weighted reservoir the selection runs on.
    grid : tuple of int
        ``(n_theta, n_phi, n_tau)`` of the table (`SwingTwistGrid`).
    keep_samples : bool
        Keep the samples fitted, for ``exact=True`` evaluation.
    singular_tol : float
        Rotations whose swing is within this of pi (radians) are singular: dropped by
        `fit` (counted in ``n_singular_``), NaN in `score_samples`.
    random_state : int or None
        Seeds the reservoir.

    Attributes
    ----------
    bandwidth_, twist_bandwidth_ : float
        ``kappa`` and ``nu``, at most ``1 / spacing**2`` of the table's swing and twist
        cells (a kernel narrower than a cell is capped).
    bandwidth_capped_ : tuple of bool
        Whether the swing and twist concentrations were capped.
    cv_bandwidths_, cv_scores_, cv_twist_bandwidths_, cv_twist_scores_ : ndarray
        Grids searched and mean held-out log-likelihoods (empty when not ``"cv"``).
    frame_ : ndarray, shape (3, 3)
        Bone frame (rows ``e1, e2, axis``) of the table's ``(theta, phi)``.
    stats_ : SwingTwistStats
        The binned statistics.
    table_ : ndarray, float32, shape (n_theta + 2, n_phi + 1, n_tau + 1)
        Log density table (`smooth_table`).
    n_frames_, n_singular_ : int
        Samples used and singular samples dropped.
    """

    def __init__(self, axis=(0.0, 0.0, 1.0), bandwidth="cv", twist_bandwidth="cv", cv=5,
                 cv_max_samples: int = 2000, grid=(180, 360, 120), keep_samples: bool = True,
                 singular_tol: float = 1e-6, random_state=0):  # fmt: skip
        self.axis = axis
        self.bandwidth = bandwidth
        self.twist_bandwidth = twist_bandwidth
        self.cv = cv
        self.cv_max_samples = cv_max_samples
        self.grid = grid
        self.keep_samples = keep_samples
        self.singular_tol = singular_tol
        self.random_state = random_state

    # ---- map: per-take statistics -------------------------------------------------------
    def _bone(self, q):
        """Bone-frame swing directions, twists and singular mask of quaternions (n, 4)."""
        f = bone_frame(self.axis)
        d, tau, sing = swing_twist_from_quat(q, f[2], self.singular_tol)
        return d @ f.T, tau, sing

    def accumulate(self, X, sample_weight=None) -> SwingTwistStats:
        """Statistics of quaternions, without fitting (the map step).

        Parameters
        ----------
        X : array-like, shape (n, 4)
            Quaternions, scalar-last, at least one.
        sample_weight : array-like, shape (n,), optional
            Non-negative weights.

        Returns
        -------
        SwingTwistStats
            Additive statistics for `fit_stats`.
        """
        q = check_quat_rows(X, fitting=True, estimator=self)
        d, tau, sing = self._bone(q)
        return self._stats(d, tau, check_weights(sample_weight, q.shape[0]), sing)

    def accumulate_swing_twist(self, d, tau, sample_weight=None) -> SwingTwistStats:
        """Statistics of swing directions and twists, without fitting (the map step).

        Parameters
        ----------
        d : array-like, shape (n, 3)
            Swing directions in the parent frame (normalised here).
        tau : array-like, shape (n,)
            Twists about the bone axis, radians; NaN where singular.
        sample_weight : array-like, shape (n,), optional
            Non-negative weights.

        Returns
        -------
        SwingTwistStats
            Additive statistics for `fit_stats`.
        """
        d = check_unit_vectors(d, "d")
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (d.shape[0],):
            raise ValueError(f"Expected `tau` to have shape ({d.shape[0]},), got {tau.shape}")
        f = bone_frame(self.axis)
        return self._stats(
            d @ f.T, tau, check_weights(sample_weight, d.shape[0]), ~np.isfinite(tau)
        )

    def _stats(self, d_bone, tau, w, sing) -> SwingTwistStats:
        return stats_of_bone(
            d_bone, tau, w, sing, bone_frame(self.axis), grid=self.grid,
            cv_max_samples=self.cv_max_samples, keep_samples=self.keep_samples,
            random_state=self.random_state,
        )  # fmt: skip

    # ---- fit ----------------------------------------------------------------------------
    def fit(self, X, y=None, sample_weight=None) -> SwingTwistDensity:
        """Fit to rotations.

        Parameters
        ----------
        X : array-like, shape (n, 4)
            Quaternions, scalar-last, at least one non-singular.
        y : None
            Ignored; present for the scikit-learn API.
        sample_weight : array-like, shape (n,), optional
            Non-negative weights, not all zero.

        Returns
        -------
        SwingTwistDensity
            This estimator, fitted.
        """
        return self.fit_stats(self.accumulate(X, sample_weight))

    def fit_swing_twist(self, d, tau, sample_weight=None) -> SwingTwistDensity:
        """Fit to swing directions and twists.

        Parameters
        ----------
        d : array-like, shape (n, 3)
            Swing directions in the parent frame (normalised here).
        tau : array-like, shape (n,)
            Twists about the bone axis, radians; NaN where singular.
        sample_weight : array-like, shape (n,), optional
            Non-negative weights, not all zero.

        Returns
        -------
        SwingTwistDensity
            This estimator, fitted.
        """
        return self.fit_stats(self.accumulate_swing_twist(d, tau, sample_weight))

    def partial_fit(self, X, y=None, sample_weight=None) -> SwingTwistDensity:
        """Add rotations to the statistics and refit (bandwidths re-chosen).

        Parameters
        ----------
        X : array-like, shape (n, 4)
            Quaternions, scalar-last.
        y : None
            Ignored; present for the scikit-learn API.
        sample_weight : array-like, shape (n,), optional
            Non-negative weights.

        Returns
        -------
        SwingTwistDensity
            This estimator, refitted.
        """
        if hasattr(self, "n_features_in_"):
            check_n_features(self, X)
        st = self.accumulate(X, sample_weight)
        if hasattr(self, "stats_"):
            if self.stats_ is None:
                raise ValueError("partial_fit needs the statistics; this density has none")
            st = self.stats_ + st
        return self.fit_stats(st)

    def fit_stats(self, stats: SwingTwistStats) -> SwingTwistDensity:
        """Fit from (merged) statistics: choose bandwidths, smooth the table; returns self.

        Samples for exact evaluation are those carried in ``stats.extra["samples"]``
        (set by `accumulate` when ``keep_samples``; concatenated when statistics are added).
        """
        fitted = FittedTable(stats, self.bandwidth, self.twist_bandwidth, self.cv,
                             self.cv_max_samples, self.singular_tol)  # fmt: skip
        for name in ("bandwidth_", "twist_bandwidth_", "bandwidth_capped_", "cv_bandwidths_",
                     "cv_scores_", "cv_twist_bandwidths_", "cv_twist_scores_", "frame_",
                     "grid_", "stats_", "n_frames_", "n_singular_", "table_"):  # fmt: skip
            setattr(self, name, getattr(fitted, name))
        self.samples_ = stats.extra.get("samples")
        self.n_features_in_ = 4
        return self

    # ---- evaluate -----------------------------------------------------------------------
    def _check_fitted(self) -> None:
        check_is_fitted(self, "table_")

    def score_samples(self, X, exact: bool = False) -> np.ndarray:
        """Log density at rotations; NaN where singular.

        The density is w.r.t. area on S^2 (swing direction) times twist angle.

        Parameters
        ----------
        X : array-like, shape (n, 4)
            Quaternions, scalar-last.
        exact : bool
            Evaluate the unbinned KDE of the kept samples instead of the table.

        Returns
        -------
        ndarray, shape (n,)
            Log density, per steradian per radian.
        """
        self._check_fitted()
        check_n_features(self, X)
        q = check_quat_rows(X)
        if exact:
            d, tau, sing = self._bone(q)
            return self._exact(d, tau, sing)
        return self.table_evaluator().score_samples(q)

    def score_swing_twist(self, d, tau, exact: bool = False) -> np.ndarray:
        """Log density at swing directions and twists.

        Parameters
        ----------
        d : array-like, shape (n, 3)
            Swing directions in the parent frame (normalised here).
        tau : array-like, shape (n,)
            Twists about the bone axis, radians; NaN where singular.
        exact : bool
            Evaluate the unbinned KDE of the kept samples instead of the table.

        Returns
        -------
        ndarray, shape (n,)
            Log density, per steradian per radian; NaN where `tau` is NaN.
        """
        self._check_fitted()
        d = check_unit_vectors(d, "d") @ self.frame_.T
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (d.shape[0],):
            raise ValueError(f"Expected `tau` to have shape ({d.shape[0]},), got {tau.shape}")
        if exact:
            return self._exact(d, tau, ~np.isfinite(tau))
        return self.table_evaluator().score_swing_twist(d, tau)

    def table_evaluator(self) -> SwingTwistTable:
        """The fitted table as a light `SwingTwistTable` (what `score_samples` evaluates).

        Returns
        -------
        SwingTwistTable
            The table, grid and frame of this density; it evaluates with numpy only.
        """
        self._check_fitted()
        return SwingTwistTable(self.table_, self.grid_, self.frame_, float(self.singular_tol))

    def _exact(self, d, tau, sing) -> np.ndarray:
        if self.samples_ is None:
            raise RuntimeError("Exact evaluation needs the samples: fit with keep_samples=True")
        sd, st, sw = self.samples_
        k, nu = self.bandwidth_, self.twist_bandwidth_
        t = np.where(sing, 0.0, tau)
        a = np.column_stack([k * d, nu * np.cos(t), nu * np.sin(t)])
        b = np.column_stack([sd, np.cos(st), np.sin(st)])
        with np.errstate(divide="ignore"):
            log_w = np.log(sw / np.sum(sw))
        r = logsumexp_dot(a, b, log_w, k + nu) + log_vmf_norm(k) + log_vm_norm(nu)
        r[sing] = np.nan
        return r

    def sample(self, n_samples: int = 1, random_state=None) -> np.ndarray:
        """Draw rotations from the density.

        With the statistics (after `fit`, or `from_state` of a state that has them) this is
        exact for the binned KDE: a bin by weight, then the kernels around its centre.
        Without them, cells are drawn from the table and jittered uniformly inside.

        Parameters
        ----------
        n_samples : int
            How many.
        random_state : int, numpy.random.Generator or None
            Seed of `numpy.random.default_rng`.

        Returns
        -------
        ndarray, shape (n_samples, 4)
            Quaternions, scalar-last.
        """
        self._check_fitted()
        return sample_density(self, n_samples, random_state)

    # ---- persistence --------------------------------------------------------------------
    def get_state(self, include_stats: bool = False) -> dict:
        """The fitted model as plain arrays plus a JSON-able ``"params"`` dict.

        Keys: ``"params"`` (dict), ``"table"``, ``"frame"``, ``"cv_bandwidths"``,
        ``"cv_scores"``, ``"cv_twist_bandwidths"``, ``"cv_twist_scores"`` and, with
        `include_stats`, ``"stats.<name>"`` for each array of `SwingTwistStats.get_state`.
        Raw samples (exact evaluation) are never included.

        Parameters
        ----------
        include_stats : bool
            Also the binned statistics (so a reloaded density can `partial_fit`).

        Returns
        -------
        dict
            The state, for `from_state`.
        """
        self._check_fitted()
        return state_of_density(self, include_stats)

    @classmethod
    def from_state(cls, state: dict) -> SwingTwistDensity:
        """Rebuild a fitted density from `get_state` output, without refitting.

        Parameters
        ----------
        state : dict
            What `get_state` returned (arrays may come back from a file).

        Returns
        -------
        SwingTwistDensity
            The fitted density (exact evaluation unavailable: no raw samples).
        """
        return density_from_state(cls, state)
