"""Hand model proportions and frames, grasp types, palm placement, finger closing."""

from __future__ import annotations

import numpy as np
import pytest

from romkit.grasp.closing import close_hand
from romkit.grasp.grasp_types import (
    GRASP_TYPES,
    check_suitability,
    primitive_size,
    wrist_in_grasp_frame,
)
from romkit.grasp.hand import HAND_JOINT_NAMES, SEGMENT_NAMES, HandModel, couple_dip_angles
from romkit.grasp.hand_data import BUCHHOLZ_1992
from romkit.grasp.primitives import Box, Capsule, Cylinder, Sphere

# Buchholz, Armstrong & Goldstein (1992): segment length / hand length
TABLE = {
    "thumb": (0.251, 0.196, 0.158),
    "index": (0.374, 0.265, 0.143, 0.097),
    "middle": (0.373, 0.277, 0.170, 0.108),
    "ring": (0.336, 0.259, 0.165, 0.107),
    "little": (0.295, 0.206, 0.117, 0.093),
}


def test_proportions_match_buchholz_1992():
    assert BUCHHOLZ_1992 == TABLE
    h = HandModel(0.2)
    lengths = h.segment_lengths / 0.2
    np.testing.assert_allclose(lengths[0], TABLE["thumb"])
    cmc, mcp = h.metacarpals
    for i, d in enumerate(("index", "middle", "ring", "little")):
        np.testing.assert_allclose(lengths[i + 1], TABLE[d][1:])
        assert np.linalg.norm(mcp[i] - cmc[i]) / 0.2 == pytest.approx(TABLE[d][0])
    # the middle finger's chain plus the carpus is the hand length: the extended middle
    # fingertip is one hand length distal to the wrist
    tip = h.fingertips(h.angles())[2]
    assert -tip[1] == pytest.approx(0.2, rel=2e-3)
    # thumb metacarpal: thumb CMC to MCP
    pose = h.forward(h.angles())
    assert np.linalg.norm(pose.points[0, 1] - pose.points[0, 0]) == pytest.approx(0.251 * 0.2)


def test_hand_length_from_stature():
    assert HandModel.from_stature(1.75).length == pytest.approx(0.108 * 1.75)
    with pytest.raises(ValueError, match="Expected `stature` to be a positive number"):
        HandModel.from_stature(-1.7)


def test_hand_frame_convention():
    h = HandModel()
    pose = h.forward(h.angles())
    # zero posture: digits point distally (-y), index radial (+z) of the little finger
    assert np.all(pose.points[:, 3, 1] < pose.points[:, 0, 1])
    assert pose.points[1, 0, 2] > pose.points[4, 0, 2]
    assert pose.points[0, 3, 2] > pose.points[1, 3, 2]  # the thumb is radial
    np.testing.assert_allclose(h.palm_normal, [-1, 0, 0])
    # flexion turns the fingers towards the palm side (-x for a left hand)
    fist = h.angles({f"{d}_pip_flexion": 1.2 for d in ("index", "middle", "ring", "little")})
    assert np.all(h.forward(fist).points[1:, 3, 0] < -0.02)
    # palmar abduction takes the thumb off the palm plane towards the palm side
    abd = h.forward(h.angles({"thumb_cmc_abduction": 1.0})).points[0, 3]
    assert abd[0] < -0.05
    # the right hand mirrors x
    r = HandModel(side="right")
    pr = r.forward(fist)
    np.testing.assert_allclose(pr.points, h.forward(fist).points * [-1, 1, 1])
    np.testing.assert_allclose(r.palm_normal, [1, 0, 0])
    for Rm in pr.rotations.reshape(-1, 3, 3):
        assert np.linalg.det(Rm) == pytest.approx(1.0)


def test_forward_and_segments_are_vectorised():
    h = HandModel()
    rng = np.random.default_rng(0)
    lo, hi = h.limits
    a = rng.uniform(lo, hi, size=(4, 3, 20))
    pose = h.forward(a)
    assert pose.points.shape == (4, 3, 5, 4, 3)
    assert pose.rotations.shape == (4, 3, 5, 3, 3, 3)
    np.testing.assert_allclose(pose.points[2, 1], h.forward(a[2, 1]).points)
    seg = h.segments(a)
    assert seg.start.shape == seg.end.shape == (4, 3, 19, 3)
    assert seg.radius.shape == (19,) and seg.names == SEGMENT_NAMES
    lengths = np.linalg.norm(seg.end - seg.start, axis=-1)[..., :15]
    np.testing.assert_allclose(lengths, np.broadcast_to(h.segment_lengths.ravel(), (4, 3, 15)))
    with pytest.raises(ValueError, match=r"Expected `angles` to have shape \(\.\.\., 20\)"):
        h.forward(np.zeros(7))


