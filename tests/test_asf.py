"""Tests of the ASF/AMC reader."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from romkit.errors import ASFParseError, RomkitWarning
from romkit.io import read_asf_amc, read_bvh
from romkit.io.asf import read_asf
from romkit.io.kinematics import forward_kinematics, standing_height
from romkit.io.units import UNIT_SCALES

# BVH joint of CMU's 01_01.bvh -> the ASF joint (bone start) that it is.
BVH_TO_ASF = {
    "Hips": "root",
    "LHipJoint": "lhipjoint",
    "LeftUpLeg": "lfemur",
    "LeftLeg": "ltibia",
    "LeftFoot": "lfoot",
    "LeftToeBase": "ltoes",
    "RHipJoint": "rhipjoint",
    "RightUpLeg": "rfemur",
    "RightLeg": "rtibia",
    "RightFoot": "rfoot",
    "RightToeBase": "rtoes",
    "LowerBack": "lowerback",
    "Spine": "upperback",
    "Spine1": "thorax",
    "Neck": "lowerneck",
    "Neck1": "upperneck",
    "Head": "head",
    "LeftShoulder": "lclavicle",
    "LeftArm": "lhumerus",
    "LeftForeArm": "lradius",
    "LeftHand": "lwrist",
    "LeftFingerBase": "lhand",
    "LFingers": "lfingers",
    "LThumb": "lthumb",
    "RightShoulder": "rclavicle",
    "RightArm": "rhumerus",
    "RightForeArm": "rradius",
    "RightHand": "rwrist",
    "RightFingerBase": "rhand",
    "RFingers": "rfingers",
    "RThumb": "rthumb",
}
# Bones that CMU's BVH conversion gives zero length (their children have OFFSET 0 0 0).
BVH_ZERO_LENGTH = ("thorax", "lwrist", "rwrist")
# Joints whose position does not depend on those bones: compared with no edit at all.
BELOW_THORAX = [
    "Hips",
    "LHipJoint",
    "LeftUpLeg",
    "LeftLeg",
    "LeftFoot",
    "LeftToeBase",
    "RHipJoint",
    "RightUpLeg",
    "RightLeg",
    "RightFoot",
    "RightToeBase",
    "LowerBack",
    "Spine",
    "Spine1",
]


@pytest.fixture(scope="module")
def mocap() -> Path:
    root = Path(__file__).resolve().parents[1].parent / "shared" / "mocap"
    if not root.is_dir():
        pytest.skip(f"real mocap files not available: {root} is absent")
    return root


@pytest.fixture(scope="module")
def cmu_01_01(mocap):
    asf = read_asf_amc(mocap / "cmu" / "01.asf", mocap / "cmu" / "01_01.amc")
    bvh = read_bvh(mocap / "cmu" / "01_01.bvh")
    return asf, bvh


def _per_joint_rms(pa: np.ndarray, pb: np.ndarray) -> np.ndarray:
    return np.sqrt(((pa - pb) ** 2).sum(axis=-1).mean(axis=0))


# ------------------------------------------------------------ real CMU data
def test_cmu_01_01_loads(cmu_01_01):
    m, bvh = cmu_01_01
    assert m.n_frames == 2751
    assert bvh.n_frames == 2752
    assert m.n_joints == 31
    assert m.unit == "cmu"
    assert m.scale == pytest.approx(UNIT_SCALES["cmu"])
    assert m.frame_time == pytest.approx(1 / 120)
    assert m.skeleton.names[0] == "root"
    assert 1.4 < standing_height(m.skeleton) < 2.0


def test_cmu_01_01_matches_bvh_positions(cmu_01_01):
    """ASF/AMC and CMU's BVH conversion of the same take give the same joint positions.

    The BVH (frame 0 is an inserted T-pose, BVH frame k+1 = AMC frame k) was
    converted with the thorax and wrist bones shortened to zero length. Joints
    below the thorax are compared as read; for all joints, the ASF skeleton is
    given the BVH's bone lengths first (children of those bones at offset zero),
    which leaves every rotation as read.
    """
    m, bvh = cmu_01_01
    sk_b = bvh.skeleton
    for bone in BVH_ZERO_LENGTH:
        for child in m.skeleton.children(bone):
            bvh_child = next(k for k, v in BVH_TO_ASF.items() if v == m.skeleton.names[child])
            assert np.all(sk_b.offsets[sk_b.index(bvh_child)] == 0), bvh_child
    pb = forward_kinematics(bvh[1:]).positions
    cols_b = [sk_b.index(n) for n in BVH_TO_ASF]
    cols_a = [m.skeleton.index(n) for n in BVH_TO_ASF.values()]
    assert sorted(cols_b) == list(range(sk_b.n_joints))

    pa = forward_kinematics(m).positions
    below = [list(BVH_TO_ASF).index(n) for n in BELOW_THORAX]
    rms = _per_joint_rms(pa[:, cols_a], pb[:, cols_b])
    assert rms[below].max() < 1e-3, dict(zip(BELOW_THORAX, rms[below], strict=True))

    off = m.skeleton.offsets.copy()
    for bone in BVH_ZERO_LENGTH:
        off[m.skeleton.children(bone)] = 0.0
    edited = m.replace(skeleton=m.skeleton.with_offsets(off))
    rms = _per_joint_rms(forward_kinematics(edited).positions[:, cols_a], pb[:, cols_b])
    bad = {n: float(r) for n, r in zip(BVH_TO_ASF, rms, strict=True) if r >= 1e-3}
    assert not bad, bad
    assert rms.max() < 1e-4  # in fact ~2e-6 m: the BVH's offsets have 5 decimals


def test_cmu_01_01_matches_bvh_rotations(cmu_01_01):
    """World and local rotations (default world-aligned frames) equal the BVH's."""
    m, bvh = cmu_01_01
    b = bvh[1:]
    ra = forward_kinematics(m).rotations
    rb = forward_kinematics(b).rotations
    for nb, na in BVH_TO_ASF.items():
        ja, jb = m.skeleton.index(na), b.skeleton.index(nb)
        assert np.abs(ra[:, ja] - rb[:, jb]).max() < 1e-4, nb
        dots = np.abs((m.quaternions[:, ja] * b.quaternions[:, jb]).sum(axis=-1))
        assert dots.min() > 1 - 1e-8, nb


