"""Learnt joint limits: likelihood accuracy, coverage of the truth, outliers, convergence."""

from __future__ import annotations

import contextlib
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import trapezoid  # np.trapezoid is numpy 2 only
from scipy.stats import norm

from romkit.arm.angles import ARM_DOF_NAMES
from romkit.arm.joint_limits import JointLimits
from romkit.errors import RomkitWarning
from romkit.rom.limits import (
    DEFAULT_PHYSICAL_BOUNDS,
    ConvergenceWarning,
    EndpointEstimator,
    LearntLimits,
    endpoint_log_likelihood,
    endpoint_log_pdf,
    estimate_limits,
    log_gauss_mass,
)
from romkit.rom.limits_posterior import _LogPosterior

BOUNDS = (-np.pi, np.pi)


@contextlib.contextmanager
def _no_check():
    """Let a ConvergenceWarning pass silently (deliberately short chains)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        yield


def noisy_uniform(rng, n, lower, upper, sigma, n_out=0, bounds=BOUNDS):
    """Uniform on [lower, upper] plus Gaussian noise, and `n_out` uniform outliers."""
    x = rng.uniform(lower, upper, n) + sigma * rng.standard_normal(n)
    out = rng.uniform(bounds[0], bounds[1], n_out)
    return x, out


# ---- likelihood ----------------------------------------------------------------------


def test_log_gauss_mass_matches_cdf_difference():
    rng = np.random.default_rng(0)
    # Moderate values, where the plain CDF difference is itself accurate.
    a = rng.uniform(-5, 3, 500)
    b = a + rng.uniform(1e-2, 6, 500)
    want = np.log(norm.cdf(b) - norm.cdf(a))
    np.testing.assert_allclose(log_gauss_mass(a, b), want, rtol=1e-10, atol=1e-13)


def test_log_gauss_mass_far_tails_are_finite_and_accurate():
    # Both ends far in the upper tail: Phi(b) - Phi(a) = Q(a) - Q(b), both tiny.
    a = np.array([30.0, 10.0, -31.0, -1e4, -1e4, 1e3])
    b = np.array([31.0, 10.5, -30.0, -9990.0, 1e4, 1e3 + 1.0])
    got = log_gauss_mass(a, b)
    assert np.all(np.isfinite(got))
    assert got[4] == pytest.approx(0.0, abs=1e-300)
    for i in (0, 1):  # Q(a) - Q(b) in the representable range of sf
        want = np.log(norm.sf(a[i]) - norm.sf(b[i]))
        assert got[i] == pytest.approx(want, rel=1e-10)
    assert got[2] == pytest.approx(np.log(norm.cdf(-30.0) - norm.cdf(-31.0)), rel=1e-10)
    # Far beyond sf's range: the leading term of the asymptotic tail.
    assert got[5] == pytest.approx(norm.logsf(1e3), rel=1e-6)


def test_endpoint_log_pdf_matches_direct_computation():
    rng = np.random.default_rng(1)
    lower, upper, sigma, eps = -0.4, 1.1, 0.05, 0.01
    x = rng.uniform(-0.8, 1.5, 400)
    direct = (norm.cdf((upper - x) / sigma) - norm.cdf((lower - x) / sigma)) / (upper - lower)
    want = np.log((1 - eps) * direct + eps / (BOUNDS[1] - BOUNDS[0]))
    got = endpoint_log_pdf(x, lower, upper, sigma, eps, BOUNDS)
    np.testing.assert_allclose(got, want, rtol=1e-12)
    # Without the outlier floor: moderate x only (within 4 sigma of [L, U]), where the plain
    # CDF difference does not cancel.
    m = (x > lower - 4 * sigma) & (x < upper + 4 * sigma)
    np.testing.assert_allclose(
        endpoint_log_pdf(x[m], lower, upper, sigma), np.log(direct[m]), rtol=1e-11
    )
    assert endpoint_log_likelihood(x, lower, upper, sigma, eps, BOUNDS) == pytest.approx(
        want.sum(), rel=1e-12
    )


def test_endpoint_log_pdf_integrates_to_one():
    x = np.linspace(-1.5, 2.0, 20001)
    p = np.exp(endpoint_log_pdf(x, -0.2, 0.9, 0.07))
    assert trapezoid(p, x) == pytest.approx(1.0, abs=1e-9)


def test_extreme_samples_give_finite_likelihood():
    x = np.array([-1e3, -50.0, -3.0, 0.5, 4.0, 60.0, 1e3])
    for eps in (0.0, 1e-3):
        lp = endpoint_log_pdf(x, 0.0, 1.0, 0.01, eps, BOUNDS)
        assert np.all(np.isfinite(lp))
        assert np.all(~np.isnan(endpoint_log_likelihood(x, [0.0, 0.4], [1.0, 0.6], 0.01, eps)))
    # With outliers on, a far point costs the constant outlier density and no more.
    lp = endpoint_log_pdf(x, 0.0, 1.0, 0.01, 1e-3, BOUNDS)
    assert lp[0] == pytest.approx(np.log(1e-3 / (2 * np.pi)))


@pytest.mark.parametrize("eps", [0.0, 1e-3, 0.05])
def test_vectorised_posterior_equals_direct_likelihood(eps):
    """The sorted, deep-interior shortcut and one-CDF path are exact to rounding."""
    rng = np.random.default_rng(2)
    x, out = noisy_uniform(rng, 3000, -0.5, 1.2, 0.03, n_out=10)
    xs = np.sort(np.concatenate([x, out]))
    post = _LogPosterior(xs, eps, BOUNDS, (1e-4, 0.5), None, 1.0)
    # Wide walkers near the truth, narrow ones (U - L < 17 sigma), and a wide spread.
    theta = np.column_stack(
        [
            np.r_[rng.normal(-0.5, 0.01, 12), 0.3, 0.2, -1.0, -0.52],
            np.r_[rng.normal(1.2, 0.01, 12), 0.4, 0.25, 2.0, 1.25],
            np.log(np.r_[rng.uniform(0.02, 0.04, 12), 0.05, 0.2, 0.3, 1e-4]),
        ]
    )
    got = post(theta)
    want = endpoint_log_likelihood(xs, theta[:, 0], theta[:, 1], np.exp(theta[:, 2]), eps, BOUNDS)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-8)
    # Outside the prior: -inf, and the likelihood is not evaluated there.
    bad = np.array([[0.5, 0.4, -3.0], [-4.0, 0.0, -3.0], [0.0, 1.0, 0.0]])
    assert np.all(post(bad) == -np.inf)


# ---- recovery of known endpoints ----------------------------------------------------


TRUTH = (-0.4, 1.1, 0.02)  # radians: about -23 to 63 deg, noise 1.1 deg


@pytest.fixture(scope="module")
def coverage_fits():
    """Five seeds of 3000 noisy-uniform samples with 10 marker-swap outliers."""
    lower, upper, sigma = TRUTH
    fits = []
    for seed in range(5):
        rng = np.random.default_rng(100 + seed)
        x, out = noisy_uniform(rng, 3000, lower, upper, sigma, n_out=10)
        est = EndpointEstimator(physical_bounds=BOUNDS, random_state=seed)
        est.fit(np.concatenate([x, out]))
        fits.append((est, x))
    return fits


def test_intervals_cover_the_truth(coverage_fits):
    lower, upper, sigma = TRUTH
    hits = np.zeros(3, dtype=int)
    for est, _ in coverage_fits:
        assert est.converged_
        assert est.lower_interval_[0] < est.lower_ < est.lower_interval_[1]
        hits[0] += est.lower_interval_[0] <= lower <= est.lower_interval_[1]
        hits[1] += est.upper_interval_[0] <= upper <= est.upper_interval_[1]
        hits[2] += est.sigma_interval_[0] <= sigma <= est.sigma_interval_[1]
        # And the intervals are informative: about a degree for the endpoints.
        assert np.ptp(est.lower_interval_) < np.radians(1.5)
        assert np.ptp(est.upper_interval_) < np.radians(1.5)
    assert np.all(hits >= 4), hits


def test_raw_min_max_overshoot(coverage_fits):
    """The inliers' raw extremes lie beyond the true endpoints by more than the posterior error."""
    lower, upper, _ = TRUTH
    for est, x in coverage_fits:
        err_hi = est.upper_interval_[1] - est.upper_
        err_lo = est.lower_ - est.lower_interval_[0]
        assert x.max() - upper > err_hi
        assert lower - x.min() > err_lo
        # The posterior median is much closer to the truth than the raw extreme.
        assert abs(est.upper_ - upper) < 0.5 * (x.max() - upper)
        assert abs(est.lower_ - lower) < 0.5 * (lower - x.min())


