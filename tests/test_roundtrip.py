"""Round trips: BVH read/write/read, Euler/quaternion, and the sample generator."""

from __future__ import annotations

import importlib.util
import warnings

import numpy as np
import pytest
from conftest import SAMPLES, all_shared_bvh, assert_takes_match, shared
from scipy.spatial.transform import Rotation

from romkit.io import read_bvh, write_bvh
from romkit.io.bvh_write import euler_from_quat
from romkit.io.rotations import matrix_from_quat, quat_from_euler
from romkit.skeleton import forward_kinematics

BAD = {"edgecases/short_frame_line.bvh"}


def read_quiet(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_bvh(path)


@pytest.mark.parametrize("rel", [r for r in all_shared_bvh() if r not in BAD])
def test_read_write_read(tmp_path, rel):
    m = read_quiet(shared(rel))
    out = tmp_path / "out.bvh"
    write_bvh(m, out)
    m2 = read_bvh(out, strict=True)
    assert m2.skeleton.names == m.skeleton.names
    assert m2.skeleton.channels == m.skeleton.channels
    assert np.array_equal(m2.skeleton.parents, m.skeleton.parents)
    assert m2.frame_time == m.frame_time
    assert m2.unit == m.unit
    np.testing.assert_allclose(m2.skeleton.offsets, m.skeleton.offsets, atol=1e-9)
    p1 = forward_kinematics(m, end_sites=True)
    p2 = forward_kinematics(m2, end_sites=True)
    np.testing.assert_allclose(p2.positions, p1.positions, rtol=0, atol=1e-6)
    np.testing.assert_allclose(p2.end_sites, p1.end_sites, rtol=0, atol=1e-6)
    # Values: the same rotations and translations, and writing again gives the same text.
    ang = Rotation.from_quat(m.quaternions.reshape(-1, 4))
    ang2 = Rotation.from_quat(m2.quaternions.reshape(-1, 4))
    assert (ang.inv() * ang2).magnitude().max() < 1e-7
    np.testing.assert_allclose(m2.translations, m.translations, atol=1e-7)
    out2 = tmp_path / "out2.bvh"
    write_bvh(m2, out2)
    assert out2.read_text() == out.read_text()
    # Euler channels unwrapped across frames: no step above 180 degrees (CMU 01_01 had
    # 26 steps of ~360 before), while the rotations above are unchanged.
    rot = np.array([c.lower().endswith("rotation") for ch in m.skeleton.channels for c in ch])
    lines = out.read_text().splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("Frame Time"))
    values = np.loadtxt(lines[k + 1 :], ndmin=2)
    assert values.shape == (m.n_frames, rot.size)
    if m.n_frames > 1:
        assert np.abs(np.diff(values[:, rot], axis=0)).max() <= 180.0


def test_write_in_another_unit_and_slice(tmp_path):
    m = read_bvh(shared("optitrack/louise.bvh"))
    write_bvh(m[100:110], tmp_path / "m.bvh", unit="m")
    m2 = read_bvh(tmp_path / "m.bvh", unit="m")
    assert m2.n_frames == 10
    np.testing.assert_allclose(
        forward_kinematics(m2).positions, forward_kinematics(m[100:110]).positions, atol=1e-6
    )


def test_failed_write_leaves_the_old_file(tmp_path):
    m = read_bvh(SAMPLES / "reach.bvh")
    out = tmp_path / "keep.bvh"
    out.write_text("old")
    # A joint without rotation channels that is rotated cannot be written.
    sk = m.skeleton
    q = m.quaternions.copy()
    j = sk.index("Head")
    bad_sk = type(sk)(
        sk.names,
        sk.parents,
        sk.offsets,
        [() if k == j else c for k, c in enumerate(sk.channels)],
        sk.end_site_parents,
        sk.end_site_offsets,
    )
    q[:, j] = Rotation.from_euler("x", 30, degrees=True).as_quat()
    with pytest.raises(ValueError, match="'Head' has no rotation channels"):
        write_bvh(m.replace(skeleton=bad_sk, quaternions=q), out)
    assert out.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["keep.bvh"]


@pytest.mark.parametrize("order", ["ZXY", "XYZ", "ZYX", "YXZ", "XZY", "YZX"])
def test_euler_quaternion_round_trip(order):
    rng = np.random.default_rng(1)
    ang = rng.uniform([-179, -89, -179], [179, 89, 179], size=(2000, 3))
    q = quat_from_euler(ang, order, degrees=True)
    ref = Rotation.from_euler(order, ang, degrees=True)
    np.testing.assert_allclose(matrix_from_quat(q), ref.as_matrix(), atol=1e-14)
    np.testing.assert_allclose(euler_from_quat(q, order), ang, atol=1e-9)


@pytest.mark.parametrize("order", ["ZX", "Y", "XZ"])
def test_fewer_axes_round_trip_and_refusal(order):
    rng = np.random.default_rng(2)
    ang = rng.uniform(-80, 80, size=(100, len(order)))
    q = quat_from_euler(ang, order, degrees=True)
    np.testing.assert_allclose(euler_from_quat(q, order), ang, atol=1e-9)
    other = quat_from_euler(rng.uniform(-80, 80, (5, 3)), "XYZ", degrees=True)
    with pytest.raises(ValueError, match="need axes beyond"):
        euler_from_quat(other, order)


def test_sample_take_matches_its_generator(tmp_path):
    spec = importlib.util.spec_from_file_location("gen", SAMPLES / "generate_reach.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    out = gen.main(tmp_path / "reach.bvh")
    assert_takes_match(out, SAMPLES / "reach.bvh", 6)  # write_bvh's default decimals
    m = read_bvh(SAMPLES / "reach.bvh")
    truth = gen.angles_deg(m.times)["RightArm"]
    got = m.rotation("RightArm").as_euler("ZXY", degrees=True)
    np.testing.assert_allclose(got, truth, atol=1e-5)
