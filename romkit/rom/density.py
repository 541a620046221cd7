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
from sklearn.utils.validation import check_array, check_is_fitted

from romkit.rom.grid import (
    SwingTwistGrid,
    SwingTwistStats,
    bone_frame,
    smooth_table,
)
from romkit.rom.kernels import (
    CV_FACTORS,
    MeanScoreMixin,
    check_n_features,
    check_weights,
    fold_labels,
    heldout_scores,
    log_vm_norm,
    log_vmf_norm,
    logsumexp_dot,
    rot_kappa_circle,
    rot_kappa_sphere,
    vm_kappa_estimate,
    vmf_kappa_estimate,
)
from romkit.rom.sphere import check_unit_vectors, rotate_z_to, select_kappa_sphere
from romkit.rom.swing_twist import quat_from_swing_twist, swing_twist_from_quat
from romkit.rom.table import SwingTwistTable

__all__ = ["SwingTwistDensity"]


def _check_quat(q, fitting: bool = False, estimator=None) -> np.ndarray:
    """Quaternions (n, 4); when `fitting`, at least one and all finite (`check_array`)."""
    if fitting:
        q = check_array(q, dtype=float, ensure_2d=False, allow_nd=True, estimator=estimator)
    else:  # evaluation: NaN rows give NaN (no finiteness pass over millions of frames)
        q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != 4:
        raise ValueError(f"Expected `X` to have shape (n, 4), got {q.shape}")
    return q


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
        q = _check_quat(X, fitting=True, estimator=self)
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
        ok = ~sing & (w > 0)
        st = SwingTwistStats.from_samples(
            d_bone[ok], tau[ok], w[ok], SwingTwistGrid(*self.grid), bone_frame(self.axis),
            self.cv_max_samples, self.random_state,
        )  # fmt: skip
        st.extra["n_singular"] = int(np.count_nonzero(sing))
        if self.keep_samples:
            st.extra["samples"] = (d_bone[ok], tau[ok], w[ok])
        return st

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
        if stats.total_weight <= 0:
            raise ValueError("Expected statistics of at least one non-singular sample")
        d, tau, w = stats.keep_dir, stats.keep_tau, stats.keep_w
        m = d.shape[0]
        self.cv_bandwidths_ = self.cv_scores_ = np.empty(0)
        self.cv_twist_bandwidths_ = self.cv_twist_scores_ = np.empty(0)
        rot_k = rot_kappa_sphere(vmf_kappa_estimate(d, w), m)
        # Too few samples for the folds: the rule of thumb, as for "rot".
        cv_ok = m >= 4 and not (isinstance(self.cv, int) and m < self.cv)
        if self.bandwidth == "cv" and cv_ok:
            grid = rot_k * CV_FACTORS
            kappa, scores = select_kappa_sphere(d, w, self.cv, grid)
            self.cv_bandwidths_, self.cv_scores_ = grid, scores
        elif isinstance(self.bandwidth, str):
            if self.bandwidth not in ("cv", "rot"):
                raise ValueError(
                    f"Expected `bandwidth` 'cv', 'rot' or a float, got {self.bandwidth!r}"
                )
            kappa = rot_k
        else:
            kappa = float(self.bandwidth)
        rot_n = rot_kappa_circle(vm_kappa_estimate(tau, w), m)
        if self.twist_bandwidth == "cv" and cv_ok:
            grid = rot_n * CV_FACTORS
            ks = kappa * np.minimum(d @ d.T - 1.0, 0.0)
            ct = np.cos(tau[:, None] - tau[None, :]) - 1.0
            scores = heldout_scores(ct, w, fold_labels(m, self.cv), grid, log_vm_norm, ks,
                                    float(log_vmf_norm(kappa)))  # fmt: skip
            nu = float(grid[int(np.nanargmax(scores))])
            self.cv_twist_bandwidths_, self.cv_twist_scores_ = grid, scores
        elif isinstance(self.twist_bandwidth, str):
            if self.twist_bandwidth not in ("cv", "rot"):
                got = self.twist_bandwidth
                raise ValueError(f"Expected `twist_bandwidth` 'cv', 'rot' or a float, got {got!r}")
            nu = rot_n
        else:
            nu = float(self.twist_bandwidth)
        if not (kappa > 0 and nu > 0):
            raise ValueError(f"Expected positive bandwidths, got kappa={kappa}, nu={nu}")
        # A kernel narrower than a table cell means nothing for the table (and makes
        # the density spiky): cap the concentrations at one cell's spread.
        d_theta, _, d_tau = stats.grid.spacing
        kappa_max, nu_max = 1.0 / d_theta**2, 1.0 / d_tau**2
        self.bandwidth_capped_ = (bool(kappa > kappa_max), bool(nu > nu_max))
        kappa, nu = min(kappa, kappa_max), min(nu, nu_max)
        self.bandwidth_, self.twist_bandwidth_ = float(kappa), float(nu)
        self.frame_ = stats.frame
        self.grid_ = stats.grid
        self.stats_: SwingTwistStats | None = stats
        self.n_frames_ = stats.n_frames
        self.n_singular_ = int(stats.extra.get("n_singular", 0))
        self.table_ = smooth_table(stats.counts, stats.grid, kappa, nu)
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
        q = _check_quat(X)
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
        rng = np.random.default_rng(random_state)
        g = self.grid_
        th, ph, ta = g.centres()
        dt, dp, du = g.spacing
        if self.stats_ is None:
            lt = self.table_[1:-1, :-1, :-1].astype(float)
            p = (np.exp(lt - lt.max()) * np.sin(th)[:, None, None]).reshape(-1)
            i, j, k = np.unravel_index(rng.choice(p.shape[0], size=n_samples, p=p / p.sum()),
                                       g.shape)  # fmt: skip
            z = rng.uniform(np.cos(th[i] + dt / 2), np.cos(th[i] - dt / 2))
            phi = ph[j] + rng.uniform(-dp / 2, dp / 2, n_samples)
            r = np.sqrt(1.0 - z * z)
            d = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1) @ self.frame_
            tau = ta[k] + rng.uniform(-du / 2, du / 2, n_samples)
            return quat_from_swing_twist(d, tau, self.frame_[2])
        p = self.stats_.counts.reshape(-1)
        i, j, k = np.unravel_index(rng.choice(p.shape[0], size=n_samples, p=p / p.sum()),
                                   g.shape)  # fmt: skip
        mu = np.stack([np.sin(th[i]) * np.cos(ph[j]), np.sin(th[i]) * np.sin(ph[j]),
                       np.cos(th[i])], axis=1)  # fmt: skip
        from scipy.stats import vonmises_fisher  # sampling only: scipy.stats is slow to import

        z = vonmises_fisher([0.0, 0.0, 1.0], self.bandwidth_).rvs(n_samples, random_state=rng)
        d = rotate_z_to(np.reshape(z, (n_samples, 3)), mu) @ self.frame_
        tau = ta[k] + rng.vonmises(0.0, self.twist_bandwidth_, n_samples)
        return quat_from_swing_twist(d, tau, self.frame_[2])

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
        g = self.grid_
        params = {
            "kind": "SwingTwistDensity", "axis": [float(a) for a in self.frame_[2]],
            "bandwidth": self.bandwidth, "twist_bandwidth": self.twist_bandwidth,
            "cv": self.cv, "cv_max_samples": self.cv_max_samples,
            "grid": [g.n_theta, g.n_phi, g.n_tau], "singular_tol": self.singular_tol,
            "bandwidth_": self.bandwidth_, "twist_bandwidth_": self.twist_bandwidth_,
            "n_frames_": self.n_frames_, "n_singular_": self.n_singular_,
        }  # fmt: skip
        out = {"params": params, "table": self.table_, "frame": self.frame_,
               "cv_bandwidths": self.cv_bandwidths_, "cv_scores": self.cv_scores_,
               "cv_twist_bandwidths": self.cv_twist_bandwidths_,
               "cv_twist_scores": self.cv_twist_scores_}  # fmt: skip
        if include_stats and self.stats_ is not None:
            out.update({f"stats.{k}": np.asarray(v) for k, v in self.stats_.get_state().items()})
        return out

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
        p = state["params"]
        if p.get("kind") != "SwingTwistDensity":
            raise ValueError(f"Expected a SwingTwistDensity state, got kind {p.get('kind')!r}")
        self = cls(axis=p["axis"], bandwidth=p["bandwidth"], twist_bandwidth=p["twist_bandwidth"],
                   cv=p["cv"], cv_max_samples=p["cv_max_samples"], grid=tuple(p["grid"]),
                   keep_samples=False, singular_tol=p["singular_tol"])  # fmt: skip
        tab = SwingTwistTable.from_state(state)  # checks the table's shape
        self.grid_, self.table_, self.frame_ = tab.grid, tab.table, tab.frame
        self.bandwidth_, self.twist_bandwidth_ = (
            float(p["bandwidth_"]),
            float(p["twist_bandwidth_"]),
        )
        self.n_frames_, self.n_singular_ = int(p["n_frames_"]), int(p["n_singular_"])
        for k in ("cv_bandwidths", "cv_scores", "cv_twist_bandwidths", "cv_twist_scores"):
            setattr(self, k + "_", np.asarray(state[k], dtype=float))
        sub = {k[6:]: v for k, v in state.items() if k.startswith("stats.")}
        self.stats_ = SwingTwistStats.from_state(sub) if sub else None
        self.samples_ = None
        self.n_features_in_ = 4
        return self
