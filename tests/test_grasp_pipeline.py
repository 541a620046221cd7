"""`romkit grasp` end to end on the example scenes."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import SAMPLES

from romkit.cli import EXIT_NO_GRASP, main
from romkit.grasp.result_motion import RESULT_FPS
from romkit.io import read_bvh
from romkit.scene import load_scene, solve_scene
from romkit.skeleton import find_arm, forward_kinematics

SCENES = SAMPLES / "scenes"
FEASIBLE = ["mug", "ball", "box_edge", "pen", "glass_skeleton"]


@pytest.mark.parametrize("name", FEASIBLE)
def test_example_scene_is_solved_and_written(name, tmp_path, capsys):
    assert main(["grasp", str(SCENES / f"{name}.yaml"), "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "winner: candidate" in out
    res = json.loads((tmp_path / "result.json").read_text())
    assert res["success"] and res["units"] == {"length": "m", "angle": "deg"}
    w = res["winner"]
    cand = load_scene(SCENES / f"{name}.yaml").candidates
    n_angles = round((cand.range[1] - cand.range[0]) / cand.step) + 1
    assert len(res["candidates"]) == len(cand.axes) * n_angles - (len(cand.axes) - 1)
    best = res["candidates"][w["candidate"]]
    assert best["feasible"] and best["cost"] == pytest.approx(w["cost"])
    # The winner is the cheapest feasible candidate.
    costs = [c["cost"] for c in res["candidates"] if c["feasible"]]
    assert w["cost"] == pytest.approx(min(costs))
    assert best["hand_penetration_mm"] <= 1.0 and best["hand_complete"]
    # The arm's segment lengths hold and the wrist is where the hand needs it.
    # result.bvh: metres (read back with the unit detected), one second at 24 fps, the
    # winning elbow and wrist where result.json says.
    motion = read_bvh(tmp_path / "result.bvh")
    assert (motion.unit, motion.scale) == ("m", 1.0)
    assert motion.n_frames == RESULT_FPS == 24 and motion.frame_time == pytest.approx(1 / 24)
    p = forward_kinematics(motion).positions[-1]
    arm = find_arm(motion.skeleton, res["arm"])
    np.testing.assert_allclose(p[arm.elbow], w["elbow"], atol=1e-6)
    np.testing.assert_allclose(p[arm.wrist], w["wrist"], atol=1e-6)
    assert res["format"] == "romkit-grasp-result" and res["format_version"] == 1


@pytest.mark.parametrize("name", FEASIBLE)
def test_result_bvh_reads_back_with_info_and_score(name, tmp_path, capsys):
    """Every result.bvh is a whole body romkit reads: both arms found, scored, and the
    solved arm's last frame has the winning angles."""
    assert main(["grasp", str(SCENES / f"{name}.yaml"), "-o", str(tmp_path), "-q"]) == 0
    res = json.loads((tmp_path / "result.json").read_text())
    bvh = str(tmp_path / "result.bvh")
    capsys.readouterr()
    assert main(["info", bvh, "--json"]) == 0
    info = json.loads(capsys.readouterr().out)[0]
    assert set(info["arms"]) == {"left", "right"}
    assert info["unit"] == "m" and info["frames"] == 24
    height = load_scene(SCENES / f"{name}.yaml").body.stature or info["standing_height_m"]
    assert info["standing_height_m"] == pytest.approx(height, rel=0.02)
    assert main(["score", bvh, "--side", res["arm"], "--json", "--no-density"]) == 0
    summary = json.loads(capsys.readouterr().out)
    last = summary["arms"][res["arm"]]["observed_deg"]
    for dof, value in res["winner"]["angles_deg"].items():
        lo, hi = last[dof]["min"], last[dof]["max"]
        assert lo - 0.05 <= value <= hi + 0.05, dof


def test_out_of_reach_scene_reports_why(tmp_path, capsys):
    assert (
        main(["grasp", str(SCENES / "out_of_reach.yaml"), "-o", str(tmp_path)])
        == EXIT_NO_GRASP
        == 3
    )
    out = capsys.readouterr().out
    assert "no grasp: no feasible candidate out of 25: out of reach" in out
    res = json.loads((tmp_path / "result.json").read_text())
    assert not res["success"] and "out of reach" in res["reason"]
    assert all(c["reason"].startswith("out of reach by") for c in res["candidates"])
    assert not (tmp_path / "result.bvh").exists()


def test_both_arms_keeps_the_better(tmp_path):
    sol = solve_scene(load_scene(SCENES / "ball.yaml"))  # arm: both
    assert set(sol.results) == {"left", "right"}
    ok = {s: r.cost for s, r in sol.results.items() if r.success}
    assert sol.best.side == min(ok, key=ok.get)


def test_bad_scene_is_an_error_without_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text((SCENES / "mug.yaml").read_text().replace("radius: 0.04", "radius: -0.04"))
    assert main(["grasp", str(bad), "-o", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "objects[0].radius" in err and "Traceback" not in err


def test_grasp_command_freezes_the_collector_for_the_solve_only(tmp_path, monkeypatch, capsys):
    import gc

    import romkit.scene.solve as solve

    seen = []
    real = solve.solve_scene

    def spy(*args, **kwargs):
        seen.append(gc.get_freeze_count())
        return real(*args, **kwargs)

    monkeypatch.setattr(solve, "solve_scene", spy)
    before = gc.get_freeze_count()
    assert main(["grasp", str(SCENES / "mug.yaml"), "-o", str(tmp_path), "-q"]) == 0
    assert seen and seen[0] > before  # the imported modules' objects are frozen
    assert gc.get_freeze_count() == before  # and given back to the collector after
