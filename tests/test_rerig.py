"""Rig invariance on real takes: a take re-expressed on another rig measures the same arm.

`tests/rerig.py` moves every joint of a real take to the same world positions on a
different rig (bone-aligned rest pose, random rest rotations, twist joints, renamed
joints, another unit and rotation order), written to BVH and read back. The arm's 7
angles and swivel angle must not change. Frames: every 10th of each take, after the
take's own rest pose (all rotations zero) prepended as frame 0, in the original and
(re-expressed) in the re-rigged take, so a rig whose rest pose is not the original's
can calibrate on it.
"""

from __future__ import annotations

import functools
import warnings

import numpy as np
import pytest
from conftest import shared
from rerig import rerig, with_rest_frame

from romkit.arm.ik import REFERENCE_AXIS, SINGULAR_AXIS, swivel_reference
from romkit.arm.take import (
    arm_angles_from_motion,
    arm_rig_from_motion,
    arm_trajectory_from_motion,
)
from romkit.io.kinematics import forward_kinematics
from romkit.io.reader import read_motion
from romkit.posture.swivel_predict import recorded_swivel
from romkit.skeleton.arms import find_arm

#: Every take in ../shared/mocap with two arms (the edge-case clips are byte variants of
#: ``base_20f.bvh``; ``two_roots.bvh`` has two bodies, the other fixtures no arms).
ARM_TAKES = (
    "cmu/01_01.bvh",
    "cmu/01_01.amc",
    "cmu/11_01.amc",
    "cmu/12_01_walk.bvh",
    "cmu/subject01/01_02.amc",
    "cmu/subject01/01_03.amc",
    "cmu/subject01/01_04.amc",
    "cmu/subject01/01_05.amc",
    "cmu/subject01/01_06.amc",
    "cmu/subject03/03_01.amc",
    "cmu/subject03/03_02.amc",
    "cmu/subject03/03_03.amc",
    "cmu/subject03/03_04.amc",
    "edgecases/base_20f.bvh",
    "fixtures/bvh_test1.bvh",
    "fixtures/bvh_test2.bvh",
    "fixtures/bvh_test3.bvh",
    "fixtures/standard_skeleton.bvh",
    "iclone/001_01.bvh",
    "mixamo/freebvh_mixamo.bvh",
    "mixamo/mocapbank.bvh",
    "optitrack/louise.bvh",
    "optitrack/milad.bvh",
    "optitrack/walk.bvh",
)
#: The CC rig's hand joints, where `rerig` puts its twist joints.
CC_WRISTS = ("CC_Base_L_Hand", "CC_Base_R_Hand")
STRIDE = 10
SIDES = ("left", "right")

VARIANTS = {
    "unit-order": dict(unit="inch", order="random"),
    "renamed": dict(rename=True, unit="mm", order="XZY"),
    "leaf-twist": dict(leaf_twist=True, order="YZX"),
    "roll-in-chain": dict(roll=True),
    "rest-rotations": dict(rest_rotations=True, unit="inch"),
    "bone-aligned": dict(bone_aligned=True, order="ZYX"),
    "all": dict(
        rest_rotations=True,
        bone_aligned=True,
        roll=True,
        leaf_twist=True,
        rename=True,
        unit="inch",
        order="random",
    ),
}
#: Takes whose left and right romkit tells apart by name only (the characters face -Z):
#: with every joint renamed, their arms are given by an explicit mapping.
NEEDS_MAPPING = ("fixtures/bvh_test1.bvh", "fixtures/standard_skeleton.bvh")
#: The elbow closer than this (metres) to the shoulder-wrist axis: phi is undefined (a
#: straight arm; in the opening T-pose of cmu/subject03/03_02.amc the elbow is 2e-16 m
#: off the axis, so phi there is rounding noise and jumps by up to 173 deg).
UNDEFINED_RADIUS = 1e-9


def wrap(a: np.ndarray) -> np.ndarray:
    return np.mod(a + np.pi, 2 * np.pi) - np.pi


@functools.cache
def _take(rel: str):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # frame-count and unit notes of some files
        return read_motion(shared(rel))


@functools.cache
def _sample(rel: str):
    return with_rest_frame(_take(rel)[::STRIDE])


def _rerig(rel: str, variant: str, tmp_path):
    wrists = CC_WRISTS if rel.startswith("iclone/") else None
    return rerig(_sample(rel), tmp_path / "rerig.bvh", wrists=wrists, **VARIANTS[variant])