def test_forward_is_the_product_of_each_digits_rotations():
    """Against the chain built joint by joint: base frame, abduction about x, the thumb's
    conjunct twist about y, then each flexion about z, each bone along the new -y."""
    from romkit.arm.angles import rotation_x, rotation_y, rotation_z
    from romkit.grasp import hand_data as hd

    rng = np.random.default_rng(4)
    for side in ("left", "right"):
        h = HandModel.from_stature(1.68, side=side)
        lo, hi = h.limits
        a = rng.uniform(lo - 0.3, hi + 0.3, size=(50, 20))  # beyond the limits too
        pose = h.forward(a)
        base_p, base_R, lengths = h._geo[0], h._geo[1], h._geo[2]
        m = h.mirror
        for d, digit in enumerate(hd.DIGITS):
            q = a[:, 4 * d : 4 * d + 4]
            R = base_R[d] @ rotation_x(hd.ABDUCTION_SIGN[digit] * q[:, 0])
            if d == 0:
                R = R @ rotation_y(hd.THUMB_CONJUNCT_ROTATION * q[:, 0])
            p = np.broadcast_to(base_p[d], (50, 3))
            np.testing.assert_allclose(pose.points[:, d, 0], p * m, atol=1e-15)
            for k in range(3):
                R = R @ rotation_z(-q[:, k + 1])
                p = p - R[:, :, 1] * lengths[d, k]
                np.testing.assert_allclose(pose.points[:, d, k + 1], p * m, atol=1e-15)
                np.testing.assert_allclose(
                    pose.rotations[:, d, k], R * m[:, None] * m[None, :], atol=1e-15
                )
        np.testing.assert_array_equal(h.fingertips(a), pose.points[:, :, 3])


def test_dip_coupling_and_angle_names():
    h = HandModel()
    a = h.angles({"index_pip_flexion": 0.9}, couple_dip=True)
    assert a[HAND_JOINT_NAMES.index("index_dip_flexion")] == pytest.approx(0.6)
    np.testing.assert_allclose(couple_dip_angles(a), a)
    with pytest.raises(ValueError, match="Expected a joint name"):
        h.angles({"index_knuckle": 0.1})


@pytest.mark.parametrize("name", list(GRASP_TYPES))
def test_wrist_in_grasp_frame_is_a_pose(name):
    gt = GRASP_TYPES[name]
    for side in ("left", "right"):
        R, p = wrist_in_grasp_frame(gt, HandModel(side=side), 0.02)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        assert p.shape == (3,) and np.all(np.isfinite(p))


