"""Finger closing with closed-form distances gives the old iterative routine's contacts.

The reference is the previous implementation, kept here: the segment-primitive distance
minimised by 17 four-fold refinements of 9 samples (to 6e-11 of a segment length) and
32 bisections per joint. Both close the hand for the wrist poses the example scenes'
solver tries; contacts agree within 0.1 mm (in fact nanometres) wherever the closest
point is unique.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import romkit.grasp.closing as closing
from romkit.grasp import pipeline
from romkit.grasp.contact import segment_distance
from romkit.grasp.primitives import Box, Cylinder
from romkit.scene.model import load_scene
from romkit.scene.solve import solve_scene

SCENES = Path(__file__).resolve().parents[1] / "mocap_samples" / "scenes"


def _old_parameter(primitive, start, end, iterations=17):
    """The previous refinement: 9 samples, bracket shrunk 4-fold per iteration."""
    if primitive.kind in ("sphere", "capsule"):  # closed form then as now
        from romkit.grasp.contact import closest_segment_parameter

        return closest_segment_parameter(primitive, start, end)
    d = end - start
    lo = np.zeros(start.shape[:-1])
    width = 1.0
    k = np.arange(9) / 8
    for _ in range(iterations):
        t = lo[..., None] + width * k
        f = primitive.signed_distance(start[..., None, :] + t[..., None] * d[..., None, :])
        i = np.argmin(f, axis=-1)
        lo = np.clip(lo + width * (i - 1) / 8, 0.0, 1.0)
        width = 2.0 * width / 8
        lo = np.minimum(lo, 1.0 - width)
    t = np.clip(lo[..., None] + width * np.array([0.0, 0.5, 1.0]), 0.0, 1.0)
    f = primitive.signed_distance(start[..., None, :] + t[..., None] * d[..., None, :])
    return np.take_along_axis(t, np.argmin(f, axis=-1)[..., None], -1)[..., 0]


def _old_segment_distance(primitive, start, end, radius):
    start, end = np.broadcast_arrays(start, end)
    t = _old_parameter(primitive, start, end)
    on_segment = start + t[..., None] * (end - start)
    dist = primitive.signed_distance(on_segment) - np.asarray(radius, dtype=float)
    return dist, on_segment, primitive.closest_point(on_segment)


def _scene_calls(name):
    """The (hand, type, primitive, R, p) that solving a scene passes to close_hand."""
    calls = []
    real = pipeline.close_hand

    def spy(hand, grasp_type, primitive, R, p, *args, **kwargs):
        calls.append((hand, grasp_type, primitive, np.asarray(R), np.asarray(p)))
        return real(hand, grasp_type, primitive, R, p, *args, **kwargs)

    with pytest.MonkeyPatch.context() as mp, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mp.setattr(pipeline, "close_hand", spy)
        solve_scene(load_scene(SCENES / f"{name}.yaml"))
    return calls


@pytest.mark.parametrize("name", ["mug", "box_edge", "ball", "pen"])
def test_contacts_match_the_iterative_routine(name, monkeypatch):
    hand, grasp_type, prim, R, p = _scene_calls(name)[0]
    R, p = R.reshape(-1, 3, 3)[:10], p.reshape(-1, 3)[:10]  # 10 candidates: fast enough
    new = closing.close_hand(hand, grasp_type, prim, R, p)
    monkeypatch.setattr(closing, "segment_distance", _old_segment_distance)
    monkeypatch.setattr(closing, "segment_signed_distance", lambda *a: _old_segment_distance(*a)[0])
    old = closing.close_hand(hand, grasp_type, prim, R, p, bisections=32)
    np.testing.assert_allclose(new.finger_angles, old.finger_angles, atol=1e-5)
    np.testing.assert_allclose(new.distances, old.distances, atol=1e-6)
    assert np.array_equal(new.touching, old.touching)
    assert np.array_equal(new.complete, old.complete)
    np.testing.assert_allclose(new.penetration, old.penetration, atol=1e-6)
    # the contact point is unique for a segment outside the object that is not parallel
    # to a cylinder's axis (along the axis every point of it is as close)
    seg = hand.segments(new.finger_angles)
    s = p[:, None] + np.einsum("nij,nkj->nki", R, seg.start)
    e = p[:, None] + np.einsum("nij,nkj->nki", R, seg.end)
    u = (e - s) / np.linalg.norm(e - s, axis=-1, keepdims=True)
    flat = (
        np.abs(u @ prim.axis) > 1 - 1e-9 if prim.kind == "cylinder" else np.zeros(u.shape[:2], bool)
    )
    unique = (old.distances >= 0) & ~flat
    assert unique[old.touching].sum() >= 10  # the comparison covers real contacts
    gap = np.linalg.norm(new.contacts - old.contacts, axis=-1)
    assert gap[unique].max() < 1e-4


@pytest.mark.parametrize(
    "shape",
    [
        Cylinder([0.1, 0.9, 0.2], [0.3, 1.0, 0.1], 0.04, 0.1),
        Cylinder([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], 0.035, 0.1),
        # a proper rotation (det +1) from the QR of a seeded random matrix
        Box(
            [0.1, 0.9, 0.2],
            np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))[0],
            [0.03, 0.05, 0.02],
        ),
    ],
    ids=["cylinder", "cylinder-y", "box"],
)
def test_closed_form_distance_is_the_minimum(shape):
    """Against dense sampling (4001 points) of 400 random segments near the shape,
    many of them near a rim or edge: never above the sampled minimum (by more than
    1e-8 m: the rim's Newton steps) and never below it by more than a grid step."""
    rng = np.random.default_rng(0)
    a = shape.center + rng.normal(scale=0.05, size=(400, 3))
    b = a + rng.normal(scale=0.03, size=(400, 3))
    d, on_seg, _ = segment_distance(shape, a, b, 0.0)
    t = np.linspace(0.0, 1.0, 4001)
    dense = np.concatenate([
        shape.signed_distance(a[i : i + 250, None] + t[:, None] * (b - a)[i : i + 250, None])
        .min(axis=1)
        for i in range(0, 400, 250)
    ])  # fmt: skip
    step = np.linalg.norm(b - a, axis=-1) / 4000
    assert np.all(d <= dense + 1e-8)
    assert np.all(dense - d <= step + 1e-12)
    np.testing.assert_allclose(shape.signed_distance(on_seg), d, atol=1e-15)


def test_illinois_refines_brackets_to_the_closed_form_root():
    # f(x) = cos x - 0.5 on brackets of several widths around pi/3 (and one kinked f)
    good = np.array([0.0, 0.9, 1.0, 0.2])
    bad = np.array([1.5, 1.2, 1.1, 2.0])
    f = lambda x: np.cos(x) - 0.5  # noqa: E731
    g, b = closing._illinois(f, good, bad, f(good), f(bad), 8)
    assert np.all(f(g) > 0) and np.all(f(b) <= 0)  # still brackets
    np.testing.assert_allclose(g, np.pi / 3, atol=1e-9)
    kink = lambda x: np.minimum(np.cos(x) - 0.5, 1.2 - x)  # noqa: E731  root 1.0472 (cos)
    g, b = closing._illinois(kink, good, bad, kink(good), kink(bad), 12)
    np.testing.assert_allclose(g, np.pi / 3, atol=1e-6)
    # where the secant is undefined (an infinite end) the step is a bisection
    g, b = closing._illinois(f, np.array([0.0]), np.array([2.0]), np.array([np.inf]),
                             f(np.array([2.0])), 1)  # fmt: skip
    assert g[0] == 1.0 or b[0] == 1.0
