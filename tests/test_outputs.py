"""Output files: only regular files written, kept unless asked, grasp outputs as one set."""

from __future__ import annotations

import dataclasses
import json
import os

import pytest
from conftest import SAMPLES

from romkit.cli import main
from romkit.io import atomic
from romkit.io.atomic import FileSet, OutputPathError, atomic_write, check_output_path
from romkit.io.jsontext import first_nonfinite, json_text
from romkit.scene.model import load_scene
from romkit.scene.solve import SceneSolution, solve_scene, write_results

SCENES = SAMPLES / "scenes"
TAKE = SAMPLES / "reach.bvh"


def _specials(tmp_path):
    """A FIFO, a symlink to a file (which must stay as it is) and a directory."""
    target = tmp_path / "precious.txt"
    target.write_text("precious")
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    link = tmp_path / "link"
    link.symlink_to(target)
    folder = tmp_path / "folder"
    folder.mkdir()
    return {"FIFO": fifo, "symbolic link": link, "directory": folder}, target


def _unchanged(paths, target):
    import stat

    assert stat.S_ISFIFO(os.lstat(paths["FIFO"]).st_mode)
    assert paths["symbolic link"].is_symlink()
    assert os.readlink(paths["symbolic link"]) == str(target)
    assert paths["directory"].is_dir() and not any(paths["directory"].iterdir())
    assert target.read_text() == "precious"


def test_atomic_write_refuses_anything_but_a_regular_file(tmp_path):
    paths, target = _specials(tmp_path)
    for kind, p in paths.items():
        with pytest.raises(OutputPathError, match=f"{p}: expected a regular file.*got a"):
            with atomic_write(p) as fh:
                fh.write("new")
        with pytest.raises(OutputPathError, match=kind.split()[-1]):
            check_output_path(p)
    _unchanged(paths, target)
    assert sorted(x.name for x in tmp_path.iterdir()) == [
        "fifo", "folder", "link", "precious.txt"
    ]  # fmt: skip  # no temporary file left behind


def test_atomic_write_no_clobber(tmp_path):
    p = tmp_path / "a.txt"
    with atomic_write(p, overwrite=False) as fh:
        fh.write("first")
    with pytest.raises(FileExistsError, match="refusing to overwrite"):
        with atomic_write(p, overwrite=False) as fh:
            fh.write("second")
    assert p.read_text() == "first"
    with atomic_write(p) as fh:  # the default replaces a regular file
        fh.write("third")
    assert p.read_text() == "third"
    assert [x.name for x in tmp_path.iterdir()] == ["a.txt"]


@pytest.mark.parametrize("kind", ["FIFO", "symbolic link", "directory"])
def test_cli_outputs_refuse_special_files(tmp_path, capsys, kind):
    paths, target = _specials(tmp_path)
    p = str(paths[kind])
    assert main(["score", str(TAKE), "--side", "right", "--no-density", "-o", p]) == 1
    assert f"romkit score: error: {p}: expected a regular file" in capsys.readouterr().err
    assert main(["synth", p, "--frames", "20", "--force"]) == 1
    assert f"romkit synth: error: {p}: expected a regular file" in capsys.readouterr().err
    _unchanged(paths, target)


def test_synth_keeps_existing_files_unless_force(tmp_path, capsys):
    out = tmp_path / "take.bvh"
    truth = tmp_path / "take.truth.json"
    assert main(["synth", str(out), "--frames", "20", "--seed", "1"]) == 0
    first = out.read_bytes(), truth.read_bytes()
    capsys.readouterr()
    assert main(["synth", str(out), "--frames", "30", "--seed", "2"]) == 1
    err = capsys.readouterr().err
    assert f"{out}: exists; refusing to overwrite it (--force replaces it)" in err
    assert (out.read_bytes(), truth.read_bytes()) == first
    truth.unlink()  # the truth alone existing also keeps both
    truth.write_text("mine")
    out.unlink()
    assert main(["synth", str(out), "--frames", "30", "--seed", "2"]) == 1
    assert not out.exists() and truth.read_text() == "mine"
    assert main(["synth", str(out), "--frames", "30", "--seed", "2", "--force"]) == 0
    assert json.loads(truth.read_text())["n_frames"] == 30
    assert sorted(p.name for p in tmp_path.iterdir()) == ["take.bvh", "take.truth.json"]