def test_outliers_do_not_drag_the_endpoints():
    lower, upper, sigma = TRUTH
    rng = np.random.default_rng(7)
    x, _ = noisy_uniform(rng, 3000, lower, upper, sigma)
    # 60 marker swaps (2%), all beyond the range on both sides.
    out = np.r_[rng.uniform(-3.0, -1.0, 30), rng.uniform(1.5, 3.0, 30)]
    clean = EndpointEstimator(physical_bounds=BOUNDS, random_state=1).fit(x)
    dirty = EndpointEstimator(physical_bounds=BOUNDS, random_state=1).fit(np.r_[x, out])
    for a, b in ((clean, dirty),):
        assert abs(a.lower_ - b.lower_) < np.ptp(a.lower_interval_)
        assert abs(a.upper_ - b.upper_) < np.ptp(a.upper_interval_)
    assert dirty.lower_interval_[0] <= lower <= dirty.lower_interval_[1]
    assert dirty.upper_interval_[0] <= upper <= dirty.upper_interval_[1]
    assert dirty.outlier_share_ == pytest.approx(60 / 3060, abs=0.003)
    assert dirty.raw_min_ < -1.0 and dirty.raw_max_ > 1.5
    # Without an outlier component the same data drag the endpoints far out.
    naive = EndpointEstimator(
        physical_bounds=BOUNDS, outlier_fraction=0.0, n_steps=300, random_state=1
    )
    with _no_check():
        naive.fit(np.r_[x, out])
    assert naive.upper_ > upper + 0.2


