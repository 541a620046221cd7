"""Learnt joint limits, the emcee chain: `run_chain` samples the endpoint posterior.

`EndpointEstimator` (`romkit.rom.limits_sampler`) uses it with ``method="emcee"`` and as
the fallback of importance sampling. The walkers start in a small ball around the
posterior maximum; see `romkit.rom.limits_posterior` for the moves and the check.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from romkit.rom.limits_posterior import _LogPosterior, _Unbounded

__all__ = ["ChainResult", "run_chain"]


@dataclass(frozen=True)
class ChainResult:
    """Flat draws of an emcee chain and its diagnostics.

    Parameters
    ----------
    draws : ndarray, shape (n, k)
        Draws in the sampler's coordinates (`_Unbounded`).
    log_prob : ndarray, shape (n,)
        Log-posterior of each draw in the model's coordinates (Jacobian removed).
    autocorr_time : ndarray, shape (k,)
        Integrated autocorrelation times (steps).
    n_steps : int
        Steps kept.
    converged : bool
        ``n_steps >= factor * max(autocorr_time)``.
    acceptance_fraction : float
        Mean acceptance fraction of the walkers.
    """

    draws: np.ndarray
    log_prob: np.ndarray
    autocorr_time: np.ndarray
    n_steps: int
    converged: bool
    acceptance_fraction: float


def run_chain(
    post: _LogPosterior,
    t0: np.ndarray,
    n_samples: int,
    rng: np.random.Generator,
    *,
    n_walkers: int,
    n_steps: int,
    n_burn: int,
    max_steps: int | None,
    thin: int,
    factor: float,
) -> ChainResult:
    """Run emcee's `EnsembleSampler` from a ball around `t0` until converged or `max_steps`.

    Parameters
    ----------
    post : _LogPosterior
    t0 : ndarray, shape (k,)
        Start ``(L, U, log sigma[, wL, wU])``.
    n_samples : int
        Number of samples of the data (sets the ball's size).
    rng : numpy Generator
    n_walkers, n_steps, n_burn, max_steps, thin
        As in `EndpointEstimator`.
    factor : float
        Converged when at least this many autocorrelation times long.

    Returns
    -------
    ChainResult
    """
    nd = post.ndim
    nw = int(n_walkers)
    s0 = np.exp(t0[2])
    # Small ball: a fraction of the posterior width of an endpoint, ~ max(s, range/n),
    # and of a weight, ~ sqrt(w / n).
    width = max(s0, (t0[1] - t0[0]) / n_samples)
    spread = np.r_[
        0.1 * width, 0.1 * width, 0.02, 0.1 * np.sqrt((t0[3:] + 1.0 / n_samples) / n_samples)
    ]

    def ball(scale, k):
        p = t0 + scale * rng.standard_normal((k, nd))
        p[:, 3:] = np.abs(p[:, 3:])  # reflected at w = 0
        return p

    p0 = ball(spread, nw)
    bad = ~np.isfinite(post(p0))
    for _ in range(100):
        if not bad.any():
            break
        p0[bad] = ball(0.1 * spread, int(bad.sum()))
        bad = ~np.isfinite(post(p0))
    p0[bad] = t0

    import emcee

    moves = [(emcee.moves.DEMove(), 0.9), (emcee.moves.StretchMove(), 0.1)]
    target = _Unbounded(post)
    sampler = emcee.EnsembleSampler(nw, nd, target, vectorize=True, moves=moves)
    sampler.random_state = np.random.RandomState(int(rng.integers(2**31 - 1))).get_state()
    state = target.from_theta(p0)
    if int(n_burn) > 0:
        state = sampler.run_mcmc(state, int(n_burn))
        sampler.reset()
    sampler.run_mcmc(state, int(n_steps))
    n_max = 3 * int(n_steps) if max_steps is None else int(max_steps)
    while True:  # extend a chain that is too short, up to `max_steps`
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            tau = np.asarray(sampler.get_autocorr_time(tol=0), dtype=float)
        tmax = float(np.max(tau)) if np.all(np.isfinite(tau)) else np.inf
        n_done = sampler.iteration
        if n_done >= factor * tmax or n_done >= n_max:
            break
        want = factor * tmax * 1.1 if np.isfinite(tmax) else n_max
        sampler.run_mcmc(None, int(min(n_max, max(want, n_done + 100))) - n_done)
    thin = max(int(thin), 1)
    flat_u = sampler.get_chain(flat=True, thin=thin)
    log_prob = sampler.get_log_prob(flat=True, thin=thin) - target.log_jacobian(flat_u)
    return ChainResult(
        draws=flat_u,
        log_prob=log_prob,
        autocorr_time=tau,
        n_steps=int(n_done),
        converged=bool(n_done >= factor * tmax),
        acceptance_fraction=float(np.mean(sampler.acceptance_fraction)),
    )
