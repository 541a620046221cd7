"""Pose-conditioned density of the arm's redundancy: ``p(phi | wrist pose)``.

The wrist pose in the shoulder's side frame (wrist position over arm length ``x``,
hand rotation ``R``) leaves one degree of freedom to the arm, the swivel angle ``phi``
(`romkit.arm.ik`). `SwivelDensity` is a conditional kernel density (Nadaraya-Watson
weights on the pose, a von Mises kernel on ``phi``)::

    p(phi | x, R) = sum_i w_i(x, R) V(phi - phi_i) / sum_i w_i(x, R)
    log w_i = -|x - x_i|^2 / (2 h^2) + k (tr(R_i^T R) - 3)

with ``V`` the von Mises density of concentration ``kappa``: for every pose it is a
mixture of normalised von Mises densities, so it integrates to 1 over the circle. With
the pose density ``p(x, R)`` of the same kernels it is the density of the whole 7-angle
configuration (the angles are a smooth bijection of ``(x, R, phi)`` away from the
straight arm); only the conditional is kept, since along a swivel circle the pose is
fixed and only ``p(phi | x, R)`` differs.

The three bandwidths ``h``, ``k``, ``kappa`` are chosen by held-out log-likelihood of
``phi`` given the pose, the folds being the takes (``groups``) so that a take's
neighbouring frames do not vouch for each other. Evaluation uses numpy only (from the
stored arrays); nothing here imports scikit-learn or scipy.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from romkit.arm.joint_limits import DEFAULT_PHYSICAL_BOUNDS, JointLimits
from romkit.arm.swivel_cost import pose_features
from romkit.rom.conditional_cv import heldout_grid_scores, log_i0, pair_terms

__all__ = ["SwivelDensity", "data_limits", "log_i0", "pose_features"]

#: Candidate bandwidths of the held-out selection.
H_GRID = (0.05, 0.08, 0.12, 0.2, 0.3)
K_GRID = (0.5, 2.0, 5.0, 15.0)
KAPPA_GRID = (2.0, 4.0, 8.0, 16.0, 32.0)
#: Training frames kept in the bandwidth selection (a seeded subset).
CV_MAX_SAMPLES = 1500
_CHUNK = 4096
_N_FEATURES = 12


def data_limits(
    angles: Any, quantile: float = 0.005, margin: float = np.radians(5.0)
) -> JointLimits:
    """Learnt feasibility box: the recorded angles' quantile range, widened.

    Parameters
    ----------
    angles : array-like, shape (n, 7)
        Recorded arm angles, radians.
    quantile : float
        Each angle's range is its ``[quantile, 1 - quantile]`` quantiles...
    margin : float
        ...widened by this much on each side (radians), then clipped to the
        physical domain of the angles.

    Returns
    -------
    JointLimits
    """
    v = np.asarray(angles, dtype=float)
    if v.ndim != 2 or v.shape[1] != 7 or v.shape[0] < 2:
        raise ValueError(f"Expected `angles` to have shape (n >= 2, 7), got {v.shape}")
    v = v[np.isfinite(v).all(1)]
    lo, hi = np.quantile(v, [quantile, 1.0 - quantile], axis=0)
    names = tuple(DEFAULT_PHYSICAL_BOUNDS)
    plo = np.array([DEFAULT_PHYSICAL_BOUNDS[n][0] for n in names])
    phi = np.array([DEFAULT_PHYSICAL_BOUNDS[n][1] for n in names])
    lo = np.clip(lo - margin, plo, phi)
    hi = np.clip(hi + margin, plo, phi)
    src = f"learnt: recorded {100 * quantile:g}-{100 * (1 - quantile):g} % range + margin"
    return JointLimits(lo, hi, names, src)


def _lse(a: np.ndarray, axis: int = -1) -> np.ndarray:
    m = np.max(a, axis=axis, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    return np.squeeze(m, axis) + np.log(np.sum(np.exp(a - m), axis=axis))


def _check_features(X: Any, name: str = "X") -> np.ndarray:
    X = np.asarray(X, dtype=float)
    if X.ndim != 2 or X.shape[1] != _N_FEATURES:
        raise ValueError(f"Expected `{name}` to have shape (n, {_N_FEATURES}), got {X.shape}")
    return X


class SwivelDensity:
    """Conditional kernel density of the swivel angle given the wrist pose.

    Parameters
    ----------
    bandwidth : "cv" or float
        Position kernel width ``h`` (units of arm length).
    rotation_concentration : "cv" or float
        Hand-rotation kernel concentration ``k`` (matrix Fisher, per unit of
        ``tr(R_i^T R) - 3``).
    kappa : "cv" or float
        Von Mises concentration of the swivel kernel.
    cv_max_samples : int
        Training frames (seeded subset) of the held-out selection.
    max_samples : int or None
        Frames kept (seeded subset) for evaluation; None keeps all.
    random_state : int or None

    Attributes
    ----------
    features_ : ndarray, shape (n, 12)
        Kept training poses (`pose_features`).
    phi_ : ndarray, shape (n,)
        Their swivel angles, radians.
    bandwidth_, rotation_concentration_, kappa_ : float
        The bandwidths in use.
    cv_scores_ : ndarray, shape (n_h, n_k, n_kappa) or None
        Mean held-out log-likelihood (nats per frame) of each candidate.
    """

    def __init__(
        self,
        bandwidth: str | float = "cv",
        rotation_concentration: str | float = "cv",
        kappa: str | float = "cv",
        cv_max_samples: int = CV_MAX_SAMPLES,
        max_samples: int | None = 20000,
        random_state: int | None = 0,
    ) -> None:
        self.bandwidth = bandwidth
        self.rotation_concentration = rotation_concentration
        self.kappa = kappa
        self.cv_max_samples = cv_max_samples
        self.max_samples = max_samples
        self.random_state = random_state

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """The constructor's parameters (scikit-learn convention).

        Parameters
        ----------
        deep : bool
            Unused (no sub-estimators).

        Returns
        -------
        dict
        """
        del deep
        keys = ("bandwidth", "rotation_concentration", "kappa", "cv_max_samples")
        return {k: getattr(self, k) for k in keys + ("max_samples", "random_state")}

    # ------------------------------------------------------------------ fitting
    def fit(self, X: Any, y: Any, groups: Any = None) -> SwivelDensity:
        """Fit from poses `X` (n, 12) and swivel angles `y` (n,).

        Parameters
        ----------
        X : array-like, shape (n, 12)
            `pose_features` of the training frames.
        y : array-like, shape (n,)
            Their swivel angles, radians.
        groups : array-like, shape (n,), optional
            Take of each frame: the held-out folds of the selection. Without it (or
            with one group) the folds are five contiguous blocks.

        Returns
        -------
        SwivelDensity
            Itself.
        """
        X = _check_features(X)
        y = np.asarray(y, dtype=float).reshape(-1)
        if y.shape[0] != X.shape[0] or X.shape[0] < 2:
            raise ValueError(
                f"Expected `y` of shape ({X.shape[0]},) and at least 2 frames, got {y.shape}"
            )
        ok = np.isfinite(X).all(1) & np.isfinite(y)
        X, y = X[ok], y[ok]
        g = np.zeros(X.shape[0], int) if groups is None else np.asarray(groups)[ok]
        rng = np.random.default_rng(self.random_state)
        self.cv_scores_: np.ndarray | None = None
        given: list[str | float] = [self.bandwidth, self.rotation_concentration, self.kappa]
        chosen: Any = given
        if any(isinstance(c, str) for c in given):
            for c in given:
                if isinstance(c, str) and c != "cv":
                    raise ValueError(f'Expected a bandwidth "cv" or a float, got {c!r}')
            chosen = self._select(X, y, g, rng)
        self.bandwidth_, self.rotation_concentration_, self.kappa_ = (float(c) for c in chosen)
        keep = np.arange(X.shape[0])
        if self.max_samples is not None and keep.size > self.max_samples:
            keep = np.sort(rng.choice(keep.size, self.max_samples, replace=False))
        self.features_ = X[keep].copy()
        self.phi_ = y[keep].copy()
        return self

    def _select(self, X, y, groups, rng) -> tuple[float, float, float]:
        n = X.shape[0]
        sub = np.arange(n)
        if n > self.cv_max_samples:
            sub = np.sort(rng.choice(n, self.cv_max_samples, replace=False))
        X, y, groups = X[sub], y[sub], groups[sub]
        labels = np.unique(groups)
        if labels.size >= 2:
            folds = [groups == lab for lab in labels]
        else:
            blocks = np.array_split(np.arange(X.shape[0]), 5)
            folds = [np.isin(np.arange(X.shape[0]), b) for b in blocks]
        grids = [
            (self.bandwidth,) if not isinstance(self.bandwidth, str) else H_GRID,
            (self.rotation_concentration,)
            if not isinstance(self.rotation_concentration, str)
            else K_GRID,
            (self.kappa,) if not isinstance(self.kappa, str) else KAPPA_GRID,
        ]
        total, count = heldout_grid_scores(X, y, folds, grids)
        if count == 0:
            raise ValueError("Expected held-out frames for the bandwidth selection, got none")
        self.cv_scores_ = total / count
        best = np.unravel_index(int(np.argmax(total)), total.shape)
        return grids[0][best[0]], grids[1][best[1]], grids[2][best[2]]

    # ------------------------------------------------------------------ evaluation
    def _check_fitted(self) -> None:
        if not hasattr(self, "features_"):
            raise RuntimeError("This SwivelDensity is not fitted yet; call `fit` first")

    def pose_log_weights(self, X: Any) -> tuple[np.ndarray, np.ndarray]:
        """Normalised log kernel weights of the training frames for poses `X`.

        Parameters
        ----------
        X : array-like, shape (m, 12)

        Returns
        -------
        lw : ndarray, shape (m, n)
            ``log w_i - log sum_i w_i``.
        d2 : ndarray, shape (m, n)
            Squared position distances.
        """
        self._check_fitted()
        X = _check_features(X)
        d2, tr = pair_terms(X, self.features_)
        lw = -d2 / (2 * self.bandwidth_**2) + self.rotation_concentration_ * tr
        return lw - _lse(lw)[:, None], d2

    def log_pdf_grid(self, X: Any, phi: Any) -> np.ndarray:
        """``log p(phi_j | X_i)`` for every pose and every swivel angle.

        Parameters
        ----------
        X : array-like, shape (m, 12)
        phi : array-like, shape (k,)

        Returns
        -------
        ndarray, shape (m, k)
        """
        phi = np.asarray(phi, dtype=float).reshape(-1)
        X = _check_features(X)
        out = np.empty((X.shape[0], phi.size))
        kap = self.kappa_
        const = kap - np.log(2 * np.pi) - log_i0(kap)
        c, s = np.cos(self.phi_), np.sin(self.phi_)
        cq, sq = np.cos(phi), np.sin(phi)
        step = max(1, _CHUNK // 8)
        for a in range(0, X.shape[0], step):
            lw, _ = self.pose_log_weights(X[a : a + step])
            m = lw.max(axis=1, keepdims=True)
            w = np.exp(lw - m)  # (m, n)
            # sum_i w_i exp(kappa (cos(phi - phi_i) - 1)) = w @ K, K (n, k)
            K = np.exp(kap * (np.outer(c, cq) + np.outer(s, sq) - 1.0))
            with np.errstate(divide="ignore"):
                out[a : a + step] = np.log(w @ K) + m + const
        return out

    def score_samples(self, X: Any, y: Any) -> np.ndarray:
        """``log p(y_i | X_i)`` per frame, nats.

        Parameters
        ----------
        X : array-like, shape (n, 12)
        y : array-like, shape (n,)
            Swivel angles, radians.

        Returns
        -------
        ndarray, shape (n,)
        """
        self._check_fitted()
        X = _check_features(X)
        y = np.asarray(y, dtype=float).reshape(-1)
        if y.shape[0] != X.shape[0]:
            raise ValueError(f"Expected `y` to have shape ({X.shape[0]},), got {y.shape}")
        out = np.empty(X.shape[0])
        kap = self.kappa_
        const = kap - np.log(2 * np.pi) - log_i0(kap)
        for a in range(0, X.shape[0], _CHUNK):
            lw, _ = self.pose_log_weights(X[a : a + _CHUNK])
            cos = np.cos(y[a : a + _CHUNK, None] - self.phi_[None, :]) - 1.0
            out[a : a + _CHUNK] = _lse(lw + kap * cos) + const
        return out

    def score(self, X: Any, y: Any) -> float:
        """Mean log-likelihood per frame (nats).

        Parameters
        ----------
        X : array-like, shape (n, 12)
        y : array-like, shape (n,)

        Returns
        -------
        float
        """
        return float(np.mean(self.score_samples(X, y)))

    # ------------------------------------------------------------------ storage
    def to_arrays(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        """JSON-able parameters and plain arrays for a model file.

        Returns
        -------
        params : dict
        arrays : dict of str to ndarray
        """
        self._check_fitted()
        params = {
            "bandwidth": self.bandwidth_,
            "rotation_concentration": self.rotation_concentration_,
            "kappa": self.kappa_,
            "n_samples": int(self.phi_.size),
        }
        return params, {"features": self.features_, "phi": self.phi_}

    @classmethod
    def from_arrays(cls, params: dict[str, Any], arrays: dict[str, np.ndarray]) -> SwivelDensity:
        """Inverse of `to_arrays` (the bandwidths fixed).

        Parameters
        ----------
        params : dict
        arrays : dict of str to ndarray

        Returns
        -------
        SwivelDensity
        """
        est = cls(
            float(params["bandwidth"]),
            float(params["rotation_concentration"]),
            float(params["kappa"]),
        )
        est.bandwidth_ = float(params["bandwidth"])
        est.rotation_concentration_ = float(params["rotation_concentration"])
        est.kappa_ = float(params["kappa"])
        est.features_ = _check_features(arrays["features"], "features")
        est.phi_ = np.asarray(arrays["phi"], dtype=float).reshape(-1)
        est.cv_scores_ = None
        if est.phi_.shape[0] != est.features_.shape[0]:
            raise ValueError(
                f"Expected `phi` of shape ({est.features_.shape[0]},), got {est.phi_.shape}"
            )
        return est