# ---- a set of files ------------------------------------------------------------------


def _old_set(out):
    out.mkdir(exist_ok=True)
    (out / "result.json").write_text('{"old": true}\n')
    (out / "result.bvh").write_text("old bvh\n")
    return {p.name: p.read_bytes() for p in out.iterdir()}


def test_file_set_writes_all_and_removes_stale(tmp_path):
    old = _old_set(tmp_path)
    with FileSet([tmp_path / "result.json", tmp_path / "result.bvh"]) as files:
        files.write(tmp_path / "result.json", lambda p: p.write_text("new"))
        assert {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()} == old
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]  # stale bvh removed
    assert (tmp_path / "result.json").read_text() == "new"


def test_file_set_error_while_writing_keeps_the_old_set(tmp_path):
    old = _old_set(tmp_path)

    def fail(p):
        p.write_text("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        with FileSet([tmp_path / "result.json", tmp_path / "result.bvh"]) as files:
            files.write(tmp_path / "result.json", lambda p: p.write_text("new"))
            files.write(tmp_path / "result.bvh", fail)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == old


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_file_set_interrupt_at_any_rename_keeps_the_old_set(tmp_path, monkeypatch, n):
    """Ctrl-C at the n-th rename into the output folder: the previous set is restored."""
    old = _old_set(tmp_path)
    real = os.replace
    calls = []

    def replace(src, dst):
        calls.append(dst)
        if len(calls) == n:
            raise KeyboardInterrupt
        return real(src, dst)

    monkeypatch.setattr(atomic.os, "replace", replace)
    names = ["result.json", "result.bvh"]
    with pytest.raises(KeyboardInterrupt):
        with FileSet([tmp_path / x for x in names]) as files:
            monkeypatch.setattr(atomic.os, "replace", real)  # writers rename in the stage
            for x in names:
                files.write(tmp_path / x, lambda p: p.write_text("new"))
            monkeypatch.setattr(atomic.os, "replace", replace)
    # 2 moves aside and 2 renames in: the n-th of them raised, the rest was undone
    assert len(calls) >= n
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == old


def test_file_set_refuses_special_members_before_writing(tmp_path):
    paths, target = _specials(tmp_path)
    written = []
    for p in paths.values():
        with pytest.raises(OutputPathError):
            with FileSet([tmp_path / "new.json", p]) as files:
                files.write(tmp_path / "new.json", written.append)
    assert written == [] and not (tmp_path / "new.json").exists()
    _unchanged(paths, target)


# ---- grasp runs ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def mug():
    return solve_scene(load_scene(SCENES / "mug.yaml"))


def _with_output(solution, **changes):
    scene = solution.scene
    scene = dataclasses.replace(scene, output=dataclasses.replace(scene.output, **changes))
    return SceneSolution(scene, solution.results, solution.body_motion)


def test_grasp_keeps_an_earlier_runs_files_unless_forced(tmp_path, capsys):
    old = _old_set(tmp_path)
    args = ["grasp", str(SCENES / "mug.yaml"), "-o", str(tmp_path)]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert "result.json: exists; refusing to overwrite it (--force replaces it)" in err
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == old
    assert main([*args, "--force"]) == 0
    assert json.loads((tmp_path / "result.json").read_text())["success"] is True
    assert (tmp_path / "result.bvh").read_bytes() != old["result.bvh"]


def test_failed_grasp_removes_the_previous_bvh(tmp_path, capsys):
    _old_set(tmp_path)
    (tmp_path / "cost.png").write_text("old plot")
    args = ["grasp", str(SCENES / "out_of_reach.yaml"), "-o", str(tmp_path), "--force"]
    assert main([*args, "--plot-cost", str(tmp_path / "cost.png")]) == 3  # no grasp found
    assert "no grasp" in capsys.readouterr().out
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]
    assert json.loads((tmp_path / "result.json").read_text())["success"] is False


