"""result.bvh poses a skeleton's finger joints from the hand model (shared takes)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from conftest import shared

from romkit.arm.model import ArmModel
from romkit.arm.take import arm_chains_from_motion
from romkit.cli import main
from romkit.io import read_bvh
from romkit.io.reader import read_motion
from romkit.scene import load_scene, solve_scene
from romkit.skeleton import find_arm, forward_kinematics
from romkit.skeleton.hands import find_fingers

FINGERED = ["optitrack/milad.bvh", "mixamo/freebvh_mixamo.bvh", "iclone/001_01.bvh"]
NAMES = {"thumb": "thumb", "index": "index", "middle": "middle", "ring": "ring",
         "little": "pinky"}  # fmt: skip


def _read(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_motion(path)


def _arm_or_skip(motion, side):
    """The arm chain, found on the take's calibration pose (bone-aligned rigs too)."""
    chains, errors = arm_chains_from_motion(motion)
    assert side in chains, errors
    return chains[side]


@pytest.mark.parametrize("rel", FINGERED[:2])
def test_finger_chains_are_found_by_structure(rel):
    """Chains found from structure and rest positions only; the names confirm them."""
    m = _read(shared(rel))
    for side in ("left", "right"):
        chains = find_fingers(m.skeleton, find_arm(m.skeleton, side).wrist)
        assert [c.digit for c in chains] == ["thumb", "index", "middle", "ring", "little"]
        for c in chains:
            names = [m.skeleton.names[j].lower() for j in c.joints]
            assert all(NAMES[c.digit] in n and side in n for n in names), names
            assert [int(n[-1]) for n in names] == [1, 2, 3]


def test_no_fingers_no_chains():
    m = _read(shared("cmu/01_01.bvh"))
    assert find_fingers(m.skeleton, find_arm(m.skeleton, "right").wrist) is None


def _scene(tmp_path, take):
    """A glass in front of the right hand, grasped on the subject's right side."""
    m = _read(take)
    _arm_or_skip(m, "right")
    arm = ArmModel.from_skeleton(m, "right", 0)
    c = arm.shoulder + arm.thorax @ np.array([0.0, -0.25, 0.35])
    right = -arm.thorax[:, 0]
    angle = np.degrees(np.arctan2(right[0], right[2])) % 360
    path = tmp_path / "scene.yaml"
    path.write_text(f"""units: m
body: {{skeleton: {take}, frame: 0, arm: right}}
objects:
  - {{name: glass, shape: cylinder, position: {c.tolist()}, radius: 0.035, height: 0.12}}
grasp: {{object: glass, type: PoS, point: {{surface: {{height: 0.0, angle: {angle:.3f}}}}}}}
output: {{directory: {tmp_path}}}
""")
    return path


CC_FINGERS = pytest.mark.xfail(
    strict=True,
    reason=(
        "find_fingers works on the rest pose, which on the bone-aligned CC rig has every "
        "digit along one axis: no finger chains found, so result.bvh leaves the CC fingers "
        "unposed (needs the calibration pose; issue 10/14 follow-up)"
    ),
)


@pytest.mark.parametrize("rel", [*FINGERED[:2], pytest.param(FINGERED[2], marks=CC_FINGERS)])
def test_result_bvh_poses_the_fingers(rel, tmp_path, capsys):
    take = shared(rel)
    scene = _scene(tmp_path, take)
    assert main(["grasp", str(scene), "-q"]) == 0
    res = json.loads((tmp_path / "result.json").read_text())
    out = read_bvh(tmp_path / "result.bvh")
    sk = out.skeleton
    arm = _arm_or_skip(_read(take), "right")  # result.bvh keeps the take's skeleton
    chains = find_fingers(sk, arm.hand_joint)
    # The hand model's digit points at the winning pose, world frame (independently of
    # result.bvh: from the solver's result).
    sol = solve_scene(load_scene(scene))
    r = sol.best
    assert r.angles == pytest.approx(np.radians(list(res["winner"]["angles_deg"].values())))
    pts = r.extra["hand"].forward(np.asarray(r.hand.finger_angles)[r.best]).points
    pts = pts @ r.poses.rotation[r.best].T + r.poses.position[r.best]
    pose = forward_kinematics(out, end_sites=True)
    P, ES = pose.positions[-1], pose.end_sites[-1]
    es_of = {int(p): k for k, p in enumerate(sk.end_site_parents)}
    worst = 0.0
    for c, digit in zip(chains, pts, strict=True):
        for k, j in enumerate(c.joints):
            kids = [x for x in range(sk.n_joints) if sk.parents[x] == j]
            bone = (P[kids[0]] if kids else ES[es_of[j]]) - P[j]
            seg = digit[k + 1] - digit[k]
            cos = bone @ seg / np.linalg.norm(bone) / np.linalg.norm(seg)
            worst = max(worst, float(np.degrees(np.arccos(min(1.0, cos)))))
    assert worst < 0.01  # degrees; the file keeps 6 decimals of each angle
    # The first frame keeps the take's finger rotations (same quaternion up to sign).
    base = _read(take)[0]
    for c in chains:
        dots = np.abs(
            np.sum(
                out.quaternions[0, list(c.joints)] * base.quaternions[0, list(c.joints)], axis=-1
            )
        )
        np.testing.assert_allclose(dots, 1.0, atol=1e-9)
    # romkit reads it back.
    capsys.readouterr()
    assert main(["info", str(tmp_path / "result.bvh"), "--json"]) == 0
    assert set(json.loads(capsys.readouterr().out)[0]["arms"]) >= {"right"}
    assert main(["score", str(tmp_path / "result.bvh"), "--side", "right", "--json"]) == 0
