"""Learnt joint limits, the fast method: importance sampling against emcee and known truths."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.stats import genpareto, multivariate_normal

from romkit.rom.limits import ConvergenceWarning, EndpointEstimator
from romkit.rom.limits_importance import importance_sample, posterior_mode
from romkit.rom.limits_psis import pareto_smooth, weighted_quantiles

BOUNDS = (-np.pi, np.pi)


def noisy_uniform(seed, n, lower, upper, sigma, n_out=0):
    rng = np.random.default_rng(seed)
    x = rng.uniform(lower, upper, n) + sigma * rng.standard_normal(n)
    return np.r_[x, rng.uniform(*BOUNDS, n_out)]


# ---- the building blocks, on closed-form targets -----------------------------------


@pytest.mark.parametrize("k", [-0.2, 0.3, 0.8])
def test_pareto_shape_of_known_generalised_pareto_tails(k):
    """Raw weights drawn from a GPD of shape k: the fitted shape is k (within 0.1)."""
    w = genpareto.rvs(k, scale=1.0, size=5000, random_state=np.random.default_rng(0))
    _, k_hat = pareto_smooth(np.log(1.0 + w))  # a shifted GPD tail has the same shape
    assert k_hat == pytest.approx(k, abs=0.1)


def test_pareto_smoothing_keeps_light_tails_and_normalises():
    rng = np.random.default_rng(1)
    lw = rng.normal(0.0, 0.3, 2000)
    w, k = pareto_smooth(np.r_[lw, -np.inf])
    assert k < 0.3
    assert w.sum() == pytest.approx(1.0) and w[-1] == 0.0
    # Smoothing moves only the largest M weights, never above the largest raw one.
    raw = np.exp(lw - lw.max())
    raw /= raw.sum()
    order = np.argsort(raw)[: 2000 - int(3 * np.sqrt(2001))]
    np.testing.assert_allclose(w[order] / w[order].sum(), raw[order] / raw[order].sum())


def test_weighted_quantiles_match_percentiles_and_repeats():
    rng = np.random.default_rng(2)
    x = rng.standard_normal((4001, 2))
    q = weighted_quantiles(x, np.full(4001, 1 / 4001), [0.025, 0.5, 0.975])
    # Conventions differ (midpoints of the weights vs numpy's linear rule) by a fraction of
    # the gap between order statistics, ~4e-3 at the 2.5% point of 4001 normal draws.
    np.testing.assert_allclose(q, np.percentile(x, [2.5, 50, 97.5], axis=0), atol=5e-3)
    # Integer weights are repeats: weight 3 on a value is that value three times.
    v = np.array([[0.0], [1.0], [2.0]])
    assert weighted_quantiles(v, np.array([0.2, 0.6, 0.2]), [0.5])[0, 0] == pytest.approx(1.0)


def test_mode_and_importance_draws_of_a_known_normal():
    """A correlated 3-d normal target: exact mode and Hessian, moments and quantiles."""
    mean = np.array([0.3, -1.0, 2.0])
    A = np.array([[1.0, 0.6, 0.0], [0.6, 2.0, -0.3], [0.0, -0.3, 0.5]])
    cov = np.linalg.inv(A)
    target = multivariate_normal(mean, cov)

    def f(u):
        return np.atleast_1d(target.logpdf(u))

    u, negH, ok = posterior_mode(f, mean + 0.5, np.full(3, 0.1))
    assert ok
    np.testing.assert_allclose(u, mean, atol=1e-6)
    np.testing.assert_allclose(negH, A, rtol=1e-4, atol=1e-6)
    res = importance_sample(f, u, negH, np.random.default_rng(3), 2000)
    assert res.stages == 1 and res.pareto_k < 0.5 and res.ess > 1000
    sd = np.sqrt(np.diag(cov))
    # 4 Monte Carlo standard errors of the mean (ESS > 1000), 0.15 sd for the 2.5% points.
    assert np.all(np.abs(res.weights @ res.draws - mean) <= 4 * sd / np.sqrt(1000))
    q = weighted_quantiles(res.draws, res.weights, [0.025, 0.975])
    assert np.all(np.abs(q - (mean + np.outer([-1.96, 1.96], sd))) <= 0.15 * sd)


# ---- the estimator: importance sampling against emcee -----------------------------


TRUTH = (-0.4, 1.1, 0.02)  # L, U, sigma in radians


@pytest.fixture(scope="module")
def both_fits():
    """Importance sampling and a long emcee chain on 3000 noisy-uniform samples + outliers."""
    x = noisy_uniform(30, 3000, *TRUTH, n_out=10)
    fast = EndpointEstimator(physical_bounds=BOUNDS, random_state=0).fit(x)
    slow = EndpointEstimator(method="emcee", physical_bounds=BOUNDS, random_state=0).fit(x)
    return fast, slow


def _rows(est):
    return [
        (est.lower_, est.lower_interval_),
        (est.upper_, est.upper_interval_),
        (est.sigma_, est.sigma_interval_),
    ]


def test_fast_fit_is_importance_sampling_and_diagnosed(both_fits):
    fast, slow = both_fits
    assert fast.method_ == "importance" and slow.method_ == "emcee"
    assert fast.converged_ and slow.converged_
    assert fast.pareto_k_ < 0.7 and fast.ess_ >= 400
    # autocorr_time_ of importance sampling: draws per effective draw (>= 1).
    np.testing.assert_allclose(fast.autocorr_time_, fast.n_steps_ / fast.ess_)
    assert np.all(fast.autocorr_time_ >= 1.0)
    # chain_ is an equally weighted resample of the posterior, inside the prior.
    L, U, S = fast.chain_.T
    assert np.all((L < U) & (S > 0)) and np.all(np.isfinite(fast.log_prob_))


def test_both_methods_cover_the_known_truth(both_fits):
    """The closed-form truth lies in both methods' 95% intervals (tolerance: 1.7 half-widths)."""
    for est in both_fits:
        for (_, (lo, hi)), truth in zip(_rows(est), TRUTH, strict=True):
            assert abs(truth - (lo + hi) / 2) <= 1.7 * (hi - lo) / 2


