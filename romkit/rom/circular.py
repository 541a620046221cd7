"""Von Mises kernel density estimation on the circle (angles in radians).

The bandwidth is the kernel's concentration ``nu`` (1 / rad^2; the kernel's standard
deviation is about ``1 / sqrt(nu)`` rad for large ``nu``). The density is normalised over
any interval of length 2 pi, e.g. ``[-pi, pi)``.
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
    log_vm_norm,
    logsumexp_dot,
    rot_kappa_circle,
    vm_kappa_estimate,
)

__all__ = ["CircularKDE", "check_angles", "select_nu_circle"]


def check_angles(t, name: str = "X", min_samples: int = 0, estimator=None) -> np.ndarray:
    """Validate angles as a flat float array.

    Parameters
    ----------
    t : array-like, shape (n,) or (n, 1)
        Angles, radians, finite.
    name : str
        The argument's name in error messages.
    min_samples : int
        Fewest samples accepted (1 when fitting).
    estimator : object, optional
        Named in `sklearn.utils.check_array`'s messages.

    Returns
    -------
    ndarray, shape (n,)
        The angles.
    """
    t = check_array(
        t,
        dtype=float,
        ensure_2d=False,
        allow_nd=True,
        ensure_min_samples=min_samples,
        estimator=estimator,
        input_name=name,
    )
    if t.ndim == 2 and t.shape[1] == 1:
        t = t[:, 0]
    if t.ndim != 1:
        raise ValueError(f"Expected `{name}` to have shape (n,) or (n, 1), got {t.shape}")
    return t


def _cs(t: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(t), np.sin(t)], axis=1)


def select_nu_circle(t, w, cv, grid) -> tuple[float, np.ndarray]:
    """Held-out log-likelihood of the von Mises KDE for each concentration in `grid`."""
    g = np.cos(t[:, None] - t[None, :]) - 1.0
    scores = heldout_scores(g, w, fold_labels(t.shape[0], cv), grid, log_vm_norm)
    return float(grid[int(np.nanargmax(scores))]), scores


class CircularKDE(ConcentrationKDE):
    """Kernel density on the circle with a von Mises kernel.

    Parameters
    ----------
    bandwidth : {"cv", "rot"} or float
        Kernel concentration ``nu``: ``"rot"`` is the rule of thumb of Garcia-Portugues
        (2013) for the circle; ``"cv"`` (default) picks, among ``CV_FACTORS`` times the rule
        of thumb, the highest held-out log-likelihood; a float is used as is.
    cv : int or "loo"
        ``k`` contiguous folds (default 5) or leave-one-out.
    cv_max_samples : int
        Selection runs on at most this many evenly strided samples.

    Attributes
    ----------
    X_ : ndarray, shape (n,)
        Angles fitted.
    weights_ : ndarray, shape (n,)
        Normalised weights.
    bandwidth_, bandwidth_rot_ : float
        Concentration used and the rule of thumb.
    cv_bandwidths_, cv_scores_ : ndarray
        Grid searched and held-out log-likelihoods (empty unless ``"cv"``).
    n_effective_ : float
        Kish effective sample size.
    """

    def fit(self, X, y=None, sample_weight=None) -> CircularKDE:
        """Fit to angles.

        Parameters
        ----------
        X : array-like, shape (n,) or (n, 1)
            Angles, radians, at least one.
        y : None
            Ignored; present for the scikit-learn API.
        sample_weight : array-like, shape (n,), optional
            Non-negative weights, not all zero.

        Returns
        -------
        CircularKDE
            This estimator, fitted.
        """
        t = check_angles(X, min_samples=1, estimator=self)
        w = check_weights(sample_weight, t.shape[0])

        def rule_of_thumb(d, w, n):
            return rot_kappa_circle(vm_kappa_estimate(d, w), n)

        return self._fit_samples(t, w, rule_of_thumb, select_nu_circle, 1)

    def score_samples(self, X) -> np.ndarray:
        """Log density at angles.

        Parameters
        ----------
        X : array-like, shape (m,) or (m, 1)
            Angles, radians.

        Returns
        -------
        ndarray, shape (m,)
            Log density, per radian.
        """
        self._check_fitted()
        check_n_features(self, X)
        t = check_angles(X, estimator=self)
        nu = self.bandwidth_
        with np.errstate(divide="ignore"):
            log_w = np.log(self.weights_)
        return logsumexp_dot(nu * _cs(t), _cs(self.X_), log_w, nu) + log_vm_norm(nu)

    def sample(self, n_samples: int = 1, random_state=None) -> np.ndarray:
        """Draw angles from the density.

        Parameters
        ----------
        n_samples : int
            How many.
        random_state : int, numpy.random.Generator or None
            Seed of `numpy.random.default_rng`.

        Returns
        -------
        ndarray, shape (n_samples,)
            Angles in ``[-pi, pi)``.
        """
        self._check_fitted()
        rng = np.random.default_rng(random_state)
        idx = rng.choice(self.X_.shape[0], size=n_samples, p=self.weights_)
        t = self.X_[idx] + rng.vonmises(0.0, self.bandwidth_, n_samples)
        return (t + np.pi) % (2.0 * np.pi) - np.pi
