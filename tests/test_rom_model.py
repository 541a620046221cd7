"""RomModel: fitting on takes, the model file, eq. 5 densities, synthetic-truth recovery."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from conftest import REPO, SAMPLES
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from romkit.rom import RomModel, RomModelFileError, fit_takes
from romkit.rom.default import DEFAULT_TAKES, fit_default_model
from romkit.rom.features import arm_joint_quaternions_from_angles
from romkit.rom.modelfile import FORMAT
from romkit.synth import read_truth


@pytest.fixture(scope="module")
def small_fit():
    """Densities only (no limits) on one sample take: quick."""
    return fit_takes([SAMPLES / "synth_arm_c.bvh"], sides=("right",), limits=False)


def test_fit_records_provenance_and_bandwidths(small_fit):
    m = small_fit.model
    assert m.joints == ("shoulder", "elbow", "wrist")
    take = m.provenance["takes"][0]
    assert take["used"] == {"right": 1600}  # the left arm idles in this take
    assert take["frames"] == 1600 and take["dropped"] == []
    assert take["joints"]["right"]["shoulder"] == "RightArm"
    for j in m.joints:
        d = m.densities_[j]
        assert d.n_frames_ > 0 and d.bandwidth_ > 0 and d.twist_bandwidth_ > 0


def test_fitted_model_estimators_equal_the_estimators_own_fit(small_fit):
    """`RomModel.fit` (numpy only) builds the table `SwingTwistDensity.fit_stats` builds."""
    from romkit.rom.density import SwingTwistDensity

    m = small_fit.model
    params = {j: m.density_params(j) for j in m.joints}  # before any estimator exists
    for j in m.joints:
        d = m.densities_[j]
        assert d.stats_ is not None  # a fitted model's estimators keep the statistics
        ref = SwingTwistDensity(axis=d.stats_.frame[2], grid=d.stats_.grid.shape)
        ref.fit_stats(d.stats_)
        assert (ref.bandwidth_, ref.twist_bandwidth_) == (d.bandwidth_, d.twist_bandwidth_)
        assert ref.bandwidth_capped_ == d.bandwidth_capped_
        np.testing.assert_array_equal(ref.table_, d.table_)
        assert params[j]["bandwidth_"] == ref.bandwidth_
        assert params[j]["n_frames_"] == ref.n_frames_ == d.n_frames_


def test_save_load_round_trip(small_fit, tmp_path):
    m = small_fit.model
    path = tmp_path / "rom.npz"
    m.save(path)
    assert [p.name for p in tmp_path.iterdir()] == ["rom.npz"]  # atomic: no leftovers
    m2 = RomModel.load(path)
    rng = np.random.default_rng(0)
    v = rng.uniform([-0.5, 0.0, -0.5, 0.0, -1.0, -0.8, -0.5], [2.5, 2.0, 1.0, 2.4, 1.0, 1.2, 0.3],
                    (500, 7))  # fmt: skip
    np.testing.assert_array_equal(m2.densities(v), m.densities(v))
    h = m2.header_
    assert h["format"] == FORMAT and h["version"] == 2
    assert h["romkit_version"] and "quaternions" in h["conventions"]
    assert h["joints"]["shoulder"]["bandwidth_"] == m.densities_["shoulder"].bandwidth_
    assert h["provenance"]["takes"][0]["path"].endswith("synth_arm_c.bvh")


def test_stored_model_file_round_trips_and_the_shipped_one_is_stored(small_fit, tmp_path):
    m = small_fit.model
    m.save(tmp_path / "deflated.npz")
    m.save(tmp_path / "stored.npz", compress=False)
    kinds = {
        name: {zi.compress_type for zi in zipfile.ZipFile(tmp_path / name).infolist()}
        for name in ("deflated.npz", "stored.npz")
    }
    assert kinds == {"deflated.npz": {zipfile.ZIP_DEFLATED}, "stored.npz": {zipfile.ZIP_STORED}}
    v = np.random.default_rng(1).uniform(-0.5, 1.5, (300, 7))
    a, b = RomModel.load(tmp_path / "deflated.npz"), RomModel.load(tmp_path / "stored.npz")
    np.testing.assert_array_equal(a.densities(v), b.densities(v))
    # every grasp reads the shipped model: stored, not deflated (python -m romkit.rom.default)
    shipped = zipfile.ZipFile(REPO / "romkit" / "data" / "default_rom.npz")
    assert {zi.compress_type for zi in shipped.infolist()} == {zipfile.ZIP_STORED}


def test_densities_are_the_joint_pdfs_of_the_posture(small_fit):
    m = small_fit.model
    v = np.radians(
        [[40.0, 30.0, 10.0, 60.0, 10.0, 5.0, 0.0], [0.0, 20.0, 0.0, 20.0, 0.0, 0.0, 0.0]]
    )
    q = arm_joint_quaternions_from_angles(v)
    want = np.stack([m.pdf(j, q[j]) for j in m.joints], axis=-1)
    np.testing.assert_array_equal(m.densities(v), want)
    assert m.densities(v[None]).shape == (1, 2, 3)
    # A posture inside the explored range is far more likely than one outside it.
    inside = m.densities(np.radians([30.0, 40.0, 0.0, 60.0, 0.0, 0.0, 0.0]))
    outside = m.densities(np.radians([-45.0, 170.0, 75.0, 60.0, 0.0, 0.0, 0.0]))
    assert inside[0] > 100 * outside[0]


def test_bad_model_files_are_clear_errors(small_fit, tmp_path):
    good = tmp_path / "good.npz"
    small_fit.model.save(good)
    with np.load(good, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    head = json.loads(arrays["__header__"].tobytes().decode())
    head["version"] = 99
    arrays["__header__"] = np.frombuffer(json.dumps(head).encode(), dtype=np.uint8)
    np.savez(tmp_path / "future.npz", **arrays)
    with pytest.raises(RomModelFileError, match="version 99 is not supported"):
        RomModel.load(tmp_path / "future.npz")
    (tmp_path / "garbage.npz").write_bytes(b"not a zip file at all")
    with pytest.raises(RomModelFileError, match=r"garbage\.npz: not a readable romkit ROM model"):
        RomModel.load(tmp_path / "garbage.npz")
    np.savez(tmp_path / "other.npz", x=np.arange(3))
    with pytest.raises(RomModelFileError, match="no header"):
        RomModel.load(tmp_path / "other.npz")
    # Truncated file.
    data = good.read_bytes()
    (tmp_path / "cut.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(RomModelFileError, match=r"cut\.npz"):
        RomModel.load(tmp_path / "cut.npz")
    # An object array (which only pickle could load) is refused, not unpickled.
    np.savez(tmp_path / "pickled.npz", __header__=arrays["__header__"],
             **{"shoulder/table": np.array([{"evil": 1}], dtype=object)})  # fmt: skip
    with pytest.raises(RomModelFileError):
        RomModel.load(tmp_path / "pickled.npz")
    assert zipfile.is_zipfile(good)


def test_shipped_default_model_is_the_fit_of_the_sample_takes():
    shipped = RomModel.default()
    assert [t["path"] for t in shipped.provenance["takes"]] == list(DEFAULT_TAKES)
    refit = fit_default_model(REPO, jobs=2).model  # 2 workers: the model is the same
    rng = np.random.default_rng(1)
    v = rng.uniform([-0.5, 0.0, -0.5, 0.0, -1.0, -0.8, -0.5], [2.5, 2.0, 1.0, 2.4, 1.0, 1.2, 0.3],
                    (300, 7))  # fmt: skip
    # Not bit for bit: the refit runs on whatever numpy/scipy is installed, whose sums,
    # linear algebra and optimisers round differently (seen: bandwidths 0.2 % and
    # densities 0.3 % apart, limits 0.0014 deg). Stated tolerances: bandwidths 1 % and
    # densities 2 % (within the table's own error target of 1 % median, 5 % p99;
    # benchmarks/README.md), limits 0.02 deg and their intervals 0.05 deg (1/50 and 1/20
    # of the 1 deg measurement noise of the sample takes).
    for j in shipped.joints:
        assert refit.densities_[j].bandwidth_ == pytest.approx(
            shipped.densities_[j].bandwidth_, rel=0.01
        ), j
    want = refit.densities(v)
    np.testing.assert_allclose(shipped.densities(v), want, rtol=0.02, atol=1e-3 * want.max())
    lim, ref = shipped.limits, refit.limits
    np.testing.assert_allclose(lim.lower, ref.lower, atol=np.radians(0.02))
    np.testing.assert_allclose(lim.upper, ref.upper, atol=np.radians(0.02))
    np.testing.assert_allclose(lim.lower_interval, ref.lower_interval, atol=np.radians(0.05))
    np.testing.assert_allclose(lim.upper_interval, ref.upper_interval, atol=np.radians(0.05))


def _fibonacci(n: int) -> np.ndarray:
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    r = np.sqrt(1 - z * z)
    ph = np.pi * (1 + 5**0.5) * i
    return np.stack([r * np.cos(ph), z, r * np.sin(ph)], -1)


def _true_swing_region(rom, d: np.ndarray) -> np.ndarray:
    """Directions of the humerus that some (v0, v1) of the true swing region gives.

    The humerus direction of (v0, v1) is (sin v1, -cos v0 cos v1, sin v0 cos v1); each
    direction has two charts, (v0, v1) and (v0 + pi, pi - v1).
    """
    v1 = np.arcsin(np.clip(d[:, 0], -1, 1))
    v0 = np.arctan2(d[:, 2], -d[:, 1])

    def wrap(a):
        return (a + np.pi / 2) % (2 * np.pi) - np.pi / 2

    return rom.swing_inside(wrap(v0), v1) | rom.swing_inside(wrap(v0 + np.pi), np.pi - v1)


def test_learnt_shoulder_swing_recovers_the_true_cone():
    """95% HPD region of the learnt swing density against the true swing region."""
    model = RomModel.default()
    rom, _ = read_truth(SAMPLES / "synth_arm_a.bvh")
    dens = model.densities_["shoulder"]
    d = _fibonacci(40000)
    area = 4 * np.pi / len(d)
    taus = np.linspace(-np.pi, np.pi, 72, endpoint=False)
    lp = dens.score_swing_twist(np.repeat(d, taus.size, 0), np.tile(taus, len(d)))
    p = np.nan_to_num(np.exp(lp).reshape(len(d), taus.size).sum(1) * (2 * np.pi / taus.size))
    assert (p * area).sum() == pytest.approx(1.0, abs=0.05)  # the swing marginal
    order = np.argsort(p)[::-1]
    mass = np.cumsum(p[order] * area) / np.sum(p * area)
    hpd = p >= p[order][np.searchsorted(mass, 0.95)]
    _, nb = cKDTree(d).query(d, k=7)
    # The sweeps spend little time mid-range, so the HPD region has holes; its outer
    # boundary is what estimates the cone: fill the holes from a direction outside.
    out = ~hpd
    rows, cols = np.repeat(np.arange(len(d)), 6), nb[:, 1:].ravel()
    keep = out[rows] & out[cols]
    graph = coo_matrix((np.ones(keep.sum()), (rows[keep], cols[keep])), shape=(len(d),) * 2)
    _, label = connected_components(graph, directed=False)
    medial = int(np.argmin(np.linalg.norm(d - [-1.0, 0.0, 0.0], axis=1)))
    learnt = ~(out & (label == label[medial]))
    true = _true_swing_region(rom, d)
    assert not true[medial]

    def edge(mask):
        return mask & ~mask[nb[:, 1:]].all(1)

    def distances(a, b):
        dd, _ = cKDTree(d[edge(b)]).query(d[edge(a)])
        return np.degrees(2 * np.arcsin(dd / 2))

    true_to_learnt, learnt_to_true = distances(true, learnt), distances(learnt, true)
    # Measured: 4.8 and 4.3 degrees on average (p90 13.1), IoU 0.88.
    assert true_to_learnt.mean() < 6.0 and learnt_to_true.mean() < 6.0
    assert np.percentile(true_to_learnt, 90) < 15.0
    assert (learnt & true).sum() / (learnt | true).sum() > 0.85
