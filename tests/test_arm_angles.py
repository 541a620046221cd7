"""Anatomical angles: meaning of signs on both sides, round trips, references, anthropometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from romkit.arm import (
    ArmModel,
    anatomical_zero_axes,
    arm_angles_from_segment_rotations,
    segment_directions_from_arm_angles,
    segment_parameters,
    segment_rotations_from_arm_angles,
    thorax_from_directions,
)
from romkit.arm.angles import rotation_x, rotation_y
from romkit.arm.joint_limits import (
    AAOS_1965,
    JARM_1995,
    JointLimits,
    aaos_1965_limits,
    jarm_1995_limits,
)

SIDES = ("left", "right")
LATERAL_X = {"left": 1.0, "right": -1.0}  # default thorax: subject faces +Z, left is +X
D = math.radians


def arm_for(side: str) -> ArmModel:
    return ArmModel.from_anthropometry(1.741, 70.0, "male", side=side, shoulder=[0.1, 1.4, -0.2])


def angles(**deg: float) -> np.ndarray:
    names = ["flex", "abd", "introt", "elbow", "pron", "wflex", "radial"]
    v = np.zeros(7)
    for k, val in deg.items():
        v[names.index(k)] = D(val)
    return v


def random_domain_angles(rng: np.random.Generator, n: int) -> np.ndarray:
    """Angles inside the inverse's domain, away from its seams and the gimbal lock."""
    v = np.column_stack(
        [
            rng.uniform(-1.5, 4.6, n),
            rng.uniform(-1.5, 4.6, n),
            rng.uniform(-1.5, 1.5, n),
            rng.uniform(-3.0, 3.0, n),
            rng.uniform(-3.1, 3.1, n),
            rng.uniform(-3.1, 3.1, n),
            rng.uniform(-1.5, 1.5, n),
        ]
    )
    keep = np.abs(np.cos(v[:, 1])) > 0.05
    return v[keep]