def test_frame_conventions_same_positions(mocap):
    cmu = mocap / "cmu"
    w = read_asf_amc(cmu / "01.asf", cmu / "01_01.amc", frames="world")[:200]
    a = read_asf_amc(cmu / "01.asf", cmu / "01_01.amc", frames="axis")[:200]
    fw = forward_kinematics(w, end_sites=True)
    fa = forward_kinematics(a, end_sites=True)
    np.testing.assert_allclose(fa.positions, fw.positions, atol=1e-9)
    np.testing.assert_allclose(fa.end_sites, fw.end_sites, atol=1e-9)
    # the knee is a pure rotation about the local X of its axis frame
    assert a.skeleton.channels[a.skeleton.index("ltibia")] == ("Xrotation",)
    q = a.joint_quaternions("ltibia")
    assert np.abs(q[:, 1:3]).max() < 1e-12


def test_cmu_11_01_crlf(mocap):
    cmu = mocap / "cmu"
    assert b"\r\n" in (cmu / "11_01.amc").read_bytes()[:200]
    m = read_asf_amc(cmu / "11.asf", cmu / "11_01.amc")
    assert m.n_frames == 597
    assert m.unit == "cmu"
    assert 1.4 < standing_height(m.skeleton) < 2.0
    assert np.isfinite(forward_kinematics(m).positions).all()
    asf = read_asf(cmu / "11.asf")
    assert asf.length_unit == 0.45
    assert asf.bone("lfemur").dof == ("rx", "ry", "rz")
    np.testing.assert_array_equal(asf.bone("lfemur").limits[0], [-160.0, 20.0])


def test_write_bvh_round_trip(mocap, tmp_path):
    from romkit.io.bvh_write import write_bvh

    cmu = mocap / "cmu"
    for frames in ("world", "axis"):
        m = read_asf_amc(cmu / "01.asf", cmu / "01_01.amc", frames=frames)[:50]
        out = tmp_path / f"{frames}.bvh"
        write_bvh(m, out)
        back = read_bvh(out)
        assert back.skeleton.names == m.skeleton.names
        np.testing.assert_allclose(
            forward_kinematics(back).positions, forward_kinematics(m).positions, atol=1e-6
        )


# ----------------------------------------------------------- synthetic files
ASF = """\
# a small test skeleton
:version 1.10
:name test
:units
  mass 1.0
  length 1.0
  angle deg
:documentation
   nothing to say
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0.1 0.2 0.3
   orientation 5 -10 15
:bonedata
  begin
     id 1
     name upper
     direction 0 1 0
     length 0.5
     axis 0 0 30 XYZ
    dof rx ry rz
    limits (-90 90)
           (-45.0 45.0)
           (-10 10)
  end
  begin
     id 2
     name lower
     direction 0.6 0 0.8
     length 0.3
     axis 10 20 30 XYZ
    dof rx rz
    limits (-inf inf) (0 180)
  end
  begin
     id 3
     name side
     direction 1 0 0
     length 0.2
     axis -40 25 70 ZXY
    dof ry rx
  end
  begin
     id 4
     name tip
     direction 0 0 1
     length 0.1
     axis 90 0 0 XYZ
  end
:hierarchy
  begin
    root upper
    upper lower side
    lower tip
  end
"""

