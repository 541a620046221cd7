"""`romkit score` and the per-frame scores behind it."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from conftest import SAMPLES, shared

from romkit.arm.joint_limits import jarm_1995_limits
from romkit.arm.score import DEFAULT_WEIGHTS, score_motion, write_scores_csv
from romkit.arm.take import arm_angles_from_motion
from romkit.cli import main
from romkit.io import read_bvh


def test_scores_are_the_costs_of_the_measured_angles():
    m = read_bvh(SAMPLES / "reach.bvh")
    s = score_motion(m, "right")
    v = arm_angles_from_motion(m, "right")
    np.testing.assert_allclose(s.angles, v)
    # Displacement from the zero posture: plain sum of squares (unit joint weights).
    np.testing.assert_allclose(s.terms["displacement"], (v**2).sum(axis=1), rtol=1e-12)
    total = sum(
        DEFAULT_WEIGHTS[k] * s.terms[k] for k in ("displacement", "potential", "discomfort")
    )
    np.testing.assert_allclose(s.total, total, rtol=1e-12)
    assert "density" not in s.terms  # no density model: the term is absent
    lim = jarm_1995_limits()
    np.testing.assert_array_equal(s.outside, (v < lim.lower) | (v > lim.upper))
    np.testing.assert_allclose(s.share_outside(), s.outside.mean(axis=0))


def test_cli_score_writes_every_frame(tmp_path, capsys):
    out = tmp_path / "frames.csv"
    assert main(["score", str(SAMPLES / "reach.bvh"), "--side", "both", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "frames outside the reference limits" in text and "cost percentiles" in text
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 2 * 240
    m = read_bvh(SAMPLES / "reach.bvh")
    v = np.degrees(arm_angles_from_motion(m, "left"))
    left = [r for r in rows if r["side"] == "left"]
    got = np.array([[float(r[k]) for k in list(r)[3:10]] for r in left])
    np.testing.assert_allclose(got, v, atol=1e-4)
    assert {r["outside_elbow_flexion"] for r in rows} <= {"0", "1"}


@pytest.mark.parametrize("rel", ["optitrack/louise.bvh", "cmu/01_01.bvh"])
def test_cli_score_on_real_takes(rel, tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert main(["score", str(shared(rel)), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.count("frames outside the reference limits") == 2
    n = read_bvh(shared(rel)).n_frames
    assert sum(1 for _ in out.open()) == 2 * n + 1


def test_cli_score_bad_input(tmp_path, capsys):
    assert main(["score", str(tmp_path / "missing.bvh")]) == 1
    assert "romkit score: error:" in capsys.readouterr().err
    nobody = shared("fixtures/rotation_first_root.bvh")
    assert main(["score", str(nobody)]) == 1
    assert "No left arm found" in capsys.readouterr().err


def test_scores_csv_is_atomic(tmp_path):
    m = read_bvh(SAMPLES / "reach.bvh")[:5]
    out = tmp_path / "s.csv"
    write_scores_csv([score_motion(m, "left")], out)
    assert sum(1 for _ in out.open()) == 6
    assert [p.name for p in tmp_path.iterdir()] == ["s.csv"]