def test_same_posterior_as_emcee(both_fits):
    """Medians inside emcee's intervals; interval ends within 20% of emcee's width."""
    fast, slow = both_fits
    for (m, iv), (_, ref) in zip(_rows(fast), _rows(slow), strict=True):
        width = ref[1] - ref[0]
        assert ref[0] <= m <= ref[1]
        np.testing.assert_allclose(iv, ref, atol=0.2 * width)


def test_same_posterior_as_emcee_with_few_samples():
    """15 samples: sigma is barely identified (a funnel), the proposals adapt; vs emcee."""
    x = noisy_uniform(6, 15, 0.0, 1.0, 0.02)
    fast = EndpointEstimator(random_state=0).fit(x)
    assert fast.method_ == "importance" and fast.pareto_k_ < 0.7
    # A long chain (~50 autocorrelation times of 20-28 steps here), not extended.
    slow = EndpointEstimator(method="emcee", n_steps=1200, max_steps=1200, random_state=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        slow.fit(x)
    for (m, iv), (_, ref) in zip(_rows(fast)[:2], _rows(slow)[:2], strict=True):
        width = ref[1] - ref[0]
        assert ref[0] <= m <= ref[1]
        np.testing.assert_allclose(iv, ref, atol=0.2 * width)


def test_poor_diagnostic_falls_back_to_emcee():
    x = noisy_uniform(7, 500, 0.0, 1.0, 0.02)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        est = EndpointEstimator(min_ess=1e9, n_steps=100, max_steps=100, random_state=0)
        est.fit(x)
    assert est.method_ == "emcee"
    # The importance diagnostics that failed are kept for the record.
    assert np.isfinite(est.pareto_k_) and est.ess_ < 1e9
    assert est.chain_.shape == (est.n_steps_ * 32, 3)