AMC = """\
# comment
:FULLY-SPECIFIED
:DEGREES
1
root 0.5 1.0 -0.2 10 20 30
upper 5 -10 15
lower 40 -20
side 33 -12
tip
2
root 0.6 1.1 -0.1 -170 80 -45
upper 120 60 -30
lower -90 170
side -5 60
"""


def _write(tmp_path: Path, asf: str = ASF, amc: str = AMC) -> tuple[Path, Path]:
    a, b = tmp_path / "t.asf", tmp_path / "t.amc"
    a.write_text(asf)
    b.write_text(amc)
    return a, b


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


_ELEM = {"x": _rx, "y": _ry, "z": _rz}


def _fixed_axes(angles_deg, axes: str) -> np.ndarray:
    """Rotations about the fixed world axes, the first letter applied first."""
    r = np.eye(3)
    for a, ax in zip(angles_deg, axes.lower(), strict=True):
        r = _ELEM[ax](math.radians(a)) @ r
    return r


def _reference_fk(frame_values: dict[str, list[float]]) -> dict[str, tuple]:
    """Plain Acclaim forward kinematics of the synthetic skeleton for one frame.

    Returns, per bone, (start, end, T, C): T is the bone's world transform and C
    its axis frame.
    """
    bones = {
        # name: (parent, direction, length, axis, axis order, dofs)
        "upper": ("root", [0, 1, 0], 0.5, [0, 0, 30], "xyz", "xyz"),
        "lower": ("upper", [0.6, 0, 0.8], 0.3, [10, 20, 30], "xyz", "xz"),
        "side": ("upper", [1, 0, 0], 0.2, [-40, 25, 70], "zxy", "yx"),
        "tip": ("lower", [0, 0, 1], 0.1, [90, 0, 0], "xyz", ""),
    }
    v = frame_values["root"]
    c_root = _fixed_axes([5, -10, 15], "xyz")
    t_root = c_root @ _fixed_axes(v[3:], "xyz") @ c_root.T
    out = {"root": (np.array(v[:3]), np.array(v[:3]), t_root, c_root)}
    for name, (par, d, length, axis, axis_order, dofs) in bones.items():
        c = _fixed_axes(axis, axis_order)
        m = _fixed_axes(frame_values.get(name, []), dofs)
        t = out[par][2] @ c @ m @ c.T
        start = out[par][1]
        out[name] = (start, start + t @ (np.array(d) * length), t, c)
    return out


@pytest.mark.parametrize("frames", ["world", "axis"])
def test_rotations_match_plain_matrices(tmp_path, frames):
    a, b = _write(tmp_path)
    m = read_asf_amc(a, b, unit="m", frames=frames)
    assert m.n_frames == 2
    fk = forward_kinematics(m, end_sites=True)
    sk = m.skeleton
    frames_values = [
        {"root": [0.5, 1.0, -0.2, 10, 20, 30], "upper": [5, -10, 15], "lower": [40, -20],
         "side": [33, -12]},
        {"root": [0.6, 1.1, -0.1, -170, 80, -45], "upper": [120, 60, -30],
         "lower": [-90, 170], "side": [-5, 60]},
    ]  # fmt: skip
    for f, vals in enumerate(frames_values):
        ref = _reference_fk(vals)
        for name, entry in ref.items():
            j = sk.index(name)
            np.testing.assert_allclose(fk.positions[f, j], entry[0], atol=1e-12)
            # world frames: the joint frame is T; axis frames: T @ C
            expect = entry[2] if frames == "world" else entry[2] @ entry[3]
            np.testing.assert_allclose(fk.rotations[f, j], expect, atol=1e-12)
        # End Sites: the tip of every leaf bone.
        leaf_ends = [ref[n][1] for n in ("side", "tip")]
        got = sorted(fk.end_sites[f].tolist())
        np.testing.assert_allclose(got, sorted(np.array(leaf_ends).tolist()), atol=1e-12)


