"""The per-frame stage of a fit in chunks of frames gives what one whole-take FK gives."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SAMPLES, shared

import romkit.rom.dataset as dataset
import romkit.rom.takes as takes
import romkit.skeleton.chunks as chunks
from romkit.io.bvh import read_bvh
from romkit.io.kinematics import forward_kinematics
from romkit.rom.dataset import samples_from_motion
from romkit.skeleton.chunks import pose_chunks


def test_pose_chunks_cover_the_take_with_its_fk():
    motion = read_bvh(SAMPLES / "reach.bvh")
    whole = forward_kinematics(motion)
    parts = list(pose_chunks(motion, chunk=7))
    assert [m.n_frames for m, _ in parts][:-1] == [7] * (len(parts) - 1)
    assert sum(m.n_frames for m, _ in parts) == motion.n_frames
    pos = np.concatenate([p.positions for _, p in parts])
    rot = np.concatenate([p.rotations for _, p in parts])
    np.testing.assert_allclose(pos, whole.positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(rot, whole.rotations, rtol=0, atol=1e-12)
    # a slice of frames of a pose is views of its arrays; frame indices give copies
    part = whole[2:9]
    assert np.shares_memory(part.rotations, whole.rotations)
    np.testing.assert_array_equal(part.positions, whole.positions[2:9])
    np.testing.assert_array_equal(whole[[4, 1]].rotations, whole.rotations[[4, 1]])
    # a given whole-take pose is used as it is; a short take is one chunk
    [(m, p)] = pose_chunks(motion, whole, chunk=7)
    assert m is motion and p is whole
    assert len(list(pose_chunks(motion, chunk=motion.n_frames))) == 1
    with pytest.raises(ValueError, match="`chunk` >= 1"):
        next(pose_chunks(motion, chunk=0))


@pytest.mark.parametrize("name", ["synth_arm_a.bvh", "reach.bvh", "cmu/01_01.bvh"])
def test_samples_in_chunks_equal_the_whole_take(monkeypatch, name):
    # cmu/01_01 has an inserted T-pose at frame 0 (dropped: the frames used are a slice)
    motion = read_bvh(shared(name) if "/" in name else SAMPLES / name)
    ref = samples_from_motion(motion)
    n = motion.n_frames
    monkeypatch.setattr(chunks, "FRAME_CHUNK", n // 5 + 1)
    monkeypatch.setattr(chunks, "SHARED_JOINTS", 1)  # no shared whole-take FK
    monkeypatch.setattr(takes, "_CHUNK", n // 3 + 1)
    got = samples_from_motion(motion)
    assert got.sources == ref.sources
    np.testing.assert_allclose(got.angles, ref.angles, rtol=0, atol=1e-10)
    for j, q in ref.joints.items():
        np.testing.assert_allclose(got.joints[j], q, rtol=0, atol=1e-10)


def test_a_fit_computes_one_fk_per_take(monkeypatch):
    # Every whole-take forward kinematics made while gathering a take's samples and its
    # swivel data (the fit's per-frame stage): one, shared by the calibration scan, the
    # rigs' twist fit, the angles, the joint rotations and the recorded swivel.
    import romkit.arm.take as arm_take
    import romkit.skeleton.calibration as calibration

    path = shared("cmu/01_01.bvh")
    sizes: list[int] = []
    for mod in (chunks, calibration, arm_take, dataset):
        fk = mod.forward_kinematics

        def counted(m, *args, _fk=fk, **kwargs):
            sizes.append(m.n_frames)
            return _fk(m, *args, **kwargs)

        monkeypatch.setattr(mod, "forward_kinematics", counted)
    got = dataset.samples_from_file(path, swivel=True)
    n = read_bvh(path).n_frames
    assert chunks.shares_one_fk(read_bvh(path))
    assert [s for s in sizes if s > 1] == [n], sizes  # single frames: the arm models
    assert got.swivel is not None and got.swivel[1].size > n  # both arms' swivel data


def test_a_long_take_fits_each_arms_rig_once(monkeypatch):
    # A take over the shared-FK budget, in chunks: the swivel data reuses the samples'
    # rigs and T-pose frames, so each arm's twist fit (two passes over the take) and the
    # T-pose scan run once; the result is the one-FK result.
    import romkit.arm.take as arm_take
    import romkit.rom.swivel_data as swivel_data

    path = shared("cmu/01_01.bvh")
    ref = dataset.samples_from_file(path, swivel=True)
    n = read_bvh(path).n_frames
    monkeypatch.setattr(chunks, "FRAME_CHUNK", n // 5 + 1)
    monkeypatch.setattr(chunks, "SHARED_JOINTS", 1)  # no shared whole-take FK
    calls = {"rig": 0, "tpose": 0}

    def counting(key, fn):
        def wrapped(*args, **kwargs):
            calls[key] += 1
            return fn(*args, **kwargs)

        return wrapped

    rig_fit = counting("rig", arm_take.arm_rig_from_motion)
    monkeypatch.setattr(arm_take, "arm_rig_from_motion", rig_fit)  # resolve_arm_rig's
    monkeypatch.setattr(dataset, "arm_rig_from_motion", rig_fit)
    tpose = counting("tpose", dataset.inserted_tpose_frames)
    monkeypatch.setattr(dataset, "inserted_tpose_frames", tpose)
    monkeypatch.setattr(swivel_data, "inserted_tpose_frames", tpose)
    got = dataset.samples_from_file(path, swivel=True)
    assert calls == {"rig": 2, "tpose": 1}  # both arms, one scan
    assert set(got.rigs) == {"left", "right"}
    np.testing.assert_allclose(got.angles, ref.angles, rtol=0, atol=1e-10)
    assert got.swivel is not None and ref.swivel is not None
    np.testing.assert_allclose(got.swivel[0], ref.swivel[0], rtol=0, atol=1e-10)
    np.testing.assert_allclose(got.swivel[1], ref.swivel[1], rtol=0, atol=1e-10)
