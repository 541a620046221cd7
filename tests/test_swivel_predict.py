"""Recorded swivel angles of takes and their prediction from the wrist pose."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SAMPLES, shared

from romkit.arm import NaturalnessCost, solve_ik
from romkit.io import read_bvh
from romkit.io.reader import read_motion
from romkit.posture.swivel_predict import (
    arms_by_gravity,
    physical_limits,
    predict_swivel,
    recorded_swivel,
    swivel_error_degrees,
    up_groups,
)
from romkit.rom import jarm_1995_limits

DISP = {"displacement": 1.0, "potential": 0.0, "discomfort": 0.0}


@pytest.fixture(scope="module")
def reach():
    return read_bvh(SAMPLES / "reach.bvh")


def test_swivel_error_wraps():
    e = swivel_error_degrees(np.radians([179.0, -10.0, 0.0]), np.radians([-179.0, 20.0, 0.0]))
    np.testing.assert_allclose(e, [2.0, 30.0, 0.0], atol=1e-9)


def test_physical_limits_hold_every_ik_posture(reach):
    rec = recorded_swivel(reach, "right")
    v = solve_ik(rec.arm, rec.pose, np.linspace(-np.pi, np.pi, 37)[:, None]).angles
    assert physical_limits().contains(v).all()


def test_recorded_swivel_reconstructs_the_elbow(reach):
    rec = recorded_swivel(reach, "right", np.arange(5, reach.n_frames, 3))
    assert rec.frames[0] == 5 and rec.phi.shape == rec.frames.shape
    ik = solve_ik(rec.arm, rec.pose, rec.phi)
    np.testing.assert_allclose(ik.elbow, rec.elbow, atol=1e-9)
    np.testing.assert_allclose(ik.angles, rec.angles, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(rec.up, axis=-1), 1.0)
    sub = rec.subset(rec.radius > np.median(rec.radius))
    assert 0 < sub.phi.size < rec.phi.size and (sub.radius > np.median(rec.radius)).all()


def test_up_groups_cover_every_frame_once():
    rng = np.random.default_rng(0)
    up = np.array([0.0, 1.0, 0.0]) + 0.3 * rng.standard_normal((200, 3))
    up /= np.linalg.norm(up, axis=-1, keepdims=True)
    groups = up_groups(up)
    idx = np.sort(np.concatenate([g for g, _ in groups]))
    np.testing.assert_array_equal(idx, np.arange(200))
    for g, u in groups:
        ang = np.degrees(np.arccos(np.clip(up[g] @ u, -1, 1)))
        assert ang.max() < 7.0


def test_predict_swivel_recovers_the_cost_minimum_it_was_built_from(reach):
    # Postures that minimise the displacement cost are predicted exactly.
    rec = recorded_swivel(reach, "right", np.arange(0, reach.n_frames, 10))
    lim = jarm_1995_limits()
    p = predict_swivel(rec, lambda arm: NaturalnessCost(arm, lim, DISP), lim)
    assert np.isfinite(p.phi).all() and not p.relaxed.any()
    # re-record the predicted postures, then predict them again
    again = predict_swivel(
        type(rec)(rec.arm, rec.frames, rec.pose, p.elbow, p.phi, rec.radius, rec.up, rec.angles),
        lambda arm: NaturalnessCost(arm, lim, DISP),
        lim,
    )
    assert swivel_error_degrees(again.phi, p.phi).max() < 1e-3
    ik = solve_ik(rec.arm, rec.pose, p.phi)
    np.testing.assert_allclose(ik.elbow, p.elbow, atol=1e-9)


def test_gravity_modes_give_arms_with_the_right_up(reach):
    rec = recorded_swivel(reach, "left", np.arange(0, reach.n_frames, 7))
    (_idx, arm), *_ = arms_by_gravity(rec, "thorax")
    np.testing.assert_allclose(arm.up, rec.arm.thorax[:, 1])
    pairs = arms_by_gravity(rec, "recorded")
    assert sum(i.size for i, _ in pairs) == rec.phi.size
    with pytest.raises(ValueError, match="gravity"):
        arms_by_gravity(rec, "sideways")


def test_infeasible_frames_are_searched_in_the_relaxed_box():
    # louise's wrist deviates radially beyond JARM's 25 deg on many frames
    m = read_motion(shared("optitrack/louise.bvh"))
    rec = recorded_swivel(m, "left", np.arange(0, m.n_frames, 25))
    lim = jarm_1995_limits()
    p = predict_swivel(rec, lambda arm: NaturalnessCost(arm, lim, DISP), lim)
    assert p.relaxed.any() and not p.relaxed.all()
    assert np.isfinite(p.phi).all()
