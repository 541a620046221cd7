"""CLI conventions: exit statuses, --json, -v/-q logging, documented in docs/cli.md."""

from __future__ import annotations

import json
import math

import pytest
from conftest import REPO, SAMPLES

from romkit.arm.take import arm_angles_from_motion
from romkit.cli import EXIT_DATA_ERROR, EXIT_NO_GRASP, EXIT_OK, EXIT_USAGE, build_parser, main
from romkit.io import read_bvh
from romkit.rom import RomModel

SCENES = SAMPLES / "scenes"


def test_exit_statuses_are_distinct_and_documented(tmp_path, capsys):
    assert len({EXIT_OK, EXIT_DATA_ERROR, EXIT_USAGE, EXIT_NO_GRASP}) == 4
    assert main(["info", str(SAMPLES / "reach.bvh")]) == EXIT_OK
    assert main(["info", str(tmp_path / "missing.bvh")]) == EXIT_DATA_ERROR
    with pytest.raises(SystemExit) as usage:
        main(["info", "--no-such-flag", str(SAMPLES / "reach.bvh")])
    assert usage.value.code == EXIT_USAGE
    assert main(["grasp", str(SCENES / "out_of_reach.yaml"), "-o", str(tmp_path)]) == 3
    doc = (REPO / "docs" / "cli.md").read_text()
    for code, words in [(0, "success"), (1, "bad input"), (2, "usage error"), (3, "no candidate")]:
        assert any(line.strip().startswith(f"{code} ") and words in line for line in
                   doc.splitlines()), code  # fmt: skip
    capsys.readouterr()


def test_every_command_takes_verbose_and_quiet():
    parser = build_parser()
    for argv in (["info", "x"], ["score", "x"], ["synth", "x"], ["fit", "x", "-o", "m"],
                 ["grasp", "x"], ["plot", "rom", "m", "-o", "p"],
                 ["plot", "limits", "m", "-o", "p"], ["plot", "take", "t", "-o", "p"]):  # fmt: skip
        assert parser.parse_args([*argv, "-vv"]).verbose == 2
        assert parser.parse_args([*argv, "-q"]).quiet


def test_logging_goes_to_stderr_and_quiet_leaves_errors(tmp_path, capsys):
    amc = tmp_path / "lonely.amc"
    amc.write_text(":DEGREES\n1\nroot 0 0 0 0 0 0\n")
    assert main(["info", str(amc), "-q"]) == EXIT_DATA_ERROR
    cap = capsys.readouterr()
    assert cap.out == ""
    # The error names the file and says once what was looked for.
    assert cap.err.strip() == (
        f"romkit info: error: {amc}: no skeleton file found for this AMC (looked for lonely.asf)"
    )
    # A warning (a recorded take that is gone) shows by default, not with -q.
    model = tmp_path / "m.npz"
    m = RomModel.default()
    m.provenance["takes"] = [{"path": str(tmp_path / "gone.bvh")}]
    m.save(model)
    assert main(["plot", "limits", str(model), "-o", str(tmp_path / "l.png")]) == 1
    err = capsys.readouterr().err
    assert "romkit plot limits: " in err and "gone.bvh: take not found" in err
    assert main(["plot", "limits", str(model), "-o", str(tmp_path / "l.png"), "-q"]) == 1
    err = capsys.readouterr().err
    assert "take not found" not in err and "error: no take to show" in err


def test_plot_limits_finds_the_shipped_models_takes_from_anywhere(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # the default model's takes are repository-relative
    model = REPO / "romkit" / "data" / "default_rom.npz"
    assert main(["plot", "limits", str(model), "-o", "limits.png"]) == EXIT_OK
    assert (tmp_path / "limits.png").stat().st_size > 1000
    assert "not found" not in capsys.readouterr().err


def test_info_json(capsys):
    assert main(["info", str(SAMPLES / "reach.bvh"), "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    assert row["frames"] == 240 and row["frame_rate_hz"] == 60.0
    assert row["unit"] == "cm" and row["metres_per_unit"] == 0.01
    assert row["standing_height_m"] == pytest.approx(1.77, abs=1e-3)
    assert row["arms"]["right"]["shoulder"] == "RightArm"
    assert row["arms"]["left"]["wrist"] == "LeftHand"


def test_score_json_against_the_learnt_limits(capsys):
    take = SAMPLES / "synth_arm_c.bvh"
    model_path = REPO / "romkit" / "data" / "default_rom.npz"
    assert main(["score", str(take), "--side", "right", "--rom", str(model_path), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)["arms"]["right"]
    # Observed extremes: an independent computation from the take.
    deg = arm_angles_from_motion(read_bvh(take), "right")
    deg = [[math.degrees(x) for x in row] for row in deg]
    names = list(s["observed_deg"])
    assert len(names) == 7 and s["frames"] == len(deg) == 1600
    for k, n in enumerate(names):
        col = [row[k] for row in deg]
        assert s["observed_deg"][n]["min"] == pytest.approx(min(col), abs=1e-6)
        assert s["observed_deg"][n]["max"] == pytest.approx(max(col), abs=1e-6)
        # Share outside the learnt limits, recomputed from the model's medians.
        lim = RomModel.load(model_path).limits
        lo, hi = math.degrees(lim.lower[k]), math.degrees(lim.upper[k])
        row = s["learnt_limits"]["dofs"][n]
        assert row["lower"] == pytest.approx(lo) and row["upper"] == pytest.approx(hi)
        share = sum(not lo <= x <= hi for x in col) / len(col)
        assert row["share_outside"] == pytest.approx(share, abs=1e-9)
    assert s["reference_limits"]["dofs"]["elbow_flexion"]["upper"] == pytest.approx(145.0)
    assert set(s["cost_percentiles"]["total"]) == {"p5", "p50", "p95"}


def test_score_header_is_not_cut(tmp_path, capsys):
    assert main(["grasp", str(SCENES / "mug.yaml"), "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert " displacement " in out and "displaceme " not in out


def test_verbose_shows_library_log_messages(capsys):
    take = str(SAMPLES / "reach.bvh")
    assert main(["info", take]) == 0
    assert capsys.readouterr().err == ""
    assert main(["info", take, "-v"]) == 0
    err = capsys.readouterr().err
    assert f"romkit info: {take}: 19 joints, 240 frames, unit cm" in err
    assert "reading" not in err  # a debug message
    assert main(["info", take, "-vv"]) == 0
    assert f"romkit info: reading {take}" in capsys.readouterr().err