def test_power_grasp_palm_placement():
    gt = GRASP_TYPES["PoS"]
    h = HandModel()
    R, p = wrist_in_grasp_frame(gt, h, 0.03)
    np.testing.assert_allclose(R @ h.palm_normal, [0, 0, -1])  # the palm faces into the object
    np.testing.assert_allclose(R @ [0, -1, 0], [0, 1, 0])  # fingers along +Y
    np.testing.assert_allclose(R @ [0, 0, 1], [1, 0, 0])  # thumb side +X
    np.testing.assert_allclose(p + R @ h.palm_centre, [0, -0.1 * h.length, 0], atol=1e-15)
    assert p[2] > 0  # the wrist is above the surface
    r = HandModel(side="right")
    Rr, pr = wrist_in_grasp_frame(gt, r, 0.03)
    np.testing.assert_allclose(Rr @ r.palm_normal, [0, 0, -1])
    # Mirrored through the grasp frame's X-Z plane: the fingers run round the other way
    # (-Y) and the thumb stays on the +X side (up a vertical mug for both hands).
    np.testing.assert_allclose(Rr @ [0, -1, 0], [0, -1, 0], atol=1e-15)
    np.testing.assert_allclose(Rr @ [0, 0, 1], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(pr, p * [1, -1, 1])


def test_unsuitable_type_raises():
    with pytest.raises(ValueError, match=r"'Lat' does not suit a 'sphere'"):
        check_suitability(GRASP_TYPES["Lat"], "sphere")
    check_suitability(GRASP_TYPES["PoS"], "cylinder")
    with pytest.raises(ValueError, match="primitive kind"):
        check_suitability(GRASP_TYPES["PoS"], "cone")


def _closed(name, prim, side="left", size=None):
    h = HandModel(side=side)
    gt = GRASP_TYPES[name]
    check_suitability(gt, prim.kind)
    size = primitive_size(prim, [0, 0, 1]) if size is None else size
    R, p = wrist_in_grasp_frame(gt, h, size)
    return h, gt, close_hand(h, gt, prim, R, p)


# grasp frame = world frame: the grasp point at the origin, the surface normal +Z
CASES = [
    ("PoS", Cylinder([0, 0, -0.025], [1, 0, 0], 0.025, 0.15)),
    ("PoS", Sphere([0, 0, -0.03], 0.03)),
    ("PoS", Capsule([0, 0, -0.02], [1, 0, 0], 0.02, 0.12)),
    ("PE", Box([0, 0, -0.02], np.eye(3), [0.06, 0.02, 0.02])),
    ("PMF", Box([0, 0, -0.03], np.eye(3), [0.06, 0.03, 0.03])),
    ("PoH", Cylinder([0, 0, -0.015], [1, 0, 0], 0.015, 0.15)),
    ("PoI", Cylinder([0, 0, -0.02], [1, 0, 0], 0.02, 0.15)),
    ("CMF", Sphere([0, 0, -0.035], 0.035)),
    ("Tip", Sphere([0, 0, -0.012], 0.012)),
    ("Tpd", Capsule([0, 0, -0.01], [1, 0, 0], 0.01, 0.05)),
    ("Lat", Box([0, 0, -0.002], np.eye(3), [0.04, 0.04, 0.002])),
]


@pytest.mark.parametrize(("name", "prim"), CASES, ids=[f"{n}-{p.kind}" for n, p in CASES])
def test_closing_touches_without_penetration(name, prim):
    h, gt, res = _closed(name, prim)
    assert res.complete
    assert res.penetration <= 1e-3
    for seg in gt.touching:
        if seg == "palm":
            assert np.min(np.abs(res.distances[15:])) <= 1e-3
        else:
            assert abs(res.distances[SEGMENT_NAMES.index(seg)]) <= 1e-3
    # contacts are on the surface, joint angles within limits
    assert np.all(np.abs(prim.signed_distance(res.contacts)) < 1e-9)
    lo, hi = h.limits
    assert np.all(res.finger_angles >= lo - 1e-12) and np.all(res.finger_angles <= hi + 1e-12)


def test_pos_on_cylinder_wraps_every_phalanx():
    cyl = Cylinder([0, 0, -0.025], [1, 0, 0], 0.025, 0.15)
    _, _, res = _closed("PoS", cyl)
    for d in ("index", "middle", "ring", "little"):
        for s in ("proximal", "middle", "distal"):
            dist = res.distances[SEGMENT_NAMES.index(f"{d}_{s}")]
            assert 0 <= dist <= 1e-3
    assert np.max(np.abs(res.distances[15:])) <= 1e-9  # the palm lies on the surface
    assert res.penetration <= 1e-3


def test_right_hand_mirrors_the_left():
    cyl = Cylinder([0, 0, -0.025], [1, 0, 0], 0.025, 0.15)  # symmetric under x -> -x
    _, _, left = _closed("PoS", cyl)
    _, _, right = _closed("PoS", cyl, side="right")
    np.testing.assert_allclose(right.finger_angles, left.finger_angles, atol=1e-9)
    np.testing.assert_allclose(right.distances, left.distances, atol=1e-9)


def test_closing_is_vectorised_over_candidates():
    from romkit.arm.angles import rotation_y, rotation_z

    h = HandModel()
    gt = GRASP_TYPES["PoS"]
    cyl = Cylinder([0, 0, -0.025], [1, 0, 0], 0.025, 0.15)
    R, p = wrist_in_grasp_frame(gt, h, 0.025)
    ang = np.radians([-30.0, 0.0, 45.0])
    rots = np.concatenate([rotation_z(ang), rotation_y(ang[:1])])
    Rw, pw = rots @ R, np.einsum("nij,j->ni", rots, p)
    batch = close_hand(h, gt, cyl, Rw, pw)
    assert batch.finger_angles.shape == (4, 20) and batch.contacts.shape == (4, 19, 3)
    for i in range(4):
        one = close_hand(h, gt, cyl, Rw[i], pw[i])
        np.testing.assert_allclose(batch.finger_angles[i], one.finger_angles, atol=1e-12)
        assert batch.complete[i] == one.complete
