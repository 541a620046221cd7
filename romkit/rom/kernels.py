"""Directional kernels: stable log normalisers, rules of thumb (folds: `kernels_cv`).

The von Mises-Fisher (vMF) kernel on the sphere S^2 with concentration ``kappa`` is
``log K(x; mu) = log C(kappa) + kappa (mu . x - 1)`` with the stable normaliser
``log C(kappa) = log kappa - log 2 pi - log(1 - exp(-2 kappa))`` (the last term as
``log(-expm1(-2 kappa))``, the same value as ``log1p(-exp(-2 kappa))`` but exact for small
kappa; ``kappa = 0`` is the uniform ``1 / 4 pi``). The von Mises kernel on the circle is
``log V(t; m) = nu (cos(t - m) - 1) - log(2 pi I0e(nu))``.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, DensityMixin
from sklearn.utils.validation import check_array, check_is_fitted

from romkit.rom.kernels_cv import (
    fold_labels,
    heldout_loglik,
    heldout_mask,
    heldout_scores,
    subsample_index,
)
from romkit.rom.kernels_rot import (
    CV_FACTORS,
    n_effective,
    rot_kappa_circle,
    rot_kappa_sphere,
    vm_kappa_estimate,
    vmf_kappa_estimate,
)
from romkit.rom.norms import log_vm_norm, log_vmf_norm

__all__ = [
    "MeanScoreMixin",
    "check_n_features",
    "check_quat_rows",
    "check_weights",
    "fold_labels",
    "heldout_loglik",
    "heldout_mask",
    "heldout_scores",
    "log_vm_norm",
    "log_vmf_norm",
    "logsumexp_dot",
    "rot_kappa_circle",
    "rot_kappa_sphere",
    "vm_kappa_estimate",
    "vmf_kappa_estimate",
]


def check_weights(sample_weight, n: int) -> np.ndarray:
    """Validated weights, shape (n,), all finite, non-negative and not all zero."""
    if sample_weight is None:
        return np.ones(n)
    w = np.asarray(sample_weight, dtype=float)
    if w.shape != (n,):
        raise ValueError(f"Expected `sample_weight` to have shape ({n},), got {w.shape}")
    if not np.all(np.isfinite(w)) or np.any(w < 0) or not np.any(w > 0):
        raise ValueError("Expected `sample_weight` finite, non-negative and not all zero")
    return w


def check_quat_rows(q, fitting: bool = False, estimator=None) -> np.ndarray:
    """Quaternions as rows; when `fitting`, at least one and all finite (`check_array`).

    Parameters
    ----------
    q : array-like, shape (n, 4)
        Scalar-last quaternions.
    fitting : bool
        Check as scikit-learn checks training data; otherwise only the shape (NaN rows
        then evaluate to NaN: no finiteness pass over millions of frames).
    estimator : object, optional
        Named in scikit-learn's messages.

    Returns
    -------
    ndarray, shape (n, 4)

    Raises
    ------
    ValueError
        "Expected `X` to have shape (n, 4), got ..." for any other shape.
    """
    if fitting:
        q = check_array(q, dtype=float, ensure_2d=False, allow_nd=True, estimator=estimator)
    else:
        q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != 4:
        raise ValueError(f"Expected `X` to have shape (n, 4), got {q.shape}")
    return q


def check_n_features(estimator, X) -> None:
    """Raise scikit-learn's message when a 2-D `X` has other columns than the fit had.

    Parameters
    ----------
    estimator : object
        A fitted estimator with ``n_features_in_``.
    X : array-like
        The input about to be scored.

    Raises
    ------
    ValueError
        ``X`` is 2-D with a number of columns other than ``n_features_in_``.
    """
    shape = np.shape(X)
    n = estimator.n_features_in_
    if len(shape) == 2 and shape[1] != n:
        name = type(estimator).__name__
        raise ValueError(
            f"X has {shape[1]} features, but {name} is expecting {n} features as input"
        )


def logsumexp_dot(a: np.ndarray, b: np.ndarray, log_w: np.ndarray, shift: float) -> np.ndarray:
    """Row-wise ``log sum_i exp(a_j . b_i + log_w_i - shift)``, in chunks of ``a``.

    Shifted by each row's largest exponent, so far-away points do not underflow.

    Parameters
    ----------
    a : ndarray, shape (m, k)
    b : ndarray, shape (n, k)
    log_w : ndarray, shape (n,)
    shift : float
        Subtracted from every exponent (the kernels' ``kappa + nu``), so exponents are <= 0.

    Returns
    -------
    ndarray, shape (m,)
    """
    n = b.shape[0]
    out = np.empty(a.shape[0])
    step = max(1, (1 << 21) // max(n, 1))
    for s in range(0, a.shape[0], step):  # chunks bound the (step, n) matrix
        e = a[s : s + step] @ b.T
        e += log_w - shift
        mx = np.max(e, axis=1, keepdims=True)
        e -= mx
        np.exp(e, out=e)
        with np.errstate(divide="ignore"):
            out[s : s + step] = mx[:, 0] + np.log(np.sum(e, axis=1))
    return out


class MeanScoreMixin(DensityMixin):
    """`score` as the mean log-likelihood, for romkit's density estimators."""

    def score(self, X, y=None) -> float:
        """Mean log-likelihood of `X` under the density (higher is better).

        The mean, like `sklearn.mixture.GaussianMixture.score` (not the total of
        `sklearn.neighbors.KernelDensity.score`), so scores of sets of different sizes
        compare, e.g. across the folds of `sklearn.model_selection.GridSearchCV`.
        Samples whose log density is NaN (singular rotations of `SwingTwistDensity`, left
        out of its fit too) are left out of the mean.

        Parameters
        ----------
        X : array-like
            Samples, in the shape `score_samples` takes.
        y : None
            Ignored; present for the scikit-learn API.

        Returns
        -------
        float
            ``nanmean(score_samples(X))``.
        """
        return float(np.nanmean(self.score_samples(X)))


class ConcentrationKDE(MeanScoreMixin, BaseEstimator):
    """What `SphereKDE` and `CircularKDE` share: parameters, bandwidth choice, fitted state.

    Subclasses call `_fit_samples` with their checked data, a rule of thumb and a
    cross-validation selector, and define `score_samples`.

    Parameters
    ----------
    bandwidth : {"cv", "rot"} or float, default="cv"
        Kernel concentration (see the subclasses).
    cv : int or "loo", default=5
        Folds of the bandwidth selection.
    cv_max_samples : int, default=2000
        Selection runs on at most this many evenly strided samples.
    """

    def __init__(self, bandwidth="cv", cv=5, cv_max_samples: int = 2000):
        self.bandwidth = bandwidth
        self.cv = cv
        self.cv_max_samples = cv_max_samples

    def _fit_samples(self, data: np.ndarray, w: np.ndarray, rule_of_thumb, select, n_features):
        """Drop zero weights, choose the concentration, keep the samples; returns self.

        ``rule_of_thumb(data, w, n_effective) -> float`` and ``select(data, w, cv, grid)
        -> (value, scores)`` are the subclass's.
        """
        keep = w > 0
        data, w = data[keep], w[keep]
        self.n_effective_ = n_effective(w)
        self.bandwidth_rot_ = rule_of_thumb(data, w, self.n_effective_)
        self.cv_bandwidths_ = np.empty(0)
        self.cv_scores_ = np.empty(0)
        if isinstance(self.bandwidth, str):
            if self.bandwidth == "rot" or data.shape[0] < 4:
                conc = self.bandwidth_rot_
            elif self.bandwidth == "cv":
                idx = subsample_index(data.shape[0], self.cv_max_samples)
                grid = self.bandwidth_rot_ * CV_FACTORS
                conc, scores = select(data[idx], w[idx], self.cv, grid)
                self.cv_bandwidths_, self.cv_scores_ = grid, scores
            else:
                raise ValueError(
                    f"Expected `bandwidth` 'cv', 'rot' or a float, got {self.bandwidth!r}"
                )
        else:
            conc = float(self.bandwidth)
            if not conc > 0:
                raise ValueError(f"Expected `bandwidth` > 0, got {self.bandwidth!r}")
        self.bandwidth_ = float(conc)
        self.X_ = data
        self.weights_ = w / np.sum(w)
        self.n_features_in_ = n_features
        return self

    def score_samples(self, X) -> np.ndarray:
        """Log density at `X`, shape (m,) (defined by the subclasses)."""
        raise NotImplementedError

    def _check_fitted(self) -> None:
        check_is_fitted(self, "X_")
