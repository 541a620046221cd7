"""SphereKDE and CircularKDE: normalisation, closed forms, bandwidth selection."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import iv
from scipy.stats import vonmises, vonmises_fisher
from sklearn.exceptions import NotFittedError

from romkit.rom.circular import CircularKDE
from romkit.rom.kernels import log_vmf_norm, rot_kappa_circle, rot_kappa_sphere
from romkit.rom.sphere import SphereKDE


def sphere_quadrature(n_z=96, n_phi=192):
    """Gauss-Legendre in z = cos(theta) times the trapezoid rule in phi (exact-ish)."""
    z, wz = np.polynomial.legendre.leggauss(n_z)
    phi = np.arange(n_phi) * 2 * np.pi / n_phi
    zz, pp = np.meshgrid(z, phi, indexing="ij")
    r = np.sqrt(1 - zz**2)
    x = np.stack([r * np.cos(pp), r * np.sin(pp), zz], axis=-1).reshape(-1, 3)
    w = (wz[:, None] * np.full(n_phi, 2 * np.pi / n_phi)).reshape(-1)
    return x, w


def test_vmf_normaliser_is_stable_and_exact():
    k = np.array([1e-12, 1e-3, 0.5, 5.0, 50.0, 1e3, 1e6])
    exact = np.log(k / (4 * np.pi * np.sinh(np.minimum(k, 700)))) + np.minimum(k, 700)
    np.testing.assert_allclose(log_vmf_norm(k[:5]), exact[:5], rtol=1e-12)
    np.testing.assert_allclose(log_vmf_norm(k[5:]), np.log(k[5:] / (2 * np.pi)), rtol=1e-12)
    assert log_vmf_norm(0.0) == pytest.approx(-np.log(4 * np.pi))


def test_single_sample_matches_scipy_vmf():
    mu = np.array([0.2, -0.5, 0.84])
    mu /= np.linalg.norm(mu)
    x = vonmises_fisher(mu, 3.0).rvs(50, random_state=0)
    for kappa in (0.7, 30.0, 4000.0):
        kde = SphereKDE(bandwidth=kappa).fit(mu[None])
        np.testing.assert_allclose(
            kde.score_samples(x), vonmises_fisher(mu, kappa).logpdf(x), rtol=1e-9, atol=1e-9
        )


def test_sphere_kde_integrates_to_one_weighted():
    rng = np.random.default_rng(1)
    x = vonmises_fisher([0, 0.6, 0.8], 5.0).rvs(40, random_state=rng)
    w = rng.uniform(0.1, 2.0, 40)
    kde = SphereKDE(bandwidth=25.0).fit(x, sample_weight=w)
    q, qw = sphere_quadrature()
    assert np.sum(np.exp(kde.score_samples(q)) * qw) == pytest.approx(1.0, abs=1e-6)


def test_weights_equal_duplication():
    rng = np.random.default_rng(2)
    x = vonmises_fisher([1.0, 0, 0], 4.0).rvs(20, random_state=rng)
    reps = rng.integers(1, 4, 20)
    a = SphereKDE(bandwidth=12.0).fit(x, sample_weight=reps)
    b = SphereKDE(bandwidth=12.0).fit(np.repeat(x, reps, axis=0))
    y = vonmises_fisher([0, 1.0, 0], 1.0).rvs(30, random_state=rng)
    np.testing.assert_allclose(a.score_samples(y), b.score_samples(y), rtol=1e-12)
    t = rng.vonmises(0.5, 2.0, 20)
    c = CircularKDE(bandwidth=8.0).fit(t, sample_weight=reps)
    d = CircularKDE(bandwidth=8.0).fit(np.repeat(t, reps))
    np.testing.assert_allclose(c.score_samples(t), d.score_samples(t), rtol=1e-12)


def test_rules_of_thumb_match_the_formulas_with_unscaled_bessels():
    for k, n in ((2.0, 100), (15.0, 2000)):
        h6 = (
            8
            * np.sinh(k) ** 2
            / (k * n * ((1 + 4 * k**2) * np.sinh(2 * k) - 2 * k * np.cosh(2 * k)))
        )
        assert rot_kappa_sphere(k, n) == pytest.approx(h6 ** (-1 / 3), rel=1e-9)
        h5 = (
            4 * np.sqrt(np.pi) * iv(0, k) ** 2 / (k * n * (2 * iv(1, 2 * k) + 3 * k * iv(2, 2 * k)))
        )
        assert rot_kappa_circle(k, n) == pytest.approx(h5 ** (-2 / 5), rel=1e-9)
    assert np.isfinite(rot_kappa_sphere(5000.0, 1e6)) and np.isfinite(rot_kappa_circle(5000.0, 1e6))


def test_sphere_bandwidth_selection_and_recovery_of_a_vmf():
    kappa0 = 40.0
    mu = np.array([0.0, 0.0, 1.0])
    truth = vonmises_fisher(mu, kappa0)
    x = truth.rvs(600, random_state=3)
    fresh = truth.rvs(4000, random_state=4)
    kde = SphereKDE(bandwidth="cv", cv="loo").fit(x)
    grid, scores = kde.cv_bandwidths_, kde.cv_scores_
    best = int(np.argmax(scores))
    assert 0 < best < len(grid) - 1  # an interior optimum
    # oracle: the grid value with the best likelihood of fresh samples (independent check)
    oracle = [SphereKDE(bandwidth=k).fit(x).score_samples(fresh).mean() for k in grid]
    assert abs(np.log(kde.bandwidth_ / grid[int(np.argmax(oracle))])) <= np.log(3.1)
    # the kernel is narrower than the distribution and the KDE is close to the truth
    assert kappa0 < kde.bandwidth_ < 100 * kappa0
    kde_ll = kde.score_samples(fresh).mean()
    assert kde_ll == pytest.approx(truth.logpdf(fresh).mean(), abs=0.1)
    # implied concentration: 1/kappa_fit ~ 1/kappa0 + 1/kappa_kernel, order of magnitude
    s = kde.sample(20000, random_state=5)
    r = np.linalg.norm(s.mean(axis=0))
    kappa_fit = (r * (3 - r * r)) / (1 - r * r)
    assert 0.5 * kappa0 < kappa_fit < 1.5 * kappa0


def test_sphere_sample_single_centre_mean_resultant():
    mu = np.array([0.6, 0.0, 0.8])
    kde = SphereKDE(bandwidth=10.0).fit(mu[None])
    s = kde.sample(40000, random_state=6)
    np.testing.assert_allclose(np.linalg.norm(s, axis=1), 1.0, atol=1e-12)
    a3 = 1 / np.tanh(10.0) - 1 / 10.0  # E[mu . x] for a vMF on S^2
    c = 0.9  # P(mu . x > c) = (1 - exp(-k (1 - c))) / (1 - exp(-2 k)) for a vMF
    assert np.mean(s @ mu > c) == pytest.approx(-np.expm1(-1.0) / -np.expm1(-20.0), abs=0.01)
    assert np.mean(s @ mu) == pytest.approx(a3, abs=0.005)


def test_circular_kde_normalised_and_matches_scipy():
    rng = np.random.default_rng(7)
    t = rng.vonmises(1.0, 3.0, 30)
    w = rng.uniform(0.2, 1.0, 30)
    kde = CircularKDE(bandwidth=20.0).fit(t, sample_weight=w)
    g = np.linspace(-np.pi, np.pi, 4096, endpoint=False)
    assert np.sum(np.exp(kde.score_samples(g))) * (2 * np.pi / 4096) == pytest.approx(1, abs=1e-9)
    one = CircularKDE(bandwidth=7.5).fit([0.3])
    np.testing.assert_allclose(one.score_samples(g), vonmises(7.5, loc=0.3).logpdf(g), rtol=1e-9)
    s = CircularKDE(bandwidth=7.5).fit([0.3]).sample(20000, random_state=8)
    assert np.all((s >= -np.pi) & (s < np.pi))
    assert np.angle(np.mean(np.exp(1j * s))) == pytest.approx(0.3, abs=0.02)


def test_circular_bandwidth_selection_sensible():
    rng = np.random.default_rng(9)
    t = np.concatenate([rng.vonmises(-1.0, 8.0, 300), rng.vonmises(1.5, 20.0, 300)])
    rng.shuffle(t)
    fresh = np.concatenate([rng.vonmises(-1.0, 8.0, 3000), rng.vonmises(1.5, 20.0, 3000)])
    kde = CircularKDE(bandwidth="cv", cv="loo").fit(t)
    oracle = [CircularKDE(bandwidth=v).fit(t).score_samples(fresh).mean()
              for v in kde.cv_bandwidths_]  # fmt: skip
    assert abs(np.log(kde.bandwidth_ / kde.cv_bandwidths_[int(np.argmax(oracle))])) <= np.log(3.1)
    assert kde.bandwidth_ > kde.bandwidth_rot_  # bimodal: the rule of thumb oversmooths


def test_errors_and_unfitted():
    with pytest.raises(ValueError, match=r"Expected `X` to have shape \(n, 3\), got \(4,\)"):
        SphereKDE().fit(np.ones(4))
    with pytest.raises(ValueError, match="sample_weight"):
        SphereKDE().fit(np.eye(3), sample_weight=[1, 2])
    with pytest.raises(NotFittedError, match="not fitted"):
        CircularKDE().score_samples([0.0])
