"""The arm measured right on every real rig: hand joint, calibration pose, rig files."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from conftest import SAMPLES, shared
from scipy.spatial.transform import Rotation

from romkit.arm.take import arm_angles_from_motion, arm_rig_from_motion
from romkit.cli import main
from romkit.io.kinematics import forward_kinematics, rest_pose_positions
from romkit.io.reader import read_motion
from romkit.posture.swivel_predict import recorded_swivel
from romkit.skeleton.calibration import calibration_from_motion, is_bone_aligned

DEG = np.pi / 180
CC = "iclone/001_01.bvh"
CC_RIG = """\
left: {shoulder: CC_Base_L_Upperarm, elbow: CC_Base_L_Forearm, wrist: CC_Base_L_Hand}
right: {shoulder: CC_Base_R_Upperarm, elbow: CC_Base_R_Forearm, wrist: CC_Base_R_Hand}
"""
ARM_FILES = [
    "cmu/01_01.bvh",
    "cmu/01_01.amc",
    "cmu/11_01.amc",
    "cmu/12_01_walk.bvh",
    CC,
    "optitrack/louise.bvh",
    "optitrack/milad.bvh",
    "optitrack/walk.bvh",
    "mixamo/freebvh_mixamo.bvh",
    "mixamo/mocapbank.bvh",
]


def _read(rel):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_motion(shared(rel))


@pytest.fixture(scope="module")
def three():
    """Angles (deg) and phi (rad) of CMU 01_01 in its three versions, frames aligned.

    Alignment (../shared/mocap/SOURCES.md): BVH frame 0 is an inserted T-pose, so
    original frame k is BVH frame k and ASF/AMC frame k - 1; iclone frame i is
    original frame 2i + 1 (its last frame repeated, so dropped here).
    """
    out = {}
    for rel in ("cmu/01_01.bvh", "cmu/01_01.amc", CC):
        m = _read(rel)
        out[rel] = {}
        for side in ("left", "right"):
            rig = arm_rig_from_motion(m, side)
            v = np.degrees(arm_angles_from_motion(m, side, rig=rig))
            phi = recorded_swivel(m, side, rig=rig).phi
            out[rel][side] = (v, phi)
    n = _read(CC).n_frames - 1
    k = 2 * np.arange(n) + 1  # original frames
    idx = {"cmu/01_01.bvh": k, "cmu/01_01.amc": k - 1, CC: np.arange(n)}
    return {
        rel: {s: (v[idx[rel]], p[idx[rel]]) for s, (v, p) in sides.items()}
        for rel, sides in out.items()
    }


def _wrap(d):
    return (d + 180.0) % 360.0 - 180.0


@pytest.mark.parametrize("rel", ["cmu/01_01.bvh", "cmu/01_01.amc"])
def test_cmu_wrists_move(three, rel):
    for side in ("left", "right"):
        v = three[rel][side][0]
        assert v[:, 5].std() > 2.0 and v[:, 6].std() > 2.0, side


def test_hand_joint_is_the_one_moving_the_hand():
    bvh = _read("cmu/01_01.bvh")
    rig = arm_rig_from_motion(bvh, "right")
    assert bvh.skeleton.names[rig.chain.hand_joint] == "RightFingerBase"
    amc = _read("cmu/01_01.amc")
    rig = arm_rig_from_motion(amc, "right")
    names = amc.skeleton.names
    assert (names[rig.chain.wrist], names[rig.chain.hand_joint]) == ("rwrist", "rhand")
    assert [names[t] for t in rig.chain.twists] == ["rwrist"]  # carries the forearm twist
    cc = _read(CC)
    rig = arm_rig_from_motion(cc, "left")
    twists = {cc.skeleton.names[t] for t in rig.chain.twists}
    assert twists == {"CC_Base_L_UpperarmTwist01", "CC_Base_L_ForearmTwist01"}  # leaves


def test_bone_aligned_rest_pose_uses_a_found_calibration_frame():
    cc = _read(CC)
    assert is_bone_aligned(cc.skeleton)
    assert not is_bone_aligned(_read("cmu/01_01.bvh").skeleton)
    cal = calibration_from_motion(cc)
    assert cal.source == "found" and cal.bone_aligned
    # Independent check of the found frame: both elbows nearly straight.
    p = cal.positions
    for s in "LR":
        parts = ("Upperarm", "Forearm", "Hand")
        sh, el, wr = (p[cc.skeleton.index(f"CC_Base_{s}_{n}")] for n in parts)
        u, f = el - sh, wr - el
        assert np.degrees(np.arccos(u @ f / np.linalg.norm(u) / np.linalg.norm(f))) < 20.0
    # At zero rotation the hands are above the head; at calibration the body stands.
    assert 1.4 < cal.height() < 2.0


#: The issue's bounds on the median difference from the BVH (deg): v0-v3, v4-v6, phi.
BOUNDS = np.array([2.0, 2.0, 2.0, 2.0, 8.0, 8.0, 8.0])
PHI_BOUND = 3.0
#: Components that miss their bound, measured (deg), with why (strict: a fix removes them).
KNOWN = {
    ("cmu/01_01.amc", "v0"): (
        "2.1 deg both arms: every joint's world rotation is the same in the BVH and the "
        "ASF/AMC (test_asf_and_bvh_differ_only_in_rest_offsets), but the BVH drops the "
        "thorax bone (Neck and LeftShoulder at OFFSET 0 0 0 under Spine1: its arm joints "
        "sit 11.66 cm lower, hips and spine coincide), so its pelvis-to-shoulders line "
        "leans 2.1 deg more and the thorax frames differ by 2.1 deg about the left axis"
    ),
    (CC, "v4"): (
        "23 / 9 deg (left / right), a near-constant offset (IQR +-4 deg): the CC hand's "
        "roll comes from its palm (index -> little knuckles) at calibration frame 465, "
        "the CMU hand's from its T-pose (thumb forward); the CC upper arms agree (v2 "
        "0.3 / 1.2 deg), so the two hand frames differ, not the motion"
    ),
    (CC, "phi"): (
        "4.3 / 5.7 deg, a near-constant offset: the CC joint centres are not CMU's (the "
        "shoulder-wrist axes differ by a median 4 deg, test_swivel_agrees_across_rigs_of_"
        "one_motion), and the thorax frames by 1.7 deg"
    ),
}


def _medians(three, rel: str, side: str) -> dict[str, float]:
    ref = three["cmu/01_01.bvh"][side]
    v, phi = three[rel][side]
    d = np.median(np.abs(_wrap(v - ref[0])), axis=0)
    out = {f"v{k}": float(d[k]) for k in range(7)}
    out["phi"] = float(np.degrees(np.median(np.abs(np.angle(np.exp(1j * (phi - ref[1])))))))
    return out


def _bound(comp: str) -> float:
    return PHI_BOUND if comp == "phi" else float(BOUNDS[int(comp[1])])


@pytest.mark.parametrize("rel", ["cmu/01_01.amc", CC])
def test_three_rigs_of_cmu_01_01_agree(three, rel):
    # The bounds on every component but the KNOWN ones (tested below).
    for side in ("left", "right"):
        for comp, d in _medians(three, rel, side).items():
            if (rel, comp) not in KNOWN:
                assert d <= _bound(comp), (rel, side, comp, d)


@pytest.mark.parametrize(
    ("rel", "comp"),
    [pytest.param(*k, marks=pytest.mark.xfail(reason=r, strict=True)) for k, r in KNOWN.items()],
)
def test_three_rigs_known_differences(three, rel, comp):
    for side in ("left", "right"):
        assert _medians(three, rel, side)[comp] <= _bound(comp), (rel, side, comp)


def test_asf_and_bvh_differ_only_in_rest_offsets():
    # The evidence for KNOWN[amc, v0]: the same world rotations, thorax frames 2.1 deg apart.
    bvh, amc = _read("cmu/01_01.bvh"), _read("cmu/01_01.amc")
    frames = np.arange(0, amc.n_frames, 50)
    pb, pa = forward_kinematics(bvh[frames + 1]), forward_kinematics(amc[frames])
    for jb, ja in (("Spine1", "thorax"), ("LeftArm", "lhumerus"), ("LeftFingerBase", "lhand")):
        Rb, Ra = pb.rotations[:, bvh.skeleton.index(jb)], pa.rotations[:, amc.skeleton.index(ja)]
        np.testing.assert_allclose(Rb, Ra, atol=1e-5)  # the BVH keeps 5 decimals
    tb = arm_rig_from_motion(bvh, "left", fit_twist=False).thorax_local
    ta = arm_rig_from_motion(amc, "left", fit_twist=False).thorax_local
    rotvec = Rotation.from_matrix(ta.T @ tb).as_rotvec(degrees=True)  # in thorax axes
    assert abs(abs(rotvec[0]) - 2.1) < 0.1 and np.hypot(*rotvec[1:]) < 0.3, rotvec


def test_thorax_frame_from_both_shoulders_and_the_spine():
    m = _read("cmu/01_01.bvh")
    joints, _ = rest_pose_positions(m.skeleton)
    rig = arm_rig_from_motion(m, "left", fit_twist=False)
    sh_l, sh_r = joints[m.skeleton.index("LeftArm")], joints[m.skeleton.index("RightArm")]
    left, spine = sh_l - sh_r, 0.5 * (sh_l + sh_r) - joints[0]
    t = rig.thorax_local  # rest rotations are the identity: this is the world frame
    np.testing.assert_allclose(t[:, 1], spine / np.linalg.norm(spine), atol=1e-12)
    # "left" lies in the plane of the spine and the shoulder line, towards the left shoulder.
    norm = np.linalg.norm(spine) * np.linalg.norm(left)
    assert abs(np.cross(spine, left) @ t[:, 0]) < 1e-12 * norm
    assert t[:, 0] @ left > 0.99 * np.linalg.norm(left)
    right = arm_rig_from_motion(m, "right", fit_twist=False)
    np.testing.assert_allclose(right.thorax_local, rig.thorax_local, atol=1e-12)


def test_info_works_on_every_arm_file(capsys):
    assert main(["info", *[str(shared(r)) for r in ARM_FILES]]) == 0
    out = capsys.readouterr().out
    assert "not found" not in out
    assert out.count("hand joint") == 2 * len(ARM_FILES)
    assert "calibration frame" in out and "T/A-pose found in the take" in out


def test_rig_file_on_info_score_fit_and_plot(tmp_path, capsys):
    rig = tmp_path / "cc.yaml"
    rig.write_text(CC_RIG)
    take = str(shared(CC))
    assert main(["info", take, "--rig", str(rig), "--rest-frame", "465"]) == 0
    out = capsys.readouterr().out
    assert "frame 465 (given" in out and "hand joint 'CC_Base_L_Hand'" in out
    assert main(["score", take, "--rig", str(rig), "--no-density"]) == 0
    model = tmp_path / "m.npz"
    args = ["fit", take, "-o", str(model), "--rig", str(rig), "--no-limits", "--quiet"]
    assert main(args) == 0 and model.is_file()
    png = tmp_path / "t.png"
    assert main(["plot", "take", take, "--rig", str(rig), "--frame", "10", "-o", str(png)]) == 0
    assert png.stat().st_size > 0


def test_wrong_joint_name_is_a_clear_error(tmp_path, capsys):
    rig = tmp_path / "bad.yaml"
    rig.write_text(CC_RIG.replace("CC_Base_R_Hand", "CC_Base_R_Hnad"))
    assert main(["info", str(shared(CC)), "--rig", str(rig)]) == 1
    err = capsys.readouterr().err
    assert "right.wrist" in err and "'CC_Base_R_Hnad'" in err and "'CC_Base_R_Hand'" in err
    assert str(rig) in err
    rig.write_text("left: {shoulder: A}\n")
    assert main(["score", str(shared(CC)), "--rig", str(rig)]) == 1
    assert "left: missing role(s) elbow, wrist" in capsys.readouterr().err


def test_score_fit_and_plot_work_on_every_arm_file(tmp_path, capsys):
    files = [str(shared(r)) for r in ARM_FILES]
    for f in files:
        assert main(["score", f, "--no-density"]) == 0, f
    model = tmp_path / "all.npz"
    assert main(["fit", *files, "-o", str(model), "--no-limits", "--quiet", "--jobs", "2"]) == 0
    out = capsys.readouterr().out
    assert "no left arm used" not in out and "no right arm used" not in out
    for k, f in enumerate(files[1::3]):  # the pictures are slow: every third file
        png = tmp_path / f"take{k}.png"
        assert main(["plot", "take", f, "--frame", "1", "-o", str(png)]) == 0, f
        assert png.stat().st_size > 0


def test_scene_skeleton_body_takes_a_rig_file(tmp_path):
    from romkit.arm.model import ArmModel
    from romkit.scene.model import load_scene
    from romkit.scene.solve import solve_scene

    rig = tmp_path / "reach.yaml"
    rig.write_text("right: {shoulder: RightArm, elbow: RightForeArm, wrist: RightHand}\n")
    src = (SAMPLES / "scenes" / "glass_skeleton.yaml").read_text()
    take = (SAMPLES / "reach.bvh").resolve()
    text = src.replace("../reach.bvh", str(take)).replace("  frame: 0", f"  frame: 0\n  rig: {rig}")
    scene_file = tmp_path / "scene.yaml"
    scene_file.write_text(text)
    scene = load_scene(scene_file)
    assert scene.body.rig == rig.resolve()
    m = _read_abs(take)
    with_rig = ArmModel.from_skeleton(m, "right", 0, rig=scene.body.rig)
    detected = ArmModel.from_skeleton(m, "right", 0)
    np.testing.assert_allclose(with_rig.shoulder, detected.shoulder, atol=1e-12)
    np.testing.assert_allclose(with_rig.lengths, detected.lengths, atol=1e-12)
    rig.write_text("right: {shoulder: RightArm, elbow: RightForeArm, wrist: RightHnd}\n")
    with pytest.raises(ValueError, match=r"right\.wrist: no joint named 'RightHnd'.*'RightHand'"):
        solve_scene(load_scene(scene_file))


def _read_abs(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_motion(path)


def test_hand_roll_comes_from_the_palm():
    # Mixamo calibrates on its rest pose (rotations identity): the hand frame's radial
    # axis (z, thumb side) is the little -> index finger base line across the hand axis,
    # the digits told apart here by name.
    m = _read("mixamo/freebvh_mixamo.bvh")
    rig = arm_rig_from_motion(m, "left", fit_twist=False)
    assert rig.calibration is not None and rig.calibration.source == "rest pose"
    joints = rig.calibration.positions
    hand = rig.chain.hand_joint
    across = (
        joints[m.skeleton.index("mixamorig:LeftHandIndex1")]
        - joints[m.skeleton.index("mixamorig:LeftHandPinky1")]
    )
    frame = rig.calibration.rotations[hand] @ rig.segment_local[2]
    y = frame[:, 1]  # the hand's long axis points along -y (distally)
    expect = across - (across @ y) * y
    np.testing.assert_allclose(frame[:, 2], expect / np.linalg.norm(expect), atol=1e-12)


def test_calibration_from_a_positions_only_pose():
    # The take's forward kinematics without rotations is enough: the calibration frame's
    # rotations are computed for that frame alone.
    cc = _read(CC)
    cal = calibration_from_motion(cc, pose=forward_kinematics(cc, rotations=False))
    ref = calibration_from_motion(cc)
    assert (cal.frame, cal.source) == (ref.frame, "found") == (465, "found")
    np.testing.assert_allclose(cal.rotations, ref.rotations, atol=1e-12)
    np.testing.assert_allclose(cal.positions, ref.positions, atol=1e-12)


def test_synth_on_a_real_skeleton_with_a_rig_file(tmp_path, capsys):
    from romkit.synth import read_truth, synthetic_arm_angles

    rig = tmp_path / "cc.yaml"
    rig.write_text(CC_RIG)
    out = tmp_path / "cc_synth.bvh"
    args = ["synth", str(out), "--skeleton", str(shared(CC)), "--rig", str(rig)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Euler angles at gimbal lock in the CC rig
        assert main([*args, "--frames", "120", "--side", "both"]) == 0
    rom, truth = read_truth(out.with_name("cc_synth.truth.json"))
    assert truth["skeleton"]["calibration_frame"] == 0
    m = _read_abs(out)
    assert m.skeleton.names == _read(CC).skeleton.names and m.n_frames == 121
    want = synthetic_arm_angles(rom, 120, 120.0, side="both", seed=0)
    for side in ("left", "right"):
        r = arm_rig_from_motion(m, side, rig=rig, rest_frame=0)
        err = np.abs(_wrap(np.degrees(arm_angles_from_motion(m, side, rig=r)[1:] - want[side][1])))
        # 4 decimals of degrees per joint; v0, v2 worse near the shoulder's gimbal lock
        assert np.median(err) < 1e-3 and err.max() < 0.1, (side, err.max(axis=0))
    assert main(["synth", str(tmp_path / "x.bvh"), "--rig", str(rig)]) == 1
    assert "--skeleton" in capsys.readouterr().err
