"""The density estimators as scikit-learn estimators: clone, grid search, estimator checks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sklearn
from scipy.special import logsumexp
from scipy.stats import vonmises, vonmises_fisher
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.model_selection import GridSearchCV, KFold
from sklearn.utils.estimator_checks import parametrize_with_checks

from romkit.rom import CircularKDE, HingeDensity, SphereKDE, SwingTwistDensity
from romkit.rom.kernels import fold_labels

SMALL_GRID = (18, 36, 12)

# scikit-learn checks that fit on generic data X of shape (n, k) whose k the estimator's
# fixed input cannot take (directions (n, 3), angles (n,) or (n, 1), quaternions (n, 4)).
# Each is run as a strict expected failure, so a check that starts passing is noticed.
# docs/rom.md lists them with the reason; a test keeps the two in step.
_GENERIC = [
    "check_estimators_overwrite_params", "check_estimators_fit_returns_self",
    "check_readonly_memmap_input",
    "check_estimators_dtypes", "check_sample_weights_not_an_array",
    "check_all_zero_sample_weights_error", "check_sample_weights_shape",
    "check_sample_weights_not_overwritten", "check_sample_weight_equivalence_on_dense_data",
    "check_dtype_object", "check_fit2d_1sample", "check_fit_idempotent",
    "check_fit_check_is_fitted", "check_n_features_in",
]  # fmt: skip
_NOT_3_COLUMNS = [
    "check_fit_score_takes_y", "check_dont_overwrite_parameters", "check_sample_weights_list",
    "check_pipeline_consistency", "check_estimators_nan_inf", "check_estimators_pickle",
    "check_f_contiguous_array_estimator", "check_methods_sample_order_invariance",
    "check_methods_subset_invariance", "check_dict_unchanged", "check_fit2d_predict1d",
]  # fmt: skip
SKIPPED_CHECKS: dict[str, dict[str, str]] = {
    "SphereKDE": {
        c: "fits X of k != 3 columns; SphereKDE takes directions, shape (n, 3)"
        for c in [
            *_GENERIC,
            "check_n_features_in_after_fitting",
            "check_fit2d_1feature",
            "check_positive_only_tag_during_fit",
        ]
    },
    "CircularKDE": {
        **{
            c: "fits X of k > 1 columns; CircularKDE takes angles, shape (n,) or (n, 1)"
            for c in [
                *_GENERIC,
                *_NOT_3_COLUMNS,
                "check_n_features_in_after_fitting",
                "check_positive_only_tag_during_fit",
            ]
        },
        "check_fit1d": "CircularKDE takes angles as a flat array (n,) by design",
    },
    **{
        name: {
            c: f"fits X of k != 4 columns; {name} takes quaternions, shape (n, 4)"
            for c in [*_GENERIC, *_NOT_3_COLUMNS, "check_fit2d_1feature"]
        }
        for name in ("HingeDensity", "SwingTwistDensity")
    },
}


def _vmf(n, kappa=8.0, seed=0):
    return vonmises_fisher([0.0, 0.6, 0.8], kappa).rvs(n, random_state=seed)


def test_clone_keeps_parameters_and_drops_the_fit():
    kde = SphereKDE(bandwidth=12.0, cv=3, cv_max_samples=50).fit(_vmf(40))
    c = clone(kde)
    assert c.get_params() == {"bandwidth": 12.0, "cv": 3, "cv_max_samples": 50}
    assert not hasattr(c, "bandwidth_")
    st = clone(SwingTwistDensity(axis=(0, -1, 0), grid=SMALL_GRID, random_state=3))
    assert st.get_params()["axis"] == (0, -1, 0) and st.get_params()["grid"] == SMALL_GRID
    assert clone(HingeDensity(bandwidth="rot")).get_params()["bandwidth"] == "rot"
    assert SphereKDE(cv=3).set_params(cv=4).cv == 4


def test_grid_search_over_bandwidths_matches_an_independent_held_out_likelihood():
    x = _vmf(60, kappa=6.0, seed=1)
    grid = [2.0, 8.0, 30.0, 120.0]
    folds = KFold(3)
    search = GridSearchCV(SphereKDE(), {"bandwidth": grid}, cv=folds).fit(x)
    # Mean held-out log-likelihood per fold, from scipy's vMF density (not romkit's kernels).
    expect = []
    for k in grid:
        per_fold = []
        for train, test in folds.split(x):
            logp = np.stack([vonmises_fisher(mu, k).logpdf(x[test]) for mu in x[train]])
            per_fold.append(np.mean(logsumexp(logp, axis=0) - np.log(len(train))))
        expect.append(np.mean(per_fold))
    np.testing.assert_allclose(search.cv_results_["mean_test_score"], expect, rtol=1e-9)
    assert search.best_params_ == {"bandwidth": grid[int(np.argmax(expect))]}
    assert search.best_estimator_.bandwidth_ == search.best_params_["bandwidth"]


def test_score_is_the_mean_log_likelihood():
    t = vonmises(3.0, loc=0.4).rvs(50, random_state=2)
    kde = CircularKDE(bandwidth=10.0).fit(t)
    probe = np.linspace(-1, 1, 7)
    assert kde.score(probe) == pytest.approx(np.mean(kde.score_samples(probe)), rel=1e-12)
    q = np.column_stack([np.zeros((30, 2)), np.sin(t[:30] / 2), np.cos(t[:30] / 2)])
    h = HingeDensity(bandwidth=5.0).fit(q)
    assert h.score(q) == pytest.approx(np.mean(h.score_samples(q)), rel=1e-12)
    st = SwingTwistDensity(grid=SMALL_GRID, bandwidth=5.0, twist_bandwidth=5.0).fit(q)
    flip = np.array([[1.0, 0.0, 0.0, 0.0]])  # swing of 180 deg: singular, left out
    assert st.score(np.vstack([q, flip])) == pytest.approx(np.mean(st.score_samples(q)))


@pytest.mark.parametrize(
    "est, x",
    [
        (SphereKDE(), np.empty((0, 3))),
        (CircularKDE(), np.empty(0)),
        (HingeDensity(), np.empty((0, 4))),
        (SwingTwistDensity(grid=SMALL_GRID), np.empty((0, 4))),
    ],
)
def test_zero_samples_is_a_clear_error(est, x):
    with pytest.raises(ValueError, match="0 sample"):
        est.fit(x)


def test_fewer_samples_than_folds_is_leave_one_out():
    np.testing.assert_array_equal(fold_labels(4, 5), np.arange(4))
    np.testing.assert_array_equal(fold_labels(6, 3), [0, 0, 1, 1, 2, 2])
    x = _vmf(4, seed=4)
    a = SphereKDE(cv=5).fit(x)
    b = SphereKDE(cv="loo").fit(x)
    assert a.cv_scores_.shape == (13,) and np.all(np.isfinite(a.cv_scores_))
    np.testing.assert_allclose(a.cv_scores_, b.cv_scores_, rtol=1e-12)
    assert a.bandwidth_ == b.bandwidth_
    t = np.array([0.1, 0.5, -0.2, 0.3])
    c = CircularKDE(cv=5).fit(t)
    np.testing.assert_allclose(c.cv_scores_, CircularKDE(cv="loo").fit(t).cv_scores_)
    with pytest.raises(ValueError, match="int >= 2"):
        SphereKDE(cv=1).fit(_vmf(10))


def test_unfitted_is_sklearns_not_fitted_error():
    for est in (SphereKDE(), HingeDensity(), SwingTwistDensity()):
        with pytest.raises(NotFittedError):
            est.score_samples(np.array([[0.0, 0.0, 0.0, 1.0]]))


OLD_SKLEARN = tuple(int(p) for p in sklearn.__version__.split(".")[:2]) < (1, 9)


def _estimators():
    return [
        SphereKDE(cv=3, cv_max_samples=100),
        CircularKDE(cv=3, cv_max_samples=100),
        HingeDensity(cv=3),
        SwingTwistDensity(grid=SMALL_GRID, cv=3, cv_max_samples=100),
    ]


@parametrize_with_checks(_estimators())
def test_sklearn_estimator_checks(estimator, check, request):
    name = getattr(check, "func", check).__name__
    reason = SKIPPED_CHECKS[type(estimator).__name__].get(name)
    if reason is not None:
        request.applymarker(pytest.mark.xfail(reason=reason, strict=True))
    elif name == "check_sample_weights_invariance" and OLD_SKLEARN:
        # scikit-learn 1.3 feeds this check 2-column data, which no estimator here takes;
        # it passes (and must) with the newest versions (docs/rom.md).
        request.applymarker(pytest.mark.xfail(reason="2-column data on old sklearn", strict=False))
    check(estimator)


def test_skipped_checks_are_documented():
    doc = (Path(__file__).resolve().parents[1] / "docs" / "rom.md").read_text(encoding="utf-8")
    names = {c for checks in SKIPPED_CHECKS.values() for c in checks}
    missing = sorted(c for c in names if f"`{c}`" not in doc)
    assert not missing, f"docs/rom.md does not list the skipped checks {missing}"