# ---- sampler behaviour ------------------------------------------------------------


def test_short_chain_warns():
    rng = np.random.default_rng(3)
    x, _ = noisy_uniform(rng, 500, 0.0, 1.0, 0.02)
    est = EndpointEstimator(method="emcee", n_steps=40, n_burn=0, random_state=0)
    with pytest.warns(ConvergenceWarning, match="autocorrelation"):
        est.fit(x)
    assert not est.converged_
    assert issubclass(ConvergenceWarning, RomkitWarning)
    # extended to max_steps (3 x n_steps by default), still too short: reported
    assert est.n_steps_ == 120 and est.chain_.shape == (120 * 32, 3)


def test_seeded_runs_are_reproducible():
    rng = np.random.default_rng(4)
    x, _ = noisy_uniform(rng, 300, 0.0, 1.0, 0.02)
    for method in ("importance", "emcee"):
        kw = dict(method=method, n_steps=100, n_burn=20, max_steps=100, random_state=123)
        with _no_check():
            a = EndpointEstimator(**kw).fit(x)
            b = EndpointEstimator(**kw).fit(x)
            c = EndpointEstimator(**{**kw, "random_state": 124}).fit(x)
        assert a.method_ == method
        np.testing.assert_array_equal(a.chain_, b.chain_)
        assert not np.array_equal(a.chain_, c.chain_)


def test_walkers_stay_in_the_prior_and_chain_is_positive():
    rng = np.random.default_rng(5)
    x, _ = noisy_uniform(rng, 400, -1.4, 1.4, 0.05)
    est = EndpointEstimator(physical_bounds=(-1.5, 1.5), random_state=0).fit(x)
    L, U, S = est.chain_.T
    assert np.all((L >= -1.5) & (L < U) & (U <= 1.5) & (S > 0))
    assert est.log_prob_.shape == (est.chain_.shape[0],)
    assert np.all(np.isfinite(est.log_prob_))


