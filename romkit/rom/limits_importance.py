"""Learnt joint limits, the fast method: importance sampling of the endpoint posterior.

The posterior is the one `romkit.rom.limits_posterior` defines (same model, priors,
outliers, binned statistics), in the sampler's coordinates ``u = (L, U, logit of log
sigma[, wL, wU])`` (`_Unbounded`, Jacobian included), where it is close to a normal.

Method
------
1. The mode of the posterior in ``u``: damped Newton steps from the start point (the
   posterior maximum of `start_point`), gradient and Hessian by central differences,
   all the stencil's points in one vectorised call, several step lengths tried at once.
2. A proposal: a multivariate Student-t (``df = 5``, heavier tails than the posterior)
   centred on the mode with the scale ``1.2**2 inv(-H)`` (the Laplace approximation,
   widened). ``n_draws`` draws are evaluated in one vectorised call and weighted by
   ``p(u) / q(u)``.
3. While that is not good enough (Pareto ``k`` >= 0.5 or an effective sample size below
   half the draws), up to 6 proposals in all: a further t proposal with the weighted mean
   and covariance (widened) of all the draws so far; all the sets are kept and weighted
   by the equal mixture of the proposals (multiple importance sampling with the balance
   heuristic: unbiased whatever the proposals; adaptive importance sampling).
4. Pareto-smoothed weights (PSIS, Vehtari et al. 2024): the largest ``M = min(N / 5,
   3 sqrt(N))`` weights are replaced by the quantiles of a generalised Pareto fitted to
   them (Zhang & Stephens 2009); its shape ``k`` is the diagnostic. With ``k < 0.7`` the
   weighted quantiles are reliable (the paper's threshold for ``N`` of a few thousand);
   `EndpointEstimator` falls back to emcee otherwise, or when the effective sample size
   ``(sum w)**2 / sum w**2`` is below its ``min_ess``.

Reported values are weighted medians and 2.5 / 97.5 % quantiles of the draws.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from romkit.rom.limits_likelihood import BIN_FRACTION
from romkit.rom.limits_posterior import _LogPosterior, _Unbounded, start_point
from romkit.rom.limits_psis import _log_t, _t_draws, pareto_smooth

__all__ = [
    "ImportanceFit",
    "ImportanceResult",
    "fit_importance",
    "importance_sample",
    "posterior_mode",
]

#: Degrees of freedom of the t proposals.
PROPOSAL_DF = 5.0
#: Widening of the Laplace scale in the first proposal.
PROPOSAL_WIDEN = 1.2


@dataclass(frozen=True)
class ImportanceResult:
    """Weighted posterior draws and their diagnostics.

    Parameters
    ----------
    draws : ndarray, shape (n, k)
        Draws in the sampler's coordinates.
    log_prob : ndarray, shape (n,)
        Log target density of each draw (``-inf`` outside the prior).
    weights : ndarray, shape (n,)
        Normalised, Pareto-smoothed importance weights (sum 1).
    ess : float
        Effective sample size ``1 / sum(weights**2)``.
    pareto_k : float
        Shape of the generalised Pareto fitted to the largest raw weights.
    stages : int
        Proposals used (1 or 2).
    """

    draws: np.ndarray
    log_prob: np.ndarray
    weights: np.ndarray
    ess: float
    pareto_k: float
    stages: int


def _stencil(k: int) -> np.ndarray:
    """Offsets (in steps) of the central-difference gradient and Hessian, shape (m, k)."""
    rows = [np.zeros(k)]
    eye = np.eye(k)
    for i in range(k):
        rows += [eye[i], -eye[i]]
    for i in range(k):
        for j in range(i + 1, k):
            for si, sj in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
                rows.append(si * eye[i] + sj * eye[j])
    return np.array(rows)


def _grad_hess(f: Callable, u: np.ndarray, h: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Value, gradient and Hessian of `f` at `u` by central differences of steps `h`."""
    k = u.size
    st = _stencil(k)
    v = f(u + st * h)
    f0 = v[0]
    fp, fm = v[1 : 2 * k + 1 : 2], v[2 : 2 * k + 1 : 2]
    g = (fp - fm) / (2 * h)
    H = np.diag((fp - 2 * f0 + fm) / (h * h))
    at = 2 * k + 1
    for i in range(k):
        for j in range(i + 1, k):
            pp, pm, mp, mm = v[at : at + 4]
            H[i, j] = H[j, i] = (pp - pm - mp + mm) / (4 * h[i] * h[j])
            at += 4
    return float(f0), g, H


