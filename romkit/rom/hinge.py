"""Hinge-joint density (elbow, knee): estimated axis, 1-D flexion density, off-axis motion.

The hinge axis is the principal axis of the rotation vectors (the top eigenvector of their
weighted uncentred second moment). Each rotation is split (swing-twist, `romkit.rom.swing_twist`
convention, about the hinge axis) into a rotation about the axis by the *flexion* angle,
applied first, and a residual rotation about an axis perpendicular to it whose angle is the
*off-axis* motion. The flexion gets a von Mises kernel density (`CircularKDE`).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_array, check_is_fitted

from romkit.rom.circular import CircularKDE
from romkit.rom.kernels import MeanScoreMixin, check_n_features, check_weights
from romkit.rom.swing_twist import wrap_angle

__all__ = ["HingeDensity"]


def _check_quat(q, min_samples: int = 0, estimator=None) -> np.ndarray:
    q = check_array(
        q,
        dtype=float,
        ensure_2d=False,
        allow_nd=True,
        ensure_min_samples=min_samples,
        estimator=estimator,
    )
    if q.ndim != 2 or q.shape[1] != 4:
        raise ValueError(f"Expected `X` to have shape (n, 4), got {q.shape}")
    n = np.linalg.norm(q, axis=1, keepdims=True)
    if not np.all(np.isfinite(n)) or np.any(n == 0):
        raise ValueError("Expected `X` to hold finite non-zero quaternions")
    return q / n


def _flexion_off_axis(q: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    p = q[:, :3] @ axis
    c = np.hypot(p, q[:, 3])
    return wrap_angle(2.0 * np.arctan2(p, q[:, 3])), 2.0 * np.arccos(np.clip(c, 0.0, 1.0))


class HingeDensity(MeanScoreMixin, BaseEstimator):
    """Density of a hinge joint's flexion, with its axis estimated from the data.

    Parameters
    ----------
    bandwidth : {"cv", "rot"} or float
        Flexion kernel concentration (see `CircularKDE`).
    cv : int or "loo"
        Folds of the bandwidth selection.
    axis_hint : array-like, shape (3,), optional
        Orients the estimated axis (``axis_ . axis_hint >= 0``); without it the axis is
        oriented so the weighted mean flexion is non-negative.

    Attributes
    ----------
    axis_ : ndarray, shape (3,)
        Unit hinge axis.
    explained_variance_ratio_ : ndarray, shape (3,)
        Eigenvalues of the rotation vectors' second moment, largest first, normalised.
    flexion_kde_ : CircularKDE
        Density of the flexion angle.
    bandwidth_ : float
        Its concentration.
    off_axis_rms_, off_axis_max_ : float
        Weighted RMS and maximum of the off-axis angle, radians.
    """

    def __init__(self, bandwidth="cv", cv=5, axis_hint=None):
        self.bandwidth = bandwidth
        self.cv = cv
        self.axis_hint = axis_hint

    def fit(self, X, y=None, sample_weight=None) -> HingeDensity:
        """Fit to rotations.

        Parameters
        ----------
        X : array-like, shape (n, 4)
            Quaternions, scalar-last (normalised here), at least one.
        y : None
            Ignored; present for the scikit-learn API.
        sample_weight : array-like, shape (n,), optional
            Non-negative weights, not all zero.

        Returns
        -------
        HingeDensity
            This estimator, fitted.
        """
        q = _check_quat(X, min_samples=1, estimator=self)
        w = check_weights(sample_weight, q.shape[0])
        r = Rotation.from_quat(q).as_rotvec()
        m = (r * w[:, None]).T @ r / np.sum(w)
        vals, vecs = np.linalg.eigh(m)
        axis = vecs[:, -1]
        if self.axis_hint is not None:
            hint = np.asarray(self.axis_hint, dtype=float)
            if hint.shape != (3,):
                raise ValueError(f"Expected `axis_hint` to have shape (3,), got {hint.shape}")
            flip = axis @ hint < 0
        else:
            flip = np.sum(w * (r @ axis)) < 0
        self.axis_ = -axis if flip else axis
        self.explained_variance_ratio_ = vals[::-1] / max(np.sum(vals), 1e-300)
        flex, off = _flexion_off_axis(q, self.axis_)
        self.off_axis_rms_ = float(np.sqrt(np.sum(w * off * off) / np.sum(w)))
        self.off_axis_max_ = float(np.max(off[w > 0]))
        self.flexion_kde_ = CircularKDE(bandwidth=self.bandwidth, cv=self.cv).fit(
            flex, sample_weight=w
        )
        self.bandwidth_ = self.flexion_kde_.bandwidth_
        self.n_features_in_ = 4
        return self

    def _check_fitted(self) -> None:
        check_is_fitted(self, "axis_")

    def flexion(self, X) -> np.ndarray:
        """Flexion angles about ``axis_``.

        Parameters
        ----------
        X : array-like, shape (n, 4)
            Quaternions, scalar-last.

        Returns
        -------
        ndarray, shape (n,)
            Flexion, radians, in ``[-pi, pi)``.
        """
        self._check_fitted()
        return _flexion_off_axis(_check_quat(X, estimator=self), self.axis_)[0]

    def off_axis(self, X) -> np.ndarray:
        """Off-axis angles: the residual rotation after the flexion.

        Parameters
        ----------
        X : array-like, shape (n, 4)
            Quaternions, scalar-last.

        Returns
        -------
        ndarray, shape (n,)
            Radians, in ``[0, pi]``.
        """
        self._check_fitted()
        return _flexion_off_axis(_check_quat(X, estimator=self), self.axis_)[1]

    def score_samples(self, X) -> np.ndarray:
        """Log density of the flexion of rotations.

        Parameters
        ----------
        X : array-like, shape (n, 4)
            Quaternions, scalar-last.

        Returns
        -------
        ndarray, shape (n,)
            Log density of the flexion angle, per radian.
        """
        self._check_fitted()
        check_n_features(self, X)
        flexion = self.flexion(X)
        return self.flexion_kde_.score_samples(flexion)

    def sample(self, n_samples: int = 1, random_state=None) -> np.ndarray:
        """Pure hinge rotations with flexion from the density.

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
        t = self.flexion_kde_.sample(n_samples, random_state)
        return np.column_stack([np.sin(0.5 * t)[:, None] * self.axis_, np.cos(0.5 * t)])
