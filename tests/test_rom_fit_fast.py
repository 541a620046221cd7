"""The fast fit: binned endpoint likelihood, mask-free held-out scores, executors."""

from __future__ import annotations

import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from conftest import SAMPLES

from romkit.rom.fitting import fit_takes
from romkit.rom.kernels import (
    fold_labels,
    heldout_loglik,
    heldout_mask,
    heldout_scores,
    log_vm_norm,
    log_vmf_norm,
)
from romkit.rom.kernels_cv import subsample_index
from romkit.rom.limits import (
    BIN_FRACTION,
    ConvergenceWarning,
    bin_samples,
    endpoint_log_likelihood,
)
from romkit.rom.limits_posterior import _LogPosterior

BOUNDS = (-np.pi, np.pi)


@pytest.mark.parametrize(("sigma", "n"), [(0.02, 20000), (0.002, 20000), (0.05, 5000)])
@pytest.mark.parametrize("eps", [0.0, 1e-3])
def test_binned_likelihood_equals_the_raw_samples_likelihood(sigma, n, eps):
    """Bins of `BIN_FRACTION` sigma: the log-likelihood within 3e-5 per sample and 0.25 nat."""
    rng = np.random.default_rng(0)
    x = rng.uniform(-0.5, 1.2, n) + sigma * rng.standard_normal(n)
    x = np.sort(np.concatenate([x, rng.uniform(-3.0, 3.0, 20)]))  # and some outliers
    values, counts = bin_samples(x, BIN_FRACTION * sigma)
    assert counts.sum() == x.size and np.all(np.diff(values) > 0)
    np.testing.assert_allclose(counts @ values, x.sum(), rtol=1e-12)  # bin means
    post = _LogPosterior(values, eps, BOUNDS, (1e-4, 0.5), None, 1.0, False, counts)
    # walkers around the truth, with sigmas the sampler visits (0.7 to 1.5 of the bins')
    theta = np.column_stack(
        [
            rng.normal(-0.5, 2 * sigma, 64),
            rng.normal(1.2, 2 * sigma, 64),
            np.log(sigma * rng.uniform(0.7, 1.5, 64)),
        ]
    )
    got = post.log_likelihood(theta)
    want = endpoint_log_likelihood(x, theta[:, 0], theta[:, 1], np.exp(theta[:, 2]), eps, BOUNDS)
    assert np.max(np.abs(got - want)) <= min(0.25, 3e-5 * x.size)
    # raw samples (counts 1) are exact to rounding
    raw = _LogPosterior(x, eps, BOUNDS, (1e-4, 0.5), None, 1.0)
    np.testing.assert_allclose(raw.log_likelihood(theta), want, rtol=1e-12, atol=1e-8)


def test_bin_samples_of_identical_values_and_bad_width():
    v, c = bin_samples(np.zeros(7), 1e-3)
    assert v.tolist() == [0.0] and c.tolist() == [7.0]
    with pytest.raises(ValueError, match="width"):
        bin_samples(np.arange(3.0), 0.0)


@pytest.mark.parametrize("cv", [5, 3, "loo"])
@pytest.mark.parametrize("with_base", [False, True])
def test_heldout_scores_equal_the_masked_reference(cv, with_base):
    rng = np.random.default_rng(1)
    m = 300
    x = rng.standard_normal((m, 3)) * [0.3, 0.3, 1.0] + [0, 0, 2.0]
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    t = rng.vonmises(0.5, 3.0, m)
    w = rng.uniform(0.5, 2.0, m)
    labels = fold_labels(m, cv)
    mask = heldout_mask(labels)
    g_s = np.minimum(x @ x.T - 1.0, 0.0)
    g_t = np.cos(t[:, None] - t[None, :]) - 1.0
    grid = np.logspace(0.0, 3.5, 9)
    if with_base:
        kappa = 150.0
        got = heldout_scores(g_t, w, labels, grid, log_vm_norm, kappa * g_s, log_vmf_norm(kappa))
        want = [
            heldout_loglik(kappa * g_s + log_vmf_norm(kappa) + v * g_t + log_vm_norm(v), w, mask)
            for v in grid
        ]
    else:
        got = heldout_scores(g_s, w, labels, grid, log_vmf_norm)
        want = [heldout_loglik(k * g_s + log_vmf_norm(k), w, mask) for k in grid]
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5)
    assert int(np.argmax(got)) == int(np.argmax(want))


