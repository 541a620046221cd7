"""Von Mises-Fisher kernel density estimation on the unit sphere S^2.

The bandwidth is the kernel's concentration ``kappa`` (1 / rad^2; the kernel's angular
standard deviation is about ``1 / sqrt(kappa)`` rad for large ``kappa``).
"""

from __future__ import annotations

import numpy as np
from sklearn.utils.validation import check_array

from romkit.rom.kernels import (
    ConcentrationKDE,
    check_n_features,
    check_weights,
    fold_labels,
    heldout_scores,
    log_vmf_norm,
    logsumexp_dot,
    rot_kappa_sphere,
    vmf_kappa_estimate,
)

__all__ = ["SphereKDE", "check_unit_vectors", "rotate_z_to", "select_kappa_sphere"]


def check_unit_vectors(x, name: str = "X", min_samples: int = 0, estimator=None) -> np.ndarray:
    """Validate directions and normalise them.

    Parameters
    ----------
    x : array-like, shape (n, 3)
        Directions, finite and non-zero.
    name : str
        The argument's name in error messages.
    min_samples : int
        Fewest rows accepted (1 when fitting).
    estimator : object, optional
        Named in `sklearn.utils.check_array`'s messages.

    Returns
    -------
    ndarray, shape (n, 3)
        Unit vectors.
    """
    x = check_array(
        x,
        dtype=float,
        ensure_2d=False,
        allow_nd=True,
        ensure_min_samples=min_samples,
        estimator=estimator,
        input_name=name,
    )
    if x.ndim != 2 or x.shape[1] != 3:
        raise ValueError(f"Expected `{name}` to have shape (n, 3), got {x.shape}")
    n = np.linalg.norm(x, axis=1, keepdims=True)
    if not np.all(np.isfinite(n)) or np.any(n == 0):
        raise ValueError(f"Expected `{name}` to hold finite non-zero vectors")
    return x / n


def rotate_z_to(v: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """Apply to each ``v[i]`` the minimal rotation taking +z to ``mu[i]`` (both (n, 3))."""
    c = mu[:, 2]
    k = np.stack([-mu[:, 1], mu[:, 0], np.zeros_like(c)], axis=1)  # z x mu
    s2 = np.sum(k * k, axis=1)
    f = np.where(s2 > 1e-24, (1.0 - c) / np.where(s2 > 1e-24, s2, 1.0), 0.0)
    kv = np.cross(k, v)
    out = v + kv + f[:, None] * np.cross(k, kv)
    flip = (c < 0) & (s2 <= 1e-24)  # mu = -z: rotate by pi about x
    out[flip] = v[flip] * np.array([1.0, -1.0, -1.0])
    return out


def select_kappa_sphere(x, w, cv, grid) -> tuple[float, np.ndarray]:
    """Held-out log-likelihood of the vMF KDE for each concentration in `grid`.

    Returns the best concentration and the scores, shape (len(grid),).
    """
    g = np.minimum(x @ x.T - 1.0, 0.0)
    scores = heldout_scores(g, w, fold_labels(x.shape[0], cv), grid, log_vmf_norm)
    return float(grid[int(np.nanargmax(scores))]), scores


class SphereKDE(ConcentrationKDE):
    """Kernel density on S^2 with a von Mises-Fisher kernel.

    Parameters
    ----------
    bandwidth : {"cv", "rot"} or float
        Kernel concentration ``kappa``: ``"rot"`` is the rule of thumb of Garcia-Portugues
        (2013) for the vMF kernel; ``"cv"`` (default) picks, among ``CV_FACTORS`` times the
        rule of thumb, the one with the highest held-out log-likelihood; a float is used as is.
    cv : int or "loo"
        Folds of the selection: ``k`` contiguous blocks (default 5; robust to the
        autocorrelation of frames) or leave-one-out.
    cv_max_samples : int
        Selection runs on at most this many evenly strided samples (cost is quadratic).

    Attributes
    ----------
    X_ : ndarray, shape (n, 3)
        The unit vectors fitted.
    weights_ : ndarray, shape (n,)
        Normalised weights (sum 1).
    bandwidth_ : float
        The kernel concentration used.
    bandwidth_rot_ : float
        The rule-of-thumb concentration.
    cv_bandwidths_, cv_scores_ : ndarray, shape (k,)
        The grid searched and its mean held-out log-likelihoods (empty unless ``"cv"``).
    n_effective_ : float
        Kish effective sample size of the weights.
    """

    def fit(self, X, y=None, sample_weight=None) -> SphereKDE:
        """Fit to directions.

        Parameters
        ----------
        X : array-like, shape (n, 3)
            Directions (normalised here), at least one.
        y : None
            Ignored; present for the scikit-learn API.
        sample_weight : array-like, shape (n,), optional
            Non-negative weights, not all zero.

        Returns
        -------
        SphereKDE
            This estimator, fitted.
        """
        x = check_unit_vectors(X, min_samples=1, estimator=self)
        w = check_weights(sample_weight, x.shape[0])

        def rule_of_thumb(d, w, n):
            return rot_kappa_sphere(vmf_kappa_estimate(d, w), n)

        return self._fit_samples(x, w, rule_of_thumb, select_kappa_sphere, 3)

    def score_samples(self, X) -> np.ndarray:
        """Log density (w.r.t. the area on S^2) at directions.

        Parameters
        ----------
        X : array-like, shape (m, 3)
            Directions (normalised here).

        Returns
        -------
        ndarray, shape (m,)
            Log density, per steradian.
        """
        self._check_fitted()
        check_n_features(self, X)
        x = check_unit_vectors(X, estimator=self)
        k = self.bandwidth_
        with np.errstate(divide="ignore"):
            log_w = np.log(self.weights_)
        return logsumexp_dot(k * x, self.X_, log_w, k) + log_vmf_norm(k)

    def sample(self, n_samples: int = 1, random_state=None) -> np.ndarray:
        """Draw directions from the density.

        Parameters
        ----------
        n_samples : int
            How many.
        random_state : int, numpy.random.Generator or None
            Seed of `numpy.random.default_rng`.

        Returns
        -------
        ndarray, shape (n_samples, 3)
            Unit vectors.
        """
        self._check_fitted()
        rng = np.random.default_rng(random_state)
        idx = rng.choice(self.X_.shape[0], size=n_samples, p=self.weights_)
        from scipy.stats import vonmises_fisher  # sampling only: scipy.stats is slow to import

        v = vonmises_fisher([0.0, 0.0, 1.0], self.bandwidth_).rvs(n_samples, random_state=rng)
        return rotate_z_to(np.reshape(v, (n_samples, 3)), self.X_[idx])
