"""Arm-chain detection on every file with arms, and explicit mappings."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SAMPLES, shared

from romkit.io import read_bvh
from romkit.skeleton import Skeleton, find_arm, find_arms

# file -> left arm (clavicle, shoulder, elbow, wrist); right is the same with Right.
EXPECTED = {
    # CMU: LeftShoulder is the clavicle, LeftArm the humerus.
    "cmu/01_01.bvh": ("LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"),
    "cmu/12_01_walk.bvh": ("LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"),
    "optitrack/walk.bvh": ("LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"),
    # OptiTrack Arena: LeftShoulder is the humerus.
    "optitrack/louise.bvh": ("LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist"),
    "optitrack/milad.bvh": ("LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"),
    "mixamo/freebvh_mixamo.bvh": tuple(
        "mixamorig:" + n for n in ("LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand")
    ),
    "mixamo/mocapbank.bvh": ("LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist"),
    "fixtures/bvh_test1.bvh": ("LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"),
    "fixtures/bvh_test2.bvh": ("LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist"),
    "fixtures/bvh_test3.bvh": ("LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"),
    "fixtures/standard_skeleton.bvh": ("LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"),
    "edgecases/spaces_in_joint_name.bvh": ("LeftShoulder", "Left Arm", "LeftForeArm", "LeftHand"),
}


@pytest.mark.parametrize("rel", sorted(EXPECTED))
def test_detected_arm_chains(rel):
    sk = read_bvh(shared(rel)).skeleton
    for side in ("left", "right"):
        arm = find_arm(sk, side)
        want = EXPECTED[rel]
        if side == "right":
            want = tuple(n.replace("Left Arm", "LeftArm").replace("Left", "Right") for n in want)
        got = tuple(sk.names[j] for j in (arm.clavicle, arm.shoulder, arm.elbow, arm.wrist))
        assert got == want
        assert arm.side == side
        # The chain is connected: clavicle -> shoulder -> elbow -> wrist.
        chain = sk.chain(arm.clavicle, arm.wrist)
        assert arm.shoulder in chain and arm.elbow in chain
        assert sk.parents[arm.clavicle] == arm.thorax


def test_sample_take_arms_and_sides():
    m = read_bvh(SAMPLES / "reach.bvh")
    sk = m.skeleton
    left, right = find_arm(sk, "left"), find_arm(sk, "right")
    assert sk.names[left.shoulder] == "LeftArm" and sk.names[right.wrist] == "RightHand"
    # In the sample (facing +Z), the left arm is on the +X side.
    from romkit.skeleton import rest_pose_positions

    p, _ = rest_pose_positions(sk)
    assert p[left.wrist, 0] > 0 > p[right.wrist, 0]


def test_two_roots_is_ambiguous_until_a_root_is_chosen():
    sk = read_bvh(shared("edgecases/two_roots.bvh")).skeleton
    with pytest.raises(ValueError, match=r"Ambiguous left arm: 2 candidates.*B_LeftArm"):
        find_arm(sk, "left")
    a = find_arm(sk, "left", root="Hips")
    assert sk.names[a.wrist] == "LeftHand"
    b = find_arm(sk, "left", root=int(sk.roots[1]))
    assert sk.names[b.wrist] == "B_LeftHand"


def test_no_arms_is_a_clear_error():
    sk = read_bvh(shared("fixtures/rotation_first_root.bvh")).skeleton
    assert find_arms(sk) == []
    with pytest.raises(ValueError, match=r"No left arm found.*rig file"):
        find_arm(sk, "left")
    with pytest.raises(ValueError, match="'left' or 'right'"):
        find_arm(sk, "up")


def test_explicit_mapping_wins_and_is_checked():
    sk = read_bvh(shared("cmu/01_01.bvh")).skeleton
    a = find_arm(
        sk, "left", mapping={"shoulder": "LeftArm", "elbow": "LeftForeArm", "wrist": "LeftHand"}
    )
    # Roles left out are taken from detection when the mapped arm is the detected one.
    assert (sk.names[a.clavicle], sk.names[a.thorax]) == ("LeftShoulder", "Spine1")
    assert sk.names[a.hand_joint] == "LeftFingerBase"
    with pytest.raises(ValueError, match="between the shoulder"):
        find_arm(
            sk,
            "left",
            mapping={"shoulder": "LeftArm", "elbow": "RightForeArm", "wrist": "LeftHand"},
        )
    with pytest.raises(ValueError, match=r"left\.elbow: no joint named 'LeftElbow'.*'LeftForeArm'"):
        find_arm(
            sk, "left", mapping={"shoulder": "LeftArm", "elbow": "LeftElbow", "wrist": "LeftHand"}
        )


def test_names_are_only_hints():
    # Rename every joint of the sample to opaque names: structure still finds both
    # arms, and the +X side is the left one.
    sk = read_bvh(SAMPLES / "reach.bvh").skeleton
    opaque = Skeleton(
        [f"j{i}" for i in range(sk.n_joints)],
        sk.parents,
        sk.offsets,
        sk.channels,
        sk.end_site_parents,
        sk.end_site_offsets,
    )
    for side in ("left", "right"):
        a, b = find_arm(sk, side), find_arm(opaque, side)
        assert (a.shoulder, a.elbow, a.wrist, a.clavicle) == (
            b.shoulder,
            b.elbow,
            b.wrist,
            b.clavicle,
        )
    # Misleading names do not fool it: call the humerus "Hand" on both sides.
    names = list(sk.names)
    for side in ("Left", "Right"):
        names[sk.index(f"{side}Arm")] = f"{side}UpperHand"
    misnamed = Skeleton(
        names, sk.parents, sk.offsets, sk.channels, sk.end_site_parents, sk.end_site_offsets
    )
    a = find_arm(misnamed, "left")
    assert misnamed.names[a.wrist] == "LeftHand"
    assert np.isfinite(a.shoulder)