def test_radians_and_ranges(tmp_path):
    amc_rad = AMC.replace(":DEGREES", ":RADIANS")
    lines = []
    for line in amc_rad.splitlines():
        parts = line.split()
        if len(parts) > 1 and not parts[0].startswith(("#", ":")):
            vals = [float(x) for x in parts[1:]]
            k0 = 3 if parts[0] == "root" else 0
            vals = vals[:k0] + [math.radians(x) for x in vals[k0:]]
            line = " ".join([parts[0], *(repr(x) for x in vals)])
        lines.append(line)
    a, b = _write(tmp_path)
    (tmp_path / "t0.asf").write_text(ASF)
    deg = read_asf_amc(a, b, unit="m")
    b.write_text("\r\n".join(lines) + "\r\n")
    rad = read_asf_amc(a, b, unit="m")
    np.testing.assert_allclose(
        forward_kinematics(rad).positions, forward_kinematics(deg).positions, atol=1e-12
    )
    # ASF angles in radians: axis, orientation and rotation limits.
    out = []
    for line in ASF.splitlines():
        parts = line.split()
        key = parts[0] if parts else ""
        if (key == "axis" and len(parts) == 5) or key == "orientation":
            rest = parts[4:]
            line = " ".join([key, *(repr(math.radians(float(x))) for x in parts[1:4]), *rest])
        elif key == "angle":
            line = "angle rad"
        elif key == "limits" or key.startswith("("):
            line = re.sub(r"-?\d+(\.\d*)?", lambda mt: repr(math.radians(float(mt.group()))), line)
        out.append(line)
    a.write_text("\n".join(out) + "\n")
    rad2 = read_asf_amc(a, b, unit="m")
    np.testing.assert_allclose(
        forward_kinematics(rad2).positions, forward_kinematics(deg).positions, atol=1e-12
    )
    asf_rad = read_asf(a)
    np.testing.assert_allclose(
        asf_rad.bone("upper").limits, read_asf(tmp_path / "t0.asf").bone("upper").limits
    )
    asf = read_asf(tmp_path / "t0.asf")
    np.testing.assert_array_equal(asf.bone("lower").limits, [[-np.inf, np.inf], [0, 180]])
    assert [bn.name for bn in asf.bones] == ["upper", "lower", "tip", "side"]
    assert asf.parents == ("root", "upper", "lower", "upper")


def test_units_scale_and_frame_time(tmp_path):
    a, b = _write(tmp_path)
    m = read_asf_amc(a, b, unit="m")
    c = read_asf_amc(a, b, scale=0.01, frame_time=0.01)
    assert (c.unit, c.scale, c.frame_time) == ("custom", 0.01, 0.01)
    np.testing.assert_allclose(
        forward_kinematics(c).positions, forward_kinematics(m).positions * 0.01, atol=1e-12
    )
    cm = read_asf_amc(a, b, unit="cm")
    assert cm.unit == "cm" and cm.scale == 0.01
    with pytest.raises(ValueError, match="scale"):
        read_asf_amc(a, b, scale=-1.0)
    with pytest.raises(ValueError, match="frames"):
        read_asf_amc(a, b, frames="bone")


def test_length_dof_ignored_with_warning(tmp_path):
    asf = ASF.replace("    dof rx rz\n    limits (-inf inf) (0 180)", "    dof rx rz l")
    amc = AMC.replace("lower 40 -20", "lower 40 -20 0.0").replace(
        "lower -90 170", "lower -90 170 0.25"
    )
    a, b = _write(tmp_path, asf, amc)
    with pytest.warns(RomkitWarning, match="'l'"):
        m = read_asf_amc(a, b, unit="m")
    assert any("lower" in w for w in m.warnings)
    (tmp_path / "ref").mkdir()
    ref = read_asf_amc(*_write(tmp_path / "ref"), unit="m")
    np.testing.assert_allclose(
        forward_kinematics(m).positions, forward_kinematics(ref).positions, atol=1e-12
    )