def test_clinical_prior_pulls_towards_reference_with_little_data():
    rng = np.random.default_rng(6)
    x, _ = noisy_uniform(rng, 15, 0.0, 1.0, 0.02)
    # Few samples: a broad, skewed posterior needs a longer chain.
    flat = EndpointEstimator(n_steps=4000, random_state=0).fit(x)
    clin = EndpointEstimator(
        n_steps=4000, prior="clinical", prior_limits=(-0.5, 1.5), prior_scale=0.05, random_state=0
    ).fit(x)
    assert clin.lower_ < flat.lower_ and clin.upper_ > flat.upper_
    with pytest.raises(ValueError, match="prior_limits"):
        EndpointEstimator(prior="clinical").fit(x)


@pytest.mark.parametrize(
    "kw",
    [
        {"n_walkers": 4},
        {"method": "nuts"},
        {"n_draws": 10},
        {"outlier_fraction": 1.0},
        {"prior": "jeffreys"},
        {"physical_bounds": (1.0, 0.0)},
        {"sigma_bounds": (0.0, 0.1)},
    ],
)
def test_bad_parameters_raise(kw):
    with pytest.raises(ValueError):
        EndpointEstimator(**kw).fit(np.linspace(0, 1, 50))


def test_too_few_samples_raise():
    with pytest.raises(ValueError, match="at least 2"):
        EndpointEstimator().fit([0.1, np.nan])


def test_subsampling_option():
    rng = np.random.default_rng(8)
    x, _ = noisy_uniform(rng, 20000, -0.4, 1.1, 0.02)
    est = EndpointEstimator(max_samples=2000, physical_bounds=BOUNDS, random_state=0).fit(x)
    assert est.n_samples_ == 2000
    # A 95% interval misses the truth for 1 in 20 random streams, and the stream changes
    # with the numpy/emcee version: allow 1.7 half-widths (about 3.3 sigma, 1 in 1000).
    for (lo, hi), truth in ((est.lower_interval_, -0.4), (est.upper_interval_, 1.1)):
        assert abs(truth - (lo + hi) / 2) <= 1.7 * (hi - lo) / 2


# ---- all angles ---------------------------------------------------------------------


def test_estimate_limits_seven_angles_and_state_roundtrip(tmp_path):
    rng = np.random.default_rng(9)
    lo = np.radians([-40, 5, -60, 0, -80, -60, -20])
    hi = np.radians([150, 120, 70, 140, 80, 70, 30])
    n = 3000
    V = rng.uniform(lo, hi, (n, 7)) + np.radians(1.0) * rng.standard_normal((n, 7))
    learnt = estimate_limits(V, random_state=0)  # timings: benchmarks/bench_fit.py
    assert isinstance(learnt, LearntLimits)
    assert learnt.names == ARM_DOF_NAMES
    assert np.all(learnt.converged)
    assert np.all(learnt.n_samples == n)
    inside = (learnt.lower_interval[:, 0] <= lo) & (lo <= learnt.lower_interval[:, 1])
    inside &= (learnt.upper_interval[:, 0] <= hi) & (hi <= learnt.upper_interval[:, 1])
    assert inside.sum() >= 6
    np.testing.assert_allclose(learnt.lower, lo, atol=np.radians(1.0))
    np.testing.assert_allclose(learnt.upper, hi, atol=np.radians(1.0))

    jl = learnt.as_joint_limits()
    assert isinstance(jl, JointLimits)
    np.testing.assert_array_equal(jl.lower, learnt.lower)
    assert jl.names == ARM_DOF_NAMES and "learnt" in jl.source
    outer, inner = learnt.as_joint_limits("outer"), learnt.as_joint_limits("inner")
    assert np.all(outer.lower <= jl.lower) and np.all(jl.lower <= inner.lower)
    assert np.all(outer.upper >= jl.upper) and np.all(jl.upper >= inner.upper)

    arrays, meta = learnt.to_state()
    path = tmp_path / "limits.npz"
    np.savez(path, header=np.array(json.dumps(meta)), **arrays)
    with np.load(path, allow_pickle=False) as f:
        back = LearntLimits.from_state(
            {k: f[k] for k in f.files if k != "header"}, json.loads(str(f["header"]))
        )
    assert back.names == learnt.names and back.source == learnt.source
    for k in arrays:
        np.testing.assert_array_equal(getattr(back, k), getattr(learnt, k))
    with pytest.raises(ValueError, match="missing"):
        LearntLimits.from_state({"lower": arrays["lower"]}, meta)


