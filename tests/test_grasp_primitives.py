"""Grasp primitives: exact signed distances, projections, surface coordinates, contacts."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from romkit.grasp.contact import segment_distance, segment_signed_distance
from romkit.grasp.primitives import Box, Capsule, Cylinder, Sphere, primitive_from_dict

BOX_R = Rotation.from_euler("xyz", [20, -35, 50], degrees=True).as_matrix()
SHAPES = {
    "sphere": Sphere([0.1, 1.0, -0.2], 0.04),
    "cylinder": Cylinder([0.0, 0.9, 0.1], [0.3, 1.0, -0.2], 0.03, 0.12),
    "box": Box([0.2, 1.1, 0.0], BOX_R, [0.02, 0.05, 0.035]),
    "capsule": Capsule([-0.1, 1.0, 0.05], [1.0, 0.2, 0.4], 0.025, 0.09),
}


def _surface_samples(shape, n=120):
    """Dense points on the surface via surface_point (metres apart: ~1 mm)."""
    pts = []
    if shape.kind == "sphere":
        for p in np.linspace(0, np.pi, n):
            for a in np.linspace(-np.pi, np.pi, 2 * n):
                pts.append(shape.surface_point(polar=p, azimuth=a)[0])
    elif shape.kind == "cylinder":
        for a in np.linspace(-np.pi, np.pi, 2 * n):
            for h in np.linspace(-shape.height / 2, shape.height / 2, n):
                pts.append(shape.surface_point(height=h, angle=a)[0])
            for cap in ("top", "bottom"):
                for f in np.linspace(0, 1, n // 4):
                    pts.append(shape.surface_point(cap=cap, radius_fraction=f, angle=a)[0])
    elif shape.kind == "capsule":
        half = shape.length / 2 + shape.radius
        for a in np.linspace(-np.pi, np.pi, 2 * n):
            for t in np.linspace(-half, half, 2 * n):
                pts.append(shape.surface_point(t=t, angle=a)[0])
    else:
        for face in ("+x", "-x", "+y", "-y", "+z", "-z"):
            k = "xyz".index(face[1])
            hu, hv = shape.half_extents[(k + 1) % 3], shape.half_extents[(k + 2) % 3]
            for u in np.linspace(-hu, hu, n // 2):
                for v in np.linspace(-hv, hv, n // 2):
                    pts.append(shape.surface_point(face=face, u=u, v=v)[0])
    return np.array(pts)


def test_closed_forms():
    s = Sphere([0, 0, 0], 0.05)
    assert s.signed_distance([0.0, 0.1, 0.0]) == pytest.approx(0.05)
    assert s.signed_distance([0.0, 0.0, 0.01]) == pytest.approx(-0.04)
    c = Cylinder([0, 0, 0], [0, 1, 0], 0.03, 0.1)
    assert c.signed_distance([0.05, 0.0, 0.0]) == pytest.approx(0.02)  # side
    assert c.signed_distance([0.0, 0.08, 0.01]) == pytest.approx(0.03)  # cap
    assert c.signed_distance([0.06, 0.09, 0.0]) == pytest.approx(np.hypot(0.03, 0.04))  # rim
    assert c.signed_distance([0.0, 0.045, 0.0]) == pytest.approx(-0.005)  # inside, near cap
    assert c.signed_distance([0.025, 0.0, 0.0]) == pytest.approx(-0.005)  # inside, near side
    b = Box([0, 0, 0], np.eye(3), [0.01, 0.02, 0.03])
    assert b.signed_distance([0.02, 0.0, 0.0]) == pytest.approx(0.01)
    assert b.signed_distance([0.02, 0.03, 0.04]) == pytest.approx(np.sqrt(3) * 0.01)
    assert b.signed_distance([0.0, 0.0, 0.0]) == pytest.approx(-0.01)
    k = Capsule([0, 0, 0], [0, 0, 1], 0.02, 0.1)
    assert k.signed_distance([0.0, 0.0, 0.09]) == pytest.approx(0.02)  # beyond an end
    assert k.signed_distance([0.05, 0.0, 0.03]) == pytest.approx(0.03)
    assert k.signed_distance([0.0, 0.0, 0.0]) == pytest.approx(-0.02)


@pytest.mark.parametrize("kind", list(SHAPES))
def test_distance_against_dense_sampling(kind):
    shape = SHAPES[kind]
    surf = _surface_samples(shape)
    rng = np.random.default_rng(1)
    pts = shape.center + rng.normal(scale=0.06, size=(60, 3))
    d = shape.signed_distance(pts)
    dense = np.min(np.linalg.norm(pts[:, None] - surf[None], axis=-1), axis=1)
    # the samples lie on the surface, so they are never nearer than the exact distance
    assert np.all(dense >= np.abs(d) - 1e-12)
    assert np.all(dense - np.abs(d) < 2e-3)  # sampling resolution
    assert np.array_equal(d < 0, np.sign(d) < 0)


points3 = st.lists(st.floats(-0.15, 0.15), min_size=3, max_size=3)

#: Rounding of one coordinate: the points lie up to ~1.3 m from the origin, so each carries
#: an error of eps * 1.3 m (2.9e-16 m); a projection is a few dozen operations on them.
ROUNDING = 64 * np.finfo(float).eps * 1.3  # 1.8e-14 m


def _tolerance(shape, p) -> float:
    """What the arithmetic allows for a projection of `p` (metres).

    A point at distance ``delta`` from a round shape's centre (sphere) or axis (cylinder,
    capsule), where every direction is nearest, has its radial direction known to
    ``ROUNDING / delta`` only, which moves the projection by up to ``radius`` times that:
    the problem itself is ill-conditioned there, whatever the code. Elsewhere (a box, or
    points away from the axis) the tolerance is `ROUNDING`.
    """
    d = np.asarray(p, float) - shape.center
    if shape.kind in ("cylinder", "capsule"):
        d = d - (d @ shape.axis) * shape.axis
    elif shape.kind != "sphere":
        return ROUNDING
    return ROUNDING * (1.0 + shape.radius / max(float(np.linalg.norm(d)), 1e-300))


@settings(max_examples=200, deadline=None)
@given(kind=st.sampled_from(list(SHAPES)), off=points3)
def test_closest_point_properties(kind, off):
    shape = SHAPES[kind]
    p = shape.center + np.array(off)
    tol = _tolerance(shape, p)
    d = float(shape.signed_distance(p))
    q, n = shape.project(p)
    assert abs(float(shape.signed_distance(q))) <= tol
    assert np.linalg.norm(p - q) == pytest.approx(abs(d), abs=tol)
    assert np.linalg.norm(n) == pytest.approx(1.0)
    np.testing.assert_allclose(q + d * n, p, atol=tol)
    # a point just outside along the normal projects back onto q
    q2, _ = shape.project(q + 1e-3 * n)
    np.testing.assert_allclose(q2, q, atol=1e-9)


@pytest.mark.parametrize(
    ("kind", "coords"),
    [
        ("sphere", {"polar": 0.7, "azimuth": -2.0}),
        ("cylinder", {"height": 0.02, "angle": 1.1}),
        ("cylinder", {"cap": "top", "radius_fraction": 0.5, "angle": -0.4}),
        ("cylinder", {"cap": "bottom", "radius_fraction": 0.8, "angle": 2.5}),
        ("box", {"face": "-y", "u": 0.01, "v": -0.015}),
        ("box", {"face": "+z", "u": -0.01, "v": 0.03}),
        ("capsule", {"t": 0.03, "angle": 0.5}),
        ("capsule", {"t": -0.06, "angle": -1.5}),  # on a hemispherical cap
    ],
)
def test_surface_point_round_trip(kind, coords):
    shape = SHAPES[kind]
    q, n = shape.surface_point(**coords)
    assert abs(float(shape.signed_distance(q))) < 1e-12
    q2, n2 = shape.project(q + 0.004 * n)
    np.testing.assert_allclose(q2, q, atol=1e-12)
    np.testing.assert_allclose(n2, n, atol=1e-9)
    back = shape.surface_coordinates(q + 0.004 * n)
    for k, v in coords.items():
        assert back[k] == (v if isinstance(v, str) else pytest.approx(v, abs=1e-9))


def test_angle_reference_convention():
    c = Cylinder([0, 0, 0], [0, 1, 0], 0.05, 0.2)  # vertical: angle 0 faces +Z, 90 deg +X
    np.testing.assert_allclose(c.surface_point(angle=0.0)[1], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(c.surface_point(angle=np.pi / 2)[1], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(Sphere([0, 0, 0], 1.0).surface_point(0.0)[1], [0, 1, 0])
    k = Capsule([0, 0, 0], [0, 1, 0], 0.05, 0.2, reference=[1, 0, 0])
    np.testing.assert_allclose(k.surface_point(angle=0.0)[1], [1, 0, 0], atol=1e-15)


@pytest.mark.parametrize("kind", list(SHAPES))
def test_to_dict_round_trip(kind):
    shape = SHAPES[kind]
    again = primitive_from_dict(shape.to_dict())
    pts = np.random.default_rng(2).normal(scale=0.1, size=(20, 3)) + shape.center
    np.testing.assert_allclose(again.signed_distance(pts), shape.signed_distance(pts))
    d1, d2 = again.to_dict(), shape.to_dict()
    assert d1.keys() == d2.keys() and d1["kind"] == d2["kind"]
    for k in d1:
        if k != "kind":
            np.testing.assert_allclose(d1[k], d2[k], rtol=0, atol=1e-15)


def test_validation_messages():
    with pytest.raises(ValueError, match=r"Expected `radius` to be a positive number, got -0.02"):
        Sphere([0, 0, 0], -0.02)
    with pytest.raises(ValueError, match=r"Expected `center` to have shape \(3,\), got \(2,\)"):
        Sphere([0, 0], 0.02)
    with pytest.raises(ValueError, match=r"Expected `points` to have shape \(\.\.\., 3\)"):
        SHAPES["sphere"].signed_distance([1.0, 2.0])
    with pytest.raises(ValueError, match="non-zero direction"):
        Cylinder([0, 0, 0], [0, 0, 0], 0.02, 0.1)
    with pytest.raises(ValueError, match="proper rotation"):
        Box([0, 0, 0], np.diag([1.0, 1.0, -1.0]), [0.01, 0.01, 0.01])
    with pytest.raises(ValueError, match="Expected `height` to be within"):
        SHAPES["cylinder"].surface_point(height=0.5)
    with pytest.raises(ValueError, match="Expected `face`"):
        SHAPES["box"].surface_point(face="+w")
    with pytest.raises(ValueError, match="Expected `kind`"):
        primitive_from_dict({"kind": "cone"})


@pytest.mark.parametrize("kind", list(SHAPES))
def test_segment_distance_against_dense_sampling(kind):
    shape = SHAPES[kind]
    rng = np.random.default_rng(3)
    a = shape.center + rng.normal(scale=0.07, size=(40, 3))
    b = a + rng.normal(scale=0.05, size=(40, 3))
    d, on_seg, on_surf = segment_distance(shape, a, b, 0.008)
    t = np.linspace(0, 1, 4001)
    dense = shape.signed_distance(a[:, None] + t[:, None] * (b - a)[:, None]).min(axis=1) - 0.008
    assert np.all(d <= dense + 1e-12)
    assert np.all(dense - d <= 2 * np.linalg.norm(b - a, axis=-1) / 4000 + 1e-12)  # grid step
    np.testing.assert_allclose(shape.signed_distance(on_seg) - 0.008, d, atol=1e-15)
    assert np.all(np.abs(shape.signed_distance(on_surf)) < 1e-12)
    # the distance-only evaluation (finger closing's) is the same number, in any shape
    only = segment_signed_distance(shape, a.reshape(4, 10, 3), b.reshape(4, 10, 3), 0.008)
    assert only.shape == (4, 10)
    np.testing.assert_array_equal(only.ravel(), d)