# ------------------------------------------------------------------ meaning pins
@pytest.mark.parametrize("side", SIDES)
class TestPins:
    def test_forward_horizontal_is_flexion_90(self, side):
        arm = arm_for(side)
        fk = arm.forward(angles(flex=90))
        l1, l2 = arm.lengths[:2]
        np.testing.assert_allclose(fk.elbow - arm.shoulder, [0, 0, l1], atol=1e-12)
        np.testing.assert_allclose(fk.wrist - arm.shoulder, [0, 0, l1 + l2], atol=1e-12)

    def test_sideways_horizontal_is_abduction_90(self, side):
        arm = arm_for(side)
        fk = arm.forward(angles(abd=90))
        l1 = arm.lengths[0]
        np.testing.assert_allclose(
            fk.elbow - arm.shoulder, [LATERAL_X[side] * l1, 0, 0], atol=1e-12
        )

    def test_overhead_through_front_is_flexion_180(self, side):
        arm = arm_for(side)
        l1 = arm.lengths[0]
        np.testing.assert_allclose(
            arm.forward(angles(flex=180)).elbow - arm.shoulder, [0, l1, 0], atol=1e-12
        )
        # halfway there, the arm points forward-up, never sideways
        np.testing.assert_allclose(
            arm.forward(angles(flex=135)).elbow - arm.shoulder,
            [0, l1 * math.sin(D(45)), l1 * math.cos(D(45))],
            atol=1e-12,
        )

    def test_elbow_right_angle(self, side):
        arm = arm_for(side)
        fk = arm.forward(angles(elbow=90))
        l1, l2 = arm.lengths[:2]
        np.testing.assert_allclose(fk.elbow - arm.shoulder, [0, -l1, 0], atol=1e-12)
        np.testing.assert_allclose(fk.wrist - fk.elbow, [0, 0, l2], atol=1e-12)

    def test_pronation_palm_down_supination_palm_up(self, side):
        arm = arm_for(side)
        ax = anatomical_zero_axes(side)
        for pron, palm, thumb in (
            (0, [LATERAL_X[side] * -1, 0, 0], [0, 1, 0]),
            (90, [0, -1, 0], [-LATERAL_X[side], 0, 0]),
            (-90, [0, 1, 0], [LATERAL_X[side], 0, 0]),
        ):
            r = arm.forward(angles(elbow=90, pron=pron)).hand_rotation
            np.testing.assert_allclose(r @ ax["palmar"], palm, atol=1e-12)
            np.testing.assert_allclose(r @ ax["radial"], thumb, atol=1e-12)

    def test_palmar_flexion_bends_towards_palm(self, side):
        arm = arm_for(side)
        l3 = arm.lengths[2]
        fk = arm.forward(angles(wflex=30))
        medial = -LATERAL_X[side]
        np.testing.assert_allclose(
            fk.hand_end - fk.wrist, [medial * l3 * 0.5, -l3 * math.cos(D(30)), 0], atol=1e-12
        )

    def test_radial_deviation_bends_towards_thumb(self, side):
        arm = arm_for(side)
        l3 = arm.lengths[2]
        fk = arm.forward(angles(radial=20))
        np.testing.assert_allclose(
            fk.hand_end - fk.wrist, [0, -l3 * math.cos(D(20)), l3 * math.sin(D(20))], atol=1e-12
        )

    def test_internal_rotation_brings_forearm_medially(self, side):
        arm = arm_for(side)
        l2 = arm.lengths[1]
        fk = arm.forward(angles(elbow=90, introt=90))
        np.testing.assert_allclose(fk.wrist - fk.elbow, [-LATERAL_X[side] * l2, 0, 0], atol=1e-12)

    def test_zero_posture_axes(self, side):
        ax = anatomical_zero_axes(side)
        r = arm_for(side).forward(np.zeros(7)).hand_rotation
        np.testing.assert_allclose(r, np.eye(3), atol=0)
        np.testing.assert_array_equal(ax["palmar"], -ax["lateral"])
        np.testing.assert_array_equal(ax["lateral"], [LATERAL_X[side], 0, 0])

    def test_inverse_of_hand_built_frames(self, side):
        # upper arm frame built by hand: segment -Y (distal) forward, segment X unchanged
        s = LATERAL_X[side]
        fwd = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])
        v = arm_angles_from_segment_rotations(fwd, fwd, fwd, side)
        np.testing.assert_allclose(v, angles(flex=90), atol=1e-12)
        # arm sideways: distal along lateral, segment Z unchanged (forward)
        y = np.array([-s, 0.0, 0.0])  # segment +Y = proximal = medial
        z = np.array([0.0, 0.0, 1.0])
        side_r = np.column_stack([np.cross(y, z), y, z])
        v = arm_angles_from_segment_rotations(side_r, side_r, side_r, side)
        np.testing.assert_allclose(v, angles(abd=90), atol=1e-12)


@pytest.mark.parametrize("side", SIDES)
def test_inverse_pins_round_trip(side):
    for deg in (
        {"flex": 90},
        {"abd": 90},
        {"flex": 180},
        {"abd": 180},
        {"elbow": 90},
        {"elbow": 90, "pron": 90},
        {"elbow": 90, "pron": -90},
        {"wflex": 45},
        {"flex": -50},
    ):
        v = angles(**deg)
        back = arm_angles_from_segment_rotations(*segment_rotations_from_arm_angles(v, side), side)
        np.testing.assert_allclose(back, v, atol=1e-12, err_msg=str(deg))


def test_mirror_symmetry_of_fk():
    rng = np.random.default_rng(1)
    v = random_domain_angles(rng, 500)
    left, right = arm_for("left"), arm_for("right")
    fl, fr = left.forward(v), right.forward(v)
    flip = np.array([-1.0, 1.0, 1.0])
    for a, b in ((fl.elbow, fr.elbow), (fl.wrist, fr.wrist), (fl.hand_end, fr.hand_end)):
        np.testing.assert_allclose((a - left.shoulder) * flip, b - right.shoulder, atol=1e-12)
    S = np.diag(flip)
    np.testing.assert_allclose(S @ fl.hand_rotation @ S, fr.hand_rotation, atol=1e-12)


# --------------------------------------------------------------------- round trips
@pytest.mark.parametrize("side", SIDES)
def test_round_trip_angles_rotations_angles(side):
    rng = np.random.default_rng(2)
    v = random_domain_angles(rng, 20000)
    back = arm_angles_from_segment_rotations(*segment_rotations_from_arm_angles(v, side), side)
    np.testing.assert_allclose(back, v, atol=1e-9, rtol=0)