def test_estimate_limits_clinical_prior_and_bounds():
    rng = np.random.default_rng(10)
    V = rng.uniform(-0.3, 0.3, (200, 2))
    names = ("shoulder_internal_rotation", "wrist_radial_deviation")
    learnt = estimate_limits(V, names, prior="clinical", random_state=0)
    assert learnt.names == names
    assert np.all(learnt.converged)
    # 200 samples outweigh the weak prior: the endpoints stay at the data's.
    np.testing.assert_allclose(learnt.lower, -0.3, atol=0.02)
    np.testing.assert_allclose(learnt.upper, 0.3, atol=0.02)
    for j, n in enumerate(names):
        assert DEFAULT_PHYSICAL_BOUNDS[n][0] <= learnt.lower_interval[j, 0]
    with pytest.raises(ValueError, match="No clinical reference"):
        estimate_limits(V, ("a", "b"), prior="clinical")
    with pytest.raises(ValueError, match="shape"):
        estimate_limits(V, ARM_DOF_NAMES)


def test_estimate_limits_warns_once_for_short_chains():
    rng = np.random.default_rng(11)
    V = rng.uniform(0, 1, (300, 2))
    with pytest.warns(ConvergenceWarning, match=r"\['a', 'b'\]"):
        learnt = estimate_limits(
            V, ("a", "b"), method="emcee", n_steps=30, n_burn=0, random_state=0
        )
    assert not np.any(learnt.converged)


# ---- end-range dwell ----------------------------------------------------------------


def test_dwell_log_pdf_matches_direct_and_reduces_to_plain():
    rng = np.random.default_rng(12)
    lower, upper, sigma, eps, wl, wu = -0.4, 1.1, 0.05, 0.01, 0.1, 0.2
    x = rng.uniform(-0.8, 1.5, 400)
    uni = (norm.cdf((upper - x) / sigma) - norm.cdf((lower - x) / sigma)) / (upper - lower)
    direct = (1 - wl - wu) * uni + wl * norm.pdf(x, lower, sigma) + wu * norm.pdf(x, upper, sigma)
    want = np.log((1 - eps) * direct + eps / (BOUNDS[1] - BOUNDS[0]))
    got = endpoint_log_pdf(x, lower, upper, sigma, eps, BOUNDS, wl, wu)
    np.testing.assert_allclose(got, want, rtol=1e-12)
    # Zero weights: exactly the plain model.
    np.testing.assert_array_equal(
        endpoint_log_pdf(x, lower, upper, sigma, eps, BOUNDS, 0.0, 0.0),
        endpoint_log_pdf(x, lower, upper, sigma, eps, BOUNDS),
    )
    grid = np.linspace(-1.5, 2.0, 20001)
    p = np.exp(endpoint_log_pdf(grid, -0.2, 0.9, 0.07, 0.0, BOUNDS, 0.15, 0.3))
    assert trapezoid(p, grid) == pytest.approx(1.0, abs=1e-9)
    # Far samples stay finite without the outlier floor (log space throughout).
    far = np.array([-1e3, -50.0, 60.0, 1e3])
    assert np.all(np.isfinite(endpoint_log_pdf(far, 0.0, 1.0, 0.01, 0.0, BOUNDS, 0.1, 0.0)))


