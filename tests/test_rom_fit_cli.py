"""`romkit fit`: report, model file, bad files, ASF/AMC, T-pose frames."""

from __future__ import annotations

import json

import pytest
from conftest import SAMPLES, shared

from romkit.cli import main
from romkit.rom import RomModel


def test_fit_writes_a_model_and_reports_it(tmp_path, capsys):
    out = tmp_path / "rom.npz"
    argv = ["fit", str(SAMPLES / "synth_arm_c.bvh"), "-o", str(out), "--side", "right",
            "--limit-samples", "400", "--quiet", "--jobs", "2"]  # fmt: skip
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "ROM model from 1 take(s), 1600 arm samples" in text
    for word in ("shoulder", "elbow", "wrist", "shoulder_flexion", "JARM 1995"):
        assert word in text
    m = RomModel.load(out)
    assert m.limits is not None and m.joints == ("shoulder", "elbow", "wrist")


def test_a_bad_file_stops_the_fit_unless_skipped(tmp_path, capsys):
    bad = shared("edgecases/short_frame_line.bvh")
    out = tmp_path / "rom.npz"
    takes = [str(SAMPLES / "synth_arm_c.bvh"), str(bad)]
    assert main(["fit", *takes, "-o", str(out), "--no-limits", "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "short_frame_line.bvh, line 193" in err and "nothing written" in err
    assert not out.exists()
    assert main(["fit", *takes, "-o", str(out), "--no-limits", "--skip-bad"]) == 0
    assert "skipped:" in capsys.readouterr().out
    before = out.read_bytes()
    args = ["fit", *takes, "-o", str(out), "--no-limits", "--skip-bad", "--json", "-q"]
    assert main(args) == 1  # the model exists: kept, refused before fitting
    err = capsys.readouterr().err
    assert "rom.npz: exists; refusing to overwrite it (--force replaces it)" in err
    assert "nothing written" in err and out.read_bytes() == before
    assert main([*args, "--force"]) == 0
    cap = capsys.readouterr()
    assert cap.err == ""  # -q: errors only
    report = json.loads(cap.out)  # --json: stdout is one JSON document
    assert report["skipped"][0]["path"].endswith("short_frame_line.bvh")
    assert report["arm_samples"] == 2 * 1600 and report["limits"] is None
    assert set(report["joints"]) == {"shoulder", "elbow", "wrist"}
    assert RomModel.load(out).provenance["skipped"][0]["path"].endswith("short_frame_line.bvh")


@pytest.mark.parametrize("rel", ["cmu/01_01.amc", "cmu/01_01.bvh"])
def test_fit_on_cmu_in_both_formats(rel, tmp_path, capsys):
    out = tmp_path / "rom.npz"
    assert main(["fit", str(shared(rel)), "-o", str(out), "--no-limits", "--quiet"]) == 0
    text = capsys.readouterr().out
    model = RomModel.load(out)
    take = model.provenance["takes"][0]
    if rel.endswith(".bvh"):  # the conversion's inserted T-pose frame is dropped
        assert "dropped inserted T-pose frame(s) [0]" in text and take["dropped"] == [0]
        assert take["used"] == {"left": 2751, "right": 2751}
    else:
        assert take["dropped"] == [] and take["used"] == {"left": 2751, "right": 2751}


def test_fit_jobs_gives_the_same_model(tmp_path):
    takes = [str(SAMPLES / "synth_arm_a.bvh"), str(SAMPLES / "synth_arm_b.bvh")]
    a, b = tmp_path / "a.npz", tmp_path / "b.npz"
    assert main(["fit", *takes, "-o", str(a), "--no-limits", "--quiet"]) == 0
    assert main(["fit", *takes, "-o", str(b), "--no-limits", "--quiet", "--jobs", "2"]) == 0
    ma, mb = RomModel.load(a), RomModel.load(b)
    import numpy as np

    v = np.radians([[30, 40, 0, 60, 0, 0, 0], [90, 20, 10, 100, 20, 10, 5]])
    np.testing.assert_array_equal(ma.densities(v), mb.densities(v))


@pytest.mark.parametrize("jobs", ["0", "-1", "two"])
def test_fit_bad_jobs_is_a_usage_error(tmp_path, capsys, jobs):
    out = tmp_path / "m.npz"
    with pytest.raises(SystemExit) as exc:
        main(["fit", str(SAMPLES / "synth_arm_a.bvh"), "-o", str(out), "--jobs", jobs])
    assert exc.value.code == 2
    assert "argument --jobs: expected an integer >= 1" in capsys.readouterr().err
    assert not out.exists()