@pytest.mark.parametrize("rel", ARM_TAKES)
def test_rerigged_take_moves_every_joint_the_same(rel, tmp_path):
    m = _sample(rel)
    r = _rerig(rel, "all", tmp_path)
    assert r.motion.unit == "inch" and r.motion.skeleton.n_joints == m.skeleton.n_joints + 4
    assert not set(r.motion.skeleton.names) & set(m.skeleton.names)  # all renamed
    a, b = forward_kinematics(m), forward_kinematics(r.motion)
    idx = [r.motion.skeleton.index(r.names[name]) for name in m.skeleton.names]
    np.testing.assert_allclose(b.positions[:, idx], a.positions, atol=1e-6, rtol=0)
    # each joint's world frame is the original's turned by its constant rest rotation
    rel_rot = np.swapaxes(a.rotations, -1, -2) @ b.rotations[:, idx]
    np.testing.assert_allclose(rel_rot, np.broadcast_to(r.rest, rel_rot.shape), atol=1e-6)
    # ... which is not the identity: the rig really differs
    assert np.min(np.linalg.norm(r.rest - np.eye(3), axis=(1, 2))) > 1e-3
    # bone-aligned: every joint's longest child bone (in the original) now runs along +Y
    t0 = m.skeleton.offsets
    for j in range(m.skeleton.n_joints):
        offs = [t0[c] for c in m.skeleton.children(j)]
        offs += list(m.skeleton.end_site_offsets[m.skeleton.end_site_parents == j])
        main = max(offs, key=np.linalg.norm, default=np.zeros(3))
        if np.linalg.norm(main) > 1e-9:
            d = r.rest[j].T @ main / np.linalg.norm(main)
            np.testing.assert_allclose(d, [0.0, 1.0, 0.0], atol=1e-9)


#: One take per rig family and format (CMU BVH and ASF/AMC of two subjects, the edge-case
#: base, a -Z-facing fixture, Character Creator, two Mixamo and an OptiTrack rig): each
#: single change is tested on these, and the "all" variant (every change at once) on
#: every take in `ARM_TAKES`. This keeps the suite within its time budget.
FAMILY_TAKES = (
    "cmu/01_01.bvh",
    "cmu/01_01.amc",
    "cmu/subject03/03_02.amc",
    "edgecases/base_20f.bvh",
    "fixtures/bvh_test1.bvh",
    "iclone/001_01.bvh",
    "mixamo/freebvh_mixamo.bvh",
    "mixamo/mocapbank.bvh",
    "optitrack/louise.bvh",
)


def _cases() -> list:
    return [
        pytest.param(rel, variant, id=f"{rel}-{variant}")
        for rel in ARM_TAKES
        for variant in VARIANTS
        if variant == "all" or rel in FAMILY_TAKES
    ]


def _relative(motion, side: str, rig) -> np.ndarray:
    """Upper arm, forearm and hand rotations relative to the thorax, (n_frames, 3, 3, 3)."""
    traj = arm_trajectory_from_motion(motion, side, rig=rig)
    return np.swapaxes(traj.thorax, -1, -2)[:, None] @ traj.segments