@pytest.mark.parametrize("eps", [0.0, 1e-3, 0.05])
def test_vectorised_dwell_posterior_equals_direct_likelihood(eps):
    """The deeper cut, the one-CDF path and the nearer-Gaussian-only path are exact."""
    rng = np.random.default_rng(13)
    x, out = noisy_uniform(rng, 3000, -0.5, 1.2, 0.03, n_out=10)
    xs = np.sort(np.concatenate([x, out, rng.normal(-0.5, 0.03, 300)]))
    post = _LogPosterior(xs, eps, BOUNDS, (1e-4, 0.5), None, 1.0, dwell=True)
    m = 20
    theta = np.column_stack(
        [
            np.r_[rng.normal(-0.5, 0.01, 12), 0.3, 0.2, -1.0, -0.52, -0.5, -0.5, -0.5, -0.5],
            np.r_[rng.normal(1.2, 0.01, 12), 0.4, 0.25, 2.0, 1.25, 1.2, 1.2, 1.2, 1.2],
            np.log(np.r_[rng.uniform(0.02, 0.04, 12), 0.05, 0.2, 0.3, 1e-4, 0.03, 0.03, 1e-4, 0.1]),
            np.r_[rng.uniform(0, 0.2, 12), 0.1, 0.0, 0.3, 0.2, 0.0, 0.98, 0.5, 0.3],
            np.r_[rng.uniform(0, 0.2, 12), 0.0, 0.5, 0.3, 0.2, 0.0, 0.01, 0.49, 0.0],
        ]
    )
    assert theta.shape == (m, 5)
    got = post(theta)
    want = endpoint_log_likelihood(
        xs, theta[:, 0], theta[:, 1], np.exp(theta[:, 2]), eps, BOUNDS, theta[:, 3], theta[:, 4]
    )
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-8)
    bad = np.array([[-0.5, 1.2, -3.0, -0.01, 0.1], [-0.5, 1.2, -3.0, 0.6, 0.4]])
    assert np.all(post(bad) == -np.inf)


DWELL_TRUTH = (-0.4, 1.1, 0.02, 0.1, 0.2)  # L, U, sigma (rad), wL, wU


def dwelling(rng, n, lower, upper, sigma, wl, wu, n_out=10, bounds=BOUNDS):
    """Uniform plus point masses at the limits, Gaussian noise, uniform outliers."""
    k = rng.choice(3, size=n, p=[1 - wl - wu, wl, wu])
    clean = np.where(k == 1, lower, np.where(k == 2, upper, rng.uniform(lower, upper, n)))
    return np.r_[clean + sigma * rng.standard_normal(n), rng.uniform(*bounds, n_out)]


@pytest.fixture(scope="module")
def dwell_fits():
    lower, upper, sigma, wl, wu = DWELL_TRUTH
    fits = []
    for seed in range(5):
        x = dwelling(np.random.default_rng(200 + seed), 3000, lower, upper, sigma, wl, wu)
        kw = dict(physical_bounds=BOUNDS, random_state=seed)
        fits.append(
            (
                EndpointEstimator(dwell=True, **kw).fit(x),
                EndpointEstimator(dwell=False, **kw).fit(x),
            )
        )
    return fits


def _covers(interval, value):
    return bool(interval[0] <= value <= interval[1])


def test_dwell_model_covers_the_truth_where_the_plain_model_misses(dwell_fits):
    lower, upper, sigma, wl, wu = DWELL_TRUTH
    hits = np.zeros(5, dtype=int)
    for dw, plain in dwell_fits:
        assert dw.converged_ and dw.chain_.shape[1] == 5
        hits += [
            _covers(dw.lower_interval_, lower),
            _covers(dw.upper_interval_, upper),
            _covers(dw.sigma_interval_, sigma),
            _covers(dw.dwell_lower_interval_, wl),
            _covers(dw.dwell_upper_interval_, wu),
        ]
        assert dw.dwell_lower_ == pytest.approx(wl, abs=0.03)
        assert dw.dwell_upper_ == pytest.approx(wu, abs=0.03)
        # The plain model is biased outward with too small a sigma: it misses the truth.
        assert not _covers(plain.lower_interval_, lower) and plain.lower_ < lower
        assert not _covers(plain.upper_interval_, upper) and plain.upper_ > upper
        assert plain.sigma_interval_[1] < sigma
        assert plain.dwell_lower_ == plain.dwell_upper_ == 0.0 and plain.chain_.shape[1] == 3
    assert np.all(hits >= 4), hits