def test_grasp_interrupted_while_renaming_keeps_the_old_set(tmp_path, monkeypatch, mug):
    old = _old_set(tmp_path)
    real = os.replace
    into = []

    def replace(src, dst):
        if os.path.dirname(os.path.abspath(dst)) == str(tmp_path):
            into.append(dst)
            if len(into) == 2:
                raise KeyboardInterrupt
        return real(src, dst)

    monkeypatch.setattr(atomic.os, "replace", replace)
    with pytest.raises(KeyboardInterrupt):
        write_results(mug, tmp_path)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == old
    monkeypatch.setattr(atomic.os, "replace", real)
    paths = write_results(mug, tmp_path)
    assert set(paths) == {"json", "bvh"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.bvh", "result.json"]
    assert json.loads((tmp_path / "result.json").read_text())["success"] is True


def test_output_json_false_and_bvh_false(tmp_path, mug):
    _old_set(tmp_path)
    paths = write_results(_with_output(mug, json=False), tmp_path)
    assert set(paths) == {"bvh"}
    assert [p.name for p in tmp_path.iterdir()] == ["result.bvh"]  # the old json was stale
    assert (tmp_path / "result.bvh").read_text().startswith("HIERARCHY")
    assert write_results(_with_output(mug, json=False, bvh=False), tmp_path) == {}
    assert list(tmp_path.iterdir()) == []


def test_output_render_is_drawn_into_the_output_folder(tmp_path, mug):
    drawn = []

    def render(solution, path):
        drawn.append(solution)
        path.write_bytes(b"\x89PNG fake")

    paths = write_results(_with_output(mug, render="pose.png"), tmp_path, render=render)
    assert paths["render"] == tmp_path / "pose.png"
    assert len(drawn) == 1 and drawn[0].best is mug.best
    assert (tmp_path / "pose.png").read_bytes() == b"\x89PNG fake"
    assert sorted(paths) == ["bvh", "json", "render"]
    with pytest.raises(ValueError, match=r"output\.render: no renderer"):
        write_results(_with_output(mug, render="pose.png"), tmp_path)
    for bad in ("sub/pose.png", "pose.jpg"):
        with pytest.raises(ValueError, match=r"output\.render: expected a PNG file name"):
            write_results(_with_output(mug, render=bad), tmp_path, render=render)
    assert (tmp_path / "pose.png").read_bytes() == b"\x89PNG fake"


def test_json_is_never_nan():
    data = {"a": [1.0, {"b": 2.0, "c": float("nan")}], "d": float("inf")}
    where, value = first_nonfinite(data)
    assert where == "a[1].c" and value != value
    with pytest.raises(ValueError, match=r"out\.json: expected finite numbers, got nan at a\[1\]"):
        json_text(data, "out.json")
    assert first_nonfinite({"x": [1.0, 2, "nan"]}) is None
    assert json_text({"x": [1.0, -0.0]}, "out.json", indent=None) == '{"x": [1.0, -0.0]}\n'


def test_non_finite_result_writes_nothing(tmp_path, mug):
    import numpy as np

    bad = mug.best.search.cost.copy()
    bad[mug.best.best] = np.nan
    search = dataclasses.replace(mug.best.search, cost=bad)
    broken = SceneSolution(
        mug.scene,
        {**mug.results, mug.best.side: dataclasses.replace(mug.best, search=search)},
        mug.body_motion,
    )
    old = _old_set(tmp_path)
    with pytest.raises(ValueError, match=r"result.json: expected finite numbers, got nan at"):
        write_results(broken, tmp_path)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == old


# ---- single-file outputs of the commands: kept unless --force ---------------------------


def test_score_keeps_an_existing_csv_unless_forced(tmp_path, capsys):
    out = tmp_path / "scores.csv"
    out.write_text("mine\n")
    args = ["score", str(SAMPLES / "synth_arm_c.bvh"), "-o", str(out)]
    assert main([*args, "--no-density"]) == 1
    assert "scores.csv: exists; refusing to overwrite it" in capsys.readouterr().err
    assert out.read_text() == "mine\n"
    assert main([*args, "--no-density", "--force"]) == 0
    assert out.read_text().startswith("frame,time_s,side,")


@pytest.mark.parametrize(
    "argv",
    [
        ["plot", "limits", "missing.npz"],
        ["plot", "rom", "missing.npz"],
        ["plot", "take", "missing.bvh"],
        ["fit", "missing.bvh"],
    ],
)
def test_existing_outputs_are_refused_before_any_work(argv, tmp_path, capsys):
    out = tmp_path / "out.png"
    out.write_bytes(b"mine")
    assert main([*argv, "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "out.png: exists; refusing to overwrite it (--force replaces it)" in err
    assert "missing" not in err  # refused before the input was opened
    assert out.read_bytes() == b"mine"