@functools.cache
def _measured(rel: str, side: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    m = _sample(rel)
    rig = arm_rig_from_motion(m, side)
    rec = recorded_swivel(m, side, rig=rig)
    return arm_angles_from_motion(m, side, rig=rig), rec.phi, rec.radius, _relative(m, side, rig)


@pytest.mark.parametrize(("rel", "variant"), _cases())
def test_rerigged_take_has_the_same_arm_angles_and_swivel(rel, variant, tmp_path):
    r = _rerig(rel, variant, tmp_path)
    sk = _sample(rel).skeleton
    for side in SIDES:
        v, phi, radius, rel_rot = _measured(rel, side)
        if VARIANTS[variant].get("rename") and rel in NEEDS_MAPPING:
            # Both arms mapped (a rig file's content): the thorax uses both shoulders.
            mapping = {}
            for s in SIDES:
                names = find_arm(sk, s).names(sk)
                mapping[s] = {role: r.names[n] for role, n in names.items() if n is not None}
            rig_r = arm_rig_from_motion(r.motion, side, rig=mapping)
        else:
            rig_r = arm_rig_from_motion(r.motion, side)
        v_r = arm_angles_from_motion(r.motion, side, rig=rig_r)
        phi_r = recorded_swivel(r.motion, side, rig=rig_r).phi
        # The segment rotations (relative to the thorax) agree everywhere; the angles
        # too, except within 0.06 deg of the shoulder's gimbal lock (cos v1 = 0, the
        # humerus along the thorax's lateral axis, as in a T-pose), where only v0 -+ v2
        # is defined.
        np.testing.assert_allclose(_relative(r.motion, side, rig_r), rel_rot, atol=1e-6)
        free = np.abs(np.cos(v[:, 1])) > 1e-3
        np.testing.assert_allclose(wrap(v_r - v)[free], 0.0, atol=1e-6, err_msg=side)
        # phi is undefined with the elbow on the shoulder-wrist axis (straight arm, the
        # rest frame): compare where the elbow is over 1 cm off it (error ~ 1e-10 m / r)
        off = radius > 0.01
        np.testing.assert_allclose(wrap(phi_r - phi)[off], 0.0, atol=1e-6, err_msg=side)


def _phi_step_bound(arm, elbow, wrist):
    """Largest swivel change between consecutive frames that the arm's motion explains.

    With ``n`` the unit shoulder-wrist axis, ``e`` the elbow (shoulder at the origin),
    ``a = e . n``, ``r = |e - a n|`` the circle's radius and ``p`` the elbow's unit offset
    from the axis, ``phi = atan2(p . w, p . u)`` changes by

        dphi = dp . (n x p) - du . w,   dp . (n x p) = (de . (n x p) - a dn . (n x p)) / r

    so ``|dphi| <= |de_perp| / r + (|a| / r + tan(theta / 2)) |dn|``: the elbow's
    displacement perpendicular to the axis over the radius, plus the axis rotation's
    share (the circle's plane tilting, ``|a| / r``, and the reference turning about the
    axis, at most ``tan(theta / 2)`` per radian, ``theta`` the axis's angle from
    `REFERENCE_AXIS`; pinned in test_arm_ik). For a finite step the worse of the two
    frames' ``r``, ``|a|`` and ``theta`` is used.
    """
    e, w = arm.points_to_side(elbow), arm.points_to_side(wrist)
    n = w / np.linalg.norm(w, axis=-1, keepdims=True)
    a = np.sum(e * n, axis=-1)
    r = np.linalg.norm(e - a[:, None] * n, axis=-1)
    de = np.diff(e, axis=0)
    de_perp = np.linalg.norm(de - np.sum(de * n[:-1], axis=-1)[:, None] * n[:-1], axis=-1)
    dn = np.arccos(np.clip(np.sum(n[1:] * n[:-1], axis=-1), -1.0, 1.0))
    r_min = np.minimum(r[1:], r[:-1])
    a_max = np.maximum(np.abs(a[1:]), np.abs(a[:-1]))
    theta = np.arccos(np.clip(np.minimum(n[1:] @ REFERENCE_AXIS, n[:-1] @ REFERENCE_AXIS), -1, 1))
    return de_perp / r_min + (a_max / r_min + np.tan(theta / 2)) * dn


@pytest.mark.parametrize("rel", ARM_TAKES)
def test_swivel_has_no_jump_the_elbow_motion_does_not_explain(rel):
    # Every consecutive pair of frames of the whole take. The first-order bound holds to
    # within 2% for the second-order terms of a finite step (measured: at most 0.998 of
    # it over all these takes, the old blended reference up to 6.3 times it) and 1e-9 rad
    # for rounding where nothing moves. Pairs with the elbow on the axis (within
    # `UNDEFINED_RADIUS`: phi undefined) are left out.
    m = _take(rel)
    for side in SIDES:
        rec = recorded_swivel(m, side)
        jump = np.abs(wrap(np.diff(rec.phi)))
        bound = _phi_step_bound(rec.arm, rec.elbow, rec.pose.position)
        # the reference's singular axis is far from every recorded arm (min 69.8 deg)
        n = rec.arm.points_to_side(rec.pose.position)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        assert np.degrees(np.arccos(np.max(n @ SINGULAR_AXIS))) > 60.0, side
        defined = np.minimum(rec.radius[1:], rec.radius[:-1]) > UNDEFINED_RADIUS
        assert jump.size == 0 or defined.mean() > 0.5, side
        bad = np.flatnonzero((jump > 1.02 * bound + 1e-9) & defined)
        assert bad.size == 0, (
            f"{side}: phi jumps {np.degrees(jump[bad[:3]])} deg at frames {bad[:3]}, "
            f"motion explains {np.degrees(bound[bad[:3]])} deg"
        )


#: The same arm landmarks in the three versions of CMU 01_01 (hips, shoulder, elbow, wrist).
THREE_RIGS = {
    "cmu/01_01.bvh": ("Hips", "{S}Arm", "{S}ForeArm", "{S}Hand", ("Left", "Right")),
    "cmu/01_01.amc": ("root", "{s}humerus", "{s}radius", "{s}wrist", ("l", "r")),
    "iclone/001_01.bvh": (
        "CC_Base_Hip",
        "CC_Base_{S}_Upperarm",
        "CC_Base_{S}_Forearm",
        "CC_Base_{S}_Hand",
        ("L", "R"),
    ),
}


def _landmark_swivel(rel: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """phi and circle radius of both arms, with a thorax frame from the landmarks alone.

    Left from the right to the left shoulder, up from the hips to the shoulders' midpoint
    (orthogonalised): the same construction on every rig, so only the motion and the
    swivel reference matter.
    """
    m = _take(rel)
    root, sh, el, wr, tags = THREE_RIGS[rel]
    p = forward_kinematics(m, rotations=False).positions

    def at(fmt: str, tag: str) -> np.ndarray:
        return p[:, m.skeleton.index(fmt.replace("{S}", tag).replace("{s}", tag))]

    left = at(sh, tags[0]) - at(sh, tags[1])
    up = (at(sh, tags[0]) + at(sh, tags[1])) / 2 - at(root, "")
    x = left / np.linalg.norm(left, axis=-1, keepdims=True)
    y = up - np.sum(up * x, axis=-1, keepdims=True) * x
    y /= np.linalg.norm(y, axis=-1, keepdims=True)
    thorax = np.stack([x, y, np.cross(x, y)], axis=-1)
    out = {}
    for side, tag, sign in (("left", tags[0], 1.0), ("right", tags[1], -1.0)):
        s = at(sh, tag)

        def side_frame(q: np.ndarray, s: np.ndarray = s, sign: float = sign) -> np.ndarray:
            return np.einsum("fji,fj->fi", thorax, q - s) * np.array([sign, 1.0, 1.0])

        e, w = side_frame(at(el, tag)), side_frame(at(wr, tag))
        u, v = swivel_reference(w)
        n = w / np.linalg.norm(w, axis=-1, keepdims=True)
        radius = np.linalg.norm(e - np.sum(e * n, axis=-1, keepdims=True) * n, axis=-1)
        out[side] = (np.arctan2(np.sum(e * v, -1), np.sum(e * u, -1)), radius)
    return out


@pytest.mark.parametrize(
    ("a", "b"), [("cmu/01_01.bvh", "cmu/01_01.amc"), ("cmu/01_01.bvh", "iclone/001_01.bvh")]
)
def test_swivel_agrees_across_rigs_of_one_motion(a, b):
    # Frame alignment (SOURCES.md): BVH frame 0 is an inserted T-pose, so AMC frame j is
    # BVH frame j + 1; the 60 fps CC frame i is BVH frame 2 i + 1. The landmarks differ a
    # little between rigs (the shoulder-wrist axes by a median 0.8 deg BVH-AMC, 4 deg
    # BVH-CC). Measured: median 0.5 / 2.9 deg, largest 1.7 / 13 deg; the old blended
    # reference disagreed by up to 15 / 51 deg near the hanging arm.
    pa, pb = _landmark_swivel(a), _landmark_swivel(b)
    n_b = len(pb["left"][0])
    ia = np.arange(1, n_b + 1) if b.endswith(".amc") else 2 * np.arange(n_b) + 1
    ib = np.arange(n_b)
    keep_b = ia < len(pa["left"][0])
    ia, ib = ia[keep_b], ib[keep_b]
    median_max, largest_max = (1.0, 3.0) if b.endswith(".amc") else (3.0, 15.0)
    for side in SIDES:
        (phi_a, r_a), (phi_b, r_b) = pa[side], pb[side]
        off = (r_a[ia] > 0.05) & (r_b[ib] > 0.05)  # elbow well off the axis
        d = np.degrees(np.abs(wrap(phi_a[ia] - phi_b[ib])))[off]
        assert off.mean() > 0.5
        assert np.median(d) <= median_max and d.max() <= largest_max, (side, np.median(d), d.max())