# ------------------------------------------------------------ malformed input
def _sub(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def _line_of(text: str, marker: str) -> int:
    for k, line in enumerate(text.split("\n"), 1):
        if marker in line:
            return k
    raise AssertionError(marker)


# (id, which file, edit, marker of the expected line or None for the last line, message)
BAD = [
    ("amc-count", "amc", ("upper 5 -10 15", "upper 5 -10"), "upper 5 -10", "expected 3 values"),
    ("amc-unknown", "amc", ("side 33 -12", "sidee 33 -12"), "sidee", "unknown 'sidee'"),
    ("amc-nonnumeric", "amc", ("lower -90 170", "lower -90 1x70"), "1x70", "'1x70'"),
    ("amc-nan", "amc", ("lower -90 170", "lower -90 nan"), "-90 nan", "finite"),
    ("amc-missing-bone", "amc", ("side -5 60\n", ""), "2", "found none for 'side'"),
    ("amc-twice", "amc", ("side 33 -12", "side 33 -12\nside 1 2"), "side 1 2", "twice"),
    ("amc-before-frame", "amc", (":DEGREES\n1\n", ":DEGREES\n"), "root 0.5", "frame number"),
    ("amc-frame-gap", "amc", ("\n2\n", "\n4\n"), "4", "expected frame number 2"),
    ("amc-keyword-late", "amc", ("\n2\n", "\n:RADIANS\n2\n"), ":RADIANS", "keyword"),
    ("hier-unknown-child", "asf", ("lower tip", "lower tipp"), "lower tipp", "unknown 'tipp'"),
    ("hier-unknown-parent", "asf", ("lower tip", "lowr tip"), "lowr tip", "unknown 'lowr'"),
    ("hier-two-parents", "asf", ("lower tip", "lower tip side"), "lower tip side", "second"),
    (
        "hier-orphan",
        "asf",
        ("    lower tip\n", ""),
        ":hierarchy",
        "'tip' (declared on line 44) has no parent",
    ),
    (
        "hier-cycle",
        "asf",
        ("upper lower side\n    lower tip", "upper side\n    lower tip\n    tip lower"),
        ":hierarchy",
        "on a cycle",
    ),
    ("no-hierarchy", "asf", (":hierarchy", ":hierarchyy"), None, "':hierarchy'"),
    ("no-root", "asf", (":root", ":rooot"), None, "':root'"),
    ("direction-nonnumeric", "asf", ("direction 0 1 0", "direction 0 one 0"), "0 one 0", "'one'"),
    ("direction-count", "asf", ("direction 0 1 0", "direction 0 1"), "direction 0 1", "3"),
    ("length-negative", "asf", ("length 0.5", "length -0.5"), "-0.5", "non-negative"),
    ("axis-order", "asf", ("axis 0 0 30 XYZ", "axis 0 0 30 XXZ"), "XXZ", "axis order"),
    ("limits-count", "asf", ("           (-10 10)\n", ""), "limits (-90 90)", "3 (min max)"),
    ("limits-text", "asf", ("(-45.0 45.0)", "(-45.0 lots)"), "lots", "'lots'"),
    ("dof-name", "asf", ("dof ry rx", "dof ry rw"), "rw", "rx ry rz"),
    ("dof-trans", "asf", ("dof ry rx", "dof ry tx"), "ry tx", "only on the root"),
    ("bone-no-end", "asf", ("  end\n:hierarchy", ":hierarchy"), ":hierarchy", "'end'"),
    ("bone-no-length", "asf", ("     length 0.2\n", ""), "end", "'length'"),
    ("bone-dup", "asf", ("name side", "name lower"), "id 3", "unique"),
    ("bone-root", "asf", ("name side", "name root"), "name root", "named 'root'"),
    ("root-order", "asf", ("order TX TY TZ RX RY RZ", "order TX TY TQ"), "TQ", "TX TY TZ"),
    ("units-angle", "asf", ("angle deg", "angle grad"), "grad", "'deg' or 'rad'"),
    ("no-section", "asf", ("# a small test skeleton", "hello"), "hello", "section keyword"),
]


@pytest.mark.parametrize(
    "which, edit, marker, message", [b[1:] for b in BAD], ids=[b[0] for b in BAD]
)
def test_malformed_raises_with_line(tmp_path, which, edit, marker, message):
    asf = _sub(ASF, *edit) if which == "asf" else ASF
    amc = _sub(AMC, *edit) if which == "amc" else AMC
    a, b = _write(tmp_path, asf, amc)
    text = asf if which == "asf" else amc
    if marker is None:  # the last line
        line = len(text.splitlines())
    elif marker == "end":  # the 'end' of the block the edit touched
        start = _line_of(text, "name side")
        line = start + next(
            k for k, s in enumerate(text.split("\n")[start - 1 :]) if s.strip() == "end"
        )
    elif marker == "id 3":  # the name line that follows
        line = _line_of(text, marker) + 1
    elif marker == "2":
        line = text.split("\n").index("2") + 1
    elif marker == "4":
        line = text.split("\n").index("4") + 1
    else:
        line = _line_of(text, marker)
    with pytest.raises(ASFParseError) as info:
        read_asf_amc(a, b, unit="m")
    err = info.value
    path = a if which == "asf" else b
    assert err.path == str(path)
    assert err.line == line, str(err)
    assert f"{path}, line {line}: " in str(err)
    assert message in str(err)