@pytest.mark.parametrize("cv", [5, "loo"])
@pytest.mark.parametrize("with_base", [False, True])
def test_heldout_scores_on_some_rows_equal_the_masked_reference_over_them(cv, with_base):
    """Scoring only `rows` is the weighted mean of the masked reference over those rows."""
    from scipy.special import logsumexp

    rng = np.random.default_rng(4)
    m = 240
    x = rng.standard_normal((m, 3)) * [0.3, 0.3, 1.0] + [0, 0, 2.0]
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    t = rng.vonmises(0.5, 3.0, m)
    w = rng.uniform(0.5, 2.0, m)
    labels = fold_labels(m, cv)
    rows = subsample_index(m, 70)
    mask = heldout_mask(labels)[rows]
    g_s = np.minimum(x @ x.T - 1.0, 0.0)
    g_t = np.cos(t[:, None] - t[None, :]) - 1.0
    grid = np.logspace(0.0, 3.5, 9)
    kappa = 150.0
    if with_base:
        got = heldout_scores(g_t[rows], w, labels, grid, log_vm_norm, kappa * g_s[rows],
                             log_vmf_norm(kappa), rows)  # fmt: skip
    else:
        got = heldout_scores(g_s[rows], w, labels, grid, log_vmf_norm, rows=rows)
    want = []
    for c in grid:
        if with_base:
            lk = kappa * g_s[rows] + log_vmf_norm(kappa) + c * g_t[rows] + log_vm_norm(c)
        else:
            lk = c * g_s[rows] + log_vmf_norm(c)
        ll = logsumexp(lk, b=w * mask, axis=1) - np.log(mask @ w)
        want.append(np.sum(w[rows] * ll) / np.sum(w[rows]))
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5)


def test_density_bandwidths_from_some_heldout_rows_match_all_rows():
    """`CV_HELDOUT_ROWS` of 2000 kept samples: the choice of all rows, or one grid step
    away at a loss under 0.01 nats per sample of the all-rows score."""
    from scipy.spatial.transform import Rotation

    from romkit.rom.density_bandwidth import CV_HELDOUT_ROWS, select_bandwidths
    from romkit.rom.density_fit import quat_stats

    rng = np.random.default_rng(7)
    n = 3000
    rv = rng.standard_normal((n, 3)) * [0.5, 0.2, 0.3] + [0.4, 0.0, 0.0]
    walk = np.cumsum(rng.standard_normal((n, 3)) * 0.02, axis=0)  # frames drift in time
    q = Rotation.from_rotvec(rv * 0.5 + walk).as_quat()
    st = quat_stats(q, [0.0, -1.0, 0.0], grid=(30, 60, 20), keep_samples=False)
    assert st.keep_dir.shape[0] == 2000 > CV_HELDOUT_ROWS
    some = select_bandwidths(st, "cv", "cv", 5)
    full = select_bandwidths(st, "cv", "cv", 5, heldout_rows=2000)
    for a, b in ((some.cv_scores, full.cv_scores), (some.cv_twist_scores, full.cv_twist_scores)):
        i, j = int(np.argmax(a)), int(np.argmax(b))
        assert abs(i - j) <= 1 and b[j] - b[i] < 0.01


@pytest.fixture(scope="module")
def short_take(tmp_path_factory):
    """The first 400 frames of a sample take (a BVH cut at the text level)."""
    lines = (SAMPLES / "synth_arm_c.bvh").read_text().splitlines()
    at = next(i for i, line in enumerate(lines) if line.startswith("Frames:"))
    lines[at] = "Frames: 400"
    path = tmp_path_factory.mktemp("take") / "short.bvh"
    path.write_text("\n".join(lines[: at + 2 + 400]) + "\n")
    return path


def _fit(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)  # short chains, for speed
        return fit_takes(
            [path],
            sides=("right",),
            grid=(30, 60, 20),
            limit_params={"n_steps": 150, "n_burn": 20},
            **kw,
        ).model


def _assert_same_model(a, b):
    for j in a.joints:
        da, db = a.densities_[j], b.densities_[j]
        assert da.bandwidth_ == pytest.approx(db.bandwidth_, rel=1e-12)
        assert da.twist_bandwidth_ == pytest.approx(db.twist_bandwidth_, rel=1e-12)
        np.testing.assert_allclose(da.table_, db.table_, rtol=1e-6, atol=1e-6)
    for key in ("lower", "upper", "sigma", "lower_interval", "upper_interval"):
        np.testing.assert_allclose(getattr(a.limits, key), getattr(b.limits, key), rtol=1e-9)


@pytest.fixture(scope="module")
def serial_model(short_take):
    return _fit(short_take)


def test_executor_path_gives_the_serial_model(serial_model, short_take):
    stages = []
    with ThreadPoolExecutor(max_workers=2) as pool:
        model = _fit(short_take, executor=pool, stage_progress=lambda *a: stages.append(a))
    _assert_same_model(serial_model, model)
    assert ("limits", 7, 7) in stages and ("densities", 3, 3) in stages


def test_dask_local_cluster_gives_the_serial_model(serial_model, short_take):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        model = _fit(short_take, executor=client.get_executor())
    _assert_same_model(serial_model, model)
