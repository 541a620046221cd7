"""Whole-take passes of a long take run in chunks of frames and give the whole-take results.

`FRAME_CHUNK` is set to a few hundred frames here, so real takes of a few thousand
frames take the chunked path of a take of 1e6 frames: the calibration scan, the
twist-joint detection, the recorded swivel angles and the swivel density's data.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import shared

import romkit.arm.take as arm_take
import romkit.skeleton.calibration as calibration
import romkit.skeleton.chunks as chunks
from romkit.io.bvh import read_bvh
from romkit.posture.swivel_predict import recorded_swivel
from romkit.rom.swivel_data import swivel_samples_from_motion
from romkit.skeleton.arm_detect import _Geometry
from romkit.skeleton.calibration import calibration_from_motion


def _small_chunks(monkeypatch, motion) -> tuple[int, list[int]]:
    """Chunks of a seventh of the take; the sizes of every whole-take FK call made."""
    chunk = motion.n_frames // 7 + 1
    monkeypatch.setattr(chunks, "FRAME_CHUNK", chunk)
    sizes: list[int] = []
    for mod in (chunks, calibration, arm_take):
        fk = mod.forward_kinematics

        def counted(m, *args, _fk=fk, **kwargs):
            sizes.append(m.n_frames)
            return _fk(m, *args, **kwargs)

        monkeypatch.setattr(mod, "forward_kinematics", counted)
    return chunk, sizes


@pytest.mark.parametrize("name", ["cmu/01_01.bvh", "iclone/001_01.bvh"])
def test_calibration_scan_in_chunks_finds_the_same_pose(monkeypatch, name):
    # cmu/01_01: the rest pose is a T-pose, the take's frames are scored against it;
    # iclone/001_01: a bone-aligned rest pose, the arms are found in probe frames and
    # a frame of the take is the calibration
    motion = read_bvh(shared(name))
    ref = calibration_from_motion(motion)
    chunk, sizes = _small_chunks(monkeypatch, motion)
    got = calibration_from_motion(motion)
    assert (got.frame, got.source) == (ref.frame, ref.source)
    assert (ref.source == "found") == (name.startswith("iclone"))
    np.testing.assert_allclose(got.positions, ref.positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.rotations, ref.rotations, rtol=0, atol=1e-12)
    # no FK over more than a chunk; a few passes over the take, not one per scoring
    assert sizes and max(sizes) <= chunk
    assert sum(sizes) <= 4 * motion.n_frames


def test_twist_detection_in_chunks_agrees(monkeypatch):
    motion = read_bvh(shared("cmu/01_01.bvh"))

    def twists() -> list[bool]:
        g = _Geometry(motion.skeleton, None, motion)
        return [g.is_twist(j, c[0], by_name=False) for j, c in enumerate(g.children) if c]

    ref = twists()
    assert any(ref) and not all(ref)  # both answers occur
    monkeypatch.setattr(chunks, "FRAME_CHUNK", 100)
    assert twists() == ref


def test_recorded_swivel_in_chunks_equals_the_whole_take(monkeypatch):
    motion = read_bvh(shared("cmu/01_01.bvh"))
    frames = np.r_[np.arange(1, motion.n_frames, 2), [5, 0]]  # any order, repeats
    ref = recorded_swivel(motion, "left", frames)
    chunk, sizes = _small_chunks(monkeypatch, motion)
    got = recorded_swivel(motion, "left", frames)
    assert max(sizes) <= chunk
    np.testing.assert_array_equal(got.frames, ref.frames)
    for a, b in [
        (got.pose.rotation, ref.pose.rotation),
        (got.pose.position, ref.pose.position),
        (got.elbow, ref.elbow),
        (got.phi, ref.phi),
        (got.radius, ref.radius),
        (got.up, ref.up),
        (got.angles, ref.angles),
        (got.arm.shoulder, ref.arm.shoulder),
        (got.arm.thorax, ref.arm.thorax),
    ]:
        assert a.shape == b.shape
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


def test_swivel_samples_in_chunks_with_one_calibration(monkeypatch):
    motion = read_bvh(shared("cmu/01_01.bvh"))
    X, phi = swivel_samples_from_motion(motion)
    assert X.shape == (phi.size, 12) and phi.size > motion.n_frames  # both arms
    chunk, sizes = _small_chunks(monkeypatch, motion)
    scans = []
    real_scan = calibration.find_calibration_frame
    monkeypatch.setattr(
        calibration,
        "find_calibration_frame",
        lambda *a, **k: scans.append(1) or real_scan(*a, **k),
    )
    cal = calibration_from_motion(motion)
    X2, phi2 = swivel_samples_from_motion(motion, calibration=cal)
    assert len(scans) == 1  # the calibration given is used for both arms
    assert max(sizes) <= chunk
    np.testing.assert_allclose(X2, X, rtol=0, atol=1e-12)
    np.testing.assert_allclose(phi2, phi, rtol=0, atol=1e-12)