def posterior_mode(
    f: Callable, u0: np.ndarray, h: np.ndarray, max_iter: int = 30
) -> tuple[np.ndarray, np.ndarray, bool]:
    """Mode of a smooth log density and its negative Hessian there (damped Newton).

    Parameters
    ----------
    f : callable
        Vectorised log density, ``f(u)`` with `u` of shape (m, k) -> shape (m,).
    u0 : ndarray, shape (k,)
        Start, close to the mode.
    h : ndarray, shape (k,)
        First finite-difference steps (about a tenth of the posterior scale); refined to
        a fifth of the Laplace standard deviations.
    max_iter : int
        Newton iterations at most.

    Returns
    -------
    mode : ndarray, shape (k,)
    neg_hessian : ndarray, shape (k, k)
        ``-H`` at the mode (positive definite when `ok`).
    ok : bool
        The stencil is finite and ``-H`` positive definite at the returned point.
    """
    u = np.array(u0, dtype=float)
    h = np.array(h, dtype=float)
    reach = 20.0 * h  # trust region: at most this far per iteration
    steps = np.array([1.0, 0.5, 0.25, 0.1, 0.03, 0.01])
    A = np.eye(u.size)
    ok = False
    for _ in range(max_iter):
        for _shrink in range(4):  # a stencil across a prior wall: smaller steps
            f0, g, H = _grad_hess(f, u, h)
            if np.isfinite(f0) and np.all(np.isfinite(g)) and np.all(np.isfinite(H)):
                break
            h = h / 4
        else:
            return u, -H, False
        A = -H
        try:
            np.linalg.cholesky(A)
            ok = True
            delta = np.linalg.solve(A, g)
        except np.linalg.LinAlgError:
            ok = False
            # Not concave here: Newton with the curvatures' absolute values (a saddle-free
            # step), within the trust region below.
            lam, vec = np.linalg.eigh(0.5 * (A + A.T))
            lam = np.maximum(np.abs(lam), 1e-6 * max(float(np.max(np.abs(lam))), 1e-300))
            delta = vec @ ((vec.T @ g) / lam)
        delta = delta * min(1.0, 1.0 / float(np.max(np.abs(delta) / reach)))
        cand = u + steps[:, None] * delta
        fc = f(cand)
        best = int(np.argmax(fc))
        sd = np.sqrt(np.clip(np.diag(np.linalg.inv(A)), 1e-300, None)) if ok else h * 10
        if not fc[best] > f0:
            if ok:
                h = np.clip(0.2 * sd, 1e-3 * h, 10 * h)  # refine the steps, stop
                f0, g, H = _grad_hess(f, u, h)
                A = -H
                try:
                    np.linalg.cholesky(A)
                except np.linalg.LinAlgError:
                    ok = False
            break
        u = cand[best]
        h = np.clip(0.2 * sd, 1e-3 * h, 10 * h) if ok else h
        if ok and fc[best] - f0 < 1e-6 and np.all(np.abs(steps[best] * delta) < 1e-3 * sd):
            break
    return u, A, ok


def importance_sample(
    f: Callable,
    mode: np.ndarray,
    neg_hessian: np.ndarray,
    rng: np.random.Generator,
    n_draws: int,
    max_stages: int = 6,
) -> ImportanceResult:
    """Importance draws of a log density around its mode (t proposals, see the module).

    Parameters
    ----------
    f : callable
        Vectorised log target density, shape (m, k) -> (m,).
    mode : ndarray, shape (k,)
    neg_hessian : ndarray, shape (k, k)
        Positive definite ``-H`` at `mode`.
    rng : numpy Generator
    n_draws : int
        Draws per proposal.
    max_stages : int
        Proposals at most (the first at the mode, the others moment-matched).

    Returns
    -------
    ImportanceResult
    """
    cov = PROPOSAL_WIDEN**2 * np.linalg.inv(neg_hessian)
    centres = [np.asarray(mode, dtype=float)]
    chols = [np.linalg.cholesky(0.5 * (cov + cov.T))]
    u = np.empty((0, centres[0].size))
    lp = np.empty(0)
    while True:
        new = _t_draws(rng, n_draws, centres[-1], chols[-1], PROPOSAL_DF)
        u, lp = np.vstack([u, new]), np.r_[lp, f(new)]
        # Balance heuristic: every draw weighted by the mixture of all proposals so far.
        lq = np.logaddexp.reduce(
            [_log_t(u - c, L, PROPOSAL_DF) for c, L in zip(centres, chols, strict=True)], axis=0
        ) - np.log(len(centres))
        w, k = pareto_smooth(lp - lq)
        ess = 1.0 / float(np.sum(w * w))
        if (k < 0.5 and ess >= 0.5 * u.shape[0]) or len(centres) == max_stages:
            break
        # Next proposal: the weighted moments of all draws so far, widened.
        mean = w @ u
        d = u - mean
        cov_w = (d * w[:, None]).T @ d * PROPOSAL_WIDEN**2
        try:
            chol = np.linalg.cholesky(0.5 * (cov_w + cov_w.T) + 1e-12 * np.diag(np.diag(cov)))
        except np.linalg.LinAlgError:
            break
        centres.append(mean)
        chols.append(chol)
    return ImportanceResult(u, lp, w, ess, k, len(centres))


