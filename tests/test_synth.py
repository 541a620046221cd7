"""Synthetic takes with ground truth (`romkit.synth`)."""

from __future__ import annotations

import importlib.util
import json

import numpy as np
import pytest
from conftest import SAMPLES, assert_json_close, assert_takes_match

from romkit.arm.angles import segment_rotations_from_arm_angles
from romkit.arm.joint_limits import jarm_1995_limits
from romkit.arm.rig import arm_rig_from_skeleton
from romkit.arm.take import arm_angles_from_motion
from romkit.io import read_bvh
from romkit.synth import (
    IDLE_ARM,
    Exploration,
    SyntheticROM,
    generate_take,
    humerus_direction,
    positions_from_latent,
    read_truth,
    synthetic_arm_angles,
    truth_path,
    write_take,
)
from romkit.synth.explore import triangle_wave

DEG = np.pi / 180


def _generator():
    spec = importlib.util.spec_from_file_location("gen", SAMPLES / "generate_synthetic.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    return gen


GEN = _generator()


def _sample_angles(name: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    kw = dict(GEN.TAKES[name])
    ex = Exploration(style=kw.pop("style"))
    n, fr = kw.pop("n_frames"), kw.pop("frame_rate")
    return synthetic_arm_angles(SyntheticROM(), n, fr, exploration=ex, **kw)


def _limit_gaps_per_frame(rom: SyntheticROM, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each posture to each lower and upper (swing-dependent) limit, (n, 7) each."""
    lo = v - rom.lower
    hi = rom.upper - v
    t_lo, t_hi = rom.twist_range(v[:, 0], v[:, 1])
    lo[:, 2], hi[:, 2] = v[:, 2] - t_lo, t_hi - v[:, 2]
    hi[:, 1] = rom.v1_max(v[:, 0]) - v[:, 1]
    return lo, hi


def _limit_gaps(rom: SyntheticROM, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Smallest distance of the postures to each lower and upper (swing-dependent) limit."""
    lo, hi = _limit_gaps_per_frame(rom, v)
    return lo.min(axis=0), hi.min(axis=0)


# ------------------------------------------------------------------ the truth
def test_default_rom_formulas():
    rom = SyntheticROM()
    jarm = jarm_1995_limits()
    np.testing.assert_array_equal(rom.lower, jarm.lower + 0.0)
    np.testing.assert_array_equal(rom.upper, jarm.upper)
    h = np.degrees(rom.v1_max(np.radians([-50, -30, 0, 45, 90, 135, 180, 250])))
    np.testing.assert_allclose(h, [60, 180, 180, 129.2315, 120, 82.5, 45, 45], atol=1e-3)
    # Horizontal extension of 30 deg along the curve for v0 in [0, 90].
    v0 = np.radians([15.0, 30.0, 60.0, 75.0])
    d = humerus_direction(v0, rom.v1_max(v0))
    np.testing.assert_allclose(np.degrees(np.arctan2(-d[:, 2], d[:, 0])), 30.0, atol=1e-9)
    # Twist range: full box near hanging, half of it overhead, linear in between.
    lo, hi = rom.twist_range(np.radians([0.0, 20.0, 180.0, 0.0]), np.radians([0, 0, 0, 180]))
    np.testing.assert_allclose(np.degrees(lo), [-60, -60, -30, -30])
    np.testing.assert_allclose(np.degrees(hi), [80, 80, 40, 40])
    theta = np.radians(105.0)  # halfway between the plateau (30) and 180
    assert rom.twist_scale(theta) == pytest.approx(0.75)
    assert rom.sigma == pytest.approx(DEG)


def test_rom_contains_and_boundary():
    rom = SyntheticROM()
    inside = np.radians([[90, 60, 0, 90, 0, 0, 0], [-40, 20, -55, 0, 80, 80, -50]])
    assert rom.contains(inside).all()
    outside = np.radians(
        [
            [180, 180, 0, 90, 0, 0, 0],  # swing cone: arm down with a half turn
            [90, 130, 0, 90, 0, 0, 0],  # horizontal extension beyond 30 deg
            [180, 0, 70, 90, 0, 0, 0],  # internal rotation beyond the overhead range
            [0, 10, 0, 150, 0, 0, 0],  # elbow beyond the box
        ]
    )
    assert not rom.contains(outside).any()
    assert rom.contains(outside[3], atol=6 * DEG)
    b = rom.swing_boundary(300)
    assert b.shape == (300, 2)
    assert rom.swing_inside(b[:, 0], b[:, 1], atol=1e-9).all()
    step = np.linalg.norm(np.diff(b, axis=0), axis=1)
    assert step.max() < 2 * step.mean()


@pytest.mark.parametrize(
    "kw",
    [
        dict(lower=np.zeros(6)),
        dict(swing_v0=[0.0, 0.0], swing_v1_max=[1.0, 1.0]),
        dict(twist_shrink=1.0),
        dict(sigma=-1.0),
        dict(upper=jarm_1995_limits().lower),
    ],
)
def test_rom_rejects_bad_fields(kw):
    with pytest.raises(ValueError):
        SyntheticROM(**kw)


def test_truth_round_trip(tmp_path):
    rom = SyntheticROM(sigma=0.02, twist_shrink=0.3, twist_plateau=0.4)
    d = json.loads(json.dumps(rom.to_dict()))
    assert SyntheticROM.from_dict(d).equals(rom)
    assert not SyntheticROM().equals(rom)
    bvh, tj = write_take(tmp_path / "t.bvh", rom, 50, 60.0, side="left", seed=7)
    assert tj == truth_path(bvh) == tmp_path / "t.truth.json"
    back, truth = read_truth(tj)
    assert back.equals(rom)
    assert read_truth(bvh)[0].equals(rom)
    assert truth["seed"] == 7 and truth["sides"] == ["left"] and truth["n_frames"] == 50
    assert truth["rom"]["sigma_rad"] == 0.02
    assert Exploration.from_dict(truth["exploration"]) == Exploration()
    with pytest.raises(ValueError, match="Expected key"):
        SyntheticROM.from_dict({"lower_rad": [0] * 7})
    (tmp_path / "x.json").write_text("{}")
    with pytest.raises(ValueError, match="romkit-synth-truth"):
        read_truth(tmp_path / "x.json")


# -------------------------------------------------------------- the takes
def test_same_seed_same_bytes(tmp_path):
    paths = []
    for k, seed in enumerate((5, 5, 6)):
        d = tmp_path / str(k)
        d.mkdir()
        paths.append(write_take(d / "s.bvh", None, 300, 120.0, side="both", seed=seed))
    assert paths[0][0].read_bytes() == paths[1][0].read_bytes()
    assert paths[0][1].read_bytes() == paths[1][1].read_bytes()
    assert paths[0][0].read_bytes() != paths[2][0].read_bytes()


def test_written_take_gives_back_the_measured_angles(tmp_path):
    n = 1500
    ex = Exploration(style="mixed")
    bvh, _ = write_take(tmp_path / "s.bvh", None, n, 60.0, side="both", seed=3, exploration=ex)
    m = read_bvh(bvh)
    assert m.unit == "cm" and m.n_frames == n and m.frame_rate == pytest.approx(60.0)
    truth = synthetic_arm_angles(None, n, 60.0, side="both", seed=3, exploration=ex)
    for side in ("left", "right"):
        got = arm_angles_from_motion(m, side, rig=arm_rig_from_skeleton(m.skeleton, side))
        want = truth[side][1]
        # v0 and v2 share an axis at the gimbal lock v1 = 90 deg: compare them away from it,
        # and the rotations everywhere.
        far = np.abs(np.cos(want[:, 1])) > 0.1
        np.testing.assert_allclose(got[far], want[far], atol=1e-5)
        np.testing.assert_allclose(got[:, [1, 3, 4, 5, 6]], want[:, [1, 3, 4, 5, 6]], atol=1e-5)
        for a, b in zip(
            segment_rotations_from_arm_angles(got, side),
            segment_rotations_from_arm_angles(want, side),
            strict=True,
        ):
            np.testing.assert_allclose(a, b, atol=1e-5)


def test_idle_arm_and_sides():
    m, truth = generate_take(None, 200, 120.0, side="right", seed=9)
    sk = m.skeleton
    got = arm_angles_from_motion(m, "left", rig=arm_rig_from_skeleton(sk, "left"))
    np.testing.assert_allclose(got, np.broadcast_to(IDLE_ARM, got.shape), atol=1e-9)
    right = synthetic_arm_angles(None, 200, 120.0, side="right", seed=9)["right"]
    both = synthetic_arm_angles(None, 200, 120.0, side="both", seed=9)
    np.testing.assert_array_equal(both["right"][1], right[1])
    assert not np.allclose(both["left"][1], right[1])
    assert truth["sides"] == ["right"]
    with pytest.raises(ValueError, match="side"):
        generate_take(None, 10, side="up")
    with pytest.raises(ValueError, match="n_frames"):
        generate_take(None, 0)


@pytest.mark.parametrize("name", sorted(GEN.TAKES))
def test_postures_fill_the_rom_to_its_boundary(name):
    rom = SyntheticROM()
    for clean, _ in _sample_angles(name).values():
        assert rom.contains(clean, atol=1e-12).all()
        lo, hi = _limit_gaps(rom, clean)
        assert np.all(lo >= -1e-12) and np.all(hi >= -1e-12)
        assert np.all(lo < 1.0 * DEG), np.degrees(lo)
        assert np.all(hi < 1.0 * DEG), np.degrees(hi)


def test_samples_cover_the_swing_boundary():
    rom = SyntheticROM()
    swing = np.concatenate(
        [c[:, :2] for name in GEN.TAKES for c, _ in _sample_angles(name).values()]
    )
    b = rom.swing_boundary(400)
    dist = np.array([np.min(np.hypot(*(swing - p).T)) for p in b])
    # The reflections do not linger on the boundary: ~9600 swings spread over the region
    # (~0.3 per square degree) leave gaps of a Rayleigh law to the nearest one, median
    # ~1.2 deg, largest of 400 ~3.6 deg (here 1.07 and 3.66 deg).
    assert np.median(dist) < 1.5 * DEG and dist.max() < 5.0 * DEG


def test_reflection_fold_and_styles():
    x = np.array([-2.5, -1.0, -0.25, 0.0, 0.3, 1.0, 1.75, 2.0, 3.5])
    np.testing.assert_allclose(triangle_wave(x), [0.5, 1.0, 0.25, 0.0, 0.3, 1.0, 0.25, 0.0, 0.5])
    assert Exploration().style == "reflect"
    z = np.linspace(-3, 3, 7)[:, None] * np.ones(3)
    ex = Exploration()
    got = positions_from_latent(z, np.array(["reflect", "sweep", "dwell"]), np.zeros(3), ex)
    np.testing.assert_allclose(got[:, 0], triangle_wave(ex.reflect_gain * z[:, 0]))
    # Bools, as before the reflect style: True for a sweep, False for a dwell.
    np.testing.assert_array_equal(
        positions_from_latent(z[:, 1:], np.array([True, False]), np.zeros(2), ex), got[:, 1:]
    )
    with pytest.raises(ValueError, match="per-angle styles"):
        positions_from_latent(z, np.array(["reflect", "hold", "dwell"]), np.zeros(3), ex)
    with pytest.raises(ValueError, match="style"):
        Exploration(style="hold")
    with pytest.raises(ValueError, match="gains"):
        Exploration(reflect_gain=0.0)


def _occupancy_near_limits(style: str) -> np.ndarray:
    """Time per degree in the 5 deg next to each box limit of v0, v3..v6 / its mean over the range.

    Shape (5 angles, 2 ends, 5 degrees), the degree touching the limit first; clean angles of
    20 long seeded takes, both arms.
    """
    rom, ex = SyntheticROM(), Exploration(style=style)
    clean = np.concatenate(
        [
            c
            for seed in range(20)
            for c, _ in synthetic_arm_angles(
                rom, 6000, 60.0, side="both", seed=1000 + seed, exploration=ex
            ).values()
        ]
    )
    out = np.empty((5, 2, 5))
    for i, j in enumerate((0, 3, 4, 5, 6)):
        x = np.degrees(clean[:, j])
        lo, hi = np.degrees(rom.lower[j]), np.degrees(rom.upper[j])
        mean = len(x) / (hi - lo)
        out[i, 0] = np.histogram(x, bins=lo + np.arange(6.0))[0] / mean
        out[i, 1] = np.histogram(x, bins=hi - np.arange(6.0)[::-1])[0][::-1] / mean
    return out


def test_reflect_occupancy_is_uniform_up_to_the_limits():
    occ = _occupancy_near_limits("reflect")
    # No excess next to the limits: every degree gets its share of the time (sampling
    # noise of these takes a few %), the one touching the limit as much as the others.
    assert np.all(np.abs(occ - 1.0) < 0.15), occ
    assert np.all(np.abs(occ.mean(axis=(0, 1)) - 1.0) < 0.05), occ.mean(axis=(0, 1))
    # The sweeps, by contrast, linger at end range (arcsine density), the dwells more so.
    sweep, dwell = _occupancy_near_limits("sweep"), _occupancy_near_limits("dwell")
    assert np.all(sweep[..., 0] > 4.0) and np.all(sweep[..., 4] > 1.2)
    assert np.all(dwell[..., 0] > sweep[..., 0])


def test_reflect_reaches_each_limit_many_times():
    rom = SyntheticROM()
    for name in GEN.TAKES:
        for clean, _ in _sample_angles(name).values():
            lo, hi = (np.abs(a) for a in _limit_gaps_per_frame(rom, clean))
            for gap in (lo, hi):
                near = gap < 2.0 * DEG
                visits = np.count_nonzero(near[1:] & ~near[:-1], axis=0) + near[0]
                assert np.all(visits >= 4), (name, visits)


@pytest.mark.parametrize("sigma_deg", [1.0, 2.5])
def test_noise_has_the_true_sigma(sigma_deg):
    rom = SyntheticROM(sigma=sigma_deg * DEG)
    out = synthetic_arm_angles(rom, 4000, 120.0, side="both", seed=11)
    noise = np.concatenate([m - c for c, m in out.values()])
    assert np.std(noise) == pytest.approx(rom.sigma, rel=0.02)
    assert abs(np.mean(noise)) < 0.02 * rom.sigma
    np.testing.assert_allclose(np.std(noise, axis=0), rom.sigma, rtol=0.05)
    lag = np.corrcoef(noise[1:4000, 0], noise[:3999, 0])[0, 1]
    assert abs(lag) < 0.05  # i.i.d. over frames


def test_committed_samples_match_their_generator(tmp_path):
    written = GEN.main(tmp_path)
    assert len(written) == 2 * len(GEN.TAKES)
    for p in written:  # by value: the last printed digit may differ between numpy versions
        if p.suffix == ".bvh":
            assert_takes_match(p, SAMPLES / p.name, GEN.PRECISION)
        else:
            assert_json_close(json.loads(p.read_text()), json.loads((SAMPLES / p.name).read_text()))
    total = sum(p.stat().st_size for p in SAMPLES.iterdir() if p.is_file())
    assert total < 3_000_000
    rom, truth = read_truth(SAMPLES / "synth_arm_a.truth.json")
    assert rom.equals(SyntheticROM()) and truth["bvh"]["file"] == "synth_arm_a.bvh"
    for name in GEN.TAKES:
        ex = read_truth(SAMPLES / f"{name}.truth.json")[1]["exploration"]
        assert Exploration.from_dict(ex) == Exploration(style="reflect")