@pytest.mark.parametrize("side", SIDES)
def test_any_rotation_is_represented(side):
    from scipy.spatial.transform import Rotation

    ru = Rotation.random(3000, random_state=3).as_matrix()
    rh = Rotation.random(3000, random_state=4).as_matrix()
    # forearm consistent with the model: upper arm flexed about its own x axis
    t = np.random.default_rng(5).uniform(0, 3, 3000)
    rf = ru @ rotation_x(-t)
    v = arm_angles_from_segment_rotations(ru, rf, rh, side)
    r2 = segment_rotations_from_arm_angles(v, side)
    np.testing.assert_allclose(r2[0], ru, atol=1e-9)
    np.testing.assert_allclose(r2[2], rh, atol=1e-9)
    np.testing.assert_allclose(r2[1][..., :, 1], rf[..., :, 1], atol=1e-9)
    assert np.all((v[:, 2] >= -np.pi / 2) & (v[:, 2] < np.pi / 2))
    assert np.all((v[:, :2] >= -np.pi / 2) & (v[:, :2] < 3 * np.pi / 2))
    assert np.all(np.abs(v[:, 6]) <= np.pi / 2)


def test_gimbal_lock_keeps_rotation_and_sets_flexion_zero():
    v = np.array([[0.4, np.pi / 2, 0.9, 0, 0, 0, 0], [0.3, -np.pi / 2, -0.2, 0, 0, 0, 0]])
    for side in SIDES:
        r = segment_rotations_from_arm_angles(v, side)
        back = arm_angles_from_segment_rotations(*r, side)
        np.testing.assert_allclose(back[:, 0], 0.0, atol=1e-12)
        # at v1 = +90 deg only v0 - v2 is defined, at v1 = -90 deg only v0 + v2
        np.testing.assert_allclose(back[:, 2], [0.9 - 0.4, 0.3 + -0.2], atol=1e-12)
        np.testing.assert_allclose(
            segment_rotations_from_arm_angles(back, side)[0], r[0], atol=1e-12
        )


def test_twist_in_elbow_or_wrist_counts_as_pronation():
    rng = np.random.default_rng(6)
    v = random_domain_angles(rng, 200)
    for side in SIDES:
        ru, rf, rh = segment_rotations_from_arm_angles(v, side)
        # a file that keeps the forearm unpronated (twist stored in the wrist joint)
        v_np = v.copy()
        v_np[:, 4] = 0.0
        rf_untwisted = segment_rotations_from_arm_angles(v_np, side)[1]
        back = arm_angles_from_segment_rotations(ru, rf_untwisted, rh, side)
        np.testing.assert_allclose(back, v, atol=1e-9)
        # extra twist of the forearm about its own long axis changes nothing
        back2 = arm_angles_from_segment_rotations(
            ru, rf @ rotation_y(0.7 * np.ones(len(v))), rh, side
        )
        np.testing.assert_allclose(back2, v, atol=1e-9)


def test_directions_closed_form_matches_matrices():
    v = random_domain_angles(np.random.default_rng(7), 1000)
    r = segment_rotations_from_arm_angles(v, "left")
    a = segment_directions_from_arm_angles(v)
    for k in range(3):
        np.testing.assert_allclose(np.stack(a[3 * k : 3 * k + 3], -1), -r[k][..., :, 1], atol=1e-13)


def test_shape_errors():
    with pytest.raises(ValueError, match=r"Expected `v` to have shape \(\.\.\., 7\), got \(2,\)"):
        segment_rotations_from_arm_angles(np.zeros(2), "left")
    with pytest.raises(ValueError, match="Expected `side`"):
        segment_rotations_from_arm_angles(np.zeros(7), "middle")
    with pytest.raises(ValueError, match=r"`R_upper` to have shape \(\.\.\., 3, 3\)"):
        arm_angles_from_segment_rotations(np.eye(2), np.eye(3), np.eye(3), "left")