def _polish(posterior, t0, bw, width0, sigma_min, n):
    """Newton's mode from `t0` on bins fine for its sigma: (value, v, -H, theta, post, bw)."""
    v = A = post = centred = None
    for it in range(3):
        bw_new = max(BIN_FRACTION * max(float(np.exp(t0[2])), sigma_min), width0)
        if bw_new >= 0.7 * bw and it > 0:
            break
        bw = bw_new
        post = posterior(bw)
        target = _Unbounded(post)
        centred = _Centred(target)
        u0 = target.from_theta(t0)[0]
        u0[2] = np.clip(u0[2], -6.0, 6.0)
        v0 = centred.from_u(u0)[0]
        width = max(float(np.exp(t0[2])), (t0[1] - t0[0]) / n)
        dv = min(0.1 * width / max(t0[1] - t0[0], 1e-12), 0.5)
        h = np.r_[0.1 * width, dv, 0.1, 0.1 * np.sqrt((np.abs(t0[3:]) + 1.0 / n) / n)]
        v, A, ok = posterior_mode(centred, v0, h)
        if not ok:
            return None
        t0 = target.to_theta(centred.to_u(v))[0]
    return float(centred(v[None])[0]), v, A, t0, post, bw


class _Centred:
    """The sampler's log-posterior in ``v = (c, log(U - L), u2[, wL, wU])``, ``c = (L + U) / 2``.

    Wraps `_Unbounded` (``u = (L, U, u2, ...)``) with the log-Jacobian ``log(U - L)``:
    the same posterior, without the wall ``L < U`` (which the posterior maximum touches
    when ``U - L`` is below ``sigma``: then only ``U - L``'s volume keeps it away).
    """

    def __init__(self, target: _Unbounded) -> None:
        self.target = target

    @staticmethod
    def to_u(v: np.ndarray) -> np.ndarray:
        v = np.atleast_2d(np.asarray(v, dtype=float))
        u = v.copy()
        half = 0.5 * np.exp(v[:, 1])
        u[:, 0], u[:, 1] = v[:, 0] - half, v[:, 0] + half
        return u

    @staticmethod
    def from_u(u: np.ndarray) -> np.ndarray:
        u = np.atleast_2d(np.asarray(u, dtype=float))
        v = u.copy()
        v[:, 0] = 0.5 * (u[:, 0] + u[:, 1])
        v[:, 1] = np.log(np.maximum(u[:, 1] - u[:, 0], 1e-12))
        return v

    def __call__(self, v: np.ndarray) -> np.ndarray:
        v = np.atleast_2d(np.asarray(v, dtype=float))
        with np.errstate(over="ignore"):
            return self.target(self.to_u(v)) + v[:, 1]


@dataclass(frozen=True)
class ImportanceFit:
    """Importance draws with the posterior they sample and its mode.

    Parameters
    ----------
    result : ImportanceResult
        The draws, weights and diagnostics.
    start : ndarray, shape (k,)
        The mode in the sampler's coordinates, as ``(L, U, log sigma[, wL, wU])``.
    post : _LogPosterior
        The posterior (on bins of `bin_width`).
    bin_width : float
        Bin width of the posterior's statistics (radians).
    """

    result: ImportanceResult
    start: np.ndarray
    post: _LogPosterior
    bin_width: float


def fit_importance(
    posterior: Callable[[float], _LogPosterior],
    x: np.ndarray,
    width0: float,
    sigma_min: float,
    rng: np.random.Generator,
    n_draws: int,
) -> ImportanceFit | None:
    """Mode, Laplace scale and importance draws of one angle's endpoint posterior.

    Parameters
    ----------
    posterior : callable
        ``posterior(bin_width)`` builds the posterior on bins of that width.
    x : ndarray, shape (n,)
        The samples, sorted.
    width0 : float
        The finest bin width (radians).
    sigma_min : float
        Lower bound of ``sigma``.
    rng : numpy Generator
    n_draws : int
        Draws per proposal.

    Returns
    -------
    ImportanceFit or None
        None when no concave mode was found (the caller falls back to emcee).

    Notes
    -----
    The start is `start_point` on coarse bins (``BIN_FRACTION`` of 1/50 of the data's
    range, or `width0`): cheap, and close to the mode; the mode is then polished on bins
    of ``BIN_FRACTION * sigma`` (the posterior the draws are weighted by), rebinned once
    more when the polished ``sigma`` is much smaller than the bins assumed.
    A posterior with a second, higher mode far from the start (seen on one angle of one
    take: the raw range with a tiny sigma against a narrower box with a large one) gives
    a poor Pareto ``k``, and the caller falls back to emcee.
    """
    n = x.size
    span = float(x[-1] - x[0])
    bw = max(width0, BIN_FRACTION * span / 50.0)
    t0 = start_point(posterior(bw), x, xatol=1e-3, fatol=0.05)
    best = _polish(posterior, t0, bw, width0, sigma_min, n)
    if best is None:
        return None
    _, v, A, t0, post, bw = best
    centred = _Centred(_Unbounded(post))
    res = importance_sample(centred, v, A, rng, n_draws)
    # Back to the sampler's coordinates (the Jacobian's term removed from log_prob).
    res = ImportanceResult(
        draws=centred.to_u(res.draws), log_prob=res.log_prob - res.draws[:, 1],
        weights=res.weights, ess=res.ess, pareto_k=res.pareto_k, stages=res.stages,
    )  # fmt: skip
    return ImportanceFit(result=res, start=t0, post=post, bin_width=bw)
