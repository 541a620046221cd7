"""The pose-conditioned swivel density: normalisation, selection, file, cost term."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from romkit.arm import ArmModel, NaturalnessCost, WristPose, solve_ik
from romkit.arm.ik import swivel_angle_from_positions
from romkit.arm.joint_limits import jarm_1995_limits
from romkit.arm.swivel_cost import NLL_FLOOR, pose_features, swivel_density_cost
from romkit.rom import RomModel
from romkit.rom.conditional import SwivelDensity, data_limits, log_i0
from romkit.rom.modelfile import RomModelFileError, read_model_file, write_model_file


def _data(n=1200, seed=0, noise=0.15):
    """phi a smooth function of the wrist position plus von Mises-like noise."""
    rng = np.random.default_rng(seed)
    p = rng.uniform(-0.8, 0.8, size=(n, 3))
    R = Rotation.random(n, random_state=seed).as_matrix()
    phi = np.angle(np.exp(1j * (2.0 * p[:, 0] + noise * rng.standard_normal(n))))
    return pose_features(p, R, 1.0), phi


@pytest.fixture(scope="module")
def fitted():
    X, y = _data()
    return SwivelDensity(random_state=0).fit(X, y, groups=np.arange(y.size) % 3), X, y


def test_integrates_to_one_over_the_circle(fitted):
    d, X, _ = fitted
    g = np.linspace(-np.pi, np.pi, 4001)[:-1]
    mass = np.exp(d.log_pdf_grid(X[:7], g)).sum(axis=1) * (2 * np.pi / g.size)
    np.testing.assert_allclose(mass, 1.0, rtol=0.01)


def test_grid_and_pointwise_evaluation_agree(fitted):
    d, X, _ = fitted
    g = np.array([-2.0, 0.3, 1.7])
    lp = d.log_pdf_grid(X[:5], g)
    for j, phi in enumerate(g):
        np.testing.assert_allclose(d.score_samples(X[:5], np.full(5, phi)), lp[:, j], atol=1e-9)


def test_log_i0_matches_numpy_and_asymptote():
    k = np.array([0.0, 1.0, 30.0, 400.0])
    np.testing.assert_allclose(log_i0(k), np.log(np.i0(k)), rtol=1e-12)
    # large kappa: the asymptotic series against log(i0) just below the switch
    np.testing.assert_allclose(log_i0(499.9), log_i0(500.1) - 0.2, atol=2e-3)


def test_heldout_likelihood_beats_uniform_and_the_marginal(fitted):
    d, _, _ = fitted
    Xt, yt = _data(400, seed=5)
    ll = d.score(Xt, yt)
    assert ll > -np.log(2 * np.pi) + 1.0  # phi depends on the pose: well above uniform
    assert d.cv_scores_ is not None and np.isfinite(d.cv_scores_).all()
    assert d.kappa_ >= 8.0  # noise 0.15 rad: concentration ~ 1/0.15^2 = 44, not diffuse


def test_independent_phi_gives_near_uniform_density():
    rng = np.random.default_rng(2)
    X, _ = _data(900, seed=2)
    y = rng.uniform(-np.pi, np.pi, size=900)
    d = SwivelDensity().fit(X, y, groups=np.arange(900) % 3)
    Xt, _ = _data(300, seed=9)
    yt = rng.uniform(-np.pi, np.pi, size=300)
    # the held-out score of uniform data is at most slightly below the uniform's
    assert d.score(Xt, yt) > -np.log(2 * np.pi) - 0.3


def test_fit_checks_shapes():
    with pytest.raises(ValueError, match=r"shape \(n, 12\)"):
        SwivelDensity().fit(np.zeros((5, 3)), np.zeros(5))
    with pytest.raises(ValueError, match="Expected `y`"):
        SwivelDensity().fit(np.zeros((5, 12)), np.zeros(4))
    with pytest.raises(RuntimeError, match="not fitted"):
        SwivelDensity().score_samples(np.zeros((1, 12)), np.zeros(1))


def test_params_in_init_fitted_attributes_trailing():
    d = SwivelDensity(bandwidth=0.1, rotation_concentration=2.0, kappa=5.0)
    assert d.get_params()["bandwidth"] == 0.1 and not hasattr(d, "bandwidth_")
    X, y = _data(50)
    assert d.fit(X, y) is d
    assert (d.bandwidth_, d.rotation_concentration_, d.kappa_) == (0.1, 2.0, 5.0)
    assert d.cv_scores_ is None


def test_model_file_round_trip_version_2(tmp_path, fitted):
    d, X, y = fitted
    base = RomModel.default()
    m = RomModel(base.densities_, base.limits, {"note": "test"}, swivel=d)
    path = tmp_path / "m.npz"
    m.save(path)
    back = RomModel.load(path)
    assert back.header_["version"] == 2
    np.testing.assert_allclose(
        back.swivel.score_samples(X[:20], y[:20]), d.score_samples(X[:20], y[:20])
    )
    assert "swivel density" in repr(back)


def test_version_1_files_still_load_without_swivel():
    m = RomModel.default()
    assert m.header_["version"] == 1 and m.swivel is None


def test_version_1_header_with_swivel_is_refused(tmp_path, fitted):
    d, _, _ = fitted
    m = RomModel(RomModel.default().densities_, swivel=d)
    m.save(tmp_path / "m.npz")
    header, arrays = read_model_file(tmp_path / "m.npz")
    header = {k: v for k, v in header.items() if k not in ("format", "version")}
    import romkit.rom.modelfile as mf

    old = mf.VERSION
    try:
        mf.VERSION = 1
        write_model_file(tmp_path / "old.npz", header, arrays)
    finally:
        mf.VERSION = old
    with pytest.raises(RomModelFileError, match="version 1"):
        RomModel.load(tmp_path / "old.npz")


def test_bad_swivel_array_shape_is_refused(tmp_path, fitted):
    d, _, _ = fitted
    RomModel(RomModel.default().densities_, swivel=d).save(tmp_path / "m.npz")
    header, arrays = read_model_file(tmp_path / "m.npz")
    header = {k: v for k, v in header.items() if k not in ("format", "version")}
    arrays["swivel/phi"] = arrays["swivel/phi"][:-1]
    write_model_file(tmp_path / "bad.npz", header, arrays)
    with pytest.raises(RomModelFileError, match="swivel/phi"):
        RomModel.load(tmp_path / "bad.npz")


def _arm():
    return ArmModel.from_anthropometry(1.75, 70.0, "male", side="right")


def test_cost_term_is_minus_log_density_of_the_fk_pose():
    arm = _arm()
    rng = np.random.default_rng(4)
    lim = jarm_1995_limits()
    v0 = rng.uniform(lim.lower, lim.upper, size=(300, 7))
    fk = arm.forward(v0)
    phi = swivel_angle_from_positions(arm, fk.elbow, fk.wrist)
    X = pose_features(
        arm.points_to_side(fk.wrist), arm.rotations_to_side(fk.hand_rotation), arm.reach
    )
    d = SwivelDensity(bandwidth=0.2, rotation_concentration=2.0, kappa=8.0).fit(X, phi)
    v = v0[:10]
    got = swivel_density_cost(v, arm, d)
    want = -np.log(np.exp(d.score_samples(X[:10], phi[:10])) + NLL_FLOOR)
    np.testing.assert_allclose(got, want, rtol=1e-9)
    cost = NaturalnessCost(
        arm, lim, {"displacement": 0, "potential": 0, "discomfort": 0, "density": 1},
        density=d, density_kind="joint",
    )  # fmt: skip
    np.testing.assert_allclose(cost.total(v), want, rtol=1e-9)


def test_cost_term_is_lowest_at_the_trained_swivel_angle():
    arm = _arm()
    pose = WristPose(
        Rotation.from_euler("x", -60, degrees=True).as_matrix()[None],
        (arm.shoulder + np.array([0.0, -0.25, 0.35]))[None],
    )
    phi_true = 0.6
    rng = np.random.default_rng(1)
    phis = phi_true + 0.05 * rng.standard_normal(200)
    ik = solve_ik(arm, WristPose(pose.rotation.repeat(200, 0), pose.position.repeat(200, 0)), phis)
    fk = arm.forward(ik.angles)
    X = pose_features(
        arm.points_to_side(fk.wrist), arm.rotations_to_side(fk.hand_rotation), arm.reach
    )
    d = SwivelDensity(bandwidth=0.1, rotation_concentration=5.0, kappa=50.0).fit(X, phis)
    g = np.linspace(-np.pi, np.pi, 721)[:-1]
    v = solve_ik(arm, pose.reshape(1, 1), g[None, :]).angles[0]
    c = swivel_density_cost(v, arm, d)
    assert abs(g[np.argmin(c)] - phi_true) < np.radians(2)


def test_joint_kind_without_swivel_density_is_a_clear_error():
    with pytest.raises(ValueError, match="swivel density"):
        NaturalnessCost(
            _arm(), jarm_1995_limits(),
            {"displacement": 1, "potential": 0, "discomfort": 0, "density": 1},
            density=RomModel.default(), density_kind="joint",
        )  # fmt: skip
    with pytest.raises(ValueError, match="density_kind"):
        NaturalnessCost(
            _arm(), jarm_1995_limits(), {"displacement": 1, "potential": 0, "discomfort": 0},
            density_kind="both",
        )  # fmt: skip


def test_data_limits_cover_the_recorded_quantiles():
    rng = np.random.default_rng(0)
    v = rng.normal(0.0, 0.3, size=(5000, 7))
    lim = data_limits(v, quantile=0.01, margin=0.0)
    assert abs(lim.contains(v).mean() - (1 - 0.02) ** 7) < 0.02  # independent angles
    wide = data_limits(v)
    assert np.all(wide.lower <= lim.lower) and np.all(wide.upper >= lim.upper)


def test_evaluating_a_swivel_density_needs_no_sklearn(tmp_path, fitted):
    d, X, y = fitted
    np.savez(tmp_path / "a.npz", features=d.features_, phi=d.phi_, X=X[:3], y=y[:3])
    params = json.dumps(d.to_arrays()[0])
    code = (
        "import json, sys, numpy as np\n"
        "from romkit.rom.conditional import SwivelDensity\n"
        f"a = np.load({str(tmp_path / 'a.npz')!r})\n"
        f"d = SwivelDensity.from_arrays(json.loads({params!r}), a)\n"
        "print(d.score_samples(a['X'], a['y']).tolist())\n"
        "print(any(m.startswith(('sklearn', 'scipy.stats')) for m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    lines = out.stdout.strip().splitlines()
    np.testing.assert_allclose(json.loads(lines[0]), d.score_samples(X[:3], y[:3]))
    assert lines[1] == "False"


def test_auto_density_kind_follows_the_model(fitted):
    from romkit.arm.swivel_cost import resolve_density_kind

    d, _, _ = fitted
    base = RomModel.default()
    with_swivel = RomModel(base.densities_, swivel=d)
    assert resolve_density_kind("auto", base) == "factorised"
    assert resolve_density_kind("auto", with_swivel) == "joint"
    assert resolve_density_kind("factorised", with_swivel) == "factorised"
    with pytest.raises(ValueError, match="density"):
        resolve_density_kind("both", base)


def test_fit_takes_fits_a_swivel_density_from_the_takes(tmp_path):
    from pathlib import Path

    from romkit.rom import fit_takes

    root = Path(__file__).resolve().parents[1] / "mocap_samples"
    takes = [root / "reach.bvh"]
    model = fit_takes(takes, limits=False, grid=(30, 60, 20)).model
    sw = model.swivel
    assert sw is not None and sw.phi_.size > 50
    assert sw.features_.shape == (sw.phi_.size, 12)
    # the stored poses: wrist within one arm length, hand rotations orthonormal
    assert np.all(np.linalg.norm(sw.features_[:, :3], axis=1) <= 1.0 + 1e-9)
    R = sw.features_[:, 3:].reshape(-1, 3, 3)
    np.testing.assert_allclose(
        R @ np.swapaxes(R, 1, 2), np.broadcast_to(np.eye(3), R.shape), atol=1e-9
    )
    model.save(tmp_path / "m.npz")
    back = RomModel.load(tmp_path / "m.npz")
    np.testing.assert_array_equal(back.swivel.features_, sw.features_)
    from romkit.rom.dataset import samples_from_file

    angles = samples_from_file(takes[0]).angles
    # per angle 0.5-99.5 % widened by 5 deg: nearly every fitted posture is inside
    assert model.feasible.contains(angles).mean() >= 0.96
    assert fit_takes(takes, limits=False, grid=(30, 60, 20), swivel=False).model.swivel is None


def test_resolve_limits_follows_the_model(fitted, tmp_path):
    from romkit.arm.swivel_cost import resolve_limits

    d, _, _ = fitted
    base = RomModel.default()
    rng = np.random.default_rng(3)
    box = data_limits(rng.normal(0.0, 0.4, size=(500, 7)))
    m = RomModel(base.densities_, swivel=d, feasible=box)
    assert resolve_limits("auto", base).source == jarm_1995_limits().source
    assert resolve_limits("auto", m) is box and resolve_limits("learnt", m) is box
    assert resolve_limits("jarm", m).source == jarm_1995_limits().source
    phys = resolve_limits("physical", m)
    assert np.all(phys.lower <= jarm_1995_limits().lower)
    with pytest.raises(ValueError, match="learnt feasibility box"):
        resolve_limits("learnt", base)
    m.save(tmp_path / "m.npz")
    back = RomModel.load(tmp_path / "m.npz").feasible
    np.testing.assert_array_equal(back.lower, box.lower)
    np.testing.assert_array_equal(back.upper, box.upper)
    assert back.names == box.names and back.source == box.source


def _brute_force_cv_scores(X, y, groups, grids):
    """The held-out grid scores written out plainly: float64 log-sum-exps per candidate."""
    from scipy.special import logsumexp

    total = np.zeros(tuple(len(g) for g in grids))
    count = 0
    for lab in np.unique(groups):
        te, tr = groups == lab, groups != lab
        pq, pt = X[te, :3], X[tr, :3]
        d2 = ((pq[:, None, :] - pt[None, :, :]) ** 2).sum(-1)
        trace = np.einsum("ik,jk->ij", X[te, 3:], X[tr, 3:]) - 3.0
        cos = np.cos(y[te][:, None] - y[tr][None, :]) - 1.0
        for a, h in enumerate(grids[0]):
            for b, k in enumerate(grids[1]):
                lw = -d2 / (2 * h * h) + k * trace
                for c, kap in enumerate(grids[2]):
                    ll = logsumexp(lw + kap * cos, axis=1) - logsumexp(lw, axis=1)
                    ll += kap - np.log(2 * np.pi) - np.log(np.i0(kap))
                    total[a, b, c] += ll.sum()
        count += int(te.sum())
    return total / count


@pytest.mark.parametrize("kappa", ["cv", 300.0])
def test_bandwidth_choice_equals_the_brute_force_grid(kappa):
    """Scores within 1e-4 nats per frame (float32 sums) of float64 log-sum-exps, same choice.

    ``kappa = 300`` makes the float32 swivel sums underflow: the float64 fallback rows.
    """
    from romkit.rom.conditional import H_GRID, K_GRID, KAPPA_GRID

    X, y = _data(240, seed=3, noise=0.3)
    groups = np.arange(y.size) % 3
    d = SwivelDensity(kappa=kappa, random_state=0).fit(X, y, groups=groups)
    want = _brute_force_cv_scores(
        X, y, groups, (H_GRID, K_GRID, KAPPA_GRID if kappa == "cv" else (kappa,))
    )
    np.testing.assert_allclose(d.cv_scores_, want, atol=1e-4, rtol=0)
    best = np.unravel_index(int(np.argmax(want)), want.shape)
    assert (d.bandwidth_, d.rotation_concentration_) == (H_GRID[best[0]], K_GRID[best[1]])
    if kappa == "cv":
        assert d.kappa_ == KAPPA_GRID[best[2]]
