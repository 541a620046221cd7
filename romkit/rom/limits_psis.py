"""Learnt joint limits: t proposals, Pareto-smoothed importance weights, weighted quantiles.

`pareto_smooth` is PSIS (Vehtari, Simpson, Gelman, Yao & Gabry 2024, "Pareto smoothed
importance sampling", JMLR 25): the largest ``M = min(n / 5, 3 sqrt(n))`` raw weights are
replaced by the quantiles of a generalised Pareto fitted to them (the empirical-Bayes fit
of Zhang & Stephens 2009, Technometrics 51), whose shape ``k`` diagnoses the weights:
below 0.5 or 0.7 the importance estimates are reliable, above 0.7 not. Used by
`romkit.rom.limits_importance`, with the multivariate t densities and draws of its
proposals.
"""

from __future__ import annotations

import numpy as np
from scipy.special import gammaln

__all__ = ["pareto_smooth", "weighted_quantiles"]


def _log_t(z: np.ndarray, chol: np.ndarray, df: float) -> np.ndarray:
    """Log density of a multivariate t at points `z - centre` (rows) given the Cholesky factor."""
    k = chol.shape[0]
    y = np.linalg.solve(chol, z.T)
    q = np.sum(y * y, axis=0)
    logdet = np.sum(np.log(np.diag(chol)))
    return (
        gammaln((df + k) / 2)
        - gammaln(df / 2)
        - 0.5 * k * np.log(df * np.pi)
        - logdet
        - 0.5 * (df + k) * np.log1p(q / df)
    )


def _t_draws(rng: np.random.Generator, n: int, centre, chol, df) -> np.ndarray:
    k = centre.size
    z = rng.standard_normal((n, k)) @ chol.T
    g = rng.chisquare(df, size=(n, 1)) / df
    return centre + z / np.sqrt(g)


def _gpd_fit(x: np.ndarray) -> tuple[float, float]:
    """Shape ``k`` of a generalised Pareto fitted to exceedances `x` > 0 (Zhang & Stephens).

    The empirical-Bayes estimate of Zhang & Stephens (2009): a grid of ``theta`` values,
    each with its profile shape ``k(theta) = -mean(log1p(-theta x))`` and profile
    likelihood, averaged with the likelihood weights; then the weak prior of Vehtari et
    al. (2024) shrinking ``k`` towards 0.5 with weight 10 samples. Returns ``(k, scale)``
    in the convention ``F(x) = 1 - (1 + k x / scale)**(-1 / k)`` (``k > 0``: heavy tail).
    """
    x = np.sort(np.asarray(x, dtype=float))
    n = x.size
    m = 30 + int(np.sqrt(n))
    j = np.arange(1, m + 1)
    quart = x[max(int(n / 4 + 0.5) - 1, 0)]
    theta = 1.0 / x[-1] + (1.0 - np.sqrt(m / (j - 0.5))) / (3.0 * quart)
    with np.errstate(divide="ignore", invalid="ignore"):
        kk = -np.mean(np.log1p(-theta[:, None] * x[None, :]), axis=1)
        ll = n * (np.log(theta / kk) + kk - 1.0)
    good = np.isfinite(ll)
    if not np.any(good):
        return np.inf, np.nan
    theta, ll = theta[good], ll[good]
    w = np.exp(ll - ll.max())
    w /= w.sum()
    th = float(np.sum(theta * w))
    # Zhang & Stephens' shape is -k of the convention above; their theta is -k / scale.
    k = float(np.mean(np.log1p(-th * x)))
    scale = -k / th if th != 0 else float(np.mean(x))
    return (n * k + 10 * 0.5) / (n + 10), scale


def pareto_smooth(log_w: np.ndarray) -> tuple[np.ndarray, float]:
    """Pareto-smoothed normalised importance weights and the Pareto shape ``k``.

    Parameters
    ----------
    log_w : ndarray, shape (n,)
        Log raw weights (``-inf`` allowed).

    Returns
    -------
    weights : ndarray, shape (n,)
        Smoothed weights, sum 1.
    k : float
        Pareto shape of the largest ``M = min(n / 5, 3 sqrt(n))`` weights; ``inf`` when
        fewer than 2 weights are positive.
    """
    log_w = np.asarray(log_w, dtype=float)
    n = log_w.size
    fin = np.isfinite(log_w)
    if fin.sum() < 2:
        return np.where(fin, 1.0, 0.0) / max(fin.sum(), 1), np.inf
    w = np.zeros(n)
    w[fin] = np.exp(log_w[fin] - log_w[fin].max())
    m = int(min(n / 5, 3 * np.sqrt(n)))
    order = np.argsort(w)
    tail, cut = order[-m:], w[order[-m - 1]]
    exceed = w[tail] - cut
    if m < 5 or cut <= 0 or not np.all(exceed > 0):
        k = np.inf if cut <= 0 else 0.0
    else:
        k, sigma = _gpd_fit(exceed)
        if np.isfinite(k) and sigma > 0:
            # Replace the tail by the fitted quantiles, truncated at the largest raw weight.
            p = (np.arange(1, m + 1) - 0.5) / m
            q = sigma / k * ((1.0 - p) ** (-k) - 1.0) if abs(k) > 1e-8 else -sigma * np.log1p(-p)
            w[tail] = np.minimum(cut + q, w.max())
    return w / w.sum(), float(k)


def weighted_quantiles(x: np.ndarray, w: np.ndarray, q) -> np.ndarray:
    """Quantiles of weighted draws, column by column (midpoint rule of the sorted weights).

    Parameters
    ----------
    x : ndarray, shape (n, k)
    w : ndarray, shape (n,)
        Weights, sum 1.
    q : array-like, shape (p,)
        Probabilities in [0, 1].

    Returns
    -------
    ndarray, shape (p, k)
    """
    q = np.asarray(q, dtype=float)
    out = np.empty((q.size, x.shape[1]))
    for c in range(x.shape[1]):
        order = np.argsort(x[:, c])
        xs, ws = x[order, c], w[order]
        cdf = np.cumsum(ws) - 0.5 * ws
        out[:, c] = np.interp(q, cdf, xs)
    return out
