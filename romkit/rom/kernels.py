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
from scipy.special import i0e, ive
from sklearn.base import BaseEstimator, DensityMixin
from sklearn.utils.validation import check_array, check_is_fitted

from romkit.rom.kernels_cv import (
    fold_labels,
    heldout_loglik,
    heldout_mask,
    heldout_scores,
    subsample_index,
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


def n_effective(w: np.ndarray) -> float:
    """Kish effective sample size ``(sum w)^2 / sum w^2``."""
    return float(np.sum(w) ** 2 / np.sum(w * w))


def vmf_kappa_estimate(x: np.ndarray, w: np.ndarray) -> float:
    """Concentration of a vMF fit on S^2 (Banerjee et al. 2005 approximation)."""
    r = np.linalg.norm(np.sum(w[:, None] * x, axis=0)) / np.sum(w)
    r = min(float(r), 1.0 - 1e-9)
    return max(r * (3.0 - r * r) / (1.0 - r * r), 1e-3)


def vm_kappa_estimate(t: np.ndarray, w: np.ndarray) -> float:
    """Concentration of a von Mises fit (Best and Fisher 1981 approximation)."""
    r = float(np.hypot(np.sum(w * np.cos(t)), np.sum(w * np.sin(t))) / np.sum(w))
    r = min(r, 1.0 - 1e-9)
    if r < 0.53:
        k = 2 * r + r**3 + 5 * r**5 / 6
    elif r < 0.85:
        k = -0.4 + 1.39 * r + 0.43 / (1 - r)
    else:
        k = 1 / (r**3 - 4 * r**2 + 3 * r)
    return max(k, 1e-3)


def rot_kappa_sphere(kappa: float, n: float) -> float:
    """Kernel concentration ``1 / h^2`` from the rule of thumb on S^2.

    Garcia-Portugues (2013), eq. for q = 2, with ``kappa`` the data's vMF concentration:
    ``h^6 = 8 sinh^2 k / (k n ((1 + 4 k^2) sinh 2k - 2k cosh 2k))``, written with
    ``exp(-2k)`` factored out so it holds for large ``k``.
    """
    k = float(kappa)
    e2, e4 = np.exp(-2.0 * k), np.exp(-4.0 * k)
    h6 = 4.0 * (1 - e2) ** 2 / (k * n * ((1 + 4 * k * k) * (1 - e4) - 2 * k * (1 + e4)))
    return float(h6 ** (-1.0 / 3.0))


def rot_kappa_circle(kappa: float, n: float) -> float:
    """Kernel concentration ``1 / h^2`` from the rule of thumb on the circle.

    Garcia-Portugues (2013), q = 1:
    ``h^5 = 4 sqrt(pi) I0(k)^2 / (k n (2 I1(2k) + 3 k I2(2k)))`` (scaled Bessel functions).
    """
    k = float(kappa)
    h5 = 4.0 * np.sqrt(np.pi) * i0e(k) ** 2 / (k * n * (2 * ive(1, 2 * k) + 3 * k * ive(2, 2 * k)))
    return float(h5 ** (-2.0 / 5.0))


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


#: Factors applied to the rule-of-thumb concentration to form the CV grid.
CV_FACTORS = np.logspace(-1.0, 2.0, 13)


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