def test_thorax_from_directions_and_tilted_thorax():
    t = thorax_from_directions([0.0, 2.0, 0.1], [3.0, 0.2, 0.0])
    np.testing.assert_allclose(t.T @ t, np.eye(3), atol=1e-12)
    assert np.linalg.det(t) > 0
    np.testing.assert_allclose(t[:, 1], np.array([0, 2.0, 0.1]) / np.hypot(2.0, 0.1))
    # with a rotated thorax the angles keep their anatomical meaning
    arm = ArmModel.from_anthropometry(1.7, 60, "female", side="right", thorax=t)
    fk = arm.forward(angles(flex=90))
    np.testing.assert_allclose(fk.elbow - arm.shoulder, arm.lengths[0] * t[:, 2], atol=1e-12)
    fk = arm.forward(angles(abd=90))
    np.testing.assert_allclose(fk.elbow - arm.shoulder, -arm.lengths[0] * t[:, 0], atol=1e-12)


# ------------------------------------------------------------------- references
def test_jarm_limits_map_onto_angles():
    lim = jarm_1995_limits()
    np.testing.assert_allclose(lim.lower_degrees, [-50, 0, -60, -5, -90, -70, -55])
    np.testing.assert_allclose(lim.upper_degrees, [180, 180, 80, 145, 90, 90, 25])
    np.testing.assert_allclose(lim.upper[0], math.pi)
    assert "1995" in lim.source and "Rehabilitation" in lim.source
    horiz = {m.motion: m.degrees for m in JARM_1995 if m.dof is None}
    assert horiz == {"horizontal_flexion": 135.0, "horizontal_extension": 30.0}


def test_aaos_limits_map_onto_angles():
    lim = aaos_1965_limits()
    np.testing.assert_allclose(lim.lower_degrees, [-60, 0, -90, 0, -80, -70, -30])
    np.testing.assert_allclose(lim.upper_degrees, [180, 180, 70, 150, 80, 80, 20])
    assert "Orthopaedic" in lim.source and "1965" in lim.source
    horiz = {m.motion: m.degrees for m in AAOS_1965 if m.dof is None}
    assert horiz == {"horizontal_flexion": 135.0, "horizontal_extension": 45.0}


def test_joint_limits_contains_and_validation():
    lim = JointLimits.from_degrees([-10] * 7, [10] * 7, source="test")
    v = np.zeros((2, 7))
    v[1, 3] = D(10.5)
    np.testing.assert_array_equal(lim.contains(v), [True, False])
    np.testing.assert_array_equal(lim.inside(v)[1], [1, 1, 1, 0, 1, 1, 1])
    with pytest.raises(ValueError, match="lower <= upper"):
        JointLimits(np.ones(7), np.zeros(7))
    with pytest.raises(ValueError, match=r"shape \(7,\)"):
        JointLimits(np.zeros(6), np.ones(6))


# ----------------------------------------------------------------- anthropometry
def test_de_leva_parameters():
    lengths, masses, com = segment_parameters(1.741, 80.0, "male")
    np.testing.assert_allclose(lengths, [0.2817, 0.2689, 0.0862], rtol=1e-12)
    np.testing.assert_allclose(masses, [80 * 0.0271, 80 * 0.0162, 80 * 0.0061], rtol=1e-12)
    np.testing.assert_allclose(com, [0.5772, 0.4574, 0.7900])
    lengths, masses, com = segment_parameters(1.735 * 2, 50.0, "female")
    np.testing.assert_allclose(lengths, [2 * 0.2751, 2 * 0.2643, 2 * 0.0780], rtol=1e-12)
    np.testing.assert_allclose(masses, [50 * 0.0255, 50 * 0.0138, 50 * 0.0056], rtol=1e-12)
    np.testing.assert_allclose(com, [0.5754, 0.4559, 0.7474])
    with pytest.raises(ValueError, match="`sex`"):
        segment_parameters(1.7, 70, "x")


def test_arm_model_validation():
    with pytest.raises(ValueError, match="proper rotation"):
        ArmModel.from_anthropometry(1.7, 70, "male", thorax=np.diag([-1.0, 1, 1]))
    with pytest.raises(ValueError, match=r"Expected `shoulder` to have shape \(3,\), got \(2,\)"):
        ArmModel.from_anthropometry(1.7, 70, "male", shoulder=[0, 0])