def test_learnt_limits_dwell_fields_and_old_states():
    rng = np.random.default_rng(14)
    lower, upper, sigma, wl, wu = DWELL_TRUTH
    V = np.column_stack([dwelling(rng, 1500, lower, upper, sigma, wl, wu) for _ in range(2)])
    with _no_check():
        learnt = estimate_limits(V, ("a", "b"), dwell=True, n_steps=300, random_state=0)
    assert learnt.autocorr_time.shape == (2, 5)
    np.testing.assert_allclose(learnt.dwell_lower, wl, atol=0.05)
    np.testing.assert_allclose(learnt.dwell_upper, wu, atol=0.05)
    arrays, meta = learnt.to_state()
    assert {"dwell_lower", "dwell_upper"} <= set(arrays)
    back = LearntLimits.from_state(arrays, meta)
    np.testing.assert_array_equal(back.dwell_upper, learnt.dwell_upper)
    # A state written before the dwell model: zero weights (what its fit assumed).
    old = {k: a for k, a in arrays.items() if not k.startswith("dwell")}
    old["autocorr_time"] = arrays["autocorr_time"][:, :3]
    back = LearntLimits.from_state(old, meta)
    np.testing.assert_array_equal(back.dwell_lower, 0.0)
    np.testing.assert_array_equal(back.lower, learnt.lower)


@pytest.fixture(scope="module")
def sample_takes_fit():
    """Plain-model fit of the pooled angles of the synthetic sample takes, and their truth.

    The takes explore in the ``"reflect"`` style (`romkit.synth.explore`): each angle's
    time is spread uniformly up to its limits, the model's assumption.
    """
    from romkit.arm.rig import arm_rig_from_skeleton
    from romkit.arm.take import arm_angles_from_motion
    from romkit.io import read_bvh
    from romkit.synth import read_truth

    root = Path(__file__).resolve().parents[1] / "mocap_samples"
    parts = []
    for tag in "abc":
        path = root / f"synth_arm_{tag}.bvh"
        rom, truth = read_truth(path)
        m = read_bvh(path)
        for side in truth["sides"]:
            rig = arm_rig_from_skeleton(m.skeleton, side)
            parts.append(arm_angles_from_motion(m, side, rig=rig))
    return estimate_limits(np.concatenate(parts), random_state=0, max_samples=5000), rom


@pytest.mark.parametrize(
    "j",
    [
        0,
        pytest.param(
            1,
            marks=pytest.mark.xfail(
                strict=True,
                reason=(
                    "v1's upper limit is the swing boundary h(v0), 180 deg only for v0 in "
                    "[-30, 0]: the v1 marginal thins out towards 180 deg (~15% of the mean "
                    "density in the last 5 deg), not a uniform up to the limit; the fit "
                    "puts U near 161 deg with sigma at its 5.7 deg bound"
                ),
            ),
        ),
        3,
        4,
        5,
        6,
    ],
)  # v2's range depends on the swing
def test_synthetic_takes_limits_are_recovered(sample_takes_fit, j):
    learnt, rom = sample_takes_fit
    tol = np.radians(0.5)
    for iv, true in (
        (learnt.lower_interval[j], rom.lower[j]),
        (learnt.upper_interval[j], rom.upper[j]),
    ):
        assert iv[0] - tol <= true <= iv[1] + tol, (
            ARM_DOF_NAMES[j],
            np.degrees(iv),
            np.degrees(true),
        )
    assert abs(learnt.sigma[j] - rom.sigma) < 0.3 * rom.sigma, np.degrees(learnt.sigma[j])
